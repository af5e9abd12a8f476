//! `iwmsim vehicle-study`: what the quarter car cannot show (docs/VALIDATION.md §8–§9), as
//! predictions of the model, into one folder with CSV + Markdown tables and an index page.
//!
//! - **Load transfer**: an ABS stop of the quarter car against the half car of the same
//!   scenario, both structures, on each surface: each motor's air-gap margin and UEMF, the
//!   deceleration, the pitch and the front axle's share of the brake energy.
//! - **One eccentric front motor**: the full vehicle's ABS stop with healthy motors against the
//!   front left rotor offset by a static ε_x, open loop and (DVAS) with the path-following
//!   driver, on two uniform surfaces and on split μ: the stopping distance, the heading change,
//!   the lateral deviation, the peak yaw rate and the smallest air-gap margin.
//!
//! Every value that depends on the random road is the mean ± standard deviation over road seeds
//! 1..=N beside seed 1's. The runs go through the sweep engine (`runs/cases/`), so an interrupted
//! study resumes and a re-run only redoes what changed.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use iwmsim_core::road::ProfileSpec;
use iwmsim_core::{Metrics, VehicleConfig};

use super::{PaperReport, Stat, model_choices, stat_caption, stat_header, trimmed};
use crate::error::{Error, IoContext, Result};
use crate::overrides::Override;
use crate::scenario_file::{self, Source};
use crate::summary::CaseRecord;
use crate::sweep::{self, Case, Progress, csv_escape};
use crate::write::write_atomic;

/// Settings of the vehicle study.
#[derive(Debug, Clone)]
pub struct VehicleStudy {
    /// Road seeds 1..=seeds.
    pub seeds: u64,
    /// The load-transfer stop's initial speed \[km/h\].
    pub transfer_speed_kmh: f64,
    /// The load-transfer stop's surfaces (the names of `iwmsim presets`).
    pub transfer_surfaces: Vec<String>,
    /// The eccentric-motor stop's initial speed \[km/h\].
    pub yaw_speed_kmh: f64,
    /// The eccentric front left motor's static eccentricity ε_x over the air gap \[–\].
    pub eccentricity_x: f64,
    /// The eccentric-motor stop's surfaces: a label, the left wheels' surface, the right's.
    pub yaw_surfaces: Vec<(String, String, String)>,
    /// Overrides applied to every run whose vehicle has them ([`VehicleStudy::base_for`]), after
    /// its `vehicle.kind` and before the study's own settings.
    pub base: Vec<Override>,
    /// The scenario every run starts from.
    pub source: Source,
}

impl VehicleStudy {
    /// The full study: 10 seeds; the load transfer at 40 km/h on the five surfaces of the
    /// paper's Table 1; one eccentric front motor (ε_x = 0.4) at 80 km/h on dry asphalt, wet
    /// asphalt and split μ (left dry, right wet).
    pub fn full() -> Self {
        let surfaces = ["dry_asphalt", "wet_asphalt", "dry_cobblestone", "wet_cobblestone", "snow"];
        Self {
            seeds: 10,
            transfer_speed_kmh: 40.0,
            transfer_surfaces: surfaces.map(String::from).to_vec(),
            yaw_speed_kmh: 80.0,
            eccentricity_x: 0.4,
            yaw_surfaces: vec![
                ("dry asphalt".into(), "dry_asphalt".into(), "dry_asphalt".into()),
                ("wet asphalt".into(), "wet_asphalt".into(), "wet_asphalt".into()),
                ("split μ".into(), "dry_asphalt".into(), "wet_asphalt".into()),
            ],
            base: Vec::new(),
            source: Source::Default,
        }
    }

    /// A reduced study for a quick look: 2 seeds, dry asphalt and snow for the load transfer,
    /// dry asphalt and split μ for the eccentric motor.
    pub fn quick() -> Self {
        let mut s = Self::full();
        s.seeds = 2;
        s.transfer_surfaces = vec!["dry_asphalt".into(), "snow".into()];
        s.yaw_surfaces.remove(1);
        s
    }

    /// [`VehicleStudy::quick`] or [`VehicleStudy::full`].
    pub fn of(quick: bool) -> Self {
        if quick { Self::quick() } else { Self::full() }
    }

    /// What the study is of, as the folder's manifest records it ([`crate::folder`]).
    pub fn inputs(&self) -> Result<serde_json::Value> {
        Ok(serde_json::json!({
            // The quarter car's scenario, and every override (a vehicle's apply to its runs).
            "scenario": scenario_file::resolve(&self.source, &self.base_for("quarter"))?,
            "overrides": self.base.iter().map(|o| o.to_string()).collect::<Vec<_>>(),
            "seeds": self.seeds,
            "transfer_speed_kmh": self.transfer_speed_kmh,
            "transfer_surfaces": self.transfer_surfaces,
            "yaw_speed_kmh": self.yaw_speed_kmh,
            "eccentricity_x": self.eccentricity_x,
            "yaw_surfaces": self.yaw_surfaces,
        }))
    }

    /// The default folder: `out/vehicle-study`, `out/vehicle-study-quick`, or
    /// `out/vehicle-study-<hash>` for other settings.
    pub fn default_out_dir(&self) -> Result<PathBuf> {
        let inputs = self.inputs()?;
        if inputs == Self::quick().inputs()? {
            return Ok(Path::new("out").join("vehicle-study-quick"));
        }
        Ok(crate::folder::default_dir("vehicle-study", &inputs, &Self::full().inputs()?))
    }

    /// The overrides of [`VehicleStudy::base`] that apply to a run of vehicle `kind`
    /// (`quarter`, `half`, `full`): every one outside `vehicle.`, and those of the vehicle's own
    /// parameters (`vehicle.cg_height` on the half car and the full vehicle, `vehicle.track_front`
    /// on the full vehicle, an axle's `vehicle.front.…` on both, a corner's `vehicle.front_left.…`
    /// on the full vehicle), after the run's `vehicle.kind`.
    pub fn base_for(&self, kind: &str) -> Vec<Override> {
        let applies = |path: &str| {
            let Some(rest) = path.strip_prefix("vehicle.") else { return true };
            let axle = iwmsim_core::AXLES.iter().find(|a| rest.strip_prefix(**a).is_some_and(|r| r.starts_with('.')));
            match axle {
                Some(&("front" | "rear")) => kind != "quarter",
                Some(_) => kind == "full",
                None => iwmsim_core::param(path).is_none_or(|p| p.of_kind(Some(kind))),
            }
        };
        let mut v = vec![Override::new("vehicle.kind", kind)];
        v.extend(self.base.iter().filter(|o| applies(o.path())).cloned());
        v
    }

    /// The refusal of settings no study can run, naming the setting: the study's own, an
    /// override of `vehicle.kind` (the study sets it), and any case that does not resolve (a
    /// bad override names its field).
    pub fn validate(&self) -> Result<()> {
        let bad = |what: String| Err(Error::Input(what));
        if let Some(o) = self.base.iter().find(|o| o.path() == "vehicle.kind") {
            return bad(format!(
                "invalid override {o}: the vehicle study sets `vehicle.kind` itself (the quarter car, the half car and the full vehicle); give the vehicle's own parameters instead, e.g. vehicle.cg_height=0.6"
            ));
        }
        if self.seeds == 0 {
            return bad("invalid --seeds 0: expected at least 1 road seed".into());
        }
        for (name, v) in [("transfer_speed_kmh", self.transfer_speed_kmh), ("yaw_speed_kmh", self.yaw_speed_kmh)] {
            if !(v.is_finite() && (5.0..=200.0).contains(&v)) {
                return bad(format!("invalid {name} = {v} km/h: expected a speed in [5, 200] km/h"));
            }
        }
        if !(self.eccentricity_x.is_finite() && (0.0..1.0).contains(&self.eccentricity_x)) {
            return bad(format!(
                "invalid eccentricity = {} (the eccentric motor's static ε_x over the air gap, --eccentricity): expected a value in [0, 1)",
                self.eccentricity_x
            ));
        }
        if self.transfer_surfaces.is_empty() || self.yaw_surfaces.is_empty() {
            return bad("the vehicle study needs at least one surface for each part".into());
        }
        for case in plan(self).cases.iter().filter(|c| c.seed == Some(1)) {
            scenario_file::resolve(&self.source, &case.overrides)?;
        }
        Ok(())
    }
}

/// The study's cases and, for each, its part and group (the case without its seed).
struct Plan {
    cases: Vec<Case>,
    /// The group of each case (an index into `groups`) and its seed.
    of: Vec<(usize, u64)>,
    groups: Vec<Group>,
}

/// A configuration of the study, run at every seed.
#[derive(Debug, Clone, PartialEq)]
struct Group {
    structure: &'static str,
    surface: String,
    vehicle: &'static str,
    eccentric: bool,
    driver: &'static str,
}

impl Group {
    fn describe(&self) -> String {
        let motors = if self.eccentric { "front left motor eccentric" } else { "healthy motors" };
        format!(
            "{} {} car, {}, {motors}, driver {}",
            structure_label(self.structure),
            self.vehicle,
            self.surface.replace('_', " "),
            self.driver
        )
    }
}

fn structure_label(structure: &str) -> &'static str {
    if structure == "dvas" { "DVAS" } else { "traditional" }
}

fn plan(study: &VehicleStudy) -> Plan {
    let mut plan = Plan { cases: Vec::new(), of: Vec::new(), groups: Vec::new() };
    let mut add = |group: Group, sets: Vec<Override>| {
        let g = plan.groups.len();
        for seed in 1..=study.seeds {
            let mut overrides = [&study.base_for(group.vehicle)[..], &sets[..]].concat();
            overrides.push(Override::new("seed", seed as i64));
            plan.cases.push(Case {
                index: plan.cases.len(),
                values: vec![
                    ("structure".into(), group.structure.into()),
                    ("vehicle".into(), group.vehicle.into()),
                    ("surface".into(), group.surface.clone().into()),
                    ("motors".into(), (if group.eccentric { "front left eccentric" } else { "healthy" }).into()),
                    ("driver".into(), group.driver.into()),
                ],
                seed: Some(seed),
                overrides,
            });
            plan.of.push((g, seed));
        }
        plan.groups.push(group);
    };
    for structure in ["traditional", "dvas"] {
        for surface in &study.transfer_surfaces {
            for vehicle in ["quarter", "half"] {
                let sets = vec![
                    Override::new("suspension.structure", structure),
                    Override::new("road.surface", surface.as_str()),
                    Override::new("manoeuvre.speed_kmh", study.transfer_speed_kmh),
                ];
                add(Group { structure, surface: surface.clone(), vehicle, eccentric: false, driver: "none" }, sets);
            }
        }
    }
    for structure in ["dvas", "traditional"] {
        for (label, left, right) in &study.yaw_surfaces {
            for (eccentric, driver) in [(false, "none"), (true, "none"), (false, "path"), (true, "path")] {
                // The traditional structure's air gap closes in these stops with or without a
                // driver: its open-loop runs show it.
                if driver == "path" && structure == "traditional" {
                    continue;
                }
                let mut sets = vec![
                    Override::new("suspension.structure", structure),
                    Override::new("manoeuvre.speed_kmh", study.yaw_speed_kmh),
                    Override::new("vehicle.left_surface", left.as_str()),
                    Override::new("vehicle.right_surface", right.as_str()),
                    Override::new("vehicle.driver", driver),
                ];
                if eccentric {
                    sets.push(Override::new("vehicle.front_left.motor.eccentricity.static_x", study.eccentricity_x));
                }
                add(Group { structure, surface: label.clone(), vehicle: "full", eccentric, driver }, sets);
            }
        }
    }
    plan
}

/// A metric of a run: a column's name and unit, its scale from SI and its digits in Markdown,
/// and its value (None where it does not apply).
struct Column {
    name: &'static str,
    unit: &'static str,
    scale: f64,
    digits: usize,
    of: fn(&Metrics, usize) -> Option<f64>,
}

const DEG: f64 = 180.0 / std::f64::consts::PI;

/// The load-transfer table's metrics, each of a corner `c` (the vehicle's repeated on every corner).
const TRANSFER: [Column; 9] = [
    Column { name: "mean deceleration", unit: "m/s^2", scale: 1.0, digits: 2, of: |m, _| m.vehicle.mean_deceleration_m_s2 },
    Column { name: "pitch at peak", unit: "deg", scale: DEG, digits: 2, of: |m, _| m.vehicle.pitch_at_peak_rad },
    Column { name: "front brake energy share", unit: "-", scale: 1.0, digits: 3, of: |m, _| m.vehicle.front_brake_energy_share },
    Column { name: "air-gap margin", unit: "mm", scale: 1e3, digits: 3, of: |m, c| m.corners[c].min_air_gap_m },
    Column { name: "F_uv RMS", unit: "N", scale: 1.0, digits: 1, of: |m, c| Some(m.corners[c].uemf_vertical_rms_n) },
    Column { name: "F_uv peak", unit: "N", scale: 1.0, digits: 0, of: |m, c| Some(m.corners[c].uemf_vertical_peak_n) },
    Column { name: "bearing force RMS", unit: "N", scale: 1.0, digits: 1, of: |m, c| Some(m.corners[c].bearing_force_rms_n) },
    Column { name: "bearing force peak", unit: "N", scale: 1.0, digits: 0, of: |m, c| Some(m.corners[c].bearing_force_peak_n) },
    Column { name: "min tyre load", unit: "N", scale: 1.0, digits: 0, of: |m, c| Some(m.corners[c].min_tire_load_n) },
];

/// The eccentric-motor table's metrics.
const YAW: [Column; 6] = [
    Column { name: "stopping distance", unit: "m", scale: 1.0, digits: 2, of: |m, _| m.vehicle.braking_distance_m },
    Column { name: "heading change", unit: "deg", scale: DEG, digits: 2, of: |m, _| m.vehicle.heading_change_rad },
    Column { name: "lateral deviation", unit: "m", scale: 1.0, digits: 2, of: |m, _| m.vehicle.lateral_deviation_m },
    Column { name: "peak yaw rate", unit: "deg/s", scale: DEG, digits: 2, of: |m, _| m.vehicle.peak_yaw_rate_rad_s },
    Column {
        name: "smallest air-gap margin",
        unit: "mm",
        scale: 1e3,
        digits: 3,
        of: |m, _| m.corners.iter().filter_map(|c| c.min_air_gap_m).reduce(f64::min),
    },
    Column { name: "front left mean F_ul", unit: "N", scale: 1.0, digits: 0, of: |m, _| Some(m.corners[0].uemf_longitudinal_mean_n) },
];

/// Runs the vehicle study into `out` on `jobs` threads (all cores if None), telling `progress`
/// of each finished run, under the folder policy of [`crate::folder`] (`force` replaces a study
/// of other settings). Its report, as the paper study's, counts its runs and lists its tables.
pub fn run(out: &Path, study: &VehicleStudy, jobs: Option<usize>, force: bool, progress: Progress<'_>) -> Result<PaperReport> {
    study.validate()?;
    let started = Instant::now();
    crate::folder::claim(out, "vehicle-study", &study.inputs()?, force)?;
    let plan = plan(study);
    let runs = out.join("runs");
    let results = sweep::worker_pool(jobs)?.install(|| sweep::run_all_here(&study.source, &plan.cases, &runs, false, progress))?;
    sweep::write_results(&runs.join("results.csv"), &plan.cases, &results)?;
    let tab = out.join("tables");
    std::fs::create_dir_all(&tab).io("create", &tab)?;

    // Each group's runs: (seed, record).
    let mut by_group: Vec<Vec<(u64, &CaseRecord)>> = vec![Vec::new(); plan.groups.len()];
    for (&(g, seed), r) in plan.of.iter().zip(&results) {
        by_group[g].push((seed, r));
    }
    let stat = |g: usize, col: &Column, corner: usize| -> Stat {
        let values: Vec<(u64, f64)> = by_group[g]
            .iter()
            .filter_map(|(s, r)| r.metrics.as_ref().filter(|m| corner < m.corners.len()).and_then(|m| (col.of)(m, corner)).map(|v| (*s, v)))
            .collect();
        Stat::of(&values)
    };
    let finished = |g: usize| by_group[g].iter().filter(|(_, r)| r.ok()).count();
    let failures: Vec<String> = plan
        .of
        .iter()
        .zip(&results)
        .filter(|(_, r)| !r.ok())
        .map(|((g, s), r)| format!("{}, seed {s}: {}", plan.groups[*g].describe(), r.error.as_deref().unwrap_or("?")))
        .collect();
    let group_of = |structure: &str, surface: &str, vehicle: &str, eccentric: bool, driver: &str| {
        plan.groups.iter().position(|g| {
            g.structure == structure && g.surface == surface && g.vehicle == vehicle && g.eccentric == eccentric && g.driver == driver
        })
    };
    let finished_cell = |g: usize| format!("{}/{}", finished(g), study.seeds);
    // A table row's statistics of `cols` at corner `c` (mean, std, seed 1's), then the group's
    // first failure.
    let stat_cells = |csv: &mut String, g: usize, cols: &[Column], c: usize| {
        for col in cols {
            let st = stat(g, col, c);
            let _ = write!(csv, ",{},{},{}", st.mean * col.scale, st.std * col.scale, st.first * col.scale);
        }
        let first = by_group[g].iter().find(|(_, r)| !r.ok()).and_then(|(_, r)| r.error.as_deref()).unwrap_or("");
        let _ = writeln!(csv, ",{}", csv_escape(first));
    };
    // Where no seed finished, the first failure's headline ("the front motor air gap closed at
    // t = 0.209 s") takes the place of the values.
    let headline = |g: usize| -> Option<String> {
        if finished(g) > 0 {
            return None;
        }
        let error = by_group[g].iter().find_map(|(_, r)| r.error.as_deref())?;
        Some(format!("**{}**", error.split(':').next().unwrap_or(error)))
    };

    // ---- the load transfer
    let mut csv = stat_header("structure,surface,vehicle,corner,finished,seeds", TRANSFER.iter().map(|c| (c.name, c.unit)));
    csv.push_str(",first failure\n");
    let mut md = String::from(
        "| structure | surface | finished (quarter, half) | mean decel [m/s²] quarter / half | pitch at peak [deg] | front brake share | quarter car: margin [mm], F_uv RMS [N] | half car front: margin, F_uv RMS | half car rear: margin, F_uv RMS |\n|---|---|---|---|---|---|---|---|---|\n",
    );
    for structure in ["traditional", "dvas"] {
        for surface in &study.transfer_surfaces {
            let (Some(q), Some(h)) =
                (group_of(structure, surface, "quarter", false, "none"), group_of(structure, surface, "half", false, "none"))
            else {
                continue;
            };
            for (g, corners) in [(q, &["-"][..]), (h, &["front", "rear"][..])] {
                for (c, corner) in corners.iter().enumerate() {
                    let _ = write!(csv, "{structure},{surface},{},{corner},{},{}", plan.groups[g].vehicle, finished(g), study.seeds);
                    stat_cells(&mut csv, g, &TRANSFER, c);
                }
            }
            let cell = |g: usize, k: usize, c: usize| stat(g, &TRANSFER[k], c).md(TRANSFER[k].scale, TRANSFER[k].digits);
            let pair = |g: usize, c: usize| match (c, headline(g)) {
                (0, Some(h)) => h,
                (_, Some(_)) => "–".to_string(),
                _ => format!("{}, {}", cell(g, 3, c), cell(g, 4, c)),
            };
            let _ = writeln!(
                md,
                "| {} | {} | {}, {} | {} / {} | {} | {} | {} | {} | {} |",
                structure_label(structure),
                surface.replace('_', " "),
                finished_cell(q),
                finished_cell(h),
                cell(q, 0, 0),
                cell(h, 0, 0),
                cell(h, 1, 0),
                cell(h, 2, 0),
                pair(q, 0),
                pair(h, 0),
                pair(h, 1)
            );
        }
    }
    let mut files = Vec::new();
    for (name, text) in [("load_transfer.csv", &csv), ("load_transfer.md", &md)] {
        write_atomic(&tab.join(name), text.as_bytes())?;
        files.push(tab.join(name));
    }
    let transfer_md = md;

    // ---- one eccentric front motor
    let mut csv =
        stat_header("structure,surface,left surface,right surface,motors,driver,finished,seeds", YAW.iter().map(|c| (c.name, c.unit)));
    csv.push_str(",first failure\n");
    let mut md = String::from(
        "| structure | surface | motors | driver | finished | stop [m] | heading change [deg] | lateral deviation [m] | peak yaw rate [deg/s] | smallest air-gap margin [mm] | front left mean F_ul [N] |\n|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for (g, group) in plan.groups.iter().enumerate().filter(|(_, g)| g.vehicle == "full") {
        let (_, left, right) = study.yaw_surfaces.iter().find(|s| s.0 == group.surface).cloned().unwrap_or_default();
        let motors = if group.eccentric { format!("front left ε_x = {}", trimmed(study.eccentricity_x)) } else { "healthy".into() };
        let _ = write!(
            csv,
            "{},{},{left},{right},{},{},{},{}",
            group.structure,
            csv_escape(&group.surface),
            csv_escape(&motors),
            group.driver,
            finished(g),
            study.seeds
        );
        stat_cells(&mut csv, g, &YAW, 0);
        let mut cells: Vec<String> = YAW.iter().map(|col| stat(g, col, 0).md(col.scale, col.digits)).collect();
        if let Some(h) = headline(g) {
            cells[4] = h;
        }
        let _ = writeln!(
            md,
            "| {} | {} | {motors} | {} | {} | {} |",
            structure_label(group.structure),
            group.surface,
            group.driver,
            finished_cell(g),
            cells.join(" | ")
        );
    }
    for (name, text) in [("eccentric_motor.csv", &csv), ("eccentric_motor.md", &md)] {
        write_atomic(&tab.join(name), text.as_bytes())?;
        files.push(tab.join(name));
    }

    // ---- the index
    let default = scenario_file::resolve(&study.source, &study.base_for("quarter"))?;
    let overrides = if study.base.is_empty() {
        String::new()
    } else {
        format!(" Overrides applied to every run: `{}`.", study.base.iter().map(|o| o.to_string()).collect::<Vec<_>>().join("`, `"))
    };
    // The geometry of the part's vehicle, from its first case.
    let first_of = |vehicle: &str| -> Result<iwmsim_core::ResolvedScenario> {
        let case = plan.of.iter().position(|(g, _)| plan.groups[*g].vehicle == vehicle).unwrap_or(0);
        scenario_file::resolve(&study.source, &plan.cases[case].overrides)
    };
    let (half, full) = (first_of("half")?, first_of("full")?);
    let (wheelbase, cg_to_front, cg_height) = match &half.vehicle {
        VehicleConfig::Half(h) => (h.wheelbase, h.cg_to_front.unwrap_or(0.5 * h.wheelbase), h.cg_height),
        _ => (f64::NAN, f64::NAN, f64::NAN),
    };
    let (track_front, track_rear) = match &full.vehicle {
        VehicleConfig::Full(f) => (f.track_front, f.track_rear),
        _ => (f64::NAN, f64::NAN),
    };
    let road = match &default.road.profile {
        ProfileSpec::Iso8608 { class, .. } => format!("an ISO 8608 class {class:?} road"),
        _ => "the scenario's road profile".to_string(),
    };
    let mut index = format!(
        "# iwmsim: the vehicle study\n\nRegenerated by `iwmsim vehicle-study` (iwmsim {}), {} road seed{}.{overrides} {}\n\n\
         **These are predictions of the model, not comparisons**: the paper (\"Study of Longitudinal-Vertical Dynamics for In-Wheel Motor-Driven Electric Vehicles\") models a quarter car only, and no measurement of a vehicle is at hand. docs/VALIDATION.md §8–§9 discusses them; docs/MODEL.md §15–§16 states the vehicle's model and its assumptions (no anti-dive or anti-squat geometry, no roll-centre height or camber, a driver without delay).\n\n{}\n",
        env!("CARGO_PKG_VERSION"),
        study.seeds,
        if study.seeds == 1 { "" } else { "s" },
        stat_caption(study.seeds),
        model_choices(&default),
    );
    let _ = write!(
        index,
        "\n## Load transfer and the in-wheel motors' air gap\n\nAn ABS stop from {} km/h at every wheel on each surface, the quarter car against the half car of the same scenario (wheelbase {} m, centre of mass {} m behind the front axle at a height of {} m, the scenario's corner at each axle, {road}, the rear wheel on the front's track a wheelbase later). The air-gap margin is the smallest `l_g − max |ε|` of the run; a run whose air gap closes has no result and is counted as not finished (listed below). Data: [tables/load_transfer.csv](tables/load_transfer.csv).\n\n{transfer_md}\n",
        trimmed(study.transfer_speed_kmh),
        trimmed(wheelbase),
        trimmed(cg_to_front),
        trimmed(cg_height),
    );
    let _ = write!(
        index,
        "\n## One eccentric front motor in an ABS stop\n\nThe full vehicle's ABS stop from {} km/h (tracks {} m front, {} m rear, independent left and right road tracks), healthy motors against the front left motor's rotor offset by ε_x = {} of the air gap, open loop (`driver = \"none\"`: nobody holds the line) and, for the DVAS, with the path-following driver (`\"path\"`) holding the straight line. Split μ: the left wheels on the first surface, the right on the second. Heading and deviation are signed, to the left positive. Data: [tables/eccentric_motor.csv](tables/eccentric_motor.csv).\n\n{md}\n",
        trimmed(study.yaw_speed_kmh),
        trimmed(track_front),
        trimmed(track_rear),
        trimmed(study.eccentricity_x),
    );
    let failure_summary = (!failures.is_empty()).then(|| failure_text(failures.len(), results.len(), &failures));
    if let Some(summary) = &failure_summary {
        let _ = writeln!(index, "\n## Runs that did not finish\n\n{summary}\n");
        for f in &failures {
            let _ = writeln!(index, "- {f}");
        }
    }
    let _ = writeln!(index, "\nEvery run's metrics: [runs/results.csv](runs/results.csv) (one folder per run under `runs/cases/`).");
    write_atomic(&out.join("index.md"), index.as_bytes())?;
    write_atomic(&out.join("index.html"), crate::html::page("iwmsim: the vehicle study", &index).as_bytes())?;
    Ok(PaperReport {
        runs: results.len(),
        seeds: study.seeds,
        files,
        failures,
        failure_summary,
        index: out.join("index.md"),
        wall_time_s: started.elapsed().as_secs_f64(),
    })
}

/// What the failed runs mean, for a reader new to the study.
fn failure_text(failed: usize, total: usize, failures: &[String]) -> String {
    let closed = failures.iter().filter(|f| f.contains("air gap closed")).count();
    let mut text = format!("{failed} of {total} runs did not finish and are left out of the means and spreads.");
    if closed > 0 {
        let _ = write!(
            text,
            " In {closed} of them a motor's air gap closed: the stator–rotor offset grew until the rotor touched the stator. In the traditional structure the tyre's load passes the motor's bearing, so the load transfer of a hard stop offsets the rotor, and the UEMF's negative stiffness amplifies the offset until it overcomes the bearing (docs/VALIDATION.md §8). That is a physical failure of the configuration, not a numerical one, and such a run has no result to report."
        );
    }
    text
}

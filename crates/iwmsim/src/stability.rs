//! The Floquet stability of the air gap over a speed range (`iwmsim stability`): the growth
//! rate at each speed, the contiguous unstable bands, a CSV table and a plot.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use iwmsim_core::units::kmh_to_ms;
use iwmsim_core::{Floquet, FloquetChopping, ResolvedScenario};
use rayon::prelude::*;

use crate::error::{Error, IoContext, Result};
use crate::overrides::Override;
use crate::plot::{Chart, Series, render};
use crate::scenario_file::{self, Source};
use crate::write::write_atomic;

/// The analysis over a speed range.
#[derive(Debug, Clone)]
pub struct StabilityScan {
    /// Speeds \[km/h\].
    pub speeds_kmh: Vec<f64>,
    /// The analysis at each speed.
    pub results: Vec<Floquet>,
    /// Contiguous unstable bands: (from \[km/h\], to \[km/h\], largest growth rate \[1/s\]).
    pub bands: Vec<(f64, f64, f64)>,
}

impl StabilityScan {
    /// The largest growth rate over the range \[1/s\].
    pub fn worst(&self) -> f64 {
        self.results.iter().map(|f| f.growth_rate).fold(f64::NEG_INFINITY, f64::max)
    }
}

/// The chopping a stability scan linearises about.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Mode {
    /// The scenario's own: the drive's chopping in a driven window (a cruise with
    /// `motor.mode = "drive"`), the braking chopping otherwise.
    #[default]
    Auto,
    /// The braking chopping (`motor.control`), as in the paper's emergency stop.
    Braking,
    /// The drive's chopping of a steady cruise at each speed (the motoring window and current
    /// for the road load there); a scenario that is not a driven cruise is analysed as one.
    Drive,
}

impl Mode {
    /// Parses `auto`, `braking` or `drive`.
    pub fn parse(s: &str) -> Result<Self> {
        match s {
            "auto" => Ok(Mode::Auto),
            "braking" => Ok(Mode::Braking),
            "drive" => Ok(Mode::Drive),
            other => Err(Error::Input(format!("--mode `{other}`: expected auto, braking or drive"))),
        }
    }
}

/// Whether `s` is a cruise its motor drives (the window whose chopping the drive sets).
fn driven_cruise(s: &iwmsim_core::Scenario) -> bool {
    matches!(s.manoeuvre, iwmsim_core::Manoeuvre::Cruise { .. }) && s.motor.enabled && s.motor.mode == iwmsim_core::motor::MotorMode::Drive
}

/// The Floquet analysis of `resolved`'s structure and motor from `from` to `to` km/h every
/// `step` km/h, in parallel, about the braking chopping ([`scan_with`] with [`Mode::Braking`]).
pub fn scan(resolved: &ResolvedScenario, range: (f64, f64, f64)) -> Result<StabilityScan> {
    scan_with(resolved, range, Mode::Braking)
}

/// [`scan`] about the chopping `mode`: the braking chopping, or the drive's at a steady cruise
/// at each speed (whose mean UEMF stiffness differs, and so the bands). A scenario the static
/// check would refuse is analysed anyway.
pub fn scan_with(resolved: &ResolvedScenario, (from, to, step): (f64, f64, f64), mode: Mode) -> Result<StabilityScan> {
    if !(from.is_finite() && to.is_finite() && (5.0..=300.0).contains(&from) && (from..=300.0).contains(&to)) {
        return Err(Error::Input(format!("invalid speed range --from-kmh {from} --to-kmh {to}: expected 5 <= from <= to <= 300 km/h")));
    }
    if !(step.is_finite() && step >= 0.05) {
        return Err(Error::Input(format!("invalid --step-kmh {step}: expected a step of at least 0.05 km/h")));
    }
    if !resolved.motor.enabled {
        return Err(Error::Input("the scenario has no motor (motor.enabled = false): nothing to analyse".into()));
    }
    let mut sc = resolved.scenario().clone();
    sc.motor.allow_unstable = true; // analyse it even if the static check would refuse it
    let driven_cruise = driven_cruise(&sc);
    let chopping = match mode {
        Mode::Braking => FloquetChopping::Braking,
        Mode::Auto if driven_cruise => FloquetChopping::Drive,
        Mode::Auto => FloquetChopping::Braking,
        Mode::Drive => {
            if !driven_cruise {
                // The same corner as a driven cruise: the drive map is built for it.
                let speed_kmh = sc.manoeuvre.speed_kmh();
                sc.manoeuvre = iwmsim_core::Manoeuvre::Cruise { speed_kmh, duration_s: Some(1.0), distance_m: None, lead_in_s: 0.0 };
                sc.motor.mode = iwmsim_core::motor::MotorMode::Drive;
            }
            FloquetChopping::Drive
        }
    };
    let sim = sc.build().map_err(|error| Error::Scenario { origin: resolved.name.clone(), error })?;
    let n = ((to - from) / step).floor() as usize + 1;
    let speeds_kmh: Vec<f64> = (0..n).map(|k| from + k as f64 * step).collect();
    let results: Vec<Floquet> = speeds_kmh.par_iter().filter_map(|v| sim.floquet_with(kmh_to_ms(*v), chopping)).collect();
    if results.len() != speeds_kmh.len() {
        return Err(Error::Input(
            "the scenario's machine is not an SRM (motor.kind = \"srm\"): its UEMF is not modelled, so there is nothing to analyse".into(),
        ));
    }
    let mut bands: Vec<(f64, f64, f64)> = Vec::new();
    for (v, f) in speeds_kmh.iter().zip(&results) {
        if f.growth_rate > 0.0 {
            match bands.last_mut() {
                Some(b) if (*v - b.1 - step).abs() < 1e-9 => {
                    b.1 = *v;
                    b.2 = b.2.max(f.growth_rate);
                }
                _ => bands.push((*v, *v, f.growth_rate)),
            }
        }
    }
    Ok(StabilityScan { speeds_kmh, results, bands })
}

/// For a driven cruise with an SRM: the Floquet analysis at its speed about the drive's chopping,
/// when the air gap is unstable there (growth rate > 0: the cruise sits in a parametric
/// resonance band, and a run of it is a saturated limit cycle, not a ride). None for any other
/// scenario, or a stable cruise.
pub fn driven_cruise_in_band(resolved: &ResolvedScenario) -> Result<Option<Floquet>> {
    if !driven_cruise(resolved.scenario()) {
        return Ok(None);
    }
    let speed_kmh = resolved.manoeuvre.speed_kmh();
    let mut sc = resolved.scenario().clone();
    sc.motor.allow_unstable = true;
    let sim = sc.build().map_err(|error| Error::Scenario { origin: resolved.name.clone(), error })?;
    Ok(sim.floquet_with(kmh_to_ms(speed_kmh), FloquetChopping::Drive).filter(|f| f.growth_rate > 0.0))
}

/// Writes `stability.csv` and the plot (`stability.svg`, `stability.png`) into `out`; returns
/// the CSV's path. `structure` names the structure in the title.
pub fn write(scan: &StabilityScan, structure: &str, out: &Path) -> Result<PathBuf> {
    std::fs::create_dir_all(out).io("create the output folder", out)?;
    let mut csv = String::from("v [km/h],multiplier [-],growth_rate [1/s],period [s],mean_stiffness_ratio [-],peak_stiffness_ratio [-]\n");
    for (v, f) in scan.speeds_kmh.iter().zip(&scan.results) {
        let _ = writeln!(csv, "{v},{},{},{},{},{}", f.multiplier, f.growth_rate, f.period, f.mean_stiffness_ratio, f.peak_stiffness_ratio);
    }
    let path = out.join("stability.csv");
    write_atomic(&path, csv.as_bytes())?;
    let chart = Chart::new(
        format!("Floquet growth rate of the stator-rotor gap, {structure}"),
        "speed [km/h]",
        "growth rate ln(ρ)/T [1/s] (> 0 unstable)",
        vec![Series::new("growth rate", scan.speeds_kmh.iter().zip(&scan.results).map(|(v, f)| (*v, f.growth_rate)).collect())],
    );
    render(&chart, &out.join("stability"))?;
    Ok(path)
}

/// The speed range of `iwmsim stability` by default: (from, to, step) \[km/h\].
pub const DEFAULT_RANGE: (f64, f64, f64) = (20.0, 80.0, 0.5);

/// What a scan is of, as its folder's manifest records it ([`crate::folder`]).
pub fn inputs(resolved: &ResolvedScenario, range: (f64, f64, f64), mode: Mode) -> serde_json::Value {
    serde_json::json!({
        "scenario": resolved,
        "from_kmh": range.0,
        "to_kmh": range.1,
        "step_kmh": range.2,
        "mode": format!("{mode:?}").to_lowercase(),
    })
}

/// The default folder of `iwmsim stability` ([`crate::folder::default_dir`]).
pub fn default_out(resolved: &ResolvedScenario, range: (f64, f64, f64), mode: Mode) -> Result<PathBuf> {
    let defaults = inputs(&crate::folder::default_scenario()?, DEFAULT_RANGE, Mode::Auto);
    Ok(crate::folder::default_dir("stability", &inputs(resolved, range, mode), &defaults))
}

/// `iwmsim stability`: claims `out` under the folder policy of [`crate::folder`] (`force`
/// replaces a scan of other inputs), scans `resolved` over `range` about `mode`
/// ([`scan_with`]) and writes the table and the plot ([`write()`]); returns the scan and the
/// table's path.
pub fn run(resolved: &ResolvedScenario, range: (f64, f64, f64), mode: Mode, out: &Path, force: bool) -> Result<(StabilityScan, PathBuf)> {
    let inputs = inputs(resolved, range, mode);
    crate::folder::check(out, "stability", &inputs, force)?;
    let scan = scan_with(resolved, range, mode)?;
    crate::folder::claim(out, "stability", &inputs, force)?;
    let csv = write(&scan, resolved.suspension.structure.as_str(), out)?;
    Ok((scan, csv))
}

/// The machine presets of the topology study.
pub const MACHINE_PRESETS: [&str; 4] = ["srm-6-4", "srm-8-6", "srm-10-8", "srm-12-8"];

/// One machine's Floquet scan in the topology study ([`topology_bands`]).
#[derive(Debug, Clone)]
pub struct MachineBands {
    /// The preset.
    pub preset: &'static str,
    /// N_s/N_r.
    pub machine: String,
    /// m·N_r — strokes (commutations) per revolution.
    pub strokes_per_rev: u32,
    /// f_b — the bearing mode's natural frequency without the UEMF \[Hz\].
    pub bearing_hz: f64,
    /// The speed where the stroke frequency m·N_r·f_rot is 2 f_b, the principal parametric
    /// resonance of the bearing \[km/h\] (the UEMF's softening puts the band a little below).
    pub predicted_kmh: f64,
    /// The scan.
    pub scan: StabilityScan,
}

/// The Floquet scan of each machine preset from `from` to `to` km/h every `step` km/h, on the
/// traditional structure with the bearing damping off (`suspension.traditional.c_sa = 0`, so the
/// bands are not hidden under the damping; docs/MODEL.md §11), after the overrides `base`:
/// the commutation frequency m·N_r per revolution moves the bands.
pub fn topology_bands(base: &[Override], range: (f64, f64, f64)) -> Result<Vec<MachineBands>> {
    MACHINE_PRESETS
        .iter()
        .map(|&preset| {
            let sets = [
                base.to_vec(),
                vec![Override::new("suspension.structure", "traditional"), Override::new("suspension.traditional.c_sa", 0.0)],
            ]
            .concat();
            let resolved = scenario_file::resolve(&Source::Preset(preset.into()), &sets)?;
            let t = resolved.topology();
            let bearing_hz = crate::linear::modes_report(&resolved, None)?.modes.iter().map(|m| m.frequency_hz).fold(0.0, f64::max);
            let f_rot = 2.0 * bearing_hz / t.strokes_per_rev() as f64;
            let predicted_kmh = 3.6 * std::f64::consts::TAU * resolved.quarter_car.r_e * f_rot;
            Ok(MachineBands {
                preset,
                machine: format!("{}/{}", t.stator_poles, t.rotor_poles),
                strokes_per_rev: t.strokes_per_rev(),
                bearing_hz,
                predicted_kmh,
                scan: scan(&resolved, range)?,
            })
        })
        .collect()
}

/// Writes `topology_bands.csv` into `tables` and one plot of the growth rate against speed for
/// every machine (`topology_bands.svg/.png/.pdf`) into `figures`; returns the paths written.
pub fn write_topology_bands(machines: &[MachineBands], tables: &Path, figures: &Path) -> Result<Vec<PathBuf>> {
    for dir in [tables, figures] {
        std::fs::create_dir_all(dir).io("create the output folder", dir)?;
    }
    let mut csv = String::from("machine,strokes_per_rev [-],bearing_mode [Hz],predicted_band [km/h],v [km/h],growth_rate [1/s]\n");
    let mut series = Vec::new();
    for m in machines {
        for (v, f) in m.scan.speeds_kmh.iter().zip(&m.scan.results) {
            let _ = writeln!(csv, "{},{},{},{},{v},{}", m.machine, m.strokes_per_rev, m.bearing_hz, m.predicted_kmh, f.growth_rate);
        }
        series.push(Series::new(
            format!("{} (m·N_r = {})", m.machine, m.strokes_per_rev),
            m.scan.speeds_kmh.iter().zip(&m.scan.results).map(|(v, f)| (*v, f.growth_rate)).collect(),
        ));
    }
    series.push(
        Series::new("m·N_r·f_rot = 2 f_b (principal resonance)", machines.iter().map(|m| (m.predicted_kmh, 0.0)).collect()).scatter(),
    );
    let csv_path = tables.join("topology_bands.csv");
    write_atomic(&csv_path, csv.as_bytes())?;
    let chart = Chart::new(
        "Parametric bands of the bearing against speed, by machine (bearing damping off)",
        "speed [km/h]",
        "growth rate ln(ρ)/T [1/s] (> 0 unstable)",
        series,
    );
    let mut files = vec![csv_path];
    files.extend(render(&chart, &figures.join("topology_bands"))?.iter().map(|f| figures.join(f)));
    Ok(files)
}

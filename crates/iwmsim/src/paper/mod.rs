//! `iwmsim paper`: regenerates the paper's study (Figs. 3, 5, 7–11, Tables 3–5) into one folder
//! with CSV + Markdown tables, SVG + PNG figures and an index page.
//!
//! Every value that depends on the random road is the mean ± standard deviation over road seeds
//! 1..=N (default 10), beside the seed-1 value. The ensemble runs go through the sweep engine
//! (`runs/cases/`), so an interrupted `paper` resumes and a re-run only redoes what changed.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use iwmsim_core::motor::srm::{Magnetics, Topology};
use iwmsim_core::{ResolvedScenario, Sample, VecRecorder};
use rayon::prelude::*;

use crate::error::{Error, IoContext, Result};
use crate::overrides::Override;
use crate::plot::{Chart, Legend, Series, render, render_panels};
use crate::scenario_file::{self, Source};
use crate::srm_map;
use crate::stability;
use crate::summary::CaseRecord;
use crate::sweep::{self, Case, Progress};
use crate::write::write_atomic;

mod cruise;
pub use cruise::CruiseStudy;

/// The three eccentricity cases of the paper (§4.2.1).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Ecc {
    /// ε_x = 0 (the dynamic ε_y from the suspension is always on).
    Zero,
    /// ε_x(D): zero-mean, the variance of ε_y (E15).
    Dynamic,
    /// Static ε_x = 0.4.
    Static,
}

impl Ecc {
    const ALL: [Ecc; 3] = [Ecc::Zero, Ecc::Dynamic, Ecc::Static];

    fn label(self) -> &'static str {
        match self {
            Ecc::Zero => "eps_x = 0",
            Ecc::Dynamic => "eps_x(D)",
            Ecc::Static => "eps_x = 0.4",
        }
    }

    /// The label in a figure legend.
    fn symbol(self) -> &'static str {
        match self {
            Ecc::Zero => "ε_x = 0",
            Ecc::Dynamic => "ε_x(D)",
            Ecc::Static => "ε_x = 0.4",
        }
    }

    fn sets(self) -> Vec<Override> {
        let (x, dynamic) = match self {
            Ecc::Zero => (0.0, false),
            Ecc::Dynamic => (0.0, true),
            Ecc::Static => (0.4, false),
        };
        vec![Override::new("motor.eccentricity.static_x", x), Override::new("motor.eccentricity.dynamic_x", dynamic)]
    }
}

/// One configuration of the study, run at every speed and seed.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Config {
    dvas: bool,
    class: &'static str,
    surface: &'static str,
    ecc: Ecc,
}

impl Config {
    fn sets(&self, speed: f64, seed: u64) -> Vec<Override> {
        let mut s = vec![
            Override::new("suspension.structure", if self.dvas { "dvas" } else { "traditional" }),
            Override::new("road.profile.class", self.class),
            Override::new("road.surface", self.surface),
            Override::new("manoeuvre.speed_kmh", speed),
            Override::new("seed", seed as i64),
        ];
        s.extend(self.ecc.sets());
        s
    }

    fn describe(&self) -> String {
        format!("{}, ISO-{}, {}, {}", structure_label(self.dvas), self.class, self.surface.replace('_', " "), self.ecc.label())
    }
}

/// The structure's name in a table or a legend.
fn structure_label(dvas: bool) -> &'static str {
    if dvas { "DVAS" } else { "traditional" }
}

/// Settings of a paper run.
#[derive(Debug, Clone)]
pub struct Settings {
    /// Road seeds 1..=seeds.
    pub seeds: u64,
    /// Initial speeds \[km/h\].
    pub speeds: Vec<f64>,
    /// θ_on grid of Fig. 5 \[deg\] of the 8/6 machine's 60° pole pitch, scaled to the study
    /// machine's pitch (the same electrical angles).
    pub fig5_on: Vec<f64>,
    /// θ_off grid of Fig. 5 \[deg\], likewise.
    pub fig5_off: Vec<f64>,
    /// Speed of the Fig. 5 map \[km/h\].
    pub fig5_speed_kmh: f64,
    /// Overrides applied to every run of the study first (the study's own settings, such as
    /// the structure or the eccentricity of a configuration, come after them).
    pub base: Vec<Override>,
    /// The scenario every run starts from (the embedded default: the paper's machine; a
    /// machine preset such as `srm-6-4` runs the study for that topology).
    pub source: Source,
    /// Speed step of the topology figure's Floquet scans \[km/h\].
    pub topology_step_kmh: f64,
    /// The driven-cruise study beside the paper's (`iwmsim paper --extended`; None: the paper's
    /// study alone).
    pub cruise: Option<CruiseStudy>,
}

impl Settings {
    /// The full study: 10 seeds, 20–80 km/h, the 1° Fig. 5 grid.
    pub fn full(seeds: u64) -> Self {
        let (on, off) = srm_map::fig5_grid(&Topology::default());
        Self {
            seeds,
            speeds: vec![20.0, 40.0, 60.0, 80.0],
            fig5_on: on,
            fig5_off: off,
            fig5_speed_kmh: 10.0,
            base: Vec::new(),
            source: Source::Default,
            topology_step_kmh: 1.0,
            cruise: None,
        }
    }

    /// The study the command line and the bindings start from: [`Settings::full`] with 10 seeds
    /// or [`Settings::quick`], with the driven-cruise study ([`CruiseStudy::full`] or
    /// [`CruiseStudy::quick`]) if `extended`.
    pub fn of(quick: bool, extended: bool) -> Self {
        let mut s = if quick { Self::quick() } else { Self::full(10) };
        if extended {
            s.cruise = Some(if quick { CruiseStudy::quick() } else { CruiseStudy::full() });
        }
        s
    }

    /// A reduced study for tests: 2 seeds, 20 and 40 km/h, a coarse Fig. 5 grid.
    pub fn quick() -> Self {
        Self {
            seeds: 2,
            speeds: vec![20.0, 40.0],
            fig5_on: vec![22.0, 26.0, 28.0, 30.0, 34.0],
            fig5_off: vec![52.0, 56.0, 60.0],
            fig5_speed_kmh: 10.0,
            base: Vec::new(),
            source: Source::Default,
            topology_step_kmh: 5.0,
            cruise: None,
        }
    }
}

/// The paper's Table 3 (SMA m/s², RS mm, TD mm) for 20, 40, 60, 80 km/h, parts a–d.
const PAPER_TABLE3: [[[f64; 3]; 4]; 4] = [
    [[0.15, 1.32, 0.39], [0.21, 2.51, 0.57], [0.26, 2.85, 0.65], [0.29, 2.98, 0.80]],
    [[0.15, 1.32, 0.39], [0.21, 2.51, 0.57], [0.26, 2.85, 0.65], [0.29, 2.98, 0.80]],
    [[0.15, 1.08, 0.41], [0.22, 2.18, 0.59], [0.25, 2.87, 0.62], [0.31, 3.24, 0.88]],
    [[0.86, 6.61, 3.24], [0.91, 6.66, 3.23], [0.92, 7.29, 3.56], [1.13, 8.70, 4.33]],
];

fn paper_table3(part: usize, speed: f64) -> Option<[f64; 3]> {
    [20.0, 40.0, 60.0, 80.0].iter().position(|v| *v == speed).map(|k| PAPER_TABLE3[part][k])
}

/// Statistics of one metric over the seeds.
#[derive(Debug, Clone, Copy, Default)]
struct Stat {
    mean: f64,
    std: f64,
    first: f64,
    n: usize,
}

impl Stat {
    fn of(values: &[(u64, f64)]) -> Stat {
        let n = values.len();
        if n == 0 {
            return Stat { mean: f64::NAN, std: f64::NAN, first: f64::NAN, n };
        }
        let mean = values.iter().map(|v| v.1).sum::<f64>() / n as f64;
        let var = if n > 1 { values.iter().map(|v| (v.1 - mean).powi(2)).sum::<f64>() / (n - 1) as f64 } else { 0.0 };
        // The value of seed 1 itself: NaN (shown as "–") when seed 1's run failed.
        let first = values.iter().find(|v| v.0 == 1).map_or(f64::NAN, |v| v.1);
        Stat { mean, std: var.sqrt(), first, n }
    }

    fn md(&self, scale: f64, digits: usize) -> String {
        let num = |x: f64| if x.is_finite() { format!("{:.*}", digits, x * scale) } else { "–".to_string() };
        match self.n {
            0 => "–".to_string(),
            // One seed: no spread to report, and the value is seed 1's only if it is seed 1.
            1 => num(self.mean),
            _ => format!("{} ± {} ({})", num(self.mean), num(self.std), num(self.first)),
        }
    }
}

/// The metrics the study reads, each a field of [`iwmsim_core::Metrics`] read by a function (the
/// compiler checks the names; the first corner's for a corner's metric).
pub(crate) mod metric {
    use iwmsim_core::Metrics;

    /// A metric of a run's metrics (None where it does not apply).
    pub(crate) type Of = fn(&Metrics) -> Option<f64>;

    /// `braking_distance_m`.
    pub(crate) const BRAKING_DISTANCE: Of = |m| m.vehicle.braking_distance_m;
    /// `braking_duration_s`.
    pub(crate) const BRAKING_DURATION: Of = |m| m.vehicle.braking_duration_s;
    /// `uemf_longitudinal_mean_n`.
    pub(crate) const UEMF_LONGITUDINAL_MEAN: Of = |m| Some(m.corner().uemf_longitudinal_mean_n);
    /// `sma_rms_m_s2`.
    pub(crate) const SMA_RMS: Of = |m| Some(m.vehicle.sma_rms_m_s2);
    /// `rs_rms_m`.
    pub(crate) const RS_RMS: Of = |m| Some(m.corner().rs_rms_m);
    /// `td_rms_m`.
    pub(crate) const TD_RMS: Of = |m| Some(m.corner().td_rms_m);
    /// `uemf_vertical_rms_n`.
    pub(crate) const UEMF_VERTICAL_RMS: Of = |m| Some(m.corner().uemf_vertical_rms_n);
    /// `uemf_vertical_peak_n`.
    pub(crate) const UEMF_VERTICAL_PEAK: Of = |m| Some(m.corner().uemf_vertical_peak_n);
    /// `uemf_longitudinal_rms_n`.
    pub(crate) const UEMF_LONGITUDINAL_RMS: Of = |m| Some(m.corner().uemf_longitudinal_rms_n);
    /// `bearing_force_rms_n`.
    pub(crate) const BEARING_FORCE_RMS: Of = |m| Some(m.corner().bearing_force_rms_n);
    /// `bearing_force_peak_n`.
    pub(crate) const BEARING_FORCE_PEAK: Of = |m| Some(m.corner().bearing_force_peak_n);
    /// `motor_torque_mean_n_m`.
    pub(crate) const MOTOR_TORQUE_MEAN: Of = |m| Some(m.corner().motor_torque_mean_n_m);
    /// `energy_per_km_wh`.
    pub(crate) const ENERGY_PER_KM: Of = |m| m.vehicle.energy_per_km_wh;
    /// `motor_efficiency`.
    pub(crate) const MOTOR_EFFICIENCY: Of = |m| m.corner().motor_efficiency;
}

/// The ensemble: every (config, speed, seed) case and its record.
struct Ensemble {
    cases: Vec<(Config, f64, u64)>,
    results: Vec<CaseRecord>,
}

impl Ensemble {
    fn stat(&self, config: &Config, speed: f64, metric: metric::Of) -> Stat {
        let values: Vec<(u64, f64)> = self
            .cases
            .iter()
            .zip(&self.results)
            .filter(|((c, v, _), _)| c == config && *v == speed)
            .filter_map(|((_, _, seed), r)| r.metrics.as_ref().and_then(metric).map(|x| (*seed, x)))
            .collect();
        Stat::of(&values)
    }

    fn failures(&self) -> Vec<String> {
        self.cases
            .iter()
            .zip(&self.results)
            .filter(|(_, r)| !r.ok())
            .map(|((c, v, s), r)| format!("{} at {v} km/h, seed {s}: {}", c.describe(), r.error.as_deref().unwrap_or("?")))
            .collect()
    }
}

/// The model choices and calibrations behind every number of the study, in words, with the
/// values in use (docs/MODEL.md has the reasons).
pub fn model_choices(resolved: &iwmsim_core::ResolvedScenario) -> String {
    let m = &resolved.motor;
    format!(
        "**Model choices and calibrations.** Two values are not the paper's: the UEMF strength factor on Eq. (14) is k_u = motor.srm.uemf_scale = {} \
         (the paper's equation is 1; 0.643 was calibrated once, on the +24 % dry-asphalt braking distance at ε_x = 0.4, and every other figure here is a prediction), \
         and the traditional structure's bearing damping is c_sa = suspension.traditional.c_sa = {} N·s/m (absent from the paper's Eq. 1; without it the commutated UEMF \
         closes the air gap on rough roads). `iwmsim paper --set motor.srm.uemf_scale=1` (or the preset `paper-equations`) gives the study with the paper's Eq. (14). \
         The longitudinal UEMF enters the vehicle's force balance (`motor.longitudinal_uemf = {:?}`), as the paper's braking results imply; the tire load is dynamic \
         (the tire deflection sets it); ε_x(D) is a zero-mean signal with the variance of ε_y; the brake is a slip PID with a 10 ms actuator lag; every choice is in docs/MODEL.md.",
        m.srm.uemf_scale, resolved.suspension.traditional.c_sa, m.longitudinal_uemf
    )
}

/// How the random-road values are summarised, in words.
fn stat_caption(seeds: u64) -> String {
    if seeds == 1 {
        "One road seed (seed 1): each value is that run's, with no spread to report.".into()
    } else {
        format!("Every random-road value is the mean ± standard deviation over road seeds 1–{seeds}, with seed 1's value in brackets.")
    }
}

/// The time-series runs of the study beside its ensemble (Figs. 7, 10 a–d, 11 × 2).
const SERIES_RUNS: usize = 7;

/// The time-series runs of the cruise study (the UEMF spectrum of each structure).
const CRUISE_SERIES_RUNS: usize = 2;

/// What the failed runs mean, for a reader new to the study.
pub fn failure_sentence(failed: usize, total: usize, failures: &[String]) -> String {
    let closed = failures.iter().filter(|f| f.contains("air gap closed")).count();
    let mut text = format!("{failed} of {total} runs did not finish and are left out of the means and spreads.");
    if closed > 0 {
        text.push_str(&format!(
            " In {closed} of them the motor's air gap closed: the stator–rotor offset driven by the rough road grew until the rotor touched the stator (the UEMF's negative stiffness overcame the bearing). That is a physical failure of the configuration, not a numerical one, and such a run has no result to report, no stop and no complete cruise (docs/MODEL.md §11, stability checks)."
        ));
    }
    text
}

fn configs() -> Vec<Config> {
    let mut v = Vec::new();
    for surface in ["dry_asphalt", "dry_cobblestone"] {
        for ecc in Ecc::ALL {
            v.push(Config { dvas: false, class: "A", surface, ecc });
        }
    }
    v.push(Config { dvas: false, class: "C", surface: "dry_asphalt", ecc: Ecc::Zero });
    for ecc in Ecc::ALL {
        v.push(Config { dvas: true, class: "C", surface: "dry_asphalt", ecc });
    }
    v
}

/// The sweep's cases of an ensemble: every configuration at every speed and seed, with the
/// overrides `before` first (the base of the study), then the configuration's; and beside each
/// case what it is, for the statistics.
fn ensemble_cases(configs: &[Config], speeds: &[f64], seeds: u64, before: &[Override]) -> (Vec<Case>, Vec<(Config, f64, u64)>) {
    let mut cases = Vec::new();
    let mut runs = Vec::new();
    for config in configs {
        for &speed in speeds {
            for seed in 1..=seeds {
                runs.push(Case {
                    index: runs.len(),
                    values: vec![
                        ("suspension.structure".into(), (if config.dvas { "dvas" } else { "traditional" }).into()),
                        ("road.profile.class".into(), config.class.into()),
                        ("road.surface".into(), config.surface.into()),
                        ("eccentricity".into(), config.ecc.label().into()),
                        ("manoeuvre.speed_kmh".into(), speed.into()),
                    ],
                    seed: Some(seed),
                    overrides: [before, &config.sets(speed, seed)[..]].concat(),
                });
                cases.push((*config, speed, seed));
            }
        }
    }
    (runs, cases)
}

/// `x` with at most three decimals, trailing zeros dropped (23 → "23", 30.6667 → "30.667").
fn trimmed(x: f64) -> String {
    let s = format!("{x:.3}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// A time-series run of the default scenario with `base` and `sets`, recorded every
/// `interval` seconds. A run that fails (the air gap closed) keeps its samples up to the
/// failure, and a line saying so (`what` names the figure).
fn series_run(settings: &Settings, sets: &[Override], interval: f64, what: &str) -> Result<SeriesRun> {
    let mut sets = [&settings.base[..], sets].concat();
    sets.push(Override::new("simulation.output_interval", interval));
    let resolved = scenario_file::resolve(&settings.source, &sets)?;
    let sim = resolved.build().map_err(|error| Error::Scenario { origin: "a time-series run of the study".into(), error })?;
    let mut rec = VecRecorder::default();
    let failure = sim.run(&mut rec).err().map(|e| format!("the time-series run of {what}: {e} (plotted up to that moment)"));
    Ok(SeriesRun { samples: rec.samples.into_iter().filter(|s| s.t >= 0.0).collect(), failure })
}

/// A time-series run of the study: its samples from the brake onset, and why it stopped early
/// if it did.
struct SeriesRun {
    samples: Vec<Sample>,
    failure: Option<String>,
}

impl SeriesRun {
    /// The samples, with the failure (if any) added to `failures`.
    fn take(self, failures: &mut Vec<String>) -> Vec<Sample> {
        failures.extend(self.failure);
        self.samples
    }
}

/// The configuration of Fig. 7, 40 km/h on dry cobblestone.
const FIG7: Config = Config { dvas: false, class: "A", surface: "dry_cobblestone", ecc: Ecc::Zero };

/// The eccentricities and speeds of Fig. 10's four runs (ISO-A, dry asphalt).
const FIG10: [(Ecc, f64); 4] = [(Ecc::Static, 40.0), (Ecc::Static, 60.0), (Ecc::Dynamic, 40.0), (Ecc::Dynamic, 60.0)];

/// Fig. 10's panels: file stem, eccentricity, whether vertical (F_uv; else F_ul), title and
/// caption. Each has one panel per speed.
const FIG10_PANELS: [(&str, Ecc, bool, &str, &str); 3] = [
    (
        "fig10a_longitudinal_static",
        Ecc::Static,
        false,
        "Fig. 10a  Longitudinal UEMF F_ul, ε_x = 0.4",
        "Fig. 10a: longitudinal UEMF under static ε_x = 0.4 at 40 and 60 km/h: the same pulse amplitude, faster pulses at 60 km/h.",
    ),
    (
        "fig10b_longitudinal_dynamic",
        Ecc::Dynamic,
        false,
        "Fig. 10b  Longitudinal UEMF F_ul, ε_x(D)",
        "Fig. 10b: longitudinal UEMF under ε_x(D): zero mean, and larger at the higher speed (more road excitation).",
    ),
    (
        "fig10c_vertical_dynamic",
        Ecc::Dynamic,
        true,
        "Fig. 10c  Vertical UEMF F_uv, ε_x(D)",
        "Fig. 10c: vertical UEMF F_uv (from ε_y) in the same runs.",
    ),
];

/// Writes Fig. 10's CSV into `tab` and its panels into `fig` from its runs (in the order of
/// [`FIG10`]); returns the paths written, the CSV first.
fn write_fig10(runs: &[SeriesRun], fig: &Path, tab: &Path) -> Result<Vec<PathBuf>> {
    let runs10: Vec<(Ecc, f64, &[Sample])> = FIG10.iter().zip(runs).map(|(&(e, v), run)| (e, v, &run.samples[..])).collect();
    let mut csv10 = String::from("eccentricity,v0 [km/h],t [s],f_ul [N],f_uv [N]\n");
    for (e, v, s) in &runs10 {
        for x in *s {
            let _ = writeln!(csv10, "{},{v},{},{},{}", e.label(), x.t, x.corner().outputs.motor.f_ul, x.corner().outputs.motor.f_uv);
        }
    }
    write_atomic(&tab.join("fig10_uemf.csv"), csv10.as_bytes())?;
    let mut files = vec![tab.join("fig10_uemf.csv")];
    for (stem, ecc, vertical, title, _) in FIG10_PANELS {
        // One panel per speed: the traces would hide each other on one axis.
        let panels: Vec<Chart> = runs10
            .iter()
            .filter(|(e, _, _)| *e == ecc)
            .map(|(_, v, s)| {
                let series = vec![Series::new(
                    "",
                    s.iter().map(|x| (x.t, if vertical { x.corner().outputs.motor.f_uv } else { x.corner().outputs.motor.f_ul })).collect(),
                )];
                Chart::new(format!("{v} km/h"), "time since brake onset [s]", if vertical { "F_uv [N]" } else { "F_ul [N]" }, series)
                    .legend(Legend::None)
            })
            .collect();
        files.extend(render_panels(title, &panels, 2, &fig.join(stem))?.iter().map(|f| fig.join(f)));
    }
    Ok(files)
}

/// Fig. 7's target slip λ* on dry cobblestone (Table 1).
const FIG7_TARGET: f64 = 0.40;

/// Fig. 7's panels: file stem and caption.
const FIG7_PANELS: [(&str, &str); 2] = [
    (
        "fig7a_braking_torque",
        "Fig. 7a: the hydraulic brake torque synthesised by the slip PID (Eq. 17), and the SRM's braking torque (scaled ×10 to be visible).",
    ),
    (
        "fig7b_slip_tracking",
        "Fig. 7b: the slip ratio tracks λ* = 0.40 (the final rise is the hand-over to plain braking below 0.5 m/s, E21).",
    ),
];

/// Writes Fig. 7's CSV into `tab` and its panels ([`FIG7_PANELS`]) into `fig`; returns the paths
/// written, the CSV first.
fn write_fig7(s7: &[Sample], fig: &Path, tab: &Path) -> Result<Vec<PathBuf>> {
    let target = FIG7_TARGET;
    let mut files = vec![tab.join(write_series_csv(
        &tab.join("fig7_braking_torque_and_slip.csv"),
        &["t [s]", "brake_torque_hyd [N*m]", "motor_torque [N*m]", "wheel_torque [N*m]", "slip [-]", "target_slip [-]"],
        s7.iter().map(|s| {
            vec![
                s.t,
                s.corner().state.hydraulic_torque,
                s.corner().outputs.motor.torque,
                s.corner().outputs.wheel_torque,
                s.corner().outputs.slip,
                target,
            ]
        }),
    )?)];
    let pts = |f: &dyn Fn(&Sample) -> f64| -> Vec<(f64, f64)> { s7.iter().map(|s| (s.t, f(s))).collect() };
    let charts = [
        Chart::new(
            "Fig. 7a  Braking torque, dry cobblestone, 40 km/h, ISO-A, traditional",
            "time since brake onset [s]",
            "torque on the wheel [N·m]",
            vec![
                Series::new("hydraulic brake T_b", pts(&|s| s.corner().outputs.brake_torque)),
                Series::new("SRM T_m × 10", pts(&|s| 10.0 * s.corner().outputs.motor.torque)),
            ],
        )
        .legend(Legend::LowerRight),
        Chart::new(
            "Fig. 7b  Slip ratio tracking, dry cobblestone, 40 km/h",
            "time since brake onset [s]",
            "slip ratio λ [–]",
            vec![Series::new("slip λ", pts(&|s| s.corner().outputs.slip)), Series::new("target λ* = 0.40", pts(&|_| target))],
        )
        .legend(Legend::LowerRight),
    ];
    for ((stem, _), chart) in FIG7_PANELS.iter().zip(&charts) {
        files.extend(render(chart, &fig.join(stem))?.iter().map(|f| fig.join(f)));
    }
    Ok(files)
}

/// Writes Fig. 11's CSV into `tab` and its figure into `fig` from the runs of [`FIG11`]; returns
/// the paths written, the CSV first.
fn write_fig11([t, d]: [&[Sample]; 2], fig: &Path, tab: &Path) -> Result<Vec<PathBuf>> {
    let n = t.len().min(d.len());
    let mut files = vec![tab.join(write_series_csv(
        &tab.join("fig11_sma.csv"),
        &["t [s]", "sma_traditional [m/s^2]", "sma_dvas [m/s^2]"],
        (0..n).map(|k| vec![t[k].t, t[k].body_outputs.sprung_accel, d[k].body_outputs.sprung_accel]),
    )?)];
    let chart = Chart::new(
        "Fig. 11  Sprung-mass acceleration, dry asphalt, 60 km/h, ISO-C",
        "time since brake onset [s]",
        "sprung-mass acceleration [m/s²]",
        vec![
            Series::new("traditional", t.iter().map(|s| (s.t, s.body_outputs.sprung_accel)).collect()),
            Series::new("DVAS", d.iter().map(|s| (s.t, s.body_outputs.sprung_accel)).collect()),
        ],
    );
    files.extend(render(&chart, &fig.join("fig11_sma"))?.iter().map(|f| fig.join(f)));
    Ok(files)
}

/// Writes the Floquet analysis over speed (one scan per [`FLOQUET_STRUCTURES`] over
/// [`floquet_speeds`]) as `stability_floquet.csv` into `tab` and its figure into `fig`; returns
/// the paths written, the CSV first.
fn write_floquet(floquet: &[Vec<iwmsim_core::Floquet>], fig: &Path, tab: &Path) -> Result<Vec<PathBuf>> {
    let speeds = floquet_speeds();
    let mut series = Vec::new();
    let mut csv = String::from("structure,v [km/h],multiplier [-],growth_rate [1/s]\n");
    for ((name, structure), f) in FLOQUET_STRUCTURES.iter().zip(floquet) {
        for (v, x) in speeds.iter().zip(f) {
            let _ = writeln!(csv, "{structure},{v},{},{}", x.multiplier, x.growth_rate);
        }
        series.push(Series::new(*name, speeds.iter().zip(f).map(|(v, x)| (*v, x.growth_rate)).collect()));
    }
    write_atomic(&tab.join("stability_floquet.csv"), csv.as_bytes())?;
    let mut files = vec![tab.join("stability_floquet.csv")];
    let chart = Chart::new(
        "Air-gap stability: Floquet growth rate at constant speed (> 0 unstable)",
        "speed [km/h]",
        "growth rate ln(ρ)/T [1/s]",
        series,
    );
    files.extend(render(&chart, &fig.join("stability_floquet"))?.iter().map(|f| fig.join(f)));
    Ok(files)
}

/// The configuration of a Fig. 10 run.
fn fig10_config(ecc: Ecc) -> Config {
    Config { dvas: false, class: "A", surface: "dry_asphalt", ecc }
}

/// The two configurations of Fig. 11 (dry asphalt, ISO-C, 60 km/h): traditional, then DVAS.
const FIG11: [Config; 2] = [
    Config { dvas: false, class: "C", surface: "dry_asphalt", ecc: Ecc::Zero },
    Config { dvas: true, class: "C", surface: "dry_asphalt", ecc: Ecc::Zero },
];

/// What the study computes that does not depend on the ensemble: it runs on the same worker
/// threads while the ensemble's cases do, so that neither leaves a core idle while the other
/// has work. Every value is the one computed on its own. If the ensemble is stopped, it stops
/// at the end of its current part.
struct Beside {
    /// The files of Fig. 3 (written), in the figures folder.
    fig3_files: Vec<String>,
    /// The Fig. 5 map.
    fig5: Vec<srm_map::MapCell>,
    /// Its files (written), in the figures folder.
    fig5_files: Vec<String>,
    /// Fig. 7's time series.
    fig7: SeriesRun,
    /// Its files (written): its CSV, then the panels of [`FIG7_PANELS`].
    fig7_files: Vec<PathBuf>,
    /// Fig. 10's, in the order of [`FIG10`] (their samples are in its files).
    fig10: Vec<SeriesRun>,
    /// Fig. 10's files (written): its CSV, then the panels of [`FIG10_PANELS`].
    fig10_files: Vec<PathBuf>,
    /// Fig. 11's, in the order of [`FIG11`].
    fig11: [SeriesRun; 2],
    /// Fig. 11's files (written): its CSV, then its figure.
    fig11_files: Vec<PathBuf>,
    /// The files of the Floquet analysis over speed of the traditional structure and the DVAS
    /// (written): its CSV, then its figure.
    floquet_files: Vec<PathBuf>,
    /// The parametric bands of the machine presets.
    machines: Vec<stability::MachineBands>,
    /// Their files (written).
    machines_files: Vec<PathBuf>,
}

/// The structures of the Floquet analysis over speed: name and `suspension.structure`.
const FLOQUET_STRUCTURES: [(&str, &str); 2] = [("traditional", "traditional"), ("DVAS", "dvas")];

/// The speeds of the Floquet analysis over speed \[km/h\].
fn floquet_speeds() -> Vec<f64> {
    (0..=120).map(|k| 20.0 + 0.5 * k as f64).collect()
}

/// The settings of the Fig. 5 map.
fn fig5_settings(settings: &Settings, default: &ResolvedScenario) -> srm_map::MapSettings {
    srm_map::MapSettings {
        speed_kmh: settings.fig5_speed_kmh,
        r_e: default.quarter_car.r_e,
        dt: 1e-5,
        warmup: 2,
        measure: 4,
        integrator: default.simulation.integrator,
    }
}

impl Beside {
    /// Computes it all, part by part, unless `stopped` is set before a part starts, and writes
    /// its files (those of Figs. 3, 5, 7, 10 and 11, the Floquet analysis over speed and the
    /// topology bands) into the folders `fig` and `tab`.
    fn compute(settings: &Settings, default: &ResolvedScenario, (fig, tab): (&Path, &Path), stopped: &AtomicBool) -> Result<Self> {
        let go = || if stopped.load(Ordering::Relaxed) { Err(Error::Interrupted) } else { Ok(()) };
        let topology = default.topology();
        let fig3_files = srm_map::write_fig3(&Magnetics::new(&default.motor.srm.magnetics, topology.n_r), fig, "")?;
        let scale = topology.pole_pitch_deg() / 60.0;
        let scaled = |grid: &[f64]| -> Vec<f64> { grid.iter().map(|a| a * scale).collect() };
        let map_settings = fig5_settings(settings, default);
        let fig5 = srm_map::fig5_map(&default.motor, map_settings, &scaled(&settings.fig5_on), &scaled(&settings.fig5_off));
        let fig5_files = srm_map::write_fig5(&fig5, map_settings, fig, "")?;
        go()?;
        // The seven time-series runs, in parallel.
        let fig11_run = |c: &Config| series_run(settings, &c.sets(60.0, 1), 1e-3, &format!("Fig. 11 ({})", structure_label(c.dvas)));
        let (fig7, (fig10, fig11)) = rayon::join(
            || series_run(settings, &FIG7.sets(40.0, 1), 1e-3, "Fig. 7"),
            || {
                rayon::join(
                    || {
                        FIG10
                            .par_iter()
                            .map(|&(e, v)| series_run(settings, &fig10_config(e).sets(v, 1), 1e-4, "Fig. 10"))
                            .collect::<Result<Vec<_>>>()
                    },
                    || rayon::join(|| fig11_run(&FIG11[0]), || fig11_run(&FIG11[1])),
                )
            },
        );
        let (fig7, fig10, fig11) = (fig7?, fig10?, [fig11.0?, fig11.1?]);
        let fig7_files = write_fig7(&fig7.samples, fig, tab)?;
        let fig10_files = write_fig10(&fig10, fig, tab)?;
        let fig11_files = write_fig11([&fig11[0].samples, &fig11[1].samples], fig, tab)?;
        go()?;
        let speeds = floquet_speeds();
        let floquet = FLOQUET_STRUCTURES
            .iter()
            .map(|(_, structure)| {
                let sim = scenario_file::resolve(
                    &settings.source,
                    &[settings.base.clone(), vec![Override::new("suspension.structure", *structure)]].concat(),
                )?
                .build()
                .map_err(|error| Error::Scenario { origin: format!("the {structure} structure"), error })?;
                speeds
                    .par_iter()
                    .map(|v| {
                        sim.floquet(v / 3.6).ok_or_else(|| Error::Input("the study's scenario has no motor (motor.enabled = false)".into()))
                    })
                    .collect::<Result<Vec<_>>>()
            })
            .collect::<Result<Vec<_>>>()?;
        let floquet_files = write_floquet(&floquet, fig, tab)?;
        go()?;
        let machines = stability::topology_bands(&settings.base, (5.0, 220.0, settings.topology_step_kmh))?;
        let machines_files = stability::write_topology_bands(&machines, tab, fig)?;
        Ok(Self {
            fig3_files,
            fig5,
            fig5_files,
            fig7,
            fig7_files,
            fig10,
            fig10_files,
            fig11,
            fig11_files,
            floquet_files,
            machines,
            machines_files,
        })
    }
}

fn write_series_csv(path: &Path, header: &[&str], rows: impl Iterator<Item = Vec<f64>>) -> Result<String> {
    let mut text = header.join(",");
    text.push('\n');
    for r in rows {
        let cells: Vec<String> = r.iter().map(|x| x.to_string()).collect();
        text.push_str(&cells.join(","));
        text.push('\n');
    }
    write_atomic(path, text.as_bytes())?;
    Ok(path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default())
}

/// What the index page shows, in order.
enum Item {
    Heading(String),
    Figure { file: String, caption: String },
    Table { markdown: String },
    Text(String),
}

/// `iwmsim paper`.
/// What [`run`] did.
#[derive(Debug, Clone)]
pub struct PaperReport {
    /// Ensemble runs (configurations × speeds × seeds).
    pub runs: usize,
    /// Road seeds per configuration.
    pub seeds: u64,
    /// Every table and figure written.
    pub files: Vec<PathBuf>,
    /// The failed runs, described (left out of the statistics and listed on the index page).
    pub failures: Vec<String>,
    /// What the failures mean, in a sentence (None without failures).
    pub failure_summary: Option<String>,
    /// The index page.
    pub index: PathBuf,
    /// Wall time \[s\].
    pub wall_time_s: f64,
}

/// Regenerates the paper's study into `out` on `jobs` threads (all cores if None), telling
/// `progress` of each finished ensemble run.
pub fn run(out: &Path, settings: &Settings, jobs: Option<usize>, progress: Progress<'_>) -> Result<PaperReport> {
    if settings.seeds == 0 {
        return Err(Error::Input("invalid --seeds 0: expected at least 1 road seed".into()));
    }
    // One pool of `jobs` workers runs every part of the study.
    sweep::worker_pool(jobs)?.install(|| study(out, settings, progress))
}

/// [`run`] on the current worker pool.
fn study(out: &Path, settings: &Settings, progress: Progress<'_>) -> Result<PaperReport> {
    let started = Instant::now();
    let fig = out.join("figures");
    let tab = out.join("tables");
    for d in [&fig, &tab] {
        std::fs::create_dir_all(d).io("create", d)?;
    }
    let mut items = Vec::new();
    let mut files: Vec<PathBuf> = Vec::new();

    // ---- the ensemble (Figs. 8–9, Tables 3–5), and beside it what does not depend on it
    let default = scenario_file::resolve(&settings.source, &settings.base)?;
    let (runs, cases) = ensemble_cases(&configs(), &settings.speeds, settings.seeds, &settings.base);
    let stopped = AtomicBool::new(false);
    let watched = |done, total| {
        let go_on = progress(done, total);
        if !go_on {
            stopped.store(true, Ordering::Relaxed);
        }
        go_on
    };
    let (results, beside) = rayon::join(
        || sweep::run_all_here(&settings.source, &runs, &out.join("runs"), false, &watched),
        || Beside::compute(settings, &default, (&fig, &tab), &stopped),
    );
    let results = results?;
    sweep::write_results(&out.join("runs/results.csv"), &runs, &results)?;
    let beside = beside?;
    let ens = Ensemble { cases, results };
    let mut failures = ens.failures();

    // ---- Fig. 3 and Fig. 5
    items.push(Item::Heading("Fig. 3 — SRM static characteristics".into()));
    let topology = default.topology();
    let machine = format!(
        "the {}/{} machine ({} phases{})",
        topology.stator_poles,
        topology.rotor_poles,
        topology.phases,
        if topology.is_paper() { ", the paper's" } else { "" }
    );
    for (stem, caption) in [
        (
            "fig3a_flux_linkage",
            format!(
                "Fig. 3a: flux linkage against current at the unaligned (0°), midway ({}°) and aligned ({}°) positions of {machine} (Eq. 9 with the docs/MODEL.md §0.2 polynomials).",
                90.0 / topology.n_r,
                180.0 / topology.n_r
            ),
        ),
        ("fig3b_inductance", "Fig. 3b: secant phase inductance ψ/i against rotor angle for 5–25 A.".into()),
        (
            "fig3c_static_torque",
            "Fig. 3c: static phase torque T = ∂W′/∂θ against rotor angle: motoring from unaligned to aligned, braking after.".into(),
        ),
    ] {
        items.push(Item::Figure { file: format!("figures/{stem}.png"), caption });
    }
    files.extend(beside.fig3_files.iter().map(|f| fig.join(f)));
    let cells = beside.fig5;
    files.extend(beside.fig5_files.iter().map(|f| fig.join(f)));
    let best = cells
        .iter()
        .min_by(|a, b| a.stats.mean.total_cmp(&b.stats.mean))
        .ok_or_else(|| Error::Input("the Fig. 5 grid is empty: give at least one theta_on and one theta_off".into()))?;
    items.push(Item::Heading("Fig. 5 — θ_on / θ_off braking-torque map".into()));
    items.push(Item::Figure {
        file: "figures/fig5a_mean_braking_torque.png".into(),
        caption: format!(
            "Fig. 5a: mean braking torque T_b-mean over θ_on, one line per θ_off, at {} km/h under current chopping at {} A. Strongest: θ_on {}°, θ_off {}° ({:.2} N·m).",
            settings.fig5_speed_kmh,
            trimmed(default.motor.control.current_limit),
            trimmed(best.theta_on_deg),
            trimmed(best.theta_off_deg),
            best.stats.mean
        ),
    });
    items.push(Item::Figure {
        file: "figures/fig5b_braking_torque_std.png".into(),
        caption: "Fig. 5b: its standard deviation T_b-std (ripple).".into(),
    });

    // ---- Fig. 7: braking torque and slip tracking, dry cobblestone, 40 km/h
    // Its files were written beside the ensemble.
    beside.fig7.take(&mut failures);
    files.extend(beside.fig7_files);
    items.push(Item::Heading("Fig. 7 — braking torque and slip tracking (dry cobblestone, 40 km/h)".into()));
    for (stem, caption) in FIG7_PANELS {
        items.push(Item::Figure { file: format!("figures/{stem}.png"), caption: caption.into() });
    }

    // ---- Figs. 8–9 and the braking table
    items.push(Item::Heading("Figs. 8–9 — braking distance and duration (ISO-A)".into()));
    let mut md = String::from(
        "| surface | eccentricity | v0 [km/h] | S_bra [m] | ΔS vs ε_x = 0 | t_bra [s] | Δt vs ε_x = 0 | mean F_ul [N] |\n|---|---|---|---|---|---|---|---|\n",
    );
    let mut csv = String::from(
        "surface,eccentricity,v0 [km/h],S_bra mean [m],S_bra std [m],S_bra seed1 [m],t_bra mean [s],t_bra std [s],t_bra seed1 [s],dS [-],dt [-],F_ul mean [N]\n",
    );
    let mut incr = Vec::new();
    for surface in ["dry_asphalt", "dry_cobblestone"] {
        for ecc in Ecc::ALL {
            let c = Config { dvas: false, class: "A", surface, ecc };
            let z = Config { ecc: Ecc::Zero, ..c };
            let (mut ds_sum, mut dt_sum) = (0.0, 0.0);
            for &v in &settings.speeds {
                let (s, t, f) = (
                    ens.stat(&c, v, metric::BRAKING_DISTANCE),
                    ens.stat(&c, v, metric::BRAKING_DURATION),
                    ens.stat(&c, v, metric::UEMF_LONGITUDINAL_MEAN),
                );
                let (s0, t0) = (ens.stat(&z, v, metric::BRAKING_DISTANCE), ens.stat(&z, v, metric::BRAKING_DURATION));
                let (ds, dt) = (s.mean / s0.mean - 1.0, t.mean / t0.mean - 1.0);
                ds_sum += ds;
                dt_sum += dt;
                let _ = writeln!(
                    md,
                    "| {} | {} | {v} | {} | {:+.1} % | {} | {:+.1} % | {:.0} |",
                    surface.replace('_', " "),
                    ecc.label(),
                    s.md(1.0, 3),
                    100.0 * ds,
                    t.md(1.0, 3),
                    100.0 * dt,
                    f.mean
                );
                let _ = writeln!(
                    csv,
                    "{surface},{},{v},{},{},{},{},{},{},{ds},{dt},{}",
                    ecc.label(),
                    s.mean,
                    s.std,
                    s.first,
                    t.mean,
                    t.std,
                    t.first,
                    f.mean
                );
            }
            let n = settings.speeds.len() as f64;
            incr.push((surface, ecc, ds_sum / n, dt_sum / n));
        }
    }
    write_atomic(&tab.join("fig8_9_braking.csv"), csv.as_bytes())?;
    write_atomic(&tab.join("fig8_9_braking.md"), md.as_bytes())?;
    files.push(tab.join("fig8_9_braking.csv"));
    files.push(tab.join("fig8_9_braking.md"));
    for (stem, metric, title, ylabel) in [
        (
            "fig8_braking_distance",
            metric::BRAKING_DISTANCE,
            "Fig. 8  Braking distance, ISO-A (mean over seeds)",
            "braking distance S_bra [m]",
        ),
        (
            "fig9_braking_duration",
            metric::BRAKING_DURATION,
            "Fig. 9  Braking duration, ISO-A (mean over seeds)",
            "braking duration t_bra [s]",
        ),
    ] {
        let mut series = Vec::new();
        for surface in ["dry_asphalt", "dry_cobblestone"] {
            for ecc in Ecc::ALL {
                let c = Config { dvas: false, class: "A", surface, ecc };
                let stats: Vec<_> = settings.speeds.iter().map(|&v| (v, ens.stat(&c, v, metric))).collect();
                let pts = stats.iter().map(|(v, st)| (*v, st.mean)).collect();
                let errors = stats.iter().map(|(_, st)| st.std).collect();
                series.push(Series::new(format!("{}, {}", surface.replace("dry_", ""), ecc.symbol()), pts).with_errors(errors));
            }
        }
        let chart = Chart::new(title, "initial speed v₀ [km/h]", ylabel, series).legend(Legend::UpperLeft).markers(true);
        files.extend(render(&chart, &fig.join(stem))?.iter().map(|f| fig.join(f)));
        items.push(Item::Figure {
            file: format!("figures/{stem}.png"),
            caption: format!(
                "{}: dry asphalt and dry cobblestone, ε_x ∈ {{0, ε_x(D), 0.4}}, traditional structure, mean over {} road seeds.",
                &title[..6],
                settings.seeds
            ),
        });
    }
    let mut summary =
        String::from("| surface | eccentricity | mean ΔS_bra (ours) | paper | mean Δt_bra (ours) | paper |\n|---|---|---|---|---|---|\n");
    for (surface, ecc, ds, dt) in &incr {
        if *ecc == Ecc::Zero {
            continue;
        }
        let (ps, pt) = match (*surface, ecc) {
            ("dry_asphalt", Ecc::Static) => ("+24 %", "+26 %"),
            ("dry_cobblestone", Ecc::Static) => ("+18 %", "+23 %"),
            _ => ("≈ 0", "≈ 0"),
        };
        let _ = writeln!(
            summary,
            "| {} | {} | {:+.1} % | {ps} | {:+.1} % | {pt} |",
            surface.replace('_', " "),
            ecc.label(),
            100.0 * ds,
            100.0 * dt
        );
    }
    write_atomic(&tab.join("eccentricity_effect.md"), summary.as_bytes())?;
    files.push(tab.join("eccentricity_effect.md"));
    items.push(Item::Text(format!(
        "Effect of eccentricity on the stop, averaged over {} km/h (k_u = 0.643 was calibrated on the dry-asphalt ΔS_bra; every other cell is a prediction):",
        settings.speeds.iter().map(|v| format!("{v}")).collect::<Vec<_>>().join(", ")
    )));
    items.push(Item::Table { markdown: summary });
    items.push(Item::Text(format!("Per speed. {}", stat_caption(settings.seeds))));
    items.push(Item::Table { markdown: md });

    // ---- Fig. 10: UEMF at 40 and 60 km/h
    items.push(Item::Heading("Fig. 10 — longitudinal and vertical UEMF (ISO-A, dry asphalt)".into()));
    for run in beside.fig10 {
        failures.extend(run.failure);
    }
    files.extend(beside.fig10_files);
    for (stem, _, _, _, caption) in FIG10_PANELS {
        items.push(Item::Figure { file: format!("figures/{stem}.png"), caption: caption.into() });
    }

    // ---- Tables 3, 4, 5
    items.push(Item::Heading("Tables 3–5 — vertical responses".into()));
    let ride = |title: &str,
                parts: &[(&str, Config, Option<usize>)],
                with_braking: bool,
                stem: &str,
                files: &mut Vec<PathBuf>,
                items: &mut Vec<Item>|
     -> Result<()> {
        let mut md = String::new();
        let mut csv = String::from("part,configuration,v0 [km/h],n_seeds");
        for (m, unit) in [("S_bra", "m"), ("t_bra", "s"), ("SMA", "m/s^2"), ("RS", "mm"), ("TD", "mm")] {
            let _ = write!(csv, ",{m} mean [{unit}],{m} std [{unit}],{m} seed1 [{unit}]");
        }
        csv.push_str(",SMA paper [m/s^2],RS paper [mm],TD paper [mm]\n");
        for (part, config, paper) in parts {
            let _ = writeln!(md, "\n**({part}) {}**\n", config.describe());
            if with_braking {
                md.push_str("| v0 [km/h] | S_bra [m] | t_bra [s] | SMA [m/s²] | RS [mm] | TD [mm] |\n|---|---|---|---|---|---|\n");
            } else {
                md.push_str("| v0 [km/h] | SMA [m/s²] | RS [mm] | TD [mm] | paper SMA / RS / TD |\n|---|---|---|---|---|\n");
            }
            for &v in &settings.speeds {
                let st = |m: metric::Of| ens.stat(config, v, m);
                let (s, t, a, r, d) = (
                    st(metric::BRAKING_DISTANCE),
                    st(metric::BRAKING_DURATION),
                    st(metric::SMA_RMS),
                    st(metric::RS_RMS),
                    st(metric::TD_RMS),
                );
                let p = paper.and_then(|k| paper_table3(k, v));
                if with_braking {
                    let _ = writeln!(
                        md,
                        "| {v} | {} | {} | {} | {} | {} |",
                        s.md(1.0, 3),
                        t.md(1.0, 3),
                        a.md(1.0, 3),
                        r.md(1e3, 2),
                        d.md(1e3, 2)
                    );
                } else {
                    let ptxt = p.map_or("–".to_string(), |p| format!("{} / {} / {}", p[0], p[1], p[2]));
                    let _ = writeln!(md, "| {v} | {} | {} | {} | {ptxt} |", a.md(1.0, 3), r.md(1e3, 2), d.md(1e3, 2));
                }
                let _ = write!(csv, "{part},{},{v},{}", config.describe().replace(',', ";"), a.n);
                for (x, scale) in [(s, 1.0), (t, 1.0), (a, 1.0), (r, 1e3), (d, 1e3)] {
                    let _ = write!(csv, ",{},{},{}", x.mean * scale, x.std * scale, x.first * scale);
                }
                match p {
                    Some(p) => {
                        let _ = writeln!(csv, ",{},{},{}", p[0], p[1], p[2]);
                    }
                    None => csv.push_str(",,,\n"),
                }
            }
        }
        write_atomic(&tab.join(format!("{stem}.csv")), csv.as_bytes())?;
        write_atomic(&tab.join(format!("{stem}.md")), md.as_bytes())?;
        files.push(tab.join(format!("{stem}.csv")));
        files.push(tab.join(format!("{stem}.md")));
        items.push(Item::Text(format!("{title} {}", stat_caption(settings.seeds))));
        items.push(Item::Table { markdown: md });
        Ok(())
    };
    let t = |surface, class, ecc| Config { dvas: false, class, surface, ecc };
    ride(
        "**Table 3** — traditional structure, dry asphalt, RMS over the braking window.",
        &[
            ("a", t("dry_asphalt", "A", Ecc::Zero), Some(0)),
            ("b", t("dry_asphalt", "A", Ecc::Dynamic), Some(1)),
            ("c", t("dry_asphalt", "A", Ecc::Static), Some(2)),
            ("d", t("dry_asphalt", "C", Ecc::Zero), Some(3)),
        ],
        false,
        "table3_traditional_dry_asphalt",
        &mut files,
        &mut items,
    )?;
    ride(
        "**Table 4** — traditional structure, dry cobblestone (the paper's numbers were lost in its text extraction).",
        &[
            ("a", t("dry_cobblestone", "A", Ecc::Zero), None),
            ("b", t("dry_cobblestone", "A", Ecc::Dynamic), None),
            ("c", t("dry_cobblestone", "A", Ecc::Static), None),
        ],
        false,
        "table4_traditional_dry_cobblestone",
        &mut files,
        &mut items,
    )?;
    let d = |ecc| Config { dvas: true, class: "C", surface: "dry_asphalt", ecc };
    ride(
        "**Table 5** — DVAS, ISO-C, dry asphalt, with the braking distance and duration (compare part a with Table 3d; the paper's numbers were lost).",
        &[
            ("a", d(Ecc::Zero), None),
            ("b", d(Ecc::Dynamic), None),
            ("c", d(Ecc::Static), None),
            ("3d", t("dry_asphalt", "C", Ecc::Zero), None),
        ],
        true,
        "table5_dvas_iso_c",
        &mut files,
        &mut items,
    )?;

    // ---- Fig. 11: SMA, traditional vs DVAS, dry asphalt, 60 km/h (its files written beside
    // the ensemble)
    for run in beside.fig11 {
        run.take(&mut failures);
    }
    files.extend(beside.fig11_files);
    items.push(Item::Heading("Fig. 11 — SMA, traditional against DVAS".into()));
    items.push(Item::Figure {
        file: "figures/fig11_sma.png".into(),
        caption: "Fig. 11: sprung-mass acceleration from the brake onset to the stop, same road (seed 1), traditional against DVAS.".into(),
    });

    // ---- Beyond the paper: Floquet stability of the air gap over speed (docs/MODEL.md §11; its
    // files written beside the ensemble)
    files.extend(beside.floquet_files);
    items.push(Item::Heading("Beyond the paper — air-gap stability over speed".into()));
    items.push(Item::Figure {
        file: "figures/stability_floquet.png".into(),
        caption: format!(
            "Floquet growth rate of a small stator–rotor offset under the commutated UEMF at constant speed (docs/MODEL.md §11), both structures with {machine}{}.",
            if topology.is_paper() && settings.base.is_empty() {
                ": the traditional structure has one weak band near 65 km/h; the DVAS none"
            } else {
                ""
            }
        ),
    });

    // ---- Beyond the paper: the machine topology moves the parametric bands
    let machines = beside.machines;
    files.extend(beside.machines_files);
    let described: Vec<String> = machines
        .iter()
        .map(|m| {
            let bands: Vec<String> =
                m.scan.bands.iter().map(|(a, b, _)| if a == b { format!("{a}") } else { format!("{a}–{b}") }).collect();
            format!(
                "{} (m·N_r = {}, f_b = {:.0} Hz, predicted {:.0} km/h): {}",
                m.machine,
                m.strokes_per_rev,
                m.bearing_hz,
                m.predicted_kmh,
                if bands.is_empty() { "no band".to_string() } else { format!("bands at {} km/h", bands.join(", ")) }
            )
        })
        .collect();
    items.push(Item::Heading("Beyond the paper — the machine topology moves the parametric bands".into()));
    items.push(Item::Figure {
        file: "figures/topology_bands.png".into(),
        caption: format!(
            "Floquet growth rate against speed for the four machine presets (the paper's machine rescaled to 6/4, 10/8 and 12/8 at equal rating; docs/MODEL.md §11), traditional structure with the bearing damping off so that the bands show. The UEMF stiffness is commutated m·N_r times per revolution; the principal band of the bearing mode f_b sits where m·N_r·f_rot = 2 f_b (markers at zero growth; the UEMF's softening of the bearing puts it a few km/h below). {}.",
            described.join("; ")
        ),
    });

    // ---- Beyond the paper: the motor driving at cruise
    let cruise_runs = match &settings.cruise {
        Some(study) => cruise::run(out, settings, study, progress, &mut items, &mut files, &mut failures)?,
        None => 0,
    };
    let series_runs = SERIES_RUNS + if settings.cruise.is_some() { CRUISE_SERIES_RUNS } else { 0 };
    let all_runs = ens.results.len() + cruise_runs;

    // ---- index
    let overrides = if settings.base.is_empty() {
        String::new()
    } else {
        format!(" Overrides applied to every run: `{}`.", settings.base.iter().map(|o| o.to_string()).collect::<Vec<_>>().join("`, `"))
    };
    let mut index = format!(
        "# iwmsim: the paper's study\n\nRegenerated by `iwmsim paper` (iwmsim {}), {} road seeds, speeds {} km/h. {}{overrides} Discussion against the paper: docs/VALIDATION.md.\n\n{}\n",
        env!("CARGO_PKG_VERSION"),
        settings.seeds,
        settings.speeds.iter().map(|v| format!("{v}")).collect::<Vec<_>>().join(", "),
        stat_caption(settings.seeds),
        model_choices(&default),
    );
    if !failures.is_empty() {
        let _ = writeln!(index, "\n**{}**\n", failure_sentence(failures.len(), all_runs + series_runs, &failures));
        for f in &failures {
            let _ = writeln!(index, "- {f}");
        }
    }
    for item in &items {
        match item {
            Item::Heading(h) => {
                let _ = writeln!(index, "\n## {h}\n");
            }
            Item::Figure { file, caption } => {
                let (svg, pdf) = (file.replace(".png", ".svg"), file.replace(".png", ".pdf"));
                let _ = writeln!(index, "![{caption}]({file})\n\n*{caption}* ([SVG]({svg}), [PDF]({pdf}))\n");
            }
            Item::Table { markdown } => {
                let _ = writeln!(index, "{markdown}");
            }
            Item::Text(t) => {
                let _ = writeln!(index, "{t}\n");
            }
        }
    }
    // The data behind the figures and tables.
    let mut data: Vec<String> = files
        .iter()
        .filter_map(|f| f.strip_prefix(out).ok())
        .map(|f| f.to_string_lossy().replace('\\', "/"))
        .filter(|f| f.ends_with(".csv"))
        .collect();
    data.sort();
    data.dedup();
    index.push_str("\n## Data\n\nEvery number above, as CSV (`--format parquet` or `mat` adds those beside them):\n\n");
    for f in &data {
        let _ = writeln!(index, "- [{f}]({f})");
    }
    write_atomic(&out.join("index.md"), index.as_bytes())?;
    write_atomic(&out.join("index.html"), crate::html::page("iwmsim: the paper's study", &index).as_bytes())?;
    Ok(PaperReport {
        runs: all_runs,
        seeds: settings.seeds,
        files,
        failure_summary: (!failures.is_empty()).then(|| failure_sentence(failures.len(), all_runs + series_runs, &failures)),
        failures,
        index: out.join("index.md"),
        wall_time_s: started.elapsed().as_secs_f64(),
    })
}

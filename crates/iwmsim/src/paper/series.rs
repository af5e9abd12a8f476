//! What the study computes beside its ensemble: the time-series runs of Figs. 7, 10 and 11, the
//! Fig. 3 characteristics and the Fig. 5 map, the Floquet analysis over speed and the topology
//! bands, each with its CSV and figures.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

use iwmsim_core::motor::srm::Magnetics;
use iwmsim_core::{ResolvedScenario, Sample, VecRecorder};
use rayon::prelude::*;

use super::{Config, Ecc, Settings, structure_label};
use crate::error::{Error, Result};
use crate::overrides::Override;
use crate::plot::{Chart, Legend, Series, render, render_panels};
use crate::scenario_file;
use crate::srm_map;
use crate::stability;
use crate::write::write_atomic;

/// A time-series run of the default scenario with `base` and `sets`, recorded every
/// `interval` seconds. A run that fails (the air gap closed) keeps its samples up to the
/// failure, and a line saying so (`what` names the figure).
pub(super) fn series_run(settings: &Settings, sets: &[Override], interval: f64, what: &str) -> Result<SeriesRun> {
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
pub(super) struct SeriesRun {
    pub(super) samples: Vec<Sample>,
    pub(super) failure: Option<String>,
}

impl SeriesRun {
    /// The samples, with the failure (if any) added to `failures`.
    pub(super) fn take(self, failures: &mut Vec<String>) -> Vec<Sample> {
        failures.extend(self.failure);
        self.samples
    }
}

/// The configuration of Fig. 7, 40 km/h on dry cobblestone.
pub(super) const FIG7: Config = Config { dvas: false, class: "A", surface: "dry_cobblestone", ecc: Ecc::Zero };

/// The eccentricities and speeds of Fig. 10's four runs (ISO-A, dry asphalt).
pub(super) const FIG10: [(Ecc, f64); 4] = [(Ecc::Static, 40.0), (Ecc::Static, 60.0), (Ecc::Dynamic, 40.0), (Ecc::Dynamic, 60.0)];

/// Fig. 10's panels: file stem, eccentricity, whether vertical (F_uv; else F_ul), title and
/// caption. Each has one panel per speed.
pub(super) const FIG10_PANELS: [(&str, Ecc, bool, &str, &str); 3] = [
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
pub(super) fn write_fig10(runs: &[SeriesRun], fig: &Path, tab: &Path) -> Result<Vec<PathBuf>> {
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
pub(super) const FIG7_TARGET: f64 = 0.40;

/// Fig. 7's panels: file stem and caption.
pub(super) const FIG7_PANELS: [(&str, &str); 2] = [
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
pub(super) fn write_fig7(s7: &[Sample], fig: &Path, tab: &Path) -> Result<Vec<PathBuf>> {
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
pub(super) fn write_fig11([t, d]: [&[Sample]; 2], fig: &Path, tab: &Path) -> Result<Vec<PathBuf>> {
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
pub(super) fn write_floquet(floquet: &[Vec<iwmsim_core::Floquet>], fig: &Path, tab: &Path) -> Result<Vec<PathBuf>> {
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
pub(super) fn fig10_config(ecc: Ecc) -> Config {
    Config { dvas: false, class: "A", surface: "dry_asphalt", ecc }
}

/// The two configurations of Fig. 11 (dry asphalt, ISO-C, 60 km/h): traditional, then DVAS.
pub(super) const FIG11: [Config; 2] = [
    Config { dvas: false, class: "C", surface: "dry_asphalt", ecc: Ecc::Zero },
    Config { dvas: true, class: "C", surface: "dry_asphalt", ecc: Ecc::Zero },
];

/// What the study computes that does not depend on the ensemble: it runs on the same worker
/// threads while the ensemble's cases do, so that neither leaves a core idle while the other
/// has work. Every value is the one computed on its own. If the ensemble is stopped, it stops
/// at the end of its current part.
pub(super) struct Beside {
    /// The files of Fig. 3 (written), in the figures folder.
    pub(super) fig3_files: Vec<String>,
    /// The Fig. 5 map.
    pub(super) fig5: Vec<srm_map::MapCell>,
    /// Its files (written), in the figures folder.
    pub(super) fig5_files: Vec<String>,
    /// Fig. 7's time series.
    pub(super) fig7: SeriesRun,
    /// Its files (written): its CSV, then the panels of [`FIG7_PANELS`].
    pub(super) fig7_files: Vec<PathBuf>,
    /// Fig. 10's, in the order of [`FIG10`] (their samples are in its files).
    pub(super) fig10: Vec<SeriesRun>,
    /// Fig. 10's files (written): its CSV, then the panels of [`FIG10_PANELS`].
    pub(super) fig10_files: Vec<PathBuf>,
    /// Fig. 11's, in the order of [`FIG11`].
    pub(super) fig11: [SeriesRun; 2],
    /// Fig. 11's files (written): its CSV, then its figure.
    pub(super) fig11_files: Vec<PathBuf>,
    /// The files of the Floquet analysis over speed of the traditional structure and the DVAS
    /// (written): its CSV, then its figure.
    pub(super) floquet_files: Vec<PathBuf>,
    /// The parametric bands of the machine presets.
    pub(super) machines: Vec<stability::MachineBands>,
    /// Their files (written).
    pub(super) machines_files: Vec<PathBuf>,
}

/// The structures of the Floquet analysis over speed: name and `suspension.structure`.
pub(super) const FLOQUET_STRUCTURES: [(&str, &str); 2] = [("traditional", "traditional"), ("DVAS", "dvas")];

/// The speeds of the Floquet analysis over speed \[km/h\].
pub(super) fn floquet_speeds() -> Vec<f64> {
    (0..=120).map(|k| 20.0 + 0.5 * k as f64).collect()
}

/// The settings of the Fig. 5 map.
pub(super) fn fig5_settings(settings: &Settings, default: &ResolvedScenario) -> srm_map::MapSettings {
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
    pub(super) fn compute(
        settings: &Settings,
        default: &ResolvedScenario,
        (fig, tab): (&Path, &Path),
        stopped: &AtomicBool,
    ) -> Result<Self> {
        let go = || if stopped.load(Ordering::Relaxed) { Err(Error::Interrupted) } else { Ok(()) };
        let topology = default.topology();
        let fig3_files =
            srm_map::write_fig3(&Magnetics::new(&default.motor.srm.magnetics, topology.n_r), default.motor.control.current_limit, fig, "")?;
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

pub(super) fn write_series_csv(path: &Path, header: &[&str], rows: impl Iterator<Item = Vec<f64>>) -> Result<String> {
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

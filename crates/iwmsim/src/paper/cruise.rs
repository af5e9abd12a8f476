//! `iwmsim paper --extended`: the driven cruise beside the paper's braking study (docs/MODEL.md
//! §13). Both structures cruise with the motor driving at each speed and road seed, with the
//! paper's three eccentricity cases; the report gets the ride RMS, the UEMF, the bearing load and
//! the energy per km against speed, and the vertical UEMF spectrum.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use iwmsim_core::motor::srm::LongitudinalUemf;

use super::{
    Config, Ecc, Ensemble, Item, Settings, Stat, ensemble_cases, metric, series_run, stat_caption, stat_header, structure_label, trimmed,
};
use crate::error::Result;
use crate::overrides::Override;
use crate::plot::{Chart, Legend, Series, render, render_panels};
use crate::scenario_file;
use crate::spectrum;
use crate::sweep::{self, Progress};
use crate::write::write_atomic;

/// Settings of the driven-cruise study.
#[derive(Debug, Clone, PartialEq)]
pub struct CruiseStudy {
    /// Cruise speeds \[km/h\].
    pub speeds: Vec<f64>,
    /// Length of each cruise window \[s\].
    pub duration_s: f64,
    /// The constant-speed lead-in before each window, the motor idle \[s\].
    pub lead_in_s: f64,
    /// Speed of the vertical-UEMF spectrum \[km/h\].
    pub spectrum_speed_kmh: f64,
}

impl CruiseStudy {
    /// The full study: 20–70 km/h in 10 km/h steps (the paper's machine holds about 75 km/h on
    /// the flat), 5 s windows after the study's 2 s lead-in, the spectrum at 60 km/h.
    pub fn full() -> Self {
        Self { speeds: vec![20.0, 30.0, 40.0, 50.0, 60.0, 70.0], duration_s: 5.0, lead_in_s: 2.0, spectrum_speed_kmh: 60.0 }
    }

    /// A reduced study for tests: 20 and 40 km/h, 1.5 s windows after a 0.5 s lead-in.
    pub fn quick() -> Self {
        Self { speeds: vec![20.0, 40.0], duration_s: 1.5, lead_in_s: 0.5, spectrum_speed_kmh: 40.0 }
    }

    /// The cruise's own settings, applied before the study's overrides (so `--set` can change
    /// them, e.g. `motor.longitudinal_uemf = "paper"`).
    fn sets(&self) -> Vec<Override> {
        vec![
            Override::new("manoeuvre.kind", "cruise"),
            Override::new("manoeuvre.duration_s", self.duration_s),
            Override::new("manoeuvre.lead_in_s", self.lead_in_s),
            Override::new("brake.controller.kind", "none"),
            Override::new("motor.mode", "drive"),
            Override::new("motor.longitudinal_uemf", "none"),
        ]
    }
}

/// Both structures on the same road: ISO-A, where the traditional structure's air gap survives a
/// driven cruise (on ISO-B and C it closes, docs/MODEL.md §13).
fn configs() -> Vec<Config> {
    let mut v = Vec::new();
    for dvas in [false, true] {
        for ecc in Ecc::ALL {
            v.push(Config { dvas, class: "A", surface: "dry_asphalt", ecc });
        }
    }
    v
}

/// The metrics of the cruise table: key, column name, unit, scale, digits in Markdown.
const METRICS: [(metric::Of, &str, &str, f64, usize); 11] = [
    (metric::SMA_RMS, "SMA", "m/s^2", 1.0, 3),
    (metric::RS_RMS, "RS", "mm", 1e3, 2),
    (metric::TD_RMS, "TD", "mm", 1e3, 3),
    (metric::UEMF_VERTICAL_RMS, "F_uv RMS", "N", 1.0, 1),
    (metric::UEMF_VERTICAL_PEAK, "F_uv peak", "N", 1.0, 0),
    (metric::UEMF_LONGITUDINAL_RMS, "F_ul RMS", "N", 1.0, 1),
    (metric::BEARING_FORCE_RMS, "bearing RMS", "N", 1.0, 1),
    (metric::BEARING_FORCE_PEAK, "bearing peak", "N", 1.0, 0),
    (metric::MOTOR_TORQUE_MEAN, "T_m mean", "N*m", 1.0, 2),
    (metric::ENERGY_PER_KM, "energy", "Wh/km", 1.0, 2),
    (metric::MOTOR_EFFICIENCY, "efficiency", "-", 1.0, 3),
];

/// Runs the cruise study into `out` (its runs under `runs-cruise/`), adding its tables and
/// figures to `files` and its section to `items`; returns the number of ensemble runs.
#[allow(clippy::too_many_arguments)]
pub(super) fn run(
    out: &Path,
    settings: &Settings,
    study: &CruiseStudy,
    progress: Progress<'_>,
    items: &mut Vec<Item>,
    files: &mut Vec<PathBuf>,
    failures: &mut Vec<String>,
) -> Result<usize> {
    let (fig, tab) = (out.join("figures"), out.join("tables"));
    let own = study.sets();
    let (runs, cases) = ensemble_cases(&configs(), &study.speeds, settings.seeds, &[own.clone(), settings.base.clone()].concat());
    let dir = out.join("runs-cruise");
    let results = sweep::run_all_here(&settings.source, &runs, &dir, false, progress)?;
    sweep::write_results(&dir.join("results.csv"), &runs, &results)?;
    let flagged: Vec<String> = cases
        .iter()
        .zip(&results)
        .filter(|(_, r)| r.ok() && !r.warnings.is_empty())
        .map(|((c, v, s), r)| format!("{} at {v} km/h, seed {s}: {}", c.describe(), r.warning_codes().join(", ")))
        .collect();
    let ens = Ensemble { cases, results };
    failures.extend(ens.failures().into_iter().map(|f| format!("driven cruise, {f}")));
    let n_runs = ens.results.len();

    // ---- the table
    let resolved = scenario_file::resolve(&settings.source, &[own.clone(), settings.base.clone()].concat())?;
    let mut csv = stat_header("structure,eccentricity,v [km/h],n_seeds", METRICS.iter().map(|(_, name, unit, _, _)| (*name, *unit)));
    csv.push('\n');
    let mut md = String::from(
        "| structure | eccentricity | v [km/h] | SMA [m/s²] | RS [mm] | TD [mm] | F_uv RMS [N] | F_ul RMS [N] | bearing RMS [N] | energy [Wh/km] |\n|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for config in configs() {
        for &v in &study.speeds {
            let stats: Vec<Stat> = METRICS.iter().map(|m| ens.stat(&config, v, m.0)).collect();
            let _ = write!(csv, "{},{},{v},{}", structure_label(config.dvas), config.ecc.label(), stats[0].n);
            for (st, m) in stats.iter().zip(METRICS) {
                let _ = write!(csv, ",{},{},{}", st.mean * m.3, st.std * m.3, st.first * m.3);
            }
            csv.push('\n');
            let cell = |k: usize| stats[k].md(METRICS[k].3, METRICS[k].4);
            let _ = writeln!(
                md,
                "| {} | {} | {v} | {} | {} | {} | {} | {} | {} | {} |",
                structure_label(config.dvas),
                config.ecc.label(),
                cell(0),
                cell(1),
                cell(2),
                cell(3),
                cell(5),
                cell(6),
                cell(9)
            );
        }
    }
    write_atomic(&tab.join("cruise_driven.csv"), csv.as_bytes())?;
    write_atomic(&tab.join("cruise_driven.md"), md.as_bytes())?;
    files.push(tab.join("cruise_driven.csv"));
    files.push(tab.join("cruise_driven.md"));

    items.push(Item::Heading("Beyond the paper — the motor driving at cruise (ISO-A, dry asphalt)".into()));
    let uemf_text = if resolved.motor.longitudinal_uemf == LongitudinalUemf::None {
        "The longitudinal UEMF is an internal force here (`motor.longitudinal_uemf = \"none\"`): in the `paper` reading the static ε_x = 0.4's mean F_ul (about 80 N forward) would carry some nineteen twentieths of the road load, a propulsion no source supplies (such a run is flagged `uemf_propulsion`). Eq. (15)–(16) give F_uv from ε_y alone and F_ul from ε_x alone, so with F_ul internal the three eccentricity cases ride identically, and differ only in F_ul, the bearing's longitudinal load; the table shows all three so that this is seen, not assumed. `--set motor.longitudinal_uemf=paper` runs the study in the paper's reading."
    } else {
        "The longitudinal UEMF acts on the vehicle (`motor.longitudinal_uemf` as set): with a static ε_x its mean F_ul propels the car, the speed loop lowers the motor's torque to match, and the energy per km is understated by work no source supplies (the runs so flagged are listed below)."
    };
    items.push(Item::Text(format!(
        "Both structures cruise on ISO-A at {} km/h with the motor driving (`motor.mode = \"drive\"`: a speed loop on the road-load feed-forward, the motoring angle table, current chopping at low speed and single pulse at high speed; docs/MODEL.md §13), a {} s window after a {} s constant-speed lead-in. ISO-A because the traditional structure's air gap closes in a driven cruise on ISO-B and C (docs/MODEL.md §13). {uemf_text} {}",
        study.speeds.iter().map(|v| trimmed(*v)).collect::<Vec<_>>().join(", "),
        trimmed(study.duration_s),
        trimmed(study.lead_in_s),
        stat_caption(settings.seeds)
    )));
    items.push(Item::Table { markdown: md });
    if !flagged.is_empty() {
        let mut text = format!("{} of the cruise runs carry a warning (docs/MODEL.md §9):\n", flagged.len());
        for f in &flagged {
            let _ = write!(text, "\n- {f}");
        }
        items.push(Item::Text(text));
    }

    // ---- ride, UEMF and bearing against speed
    let line = |config: &Config, metric: metric::Of, scale: f64| -> Series {
        let stats: Vec<(f64, Stat)> = study.speeds.iter().map(|&v| (v, ens.stat(config, v, metric))).collect();
        Series::new(
            format!("{}, {}", structure_label(config.dvas), config.ecc.symbol()),
            stats.iter().map(|(v, s)| (*v, s.mean * scale)).collect(),
        )
        .with_errors(stats.iter().map(|(_, s)| s.std * scale).collect())
    };
    let panels = |list: &[(metric::Of, &str, f64, &str)]| -> Vec<Chart> {
        // One legend, in the first panel's corner the rising lines leave free.
        list.iter()
            .enumerate()
            .map(|(k, (metric, label, scale, title))| {
                Chart::new(*title, "cruise speed [km/h]", *label, configs().iter().map(|c| line(c, *metric, *scale)).collect())
                    .legend(if k == 0 { Legend::LowerRight } else { Legend::None })
                    .markers(true)
            })
            .collect()
    };
    let ride = panels(&[
        (metric::SMA_RMS, "SMA RMS [m/s²]", 1.0, "sprung-mass acceleration"),
        (metric::RS_RMS, "RS RMS [mm]", 1e3, "rattle space"),
        (metric::TD_RMS, "TD RMS [mm]", 1e3, "tire deflection"),
    ]);
    files.extend(render_panels("Ride RMS at a driven cruise, ISO-A", &ride, 3, &fig.join("cruise_ride"))?.iter().map(|f| fig.join(f)));
    items.push(Item::Figure {
        file: "figures/cruise_ride.png".into(),
        caption: format!(
            "Ride RMS against speed at a driven cruise, both structures, ε_x ∈ {{0, ε_x(D), 0.4}}, mean ± std over {} road seeds (the eccentricity cases of a structure coincide with F_ul internal).",
            settings.seeds
        ),
    });
    let loads = panels(&[
        (metric::UEMF_VERTICAL_RMS, "F_uv RMS [N]", 1.0, "vertical UEMF"),
        (metric::UEMF_LONGITUDINAL_RMS, "F_ul RMS [N]", 1.0, "longitudinal UEMF"),
        (metric::BEARING_FORCE_RMS, "bearing force RMS [N]", 1.0, "motor bearing, vertical"),
    ]);
    files.extend(
        render_panels("UEMF and bearing load at a driven cruise, ISO-A", &loads, 3, &fig.join("cruise_uemf_bearing"))?
            .iter()
            .map(|f| fig.join(f)),
    );
    items.push(Item::Figure {
        file: "figures/cruise_uemf_bearing.png".into(),
        caption: "The vertical UEMF F_uv, the longitudinal UEMF F_ul (reacted in the bearing) and the motor bearing's dynamic vertical force (its spring and damper across the stator–rotor offset) against speed, RMS over the window.".into(),
    });

    // ---- energy per km
    let energy: Vec<Series> = [false, true]
        .iter()
        .map(|&dvas| line(&Config { dvas, class: "A", surface: "dry_asphalt", ecc: Ecc::Zero }, metric::ENERGY_PER_KM, 1.0))
        .collect();
    let chart =
        Chart::new("Energy from the bus per km at a driven cruise, ISO-A, ε_x = 0", "cruise speed [km/h]", "energy [Wh/km]", energy)
            .legend(Legend::UpperLeft)
            .markers(true);
    files.extend(render(&chart, &fig.join("cruise_energy"))?.iter().map(|f| fig.join(f)));
    items.push(Item::Figure {
        file: "figures/cruise_energy.png".into(),
        caption: "Electrical energy drawn from the DC bus per km against speed (one corner: the road load of a quarter car, Table 2), both structures at ε_x = 0, mean ± std over the seeds. It grows with the drag ½ρC_dA v² on top of the rolling resistance, and with the copper loss of the larger current.".into(),
    });

    // ---- the vertical UEMF spectrum, seed 1
    let v = study.spectrum_speed_kmh;
    let topology = resolved.topology();
    let f_rot = v / 3.6 / resolved.quarter_car.r_e / std::f64::consts::TAU;
    let f_stroke = topology.strokes_per_rev() as f64 * f_rot;
    let interval = 1e-4;
    let mut series = Vec::new();
    let mut csv = String::from("structure,f [Hz],psd [N^2/Hz]\n");
    let mut peaks = Vec::new();
    // The cruise's own settings before the study's overrides, as in the ensemble.
    let with_own = Settings { base: [own.clone(), settings.base.clone()].concat(), ..settings.clone() };
    for dvas in [false, true] {
        let config = Config { dvas, class: "A", surface: "dry_asphalt", ecc: Ecc::Zero };
        let what = format!("the {} cruise spectrum", structure_label(dvas));
        let samples = series_run(&with_own, &config.sets(v, 1), interval, &what)?.take(failures);
        let x: Vec<f64> = samples.iter().map(|s| s.corner().outputs.motor.f_uv).collect();
        // At least four segments (seven with the overlap), at most 4096 samples (2.4 Hz bins).
        let quarter = (x.len() / 4).max(1);
        let segment = (1usize << (usize::BITS - 1 - quarter.leading_zeros())).clamp(8, 4096);
        let Ok(psd) = spectrum::welch(&x, 1.0 / interval, segment) else {
            failures.push(format!("{what}: too short a record for a spectrum ({} samples)", x.len()));
            continue;
        };
        for (f, p) in psd.freq_hz.iter().zip(&psd.density) {
            let _ = writeln!(csv, "{},{f},{p}", structure_label(dvas));
        }
        let peak = psd.freq_hz.iter().zip(&psd.density).skip(1).max_by(|a, b| a.1.total_cmp(b.1)).map_or(0.0, |(f, _)| *f);
        peaks.push(format!("{} {:.0} Hz", structure_label(dvas), peak));
        let floor = psd.density.iter().copied().fold(0.0, f64::max) * 1e-12;
        series.push(Series::new(
            structure_label(dvas),
            psd.freq_hz
                .iter()
                .zip(&psd.density)
                .filter(|(f, _)| **f > 0.0 && **f <= 1000.0)
                .map(|(f, p)| (*f, 10.0 * (p.max(floor)).log10()))
                .collect(),
        ));
    }
    write_atomic(&tab.join("cruise_uemf_spectrum.csv"), csv.as_bytes())?;
    files.push(tab.join("cruise_uemf_spectrum.csv"));
    let chart = Chart::new(
        format!("Vertical UEMF spectrum at a driven {} km/h cruise, ISO-A", trimmed(v)),
        "frequency [Hz]",
        "PSD of F_uv [dB re 1 N²/Hz]",
        series,
    );
    files.extend(render(&chart, &fig.join("cruise_uemf_spectrum"))?.iter().map(|f| fig.join(f)));
    items.push(Item::Figure {
        file: "figures/cruise_uemf_spectrum.png".into(),
        caption: format!(
            "Power spectral density of the vertical UEMF F_uv at {} km/h, road seed 1, ε_x = 0 (Welch: Hann windows, half overlap, sampled at {} kHz), both structures. F_uv is the commutated pull times the road-driven offset ε_y, so the offset's spectrum is modulated by the pull's harmonics: a phase repeats N_r = {} times per revolution ({:.1} Hz at this speed) and the phases commutate m·N_r = {} times ({:.1} Hz); the principal parametric resonance of the bearing mode comes where that frequency is twice the mode's, which puts a bearing mode at {:.1} Hz in resonance (docs/MODEL.md §11). Largest peaks: {}.",
            trimmed(v),
            trimmed(1e-3 / interval),
            topology.rotor_poles,
            topology.n_r * f_rot,
            topology.strokes_per_rev(),
            f_stroke,
            f_stroke / 2.0,
            peaks.join(", ")
        ),
    });
    Ok(n_runs)
}

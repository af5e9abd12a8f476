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

use iwmsim_core::ResolvedScenario;
use iwmsim_core::motor::srm::Topology;

use crate::error::{Error, IoContext, Result};
use crate::overrides::Override;
use crate::scenario_file::{self, Source};
use crate::srm_map;
use crate::sweep::{self, Progress};
use crate::write::write_atomic;

mod cruise;
mod ensemble;
mod series;
mod tables;
pub mod vehicle;
pub use cruise::CruiseStudy;
pub(crate) use ensemble::metric;
use ensemble::{Config, Ecc, Ensemble, Stat, configs, ensemble_cases, paper_table3, stat_caption, stat_header, structure_label};
use series::{Beside, FIG7_PANELS, FIG10_PANELS, series_run};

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

    /// What the study is of, as the folder's manifest records it ([`crate::folder`]): the
    /// resolved scenario every run starts from and the study's own settings.
    pub fn inputs(&self) -> Result<serde_json::Value> {
        Ok(serde_json::json!({
            "scenario": scenario_file::resolve(&self.source, &self.base)?,
            "seeds": self.seeds,
            "speeds_kmh": self.speeds,
            "fig5_on_deg": self.fig5_on,
            "fig5_off_deg": self.fig5_off,
            "fig5_speed_kmh": self.fig5_speed_kmh,
            "topology_step_kmh": self.topology_step_kmh,
            "cruise": format!("{:?}", self.cruise),
        }))
    }

    /// The default folder of the study: `out/paper` for the paper's study ([`Settings::of`]
    /// `(false, false)`), `out/paper-quick`, `out/paper-extended` and `out/paper-quick-extended`
    /// for the other three of [`Settings::of`], and `out/paper-<hash>` for any other settings
    /// (seeds, speeds, a scenario or overrides). So, as for `run`, no study lands by default on
    /// the folder of another.
    pub fn default_out_dir(&self) -> Result<PathBuf> {
        let inputs = self.inputs()?;
        for (quick, extended, name) in [(true, false, "paper-quick"), (false, true, "paper-extended"), (true, true, "paper-quick-extended")]
        {
            if inputs == Self::of(quick, extended).inputs()? {
                return Ok(Path::new("out").join(name));
            }
        }
        Ok(crate::folder::default_dir("paper", &inputs, &Self::of(false, false).inputs()?))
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

/// The model choices and calibrations behind every number of the study, in words, with the
/// values in use (docs/MODEL.md has the reasons).
pub fn model_choices(resolved: &iwmsim_core::ResolvedScenario) -> String {
    let m = &resolved.motor;
    format!(
        "**Model choices and calibrations.** Two values are not the paper's: the UEMF strength factor on Eq. (14) is k_u = motor.srm.uemf_scale = {} \
         (the paper's equation is 1; 0.643 was calibrated once, on the +24 % dry-asphalt braking distance at ε_x = 0.4, and every other figure here is a prediction), \
         and the traditional structure's bearing damping is c_sa = suspension.traditional.c_sa = {} N·s/m (absent from the paper's Eq. 1; without it the commutated UEMF \
         closes the air gap on rough roads). `iwmsim paper --set motor.srm.uemf_scale=1` (or the preset `paper-equations`) gives the study with the paper's Eq. (14). \
         The longitudinal UEMF enters the vehicle's force balance (`motor.longitudinal_uemf = \"{}\"`), as the paper's braking results imply; the tire load is dynamic \
         (the tire deflection sets it); ε_x(D) is a zero-mean signal with the variance of ε_y; the brake is a slip PID with a 10 ms actuator lag; every choice is in docs/MODEL.md.",
        m.srm.uemf_scale,
        resolved.suspension.traditional.c_sa,
        m.longitudinal_uemf.as_str()
    )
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

/// `x` with at most three decimals, trailing zeros dropped (23 → "23", 30.6667 → "30.667").
fn trimmed(x: f64) -> String {
    let s = format!("{x:.3}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// What the index page shows, in order.
enum Item {
    Heading(String),
    Figure { file: String, caption: String },
    Table { markdown: String },
    Text(String),
}

/// What [`run`] (or the vehicle study's [`vehicle::run`]) did.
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
/// `progress` of each finished ensemble run, under the folder policy of [`crate::folder`]
/// (`force` replaces a study of other settings).
pub fn run(out: &Path, settings: &Settings, jobs: Option<usize>, force: bool, progress: Progress<'_>) -> Result<PaperReport> {
    if settings.seeds == 0 {
        return Err(Error::Input("invalid --seeds 0: expected at least 1 road seed".into()));
    }
    crate::folder::claim(out, "paper", &settings.inputs()?, force)?;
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
        ("fig3b_inductance", {
            // The paper's 5–25 A, scaled to the machine's chopping current.
            let f = crate::srm_map::family_currents(default.motor.control.current_limit);
            format!("Fig. 3b: secant phase inductance ψ/i against rotor angle for {}–{} A.", f[0], f[5])
        }),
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
            "Fig. 5a: mean braking torque T_b-mean [N·m] as a heat map over the turn-on angle θ_on (across) and the turn-off angle θ_off (up), at {} km/h under current chopping at {} A; the more negative, the stronger the braking. The cross marks the strongest cell: θ_on {}°, θ_off {}° ({:.2} N·m).",
            settings.fig5_speed_kmh,
            trimmed(default.motor.control.current_limit),
            trimmed(best.theta_on_deg),
            trimmed(best.theta_off_deg),
            best.stats.mean
        ),
    });
    items.push(Item::Figure {
        file: "figures/fig5b_braking_torque_std.png".into(),
        caption: "Fig. 5b: the torque ripple, the standard deviation T_b-std [N·m] of the braking torque, on the same θ_on/θ_off grid."
            .into(),
    });

    // ---- Fig. 7: braking torque and slip tracking, dry cobblestone, 40 km/h
    // Its files were written beside the ensemble.
    beside.fig7.take(&mut failures);
    files.extend(beside.fig7_files);
    items.push(Item::Heading("Fig. 7 — braking torque and slip tracking (dry cobblestone, 40 km/h)".into()));
    for (stem, caption) in FIG7_PANELS {
        items.push(Item::Figure { file: format!("figures/{stem}.png"), caption: caption.into() });
    }

    tables::braking(&ens, settings, (&fig, &tab), &mut files, &mut items)?;

    // ---- Fig. 10: UEMF at 40 and 60 km/h
    items.push(Item::Heading("Fig. 10 — longitudinal and vertical UEMF (ISO-A, dry asphalt)".into()));
    for run in beside.fig10 {
        failures.extend(run.failure);
    }
    files.extend(beside.fig10_files);
    for (stem, _, _, _, caption) in FIG10_PANELS {
        items.push(Item::Figure { file: format!("figures/{stem}.png"), caption: caption.into() });
    }

    tables::ride(&ens, settings, &tab, &mut files, &mut items)?;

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

    write_index(out, settings, &default, &items, &files, &failures, all_runs + series_runs)?;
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
/// Writes the study's index page (`index.md` and `index.html`) into `out`: the settings, the model
/// choices, the failed runs among `runs`, every item in order and the CSV data among `files`.
fn write_index(
    out: &Path,
    settings: &Settings,
    default: &ResolvedScenario,
    items: &[Item],
    files: &[PathBuf],
    failures: &[String],
    runs: usize,
) -> Result<()> {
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
        model_choices(default),
    );
    if !failures.is_empty() {
        let _ = writeln!(index, "\n**{}**\n", failure_sentence(failures.len(), runs, failures));
        for f in failures {
            let _ = writeln!(index, "- {f}");
        }
    }
    for item in items {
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
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each study of `Settings::of` has its own default folder, and other settings another, so
    /// `iwmsim paper` then `iwmsim paper --extended` (the README's) do not meet in one folder.
    #[test]
    fn every_study_has_its_own_default_folder() {
        let dir = |s: &Settings| s.default_out_dir().unwrap().to_string_lossy().into_owned();
        assert_eq!(dir(&Settings::of(false, false)), "out/paper");
        assert_eq!(dir(&Settings::of(true, false)), "out/paper-quick");
        assert_eq!(dir(&Settings::of(false, true)), "out/paper-extended");
        assert_eq!(dir(&Settings::of(true, true)), "out/paper-quick-extended");
        let mut seeds = Settings::of(false, false);
        seeds.seeds = 3;
        let mut preset = Settings::of(false, false);
        preset.source = Source::Preset("srm-12-8".into());
        let (a, b) = (dir(&seeds), dir(&preset));
        assert!(a.starts_with("out/paper-") && b.starts_with("out/paper-") && a != b, "{a} {b}");
        assert_eq!(a, dir(&seeds.clone()), "the same settings, the same folder");
    }
}

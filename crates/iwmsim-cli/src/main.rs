//! `iwmsim`: simulate the braking of an in-wheel-motor EV corner from a scenario file.
//!
//! Exit codes: 0 success, 2 bad input or a failed run.

mod input;
mod output;
mod paper;
mod plot;
mod srm_map;
mod sweep;

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use iwmsim_core::{IsoClass, IsoLevel, PARAMS, SURFACES, Scenario, Structure, Suspension, columns, kmh_to_ms};

use crate::input::{PRESETS, Source};
use crate::output::{CsvRecorder, write_atomic};

#[derive(Parser)]
#[command(name = "iwmsim", version, about = "Coupled longitudinal-vertical braking dynamics of an in-wheel-motor EV corner")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scenario (the embedded default if none is given) and write its results.
    Run {
        /// Scenario file (TOML).
        scenario: Option<PathBuf>,
        /// Run an embedded preset instead of a file (see `iwmsim presets`).
        #[arg(long, conflicts_with = "scenario")]
        preset: Option<String>,
        /// Override a field: --set manoeuvre.speed_kmh=60 (repeatable).
        #[arg(long = "set", value_name = "PATH=VALUE")]
        sets: Vec<String>,
        /// Output folder (default: out/<scenario name>).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Do not write the time series, only summary.json.
        #[arg(long)]
        no_timeseries: bool,
        /// Print nothing on success.
        #[arg(long, short)]
        quiet: bool,
    },
    /// Validate a scenario and explain every error, without running it.
    Check {
        /// Scenario file (TOML).
        scenario: PathBuf,
        /// Override a field (repeatable).
        #[arg(long = "set", value_name = "PATH=VALUE")]
        sets: Vec<String>,
    },
    /// Run a grid of scenario variants × road seeds in parallel into one results table
    /// (resumable: a re-run skips the cases already done).
    Sweep {
        /// Sweep file (TOML): base scenario, `[set]` overrides, `[grid]` values, `seeds`.
        sweep: PathBuf,
        /// Output folder (default: out/<sweep name>).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Worker threads (default: all cores).
        #[arg(long)]
        jobs: Option<usize>,
        /// Print nothing on success.
        #[arg(long, short)]
        quiet: bool,
    },
    /// Regenerate the paper's study: Figs. 3, 5, 7–11 and Tables 3–5, with an index page.
    Paper {
        /// Output folder.
        #[arg(long, default_value = "out/paper")]
        out: PathBuf,
        /// Road seeds per configuration (mean ± std over seeds 1..=N).
        #[arg(long, default_value_t = 10)]
        seeds: u64,
        /// Initial speeds of the ensemble [km/h], comma-separated (default: the paper's 20,40,60,80).
        #[arg(long, value_delimiter = ',')]
        speeds: Option<Vec<f64>>,
        /// A reduced study (2 seeds, 20 and 40 km/h, a coarse Fig. 5 grid) for a quick look.
        #[arg(long)]
        quick: bool,
        /// Worker threads (default: all cores).
        #[arg(long)]
        jobs: Option<usize>,
        /// Print nothing on success.
        #[arg(long, short)]
        quiet: bool,
    },
    /// The SRM's static characteristics (paper Fig. 3) and θ_on/θ_off braking map (Fig. 5) for
    /// the motor of a scenario (the default if none is given), as CSV and SVG/PNG plots.
    SrmMap {
        /// Scenario file (TOML) whose `[motor]` section is mapped.
        scenario: Option<PathBuf>,
        /// Override a field (repeatable), e.g. --set motor.control.current_limit=20.
        #[arg(long = "set", value_name = "PATH=VALUE")]
        sets: Vec<String>,
        /// Output folder.
        #[arg(long, default_value = "out/srm-map")]
        out: PathBuf,
        /// Vehicle speed of the Fig. 5 map [km/h]; the paper's trends show at low speed.
        #[arg(long, default_value_t = 10.0)]
        speed_kmh: f64,
        /// RK4 step of the Fig. 5 runs [s].
        #[arg(long, default_value_t = 1e-5)]
        dt: f64,
        /// Print nothing on success.
        #[arg(long, short)]
        quiet: bool,
    },
    /// Floquet stability of the motor's stator–rotor gap over a speed range (parametric
    /// resonance of the bearing with the commutated UEMF), as a table, CSV and plot.
    Stability {
        /// Scenario file (TOML) whose structure and motor are analysed (default: the embedded one).
        scenario: Option<PathBuf>,
        /// Override a field (repeatable).
        #[arg(long = "set", value_name = "PATH=VALUE")]
        sets: Vec<String>,
        /// Lowest speed [km/h].
        #[arg(long, default_value_t = 20.0)]
        from_kmh: f64,
        /// Highest speed [km/h].
        #[arg(long, default_value_t = 80.0)]
        to_kmh: f64,
        /// Speed step [km/h]: resonance bands can be 1–2 km/h wide.
        #[arg(long, default_value_t = 0.5)]
        step_kmh: f64,
        /// Output folder.
        #[arg(long, default_value = "out/stability")]
        out: PathBuf,
        /// Print nothing on success.
        #[arg(long, short)]
        quiet: bool,
    },
    /// List the named presets: surfaces, road classes, structures, scenarios.
    Presets,
    /// List every scenario parameter with its unit, default and source.
    Params,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match dispatch(cli.command) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(2)
        }
    }
}

fn dispatch(command: Command) -> Result<()> {
    match command {
        Command::Run { scenario, preset, sets, out, no_timeseries, quiet } => {
            let source = match (&scenario, &preset) {
                (Some(p), _) => Source::File(p),
                (None, Some(name)) => Source::Preset(name),
                (None, None) => Source::Default,
            };
            run(source, &sets, out, !no_timeseries, quiet)
        }
        Command::Check { scenario, sets } => check(&scenario, &sets),
        Command::Sweep { sweep, out, jobs, quiet } => sweep::command(&sweep, out, jobs, quiet),
        Command::Paper { out, seeds, speeds, quick, jobs, quiet } => {
            let mut settings = if quick { paper::Settings::quick() } else { paper::Settings::full(seeds) };
            if let Some(speeds) = speeds {
                if let Some(bad) = speeds.iter().find(|v| !(v.is_finite() && (5.0..=200.0).contains(*v))) {
                    anyhow::bail!("invalid --speeds value {bad}: expected speeds in [5, 200] km/h, e.g. --speeds 20,40,60,80");
                }
                settings.speeds = speeds;
            }
            paper::command(&out, &settings, jobs, quiet)
        }
        Command::SrmMap { scenario, sets, out, speed_kmh, dt, quiet } => {
            srm_map_cmd(scenario.as_deref(), &sets, &out, speed_kmh, dt, quiet)
        }
        Command::Stability { scenario, sets, from_kmh, to_kmh, step_kmh, out, quiet } => {
            stability_cmd(scenario.as_deref(), &sets, (from_kmh, to_kmh, step_kmh), &out, quiet)
        }
        Command::Presets => {
            presets();
            Ok(())
        }
        Command::Params => params(),
    }
}

fn run(source: Source<'_>, sets: &[String], out: Option<PathBuf>, timeseries: bool, quiet: bool) -> Result<()> {
    let scenario = input::load(source, sets)?;
    let resolved = scenario.resolve().context("invalid scenario")?;
    let mut sim = resolved.build().context("invalid scenario")?;
    let out = out.unwrap_or_else(|| Path::new("out").join(sanitize(&resolved.name)));
    std::fs::create_dir_all(&out).with_context(|| format!("cannot create the output folder {}", out.display()))?;

    let started = Instant::now();
    let structure = sim.corner.suspension.structure();
    let (outcome, series) = if timeseries {
        let mut rec = CsvRecorder::new(&out.join("timeseries.csv"), columns(structure))?;
        let outcome = sim.run(&mut rec).context("the run failed")?;
        (outcome, Some(rec.finish()?))
    } else {
        (sim.run(&mut iwmsim_core::NoRecorder).context("the run failed")?, None)
    };
    let wall = started.elapsed().as_secs_f64();
    let summary = summary_json(&resolved, &sim, &outcome, wall);
    let json = serde_json::to_string_pretty(&summary)? + "\n";
    if let Some(series) = series {
        series.commit()?;
    }
    write_atomic(&out.join("summary.json"), json.as_bytes())?;
    if !quiet {
        print_summary(&resolved, &outcome, wall, &out);
    }
    if outcome.stop == iwmsim_core::StopReason::TimeLimit {
        eprintln!(
            "warning: the window ended at simulation.t_max = {} s before the manoeuvre completed (v = {:.3} m/s); braking metrics are absent. Raise simulation.t_max.",
            resolved.simulation.t_max, outcome.final_state.v
        );
    }
    Ok(())
}

/// The summary of one run: version, seed, status, metrics, model facts, run facts and the fully
/// resolved scenario.
pub(crate) fn summary_json(
    resolved: &Scenario,
    sim: &iwmsim_core::Simulation,
    outcome: &iwmsim_core::Outcome,
    wall: f64,
) -> serde_json::Value {
    serde_json::json!({
        "iwmsim_version": env!("CARGO_PKG_VERSION"),
        "seed": resolved.seed,
        "status": "ok",
        "stop_reason": outcome.stop.as_str(),
        "metrics": outcome.metrics,
        "model": model_facts(sim, resolved),
        "run": { "steps": outcome.steps, "dt_s": resolved.simulation.dt, "wall_time_s": wall },
        "scenario": resolved,
    })
}

fn model_facts(sim: &iwmsim_core::Simulation, sc: &Scenario) -> serde_json::Value {
    let friction = sc.road.friction.expect("resolved");
    let s = &sim.corner.suspension;
    serde_json::json!({
        "structure": s.structure(),
        "total_mass_kg": sim.corner.mass(),
        "static_tire_load_n": sim.corner.static_load(),
        "natural_frequencies_hz": s.natural_frequencies(),
        "surface_peak_slip": friction.peak_slip(),
        "surface_peak_mu": friction.peak_mu(),
        "motor": sc.motor.enabled,
        "eccentricity_case": if sc.motor.enabled { Some(sc.motor.eccentricity.case()) } else { None },
        "longitudinal_uemf_mode": if sc.motor.enabled { Some(sc.motor.longitudinal_uemf) } else { None },
        "uemf_stability_ratio": sim.uemf_stability_ratio,
        "lead_in_dt_s": sc.simulation.lead_in_dt,
    })
}

fn sanitize(name: &str) -> String {
    let s: String = name.chars().map(|c| if c.is_ascii_alphanumeric() || c == '-' || c == '_' { c } else { '_' }).collect();
    if s.is_empty() { "run".into() } else { s }
}

fn print_summary(sc: &Scenario, o: &iwmsim_core::Outcome, wall: f64, out: &Path) {
    let m = &o.metrics;
    let opt = |v: Option<f64>, scale: f64, digits: usize| v.map_or("-".to_string(), |x| format!("{:.*}", digits, x * scale));
    println!("scenario        {} ({})", sc.name, o.stop.as_str());
    println!("structure       {:?}, surface {}, v0 {:.1} km/h", sc.suspension.structure, sc.road.surface, sc.manoeuvre.speed_kmh());
    println!(
        "braking         distance {} m, duration {} s, mean decel {} m/s^2",
        opt(m.braking_distance_m, 1.0, 3),
        opt(m.braking_duration_s, 1.0, 3),
        opt(m.mean_deceleration_m_s2, 1.0, 2)
    );
    println!("vs ideal        {} x v0^2/(2 mu_p g)", opt(m.braking_distance_ratio, 1.0, 4));
    println!("slip            peak {:.3}, ABS mean {}, target {}", m.peak_slip, opt(m.abs_mean_slip, 1.0, 3), opt(m.target_slip, 1.0, 3));
    println!("ride (RMS)      SMA {:.3} m/s^2, RS {:.3} mm, TD {:.3} mm", m.sma_rms_m_s2, m.rs_rms_m * 1e3, m.td_rms_m * 1e3);
    if sc.motor.enabled {
        println!(
            "motor           mean torque {:.1} N*m, peak current {:.1} A, braking energy {:.0} J, recovered {:.0} J",
            m.motor_torque_mean_n_m, m.peak_phase_current_a, m.motor_braking_energy_j, m.recovered_energy_j
        );
        println!(
            "UEMF            vertical RMS {:.1} N (peak {:.0}), longitudinal mean {:.1} N (peak {:.0}), eccentricity {}, F_ul path {:?}",
            m.uemf_vertical_rms_n,
            m.uemf_vertical_peak_n,
            m.uemf_longitudinal_mean_n,
            m.uemf_longitudinal_peak_n,
            sc.motor.eccentricity.case(),
            sc.motor.longitudinal_uemf
        );
    }
    println!("run             {} steps in {:.3} s -> {}", o.steps, wall, out.display());
}

fn check(path: &Path, sets: &[String]) -> Result<()> {
    let scenario = input::load(Source::File(path), sets)?;
    let resolved = scenario.resolve().context("invalid scenario")?;
    let sim = resolved.build().context("invalid scenario")?;
    println!(
        "{}: ok ({:?}, {}, {:.1} km/h)",
        path.display(),
        resolved.suspension.structure,
        resolved.road.surface,
        resolved.manoeuvre.speed_kmh()
    );
    if let Some(r) = sim.uemf_stability_ratio {
        println!(
            "motor: SRM on, eccentricity {}, F_ul path {:?}; static UEMF stiffness {:.2} x the bearing's (stable below 1)",
            resolved.motor.eccentricity.case(),
            resolved.motor.longitudinal_uemf,
            r
        );
    }
    Ok(())
}

fn srm_map_cmd(scenario: Option<&Path>, sets: &[String], out: &Path, speed_kmh: f64, dt: f64, quiet: bool) -> Result<()> {
    let source = scenario.map_or(Source::Default, Source::File);
    let resolved = input::load(source, sets)?.resolve().context("invalid scenario")?;
    if !(speed_kmh.is_finite() && (1.0..=300.0).contains(&speed_kmh)) {
        anyhow::bail!("invalid --speed-kmh {speed_kmh}: expected a speed in [1, 300] km/h");
    }
    if !(dt.is_finite() && (1e-7..=1e-4).contains(&dt)) {
        anyhow::bail!("invalid --dt {dt}: expected a step in [1e-7, 1e-4] s");
    }
    std::fs::create_dir_all(out).with_context(|| format!("cannot create the output folder {}", out.display()))?;
    let started = Instant::now();
    let magnetics = iwmsim_core::Magnetics::new(&resolved.motor.srm.magnetics);
    let mut files = srm_map::write_fig3(&magnetics, out, "")?;
    let settings = srm_map::MapSettings { speed_kmh, r_e: resolved.quarter_car.r_e, dt, warmup: 2, measure: 4 };
    let (ons, offs) = srm_map::fig5_grid();
    let cells = srm_map::fig5_map(&resolved.motor, settings, &ons, &offs);
    files.extend(srm_map::write_fig5(&cells, settings, out, "")?);
    let strongest = cells.iter().min_by(|a, b| a.stats.mean.total_cmp(&b.stats.mean)).expect("non-empty grid");
    let smoothest = cells.iter().min_by(|a, b| a.stats.std.total_cmp(&b.stats.std)).expect("non-empty grid");
    if !quiet {
        println!(
            "srm-map         Fig. 3 and Fig. 5 at {speed_kmh} km/h ({} cells) in {:.2} s -> {}",
            cells.len(),
            started.elapsed().as_secs_f64(),
            out.display()
        );
        println!(
            "strongest       theta_on {} deg, theta_off {} deg: T_b-mean {:.2} N*m, T_b-std {:.2} N*m",
            strongest.theta_on_deg, strongest.theta_off_deg, strongest.stats.mean, strongest.stats.std
        );
        println!(
            "smoothest       theta_on {} deg, theta_off {} deg: T_b-mean {:.2} N*m, T_b-std {:.2} N*m",
            smoothest.theta_on_deg, smoothest.theta_off_deg, smoothest.stats.mean, smoothest.stats.std
        );
        println!("files           {}", files.join(", "));
    }
    Ok(())
}

fn stability_cmd(scenario: Option<&Path>, sets: &[String], (from, to, step): (f64, f64, f64), out: &Path, quiet: bool) -> Result<()> {
    use std::fmt::Write as _;
    if !(from.is_finite() && to.is_finite() && (5.0..=300.0).contains(&from) && (from..=300.0).contains(&to)) {
        anyhow::bail!("invalid speed range --from-kmh {from} --to-kmh {to}: expected 5 <= from <= to <= 300 km/h");
    }
    if !(step.is_finite() && step >= 0.05) {
        anyhow::bail!("invalid --step-kmh {step}: expected a step of at least 0.05 km/h");
    }
    let source = scenario.map_or(Source::Default, Source::File);
    let resolved = input::load(source, sets)?.resolve().context("invalid scenario")?;
    if !resolved.motor.enabled {
        anyhow::bail!("the scenario has no motor (motor.enabled = false): nothing to analyse");
    }
    let mut sc = resolved.clone();
    sc.motor.allow_unstable = true; // analyse it even if the static check would refuse it
    let sim = sc.build().context("invalid scenario")?;
    std::fs::create_dir_all(out).with_context(|| format!("cannot create the output folder {}", out.display()))?;
    let n = ((to - from) / step).floor() as usize + 1;
    let speeds: Vec<f64> = (0..n).map(|k| from + k as f64 * step).collect();
    use rayon::prelude::*;
    let results: Vec<iwmsim_core::Floquet> = speeds.par_iter().map(|v| sim.floquet(kmh_to_ms(*v)).expect("a motor")).collect();
    let mut csv = String::from("v [km/h],multiplier [-],growth_rate [1/s],period [s],mean_stiffness_ratio [-],peak_stiffness_ratio [-]\n");
    for (v, f) in speeds.iter().zip(&results) {
        let _ = writeln!(csv, "{v},{},{},{},{},{}", f.multiplier, f.growth_rate, f.period, f.mean_stiffness_ratio, f.peak_stiffness_ratio);
    }
    write_atomic(&out.join("stability.csv"), csv.as_bytes())?;
    let chart = plot::Chart::new(
        format!("Floquet growth rate of the stator-rotor gap, {:?}", resolved.suspension.structure),
        "speed [km/h]",
        "growth rate ln(rho)/T [1/s] (> 0 unstable)",
        vec![plot::Series::new("growth rate", speeds.iter().zip(&results).map(|(v, f)| (*v, f.growth_rate)).collect())],
    );
    plot::render(&chart, &out.join("stability"))?;
    // Contiguous unstable bands.
    let mut bands: Vec<(f64, f64, f64)> = Vec::new();
    for (v, f) in speeds.iter().zip(&results) {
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
    if !quiet {
        let worst = results.iter().map(|f| f.growth_rate).fold(f64::NEG_INFINITY, f64::max);
        println!(
            "stability       {:?}, {from}-{to} km/h every {step} km/h ({} speeds): largest growth rate {worst:+.2} 1/s -> {}",
            resolved.suspension.structure,
            speeds.len(),
            out.join("stability.csv").display()
        );
        if bands.is_empty() {
            println!("unstable bands  none: every small stator-rotor offset decays");
        }
        for (a, b, g) in &bands {
            println!("unstable band   {a}-{b} km/h, growth up to {g:+.2} 1/s (e-folding in {:.3} s)", 1.0 / g);
        }
    }
    Ok(())
}

fn presets() {
    println!("Surfaces (road.surface; paper Table 1 with MODEL-NOTES E1-E3):");
    println!("  {:<16} {:>6} {:>7} {:>6} {:>9} {:>8} {:>6}  source", "name", "c1", "c2", "c3", "lambda*", "lambda_p", "mu_p");
    for s in SURFACES {
        let c = s.coefficients;
        println!(
            "  {:<16} {:>6.2} {:>7.2} {:>6.2} {:>9.2} {:>8.4} {:>6.3}  {}",
            s.name,
            c.c1,
            c.c2,
            c.c3,
            s.printed_target_slip,
            c.peak_slip(),
            c.peak_mu(),
            s.source
        );
    }
    println!("\nISO 8608 classes (road.profile.class), G_d(n0) [1e-6 m^3] at n0 = 0.1 cycles/m:");
    println!("  {:<6} {:>14} {:>12}", "class", "geometric_mean", "upper_limit");
    for c in IsoClass::ALL {
        println!(
            "  {:<6} {:>14.0} {:>12.0}",
            format!("{c:?}"),
            c.level(IsoLevel::GeometricMean) * 1e6,
            c.level(IsoLevel::UpperLimit) * 1e6
        );
    }
    println!("\nStructures (suspension.structure), paper Table 2:");
    let d = Scenario::default();
    for st in [Structure::Traditional, Structure::Dvas] {
        let s = Suspension::new(st, d.quarter_car, d.suspension.traditional, d.suspension.dvas);
        let f: Vec<String> = s.natural_frequencies().iter().map(|f| format!("{f:.2}")).collect();
        println!(
            "  {:<12} mass {:.0} kg, undamped natural frequencies [Hz]: {}",
            format!("{st:?}").to_lowercase(),
            s.total_mass(),
            f.join(", ")
        );
    }
    println!("\nScenario presets (iwmsim run --preset NAME; files in scenarios/):");
    for p in PRESETS {
        let desc = input::parse(p.text, &[]).map(|s| s.description).unwrap_or_default();
        println!("  {:<28} {}", p.name, desc);
    }
}

fn params() -> Result<()> {
    let value = toml::Value::try_from(Scenario::default().resolve()?)?;
    println!("{:<40} {:<10} {:<9} {:<22} {:<48} source", "path", "symbol", "unit", "default", "meaning");
    for p in PARAMS {
        let default = lookup(&value, p.path).map_or("-".to_string(), |v| match v {
            toml::Value::String(s) => s.clone(),
            other => other.to_string(),
        });
        println!("{:<40} {:<10} {:<9} {:<22} {:<48} {}", p.path, p.symbol, p.unit, default, p.description, p.source);
    }
    Ok(())
}

/// Looks a dotted path up in a TOML value.
fn lookup<'a>(v: &'a toml::Value, path: &str) -> Option<&'a toml::Value> {
    path.split('.').try_fold(v, |node, key| node.get(key))
}

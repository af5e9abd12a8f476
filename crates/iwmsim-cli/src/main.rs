//! `iwmsim`: simulate the braking of an in-wheel-motor EV corner from a scenario file.
//!
//! Exit codes: 0 success, 2 bad input or a failed run.

//! Every piece of logic lives in the `iwmsim` library; this binary parses arguments, shows
//! progress and prints.

use std::io::{IsTerminal as _, Write as _};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use anyhow::Result;
use clap::{Parser, Subcommand};
use iwmsim::core::Scenario;
use iwmsim::core::road::{IsoClass, IsoLevel};
use iwmsim::core::suspension::{Structure, Suspension};
use iwmsim::core::tire::SURFACES;
use iwmsim::sweep::SweepFile;
use iwmsim::table::Format;
use iwmsim::{Override, PRESETS, ResolvedScenario, Source, accuracy, paper, run, scenario_file, srm_map, stability, sweep, torque_map};

#[derive(Parser)]
#[command(name = "iwmsim", version, about = "Coupled longitudinal-vertical braking dynamics of an in-wheel-motor EV corner")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// The scenario of an analysis: a file, a preset or the embedded default, with overrides.
#[derive(clap::Args)]
struct ScenarioArgs {
    /// Scenario file (TOML).
    scenario: Option<PathBuf>,
    /// Use an embedded preset instead of a file.
    #[arg(long, conflicts_with = "scenario")]
    preset: Option<String>,
    /// Override a field (repeatable).
    #[arg(long = "set", value_name = "PATH=VALUE")]
    sets: Vec<String>,
}

impl ScenarioArgs {
    /// Loads, overrides and resolves the scenario.
    fn resolve(self) -> Result<ResolvedScenario> {
        resolve(&source_of(self.scenario, self.preset), &self.sets)
    }
}

#[derive(Subcommand)]
enum SweepAction {
    /// Join the shards of one sweep (folders written by `iwmsim sweep --shard K/N`) into one
    /// folder with every case and one results table; refuses folders of different sweeps.
    Merge {
        /// The shards' output folders.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// The merged folder (may be one of the shards').
        #[arg(long)]
        out: PathBuf,
        /// Print nothing on success.
        #[arg(long, short)]
        quiet: bool,
    },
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
        /// Output folder (default: out/<scenario name>, or out/<name>-<hash> with --set).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Do not write the time series, only summary.json.
        #[arg(long)]
        no_timeseries: bool,
        /// Leave the lead-in's rows (negative times) out of the time series.
        #[arg(long)]
        no_lead_in: bool,
        /// Table format: csv, parquet or mat (the time series: timeseries.csv, .parquet or .mat).
        #[arg(long, default_value = "csv", value_parser = parse_format)]
        format: Format,
        /// Replace the results of a different scenario in the output folder.
        #[arg(long)]
        force: bool,
        /// Print nothing on success.
        #[arg(long, short)]
        quiet: bool,
    },
    /// Check the multirate integrator against the reference on a scenario (or, with --study,
    /// on the cases of docs/MODEL.md §8): every headline metric with the reference's own floor
    /// (its change when the current limit moves by ±1e-5 A) and the tolerance.
    Accuracy {
        #[command(flatten)]
        scenario: ScenarioArgs,
        /// Run the study's cases instead of one scenario.
        #[arg(long, conflicts_with_all = ["scenario", "preset"])]
        study: bool,
        /// Print the comparison as JSON.
        #[arg(long)]
        json: bool,
    },
    /// Write the corner of a scenario as an FMI 2.0 Co-Simulation FMU (docs/FMU.md): every
    /// scalar parameter, the external inputs and every time-series channel as variables.
    Fmu {
        #[command(flatten)]
        scenario: ScenarioArgs,
        /// The FMU to write.
        #[arg(long, value_name = "FILE.fmu")]
        out: PathBuf,
        /// Print nothing on success.
        #[arg(long, short)]
        quiet: bool,
    },
    /// Plot one run: a dashboard of speeds, slip, torques, currents, UEMF, air gap and ride on
    /// aligned time axes, or the channels asked for (SVG, 300 dpi PNG and PDF).
    Plot {
        /// The run folder (of `iwmsim run`, or a sweep's cases/<id>).
        run: PathBuf,
        /// Output folder (default: RUN/plots).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Plot these channels instead, one panel each: --channels v,slip,f_uv.
        #[arg(long, value_delimiter = ',')]
        channels: Option<Vec<String>>,
    },
    /// Compare runs: their metrics with absolute and relative differences from the first, the
    /// scenario parameters that differ, and overlaid plots.
    Compare {
        /// Run folders (two or more; the first is the base).
        #[arg(required = true, num_args = 2..)]
        runs: Vec<PathBuf>,
        /// Output folder for comparison.md, comparison.csv and the plots.
        #[arg(long, default_value = "out/compare")]
        out: PathBuf,
    },
    /// Statistics of a results table (a sweep's results.csv) per group: count, mean, std, min,
    /// 5/50/95 % quantiles, max and the failures with their reasons, as CSV and Markdown, with an
    /// ECDF per metric given.
    Stats {
        /// The results table (CSV).
        results: PathBuf,
        /// Group by these columns: --by manoeuvre.speed_kmh,suspension.structure.
        #[arg(long, value_delimiter = ',')]
        by: Vec<String>,
        /// These metrics (default: every metric column); each gets an ECDF figure.
        #[arg(long = "metric", value_delimiter = ',')]
        metrics: Vec<String>,
        /// Output folder (default: stats/ beside the table).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Sobol sensitivity indices (first order and total, with 95 % bootstrap intervals) of a
    /// metric from the results of a Saltelli sweep (`[sample] method = "saltelli"`), or Morris's
    /// screening measures (μ*, σ) from a Morris sweep (`method = "morris"`).
    Sensitivity {
        /// The results table of the Saltelli sweep.
        results: PathBuf,
        /// The metric (a column of the table).
        #[arg(long)]
        metric: String,
        /// Bootstrap resamples.
        #[arg(long, default_value_t = 1000)]
        resamples: usize,
        /// Output folder (default: sensitivity/ beside the table).
        #[arg(long)]
        out: Option<PathBuf>,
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
    #[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
    Sweep {
        /// `merge DIRS... --out DIR` joins the shards of one sweep.
        #[command(subcommand)]
        action: Option<SweepAction>,
        /// Sweep file (TOML): base scenario, `[set]` overrides, `[grid]` values, `seeds`.
        #[arg(required = true)]
        sweep: Option<PathBuf>,
        /// Output folder (default: out/<sweep name>).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Worker threads (default: all cores).
        #[arg(long)]
        jobs: Option<usize>,
        /// Run only shard K of N (1-based), e.g. --shard 3/10 in a SLURM job array; join the
        /// shards' folders with `iwmsim sweep merge`.
        #[arg(long, value_name = "K/N")]
        shard: Option<String>,
        /// Table format: csv, parquet or mat (results.parquet or results.mat beside results.csv).
        #[arg(long, default_value = "csv", value_parser = parse_format)]
        format: Format,
        /// Print nothing on success.
        #[arg(long, short)]
        quiet: bool,
    },
    /// Regenerate the paper's study: Figs. 3, 5, 7–11 and Tables 3–5, with an index page.
    Paper {
        /// Output folder.
        #[arg(long, default_value = "out/paper")]
        out: PathBuf,
        /// Road seeds per configuration (mean ± std over seeds 1..=N) (default: 10, or 2 with --quick).
        #[arg(long)]
        seeds: Option<u64>,
        /// Initial speeds of the ensemble [km/h], comma-separated (default: the paper's 20,40,60,80).
        #[arg(long, value_delimiter = ',')]
        speeds: Option<Vec<f64>>,
        /// A reduced study (2 seeds unless --seeds says otherwise, 20 and 40 km/h, a coarse Fig. 5
        /// grid) for a quick look.
        #[arg(long)]
        quick: bool,
        /// Add the driven cruise beyond the paper: ride RMS, UEMF, bearing load and energy per km
        /// against speed for both structures and the three eccentricity cases, and the vertical
        /// UEMF spectrum (20–70 km/h; 20 and 40 km/h with --quick).
        #[arg(long)]
        extended: bool,
        /// The scenario every run of the study starts from (default: the embedded one, the
        /// paper's machine; e.g. --preset srm-6-4 for another topology), and overrides applied to
        /// every run (e.g. --set motor.srm.uemf_scale=1).
        #[command(flatten)]
        scenario: ScenarioArgs,
        /// Worker threads (default: all cores).
        #[arg(long)]
        jobs: Option<usize>,
        /// Table format: csv, parquet or mat (every table of tables/ also as .parquet or .mat).
        #[arg(long, default_value = "csv", value_parser = parse_format)]
        format: Format,
        /// Print nothing on success.
        #[arg(long, short)]
        quiet: bool,
    },
    /// The SRM's static characteristics (paper Fig. 3) and θ_on/θ_off braking map (Fig. 5) for
    /// the motor of a scenario (the default if none is given), as CSV and SVG/PNG plots.
    SrmMap {
        /// The scenario whose `[motor]` section is mapped (e.g. --preset srm-6-4).
        #[command(flatten)]
        scenario: ScenarioArgs,
        /// Output folder.
        #[arg(long, default_value = "out/srm-map")]
        out: PathBuf,
        /// Vehicle speed of the Fig. 5 map [km/h]; the paper's trends show at low speed.
        #[arg(long, default_value_t = 10.0)]
        speed_kmh: f64,
        /// Step of the Fig. 5 runs [s], by the scenario's integrator (the multirate current update by
        /// default, RK4 with --set simulation.integrator=reference).
        #[arg(long, default_value_t = 1e-5)]
        dt: f64,
        /// Also write the torque-map machine's tables of this SRM (motor.kind = "map"): T_b(omega)
        /// under the braking chopper and T(omega, command) under the drive map, each cell by the
        /// Fig. 5 engine, as a TOML file for motor.map.file (default: <out>/map.toml).
        #[arg(long, value_name = "FILE", num_args = 0..=1)]
        export_map: Option<Option<PathBuf>>,
        /// Print nothing on success.
        #[arg(long, short)]
        quiet: bool,
    },
    /// Floquet stability of the motor's stator–rotor gap over a speed range (parametric
    /// resonance of the bearing with the commutated UEMF), as a table, CSV and plot.
    Stability {
        /// The scenario whose structure and motor are analysed (default: the embedded one).
        #[command(flatten)]
        scenario: ScenarioArgs,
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
    /// Damped modes (natural frequency, damping ratio, shape) of the vertical structure, and at
    /// --speed-kmh also with the linearised UEMF stiffness of the chopping steady state.
    Modes {
        #[command(flatten)]
        scenario: ScenarioArgs,
        /// Also the modes with the UEMF stiffness linearised at this speed [km/h].
        #[arg(long)]
        speed_kmh: Option<f64>,
        /// Output folder (modes.csv, modes.json).
        #[arg(long, default_value = "out/modes")]
        out: PathBuf,
        /// Print the modes as JSON instead of a table.
        #[arg(long)]
        json: bool,
    },
    /// Frequency responses from the road and from the stator-rotor force to SMA, RS and TD
    /// (Bode plots, CSV), their peaks, and the analytic ride RMS on the ISO 8608 road.
    Frf {
        #[command(flatten)]
        scenario: ScenarioArgs,
        /// Speed [km/h] (default: the scenario's).
        #[arg(long)]
        speed_kmh: Option<f64>,
        /// ISO 8608 class A-H of the ride RMS (default: the scenario road's, or A).
        #[arg(long, value_parser = parse_class)]
        class: Option<IsoClass>,
        /// Include the linearised UEMF stiffness of the chopping steady state at that speed.
        #[arg(long)]
        uemf: bool,
        /// Lowest frequency [Hz].
        #[arg(long, default_value_t = 0.1)]
        from_hz: f64,
        /// Highest frequency [Hz].
        #[arg(long, default_value_t = 1000.0)]
        to_hz: f64,
        /// Number of log-spaced frequencies.
        #[arg(long, default_value_t = 600)]
        points: usize,
        /// Output folder (frf.csv, frf.json, frf-road and frf-force plots).
        #[arg(long, default_value = "out/frf")]
        out: PathBuf,
        /// Print the RMS and peaks as JSON instead of a table.
        #[arg(long)]
        json: bool,
    },
    /// Optimise scenario parameters within bounds by particle swarm or CMA-ES
    /// (docs/DESIGN-STUDIES.md): one objective or a Pareto front of two, with constraints; seeded,
    /// parallel, resumable.
    Optimize {
        /// The problem file (TOML).
        problem: PathBuf,
        /// Output folder (default: out/<name>).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Worker threads (default: all cores).
        #[arg(long)]
        jobs: Option<usize>,
        /// Replace an output folder that holds another problem.
        #[arg(long)]
        force: bool,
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

/// The overrides of `--set`, parsed.
fn overrides(sets: &[String]) -> Result<Vec<Override>> {
    Ok(sets.iter().map(|s| Override::parse(s)).collect::<iwmsim::Result<_>>()?)
}

fn parse_class(s: &str) -> std::result::Result<IsoClass, String> {
    iwmsim::linear::parse_class(s).map_err(|e| e.to_string())
}

fn parse_format(s: &str) -> std::result::Result<Format, String> {
    Format::parse(s).map_err(|e| e.to_string())
}

/// The scenario of a file argument or `--preset` (the embedded default without either).
fn source_of(scenario: Option<PathBuf>, preset: Option<String>) -> Source {
    match (scenario, preset) {
        (Some(p), _) => Source::File(p),
        (None, Some(name)) => Source::Preset(name),
        (None, None) => Source::Default,
    }
}

/// Loads, overrides and resolves a scenario.
fn resolve(source: &Source, sets: &[String]) -> Result<ResolvedScenario> {
    Ok(scenario_file::resolve(source, &overrides(sets)?)?)
}

fn dispatch(command: Command) -> Result<()> {
    match command {
        Command::Run { scenario, preset, sets, out, no_timeseries, no_lead_in, format, force, quiet } => {
            let source = source_of(scenario, preset);
            let options = run::RunOptions { timeseries: !no_timeseries, lead_in_rows: !no_lead_in, force, format };
            run_cmd(&source, &sets, out, &options, quiet)
        }
        Command::Check { scenario, sets } => check(&scenario, &sets),
        Command::Sensitivity { results, metric, resamples, out } => {
            let out = out.unwrap_or_else(|| results.parent().unwrap_or(Path::new(".")).join("sensitivity"));
            let (kind, idx, files) = iwmsim::sensitivity::analyze(&results, &metric, resamples, &out)?;
            match kind {
                iwmsim::sensitivity::Kind::Sobol => {
                    println!("{:<36} {:>7} {:>18} {:>7} {:>18}", "parameter", "S1", "95 %", "ST", "95 %");
                    for x in &idx {
                        println!(
                            "{:<36} {:>7.3} [{:>7.3}, {:>7.3}] {:>7.3} [{:>7.3}, {:>7.3}]",
                            x.name, x.s1, x.s1_ci.0, x.s1_ci.1, x.st, x.st_ci.0, x.st_ci.1
                        );
                    }
                }
                iwmsim::sensitivity::Kind::Morris => {
                    println!("{:<36} {:>12} {:>12}", "parameter", "mu*", "sigma");
                    for x in &idx {
                        println!("{:<36} {:>12.4e} {:>12.4e}", x.name, x.s1, x.st);
                    }
                }
            }
            for f in files {
                println!("{}", f.display());
            }
            Ok(())
        }
        Command::Stats { results, by, metrics, out } => {
            let out = out.unwrap_or_else(|| results.parent().unwrap_or(Path::new(".")).join("stats"));
            let (groups, files) = iwmsim::stats::write_stats(&results, &by, &metrics, &out)?;
            for g in &groups {
                let failed: usize = g.failures.values().sum();
                let key = if by.is_empty() {
                    "all".to_string()
                } else {
                    by.iter().zip(&g.key).map(|(b, k)| format!("{b}={k}")).collect::<Vec<_>>().join(", ")
                };
                println!("{key}: {} cases, {failed} failed", g.cases);
                for (name, s) in g.metrics.iter().filter(|(m, _)| metrics.is_empty() || metrics.contains(m)).take(if metrics.is_empty() {
                    4
                } else {
                    usize::MAX
                }) {
                    println!("  {name:<28} mean {:.6e}  std {:.3e}  5% {:.6e}  50% {:.6e}  95% {:.6e}", s.mean, s.std, s.q05, s.q50, s.q95);
                }
            }
            for f in files {
                println!("{}", f.display());
            }
            Ok(())
        }
        Command::Plot { run, out, channels } => {
            let out = out.unwrap_or_else(|| iwmsim::view::default_plot_dir(&run));
            for f in iwmsim::view::plot_run(&run, &out, channels.as_deref())? {
                println!("{}", f.display());
            }
            Ok(())
        }
        Command::Compare { runs, out } => {
            let c = iwmsim::view::compare(&runs, &out)?;
            if c.differences.is_empty() {
                println!("scenarios: the same (but for the name)");
            } else {
                println!("scenario parameters that differ:");
                for (path, values) in &c.differences {
                    println!("  {path:<40} {}", values.join("  |  "));
                }
            }
            println!("{:<30} {:>16} {:>16} {:>12}", "metric", c.runs[0].chars().take(16).collect::<String>(), "last - first", "relative");
            for m in &c.metrics {
                let last = m.values.len() - 1;
                let f = |v: Option<f64>| v.map_or("-".to_string(), |x| format!("{x:.6e}"));
                println!(
                    "{:<30} {:>16} {:>16} {:>12}",
                    m.name,
                    f(m.values[0]),
                    f(m.diffs()[last]),
                    m.relative()[last].map_or("-".into(), |x| format!("{x:+.2e}"))
                );
            }
            for f in &c.files {
                println!("{}", f.display());
            }
            Ok(())
        }
        Command::Fmu { scenario, out, quiet } => {
            let resolved = scenario.resolve()?;
            let report = iwmsim::fmu::write_fmu(&resolved, &iwmsim::fmu::find_binary()?, &out)?;
            if !quiet {
                let (parameters, inputs, outputs) = report.counts;
                println!(
                    "wrote {} ({:.1} MB): FMI 2.0 Co-Simulation, GUID {}, {parameters} parameters, {inputs} inputs, {outputs} outputs",
                    report.path.display(),
                    report.bytes as f64 / 1e6,
                    report.guid
                );
            }
            Ok(())
        }
        Command::Accuracy { scenario, study, json } => {
            let judged: Vec<(String, accuracy::Judged)> = if study {
                accuracy::study(&overrides(&scenario.sets)?)?.into_iter().map(|(c, cmp)| (c.name.to_string(), c.judge(cmp))).collect()
            } else {
                let cmp = accuracy::compare(&scenario.resolve()?)?;
                vec![(cmp.scenario.clone(), accuracy::Judged::new(cmp, None))]
            };
            if json {
                let all: Vec<&accuracy::Judged> = judged.iter().map(|(_, j)| j).collect();
                println!("{}", serde_json::to_string_pretty(&all).map_err(|e| anyhow::anyhow!("{e}"))?);
            } else {
                for (name, j) in &judged {
                    let cmp = &j.comparison;
                    let label = match j.verdict {
                        accuracy::Verdict::Pass => "pass".to_string(),
                        accuracy::Verdict::KnownException => format!(
                            "pass with the documented exception ({} beyond the tolerance, within twice the reference's own change at ±1e-4 A; docs/MODEL.md §8)",
                            j.known_exception.unwrap_or_default()
                        ),
                        accuracy::Verdict::Fail => "FAIL".to_string(),
                    };
                    println!("{name}: {label} (reference {:.3} s, multirate {:.3} s)", cmp.reference_wall_s, cmp.multirate_wall_s);
                    println!(
                        "  {:<26} {:>15} {:>15} {:>10} {:>10} {:>10} {:>10}",
                        "metric", "reference", "multirate", "|diff|", "floor", "tolerance", "wide floor"
                    );
                    for m in &cmp.metrics {
                        let mark = if m.pass {
                            ""
                        } else if j.is_excepted(m) {
                            "  <- beyond the tolerance: the documented exception"
                        } else {
                            "  <- beyond the tolerance"
                        };
                        println!(
                            "  {:<26} {:>15.9e} {:>15.9e} {:>10.2e} {:>10.2e} {:>10.2e} {:>10.2e}{mark}",
                            m.metric, m.reference, m.multirate, m.difference, m.floor, m.tolerance, m.wide_floor,
                        );
                    }
                }
            }
            if judged.iter().all(|(_, j)| j.verdict != accuracy::Verdict::Fail) {
                Ok(())
            } else {
                Err(anyhow::anyhow!(
                    "the multirate integrator is beyond the tolerance on some metric (above); run with simulation.integrator = \"reference\""
                ))
            }
        }
        Command::Sweep { action: Some(SweepAction::Merge { dirs, out, quiet }), .. } => {
            let report = sweep::merge(&dirs, &out)?;
            if !quiet {
                println!(
                    "merge           {}: {} cases from {} folders -> {}",
                    report.name,
                    report.cases.len(),
                    dirs.len(),
                    out.join("results.csv").display()
                );
            }
            Ok(())
        }
        Command::Sweep { action: None, sweep, out, jobs, shard, format, quiet } => {
            let shard = shard.map(|s| parse_shard(&s)).transpose()?;
            sweep_cmd(&sweep.unwrap_or_default(), out, sweep::SweepOptions { jobs, shard }, format, quiet)
        }
        Command::Paper { out, seeds, speeds, quick, extended, scenario, jobs, format, quiet } => {
            let mut settings = paper::Settings::of(quick, extended);
            if let Some(seeds) = seeds {
                settings.seeds = seeds;
            }
            settings.base = overrides(&scenario.sets)?;
            settings.source = source_of(scenario.scenario, scenario.preset);
            // Refuse a bad scenario or override before the study starts.
            scenario_file::resolve(&settings.source, &settings.base)?;
            if let Some(speeds) = speeds {
                if let Some(bad) = speeds.iter().find(|v| !(v.is_finite() && (5.0..=200.0).contains(*v))) {
                    anyhow::bail!("invalid --speeds value {bad}: expected speeds in [5, 200] km/h, e.g. --speeds 20,40,60,80");
                }
                settings.speeds = speeds;
            }
            let bar = ProgressBar::new(quiet);
            let report = paper::run(&out, &settings, jobs, &|done, total| {
                bar.show(done, total);
                true
            })?;
            if !quiet {
                println!(
                    "paper           {} runs ({} seeds) + figures in {:.1} s -> {}",
                    report.runs,
                    report.seeds,
                    report.wall_time_s,
                    report.index.display()
                );
                println!("files           {} tables and figures", report.files.len());
            }
            let converted = iwmsim::table::convert_dir(&out.join("tables"), format)?;
            if !quiet && !converted.is_empty() {
                println!("tables          {} also as .{}", converted.len(), format.extension());
            }
            if let Some(summary) = &report.failure_summary {
                eprintln!("warning: {summary} They are listed in {}.", report.index.display());
            }
            Ok(())
        }
        Command::SrmMap { scenario, out, speed_kmh, dt, export_map, quiet } => {
            let resolved = scenario.resolve()?;
            let started = Instant::now();
            // The map first: an SRM it cannot be computed from is refused before Fig. 5 runs.
            let map = match &export_map {
                Some(path) => {
                    let path = path.clone().unwrap_or_else(|| out.join("map.toml"));
                    let map = torque_map::export(&resolved, dt)?;
                    torque_map::write(&map, &path)?;
                    Some((path, map))
                }
                None => None,
            };
            let r = srm_map::run(&resolved, speed_kmh, dt, &out)?;
            if !quiet {
                println!(
                    "srm-map         Fig. 3 and Fig. 5 at {speed_kmh} km/h ({} cells) in {:.2} s -> {}",
                    r.cells.len(),
                    started.elapsed().as_secs_f64(),
                    out.display()
                );
                for (label, c) in [("strongest", r.strongest), ("smoothest", r.smoothest)] {
                    println!(
                        "{label:<15} theta_on {} deg, theta_off {} deg: T_b-mean {:.2} N*m, T_b-std {:.2} N*m",
                        c.theta_on_deg, c.theta_off_deg, c.stats.mean, c.stats.std
                    );
                }
                println!("files           {}", r.files.join(", "));
                if let Some((path, map)) = &map {
                    println!(
                        "torque map      {} speeds x {} commands, tau {:.2} ms -> {} (use: --set motor.kind=map --set motor.map.file=<path>)",
                        map.speeds_rad_s.len(),
                        map.demands_n_m.len(),
                        map.time_constant * 1e3,
                        path.display()
                    );
                }
            }
            Ok(())
        }
        Command::Stability { scenario, from_kmh, to_kmh, step_kmh, out, quiet } => {
            let resolved = scenario.resolve()?;
            let scan = stability::scan(&resolved, (from_kmh, to_kmh, step_kmh))?;
            let structure = format!("{:?}", resolved.suspension.structure);
            let csv = stability::write(&scan, &structure, &out)?;
            if !quiet {
                println!(
                    "stability       {structure}, {from_kmh}-{to_kmh} km/h every {step_kmh} km/h ({} speeds): largest growth rate {:+.2} 1/s -> {}",
                    scan.speeds_kmh.len(),
                    scan.worst(),
                    csv.display()
                );
                if scan.bands.is_empty() {
                    println!("unstable bands  none: every small stator-rotor offset decays");
                }
                for (a, b, g) in &scan.bands {
                    println!("unstable band   {a}-{b} km/h, growth up to {g:+.2} 1/s (e-folding in {:.3} s)", 1.0 / g);
                }
            }
            Ok(())
        }
        Command::Modes { scenario, speed_kmh, out, json } => {
            let resolved = scenario.resolve()?;
            let report = iwmsim::linear::modes_report(&resolved, speed_kmh)?;
            let files = report.write(&out)?;
            if json {
                println!("{}", serde_json::to_string_pretty(&report.to_json())?);
                return Ok(());
            }
            let mut cases = vec![("without the UEMF", &report.modes)];
            if let (Some(with), Some((k_e, k_b))) = (&report.modes_with_uemf, report.uemf_stiffness) {
                println!(
                    "UEMF stiffness  k_e {k_e:.4e} N/m at {} km/h ({:.3} of the bearing's {k_b:.4e} N/m)",
                    speed_kmh.unwrap_or(0.0),
                    k_e / k_b
                );
                cases.push(("with the UEMF", with));
            }
            for (case, modes) in cases {
                println!("{} modes, {case}:", report.structure);
                println!("  {:>4} {:>12} {:>12} {:>9}  shape", "mode", "f_n [Hz]", "f_d [Hz]", "zeta [-]");
                for (k, m) in modes.iter().enumerate() {
                    let shape: Vec<String> = m.shape.iter().map(|(d, v)| format!("{d} {v:+.3}")).collect();
                    println!(
                        "  {:>4} {:>12.4} {:>12.4} {:>9.4}  {}",
                        k + 1,
                        m.frequency_hz,
                        m.damped_frequency_hz,
                        m.damping_ratio,
                        shape.join(", ")
                    );
                }
            }
            println!("files           {}", files.iter().map(|f| f.display().to_string()).collect::<Vec<_>>().join(", "));
            Ok(())
        }
        Command::Frf { scenario, speed_kmh, class, uemf, from_hz, to_hz, points, out, json } => {
            let resolved = scenario.resolve()?;
            let report = iwmsim::linear::frf_report(&resolved, speed_kmh, class, uemf, (from_hz, to_hz, points))?;
            let files = report.write(&out)?;
            if json {
                println!("{}", serde_json::to_string_pretty(&report.to_json())?);
                return Ok(());
            }
            let r = &report.rms;
            println!(
                "frf             {}, {} km/h, ISO {:?} (G_d(n0) {:.3e} m^3, {}-{} cycles/m){}",
                report.structure,
                report.speed_kmh,
                report.band.class,
                report.band.g_n0,
                report.band.n_min,
                report.band.n_max,
                if uemf { format!(", UEMF stiffness {:.4e} N/m", report.uemf_stiffness) } else { String::new() }
            );
            println!(
                "ride RMS        SMA {:.4} m/s^2, RS {:.3} mm, TD {:.3} mm, eps_y {:.4} mm (analytic)",
                r.sma_m_s2,
                1e3 * r.rs_m,
                1e3 * r.td_m,
                1e3 * r.eps_y_m
            );
            for (name, gain, f) in &report.peaks {
                println!("peak            {name:<14} {gain:.4e} at {f:.3} Hz");
            }
            println!("files           {}", files.iter().map(|f| f.display().to_string()).collect::<Vec<_>>().join(", "));
            Ok(())
        }
        Command::Optimize { problem, out, jobs, force, quiet } => {
            let p = iwmsim::optimize::Problem::read(&problem)?;
            let out = out.unwrap_or_else(|| Path::new("out").join(&p.name));
            let started = Instant::now();
            let names = p.objective_names.clone();
            let report = iwmsim::optimize::run(&p, &out, iwmsim::optimize::Options { jobs, force }, &|it, total, best| {
                if !quiet {
                    let what = if names.len() == 1 { format!("best {} {best:.6e}", names[0]) } else { format!("front of {best} points") };
                    eprintln!("iteration {it:>4}/{total}  {what}  ({:.1} s)", started.elapsed().as_secs_f64());
                }
            })?;
            if !quiet {
                println!(
                    "optimize        {} evaluations ({} computed now) in {:.1} s -> {}",
                    report.history.len(),
                    report.computed,
                    started.elapsed().as_secs_f64(),
                    out.display()
                );
                if names.len() == 2 {
                    println!("front           {} non-dominated feasible points (front.csv)", report.best.len());
                }
                match &report.chosen {
                    Some((pt, rec)) => {
                        let label = if names.len() == 1 { "best" } else { "knee" };
                        for (path, v) in p.paths.iter().zip(&pt.x) {
                            println!("{label:<15} {path} = {v}");
                        }
                        for (n, v) in names.iter().zip(&pt.eval.objectives) {
                            println!("objective       {n} = {v:.6e}");
                        }
                        for (f, v) in &rec.figures {
                            println!("figure          {f} = {v:.6e}");
                        }
                    }
                    None => println!("best            no feasible point was found: relax the constraints or widen the bounds"),
                }
                println!(
                    "files           {}",
                    report
                        .files
                        .iter()
                        .filter_map(|f| f.file_name())
                        .map(|f| f.to_string_lossy().into_owned())
                        .collect::<Vec<_>>()
                        .join(", ")
                );
            }
            Ok(())
        }
        Command::Presets => {
            presets();
            Ok(())
        }
        Command::Params => params(),
    }
}

fn run_cmd(source: &Source, sets: &[String], out: Option<PathBuf>, options: &run::RunOptions, quiet: bool) -> Result<()> {
    let resolved = resolve(source, sets)?;
    let out = out.unwrap_or_else(|| run::default_out_dir(&resolved, !sets.is_empty()));
    let report = run::run_to_folder(&resolved, &out, options)?;
    if !quiet {
        print_summary(&resolved, &report);
    }
    for w in &report.outcome.warnings {
        eprintln!("warning: {w}");
    }
    if run::unfinished(&report.outcome) && !run::accelerated(&report.outcome) {
        eprintln!(
            "warning: the window ended at simulation.t_max = {} s before the manoeuvre completed (v = {:.3} m/s); braking metrics are absent. Raise simulation.t_max.",
            resolved.simulation.t_max, report.outcome.final_state.body.v
        );
    }
    Ok(())
}

fn print_summary(sc: &ResolvedScenario, r: &run::RunReport) {
    let o = &r.outcome;
    let (v, c) = (&o.metrics.vehicle, o.metrics.corner());
    let opt = |v: Option<f64>, scale: f64, digits: usize| v.map_or("-".to_string(), |x| format!("{:.*}", digits, x * scale));
    println!("scenario        {} ({})", sc.name, o.stop.as_str());
    println!("structure       {:?}, surface {}, v0 {:.1} km/h", sc.suspension.structure, sc.road.surface, sc.manoeuvre.speed_kmh());
    let driven = c.drive_saturated_s.is_some();
    match sc.manoeuvre.kind() {
        "emergency_braking" => {
            println!(
                "braking         distance {} m, duration {} s, mean decel {} m/s^2",
                opt(v.braking_distance_m, 1.0, 3),
                opt(v.braking_duration_s, 1.0, 3),
                opt(v.mean_deceleration_m_s2, 1.0, 2)
            );
            println!("vs ideal        {} x v0^2/(2 mu_p g)", opt(v.braking_distance_ratio, 1.0, 4));
            println!(
                "slip            peak {:.3}, ABS mean {}, target {}",
                c.peak_slip,
                opt(c.abs_mean_slip, 1.0, 3),
                opt(c.target_slip, 1.0, 3)
            );
        }
        "acceleration" => {
            println!(
                "acceleration    time {} s, distance {} m, mean {} m/s^2; peak spin {:.3} (traction control {})",
                opt(v.acceleration_time_s, 1.0, 3),
                opt(v.acceleration_distance_m, 1.0, 2),
                opt(v.mean_acceleration_m_s2, 1.0, 3),
                c.peak_spin,
                if sc.motor.drive.traction_control { "on" } else { "off" }
            );
        }
        _ => {
            println!(
                "cruise          {:.3} s, {:.1} m; speed mean {:.2} km/h (min {:.2}, max {:.2}); motor {}",
                v.window_duration_s,
                v.window_distance_m,
                v.mean_speed_m_s * 3.6,
                v.min_speed_m_s * 3.6,
                v.peak_speed_m_s * 3.6,
                if driven { "driving" } else { "idle (speed prescribed)" }
            );
        }
    }
    println!("ride (RMS)      SMA {:.3} m/s^2, RS {:.3} mm, TD {:.3} mm", v.sma_rms_m_s2, c.rs_rms_m * 1e3, c.td_rms_m * 1e3);
    if sc.motor.enabled {
        // A machine without electrics has no currents, bus or copper energy: "-" there.
        let joules = |e: Option<f64>| e.map_or("-".to_string(), |x| format!("{x:.0} J"));
        let amperes = |i: Option<f64>| i.map_or("-".to_string(), |x| format!("{x:.1} A"));
        if driven {
            println!(
                "motor           mean torque {:.1} N*m, peak current {}, bus {}, work {:.0} J, copper {}, efficiency {}, {} Wh/km",
                c.motor_torque_mean_n_m,
                amperes(c.peak_phase_current_a),
                joules(c.bus_energy_j),
                c.motor_work_j,
                joules(c.copper_loss_j),
                opt(c.motor_efficiency, 1.0, 3),
                opt(v.energy_per_km_wh, 1.0, 2)
            );
        } else {
            println!(
                "motor           mean torque {:.1} N*m, peak current {}, braking energy {:.0} J, recovered {}",
                c.motor_torque_mean_n_m,
                amperes(c.peak_phase_current_a),
                c.motor_braking_energy_j,
                joules(c.recovered_energy_j)
            );
        }
    }
    if sc.motor.enabled && sc.motor.kind == iwmsim::core::motor::MachineKind::Srm {
        println!(
            "UEMF            vertical RMS {:.1} N (peak {:.0}), longitudinal mean {:.1} N (peak {:.0}), eccentricity {}, F_ul path {:?}",
            c.uemf_vertical_rms_n,
            c.uemf_vertical_peak_n,
            c.uemf_longitudinal_mean_n,
            c.uemf_longitudinal_peak_n,
            sc.motor.eccentricity.case(),
            sc.motor.longitudinal_uemf
        );
        println!(
            "bearing         dynamic vertical force RMS {:.1} N (peak {:.0}); longitudinal load F_ul RMS {:.1} N",
            c.bearing_force_rms_n, c.bearing_force_peak_n, c.uemf_longitudinal_rms_n
        );
        let note = |v: f64, default: f64, what: &'static str| if v == default { what } else { "" };
        println!(
            "not the paper's k_u = motor.srm.uemf_scale = {}{} on Eq. 14 (paper: 1); c_sa = {} N*s/m{}, bearing damping absent from Eq. 1; docs/MODEL.md",
            sc.motor.srm.uemf_scale,
            note(sc.motor.srm.uemf_scale, 0.643, " (calibrated)"),
            sc.suspension.traditional.c_sa,
            note(sc.suspension.traditional.c_sa, 500.0, " (assumed)")
        );
    }
    if sc.motor.enabled && sc.motor.kind == iwmsim::core::motor::MachineKind::Map {
        println!("machine         torque map with a first-order lag (motor.kind = \"map\"): no electrics, no UEMF; docs/MODEL.md §14");
    }
    println!("run             {} steps in {:.3} s -> {}", o.steps, r.wall_time_s, r.out.display());
}

fn check(path: &Path, sets: &[String]) -> Result<()> {
    let resolved = resolve(&Source::File(path.to_path_buf()), sets)?;
    let sim = resolved.build().map_err(|error| iwmsim::Error::Scenario { origin: path.display().to_string(), error })?;
    println!(
        "{}: ok ({:?}, {}, {:.1} km/h)",
        path.display(),
        resolved.suspension.structure,
        resolved.road.surface,
        resolved.manoeuvre.speed_kmh()
    );
    if let Some(r) = sim.uemf_stability_ratio() {
        let t = resolved.topology();
        let (on, off) = resolved.window_deg();
        println!(
            "motor: SRM {}/{} on ({} phases of {} pole pair{}, stroke {} deg, window {on}-{off} deg), eccentricity {}, F_ul path {:?}; static UEMF stiffness {:.2} x the bearing's (stable below 1)",
            t.stator_poles,
            t.rotor_poles,
            t.phases,
            t.pole_pairs,
            if t.pole_pairs == 1 { "" } else { "s" },
            360.0 / f64::from(t.strokes_per_rev()),
            resolved.motor.eccentricity.case(),
            resolved.motor.longitudinal_uemf,
            r
        );
        if r > 0.8 {
            println!(
                "caution: the static margin is thin (above 0.8): the road and the commutation can still close the gap in a run; see `iwmsim stability` and docs/MODEL.md §11"
            );
        }
    }
    Ok(())
}

/// `K/N` as a 1-based shard.
fn parse_shard(text: &str) -> Result<(usize, usize)> {
    let bad = || anyhow::anyhow!("invalid --shard `{text}`: expected K/N with 1 <= K <= N, e.g. --shard 2/8");
    let (k, n) = text.split_once('/').ok_or_else(bad)?;
    let (k, n) = (k.trim().parse::<usize>().map_err(|_| bad())?, n.trim().parse::<usize>().map_err(|_| bad())?);
    if k == 0 || n == 0 || k > n {
        return Err(bad());
    }
    Ok((k, n))
}

fn sweep_cmd(file: &Path, out: Option<PathBuf>, options: sweep::SweepOptions, format: Format, quiet: bool) -> Result<()> {
    let spec = SweepFile::read(file)?;
    let base = spec.base(file.parent().unwrap_or(Path::new(".")))?;
    let name = spec.name.clone().unwrap_or_else(|| file.file_stem().map_or_else(|| "sweep".into(), |s| s.to_string_lossy().into_owned()));
    let out = out.unwrap_or_else(|| Path::new("out").join(&name));
    let bar = ProgressBar::new(quiet);
    let report = sweep::run_sweep(&spec, &base, &name, &out, &options, &|done, total| {
        bar.show(done, total);
        true
    })?;
    if let Some(table) = iwmsim::table::convert_csv(&out.join("results.csv"), format)?
        && !quiet
    {
        println!("results         also {}", table.display());
    }
    let failed = report.failed();
    if !quiet {
        println!(
            "sweep           {name}: {} cases ({} run, {} already done), {failed} failed, in {:.2} s -> {}",
            report.cases.len(),
            report.computed(),
            report.cases.len() - report.computed(),
            report.wall_time_s,
            out.join("results.csv").display()
        );
    }
    if failed > 0 {
        eprintln!("warning: {failed} case(s) failed; their errors are in results.csv and cases/<id>/summary.json");
    }
    let flagged = report.results.iter().filter(|r| !r.warnings.is_empty()).count();
    if flagged > 0 {
        eprintln!(
            "warning: {flagged} case(s) are flagged as implausible (the `warnings` column of results.csv; the messages in cases/<id>/summary.json)"
        );
    }
    Ok(())
}

/// A progress line on stderr, drawn only when stderr is a terminal.
struct ProgressBar {
    started: Instant,
    visible: bool,
}

impl ProgressBar {
    fn new(quiet: bool) -> Self {
        Self { started: Instant::now(), visible: !quiet && std::io::stderr().is_terminal() }
    }

    fn show(&self, done: usize, total: usize) {
        if !self.visible {
            return;
        }
        let width = 30;
        let filled = width * done / total.max(1);
        let elapsed = self.started.elapsed().as_secs_f64();
        let eta = if done > 0 { elapsed / done as f64 * (total - done) as f64 } else { 0.0 };
        let mut err = std::io::stderr().lock();
        let _ =
            write!(err, "\r[{}{}] {done}/{total} cases, {elapsed:.1} s, ETA {eta:.1} s ", "=".repeat(filled), " ".repeat(width - filled));
        if done == total {
            let _ = writeln!(err);
        }
    }
}

fn presets() {
    println!(
        "Surfaces (road.surface; paper Table 1 with the coefficient rows of concrete and dry cobblestone swapped back, docs/MODEL.md §3):"
    );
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
        let desc = scenario_file::parse(p.text, p.name, &[]).map(|s| s.description).unwrap_or_default();
        println!("  {:<28} {}", p.name, desc);
    }
}

fn params() -> Result<()> {
    println!("{:<40} {:<10} {:<9} {:<22} {:<48} {:<40} source", "path", "symbol", "unit", "default", "meaning", "allowed");
    for (p, default) in iwmsim::params_with_defaults()? {
        let allowed = p.allowed.describe(p.unit);
        let meaning = match p.variant {
            Some(kind) => format!("{} (kind = {kind})", p.description),
            None => p.description.to_string(),
        };
        println!("{:<40} {:<10} {:<9} {:<22} {:<48} {:<40} {}", p.path, p.symbol, p.unit, default, meaning, allowed, p.source);
    }
    Ok(())
}

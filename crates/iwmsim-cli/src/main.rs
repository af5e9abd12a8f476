//! `iwmsim`: simulate the braking of an in-wheel-motor EV corner from a scenario file.
//!
//! Exit codes: 0 success, 2 bad input or a failed run.
//!
//! Every piece of logic lives in the `iwmsim` library; this binary parses arguments, shows
//! progress and prints.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Result;
use clap::{Parser, Subcommand};

/// `println!` that ends the process quietly when stdout is closed (`iwmsim params | head`)
/// instead of panicking as the standard one does; another write error ends it with a message.
/// It shadows the standard macro in every module below.
macro_rules! println {
    () => {
        $crate::print_line(format_args!(""))
    };
    ($($arg:tt)*) => {
        $crate::print_line(format_args!($($arg)*))
    };
}

/// One line on stdout (the [`println!`] of this crate).
fn print_line(args: std::fmt::Arguments) {
    use std::io::Write as _;
    let mut out = std::io::stdout().lock();
    if let Err(e) = out.write_fmt(args).and_then(|()| out.write_all(b"\n")) {
        if e.kind() == std::io::ErrorKind::BrokenPipe {
            // The reader has what it wanted (`head`): stop, as a pipe's writer does.
            std::process::exit(0);
        }
        eprintln!("error: cannot write to stdout: {e}");
        std::process::exit(2);
    }
}

mod commands;
use iwmsim::core::road::IsoClass;
use iwmsim::table::Format;
use iwmsim::{Override, ResolvedScenario, Source, scenario_file};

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
enum Command {
    /// Run a scenario (the embedded default if none is given) and write its results.
    Run(commands::run::RunArgs),
    /// Check the multirate integrator against the reference on a scenario (or, with --study,
    /// on the cases of docs/MODEL.md §8): every headline metric with the reference's own floor
    /// (its change when the current limit moves by ±1e-5 A) and the tolerance.
    Accuracy(commands::analysis::AccuracyArgs),
    /// Write the model of a scenario (the corner, a half car or a full vehicle) as an FMI 2.0
    /// Co-Simulation FMU (docs/FMU.md): every scalar parameter, the external inputs (a vehicle's
    /// for each corner) and every time-series channel as variables.
    Fmu(commands::run::FmuArgs),
    /// Plot one run: a dashboard of speeds, slip, torques, currents, UEMF, air gap and ride on
    /// aligned time axes, or the channels asked for (SVG, 300 dpi PNG and PDF).
    Plot(commands::results::PlotArgs),
    /// Compare runs: their metrics with absolute and relative differences from the first, the
    /// scenario parameters that differ, and overlaid plots.
    Compare(commands::results::CompareArgs),
    /// Statistics of a results table (a sweep's results.csv) per group: count, mean, std, min,
    /// 5/50/95 % quantiles, max and the failures with their reasons, as CSV and Markdown, with an
    /// ECDF per metric given.
    Stats(commands::results::StatsArgs),
    /// Sobol sensitivity indices (first order and total, with 95 % bootstrap intervals) of a
    /// metric from the results of a Saltelli sweep (`[sample] method = "saltelli"`), or Morris's
    /// screening measures (μ*, σ) from a Morris sweep (`method = "morris"`).
    Sensitivity(commands::results::SensitivityArgs),
    /// Validate a scenario and explain every error, without running it.
    Check(commands::run::CheckArgs),
    /// Run a grid of scenario variants × road seeds in parallel into one results table
    /// (resumable: a re-run skips the cases already done).
    #[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
    Sweep(commands::study::SweepArgs),
    /// Regenerate the paper's study: Figs. 3, 5, 7–11 and Tables 3–5, with an index page.
    Paper(commands::study::PaperArgs),
    /// What the quarter car cannot show, as predictions: the half car's load transfer against
    /// the quarter car (each motor's air gap and UEMF, both structures, five surfaces) and the
    /// full vehicle's yaw from one eccentric front motor in an ABS stop (dry, wet, split μ; open
    /// loop and with the driver), with mean ± std over road seeds and an index page.
    VehicleStudy(commands::study::VehicleStudyArgs),
    /// The SRM's static characteristics (paper Fig. 3) and θ_on/θ_off braking map (Fig. 5) for
    /// the motor of a scenario (the default if none is given), as CSV and SVG/PNG plots.
    SrmMap(commands::analysis::SrmMapArgs),
    /// Floquet stability of the motor's stator–rotor gap over a speed range (parametric
    /// resonance of the bearing with the commutated UEMF), as a table, CSV and plot.
    Stability(commands::analysis::StabilityArgs),
    /// Damped modes (natural frequency, damping ratio, shape) of the vertical structure, and at
    /// --speed-kmh also with the linearised UEMF stiffness of the chopping steady state.
    Modes(commands::analysis::ModesArgs),
    /// Frequency responses from the road and from the stator-rotor force to SMA, RS and TD
    /// (Bode plots, CSV), their peaks, and the analytic ride RMS on the ISO 8608 road.
    Frf(commands::analysis::FrfArgs),
    /// A Magic Formula tyre's characteristics from its property file (.tir): the peak μx, μy
    /// and the slips where they peak at three loads, and plots of Fx(κ), Fy(α), the
    /// combined-slip friction ellipse and Mz(α).
    Tire(commands::analysis::TireArgs),
    /// Optimise scenario parameters within bounds by particle swarm or CMA-ES
    /// (docs/DESIGN-STUDIES.md): one objective or a Pareto front of two, with constraints; seeded,
    /// parallel, resumable.
    Optimize(commands::study::OptimizeArgs),
    /// List the named presets: surfaces, road classes, structures, scenarios.
    Presets,
    /// List the scenario parameters: path, unit, default and allowed range (--long adds the
    /// symbol, the meaning and the source).
    Params(commands::info::ParamsArgs),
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

/// Runs a command.
fn dispatch(command: Command) -> Result<()> {
    use commands::{analysis, info, results, run, study};
    match command {
        Command::Run(args) => run::run(args),
        Command::Check(args) => run::check(args),
        Command::Fmu(args) => run::fmu(args),
        Command::Accuracy(args) => analysis::accuracy(args),
        Command::SrmMap(args) => analysis::srm_map(args),
        Command::Stability(args) => analysis::stability(args),
        Command::Modes(args) => analysis::modes(args),
        Command::Frf(args) => analysis::frf(args),
        Command::Tire(args) => analysis::tire(args),
        Command::Sweep(args) => study::sweep(args),
        Command::Paper(args) => study::paper(args),
        Command::VehicleStudy(args) => study::vehicle_study(args),
        Command::Optimize(args) => study::optimize(args),
        Command::Plot(args) => results::plot(args),
        Command::Compare(args) => results::compare(args),
        Command::Stats(args) => results::stats(args),
        Command::Sensitivity(args) => results::sensitivity(args),
        Command::Presets => {
            info::presets();
            Ok(())
        }
        Command::Params(args) => info::params(args),
    }
}

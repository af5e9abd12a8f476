//! The studies of many runs: `sweep` (and `sweep merge`), `paper`, `vehicle-study` and
//! `optimize`, with the progress bar they share.

use std::io::{IsTerminal as _, Write as _};
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Result;
use clap::Subcommand;
use iwmsim::sweep::SweepFile;
use iwmsim::table::Format;
use iwmsim::{paper, run, scenario_file, sweep};

use crate::{ScenarioArgs, overrides, parse_format, source_of};

#[derive(clap::Args)]
pub(crate) struct SweepArgs {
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
}

/// The options the studies (`paper`, `vehicle-study`) share: threads, table format, quietness.
#[derive(clap::Args)]
pub(crate) struct StudyOutput {
    /// Worker threads (default: all cores).
    #[arg(long)]
    jobs: Option<usize>,
    /// Table format: csv, parquet or mat (every table of tables/ also as .parquet or .mat).
    #[arg(long, default_value = "csv", value_parser = parse_format)]
    format: Format,
    /// Print nothing on success.
    #[arg(long, short)]
    quiet: bool,
}

#[derive(clap::Args)]
pub(crate) struct PaperArgs {
    /// Output folder (default: out/paper for the paper's study; out/paper-quick,
    /// out/paper-extended or out/paper-quick-extended; out/paper-<hash> for other settings).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Replace a study of other settings in the folder (a re-run with the same settings replaces
    /// its own without it; another command's folder is refused).
    #[arg(long)]
    force: bool,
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
    #[command(flatten)]
    output: StudyOutput,
}

#[derive(clap::Args)]
pub(crate) struct OptimizeArgs {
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
}

#[derive(Subcommand)]
pub(crate) enum SweepAction {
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

/// `iwmsim paper`.
pub(crate) fn paper(args: PaperArgs) -> Result<()> {
    let PaperArgs { out, force, seeds, speeds, quick, extended, scenario, output: StudyOutput { jobs, format, quiet } } = args;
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
    let out = match out {
        Some(out) => out,
        None => settings.default_out_dir()?,
    };
    let bar = ProgressBar::new(quiet);
    warn_jobs(jobs);
    let report = paper::run(&out, &settings, jobs, force, &|done, total| {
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
    study_tables(&out, format, quiet, &report)
}

/// What a study (`paper`, `vehicle-study`) does after its runs: its tables of `out` also in
/// `format`, and the warning that names its failed runs.
fn study_tables(out: &Path, format: Format, quiet: bool, report: &paper::PaperReport) -> Result<()> {
    let converted = iwmsim::table::convert_dir(&out.join("tables"), format)?;
    if !quiet && !converted.is_empty() {
        println!("tables          {} also as .{}", converted.len(), format.extension());
    }
    if let Some(summary) = &report.failure_summary {
        eprintln!("warning: {summary} They are listed in {}.", report.index.display());
    }
    Ok(())
}

#[derive(clap::Args)]
pub(crate) struct VehicleStudyArgs {
    /// Output folder (default: out/vehicle-study; out/vehicle-study-quick with --quick;
    /// out/vehicle-study-<hash> for other settings).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Replace a study of other settings in the folder (a re-run with the same settings
    /// resumes its own without it; another command's folder is refused).
    #[arg(long)]
    force: bool,
    /// Road seeds per configuration (mean ± std over seeds 1..=N) (default: 10, or 2 with
    /// --quick).
    #[arg(long)]
    seeds: Option<u64>,
    /// A reduced study for a quick look: 2 seeds unless --seeds says otherwise, dry asphalt and
    /// snow for the load transfer, dry asphalt and split μ for the eccentric motor.
    #[arg(long)]
    quick: bool,
    /// The eccentric front left motor's static eccentricity over the air gap (default: 0.4, the
    /// paper's static case).
    #[arg(long)]
    eccentricity: Option<f64>,
    /// The scenario every run starts from (default: the embedded one), and overrides applied
    /// to every run before the study's own (e.g. --set vehicle.cg_height=0.6).
    #[command(flatten)]
    scenario: ScenarioArgs,
    #[command(flatten)]
    output: StudyOutput,
}

/// `iwmsim vehicle-study`.
pub(crate) fn vehicle_study(args: VehicleStudyArgs) -> Result<()> {
    let VehicleStudyArgs { out, force, seeds, quick, eccentricity, scenario, output: StudyOutput { jobs, format, quiet } } = args;
    let mut study = paper::vehicle::VehicleStudy::of(quick);
    if let Some(seeds) = seeds {
        study.seeds = seeds;
    }
    if let Some(e) = eccentricity {
        study.eccentricity_x = e;
    }
    study.base = overrides(&scenario.sets)?;
    study.source = source_of(scenario.scenario, scenario.preset);
    // Refuse a bad scenario, override or setting before the study starts.
    study.validate()?;
    let out = match out {
        Some(out) => out,
        None => study.default_out_dir()?,
    };
    let bar = ProgressBar::new(quiet);
    warn_jobs(jobs);
    let report = paper::vehicle::run(&out, &study, jobs, force, &|done, total| {
        bar.show(done, total);
        true
    })?;
    if !quiet {
        println!(
            "vehicle-study   {} runs ({} seeds) in {:.1} s -> {}",
            report.runs,
            report.seeds,
            report.wall_time_s,
            report.index.display()
        );
    }
    study_tables(&out, format, quiet, &report)
}

/// `iwmsim optimize`.
pub(crate) fn optimize(args: OptimizeArgs) -> Result<()> {
    let OptimizeArgs { problem, out, jobs, force, quiet } = args;
    let p = iwmsim::optimize::Problem::read(&problem)?;
    let out = out.unwrap_or_else(|| run::study_out_dir(&p.name));
    let started = Instant::now();
    let names = p.objective_names.clone();
    warn_jobs(jobs);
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
                use iwmsim::number::{metric, quantity};
                for (path, v) in p.paths.iter().zip(&pt.x) {
                    println!("{label:<15} {path} = {}", quantity(*v, &iwmsim::table::display_unit(path)));
                }
                for (k, (n, v)) in names.iter().zip(&pt.eval.objectives).enumerate() {
                    println!("objective       {n} = {}", quantity(*v, &p.objective_unit(k)));
                }
                for (f, v) in &rec.figures {
                    println!("figure          {f} = {}", metric(f, *v));
                }
            }
            None => println!("best            no feasible point was found: relax the constraints or widen the bounds"),
        }
        println!(
            "files           {}",
            report.files.iter().filter_map(|f| f.file_name()).map(|f| f.to_string_lossy().into_owned()).collect::<Vec<_>>().join(", ")
        );
    }
    Ok(())
}

/// `iwmsim sweep`, and `iwmsim sweep merge`.
pub(crate) fn sweep(args: SweepArgs) -> Result<()> {
    let SweepArgs { action, sweep, out, jobs, shard, format, quiet } = args;
    match action {
        Some(SweepAction::Merge { dirs, out, quiet }) => {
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
        None => {
            let shard = shard.map(|s| parse_shard(&s)).transpose()?;
            warn_jobs(jobs);
            sweep_cmd(&sweep.unwrap_or_default(), out, sweep::SweepOptions { jobs, shard }, format, quiet)
        }
    }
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
    let out = out.unwrap_or_else(|| run::study_out_dir(&name));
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

/// Says on stderr when `--jobs` is past the workers the library runs ([`sweep::capped_jobs`]).
fn warn_jobs(jobs: Option<usize>) {
    if let (_, Some(note)) = sweep::capped_jobs(jobs) {
        eprintln!("warning: --jobs: {note}");
    }
}

//! One run into a folder: the time series (`timeseries.csv`) and the summary (`summary.json`:
//! version, seed, status, metrics, model facts, run facts and the fully resolved scenario, so a
//! result can always be reproduced).

use std::path::{Path, PathBuf};
use std::time::Instant;

use std::io::Write as _;

use iwmsim_core::{NoRecorder, Outcome, Recorder, ResolvedScenario, Sample, Shared, Simulation, StopReason};

use crate::error::{Error, IoContext, Result};
use crate::summary::RunSummary;
use crate::table::{Format, Table, Values};
use crate::write::{AtomicFile, CsvRecorder, commit_all, remove_stale_files};

/// The time-series files of a run folder, one per format.
const SERIES_FORMATS: [Format; 3] = [Format::Csv, Format::Parquet, Format::Mat];

/// What [`run_to_folder`] did.
#[derive(Debug, Clone)]
pub struct RunReport {
    /// The outcome: metrics, stop reason, final state.
    pub outcome: Outcome,
    /// The summary written to `summary.json`.
    pub summary: RunSummary,
    /// Wall time of the simulation \[s\].
    pub wall_time_s: f64,
    /// The folder written.
    pub out: PathBuf,
    /// Rows of the time series written (None without one).
    pub timeseries_rows: Option<u64>,
}

/// How [`run_to_folder`] runs and writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RunOptions {
    /// Write `timeseries.csv`.
    pub timeseries: bool,
    /// Record the lead-in's rows (negative times) in the time series.
    pub lead_in_rows: bool,
    /// Replace the results of a different scenario in the folder.
    pub force: bool,
    /// The format of the time series: `timeseries.csv`, `.parquet` or `.mat`.
    pub format: Format,
}

impl Default for RunOptions {
    fn default() -> Self {
        Self { timeseries: true, lead_in_rows: true, force: false, format: Format::Csv }
    }
}

/// A short stable hash of a resolved scenario (FNV-1a 64 of its JSON, 8 hex digits).
pub fn scenario_hash(resolved: &ResolvedScenario) -> String {
    let text = serde_json::to_string(resolved).unwrap_or_default();
    crate::sweep::fnv1a(&text)[..8].to_string()
}

/// The default output folder of a scenario: `out/<name>` with the name made file-safe, and
/// `out/<name>-<hash>` when overrides changed it (so a varied run never lands on the
/// baseline's results).
pub fn default_out_dir(resolved: &ResolvedScenario, overridden: bool) -> PathBuf {
    let name = folder_name(&resolved.name, "run");
    Path::new("out").join(if overridden { format!("{name}-{}", scenario_hash(resolved)) } else { name })
}

/// `name` as one folder name: every character but ASCII letters, digits, `-` and `_` becomes
/// `_`, so that no name (`../../x`, `/abs/path`) leads out of the folder it is joined to;
/// `fallback` for an empty name.
pub fn folder_name(name: &str, fallback: &str) -> String {
    let s: String = name.chars().map(|c| if c.is_ascii_alphanumeric() || c == '-' || c == '_' { c } else { '_' }).collect();
    if s.is_empty() { fallback.to_string() } else { s }
}

/// The default folder of a study named `name` (a sweep, an optimisation): `out/<name>`, the name
/// made one folder name ([`folder_name`]).
pub fn study_out_dir(name: &str) -> PathBuf {
    Path::new("out").join(folder_name(name, "study"))
}

/// Builds and runs `resolved` into `out`: `summary.json` and (with `timeseries`)
/// `timeseries.csv`, committed together when the run has succeeded. A failed run commits no
/// file and leaves no folder it created; a run without a time series removes an old one, so
/// the folder never mixes two runs.
pub fn run_to_folder(resolved: &ResolvedScenario, out: &Path, options: &RunOptions) -> Result<RunReport> {
    let sim = resolved.build().map_err(|error| Error::Scenario { origin: resolved.name.clone(), error })?;
    crate::folder::check_run(out, &serde_json::to_value(resolved).unwrap_or_default(), options.force)?;
    let created = !out.exists();
    std::fs::create_dir_all(out).io("create the output folder", out)?;
    remove_stale_files(out);
    let result = run_into(resolved, &sim, out, options);
    if result.is_err() && created {
        let _ = std::fs::remove_dir(out); // only if empty
    }
    result
}

fn run_into(resolved: &ResolvedScenario, sim: &Simulation, out: &Path, options: &RunOptions) -> Result<RunReport> {
    let (ts_path, summary_path) = (out.join(format!("timeseries.{}", options.format.extension())), out.join("summary.json"));
    for p in [&ts_path, &summary_path] {
        if p.is_dir() {
            return Err(Error::io(
                "write",
                p,
                std::io::Error::new(std::io::ErrorKind::IsADirectory, "a folder stands where the file goes"),
            ));
        }
    }
    let Recorded { outcome, summary, wall_time_s, series } =
        run_recorded(resolved, sim, options.timeseries.then_some((ts_path.as_path(), options.format)), options.lead_in_rows, None)?;
    let json = serde_json::to_string_pretty(&summary).map_err(|e| Error::Input(format!("cannot write the summary: {e}")))? + "\n";
    let mut summary_file = AtomicFile::create(&summary_path)?;
    summary_file.writer().write_all(json.as_bytes()).io("write", &summary_path)?;
    // The time series of another format (or of none) from an earlier run goes.
    let others: Vec<PathBuf> = SERIES_FORMATS
        .iter()
        .map(|f| out.join(format!("timeseries.{}", f.extension())))
        .filter(|p| series.is_none() || *p != ts_path)
        .collect();
    let (files, remove, timeseries_rows) = match series {
        Some((file, rows)) => (vec![file, summary_file], others, Some(rows)),
        None => (vec![summary_file], others, None),
    };
    let remove: Vec<PathBuf> = remove.into_iter().filter(|p| p.exists()).collect();
    commit_all(files, &remove)?;
    Ok(RunReport { outcome, summary, wall_time_s, out: out.to_path_buf(), timeseries_rows })
}

/// A run with its summary and, if asked, its time series staged (not yet committed).
pub(crate) struct Recorded {
    pub(crate) outcome: Outcome,
    pub(crate) summary: RunSummary,
    pub(crate) wall_time_s: f64,
    /// The staged `timeseries.csv` and its row count.
    pub(crate) series: Option<(AtomicFile, u64)>,
}

/// Runs `sim` (built from `resolved`), streaming the time series into a staged file at
/// `timeseries` if given (the lead-in's rows too with `lead_in_rows`), and makes its summary: the
/// one run of both `run_to_folder` and a sweep's case, whose runs share road chunks and
/// lead-ins through `shared`.
pub(crate) fn run_recorded(
    resolved: &ResolvedScenario,
    sim: &Simulation,
    timeseries: Option<(&Path, Format)>,
    lead_in_rows: bool,
    shared: Option<&Shared>,
) -> Result<Recorded> {
    let started = Instant::now();
    let run = |rec: &mut dyn Recorder| match shared {
        Some(shared) => sim.run_shared(rec, shared),
        None => sim.run(rec),
    };
    let (outcome, series) = match timeseries {
        Some((path, Format::Csv)) => {
            let mut rec = CsvRecorder::new(path, sim.columns())?;
            let outcome = if lead_in_rows { run(&mut rec) } else { run(&mut WindowOnly(&mut rec)) }.map_err(Error::Run)?;
            let rows = rec.rows;
            (outcome, Some((rec.finish()?, rows)))
        }
        Some((path, format)) => {
            // Parquet and MAT files are written whole: the samples are kept in memory.
            let columns = sim.columns();
            let mut rec = iwmsim_core::VecRecorder::default();
            let outcome = if lead_in_rows { run(&mut rec) } else { run(&mut WindowOnly(&mut rec)) }.map_err(Error::Run)?;
            let table = Table {
                headers: columns.iter().map(|c| c.header()).collect(),
                columns: columns.iter().map(|c| Values::Numbers(rec.samples.iter().map(|s| Some(c.value(s))).collect())).collect(),
            };
            let mut file = AtomicFile::create(path)?;
            file.writer().write_all(&table.to_bytes(format, "timeseries")?).io("write", path)?;
            (outcome, Some((file, rec.samples.len() as u64)))
        }
        None => (run(&mut NoRecorder).map_err(Error::Run)?, None),
    };
    let wall_time_s = started.elapsed().as_secs_f64();
    let summary = RunSummary::of(resolved, sim, &outcome, wall_time_s);
    Ok(Recorded { outcome, summary, wall_time_s, series })
}

/// Passes on only the samples of the measurement window (t ≥ 0).
struct WindowOnly<'a, R: Recorder>(&'a mut R);

impl<R: Recorder> Recorder for WindowOnly<'_, R> {
    fn record(&mut self, sample: Sample) {
        if sample.t >= 0.0 {
            self.0.record(sample);
        }
    }

    fn records_lead_in(&self) -> bool {
        false
    }
}

/// Whether the run was flagged as accelerating under braking.
pub fn accelerated(outcome: &Outcome) -> bool {
    outcome.warnings.iter().any(|w| matches!(w, iwmsim_core::metrics::Warning::AcceleratedUnderBraking { .. }))
}

/// Whether the window ended at the time limit before the manoeuvre completed.
pub fn unfinished(outcome: &Outcome) -> bool {
    outcome.stop == StopReason::TimeLimit
}

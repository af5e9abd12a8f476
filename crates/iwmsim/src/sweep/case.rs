//! One case of a sweep: its run, its record (`cases/<id>/summary.json`) and the key that tells
//! whether a record is still the case's.

use std::io::Write as _;
use std::path::Path;

use iwmsim_core::ResolvedScenario;

use super::Case;
use crate::error::{Error, IoContext, Result};
use crate::run::run_recorded;
use crate::scenario_file::{self, Source};
use crate::summary::{CaseRecord, RunSummary};
use crate::write::{AtomicFile, commit_all, remove_stale_files};

/// A case's `summary.json`: the run's summary (or the failed case's record) beside the case's
/// own fields: its id, the key that tells whether the record is still the case's, the values
/// it sets and the overrides.
#[derive(serde::Serialize)]
struct CaseFile<'a> {
    #[serde(flatten)]
    record: CaseFileRecord<'a>,
    case: String,
    case_key: String,
    base_key: &'a str,
    values: serde_json::Map<String, serde_json::Value>,
    sets: Vec<String>,
}

/// What a case's `summary.json` holds besides the case's fields.
#[derive(serde::Serialize)]
#[serde(untagged)]
enum CaseFileRecord<'a> {
    /// The run's summary.
    Ran(&'a RunSummary),
    /// A failed case: the version and the record (its status, error and seed).
    Failed {
        iwmsim_version: &'static str,
        #[serde(flatten)]
        record: &'a CaseRecord,
    },
}

/// FNV-1a 64: a stable hash of the case key text.
pub(crate) fn fnv1a(text: &str) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// The key of a sweep's base scenario: the hash of the version and the resolved base (its
/// referenced files' contents included), or, when the base alone does not resolve (it needs a
/// case's settings), of its text. Each case records it, and `sweep.json` too, so that a merge
/// refuses shards run on different bases and records left by another sweep.
pub(crate) fn base_key(base: &Source) -> String {
    let version = env!("CARGO_PKG_VERSION");
    match scenario_file::resolve(base, &[]) {
        Ok(s) => fnv1a(&format!("{version}{}", serde_json::to_string(&s).unwrap_or_default())),
        Err(_) => fnv1a(&format!("{version}{}{}", base.origin(), base.text().unwrap_or_default())),
    }
}

/// The writing of a case's files: its folder, its record and time series landing together.
pub(super) type Landing = Box<dyn FnOnce() -> Result<()> + Send>;

/// Runs a case's [`Landing`]: at once, or on a thread that writes beside the workers
/// ([`run_all_here`]).
pub(super) type Commit<'a> = &'a (dyn Fn(Landing) -> Result<()> + Sync);

/// Creates a case's folder `dir`, clearing the temporary files a case stopped mid-write (the
/// process killed) leaves.
fn case_folder(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).io("create", dir)?;
    remove_stale_files(dir);
    Ok(())
}

/// Runs one case into `dir` (its folder) and returns its record; `commit` lands its files.
/// Errors of the case itself (bad scenario, failed run) are recorded, not returned; only I/O
/// errors are returned.
pub(super) fn run_case(
    base: &Source,
    base_key: &str,
    case: &Case,
    dir: &Path,
    timeseries: bool,
    commit: Commit<'_>,
    shared: &iwmsim_core::Shared,
) -> Result<CaseRecord> {
    let sets = case.sets();
    let resolved = scenario_file::resolve(base, &case.overrides);
    let key = match &resolved {
        Ok(s) => fnv1a(&format!("{}{}", env!("CARGO_PKG_VERSION"), serde_json::to_string(s).unwrap_or_default())),
        Err(e) => fnv1a(&format!("{}{}{:?}", env!("CARGO_PKG_VERSION"), error_chain(e), sets)),
    };
    let record = dir.join("summary.json");
    if let Ok(text) = std::fs::read_to_string(&record)
        && let Ok(old) = serde_json::from_str::<serde_json::Value>(&text)
        && old["case_key"] == key.as_str()
        && old["base_key"] == base_key
        && let Some(kept) = CaseRecord::read(&old)
    {
        return Ok(kept);
    }
    // A time series streams into the folder during the run; a record alone is written with it.
    if timeseries {
        case_folder(dir)?;
    }
    let values: serde_json::Map<String, serde_json::Value> =
        case.values.iter().map(|(k, v)| (k.clone(), serde_json::to_value(v).unwrap_or(serde_json::Value::Null))).collect();
    let outcome = resolved.and_then(|resolved| run_resolved(&resolved, dir, timeseries, shared));
    let mut series = None;
    let (ran, result) = match outcome {
        // Reading or writing failed: not a property of the case. No record is kept, so a
        // re-run retries it.
        Err(e @ Error::Io { .. }) => return Err(e),
        Ok((summary, staged)) => {
            series = staged;
            let r = CaseRecord::ran(&summary);
            (Some(summary), r)
        }
        Err(e) => (None, CaseRecord::failed(error_chain(&e), case.seed)),
    };
    let record_of = match &ran {
        Some(summary) => CaseFileRecord::Ran(summary),
        None => CaseFileRecord::Failed { iwmsim_version: env!("CARGO_PKG_VERSION"), record: &result },
    };
    let summary = CaseFile { record: record_of, case: case.id(), case_key: key, base_key, values, sets };
    let text = serde_json::to_string_pretty(&summary).unwrap_or_default() + "\n";
    let dir = dir.to_path_buf();
    commit(Box::new(move || {
        if !timeseries {
            case_folder(&dir)?;
        }
        let mut file = AtomicFile::create(&record)?;
        file.writer().write_all(text.as_bytes()).io("write", &record)?;
        // The time series and the record land together: a record never lacks its series.
        commit_all(series.into_iter().chain([file]).collect(), &[])
    }))?;
    Ok(result)
}

/// Builds and runs one resolved case and returns its summary and, if asked, its time series
/// staged in `dir` (committed with the record).
fn run_resolved(
    resolved: &ResolvedScenario,
    dir: &Path,
    timeseries: bool,
    shared: &iwmsim_core::Shared,
) -> Result<(RunSummary, Option<AtomicFile>)> {
    let sim = resolved.build().map_err(|error| Error::Scenario { origin: resolved.name.clone(), error })?;
    let ts_path = dir.join("timeseries.csv");
    let run = run_recorded(resolved, &sim, timeseries.then_some((ts_path.as_path(), crate::table::Format::Csv)), true, Some(shared))?;
    Ok((run.summary, run.series.map(|(file, _)| file)))
}

/// An error with its causes, as one line (the form recorded in a case's summary): a model's
/// error as the core words it.
fn error_chain(e: &Error) -> String {
    use std::error::Error as _;
    if let Error::Run(core) | Error::Scenario { error: core, .. } = e {
        return core.to_string();
    }
    let mut text = e.to_string();
    let mut cause = e.source();
    while let Some(c) = cause {
        text.push_str(": ");
        text.push_str(&c.to_string());
        cause = c.source();
    }
    text
}

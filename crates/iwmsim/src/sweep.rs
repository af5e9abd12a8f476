//! Sweeps: a grid over any scenario fields (cartesian product) times a list of road seeds, run
//! in parallel into one tidy results table (`iwmsim sweep`, and any Rust program).
//!
//! Data safety: every case writes `cases/<id>/summary.json` atomically when it ends (ok or
//! failed, with its error) and that file is the record that the case is done; a re-run of the
//! same sweep skips every case whose record carries the same case key (a hash of its fully
//! resolved scenario and the iwmsim version), so an interrupted sweep resumes where it stopped
//! and an edited one recomputes only what changed. `results.csv` is written last, atomically, so
//! a file of that name is always complete.

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Instant;

use iwmsim_core::ResolvedScenario;
use rayon::prelude::*;
use serde::Deserialize;

use crate::error::{Error, IoContext, Result};
use crate::overrides::Override;
use crate::run::run_recorded;
use crate::scenario_file::{self, Source};
use crate::summary::{CaseRecord, RunSummary};
use crate::write::{AtomicFile, commit_all, remove_stale_files, write_atomic};

/// A sweep file (or the same definition built in code).
#[derive(Debug, Clone, Default, PartialEq, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct SweepFile {
    /// Name (default: the file stem); the default output folder is `out/<name>`.
    pub name: Option<String>,
    /// Free text.
    #[serde(default)]
    pub description: String,
    /// Base scenario file, relative to the sweep file (default: the embedded default).
    pub scenario: Option<String>,
    /// Base preset instead of a file.
    pub preset: Option<String>,
    /// Road seeds; every grid point runs once per seed (default: the base scenario's seed): a
    /// list, or a count N for seeds 1..=N.
    pub seeds: Option<Seeds>,
    /// Write each case's time series too.
    #[serde(default)]
    pub timeseries: bool,
    /// Fixed overrides for every case: `"path" = value`.
    #[serde(default)]
    pub set: toml::Table,
    /// The grid: `"path" = [values…]`; cases are the cartesian product.
    #[serde(default)]
    pub grid: toml::Table,
    /// Axes varied together: `"path" = [values…]`, all of one length.
    #[serde(default)]
    pub zip: toml::Table,
    /// A sampled design: `n`, `method` (random, lhs, sobol, halton), `seed` (of the design,
    /// default 1), `scramble` (Sobol, default true) and `"path" = "distribution"` for each
    /// sampled parameter ([`crate::design`]).
    pub sample: Option<toml::Table>,
}

/// The road seeds of a sweep: a list, or a count N (seeds 1..=N).
#[derive(Debug, Clone, PartialEq, Deserialize, serde::Serialize)]
#[serde(untagged)]
pub enum Seeds {
    /// Seeds 1..=N.
    Count(u64),
    /// These seeds.
    List(Vec<u64>),
}

/// The sampled points of a `[sample]` table: each a list of (path, value).
fn sample_points(table: &toml::Table) -> Result<Vec<Vec<(String, toml::Value)>>> {
    let bad = |why: String| Error::Input(format!("invalid sweep: [sample] {why}"));
    let n = match table.get("n") {
        Some(toml::Value::Integer(n)) if *n >= 1 => *n as usize,
        Some(other) => return Err(bad(format!("n = {other}: expected a whole number >= 1"))),
        None => return Err(bad("needs n, the number of points".into())),
    };
    let method_name = match table.get("method") {
        Some(toml::Value::String(m)) => m.as_str(),
        Some(other) => return Err(bad(format!("method = {other}: expected \"random\", \"lhs\", \"sobol\" or \"halton\""))),
        None => "sobol",
    };
    let seed = match table.get("seed") {
        Some(toml::Value::Integer(s)) if *s >= 0 => *s as u64,
        Some(other) => return Err(bad(format!("seed = {other}: expected a whole number >= 0"))),
        None => 1,
    };
    let scramble = match table.get("scramble") {
        Some(toml::Value::Boolean(b)) => *b,
        Some(other) => return Err(bad(format!("scramble = {other}: expected true or false"))),
        None => true,
    };
    let saltelli = method_name == "saltelli";
    let morris = method_name == "morris";
    let levels = match table.get("levels") {
        Some(toml::Value::Integer(l)) if *l >= 2 && *l % 2 == 0 => *l as usize,
        Some(other) => return Err(bad(format!("levels = {other}: expected an even whole number >= 2 (Morris)"))),
        None => 4,
    };
    let method =
        if saltelli || morris { crate::design::Method::Sobol { scramble } } else { crate::design::Method::parse(method_name, scramble)? };
    let mut params = Vec::new();
    for (path, v) in table {
        if ["n", "method", "seed", "scramble", "levels"].contains(&path.as_str()) {
            continue;
        }
        let toml::Value::String(text) = v else {
            return Err(bad(format!("\"{path}\" = {v}: expected a distribution as text, e.g. \"uniform(0, 0.4)\"")));
        };
        let info = iwmsim_core::param(path).ok_or_else(|| bad(format!("\"{path}\" is not a parameter (`iwmsim params` lists them)")))?;
        let range = match info.allowed {
            iwmsim_core::Allowed::Range(lo, hi) => (lo, hi),
            iwmsim_core::Allowed::Integer(lo, hi) => (lo as f64, hi as f64),
            iwmsim_core::Allowed::Positive => (f64::MIN_POSITIVE, f64::INFINITY),
            _ => (f64::NEG_INFINITY, f64::INFINITY),
        };
        let integer = matches!(info.allowed, iwmsim_core::Allowed::Integer(..));
        params.push((path.clone(), crate::design::Dist::parse(path, text)?, range, integer));
    }
    if params.is_empty() {
        return Err(bad("samples no parameter: give \"path\" = \"distribution\" entries".into()));
    }
    // A Saltelli design labels each point with its role, in the `saltelli` column (not an
    // override).
    let names: Vec<String> = params.iter().map(|p| p.0.clone()).collect();
    let unit: Vec<(Option<String>, Vec<f64>)> = if saltelli {
        crate::sensitivity::saltelli_unit(n, params.len(), seed)?
            .into_iter()
            .map(|(role, u)| (Some(crate::sensitivity::role_label(role, &names)), u))
            .collect()
    } else if morris {
        // The labels name the parameter by its index in the sample's order and the levels.
        crate::sensitivity::morris_unit(n, params.len(), levels, seed)
            .into_iter()
            .map(|(l, u)| (Some(format!("{l}@{levels}")), u))
            .collect()
    } else {
        crate::design::unit_points(method, n, params.len(), seed)?.into_iter().map(|u| (None, u)).collect()
    };
    Ok(unit
        .iter()
        .map(|(role, u)| {
            let mut point: Vec<(String, toml::Value)> = params
                .iter()
                .zip(u)
                .map(|((path, dist, range, integer), &x)| {
                    let v = dist.value(x, *range);
                    let v = match (integer, &v) {
                        (true, toml::Value::Float(f)) => toml::Value::Integer(f.round() as i64),
                        _ => v,
                    };
                    (path.clone(), v)
                })
                .collect();
            if let Some(r) = role {
                let column = if morris { MORRIS } else { SALTELLI };
                point.push((column.to_string(), toml::Value::String(r.clone())));
            }
            point
        })
        .collect())
}

/// The results column that labels each case of a Saltelli design with its role.
pub const SALTELLI: &str = "saltelli";

/// The results column that labels each case of a Morris design with its trajectory step.
pub const MORRIS: &str = "morris";

/// One case of a sweep.
#[derive(Debug, Clone)]
pub struct Case {
    /// Position in the sweep (0-based); the case folder is `cases/c<index+1>`.
    pub index: usize,
    /// The swept values, in grid order.
    pub values: Vec<(String, toml::Value)>,
    /// The seed, if the sweep lists seeds.
    pub seed: Option<u64>,
    /// The overrides that make this case (fixed, then swept, then the seed).
    pub overrides: Vec<Override>,
}

impl Case {
    /// Folder name.
    pub fn id(&self) -> String {
        format!("c{:04}", self.index + 1)
    }
}

/// Expands a sweep file into its cases: the grid paths in alphabetical order, the last path
/// varying fastest, seeds innermost.
pub fn expand(spec: &SweepFile) -> Result<Vec<Case>> {
    let fixed: Vec<Override> = spec.set.iter().map(|(k, v)| Override::new(k.clone(), v.clone())).collect();
    let mut axes: Vec<(String, Vec<toml::Value>)> = Vec::new();
    for (path, values) in &spec.grid {
        let toml::Value::Array(values) = values else {
            return Err(Error::Input(format!(
                "invalid sweep: grid.\"{path}\" = {values}: expected a non-empty array of values, e.g. [20, 40, 60]"
            )));
        };
        if values.is_empty() {
            return Err(Error::Input(format!("invalid sweep: grid.\"{path}\" is empty: expected a non-empty array of values")));
        }
        axes.push((path.clone(), values.clone()));
    }
    let seeds: Vec<Option<u64>> = match &spec.seeds {
        Some(Seeds::List(s)) if s.is_empty() => {
            return Err(Error::Input("invalid sweep: seeds = []: expected at least one seed, or leave `seeds` out".into()));
        }
        Some(Seeds::Count(0)) => return Err(Error::Input("invalid sweep: seeds = 0: expected a count >= 1 (seeds 1..=N)".into())),
        Some(Seeds::Count(n)) => (1..=*n).map(Some).collect(),
        Some(Seeds::List(s)) => s.iter().copied().map(Some).collect(),
        None => vec![None],
    };
    // The zipped axes: row k takes the k-th value of each.
    let mut zipped: Vec<Vec<(String, toml::Value)>> = vec![Vec::new()];
    if !spec.zip.is_empty() {
        let mut len = None;
        for (path, values) in &spec.zip {
            let toml::Value::Array(values) = values else {
                return Err(Error::Input(format!("invalid sweep: zip.\"{path}\" = {values}: expected an array of values")));
            };
            match len {
                None => len = Some(values.len()),
                Some(l) if l != values.len() => {
                    return Err(Error::Input(format!(
                        "invalid sweep: zip.\"{path}\" has {} values, the other zipped axes {l}: zipped axes must be of one length",
                        values.len()
                    )));
                }
                _ => {}
            }
        }
        let len = len.unwrap_or(0);
        if len == 0 {
            return Err(Error::Input("invalid sweep: the zipped axes are empty".into()));
        }
        zipped = (0..len)
            .map(|k| {
                spec.zip.iter().map(|(p, v)| (p.clone(), v.as_array().map(|a| a[k].clone()).unwrap_or(toml::Value::Integer(0)))).collect()
            })
            .collect();
    }
    for path in spec.grid.keys() {
        if spec.zip.contains_key(path) || spec.sample.as_ref().is_some_and(|t| t.contains_key(path)) {
            return Err(Error::Input(format!("invalid sweep: \"{path}\" is varied twice (in more than one of [grid], [zip], [sample])")));
        }
    }
    if let Some(t) = &spec.sample
        && let Some(path) = spec.zip.keys().find(|p| t.contains_key(*p))
    {
        return Err(Error::Input(format!("invalid sweep: \"{path}\" is varied twice (in [zip] and [sample])")));
    }
    // The design's points (outermost, so a grown sample appends cases and keeps the old ones
    // at their places), then the zipped rows, then the grid, then the seeds.
    let sampled = match &spec.sample {
        Some(t) => sample_points(t)?,
        None => vec![Vec::new()],
    };
    let mut points: Vec<Vec<(String, toml::Value)>> =
        sampled.iter().flat_map(|s| zipped.iter().map(move |z| s.iter().chain(z.iter()).cloned().collect())).collect();
    for (path, values) in &axes {
        points = points
            .into_iter()
            .flat_map(|p| {
                values.iter().map(move |v| {
                    let mut q = p.clone();
                    q.push((path.clone(), v.clone()));
                    q
                })
            })
            .collect();
    }
    let mut cases = Vec::new();
    for p in points {
        for seed in &seeds {
            let mut overrides = fixed.clone();
            overrides.extend(p.iter().filter(|(k, _)| k != SALTELLI && k != MORRIS).map(|(k, v)| Override::new(k.clone(), v.clone())));
            if let Some(s) = seed {
                overrides.push(Override::new("seed", *s as i64));
            }
            cases.push(Case { index: cases.len(), values: p.clone(), seed: *seed, overrides });
        }
    }
    Ok(cases)
}

/// A case's `summary.json`: the run's summary (or the failed case's record) beside the case's
/// own fields: its id, the key that tells whether the record is still the case's, the values
/// it sets and the overrides.
#[derive(serde::Serialize)]
struct CaseFile<'a> {
    #[serde(flatten)]
    record: CaseFileRecord<'a>,
    case: String,
    case_key: String,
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

/// The writing of a case's files: its folder, its record and time series landing together.
type Landing = Box<dyn FnOnce() -> Result<()> + Send>;

/// Runs a case's [`Landing`]: at once, or on a thread that writes beside the workers
/// ([`run_all_here`]).
type Commit<'a> = &'a (dyn Fn(Landing) -> Result<()> + Sync);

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
fn run_case(
    base: &Source,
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
    let summary = CaseFile { record: record_of, case: case.id(), case_key: key, values, sets };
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

/// A lock on a sweep folder: one writer at a time. The lock file holds the writer's process
/// id; a lock whose process no longer runs is taken over.
#[derive(Debug)]
pub struct FolderLock {
    path: PathBuf,
}

impl FolderLock {
    /// Takes the lock of `dir` (creating `dir/.iwmsim.lock`), or says who holds it.
    pub fn acquire(dir: &Path) -> Result<Self> {
        std::fs::create_dir_all(dir).io("create", dir)?;
        let path = dir.join(".iwmsim.lock");
        for _ in 0..2 {
            match std::fs::OpenOptions::new().write(true).create_new(true).open(&path) {
                Ok(mut f) => {
                    f.write_all(std::process::id().to_string().as_bytes()).io("write", &path)?;
                    return Ok(Self { path });
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                    let holder = std::fs::read_to_string(&path).unwrap_or_default();
                    let pid = holder.trim().parse::<u32>().ok();
                    let proc = Path::new("/proc");
                    let stale =
                        proc.join("self").exists() && pid.is_some_and(|p| p != std::process::id() && !proc.join(p.to_string()).exists());
                    if !stale {
                        return Err(Error::Input(format!(
                            "{} is in use by another iwmsim (process {}): wait for it to finish, or give another --out (if no such process runs, delete {})",
                            dir.display(),
                            pid.map_or("?".to_string(), |p| p.to_string()),
                            path.display()
                        )));
                    }
                    let _ = std::fs::remove_file(&path);
                }
                Err(e) => return Err(Error::io("create", &path, e)),
            }
        }
        Err(Error::Input(format!("cannot take the lock {}", path.display())))
    }
}

impl Drop for FolderLock {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.path);
    }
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

impl Case {
    /// The overrides in their text form, `path=value`.
    pub fn sets(&self) -> Vec<String> {
        self.overrides.iter().map(|o| o.to_string()).collect()
    }
}

/// Told of each finished case: `(done, total)`; returning false stops the sweep (the cases not
/// yet started are skipped, unrecorded, so a re-run resumes them). Called from the worker threads.
pub type Progress<'a> = &'a (dyn Fn(usize, usize) -> bool + Sync);

/// How [`run_sweep`] runs.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SweepOptions {
    /// Worker threads (all cores if None).
    pub jobs: Option<usize>,
    /// Run only shard `k` of `n` (1-based): the cases whose position modulo n is k − 1, for
    /// batch schedulers (a SLURM job array); [`merge`] joins the shards.
    pub shard: Option<(usize, usize)>,
}

/// A pool of `jobs` worker threads (all cores if None); the error names the count asked for.
pub fn worker_pool(jobs: Option<usize>) -> Result<rayon::ThreadPool> {
    rayon::ThreadPoolBuilder::new().num_threads(jobs.unwrap_or(0)).build().map_err(|e| {
        let count = jobs.map_or_else(|| "the".to_string(), |n| n.to_string());
        Error::Input(format!("cannot start {count} worker threads: {e}"))
    })
}

/// Runs every case (in parallel on `jobs` threads, all cores if None) into `out/cases/`, and
/// returns the records in case order.
pub fn run_all(
    base: &Source,
    cases: &[Case],
    out: &Path,
    jobs: Option<usize>,
    timeseries: bool,
    progress: Progress<'_>,
) -> Result<Vec<CaseRecord>> {
    worker_pool(jobs)?.install(|| run_all_here(base, cases, out, timeseries, progress))
}

/// [`run_all`] on the threads of the rayon pool it is called from (the global pool outside
/// one), so that a caller can run other work on the same threads beside the cases.
pub fn run_all_here(base: &Source, cases: &[Case], out: &Path, timeseries: bool, progress: Progress<'_>) -> Result<Vec<CaseRecord>> {
    let _lock = FolderLock::acquire(out)?;
    let cases_dir = out.join("cases");
    std::fs::create_dir_all(&cases_dir).io("create", &cases_dir)?;
    let done = AtomicUsize::new(0);
    let stop = AtomicBool::new(false);
    // The cases share their roads (one per seed and class, generated once) and their lead-ins
    // across the workers, for this sweep only: the results are identical.
    let shared = iwmsim_core::Shared::default();
    // The cases' files land on a thread of their own, so that no worker waits for the disk's
    // sync: each file is still synced before it replaces its destination, and every file
    // handed over has landed (or its error is the case's) before this returns.
    let (mut records, unwritten) = std::thread::scope(|scope| {
        let (tx, rx) = std::sync::mpsc::channel::<(usize, Landing)>();
        let writer = scope.spawn(move || rx.into_iter().filter_map(|(k, land)| land().err().map(|e| (k, e))).collect::<Vec<_>>());
        let records: Vec<Result<CaseRecord>> = cases
            .par_iter()
            .enumerate()
            .map(|(k, case)| {
                if stop.load(Ordering::Relaxed) {
                    return Err(Error::Interrupted);
                }
                // Without the writer (it cannot have stopped unless it panicked) the files land here.
                let commit = |land| tx.send((k, land)).or_else(|unsent| (unsent.0.1)());
                let r = run_case(base, case, &cases_dir.join(case.id()), timeseries, &commit, &shared);
                if !progress(done.fetch_add(1, Ordering::Relaxed) + 1, cases.len()) {
                    stop.store(true, Ordering::Relaxed);
                }
                r
            })
            .collect();
        drop(tx);
        (records, writer.join().unwrap_or_else(|panic| std::panic::resume_unwind(panic)))
    });
    for (k, e) in unwritten {
        records[k] = Err(e);
    }
    if stop.load(Ordering::Relaxed) {
        let recorded = records.iter().filter(|r| r.is_ok()).count();
        return Err(Error::Input(format!(
            "the sweep was stopped after {recorded} of {} cases; every finished case is recorded, so a re-run resumes",
            cases.len()
        )));
    }
    let failed: Vec<(usize, String)> =
        records.iter().zip(cases).filter_map(|(r, c)| r.as_ref().err().map(|e| (c.index, e.to_string()))).collect();
    if let Some((index, first)) = failed.first() {
        return Err(Error::Input(format!(
            "{} of {} cases could not be written and were not recorded, so a re-run retries them (the others are kept); the first, case c{:04}: {first}",
            failed.len(),
            cases.len(),
            index + 1
        )));
    }
    Ok(records.into_iter().filter_map(|r| r.ok()).collect())
}

/// A case's metrics as cells under `names` ([`metric_names`], the same serialisation), empty
/// for a failed case.
fn metric_cells(metrics: Option<&iwmsim_core::Metrics>, names: &[String]) -> Vec<String> {
    let metrics = metrics.map_or(serde_json::Value::Null, |m| serde_json::to_value(m).unwrap_or_default());
    names
        .iter()
        .map(|n| match &metrics[n] {
            serde_json::Value::Number(x) => x.to_string(),
            serde_json::Value::Null => String::new(),
            other => other.to_string(),
        })
        .collect()
}

/// The metric names of a quarter car (the vehicle's and its corner's), in alphabetical order.
pub fn metric_names() -> Vec<String> {
    let one = iwmsim_core::Metrics { corners: vec![Default::default()], ..Default::default() };
    match serde_json::to_value(one) {
        Ok(serde_json::Value::Object(m)) => m.keys().cloned().collect(),
        _ => Vec::new(),
    }
}

fn csv_escape(s: &str) -> String {
    if s.contains([',', '"', '\n']) { format!("\"{}\"", s.replace('"', "\"\"")) } else { s.to_string() }
}

/// Writes the tidy results table: one row per case, in case order.
pub fn write_results(path: &Path, cases: &[Case], results: &[CaseRecord]) -> Result<()> {
    let paths: Vec<String> = cases.first().map(|c| c.values.iter().map(|(k, _)| k.clone()).collect()).unwrap_or_default();
    let names = metric_names();
    let mut text = String::from("case");
    for p in &paths {
        text.push(',');
        text.push_str(&csv_escape(p));
    }
    text.push_str(",seed,status,error,warnings");
    for n in &names {
        text.push(',');
        text.push_str(n);
    }
    text.push('\n');
    for (c, r) in cases.iter().zip(results) {
        text.push_str(&c.id());
        for (_, v) in &c.values {
            text.push(',');
            text.push_str(&csv_escape(&match v {
                toml::Value::String(s) => s.clone(),
                other => other.to_string(),
            }));
        }
        text.push(',');
        text.push_str(&r.seed.map(|s| s.to_string()).unwrap_or_default());
        text.push(',');
        text.push_str(r.status.as_str());
        text.push(',');
        text.push_str(&csv_escape(r.error.as_deref().unwrap_or("")));
        text.push(',');
        text.push_str(&r.warning_codes().join(";"));
        for cell in metric_cells(r.metrics.as_ref(), &names) {
            text.push(',');
            text.push_str(&cell);
        }
        text.push('\n');
    }
    write_atomic(path, text.as_bytes())
}

/// What [`run_sweep`] did.
#[derive(Debug, Clone)]
pub struct SweepReport {
    /// The sweep's name.
    pub name: String,
    /// The cases, in order.
    pub cases: Vec<Case>,
    /// Their records, in case order.
    pub results: Vec<CaseRecord>,
    /// The folder written (`results.csv`, `sweep.json`, `cases/`).
    pub out: PathBuf,
    /// Wall time \[s\].
    pub wall_time_s: f64,
}

impl SweepReport {
    /// Cases whose record says failed.
    pub fn failed(&self) -> usize {
        self.results.iter().filter(|r| !r.ok()).count()
    }

    /// Cases this invocation computed (the others were read back from earlier records).
    pub fn computed(&self) -> usize {
        self.results.iter().filter(|r| r.computed).count()
    }
}

impl SweepFile {
    /// Reads a sweep file.
    pub fn read(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).io("read sweep file", path)?;
        toml::from_str(&text).map_err(|e| Error::Parse { what: "sweep file", origin: path.display().to_string(), message: e.to_string() })
    }

    /// The base scenario: `scenario` (relative to `dir`, the sweep file's folder), `preset`, or
    /// the embedded default.
    pub fn base(&self, dir: &Path) -> Result<Source> {
        match (&self.scenario, &self.preset) {
            (Some(_), Some(_)) => Err(Error::Input("invalid sweep: give `scenario` or `preset`, not both".into())),
            (Some(p), None) => Ok(Source::File(dir.join(p))),
            (None, Some(n)) => Ok(Source::Preset(n.clone())),
            (None, None) => Ok(Source::Default),
        }
    }
}

/// Runs the sweep `spec` on the base scenario `base` into `out` (resumable: a re-run skips
/// the cases already recorded) on `jobs` threads (all cores if None), and writes
/// `results.csv` and `sweep.json`. `name` is recorded in `sweep.json`.
pub fn run_sweep(
    spec: &SweepFile,
    base: &Source,
    name: &str,
    out: &Path,
    options: &SweepOptions,
    progress: Progress<'_>,
) -> Result<SweepReport> {
    let SweepOptions { jobs, shard } = *options;
    if jobs == Some(0) {
        return Err(Error::Input("invalid --jobs 0: expected at least 1 worker thread".into()));
    }
    let all = expand(spec)?;
    let cases: Vec<Case> = match shard {
        Some((k, n)) if n == 0 || k == 0 || k > n => {
            return Err(Error::Input(format!("invalid --shard {k}/{n}: expected K/N with 1 <= K <= N")));
        }
        Some((k, n)) => all.iter().filter(|c| c.index % n == k - 1).cloned().collect(),
        None => all.clone(),
    };
    if cases.is_empty() {
        return Err(Error::Input(format!("shard {shard:?} of a sweep of {} cases has no case", all.len())));
    }
    // Refuse a sweep whose first case does not even parse: a typo in a path would otherwise
    // fail every case.
    scenario_file::load(base, &cases[0].overrides)
        .map_err(|e| Error::Input(format!("invalid sweep: its first case is not a valid scenario: {e}")))?;
    std::fs::create_dir_all(out).io("create the output folder", out)?;
    let started = Instant::now();
    let results = run_all(base, &cases, out, jobs, spec.timeseries, progress)?;
    write_results(&out.join("results.csv"), &cases, &results)?;
    let mut sweep_json = serde_json::json!({
        "iwmsim_version": env!("CARGO_PKG_VERSION"),
        "name": name,
        "description": spec.description,
        "cases": all.iter().map(|c| serde_json::json!({ "case": c.id(), "sets": c.sets() })).collect::<Vec<_>>(),
        "spec": toml::to_string(spec).unwrap_or_default(),
    });
    if let Some((k, n)) = shard {
        sweep_json["shard"] = serde_json::json!([k, n]);
    }
    write_atomic(&out.join("sweep.json"), (serde_json::to_string_pretty(&sweep_json).unwrap_or_default() + "\n").as_bytes())?;
    Ok(SweepReport { name: name.to_string(), cases, results, out: out.to_path_buf(), wall_time_s: started.elapsed().as_secs_f64() })
}

/// Runs case `index` of `spec` alone into `out/cases/<id>/` and records it exactly as a sweep
/// does (a worker of a distributed sweep; [`run_sweep`] on the same `out` then reads every
/// record back and writes the table). Takes no folder lock: the cases of one sweep are
/// independent, each written atomically.
pub fn run_one(spec: &SweepFile, base: &Source, index: usize, out: &Path) -> Result<CaseRecord> {
    let cases = expand(spec)?;
    let case = cases.get(index).ok_or_else(|| Error::Input(format!("case index {index}: the sweep has {} cases", cases.len())))?;
    let dir = out.join("cases").join(case.id());
    run_case(base, case, &dir, spec.timeseries, &|land| land(), &iwmsim_core::Shared::default())
}

/// Joins the shards of one sweep (`iwmsim sweep --shard K/N` into each of `dirs`) into `out`:
/// every case record is copied once, the table and `sweep.json` written. Refuses folders of
/// different sweeps, a case recorded differently in two folders, and a case no folder has.
/// Merging again gives the same result.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<SweepReport> {
    let started = Instant::now();
    let read = |d: &Path| -> Result<serde_json::Value> {
        let p = d.join("sweep.json");
        let text = std::fs::read_to_string(&p).io("read", &p)?;
        serde_json::from_str(&text).map_err(|e| Error::Input(format!("{}: {e}", p.display())))
    };
    let first = dirs.first().ok_or_else(|| Error::Input("merge: give at least one sweep folder".into()))?;
    let head = read(first)?;
    for d in &dirs[1..] {
        let other = read(d)?;
        for key in ["iwmsim_version", "spec", "cases"] {
            if other[key] != head[key] {
                return Err(Error::Input(format!(
                    "merge: {} and {} are not shards of one sweep (their `{key}` differ)",
                    first.display(),
                    d.display()
                )));
            }
        }
    }
    let spec: SweepFile =
        toml::from_str(head["spec"].as_str().unwrap_or_default()).map_err(|e| Error::Input(format!("merge: the recorded sweep: {e}")))?;
    let cases = expand(&spec)?;
    let _lock = FolderLock::acquire(out)?;
    let mut results = Vec::with_capacity(cases.len());
    let mut missing = Vec::new();
    for case in &cases {
        let mut found: Option<(PathBuf, serde_json::Value)> = None;
        for d in dirs {
            let dir = d.join("cases").join(case.id());
            let Ok(text) = std::fs::read_to_string(dir.join("summary.json")) else { continue };
            let record: serde_json::Value = serde_json::from_str(&text).map_err(|e| Error::Input(format!("{}: {e}", dir.display())))?;
            match &found {
                Some((_, r)) if r["case_key"] != record["case_key"] => {
                    return Err(Error::Input(format!("merge: case {} is recorded differently in two folders", case.id())));
                }
                Some(_) => {}
                None => found = Some((dir, record)),
            }
        }
        let Some((dir, record)) = found else {
            missing.push(case.id());
            continue;
        };
        let dest = out.join("cases").join(case.id());
        if dest != dir {
            std::fs::create_dir_all(&dest).io("create", &dest)?;
            for entry in std::fs::read_dir(&dir).io("read", &dir)?.flatten() {
                let name = entry.file_name();
                if !name.to_string_lossy().starts_with('.') {
                    let bytes = std::fs::read(entry.path()).io("read", &entry.path())?;
                    write_atomic(&dest.join(&name), &bytes)?;
                }
            }
        }
        results.push(CaseRecord::read(&record).ok_or_else(|| {
            Error::Input(format!("merge: the record of case {} in {} does not read as a case record", case.id(), dir.display()))
        })?);
    }
    if !missing.is_empty() {
        return Err(Error::Input(format!(
            "merge: {} of {} cases have no record in any folder (first: {})",
            missing.len(),
            cases.len(),
            missing[0]
        )));
    }
    write_results(&out.join("results.csv"), &cases, &results)?;
    let mut sweep_json = head.clone();
    if let Some(o) = sweep_json.as_object_mut() {
        o.remove("shard");
    }
    write_atomic(&out.join("sweep.json"), (serde_json::to_string_pretty(&sweep_json).unwrap_or_default() + "\n").as_bytes())?;
    let name = head["name"].as_str().unwrap_or("sweep").to_string();
    Ok(SweepReport { name, cases, results, out: out.to_path_buf(), wall_time_s: started.elapsed().as_secs_f64() })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The shipped example sweeps parse and expand to the documented case count, and every case
    /// is a valid scenario.
    #[test]
    fn shipped_sweeps_expand_into_valid_cases() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../sweeps");
        let mut n = 0;
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            let spec = SweepFile::read(&path).unwrap();
            let cases = expand(&spec).unwrap();
            let base = spec.base(&dir).unwrap();
            for c in &cases {
                scenario_file::resolve(&base, &c.overrides).unwrap_or_else(|e| panic!("{}: {}: {e}", path.display(), c.id()));
            }
            if path.ends_with("eccentricity-vs-speed.toml") {
                assert_eq!(cases.len(), 40);
            }
            n += 1;
        }
        assert!(n >= 1);
    }

    #[test]
    fn expansion_order_and_sets() {
        let spec: SweepFile =
            toml::from_str("seeds = [7, 8]\n[set]\n\"road.surface\" = \"snow\"\n[grid]\n\"b\" = [1, 2]\n\"a\" = [true]\n").unwrap();
        let cases = expand(&spec).unwrap();
        assert_eq!(cases.len(), 4);
        assert_eq!(cases[0].sets(), ["road.surface=\"snow\"", "a=true", "b=1", "seed=7"]);
        assert_eq!(cases[3].sets(), ["road.surface=\"snow\"", "a=true", "b=2", "seed=8"]);
        assert_eq!(cases[3].id(), "c0004");
    }
}

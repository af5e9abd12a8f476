//! Sweeps: a grid over any scenario fields (cartesian product) times a list of road seeds, run
//! in parallel into one tidy results table (`iwmsim sweep`, and any Rust program).
//!
//! Data safety: every case writes `cases/<id>/summary.json` atomically when it ends (ok or
//! failed, with its error) and that file is the record that the case is done; a re-run of the
//! same sweep skips every case whose record carries the same case key (a hash of its fully
//! resolved scenario and the iwmsim version), so an interrupted sweep resumes where it stopped
//! and an edited one recomputes only what changed. `results.csv` is written last, atomically, so
//! a file of that name is always complete.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Instant;

use rayon::prelude::*;
use serde::Deserialize;

use crate::error::{Error, IoContext, Result};
use crate::overrides::Override;
use crate::scenario_file::{self, Source};
use crate::summary::CaseRecord;
use crate::write::write_atomic;

mod case;
mod lock;
mod results;
mod seeds;
pub(crate) use case::fnv1a;
use case::{Landing, run_case};
pub use lock::FolderLock;
pub(crate) use results::csv_escape;
pub use results::{flat_table, merge, metric_names, vehicle_metric_names, write_results};
pub use seeds::Seeds;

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

/// The keys of a `[sample]` table that set the design, not a parameter (its `seed` is the
/// design's, not the road's).
const SAMPLE_OPTIONS: [&str; 5] = ["n", "method", "seed", "scramble", "levels"];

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
    // An option the method does not use is refused, not ignored.
    for (option, used_by) in [("scramble", "sobol"), ("levels", "morris")] {
        if table.contains_key(option) && method_name != used_by {
            return Err(bad(format!(
                "{option} = {} does nothing with method = \"{method_name}\": it is an option of method = \"{used_by}\" only; remove it",
                table[option]
            )));
        }
    }
    let levels = match table.get("levels") {
        Some(toml::Value::Integer(l)) if *l >= 2 && *l % 2 == 0 => *l as usize,
        Some(other) => return Err(bad(format!("levels = {other}: expected an even whole number >= 2 (Morris)"))),
        None => 4,
    };
    let method =
        if saltelli || morris { crate::design::Method::Sobol { scramble } } else { crate::design::Method::parse(method_name, scramble)? };
    let mut params = Vec::new();
    for (path, v) in table {
        if SAMPLE_OPTIONS.contains(&path.as_str()) {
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
        let dist = crate::design::Dist::parse(path, text)?;
        let numeric = matches!(
            info.allowed,
            iwmsim_core::Allowed::Range(..)
                | iwmsim_core::Allowed::Integer(..)
                | iwmsim_core::Allowed::Positive
                | iwmsim_core::Allowed::Rule(_)
        );
        if !numeric && !matches!(dist, crate::design::Dist::Discrete(_)) {
            return Err(bad(format!(
                "\"{path}\" = \"{text}\": the parameter takes {}, so only discrete([...]) of its values can sample it",
                info.allowed.describe(info.unit)
            )));
        }
        dist.check(path, text, range, info.unit)?;
        params.push((path.clone(), dist, range, integer));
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

/// The most cases a sweep may have: each case is a folder with its record, and the cases are
/// held in memory while they run.
pub const MAX_CASES: usize = 1_000_000;

/// The number of cases `spec` makes (the sample's points × the zipped rows × the grid × the
/// seeds), counted without making them, saturating.
fn design_size(spec: &SweepFile) -> u128 {
    let len = |v: &toml::Value| v.as_array().map_or(1, |a| a.len().max(1)) as u128;
    let sampled = spec.sample.as_ref().map_or(1, |t| {
        let n = t.get("n").and_then(toml::Value::as_integer).unwrap_or(1).max(1) as u128;
        let d = t.keys().filter(|k| !SAMPLE_OPTIONS.contains(&k.as_str())).count() as u128;
        match t.get("method").and_then(toml::Value::as_str) {
            Some("saltelli") => n.saturating_mul(d + 2),
            Some("morris") => n.saturating_mul(d + 1),
            _ => n,
        }
    });
    let zipped = spec.zip.values().next().map_or(1, len);
    let seeds = match &spec.seeds {
        Some(Seeds::Count(n)) => u128::from(*n).max(1),
        Some(Seeds::List(s)) => s.len().max(1) as u128,
        None => 1,
    };
    spec.grid.values().fold(sampled.saturating_mul(zipped).saturating_mul(seeds), |acc, v| acc.saturating_mul(len(v)))
}

/// Expands a sweep file into its cases: the grid paths in alphabetical order, the last path
/// varying fastest, seeds innermost.
pub fn expand(spec: &SweepFile) -> Result<Vec<Case>> {
    let size = design_size(spec);
    if size > MAX_CASES as u128 {
        return Err(Error::Input(format!(
            "invalid sweep: the design makes {size} cases, more than the {MAX_CASES} a sweep may have: split it into several sweeps, or use a sampled design ([sample] n) to cover the space with fewer"
        )));
    }
    let fixed: Vec<Override> = crate::overrides::of_table(&spec.set);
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
    // A path fixed in [set] and varied too: one of the two would win in silence.
    let sampled_paths = spec.sample.iter().flat_map(|t| t.keys()).filter(|k| !SAMPLE_OPTIONS.contains(&k.as_str()));
    let varied =
        spec.grid.keys().map(|p| (p, "[grid]")).chain(spec.zip.keys().map(|p| (p, "[zip]"))).chain(sampled_paths.map(|p| (p, "[sample]")));
    for (path, table) in varied {
        if spec.set.contains_key(path) {
            return Err(Error::Input(format!(
                "invalid sweep: \"{path}\" is both fixed in [set] and varied in {table}: give it in one of them"
            )));
        }
        // The road seed is a parameter too: `seeds` varies it.
        if path == "seed" && spec.seeds.is_some() {
            return Err(Error::Input(format!(
                "invalid sweep: the road seed is varied twice, by `seeds` and by {table} \"seed\": give the seeds in one of them"
            )));
        }
    }
    if spec.seeds.is_some() && spec.set.contains_key("seed") {
        return Err(Error::Input(
            "invalid sweep: the road seed is both fixed in [set] \"seed\" and varied by `seeds`: give it in one of them".into(),
        ));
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
            // A kind the design varies comes before the keys that need it, wherever they are.
            let (kinds, rest): (Vec<Override>, Vec<Override>) =
                overrides.into_iter().partition(|o| o.path() == "kind" || o.path().ends_with(".kind"));
            let overrides = [kinds, rest].concat();
            cases.push(Case { index: cases.len(), values: p.clone(), seed: *seed, overrides });
        }
    }
    if let Some((path, _)) = cases.first().and_then(|c| c.values.iter().find(|(p, _)| p == "vehicle.kind")) {
        return Err(Error::Input(format!(
            "invalid sweep: `{path}` is swept: expected one vehicle per sweep (its results table has one set of corner columns); set it in [set] or run a sweep per vehicle"
        )));
    }
    Ok(cases)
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

/// Worker threads per core at the most: more only queue for the cores (each worker computes,
/// none waits on the disk), and a count in the thousands exhausts the process's threads.
pub const JOBS_PER_CORE: usize = 4;

/// The workers a study runs on when `jobs` are asked for: `jobs` up to [`JOBS_PER_CORE`] × the
/// machine's cores (all cores if None), and, where the request was cut, a sentence saying so for
/// the shells to show.
pub fn capped_jobs(jobs: Option<usize>) -> (Option<usize>, Option<String>) {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let limit = JOBS_PER_CORE * cores;
    match jobs {
        Some(n) if n > limit => (
            Some(limit),
            Some(format!(
                "{n} workers asked for, capped at {limit} ({JOBS_PER_CORE} per core on this machine's {cores}): more would only queue for the cores"
            )),
        ),
        other => (other, None),
    }
}

/// A pool of `jobs` worker threads (all cores if None, at most [`capped_jobs`]'s); the error
/// names the count asked for.
pub fn worker_pool(jobs: Option<usize>) -> Result<rayon::ThreadPool> {
    let (workers, _) = capped_jobs(jobs);
    rayon::ThreadPoolBuilder::new().num_threads(workers.unwrap_or(0)).build().map_err(|e| {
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
    let base_key = case::base_key(base);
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
                let r = run_case(base, &base_key, case, &cases_dir.join(case.id()), timeseries, &commit, &shared);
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
        let which = shard.map_or("the sweep".to_string(), |(k, n)| format!("--shard {k}/{n}"));
        return Err(Error::Input(format!(
            "{which} of a sweep of {} cases has no case: a shard K/N takes every N-th case from the K-th, so N may be at most {}",
            all.len(),
            all.len()
        )));
    }
    // Refuse a sweep whose first case does not even parse: a typo in a path would otherwise
    // fail every case.
    scenario_file::load(base, &cases[0].overrides)
        .map_err(|e| Error::Input(format!("invalid sweep: its first case is not a valid scenario: {e}")))?;
    crate::folder::refuse_another_kind(out, crate::folder::SWEEP)?;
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
        "base_key": case::base_key(base),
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
    run_case(base, &case::base_key(base), case, &dir, spec.timeseries, &|land| land(), &iwmsim_core::Shared::default())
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

    /// A parameter given twice (fixed and varied, or the road seed by `seeds` and a table) is
    /// refused, naming it and both places; a `[sample]` table's own `seed` is the design's.
    #[test]
    fn a_parameter_varied_twice_is_refused() {
        let refused = |text: &str, expect: &[&str]| {
            let spec: SweepFile = toml::from_str(text).unwrap();
            let e = expand(&spec).unwrap_err().to_string();
            for x in expect {
                assert!(e.contains(x), "{text}: {e}");
            }
        };
        refused("seeds = 2\n[grid]\n\"seed\" = [1, 2, 3]\n", &["road seed is varied twice", "`seeds`", "[grid] \"seed\""]);
        refused("seeds = [4]\n[zip]\n\"seed\" = [1, 2]\n", &["road seed is varied twice", "[zip] \"seed\""]);
        refused("seeds = [4]\n[set]\n\"seed\" = 3\n", &["fixed in [set] \"seed\" and varied by `seeds`"]);
        refused(
            "[set]\n\"manoeuvre.speed_kmh\" = 40.0\n[grid]\n\"manoeuvre.speed_kmh\" = [20.0, 60.0]\n",
            &["\"manoeuvre.speed_kmh\" is both fixed in [set] and varied in [grid]"],
        );
        refused(
            "[set]\n\"quarter_car.m_b\" = 330.0\n[sample]\nn = 4\n\"quarter_car.m_b\" = \"uniform(300, 360)\"\n",
            &["\"quarter_car.m_b\" is both fixed in [set] and varied in [sample]"],
        );
        // The design's own seed beside `seeds` is no conflict.
        let spec: SweepFile =
            toml::from_str("seeds = 2\n[sample]\nn = 2\nseed = 7\n\"quarter_car.m_b\" = \"uniform(300, 360)\"\n").unwrap();
        assert_eq!(expand(&spec).unwrap().len(), 4);
    }

    /// Errors in the sweep's own words: a bad `seeds` names what is allowed (not "untagged enum
    /// Seeds"), text after a distribution's `)` is named as such, an option the method ignores is
    /// refused, and a Saltelli design counts its parameters, not its Sobol dimensions.
    #[test]
    fn sweep_errors_are_sentences_about_the_field() {
        let e = toml::from_str::<SweepFile>("seeds = \"x\"\n").unwrap_err().to_string();
        assert!(e.contains("expected a count N of road seeds") && !e.contains("untagged"), "{e}");
        let e = toml::from_str::<SweepFile>("seeds = [1, 2.5]\n").unwrap_err().to_string();
        assert!(e.contains("the seed 2.5 is not a whole number"), "{e}");
        let refused = |text: &str, expect: &str| {
            let spec: SweepFile = toml::from_str(text).unwrap();
            let e = expand(&spec).unwrap_err().to_string();
            assert!(e.contains(expect), "{text}: {e}");
        };
        refused("[sample]\nn = 4\n\"quarter_car.m_b\" = \"uniform(300, 360) x\"\n", "text after the closing `)`: `x`");
        refused(
            "[sample]\nn = 4\nmethod = \"lhs\"\nscramble = false\n\"quarter_car.m_b\" = \"uniform(300, 360)\"\n",
            "scramble = false does nothing with method = \"lhs\"",
        );
        refused(
            "[sample]\nn = 4\nlevels = 4\n\"quarter_car.m_b\" = \"uniform(300, 360)\"\n",
            "levels = 4 does nothing with method = \"sobol\"",
        );
        let many: String = [
            "quarter_car.m_b",
            "quarter_car.k_s",
            "quarter_car.c_s",
            "quarter_car.k_t",
            "quarter_car.c_t",
            "quarter_car.r_e",
            "quarter_car.j_wheel",
            "motor.eccentricity.static_x",
            "suspension.traditional.k_sa",
            "suspension.traditional.c_sa",
            "tire.rolling_resistance",
            "aero.cd",
            "aero.area",
            "aero.rho",
        ]
        .iter()
        .map(|p| (p, iwmsim_core::param(p).unwrap_or_else(|| panic!("{p} is a parameter"))))
        .map(|(p, i)| {
            let (lo, hi) = match i.allowed {
                iwmsim_core::Allowed::Range(lo, hi) => (lo, hi),
                _ => (1.0, 2.0),
            };
            let (a, b) = if hi.is_finite() { (lo + 0.4 * (hi - lo), lo + 0.6 * (hi - lo)) } else { (lo + 1.0, lo + 2.0) };
            format!("\"{p}\" = \"uniform({a}, {b})\"\n")
        })
        .collect();
        let d = many.lines().count();
        assert!(d > 13, "{d} parameters");
        refused(
            &format!("[sample]\nn = 4\nmethod = \"saltelli\"\n{many}"),
            &format!("at most 13 parameters (26 Sobol dimensions, two per parameter), not {d}"),
        );
    }

    /// A worker count past the cap is cut to it and said; one within it is kept as asked.
    #[test]
    fn the_workers_are_capped_at_a_multiple_of_the_cores() {
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        let (n, note) = capped_jobs(Some(1_000_000));
        assert_eq!(n, Some(JOBS_PER_CORE * cores));
        assert!(note.unwrap().contains("1000000 workers asked for, capped at"));
        assert_eq!(capped_jobs(Some(cores)), (Some(cores), None));
        assert_eq!(capped_jobs(None), (None, None));
        assert_eq!(worker_pool(Some(1_000_000)).unwrap().current_num_threads(), JOBS_PER_CORE * cores);
    }

    /// `[set]` applies a kind before the keys that need it (a table's keys are alphabetical), and
    /// a kind varied in `[grid]` before the `[set]` keys of that kind, as `run --set` accepts
    /// them in the order given.
    #[test]
    fn a_kind_is_applied_before_its_keys() {
        let spec: SweepFile =
            toml::from_str("[set]\n\"manoeuvre.kind\" = \"cruise\"\n\"manoeuvre.duration_s\" = 0.5\n\"manoeuvre.lead_in_s\" = 0.0\n")
                .unwrap();
        let cases = expand(&spec).unwrap();
        assert_eq!(cases[0].sets()[0], "manoeuvre.kind=\"cruise\"");
        let r = scenario_file::resolve(&Source::Default, &cases[0].overrides).unwrap();
        assert_eq!(r.manoeuvre.kind(), "cruise");
        let spec: SweepFile = toml::from_str("[set]\n\"manoeuvre.duration_s\" = 0.5\n[grid]\n\"manoeuvre.kind\" = [\"cruise\"]\n").unwrap();
        let cases = expand(&spec).unwrap();
        scenario_file::resolve(&Source::Default, &cases[0].overrides).unwrap();
        // An inline table's keys: its kind first too.
        let spec: SweepFile = toml::from_str("[set]\n\"manoeuvre\" = { duration_s = 0.5, kind = \"cruise\", speed_kmh = 30.0 }\n").unwrap();
        let cases = expand(&spec).unwrap();
        assert_eq!(scenario_file::resolve(&Source::Default, &cases[0].overrides).unwrap().manoeuvre.kind(), "cruise");
    }

    /// A design past [`MAX_CASES`] is refused with the count it would make, before any case is
    /// made (a billion seeds, a billion-point sample, a huge grid), and one at the limit counts
    /// right.
    #[test]
    fn a_huge_design_is_refused_before_it_is_made() {
        for (text, count) in [
            ("seeds = 1000000000\n", "1000000000 cases"),
            ("[sample]\nn = 1000000000\n\"quarter_car.m_b\" = \"uniform(300, 360)\"\n", "1000000000 cases"),
            (
                "[sample]\nn = 300000\nmethod = \"saltelli\"\n\"quarter_car.m_b\" = \"uniform(300, 360)\"\n\"quarter_car.m_w\" = \"uniform(30, 50)\"\n",
                "1200000 cases",
            ),
            (
                "seeds = 1000\n[grid]\n\"manoeuvre.speed_kmh\" = [10.0, 20.0, 30.0, 40.0, 50.0, 60.0, 70.0, 80.0, 90.0, 100.0]\n\"quarter_car.m_b\" = [300.0, 310.0, 320.0, 330.0, 340.0, 350.0, 360.0, 370.0, 380.0, 390.0, 400.0]\n\"road.surface\" = [\"dry_asphalt\", \"snow\", \"ice\", \"wet_asphalt\", \"concrete\", \"dry_cobblestone\", \"wet_cobblestone\", \"dry_asphalt\", \"snow\", \"ice\"]\n",
                "1100000 cases",
            ),
        ] {
            let spec: SweepFile = toml::from_str(text).unwrap();
            let e = expand(&spec).unwrap_err().to_string();
            assert!(e.contains(count) && e.contains("more than the 1000000"), "{text}: {e}");
        }
        let spec: SweepFile =
            toml::from_str("seeds = 3\n[zip]\n\"manoeuvre.speed_kmh\" = [20.0, 30.0]\n[grid]\n\"quarter_car.m_b\" = [300.0, 320.0]\n")
                .unwrap();
        assert_eq!(design_size(&spec), 12);
        assert_eq!(expand(&spec).unwrap().len(), 12);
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

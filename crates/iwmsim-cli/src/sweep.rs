//! `iwmsim sweep`: a grid over any scenario fields (cartesian product) times a list of road seeds,
//! run in parallel into one tidy results table.
//!
//! Data safety: every case writes `cases/<id>/summary.json` atomically when it ends (ok or
//! failed, with its error) and that file is the record that the case is done; a re-run of the
//! same sweep skips every case whose record carries the same case key (a hash of its fully
//! resolved scenario and the iwmsim version), so an interrupted sweep resumes where it stopped
//! and an edited one recomputes only what changed. `results.csv` is written last, atomically, so
//! a file of that name is always complete.

use std::io::IsTerminal as _;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use anyhow::{Context, Result, anyhow, bail};
use iwmsim_core::{NoRecorder, Scenario, columns};
use rayon::prelude::*;
use serde::Deserialize;

use crate::input::{self, Source};
use crate::output::{CsvRecorder, write_atomic};

/// A sweep file.
#[derive(Debug, Deserialize)]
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
    /// Road seeds; every grid point runs once per seed (default: the base scenario's seed).
    pub seeds: Option<Vec<u64>>,
    /// Write each case's time series too.
    #[serde(default)]
    pub timeseries: bool,
    /// Fixed overrides for every case: `"path" = value`.
    #[serde(default)]
    pub set: toml::Table,
    /// The grid: `"path" = [values…]`; cases are the cartesian product.
    #[serde(default)]
    pub grid: toml::Table,
}

/// One case of a sweep.
#[derive(Debug, Clone)]
pub struct Case {
    /// Position in the sweep (0-based); the case folder is `cases/c<index+1>`.
    pub index: usize,
    /// The swept values, in grid order.
    pub values: Vec<(String, toml::Value)>,
    /// The seed, if the sweep lists seeds.
    pub seed: Option<u64>,
    /// The `path=value` overrides that make this case (fixed, then swept, then the seed).
    pub sets: Vec<String>,
}

impl Case {
    /// Folder name.
    pub fn id(&self) -> String {
        format!("c{:04}", self.index + 1)
    }
}

/// Where the base scenario of a set of cases comes from.
#[derive(Debug, Clone)]
pub enum Base {
    File(PathBuf),
    Preset(String),
    Default,
}

impl Base {
    fn source(&self) -> Source<'_> {
        match self {
            Base::File(p) => Source::File(p),
            Base::Preset(n) => Source::Preset(n),
            Base::Default => Source::Default,
        }
    }
}

/// A TOML value as the literal `--set` accepts.
fn literal(v: &toml::Value) -> String {
    v.to_string()
}

/// Expands a sweep file into its cases: the grid paths in alphabetical order, the last path
/// varying fastest, seeds innermost.
pub fn expand(spec: &SweepFile) -> Result<Vec<Case>> {
    let fixed: Vec<String> = spec.set.iter().map(|(k, v)| format!("{k}={}", literal(v))).collect();
    let mut axes: Vec<(String, Vec<toml::Value>)> = Vec::new();
    for (path, values) in &spec.grid {
        let toml::Value::Array(values) = values else {
            bail!("invalid sweep: grid.\"{path}\" = {values}: expected a non-empty array of values, e.g. [20, 40, 60]");
        };
        if values.is_empty() {
            bail!("invalid sweep: grid.\"{path}\" is empty: expected a non-empty array of values");
        }
        axes.push((path.clone(), values.clone()));
    }
    let seeds: Vec<Option<u64>> = match &spec.seeds {
        Some(s) if s.is_empty() => bail!("invalid sweep: seeds = []: expected at least one seed, or leave `seeds` out"),
        Some(s) => s.iter().copied().map(Some).collect(),
        None => vec![None],
    };
    let mut points: Vec<Vec<(String, toml::Value)>> = vec![Vec::new()];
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
            let mut sets = fixed.clone();
            sets.extend(p.iter().map(|(k, v)| format!("{k}={}", literal(v))));
            if let Some(s) = seed {
                sets.push(format!("seed={s}"));
            }
            cases.push(Case { index: cases.len(), values: p.clone(), seed: *seed, sets });
        }
    }
    Ok(cases)
}

/// The record of a finished case.
#[derive(Debug, Clone)]
pub struct CaseResult {
    /// `ok` or `failed`.
    pub status: String,
    /// The error of a failed case.
    pub error: Option<String>,
    /// The case's metrics (null for a failed case).
    pub metrics: serde_json::Value,
    /// The resolved scenario's seed.
    pub seed: Option<u64>,
    /// Whether this invocation computed it (false: read back from an earlier run).
    pub computed: bool,
}

/// FNV-1a 64: a stable hash of the case key text.
fn fnv1a(text: &str) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// Runs one case into `dir` (its folder) and returns its record. Errors of the case itself
/// (bad scenario, failed run) are recorded, not returned; only I/O errors are returned.
fn run_case(base: &Base, case: &Case, dir: &Path, timeseries: bool) -> Result<CaseResult> {
    let resolved = resolve(base, &case.sets);
    let key = match &resolved {
        Ok(s) => fnv1a(&format!("{}{}", env!("CARGO_PKG_VERSION"), serde_json::to_string(s)?)),
        Err(e) => fnv1a(&format!("{}{:#}{:?}", env!("CARGO_PKG_VERSION"), e, case.sets)),
    };
    let record = dir.join("summary.json");
    if let Ok(text) = std::fs::read_to_string(&record)
        && let Ok(old) = serde_json::from_str::<serde_json::Value>(&text)
        && old["case_key"] == key.as_str()
    {
        return Ok(CaseResult {
            status: old["status"].as_str().unwrap_or("failed").to_string(),
            error: old["error"].as_str().map(str::to_string),
            metrics: old["metrics"].clone(),
            seed: old["seed"].as_u64(),
            computed: false,
        });
    }
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    // A case stopped mid-write (the process killed) leaves only a temporary file: clear it.
    if let Ok(entries) = std::fs::read_dir(dir) {
        for e in entries.flatten() {
            if e.file_name().to_string_lossy().ends_with(".tmp") {
                let _ = std::fs::remove_file(e.path());
            }
        }
    }
    let values: serde_json::Map<String, serde_json::Value> =
        case.values.iter().map(|(k, v)| (k.clone(), serde_json::to_value(v).unwrap_or(serde_json::Value::Null))).collect();
    let outcome = resolved.and_then(|resolved| {
        let mut sim = resolved.build()?;
        let started = Instant::now();
        let outcome = if timeseries {
            let mut rec = CsvRecorder::new(&dir.join("timeseries.csv"), columns(sim.corner.suspension.structure()))?;
            let o = sim.run(&mut rec)?;
            rec.finish()?.commit()?;
            o
        } else {
            sim.run(&mut NoRecorder)?
        };
        Ok(crate::summary_json(&resolved, &sim, &outcome, started.elapsed().as_secs_f64()))
    });
    let (mut summary, result) = match outcome {
        Ok(summary) => {
            let r = CaseResult {
                status: "ok".into(),
                error: None,
                metrics: summary["metrics"].clone(),
                seed: summary["seed"].as_u64(),
                computed: true,
            };
            (summary, r)
        }
        Err(e) => {
            let msg = format!("{e:#}");
            let r = CaseResult {
                status: "failed".into(),
                error: Some(msg.clone()),
                metrics: serde_json::Value::Null,
                seed: case.seed,
                computed: true,
            };
            (serde_json::json!({ "iwmsim_version": env!("CARGO_PKG_VERSION"), "status": "failed", "error": msg, "seed": case.seed }), r)
        }
    };
    summary["case"] = case.id().into();
    summary["case_key"] = key.into();
    summary["values"] = values.into();
    summary["sets"] = case.sets.clone().into();
    write_atomic(&record, (serde_json::to_string_pretty(&summary)? + "\n").as_bytes())?;
    Ok(result)
}

/// A progress line on stderr, drawn only when stderr is a terminal.
struct Progress {
    total: usize,
    done: AtomicUsize,
    started: Instant,
    visible: bool,
}

impl Progress {
    fn new(total: usize, quiet: bool) -> Self {
        Self { total, done: AtomicUsize::new(0), started: Instant::now(), visible: !quiet && std::io::stderr().is_terminal() }
    }

    fn tick(&self) {
        let done = self.done.fetch_add(1, Ordering::Relaxed) + 1;
        if !self.visible {
            return;
        }
        let width = 30;
        let filled = width * done / self.total.max(1);
        let elapsed = self.started.elapsed().as_secs_f64();
        let eta = if done > 0 { elapsed / done as f64 * (self.total - done) as f64 } else { 0.0 };
        eprint!("\r[{}{}] {done}/{} cases, {elapsed:.1} s, ETA {eta:.1} s ", "=".repeat(filled), " ".repeat(width - filled), self.total);
        if done == self.total {
            eprintln!();
        }
    }
}

/// Runs every case (in parallel on `jobs` threads, all cores if None) into `out/cases/`, and
/// returns the records in case order.
pub fn run_all(base: &Base, cases: &[Case], out: &Path, jobs: Option<usize>, timeseries: bool, quiet: bool) -> Result<Vec<CaseResult>> {
    let cases_dir = out.join("cases");
    std::fs::create_dir_all(&cases_dir).with_context(|| format!("cannot create {}", cases_dir.display()))?;
    let pool = rayon::ThreadPoolBuilder::new().num_threads(jobs.unwrap_or(0)).build().context("cannot start the worker threads")?;
    let progress = Progress::new(cases.len(), quiet);
    pool.install(|| {
        cases
            .par_iter()
            .map(|case| {
                let r = run_case(base, case, &cases_dir.join(case.id()), timeseries);
                progress.tick();
                r
            })
            .collect()
    })
}

/// Flattens a metrics object into (name, cell) pairs in a fixed order.
fn metric_cells(metrics: &serde_json::Value, names: &[String]) -> Vec<String> {
    names
        .iter()
        .map(|n| match &metrics[n] {
            serde_json::Value::Number(x) => x.to_string(),
            serde_json::Value::Null => String::new(),
            other => other.to_string(),
        })
        .collect()
}

/// The metric names, in alphabetical order.
pub fn metric_names() -> Vec<String> {
    match serde_json::to_value(iwmsim_core::Metrics::default()) {
        Ok(serde_json::Value::Object(m)) => m.keys().cloned().collect(),
        _ => Vec::new(),
    }
}

fn csv_escape(s: &str) -> String {
    if s.contains([',', '"', '\n']) { format!("\"{}\"", s.replace('"', "\"\"")) } else { s.to_string() }
}

/// Writes the tidy results table: one row per case, in case order.
pub fn write_results(path: &Path, cases: &[Case], results: &[CaseResult]) -> Result<()> {
    let paths: Vec<String> = cases.first().map(|c| c.values.iter().map(|(k, _)| k.clone()).collect()).unwrap_or_default();
    let names = metric_names();
    let mut text = String::from("case");
    for p in &paths {
        text.push(',');
        text.push_str(&csv_escape(p));
    }
    text.push_str(",seed,status,error");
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
        text.push_str(&r.status);
        text.push(',');
        text.push_str(&csv_escape(r.error.as_deref().unwrap_or("")));
        for cell in metric_cells(&r.metrics, &names) {
            text.push(',');
            text.push_str(&cell);
        }
        text.push('\n');
    }
    write_atomic(path, text.as_bytes())
}

/// `iwmsim sweep SWEEP.toml [--out DIR] [--jobs N]`.
pub fn command(file: &Path, out: Option<PathBuf>, jobs: Option<usize>, quiet: bool) -> Result<()> {
    let text = std::fs::read_to_string(file).with_context(|| format!("cannot read sweep file {}", file.display()))?;
    let spec: SweepFile = toml::from_str(&text).map_err(|e| anyhow!("invalid sweep file {}: {e}", file.display()))?;
    if jobs == Some(0) {
        bail!("invalid --jobs 0: expected at least 1 worker thread");
    }
    let base = match (&spec.scenario, &spec.preset) {
        (Some(_), Some(_)) => bail!("invalid sweep file {}: give `scenario` or `preset`, not both", file.display()),
        (Some(p), None) => Base::File(file.parent().unwrap_or(Path::new(".")).join(p)),
        (None, Some(n)) => Base::Preset(n.clone()),
        (None, None) => Base::Default,
    };
    let cases = expand(&spec)?;
    // Refuse a sweep whose first case does not even parse: a typo in a path would otherwise
    // fail every case.
    input::load(base.source(), &cases[0].sets).context("invalid sweep: its first case is not a valid scenario")?;
    let name =
        spec.name.clone().unwrap_or_else(|| file.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "sweep".into()));
    let out = out.unwrap_or_else(|| Path::new("out").join(&name));
    std::fs::create_dir_all(&out).with_context(|| format!("cannot create the output folder {}", out.display()))?;
    let started = Instant::now();
    let results = run_all(&base, &cases, &out, jobs, spec.timeseries, quiet)?;
    write_results(&out.join("results.csv"), &cases, &results)?;
    let sweep_json = serde_json::json!({
        "iwmsim_version": env!("CARGO_PKG_VERSION"),
        "name": name,
        "description": spec.description,
        "cases": cases.iter().map(|c| serde_json::json!({ "case": c.id(), "sets": c.sets })).collect::<Vec<_>>(),
    });
    write_atomic(&out.join("sweep.json"), (serde_json::to_string_pretty(&sweep_json)? + "\n").as_bytes())?;
    let failed = results.iter().filter(|r| r.status != "ok").count();
    let computed = results.iter().filter(|r| r.computed).count();
    if !quiet {
        println!(
            "sweep           {name}: {} cases ({computed} run, {} already done), {failed} failed, in {:.2} s -> {}",
            cases.len(),
            cases.len() - computed,
            started.elapsed().as_secs_f64(),
            out.join("results.csv").display()
        );
    }
    if failed > 0 {
        eprintln!("warning: {failed} case(s) failed; their errors are in results.csv and cases/<id>/summary.json");
    }
    Ok(())
}

/// Loads and resolves the base scenario with `sets` applied (the paper study's own runs).
pub fn resolve(base: &Base, sets: &[String]) -> Result<Scenario> {
    Ok(input::load(base.source(), sets)?.resolve()?)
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
            let spec: SweepFile = toml::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
            let cases = expand(&spec).unwrap();
            let base = spec.preset.clone().map_or(Base::Default, Base::Preset);
            for c in &cases {
                resolve(&base, &c.sets).unwrap_or_else(|e| panic!("{}: {}: {e:#}", path.display(), c.id()));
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
        assert_eq!(cases[0].sets, ["road.surface=\"snow\"", "a=true", "b=1", "seed=7"]);
        assert_eq!(cases[3].sets, ["road.surface=\"snow\"", "a=true", "b=2", "seed=8"]);
        assert_eq!(cases[3].id(), "c0004");
    }
}

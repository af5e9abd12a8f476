//! Design optimisation (`iwmsim optimize OPT.toml`) over any scalar scenario parameters within
//! bounds: a particle swarm ([`pso`]) for one objective or a Pareto front of two, or CMA-ES
//! ([`cmaes`]) for one smooth objective. The objectives are weighted sums of run metrics or of
//! linear-analysis and motor figures, under constraints.
//!
//! # What an evaluation is
//!
//! A point is the base scenario with the problem's fixed `[set]` overrides and the point's
//! parameter values. Its figures are looked up by name ([`figure_names`]):
//!
//! - a run metric (`braking_distance_m`, `sma_rms_m_s2`, …, as in a sweep's results): the point
//!   is run once per road seed and the figure is the mean over the seeds;
//! - a model fact of the built scenario, without a run: `model.uemf_stability_ratio` (the static
//!   UEMF check) and `stability.*`, the Floquet analysis of the air gap at the manoeuvre's speed
//!   (`growth_rate_per_s`, `multiplier`, `peak_stiffness_ratio`);
//! - `linear.*`: the linear analysis at the manoeuvre's speed ([`crate::linear`]): the analytic
//!   ride RMS on the scenario's ISO 8608 road and the peak gains from the road and the
//!   stator–rotor force over 0.1–1000 Hz;
//! - `motor.*`: the motor alone at the manoeuvre's speed under the scenario's chopping (the
//!   engine of paper Fig. 5): the mean and ripple (standard deviation) of its torque.
//!
//! Runs are made only if a run figure is named. An objective is `Σ w·figure` over its
//! `minimize` table minus the same over its `maximize` table. A constraint bounds one figure
//! (`min`, `max`); its violation is the distance past the bound relative to |bound| (or absolute
//! for a bound of 0), summed over the constraints. A point whose scenario is refused or whose
//! run fails is infeasible with violation +∞, and its error is kept in the history.
//!
//! # Reproducible and resumable
//!
//! The swarm's random stream is seeded (`[swarm] seed`), and the evaluations of an iteration
//! are collected in particle order whatever the number of threads, so a problem gives the same
//! history on any number of jobs. After every iteration `history.csv` and `optimization.json`
//! are rewritten atomically. A re-run with the same problem (the same file, ignoring
//! `iterations`, and the same iwmsim version) replays the recorded evaluations, bit for bit
//! (every number is written in its shortest round-trip form), and computes only what is new:
//! an interrupted run resumes, and raising `iterations` continues one. A folder holding another
//! problem is refused unless `force`.

pub mod cmaes;
mod evaluate;
mod history;
pub mod pso;

use evaluate::num;
pub use evaluate::objective_value;
use history::{Cache, knee, plots, point_json, read_history, table, write_history};

use std::collections::{BTreeMap, HashMap};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use serde_json::{Value, json};

use crate::error::{Error, IoContext, Result};
use crate::overrides::Override;
use crate::scenario_file::{self, Source};
use crate::sweep::{FolderLock, Seeds};
use crate::write::write_atomic;
use iwmsim_core::Manoeuvre;
use iwmsim_core::motor::MotorMode;
use pso::{Evaluation, Point, Settings};

/// An optimisation problem file (or the same definition built in code).
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct OptFile {
    /// Name (default: the file stem); the default output folder is `out/<name>`.
    pub name: Option<String>,
    /// Free text.
    #[serde(default)]
    pub description: String,
    /// Base scenario file, relative to the problem file (default: the embedded default).
    pub scenario: Option<String>,
    /// Base preset instead of a file.
    pub preset: Option<String>,
    /// Road seeds of every evaluation with runs (the figures are their means): a list, or a
    /// count N for seeds 1..=N (default: the base scenario's seed).
    pub seeds: Option<Seeds>,
    /// Fixed overrides for every evaluation: `"path" = value`.
    #[serde(default)]
    pub set: toml::Table,
    /// The design variables: `"path" = [lower, upper]`.
    pub parameters: toml::Table,
    /// One or two objectives.
    pub objective: Vec<Objective>,
    /// Constraints on figures.
    #[serde(default)]
    pub constraint: Vec<Constraint>,
    /// The method: `pso` (default; one or two objectives) or `cmaes` (one objective).
    #[serde(default)]
    pub method: Method,
    /// The swarm's settings (for CMA-ES: `particles` is the population λ, `iterations` the
    /// generations).
    #[serde(default)]
    pub swarm: Swarm,
}

/// The optimisation method.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// The particle swarm ([`pso`]).
    #[default]
    Pso,
    /// CMA-ES ([`cmaes`]), one objective.
    Cmaes,
}

/// One objective: minimise `Σ w·figure` (minimize) `− Σ w·figure` (maximize).
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Objective {
    /// Name (default: `objective_1`, `objective_2`).
    pub name: Option<String>,
    /// Figures to minimise with their weights.
    #[serde(default)]
    pub minimize: BTreeMap<String, f64>,
    /// Figures to maximise with their weights.
    #[serde(default)]
    pub maximize: BTreeMap<String, f64>,
}

/// A bound on one figure.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Constraint {
    /// The figure.
    pub figure: String,
    /// Lower bound.
    pub min: Option<f64>,
    /// Upper bound.
    pub max: Option<f64>,
}

/// The swarm's settings in a problem file.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct Swarm {
    /// Particles (default 16).
    pub particles: usize,
    /// Iterations after the initial swarm (default 20).
    pub iterations: usize,
    /// Seed of the swarm's random stream (default 1).
    pub seed: u64,
    /// Archive capacity with two objectives (default 100).
    pub archive: usize,
}

impl Default for Swarm {
    fn default() -> Self {
        Self { particles: 16, iterations: 20, seed: 1, archive: 100 }
    }
}

/// The length of the cruise `best.toml` describes when the problem's figures are the linear
/// analysis's \[s\]: long enough for its time-domain ride RMS to be within about 1 % of the
/// analytic ones on an ISO 8608 road (docs/DESIGN-STUDIES.md).
const LINEAR_CRUISE_S: f64 = 60.0;

/// The linear-analysis figures.
pub const LINEAR: [&str; 10] = [
    "linear.sma_rms_m_s2",
    "linear.rs_rms_m",
    "linear.td_rms_m",
    "linear.eps_y_rms_m",
    "linear.peak_road_to_sma",
    "linear.peak_road_to_rs",
    "linear.peak_road_to_td",
    "linear.peak_force_to_sma",
    "linear.peak_force_to_rs",
    "linear.peak_force_to_td",
];
/// The motor figures.
pub const MOTOR: [&str; 3] = ["motor.torque_mean_n_m", "motor.torque_std_n_m", "motor.peak_current_a"];
/// The model facts a figure may name (of the built scenario).
pub const MODEL: [&str; 1] = ["model.uemf_stability_ratio"];
/// The Floquet figures of the air gap at the manoeuvre's speed (`iwmsim stability`).
pub const STABILITY: [&str; 3] = ["stability.growth_rate_per_s", "stability.multiplier", "stability.peak_stiffness_ratio"];

/// Every figure an objective or a constraint may name.
pub fn figure_names() -> Vec<String> {
    let mut v = crate::sweep::metric_names();
    v.extend(MODEL.iter().chain(&STABILITY).chain(&LINEAR).chain(&MOTOR).map(|s| s.to_string()));
    v
}

/// What kind of computation a figure needs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    Run,
    Model,
    Linear,
    Motor,
}

fn kind(figure: &str) -> Kind {
    if figure.starts_with("linear.") {
        Kind::Linear
    } else if figure.starts_with("motor.") {
        Kind::Motor
    } else if figure.starts_with("model.") || figure.starts_with("stability.") {
        Kind::Model
    } else {
        Kind::Run
    }
}

/// A problem ready to evaluate.
#[derive(Debug, Clone)]
pub struct Problem {
    /// The problem as given.
    pub spec: OptFile,
    /// Its name.
    pub name: String,
    /// The base scenario.
    pub base: Source,
    /// The parameter paths.
    pub paths: Vec<String>,
    /// Lower bounds.
    pub lo: Vec<f64>,
    /// Upper bounds.
    pub hi: Vec<f64>,
    /// Whether each parameter is searched on a logarithmic scale.
    pub log: Vec<bool>,
    /// The objectives' names.
    pub objective_names: Vec<String>,
    /// The figures named anywhere, sorted.
    pub figures: Vec<String>,
    /// The road seeds (empty: the scenario's own).
    pub seeds: Vec<u64>,
    fixed: Vec<Override>,
}

/// The figures and outcome of one evaluated point.
#[derive(Debug, Clone, PartialEq)]
pub struct Record {
    /// The figures, by name.
    pub figures: BTreeMap<String, f64>,
    /// What went wrong, if anything.
    pub error: Option<String>,
    /// The objectives and violation.
    pub eval: Evaluation,
}

impl Problem {
    /// The unit of objective `k`: its figures' when they share one and every weight is 1 in
    /// size (`sma_rms` = 1 × linear.sma_rms_m_s2: m/s²), else empty (a weighted sum).
    pub fn objective_unit(&self, k: usize) -> String {
        let Some(o) = self.spec.objective.get(k) else { return String::new() };
        let units: Vec<String> = o.minimize.iter().chain(&o.maximize).map(|(f, _)| crate::table::display_unit(f)).collect();
        let unit_weights = o.minimize.values().chain(o.maximize.values()).all(|w| w.abs() == 1.0);
        match units.first() {
            Some(u) if unit_weights && units.iter().all(|x| x == u) => u.clone(),
            _ => String::new(),
        }
    }

    /// Reads a problem file.
    pub fn read(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).io("read", path)?;
        let spec: OptFile =
            toml::from_str(&text).map_err(|e| Error::Input(format!("invalid optimisation file {}: {e}", path.display())))?;
        let dir = path.parent().unwrap_or(Path::new("."));
        let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "optimize".into());
        Self::new(spec, dir, &stem)
    }

    /// Checks a problem: base scenario relative to `dir`, `stem` the default name.
    pub fn new(spec: OptFile, dir: &Path, stem: &str) -> Result<Self> {
        let bad = |why: String| Error::Input(format!("invalid optimisation problem: {why}"));
        let base = match (&spec.scenario, &spec.preset) {
            (Some(_), Some(_)) => return Err(bad("give `scenario` or `preset`, not both".into())),
            (Some(f), None) => Source::File(dir.join(f)),
            (None, Some(p)) => Source::Preset(p.clone()),
            (None, None) => Source::Default,
        };
        let fixed: Vec<Override> = crate::overrides::of_table(&spec.set);
        // A vehicle's figures are its runs' metrics, each corner's with its suffix.
        let corners = scenario_file::resolve(&base, &fixed)?.vehicle.corners();
        let (mut paths, mut lo, mut hi) = (Vec::new(), Vec::new(), Vec::new());
        let mut log = Vec::new();
        for (path, range) in &spec.parameters {
            if spec.set.contains_key(path) {
                return Err(bad(format!("\"{path}\" is both fixed in [set] and a parameter: give it in one of them")));
            }
            let arr = range.as_array();
            let scale = arr.and_then(|a| a.get(2)).map(|v| v.as_str());
            let is_log = match scale {
                None => false,
                Some(Some("log")) => true,
                Some(Some("linear")) => false,
                Some(_) => {
                    return Err(bad(format!("parameters.\"{path}\" = {range}: the third entry is the scale, \"linear\" or \"log\"")));
                }
            };
            let pair = arr.filter(|a| (2..=3).contains(&a.len())).and_then(|a| Some((num(&a[0])?, num(&a[1])?)));
            let Some((a, b)) = pair.filter(|(a, b)| a.is_finite() && b.is_finite() && a < b && (!is_log || *a > 0.0)) else {
                return Err(bad(format!(
                    "parameters.\"{path}\" = {range}: expected [lower, upper] with lower < upper, or [lower, upper, \"log\"] with 0 < lower < upper"
                )));
            };
            // Both bounds must make a valid scenario: the error names the field, unit and range.
            for v in [a, b] {
                let mut o = fixed.clone();
                o.push(Override::new(path.clone(), v));
                scenario_file::resolve(&base, &o).map_err(|e| bad(format!("parameters.\"{path}\" bound {v}: {e}")))?;
            }
            paths.push(path.clone());
            lo.push(a);
            hi.push(b);
            log.push(is_log);
        }
        if paths.is_empty() {
            return Err(bad("[parameters] is empty: give at least one \"path\" = [lower, upper]".into()));
        }
        if !(1..=2).contains(&spec.objective.len()) {
            return Err(bad(format!("{} objectives: expected one or two [[objective]] tables", spec.objective.len())));
        }
        if spec.method == Method::Cmaes && spec.objective.len() != 1 {
            return Err(bad(
                "method = \"cmaes\" optimises one objective: give one [[objective]], or method = \"pso\" for a Pareto front".into()
            ));
        }
        let known = if corners == 1 { figure_names() } else { crate::sweep::vehicle_metric_names(corners) };
        let mut figures: Vec<String> = Vec::new();
        let mut check = |f: &str, context: String| -> Result<()> {
            if corners > 1 && kind(f) != Kind::Run && figure_names().iter().any(|k| k == f) {
                return Err(bad(format!(
                    "{context}: figure `{f}` is the quarter car's (its linear model, stability or machine map); a vehicle's figures are its runs' metrics, each corner's with its suffix (`{}`)",
                    if corners == 2 { "min_air_gap_m_f" } else { "min_air_gap_m_fl" }
                )));
            }
            if !known.iter().any(|k| k == f) {
                return Err(bad(format!(
                    "{context}: unknown figure `{f}`{}",
                    scenario_file::suggestion(f, &known.iter().map(String::as_str).collect::<Vec<_>>())
                )));
            }
            if !figures.iter().any(|x| x == f) {
                figures.push(f.to_string());
            }
            Ok(())
        };
        let mut objective_names = Vec::new();
        for (k, o) in spec.objective.iter().enumerate() {
            if o.minimize.is_empty() && o.maximize.is_empty() {
                return Err(bad(format!("objective {} has no figure: give minimize = {{ figure = weight }} or maximize", k + 1)));
            }
            for (f, w) in o.minimize.iter().chain(&o.maximize) {
                check(f, format!("objective {}", k + 1))?;
                if !w.is_finite() {
                    return Err(bad(format!("objective {}: weight of `{f}` = {w}: expected a finite number", k + 1)));
                }
            }
            let name = o.name.clone().unwrap_or_else(|| format!("objective_{}", k + 1));
            // The name heads a column of history.csv, which a resume reads back.
            if name.is_empty() || !name.chars().all(|c| c.is_alphanumeric() || "_-.".contains(c)) {
                return Err(bad(format!(
                    "objective {}: name = {name:?}: expected letters, digits, `_`, `-` or `.` (it heads a column of history.csv), e.g. \"ride\"",
                    k + 1
                )));
            }
            if objective_names.contains(&name) {
                return Err(bad(format!("objective {}: name = {name:?} is the name of another objective: give each its own", k + 1)));
            }
            objective_names.push(name);
        }
        for c in &spec.constraint {
            check(&c.figure, "constraint".into())?;
            if c.min.is_none() && c.max.is_none() || c.min.is_some_and(|v| !v.is_finite()) || c.max.is_some_and(|v| !v.is_finite()) {
                return Err(bad(format!("constraint on `{}`: give a finite min, max or both", c.figure)));
            }
            if let (Some(lo), Some(hi)) = (c.min, c.max)
                && lo > hi
            {
                return Err(bad(format!(
                    "constraint on `{}`: min = {lo} is above max = {hi}, so no point can satisfy it; expected min <= max",
                    c.figure
                )));
            }
        }
        figures.sort();
        let s = spec.swarm;
        if !(2..=10_000).contains(&s.particles) || s.iterations > 100_000 {
            return Err(bad(format!(
                "[swarm] particles = {}, iterations = {}: expected 2..=10000 particles and at most 100000 iterations",
                s.particles, s.iterations
            )));
        }
        if s.archive == 0 {
            return Err(bad("[swarm] archive = 0: expected at least 1 (the Pareto archive keeps that many non-dominated points)".into()));
        }
        let seeds = match &spec.seeds {
            None => Vec::new(),
            Some(Seeds::Count(n)) if (1..=1000).contains(n) => (1..=*n).collect(),
            Some(Seeds::List(l)) if !l.is_empty() => l.clone(),
            Some(Seeds::Count(n)) => {
                return Err(bad(format!("seeds = {n}: expected a count in 1..=1000 (seeds 1..=N) or a non-empty list")));
            }
            Some(Seeds::List(_)) => return Err(bad("seeds = []: expected a count in 1..=1000 (seeds 1..=N) or a non-empty list".into())),
        };
        let name = spec.name.clone().unwrap_or_else(|| stem.to_string());
        Ok(Self { spec, name, base, paths, lo, hi, log, objective_names, figures, seeds, fixed })
    }
}

/// Options of an optimisation run.
#[derive(Debug, Clone, Copy, Default)]
pub struct Options {
    /// Worker threads (None: all cores).
    pub jobs: Option<usize>,
    /// Replace a folder that holds another problem.
    pub force: bool,
}

/// What an optimisation found and wrote.
#[derive(Debug, Clone)]
pub struct Report {
    /// Every evaluation, in order, with its record.
    pub history: Vec<(Point, Record)>,
    /// The best point (one objective) or the front (two), by the first objective.
    pub best: Vec<(Point, Record)>,
    /// The point written as `best.toml` (the best, or the front's knee).
    pub chosen: Option<(Point, Record)>,
    /// Evaluations computed now (the others were replayed from the folder).
    pub computed: usize,
    /// The files written.
    pub files: Vec<PathBuf>,
}

/// Progress after each iteration: (iteration, iterations, best objective so far or front size).
pub type Progress<'a> = &'a (dyn Fn(usize, usize, f64) + Sync);

/// Runs the problem into `out` (module docs).
pub fn run(problem: &Problem, out: &Path, options: Options, progress: Progress<'_>) -> Result<Report> {
    crate::folder::refuse_another_kind(out, crate::folder::OPTIMIZATION)?;
    let _lock = FolderLock::acquire(out)?;
    let key = problem.key()?;
    let manifest = out.join("optimization.json");
    let history_path = out.join("history.csv");
    let mut cache: Cache = HashMap::new();
    if let Ok(text) = std::fs::read_to_string(&manifest) {
        let old: Value = serde_json::from_str(&text).unwrap_or(Value::Null);
        if old["key"] == key.as_str() {
            cache = read_history(problem, &history_path)?;
        } else if !options.force {
            return Err(Error::Input(format!(
                "{} holds an optimisation of another problem (or another iwmsim version): choose another --out, or --force to replace it",
                out.display()
            )));
        }
    }
    let pool = crate::sweep::worker_pool(options.jobs)?;
    let started = Instant::now();
    let mut records: Vec<(Point, Record)> = Vec::new();
    let mut computed = 0;
    let objectives = problem.objective_names.len();
    let s = problem.spec.swarm;
    let settings = Settings { particles: s.particles, iterations: s.iterations, seed: s.seed, archive: s.archive };
    let evaluate = |iteration: usize, internal: &[Vec<f64>]| -> Result<Vec<Evaluation>> {
        let points: Vec<Vec<f64>> = internal.iter().map(|u| problem.values(u)).collect();
        let recs: Vec<(Record, bool)> = pool.install(|| {
            points
                .par_iter()
                .enumerate()
                .map(|(i, x)| match cache.get(&(iteration, i)) {
                    Some((cx, r)) if cx.iter().map(|v| v.to_bits()).eq(x.iter().map(|v| v.to_bits())) => (r.clone(), false),
                    _ => (problem.evaluate(x), true),
                })
                .collect()
        });
        let evals = recs.iter().map(|(r, _)| r.eval.clone()).collect();
        for (i, (x, (r, fresh))) in points.iter().zip(recs).enumerate() {
            computed += usize::from(fresh);
            records.push((Point { iteration, particle: i, x: x.clone(), eval: r.eval.clone() }, r));
        }
        write_history(problem, &records, &history_path)?;
        let best = if objectives == 1 {
            records.iter().filter(|r| r.0.eval.is_feasible()).map(|r| r.0.eval.objectives[0]).fold(f64::INFINITY, f64::min)
        } else {
            pso::front(&records.iter().map(|r| r.0.clone()).collect::<Vec<_>>()).len() as f64
        };
        let state =
            json!({"key": key, "name": problem.name, "iterations_done": iteration, "evaluations": records.len(), "complete": false});
        write_atomic(&manifest, (serde_json::to_string_pretty(&state).unwrap_or_default() + "\n").as_bytes())?;
        progress(iteration, s.iterations, best);
        Ok(evals)
    };
    let (lo, hi) = problem.search_bounds();
    let outcome = match problem.spec.method {
        Method::Pso => pso::optimize(&lo, &hi, objectives, settings, evaluate)?,
        Method::Cmaes => cmaes::optimize(&lo, &hi, settings, evaluate)?,
    };
    let find = |p: &Point| records.iter().find(|r| r.0.iteration == p.iteration && r.0.particle == p.particle).cloned();
    let best: Vec<(Point, Record)> = if objectives == 1 {
        outcome.best.iter().filter(|p| p.eval.is_feasible()).filter_map(find).collect()
    } else {
        pso::front(&outcome.history).iter().filter_map(find).collect()
    };
    let chosen = if objectives == 1 { best.first().cloned() } else { knee(&best) };
    let mut files = vec![history_path.clone()];
    if let Some((p, _)) = &chosen {
        let path = out.join("best.toml");
        let sc = problem.scenario(&p.x)?;
        let mut text = format!(
            "# The {} of optimisation `{}` (iteration {}, particle {}); `iwmsim run` this file.\n",
            if objectives == 1 { "best point" } else { "knee of the Pareto front" },
            problem.name,
            p.iteration,
            p.particle
        );
        if problem.seeds.len() > 1 {
            let _ =
                writeln!(text, "# Its run figures are means over the road seeds {:?}: run it with --set seed=S for each.", problem.seeds);
        }
        let mut named = sc.scenario().clone();
        // Figures of the linear analysis alone (the analytic ride RMS of the stationary ride on
        // the scenario's road): the scenario they describe is that ride, a long cruise at the
        // speed with the motor idle (no UEMF, as in the linear model), not the base scenario's
        // manoeuvre, whose run figures are others.
        let linear_only = problem.figures.iter().all(|f| !matches!(kind(f), Kind::Run))
            && problem.figures.iter().any(|f| matches!(kind(f), Kind::Linear));
        if linear_only {
            let (speed_kmh, lead_in_s) = (named.manoeuvre.speed_kmh(), named.manoeuvre.lead_in_s());
            named.manoeuvre = Manoeuvre::Cruise { speed_kmh, duration_s: Some(LINEAR_CRUISE_S), distance_m: None, lead_in_s };
            named.motor.mode = MotorMode::Idle;
            named.simulation.t_max = named.simulation.t_max.max(LINEAR_CRUISE_S + 1.0);
            let _ = writeln!(
                text,
                "# Its figures are the linear analysis's (the analytic ride RMS on this road at {speed_kmh} km/h, `iwmsim frf` on this\n\
                 # file prints them): this is the stationary ride they describe, a {LINEAR_CRUISE_S} s cruise with the motor idle (no\n\
                 # UEMF, as in the linear model); its run's SMA, RS and TD RMS approach them as the cruise lengthens."
            );
        }
        named.name = format!("{}-best", problem.name);
        named.description = format!(
            "The {} of optimisation `{}`: {}.",
            if objectives == 1 { "best point" } else { "knee of the Pareto front" },
            problem.name,
            problem.paths.iter().zip(&p.x).map(|(k, v)| format!("{k} = {v}")).collect::<Vec<_>>().join(", ")
        );
        text.push_str(&scenario_file::to_toml(&named)?);
        write_atomic(&path, text.as_bytes())?;
        files.push(path);
    }
    if objectives == 2 {
        let path = out.join("front.csv");
        write_atomic(&path, table(problem, &best).as_bytes())?;
        files.push(path);
    }
    files.extend(plots(problem, &records, &best, &outcome.convergence, out)?);
    let summary = json!({
        "key": key,
        "name": problem.name,
        "description": problem.spec.description,
        "method": problem.spec.method,
        "swarm": {"particles": s.particles, "iterations": s.iterations, "seed": s.seed, "archive": s.archive},
        "parameters": problem.paths.iter().zip(problem.lo.iter().zip(&problem.hi)).zip(&problem.log).map(|((p, (a, b)), l)| json!({"path": p, "min": a, "max": b, "scale": if *l { "log" } else { "linear" }})).collect::<Vec<_>>(),
        "objectives": problem.objective_names,
        "seeds": problem.seeds,
        "iterations_done": s.iterations,
        "evaluations": records.len(),
        "computed": computed,
        "complete": true,
        "wall_time_s": started.elapsed().as_secs_f64(),
        "best": chosen.as_ref().map(|(p, r)| point_json(problem, p, r)),
        "front_size": if objectives == 2 { Some(best.len()) } else { None },
        "files": files.iter().chain([&manifest]).map(|f| f.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default()).collect::<Vec<_>>(),
    });
    write_atomic(&manifest, (serde_json::to_string_pretty(&summary).unwrap_or_default() + "\n").as_bytes())?;
    files.push(manifest);
    Ok(Report { history: records, best, chosen, computed, files })
}

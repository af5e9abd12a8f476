//! The record of an optimisation: `history.csv` (written after every iteration and read back to
//! resume), the point chosen from a Pareto front, and the plots.

use std::collections::{BTreeMap, HashMap};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use serde_json::{Value, json};

use super::pso::{Evaluation, Point};
use super::{Problem, Record};
use crate::error::{Error, Result};
use crate::plot::{Chart, Legend, Series, render};
use crate::write::write_atomic;

pub(super) fn point_json(problem: &Problem, p: &Point, r: &Record) -> Value {
    json!({
        "iteration": p.iteration,
        "particle": p.particle,
        "parameters": problem.paths.iter().zip(&p.x).map(|(k, v)| (k.clone(), json!(v))).collect::<serde_json::Map<_, _>>(),
        "objectives": problem.objective_names.iter().zip(&p.eval.objectives).map(|(k, v)| (k.clone(), json!(v))).collect::<serde_json::Map<_, _>>(),
        "violation": p.eval.violation,
        "figures": r.figures,
    })
}

/// The front's knee: the member closest to the ideal point with both objectives scaled to the
/// front's range.
pub(super) fn knee(front: &[(Point, Record)]) -> Option<(Point, Record)> {
    let range = |k: usize| {
        let v = front.iter().map(|p| p.0.eval.objectives[k]);
        (v.clone().fold(f64::INFINITY, f64::min), v.fold(f64::NEG_INFINITY, f64::max))
    };
    let (r0, r1) = (range(0), range(1));
    let scaled = |x: f64, r: (f64, f64)| if r.1 > r.0 { (x - r.0) / (r.1 - r.0) } else { 0.0 };
    front
        .iter()
        .min_by(|a, b| {
            let d = |p: &Point| scaled(p.eval.objectives[0], r0).hypot(scaled(p.eval.objectives[1], r1));
            d(&a.0).total_cmp(&d(&b.0))
        })
        .cloned()
}

/// The header of the history and the front.
pub(super) fn header(problem: &Problem) -> String {
    let mut h = String::from("iteration,particle");
    for p in problem.paths.iter().chain(&problem.objective_names) {
        let _ = write!(h, ",{p}");
    }
    h.push_str(",violation,feasible");
    for f in &problem.figures {
        let _ = write!(h, ",{f}");
    }
    h.push_str(",error\n");
    h
}

pub(super) fn table(problem: &Problem, rows: &[(Point, Record)]) -> String {
    let mut t = header(problem);
    for (p, r) in rows {
        let _ = write!(t, "{},{}", p.iteration, p.particle);
        for v in p.x.iter().chain(&p.eval.objectives) {
            let _ = write!(t, ",{v}");
        }
        let _ = write!(t, ",{},{}", p.eval.violation, p.eval.is_feasible());
        for f in &problem.figures {
            match r.figures.get(f) {
                Some(v) => {
                    let _ = write!(t, ",{v}");
                }
                None => t.push(','),
            }
        }
        let err = r.error.as_deref().unwrap_or("");
        let _ = writeln!(
            t,
            ",{}",
            if err.contains([',', '"', '\n']) { format!("\"{}\"", err.replace('"', "\"\"").replace('\n', " ")) } else { err.to_string() }
        );
    }
    t
}

pub(super) fn write_history(problem: &Problem, rows: &[(Point, Record)], path: &Path) -> Result<()> {
    write_atomic(path, table(problem, rows).as_bytes())
}

/// Recorded evaluations by (iteration, particle): the point and its record.
pub(super) type Cache = HashMap<(usize, usize), (Vec<f64>, Record)>;

/// The recorded evaluations of a history written by [`write_history`], by (iteration, particle).
pub(super) fn read_history(problem: &Problem, path: &Path) -> Result<Cache> {
    let mut out = HashMap::new();
    let Ok(text) = std::fs::read_to_string(path) else { return Ok(out) };
    let bad = |line: usize| {
        Error::Input(format!("{} line {line} is not a history of this problem: remove the folder or use --force", path.display()))
    };
    let mut lines = text.lines();
    if lines.next() != Some(header(problem).trim_end()) {
        return Err(bad(1));
    }
    let (np, no, nf) = (problem.paths.len(), problem.objective_names.len(), problem.figures.len());
    let n = 2 + np + no + 2 + nf;
    for (k, line) in lines.enumerate() {
        // Every field but the last (the error, quoted if it holds a comma or a quote) is a number.
        let cells: Vec<&str> = line.splitn(n + 1, ',').collect();
        if cells.len() != n + 1 {
            return Err(bad(k + 2));
        }
        let raw = cells[n];
        let error = match raw.strip_prefix('"').and_then(|r| r.strip_suffix('"')) {
            Some(q) => Some(q.replace("\"\"", "\"")),
            None => (!raw.is_empty()).then(|| raw.to_string()),
        };
        let f = |s: &str| if s.is_empty() { Ok(None) } else { s.parse::<f64>().map(Some).map_err(|_| bad(k + 2)) };
        let it: usize = cells[0].parse().map_err(|_| bad(k + 2))?;
        let pa: usize = cells[1].parse().map_err(|_| bad(k + 2))?;
        let x: Vec<f64> = cells[2..2 + np].iter().map(|c| f(c)?.ok_or_else(|| bad(k + 2))).collect::<Result<_>>()?;
        let objectives: Vec<f64> = cells[2 + np..2 + np + no].iter().map(|c| Ok(f(c)?.unwrap_or(f64::NAN))).collect::<Result<_>>()?;
        let violation = f(cells[2 + np + no])?.ok_or_else(|| bad(k + 2))?;
        let mut figures = BTreeMap::new();
        for (name, c) in problem.figures.iter().zip(&cells[4 + np + no..]) {
            if let Some(v) = f(c)? {
                figures.insert(name.clone(), v);
            }
        }
        out.insert((it, pa), (x, Record { figures, error, eval: Evaluation { objectives, violation } }));
    }
    Ok(out)
}

pub(super) fn plots(
    problem: &Problem,
    records: &[(Point, Record)],
    best: &[(Point, Record)],
    convergence: &[f64],
    out: &Path,
) -> Result<Vec<PathBuf>> {
    let mut files = Vec::new();
    let objectives = problem.objective_names.len();
    // The best feasible value of each objective after each iteration.
    let mut series = Vec::new();
    for k in 0..objectives {
        let mut pts = Vec::new();
        let mut b = f64::INFINITY;
        for it in 0..convergence.len() {
            for r in records.iter().filter(|r| r.0.iteration == it && r.0.eval.is_feasible()) {
                b = b.min(r.0.eval.objectives[k]);
            }
            if b.is_finite() {
                pts.push((it as f64, b));
            }
        }
        series.push(Series::new(problem.objective_names[k].clone(), pts));
    }
    let label = |k: usize| {
        let unit = problem.objective_unit(k);
        format!("{} [{}]", problem.objective_names[k], if unit.is_empty() { "weighted sum" } else { unit.as_str() })
    };
    let charts: Vec<Chart> = series
        .into_iter()
        .enumerate()
        .map(|(k, s)| {
            Chart::new(
                format!("Convergence of {}, {}", s.label, problem.name),
                "iteration [–]",
                format!("best feasible {}", label(k)),
                vec![s],
            )
            .legend(Legend::None)
        })
        .collect();
    for (k, c) in charts.iter().enumerate() {
        let stem = if objectives == 1 { "convergence".to_string() } else { format!("convergence-{}", k + 1) };
        files.extend(render(c, &out.join(stem))?.into_iter().map(|f| out.join(f)));
    }
    if objectives == 2 {
        let all: Vec<(f64, f64)> =
            records.iter().filter(|r| r.0.eval.is_feasible()).map(|r| (r.0.eval.objectives[0], r.0.eval.objectives[1])).collect();
        let front: Vec<(f64, f64)> = best.iter().map(|r| (r.0.eval.objectives[0], r.0.eval.objectives[1])).collect();
        let chart = Chart::new(
            format!("Pareto front, {}", problem.name),
            label(0),
            label(1),
            vec![Series::new("feasible evaluations", all).scatter(), Series::new("Pareto front", front)],
        )
        .markers(true);
        files.extend(render(&chart, &out.join("front"))?.into_iter().map(|f| out.join(f)));
    }
    Ok(files)
}

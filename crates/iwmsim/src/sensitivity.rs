//! Variance-based sensitivity: the Saltelli design and the first-order and total Sobol indices
//! with bootstrap confidence intervals (`iwmsim sensitivity`).
//!
//! The design (`[sample] method = "saltelli"`, n base points, d parameters): a 2d-dimensional
//! Sobol sample gives two matrices A (its first d coordinates) and B (its last d); each base
//! point j runs A_j, B_j and, for every parameter i, AB_j^(i) (A_j with its i-th coordinate
//! from B_j): n (d + 2) cases, in that order, each labelled in the `saltelli` column.
//!
//! The estimators (Saltelli et al. 2010, "Variance based sensitivity analysis of model output",
//! Comput. Phys. Commun. 181): with V the variance of f over A and B together,
//! S1_i = mean(f_B (f_ABi − f_A)) / V and, by Jansen's estimator, ST_i = mean((f_A − f_ABi)²) / (2V).
//! The 95 % intervals are the 2.5 and 97.5 % quantiles over bootstrap resamples of the base points.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::{Rng, SeedableRng};

use crate::design::{Method, unit_points};
use crate::error::{Error, IoContext, Result};
use crate::plot::{Chart, Legend, Series, render};
use crate::stats::quantile;
use crate::table::{Table, Values};
use crate::write::write_atomic;

/// The role of a Saltelli case: `A`, `B` or `AB:<parameter>`.
pub fn role_label(role: usize, params: &[String]) -> String {
    match role {
        0 => "A".into(),
        1 => "B".into(),
        r => format!("AB:{}", params[r - 2]),
    }
}

/// The unit-cube points of a Saltelli design of `n` base points in `d` dimensions, with each
/// point's role (0: A, 1: B, 2 + i: AB with parameter i from B).
pub fn saltelli_unit(n: usize, d: usize, seed: u64) -> Result<Vec<(usize, Vec<f64>)>> {
    // Each base point is two Sobol points of d parameters side by side: 2d dimensions.
    if 2 * d > crate::design::SOBOL_MAX_DIM {
        return Err(crate::error::Error::Input(format!(
            "invalid sweep: a Saltelli design samples at most {} parameters ({} Sobol dimensions, two per parameter), not {d}",
            crate::design::SOBOL_MAX_DIM / 2,
            crate::design::SOBOL_MAX_DIM
        )));
    }
    let base = unit_points(Method::Sobol { scramble: true }, n, 2 * d, seed)?;
    let mut out = Vec::with_capacity(n * (d + 2));
    for p in &base {
        let (a, b) = (p[..d].to_vec(), p[d..].to_vec());
        out.push((0, a.clone()));
        out.push((1, b.clone()));
        for i in 0..d {
            let mut ab = a.clone();
            ab[i] = b[i];
            out.push((2 + i, ab));
        }
    }
    Ok(out)
}

/// The fewest base points of a Saltelli design the indices are estimated from: with fewer, a
/// bootstrap resample holds a handful of distinct points and the intervals say nothing.
pub const MIN_BASE_POINTS: usize = 16;

/// The fewest bootstrap resamples of the 95 % intervals (their 2.5 and 97.5 % quantiles).
pub const MIN_RESAMPLES: usize = 100;

/// One parameter's indices.
#[derive(Debug, Clone, PartialEq)]
pub struct Indices {
    /// The parameter.
    pub name: String,
    /// First-order index S1.
    pub s1: f64,
    /// Its 95 % bootstrap interval.
    pub s1_ci: (f64, f64),
    /// Total index ST.
    pub st: f64,
    /// Its 95 % bootstrap interval.
    pub st_ci: (f64, f64),
}

impl Indices {
    /// What is implausible about the indices, if anything: an index whose whole 95 % interval
    /// lies outside [0, 1], where no index can be (too few base points for this output, or an
    /// output the design does not resolve).
    pub fn implausible(&self) -> Option<String> {
        let outside = |(lo, hi): (f64, f64)| !(lo.is_finite() && hi.is_finite()) || hi < 0.0 || lo > 1.0;
        let mut what = Vec::new();
        if outside(self.s1_ci) {
            what.push(format!("S1 = {:.3} with its interval [{:.3}, {:.3}]", self.s1, self.s1_ci.0, self.s1_ci.1));
        }
        if outside(self.st_ci) {
            what.push(format!("ST = {:.3} with its interval [{:.3}, {:.3}]", self.st, self.st_ci.0, self.st_ci.1));
        }
        (!what.is_empty()).then(|| format!("{}: {} outside [0, 1]: more base points are needed", self.name, what.join(" and ")))
    }
}

fn estimate(fa: &[f64], fb: &[f64], fab: &[Vec<f64>], rows: &[usize]) -> Vec<(f64, f64)> {
    let n = rows.len() as f64;
    let all: Vec<f64> = rows.iter().flat_map(|&j| [fa[j], fb[j]]).collect();
    let mean = all.iter().sum::<f64>() / all.len() as f64;
    let var = all.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / all.len() as f64;
    fab.iter()
        .map(|f| {
            // Centred: f_B − f̄ in place of f_B, so that an offset of the outputs changes nothing
            // (uncentred, the estimator's error grows with mean / spread).
            let s1 = rows.iter().map(|&j| (fb[j] - mean) * (f[j] - fa[j])).sum::<f64>() / n / var;
            let st = rows.iter().map(|&j| (fa[j] - f[j]).powi(2)).sum::<f64>() / n / (2.0 * var);
            (s1, st)
        })
        .collect()
}

/// The Sobol indices of the outputs f_A, f_B and f_AB^(i) (one value per base point each), with
/// `resamples` bootstrap resamples seeded by `seed`.
pub fn sobol_indices(names: &[String], fa: &[f64], fb: &[f64], fab: &[Vec<f64>], resamples: usize, seed: u64) -> Vec<Indices> {
    let n = fa.len();
    let rows: Vec<usize> = (0..n).collect();
    let point = estimate(fa, fb, fab, &rows);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut boot: Vec<Vec<(f64, f64)>> = Vec::with_capacity(resamples);
    for _ in 0..resamples {
        let r: Vec<usize> = (0..n).map(|_| (rng.next_u64() % n as u64) as usize).collect();
        boot.push(estimate(fa, fb, fab, &r));
    }
    names
        .iter()
        .enumerate()
        .map(|(i, name)| {
            let mut s1: Vec<f64> = boot.iter().map(|b| b[i].0).collect();
            let mut st: Vec<f64> = boot.iter().map(|b| b[i].1).collect();
            s1.sort_by(f64::total_cmp);
            st.sort_by(f64::total_cmp);
            Indices {
                name: name.clone(),
                s1: point[i].0,
                s1_ci: (quantile(&s1, 0.025), quantile(&s1, 0.975)),
                st: point[i].1,
                st_ci: (quantile(&st, 0.025), quantile(&st, 0.975)),
            }
        })
        .collect()
}

/// Which analysis a results table gets.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// Sobol indices of a Saltelli design: `s1`, `st` with their intervals.
    Sobol,
    /// Morris screening: μ* in `s1`, σ in `st`, no intervals.
    Morris,
}

/// `iwmsim sensitivity`: the Sobol indices of `metric` from the results table of a Saltelli
/// sweep (or the Morris measures of a Morris sweep), into `out` (`sensitivity_<metric>.csv` or
/// `morris_<metric>.csv`, `.md` and a figure); returns the kind, the indices and the files.
pub fn analyze(results: &Path, metric: &str, resamples: usize, out: &Path) -> Result<(Kind, Vec<Indices>, Vec<PathBuf>)> {
    let text = std::fs::read_to_string(results).io("read the results table", results)?;
    let table = Table::from_csv(&text).map_err(|e| Error::Input(format!("{}: {e}", results.display())))?;
    let col = |name: &str| table.headers.iter().position(|h| h == name);
    if let Some(k) = col("morris") {
        let (idx, files) = analyze_morris(&table, k, metric, out, results)?;
        return Ok((Kind::Morris, idx, files));
    }
    let roles = match col("saltelli").map(|k| &table.columns[k]) {
        Some(Values::Text(r)) => r.clone(),
        _ => {
            return Err(Error::Input(format!(
                "{} has no `saltelli` or `morris` column: run a sweep whose [sample] has method = \"saltelli\" or \"morris\"",
                results.display()
            )));
        }
    };
    let values = match col(metric).map(|k| &table.columns[k]) {
        Some(Values::Numbers(v)) => v.clone(),
        _ => return Err(Error::Input(format!("`{metric}` is not a numeric column of {}", results.display()))),
    };
    let params: Vec<String> = roles.iter().filter_map(|r| r.strip_prefix("AB:").map(str::to_string)).fold(Vec::new(), |mut v, p| {
        if !v.contains(&p) {
            v.push(p);
        }
        v
    });
    let d = params.len();
    if d == 0 || roles.len() % (d + 2) != 0 {
        return Err(Error::Input(format!("the `saltelli` column is not a whole Saltelli design of {d} parameters ({} rows)", roles.len())));
    }
    let n = roles.len() / (d + 2);
    let (mut fa, mut fb, mut fab) = (Vec::with_capacity(n), Vec::with_capacity(n), vec![Vec::with_capacity(n); d]);
    for j in 0..n {
        for r in 0..d + 2 {
            let k = j * (d + 2) + r;
            if roles[k] != role_label(r, &params) {
                return Err(Error::Input(format!(
                    "row {} is `{}` where the design has `{}`: a Saltelli sweep must not be crossed with a grid, zipped axes or several seeds",
                    k + 2,
                    roles[k],
                    role_label(r, &params)
                )));
            }
            let v = values[k]
                .ok_or_else(|| Error::Input(format!("row {} has no `{metric}` (a failed case): the indices need every case", k + 2)))?;
            match r {
                0 => fa.push(v),
                1 => fb.push(v),
                i => fab[i - 2].push(v),
            }
        }
    }
    if n < MIN_BASE_POINTS {
        return Err(Error::Input(format!(
            "the Saltelli design has {n} base points: the indices and their intervals need at least {MIN_BASE_POINTS} ([sample] n = {MIN_BASE_POINTS} or more; 512 or more for two digits)"
        )));
    }
    if resamples < MIN_RESAMPLES {
        return Err(Error::Input(format!(
            "--resamples {resamples}: the 95 % intervals need at least {MIN_RESAMPLES} bootstrap resamples (default 1000)"
        )));
    }
    let idx = sobol_indices(&params, &fa, &fb, &fab, resamples, 1);
    std::fs::create_dir_all(out).io("create the output folder", out)?;
    let stem = crate::write::file_stem(metric);
    let mut csv = String::from("parameter,S1,S1_lo,S1_hi,ST,ST_lo,ST_hi\n");
    let mut md = format!(
        "# Sobol indices of {metric}\n\n{n} base points × ({d} + 2) = {} runs; 95 % intervals from {resamples} bootstrap resamples.\n\n| parameter | S1 | 95 % | ST | 95 % |\n|---|---|---|---|---|\n",
        n * (d + 2)
    );
    for x in &idx {
        let _ = writeln!(csv, "{},{},{},{},{},{},{}", x.name, x.s1, x.s1_ci.0, x.s1_ci.1, x.st, x.st_ci.0, x.st_ci.1);
        let _ = writeln!(
            md,
            "| `{}` | {:.3} | [{:.3}, {:.3}] | {:.3} | [{:.3}, {:.3}] |",
            x.name, x.s1, x.s1_ci.0, x.s1_ci.1, x.st, x.st_ci.0, x.st_ci.1
        );
    }
    for note in idx.iter().filter_map(Indices::implausible) {
        let _ = writeln!(md, "\n**Implausible:** {note}.");
    }
    let mut files = vec![out.join(format!("sensitivity_{stem}.csv")), out.join(format!("sensitivity_{stem}.md"))];
    write_atomic(&files[0], csv.as_bytes())?;
    write_atomic(&files[1], md.as_bytes())?;
    // The indices at x = 1..d, S1 and ST side by side, with their intervals as error bars.
    let at = |k: usize, off: f64| k as f64 + 1.0 + off;
    let half = |ci: (f64, f64)| 0.5 * (ci.1 - ci.0);
    let s1 = Series::new("first order S1", idx.iter().enumerate().map(|(k, x)| (at(k, -0.1), x.s1)).collect())
        .with_errors(idx.iter().map(|x| half(x.s1_ci)).collect());
    let st = Series::new("total ST", idx.iter().enumerate().map(|(k, x)| (at(k, 0.1), x.st)).collect())
        .with_errors(idx.iter().map(|x| half(x.st_ci)).collect());
    let names = idx.iter().enumerate().map(|(k, x)| format!("{} = {}", k + 1, x.name)).collect::<Vec<_>>().join(", ");
    let chart = Chart::new(format!("Sobol indices of {metric}"), format!("parameter ({names})"), "index [–]", vec![s1, st])
        .legend(Legend::UpperRight)
        .markers(true);
    files.extend(render(&chart, &out.join(format!("sensitivity_{stem}")))?.iter().map(|f| out.join(f)));
    Ok((Kind::Sobol, idx, files))
}

/// Morris's trajectories (Morris 1991, "Factorial sampling plans for preliminary computational
/// experiments", Technometrics 33): `r` trajectories of d + 1 points on a `levels`-level grid of
/// the unit cube, each step moving one parameter (in a random order) by Δ = levels / (2 (levels −
/// 1)), up if it stays in the cube, else down. Each point's label: `k/start` or `k/<i>/+|-`.
pub fn morris_unit(r: usize, d: usize, levels: usize, seed: u64) -> Vec<(String, Vec<f64>)> {
    let p = levels.max(2);
    let delta = p as f64 / (2.0 * (p - 1) as f64);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut out = Vec::with_capacity(r * (d + 1));
    for k in 0..r {
        // A start on the grid levels that leave room for one step of Δ up or down.
        let starts = p / 2;
        let mut x: Vec<f64> = (0..d).map(|_| (rng.next_u64() % starts as u64) as f64 / (p - 1) as f64).collect();
        out.push((format!("{k}/start"), x.clone()));
        let mut order: Vec<usize> = (0..d).collect();
        for i in (1..d).rev() {
            order.swap(i, (rng.next_u64() % (i as u64 + 1)) as usize);
        }
        for i in order {
            let up = x[i] + delta <= 1.0 + 1e-12;
            x[i] += if up { delta } else { -delta };
            out.push((format!("{k}/{i}/{}", if up { '+' } else { '-' }), x.clone()));
        }
    }
    out
}

/// Morris's screening measures of one parameter: μ* (mean |EE|), μ (mean EE) and σ (std of EE),
/// the elementary effects EE in output units per unit-cube step.
#[derive(Debug, Clone, PartialEq)]
pub struct Morris {
    /// The parameter.
    pub name: String,
    /// Mean absolute elementary effect.
    pub mu_star: f64,
    /// Mean elementary effect.
    pub mu: f64,
    /// Standard deviation of the elementary effects (n − 1).
    pub sigma: f64,
}

/// The Morris measures from the labels of [`morris_unit`] and the outputs `f`, `levels` as in
/// the design.
pub fn morris_measures(names: &[String], labels: &[String], f: &[f64], levels: usize) -> Result<Vec<Morris>> {
    let p = levels.max(2);
    let delta = p as f64 / (2.0 * (p - 1) as f64);
    let mut effects: Vec<Vec<f64>> = vec![Vec::new(); names.len()];
    for k in 1..labels.len() {
        let parts: Vec<&str> = labels[k].split('/').collect();
        if parts.len() != 3 {
            continue; // a trajectory's start
        }
        let i: usize = parts[1].parse().map_err(|_| Error::Input(format!("the Morris label `{}` is not k/i/sign", labels[k])))?;
        let sign = if parts[2] == "+" { 1.0 } else { -1.0 };
        if i >= names.len() {
            return Err(Error::Input(format!("the Morris label `{}` names parameter {i} of {}", labels[k], names.len())));
        }
        effects[i].push(sign * (f[k] - f[k - 1]) / delta);
    }
    Ok(names
        .iter()
        .zip(&effects)
        .map(|(name, e)| {
            let n = e.len() as f64;
            let mu = e.iter().sum::<f64>() / n;
            let mu_star = e.iter().map(|x| x.abs()).sum::<f64>() / n;
            let sigma = if e.len() > 1 { (e.iter().map(|x| (x - mu).powi(2)).sum::<f64>() / (n - 1.0)).sqrt() } else { 0.0 };
            Morris { name: name.clone(), mu_star, mu, sigma }
        })
        .collect())
}

/// The Morris measures of `metric` from a Morris sweep's table (its `morris` column at `k`).
fn analyze_morris(table: &Table, k: usize, metric: &str, out: &Path, results: &Path) -> Result<(Vec<Indices>, Vec<PathBuf>)> {
    let Values::Text(labels) = &table.columns[k] else { return Err(Error::Input("the `morris` column is not text".into())) };
    let values = match table.headers.iter().position(|h| h == metric).map(|c| &table.columns[c]) {
        Some(Values::Numbers(v)) => v.clone(),
        _ => return Err(Error::Input(format!("`{metric}` is not a numeric column of {}", results.display()))),
    };
    // The sampled parameters are the columns between `case` and `morris`, in the sample's order.
    let names: Vec<String> = table.headers[1..k].to_vec();
    let d = names.len();
    let (mut plain, mut levels) = (Vec::with_capacity(labels.len()), 4);
    for (row, l) in labels.iter().enumerate() {
        let (label, lv) = l.rsplit_once('@').ok_or_else(|| Error::Input(format!("row {}: `{l}` is not a Morris label", row + 2)))?;
        levels = lv.parse().unwrap_or(4);
        let want = format!("{}/", row / (d + 1));
        if !label.starts_with(&want) || (row % (d + 1) == 0) != label.ends_with("/start") {
            return Err(Error::Input(format!(
                "row {} is `{label}` where trajectory {} has its step {}: a Morris sweep must not be crossed with a grid, zipped axes or several seeds",
                row + 2,
                row / (d + 1),
                row % (d + 1)
            )));
        }
        plain.push(label.to_string());
    }
    let f: Vec<f64> = values
        .iter()
        .enumerate()
        .map(|(r, v)| {
            v.ok_or_else(|| Error::Input(format!("row {} has no `{metric}` (a failed case): the effects need every case", r + 2)))
        })
        .collect::<Result<_>>()?;
    let m = morris_measures(&names, &plain, &f, levels)?;
    std::fs::create_dir_all(out).io("create the output folder", out)?;
    let stem = crate::write::file_stem(metric);
    let mut csv = String::from("parameter,mu_star,mu,sigma\n");
    let mut md = format!(
        "# Morris screening of {metric}\n\n{} trajectories of {} points ({levels} levels); effects per unit step of each parameter's unit-cube coordinate.\n\n| parameter | μ* | μ | σ |\n|---|---|---|---|\n",
        labels.len() / (d + 1),
        d + 1
    );
    for x in &m {
        let _ = writeln!(csv, "{},{},{},{}", x.name, x.mu_star, x.mu, x.sigma);
        let f = |v: f64| crate::number::metric(metric, v);
        let _ = writeln!(md, "| `{}` | {} | {} | {} |", x.name, f(x.mu_star), f(x.mu), f(x.sigma));
    }
    let mut files = vec![out.join(format!("morris_{stem}.csv")), out.join(format!("morris_{stem}.md"))];
    write_atomic(&files[0], csv.as_bytes())?;
    write_atomic(&files[1], md.as_bytes())?;
    let series: Vec<Series> = m.iter().map(|x| Series::new(x.name.clone(), vec![(x.mu_star, x.sigma)])).collect();
    let unit = match crate::table::display_unit(metric) {
        u if u.is_empty() => "–".to_string(),
        u => u,
    };
    let chart = Chart::new(
        format!("Morris screening of {metric}"),
        format!("μ* (mean |elementary effect|) [{unit}]"),
        format!("σ (std of the effects) [{unit}]"),
        series,
    )
    .markers(true);
    files.extend(render(&chart, &out.join(format!("morris_{stem}")))?.iter().map(|f| out.join(f)));
    // Reported as indices: μ* in `s1`, σ in `st` (no intervals).
    let idx = m
        .iter()
        .map(|x| Indices { name: x.name.clone(), s1: x.mu_star, s1_ci: (x.mu_star, x.mu_star), st: x.sigma, st_ci: (x.sigma, x.sigma) })
        .collect();
    Ok((idx, files))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_ishigami_indices_are_recovered_within_their_intervals() {
        // Ishigami, a = 7, b = 0.1 on [−π, π]³: S1 = (0.3139, 0.4424, 0), ST = (0.5576, 0.4424,
        // 0.2437) (Ishigami and Homma 1990; the analytic values as tabulated by Saltelli et al.).
        let (a, b) = (7.0, 0.1);
        let f = |x: &[f64]| x[0].sin() + a * x[1].sin().powi(2) + b * x[2].powi(4) * x[0].sin();
        let n = 1 << 12;
        let pts = saltelli_unit(n, 3, 42).unwrap();
        let map = |u: &[f64]| u.iter().map(|v| std::f64::consts::PI * (2.0 * v - 1.0)).collect::<Vec<_>>();
        let (mut fa, mut fb, mut fab) = (Vec::new(), Vec::new(), vec![Vec::new(); 3]);
        for (role, u) in &pts {
            let y = f(&map(u));
            match role {
                0 => fa.push(y),
                1 => fb.push(y),
                i => fab[i - 2].push(y),
            }
        }
        let names: Vec<String> = ["x1", "x2", "x3"].iter().map(|s| s.to_string()).collect();
        let idx = sobol_indices(&names, &fa, &fb, &fab, 500, 7);
        for (x, (s1, st)) in idx.iter().zip([(0.3139, 0.5576), (0.4424, 0.4424), (0.0, 0.2437)]) {
            assert!(x.s1_ci.0 <= s1 && s1 <= x.s1_ci.1, "{}: S1 {s1} outside {:?} (estimate {})", x.name, x.s1_ci, x.s1);
            assert!(x.st_ci.0 <= st && st <= x.st_ci.1, "{}: ST {st} outside {:?} (estimate {})", x.name, x.st_ci, x.st);
            assert!(x.s1_ci.1 - x.s1_ci.0 < 0.1, "{}: the interval is informative", x.name);
        }
    }

    /// The estimator is centred: Ishigami + 1000 has Ishigami's indices (to rounding), and so do
    /// their intervals.
    #[test]
    fn an_offset_of_the_outputs_changes_no_index() {
        let (a, b) = (7.0, 0.1);
        let f = |x: &[f64]| x[0].sin() + a * x[1].sin().powi(2) + b * x[2].powi(4) * x[0].sin();
        let pts = saltelli_unit(256, 3, 5).unwrap();
        let map = |u: &[f64]| u.iter().map(|v| std::f64::consts::PI * (2.0 * v - 1.0)).collect::<Vec<_>>();
        let split = |offset: f64| {
            let (mut fa, mut fb, mut fab) = (Vec::new(), Vec::new(), vec![Vec::new(); 3]);
            for (role, u) in &pts {
                let y = f(&map(u)) + offset;
                match role {
                    0 => fa.push(y),
                    1 => fb.push(y),
                    i => fab[i - 2].push(y),
                }
            }
            (fa, fb, fab)
        };
        let names: Vec<String> = ["x1", "x2", "x3"].iter().map(|s| s.to_string()).collect();
        let (fa, fb, fab) = split(0.0);
        let plain = sobol_indices(&names, &fa, &fb, &fab, 200, 3);
        let (fa, fb, fab) = split(1000.0);
        let offset = sobol_indices(&names, &fa, &fb, &fab, 200, 3);
        for (p, q) in plain.iter().zip(&offset) {
            for (x, y) in [(p.s1, q.s1), (p.s1_ci.0, q.s1_ci.0), (p.s1_ci.1, q.s1_ci.1), (p.st, q.st)] {
                assert!((x - y).abs() < 1e-9, "{}: {x} against {y} with the offset", p.name);
            }
            assert!(p.implausible().is_none(), "{:?}", p.implausible());
        }
        let wild = Indices { name: "k".into(), s1: 269.8, s1_ci: (269.8, 269.8), st: 0.5, st_ci: (0.4, 0.6) };
        assert!(wild.implausible().unwrap().contains("S1 = 269.800"));
    }

    #[test]
    fn morris_recovers_the_coefficients_of_a_linear_model_and_flags_interaction() {
        // f = 2 x0 − 3 x1 + 0 x2: every elementary effect is the coefficient, σ = 0.
        let names: Vec<String> = ["a", "b", "c"].iter().map(|s| s.to_string()).collect();
        let pts = morris_unit(20, 3, 4, 9);
        assert_eq!(pts.len(), 20 * 4);
        assert!(pts.iter().all(|(_, x)| x.iter().all(|v| (0.0..=1.0).contains(v))));
        let labels: Vec<String> = pts.iter().map(|p| p.0.clone()).collect();
        let f: Vec<f64> = pts.iter().map(|(_, x)| 2.0 * x[0] - 3.0 * x[1]).collect();
        let m = morris_measures(&names, &labels, &f, 4).unwrap();
        for (x, want) in m.iter().zip([2.0, -3.0, 0.0]) {
            assert!((x.mu - want).abs() < 1e-12 && (x.mu_star - want.abs()).abs() < 1e-12 && x.sigma < 1e-12, "{x:?}");
        }
        // With an interaction x0·x1, x0's effects vary: σ > 0.
        let g: Vec<f64> = pts.iter().map(|(_, x)| x[0] * x[1]).collect();
        let m = morris_measures(&names, &labels, &g, 4).unwrap();
        assert!(m[0].sigma > 0.05 && m[2].mu_star == 0.0, "{m:?}");
    }
}

//! Statistics of a results table (`iwmsim stats`): per group of the `--by` columns, for each
//! metric, the count, mean, standard deviation (n − 1), minimum, the 5/50/95 % quantiles
//! (linear interpolation between order statistics, NumPy's default) and maximum, with the failed
//! cases counted and their reasons; written as CSV and Markdown with an ECDF plot per metric.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::error::{Error, IoContext, Result};
use crate::plot::{Chart, Legend, Series, render};
use crate::table::{Table, Values};
use crate::write::write_atomic;

/// The statistics of one metric in one group.
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    /// Values present.
    pub count: usize,
    /// Mean.
    pub mean: f64,
    /// Sample standard deviation (n − 1; 0 for one value).
    pub std: f64,
    /// Smallest.
    pub min: f64,
    /// 5 % quantile.
    pub q05: f64,
    /// Median.
    pub q50: f64,
    /// 95 % quantile.
    pub q95: f64,
    /// Largest.
    pub max: f64,
}

/// The `p` quantile of sorted values by linear interpolation between order statistics.
pub fn quantile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let h = p * (sorted.len() - 1) as f64;
    let (lo, hi) = (h.floor() as usize, h.ceil() as usize);
    sorted[lo] + (h - lo as f64) * (sorted[hi] - sorted[lo])
}

impl Summary {
    /// The statistics of `values` (NaN ones left out).
    pub fn of(values: &[f64]) -> Self {
        let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
        v.sort_by(f64::total_cmp);
        let n = v.len();
        let mean = if n == 0 { f64::NAN } else { v.iter().sum::<f64>() / n as f64 };
        let std = if n < 2 { 0.0 } else { (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt() };
        Summary {
            count: n,
            mean,
            std,
            min: v.first().copied().unwrap_or(f64::NAN),
            q05: quantile(&v, 0.05),
            q50: quantile(&v, 0.5),
            q95: quantile(&v, 0.95),
            max: v.last().copied().unwrap_or(f64::NAN),
        }
    }
}

/// One group: its key values, its cases, the failures and each metric's statistics.
#[derive(Debug, Clone, PartialEq)]
pub struct Group {
    /// The `--by` columns' values.
    pub key: Vec<String>,
    /// Cases in the group.
    pub cases: usize,
    /// Failed cases, by reason (the `error` column's text, or the status).
    pub failures: BTreeMap<String, usize>,
    /// Per metric.
    pub metrics: Vec<(String, Summary)>,
    /// Per metric, the sorted values (for the ECDF).
    values: Vec<Vec<f64>>,
}

/// The statistics of `table` grouped by `by` for `metrics` (all numeric columns but the `by`
/// ones, `seed` and the swept parameters when empty).
pub fn group_stats(table: &Table, by: &[String], metrics: &[String]) -> Result<Vec<Group>> {
    let col = |name: &str| {
        table
            .headers
            .iter()
            .position(|h| h == name)
            .ok_or_else(|| Error::Input(format!("`{name}` is not a column of the results table; it has {}", table.headers.join(", "))))
    };
    let by_cols: Vec<usize> = by.iter().map(|b| col(b)).collect::<Result<_>>()?;
    let status = table.headers.iter().position(|h| h == "status");
    let error = table.headers.iter().position(|h| h == "error");
    let metric_cols: Vec<usize> = if metrics.is_empty() {
        // Every numeric column after the status columns (the metrics of a sweep's table).
        let first = table.headers.iter().position(|h| h == "warnings").map_or(0, |w| w + 1);
        (first..table.headers.len()).filter(|&k| matches!(table.columns[k], Values::Numbers(_)) && !by_cols.contains(&k)).collect()
    } else {
        metrics.iter().map(|m| col(m)).collect::<Result<_>>()?
    };
    for &k in &metric_cols {
        if !matches!(table.columns[k], Values::Numbers(_)) {
            return Err(Error::Input(format!("`{}` is not a numeric column", table.headers[k])));
        }
    }
    let text = |k: usize, r: usize| match &table.columns[k] {
        Values::Text(v) => v[r].clone(),
        Values::Numbers(v) => v[r].map_or(String::new(), |x| x.to_string()),
    };
    let mut groups: BTreeMap<Vec<String>, Vec<usize>> = BTreeMap::new();
    for r in 0..table.rows() {
        groups.entry(by_cols.iter().map(|&k| text(k, r)).collect()).or_default().push(r);
    }
    Ok(groups
        .into_iter()
        .map(|(key, rows)| {
            let mut failures = BTreeMap::new();
            let mut ok_rows = Vec::new();
            for &r in &rows {
                match status.map(|s| text(s, r)) {
                    Some(s) if s != "ok" => {
                        let reason = error.map(|e| text(e, r)).filter(|e| !e.is_empty()).unwrap_or(s);
                        *failures.entry(reason).or_insert(0) += 1;
                    }
                    _ => ok_rows.push(r),
                }
            }
            let values: Vec<Vec<f64>> = metric_cols
                .iter()
                .map(|&k| match &table.columns[k] {
                    Values::Numbers(v) => {
                        let mut x: Vec<f64> = ok_rows.iter().filter_map(|&r| v[r]).filter(|x| x.is_finite()).collect();
                        x.sort_by(f64::total_cmp);
                        x
                    }
                    Values::Text(_) => Vec::new(),
                })
                .collect();
            let metrics = metric_cols.iter().zip(&values).map(|(&k, v)| (table.headers[k].clone(), Summary::of(v))).collect();
            Group { key, cases: rows.len(), failures, metrics, values }
        })
        .collect())
}

/// `iwmsim stats`: the statistics of the table at `results` into `out` (`stats.csv`,
/// `stats.md`, and for each metric asked for an ECDF figure); returns the files written.
pub fn write_stats(results: &Path, by: &[String], metrics: &[String], out: &Path) -> Result<(Vec<Group>, Vec<PathBuf>)> {
    let text = std::fs::read_to_string(results).io("read the results table", results)?;
    let table = Table::from_csv(&text).map_err(|e| Error::Input(format!("{}: {e}", results.display())))?;
    let groups = group_stats(&table, by, metrics)?;
    std::fs::create_dir_all(out).io("create the output folder", out)?;
    let mut csv = String::new();
    let _ = writeln!(csv, "{}{}metric,count,failed,mean,std,min,q05,q50,q95,max", by.join(","), if by.is_empty() { "" } else { "," });
    let mut md = format!("# Statistics of {}\n\n", results.display());
    let _ = writeln!(
        md,
        "| {}metric | n | failed | mean | std | min | 5 % | median | 95 % | max |",
        by.iter().map(|b| format!("{b} | ")).collect::<String>()
    );
    let _ = writeln!(md, "|{}", "---|".repeat(by.len() + 10));
    for g in &groups {
        let failed: usize = g.failures.values().sum();
        for (name, s) in &g.metrics {
            let key: String = g.key.iter().map(|k| format!("{k},")).collect();
            let _ =
                writeln!(csv, "{key}{name},{},{failed},{},{},{},{},{},{},{}", s.count, s.mean, s.std, s.min, s.q05, s.q50, s.q95, s.max);
            let f = |x: f64| format!("{x:.6e}");
            let _ = writeln!(
                md,
                "| {}{name} | {} | {failed} | {} | {} | {} | {} | {} | {} | {} |",
                g.key.iter().map(|k| format!("{k} | ")).collect::<String>(),
                s.count,
                f(s.mean),
                f(s.std),
                f(s.min),
                f(s.q05),
                f(s.q50),
                f(s.q95),
                f(s.max)
            );
        }
    }
    let failures: Vec<(String, usize)> = groups.iter().flat_map(|g| g.failures.iter().map(|(r, n)| (r.clone(), *n))).collect();
    if !failures.is_empty() {
        md.push_str("\n## Failed cases\n\n");
        let mut all: BTreeMap<String, usize> = BTreeMap::new();
        for (r, n) in failures {
            *all.entry(r).or_insert(0) += n;
        }
        for (r, n) in all {
            let _ = writeln!(md, "- {n} × {r}");
        }
    }
    let mut files = vec![out.join("stats.csv"), out.join("stats.md")];
    write_atomic(&files[0], csv.as_bytes())?;
    write_atomic(&files[1], md.as_bytes())?;
    // An ECDF per metric asked for (with every metric, the figures would be dozens).
    for name in metrics {
        let series: Vec<Series> = groups
            .iter()
            .filter_map(|g| {
                let k = g.metrics.iter().position(|(m, _)| m == name)?;
                let v = &g.values[k];
                let n = v.len() as f64;
                let mut pts = Vec::with_capacity(2 * v.len());
                for (i, x) in v.iter().enumerate() {
                    pts.push((*x, i as f64 / n));
                    pts.push((*x, (i + 1) as f64 / n));
                }
                let label = if by.is_empty() {
                    String::new()
                } else {
                    by.iter().zip(&g.key).map(|(b, k)| format!("{b} = {k}")).collect::<Vec<_>>().join(", ")
                };
                Some(Series::new(label, pts))
            })
            .collect();
        let chart = Chart::new(format!("ECDF of {name}"), name.clone(), "cumulative fraction [–]", series)
            .legend(Legend::LowerRight)
            .markers(false)
            .y_range(0.0, 1.0);
        let stem = crate::write::file_stem(name);
        files.extend(render(&chart, &out.join(format!("ecdf_{stem}")))?.iter().map(|f| out.join(f)));
    }
    Ok((groups, files))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_interpolate_between_order_statistics() {
        // NumPy: np.quantile([1, 2, 3, 4], [0.05, 0.5, 0.95]) = [1.15, 2.5, 3.85].
        let v = [1.0, 2.0, 3.0, 4.0];
        assert!((quantile(&v, 0.05) - 1.15).abs() < 1e-12);
        assert_eq!(quantile(&v, 0.5), 2.5);
        assert!((quantile(&v, 0.95) - 3.85).abs() < 1e-12);
        let s = Summary::of(&[2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0]);
        assert_eq!((s.count, s.mean, s.min, s.max), (8, 5.0, 2.0, 9.0));
        assert!((s.std - (32.0f64 / 7.0).sqrt()).abs() < 1e-12);
    }

    #[test]
    fn groups_count_their_failures_by_reason() {
        let t = Table::from_csv(
            "case,speed,seed,status,error,warnings,d\nc1,20,1,ok,,,1.0\nc2,20,2,ok,,,3.0\nc3,40,1,failed,air gap closed,,\nc4,40,2,ok,,,5.0\n",
        )
        .unwrap();
        let g = group_stats(&t, &["speed".into()], &[]).unwrap();
        assert_eq!(g.len(), 2);
        assert_eq!((g[0].key.clone(), g[0].cases, g[0].metrics[0].1.mean), (vec!["20".to_string()], 2, 2.0));
        assert_eq!(g[1].failures.get("air gap closed"), Some(&1));
        assert_eq!(g[1].metrics[0].1.count, 1);
        assert!(group_stats(&t, &["nope".into()], &[]).unwrap_err().to_string().contains("not a column"));
    }
}

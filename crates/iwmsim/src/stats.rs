//! Statistics of a results table (`iwmsim stats`): per group of the `--by` columns, for each
//! metric, the count, mean, standard deviation (n − 1), minimum, the 5/50/95 % quantiles
//! (linear interpolation between order statistics, NumPy's default) and maximum, with the failed
//! cases counted and their reasons; written as CSV and Markdown with an ECDF plot per metric.
//!
//! Nothing is dropped in silence: a value that is not finite (NaN, ±inf, or a number too large
//! for a double, which the CSV reader makes inf) in a case that succeeded is left out of the
//! statistics and counted in `non_finite`, and the console and `stats.md` name the metrics that
//! have any. The moments are computed on the values scaled by their largest magnitude, so values
//! near the top of the double range give a finite mean and spread.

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
    /// Finite values present (the statistics are of these).
    pub count: usize,
    /// Values present that are not finite (NaN, ±inf), left out of the statistics.
    pub non_finite: usize,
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
    /// The statistics of `values`: the finite ones, the others counted in `non_finite`.
    pub fn of(values: &[f64]) -> Self {
        let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
        v.sort_by(f64::total_cmp);
        let n = v.len();
        // Scaled by the largest magnitude, so that neither the sum nor the squares overflow.
        let scale = v.iter().fold(0.0f64, |a, x| a.max(x.abs()));
        let (mean, std) = if n == 0 {
            (f64::NAN, 0.0)
        } else if scale == 0.0 {
            (0.0, 0.0)
        } else {
            let m = v.iter().map(|x| x / scale).sum::<f64>() / n as f64;
            let sd = if n < 2 { 0.0 } else { (v.iter().map(|x| (x / scale - m).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt() };
            (m * scale, sd * scale)
        };
        Summary {
            count: n,
            non_finite: values.len() - n,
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

/// Whether a column holds numbers.
fn numeric(c: &Values) -> bool {
    matches!(c, Values::Numbers(_) | Values::Integers(_))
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
    if let Some(h) = table.headers.iter().enumerate().find_map(|(k, h)| table.headers[..k].contains(h).then_some(h)) {
        return Err(Error::Input(format!(
            "the results table has two columns named `{h}`: a column's statistics would be another's; rename or drop one"
        )));
    }
    for (what, names) in [("--by", by), ("--metric", metrics)] {
        if let Some(n) = names.iter().enumerate().find_map(|(k, n)| names[..k].contains(n).then_some(n)) {
            return Err(Error::Input(format!("{what} `{n}` is given twice")));
        }
    }
    let by_cols: Vec<usize> = by.iter().map(|b| col(b)).collect::<Result<_>>()?;
    let status = table.headers.iter().position(|h| h == "status");
    let error = table.headers.iter().position(|h| h == "error");
    let metric_cols: Vec<usize> = if metrics.is_empty() {
        // Every numeric column after the status columns (the metrics of a sweep's table).
        let first = table.headers.iter().position(|h| h == "warnings").map_or(0, |w| w + 1);
        (first..table.headers.len()).filter(|&k| numeric(&table.columns[k]) && !by_cols.contains(&k)).collect()
    } else {
        metrics.iter().map(|m| col(m)).collect::<Result<_>>()?
    };
    for &k in &metric_cols {
        if !numeric(&table.columns[k]) {
            return Err(Error::Input(format!("`{}` is not a numeric column", table.headers[k])));
        }
    }
    let text = |k: usize, r: usize| match &table.columns[k] {
        Values::Text(v) => v[r].clone(),
        Values::Numbers(v) => v[r].map_or(String::new(), |x| x.to_string()),
        Values::Integers(v) => v[r].map_or(String::new(), |x| x.to_string()),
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
                    Values::Numbers(v) => ok_rows.iter().filter_map(|&r| v[r]).collect(),
                    Values::Integers(v) => ok_rows.iter().filter_map(|&r| v[r].map(|x| x as f64)).collect(),
                    Values::Text(_) => Vec::new(),
                })
                .collect();
            let metrics = metric_cols.iter().zip(&values).map(|(&k, v)| (table.headers[k].clone(), Summary::of(v))).collect();
            // The ECDF's values: the finite ones, sorted.
            let values = values
                .into_iter()
                .map(|mut x| {
                    x.retain(|x| x.is_finite());
                    x.sort_by(f64::total_cmp);
                    x
                })
                .collect();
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
    let _ = writeln!(
        csv,
        "{}{}metric,count,non_finite,failed,mean,std,min,q05,q50,q95,max",
        by.join(","),
        if by.is_empty() { "" } else { "," }
    );
    let mut md = format!("# Statistics of {}\n\n", results.display());
    let _ = writeln!(
        md,
        "| {}metric | n | not finite | failed | mean | std | min | 5 % | median | 95 % | max |",
        by.iter().map(|b| format!("{b} | ")).collect::<String>()
    );
    let _ = writeln!(md, "|{}", "---|".repeat(by.len() + 11));
    for g in &groups {
        let failed: usize = g.failures.values().sum();
        for (name, s) in &g.metrics {
            let key: String = g.key.iter().map(|k| format!("{k},")).collect();
            let _ = writeln!(
                csv,
                "{key}{name},{},{},{failed},{},{},{},{},{},{},{}",
                s.count, s.non_finite, s.mean, s.std, s.min, s.q05, s.q50, s.q95, s.max
            );
            let f = |x: f64| crate::number::metric(name, x);
            let _ = writeln!(
                md,
                "| {}{name} | {} | {} | {failed} | {} | {} | {} | {} | {} | {} | {} |",
                g.key.iter().map(|k| format!("{k} | ")).collect::<String>(),
                s.count,
                s.non_finite,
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
    let non_finite = non_finite_metrics(&groups);
    if !non_finite.is_empty() {
        md.push_str("\n## Values that are not finite\n\nLeft out of the statistics above (NaN, ±inf, or too large for a double):\n\n");
        for (name, n) in &non_finite {
            let _ = writeln!(md, "- `{name}`: {n}");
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
        let chart = Chart::new(format!("ECDF of {name}"), crate::table::axis_label(name), "cumulative fraction [–]", series)
            .legend(Legend::LowerRight)
            .markers(false)
            .y_range(0.0, 1.0);
        let stem = crate::write::file_stem(name);
        files.extend(render(&chart, &out.join(format!("ecdf_{stem}")))?.iter().map(|f| out.join(f)));
    }
    Ok((groups, files))
}

/// The metrics with values that are not finite in any group, with their count over the groups,
/// in column order.
pub fn non_finite_metrics(groups: &[Group]) -> Vec<(String, usize)> {
    let mut out: Vec<(String, usize)> = Vec::new();
    for g in groups {
        for (name, s) in g.metrics.iter().filter(|(_, s)| s.non_finite > 0) {
            match out.iter_mut().find(|(n, _)| n == name) {
                Some((_, n)) => *n += s.non_finite,
                None => out.push((name.clone(), s.non_finite)),
            }
        }
    }
    out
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

    /// NaN, inf and a number past the double range (read as inf) in cases that succeeded are
    /// counted, not dropped in silence; values near the top of the range give a finite mean
    /// and spread (1e308 and 1.5e308: mean 1.25e308, std 0.5e308/√2).
    #[test]
    fn values_that_are_not_finite_are_counted_and_huge_ones_do_not_overflow() {
        let t = Table::from_csv("case,status,warnings,d,e\nc1,ok,,1.0,1e308\nc2,ok,,NaN,1.5e308\nc3,ok,,inf,\nc4,ok,,1e999,\n").unwrap();
        let g = group_stats(&t, &[], &[]).unwrap();
        let (d, e) = (&g[0].metrics[0].1, &g[0].metrics[1].1);
        assert_eq!((d.count, d.non_finite, d.mean), (1, 3, 1.0));
        assert_eq!(non_finite_metrics(&g), vec![("d".to_string(), 3)]);
        assert_eq!(e.non_finite, 0);
        assert!((e.mean / 1.25e308 - 1.0).abs() < 1e-15, "{}", e.mean);
        assert!((e.std / (0.5e308 / 2f64.sqrt()) - 1.0).abs() < 1e-15, "{}", e.std);
    }

    /// A column given twice, in the table or in the request, is refused by name.
    #[test]
    fn a_column_given_twice_is_refused() {
        let t = Table::from_csv("case,status,warnings,d,d\nc1,ok,,1.0,2.0\n").unwrap();
        let e = group_stats(&t, &[], &[]).unwrap_err().to_string();
        assert!(e.contains("two columns named `d`"), "{e}");
        let t = Table::from_csv("case,status,warnings,d\nc1,ok,,1.0\n").unwrap();
        let e = group_stats(&t, &[], &["d".into(), "d".into()]).unwrap_err().to_string();
        assert!(e.contains("--metric `d` is given twice"), "{e}");
    }
}

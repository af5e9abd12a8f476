//! Looking at runs: the dashboard of one run (`iwmsim plot`) and the comparison of several
//! (`iwmsim compare`), read back from their folders (`summary.json`, `timeseries.csv`), so they
//! work on any run folder and on a sweep's case folders.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use serde_json::Value;

use crate::error::{Error, IoContext, Result};
use crate::plot::{Chart, Legend, Series, render_panels};
use crate::table::{Table, Values};
use crate::write::write_atomic;

/// A time series read back from `timeseries.csv`: column names and units, and the values.
#[derive(Debug, Clone, PartialEq)]
pub struct TimeSeries {
    /// Column names (without the unit), in file order.
    pub names: Vec<String>,
    /// Their units.
    pub units: Vec<String>,
    /// `columns[k]` is the column `names[k]`.
    pub columns: Vec<Vec<f64>>,
}

impl TimeSeries {
    /// Reads `timeseries.csv` (header `name [unit],...`, then numbers).
    pub fn read(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).io("read the time series", path)?;
        let table = Table::from_csv(&text).map_err(|e| Error::Input(format!("{}: {e}", path.display())))?;
        Self::from_table(&table, path)
    }

    /// The time series of a table read from `path` (CSV or Parquet): every cell a number.
    pub fn from_table(table: &Table, path: &Path) -> Result<Self> {
        let (names, units) = (0..table.headers.len()).map(|k| table.name_and_unit(k)).map(|(n, u)| (n.to_string(), u.to_string())).unzip();
        let columns = table
            .columns
            .iter()
            .zip(&table.headers)
            .map(|(c, h)| match c {
                Values::Numbers(v) => v
                    .iter()
                    .enumerate()
                    .map(|(r, x)| x.ok_or_else(|| Error::Input(format!("{} row {}: column `{h}` has no value", path.display(), r + 2))))
                    .collect(),
                Values::Integers(v) => v
                    .iter()
                    .enumerate()
                    .map(|(r, x)| {
                        x.map(|x| x as f64)
                            .ok_or_else(|| Error::Input(format!("{} row {}: column `{h}` has no value", path.display(), r + 2)))
                    })
                    .collect(),
                Values::Text(_) => Err(Error::Input(format!("{}: column `{h}` holds text where numbers are expected", path.display()))),
            })
            .collect::<Result<_>>()?;
        Ok(Self { names, units, columns })
    }

    /// The column `name`, if there is one.
    pub fn get(&self, name: &str) -> Option<&[f64]> {
        self.names.iter().position(|n| n == name).map(|k| self.columns[k].as_slice())
    }

    /// The unit of column `name`.
    pub fn unit(&self, name: &str) -> Option<&str> {
        self.names.iter().position(|n| n == name).map(|k| self.units[k].as_str())
    }

    /// The rows of the window, t ≥ 0 (the lead-in at constant speed left out); the whole
    /// series when no row is in the window.
    pub fn window(&self) -> TimeSeries {
        let Some(t) = self.get("t") else { return self.clone() };
        let Some(first) = t.iter().position(|t| *t >= 0.0) else { return self.clone() };
        TimeSeries {
            names: self.names.clone(),
            units: self.units.clone(),
            columns: self.columns.iter().map(|c| c[first..].to_vec()).collect(),
        }
    }

    fn series(&self, label: &str, name: &str, scale: f64) -> Option<Series> {
        let (t, y) = (self.get("t")?, self.get(name)?);
        Some(Series::new(label, t.iter().zip(y).map(|(t, y)| (*t, scale * y)).collect()))
    }
}

/// A run folder: its summary and, if written, its time series.
#[derive(Debug, Clone)]
pub struct RunFolder {
    /// The folder.
    pub dir: PathBuf,
    /// `summary.json`.
    pub summary: Value,
    /// `timeseries.csv`, if the run wrote it.
    pub series: Option<TimeSeries>,
}

impl RunFolder {
    /// Reads a run folder (or a sweep's case folder).
    pub fn read(dir: &Path) -> Result<Self> {
        let path = dir.join("summary.json");
        let text = std::fs::read_to_string(&path).map_err(|e| {
            Error::Input(format!(
                "{} is not a run folder: cannot read its summary.json ({e}); expected the folder of `iwmsim run` or a sweep's cases/<id>",
                dir.display()
            ))
        })?;
        let summary: Value = serde_json::from_str(&text).map_err(|e| Error::Input(format!("{}: {e}", path.display())))?;
        let csv = dir.join("timeseries.csv");
        let series = if csv.is_file() { Some(TimeSeries::read(&csv)?) } else { Self::read_parquet(dir)? };
        Ok(Self { dir: dir.to_path_buf(), summary, series })
    }

    /// `timeseries.parquet`, if there is one (with the `parquet` feature).
    #[cfg(feature = "parquet")]
    fn read_parquet(dir: &Path) -> Result<Option<TimeSeries>> {
        let path = dir.join("timeseries.parquet");
        if !path.is_file() {
            return Ok(None);
        }
        let table = crate::table::read_parquet(std::fs::read(&path).io("read the time series", &path)?)?;
        Ok(Some(TimeSeries::from_table(&table, &path)?))
    }

    #[cfg(not(feature = "parquet"))]
    fn read_parquet(_dir: &Path) -> Result<Option<TimeSeries>> {
        Ok(None)
    }

    /// A short name: the scenario's name, or the folder's.
    pub fn name(&self) -> String {
        let folder = self.dir.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        match self.summary.pointer("/scenario/name").and_then(Value::as_str) {
            Some(n) if n != folder => format!("{folder} ({n})"),
            _ => folder,
        }
    }

    fn number(&self, pointer: &str) -> Option<f64> {
        self.summary.pointer(pointer).and_then(Value::as_f64)
    }
}

/// The panels of the dashboard of `run`: speeds, slip, torques, currents, UEMF, air gap, ride;
/// a vehicle's corner channels one line per corner (the front's and the rear's, or the four of a
/// full vehicle), its pitch, and a full vehicle's yaw rate, roll and lateral deviation.
fn dashboard_panels(run: &RunFolder, ts: &TimeSeries) -> Vec<Chart> {
    let t = "t [s] (0 at the brake onset)";
    let mut panels = Vec::new();
    // The corners by their channels' suffix (the quarter car's none, a half car's _f and _r, a
    // full vehicle's _fl … _rr), each labelled with its name.
    let n = if ts.get("slip_fl").is_some() {
        4
    } else if ts.get("slip_f").is_some() {
        2
    } else {
        1
    };
    let corners: Vec<(&str, String)> = iwmsim_core::corner_suffixes(n)
        .iter()
        .zip(iwmsim_core::plant::corner_names(n))
        .map(|(suffix, name)| (*suffix, if name.is_empty() { String::new() } else { format!(" ({name})") }))
        .collect();
    let each = |label: &str, name: &str, scale: f64| -> Vec<Series> {
        corners.iter().filter_map(|(suffix, tag)| ts.series(&format!("{label}{tag}"), &format!("{name}{suffix}"), scale)).collect()
    };
    let r_e = run.number("/scenario/quarter_car/r_e");
    let mut speeds: Vec<Series> = ts.series("vehicle v", "v", 1.0).into_iter().collect();
    if let Some(r) = r_e {
        speeds.extend(each("wheel ωR_e", "omega", r));
    }
    panels.push(Chart::new("Vehicle and wheel speed", t, "speed [m/s]", speeds));
    let mut slip = each("slip λ", "slip", 1.0);
    if let (Some(target), Some(tt)) = (run.number("/metrics/target_slip"), ts.get("t")) {
        let (t0, t1) = (tt.iter().copied().fold(f64::INFINITY, f64::min), tt.iter().copied().fold(f64::NEG_INFINITY, f64::max));
        slip.push(Series::new(format!("target λ* = {target}"), vec![(t0.max(0.0), target), (t1, target)]));
    }
    panels.push(Chart::new("Slip against its target", t, "slip ratio λ [–]", slip).legend(Legend::UpperLeft));
    let torques: Vec<Series> =
        [("hydraulic T_hyd", "brake_torque_hyd"), ("motor T_m", "motor_torque")].iter().flat_map(|(l, n)| each(l, n, 1.0)).collect();
    panels.push(Chart::new("Hydraulic and motor torque", t, "torque [N·m]", torques).legend(Legend::LowerLeft));
    // The first corner's currents alone (every corner's phases in one panel is unreadable).
    let (first, first_tag) = &corners[0];
    let currents: Vec<Series> =
        (1..=iwmsim_core::motor::MACHINE_SLOTS).filter_map(|k| ts.series(&format!("i_{k}"), &format!("i_{k}{first}"), 1.0)).collect();
    panels.push(Chart::new(format!("Phase currents{first_tag}"), t, "current [A]", currents));
    let uemf: Vec<Series> = [("vertical F_uv", "f_uv"), ("longitudinal F_ul", "f_ul")].iter().flat_map(|(l, n)| each(l, n, 1.0)).collect();
    panels.push(Chart::new("UEMF components", t, "force [N]", uemf));
    // The smallest radial air gap g₀ − |ε| (the eccentricity in use, static and dynamic).
    let mut gap = Vec::new();
    for (suffix, tag) in &corners {
        if let (Some(g0), Some(tt), Some(ex), Some(ey)) =
            (run.number("/scenario/motor/srm/air_gap"), ts.get("t"), ts.get(&format!("eps_x{suffix}")), ts.get(&format!("eps_y{suffix}")))
        {
            let pts = tt.iter().zip(ex.iter().zip(ey)).map(|(t, (x, y))| (*t, 1e3 * (g0 - x.hypot(*y)))).collect();
            gap.push(Series::new(format!("g₀ − |ε|{tag}"), pts));
        }
    }
    let gap_legend = if corners.len() > 1 { Legend::LowerLeft } else { Legend::None };
    panels.push(Chart::new("Air gap", t, "air gap [mm]", gap).legend(gap_legend));
    panels.push(
        Chart::new("Sprung-mass acceleration", t, "SMA [m/s²]", ts.series("SMA", "sma", 1.0).into_iter().collect()).legend(Legend::None),
    );
    let rs_td: Vec<Series> = [("RS", "rs"), ("TD", "td")].iter().flat_map(|(l, n)| each(l, n, 1e3)).collect();
    panels.push(Chart::new("Rattle space and tire deflection", t, "deflection [mm]", rs_td));
    let pitch: Vec<Series> = ts.series("pitch θ", "pitch", 180.0 / std::f64::consts::PI).into_iter().collect();
    panels.push(Chart::new("Body pitch (nose up positive)", t, "pitch [deg]", pitch).legend(Legend::None));
    let deg = 180.0 / std::f64::consts::PI;
    let yaw: Vec<Series> =
        [("yaw rate r [deg/s]", "yaw_rate"), ("roll φ [deg]", "roll")].iter().filter_map(|(l, n)| ts.series(l, n, deg)).collect();
    panels.push(Chart::new("Yaw rate and roll (left positive)", t, "[deg/s], [deg]", yaw));
    let lateral: Vec<Series> = ts.series("Y", "y_global", 1.0).into_iter().collect();
    panels.push(Chart::new("Lateral deviation (left positive)", t, "Y [m]", lateral).legend(Legend::None));
    panels.retain(|c| c.series.iter().any(|s| !s.points.is_empty()));
    panels
}

/// Where [`plot_run`] writes when no folder is given: `RUN_DIR/plots`.
pub fn default_plot_dir(run_dir: &Path) -> PathBuf {
    run_dir.join("plots")
}

/// `iwmsim plot`: the dashboard of the run in `run_dir` (or, with `channels`, one panel per
/// channel) into `out`, over the window (t ≥ 0), and with the lead-in before it if `lead_in`;
/// returns the files written.
pub fn plot_run(run_dir: &Path, out: &Path, channels: Option<&[String]>, lead_in: bool) -> Result<Vec<PathBuf>> {
    let run = RunFolder::read(run_dir)?;
    let whole = run.series.as_ref().ok_or_else(|| {
        Error::Input(format!(
            "{} has no timeseries.csv or timeseries.parquet (the run was made without its time series, or as .mat): nothing to plot",
            run_dir.display()
        ))
    })?;
    if whole.columns.first().is_none_or(|c| c.is_empty()) {
        return Err(Error::Input(format!(
            "{}: the time series has no samples (a header only): nothing to plot; run the scenario again with its time series",
            run_dir.display()
        )));
    }
    let window;
    let ts = if lead_in {
        whole
    } else {
        window = whole.window();
        &window
    };
    std::fs::create_dir_all(out).io("create the output folder", out)?;
    let (stem, panels, title) = match channels {
        None => ("dashboard", dashboard_panels(&run, ts), format!("Dashboard of {}", run.name())),
        Some(names) => {
            let mut panels = Vec::new();
            for name in names {
                let series = ts.series(name, name, 1.0).ok_or_else(|| {
                    Error::Input(format!("--channels: `{name}` is not a channel of {}; it has {}", run_dir.display(), ts.names.join(", ")))
                })?;
                let unit = ts.unit(name).unwrap_or_default();
                panels.push(
                    Chart::new(name.clone(), "t [s] (0 at the brake onset)", format!("{name} [{unit}]"), vec![series]).legend(Legend::None),
                );
            }
            ("channels", panels, format!("{} of {}", names.join(", "), run.name()))
        }
    };
    if panels.is_empty() {
        return Err(Error::Input("no channel to plot".into()));
    }
    let columns = if panels.len() > 1 { 2 } else { 1 };
    let files = render_panels(&title, &panels, columns, &out.join(stem))?;
    Ok(files.iter().map(|f| out.join(f)).collect())
}

/// One metric across the compared runs.
#[derive(Debug, Clone, PartialEq)]
pub struct MetricRow {
    /// Metric name (as in `summary.json`).
    pub name: String,
    /// Its value in each run (None where the run has none).
    pub values: Vec<Option<f64>>,
}

impl MetricRow {
    /// Each value minus the first run's.
    pub fn diffs(&self) -> Vec<Option<f64>> {
        let base = self.values[0];
        self.values.iter().map(|v| Some((*v)? - base?)).collect()
    }

    /// Each value relative to the first run's (None where the first is 0 or absent).
    pub fn relative(&self) -> Vec<Option<f64>> {
        let base = self.values[0].filter(|b| *b != 0.0);
        self.values.iter().map(|v| Some((*v)? / base? - 1.0)).collect()
    }
}

/// What `iwmsim compare` found.
#[derive(Debug, Clone)]
pub struct Comparison {
    /// The runs' names, in the order given (the first is the base).
    pub runs: Vec<String>,
    /// Every metric of any run.
    pub metrics: Vec<MetricRow>,
    /// Every scenario parameter whose value differs between the runs: path and the values.
    pub differences: Vec<(String, Vec<String>)>,
    /// The files written.
    pub files: Vec<PathBuf>,
}

/// The leaves of a JSON tree by dotted path.
fn leaves(prefix: &str, v: &Value, out: &mut BTreeMap<String, String>) {
    match v {
        Value::Object(map) => {
            for (k, x) in map {
                leaves(&if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") }, x, out);
            }
        }
        other => {
            out.insert(prefix.to_string(), other.to_string());
        }
    }
}

/// A metric's value for the Markdown table (its unit from its name; the CSV keeps every digit).
fn fmt(name: &str, v: Option<f64>) -> String {
    v.map_or("–".to_string(), |x| crate::number::metric(name, x))
}

/// `iwmsim compare`: the metrics of `dirs` side by side with their differences from the first,
/// the scenario parameters that differ, and overlaid plots of the main channels over the window
/// (t ≥ 0; with the lead-in before it if `lead_in`), into `out`.
pub fn compare(dirs: &[PathBuf], out: &Path, lead_in: bool) -> Result<Comparison> {
    if dirs.len() < 2 {
        return Err(Error::Input(format!("compare needs two run folders or more, got {}", dirs.len())));
    }
    let runs: Vec<RunFolder> = dirs.iter().map(|d| RunFolder::read(d)).collect::<Result<_>>()?;
    let names: Vec<String> = runs.iter().map(RunFolder::name).collect();
    let mut metric_names: Vec<String> = Vec::new();
    for r in &runs {
        if let Some(m) = r.summary.get("metrics").and_then(Value::as_object) {
            for k in m.keys() {
                if !metric_names.contains(k) {
                    metric_names.push(k.clone());
                }
            }
        }
    }
    let metrics: Vec<MetricRow> = metric_names
        .into_iter()
        .map(|name| {
            let values = runs.iter().map(|r| r.summary.get("metrics").and_then(|m| m.get(&name)).and_then(Value::as_f64)).collect();
            MetricRow { name, values }
        })
        .collect();
    let trees: Vec<BTreeMap<String, String>> = runs
        .iter()
        .map(|r| {
            let mut t = BTreeMap::new();
            leaves("", r.summary.get("scenario").unwrap_or(&Value::Null), &mut t);
            t
        })
        .collect();
    let mut paths: Vec<&String> = trees.iter().flat_map(|t| t.keys()).collect();
    paths.sort();
    paths.dedup();
    let differences: Vec<(String, Vec<String>)> = paths
        .into_iter()
        .filter_map(|p| {
            let vals: Vec<String> = trees.iter().map(|t| t.get(p).cloned().unwrap_or_else(|| "–".into())).collect();
            vals.iter().any(|v| *v != vals[0]).then(|| (p.clone(), vals))
        })
        .filter(|(p, _)| p != "name" && p != "description")
        .collect();
    std::fs::create_dir_all(out).io("create the output folder", out)?;
    // The tables.
    let mut md = String::from("# Comparison\n\nRuns (the first is the base of the differences):\n\n");
    for (k, (n, d)) in names.iter().zip(dirs).enumerate() {
        let _ = writeln!(md, "{}. {n}: `{}`", k + 1, d.display());
    }
    md.push_str("\n## Scenario parameters that differ\n\n");
    if differences.is_empty() {
        md.push_str("None: the runs share their scenario (but for the name and description).\n");
    } else {
        let _ = writeln!(md, "| parameter | {} |\n|---|{}", names.join(" | "), "---|".repeat(names.len()));
        for (p, vals) in &differences {
            let _ = writeln!(md, "| `{p}` | {} |", vals.join(" | "));
        }
    }
    md.push_str("\n## Metrics\n\n");
    let mut header = String::from("| metric |");
    for (k, n) in names.iter().enumerate() {
        let _ = write!(header, " {n} |");
        if k > 0 {
            let _ = write!(header, " Δ{} | Δ{} rel |", k + 1, k + 1);
        }
    }
    let _ = writeln!(md, "{header}\n|---|{}", "---|".repeat(1 + 3 * (names.len() - 1)));
    let mut csv = String::from("metric,run,value,diff,relative_diff\n");
    for row in &metrics {
        let (d, r) = (row.diffs(), row.relative());
        let _ = write!(md, "| {} |", row.name);
        for k in 0..names.len() {
            let _ = write!(md, " {} |", fmt(&row.name, row.values[k]));
            if k > 0 {
                let _ = write!(md, " {} | {} |", fmt(&row.name, d[k]), r[k].map_or("–".into(), crate::number::percent));
            }
            let cell = |v: Option<f64>| v.map_or(String::new(), |x| x.to_string());
            let _ = writeln!(csv, "{},{},{},{},{}", row.name, names[k].replace(',', ";"), cell(row.values[k]), cell(d[k]), cell(r[k]));
        }
        md.push('\n');
    }
    let mut files = vec![out.join("comparison.md"), out.join("comparison.csv")];
    write_atomic(&files[0], md.as_bytes())?;
    write_atomic(&files[1], csv.as_bytes())?;
    // The overlays, where the runs have time series.
    let shown: Vec<Option<TimeSeries>> =
        runs.iter().map(|r| r.series.as_ref().map(|ts| if lead_in { ts.clone() } else { ts.window() })).collect();
    let with_series: Vec<(&String, &TimeSeries)> = names.iter().zip(&shown).filter_map(|(n, ts)| Some((n, ts.as_ref()?))).collect();
    if with_series.len() >= 2 {
        let t = "t [s] (0 at the brake onset)";
        let panels: Vec<Chart> = [
            ("v", "vehicle speed", "v [m/s]"),
            ("slip", "slip ratio", "λ [–]"),
            ("f_uv", "vertical UEMF", "F_uv [N]"),
            ("sma", "sprung-mass acceleration", "SMA [m/s²]"),
        ]
        .iter()
        .map(|(ch, title, y)| Chart::new(*title, t, *y, with_series.iter().filter_map(|(n, ts)| ts.series(n, ch, 1.0)).collect()))
        .filter(|c| !c.series.is_empty())
        .collect();
        if !panels.is_empty() {
            let written = render_panels(&format!("Comparison of {}", names.join(", ")), &panels, 2, &out.join("comparison"))?;
            files.extend(written.iter().map(|f| out.join(f)));
        }
    }
    Ok(Comparison { runs: names, metrics, differences, files })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The window is the rows from t = 0 on (the lead-in's negative times left out), every column
    /// cut alike; a series without a row in the window stays whole.
    #[test]
    fn the_window_leaves_the_lead_in_out() {
        let ts = TimeSeries {
            names: vec!["t".into(), "v".into()],
            units: vec!["s".into(), "m/s".into()],
            columns: vec![vec![-0.2, -0.1, 0.0, 0.1], vec![11.0, 11.0, 10.9, 10.8]],
        };
        let w = ts.window();
        assert_eq!(w.columns, vec![vec![0.0, 0.1], vec![10.9, 10.8]]);
        assert_eq!((w.names.clone(), w.units.clone()), (ts.names.clone(), ts.units.clone()));
        let lead_in_only = TimeSeries { columns: vec![vec![-0.2, -0.1], vec![11.0, 11.0]], ..ts.clone() };
        assert_eq!(lead_in_only.window(), lead_in_only);
    }
}

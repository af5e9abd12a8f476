//! The sweep's results table (`results.csv`), and the merge of a sharded sweep's folders into
//! one.

use std::path::{Path, PathBuf};
use std::time::Instant;

use super::{Case, FolderLock, SweepFile, SweepReport, expand};
use crate::error::{Error, IoContext, Result};
use crate::summary::CaseRecord;
use crate::write::write_atomic;

/// A case's metrics as cells under `names` ([`table_names`], the same flattening), empty
/// for a failed case.
fn metric_cells(metrics: Option<&iwmsim_core::Metrics>, names: &[String]) -> Vec<String> {
    let flat = metrics.map(flat_metrics).unwrap_or_default();
    names
        .iter()
        .map(|n| match flat.get(n) {
            Some(serde_json::Value::Number(x)) => x.to_string(),
            None | Some(serde_json::Value::Null) => String::new(),
            Some(other) => other.to_string(),
        })
        .collect()
}

/// The metrics as one flat table: a quarter car's as `summary.json` has them (the vehicle's and
/// its corner's side by side); a vehicle's with each corner's metrics under their names and
/// the corner's suffix (`min_air_gap_m_fl`), after the vehicle's.
fn flat_metrics(m: &iwmsim_core::Metrics) -> serde_json::Map<String, serde_json::Value> {
    serde_json::to_value(m).map(|v| flat_table(&v)).unwrap_or_default()
}

/// The metrics as `summary.json` writes them (its `metrics` object) as one flat table: a
/// vehicle's corners' metrics under their names and the corner's suffix (`min_air_gap_m_fl`),
/// after the vehicle's; a quarter car's as they are.
pub fn flat_table(metrics: &serde_json::Value) -> serde_json::Map<String, serde_json::Value> {
    let mut table = metrics.as_object().cloned().unwrap_or_default();
    if let Some(serde_json::Value::Array(corners)) = table.remove("corners") {
        let n = corners.len();
        for (corner, suffix) in corners.into_iter().zip(iwmsim_core::corner_suffixes(n)) {
            if let serde_json::Value::Object(c) = corner {
                table.extend(c.into_iter().map(|(k, v)| (format!("{k}{suffix}"), v)));
            }
        }
    }
    table
}

/// The metric names of a quarter car (the vehicle's and its corner's), in alphabetical order.
pub fn metric_names() -> Vec<String> {
    let one = iwmsim_core::Metrics { corners: vec![Default::default()], ..Default::default() };
    flat_metrics(&one).keys().cloned().collect()
}

/// The metric names of a vehicle of `corners` corners, as its results table and `optimize` name
/// them, in alphabetical order: the vehicle's own (with a half car's pitch and brake share, a
/// full vehicle's yaw, roll and lateral metrics) and each corner's with its suffix
/// (`min_air_gap_m_fl`); a quarter car's [`metric_names`].
pub fn vehicle_metric_names(corners: usize) -> Vec<String> {
    if corners == 1 {
        return metric_names();
    }
    let mut m = iwmsim_core::Metrics { corners: vec![Default::default(); corners], ..Default::default() };
    let v = &mut m.vehicle;
    for metric in [&mut v.peak_pitch_rad, &mut v.pitch_at_peak_rad, &mut v.front_brake_energy_share] {
        *metric = Some(0.0);
    }
    if corners == 4 {
        for metric in [
            &mut v.peak_yaw_rate_rad_s,
            &mut v.peak_roll_rad,
            &mut v.peak_lateral_accel_m_s2,
            &mut v.lateral_deviation_m,
            &mut v.heading_change_rad,
        ] {
            *metric = Some(0.0);
        }
    }
    flat_metrics(&m).keys().cloned().collect()
}

/// The metric names of a results table of `results`: a quarter car's [`metric_names`]; a
/// vehicle's own metrics that any case has, in alphabetical order, then each corner's with its
/// suffix, corner by corner (a vehicle's metrics of its kind only, such as the yaw rate, appear
/// in its summaries alone). A table of several vehicles (a sweep keeps one, the vehicle study
/// mixes them) has every case's own metrics, then the corners' of each vehicle in turn, the
/// quarter car's unsuffixed.
fn table_names(results: &[CaseRecord]) -> Vec<String> {
    let runs: Vec<&iwmsim_core::Metrics> = results.iter().filter_map(|r| r.metrics.as_ref()).collect();
    let vehicles: std::collections::BTreeSet<usize> = runs.iter().map(|m| m.corners.len()).collect();
    if vehicles.iter().all(|&n| n == 1) {
        return metric_names();
    }
    let (mut own, mut corner) = (std::collections::BTreeSet::new(), std::collections::BTreeSet::new());
    for m in runs {
        if let Ok(serde_json::Value::Object(mut table)) = serde_json::to_value(m) {
            if let Some(serde_json::Value::Array(cs)) = table.remove("corners") {
                for c in cs.iter().filter_map(|c| c.as_object()) {
                    corner.extend(c.keys().cloned());
                }
            }
            own.extend(table.keys().cloned());
        }
    }
    let mut names: Vec<String> = own.into_iter().collect();
    for corners in vehicles {
        for suffix in iwmsim_core::corner_suffixes(corners) {
            names.extend(corner.iter().map(|k| format!("{k}{suffix}")));
        }
    }
    names
}

pub(crate) fn csv_escape(s: &str) -> String {
    if s.contains([',', '"', '\n']) { format!("\"{}\"", s.replace('"', "\"\"")) } else { s.to_string() }
}

/// Writes the tidy results table: one row per case, in case order.
pub fn write_results(path: &Path, cases: &[Case], results: &[CaseRecord]) -> Result<()> {
    let paths: Vec<String> = cases.first().map(|c| c.values.iter().map(|(k, _)| k.clone()).collect()).unwrap_or_default();
    let names = table_names(results);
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

/// Joins the shards of one sweep (`iwmsim sweep --shard K/N` into each of `dirs`) into `out`:
/// every case record is copied once, the table and `sweep.json` written. Refuses folders of
/// different sweeps or of one sweep run on different base scenarios (`base_key`), a record left
/// by another sweep or another base (its `base_key`, case id or settings differ from the
/// sweep's), a record that is not a whole case record, a case recorded differently in two
/// folders, and a case no folder has. Every record is checked before any file is copied, so a
/// refused merge writes nothing; an I/O error while copying removes the case folders it made.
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
        for key in ["iwmsim_version", "spec", "cases", "base_key"] {
            if other[key] != head[key] {
                let why = if key == "base_key" {
                    "they were run on different base scenarios: the base scenario file, or a file it names, was edited between them"
                        .to_string()
                } else {
                    format!("their `{key}` differ")
                };
                return Err(Error::Input(format!(
                    "merge: {} and {} are not shards of one sweep ({why}); re-run the shards on one base",
                    first.display(),
                    d.display()
                )));
            }
        }
    }
    let base_key = head["base_key"].as_str().ok_or_else(|| {
        Error::Input(format!(
            "merge: {} has no `base_key`: it was written by an older iwmsim; re-run the shards",
            first.join("sweep.json").display()
        ))
    })?;
    let spec: SweepFile =
        toml::from_str(head["spec"].as_str().unwrap_or_default()).map_err(|e| Error::Input(format!("merge: the recorded sweep: {e}")))?;
    let cases = expand(&spec)?;
    crate::folder::refuse_another_kind(out, crate::folder::SWEEP)?;
    let _lock = FolderLock::acquire(out)?;
    // First every record is found and checked; nothing is written until all are.
    let mut found_all = Vec::with_capacity(cases.len());
    let mut missing = Vec::new();
    for case in &cases {
        let mut found: Option<(PathBuf, serde_json::Value, CaseRecord)> = None;
        for d in dirs {
            let dir = d.join("cases").join(case.id());
            let Ok(text) = std::fs::read_to_string(dir.join("summary.json")) else { continue };
            let record: serde_json::Value = serde_json::from_str(&text).map_err(|e| Error::Input(format!("{}: {e}", dir.display())))?;
            let read = check_record(&record, case, base_key, &dir)?;
            match &found {
                Some((_, r, _)) if r["case_key"] != record["case_key"] => {
                    return Err(Error::Input(format!("merge: case {} is recorded differently in two folders", case.id())));
                }
                Some(_) => {}
                None => found = Some((dir, record, read)),
            }
        }
        match found {
            Some(f) => found_all.push(f),
            None => missing.push(case.id()),
        }
    }
    if !missing.is_empty() {
        return Err(Error::Input(format!(
            "merge: {} of {} cases have no record in any folder (first: {})",
            missing.len(),
            cases.len(),
            missing[0]
        )));
    }
    let results: Vec<CaseRecord> = found_all.iter().map(|(_, _, r)| r.clone()).collect();
    // Then the copies; an I/O error removes the case folders this merge made.
    let mut made: Vec<PathBuf> = Vec::new();
    let copied = (|| -> Result<()> {
        for (case, (dir, _, _)) in cases.iter().zip(&found_all) {
            let dest = out.join("cases").join(case.id());
            if dest == *dir {
                continue;
            }
            if !dest.exists() {
                made.push(dest.clone());
            }
            std::fs::create_dir_all(&dest).io("create", &dest)?;
            for entry in std::fs::read_dir(dir).io("read", dir)?.flatten() {
                let name = entry.file_name();
                if !name.to_string_lossy().starts_with('.') {
                    let bytes = std::fs::read(entry.path()).io("read", &entry.path())?;
                    write_atomic(&dest.join(&name), &bytes)?;
                }
            }
        }
        Ok(())
    })();
    if let Err(e) = copied {
        for d in made {
            let _ = std::fs::remove_dir_all(d);
        }
        return Err(e);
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

/// Checks that `record` (read from `dir`) is `case`'s record in a sweep on the base of key
/// `base_key`: a whole case record (its id, key and status), of that base, with the case's
/// settings; returns it read.
fn check_record(record: &serde_json::Value, case: &Case, base_key: &str, dir: &Path) -> Result<CaseRecord> {
    let at = dir.join("summary.json");
    let whole = record["case"].is_string() && record["case_key"].is_string() && record["status"].is_string();
    let Some(read) = CaseRecord::read(record).filter(|_| whole) else {
        return Err(Error::Input(format!(
            "merge: {} is not a case record (it needs `case`, `case_key`, `status` and the run's fields); delete it and re-run its shard",
            at.display()
        )));
    };
    let sets: Vec<String> = case.sets();
    let recorded_sets: Option<Vec<String>> = serde_json::from_value(record["sets"].clone()).ok();
    if record["case"] != case.id().as_str() || recorded_sets.as_ref() != Some(&sets) {
        return Err(Error::Input(format!(
            "merge: {} is not this sweep's case {}: it records {} with settings {}, the sweep's are {}; it was left by another sweep: delete it and re-run its shard",
            at.display(),
            case.id(),
            record["case"],
            record["sets"],
            serde_json::Value::from(sets)
        )));
    }
    if record["base_key"] != base_key {
        return Err(Error::Input(format!(
            "merge: {} was run on another base scenario than this sweep's (the base, or a file it names, was edited since, or the folder was reused); delete it and re-run its shard",
            at.display()
        )));
    }
    Ok(read)
}

//! Golden records: what every shipped scenario and the analysis commands compute, to the last
//! bit, so that a refactor is shown to change no number (docs/ARCHITECTURE.md, "Checks").
//!
//! - `golden/runs/<preset>.<integrator>.json`: every preset under both integrators: the stop
//!   reason, the step count, every metric, every warning, and per time-series channel a digest
//!   of its values' bits (lead-in rows included);
//! - `golden/commands/<command>.json`: the data files that `srm-map`, `stability`, `modes`, `frf`
//!   and `paper --quick` write: each CSV table per column, each case's results, every other data
//!   file whole ([`file_digests`]; figures aside, their data are in the CSV files beside them).
//!
//! The digests are FNV-1a 64 over the values' IEEE bits (little-endian) or the file's bytes.
//! Every recorded entry must be reproduced exactly; one added since (a new metric, channel or
//! column) is not a difference. These are regression records, not reference values: the physics is checked against closed
//! forms and invariants elsewhere. A change meant to move a number records them again, on
//! purpose, with
//!
//! ```sh
//! IWMSIM_GOLDEN=write cargo test -p iwmsim --test golden
//! ```
//!
//! and its commit names the numbers that moved and why (`git diff crates/iwmsim/tests/golden`
//! shows them).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use iwmsim::core::Column;
use iwmsim::{Override, PRESETS, Source, VecRecorder, scenario_file};
use serde_json::{Value, json};

/// The records' folder.
fn records() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden")
}

/// Whether this run writes the records instead of checking them.
fn writing() -> bool {
    std::env::var("IWMSIM_GOLDEN").is_ok_and(|v| v == "write")
}

/// FNV-1a 64 of `bytes`, as 16 hex digits.
fn digest(bytes: impl IntoIterator<Item = u8>) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// The digest of a channel's values, bit for bit.
fn digest_values(values: impl IntoIterator<Item = f64>) -> String {
    digest(values.into_iter().flat_map(|v| v.to_bits().to_le_bytes()))
}

/// Writes `record` to `path`, or checks it against the recorded one there and lists every
/// difference (by its JSON path) in the panic.
fn check_or_write(path: &Path, record: &Value) {
    if writing() {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(path, serde_json::to_string_pretty(record).unwrap() + "\n").unwrap();
        return;
    }
    let text = std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("{}: {e} (record it with IWMSIM_GOLDEN=write cargo test -p iwmsim --test golden)", path.display()));
    let recorded: Value = serde_json::from_str(&text).unwrap();
    let mut differences = Vec::new();
    diff("", &recorded, record, &mut differences);
    assert!(differences.is_empty(), "{} is not reproduced bit for bit:\n{}", path.display(), differences.join("\n"));
}

/// Every path at which `b` (now) fails to reproduce `a` (recorded): a value changed or an entry
/// gone. An entry only in `b` is not a difference.
fn diff(at: &str, a: &Value, b: &Value, out: &mut Vec<String>) {
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            for (k, va) in x {
                match y.get(k) {
                    Some(vb) => diff(&format!("{at}/{k}"), va, vb, out),
                    None => out.push(format!("  {at}/{k}: recorded {va}, now missing")),
                }
            }
            // An entry added since the record (a new metric, channel or column) is no
            // difference: the record is what must be reproduced.
        }
        (Value::Array(x), Value::Array(y)) if x.len() == y.len() => {
            for (i, (va, vb)) in x.iter().zip(y).enumerate() {
                diff(&format!("{at}[{i}]"), va, vb, out);
            }
        }
        _ if a != b => out.push(format!("  {at}: recorded {a}, now {b}")),
        _ => {}
    }
}

/// The record of one run of `preset` with `integrator`.
fn run_record(preset: &str, integrator: &str) -> Value {
    let source = Source::Preset(preset.into());
    let resolved = scenario_file::resolve(&source, &[Override::new("simulation.integrator", integrator)]).unwrap();
    let sim = resolved.build().unwrap();
    let mut rec = VecRecorder::default();
    let outcome = sim.run(&mut rec).unwrap();
    let columns: Vec<Column> = sim.columns();
    let series: BTreeMap<String, String> =
        columns.iter().map(|c| (c.header(), digest_values(rec.samples.iter().map(|s| c.value(s))))).collect();
    let warnings: Vec<Value> = outcome.warnings.iter().map(|w| json!({ "code": w.code(), "message": w.to_string() })).collect();
    json!({
        "preset": preset,
        "integrator": integrator,
        "stop_reason": outcome.stop.as_str(),
        "steps": outcome.steps,
        "metrics": outcome.metrics,
        "warnings": warnings,
        "timeseries": { "rows": rec.samples.len(), "columns": series },
    })
}

fn check_runs(integrator: &str) {
    for preset in PRESETS {
        let record = run_record(preset.name, integrator);
        check_or_write(&records().join("runs").join(format!("{}.{integrator}.json", preset.name)), &record);
    }
}

/// Every preset with the multirate integrator (the default).
#[test]
fn every_preset_reproduces_its_golden_record_multirate() {
    check_runs("multirate");
}

/// Every preset with the reference integrator (classic RK4 at 10 µs).
#[test]
fn every_preset_reproduces_its_golden_record_reference() {
    check_runs("reference");
}

/// The digests of the data files under `dir`, by their path relative to it (module docs).
/// A CSV table is digested per column (its header's text and its cells as written), so that a
/// column added beside the recorded ones is not a difference; a case's `summary.json` by its
/// results alone (status, stop, metrics, warnings, model facts, energy balance, steps), not
/// the version, commit, wall time or the scenario echoed back; figures, the HTML page and the
/// prose of `index.md` are left out (their numbers are those of the tables).
fn file_digests(dir: &Path) -> BTreeMap<String, Value> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
                continue;
            }
            let name = path.strip_prefix(dir).unwrap().to_string_lossy().replace('\\', "/");
            let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
            // The manifest records the inputs and the version, not results.
            if ["svg", "png", "pdf", "html"].contains(&ext) || name == "index.md" || name == iwmsim::folder::MANIFEST {
                continue;
            }
            let bytes = std::fs::read(&path).unwrap();
            let record = if path.file_name().is_some_and(|n| n == "summary.json") {
                let v: Value = serde_json::from_slice(&bytes).unwrap();
                let results: BTreeMap<&str, &Value> = ["status", "stop_reason", "seed", "metrics", "warnings", "model", "energy_balance"]
                    .into_iter()
                    .map(|k| (k, &v[k]))
                    .chain([("steps", &v["run"]["steps"])])
                    .collect();
                Value::String(digest(serde_json::to_vec(&results).unwrap()))
            } else if ext == "csv" {
                csv_digests(&String::from_utf8(bytes).unwrap())
            } else {
                Value::String(digest(bytes))
            };
            out.insert(name, record);
        }
    }
    out
}

/// A CSV table's digest per column: its header text and its cells as written (quoted cells
/// kept whole).
fn csv_digests(text: &str) -> Value {
    let rows: Vec<Vec<String>> = text.lines().map(split_csv).collect();
    let Some((header, body)) = rows.split_first() else { return json!({}) };
    let columns: BTreeMap<String, Value> = header
        .iter()
        .enumerate()
        .map(|(i, h)| {
            let cells = body.iter().flat_map(|r| r.get(i).map_or("", String::as_str).bytes().chain([b'\n']));
            (h.clone(), Value::String(digest(cells.collect::<Vec<u8>>())))
        })
        .collect();
    json!({ "rows": body.len(), "columns": columns })
}

/// The cells of one CSV line (RFC 4180 quotes; the tables written here have no quoted newline).
fn split_csv(line: &str) -> Vec<String> {
    let mut cells = vec![String::new()];
    let mut quoted = false;
    for c in line.chars() {
        match c {
            '"' => quoted = !quoted,
            ',' if !quoted => cells.push(String::new()),
            _ => cells.last_mut().unwrap().push(c),
        }
    }
    cells
}

fn resolved(preset: &str) -> iwmsim::ResolvedScenario {
    scenario_file::resolve(&Source::Preset(preset.into()), &[]).unwrap()
}

/// `srm-map`, `stability`, `modes` and `frf` at the command line's defaults, for the default
/// scenario and for machines and structures beside it.
#[test]
fn the_analysis_commands_reproduce_their_golden_records() {
    let tmp = tempfile::tempdir().unwrap();
    let mut record = BTreeMap::new();
    let mut case = |name: String, f: &dyn Fn(&Path)| {
        let dir = tmp.path().join(&name);
        f(&dir);
        record.insert(name, file_digests(&dir));
    };
    for preset in ["default", "srm-12-8"] {
        case(format!("srm-map {preset}"), &|dir| {
            iwmsim::srm_map::run(&resolved(preset), 10.0, 1e-5, dir, false).unwrap();
        });
    }
    for preset in ["default", "dvas-asphalt-60kmh", "srm-10-8"] {
        case(format!("stability {preset}"), &|dir| {
            iwmsim::stability::run(&resolved(preset), (20.0, 80.0, 0.5), iwmsim::stability::Mode::Braking, dir, false).unwrap();
        });
    }
    for preset in ["default", "dvas-asphalt-60kmh"] {
        case(format!("modes {preset}"), &|dir| {
            iwmsim::linear::modes_report(&resolved(preset), None).unwrap().write(dir, false).unwrap();
        });
        case(format!("modes {preset} --speed-kmh 40"), &|dir| {
            iwmsim::linear::modes_report(&resolved(preset), Some(40.0)).unwrap().write(dir, false).unwrap();
        });
        case(format!("frf {preset}"), &|dir| {
            iwmsim::linear::frf_report(&resolved(preset), None, None, false, (0.1, 1000.0, 600)).unwrap().write(dir, false).unwrap();
        });
        case(format!("frf {preset} --uemf --class C"), &|dir| {
            let class = Some(iwmsim::core::road::IsoClass::C);
            iwmsim::linear::frf_report(&resolved(preset), None, class, true, (0.1, 1000.0, 600)).unwrap().write(dir, false).unwrap();
        });
    }
    check_or_write(&records().join("commands/analyses.json"), &serde_json::to_value(record).unwrap());
}

/// `paper --quick`: every table, the data of every figure, the index and every case's record.
#[test]
fn the_quick_paper_reproduces_its_golden_record() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("paper");
    iwmsim::paper::run(&out, &iwmsim::paper::Settings::of(true, false), None, false, &|_, _| true).unwrap();
    check_or_write(&records().join("commands/paper-quick.json"), &serde_json::to_value(file_digests(&out)).unwrap());
}

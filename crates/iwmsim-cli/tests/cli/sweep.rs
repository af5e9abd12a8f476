//! `sweep`: parallel and resumed sweeps, failed cases, folder locks.

use std::process::Command;

use super::*;

const SMALL_SWEEP: &str = r#"
name = "small"
preset = "default"
seeds = [1, 2]
[set]
"manoeuvre.lead_in_s" = 0.2
[grid]
"manoeuvre.speed_kmh" = [20.0, 30.0]
"motor.eccentricity.static_x" = [0.0, 0.4]
"#;

#[test]
fn a_parallel_sweep_equals_the_same_cases_run_one_at_a_time() {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(tmp.path().join("s.toml"), SMALL_SWEEP).unwrap();
    let a = iwmsim(&["sweep", "s.toml", "--out", "par", "--jobs", "2", "-q"], tmp.path());
    assert!(a.status.success(), "{}", stderr(&a));
    let b = iwmsim(&["sweep", "s.toml", "--out", "ser", "--jobs", "1", "-q"], tmp.path());
    assert!(b.status.success(), "{}", stderr(&b));
    let par = std::fs::read_to_string(tmp.path().join("par/results.csv")).unwrap();
    let ser = std::fs::read_to_string(tmp.path().join("ser/results.csv")).unwrap();
    assert_eq!(par, ser, "bit-identical tables");
    let (h, rows) = read_table(&tmp.path().join("par/results.csv"));
    assert_eq!(rows.len(), 8, "2 speeds × 2 eccentricities × 2 seeds");
    let (v, e, seed, status, dist) = (
        col(&h, "manoeuvre.speed_kmh"),
        col(&h, "motor.eccentricity.static_x"),
        col(&h, "seed"),
        col(&h, "status"),
        col(&h, "braking_distance_m"),
    );
    assert!(rows.iter().all(|r| r[status] == "ok"));
    // The last grid path varies fastest, seeds innermost.
    let order: Vec<(String, String, String)> = rows.iter().map(|r| (r[v].clone(), r[e].clone(), r[seed].clone())).collect();
    assert_eq!(order[0], ("20.0".into(), "0.0".into(), "1".into()));
    assert_eq!(order[1], ("20.0".into(), "0.0".into(), "2".into()));
    assert_eq!(order[2], ("20.0".into(), "0.4".into(), "1".into()));
    assert_eq!(order[7], ("30.0".into(), "0.4".into(), "2".into()));
    let d: Vec<f64> = rows.iter().map(|r| r[dist].parse().unwrap()).collect();
    assert!(d[2] > 1.1 * d[0] && d[6] > 1.1 * d[4], "static eccentricity lengthens the stop: {d:?}");
}

/// Regressions: a sweep folder is locked against a second writer (a stale lock is
/// taken over), and a case that could not be written is not recorded, so a re-run retries it.
#[test]
fn sweep_folders_are_locked_and_io_failures_are_retried() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    std::fs::write(d.join("s.toml"), SMALL_SWEEP.replace("seeds = [1, 2]", "seeds = [1, 2]\ntimeseries = true")).unwrap();
    std::fs::create_dir_all(d.join("res")).unwrap();
    std::fs::write(d.join("res/.iwmsim.lock"), std::process::id().to_string()).unwrap();
    let o = iwmsim(&["sweep", "s.toml", "--out", "res", "-q"], d);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("in use by another iwmsim"), "{}", stderr(&o));
    std::fs::write(d.join("res/.iwmsim.lock"), "4294967").unwrap();
    std::fs::create_dir_all(d.join("res/cases/c0002/timeseries.csv")).unwrap();
    let o = iwmsim(&["sweep", "s.toml", "--out", "res", "-q"], d);
    assert_eq!(o.status.code(), Some(2), "an I/O failure fails the sweep");
    assert!(stderr(&o).contains("1 of 8 cases could not be written"), "{}", stderr(&o));
    assert!(!d.join("res/cases/c0002/summary.json").exists(), "not recorded as a result");
    assert!(d.join("res/cases/c0001/summary.json").exists() && !d.join("res/results.csv").exists());
    assert!(!d.join("res/.iwmsim.lock").exists(), "the lock is released");
    std::fs::remove_dir(d.join("res/cases/c0002/timeseries.csv")).unwrap();
    let o = iwmsim(&["sweep", "s.toml", "--out", "res"], d);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("(1 run, 7 already done)"), "{}", String::from_utf8_lossy(&o.stdout));
}

/// A case without a time series is written by the sweep's writer thread, folder and all: a
/// folder that cannot be created there is still that case's failure, the others land, and a
/// re-run retries it.
#[test]
fn a_record_the_writer_thread_cannot_write_fails_its_case_alone() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    std::fs::write(d.join("s.toml"), SMALL_SWEEP).unwrap();
    std::fs::create_dir_all(d.join("res/cases")).unwrap();
    // A file where the case's folder goes.
    std::fs::write(d.join("res/cases/c0003"), "").unwrap();
    let o = iwmsim(&["sweep", "s.toml", "--out", "res", "-q"], d);
    assert_eq!(o.status.code(), Some(2), "an I/O failure fails the sweep");
    assert!(stderr(&o).contains("1 of 8 cases could not be written") && stderr(&o).contains("c0003"), "{}", stderr(&o));
    for k in [1, 2, 4, 5, 6, 7, 8] {
        assert!(d.join(format!("res/cases/c{k:04}/summary.json")).exists(), "case {k} landed");
    }
    std::fs::remove_file(d.join("res/cases/c0003")).unwrap();
    let o = iwmsim(&["sweep", "s.toml", "--out", "res"], d);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("(1 run, 7 already done)"), "{}", String::from_utf8_lossy(&o.stdout));
}

#[test]
fn an_interrupted_sweep_resumes_and_completes_every_case_once() {
    let tmp = tempfile::tempdir().unwrap();
    let sweep = SMALL_SWEEP.replace("[20.0, 30.0]", "[40.0, 50.0, 60.0]").replace("seeds = [1, 2]", "seeds = [1, 2, 3]");
    std::fs::write(tmp.path().join("s.toml"), &sweep).unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_iwmsim"))
        .args(["sweep", "s.toml", "--out", "res", "--jobs", "1", "-q"])
        .current_dir(tmp.path())
        .spawn()
        .unwrap();
    let first = tmp.path().join("res/cases/c0001/summary.json");
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(60);
    while !first.exists() && std::time::Instant::now() < deadline {
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    child.kill().unwrap();
    let status = child.wait().unwrap();
    let done_before = files_in(&tmp.path().join("res/cases"))
        .iter()
        .filter(|c| tmp.path().join("res/cases").join(c).join("summary.json").exists())
        .count();
    if !status.success() {
        assert!(!tmp.path().join("res/results.csv").exists(), "an interrupted sweep leaves no results table");
        assert!((1..18).contains(&done_before), "{done_before} cases were done when it was stopped");
    }
    // Every record on disk is complete (written under a temporary name and renamed).
    for c in files_in(&tmp.path().join("res/cases")) {
        let record = tmp.path().join("res/cases").join(&c).join("summary.json");
        if let Ok(text) = std::fs::read_to_string(&record) {
            let v: serde_json::Value = serde_json::from_str(&text).unwrap_or_else(|e| panic!("{c}: a half-written record: {e}"));
            assert_eq!(v["status"], "ok", "{c}");
        }
    }
    let o = iwmsim(&["sweep", "s.toml", "--out", "res", "--jobs", "2"], tmp.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains(&format!("({} run, {done_before} already done)", 18 - done_before)), "{out}");
    for c in files_in(&tmp.path().join("res/cases")) {
        assert!(
            files_in(&tmp.path().join("res/cases").join(&c)).iter().all(|f| !f.ends_with(".tmp")),
            "stale temporary files are cleared in {c}"
        );
    }
    let (h, rows) = read_table(&tmp.path().join("res/results.csv"));
    let ids: Vec<&String> = rows.iter().map(|r| &r[0]).collect();
    let expected: Vec<String> = (1..=18).map(|k| format!("c{k:04}")).collect();
    assert_eq!(ids, expected.iter().collect::<Vec<_>>(), "every case exactly once, in order");
    assert!(rows.iter().all(|r| r[col(&h, "status")] == "ok"));
    // The resumed table equals a fresh one.
    let fresh = iwmsim(&["sweep", "s.toml", "--out", "fresh", "-q"], tmp.path());
    assert!(fresh.status.success());
    assert_eq!(
        std::fs::read_to_string(tmp.path().join("res/results.csv")).unwrap(),
        std::fs::read_to_string(tmp.path().join("fresh/results.csv")).unwrap()
    );
}

#[test]
fn a_failing_case_is_recorded_and_does_not_stop_the_others() {
    let tmp = tempfile::tempdir().unwrap();
    let sweep = SMALL_SWEEP.replace("[20.0, 30.0]", "[20.0, 900.0]").replace("seeds = [1, 2]", "seeds = [1]");
    std::fs::write(tmp.path().join("s.toml"), &sweep).unwrap();
    let o = iwmsim(&["sweep", "s.toml", "--out", "res"], tmp.path());
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("2 case(s) failed"), "{}", stderr(&o));
    let (h, rows) = read_table(&tmp.path().join("res/results.csv"));
    let (status, error) = (col(&h, "status"), col(&h, "error"));
    assert_eq!(rows.iter().filter(|r| r[status] == "ok").count(), 2);
    for r in rows.iter().filter(|r| r[status] == "failed") {
        assert!(r[error].contains("manoeuvre.speed_kmh") && r[error].contains("900"), "{}", r[error]);
    }
    let bad = "name = \"x\"\n[grid]\n\"manoeuvre.speed_kmh\" = 40\n";
    std::fs::write(tmp.path().join("b.toml"), bad).unwrap();
    let o = iwmsim(&["sweep", "b.toml", "--out", "b"], tmp.path());
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("grid.\"manoeuvre.speed_kmh\"") && stderr(&o).contains("array"), "{}", stderr(&o));
}

/// A sweep's or an optimisation's `name` makes one folder under `out/`, whatever it holds:
/// `../../x` and an absolute path stay inside (as `run` cleans a scenario's name).
#[test]
fn a_study_name_cannot_lead_out_of_out() {
    let tmp = tempfile::tempdir().unwrap();
    let cwd = tmp.path().join("a/b");
    std::fs::create_dir_all(&cwd).unwrap();
    let sweep = "name = \"../../x\"\npreset = \"default\"\n[set]\n\"manoeuvre.lead_in_s\" = 0.0\n\"manoeuvre.speed_kmh\" = 20.0\n[grid]\n\"seed\" = [1]\n";
    std::fs::write(cwd.join("s.toml"), sweep).unwrap();
    let o = iwmsim(&["sweep", "s.toml", "-q"], &cwd);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!tmp.path().join("a/x").exists() && !tmp.path().join("x").exists(), "the sweep left out/");
    assert!(cwd.join("out/______x/results.csv").exists(), "{:?}", files_in(&cwd.join("out")));
    let absolute = format!("{}/y", tmp.path().display());
    std::fs::write(cwd.join("s.toml"), sweep.replace("../../x", &absolute)).unwrap();
    let o = iwmsim(&["sweep", "s.toml", "-q"], &cwd);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!tmp.path().join("y").exists(), "the sweep wrote to its absolute name");
    let cleaned: String = absolute.chars().map(|c| if c.is_ascii_alphanumeric() || c == '-' || c == '_' { c } else { '_' }).collect();
    assert!(cwd.join("out").join(cleaned).join("results.csv").exists(), "{:?}", files_in(&cwd.join("out")));
}

/// `--jobs` far past the cores is capped, said on stderr, and the sweep finishes.
#[test]
fn a_huge_job_count_is_capped_and_said() {
    let tmp = tempfile::tempdir().unwrap();
    let sweep = "preset = \"default\"\n[set]\n\"manoeuvre.lead_in_s\" = 0.0\n\"manoeuvre.speed_kmh\" = 20.0\n[grid]\n\"seed\" = [1, 2]\n";
    std::fs::write(tmp.path().join("s.toml"), sweep).unwrap();
    let o = iwmsim(&["sweep", "s.toml", "--jobs", "100000", "-q"], tmp.path());
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("warning: --jobs: 100000 workers asked for, capped at"), "{}", stderr(&o));
    assert!(tmp.path().join("out/s/results.csv").exists());
}

/// A merge refuses what would mix results: shards run before and after the base scenario was
/// edited (m_b 332 kg and 900 kg), a shard folder holding another sweep's record of a case, and a
/// record that is not a whole case record (`{"case_key": 5}`); a refused merge leaves no file in
/// its output folder. The same shards on one base merge.
#[test]
fn a_merge_refuses_shards_of_edited_bases_stale_records_and_crafted_ones() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let sweep = SMALL_SWEEP.replace("preset = \"default\"", "scenario = \"base.toml\"").replace("seeds = [1, 2]", "seeds = [1]");
    std::fs::write(d.join("s.toml"), &sweep).unwrap();
    let ok = |args: &[&str]| {
        let o = iwmsim(args, d);
        assert!(o.status.success(), "{args:?}: {}", stderr(&o));
    };
    let refused = |dirs: &[&str], out: &str, want: &str| {
        let mut args = vec!["sweep", "merge"];
        args.extend(dirs);
        args.extend(["--out", out, "-q"]);
        let o = iwmsim(&args, d);
        assert_eq!(o.status.code(), Some(2), "{dirs:?} must be refused");
        assert!(stderr(&o).contains(want), "{dirs:?}: {}", stderr(&o));
        assert!(!d.join(out).join("results.csv").exists() && !d.join(out).join("cases").exists(), "nothing written into {out}");
    };
    std::fs::write(d.join("base.toml"), "[quarter_car]\nm_b = 332.0\n").unwrap();
    ok(&["sweep", "s.toml", "--shard", "1/2", "--out", "a", "-q"]);
    std::fs::write(d.join("base.toml"), "[quarter_car]\nm_b = 900.0\n").unwrap();
    ok(&["sweep", "s.toml", "--shard", "2/2", "--out", "b", "-q"]);
    refused(&["a", "b"], "m1", "different base scenarios");
    // Shard 2 again on the edited base, into a folder that still holds shard 1's cases from the
    // first base: those are another base's records.
    std::fs::write(d.join("base.toml"), "[quarter_car]\nm_b = 332.0\n").unwrap();
    ok(&["sweep", "s.toml", "--shard", "2/2", "--out", "b2", "-q"]);
    for entry in std::fs::read_dir(d.join("a/cases")).unwrap() {
        let e = entry.unwrap();
        let dest = d.join("b2/cases").join(e.file_name());
        std::fs::create_dir_all(&dest).unwrap();
        std::fs::copy(e.path().join("summary.json"), dest.join("summary.json")).unwrap();
    }
    std::fs::write(d.join("base.toml"), "[quarter_car]\nm_b = 900.0\n").unwrap();
    ok(&["sweep", "s.toml", "--shard", "2/2", "--out", "b2", "-q"]);
    ok(&["sweep", "s.toml", "--shard", "1/2", "--out", "a2", "-q"]);
    refused(&["a2", "b2"], "m2", "another base scenario");
    // A crafted record.
    ok(&["sweep", "s.toml", "--shard", "2/2", "--out", "b3", "-q"]);
    let case = std::fs::read_dir(d.join("b3/cases")).unwrap().next().unwrap().unwrap().path();
    std::fs::write(case.join("summary.json"), r#"{"case_key": 5}"#).unwrap();
    refused(&["a2", "b3"], "m3", "is not a case record");
    // The consistent shards merge.
    ok(&["sweep", "s.toml", "--shard", "2/2", "--out", "b4", "-q"]);
    ok(&["sweep", "merge", "a2", "b4", "--out", "m4", "-q"]);
    let (_, rows) = read_table(&d.join("m4/results.csv"));
    assert_eq!(rows.len(), 4);
}

/// A sweep of a full vehicle: its results table has the vehicle's metrics, then every corner's
/// with the corner's suffix, each cell the case's own `summary.json` value (one eccentric front
/// left motor: its UEMF above the others', the car yawing where the healthy one does not).
/// Sweeping `vehicle.kind` is refused by name before anything is written.
#[test]
fn a_vehicle_sweep_has_a_column_per_corner_metric() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = "[set]\n\"vehicle.kind\" = \"full\"\n\"suspension.structure\" = \"dvas\"\n\"manoeuvre.speed_kmh\" = 40.0\n\"manoeuvre.lead_in_s\" = 0.2\n\n[grid]\n\"vehicle.front_left.motor.eccentricity.static_x\" = [0.0, 0.4]\n";
    std::fs::write(tmp.path().join("v.toml"), spec).unwrap();
    let o = iwmsim(&["sweep", "v.toml", "--out", "v", "-q"], tmp.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let (h, rows) = read_table(&tmp.path().join("v/results.csv"));
    assert_eq!(rows.len(), 2);
    let (yaw, fl, fr) = (col(&h, "peak_yaw_rate_rad_s"), col(&h, "uemf_longitudinal_rms_n_fl"), col(&h, "uemf_longitudinal_rms_n_fr"));
    assert!(col(&h, "braking_distance_m") < fl && col(&h, "min_air_gap_m_rr") > fr, "the vehicle's, then corner by corner: {h:?}");
    let number = |r: &Vec<String>, k: usize| r[k].parse::<f64>().unwrap();
    assert!(number(&rows[1], fl) > 2.0 * number(&rows[1], fr), "the eccentric motor pulls: {:?}", rows[1]);
    assert!(number(&rows[1], yaw).abs() > 10.0 * number(&rows[0], yaw).abs().max(1e-9), "and yaws the car");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(tmp.path().join("v/cases/c0002/summary.json")).unwrap()).unwrap();
    for (name, corner) in [("min_air_gap_m", 3), ("uemf_longitudinal_rms_n", 0), ("uemf_vertical_rms_n", 1)] {
        let suffix = ["_fl", "_fr", "_rl", "_rr"][corner];
        let cell = number(&rows[1], col(&h, &format!("{name}{suffix}")));
        assert_eq!(cell, summary["metrics"]["corners"][corner][name].as_f64().unwrap(), "{name}{suffix}");
    }
    std::fs::write(tmp.path().join("k.toml"), "[grid]\n\"vehicle.kind\" = [\"half\", \"full\"]\n").unwrap();
    let o = iwmsim(&["sweep", "k.toml", "--out", "k", "-q"], tmp.path());
    assert!(!o.status.success() && stderr(&o).contains("`vehicle.kind` is swept"), "{}", stderr(&o));
    assert!(!tmp.path().join("k").exists());
}

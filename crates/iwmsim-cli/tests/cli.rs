//! CLI tests: run the real `iwmsim` binary in temporary folders.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn iwmsim(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_iwmsim")).args(args).current_dir(dir).output().expect("runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn scenarios_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios")
}

fn files_in(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> =
        std::fs::read_dir(dir).map(|r| r.map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect()).unwrap_or_default();
    v.sort();
    v
}

#[test]
fn default_run_writes_series_and_summary() {
    let tmp = tempfile::tempdir().unwrap();
    let o = iwmsim(&["run", "--out", "res"], tmp.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("braking") && stdout.contains("distance"), "{stdout}");
    let res = tmp.path().join("res");
    assert_eq!(files_in(&res), ["summary.json", "timeseries.csv"], "no temporary files left");
    let summary: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(res.join("summary.json")).unwrap()).unwrap();
    let m = &summary["metrics"];
    for key in ["braking_distance_m", "braking_duration_s", "mean_deceleration_m_s2", "peak_slip", "sma_rms_m_s2", "rs_rms_m", "td_rms_m"] {
        assert!(m[key].as_f64().is_some_and(f64::is_finite), "metric {key}: {}", m[key]);
    }
    let d = m["braking_distance_m"].as_f64().unwrap();
    assert!((5.0..6.5).contains(&d), "40 km/h on dry asphalt stops in ≈ 5.4 m, got {d}");
    assert_eq!(summary["seed"], 1);
    assert_eq!(summary["iwmsim_version"], env!("CARGO_PKG_VERSION"));
    // The fully resolved scenario: every default filled in, preset coefficients included.
    let sc = &summary["scenario"];
    assert_eq!(sc["road"]["friction"]["c1"], 1.28);
    assert_eq!(sc["brake"]["controller"]["target_slip"], 0.17);
    assert_eq!(sc["quarter_car"]["m_b"], 332.0);
    let csv = std::fs::read_to_string(res.join("timeseries.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header[0], "t [s]");
    assert!(header.contains(&"v [m/s]") && header.contains(&"sma [m/s^2]") && header.contains(&"z_sa [m]"));
    // Regression: a reader inferring column types from the first rows (polars) took the lead-in's
    // zeros for integers. Every cell now carries a point or an exponent.
    let text_rows: Vec<&str> = lines.clone().collect();
    for cell in text_rows.iter().flat_map(|l| l.split(',')) {
        assert!(cell.contains('.') || cell.contains('e') || cell == "NaN" || cell.ends_with("inf"), "cell `{cell}` reads as an integer");
    }
    let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|x| x.parse().unwrap()).collect()).collect();
    assert!(rows.iter().all(|r| r.len() == header.len()));
    assert!(rows.len() > 2500, "2 s lead-in + ≈ 1 s braking at 1 kHz");
    assert!(rows[0][0] < 0.0, "the lead-in rows come first, at negative times");
    let o = iwmsim(&["run", "--out", "res", "--no-lead-in", "-q"], tmp.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = std::fs::read_to_string(res.join("timeseries.csv")).unwrap();
    assert!(csv.lines().skip(1).all(|l| !l.starts_with('-')), "--no-lead-in leaves out the negative times");
    let v = header.iter().position(|h| *h == "v [m/s]").unwrap();
    assert!(rows.last().unwrap()[v] < 0.1, "the last row is the stop");
}

/// The summary carries the git commit of the build, when built from a checkout (as this test
/// is), so a result names the code that made it.
#[test]
fn summary_names_the_commit_it_was_built_from() {
    let tmp = tempfile::tempdir().unwrap();
    assert!(iwmsim(&["run", "--out", "r", "-q", "--no-timeseries"], tmp.path()).status.success());
    let summary: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(tmp.path().join("r/summary.json")).unwrap()).unwrap();
    let head = Command::new("git").args(["rev-parse", "HEAD"]).current_dir(env!("CARGO_MANIFEST_DIR")).output().unwrap();
    if head.status.success() {
        assert_eq!(summary["git_commit"].as_str().unwrap(), String::from_utf8_lossy(&head.stdout).trim());
    } else {
        assert!(summary["git_commit"].is_null());
    }
}

#[test]
fn summary_reproduces_the_run() {
    // The resolved scenario written in summary.json, fed back as a scenario, gives the same metrics.
    let tmp = tempfile::tempdir().unwrap();
    let o = iwmsim(&["run", "--out", "a", "--no-timeseries", "--set", "manoeuvre.speed_kmh=55", "--set", "seed=9"], tmp.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let summary: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(tmp.path().join("a/summary.json")).unwrap()).unwrap();
    let scenario: iwmsim_core::Scenario = serde_json::from_value(summary["scenario"].clone()).unwrap();
    let text = toml::to_string(&scenario).unwrap();
    std::fs::write(tmp.path().join("again.toml"), text).unwrap();
    let o = iwmsim(&["run", "again.toml", "--out", "b", "--no-timeseries"], tmp.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let again: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(tmp.path().join("b/summary.json")).unwrap()).unwrap();
    assert_eq!(summary["metrics"], again["metrics"]);
    assert_eq!(summary["scenario"]["manoeuvre"]["speed_kmh"], 55.0);
}

#[test]
fn every_shipped_scenario_checks_and_runs() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = scenarios_dir();
    let files = files_in(&dir);
    assert!(files.len() >= 5, "{files:?}");
    for f in files {
        let path = dir.join(&f);
        let p = path.to_str().unwrap();
        let o = iwmsim(&["check", p], tmp.path());
        assert!(o.status.success(), "check {f}: {}", stderr(&o));
        let o = iwmsim(&["run", p, "--out", &f, "--quiet"], tmp.path());
        assert!(o.status.success(), "run {f}: {}", stderr(&o));
        let summary: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(tmp.path().join(&f).join("summary.json")).unwrap()).unwrap();
        let stop = summary["stop_reason"].as_str().unwrap();
        assert!(stop == "stopped" || stop == "window_complete", "{f}: {stop}");
    }
}

#[test]
fn embedded_presets_are_the_shipped_files_and_default_is_the_builtin() {
    let text = std::fs::read_to_string(scenarios_dir().join("default.toml")).unwrap();
    let parsed: iwmsim_core::Scenario = toml::from_str(&text).unwrap();
    assert_eq!(parsed, iwmsim_core::Scenario::default(), "scenarios/default.toml must equal Scenario::default()");
    let tmp = tempfile::tempdir().unwrap();
    let o = iwmsim(&["presets"], tmp.path());
    let out = String::from_utf8_lossy(&o.stdout);
    for name in files_in(&scenarios_dir()) {
        assert!(out.contains(name.trim_end_matches(".toml")), "preset {name} listed");
    }
    assert!(out.contains("dry_cobblestone") && out.contains("0.3995"), "E1-corrected peak slip listed: {out}");
    let o = iwmsim(&["run", "--preset", "fig7-cobblestone-40kmh", "--out", "p", "--quiet", "--no-timeseries"], tmp.path());
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn params_lists_every_scalar_with_its_default() {
    let tmp = tempfile::tempdir().unwrap();
    let o = iwmsim(&["params"], tmp.path());
    assert!(o.status.success());
    let out = String::from_utf8_lossy(&o.stdout);
    // Every scalar leaf of the resolved default scenario has a table entry, and vice versa.
    let value = toml::Value::try_from(iwmsim_core::Scenario::default().resolve().unwrap()).unwrap();
    let mut leaves = Vec::new();
    fn walk(v: &toml::Value, prefix: String, out: &mut Vec<String>) {
        match v {
            toml::Value::Table(t) => {
                t.iter().for_each(|(k, v)| walk(v, if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") }, out))
            }
            _ => out.push(prefix),
        }
    }
    walk(&value, String::new(), &mut leaves);
    let table: Vec<&str> = iwmsim_core::PARAMS.iter().map(|p| p.path).collect();
    for leaf in &leaves {
        assert!(table.contains(&leaf.as_str()), "parameter {leaf} has no metadata entry");
    }
    for p in iwmsim_core::PARAMS {
        assert!(out.contains(p.path), "{} listed", p.path);
    }
    let line = out.lines().find(|l| l.starts_with("quarter_car.m_b ")).unwrap();
    assert!(line.contains("332") && line.contains("kg") && line.contains("paper Table 2"), "{line}");
}

fn bad(scenario: &str, expect: &[&str]) {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(tmp.path().join("bad.toml"), scenario).unwrap();
    for cmd in [&["check", "bad.toml"][..], &["run", "bad.toml", "--out", "res"][..]] {
        let o = iwmsim(cmd, tmp.path());
        assert_eq!(o.status.code(), Some(2), "{cmd:?} on {scenario}");
        let e = stderr(&o);
        for x in expect {
            assert!(e.contains(x), "{cmd:?}: `{x}` missing from: {e}");
        }
    }
    assert!(!tmp.path().join("res").exists(), "nothing written for a bad scenario");
}

#[test]
fn bad_scenarios_give_named_errors_and_write_nothing() {
    bad("[quarter_car]\nm_b = -332.0\n", &["quarter_car.m_b", "-332", "[1, 100000]"]);
    bad("[road.profile]\nkind = \"iso8608\"\nclass = \"Z\"\n", &["`road.profile.class`", "expected one of A, B, C", "got \"Z\""]);
    bad("[quarter_car]\nm_bb = 332.0\n", &["`quarter_car.m_bb` is not a parameter", "did you mean `m_b`?"]);
    bad("[quarter_car]\nk_s = nan\n", &["quarter_car.k_s", "NaN"]);
    bad("[manoeuvre]\nkind = \"emergency_braking\"\nspeed_kmh = 0.0\n", &["manoeuvre.speed_kmh", "[1, 300]"]);
    bad("[road]\nsurface = \"dry_asphalt2\"\n", &["road.surface", "dry_asphalt"]);
    bad("[road.profile]\nkind = \"iso8609\"\n", &["`road.profile.kind`", "did you mean `iso8608`?"]);
    // Regression: a key beside a kind that has no fields was accepted silently.
    bad(
        "[road.profile]\nkind = \"flat\"\nclass = \"C\"\n",
        &["`road.profile.class` is a key of road.profile.kind = \"iso8608\", not of \"flat\""],
    );
    // Regression: a type error inside a tagged table did not name the field.
    bad(
        "[manoeuvre]\nkind = \"emergency_braking\"\nspeed_kmh = \"fast\"\n",
        &["`manoeuvre.speed_kmh`", "[1, 300] km/h", "the text \"fast\""],
    );
    // Regression: a range error gave no unit.
    bad("[motor.eccentricity]\nstatic_x = 40.0\n", &["motor.eccentricity.static_x", "fraction of the air gap", "[-0.95, 0.95]"]);
    bad("[manoeuvre]\nkind = \"cruise\"\nspeed_kmh = 40.0\n", &["duration_s", "distance_m"]);
}

/// Regressions: switching a kind through `--set` on the default scenario works and
/// takes that kind's defaults; a key of a kind the section does not have is refused, named as the
/// override was written; a `[manoeuvre]` table without `kind` takes the default kind.
#[test]
fn kinds_switch_through_set_and_default_when_absent() {
    let tmp = tempfile::tempdir().unwrap();
    for (set, check) in [("road.profile.kind=bump", "bump"), ("brake.controller.kind=constant", "constant")] {
        let o = iwmsim(&["run", "--set", set, "--out", check, "--no-timeseries", "--quiet"], tmp.path());
        assert!(o.status.success(), "{set}: {}", stderr(&o));
        let text = std::fs::read_to_string(tmp.path().join(check).join("summary.json")).unwrap();
        assert!(text.contains(&format!("\"kind\": \"{check}\"")), "{set}");
    }
    let o = iwmsim(&["run", "--set", "brake.controller.kind=none", "--set", "brake.controller.kpp=5", "--out", "n"], tmp.path());
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(e.contains("--set `brake.controller.kpp=5`") && e.contains("unknown parameter"), "{e}");
    assert!(!e.contains("embedded default") && !e.contains("internally tagged"), "{e}");
    std::fs::write(tmp.path().join("m.toml"), "[manoeuvre]\nspeed_kmh = 30.0\n").unwrap();
    let o = iwmsim(&["check", "m.toml"], tmp.path());
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn bad_set_and_missing_file_are_errors() {
    let tmp = tempfile::tempdir().unwrap();
    let o = iwmsim(&["run", "--set", "quarter_car.m_b=abc", "--out", "r"], tmp.path());
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("m_b") || stderr(&o).contains("invalid type"), "{}", stderr(&o));
    let o = iwmsim(&["run", "nope.toml"], tmp.path());
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("nope.toml"));
    let o = iwmsim(&["run", "--preset", "defualt"], tmp.path());
    assert!(stderr(&o).contains("did you mean `default`?"), "{}", stderr(&o));
}

#[test]
fn an_unfinished_stop_warns_and_has_no_braking_metrics() {
    let tmp = tempfile::tempdir().unwrap();
    let o = iwmsim(&["run", "--out", "r", "--no-timeseries", "--set", "road.surface=ice", "--set", "simulation.t_max=2"], tmp.path());
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("simulation.t_max"), "{}", stderr(&o));
    let summary: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(tmp.path().join("r/summary.json")).unwrap()).unwrap();
    assert_eq!(summary["stop_reason"], "time_limit");
    assert!(summary["metrics"]["braking_distance_m"].is_null());
}

/// Regression: a car that accelerates while braking is named as such, in the summary
/// and on the console, with the energy the F_ul path injects, and is not told to raise t_max.
#[test]
fn a_car_accelerating_under_braking_is_flagged() {
    let tmp = tempfile::tempdir().unwrap();
    let o = iwmsim(
        &["run", "--out", "r", "--no-timeseries", "--set", "motor.eccentricity.static_x=0.9", "--set", "simulation.t_max=3"],
        tmp.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(e.contains("accelerated under braking") && e.contains("injected"), "{e}");
    assert!(!e.contains("Raise simulation.t_max"), "{e}");
    let summary: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(tmp.path().join("r/summary.json")).unwrap()).unwrap();
    assert_eq!(summary["warnings"][0]["code"], "accelerated_under_braking");
    assert!(summary["energy_balance"]["uemf_longitudinal_work_j"].as_f64().unwrap() > 0.0);
}

/// Overrides that make a run diverge mid-run: a step far too large for a stiff bearing.
const DIVERGING: [&str; 6] = ["--set", "suspension.traditional.k_sa=1e10", "--set", "simulation.dt=1e-3", "--set", "motor.enabled=false"];

#[test]
fn a_failed_run_keeps_the_previous_results() {
    let tmp = tempfile::tempdir().unwrap();
    let o = iwmsim(&["run", "--out", "res", "--quiet"], tmp.path());
    assert!(o.status.success());
    let before = std::fs::read(tmp.path().join("res/summary.json")).unwrap();
    // A step far too large for a stiff bearing diverges mid-run.
    let o = iwmsim(&[&["run", "--out", "res", "--force"][..], &DIVERGING[..]].concat(), tmp.path());
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("diverged"), "{}", stderr(&o));
    assert_eq!(std::fs::read(tmp.path().join("res/summary.json")).unwrap(), before, "old summary intact");
    assert_eq!(files_in(&tmp.path().join("res")), ["summary.json", "timeseries.csv"], "no partial files");
}

/// Regressions (data safety): a failed commit leaves no temporary file; a run that
/// cannot write its summary replaces no file; a run without a time series removes the old one;
/// a killed run's temporary files are cleared by the next run; a failed run leaves no folder.
#[test]
fn a_failed_run_commits_no_file_and_leaves_nothing_behind() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    std::fs::create_dir_all(d.join("A/timeseries.csv")).unwrap();
    let o = iwmsim(&["run", "--out", "A", "-q"], d);
    assert_eq!(o.status.code(), Some(2), "a folder where timeseries.csv goes");
    assert_eq!(files_in(&d.join("A")), ["timeseries.csv"], "no temporary file and no summary");

    let o = iwmsim(&["run", "--out", "B", "-q"], d);
    assert!(o.status.success());
    let series = std::fs::read(d.join("B/timeseries.csv")).unwrap();
    std::fs::remove_file(d.join("B/summary.json")).unwrap();
    std::fs::create_dir(d.join("B/summary.json")).unwrap();
    let o = iwmsim(&["run", "--out", "B", "-q", "--set", "manoeuvre.speed_kmh=30"], d);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(std::fs::read(d.join("B/timeseries.csv")).unwrap(), series, "timeseries.csv not replaced");
    assert_eq!(files_in(&d.join("B")), ["summary.json", "timeseries.csv"]);

    let o = iwmsim(&["run", "--out", "C", "-q"], d);
    assert!(o.status.success());
    // A killed run's temporary file (a process id above the kernel's limit: not running).
    std::fs::write(d.join("C/.timeseries.csv.4294967.tmp"), "half").unwrap();
    let o = iwmsim(&["run", "--out", "C", "-q", "--no-timeseries"], d);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(files_in(&d.join("C")), ["summary.json"], "the old series and the stale temporary file are gone");

    let o = iwmsim(&[&["run", "--out", "D", "-q"][..], &DIVERGING[..]].concat(), d);
    assert_eq!(o.status.code(), Some(2));
    assert!(!d.join("D").exists(), "a failed run leaves no folder it created");
}

/// Regression: runs no longer overwrite each other silently. A varied run goes to its
/// own folder; replacing a different scenario's results needs --force.
#[test]
fn runs_do_not_overwrite_each_other() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    assert!(iwmsim(&["run", "-q", "--no-timeseries"], d).status.success());
    let baseline = std::fs::read(d.join("out/default/summary.json")).unwrap();
    let o = iwmsim(&["run", "--no-timeseries", "--set", "manoeuvre.speed_kmh=60"], d);
    assert!(o.status.success());
    let printed = String::from_utf8_lossy(&o.stdout).to_string();
    let varied: Vec<String> = files_in(&d.join("out")).into_iter().filter(|f| f.starts_with("default-")).collect();
    assert_eq!(varied.len(), 1, "{varied:?}");
    assert!(printed.contains(&varied[0]), "the summary says where the results went: {printed}");
    assert_eq!(std::fs::read(d.join("out/default/summary.json")).unwrap(), baseline, "baseline intact");
    let o = iwmsim(&["run", "--out", "out/default", "--no-timeseries", "--set", "manoeuvre.speed_kmh=60"], d);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("different scenario") && stderr(&o).contains("--force"), "{}", stderr(&o));
    assert_eq!(std::fs::read(d.join("out/default/summary.json")).unwrap(), baseline);
    let o = iwmsim(&["run", "--out", "out/default", "--no-timeseries", "--force", "-q", "--set", "manoeuvre.speed_kmh=60"], d);
    assert!(o.status.success());
    assert_ne!(std::fs::read(d.join("out/default/summary.json")).unwrap(), baseline);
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

/// Reads a CSV written by iwmsim whose cells are all numbers: header with units, then rows.
fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let (header, rows) = read_table(path);
    let rows = rows
        .iter()
        .map(|r| r.iter().map(|v| v.parse::<f64>().unwrap_or_else(|_| panic!("{}: `{v}` is not a number", path.display()))).collect())
        .collect();
    (header, rows)
}

/// A figure file is a real, non-empty image: an SVG document at its physical size, a PNG at
/// 300 dpi of a one-column (3.5 in) or full-width (7.16 in) figure that decodes, or a PDF.
fn assert_figure(path: &Path) {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    match path.extension().and_then(|e| e.to_str()) {
        Some("svg") => {
            let text = String::from_utf8(bytes).unwrap();
            assert!(text.contains("<svg") && text.trim_end().ends_with("</svg>"), "{}", path.display());
            assert!(text.contains("<polyline") || text.contains("<rect"), "{}: something drawn", path.display());
            assert!(text.contains(r#"width="3.5in""#) || text.contains(r#"width="7.16in""#), "{}: a journal size", path.display());
        }
        Some("pdf") => assert!(bytes.starts_with(b"%PDF-") && bytes.len() > 1000, "{}", path.display()),
        Some("png") => {
            let img = image::load_from_memory(&bytes).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            assert!([1050, 2148].contains(&img.width()) && img.height() >= 600, "{}: {}×{}", path.display(), img.width(), img.height());
            let rgb = img.to_rgb8();
            let dark = rgb.pixels().filter(|p| p.0.iter().all(|&c| c < 100)).count();
            assert!(dark > 2000, "{}: text and axes drawn ({dark} dark pixels)", path.display());
        }
        other => panic!("unexpected figure type {other:?}"),
    }
}

#[test]
fn srm_map_writes_fig3_and_fig5_tables_and_figures() {
    let tmp = tempfile::tempdir().unwrap();
    let o = iwmsim(&["srm-map", "--out", "map", "--speed-kmh", "10"], tmp.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("strongest       theta_on 28 deg, theta_off 60 deg"), "the paper's 28°/60° choice at 10 km/h: {stdout}");
    let dir = tmp.path().join("map");
    let files = files_in(&dir);
    for stem in ["fig3a_flux_linkage", "fig3b_inductance", "fig3c_static_torque", "fig5a_mean_braking_torque", "fig5b_braking_torque_std"] {
        for ext in ["svg", "png", "pdf"] {
            let f = format!("{stem}.{ext}");
            assert!(files.contains(&f), "{f} in {files:?}");
            assert_figure(&dir.join(f));
        }
    }
    assert!(files.iter().all(|f| !f.contains(".tmp")), "{files:?}");
    // Fig. 3a: ψ(0 A) = 0, unaligned linear at L_u = 5 mH, aligned 0.478 Wb at 23 A.
    let (h, rows) = read_csv(&dir.join("fig3a_flux_linkage.csv"));
    assert_eq!(h, ["i [A]", "psi_unaligned [Wb]", "psi_midway [Wb]", "psi_aligned [Wb]"]);
    let at23 = rows.iter().find(|r| r[0] == 23.0).unwrap();
    assert!((at23[1] - 0.115).abs() < 1e-9 && (at23[3] - 0.478).abs() < 0.005, "{at23:?}");
    // Fig. 3c: torque positive before aligned, negative after.
    let (_, rows) = read_csv(&dir.join("fig3c_static_torque.csv"));
    assert!(rows.iter().filter(|r| r[0] > 1.0 && r[0] < 29.0).all(|r| r[1..].iter().all(|t| *t > 0.0)));
    assert!(rows.iter().filter(|r| r[0] > 31.0 && r[0] < 59.0).all(|r| r[1..].iter().all(|t| *t < 0.0)));
    // Fig. 5: the whole 13 × 9 grid, every cell braking.
    let (h, rows) = read_csv(&dir.join("fig5_theta_on_off_map.csv"));
    assert_eq!(h[2], "T_b_mean [N*m]");
    assert_eq!(rows.len(), 13 * 9);
    assert!(rows.iter().all(|r| r[2] < 0.0 && r[3] > 0.0));
}

#[test]
fn run_summary_reports_the_motor() {
    let tmp = tempfile::tempdir().unwrap();
    let o = iwmsim(&["run", "--out", "r", "--set", "motor.eccentricity.static_x=0.4"], tmp.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("UEMF") && stdout.contains("recovered"), "{stdout}");
    assert!(stdout.contains("bearing         dynamic vertical force RMS"), "the bearing load: {stdout}");
    let summary: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(tmp.path().join("r/summary.json")).unwrap()).unwrap();
    let m = &summary["metrics"];
    for key in [
        "uemf_vertical_rms_n",
        "uemf_longitudinal_mean_n",
        "uemf_longitudinal_peak_n",
        "motor_braking_energy_j",
        "recovered_energy_j",
        "copper_loss_j",
    ] {
        assert!(m[key].as_f64().is_some_and(|v| v > 0.0), "{key}: {}", m[key]);
    }
    assert_eq!(summary["model"]["eccentricity_case"], "mixed");
    assert_eq!(summary["model"]["longitudinal_uemf_mode"], "paper");
    assert!(summary["model"]["uemf_stability_ratio"].as_f64().is_some_and(|r| r > 0.0 && r < 1.0));
    // The time series carries the phase currents and voltages, F_uv and F_ul.
    let (h, rows) = read_csv(&tmp.path().join("r/timeseries.csv"));
    for col in ["i_1 [A]", "u_4 [V]", "f_uv [N]", "f_ul [N]", "motor_torque [N*m]", "p_electrical [W]"] {
        assert!(h.iter().any(|c| c == col), "{col}");
    }
    let i1 = h.iter().position(|c| c == "i_1 [A]").unwrap();
    assert!(rows.iter().map(|r| r[i1]).fold(0.0, f64::max) > 22.0, "phase 1 reaches the chopping band");
}

#[test]
fn an_unstable_motor_is_refused_unless_allowed() {
    let tmp = tempfile::tempdir().unwrap();
    let sets = ["--set", "motor.srm.uemf_scale=1.3", "--set", "motor.control.current_limit=30"];
    let o = iwmsim(&[&["run", "--out", "u"][..], &sets[..]].concat(), tmp.path());
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("motor.allow_unstable") && stderr(&o).contains("suspension.traditional.k_sa"), "{}", stderr(&o));
    assert!(!tmp.path().join("u").exists());
}

/// Splits one CSV line, honouring double-quoted cells (RFC 4180).
fn split_csv(line: &str) -> Vec<String> {
    let mut cells = vec![String::new()];
    let mut quoted = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '"' if quoted && chars.peek() == Some(&'"') => {
                cells.last_mut().unwrap().push('"');
                chars.next();
            }
            '"' => quoted = !quoted,
            ',' if !quoted => cells.push(String::new()),
            c => cells.last_mut().unwrap().push(c),
        }
    }
    cells
}

/// Reads a CSV with text columns: header and rows of cells.
fn read_table(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut lines = text.lines();
    let header: Vec<String> = split_csv(lines.next().unwrap());
    let rows: Vec<Vec<String>> = lines.map(split_csv).collect();
    for r in &rows {
        assert_eq!(r.len(), header.len(), "{}: ragged row {r:?}", path.display());
    }
    (header, rows)
}

fn col(header: &[String], name: &str) -> usize {
    header.iter().position(|h| h == name).unwrap_or_else(|| panic!("column `{name}` in {header:?}"))
}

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

#[test]
fn paper_quick_writes_every_table_and_figure_with_the_papers_trends() {
    let tmp = tempfile::tempdir().unwrap();
    let o = iwmsim(&["paper", "--quick", "--extended", "--format", "parquet", "--out", "p"], tmp.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let p = tmp.path().join("p");
    // Every table also as Parquet, holding the CSV's values.
    for entry in std::fs::read_dir(p.join("tables")).unwrap() {
        let csv = entry.unwrap().path();
        if csv.extension().is_some_and(|e| e == "csv") {
            let want = iwmsim::table::Table::from_csv(&std::fs::read_to_string(&csv).unwrap()).unwrap();
            let got = iwmsim::table::read_parquet(std::fs::read(csv.with_extension("parquet")).unwrap()).unwrap();
            assert_eq!(got, want, "{}", csv.display());
        }
    }
    let figures = [
        "fig3a_flux_linkage",
        "fig3b_inductance",
        "fig3c_static_torque",
        "fig5a_mean_braking_torque",
        "fig5b_braking_torque_std",
        "fig7a_braking_torque",
        "fig7b_slip_tracking",
        "fig8_braking_distance",
        "fig9_braking_duration",
        "fig10a_longitudinal_static",
        "fig10b_longitudinal_dynamic",
        "fig10c_vertical_dynamic",
        "fig11_sma",
        "stability_floquet",
        "cruise_ride",
        "cruise_uemf_bearing",
        "cruise_energy",
        "cruise_uemf_spectrum",
    ];
    let index = std::fs::read_to_string(p.join("index.md")).unwrap();
    let html = std::fs::read_to_string(p.join("index.html")).unwrap();
    assert!(html.contains("<table>") && html.contains(r#"href="tables/fig8_9_braking.csv""#), "tables and links to the data");
    for f in figures {
        for ext in ["svg", "png", "pdf"] {
            assert_figure(&p.join("figures").join(format!("{f}.{ext}")));
        }
        assert!(index.contains(&format!("figures/{f}.png")), "{f} on the index page");
        assert!(html.contains(&format!(r#"<img src="figures/{f}.png""#)), "{f} on the HTML report");
    }
    for t in ["table3_traditional_dry_asphalt", "table4_traditional_dry_cobblestone", "table5_dvas_iso_c", "fig8_9_braking"] {
        assert!(p.join("tables").join(format!("{t}.md")).exists());
        let (_, rows) = read_table(&p.join("tables").join(format!("{t}.csv")));
        assert!(!rows.is_empty(), "{t}");
    }
    assert!(index.contains("| 20 |") && index.contains("±"), "tables inline");
    // Trends (paper Figs. 8–9, Tables 3 and 5) from the tables, 20 and 40 km/h.
    let (h, rows) = read_table(&p.join("tables/fig8_9_braking.csv"));
    let get = |surface: &str, ecc: &str, v: &str, c: &str| -> f64 {
        rows.iter().find(|r| r[0] == surface && r[1] == ecc && r[2] == v).map(|r| r[col(&h, c)].parse().unwrap()).unwrap()
    };
    for surface in ["dry_asphalt", "dry_cobblestone"] {
        let (t20, t40) = (get(surface, "eps_x = 0", "20", "t_bra mean [s]"), get(surface, "eps_x = 0", "40", "t_bra mean [s]"));
        let (s20, s40) = (get(surface, "eps_x = 0", "20", "S_bra mean [m]"), get(surface, "eps_x = 0", "40", "S_bra mean [m]"));
        assert!((t40 / t20 - 2.0).abs() < 0.15, "{surface}: t_bra ∝ v0: {t20} {t40}");
        assert!((s40 / s20 - 4.0).abs() < 0.4, "{surface}: S_bra ≈ ∝ v0²: {s20} {s40}");
        for v in ["20", "40"] {
            assert!(get(surface, "eps_x = 0.4", v, "dS [-]") > 0.1, "{surface} {v}: static eccentricity lengthens the stop");
            assert!(get(surface, "eps_x(D)", v, "dS [-]").abs() < 0.01, "{surface} {v}: ε_x(D) barely changes it");
        }
    }
    let (h3, r3) = read_table(&p.join("tables/table3_traditional_dry_asphalt.csv"));
    let t3 = |part: &str, v: &str, c: &str| -> f64 {
        r3.iter().find(|r| r[0] == part && r[2] == v).map(|r| r[col(&h3, c)].parse().unwrap()).unwrap()
    };
    for v in ["20", "40"] {
        for m in ["SMA mean [m/s^2]", "TD mean [mm]", "RS mean [mm]"] {
            assert!(t3("d", v, m) > 2.0 * t3("a", v, m), "ISO-C above ISO-A: {m} at {v}");
        }
    }
    // The driven cruise (--extended). With F_ul internal, Eq. (15)–(16) decouple: ε_x moves
    // F_ul alone, so the three eccentricity cases ride and draw energy identically.
    let (hc, rc) = read_table(&p.join("tables/cruise_driven.csv"));
    let cell = |s: &str, e: &str, v: &str, c: &str| -> String {
        rc.iter().find(|r| r[0] == s && r[1] == e && r[2] == v).map(|r| r[col(&hc, c)].clone()).unwrap()
    };
    let num = |s: &str, e: &str, v: &str, c: &str| -> f64 { cell(s, e, v, c).parse().unwrap() };
    for s in ["traditional", "DVAS"] {
        for v in ["20", "40"] {
            for c in ["SMA mean [m/s^2]", "TD mean [mm]", "F_uv RMS mean [N]", "bearing RMS mean [N]", "energy mean [Wh/km]"] {
                for e in ["eps_x(D)", "eps_x = 0.4"] {
                    assert_eq!(cell(s, e, v, c), cell(s, "eps_x = 0", v, c), "{s} {v} {c}: {e} rides as ε_x = 0");
                }
            }
            assert_eq!(num(s, "eps_x = 0", v, "F_ul RMS mean [N]"), 0.0, "no F_ul without ε_x");
            assert!(num(s, "eps_x = 0.4", v, "F_ul RMS mean [N]") > 500.0, "{s} {v}: static ε_x pulls");
            let e = num(s, "eps_x = 0", v, "energy mean [Wh/km]");
            assert!(e > 5.0 && e < 60.0, "{s} {v}: {e} Wh/km for a quarter car");
            let eta = num(s, "eps_x = 0", v, "efficiency mean [-]");
            assert!(eta > 0.5 && eta < 1.0, "{s} {v}: efficiency {eta}");
        }
    }
    for v in ["20", "40"] {
        for c in ["SMA mean [m/s^2]", "F_uv RMS mean [N]", "bearing RMS mean [N]"] {
            assert!(num("DVAS", "eps_x = 0", v, c) < num("traditional", "eps_x = 0", v, c), "the DVAS lowers {c} at {v}");
        }
    }
    let (hs, rs) = read_table(&p.join("tables/cruise_uemf_spectrum.csv"));
    assert!(rs.len() > 100 && rs.iter().all(|r| r[col(&hs, "psd [N^2/Hz]")].parse::<f64>().unwrap() >= 0.0));
    assert!(index.contains("the motor driving at cruise"), "the cruise section on the index page");

    let (h5, r5) = read_table(&p.join("tables/table5_dvas_iso_c.csv"));
    let t5 = |part: &str, v: &str, c: &str| -> f64 {
        r5.iter().find(|r| r[0] == part && r[2] == v).map(|r| r[col(&h5, c)].parse().unwrap()).unwrap()
    };
    for v in ["20", "40"] {
        assert!(t5("a", v, "SMA mean [m/s^2]") < t5("3d", v, "SMA mean [m/s^2]"), "DVAS lowers SMA at {v}");
        assert!(t5("a", v, "TD mean [mm]") < t5("3d", v, "TD mean [mm]"), "DVAS lowers TD at {v}");
        assert!(
            (t5("a", v, "S_bra mean [m]") / t5("3d", v, "S_bra mean [m]") - 1.0).abs() < 0.03,
            "the DVAS leaves the stop practically unchanged"
        );
    }
}

/// Regressions: `--quick` no longer overrides `--seeds`; one seed prints no "± 0";
/// every ensemble run is in one results.csv; `--set` reaches every run and is recorded; the
/// calibrations are stated on the index page.
#[test]
fn paper_reports_its_runs_and_choices_honestly() {
    let tmp = tempfile::tempdir().unwrap();
    let o = iwmsim(&["paper", "--quick", "--seeds", "1", "--set", "motor.srm.uemf_scale=1.0", "--out", "p"], tmp.path());
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("20 runs (1 seeds)"), "{}", String::from_utf8_lossy(&o.stdout));
    let index = std::fs::read_to_string(tmp.path().join("p/index.md")).unwrap();
    assert!(!index.contains(" ± "), "no spread from one seed");
    assert!(index.contains("Model choices and calibrations") && index.contains("k_u = motor.srm.uemf_scale = 1 "), "calibrations stated");
    assert!(index.contains("`motor.srm.uemf_scale=1.0`"), "the override is recorded");
    let (h, rows) = read_table(&tmp.path().join("p/runs/results.csv"));
    assert_eq!(rows.len(), 20);
    assert!(h.contains(&"road.surface".to_string()) && h.contains(&"eccentricity".to_string()), "{h:?}");
    let o = iwmsim(&["paper", "--set", "quarter_car.m_bb=1", "--out", "q"], tmp.path());
    assert_eq!(o.status.code(), Some(2), "a bad override is refused before the study starts");
}

#[test]
fn stability_maps_the_resonance_bands() {
    let tmp = tempfile::tempdir().unwrap();
    // The paper's undamped bearing and Eq. (14) strength: unstable bands inside 20–80 km/h.
    let o = iwmsim(
        &["stability", "--set", "suspension.traditional.c_sa=0", "--set", "motor.srm.uemf_scale=1", "--out", "s", "--step-kmh", "1"],
        tmp.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("unstable band   59-65 km/h"), "{out}");
    let (h, rows) = read_csv(&tmp.path().join("s/stability.csv"));
    assert_eq!(rows.len(), 61);
    let g = col(&h, "growth_rate [1/s]");
    assert!(rows.iter().any(|r| r[g] > 10.0) && rows.iter().any(|r| r[g] < 0.0));
    assert_figure(&tmp.path().join("s/stability.svg"));
    assert_figure(&tmp.path().join("s/stability.png"));
    assert_figure(&tmp.path().join("s/stability.pdf"));
    // The DVAS with the defaults has none.
    let o = iwmsim(&["stability", "--set", "suspension.structure=dvas", "--out", "d"], tmp.path());
    assert!(String::from_utf8_lossy(&o.stdout).contains("unstable bands  none"), "{}", String::from_utf8_lossy(&o.stdout));
    let o = iwmsim(&["stability", "--from-kmh", "50", "--to-kmh", "40", "--out", "x"], tmp.path());
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--from-kmh 50 --to-kmh 40"), "{}", stderr(&o));
}

/// `srm-map` and `stability` work for every machine preset: Fig. 3 spans the machine's pole pitch
/// (aligned at 180°/N_r), the Fig. 5 grid is the paper's in electrical angle (its strongest cell
/// the paper's 28°/60° scaled), and the principal band moves with m·N_r: the 10/8 machine
/// (m·N_r = 40) has it near 39 km/h where the 8/6 (24) has none, with the bearing undamped.
#[test]
fn srm_map_and_stability_work_for_every_machine_preset() {
    let tmp = tempfile::tempdir().unwrap();
    for (preset, pitch) in [("srm-6-4", 90.0), ("srm-10-8", 45.0), ("srm-12-8", 45.0)] {
        let o = iwmsim(&["srm-map", "--preset", preset, "--out", preset, "--speed-kmh", "10"], tmp.path());
        assert!(o.status.success(), "{preset}: {}", stderr(&o));
        let stdout = String::from_utf8_lossy(&o.stdout);
        let (on, off) = (28.0 * pitch / 60.0, pitch);
        assert!(stdout.contains(&format!("strongest       theta_on {on} deg, theta_off {off} deg")), "{preset}: {stdout}");
        let (_, rows) = read_csv(&tmp.path().join(preset).join("fig3c_static_torque.csv"));
        assert_eq!(rows.last().unwrap()[0], pitch, "{preset}: the angle axis spans the pitch");
        let half = pitch / 2.0;
        assert!(
            rows.iter().filter(|r| r[0] > 0.02 * pitch && r[0] < half - 0.02 * pitch).all(|r| r[1..].iter().all(|t| *t > 0.0)),
            "{preset}"
        );
        assert!(
            rows.iter().filter(|r| r[0] > half + 0.02 * pitch && r[0] < 0.98 * pitch).all(|r| r[1..].iter().all(|t| *t < 0.0)),
            "{preset}"
        );
        let (_, rows) = read_csv(&tmp.path().join(preset).join("fig5_theta_on_off_map.csv"));
        assert_eq!(rows.len(), 13 * 9);
    }
    let band = |preset: &str| {
        let o = iwmsim(
            &[
                "stability",
                "--preset",
                preset,
                "--set",
                "suspension.traditional.c_sa=0",
                "--from-kmh",
                "30",
                "--to-kmh",
                "45",
                "--step-kmh",
                "1",
                "--out",
                preset,
            ],
            tmp.path(),
        );
        assert!(o.status.success(), "{preset}: {}", stderr(&o));
        String::from_utf8_lossy(&o.stdout).to_string()
    };
    assert!(band("srm-10-8").contains("unstable band   39-39 km/h"), "{}", band("srm-10-8"));
    assert!(band("srm-8-6").contains("unstable bands  none"), "{}", band("srm-8-6"));
}

#[test]
fn fmu_writes_an_archive_and_refuses_a_bad_override_without_writing() {
    let dir = tempfile::tempdir().unwrap();
    let o = iwmsim(&["fmu", "--preset", "dvas-asphalt-60kmh", "--out", "dvas.fmu"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("FMI 2.0 Co-Simulation") && out.contains("6 inputs"), "{out}");
    let bytes = std::fs::read(dir.path().join("dvas.fmu")).unwrap();
    // A ZIP archive (local header first, end-of-central-directory last) that names the parts.
    assert_eq!(&bytes[..4], b"PK\x03\x04");
    assert_eq!(&bytes[bytes.len() - 22..bytes.len() - 18], b"PK\x05\x06");
    let names = String::from_utf8_lossy(&bytes[bytes.len().saturating_sub(4096)..]).to_string();
    for part in ["modelDescription.xml", "binaries/linux64/iwmsim_corner.so", "resources/scenario.toml", "documentation/index.html"] {
        assert!(names.contains(part), "{part}");
    }
    let o = iwmsim(&["fmu", "--set", "quarter_car.m_b=-1", "--out", "bad.fmu"], dir.path());
    assert!(!o.status.success());
    assert!(stderr(&o).contains("quarter_car.m_b") && stderr(&o).contains("kg"), "{}", stderr(&o));
    assert!(!dir.path().join("bad.fmu").exists());
}

#[test]
fn plot_draws_the_dashboard_and_chosen_channels_and_names_an_unknown_one() {
    let dir = tempfile::tempdir().unwrap();
    let o = iwmsim(&["run", "--set", "manoeuvre.speed_kmh=20", "--set", "manoeuvre.lead_in_s=0.2", "--out", "r", "-q"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let o = iwmsim(&["plot", "r"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    for ext in ["svg", "png", "pdf"] {
        assert!(dir.path().join(format!("r/plots/dashboard.{ext}")).is_file(), "{ext}");
    }
    let svg = std::fs::read_to_string(dir.path().join("r/plots/dashboard.svg")).unwrap();
    for heading in ["Vehicle and wheel speed", "Slip against its target", "Phase currents", "UEMF components", "Air gap", "Rattle space"] {
        assert!(svg.contains(heading), "{heading}");
    }
    let o = iwmsim(&["plot", "r", "--channels", "v,f_uv", "--out", "p"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(dir.path().join("p/channels.png").is_file());
    let o = iwmsim(&["plot", "r", "--channels", "v,nope"], dir.path());
    assert!(!o.status.success());
    assert!(stderr(&o).contains("`nope` is not a channel") && stderr(&o).contains("f_uv"), "{}", stderr(&o));
    // A run written as Parquet plots the same panels.
    let o = iwmsim(
        &["run", "--set", "manoeuvre.speed_kmh=20", "--set", "manoeuvre.lead_in_s=0.2", "--format", "parquet", "--out", "q", "-q"],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(iwmsim(&["plot", "q"], dir.path()).status.success());
    let from_parquet = std::fs::read_to_string(dir.path().join("q/plots/dashboard.svg")).unwrap();
    assert!(from_parquet.replace("Dashboard of q", "Dashboard of r") == svg, "the same figure from the Parquet time series");
    let o = iwmsim(&["plot", "missing"], dir.path());
    assert!(stderr(&o).contains("is not a run folder"), "{}", stderr(&o));
}

#[test]
fn compare_lists_the_differing_parameters_and_the_metric_differences() {
    let dir = tempfile::tempdir().unwrap();
    for (name, ecc) in [("a", "0.0"), ("b", "0.4")] {
        let set = format!("motor.eccentricity.static_x={ecc}");
        let o = iwmsim(
            &["run", "--set", "manoeuvre.speed_kmh=20", "--set", "manoeuvre.lead_in_s=0.2", "--set", &set, "--out", name, "-q"],
            dir.path(),
        );
        assert!(o.status.success(), "{}", stderr(&o));
    }
    let o = iwmsim(&["compare", "a", "b", "--out", "cmp"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let md = std::fs::read_to_string(dir.path().join("cmp/comparison.md")).unwrap();
    // Only the parameter that differs is listed.
    assert!(md.contains("| `motor.eccentricity.static_x` | 0.0 | 0.4 |"), "{md}");
    assert_eq!(md.matches("| `").count(), 1, "{md}");
    // The CSV's differences are the summaries' own numbers subtracted.
    let summary = |d: &str| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(dir.path().join(d).join("summary.json")).unwrap()).unwrap()
    };
    let (a, b) = (summary("a"), summary("b"));
    let (da, db) = (a["metrics"]["braking_distance_m"].as_f64().unwrap(), b["metrics"]["braking_distance_m"].as_f64().unwrap());
    let csv = std::fs::read_to_string(dir.path().join("cmp/comparison.csv")).unwrap();
    let row = csv.lines().find(|l| l.starts_with("braking_distance_m,b")).unwrap();
    let cells: Vec<f64> = row.split(',').skip(2).map(|c| c.parse().unwrap()).collect();
    assert_eq!(cells, [db, db - da, db / da - 1.0]);
    assert!(dir.path().join("cmp/comparison.png").is_file());
    // A sweep's case folders compare the same way.
    std::fs::write(dir.path().join("s.toml"), "seeds = [1, 2]\n[set]\n\"manoeuvre.lead_in_s\" = 0.1\n\"manoeuvre.speed_kmh\" = 20.0\n")
        .unwrap();
    assert!(iwmsim(&["sweep", "s.toml", "--out", "sw", "-q"], dir.path()).status.success());
    let o = iwmsim(&["compare", "sw/cases/c0001", "sw/cases/c0002", "--out", "cmp2"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let md = std::fs::read_to_string(dir.path().join("cmp2/comparison.md")).unwrap();
    assert!(md.contains("| `seed` | 1 | 2 |"), "{md}");
    let o = iwmsim(&["compare", "a"], dir.path());
    assert!(!o.status.success());
}

/// `iwmsim modes --json` has the documented shape; the UEMF's negative stiffness lowers the
/// bearing mode and leaves the body bounce; `frf --json` gives the analytic RMS, and a higher
/// road class scales every RMS by the square root of the PSD level (a linear system).
#[test]
fn modes_and_frf_report_json() {
    let tmp = tempfile::tempdir().unwrap();
    let o = iwmsim(&["modes", "--set", "suspension.structure=dvas", "--speed-kmh", "40", "--json", "--out", "m"], tmp.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let modes = v["modes"].as_array().unwrap();
    assert_eq!(modes.len(), 4);
    for m in modes {
        assert!(m["frequency_hz"].as_f64().unwrap() > 0.0 && m["damping_ratio"].as_f64().unwrap() > 0.0);
        let shape = m["shape"].as_object().unwrap();
        assert_eq!(shape.keys().cloned().collect::<Vec<_>>().len(), 4);
        assert!(shape.contains_key("z_s1") && shape.contains_key("z_r"));
    }
    let with = v["modes_with_uemf"].as_array().unwrap();
    let f = |m: &serde_json::Value| m["frequency_hz"].as_f64().unwrap();
    assert!(f(&with[3]) < f(&modes[3]) * 0.99, "the bearing mode softens");
    assert!((f(&with[0]) / f(&modes[0]) - 1.0).abs() < 1e-3, "the body bounce does not see it");
    let k_e = v["uemf_stiffness_n_m"].as_f64().unwrap();
    assert!(k_e > 0.0 && k_e < v["bearing_stiffness_n_m"].as_f64().unwrap());
    assert!(tmp.path().join("m/modes.csv").is_file() && tmp.path().join("m/modes.json").is_file());

    let rms = |class: &str| {
        let o = iwmsim(&["frf", "--speed-kmh", "60", "--class", class, "--json", "--out", "f"], tmp.path());
        assert!(o.status.success(), "{}", stderr(&o));
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        ["sma_m_s2", "rs_m", "td_m"].map(|k| v["rms"][k].as_f64().unwrap())
    };
    let (a, c) = (rms("A"), rms("C"));
    for (x, y) in a.iter().zip(&c) {
        assert!((y / x - 4.0).abs() < 1e-9, "ISO C has 16 times the PSD of A: {y} / {x}");
    }
    for f in ["frf.csv", "frf.json", "frf-road.svg", "frf-road.png", "frf-force.svg"] {
        assert!(tmp.path().join("f").join(f).is_file(), "{f}");
    }
    let bad = iwmsim(&["frf", "--class", "Z"], tmp.path());
    assert!(!bad.status.success() && stderr(&bad).contains("expected one of A, B"), "{}", stderr(&bad));
}

/// `iwmsim optimize` writes a best.toml that `iwmsim run` accepts, and the run's summary gives
/// the reported objective exactly (the same weighted sum of its metrics, bit for bit).
#[test]
fn optimum_re_evaluated_by_run_gives_the_reported_objective() {
    let tmp = tempfile::tempdir().unwrap();
    let problem = r#"
seeds = [3]
[set]
"manoeuvre.speed_kmh" = 20.0
"manoeuvre.lead_in_s" = 0.2
[parameters]
"brake.controller.kp" = [2000.0, 30000.0]
"brake.controller.ki" = [50000.0, 800000.0]
[[objective]]
name = "stop"
minimize = { braking_distance_m = 1.0, abs_slip_error_rms = 20.0 }
maximize = { mean_deceleration_m_s2 = 0.1 }
[swarm]
particles = 4
iterations = 2
"#;
    std::fs::write(tmp.path().join("p.toml"), problem).unwrap();
    let o = iwmsim(&["optimize", "p.toml", "--out", "opt", "--jobs", "2"], tmp.path());
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("iteration    2/2"), "progress: {}", stderr(&o));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(tmp.path().join("opt/optimization.json")).unwrap()).unwrap();
    let reported = summary["best"]["objectives"]["stop"].as_f64().unwrap();
    let run = iwmsim(&["run", "opt/best.toml", "--out", "again", "--no-timeseries"], tmp.path());
    assert!(run.status.success(), "{}", stderr(&run));
    let s: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(tmp.path().join("again/summary.json")).unwrap()).unwrap();
    let spec: iwmsim::optimize::OptFile = toml::from_str(problem).unwrap();
    let value = iwmsim::optimize::objective_value(&spec.objective[0], &|f| s["metrics"][f].as_f64().unwrap());
    assert_eq!(value.to_bits(), reported.to_bits(), "{value} vs {reported}");
    let bad = iwmsim(&["optimize", "missing.toml"], tmp.path());
    assert!(!bad.status.success() && stderr(&bad).contains("missing.toml"));
}

/// `iwmsim accuracy` on one scenario: its JSON carries the verdict and the comparison's fields,
/// and a scenario outside the study has no documented exception, so its verdict is the strict one.
#[test]
fn accuracy_reports_a_verdict_per_scenario() {
    let tmp = tempfile::tempdir().unwrap();
    let o = iwmsim(&["accuracy", "--json", "--set", "manoeuvre.speed_kmh=20"], tmp.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let rows: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let row = &rows.as_array().unwrap()[0];
    assert_eq!(row["verdict"], "pass", "{row}");
    assert!(row["known_exception"].is_null());
    let metrics = row["metrics"].as_array().unwrap();
    assert!(metrics.iter().all(|m| m["pass"] == true && m["difference"].as_f64().unwrap() <= m["tolerance"].as_f64().unwrap()));
    assert!(metrics.iter().any(|m| m["metric"] == "braking_distance_m"));
}

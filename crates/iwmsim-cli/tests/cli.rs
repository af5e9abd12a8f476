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
    let mut v: Vec<String> = std::fs::read_dir(dir).map(|r| r.map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect()).unwrap_or_default();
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
    let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|x| x.parse().unwrap()).collect()).collect();
    assert!(rows.iter().all(|r| r.len() == header.len()));
    assert!(rows.len() > 2500, "2 s lead-in + ≈ 1 s braking at 1 kHz");
    let v = header.iter().position(|h| *h == "v [m/s]").unwrap();
    assert!(rows.last().unwrap()[v] < 0.1, "the last row is the stop");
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
        let summary: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(tmp.path().join(&f).join("summary.json")).unwrap()).unwrap();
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
            toml::Value::Table(t) => t.iter().for_each(|(k, v)| walk(v, if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") }, out)),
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
    bad("[road.profile]\nkind = \"iso8608\"\nclass = \"Z\"\n", &["unknown variant `Z`", "expected one of `A`", "[road.profile]"]);
    bad("[quarter_car]\nm_bb = 332.0\n", &["unknown field `m_bb`", "did you mean `m_b`?"]);
    bad("[quarter_car]\nk_s = nan\n", &["quarter_car.k_s", "NaN"]);
    bad("[manoeuvre]\nkind = \"emergency_braking\"\nspeed_kmh = 0.0\n", &["manoeuvre.speed_kmh", "[1, 300]"]);
    bad("[road]\nsurface = \"dry_asphalt2\"\n", &["road.surface", "dry_asphalt"]);
    bad("[road.profile]\nkind = \"iso8609\"\n", &["unknown variant `iso8609`", "did you mean `iso8608`?"]);
    bad("[manoeuvre]\nkind = \"cruise\"\nspeed_kmh = 40.0\n", &["duration_s", "distance_m"]);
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

#[test]
fn a_failed_run_keeps_the_previous_results() {
    let tmp = tempfile::tempdir().unwrap();
    let o = iwmsim(&["run", "--out", "res", "--quiet"], tmp.path());
    assert!(o.status.success());
    let before = std::fs::read(tmp.path().join("res/summary.json")).unwrap();
    // A step far too large for a stiff bearing diverges mid-run.
    let o = iwmsim(
        &["run", "--out", "res", "--set", "suspension.traditional.k_sa=1e10", "--set", "simulation.dt=1e-3", "--set", "motor.enabled=false"],
        tmp.path(),
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("diverged"), "{}", stderr(&o));
    assert_eq!(std::fs::read(tmp.path().join("res/summary.json")).unwrap(), before, "old summary intact");
    assert_eq!(files_in(&tmp.path().join("res")), ["summary.json", "timeseries.csv"], "no partial files");
}

//! `run`, `check`, `params` and `presets`: runs, their folders, and the errors of bad input.

use std::path::{Path, PathBuf};
use std::process::Command;

use super::*;

pub(crate) fn scenarios_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios")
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
/// The summary's model line names only the values that differ from the paper's: the default
/// run both, `paper-equations` (k_u = 1) the bearing damping alone, and a run on the paper's
/// Eq. 1 and Eq. 14 neither. It once printed "not the paper's k_u = 1 (paper: 1)".
#[test]
fn the_model_line_names_only_the_values_that_are_not_the_papers() {
    let dir = tempfile::tempdir().unwrap();
    let model_line = |args: &[&str]| {
        let mut all = vec!["run", "--no-timeseries", "--set", "manoeuvre.speed_kmh=20", "--set", "manoeuvre.lead_in_s=0.1"];
        all.extend_from_slice(args);
        let o = iwmsim(&all, dir.path());
        assert!(o.status.success(), "{}", stderr(&o));
        String::from_utf8_lossy(&o.stdout).lines().find(|l| l.starts_with("model ")).expect("a model line").to_string()
    };
    let default = model_line(&[]);
    assert!(default.contains("not the paper's") && default.contains("0.643 (calibrated)") && default.contains("c_sa = 500"), "{default}");
    let equations = model_line(&["--preset", "paper-equations"]);
    assert!(!equations.contains("k_u") && equations.contains("c_sa = 500 N*s/m (assumed)"), "{equations}");
    let printed = model_line(&["--preset", "paper-equations", "--set", "suspension.traditional.c_sa=0"]);
    assert!(printed.contains("the paper's equations") && !printed.contains("not the paper's"), "{printed}");
}

/// The console spells every choice as a scenario file does: the words it prints for the
/// structure, the surface and the F_ul path are accepted back by `--set` (it printed
/// `Traditional` and `Paper`, which `--set` refuses).
#[test]
fn the_console_prints_the_words_set_accepts() {
    let tmp = tempfile::tempdir().unwrap();
    let o = iwmsim(&["run", "--no-timeseries", "--set", "suspension.structure=dvas"], tmp.path());
    let out = String::from_utf8_lossy(&o.stdout).to_string();
    let word = |line: &str, after: &str| {
        let l = out.lines().find(|l| l.starts_with(line)).unwrap_or_else(|| panic!("{line}: {out}"));
        l.split(after).nth(1).unwrap().split([',', ' ']).find(|w| !w.is_empty()).unwrap().to_string()
    };
    let (structure, surface, path) = (word("structure", "structure"), word("structure", "surface"), word("UEMF", "F_ul path"));
    assert_eq!((structure.as_str(), surface.as_str(), path.as_str()), ("dvas", "dry_asphalt", "paper"), "{out}");
    let sets = [format!("suspension.structure={structure}"), format!("road.surface={surface}"), format!("motor.longitudinal_uemf={path}")];
    let o =
        iwmsim(&["run", "-q", "--no-timeseries", "--out", "again", "--set", &sets[0], "--set", &sets[1], "--set", &sets[2]], tmp.path());
    assert!(o.status.success(), "{sets:?}: {}", stderr(&o));
}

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
    let files = scenario_files(&dir);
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
    for name in scenario_files(&scenarios_dir()) {
        assert!(out.contains(name.trim_end_matches(".toml")), "preset {name} listed");
    }
    assert!(out.contains("dry_cobblestone") && out.contains("0.3995"), "E1-corrected peak slip listed: {out}");
    let o = iwmsim(&["run", "--preset", "fig7-cobblestone-40kmh", "--out", "p", "--quiet", "--no-timeseries"], tmp.path());
    assert!(o.status.success(), "{}", stderr(&o));
}

/// The compact listing fits a terminal (it had lines of up to 696 characters), a pattern
/// filters it, `--long` gives the meaning and source, and a pattern that matches nothing says so.
#[test]
fn params_is_compact_filtered_and_long_on_request() {
    let tmp = tempfile::tempdir().unwrap();
    let all = iwmsim(&["params"], tmp.path());
    let all = String::from_utf8_lossy(&all.stdout).into_owned();
    let widest = all.lines().map(|l| l.chars().count()).max().unwrap();
    assert!(widest <= 170, "a line of {widest} characters");
    let o = iwmsim(&["params", "DVAS"], tmp.path());
    assert!(o.status.success());
    let out = String::from_utf8_lossy(&o.stdout);
    let rows: Vec<&str> = out.lines().skip(1).collect();
    assert!(!rows.is_empty() && rows.iter().all(|l| l.starts_with("suspension.dvas.")), "{out}");
    assert!(rows.iter().any(|l| l.starts_with("suspension.dvas.k_d ") && l.contains("N/m")), "{out}");
    let o = iwmsim(&["params", "quarter_car.m_b", "--long"], tmp.path());
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.contains("  meaning  sprung mass") && out.contains("  source   paper Table 2") && out.contains("  allowed  a finite number"),
        "{out}"
    );
    let o = iwmsim(&["params", "nothing-like-this"], tmp.path());
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("no parameter path contains `nothing-like-this`"), "{}", stderr(&o));
}

/// A closed stdout (`iwmsim params | head`) ends the command quietly with exit 0, not with a
/// panic: the reading end is closed before the command writes its first line.
#[test]
fn a_closed_pipe_ends_the_command_quietly() {
    let tmp = tempfile::tempdir().unwrap();
    for args in [&["params", "--long"][..], &["presets"]] {
        let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_iwmsim"))
            .args(args)
            .current_dir(tmp.path())
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        drop(child.stdout.take());
        let o = child.wait_with_output().unwrap();
        assert_eq!(o.status.code(), Some(0), "{args:?}: {}", stderr(&o));
        assert!(!stderr(&o).contains("panicked"), "{args:?}: {}", stderr(&o));
    }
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
    assert!(line.contains("332") && line.contains("kg") && line.contains("[1, 100000]"), "{line}");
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

/// `check` reports every error of a file at once, each naming its field (it reported the
/// first only); `run` stops at the first.
#[test]
fn check_reports_every_error_at_once() {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(tmp.path().join("three.toml"), "[quarter_car]\nm_bb = 3.0\nm_b = -5.0\n[road]\nsurface = \"mud\"\n").unwrap();
    let o = iwmsim(&["check", "three.toml"], tmp.path());
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    for field in ["quarter_car.m_bb", "quarter_car.m_b`", "road.surface"] {
        assert!(e.contains(field), "`{field}` missing from: {e}");
    }
    assert!(e.contains("three.toml: 3 errors"), "{e}");
    let o = iwmsim(&["run", "three.toml", "--out", "r"], tmp.path());
    assert_eq!(o.status.code(), Some(2));
    assert!(!stderr(&o).contains("3 errors") && !tmp.path().join("r").exists());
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
/// own folder; replacing another scenario's results needs --force.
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
    assert!(
        stderr(&o).contains("holds the results of a run from other inputs (manoeuvre.") && stderr(&o).contains("--force"),
        "{}",
        stderr(&o)
    );
    assert_eq!(std::fs::read(d.join("out/default/summary.json")).unwrap(), baseline);
    let o = iwmsim(&["run", "--out", "out/default", "--no-timeseries", "--force", "-q", "--set", "manoeuvre.speed_kmh=60"], d);
    assert!(o.status.success());
    assert_ne!(std::fs::read(d.join("out/default/summary.json")).unwrap(), baseline);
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

/// A half car runs from a scenario file: every corner's lines on the console, the corner
/// channels suffixed after the body's and the pitch in the time series, every corner's metrics
/// and the pitch in the summary, and a dashboard with a line per corner; `modes`, `frf`, `fmu`
/// and `optimize` take it (a quarter car's figure refused by name, writing nothing); a geometry
/// that cannot stand is refused by name by `check` and `run`, writing nothing.
#[test]
fn a_half_car_runs_and_what_models_a_quarter_car_refuses_it() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let scenario = "[vehicle]\nkind = \"half\"\ncg_to_front = 1.2\n\n[road]\nsurface = \"wet_cobblestone\"\n";
    std::fs::write(d.join("half.toml"), scenario).unwrap();
    let o = iwmsim(&["run", "half.toml", "--out", "h"], d);
    assert!(o.status.success(), "{}", stderr(&o));
    let stdout = String::from_utf8_lossy(&o.stdout);
    for line in ["vehicle         half car: L 2.7 m, a 1.200 m", "slip (front)", "slip (rear)", "bearing (front)", "bearing (rear)"] {
        assert!(stdout.contains(line), "`{line}` missing: {stdout}");
    }
    let (header, rows) = read_csv(&d.join("h/timeseries.csv"));
    for name in ["pitch [rad]", "slip_f [-]", "slip_r [-]", "eps_y_f [m]", "bearing_force_r [N]"] {
        assert!(header.iter().any(|h| h == name), "{name} missing from {header:?}");
    }
    assert!(!header.iter().any(|h| h == "slip [-]"), "no unsuffixed corner channel: {header:?}");
    let pitch = col(&header, "pitch [rad]");
    assert!(rows.iter().map(|r| r[pitch]).fold(0.0, f64::min) < -0.02, "the body dives under braking");
    let summary: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(d.join("h/summary.json")).unwrap()).unwrap();
    assert_eq!(summary["metrics"]["corners"].as_array().map(Vec::len), Some(2), "{}", summary["metrics"]);
    let share = summary["metrics"]["front_brake_energy_share"].as_f64().unwrap();
    assert!(share > 0.5 && share < 0.8, "the loaded front axle brakes more: {share}");
    let loads = summary["model"]["corner_static_loads_n"].as_array().unwrap();
    assert!(loads[0].as_f64().unwrap() > loads[1].as_f64().unwrap(), "the centre of mass ahead of midway loads the front");
    let o = iwmsim(&["plot", "h"], d);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = iwmsim(&["modes", "half.toml", "--out", "m"], d);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("half car modes") && text.contains("bounce") && text.contains("pitch"), "{text}");
    let csv = std::fs::read_to_string(d.join("m/modes.csv")).unwrap();
    assert!(csv.starts_with("case,mode,label,") && csv.contains(",\"bounce\",") && csv.contains("shape_z_wa_r [-]"), "{csv}");
    let o = iwmsim(&["frf", "half.toml", "--out", "f"], d);
    assert!(o.status.success(), "{}", stderr(&o));
    let header = std::fs::read_to_string(d.join("f/frf.csv")).unwrap().lines().next().unwrap().to_string();
    assert!(header.contains("road_to_pitch_accel_mag [(rad/s2)/m]") && header.contains("force_to_eps_y_f_mag [m/N]"), "{header}");
    let o = iwmsim(&["fmu", "half.toml", "--out", "h.fmu"], d);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("10 inputs"), "{}", String::from_utf8_lossy(&o.stdout));
    // `optimize` on the half car: its figures are the runs' metrics, each corner's suffixed.
    let problem = "scenario = \"half.toml\"\n[set]\n\"manoeuvre.speed_kmh\" = 30.0\n\"manoeuvre.lead_in_s\" = 0.2\n\
                   [parameters]\n\"vehicle.cg_height\" = [0.4, 0.7]\n[[objective]]\nname = \"stop\"\n\
                   minimize = { braking_distance_m = 1.0 }\n[[constraint]]\nfigure = \"min_air_gap_m_r\"\nmin = 1e-4\n\
                   [swarm]\nparticles = 2\niterations = 1\n";
    std::fs::write(d.join("p.toml"), problem).unwrap();
    let o = iwmsim(&["optimize", "p.toml", "--out", "opt"], d);
    assert!(o.status.success(), "{}", stderr(&o));
    let history = std::fs::read_to_string(d.join("opt/history.csv")).unwrap();
    assert!(history.lines().next().unwrap().contains("min_air_gap_m_r") && history.lines().count() > 2, "{history}");
    assert!(d.join("opt/best.toml").is_file());
    // A quarter car's figure is refused by name on a vehicle, before anything is written.
    std::fs::write(d.join("q.toml"), problem.replace("braking_distance_m", "\"linear.sma_rms_m_s2\"")).unwrap();
    let o = iwmsim(&["optimize", "q.toml", "--out", "opt2"], d);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("`linear.sma_rms_m_s2` is the quarter car's") && stderr(&o).contains("min_air_gap_m_f`"), "{}", stderr(&o));
    assert!(!d.join("opt2").exists());
    bad("[vehicle]\nkind = \"half\"\ncg_to_front = 3.0\n", &["vehicle.cg_to_front", "inside the wheelbase"]);
}

/// An axle's own sections give only what differs: the loader lays `[vehicle.rear.quarter_car]`
/// over the file's `[quarter_car]` (and `--set` reaches an axle's keys), the resolved scenario
/// spells the axle's sections out, and a key an axle cannot have is refused by name.
#[test]
fn an_axle_section_gives_only_what_differs() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let scenario = "[quarter_car]\nc_s = 1500.0\n\n[road]\nsurface = \"snow\"\n\n[vehicle]\nkind = \"half\"\n\n[vehicle.rear.quarter_car]\nk_s = 20000.0\n";
    std::fs::write(d.join("axle.toml"), scenario).unwrap();
    let sets = ["--set", "vehicle.rear.suspension.structure=dvas", "--set", "vehicle.front.motor.eccentricity.static_x=0.3"];
    let o = iwmsim(&[&["run", "axle.toml", "--out", "a", "--no-timeseries"][..], &sets[..]].concat(), d);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("structure       traditional (front), dvas (rear)"));
    let summary: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(d.join("a/summary.json")).unwrap()).unwrap();
    let v = &summary["scenario"]["vehicle"];
    assert_eq!(v["rear"]["quarter_car"]["k_s"], 20000.0, "{v}");
    assert_eq!(v["rear"]["quarter_car"]["c_s"], 1500.0, "the file's [quarter_car] under the axle's: {v}");
    assert_eq!(v["rear"]["suspension"]["structure"], "dvas", "{v}");
    assert_eq!(v["front"]["motor"]["eccentricity"]["static_x"], 0.3, "{v}");
    assert!(v["front"].get("quarter_car").is_none(), "the front gives no quarter_car of its own: {v}");
    for (set, field) in
        [("vehicle.rear.quarter_car.kss=1", "vehicle.rear.quarter_car.kss"), ("vehicle.rear.tire.kind=magic_formula", "vehicle.rear.tire")]
    {
        let o = iwmsim(&["check", "axle.toml", "--set", set], d);
        assert!(!o.status.success(), "{set}");
        assert!(stderr(&o).contains(field), "{set}: {}", stderr(&o));
    }
}

//! `srm-map`, `stability`, `modes`, `frf` and `accuracy`.

use super::*;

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
                &format!("{preset}-stability"),
            ],
            tmp.path(),
        );
        assert!(o.status.success(), "{preset}: {}", stderr(&o));
        String::from_utf8_lossy(&o.stdout).to_string()
    };
    assert!(band("srm-10-8").contains("unstable band   39-39 km/h"), "{}", band("srm-10-8"));
    assert!(band("srm-8-6").contains("unstable bands  none"), "{}", band("srm-8-6"));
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
        let o = iwmsim(&["frf", "--speed-kmh", "60", "--iso-class", class, "--json", "--out", &format!("f{class}")], tmp.path());
        assert!(o.status.success(), "{}", stderr(&o));
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        ["sma_m_s2", "rs_m", "td_m"].map(|k| v["rms"][k].as_f64().unwrap())
    };
    let (a, c) = (rms("A"), rms("C"));
    for (x, y) in a.iter().zip(&c) {
        assert!((y / x - 4.0).abs() < 1e-9, "ISO C has 16 times the PSD of A: {y} / {x}");
    }
    for f in ["frf.csv", "frf.json", "frf-road.svg", "frf-road.png", "frf-force.svg"] {
        assert!(tmp.path().join("fA").join(f).is_file(), "{f}");
    }
    let bad = iwmsim(&["frf", "--iso-class", "Z"], tmp.path());
    assert!(!bad.status.success() && stderr(&bad).contains("expected one of A, B"), "{}", stderr(&bad));
}

/// One overwrite policy for `paper`, `srm-map`, `stability`, `modes` and `frf`, as for `run`: a
/// re-run with the same inputs replaces its own output; other inputs need --force (and the
/// refusal names what differs); another command's folder is refused, --force or not. The
/// refusals come before any work and leave the folder as it was.
#[test]
fn every_analysis_command_keeps_one_overwrite_policy() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let scan = ["stability", "--from-kmh", "40", "--to-kmh", "42", "--step-kmh", "1", "-q", "--out", "s"];
    assert!(iwmsim(&scan, d).status.success());
    assert!(iwmsim(&scan, d).status.success(), "a re-run replaces its own scan");
    let csv = std::fs::read(d.join("s/stability.csv")).unwrap();
    let other = [&scan[..], &["--set", "suspension.structure=dvas"]].concat();
    let o = iwmsim(&other, d);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("holds the output of `iwmsim stability` from other inputs (scenario."), "{}", stderr(&o));
    assert!(stderr(&o).contains("--force"), "{}", stderr(&o));
    assert_eq!(std::fs::read(d.join("s/stability.csv")).unwrap(), csv, "the refused folder is as it was");
    assert!(iwmsim(&[&other[..], &["--force"]].concat(), d).status.success());
    assert_ne!(std::fs::read(d.join("s/stability.csv")).unwrap(), csv, "--force replaced the scan");

    assert!(iwmsim(&["modes", "--out", "m"], d).status.success());
    let o = iwmsim(&["modes", "--out", "m", "--speed-kmh", "40"], d);
    assert!(stderr(&o).contains("(speed_kmh: null there, 40.0 here)"), "{}", stderr(&o));
    for cmd in [&["frf", "--out", "m", "--force"][..], &["stability", "--out", "m", "--force"], &["srm-map", "--out", "m", "--force"]] {
        let o = iwmsim(cmd, d);
        assert_eq!(o.status.code(), Some(2), "{cmd:?}");
        assert!(stderr(&o).contains("holds the output of `iwmsim modes`"), "{cmd:?}: {}", stderr(&o));
    }
    assert!(iwmsim(&["run", "-q", "--no-timeseries", "--out", "r"], d).status.success());
    let o = iwmsim(&["frf", "--out", "r", "--force"], d);
    assert!(stderr(&o).contains("holds a run (summary.json)"), "{}", stderr(&o));
    let o = iwmsim(&["run", "-q", "--out", "m", "--force"], d);
    assert!(stderr(&o).contains("holds the output of `iwmsim modes`"), "{}", stderr(&o));
    // The long commands refuse before their work: a folder of other inputs.
    for (cmd, args) in [("paper", &["paper", "--quick", "-q", "--out", "p"][..]), ("srm-map", &["srm-map", "-q", "--out", "p2"])] {
        let dir = d.join(args[args.len() - 1]);
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("manifest.json"), format!(r#"{{"command": "{cmd}", "inputs": {{"seeds": 99}}}}"#)).unwrap();
        let o = iwmsim(args, d);
        assert_eq!(o.status.code(), Some(2), "{cmd}");
        assert!(stderr(&o).contains(&format!("holds the output of `iwmsim {cmd}` from other inputs")), "{}", stderr(&o));
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1, "{cmd} wrote nothing");
    }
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

/// `iwmsim tire` prints the peaks at three loads and writes the curves; the shipped dry-asphalt
/// tyre peaks at the fit's μ = 1.187 at κ = −0.155 (scenarios/tires/derive.py); a broken line
/// is an error naming the file, the line and the key, and nothing is written.
#[test]
fn tire_prints_the_peaks_and_refuses_a_broken_file() {
    let tmp = tempfile::tempdir().unwrap();
    let tyre = crate::run::scenarios_dir().join("tires/burckhardt-dry-asphalt.tir");
    let o = iwmsim(&["tire", tyre.to_str().unwrap(), "--out", "t"], tmp.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("(MF 6.1), FNOMIN 4335 N"), "{stdout}");
    assert!(stdout.contains("4335       1.1870   -0.1546"), "{stdout}");
    for f in ["report.json", "fx_kappa.svg", "fy_alpha.csv", "friction_ellipse.png", "mz_alpha.pdf"] {
        assert!(tmp.path().join("t").join(f).exists(), "{f}");
    }
    let text = std::fs::read_to_string(&tyre).unwrap().replacen("PDX1                     =", "PDX1                     = one", 1);
    std::fs::write(tmp.path().join("broken.tir"), text).unwrap();
    let o = iwmsim(&["tire", "broken.tir", "--out", "b"], tmp.path());
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(e.contains("tyre file broken.tir, line") && e.contains("is neither a number nor a quoted string"), "{e}");
    assert!(!tmp.path().join("b").exists(), "nothing written");
}

//! `paper`, `vehicle-study` and `optimize`: the studies, their files and what they report.

use super::*;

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

/// `iwmsim vehicle-study --quick`: its tables (also as Parquet) and an index that calls its
/// numbers predictions and lists the runs whose air gap closed; a vehicle's parameters reach its
/// runs; a bad setting or override, or `vehicle.kind`, is refused by name before anything is
/// written.
#[test]
fn vehicle_study_writes_its_tables_and_says_what_they_are() {
    let tmp = tempfile::tempdir().unwrap();
    // A vehicle's own parameters reach its runs (the quarter car has none).
    let sets = ["--set", "vehicle.cg_height=0.45", "--set", "vehicle.track_front=1.6"];
    let o = iwmsim(&[&["vehicle-study", "--quick", "--seeds", "1", "--format", "parquet", "--out", "vs"][..], &sets].concat(), tmp.path());
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("vehicle-study   20 runs (1 seeds)"), "{}", String::from_utf8_lossy(&o.stdout));
    assert!(stderr(&o).contains("air gap closed"), "the closed air gaps are reported: {}", stderr(&o));
    let d = tmp.path().join("vs");
    for f in ["load_transfer.csv", "load_transfer.md", "load_transfer.parquet", "eccentric_motor.csv", "eccentric_motor.parquet"] {
        assert!(d.join("tables").join(f).is_file(), "{f}");
    }
    let index = std::fs::read_to_string(d.join("index.md")).unwrap();
    assert!(index.contains("predictions of the model, not comparisons") && index.contains("## Runs that did not finish"), "{index}");
    assert!(index.contains("at a height of 0.45 m") && index.contains("tracks 1.6 m front"), "{index}");
    let (h, rows) = read_table(&d.join("runs/results.csv"));
    assert_eq!(rows.len(), 20);
    assert!(h.contains(&"vehicle".to_string()) && h.contains(&"min_air_gap_m_fl".to_string()), "{h:?}");
    for (args, field) in [
        (&["--eccentricity", "1.5"][..], "eccentricity = 1.5"),
        (&["--set", "vehicle.cg_height=9"][..], "vehicle.cg_height=9`: 9 m is out of range"),
        (&["--set", "vehicle.kind=full"][..], "sets `vehicle.kind` itself"),
    ] {
        let o = iwmsim(&[&["vehicle-study", "--quick", "--out", "bad"][..], args].concat(), tmp.path());
        assert!(!o.status.success() && stderr(&o).contains(field), "{field}: {}", stderr(&o));
        assert!(!tmp.path().join("bad").exists());
    }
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

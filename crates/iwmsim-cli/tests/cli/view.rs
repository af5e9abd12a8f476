//! `fmu`, `plot` and `compare`.

use super::*;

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

/// `cargo install --path crates/iwmsim-cli` copies the binary out of the build tree, without the
/// FMU's shared library beside it: the binary finds the library in the build tree it was built
/// in. Without that fallback this copy fails ("not found"), as it did with the library looked for
/// beside the executable only.
#[test]
fn fmu_from_a_binary_copied_out_of_the_build_tree() {
    let dir = tempfile::tempdir().unwrap();
    let bin = dir.path().join("bin");
    std::fs::create_dir(&bin).unwrap();
    let installed = bin.join("iwmsim");
    std::fs::copy(env!("CARGO_BIN_EXE_iwmsim"), &installed).unwrap();
    // Another test's process, forked while the copy was open for writing, holds that descriptor
    // until its own exec: the copy is "busy" for that instant (ETXTBSY). Try again then.
    let run = |c: &mut Command| {
        for _ in 0..100 {
            match c.output() {
                Err(e) if e.kind() == std::io::ErrorKind::ExecutableFileBusy => std::thread::sleep(std::time::Duration::from_millis(20)),
                other => return other.unwrap(),
            }
        }
        panic!("{} stayed busy", installed.display())
    };
    let o = run(Command::new(&installed).args(["fmu", "--out", "corner.fmu", "-q"]).current_dir(dir.path()).env_remove("IWMSIM_FMU_LIB"));
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(dir.path().join("corner.fmu").is_file());
    // A library pointed at that does not exist is named, and nothing is written.
    let o = run(Command::new(&installed)
        .args(["fmu", "--out", "other.fmu", "-q"])
        .current_dir(dir.path())
        .env("IWMSIM_FMU_LIB", dir.path().join("missing.so")));
    assert!(!o.status.success());
    assert!(stderr(&o).contains("IWMSIM_FMU_LIB") && stderr(&o).contains("missing.so"), "{}", stderr(&o));
    assert!(!dir.path().join("other.fmu").exists());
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
    // A time series with its header and no row: an error, and no empty dashboard.
    let csv = std::fs::read_to_string(dir.path().join("r/timeseries.csv")).unwrap();
    std::fs::write(dir.path().join("r/timeseries.csv"), format!("{}\n", csv.lines().next().unwrap())).unwrap();
    let o = iwmsim(&["plot", "r", "--out", "empty"], dir.path());
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("the time series has no samples"), "{}", stderr(&o));
    assert!(!dir.path().join("empty").exists());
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
    // The console and the Markdown print for engineers: four significant digits with the unit,
    // the relative change in per cent; the CSV above keeps every digit.
    let eng = |x: f64, unit: &str| iwmsim::number::quantity(x, unit);
    let printed = String::from_utf8_lossy(&o.stdout).to_string();
    let line = printed.lines().find(|l| l.starts_with("braking_distance_m ")).unwrap();
    let want = [eng(da, "m"), eng(db - da, "m"), iwmsim::number::percent(db / da - 1.0)];
    assert!(want.iter().all(|w| line.contains(w.as_str())) && line.contains(" m ") && line.ends_with(" %"), "{line} / {want:?}");
    assert!(!line["braking_distance_m".len()..].contains('e'), "no exponent on a value of metres: {line}");
    let md_row = md.lines().find(|l| l.starts_with("| braking_distance_m |")).unwrap();
    assert_eq!(md_row, format!("| braking_distance_m | {} | {} | {} | {} |", want[0], eng(db, "m"), want[1], want[2]));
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

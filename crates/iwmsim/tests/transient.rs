//! The tyre's transient slip in a run (`tire.relaxation`, docs/MODEL.md §3): its length from a
//! property file by its published forms (and the lateral one, in `iwmsim tire`), the stop as the
//! length shrinks to zero, and the errors (the stop to standstill is `tire.rs`'s, with and
//! without transient slip).

use iwmsim::{NoRecorder, Override, Source, scenario_file};

fn sets(list: &[&str]) -> Vec<Override> {
    list.iter().map(|s| Override::parse(s).unwrap()).collect()
}

fn braking_distance(source: &Source, list: &[&str]) -> f64 {
    let sim = scenario_file::resolve(source, &sets(list)).unwrap().build().unwrap();
    sim.run(&mut NoRecorder).unwrap().metrics.vehicle.braking_distance_m.unwrap()
}

/// `kind = "file"` takes σ_κ from the property file: MF 6.1, K_xκ/C_x (Pacejka 2012, A3.9) with
/// C_x = LONGITUDINAL_STIFFNESS (1 + PCFX1 dfz + PCFX2 dfz²) (A3.10); MF 5.2, F_z (PTX1 + PTX2 dfz)
/// exp(PTX3 dfz) R0/F_z0. Each by hand from the shipped dry tyre's coefficients (PKX2 = PKX3 = 0,
/// LKX = LFZO = LSGKP = 1, no pressure effect). A file without them is refused by the key.
#[test]
fn the_relaxation_length_comes_from_the_file_by_its_version() {
    let mf = Source::Preset("mf-dry-asphalt".into());
    let r = scenario_file::resolve(
        &mf,
        &sets(&["tire.relaxation.kind=file", "tire.mf.LONGITUDINAL_STIFFNESS=400000", "tire.mf.PCFX1=0.2", "tire.mf.PCFX2=0.1"]),
    )
    .unwrap();
    let (fnomin, pkx1, r0) = (r.tire.mf["FNOMIN"], r.tire.mf["PKX1"], r.tire.mf["UNLOADED_RADIUS"]);
    let f_z = 1.3 * fnomin;
    let hand = f_z * pkx1 / (400000.0 * (1.0 + 0.2 * 0.3 + 0.1 * 0.09));
    let sigma = r.relaxation().unwrap().sigma(f_z, r.friction());
    assert!((sigma - hand).abs() < 1e-12 * hand, "MF 6.1: {sigma} m vs {hand} m");
    // The summary names σ_κ at the static load and the low-speed damping.
    let sim = r.build().unwrap();
    let facts = iwmsim::summary::ModelFacts::of(&r, &sim);
    let corner = &sim.corners()[0];
    assert_eq!(facts.tire_relaxation_length_m, Some(r.relaxation().unwrap().sigma(corner.static_load(), r.friction())));
    assert_eq!(facts.tire_low_speed_damping.map(|d| d.v_low_m_s), Some(r.tire.mf["VXLOW"]));

    let r = scenario_file::resolve(
        &mf,
        &sets(&["tire.relaxation.kind=file", "tire.mf.FITTYP=52", "tire.mf.PTX1=0.3", "tire.mf.PTX2=0.1", "tire.mf.PTX3=0.2"]),
    )
    .unwrap();
    let hand = f_z * (0.3 + 0.1 * 0.3) * (0.2 * 0.3_f64).exp() * r0 / fnomin;
    let sigma = r.relaxation().unwrap().sigma(f_z, r.friction());
    assert!((sigma - hand).abs() < 1e-12 * hand, "MF 5.2: {sigma} m vs {hand} m");

    let e = scenario_file::resolve(&mf, &sets(&["tire.relaxation.kind=file"])).unwrap_err().to_string();
    assert!(e.contains("tire.mf.LONGITUDINAL_STIFFNESS") && e.contains("[STRUCTURAL]"), "{e}");
    let e = scenario_file::resolve(&mf, &sets(&["tire.relaxation.kind=file", "tire.mf.FITTYP=52"])).unwrap_err().to_string();
    assert!(e.contains("tire.mf.PTX1"), "{e}");
    let e = scenario_file::resolve(&Source::Default, &sets(&["tire.relaxation.kind=file"])).unwrap_err().to_string();
    assert!(e.contains("tire.relaxation.kind") && e.contains("burckhardt"), "{e}");
    let e = scenario_file::resolve(&Source::Default, &sets(&["tire.relaxation.kind=length"])).unwrap_err().to_string();
    assert!(e.contains("tire.relaxation.length"), "{e}");
    let e = scenario_file::resolve(&Source::Default, &sets(&["tire.relaxation.length=0.1"])).unwrap_err().to_string();
    assert!(e.contains("tire.relaxation.kind = \"length\"") && e.contains("not set, so the default"), "{e}");
    let text = "[tire.relaxation]\nlength = 0.1\n";
    let e = scenario_file::resolve(&Source::Text(text.into()), &[]).unwrap_err().to_string();
    assert!(e.contains("tire.relaxation.length") && e.contains("not of the default (no kind set)"), "{e}");
}

/// As σ_κ shrinks the transient tyre becomes the kinematic one: the 80 km/h stop's distance
/// approaches the stop without relaxation (within 1e-4 at 1 cm, and five times closer at 1 cm
/// than at 5 cm), and a longer carcass lengthens the stop (the force lags the ABS's cycles).
#[test]
fn the_stop_tends_to_the_kinematic_tyres_as_the_relaxation_length_shrinks() {
    let d = Source::Default;
    let off = braking_distance(&d, &["manoeuvre.speed_kmh=80"]);
    let at = |l: f64| {
        let length = format!("tire.relaxation.length={l}");
        braking_distance(&d, &["manoeuvre.speed_kmh=80", "tire.relaxation.kind=length", &length])
    };
    let (cm, five, thirty) = (at(0.01), at(0.05), at(0.3));
    assert!(((cm - off) / off).abs() < 1e-4, "σ 1 cm: {cm} m vs {off} m");
    assert!((cm - off).abs() < 0.2 * (five - off).abs(), "{off} m, 1 cm {cm} m, 5 cm {five} m");
    assert!(thirty > five && five > off, "{off} < {five} < {thirty} m");
}

/// `iwmsim tire` gives a file's relaxation lengths at its three loads by the same forms: σ_κ =
/// K_xκ/C_x and σ_α = K_yα/C_y for MF 6.1 (here K_yα = |PKY1| FNOMIN sin(atan(F_z/(PKY2
/// FNOMIN))) with PKY4 = 1, by hand), σ_α = PTY1 sin(2 atan(F_z/(PTY2 FNOMIN))) R0 for MF 5.2,
/// and none for a file that gives no stiffness.
#[test]
fn the_tyre_report_gives_the_files_relaxation_lengths() {
    let tmp = tempfile::tempdir().unwrap();
    let shipped = iwmsim::tir::SHIPPED_TIRES[0].1;
    let structural =
        shipped.replacen("[VERTICAL]", "[STRUCTURAL]\nLONGITUDINAL_STIFFNESS = 400000\nLATERAL_STIFFNESS = 150000\n[VERTICAL]", 1);
    let path = tmp.path().join("st.tir");
    std::fs::write(&path, &structural).unwrap();
    let r = iwmsim::tire_report::tire_report(&path).unwrap();
    let c = &r.file.tire.c;
    for p in &r.peaks {
        let k_x = p.f_z * c.PKX1;
        let k_y = c.PKY1.abs() * c.FNOMIN * (p.f_z / (c.PKY2 * c.FNOMIN)).atan().sin();
        let (sk, sa) = (p.sigma_kappa.unwrap(), p.sigma_alpha.unwrap());
        assert!((sk - k_x / 400000.0).abs() < 1e-12 * sk, "σ_κ {sk} at {} N", p.f_z);
        assert!((sa - k_y / 150000.0).abs() < 1e-9 * sa, "σ_α {sa} at {} N", p.f_z);
    }
    let mf52 = shipped.replacen("FITTYP                   = 61", "FITTYP = 52", 1).replacen(
        "[LATERAL_COEFFICIENTS]",
        "[LATERAL_COEFFICIENTS]\nPTY1 = 2.1\nPTY2 = 1.9",
        1,
    );
    std::fs::write(&path, &mf52).unwrap();
    let r = iwmsim::tire_report::tire_report(&path).unwrap();
    let c = &r.file.tire.c;
    for p in &r.peaks {
        let hand = 2.1 * (2.0 * (p.f_z / (1.9 * c.FNOMIN)).atan()).sin() * c.UNLOADED_RADIUS;
        assert!((p.sigma_alpha.unwrap() - hand).abs() < 1e-12 * hand);
        assert_eq!(p.sigma_kappa, None, "no PTX1");
    }
    std::fs::write(&path, shipped).unwrap();
    let r = iwmsim::tire_report::tire_report(&path).unwrap();
    assert!(r.peaks.iter().all(|p| p.sigma_kappa.is_none() && p.sigma_alpha.is_none()));
    assert!(r.to_json()["peaks"][0]["sigma_kappa_m"].is_null());
}

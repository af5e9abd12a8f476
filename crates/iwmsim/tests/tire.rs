//! The Magic Formula tyre in a run: a `.tir` file beside the scenario, scaled by an override,
//! its errors, a resolved scenario that no longer needs the file, the stop to standstill on each
//! shipped tyre, the agreement with the Burckhardt curve the shipped files were fitted to, and
//! the file's rolling resistance.

use std::path::Path;

use iwmsim::tir::SHIPPED_TIRES;
use iwmsim::{Error, NoRecorder, Override, Source, VecRecorder, scenario_file};

fn write_case(dir: &Path, tyre: &str, extra: &str) -> std::path::PathBuf {
    std::fs::create_dir_all(dir.join("tyres")).unwrap();
    std::fs::write(dir.join("tyres/front.tir"), tyre).unwrap();
    let path = dir.join("case.toml");
    std::fs::write(&path, format!("name = \"case\"\n[tire]\nkind = \"magic_formula\"\nfile = \"tyres/front.tir\"\n{extra}")).unwrap();
    path
}

fn braking_distance(source: &Source, sets: &[Override]) -> f64 {
    let outcome = scenario_file::resolve(source, sets).unwrap().build().unwrap().run(&mut NoRecorder).unwrap();
    outcome.metrics.vehicle.braking_distance_m.unwrap()
}

/// The file is read relative to the scenario file, its values land in `tire.mf` (SI), the
/// source names it, and `--set tire.mf.LMUX=0.8` scales its friction: the stop lengthens by
/// about 1/0.8 (the ABS target follows the scaled curve's peak, which LMUX leaves in place).
#[test]
fn a_tir_file_beside_the_scenario_is_read_and_scaled_by_an_override() {
    let tmp = tempfile::tempdir().unwrap();
    let path = write_case(tmp.path(), SHIPPED_TIRES[0].1, "");
    let source = Source::File(path);
    let r = scenario_file::resolve(&source, &[]).unwrap();
    assert!(r.tire.file.is_none(), "the file is read into tire.mf");
    assert!(r.tire.source.as_deref().unwrap().starts_with("tyres/front.tir (MF 6.1)"), "{:?}", r.tire.source);
    assert_eq!(r.tire.mf["FNOMIN"], 4334.5393);
    let full = braking_distance(&source, &[]);
    let scaled = braking_distance(&source, &[Override::parse("tire.mf.LMUX=0.8").unwrap()]);
    let ratio = scaled / full;
    assert!((1.15..1.35).contains(&ratio), "{full} m, then {scaled} m with LMUX = 0.8: {ratio}");
}

/// What cannot be used is refused with its name: an unknown coefficient, a file with the
/// Burckhardt tyre (an override switching the kind drops the file instead), Burckhardt coefficients with the Magic Formula, a missing file, and a
/// malformed line (file, line and key).
#[test]
fn a_bad_tyre_is_refused_with_its_name() {
    let tmp = tempfile::tempdir().unwrap();
    let path = write_case(tmp.path(), SHIPPED_TIRES[0].1, "");
    let source = Source::File(path.clone());
    let e = scenario_file::resolve(&source, &[Override::parse("tire.mf.PCX9=1").unwrap()]).unwrap_err();
    assert!(matches!(&e, Error::Override { field, .. } if field == "tire.mf.PCX9") || e.to_string().contains("tire.mf.PCX9"), "{e}");
    // Switching the kind by an override drops the other kind's keys, the file with them.
    let r = scenario_file::resolve(&source, &[Override::parse("tire.kind=burckhardt").unwrap()]).unwrap();
    assert!(matches!(r.friction(), iwmsim::core::tire::Friction::Burckhardt(_)) && r.tire.mf.is_empty());
    let text = "[tire]\nkind = \"burckhardt\"\nfile = \"tyres/front.tir\"\n";
    let e = scenario_file::resolve(&Source::Text(text.into()), &[]).unwrap_err().to_string();
    assert!(e.contains("tire.file = \"tyres/front.tir\" is read with tire.kind = \"magic_formula\", not \"burckhardt\""), "{e}");
    let e = scenario_file::resolve(&source, &[Override::parse("road.friction={c1 = 1.2, c2 = 25.0, c3 = 0.5}").unwrap()])
        .unwrap_err()
        .to_string();
    assert!(e.contains("road.friction") && e.contains("tire.kind = \"magic_formula\""), "{e}");
    let e = scenario_file::resolve(&source, &[Override::parse("tire.mf.FNOMIN=-1").unwrap()]).unwrap_err().to_string();
    assert!(e.contains("tire.mf.FNOMIN") && e.contains("must be above zero"), "{e}");
    std::fs::remove_file(tmp.path().join("tyres/front.tir")).unwrap();
    let e = scenario_file::resolve(&source, &[]).unwrap_err().to_string();
    assert!(e.contains("cannot read the tyre file (tire.file)") && e.contains("front.tir"), "{e}");
    let broken = SHIPPED_TIRES[0].1.replacen("PKX1                     =", "PKX1                     = x", 1);
    write_case(tmp.path(), &broken, "");
    match scenario_file::resolve(&source, &[]).unwrap_err() {
        Error::Tire { line: Some(_), key, .. } => assert_eq!(key, "PKX1"),
        other => panic!("expected a tyre-file error, got {other}"),
    }
}

/// A resolved scenario carries the coefficients: written as TOML it runs without the file, to
/// the same metrics bit for bit.
#[test]
fn a_resolved_scenario_needs_no_file() {
    let tmp = tempfile::tempdir().unwrap();
    let source = Source::File(write_case(tmp.path(), SHIPPED_TIRES[1].1, ""));
    let r = scenario_file::resolve(&source, &[]).unwrap();
    let text = scenario_file::to_toml(r.scenario()).unwrap();
    let again = scenario_file::resolve(&Source::Text(text), &[]).unwrap();
    assert_eq!(&again, &r);
    let a = r.build().unwrap().run(&mut NoRecorder).unwrap();
    let b = again.build().unwrap().run(&mut NoRecorder).unwrap();
    assert_eq!(a.metrics, b.metrics);
}

/// An ABS stop from 80 km/h on each shipped tyre (and Burckhardt's), with and without transient
/// slip (σ_κ = 0.3 m), reaches v_stop. After the ABS hands over (v < 0.5 m/s) the brake force
/// keeps its sign (braking, never pushing) and the wheel does not jitter: F_x, sampled every
/// 0.1 ms, changes direction at most twice (into the locked wheel's sliding force, then its
/// smooth drift as the slip's denominator meets its floor); neither the carcass spring nor the
/// low-speed damping of transient slip makes it ring.
#[test]
fn an_abs_stop_from_80_kmh_reaches_standstill_without_jitter_on_each_shipped_tyre() {
    let transient: &[&str] = &["tire.relaxation.kind=length", "tire.relaxation.length=0.3"];
    for (preset, extra) in ["mf-dry-asphalt", "mf-wet-asphalt", "default"].into_iter().flat_map(|p| [(p, &[][..]), (p, transient)]) {
        let mut sets =
            vec![Override::parse("manoeuvre.speed_kmh=80").unwrap(), Override::parse("simulation.output_interval=1e-4").unwrap()];
        sets.extend(extra.iter().map(|s| Override::parse(s).unwrap()));
        let sim = scenario_file::resolve(&Source::Preset(preset.into()), &sets).unwrap().build().unwrap();
        let preset = format!("{preset}{}", if extra.is_empty() { "" } else { " (transient)" });
        let mut rec = VecRecorder::default();
        let outcome = sim.run(&mut rec).unwrap();
        assert_eq!(outcome.stop, iwmsim::StopReason::Stopped, "{preset}");
        let after: Vec<f64> = rec.samples.iter().filter(|s| s.t > 0.0 && s.body.v < 0.5).map(|s| s.corner().outputs.f_x).collect();
        assert!(after.len() > 100, "{preset}: {} samples after the hand-over", after.len());
        assert!(after.iter().all(|&f| f < 0.0), "{preset}: a braking force throughout");
        let turns = after.windows(3).filter(|w| (w[1] - w[0]) * (w[2] - w[1]) < 0.0).count();
        assert!(turns <= 2, "{preset}: F_x changes direction {turns} times after the hand-over");
    }
}

/// The shipped dry-asphalt tyre, fitted to the paper's dry-asphalt curve, stops the default
/// car within 3 % of the Burckhardt run (1.3 % shorter: the fit's peak friction is 1.5 % higher,
/// docs/VALIDATION.md); the wet one within 3 % of the wet Burckhardt stop.
#[test]
fn the_shipped_tyres_agree_with_the_curves_they_were_fitted_to() {
    for (preset, surface) in [("mf-dry-asphalt", "dry_asphalt"), ("mf-wet-asphalt", "wet_asphalt")] {
        let mf = braking_distance(&Source::Preset(preset.into()), &[]);
        let burckhardt = braking_distance(&Source::Default, &[Override::parse(&format!("road.surface={surface}")).unwrap()]);
        let diff = mf / burckhardt - 1.0;
        assert!(diff.abs() < 0.03, "{preset}: {mf} m vs Burckhardt {burckhardt} m ({:+.2} %)", 100.0 * diff);
    }
}

/// A run that leaves the file's fit range is flagged with the time outside, nothing clamped:
/// none on the shipped tyre's own range, the load with FZMAX under the stop's peak load, the
/// slip with KPUMIN above the locked wheel's κ; and the stop is the same as without the flag.
#[test]
fn leaving_the_fit_range_is_counted_and_flagged() {
    let run = |sets: &[&str]| {
        let sets: Vec<Override> = sets.iter().map(|s| Override::parse(s).unwrap()).collect();
        scenario_file::resolve(&Source::Preset("mf-dry-asphalt".into()), &sets).unwrap().build().unwrap().run(&mut NoRecorder).unwrap()
    };
    let inside = run(&[]);
    assert!(inside.warnings.is_empty(), "{:?}", inside.warnings);
    let heavy = run(&["tire.mf.FZMAX=4400"]);
    let slippy = run(&["tire.mf.KPUMIN=-0.5"]);
    for (o, what) in [(&heavy, "load"), (&slippy, "slip")] {
        let w = o.warnings.iter().find(|w| w.code() == "tire_beyond_fit").unwrap_or_else(|| panic!("{what}: {:?}", o.warnings));
        let iwmsim::core::metrics::Warning::TireBeyondFit { tally, window_s } = w else { unreachable!() };
        let t = if what == "load" { tally.load_s } else { tally.slip_s };
        assert!(t > 0.0 && t < *window_s, "{what}: {t} s of {window_s} s");
        assert!(w.to_string().contains(&format!("the {}", if what == "load" { "load" } else { "slip ratio" })), "{w}");
        assert_eq!(o.metrics, inside.metrics, "{what}: the range is a flag, not a clamp");
    }
}

/// A full vehicle in a turn on the Magic Formula tyre counts the time its slip angle spends
/// outside the file's ALPMIN–ALPMAX: none on the shipped ±45°, some with the range narrowed to
/// ±0.3° (the 2° steer's front slip angles pass it), the metrics unchanged by the flag.
#[test]
fn a_vehicle_leaving_the_slip_angle_range_is_flagged() {
    let run = |extra: &[&str]| {
        let base = ["vehicle.kind=full", "suspension.structure=dvas", "vehicle.steer_deg=2", "manoeuvre.speed_kmh=60"];
        let sets: Vec<Override> = base.iter().chain(extra).map(|s| Override::parse(s).unwrap()).collect();
        scenario_file::resolve(&Source::Preset("mf-dry-asphalt".into()), &sets).unwrap().build().unwrap().run(&mut NoRecorder).unwrap()
    };
    let inside = run(&[]);
    assert!(inside.warnings.is_empty(), "{:?}", inside.warnings);
    let narrow = run(&["tire.mf.ALPMIN=-0.005236", "tire.mf.ALPMAX=0.005236"]);
    let flagged: Vec<_> = narrow.warnings.iter().filter(|w| w.code() == "tire_beyond_fit").collect();
    assert!(!flagged.is_empty(), "{:?}", narrow.warnings);
    for w in &flagged {
        use iwmsim::core::metrics::Warning;
        let Warning::AtCorner { warning, .. } = w else { panic!("a vehicle's warning names its corner: {w:?}") };
        let Warning::TireBeyondFit { tally, window_s } = warning.as_ref() else { unreachable!() };
        assert!(tally.slip_angle_s > 0.0 && tally.slip_angle_s <= *window_s, "{} s of {window_s} s", tally.slip_angle_s);
        assert!(tally.slip_angle_seen.1 > 0.005236 || tally.slip_angle_seen.0 < -0.005236, "{tally:?}");
        assert!(w.to_string().contains("the slip angle for"), "{w}");
    }
    assert_eq!(narrow.metrics, inside.metrics, "the range is a flag, not a clamp");
}

/// With the file's geometry (the default) k_t is VERTICAL_STIFFNESS (1 + PFZ1 dpi) and R_e the
/// effective rolling radius at the static load, R0 − (F_z0/C_z)(DREFF atan(BREFF F_z/F_z0) +
/// FREFF F_z/F_z0) (Pacejka 2012, A3), here with every term non-zero; `tire.geometry =
/// "scenario"` keeps the quarter car's; the shipped files give the paper's k_t and R_e.
#[test]
fn the_files_vertical_stiffness_and_rolling_radius_replace_the_quarter_cars() {
    let tmp = tempfile::tempdir().unwrap();
    let text = SHIPPED_TIRES[0]
        .1
        .replace("VERTICAL_STIFFNESS       = 220000", "VERTICAL_STIFFNESS = 250000\nPFZ1 = 0.5\nBREFF = 8\nDREFF = 0.25")
        .replace("FREFF                    = 1 ", "FREFF = 0.01 ")
        .replace("INFLPRES                 = 220000", "INFLPRES = 240000");
    let source = Source::File(write_case(tmp.path(), &text, ""));
    let r = scenario_file::resolve(&source, &[]).unwrap();
    let (fz0, f_z): (f64, f64) = (4334.5393, 442.0 * 9.80665);
    let c_z = 250000.0 * (1.0 + 0.5 * (240000.0 - 220000.0) / 220000.0);
    let r0 = 0.316 + fz0 / 220000.0;
    let r_e = r0 - fz0 / c_z * (0.25 * (8.0 * f_z / fz0).atan() + 0.01 * f_z / fz0);
    assert!((r.quarter_car.k_t - c_z).abs() < 1e-6 * c_z, "k_t {} vs {c_z}", r.quarter_car.k_t);
    assert!((r.quarter_car.r_e - r_e).abs() < 1e-6, "R_e {} vs {r_e}", r.quarter_car.r_e);
    assert_eq!(r.tire.geometry, Some(iwmsim::core::tire::TireGeometry::File));
    let kept = scenario_file::resolve(&source, &[Override::parse("tire.geometry=scenario").unwrap()]).unwrap();
    assert_eq!((kept.quarter_car.k_t, kept.quarter_car.r_e), (220000.0, 0.316));
    let shipped = scenario_file::resolve(&Source::Preset("mf-dry-asphalt".into()), &[]).unwrap();
    assert_eq!(shipped.quarter_car.k_t, 220000.0);
    assert!((shipped.quarter_car.r_e - 0.316).abs() < 1e-12, "{}", shipped.quarter_car.r_e);
}

/// With a Magic Formula tyre the rolling resistance is the file's moment over the rolling
/// radius, −M_y/R_e: by hand for the shipped dry tyre (MF 6.1, QSY1 = 0.013, QSY7 = 1, the other
/// QSY zero), R0 QSY1 F_z / R_e above VXLOW and half of it at VXLOW/2; f_r is then refused.
#[test]
fn a_magic_formula_tyres_rolling_resistance_is_its_moment_over_the_radius() {
    let r = scenario_file::resolve(&Source::Preset("mf-dry-asphalt".into()), &[]).unwrap();
    let (r0, qsy1, vxlow) = (r.tire.mf["UNLOADED_RADIUS"], r.tire.mf["QSY1"], r.tire.mf["VXLOW"]);
    let sim = r.build().unwrap();
    let c = &sim.corners()[0];
    let hand = r0 * qsy1 * 4000.0 / c.r_e();
    assert!((c.rolling_resistance(20.0, 4000.0, -3000.0) - hand).abs() < 1e-12 * hand, "{}", c.rolling_resistance(20.0, 4000.0, 0.0));
    assert!((c.rolling_resistance(0.5 * vxlow, 4000.0, 0.0) - 0.5 * hand).abs() < 1e-12 * hand);
    assert_eq!(c.rolling_resistance(0.0, 4000.0, 0.0), 0.0);
    let e = scenario_file::resolve(&Source::Preset("mf-dry-asphalt".into()), &[Override::parse("tire.rolling_resistance=0.02").unwrap()])
        .unwrap_err();
    assert!(e.to_string().contains("tire.rolling_resistance") && e.to_string().contains("M_y"), "{e}");
}

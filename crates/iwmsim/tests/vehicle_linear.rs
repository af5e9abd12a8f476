//! The modes of a half car and a full vehicle (`iwmsim modes` on `vehicle.kind = "half"` or
//! `"full"`): the body's bounce, pitch and roll against their closed forms, every mode against
//! the dynamic stiffness, the names of the modes, and each corner's UEMF stiffness against the
//! quarter car's.

use iwmsim::linear::{self, LinearisedVehicle};
use iwmsim::{Override, Source, scenario_file};
use nalgebra::{Complex, DMatrix, DVector};
use std::f64::consts::TAU;

fn resolved(sets: &[(&str, toml::Value)]) -> iwmsim::ResolvedScenario {
    let o: Vec<Override> = sets.iter().map(|(p, v)| Override::new(*p, v.clone())).collect();
    scenario_file::resolve(&Source::Default, &o).unwrap()
}

/// The body's natural frequencies \[Hz\] with every corner's bodies held (rigid tyres, the
/// unsprung masses locked): the eigenvalues of the body block of M^-1/2 K M^-1/2.
fn locked_body_frequencies(v: &LinearisedVehicle) -> Vec<f64> {
    let lm = &v.model;
    let n = lm.body_dofs;
    let a = DMatrix::from_fn(n, n, |i, j| lm.k[i][j] / (lm.m[i] * lm.m[j]).sqrt());
    let mut f: Vec<f64> = a.symmetric_eigenvalues().iter().map(|l| l.sqrt() / TAU).collect();
    f.sort_by(f64::total_cmp);
    f
}

/// Every mode of `v` makes the dynamic stiffness λ² M + λ C + K singular with its shape.
fn assert_roots(v: &LinearisedVehicle, modes: &[linear::Mode]) {
    let lm = &v.model;
    let n = lm.len();
    let scale = (0..n).map(|i| lm.k[i][i]).fold(0.0, f64::max);
    for mode in modes {
        let lam = Complex::new(mode.eigenvalue.0, mode.eigenvalue.1);
        let z = DMatrix::from_fn(n, n, |i, j| lam * lam * if i == j { lm.m[i] } else { 0.0 } + lam * lm.c[i][j] + lm.k[i][j]);
        let phi = DVector::from_fn(n, |i, _| Complex::new(mode.components[i].0, mode.components[i].1));
        let r = (&z * &phi).norm() / (scale * phi.norm());
        assert!(r < 1e-8, "{} Hz ({}): residual {r}", mode.frequency_hz, mode.label);
    }
}

/// The half car's bounce and pitch with its unsprung masses locked are the closed-form
/// two-degree-of-freedom pitch-plane model, M = diag(m_s, I_y), K = [[k_f + k_r, k_f a − k_r b],
/// [k_f a − k_r b, k_f a² + k_r b²]], the roots of det(K − ω² M) = 0 by the quadratic formula
/// (the issue asks 0.5 %; the linear model gives it to rounding, 1e-9). The free car's two
/// lowest modes are named `bounce` and `pitch`, once each, and the tyres' compliance lowers them
/// (by less than 15 %); every mode is a root of the dynamic stiffness.
#[test]
fn the_half_cars_locked_bounce_and_pitch_are_the_pitch_plane_model() {
    let (l, a, inertia) = (2.7, 1.1, 1150.0);
    let r = resolved(&[
        ("vehicle.kind", "half".into()),
        ("vehicle.wheelbase", l.into()),
        ("vehicle.cg_to_front", a.into()),
        ("vehicle.pitch_inertia", inertia.into()),
    ]);
    let v = linear::linearise_vehicle(&r, None).unwrap();
    assert_eq!(v.model.dofs[..2], ["z_b", "pitch"]);
    let d = iwmsim::Scenario::default();
    let (k, m_s, b) = (d.quarter_car.k_s, 2.0 * d.quarter_car.m_b, l - a);
    let (k11, k12, k22) = (2.0 * k, k * (a - b), k * (a * a + b * b));
    let (qa, qb, qc) = (m_s * inertia, -(k11 * inertia + k22 * m_s), k11 * k22 - k12 * k12);
    let root = (qb * qb - 4.0 * qa * qc).sqrt();
    let closed = [(-qb - root) / (2.0 * qa), (-qb + root) / (2.0 * qa)].map(|w2: f64| w2.sqrt() / TAU);
    let locked = locked_body_frequencies(&v);
    for (f, c) in locked.iter().zip(&closed) {
        assert!((f / c - 1.0).abs() < 1e-9, "locked {locked:?} Hz vs closed form {closed:?} Hz");
    }
    let modes = linear::vehicle_modes(&v);
    assert_eq!(modes.len(), v.model.len());
    let labels: Vec<&str> = modes.iter().map(|m| m.label.as_str()).collect();
    let (bounce, pitch) = (labels.iter().position(|l| *l == "bounce").unwrap(), labels.iter().position(|l| *l == "pitch").unwrap());
    assert_eq!(labels.iter().filter(|l| ["bounce", "pitch"].contains(l)).count(), 2, "{labels:?}");
    assert_eq!((bounce.min(pitch), bounce.max(pitch)), (0, 1), "the body's modes are the lowest: {labels:?}");
    for (m, locked) in [(&modes[bounce], closed[0]), (&modes[pitch], closed[1])] {
        assert!(m.frequency_hz < locked && m.frequency_hz > 0.85 * locked, "{} Hz against the locked {locked} Hz", m.frequency_hz);
    }
    assert_roots(&v, &modes);
}

/// The full vehicle's roll with its unsprung masses locked is the springs' and bars' closed
/// form √(K_φ / I_x), K_φ = Σ_axles (k_s t² / 2 + K_bar), to rounding, with unequal tracks; on a
/// car symmetric left to right the roll is alone in its mode (bounce and pitch do not feel
/// it). The free car's modes: one each of bounce, pitch and roll, four distinct wheel hops
/// (here the two axles' tramps, close in frequency, mix through the roll into `left against
/// right` and `diagonal`) and four bearing modes, every one a root of the dynamic stiffness.
#[test]
fn the_full_vehicles_locked_roll_is_the_springs_and_bars_closed_form() {
    let (t_f, t_r) = (1.60, 1.50);
    let r = resolved(&[
        ("vehicle.kind", "full".into()),
        ("vehicle.cg_to_front", 1.2.into()),
        ("vehicle.track_front", t_f.into()),
        ("vehicle.track_rear", t_r.into()),
    ]);
    let iwmsim::core::VehicleConfig::Full(car) = &r.vehicle else { unreachable!() };
    let v = linear::linearise_vehicle(&r, None).unwrap();
    assert_eq!(v.model.dofs[..3], ["z_b", "pitch", "roll"]);
    let k_s = iwmsim::Scenario::default().quarter_car.k_s;
    let k_phi = k_s * t_f * t_f / 2.0 + car.anti_roll_front + k_s * t_r * t_r / 2.0 + car.anti_roll_rear;
    let closed = (k_phi / car.roll_inertia.unwrap()).sqrt() / TAU;
    let locked = locked_body_frequencies(&v);
    assert!(locked.iter().any(|f| (f / closed - 1.0).abs() < 1e-9), "locked {locked:?} Hz vs the roll's {closed} Hz");
    let roll_row = &v.model.k[2];
    assert!(roll_row[0] == 0.0 && roll_row[1] == 0.0, "roll uncoupled from bounce and pitch: {roll_row:?}");
    let modes = linear::vehicle_modes(&v);
    let labels: Vec<&str> = modes.iter().map(|m| m.label.as_str()).collect();
    for name in ["bounce", "pitch", "roll"] {
        assert_eq!(labels.iter().filter(|l| **l == name).count(), 1, "{name} in {labels:?}");
    }
    for kind in ["wheel hop", "bearing"] {
        let of_kind: std::collections::BTreeSet<&&str> = labels.iter().filter(|l| l.starts_with(kind)).collect();
        assert_eq!(of_kind.len(), 4, "four distinct {kind} modes: {labels:?}");
    }
    let roll = &modes[labels.iter().position(|l| *l == "roll").unwrap()];
    assert!(roll.frequency_hz < closed && roll.frequency_hz > 0.85 * closed, "{} Hz against the locked {closed} Hz", roll.frequency_hz);
    assert_roots(&v, &modes);
}

/// With a speed, each corner carries its own machine's averaged UEMF stiffness: a half car with
/// the quarter car's machine at both axles has the quarter car's k_e at each, to the bit, and
/// its bearing modes fall as the quarter car's does; the modes stay roots of the dynamic
/// stiffness. A quarter car is refused by `linearise_vehicle` by name.
#[test]
fn each_corner_carries_its_machines_uemf_stiffness() {
    let dvas = ("suspension.structure", toml::Value::from("dvas"));
    let quarter = resolved(std::slice::from_ref(&dvas));
    let k_e = linear::uemf_stiffness(&quarter, 60.0).unwrap();
    let half = resolved(&[dvas, ("vehicle.kind", "half".into())]);
    let report = linear::modes_report(&half, Some(60.0)).unwrap();
    assert_eq!(report.corners.len(), 2);
    for c in &report.corners {
        assert_eq!(c.uemf_stiffness, k_e, "{}", c.name);
    }
    let bearing =
        |modes: &[linear::Mode]| modes.iter().filter(|m| m.label.starts_with("bearing")).map(|m| m.frequency_hz).fold(0.0, f64::max);
    let (without, with) = (bearing(&report.modes), bearing(report.modes_with_uemf.as_ref().unwrap()));
    let quarter_modes = linear::modes_report(&quarter, Some(60.0)).unwrap();
    let q = |m: &[linear::Mode]| m.last().unwrap().frequency_hz;
    let quarter_drop = q(quarter_modes.modes_with_uemf.as_ref().unwrap()) / q(&quarter_modes.modes);
    assert!(with < without && (with / without / quarter_drop - 1.0).abs() < 1e-3, "{without} → {with} Hz; quarter car ×{quarter_drop}");
    let v = linear::linearise_vehicle(&half, Some(60.0)).unwrap();
    assert_roots(&v, report.modes_with_uemf.as_ref().unwrap());
    let e = linear::linearise_vehicle(&quarter, None).unwrap_err().to_string();
    assert!(e.contains("vehicle.kind"), "{e}");
}

/// The wheelbase filter: on a half car symmetric front to back (the centre of mass midway, both
/// axles alike), a road whose wavelength fits the wheelbase a whole number of times (f = k v/L)
/// meets both axles in phase and cannot pitch the body, and one that fits it an odd number of
/// half times (f = (k + ½) v/L) meets them in opposition and cannot heave it: each response zero
/// to rounding (1e-9 of the other).
#[test]
fn the_wheelbase_filters_the_half_cars_bounce_and_pitch() {
    let r = resolved(&[("vehicle.kind", "half".into())]);
    let v = linear::linearise_vehicle(&r, None).unwrap();
    let iwmsim::core::VehicleConfig::Half(h) = &r.vehicle else { unreachable!() };
    let (speed, l) = (15.0, h.wheelbase);
    for k in 1..6 {
        let in_phase = linear::vehicle_response(&v, speed, k as f64 * speed / l).road();
        assert!(in_phase[1].norm() < 1e-9 * in_phase[0].norm(), "k = {k}: pitch {} against heave {}", in_phase[1], in_phase[0]);
        let opposed = linear::vehicle_response(&v, speed, (k as f64 + 0.5) * speed / l).road();
        assert!(opposed[0].norm() < 1e-9 * opposed[1].norm(), "k = {k} + ½: heave {} against pitch {}", opposed[0], opposed[1]);
    }
}

/// A full vehicle with its pitch and roll locked, both tracks the same road, at frequencies where
/// every wheel meets the road in phase (f = k v/L): each corner's RS, TD and ε_y and the body's
/// acceleration are the quarter car's from the road (same scenario), within 1e-9, both
/// structures.
#[test]
fn a_locked_full_vehicle_on_one_road_responds_as_the_quarter_car() {
    for structure in ["traditional", "dvas"] {
        let s = toml::Value::from(structure);
        let quarter = linear::linearise(&resolved(&[("suspension.structure", s.clone())])).unwrap();
        let full = resolved(&[
            ("suspension.structure", s),
            ("vehicle.kind", "full".into()),
            ("vehicle.lock_pitch", true.into()),
            ("vehicle.lock_roll", true.into()),
            ("vehicle.roads", "same".into()),
        ]);
        let v = linear::linearise_vehicle(&full, None).unwrap();
        let iwmsim::core::VehicleConfig::Full(car) = &full.vehicle else { unreachable!() };
        let speed = 20.0;
        let names = linear::vehicle_outputs(&v);
        for k in 1..8 {
            let f = k as f64 * speed / car.wheelbase;
            let q = linear::frequency_response(&quarter.model, linear::Input::Road, f);
            let road = linear::vehicle_response(&v, speed, f).road();
            let close = |a: Complex<f64>, b: Complex<f64>| (a - b).norm() <= 1e-9 * b.norm().max(1e-300);
            assert!(close(road[0], q.sma), "{structure} {f} Hz body: {} vs {}", road[0], q.sma);
            for (c, suffix) in ["_fl", "_fr", "_rl", "_rr"].iter().enumerate() {
                for (o, reference) in [("rs", q.rs), ("td", q.td), ("eps_y", q.eps_y)] {
                    let at = names.iter().position(|(n, _)| *n == format!("{o}{suffix}")).unwrap();
                    assert!(close(road[at], reference), "{structure} {f} Hz corner {c} {o}: {} vs {reference}", road[at]);
                }
            }
        }
    }
}

/// The analytic ride RMS of a half car and of a full vehicle against long cruises over one
/// period of the road's harmonic sum (as the quarter car's, docs/VALIDATION.md §5): the body's
/// heave acceleration and each corner's RS and TD. Where every wheel runs on one road (the half
/// car; the full vehicle with `vehicle.roads = "same"`) one cruise averages every cross term
/// out, and it matches within 1 % (measured: 1.3e-3 at worst). Two independent tracks share the
/// generator's frequencies, so one cruise keeps a cross term between them, a random sample of
/// zero mean (±4 % on one seed); the mean square over four seeds matches within 1.5 % (measured:
/// 0.3 % at worst).
#[test]
fn a_vehicles_analytic_ride_rms_matches_long_cruises() {
    let period_m = 2000.0 / (2.83 - 0.011);
    for (kind, structure, speed, roads, seeds) in [
        ("half", "traditional", 60.0, "same", &[3i64][..]),
        ("full", "dvas", 50.0, "same", &[3]),
        ("full", "dvas", 50.0, "independent", &[3, 4, 5, 6]),
    ] {
        let mut time_domain: Vec<(String, f64)> = Vec::new();
        let mut analytic = Vec::new();
        for seed in seeds {
            let mut sets: Vec<(&str, toml::Value)> = vec![
                ("vehicle.kind", kind.into()),
                ("suspension.structure", structure.into()),
                ("manoeuvre.kind", "cruise".into()),
                ("manoeuvre.speed_kmh", speed.into()),
                ("manoeuvre.distance_m", period_m.into()),
                ("manoeuvre.lead_in_s", 6.0.into()),
                ("simulation.t_max", 120.0.into()),
                ("road.profile.kind", "iso8608".into()),
                ("road.profile.class", "A".into()),
                ("brake.controller.kind", "none".into()),
                ("motor.enabled", false.into()),
                ("seed", (*seed).into()),
            ];
            if kind == "full" {
                sets.push(("vehicle.roads", roads.into()));
            }
            let r = resolved(&sets);
            let m = r.build().unwrap().run(&mut iwmsim::NoRecorder).unwrap().metrics;
            let v = linear::linearise_vehicle(&r, None).unwrap();
            let rms = linear::vehicle_ride_rms(&v, &linear::IsoBand::of(&r, None), iwmsim::core::units::kmh_to_ms(speed), roads == "same");
            let names = linear::vehicle_outputs(&v);
            let get = |name: &str| rms[names.iter().position(|(n, _)| n == name).unwrap()];
            let mut pairs = vec![("body_accel".to_string(), m.vehicle.sma_rms_m_s2, get("body_accel"))];
            for (c, suffix) in iwmsim::core::corner_suffixes(v.corners.len()).iter().enumerate() {
                let corner = &m.corners[c];
                assert!(corner.min_tire_load_n > 0.0, "the tire stayed on the ground");
                pairs.push((format!("rs{suffix}"), corner.rs_rms_m, get(&format!("rs{suffix}"))));
                pairs.push((format!("td{suffix}"), corner.td_rms_m, get(&format!("td{suffix}"))));
            }
            if time_domain.is_empty() {
                time_domain = pairs.iter().map(|(n, _, _)| (n.clone(), 0.0)).collect();
                analytic = pairs.iter().map(|p| p.2).collect();
            }
            for ((_, sum), (_, td, _)) in time_domain.iter_mut().zip(&pairs) {
                *sum += td * td / seeds.len() as f64;
            }
        }
        let bound = if roads == "same" { 0.01 } else { 0.015 };
        for ((name, mean_square), an) in time_domain.iter().zip(&analytic) {
            let rel = mean_square.sqrt() / an - 1.0;
            eprintln!(
                "{kind} {roads} {structure} {speed} km/h {name}: time domain {:.6e}, analytic {an:.6e}, {rel:+.2e}",
                mean_square.sqrt()
            );
            assert!(rel.abs() < bound, "{kind} {roads} {structure} {speed} km/h {name}: {} vs {an}", mean_square.sqrt());
        }
    }
}

//! Full braking runs: closed-form stops, ABS tracking, invariants, determinism, convergence and
//! the errors of bad parameters.

use iwmsim_core::control::*;
use iwmsim_core::motor::MotorMode;
use iwmsim_core::road::*;
use iwmsim_core::suspension::*;
use iwmsim_core::tire::*;
use iwmsim_core::units::*;
use iwmsim_core::*;

use super::*;

fn braking(surface: &str, speed_kmh: f64) -> Scenario {
    let mut s = Scenario::default();
    s.road.surface = surface.into();
    s.manoeuvre = Manoeuvre::EmergencyBraking { speed_kmh, lead_in_s: 0.5 };
    s
}

// ---------------------------------------------------------------- braking

/// Constant friction (Burckhardt with c3 = 0 and a steep c2: μ = 0.8 for λ > 0.01), a locked
/// wheel, an ideal actuator, no drag, no rolling resistance, static load: the stop must match
/// S = (v0² − v_s²)/(2 μ g) and t = (v0 − v_s)/(μ g).
#[test]
fn constant_friction_stop_matches_closed_form() {
    let mu = 0.8;
    for v0_kmh in [30.0, 60.0, 90.0] {
        let mut s = Scenario::default();
        s.manoeuvre = Manoeuvre::EmergencyBraking { speed_kmh: v0_kmh, lead_in_s: 0.0 };
        s.road.profile = ProfileSpec::Flat;
        s.road.friction = Some(Burckhardt { c1: mu, c2: 2000.0, c3: 0.0 });
        s.tire.load = TireLoad::Static;
        s.tire.rolling_resistance = 0.0;
        s.aero.cd = 0.0;
        s.brake.controller = BrakeControllerSpec::Constant { torque: 3000.0 };
        s.brake.actuator.tau = 0.0;
        let o = run(&s);
        let (v0, vs) = (v0_kmh / 3.6, s.simulation.v_stop);
        let dist = (v0 * v0 - vs * vs) / (2.0 * mu * G);
        let dur = (v0 - vs) / (mu * G);
        let m = &o.metrics;
        assert_eq!(o.stop, StopReason::Stopped);
        assert!(
            (m.vehicle.braking_distance_m.unwrap() / dist - 1.0).abs() < 2e-3,
            "{v0_kmh}: {} vs {dist}",
            m.vehicle.braking_distance_m.unwrap()
        );
        assert!(
            (m.vehicle.braking_duration_s.unwrap() / dur - 1.0).abs() < 5e-3,
            "{v0_kmh}: {} vs {dur}",
            m.vehicle.braking_duration_s.unwrap()
        );
        assert!(m.corner().peak_slip > 0.99, "the wheel locks");
    }
}

/// On a slope α the same locked-wheel stop obeys S = (v0² − v_s²)/(2 g (μ cos α + sin α)):
/// uphill shortens it, downhill lengthens it.
#[test]
fn slope_changes_the_stop_as_in_closed_form() {
    let mu = 0.8;
    for slope_deg in [-8.0f64, 5.0] {
        let mut s = Scenario::default();
        s.manoeuvre = Manoeuvre::EmergencyBraking { speed_kmh: 60.0, lead_in_s: 0.0 };
        s.road.profile = ProfileSpec::Flat;
        s.road.friction = Some(Burckhardt { c1: mu, c2: 2000.0, c3: 0.0 });
        s.road.slope_deg = slope_deg;
        s.tire.load = TireLoad::Static;
        s.tire.rolling_resistance = 0.0;
        s.aero.cd = 0.0;
        s.brake.controller = BrakeControllerSpec::Constant { torque: 3000.0 };
        s.brake.actuator.tau = 0.0;
        let m = run(&s).metrics;
        let a = slope_deg.to_radians();
        let (v0, vs) = (60.0 / 3.6, s.simulation.v_stop);
        let dist = (v0 * v0 - vs * vs) / (2.0 * G * (mu * a.cos() + a.sin()));
        assert!(
            (m.vehicle.braking_distance_m.unwrap() / dist - 1.0).abs() < 2e-3,
            "{slope_deg}°: {} vs {dist}",
            m.vehicle.braking_distance_m.unwrap()
        );
        assert!(
            (m.vehicle.braking_distance_ratio.unwrap() - m.vehicle.braking_distance_m.unwrap() / dist).abs() < 1e-9,
            "ideal bound includes the slope"
        );
    }
}

/// The slip PID tracks λ* and stops within 3 % of the ideal bound v0²/(2 μ_p g) on dry asphalt
/// and dry cobblestone (paper Fig. 7), at 40, 60 and 80 km/h.
#[test]
fn abs_tracks_target_slip_and_stops_near_ideal_bound() {
    for surface in ["dry_asphalt", "dry_cobblestone"] {
        let target = surface_preset(surface).unwrap().printed_target_slip;
        for v in [40.0, 60.0, 80.0] {
            let o = run(&braking(surface, v));
            let m = &o.metrics;
            let mean = m.corner().abs_mean_slip.unwrap();
            assert!((mean - target).abs() < 0.02, "{surface} {v}: mean slip {mean} vs λ* {target}");
            assert!(m.corner().abs_slip_error_rms.unwrap() < 0.06, "{surface} {v}: tracking error {:?}", m.corner().abs_slip_error_rms);
            let ratio = m.vehicle.braking_distance_ratio.unwrap();
            assert!(ratio < 1.03, "{surface} {v}: {ratio} of the ideal bound");
            assert!(ratio > 0.95, "{surface} {v}: drag cannot explain {ratio}");
            assert!(m.corner().abs_peak_slip.unwrap() < 0.6, "{surface} {v}: ABS let the wheel lock");
        }
    }
}

/// Regression: the ABS lost time at the brake onset (1.025 × the ideal bound at 40 km/h on a flat
/// road with the motor, drag and rolling resistance off). With the onset pre-fill the 40 and
/// 80 km/h stops land within 1.02 of the closed-form bound (v0² − v_s²)/(2 μ_p g), the actuator
/// lag kept, and the slip tracking on ISO-A is no worse than Eq. (17) started from zero.
#[test]
fn the_abs_onset_loses_little_against_the_ideal_bound() {
    let flat = |v: f64, prefill: bool| {
        let mut s = braking("dry_asphalt", v);
        s.motor.enabled = false;
        s.road.profile = ProfileSpec::Flat;
        s.aero.cd = 0.0;
        s.tire.rolling_resistance = 0.0;
        if !prefill {
            before_prefill(&mut s);
        }
        s
    };
    for v in [40.0, 80.0] {
        let ratio = run(&flat(v, true)).metrics.vehicle.braking_distance_ratio.unwrap();
        assert!(ratio < 1.02 && ratio > 1.0, "{v} km/h: {ratio} × the ideal bound");
        let from_zero = run(&flat(v, false)).metrics.vehicle.braking_distance_ratio.unwrap();
        assert!(from_zero > ratio, "{v} km/h: the pre-fill gains ({from_zero} before)");
        let mut iso = braking("dry_asphalt", v);
        iso.manoeuvre = Manoeuvre::EmergencyBraking { speed_kmh: v, lead_in_s: 2.0 };
        let with = run(&iso).metrics.corner().abs_slip_error_rms.unwrap();
        before_prefill(&mut iso);
        let without = run(&iso).metrics.corner().abs_slip_error_rms.unwrap();
        assert!(with <= without, "{v} km/h: slip error {with} with the pre-fill, {without} without");
    }
}

/// The ABS as it was before the onset pre-fill: Eq. (17) from zero, hand-over at 0.3 m/s.
fn before_prefill(s: &mut Scenario) {
    if let BrakeControllerSpec::AbsPid(p) = &mut s.brake.controller {
        (p.prefill, p.prefill_boost_s, p.handover_speed) = (0.0, 0.0, 0.3);
    }
}

/// Over 20–80 km/h the braking duration grows linearly with v0 and the distance quadratically:
/// t/v0 and S/v0² stay nearly constant (paper Figs. 8–9).
#[test]
fn duration_linear_and_distance_quadratic_in_speed() {
    let speeds = [20.0, 40.0, 60.0, 80.0];
    let res: Vec<(f64, f64, f64)> = speeds
        .iter()
        .map(|&v| {
            let m = run(&braking("dry_asphalt", v)).metrics;
            (v / 3.6, m.vehicle.braking_duration_s.unwrap(), m.vehicle.braking_distance_m.unwrap())
        })
        .collect();
    let t_per_v: Vec<f64> = res.iter().map(|(v, t, _)| t / v).collect();
    let s_per_v2: Vec<f64> = res.iter().map(|(v, _, s)| s / (v * v)).collect();
    let spread = |x: &[f64]| {
        let (lo, hi) = x.iter().fold((f64::MAX, f64::MIN), |(a, b), v| (a.min(*v), b.max(*v)));
        hi / lo - 1.0
    };
    assert!(spread(&t_per_v) < 0.08, "t/v0 {t_per_v:?}");
    assert!(spread(&s_per_v2) < 0.08, "S/v0² {s_per_v2:?}");
    for w in res.windows(2) {
        assert!(w[1].1 > w[0].1 && w[1].2 > w[0].2, "monotone in v0");
    }
}

/// Speed never rises during braking, the load is never negative, slip stays in \[0, 1\], on the
/// paper's roughest road (ISO-C) with the full motor model.
#[test]
fn braking_invariants_hold_at_every_sample() {
    let mut s = braking("dry_asphalt", 60.0);
    s.road.profile = ProfileSpec::iso(IsoClass::C);
    let mut rec = VecRecorder::default();
    s.build().unwrap().run(&mut rec).unwrap();
    let braking: Vec<&Sample> = rec.samples.iter().filter(|x| x.t >= 0.0).collect();
    assert!(braking.len() > 100);
    for w in braking.windows(2) {
        assert!(w[1].body.v <= w[0].body.v + 1e-9, "speed rose at t = {}", w[1].t);
    }
    for x in &braking {
        assert!(x.corner().outputs.vertical.f_z >= 0.0);
        assert!((0.0..=1.0).contains(&x.corner().outputs.slip), "slip {} at {}", x.corner().outputs.slip, x.t);
        assert!(x.corner().inputs.brake_torque_cmd <= 0.0 && x.corner().inputs.brake_torque_cmd >= -3000.0);
    }
}

/// Bitwise determinism for a seed; another seed changes the ride metrics.
#[test]
fn runs_are_bitwise_deterministic() {
    let collect = |seed: u64| {
        let mut s = braking("dry_asphalt", 60.0);
        s.seed = seed;
        let mut rec = VecRecorder::default();
        let o = s.build().unwrap().run(&mut rec).unwrap();
        (o, rec.samples)
    };
    let (a, sa) = collect(5);
    let (b, sb) = collect(5);
    assert_eq!(a, b);
    assert_eq!(sa.len(), sb.len());
    for (x, y) in sa.iter().zip(&sb) {
        assert_eq!(x.body.to_array().map(f64::to_bits), y.body.to_array().map(f64::to_bits));
        assert_eq!(x.corner().state.to_array().map(f64::to_bits), y.corner().state.to_array().map(f64::to_bits));
    }
    let (c, _) = collect(6);
    assert_ne!(a.metrics.vehicle.sma_rms_m_s2, c.metrics.vehicle.sma_rms_m_s2);
}

/// A rougher road gives larger ride responses (paper Table 3a vs 3d) and the DVAS lowers SMA
/// against the traditional structure on the same road (Table 5).
#[test]
fn rougher_road_worse_ride_and_dvas_lowers_sma() {
    let ride = |class: IsoClass, structure: Structure| {
        let mut s = Scenario::default();
        s.manoeuvre = Manoeuvre::Cruise { speed_kmh: 60.0, duration_s: Some(4.0), distance_m: None, lead_in_s: 1.0 };
        // The paper's ride tables: the ride alone at a prescribed speed (driving on ISO-C, the
        // paper's machine closes its air gap: docs/MODEL.md §13).
        s.motor.mode = MotorMode::Idle;
        s.road.profile = ProfileSpec::iso(class);
        s.suspension.structure = structure;
        s.brake.controller = BrakeControllerSpec::None;
        run(&s).metrics
    };
    let a = ride(IsoClass::A, Structure::Traditional);
    let c = ride(IsoClass::C, Structure::Traditional);
    assert!(
        c.vehicle.sma_rms_m_s2 > 3.0 * a.vehicle.sma_rms_m_s2 && c.corner().td_rms_m > 3.0 * a.corner().td_rms_m,
        "ISO-C ×4 amplitude of ISO-A"
    );
    let d = ride(IsoClass::C, Structure::Dvas);
    assert!(
        d.vehicle.sma_rms_m_s2 < c.vehicle.sma_rms_m_s2,
        "DVAS SMA {} vs traditional {}",
        d.vehicle.sma_rms_m_s2,
        c.vehicle.sma_rms_m_s2
    );
}

// ---------------------------------------------------------------- loop and numerics

/// Halving the step (10 → 5 µs, the chopper still sampling at 100 kHz) changes the braking
/// metrics of the full coupled model by less than 0.1 %.
#[test]
fn metrics_converge_with_the_step() {
    let metric = |dt: f64| {
        let mut s = braking("dry_asphalt", 60.0);
        s.simulation.dt = dt;
        s.simulation.output_interval = 1e-3;
        run(&s).metrics
    };
    let (a, b) = (metric(1e-5), metric(5e-6));
    for (x, y) in [
        (a.vehicle.braking_distance_m.unwrap(), b.vehicle.braking_distance_m.unwrap()),
        (a.vehicle.braking_duration_s.unwrap(), b.vehicle.braking_duration_s.unwrap()),
        (a.vehicle.sma_rms_m_s2, b.vehicle.sma_rms_m_s2),
        (a.corner().td_rms_m, b.corner().td_rms_m),
    ] {
        assert!((x / y - 1.0).abs() < 1e-3, "{x} vs {y}");
    }
}

/// A step far too large for a stiff bearing diverges, and the error names the state and time.
#[test]
fn divergence_is_detected_and_named() {
    let mut s = braking("dry_asphalt", 40.0);
    s.suspension.traditional.k_sa = 1e10; // bearing mode ≈ 3 kHz: RK4 at 1 ms is unstable
    s.simulation.dt = 1e-3;
    s.brake.controller = BrakeControllerSpec::AbsPid(SlipPidParams { sample_period: 1e-3, ..Default::default() });
    s.motor.enabled = false; // the chopper cannot sample at 100 kHz on a 1 ms step
    let err = s.build().unwrap().run(&mut NoRecorder).unwrap_err();
    match err {
        Error::Diverged { t, state, .. } => {
            assert!(t > -0.5 && t < 1.0, "t = {t}");
            assert!(["z_sa", "z_wa", "vz_sa", "vz_wa", "z_b", "vz_b"].contains(&state), "state {state}");
        }
        other => panic!("expected divergence, got {other}"),
    }
    // Stepped, the failed step's error is kept: a step after it repeats it, and the outcome of
    // finishing the run says it failed and how, rather than "incomplete".
    let sim = s.build().unwrap();
    let mut st = sim.start();
    let first = loop {
        if let Err(e) = st.step(&mut NoRecorder) {
            break e;
        }
    };
    assert_eq!(st.step(&mut NoRecorder).unwrap_err(), first);
    let o = st.finish(&mut NoRecorder);
    assert_eq!(o.stop, StopReason::Failed);
    assert_eq!(o.stop.as_str(), "failed");
    assert_eq!(o.failure, Some(first));
}

/// The ABS samples at 1 kHz: its command changes only on sample instants (zero-order hold).
#[test]
fn abs_command_is_held_between_samples() {
    let mut s = braking("dry_asphalt", 40.0);
    s.simulation.output_interval = 1e-5;
    s.simulation.t_max = 0.05;
    let mut rec = VecRecorder::default();
    s.build().unwrap().run(&mut rec).unwrap();
    let mut changes = 0;
    for w in rec.samples.windows(2) {
        if w[1].corner().inputs.brake_torque_cmd != w[0].corner().inputs.brake_torque_cmd {
            changes += 1;
            let k = (w[1].t / 1e-3).round();
            assert!((w[1].t - k * 1e-3).abs() < 1e-9, "command changed off-sample at t = {}", w[1].t);
        }
    }
    assert!(changes > 30, "{changes} changes in 50 ms");
}

/// Wheel lift-off: crossing a large bump fast gives F_z = 0 for a while, never below.
#[test]
fn lift_off_is_reported() {
    let mut s = Scenario::default();
    s.manoeuvre = Manoeuvre::Cruise { speed_kmh: 60.0, duration_s: Some(1.5), distance_m: None, lead_in_s: 0.0 };
    s.road.profile = ProfileSpec::Bump { height: 0.08, length: 0.4, start: 5.0 };
    s.brake.controller = BrakeControllerSpec::None;
    // Vertical only: with the motor modelled this bump closes the 0.8 mm air gap of the
    // traditional structure (`a_large_bump_closes_the_air_gap` in tests/motor.rs).
    s.motor.enabled = false;
    let m = run(&s).metrics;
    assert_eq!(m.corner().min_tire_load_n, 0.0);
    assert!(m.corner().liftoff_duration_s > 0.005, "{}", m.corner().liftoff_duration_s);
    s.tire.load = TireLoad::Static;
    let m = run(&s).metrics;
    assert!(m.corner().liftoff_duration_s == 0.0, "static load never lifts off");
}

// ---------------------------------------------------------------- validation errors

fn err_of(s: &Scenario) -> (String, String) {
    match s.build().unwrap_err() {
        Error::InvalidParameter { name, expected, .. } => (name, expected),
        other => panic!("expected InvalidParameter, got {other}"),
    }
}

#[test]
fn invalid_parameters_are_named() {
    let mut s = Scenario::default();
    s.quarter_car.m_b = -1.0;
    assert_eq!(err_of(&s).0, "quarter_car.m_b");
    let mut s = Scenario::default();
    s.suspension.dvas.k_d = f64::NAN;
    assert_eq!(err_of(&s).0, "suspension.dvas.k_d");
    let mut s = Scenario::default();
    s.manoeuvre = Manoeuvre::EmergencyBraking { speed_kmh: 0.0, lead_in_s: 0.0 };
    assert_eq!(err_of(&s).0, "manoeuvre.speed_kmh");
    let mut s = Scenario::default();
    s.road.surface = "gravel".into();
    let (name, expected) = err_of(&s);
    assert_eq!(name, "road.surface");
    assert!(expected.contains("dry_asphalt"));
    let mut s = Scenario::default();
    s.simulation.output_interval = 1.5e-5;
    assert_eq!(err_of(&s).0, "simulation.output_interval");
    let mut s = Scenario::default();
    s.manoeuvre = Manoeuvre::Cruise { speed_kmh: 40.0, duration_s: None, distance_m: None, lead_in_s: 0.0 };
    assert_eq!(err_of(&s).0, "manoeuvre");
    let mut s = Scenario::default();
    s.road.profile = ProfileSpec::Iso8608 {
        class: IsoClass::A,
        level: IsoLevel::GeometricMean,
        n_min: 0.011,
        n_max: 2.83,
        harmonics: 2000,
        grid_step: 0.2,
        waviness: 2.0,
    };
    assert_eq!(err_of(&s).0, "road.profile.grid_step");
    let mut s = Scenario::default();
    s.manoeuvre = Manoeuvre::Cruise { speed_kmh: 36.0, duration_s: None, distance_m: Some(500.0), lead_in_s: 0.0 };
    let (name, expected) = err_of(&s);
    assert_eq!(name, "simulation.t_max");
    assert!(expected.contains("50.000 s"), "500 m at 10 m/s: {expected}");
}

/// Sharing a store ([`Shared`]), a run whose scenario differs from an earlier one only in what
/// acts in the window alone (the surface and its friction, the ABS target slip, the static and
/// dynamic longitudinal eccentricity) starts its window from the kept onset, and its outcome is
/// the one it has on its own to the last bit; a run whose lead-in differs (here the road class)
/// runs its own. The onset states of those variants are the same bit for bit, which is what
/// the sharing rests on.
#[test]
fn shared_lead_ins_change_no_result() {
    let scenario = |f: &dyn Fn(&mut Scenario)| {
        let mut s = Scenario::default();
        s.manoeuvre = Manoeuvre::EmergencyBraking { speed_kmh: 40.0, lead_in_s: 0.5 };
        f(&mut s);
        s.resolve().unwrap().build().unwrap()
    };
    let base = scenario(&|_| {});
    let same: Vec<Simulation> = vec![
        scenario(&|s| s.road.surface = "dry_cobblestone".into()),
        scenario(&|s| s.road.friction = Some(Burckhardt { c1: 0.9, c2: 30.0, c3: 0.3 })),
        scenario(&|s| s.motor.eccentricity.static_x = 0.4),
        scenario(&|s| s.motor.eccentricity.dynamic_x = true),
        scenario(&|s| {
            s.tire.relaxation.kind = iwmsim_core::tire::relaxation::RelaxationKind::Length;
            s.tire.relaxation.length = Some(0.2);
        }),
        scenario(&|s| {
            if let BrakeControllerSpec::AbsPid(p) = &mut s.brake.controller {
                p.target_slip = Some(0.12);
            }
        }),
    ];
    let other = scenario(&|s| {
        if let ProfileSpec::Iso8608 { class, .. } = &mut s.road.profile {
            *class = IsoClass::C;
        }
    });
    let onset = |sim: &Simulation| {
        let mut st = sim.start();
        st.advance_to(0.0, &mut NoRecorder).unwrap();
        st.state()
    };
    let base_onset = onset(&base);
    for sim in &same {
        assert_eq!(format!("{:?}", onset(sim)), format!("{base_onset:?}"));
    }
    assert_ne!(format!("{:?}", onset(&other)), format!("{base_onset:?}"));
    let alone: Vec<Outcome> = same.iter().chain([&other, &base]).map(|s| s.run(&mut NoRecorder).unwrap()).collect();
    let store = Shared::default();
    assert_eq!(base.run_shared(&mut NoRecorder, &store).unwrap(), alone[alone.len() - 1]);
    assert_eq!(store.lead_ins(), 1, "the base's lead-in is kept");
    for (sim, expected) in same.iter().zip(&alone) {
        assert_eq!(&sim.run_shared(&mut NoRecorder, &store).unwrap(), expected);
    }
    assert_eq!(store.lead_ins(), 1, "the variants took the base's lead-in");
    assert_eq!(other.run_shared(&mut NoRecorder, &store).unwrap(), alone[alone.len() - 2]);
    assert_eq!(store.lead_ins(), 2, "another road is another lead-in");
    // A recorder that wants the lead-in's samples runs its own.
    let mut rec = VecRecorder::default();
    assert_eq!(same[0].run_shared(&mut rec, &store).unwrap(), alone[0]);
    assert!(rec.samples.iter().any(|s| s.t < 0.0));
    // Without the store nothing is shared or kept.
    let _ = base.run(&mut NoRecorder).unwrap();
    assert_eq!(store.lead_ins(), 2);
}

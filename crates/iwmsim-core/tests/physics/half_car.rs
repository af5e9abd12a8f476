//! The half car (`vehicle.kind = "half"`): its reduction to the quarter car, the load transfer
//! at a steady deceleration and its bounce and pitch modes, each against a closed form; and its
//! refusal of a geometry that cannot stand.

use iwmsim_core::control::BrakeControllerSpec;
use iwmsim_core::plant::{Inputs, Plant, PlantState};
use iwmsim_core::road::ProfileSpec;
use iwmsim_core::suspension::Structure;
use iwmsim_core::*;

use super::each_corner_is_the_quarter_cars;

fn half(s: &mut Scenario, edit: impl FnOnce(&mut HalfCar)) {
    let mut h = HalfCar::default();
    edit(&mut h);
    s.vehicle = VehicleConfig::Half(h);
    s.simulation.integrator = Integrator::Reference;
}

/// With its pitch locked, on a flat road, the centre of mass midway and the machines' UEMF and
/// eccentricity on, each corner of the half car is the quarter car's corner: its state and its
/// outputs at every sample within 1e-9 of the quarter car's (relative to the channel's largest
/// magnitude over the run), for both structures. Not to the bit: the body's mass sums the four
/// unsprung masses in another order than twice the quarter car's.
#[test]
fn a_half_car_with_its_pitch_locked_is_two_quarter_cars() {
    for structure in [Structure::Traditional, Structure::Dvas] {
        let mut q = Scenario::default();
        q.suspension.structure = structure;
        q.simulation.integrator = Integrator::Reference;
        q.road.profile = ProfileSpec::Flat;
        q.motor.eccentricity.static_x = 0.4;
        q.manoeuvre = Manoeuvre::EmergencyBraking { speed_kmh: 60.0, lead_in_s: 0.3 };
        let mut h = q.clone();
        half(&mut h, |h| h.lock_pitch = true);
        let (_, _, hs) = each_corner_is_the_quarter_cars(&q, &h, 2, &format!("{structure:?}"));
        for y in &hs {
            assert_eq!(y.body.theta, 0.0, "locked");
        }
    }
}

/// At a steady deceleration a, once the pitch has settled, the front axle's tyre load grows and
/// the rear's falls by the closed form of the whole vehicle's moment balance about the ground
/// under its centre of mass: ΔF_z,f = −[a (m_s h + Σ m_u,c R_c) + Σ J_c ω̇_c] / L, the
/// m a h / L of the textbook with h the centre of mass of the sprung and unsprung masses, plus
/// the wheels' spin inertia. A constant brake torque on a flat road without rolling resistance
/// or drag, the centre of mass ahead of midway, 5 s into a 7.9 s stop (the pitch mode has
/// decayed by then below 0.05 % of the transfer); within 1 % (the run gives 0.05 %, the spin inertia 1.3 % of the transfer).
#[test]
fn the_axle_loads_move_by_the_moment_of_the_deceleration() {
    let mut s = Scenario::default();
    s.road.profile = ProfileSpec::Flat;
    s.motor.enabled = false;
    s.tire.rolling_resistance = 0.0;
    s.aero.cd = 0.0;
    s.brake.controller = BrakeControllerSpec::Constant { torque: 600.0 };
    s.manoeuvre = Manoeuvre::EmergencyBraking { speed_kmh: 120.0, lead_in_s: 0.2 };
    let (l, a_cg, h) = (2.7, 1.2, 0.55);
    half(&mut s, |hc| {
        hc.wheelbase = l;
        hc.cg_to_front = Some(a_cg);
        hc.cg_height = h;
    });
    let sim = s.build().unwrap();
    let (m_s, corners) = (sim.body().sprung_mass(), sim.corners());
    let car = corners[0].suspension().car();
    let (r, j) = (car.r_e, car.j_wheel);
    let m_u: f64 = corners.iter().map(|c| c.suspension().unsprung_masses().iter().sum::<f64>()).sum();
    let static_f = [corners[0].static_load(), corners[1].static_load()];
    // The static loads share the sprung mass by the lever rule.
    let m_u1 = m_u / 2.0;
    let g = iwmsim_core::units::G;
    assert!((static_f[0] - (m_s * (l - a_cg) / l + m_u1) * g).abs() < 1e-9 * static_f[0]);
    let mut rec = VecRecorder::default();
    sim.run(&mut rec).unwrap();
    let settled: Vec<&Sample> = rec.samples.iter().filter(|x| (5.0..=6.0).contains(&x.t)).collect();
    assert!(settled.len() > 100, "the stop lasts past 6 s");
    let mut worst: f64 = 0.0;
    for w in settled.windows(2) {
        let (x, y) = (w[0], w[1]);
        let a = x.body_outputs.accel;
        let omega_dot: f64 = (0..2).map(|c| (y.corners[c].state.omega - x.corners[c].state.omega) / (y.t - x.t)).sum();
        let expected = -(a * (m_s * h + m_u * r) + j * omega_dot) / l;
        for (c, sign) in [(0, 1.0), (1, -1.0)] {
            let moved = x.corners[c].outputs.vertical.f_z - static_f[c];
            worst = worst.max((moved - sign * expected).abs() / expected.abs());
        }
        assert!(a < -3.0, "a steady deceleration: {a}");
    }
    assert!(worst < 0.01, "load transfer off the closed form by {:.3} %", 100.0 * worst);
}

/// The half car's bounce and pitch frequencies, its unsprung masses locked (rigid tyres), are
/// those of the closed-form two-degree-of-freedom pitch-plane model: M = diag(m_s, I_y),
/// K = [[k_f + k_r, k_f a − k_r b], [k_f a − k_r b, k_f a² + k_r b²]], the roots of
/// det(K − ω² M) = 0 by the quadratic formula. The plant's stiffness is its derivative taken
/// numerically in the body's heave and pitch with every corner's states held; within 0.5 %.
#[test]
fn the_bounce_and_pitch_frequencies_are_the_two_degree_of_freedom_model() {
    let mut s = Scenario::default();
    s.road.profile = ProfileSpec::Flat;
    s.motor.enabled = false;
    let (l, a, inertia) = (2.7, 1.1, 1150.0);
    half(&mut s, |h| {
        h.wheelbase = l;
        h.cg_to_front = Some(a);
        h.pitch_inertia = Some(inertia);
    });
    let sim = s.build().unwrap();
    let mut plant = Plant::new(sim.body().clone(), [sim.corners()[0].clone(), sim.corners()[1].clone()]);
    let s0: PlantState<2> = plant.initial_state(20.0);
    let u = [Inputs { hold_speed: true, ..Inputs::default() }; 2];
    let rates = |st: &PlantState<2>| {
        let mut ds = PlantState::default();
        plant.derivative(st, &u, &mut ds);
        (ds.body.vz, ds.body.q)
    };
    let (z0, q0) = rates(&s0);
    let step = 1e-6;
    let mut jac = [[0.0; 2]; 2];
    for (col, perturb) in
        [|st: &mut PlantState<2>, h: f64| st.body.z += h, |st: &mut PlantState<2>, h: f64| st.body.theta += h].into_iter().enumerate()
    {
        let mut st = s0;
        perturb(&mut st, step);
        let (z1, q1) = rates(&st);
        jac[0][col] = (z1 - z0) / step;
        jac[1][col] = (q1 - q0) / step;
    }
    // −J = M⁻¹ K: its eigenvalues are ω².
    let (p, q, rr, t) = (-jac[0][0], -jac[0][1], -jac[1][0], -jac[1][1]);
    let (tr, det) = (p + t, p * t - q * rr);
    let disc = (tr * tr / 4.0 - det).sqrt();
    let plant_f = [(tr / 2.0 - disc).sqrt(), (tr / 2.0 + disc).sqrt()].map(|w| w / std::f64::consts::TAU);
    // The closed form, from the parameters alone.
    let (k, m_s) = (s.quarter_car.k_s, 2.0 * s.quarter_car.m_b);
    let b = l - a;
    let (k11, k12, k22) = (2.0 * k, k * (a - b), k * (a * a + b * b));
    let (qa, qb, qc) = (m_s * inertia, -(k11 * inertia + k22 * m_s), k11 * k22 - k12 * k12);
    let root = (qb * qb - 4.0 * qa * qc).sqrt();
    let closed = [(-qb - root) / (2.0 * qa), (-qb + root) / (2.0 * qa)].map(|w2: f64| w2.sqrt() / std::f64::consts::TAU);
    for (f, c) in plant_f.iter().zip(&closed) {
        assert!((f - c).abs() < 5e-3 * c, "plant {plant_f:?} Hz vs closed form {closed:?} Hz");
    }
    assert!(closed[0] > 0.8 && closed[1] < 2.5 && closed[1] / closed[0] > 1.02, "two distinct body modes: {closed:?}");
    plant.ensure_roads(1.0);
}

/// A centre of mass outside the wheelbase and a wheelbase, height or inertia out of range are
/// refused with the field named; nothing is built.
#[test]
fn a_half_car_that_cannot_stand_is_refused_by_name() {
    for (edit, field) in [
        (Box::new(|h: &mut HalfCar| h.cg_to_front = Some(3.0)) as Box<dyn Fn(&mut HalfCar)>, "vehicle.cg_to_front"),
        (Box::new(|h: &mut HalfCar| h.cg_to_front = Some(-0.1)), "vehicle.cg_to_front"),
        (Box::new(|h: &mut HalfCar| h.wheelbase = -2.0), "vehicle.wheelbase"),
        (Box::new(|h: &mut HalfCar| h.cg_height = 0.0), "vehicle.cg_height"),
        (Box::new(|h: &mut HalfCar| h.pitch_inertia = Some(-5.0)), "vehicle.pitch_inertia"),
    ] {
        let mut s = Scenario::default();
        half(&mut s, edit);
        let e = s.build().unwrap_err().to_string();
        assert!(e.contains(field), "{field}: {e}");
    }
}

/// The multirate integrator (the default) on the half car: the wheel torque's reaction on the
/// pitch from the fast group's fit over each macro step. Against the reference integrator (RK4
/// on every state at dt) on an ISO-A road of wet cobblestone with the UEMF on, for both structures, the braking
/// distance within 1e-6, the peak pitch within 1e-5 and each corner's UEMF RMS within 1e-4
/// (relative; the quarter car's accuracy study holds its metrics to 1e-4).
#[test]
fn the_multirate_half_car_tracks_the_reference() {
    for structure in [Structure::Traditional, Structure::Dvas] {
        let mut s = Scenario::default();
        s.suspension.structure = structure;
        // Wet cobblestone: at 3.8 m/s² the traditional structure's front air gap keeps 0.56 mm
        // of its 0.8 mm (on asphalt the load transfer closes it: docs/VALIDATION.md).
        s.road.surface = "wet_cobblestone".into();
        s.manoeuvre = Manoeuvre::EmergencyBraking { speed_kmh: 30.0, lead_in_s: 0.5 };
        half(&mut s, |_| {});
        let reference = s.build().unwrap().run(&mut NoRecorder).unwrap();
        s.simulation.integrator = Integrator::Multirate;
        let multirate = s.build().unwrap().run(&mut NoRecorder).unwrap();
        let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
        let (r, m) = (&reference.metrics, &multirate.metrics);
        let d = rel(m.vehicle.braking_distance_m.unwrap(), r.vehicle.braking_distance_m.unwrap());
        assert!(d < 1e-6, "{structure:?}: braking distance {d:e}");
        let p = rel(m.vehicle.pitch_at_peak_rad.unwrap(), r.vehicle.pitch_at_peak_rad.unwrap());
        assert!(p < 1e-5 && r.vehicle.pitch_at_peak_rad.unwrap() < -0.01, "{structure:?}: peak pitch {p:e} ({:?})", r.vehicle);
        for (a, b) in m.corners.iter().zip(&r.corners) {
            let u = rel(a.uemf_vertical_rms_n, b.uemf_vertical_rms_n);
            assert!(u < 1e-4, "{structure:?}: UEMF RMS {u:e}");
        }
    }
}

/// The traditional structure passes the load transfer through the motor bearing: in the default
/// half car's 40 km/h stop on dry asphalt (11.4 m/s²) the front motor's air gap closes shortly
/// after the onset (docs/VALIDATION.md §8), and the error names the front corner; the DVAS car
/// stops with its air gap open.
#[test]
fn the_load_transfer_closes_the_traditional_front_air_gap_and_the_error_names_it() {
    let mut s = Scenario::default();
    half(&mut s, |_| {});
    s.simulation.integrator = Integrator::Multirate;
    match s.build().unwrap().run(&mut NoRecorder) {
        Err(e @ Error::AirGapClosed { corner: "front ", t, .. }) => {
            assert!(t > 0.1 && t < 0.4, "{e}");
            assert!(e.to_string().starts_with("the front motor air gap closed"), "{e}");
        }
        other => panic!("expected the front air gap to close: {other:?}"),
    }
    s.suspension.structure = Structure::Dvas;
    let out = s.build().unwrap().run(&mut NoRecorder).unwrap();
    assert!(out.metrics.corners.iter().all(|c| c.min_air_gap_m.unwrap() > 0.7e-3), "{:?}", out.metrics.corners);
}

/// Each axle's own sections: a DVAS rear with its own spring under a traditional front. The
/// corners are built from them (the rear's structure and k_s, the front's the scenario's), the
/// time series has each corner's own vertical channels, the DVAS rear keeps its air gap where
/// the traditional front loses some of its own, and an axle's bad value or its own m_b is
/// refused under the axle's name.
#[test]
fn each_axle_may_have_its_own_structure_and_spring() {
    let mut s = Scenario::default();
    s.road.surface = "snow".into();
    let mut rear_car = s.quarter_car;
    rear_car.k_s = 20_000.0;
    let rear_suspension = SuspensionConfig { structure: Structure::Dvas, ..s.suspension };
    half(&mut s, |h| {
        h.rear.quarter_car = Some(rear_car);
        h.rear.suspension = Some(rear_suspension);
    });
    let resolved = s.resolve().unwrap();
    assert_eq!(resolved.axles()[1].suspension.structure, Structure::Dvas);
    let sim = resolved.build().unwrap();
    let (front, rear) = (&sim.corners()[0], &sim.corners()[1]);
    assert_eq!(front.suspension().structure(), Structure::Traditional);
    assert_eq!((rear.suspension().structure(), rear.suspension().car().k_s), (Structure::Dvas, 20_000.0));
    assert_eq!(front.suspension().car().k_s, s.quarter_car.k_s);
    let names: Vec<&str> = sim.columns().iter().map(|c| c.name).collect();
    assert!(names.contains(&"z_sa_f") && names.contains(&"z_s1_r") && !names.contains(&"z_sa_r"), "{names:?}");
    let out = sim.run(&mut NoRecorder).unwrap();
    let (f, r) = (&out.metrics.corners[0], &out.metrics.corners[1]);
    assert!(r.min_air_gap_m.unwrap() > f.min_air_gap_m.unwrap() + 0.05e-3, "DVAS rear {r:?}, traditional front {f:?}");
    assert!(r.uemf_vertical_rms_n * 3.0 < f.uemf_vertical_rms_n);
    for (edit, field) in [
        (
            Box::new(|h: &mut HalfCar| h.rear.quarter_car.as_mut().unwrap().k_s = -1.0) as Box<dyn Fn(&mut HalfCar)>,
            "vehicle.rear.quarter_car.k_s",
        ),
        (Box::new(|h: &mut HalfCar| h.rear.quarter_car.as_mut().unwrap().m_b = 500.0), "vehicle.rear.quarter_car.m_b"),
    ] {
        let mut bad = s.clone();
        if let VehicleConfig::Half(h) = &mut bad.vehicle {
            edit(h);
        }
        let e = bad.build().unwrap_err().to_string();
        assert!(e.contains(field), "{field}: {e}");
    }
}

/// The load-proportional brake (`brake.controller.kind = "load_proportional"`, the ideal
/// distribution): each wheel commands z F_z R_e from its own tyre load as it moves. Once the
/// pitch has settled in a z = 0.5 stop of a half car (a = 1.2 m; machines, rolling resistance and
/// air drag off) the front and rear tyres ask the same friction of the road, F_x/F_z = z less
/// each wheel's own spin-down, J (1 − λ) a / (R² F_z), within 2e-3 (closed form), though the
/// load transfer has moved about a fifth of the rear's load to the front; the car
/// decelerates at z Σ F_z / (M + Σ J (1 − λ) / R²) within 0.5 % (closed form: the wheels'
/// spin-down takes its share of the brake torque; Σ F_z is M g but for the body's remaining
/// heave). The same total torque split equally between the axles
/// asks the rear tyres for far more friction than the front's.
#[test]
fn the_load_proportional_brake_asks_every_tyre_the_same_friction() {
    let z = 0.5;
    let scenario = |controller: BrakeControllerSpec| {
        let mut s = Scenario::default();
        s.road.profile = ProfileSpec::Flat;
        s.motor.enabled = false;
        s.tire.rolling_resistance = 0.0;
        s.aero.cd = 0.0;
        s.suspension.structure = Structure::Dvas;
        s.brake.controller = controller;
        s.manoeuvre = Manoeuvre::EmergencyBraking { speed_kmh: 80.0, lead_in_s: 0.2 };
        half(&mut s, |h| h.cg_to_front = Some(1.2));
        s
    };
    for bad in [0.0, 3.0, f64::NAN] {
        let err = scenario(BrakeControllerSpec::LoadProportional { braking_rate: bad }).build().unwrap_err().to_string();
        assert!(err.contains("brake.controller.braking_rate"), "{bad}: {err}");
    }
    let sim = scenario(BrakeControllerSpec::LoadProportional { braking_rate: z }).build().unwrap();
    let mut rec = VecRecorder::default();
    sim.run(&mut rec).unwrap();
    // Settled: 1.5 s into the stop (about 3.9 s long).
    let x = rec.samples.iter().find(|x| x.t >= 1.5).unwrap();
    let usage = |c: usize| x.corners[c].outputs.f_x / x.corners[c].outputs.vertical.f_z;
    let (front, rear) = (usage(0), usage(1));
    let loads: Vec<f64> = sim.corners().iter().map(|c| c.static_load()).collect();
    let moved = x.corners[0].outputs.vertical.f_z - loads[0];
    assert!(moved > 0.15 * loads[1], "the load transfer {moved} N of the rear's {} N", loads[1]);
    // J (1 − λ) / R² — what each wheel's spin-down adds to the translating mass.
    let spin = |c: usize| {
        let car = sim.corners()[c].suspension().car();
        car.j_wheel * (1.0 - x.corners[c].outputs.slip.abs()) / (car.r_e * car.r_e)
    };
    let m = sim.body().mass();
    // The tyres' loads sum to M g less what the body's remaining heave takes.
    let load: f64 = (0..2).map(|c| x.corners[c].outputs.vertical.f_z).sum();
    let expected = z * load / (m + spin(0) + spin(1));
    let decel = -x.body_outputs.accel;
    assert!((decel / expected - 1.0).abs() < 5e-3, "deceleration {decel} against {expected}");
    // Each tyre asks z of the road less its wheel's spin-down, J (1 − λ) a / (R² F_z): the
    // same z at both axles up to that.
    for (c, asked) in [front, rear].into_iter().enumerate() {
        let closed = -z + spin(c) * decel / x.corners[c].outputs.vertical.f_z;
        assert!((asked - closed).abs() < 2e-3, "corner {c}: F_x/F_z {asked} against {closed}");
        eprintln!("corner {c}: F_x/F_z {asked:.5}, closed form {closed:.5}");
    }

    // The same total torque, half at each axle: the rear tyres asked for far more.
    let total = -(x.corners[0].state.hydraulic_torque + x.corners[1].state.hydraulic_torque);
    let (_, equal) = super::record(&scenario(BrakeControllerSpec::Constant { torque: total / 2.0 }));
    let y = equal.iter().find(|y| y.t >= 1.5).unwrap();
    let usage = |c: usize| y.corners[c].outputs.f_x / y.corners[c].outputs.vertical.f_z;
    assert!(usage(1) / usage(0) > 1.3, "an equal split: front {}, rear {}", usage(0), usage(1));
    eprintln!(
        "load-proportional: F_x/F_z front {front:.4}, rear {rear:.4}; deceleration {:.4} m/s² ({:+.2e} of the closed form); \
         the load transfer {moved:.0} N; an equal split: front {:.4}, rear {:.4}",
        -x.body_outputs.accel,
        -x.body_outputs.accel / expected - 1.0,
        usage(0),
        usage(1)
    );
}

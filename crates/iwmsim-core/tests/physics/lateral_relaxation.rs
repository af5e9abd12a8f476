//! The full vehicle's lateral relaxation (`tire.relaxation.lateral_length`): the relaxed slip
//! obeys its equation along a run, the yaw rate after a step steer lags as a first-order lag of
//! distance constant σ_y predicts, the steady state is the kinematic tyre's, the multirate
//! integrator tracks the reference, and a vehicle without lateral slip refuses it by name.

use iwmsim_core::road::ProfileSpec;
use iwmsim_core::*;

use super::record;

/// The step's angle \[deg\]: small, so that the tyres stay on the linear part of their curve
/// (Burckhardt's dry asphalt loses 0.9 % of its slope at this slip).
const STEER_DEG: f64 = 0.05;

/// A step steer of [`STEER_DEG`] at a held 20 m/s on a flat road (the machines off, no rolling resistance or
/// drag), the front tyres' lateral relaxation length `sigma` \[m\] (None: off), by `integrator`.
fn step_steer(sigma: Option<f64>, integrator: Integrator, duration_s: f64) -> Scenario {
    let mut s = Scenario::default();
    s.road.profile = ProfileSpec::Flat;
    s.motor.enabled = false;
    s.tire.rolling_resistance = 0.0;
    s.aero.cd = 0.0;
    s.tire.relaxation.lateral_length = sigma;
    s.manoeuvre = Manoeuvre::Cruise { speed_kmh: 72.0, duration_s: Some(duration_s), distance_m: None, lead_in_s: 0.1 };
    s.simulation.integrator = integrator;
    s.simulation.dt = 1e-4;
    s.simulation.output_interval = 1e-3;
    let mut f = FullCar { steer_deg: STEER_DEG, roads: Tracks::Same, ..FullCar::default() };
    f.cg_to_front = Some(1.2);
    s.vehicle = VehicleConfig::Full(f);
    s
}

/// Along the first 0.4 s after the step, every corner's relaxed slip s' obeys
/// `σ ṡ' + |v_x| s' = v_y` with the wheel centre's velocity of the recorded body state: the
/// equation's residual over each 1 ms output interval by the trapezoid rule within 2e-3 of the
/// largest v_y (the rule's own error on the recorded signals). Without relaxation the slip
/// state stays zero and the slip is the kinematic one.
#[test]
fn the_relaxed_lateral_slip_obeys_its_equation() {
    let sigma = 0.5;
    let s = step_steer(Some(sigma), Integrator::Reference, 0.4);
    let sim = s.build().unwrap();
    let (_, samples) = record(&s);
    let window: Vec<&Sample> = samples.iter().filter(|x| x.t > 1e-3).collect();
    let body = sim.body();
    let speeds = |x: &Sample, c: usize| {
        let w = body.wheel_velocity(&x.body, c, x.corners[c].inputs.steer);
        (w.v_x, w.v_y)
    };
    for c in 0..4 {
        let scale = window.iter().map(|x| speeds(x, c).1.abs()).fold(0.0, f64::max);
        assert!(scale > 5e-4, "corner {c} slides sideways: {scale} m/s");
        let worst = window
            .windows(2)
            .map(|p| {
                let (a, b) = (p[0], p[1]);
                let h = b.t - a.t;
                let ((ua, va), (ub, vb)) = (speeds(a, c), speeds(b, c));
                let (sa, sb) = (a.corners[c].state.slip_transient, b.corners[c].state.slip_transient);
                let residual = sigma * (sb - sa) / h + 0.5 * (ua.abs() * sa + ub.abs() * sb) - 0.5 * (va + vb);
                residual.abs()
            })
            .fold(0.0, f64::max);
        assert!(worst < 2e-3 * scale, "corner {c}: residual {worst:e} m/s against v_y up to {scale}");
        // The force follows the relaxed slip (the outputs' slip is the state's).
        let last = window.last().unwrap();
        assert_eq!(last.corners[c].outputs.slip_lateral.to_bits(), last.corners[c].state.slip_transient.to_bits());
    }
    let (_, kinematic) = record(&step_steer(None, Integrator::Reference, 0.4));
    let last = kinematic.last().unwrap();
    for c in 0..4 {
        let (u, v) = speeds(last, c);
        assert_eq!(last.corners[c].state.slip_transient, 0.0);
        assert_eq!(last.corners[c].outputs.slip_lateral, v / u.abs().max(s.tire.slip_v_min));
    }
}

/// The yaw rate after the step, with and without relaxation, against the linear bicycle model
/// of the same car (an independent computation: the lateral and yaw equations at the held speed
/// with each axle's cornering stiffness C = (c₁c₂ − c₃) F_z from Burckhardt's slope at zero slip,
/// the axle's relaxed slip `σ ṡ' + u s' = u s` or s itself, integrated by RK4 at 10 µs): at 20,
/// 50 and 100 ms the plant's yaw rate within 1.5 % of the model's (the run: 0.8 % at worst; the
/// plant adds the roll, the load transfer and the curve's 0.9 % bend), and the lag, the ratio of
/// the relaxed to the kinematic yaw rate, within 0.005 of the model's (0.352 against 0.350 at
/// 20 ms with σ = 0.5 m at 20 m/s, 0.710 at 50 ms; a first-order lag on the front force alone
/// would give 0.31 at 20 ms). By 2.5 s both cars turn steadily with the same yaw rate within
/// 1e-6: the relaxed slip is the kinematic one in the steady state.
#[test]
fn a_step_steer_lags_by_the_relaxation_length_and_settles_where_the_kinematic_tyre_does() {
    let (sigma, u) = (0.5, 20.0);
    let s = step_steer(Some(sigma), Integrator::Reference, 2.6);
    let (_, relaxed) = record(&s);
    let (_, kinematic) = record(&step_steer(None, Integrator::Reference, 2.6));
    let at = |x: &[Sample], t: f64| x.iter().find(|s| (s.t - t).abs() < 1e-9).unwrap_or_else(|| panic!("a sample at {t}")).body.r;

    // The linear bicycle model of the same car.
    let resolved = s.resolve().unwrap();
    let VehicleConfig::Full(car) = &resolved.vehicle else { unreachable!() };
    let sim = resolved.build().unwrap();
    let corners = sim.corners();
    let load = |c: usize| corners[c].static_load();
    let (f_zf, f_zr) = (load(0) + load(1), load(2) + load(3));
    let m = (f_zf + f_zr) / iwmsim_core::units::G;
    let b_front = 1.28 * 23.99 - 0.52;
    let (c_f, c_r) = (b_front * f_zf, b_front * f_zr);
    let b = car.wheelbase - car.cg_to_front.unwrap() + sim.body().centre_of_mass().0;
    let a = car.wheelbase - b;
    let i_z = car.yaw_inertia.unwrap();
    let delta = STEER_DEG.to_radians();
    // y = (v, r, s'_f, s'_r); relaxed: the slips lag; kinematic: they are s.
    let model = |relax: bool, t_end: f64| -> f64 {
        let rate = |y: [f64; 4]| {
            let (v, r) = (y[0], y[1]);
            let (s_f, s_r) = ((v + a * r) / u - delta, (v - b * r) / u);
            let (sf, sr) = if relax { (y[2], y[3]) } else { (s_f, s_r) };
            let (f_f, f_r) = (-c_f * sf, -c_r * sr);
            [(f_f + f_r) / m - u * r, (a * f_f - b * f_r) / i_z, u / sigma * (s_f - y[2]), u / sigma * (s_r - y[3])]
        };
        let (h, mut y) = (1e-5, [0.0; 4]);
        for _ in 0..(t_end / h).round() as usize {
            let k1 = rate(y);
            let k2 = rate(std::array::from_fn(|i| y[i] + 0.5 * h * k1[i]));
            let k3 = rate(std::array::from_fn(|i| y[i] + 0.5 * h * k2[i]));
            let k4 = rate(std::array::from_fn(|i| y[i] + h * k3[i]));
            y = std::array::from_fn(|i| y[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
        }
        y[1]
    };
    for t in [0.02, 0.05, 0.1] {
        let (r1, r0) = (at(&relaxed, t), at(&kinematic, t));
        let (m1, m0) = (model(true, t), model(false, t));
        assert!((r1 / m1 - 1.0).abs() < 0.015, "relaxed yaw rate at {t} s: {r1} against the model's {m1}");
        assert!((r0 / m0 - 1.0).abs() < 0.015, "kinematic yaw rate at {t} s: {r0} against the model's {m0}");
        assert!((r1 / r0 - m1 / m0).abs() < 0.005, "the lag at {t} s: {} against the model's {}", r1 / r0, m1 / m0);
    }
    assert!(at(&relaxed, 0.02) < 0.5 * at(&kinematic, 0.02), "the relaxed car turns in later");
    let (r1, r0) = (at(&relaxed, 2.5), at(&kinematic, 2.5));
    assert!(r0 > 0.005, "a left turn: r = {r0} rad/s");
    assert!((r1 - r0).abs() < 1e-6 * r0, "steady yaw rate {r1} against the kinematic tyre's {r0}");
}

/// The multirate integrator (the relaxed slip in the fast group, by the trapezoid rule at the
/// default fine step of 10 µs) tracks the reference (RK4 on every state at 100 µs, the machines
/// off) through the step steer: the yaw rate and the front left relaxed slip at every sample
/// within 1e-5 of their largest magnitude (the run: 1.5e-7 and 5.1e-7).
#[test]
fn the_multirate_relaxed_slip_tracks_the_reference() {
    let (_, reference) = record(&step_steer(Some(0.4), Integrator::Reference, 0.6));
    let mut s = step_steer(Some(0.4), Integrator::Multirate, 0.6);
    s.simulation.dt = 1e-5;
    let (_, multirate) = record(&s);
    let r_max = reference.iter().map(|x| x.body.r.abs()).fold(0.0, f64::max);
    let s_max = reference.iter().map(|x| x.corners[0].state.slip_transient.abs()).fold(0.0, f64::max);
    let (mut compared, mut worst_r, mut worst_s) = (0, 0.0f64, 0.0f64);
    for a in &reference {
        if let Some(b) = multirate.iter().find(|b| (b.t - a.t).abs() < 1e-9) {
            worst_r = worst_r.max((a.body.r - b.body.r).abs() / r_max);
            worst_s = worst_s.max((a.corners[0].state.slip_transient - b.corners[0].state.slip_transient).abs() / s_max);
            compared += 1;
        }
    }
    assert!(compared > 500, "{compared} samples compared");
    assert!(worst_r < 1e-5 && worst_s < 1e-5, "yaw rate {worst_r:e}, relaxed slip {worst_s:e} of their largest");
}

/// A lateral relaxation length on a vehicle without lateral slip, the quarter car or the half
/// car (or an axle of it), is refused by name; out of its range, too.
#[test]
fn a_vehicle_without_lateral_slip_refuses_a_lateral_relaxation_length() {
    let named = |s: &Scenario, field: &str| {
        let e = s.resolve().unwrap_err().to_string();
        assert!(e.contains(field) && e.contains("0.3"), "{field}: {e}");
        e
    };
    let mut s = Scenario::default();
    s.tire.relaxation.lateral_length = Some(0.3);
    assert!(named(&s, "tire.relaxation.lateral_length").contains("the quarter car"));
    s.vehicle = VehicleConfig::Half(HalfCar::default());
    assert!(named(&s, "tire.relaxation.lateral_length").contains("the half car"));
    let mut h = HalfCar::default();
    let mut tire = iwmsim_core::plant::TireParams::default();
    tire.relaxation.lateral_length = Some(0.3);
    h.rear.tire = Some(tire);
    let mut s = Scenario { vehicle: VehicleConfig::Half(h), ..Scenario::default() };
    named(&s, "vehicle.rear.tire.relaxation.lateral_length");
    s.vehicle = VehicleConfig::Full(FullCar::default());
    s.tire.relaxation.lateral_length = Some(0.3);
    s.resolve().expect("the full vehicle takes it");
    s.tire.relaxation.lateral_length = Some(-0.3);
    let e = s.resolve().unwrap_err().to_string();
    assert!(e.contains("tire.relaxation.lateral_length") && e.contains("-0.3"), "{e}");
}

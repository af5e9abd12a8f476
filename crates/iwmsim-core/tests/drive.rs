//! Tests of the drive (docs/MODEL.md §13): the SRM motoring at cruise and in an acceleration,
//! the speed loop against the road load in closed form, the energy balance, the sign of the
//! motoring torque, the UEMF without eccentricity, and traction control on snow.

#![allow(clippy::field_reassign_with_default)]

use iwmsim_core::motor::srm::drive::{PAPER_MOTORING_TABLE, window_torque};
use iwmsim_core::motor::srm::*;
use iwmsim_core::motor::{MotorConfig, MotorMode};
use iwmsim_core::units::{G, kmh_to_ms};
use iwmsim_core::*;

mod common;

/// The traction-rated preset: the paper's machine at ten times its torque.
const TRACTION: &str = include_str!("../../../scenarios/traction-8-6.toml");

fn traction() -> Scenario {
    toml::from_str(TRACTION).unwrap()
}

fn cruise(mut s: Scenario, speed_kmh: f64, duration_s: f64) -> Scenario {
    s.manoeuvre = Manoeuvre::Cruise { speed_kmh, duration_s: Some(duration_s), distance_m: None, lead_in_s: 0.5 };
    s
}

/// (F_roll + F_air + M g sin α) R_e at speed `v` \[m/s\]: the road load torque in closed form
/// (the mean tire load is the static one, F_z0 = M g cos α).
fn road_load(s: &Scenario, v: f64) -> f64 {
    let sim = s.build().unwrap();
    let mass = sim.body().mass();
    let alpha = s.road.slope_deg.to_radians();
    let a = &s.aero;
    let f = s.tire.rolling_resistance * mass * G * alpha.cos() + 0.5 * a.rho * a.cd * a.area * v * v + mass * G * alpha.sin();
    f * s.quarter_car.r_e
}

fn run(s: &Scenario) -> (Outcome, Vec<Sample>) {
    let mut rec = VecRecorder::default();
    let o = s.build().unwrap().run(&mut rec).unwrap();
    (o, rec.samples)
}

/// A cruise at 60 km/h on ISO-A holds the speed within ±0.5 km/h after 2 s, with the paper's
/// machine driving (and no warning); `idle` keeps the prescribed speed with the motor off.
#[test]
fn a_driven_cruise_holds_60_kmh_on_iso_a() {
    let s = cruise(Scenario::default(), 60.0, 6.0);
    let (o, samples) = run(&s);
    assert_eq!(o.stop, StopReason::WindowComplete);
    assert!(o.warnings.is_empty(), "{:?}", o.warnings);
    let v_star = kmh_to_ms(60.0);
    let worst = samples.iter().filter(|x| x.t >= 2.0).map(|x| (x.body.v - v_star).abs()).fold(0.0, f64::max);
    assert!(worst * 3.6 <= 0.5, "speed error {} km/h after 2 s", worst * 3.6);
    assert!(o.metrics.corner().motor_torque_mean_n_m > 20.0, "the motor drives: {}", o.metrics.corner().motor_torque_mean_n_m);
    assert!(samples.iter().any(|x| x.corner().inputs.motor_torque_cmd > 0.0));

    let mut idle = s.clone();
    idle.motor.mode = MotorMode::Idle;
    let (oi, si) = run(&idle);
    assert!(si.iter().all(|x| x.body.v == v_star), "idle: the speed is prescribed");
    assert_eq!((oi.metrics.corner().motor_torque_mean_n_m, oi.metrics.corner().bus_energy_j.unwrap()), (0.0, 0.0));
    assert_eq!(oi.metrics.corner().drive_saturated_s, None);
}

/// At steady state the mean motor torque is the road load (F_aero + F_roll + m g sin α)·R_e
/// within 2 %, on flat ground and on a 3 % slope (the traction preset: the paper's machine
/// cannot climb it), and with the paper's machine on the flat.
#[test]
fn the_mean_torque_matches_the_road_load_flat_and_on_a_3_percent_slope() {
    let grade = 0.03f64.atan().to_degrees();
    for (name, base, slope) in
        [("paper, flat", Scenario::default(), 0.0), ("traction, flat", traction(), 0.0), ("traction, 3 %", traction(), grade)]
    {
        let mut s = cruise(base, 60.0, 6.0);
        s.road.slope_deg = slope;
        let (o, samples) = run(&s);
        // The steady state: the last 4 s, by the recorded samples' trapezoid.
        let tail: Vec<&Sample> = samples.iter().filter(|x| x.t >= 2.0).collect();
        let mut area = 0.0;
        for w in tail.windows(2) {
            area += 0.5 * (w[0].corner().outputs.motor.torque + w[1].corner().outputs.motor.torque) * (w[1].t - w[0].t);
        }
        let mean = area / (tail.last().unwrap().t - tail[0].t);
        let load = road_load(&s, kmh_to_ms(60.0));
        assert!((mean / load - 1.0).abs() < 0.02, "{name}: mean torque {mean} vs road load {load}");
        // The whole window's mean too (the metric), which includes the first seconds.
        assert!(
            (o.metrics.corner().motor_torque_mean_n_m / load - 1.0).abs() < 0.02,
            "{name}: {}",
            o.metrics.corner().motor_torque_mean_n_m
        );
        assert!(o.warnings.is_empty(), "{name}: {:?}", o.warnings);
    }
}

/// Downhill the drive regenerates: the mean torque is the (negative) road load within 2 % and
/// energy returns to the bus.
#[test]
fn downhill_the_drive_regenerates() {
    let mut s = cruise(traction(), 60.0, 6.0);
    s.road.slope_deg = -(0.03f64.atan().to_degrees());
    let (o, _) = run(&s);
    let load = road_load(&s, kmh_to_ms(60.0));
    assert!(load < 0.0);
    assert!((o.metrics.corner().motor_torque_mean_n_m / load - 1.0).abs() < 0.02, "{} vs {load}", o.metrics.corner().motor_torque_mean_n_m);
    assert!(o.metrics.corner().bus_energy_j.unwrap() < 0.0 && o.metrics.corner().motor_work_j < 0.0);
    let eta = o.metrics.corner().motor_efficiency.unwrap();
    assert!(eta > 0.5 && eta < 1.0, "{eta}");
}

/// The energy balance closes: bus energy = mechanical work + copper loss + the change of the
/// stored magnetic energy, within 1e-3 relative, for both integrators, at cruise and in an
/// acceleration; the efficiency is below 1 (and plausible).
#[test]
fn the_energy_balance_closes_and_the_efficiency_is_below_one() {
    let mut acc = traction();
    acc.manoeuvre = Manoeuvre::Acceleration { speed_kmh: 20.0, target_speed_kmh: 60.0, torque: None, lead_in_s: 0.2 };
    for (name, base) in [("paper cruise", cruise(Scenario::default(), 60.0, 3.0)), ("traction acceleration", acc)] {
        for integrator in [Integrator::Multirate, Integrator::Reference] {
            let mut s = base.clone();
            s.simulation.integrator = integrator;
            let o = s.build().unwrap().run(&mut NoRecorder).unwrap();
            let m = &o.metrics;
            let residual = m.corner().bus_energy_j.unwrap()
                - m.corner().motor_work_j
                - m.corner().copper_loss_j.unwrap()
                - m.corner().magnetic_energy_change_j.unwrap();
            assert!(
                residual.abs() <= 1e-3 * m.corner().bus_energy_j.unwrap().abs(),
                "{name} {integrator:?}: residual {residual} of {:?}",
                m.corner().bus_energy_j
            );
            assert!(m.corner().bus_energy_j.unwrap() > 0.0 && m.corner().motor_work_j > 0.0 && m.corner().copper_loss_j.unwrap() > 0.0);
            let eta = m.corner().motor_efficiency.unwrap();
            assert!(eta < 1.0 && eta > 0.6, "{name} {integrator:?}: efficiency {eta}");
            assert_eq!(eta, m.corner().motor_work_j / m.corner().bus_energy_j.unwrap());
            let wh_km = m.vehicle.energy_per_km_wh.unwrap();
            assert!((wh_km - m.corner().bus_energy_j.unwrap() / 3.6 / m.vehicle.window_distance_m).abs() <= 1e-12 * wh_km, "{wh_km}");
        }
    }
}

/// The static motoring torque has the sign of the rotation: every window of the default table
/// gives a positive mean static torque at every current (and the braking window a negative
/// one), and at constant forward speed the chopped motoring torque is positive.
#[test]
fn the_static_motoring_torque_has_the_sign_of_rotation() {
    let m = MotorConfig::default();
    let srm = Srm::new(&m.srm, Default::default(), m.longitudinal_uemf);
    let pitch = srm.topology.pole_pitch;
    let braking = normalised_window(m.control.window(&srm.topology), pitch);
    for &(kmh, on, off) in &PAPER_MOTORING_TABLE {
        let w = normalised_window((on.to_radians(), off.to_radians()), pitch);
        for i in [2.0, 10.0, 23.0, 30.0] {
            assert!(window_torque(&srm, w, i) > 0.0, "{kmh} km/h window ({on}, {off}) at {i} A");
            assert!(window_torque(&srm, braking, i) < 0.0, "braking window at {i} A");
        }
        let c = ChoppingParams { theta_on_deg: Some(on), theta_off_deg: Some(off), ..m.control };
        let omega = kmh_to_ms(kmh) / 0.316;
        let t = iwmsim_core::analysis::constant_speed_torque(&srm, &c, omega, 1e-5, 2, 3, iwmsim_core::Integrator::Reference);
        assert!(t.mean > 5.0, "{kmh} km/h: chopped motoring torque {}", t.mean);
    }
}

/// The default table's window at 60 km/h is a local optimum of the mean torque at 23 A: moving
/// either angle by 2° gives less (the measurement the table records, docs/MODEL.md §13).
#[test]
fn the_default_motoring_window_is_the_measured_optimum() {
    let m = MotorConfig::default();
    let srm = Srm::new(&m.srm, Default::default(), m.longitudinal_uemf);
    let omega = kmh_to_ms(60.0) / 0.316;
    let (_, on, off) = PAPER_MOTORING_TABLE[2];
    let torque = |on: f64, off: f64| {
        let c = ChoppingParams { theta_on_deg: Some(on), theta_off_deg: Some(off), ..m.control };
        iwmsim_core::analysis::constant_speed_torque(&srm, &c, omega, 1e-5, 3, 4, iwmsim_core::Integrator::Reference).mean
    };
    let best = torque(on, off);
    for (a, b) in [(on - 2.0, off), (on + 2.0, off), (on, off - 2.0), (on, off + 2.0)] {
        assert!(torque(a, b) < best, "({a}, {b}) beats the table's ({on}, {off}): {} vs {best}", torque(a, b));
    }
}

/// Without eccentricity the vertical UEMF is zero (exactly: every term carries ε_y), while
/// the motor drives; with the suspension's dynamic eccentricity it is not.
#[test]
fn without_eccentricity_the_vertical_uemf_is_zero() {
    let mut s = cruise(Scenario::default(), 60.0, 2.0);
    s.motor.eccentricity.dynamic_y = false;
    let o = s.build().unwrap().run(&mut NoRecorder).unwrap();
    assert_eq!((o.metrics.corner().uemf_vertical_rms_n, o.metrics.corner().uemf_vertical_peak_n), (0.0, 0.0));
    assert!(o.metrics.corner().motor_torque_mean_n_m > 20.0);
    let with = cruise(Scenario::default(), 60.0, 2.0).build().unwrap().run(&mut NoRecorder).unwrap();
    assert!(with.metrics.corner().uemf_vertical_rms_n > 10.0, "{}", with.metrics.corner().uemf_vertical_rms_n);
}

/// An acceleration from 20 to 60 km/h on snow with the traction preset at full torque: traction
/// control keeps the spin bounded near its target and the car reaches 60 km/h; without it the
/// wheel spins up (the test can fail).
#[test]
fn traction_control_bounds_the_spin_on_snow() {
    let mut s = traction();
    s.road.surface = "snow".into();
    s.manoeuvre = Manoeuvre::Acceleration { speed_kmh: 20.0, target_speed_kmh: 60.0, torque: None, lead_in_s: 0.2 };
    let (o, samples) = run(&s);
    assert_eq!(o.stop, StopReason::TargetReached);
    assert!(o.warnings.is_empty(), "full torque stays within the fitted current: {:?}", o.warnings);
    let target = s.resolve().unwrap().motor.drive.tc_target_slip.unwrap();
    assert!(o.metrics.corner().peak_spin < 2.0 * target, "peak spin {} vs target {target}", o.metrics.corner().peak_spin);
    let t = o.metrics.vehicle.acceleration_time_s.unwrap();
    // Bounded by the friction limit: no faster than μ_p g (the drive cannot beat the tire).
    let mu_p = s.resolve().unwrap().friction().peak_mu(0.0);
    assert!(o.metrics.vehicle.mean_acceleration_m_s2.unwrap() < mu_p * G, "{:?}", o.metrics.vehicle.mean_acceleration_m_s2);
    assert!(t > 0.0 && samples.iter().all(|x| x.corner().outputs.slip > -2.0 * target));
    let mut off = s.clone();
    off.motor.drive.traction_control = false;
    let o_off = off.build().unwrap().run(&mut NoRecorder).unwrap();
    assert!(o_off.metrics.corner().peak_spin > 0.5, "without traction control the wheel spins: {}", o_off.metrics.corner().peak_spin);
    assert!(o_off.metrics.vehicle.acceleration_time_s.unwrap() > t, "spinning is slower");
}

/// A cruise the machine cannot hold is flagged: the paper's machine at 100 km/h.
#[test]
fn a_cruise_the_machine_cannot_hold_is_flagged() {
    let mut s = cruise(Scenario::default(), 100.0, 2.0);
    s.motor.eccentricity.dynamic_y = false;
    let o = s.build().unwrap().run(&mut NoRecorder).unwrap();
    assert!(o.warnings.iter().any(|w| w.code() == "drive_saturated"), "{:?}", o.warnings);
    assert!(o.metrics.vehicle.min_speed_m_s < kmh_to_ms(99.7), "{}", o.metrics.vehicle.min_speed_m_s * 3.6);
}

/// The multirate integrator reproduces the reference on a driven cruise's headline metrics.
#[test]
fn the_multirate_integrator_reproduces_a_driven_cruise() {
    let base = cruise(Scenario::default(), 40.0, 2.0);
    let mut r = base.clone();
    r.simulation.integrator = Integrator::Reference;
    let (a, b) = (base.build().unwrap().run(&mut NoRecorder).unwrap(), r.build().unwrap().run(&mut NoRecorder).unwrap());
    for (what, x, y, tol) in [
        ("mean torque", a.metrics.corner().motor_torque_mean_n_m, b.metrics.corner().motor_torque_mean_n_m, 2e-3),
        ("bus energy", a.metrics.corner().bus_energy_j.unwrap(), b.metrics.corner().bus_energy_j.unwrap(), 2e-3),
        ("SMA RMS", a.metrics.vehicle.sma_rms_m_s2, b.metrics.vehicle.sma_rms_m_s2, 2e-3),
        ("F_uv RMS", a.metrics.corner().uemf_vertical_rms_n, b.metrics.corner().uemf_vertical_rms_n, 1e-2),
        ("distance", a.metrics.vehicle.window_distance_m, b.metrics.vehicle.window_distance_m, 1e-5),
    ] {
        assert!((x / y - 1.0).abs() < tol, "{what}: multirate {x} vs reference {y}");
    }
    // Determinism: a second run is the same to the bit.
    let again = base.build().unwrap().run(&mut NoRecorder).unwrap();
    assert_eq!(format!("{:?}", again.metrics), format!("{:?}", a.metrics));
}

/// Bad drive input gets a named error.
#[test]
fn bad_drive_input_is_named() {
    let err = |s: &Scenario| s.resolve().and_then(|r| r.build()).unwrap_err().to_string();
    let mut s = Scenario::default();
    s.manoeuvre = Manoeuvre::Acceleration { speed_kmh: 60.0, target_speed_kmh: 40.0, torque: None, lead_in_s: 0.0 };
    assert!(err(&s).contains("manoeuvre.target_speed_kmh"), "{}", err(&s));
    s.manoeuvre = Manoeuvre::Acceleration { speed_kmh: 20.0, target_speed_kmh: 40.0, torque: None, lead_in_s: 0.0 };
    s.motor.enabled = false;
    assert!(err(&s).contains("motor.enabled"), "{}", err(&s));
    let mut s = Scenario::default();
    s.motor.drive.angle_table = Some(vec![AnglePoint { speed_kmh: 10.0, theta_on_deg: -40.0, theta_off_deg: 20.0 }]);
    let e = err(&s);
    assert!(e.contains("motor.drive.angle_table[0].theta_on_deg") && e.contains("-40"), "{e}");
    s.motor.drive.angle_table = Some(vec![
        AnglePoint { speed_kmh: 30.0, theta_on_deg: 0.0, theta_off_deg: 20.0 },
        AnglePoint { speed_kmh: 20.0, theta_on_deg: 0.0, theta_off_deg: 20.0 },
    ]);
    assert!(err(&s).contains("motor.drive.angle_table[1].speed_kmh"), "{}", err(&s));
}

/// The traction preset is the paper's machine rescaled by its rule (docs/MODEL.md §13): flux × a
/// = 4 and current × b = 2.5 (ψ′(i′) = a ψ(i′/b)), bus × a, resistance and L_u × a/b, the bearing
/// stiffness and damping × a·b, everything else the paper's; its static torque is a·b times the
/// paper's at b times the current, and its static UEMF stability ratio is the paper's.
#[test]
fn the_traction_preset_is_the_paper_machine_rescaled() {
    let (a, b) = (4.0, 2.5);
    let (paper, t) = (Scenario::default(), traction());
    let close = |x: f64, y: f64| (x - y).abs() <= 1e-12 * y.abs();
    let (p, m) = (&paper.motor, &t.motor);
    assert!(close(m.srm.resistance, p.srm.resistance * a / b) && close(m.srm.dc_voltage, p.srm.dc_voltage * a));
    assert!(close(m.control.current_limit, p.control.current_limit * b) && close(m.control.hysteresis_band, p.control.hysteresis_band * b));
    for (x, y) in [
        (t.suspension.traditional.k_sa, paper.suspension.traditional.k_sa),
        (t.suspension.traditional.c_sa, paper.suspension.traditional.c_sa),
        (t.suspension.dvas.k_b, paper.suspension.dvas.k_b),
        (t.suspension.dvas.c_b, paper.suspension.dvas.c_b),
    ] {
        assert!(close(x, a * b * y), "bearing {x} vs {y}");
    }
    common::assert_rescaled_flux("traction-8-6", &m.srm.magnetics, &p.srm.magnetics, a, b);
    // Everything else is the paper's: the scenario with these figures put back is the default.
    let mut back = t.clone();
    back.motor.srm = p.srm.clone();
    back.motor.control = p.control;
    back.suspension = paper.suspension;
    back.name = paper.name.clone();
    back.description = paper.description.clone();
    assert_eq!(back, paper);
    // The consequences: a·b times the torque at b times the current, the same stability ratio.
    let (sp, st) = (Srm::new(&p.srm, Default::default(), p.longitudinal_uemf), Srm::new(&m.srm, Default::default(), m.longitudinal_uemf));
    let w = normalised_window((0.0, 26f64.to_radians()), sp.topology.pole_pitch);
    for i in [5.0, 15.0, 25.0] {
        let (tp, tt) = (window_torque(&sp, w, i), window_torque(&st, w, b * i));
        assert!((tt / (a * b * tp) - 1.0).abs() < 1e-9, "{i} A: {tt} vs {}", a * b * tp);
    }
    let ratio = |s: &Scenario| s.build().unwrap().uemf_stability_ratio().unwrap();
    assert!((ratio(&t) / ratio(&paper) - 1.0).abs() < 1e-9);
}

/// A torque demand from outside (the stepping API's `motor_torque_demand`, a co-simulated
/// vehicle controller) replaces the speed loop while set: the held command is the demand, the
/// motor delivers it, and the car speeds up as the longitudinal balance says,
/// `(M + J/R_e²) Δv = ∫ (T_m/R_e − F_load(v)) dt`. Released, the speed loop takes over without a
/// bump (its integral tracked the demand) and brings the speed back.
#[test]
fn an_external_torque_demand_replaces_the_speed_loop_and_hands_back_bumplessly() {
    let s = cruise(Scenario::default(), 40.0, 10.0);
    let sim = s.build().unwrap();
    let (mass, r_e, j) = (sim.body().mass(), s.quarter_car.r_e, s.quarter_car.j_wheel);
    let mut st = sim.start();
    st.advance_to(1.0, &mut NoRecorder).unwrap();
    let t_load = road_load(&s, kmh_to_ms(40.0));
    let demand = t_load + 8.0;
    st.set_inputs(ExternalInputs { motor_torque_demand: Some(demand), ..Default::default() }).unwrap();
    let (v_start, dt) = (st.state().body.v, 1e-3);
    let (mut impulse, mut torque, mut steps) = (0.0, 0.0, 0);
    for k in 1..=3000 {
        let before = st.sample();
        st.advance_to(1.0 + k as f64 * dt, &mut NoRecorder).unwrap();
        let after = st.sample();
        if k > 1 {
            assert_eq!(after.corner().inputs.motor_torque_cmd, demand, "the held command is the demand");
        }
        // The trapezoid of the recorded outputs at 1 ms (the ripple averages out over a pole pitch).
        let f = |x: &Sample| x.corner().outputs.motor.torque / r_e - x.corner().outputs.f_roll - x.body_outputs.f_air;
        impulse += 0.5 * (f(&before) + f(&after)) * dt;
        torque += 0.5 * (before.corner().outputs.motor.torque + after.corner().outputs.motor.torque) * dt;
        steps += 1;
    }
    let mean = torque / (steps as f64 * dt);
    assert!((mean / demand - 1.0).abs() < 0.05, "delivered {mean} N*m against the demand {demand}");
    let dv = st.state().body.v - v_start;
    let expected = impulse / (mass + j / (r_e * r_e));
    assert!(dv > 0.1 && (dv / expected - 1.0).abs() < 0.01, "Δv {dv} m/s against {expected} from the balance");

    st.set_inputs(ExternalInputs::default()).unwrap();
    st.advance_to(4.0 + dt, &mut NoRecorder).unwrap();
    let first = st.sample().corner().inputs.motor_torque_cmd;
    assert!((first - demand).abs() < 1.0, "bumpless: {first} N*m just after the hand-back, {demand} before");
    st.advance_to(10.0, &mut NoRecorder).unwrap();
    assert!(
        (st.state().body.v - kmh_to_ms(40.0)).abs() * 3.6 < 0.5,
        "the speed loop brings the speed back: {} km/h",
        st.state().body.v * 3.6
    );
    // A demand that is not a number is refused and names the input.
    let e = st.set_inputs(ExternalInputs { motor_torque_demand: Some(f64::NAN), ..Default::default() }).unwrap_err();
    assert!(e.to_string().contains("inputs.motor_torque_demand"), "{e}");
}

/// A driven cruise with static ε_x = 0.4 in the `paper` path: F_ul pushes the car and does most
/// of the propulsion work, which is flagged (`uemf_propulsion`); with F_ul internal, or without
/// ε_x, there is no such work and no flag. With F_ul internal, ε_x does not reach the ride or the
/// energy at all (Eq. 15–16 give F_uv from ε_y only): the metrics but F_ul's are bit-identical.
#[test]
fn uemf_propulsion_at_a_driven_cruise_is_flagged() {
    let base = cruise(Scenario::default(), 60.0, 2.0);
    let with = |x: f64, path: LongitudinalUemf| {
        let mut s = base.clone();
        s.motor.eccentricity.static_x = x;
        s.motor.longitudinal_uemf = path;
        s.build().unwrap().run(&mut NoRecorder).unwrap()
    };
    let flagged = |o: &Outcome| o.warnings.iter().any(|w| w.code() == "uemf_propulsion");
    let paper = with(0.4, LongitudinalUemf::Paper);
    assert!(flagged(&paper), "{:?}", paper.warnings);
    let (w_ul, w_m) = (paper.metrics.corner().uemf_longitudinal_work_j, paper.metrics.corner().motor_work_j);
    assert!(w_ul > 0.8 * (w_ul + w_m), "F_ul carries the road load: {w_ul} J against the motor's {w_m} J");
    let none = with(0.4, LongitudinalUemf::None);
    let zero = with(0.0, LongitudinalUemf::None);
    assert!(!flagged(&none) && !flagged(&with(0.0, LongitudinalUemf::Paper)));
    assert_eq!(none.metrics.corner().uemf_longitudinal_work_j, 0.0);
    let (a, b) = (&none.metrics, &zero.metrics);
    assert!(a.corner().uemf_longitudinal_rms_n > 500.0 && b.corner().uemf_longitudinal_rms_n == 0.0);
    for (name, x, y) in [
        ("sma", a.vehicle.sma_rms_m_s2, b.vehicle.sma_rms_m_s2),
        ("f_uv", a.corner().uemf_vertical_rms_n, b.corner().uemf_vertical_rms_n),
        ("bearing", a.corner().bearing_force_rms_n, b.corner().bearing_force_rms_n),
        ("bus", a.corner().bus_energy_j.unwrap(), b.corner().bus_energy_j.unwrap()),
    ] {
        assert_eq!(x, y, "{name}: ε_x reaches it");
    }
}

/// An acceleration up a 30° climb the paper's machine cannot take: the car rolls backwards, and
/// the outcome says so (`rolled_back`), rather than reporting the run as an acceleration. The
/// same acceleration on the flat is not flagged.
#[test]
fn a_climb_that_rolls_backwards_is_flagged() {
    let mut s = Scenario::default();
    s.manoeuvre = Manoeuvre::Acceleration { speed_kmh: 20.0, target_speed_kmh: 40.0, torque: None, lead_in_s: 0.0 };
    s.simulation.t_max = 3.0;
    let flat = s.build().unwrap().run(&mut NoRecorder).unwrap();
    assert!(flat.warnings.iter().all(|w| w.code() != "rolled_back"), "{:?}", flat.warnings);
    s.road.slope_deg = 30.0;
    let o = s.build().unwrap().run(&mut NoRecorder).unwrap();
    assert!(o.metrics.vehicle.min_speed_m_s < -0.05, "{}", o.metrics.vehicle.min_speed_m_s);
    let w = o.warnings.iter().find(|w| w.code() == "rolled_back").expect("flagged");
    assert!(w.to_string().contains("rolled backwards"), "{w}");
}

/// An acceleration pulls away from walking pace: below the regenerative cut-off (1.5 m/s,
/// 5.4 km/h) a motoring command still excites the machine (the cut-off is a braking rule), so
/// the traction preset reaches 20 km/h from 3 km/h, its torque positive from the first
/// samples; the same run's braking chopper keeps the cut-off.
#[test]
fn an_acceleration_pulls_away_below_the_regenerative_cut_off() {
    for start_kmh in [1.0, 3.0, 5.0] {
        let mut s = traction();
        s.manoeuvre = Manoeuvre::Acceleration { speed_kmh: start_kmh, target_speed_kmh: 20.0, torque: None, lead_in_s: 0.0 };
        s.simulation.t_max = 10.0;
        let (o, samples) = run(&s);
        assert_eq!(o.stop, StopReason::TargetReached, "from {start_kmh} km/h: {:?}", o.warnings);
        assert!(o.warnings.is_empty(), "{:?}", o.warnings);
        let early: Vec<&Sample> = samples.iter().filter(|x| x.t > 0.05 && x.t < 0.2).collect();
        assert!(
            !early.is_empty() && early.iter().all(|x| x.corner().outputs.motor.torque > 0.0),
            "from {start_kmh} km/h the motor drives at once"
        );
        assert!(o.metrics.vehicle.min_speed_m_s >= kmh_to_ms(start_kmh) - 0.01, "{}", o.metrics.vehicle.min_speed_m_s);
    }
}

/// A descent the regeneration cannot hold is flagged as a saturated drive: a 60 km/h cruise on
/// a −20° slope, where the slope's pull (m g sin 20° R_e ≈ 330 N·m on the quarter car) is far
/// past the paper machine's generating limit. The time at the limit is counted in
/// `drive_saturated_s`, and the warning names the generating limit and the speed it rose to.
#[test]
fn a_descent_past_the_regenerative_limit_is_flagged() {
    let mut s = cruise(Scenario::default(), 60.0, 2.0);
    s.road.slope_deg = -20.0;
    let o = s.build().unwrap().run(&mut NoRecorder).unwrap();
    assert!(o.metrics.vehicle.peak_speed_m_s > kmh_to_ms(62.0), "{}", o.metrics.vehicle.peak_speed_m_s * 3.6);
    let saturated = o.metrics.corner().drive_saturated_s.unwrap();
    assert!(saturated > 1.5, "pinned at the limit for most of the 2 s: {saturated}");
    let w = o.warnings.iter().find(|w| w.code() == "drive_saturated").expect("flagged");
    assert!(w.to_string().contains("generating") && w.to_string().contains("rose to"), "{w}");
}

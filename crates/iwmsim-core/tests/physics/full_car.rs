//! The full vehicle (`vehicle.kind = "full"`): its reduction to the quarter car, its roll
//! stiffness and frequency, the steady-state cornering of the linear bicycle model and the
//! lateral load transfer, each against a closed form; the yaw of a split-μ stop; the multirate
//! integrator against the reference; the path-following driver; each corner's own sections; and
//! its refusal of a geometry that cannot stand.

use iwmsim_core::plant::{Inputs, Plant, PlantState};
use iwmsim_core::road::ProfileSpec;
use iwmsim_core::suspension::Structure;
use iwmsim_core::units::G;
use iwmsim_core::*;

use super::{each_corner_is_the_quarter_cars, on_magic_formula, record, shipped_tyre};

fn full(s: &mut Scenario, edit: impl FnOnce(&mut FullCar)) {
    let mut f = FullCar::default();
    edit(&mut f);
    s.vehicle = VehicleConfig::Full(f);
    s.simulation.integrator = Integrator::Reference;
}

/// With its pitch and roll locked, straight ahead on a flat road, the centre of mass midway and
/// the machines' UEMF and eccentricity on, each of the four corners is the quarter car's: its
/// states and outputs at every sample within 1e-9 of the quarter car's (relative to the
/// channel's largest magnitude over the run), for both structures; the car neither yaws nor
/// drifts sideways. The same on the Magic Formula tyre (DVAS): straight ahead its combined slip
/// is its pure longitudinal curve.
#[test]
fn a_full_car_with_pitch_and_roll_locked_is_four_quarter_cars() {
    for (structure, tyre) in [(Structure::Traditional, None), (Structure::Dvas, None), (Structure::Dvas, Some("burckhardt-dry-asphalt"))] {
        let mut q = Scenario::default();
        if let Some(name) = tyre {
            on_magic_formula(&mut q, name);
        }
        q.suspension.structure = structure;
        q.simulation.integrator = Integrator::Reference;
        q.road.profile = ProfileSpec::Flat;
        q.motor.eccentricity.static_x = 0.4;
        q.manoeuvre = Manoeuvre::EmergencyBraking { speed_kmh: 60.0, lead_in_s: 0.3 };
        let mut f = q.clone();
        full(&mut f, |f| {
            f.lock_pitch = true;
            f.lock_roll = true;
        });
        let (_, fo, fs) = each_corner_is_the_quarter_cars(&q, &f, 4, &format!("{structure:?}, {tyre:?}"));
        for y in &fs {
            assert_eq!((y.body.theta, y.body.phi, y.body.r, y.body.vy, y.body.gy), (0.0, 0.0, 0.0, 0.0, 0.0), "locked, straight");
            assert!(y.corners.iter().all(|c| c.outputs.f_y == 0.0), "no lateral force");
        }
        assert_eq!(fo.metrics.vehicle.lateral_deviation_m, Some(0.0));
    }
}

/// The body's roll stiffness, its unsprung masses held, is the springs' and the bars' closed
/// form, K_φ = Σ_axles (k_s t² / 2 + K_bar), and its roll frequency √(K_φ / I_x): the plant's
/// roll acceleration per roll angle taken numerically with every corner's states held, within
/// 1e-6 (the plant is linear in the roll there). Checked with and without anti-roll bars and
/// with unequal tracks.
#[test]
fn the_roll_frequency_is_the_springs_and_bars_closed_form() {
    for (bar_f, bar_r, t_f, t_r) in [(0.0, 0.0, 1.55, 1.55), (40e3, 20e3, 1.55, 1.55), (25e3, 8e3, 1.60, 1.50)] {
        let mut s = Scenario::default();
        s.road.profile = ProfileSpec::Flat;
        s.motor.enabled = false;
        full(&mut s, |f| {
            if bar_f != 40e3 {
                f.anti_roll_front = bar_f;
                f.anti_roll_rear = bar_r;
            }
            f.track_front = t_f;
            f.track_rear = t_r;
            f.cg_to_front = Some(1.2);
        });
        let resolved = s.resolve().unwrap();
        let VehicleConfig::Full(car) = &resolved.vehicle else { unreachable!() };
        let i_x = car.roll_inertia.unwrap();
        assert!((i_x - 4.0 * s.quarter_car.m_b * (0.4 * 0.5 * (t_f + t_r)).powi(2)).abs() < 1e-9 * i_x, "the default I_x");
        let sim = resolved.build().unwrap();
        let c = sim.corners();
        let mut plant = Plant::new(sim.body().clone(), [c[0].clone(), c[1].clone(), c[2].clone(), c[3].clone()]);
        let s0: PlantState<4> = plant.initial_state(20.0);
        let u = [Inputs { hold_speed: true, ..Inputs::default() }; 4];
        let roll_accel = |st: &PlantState<4>| {
            let mut ds = PlantState::default();
            plant.derivative(st, &u, &mut ds);
            ds.body.p
        };
        let step = 1e-6;
        let mut st = s0;
        st.body.phi += step;
        let k_over_i = -(roll_accel(&st) - roll_accel(&s0)) / step;
        let k_s = s.quarter_car.k_s;
        let closed = (k_s * t_f * t_f / 2.0 + bar_f + k_s * t_r * t_r / 2.0 + bar_r) / i_x;
        assert!((k_over_i - closed).abs() < 1e-6 * closed, "plant {k_over_i} vs closed form {closed} (1/s²)");
        let f_roll = closed.sqrt() / std::f64::consts::TAU;
        assert!(f_roll > 1.0 && f_roll < 3.0, "a car's roll frequency: {f_roll} Hz");
        if bar_f == 40e3 {
            assert_eq!((car.anti_roll_front, car.anti_roll_rear), (40e3, 20e3), "the default bars");
        }
        plant.ensure_roads(1.0);
    }
}

/// Steady-state cornering at constant speed (the speed held, the wheels rolling freely) with a
/// small steering angle, a_y ≈ 0.007 g: the understeer gradient K = (δ − L r / u) / a_y of the
/// run matches the linear bicycle model's closed form K = m_f / C_f − m_r / C_r from the same
/// axle cornering stiffnesses C = k_y (dμ/ds)(0) F_z,axle (Burckhardt's slope at zero slip,
/// c1 c2 − c3, times the ellipse ratio) within 2 %. The front tyres' ellipse ratio is 0.85, the
/// rear's 1, so that the car understeers (with load-proportional stiffnesses and equal ratios
/// the bicycle model is neutral); the run gives 0.7 %, the tyre curve's own bend at this slip
/// (Burckhardt's dry asphalt has lost 0.3 % of its slope). The lateral load transfer over both
/// axles matches the moment of the lateral acceleration about the ground, Σ ΔF_z t/2 = a_y (m_s h
/// + Σ m_u R), within 1 % (the run: 1e-7).
#[test]
fn steady_cornering_matches_the_bicycle_model() {
    let mut s = Scenario::default();
    s.tire.rolling_resistance = 0.0;
    let front_ratio = 0.85;
    let front = iwmsim_core::plant::TireParams { lateral_ratio: front_ratio, rolling_resistance: 0.0, ..Default::default() };
    let (s, last, k_run) = steady_left_turn(s, front);
    // The closed form from the parameters.
    let sim = s.build().unwrap();
    let corners = sim.corners();
    let b = iwmsim_core::tire::Burckhardt { c1: 1.28, c2: 23.99, c3: 0.52 };
    let slope = b.c1 * b.c2 - b.c3;
    let load = |c: usize| corners[c].static_load();
    let (f_zf, f_zr) = (load(0) + load(1), load(2) + load(3));
    let (c_f, c_r) = (front_ratio * slope * f_zf, slope * f_zr);
    assert_understeer(k_run, f_zf / c_f / G - f_zr / c_r / G);
    // Lateral load transfer: a left turn loads the right wheels; each axle's half difference
    // times its track.
    let t = 1.55;
    let moved: f64 = [(0, 1), (2, 3)]
        .iter()
        .map(|&(left, right)| 0.5 * (last.corners[right].outputs.vertical.f_z - last.corners[left].outputs.vertical.f_z) * t)
        .sum();
    let m_s = sim.body().sprung_mass();
    let m_u: f64 = corners.iter().map(|c| c.suspension().unsprung_masses().iter().sum::<f64>()).sum();
    let expected = last.body_outputs.lateral_accel * (m_s * STEADY_TURN.2 + m_u * corners[0].r_e());
    assert!((moved - expected).abs() < 0.01 * expected, "lateral load transfer {moved} vs {expected} N·m");
    assert!(last.body.phi > 0.0, "the body rolls out of the turn, left side up: {}", last.body.phi);
}

/// The steady turn's wheelbase L, centre of mass a behind the front axle, its height h and the
/// steering angle δ \[m, m, m, °\], and the held speed u \[m/s\].
const STEADY_TURN: (f64, f64, f64, f64, f64) = (2.7, 1.2, 0.55, 0.03, 20.0);

/// `s` (its tyres set) as the full vehicle of [`STEADY_TURN`] with the front tyres `front`, on a
/// flat road, the machines off, no drag, cruising at the held speed for 6 s: the scenario, its
/// last sample before 5.9 s (asserted steady: the yaw rate within 1e-4 of a second earlier's,
/// a small left turn) and the run's understeer gradient K = (δ − L r / u) / a_y.
fn steady_left_turn(mut s: Scenario, front: iwmsim_core::plant::TireParams) -> (Scenario, Sample, f64) {
    let (l, a, h, delta_deg, u) = STEADY_TURN;
    s.road.profile = ProfileSpec::Flat;
    s.motor.enabled = false;
    s.aero.cd = 0.0;
    s.manoeuvre = Manoeuvre::Cruise { speed_kmh: u * 3.6, duration_s: Some(6.0), distance_m: None, lead_in_s: 0.1 };
    s.simulation.dt = 1e-4;
    s.simulation.output_interval = 1e-2;
    full(&mut s, |f| {
        f.cg_to_front = Some(a);
        f.cg_height = h;
        f.steer_deg = delta_deg;
        f.roads = Tracks::Same;
        f.front.tire = Some(front);
    });
    let (_, samples) = record(&s);
    let last = samples.iter().rev().find(|x| x.t <= 5.9).unwrap().clone();
    let before = samples.iter().rev().find(|x| x.t <= 4.9).unwrap();
    assert!((last.body.r - before.body.r).abs() < 1e-4 * last.body.r.abs(), "steady: r {} vs {}", last.body.r, before.body.r);
    let (r, a_y) = (last.body.r, last.body_outputs.lateral_accel);
    assert!(a_y > 0.05 && a_y < 0.3 * G, "a small left turn: a_y = {a_y}");
    let k_run = (delta_deg.to_radians() - l * r / u) / a_y;
    (s, last, k_run)
}

/// The run's understeer gradient `k_run` against the bicycle model's `k_closed` \[rad/(m/s²)\],
/// within 2 %.
fn assert_understeer(k_run: f64, k_closed: f64) {
    eprintln!("understeer gradient {k_run:.4e} against the bicycle model's {k_closed:.4e} rad/(m/s²)");
    assert!(k_closed > 0.0, "understeer by construction");
    assert!((k_run - k_closed).abs() < 0.02 * k_closed, "understeer gradient {k_run:.4e} vs bicycle {k_closed:.4e} rad/(m/s²)");
}

/// The steady cornering of [`steady_cornering_matches_the_bicycle_model`] on the Magic Formula
/// tyre fitted to dry asphalt (its lateral coefficients, not Burckhardt's ellipse): the
/// understeer gradient matches the bicycle model's closed form within 2 %, the axles' cornering
/// stiffnesses from the file's K_yα (4.E25) at each wheel's static load, upright at the nominal
/// pressure: C = −PKY1 F_z0 sin(PKY4 atan(F_z/(PKY2 F_z0))) LKY per wheel, the front tyres'
/// LKY 0.85 so that the car understeers (the run: 0.7 %).
#[test]
fn steady_cornering_on_the_magic_formula_matches_the_bicycle_model() {
    let mut s = Scenario::default();
    on_magic_formula(&mut s, "burckhardt-dry-asphalt");
    let front_lky = 0.85;
    let mut front = s.tire.clone();
    front.mf.insert("LKY".into(), front_lky);
    let (s, last, k_run) = steady_left_turn(s, front);
    assert!(last.corners.iter().all(|c| c.outputs.f_y > 0.0), "every tyre pushes the car into the left turn");
    let mf = shipped_tyre("burckhardt-dry-asphalt");
    let c = |key: &str| mf[key];
    let f_z0 = c("FNOMIN");
    let k_ya = |f_z: f64, lky: f64| -c("PKY1") * f_z0 * (c("PKY4") * (f_z / (c("PKY2") * f_z0)).atan()).sin() * lky;
    let sim = s.build().unwrap();
    let load = |i: usize| sim.corners()[i].static_load();
    let (c_f, c_r) = (k_ya(load(0), front_lky) + k_ya(load(1), front_lky), k_ya(load(2), 1.0) + k_ya(load(3), 1.0));
    assert_understeer(k_run, (load(0) + load(1)) / G / c_f - (load(2) + load(3)) / G / c_r);
}

/// A split-μ ABS stop, the left wheels on dry asphalt and the right on snow, open loop: the car
/// yaws to the left (the side that brakes harder: the moment of the brake forces about the
/// centre of mass, −Σ y_c F_x,c, is positive), and its stopping distance lies between the two
/// surfaces' straight-line stops.
#[test]
fn a_split_mu_stop_yaws_toward_the_grippier_side_and_stops_between_the_surfaces() {
    let base = |edit: &dyn Fn(&mut FullCar)| {
        let mut s = Scenario::default();
        s.road.profile = ProfileSpec::Flat;
        s.motor.enabled = false;
        s.simulation.dt = 5e-5;
        s.simulation.output_interval = 1e-3;
        s.manoeuvre = Manoeuvre::EmergencyBraking { speed_kmh: 50.0, lead_in_s: 0.1 };
        full(&mut s, |f| {
            f.roads = Tracks::Same;
            edit(f);
        });
        s
    };
    let distance = |s: &Scenario| record(s).0.metrics.vehicle.braking_distance_m.unwrap();
    let dry = distance(&base(&|_| ()));
    let snow = distance(&base(&|f| {
        f.left_surface = Some("snow".into());
        f.right_surface = Some("snow".into());
    }));
    let split = base(&|f| f.right_surface = Some("snow".into()));
    let (out, samples) = record(&split);
    let d = out.metrics.vehicle.braking_distance_m.unwrap();
    assert!(dry < d && d < snow, "split-μ {d} m between dry {dry} m and snow {snow} m");
    // The brake forces' moment and the yaw rate early in the stop.
    let early: Vec<&Sample> = samples.iter().filter(|x| x.t > 0.05 && x.t < 0.3).collect();
    for x in &early {
        let moment: f64 = (0..4).map(|c| -(if c % 2 == 0 { 0.775 } else { -0.775 }) * x.corners[c].outputs.f_x).sum();
        assert!(moment > 0.0, "the brake forces yaw the car left at t = {}", x.t);
    }
    assert!(early.last().unwrap().body.r > 0.0, "the car yaws left: r = {}", early.last().unwrap().body.r);
    assert!(out.metrics.vehicle.peak_yaw_rate_rad_s.unwrap() > 0.0);
    assert!(out.metrics.vehicle.heading_change_rad.unwrap() > 0.0);
}

/// A negative track, a centre of mass outside the wheelbase, an inertia or a bar out of range,
/// and a bad value in a corner's own section are refused with the field named; nothing is
/// built.
#[test]
fn a_full_car_that_cannot_stand_is_refused_by_name() {
    for (edit, field) in [
        (Box::new(|f: &mut FullCar| f.track_front = -1.5) as Box<dyn Fn(&mut FullCar)>, "vehicle.track_front"),
        (Box::new(|f: &mut FullCar| f.track_rear = 0.0), "vehicle.track_rear"),
        (Box::new(|f: &mut FullCar| f.cg_to_front = Some(2.8)), "vehicle.cg_to_front"),
        (Box::new(|f: &mut FullCar| f.roll_inertia = Some(-1.0)), "vehicle.roll_inertia"),
        (Box::new(|f: &mut FullCar| f.anti_roll_rear = -10.0), "vehicle.anti_roll_rear"),
        (Box::new(|f: &mut FullCar| f.steer_deg = 90.0), "vehicle.steer_deg"),
        (
            Box::new(|f: &mut FullCar| {
                f.front_left.quarter_car = Some(iwmsim_core::suspension::QuarterCar { k_s: -5.0, ..Default::default() })
            }),
            "vehicle.front_left.quarter_car.k_s",
        ),
        (Box::new(|f: &mut FullCar| f.right_surface = Some("lava".into())), "vehicle.right_surface"),
    ] {
        let mut s = Scenario::default();
        full(&mut s, edit);
        let e = s.build().unwrap_err().to_string();
        assert!(e.contains(field), "{field}: {e}");
    }
    // A tyre the full vehicle cannot take: longitudinal transient slip (its state holds the
    // lateral relaxation), and Burckhardt's ellipse ratio on a Magic Formula tyre.
    let mut s = Scenario::default();
    on_magic_formula(&mut s, "burckhardt-dry-asphalt");
    s.tire.relaxation.kind = iwmsim_core::tire::relaxation::RelaxationKind::Length;
    s.tire.relaxation.length = Some(0.2);
    full(&mut s, |_| ());
    let e = s.build().unwrap_err().to_string();
    assert!(e.contains("tire.relaxation.kind") && e.contains("\"length\" at the front left corner"), "{e}");
    s.tire.relaxation = Default::default();
    s.tire.lateral_ratio = 0.9;
    let e = s.build().unwrap_err().to_string();
    assert!(e.contains("tire.lateral_ratio") && e.contains("0.9") && e.contains("LKY"), "{e}");
}

/// The multirate integrator (the default) on the full vehicle: each wheel's slip from its own
/// speeds in the wheel's frame, extrapolated over the macro step, and the lateral friction
/// fitted like the longitudinal. Against the reference integrator (RK4 on every state at dt),
/// a stop in a 2° left turn from 30 km/h on an ISO-A road of wet cobblestone, both structures,
/// the UEMF on and the front left motor eccentric (ε_x = 0.4): the braking distance, the peak
/// yaw rate and the lateral deviation within 1e-5, 1e-4 and 1e-4, each corner's UEMF RMS
/// within 5e-4 (relative; the runs give 5.8e-7, 1.1e-5, 1.5e-6 and 5.3e-5 at worst). The same
/// with DVAS on the Magic Formula tyre fitted to wet asphalt, its combined slip the file's
/// (3.4e-8, 4.0e-6, 5.0e-7 and 7.1e-6).
#[test]
fn the_multirate_full_car_tracks_the_reference() {
    for (structure, tyre) in [(Structure::Traditional, None), (Structure::Dvas, None), (Structure::Dvas, Some("burckhardt-wet-asphalt"))] {
        let mut s = Scenario::default();
        s.suspension.structure = structure;
        match tyre {
            Some(name) => on_magic_formula(&mut s, name),
            None => s.road.surface = "wet_cobblestone".into(),
        }
        s.manoeuvre = Manoeuvre::EmergencyBraking { speed_kmh: 30.0, lead_in_s: 0.5 };
        full(&mut s, |f| {
            f.steer_deg = 2.0;
            f.front_left.motor =
                Some(AxleMotor { eccentricity: iwmsim_core::motor::srm::Eccentricity { static_x: 0.4, ..Default::default() } });
        });
        let reference = s.build().unwrap().run(&mut NoRecorder).unwrap();
        s.simulation.integrator = Integrator::Multirate;
        let multirate = s.build().unwrap().run(&mut NoRecorder).unwrap();
        let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
        let (r, m) = (&reference.metrics, &multirate.metrics);
        let d = rel(m.vehicle.braking_distance_m.unwrap(), r.vehicle.braking_distance_m.unwrap());
        let yaw = rel(m.vehicle.peak_yaw_rate_rad_s.unwrap(), r.vehicle.peak_yaw_rate_rad_s.unwrap());
        let dev = rel(m.vehicle.lateral_deviation_m.unwrap(), r.vehicle.lateral_deviation_m.unwrap());
        let uemf: Vec<f64> = m.corners.iter().zip(&r.corners).map(|(a, b)| rel(a.uemf_vertical_rms_n, b.uemf_vertical_rms_n)).collect();
        let worst_uemf = uemf.iter().copied().fold(0.0, f64::max);
        eprintln!("{structure:?}, {tyre:?}: distance {d:.1e}, yaw {yaw:.1e}, deviation {dev:.1e}, UEMF RMS {worst_uemf:.1e}");
        assert!(r.vehicle.lateral_deviation_m.unwrap() > 0.1, "the car turns left: {:?}", r.vehicle);
        assert!(d < 1e-5, "{structure:?}, {tyre:?}: braking distance {d:e}");
        assert!(yaw < 1e-4, "{structure:?}, {tyre:?}: peak yaw rate {yaw:e}");
        assert!(dev < 1e-4, "{structure:?}, {tyre:?}: lateral deviation {dev:e}");
        assert!(uemf.iter().all(|&u| u < 5e-4), "{structure:?}, {tyre:?}: UEMF RMS {uemf:?}");
    }
}

/// One front motor with a longitudinal eccentricity (its own `motor.eccentricity`) gives that
/// corner alone its UEMF; a corner's own section is laid over its axle's.
#[test]
fn a_corner_takes_its_own_sections_over_its_axles() {
    let mut s = Scenario::default();
    s.road.profile = ProfileSpec::Flat;
    s.manoeuvre = Manoeuvre::EmergencyBraking { speed_kmh: 30.0, lead_in_s: 0.05 };
    s.simulation.t_max = 0.05;
    full(&mut s, |f| {
        f.front_left.motor =
            Some(AxleMotor { eccentricity: iwmsim_core::motor::srm::Eccentricity { static_x: 0.4, ..Default::default() } });
        f.rear.suspension = Some(SuspensionConfig { structure: Structure::Dvas, ..Default::default() });
    });
    let resolved = s.resolve().unwrap();
    let ecc: Vec<f64> = resolved.axles().iter().map(|a| a.motor.eccentricity.static_x).collect();
    assert_eq!(ecc, [0.4, 0.0, 0.0, 0.0]);
    let structures: Vec<Structure> = resolved.axles().iter().map(|a| a.suspension.structure).collect();
    assert_eq!(structures, [Structure::Traditional, Structure::Traditional, Structure::Dvas, Structure::Dvas]);
    let (out, _) = record(&s);
    let ul: Vec<f64> = out.metrics.corners.iter().map(|c| c.uemf_longitudinal_mean_n.abs()).collect();
    assert!(ul[0] > 100.0 && ul[1..].iter().all(|&x| x < 1e-6 * ul[0]), "only the front left motor pulls: {ul:?}");
}

/// The path-following driver (`vehicle.driver = "path"`) holds the straight line against the
/// pull of an eccentric front motor: in the DVAS car's 80 km/h stop on dry asphalt with the front
/// left motor at ε_x = 0.4, the lateral deviation at the stop is under a third of the open-loop
/// car's and the heading change under a tenth (the run: 0.12 against 0.42 m, 0.05° against
/// 4.6°; the driver, looking 1 s ahead, corrects once the car has drifted).
#[test]
fn the_driver_holds_its_line_against_an_eccentric_front_motor() {
    let run = |driver: Driver| {
        let mut s = Scenario::default();
        s.suspension.structure = Structure::Dvas;
        s.manoeuvre = Manoeuvre::EmergencyBraking { speed_kmh: 80.0, lead_in_s: 0.3 };
        full(&mut s, |f| {
            f.driver = driver;
            f.front_left.motor =
                Some(AxleMotor { eccentricity: iwmsim_core::motor::srm::Eccentricity { static_x: 0.4, ..Default::default() } });
        });
        s.simulation.integrator = Integrator::Multirate;
        s.build().unwrap().run(&mut NoRecorder).unwrap().metrics.vehicle
    };
    let (open, held) = (run(Driver::None), run(Driver::Path));
    let (d_open, d_held) = (open.lateral_deviation_m.unwrap(), held.lateral_deviation_m.unwrap());
    let (h_open, h_held) = (open.heading_change_rad.unwrap(), held.heading_change_rad.unwrap());
    assert!(d_open < -0.2, "the open-loop car drifts right: {d_open} m");
    assert!(d_held.abs() < d_open.abs() / 3.0, "deviation {d_held} m held against {d_open} m");
    assert!(h_held.abs() < 0.1 * h_open.abs(), "heading {h_held} rad held against {h_open} rad");
}

/// The driver holds a circle: a cruise at a held 10 m/s on a left circle of 50 m radius
/// (a_y = 2 m/s²); after 12 s the rear axle runs on the circle within 1 % of its radius and the
/// yaw rate is v / R within 2 % (the run: both within 0.17 %).
#[test]
fn the_driver_holds_a_circle() {
    let (v, r) = (10.0, 50.0);
    let mut s = Scenario::default();
    s.road.profile = ProfileSpec::Flat;
    s.motor.enabled = false;
    s.manoeuvre = Manoeuvre::Cruise { speed_kmh: v * 3.6, duration_s: Some(12.0), distance_m: None, lead_in_s: 0.1 };
    s.simulation.dt = 1e-4;
    s.simulation.output_interval = 1e-2;
    full(&mut s, |f| {
        f.driver = Driver::Path;
        f.path_radius = r;
    });
    let sim = s.build().unwrap();
    let to_rear = 1.35 + sim.body().centre_of_mass().0;
    let mut rec = VecRecorder::default();
    sim.run(&mut rec).unwrap();
    let last = rec.samples.last().unwrap();
    let b = &last.body;
    let (xr, yr) = (b.gx - to_rear * b.psi.cos(), b.gy - to_rear * b.psi.sin());
    let radius = xr.hypot(yr - r);
    assert!((radius - r).abs() < 0.01 * r, "the rear axle at {radius} m from the centre");
    assert!((b.r - v / r).abs() < 0.02 * v / r, "yaw rate {} against v/R = {}", b.r, v / r);
    assert!(b.psi > 2.0, "most of a lap: ψ = {}", b.psi);
}

/// The driver steers from the lead-in's start, so a constant-radius turn's window starts on its
/// circle in steady cornering: the DVAS car driven at 36 km/h on a 50 m circle after the 2 s
/// lead-in (at held speed) has its rear axle within 1 % of the radius and its yaw rate within
/// 5 % of v / R at the window's start (the run: 0.14 % and 2.4 %), and its drives hold the
/// speed (the road load is a third of their torque limit) without saturating. A lead-in driven
/// straight would leave it 20 m past the circle's start, 3.9 m outside it, to turn in with
/// 0.9 g under a saturated drive.
#[test]
fn a_constant_radius_turn_starts_on_its_circle() {
    let (v, r) = (10.0, 50.0);
    let mut s = Scenario::default();
    s.suspension.structure = Structure::Dvas;
    s.manoeuvre = Manoeuvre::Cruise { speed_kmh: v * 3.6, duration_s: Some(1.0), distance_m: None, lead_in_s: 2.0 };
    s.motor.mode = iwmsim_core::motor::MotorMode::Drive;
    full(&mut s, |f| (f.driver, f.path_radius) = (Driver::Path, r));
    let sim = s.build().unwrap();
    let to_rear = 1.35 + sim.body().centre_of_mass().0;
    let mut rec = VecRecorder::default();
    let o = sim.run(&mut rec).unwrap();
    let onset = rec.samples.iter().find(|x| x.t >= 0.0).unwrap();
    let b = &onset.body;
    let (xr, yr) = (b.gx - to_rear * b.psi.cos(), b.gy - to_rear * b.psi.sin());
    let radius = xr.hypot(yr - r);
    assert!((radius - r).abs() < 0.01 * r, "the rear axle at {radius} m from the centre at the onset");
    assert!((b.r - v / r).abs() < 0.05 * v / r, "yaw rate {} at the onset against v/R = {}", b.r, v / r);
    assert!(o.warnings.iter().all(|w| w.code() != "drive_saturated"), "{:?}", o.warnings);
    assert!(o.metrics.vehicle.min_speed_m_s > 0.99 * v, "min speed {}", o.metrics.vehicle.min_speed_m_s);
}

/// A lead-in on the driver's circle corners, where the surface forms the lateral forces: its
/// onset depends on the surface, so a study must not share it across surfaces (a vehicle's
/// lead-in key keeps its axles' surfaces). Each shared run equals its fresh run to the bit, and
/// the two surfaces keep a lead-in each.
#[test]
fn a_cornering_lead_in_is_not_shared_across_surfaces() {
    let sim = |surface: &str| {
        let mut s = Scenario::default();
        s.suspension.structure = Structure::Dvas;
        s.road.surface = surface.into();
        s.manoeuvre = Manoeuvre::EmergencyBraking { speed_kmh: 36.0, lead_in_s: 0.5 };
        full(&mut s, |f| (f.driver, f.path_radius) = (Driver::Path, 30.0));
        s.build().unwrap()
    };
    let (dry, wet) = (sim("dry_asphalt"), sim("wet_cobblestone"));
    let onset = |sim: &Simulation| {
        let mut st = sim.start();
        st.advance_to(0.0, &mut NoRecorder).unwrap();
        format!("{:?}", st.state())
    };
    assert_ne!(onset(&dry), onset(&wet), "the surface reaches the cornering lead-in's state");
    let alone = [dry.run(&mut NoRecorder).unwrap(), wet.run(&mut NoRecorder).unwrap()];
    let store = iwmsim_core::Shared::default();
    assert_eq!(dry.run_shared(&mut NoRecorder, &store).unwrap(), alone[0]);
    assert_eq!(wet.run_shared(&mut NoRecorder, &store).unwrap(), alone[1]);
    assert_eq!(store.lead_ins(), 2, "a lead-in per surface");
}

/// A vehicle's corner warnings name their corner, with the quarter car's code: the four drives
/// of a DVAS full vehicle that cannot hold 36 km/h up a 4° slope on the driver's 50 m circle
/// each say which corner they are.
#[test]
fn a_vehicles_warnings_name_their_corner() {
    let mut s = Scenario::default();
    s.suspension.structure = Structure::Dvas;
    s.manoeuvre = Manoeuvre::Cruise { speed_kmh: 36.0, duration_s: Some(3.0), distance_m: None, lead_in_s: 2.0 };
    s.motor.mode = iwmsim_core::motor::MotorMode::Drive;
    s.road.slope_deg = 4.0;
    s.vehicle = VehicleConfig::Full(FullCar { driver: Driver::Path, path_radius: 50.0, ..FullCar::default() });
    let o = s.build().unwrap().run(&mut NoRecorder).unwrap();
    let saturated: Vec<String> = o.warnings.iter().filter(|w| w.code() == "drive_saturated").map(|w| w.to_string()).collect();
    assert_eq!(saturated.len(), 4, "{saturated:?}");
    for (w, corner) in saturated.iter().zip(["front left", "front right", "rear left", "rear right"]) {
        assert!(w.starts_with(&format!("{corner} corner: the drive was at the machine's torque limit")), "{w}");
    }
}

//! A vehicle's own inputs on the stepping API ([`ExternalInputs::corners`],
//! [`ExternalInputs::steer`]): each corner's brake command and motor torque demand reach that
//! corner and only it, the steering input replaces the scenario's, the yaw they make has the sign
//! of their moment, and what cannot be applied is refused by name.

use iwmsim_core::control::BrakeControllerSpec;
use iwmsim_core::road::ProfileSpec;
use iwmsim_core::*;

fn full(edit: impl FnOnce(&mut Scenario, &mut FullCar)) -> Scenario {
    let mut s = Scenario::default();
    s.road.profile = ProfileSpec::Flat;
    s.suspension.structure = iwmsim_core::suspension::Structure::Dvas;
    let mut f = FullCar::default();
    edit(&mut s, &mut f);
    s.vehicle = VehicleConfig::Full(f);
    s
}

fn own(brake: [Option<f64>; 4], demand: [Option<f64>; 4]) -> [CornerInputs; 4] {
    std::array::from_fn(|c| CornerInputs { brake_torque_cmd: brake[c], motor_torque_demand: demand[c] })
}

/// An external brake with the left wheels' own command (−400 N·m) and the shared one (0) on
/// the right: the held commands are those, the left wheels brake and the right ones roll, and
/// the brake forces' moment yaws the car to the left (r > 0, the sign of −Σ y_c F_x,c); the
/// same command on all four through the shared input keeps it straight (r exactly 0).
#[test]
fn each_corners_brake_command_reaches_only_its_corner() {
    let s = full(|s, _| {
        s.brake.controller = BrakeControllerSpec::External;
        s.manoeuvre = Manoeuvre::EmergencyBraking { speed_kmh: 60.0, lead_in_s: 0.3 };
    });
    let sim = s.build().unwrap();
    let mut st = sim.start();
    let left = Some(-400.0);
    st.set_inputs(ExternalInputs { corners: own([left, None, left, None], [None; 4]), ..Default::default() }).unwrap();
    st.advance_to(0.8, &mut NoRecorder).unwrap();
    let held: Vec<f64> = st.held_inputs().iter().map(|u| u.brake_torque_cmd).collect();
    assert_eq!(held, [-400.0, 0.0, -400.0, 0.0], "the held commands");
    let sample = st.sample();
    let fx: Vec<f64> = sample.corners.iter().map(|c| c.outputs.f_x).collect();
    assert!(fx[0] < -500.0 && fx[2] < -500.0 && fx[1].abs() < 100.0 && fx[3].abs() < 100.0, "brake forces {fx:?}");
    let moment: f64 = [1.0, -1.0, 1.0, -1.0].iter().zip(&fx).map(|(side, f)| -side * f).sum();
    assert!(moment > 0.0 && sample.body.r > 1e-3, "moment {moment} N·m·(2/t), yaw rate {} rad/s", sample.body.r);

    let mut st = sim.start();
    st.set_inputs(ExternalInputs { brake_torque_cmd: -400.0, ..Default::default() }).unwrap();
    st.advance_to(0.8, &mut NoRecorder).unwrap();
    assert_eq!(st.held_inputs().iter().map(|u| u.brake_torque_cmd).collect::<Vec<_>>(), [-400.0; 4]);
    assert_eq!(st.sample().body.r, 0.0, "a symmetric brake keeps the car straight");
}

/// In a driven cruise the corners' own torque demands replace the drive's at their corners: a
/// torque difference of ±20 N·m between the sides (within the machine's 31 N·m at 40 km/h), its sum zero, yaws the car to the right
/// (r < 0: the left side pushed forward); the held commands are the demands. Released together,
/// the corners' drives take over from the demands' mean (their speed loops' integrals shared):
/// the four commands alike at once, the total torque without a bump.
#[test]
fn each_corners_torque_demand_replaces_its_drive() {
    let s = full(|s, _| {
        s.manoeuvre = Manoeuvre::Cruise { speed_kmh: 40.0, duration_s: Some(3.0), distance_m: None, lead_in_s: 0.3 };
    });
    let sim = s.build().unwrap();
    let mut st = sim.start();
    st.advance_to(0.5, &mut NoRecorder).unwrap();
    let (l, r) = (Some(20.0), Some(-20.0));
    st.set_inputs(ExternalInputs { corners: own([None; 4], [l, r, l, r]), ..Default::default() }).unwrap();
    st.advance_to(1.5, &mut NoRecorder).unwrap();
    let held: Vec<f64> = st.held_inputs().iter().map(|u| u.motor_torque_cmd).collect();
    assert_eq!(held, [20.0, -20.0, 20.0, -20.0], "the held commands are the demands");
    assert!(st.sample().body.r < -1e-3, "yaws to the right: {} rad/s", st.sample().body.r);
    st.set_inputs(ExternalInputs::default()).unwrap();
    st.advance_to(1.52, &mut NoRecorder).unwrap();
    let held: Vec<f64> = st.held_inputs().iter().map(|u| u.motor_torque_cmd).collect();
    assert!(held.iter().all(|t| (t - held[0]).abs() < 1e-9), "the drives alike again: {held:?}");
    assert!(held[0].abs() < 3.0, "from the demands' mean (0 N·m), a speed loop's step away: {held:?}");
}

/// The steering input replaces the scenario's open-loop angle (here none): the front wheels hold
/// it, the rear ones stay straight, and the car turns left at about the bicycle model's yaw rate
/// r = v δ / (L + K v²) (within 10 %: the speed falls in the cruise's first second).
#[test]
fn the_steering_input_steers_the_front_wheels() {
    let s = full(|s, _| {
        s.manoeuvre = Manoeuvre::Cruise { speed_kmh: 36.0, duration_s: Some(4.0), distance_m: None, lead_in_s: 0.3 };
    });
    let sim = s.build().unwrap();
    let mut st = sim.start();
    let delta = 0.02;
    st.set_inputs(ExternalInputs { steer: Some(delta), ..Default::default() }).unwrap();
    st.advance_to(3.0, &mut NoRecorder).unwrap();
    let steer: Vec<f64> = st.held_inputs().iter().map(|u| u.steer).collect();
    assert_eq!(steer, [delta, delta, 0.0, 0.0]);
    let b = st.sample().body;
    let VehicleConfig::Full(car) = &s.vehicle else { unreachable!() };
    let neutral = b.v * delta / car.wheelbase;
    assert!(b.r > 0.5 * neutral && b.r < 1.1 * neutral, "yaw rate {} rad/s against v δ / L = {neutral}", b.r);
}

/// What a model cannot apply is refused by name, and nothing changes: a corner's own input on
/// the quarter car or past a half car's two corners, a steering angle on a half car or beyond
/// 45°, a corner's command that is not a number (named with the corner's suffix).
#[test]
fn a_vehicles_input_it_cannot_take_is_refused_by_name() {
    let quarter = Scenario::default().build().unwrap();
    let mut half = Scenario::default();
    half.vehicle = VehicleConfig::Half(HalfCar::default());
    let half = half.build().unwrap();
    let full = full(|_, _| {}).build().unwrap();
    let one = |c: usize, v: f64| {
        let mut corners = [CornerInputs::default(); 4];
        corners[c].brake_torque_cmd = Some(v);
        ExternalInputs { corners, ..Default::default() }
    };
    for (sim, inputs, named) in [
        (&quarter, one(0, -10.0), "inputs.corners[0].brake_torque_cmd"),
        (&half, one(2, -10.0), "inputs.corners[2].brake_torque_cmd"),
        (&half, ExternalInputs { steer: Some(0.01), ..Default::default() }, "inputs.steer"),
        (&full, ExternalInputs { steer: Some(0.9), ..Default::default() }, "inputs.steer"),
        (&full, one(3, f64::NAN), "inputs.brake_torque_cmd_rr"),
    ] {
        let mut st = sim.start();
        let e = st.set_inputs(inputs).unwrap_err().to_string();
        assert!(e.contains(named), "{named}: {e}");
        assert_eq!(*st.inputs(), ExternalInputs::default(), "nothing changed");
    }
    let names: Vec<&str> = full.input_vars().iter().map(|v| v.name).collect();
    for n in ["brake_torque_cmd_fl", "motor_torque_demand_rr", "steer", "brake_torque_cmd"] {
        assert!(names.contains(&n), "{n} in {names:?}");
    }
    assert!(!quarter.input_vars().iter().any(|v| v.name == "steer"));
}

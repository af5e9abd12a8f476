//! The mechanical energy ledger ([`Plant::stored_energy`], [`Plant::power_flows`]): at any state
//! with the speed free, the flows' sum is the rate of the stored energy (a central difference
//! along the derivative); over a run's window, the flows' integrals balance the change of stored
//! energy within 1e-3, in every manoeuvre of the vehicle, on a rough road and a slope, with an
//! eccentric motor.

use iwmsim_core::motor::srm::Eccentricity;
use iwmsim_core::plant::{BodyState, CornerState, Inputs, Plant, PlantState, PowerFlows};
use iwmsim_core::road::{IsoClass, ProfileSpec};
use iwmsim_core::suspension::Structure;
use iwmsim_core::*;

/// A 60 km/h ABS stop of `corners` corners (1, 2 or 4) of `structure` on ISO class B, uphill
/// 2°, the machines of a DVAS eccentric (static 0.3); the half car's rear axle traditional
/// (its machine healthy), the full vehicle steered 2° with its anti-roll bars on.
fn rough(corners: usize, structure: Structure) -> Scenario {
    let mut s = Scenario::default();
    s.road.profile = ProfileSpec::iso(IsoClass::B);
    s.road.slope_deg = 2.0;
    s.suspension.structure = structure;
    // An eccentric machine on a traditional corner on this road closes its air gap (the
    // paper's finding): the traditional corners' machines are healthy.
    let eccentric = Eccentricity { static_x: 0.3, ..Default::default() };
    if structure == Structure::Dvas {
        s.motor.eccentricity = eccentric;
    }
    s.manoeuvre = Manoeuvre::EmergencyBraking { speed_kmh: 60.0, lead_in_s: 0.2 };
    match corners {
        2 => {
            let mut h = HalfCar { cg_to_front: Some(1.2), ..Default::default() };
            h.rear.suspension = Some(SuspensionConfig { structure: Structure::Traditional, ..Default::default() });
            h.rear.motor = Some(AxleMotor { eccentricity: Eccentricity::default() });
            s.vehicle = VehicleConfig::Half(h);
        }
        4 => {
            s.vehicle = VehicleConfig::Full(FullCar {
                cg_to_front: Some(1.2),
                steer_deg: 2.0,
                anti_roll_front: 2e4,
                anti_roll_rear: 1e4,
                ..Default::default()
            })
        }
        _ => {}
    }
    s
}

fn state_of<const N: usize>(st: &Stepper) -> (PlantState<N>, [Inputs; N]) {
    let x = st.state();
    let s = PlantState { body: x.body, corners: std::array::from_fn(|c| x.corners[c]) };
    (s, std::array::from_fn(|c| st.held_inputs()[c]))
}

/// dE/dt by a central difference along the derivative against the flows' sum, at a state 0.25 s
/// into the stop (the ABS working, the body pitching and rolling, the tyres slipping sideways).
fn identity<const N: usize>(s: &Scenario, what: &str) {
    let sim = s.build().unwrap();
    let mut st = sim.start();
    st.advance_to(0.25, &mut NoRecorder).unwrap();
    let (x, u) = state_of::<N>(&st);
    assert!(u.iter().all(|u| !u.hold_speed), "{what}: the speed is free in the window");
    let mut plant = Plant::new(sim.body().clone(), std::array::from_fn(|c| sim.corners()[c].clone()));
    plant.ensure_roads(x.body.x + 1.0);
    let mut ds = x;
    plant.derivative(&x, &u, &mut ds);
    let along = |h: f64| {
        let (b, db) = (x.body.to_array(), ds.body.to_array());
        let body = BodyState::from_array(&std::array::from_fn(|i| b[i] + h * db[i]));
        let corners = std::array::from_fn(|c| {
            let (a, da) = (x.corners[c].to_array(), ds.corners[c].to_array());
            CornerState::from_array(&std::array::from_fn(|i| a[i] + h * da[i]))
        });
        plant.stored_energy(&PlantState { body, corners }).total()
    };
    let h = 1e-6;
    let rate = (along(h) - along(-h)) / (2.0 * h);
    let flows = plant.power_flows(&x, &u);
    let scale = flows.named().iter().map(|(_, p)| p.abs()).fold(0.0, f64::max);
    assert!(scale > 1e4, "{what}: the stop works hard: {flows:?}");
    assert!((rate - flows.total()).abs() < 1e-6 * scale, "{what}: dE/dt {rate} W, flows {} W ({flows:?})", flows.total());
}

#[test]
fn the_flows_are_the_rate_of_the_stored_energy() {
    identity::<1>(&rough(1, Structure::Traditional), "quarter car, traditional");
    identity::<1>(&rough(1, Structure::Dvas), "quarter car, DVAS");
    identity::<2>(&rough(2, Structure::Dvas), "half car");
    identity::<4>(&rough(4, Structure::Dvas), "full vehicle");
    let mut mf = rough(4, Structure::Dvas);
    super::on_magic_formula(&mut mf, "burckhardt-dry-asphalt");
    identity::<4>(&mf, "full vehicle, Magic Formula");
}

/// The ledger of a run's window: (ΔE, each flow's work, the largest magnitude among them)
/// \[J\], the flows integrated by the trapezoid rule over every step from the start of the
/// window (the step's powers at its ends, the inputs of the step).
fn ledger(s: &Scenario) -> (f64, PowerFlows, f64) {
    let sim = s.build().unwrap();
    let mut st = sim.start();
    st.advance_to(0.0, &mut NoRecorder).unwrap();
    st.step(&mut NoRecorder).unwrap();
    let (e0, mut p0) = st.energy();
    let mut work = [0.0; 10];
    let mut t0 = st.time();
    while !st.done() {
        st.step(&mut NoRecorder).unwrap();
        let (_, p1) = st.energy();
        let dt = st.time() - t0;
        for (w, ((_, a), (_, b))) in work.iter_mut().zip(p0.named().iter().zip(p1.named().iter())) {
            *w += 0.5 * (a + b) * dt;
        }
        (p0, t0) = (p1, st.time());
    }
    let de = st.energy().0.total() - e0.total();
    let [motors, brakes, tyre_slip, rolling, aero, dampers, tyre_damping, road, uemf, body_moments] = work;
    let w = PowerFlows { motors, brakes, tyre_slip, rolling, aero, dampers, tyre_damping, road, uemf, body_moments };
    let scale = work.iter().map(|x| x.abs()).fold(de.abs(), f64::max);
    (de, w, scale)
}

fn full(edit: impl FnOnce(&mut Scenario, &mut FullCar)) -> Scenario {
    let mut s = Scenario::default();
    s.suspension.structure = Structure::Dvas;
    s.manoeuvre = Manoeuvre::EmergencyBraking { speed_kmh: 80.0, lead_in_s: 0.2 };
    let mut f = FullCar::default();
    edit(&mut s, &mut f);
    s.vehicle = VehicleConfig::Full(f);
    s
}

fn cruise(s: &mut Scenario, speed_kmh: f64, duration_s: f64) {
    s.manoeuvre = Manoeuvre::Cruise { speed_kmh, duration_s: Some(duration_s), distance_m: None, lead_in_s: 0.2 };
}

/// Every manoeuvre of the full vehicle (four SRMs with their UEMF, a DVAS at every corner, on
/// ISO class A): its flows' work over the window balances its change of stored energy within
/// 1e-3 of the ledger's largest entry; and the half car's and the quarter car's stops on a rough
/// slope with an eccentric motor.
#[test]
fn every_manoeuvre_balances_its_energy() {
    let cases: Vec<(&str, Scenario)> = vec![
        ("straight ABS stop, 80 km/h", full(|_, _| ())),
        ("split-μ ABS stop (right wheels on snow)", full(|_, f| f.right_surface = Some("snow".into()))),
        ("ABS stop in a turn (2° of steering)", full(|_, f| f.steer_deg = 2.0)),
        (
            "step steer in a driven cruise, 60 km/h",
            full(|s, f| {
                cruise(s, 60.0, 2.0);
                (f.steer_deg, f.steer_start, f.steer_ramp) = (2.0, 0.3, 0.0);
            }),
        ),
        (
            "step steer with the tyres' lateral relaxation (0.5 m), driven, 60 km/h",
            full(|s, f| {
                cruise(s, 60.0, 1.0);
                (f.steer_deg, f.steer_start, f.steer_ramp) = (2.0, 0.3, 0.0);
                s.tire.relaxation.lateral_length = Some(0.5);
            }),
        ),
        (
            "constant-radius turn with the driver, 36 km/h, R 50 m",
            full(|s, f| {
                cruise(s, 36.0, 3.0);
                (f.driver, f.path_radius) = (Driver::Path, 50.0);
            }),
        ),
        (
            "acceleration under traction control, 20 to 40 km/h",
            full(|s, _| s.manoeuvre = Manoeuvre::Acceleration { speed_kmh: 20.0, target_speed_kmh: 40.0, torque: None, lead_in_s: 0.2 }),
        ),
        (
            "ABS stop in a turn (2° of steering) on the Magic Formula tyre",
            full(|s, f| {
                super::on_magic_formula(s, "burckhardt-dry-asphalt");
                f.steer_deg = 2.0;
            }),
        ),
        (
            "step steer on the Magic Formula tyre with lateral relaxation (0.5 m), driven, 60 km/h",
            full(|s, f| {
                super::on_magic_formula(s, "burckhardt-wet-asphalt");
                cruise(s, 60.0, 1.0);
                (f.steer_deg, f.steer_start, f.steer_ramp) = (2.0, 0.3, 0.0);
                s.tire.relaxation.lateral_length = Some(0.5);
            }),
        ),
        ("full vehicle, rough slope, eccentric machines, steered, bars", rough(4, Structure::Dvas)),
        (
            "half car, DVAS, rough slope, eccentric front",
            // With its rear traditional (the identity's case) the rear's air gap closes 0.28 s
            // into this stop, on class A as on B: a failed run, not a ledger.
            {
                let mut s = rough(2, Structure::Dvas);
                if let VehicleConfig::Half(h) = &mut s.vehicle {
                    h.rear.suspension = None;
                }
                s
            },
        ),
        ("quarter car, traditional, rough slope", rough(1, Structure::Traditional)),
        ("quarter car, DVAS, rough slope, eccentric", rough(1, Structure::Dvas)),
    ];
    for (what, s) in cases {
        let (de, w, scale) = ledger(&s);
        let residual = de - w.total();
        eprintln!("{what}: ΔE {de:.1} J, residual {residual:.3e} J ({:.1e} of {scale:.0} J); {w:?}", residual.abs() / scale);
        assert!(residual.abs() < 1e-3 * scale, "{what}: ΔE {de} J against the flows' {} J ({w:?})", w.total());
    }
}

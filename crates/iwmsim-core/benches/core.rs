//! Benchmarks: the derivative of the coupled model, and whole braking runs.
//! Run with `cargo bench -p iwmsim-core`.

use iwmsim_core::motor::MachineCommand;
use iwmsim_core::motor::srm::{
    ChoppingParams, Eccentricity, LongitudinalUemf, MAX_PHASES, Magnetics, MagneticsSpec, PhaseSwitch, Srm, SrmParams,
};
use iwmsim_core::plant::{Inputs, Plant, PlantState};
use iwmsim_core::suspension::Structure;
use iwmsim_core::{Integrator, Manoeuvre, NoRecorder, Scenario};

fn main() {
    divan::main();
}

/// The quarter car (one corner under its body) at 80 km/h, off equilibrium.
fn corner(structure: Structure, static_x: f64) -> (Plant<1>, PlantState<1>) {
    let mut s = Scenario::default();
    s.suspension.structure = structure;
    s.motor.eccentricity.static_x = static_x;
    let sim = s.build().unwrap();
    let mut plant = Plant::new(sim.body().clone(), [sim.corners()[0].clone()]);
    let mut st = plant.initial_state(80.0 / 3.6);
    // Off equilibrium: the sprung mass up 1 mm, the stator 2 µm off the rotor.
    st.body.z += 1e-3;
    st.corners[0].vertical[0] += 2e-6;
    st.corners[0].omega *= 0.85;
    st.corners[0].theta = 0.3;
    plant.ensure_roads(50.0);
    (plant, st)
}

/// One evaluation of f(t, x, u) with its outputs, motor de-energised (the lead-in).
#[divan::bench(args = [Structure::Traditional, Structure::Dvas])]
fn derivative_motor_off(bencher: divan::Bencher, structure: Structure) {
    let (c, st) = corner(structure, 0.0);
    let u = [Inputs { brake_torque_cmd: -1500.0, ..Default::default() }];
    bencher.bench_local(|| {
        let mut ds = PlantState::default();
        let o = c.derivative(divan::black_box(&st), &u, &mut ds);
        divan::black_box((ds, o))
    });
}

/// The four phases of the 8/6 machine in the lanes of a per-phase array.
fn four_phases<T: Copy + Default>(a: [T; 4]) -> [T; MAX_PHASES] {
    std::array::from_fn(|k| if k < 4 { a[k] } else { T::default() })
}

/// One evaluation of the full coupled model while braking: three phases conducting at
/// 20–23 A (the chopping steady state), UEMF from ε_y and a static ε_x.
#[divan::bench(args = [Structure::Traditional, Structure::Dvas])]
fn derivative_full(bencher: divan::Bencher, structure: Structure) {
    let (c, mut st) = corner(structure, 0.4);
    st.corners[0].machine[..4].copy_from_slice(&[23.0, 0.0, 21.0, 22.5]);
    let u = [Inputs {
        brake_torque_cmd: -1500.0,
        machine: MachineCommand::Srm(four_phases([PhaseSwitch::On, PhaseSwitch::Off, PhaseSwitch::Off, PhaseSwitch::On])),
        ..Default::default()
    }];
    bencher.bench_local(|| {
        let mut ds = PlantState::default();
        let o = c.derivative(divan::black_box(&st), &u, &mut ds);
        divan::black_box((ds, o))
    });
}

/// The two integrators, as benchmark arguments.
#[derive(Debug, Clone, Copy)]
enum Run {
    Reference,
    Multirate,
}

impl Run {
    fn integrator(self) -> Integrator {
        match self {
            Run::Reference => Integrator::Reference,
            Run::Multirate => Integrator::Multirate,
        }
    }
}

fn stop_80kmh(structure: Structure, run: Run, lead_in_s: f64) -> f64 {
    let mut s = Scenario::default();
    s.suspension.structure = structure;
    s.manoeuvre = Manoeuvre::EmergencyBraking { speed_kmh: 80.0, lead_in_s };
    s.simulation.integrator = run.integrator();
    let o = s.resolve().unwrap().build().unwrap().run(&mut NoRecorder).unwrap();
    o.metrics.vehicle.braking_distance_m.unwrap()
}

/// The braking window of the 80 km/h ABS stop on ISO-A with the full SRM model (1.93 s
/// simulated, no lead-in, road generation included), metrics only: the real-time target.
#[divan::bench(args = [(Structure::Traditional, Run::Reference), (Structure::Traditional, Run::Multirate), (Structure::Dvas, Run::Reference), (Structure::Dvas, Run::Multirate)], sample_count = 10)]
fn braking_window_80kmh((structure, run): (Structure, Run)) -> f64 {
    stop_80kmh(structure, run, 0.0)
}

/// The half car's braking window as [`braking_window_80kmh`]'s (DVAS at both axles, each
/// corner with its SRM; the traditional structure's front air gap closes in this stop): what a
/// second corner costs.
#[divan::bench(args = [Run::Reference, Run::Multirate], sample_count = 10)]
fn half_car_braking_window_80kmh(run: Run) -> f64 {
    let mut s = Scenario::default();
    s.suspension.structure = Structure::Dvas;
    s.manoeuvre = Manoeuvre::EmergencyBraking { speed_kmh: 80.0, lead_in_s: 0.0 };
    s.simulation.integrator = run.integrator();
    s.vehicle = iwmsim_core::VehicleConfig::Half(iwmsim_core::HalfCar::default());
    let o = s.resolve().unwrap().build().unwrap().run(&mut NoRecorder).unwrap();
    o.metrics.vehicle.braking_distance_m.unwrap()
}

/// The full vehicle's 80 km/h ABS stop on ISO-A, dry asphalt, four SRM corners of the DVAS
/// structure (the traditional one's front air gaps close in a full stop on dry asphalt, as the
/// half car's), the window only.
#[divan::bench(args = [Run::Reference, Run::Multirate], sample_count = 10)]
fn full_car_braking_window_80kmh(run: Run) -> f64 {
    let mut s = Scenario::default();
    s.suspension.structure = Structure::Dvas;
    s.manoeuvre = Manoeuvre::EmergencyBraking { speed_kmh: 80.0, lead_in_s: 0.0 };
    s.simulation.integrator = run.integrator();
    s.vehicle = iwmsim_core::VehicleConfig::Full(iwmsim_core::FullCar::default());
    let o = s.resolve().unwrap().build().unwrap().run(&mut NoRecorder).unwrap();
    o.metrics.vehicle.braking_distance_m.unwrap()
}

/// [`braking_window_80kmh`] in the time loop's baseline x86-64 build (src/simd.rs), for the
/// comparison with the AVX2 build that runs by default where the processor has it.
#[divan::bench(args = [Run::Reference, Run::Multirate], sample_count = 10)]
fn braking_window_80kmh_baseline_build(run: Run) -> f64 {
    iwmsim_core::simd::force_baseline(true);
    let d = stop_80kmh(Structure::Traditional, run, 0.0);
    iwmsim_core::simd::force_baseline(false);
    d
}

/// The whole run: 2 s of lead-in at 100 µs (motor off, the same for both integrators) and the
/// braking window.
#[divan::bench(args = [(Structure::Traditional, Run::Reference), (Structure::Traditional, Run::Multirate), (Structure::Dvas, Run::Reference), (Structure::Dvas, Run::Multirate)], sample_count = 10)]
fn braking_run_80kmh((structure, run): (Structure, Run)) -> f64 {
    stop_80kmh(structure, run, 2.0)
}

/// The four phase points of the Fourier magnetics (ψ, ∂ψ/∂i, ∂ψ/∂θ, W′, T).
#[divan::bench]
fn magnetics_point(bencher: divan::Bencher) {
    let m = Magnetics::new(&MagneticsSpec::default(), 6.0);
    let angles = [0.6, 0.34, 0.08, 0.86];
    let (c, s) = (angles.map(|a: f64| (6.0 * a).cos()), angles.map(|a: f64| (6.0 * a).sin()));
    bencher.bench_local(|| m.eval_phases::<4>(divan::black_box(&angles), &c, &s, divan::black_box(&[22.7, 0.0, 21.0, 23.2])));
}

/// The motor part of the derivative alone (three phases conducting).
#[divan::bench]
fn motor_derivative(bencher: divan::Bencher) {
    let srm = Srm::new(&SrmParams::default(), Eccentricity { static_x: 0.4, ..Default::default() }, LongitudinalUemf::Paper);
    let i = four_phases([23.0, 0.0, 21.0, 22.5]);
    let sw = four_phases([PhaseSwitch::On, PhaseSwitch::Off, PhaseSwitch::Off, PhaseSwitch::On]);
    bencher.bench_local(|| {
        let mut d = [0.0; MAX_PHASES];
        let o = srm.derivative(divan::black_box(0.3), divan::black_box(60.0), divan::black_box(&i), &sw, divan::black_box(1e-6), &mut d);
        divan::black_box((d, o))
    });
}

/// The constant-speed engine (the motor alone under chopping at 10 µs): one cell of the paper's
/// Fig. 5 map at 10 km/h (2 periods to settle, 4 measured: 68 k steps), by RK4 (the reference)
/// and by the multirate integrator's current update.
#[divan::bench(args = [Run::Reference, Run::Multirate], sample_count = 20)]
fn constant_speed_fig5_cell(run: Run) -> f64 {
    let s = Scenario::default();
    let srm = Srm::new(&s.motor.srm, Eccentricity::default(), s.motor.longitudinal_uemf);
    let c = ChoppingParams { theta_on_deg: Some(10.0), theta_off_deg: Some(40.0), ..s.motor.control };
    let omega = 10.0 / 3.6 / s.quarter_car.r_e;
    iwmsim_core::analysis::constant_speed_torque(&srm, &c, divan::black_box(omega), 1e-5, 2, 4, run.integrator()).mean
}

/// The Floquet analysis of the air gap at 20 km/h (3 periods to settle, one sampled, the
/// monodromy of the vertical structure over it).
#[divan::bench(args = [Run::Reference, Run::Multirate], sample_count = 20)]
fn floquet_20kmh(bencher: divan::Bencher, run: Run) {
    let mut s = Scenario::default();
    s.simulation.integrator = run.integrator();
    let sim = s.resolve().unwrap().build().unwrap();
    bencher.bench_local(|| sim.floquet(divan::black_box(20.0 / 3.6)).map(|f| f.growth_rate));
}

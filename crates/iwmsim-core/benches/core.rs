//! Benchmarks: the derivative of the coupled model, and whole braking runs.
//! Run with `cargo bench -p iwmsim-core`.

use iwmsim_core::{Inputs, Manoeuvre, NoRecorder, Scenario, State, Structure};

fn main() {
    divan::main();
}

fn corner(structure: Structure) -> (iwmsim_core::Corner, State) {
    let mut s = Scenario::default();
    s.suspension.structure = structure;
    let mut sim = s.build().unwrap();
    let mut st = sim.corner.initial_state(80.0 / 3.6);
    st.vertical[0] += 1e-3;
    st.omega *= 0.85;
    sim.corner.road.ensure(50.0);
    (sim.corner, st)
}

/// One evaluation of f(t, x, u) with its outputs.
#[divan::bench(args = [Structure::Traditional, Structure::Dvas])]
fn derivative(bencher: divan::Bencher, structure: Structure) {
    let (c, st) = corner(structure);
    let u = Inputs { brake_torque_cmd: -1500.0, ..Default::default() };
    bencher.bench_local(|| {
        let mut ds = State::default();
        let o = c.derivative(divan::black_box(&st), &u, &mut ds);
        divan::black_box((ds, o))
    });
}

/// A whole 80 km/h ABS stop on ISO-A at dt = 10 µs (lead-in 2 s + ≈ 2 s braking, road
/// generation included), metrics only.
#[divan::bench(args = [Structure::Traditional, Structure::Dvas], sample_count = 10)]
fn braking_run_80kmh(structure: Structure) -> f64 {
    let mut s = Scenario::default();
    s.suspension.structure = structure;
    s.manoeuvre = Manoeuvre::EmergencyBraking { speed_kmh: 80.0, lead_in_s: 2.0 };
    let o = s.build().unwrap().run(&mut NoRecorder).unwrap();
    o.metrics.braking_distance_m.unwrap()
}

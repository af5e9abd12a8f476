//! Time-step convergence study behind `simulation.dt` and `simulation.lead_in_dt`
//! (docs/MODEL.md §8): the default scenario at 80 km/h (ISO-A, dry asphalt, full SRM model,
//! static ε_x = 0.4 so the longitudinal UEMF acts too), both structures.
//!
//! 1. The braking step dt = 10, 5 and 2.5 µs with the chopper sampling at 100 kHz throughout;
//!    each metric's change against 2.5 µs.
//! 2. The lead-in step (motor de-energised) 100 µs against 10 µs at dt = 10 µs.
//!
//! Run: `cargo run --release -p iwmsim-core --example convergence`

use iwmsim_core::suspension::Structure;
use iwmsim_core::{Manoeuvre, Metrics, NoRecorder, Scenario};

fn run(structure: Structure, dt: f64, lead_in_dt: f64) -> Metrics {
    let mut s = Scenario::default();
    s.suspension.structure = structure;
    s.manoeuvre = Manoeuvre::EmergencyBraking { speed_kmh: 80.0, lead_in_s: 2.0 };
    s.motor.eccentricity.static_x = 0.4;
    s.simulation.dt = dt;
    s.simulation.lead_in_dt = Some(lead_in_dt);
    s.build().unwrap().run(&mut NoRecorder).unwrap().metrics
}

fn row(label: &str, m: &Metrics, r: &Metrics) {
    let rel = |a: f64, b: f64| format!("{:.1e}", (a / b - 1.0).abs());
    println!(
        "| {label} | {:.4} | {} | {:.4} | {} | {:.4} | {} | {:.4} | {} | {:.4} | {} | {:.2} | {} |",
        m.vehicle.braking_distance_m.unwrap(),
        rel(m.vehicle.braking_distance_m.unwrap(), r.vehicle.braking_distance_m.unwrap()),
        m.vehicle.braking_duration_s.unwrap(),
        rel(m.vehicle.braking_duration_s.unwrap(), r.vehicle.braking_duration_s.unwrap()),
        m.vehicle.sma_rms_m_s2,
        rel(m.vehicle.sma_rms_m_s2, r.vehicle.sma_rms_m_s2),
        m.corner().rs_rms_m * 1e3,
        rel(m.corner().rs_rms_m, r.corner().rs_rms_m),
        m.corner().td_rms_m * 1e3,
        rel(m.corner().td_rms_m, r.corner().td_rms_m),
        m.corner().uemf_vertical_rms_n,
        rel(m.corner().uemf_vertical_rms_n, r.corner().uemf_vertical_rms_n),
    );
}

fn main() {
    let header = "| S_bra [m] | ΔS_bra | t_bra [s] | Δt_bra | SMA RMS [m/s²] | ΔSMA | RS RMS [mm] | ΔRS | TD RMS [mm] | ΔTD | F_uv RMS [N] | ΔF_uv |";
    for structure in [Structure::Traditional, Structure::Dvas] {
        let reference = run(structure, 2.5e-6, 1e-4);
        println!("\n{structure:?}, braking step (lead-in 100 µs), against dt = 2.5 µs");
        println!("| dt [µs] {header}");
        println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|");
        for dt_us in [10.0, 5.0, 2.5] {
            row(&format!("{dt_us}"), &run(structure, dt_us * 1e-6, 1e-4), &reference);
        }
        let fine = run(structure, 1e-5, 1e-5);
        println!("\n{structure:?}, lead-in step at dt = 10 µs, against a 10 µs lead-in");
        println!("| lead-in dt [µs] {header}");
        println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|");
        row("100", &run(structure, 1e-5, 1e-4), &fine);
        row("10", &fine, &fine);
    }
}

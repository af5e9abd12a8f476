//! Time-step convergence study behind `simulation.dt` (docs/MODEL.md): the default scenario at
//! 80 km/h (ISO-A, dry asphalt, both structures) for dt = 100, 50, 25, 10 and 5 µs; each metric's
//! change against the 5 µs reference.
//!
//! Run: `cargo run --release -p iwmsim-core --example convergence`

use iwmsim_core::{Manoeuvre, Metrics, NoRecorder, Scenario, Structure};

fn main() {
    for structure in [Structure::Traditional, Structure::Dvas] {
        let run = |dt: f64| -> Metrics {
            let mut s = Scenario::default();
            s.suspension.structure = structure;
            s.manoeuvre = Manoeuvre::EmergencyBraking { speed_kmh: 80.0, lead_in_s: 2.0 };
            s.simulation.dt = dt;
            s.build().unwrap().run(&mut NoRecorder).unwrap().metrics
        };
        let reference = run(5e-6);
        println!("{structure:?}: relative change against dt = 5 µs");
        println!("| dt [µs] | S_bra [m] | ΔS_bra | t_bra [s] | Δt_bra | SMA RMS [m/s²] | ΔSMA | RS RMS [mm] | ΔRS | TD RMS [mm] | ΔTD |");
        println!("|---|---|---|---|---|---|---|---|---|---|---|");
        for dt_us in [100.0, 50.0, 25.0, 10.0, 5.0] {
            let m = run(dt_us * 1e-6);
            let rel = |a: f64, b: f64| format!("{:.1e}", (a / b - 1.0).abs());
            println!(
                "| {dt_us} | {:.4} | {} | {:.4} | {} | {:.4} | {} | {:.4} | {} | {:.4} | {} |",
                m.braking_distance_m.unwrap(),
                rel(m.braking_distance_m.unwrap(), reference.braking_distance_m.unwrap()),
                m.braking_duration_s.unwrap(),
                rel(m.braking_duration_s.unwrap(), reference.braking_duration_s.unwrap()),
                m.sma_rms_m_s2,
                rel(m.sma_rms_m_s2, reference.sma_rms_m_s2),
                m.rs_rms_m * 1e3,
                rel(m.rs_rms_m, reference.rs_rms_m),
                m.td_rms_m * 1e3,
                rel(m.td_rms_m, reference.td_rms_m),
            );
        }
    }
}

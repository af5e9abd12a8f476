//! The ABS gain study behind the defaults of `brake.controller` (docs/MODEL.md, "Slip PID
//! tuning"): a grid over K_P, K_I and the low-speed gain roll-off, scored on dry asphalt and dry
//! cobblestone at 20–80 km/h by the braking distance against the ideal bound and the slip error.
//!
//! Run: `cargo run --release -p iwmsim-core --example abs_tuning`

use iwmsim_core::control::BrakeControllerSpec;
use iwmsim_core::{Manoeuvre, NoRecorder, Scenario};

fn main() {
    println!(
        "{:>7} {:>8} {:>6} | {:>28} | {:>28}",
        "kp", "ki", "v_g", "dry asphalt S/S_ideal 20/40/60/80", "dry cobble S/S_ideal 20/40/60/80"
    );
    for (kp, ki) in [(6000.0, 1.0e5), (10_000.0, 2.0e5), (15_000.0, 3.0e5), (20_000.0, 4.0e5)] {
        for v_g in [0.0, 5.0] {
            let mut cells = Vec::new();
            let mut worst_err: f64 = 0.0;
            for surface in ["dry_asphalt", "dry_cobblestone"] {
                let mut ratios = Vec::new();
                for v in [20.0, 40.0, 60.0, 80.0] {
                    let mut s = Scenario::default();
                    s.road.surface = surface.into();
                    s.manoeuvre = Manoeuvre::EmergencyBraking { speed_kmh: v, lead_in_s: 0.5 };
                    if let BrakeControllerSpec::AbsPid(p) = &mut s.brake.controller {
                        p.kp = kp;
                        p.ki = ki;
                        p.gain_rolloff_speed = v_g;
                        if v_g == 0.0 {
                            // Constant gains cannot run to standstill: hand over at 2 m/s.
                            p.handover_speed = 2.0;
                        }
                    }
                    match s.build().and_then(|sim| sim.run(&mut NoRecorder)) {
                        Ok(o) => {
                            ratios.push(format!("{:.3}", o.metrics.vehicle.braking_distance_ratio.unwrap_or(f64::NAN)));
                            worst_err = worst_err.max(o.metrics.corner().abs_slip_error_rms.unwrap_or(0.0));
                        }
                        Err(e) => ratios.push(format!("ERR {e}")),
                    }
                }
                cells.push(ratios.join(" "));
            }
            println!("{kp:>7} {ki:>8} {v_g:>6} | {:>28} | {:>28} | worst slip error RMS {worst_err:.3}", cells[0], cells[1]);
        }
    }
}

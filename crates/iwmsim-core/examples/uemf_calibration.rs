//! The one calibration of the motor model (docs/MODEL.md, "UEMF strength"): the factor
//! `motor.srm.uemf_scale` k_u on Eq. (14), chosen so that a static eccentricity ε_x = 0.4
//! lengthens the dry-asphalt ISO-A stop by the paper's 24 % (Fig. 8, mean over 20–80 km/h),
//! with the traditional structure and the `paper` path of F_ul (E16). Every other
//! published figure is then a validation, not a target.
//!
//! Run: `cargo run --release -p iwmsim-core --example uemf_calibration`

use iwmsim_core::{Manoeuvre, NoRecorder, Scenario};

const SPEEDS_KMH: [f64; 4] = [20.0, 40.0, 60.0, 80.0];
const TARGET: f64 = 0.24;

fn distance(k_u: f64, speed_kmh: f64, eps_x: f64) -> f64 {
    let mut s = Scenario { manoeuvre: Manoeuvre::EmergencyBraking { speed_kmh, lead_in_s: 2.0 }, ..Default::default() };
    s.motor.srm.uemf_scale = k_u;
    s.motor.eccentricity.static_x = eps_x;
    s.motor.allow_unstable = true;
    let o = s.build().expect("valid").run(&mut NoRecorder).expect("run");
    o.metrics.vehicle.braking_distance_m.expect("stopped")
}

fn mean_increase(k_u: f64) -> f64 {
    let base: Vec<f64> = SPEEDS_KMH.iter().map(|&v| distance(k_u, v, 0.0)).collect();
    SPEEDS_KMH.iter().zip(&base).map(|(&v, &b)| distance(k_u, v, 0.4) / b - 1.0).sum::<f64>() / SPEEDS_KMH.len() as f64
}

fn main() {
    // The increase grows monotonically with k_u: bisect on [0.2, 1].
    let (mut lo, mut hi) = (0.2, 1.0);
    println!("| k_u | mean ΔS_bra at ε_x = 0.4 |");
    println!("|---|---|");
    for _ in 0..12 {
        let mid = 0.5 * (lo + hi);
        let inc = mean_increase(mid);
        println!("| {mid:.4} | {:.4} |", inc);
        if inc < TARGET {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let k = 0.5 * (lo + hi);
    println!("\nk_u = {k:.3} gives a mean braking-distance increase of {:.4} (target {TARGET})", mean_increase(k));
}

//! Floquet stability of the stator–rotor gap over speed (docs/MODEL.md §11): the largest
//! multiplier and the growth rate for both structures, with the defaults and with the paper's
//! undamped bearing and Eq. (14) strength (c_sa = 0, k_u = 1).
//!
//! Run: `cargo run --release -p iwmsim-core --example floquet`

use iwmsim_core::Scenario;
use iwmsim_core::suspension::Structure;

fn main() {
    for (label, c_sa, k_u) in [("defaults", 500.0, 0.643), ("c_sa = 0, k_u = 0.643", 0.0, 0.643), ("c_sa = 0, k_u = 1", 0.0, 1.0)] {
        for structure in [Structure::Traditional, Structure::Dvas] {
            let mut s = Scenario::default();
            s.suspension.structure = structure;
            s.suspension.traditional.c_sa = c_sa;
            s.motor.srm.uemf_scale = k_u;
            s.motor.allow_unstable = true;
            let sim = s.build().unwrap();
            println!("\n{structure:?}, {label}");
            println!("| v [km/h] | rho | growth [1/s] | mean k_e/k_b | peak k_e/k_b |");
            println!("|---|---|---|---|---|");
            for v in (20..=80).step_by(10) {
                let f = sim.floquet(v as f64 / 3.6).unwrap();
                println!(
                    "| {v} | {:.5} | {:+.2} | {:.3} | {:.3} |",
                    f.multiplier, f.growth_rate, f.mean_stiffness_ratio, f.peak_stiffness_ratio
                );
            }
        }
    }
}

//! The default motoring angle table of the drive (docs/MODEL.md §13): for each speed, the
//! conduction window (θ_on, θ_off) of the largest mean motor torque at the paper's 23 A chopping
//! current, on a 1° grid (θ_on −12…6°, θ_off 16…30°), by the constant-speed motor model.
//! It prints the rows of `PAPER_MOTORING_TABLE`.
//!
//! `cargo run --release -p iwmsim-core --example motoring_angles`

use iwmsim_core::analysis::constant_speed_torque;
use iwmsim_core::motor::MotorConfig;
use iwmsim_core::motor::srm::drive::PAPER_MOTORING_TABLE;
use iwmsim_core::motor::srm::{ChoppingParams, Srm};
use iwmsim_core::units::kmh_to_ms;

fn main() {
    let m = MotorConfig::default();
    let srm = Srm::new(&m.srm, Default::default(), m.longitudinal_uemf);
    let r_e = iwmsim_core::suspension::QuarterCar::default().r_e;
    println!("speed_kmh  theta_on  theta_off  mean_torque_Nm  (table: on, off)");
    for &(kmh, t_on, t_off) in &PAPER_MOTORING_TABLE {
        let omega = kmh_to_ms(kmh) / r_e;
        let mut best = (f64::MIN, 0.0, 0.0);
        for on in (-12..=6).map(f64::from) {
            for off in (16..=30).map(f64::from) {
                let c = ChoppingParams { theta_on_deg: Some(on), theta_off_deg: Some(off), current_limit: 23.0, ..m.control };
                let t = constant_speed_torque(&srm, &c, omega, 1e-5, 3, 4, iwmsim_core::Integrator::Reference).mean;
                if t > best.0 {
                    best = (t, on, off);
                }
            }
        }
        println!("{kmh:9}  {:8}  {:9}  {:14.2}  ({t_on}, {t_off})", best.1, best.2, best.0);
    }
}

//! A co-simulation loop: an ABS written outside iwmsim (a PI on the wheel slip, sampled at
//! 1 kHz) drives the corner's hydraulic brake through the stepping API's `brake_torque_cmd`,
//! the way an ABS under test would through an FMU.
//!
//! Run: `cargo run --release -p iwmsim --example cosim`

use iwmsim::core::control::BrakeControllerSpec;
use iwmsim::{ExternalInputs, NoRecorder, Override, Source, scenario_file};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // The default stop (40 km/h, dry asphalt), with the brake taken over from outside.
    let resolved = scenario_file::resolve(&Source::Default, &[Override::new("brake.controller.kind", "external")])?;
    assert_eq!(resolved.brake.controller, BrakeControllerSpec::External);
    let sim = resolved.build()?;
    let (kp, ki, target, period) = (8000.0, 1.5e5, 0.17, 1e-3);
    let mut integral = 0.0;

    let mut st = sim.start();
    st.advance_to(0.0, &mut NoRecorder)?; // the lead-in, at constant speed
    let mut k = 0;
    println!("{:>6} {:>8} {:>7} {:>10}", "t [s]", "v [m/s]", "slip", "T_cmd [N*m]");
    while !st.done() {
        let slip = st.channel("slip").unwrap_or(0.0);
        let v = st.state().body.v;
        // A PI on the slip error with anti-windup, held at low speed like a production ABS.
        let error = slip - target;
        let cmd = if v > 0.3 {
            integral = (integral + ki * period * error).clamp(-3000.0, 0.0);
            (kp * error + integral).clamp(-3000.0, 0.0)
        } else {
            st.inputs().brake_torque_cmd
        };
        st.set_inputs(ExternalInputs { brake_torque_cmd: cmd, ..Default::default() })?;
        if k % 100 == 0 {
            println!("{:>6.2} {:>8.3} {:>7.3} {:>10.1}", st.time(), v, slip, cmd);
        }
        k += 1;
        st.advance_to(k as f64 * period, &mut NoRecorder)?;
    }
    let outcome = st.finish(&mut NoRecorder);
    let m = &outcome.metrics;
    println!(
        "stopped in {:.3} m and {:.3} s ({:.3} x the ideal bound); the built-in ABS: run `iwmsim run`",
        m.vehicle.braking_distance_m.unwrap_or(f64::NAN),
        m.vehicle.braking_duration_s.unwrap_or(f64::NAN),
        m.vehicle.braking_distance_ratio.unwrap_or(f64::NAN)
    );
    Ok(())
}

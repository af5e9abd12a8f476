//! Physics tests of the core: closed-form cases, physical invariants and full runs.
//! Every reference value says where it comes from.
#![allow(clippy::field_reassign_with_default)]

mod braking;
mod full_car;
mod half_car;
mod structure;
mod tire_road;

use iwmsim_core::*;

fn run(s: &Scenario) -> Outcome {
    s.build().expect("valid scenario").run(&mut NoRecorder).expect("run completes")
}

/// The run of `s` with every sample recorded.
fn record(s: &Scenario) -> (Outcome, Vec<Sample>) {
    let mut rec = VecRecorder::default();
    let out = s.build().expect("valid scenario").run(&mut rec).expect("run completes");
    (out, rec.samples)
}

/// A corner's states and main outputs, as one row (a vehicle's corner against the quarter car's).
fn corner_row(c: &CornerSample) -> Vec<f64> {
    let mut row = c.state.to_array().to_vec();
    let o = &c.outputs;
    row.extend([o.slip, o.f_x, o.vertical.f_z, o.vertical.rattle, o.motor.eps_y, o.motor.f_uv, o.motor.torque]);
    row
}

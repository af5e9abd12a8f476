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

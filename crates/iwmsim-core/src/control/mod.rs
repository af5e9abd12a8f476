//! Sampled controllers: the hydraulic brake with its slip-tracking PID ([`brake`]) and the
//! drive's speed loop and traction control ([`drive`]); a vehicle's open-loop steering
//! ([`steer`]).
//!
//! Controllers run outside the derivative, each at its own sample period (an integer number of
//! integration steps); their outputs are held over the steps in between (zero-order hold). This
//! is the synchronize/advance split of Chrono::Vehicle. A machine's own controllers (the SRM's
//! current chopper) live with the machine ([`crate::motor`]); nothing here knows what machine
//! a corner has.

pub mod brake;
pub mod drive;
pub mod steer;

pub use brake::{Actuator, BrakeController, BrakeControllerSpec, ConstantBrake, LoadProportionalBrake, SlipPid, SlipPidParams};
pub use drive::{DriveController, DriveDemand, DriveGains, TorqueEnvelope, TractionGains};
pub use steer::{OpenLoopSteer, Path, PathDriver, Steering};

use crate::error::Result;
use crate::params::invalid;

/// What a corner's controllers can measure at a sample instant.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Measurements {
    /// t — time \[s\] (0 at the brake onset).
    pub t: f64,
    /// v — vehicle speed \[m/s\].
    pub v: f64,
    /// ω — wheel speed \[rad/s\].
    pub omega: f64,
    /// λ — slip ratio \[–\].
    pub slip: f64,
}

/// A sampled controller: it reads measurements and writes what it commands.
pub trait Controller {
    /// What it commands (written at each sample, held in between).
    type Command;

    /// Runs one sample.
    fn sample(&mut self, m: &Measurements, command: &mut Self::Command);
}

/// A controller with its sample period expressed as a whole number of integration steps.
#[derive(Debug, Clone, PartialEq)]
pub struct Sampled<C> {
    /// The controller.
    pub controller: C,
    /// It samples every `every` steps (≥ 1), starting at the first step of its phase.
    pub every: u64,
}

impl<C> Sampled<C> {
    /// Wraps `controller` sampled at `period` \[s\] on a loop of step `dt` \[s\]; the period must be
    /// a whole multiple of the step. `name` is used in the error.
    pub fn new(controller: C, period: f64, dt: f64, name: &str) -> Result<Self> {
        Ok(Self { controller, every: whole_steps(period, dt, name)? })
    }

    /// Whether `step` (counted from the start of the controller's phase) is a sample instant.
    #[inline(always)]
    pub fn due(&self, step: u64) -> bool {
        step.is_multiple_of(self.every)
    }
}

impl<C: Controller> Sampled<C> {
    /// Samples if `step` (counted from the start of the controller's phase) is a sample instant.
    #[inline(always)]
    pub fn tick(&mut self, step: u64, m: &Measurements, command: &mut C::Command) {
        if self.due(step) {
            self.controller.sample(m, command);
        }
    }
}

/// The number of steps of size `dt` \[s\] in `period` \[s\], which must be a whole multiple (≥ 1) of
/// the step; `name` is the parameter named in the error.
pub fn whole_steps(period: f64, dt: f64, name: &str) -> Result<u64> {
    let ratio = period / dt;
    let every = ratio.round();
    if every >= 1.0 && (ratio - every).abs() <= 1e-6 * ratio.max(1.0) {
        Ok(every as u64)
    } else {
        Err(invalid(name, period, format!("a whole multiple (>= 1) of simulation.dt = {dt} s")))
    }
}

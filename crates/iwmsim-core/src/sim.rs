//! The time loop: controllers sample, inputs are held over the step (zero-order hold), the plant
//! advances by one fixed RK4 step, a recorder receives samples at the output rate, stop
//! conditions end the run, and the metrics accumulate on the fly.
//!
//! Time `t` is 0 at the brake onset (the start of the measurement window); an optional lead-in
//! at constant speed runs before it, at negative times and at its own step `lead_in_dt` (the brake
//! released and the motor de-energised), so the suspension enters the window in its stationary
//! random response rather than at rest. After every step the phase currents are clamped at zero
//! (the diodes), the air gap is checked, then every state for divergence.

use crate::control::{BrakeController, Inputs, Sampled};
use crate::error::{Error, Result};
use crate::integrate::rk4_step;
use crate::metrics::{Accumulator, BrakingWindow, Metrics, MotorEnergy};
use crate::motor::CurrentChopper;
use crate::suspension::VERTICAL_LEN;
use crate::vehicle::{Corner, HEAD_LEN, Outputs, STATE_LEN, State};

/// Receives recorded samples.
pub trait Recorder {
    /// One sample at time `t` [s]: state, outputs of the same evaluation, and held inputs.
    fn record(&mut self, t: f64, s: &State, o: &Outputs, u: &Inputs);
}

/// Discards every sample.
#[derive(Debug, Default, Clone, Copy)]
pub struct NoRecorder;

impl Recorder for NoRecorder {
    fn record(&mut self, _t: f64, _s: &State, _o: &Outputs, _u: &Inputs) {}
}

/// One recorded sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// t [s].
    pub t: f64,
    /// State.
    pub state: State,
    /// Outputs.
    pub outputs: Outputs,
    /// Inputs.
    pub inputs: Inputs,
}

/// Keeps every sample in memory.
#[derive(Debug, Default, Clone)]
pub struct VecRecorder {
    /// The samples, in time order.
    pub samples: Vec<Sample>,
}

impl Recorder for VecRecorder {
    fn record(&mut self, t: f64, s: &State, o: &Outputs, u: &Inputs) {
        self.samples.push(Sample { t, state: *s, outputs: *o, inputs: *u });
    }
}

/// What the measurement window of a run is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Window {
    /// Brake from the onset until the speed falls below `v_stop`.
    Braking,
    /// Hold the speed for a duration [s] or a distance [m], whichever is given.
    Cruise {
        /// Window length [s].
        duration: Option<f64>,
        /// Window length [m].
        distance: Option<f64>,
    },
}

/// Time grid and stop rules of a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plan {
    /// Δt — integration step [s].
    pub dt: f64,
    /// Record every this many steps.
    pub output_every: u64,
    /// Steps of constant-speed lead-in before the window.
    pub lead_in_steps: u64,
    /// Step of the lead-in [s], a whole multiple of `dt`: the lead-in runs at constant speed
    /// with the brake released and the motor de-energised, the motor-free model, which is
    /// converged at a coarser step (docs/MODEL.md).
    pub lead_in_dt: f64,
    /// Record every this many lead-in steps.
    pub lead_in_output_every: u64,
    /// v0 — initial speed [m/s].
    pub v0: f64,
    /// The window.
    pub window: Window,
    /// v_stop — speed that ends a braking run [m/s].
    pub v_stop: f64,
    /// Longest window [s]; a braking run that has not stopped by then ends with
    /// [`StopReason::TimeLimit`].
    pub t_max: f64,
}

/// Why a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StopReason {
    /// The speed fell below v_stop.
    Stopped,
    /// The cruise window was complete.
    WindowComplete,
    /// The time limit was reached first.
    TimeLimit,
}

impl StopReason {
    /// Lower-case name for summaries.
    pub fn as_str(self) -> &'static str {
        match self {
            StopReason::Stopped => "stopped",
            StopReason::WindowComplete => "window_complete",
            StopReason::TimeLimit => "time_limit",
        }
    }
}

/// Result of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// Metrics over the window.
    pub metrics: Metrics,
    /// Why it ended.
    pub stop: StopReason,
    /// Final state.
    pub final_state: State,
    /// Integration steps taken (lead-in included).
    pub steps: u64,
}

/// A model ready to run: the corner, its controllers and the plan.
#[derive(Debug, Clone)]
pub struct Simulation {
    /// The plant.
    pub corner: Corner,
    /// The brake controller.
    pub brake: Sampled<BrakeController>,
    /// The motor's current chopper (with the motor modelled).
    pub chopper: Option<Sampled<CurrentChopper>>,
    /// Static UEMF stability ratio: peak linearised UEMF stiffness over the bearing stiffness
    /// (with the motor modelled; ≥ 1 is statically unstable).
    pub uemf_stability_ratio: Option<f64>,
    /// The time grid and window.
    pub plan: Plan,
}

/// Bounds past which a state counts as diverged.
fn state_limit(index: usize) -> f64 {
    match index {
        0 => 1e7,                                    // x [m]
        1 => 1e3,                                    // v [m/s]
        2 => 1e5,                                    // ω [rad/s]
        3 => 1e9,                                    // θ [rad]
        4 => 1e6,                                    // T_hyd [N·m]
        5..=8 => 1e4,                                // phase currents [A]
        9..=11 => 1e10,                              // energies [J]
        i if i < HEAD_LEN + VERTICAL_LEN / 2 => 1.0, // positions [m]
        _ => 1e3,                                    // vertical velocities [m/s]
    }
}

impl Simulation {
    /// ABS target slip, if the brake is an ABS.
    pub fn abs_target(&self) -> Option<f64> {
        match &self.brake.controller {
            BrakeController::AbsPid(p) => Some(p.target()),
            _ => None,
        }
    }

    /// Runs to the end of the window, sending samples to `rec`.
    pub fn run(&mut self, rec: &mut impl Recorder) -> Result<Outcome> {
        let plan = self.plan;
        let braking = matches!(plan.window, Window::Braking);
        let lead = plan.lead_in_steps;
        let t0 = -(lead as f64) * plan.lead_in_dt;
        let mut s = self.corner.initial_state(plan.v0);
        let mut u = Inputs { hold_speed: true, ..Default::default() };
        let mut acc = Accumulator::default();
        let peak_mu = self.corner.friction.peak_mu();
        let target = self.abs_target();
        let names = self.corner.suspension.state_names();
        let limits: [f64; STATE_LEN] = std::array::from_fn(state_limit);
        let mut x_onset = 0.0;
        let mut e_onset = s;
        let mut n: u64 = 0;
        let mut ds = State::default();
        let (stop, braking_window, t_end) = loop {
            let in_window = n >= lead;
            let (t, dt) =
                if in_window { ((n - lead) as f64 * plan.dt, plan.dt) } else { (t0 + n as f64 * plan.lead_in_dt, plan.lead_in_dt) };
            if n == lead {
                x_onset = s.x;
                e_onset = s;
            }
            u.hold_speed = !in_window || !braking;
            self.corner.road.ensure(s.x + 4.0 * dt * s.v.abs() + 1.0);
            let m = self.corner.measure(t, &s);
            if in_window && braking {
                self.brake.tick(n - plan.lead_in_steps, &m, &mut u);
                if let Some(c) = &mut self.chopper {
                    c.tick(n - plan.lead_in_steps, &m, &mut u);
                }
            }
            if self.corner.actuator.tau == 0.0 {
                s.brake_torque = u.brake_torque_cmd;
            }
            let out = self.corner.derivative(&s, &u, &mut ds);
            let record = if in_window { (n - lead).is_multiple_of(plan.output_every) } else { n.is_multiple_of(plan.lead_in_output_every) };
            if record {
                rec.record(t, &s, &out, &u);
            }
            if in_window {
                let abs_on = match &self.brake.controller {
                    BrakeController::AbsPid(p) if braking && p.active(s.v) => Some(p.target()),
                    _ => None,
                };
                acc.add(dt, &out, &s, abs_on);
            }

            let prev = s;
            let mut x = s.to_array();
            let k1 = ds.to_array();
            let corner = &self.corner;
            let held = u;
            rk4_step::<STATE_LEN>(&mut x, dt, &k1, |y, dy| {
                let st = State::from_array(y);
                let mut d = State::default();
                corner.derivative(&st, &held, &mut d);
                *dy = d.to_array();
            });
            n += 1;
            let t_new = t + dt;
            // The air gap first: a closing gap is the physical cause of any blow-up that follows.
            let next = State::from_array(&x);
            if let Some(motor) = &self.corner.motor {
                let (ex, ey) = motor.eccentricities(self.corner.suspension.eps_y(&next.vertical));
                for (axis, e) in [("y", ey), ("x", ex)] {
                    if e.abs() >= motor.air_gap {
                        return Err(Error::AirGapClosed { t: t_new, axis, eccentricity: e, air_gap: motor.air_gap });
                    }
                }
            }
            // Branch-free check (NaN fails `<=`); the offending state is looked up only on failure.
            let mut ok = true;
            for i in 0..STATE_LEN {
                ok &= x[i].abs() <= limits[i];
            }
            if !ok {
                let i = (0..STATE_LEN).find(|&i| x[i].is_nan() || x[i].abs() > limits[i]).expect("a state failed the check");
                let state = if i < HEAD_LEN { State::HEAD_NAMES[i] } else { names[i - HEAD_LEN] };
                return Err(Error::Diverged { t: t_new, state, value: x[i], limit: limits[i] });
            }
            s = next;
            // The diodes block a reverse current: a step that ends a demagnetisation overshoots
            // zero by at most one step's decay, which is removed here.
            for i in s.currents.iter_mut() {
                *i = i.max(0.0);
            }

            if !in_window {
                continue;
            }
            if braking && s.v < plan.v_stop {
                // Interpolate the crossing inside the step.
                let frac = ((prev.v - plan.v_stop) / (prev.v - s.v)).clamp(0.0, 1.0);
                let duration = t_new - dt * (1.0 - frac);
                let distance = prev.x + frac * (s.x - prev.x) - x_onset;
                let bw = BrakingWindow { v_stop: plan.v_stop, duration, distance, peak_mu, slope: self.corner.slope };
                break (StopReason::Stopped, Some(bw), t_new);
            }
            if let Window::Cruise { duration, distance } = plan.window {
                let done_t = duration.is_some_and(|d| t_new >= d - 0.5 * dt);
                let done_x = distance.is_some_and(|d| s.x - x_onset >= d);
                if done_t || done_x {
                    break (StopReason::WindowComplete, None, t_new);
                }
            }
            if t_new >= plan.t_max - 0.5 * dt {
                break (StopReason::TimeLimit, None, t_new);
            }
        };
        let out = self.corner.derivative(&s, &u, &mut ds);
        rec.record(t_end, &s, &out, &u);
        let distance = braking_window.map_or(s.x - x_onset, |b| b.distance);
        let energy = MotorEnergy {
            electrical: s.energy_electrical - e_onset.energy_electrical,
            copper: s.energy_copper - e_onset.energy_copper,
            mechanical: s.energy_mechanical - e_onset.energy_mechanical,
        };
        let air_gap = self.corner.motor.as_ref().map(|m| m.air_gap);
        let metrics = acc.finish(plan.v0, distance, braking_window, target, air_gap, energy);
        Ok(Outcome { metrics, stop, final_state: s, steps: n })
    }
}

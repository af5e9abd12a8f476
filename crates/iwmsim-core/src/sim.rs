//! The time loop: controllers sample, inputs are held over the step (zero-order hold), the plant
//! advances by one fixed RK4 step, a recorder receives samples at the output rate, stop
//! conditions end the run, and the metrics accumulate on the fly.
//!
//! A [`Simulation`] is the built model; it is never changed by running it, so running it twice
//! gives the same result bit for bit. [`Simulation::start`] gives a [`Stepper`], one run in
//! progress, which a caller advances step by step ([`Stepper::step`], [`Stepper::advance_to`]),
//! setting [`ExternalInputs`] between steps and reading every channel after each step
//! ([`Stepper::sample`], [`Stepper::channel`]): the synchronize/advance split of
//! Chrono::Vehicle and of an FMI co-simulation step. [`Simulation::run`] is that same stepper
//! driven to the end.
//!
//! One step, at time `t` in state `s`: (1) at the brake onset the onset state is kept for the
//! window's distance and energies; (2) from the onset, in a braking window, the brake
//! controller and the current chopper sample (each on its own period; an `external` brake takes
//! the input `brake_torque_cmd`); (3) an ideal actuator takes the command; (4) the derivative
//! and its outputs at `(t, s)`, recorded at the output rate and added to the metrics; (5) one
//! RK4 step with the inputs held; (6) the model's checks (air gap, then divergence); (7) the
//! diode clamp; (8) the stop rules.
//!
//! Time `t` is 0 at the brake onset (the start of the measurement window); an optional lead-in
//! at constant speed runs before it, at negative times and at its own step `lead_in_dt` (the brake
//! released and the motor de-energised), so the suspension enters the window in its stationary
//! random response rather than at rest. After every step the phase currents are clamped at zero
//! (the diodes), the air gap is checked, then every state for divergence.

use crate::control::{BrakeController, Inputs, Sampled};
use crate::error::{Error, Result, invalid};
use crate::integrate::rk4_step;
use crate::metrics::{Accumulator, BrakingWindow, Metrics, MotorEnergy, Warning};
use crate::motor::{ChoppingParams, CurrentChopper};
use crate::series::{Column, columns};
use crate::vehicle::{Corner, Outputs, STATE_LEN, State};

/// Receives recorded samples.
pub trait Recorder {
    /// One sample at time `t` \[s\]: state, outputs of the same evaluation, and held inputs.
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
    /// t \[s\].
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
    /// Hold the speed for a duration \[s\] or a distance \[m\], whichever is given.
    Cruise {
        /// Window length \[s\].
        duration: Option<f64>,
        /// Window length \[m\].
        distance: Option<f64>,
    },
}

/// Time grid and stop rules of a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plan {
    /// Δt — integration step \[s\].
    pub dt: f64,
    /// Record every this many steps.
    pub output_every: u64,
    /// Steps of constant-speed lead-in before the window.
    pub lead_in_steps: u64,
    /// Step of the lead-in \[s\], a whole multiple of `dt`: the lead-in runs at constant speed
    /// with the brake released and the motor de-energised, the motor-free model, which is
    /// converged at a coarser step (docs/MODEL.md).
    pub lead_in_dt: f64,
    /// Record every this many lead-in steps.
    pub lead_in_output_every: u64,
    /// v0 — initial speed \[m/s\].
    pub v0: f64,
    /// The window.
    pub window: Window,
    /// v_stop — speed that ends a braking run \[m/s\].
    pub v_stop: f64,
    /// Longest window \[s\]; a braking run that has not stopped by then ends with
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
    /// A stepped run was finished by its caller before the window ended.
    Incomplete,
}

impl StopReason {
    /// Lower-case name for summaries.
    pub fn as_str(self) -> &'static str {
        match self {
            StopReason::Stopped => "stopped",
            StopReason::WindowComplete => "window_complete",
            StopReason::TimeLimit => "time_limit",
            StopReason::Incomplete => "incomplete",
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
    /// What is implausible about this result, if anything.
    pub warnings: Vec<Warning>,
}

/// A model ready to run: the corner, its controllers and the plan. Running it does not change
/// it (each run starts from a copy of its initial controllers and state).
#[derive(Debug, Clone)]
pub struct Simulation {
    corner: Corner,
    brake: Sampled<BrakeController>,
    chopper: Option<Sampled<CurrentChopper>>,
    chopping: Option<ChoppingParams>,
    uemf_stability_ratio: Option<f64>,
    plan: Plan,
}

/// The inputs a caller sets between steps ([`Stepper::set_inputs`]). Each is used only where
/// the scenario asks for it; the others are ignored.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ExternalInputs {
    /// T_cmd — hydraulic brake torque command \[N·m\], signed as the wheel torque (≤ 0 brakes),
    /// clamped to the actuator's \[−T_max, 0\]. Used when `brake.controller.kind = "external"`,
    /// at every step from the brake onset.
    pub brake_torque_cmd: f64,
    /// θ_on override of the current chopper \[deg\] (None: the scenario's).
    pub theta_on_deg: Option<f64>,
    /// θ_off override of the current chopper \[deg\] (None: the scenario's).
    pub theta_off_deg: Option<f64>,
    /// i_ref override of the current chopper \[A\] (None: the scenario's).
    pub current_limit: Option<f64>,
    /// z_r — road height under the tire \[m\], held over each step. Used when
    /// `road.profile.kind = "external"`.
    pub road_z: f64,
}

/// One external input: name (the field of [`ExternalInputs`] and the FMU's input variable),
/// unit, meaning and when it is used.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct InputVar {
    /// Name.
    pub name: &'static str,
    /// Unit.
    pub unit: &'static str,
    /// Meaning, and when it is used.
    pub description: &'static str,
}

impl ExternalInputs {
    /// The inputs, declared once (the FMU's input variables).
    pub const VARS: [InputVar; 5] = [
        InputVar {
            name: "brake_torque_cmd",
            unit: "N*m",
            description: "hydraulic brake torque command, signed (<= 0 brakes), used when brake.controller.kind = \"external\"",
        },
        InputVar {
            name: "theta_on_deg",
            unit: "deg",
            description: "turn-on angle of the current chopper, overriding the scenario's while set",
        },
        InputVar {
            name: "theta_off_deg",
            unit: "deg",
            description: "turn-off angle of the current chopper, overriding the scenario's while set",
        },
        InputVar { name: "current_limit", unit: "A", description: "chopping current limit, overriding the scenario's while set" },
        InputVar { name: "road_z", unit: "m", description: "road height under the tire, used when road.profile.kind = \"external\"" },
    ];
}

impl Simulation {
    /// Assembles a simulation (from [`crate::ResolvedScenario::build`]).
    pub(crate) fn new(
        corner: Corner,
        brake: Sampled<BrakeController>,
        chopper: Option<(Sampled<CurrentChopper>, ChoppingParams)>,
        uemf_stability_ratio: Option<f64>,
        plan: Plan,
    ) -> Self {
        let (chopper, chopping) = chopper.map_or((None, None), |(c, p)| (Some(c), Some(p)));
        Self { corner, brake, chopper, chopping, uemf_stability_ratio, plan }
    }

    /// The plant, as built (its road not yet generated).
    pub fn corner(&self) -> &Corner {
        &self.corner
    }

    /// The time grid and window.
    pub fn plan(&self) -> &Plan {
        &self.plan
    }

    /// The current chopper and its sample period in steps (with the motor modelled).
    pub fn chopper(&self) -> Option<&Sampled<CurrentChopper>> {
        self.chopper.as_ref()
    }

    /// Static UEMF stability ratio: peak linearised UEMF stiffness over the bearing stiffness
    /// (with the motor modelled; ≥ 1 is statically unstable).
    pub fn uemf_stability_ratio(&self) -> Option<f64> {
        self.uemf_stability_ratio
    }

    /// ABS target slip, if the brake is an ABS.
    pub fn abs_target(&self) -> Option<f64> {
        match &self.brake.controller {
            BrakeController::AbsPid(p) => Some(p.target()),
            _ => None,
        }
    }

    /// The time-series channels of this model, in CSV order.
    pub fn columns(&self) -> Vec<Column> {
        columns(self.corner.suspension.structure())
    }

    /// A fresh run at the start of the lead-in.
    pub fn start(&self) -> Stepper {
        let mut corner = self.corner.clone();
        let plan = self.plan;
        let s = corner.initial_state(plan.v0);
        let limits = corner.state_limits();
        let peak_mu = corner.friction.peak_mu();
        Stepper {
            target: self.abs_target(),
            corner,
            brake: self.brake.clone(),
            chopper: self.chopper.clone(),
            chopping: self.chopping,
            plan,
            limits,
            peak_mu,
            n: 0,
            s,
            u: Inputs { hold_speed: true, ..Default::default() },
            inputs: ExternalInputs::default(),
            acc: Accumulator::default(),
            x_onset: 0.0,
            e_onset: s,
            end: None,
            failed: None,
        }
    }

    /// Runs to the end of the window, sending samples to `rec`.
    pub fn run(&self, rec: &mut impl Recorder) -> Result<Outcome> {
        let mut stepper = self.start();
        while !stepper.done() {
            stepper.step(rec)?;
        }
        Ok(stepper.finish(rec))
    }
}

/// How a run ended: the reason, the completed stop if any, and the end time \[s\].
#[derive(Debug, Clone, Copy, PartialEq)]
struct End {
    stop: StopReason,
    braking: Option<BrakingWindow>,
    t: f64,
}

/// One run in progress (module docs): step it, set its inputs between steps, read its channels.
#[derive(Debug, Clone)]
pub struct Stepper {
    corner: Corner,
    brake: Sampled<BrakeController>,
    chopper: Option<Sampled<CurrentChopper>>,
    chopping: Option<ChoppingParams>,
    plan: Plan,
    limits: [f64; STATE_LEN],
    peak_mu: f64,
    target: Option<f64>,
    n: u64,
    s: State,
    u: Inputs,
    inputs: ExternalInputs,
    acc: Accumulator,
    x_onset: f64,
    e_onset: State,
    end: Option<End>,
    failed: Option<Error>,
}

impl Stepper {
    /// Time of the current state \[s\] (negative during the lead-in, 0 at the brake onset).
    pub fn time(&self) -> f64 {
        if let Some(end) = self.end {
            return end.t;
        }
        let plan = &self.plan;
        let lead = plan.lead_in_steps;
        if self.n >= lead { (self.n - lead) as f64 * plan.dt } else { -(lead as f64) * plan.lead_in_dt + self.n as f64 * plan.lead_in_dt }
    }

    /// The step that the next [`Stepper::step`] takes \[s\].
    pub fn next_step_size(&self) -> f64 {
        if self.n >= self.plan.lead_in_steps { self.plan.dt } else { self.plan.lead_in_dt }
    }

    /// Whether the window has ended (a stop, a complete cruise or the time limit).
    pub fn done(&self) -> bool {
        self.end.is_some()
    }

    /// Integration steps taken so far (lead-in included).
    pub fn steps(&self) -> u64 {
        self.n
    }

    /// The current state.
    pub fn state(&self) -> &State {
        &self.s
    }

    /// The inputs held over the last step (written by the controllers).
    pub fn held_inputs(&self) -> &Inputs {
        &self.u
    }

    /// The external inputs in force.
    pub fn inputs(&self) -> &ExternalInputs {
        &self.inputs
    }

    /// Sets the external inputs for the following steps. Each value is checked (finite; the
    /// chopper overrides against the scenario's own rules); an invalid one is refused and
    /// nothing changes.
    pub fn set_inputs(&mut self, inputs: ExternalInputs) -> Result<()> {
        for (name, v) in [("inputs.brake_torque_cmd", inputs.brake_torque_cmd), ("inputs.road_z", inputs.road_z)] {
            if !v.is_finite() {
                return Err(invalid(name, v, "a finite number"));
            }
        }
        if let (Some(base), Some(chopper)) = (self.chopping, &mut self.chopper) {
            let p = ChoppingParams {
                theta_on_deg: inputs.theta_on_deg.unwrap_or(base.theta_on_deg),
                theta_off_deg: inputs.theta_off_deg.unwrap_or(base.theta_off_deg),
                current_limit: inputs.current_limit.unwrap_or(base.current_limit),
                ..base
            };
            // The scenario's own rules, the error renamed to the input.
            p.validate("motor.control").map_err(|e| match e {
                Error::InvalidParameter { name, value, unit, expected } => {
                    Error::InvalidParameter { name: name.replace("motor.control.", "inputs."), value, unit, expected }
                }
                other => other,
            })?;
            chopper.controller.set_window(&p);
        }
        self.corner.road.set_external(inputs.road_z);
        self.inputs = inputs;
        Ok(())
    }

    /// The outputs at the current state with the inputs held over the last step, as the
    /// time series records them.
    pub fn sample(&self) -> Sample {
        let mut ds = State::default();
        let outputs = self.corner.derivative(&self.s, &self.u, &mut ds);
        Sample { t: self.time(), state: self.s, outputs, inputs: self.u }
    }

    /// One time-series channel by name (as in the CSV header, without the unit) at the
    /// current state, or None for an unknown name.
    pub fn channel(&self, name: &str) -> Option<f64> {
        let column = columns(self.corner.suspension.structure()).into_iter().find(|c| c.name == name)?;
        Some(column.value(&self.sample()))
    }

    /// Advances by one step (module docs), sending the step's sample to `rec` at the output
    /// rate. A step after the end does nothing. A failed step (the air gap closed, a state
    /// diverged) ends the run: the state stays the one before it, and every later step
    /// returns the same error.
    pub fn step(&mut self, rec: &mut impl Recorder) -> Result<()> {
        if let Some(e) = &self.failed {
            return Err(e.clone());
        }
        if self.end.is_some() {
            return Ok(());
        }
        let plan = self.plan;
        let braking = matches!(plan.window, Window::Braking);
        let lead = plan.lead_in_steps;
        let n = self.n;
        let in_window = n >= lead;
        let t = self.time();
        let dt = self.next_step_size();
        let mut s = self.s;
        let u = &mut self.u;
        if n == lead {
            self.x_onset = s.x;
            self.e_onset = s;
        }
        u.hold_speed = !in_window || !braking;
        self.corner.road.ensure(s.x + 4.0 * dt * s.v.abs() + 1.0);
        let m = self.corner.measure(t, &s);
        if in_window && braking {
            if let BrakeController::External(c) = &mut self.brake.controller {
                c.command = self.inputs.brake_torque_cmd.clamp(-self.corner.actuator.torque_max, 0.0);
            }
            self.brake.tick(n - lead, &m, u);
            if let Some(c) = &mut self.chopper {
                c.tick(n - lead, &m, u);
            }
        }
        self.corner.apply_ideal_actuator(&mut s, u);
        let mut ds = State::default();
        let out = self.corner.derivative(&s, u, &mut ds);
        let record = if in_window { (n - lead).is_multiple_of(plan.output_every) } else { n.is_multiple_of(plan.lead_in_output_every) };
        if record {
            rec.record(t, &s, &out, u);
        }
        if in_window {
            let abs_on = match &self.brake.controller {
                BrakeController::AbsPid(p) if braking && p.active(s.v) => Some(p.target()),
                _ => None,
            };
            self.acc.add(dt, &out, &s, abs_on);
        }

        let prev = s;
        let mut x = s.to_array();
        let k1 = ds.to_array();
        let corner = &self.corner;
        let held = *u;
        rk4_step::<STATE_LEN>(&mut x, dt, &k1, |y, dy| {
            let st = State::from_array(y);
            let mut d = State::default();
            corner.derivative(&st, &held, &mut d);
            *dy = d.to_array();
        });
        let t_new = t + dt;
        let mut next = State::from_array(&x);
        if let Err(e) = corner.check_step(t_new, &next, &x, &self.limits) {
            self.failed = Some(e.clone());
            return Err(e);
        }
        corner.clamp_diodes(&mut next);
        self.s = next;
        self.n += 1;
        let s = next;

        if !in_window {
            return Ok(());
        }
        if braking && s.v < plan.v_stop {
            // Interpolate the crossing inside the step.
            let frac = ((prev.v - plan.v_stop) / (prev.v - s.v)).clamp(0.0, 1.0);
            let duration = t_new - dt * (1.0 - frac);
            let distance = prev.x + frac * (s.x - prev.x) - self.x_onset;
            let bw = BrakingWindow { v_stop: plan.v_stop, duration, distance, peak_mu: self.peak_mu, slope: self.corner.slope };
            self.end = Some(End { stop: StopReason::Stopped, braking: Some(bw), t: t_new });
        } else if let Window::Cruise { duration, distance } = plan.window
            && (duration.is_some_and(|d| t_new >= d - 0.5 * dt) || distance.is_some_and(|d| s.x - self.x_onset >= d))
        {
            self.end = Some(End { stop: StopReason::WindowComplete, braking: None, t: t_new });
        } else if t_new >= plan.t_max - 0.5 * dt {
            self.end = Some(End { stop: StopReason::TimeLimit, braking: None, t: t_new });
        }
        Ok(())
    }

    /// Steps until the time reaches `t` \[s\] or the window ends, recording into `rec`. `t` must
    /// lie on the time grid (a whole number of steps from the start, within a millionth of a
    /// step) and not before the current time; otherwise nothing is done and the error names it.
    pub fn advance_to(&mut self, t: f64, rec: &mut impl Recorder) -> Result<()> {
        let target = self.step_index(t)?;
        if target < self.n && self.end.is_none() {
            return Err(invalid("t", t, format!("a time not before the current time {} s", self.time())));
        }
        while self.n < target && self.end.is_none() {
            self.step(rec)?;
        }
        Ok(())
    }

    /// The step count at which the time is `t`, if `t` is on the grid.
    fn step_index(&self, t: f64) -> Result<u64> {
        let plan = &self.plan;
        let lead = plan.lead_in_steps;
        let t0 = -(lead as f64) * plan.lead_in_dt;
        let (k, base, h) = if t >= 0.0 { (t / plan.dt, lead, plan.dt) } else { ((t - t0) / plan.lead_in_dt, 0, plan.lead_in_dt) };
        let whole = k.round();
        if !t.is_finite() || t < t0 - 1e-6 * h || (k - whole).abs() > 1e-6 * whole.max(1.0) {
            return Err(invalid(
                "t",
                t,
                format!("a time on the step grid: from {t0} s in steps of {} s, then from 0 s in steps of {} s", plan.lead_in_dt, plan.dt),
            ));
        }
        Ok(base + whole.max(0.0) as u64)
    }

    /// Ends the run: records the final sample into `rec` and returns the metrics over the
    /// window. Before the window has ended the outcome says [`StopReason::Incomplete`].
    pub fn finish(self, rec: &mut impl Recorder) -> Outcome {
        let end = self.end.unwrap_or(End { stop: StopReason::Incomplete, braking: None, t: self.time() });
        let s = self.s;
        let mut ds = State::default();
        let out = self.corner.derivative(&s, &self.u, &mut ds);
        rec.record(end.t, &s, &out, &self.u);
        let distance = end.braking.map_or(s.x - self.x_onset, |b| b.distance);
        let e0 = &self.e_onset;
        let energy = MotorEnergy {
            electrical: s.energy_electrical - e0.energy_electrical,
            copper: s.energy_copper - e0.energy_copper,
            mechanical: s.energy_mechanical - e0.energy_mechanical,
        };
        let air_gap = self.corner.motor.as_ref().map(|m| m.air_gap);
        let metrics = self.acc.finish(self.plan.v0, distance, end.braking, self.target, air_gap, energy);
        let mut warnings = Vec::new();
        let v0 = self.plan.v0;
        // A braking window whose speed rose by more than 1 % of v0 (or 0.05 m/s): the motor's
        // first milliseconds may lift it by a hair before the brake builds up, never by this.
        if matches!(self.plan.window, Window::Braking) && metrics.peak_speed_m_s > v0 + (0.01 * v0).max(0.05) {
            warnings.push(Warning::AcceleratedUnderBraking {
                v0,
                peak_speed: metrics.peak_speed_m_s,
                f_ul_mean: metrics.uemf_longitudinal_mean_n,
                uemf_work: metrics.uemf_longitudinal_work_j,
            });
        }
        if let Some(motor) = &self.corner.motor {
            let fitted_max = motor.magnetics.fitted_current_max();
            if metrics.peak_phase_current_a > fitted_max {
                warnings.push(Warning::CurrentBeyondFit { peak_current: metrics.peak_phase_current_a, fitted_max });
            }
        }
        Outcome { metrics, stop: end.stop, final_state: s, steps: self.n, warnings }
    }
}

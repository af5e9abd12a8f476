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

use std::cell::RefCell;
use std::collections::HashMap;
use std::sync::{Arc, Mutex};

use crate::control::{BrakeController, Inputs, Measurements, Sampled, SlipPid};
use crate::error::{Error, Result, invalid};
use crate::integrate::{Rates, rk4_step_rates};
use crate::metrics::{Accumulator, BrakingWindow, Metrics, MotorEnergy, Warning};
use crate::motor::{ChoppingParams, CurrentChopper, DriveController, Electrics, MAX_PHASES, PhaseSwitch, Srm};
use crate::multirate::{
    E_CU, E_ELEC, E_MECH, FAST_LEN, FastFit, HYD, Linear, Moments, Nodes, OMEGA, SLOW_LEN, SlowTrend, WheelNode, advance_currents,
    correct_onto_flux, currents_of, dense_weights, evaluate_node, fast_of, join, slow_of,
};
use crate::series::{Column, columns};
use crate::suspension::VERTICAL_LEN;
use crate::tire::slip_ratio;
use crate::vehicle::{Corner, Outputs, STATE_LEN, State};

/// Receives recorded samples.
///
/// The time loop takes its recorder as `&mut dyn Recorder`: it calls it only at the output rate
/// (one call per output interval, against a hundred or more fine steps), and a trait object
/// keeps the loop compiled once, in this crate, rather than once per recorder type in every crate
/// that runs it.
pub trait Recorder {
    /// One sample at time `t` \[s\]: state, outputs of the same evaluation, and held inputs.
    fn record(&mut self, t: f64, s: &State, o: &Outputs, u: &Inputs);

    /// Whether the samples of the lead-in (t < 0) are wanted. A recorder that discards them
    /// says so, and inside [`with_shared_lead_ins`] its run may start from a shared onset.
    fn records_lead_in(&self) -> bool {
        true
    }
}

// The entry points that run the time loop take `&mut dyn Recorder`. Should one become generic
// again, these coercions stop compiling (the reason is on the trait above).
const _: fn(&Simulation, &mut dyn Recorder) -> Result<Outcome> = Simulation::run;
const _: fn(&mut Stepper, &mut dyn Recorder) -> Result<()> = Stepper::step;
const _: fn(&mut Stepper, f64, &mut dyn Recorder) -> Result<()> = Stepper::advance_to;
const _: fn(Stepper, &mut dyn Recorder) -> Outcome = Stepper::finish;

/// Discards every sample.
#[derive(Debug, Default, Clone, Copy)]
pub struct NoRecorder;

impl Recorder for NoRecorder {
    fn record(&mut self, _t: f64, _s: &State, _o: &Outputs, _u: &Inputs) {}

    fn records_lead_in(&self) -> bool {
        false
    }
}

/// The onset states of lead-ins, by lead-in key, that the runs inside
/// [`with_shared_lead_ins`] share (docs/MODEL.md §8, "Shared lead-ins"). One store serves one
/// study (a sweep's workers share it) and goes with it: nothing is kept beyond its owner.
#[derive(Debug, Default)]
pub struct SharedLeadIns(Mutex<HashMap<String, State>>);

impl SharedLeadIns {
    /// The number of lead-ins kept.
    pub fn len(&self) -> usize {
        self.0.lock().map_or(0, |m| m.len())
    }

    /// Whether none is kept.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The kept onset state of the lead-in `key`, if any.
    fn onset(&self, key: &str) -> Option<State> {
        self.0.lock().ok()?.get(key).copied()
    }

    /// Keeps the onset state `s` of the lead-in `key`.
    fn keep(&self, key: &str, s: State) {
        if let Ok(mut map) = self.0.lock() {
            map.insert(key.to_owned(), s);
        }
    }
}

thread_local! {
    static SHARE_LEAD_INS: RefCell<Option<Arc<SharedLeadIns>>> = const { RefCell::new(None) };
}

/// Runs `f` with the lead-ins of `store` shared across runs: a [`Simulation::run`] on this
/// thread whose recorder discards the lead-in's samples starts its window from the onset state
/// of an earlier run with the same lead-in, and keeps its own for later ones. Two runs have the
/// same lead-in when their scenarios differ only in what acts in the window alone (the surface,
/// the target slips it implies, the longitudinal eccentricity). Results are identical with and
/// without it.
pub fn with_shared_lead_ins<R>(store: &Arc<SharedLeadIns>, f: impl FnOnce() -> R) -> R {
    let was = SHARE_LEAD_INS.with(|s| s.replace(Some(Arc::clone(store))));
    let r = f();
    SHARE_LEAD_INS.with(|s| *s.borrow_mut() = was);
    r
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
    /// Cruise for a duration \[s\] or a distance \[m\], whichever is given: the speed prescribed
    /// (motor idle) or held by the drive.
    Cruise {
        /// Window length \[s\].
        duration: Option<f64>,
        /// Window length \[m\].
        distance: Option<f64>,
    },
    /// Accelerate with the drive until the speed reaches `target` \[m/s\].
    Acceleration {
        /// The speed that ends the window \[m/s\].
        target: f64,
    },
}

/// Time grid and stop rules of a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plan {
    /// Δt — integration step \[s\].
    pub dt: f64,
    /// Record every this many steps.
    pub output_every: u64,
    /// The multirate integrator in the window ([`crate::Integrator`]); otherwise the reference.
    pub multirate: bool,
    /// K — fine steps per macro step of the multirate integrator (1 with the reference).
    pub macro_every: u64,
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
    /// An acceleration reached its target speed.
    TargetReached,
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
            StopReason::TargetReached => "target_reached",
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
    /// Integration steps taken (lead-in included); in the window, fine steps of dt (with the
    /// multirate integrator, its sub-steps).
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
    drive: Option<Sampled<DriveController>>,
    uemf_stability_ratio: Option<f64>,
    plan: Plan,
    /// The motor's phase count (of the configured machine, modelled or not): the phase channels.
    phases: usize,
    /// What the lead-in depends on ([`with_shared_lead_ins`]).
    lead_in_key: String,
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
    /// T* — the motor torque demand \[N·m\] in a driven window (a cruise with `motor.mode =
    /// "drive"`, an acceleration), replacing the speed loop's or the manoeuvre's while set
    /// (None: the drive's own). Clamped to what the machine gives at the speed; traction control
    /// still caps it; negative regenerates.
    pub motor_torque_demand: Option<f64>,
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
    pub const VARS: [InputVar; 6] = [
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
        InputVar {
            name: "motor_torque_demand",
            unit: "N*m",
            description: "motor torque demand in a driven window (a driven cruise, an acceleration), replacing the drive's speed loop or the manoeuvre's torque from the first time it is set; clamped to the machine's torque at the speed, capped by traction control, negative regenerates",
        },
    ];
}

impl Simulation {
    /// Assembles a simulation (from [`crate::ResolvedScenario::build`]).
    pub(crate) fn new(
        corner: Corner,
        brake: Sampled<BrakeController>,
        chopper: Option<(Sampled<CurrentChopper>, ChoppingParams)>,
        drive: Option<Sampled<DriveController>>,
        uemf_stability_ratio: Option<f64>,
        plan: Plan,
        phases: usize,
    ) -> Self {
        let (chopper, chopping) = chopper.map_or((None, None), |(c, p)| (Some(c), Some(p)));
        Self { corner, brake, chopper, chopping, drive, uemf_stability_ratio, plan, phases, lead_in_key: String::new() }
    }

    /// The simulation with its lead-in key ([`crate::ResolvedScenario::build`]).
    pub(crate) fn with_lead_in_key(mut self, key: String) -> Self {
        self.lead_in_key = key;
        self
    }

    /// The drive controller and its sample period in steps, when the window is driven (a
    /// cruise with `motor.mode = "drive"`, an acceleration).
    pub fn drive(&self) -> Option<&Sampled<DriveController>> {
        self.drive.as_ref()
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
        columns(self.corner.suspension.structure(), self.phases)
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
            drive: self.drive.clone(),
            plan,
            phases: self.phases,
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
            fz_prev: [None; 2],
            ride_pending: 0.0,
            subs: Vec::with_capacity(plan.macro_every as usize + 1),
            pending: Vec::with_capacity(plan.macro_every as usize + 1),
            dense: (0..=plan.macro_every).map(|j| dense_weights(j as f64 / plan.macro_every as f64)).collect(),
            saturated_time: 0.0,
        }
    }

    /// Runs to the end of the window, sending samples to `rec`.
    pub fn run(&self, rec: &mut dyn Recorder) -> Result<Outcome> {
        let mut stepper = self.start();
        // Inside `with_shared_lead_ins`, the window may start from a kept onset.
        let lead = self.plan.lead_in_steps;
        let mut keep = None;
        if lead > 0
            && !rec.records_lead_in()
            && let Some(store) = SHARE_LEAD_INS.with(|s| s.borrow().clone())
        {
            match store.onset(&self.lead_in_key) {
                Some(onset) => stepper.skip_lead_in(onset),
                None => keep = Some(store),
            }
        }
        while !stepper.done() {
            stepper.step(rec)?;
            if stepper.n == lead
                && let Some(store) = keep.take()
            {
                store.keep(&self.lead_in_key, stepper.s);
            }
        }
        Ok(stepper.finish(rec))
    }
}

/// How a run ended: the reason, the completed stop if any, and the end time \[s\].
#[derive(Debug, Clone, Copy, PartialEq)]
struct End {
    stop: StopReason,
    braking: Option<BrakingWindow>,
    /// An acceleration's (duration \[s\], distance \[m\]) to its target speed.
    reached: Option<(f64, f64)>,
    t: f64,
}

/// One run in progress (module docs): step it, set its inputs between steps, read its channels.
#[derive(Debug, Clone)]
pub struct Stepper {
    corner: Corner,
    brake: Sampled<BrakeController>,
    chopper: Option<Sampled<CurrentChopper>>,
    chopping: Option<ChoppingParams>,
    drive: Option<Sampled<DriveController>>,
    plan: Plan,
    phases: usize,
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
    /// F_z at the starts of the last two macro steps, the latest first (multirate).
    fz_prev: [Option<f64>; 2],
    /// The weight \[s\] the ride metrics still owe the current state: half of the last macro
    /// step (multirate).
    ride_pending: f64,
    /// The fine sub-steps of the current macro step (multirate), kept to spare an allocation.
    subs: Vec<SubStep>,
    /// The counted sub-steps of the last macro step, whose wheel and UEMF metrics the next
    /// macro step's fast group adds (or [`Stepper::finish`]), in their order.
    pending: Vec<SubStep>,
    /// RK4's dense-output weights at the sub-steps `j/K` of a whole macro step (multirate),
    /// formed once.
    dense: Vec<[f64; 4]>,
    /// Time \[s\] the drive's speed loop spent saturated at the machine's torque limit.
    saturated_time: f64,
}

/// Adds the wheel and UEMF metrics of the sub-step `sub` of length `dt` \[s\] to `acc`.
#[inline(always)]
fn add_sub_step(acc: &mut Accumulator, motor: Option<&Srm>, dt: f64, sub: &SubStep) {
    acc.add_wheel(dt, sub.slip, sub.brake_torque, sub.omega, sub.torque, &sub.currents, sub.abs_target);
    match motor {
        Some(motor) => {
            let (ex, ey) = motor.eccentricities(sub.offset);
            let (f_uv, f_ul) = if sub.pull == [0.0; MAX_PHASES] { (0.0, 0.0) } else { motor.forces(&sub.pull, ex, ey) };
            acc.add_uemf(dt, f_uv, f_ul, ex, ey);
        }
        None => acc.add_uemf(dt, 0.0, 0.0, 0.0, 0.0),
    }
}

/// What the metrics need of one fine sub-step of a macro step, at its start.
#[derive(Debug, Clone, Copy, Default)]
struct SubStep {
    pull: [f64; MAX_PHASES],
    slip: f64,
    brake_torque: f64,
    omega: f64,
    torque: f64,
    currents: [f64; MAX_PHASES],
    abs_target: Option<f64>,
    offset: f64,
}

/// Where the fast group of a multirate macro step starts (module docs of [`crate::multirate`]).
#[derive(Debug, Clone, Copy)]
struct FastStart<'a> {
    /// The state at the macro step's start.
    s: &'a State,
    /// The time of the start \[s\].
    t: f64,
    /// The start's step in the window.
    w: u64,
    /// The macro step's sub-steps.
    k: usize,
    /// The ABS while braking.
    abs: Option<SlipPid>,
    /// Whether the brake or the drive runs the chopper, which then samples inside the step.
    controlled: bool,
}

/// The corner's full derivative under held inputs, the reference integrator's right-hand side.
struct CornerRates<'a> {
    corner: &'a Corner,
    u: Inputs,
}

impl Rates<STATE_LEN> for CornerRates<'_> {
    #[inline(always)]
    fn rates(&mut self, y: &[f64; STATE_LEN], dy: &mut [f64; STATE_LEN]) {
        let st = State::from_array(y);
        let mut d = State::default();
        self.corner.derivative(&st, &self.u, &mut d);
        *dy = d.to_array();
    }
}

impl Stepper {
    /// Starts the window from `onset`, the state a run of the same lead-in reached at the brake
    /// onset: the lead-in changes nothing of a fresh stepper but its state and step count (and
    /// the road it generates, which the window generates again the same).
    fn skip_lead_in(&mut self, onset: State) {
        self.s = onset;
        self.n = self.plan.lead_in_steps;
    }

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
        if self.n >= self.plan.lead_in_steps { self.plan.dt * self.plan.macro_every as f64 } else { self.plan.lead_in_dt }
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
        let demand = inputs.motor_torque_demand.unwrap_or(0.0);
        for (name, v) in
            [("inputs.brake_torque_cmd", inputs.brake_torque_cmd), ("inputs.road_z", inputs.road_z), ("inputs.motor_torque_demand", demand)]
        {
            if !v.is_finite() {
                return Err(invalid(name, v, "a finite number"));
            }
        }
        if let Some(d) = &mut self.drive {
            d.controller.set_external_demand(inputs.motor_torque_demand);
        }
        // A driven window's chopper is commanded by the drive: the overrides apply to braking.
        if let (Some(base), Some(chopper), None) = (self.chopping, &mut self.chopper, &self.drive) {
            let p = ChoppingParams {
                theta_on_deg: inputs.theta_on_deg.or(base.theta_on_deg),
                theta_off_deg: inputs.theta_off_deg.or(base.theta_off_deg),
                current_limit: inputs.current_limit.unwrap_or(base.current_limit),
                ..base
            };
            // The scenario's own rules, the error renamed to the input.
            p.validate("motor.control", chopper.controller.topology()).map_err(|e| match e {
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
        let column = columns(self.corner.suspension.structure(), self.phases).into_iter().find(|c| c.name == name)?;
        Some(column.value(&self.sample()))
    }

    /// The speed level a window ends at, if speed `v` \[m/s\] has crossed it: a braking window's
    /// v_stop from above, an acceleration's target from below.
    fn speed_crossed(&self, v: f64) -> Option<f64> {
        match self.plan.window {
            Window::Braking if v < self.plan.v_stop => Some(self.plan.v_stop),
            Window::Acceleration { target } if v >= target => Some(target),
            _ => None,
        }
    }

    /// The end of a window whose speed crossed `level` \[m/s\] after `duration` \[s\] and
    /// `distance` \[m\], at the end time `t` \[s\]: a stop, or an acceleration's target reached.
    fn crossing_end(&self, level: f64, duration: f64, distance: f64, t: f64) -> End {
        match self.plan.window {
            Window::Acceleration { .. } => End { stop: StopReason::TargetReached, braking: None, reached: Some((duration, distance)), t },
            _ => {
                let bw = BrakingWindow { v_stop: level, duration, distance, peak_mu: self.peak_mu, slope: self.corner.slope };
                End { stop: StopReason::Stopped, braking: Some(bw), reached: None, t }
            }
        }
    }

    /// The drive's sample at window step `w`, when one is due: the torque command into the held
    /// inputs and the chopper configured to realise it.
    fn drive_tick(&mut self, w: u64, m: &Measurements) {
        if let Some(d) = &mut self.drive
            && w.is_multiple_of(d.every)
        {
            let p = d.controller.sample(m, &mut self.u);
            if d.controller.saturated() {
                self.saturated_time += d.every as f64 * self.plan.dt;
            }
            if let Some(c) = &mut self.chopper {
                c.controller.configure(&p);
            }
        }
    }

    /// Advances by one step (module docs), sending the step's sample to `rec` at the output
    /// rate. A step after the end does nothing. A failed step (the air gap closed, a state
    /// diverged) ends the run: the state stays the one before it, and every later step
    /// returns the same error.
    #[allow(unsafe_code)]
    pub fn step(&mut self, rec: &mut dyn Recorder) -> Result<()> {
        #[cfg(target_arch = "x86_64")]
        if crate::simd::wide() {
            // SAFETY: `wide()` holds only when the processor has AVX2 and FMA (detected at run
            // time), the features `step_wide` is compiled for.
            return unsafe { self.step_wide(rec) };
        }
        self.step_baseline(rec)
    }

    /// [`Stepper::step`] compiled with AVX2 and FMA (module docs of [`crate::simd`]).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn step_wide(&mut self, rec: &mut dyn Recorder) -> Result<()> {
        self.step_body::<true>(rec)
    }

    /// [`Stepper::step`] in the baseline build.
    #[inline(always)]
    fn step_baseline(&mut self, rec: &mut dyn Recorder) -> Result<()> {
        self.step_body::<false>(rec)
    }

    /// The body of [`Stepper::step`], inlined into each of its builds (`WIDE`: the AVX2 one).
    #[inline(always)]
    fn step_body<const WIDE: bool>(&mut self, rec: &mut dyn Recorder) -> Result<()> {
        if let Some(e) = &self.failed {
            return Err(e.clone());
        }
        if self.end.is_some() {
            return Ok(());
        }
        let plan = self.plan;
        if plan.multirate && self.n >= plan.lead_in_steps {
            // The fast group compiled for the machine's phase count (one instantiation runs).
            return match self.phases {
                3 => self.macro_step::<3, WIDE>(rec),
                4 => self.macro_step::<4, WIDE>(rec),
                5 => self.macro_step::<5, WIDE>(rec),
                _ => self.macro_step::<MAX_PHASES, WIDE>(rec),
            };
        }
        let braking = matches!(plan.window, Window::Braking);
        let driving = self.drive.is_some();
        let lead = plan.lead_in_steps;
        let n = self.n;
        let in_window = n >= lead;
        let t = self.time();
        let dt = self.next_step_size();
        let mut s = self.s;
        if n == lead {
            self.x_onset = s.x;
            self.e_onset = s;
        }
        self.u.hold_speed = !in_window || !(braking || driving);
        self.corner.road.ensure(s.x + 4.0 * dt * s.v.abs() + 1.0);
        let m = self.corner.measure(t, &s);
        if in_window && braking {
            if let BrakeController::External(c) = &mut self.brake.controller {
                c.command = self.inputs.brake_torque_cmd.clamp(-self.corner.actuator.torque_max, 0.0);
            }
            self.brake.tick(n - lead, &m, &mut self.u);
        }
        if in_window && driving {
            self.drive_tick(n - lead, &m);
        }
        if in_window
            && (braking || driving)
            && let Some(c) = &mut self.chopper
        {
            c.tick(n - lead, &m, &mut self.u);
        }
        let u = &mut self.u;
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
        rk4_step_rates::<STATE_LEN>(&mut x, dt, &k1, &mut CornerRates { corner, u: *u });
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
        if let Some(level) = self.speed_crossed(s.v) {
            // Interpolate the crossing inside the step.
            let frac = ((prev.v - level) / (prev.v - s.v)).clamp(0.0, 1.0);
            let duration = t_new - dt * (1.0 - frac);
            let distance = prev.x + frac * (s.x - prev.x) - self.x_onset;
            self.end = Some(self.crossing_end(level, duration, distance, t_new));
        } else if let Window::Cruise { duration, distance } = plan.window
            && (duration.is_some_and(|d| t_new >= d - 0.5 * dt) || distance.is_some_and(|d| s.x - self.x_onset >= d))
        {
            self.end = Some(End { stop: StopReason::WindowComplete, braking: None, reached: None, t: t_new });
        } else if t_new >= plan.t_max - 0.5 * dt {
            self.end = Some(End { stop: StopReason::TimeLimit, braking: None, reached: None, t: t_new });
        }
        Ok(())
    }

    /// [`Stepper::step_macro`] as a function of its own in the build `WIDE` names (the AVX2
    /// one or the baseline), not inlined into the rest of the step: the compiler optimises the
    /// hot loop apart from the reference and lead-in paths, the other phase counts and the
    /// stepping's bookkeeping (a smaller function, fewer spills; docs/PERFORMANCE.md).
    #[allow(unsafe_code)]
    #[inline(always)]
    fn macro_step<const M: usize, const WIDE: bool>(&mut self, rec: &mut dyn Recorder) -> Result<()> {
        #[cfg(target_arch = "x86_64")]
        if WIDE {
            // SAFETY: `WIDE` is true only in `step_wide`, which runs only when the processor has
            // AVX2 and FMA (detected at run time), the features `step_macro_wide` is compiled for.
            return unsafe { self.step_macro_wide::<M>(rec) };
        }
        self.step_macro_baseline::<M>(rec)
    }

    /// [`Stepper::step_macro`] compiled with AVX2 and FMA.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    #[inline(never)]
    fn step_macro_wide<const M: usize>(&mut self, rec: &mut dyn Recorder) -> Result<()> {
        self.step_macro::<M, true>(rec)
    }

    /// [`Stepper::step_macro`] in the baseline build.
    #[inline(never)]
    fn step_macro_baseline<const M: usize>(&mut self, rec: &mut dyn Recorder) -> Result<()> {
        self.step_macro::<M, false>(rec)
    }

    /// One macro step of the multirate integrator (module docs of [`crate::multirate`]): the
    /// controllers at its start as in [`Stepper::step`], the fast group over K fine sub-steps
    /// (the chopper sampling inside them on its own period), the slow group over the macro
    /// step, then the air gap at every sub-step, the checks and the stop rules resolved to the
    /// sub-step, as the reference resolves them to its step.
    #[allow(clippy::needless_range_loop)] // the loops index several per-phase arrays at once
    #[inline(always)]
    fn step_macro<const M: usize, const WIDE: bool>(&mut self, rec: &mut dyn Recorder) -> Result<()> {
        let plan = self.plan;
        let braking = matches!(plan.window, Window::Braking);
        let n = self.n;
        let w = n - plan.lead_in_steps;
        let dt = plan.dt;
        let t = self.time();
        // The number of fine sub-steps: K, or fewer where an end known in advance (a cruise's
        // duration, the time limit) falls inside the macro step, which then ends on it.
        let steps_to = |limit: f64| ((limit - 0.5 * dt) / dt).ceil().max(1.0) as u64;
        let mut last = steps_to(plan.t_max);
        if let Window::Cruise { duration: Some(d), .. } = plan.window {
            last = last.min(steps_to(d));
        }
        let k = plan.macro_every.min(last.saturating_sub(w).max(1)) as usize;
        let h = k as f64 * dt;
        let half = 0.5 * h;
        let mut s = self.s;
        if w == 0 {
            self.x_onset = s.x;
            self.e_onset = s;
        }
        let driving = self.drive.is_some();
        self.u.hold_speed = !(braking || driving);
        self.corner.road.ensure(s.x + 4.0 * h * s.v.abs() + 1.0);
        let m = self.corner.measure(t, &s);
        if braking {
            if let BrakeController::External(c) = &mut self.brake.controller {
                c.command = self.inputs.brake_torque_cmd.clamp(-self.corner.actuator.torque_max, 0.0);
            }
            self.brake.tick(w, &m, &mut self.u);
        }
        if driving {
            self.drive_tick(w, &m);
        }
        if (braking || driving)
            && let Some(c) = &mut self.chopper
        {
            c.tick(w, &m, &mut self.u);
        }
        self.corner.apply_ideal_actuator(&mut s, &self.u);
        if w.is_multiple_of(plan.output_every) {
            // A recorded sample has the motor's full outputs (its powers, voltages and stored
            // energy), which the fast group's evaluation does not form.
            let out = self.corner.derivative(&s, &self.u, &mut State::default());
            rec.record(t, &s, &out, &self.u);
        }
        let abs = match &self.brake.controller {
            BrakeController::AbsPid(p) if braking => Some(*p),
            _ => None,
        };
        // The fast group at dt, one motor evaluation per sub-step (module docs of
        // `crate::multirate`).
        let (y, fit, out) = self.fast_group::<M, WIDE>(&FastStart { s: &s, t, w, k, abs, controlled: braking || driving });
        let f_z = out.vertical.f_z;
        let corner = &self.corner;

        // The slow group: RK4 at H with the fitted fast quantities, keeping its stages.
        let hold = self.u.hold_speed;
        let y0 = slow_of(&s);
        let mut ks = [[0.0; SLOW_LEN]; 4];
        let mut tmp = [0.0; SLOW_LEN];
        corner.slow_rates(-half, &y0, &fit, hold, &mut ks[0]);
        for (stage, (a, c)) in [(half, 0.0), (half, 0.0), (h, half)].into_iter().enumerate() {
            for i in 0..SLOW_LEN {
                tmp[i] = y0[i] + a * ks[stage][i];
            }
            let mut d = [0.0; SLOW_LEN];
            corner.slow_rates(c, &tmp, &fit, hold, &mut d);
            ks[stage + 1] = d;
        }
        let mut y1 = y0;
        for i in 0..SLOW_LEN {
            y1[i] += h / 6.0 * (ks[0][i] + 2.0 * (ks[1][i] + ks[2][i]) + ks[3][i]);
        }
        // The dense-output weights at sub-step `j` (a whole macro step's are formed once).
        let whole = k as u64 == plan.macro_every;
        let weights = |j: usize| if whole { self.dense[j] } else { dense_weights(j as f64 / k as f64) };
        // The dense output of the slow group at sub-step `j`, component `i`.
        let dense = |j: usize, i: usize| {
            let b = weights(j);
            y0[i] + h * (b[0] * ks[0][i] + b[1] * ks[1][i] + b[2] * ks[2][i] + b[3] * ks[3][i])
        };
        let offset_of = |i0: usize| {
            let mut v = [0.0; VERTICAL_LEN];
            v.copy_from_slice(&ks[i0][2..]);
            corner.suspension.stator_rotor_offset(&v)
        };
        let off0 = corner.suspension.stator_rotor_offset(&s.vertical);
        let doff = [offset_of(0), offset_of(1), offset_of(2), offset_of(3)];
        let offset_at = |j: usize| {
            let b = weights(j);
            off0 + h * (b[0] * doff[0] + b[1] * doff[1] + b[2] * doff[2] + b[3] * doff[3])
        };
        // The air gap at every sub-step (the reference checks it after every step), then the
        // state's divergence.
        self.subs[0].offset = off0;
        if let Some(motor) = &corner.motor {
            for j in 1..=k {
                let offset = offset_at(j);
                if j < k {
                    self.subs[j].offset = offset;
                }
                let (ex, ey) = motor.eccentricities(offset);
                for (axis, e) in [("y", ey), ("x", ex)] {
                    if e.abs() >= motor.air_gap {
                        let e = Error::AirGapClosed { t: t + j as f64 * dt, axis, eccentricity: e, air_gap: motor.air_gap };
                        self.failed = Some(e.clone());
                        return Err(e);
                    }
                }
            }
        }
        let t_new = t + h;
        let next = join(&y, &y1);
        let x = next.to_array();
        if let Err(e) = corner.check_step(t_new, &next, &x, &self.limits) {
            self.failed = Some(e.clone());
            return Err(e);
        }

        // The stop rules, resolved to the sub-step: `counted` sub-steps belong to the window.
        let mut counted = k;
        if let Some(level) = self.speed_crossed(next.v) {
            let v_at = |j: usize| if j == 0 { y0[1] } else { dense(j, 1) };
            let j = (0..k).find(|&j| self.speed_crossed(v_at(j + 1)).is_some()).unwrap_or(k - 1);
            let (va, vb) = (v_at(j), v_at(j + 1));
            let frac = ((va - level) / (va - vb)).clamp(0.0, 1.0);
            let (xa, xb) = (if j == 0 { y0[0] } else { dense(j, 0) }, dense(j + 1, 0));
            counted = j + 1;
            let (duration, distance) = (t + (j as f64 + frac) * dt, xa + frac * (xb - xa) - self.x_onset);
            self.end = Some(self.crossing_end(level, duration, distance, t + counted as f64 * dt));
        } else if let Window::Cruise { duration, distance } = plan.window
            && (duration.is_some_and(|d| t_new >= d - 0.5 * dt) || distance.is_some_and(|d| next.x - self.x_onset >= d))
        {
            if let Some(d) = distance
                && next.x - self.x_onset >= d
            {
                counted = (0..k).find(|&j| dense(j + 1, 0) - self.x_onset >= d).map_or(k, |j| j + 1);
            }
            self.end = Some(End { stop: StopReason::WindowComplete, braking: None, reached: None, t: t + counted as f64 * dt });
        } else if t_new >= plan.t_max - 0.5 * dt {
            self.end = Some(End { stop: StopReason::TimeLimit, braking: None, reached: None, t: t_new });
        }

        // The metrics: the slow quantities by the trapezoid over the macro steps (the half
        // owed to the end of the last one is added by `finish`), the fast ones per sub-step.
        let half_step = 0.5 * counted as f64 * dt;
        self.acc.add_ride(self.ride_pending + half_step, &out, &s);
        self.ride_pending = half_step;
        // The fast ones are added while the next macro step's fast group runs (work beside its
        // serial chain), in the same order, or by `finish`.
        std::mem::swap(&mut self.subs, &mut self.pending);
        self.pending.truncate(counted);
        self.fz_prev = [Some(f_z), self.fz_prev[0]];
        self.s = next;
        self.n += k as u64;
        Ok(())
    }

    /// The fast group of a macro step from `start` (module docs of [`crate::multirate`]): fills
    /// the sub-steps' records, adds the last macro step's per-sub-step metrics (`pending`) on
    /// the way, and returns the fast state at the end, the fitted fast quantities the slow
    /// group sees and the outputs of the derivative at the start (formed from the first node's
    /// evaluation: the mechanics' to the bit, the motor's powers, voltages and stored energy
    /// zero).
    #[allow(clippy::needless_range_loop)] // the loops index several per-phase arrays at once
    #[inline(always)]
    fn fast_group<const M: usize, const WIDE: bool>(&mut self, start: &FastStart<'_>) -> ([f64; FAST_LEN], FastFit, Outputs) {
        let FastStart { s, t, w, k, abs, controlled } = *start;
        let dt = self.plan.dt;
        let half = 0.5 * k as f64 * dt;
        let corner = &self.corner;
        let motor = corner.motor.as_ref();
        let (resistance, v_dc) = motor.map_or((0.0, 0.0), |m| (m.resistance, m.dc_voltage));
        let mut y = fast_of(s);
        let mut psi_target = [0.0; M];
        let mut torque_prev = f64::NAN;
        let mut nodes = Nodes::default();
        let mut fit_mu = Moments::default();
        let mut fit_pull = [Moments::default(); M];
        // The slow quantities the fast group sees, extrapolated over the macro step, and the
        // wheel's angular acceleration at the start, by which the angle the motor and the
        // chopper see is extrapolated: both from the derivative at the first node.
        let mut trend = SlowTrend::default();
        let mut alpha = 0.0;
        let mut out = Outputs::default();
        self.subs.clear();
        for j in 0..=k {
            let tau = j as f64 * dt;
            // The phases' electrical positions, formed once for the motor and the chopper.
            // The angle the motor and the chopper see, extrapolated from the macro step's start
            // (module docs of `crate::multirate`): it does not wait for the wheel's sub-steps.
            let theta = s.theta + tau * (s.omega + 0.5 * tau * alpha);
            let angles = motor.map_or([0.0; MAX_PHASES], |m| m.topology.phase_angles_m::<M>(theta + m.initial_angle));
            let mut e = match motor {
                Some(m) => evaluate_node::<M, WIDE>(m, theta, &angles, &y, &self.u.phase_switch),
                None => Electrics::default(),
            };
            if j > 0 {
                correct_onto_flux::<M>(&mut e, &mut y, &psi_target, motor.map_or(0.0, |m| m.pull_scale));
            } else {
                // The first node is the macro step's start (the angle is θ_n whatever α): its
                // evaluation gives the derivative there, which sets the trend and α.
                let mut ds = State::default();
                out = corner.derivative_from(s, &self.u, &e, &mut ds);
                let f_z = out.vertical.f_z;
                let (df_z, d2f_z) = SlowTrend::load(f_z, self.fz_prev, self.plan.macro_every as f64 * dt);
                trend = SlowTrend { v: s.v, dv: ds.v, f_z, df_z, d2f_z };
                alpha = ds.omega;
            }
            let (v_tau, f_z_tau) = trend.at(tau);
            // The node's trapezoid weight over the macro step.
            let weight = if j == 0 || j == k { 0.5 * dt } else { dt };
            if j == k {
                let wz = corner.wheel(v_tau, y[OMEGA], y[HYD], f_z_tau, e.torque, &self.u);
                nodes.add(weight, half);
                fit_mu.add(weight, wz.mu, half);
                for p in 0..M {
                    fit_pull[p].add(weight, e.pull[p], half);
                }
                y[E_MECH] += weight * e.torque * y[OMEGA];
                break;
            }
            if j > 0
                && controlled
                && let Some(c) = &mut self.chopper
            {
                let r_e = corner.suspension.car().r_e;
                let mj = Measurements {
                    t: t + tau,
                    v: v_tau,
                    omega: y[OMEGA],
                    slip: slip_ratio(v_tau, y[OMEGA] * r_e, corner.tire.slip_v_min),
                    theta,
                    currents: currents_of(&y),
                };
                c.tick_m::<M>(w + j as u64, &mj, &angles, &mut self.u);
                // A phase switched on from rest was not evaluated (a de-energised motor returns
                // nothing): evaluate again with the new switches.
                if !e.energised
                    && let Some(m) = motor
                    && self.u.phase_switch.contains(&PhaseSwitch::On)
                {
                    e = evaluate_node::<M, WIDE>(m, theta, &angles, &y, &self.u.phase_switch);
                }
            }
            let u = &self.u;
            let (slip_a, dslip) = corner.slip_slope(v_tau, y[OMEGA]);
            let (mu_a, mu_slope) = corner.friction.mu_slope(slip_a);
            let wa = corner.wheel_at(slip_a, mu_a, y[OMEGA], y[HYD], f_z_tau, e.torque, u);
            self.subs.push(SubStep {
                pull: e.pull,
                slip: wa.slip,
                brake_torque: wa.brake_torque,
                omega: y[OMEGA],
                torque: e.torque,
                currents: currents_of(&y),
                abs_target: abs.as_ref().filter(|p| p.active(v_tau)).map(|p| p.target()),
                offset: 0.0,
            });
            nodes.add(weight, tau - half);
            fit_mu.add(weight, wa.mu, tau - half);
            for p in 0..M {
                fit_pull[p].add(weight, e.pull[p], tau - half);
            }
            y[E_MECH] += weight * e.torque * y[OMEGA];
            // The currents: dψ/dt = U − R i by the midpoint rule gives the flux the next node's
            // current is corrected onto; the Euler prediction of the current is where it is
            // evaluated.
            let (energy_e, energy_cu) = advance_currents::<M>(&e, &mut y, &u.phase_switch, (v_dc, resistance), dt, &mut psi_target);
            y[E_ELEC] += dt * energy_e;
            y[E_CU] += dt * energy_cu;
            // The last macro step's metrics, one sub-step per sub-step.
            if let Some(sub) = self.pending.get(j) {
                add_sub_step(&mut self.acc, motor, dt, sub);
            }
            // The wheel by the linearly implicit trapezoid rule, the inputs at the sub-step's
            // middle and the motor torque there extrapolated from the last two nodes.
            let torque_mid = if torque_prev.is_nan() { e.torque } else { 1.5 * e.torque - 0.5 * torque_prev };
            torque_prev = e.torque;
            let (v_mid, f_z_mid) = trend.at(tau + 0.5 * dt);
            let node = WheelNode { wheel: wa, dslip, dmu: mu_slope, f_z: f_z_tau };
            corner.advance_wheel(&node, (v_mid, f_z_mid, torque_mid), u, dt, &mut y);
        }

        // What is left of the last macro step's metrics (a longer one than this).
        for sub in self.pending.get(k..).unwrap_or(&[]) {
            add_sub_step(&mut self.acc, motor, dt, sub);
        }
        self.pending.clear();
        // Lanes past the machine's phases have no nodes: their pull is zero.
        let fit = FastFit {
            mu: fit_mu.fit(&nodes),
            pull: std::array::from_fn(|p| if p < M { fit_pull[p].fit(&nodes) } else { Linear::default() }),
        };
        (y, fit, out)
    }

    /// Steps until the time reaches `t` \[s\] or the window ends, recording into `rec`. `t` must
    /// lie on the time grid (a whole number of steps from the start, within a millionth of a
    /// step) and not before the current time; otherwise nothing is done and the error names it.
    pub fn advance_to(&mut self, t: f64, rec: &mut dyn Recorder) -> Result<()> {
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
        let h_window = plan.dt * plan.macro_every as f64;
        let (k, base, h) = if t >= 0.0 { (t / h_window, lead, h_window) } else { ((t - t0) / plan.lead_in_dt, 0, plan.lead_in_dt) };
        let whole = k.round();
        if !t.is_finite() || t < t0 - 1e-6 * h || (k - whole).abs() > 1e-6 * whole.max(1.0) {
            return Err(invalid(
                "t",
                t,
                format!("a time on the step grid: from {t0} s in steps of {} s, then from 0 s in steps of {h_window} s", plan.lead_in_dt),
            ));
        }
        let scale = if t >= 0.0 { plan.macro_every } else { 1 };
        Ok(base + whole.max(0.0) as u64 * scale)
    }

    /// Ends the run: records the final sample into `rec` and returns the metrics over the
    /// window. Before the window has ended the outcome says [`StopReason::Incomplete`].
    pub fn finish(self, rec: &mut dyn Recorder) -> Outcome {
        let end = self.end.unwrap_or(End { stop: StopReason::Incomplete, braking: None, reached: None, t: self.time() });
        let s = self.s;
        let mut ds = State::default();
        let out = self.corner.derivative(&s, &self.u, &mut ds);
        rec.record(end.t, &s, &out, &self.u);
        let mut acc = self.acc;
        for sub in &self.pending {
            add_sub_step(&mut acc, self.corner.motor.as_ref(), self.plan.dt, sub);
        }
        if self.ride_pending > 0.0 {
            acc.add_ride(self.ride_pending, &out, &s);
        }
        let distance = end.braking.map(|b| b.distance).or(end.reached.map(|r| r.1)).unwrap_or(s.x - self.x_onset);
        let e0 = &self.e_onset;
        // The stored magnetic energy depends on the currents and the angle only: the onset's
        // from a fresh evaluation there.
        let w_onset = self.corner.derivative(e0, &Inputs::default(), &mut State::default()).motor.magnetic_energy;
        let energy = MotorEnergy {
            electrical: s.energy_electrical - e0.energy_electrical,
            copper: s.energy_copper - e0.energy_copper,
            mechanical: s.energy_mechanical - e0.energy_mechanical,
            magnetic: out.motor.magnetic_energy - w_onset,
        };
        let air_gap = self.corner.motor.as_ref().map(|m| m.air_gap);
        let mut metrics = acc.finish(self.plan.v0, distance, end.braking, self.target, air_gap, energy);
        if self.drive.is_some() {
            metrics.drive_saturated_s = Some(self.saturated_time);
            if distance > 0.0 {
                metrics.energy_per_km_wh = Some(energy.electrical / 3600.0 / (distance / 1000.0));
            }
        }
        if let Some((duration, reached_distance)) = end.reached {
            metrics.acceleration_time_s = Some(duration);
            metrics.acceleration_distance_m = Some(reached_distance);
            if let Window::Acceleration { target } = self.plan.window {
                metrics.mean_acceleration_m_s2 = Some((target - self.plan.v0) / duration);
            }
        }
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
        if let (Some(d), Window::Cruise { .. }) = (&self.drive, self.plan.window)
            && self.saturated_time > 0.05 * metrics.window_duration_s
            && let crate::motor::DriveDemand::Speed(target) = d.controller.demand()
        {
            warnings.push(Warning::DriveSaturated {
                saturated_s: self.saturated_time,
                window_s: metrics.window_duration_s,
                target,
                min_speed: metrics.min_speed_m_s,
            });
        }
        // F_ul's work beside the motor's: 5 % of the propulsion is far above any zero-mean
        // fluctuation's residue and well below the static ε_x = 0.4 case's nineteen twentieths.
        let (w_ul, w_m) = (metrics.uemf_longitudinal_work_j, metrics.motor_work_j);
        if self.drive.is_some() && w_ul.abs() > 0.05 * (w_ul.abs() + w_m.abs()) {
            warnings.push(Warning::UemfPropulsion { uemf_work: w_ul, motor_work: w_m, f_ul_mean: metrics.uemf_longitudinal_mean_n });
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

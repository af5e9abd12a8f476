//! The time loop: controllers sample, inputs are held over the step (zero-order hold), the plant
//! advances by one step of its integrator, a recorder receives samples at the output rate, stop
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
//! One step of the reference integrator, at time `t` in state `s`: (1) at the brake onset the
//! onset state is kept for the window's distance and energies; (2) from the onset, in a braking
//! or driven window, each corner's controllers sample (each on its own period: the brake, the
//! drive, the machine's; an `external` brake takes the input `brake_torque_cmd`); (3) an ideal
//! actuator takes the command; (4) the derivative and its outputs at `(t, s)`, recorded at the
//! output rate and added to the metrics; (5) one RK4 step with the inputs held; (6) the plant's
//! checks (air gaps, then divergence); (7) the diode clamp; (8) the stop rules. The multirate
//! integrator's macro step is `multirate`.
//!
//! Time `t` is 0 at the brake onset (the start of the measurement window); an optional lead-in
//! at constant speed runs before it, at negative times and at its own step `lead_in_dt` (the brake
//! released and the machines de-energised), so the suspension enters the window in its
//! stationary random response rather than at rest.
//!
//! Files: [`record`] (snapshots, samples, recorders), [`shared`] (what a study's runs share),
//! `run` (one run of a plant of `N` corners: the stepping, the reference step and the end),
//! `multirate` (the multirate macro step).

mod build;
mod flat;
pub(crate) mod multirate;
pub mod record;
mod run;
pub mod shared;

pub use record::{CornerSample, NoRecorder, Recorder, Sample, State, VecRecorder};
pub use shared::Shared;

pub(crate) use run::{CornerControl, Model, Run};

use crate::error::Result;
use crate::metrics::{Metrics, Warning};
use crate::motor::{MachineControl, MachineKind};
use crate::plant::{Body, Corner, Inputs, PowerFlows, StoredEnergy};
use crate::series::Column;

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
    /// with the brake released and the machines de-energised, the machine-free model, which is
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
    /// The front wheels' steering over the window (a full vehicle's; None: straight ahead).
    pub steer: Option<crate::control::Steering>,
}

/// Why a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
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
    /// A step failed (the air gap closed, a state diverged): [`Outcome::failure`] says how. Only
    /// a stepped run finished after the failure ends so; [`Simulation::run`] returns the error.
    Failed,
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
            StopReason::Failed => "failed",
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
    /// The error of the step that failed, if one did (a stepped run finished after it; the
    /// metrics are those up to the failure).
    pub failure: Option<crate::Error>,
}

/// The inputs a caller sets between steps ([`Stepper::set_inputs`]). Each is used only where
/// the scenario asks for it; the others are ignored. They are declared once, with their
/// accessors, in [`ExternalInputs::VARS`] and the machine's ([`SrmInputs::VARS`]): the FMU's
/// input variables and the Python inputs are bound through those declarations.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ExternalInputs {
    /// T_cmd — hydraulic brake torque command \[N·m\], signed as the wheel torque (≤ 0 brakes),
    /// clamped to the actuator's \[−T_max, 0\]. Used when `brake.controller.kind = "external"`,
    /// at every step from the brake onset.
    pub brake_torque_cmd: f64,
    /// z_r — road height under the tire \[m\], held over each step. Used when
    /// `road.profile.kind = "external"`.
    pub road_z: f64,
    /// T* — the motor torque demand \[N·m\] in a driven window (a cruise with `motor.mode =
    /// "drive"`, an acceleration), replacing the speed loop's or the manoeuvre's while set
    /// (None: the drive's own). Clamped to what the machine gives at the speed; traction control
    /// still caps it; negative regenerates.
    pub motor_torque_demand: Option<f64>,
    /// The SRM's command overrides (its current chopper's).
    pub srm: SrmInputs,
    /// δ — the front wheels' steering angle \[rad\], left positive, replacing the scenario's
    /// steering (open loop or the driver) from the first step it is set, in the lead-in too; a
    /// full vehicle's (None: the scenario's).
    pub steer: Option<f64>,
    /// A vehicle's corners' own commands, in the corners' order, each replacing the shared one
    /// at its corner while set ([`ExternalInputs::vehicle_vars`]).
    pub corners: [CornerInputs; 4],
}

/// One corner's own commands on a vehicle: while set, each replaces the shared input of the
/// same name at that corner.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct CornerInputs {
    /// The corner's hydraulic brake torque command \[N·m\] (see
    /// [`ExternalInputs::brake_torque_cmd`]).
    pub brake_torque_cmd: Option<f64>,
    /// The corner's motor torque demand \[N·m\] (see [`ExternalInputs::motor_torque_demand`]).
    pub motor_torque_demand: Option<f64>,
}

/// The SRM's inputs: overrides of its current chopper in a braking window (a driven window's
/// chopper is commanded by the drive).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SrmInputs {
    /// θ_on override of the current chopper \[deg\] (None: the scenario's).
    pub theta_on_deg: Option<f64>,
    /// θ_off override of the current chopper \[deg\] (None: the scenario's).
    pub theta_off_deg: Option<f64>,
    /// i_ref override of the current chopper \[A\] (None: the scenario's).
    pub current_limit: Option<f64>,
}

/// One external input, declared once: name (the FMU's input variable, the Python input), unit,
/// meaning and when it is used, and its accessors on [`ExternalInputs`].
#[derive(Debug, Clone, Copy)]
pub struct InputVar {
    /// Name.
    pub name: &'static str,
    /// Unit.
    pub unit: &'static str,
    /// Meaning, and when it is used.
    pub description: &'static str,
    /// Whether it is an override that is unset until set (None: the scenario's own value).
    pub optional: bool,
    /// The scenario parameter it overrides while set, if any (its value is the input's
    /// default: the FMU declares that parameter tunable).
    pub overrides: Option<&'static str>,
    get: fn(&ExternalInputs) -> Option<f64>,
    set: fn(&mut ExternalInputs, Option<f64>),
}

/// Inputs are the same input when they have the same name (their accessors are functions,
/// which are not compared).
impl PartialEq for InputVar {
    fn eq(&self, other: &Self) -> bool {
        self.name == other.name
    }
}

impl InputVar {
    /// Its value in `inputs` (None: an override not set).
    pub fn get(&self, inputs: &ExternalInputs) -> Option<f64> {
        (self.get)(inputs)
    }

    /// Sets it in `inputs` to `value` (None unsets an override; for a plain input, 0).
    pub fn set(&self, inputs: &mut ExternalInputs, value: Option<f64>) {
        (self.set)(inputs, value)
    }
}

impl ExternalInputs {
    /// The inputs every model has, declared once.
    pub const VARS: [InputVar; 3] = [
        InputVar {
            name: "brake_torque_cmd",
            unit: "N*m",
            description: "hydraulic brake torque command, signed (<= 0 brakes), used when brake.controller.kind = \"external\"",
            optional: false,
            overrides: None,
            get: |i| Some(i.brake_torque_cmd),
            set: |i, v| i.brake_torque_cmd = v.unwrap_or(0.0),
        },
        InputVar {
            name: "road_z",
            unit: "m",
            description: "road height under the tire, used when road.profile.kind = \"external\"",
            optional: false,
            overrides: None,
            get: |i| Some(i.road_z),
            set: |i, v| i.road_z = v.unwrap_or(0.0),
        },
        InputVar {
            name: "motor_torque_demand",
            unit: "N*m",
            description: "motor torque demand in a driven window (a driven cruise, an acceleration), replacing the drive's speed loop or the manoeuvre's torque from the first time it is set; clamped to the machine's torque at the speed, capped by traction control, negative regenerates",
            optional: true,
            overrides: None,
            get: |i| i.motor_torque_demand,
            set: |i, v| i.motor_torque_demand = v,
        },
    ];

    /// Every input declared, of every machine: [`ExternalInputs::VARS`], then each machine's.
    /// A vehicle's own are [`ExternalInputs::vehicle_vars`].
    pub fn all_vars() -> impl Iterator<Item = &'static InputVar> {
        Self::VARS.iter().chain(&SrmInputs::VARS)
    }

    /// The brake torque command at corner `c` \[N·m\]: its own if set, else the shared one.
    #[inline]
    pub fn brake_torque_cmd_at(&self, c: usize) -> f64 {
        self.corners[c].brake_torque_cmd.unwrap_or(self.brake_torque_cmd)
    }

    /// The motor torque demand at corner `c` \[N·m\]: its own if set, else the shared one.
    #[inline]
    pub fn motor_torque_demand_at(&self, c: usize) -> Option<f64> {
        self.corners[c].motor_torque_demand.or(self.motor_torque_demand)
    }

    /// A vehicle's own inputs, of a plant of `corners` corners: each corner's brake torque
    /// command and motor torque demand (named with the corner's suffix, `brake_torque_cmd_fl`),
    /// and for a full vehicle the steering angle `steer`; none for the quarter car.
    pub fn vehicle_vars(corners: usize) -> &'static [InputVar] {
        match corners {
            2 => &HALF_CAR_VARS,
            4 => &FULL_VEHICLE_VARS,
            _ => &[],
        }
    }

    /// The inputs of a model whose machine is `machine`: [`ExternalInputs::VARS`], then the
    /// machine's own ([`SrmInputs::VARS`] for an SRM).
    pub fn vars(machine: Option<MachineKind>) -> Vec<&'static InputVar> {
        let own: &'static [InputVar] = match machine {
            Some(MachineKind::Srm) => &SrmInputs::VARS,
            Some(MachineKind::Map) | None => &[],
        };
        Self::VARS.iter().chain(own).collect()
    }

    /// The inputs of a model of `corners` corners whose machine is `machine`: its machine's
    /// ([`ExternalInputs::vars`]), then its vehicle's ([`ExternalInputs::vehicle_vars`]).
    pub fn model_vars(machine: Option<MachineKind>, corners: usize) -> Vec<&'static InputVar> {
        let mut vars = Self::vars(machine);
        vars.extend(Self::vehicle_vars(corners));
        vars
    }
}

fn corner_brake<const C: usize>(i: &ExternalInputs) -> Option<f64> {
    i.corners[C].brake_torque_cmd
}

fn set_corner_brake<const C: usize>(i: &mut ExternalInputs, v: Option<f64>) {
    i.corners[C].brake_torque_cmd = v;
}

fn corner_demand<const C: usize>(i: &ExternalInputs) -> Option<f64> {
    i.corners[C].motor_torque_demand
}

fn set_corner_demand<const C: usize>(i: &mut ExternalInputs, v: Option<f64>) {
    i.corners[C].motor_torque_demand = v;
}

const CORNER_BRAKE: &str = "this corner's hydraulic brake torque command, signed (<= 0 brakes), replacing brake_torque_cmd at the corner while set; used when brake.controller.kind = \"external\"";
const CORNER_DEMAND: &str = "this corner's motor torque demand in a driven window, replacing motor_torque_demand at the corner while set (the same clamps and traction control)";

/// Corner `C`'s two inputs, named `brake` and `demand`.
const fn corner_vars<const C: usize>(brake: &'static str, demand: &'static str) -> [InputVar; 2] {
    [
        InputVar {
            name: brake,
            unit: "N*m",
            description: CORNER_BRAKE,
            optional: true,
            overrides: None,
            get: corner_brake::<C>,
            set: set_corner_brake::<C>,
        },
        InputVar {
            name: demand,
            unit: "N*m",
            description: CORNER_DEMAND,
            optional: true,
            overrides: None,
            get: corner_demand::<C>,
            set: set_corner_demand::<C>,
        },
    ]
}

const HALF_CAR_VARS: [InputVar; 4] = {
    let [a, b] = corner_vars::<0>("brake_torque_cmd_f", "motor_torque_demand_f");
    let [c, d] = corner_vars::<1>("brake_torque_cmd_r", "motor_torque_demand_r");
    [a, c, b, d]
};

const FULL_VEHICLE_VARS: [InputVar; 9] = {
    let [a, b] = corner_vars::<0>("brake_torque_cmd_fl", "motor_torque_demand_fl");
    let [c, d] = corner_vars::<1>("brake_torque_cmd_fr", "motor_torque_demand_fr");
    let [e, f] = corner_vars::<2>("brake_torque_cmd_rl", "motor_torque_demand_rl");
    let [g, h] = corner_vars::<3>("brake_torque_cmd_rr", "motor_torque_demand_rr");
    let steer = InputVar {
        name: "steer",
        unit: "rad",
        description: "the front wheels' steering angle, left positive, at most 45 deg, replacing the scenario's steering (open loop or the driver) while set",
        optional: true,
        overrides: None,
        get: |i| i.steer,
        set: |i, v| i.steer = v,
    };
    [a, c, e, g, b, d, f, h, steer]
};

impl SrmInputs {
    /// The SRM's inputs, declared once.
    pub const VARS: [InputVar; 3] = [
        InputVar {
            name: "theta_on_deg",
            unit: "deg",
            description: "turn-on angle of the current chopper, overriding the scenario's while set",
            optional: true,
            overrides: Some("motor.control.theta_on_deg"),
            get: |i| i.srm.theta_on_deg,
            set: |i, v| i.srm.theta_on_deg = v,
        },
        InputVar {
            name: "theta_off_deg",
            unit: "deg",
            description: "turn-off angle of the current chopper, overriding the scenario's while set",
            optional: true,
            overrides: Some("motor.control.theta_off_deg"),
            get: |i| i.srm.theta_off_deg,
            set: |i, v| i.srm.theta_off_deg = v,
        },
        InputVar {
            name: "current_limit",
            unit: "A",
            description: "chopping current limit, overriding the scenario's while set",
            optional: true,
            overrides: Some("motor.control.current_limit"),
            get: |i| i.srm.current_limit,
            set: |i, v| i.srm.current_limit = v,
        },
    ];
}

/// A model ready to run: the plant, its controllers and the plan. Running it does not change
/// it (each run starts from a copy of its initial controllers and state).
#[derive(Debug, Clone)]
pub struct Simulation {
    model: Models,
}

/// The built model, by its number of corners.
#[derive(Debug, Clone)]
enum Models {
    Quarter(Box<Model<1>>),
    Half(Box<Model<2>>),
    Full(Box<Model<4>>),
}

/// A run in progress, by its number of corners.
#[derive(Debug, Clone)]
enum Runs {
    Quarter(Box<Run<1>>),
    Half(Box<Run<2>>),
    Full(Box<Run<4>>),
}

/// `$e` with `$m` bound to the model of whichever number of corners `$x` holds.
macro_rules! each {
    ($x:expr, $m:ident => $e:expr) => {
        match $x {
            Models::Quarter($m) => $e,
            Models::Half($m) => $e,
            Models::Full($m) => $e,
        }
    };
}

/// [`each!`] for a run.
macro_rules! each_run {
    ($x:expr, $m:ident => $e:expr) => {
        match $x {
            Runs::Quarter($m) => $e,
            Runs::Half($m) => $e,
            Runs::Full($m) => $e,
        }
    };
}

// The entry points that run the time loop take `&mut dyn Recorder`: the loop is compiled once,
// here, not once per recorder type in every crate that runs it (docs/ARCHITECTURE.md). Should
// one become generic, these coercions stop compiling.
const _: fn(&Simulation, &mut dyn Recorder) -> Result<Outcome> = Simulation::run;
const _: fn(&mut Stepper, &mut dyn Recorder) -> Result<()> = Stepper::step;
const _: fn(&mut Stepper, f64, &mut dyn Recorder) -> Result<()> = Stepper::advance_to;
const _: fn(Stepper, &mut dyn Recorder) -> Outcome = Stepper::finish;

impl Simulation {
    /// Wraps a built quarter car (from [`crate::ResolvedScenario::build`]).
    pub(crate) fn new(model: Model<1>) -> Self {
        Self { model: Models::Quarter(Box::new(model)) }
    }

    /// Wraps a built half car.
    pub(crate) fn half(model: Model<2>) -> Self {
        Self { model: Models::Half(Box::new(model)) }
    }

    /// Wraps a built full vehicle.
    pub(crate) fn full(model: Model<4>) -> Self {
        Self { model: Models::Full(Box::new(model)) }
    }

    /// The quarter car's model, if this is one.
    #[cfg(test)]
    pub(crate) fn quarter(&self) -> Option<&Model<1>> {
        match &self.model {
            Models::Quarter(m) => Some(m),
            _ => None,
        }
    }

    /// The body, as built.
    pub fn body(&self) -> &Body {
        each!(&self.model, m => m.plant.body())
    }

    /// The corners, as built (their roads not yet generated).
    pub fn corners(&self) -> &[Corner] {
        each!(&self.model, m => &m.plant.corners()[..])
    }

    /// The time grid and window.
    pub fn plan(&self) -> &Plan {
        each!(&self.model, m => &m.plan)
    }

    /// The road load F_roll + F_air + M g sin α at speed `v` \[m/s\] and the static loads \[N\]:
    /// what a drive holds at that speed.
    pub fn road_load(&self, v: f64) -> f64 {
        each!(&self.model, m => m.plant.road_load(v))
    }

    /// Whether the window is driven (a cruise with `motor.mode = "drive"`, an acceleration):
    /// each corner's drive sets its machine's torque.
    pub fn driven(&self) -> bool {
        each!(&self.model, m => m.controls.iter().any(|c| c.drive.is_some()))
    }

    /// Corner `c`'s machine controllers (with its machine modelled).
    pub fn machine_control(&self, c: usize) -> Option<&MachineControl> {
        each!(&self.model, m => m.controls.get(c)?.machine.as_ref())
    }

    /// Static UEMF stability ratio: peak linearised UEMF stiffness over the bearing stiffness
    /// (with an SRM modelled; ≥ 1 is statically unstable).
    pub fn uemf_stability_ratio(&self) -> Option<f64> {
        each!(&self.model, m => m.uemf_stability_ratio)
    }

    /// ABS target slip of the first corner, if its brake is an ABS.
    pub fn abs_target(&self) -> Option<f64> {
        each!(&self.model, m => m.abs_target(0))
    }

    /// The time-series channels of this model, in CSV order.
    pub fn columns(&self) -> Vec<Column> {
        each!(&self.model, m => m.columns())
    }

    /// The external inputs of this model, in declaration order ([`ExternalInputs::model_vars`]).
    pub fn input_vars(&self) -> Vec<&'static InputVar> {
        ExternalInputs::model_vars(self.corners()[0].machine().map(|m| m.kind()), self.corners().len())
    }

    /// A fresh run at the start of the lead-in.
    pub fn start(&self) -> Stepper {
        Stepper { run: each!(&self.model, m => m.start().into()) }
    }

    /// Runs to the end of the window, sending samples to `rec`.
    pub fn run(&self, rec: &mut dyn Recorder) -> Result<Outcome> {
        each!(&self.model, m => m.run(rec, None))
    }

    /// [`Simulation::run`] sharing the road chunks and the lead-ins of the other runs that use
    /// `shared` ([`Shared`]): a run whose recorder discards the lead-in's samples starts its
    /// window from the onset state of an earlier run with the same lead-in, and keeps its own
    /// for later ones. Two runs have the same lead-in when their scenarios differ only in what
    /// acts in the window alone (the surface, the target slips it implies, the longitudinal
    /// eccentricity). Results are identical with and without it.
    pub fn run_shared(&self, rec: &mut dyn Recorder, shared: &Shared) -> Result<Outcome> {
        each!(&self.model, m => m.run(rec, Some(shared)))
    }
}

/// One run in progress (module docs): step it, set its inputs between steps, read its channels.
#[derive(Debug, Clone)]
pub struct Stepper {
    run: Runs,
}

impl From<Run<1>> for Runs {
    fn from(run: Run<1>) -> Self {
        Runs::Quarter(Box::new(run))
    }
}

impl From<Run<2>> for Runs {
    fn from(run: Run<2>) -> Self {
        Runs::Half(Box::new(run))
    }
}

impl From<Run<4>> for Runs {
    fn from(run: Run<4>) -> Self {
        Runs::Full(Box::new(run))
    }
}

impl Stepper {
    /// Time of the current state \[s\] (negative during the lead-in, 0 at the brake onset).
    pub fn time(&self) -> f64 {
        each_run!(&self.run, r => r.time())
    }

    /// The step that the next [`Stepper::step`] takes \[s\].
    pub fn next_step_size(&self) -> f64 {
        each_run!(&self.run, r => r.next_step_size())
    }

    /// Whether the window has ended (a stop, a complete cruise or the time limit).
    pub fn done(&self) -> bool {
        each_run!(&self.run, r => r.done())
    }

    /// Integration steps taken so far (lead-in included).
    pub fn steps(&self) -> u64 {
        each_run!(&self.run, r => r.steps())
    }

    /// The current state.
    pub fn state(&self) -> State {
        each_run!(&self.run, r => r.state())
    }

    /// The inputs held over the last step, per corner (written by the controllers).
    pub fn held_inputs(&self) -> &[Inputs] {
        each_run!(&self.run, r => r.held_inputs())
    }

    /// The mechanical energy stored at the current state and the power of every force, with
    /// the inputs held over the last step ([`crate::plant::energy`]): where the speed is free
    /// (not in the lead-in or an idle cruise), the flows' sum is the rate of the stored energy.
    pub fn energy(&self) -> (StoredEnergy, PowerFlows) {
        each_run!(&self.run, r => r.energy())
    }

    /// The external inputs in force.
    pub fn inputs(&self) -> &ExternalInputs {
        each_run!(&self.run, r => r.inputs())
    }

    /// Sets the external inputs for the following steps. Each value is checked (finite; the
    /// chopper overrides against the scenario's own rules); an invalid one is refused and
    /// nothing changes.
    pub fn set_inputs(&mut self, inputs: ExternalInputs) -> Result<()> {
        each_run!(&mut self.run, r => r.set_inputs(inputs))
    }

    /// Checks one input's value alone before it is set (finite; a chopper override within its
    /// own range); the rules between inputs are [`Stepper::set_inputs`]'s. A binding calls it at
    /// set time, so that a bad value is refused where it was given, named `inputs.<name>`.
    pub fn check_input(&self, name: &str, value: f64) -> Result<()> {
        each_run!(&self.run, r => r.check_input(name, value))
    }

    /// The outputs at the current state with the inputs held over the last step, as the
    /// time series records them.
    pub fn sample(&self) -> Sample {
        each_run!(&self.run, r => r.sample())
    }

    /// One time-series channel by name (as in the CSV header, without the unit) at the
    /// current state, or None for an unknown name.
    pub fn channel(&self, name: &str) -> Option<f64> {
        each_run!(&self.run, r => r.channel(name))
    }

    /// Advances by one step (module docs), sending the step's sample to `rec` at the output
    /// rate. A step after the end does nothing. A failed step (an air gap closed, a state
    /// diverged) ends the run: the state stays the one before it, and every later step
    /// returns the same error.
    pub fn step(&mut self, rec: &mut dyn Recorder) -> Result<()> {
        each_run!(&mut self.run, r => r.step(rec))
    }

    /// Steps until the time reaches `t` \[s\] or the window ends, recording into `rec`. `t` must
    /// lie on the time grid (a whole number of steps from the start, within a millionth of a
    /// step) and not before the current time; otherwise nothing is done and the error names it.
    pub fn advance_to(&mut self, t: f64, rec: &mut dyn Recorder) -> Result<()> {
        each_run!(&mut self.run, r => r.advance_to(t, rec))
    }

    /// [`Stepper::advance_to`] in at most `budget` steps: whether `t` (or the end of the window)
    /// was reached. Splitting an advance changes no number (the same steps are taken), so a
    /// binding can look for an interrupt between the parts.
    pub fn advance_toward(&mut self, t: f64, budget: u64, rec: &mut dyn Recorder) -> Result<bool> {
        each_run!(&mut self.run, r => r.advance_toward(t, budget, rec))
    }

    /// Ends the run: records the final sample into `rec` and returns the metrics over the
    /// window. Before the window has ended the outcome says [`StopReason::Incomplete`].
    pub fn finish(self, rec: &mut dyn Recorder) -> Outcome {
        each_run!(self.run, r => r.finish(rec))
    }
}

//! One co-simulation instance: the FMI 2.0 state machine over a [`Stepper`], with every rule the
//! C shell must not hold itself (which call is allowed in which state, parameter and input
//! checks, the communication-step grid, the end of the window, state snapshots and their
//! serialisation, logging).
//!
//! The time: `fmi2ExitInitializationMode` builds the run and steps through the scenario's
//! constant-speed lead-in, so the FMU's start time is the brake onset (the run's t = 0) and the
//! suspension starts in its stationary response, as in `iwmsim run`.
//!
//! A serialised state is the instance's parameters and inputs with the journal of its run: the
//! inputs in force and the number of steps between their changes. Deserialising rebuilds the run
//! and replays the journal; the run is deterministic, so the state is the same bit for bit. The
//! bytes are small (a few hundred bytes plus 50 per input change); the replay costs what the run
//! so far cost.

use std::collections::{BTreeMap, BTreeSet};
use std::sync::Arc;

use iwmsim_core::{Column, ExternalInputs, InputVar, NoRecorder, ParamInfo, Sample, Stepper};
use serde::{Deserialize, Serialize};

use super::variables::{BaseType, Causality, FmiVariability, ModelVariables, Role, Value};
use super::{Category, guid};
use crate::error::{Error, Result};
use crate::scenario_file;

/// Where an instance is in the FMI 2.0 Co-Simulation state machine.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Phase {
    /// After `fmi2Instantiate` or `fmi2Reset`.
    Instantiated,
    /// Between `fmi2EnterInitializationMode` and `fmi2ExitInitializationMode`.
    Initialization,
    /// Stepping.
    StepMode,
    /// After `fmi2Terminate`.
    Terminated,
    /// A step failed (the air gap closed, a state diverged): only reading, resetting and
    /// freeing remain.
    Failed,
}

/// What a communication step did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StepStatus {
    /// The whole step was computed.
    Complete,
    /// The window ended inside the step, at this time \[s\]: the FMU wants to terminate
    /// (`fmi2Discard` with `fmi2Terminated` true).
    Ended(f64),
}

/// Inputs in force, in the journal of a run: every input that has a value, by its name
/// ([`journaled`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct InputsRecord(BTreeMap<String, f64>);

/// One declaration for each of [`ExternalInputs`]'s fields: every machine's inputs and the
/// full vehicle's (a half car's `_f` and `_r` inputs are the same fields as `_fl` and `_fr`,
/// and are journaled by those names).
fn journaled() -> impl Iterator<Item = &'static InputVar> {
    ExternalInputs::all_vars().chain(ExternalInputs::vehicle_vars(4))
}

impl From<ExternalInputs> for InputsRecord {
    fn from(e: ExternalInputs) -> Self {
        Self(journaled().filter_map(|v| v.get(&e).map(|x| (v.name.to_string(), x))).collect())
    }
}

impl From<&InputsRecord> for ExternalInputs {
    fn from(r: &InputsRecord) -> Self {
        let mut e = ExternalInputs::default();
        for v in journaled() {
            v.set(&mut e, r.0.get(v.name).copied());
        }
        e
    }
}

/// One journal entry: the inputs changed, or so many steps were taken.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
enum Entry {
    Inputs(InputsRecord),
    Steps(u64),
}

/// A run in progress.
#[derive(Debug, Clone)]
struct Run {
    stepper: Stepper,
    /// The first entry is the inputs of the lead-in; the lead-in itself is not journaled.
    journal: Vec<Entry>,
    sample: Sample,
    /// With `fmu.hold_after_end`: the FMU's time once it steps past the end of the window.
    held: Option<f64>,
    /// Whether the end of the window has been logged.
    reported_end: bool,
}

impl Run {
    fn push(&mut self, entry: Entry) {
        let len = self.journal.len();
        match (self.journal.last_mut(), entry) {
            (Some(Entry::Steps(n)), Entry::Steps(m)) => *n += m,
            (Some(Entry::Inputs(last)), Entry::Inputs(new)) if len > 1 => *last = new,
            (_, entry) => self.journal.push(entry),
        }
    }
}

/// The serialised state.
#[derive(Debug, Serialize, Deserialize)]
struct Saved {
    format: String,
    guid: String,
    phase: Phase,
    start_time: f64,
    values: Vec<Option<SavedValue>>,
    inputs_set: Vec<String>,
    run: Option<SavedRun>,
}

#[derive(Debug, Serialize, Deserialize)]
struct SavedRun {
    journal: Vec<Entry>,
    held: Option<f64>,
    reported_end: bool,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
enum SavedValue {
    Real(f64),
    Integer(i32),
    Boolean(bool),
    String(String),
}

impl From<&Value> for SavedValue {
    fn from(v: &Value) -> Self {
        match v {
            Value::Real(x) => SavedValue::Real(*x),
            Value::Integer(i) => SavedValue::Integer(*i),
            Value::Boolean(b) => SavedValue::Boolean(*b),
            Value::String(s) => SavedValue::String(s.clone()),
        }
    }
}

impl From<SavedValue> for Value {
    fn from(v: SavedValue) -> Self {
        match v {
            SavedValue::Real(x) => Value::Real(x),
            SavedValue::Integer(i) => Value::Integer(i),
            SavedValue::Boolean(b) => Value::Boolean(b),
            SavedValue::String(s) => Value::String(s),
        }
    }
}

/// A parameter's error, as an error of the FMU's parameters.
fn param_error(error: iwmsim_core::Error) -> Error {
    Error::Scenario { origin: "the FMU's parameters".into(), error }
}

const STATE_FORMAT: &str = "iwmsim-fmu-state-2";

/// A log message: category (one of [`super::LOG_CATEGORIES`]), status and text.
#[derive(Debug, Clone, PartialEq)]
pub struct LogEntry {
    /// Category.
    pub category: Category,
    /// The text.
    pub message: String,
}

/// One co-simulation instance (module docs).
#[derive(Debug, Clone)]
pub struct Slave {
    text: Arc<str>,
    guid: Arc<str>,
    vars: Arc<ModelVariables>,
    columns: Arc<Vec<Column>>,
    /// The current value of each parameter and input (None for outputs).
    values: Vec<Option<Value>>,
    /// The inputs that have been set, by name (an override applies only once set; until then
    /// its tunable parameter does).
    inputs_set: BTreeSet<&'static str>,
    /// The inputs or tunable parameters changed since the run last took them.
    dirty: bool,
    phase: Phase,
    start_time: f64,
    run: Option<Run>,
    debug: bool,
    enabled: Vec<Category>,
    log: Vec<LogEntry>,
}

impl Slave {
    /// An instance of the FMU whose resolved scenario is `text` (its `resources/scenario.toml`);
    /// `expected_guid`, the GUID the importer read from `modelDescription.xml`, must be this
    /// scenario's.
    pub fn new(text: &str, expected_guid: Option<&str>) -> Result<Self> {
        let own = guid(text);
        if let Some(g) = expected_guid
            && g != own
        {
            return Err(Error::Input(format!(
                "the GUID {g} of modelDescription.xml does not match this FMU's resources (GUID {own}): the FMU was altered, or its \
                 binary and resources come from different builds"
            )));
        }
        let resolved = scenario_file::parse(text, "the FMU's scenario", &[])?
            .resolve()
            .map_err(|error| Error::Scenario { origin: "the FMU's scenario".into(), error })?;
        let vars = ModelVariables::new(&resolved)?;
        let columns = resolved.columns();
        let values = vars.list().iter().map(|v| v.start.clone()).collect();
        Ok(Self {
            text: text.into(),
            guid: own.into(),
            vars: Arc::new(vars),
            columns: Arc::new(columns),
            values,
            inputs_set: BTreeSet::new(),
            dirty: false,
            phase: Phase::Instantiated,
            start_time: 0.0,
            run: None,
            debug: false,
            enabled: Category::ALL.to_vec(),
            log: Vec::new(),
        })
    }

    /// The variables.
    pub fn variables(&self) -> &ModelVariables {
        &self.vars
    }

    /// The state-machine phase.
    pub fn phase(&self) -> Phase {
        self.phase
    }

    fn expect(&self, allowed: &[Phase], call: &str) -> Result<()> {
        if allowed.contains(&self.phase) {
            Ok(())
        } else {
            Err(Error::Input(format!("{call} is not allowed in state {:?} (allowed in {allowed:?})", self.phase)))
        }
    }

    /// Switches debug logging on or off, for the given categories (none: all).
    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Result<()> {
        let mut chosen = Vec::new();
        for name in categories {
            let c = Category::ALL.iter().find(|c| c.name() == *name).ok_or_else(|| {
                let names: Vec<&str> = Category::ALL.iter().map(|c| c.name()).collect();
                Error::Input(format!("unknown log category `{name}`: expected one of {}", names.join(", ")))
            })?;
            chosen.push(*c);
        }
        self.debug = on;
        self.enabled = if chosen.is_empty() || chosen.contains(&Category::All) { Category::ALL.to_vec() } else { chosen };
        Ok(())
    }

    fn emit(&mut self, category: Category, message: String) {
        self.log.push(LogEntry { category, message });
    }

    /// The messages since the last call that the logging settings let through: a warning, a
    /// discard, an error always (they say why a call failed); an event with debug logging on
    /// for its category.
    pub fn take_log(&mut self) -> Vec<LogEntry> {
        let (debug, enabled) = (self.debug, &self.enabled);
        std::mem::take(&mut self.log).into_iter().filter(|e| e.category.is_status() || (debug && enabled.contains(&e.category))).collect()
    }

    /// Logs a message under a category (for the C shell's own messages, e.g. the call trace).
    pub fn log(&mut self, category: Category, message: impl Into<String>) {
        self.emit(category, message.into());
    }

    /// `fmi2SetupExperiment`: the start time is the brake onset.
    pub fn setup_experiment(&mut self, start_time: f64) -> Result<()> {
        self.expect(&[Phase::Instantiated], "fmi2SetupExperiment")?;
        if !start_time.is_finite() {
            return Err(Error::Input(format!("startTime = {start_time} s: expected a finite time")));
        }
        self.start_time = start_time;
        Ok(())
    }

    /// `fmi2EnterInitializationMode`.
    pub fn enter_initialization(&mut self) -> Result<()> {
        self.expect(&[Phase::Instantiated], "fmi2EnterInitializationMode")?;
        self.phase = Phase::Initialization;
        Ok(())
    }

    /// `fmi2ExitInitializationMode`: builds the run with the parameters set and steps through
    /// the lead-in.
    pub fn exit_initialization(&mut self) -> Result<()> {
        self.expect(&[Phase::Initialization], "fmi2ExitInitializationMode")?;
        self.ensure_run()?;
        self.phase = Phase::StepMode;
        let (h, t) = self.run.as_ref().map_or((0.0, 0.0), |r| (r.stepper.next_step_size(), self.start_time));
        self.emit(
            Category::Events,
            format!("initialised at t = {t} s (the brake onset, after the lead-in); the internal step is {h} s: communication steps must be whole multiples of it"),
        );
        Ok(())
    }

    /// `fmi2Terminate`.
    pub fn terminate(&mut self) -> Result<()> {
        self.expect(&[Phase::StepMode, Phase::Failed], "fmi2Terminate")?;
        self.phase = Phase::Terminated;
        Ok(())
    }

    /// `fmi2Reset`: back to the state after instantiation, every variable at its start value.
    pub fn reset(&mut self) {
        self.values = self.vars.list().iter().map(|v| v.start.clone()).collect();
        self.inputs_set.clear();
        self.dirty = false;
        self.phase = Phase::Instantiated;
        self.start_time = 0.0;
        self.run = None;
    }

    /// The current time \[s\].
    pub fn time(&self) -> f64 {
        match &self.run {
            Some(r) => r.held.unwrap_or(self.start_time + r.stepper.time()),
            None => self.start_time,
        }
    }

    /// Whether the window has ended (`fmi2Terminated`).
    pub fn ended(&self) -> bool {
        self.run.as_ref().is_some_and(|r| r.stepper.done())
    }

    fn param_info(&self, path: &str) -> Option<(usize, &'static ParamInfo)> {
        self.vars.list().iter().enumerate().find_map(|(i, v)| match v.role {
            Role::Parameter(info) if info.path == path => Some((i, info)),
            _ => None,
        })
    }

    fn real(&self, index: usize) -> Option<f64> {
        match self.values.get(index) {
            Some(Some(Value::Real(x))) => Some(*x),
            _ => None,
        }
    }

    fn hold_after_end(&self) -> bool {
        self.vars.list().iter().zip(&self.values).any(|(v, x)| v.role == Role::HoldAfterEnd && *x == Some(Value::Boolean(true)))
    }

    /// The external inputs the run takes, bound through their declarations: the inputs as set;
    /// an override not set yet is the parameter it overrides (tunable), or none (the drive's
    /// own torque demand).
    fn external(&self) -> ExternalInputs {
        let mut e = ExternalInputs::default();
        for (i, v) in self.vars.list().iter().enumerate() {
            let Role::Input(var) = v.role else { continue };
            let value = if self.inputs_set.contains(var.name) || !var.optional {
                self.real(i)
            } else {
                var.overrides.and_then(|path| self.param_info(path)).and_then(|(j, _)| self.real(j))
            };
            var.set(&mut e, value);
        }
        e
    }

    /// The scenario overrides of the parameters changed from their start values.
    fn overrides(&self) -> Vec<crate::Override> {
        self.vars
            .list()
            .iter()
            .zip(&self.values)
            .filter_map(|(v, value)| match (v.role, value) {
                (Role::Parameter(info), Some(value)) if v.start.as_ref() != Some(value) => {
                    Some(crate::Override::new(info.path, value.to_toml()))
                }
                _ => None,
            })
            .collect()
    }

    /// Builds the run, if there is none, from the scenario with the parameters as set, and steps
    /// through the lead-in.
    fn ensure_run(&mut self) -> Result<()> {
        if self.run.is_none() {
            let inputs = self.external();
            self.run = Some(self.replay(&[Entry::Inputs(inputs.into())])?);
            self.dirty = false;
        }
        Ok(())
    }

    /// A run built from the parameters as set, through the lead-in, then through `journal`
    /// (whose first entry is the inputs of the lead-in).
    fn replay(&self, journal: &[Entry]) -> Result<Run> {
        let overrides = self.overrides();
        let resolved = scenario_file::parse(&self.text, "the FMU's scenario", &overrides)?
            .resolve()
            .map_err(|error| Error::Scenario { origin: "the FMU's parameters".into(), error })?;
        let structure = resolved.columns();
        if structure.len() != self.columns.len() || structure.iter().zip(self.columns.iter()).any(|(a, b)| a.name != b.name) {
            return Err(Error::Input(format!(
                "vehicle.kind = \"{}\", suspension.structure = \"{}\" with a {}/{} motor changes the FMU's outputs (the vehicle's corners, the structure's states, the motor's phase channels): generate an FMU of that vehicle, structure and machine instead",
                resolved.vehicle.as_str(),
                resolved.suspension.structure.as_str(),
                resolved.motor.srm.stator_poles,
                resolved.motor.srm.rotor_poles
            )));
        }
        let sim = resolved.build().map_err(|error| Error::Scenario { origin: "the FMU's parameters".into(), error })?;
        let mut stepper = sim.start();
        let inputs_error = |error| Error::Scenario { origin: "the FMU's inputs".into(), error };
        let mut entries = journal.iter();
        if let Some(Entry::Inputs(first)) = entries.next() {
            stepper.set_inputs(first.into()).map_err(inputs_error)?;
        }
        stepper.advance_to(0.0, &mut NoRecorder).map_err(Error::Run)?;
        // A journal is bounded by the window: doStep never steps past its end, so a journal of
        // more steps than simulation.t_max holds is not one this FMU wrote. Refused before any
        // replay (a crafted 10^15 steps would replay for hours).
        let most = (resolved.simulation.t_max / stepper.next_step_size()).ceil() as u64 + 1;
        let claimed = journal.iter().try_fold(0u64, |sum, e| match e {
            Entry::Steps(n) => sum.checked_add(*n),
            Entry::Inputs(_) => Some(sum),
        });
        if claimed.is_none_or(|n| n > most) {
            return Err(Error::Input(format!(
                "the serialised state's journal claims {} steps; the window holds at most {most} (simulation.t_max = {} s at {} s a step): it was not written by this FMU",
                claimed.map_or("more than 2^64".to_string(), |n| n.to_string()),
                resolved.simulation.t_max,
                stepper.next_step_size()
            )));
        }
        for entry in entries {
            match entry {
                Entry::Inputs(e) => stepper.set_inputs(e.into()).map_err(inputs_error)?,
                &Entry::Steps(n) => {
                    for k in 0..n {
                        if stepper.done() {
                            return Err(Error::Input(format!(
                                "the serialised state's journal steps past the end of the window ({} of {n} steps left at t = {} s): it was not written by this FMU",
                                n - k,
                                stepper.time()
                            )));
                        }
                        stepper.step(&mut NoRecorder).map_err(Error::Run)?;
                    }
                }
            }
        }
        let sample = stepper.sample();
        Ok(Run { stepper, journal: journal.to_vec(), sample, held: None, reported_end: false })
    }

    /// Hands changed inputs to the run.
    fn flush_inputs(&mut self) -> Result<()> {
        if !self.dirty {
            return Ok(());
        }
        let inputs = self.external();
        if let Some(run) = &mut self.run
            && *run.stepper.inputs() != inputs
        {
            run.stepper.set_inputs(inputs).map_err(|error| Error::Scenario { origin: "the FMU's inputs".into(), error })?;
            run.push(Entry::Inputs(inputs.into()));
            run.sample = run.stepper.sample();
        }
        self.dirty = false;
        Ok(())
    }

    /// Sets the variable `vr`. A parameter is checked against its declared range here (a rule
    /// that involves other fields when the run is built); an input must be finite (the chopper
    /// overrides are checked against the scenario's rules at the next step).
    pub fn set(&mut self, vr: u32, value: Value) -> Result<()> {
        let var = self.vars.get(vr, value.base())?;
        let (role, name, variability, causality) = (var.role, var.name.clone(), var.variability, var.causality);
        match (causality, variability) {
            (Causality::Output, _) => return Err(Error::Input(format!("`{name}` is an output: it cannot be set"))),
            (Causality::Parameter, FmiVariability::Fixed) => {
                self.expect(&[Phase::Instantiated, Phase::Initialization], &format!("setting the fixed parameter `{name}`"))?
            }
            _ => self.expect(&[Phase::Instantiated, Phase::Initialization, Phase::StepMode], &format!("setting `{name}`"))?,
        }
        match (&role, &value) {
            (Role::Parameter(info), Value::Real(x)) => {
                info.check(*x).map_err(param_error)?;
                // A tunable chopper setting is the input it backs: checked alone as that input is.
                if let (Some(run), Some(input)) = (&self.run, info.path.strip_prefix("motor.control."))
                    && variability == FmiVariability::Tunable
                {
                    run.stepper.check_input(input, *x).map_err(param_error)?;
                }
            }
            (Role::Parameter(info), Value::Integer(i)) => info.check(f64::from(*i)).map_err(param_error)?,
            (Role::Parameter(info), Value::String(s)) => {
                if let iwmsim_core::Allowed::Choice(names) = info.allowed
                    && !names.contains(&s.as_str())
                {
                    return Err(param_error(info.error(format!("\"{s}\""), info.allowed.describe(info.unit))));
                }
            }
            (Role::Input(_), Value::Real(x)) if !x.is_finite() => {
                return Err(Error::Input(format!("input `{name}` = {x}: expected a finite number")));
            }
            // With a run, the value is checked alone now (a chopper angle in the pole pitch, the
            // current limit in its range), so that the call that gave it is the one refused;
            // the rules between inputs apply at the next step.
            (Role::Input(var), Value::Real(x)) => {
                if let Some(run) = &self.run {
                    run.stepper.check_input(var.name, *x).map_err(|error| Error::Scenario { origin: "the FMU's inputs".into(), error })?;
                }
            }
            _ => {}
        }
        self.values[vr as usize] = Some(value);
        match role {
            Role::Input(var) => {
                self.inputs_set.insert(var.name);
                self.dirty = true;
            }
            Role::Parameter(_) if variability == FmiVariability::Tunable => self.dirty = true,
            _ => {}
        }
        if self.phase == Phase::Initialization && causality == Causality::Parameter {
            // A run built early (an output read during initialisation) is built again.
            self.run = None;
        }
        Ok(())
    }

    /// The value of variable `vr` of type `base`.
    pub fn get(&mut self, vr: u32, base: BaseType) -> Result<Value> {
        let var = self.vars.get(vr, base)?;
        let role = var.role;
        if let Some(v) = &self.values[vr as usize] {
            return Ok(v.clone());
        }
        self.expect(&[Phase::Initialization, Phase::StepMode, Phase::Terminated, Phase::Failed], "reading an output")?;
        if self.phase == Phase::Initialization {
            self.ensure_run()?;
        }
        self.flush_inputs()?;
        let run = self.run.as_ref().ok_or_else(|| Error::Input("there is no run to read an output from".into()))?;
        Ok(match role {
            Role::Output(k) => Value::Real(self.columns[k].value(&run.sample)),
            Role::Done => Value::Boolean(run.stepper.done()),
            _ => unreachable!("parameters and inputs always hold a value"),
        })
    }

    /// `fmi2DoStep` from `t` over `h` \[s\]: `t` must be the FMU's time and `h` a whole multiple
    /// of the internal step.
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<StepStatus> {
        self.expect(&[Phase::StepMode], "fmi2DoStep")?;
        let now = self.time();
        let hold = self.hold_after_end();
        self.flush_inputs()?;
        let start_time = self.start_time;
        let Some(run) = self.run.as_mut() else { return Err(Error::Input("there is no run".into())) };
        let internal = run.stepper.next_step_size();
        if !(h.is_finite() && h >= 0.0) {
            return Err(Error::Input(format!("communicationStepSize = {h} s: expected a finite step >= 0 s")));
        }
        if !t.is_finite() || (t - now).abs() > 1e-6 * internal {
            return Err(Error::Input(format!("currentCommunicationPoint = {t} s is not the FMU's time {now} s")));
        }
        let ratio = h / internal;
        let n = ratio.round();
        if (ratio - n).abs() > 1e-6 * n.max(1.0) {
            return Err(Error::Input(format!(
                "communicationStepSize = {h} s is not a whole multiple of the internal step {internal} s (simulation.macro_dt with the \
                 multirate integrator, simulation.dt with the reference)"
            )));
        }
        if run.stepper.done() {
            if hold {
                run.held = Some(now + h);
                return Ok(StepStatus::Complete);
            }
            return Err(Error::Input(format!(
                "the window ended at t = {now} s; set fmu.hold_after_end = true to keep stepping, or call fmi2Terminate or fmi2Reset"
            )));
        }
        let mut taken = 0;
        let mut failure = None;
        for _ in 0..n as u64 {
            taken += 1;
            if let Err(e) = run.stepper.step(&mut NoRecorder) {
                failure = Some(e);
                break;
            }
            if run.stepper.done() {
                break;
            }
        }
        run.push(Entry::Steps(taken));
        if let Some(e) = failure {
            self.phase = Phase::Failed;
            return Err(Error::Run(e));
        }
        run.sample = run.stepper.sample();
        if !run.stepper.done() {
            return Ok(StepStatus::Complete);
        }
        let end = start_time + run.stepper.time();
        let first = !run.reported_end;
        run.reported_end = true;
        if hold {
            run.held = Some(t + h);
        }
        if first {
            let outcome = run.stepper.clone().finish(&mut NoRecorder);
            let m = &outcome.metrics;
            let mut text = format!("the window ended at t = {end:.6} s ({})", outcome.stop.as_str());
            if let (Some(d), Some(s)) = (m.vehicle.braking_distance_m, m.vehicle.braking_duration_s) {
                text.push_str(&format!(": braking distance {d} m in {s} s"));
            }
            self.emit(Category::Events, text);
            for w in &outcome.warnings {
                self.emit(Category::Warning, format!("implausible result: {w}"));
            }
        }
        if hold {
            Ok(StepStatus::Complete)
        } else {
            self.emit(
                Category::Discard,
                format!("the window ended at t = {end:.6} s, inside the step from {t:.6} s: fmi2Terminated is true"),
            );
            Ok(StepStatus::Ended(end))
        }
    }

    /// A copy of this instance's state (`fmi2GetFMUstate`), its log left behind.
    pub fn snapshot(&self) -> Slave {
        Slave { log: Vec::new(), ..self.clone() }
    }

    /// Takes the state of `snapshot` (`fmi2SetFMUstate`), keeping this instance's logging
    /// settings and log.
    pub fn restore(&mut self, snapshot: &Slave) -> Result<()> {
        if snapshot.guid != self.guid {
            return Err(Error::Input("the FMU state belongs to another FMU (its GUID differs)".into()));
        }
        let (debug, enabled, log) = (self.debug, std::mem::take(&mut self.enabled), std::mem::take(&mut self.log));
        *self = Slave { debug, enabled, log, ..snapshot.clone() };
        Ok(())
    }

    /// The state as bytes (`fmi2SerializeFMUstate`).
    pub fn serialize(&self) -> Result<Vec<u8>> {
        if self.phase == Phase::Failed {
            return Err(Error::Input("the state of a failed run cannot be serialised (fmi2Reset starts again)".into()));
        }
        let saved = Saved {
            format: STATE_FORMAT.into(),
            guid: self.guid.to_string(),
            phase: self.phase,
            start_time: self.start_time,
            values: self.values.iter().map(|v| v.as_ref().map(SavedValue::from)).collect(),
            inputs_set: self.inputs_set.iter().map(|n| n.to_string()).collect(),
            run: self.run.as_ref().map(|r| SavedRun { journal: r.journal.clone(), held: r.held, reported_end: r.reported_end }),
        };
        serde_json::to_vec(&saved).map_err(|e| Error::Input(format!("cannot serialise the FMU state: {e}")))
    }

    /// A state from bytes written by [`Slave::serialize`] of this FMU (`fmi2DeSerializeFMUstate`):
    /// the run is rebuilt and its journal replayed.
    pub fn deserialize(&self, bytes: &[u8]) -> Result<Slave> {
        let saved: Saved =
            serde_json::from_slice(bytes).map_err(|e| Error::Input(format!("the bytes are not a serialised iwmsim FMU state: {e}")))?;
        if saved.format != STATE_FORMAT || saved.guid != *self.guid {
            return Err(Error::Input(format!(
                "the serialised state is of format {} for GUID {}; this FMU reads {STATE_FORMAT} for GUID {}",
                saved.format, saved.guid, self.guid
            )));
        }
        if saved.values.len() != self.values.len() {
            return Err(Error::Input("the serialised state has another number of variables than this FMU".into()));
        }
        let mut inputs_set = BTreeSet::new();
        for name in &saved.inputs_set {
            let Some(Role::Input(var)) = self.vars.by_name(name).map(|v| v.role) else {
                return Err(Error::Input(format!("the serialised state sets the input `{name}`, which this FMU does not have")));
            };
            inputs_set.insert(var.name);
        }
        let mut out = self.snapshot();
        out.reset();
        out.values = saved.values.into_iter().map(|v| v.map(Value::from)).collect();
        out.inputs_set = inputs_set;
        out.phase = saved.phase;
        out.start_time = saved.start_time;
        if let Some(r) = saved.run {
            let mut run = out.replay(&r.journal)?;
            run.held = r.held;
            run.reported_end = r.reported_end;
            out.run = Some(run);
        }
        out.dirty = true;
        Ok(out)
    }
}

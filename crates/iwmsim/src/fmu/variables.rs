//! The FMU's variables, generated from the library's one metadata declaration: every scalar
//! scenario parameter ([`iwmsim_core::PARAMS`], named by its scenario path, with the resolved
//! scenario's value as `start`), the external inputs of the model's machine
//! ([`ExternalInputs::vars`]) and of its vehicle (each corner's brake torque command and motor
//! torque demand and the steering, [`ExternalInputs::vehicle_vars`]), bound through their
//! declarations' accessors, and every
//! time-series channel ([`iwmsim_core::Simulation::columns`], named as in `timeseries.csv`
//! without the unit).
//!
//! The value reference of a variable is its index in [`ModelVariables::list`]: unique over all
//! types, which FMI 2.0 allows.

use iwmsim_core::{Allowed, ExternalInputs, InputVar, PARAMS, ParamInfo, ResolvedScenario, Variability};

use super::units;
use crate::error::{Error, Result};

/// FMI base type.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BaseType {
    /// `fmi2Real`.
    Real,
    /// `fmi2Integer` (32-bit).
    Integer,
    /// `fmi2Boolean`.
    Boolean,
    /// `fmi2String`.
    String,
}

impl BaseType {
    /// The element name in `modelDescription.xml`.
    pub fn as_str(self) -> &'static str {
        match self {
            BaseType::Real => "Real",
            BaseType::Integer => "Integer",
            BaseType::Boolean => "Boolean",
            BaseType::String => "String",
        }
    }
}

/// A variable's value.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// A real.
    Real(f64),
    /// A 32-bit integer.
    Integer(i32),
    /// A boolean.
    Boolean(bool),
    /// A string.
    String(String),
}

impl Value {
    /// The base type of the value.
    pub fn base(&self) -> BaseType {
        match self {
            Value::Real(_) => BaseType::Real,
            Value::Integer(_) => BaseType::Integer,
            Value::Boolean(_) => BaseType::Boolean,
            Value::String(_) => BaseType::String,
        }
    }

    /// As a TOML value, for a scenario override.
    pub fn to_toml(&self) -> toml::Value {
        match self {
            Value::Real(x) => toml::Value::Float(*x),
            Value::Integer(i) => toml::Value::Integer(i64::from(*i)),
            Value::Boolean(b) => toml::Value::Boolean(*b),
            Value::String(s) => toml::Value::String(s.clone()),
        }
    }

    /// As written in a `start` attribute.
    pub fn to_xml(&self) -> String {
        match self {
            // Debug is the shortest text that reads back to the same double.
            Value::Real(x) => format!("{x:?}"),
            Value::Integer(i) => i.to_string(),
            Value::Boolean(b) => b.to_string(),
            Value::String(s) => s.clone(),
        }
    }
}

/// FMI causality.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    /// Set before the run (or between steps, if tunable).
    Parameter,
    /// Set by the master between steps.
    Input,
    /// Computed by the FMU.
    Output,
}

/// FMI variability.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FmiVariability {
    /// Constant after initialisation.
    Fixed,
    /// Can change between steps.
    Tunable,
    /// Changes at sample instants.
    Discrete,
    /// Changes continuously.
    Continuous,
}

impl FmiVariability {
    /// The attribute value.
    pub fn as_str(self) -> &'static str {
        match self {
            FmiVariability::Fixed => "fixed",
            FmiVariability::Tunable => "tunable",
            FmiVariability::Discrete => "discrete",
            FmiVariability::Continuous => "continuous",
        }
    }
}

/// What a variable stands for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Role {
    /// A scenario parameter.
    Parameter(&'static ParamInfo),
    /// The FMU's own option: after the window has ended, hold the final state and keep
    /// stepping instead of returning `fmi2Discard`.
    HoldAfterEnd,
    /// An external input, by its declaration.
    Input(&'static InputVar),
    /// A time-series channel: the index in [`iwmsim_core::Simulation::columns`].
    Output(usize),
    /// Whether the window has ended.
    Done,
}

/// One variable of the FMU.
#[derive(Debug, Clone, PartialEq)]
pub struct Variable {
    /// Name (a scenario path, an input or a channel name).
    pub name: String,
    /// Value reference.
    pub value_reference: u32,
    /// Type.
    pub base: BaseType,
    /// Causality.
    pub causality: Causality,
    /// Variability.
    pub variability: FmiVariability,
    /// Unit (declared in `UnitDefinitions`), if any.
    pub unit: Option<&'static str>,
    /// Meaning.
    pub description: String,
    /// Start value (parameters and inputs).
    pub start: Option<Value>,
    /// Least allowed value (reals and integers with a declared range).
    pub min: Option<f64>,
    /// Greatest allowed value.
    pub max: Option<f64>,
    /// What it stands for.
    pub role: Role,
}

/// The inputs of `resolved`'s model ([`ExternalInputs::model_vars`] of its machine and its
/// vehicle).
pub fn inputs_of(resolved: &ResolvedScenario) -> Vec<&'static InputVar> {
    let motor = &resolved.motor;
    ExternalInputs::model_vars(motor.enabled.then_some(motor.kind), resolved.vehicle.corners())
}

/// The parameters that can change between steps: those an input overrides (the SRM chopper's
/// window and limit, which the run re-reads at every chopper sample), each the default of its
/// input until the input is set.
pub fn tunable(inputs: &[&'static InputVar]) -> Vec<&'static str> {
    inputs.iter().filter_map(|v| v.overrides).collect()
}

/// Every variable of the FMU of one scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelVariables {
    list: Vec<Variable>,
}

impl ModelVariables {
    /// The variables of `resolved`'s FMU.
    pub fn new(resolved: &ResolvedScenario) -> Result<Self> {
        let tree = toml::Value::try_from(resolved.scenario()).map_err(|e| Error::Input(format!("cannot list the parameters: {e}")))?;
        let inputs = inputs_of(resolved);
        let tunables = tunable(&inputs);
        let mut list = Vec::new();
        let mut push = |mut v: Variable| {
            v.value_reference = list.len() as u32;
            list.push(v);
        };
        for info in PARAMS {
            let Some(node) = info.path.split('.').try_fold(&tree, |node, key| node.get(key)) else { continue };
            let start = match node {
                toml::Value::Float(x) => Value::Real(*x),
                toml::Value::Integer(i) => Value::Integer(i32::try_from(*i).map_err(|_| Error::Scenario {
                    origin: "the FMU's parameters".into(),
                    error: info.error(i, format!("a whole number up to {} to fit an FMI Integer", i32::MAX)),
                })?),
                toml::Value::Boolean(b) => Value::Boolean(*b),
                toml::Value::String(s) => Value::String(s.clone()),
                // Lists and tables (a flux table, the phase structure angles) are not scalars.
                _ => continue,
            };
            let (min, max) = match info.allowed {
                Allowed::Range(lo, hi) => (lo.is_finite().then_some(lo), hi.is_finite().then_some(hi)),
                Allowed::Integer(lo, hi) => (Some(lo as f64), Some((hi as f64).min(f64::from(i32::MAX)))),
                _ => (None, None),
            };
            let tunable = tunables.contains(&info.path);
            let mut description = info.description.to_string();
            if !info.symbol.is_empty() {
                description = format!("{} ({description})", info.symbol);
            }
            if let Allowed::Choice(_) | Allowed::Rule(_) = info.allowed {
                description = format!("{description}; {}", info.allowed.describe(info.unit));
            }
            push(Variable {
                name: info.path.to_string(),
                value_reference: 0,
                base: start.base(),
                causality: Causality::Parameter,
                variability: if tunable { FmiVariability::Tunable } else { FmiVariability::Fixed },
                unit: if start.base() == BaseType::Real { units::declared(info.unit) } else { None },
                description,
                start: Some(start),
                min,
                max,
                role: Role::Parameter(info),
            });
        }
        push(Variable {
            name: "fmu.hold_after_end".into(),
            value_reference: 0,
            base: BaseType::Boolean,
            causality: Causality::Parameter,
            variability: FmiVariability::Fixed,
            unit: None,
            description: "after the window has ended (the stop, a complete cruise, the time limit): false returns fmi2Discard with \
                          fmi2Terminated; true holds the final state and keeps stepping"
                .into(),
            start: Some(Value::Boolean(false)),
            min: None,
            max: None,
            role: Role::HoldAfterEnd,
        });
        let value_of = |path: &str| path.split('.').try_fold(&tree, |node, key| node.get(key)).and_then(toml::Value::as_float);
        for &var in &inputs {
            // An override starts at the scenario's own value, so an input left alone changes
            // nothing.
            let start = var.overrides.and_then(value_of).unwrap_or(0.0);
            push(Variable {
                name: var.name.to_string(),
                value_reference: 0,
                base: BaseType::Real,
                causality: Causality::Input,
                variability: FmiVariability::Continuous,
                unit: units::declared(var.unit),
                description: var.description.to_string(),
                start: Some(Value::Real(start)),
                min: None,
                max: None,
                role: Role::Input(var),
            });
        }
        let names: Vec<&str> = inputs.iter().map(|v| v.name).collect();
        for (k, column) in resolved.columns().iter().enumerate() {
            if column.name == "t" {
                continue; // the FMU's time is the independent variable
            }
            let name = if names.contains(&column.name) { format!("{}_out", column.name) } else { column.name.to_string() };
            push(Variable {
                name,
                value_reference: 0,
                base: BaseType::Real,
                causality: Causality::Output,
                variability: match column.variability {
                    Variability::Continuous => FmiVariability::Continuous,
                    Variability::Discrete => FmiVariability::Discrete,
                },
                unit: units::declared(column.unit),
                description: column.description.to_string(),
                start: None,
                min: None,
                max: None,
                role: Role::Output(k),
            });
        }
        push(Variable {
            name: "done".into(),
            value_reference: 0,
            base: BaseType::Boolean,
            causality: Causality::Output,
            variability: FmiVariability::Discrete,
            unit: None,
            description: "the window has ended (the stop, a complete cruise or the time limit)".into(),
            start: None,
            min: None,
            max: None,
            role: Role::Done,
        });
        Ok(Self { list })
    }

    /// Every variable, in value-reference order.
    pub fn list(&self) -> &[Variable] {
        &self.list
    }

    /// The variable of value reference `vr`, which must be of type `base`.
    pub fn get(&self, vr: u32, base: BaseType) -> Result<&Variable> {
        match self.list.get(vr as usize) {
            Some(v) if v.base == base => Ok(v),
            Some(v) => Err(Error::Input(format!(
                "value reference {vr} is the {} variable `{}`, not a {} one",
                v.base.as_str(),
                v.name,
                base.as_str()
            ))),
            None => Err(Error::Input(format!("value reference {vr} is unknown (this FMU has {} variables)", self.list.len()))),
        }
    }

    /// The variable named `name`.
    pub fn by_name(&self, name: &str) -> Option<&Variable> {
        self.list.iter().find(|v| v.name == name)
    }

    /// The units the variables use, each once, in first-use order.
    pub fn units(&self) -> Vec<&'static str> {
        let mut out: Vec<&'static str> = Vec::new();
        for u in self.list.iter().filter_map(|v| v.unit) {
            if !out.contains(&u) {
                out.push(u);
            }
        }
        out
    }
}

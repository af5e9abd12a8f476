//! The vehicle the corners make (`[vehicle]`): the quarter car of the paper, one corner under a
//! body that heaves, or the half car, the pitch plane of one side of a symmetric car: a front
//! and a rear corner, each with its in-wheel machine, under a body that heaves and pitches.
//!
//! The half car carries half the car: its sprung mass is that of two of the scenario's quarter
//! cars (`2 m_b`), shared between the axles by the centre of mass's position (the front corner
//! carries `2 m_b b / L`, the rear `2 m_b a / L`); its frontal area is two corners' `aero.area`.
//! Each corner is the scenario's quarter-car corner (its suspension structure, unsprung masses,
//! tyre, brake and machine) with that share of the body above it, except where its axle's
//! section (`[vehicle.front]`, `[vehicle.rear]`) gives its own `quarter_car`, `suspension`,
//! `brake` or `motor.eccentricity`. A scenario file gives only what differs there: the loader
//! lays the axle's keys over the scenario's section (the resolved scenario then spells the
//! whole section out).

use serde::{Deserialize, Serialize};

use crate::error::Result;
use crate::motor::srm::Eccentricity;
use crate::params::{check, invalid};
use crate::scenario::{BrakeConfig, ResolvedScenario, Scenario, SuspensionConfig};
use crate::suspension::QuarterCar;

/// What one axle's corner has of its own (None: the scenario's section).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AxleConfig {
    /// The axle's quarter-car parameters (its `m_b` is the vehicle's share, not given here).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub quarter_car: Option<QuarterCar>,
    /// The axle's vertical structure and its parameters.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub suspension: Option<SuspensionConfig>,
    /// The axle's brake: controller (a constant torque sets the axle's share) and actuator.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub brake: Option<BrakeConfig>,
    /// The axle's machine: its eccentricity (the machine itself is the scenario's).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub motor: Option<AxleMotor>,
}

/// An axle's machine settings of its own.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AxleMotor {
    /// The axle's air-gap eccentricity.
    pub eccentricity: Eccentricity,
}

impl AxleConfig {
    /// Whether it gives nothing of its own (not written into a resolved scenario).
    pub fn is_empty(&self) -> bool {
        *self == Self::default()
    }
}

/// The vehicle (module docs).
// A scenario is described once per run: the half car's size beside the quarter car's nothing
// costs nothing, and a box would cost `Copy`.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum VehicleConfig {
    /// One corner under a body that heaves: the paper's quarter car.
    #[default]
    Quarter,
    /// A front and a rear corner under a body that heaves and pitches.
    Half(HalfCar),
}

/// The half car's geometry and pitch.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HalfCar {
    /// L — wheelbase \[m\]. Assumption (default: 2.7, a mid-size car's).
    pub wheelbase: f64,
    /// a — distance from the front axle back to the sprung mass's centre of mass \[m\], inside
    /// the wheelbase (default: L/2, the axles equally loaded).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cg_to_front: Option<f64>,
    /// h — height of the sprung mass's centre of mass above the ground \[m\]. Assumption
    /// (default: 0.55).
    pub cg_height: f64,
    /// I_y — pitch inertia of the half car's sprung mass about its centre of mass \[kg·m²\]
    /// (default: M_s a b, a dynamic index of 1: the axles' bounce uncoupled).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pitch_inertia: Option<f64>,
    /// Hold the pitch at zero (the body then only heaves; default: false).
    pub lock_pitch: bool,
    /// The front axle's own sections.
    #[serde(skip_serializing_if = "AxleConfig::is_empty")]
    pub front: AxleConfig,
    /// The rear axle's own sections.
    #[serde(skip_serializing_if = "AxleConfig::is_empty")]
    pub rear: AxleConfig,
}

impl Default for HalfCar {
    fn default() -> Self {
        Self {
            wheelbase: 2.7,
            cg_to_front: None,
            cg_height: 0.55,
            pitch_inertia: None,
            lock_pitch: false,
            front: AxleConfig::default(),
            rear: AxleConfig::default(),
        }
    }
}

impl VehicleConfig {
    /// The paper's quarter car (the default, not written into a resolved scenario).
    pub fn is_quarter(&self) -> bool {
        matches!(self, Self::Quarter)
    }

    /// Its `kind`, as a scenario names it.
    pub fn as_str(&self) -> &'static str {
        match self {
            Self::Quarter => "quarter",
            Self::Half(_) => "half",
        }
    }

    /// Number of corners.
    pub fn corners(&self) -> usize {
        match self {
            Self::Quarter => 1,
            Self::Half(_) => 2,
        }
    }
}

impl HalfCar {
    /// a — front axle to the centre of mass \[m\] (its default filled in).
    pub fn a(&self) -> f64 {
        self.cg_to_front.unwrap_or(0.5 * self.wheelbase)
    }

    /// b = L − a — the centre of mass to the rear axle \[m\].
    pub fn b(&self) -> f64 {
        self.wheelbase - self.a()
    }

    /// The sprung mass each axle's corner carries, (front, rear) \[kg\], of a sprung mass
    /// `m_s` \[kg\]: `m_s b / L` and `m_s a / L` (each exactly `m_s / 2` with the centre of mass
    /// midway).
    pub fn shares(&self, m_s: f64) -> (f64, f64) {
        let l = self.wheelbase;
        (m_s * (self.b() / l), m_s * (self.a() / l))
    }

    /// The half car with its derived defaults filled in, for a sprung mass `m_s` \[kg\].
    pub(crate) fn resolved(&self, m_s: f64) -> Self {
        let (a, b) = (self.a(), self.b());
        Self { cg_to_front: Some(a), pitch_inertia: Some(self.pitch_inertia.unwrap_or(m_s * a * b)), ..*self }
    }

    /// Validates: a geometry that can stand, errors named under `vehicle`.
    pub(crate) fn validate(&self) -> Result<()> {
        check("vehicle.wheelbase", self.wheelbase)?;
        check("vehicle.cg_height", self.cg_height)?;
        if let Some(a) = self.cg_to_front
            && !(a.is_finite() && a > 0.0 && a < self.wheelbase)
        {
            return Err(invalid(
                "vehicle.cg_to_front",
                a,
                format!(
                    "a distance inside the wheelbase, in (0, {}) m: a centre of mass outside the axles cannot stand on them",
                    self.wheelbase
                ),
            ));
        }
        if let Some(i) = self.pitch_inertia {
            check("vehicle.pitch_inertia", i)?;
        }
        Ok(())
    }
}

impl Scenario {
    /// The half car (`vehicle.kind = "half"`): its geometry checked and its defaults filled in,
    /// and each axle resolved as the quarter car of its corner, with its share of the sprung
    /// mass (module `vehicle`).
    pub(super) fn resolve_half(&self, half: HalfCar) -> Result<ResolvedScenario> {
        half.validate()?;
        let m_s = 2.0 * self.quarter_car.m_b;
        // The quarter car of an axle: the scenario with the axle's own sections and its share
        // of the sprung mass; an error in one of its own sections named under the axle.
        let axle = |own: &AxleConfig, name: &str, m_b: f64| -> Result<ResolvedScenario> {
            let mut q = self.clone();
            q.vehicle = VehicleConfig::Quarter;
            let mut sections = Vec::new();
            if let Some(car) = own.quarter_car {
                if car.m_b != self.quarter_car.m_b {
                    return Err(invalid(
                        &format!("vehicle.{name}.quarter_car.m_b"),
                        car.m_b,
                        format!(
                            "quarter_car.m_b = {} kg or unset: the half car's sprung mass is 2 quarter_car.m_b, shared between the axles by vehicle.cg_to_front",
                            self.quarter_car.m_b
                        ),
                    ));
                }
                q.quarter_car = car;
                sections.push("quarter_car.");
            }
            if let Some(suspension) = own.suspension {
                q.suspension = suspension;
                sections.push("suspension.");
            }
            if let Some(brake) = own.brake {
                q.brake = brake;
                sections.push("brake.");
            }
            if let Some(motor) = own.motor {
                q.motor.eccentricity = motor.eccentricity;
                sections.push("motor.eccentricity.");
            }
            q.quarter_car.m_b = m_b;
            q.resolve_corner().map_err(|e| match e {
                crate::Error::InvalidParameter { name: field, value, unit, expected } if sections.iter().any(|p| field.starts_with(p)) => {
                    crate::Error::InvalidParameter { name: format!("vehicle.{name}.{field}"), value, unit, expected }
                }
                e => e,
            })
        };
        let (front, rear) = half.shares(m_s);
        let axles = vec![axle(&half.front, "front", front)?, axle(&half.rear, "rear", rear)?];
        let mut whole = axle(&AxleConfig::default(), "", self.quarter_car.m_b)?;
        whole.scenario.vehicle = VehicleConfig::Half(half.resolved(m_s));
        whole.axles = axles;
        Ok(whole)
    }
}

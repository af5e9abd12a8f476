//! The vehicle the corners make (`[vehicle]`): the quarter car of the paper, one corner under a
//! body that heaves, or the half car, the pitch plane of one side of a symmetric car: a front
//! and a rear corner, each with its in-wheel machine, under a body that heaves and pitches.
//!
//! The half car carries half the car: its sprung mass is that of two of the scenario's quarter
//! cars (`2 m_b`), shared between the axles by the centre of mass's position (the front corner
//! carries `2 m_b b / L`, the rear `2 m_b a / L`); its frontal area is two corners' `aero.area`.
//! Each corner is the scenario's quarter-car corner (its suspension structure, unsprung masses,
//! tyre, brake and machine) with that share of the body above it.

use serde::{Deserialize, Serialize};

use crate::error::Result;
use crate::params::{check, invalid};

/// The vehicle (module docs).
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
}

impl Default for HalfCar {
    fn default() -> Self {
        Self { wheelbase: 2.7, cg_to_front: None, cg_height: 0.55, pitch_inertia: None, lock_pitch: false }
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

//! The body (chassis): its mass, its air drag, the road's slope under it and its own states,
//! the longitudinal motion and the heave of the sprung mass (paper Eq. 1, rows 1 and 3). Its
//! corners ([`super::corner`]) hang from it at their mounts; it integrates the forces they
//! return.
//!
//! # Equations
//!
//! ```text
//! M v̇     = Σ_c (F_x,c − F_roll,c) − F_air − M g sin α (+ Σ_c F_ul,c in the `paper` UEMF mode, E16)
//! m_b z̈_b = Σ_c F_s,c                     (F_s,c the force of corner c's suspension on the body)
//! ẋ = v,   F_air = ½ ρ C_d A v |v|
//! ```
//!
//! `M` is the translating mass, the body's and every corner's unsprung masses (`m_b + m_sa +
//! m_wa` for the traditional quarter car, `m_b + m_s1 + m_s + m_r` for the DVAS), `α` the road
//! slope (uphill positive). With the speed held (the lead-in and an idle cruise) `v̇ = 0`. This
//! body has no pitch or roll: every corner's mount moves with its heave.

use serde::{Deserialize, Serialize};

use super::corner::CornerForces;
use crate::error::Result;
use crate::params::check;
use crate::suspension::{Mount, StateVar};
use crate::units::G;

/// Air drag (docs/MODEL.md §0.2).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Aero {
    /// ρ — air density \[kg/m³\]. Assumption (default: 1.18).
    pub rho: f64,
    /// C_d — drag coefficient \[–\]. Assumption (default: 0.30).
    pub cd: f64,
    /// A — frontal area carried by the body \[m²\]: for the quarter car a quarter of 2.2 m²
    /// (default: 0.55).
    pub area: f64,
}

impl Default for Aero {
    fn default() -> Self {
        Self { rho: 1.18, cd: 0.30, area: 0.55 }
    }
}

impl Aero {
    /// Validates; errors named under `prefix`.
    pub fn validate(&self, prefix: &str) -> Result<()> {
        let Self { rho, cd, area } = *self;
        for (key, value) in [("rho", rho), ("cd", cd), ("area", area)] {
            check(&format!("{prefix}.{key}"), value)?;
        }
        Ok(())
    }
}

/// Number of body states.
pub const BODY_LEN: usize = 4;

/// The body's state.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct BodyState {
    /// x — distance travelled since the start of the run \[m\].
    pub x: f64,
    /// v — vehicle speed \[m/s\].
    pub v: f64,
    /// z_b — heave of the sprung mass from static equilibrium \[m\].
    pub z: f64,
    /// ż_b — its vertical velocity \[m/s\].
    pub vz: f64,
}

impl BodyState {
    /// The state variables, in vector order.
    pub const VARS: [StateVar; BODY_LEN] = [
        StateVar { name: "x", unit: "m", description: "distance travelled since the start of the run", limit: 1e7 },
        StateVar { name: "v", unit: "m/s", description: "vehicle speed", limit: 1e3 },
        StateVar { name: "z_b", unit: "m", description: "sprung-mass displacement from static equilibrium", limit: 1.0 },
        StateVar { name: "vz_b", unit: "m/s", description: "sprung-mass vertical velocity", limit: 1e3 },
    ];

    /// As a flat vector.
    #[inline(always)]
    pub fn to_array(&self) -> [f64; BODY_LEN] {
        [self.x, self.v, self.z, self.vz]
    }

    /// Whether every state is within its bound in `limits` (false for a NaN).
    #[inline(always)]
    pub fn within(&self, limits: &Self) -> bool {
        (self.x.abs() <= limits.x) & (self.v.abs() <= limits.v) & (self.z.abs() <= limits.z) & (self.vz.abs() <= limits.vz)
    }

    /// From a flat vector.
    #[inline(always)]
    pub fn from_array(a: &[f64; BODY_LEN]) -> Self {
        let [x, v, z, vz] = *a;
        Self { x, v, z, vz }
    }
}

/// What the body's part of the derivative computes besides its rates.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct BodyOutputs {
    /// F_air — air drag \[N\].
    pub f_air: f64,
    /// v̇ — longitudinal acceleration \[m/s²\].
    pub accel: f64,
    /// z̈_b — sprung-mass acceleration (SMA) \[m/s²\].
    pub sprung_accel: f64,
}

/// The body, ready to run.
#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    m_b: f64,
    mass: f64,
    aero: Aero,
    slope: f64,
    f_grade: f64,
}

impl Body {
    /// A body of sprung mass `m_b` \[kg\] over corners whose unsprung masses are `unsprung`
    /// \[kg\] (in the corners' order, each corner's bodies in its order), with air drag `aero`, on
    /// a road of slope `slope` \[rad\] (uphill positive).
    pub fn new(m_b: f64, unsprung: impl IntoIterator<Item = f64>, aero: Aero, slope: f64) -> Self {
        // Summed in order from m_b: the quarter car's (m_b + m_sa) + m_wa.
        let mass = unsprung.into_iter().fold(m_b, |m, u| m + u);
        Self { m_b, mass, aero, slope, f_grade: mass * G * slope.sin() }
    }

    /// m_b — the sprung mass \[kg\].
    pub fn sprung_mass(&self) -> f64 {
        self.m_b
    }

    /// M — the translating mass \[kg\].
    pub fn mass(&self) -> f64 {
        self.mass
    }

    /// Air drag.
    pub fn aero(&self) -> &Aero {
        &self.aero
    }

    /// α — road slope \[rad\], uphill positive.
    pub fn slope(&self) -> f64 {
        self.slope
    }

    /// M g sin α — the grade force \[N\].
    pub fn grade_force(&self) -> f64 {
        self.f_grade
    }

    /// The motion of every mount at state `s`: the body's heave (a body without pitch or roll).
    #[inline(always)]
    pub fn mount(&self, s: &BodyState) -> Mount {
        Mount { z: s.z, vz: s.vz }
    }

    /// F_air — air drag at speed `v` \[m/s\] \[N\].
    #[inline(always)]
    pub fn air_drag(&self, v: f64) -> f64 {
        0.5 * self.aero.rho * self.aero.cd * self.aero.area * v * v.abs()
    }

    /// The body's rates into `ds` from its state `s`, the forces of its corners `forces` (at
    /// least one) and whether the speed is held (`hold_speed`), and its outputs (module docs).
    #[inline(always)]
    pub fn rates(&self, s: &BodyState, forces: &[CornerForces], hold_speed: bool, ds: &mut BodyState) -> BodyOutputs {
        let f_air = self.air_drag(s.v);
        // Summed from the first corner's (one corner's forces are its own, to the bit).
        let (first, rest) = forces.split_first().expect("a body carries at least one corner");
        let (mut f_x, mut f_ul, mut f_z) = (first.f_x, first.f_ul, first.f_z);
        for f in rest {
            f_x += f.f_x;
            f_ul += f.f_ul;
            f_z += f.f_z;
        }
        let accel = if hold_speed { 0.0 } else { (f_x - f_air - self.f_grade + f_ul) / self.mass };
        let sprung_accel = f_z / self.m_b;
        *ds = BodyState { x: s.v, v: accel, z: s.vz, vz: sprung_accel };
        BodyOutputs { f_air, accel, sprung_accel }
    }
}

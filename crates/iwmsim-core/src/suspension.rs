//! Vertical dynamics of the in-wheel-motor corner: the traditional 3-mass structure (paper Eq. 1,
//! rows 3–5) and the dynamic vibration absorbing system, DVAS, with 4 masses (paper Eq. 3).
//!
//! # Frames and signs
//!
//! `z` is up; every displacement is measured from static equilibrium (so gravity and the static
//! spring preloads cancel, E14). The road height under the tire is `z_r`. The
//! stator–rotor force `F_sr` (the vertical UEMF `F_uv` of the motor model, docs/MODEL.md §0,
//! E12) acts `+F_sr` on the rotor body and `−F_sr` on the stator body, which is the sign of `F_d`
//! in paper Eq. (1). The air-gap eccentricity is `ε_y = z_stator − z_rotor`.
//!
//! # Traditional structure (paper Eq. 1, rows 3–5)
//!
//! ```text
//! m_b  z̈_b  = −k_s (z_b − z_sa) − c_s (ż_b − ż_sa)
//! m_sa z̈_sa = −k_s (z_sa − z_b) − c_s (ż_sa − ż_b) − k_sa (z_sa − z_wa) − c_sa (ż_sa − ż_wa) − F_sr
//! m_wa z̈_wa = F_t − k_sa (z_wa − z_sa) − c_sa (ż_wa − ż_sa) + F_sr
//! ```
//!
//! `m_sa` is the stator + axle + wheel-carrier mass, `m_wa` the rotor + tire mass; the tire acts
//! on `m_wa`. `F_t` is the dynamic tire force of [`crate::tire::tire_forces`] (`k_t (z_r − z_wa)`
//! while in contact, as in Eq. 1). The bearing damping `c_sa` is absent from Eq. (1); it defaults
//! to the 500 N·s/m assumed for the DVAS bearing (E13), a 1.76 % damping ratio of the bearing
//! mode (`iwmsim modes`, mode 3 at 118.4 Hz; 1.3 % for the two masses on the bearing alone): without
//! it the UEMF's negative stiffness, modulated by the commutation, closes the air gap on rough
//! roads (docs/MODEL.md §11). `c_sa = 0` is Eq. (1) as printed.
//!
//! # DVAS (paper Eq. 3)
//!
//! ```text
//! m_b  z̈_b  = −k_s (z_b − z_s1) − c_s (ż_b − ż_s1)
//! m_r  z̈_r  = −k_b (z_r − z_s) − c_b (ż_r − ż_s) + F_sr
//! m_s  z̈_s  = −k_d (z_s − z_s1) − c_d (ż_s − ż_s1) − k_b (z_s − z_r) − c_b (ż_s − ż_r) − F_sr
//! m_s1 z̈_s1 = F_t − k_s (z_s1 − z_b) − c_s (ż_s1 − ż_b) − k_d (z_s1 − z_s) − c_d (ż_s1 − ż_s)
//! ```
//!
//! `m_s1` is knuckle + axle + tire (the tire acts on it), `m_s` the stator suspended on the DVAS
//! spring/damper `k_d, c_d`, `m_r` the rotor on the bearing `k_b, c_b` (c_b is not given by the
//! paper: E13, default 500 N·s/m).
//!
//! # Body and corner
//!
//! In the plant ([`crate::plant`]) the sprung mass is the body's and the rest is the corner's:
//! the corner takes the motion of its mount on the body (`z_b`, `ż_b`) and returns the force of
//! its suspension spring and damper on the body, `−k_s (z_b − z_u) − c_s (ż_b − ż_u)` (`z_u` the
//! body below the spring), and the body integrates `m_b z̈_b` from the forces of its corners
//! ([`Suspension::corner_derivative`]). [`Suspension::derivative`] composes the two into the
//! quarter car's equations above, in the slots of [`TraditionalState`] and [`DvasState`] (the
//! linear analyses and the Floquet scan use it); the plant composes the same two pieces.
//!
//! # Ride outputs
//!
//! Sprung-mass acceleration SMA = `z̈_b`; rattle space RS = `z_b − z_sa` (traditional) or
//! `z_b − z_s1` (DVAS); tire deflection TD = `z_w − z_r` with `z_w` the body the tire acts on.

use serde::{Deserialize, Serialize};

use crate::error::Result;
use crate::params::check;
use crate::tire::{TireLoad, tire_forces};

/// Number of vertical state slots of the quarter car (positions and velocities of up to four
/// bodies: the body's heave and the corner's).
pub const VERTICAL_LEN: usize = 8;

/// Number of vertical state slots of a corner (positions and velocities of up to three
/// unsprung bodies): the traditional structure's `z_sa, z_wa, ż_sa, ż_wa` (the last two slots
/// zero), the DVAS's `z_s1, z_s, z_r, ż_s1, ż_s, ż_r`.
pub const CORNER_VERTICAL_LEN: usize = 6;

/// The motion of a corner's mount on the body: its height and vertical velocity, from static
/// equilibrium.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Mount {
    /// z — height of the mount \[m\].
    pub z: f64,
    /// ż — its vertical velocity \[m/s\].
    pub vz: f64,
    /// F_bar — a force in parallel with the suspension spring, on the corner upward (on the
    /// body downward) \[N\]: an anti-roll bar's at this corner (zero without one).
    pub f_bar: f64,
}

/// Parameters shared by both structures (paper Table 2).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct QuarterCar {
    /// m_b — sprung mass \[kg\]. Paper Table 2 (default: 332).
    pub m_b: f64,
    /// k_s — suspension stiffness \[N/m\]. Paper Table 2 (default: 15 800).
    pub k_s: f64,
    /// c_s — suspension damping \[N·s/m\]. Paper Table 2 (default: 1270).
    pub c_s: f64,
    /// k_t — tire vertical stiffness \[N/m\]. Paper Table 2 (default: 220 000).
    pub k_t: f64,
    /// c_t — tire vertical damping \[N·s/m\]. Not in the paper (default: 0).
    pub c_t: f64,
    /// R_e — tire effective rolling radius \[m\]. Paper Table 2 (default: 0.316).
    pub r_e: f64,
    /// J — wheel (and rotor) moment of inertia \[kg·m²\]. Paper Table 2 (default: 0.9).
    pub j_wheel: f64,
}

impl Default for QuarterCar {
    fn default() -> Self {
        Self { m_b: 332.0, k_s: 15_800.0, c_s: 1270.0, k_t: 220_000.0, c_t: 0.0, r_e: 0.316, j_wheel: 0.9 }
    }
}

/// Parameters of the traditional structure (paper Table 2, Eq. 1).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TraditionalParams {
    /// m_sa — stator + axle + wheel-carrier mass \[kg\]. Paper Table 2 (default: 70).
    pub m_sa: f64,
    /// m_wa — rotor + tire mass \[kg\]. Paper Table 2 (default: 40).
    pub m_wa: f64,
    /// k_sa — motor bearing stiffness \[N/m\]. Paper Table 2 (default: 1.4e7).
    pub k_sa: f64,
    /// c_sa — motor bearing damping \[N·s/m\]. Not in Eq. 1; the E13 value of c_b, docs/MODEL.md
    /// §11 (default: 500).
    pub c_sa: f64,
}

impl Default for TraditionalParams {
    fn default() -> Self {
        Self { m_sa: 70.0, m_wa: 40.0, k_sa: 1.4e7, c_sa: 500.0 }
    }
}

/// Parameters of the DVAS structure (paper Table 2, Eq. 3).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DvasParams {
    /// m_s1 — knuckle + axle + tire mass \[kg\]. Paper Table 2 (default: 25).
    pub m_s1: f64,
    /// m_s — stator mass \[kg\]. Paper Table 2, printed "m_c" (E4) (default: 20).
    pub m_s: f64,
    /// m_r — rotor + disc mass \[kg\]. Paper Table 2 (default: 25).
    pub m_r: f64,
    /// k_d — DVAS absorber stiffness \[N/m\]. Paper Table 2 (default: 53 000).
    pub k_d: f64,
    /// c_d — DVAS absorber damping \[N·s/m\]. Paper Table 2 (default: 1900).
    pub c_d: f64,
    /// k_b — motor bearing stiffness \[N/m\]. Paper Table 2 (default: 1.4e7).
    pub k_b: f64,
    /// c_b — motor bearing damping \[N·s/m\]. Not in the paper: E13 (default: 500).
    pub c_b: f64,
}

impl Default for DvasParams {
    fn default() -> Self {
        Self { m_s1: 25.0, m_s: 20.0, m_r: 25.0, k_d: 53_000.0, c_d: 1900.0, k_b: 1.4e7, c_b: 500.0 }
    }
}

impl QuarterCar {
    /// Validates against the parameter metadata; errors are named under `prefix`.
    pub fn validate(&self, prefix: &str) -> Result<()> {
        let Self { m_b, k_s, c_s, k_t, c_t, r_e, j_wheel } = *self;
        for (key, value) in [("m_b", m_b), ("k_s", k_s), ("c_s", c_s), ("k_t", k_t), ("c_t", c_t), ("r_e", r_e), ("j_wheel", j_wheel)] {
            check(&format!("{prefix}.{key}"), value)?;
        }
        Ok(())
    }
}

impl TraditionalParams {
    /// Validates against the parameter metadata; errors are named under `prefix`.
    pub fn validate(&self, prefix: &str) -> Result<()> {
        let Self { m_sa, m_wa, k_sa, c_sa } = *self;
        for (key, value) in [("m_sa", m_sa), ("m_wa", m_wa), ("k_sa", k_sa), ("c_sa", c_sa)] {
            check(&format!("{prefix}.{key}"), value)?;
        }
        Ok(())
    }
}

impl DvasParams {
    /// Validates against the parameter metadata; errors are named under `prefix`.
    pub fn validate(&self, prefix: &str) -> Result<()> {
        let Self { m_s1, m_s, m_r, k_d, c_d, k_b, c_b } = *self;
        for (key, value) in [("m_s1", m_s1), ("m_s", m_s), ("m_r", m_r), ("k_d", k_d), ("c_d", c_d), ("k_b", k_b), ("c_b", c_b)] {
            check(&format!("{prefix}.{key}"), value)?;
        }
        Ok(())
    }
}

/// Which suspension structure a scenario uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Structure {
    /// Paper Eq. (1): motor stator on the axle, rotor on the wheel, 3 masses.
    Traditional,
    /// Paper Eq. (3): motor suspended as a dynamic vibration absorber, 4 masses.
    Dvas,
}

impl Structure {
    /// Lower-case name, as in a scenario file (`suspension.structure`).
    pub fn as_str(self) -> &'static str {
        match self {
            Structure::Traditional => "traditional",
            Structure::Dvas => "dvas",
        }
    }
}

/// One state variable: name, unit, meaning, and the bound past which it counts as diverged.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StateVar {
    /// Name (as in the time series and in errors).
    pub name: &'static str,
    /// SI unit.
    pub unit: &'static str,
    /// Meaning.
    pub description: &'static str,
    /// |value| above this is divergence.
    pub limit: f64,
}

const fn pos(name: &'static str, description: &'static str) -> StateVar {
    StateVar { name, unit: "m", description, limit: 1.0 }
}
const fn vel(name: &'static str, description: &'static str) -> StateVar {
    StateVar { name, unit: "m/s", description, limit: 1e3 }
}

/// Named state of the traditional structure (from static equilibrium). It occupies the first
/// six vertical slots; the last two stay zero.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct TraditionalState {
    /// z_b — sprung-mass displacement \[m\].
    pub z_b: f64,
    /// z_sa — stator, axle and wheel-carrier displacement \[m\].
    pub z_sa: f64,
    /// z_wa — rotor and tire displacement \[m\].
    pub z_wa: f64,
    /// ż_b \[m/s\].
    pub vz_b: f64,
    /// ż_sa \[m/s\].
    pub vz_sa: f64,
    /// ż_wa \[m/s\].
    pub vz_wa: f64,
}

impl TraditionalState {
    /// The state variables, in slot order.
    pub const VARS: [StateVar; 6] = [
        pos("z_b", "sprung-mass displacement from static equilibrium"),
        pos("z_sa", "stator + axle displacement from static equilibrium"),
        pos("z_wa", "rotor + tire displacement from static equilibrium"),
        vel("vz_b", "sprung-mass vertical velocity"),
        vel("vz_sa", "stator + axle vertical velocity"),
        vel("vz_wa", "rotor + tire vertical velocity"),
    ];

    /// From the vertical slots.
    #[inline]
    pub fn from_slots(y: &[f64; VERTICAL_LEN]) -> Self {
        let [z_b, z_sa, z_wa, vz_b, vz_sa, vz_wa, _, _] = *y;
        Self { z_b, z_sa, z_wa, vz_b, vz_sa, vz_wa }
    }

    /// Into the vertical slots (the unused slots zero).
    #[inline]
    pub fn to_slots(&self) -> [f64; VERTICAL_LEN] {
        [self.z_b, self.z_sa, self.z_wa, self.vz_b, self.vz_sa, self.vz_wa, 0.0, 0.0]
    }
}

/// Named state of the DVAS structure (from static equilibrium), all eight vertical slots.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct DvasState {
    /// z_b — sprung-mass displacement \[m\].
    pub z_b: f64,
    /// z_s1 — knuckle, axle and tire displacement \[m\].
    pub z_s1: f64,
    /// z_s — stator displacement \[m\].
    pub z_s: f64,
    /// z_r — rotor displacement \[m\].
    pub z_r: f64,
    /// ż_b \[m/s\].
    pub vz_b: f64,
    /// ż_s1 \[m/s\].
    pub vz_s1: f64,
    /// ż_s \[m/s\].
    pub vz_s: f64,
    /// ż_r \[m/s\].
    pub vz_r: f64,
}

impl DvasState {
    /// The state variables, in slot order.
    pub const VARS: [StateVar; 8] = [
        pos("z_b", "sprung-mass displacement from static equilibrium"),
        pos("z_s1", "knuckle + axle + tire displacement from static equilibrium"),
        pos("z_s", "stator displacement from static equilibrium"),
        pos("z_r", "rotor displacement from static equilibrium"),
        vel("vz_b", "sprung-mass vertical velocity"),
        vel("vz_s1", "knuckle + axle + tire vertical velocity"),
        vel("vz_s", "stator vertical velocity"),
        vel("vz_r", "rotor vertical velocity"),
    ];

    /// From the vertical slots.
    #[inline]
    pub fn from_slots(y: &[f64; VERTICAL_LEN]) -> Self {
        let [z_b, z_s1, z_s, z_r, vz_b, vz_s1, vz_s, vz_r] = *y;
        Self { z_b, z_s1, z_s, z_r, vz_b, vz_s1, vz_s, vz_r }
    }

    /// Into the vertical slots.
    #[inline]
    pub fn to_slots(&self) -> [f64; VERTICAL_LEN] {
        [self.z_b, self.z_s1, self.z_s, self.z_r, self.vz_b, self.vz_s1, self.vz_s, self.vz_r]
    }
}

/// The traditional corner's state variables in slot order ([`TraditionalState::VARS`] without
/// the body's).
const TRADITIONAL_CORNER_VARS: [StateVar; 4] =
    [TraditionalState::VARS[1], TraditionalState::VARS[2], TraditionalState::VARS[4], TraditionalState::VARS[5]];

/// The DVAS corner's state variables in slot order ([`DvasState::VARS`] without the body's).
const DVAS_CORNER_VARS: [StateVar; 6] =
    [DvasState::VARS[1], DvasState::VARS[2], DvasState::VARS[3], DvasState::VARS[5], DvasState::VARS[6], DvasState::VARS[7]];

/// What the vertical dynamics report alongside the derivative.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct VerticalOutputs {
    /// F_z — normal tire load \[N\] (the static load in `static` mode).
    pub f_z: f64,
    /// Rattle space (suspension deflection) \[m\].
    pub rattle: f64,
    /// Tire deflection z_w − z_r \[m\].
    pub tire_deflection: f64,
    /// z_stator − z_rotor — the stator–rotor offset the suspension produces \[m\]: the dynamic
    /// part of the vertical air-gap eccentricity (the motor adds any static part).
    pub stator_rotor_offset: f64,
    /// The motor bearing's dynamic force on the rotor, upward positive \[N\]: its spring and
    /// damper across the stator–rotor offset, `k (z_stator − z_rotor) + c (ż_stator − ż_rotor)`
    /// (k_sa, c_sa or k_b, c_b), from static equilibrium (the static preload not included).
    pub bearing_force: f64,
}

/// Road input under the tire.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RoadInput {
    /// z_r — road height \[m\].
    pub z: f64,
    /// ż_r — its time derivative \[m/s\].
    pub vz: f64,
}

/// The traditional structure, ready to run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Traditional {
    /// Shared quarter-car parameters.
    pub car: QuarterCar,
    /// Structure parameters.
    pub p: TraditionalParams,
}

/// The DVAS structure, ready to run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dvas {
    /// Shared quarter-car parameters.
    pub car: QuarterCar,
    /// Structure parameters.
    pub p: DvasParams,
}

/// A suspension structure (an enum of concrete structs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Suspension {
    /// Paper Eq. (1).
    Traditional(Traditional),
    /// Paper Eq. (3).
    Dvas(Dvas),
}

/// The vertical structure as a linear system in body order (tire in contact):
///
/// ```text
/// M ẍ + C ẋ + K x = e_t (k_t z_r + c_t ż_r) + (e_rotor − e_stator) F_sr
/// SMA = ẍ_0,   RS = x_0 − x_rattle,   TD = x_tire − z_r,   ε_y = x_stator − x_rotor
/// ```
///
/// `x` are the bodies' displacements from static equilibrium (the order of [`LinearModel::dofs`],
/// slots `0..n` of the state; their velocities are slots `n..2n`) and `e_j` the unit vector of
/// body `j`. [`Suspension::derivative`] with [`TireLoad::Static`] is exactly this system.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearModel {
    /// The bodies' displacement names, in body order (3 or 4).
    pub dofs: &'static [&'static str],
    /// Body masses \[kg\] (diagonal of M; unused entries zero).
    pub m: [f64; 4],
    /// Damping matrix C \[N·s/m\] (symmetric; the tire damper included).
    pub c: [[f64; 4]; 4],
    /// Stiffness matrix K \[N/m\] (symmetric; the tire spring included).
    pub k: [[f64; 4]; 4],
    /// k_t — tire stiffness \[N/m\], the road input's gain.
    pub k_t: f64,
    /// c_t — tire damping \[N·s/m\], the road velocity's gain.
    pub c_t: f64,
    /// The body the tire acts on.
    pub tire_body: usize,
    /// The body below the suspension spring: RS = x_0 − x_rattle_body.
    pub rattle_body: usize,
    /// The stator's body (F_sr acts −1 on it).
    pub stator_body: usize,
    /// The rotor's body (F_sr acts +1 on it).
    pub rotor_body: usize,
}

impl LinearModel {
    /// Number of bodies.
    pub fn bodies(&self) -> usize {
        self.dofs.len()
    }

    /// The model with a linearised stator–rotor force `F_sr = −k_e ε_y` \[N\], ε_y = x_stator −
    /// x_rotor: the UEMF's negative stiffness `k_e` \[N/m\] subtracted from the bearing's.
    pub fn with_uemf_stiffness(mut self, k_e: f64) -> Self {
        let (s, r) = (self.stator_body, self.rotor_body);
        self.k[s][s] -= k_e;
        self.k[r][r] -= k_e;
        self.k[s][r] += k_e;
        self.k[r][s] += k_e;
        self
    }
}

/// Potential energy of the tire spring \[J\] for compression `d` = z_r − z_w, consistent with the
/// force law of [`tire_forces`] (with lift-off the force saturates at −F_z0).
fn tire_potential(load: TireLoad, f_z0: f64, k_t: f64, d: f64) -> f64 {
    match load {
        TireLoad::Static => 0.5 * k_t * d * d,
        TireLoad::Dynamic => {
            let d_lift = -f_z0 / k_t;
            if d >= d_lift { 0.5 * k_t * d * d } else { 0.5 * k_t * d_lift * d_lift - f_z0 * (d - d_lift) }
        }
    }
}

impl Suspension {
    /// Builds the structure.
    pub fn new(structure: Structure, car: QuarterCar, traditional: TraditionalParams, dvas: DvasParams) -> Self {
        match structure {
            Structure::Traditional => Suspension::Traditional(Traditional { car, p: traditional }),
            Structure::Dvas => Suspension::Dvas(Dvas { car, p: dvas }),
        }
    }

    /// The structure's tag.
    pub fn structure(&self) -> Structure {
        match self {
            Suspension::Traditional(_) => Structure::Traditional,
            Suspension::Dvas(_) => Structure::Dvas,
        }
    }

    /// Shared quarter-car parameters.
    pub fn car(&self) -> &QuarterCar {
        match self {
            Suspension::Traditional(s) => &s.car,
            Suspension::Dvas(s) => &s.car,
        }
    }

    /// Total mass of the quarter car \[kg\]: the translating mass of paper Eq. (1), row 1.
    pub fn total_mass(&self) -> f64 {
        match self {
            Suspension::Traditional(s) => s.car.m_b + s.p.m_sa + s.p.m_wa,
            Suspension::Dvas(s) => s.car.m_b + s.p.m_s1 + s.p.m_s + s.p.m_r,
        }
    }

    /// The corner's unsprung masses \[kg\], in its bodies' order (the stator and axle, the rotor
    /// and tire; or the knuckle, stator and rotor): every body but the sprung mass.
    pub fn unsprung_masses(&self) -> Vec<f64> {
        let (m, _) = self.mass_stiffness();
        m[1..self.bodies()].to_vec()
    }

    /// Number of bodies (3 or 4).
    pub fn bodies(&self) -> usize {
        match self {
            Suspension::Traditional(_) => 3,
            Suspension::Dvas(_) => 4,
        }
    }

    /// The structure's state variables, in slot order (the first `2 × bodies` slots; any
    /// further slot is unused and stays zero).
    pub fn state_vars(&self) -> &'static [StateVar] {
        match self {
            Suspension::Traditional(_) => &TraditionalState::VARS,
            Suspension::Dvas(_) => &DvasState::VARS,
        }
    }

    /// z_stator − z_rotor — the stator–rotor offset at slots `y` \[m\]: the dynamic part of the
    /// vertical air-gap eccentricity.
    #[inline]
    pub fn stator_rotor_offset(&self, y: &[f64; VERTICAL_LEN]) -> f64 {
        match self {
            Suspension::Traditional(_) => {
                let x = TraditionalState::from_slots(y);
                x.z_sa - x.z_wa
            }
            Suspension::Dvas(_) => {
                let x = DvasState::from_slots(y);
                x.z_s - x.z_r
            }
        }
    }

    /// The bearing stiffness between stator and rotor, k_sa or k_b \[N/m\].
    pub fn bearing_stiffness(&self) -> f64 {
        match self {
            Suspension::Traditional(s) => s.p.k_sa,
            Suspension::Dvas(s) => s.p.k_b,
        }
    }

    /// Name of the bearing stiffness parameter in a scenario.
    pub fn bearing_stiffness_name(&self) -> &'static str {
        match self {
            Suspension::Traditional(_) => "suspension.traditional.k_sa",
            Suspension::Dvas(_) => "suspension.dvas.k_b",
        }
    }

    /// Initial slots for a rigid offset `z0` of every body (static equilibrium over a road of
    /// height `z0`).
    pub fn rigid_offset(&self, z0: f64) -> [f64; VERTICAL_LEN] {
        match self {
            Suspension::Traditional(_) => TraditionalState { z_b: z0, z_sa: z0, z_wa: z0, ..Default::default() }.to_slots(),
            Suspension::Dvas(_) => DvasState { z_b: z0, z_s1: z0, z_s: z0, z_r: z0, ..Default::default() }.to_slots(),
        }
    }

    /// The corner's state variables, in slot order (the first `2 × (bodies − 1)` slots of a
    /// corner; any further slot is unused and stays zero): the quarter car's without the body's.
    pub fn corner_state_vars(&self) -> &'static [StateVar] {
        match self {
            Suspension::Traditional(_) => &TRADITIONAL_CORNER_VARS,
            Suspension::Dvas(_) => &DVAS_CORNER_VARS,
        }
    }

    /// The quarter car's slots from the body's heave `mount` and the corner's slots `c`.
    #[inline(always)]
    pub fn quarter_slots(&self, mount: Mount, c: &[f64; CORNER_VERTICAL_LEN]) -> [f64; VERTICAL_LEN] {
        match self {
            Suspension::Traditional(_) => [mount.z, c[0], c[1], mount.vz, c[2], c[3], 0.0, 0.0],
            Suspension::Dvas(_) => [mount.z, c[0], c[1], c[2], mount.vz, c[3], c[4], c[5]],
        }
    }

    /// The body's heave and the corner's slots from the quarter car's slots `y`
    /// ([`Suspension::quarter_slots`] undone).
    #[inline(always)]
    pub fn split_slots(&self, y: &[f64; VERTICAL_LEN]) -> (Mount, [f64; CORNER_VERTICAL_LEN]) {
        match self {
            Suspension::Traditional(_) => (Mount { z: y[0], vz: y[3], f_bar: 0.0 }, [y[1], y[2], y[4], y[5], 0.0, 0.0]),
            Suspension::Dvas(_) => (Mount { z: y[0], vz: y[4], f_bar: 0.0 }, [y[1], y[2], y[3], y[5], y[6], y[7]]),
        }
    }

    /// The height of the corner's body the suspension spring holds (the traditional structure's
    /// m_sa, the DVAS's m_s1) at the corner's slots `c` \[m\]: an anti-roll bar's end.
    #[inline(always)]
    pub fn corner_upper(&self, c: &[f64; CORNER_VERTICAL_LEN]) -> f64 {
        // The first slot in both structures.
        c[0]
    }

    /// z_stator − z_rotor at the corner's slots `c` \[m\].
    #[inline(always)]
    pub fn corner_offset(&self, c: &[f64; CORNER_VERTICAL_LEN]) -> f64 {
        match self {
            Suspension::Traditional(_) => c[0] - c[1],
            Suspension::Dvas(_) => c[1] - c[2],
        }
    }

    /// The corner's slots for a rigid offset `z0` of every body.
    pub fn corner_rigid_offset(&self, z0: f64) -> [f64; CORNER_VERTICAL_LEN] {
        self.split_slots(&self.rigid_offset(z0)).1
    }

    /// The corner's vertical derivative under the body (module docs): its slots' rates into
    /// `dy` from its slots `y`, the `mount`'s motion, the road under the tire, the stator–rotor
    /// force `f_sr` \[N\] (+ on the rotor) and the static tire load `f_z0` \[N\]. Returns the
    /// force of the corner's suspension on the body \[N\] (upward positive) and the ride outputs.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub fn corner_derivative(
        &self,
        y: &[f64; CORNER_VERTICAL_LEN],
        mount: Mount,
        road: RoadInput,
        f_sr: f64,
        load: TireLoad,
        f_z0: f64,
        dy: &mut [f64; CORNER_VERTICAL_LEN],
    ) -> (f64, VerticalOutputs) {
        let (z_b, vz_b) = (mount.z, mount.vz);
        match self {
            Suspension::Traditional(s) => {
                let (c, p) = (&s.car, &s.p);
                let [z_sa, z_wa, vz_sa, vz_wa, _, _] = *y;
                let (f_z, f_t) = tire_forces(load, f_z0, c.k_t, c.c_t, road.z - z_wa, road.vz - vz_wa);
                let f_susp = c.k_s * (z_b - z_sa) + c.c_s * (vz_b - vz_sa) + mount.f_bar;
                let f_bear = p.k_sa * (z_sa - z_wa) + p.c_sa * (vz_sa - vz_wa);
                let a_sa = (f_susp - f_bear - f_sr) / p.m_sa;
                let a_wa = (f_t + f_bear + f_sr) / p.m_wa;
                *dy = [vz_sa, vz_wa, a_sa, a_wa, 0.0, 0.0];
                let out = VerticalOutputs {
                    f_z,
                    rattle: z_b - z_sa,
                    tire_deflection: z_wa - road.z,
                    stator_rotor_offset: z_sa - z_wa,
                    bearing_force: f_bear,
                };
                (-f_susp, out)
            }
            Suspension::Dvas(s) => {
                let (c, p) = (&s.car, &s.p);
                let [z_s1, z_s, z_r, vz_s1, vz_s, vz_r] = *y;
                let (f_z, f_t) = tire_forces(load, f_z0, c.k_t, c.c_t, road.z - z_s1, road.vz - vz_s1);
                let f_susp = c.k_s * (z_b - z_s1) + c.c_s * (vz_b - vz_s1) + mount.f_bar;
                let f_dvas = p.k_d * (z_s - z_s1) + p.c_d * (vz_s - vz_s1);
                let f_bear = p.k_b * (z_r - z_s) + p.c_b * (vz_r - vz_s);
                let a_r = (-f_bear + f_sr) / p.m_r;
                let a_s = (-f_dvas + f_bear - f_sr) / p.m_s;
                let a_s1 = (f_t + f_susp + f_dvas) / p.m_s1;
                *dy = [vz_s1, vz_s, vz_r, a_s1, a_s, a_r];
                let out = VerticalOutputs {
                    f_z,
                    rattle: z_b - z_s1,
                    tire_deflection: z_s1 - road.z,
                    stator_rotor_offset: z_s - z_r,
                    bearing_force: -f_bear,
                };
                (-f_susp, out)
            }
        }
    }

    /// The quarter car's vertical derivative (module docs) in the slots of [`TraditionalState`]
    /// or [`DvasState`]: the corner's ([`Suspension::corner_derivative`]) under its body, whose
    /// acceleration is the corner's force over m_b. `f_sr` is the stator–rotor force \[N\] (+ on
    /// the rotor), `f_z0` the static tire load \[N\]. Writes `dy` and returns the ride outputs
    /// and the sprung-mass acceleration z̈_b \[m/s²\].
    #[inline(always)]
    pub fn derivative(
        &self,
        y: &[f64; VERTICAL_LEN],
        road: RoadInput,
        f_sr: f64,
        load: TireLoad,
        f_z0: f64,
        dy: &mut [f64; VERTICAL_LEN],
    ) -> (VerticalOutputs, f64) {
        let (mount, c) = self.split_slots(y);
        let mut dc = [0.0; CORNER_VERTICAL_LEN];
        let (f_body, out) = self.corner_derivative(&c, mount, road, f_sr, load, f_z0, &mut dc);
        let a_b = f_body / self.car().m_b;
        *dy = self.quarter_slots(Mount { z: mount.vz, vz: a_b, f_bar: 0.0 }, &dc);
        (out, a_b)
    }

    /// The structure linearised with the tire in contact (module docs; exact, since the
    /// equations are linear while the tire is on the ground): mass, damping and stiffness
    /// matrices in body order and the input and output maps.
    pub fn linear_model(&self) -> LinearModel {
        let (m, k) = self.mass_stiffness();
        match self {
            Suspension::Traditional(s) => {
                let (c, p) = (&s.car, &s.p);
                let d = [[c.c_s, -c.c_s, 0.0, 0.0], [-c.c_s, c.c_s + p.c_sa, -p.c_sa, 0.0], [0.0, -p.c_sa, p.c_sa + c.c_t, 0.0], [0.0; 4]];
                LinearModel {
                    dofs: &["z_b", "z_sa", "z_wa"],
                    m,
                    c: d,
                    k,
                    k_t: c.k_t,
                    c_t: c.c_t,
                    tire_body: 2,
                    rattle_body: 1,
                    stator_body: 1,
                    rotor_body: 2,
                }
            }
            Suspension::Dvas(s) => {
                let (c, p) = (&s.car, &s.p);
                let d = [
                    [c.c_s, -c.c_s, 0.0, 0.0],
                    [-c.c_s, c.c_s + c.c_t + p.c_d, -p.c_d, 0.0],
                    [0.0, -p.c_d, p.c_d + p.c_b, -p.c_b],
                    [0.0, 0.0, -p.c_b, p.c_b],
                ];
                LinearModel {
                    dofs: &["z_b", "z_s1", "z_s", "z_r"],
                    m,
                    c: d,
                    k,
                    k_t: c.k_t,
                    c_t: c.c_t,
                    tire_body: 1,
                    rattle_body: 1,
                    stator_body: 2,
                    rotor_body: 3,
                }
            }
        }
    }

    /// Undamped mass (diagonal) and stiffness matrices in body order (tire in contact).
    pub fn mass_stiffness(&self) -> ([f64; 4], [[f64; 4]; 4]) {
        match self {
            Suspension::Traditional(s) => {
                let (c, p) = (&s.car, &s.p);
                let m = [c.m_b, p.m_sa, p.m_wa, 0.0];
                let k = [[c.k_s, -c.k_s, 0.0, 0.0], [-c.k_s, c.k_s + p.k_sa, -p.k_sa, 0.0], [0.0, -p.k_sa, p.k_sa + c.k_t, 0.0], [0.0; 4]];
                (m, k)
            }
            Suspension::Dvas(s) => {
                let (c, p) = (&s.car, &s.p);
                // Body order: b, s1, s, r.
                let m = [c.m_b, p.m_s1, p.m_s, p.m_r];
                let k = [
                    [c.k_s, -c.k_s, 0.0, 0.0],
                    [-c.k_s, c.k_s + c.k_t + p.k_d, -p.k_d, 0.0],
                    [0.0, -p.k_d, p.k_d + p.k_b, -p.k_b],
                    [0.0, 0.0, -p.k_b, p.k_b],
                ];
                (m, k)
            }
        }
    }

    /// Undamped natural frequencies \[Hz\], ascending, from the eigenvalues of M^{-1/2} K M^{-1/2}.
    pub fn natural_frequencies(&self) -> Vec<f64> {
        let n = self.bodies();
        let (m, k) = self.mass_stiffness();
        let mut a = [[0.0; 4]; 4];
        for i in 0..n {
            for j in 0..n {
                a[i][j] = k[i][j] / (m[i] * m[j]).sqrt();
            }
        }
        crate::linalg::symmetric_eigenvalues(a, n).into_iter().map(|l| l.max(0.0).sqrt() / std::f64::consts::TAU).collect()
    }

    /// Mechanical energy stored in the vertical system \[J\]: kinetic energy plus spring potentials
    /// (tire potential consistent with lift-off), from static equilibrium.
    pub fn stored_energy(&self, y: &[f64; VERTICAL_LEN], road_z: f64, load: TireLoad, f_z0: f64) -> f64 {
        match self {
            Suspension::Traditional(s) => {
                let (c, p) = (&s.car, &s.p);
                let x = TraditionalState::from_slots(y);
                0.5 * (c.m_b * x.vz_b * x.vz_b + p.m_sa * x.vz_sa * x.vz_sa + p.m_wa * x.vz_wa * x.vz_wa)
                    + 0.5 * c.k_s * (x.z_b - x.z_sa).powi(2)
                    + 0.5 * p.k_sa * (x.z_sa - x.z_wa).powi(2)
                    + tire_potential(load, f_z0, c.k_t, road_z - x.z_wa)
            }
            Suspension::Dvas(s) => {
                let (c, p) = (&s.car, &s.p);
                let x = DvasState::from_slots(y);
                0.5 * (c.m_b * x.vz_b * x.vz_b + p.m_s1 * x.vz_s1 * x.vz_s1 + p.m_s * x.vz_s * x.vz_s + p.m_r * x.vz_r * x.vz_r)
                    + 0.5 * c.k_s * (x.z_b - x.z_s1).powi(2)
                    + 0.5 * p.k_d * (x.z_s - x.z_s1).powi(2)
                    + 0.5 * p.k_b * (x.z_r - x.z_s).powi(2)
                    + tire_potential(load, f_z0, c.k_t, road_z - x.z_s1)
            }
        }
    }

    /// Power dissipated by the dampers (suspension, absorber, bearing; the tire damper `c_t` is
    /// not included) \[W\], ≥ 0.
    pub fn damper_power(&self, y: &[f64; VERTICAL_LEN]) -> f64 {
        match self {
            Suspension::Traditional(s) => {
                let x = TraditionalState::from_slots(y);
                s.car.c_s * (x.vz_b - x.vz_sa).powi(2) + s.p.c_sa * (x.vz_sa - x.vz_wa).powi(2)
            }
            Suspension::Dvas(s) => {
                let x = DvasState::from_slots(y);
                s.car.c_s * (x.vz_b - x.vz_s1).powi(2) + s.p.c_d * (x.vz_s - x.vz_s1).powi(2) + s.p.c_b * (x.vz_r - x.vz_s).powi(2)
            }
        }
    }
}

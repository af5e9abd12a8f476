//! The body (chassis): its mass, its air drag, the road's slope under it and its own states,
//! the longitudinal motion, the heave of the sprung mass (paper Eq. 1, rows 1 and 3) and, for a
//! body with axles, its pitch. Its corners ([`super::corner`]) hang from it at their mounts; it
//! integrates the forces they return.
//!
//! # Equations
//!
//! ```text
//! M v̇     = Σ_c (F_x,c − F_roll,c) − F_air − M g sin α (+ Σ_c F_ul,c in the `paper` UEMF mode, E16)
//! m_b z̈_b = Σ_c F_s,c                     (F_s,c the force of corner c's suspension on the body)
//! I_y θ̈   = Σ_c [F_s,c x_c + (F_x,c − F_roll,c + F_ul,c − m_u,c (v̇ + g sin α)) d_c + T_w,c]
//! ẋ = v,   F_air = ½ ρ C_d A v |v|
//! ```
//!
//! `M` is the translating mass, the body's and every corner's unsprung masses (`m_b + m_sa +
//! m_wa` for the traditional quarter car, `m_b + m_s1 + m_s + m_r` for the DVAS), `α` the road
//! slope (uphill positive). With the speed held (the lead-in and an idle cruise) `v̇ = 0`.
//!
//! The quarter car's body does not pitch: its one corner hangs at the centre of mass and moves
//! with the heave. A body with axles ([`Pitch`]) pitches about its centre of mass by θ (nose
//! up positive, small angles): corner c's mount, its wheel centre `x_c` ahead of the centre of
//! mass, moves by `z_b + x_c θ`. The pitch moment is that of the free body of the sprung mass:
//! the suspension forces at the mounts, the horizontal force each wheel carrier passes to the
//! body at the wheel centre, `d_c = h − R_c` below the centre of mass (the ground force less
//! what the carrier's own mass `m_u,c` takes to accelerate), and the reaction of the wheel
//! torque `T_w,c` (motor and brake), whose stator and caliper the body holds (a suspension
//! without anti-dive or anti-squat geometry). Load transfer comes from these forces through
//! the suspension and the tyres, not from a formula: at a steady deceleration the axle loads
//! move by `(m_b h + Σ m_u,c R_c) a / L` plus the wheels' spin inertia `Σ J_c ω̇_c / L`. With
//! the speed held (the lead-in, an idle cruise) what holds it acts at the wheel centres and
//! balances the wheels' longitudinal forces and torques: the pitch then feels only the
//! suspension.

use serde::{Deserialize, Serialize};

use super::corner::{CornerForces, WheelVelocity};
use crate::error::Result;
use crate::params::check;
use crate::suspension::{Mount, StateVar};
use crate::units::G;

/// Where a corner hangs from a body that pitches.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MountPoint {
    /// x_c — how far the corner's wheel centre lies ahead of the sprung mass's centre of mass
    /// \[m\] (behind it: negative).
    pub x: f64,
    /// y_c — how far it lies to the left of the centre of mass \[m\] (right: negative; zero for
    /// a body that does not roll).
    pub y: f64,
    /// d_c = h − R_c — the height of the sprung mass's centre of mass above the corner's wheel
    /// centre \[m\].
    pub depth: f64,
    /// m_u,c — the corner's unsprung masses \[kg\].
    pub unsprung: f64,
    /// R_c — the height of its wheel centre above the ground \[m\] (the effective rolling
    /// radius).
    pub radius: f64,
}

/// The pitch of a body with axles (module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct Pitch {
    inertia: f64,
    mounts: Vec<MountPoint>,
    locked: bool,
}

impl Pitch {
    /// A pitch of inertia `inertia` \[kg·m²\] about the sprung mass's centre of mass over
    /// corners hanging at `mounts` (in the corners' order); `locked` holds θ at zero (the body
    /// then only heaves, though its corners keep their places).
    pub fn new(inertia: f64, mounts: Vec<MountPoint>, locked: bool) -> Self {
        Self { inertia, mounts, locked }
    }

    /// I_y — the pitch inertia about the sprung mass's centre of mass \[kg·m²\].
    pub fn inertia(&self) -> f64 {
        self.inertia
    }

    /// The corners' mounts, in the corners' order.
    pub fn mounts(&self) -> &[MountPoint] {
        &self.mounts
    }

    /// Whether θ is held at zero.
    pub fn locked(&self) -> bool {
        self.locked
    }
}

/// An anti-roll bar between two corners of an axle: a torsion spring on the difference of
/// their suspension deflections.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AntiRollBar {
    /// The left corner's index.
    pub left: usize,
    /// The right corner's index.
    pub right: usize,
    /// k_bar = K_φ / t² — its stiffness on the difference of the two deflections \[N/m\], of a
    /// roll stiffness K_φ \[N·m/rad\] over a track t \[m\].
    pub stiffness: f64,
}

/// The lateral, yaw and roll motion of a body on four corners (module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct Plane {
    /// I_z — yaw inertia of the whole vehicle about its centre of mass (sprung and unsprung
    /// masses) \[kg·m²\].
    pub yaw_inertia: f64,
    /// I_x — roll inertia of the sprung mass about its centre of mass \[kg·m²\].
    pub roll_inertia: f64,
    /// Hold the roll at zero.
    pub lock_roll: bool,
    /// The axles' anti-roll bars.
    pub bars: Vec<AntiRollBar>,
}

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
pub const BODY_LEN: usize = 13;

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
    /// θ — pitch of the sprung mass, nose up positive \[rad\] (zero for a body that does not
    /// pitch).
    pub theta: f64,
    /// θ̇ — its rate \[rad/s\].
    pub q: f64,
    /// v_y — lateral velocity of the centre of mass in the body's frame, left positive \[m/s\]
    /// (zero for a body without [`Plane`]).
    pub vy: f64,
    /// ψ — yaw (heading) from the start, counter-clockwise seen from above positive \[rad\].
    pub psi: f64,
    /// r = ψ̇ — yaw rate \[rad/s\].
    pub r: f64,
    /// φ — roll of the sprung mass, left side up positive (the roll of a left turn) \[rad\].
    pub phi: f64,
    /// φ̇ — its rate \[rad/s\].
    pub p: f64,
    /// X — the centre of mass's position along the start's heading \[m\] (x, the distance
    /// travelled along the path, without yaw).
    pub gx: f64,
    /// Y — its position to the left of the start's heading: the lateral deviation \[m\].
    pub gy: f64,
}

impl BodyState {
    /// The state variables, in vector order.
    pub const VARS: [StateVar; BODY_LEN] = [
        StateVar { name: "x", unit: "m", description: "distance travelled since the start of the run", limit: 1e7 },
        StateVar { name: "v", unit: "m/s", description: "vehicle speed", limit: 1e3 },
        StateVar { name: "z_b", unit: "m", description: "sprung-mass displacement from static equilibrium", limit: 1.0 },
        StateVar { name: "vz_b", unit: "m/s", description: "sprung-mass vertical velocity", limit: 1e3 },
        StateVar { name: "pitch", unit: "rad", description: "sprung-mass pitch, nose up positive", limit: 1.0 },
        StateVar { name: "pitch_rate", unit: "rad/s", description: "sprung-mass pitch rate", limit: 1e3 },
        StateVar { name: "v_y", unit: "m/s", description: "lateral velocity in the body frame, left positive", limit: 1e3 },
        StateVar { name: "yaw", unit: "rad", description: "yaw (heading), counter-clockwise positive", limit: 1e6 },
        StateVar { name: "yaw_rate", unit: "rad/s", description: "yaw rate", limit: 1e3 },
        StateVar { name: "roll", unit: "rad", description: "sprung-mass roll, left side up positive", limit: 1.0 },
        StateVar { name: "roll_rate", unit: "rad/s", description: "sprung-mass roll rate", limit: 1e3 },
        StateVar { name: "x_global", unit: "m", description: "position along the start's heading", limit: 1e7 },
        StateVar { name: "y_global", unit: "m", description: "position left of the start's heading (lateral deviation)", limit: 1e7 },
    ];

    /// As a flat vector.
    #[inline(always)]
    pub fn to_array(&self) -> [f64; BODY_LEN] {
        [self.x, self.v, self.z, self.vz, self.theta, self.q, self.vy, self.psi, self.r, self.phi, self.p, self.gx, self.gy]
    }

    /// Whether every state is within its bound in `limits` (false for a NaN).
    #[inline(always)]
    pub fn within(&self, limits: &Self) -> bool {
        (self.x.abs() <= limits.x)
            & (self.v.abs() <= limits.v)
            & (self.z.abs() <= limits.z)
            & (self.vz.abs() <= limits.vz)
            & (self.theta.abs() <= limits.theta)
            & (self.q.abs() <= limits.q)
            & (self.vy.abs() <= limits.vy)
            & (self.psi.abs() <= limits.psi)
            & (self.r.abs() <= limits.r)
            & (self.phi.abs() <= limits.phi)
            & (self.p.abs() <= limits.p)
            & (self.gx.abs() <= limits.gx)
            & (self.gy.abs() <= limits.gy)
    }

    /// From a flat vector.
    #[inline(always)]
    pub fn from_array(a: &[f64; BODY_LEN]) -> Self {
        let [x, v, z, vz, theta, q, vy, psi, r, phi, p, gx, gy] = *a;
        Self { x, v, z, vz, theta, q, vy, psi, r, phi, p, gx, gy }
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
    /// θ̈ — pitch acceleration \[rad/s²\] (zero for a body that does not pitch).
    pub pitch_accel: f64,
    /// a_y — lateral acceleration of the centre of mass, left positive \[m/s²\] (zero for a
    /// body without [`Plane`]).
    pub lateral_accel: f64,
    /// ṙ — yaw acceleration \[rad/s²\].
    pub yaw_accel: f64,
    /// φ̈ — roll acceleration \[rad/s²\].
    pub roll_accel: f64,
}

/// A wheel's steering angle as its sine and cosine, formed once where the angle is held (over a
/// macro step's stages, over a derivative's uses) rather than at every turn between the wheel's
/// frame and the body's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Heading {
    sin: f64,
    cos: f64,
}

impl Heading {
    /// The heading of a wheel that does not steer (δ = 0).
    pub const STRAIGHT: Self = Self { sin: 0.0, cos: 1.0 };

    /// The heading of a wheel steered by `steer` \[rad\] (left positive). A wheel that does not
    /// steer (δ = +0, the rear wheels, the front ones going straight) skips the library's
    /// `sin_cos`, whose values there, 0 and 1, are exact (−0 takes the library's, whose sine is −0).
    #[inline(always)]
    pub fn of(steer: f64) -> Self {
        if steer.to_bits() == 0 {
            return Self::STRAIGHT;
        }
        let (sin, cos) = steer.sin_cos();
        Self { sin, cos }
    }
}

/// The body, ready to run.
#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    m_b: f64,
    mass: f64,
    aero: Aero,
    slope: f64,
    f_grade: f64,
    /// g sin α: what the slope adds to a wheel carrier's acceleration in the pitch moment.
    g_slope: f64,
    pitch: Option<Pitch>,
    plane: Option<Plane>,
    /// (x_G, y_G) — the whole vehicle's centre of mass from the sprung mass's \[m\]: where the
    /// plane's motion is referred (zero without [`Plane`]).
    cg: (f64, f64),
}

impl Body {
    /// A body of sprung mass `m_b` \[kg\] over corners whose unsprung masses are `unsprung`
    /// \[kg\] (in the corners' order, each corner's bodies in its order), with air drag `aero`, on
    /// a road of slope `slope` \[rad\] (uphill positive).
    pub fn new(m_b: f64, unsprung: impl IntoIterator<Item = f64>, aero: Aero, slope: f64) -> Self {
        // Summed in order from m_b: the quarter car's (m_b + m_sa) + m_wa.
        let mass = unsprung.into_iter().fold(m_b, |m, u| m + u);
        Self { m_b, mass, aero, slope, f_grade: mass * G * slope.sin(), g_slope: G * slope.sin(), pitch: None, plane: None, cg: (0.0, 0.0) }
    }

    /// The body pitching as `pitch` says (None: it only heaves, every mount at the centre of
    /// mass).
    pub fn with_pitch(mut self, pitch: Option<Pitch>) -> Self {
        self.pitch = pitch;
        self
    }

    /// Its pitch, if it has axles.
    pub fn pitch(&self) -> Option<&Pitch> {
        self.pitch.as_ref()
    }

    /// The body moving in the plane and rolling as `plane` says (None: it moves straight
    /// ahead). Needs a [`Pitch`], whose mounts carry the corners' places and unsprung masses:
    /// the plane's motion is that of the whole vehicle's centre of mass, which they place.
    ///
    /// # Panics
    /// With a plane on a body without a pitch.
    pub fn with_plane(mut self, plane: Option<Plane>) -> Self {
        if plane.is_some() {
            let p = self.pitch.as_ref().expect("a body in the plane has its axles (with_pitch first)");
            let (sx, sy) = p.mounts.iter().fold((0.0, 0.0), |(x, y), m| (x + m.unsprung * m.x, y + m.unsprung * m.y));
            self.cg = (sx / self.mass, sy / self.mass);
        }
        self.plane = plane;
        self
    }

    /// (x_G, y_G) — the whole vehicle's centre of mass ahead of and to the left of the sprung
    /// mass's \[m\] (zero for a body without [`Plane`]).
    pub fn centre_of_mass(&self) -> (f64, f64) {
        self.cg
    }

    /// Its lateral, yaw and roll motion, if it has four corners.
    pub fn plane(&self) -> Option<&Plane> {
        self.plane.as_ref()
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

    /// The motion of corner `c`'s mount at state `s`: the heave, and the pitch's at the mount
    /// for a body with axles.
    #[inline(always)]
    pub fn mount(&self, s: &BodyState, c: usize) -> Mount {
        match &self.pitch {
            None => Mount { z: s.z, vz: s.vz, f_bar: 0.0 },
            Some(p) => {
                let m = &p.mounts[c];
                match self.plane {
                    None => Mount { z: s.z + m.x * s.theta, vz: s.vz + m.x * s.q, f_bar: 0.0 },
                    Some(_) => Mount { z: s.z + m.x * s.theta + m.y * s.phi, vz: s.vz + m.x * s.q + m.y * s.p, f_bar: 0.0 },
                }
            }
        }
    }

    /// Adds each anti-roll bar's force to the `mounts` of its corners, whose suspension springs
    /// hold bodies at the heights `upper` \[m\] (in the corners' order; a body without
    /// [`Plane`] has no bars).
    #[inline(always)]
    pub fn add_bars(&self, mounts: &mut [Mount], upper: &[f64]) {
        if let Some(plane) = &self.plane {
            for bar in &plane.bars {
                let (l, r) = (bar.left, bar.right);
                let f = bar.stiffness * ((mounts[l].z - upper[l]) - (mounts[r].z - upper[r]));
                mounts[l].f_bar += f;
                mounts[r].f_bar -= f;
            }
        }
    }

    /// The velocity of corner `c`'s wheel centre at state `s` in the frame of a wheel steered
    /// by `steer` \[rad\] (left positive), from the speed, lateral velocity and yaw rate of the
    /// vehicle's centre of mass.
    /// The wheel centre's own motion from the pitch and the roll rates is left out (docs/MODEL.md
    /// §16).
    #[inline(always)]
    pub fn wheel_velocity(&self, s: &BodyState, c: usize, steer: f64) -> WheelVelocity {
        self.wheel_velocity_in(s, c, Heading::of(steer))
    }

    /// [`Body::wheel_velocity`] of a wheel whose steering angle's sine and cosine are formed.
    #[inline(always)]
    pub fn wheel_velocity_in(&self, s: &BodyState, c: usize, heading: Heading) -> WheelVelocity {
        let (v_x, v_y) = self.in_wheel_frame(c, heading, (s.v, s.vy, s.r));
        WheelVelocity { v_x, v_y }
    }

    /// The rates of [`Body::wheel_velocity`]'s components at the body's rates `ds`, the
    /// steering angle `heading` held: (u̇, ẇ) \[m/s²\].
    #[inline(always)]
    pub fn wheel_acceleration(&self, ds: &BodyState, c: usize, heading: Heading) -> (f64, f64) {
        self.in_wheel_frame(c, heading, (ds.v, ds.vy, ds.r))
    }

    /// The motion `(u, v, r)` of the vehicle's centre of mass (its speeds along and across the
    /// body and its yaw rate, or their rates) at corner `c`'s wheel centre, in the frame of the
    /// wheel steered to `heading`.
    #[inline(always)]
    fn in_wheel_frame(&self, c: usize, heading: Heading, (u, v, r): (f64, f64, f64)) -> (f64, f64) {
        let (x, y) = match &self.pitch {
            Some(p) => (p.mounts[c].x - self.cg.0, p.mounts[c].y - self.cg.1),
            None => (-self.cg.0, -self.cg.1),
        };
        let (a, b) = (u - r * y, v + r * x);
        let Heading { sin, cos } = heading;
        (a * cos + b * sin, b * cos - a * sin)
    }

    /// Turns a corner's forces `f` from the frame of its wheel, steered to `heading`, into the
    /// body's.
    #[inline(always)]
    pub fn to_body_frame(f: &mut CornerForces, heading: Heading) {
        let Heading { sin, cos } = heading;
        let (x, y) = (f.f_x, f.f_y);
        f.f_x = x * cos - y * sin;
        f.f_y = x * sin + y * cos;
    }

    /// The pitch moment of corner `m`'s forces `f` (in the body's frame) beyond its
    /// suspension's, at the longitudinal acceleration `a` \[m/s²\] with the slope's `g sin α`:
    /// the horizontal force the wheel carrier passes at the wheel centre, `d_c` below the centre
    /// of mass, less what the carrier's own mass takes, and the wheel torque's reaction, as
    /// (that force's moment, the torque) \[N·m\] (module docs).
    #[inline(always)]
    pub(crate) fn wheel_pitch(f: &CornerForces, m: &MountPoint, a: f64) -> (f64, f64) {
        ((f.f_x + f.f_ul - m.unsprung * a) * m.depth, f.t_w)
    }

    /// The roll moment of corner `m`'s forces `f` beyond its suspension's, at the lateral
    /// acceleration `a_y` \[m/s²\]: the lateral force at the wheel centre less what the carrier's
    /// mass takes, and the lateral force's moment at the ground about the wheel centre, as (the
    /// first, the second) \[N·m\].
    #[inline(always)]
    pub(crate) fn wheel_roll(f: &CornerForces, m: &MountPoint, a_y: f64) -> (f64, f64) {
        ((f.f_y - m.unsprung * a_y) * m.depth, f.f_y * m.radius)
    }

    /// g sin α — what the slope adds to the longitudinal acceleration a wheel carrier's mass
    /// takes \[m/s²\].
    pub(crate) fn slope_accel(&self) -> f64 {
        self.g_slope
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
        let pitch_accel = match &self.pitch {
            Some(p) if !p.locked => {
                let mut moment = 0.0;
                if hold_speed {
                    // What holds the speed (and the wheels' spin) acts at the wheel centres and
                    // balances their longitudinal forces and torques: only the suspension pitches.
                    for (f, m) in forces.iter().zip(&p.mounts) {
                        moment += f.f_z * m.x;
                    }
                } else {
                    // What each wheel carrier's own mass takes to move with the body, in the
                    // accelerating frame on the slope.
                    let a = accel + self.g_slope;
                    for (f, m) in forces.iter().zip(&p.mounts) {
                        let (depth, torque) = Self::wheel_pitch(f, m, a);
                        moment += f.f_z * m.x + depth + torque;
                    }
                }
                moment / p.inertia
            }
            _ => 0.0,
        };
        let Some(plane) = &self.plane else {
            *ds = BodyState { x: s.v, v: accel, z: s.vz, vz: sprung_accel, theta: s.q, q: pitch_accel, gx: s.v, ..BodyState::default() };
            return BodyOutputs { f_air, accel, sprung_accel, pitch_accel, ..BodyOutputs::default() };
        };
        // The plane: the lateral force, the yaw moment of every force at its wheel and the roll
        // moment of the suspension and the lateral forces (module docs).
        let mounts = self.pitch.as_ref().map_or(&[][..], |p| &p.mounts[..]);
        let (mut f_y, mut yaw_moment) = (0.0, 0.0);
        for (f, m) in forces.iter().zip(mounts) {
            f_y += f.f_y;
            // With the speed held, what holds it acts at each wheel and balances its
            // longitudinal force.
            let f_long = if hold_speed { 0.0 } else { f.f_x + f.f_ul };
            yaw_moment += (m.x - self.cg.0) * f.f_y - (m.y - self.cg.1) * f_long;
        }
        let lateral_accel = f_y / self.mass;
        let roll_accel = if plane.lock_roll {
            0.0
        } else {
            let mut moment = 0.0;
            for (f, m) in forces.iter().zip(mounts) {
                // The carrier, which only slides vertically on the body, also passes the moment
                // of the lateral force at the ground about the wheel centre, F_y R_c.
                let (depth, contact) = Self::wheel_roll(f, m, lateral_accel);
                moment += f.f_z * m.y + depth + contact;
            }
            moment / plane.roll_inertia
        };
        let yaw_accel = yaw_moment / plane.yaw_inertia;
        let (sin_psi, cos_psi) = s.psi.sin_cos();
        *ds = BodyState {
            x: s.v,
            v: if hold_speed { 0.0 } else { accel + s.vy * s.r },
            z: s.vz,
            vz: sprung_accel,
            theta: s.q,
            q: pitch_accel,
            vy: lateral_accel - s.v * s.r,
            psi: s.r,
            r: yaw_accel,
            phi: s.p,
            p: roll_accel,
            gx: s.v * cos_psi - s.vy * sin_psi,
            gy: s.v * sin_psi + s.vy * cos_psi,
        };
        BodyOutputs { f_air, accel, sprung_accel, pitch_accel, lateral_accel, yaw_accel, roll_accel }
    }
}

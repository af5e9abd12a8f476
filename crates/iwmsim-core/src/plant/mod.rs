//! The plant: a body ([`body`]) and `N` corners ([`corner`]) hanging from it at their mounts.
//! Each corner takes the motion of its mount and returns the forces it puts on the body; the
//! body integrates them. The derivative `f(t, x, u) → ẋ` writes the rates of every state into a
//! caller's buffer, with the outputs (forces, slip, ride quantities) from the same evaluation.
//!
//! The quarter car of the paper is one corner under a body that heaves ([`Plant<1>`]): its body
//! carries the sprung mass, the air drag and the slope; its corner the wheel, the tire, the
//! road, the suspension below the body, the brake and the in-wheel machine.

pub mod body;
pub mod corner;
pub mod energy;
pub mod linear;
pub mod transient;

pub use body::{Aero, AntiRollBar, BODY_LEN, Body, BodyOutputs, BodyState, Heading, MountPoint, Pitch, Plane};
pub use corner::{CORNER_LEN, Corner, CornerForces, CornerOutputs, CornerState, Inputs, TireParams, Wheel, WheelVelocity};
pub use energy::{PowerFlows, StoredEnergy};
pub use linear::{LinearCorner, VehicleLinearModel};

use crate::control::Measurements;
use crate::error::{Error, Result};
use crate::suspension::{CORNER_VERTICAL_LEN, Mount};

/// The corners' names of a plant of `n` corners, in the corners' order: none for the quarter
/// car's one corner, `front` and `rear` for a half car's, `front left` … `rear right` for a
/// full vehicle's (their channels' suffixes are
/// [`crate::corner_suffixes`]).
pub fn corner_names(n: usize) -> &'static [&'static str] {
    match n {
        2 => &["front", "rear"],
        4 => &["front left", "front right", "rear left", "rear right"],
        _ => &[""],
    }
}

/// Corner `c`'s name in a message, with its space, of a plant of `n` corners: none for the
/// quarter car's one corner, `front ` or `rear ` for a half car's ([`corner_names`]).
pub fn corner_name(n: usize, c: usize) -> &'static str {
    match (n, c) {
        (2, 0) => "front ",
        (2, 1) => "rear ",
        (4, 0) => "front left ",
        (4, 1) => "front right ",
        (4, 2) => "rear left ",
        (4, 3) => "rear right ",
        _ => "",
    }
}

/// `name` + `suffix` as a name that lives as long as the program: a vehicle's corner channels
/// and a vehicle's linear coordinates are a small, fixed set of names, each made once.
pub(crate) fn intern(name: &'static str, suffix: &str) -> &'static str {
    use std::collections::BTreeMap;
    use std::sync::{Mutex, OnceLock};
    if suffix.is_empty() {
        return name;
    }
    static NAMES: OnceLock<Mutex<BTreeMap<String, &'static str>>> = OnceLock::new();
    let full = format!("{name}{suffix}");
    let mut names = NAMES.get_or_init(Default::default).lock().unwrap_or_else(|e| e.into_inner());
    names.entry(full.clone()).or_insert_with(|| Box::leak(full.into_boxed_str()))
}

/// The state of a plant of `N` corners.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlantState<const N: usize> {
    /// The body's.
    pub body: BodyState,
    /// Each corner's.
    pub corners: [CornerState; N],
}

impl<const N: usize> Default for PlantState<N> {
    fn default() -> Self {
        Self { body: BodyState::default(), corners: [CornerState::default(); N] }
    }
}

/// Everything a plant's derivative computes besides its rates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlantOutputs<const N: usize> {
    /// The body's.
    pub body: BodyOutputs,
    /// Each corner's.
    pub corners: [CornerOutputs; N],
}

impl<const N: usize> Default for PlantOutputs<N> {
    fn default() -> Self {
        Self { body: BodyOutputs::default(), corners: [CornerOutputs::default(); N] }
    }
}

/// A body and `N` corners, ready to run.
#[derive(Debug, Clone)]
pub struct Plant<const N: usize> {
    pub(crate) body: Body,
    pub(crate) corners: [Corner; N],
}

impl<const N: usize> Plant<N> {
    /// Composes the plant.
    pub fn new(body: Body, corners: [Corner; N]) -> Self {
        Self { body, corners }
    }

    /// The body.
    pub fn body(&self) -> &Body {
        &self.body
    }

    /// The corners.
    pub fn corners(&self) -> &[Corner; N] {
        &self.corners
    }

    /// The state at the start of a run at speed `v0` \[m/s\]: free-rolling wheels, every body in
    /// static equilibrium over the road at x = 0. A body that only heaves sits on its first
    /// corner's road height; a body that pitches (and rolls) on the line (plane) through its
    /// corners' road heights (exact for two axles; least squares beyond).
    pub fn initial_state(&mut self, v0: f64) -> PlantState<N> {
        self.ensure_roads(0.0);
        let heights: [f64; N] = std::array::from_fn(|c| self.corners[c].road.sample(self.corners[c].road_position(0.0)).0);
        let (z, theta, phi) = match self.body.pitch() {
            Some(p) if !p.locked() => {
                let rolls = self.body.plane().is_some_and(|q| !q.lock_roll);
                let (xs, ys): (Vec<f64>, Vec<f64>) = p.mounts().iter().map(|m| (m.x, if rolls { m.y } else { 0.0 })).unzip();
                fit_plane(&xs, &ys, &heights)
            }
            _ => (heights[0], 0.0, 0.0),
        };
        let body = BodyState { v: v0, z, theta, phi, ..BodyState::default() };
        PlantState { body, corners: std::array::from_fn(|c| self.corners[c].initial_state(v0, self.body.mount(&body, c).z)) }
    }

    /// Generates every corner's road up to where it is when the body has travelled `x` \[m\]
    /// (see [`crate::road::Road::ensure`]).
    pub fn ensure_roads(&mut self, x: f64) {
        for c in &mut self.corners {
            let at = c.road_position(x);
            c.road.ensure(at);
        }
    }

    /// Measurements available to corner `c`'s controllers at state `s` and time `t`, its wheel
    /// steered by `steer` \[rad\].
    #[inline]
    pub fn measure(&self, c: usize, t: f64, s: &PlantState<N>, steer: f64) -> Measurements {
        let corner = &self.corners[c];
        let cs = &s.corners[c];
        // A vehicle's wheel measures its slip from its own speed along its heading, as its
        // tyre sees it.
        let v_wheel = match self.body.plane() {
            Some(_) => self.body.wheel_velocity(&s.body, c, steer).v_x,
            None => s.body.v,
        };
        Measurements { t, v: s.body.v, omega: cs.omega, slip: corner.slip(v_wheel, cs.omega) }
    }

    /// The derivative: writes `ds` and returns the outputs, with each corner's held inputs `u`.
    /// Allocation-free and infallible; always inlined, so that where the outputs are unused (the
    /// inner RK4 stages) the compiler drops their computation.
    #[inline(always)]
    pub fn derivative(&self, s: &PlantState<N>, u: &[Inputs; N], ds: &mut PlantState<N>) -> PlantOutputs<N> {
        // Loops rather than closures: the compiler may leave a closure out of line in the hot
        // loop's AVX2 build (docs/ARCHITECTURE.md).
        let mut forces = [CornerForces::default(); N];
        let mut out = PlantOutputs::default();
        let mounts = self.mounts(s);
        let plane = self.body.plane().is_some();
        for c in 0..N {
            let corner = &self.corners[c];
            // A vehicle's wheel: its steering angle's sine and cosine once for both turns.
            let heading = if plane { Some(Heading::of(u[c].steer)) } else { None };
            let lateral = heading.map(|h| self.body.wheel_velocity_in(&s.body, c, h));
            (forces[c], out.corners[c]) =
                corner.derivative(&s.corners[c], mounts[c], corner.road_position(s.body.x), s.body.v, lateral, &u[c], &mut ds.corners[c]);
            if let Some(h) = heading {
                Body::to_body_frame(&mut forces[c], h);
            }
        }
        out.body = self.body.rates(&s.body, &forces, u[0].hold_speed, &mut ds.body);
        out
    }

    /// Every corner's mount at state `s`, with the anti-roll bars' forces.
    #[inline(always)]
    pub(crate) fn mounts(&self, s: &PlantState<N>) -> [Mount; N] {
        let mut vertical = [&s.corners[0].vertical; N];
        for (v, cs) in vertical.iter_mut().zip(&s.corners) {
            *v = &cs.vertical;
        }
        self.mounts_at(&s.body, &vertical)
    }

    /// Every corner's mount at the body's state `body` over the corners' vertical slots
    /// `vertical`, with the anti-roll bars' forces (the bars read the deflections only on a body
    /// that has them).
    #[inline(always)]
    pub(crate) fn mounts_at(&self, body: &BodyState, vertical: &[&[f64; CORNER_VERTICAL_LEN]; N]) -> [Mount; N] {
        let mut mounts = [Mount::default(); N];
        for (c, m) in mounts.iter_mut().enumerate() {
            *m = self.body.mount(body, c);
        }
        if self.body.plane().is_some() {
            let mut upper = [0.0; N];
            for (c, z) in upper.iter_mut().enumerate() {
                *z = self.corners[c].suspension.corner_upper(vertical[c]);
            }
            self.body.add_bars(&mut mounts, &upper);
        }
        mounts
    }

    /// [`Plant::derivative`] with each corner's machine outputs given in `motors` (the multirate
    /// integrator's first nodes, full or lean: only their torque and UEMF enter the mechanics).
    /// The mechanics' rates and outputs are [`Plant::derivative`]'s to the bit; the machines'
    /// powers, voltages and stored energy are those `motors` carry, and the machines' slot rates
    /// are left at zero (the fast group forms its own).
    #[inline(always)]
    pub(crate) fn derivative_with(
        &self,
        s: &PlantState<N>,
        u: &[Inputs; N],
        motors: &[crate::motor::MotorOutputs; N],
        ds: &mut PlantState<N>,
    ) -> PlantOutputs<N> {
        let mut forces = [CornerForces::default(); N];
        let mut out = PlantOutputs::default();
        let mounts = self.mounts(s);
        let plane = self.body.plane().is_some();
        for c in 0..N {
            let d = &mut ds.corners[c];
            d.machine = [0.0; crate::motor::MACHINE_SLOTS];
            let corner = &self.corners[c];
            // A vehicle's wheel: its steering angle's sine and cosine once for both turns.
            let heading = if plane { Some(Heading::of(u[c].steer)) } else { None };
            let lateral = heading.map(|h| self.body.wheel_velocity_in(&s.body, c, h));
            (forces[c], out.corners[c]) =
                corner.derivative_rest(&s.corners[c], mounts[c], corner.road_position(s.body.x), s.body.v, lateral, &u[c], motors[c], d);
            if let Some(h) = heading {
                Body::to_body_frame(&mut forces[c], h);
            }
        }
        out.body = self.body.rates(&s.body, &forces, u[0].hold_speed, &mut ds.body);
        out
    }

    /// F_roll + F_air + M g sin α at speed `v` \[m/s\] and the static loads \[N\]: the road load a
    /// drive holds at that speed (a Magic Formula tyre's rolling resistance taken at F_x = 0).
    pub fn road_load(&self, v: f64) -> f64 {
        // Summed from the first corner's (one corner's is its own, to the bit).
        let mut rolling = self.corners.iter().map(|c| c.rolling_resistance(v, c.static_load(), 0.0));
        let first = rolling.next().expect("a plant has at least one corner");
        let rolling = rolling.fold(first, |a, b| a + b);
        rolling + self.body.air_drag(v) + self.body.grade_force()
    }

    /// The bound of every state, past which it counts as diverged: the body's and each
    /// corner's in vector order.
    pub fn state_limits(&self) -> StateLimits<N> {
        StateLimits {
            body: BodyState::from_array(&BodyState::VARS.map(|v| v.limit)),
            corners: std::array::from_fn(|c| CornerState::from_array(&self.corners[c].state_limits())),
        }
    }

    /// The checks after a step that ended at `t` \[s\] in state `next`: every corner's air gap
    /// first (a closing gap is the physical cause of any blow-up that follows), then every state
    /// for divergence against `limits`.
    #[inline]
    pub fn check_step(&self, t: f64, next: &PlantState<N>, limits: &StateLimits<N>) -> Result<()> {
        for (c, (corner, cs)) in self.corners.iter().zip(&next.corners).enumerate() {
            if let Some(((ex, ey), air_gap)) = corner.air_gap_at(corner.stator_rotor_offset(cs)) {
                for (axis, e) in [("y", ey), ("x", ex)] {
                    if e.abs() >= air_gap {
                        return Err(Error::AirGapClosed { corner: corner_name(N, c), t, axis, eccentricity: e, air_gap });
                    }
                }
            }
        }
        // Branch-free check on the states in place (NaN fails `<=`); the offending state is
        // looked up only on failure.
        let mut ok = next.body.within(&limits.body);
        for (cs, l) in next.corners.iter().zip(&limits.corners) {
            ok &= cs.within(l);
        }
        if ok {
            return Ok(());
        }
        let bad = |x: f64, l: f64| x.is_nan() || x.abs() > l;
        let (body, bounds) = (next.body.to_array(), limits.body.to_array());
        if let Some(i) = (0..BODY_LEN).find(|&i| bad(body[i], bounds[i])) {
            return Err(Error::Diverged { t, state: BodyState::VARS[i].name, value: body[i], limit: bounds[i] });
        }
        for (c, (cs, l)) in next.corners.iter().zip(&limits.corners).enumerate() {
            let (x, l) = (cs.to_array(), l.to_array());
            if let Some(i) = (0..CORNER_LEN).find(|&i| bad(x[i], l[i])) {
                return Err(Error::Diverged { t, state: self.corners[c].state_name(i), value: x[i], limit: l[i] });
            }
        }
        Ok(())
    }
}

/// (z, θ, φ) of the plane `z + x θ + y φ` through the heights `q` at the points (`xs`, `ys`)
/// by least squares (a line where every y is zero, a level where every x is too).
fn fit_plane(xs: &[f64], ys: &[f64], q: &[f64]) -> (f64, f64, f64) {
    let n = xs.len() as f64;
    let mean = |v: &[f64]| v.iter().sum::<f64>() / n;
    let (xm, ym, qm) = (mean(xs), mean(ys), mean(q));
    let dot = |a: &[f64], am: f64, b: &[f64], bm: f64| a.iter().zip(b).map(|(a, b)| (a - am) * (b - bm)).sum::<f64>();
    let (sxx, syy, sxy) = (dot(xs, xm, xs, xm), dot(ys, ym, ys, ym), dot(xs, xm, ys, ym));
    let (sxq, syq) = (dot(xs, xm, q, qm), dot(ys, ym, q, qm));
    let det = sxx * syy - sxy * sxy;
    let (theta, phi) = if syy == 0.0 {
        (if sxx > 0.0 { sxq / sxx } else { 0.0 }, 0.0)
    } else if det > 0.0 {
        ((sxq * syy - syq * sxy) / det, (syq * sxx - sxq * sxy) / det)
    } else {
        (0.0, 0.0)
    };
    (qm - theta * xm - phi * ym, theta, phi)
}

/// The divergence bounds of a plant's states ([`Plant::state_limits`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StateLimits<const N: usize> {
    body: BodyState,
    corners: [CornerState; N],
}

//! The multirate integrator (docs/MODEL.md §8), the default one: one macro step of a plant of
//! `N` corners ([`crate::sim::Run`]'s `macro_step`).
//!
//! The plant's states split in two groups by their time scale:
//!
//! - the **fast group**, per corner: the machine's slots (the SRM's phase currents), the wheel
//!   speed ω and angle θ, the hydraulic torque, the energy integrals and the tyre's relaxed slip
//!   κ' (with transient slip on, [`transient`]). The currents switch with the chopper at
//!   100 kHz and the wheel's slip dynamics become stiff near lock and at low speed. They advance at the fine step `dt`, the chopper sampling on its own period as in
//!   the reference: the SRM's currents by one motor evaluation per sub-step corrected onto the
//!   flux ([`crate::motor::srm::fast`]), the map machine's torque by its lag's exact solution,
//!   the wheel by the linearly implicit trapezoid rule ([`crate::plant::Corner::advance_wheel`]);
//!   each machine's part is its [`fast::FastMachine`];
//! - the **slow group**: the body's states (the distance x, the speed v and the heave) and
//!   every corner's vertical structure. They advance by RK4 at the macro step `H = K·dt`.
//!
//! Over one macro step the fast group sees the slow quantities it needs, the speed and the tire
//! load, extrapolated: `v(τ) = v_n + v̇_n τ`, and F_z by the parabola through its values at the
//! last three macro steps' starts ([`parts::SlowTrend::load`]). The corners' fast groups depend
//! on each other only through these, so they run one after the other.
//! The motor and the chopper see the rotor angle extrapolated from the macro step's start,
//! `θ(τ) = θ_n + ω_n τ + ½ ω̇_n τ²`, while θ itself advances with the wheel: so a sub-step's
//! motor evaluation does not wait for the previous sub-step's wheel, and the angle state stays
//! the integral of ω. (The two differ by what ω̇ changes within the step: at most 5.9·10⁻⁷ rad
//! at the end of a 100 µs macro step in the 80 km/h stop, a few millionths of a stroke.)
//! The slow group sees the fast quantities it needs, the friction coefficient μ and the UEMF
//! pull factors g_k of each corner, as a mean plus a slope over the macro step, `q(τ) = q̄ + q′ (τ − H/2)`,
//! fitted to the fast sub-steps by their own (trapezoid) quadrature: the impulse and the first
//! moment of each force are those of the fast trajectory. The UEMF itself is formed at each slow
//! stage from the fitted g_k and that stage's eccentricity, so the UEMF's negative stiffness acts
//! on the slow states exactly.
//!
//! The slow states between the macro steps come from RK4's third-order dense output, which gives
//! the eccentricity at every fine sub-step for the UEMF metrics and the air-gap event, and the
//! speed for the instant of the stop.

pub(crate) mod fast;
pub(crate) mod parts;
pub(crate) mod transient;

pub(crate) use fast::{SubStep, add_sub_step};
pub(crate) use parts::dense_weights;

use fast::{FastBuffers, FastMachine, FastStart, Kind, MapKind, NoKind, SrmKind, angle_at, fast_group};
use parts::{FAST_LEN, FastFit, Slow, SlowTrend, join};

use super::run::{End, Run};
use super::{Recorder, Sample, StopReason, Window};
use crate::error::{Error, Result};
use crate::motor::srm::MAX_PHASES;
use crate::motor::{Machine, MotorOutputs};
use crate::plant::{Body, BodyState, CornerForces, Heading, Inputs, Plant, PlantState};
use crate::suspension::{CORNER_VERTICAL_LEN, RoadInput};

impl<const N: usize> Plant<N> {
    /// The slow group's rates at `c = τ − H/2` into the macro step with each corner's fitted
    /// fast quantities `fits`, the held inputs `u` and their steering angles as `headings`
    /// (formed once per macro step): writes `dy`. The same model as
    /// [`Plant::derivative`]: for each corner the road, the machine's UEMF ([`Machine::uemf`]) at
    /// this stage's eccentricity, the vertical structure (with the anti-roll bars) and the tire
    /// forces F_x = −μ F_z (and F_y = −μ_y F_z in the plane); the body from the corners' forces.
    #[inline(always)]
    pub(crate) fn slow_rates(&self, c: f64, y: &Slow<N>, fits: &[FastFit; N], u: &[Inputs; N], headings: &[Heading; N], dy: &mut Slow<N>) {
        let body = BodyState::from_array(&y.body);
        let (x, v) = (body.x, body.v);
        let plane = self.body.plane().is_some();
        let mut vertical = [&y.corners[0]; N];
        for (v, slots) in vertical.iter_mut().zip(&y.corners) {
            *v = slots;
        }
        let mounts = self.mounts_at(&body, &vertical);
        let mut forces = [CornerForces::default(); N];
        for (k, corner) in self.corners.iter().enumerate() {
            let (fit, vertical, mount) = (&fits[k], &y.corners[k], mounts[k]);
            let (q, dq_dx) = corner.road.sample(corner.road_position(x));
            let road = RoadInput { z: q, vz: dq_dx * v };
            let (f_uv, f_ul) = match &corner.machine {
                Some(m) => {
                    let g = fit.pull.map(|p| p.at(c));
                    m.uemf(&g, corner.suspension.corner_offset(vertical))
                }
                None => (0.0, 0.0),
            };
            let mut dvert = [0.0; CORNER_VERTICAL_LEN];
            let (f_body, vert) =
                corner.suspension.corner_derivative(vertical, mount, road, f_uv, corner.tire.load, corner.static_load(), &mut dvert);
            let f_x = -fit.mu.at(c) * vert.f_z;
            let t_w = fit.wheel_torque.at(c);
            forces[k] = if plane {
                // A vehicle's corner: its wheel's own speed along its heading fades the rolling
                // resistance in; its forces turn from the wheel's frame into the body's.
                let v_wheel = self.body.wheel_velocity_in(&body, k, headings[k]).v_x;
                let f_roll = corner.rolling_resistance(v_wheel, vert.f_z, f_x);
                let f_y = -fit.mu_y.at(c) * vert.f_z;
                let mut f = CornerForces { f_z: f_body, f_x: f_x - f_roll, f_ul: corner.uemf_on_vehicle(f_ul), t_w, f_y };
                Body::to_body_frame(&mut f, headings[k]);
                f
            } else {
                let f_roll = corner.rolling_resistance(v, vert.f_z, f_x);
                CornerForces { f_z: f_body, f_x: f_x - f_roll, f_ul: corner.uemf_on_vehicle(f_ul), t_w, f_y: 0.0 }
            };
            dy.corners[k] = dvert;
        }
        let mut db = BodyState::default();
        self.body.rates(&body, &forces, u[0].hold_speed, &mut db);
        dy.body = db.to_array();
    }
}

/// The machines of a plant, as the macro step is compiled for them: every corner's is the same
/// kind (and an SRM's the same phase count).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Machines {
    None,
    Map,
    Srm(usize),
}

impl<const N: usize> Run<N> {
    /// The kind the macro step is compiled for (module docs of [`fast`]).
    fn machines(&self) -> Machines {
        let of = |m: Option<&Machine>| match m {
            None => Machines::None,
            Some(Machine::Map(_)) => Machines::Map,
            Some(Machine::Srm(s)) => Machines::Srm(s.topology.phases),
        };
        let first = of(self.plant.corners[0].machine());
        debug_assert!(self.plant.corners.iter().all(|c| of(c.machine()) == first), "one kind of machine in every corner");
        first
    }

    /// One macro step of the multirate integrator (module docs), compiled for the plant's
    /// machines: [`Run::step_macro`] as a function of its own in the build `WIDE` names (the
    /// AVX2 one or the baseline), not inlined into the rest of the step, so the compiler
    /// optimises the hot loop apart from the reference and lead-in paths, the other machines and
    /// the stepping's bookkeeping (a smaller function, fewer spills; docs/PERFORMANCE.md).
    #[inline(always)]
    pub(super) fn macro_step<const WIDE: bool>(&mut self, rec: &mut dyn Recorder) -> Result<()> {
        match self.machines() {
            Machines::Srm(3) => self.macro_step_of::<SrmKind<3>, WIDE>(rec),
            Machines::Srm(4) => self.macro_step_of::<SrmKind<4>, WIDE>(rec),
            Machines::Srm(5) => self.macro_step_of::<SrmKind<5>, WIDE>(rec),
            Machines::Srm(_) => self.macro_step_of::<SrmKind<MAX_PHASES>, WIDE>(rec),
            Machines::Map => self.macro_step_of::<MapKind, WIDE>(rec),
            Machines::None => self.macro_step_of::<NoKind, WIDE>(rec),
        }
    }

    #[allow(unsafe_code)]
    #[inline(always)]
    fn macro_step_of<K: Kind, const WIDE: bool>(&mut self, rec: &mut dyn Recorder) -> Result<()> {
        #[cfg(target_arch = "x86_64")]
        if WIDE {
            // SAFETY: `WIDE` is true only in `step_wide`, which runs only when the processor has
            // AVX2 and FMA (detected at run time), the features `step_macro_wide` is compiled for.
            return unsafe { self.step_macro_wide::<K>(rec) };
        }
        self.step_macro_baseline::<K>(rec)
    }

    /// [`Run::step_macro`] compiled with AVX2 and FMA.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    #[inline(never)]
    fn step_macro_wide<K: Kind>(&mut self, rec: &mut dyn Recorder) -> Result<()> {
        self.step_macro::<K, true>(rec)
    }

    /// [`Run::step_macro`] in the baseline build.
    #[inline(never)]
    fn step_macro_baseline<K: Kind>(&mut self, rec: &mut dyn Recorder) -> Result<()> {
        self.step_macro::<K, false>(rec)
    }

    /// One macro step of the multirate integrator (module docs): the controllers at its start as
    /// in [`Run::step`], every corner's fast group over K fine sub-steps (the chopper sampling
    /// inside them on its own period), the slow group over the macro step, then the air gaps at
    /// every sub-step, the checks and the stop rules resolved to the sub-step, as the reference
    /// resolves them to its step.
    #[allow(clippy::needless_range_loop)] // the loops index several per-corner arrays at once
    #[inline(always)]
    fn step_macro<K: Kind, const WIDE: bool>(&mut self, rec: &mut dyn Recorder) -> Result<()> {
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
            self.x_onset = s.body.x;
            self.e_onset = s;
        }
        let driving = self.driving();
        let hold = !(braking || driving);
        for u in &mut self.u {
            u.hold_speed = hold;
        }
        if let Some(delta) = self.steering(true, t, &s.body) {
            // The front wheels (the first two corners) steer.
            for u in self.u.iter_mut().take(2) {
                u.steer = delta;
            }
        }
        let plane = self.plant.body.plane().is_some();
        // The wheels' steering angles, held over the macro step, as sines and cosines once.
        let headings: [Heading; N] = std::array::from_fn(|c| if plane { Heading::of(self.u[c].steer) } else { Heading::STRAIGHT });
        self.plant.ensure_roads(s.body.x + 4.0 * h * s.body.v.abs() + 1.0);
        self.sample_controllers(w, t, &s, braking, driving);
        for (corner, (cs, u)) in self.plant.corners.iter().zip(s.corners.iter_mut().zip(&self.u)) {
            corner.apply_ideal_actuator(cs, u);
        }
        if w.is_multiple_of(plan.output_every) && rec.records() {
            // A recorded sample has the machines' full outputs (the SRM's powers, voltages and
            // stored energy), which the fast group's evaluation does not form.
            let out = self.plant.derivative(&s, &self.u, &mut PlantState::default());
            rec.record(Sample::of(t, &s, &out, &self.u));
        }
        let controlled = braking || driving;

        // The fast groups at dt, one machine evaluation per sub-step (module docs). Every
        // corner's first node, at the macro step's start, gives the derivative there, which sets
        // the slow quantities' trend and the wheels' angular accelerations.
        let mut fast = [[0.0; FAST_LEN]; N];
        let mut fits = [FastFit::default(); N];
        let mut loads = [0.0; N];
        let abs: [_; N] = std::array::from_fn(|c| self.abs_of(c, braking));
        let out = {
            let Self { plant, controls, u, corner_acc, subs, pending, fz_prev, .. } = self;
            let mut machines: [K::Fast<'_>; N] = {
                let mut ctl = controls.iter_mut();
                std::array::from_fn(|c| {
                    K::fast(&plant.corners[c], ctl.next().and_then(|x| x.machine.as_mut()), u[c].machine, controlled, dt)
                })
            };
            let mut first: [<K::Fast<'_> as FastMachine>::Node; N] = [Default::default(); N];
            for c in 0..N {
                machines[c].node::<WIDE>(angle_at(&s.corners[c], 0.0, 0.0), &parts::fast_of(&s.corners[c]), &mut first[c]);
            }
            // The derivative at the start from the first nodes: the mechanics' to the bit; the
            // machines' powers, voltages and stored energy as the nodes form them.
            let motors: [MotorOutputs; N] = std::array::from_fn(|c| {
                let cs = &s.corners[c];
                machines[c].outputs(&first[c], cs.omega, plant.corners[c].stator_rotor_offset(cs))
            });
            let mut ds = PlantState::default();
            let out = plant.derivative_with(&s, u, &motors, &mut ds);
            let h_macro = plan.macro_every as f64 * dt;
            for c in 0..N {
                let f_z = out.corners[c].vertical.f_z;
                let (df_z, d2f_z) = SlowTrend::load(f_z, fz_prev[c], h_macro);
                let trend = if plane {
                    // A vehicle's corner: its wheel centre's speeds in the wheel's frame.
                    let wv = plant.body.wheel_velocity_in(&s.body, c, headings[c]);
                    let (dv, dw) = plant.body.wheel_acceleration(&ds.body, c, headings[c]);
                    SlowTrend { v: wv.v_x, dv, w: wv.v_y, dw, f_z, df_z, d2f_z }
                } else {
                    SlowTrend { v: s.body.v, dv: ds.body.v, w: 0.0, dw: 0.0, f_z, df_z, d2f_z }
                };
                let start = FastStart { s: &s.corners[c], w, k, dt, abs: abs[c], trend, alpha: ds.corners[c].omega };
                let buffers = FastBuffers { u: &mut u[c], acc: &mut corner_acc[c], subs: &mut subs[c], pending: &mut pending[c] };
                // The tyre's transient slip is a fast group of its own, so that the one without
                // it stays the same code.
                let corner = &plant.corners[c];
                (fast[c], fits[c]) = match (corner.relaxation().is_some(), plane) {
                    (true, _) => fast_group::<_, WIDE, true, false>(corner, &mut machines[c], &mut first[c], &start, buffers),
                    (false, false) => fast_group::<_, WIDE, false, false>(corner, &mut machines[c], &mut first[c], &start, buffers),
                    (false, true) => fast_group::<_, WIDE, false, true>(corner, &mut machines[c], &mut first[c], &start, buffers),
                };
                loads[c] = f_z;
            }
            out
        };
        let plant = &self.plant;

        // The slow group: RK4 at H with the fitted fast quantities, keeping its stages.
        let y0 = Slow::of(&s);
        let mut ks = [Slow::<N>::default(); 4];
        let held = &self.u;
        plant.slow_rates(-half, &y0, &fits, held, &headings, &mut ks[0]);
        for (stage, (a, c)) in [(half, 0.0), (half, 0.0), (h, half)].into_iter().enumerate() {
            let tmp = y0.plus(a, &ks[stage]);
            let mut d = Slow::default();
            plant.slow_rates(c, &tmp, &fits, held, &headings, &mut d);
            ks[stage + 1] = d;
        }
        let y1 = y0.rk4(h, &ks);
        // The dense-output weights at sub-step `j` (a whole macro step's are formed once).
        let whole = k as u64 == plan.macro_every;
        let weights = |j: usize| if whole { self.dense[j] } else { dense_weights(j as f64 / k as f64) };
        // The dense output of the slow group at sub-step `j`: the body's component `i`.
        let dense = |j: usize, i: usize| {
            let b = weights(j);
            y0.body[i] + h * (b[0] * ks[0].body[i] + b[1] * ks[1].body[i] + b[2] * ks[2].body[i] + b[3] * ks[3].body[i])
        };
        // Each corner's stator–rotor offset at the start, its rate at each stage, and at
        // sub-step `j`.
        let off0: [f64; N] = std::array::from_fn(|c| plant.corners[c].stator_rotor_offset(&s.corners[c]));
        let doff: [[f64; 4]; N] =
            std::array::from_fn(|c| std::array::from_fn(|i| plant.corners[c].suspension.corner_offset(&ks[i].corners[c])));
        let offset_at = |c: usize, j: usize| {
            let b = weights(j);
            off0[c] + h * (b[0] * doff[c][0] + b[1] * doff[c][1] + b[2] * doff[c][2] + b[3] * doff[c][3])
        };
        // The air gaps at every sub-step (the reference checks them after every step), then the
        // state's divergence.
        for c in 0..N {
            self.subs[c][0].offset = off0[c];
        }
        for j in 1..=k {
            for c in 0..N {
                let corner = &plant.corners[c];
                let Some(Machine::Srm(motor)) = corner.machine() else { continue };
                let offset = offset_at(c, j);
                if j < k {
                    self.subs[c][j].offset = offset;
                }
                let (ex, ey) = motor.eccentricities(offset);
                for (axis, e) in [("y", ey), ("x", ex)] {
                    if e.abs() >= motor.air_gap {
                        let corner = crate::plant::corner_name(N, c);
                        let e = Error::AirGapClosed { corner, t: t + j as f64 * dt, axis, eccentricity: e, air_gap: motor.air_gap };
                        self.failed = Some(e.clone());
                        return Err(e);
                    }
                }
            }
        }
        let t_new = t + h;
        let next = join(&fast, &y1);
        if let Err(e) = plant.check_step(t_new, &next, &self.limits) {
            self.failed = Some(e.clone());
            return Err(e);
        }

        // The stop rules, resolved to the sub-step: `counted` sub-steps belong to the window.
        let mut counted = k;
        if let Some(level) = self.speed_crossed(next.body.v) {
            let v_at = |j: usize| if j == 0 { y0.body[1] } else { dense(j, 1) };
            let j = (0..k).find(|&j| self.speed_crossed(v_at(j + 1)).is_some()).unwrap_or(k - 1);
            let (va, vb) = (v_at(j), v_at(j + 1));
            let frac = ((va - level) / (va - vb)).clamp(0.0, 1.0);
            let (xa, xb) = (if j == 0 { y0.body[0] } else { dense(j, 0) }, dense(j + 1, 0));
            counted = j + 1;
            let (duration, distance) = (t + (j as f64 + frac) * dt, xa + frac * (xb - xa) - self.x_onset);
            self.end = Some(self.crossing_end(level, duration, distance, t + counted as f64 * dt));
        } else if let Window::Cruise { duration, distance } = plan.window
            && (duration.is_some_and(|d| t_new >= d - 0.5 * dt) || distance.is_some_and(|d| next.body.x - self.x_onset >= d))
        {
            if let Some(d) = distance
                && next.body.x - self.x_onset >= d
            {
                counted = (0..k).find(|&j| dense(j + 1, 0) - self.x_onset >= d).map_or(k, |j| j + 1);
            }
            self.end = Some(End { stop: StopReason::WindowComplete, braking: None, reached: None, t: t + counted as f64 * dt });
        } else if t_new >= plan.t_max - 0.5 * dt {
            self.end = Some(End { stop: StopReason::TimeLimit, braking: None, reached: None, t: t_new });
        }

        // The metrics: the slow quantities by the trapezoid over the macro steps, from the
        // derivative at the start (the half owed to the end of the last one is added by
        // `finish`), the fast ones per sub-step, added while the next macro step's fast group
        // runs (work beside its serial chain), in the same order, or by `finish`.
        let half_step = 0.5 * counted as f64 * dt;
        let weight = self.ride_pending + half_step;
        self.acc.add(weight, &out.body, &s.body);
        for c in 0..N {
            self.corner_acc[c].add_ride(weight, &out.corners[c], s.body.v);
        }
        self.ride_pending = half_step;
        for c in 0..N {
            std::mem::swap(&mut self.subs[c], &mut self.pending[c]);
            self.pending[c].truncate(counted);
            self.fz_prev[c] = [Some(loads[c]), self.fz_prev[c][0]];
        }
        self.s = next;
        self.n += k as u64;
        Ok(())
    }
}

//! The plant's mechanical energy ledger: what it stores ([`StoredEnergy`]) and the power every
//! force puts into it or takes out ([`PowerFlows`]), at one state. Where the speed is free (the
//! window of a stop, a driven cruise, an acceleration) the rate of the stored energy is the
//! flows' sum at every state, `dE/dt = Σ P` (docs/MODEL.md §16, "The energy ledger"); a run's
//! integrals of the flows balance its change of stored energy.
//!
//! Stored: the vehicle's translation `½ M (v² + v_y²)` and yaw `½ I_z r²`, the sprung mass's
//! heave `½ m_b ż_b²`, pitch `½ I_y θ̇²` and roll `½ I_x φ̇²`, every corner's vertical bodies and
//! springs and its tyre (with lift-off) from static equilibrium, the anti-roll bars, the wheels'
//! spin `½ J ω²`, and the slope `M g sin α x`.
//!
//! The flows, each signed as power into the mechanical system: the machines' torque on the
//! wheels `T_m ω` and the brakes' `T_b ω`; the tyres' slip, `−F_x (R ω − u) + F_y v_w` at each
//! wheel centre's velocity `(u, v_w)` in the wheel's frame (≤ 0: the contact dissipates); the
//! rolling resistance `−F_roll u`; the air drag `−F_air v`; the dampers (suspension, absorber,
//! bearing) and the tyre's vertical damping; the road's vertical motion under the tyre
//! `F_t ż_r`; the UEMF, vertical on the stator–rotor motion and, in the `paper` path,
//! longitudinal on the vehicle; and the moments of the wheels' forces on the body's pitch and
//! roll beyond the suspension's (the horizontal forces at the wheel centres below the centre of
//! mass, the wheel torques' reactions): the model's wheel centres do not move with the pitch and
//! the roll, so that work is not the tyres' and is booked on its own.

use super::corner::Inputs;
use super::{Body, CornerForces, Heading, Plant, PlantState};
use crate::suspension::{DvasState, Suspension, TraditionalState};
use crate::tire::{tire_forces, tire_spring_force};

/// The mechanical energy a plant stores \[J\] (module docs).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StoredEnergy {
    /// The body's kinetic energy: the vehicle's translation and yaw, the sprung mass's heave,
    /// pitch and roll \[J\].
    pub body: f64,
    /// The wheels' spin, `Σ ½ J ω²` \[J\].
    pub wheels: f64,
    /// The corners' vertical bodies' kinetic energy, their springs', tyres' and the anti-roll
    /// bars' potential, from static equilibrium \[J\].
    pub vertical: f64,
    /// The slope's potential, `M g sin α x` \[J\].
    pub slope: f64,
}

impl StoredEnergy {
    /// The total \[J\].
    pub fn total(&self) -> f64 {
        self.body + self.wheels + self.vertical + self.slope
    }

    /// Each part by name, in the order of the fields.
    pub fn named(&self) -> [(&'static str, f64); 4] {
        [("body", self.body), ("wheels", self.wheels), ("vertical", self.vertical), ("slope", self.slope)]
    }
}

/// The power each force puts into a plant's mechanical system \[W\], signed (module docs).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PowerFlows {
    /// `Σ T_m ω` — the machines on the wheels (negative: they brake) \[W\].
    pub motors: f64,
    /// `Σ T_b ω` — the hydraulic brakes (≤ 0) \[W\].
    pub brakes: f64,
    /// The tyres' longitudinal and lateral slip at the contact (≤ 0) \[W\].
    pub tyre_slip: f64,
    /// `−Σ F_roll u` — the rolling resistance \[W\].
    pub rolling: f64,
    /// `−F_air v` — the air drag \[W\].
    pub aero: f64,
    /// The suspension, absorber and bearing dampers (≤ 0) \[W\].
    pub dampers: f64,
    /// The tyres' vertical damping (≤ 0 with the tyre on the ground) \[W\].
    pub tyre_damping: f64,
    /// `Σ F_t ż_r` — the road's vertical motion under the tyres \[W\].
    pub road: f64,
    /// The UEMF: vertical on the stator–rotor motion, and longitudinal on the vehicle in the
    /// `paper` path \[W\].
    pub uemf: f64,
    /// The wheels' forces' moments on the body's pitch and roll beyond the suspension's \[W\].
    pub body_moments: f64,
}

impl PowerFlows {
    /// The sum, `dE/dt` where the speed is free \[W\].
    pub fn total(&self) -> f64 {
        self.motors
            + self.brakes
            + self.tyre_slip
            + self.rolling
            + self.aero
            + self.dampers
            + self.tyre_damping
            + self.road
            + self.uemf
            + self.body_moments
    }

    /// Each flow by name, in the order of the fields.
    pub fn named(&self) -> [(&'static str, f64); 10] {
        [
            ("motors", self.motors),
            ("brakes", self.brakes),
            ("tyre_slip", self.tyre_slip),
            ("rolling", self.rolling),
            ("aero", self.aero),
            ("dampers", self.dampers),
            ("tyre_damping", self.tyre_damping),
            ("road", self.road),
            ("uemf", self.uemf),
            ("body_moments", self.body_moments),
        ]
    }
}

impl<const N: usize> Plant<N> {
    /// The mechanical energy stored at state `s` (module docs).
    pub fn stored_energy(&self, s: &PlantState<N>) -> StoredEnergy {
        let b = &s.body;
        let body = &self.body;
        let mut e = StoredEnergy {
            body: 0.5 * body.mass() * (b.v * b.v + b.vy * b.vy) + 0.5 * body.sprung_mass() * b.vz * b.vz,
            slope: body.grade_force() * b.x,
            ..StoredEnergy::default()
        };
        if let Some(p) = body.pitch() {
            e.body += 0.5 * p.inertia() * b.q * b.q;
        }
        if let Some(plane) = body.plane() {
            e.body += 0.5 * plane.yaw_inertia * b.r * b.r + 0.5 * plane.roll_inertia * b.p * b.p;
        }
        let mounts = self.mounts(s);
        for (c, corner) in self.corners.iter().enumerate() {
            let cs = &s.corners[c];
            let susp = corner.suspension();
            let car = susp.car();
            e.wheels += 0.5 * car.j_wheel * cs.omega * cs.omega;
            let (road_z, _) = corner.road().sample(corner.road_position(b.x));
            let y = susp.quarter_slots(mounts[c], &cs.vertical);
            // The quarter car's energy less its body's, which the body carries.
            e.vertical +=
                susp.stored_energy(&y, road_z, corner.tire().load, corner.static_load()) - 0.5 * car.m_b * mounts[c].vz * mounts[c].vz;
        }
        if let Some(plane) = body.plane() {
            for bar in &plane.bars {
                let (l, r) = (bar.left, bar.right);
                let deflection = |c: usize| mounts[c].z - self.corners[c].suspension().corner_upper(&s.corners[c].vertical);
                e.vertical += 0.5 * bar.stiffness * (deflection(l) - deflection(r)).powi(2);
            }
        }
        e
    }

    /// The power of every force at state `s` with each corner's held inputs `u` (module docs):
    /// the speed free (`hold_speed` false), their sum is the rate of [`Plant::stored_energy`].
    pub fn power_flows(&self, s: &PlantState<N>, u: &[Inputs; N]) -> PowerFlows {
        let mut ds = *s;
        let out = self.derivative(s, u, &mut ds);
        let b = &s.body;
        let body = &self.body;
        let mounts = self.mounts(s);
        let mut p = PowerFlows { aero: -out.body.f_air * b.v, ..PowerFlows::default() };
        let plane = body.plane().is_some();
        let (mut pitch_moment, mut roll_moment) = (0.0, 0.0);
        for (c, corner) in self.corners.iter().enumerate() {
            let (cs, o) = (&s.corners[c], &out.corners[c]);
            let susp = corner.suspension();
            let car = susp.car();
            // The wheel centre's velocity in the wheel's frame, and along the body's x.
            let (u_w, v_w, u_body) = if plane {
                let wv = body.wheel_velocity(b, c, u[c].steer);
                (wv.v_x, wv.v_y, body.wheel_velocity(b, c, 0.0).v_x)
            } else {
                (b.v, 0.0, b.v)
            };
            p.motors += o.motor.torque * cs.omega;
            p.brakes += o.brake_torque * cs.omega;
            p.tyre_slip += -o.f_x * (car.r_e * cs.omega - u_w) + o.f_y * v_w;
            p.rolling -= o.f_roll * u_w;
            p.uemf += o.f_ul_vehicle * u_body - o.motor.f_uv * susp.corner_offset(&ds.corners[c].vertical);
            let y = susp.quarter_slots(mounts[c], &cs.vertical);
            p.dampers -= susp.damper_power(&y);
            let (q, dq_dx) = corner.road().sample(corner.road_position(b.x));
            let vz_road = dq_dx * b.v;
            // The tyre's wheel body (the traditional structure's m_wa, the DVAS's m_s1).
            let (z_w, vz_w) = match susp {
                Suspension::Traditional(_) => {
                    let w = TraditionalState::from_slots(&y);
                    (w.z_wa, w.vz_wa)
                }
                Suspension::Dvas(_) => {
                    let w = DvasState::from_slots(&y);
                    (w.z_s1, w.vz_s1)
                }
            };
            let (load, f_z0) = (corner.tire().load, corner.static_load());
            let (d, rate) = (q - z_w, vz_road - vz_w);
            let (_, f_t) = tire_forces(load, f_z0, car.k_t, car.c_t, d, rate);
            p.road += f_t * vz_road;
            p.tyre_damping -= (f_t - tire_spring_force(load, f_z0, car.k_t, d)) * rate;
            if let Some(pitch) = body.pitch() {
                let m = &pitch.mounts()[c];
                // The corner's forces on the body as the body's equations take them.
                let mut f = CornerForces { f_x: o.f_x - o.f_roll, f_y: o.f_y, f_ul: o.f_ul_vehicle, t_w: o.wheel_torque, f_z: 0.0 };
                if plane {
                    Body::to_body_frame(&mut f, Heading::of(u[c].steer));
                }
                let (depth, torque) = Body::wheel_pitch(&f, m, out.body.accel + body.slope_accel());
                let (lateral, contact) = Body::wheel_roll(&f, m, out.body.lateral_accel);
                pitch_moment += depth + torque;
                roll_moment += lateral + contact;
            }
        }
        if let Some(pitch) = body.pitch()
            && !pitch.locked()
        {
            p.body_moments += pitch_moment * b.q;
        }
        if let Some(plane) = body.plane()
            && !plane.lock_roll
        {
            p.body_moments += roll_moment * b.p;
        }
        p
    }
}

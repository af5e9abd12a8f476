//! A corner: the wheel with its tire, its road, its suspension below the body, its brake
//! actuator and its in-wheel machine (paper Eq. 1, rows 2, 4 and 5, and Eq. 3 without the body).
//! It takes the motion of its mount on the body and returns the forces it puts on the body;
//! it knows nothing of how many corners there are, nor the body of what machine it has beyond
//! the machine's interface ([`crate::motor::Machine`]).
//!
//! # Equations
//!
//! ```text
//! J ω̇   = T_wheel − R_e F_x,          T_wheel = T_brake + T_m
//! θ̇ = ω,   τ Ṫ_hyd = T_cmd − T_hyd
//! F_x   = −μ(λ) F_z                    (braking slip gives a rearward force)
//! F_roll = f_r F_z clamp(v / v_roll, −1, 1)
//! ```
//!
//! with the vertical structure below the mount ([`crate::suspension`]), `T_brake = T_hyd ·
//! clamp(ω/ω_ε, −1, 1)` (see [`crate::control::brake`]) and `T_m` the machine's torque, whose
//! states are part of the corner's. The corner returns to the body its suspension's force at the
//! mount, its net longitudinal force `F_x − F_roll` and, in the SRM's `paper` UEMF path, F_ul
//! (E16). With `hold_speed` (lead-in and cruise) the wheel rolls freely: `ω̇ = 0`.

use serde::{Deserialize, Serialize};

use crate::control::Actuator;
use crate::error::Result;
use crate::math::fclamp;
use crate::math::fmax;
use crate::motor::{MACHINE_SLOTS, Machine, MachineCommand, MotorOutputs};
use crate::params::check;
use crate::road::Road;
use crate::suspension::{CORNER_VERTICAL_LEN, Mount, RoadInput, StateVar, Suspension, VerticalOutputs};
use crate::tire::relaxation::{Relaxation, RelaxationParams};
use crate::tire::{Friction, TireGeometry, TireKind, TireLoad, combined, slip_ratio, slip_ratio_slope};
use std::collections::BTreeMap;

/// Tire settings beyond the quarter-car stiffness.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TireParams {
    /// Friction model (default: burckhardt, the road surface's curve).
    pub kind: TireKind,
    /// The Magic Formula's coefficients (`kind = "magic_formula"`) by their property-file
    /// names, SI, the keys a file or the scenario gives; every other key takes its default
    /// ([`crate::tire::mf::MF_KEYS`]). The study layer fills it from `tire.file`.
    #[serde(skip_serializing_if = "BTreeMap::is_empty")]
    pub mf: BTreeMap<String, f64>,
    /// A Magic Formula property file (`.tir`), read by the study library relative to the
    /// scenario file and replaced by its coefficients in `mf` when the scenario is loaded; the
    /// core takes the coefficients themselves.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub file: Option<String>,
    /// Where a Magic Formula tyre's k_t and R_e come from (default with `kind =
    /// "magic_formula"`: the file's, where it gives a vertical stiffness).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub geometry: Option<TireGeometry>,
    /// Where the Magic Formula's coefficients come from (free text; the property file read).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub source: Option<String>,
    /// Transient slip (default: off; [`crate::tire::relaxation`]).
    #[serde(skip_serializing_if = "RelaxationParams::is_default")]
    pub relaxation: RelaxationParams,
    /// Normal load model (E7) (default: dynamic).
    pub load: TireLoad,
    /// f_r — rolling resistance coefficient \[–\]. Assumption (default: 0.013).
    pub rolling_resistance: f64,
    /// v_min — smallest slip denominator \[m/s\] (E21) (default: 0.1).
    pub slip_v_min: f64,
    /// v_roll — speed over which rolling resistance fades in from zero \[m/s\] (default: 0.1).
    pub rolling_v_eps: f64,
    /// ω_ε — wheel speed over which the brake friction torque builds up \[rad/s\] (default: 0.05).
    pub brake_omega_eps: f64,
    /// k_y — the friction ellipse's lateral semi-axis over its longitudinal one, in the combined
    /// slip of a vehicle's corner ([`crate::tire::combined`]) \[–\]. Assumption (default: 1, a
    /// friction circle).
    #[serde(skip_serializing_if = "is_one")]
    pub lateral_ratio: f64,
}

fn is_one(x: &f64) -> bool {
    *x == 1.0
}

impl Default for TireParams {
    fn default() -> Self {
        Self {
            kind: TireKind::Burckhardt,
            mf: BTreeMap::new(),
            file: None,
            geometry: None,
            source: None,
            relaxation: RelaxationParams::default(),
            load: TireLoad::Dynamic,
            rolling_resistance: 0.013,
            slip_v_min: 0.1,
            rolling_v_eps: 0.1,
            brake_omega_eps: 0.05,
            lateral_ratio: 1.0,
        }
    }
}

impl TireParams {
    /// Validates; errors named under `prefix`.
    pub fn validate(&self, prefix: &str) -> Result<()> {
        // `load` is an enum: serde has already admitted only its variants. The relaxation's
        // values are checked here; what needs the friction curve (a length where one is needed,
        // a file that gives one) where it is resolved (`Relaxation::new`).
        let Self {
            kind: _,
            mf: _,
            file,
            geometry: _,
            source: _,
            relaxation,
            load: _,
            rolling_resistance,
            slip_v_min,
            rolling_v_eps,
            brake_omega_eps,
            lateral_ratio,
        } = self;
        if let Some(f) = file {
            return Err(crate::params::invalid(
                &format!("{prefix}.file"),
                format!("\"{f}\""),
                "a file read by the study library (the iwmsim command, Python, the FMU) when it loads the scenario; the core takes the coefficients themselves (tire.mf)",
            ));
        }
        let (rolling_resistance, slip_v_min, rolling_v_eps, brake_omega_eps) =
            (*rolling_resistance, *slip_v_min, *rolling_v_eps, *brake_omega_eps);
        let RelaxationParams { kind: _, length, v_low, damping_ratio, lateral_length } = *relaxation;
        for (key, value) in
            [("length", length), ("v_low", v_low), ("damping_ratio", Some(damping_ratio)), ("lateral_length", lateral_length)]
        {
            if let Some(value) = value {
                check(&format!("{prefix}.relaxation.{key}"), value)?;
            }
        }
        for (key, value) in [
            ("rolling_resistance", rolling_resistance),
            ("slip_v_min", slip_v_min),
            ("rolling_v_eps", rolling_v_eps),
            ("brake_omega_eps", brake_omega_eps),
            ("lateral_ratio", *lateral_ratio),
        ] {
            check(&format!("{prefix}.{key}"), value)?;
        }
        Ok(())
    }
}

/// Number of corner states.
pub const CORNER_LEN: usize = 4 + MACHINE_SLOTS + 3 + CORNER_VERTICAL_LEN;

/// The machine slots' index in the flat vector.
const MACHINE: usize = 4;
/// The energy integrals' index, after the machine slots.
const ENERGIES: usize = MACHINE + MACHINE_SLOTS;
/// The vertical slots' index, after the energies.
const VERTICAL: usize = ENERGIES + 3;

/// The state of a corner.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct CornerState {
    /// ω — wheel (and rotor) angular speed \[rad/s\].
    pub omega: f64,
    /// θ — wheel (and rotor) angle \[rad\].
    pub theta: f64,
    /// T_hyd — hydraulic actuator torque \[N·m\], ≤ 0 (the brake torque on the wheel is
    /// [`CornerOutputs::brake_torque`]).
    pub hydraulic_torque: f64,
    /// κ' — the tyre's transient slip \[–\] (MF sign: positive driving), with
    /// `tire.relaxation` on ([`crate::tire::relaxation`]); 0 otherwise.
    pub slip_transient: f64,
    /// The machine's slots ([`crate::motor`]): the SRM's phase currents i_k \[A\], ≥ 0 (lanes past
    /// its phases stay 0); the map machine's torque T_m \[N·m\] in the first.
    pub machine: [f64; MACHINE_SLOTS],
    /// ∫ Σ U_k i_k dt — electrical energy drawn from the bus \[J\] (negative: recovered).
    pub energy_electrical: f64,
    /// ∫ R Σ i_k² dt — copper loss \[J\].
    pub energy_copper: f64,
    /// ∫ T_m ω dt — mechanical work of the motor on the wheel \[J\] (negative when braking).
    pub energy_mechanical: f64,
    /// Vertical slots below the mount, interpreted by the structure
    /// ([`Suspension::corner_state_vars`]).
    pub vertical: [f64; CORNER_VERTICAL_LEN],
}

impl CornerState {
    /// The leading (non-vertical) state variables, in vector order; the structure's
    /// [`Suspension::corner_state_vars`] follow. The machine slots are named as the SRM's phase
    /// currents (the map machine's torque is the first).
    pub const HEAD_VARS: [StateVar; VERTICAL] = [
        StateVar { name: "omega", unit: "rad/s", description: "wheel (and rotor) angular speed", limit: 1e5 },
        StateVar { name: "theta", unit: "rad", description: "wheel (and rotor) angle", limit: 1e9 },
        StateVar { name: "brake_torque_hyd", unit: "N*m", description: "hydraulic actuator torque", limit: 1e6 },
        StateVar { name: "slip_transient", unit: "-", description: "the tyre's transient slip", limit: 1e3 },
        StateVar { name: "i_1", unit: "A", description: "phase 1 current", limit: 1e4 },
        StateVar { name: "i_2", unit: "A", description: "phase 2 current", limit: 1e4 },
        StateVar { name: "i_3", unit: "A", description: "phase 3 current", limit: 1e4 },
        StateVar { name: "i_4", unit: "A", description: "phase 4 current", limit: 1e4 },
        StateVar { name: "i_5", unit: "A", description: "phase 5 current", limit: 1e4 },
        StateVar { name: "i_6", unit: "A", description: "phase 6 current", limit: 1e4 },
        StateVar { name: "energy_electrical", unit: "J", description: "electrical energy drawn from the bus", limit: 1e10 },
        StateVar { name: "energy_copper", unit: "J", description: "copper loss", limit: 1e10 },
        StateVar { name: "energy_mechanical", unit: "J", description: "mechanical work of the motor on the wheel", limit: 1e10 },
    ];

    /// As a flat vector.
    #[inline(always)]
    pub fn to_array(&self) -> [f64; CORNER_LEN] {
        let mut a = [0.0; CORNER_LEN];
        a[0] = self.omega;
        a[1] = self.theta;
        a[2] = self.hydraulic_torque;
        a[3] = self.slip_transient;
        a[MACHINE..ENERGIES].copy_from_slice(&self.machine);
        a[ENERGIES] = self.energy_electrical;
        a[ENERGIES + 1] = self.energy_copper;
        a[ENERGIES + 2] = self.energy_mechanical;
        a[VERTICAL..].copy_from_slice(&self.vertical);
        a
    }

    /// Whether every state is within its bound in `limits` (false for a NaN): the states in
    /// place, not copied into a vector first (this runs after every step).
    #[inline(always)]
    pub fn within(&self, limits: &Self) -> bool {
        let mut ok = (self.omega.abs() <= limits.omega) & (self.theta.abs() <= limits.theta);
        ok &= self.hydraulic_torque.abs() <= limits.hydraulic_torque;
        ok &= self.slip_transient.abs() <= limits.slip_transient;
        for (x, l) in self.machine.iter().zip(&limits.machine) {
            ok &= x.abs() <= *l;
        }
        ok &= self.energy_electrical.abs() <= limits.energy_electrical;
        ok &= self.energy_copper.abs() <= limits.energy_copper;
        ok &= self.energy_mechanical.abs() <= limits.energy_mechanical;
        for (x, l) in self.vertical.iter().zip(&limits.vertical) {
            ok &= x.abs() <= *l;
        }
        ok
    }

    /// From a flat vector.
    #[inline(always)]
    pub fn from_array(a: &[f64; CORNER_LEN]) -> Self {
        let mut vertical = [0.0; CORNER_VERTICAL_LEN];
        vertical.copy_from_slice(&a[VERTICAL..]);
        let mut machine = [0.0; MACHINE_SLOTS];
        machine.copy_from_slice(&a[MACHINE..ENERGIES]);
        Self {
            omega: a[0],
            theta: a[1],
            hydraulic_torque: a[2],
            slip_transient: a[3],
            machine,
            energy_electrical: a[ENERGIES],
            energy_copper: a[ENERGIES + 1],
            energy_mechanical: a[ENERGIES + 2],
            vertical,
        }
    }
}

/// Inputs of a corner held over a step (zero-order hold), written by its controllers.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Inputs {
    /// T_cmd — commanded hydraulic brake torque \[N·m\], ≤ 0.
    pub brake_torque_cmd: f64,
    /// Whether the longitudinal motion is prescribed (constant speed: lead-in, an idle cruise).
    pub hold_speed: bool,
    /// T_cmd — the drive's motor torque command \[N·m\] (0 outside a driven window).
    pub motor_torque_cmd: f64,
    /// The machine's command (the SRM's converter states, the map machine's command).
    pub machine: MachineCommand,
    /// δ — the wheel's steering angle, to the left positive \[rad\] (a vehicle's corner).
    pub steer: f64,
}

/// The velocity of a vehicle's wheel centre in the wheel's own frame (along its heading and
/// to its left), from which its slips come.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct WheelVelocity {
    /// v_x — along the wheel's heading \[m/s\].
    pub v_x: f64,
    /// v_y — to its left \[m/s\].
    pub v_y: f64,
}

/// The forces a corner puts on the body.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct CornerForces {
    /// The suspension's vertical force on the body at the mount, upward positive \[N\].
    pub f_z: f64,
    /// The net longitudinal force on the vehicle, F_x − F_roll, forward positive \[N\].
    pub f_x: f64,
    /// The longitudinal UEMF on the vehicle \[N\]: F_ul in the SRM's `paper` path, 0 otherwise.
    pub f_ul: f64,
    /// T_w — the wheel torque from brake and motor \[N·m\], whose reaction the body takes
    /// through the stator and the caliper (nose up positive on the body for a positive, driving
    /// torque).
    pub t_w: f64,
    /// The lateral tyre force, left positive \[N\]: a vehicle's corner's (zero otherwise).
    /// The corner returns its forces in the wheel's frame; the plant turns them into the
    /// body's.
    pub f_y: f64,
}

/// Everything a corner's derivative computes besides its rates.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct CornerOutputs {
    /// λ — slip ratio \[–\].
    pub slip: f64,
    /// μ — friction coefficient in use \[–\].
    pub mu: f64,
    /// F_x — longitudinal tire force on the vehicle, forward positive \[N\].
    pub f_x: f64,
    /// F_roll — rolling resistance \[N\].
    pub f_roll: f64,
    /// F_y — lateral tire force in the wheel's frame, left positive \[N\] (a vehicle's corner).
    pub f_y: f64,
    /// s_y = tan α — lateral slip, the wheel sliding to its left positive \[–\] (a vehicle's
    /// corner).
    pub slip_lateral: f64,
    /// The longitudinal UEMF acting on the vehicle \[N\]: F_ul in the `paper` path, 0 otherwise.
    pub f_ul_vehicle: f64,
    /// T_brake — hydraulic brake torque on the wheel \[N·m\].
    pub brake_torque: f64,
    /// T_wheel — total torque on the wheel from brake and motor \[N·m\].
    pub wheel_torque: f64,
    /// z_r — road height under the tire \[m\].
    pub road_z: f64,
    /// Vertical outputs (F_z, RS, TD, ε_y, bearing force).
    pub vertical: VerticalOutputs,
    /// Machine outputs (torque, UEMF, phase voltages, powers); zero without a machine.
    pub motor: MotorOutputs,
}

/// The wheel's part of one evaluation ([`Corner::wheel`]).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Wheel {
    /// λ — slip ratio \[–\].
    pub slip: f64,
    /// μ — friction coefficient in use \[–\].
    pub mu: f64,
    /// F_x — longitudinal tire force on the vehicle \[N\].
    pub f_x: f64,
    /// T_brake — hydraulic brake torque on the wheel \[N·m\].
    pub brake_torque: f64,
    /// T_wheel — brake plus motor torque \[N·m\].
    pub wheel_torque: f64,
    /// ω̇ \[rad/s²\].
    pub d_omega: f64,
    /// Ṫ_hyd \[N·m/s\].
    pub d_hydraulic: f64,
}

/// A corner, ready to run. Its parts are read through accessors.
#[derive(Debug, Clone)]
pub struct Corner {
    pub(crate) suspension: Suspension,
    pub(crate) road: Road,
    pub(crate) friction: Friction,
    pub(crate) tire: TireParams,
    pub(crate) actuator: Actuator,
    pub(crate) machine: Option<Machine>,
    pub(crate) relaxation: Option<Relaxation>,
    f_z0: f64,
    road_ahead: f64,
}

impl Corner {
    /// Composes the corner with its static tire load `f_z0` \[N\] (its share of the body's
    /// weight and its own, on the slope).
    pub fn new(
        suspension: Suspension,
        road: Road,
        friction: Friction,
        tire: TireParams,
        actuator: Actuator,
        machine: Option<Machine>,
        f_z0: f64,
    ) -> Self {
        Self { suspension, road, friction, tire, actuator, machine, relaxation: None, f_z0, road_ahead: 0.0 }
    }

    /// The corner with its wheel `ahead` \[m\] ahead of the point whose travel the body's x
    /// measures (a front axle of a body measured at its rear axle: the wheelbase).
    pub fn with_road_ahead(mut self, ahead: f64) -> Self {
        self.road_ahead = ahead;
        self
    }

    /// Where on its road the wheel is when the body has travelled `x` \[m\].
    #[inline(always)]
    pub fn road_position(&self, x: f64) -> f64 {
        x + self.road_ahead
    }

    /// The corner with the tyre's transient slip `relaxation` (`None`: the force follows the
    /// kinematic slip at once).
    pub fn with_relaxation(mut self, relaxation: Option<Relaxation>) -> Self {
        self.relaxation = relaxation;
        self
    }

    /// The tyre's transient slip, if on.
    pub fn relaxation(&self) -> Option<&Relaxation> {
        self.relaxation.as_ref()
    }

    /// The vertical structure (its quarter-car parameters and the structure's).
    pub fn suspension(&self) -> &Suspension {
        &self.suspension
    }

    /// The road profile.
    pub fn road(&self) -> &Road {
        &self.road
    }

    /// Generates the road profile up to `x` \[m\] (see [`Road::ensure`]).
    pub fn ensure_road(&mut self, x: f64) {
        self.road.ensure(x);
    }

    /// The friction curve.
    pub fn friction(&self) -> &Friction {
        &self.friction
    }

    /// Tire settings.
    pub fn tire(&self) -> &TireParams {
        &self.tire
    }

    /// The hydraulic actuator.
    pub fn actuator(&self) -> &Actuator {
        &self.actuator
    }

    /// The in-wheel machine, if modelled.
    pub fn machine(&self) -> Option<&Machine> {
        self.machine.as_ref()
    }

    /// F_z0 — static tire load \[N\].
    pub fn static_load(&self) -> f64 {
        self.f_z0
    }

    /// R_e — effective rolling radius \[m\].
    #[inline(always)]
    pub fn r_e(&self) -> f64 {
        self.suspension.car().r_e
    }

    /// The corner at the start of a run at speed `v0` \[m/s\] over the road height `q0` \[m\]:
    /// a free-rolling wheel, every body in static equilibrium.
    pub fn initial_state(&self, v0: f64, q0: f64) -> CornerState {
        CornerState { omega: v0 / self.r_e(), vertical: self.suspension.corner_rigid_offset(q0), ..CornerState::default() }
    }

    /// z_stator − z_rotor at state `s` \[m\]: the dynamic part of the vertical eccentricity.
    #[inline(always)]
    pub fn stator_rotor_offset(&self, s: &CornerState) -> f64 {
        self.suspension.corner_offset(&s.vertical)
    }

    /// The corner's derivative under its body: writes `ds` and returns the forces on the body
    /// and the outputs, at state `s`, the `mount`'s motion, the road position `x` \[m\] and
    /// speed `v` \[m/s\] of the wheel, and the held inputs `u`. Allocation-free and infallible.
    /// Always inlined: where the outputs are unused (the inner RK4 stages) the compiler drops
    /// their computation. It is the machine's derivative followed by [`Corner::mechanics`].
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub fn derivative(
        &self,
        s: &CornerState,
        mount: Mount,
        x: f64,
        v: f64,
        lateral: Option<WheelVelocity>,
        u: &Inputs,
        ds: &mut CornerState,
    ) -> (CornerForces, CornerOutputs) {
        let motor = match &self.machine {
            Some(m) => m.derivative(s.theta, s.omega, &s.machine, &u.machine, self.stator_rotor_offset(s), &mut ds.machine),
            None => {
                ds.machine = [0.0; MACHINE_SLOTS];
                MotorOutputs::default()
            }
        };
        self.derivative_rest(s, mount, x, v, lateral, u, motor, ds)
    }

    /// What the derivative does after the machine: the energies' rates and [`Corner::mechanics`].
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn derivative_rest(
        &self,
        s: &CornerState,
        mount: Mount,
        x: f64,
        v: f64,
        lateral: Option<WheelVelocity>,
        u: &Inputs,
        motor: MotorOutputs,
        ds: &mut CornerState,
    ) -> (CornerForces, CornerOutputs) {
        ds.energy_electrical = motor.power_electrical;
        ds.energy_copper = motor.power_copper;
        ds.energy_mechanical = motor.power_mechanical;
        self.mechanics(s, mount, x, v, lateral, u, motor, ds)
    }

    /// The mechanical part of the derivative (the wheel, the actuator and the vertical
    /// structure) with the machine's torque and UEMF given in `motor`: writes every rate of `ds`
    /// but the machine's and the energies', and returns the forces on the body and the outputs.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub fn mechanics(
        &self,
        s: &CornerState,
        mount: Mount,
        x: f64,
        v: f64,
        lateral: Option<WheelVelocity>,
        u: &Inputs,
        motor: MotorOutputs,
        ds: &mut CornerState,
    ) -> (CornerForces, CornerOutputs) {
        let (q, dq_dx) = self.road.sample(x);
        let road = RoadInput { z: q, vz: dq_dx * v };
        let f_ul_vehicle = self.uemf_on_vehicle(motor.f_ul);
        let mut dvert = [0.0; CORNER_VERTICAL_LEN];
        let (f_body, vert) = self.suspension.corner_derivative(&s.vertical, mount, road, motor.f_uv, self.tire.load, self.f_z0, &mut dvert);
        ds.vertical = dvert;

        let (w, f_y, slip_lateral, v) = match (lateral, &self.relaxation) {
            (None, None) => {
                ds.slip_transient = 0.0;
                (self.wheel(v, s.omega, s.hydraulic_torque, vert.f_z, motor.torque, u), 0.0, 0.0, v)
            }
            (None, Some(r)) => {
                let (w, rate) = self.wheel_transient(r, v, s, vert.f_z, motor.torque, u);
                ds.slip_transient = rate;
                (w, 0.0, 0.0, v)
            }
            // A vehicle's corner: combined slip (the scenario refuses longitudinal transient slip
            // there), the lateral slip relaxed in the transient slip's slot with a lateral
            // relaxation length.
            (Some(wv), _) => {
                let slip_y = self.lateral_slip(wv, s.slip_transient);
                ds.slip_transient = self.lateral_slip_rate(wv, s.slip_transient);
                let (w, mu_y) = self.wheel_combined(wv, slip_y, s.omega, s.hydraulic_torque, vert.f_z, motor.torque, u);
                (w, -mu_y * vert.f_z, slip_y, wv.v_x)
            }
        };
        let f_roll = self.rolling_resistance(v, vert.f_z, w.f_x);
        ds.theta = s.omega;
        ds.hydraulic_torque = w.d_hydraulic;
        ds.omega = w.d_omega;
        let forces = CornerForces { f_z: f_body, f_x: w.f_x - f_roll, f_ul: f_ul_vehicle, t_w: w.wheel_torque, f_y };
        let outputs = CornerOutputs {
            slip: w.slip,
            mu: w.mu,
            f_x: w.f_x,
            f_roll,
            f_y,
            slip_lateral,
            f_ul_vehicle,
            brake_torque: w.brake_torque,
            wheel_torque: w.wheel_torque,
            road_z: q,
            vertical: vert,
            motor,
        };
        (forces, outputs)
    }

    /// F_z — the tyre's normal load \[N\] at state `s`, the body at `x` \[m\] moving at `v`
    /// \[m/s\]: what its friction uses (the static load under `tire.load = "static"`).
    pub fn tire_load(&self, s: &CornerState, x: f64, v: f64) -> f64 {
        let (q, dq_dx) = self.road.sample(self.road_position(x));
        let road = RoadInput { z: q, vz: dq_dx * v };
        let mut dvert = [0.0; CORNER_VERTICAL_LEN];
        // The tyre's force depends on the tyre's body and the road only (not the mount).
        self.suspension.corner_derivative(&s.vertical, Mount::default(), road, 0.0, self.tire.load, self.f_z0, &mut dvert).1.f_z
    }

    /// F_roll — rolling resistance \[N\] at speed `v` \[m/s\] under the normal load `f_z` \[N\]
    /// with the tire force `f_x` \[N\]: f_r F_z, faded in over v_roll; with a Magic Formula
    /// tyre the file's rolling resistance moment over the rolling radius, −M_y/R_e.
    #[inline(always)]
    pub fn rolling_resistance(&self, v: f64, f_z: f64, f_x: f64) -> f64 {
        match &self.friction {
            Friction::Burckhardt(_) => self.tire.rolling_resistance * f_z * fclamp(v / self.tire.rolling_v_eps, -1.0, 1.0),
            Friction::MagicFormula(m) => -m.rolling_moment(f_z, v, f_x) / self.r_e(),
        }
    }

    /// The wheel: slip, tire force and the rotational balance at vehicle speed `v` \[m/s\],
    /// wheel speed `omega` \[rad/s\], hydraulic torque `hydraulic_torque` \[N·m\], normal load
    /// `f_z` \[N\] and motor torque `motor_torque` \[N·m\], with the held inputs `u`.
    #[inline(always)]
    pub fn wheel(&self, v: f64, omega: f64, hydraulic_torque: f64, f_z: f64, motor_torque: f64, u: &Inputs) -> Wheel {
        let slip = self.slip(v, omega);
        let mu = self.friction.mu(slip, f_z);
        self.wheel_at(slip, mu, omega, hydraulic_torque, f_z, motor_torque, u)
    }

    /// The wheel of a vehicle's corner at its velocity `wv`: [`Corner::wheel`] with the
    /// longitudinal slip λ from `wv.v_x`, the lateral slip `slip_y` ([`Corner::lateral_slip`])
    /// and the combined friction (Burckhardt's [`combined`], or the Magic Formula's
    /// [`crate::tire::mf::MfLongitudinal::combined_slope`]); also returns μ_y.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub fn wheel_combined(
        &self,
        wv: WheelVelocity,
        slip_y: f64,
        omega: f64,
        hydraulic_torque: f64,
        f_z: f64,
        motor_torque: f64,
        u: &Inputs,
    ) -> (Wheel, f64) {
        let slip = self.slip(wv.v_x, omega);
        let (mu_x, mu_y) = match &self.friction {
            Friction::Burckhardt(b) => combined(b, slip, slip_y, self.tire.lateral_ratio),
            Friction::MagicFormula(m) => {
                let (mu_x, _, mu_y) = m.combined_slope(slip, slip_y, f_z);
                (mu_x, mu_y)
            }
        };
        (self.wheel_at(slip, mu_x, omega, hydraulic_torque, f_z, motor_torque, u), mu_y)
    }

    /// The lateral slip the tyre's force follows at the wheel velocity `wv`: the kinematic
    /// s_y = v_y / max(|v_x|, v_min) ([`Corner::slip_lateral`]), or with a lateral relaxation
    /// length the relaxed `relaxed` (the state's s_y').
    #[inline(always)]
    pub fn lateral_slip(&self, wv: WheelVelocity, relaxed: f64) -> f64 {
        match self.tire.relaxation.lateral_length {
            Some(_) => relaxed,
            None => self.slip_lateral(wv.v_y, wv.v_x),
        }
    }

    /// ṡ_y' = (v_y − |v_x| s_y') / σ_y — the relaxed lateral slip's rate at the wheel velocity
    /// `wv` from `relaxed` \[1/s\] (zero without a lateral relaxation length): the carcass's
    /// lateral deflection over σ_y, with no division by the speed.
    #[inline(always)]
    pub fn lateral_slip_rate(&self, wv: WheelVelocity, relaxed: f64) -> f64 {
        match self.tire.relaxation.lateral_length {
            Some(sigma) => (wv.v_y - wv.v_x.abs() * relaxed) / sigma,
            None => 0.0,
        }
    }

    /// (μ_x, ∂μ_x/∂λ, μ_y) of the combined slip at slip λ `slip`, the lateral slip `slip_y`
    /// ([`Corner::lateral_slip`]) and load `f_z` \[N\] ([`crate::tire::combined_slope`], or the
    /// Magic Formula's [`crate::tire::mf::MfLongitudinal::combined_slope`]).
    #[inline(always)]
    pub(crate) fn combined_slope_at(&self, slip: f64, slip_y: f64, f_z: f64) -> (f64, f64, f64) {
        match &self.friction {
            Friction::Burckhardt(b) => crate::tire::combined_slope(b, slip, slip_y, self.tire.lateral_ratio),
            Friction::MagicFormula(m) => m.combined_slope(slip, slip_y, f_z),
        }
    }

    /// s_y = tan α — the lateral slip of a wheel centre moving at `v_y` \[m/s\] to the wheel's
    /// left and `v_x` \[m/s\] along its heading, the denominator floored at v_min (E21).
    #[inline(always)]
    pub fn slip_lateral(&self, v_y: f64, v_x: f64) -> f64 {
        v_y / fmax(v_x.abs(), self.tire.slip_v_min)
    }

    /// λ — the slip ratio at vehicle speed `v` \[m/s\] and wheel speed `omega` \[rad/s\].
    #[inline(always)]
    pub fn slip(&self, v: f64, omega: f64) -> f64 {
        slip_ratio(v, omega * self.suspension.car().r_e, self.tire.slip_v_min)
    }

    /// λ and ∂λ/∂ω \[s/rad\] at vehicle speed `v` \[m/s\] and wheel speed `omega` \[rad/s\]
    /// ([`slip_ratio_slope`]; λ is [`Corner::slip`]'s bit for bit).
    #[inline(always)]
    pub fn slip_slope(&self, v: f64, omega: f64) -> (f64, f64) {
        let r_e = self.suspension.car().r_e;
        let (slip, slope) = slip_ratio_slope(v, omega * r_e, self.tire.slip_v_min);
        (slip, slope * r_e)
    }

    /// ∂ω̇/∂ω \[1/s\] of [`Corner::wheel_at`] with the slip's derivative ∂λ/∂ω `dslip`
    /// \[s/rad\] and the friction curve's dμ/dλ `dmu` at wheel speed `omega` \[rad/s\],
    /// hydraulic torque `hydraulic_torque` \[N·m\] and load `f_z` \[N\]: the brake's
    /// regularisation and the tire force through the slip (the motor torque is an input here).
    /// Zero with the speed held.
    #[inline(always)]
    pub fn wheel_stiffness(&self, dslip: f64, dmu: f64, omega: f64, hydraulic_torque: f64, f_z: f64, u: &Inputs) -> f64 {
        if u.hold_speed {
            return 0.0;
        }
        let car = self.suspension.car();
        let eps = self.tire.brake_omega_eps;
        let d_brake = if omega.abs() < eps { hydraulic_torque / eps } else { 0.0 };
        // ω̇ = (T_brake + T_m − R_e F_x)/J with F_x = −μ F_z.
        (d_brake + car.r_e * f_z * dmu * dslip) / car.j_wheel
    }

    /// [`Corner::wheel`] with the slip λ and the friction coefficient μ given.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub fn wheel_at(&self, slip: f64, mu: f64, omega: f64, hydraulic_torque: f64, f_z: f64, motor_torque: f64, u: &Inputs) -> Wheel {
        let car = self.suspension.car();
        let f_x = -mu * f_z;
        let brake_torque = hydraulic_torque * fclamp(omega / self.tire.brake_omega_eps, -1.0, 1.0);
        let wheel_torque = brake_torque + motor_torque;
        let d_hydraulic = if self.actuator.tau > 0.0 { (u.brake_torque_cmd - hydraulic_torque) / self.actuator.tau } else { 0.0 };
        let d_omega = if u.hold_speed { 0.0 } else { (wheel_torque - car.r_e * f_x) / car.j_wheel };
        Wheel { slip, mu, f_x, brake_torque, wheel_torque, d_omega, d_hydraulic }
    }

    /// The longitudinal UEMF that acts on the vehicle: F_ul in the `paper` path, 0 otherwise.
    #[inline(always)]
    pub fn uemf_on_vehicle(&self, f_ul: f64) -> f64 {
        match &self.machine {
            Some(m) => m.uemf_on_vehicle(f_ul),
            None => 0.0,
        }
    }

    /// With an ideal actuator (τ = 0) the hydraulic torque follows the command at once: sets
    /// `T_hyd = T_cmd` at the start of a step (a lagging actuator integrates instead).
    #[inline]
    pub fn apply_ideal_actuator(&self, s: &mut CornerState, u: &Inputs) {
        if self.actuator.tau == 0.0 {
            s.hydraulic_torque = u.brake_torque_cmd;
        }
    }

    /// The phase currents \[A\] at state `s`: the SRM's machine slots; zero for a machine without
    /// electrics.
    #[inline(always)]
    pub fn phase_currents(&self, s: &CornerState) -> [f64; MACHINE_SLOTS] {
        match self.machine {
            Some(Machine::Map(_)) => [0.0; MACHINE_SLOTS],
            _ => s.machine,
        }
    }

    /// The diodes of the SRM's half bridges block a reverse current: a step that ends a
    /// demagnetisation overshoots zero by at most one step's decay, which is removed here.
    #[inline]
    pub fn clamp_diodes(&self, s: &mut CornerState) {
        if let Some(Machine::Srm(_)) = self.machine {
            for i in s.machine.iter_mut() {
                *i = i.max(0.0);
            }
        }
    }

    /// The bound of every state in vector order, past which it counts as diverged.
    pub fn state_limits(&self) -> [f64; CORNER_LEN] {
        let vars = self.suspension.corner_state_vars();
        std::array::from_fn(
            |i| if i < VERTICAL { CornerState::HEAD_VARS[i].limit } else { vars.get(i - VERTICAL).map_or(0.0, |v| v.limit) },
        )
    }

    /// The name of the state at index `i` of the flat vector.
    pub fn state_name(&self, i: usize) -> &'static str {
        if i < VERTICAL { CornerState::HEAD_VARS[i].name } else { self.suspension.corner_state_vars()[i - VERTICAL].name }
    }

    /// The air gap's eccentricities (ε_x, ε_y) \[m\] and the gap l_g \[m\] at state `s`, for a
    /// machine that has one.
    #[inline]
    pub fn air_gap_at(&self, offset: f64) -> Option<((f64, f64), f64)> {
        match &self.machine {
            Some(Machine::Srm(m)) => Some((m.eccentricities(offset), m.air_gap)),
            _ => None,
        }
    }
}

//! The coupled corner: longitudinal dynamics (paper Eq. 1, rows 1–2), the tire, the brake
//! actuator and the vertical structure composed into one derivative `f(t, x, u) → ẋ`, with the
//! outputs (forces, slip, ride quantities) computed in the same evaluation.
//!
//! # Longitudinal equations (paper Eq. 1, rows 1–2)
//!
//! ```text
//! M v̇   = F_x − F_roll − F_air − M g sin α (+ F_ul in the `paper` UEMF mode, E16)
//! J ω̇   = T_wheel − R_e F_x,          T_wheel = T_brake + T_m
//! ẋ     = v,   θ̇ = ω,   τ Ṫ_hyd = T_cmd − T_hyd
//! F_x   = −μ(λ) F_z                    (braking slip gives a rearward force)
//! F_roll = f_r F_z clamp(v / v_roll, −1, 1)
//! F_air  = ½ ρ C_d A v |v|
//! ```
//!
//! `M` is the total corner mass (`m_b + m_sa + m_wa`, or `m_b + m_s1 + m_s + m_r` for the DVAS),
//! `α` the road slope (uphill positive), `F_z0 = M g cos α` the static tire load,
//! `T_brake = T_hyd · clamp(ω/ω_ε, −1, 1)` (see [`crate::control`]), and `T_m = Σ T_k` the SRM
//! torque ([`crate::motor`]), whose phase currents and energy integrals are part of the state;
//! the vertical UEMF `F_uv` acts between the structure's stator and rotor bodies. With `hold_speed` (lead-in and cruise) the
//! longitudinal motion is prescribed: `v̇ = ω̇ = 0` with the wheel free rolling.

use serde::{Deserialize, Serialize};

use crate::control::{Actuator, Inputs, Measurements};
use crate::error::Error;
use crate::error::{Result, check};
use crate::math::fclamp;
use crate::motor::{Electrics, LongitudinalUemf, MAX_PHASES, MotorOutputs, Srm};
use crate::road::Road;
use crate::suspension::{RoadInput, StateVar, Suspension, VERTICAL_LEN, VerticalOutputs};
use crate::tire::{Burckhardt, TireLoad, slip_ratio, slip_ratio_slope};
use crate::units::G;

/// Air drag per corner (docs/MODEL.md §0.2).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Aero {
    /// ρ — air density \[kg/m³\]. Assumption (default: 1.18).
    pub rho: f64,
    /// C_d — drag coefficient \[–\]. Assumption (default: 0.30).
    pub cd: f64,
    /// A — frontal area carried by this corner \[m²\]: a quarter of 2.2 m² (default: 0.55).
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

/// Tire settings beyond the quarter-car stiffness.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TireParams {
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
}

impl Default for TireParams {
    fn default() -> Self {
        Self { load: TireLoad::Dynamic, rolling_resistance: 0.013, slip_v_min: 0.1, rolling_v_eps: 0.1, brake_omega_eps: 0.05 }
    }
}

impl TireParams {
    /// Validates; errors named under `prefix`.
    pub fn validate(&self, prefix: &str) -> Result<()> {
        // `load` is an enum: serde has already admitted only its variants.
        let Self { load: _, rolling_resistance, slip_v_min, rolling_v_eps, brake_omega_eps } = *self;
        for (key, value) in [
            ("rolling_resistance", rolling_resistance),
            ("slip_v_min", slip_v_min),
            ("rolling_v_eps", rolling_v_eps),
            ("brake_omega_eps", brake_omega_eps),
        ] {
            check(&format!("{prefix}.{key}"), value)?;
        }
        Ok(())
    }
}

/// Index of the first phase current in the state vector.
const CURRENTS: usize = 5;
/// Index of the electrical energy integral, after the currents.
const ENERGIES: usize = CURRENTS + MAX_PHASES;
/// Number of leading (non-vertical) states.
pub const HEAD_LEN: usize = ENERGIES + 3;
/// Length of the full state vector.
pub const STATE_LEN: usize = HEAD_LEN + VERTICAL_LEN;

/// The full state of the corner.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct State {
    /// x — distance travelled since the start of the run \[m\].
    pub x: f64,
    /// v — vehicle speed \[m/s\].
    pub v: f64,
    /// ω — wheel (and rotor) angular speed \[rad/s\].
    pub omega: f64,
    /// θ — wheel (and rotor) angle \[rad\].
    pub theta: f64,
    /// T_hyd — hydraulic actuator torque \[N·m\], ≤ 0 (the brake torque on the wheel is
    /// [`Outputs::brake_torque`]).
    pub hydraulic_torque: f64,
    /// i_k — motor phase currents \[A\], ≥ 0 (lanes past the machine's phases stay 0).
    pub currents: [f64; MAX_PHASES],
    /// ∫ Σ U_k i_k dt — electrical energy drawn from the bus \[J\] (negative: recovered).
    pub energy_electrical: f64,
    /// ∫ R Σ i_k² dt — copper loss \[J\].
    pub energy_copper: f64,
    /// ∫ T_m ω dt — mechanical work of the motor on the wheel \[J\] (negative when braking).
    pub energy_mechanical: f64,
    /// Vertical slots, interpreted by the structure ([`Suspension::state_vars`]).
    pub vertical: [f64; VERTICAL_LEN],
}

impl State {
    /// The leading (non-vertical) state variables, in vector order; the structure's
    /// [`Suspension::state_vars`] follow.
    pub const HEAD_VARS: [StateVar; HEAD_LEN] = [
        StateVar { name: "x", unit: "m", description: "distance travelled since the start of the run", limit: 1e7 },
        StateVar { name: "v", unit: "m/s", description: "vehicle speed", limit: 1e3 },
        StateVar { name: "omega", unit: "rad/s", description: "wheel (and rotor) angular speed", limit: 1e5 },
        StateVar { name: "theta", unit: "rad", description: "wheel (and rotor) angle", limit: 1e9 },
        StateVar { name: "brake_torque_hyd", unit: "N*m", description: "hydraulic actuator torque", limit: 1e6 },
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
    #[inline]
    pub fn to_array(&self) -> [f64; STATE_LEN] {
        let mut a = [0.0; STATE_LEN];
        a[0] = self.x;
        a[1] = self.v;
        a[2] = self.omega;
        a[3] = self.theta;
        a[4] = self.hydraulic_torque;
        a[CURRENTS..ENERGIES].copy_from_slice(&self.currents);
        a[ENERGIES] = self.energy_electrical;
        a[ENERGIES + 1] = self.energy_copper;
        a[ENERGIES + 2] = self.energy_mechanical;
        a[HEAD_LEN..].copy_from_slice(&self.vertical);
        a
    }

    /// From a flat vector.
    #[inline]
    pub fn from_array(a: &[f64; STATE_LEN]) -> Self {
        let mut vertical = [0.0; VERTICAL_LEN];
        vertical.copy_from_slice(&a[HEAD_LEN..]);
        let mut currents = [0.0; MAX_PHASES];
        currents.copy_from_slice(&a[CURRENTS..ENERGIES]);
        Self {
            x: a[0],
            v: a[1],
            omega: a[2],
            theta: a[3],
            hydraulic_torque: a[4],
            currents,
            energy_electrical: a[ENERGIES],
            energy_copper: a[ENERGIES + 1],
            energy_mechanical: a[ENERGIES + 2],
            vertical,
        }
    }
}

/// Everything the derivative computes besides ẋ.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Outputs {
    /// λ — slip ratio \[–\].
    pub slip: f64,
    /// μ — friction coefficient in use \[–\].
    pub mu: f64,
    /// F_x — longitudinal tire force on the vehicle, forward positive \[N\].
    pub f_x: f64,
    /// F_roll — rolling resistance \[N\].
    pub f_roll: f64,
    /// F_air — air drag \[N\].
    pub f_air: f64,
    /// The longitudinal UEMF acting on the vehicle \[N\]: F_ul in the `paper` path, 0 otherwise.
    pub f_ul_vehicle: f64,
    /// T_brake — hydraulic brake torque on the wheel \[N·m\].
    pub brake_torque: f64,
    /// T_wheel — total torque on the wheel from brake and motor \[N·m\].
    pub wheel_torque: f64,
    /// v̇ — longitudinal acceleration \[m/s²\].
    pub accel: f64,
    /// z_r — road height under the tire \[m\].
    pub road_z: f64,
    /// Vertical outputs (F_z, SMA, RS, TD, ε_y).
    pub vertical: VerticalOutputs,
    /// Motor outputs (torque, UEMF, phase voltages, powers); zero without a motor.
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

/// The coupled corner model, ready to run. Its parts are read through accessors: the total
/// mass, the static load and the grade force are derived from them once, when it is built.
#[derive(Debug, Clone)]
pub struct Corner {
    pub(crate) suspension: Suspension,
    pub(crate) road: Road,
    pub(crate) friction: Burckhardt,
    pub(crate) tire: TireParams,
    pub(crate) aero: Aero,
    pub(crate) actuator: Actuator,
    pub(crate) slope: f64,
    pub(crate) motor: Option<Srm>,
    mass: f64,
    f_z0: f64,
    f_grade: f64,
}

impl Corner {
    /// Composes the corner.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        suspension: Suspension,
        road: Road,
        friction: Burckhardt,
        tire: TireParams,
        aero: Aero,
        actuator: Actuator,
        slope: f64,
        motor: Option<Srm>,
    ) -> Self {
        let mass = suspension.total_mass();
        let f_z0 = mass * G * slope.cos();
        let f_grade = mass * G * slope.sin();
        Self { suspension, road, friction, tire, aero, actuator, slope, motor, mass, f_z0, f_grade }
    }

    /// The vertical structure.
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
    pub fn friction(&self) -> &Burckhardt {
        &self.friction
    }

    /// Tire settings.
    pub fn tire(&self) -> &TireParams {
        &self.tire
    }

    /// Air drag.
    pub fn aero(&self) -> &Aero {
        &self.aero
    }

    /// The hydraulic actuator.
    pub fn actuator(&self) -> &Actuator {
        &self.actuator
    }

    /// α — road slope \[rad\], uphill positive.
    pub fn slope(&self) -> f64 {
        self.slope
    }

    /// The in-wheel SRM, if modelled.
    pub fn motor(&self) -> Option<&Srm> {
        self.motor.as_ref()
    }

    /// M — total translating mass \[kg\].
    pub fn mass(&self) -> f64 {
        self.mass
    }

    /// F_z0 — static tire load \[N\].
    pub fn static_load(&self) -> f64 {
        self.f_z0
    }

    /// The state at the start of a run at speed `v0`: free-rolling wheel, every body in static
    /// equilibrium over the road height at x = 0.
    pub fn initial_state(&mut self, v0: f64) -> State {
        self.road.ensure(0.0);
        let (q0, _) = self.road.sample(0.0);
        State { x: 0.0, v: v0, omega: v0 / self.suspension.car().r_e, vertical: self.suspension.rigid_offset(q0), ..State::default() }
    }

    /// Measurements available to the controllers at state `s` and time `t`.
    #[inline]
    pub fn measure(&self, t: f64, s: &State) -> Measurements {
        let r_e = self.suspension.car().r_e;
        Measurements {
            t,
            v: s.v,
            omega: s.omega,
            slip: slip_ratio(s.v, s.omega * r_e, self.tire.slip_v_min),
            theta: s.theta,
            currents: s.currents,
        }
    }

    /// The derivative: writes `ds` and returns the outputs. Allocation-free and infallible.
    /// Always inlined: where the outputs are unused (the inner RK4 stages) the compiler drops
    /// their computation. It is the motor's derivative followed by [`Corner::mechanics`].
    #[inline(always)]
    pub fn derivative(&self, s: &State, u: &Inputs, ds: &mut State) -> Outputs {
        let motor = match &self.motor {
            Some(m) => m.derivative(
                s.theta,
                s.omega,
                &s.currents,
                &u.phase_switch,
                self.suspension.stator_rotor_offset(&s.vertical),
                &mut ds.currents,
            ),
            None => {
                ds.currents = [0.0; MAX_PHASES];
                MotorOutputs::default()
            }
        };
        self.derivative_rest(s, u, motor, ds)
    }

    /// [`Corner::derivative`] with the motor's electrical evaluation at `s` given: `e`, formed
    /// at the state's angle, speed, currents and the switches of `u`, full or lean (the
    /// multirate integrator's; only its torque and pull factors enter the mechanics). The
    /// mechanics' rates and outputs are [`Corner::derivative`]'s to the bit; the motor's powers,
    /// voltages and stored energy are those `e` carries (zero in a lean one), and the currents'
    /// rates are left at zero (the fast group forms its own).
    #[inline(always)]
    pub(crate) fn derivative_from(&self, s: &State, u: &Inputs, e: &Electrics, ds: &mut State) -> Outputs {
        ds.currents = [0.0; MAX_PHASES];
        let motor = match &self.motor {
            Some(m) => m.outputs(e, s.omega, self.suspension.stator_rotor_offset(&s.vertical)),
            None => MotorOutputs::default(),
        };
        self.derivative_rest(s, u, motor, ds)
    }

    /// What the derivative does after the motor: the energies' rates and [`Corner::mechanics`].
    #[inline(always)]
    fn derivative_rest(&self, s: &State, u: &Inputs, motor: MotorOutputs, ds: &mut State) -> Outputs {
        ds.energy_electrical = motor.power_electrical;
        ds.energy_copper = motor.power_copper;
        ds.energy_mechanical = motor.power_mechanical;
        self.mechanics(s, u, motor, ds)
    }

    /// The mechanical part of the derivative (longitudinal balance, wheel, actuator and the
    /// vertical structure) with the motor's torque and UEMF given in `motor`: writes every rate
    /// of `ds` but the currents and the energies, and returns the outputs.
    #[inline(always)]
    pub fn mechanics(&self, s: &State, u: &Inputs, motor: MotorOutputs, ds: &mut State) -> Outputs {
        let (q, dq_dx) = self.road.sample(s.x);
        let road = RoadInput { z: q, vz: dq_dx * s.v };
        let f_ul_vehicle = self.uemf_on_vehicle(motor.f_ul);
        let mut dvert = [0.0; VERTICAL_LEN];
        let vert = self.suspension.derivative(&s.vertical, road, motor.f_uv, self.tire.load, self.f_z0, &mut dvert);
        ds.vertical = dvert;

        let w = self.wheel(s.v, s.omega, s.hydraulic_torque, vert.f_z, motor.torque, u);
        let (f_roll, f_air, accel) = self.longitudinal(s.v, w.f_x, vert.f_z, f_ul_vehicle, u.hold_speed);
        ds.x = s.v;
        ds.theta = s.omega;
        ds.hydraulic_torque = w.d_hydraulic;
        ds.v = accel;
        ds.omega = w.d_omega;
        Outputs {
            slip: w.slip,
            mu: w.mu,
            f_x: w.f_x,
            f_roll,
            f_air,
            f_ul_vehicle,
            brake_torque: w.brake_torque,
            wheel_torque: w.wheel_torque,
            accel,
            road_z: q,
            vertical: vert,
            motor,
        }
    }

    /// The wheel: slip, tire force and the rotational balance at vehicle speed `v` \[m/s\],
    /// wheel speed `omega` \[rad/s\], hydraulic torque `hydraulic_torque` \[N·m\], normal load
    /// `f_z` \[N\] and motor torque `motor_torque` \[N·m\], with the held inputs `u`.
    #[inline(always)]
    pub fn wheel(&self, v: f64, omega: f64, hydraulic_torque: f64, f_z: f64, motor_torque: f64, u: &Inputs) -> Wheel {
        let slip = self.slip(v, omega);
        let mu = self.friction.mu(slip);
        self.wheel_at(slip, mu, omega, hydraulic_torque, f_z, motor_torque, u)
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

    /// The vehicle's longitudinal balance at speed `v` \[m/s\] with tire force `f_x` \[N\],
    /// normal load `f_z` \[N\] and the longitudinal UEMF on the vehicle `f_ul_vehicle` \[N\]:
    /// (F_roll, F_air, v̇); v̇ = 0 with `hold_speed`.
    #[inline(always)]
    pub fn longitudinal(&self, v: f64, f_x: f64, f_z: f64, f_ul_vehicle: f64, hold_speed: bool) -> (f64, f64, f64) {
        let f_roll = self.tire.rolling_resistance * f_z * fclamp(v / self.tire.rolling_v_eps, -1.0, 1.0);
        let f_air = 0.5 * self.aero.rho * self.aero.cd * self.aero.area * v * v.abs();
        let accel = if hold_speed { 0.0 } else { (f_x - f_roll - f_air - self.f_grade + f_ul_vehicle) / self.mass };
        (f_roll, f_air, accel)
    }

    /// F_roll + F_air + M g sin α at speed `v` \[m/s\] and the static load F_z0 \[N\]: the road
    /// load a drive holds at that speed ([`Corner::longitudinal`]'s resistances).
    pub fn road_load(&self, v: f64) -> f64 {
        let (f_roll, f_air, _) = self.longitudinal(v, 0.0, self.f_z0, 0.0, true);
        f_roll + f_air + self.f_grade
    }

    /// The longitudinal UEMF that acts on the vehicle: F_ul in the `paper` path, 0 otherwise.
    #[inline(always)]
    pub fn uemf_on_vehicle(&self, f_ul: f64) -> f64 {
        match &self.motor {
            Some(m) if m.longitudinal == LongitudinalUemf::Paper => f_ul,
            _ => 0.0,
        }
    }

    /// With an ideal actuator (τ = 0) the hydraulic torque follows the command at once: sets
    /// `T_hyd = T_cmd` at the start of a step (a lagging actuator integrates instead).
    #[inline]
    pub fn apply_ideal_actuator(&self, s: &mut State, u: &Inputs) {
        if self.actuator.tau == 0.0 {
            s.hydraulic_torque = u.brake_torque_cmd;
        }
    }

    /// The diodes of the half bridges block a reverse current: a step that ends a
    /// demagnetisation overshoots zero by at most one step's decay, which is removed here.
    #[inline]
    pub fn clamp_diodes(&self, s: &mut State) {
        for i in s.currents.iter_mut() {
            *i = i.max(0.0);
        }
    }

    /// The bound of every state in vector order, past which it counts as diverged.
    pub fn state_limits(&self) -> [f64; STATE_LEN] {
        let vars = self.suspension.state_vars();
        std::array::from_fn(|i| if i < HEAD_LEN { State::HEAD_VARS[i].limit } else { vars.get(i - HEAD_LEN).map_or(0.0, |v| v.limit) })
    }

    /// The checks after a step that ended at `t` \[s\] in state `next` (flat vector `x`, bounds
    /// `limits` from [`Corner::state_limits`]): the air gap first (a closing gap is the physical
    /// cause of any blow-up that follows), then every state for divergence.
    #[inline]
    pub fn check_step(&self, t: f64, next: &State, x: &[f64; STATE_LEN], limits: &[f64; STATE_LEN]) -> Result<()> {
        if let Some(motor) = &self.motor {
            let (ex, ey) = motor.eccentricities(self.suspension.stator_rotor_offset(&next.vertical));
            for (axis, e) in [("y", ey), ("x", ex)] {
                if e.abs() >= motor.air_gap {
                    return Err(Error::AirGapClosed { t, axis, eccentricity: e, air_gap: motor.air_gap });
                }
            }
        }
        // Branch-free check (NaN fails `<=`); the offending state is looked up only on failure.
        let mut ok = true;
        for i in 0..STATE_LEN {
            ok &= x[i].abs() <= limits[i];
        }
        if ok {
            return Ok(());
        }
        let i = (0..STATE_LEN).find(|&i| x[i].is_nan() || x[i].abs() > limits[i]).unwrap_or(0);
        let state = if i < HEAD_LEN { State::HEAD_VARS[i].name } else { self.suspension.state_vars()[i - HEAD_LEN].name };
        Err(Error::Diverged { t, state, value: x[i], limit: limits[i] })
    }
}

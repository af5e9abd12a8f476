//! The hydraulic brake: its actuator and its controllers (the slip-tracking PID of paper Eq. 17,
//! a constant torque, an external command).
//!
//! # Slip-tracking PID (paper Eq. 17, signed as in E17)
//!
//! ```text
//! e_k   = λ_k − λ*
//! d_k   = d_{k−1} + T_s/(T_f + T_s) · ((e_k − e_{k−1})/T_s − d_{k−1})     (filtered derivative)
//! T_k   = clamp(T_{k−1} + g(v_k) · [K_P (e_k − e_{k−1}) + K_I T_s e_k + K_D (d_k − d_{k−1})], −T_max, 0)
//! ```
//!
//! This is Eq. (17) in incremental (velocity) form: with `g ≡ 1` and no saturation,
//! `T_k = K_P e_k + K_I Σ e_j T_s + K_D d_k` exactly. `T` is the signed wheel torque (negative
//! brakes) in `J ω̇ = T_wheel − R_e F_x`: too much slip (`e > 0`) raises `T` towards zero, so
//! positive gains stabilise. Clamping the accumulated output is the anti-windup. `g(v) = 1` gives
//! the paper's constant gains; below `gain_rolloff_speed` v_g, `g(v) = v / v_g`, which keeps the
//! loop gain bounded at low speed, where the slip dynamics speed up like `1/v`; the incremental
//! form keeps the accumulated torque when `g` changes. Below `handover_speed` the ABS hands over to plain
//! braking: the command is held at its last value (E21).
//!
//! # Hydraulic actuator
//!
//! A first-order lag `τ Ṫ_hyd = T_cmd − T_hyd` (a plant state, integrated with the vehicle). The
//! torque it applies to the wheel is a friction torque that opposes rotation:
//! `T_brake = T_hyd · clamp(ω/ω_ε, −1, 1)` with `T_hyd ≤ 0`, so a locked wheel stays locked
//! instead of spinning backwards.

use serde::{Deserialize, Serialize};

use super::{Controller, Measurements};
use crate::error::Result;
use crate::params::check;

/// The hydraulic brake actuator (docs/MODEL.md §0.2: τ = 10 ms, |T| ≤ 3000 N·m).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Actuator {
    /// τ — first-order lag time constant \[s\]; 0 makes the actuator ideal. Assumption (default: 0.01).
    pub tau: f64,
    /// T_max — largest brake torque magnitude \[N·m\]. Assumption (default: 3000).
    pub torque_max: f64,
}

impl Default for Actuator {
    fn default() -> Self {
        Self { tau: 0.01, torque_max: 3000.0 }
    }
}

impl Actuator {
    /// Validates; errors named under `prefix`.
    pub fn validate(&self, prefix: &str) -> Result<()> {
        let Self { tau, torque_max } = *self;
        check(&format!("{prefix}.tau"), tau)?;
        check(&format!("{prefix}.torque_max"), torque_max)
    }
}

/// Gains and settings of the slip PID (paper Eq. 17).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SlipPidParams {
    /// K_P — proportional gain \[N·m per unit slip\]. Tuned, docs/MODEL.md.
    pub kp: f64,
    /// K_I — integral gain \[N·m/s per unit slip\]. Tuned, docs/MODEL.md.
    pub ki: f64,
    /// K_D — derivative gain \[N·m·s per unit slip\]. Tuned, docs/MODEL.md.
    pub kd: f64,
    /// T_f — derivative filter time constant \[s\].
    pub derivative_filter: f64,
    /// T_s — sample period \[s\]. docs/MODEL.md §0.2 (default: 0.001).
    pub sample_period: f64,
    /// λ* — target slip \[–\]; `None` takes the surface preset's λ* (paper Table 1).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub target_slip: Option<f64>,
    /// Speed below which the ABS hands over to plain braking (command held) \[m/s\].
    pub handover_speed: f64,
    /// v_g — below this speed the gains are scaled by v / v_g, which keeps the loop gain bounded
    /// as the slip dynamics speed up like 1/v; 0 keeps the paper's constant gains \[m/s\].
    pub gain_rolloff_speed: f64,
    /// Pre-fill at the brake onset \[–\]: the accumulated output starts at this fraction of the
    /// feed-forward torque T_ff = μ(λ*) F_z0 R_e (the torque that holds the target slip on the
    /// surface in use, at the static load), and the first sample adds no proportional kick; 0
    /// starts Eq. (17) from zero, as before the pre-fill existed. Tuned, docs/MODEL.md §6: the
    /// 20 % above T_ff spins the wheel down to the target slip (default: 1.2).
    pub prefill: f64,
    /// t_b — for this long after the onset the command carries a second prefill·T_ff on top, a
    /// pulse that fills the lagging actuator fast (about τ ln 2 to reach the pre-fill torque with
    /// the default τ = 10 ms, then the slip's spin-down) \[s\]. Tuned, docs/MODEL.md §6
    /// (default: 0.012).
    pub prefill_boost_s: f64,
}

impl Default for SlipPidParams {
    fn default() -> Self {
        Self {
            kp: 10_000.0,
            ki: 2.0e5,
            kd: 0.0,
            derivative_filter: 0.005,
            sample_period: 0.001,
            target_slip: None,
            handover_speed: 0.5,
            gain_rolloff_speed: 5.0,
            prefill: 1.2,
            prefill_boost_s: 0.012,
        }
    }
}

impl SlipPidParams {
    /// Validates; errors named under `prefix`.
    pub fn validate(&self, prefix: &str) -> Result<()> {
        let Self {
            kp,
            ki,
            kd,
            derivative_filter,
            sample_period,
            target_slip,
            handover_speed,
            gain_rolloff_speed,
            prefill,
            prefill_boost_s,
        } = *self;
        for (key, value) in [
            ("kp", kp),
            ("ki", ki),
            ("kd", kd),
            ("derivative_filter", derivative_filter),
            ("sample_period", sample_period),
            ("handover_speed", handover_speed),
            ("gain_rolloff_speed", gain_rolloff_speed),
            ("prefill", prefill),
            ("prefill_boost_s", prefill_boost_s),
        ] {
            check(&format!("{prefix}.{key}"), value)?;
        }
        match target_slip {
            Some(l) => check(&format!("{prefix}.target_slip"), l),
            None => Ok(()),
        }
    }
}

/// The brake controller of a scenario.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum BrakeControllerSpec {
    /// No hydraulic braking.
    None,
    /// Open-loop constant brake torque from the brake onset (e.g. locked-wheel braking).
    Constant {
        /// |T| — brake torque magnitude \[N·m\] (clamped to the actuator limit) (default: 3000,
        /// the actuator's limit: a locked-wheel stop).
        #[serde(default = "default_constant_torque")]
        torque: f64,
    },
    /// Slip-tracking PID ABS (paper Eq. 17).
    AbsPid(SlipPidParams),
    /// Open-loop braking in proportion to each wheel's tyre load, the ideal brake distribution:
    /// every wheel commands `z F_z R_e` (clamped to the actuator's limit) from its own load
    /// `F_z` as it moves, so that every tyre asks the same friction `z` of the road whatever the
    /// load transfer (docs/MODEL.md §6).
    LoadProportional {
        /// z — the braking rate, the deceleration demanded over g \[–\] (default: 0.5).
        #[serde(default = "default_braking_rate")]
        braking_rate: f64,
    },
    /// The command comes from outside, through the stepping API's input `brake_torque_cmd`
    /// (co-simulation, a controller under test), applied at every step from the brake onset.
    External,
}

fn default_constant_torque() -> f64 {
    3000.0
}

fn default_braking_rate() -> f64 {
    0.5
}

impl Default for BrakeControllerSpec {
    fn default() -> Self {
        BrakeControllerSpec::AbsPid(SlipPidParams::default())
    }
}

/// Slip PID state (paper Eq. 17), in incremental (velocity) form.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlipPid {
    p: SlipPidParams,
    target: f64,
    torque_max: f64,
    feedforward: f64,
    prev_error: f64,
    deriv: f64,
    started: bool,
    samples: u64,
    output: f64,
}

impl SlipPid {
    /// A PID tracking `target` slip with output limit `torque_max` \[N·m\] and feed-forward
    /// torque `feedforward` = μ(λ*) F_z0 R_e \[N·m\] (a magnitude, for the pre-fill).
    pub fn new(p: SlipPidParams, target: f64, torque_max: f64, feedforward: f64) -> Self {
        Self { p, target, torque_max, feedforward, prev_error: 0.0, deriv: 0.0, started: false, samples: 0, output: 0.0 }
    }

    /// The target slip λ*.
    pub fn target(&self) -> f64 {
        self.target
    }

    /// Whether the ABS is active at speed `v` (above the hand-over speed).
    pub fn active(&self, v: f64) -> bool {
        v >= self.p.handover_speed
    }
}

impl Controller for SlipPid {
    type Command = f64;

    fn sample(&mut self, m: &Measurements, command: &mut f64) {
        if !self.active(m.v) {
            *command = self.output;
            return;
        }
        let ts = self.p.sample_period;
        let e = m.slip - self.target;
        let prefill = self.p.prefill * self.feedforward;
        if !self.started && prefill > 0.0 {
            // Pre-fill: start at the feed-forward torque, with no proportional kick.
            self.output = -prefill.min(self.torque_max);
            self.prev_error = e;
        }
        // Without pre-fill the first sample starts from e_{-1} = 0 and T_{-1} = 0, which makes
        // the incremental form equal to the positional form of Eq. (17) from the very first sample.
        let de = if self.started { (e - self.prev_error) / ts } else { 0.0 };
        let deriv = self.deriv + ts / (self.p.derivative_filter + ts) * (de - self.deriv);
        let g = if m.v < self.p.gain_rolloff_speed { m.v / self.p.gain_rolloff_speed } else { 1.0 };
        let increment = g * (self.p.kp * (e - self.prev_error) + self.p.ki * ts * e + self.p.kd * (deriv - self.deriv));
        // Clamping the accumulated output is the anti-windup of the incremental form.
        self.output = (self.output + increment).clamp(-self.torque_max, 0.0);
        self.prev_error = e;
        self.deriv = deriv;
        self.started = true;
        // The pre-fill pulse on the command (not on the accumulated output).
        let boost = if (self.samples as f64) * ts < self.p.prefill_boost_s - 0.5 * ts { -prefill } else { 0.0 };
        self.samples += 1;
        *command = (self.output + boost).clamp(-self.torque_max, 0.0);
    }
}

/// Open-loop constant brake command.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConstantBrake {
    /// Signed command \[N·m\], ≤ 0.
    pub command: f64,
}

impl Controller for ConstantBrake {
    type Command = f64;

    fn sample(&mut self, _m: &Measurements, command: &mut f64) {
        *command = self.command;
    }
}

/// Load-proportional braking (the ideal distribution): the command `−z F_z R_e`, clamped to
/// the actuator's limit, from the wheel's tyre load `F_z` that the run writes into it before
/// each sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoadProportionalBrake {
    /// z — the braking rate \[–\].
    pub rate: f64,
    /// R_e — the effective rolling radius \[m\].
    pub r_e: f64,
    /// T_max — the actuator's limit \[N·m\].
    pub torque_max: f64,
    /// F_z — the tyre load at the sample \[N\].
    pub load: f64,
}

impl Controller for LoadProportionalBrake {
    type Command = f64;

    fn sample(&mut self, _m: &Measurements, command: &mut f64) {
        *command = -(self.rate * self.load * self.r_e).clamp(0.0, self.torque_max);
    }
}

/// A built brake controller.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BrakeController {
    /// No hydraulic brake.
    None,
    /// Open loop.
    Constant(ConstantBrake),
    /// ABS.
    AbsPid(SlipPid),
    /// In proportion to the tyre load.
    LoadProportional(LoadProportionalBrake),
    /// An external command, written into it between steps by the stepping API.
    External(ConstantBrake),
}

impl Controller for BrakeController {
    type Command = f64;

    fn sample(&mut self, m: &Measurements, command: &mut f64) {
        match self {
            BrakeController::None => *command = 0.0,
            BrakeController::Constant(c) => c.sample(m, command),
            BrakeController::AbsPid(c) => c.sample(m, command),
            BrakeController::LoadProportional(c) => c.sample(m, command),
            BrakeController::External(c) => c.sample(m, command),
        }
    }
}

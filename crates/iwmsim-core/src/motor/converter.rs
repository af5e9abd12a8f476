//! The asymmetric half-bridge converter and current chopping control (paper §3.3).

use serde::{Deserialize, Serialize};

use super::{N_PHASES, phase_angles};
use crate::error::{Result, check, invalid};
use crate::units::deg_to_rad;

/// State of one half bridge.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum PhaseSwitch {
    /// Both switches off: −V_dc through the diodes while current flows, open at zero current.
    #[default]
    Off,
    /// Both switches on: +V_dc.
    On,
    /// One switch on: 0 V.
    Freewheel,
}

/// What the converter does when the current rises above the band.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Chopping {
    /// Both switches off: −V_dc (paper's current chopping; default).
    Hard,
    /// One switch off: 0 V, the current freewheels.
    Soft,
}

/// Current chopping control (paper §3.3).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ChoppingParams {
    /// θ_on — turn-on angle \[deg\], 0° unaligned. Paper §3.3 (default: 28).
    pub theta_on_deg: f64,
    /// θ_off — turn-off angle \[deg\]. Paper §3.3 (default: 60).
    pub theta_off_deg: f64,
    /// i_ref — chopping current limit \[A\]. Paper §3.3 (default: 23).
    pub current_limit: f64,
    /// Full width of the hysteresis band around i_ref \[A\]. docs/MODEL.md §0.2 (default: 1, i.e. ±0.5).
    pub hysteresis_band: f64,
    /// Hard (−V_dc) or soft (0 V) chopping (default: hard).
    pub mode: Chopping,
    /// Sample period of the chopping controller \[s\]; a whole multiple of simulation.dt
    /// (default: 1e-5, 100 kHz).
    pub sample_period: f64,
    /// Wheel surface speed ω R_e below which the motor stops exciting \[m/s\], the regenerative
    /// cut-off of a production drive (≈ 5 km/h): near standstill the SRM's braking torque is a
    /// disturbance the slip PID, whose gains roll off at low speed, cannot reject, and it
    /// locks the wheel (docs/MODEL.md) (default: 1.5).
    pub cutoff_speed: f64,
}

impl Default for ChoppingParams {
    fn default() -> Self {
        Self {
            theta_on_deg: 28.0,
            theta_off_deg: 60.0,
            current_limit: 23.0,
            hysteresis_band: 1.0,
            mode: Chopping::Hard,
            sample_period: 1e-5,
            cutoff_speed: 1.5,
        }
    }
}

impl ChoppingParams {
    /// Validates; errors named under `prefix`.
    pub fn validate(&self, prefix: &str) -> Result<()> {
        let Self { theta_on_deg, theta_off_deg, current_limit, hysteresis_band, mode: _, sample_period, cutoff_speed } = *self;
        let key = |k: &str| format!("{prefix}.{k}");
        check(&key("theta_on_deg"), theta_on_deg)?;
        if !(theta_off_deg.is_finite() && theta_off_deg > theta_on_deg && theta_off_deg <= 60.0) {
            return Err(invalid(
                &key("theta_off_deg"),
                theta_off_deg,
                format!("a number in ({theta_on_deg}, 60] deg (after theta_on_deg)"),
            ));
        }
        check(&key("current_limit"), current_limit)?;
        let band_max = current_limit.max(1e-9);
        if !(hysteresis_band.is_finite() && (0.0..=band_max).contains(&hysteresis_band)) {
            return Err(invalid(
                &key("hysteresis_band"),
                hysteresis_band,
                format!("a finite number in [0, {band_max}] A (at most current_limit)"),
            ));
        }
        check(&key("sample_period"), sample_period)?;
        check(&key("cutoff_speed"), cutoff_speed)
    }
}

/// Current chopping control with θ_on/θ_off (paper §3.3): each phase is excited inside its
/// conduction window `[θ_on, θ_off)`, held in a hysteresis band around i_ref by switching
/// between +V_dc and −V_dc (hard) or 0 V (soft), and demagnetised (both switches off) outside it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CurrentChopper {
    p: ChoppingParams,
    theta_on: f64,
    theta_off: f64,
    initial_angle: f64,
    cutoff_omega: f64,
    state: [PhaseSwitch; N_PHASES],
}

impl CurrentChopper {
    /// A chopper for a machine with initial angle `initial_angle` \[rad\] on a wheel of radius
    /// `r_e` \[m\].
    pub fn new(p: ChoppingParams, initial_angle: f64, r_e: f64) -> Self {
        Self {
            p,
            theta_on: deg_to_rad(p.theta_on_deg),
            theta_off: deg_to_rad(p.theta_off_deg),
            initial_angle,
            cutoff_omega: p.cutoff_speed / r_e,
            state: [PhaseSwitch::Off; N_PHASES],
        }
    }

    /// The same chopper with the regenerative cut-off disabled (it excites at every speed), for
    /// the constant-speed characteristics.
    pub fn without_cutoff(mut self) -> Self {
        self.cutoff_omega = 0.0;
        self
    }

    /// Moves the conduction window and the current limit to those of `p` (already validated),
    /// keeping the switch states: the stepping API's overrides.
    pub fn set_window(&mut self, p: &ChoppingParams) {
        self.p.theta_on_deg = p.theta_on_deg;
        self.p.theta_off_deg = p.theta_off_deg;
        self.p.current_limit = p.current_limit;
        self.theta_on = deg_to_rad(p.theta_on_deg);
        self.theta_off = deg_to_rad(p.theta_off_deg);
    }

    /// One decision for rotor angle `theta`, speed `omega` and phase currents `currents`.
    #[inline]
    pub fn decide(&mut self, theta: f64, omega: f64, currents: &[f64; N_PHASES]) -> [PhaseSwitch; N_PHASES] {
        let angles = phase_angles(theta + self.initial_angle);
        let active = omega > self.cutoff_omega;
        let hi = self.p.current_limit + 0.5 * self.p.hysteresis_band;
        let lo = self.p.current_limit - 0.5 * self.p.hysteresis_band;
        let chop = match self.p.mode {
            Chopping::Hard => PhaseSwitch::Off,
            Chopping::Soft => PhaseSwitch::Freewheel,
        };
        for k in 0..N_PHASES {
            let in_window = angles[k] >= self.theta_on && angles[k] < self.theta_off;
            self.state[k] = if !active || !in_window {
                PhaseSwitch::Off
            } else if currents[k] >= hi {
                chop
            } else if currents[k] <= lo {
                PhaseSwitch::On
            } else {
                self.state[k]
            };
        }
        self.state
    }
}

//! The asymmetric half-bridge converter and current chopping control (paper §3.3).

use serde::{Deserialize, Serialize};

use super::{MAX_PHASES, Topology};
use crate::control::Sampled;
use crate::error::Result;
use crate::params::{check, invalid};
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
    /// θ_on — turn-on angle \[deg\] of rotor angle, 0° unaligned. Paper §3.3: 28 of the 8/6
    /// machine's 60° pole pitch; unset, that electrical angle on the machine's pitch,
    /// 28°·(360°/N_r)/60° (default: unset).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub theta_on_deg: Option<f64>,
    /// θ_off — turn-off angle \[deg\]. Paper §3.3: 60, the aligned-to-unaligned end of the
    /// pitch; unset, the machine's pitch 360°/N_r (default: unset).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub theta_off_deg: Option<f64>,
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
            theta_on_deg: None,
            theta_off_deg: None,
            current_limit: 23.0,
            hysteresis_band: 1.0,
            mode: Chopping::Hard,
            sample_period: 1e-5,
            cutoff_speed: 1.5,
        }
    }
}

/// An error about a chopper setting `motor.control.<name>` renamed to the stepping API's input
/// `inputs.<name>` that overrides it.
pub(crate) fn as_input_error(e: crate::Error) -> crate::Error {
    match e {
        crate::Error::InvalidParameter { name, value, unit, expected } => {
            crate::Error::InvalidParameter { name: name.replace("motor.control.", "inputs."), value, unit, expected }
        }
        other => other,
    }
}

impl ChoppingParams {
    /// Validates for a machine of topology `topology`; errors named under `prefix`.
    pub fn validate(&self, prefix: &str, topology: &Topology) -> Result<()> {
        let Self { theta_on_deg: _, theta_off_deg: _, current_limit, hysteresis_band, mode: _, sample_period, cutoff_speed } = *self;
        let key = |k: &str| format!("{prefix}.{k}");
        let pitch = topology.pole_pitch_deg();
        let (on, off) = self.window_deg(topology);
        if !(on.is_finite() && (0.0..pitch).contains(&on)) {
            return Err(invalid(
                &key("theta_on_deg"),
                on,
                format!(
                    "a number in [0, {pitch}) deg, inside the {pitch}° rotor pole pitch of the {}/{} machine",
                    topology.stator_poles, topology.rotor_poles
                ),
            ));
        }
        if !(off.is_finite() && off > on && off <= pitch) {
            return Err(invalid(
                &key("theta_off_deg"),
                off,
                format!(
                    "a number in ({on}, {pitch}] deg (after theta_on_deg, at most the {pitch}° rotor pole pitch of the {}/{} machine)",
                    topology.stator_poles, topology.rotor_poles
                ),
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

    /// Checks one chopper override of the stepping API alone, against the rules that hold
    /// whatever the other two are (θ_on in \[0, pitch), θ_off in (0, pitch], i_ref as the
    /// parameter): `name` is `theta_on_deg`, `theta_off_deg` or `current_limit`, errors named
    /// `inputs.<name>`. That θ_off follows θ_on is checked when the inputs take effect, since a
    /// master may move the window one angle at a time.
    pub fn check_input(name: &str, value: f64, topology: &Topology) -> Result<()> {
        let pitch = topology.pole_pitch_deg();
        let (ok, expected) = match name {
            "theta_on_deg" => {
                ((0.0..pitch).contains(&value), format!("a number in [0, {pitch}) deg, inside the {pitch}° rotor pole pitch"))
            }
            "theta_off_deg" => {
                (value > 0.0 && value <= pitch, format!("a number in (0, {pitch}] deg, inside the {pitch}° rotor pole pitch"))
            }
            _ => return check(&format!("motor.control.{name}"), value).map_err(as_input_error),
        };
        if ok { Ok(()) } else { Err(invalid(&format!("inputs.{name}"), value, expected)) }
    }

    /// (θ_on, θ_off) \[deg\]: the given angles, or the paper's window scaled to the machine's
    /// pole pitch ([`Topology::default_window_deg`]).
    pub fn window_deg(&self, topology: &Topology) -> (f64, f64) {
        let (on, off) = topology.default_window_deg();
        (self.theta_on_deg.unwrap_or(on), self.theta_off_deg.unwrap_or(off))
    }

    /// (θ_on, θ_off) \[rad\] ([`ChoppingParams::window_deg`]).
    pub fn window(&self, topology: &Topology) -> (f64, f64) {
        let (on, off) = self.window_deg(topology);
        (deg_to_rad(on), deg_to_rad(off))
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
    /// The regenerative cut-off ω_c = v_c / R_e \[rad/s\], which [`CurrentChopper::configure`]
    /// applies to a generating command and lifts for a motoring one.
    regen_cutoff_omega: f64,
    topology: Topology,
    state: [PhaseSwitch; MAX_PHASES],
}

impl CurrentChopper {
    /// A chopper for a machine of topology `topology` with initial angle `initial_angle`
    /// \[rad\] on a wheel of radius `r_e` \[m\].
    pub fn new(p: ChoppingParams, topology: Topology, initial_angle: f64, r_e: f64) -> Self {
        let (theta_on, theta_off) = normalised_window(p.window(&topology), topology.pole_pitch);
        let cutoff_omega = p.cutoff_speed / r_e;
        Self {
            p,
            theta_on,
            theta_off,
            initial_angle,
            cutoff_omega,
            regen_cutoff_omega: cutoff_omega,
            topology,
            state: [PhaseSwitch::Off; MAX_PHASES],
        }
    }

    /// The same chopper with the regenerative cut-off disabled (it excites at every speed), for
    /// the constant-speed characteristics.
    pub fn without_cutoff(mut self) -> Self {
        self.cutoff_omega = 0.0;
        self.regen_cutoff_omega = 0.0;
        self
    }

    /// Moves the conduction window and the current limit to those of `p` (already validated),
    /// keeping the switch states: the stepping API's overrides.
    pub fn set_window(&mut self, p: &ChoppingParams) {
        self.p.theta_on_deg = p.theta_on_deg;
        self.p.theta_off_deg = p.theta_off_deg;
        self.p.current_limit = p.current_limit;
        (self.theta_on, self.theta_off) = normalised_window(p.window(&self.topology), self.topology.pole_pitch);
    }

    /// Moves the conduction window, the current limit and the hysteresis band to those of `p`
    /// (already checked; θ_on may be negative, before the unaligned position, as a motoring
    /// window's is): the drive controller's command to the chopper at each of its samples.
    /// The regenerative cut-off is a braking rule: a `motoring` command excites at every speed,
    /// standstill included (a car must be able to pull away), a generating one stops below it.
    pub fn configure(&mut self, p: &ChoppingParams, motoring: bool) {
        self.set_window(p);
        self.p.hysteresis_band = p.hysteresis_band;
        self.cutoff_omega = if motoring { f64::NEG_INFINITY } else { self.regen_cutoff_omega };
    }

    /// The machine's topology.
    pub fn topology(&self) -> &Topology {
        &self.topology
    }

    /// One decision for rotor angle `theta`, speed `omega` and phase currents `currents`.
    #[inline(always)]
    pub fn decide(&mut self, theta: f64, omega: f64, currents: &[f64; MAX_PHASES]) -> [PhaseSwitch; MAX_PHASES] {
        match self.topology.phases {
            3 => self.decide_m::<3>(theta, omega, currents),
            4 => self.decide_m::<4>(theta, omega, currents),
            5 => self.decide_m::<5>(theta, omega, currents),
            _ => self.decide_m::<MAX_PHASES>(theta, omega, currents),
        }
    }

    /// [`CurrentChopper::decide`] for a machine of `M` phases (the topology's phase count, 3 to
    /// [`MAX_PHASES`]), so the lanes unroll.
    #[inline(always)]
    pub(crate) fn decide_m<const M: usize>(&mut self, theta: f64, omega: f64, currents: &[f64; MAX_PHASES]) -> [PhaseSwitch; MAX_PHASES] {
        self.decide_at::<M>(&self.topology.phase_angles_m::<M>(theta + self.initial_angle), omega, currents)
    }

    /// [`CurrentChopper::decide_m`] with the phases' electrical positions `angles` already known
    /// ([`Topology::phase_angles_m`] at the rotor angle plus the initial angle).
    #[inline(always)]
    pub(crate) fn decide_at<const M: usize>(
        &mut self,
        angles: &[f64; MAX_PHASES],
        omega: f64,
        currents: &[f64; MAX_PHASES],
    ) -> [PhaseSwitch; MAX_PHASES] {
        let active = omega > self.cutoff_omega;
        let hi = self.p.current_limit + 0.5 * self.p.hysteresis_band;
        let lo = self.p.current_limit - 0.5 * self.p.hysteresis_band;
        let chop = match self.p.mode {
            Chopping::Hard => PhaseSwitch::Off,
            Chopping::Soft => PhaseSwitch::Freewheel,
        };
        for k in 0..M {
            let in_window = in_window(angles[k], self.theta_on, self.theta_off, self.topology.pole_pitch);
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

impl Sampled<CurrentChopper> {
    /// Samples at `step` (counted from the start of the window) if a sample is due: the switches
    /// for rotor angle `theta` \[rad\], wheel speed `omega` \[rad/s\] and phase currents
    /// `currents` \[A\] into `switches` (held in between).
    #[inline(always)]
    pub fn tick(&mut self, step: u64, theta: f64, omega: f64, currents: &[f64; MAX_PHASES], switches: &mut [PhaseSwitch; MAX_PHASES]) {
        if self.due(step) {
            *switches = self.controller.decide(theta, omega, currents);
        }
    }

    /// [`Sampled::tick`] with [`CurrentChopper::decide_at`]: the multirate integrator's
    /// sub-step, whose phase count is a constant and whose phase angles `angles` the motor's
    /// evaluation has formed (the chopper and the motor share the initial angle and topology).
    #[inline(always)]
    pub(crate) fn tick_at<const M: usize>(
        &mut self,
        step: u64,
        angles: &[f64; MAX_PHASES],
        omega: f64,
        currents: &[f64; MAX_PHASES],
        switches: &mut [PhaseSwitch; MAX_PHASES],
    ) {
        if self.due(step) {
            *switches = self.controller.decide_at::<M>(angles, omega, currents);
        }
    }
}

/// A conduction window (θ_on, θ_off) \[rad\] with θ_on moved into \[0, α_r) (θ_off by the same
/// pitch α_r `pitch`): a motoring window that opens before the unaligned position (θ_on < 0)
/// becomes one that runs past the end of the pitch. A window already in \[0, α_r) is unchanged.
pub fn normalised_window((on, off): (f64, f64), pitch: f64) -> (f64, f64) {
    if on < 0.0 { (on + pitch, off + pitch) } else { (on, off) }
}

/// Whether the electrical position `angle` \[rad\], in \[0, α_r), lies inside the normalised
/// window \[`on`, `off`) ([`normalised_window`]) of a machine of pole pitch α_r `pitch`: inside
/// it, or inside it one pitch on (a window that runs past the end of the pitch wraps round to
/// its start). For a window inside \[0, α_r] the second test is always false.
#[inline(always)]
pub fn in_window(angle: f64, on: f64, off: f64, pitch: f64) -> bool {
    (angle >= on && angle < off) || (angle + pitch >= on && angle + pitch < off)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Scenario;

    /// The multirate sub-step hands the chopper the phase angles the motor formed
    /// ([`CurrentChopper::decide_at`]) instead of letting it form its own
    /// ([`CurrentChopper::decide`]). That is exact only while the two share the topology and the
    /// initial angle: over two revolutions of an `M`-phase machine turned by θ_0 = 7.3°, with
    /// currents that cross the hysteresis band, both choppers take every decision alike, and
    /// they do take each kind (on, chop, hold) somewhere.
    fn shared_angles_decide_alike<const M: usize>(stator_poles: u32, rotor_poles: u32) {
        let mut s = Scenario::default();
        s.motor.srm.stator_poles = stator_poles;
        s.motor.srm.rotor_poles = rotor_poles;
        s.motor.srm.initial_angle_deg = 7.3;
        s.motor.allow_unstable = true; // only built, never run: the 6/4 machine's UEMF is too stiff
        let sim = s.build().unwrap();
        let srm = sim.corners()[0].machine().and_then(|m| m.srm()).unwrap();
        assert_eq!(srm.topology.phases, M);
        let Some(crate::motor::MachineControl::Srm(control)) = sim.machine_control(0) else { panic!("an SRM has its chopper") };
        let mut own = control.chopper.controller;
        let mut shared = own;
        let limit = own.p.current_limit;
        let mut seen = [false; 3];
        for j in 0..1440 {
            let theta = j as f64 * std::f64::consts::TAU / 720.0 + 1e-4;
            let mut currents = [0.0; MAX_PHASES];
            for (k, i) in currents.iter_mut().enumerate().take(M) {
                *i = limit + 3.0 * ((j * (k + 1)) as f64 * 0.37).sin();
            }
            let a = own.decide(theta, 50.0, &currents);
            let angles = srm.topology.phase_angles_m::<M>(theta + srm.initial_angle);
            let b = shared.decide_at::<M>(&angles, 50.0, &currents);
            assert_eq!(a, b, "{stator_poles}/{rotor_poles} at θ = {theta} rad");
            for (k, sw) in a.iter().enumerate().take(M) {
                let hi = currents[k] >= limit + 0.5 * own.p.hysteresis_band;
                match sw {
                    PhaseSwitch::On => seen[0] = true,
                    PhaseSwitch::Off if hi => seen[1] = true,
                    PhaseSwitch::Freewheel => seen[1] = true,
                    _ => seen[2] = true,
                }
            }
        }
        assert_eq!(seen, [true; 3], "{stator_poles}/{rotor_poles}: not every kind of decision was taken");
    }

    #[test]
    fn the_motors_phase_angles_are_the_choppers() {
        shared_angles_decide_alike::<3>(6, 4);
        shared_angles_decide_alike::<4>(8, 6);
        shared_angles_decide_alike::<5>(10, 8);
        shared_angles_decide_alike::<3>(12, 8);
    }
}

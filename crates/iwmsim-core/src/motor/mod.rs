//! The in-wheel machines behind one interface: an enum of machines ([`Machine`]), each with its
//! state (slots of the corner's state), its command (held over a step, [`MachineCommand`]), its
//! controller ([`MachineControl`]) and its fast step (the multirate integrator's sub-step,
//! `crate::sim::multirate`).
//!
//! - [`srm`]: the paper's switched reluctance motor, with its magnetics, converter and current
//!   chopping, drive map and unbalanced electromagnetic force (`motor.kind = "srm"`, the default);
//! - [`map`]: a torque map with a first-order lag and no electrics (`motor.kind = "map"`), the
//!   fast machine for vehicle studies.
//!
//! The rest of the core sees a machine only through this module: its torque on the wheel, its
//! rates, its outputs, and (the SRM's) the pull factors of the UEMF and the air gap.
//!
//! # State
//!
//! A corner keeps [`MACHINE_SLOTS`] machine slots and three energy integrals (electrical,
//! copper, mechanical). The SRM's slots are its phase currents i_1..i_m (the lanes past its phase
//! count stay zero); the map machine's first slot is its torque T_m, the others stay zero.

pub mod map;
pub mod srm;

pub use map::{MapCommand, MapMachine, MapParams};

use serde::{Deserialize, Serialize};

use crate::control::{DriveGains, Sampled, TorqueEnvelope, TractionGains};
use crate::error::Result;
use crate::params::{check, invalid};
use srm::{AnglePoint, ChoppingParams, CurrentChopper, Eccentricity, LongitudinalUemf, MAX_PHASES, PhaseSwitch, Srm, SrmDrive, SrmParams};

/// The number of machine state slots of a corner (the SRM's largest phase count).
pub const MACHINE_SLOTS: usize = MAX_PHASES;

/// Which machine a corner has.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MachineKind {
    /// The switched reluctance motor of the paper, with its electrics (default).
    #[default]
    Srm,
    /// A torque map with a first-order lag, no electrics ([`map`]).
    Map,
}

impl MachineKind {
    /// Lower-case name, as in a scenario file.
    pub fn as_str(self) -> &'static str {
        match self {
            MachineKind::Srm => "srm",
            MachineKind::Map => "map",
        }
    }
}

/// How the motor is used outside braking.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MotorMode {
    /// The motor drives the wheel at cruise and holds the speed (default: an in-wheel-motor
    /// vehicle at cruise is driven by its motors, and the UEMF they produce is what a ride study
    /// of one needs).
    #[default]
    Drive,
    /// The motor is de-energised at cruise and the speed is prescribed: the ride alone, as
    /// before the drive existed.
    Idle,
}

impl MotorMode {
    /// Lower-case name, as in a scenario file.
    pub fn as_str(self) -> &'static str {
        match self {
            MotorMode::Drive => "drive",
            MotorMode::Idle => "idle",
        }
    }
}

/// Settings of the drive: the speed loop and traction control ([`crate::control::drive`]), and
/// the SRM's motoring angles and current ([`srm::drive`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DriveParams {
    /// Motoring windows against speed, in increasing speed (one row: a fixed window); the
    /// SRM's. Unset: the measured table of the 8/6 machine scaled to the machine's pitch
    /// ([`srm::drive`]), filled in when resolved.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub angle_table: Option<Vec<AnglePoint>>,
    /// i_max — the largest phase current of the drive \[A\], the SRM's: the band's centre is at
    /// most i_max − band, so its upper edge and the chopper's overshoot of one sample stay
    /// within it; it sets the largest torque. Unset: the top of the magnetics' fitted range
    /// (30 A for the paper's machine), filled in when resolved.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub current_max: Option<f64>,
    /// K_P — speed loop proportional gain \[N·m per m/s\]. Tuned, docs/MODEL.md §13 (default: 300).
    pub speed_kp: f64,
    /// K_I — speed loop integral gain \[N·m/s per m/s\]. Tuned (default: 150).
    pub speed_ki: f64,
    /// T_s — sample period of the drive controller \[s\], a whole multiple of simulation.dt
    /// (default: 0.001).
    pub sample_period: f64,
    /// Whether traction control caps the torque when the wheel spins (default: true).
    pub traction_control: bool,
    /// λ*_tc — the spin (traction slip magnitude) traction control holds \[–\]. Unset: the
    /// surface's λ* (as the ABS's), filled in when resolved.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tc_target_slip: Option<f64>,
    /// K_P,tc — traction control proportional gain \[N·m per unit slip\]. Tuned (default: 2000).
    pub tc_kp: f64,
    /// K_I,tc — traction control integral gain \[N·m/s per unit slip\]. Tuned (default: 40000).
    pub tc_ki: f64,
    /// v_g — below this speed the traction control gains scale by v / v_g \[m/s\] (default: 5).
    pub tc_gain_rolloff_speed: f64,
}

impl Default for DriveParams {
    fn default() -> Self {
        Self {
            angle_table: None,
            current_max: None,
            speed_kp: 300.0,
            speed_ki: 150.0,
            sample_period: 1e-3,
            traction_control: true,
            tc_target_slip: None,
            tc_kp: 2000.0,
            tc_ki: 40_000.0,
            tc_gain_rolloff_speed: 5.0,
        }
    }
}

impl DriveParams {
    /// Validates the drive's own settings (the speed loop and traction control); the SRM's
    /// part is [`DriveParams::validate_srm`]. Errors named under `prefix`.
    pub fn validate(&self, prefix: &str) -> Result<()> {
        let Self {
            angle_table: _,
            current_max: _,
            speed_kp,
            speed_ki,
            sample_period,
            traction_control: _,
            tc_target_slip,
            tc_kp,
            tc_ki,
            tc_gain_rolloff_speed,
        } = self;
        let key = |k: &str| format!("{prefix}.{k}");
        for (k, v) in [
            ("speed_kp", speed_kp),
            ("speed_ki", speed_ki),
            ("sample_period", sample_period),
            ("tc_kp", tc_kp),
            ("tc_ki", tc_ki),
            ("tc_gain_rolloff_speed", tc_gain_rolloff_speed),
        ] {
            check(&key(k), *v)?;
        }
        if let Some(l) = tc_target_slip {
            check(&key("tc_target_slip"), *l)?;
            if !(*l > 0.0 && *l <= 1.0) {
                return Err(invalid(&key("tc_target_slip"), *l, "a slip in (0, 1]"));
            }
        }
        Ok(())
    }

    /// The gains of the drive controller (resolved: the traction control target filled in).
    ///
    /// # Panics
    /// If traction control is on and its target was not resolved.
    pub fn gains(&self) -> DriveGains {
        DriveGains {
            speed_kp: self.speed_kp,
            speed_ki: self.speed_ki,
            sample_period: self.sample_period,
            traction: self.traction_control.then(|| TractionGains {
                target: self.tc_target_slip.expect("a resolved traction control target"),
                kp: self.tc_kp,
                ki: self.tc_ki,
                rolloff: self.tc_gain_rolloff_speed,
            }),
        }
    }
}

/// The motor section of a scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MotorConfig {
    /// Whether a machine is modelled; `false` leaves only the hydraulic brake (default: true).
    pub enabled: bool,
    /// Which machine: `srm` (the paper's, with its electrics) or `map` (a torque map with a
    /// lag, no electrics) (default: srm).
    pub kind: MachineKind,
    /// The SRM (`kind = "srm"`).
    pub srm: SrmParams,
    /// The SRM's current chopping control.
    pub control: ChoppingParams,
    /// The SRM's air-gap eccentricity.
    pub eccentricity: Eccentricity,
    /// Path of the SRM's longitudinal UEMF (E16) (default: paper).
    pub longitudinal_uemf: LongitudinalUemf,
    /// Run an SRM that fails the static UEMF stability check (default: false).
    pub allow_unstable: bool,
    /// What the motor does at cruise: `drive` holds the speed, `idle` leaves it de-energised
    /// at a prescribed speed (default: drive; docs/MODEL.md §13).
    pub mode: MotorMode,
    /// The drive: motoring angles, current, speed loop and traction control.
    pub drive: DriveParams,
    /// The torque map (`kind = "map"`; default: unset).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub map: Option<MapParams>,
}

impl Default for MotorConfig {
    fn default() -> Self {
        Self {
            enabled: true,
            kind: MachineKind::Srm,
            srm: SrmParams::default(),
            control: ChoppingParams::default(),
            eccentricity: Eccentricity::default(),
            longitudinal_uemf: LongitudinalUemf::Paper,
            allow_unstable: false,
            mode: MotorMode::Drive,
            drive: DriveParams::default(),
            map: None,
        }
    }
}

impl MotorConfig {
    /// Validates; errors named under `prefix`.
    pub fn validate(&self, prefix: &str) -> Result<()> {
        // `longitudinal_uemf` is an enum and the flags are plain booleans: serde admitted them.
        let Self { enabled: _, kind, srm, control, eccentricity, longitudinal_uemf: _, allow_unstable: _, mode: _, drive, map } = self;
        drive.validate(&format!("{prefix}.drive"))?;
        match kind {
            MachineKind::Srm => {
                if map.is_some() {
                    return Err(invalid(
                        &format!("{prefix}.map"),
                        "a table",
                        format!("no [{prefix}.map] with {prefix}.kind = \"srm\" (it is the map machine's: set {prefix}.kind = \"map\")"),
                    ));
                }
                srm.validate(&format!("{prefix}.srm"))?;
                let topology = srm.topology(&format!("{prefix}.srm"))?;
                control.validate(&format!("{prefix}.control"), &topology)?;
                drive.validate_srm(&format!("{prefix}.drive"), &topology)?;
                eccentricity.validate(&format!("{prefix}.eccentricity"))
            }
            MachineKind::Map => {
                for (key, set) in [("angle_table", drive.angle_table.is_some()), ("current_max", drive.current_max.is_some())] {
                    if set {
                        return Err(invalid(
                            &format!("{prefix}.drive.{key}"),
                            "set",
                            format!("unset with {prefix}.kind = \"map\": it is the SRM's (the map's table gives the torque)"),
                        ));
                    }
                }
                match map {
                    Some(m) => m.validate(&format!("{prefix}.map")),
                    None => Err(invalid(
                        &format!("{prefix}.map"),
                        "unset",
                        format!(
                            "a [{prefix}.map] section with the torque tables, or {prefix}.map.file naming a file of them (iwmsim srm-map --export-map writes one)"
                        ),
                    )),
                }
            }
        }
    }
}

/// Everything a machine computes in one derivative evaluation (the SRM fills all; the map
/// machine its torque and mechanical power).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct MotorOutputs {
    /// T_m — motor torque on the wheel \[N·m\] (negative brakes).
    pub torque: f64,
    /// T_k — phase torques \[N·m\].
    pub phase_torque: [f64; MAX_PHASES],
    /// U_k — phase voltages \[V\].
    pub phase_voltage: [f64; MAX_PHASES],
    /// ψ_k — phase flux linkages \[Wb\].
    pub phase_flux: [f64; MAX_PHASES],
    /// F_uv — vertical UEMF \[N\] (+ on the rotor).
    pub f_uv: f64,
    /// F_ul — longitudinal UEMF \[N\].
    pub f_ul: f64,
    /// ε_x — longitudinal eccentricity in use \[m\].
    pub eps_x: f64,
    /// ε_y — vertical eccentricity in use \[m\].
    pub eps_y: f64,
    /// P_e = Σ U_k i_k — electrical power drawn from the bus \[W\] (negative: returned).
    pub power_electrical: f64,
    /// P_cu = R Σ i_k² — copper loss \[W\].
    pub power_copper: f64,
    /// P_m = T_m ω — mechanical power delivered to the wheel \[W\] (negative when braking).
    pub power_mechanical: f64,
    /// W = Σ (ψ_k i_k − W′_k) — stored magnetic energy \[J\].
    pub magnetic_energy: f64,
}

/// A machine's command, held over a step: the SRM's converter states, the map machine's
/// command, or nothing (de-energised: no window, the lead-in).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub enum MachineCommand {
    /// De-energised (the SRM's switches all off, the map machine's torque target zero).
    #[default]
    Off,
    /// The SRM's half bridges, from its current chopper.
    Srm([PhaseSwitch; MAX_PHASES]),
    /// The map machine's command.
    Map(MapCommand),
}

impl MachineCommand {
    /// The SRM's switches (all off unless the command is the SRM's).
    #[inline(always)]
    pub fn switches(&self) -> [PhaseSwitch; MAX_PHASES] {
        match self {
            MachineCommand::Srm(sw) => *sw,
            _ => [PhaseSwitch::Off; MAX_PHASES],
        }
    }

    /// The map machine's command (off unless the command is the map machine's).
    #[inline(always)]
    pub fn map(&self) -> MapCommand {
        match self {
            MachineCommand::Map(c) => *c,
            _ => MapCommand::Off,
        }
    }
}

/// A built machine. The SRM is kept inline, not boxed: a corner holds one machine, and the hot
/// loop reads it at every evaluation.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, PartialEq)]
pub enum Machine {
    /// The switched reluctance motor ([`srm`]).
    Srm(Srm),
    /// The torque map ([`map`]).
    Map(MapMachine),
}

impl Machine {
    /// The kind.
    pub fn kind(&self) -> MachineKind {
        match self {
            Machine::Srm(_) => MachineKind::Srm,
            Machine::Map(_) => MachineKind::Map,
        }
    }

    /// The SRM, if this is one.
    pub fn srm(&self) -> Option<&Srm> {
        match self {
            Machine::Srm(m) => Some(m),
            Machine::Map(_) => None,
        }
    }

    /// The machine's part of the derivative: its slots' rates into `d_slots` and its outputs at
    /// rotor angle `theta` \[rad\], wheel speed `omega` \[rad/s\], machine slots `slots`, held
    /// `command` and the suspension's stator–rotor offset `offset` \[m\].
    #[inline(always)]
    pub fn derivative(
        &self,
        theta: f64,
        omega: f64,
        slots: &[f64; MACHINE_SLOTS],
        command: &MachineCommand,
        offset: f64,
        d_slots: &mut [f64; MACHINE_SLOTS],
    ) -> MotorOutputs {
        match self {
            Machine::Srm(m) => m.derivative(theta, omega, slots, &command.switches(), offset, d_slots),
            Machine::Map(m) => {
                *d_slots = [0.0; MACHINE_SLOTS];
                m.derivative(slots[0], omega, command.map(), &mut d_slots[0])
            }
        }
    }

    /// The UEMF (F_uv, F_ul) \[N\] from the pull factors `pull` at the suspension's
    /// stator–rotor offset `offset` \[m\] ([`Srm::forces`]); none for a machine without one.
    #[inline(always)]
    pub fn uemf(&self, pull: &[f64; MAX_PHASES], offset: f64) -> (f64, f64) {
        match self {
            Machine::Srm(m) => {
                let (eps_x, eps_y) = m.eccentricities(offset);
                m.forces(pull, eps_x, eps_y)
            }
            Machine::Map(_) => (0.0, 0.0),
        }
    }

    /// The longitudinal UEMF that acts on the vehicle: F_ul in the SRM's `paper` path, 0
    /// otherwise.
    #[inline(always)]
    pub fn uemf_on_vehicle(&self, f_ul: f64) -> f64 {
        match self {
            Machine::Srm(m) if m.longitudinal == LongitudinalUemf::Paper => f_ul,
            _ => 0.0,
        }
    }

    /// The air gap l_g \[m\], for a machine that has one.
    pub fn air_gap(&self) -> Option<f64> {
        self.srm().map(|m| m.air_gap)
    }

    /// Whether the machine has electrics (a bus, phase currents, copper loss).
    pub fn has_electrics(&self) -> bool {
        matches!(self, Machine::Srm(_))
    }
}

/// A machine's controllers: what turns the window and the drive's torque command into the
/// machine's command. Kept inline, as the machine is ([`Machine`]).
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, PartialEq)]
pub enum MachineControl {
    /// The SRM's current chopper and drive map.
    Srm(SrmControl),
    /// The map machine (its command is the window's, or the drive's torque).
    Map(MapMachine),
}

/// The SRM's controllers.
#[derive(Debug, Clone, PartialEq)]
pub struct SrmControl {
    /// The current chopper and its sample period in steps.
    pub chopper: Sampled<CurrentChopper>,
    /// The braking chopping of the scenario (the base of the stepping API's overrides).
    pub chopping: ChoppingParams,
    /// The drive map, in a driven window.
    pub drive: Option<SrmDrive>,
}

impl MachineControl {
    /// The drive's envelope at vehicle speed `v` \[m/s\] on a wheel of radius `r_e` \[m\].
    ///
    /// # Panics
    /// For an SRM built without its drive map (not a driven window).
    pub fn envelope(&self, v: f64, r_e: f64) -> TorqueEnvelope {
        match self {
            MachineControl::Srm(c) => c.drive.as_ref().expect("a driven window's drive map").envelope(v),
            MachineControl::Map(m) => m.envelope(v / r_e),
        }
    }

    /// The largest torque the machine gives \[N·m\] (traction control's first cap).
    ///
    /// # Panics
    /// For an SRM built without its drive map.
    pub fn torque_max(&self) -> f64 {
        match self {
            MachineControl::Srm(c) => c.drive.as_ref().expect("a driven window's drive map").torque_max(),
            MachineControl::Map(m) => m.torque_max(),
        }
    }

    /// The drive's torque command `command` \[N·m\] at vehicle speed `v` \[m/s\], realised: the SRM's
    /// chopper moved to the settings of its drive map; the map machine's command.
    pub fn drive(&mut self, command: f64, v: f64, held: &mut MachineCommand) {
        match self {
            MachineControl::Srm(c) => {
                if let Some(d) = &c.drive {
                    d.command(&mut c.chopper.controller, command, v);
                }
            }
            MachineControl::Map(_) => *held = MachineCommand::Map(MapCommand::Demand(command)),
        }
    }

    /// The controller's sample at window step `step` with rotor angle `theta` \[rad\], wheel
    /// speed `omega` \[rad/s\] and machine slots `slots`, into the held `command`: the SRM's
    /// chopper (when due); the map machine brakes in a braking window (`braking`), and keeps
    /// the drive's command in a driven one.
    #[inline(always)]
    pub fn tick(&mut self, step: u64, braking: bool, theta: f64, omega: f64, slots: &[f64; MACHINE_SLOTS], command: &mut MachineCommand) {
        match self {
            MachineControl::Srm(c) => {
                let mut sw = command.switches();
                c.chopper.tick(step, theta, omega, slots, &mut sw);
                *command = MachineCommand::Srm(sw);
            }
            MachineControl::Map(_) => {
                if braking {
                    *command = MachineCommand::Map(MapCommand::Brake);
                }
            }
        }
    }
}

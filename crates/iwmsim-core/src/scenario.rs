//! Scenarios: the serde structs a scenario file deserialises into (unknown keys rejected, model
//! tags such as `structure = "dvas"`) and their validation with field-named errors.
//!
//! Three stages, no half-built objects: raw [`Scenario`] (serde, every field defaulted to the
//! paper's values) → [`ResolvedScenario`] ([`Scenario::resolve`]: every default and preset
//! filled in, validated) → [`Simulation`](crate::Simulation) ([`ResolvedScenario::build`], ready
//! to run; the building is the simulation's, in `sim/build.rs`, so that a scenario is a
//! description and depends on no part of the time loop).

use serde::{Deserialize, Serialize};

use crate::control::{Actuator, BrakeControllerSpec, SlipPidParams};
use crate::error::Result;
use crate::motor::srm::{Magnetics, Topology};
use crate::motor::{MachineKind, MotorConfig};
use crate::params::{check, invalid};
use crate::plant::{Aero, TireParams};
use crate::road::ProfileSpec;
use crate::suspension::{DvasParams, QuarterCar, Structure, Suspension, TraditionalParams};
use crate::tire::mf::{MagicFormula, MfCoefficients, MfError, MfLongitudinal};
use crate::tire::relaxation::Relaxation;
use crate::tire::{Burckhardt, Friction, SURFACES, TireGeometry, TireKind, surface_preset};
use crate::units::kmh_to_ms;

mod vehicle;
pub use vehicle::{AxleConfig, AxleMotor, Driver, FULL_CORNERS, FullCar, HalfCar, RIGHT_TRACK_SEED, Tracks, VehicleConfig};

/// A complete scenario. Every field has a default (the embedded default scenario: dry asphalt,
/// ISO-A, 40 km/h emergency braking, traditional structure, paper Table 2).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Scenario {
    /// A short name, used in summaries.
    pub name: String,
    /// Free text.
    pub description: String,
    /// Seed of every random quantity (road phases).
    pub seed: u64,
    /// What the vehicle does.
    pub manoeuvre: Manoeuvre,
    /// Road profile, surface and slope.
    pub road: RoadConfig,
    /// Parameters shared by both structures (paper Table 2).
    pub quarter_car: QuarterCar,
    /// The vertical structure and the parameters of each.
    pub suspension: SuspensionConfig,
    /// Tire settings.
    pub tire: TireParams,
    /// Air drag.
    pub aero: Aero,
    /// Hydraulic brake: controller and actuator.
    pub brake: BrakeConfig,
    /// The switched reluctance in-wheel motor, its control and eccentricity.
    pub motor: MotorConfig,
    /// Time step, output rate, limits.
    pub simulation: SimulationConfig,
    /// The vehicle the corners make (default: the quarter car, not written).
    #[serde(skip_serializing_if = "VehicleConfig::is_quarter")]
    pub vehicle: VehicleConfig,
}

impl Default for Scenario {
    fn default() -> Self {
        Self {
            name: "default".into(),
            description: "Emergency braking from 40 km/h on dry asphalt, ISO 8608 class A, traditional structure, paper Table 2.".into(),
            seed: 1,
            manoeuvre: Manoeuvre::default(),
            road: RoadConfig::default(),
            quarter_car: QuarterCar::default(),
            suspension: SuspensionConfig::default(),
            tire: TireParams::default(),
            aero: Aero::default(),
            brake: BrakeConfig::default(),
            motor: MotorConfig::default(),
            simulation: SimulationConfig::default(),
            vehicle: VehicleConfig::Quarter,
        }
    }
}

/// The manoeuvre.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Manoeuvre {
    /// Cruise at `speed_kmh` for `lead_in_s`, then brake (the paper's case).
    EmergencyBraking {
        /// v0 — initial speed \[km/h\] (default: 40).
        #[serde(default = "default_speed_kmh")]
        speed_kmh: f64,
        /// Constant-speed lead-in before the brake onset \[s\] (default: 2).
        #[serde(default = "default_lead_in_s")]
        lead_in_s: f64,
    },
    /// Constant speed (ride analysis, no braking) for a duration or a distance.
    Cruise {
        /// v — speed \[km/h\] (default: 40).
        #[serde(default = "default_speed_kmh")]
        speed_kmh: f64,
        /// Length of the window \[s\]; give this or `distance_m`.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        duration_s: Option<f64>,
        /// Length of the window \[m\]; give this or `duration_s`.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        distance_m: Option<f64>,
        /// Constant-speed lead-in before the window \[s\] (default: 2).
        #[serde(default = "default_lead_in_s")]
        lead_in_s: f64,
    },
    /// Accelerate with the motor from `speed_kmh` to `target_speed_kmh` at a torque demand,
    /// under traction control (docs/MODEL.md §13).
    Acceleration {
        /// v0 — initial speed \[km/h\] (default: 20).
        #[serde(default = "default_acceleration_start_kmh")]
        speed_kmh: f64,
        /// The speed that ends the window \[km/h\] (default: 60).
        #[serde(default = "default_acceleration_target_kmh")]
        target_speed_kmh: f64,
        /// The torque demand \[N·m\] (a pedal or torque command); unset, the machine's largest
        /// (the drive's current limit).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        torque: Option<f64>,
        /// Constant-speed lead-in before the window \[s\] (default: 2).
        #[serde(default = "default_lead_in_s")]
        lead_in_s: f64,
    },
}

fn default_acceleration_start_kmh() -> f64 {
    20.0
}
fn default_acceleration_target_kmh() -> f64 {
    60.0
}

fn default_speed_kmh() -> f64 {
    40.0
}
fn default_lead_in_s() -> f64 {
    2.0
}

impl Default for Manoeuvre {
    fn default() -> Self {
        Manoeuvre::EmergencyBraking { speed_kmh: default_speed_kmh(), lead_in_s: default_lead_in_s() }
    }
}

impl Manoeuvre {
    /// Initial speed \[km/h\].
    pub fn speed_kmh(&self) -> f64 {
        match *self {
            Manoeuvre::EmergencyBraking { speed_kmh, .. }
            | Manoeuvre::Cruise { speed_kmh, .. }
            | Manoeuvre::Acceleration { speed_kmh, .. } => speed_kmh,
        }
    }

    /// The initial speed \[km/h\], to change it.
    pub fn speed_kmh_mut(&mut self) -> &mut f64 {
        match self {
            Manoeuvre::EmergencyBraking { speed_kmh, .. }
            | Manoeuvre::Cruise { speed_kmh, .. }
            | Manoeuvre::Acceleration { speed_kmh, .. } => speed_kmh,
        }
    }

    /// Lead-in \[s\].
    pub fn lead_in_s(&self) -> f64 {
        match *self {
            Manoeuvre::EmergencyBraking { lead_in_s, .. }
            | Manoeuvre::Cruise { lead_in_s, .. }
            | Manoeuvre::Acceleration { lead_in_s, .. } => lead_in_s,
        }
    }

    /// The manoeuvre's name, as in a scenario file.
    pub fn kind(&self) -> &'static str {
        match self {
            Manoeuvre::EmergencyBraking { .. } => "emergency_braking",
            Manoeuvre::Cruise { .. } => "cruise",
            Manoeuvre::Acceleration { .. } => "acceleration",
        }
    }
}

/// Road: profile, surface friction and slope.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RoadConfig {
    /// Vertical profile (default: ISO 8608 class A).
    pub profile: ProfileSpec,
    /// Surface preset name (paper Table 1, corrected): see `iwmsim presets` (default: dry_asphalt).
    pub surface: String,
    /// Burckhardt coefficients overriding the preset's; filled in from the preset when resolved.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub friction: Option<Burckhardt>,
    /// α — road slope \[deg\], uphill positive (default: 0).
    pub slope_deg: f64,
}

impl Default for RoadConfig {
    fn default() -> Self {
        Self { profile: ProfileSpec::default(), surface: "dry_asphalt".into(), friction: None, slope_deg: 0.0 }
    }
}

/// The vertical structure and both parameter sets (only the selected one is used).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SuspensionConfig {
    /// `traditional` (paper Eq. 1) or `dvas` (paper Eq. 3) (default: traditional).
    pub structure: Structure,
    /// Traditional structure parameters (paper Table 2).
    pub traditional: TraditionalParams,
    /// DVAS parameters (paper Table 2).
    pub dvas: DvasParams,
}

impl Default for SuspensionConfig {
    fn default() -> Self {
        Self { structure: Structure::Traditional, traditional: TraditionalParams::default(), dvas: DvasParams::default() }
    }
}

/// Hydraulic brake.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct BrakeConfig {
    /// Controller (default: the slip PID of paper Eq. 17).
    pub controller: BrakeControllerSpec,
    /// Actuator lag and limit.
    pub actuator: Actuator,
}

/// Numerics.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimulationConfig {
    /// Δt — fixed RK4 step \[s\] (default: 1e-5; see the convergence study in docs/MODEL.md).
    pub dt: f64,
    /// Interval between recorded samples \[s\]; a whole multiple of dt (default: 1e-3).
    pub output_interval: f64,
    /// Longest measurement window \[s\] (default: 20).
    pub t_max: f64,
    /// v_stop — speed that ends a braking run \[m/s\] (E21) (default: 0.1).
    pub v_stop: f64,
    /// Step of the constant-speed lead-in \[s\], a whole multiple of dt (brake released, motor
    /// de-energised: the motor-free model, converged at 100 µs, docs/MODEL.md). Default: the
    /// largest multiple of dt not above 1e-4 s, filled in when resolved.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lead_in_dt: Option<f64>,
    /// The integrator of the measurement window (default: multirate; docs/MODEL.md §8).
    pub integrator: Integrator,
    /// H — macro step of the slow states (distance, speed, vertical structure) in the multirate
    /// integrator \[s\], a whole multiple of dt that divides the output interval and the ABS
    /// sample period. Default: the largest such step not above 1e-4 s (docs/MODEL.md §8),
    /// filled in when resolved.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub macro_dt: Option<f64>,
}

/// The default macro step of the multirate integrator \[s\] (docs/MODEL.md §8).
pub const DEFAULT_MACRO_DT: f64 = 1e-4;

/// How the measurement window is integrated (docs/MODEL.md §8).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Integrator {
    /// Every state by classic RK4 at `dt`: the reference the multirate integrator is checked
    /// against. The constant-speed analyses (the Fig. 5 map, the Floquet analysis) advance the
    /// currents by RK4 too.
    Reference,
    /// At `dt` (the chopper's rate) the currents by one motor evaluation per step, corrected onto
    /// the flux, the wheel by the linearly implicit trapezoid rule; the distance, speed and
    /// vertical structure by RK4 at `macro_dt`, coupled by extrapolated slow quantities and
    /// fitted fast forces (default). The constant-speed analyses advance the currents by the
    /// same update.
    #[default]
    Multirate,
}

impl Integrator {
    /// Lower-case name, as in a scenario file.
    pub fn as_str(self) -> &'static str {
        match self {
            Integrator::Reference => "reference",
            Integrator::Multirate => "multirate",
        }
    }
}

impl Default for SimulationConfig {
    fn default() -> Self {
        Self {
            dt: 1e-5,
            output_interval: 1e-3,
            t_max: 20.0,
            v_stop: 0.1,
            lead_in_dt: None,
            integrator: Integrator::Multirate,
            macro_dt: None,
        }
    }
}

impl Scenario {
    /// The quarter car's static tire load on its slope \[N\]: the body's and the unsprung
    /// masses' weight.
    pub(crate) fn static_load(&self) -> f64 {
        let slope = crate::units::deg_to_rad(self.road.slope_deg);
        let suspension = Suspension::new(self.suspension.structure, self.quarter_car, self.suspension.traditional, self.suspension.dvas);
        crate::plant::Body::new(self.quarter_car.m_b, suspension.unsprung_masses(), self.aero, slope).mass() * crate::units::G * slope.cos()
    }

    /// The Magic Formula tyre of `tire.mf` and its pure longitudinal curve (`tire.kind =
    /// "magic_formula"`), each key checked by name. The file's coefficients hold the friction:
    /// `road.surface` only names the road they were fitted to, and `road.friction` is refused.
    fn magic_formula(&self) -> Result<MfLongitudinal> {
        if let Some(f) = self.road.friction {
            return Err(invalid(
                "road.friction",
                format!("{{c1 = {}, c2 = {}, c3 = {}}}", f.c1, f.c2, f.c3),
                "no Burckhardt coefficients with tire.kind = \"magic_formula\": the tyre's property file holds the friction (scale it with tire.mf.LMUX)",
            ));
        }
        if self.tire.mf.is_empty() {
            return Err(invalid(
                "tire.mf",
                "{}",
                "the Magic Formula's coefficients: tire.file = \"tyre.tir\" (read relative to the scenario file) or a [tire.mf] table",
            ));
        }
        let mut c = MfCoefficients::default();
        for (key, value) in &self.tire.mf {
            if !c.set(key, *value) {
                return Err(invalid(
                    &format!("tire.mf.{key}"),
                    value,
                    "a key of a Magic Formula property file, in upper case (PCX1, LMUX, …)",
                ));
            }
        }
        let named = |e: MfError| {
            let value = self.tire.mf.get(e.key).map_or("(default)".to_string(), |v| v.to_string());
            invalid(&format!("tire.mf.{}", e.key), value, e.message)
        };
        let tire = MagicFormula::new(c).map_err(named)?;
        MfLongitudinal::new(&tire, None).map_err(named)
    }

    /// Fills in every preset-derived default (surface coefficients, ABS target slip, lead-in
    /// step) and validates every field: the only way to a [`ResolvedScenario`].
    pub fn resolve(&self) -> Result<ResolvedScenario> {
        match &self.vehicle {
            VehicleConfig::Quarter => {
                vehicle::refuse_lateral_relaxation(&[("tire", Some(&self.tire))], "the quarter car")?;
                self.resolve_corner()
            }
            VehicleConfig::Half(half) => {
                let tires = [
                    ("tire", Some(&self.tire)),
                    ("vehicle.front.tire", half.front.tire.as_ref()),
                    ("vehicle.rear.tire", half.rear.tire.as_ref()),
                ];
                vehicle::refuse_lateral_relaxation(&tires, "the half car")?;
                self.resolve_half(half)
            }
            VehicleConfig::Full(full) => self.resolve_full(full),
        }
    }

    /// [`Scenario::resolve`] of one corner (the quarter car, or one axle of a vehicle).
    pub(crate) fn resolve_corner(&self) -> Result<ResolvedScenario> {
        let mut s = self.clone();
        let preset = surface_preset(&s.road.surface).ok_or_else(|| {
            let names: Vec<&str> = SURFACES.iter().map(|p| p.name).collect();
            invalid("road.surface", format!("\"{}\"", s.road.surface), format!("one of {}", names.join(", ")))
        })?;
        let (friction, surface_slip) = match s.tire.kind {
            TireKind::Burckhardt => {
                if !s.tire.mf.is_empty() {
                    return Err(invalid(
                        "tire.mf",
                        format!("{} keys", s.tire.mf.len()),
                        "no Magic Formula coefficients with tire.kind = \"burckhardt\" (set tire.kind = \"magic_formula\")",
                    ));
                }
                let friction = s.road.friction.unwrap_or(preset.coefficients);
                s.road.friction = Some(friction);
                // The surface's reference slip λ*, the default of the ABS target and of traction
                // control's: Table 1's printed value on a preset surface, the curve's peak otherwise.
                let slip = if friction == preset.coefficients { preset.printed_target_slip } else { friction.peak_slip() };
                (Friction::Burckhardt(friction), slip)
            }
            TireKind::MagicFormula => {
                let curve = s.magic_formula()?;
                // What Burckhardt's tyre takes and the file replaces: only its default is allowed.
                let default = TireParams::default();
                for (field, value, default, instead) in [
                    (
                        "tire.rolling_resistance",
                        s.tire.rolling_resistance,
                        default.rolling_resistance,
                        "the file's rolling resistance moment M_y (QSY1 to QSY8) acts instead (scale it with tire.mf.LMY)",
                    ),
                    (
                        "tire.lateral_ratio",
                        s.tire.lateral_ratio,
                        default.lateral_ratio,
                        "Burckhardt's friction ellipse is not used, the file's lateral and combined-slip coefficients act instead (scale them with tire.mf.LMUY, tire.mf.LKY)",
                    ),
                ] {
                    if value != default {
                        return Err(invalid(field, value, format!("its default {default} with tire.kind = \"magic_formula\": {instead}")));
                    }
                }
                let geometry = *s.tire.geometry.get_or_insert(TireGeometry::File);
                if let (TireGeometry::File, Some((k_t, r_e))) = (geometry, curve.tire().vertical(s.static_load())) {
                    if r_e <= 0.0 {
                        return Err(invalid(
                            "tire.mf.UNLOADED_RADIUS",
                            curve.tire().c.UNLOADED_RADIUS,
                            format!(
                                "an unloaded radius that leaves an effective rolling radius above zero at the static load (it gives {r_e} m)"
                            ),
                        ));
                    }
                    s.quarter_car.k_t = k_t;
                    s.quarter_car.r_e = r_e;
                }
                let friction = Friction::MagicFormula(Box::new(curve));
                // The curve's braking peak at the static load.
                let slip = friction.peak_slip(s.static_load());
                (friction, slip)
            }
        };
        let brake = match &mut s.brake.controller {
            BrakeControllerSpec::None => ResolvedBrake::None,
            BrakeControllerSpec::Constant { torque } => ResolvedBrake::Constant { torque: *torque },
            BrakeControllerSpec::External => ResolvedBrake::External,
            BrakeControllerSpec::LoadProportional { braking_rate } => ResolvedBrake::LoadProportional { rate: *braking_rate },
            BrakeControllerSpec::AbsPid(p) => {
                let target = p.target_slip.unwrap_or(surface_slip);
                p.target_slip = Some(target);
                ResolvedBrake::AbsPid { params: *p, target }
            }
        };
        let dt = s.simulation.dt;
        check("simulation.dt", dt)?;
        let lead_in_dt = s.simulation.lead_in_dt.unwrap_or(dt * (1e-4 / dt * (1.0 + 1e-9)).floor().max(1.0));
        s.simulation.lead_in_dt = Some(lead_in_dt);
        if s.simulation.macro_dt.is_none() {
            // The largest whole multiple of dt not above 1e-4 s that divides the output interval
            // and the ABS sample period (1 always does).
            let whole = |x: f64| (x / dt).round().max(1.0) as u64;
            let outputs = whole(s.simulation.output_interval);
            let abs = match &s.brake.controller {
                BrakeControllerSpec::AbsPid(p) => whole(p.sample_period),
                _ => outputs,
            };
            let k_max = ((DEFAULT_MACRO_DT / dt) * (1.0 + 1e-9)).floor().max(1.0) as u64;
            let k = (1..=k_max).rev().find(|k| outputs.is_multiple_of(*k) && abs.is_multiple_of(*k)).unwrap_or(1);
            s.simulation.macro_dt = Some(k as f64 * dt);
        }
        s.motor.drive.tc_target_slip = Some(s.motor.drive.tc_target_slip.unwrap_or(surface_slip));
        s.validate()?;
        // RK4 on the map machine's lag (the lead-in's, and the reference integrator's window) is
        // stable up to h = 2.78 τ; the multirate integrator advances it exactly.
        if let (MachineKind::Map, Some(map)) = (s.motor.kind, &s.motor.map) {
            let reference = s.simulation.integrator == Integrator::Reference;
            for (field, h) in [("simulation.lead_in_dt", lead_in_dt), ("simulation.dt", if reference { dt } else { 0.0 })] {
                if h > 2.5 * map.time_constant {
                    return Err(invalid(
                        field,
                        h,
                        format!(
                            "a step of at most 2.5 x motor.map.time_constant = {:.3e} s: RK4 on the map machine's torque lag is unstable beyond 2.78 x (lower the step or raise the time constant)",
                            2.5 * map.time_constant
                        ),
                    ));
                }
            }
        }
        // The topology-derived defaults: the conduction window and the pole-pair angles, the
        // SRM drive's angle table and its current limit.
        let topology = s.motor.srm.topology("motor.srm")?;
        if s.motor.kind == MachineKind::Srm {
            s.motor.drive.angle_table = Some(s.motor.drive.table(&topology));
            if s.motor.drive.current_max.is_none() {
                s.motor.drive.current_max = Some(Magnetics::new(&s.motor.srm.magnetics, topology.n_r).fitted_current_max());
            }
        }
        let (on, off) = s.motor.control.window_deg(&topology);
        (s.motor.control.theta_on_deg, s.motor.control.theta_off_deg) = (Some(on), Some(off));
        s.motor.srm.phase_structure_deg = Some(s.motor.srm.phase_structure(&topology));
        let relaxation = Relaxation::new(&s.tire.relaxation, &friction, s.static_load(), s.quarter_car.j_wheel, s.quarter_car.r_e)
            .map_err(|e| invalid(&e.field, e.value, e.expected))?;
        Ok(ResolvedScenario { scenario: s, friction, relaxation, brake, lead_in_dt, topology, axles: Vec::new() })
    }

    /// Validates every field; destructures each section, so a new field cannot be left out.
    fn validate(&self) -> Result<()> {
        // The vehicle is validated where it is resolved (`resolve_half`).
        let Scenario {
            name: _,
            description: _,
            seed: _,
            manoeuvre,
            road,
            quarter_car,
            suspension,
            tire,
            aero,
            brake,
            motor,
            simulation,
            vehicle: _,
        } = self;
        match *manoeuvre {
            Manoeuvre::EmergencyBraking { speed_kmh, lead_in_s } => {
                check("manoeuvre.speed_kmh", speed_kmh)?;
                check("manoeuvre.lead_in_s", lead_in_s)?;
            }
            Manoeuvre::Cruise { speed_kmh, duration_s, distance_m, lead_in_s } => {
                check("manoeuvre.speed_kmh", speed_kmh)?;
                check("manoeuvre.lead_in_s", lead_in_s)?;
                match (duration_s, distance_m) {
                    (Some(d), None) => check("manoeuvre.duration_s", d)?,
                    (None, Some(d)) => check("manoeuvre.distance_m", d)?,
                    _ => {
                        return Err(invalid("manoeuvre", "cruise", "exactly one of `duration_s` and `distance_m` for a cruise"));
                    }
                }
            }
            Manoeuvre::Acceleration { speed_kmh, target_speed_kmh, torque, lead_in_s } => {
                check("manoeuvre.speed_kmh", speed_kmh)?;
                check("manoeuvre.target_speed_kmh", target_speed_kmh)?;
                check("manoeuvre.lead_in_s", lead_in_s)?;
                if target_speed_kmh <= speed_kmh {
                    return Err(invalid(
                        "manoeuvre.target_speed_kmh",
                        target_speed_kmh,
                        format!("a speed above the initial speed_kmh = {speed_kmh} km/h"),
                    ));
                }
                if let Some(t) = torque {
                    check("manoeuvre.torque", t)?;
                    if t <= 0.0 {
                        return Err(invalid(
                            "manoeuvre.torque",
                            t,
                            "a positive (driving) torque in N*m, or unset for the machine's largest",
                        ));
                    }
                }
                if !motor.enabled {
                    return Err(invalid("motor.enabled", false, "true for an acceleration: the motor drives it"));
                }
            }
        }
        let RoadConfig { profile, surface: _, friction, slope_deg } = road;
        profile.validate("road.profile")?;
        if let Some(f) = friction {
            let Burckhardt { c1, c2, c3 } = *f;
            for (path, value) in [("road.friction.c1", c1), ("road.friction.c2", c2), ("road.friction.c3", c3)] {
                check(path, value)?;
            }
            if f.peak_mu() <= 0.0 {
                return Err(invalid("road.friction", format!("{f:?}"), "coefficients with a positive friction peak"));
            }
        }
        check("road.slope_deg", *slope_deg)?;
        quarter_car.validate("quarter_car")?;
        let SuspensionConfig { structure: _, traditional, dvas } = suspension;
        traditional.validate("suspension.traditional")?;
        dvas.validate("suspension.dvas")?;
        tire.validate("tire")?;
        aero.validate("aero")?;
        let BrakeConfig { controller, actuator } = brake;
        actuator.validate("brake.actuator")?;
        match *controller {
            BrakeControllerSpec::None | BrakeControllerSpec::External => {}
            BrakeControllerSpec::Constant { torque } => check("brake.controller.torque", torque)?,
            BrakeControllerSpec::LoadProportional { braking_rate } => check("brake.controller.braking_rate", braking_rate)?,
            BrakeControllerSpec::AbsPid(p) => p.validate("brake.controller")?,
        }
        motor.validate("motor")?;
        let SimulationConfig { dt, output_interval, t_max, v_stop, lead_in_dt, integrator: _, macro_dt } = *simulation;
        if let Some(macro_dt) = macro_dt
            && !(macro_dt.is_finite() && macro_dt >= dt * (1.0 - 1e-9) && macro_dt <= 1e-3)
        {
            return Err(invalid("simulation.macro_dt", macro_dt, format!("a whole multiple of simulation.dt = {dt} s, up to 1e-3 s")));
        }
        check("simulation.dt", dt)?;
        if !(output_interval.is_finite() && output_interval >= dt && output_interval <= 10.0) {
            return Err(invalid(
                "simulation.output_interval",
                output_interval,
                format!("a whole multiple of simulation.dt = {dt} s, up to 10 s"),
            ));
        }
        check("simulation.t_max", t_max)?;
        if let Some(h) = lead_in_dt
            && !(h.is_finite() && h >= dt && h <= 1e-3)
        {
            return Err(invalid("simulation.lead_in_dt", h, format!("a whole multiple of simulation.dt = {dt} s, up to 1e-3 s")));
        }
        if let Manoeuvre::Cruise { speed_kmh, duration_s, distance_m, .. } = *manoeuvre {
            let needed = duration_s.unwrap_or(0.0).max(distance_m.unwrap_or(0.0) / kmh_to_ms(speed_kmh));
            if needed > t_max {
                return Err(invalid(
                    "simulation.t_max",
                    t_max,
                    format!("at least the cruise window, {needed:.3} s (raise t_max or shorten the cruise)"),
                ));
            }
        }
        let v0 = kmh_to_ms(manoeuvre.speed_kmh());
        if !(v_stop.is_finite() && (1e-3..=0.5 * v0).contains(&v_stop)) {
            return Err(invalid(
                "simulation.v_stop",
                v_stop,
                format!("a finite number in [0.001, {:.3}] m/s (half the initial speed)", 0.5 * v0),
            ));
        }
        Ok(())
    }
}

/// A scenario with every default and preset filled in and every field validated: the one
/// thing that builds a [`Simulation`](crate::Simulation). It serialises to the fully resolved scenario (the
/// `scenario` of a run summary), which resolves again to itself.
#[derive(Debug, Clone, PartialEq)]
pub struct ResolvedScenario {
    pub(crate) scenario: Scenario,
    pub(crate) friction: Friction,
    pub(crate) relaxation: Option<Relaxation>,
    pub(crate) brake: ResolvedBrake,
    pub(crate) lead_in_dt: f64,
    pub(crate) topology: Topology,
    /// A vehicle's axles, front first, each resolved as the quarter car of its corner (empty
    /// for the quarter car).
    pub(crate) axles: Vec<ResolvedScenario>,
}

/// The brake controller with its target slip decided.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum ResolvedBrake {
    /// No brake.
    None,
    /// A constant torque \[N·m\].
    Constant { torque: f64 },
    /// Commanded from outside.
    External,
    /// In proportion to each wheel's tyre load, at braking rate `rate` \[–\].
    LoadProportional { rate: f64 },
    /// The slip PID with its target slip λ*.
    AbsPid { params: SlipPidParams, target: f64 },
}

impl Serialize for ResolvedScenario {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> std::result::Result<S::Ok, S::Error> {
        self.scenario.serialize(serializer)
    }
}

impl std::ops::Deref for ResolvedScenario {
    type Target = Scenario;

    /// Read access to the resolved scenario's fields.
    fn deref(&self) -> &Scenario {
        &self.scenario
    }
}

impl ResolvedScenario {
    /// The resolved scenario (every optional field filled in).
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// A vehicle's axles, front first, each resolved as the quarter car of its corner (its own
    /// sections and its share of the sprung mass); empty for the quarter car.
    pub fn axles(&self) -> &[ResolvedScenario] {
        &self.axles
    }

    /// The motor's topology (phases, pole pairs, angles) from N_s and N_r.
    pub fn topology(&self) -> Topology {
        self.topology
    }

    /// The time-series channels of a run of this scenario (its structure and phase count).
    pub fn columns(&self) -> Vec<crate::series::Column> {
        let suffixes = crate::series::corner_suffixes(self.scenario.vehicle.corners());
        let structures: Vec<Structure> = match self.axles.as_slice() {
            [] => vec![self.scenario.suspension.structure],
            axles => axles.iter().map(|a| a.scenario.suspension.structure).collect(),
        };
        crate::series::vehicle_columns(&structures, self.phases(), suffixes)
    }

    /// The phase count of the channels: the SRM's (modelled or not); none for the map machine.
    pub fn phases(&self) -> usize {
        match self.scenario.motor.kind {
            MachineKind::Srm => self.topology.phases,
            MachineKind::Map => 0,
        }
    }

    /// The conduction window (θ_on, θ_off) \[deg\] in use.
    pub fn window_deg(&self) -> (f64, f64) {
        self.scenario.motor.control.window_deg(&self.topology)
    }

    /// The friction curve in use: the surface preset's, the scenario's own Burckhardt
    /// coefficients, or the Magic Formula tyre's.
    pub fn friction(&self) -> &Friction {
        &self.friction
    }

    /// The tyre's transient slip, if on (`tire.relaxation`).
    pub fn relaxation(&self) -> Option<&Relaxation> {
        self.relaxation.as_ref()
    }

    /// λ* of the ABS, if the brake is an ABS.
    pub fn abs_target(&self) -> Option<f64> {
        match self.brake {
            ResolvedBrake::AbsPid { target, .. } => Some(target),
            _ => None,
        }
    }

    /// Step of the lead-in \[s\].
    pub fn lead_in_dt(&self) -> f64 {
        self.lead_in_dt
    }

    /// The vertical structure as the simulation builds it (its parameters are validated): the
    /// quarter car's.
    pub fn suspension(&self) -> Suspension {
        let s = &self.scenario;
        Suspension::new(s.suspension.structure, s.quarter_car, s.suspension.traditional, s.suspension.dvas)
    }

    /// What the lead-in depends on ([`crate::Simulation::run_shared`]): the resolved scenario
    /// with what acts only in the window set to fixed values. The lead-in holds the speed and ω,
    /// so the surface and its friction reach no state (μ only forms the discarded F_x), nor do
    /// the ABS and traction-control target slips the surface implies, nor the tyre's transient
    /// slip (held with the speed). The machine is de-energised in the lead-in (no current, so no
    /// force), so the static and dynamic longitudinal eccentricity reach none either.
    /// Everything else is part of the key.
    pub(crate) fn lead_in_key(&self) -> ResolvedScenario {
        let mut r = self.clone();
        r.scenario.road.surface = String::new();
        r.scenario.road.friction = None;
        r.friction = Friction::Burckhardt(Burckhardt { c1: 0.0, c2: 0.0, c3: 0.0 });
        r.scenario.tire.kind = TireKind::Burckhardt;
        r.scenario.tire.mf.clear();
        r.scenario.tire.source = None;
        r.scenario.tire.geometry = None;
        r.scenario.tire.relaxation = Default::default();
        r.relaxation = None;
        if let BrakeControllerSpec::AbsPid(p) = &mut r.scenario.brake.controller {
            p.target_slip = None;
        }
        if let ResolvedBrake::AbsPid { params, target } = &mut r.brake {
            params.target_slip = None;
            *target = 0.0;
        }
        r.scenario.motor.drive.tc_target_slip = None;
        r.scenario.motor.eccentricity.static_x = 0.0;
        r.scenario.motor.eccentricity.dynamic_x = false;
        r
    }
}

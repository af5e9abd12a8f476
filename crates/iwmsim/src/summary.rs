//! The records a run leaves, typed: [`RunSummary`] is a run folder's `summary.json` (and a sweep
//! case's, beside the case's own fields); [`CaseRecord`] is what a sweep keeps of a case and
//! reads back from its `summary.json` when it resumes. Every field is a named field of a type,
//! so a metric or a fact is checked by the compiler where it is read, not looked up by a string.

use iwmsim_core::metrics::{CornerMetrics, Warning};
use iwmsim_core::motor::srm::LongitudinalUemf;
use iwmsim_core::motor::{MachineKind, MotorConfig};
use iwmsim_core::suspension::Structure;
use iwmsim_core::{Metrics, Outcome, ResolvedScenario, Simulation, StopReason};
use serde::{Deserialize, Serialize};

/// Whether a case ran.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// It ran to the end of its window.
    Ok,
    /// It could not run (an invalid scenario, a diverged state): the record holds the error.
    Failed,
}

impl Status {
    /// Its name in records and tables (`ok`, `failed`).
    pub fn as_str(self) -> &'static str {
        match self {
            Status::Ok => "ok",
            Status::Failed => "failed",
        }
    }
}

/// A warning as a record holds it: its stable code and its message.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct WarningRecord {
    /// The warning's code ([`Warning::code`]).
    pub code: String,
    /// What it says.
    pub message: String,
}

impl From<&Warning> for WarningRecord {
    fn from(w: &Warning) -> Self {
        WarningRecord { code: w.code().to_string(), message: w.to_string() }
    }
}

/// How the run went: its steps, its step and its wall time.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RunFacts {
    /// Integration steps (macro steps in a multirate window).
    pub steps: u64,
    /// simulation.dt \[s\].
    pub dt_s: f64,
    /// Wall time of the run \[s\].
    pub wall_time_s: f64,
}

/// The low-speed damping of transient slip (docs/MODEL.md §3).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LowSpeedDamping {
    /// d_0 — its weight on the slip speed at standstill \[s/m\].
    pub d0_s_per_m: f64,
    /// V_low — the speed below which it fades in \[m/s\].
    pub v_low_m_s: f64,
}

/// Facts of the built model that a reader of the results needs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModelFacts {
    /// The suspension structure.
    pub structure: Structure,
    /// The vehicle's mass \[kg\].
    pub total_mass_kg: f64,
    /// The first corner's static tire load \[N\].
    pub static_tire_load_n: f64,
    /// Every corner's static tire load, front first \[N\] (a vehicle of more than one corner).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub corner_static_loads_n: Option<Vec<f64>>,
    /// The first corner's undamped natural frequencies \[Hz\].
    pub natural_frequencies_hz: Vec<f64>,
    /// λ_p of the friction curve in use (the surface's, or the Magic Formula tyre's at the
    /// static load).
    pub surface_peak_slip: f64,
    /// μ_p of the friction curve in use.
    pub surface_peak_mu: f64,
    /// The tyre: `burckhardt` or `magic_formula`.
    pub tire: String,
    /// A Magic Formula tyre's version and source (the file), None for Burckhardt's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tire_source: Option<String>,
    /// A Magic Formula tyre's keys at their documented defaults (neither the file nor the
    /// scenario gave them), None for Burckhardt's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tire_defaulted_keys: Option<Vec<String>>,
    /// With transient slip on (`tire.relaxation`): σ_κ at the first corner's static load \[m\],
    /// None without it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tire_relaxation_length_m: Option<f64>,
    /// With transient slip on: the low-speed damping d_0 at standstill \[s/m\] and the speed
    /// V_low below which it fades in \[m/s\], None without it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tire_low_speed_damping: Option<LowSpeedDamping>,
    /// Whether the machine is on.
    pub motor: bool,
    /// Which machine (None without one).
    pub machine: Option<MachineKind>,
    /// The SRM's eccentricity case (None without an SRM).
    pub eccentricity_case: Option<String>,
    /// The SRM's path of F_ul (None without an SRM).
    pub longitudinal_uemf_mode: Option<LongitudinalUemf>,
    /// The static UEMF stability ratio (None without an SRM).
    pub uemf_stability_ratio: Option<f64>,
    /// The lead-in's step \[s\].
    pub lead_in_dt_s: f64,
    /// `multirate` or `reference`.
    pub integrator: String,
    /// The multirate macro step \[s\] (None with the reference integrator).
    pub macro_dt_s: Option<f64>,
}

/// The window's energies against the kinetic energy at the onset, with what the longitudinal
/// UEMF's `paper` path injects (an outside force on the vehicle: no source in the model
/// supplies that work).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EnergyBalance {
    /// ½ M v0² \[J\].
    pub initial_kinetic_energy_j: f64,
    /// Every corner's hydraulic brake energy \[J\].
    pub hydraulic_brake_j: f64,
    /// Every corner's motor braking energy \[J\].
    pub motor_braking_j: f64,
    /// Every corner's F_ul work \[J\].
    pub uemf_longitudinal_work_j: f64,
    /// That work over the kinetic energy.
    pub uemf_work_share_of_kinetic: f64,
    /// The SRM's path of F_ul (None without an SRM).
    pub longitudinal_uemf_mode: Option<LongitudinalUemf>,
}

/// A run's `summary.json`: version, seed, status, metrics, warnings, model facts, energy
/// balance, run facts and the fully resolved scenario.
#[derive(Debug, Clone, Serialize)]
pub struct RunSummary {
    /// The crate version that wrote it.
    pub iwmsim_version: String,
    /// The commit it was built from, when the build knew it.
    pub git_commit: Option<String>,
    /// The scenario's seed.
    pub seed: u64,
    /// Always [`Status::Ok`]: a run that fails leaves no summary (a sweep's failed case leaves a
    /// [`CaseRecord`]).
    pub status: Status,
    /// Why the run ended.
    pub stop_reason: StopReason,
    /// The metrics.
    pub metrics: Metrics,
    /// What is implausible about the result.
    pub warnings: Vec<WarningRecord>,
    /// Facts of the model.
    pub model: ModelFacts,
    /// The energies of the window.
    pub energy_balance: EnergyBalance,
    /// Steps and time.
    pub run: RunFacts,
    /// The resolved scenario.
    pub scenario: ResolvedScenario,
}

impl RunSummary {
    /// The summary of `outcome`, a run of `sim` built from `resolved` that took `wall_time_s`.
    pub fn of(resolved: &ResolvedScenario, sim: &Simulation, outcome: &Outcome, wall_time_s: f64) -> Self {
        RunSummary {
            iwmsim_version: env!("CARGO_PKG_VERSION").to_string(),
            git_commit: option_env!("IWMSIM_GIT_COMMIT").map(str::to_string),
            seed: resolved.seed,
            status: Status::Ok,
            stop_reason: outcome.stop,
            metrics: outcome.metrics.clone(),
            warnings: outcome.warnings.iter().map(WarningRecord::from).collect(),
            model: ModelFacts::of(resolved, sim),
            energy_balance: EnergyBalance::of(resolved, sim, outcome),
            run: RunFacts { steps: outcome.steps, dt_s: resolved.simulation.dt, wall_time_s },
            scenario: resolved.clone(),
        }
    }

    /// As JSON.
    pub fn to_value(&self) -> serde_json::Value {
        serde_json::to_value(self).unwrap_or(serde_json::Value::Null)
    }
}

/// The SRM's settings of `motor`, if it is an enabled SRM.
fn srm(motor: &MotorConfig) -> Option<&MotorConfig> {
    (motor.enabled && motor.kind == MachineKind::Srm).then_some(motor)
}

impl ModelFacts {
    /// The facts of `sim`, built from `resolved`.
    pub fn of(resolved: &ResolvedScenario, sim: &Simulation) -> Self {
        let corner = &sim.corners()[0];
        let (peak_slip, peak_mu) = resolved.friction().peak(corner.static_load());
        let s = corner.suspension();
        let motor = resolved.motor.enabled;
        ModelFacts {
            structure: s.structure(),
            total_mass_kg: sim.body().mass(),
            static_tire_load_n: corner.static_load(),
            corner_static_loads_n: (sim.corners().len() > 1).then(|| sim.corners().iter().map(|c| c.static_load()).collect()),
            natural_frequencies_hz: s.natural_frequencies(),
            surface_peak_slip: peak_slip,
            surface_peak_mu: peak_mu,
            tire: resolved.tire.kind.as_str().to_string(),
            tire_source: resolved.tire.source.clone(),
            tire_defaulted_keys: (resolved.tire.kind == iwmsim_core::tire::TireKind::MagicFormula).then(|| {
                iwmsim_core::tire::mf::MF_KEYS
                    .iter()
                    .filter(|k| !resolved.tire.mf.contains_key(k.name))
                    .map(|k| k.name.to_string())
                    .collect()
            }),
            tire_relaxation_length_m: corner.relaxation().map(|r| r.sigma(corner.static_load(), corner.friction())),
            tire_low_speed_damping: corner.relaxation().map(|r| LowSpeedDamping { d0_s_per_m: r.damping(), v_low_m_s: r.v_low() }),
            motor,
            machine: motor.then_some(resolved.motor.kind),
            eccentricity_case: srm(&resolved.motor).map(|m| m.eccentricity.case().to_string()),
            longitudinal_uemf_mode: srm(&resolved.motor).map(|m| m.longitudinal_uemf),
            uemf_stability_ratio: sim.uemf_stability_ratio(),
            lead_in_dt_s: resolved.lead_in_dt(),
            integrator: resolved.simulation.integrator.as_str().to_string(),
            macro_dt_s: match resolved.simulation.integrator {
                iwmsim_core::Integrator::Multirate => resolved.simulation.macro_dt,
                iwmsim_core::Integrator::Reference => None,
            },
        }
    }
}

impl EnergyBalance {
    /// The balance of `outcome`, a run of `sim` built from `resolved`.
    pub fn of(resolved: &ResolvedScenario, sim: &Simulation, outcome: &Outcome) -> Self {
        let m = &outcome.metrics;
        let v0 = m.vehicle.initial_speed_m_s;
        let kinetic = 0.5 * sim.body().mass() * v0 * v0;
        let sum = |f: fn(&CornerMetrics) -> f64| sum_from_first(m.corners.iter().map(f));
        let uemf_work = sum(|c| c.uemf_longitudinal_work_j);
        EnergyBalance {
            initial_kinetic_energy_j: kinetic,
            hydraulic_brake_j: sum(|c| c.hydraulic_brake_energy_j),
            motor_braking_j: sum(|c| c.motor_braking_energy_j),
            uemf_longitudinal_work_j: uemf_work,
            uemf_work_share_of_kinetic: if kinetic > 0.0 { uemf_work / kinetic } else { 0.0 },
            longitudinal_uemf_mode: srm(&resolved.motor).map(|m| m.longitudinal_uemf),
        }
    }
}

/// The sum of `values` from the first (one value is itself, to the bit).
fn sum_from_first(mut values: impl Iterator<Item = f64>) -> f64 {
    let first = values.next().unwrap_or(0.0);
    values.fold(first, |a, b| a + b)
}

/// What a sweep keeps of a case: its status, its error or its metrics and warnings, its seed.
/// Read back from the case's `summary.json` ([`CaseRecord::read`]) when a sweep resumes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CaseRecord {
    /// Whether it ran.
    pub status: Status,
    /// The error of a failed case.
    #[serde(default)]
    pub error: Option<String>,
    /// The metrics (None for a failed case).
    #[serde(default)]
    pub metrics: Option<Metrics>,
    /// The resolved scenario's seed (the case's, for a case that failed to resolve).
    #[serde(default)]
    pub seed: Option<u64>,
    /// What is implausible about the result.
    #[serde(default)]
    pub warnings: Vec<WarningRecord>,
    /// Whether this invocation computed it (false: read back from an earlier run).
    #[serde(skip)]
    pub computed: bool,
}

impl CaseRecord {
    /// The record of a case that ran, with its summary.
    pub fn ran(summary: &RunSummary) -> Self {
        CaseRecord {
            status: Status::Ok,
            error: None,
            metrics: Some(summary.metrics.clone()),
            seed: Some(summary.seed),
            warnings: summary.warnings.clone(),
            computed: true,
        }
    }

    /// The record of a case that failed with `error`.
    pub fn failed(error: String, seed: Option<u64>) -> Self {
        CaseRecord { status: Status::Failed, error: Some(error), metrics: None, seed, warnings: Vec::new(), computed: true }
    }

    /// The record a case's `summary.json` holds (not computed now); None if it does not read as
    /// one (then the case runs again).
    pub fn read(record: &serde_json::Value) -> Option<Self> {
        CaseRecord::deserialize(record).ok()
    }

    /// Whether it ran.
    pub fn ok(&self) -> bool {
        self.status == Status::Ok
    }

    /// The warnings' codes.
    pub fn warning_codes(&self) -> Vec<&str> {
        self.warnings.iter().map(|w| w.code.as_str()).collect()
    }
}

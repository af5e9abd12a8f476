//! Errors of the core: invalid parameters (caught when a model is built) and run-time failures
//! (caught by the simulation loop). Nothing in the derivative returns an error.

use thiserror::Error;

/// An error of the iwmsim core.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum Error {
    /// A parameter is outside its allowed range, or not finite.
    #[error("invalid parameter `{name}` = {value}{}: expected {expected}", with_space(.unit))]
    InvalidParameter {
        /// Dotted path of the parameter, as in a scenario file (e.g. `suspension.dvas.m_s`).
        name: String,
        /// The offending value, as text.
        value: String,
        /// Its unit (or, for a dimensionless value, what it is a fraction of), from the
        /// parameter metadata; empty for text and flags.
        unit: String,
        /// What is allowed.
        expected: String,
    },
    /// A state became non-finite or left its physical bounds during a run.
    #[error("the simulation diverged at t = {t:.6} s: state `{state}` = {value:e} (limit ±{limit:e})")]
    Diverged {
        /// Simulation time \[s\].
        t: f64,
        /// Name of the state that diverged.
        state: &'static str,
        /// Its value.
        value: f64,
        /// The bound it crossed.
        limit: f64,
    },
    /// The stator–rotor air gap closed: the rotor touched the stator (a physical failure of the
    /// configuration, not a numerical one).
    #[error(
        "the motor air gap closed at t = {t:.6} s: {axis} eccentricity {eccentricity:e} m reached the {air_gap:e} m gap (rotor against stator). The UEMF negative stiffness overcame the bearing; see the stability check in docs/MODEL.md"
    )]
    AirGapClosed {
        /// Simulation time \[s\].
        t: f64,
        /// `x` or `y`.
        axis: &'static str,
        /// The eccentricity \[m\].
        eccentricity: f64,
        /// The nominal gap l_g \[m\].
        air_gap: f64,
    },
}

/// Result alias of the core.
pub type Result<T> = std::result::Result<T, Error>;

/// ` unit`, or nothing for a unitless value.
fn with_space(unit: &str) -> String {
    if unit.is_empty() { String::new() } else { format!(" {unit}") }
}

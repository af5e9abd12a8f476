//! Errors of the core: invalid parameters (caught when a model is built) and run-time failures
//! (caught by the simulation loop). Nothing in the derivative returns an error.

use thiserror::Error;

/// An error of the iwmsim core.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum Error {
    /// A parameter is outside its allowed range, or not finite.
    #[error("invalid parameter `{name}` = {value}: expected {expected}")]
    InvalidParameter {
        /// Dotted path of the parameter, as in a scenario file (e.g. `suspension.dvas.m_s`).
        name: String,
        /// The offending value, as text.
        value: String,
        /// What is allowed.
        expected: String,
    },
    /// A state became non-finite or left its physical bounds during a run.
    #[error("the simulation diverged at t = {t:.6} s: state `{state}` = {value:e} (limit ±{limit:e})")]
    Diverged {
        /// Simulation time [s].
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
        /// Simulation time [s].
        t: f64,
        /// `x` or `y`.
        axis: &'static str,
        /// The eccentricity [m].
        eccentricity: f64,
        /// The nominal gap l_g [m].
        air_gap: f64,
    },
}

/// Result alias of the core.
pub type Result<T> = std::result::Result<T, Error>;

/// Checks that `value` is finite and inside `[lo, hi]`; the error names `name`.
pub(crate) fn check_range(name: &str, value: f64, lo: f64, hi: f64) -> Result<()> {
    if value.is_finite() && value >= lo && value <= hi {
        Ok(())
    } else {
        Err(Error::InvalidParameter { name: name.to_string(), value: format!("{value}"), expected: describe_range(lo, hi) })
    }
}

/// An invalid-parameter error naming the field, the value and what is allowed.
pub(crate) fn invalid(name: &str, value: impl std::fmt::Display, expected: impl Into<String>) -> Error {
    Error::InvalidParameter { name: name.into(), value: value.to_string(), expected: expected.into() }
}

/// Checks that `value` is finite and strictly positive.
pub(crate) fn check_positive(name: &str, value: f64) -> Result<()> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(Error::InvalidParameter { name: name.to_string(), value: format!("{value}"), expected: "a finite number > 0".to_string() })
    }
}

/// Human-readable form of an allowed range.
pub(crate) fn describe_range(lo: f64, hi: f64) -> String {
    match (lo.is_finite(), hi.is_finite()) {
        (true, true) => format!("a finite number in [{lo}, {hi}]"),
        (true, false) => format!("a finite number >= {lo}"),
        (false, true) => format!("a finite number <= {hi}"),
        (false, false) => "a finite number".to_string(),
    }
}

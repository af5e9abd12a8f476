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
        "the {corner}motor air gap closed at t = {t:.6} s: {axis} eccentricity {eccentricity:e} m reached the {air_gap:e} m gap (rotor against stator). The UEMF negative stiffness overcame the bearing; see the stability check in docs/MODEL.md"
    )]
    AirGapClosed {
        /// Whose: empty for the quarter car's one corner, `front ` or `rear ` for a half car's.
        corner: &'static str,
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

/// A number as an error shows it: in full where that is short, in exponent form where the full
/// decimal would run to hundreds of digits (1e300) or to many zeros (1e-12).
pub(crate) fn readable(x: f64) -> String {
    if x.is_finite() && x != 0.0 && !(1e-4..1e15).contains(&x.abs()) { format!("{x:e}") } else { x.to_string() }
}

/// [`readable`] for a value given as text: a number written out to more than 24 characters is
/// shown in exponent form; any other text as it is.
pub(crate) fn readable_text(text: String) -> String {
    match text.parse::<f64>() {
        Ok(x) if text.len() > 24 => readable(x),
        _ => text,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::{check, invalid};

    /// An error shows a huge or tiny number in exponent form, not as hundreds of digits, and an
    /// ordinary one as it is.
    #[test]
    fn numbers_in_errors_are_readable() {
        let e = check("quarter_car.m_b", 1e300).unwrap_err().to_string();
        assert!(e.contains("= 1e300 kg"), "{e}");
        let e = check("quarter_car.m_b", -3.5).unwrap_err().to_string();
        assert!(e.contains("= -3.5 kg"), "{e}");
        assert_eq!(readable(2.5e-7), "2.5e-7");
        assert_eq!(readable(332.0), "332");
        assert_eq!(readable(f64::INFINITY), "inf");
        let e = invalid("quarter_car.m_b", 1e300, "less");
        assert!(e.to_string().contains("= 1e300 kg"), "{e}");
    }
}

//! The units of the FMU's variables as FMI 2.0 `UnitDefinitions`: each unit string of the
//! parameter and channel tables (ASCII, e.g. `N*m/s`, `m/s^2`, `km/h`) decomposed into the SI
//! base units with a factor, so an importing tool can convert and check units.

use crate::error::{Error, Result};

/// The exponents of FMI 2.0's `BaseUnit` attributes, in this order.
pub const BASE_NAMES: [&str; 8] = ["kg", "m", "s", "A", "K", "mol", "cd", "rad"];

/// A unit as base-unit exponents and a factor: value in base units = factor · value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BaseUnit {
    /// Exponents of kg, m, s, A, K, mol, cd, rad.
    pub exponents: [i32; 8],
    /// Factor to the base units.
    pub factor: f64,
}

/// The symbols a unit string may use.
fn symbol(name: &str) -> Option<BaseUnit> {
    let u = |exponents: [i32; 8], factor: f64| Some(BaseUnit { exponents, factor });
    match name {
        "kg" => u([1, 0, 0, 0, 0, 0, 0, 0], 1.0),
        "m" => u([0, 1, 0, 0, 0, 0, 0, 0], 1.0),
        "km" => u([0, 1, 0, 0, 0, 0, 0, 0], 1000.0),
        "s" => u([0, 0, 1, 0, 0, 0, 0, 0], 1.0),
        "h" => u([0, 0, 1, 0, 0, 0, 0, 0], 3600.0),
        "Hz" => u([0, 0, -1, 0, 0, 0, 0, 0], 1.0),
        "A" => u([0, 0, 0, 1, 0, 0, 0, 0], 1.0),
        "K" => u([0, 0, 0, 0, 1, 0, 0, 0], 1.0),
        "rad" => u([0, 0, 0, 0, 0, 0, 0, 1], 1.0),
        "deg" => u([0, 0, 0, 0, 0, 0, 0, 1], std::f64::consts::PI / 180.0),
        // A cycle is a full turn: cycles/m is 2π rad/m.
        "cycles" => u([0, 0, 0, 0, 0, 0, 0, 1], std::f64::consts::TAU),
        "N" => u([1, 1, -2, 0, 0, 0, 0, 0], 1.0),
        "J" => u([1, 2, -2, 0, 0, 0, 0, 0], 1.0),
        "W" => u([1, 2, -3, 0, 0, 0, 0, 0], 1.0),
        "V" => u([1, 2, -3, -1, 0, 0, 0, 0], 1.0),
        "ohm" => u([1, 2, -3, -2, 0, 0, 0, 0], 1.0),
        "H" => u([1, 2, -2, -2, 0, 0, 0, 0], 1.0),
        "Wb" => u([1, 2, -2, -1, 0, 0, 0, 0], 1.0),
        _ => None,
    }
}

/// Decomposes a unit string: factors joined by `*` or `/` (a `/` divides by the one factor
/// after it, as in `N*s/m` and `m/s^2`), each a symbol with an optional integer power `^n`.
pub fn parse(unit: &str) -> Result<BaseUnit> {
    let bad = |why: String| Error::Input(format!("the unit `{unit}` cannot be declared to FMI: {why}"));
    let mut total = BaseUnit { exponents: [0; 8], factor: 1.0 };
    let mut sign = 1;
    let mut rest = unit;
    loop {
        let end = rest.find(['*', '/']).unwrap_or(rest.len());
        let (factor, power) = match rest[..end].split_once('^') {
            Some((f, p)) => (f, p.parse::<i32>().map_err(|_| bad(format!("`{p}` is not an integer power")))?),
            None => (&rest[..end], 1),
        };
        let base = symbol(factor).ok_or_else(|| bad(format!("unknown symbol `{factor}`")))?;
        let e = sign * power;
        for (t, b) in total.exponents.iter_mut().zip(base.exponents) {
            *t += e * b;
        }
        total.factor *= base.factor.powi(e);
        if end == rest.len() {
            return Ok(total);
        }
        sign = if rest.as_bytes()[end] == b'/' { -1 } else { 1 };
        rest = &rest[end + 1..];
    }
}

/// Whether a unit string names a unit to declare (`-` and the empty string are dimensionless
/// or not numeric: no unit attribute).
pub fn declared(unit: &str) -> Option<&str> {
    (!unit.is_empty() && unit != "-").then_some(unit)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derived_units_decompose_into_base_units() {
        // N·s/m = kg·s⁻¹; N·m·s = kg·m²·s⁻¹; V = kg·m²·s⁻³·A⁻¹ (hand decomposition).
        assert_eq!(parse("N*s/m").unwrap().exponents, [1, 0, -1, 0, 0, 0, 0, 0]);
        assert_eq!(parse("N*m*s").unwrap().exponents, [1, 2, -1, 0, 0, 0, 0, 0]);
        assert_eq!(parse("m/s^2").unwrap().exponents, [0, 1, -2, 0, 0, 0, 0, 0]);
        assert_eq!(parse("kg*m^2").unwrap().exponents, [1, 2, 0, 0, 0, 0, 0, 0]);
        assert_eq!(parse("kg/m^3").unwrap().exponents, [1, -3, 0, 0, 0, 0, 0, 0]);
        assert_eq!(parse("V").unwrap().exponents, [1, 2, -3, -1, 0, 0, 0, 0]);
        let kmh = parse("km/h").unwrap();
        assert_eq!(kmh.exponents, [0, 1, -1, 0, 0, 0, 0, 0]);
        assert!((kmh.factor - 1.0 / 3.6).abs() < 1e-15);
        assert!((parse("deg").unwrap().factor - std::f64::consts::PI / 180.0).abs() < 1e-18);
    }

    #[test]
    fn every_unit_of_the_tables_is_declarable() {
        // Lists (the flux polynomials, in Wb/A^n) are not FMU variables.
        let params = iwmsim_core::PARAMS.iter().filter(|p| !matches!(p.allowed, iwmsim_core::Allowed::Numbers(_))).map(|p| p.unit);
        let columns =
            iwmsim_core::columns(iwmsim_core::suspension::Structure::Dvas, iwmsim_core::motor::MACHINE_SLOTS).into_iter().map(|c| c.unit);
        let inputs = iwmsim_core::ExternalInputs::all_vars().map(|v| v.unit);
        for unit in params.chain(columns).chain(inputs).filter_map(declared) {
            parse(unit).unwrap_or_else(|e| panic!("{e}"));
        }
        assert!(parse("furlong").is_err() && parse("m^x").is_err());
    }
}

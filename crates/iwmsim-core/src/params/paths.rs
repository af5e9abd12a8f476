//! Parameters by path: the look-up of a dotted path's metadata (a vehicle's axle and corner
//! sections stand for the scenario's), and the errors and checks that name a field by it.

use super::PARAMS;
use super::info::ParamInfo;
use super::mf::mf_param;
use crate::error::{Error, Result, readable, readable_text};

/// The metadata of `path`, if it is a declared parameter: one of [`PARAMS`], or a Magic
/// Formula coefficient `tire.mf.<KEY>` by its property-file name ([`crate::tire::mf::MF_KEYS`]).
pub fn param(path: &str) -> Option<&'static ParamInfo> {
    if let Some(own) = axle_key(path) {
        return param(own);
    }
    PARAMS.iter().find(|p| p.path == path).or_else(|| path.strip_prefix("tire.mf.").and_then(mf_param))
}

/// The sections a vehicle's axle (or a full vehicle's corner) may give of its own
/// (`vehicle.front.quarter_car.k_s`).
pub const AXLE_SECTIONS: [&str; 5] = ["quarter_car", "suspension", "brake", "motor.eccentricity", "tire"];

/// The vehicle's sections that may give an axle's or a corner's own sections.
pub const AXLES: [&str; 6] = ["front", "rear", "front_left", "front_right", "rear_left", "rear_right"];

/// For a key of an axle's own section (`vehicle.rear.suspension.structure`), the scenario's key
/// it stands for (`suspension.structure`).
pub fn axle_key(path: &str) -> Option<&str> {
    let rest = path.strip_prefix("vehicle.")?;
    let rest = AXLES.iter().find_map(|a| rest.strip_prefix(a).and_then(|r| r.strip_prefix('.')))?;
    AXLE_SECTIONS.iter().any(|s| rest.strip_prefix(s).is_some_and(|r| r.is_empty() || r.starts_with('.'))).then_some(rest)
}

/// An invalid-parameter error naming the field, the value (with the field's unit from the
/// parameter metadata, an index such as `[2]` ignored for the look-up) and what is allowed.
pub(crate) fn invalid(name: &str, value: impl std::fmt::Display, expected: impl Into<String>) -> Error {
    let base = name.split('[').next().unwrap_or(name);
    let unit = param(base).map(|p| p.unit_text()).unwrap_or_default();
    Error::InvalidParameter { name: name.into(), value: readable_text(value.to_string()), unit, expected: expected.into() }
}

/// Checks `value` against the declared range of `path` (an index such as `[2]` ignored for the
/// look-up).
pub(crate) fn check(path: &str, value: f64) -> Result<()> {
    match param(path.split('[').next().unwrap_or(path)) {
        Some(p) => p.check_as(path, value),
        None => Err(Error::InvalidParameter {
            name: path.to_string(),
            value: readable(value),
            unit: String::new(),
            expected: "a declared parameter (an undeclared one is a bug in iwmsim)".into(),
        }),
    }
}

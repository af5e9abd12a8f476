//! The Magic Formula's coefficients as parameters: `tire.mf.<KEY>`, one for each key of the
//! property file's table.

use super::{PARAMS, ParamInfo};

/// `tire.kind`'s meaning.
pub(super) const KIND: &str = "friction model: burckhardt (the road surface's curve, Eq. 5) | magic_formula (a .tir property file)";
/// `tire.file`'s meaning.
pub(super) const FILE: &str =
    "a Magic Formula property file (.tir), relative to the scenario file; read when the scenario is loaded into tire.mf";
/// `tire.geometry`'s meaning.
pub(super) const GEOMETRY: &str = "where k_t and R_e come from: file (VERTICAL_STIFFNESS and the effective rolling radius at the static load) | scenario (quarter_car.k_t, r_e)";

/// Whether `path` is a section of parameters (a table of a scenario file): a prefix of a
/// declared path, or `tire.mf`.
pub fn is_section(path: &str) -> bool {
    // A vehicle's axle, and the motor section that holds an axle's eccentricity.
    if let Some(axle) = path.strip_prefix("vehicle.")
        && super::AXLES.iter().any(|a| axle == *a || axle.strip_prefix(a) == Some(".motor"))
    {
        return true;
    }
    if let Some(own) = super::axle_key(path) {
        return is_section(own);
    }
    path == "tire.mf"
        || PARAMS.iter().any(|p| p.path.len() > path.len() && p.path.starts_with(path) && p.path.as_bytes()[path.len()] == b'.')
}

/// The metadata of the Magic Formula coefficient `key` (`LMUX`).
pub(super) fn mf_param(key: &str) -> Option<&'static ParamInfo> {
    static MF: std::sync::LazyLock<Vec<ParamInfo>> = std::sync::LazyLock::new(|| {
        crate::tire::mf::MF_KEYS
            .iter()
            .map(|k| {
                let path: &'static str = Box::leak(format!("tire.mf.{}", k.name).into_boxed_str());
                let description: &'static str = Box::leak(format!("Magic Formula {} of [{}]", k.name, k.section).into_boxed_str());
                super::p(
                    path,
                    k.name,
                    k.dimension.si_unit(),
                    super::Allowed::Range(f64::NEG_INFINITY, f64::INFINITY),
                    description,
                    "the tyre's property file (.tir)",
                )
            })
            .collect()
    });
    MF.iter().find(|p| p.symbol == key)
}

//! # iwmsim
//!
//! The study layer of iwmsim, the simulator of the coupled longitudinal–vertical dynamics of an
//! in-wheel-motor electric-vehicle corner after *Study of Longitudinal–Vertical Dynamics for
//! In-Wheel Motor-Driven Electric Vehicles*. The physics and the simulation loop are in
//! [`iwmsim_core`] (re-exported as [`core`], with the names a program needs at this crate's
//! root); this crate adds what a study needs around them:
//!
//! - [`scenario_file`]: scenario files (TOML read and write), the embedded presets;
//! - [`overrides`]: typed `path = value` overrides checked against the parameter metadata;
//! - [`run`]: one run into a folder, with its summary; [`summary`]: the typed records a run and a
//!   sweep case leave;
//! - [`sweep`]: grid × seeds, parallel, resumable, one tidy results table;
//! - [`sensitivity`]: the Saltelli design and Sobol indices with bootstrap intervals;
//! - [`stats`]: group statistics of a results table (`iwmsim stats`);
//! - [`design`]: sweep designs beyond a grid (Monte Carlo, Latin hypercube, Sobol, Halton) and
//!   the parameters' distributions;
//! - [`paper`]: the paper's whole study (with [`html`], its report page); [`srm_map`]: the motor's Fig. 3 and Fig. 5;
//!   [`torque_map`]: the map machine's tables from an SRM, their file and its reading;
//!   [`stability`]: the air gap's Floquet stability over speed;
//! - [`linear`]: the vertical structure's damped modes, frequency responses and analytic ISO 8608
//!   ride RMS (`iwmsim modes`, `iwmsim frf`); [`optimize`]: the particle swarm and CMA-ES over
//!   scenario parameters (`iwmsim optimize`);
//! - [`spectrum`]: Welch power spectral densities (the UEMF spectrum of the cruise study);
//! - [`table`]: tables as CSV, Parquet and MATLAB `.mat`;
//! - [`view`]: the dashboard of a run and the comparison of runs, read back from their folders;
//! - [`fmu`]: the corner as an FMI 2.0 Co-Simulation FMU (variables, model description, the
//!   instance the shared library wraps, the archive);
//! - [`write`](mod@write) and [`plot`]: atomic files, CSV, SVG and PNG figures.
//!
//! The `iwmsim` command line, the Python package and the FMU are shells over this crate.
//!
//! ```
//! use iwmsim::{Override, Source, scenario_file};
//!
//! let resolved = scenario_file::resolve(&Source::Default, &[Override::new("manoeuvre.speed_kmh", 60.0)])?;
//! let outcome = resolved.build()?.run(&mut iwmsim::NoRecorder)?;
//! assert!(outcome.metrics.vehicle.braking_distance_m.unwrap() > 10.0);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![deny(missing_docs)]

pub mod accuracy;
pub mod check;
pub mod design;
mod error;
pub mod fmu;
pub mod folder;
pub mod html;
pub mod linear;
pub mod number;
pub mod optimize;
pub mod overrides;
pub mod paper;
pub mod plot;
pub mod run;
pub mod scenario_file;
pub mod sensitivity;
pub mod spectrum;
pub mod srm_map;
pub mod stability;
pub mod stats;
pub mod summary;
pub mod sweep;
pub mod table;
pub mod tir;
pub mod tire_report;
pub mod torque_map;
pub mod view;
pub mod write;

pub use error::{Error, Result};
pub use iwmsim_core as core;
pub use iwmsim_core::{
    ExternalInputs, Integrator, Metrics, NoRecorder, Outcome, PARAMS, ParamInfo, Recorder, ResolvedScenario, Sample, Scenario, Simulation,
    Stepper, StopReason, VecRecorder,
};
pub use overrides::Override;
pub use scenario_file::{PRESETS, Preset, Source};

/// Refuses a vehicle of more than one corner where `what` models the quarter car only so far:
/// the error names `vehicle.kind` and what takes a vehicle.
pub fn quarter_car_only(resolved: &ResolvedScenario, what: &str) -> Result<()> {
    if resolved.vehicle.is_quarter() {
        return Ok(());
    }
    Err(Error::Scenario {
        origin: resolved.name.clone(),
        error: iwmsim_core::Error::InvalidParameter {
            name: "vehicle.kind".into(),
            value: format!("\"{}\"", resolved.vehicle.as_str()),
            unit: String::new(),
            expected: format!(
                "\"quarter\" here: {what} models the quarter car only so far (`iwmsim run`, `check`, `plot`, `compare`, `accuracy`, `modes`, `frf`, `sweep`, `fmu` and `optimize` take a vehicle, as do the stepping API in Rust and the Python package's `run`, `Simulation`, `modes`, `frf`, `sweep` and `optimize`; docs/MODEL.md §15)"
            ),
        },
    })
}

/// Every parameter with its default in the resolved default scenario, as text (`-` where the
/// default scenario has none, e.g. a key of another `kind`): the `iwmsim params` listing.
pub fn params_with_defaults() -> Result<Vec<(&'static ParamInfo, String)>> {
    let resolved = Scenario::default().resolve().map_err(|error| Error::Scenario { origin: "the default scenario".into(), error })?;
    let value = toml::Value::try_from(resolved.scenario()).map_err(|e| Error::Input(format!("cannot list the defaults: {e}")))?;
    Ok(PARAMS
        .iter()
        .map(|p| {
            let default = p.path.split('.').try_fold(&value, |node, key| node.get(key)).map_or("-".to_string(), |v| match v {
                toml::Value::String(s) => s.clone(),
                other => other.to_string(),
            });
            (p, default)
        })
        .collect())
}

/// The README's Rust block, compiled and run as a doc test (so it runs as written).
#[cfg(doctest)]
#[doc = include_str!("../../../README.md")]
pub struct ReadmeDoctest;

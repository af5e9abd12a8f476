//! One run into a folder: the time series (`timeseries.csv`) and the summary (`summary.json`:
//! version, seed, status, metrics, model facts, run facts and the fully resolved scenario, so a
//! result can always be reproduced).

use std::path::{Path, PathBuf};
use std::time::Instant;

use iwmsim_core::{NoRecorder, Outcome, ResolvedScenario, Simulation, StopReason};

use crate::error::{Error, IoContext, Result};
use crate::write::{CsvRecorder, write_atomic};

/// What [`run_to_folder`] did.
#[derive(Debug, Clone)]
pub struct RunReport {
    /// The outcome: metrics, stop reason, final state.
    pub outcome: Outcome,
    /// The summary written to `summary.json`.
    pub summary: serde_json::Value,
    /// Wall time of the simulation \[s\].
    pub wall_time_s: f64,
    /// The folder written.
    pub out: PathBuf,
    /// Rows of the time series written (None without one).
    pub timeseries_rows: Option<u64>,
}

/// The default output folder of a scenario: `out/<name>` with the name made file-safe.
pub fn default_out_dir(resolved: &ResolvedScenario) -> PathBuf {
    let s: String = resolved.name.chars().map(|c| if c.is_ascii_alphanumeric() || c == '-' || c == '_' { c } else { '_' }).collect();
    Path::new("out").join(if s.is_empty() { "run".into() } else { s })
}

/// Builds and runs `resolved`, writing `summary.json` and (with `timeseries`) `timeseries.csv`
/// into `out`. Each file is written under a temporary name and renamed when complete.
pub fn run_to_folder(resolved: &ResolvedScenario, out: &Path, timeseries: bool) -> Result<RunReport> {
    let sim = resolved.build().map_err(|error| Error::Scenario { origin: resolved.name.clone(), error })?;
    std::fs::create_dir_all(out).io("create the output folder", out)?;
    let started = Instant::now();
    let (outcome, series) = if timeseries {
        let mut rec = CsvRecorder::new(&out.join("timeseries.csv"), sim.columns())?;
        let outcome = sim.run(&mut rec).map_err(Error::Run)?;
        let rows = rec.rows;
        (outcome, Some((rec.finish()?, rows)))
    } else {
        (sim.run(&mut NoRecorder).map_err(Error::Run)?, None)
    };
    let wall_time_s = started.elapsed().as_secs_f64();
    let summary = summary_json(resolved, &sim, &outcome, wall_time_s);
    let json = serde_json::to_string_pretty(&summary).map_err(|e| Error::Input(format!("cannot write the summary: {e}")))? + "\n";
    let timeseries_rows = match series {
        Some((file, rows)) => {
            file.commit()?;
            Some(rows)
        }
        None => None,
    };
    write_atomic(&out.join("summary.json"), json.as_bytes())?;
    Ok(RunReport { outcome, summary, wall_time_s, out: out.to_path_buf(), timeseries_rows })
}

/// The summary of one run: version, seed, status, metrics, model facts, run facts and the fully
/// resolved scenario.
pub fn summary_json(resolved: &ResolvedScenario, sim: &Simulation, outcome: &Outcome, wall_time_s: f64) -> serde_json::Value {
    serde_json::json!({
        "iwmsim_version": env!("CARGO_PKG_VERSION"),
        "seed": resolved.seed,
        "status": "ok",
        "stop_reason": outcome.stop.as_str(),
        "metrics": outcome.metrics,
        "model": model_facts(resolved, sim),
        "run": { "steps": outcome.steps, "dt_s": resolved.simulation.dt, "wall_time_s": wall_time_s },
        "scenario": resolved,
    })
}

/// Facts of the built model that a reader of the results needs.
pub fn model_facts(resolved: &ResolvedScenario, sim: &Simulation) -> serde_json::Value {
    let friction = resolved.friction();
    let corner = sim.corner();
    let s = corner.suspension();
    let motor = resolved.motor.enabled;
    serde_json::json!({
        "structure": s.structure(),
        "total_mass_kg": corner.mass(),
        "static_tire_load_n": corner.static_load(),
        "natural_frequencies_hz": s.natural_frequencies(),
        "surface_peak_slip": friction.peak_slip(),
        "surface_peak_mu": friction.peak_mu(),
        "motor": motor,
        "eccentricity_case": if motor { Some(resolved.motor.eccentricity.case()) } else { None },
        "longitudinal_uemf_mode": if motor { Some(resolved.motor.longitudinal_uemf) } else { None },
        "uemf_stability_ratio": sim.uemf_stability_ratio(),
        "lead_in_dt_s": resolved.lead_in_dt(),
    })
}

/// Whether the window ended at the time limit before the manoeuvre completed.
pub fn unfinished(outcome: &Outcome) -> bool {
    outcome.stop == StopReason::TimeLimit
}

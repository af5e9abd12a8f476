//! The Floquet stability of the air gap over a speed range (`iwmsim stability`): the growth
//! rate at each speed, the contiguous unstable bands, a CSV table and a plot.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use iwmsim_core::units::kmh_to_ms;
use iwmsim_core::{Floquet, ResolvedScenario};
use rayon::prelude::*;

use crate::error::{Error, IoContext, Result};
use crate::plot::{Chart, Series, render};
use crate::write::write_atomic;

/// The analysis over a speed range.
#[derive(Debug, Clone)]
pub struct StabilityScan {
    /// Speeds \[km/h\].
    pub speeds_kmh: Vec<f64>,
    /// The analysis at each speed.
    pub results: Vec<Floquet>,
    /// Contiguous unstable bands: (from \[km/h\], to \[km/h\], largest growth rate \[1/s\]).
    pub bands: Vec<(f64, f64, f64)>,
}

impl StabilityScan {
    /// The largest growth rate over the range \[1/s\].
    pub fn worst(&self) -> f64 {
        self.results.iter().map(|f| f.growth_rate).fold(f64::NEG_INFINITY, f64::max)
    }
}

/// The Floquet analysis of `resolved`'s structure and motor from `from` to `to` km/h every
/// `step` km/h, in parallel. A scenario the static check would refuse is analysed anyway.
pub fn scan(resolved: &ResolvedScenario, (from, to, step): (f64, f64, f64)) -> Result<StabilityScan> {
    if !(from.is_finite() && to.is_finite() && (5.0..=300.0).contains(&from) && (from..=300.0).contains(&to)) {
        return Err(Error::Input(format!("invalid speed range --from-kmh {from} --to-kmh {to}: expected 5 <= from <= to <= 300 km/h")));
    }
    if !(step.is_finite() && step >= 0.05) {
        return Err(Error::Input(format!("invalid --step-kmh {step}: expected a step of at least 0.05 km/h")));
    }
    if !resolved.motor.enabled {
        return Err(Error::Input("the scenario has no motor (motor.enabled = false): nothing to analyse".into()));
    }
    let mut sc = resolved.scenario().clone();
    sc.motor.allow_unstable = true; // analyse it even if the static check would refuse it
    let sim = sc.build().map_err(|error| Error::Scenario { origin: resolved.name.clone(), error })?;
    let n = ((to - from) / step).floor() as usize + 1;
    let speeds_kmh: Vec<f64> = (0..n).map(|k| from + k as f64 * step).collect();
    let results: Vec<Floquet> = speeds_kmh.par_iter().filter_map(|v| sim.floquet(kmh_to_ms(*v))).collect();
    let mut bands: Vec<(f64, f64, f64)> = Vec::new();
    for (v, f) in speeds_kmh.iter().zip(&results) {
        if f.growth_rate > 0.0 {
            match bands.last_mut() {
                Some(b) if (*v - b.1 - step).abs() < 1e-9 => {
                    b.1 = *v;
                    b.2 = b.2.max(f.growth_rate);
                }
                _ => bands.push((*v, *v, f.growth_rate)),
            }
        }
    }
    Ok(StabilityScan { speeds_kmh, results, bands })
}

/// Writes `stability.csv` and the plot (`stability.svg`, `stability.png`) into `out`; returns
/// the CSV's path. `structure` names the structure in the title.
pub fn write(scan: &StabilityScan, structure: &str, out: &Path) -> Result<PathBuf> {
    std::fs::create_dir_all(out).io("create the output folder", out)?;
    let mut csv = String::from("v [km/h],multiplier [-],growth_rate [1/s],period [s],mean_stiffness_ratio [-],peak_stiffness_ratio [-]\n");
    for (v, f) in scan.speeds_kmh.iter().zip(&scan.results) {
        let _ = writeln!(csv, "{v},{},{},{},{},{}", f.multiplier, f.growth_rate, f.period, f.mean_stiffness_ratio, f.peak_stiffness_ratio);
    }
    let path = out.join("stability.csv");
    write_atomic(&path, csv.as_bytes())?;
    let chart = Chart::new(
        format!("Floquet growth rate of the stator-rotor gap, {structure}"),
        "speed [km/h]",
        "growth rate ln(ρ)/T [1/s] (> 0 unstable)",
        vec![Series::new("growth rate", scan.speeds_kmh.iter().zip(&scan.results).map(|(v, f)| (*v, f.growth_rate)).collect())],
    );
    render(&chart, &out.join("stability"))?;
    Ok(path)
}

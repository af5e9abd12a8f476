//! The evaluation of a point: its scenario, its figures (runs, model facts, the linear analysis,
//! the motor alone), its objectives and its constraint violation.

use std::collections::BTreeMap;

use iwmsim_core::ResolvedScenario;
use iwmsim_core::units::kmh_to_ms;
use rayon::prelude::*;
use serde_json::Value;

use super::pso::Evaluation;
use super::{Kind, Objective, Problem, Record, kind};
use crate::error::{Error, Result};
use crate::overrides::Override;
use crate::scenario_file;
use crate::sweep::fnv1a;

impl Problem {
    /// The bounds the optimiser searches: ln of the bounds of a logarithmic parameter.
    pub(super) fn search_bounds(&self) -> (Vec<f64>, Vec<f64>) {
        let map = |v: &[f64]| v.iter().zip(&self.log).map(|(x, l)| if *l { x.ln() } else { *x }).collect();
        (map(&self.lo), map(&self.hi))
    }

    /// The parameter values of a point in the optimiser's coordinates (exp of a logarithmic
    /// one, kept inside its bounds against rounding).
    pub(super) fn values(&self, u: &[f64]) -> Vec<f64> {
        u.iter().zip(&self.log).enumerate().map(|(d, (x, l))| if *l { x.exp().clamp(self.lo[d], self.hi[d]) } else { *x }).collect()
    }

    /// The overrides of the point `x` (the fixed ones, then the parameters).
    pub fn overrides(&self, x: &[f64]) -> Vec<Override> {
        let mut o = self.fixed.clone();
        o.extend(self.paths.iter().zip(x).map(|(p, v)| Override::new(p.clone(), *v)));
        o
    }

    /// The resolved scenario of `x` (with the first road seed, if the problem has seeds).
    pub fn scenario(&self, x: &[f64]) -> Result<ResolvedScenario> {
        self.resolve_at(x, self.seeds.first().copied())
    }

    /// The resolved scenario of `x` with road seed `seed` (the scenario's own without one).
    pub(super) fn resolve_at(&self, x: &[f64], seed: Option<u64>) -> Result<ResolvedScenario> {
        let mut o = self.overrides(x);
        if let Some(s) = seed {
            o.push(Override::new("seed", s as i64));
        }
        scenario_file::resolve(&self.base, &o)
    }

    /// The objective values and violation of a point's figures.
    pub fn evaluation(&self, figures: &BTreeMap<String, f64>) -> Evaluation {
        let get = |f: &str| figures.get(f).copied().unwrap_or(f64::NAN);
        let objectives: Vec<f64> = self.spec.objective.iter().map(|o| objective_value(o, &get)).collect();
        let mut violation = 0.0;
        for c in &self.spec.constraint {
            let v = get(&c.figure);
            if !v.is_finite() {
                violation = f64::INFINITY;
                continue;
            }
            let rel = |bound: f64, past: f64| if bound == 0.0 { past } else { past / bound.abs() };
            if let Some(min) = c.min {
                violation += rel(min, (min - v).max(0.0));
            }
            if let Some(max) = c.max {
                violation += rel(max, (v - max).max(0.0));
            }
        }
        if objectives.iter().any(|o| !o.is_finite()) {
            violation = f64::INFINITY;
        }
        Evaluation { objectives, violation }
    }

    /// Computes the figures of the point `x`: runs over the seeds (in parallel) if a run figure
    /// is named, the linear analysis and the motor figures if named.
    pub fn evaluate(&self, x: &[f64]) -> Record {
        match self.figures_of(x) {
            Ok(figures) => {
                let eval = self.evaluation(&figures);
                Record { figures, error: None, eval }
            }
            Err(e) => Record {
                figures: BTreeMap::new(),
                error: Some(e.to_string()),
                eval: Evaluation { objectives: vec![f64::NAN; self.objective_names.len()], violation: f64::INFINITY },
            },
        }
    }

    pub(super) fn figures_of(&self, x: &[f64]) -> Result<BTreeMap<String, f64>> {
        let mut out = BTreeMap::new();
        let base = self.resolve_at(x, None)?;
        let wanted = |k: Kind| self.figures.iter().filter(move |f| kind(f) == k);
        if wanted(Kind::Run).next().is_some() {
            let seeds: Vec<Option<u64>> = if self.seeds.is_empty() { vec![None] } else { self.seeds.iter().copied().map(Some).collect() };
            let runs: Vec<Result<Value>> = seeds
                .par_iter()
                .map(|seed| match seed {
                    None => run_summary(&base),
                    Some(_) => run_summary(&self.resolve_at(x, *seed)?),
                })
                .collect();
            // A vehicle's corners' metrics by their suffixed names (a quarter car's are flat).
            let runs: Vec<serde_json::Map<String, Value>> =
                runs.into_iter().map(|r| r.map(|r| crate::sweep::flat_table(&r["metrics"]))).collect::<Result<_>>()?;
            for f in wanted(Kind::Run) {
                let mut sum = 0.0;
                for (s, r) in seeds.iter().zip(&runs) {
                    let v = r.get(f.as_str()).unwrap_or(&Value::Null);
                    let seed = s.map_or_else(|| "the scenario's seed".to_string(), |s| format!("seed {s}"));
                    sum += v.as_f64().ok_or_else(|| {
                        Error::Input(format!(
                            "figure `{f}` is absent from the run with {seed} (it does not apply to this manoeuvre, or the run ended early)"
                        ))
                    })?;
                }
                out.insert(f.clone(), sum / seeds.len() as f64);
            }
        }
        if wanted(Kind::Model).next().is_some() {
            // Built, not run: the static check and the Floquet analysis at the manoeuvre's speed.
            let mut sc = base.scenario().clone();
            sc.motor.allow_unstable = true; // the figure is wanted even where a run would be refused
            let sim = sc.build().map_err(|error| Error::Scenario { origin: base.name.clone(), error })?;
            let floquet = sim.floquet(kmh_to_ms(base.manoeuvre.speed_kmh()));
            let facts = serde_json::to_value(crate::summary::ModelFacts::of(&base, &sim)).unwrap_or_default();
            for f in wanted(Kind::Model) {
                let v = match f.as_str() {
                    "stability.growth_rate_per_s" => floquet.as_ref().map(|q| q.growth_rate),
                    "stability.multiplier" => floquet.as_ref().map(|q| q.multiplier),
                    "stability.peak_stiffness_ratio" => floquet.as_ref().map(|q| q.peak_stiffness_ratio),
                    m => facts[m.trim_start_matches("model.")].as_f64(),
                };
                let v = v.ok_or_else(|| Error::Input(format!("figure `{f}` needs the motor: the scenario has motor.enabled = false")))?;
                out.insert(f.clone(), v);
            }
        }
        if wanted(Kind::Linear).next().is_some() {
            let l = crate::linear::linearise(&base)?;
            let band = crate::linear::IsoBand::of(&base, None);
            let speed = base.manoeuvre.speed_kmh();
            let rms = crate::linear::ride_rms(&l.model, &band, kmh_to_ms(speed));
            let wants_peaks = wanted(Kind::Linear).any(|f| f.starts_with("linear.peak_"));
            let peaks = if wants_peaks { crate::linear::peaks(&l.model, 0.1, 1000.0) } else { Vec::new() };
            for f in wanted(Kind::Linear) {
                let name = f.trim_start_matches("linear.");
                let v = match name {
                    "sma_rms_m_s2" => rms.sma_m_s2,
                    "rs_rms_m" => rms.rs_m,
                    "td_rms_m" => rms.td_m,
                    "eps_y_rms_m" => rms.eps_y_m,
                    peak => peaks.iter().find(|p| Some(p.0) == peak.strip_prefix("peak_")).map_or(f64::NAN, |p| p.1),
                };
                out.insert(f.clone(), v);
            }
        }
        if wanted(Kind::Motor).next().is_some() {
            if !base.motor.enabled {
                return Err(Error::Input("motor figures need the motor: the scenario has motor.enabled = false".into()));
            }
            let (on, off) = base.window_deg();
            let settings = crate::srm_map::MapSettings {
                speed_kmh: base.manoeuvre.speed_kmh(),
                r_e: base.quarter_car.r_e,
                dt: base.simulation.dt,
                warmup: 2,
                measure: 4,
                integrator: base.simulation.integrator,
            };
            let cell = crate::srm_map::fig5_map(&base.motor, settings, &[on], &[off])[0];
            for f in wanted(Kind::Motor) {
                let v = match f.as_str() {
                    "motor.torque_mean_n_m" => cell.stats.mean,
                    "motor.torque_std_n_m" => cell.stats.std,
                    _ => cell.stats.peak_current,
                };
                out.insert(f.clone(), v);
            }
        }
        Ok(out)
    }

    /// The key of the problem for resuming: the version, the problem without `iterations`, and
    /// the resolved base scenario (at the lower bounds: the fixed overrides alone need not make a
    /// valid scenario, e.g. a θ_off below the default θ_on with θ_on a parameter).
    pub(super) fn key(&self) -> Result<String> {
        let mut spec = self.spec.clone();
        spec.swarm.iterations = 0;
        let base = scenario_file::resolve(&self.base, &self.overrides(&self.lo))?;
        Ok(fnv1a(&format!(
            "{}{}{}",
            env!("CARGO_PKG_VERSION"),
            serde_json::to_string(&spec).unwrap_or_default(),
            serde_json::to_string(&base).unwrap_or_default()
        )))
    }
}

/// `Σ w·figure` over `minimize` minus `Σ w·figure` over `maximize`, in the tables' (sorted)
/// order: the number `iwmsim optimize` reports, recomputable from a run's summary.
pub fn objective_value(o: &Objective, figure: &dyn Fn(&str) -> f64) -> f64 {
    let mut v = 0.0;
    for (f, w) in &o.minimize {
        v += w * figure(f);
    }
    for (f, w) in &o.maximize {
        v -= w * figure(f);
    }
    v
}

pub(super) fn num(v: &toml::Value) -> Option<f64> {
    match v {
        toml::Value::Float(f) => Some(*f),
        toml::Value::Integer(i) => Some(*i as f64),
        _ => None,
    }
}

/// One run's summary (metrics and model facts), as `iwmsim run` writes it.
pub(super) fn run_summary(resolved: &ResolvedScenario) -> Result<Value> {
    let sim = resolved.build().map_err(|error| Error::Scenario { origin: resolved.name.clone(), error })?;
    let outcome = sim.run(&mut iwmsim_core::NoRecorder).map_err(|error| Error::Scenario { origin: resolved.name.clone(), error })?;
    Ok(crate::summary::RunSummary::of(resolved, &sim, &outcome, 0.0).to_value())
}

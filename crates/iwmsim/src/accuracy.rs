//! The multirate integrator against the reference (`iwmsim accuracy`): the headline metrics of a
//! scenario run both ways, each with the reference's own conditioning floor and the tolerance
//! the multirate result must meet (docs/MODEL.md §8).
//!
//! The **floor** of a metric is the largest change the reference itself shows when the chopping
//! current limit moves by ±1e-5 A: a chopper edge then falls on another 10 µs sample, which moves
//! the peak UEMF by up to a few 1e-3 and, inside a Floquet-unstable speed band, every ride metric
//! by percent. A difference below it cannot be told from the reference's own sampling. The
//! **tolerance** is `max(1e-4 |reference|, 2 × floor)`.

use iwmsim_core::{Integrator, Metrics, NoRecorder, ResolvedScenario};
use rayon::prelude::*;
use serde::Serialize;

use crate::error::{Error, Result};
use crate::{Override, Source};

/// Reads one metric (None where it does not apply).
pub type MetricOf = fn(&Metrics) -> Option<f64>;

/// The headline metrics the multirate integrator must reproduce: name, and how to read it.
pub const HEADLINE: [(&str, MetricOf); 15] = [
    ("braking_distance_m", |m| m.vehicle.braking_distance_m),
    ("braking_duration_s", |m| m.vehicle.braking_duration_s),
    ("mean_deceleration_m_s2", |m| m.vehicle.mean_deceleration_m_s2),
    ("sma_rms_m_s2", |m| Some(m.vehicle.sma_rms_m_s2)),
    ("rs_rms_m", |m| Some(m.corner().rs_rms_m)),
    ("td_rms_m", |m| Some(m.corner().td_rms_m)),
    ("motor_torque_mean_n_m", |m| Some(m.corner().motor_torque_mean_n_m)),
    ("motor_braking_energy_j", |m| Some(m.corner().motor_braking_energy_j)),
    ("recovered_energy_j", |m| m.corner().recovered_energy_j),
    ("uemf_vertical_rms_n", |m| Some(m.corner().uemf_vertical_rms_n)),
    ("uemf_vertical_peak_n", |m| Some(m.corner().uemf_vertical_peak_n)),
    ("uemf_longitudinal_rms_n", |m| Some(m.corner().uemf_longitudinal_rms_n)),
    ("uemf_longitudinal_peak_n", |m| Some(m.corner().uemf_longitudinal_peak_n)),
    ("min_air_gap_m", |m| m.corner().min_air_gap_m),
    ("energy_per_km_wh", |m| m.vehicle.energy_per_km_wh),
];

/// A vehicle's metrics beyond [`HEADLINE`] (whose corner metrics are the first corner's, a
/// vehicle's front left or front): its pitch and the first rear corner's (the half car's rear,
/// the full vehicle's rear left; None for the quarter car, so not compared). A full vehicle's
/// yaw rate and lateral deviation are left out: in a straight stop they are the road's
/// micrometres, which a relative tolerance cannot judge (the multirate full-car test compares
/// them in a turn).
pub const VEHICLE: [(&str, MetricOf); 9] = [
    ("peak_pitch_rad", |m| m.vehicle.peak_pitch_rad),
    ("front_brake_energy_share", |m| m.vehicle.front_brake_energy_share),
    ("rs_rms_m_r", |m| rear(m).map(|c| c.rs_rms_m)),
    ("td_rms_m_r", |m| rear(m).map(|c| c.td_rms_m)),
    ("motor_braking_energy_j_r", |m| rear(m).map(|c| c.motor_braking_energy_j)),
    ("uemf_vertical_rms_n_r", |m| rear(m).map(|c| c.uemf_vertical_rms_n)),
    ("uemf_vertical_peak_n_r", |m| rear(m).map(|c| c.uemf_vertical_peak_n)),
    ("uemf_longitudinal_rms_n_r", |m| rear(m).map(|c| c.uemf_longitudinal_rms_n)),
    ("min_air_gap_m_r", |m| rear(m).and_then(|c| c.min_air_gap_m)),
];

/// The first rear corner's metrics: the second half of the corners starts with it (none for
/// the quarter car).
fn rear(m: &Metrics) -> Option<&iwmsim_core::metrics::CornerMetrics> {
    let n = m.corners.len();
    if n > 1 { m.corners.get(n / 2) } else { None }
}

/// The relative part of the tolerance.
pub const RELATIVE_TOLERANCE: f64 = 1e-4;

/// The move of the current limit that defines the floor \[A\].
pub const CURRENT_LIMIT_NUDGE_A: f64 = 1e-5;

/// The wider move that gives [`MetricCheck::wide_floor`] \[A\].
pub const WIDE_NUDGE_A: f64 = 1e-4;

/// The move of the initial speed that gives [`MetricCheck::wide_floor`] in a driven window
/// \[km/h\]: there the drive sets the chopping current at every sample, so no move of the
/// current limit reaches a chopper decision, while this one (2.5·10⁻⁸ of 40 km/h) moves some.
pub const DRIVEN_SPEED_NUDGE_KMH: f64 = 1e-6;

/// One metric both ways.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MetricCheck {
    /// Metric name, as in `summary.json`.
    pub metric: &'static str,
    /// The reference's value.
    pub reference: f64,
    /// The multirate integrator's value.
    pub multirate: f64,
    /// |multirate − reference|.
    pub difference: f64,
    /// The reference's conditioning floor (module docs).
    pub floor: f64,
    /// max(1e-4 |reference|, 2 × floor).
    pub tolerance: f64,
    /// difference ≤ tolerance.
    pub pass: bool,
    /// The reference's change when the current limit moves by ±1e-4 A instead: where no
    /// chopper decision moves at ±1e-5 A, the floor is 0 and misses the conditioning this shows.
    /// In a driven window, which no move of the current limit reaches, the change when the
    /// initial speed moves by ±[`DRIVEN_SPEED_NUDGE_KMH`].
    pub wide_floor: f64,
}

/// A scenario both ways.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Comparison {
    /// The scenario's name.
    pub scenario: String,
    /// One row per headline metric that applies (braking metrics only for a stop).
    pub metrics: Vec<MetricCheck>,
    /// Wall time of the reference run \[s\].
    pub reference_wall_s: f64,
    /// Wall time of the multirate run \[s\].
    pub multirate_wall_s: f64,
}

impl Comparison {
    /// Whether every metric is within its tolerance.
    pub fn pass(&self) -> bool {
        self.metrics.iter().all(|m| m.pass)
    }

    /// The largest difference in units of the tolerance.
    pub fn worst(&self) -> Option<&MetricCheck> {
        self.metrics.iter().max_by(|a, b| ratio(a).total_cmp(&ratio(b)))
    }
}

/// difference / tolerance (0 where both are 0).
pub fn ratio(m: &MetricCheck) -> f64 {
    if m.tolerance > 0.0 {
        m.difference / m.tolerance
    } else if m.difference == 0.0 {
        0.0
    } else {
        f64::INFINITY
    }
}

/// Runs `resolved` with the reference integrator, four times more with the current limit moved
/// by ±1e-5 A and ±1e-4 A (in a driven window, the initial speed by ±1e-6 km/h instead of the
/// second), and with the multirate integrator (whatever `simulation.integrator` says), in
/// parallel, and compares the headline metrics. A run that fails is an error naming it.
pub fn compare(resolved: &ResolvedScenario) -> Result<Comparison> {
    let base = resolved.scenario().clone();
    let variant = |integrator: Integrator, nudge: f64| {
        let mut s = base.clone();
        s.simulation.integrator = integrator;
        s.motor.control.current_limit += nudge;
        s
    };
    let driven = resolved.build().map_err(|error| Error::Scenario { origin: resolved.name.clone(), error })?.driven();
    let wide = |sign: f64| {
        if driven {
            let mut s = variant(Integrator::Reference, 0.0);
            *s.manoeuvre.speed_kmh_mut() += sign * DRIVEN_SPEED_NUDGE_KMH;
            let label = if sign > 0.0 { "reference, initial speed +1e-6 km/h" } else { "reference, initial speed -1e-6 km/h" };
            (label, s)
        } else {
            let label = if sign > 0.0 { "reference, current limit +1e-4 A" } else { "reference, current limit -1e-4 A" };
            (label, variant(Integrator::Reference, sign * WIDE_NUDGE_A))
        }
    };
    let runs = [
        ("reference", variant(Integrator::Reference, 0.0)),
        ("reference, current limit +1e-5 A", variant(Integrator::Reference, CURRENT_LIMIT_NUDGE_A)),
        ("reference, current limit -1e-5 A", variant(Integrator::Reference, -CURRENT_LIMIT_NUDGE_A)),
        ("multirate", variant(Integrator::Multirate, 0.0)),
        wide(1.0),
        wide(-1.0),
    ];
    let results: Vec<Result<(Metrics, f64)>> = runs
        .par_iter()
        .map(|(label, s)| {
            let origin = format!("{} ({label})", resolved.name);
            let sim = s.resolve().and_then(|r| r.build()).map_err(|error| Error::Scenario { origin: origin.clone(), error })?;
            let start = std::time::Instant::now();
            let outcome = sim.run(&mut NoRecorder).map_err(|error| Error::Input(format!("{origin}: the run failed: {error}")))?;
            Ok((outcome.metrics, start.elapsed().as_secs_f64()))
        })
        .collect();
    let mut out = Vec::with_capacity(runs.len());
    for r in results {
        out.push(r?);
    }
    let [(reference, ref_wall), (plus, _), (minus, _), (fast, fast_wall), (wide_plus, _), (wide_minus, _)] =
        <[_; 6]>::try_from(out).expect("six runs");
    let metrics = HEADLINE
        .iter()
        .chain(&VEHICLE)
        .filter_map(|(name, get)| {
            let (r, f) = (get(&reference)?, get(&fast)?);
            let change = |a: &Metrics, b: &Metrics| [get(a), get(b)].into_iter().flatten().map(|x| (x - r).abs()).fold(0.0, f64::max);
            let floor = change(&plus, &minus);
            let wide_floor = change(&wide_plus, &wide_minus);
            let tolerance = (RELATIVE_TOLERANCE * r.abs()).max(2.0 * floor);
            let difference = (f - r).abs();
            Some(MetricCheck {
                metric: name,
                reference: r,
                multirate: f,
                difference,
                floor,
                tolerance,
                pass: difference <= tolerance,
                wide_floor,
            })
        })
        .collect();
    Ok(Comparison { scenario: resolved.name.clone(), metrics, reference_wall_s: ref_wall, multirate_wall_s: fast_wall })
}

/// One case of the accuracy study: a name, the scenario's source and overrides.
#[derive(Debug, Clone)]
pub struct StudyCase {
    /// Short name.
    pub name: &'static str,
    /// The scenario.
    pub source: Source,
    /// Overrides on it.
    pub overrides: Vec<Override>,
    /// The one metric of this case that the study documents as ill-conditioned beyond its floor
    /// (docs/MODEL.md §8): no chopper decision moves at ±1e-5 A (or none can, in a driven
    /// window), so its floor is 0, but one does at ±1e-4 A (at ±1e-6 km/h of the initial speed,
    /// in a driven window). That metric is held to twice its [`MetricCheck::wide_floor`]
    /// instead.
    pub known_exception: Option<&'static str>,
}

/// How a study case came out.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// Every metric within its tolerance.
    Pass,
    /// Every metric within its tolerance but the case's documented exception, which is beyond
    /// it and within twice its wide floor ([`MetricCheck::wide_floor`]).
    KnownException,
    /// Some metric beyond what the case allows.
    Fail,
}

/// A comparison with its verdict, as `iwmsim accuracy` reports it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Judged {
    /// How it came out.
    pub verdict: Verdict,
    /// The metric held to its wide floor instead of its tolerance, if the case has one.
    pub known_exception: Option<&'static str>,
    /// The comparison itself.
    #[serde(flatten)]
    pub comparison: Comparison,
}

impl Judged {
    /// Judges `comparison`, with `known_exception` the metric that may instead stay within
    /// twice its [`MetricCheck::wide_floor`] (None: every metric within its tolerance).
    pub fn new(comparison: Comparison, known_exception: Option<&'static str>) -> Self {
        let verdict = if comparison.pass() {
            Verdict::Pass
        } else if comparison.metrics.iter().all(|m| m.pass || excepted(known_exception, m)) {
            Verdict::KnownException
        } else {
            Verdict::Fail
        };
        Self { verdict, known_exception, comparison }
    }

    /// Whether `m`, beyond its tolerance, is the documented exception within its wide floor.
    pub fn is_excepted(&self, m: &MetricCheck) -> bool {
        !m.pass && excepted(self.known_exception, m)
    }
}

/// Whether `m` is the metric `known_exception` names and within twice its wide floor.
fn excepted(known_exception: Option<&str>, m: &MetricCheck) -> bool {
    known_exception == Some(m.metric) && m.difference <= 2.0 * m.wide_floor
}

impl StudyCase {
    /// This case's verdict on `cmp`, its comparison.
    pub fn judge(&self, cmp: Comparison) -> Judged {
        Judged::new(cmp, self.known_exception)
    }
}

/// The cases the multirate integrator is checked on (docs/MODEL.md §8): both structures at
/// their defaults, ISO A and C, ε_x 0 and 0.4, ε_x(D), hard and soft chopping, 20–80 km/h, the
/// shipped cruise (idle) and two driven cruises, a locked wheel, the cobblestone stop, the
/// Magic Formula tyre with and without transient slip, and the half car.
pub fn study_cases() -> Vec<StudyCase> {
    let case = |name, source: Source, overrides: &[(&str, toml::Value)]| StudyCase {
        name,
        source,
        overrides: overrides.iter().map(|(k, v)| Override::new(*k, v.clone())).collect(),
        known_exception: None,
    };
    let dvas = ("suspension.structure", toml::Value::from("dvas"));
    let speed = |v: f64| ("manoeuvre.speed_kmh", toml::Value::from(v));
    let iso = |c: &str| ("road.profile.class", toml::Value::from(c));
    let ex = ("motor.eccentricity.static_x", toml::Value::from(0.4));
    let exd = ("motor.eccentricity.dynamic_x", toml::Value::from(true));
    let soft = ("motor.control.mode", toml::Value::from("soft"));
    let drive = ("motor.mode", toml::Value::from("drive"));
    let five = ("manoeuvre.duration_s", toml::Value::from(5.0));
    let relax = ("tire.relaxation.kind", toml::Value::from("length"));
    let sigma = |l: f64| ("tire.relaxation.length", toml::Value::from(l));
    let half = ("vehicle.kind", toml::Value::from("half"));
    let d = || Source::Default;
    let preset = |p: &str| Source::Preset(p.into());
    vec![
        case("traditional, 40 km/h, ISO-A (default)", d(), &[]),
        case("DVAS, 40 km/h, ISO-A", d(), std::slice::from_ref(&dvas)),
        case("traditional, 20 km/h", d(), &[speed(20.0)]),
        case("traditional, 80 km/h", d(), &[speed(80.0)]),
        case("DVAS, 80 km/h", d(), &[dvas.clone(), speed(80.0)]),
        case("traditional, 60 km/h, ISO-C", d(), &[speed(60.0), iso("C")]),
        case("DVAS, 60 km/h, ISO-C", d(), &[dvas.clone(), speed(60.0), iso("C")]),
        case("traditional, ε_x 0.4, 40 km/h", d(), std::slice::from_ref(&ex)),
        case("DVAS, ε_x 0.4, 80 km/h", d(), &[dvas.clone(), ex.clone(), speed(80.0)]),
        case("traditional, ε_x(D), 60 km/h", d(), &[exd.clone(), speed(60.0)]),
        case("DVAS, ε_x 0.4 + ε_x(D), 60 km/h, ISO-C", d(), &[dvas.clone(), ex.clone(), exd.clone(), speed(60.0), iso("C")]),
        case("traditional, soft chopping, 40 km/h", d(), std::slice::from_ref(&soft)),
        StudyCase {
            known_exception: Some("uemf_vertical_rms_n"),
            ..case("DVAS, soft chopping, 80 km/h", d(), &[dvas.clone(), soft.clone(), speed(80.0)])
        },
        case("cruise, ISO-C, 60 km/h (preset)", preset("cruise-iso-c-60kmh"), &[]),
        case("cruise, DVAS, ISO-C, 60 km/h", preset("cruise-iso-c-60kmh"), std::slice::from_ref(&dvas)),
        // The reference's own UEMF peak moves by 1.7e-4 relative when the initial speed moves by
        // 1e-6 km/h; no move of the current limit reaches a driven window, so its floor is 0
        // (docs/MODEL.md §8, "The exceptions").
        StudyCase {
            known_exception: Some("uemf_vertical_peak_n"),
            ..case(
                "driven cruise, traditional, ISO-A, 40 km/h",
                preset("cruise-iso-c-60kmh"),
                &[drive.clone(), five.clone(), iso("A"), speed(40.0)],
            )
        },
        case("driven cruise, DVAS, ISO-A, 60 km/h", preset("cruise-iso-c-60kmh"), &[drive.clone(), five.clone(), dvas.clone(), iso("A")]),
        case("locked wheel, 80 km/h (preset)", preset("locked-wheel-asphalt-80kmh"), &[]),
        case("cobblestone, 40 km/h (preset)", preset("fig7-cobblestone-40kmh"), &[]),
        case("Magic Formula, dry, 80 km/h (preset)", preset("mf-dry-asphalt"), &[speed(80.0)]),
        case("Magic Formula, dry, transient slip σ 0.15 m, 80 km/h", preset("mf-dry-asphalt"), &[speed(80.0), relax.clone(), sigma(0.15)]),
        case(
            "Magic Formula, wet, transient slip σ 0.3 m, DVAS, 40 km/h",
            preset("mf-wet-asphalt"),
            &[relax.clone(), sigma(0.3), dvas.clone()],
        ),
        case("Burckhardt, transient slip σ 0.05 m, 80 km/h", d(), &[speed(80.0), relax.clone(), sigma(0.05)]),
        case("half car, DVAS, 80 km/h", d(), &[half.clone(), dvas.clone(), speed(80.0)]),
        case(
            "half car, traditional, wet cobblestone, 40 km/h",
            d(),
            &[half.clone(), ("road.surface", toml::Value::from("wet_cobblestone"))],
        ),
    ]
}

/// Runs every study case ([`study_cases`]) through [`compare`], one after the other (each
/// comparison runs its runs in parallel), with `extra` overrides on top of each case's (e.g. a
/// macro step for the convergence study).
pub fn study(extra: &[Override]) -> Result<Vec<(StudyCase, Comparison)>> {
    study_cases()
        .into_iter()
        .map(|c| {
            let overrides: Vec<Override> = c.overrides.iter().chain(extra).cloned().collect();
            let resolved = crate::scenario_file::resolve(&c.source, &overrides)?;
            let cmp = compare(&resolved)?;
            Ok((c, cmp))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(metric: &'static str, difference: f64, tolerance: f64, wide_floor: f64) -> MetricCheck {
        MetricCheck {
            metric,
            reference: 1.0,
            multirate: 1.0 + difference,
            difference,
            floor: 0.0,
            tolerance,
            pass: difference <= tolerance,
            wide_floor,
        }
    }

    fn comparison(metrics: Vec<MetricCheck>) -> Comparison {
        Comparison { scenario: "synthetic".into(), metrics, reference_wall_s: 0.0, multirate_wall_s: 0.0 }
    }

    /// The verdict: the documented exception is held to twice its wide floor, and only it.
    #[test]
    fn verdict_holds_only_the_known_exception_to_its_wide_floor() {
        let case = |known_exception| StudyCase { name: "synthetic", source: Source::Default, overrides: vec![], known_exception };
        let ok = check("braking_distance_m", 1e-6, 1e-4, 0.0);
        let beyond_within_wide = check("uemf_vertical_rms_n", 9e-4, 1e-4, 5e-4);
        let beyond_wide = check("uemf_vertical_rms_n", 1.1e-3, 1e-4, 5e-4);
        let excepted = case(Some("uemf_vertical_rms_n"));
        let verdict = |c: &StudyCase, metrics: Vec<MetricCheck>| c.judge(comparison(metrics)).verdict;
        assert_eq!(verdict(&excepted, vec![ok.clone()]), Verdict::Pass);
        let judged = excepted.judge(comparison(vec![ok.clone(), beyond_within_wide.clone()]));
        assert_eq!(judged.verdict, Verdict::KnownException);
        assert!(judged.is_excepted(&beyond_within_wide) && !judged.is_excepted(&ok));
        assert_eq!(verdict(&excepted, vec![ok.clone(), beyond_wide]), Verdict::Fail);
        // Another metric beyond its tolerance fails the case, exception or not.
        let other = check("uemf_vertical_peak_n", 9e-4, 1e-4, 5e-4);
        assert_eq!(verdict(&excepted, vec![beyond_within_wide.clone(), other]), Verdict::Fail);
        // A case without the exception fails on the same comparison.
        assert_eq!(verdict(&case(None), vec![ok, beyond_within_wide]), Verdict::Fail);
    }
}

//! The study's ensemble: its configurations (structure, road, eccentricity), their runs at
//! every speed and seed, and the statistics over the seeds.

use std::fmt::Write as _;

use crate::overrides::Override;
use crate::summary::CaseRecord;
use crate::sweep::Case;

/// The three eccentricity cases of the paper (§4.2.1).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Ecc {
    /// ε_x = 0 (the dynamic ε_y from the suspension is always on).
    Zero,
    /// ε_x(D): zero-mean, the variance of ε_y (E15).
    Dynamic,
    /// Static ε_x = 0.4.
    Static,
}

impl Ecc {
    pub(super) const ALL: [Ecc; 3] = [Ecc::Zero, Ecc::Dynamic, Ecc::Static];

    pub(super) fn label(self) -> &'static str {
        match self {
            Ecc::Zero => "eps_x = 0",
            Ecc::Dynamic => "eps_x(D)",
            Ecc::Static => "eps_x = 0.4",
        }
    }

    /// The label in a figure legend.
    pub(super) fn symbol(self) -> &'static str {
        match self {
            Ecc::Zero => "ε_x = 0",
            Ecc::Dynamic => "ε_x(D)",
            Ecc::Static => "ε_x = 0.4",
        }
    }

    pub(super) fn sets(self) -> Vec<Override> {
        let (x, dynamic) = match self {
            Ecc::Zero => (0.0, false),
            Ecc::Dynamic => (0.0, true),
            Ecc::Static => (0.4, false),
        };
        vec![Override::new("motor.eccentricity.static_x", x), Override::new("motor.eccentricity.dynamic_x", dynamic)]
    }
}

/// One configuration of the study, run at every speed and seed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Config {
    pub(super) dvas: bool,
    pub(super) class: &'static str,
    pub(super) surface: &'static str,
    pub(super) ecc: Ecc,
}

impl Config {
    pub(super) fn sets(&self, speed: f64, seed: u64) -> Vec<Override> {
        let mut s = vec![
            Override::new("suspension.structure", if self.dvas { "dvas" } else { "traditional" }),
            Override::new("road.profile.class", self.class),
            Override::new("road.surface", self.surface),
            Override::new("manoeuvre.speed_kmh", speed),
            Override::new("seed", seed as i64),
        ];
        s.extend(self.ecc.sets());
        s
    }

    pub(super) fn describe(&self) -> String {
        format!("{}, ISO-{}, {}, {}", structure_label(self.dvas), self.class, self.surface.replace('_', " "), self.ecc.label())
    }
}

/// The structure's name in a table or a legend.
pub(super) fn structure_label(dvas: bool) -> &'static str {
    if dvas { "DVAS" } else { "traditional" }
}

/// The paper's Table 3 (SMA m/s², RS mm, TD mm) for 20, 40, 60, 80 km/h, parts a–d.
pub(super) const PAPER_TABLE3: [[[f64; 3]; 4]; 4] = [
    [[0.15, 1.32, 0.39], [0.21, 2.51, 0.57], [0.26, 2.85, 0.65], [0.29, 2.98, 0.80]],
    [[0.15, 1.32, 0.39], [0.21, 2.51, 0.57], [0.26, 2.85, 0.65], [0.29, 2.98, 0.80]],
    [[0.15, 1.08, 0.41], [0.22, 2.18, 0.59], [0.25, 2.87, 0.62], [0.31, 3.24, 0.88]],
    [[0.86, 6.61, 3.24], [0.91, 6.66, 3.23], [0.92, 7.29, 3.56], [1.13, 8.70, 4.33]],
];

pub(super) fn paper_table3(part: usize, speed: f64) -> Option<[f64; 3]> {
    [20.0, 40.0, 60.0, 80.0].iter().position(|v| *v == speed).map(|k| PAPER_TABLE3[part][k])
}

/// Statistics of one metric over the seeds.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Stat {
    pub(super) mean: f64,
    pub(super) std: f64,
    pub(super) first: f64,
    pub(super) n: usize,
}

impl Stat {
    pub(super) fn of(values: &[(u64, f64)]) -> Stat {
        let n = values.len();
        if n == 0 {
            return Stat { mean: f64::NAN, std: f64::NAN, first: f64::NAN, n };
        }
        let mean = values.iter().map(|v| v.1).sum::<f64>() / n as f64;
        let var = if n > 1 { values.iter().map(|v| (v.1 - mean).powi(2)).sum::<f64>() / (n - 1) as f64 } else { 0.0 };
        // The value of seed 1 itself: NaN (shown as "–") when seed 1's run failed.
        let first = values.iter().find(|v| v.0 == 1).map_or(f64::NAN, |v| v.1);
        Stat { mean, std: var.sqrt(), first, n }
    }

    pub(super) fn md(&self, scale: f64, digits: usize) -> String {
        let num = |x: f64| if x.is_finite() { format!("{:.*}", digits, x * scale) } else { "–".to_string() };
        match self.n {
            0 => "–".to_string(),
            // One seed: no spread to report, and the value is seed 1's only if it is seed 1.
            1 => num(self.mean),
            _ => format!("{} ± {} ({})", num(self.mean), num(self.std), num(self.first)),
        }
    }
}

/// The metrics the study reads, each a field of [`iwmsim_core::Metrics`] read by a function (the
/// compiler checks the names; the first corner's for a corner's metric).
pub(crate) mod metric {
    use iwmsim_core::Metrics;

    /// A metric of a run's metrics (None where it does not apply).
    pub(crate) type Of = fn(&Metrics) -> Option<f64>;

    /// `braking_distance_m`.
    pub(crate) const BRAKING_DISTANCE: Of = |m| m.vehicle.braking_distance_m;
    /// `braking_duration_s`.
    pub(crate) const BRAKING_DURATION: Of = |m| m.vehicle.braking_duration_s;
    /// `uemf_longitudinal_mean_n`.
    pub(crate) const UEMF_LONGITUDINAL_MEAN: Of = |m| Some(m.corner().uemf_longitudinal_mean_n);
    /// `sma_rms_m_s2`.
    pub(crate) const SMA_RMS: Of = |m| Some(m.vehicle.sma_rms_m_s2);
    /// `rs_rms_m`.
    pub(crate) const RS_RMS: Of = |m| Some(m.corner().rs_rms_m);
    /// `td_rms_m`.
    pub(crate) const TD_RMS: Of = |m| Some(m.corner().td_rms_m);
    /// `uemf_vertical_rms_n`.
    pub(crate) const UEMF_VERTICAL_RMS: Of = |m| Some(m.corner().uemf_vertical_rms_n);
    /// `uemf_vertical_peak_n`.
    pub(crate) const UEMF_VERTICAL_PEAK: Of = |m| Some(m.corner().uemf_vertical_peak_n);
    /// `uemf_longitudinal_rms_n`.
    pub(crate) const UEMF_LONGITUDINAL_RMS: Of = |m| Some(m.corner().uemf_longitudinal_rms_n);
    /// `bearing_force_rms_n`.
    pub(crate) const BEARING_FORCE_RMS: Of = |m| Some(m.corner().bearing_force_rms_n);
    /// `bearing_force_peak_n`.
    pub(crate) const BEARING_FORCE_PEAK: Of = |m| Some(m.corner().bearing_force_peak_n);
    /// `motor_torque_mean_n_m`.
    pub(crate) const MOTOR_TORQUE_MEAN: Of = |m| Some(m.corner().motor_torque_mean_n_m);
    /// `energy_per_km_wh`.
    pub(crate) const ENERGY_PER_KM: Of = |m| m.vehicle.energy_per_km_wh;
    /// `motor_efficiency`.
    pub(crate) const MOTOR_EFFICIENCY: Of = |m| m.corner().motor_efficiency;
}

/// The ensemble: every (config, speed, seed) case and its record.
pub(super) struct Ensemble {
    pub(super) cases: Vec<(Config, f64, u64)>,
    pub(super) results: Vec<CaseRecord>,
}

impl Ensemble {
    pub(super) fn stat(&self, config: &Config, speed: f64, metric: metric::Of) -> Stat {
        let values: Vec<(u64, f64)> = self
            .cases
            .iter()
            .zip(&self.results)
            .filter(|((c, v, _), _)| c == config && *v == speed)
            .filter_map(|((_, _, seed), r)| r.metrics.as_ref().and_then(metric).map(|x| (*seed, x)))
            .collect();
        Stat::of(&values)
    }

    pub(super) fn failures(&self) -> Vec<String> {
        self.cases
            .iter()
            .zip(&self.results)
            .filter(|(_, r)| !r.ok())
            .map(|((c, v, s), r)| format!("{} at {v} km/h, seed {s}: {}", c.describe(), r.error.as_deref().unwrap_or("?")))
            .collect()
    }
}

/// A statistics table's CSV header: `lead` (its key columns), then each `(name, unit)`'s mean,
/// standard deviation and seed 1's value over the road seeds.
pub(super) fn stat_header<'a>(lead: &str, columns: impl IntoIterator<Item = (&'a str, &'a str)>) -> String {
    let mut csv = String::from(lead);
    for (name, unit) in columns {
        let _ = write!(csv, ",{name} mean [{unit}],{name} std [{unit}],{name} seed1 [{unit}]");
    }
    csv
}

/// How the random-road values are summarised, in words.
pub(super) fn stat_caption(seeds: u64) -> String {
    if seeds == 1 {
        "One road seed (seed 1): each value is that run's, with no spread to report.".into()
    } else {
        format!("Every random-road value is the mean ± standard deviation over road seeds 1–{seeds}, with seed 1's value in brackets.")
    }
}

pub(super) fn configs() -> Vec<Config> {
    let mut v = Vec::new();
    for surface in ["dry_asphalt", "dry_cobblestone"] {
        for ecc in Ecc::ALL {
            v.push(Config { dvas: false, class: "A", surface, ecc });
        }
    }
    v.push(Config { dvas: false, class: "C", surface: "dry_asphalt", ecc: Ecc::Zero });
    for ecc in Ecc::ALL {
        v.push(Config { dvas: true, class: "C", surface: "dry_asphalt", ecc });
    }
    v
}

/// The sweep's cases of an ensemble: every configuration at every speed and seed, with the
/// overrides `before` first (the base of the study), then the configuration's; and beside each
/// case what it is, for the statistics.
pub(super) fn ensemble_cases(configs: &[Config], speeds: &[f64], seeds: u64, before: &[Override]) -> (Vec<Case>, Vec<(Config, f64, u64)>) {
    let mut cases = Vec::new();
    let mut runs = Vec::new();
    for config in configs {
        for &speed in speeds {
            for seed in 1..=seeds {
                runs.push(Case {
                    index: runs.len(),
                    values: vec![
                        ("suspension.structure".into(), (if config.dvas { "dvas" } else { "traditional" }).into()),
                        ("road.profile.class".into(), config.class.into()),
                        ("road.surface".into(), config.surface.into()),
                        ("eccentricity".into(), config.ecc.label().into()),
                        ("manoeuvre.speed_kmh".into(), speed.into()),
                    ],
                    seed: Some(seed),
                    overrides: [before, &config.sets(speed, seed)[..]].concat(),
                });
                cases.push((*config, speed, seed));
            }
        }
    }
    (runs, cases)
}

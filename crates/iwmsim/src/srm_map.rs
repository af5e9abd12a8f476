//! `iwmsim srm-map`: the SRM's static characteristics (paper Fig. 3) and its θ_on/θ_off braking
//! map (Fig. 5), as CSV tables and SVG/PNG plots.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use iwmsim_core::analysis::{TorqueStats, constant_speed_torque};
use iwmsim_core::motor::MotorConfig;
use iwmsim_core::motor::srm::{ChoppingParams, Magnetics, Srm, Topology};
use iwmsim_core::units::kmh_to_ms;
use iwmsim_core::{Integrator, ResolvedScenario};
use rayon::prelude::*;

use crate::error::{Error, Result};
use crate::plot::{Chart, HeatMap, Legend, Series, render, render_heat};
use crate::write::write_atomic;

/// Currents of the inductance and torque families of the paper's machine \[A\] (its chopping
/// current, 23 A, among them).
pub const FAMILY_CURRENTS: [f64; 6] = [5.0, 10.0, 15.0, 20.0, 23.0, 25.0];

/// The paper machine's chopping current \[A\], the scale of [`FAMILY_CURRENTS`].
const PAPER_RATED_A: f64 = 23.0;

/// The families' currents for a machine of chopping current `rated` \[A\]: the paper's scaled by
/// rated / 23 A and rounded to 0.01 A, for readable labels (exactly the paper's at 23 A).
pub fn family_currents(rated: f64) -> [f64; 6] {
    FAMILY_CURRENTS.map(|i| (rated * i / PAPER_RATED_A * 100.0).round() / 100.0)
}

/// The θ_on / θ_off grid of paper Fig. 5 \[deg\] (22–34° by 52–60° of the 8/6 machine's 60° pole
/// pitch), scaled to the pole pitch of `topology` (the same electrical angles).
pub fn fig5_grid(topology: &Topology) -> (Vec<f64>, Vec<f64>) {
    let scale = topology.pole_pitch_deg() / 60.0;
    ((22..=34).map(|a| f64::from(a) * scale).collect(), (52..=60).map(|a| f64::from(a) * scale).collect())
}

/// Settings of a Fig. 5 map.
#[derive(Debug, Clone, Copy)]
pub struct MapSettings {
    /// Vehicle speed \[km/h\] (the rotor turns at v / R_e).
    pub speed_kmh: f64,
    /// R_e \[m\].
    pub r_e: f64,
    /// Step \[s\].
    pub dt: f64,
    /// Electrical periods before the measurement.
    pub warmup: u32,
    /// Electrical periods measured.
    pub measure: u32,
    /// How the currents advance: RK4 (the reference) or the multirate integrator's update with
    /// one motor evaluation per step (the scenario's `simulation.integrator`).
    pub integrator: Integrator,
}

/// One cell of the map.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MapCell {
    /// θ_on \[deg\].
    pub theta_on_deg: f64,
    /// θ_off \[deg\].
    pub theta_off_deg: f64,
    /// The braking torque's mean and ripple.
    pub stats: TorqueStats,
}

/// Runs the Fig. 5 grid in parallel (each cell is independent; the result does not depend on
/// the number of threads).
pub fn fig5_map(motor: &MotorConfig, settings: MapSettings, ons: &[f64], offs: &[f64]) -> Vec<MapCell> {
    let srm = Srm::new(&motor.srm, Default::default(), motor.longitudinal_uemf);
    let omega = kmh_to_ms(settings.speed_kmh) / settings.r_e;
    let cells: Vec<(f64, f64)> = ons.iter().flat_map(|&on| offs.iter().map(move |&off| (on, off))).collect();
    cells
        .par_iter()
        .map(|&(on, off)| {
            let c = ChoppingParams { theta_on_deg: Some(on), theta_off_deg: Some(off), ..motor.control };
            MapCell {
                theta_on_deg: on,
                theta_off_deg: off,
                stats: constant_speed_torque(&srm, &c, omega, settings.dt, settings.warmup, settings.measure, settings.integrator),
            }
        })
        .collect()
}

/// Writes Fig. 3 (a–c) into `dir` as CSV + SVG + PNG; returns the file names written.
pub fn write_fig3(m: &Magnetics, rated: f64, dir: &Path, prefix: &str) -> Result<Vec<String>> {
    let family = family_currents(rated);
    let mut files = Vec::new();
    let deg = |x: f64| x.to_radians();
    // The rotor pole pitch and the aligned position (60° and 30° for the 8/6 machine).
    let pitch_deg = 360.0 / m.n_r();
    let pitch = pitch_deg.to_radians();
    let (mid, aligned) = (90.0 / m.n_r(), 180.0 / m.n_r());
    // (a) flux linkage against current at unaligned (0°), midway and aligned.
    // 0 to 30/23 of the chopping current (0–30 A for the paper's 23 A), in 120 steps.
    let step = rated * 30.0 / PAPER_RATED_A / 120.0;
    let currents: Vec<f64> = (0..=120).map(|k| step * k as f64).collect();
    let positions = [("unaligned, 0°".to_string(), 0.0), (format!("midway, {mid}°"), mid), (format!("aligned, {aligned}°"), aligned)];
    let mut csv = String::from("i [A],psi_unaligned [Wb],psi_midway [Wb],psi_aligned [Wb]\n");
    for &i in &currents {
        let _ = writeln!(csv, "{i},{},{},{}", m.eval(0.0, i).psi, m.eval(deg(mid), i).psi, m.eval(deg(aligned), i).psi);
    }
    let stem_a = format!("{prefix}fig3a_flux_linkage");
    files.push(csv_file(dir, &stem_a, &csv)?);
    let series = positions
        .iter()
        .map(|(name, a)| Series::new(name.as_str(), currents.iter().map(|&i| (i, m.eval(deg(*a), i).psi)).collect()))
        .collect();
    let chart =
        Chart::new("Fig. 3a  Flux linkage vs current", "phase current i [A]", "flux linkage ψ [Wb]", series).legend(Legend::LowerRight);
    files.extend(render(&chart, &dir.join(&stem_a))?);

    // (b) inductance ψ/i and (c) static torque against rotor angle, one line per current.
    let angles: Vec<f64> = (0..=240).map(|k| pitch_deg / 240.0 * k as f64).collect();
    let mut csv_b = String::from("theta [deg]");
    let mut csv_c = String::from("theta [deg]");
    for i in family {
        let _ = write!(csv_b, ",L_{i}A [H]");
        let _ = write!(csv_c, ",T_{i}A [N*m]");
    }
    csv_b.push('\n');
    csv_c.push('\n');
    for &a in &angles {
        let th = deg(a).min(pitch * (1.0 - 1e-12));
        let _ = write!(csv_b, "{a}");
        let _ = write!(csv_c, "{a}");
        for i in family {
            let p = m.eval(th, i);
            let _ = write!(csv_b, ",{}", m.inductance(th, i));
            let _ = write!(csv_c, ",{}", p.torque);
        }
        csv_b.push('\n');
        csv_c.push('\n');
    }
    let stem_b = format!("{prefix}fig3b_inductance");
    let stem_c = format!("{prefix}fig3c_static_torque");
    files.push(csv_file(dir, &stem_b, &csv_b)?);
    files.push(csv_file(dir, &stem_c, &csv_c)?);
    let fam = |f: &dyn Fn(f64, f64) -> f64| -> Vec<Series> {
        family
            .iter()
            .map(|&i| Series::new(format!("{i} A"), angles.iter().map(|&a| (a, f(deg(a).min(pitch * (1.0 - 1e-12)), i))).collect()))
            .collect()
    };
    let chart_b = Chart::new(
        format!("Fig. 3b  Phase inductance ψ/i vs rotor angle (0° unaligned, {aligned}° aligned)"),
        "rotor angle θ [°]",
        "inductance ψ/i [mH]",
        fam(&|th, i| 1e3 * m.inductance(th, i)),
    );
    files.extend(render(&chart_b, &dir.join(&stem_b))?);
    let chart_c = Chart::new(
        "Fig. 3c  Static phase torque vs rotor angle",
        "rotor angle θ [°]",
        "phase torque T_k [N·m]",
        fam(&|th, i| m.eval(th, i).torque),
    );
    files.extend(render(&chart_c, &dir.join(&stem_c))?);
    Ok(files)
}

fn csv_file(dir: &Path, stem: &str, text: &str) -> Result<String> {
    let name = format!("{stem}.csv");
    write_atomic(&dir.join(&name), text.as_bytes())?;
    Ok(name)
}

/// Writes Fig. 5 (a: mean braking torque, b: its standard deviation) into `dir`; returns the
/// file names written. The CSV holds the whole grid; the plots a line every 2° of θ_off.
pub fn write_fig5(cells: &[MapCell], settings: MapSettings, dir: &Path, prefix: &str) -> Result<Vec<String>> {
    let mut csv = String::from("theta_on [deg],theta_off [deg],T_b_mean [N*m],T_b_std [N*m],peak_current [A]\n");
    for c in cells {
        let _ = writeln!(csv, "{},{},{},{},{}", c.theta_on_deg, c.theta_off_deg, c.stats.mean, c.stats.std, c.stats.peak_current);
    }
    let stem = format!("{prefix}fig5_theta_on_off_map");
    let mut files = vec![csv_file(dir, &stem, &csv)?];
    let axis = |f: fn(&MapCell) -> f64| {
        let mut v: Vec<f64> = cells.iter().map(f).collect();
        v.sort_by(f64::total_cmp);
        v.dedup();
        v
    };
    let (ons, offs) = (axis(|c| c.theta_on_deg), axis(|c| c.theta_off_deg));
    let grid = |f: &dyn Fn(&TorqueStats) -> f64| -> Vec<Vec<f64>> {
        offs.iter()
            .map(|&off| {
                ons.iter()
                    .map(|&on| cells.iter().find(|c| c.theta_on_deg == on && c.theta_off_deg == off).map_or(f64::NAN, |c| f(&c.stats)))
                    .collect()
            })
            .collect()
    };
    // The optimum of the study: the strongest mean braking torque (the most negative).
    let best = cells.iter().min_by(|a, b| a.stats.mean.total_cmp(&b.stats.mean));
    let mark = best.map(|c| (c.theta_on_deg, c.theta_off_deg, format!("strongest: θ_on {}°, θ_off {}°", c.theta_on_deg, c.theta_off_deg)));
    let a = format!("{prefix}fig5a_mean_braking_torque");
    let b = format!("{prefix}fig5b_braking_torque_std");
    let at = format!("at {} km/h, current chopping at the scenario's limit", settings.speed_kmh);
    let map_a = HeatMap {
        title: format!("Fig. 5a  Mean braking torque T_b-mean {at}"),
        x_label: "turn-on angle θ_on [°]".into(),
        y_label: "turn-off angle θ_off [°]".into(),
        z_label: "mean torque T_b [N·m] (< 0 brakes)".into(),
        xs: ons.clone(),
        ys: offs.clone(),
        z: grid(&|s| s.mean),
        mark: mark.clone(),
    };
    files.extend(render_heat(&map_a, &dir.join(&a))?);
    let map_b = HeatMap {
        title: format!("Fig. 5b  Braking torque ripple T_b-std {at}"),
        z_label: "torque ripple σ(T_b) [N·m]".into(),
        z: grid(&|s| s.std),
        ..map_a
    };
    files.extend(render_heat(&map_b, &dir.join(&b))?);
    Ok(files)
}

/// What [`run`] did.
#[derive(Debug, Clone)]
pub struct SrmMapReport {
    /// Every cell of the Fig. 5 map.
    pub cells: Vec<MapCell>,
    /// The cell with the largest mean braking torque.
    pub strongest: MapCell,
    /// The cell with the least ripple.
    pub smoothest: MapCell,
    /// The files written, by name.
    pub files: Vec<String>,
}

/// The speed of `iwmsim srm-map` by default \[km/h\].
pub const DEFAULT_SPEED_KMH: f64 = 10.0;
/// The step of `iwmsim srm-map` by default \[s\].
pub const DEFAULT_DT: f64 = 1e-5;

/// What a map is of, as its folder's manifest records it ([`crate::folder`]).
pub fn inputs(resolved: &ResolvedScenario, speed_kmh: f64, dt: f64) -> serde_json::Value {
    serde_json::json!({"scenario": resolved, "speed_kmh": speed_kmh, "dt": dt})
}

/// The default folder of `iwmsim srm-map` ([`crate::folder::default_dir`]).
pub fn default_out(resolved: &ResolvedScenario, speed_kmh: f64, dt: f64) -> Result<PathBuf> {
    let defaults = inputs(&crate::folder::default_scenario()?, DEFAULT_SPEED_KMH, DEFAULT_DT);
    Ok(crate::folder::default_dir("srm-map", &inputs(resolved, speed_kmh, dt), &defaults))
}

/// Fig. 3 and the Fig. 5 map of `resolved`'s motor at `speed_kmh` with steps `dt` \[s\] by
/// `resolved`'s integrator, written into `out` under the folder policy of [`crate::folder`]
/// (`force` replaces a map of other inputs).
pub fn run(resolved: &ResolvedScenario, speed_kmh: f64, dt: f64, out: &Path, force: bool) -> Result<SrmMapReport> {
    if !(speed_kmh.is_finite() && (1.0..=300.0).contains(&speed_kmh)) {
        return Err(Error::Input(format!("invalid --speed-kmh {speed_kmh}: expected a speed in [1, 300] km/h")));
    }
    if !(dt.is_finite() && (1e-7..=1e-4).contains(&dt)) {
        return Err(Error::Input(format!("invalid --dt {dt}: expected a step in [1e-7, 1e-4] s")));
    }
    crate::folder::claim(out, "srm-map", &inputs(resolved, speed_kmh, dt), force)?;
    let topology = resolved.topology();
    let magnetics = Magnetics::new(&resolved.motor.srm.magnetics, topology.n_r);
    let mut files = write_fig3(&magnetics, resolved.motor.control.current_limit, out, "")?;
    let settings =
        MapSettings { speed_kmh, r_e: resolved.quarter_car.r_e, dt, warmup: 2, measure: 4, integrator: resolved.simulation.integrator };
    let (ons, offs) = fig5_grid(&topology);
    let cells = fig5_map(&resolved.motor, settings, &ons, &offs);
    files.extend(write_fig5(&cells, settings, out, "")?);
    let pick = |key: fn(&MapCell) -> f64| cells.iter().copied().min_by(|a, b| key(a).total_cmp(&key(b)));
    let (strongest, smoothest) = match (pick(|c| c.stats.mean), pick(|c| c.stats.std)) {
        (Some(a), Some(b)) => (a, b),
        _ => return Err(Error::Input("the Fig. 5 grid is empty".into())),
    };
    Ok(SrmMapReport { cells, strongest, smoothest, files })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The families are the paper's at its 23 A, and scale with another machine's chopping
    /// current (srm-12-8's 30.67 A: 6.67 to 33.33 A).
    #[test]
    fn the_fig3_families_scale_with_the_chopping_current() {
        assert_eq!(family_currents(23.0), FAMILY_CURRENTS);
        assert_eq!(family_currents(30.666666666666664), [6.67, 13.33, 20.0, 26.67, 30.67, 33.33]);
    }
}

//! The reports of `iwmsim modes` and `iwmsim frf`: the modes and the frequency responses of a
//! scenario, with their CSV, JSON and plots.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use iwmsim_core::ResolvedScenario;
use iwmsim_core::road::IsoClass;
use iwmsim_core::suspension::LinearModel;
use iwmsim_core::units::kmh_to_ms;
use nalgebra::Complex;
use serde_json::{Value, json};

use super::{
    Input, IsoBand, LinearisedCorner, Mode, Outputs, RideRms, frequency_response, linearise, linearise_vehicle, log_grid, modes, peak,
    ride_rms, uemf_stiffness, vehicle_modes,
};
use crate::error::{Error, Result};
use crate::plot::{Chart, Legend, Series, render_panels};
use crate::write::write_atomic;

/// The modes of a scenario's structure, without and (at a speed) with the UEMF stiffness.
#[derive(Debug, Clone, PartialEq)]
pub struct ModesReport {
    /// The structure's name.
    pub structure: &'static str,
    /// The modes without the UEMF.
    pub modes: Vec<Mode>,
    /// The speed of the UEMF linearisation \[km/h\], if one was asked.
    pub speed_kmh: Option<f64>,
    /// k_e at that speed \[N/m\] and the bearing stiffness \[N/m\].
    pub uemf_stiffness: Option<(f64, f64)>,
    /// The modes with the UEMF stiffness across the bearing (every corner's own, on a
    /// vehicle).
    pub modes_with_uemf: Option<Vec<Mode>>,
    /// A vehicle's corners, with their UEMF stiffness at the speed if one was asked (empty for
    /// the quarter car, whose stiffness is `uemf_stiffness`).
    pub corners: Vec<LinearisedCorner>,
    /// What the report is of: the resolved scenario and the speed, recorded in the folder's
    /// manifest ([`crate::folder`]).
    pub inputs: Value,
}

/// What a modes report is of (its [`ModesReport::inputs`]).
pub fn modes_inputs(resolved: &ResolvedScenario, speed_kmh: Option<f64>) -> Value {
    json!({"scenario": resolved, "speed_kmh": speed_kmh})
}

/// The default folder of `iwmsim modes` ([`crate::folder::default_dir`]).
pub fn modes_default_out(resolved: &ResolvedScenario, speed_kmh: Option<f64>) -> Result<PathBuf> {
    let defaults = modes_inputs(&crate::folder::default_scenario()?, None);
    Ok(crate::folder::default_dir("modes", &modes_inputs(resolved, speed_kmh), &defaults))
}

/// The modes of `resolved`'s structure (a half car's or a full vehicle's, named by what moves
/// most), and with the UEMF stiffness at `speed_kmh` if given.
pub fn modes_report(resolved: &ResolvedScenario, speed_kmh: Option<f64>) -> Result<ModesReport> {
    let inputs = modes_inputs(resolved, speed_kmh);
    if !resolved.vehicle.is_quarter() {
        let l = linearise_vehicle(resolved, None)?;
        let mut report = ModesReport {
            structure: l.kind,
            modes: vehicle_modes(&l),
            speed_kmh,
            uemf_stiffness: None,
            modes_with_uemf: None,
            corners: l.corners,
            inputs,
        };
        if speed_kmh.is_some() {
            let with = linearise_vehicle(resolved, speed_kmh)?;
            report.modes_with_uemf = Some(vehicle_modes(&with));
            report.corners = with.corners;
        }
        return Ok(report);
    }
    let l = linearise(resolved)?;
    let mut report = ModesReport {
        structure: l.structure,
        modes: modes(&l.model),
        speed_kmh,
        uemf_stiffness: None,
        modes_with_uemf: None,
        corners: Vec::new(),
        inputs,
    };
    if let Some(v) = speed_kmh {
        let k_e = uemf_stiffness(resolved, v)?;
        report.uemf_stiffness = Some((k_e, l.bearing_stiffness));
        report.modes_with_uemf = Some(modes(&l.with_uemf(k_e).model));
    }
    Ok(report)
}

fn mode_json(m: &Mode) -> Value {
    let map = |v: &[(&str, f64)]| Value::Object(v.iter().map(|(k, x)| (k.to_string(), json!(x))).collect());
    let mut v = json!({
        "frequency_hz": m.frequency_hz,
        "damped_frequency_hz": m.damped_frequency_hz,
        "damping_ratio": m.damping_ratio,
        "eigenvalue": {"re": m.eigenvalue.0, "im": m.eigenvalue.1},
        "shape": map(&m.shape),
        "phase_deg": map(&m.phase_deg),
    });
    if !m.label.is_empty() {
        v["label"] = json!(m.label);
    }
    v
}

impl ModesReport {
    /// `{"structure", "modes": [{"frequency_hz", "damping_ratio", "shape": {dof: value}, …}],
    /// "speed_kmh", "uemf_stiffness_n_m", "bearing_stiffness_n_m", "modes_with_uemf"}`.
    pub fn to_json(&self) -> Value {
        let mut v = json!({"structure": self.structure, "modes": self.modes.iter().map(mode_json).collect::<Vec<_>>()});
        if let (Some(speed), Some((k_e, k_b)), Some(with)) = (self.speed_kmh, self.uemf_stiffness, &self.modes_with_uemf) {
            v["speed_kmh"] = json!(speed);
            v["uemf_stiffness_n_m"] = json!(k_e);
            v["bearing_stiffness_n_m"] = json!(k_b);
            v["modes_with_uemf"] = Value::Array(with.iter().map(mode_json).collect());
        }
        if !self.corners.is_empty() {
            let with = self.modes_with_uemf.is_some();
            let corners = self.corners.iter().map(|c| {
                let mut j = json!({"corner": c.name, "structure": c.structure, "bearing_stiffness_n_m": c.bearing_stiffness});
                if with {
                    j["uemf_stiffness_n_m"] = json!(c.uemf_stiffness);
                }
                j
            });
            v["corners"] = Value::Array(corners.collect());
            if let (Some(speed), true) = (self.speed_kmh, with) {
                v["speed_kmh"] = json!(speed);
            }
        }
        v
    }

    /// Writes `modes.csv` (one row per mode and case) and `modes.json` into `out`, under the
    /// folder policy of [`crate::folder`] (`force` replaces the modes of other inputs).
    pub fn write(&self, out: &Path, force: bool) -> Result<Vec<PathBuf>> {
        crate::folder::claim(out, "modes", &self.inputs, force)?;
        let dofs: Vec<&str> = self.modes.first().map(|m| m.shape.iter().map(|s| s.0).collect()).unwrap_or_default();
        let labelled = !self.corners.is_empty();
        let mut csv = String::from(if labelled { "case,mode,label" } else { "case,mode" });
        csv.push_str(",frequency [Hz],damped_frequency [Hz],damping_ratio [-],eigenvalue_re [1/s],eigenvalue_im [1/s]");
        for d in &dofs {
            let _ = write!(csv, ",shape_{d} [-],phase_{d} [deg]");
        }
        csv.push('\n');
        let mut cases = vec![("no_uemf", &self.modes)];
        if let Some(with) = &self.modes_with_uemf {
            cases.push(("with_uemf", with));
        }
        for (case, modes) in cases {
            for (k, m) in modes.iter().enumerate() {
                let _ = write!(csv, "{case},{}", k + 1);
                if labelled {
                    // Quoted (RFC 4180): a label lists its corners with commas.
                    let _ = write!(csv, ",\"{}\"", m.label.replace('"', "\"\""));
                }
                let _ =
                    write!(csv, ",{},{},{},{},{}", m.frequency_hz, m.damped_frequency_hz, m.damping_ratio, m.eigenvalue.0, m.eigenvalue.1);
                for (s, p) in m.shape.iter().zip(&m.phase_deg) {
                    let _ = write!(csv, ",{},{}", s.1, p.1);
                }
                csv.push('\n');
            }
        }
        let (c, j) = (out.join("modes.csv"), out.join("modes.json"));
        write_atomic(&c, csv.as_bytes())?;
        let text =
            serde_json::to_string_pretty(&self.to_json()).map_err(|e| Error::Input(format!("cannot write the modes as JSON: {e}")))?;
        write_atomic(&j, text.as_bytes())?;
        Ok(vec![c, j])
    }
}

/// The frequency responses, peaks and analytic ride RMS of a scenario at one speed.
#[derive(Debug, Clone, PartialEq)]
pub struct FrfReport {
    /// The structure's name.
    pub structure: &'static str,
    /// The speed \[km/h\].
    pub speed_kmh: f64,
    /// The ISO 8608 band of the ride RMS.
    pub band: IsoBand,
    /// k_e in the model \[N/m\] (0 without the UEMF).
    pub uemf_stiffness: f64,
    /// The frequencies \[Hz\].
    pub frequencies_hz: Vec<f64>,
    /// The responses to a unit road height.
    pub road: Vec<Outputs>,
    /// The responses to a unit stator–rotor force.
    pub force: Vec<Outputs>,
    /// The analytic ride RMS.
    pub rms: RideRms,
    /// The peaks: (name, largest |H|, its frequency \[Hz\]).
    pub peaks: Vec<(&'static str, f64, f64)>,
    /// What the report is of: the resolved scenario and the command's settings, recorded in
    /// the folder's manifest ([`crate::folder`]).
    pub inputs: Value,
}

/// The names of the peak gains of [`FrfReport::peaks`], in order.
pub const PEAKS: [&str; 6] = ["road_to_sma", "road_to_rs", "road_to_td", "force_to_sma", "force_to_rs", "force_to_td"];

/// The unit of the peak gain `name` of [`PEAKS`]: output per unit road height \[m\] or per
/// unit stator–rotor force \[N\].
pub fn peak_unit(name: &str) -> &'static str {
    match name {
        "road_to_sma" => "(m/s²)/m",
        "road_to_rs" | "road_to_td" => "m/m",
        "force_to_sma" => "(m/s²)/N",
        "force_to_rs" | "force_to_td" => "m/N",
        _ => "",
    }
}

/// The peak gains of `lm` over `[from, to]` Hz, named as [`PEAKS`].
pub fn peaks(lm: &LinearModel, from: f64, to: f64) -> Vec<(&'static str, f64, f64)> {
    let pick: [fn(&Outputs) -> Complex<f64>; 3] = [|o| o.sma, |o| o.rs, |o| o.td];
    let mut out = Vec::new();
    for (k, name) in PEAKS.iter().enumerate() {
        let input = if k < 3 { Input::Road } else { Input::Force };
        let (p, f) = peak(|f| pick[k % 3](&frequency_response(lm, input, f)).norm(), from, to);
        out.push((*name, p, f));
    }
    out
}

/// The frequency range of `iwmsim frf` by default: (from \[Hz\], to \[Hz\], points).
pub const FRF_DEFAULT_RANGE: (f64, f64, usize) = (0.1, 1000.0, 600);

/// What an FRF report is of (its [`FrfReport::inputs`]): the speed and the class resolved
/// (the scenario's when `None`).
pub fn frf_inputs(
    resolved: &ResolvedScenario,
    speed_kmh: Option<f64>,
    class: Option<IsoClass>,
    uemf: bool,
    (from, to, points): (f64, f64, usize),
) -> Value {
    json!({
        "scenario": resolved,
        "speed_kmh": speed_kmh.unwrap_or(resolved.manoeuvre.speed_kmh()),
        "class": format!("{:?}", IsoBand::of(resolved, class).class),
        "uemf": uemf,
        "from_hz": from,
        "to_hz": to,
        "points": points,
    })
}

/// The default folder of `iwmsim frf` ([`crate::folder::default_dir`]).
pub fn frf_default_out(
    resolved: &ResolvedScenario,
    speed_kmh: Option<f64>,
    class: Option<IsoClass>,
    uemf: bool,
    range: (f64, f64, usize),
) -> Result<PathBuf> {
    let defaults = frf_inputs(&crate::folder::default_scenario()?, None, None, false, FRF_DEFAULT_RANGE);
    Ok(crate::folder::default_dir("frf", &frf_inputs(resolved, speed_kmh, class, uemf, range), &defaults))
}

/// Checks an FRF's frequency range and speed, and returns the speed \[km/h\] (the scenario's
/// if `None`).
pub(crate) fn frf_settings(resolved: &ResolvedScenario, speed_kmh: Option<f64>, (from, to, points): (f64, f64, usize)) -> Result<f64> {
    if !(from.is_finite() && to.is_finite() && from > 0.0 && to > from * 1.0001 && to <= 1e5) {
        return Err(Error::Input(format!("invalid frequency range --from-hz {from} --to-hz {to}: expected 0 < from < to <= 100000 Hz")));
    }
    if !(10..=100_000).contains(&points) {
        return Err(Error::Input(format!("invalid --points {points}: expected 10 to 100000 frequencies")));
    }
    let speed_kmh = speed_kmh.unwrap_or(resolved.manoeuvre.speed_kmh());
    if !(speed_kmh.is_finite() && (1.0..=300.0).contains(&speed_kmh)) {
        return Err(Error::Input(format!("invalid --speed-kmh {speed_kmh}: expected a speed in [1, 300] km/h")));
    }
    Ok(speed_kmh)
}

/// The linear analysis of `resolved` at `speed_kmh` (the scenario's speed if `None`) on the ISO
/// band of its road (class replaced by `class`), with the UEMF stiffness at that speed if `uemf`,
/// on `points` log-spaced frequencies from `from` to `to` Hz.
pub fn frf_report(
    resolved: &ResolvedScenario,
    speed_kmh: Option<f64>,
    class: Option<IsoClass>,
    uemf: bool,
    (from, to, points): (f64, f64, usize),
) -> Result<FrfReport> {
    let speed_kmh = frf_settings(resolved, speed_kmh, (from, to, points))?;
    let mut l = linearise(resolved)?;
    if uemf {
        l = l.with_uemf(uemf_stiffness(resolved, speed_kmh)?);
    }
    let band = IsoBand::of(resolved, class);
    let frequencies_hz = log_grid(from, to, points);
    let road = frequencies_hz.iter().map(|f| frequency_response(&l.model, Input::Road, *f)).collect();
    let force = frequencies_hz.iter().map(|f| frequency_response(&l.model, Input::Force, *f)).collect();
    Ok(FrfReport {
        structure: l.structure,
        speed_kmh,
        band,
        uemf_stiffness: l.uemf_stiffness,
        frequencies_hz,
        road,
        force,
        rms: ride_rms(&l.model, &band, kmh_to_ms(speed_kmh)),
        peaks: peaks(&l.model, from, to),
        inputs: frf_inputs(resolved, Some(speed_kmh), class, uemf, (from, to, points)),
    })
}

impl FrfReport {
    /// `{"structure", "speed_kmh", "class", "uemf_stiffness_n_m", "rms": {"sma_m_s2", "rs_m",
    /// "td_m", "eps_y_m"}, "peaks": {name: {"gain", "frequency_hz"}}}`.
    pub fn to_json(&self) -> Value {
        let peaks: serde_json::Map<String, Value> =
            self.peaks.iter().map(|(n, g, f)| (n.to_string(), json!({"gain": g, "frequency_hz": f}))).collect();
        json!({
            "structure": self.structure,
            "speed_kmh": self.speed_kmh,
            "class": format!("{:?}", self.band.class),
            "g_n0_m3": self.band.g_n0,
            "band_cycles_per_m": [self.band.n_min, self.band.n_max],
            "uemf_stiffness_n_m": self.uemf_stiffness,
            "rms": {"sma_m_s2": self.rms.sma_m_s2, "rs_m": self.rms.rs_m, "td_m": self.rms.td_m, "eps_y_m": self.rms.eps_y_m},
            "peaks": peaks,
        })
    }

    /// Writes `frf.csv`, `frf.json` and the Bode plots `frf-road` and `frf-force` (SVG, PNG,
    /// PDF) into `out`, under the folder policy of [`crate::folder`] (`force` replaces the
    /// responses of other inputs).
    pub fn write(&self, out: &Path, force: bool) -> Result<Vec<PathBuf>> {
        crate::folder::claim(out, "frf", &self.inputs, force)?;
        let mut csv = String::from("f [Hz]");
        let units = [("road", ["(m/s2)/m", "m/m", "m/m", "m/m"]), ("force", ["(m/s2)/N", "m/N", "m/N", "m/N"])];
        for (input, u) in units {
            for (o, unit) in ["sma", "rs", "td", "eps_y"].iter().zip(u) {
                let _ = write!(csv, ",{input}_to_{o}_mag [{unit}],{input}_to_{o}_phase [deg]");
            }
        }
        csv.push('\n');
        for (k, f) in self.frequencies_hz.iter().enumerate() {
            let _ = write!(csv, "{f}");
            for o in [&self.road[k], &self.force[k]] {
                for x in [o.sma, o.rs, o.td, o.eps_y] {
                    let _ = write!(csv, ",{},{}", x.norm(), x.arg().to_degrees());
                }
            }
            csv.push('\n');
        }
        let (c, j) = (out.join("frf.csv"), out.join("frf.json"));
        write_atomic(&c, csv.as_bytes())?;
        let text = serde_json::to_string_pretty(&self.to_json()).map_err(|e| Error::Input(format!("cannot write the FRF as JSON: {e}")))?;
        write_atomic(&j, text.as_bytes())?;
        let mut files = vec![c, j];
        for (input, name, responses, unit) in
            [("road height", "frf-road", &self.road, "m"), ("stator-rotor force", "frf-force", &self.force, "N")]
        {
            let series = |pick: fn(&Outputs) -> Complex<f64>, label: &str, phase: bool| {
                let pts = self
                    .frequencies_hz
                    .iter()
                    .zip(responses.iter())
                    .map(|(f, o)| {
                        let x = pick(o);
                        (*f, if phase { x.arg().to_degrees() } else { 20.0 * x.norm().max(1e-300).log10() })
                    })
                    .collect();
                Series::new(label, pts)
            };
            let charts = vec![
                Chart::new("SMA", "f [Hz]", format!("|SMA/input| [dB re 1 (m/s²)/{unit}]"), vec![series(|o| o.sma, "SMA", false)])
                    .legend(Legend::None)
                    .x_log(),
                Chart::new(
                    "RS, TD, air gap",
                    "f [Hz]",
                    format!("|output/input| [dB re 1 m/{unit}]"),
                    vec![series(|o| o.rs, "RS", false), series(|o| o.td, "TD", false), series(|o| o.eps_y, "ε_y", false)],
                )
                .legend(Legend::LowerLeft)
                .x_log(),
                Chart::new(
                    "phase",
                    "f [Hz]",
                    "phase [deg]",
                    vec![series(|o| o.sma, "SMA", true), series(|o| o.rs, "RS", true), series(|o| o.td, "TD", true)],
                )
                .legend(Legend::LowerLeft)
                .x_log(),
            ];
            let title = format!("Frequency response from the {input}, {}, {} km/h", self.structure, self.speed_kmh);
            for f in render_panels(&title, &charts, 3, &out.join(name))? {
                files.push(out.join(f));
            }
        }
        Ok(files)
    }
}

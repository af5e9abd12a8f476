//! The report of `iwmsim frf` on a half car or a full vehicle: its frequency responses
//! ([`super::vehicle_frf`]), their peaks and the analytic ride RMS, with the CSV, JSON and
//! plots.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use iwmsim_core::road::IsoClass;
use iwmsim_core::units::kmh_to_ms;
use iwmsim_core::{ResolvedScenario, Tracks, VehicleConfig};
use nalgebra::Complex;
use serde_json::{Value, json};

use super::vehicle_frf::{VehicleResponses, outputs, vehicle_response, vehicle_ride_rms};
use super::{IsoBand, LinearisedCorner, frf_inputs, frf_settings, linearise_vehicle, log_grid, peak};
use crate::error::{Error, Result};
use crate::plot::{Chart, Legend, Series, render_panels};
use crate::write::write_atomic;

/// A half car's or a full vehicle's frequency responses, peaks and ride RMS at one speed.
#[derive(Debug, Clone, PartialEq)]
pub struct VehicleFrfReport {
    /// The vehicle's name (`half car` or `full vehicle`).
    pub kind: &'static str,
    /// The speed \[km/h\].
    pub speed_kmh: f64,
    /// The ISO 8608 band of the ride RMS.
    pub band: IsoBand,
    /// Whether the left and right tracks are the same road (a half car's one track) rather than
    /// independent ones.
    pub same_track: bool,
    /// The corners, with their UEMF stiffness if asked.
    pub corners: Vec<LinearisedCorner>,
    /// The outputs' names and units, in order.
    pub outputs: Vec<(String, &'static str)>,
    /// The frequencies \[Hz\].
    pub frequencies_hz: Vec<f64>,
    /// The responses at each frequency.
    pub responses: Vec<VehicleResponses>,
    /// The analytic ride RMS of each output, in [`VehicleFrfReport::outputs`] order \[SI\].
    pub rms: Vec<f64>,
    /// The peaks: (input_to_output, largest |H|, its unit, its frequency \[Hz\]).
    pub peaks: Vec<(String, f64, String, f64)>,
    /// What the report is of, recorded in the folder's manifest ([`crate::folder`]).
    pub inputs: Value,
}

/// An output's unit in ASCII for a CSV header (`m/s²` → `m/s2`).
fn ascii(unit: &str) -> String {
    unit.replace('²', "2")
}

/// The unit of a response of an output in `unit` per unit of `input` (`m` for a road, `N` for a
/// force).
fn per(unit: &str, input: &str) -> String {
    if unit.contains('/') { format!("({unit})/{input}") } else { format!("{unit}/{input}") }
}

/// The frequency responses of `resolved`'s half car or full vehicle at `speed_kmh` (the
/// scenario's speed if `None`) on the ISO band of its road (class replaced by `class`), with each
/// corner's UEMF stiffness at that speed if `uemf`, on `points` log-spaced frequencies from
/// `from` to `to` Hz.
pub fn vehicle_frf_report(
    resolved: &ResolvedScenario,
    speed_kmh: Option<f64>,
    class: Option<IsoClass>,
    uemf: bool,
    (from, to, points): (f64, f64, usize),
) -> Result<VehicleFrfReport> {
    let speed_kmh = frf_settings(resolved, speed_kmh, (from, to, points))?;
    let v = linearise_vehicle(resolved, uemf.then_some(speed_kmh))?;
    let speed = kmh_to_ms(speed_kmh);
    let band = IsoBand::of(resolved, class);
    let same_track = match &resolved.vehicle {
        VehicleConfig::Full(f) => f.roads == Tracks::Same,
        _ => true,
    };
    let names = outputs(&v);
    let frequencies_hz = log_grid(from, to, points);
    let responses: Vec<VehicleResponses> = frequencies_hz.iter().map(|f| vehicle_response(&v, speed, *f)).collect();
    let rms = vehicle_ride_rms(&v, &band, speed, same_track);
    // The peaks: the body's outputs and each tire's deflection from the road (the roll from the
    // left track), the first corner's air gap and the body's heave from its force.
    let index = |name: &str| names.iter().position(|(n, _)| n == name);
    let mut wanted: Vec<(&str, usize)> = Vec::new();
    for (k, (name, _)) in names.iter().enumerate() {
        if name == "roll_accel" {
            wanted.push(("road_left", k));
        } else if name.ends_with("_accel") || name.starts_with("td") {
            wanted.push(("road", k));
        }
    }
    let first_gap = format!("eps_y{}", iwmsim_core::corner_suffixes(v.corners.len())[0]);
    wanted.extend([("force", index(&first_gap).expect("a corner")), ("force", 0)]);
    let mut peaks = Vec::new();
    for (input, k) in wanted {
        let gain = |f: f64| {
            let r = vehicle_response(&v, speed, f);
            match input {
                "road" => (r.left[k] + r.right[k]).norm(),
                "road_left" => r.left[k].norm(),
                _ => r.force[k].norm(),
            }
        };
        let (p, f) = peak(gain, from, to);
        let (name, unit) = &names[k];
        peaks.push((format!("{input}_to_{name}"), p, per(unit, if input == "force" { "N" } else { "m" }), f));
    }
    Ok(VehicleFrfReport {
        kind: v.kind,
        speed_kmh,
        band,
        same_track,
        corners: v.corners,
        outputs: names,
        frequencies_hz,
        responses,
        rms,
        peaks,
        inputs: frf_inputs(resolved, Some(speed_kmh), class, uemf, (from, to, points)),
    })
}

impl VehicleFrfReport {
    /// The inputs of the responses: `road`, and `road_left` for a full vehicle, and `force`.
    fn input_names(&self) -> Vec<&'static str> {
        if self.corners.len() == 4 { vec!["road", "road_left", "force"] } else { vec!["road", "force"] }
    }

    /// The responses to `input` at frequency index `k`.
    fn response(&self, input: &str, k: usize) -> Vec<Complex<f64>> {
        let r = &self.responses[k];
        match input {
            "road" => r.road(),
            "road_left" => r.left.clone(),
            _ => r.force.clone(),
        }
    }

    /// `{"kind", "speed_kmh", "class", "g_n0_m3", "band_cycles_per_m", "tracks", "corners":
    /// [{"corner", "structure", "uemf_stiffness_n_m"}], "rms": {"<output>_<unit>": value},
    /// "peaks": {name: {"gain", "unit", "frequency_hz"}}}`.
    pub fn to_json(&self) -> Value {
        let key = |name: &str, unit: &str| format!("{name}_{}", unit.replace("/s²", "_s2").replace('/', "_"));
        let rms: serde_json::Map<String, Value> = self.outputs.iter().zip(&self.rms).map(|((n, u), x)| (key(n, u), json!(x))).collect();
        let peaks: serde_json::Map<String, Value> =
            self.peaks.iter().map(|(n, g, u, f)| (n.clone(), json!({"gain": g, "unit": u, "frequency_hz": f}))).collect();
        let corners: Vec<Value> = self
            .corners
            .iter()
            .map(|c| json!({"corner": c.name, "structure": c.structure, "uemf_stiffness_n_m": c.uemf_stiffness}))
            .collect();
        json!({
            "kind": self.kind,
            "speed_kmh": self.speed_kmh,
            "class": format!("{:?}", self.band.class),
            "g_n0_m3": self.band.g_n0,
            "band_cycles_per_m": [self.band.n_min, self.band.n_max],
            "tracks": if self.same_track { "same" } else { "independent" },
            "corners": corners,
            "rms": rms,
            "peaks": peaks,
        })
    }

    /// Writes `frf.csv`, `frf.json` and the Bode plots `frf-road` and `frf-force` (SVG, PNG,
    /// PDF) into `out`, under the folder policy of [`crate::folder`].
    pub fn write(&self, out: &Path, force: bool) -> Result<Vec<PathBuf>> {
        crate::folder::claim(out, "frf", &self.inputs, force)?;
        let inputs = self.input_names();
        let mut csv = String::from("f [Hz]");
        for input in &inputs {
            let unit_in = if *input == "force" { "N" } else { "m" };
            for (name, unit) in &self.outputs {
                let u = ascii(&per(unit, unit_in));
                let _ = write!(csv, ",{input}_to_{name}_mag [{u}],{input}_to_{name}_phase [deg]");
            }
        }
        csv.push('\n');
        for (k, f) in self.frequencies_hz.iter().enumerate() {
            let _ = write!(csv, "{f}");
            for input in &inputs {
                for x in self.response(input, k) {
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
        for (input, file, unit) in [("road", "frf-road", "m"), ("force", "frf-force", "N")] {
            let series = |k: usize, input: &str, label: String| {
                let gains: Vec<f64> = (0..self.frequencies_hz.len()).map(|i| self.response(input, i)[k].norm()).collect();
                // A notch of the wheelbase filter that falls on a grid point is an exact zero:
                // drawn 160 dB under the curve's largest.
                let floor = 1e-8 * gains.iter().copied().fold(0.0, f64::max);
                let pts = self.frequencies_hz.iter().zip(&gains).map(|(f, g)| (*f, 20.0 * g.max(floor).max(1e-300).log10())).collect();
                Series::new(label, pts)
            };
            let of = |prefix: &str| -> Vec<Series> {
                self.outputs
                    .iter()
                    .enumerate()
                    .filter(|(_, (n, _))| n.starts_with(prefix))
                    .map(|(k, (n, _))| series(k, input, n.clone()))
                    .collect()
            };
            let mut body = Vec::new();
            for (k, (name, _)) in self.outputs.iter().enumerate().filter(|(_, (n, _))| n.ends_with("_accel")) {
                // A symmetric car's roll needs the road under one side.
                let from = if name == "roll_accel" && input == "road" { "road_left" } else { input };
                let label = if from == "road_left" { format!("{name} (left track)") } else { name.clone() };
                body.push(series(k, from, label));
            }
            let charts = vec![
                Chart::new("body", "f [Hz]", format!("|output/input| [dB re 1 (m/s² or rad/s²)/{unit}]"), body)
                    .legend(Legend::LowerLeft)
                    .x_log(),
                Chart::new("tire deflection", "f [Hz]", format!("|TD/input| [dB re 1 m/{unit}]"), of("td"))
                    .legend(Legend::LowerLeft)
                    .x_log(),
                Chart::new("air gap", "f [Hz]", format!("|ε_y/input| [dB re 1 m/{unit}]"), of("eps_y")).legend(Legend::LowerLeft).x_log(),
            ];
            let what = if input == "road" { "the road height" } else { "the first corner's stator-rotor force" };
            let title = format!("Frequency response from {what}, {}, {} km/h", self.kind, self.speed_kmh);
            for f in render_panels(&title, &charts, 3, &out.join(file))? {
                files.push(out.join(f));
            }
        }
        Ok(files)
    }
}

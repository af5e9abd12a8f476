//! Physics tests of the core: closed-form cases, physical invariants and full runs.
//! Every reference value says where it comes from.
#![allow(clippy::field_reassign_with_default)]

mod braking;
mod energy;
mod full_car;
mod half_car;
mod lateral_relaxation;
mod structure;
mod tire_road;
mod vehicle_inputs;
mod vehicle_linear;

use iwmsim_core::*;

/// The coefficients of a shipped Magic Formula property file (`scenarios/tires/NAME.tir`) as
/// `tire.mf` takes them: every `KEY = number` line, comments and text values skipped. The
/// shipped files are in SI units, so their values need no conversion; the iwmsim crate's
/// reader, which honours `[UNITS]`, reads them to the same numbers.
fn shipped_tyre(name: &str) -> std::collections::BTreeMap<String, f64> {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/tires").join(format!("{name}.tir"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    text.lines()
        .filter_map(|line| {
            let line = line.split(['$', '!']).next()?;
            let (key, value) = line.split_once('=')?;
            Some((key.trim().to_string(), value.trim().parse::<f64>().ok()?))
        })
        .filter(|(key, _)| !matches!(key.as_str(), "FILE_VERSION"))
        .collect()
}

/// `s` on the shipped Magic Formula tyre `name` (its geometry, k_t and R_e, from the file).
fn on_magic_formula(s: &mut Scenario, name: &str) {
    s.tire.kind = iwmsim_core::tire::TireKind::MagicFormula;
    s.tire.mf = shipped_tyre(name);
    s.tire.rolling_resistance = iwmsim_core::plant::TireParams::default().rolling_resistance;
}

fn run(s: &Scenario) -> Outcome {
    s.build().expect("valid scenario").run(&mut NoRecorder).expect("run completes")
}

/// The run of `s` with every sample recorded.
fn record(s: &Scenario) -> (Outcome, Vec<Sample>) {
    let mut rec = VecRecorder::default();
    let out = s.build().expect("valid scenario").run(&mut rec).expect("run completes");
    (out, rec.samples)
}

/// A corner's states and main outputs, as one row (a vehicle's corner against the quarter car's).
fn corner_row(c: &CornerSample) -> Vec<f64> {
    let mut row = c.state.to_array().to_vec();
    let o = &c.outputs;
    row.extend([o.slip, o.f_x, o.vertical.f_z, o.vertical.rattle, o.motor.eps_y, o.motor.f_uv, o.motor.torque]);
    row
}

/// Runs the quarter car `q` and the vehicle `v` of `corners` corners built from it (its body held
/// to heave, on a flat road) and asserts that each of the vehicle's corners is the quarter car's
/// corner: its states and main outputs at every sample within 1e-9 of the quarter car's
/// (relative to the channel's largest magnitude over the run), the body's speed and heave, the
/// braking distance and each corner's UEMF RMS too; and that the UEMF acts. Returns both
/// outcomes and the vehicle's samples, for the checks of its own kind (`what` names the case).
fn each_corner_is_the_quarter_cars(q: &Scenario, v: &Scenario, corners: usize, what: &str) -> (Outcome, Outcome, Vec<Sample>) {
    let ((qo, qs), (vo, vs)) = (record(q), record(v));
    assert_eq!(qs.len(), vs.len(), "{what}");
    let close = |a: f64, b: f64, scale: f64, name: &str| {
        assert!((a - b).abs() <= 1e-9 * scale.max(1e-12), "{what} {name}: {a} vs {b} (scale {scale})");
    };
    let quarter_rows: Vec<Vec<f64>> = qs.iter().map(|x| corner_row(&x.corners[0])).collect();
    let scales: Vec<f64> = (0..quarter_rows[0].len()).map(|i| quarter_rows.iter().map(|r| r[i].abs()).fold(0.0, f64::max)).collect();
    for (k, (x, y)) in qs.iter().zip(&vs).enumerate() {
        assert_eq!(x.t, y.t);
        close(y.body.v, x.body.v, 30.0, "v");
        close(y.body.z, x.body.z, 1e-3, "z_b");
        assert_eq!(y.corners.len(), corners);
        for corner in &y.corners {
            for (i, (a, b)) in corner_row(corner).iter().zip(&quarter_rows[k]).enumerate() {
                close(*a, *b, scales[i], &format!("corner channel {i} at t = {}", x.t));
            }
        }
    }
    let (dq, dv) = (qo.metrics.vehicle.braking_distance_m.unwrap(), vo.metrics.vehicle.braking_distance_m.unwrap());
    close(dv, dq, dq, "braking distance");
    assert_eq!(vo.metrics.corners.len(), corners);
    let qc = qo.metrics.corner();
    for c in &vo.metrics.corners {
        close(c.uemf_vertical_rms_n, qc.uemf_vertical_rms_n, qc.uemf_vertical_rms_n, "UEMF RMS");
    }
    assert!(qc.uemf_longitudinal_mean_n > 100.0, "the UEMF acts");
    (qo, vo, vs)
}

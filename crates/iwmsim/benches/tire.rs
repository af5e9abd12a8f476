//! The Magic Formula tyre's cost (docs/PERFORMANCE.md): one combined-slip evaluation (F_x, F_y,
//! M_z with M_x, M_y) of the shipped dry-asphalt tyre, the corner's pure longitudinal curve
//! with its slope (what the wheel's 10 µs step evaluates), Burckhardt's for comparison, and the
//! 80 km/h braking window (ISO-A, the SRM, no lead-in, multirate) on each tyre, with and without
//! transient slip; a vehicle wheel's combined slip on each tyre (what its 10 µs step evaluates)
//! and the full vehicle's window (DVAS, four SRMs) on each. Run with
//! `cargo bench -p iwmsim --bench tire`.

use iwmsim::core::tire::mf::{MfInput, MfLongitudinal};
use iwmsim::core::tire::{Friction, combined_slope, surface_preset};
use iwmsim::{NoRecorder, Override, Source, scenario_file};

fn main() {
    divan::main();
}

fn dry() -> iwmsim::core::tire::mf::MagicFormula {
    iwmsim::tir::parse_tir(iwmsim::tir::SHIPPED_TIRES[0].1, "dry").unwrap().tire
}

/// 64 combined-slip points (κ from −0.3 to 0.3, α from 0 to 8°, three loads), one evaluation
/// each: the time per evaluation is the reported time / 64.
#[divan::bench]
fn mf_combined_64_points(bencher: divan::Bencher) {
    let t = dry();
    let inputs: Vec<MfInput> = (0..64)
        .map(|i| MfInput {
            kappa: -0.3 + 0.6 * (i % 8) as f64 / 7.0,
            alpha: (8.0 * (i / 8) as f64 / 7.0).to_radians(),
            gamma: 0.0,
            f_z: [2500.0, 4300.0, 6000.0][i % 3],
            v_x: 20.0,
            pressure: None,
        })
        .collect();
    bencher.bench_local(|| inputs.iter().map(|i| t.evaluate(divan::black_box(i)).f_y).sum::<f64>());
}

/// 64 (μ, dμ/dλ) of the corner's curve, Magic Formula and Burckhardt, over λ ∈ [0, 0.63] at
/// three loads.
#[divan::bench(args = ["magic_formula", "burckhardt"])]
fn wheel_friction_64_points(bencher: divan::Bencher, kind: &str) {
    let friction = match kind {
        "magic_formula" => Friction::MagicFormula(Box::new(MfLongitudinal::new(&dry(), None).unwrap())),
        _ => Friction::Burckhardt(surface_preset("dry_asphalt").unwrap().coefficients),
    };
    let points: Vec<(f64, f64)> = (0..64).map(|i| (0.01 * i as f64, [2500.0, 4300.0, 6000.0][i % 3])).collect();
    bencher.bench_local(|| points.iter().map(|&(s, f)| friction.mu_slope(divan::black_box(s), f).1).sum::<f64>());
}

/// The 80 km/h braking window on each tyre, and on each with the tyre's transient slip
/// (σ_κ = 0.15 m), whose curve the multirate wheel evaluates once per macro step.
#[divan::bench(args = ["default", "mf-dry-asphalt", "default+transient", "mf-dry-asphalt+transient"], sample_count = 10)]
fn braking_window_80kmh(bencher: divan::Bencher, case: &str) {
    let (preset, transient) = case.split_once('+').map_or((case, false), |(p, _)| (p, true));
    let mut sets = vec![Override::new("manoeuvre.speed_kmh", 80.0), Override::new("manoeuvre.lead_in_s", 0.0)];
    if transient {
        sets.push(Override::new("tire.relaxation.kind", "length"));
        sets.push(Override::new("tire.relaxation.length", 0.15));
    }
    let sim = scenario_file::resolve(&Source::Preset(preset.into()), &sets).unwrap().build().unwrap();
    bencher.bench(|| sim.run(&mut NoRecorder).unwrap().metrics.vehicle.braking_distance_m);
}

/// 64 (μ_x, ∂μ_x/∂λ, μ_y) of a vehicle wheel's combined slip, Magic Formula and Burckhardt's
/// ellipse, over λ ∈ [0, 0.63] and s_y ∈ [0, 0.14] at three loads.
#[divan::bench(args = ["magic_formula", "burckhardt"])]
fn wheel_combined_64_points(bencher: divan::Bencher, kind: &str) {
    let mf = MfLongitudinal::new(&dry(), None).unwrap();
    let b = surface_preset("dry_asphalt").unwrap().coefficients;
    let points: Vec<(f64, f64, f64)> = (0..64).map(|i| (0.01 * i as f64, 0.02 * (i % 8) as f64, [2500.0, 4300.0, 6000.0][i % 3])).collect();
    match kind {
        "magic_formula" => {
            bencher.bench_local(|| points.iter().map(|&(s, s_y, f)| mf.combined_slope(divan::black_box(s), s_y, f).1).sum::<f64>())
        }
        _ => bencher.bench_local(|| points.iter().map(|&(s, s_y, _)| combined_slope(&b, divan::black_box(s), s_y, 1.0).1).sum::<f64>()),
    }
}

/// The full vehicle's 80 km/h braking window (DVAS at every corner, four SRMs, ISO-A on
/// independent tracks, no lead-in) on each tyre.
#[divan::bench(args = ["default", "mf-dry-asphalt"], sample_count = 10)]
fn full_car_braking_window_80kmh(bencher: divan::Bencher, preset: &str) {
    let sets = [
        Override::new("manoeuvre.speed_kmh", 80.0),
        Override::new("manoeuvre.lead_in_s", 0.0),
        Override::new("vehicle.kind", "full"),
        Override::new("suspension.structure", "dvas"),
    ];
    let sim = scenario_file::resolve(&Source::Preset(preset.into()), &sets).unwrap().build().unwrap();
    bencher.bench(|| sim.run(&mut NoRecorder).unwrap().metrics.vehicle.braking_distance_m);
}

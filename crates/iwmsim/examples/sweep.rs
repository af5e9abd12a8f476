//! A sweep from Rust: the DVAS absorber stiffness k_d against the ride on an ISO-C road at
//! 60 km/h, three road seeds each, run in parallel and resumable in `out/example-sweep/`.
//!
//! Run: `cargo run --release -p iwmsim --example sweep`

use std::path::Path;

use iwmsim::Source;
use iwmsim::sweep::{SweepFile, SweepOptions, run_sweep};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let spec: SweepFile = toml::from_str(
        r#"
        seeds = [1, 2, 3]
        [set]
        "suspension.structure" = "dvas"
        "road.profile.class" = "C"
        "manoeuvre.speed_kmh" = 60.0
        [grid]
        "suspension.dvas.k_d" = [30000.0, 53000.0, 80000.0]
        "#,
    )?;
    let out = Path::new("out/example-sweep");
    let report = run_sweep(&spec, &Source::Default, "example-sweep", out, &SweepOptions::default(), &|done, total| {
        eprint!("\r{done}/{total} cases");
        true
    })?;
    eprintln!();
    println!("{:>10} {:>5} {:>12} {:>8} {:>8} {:>10}", "k_d [N/m]", "seed", "SMA [m/s^2]", "RS [mm]", "TD [mm]", "S_bra [m]");
    for (case, r) in report.cases.iter().zip(&report.results) {
        // A failed case has no metrics: its row shows NaN.
        let f =
            |metric: fn(&iwmsim::Metrics) -> Option<f64>, scale: f64| r.metrics.as_ref().and_then(metric).map_or(f64::NAN, |x| x * scale);
        println!(
            "{:>10} {:>5} {:>12.3} {:>8.2} {:>8.2} {:>10.3}",
            case.values[0].1,
            r.seed.unwrap_or(0),
            f(|m| Some(m.vehicle.sma_rms_m_s2), 1.0),
            f(|m| Some(m.corner().rs_rms_m), 1e3),
            f(|m| Some(m.corner().td_rms_m), 1e3),
            f(|m| m.vehicle.braking_distance_m, 1.0)
        );
    }
    println!(
        "{} cases, {} run now, {} failed -> {}",
        report.cases.len(),
        report.computed(),
        report.failed(),
        out.join("results.csv").display()
    );
    Ok(())
}

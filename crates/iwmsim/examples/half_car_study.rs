//! The half car's load transfer and the in-wheel motors' air gap (docs/VALIDATION.md §8): the
//! default scenario's stop from 40 km/h on ISO-A with an ABS at each wheel, on five surfaces, for
//! both structures, as the quarter car and as the half car. Prints each run's mean deceleration,
//! the half car's peak pitch and front share of the brake energy, and each corner's air-gap
//! margin and vertical UEMF RMS, or the time the air gap closed.
//!
//! Run: `cargo run --release -p iwmsim --example half_car_study`

use iwmsim::{NoRecorder, Override, Source, scenario_file};

fn main() {
    println!(
        "{:<12} {:<16} {:<8} {:>10} {:>10} {:>12}  per corner: air-gap margin [mm], UEMF RMS [N]",
        "structure", "surface", "vehicle", "decel", "pitch", "front share"
    );
    for structure in ["traditional", "dvas"] {
        for surface in ["dry_asphalt", "wet_asphalt", "dry_cobblestone", "wet_cobblestone", "snow"] {
            for vehicle in ["quarter", "half"] {
                let sets = [
                    Override::new("suspension.structure", structure),
                    Override::new("road.surface", surface),
                    Override::new("vehicle.kind", vehicle),
                ];
                let resolved = scenario_file::resolve(&Source::Default, &sets).expect("the study's scenarios resolve");
                let head = format!("{structure:<12} {surface:<16} {vehicle:<8}");
                match resolved.build().and_then(|sim| sim.run(&mut NoRecorder)) {
                    Err(e) => println!("{head} {e}"),
                    Ok(out) => {
                        let v = &out.metrics.vehicle;
                        let num = |x: Option<f64>, scale: f64| x.map_or("-".to_string(), |x| format!("{:.3}", x * scale));
                        let corners: Vec<String> = out
                            .metrics
                            .corners
                            .iter()
                            .map(|c| format!("{} mm, {:.1} N", num(c.min_air_gap_m, 1e3), c.uemf_vertical_rms_n))
                            .collect();
                        println!(
                            "{head} {:>10} {:>10} {:>12}  {}",
                            num(v.mean_deceleration_m_s2, 1.0),
                            num(v.pitch_at_peak_rad, 180.0 / std::f64::consts::PI),
                            num(v.front_brake_energy_share, 1.0),
                            corners.join("; ")
                        );
                    }
                }
            }
        }
    }
}

//! The full vehicle's yaw from one eccentric front motor (docs/VALIDATION.md §9): the default
//! scenario's ABS stop from 80 km/h on ISO-A (independent left and right tracks), the full
//! vehicle of the DVAS structure with healthy motors and with the front left motor's rotor
//! offset by ε_x = 0.4 of the air gap (its longitudinal UEMF acts on the vehicle, the paper's
//! path), open loop (no driver) and, for the DVAS, with the path-following driver holding the
//! line, on dry asphalt, wet asphalt and split μ (left dry, right wet).
//! Prints each run's stopping distance, the heading change, the lateral deviation and the peak
//! yaw rate, the smallest air-gap margin of the four motors, and each corner's mean
//! longitudinal UEMF.
//!
//! Run: `cargo run --release -p iwmsim --example full_car_study`

use iwmsim::{NoRecorder, Override, Source, scenario_file};

fn main() {
    println!(
        "{:<12} {:<10} {:<10} {:<6} {:>9} {:>10} {:>10} {:>12} {:>11}  per corner: mean F_ul [N]",
        "structure", "surface", "motors", "driver", "stop [m]", "yaw [deg]", "lat. [m]", "r_peak [°/s]", "margin [mm]"
    );
    let deg = 180.0 / std::f64::consts::PI;
    for structure in ["dvas", "traditional"] {
        for (surface, left, right) in
            [("dry", "dry_asphalt", "dry_asphalt"), ("wet", "wet_asphalt", "wet_asphalt"), ("split", "dry_asphalt", "wet_asphalt")]
        {
            for (eccentric, driver) in [(false, "none"), (true, "none"), (false, "path"), (true, "path")] {
                if driver == "path" && structure == "traditional" {
                    continue;
                }
                let mut sets = vec![
                    Override::new("suspension.structure", structure),
                    Override::new("manoeuvre.speed_kmh", 80.0),
                    Override::new("vehicle.kind", "full"),
                    Override::new("vehicle.left_surface", left),
                    Override::new("vehicle.right_surface", right),
                    Override::new("vehicle.driver", driver),
                ];
                if eccentric {
                    sets.push(Override::new("vehicle.front_left.motor.eccentricity.static_x", 0.4));
                }
                let resolved = scenario_file::resolve(&Source::Default, &sets).expect("the study's scenarios resolve");
                let motors = if eccentric { "FL ε_x 0.4" } else { "healthy" };
                let head = format!("{structure:<12} {surface:<10} {motors:<10} {driver:<6}");
                match resolved.build().and_then(|sim| sim.run(&mut NoRecorder)) {
                    Err(e) => println!("{head} {e}"),
                    Ok(out) => {
                        let v = &out.metrics.vehicle;
                        let num =
                            |x: Option<f64>, scale: f64, digits: usize| x.map_or("-".to_string(), |x| format!("{:.*}", digits, x * scale));
                        let pulls: Vec<String> = out.metrics.corners.iter().map(|c| format!("{:.0}", c.uemf_longitudinal_mean_n)).collect();
                        let margin = out.metrics.corners.iter().filter_map(|c| c.min_air_gap_m).reduce(f64::min);
                        println!(
                            "{head} {:>9} {:>10} {:>10} {:>12} {:>11}  {}",
                            num(v.braking_distance_m, 1.0, 2),
                            num(v.heading_change_rad, deg, 3),
                            num(v.lateral_deviation_m, 1.0, 3),
                            num(v.peak_yaw_rate_rad_s, deg, 3),
                            num(margin, 1e3, 3),
                            pulls.join(" / ")
                        );
                    }
                }
            }
        }
    }
}

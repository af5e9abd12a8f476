//! The torque-map machine against the SRM it is exported from (docs/MODEL.md §14): the stop from
//! 80 km/h on the default scenario, the braking window (no lead-in) and the whole run (with the
//! 2 s lead-in), each with the SRM at its steps (10 µs, 100 µs macro steps) and with the map at
//! its own (200 µs, 1 ms, a 1 ms lead-in). A fresh run synthesises its ISO road (1.4 ms for the
//! stop's 25 m, whatever the machine); `shared` runs take the road from a study's shared cache,
//! as a sweep's cases and repeated runs do. The `full-` cases are the full vehicle's window, four
//! corners of the DVAS structure (docs/MODEL.md §16). Run with `cargo bench -p iwmsim --bench
//! map`.

use iwmsim::core::Shared;
use iwmsim::{NoRecorder, Override, Simulation, Source, scenario_file, torque_map};

fn main() {
    divan::main();
}

const CASES: [&str; 6] = ["srm-window", "map-window", "srm-whole", "map-whole", "full-srm-window", "full-map-window"];

/// The map machine's sub-step: its preset's 200 µs, or the macro step itself (`-1ms-`).
fn map_dt(case: &str) -> f64 {
    if case.contains("-1ms-") { 1e-3 } else { 2e-4 }
}

fn simulation(case: &str) -> Simulation {
    let mut sets = vec![Override::new("manoeuvre.speed_kmh", 80.0)];
    if case.ends_with("window") {
        sets.push(Override::new("manoeuvre.lead_in_s", 0.0));
    }
    if case.starts_with("full") {
        sets.extend([Override::new("vehicle.kind", "full"), Override::new("suspension.structure", "dvas")]);
    }
    let map_file = case.contains("map").then(|| std::env::temp_dir().join(format!("iwmsim-bench-map-{}.toml", std::process::id())));
    if let Some(file) = &map_file {
        let srm = scenario_file::resolve(&Source::Default, &[]).unwrap();
        torque_map::write(&torque_map::export(&srm, 1e-5).unwrap(), file).unwrap();
        sets.extend([
            Override::new("motor.kind", "map"),
            Override::new("motor.map.file", file.display().to_string().as_str()),
            Override::new("simulation.dt", map_dt(case)),
            Override::new("simulation.macro_dt", 1e-3),
            Override::new("simulation.lead_in_dt", 1e-3),
        ]);
    }
    let sim = scenario_file::resolve(&Source::Default, &sets).unwrap().build().unwrap();
    // The resolved scenario holds the map's tables: the file is no longer needed.
    if let Some(file) = map_file {
        std::fs::remove_file(file).ok();
    }
    sim
}

#[divan::bench(args = CASES, sample_count = 10)]
fn stop_80kmh_fresh(bencher: divan::Bencher, case: &str) {
    let sim = simulation(case);
    bencher.bench(|| sim.run(&mut NoRecorder).unwrap().metrics.vehicle.braking_distance_m);
}

/// The windows only: a shared lead-in would be run once and kept.
#[divan::bench(args = ["srm-window", "map-window", "full-srm-window", "full-map-window", "full-map-1ms-window"], sample_count = 10)]
fn stop_80kmh_shared(bencher: divan::Bencher, case: &str) {
    let sim = simulation(case);
    let shared = Shared::default();
    sim.run_shared(&mut NoRecorder, &shared).unwrap();
    bencher.bench(|| sim.run_shared(&mut NoRecorder, &shared).unwrap().metrics.vehicle.braking_distance_m);
}

//! The map machine's step (docs/MODEL.md §14): every metric of a run with `motor.kind = "map"`
//! at a candidate (dt, macro_dt) against the same run at (1e-5 s, 1e-4 s), for presets that
//! brake, lock the wheel, drive and cruise, each with the map exported from its own SRM. Prints
//! the worst relative difference of each preset and step, and the metric it is in.
//!
//! Run: `cargo run --release -p iwmsim --example map_convergence`

use iwmsim::{NoRecorder, Override, Source, scenario_file, torque_map};

fn metrics(sets: &[Override], preset: &str) -> serde_json::Map<String, serde_json::Value> {
    let r = scenario_file::resolve(&Source::Preset(preset.into()), sets).unwrap();
    let out = r.build().unwrap().run(&mut NoRecorder).unwrap();
    match serde_json::to_value(&out.metrics).unwrap() {
        serde_json::Value::Object(m) => m,
        _ => unreachable!(),
    }
}

fn main() {
    let dir = std::env::temp_dir().join("iwmsim-map-convergence");
    let steps = [(5e-5, 5e-4), (1e-4, 1e-3), (2e-4, 1e-3), (5e-4, 1e-3), (1e-3, 1e-3)];
    println!("{:<28} {:>9} {:>9}  worst relative difference from (1e-5, 1e-4), in", "preset", "dt [s]", "H [s]");
    for preset in ["default", "dvas-asphalt-60kmh", "locked-wheel-asphalt-80kmh", "traction-8-6", "cruise-iso-c-60kmh", "bump-dvas-cruise"]
    {
        let srm = scenario_file::resolve(&Source::Preset(preset.into()), &[]).unwrap();
        let file = dir.join(format!("{preset}.toml"));
        torque_map::write(&torque_map::export(&srm, 1e-5).unwrap(), &file).unwrap();
        let map = |dt: f64, h: f64| {
            vec![
                Override::new("motor.kind", "map"),
                Override::new("motor.map.file", file.display().to_string().as_str()),
                Override::new("simulation.dt", dt),
                Override::new("simulation.macro_dt", h),
                Override::new("simulation.lead_in_dt", h),
            ]
        };
        let fine = metrics(&map(1e-5, 1e-4), preset);
        for (dt, h) in steps {
            let m = metrics(&map(dt, h), preset);
            let mut diffs: Vec<(f64, String, f64, f64)> = Vec::new();
            for (k, a) in &fine {
                let (Some(a), Some(b)) = (a.as_f64(), m.get(k).and_then(|v| v.as_f64())) else { continue };
                diffs.push(((b - a).abs() / a.abs().max(b.abs()).max(1e-12), k.clone(), a, b));
            }
            diffs.sort_by(|x, y| y.0.total_cmp(&x.0));
            let top: Vec<String> = diffs.iter().take(4).map(|(d, k, a, b)| format!("{k} {d:.1e} ({a:.4e} -> {b:.4e})")).collect();
            println!("{preset:<28} {dt:>9.0e} {h:>9.0e}  {}", top.join("; "));
        }
    }
}

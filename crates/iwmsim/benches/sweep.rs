//! Sweep throughput on one and on two worker threads: 16 cases (speeds 20–80 km/h × ε_x 0 and
//! 0.4 × seeds 1 and 2, default scenario, metrics only) into a fresh folder per iteration. The ratio of the two
//! medians is the sweep's scaling from one job to two. Run with `cargo bench -p iwmsim`.

use iwmsim::Source;
use iwmsim::sweep::{SweepFile, SweepOptions, run_sweep};

fn main() {
    divan::main();
}

#[divan::bench(args = [1, 2], sample_count = 5)]
fn sweep_16_cases(bencher: divan::Bencher, jobs: usize) {
    let spec: SweepFile = toml::from_str(
        r#"
        seeds = [1, 2]
        timeseries = false
        [grid]
        "manoeuvre.speed_kmh" = [20.0, 40.0, 60.0, 80.0]
        "motor.eccentricity.static_x" = [0.0, 0.4]
        "#,
    )
    .unwrap();
    bencher.with_inputs(|| tempfile::tempdir().unwrap()).bench_local_values(|dir| {
        let report =
            run_sweep(&spec, &Source::Default, "bench", dir.path(), &SweepOptions { jobs: Some(jobs), shard: None }, &|_, _| true).unwrap();
        assert_eq!(report.computed(), 16);
        dir
    });
}

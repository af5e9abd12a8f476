//! The cost of the linear analysis and of one optimisation: the damped modes, the analytic ride
//! RMS (8192 panels), the peak gains, and a small DVAS absorber optimisation on the analytic
//! RMS (8 particles × 3 iterations, one job). Run with `cargo bench -p iwmsim --bench design`.

use iwmsim::core::units::kmh_to_ms;
use iwmsim::linear::{self, IsoBand};
use iwmsim::optimize::{self, Options, Problem};
use iwmsim::{Override, Source, scenario_file};

fn main() {
    divan::main();
}

fn dvas() -> iwmsim::ResolvedScenario {
    scenario_file::resolve(&Source::Default, &[Override::new("suspension.structure", "dvas"), Override::new("road.profile.class", "C")])
        .unwrap()
}

#[divan::bench]
fn modes_dvas(bencher: divan::Bencher) {
    let l = linear::linearise(&dvas()).unwrap();
    bencher.bench(|| linear::modes(&l.model));
}

#[divan::bench]
fn ride_rms_dvas(bencher: divan::Bencher) {
    let r = dvas();
    let l = linear::linearise(&r).unwrap();
    let band = IsoBand::of(&r, None);
    bencher.bench(|| linear::ride_rms(&l.model, &band, kmh_to_ms(60.0)));
}

#[divan::bench]
fn peaks_dvas(bencher: divan::Bencher) {
    let l = linear::linearise(&dvas()).unwrap();
    bencher.bench(|| linear::peaks(&l.model, 0.1, 1000.0));
}

#[divan::bench(sample_count = 5)]
fn optimize_dvas_8x3(bencher: divan::Bencher) {
    let text = r#"
[set]
"suspension.structure" = "dvas"
"road.profile.class" = "C"
[parameters]
"suspension.dvas.k_d" = [10000.0, 200000.0]
"suspension.dvas.c_d" = [100.0, 8000.0]
[[objective]]
minimize = { "linear.sma_rms_m_s2" = 1.0 }
[[objective]]
minimize = { "linear.td_rms_m" = 1.0 }
[swarm]
particles = 8
iterations = 3
"#;
    let p = Problem::new(toml::from_str(text).unwrap(), std::path::Path::new("."), "bench").unwrap();
    bencher.bench(|| {
        let tmp = tempfile::tempdir().unwrap();
        optimize::run(&p, tmp.path(), Options { jobs: Some(1), force: false }, &|_, _, _| {}).unwrap()
    });
}

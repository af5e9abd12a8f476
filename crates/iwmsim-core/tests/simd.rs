//! The AVX2 build of the hot loops against their baseline build (src/simd.rs): the same IEEE
//! operations in the same order, so the same results to the last bit. Each test binary is its
//! own process under nextest, and the switch is process-wide.

use iwmsim_core::motor::srm::Chopping;
use iwmsim_core::simd;
use iwmsim_core::suspension::Structure;
use iwmsim_core::{Integrator, Manoeuvre, Scenario, VecRecorder};

/// A braking run's metrics, final state and every recorded sample, as text that shows each
/// number to the last bit (`{:?}` of an f64 round-trips).
fn run(baseline: bool, structure: Structure, integrator: Integrator, chopping: Chopping) -> String {
    simd::force_baseline(baseline);
    let mut s = Scenario::default();
    s.suspension.structure = structure;
    s.manoeuvre = Manoeuvre::EmergencyBraking { speed_kmh: 50.0, lead_in_s: 0.3 };
    s.motor.eccentricity.static_x = 0.4;
    s.motor.control.mode = chopping;
    s.simulation.integrator = integrator;
    s.simulation.output_interval = 1e-3;
    let mut rec = VecRecorder::default();
    let o = s.build().unwrap().run(&mut rec).unwrap();
    format!("{:?}\n{:?}\n{:?}\n{:?}", o.metrics, o.final_state, o.steps, rec.samples)
}

#[test]
fn the_wide_build_gives_the_baseline_builds_results_bit_for_bit() {
    simd::force_baseline(false);
    // Where the processor has no AVX2 both runs are the baseline build and the test says so.
    eprintln!("AVX2 build available: {}", simd::wide());
    for (structure, integrator, chopping) in [
        (Structure::Traditional, Integrator::Multirate, Chopping::Hard),
        (Structure::Dvas, Integrator::Multirate, Chopping::Soft),
        (Structure::Traditional, Integrator::Reference, Chopping::Hard),
    ] {
        let wide = run(false, structure, integrator, chopping);
        let baseline = run(true, structure, integrator, chopping);
        assert!(wide == baseline, "{structure:?} {integrator:?} {chopping:?}: the two builds differ");
    }
}

#[test]
fn the_constant_speed_engine_and_floquet_agree_bit_for_bit() {
    for integrator in [Integrator::Multirate, Integrator::Reference] {
        let mut s = Scenario::default();
        s.simulation.integrator = integrator;
        let sim = s.build().unwrap();
        let at = |baseline: bool| {
            simd::force_baseline(baseline);
            [15.0, 22.0].map(|v| sim.floquet(v).map(|f| (f.multiplier.to_bits(), f.peak_stiffness_ratio.to_bits())))
        };
        assert_eq!(at(false), at(true), "{integrator:?}");
    }
}

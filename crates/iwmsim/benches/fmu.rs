//! The cost of the co-simulation layer: the default scenario at 80 km/h with the lead-in (the
//! whole run) through the FMU's instance (`iwmsim::fmu::Slave`, the code behind `fmi2DoStep`)
//! at communication steps of 1 ms and of one internal step (100 µs, the multirate macro step),
//! against `Simulation::run` of the same scenario. Every output is read after every step, as a master would. Run with
//! `cargo bench -p iwmsim --bench fmu`.

use iwmsim::fmu::{BaseType, Slave, StepStatus};
use iwmsim::{NoRecorder, Override, Source, scenario_file};

fn main() {
    divan::main();
}

fn resolved() -> iwmsim::ResolvedScenario {
    scenario_file::resolve(&Source::Default, &[Override::new("manoeuvre.speed_kmh", 80.0)]).unwrap()
}

#[divan::bench(sample_count = 5)]
fn simulation_run(bencher: divan::Bencher) {
    let sim = resolved().build().unwrap();
    bencher.bench(|| sim.run(&mut NoRecorder).unwrap());
}

#[divan::bench(args = [1e-3, 1e-4], sample_count = 5)]
fn fmu_instance(bencher: divan::Bencher, h: f64) {
    let text = scenario_file::to_toml(resolved().scenario()).unwrap();
    let base = Slave::new(&text, None).unwrap();
    let outputs: Vec<u32> =
        base.variables().list().iter().filter(|v| v.base == BaseType::Real && v.start.is_none()).map(|v| v.value_reference).collect();
    bencher.bench(|| {
        let mut s = base.clone();
        s.setup_experiment(0.0).unwrap();
        s.enter_initialization().unwrap();
        s.exit_initialization().unwrap();
        let mut sum = 0.0;
        loop {
            let status = s.do_step(s.time(), h).unwrap();
            for &vr in &outputs {
                if let Ok(iwmsim::fmu::Value::Real(x)) = s.get(vr, BaseType::Real) {
                    sum += x;
                }
            }
            if let StepStatus::Ended(_) = status {
                break sum;
            }
        }
    });
}

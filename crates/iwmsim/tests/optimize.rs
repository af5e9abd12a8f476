//! The optimisation layer: reproducible on any number of jobs, resumable bit for bit, refusing
//! another problem's folder, and naming bad input.

use std::path::Path;

use iwmsim::optimize::{self, Options, Problem};

fn problem(text: &str) -> Problem {
    Problem::new(toml::from_str(text).unwrap(), Path::new("."), "test").unwrap()
}

const ABS: &str = r#"
seeds = [1]
[set]
"manoeuvre.speed_kmh" = 20.0
"manoeuvre.lead_in_s" = 0.2
[parameters]
"brake.controller.kp" = [2000.0, 30000.0]
"brake.controller.ki" = [50000.0, 800000.0]
[[objective]]
minimize = { braking_distance_m = 1.0, abs_slip_error_rms = 20.0 }
[[constraint]]
figure = "abs_slip_error_rms"
max = 0.05
[swarm]
particles = 4
iterations = ITER
seed = 5
"#;

fn abs(iterations: usize) -> Problem {
    problem(&ABS.replace("ITER", &iterations.to_string()))
}

/// The same problem on 1 and 2 jobs writes the same history byte for byte; a run extended from
/// 2 to 4 iterations in the same folder computes only the new evaluations and ends with the
/// history of a fresh 4-iteration run.
#[test]
fn optimisation_is_reproducible_and_resumable() {
    let tmp = tempfile::tempdir().unwrap();
    let quiet = |_: usize, _: usize, _: f64| {};
    let one = optimize::run(&abs(4), &tmp.path().join("one"), Options { jobs: Some(1), force: false }, &quiet).unwrap();
    let two = optimize::run(&abs(4), &tmp.path().join("two"), Options { jobs: Some(2), force: false }, &quiet).unwrap();
    let read = |d: &str| std::fs::read_to_string(tmp.path().join(d).join("history.csv")).unwrap();
    assert_eq!(read("one"), read("two"));
    assert_eq!(one.computed, 20);
    assert_eq!(two.history.len(), 20);

    let short = optimize::run(&abs(2), &tmp.path().join("grow"), Options::default(), &quiet).unwrap();
    assert_eq!(short.computed, 12);
    let grown = optimize::run(&abs(4), &tmp.path().join("grow"), Options::default(), &quiet).unwrap();
    assert_eq!(grown.computed, 8, "only the two new iterations run");
    assert_eq!(read("grow"), read("one"));
    assert_eq!(grown.chosen.as_ref().map(|c| c.0.x.clone()), one.chosen.as_ref().map(|c| c.0.x.clone()));
    let again = optimize::run(&abs(4), &tmp.path().join("grow"), Options::default(), &quiet).unwrap();
    assert_eq!(again.computed, 0);

    // Another problem in the same folder is refused (nothing is overwritten) unless forced.
    let other = problem(&ABS.replace("ITER", "1").replace("seed = 5", "seed = 6"));
    let err = optimize::run(&other, &tmp.path().join("grow"), Options::default(), &quiet).unwrap_err().to_string();
    assert!(err.contains("another problem") && err.contains("--force"), "{err}");
    assert_eq!(read("grow"), read("one"));
    let forced = optimize::run(&other, &tmp.path().join("grow"), Options { jobs: None, force: true }, &quiet).unwrap();
    assert_eq!(forced.computed, 8);

    // Every reported best is feasible and the best of the history.
    let (p, r) = one.chosen.unwrap();
    assert!(p.eval.is_feasible() && r.figures["abs_slip_error_rms"] <= 0.05);
    let best = one.history.iter().filter(|h| h.0.eval.is_feasible()).map(|h| h.0.eval.objectives[0]).fold(f64::INFINITY, f64::min);
    assert_eq!(p.eval.objectives[0], best);
}

/// A linear-analysis objective: the reported figures of the chosen point are what the linear
/// analysis gives for its `best.toml`, exactly.
#[test]
fn linear_objectives_re_evaluate_exactly() {
    let tmp = tempfile::tempdir().unwrap();
    let p = problem(
        r#"
[set]
"suspension.structure" = "dvas"
"manoeuvre.speed_kmh" = 60.0
[parameters]
"suspension.dvas.k_d" = [20000.0, 120000.0]
"suspension.dvas.c_d" = [300.0, 5000.0]
[[objective]]
minimize = { "linear.sma_rms_m_s2" = 1.0 }
[[objective]]
minimize = { "linear.td_rms_m" = 1.0 }
[swarm]
particles = 6
iterations = 3
"#,
    );
    let r = optimize::run(&p, tmp.path(), Options::default(), &|_, _, _| {}).unwrap();
    assert!(r.best.len() >= 2, "a front");
    for w in r.best.windows(2) {
        assert!(w[0].0.eval.objectives[0] <= w[1].0.eval.objectives[0] && w[0].0.eval.objectives[1] >= w[1].0.eval.objectives[1]);
    }
    let (chosen, rec) = r.chosen.unwrap();
    let best = iwmsim::scenario_file::resolve(&iwmsim::Source::File(tmp.path().join("best.toml")), &[]).unwrap();
    let l = iwmsim::linear::linearise(&best).unwrap();
    let rms = iwmsim::linear::ride_rms(&l.model, &iwmsim::linear::IsoBand::of(&best, None), iwmsim::core::units::kmh_to_ms(60.0));
    assert_eq!(rec.figures["linear.sma_rms_m_s2"], rms.sma_m_s2);
    assert_eq!(chosen.eval.objectives, vec![rms.sma_m_s2, rms.td_m]);
    for f in ["history.csv", "front.csv", "best.toml", "front.svg", "convergence-1.svg", "optimization.json"] {
        assert!(tmp.path().join(f).is_file(), "{f}");
    }
    // best.toml is the ride the figures describe: a long cruise at 60 km/h with the motor idle,
    // whose run gives the analytic RMS within 1 % (the base scenario's stop gave others).
    assert!(matches!(best.manoeuvre, iwmsim::core::Manoeuvre::Cruise { duration_s: Some(d), .. } if d >= 60.0));
    assert_eq!(best.motor.mode, iwmsim::core::motor::MotorMode::Idle);
    let outcome = best.build().unwrap().run(&mut iwmsim::NoRecorder).unwrap();
    let (v, c) = (&outcome.metrics.vehicle, outcome.metrics.corner());
    for (run, analytic, what) in [(v.sma_rms_m_s2, rms.sma_m_s2, "SMA"), (c.rs_rms_m, rms.rs_m, "RS"), (c.td_rms_m, rms.td_m, "TD")] {
        assert!((run / analytic - 1.0).abs() < 0.01, "{what}: run {run} against the analytic {analytic}");
    }
}

/// Bad problems name what is wrong.
/// A study's folder holds one kind of study: an optimisation refuses a sweep's or a run's
/// folder, and a sweep and a run refuse an optimisation's, before writing anything.
#[test]
fn a_folder_of_another_kind_of_study_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let quiet = |_: usize, _: usize, _: f64| {};
    for (mark, what) in [("sweep.json", "holds a sweep (sweep.json), not an optimisation"), ("summary.json", "holds a run (summary.json)")]
    {
        let dir = tmp.path().join(mark);
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join(mark), "{}").unwrap();
        let e = optimize::run(&abs(1), &dir, Options::default(), &quiet).unwrap_err().to_string();
        assert!(e.contains(what), "{e}");
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1, "nothing written beside {mark}");
    }
    let dir = tmp.path().join("opt");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("optimization.json"), "{}").unwrap();
    let spec: iwmsim::sweep::SweepFile = toml::from_str("[grid]\n\"manoeuvre.speed_kmh\" = [20.0]\n").unwrap();
    let e = iwmsim::sweep::run_sweep(&spec, &iwmsim::Source::Default, "s", &dir, &Default::default(), &|_, _| true).unwrap_err();
    assert!(e.to_string().contains("holds an optimisation (optimization.json), not a sweep"), "{e}");
    let resolved = iwmsim::scenario_file::resolve(&iwmsim::Source::Default, &[]).unwrap();
    let e = iwmsim::run::run_to_folder(&resolved, &dir, &Default::default()).unwrap_err();
    assert!(e.to_string().contains("holds an optimisation (optimization.json), not a run"), "{e}");
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1);
}

#[test]
fn bad_problems_are_named() {
    let err = |text: &str| Problem::new(toml::from_str(text).unwrap(), Path::new("."), "t").unwrap_err().to_string();
    let base = "[parameters]\n\"suspension.dvas.k_d\" = [20000.0, 120000.0]\n";
    let e = err(&format!("{base}[[objective]]\nminimize = {{ braking_distanse_m = 1.0 }}\n"));
    assert!(e.contains("unknown figure `braking_distanse_m`") && e.contains("braking_distance_m"), "{e}");
    let e = err("[parameters]\n\"suspension.dvas.k_d\" = [-5.0, 120000.0]\n[[objective]]\nminimize = { sma_rms_m_s2 = 1.0 }\n");
    assert!(e.contains("suspension.dvas.k_d") && e.contains("N/m"), "{e}");
    let e = err("[parameters]\n\"suspension.dvas.k_d\" = [5.0, 1.0]\n[[objective]]\nminimize = { sma_rms_m_s2 = 1.0 }\n");
    assert!(e.contains("lower < upper"), "{e}");
    let e = err(&format!(
        "{base}[[objective]]\nminimize = {{ sma_rms_m_s2 = 1.0 }}\n[[objective]]\nminimize = {{ td_rms_m = 1.0 }}\n[[objective]]\nminimize = {{ rs_rms_m = 1.0 }}\n"
    ));
    assert!(e.contains("3 objectives"), "{e}");
    // An objective's name heads a column of history.csv: a comma, a quote or a line break would
    // break the table a resume reads back, and two objectives of one name would share a column.
    for name in ["a,b", "two\\nlines", "q\\\"uote", ""] {
        let e = err(&format!("{base}[[objective]]\nname = \"{name}\"\nminimize = {{ sma_rms_m_s2 = 1.0 }}\n"));
        assert!(e.contains("objective 1: name = ") && e.contains("history.csv"), "{name}: {e}");
    }
    let e = err(&format!(
        "{base}[[objective]]\nname = \"ride\"\nminimize = {{ sma_rms_m_s2 = 1.0 }}\n[[objective]]\nname = \"ride\"\nminimize = {{ td_rms_m = 1.0 }}\n"
    ));
    assert!(e.contains("objective 2: name = \"ride\" is the name of another objective"), "{e}");
    let e = err(&format!("{base}[set]\n\"suspension.dvas.k_d\" = 50000.0\n[[objective]]\nminimize = {{ sma_rms_m_s2 = 1.0 }}\n"));
    assert!(e.contains("\"suspension.dvas.k_d\" is both fixed in [set] and a parameter"), "{e}");
    // An unsatisfiable constraint, an empty archive and a bad seed count, in words.
    let one = "[[objective]]\nminimize = { sma_rms_m_s2 = 1.0 }\n";
    let e = err(&format!("{base}{one}[[constraint]]\nfigure = \"rs_rms_m\"\nmin = 0.02\nmax = 0.01\n"));
    assert!(e.contains("min = 0.02 is above max = 0.01"), "{e}");
    let e = err(&format!("{base}{one}[swarm]\narchive = 0\n"));
    assert!(e.contains("archive = 0: expected at least 1"), "{e}");
    let e = err(&format!("seeds = 0\n{base}{one}"));
    assert!(e.contains("seeds = 0: expected a count in 1..=1000") && !e.contains("Count("), "{e}");
}

/// The shipped problems are valid, and each runs an initial swarm.
#[test]
fn shipped_problems_are_valid() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../optimizations");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        let mut p = Problem::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        n += 1;
        p.spec.swarm.iterations = 0;
        p.spec.swarm.particles = 2;
        p.seeds.truncate(1);
        let tmp = tempfile::tempdir().unwrap();
        let r = optimize::run(&p, tmp.path(), Options::default(), &|_, _, _| {}).unwrap();
        assert_eq!(r.history.len(), 2);
        assert!(r.history.iter().all(|h| h.1.error.is_none()), "{}: {:?}", path.display(), r.history);
    }
    assert!(n >= 3);
}

/// CMA-ES through the problem layer: a one-objective linear problem, the same history on 1 and 2
/// jobs, resumable, and a two-objective CMA-ES problem refused.
#[test]
fn cmaes_problems_run_and_resume() {
    let text = r#"
method = "cmaes"
[set]
"suspension.structure" = "dvas"
[parameters]
"suspension.dvas.k_d" = [20000.0, 120000.0]
"suspension.dvas.c_d" = [300.0, 5000.0]
[[objective]]
minimize = { "linear.sma_rms_m_s2" = 1.0, "linear.td_rms_m" = 100.0 }
[swarm]
particles = 6
iterations = ITER
"#;
    let tmp = tempfile::tempdir().unwrap();
    let quiet = |_: usize, _: usize, _: f64| {};
    let p = |it: usize| problem(&text.replace("ITER", &it.to_string()));
    let one = optimize::run(&p(6), &tmp.path().join("one"), Options { jobs: Some(1), force: false }, &quiet).unwrap();
    optimize::run(&p(6), &tmp.path().join("two"), Options { jobs: Some(2), force: false }, &quiet).unwrap();
    let read = |d: &str| std::fs::read_to_string(tmp.path().join(d).join("history.csv")).unwrap();
    assert_eq!(read("one"), read("two"));
    assert_eq!(one.history.len(), 42);
    optimize::run(&p(3), &tmp.path().join("grow"), Options::default(), &quiet).unwrap();
    let grown = optimize::run(&p(6), &tmp.path().join("grow"), Options::default(), &quiet).unwrap();
    assert_eq!(grown.computed, 18);
    assert_eq!(read("grow"), read("one"));
    let best = one.chosen.unwrap();
    let first = one.history.iter().filter(|h| h.0.iteration == 0).map(|h| h.0.eval.objectives[0]).fold(f64::INFINITY, f64::min);
    assert!(best.0.eval.objectives[0] <= first);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(tmp.path().join("one/optimization.json")).unwrap()).unwrap();
    assert_eq!(summary["method"], "cmaes");
    let two_objectives = text.replace("ITER", "1") + "[[objective]]\nminimize = { \"linear.rs_rms_m\" = 1.0 }\n";
    let e = Problem::new(toml::from_str(&two_objectives).unwrap(), Path::new("."), "t").unwrap_err().to_string();
    assert!(e.contains("cmaes") && e.contains("one objective"), "{e}");
}

/// A logarithmic parameter is searched in ln: the initial Latin hypercube puts exactly one of
/// n particles in each of n equal strata of ln k_d, every value stays inside the bounds, and a
/// non-positive lower bound or an unknown scale is refused.
#[test]
fn log_scale_parameters_are_searched_in_ln() {
    let text = r#"
[set]
"suspension.structure" = "dvas"
[parameters]
"suspension.dvas.k_d" = [10000.0, 1000000.0, "log"]
[[objective]]
minimize = { "linear.sma_rms_m_s2" = 1.0 }
[swarm]
particles = 10
iterations = 2
"#;
    let tmp = tempfile::tempdir().unwrap();
    let r = optimize::run(&problem(text), tmp.path(), Options::default(), &|_, _, _| {}).unwrap();
    let mut strata: Vec<usize> = r
        .history
        .iter()
        .filter(|h| h.0.iteration == 0)
        .map(|h| ((h.0.x[0].ln() - 1e4f64.ln()) / (1e6f64.ln() - 1e4f64.ln()) * 10.0) as usize)
        .collect();
    strata.sort();
    assert_eq!(strata, (0..10).collect::<Vec<_>>());
    assert!(r.history.iter().all(|h| (1e4..=1e6).contains(&h.0.x[0])));
    let summary: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(tmp.path().join("optimization.json")).unwrap()).unwrap();
    assert_eq!(summary["parameters"][0]["scale"], "log");
    let err = |t: &str| Problem::new(toml::from_str(t).unwrap(), Path::new("."), "t").unwrap_err().to_string();
    assert!(err(&text.replace("10000.0, 1000000.0, \"log\"", "0.0, 1000000.0, \"log\"")).contains("0 < lower < upper"));
    assert!(err(&text.replace("\"log\"]", "\"ln\"]")).contains("\"linear\" or \"log\""));
}

/// The model and stability figures come from the built scenario without a run: they equal the
/// static check and the Floquet analysis of `best.toml` at the manoeuvre's speed, exactly.
#[test]
fn stability_figures_need_no_run() {
    let text = r#"
[set]
"manoeuvre.speed_kmh" = 40.0
[parameters]
"suspension.traditional.c_sa" = [100.0, 2000.0]
[[objective]]
minimize = { "linear.sma_rms_m_s2" = 1.0 }
[[constraint]]
figure = "stability.growth_rate_per_s"
max = 0.0
[[constraint]]
figure = "model.uemf_stability_ratio"
max = 1.0
[swarm]
particles = 3
iterations = 1
"#;
    let tmp = tempfile::tempdir().unwrap();
    let r = optimize::run(&problem(text), tmp.path(), Options::default(), &|_, _, _| {}).unwrap();
    let (_, rec) = r.chosen.unwrap();
    let best = iwmsim::scenario_file::resolve(&iwmsim::Source::File(tmp.path().join("best.toml")), &[]).unwrap();
    let sim = best.build().unwrap();
    let f = sim.floquet(iwmsim::core::units::kmh_to_ms(40.0)).unwrap();
    assert_eq!(rec.figures["stability.growth_rate_per_s"], f.growth_rate);
    assert!(f.growth_rate < 0.0);
    assert_eq!(rec.figures["model.uemf_stability_ratio"], sim.uemf_stability_ratio().unwrap());
}

/// A Magic Formula coefficient is a design parameter by its property-file name: the friction
/// scaling LMUX on the shipped dry tyre, for the shortest stop, ends at the top of its bounds
/// (more friction, a shorter stop), and its best point's figures are a run of that LMUX.
#[test]
fn a_tyre_coefficient_is_a_design_parameter() {
    let tmp = tempfile::tempdir().unwrap();
    let p = problem(
        r#"
preset = "mf-dry-asphalt"
seeds = [1]
[set]
"manoeuvre.lead_in_s" = 0.2
[parameters]
"tire.mf.LMUX" = [0.6, 1.0]
[[objective]]
minimize = { braking_distance_m = 1.0 }
[swarm]
particles = 4
iterations = 3
seed = 2
"#,
    );
    let r = optimize::run(&p, &tmp.path().join("o"), Options::default(), &|_, _, _| {}).unwrap();
    let (best, report) = r.chosen.unwrap();
    let lmux = best.x[0];
    assert!(lmux > 0.9, "LMUX {lmux}");
    let sets = [iwmsim::Override::new("manoeuvre.lead_in_s", 0.2), iwmsim::Override::new("tire.mf.LMUX", lmux)];
    let resolved = iwmsim::scenario_file::resolve(&iwmsim::Source::Preset("mf-dry-asphalt".into()), &sets).unwrap();
    let run = resolved.build().unwrap().run(&mut iwmsim::NoRecorder).unwrap();
    assert_eq!(report.figures["braking_distance_m"], run.metrics.vehicle.braking_distance_m.unwrap());
}

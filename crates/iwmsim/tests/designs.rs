//! Sweep designs beyond a grid: `seeds = N`, `[zip]`, `[sample]` (random, lhs, sobol, halton with
//! distributions), their case order and keys (a grown sample re-runs nothing it has), and their
//! errors.

use iwmsim::Source;
use iwmsim::sweep::{SweepFile, SweepOptions, expand, run_sweep};

fn spec(text: &str) -> SweepFile {
    toml::from_str(text).unwrap()
}

const FAST: &str = "timeseries = false\n[set]\n\"manoeuvre.lead_in_s\" = 0.05\n\"manoeuvre.speed_kmh\" = 15.0\n";

#[test]
fn seeds_n_is_seeds_one_to_n_and_zip_varies_axes_together() {
    let cases = expand(&spec("seeds = 3\n[zip]\n\"manoeuvre.speed_kmh\" = [20.0, 30.0]\n\"quarter_car.m_b\" = [300.0, 350.0]\n")).unwrap();
    assert_eq!(cases.len(), 6);
    let seeds: Vec<u64> = cases.iter().map(|c| c.seed.unwrap()).collect();
    assert_eq!(seeds, [1, 2, 3, 1, 2, 3]);
    let row = |c: &iwmsim::sweep::Case| c.values.iter().map(|(_, v)| v.as_float().unwrap()).collect::<Vec<_>>();
    assert_eq!(row(&cases[0]), [20.0, 300.0]);
    assert_eq!(row(&cases[5]), [30.0, 350.0]);
    let err = expand(&spec("[zip]\n\"manoeuvre.speed_kmh\" = [20.0, 30.0]\n\"quarter_car.m_b\" = [300.0]\n")).unwrap_err().to_string();
    assert!(err.contains("one length"), "{err}");
    assert!(expand(&spec("seeds = 0\n")).unwrap_err().to_string().contains("seeds = 0"));
}

#[test]
fn a_sample_draws_each_parameter_from_its_distribution_within_its_range() {
    let s = spec(
        "[sample]\nn = 64\nmethod = \"lhs\"\nseed = 3\n\"motor.eccentricity.static_x\" = \"uniform(0, 0.4)\"\n\"quarter_car.m_b\" = \"normal(332, 30)\"\n\"road.profile.harmonics\" = \"discrete([500, 1000, 2000])\"\n",
    );
    let cases = expand(&s).unwrap();
    assert_eq!(cases.len(), 64);
    let get = |c: &iwmsim::sweep::Case, p: &str| c.values.iter().find(|(k, _)| k == p).unwrap().1.clone();
    // One point per stratum of the uniform: 64 equal strata of [0, 0.4].
    let mut strata: Vec<usize> =
        cases.iter().map(|c| (get(c, "motor.eccentricity.static_x").as_float().unwrap() / 0.4 * 64.0) as usize).collect();
    strata.sort_unstable();
    assert_eq!(strata, (0..64).collect::<Vec<_>>());
    let masses: Vec<f64> = cases.iter().map(|c| get(c, "quarter_car.m_b").as_float().unwrap()).collect();
    let mean = masses.iter().sum::<f64>() / 64.0;
    assert!((mean - 332.0).abs() < 3.0, "{mean}");
    assert!(cases.iter().all(|c| [500, 1000, 2000].contains(&get(c, "road.profile.harmonics").as_integer().unwrap())));
    // The same design twice, bit for bit.
    let again = expand(&s).unwrap();
    assert!(cases.iter().zip(&again).all(|(a, b)| a.values == b.values));
    for (bad, says) in [
        ("[sample]\nn = 4\n\"nope.x\" = \"uniform(0, 1)\"\n", "not a parameter"),
        (
            "[sample]\nn = 4\nmethod = \"grid\"\n\"quarter_car.m_b\" = \"uniform(300, 400)\"\n",
            "expected random, lhs, sobol, halton, saltelli or morris",
        ),
        ("[sample]\nn = 4\n\"quarter_car.m_b\" = \"uniform(400, 300)\"\n", "lo must be below hi"),
        ("[sample]\n\"quarter_car.m_b\" = \"uniform(300, 400)\"\n", "needs n"),
        ("[grid]\n\"quarter_car.m_b\" = [300.0]\n[sample]\nn = 2\n\"quarter_car.m_b\" = \"uniform(300, 400)\"\n", "varied twice"),
    ] {
        let err = expand(&spec(bad)).unwrap_err().to_string();
        assert!(err.contains(says), "{bad}: {err}");
    }
}

#[test]
fn growing_a_sobol_sample_runs_only_the_new_cases() {
    let dir = tempfile::tempdir().unwrap();
    let design =
        |n: usize| spec(&format!("{FAST}[sample]\nn = {n}\nmethod = \"sobol\"\n\"motor.eccentricity.static_x\" = \"uniform(0, 0.4)\"\n"));
    let options = SweepOptions { jobs: Some(2), shard: None };
    let first = run_sweep(&design(64), &Source::Default, "grow", dir.path(), &options, &|_, _| true).unwrap();
    assert_eq!(first.computed(), 64);
    let grown = run_sweep(&design(128), &Source::Default, "grow", dir.path(), &options, &|_, _| true).unwrap();
    assert_eq!((grown.cases.len(), grown.computed()), (128, 64), "only the 64 new points run");
    // Reproducible across --jobs: one job gives the same table.
    let other = tempfile::tempdir().unwrap();
    run_sweep(&design(128), &Source::Default, "grow", other.path(), &SweepOptions { jobs: Some(1), shard: None }, &|_, _| true).unwrap();
    let table = |d: &std::path::Path| std::fs::read_to_string(d.join("results.csv")).unwrap();
    assert_eq!(table(dir.path()).lines().count(), 129);
    assert_eq!(table(dir.path()), table(other.path()), "grown on 2 jobs = run at once on 1");
}

#[test]
fn the_shipped_sweeps_expand() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../sweeps");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            let cases = expand(&SweepFile::read(&path).unwrap()).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            assert!(!cases.is_empty());
            n += 1;
        }
    }
    let mc = expand(&SweepFile::read(&dir.join("eccentricity-tolerance-mc.toml")).unwrap()).unwrap();
    assert_eq!(mc.len(), 64 * 3);
    assert!(n >= 3);
}

#[test]
fn a_saltelli_sweep_gives_sobol_indices_and_refuses_to_be_crossed() {
    let dir = tempfile::tempdir().unwrap();
    let s = spec(&format!(
        "{FAST}[sample]\nn = 16\nmethod = \"saltelli\"\n\"motor.eccentricity.static_x\" = \"uniform(0, 0.4)\"\n\"quarter_car.m_b\" = \"uniform(300, 360)\"\n"
    ));
    let cases = expand(&s).unwrap();
    assert_eq!(cases.len(), 16 * (2 + 2));
    let roles: Vec<String> =
        cases[..4].iter().map(|c| c.values.iter().find(|(k, _)| k == "saltelli").unwrap().1.as_str().unwrap().to_string()).collect();
    assert_eq!(roles, ["A", "B", "AB:motor.eccentricity.static_x", "AB:quarter_car.m_b"]);
    // AB^(i) is A with parameter i from B.
    let v = |c: &iwmsim::sweep::Case, p: &str| c.values.iter().find(|(k, _)| k == p).unwrap().1.as_float().unwrap();
    assert_eq!(v(&cases[2], "motor.eccentricity.static_x"), v(&cases[1], "motor.eccentricity.static_x"));
    assert_eq!(v(&cases[2], "quarter_car.m_b"), v(&cases[0], "quarter_car.m_b"));
    // The role is a column, not an override.
    assert!(cases.iter().all(|c| c.overrides.iter().all(|o| o.path() != "saltelli")));
    run_sweep(&s, &Source::Default, "salt", dir.path(), &SweepOptions { jobs: Some(2), shard: None }, &|_, _| true).unwrap();
    let (kind, idx, files) =
        iwmsim::sensitivity::analyze(&dir.path().join("results.csv"), "braking_distance_m", 200, &dir.path().join("sens")).unwrap();
    assert_eq!(kind, iwmsim::sensitivity::Kind::Sobol);
    assert_eq!(idx.len(), 2);
    assert!(idx.iter().all(|x| x.st.is_finite() && x.st_ci.0 <= x.st_ci.1));
    assert!(files.iter().any(|f| f.extension().is_some_and(|e| e == "png")));
    // Too few resamples for an interval: refused, naming the count.
    let e = iwmsim::sensitivity::analyze(&dir.path().join("results.csv"), "braking_distance_m", 0, &dir.path().join("s0")).unwrap_err();
    assert!(e.to_string().contains("--resamples 0") && e.to_string().contains("at least 100"), "{e}");
    // Too few base points: refused, naming them and the least.
    let small = spec(&format!("{FAST}[sample]\nn = 8\nmethod = \"saltelli\"\n\"quarter_car.m_b\" = \"uniform(300, 360)\"\n"));
    let few = tempfile::tempdir().unwrap();
    run_sweep(&small, &Source::Default, "few", few.path(), &SweepOptions { jobs: Some(2), shard: None }, &|_, _| true).unwrap();
    let e = iwmsim::sensitivity::analyze(&few.path().join("results.csv"), "braking_distance_m", 200, &few.path().join("s")).unwrap_err();
    assert!(e.to_string().contains("8 base points") && e.to_string().contains("at least 16"), "{e}");
    // Crossed with seeds, the design is refused by the estimator.
    let crossed = spec(&format!("seeds = 2\n{FAST}[sample]\nn = 2\nmethod = \"saltelli\"\n\"quarter_car.m_b\" = \"uniform(300, 360)\"\n"));
    let other = tempfile::tempdir().unwrap();
    run_sweep(&crossed, &Source::Default, "x", other.path(), &SweepOptions { jobs: Some(2), shard: None }, &|_, _| true).unwrap();
    let err = iwmsim::sensitivity::analyze(&other.path().join("results.csv"), "braking_distance_m", 10, &other.path().join("s"))
        .unwrap_err()
        .to_string();
    assert!(err.contains("must not be crossed"), "{err}");
}

#[test]
fn a_morris_sweep_screens_its_parameters() {
    let dir = tempfile::tempdir().unwrap();
    let s = spec(&format!(
        "{FAST}[sample]\nn = 4\nmethod = \"morris\"\n\"motor.eccentricity.static_x\" = \"uniform(0, 0.4)\"\n\"quarter_car.m_b\" = \"uniform(300, 360)\"\n"
    ));
    assert_eq!(expand(&s).unwrap().len(), 4 * 3);
    run_sweep(&s, &Source::Default, "mo", dir.path(), &SweepOptions { jobs: Some(2), shard: None }, &|_, _| true).unwrap();
    let (kind, m, _) =
        iwmsim::sensitivity::analyze(&dir.path().join("results.csv"), "braking_distance_m", 10, &dir.path().join("s")).unwrap();
    assert_eq!(kind, iwmsim::sensitivity::Kind::Morris);
    // The eccentricity lengthens the stop far more than ±30 kg of body mass does.
    assert!(m[0].s1 > 5.0 * m[1].s1, "{m:?}");
}

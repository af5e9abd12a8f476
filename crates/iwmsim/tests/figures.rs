//! The figures a reviewer sees: no legend lies over plotted data, on every figure of the paper's
//! study (`paper --quick`), the stability scan, the ECDF of `stats`, the Bode plots, an
//! optimisation's convergence and front, the run dashboard and `iwmsim tire`'s curves; every axis names its unit. The layouts come from the drawing itself (`iwmsim::plot::capture`).

use std::path::Path;

use iwmsim::plot::{Layout, capture};
use iwmsim::scenario_file::{self, Source};
use iwmsim::stability::{self, Mode};

fn every_figure(dir: &Path) {
    let paper = dir.join("paper");
    iwmsim::paper::run(&paper, &iwmsim::paper::Settings::of(true, false), None, false, &|_, _| true).unwrap();
    let default = scenario_file::resolve(&Source::Default, &[]).unwrap();
    stability::run(&default, stability::DEFAULT_RANGE, Mode::Auto, &dir.join("stability"), false).unwrap();
    let by = ["suspension.structure".to_string(), "eccentricity".to_string()];
    iwmsim::stats::write_stats(&paper.join("runs/results.csv"), &by, &["braking_distance_m".to_string()], &dir.join("stats")).unwrap();
    let frf = iwmsim::linear::frf_report(&default, None, None, true, iwmsim::linear::FRF_DEFAULT_RANGE).unwrap();
    frf.write(&dir.join("frf"), false).unwrap();
    let problem = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../optimizations/dvas-absorber-iso-c-60kmh.toml");
    let problem = iwmsim::optimize::Problem::read(&problem).unwrap();
    iwmsim::optimize::run(&problem, &dir.join("optimize"), iwmsim::optimize::Options { jobs: None, force: false }, &|_, _, _| {}).unwrap();
    let run = dir.join("run");
    iwmsim::run::run_to_folder(&default, &run, &iwmsim::run::RunOptions::default()).unwrap();
    iwmsim::view::plot_run(&run, &run.join("plots"), None, false).unwrap();
    iwmsim::view::plot_run(&run, &run.join("plots-lead-in"), None, true).unwrap();
    let tyre = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/tires/burckhardt-dry-asphalt.tir");
    iwmsim::tire_report::tire_report(&tyre).unwrap().write(&dir.join("tire"), false).unwrap();
}

#[test]
fn no_legend_covers_plotted_data() {
    let tmp = tempfile::tempdir().unwrap();
    let ((), layouts) = capture(|| every_figure(tmp.path()));
    let with_legend: Vec<&Layout> = layouts.iter().filter(|l| l.legend.is_some()).collect();
    for l in &with_legend {
        assert_eq!(l.covered, 0, "the legend of `{}` covers {} cells of data: {l:?}", l.title, l.covered);
        let (x0, y0, x1, y1) = l.legend.unwrap();
        assert!(x0 >= 0 && y0 >= 0 && x1 > x0 && y1 > y0, "`{}`: {l:?}", l.title);
    }
    // Every axis names its unit, `[–]` for a pure number (a parameter index is a category).
    for l in &layouts {
        for label in [&l.x_label, &l.y_label] {
            assert!(
                label.contains('[') && label.contains(']') || label.starts_with("parameter ("),
                "`{}`: axis `{label}` has no unit",
                l.title
            );
        }
    }
    // The figures the review named are among them, each with its legend.
    for title in ["Floquet growth rate", "Parametric bands of the bearing", "ECDF of braking_distance_m", "Fig. 3a", "Combined slip at F_z"]
    {
        assert!(with_legend.iter().any(|l| l.title.starts_with(title)), "no `{title}` with a legend among {}", layouts.len());
    }
    assert!(with_legend.len() >= 20, "{} charts with a legend", with_legend.len());
}

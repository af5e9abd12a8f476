//! The commands that read runs and results: `plot`, `compare`, `stats` and `sensitivity`.

use std::path::{Path, PathBuf};

use anyhow::Result;

#[derive(clap::Args)]
pub(crate) struct PlotArgs {
    /// The run folder (of `iwmsim run`, or a sweep's cases/<id>).
    run: PathBuf,
    /// Output folder (default: RUN/plots).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Plot these channels instead, one panel each: --channels v,slip,f_uv.
    #[arg(long, value_delimiter = ',')]
    channels: Option<Vec<String>>,
    /// Also show the lead-in at constant speed before the window (t < 0); by default the plots
    /// show the window alone.
    #[arg(long)]
    lead_in: bool,
}

#[derive(clap::Args)]
pub(crate) struct CompareArgs {
    /// Run folders (two or more; the first is the base).
    #[arg(required = true, num_args = 2..)]
    runs: Vec<PathBuf>,
    /// Output folder for comparison.md, comparison.csv and the plots.
    #[arg(long, default_value = "out/compare")]
    out: PathBuf,
    /// Also overlay the lead-in at constant speed before the window (t < 0); by default the
    /// overlays show the window alone.
    #[arg(long)]
    lead_in: bool,
}

#[derive(clap::Args)]
pub(crate) struct StatsArgs {
    /// The results table (CSV).
    results: PathBuf,
    /// Group by these columns: --by manoeuvre.speed_kmh,suspension.structure.
    #[arg(long, value_delimiter = ',')]
    by: Vec<String>,
    /// These metrics (default: every metric column); each gets an ECDF figure.
    #[arg(long = "metric", value_delimiter = ',')]
    metrics: Vec<String>,
    /// Output folder (default: stats/ beside the table).
    #[arg(long)]
    out: Option<PathBuf>,
}

#[derive(clap::Args)]
pub(crate) struct SensitivityArgs {
    /// The results table of the Saltelli sweep.
    results: PathBuf,
    /// The metric (a column of the table).
    #[arg(long)]
    metric: String,
    /// Bootstrap resamples.
    #[arg(long, default_value_t = 1000)]
    resamples: usize,
    /// Output folder (default: sensitivity/ beside the table).
    #[arg(long)]
    out: Option<PathBuf>,
}

/// `iwmsim plot`.
pub(crate) fn plot(args: PlotArgs) -> Result<()> {
    let PlotArgs { run, out, channels, lead_in } = args;
    let out = out.unwrap_or_else(|| iwmsim::view::default_plot_dir(&run));
    for f in iwmsim::view::plot_run(&run, &out, channels.as_deref(), lead_in)? {
        println!("{}", f.display());
    }
    Ok(())
}

/// `iwmsim compare`.
pub(crate) fn compare(args: CompareArgs) -> Result<()> {
    let CompareArgs { runs, out, lead_in } = args;
    let c = iwmsim::view::compare(&runs, &out, lead_in)?;
    if c.differences.is_empty() {
        println!("scenarios: the same (but for the name)");
    } else {
        println!("scenario parameters that differ:");
        for (path, values) in &c.differences {
            println!("  {path:<40} {}", values.join("  |  "));
        }
    }
    println!("{:<30} {:>16} {:>16} {:>12}", "metric", c.runs[0].chars().take(16).collect::<String>(), "last - first", "relative");
    for m in &c.metrics {
        let last = m.values.len() - 1;
        let f = |v: Option<f64>| v.map_or("-".to_string(), |x| iwmsim::number::metric(&m.name, x));
        println!(
            "{:<30} {:>16} {:>16} {:>12}",
            m.name,
            f(m.values[0]),
            f(m.diffs()[last]),
            m.relative()[last].map_or("-".into(), iwmsim::number::percent)
        );
    }
    for f in &c.files {
        println!("{}", f.display());
    }
    Ok(())
}

/// `iwmsim stats`.
pub(crate) fn stats(args: StatsArgs) -> Result<()> {
    let StatsArgs { results, by, metrics, out } = args;
    let out = out.unwrap_or_else(|| results.parent().unwrap_or(Path::new(".")).join("stats"));
    let (groups, files) = iwmsim::stats::write_stats(&results, &by, &metrics, &out)?;
    for g in &groups {
        let failed: usize = g.failures.values().sum();
        let key = if by.is_empty() {
            "all".to_string()
        } else {
            by.iter().zip(&g.key).map(|(b, k)| format!("{b}={k}")).collect::<Vec<_>>().join(", ")
        };
        println!("{key}: {} cases, {failed} failed", g.cases);
        for (name, s) in g.metrics.iter().filter(|(m, _)| metrics.is_empty() || metrics.contains(m)).take(if metrics.is_empty() {
            4
        } else {
            usize::MAX
        }) {
            let f = |x: f64| iwmsim::number::metric(name, x);
            println!("  {name:<28} mean {}  std {}  5% {}  50% {}  95% {}", f(s.mean), f(s.std), f(s.q05), f(s.q50), f(s.q95));
        }
    }
    for (name, n) in iwmsim::stats::non_finite_metrics(&groups) {
        eprintln!(
            "warning: `{name}` has {n} value(s) that are not finite (NaN, inf, or too large for a double) in cases that succeeded; they are left out of its statistics and counted in `non_finite`"
        );
    }
    for f in files {
        println!("{}", f.display());
    }
    Ok(())
}

/// `iwmsim sensitivity`.
pub(crate) fn sensitivity(args: SensitivityArgs) -> Result<()> {
    let SensitivityArgs { results, metric, resamples, out } = args;
    let out = out.unwrap_or_else(|| results.parent().unwrap_or(Path::new(".")).join("sensitivity"));
    let (kind, idx, files) = iwmsim::sensitivity::analyze(&results, &metric, resamples, &out)?;
    match kind {
        iwmsim::sensitivity::Kind::Sobol => {
            println!("{:<36} {:>7} {:>18} {:>7} {:>18}", "parameter", "S1", "95 %", "ST", "95 %");
            for x in &idx {
                println!(
                    "{:<36} {:>7.3} [{:>7.3}, {:>7.3}] {:>7.3} [{:>7.3}, {:>7.3}]",
                    x.name, x.s1, x.s1_ci.0, x.s1_ci.1, x.st, x.st_ci.0, x.st_ci.1
                );
            }
            for note in idx.iter().filter_map(|x| x.implausible()) {
                eprintln!("warning: {note}");
            }
        }
        iwmsim::sensitivity::Kind::Morris => {
            println!("{:<36} {:>12} {:>12}", "parameter", "mu*", "sigma");
            for x in &idx {
                println!("{:<36} {:>12} {:>12}", x.name, iwmsim::number::sig(x.s1, 4), iwmsim::number::sig(x.st, 4));
            }
        }
    }
    for f in files {
        println!("{}", f.display());
    }
    Ok(())
}

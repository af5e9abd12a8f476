//! `iwmsim presets` and `params`: what a scenario can name.

use anyhow::Result;
use iwmsim::core::Scenario;
use iwmsim::core::road::{IsoClass, IsoLevel};
use iwmsim::core::suspension::{Structure, Suspension};
use iwmsim::core::tire::SURFACES;
use iwmsim::{PRESETS, scenario_file};

/// `iwmsim presets`.
pub(crate) fn presets() {
    println!(
        "Surfaces (road.surface; paper Table 1 with the coefficient rows of concrete and dry cobblestone swapped back, docs/MODEL.md §3):"
    );
    println!("  {:<16} {:>6} {:>7} {:>6} {:>9} {:>8} {:>6}  source", "name", "c1", "c2", "c3", "lambda*", "lambda_p", "mu_p");
    for s in SURFACES {
        let c = s.coefficients;
        println!(
            "  {:<16} {:>6.2} {:>7.2} {:>6.2} {:>9.2} {:>8.4} {:>6.3}  {}",
            s.name,
            c.c1,
            c.c2,
            c.c3,
            s.printed_target_slip,
            c.peak_slip(),
            c.peak_mu(),
            s.source
        );
    }
    println!("\nISO 8608 classes (road.profile.class), G_d(n0) [1e-6 m^3] at n0 = 0.1 cycles/m:");
    println!("  {:<6} {:>14} {:>12}", "class", "geometric_mean", "upper_limit");
    for c in IsoClass::ALL {
        println!(
            "  {:<6} {:>14.0} {:>12.0}",
            format!("{c:?}"),
            c.level(IsoLevel::GeometricMean) * 1e6,
            c.level(IsoLevel::UpperLimit) * 1e6
        );
    }
    println!("\nStructures (suspension.structure), paper Table 2:");
    let d = Scenario::default();
    for st in [Structure::Traditional, Structure::Dvas] {
        let s = Suspension::new(st, d.quarter_car, d.suspension.traditional, d.suspension.dvas);
        let f: Vec<String> = s.natural_frequencies().iter().map(|f| format!("{f:.2}")).collect();
        println!(
            "  {:<12} mass {:.0} kg, undamped natural frequencies [Hz]: {}",
            format!("{st:?}").to_lowercase(),
            s.total_mass(),
            f.join(", ")
        );
    }
    println!("\nScenario presets (iwmsim run --preset NAME; files in scenarios/):");
    for p in PRESETS {
        let desc = scenario_file::parse(p.text, p.name, &[]).map(|s| s.description).unwrap_or_default();
        println!("  {:<28} {}", p.name, desc);
    }
}

/// `iwmsim params` arguments.
#[derive(clap::Args)]
pub(crate) struct ParamsArgs {
    /// Only the parameters whose path contains this text (case-insensitive), e.g. `dvas` or
    /// `motor.control`.
    pattern: Option<String>,
    /// Each parameter in full: symbol, unit, default, allowed values, meaning, kind and source.
    #[arg(long)]
    long: bool,
}

/// `iwmsim params`: a compact table (path, unit, default, allowed), or with `--long` each
/// parameter in full.
pub(crate) fn params(args: ParamsArgs) -> Result<()> {
    let ParamsArgs { pattern, long } = args;
    let needle = pattern.as_deref().map(str::to_lowercase);
    let rows: Vec<_> = iwmsim::params_with_defaults()?
        .into_iter()
        .filter(|(p, _)| needle.as_deref().is_none_or(|n| p.path.to_lowercase().contains(n)))
        .collect();
    if rows.is_empty() {
        anyhow::bail!("no parameter path contains `{}`: `iwmsim params` lists them all", pattern.unwrap_or_default());
    }
    if long {
        for (p, default) in &rows {
            println!("{}", p.path);
            println!("  symbol   {}", p.symbol);
            println!("  unit     {}", if p.unit.is_empty() { "-" } else { p.unit });
            println!("  default  {default}");
            println!("  allowed  {}", p.allowed.describe(p.unit));
            println!("  meaning  {}", p.description);
            if p.variant.is_some() {
                println!("  kind     applies when the section's kind = {}", p.kinds_text());
            }
            println!("  source   {}", p.source);
        }
        return Ok(());
    }
    // A long default (a table of angles) or rule is cut in the compact table; --long has it whole.
    let cut =
        |d: &str, n: usize| if d.chars().count() > n { format!("{}…", d.chars().take(n - 1).collect::<String>()) } else { d.to_string() };
    let short = |d: &str| cut(d, 24);
    let wp = rows.iter().map(|(p, _)| p.path.len()).max().unwrap_or(0).max(4);
    let wu = rows.iter().map(|(p, _)| p.unit.chars().count()).max().unwrap_or(0).max(4);
    let wd = rows.iter().map(|(_, d)| short(d).chars().count()).max().unwrap_or(0).max(7);
    println!("{:<wp$}  {:<wu$}  {:<wd$}  allowed", "path", "unit", "default");
    for (p, default) in &rows {
        println!("{:<wp$}  {:<wu$}  {:<wd$}  {}", p.path, p.unit, short(default), cut(&p.allowed.describe(p.unit), 72));
    }
    Ok(())
}

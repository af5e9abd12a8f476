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

/// `iwmsim params`.
pub(crate) fn params() -> Result<()> {
    println!("{:<40} {:<10} {:<9} {:<22} {:<48} {:<40} source", "path", "symbol", "unit", "default", "meaning", "allowed");
    for (p, default) in iwmsim::params_with_defaults()? {
        let allowed = p.allowed.describe(p.unit);
        let meaning = match p.variant {
            Some(kind) => format!("{} (kind = {kind})", p.description),
            None => p.description.to_string(),
        };
        println!("{:<40} {:<10} {:<9} {:<22} {:<48} {:<40} {}", p.path, p.symbol, p.unit, default, meaning, allowed, p.source);
    }
    Ok(())
}

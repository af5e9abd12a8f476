//! The study's tables from its ensemble: the braking distance and duration (Figs. 8–9, with
//! the eccentricity effect against the paper's) and the vertical responses (Tables 3–5).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use super::{Config, Ecc, Ensemble, Item, Settings, metric, paper_table3, stat_caption, stat_header};
use crate::error::Result;
use crate::plot::{Chart, Legend, Series, render};
use crate::write::write_atomic;

/// Figs. 8–9 and the braking tables from `ens`: the CSV and Markdown into `tab`, the figures into
/// `fig`, each file added to `files` and each heading, figure and table to `items`.
pub(super) fn braking(
    ens: &Ensemble,
    settings: &Settings,
    (fig, tab): (&Path, &Path),
    files: &mut Vec<PathBuf>,
    items: &mut Vec<Item>,
) -> Result<()> {
    // ---- Figs. 8–9 and the braking table
    items.push(Item::Heading("Figs. 8–9 — braking distance and duration (ISO-A)".into()));
    let mut md = String::from(
        "| surface | eccentricity | v0 [km/h] | S_bra [m] | ΔS vs ε_x = 0 | t_bra [s] | Δt vs ε_x = 0 | mean F_ul [N] |\n|---|---|---|---|---|---|---|---|\n",
    );
    let mut csv = String::from(
        "surface,eccentricity,v0 [km/h],S_bra mean [m],S_bra std [m],S_bra seed1 [m],t_bra mean [s],t_bra std [s],t_bra seed1 [s],dS [-],dt [-],F_ul mean [N]\n",
    );
    let mut incr = Vec::new();
    for surface in ["dry_asphalt", "dry_cobblestone"] {
        for ecc in Ecc::ALL {
            let c = Config { dvas: false, class: "A", surface, ecc };
            let z = Config { ecc: Ecc::Zero, ..c };
            let (mut ds_sum, mut dt_sum) = (0.0, 0.0);
            for &v in &settings.speeds {
                let (s, t, f) = (
                    ens.stat(&c, v, metric::BRAKING_DISTANCE),
                    ens.stat(&c, v, metric::BRAKING_DURATION),
                    ens.stat(&c, v, metric::UEMF_LONGITUDINAL_MEAN),
                );
                let (s0, t0) = (ens.stat(&z, v, metric::BRAKING_DISTANCE), ens.stat(&z, v, metric::BRAKING_DURATION));
                let (ds, dt) = (s.mean / s0.mean - 1.0, t.mean / t0.mean - 1.0);
                ds_sum += ds;
                dt_sum += dt;
                let _ = writeln!(
                    md,
                    "| {} | {} | {v} | {} | {:+.1} % | {} | {:+.1} % | {:.0} |",
                    surface.replace('_', " "),
                    ecc.label(),
                    s.md(1.0, 3),
                    100.0 * ds,
                    t.md(1.0, 3),
                    100.0 * dt,
                    f.mean
                );
                let _ = writeln!(
                    csv,
                    "{surface},{},{v},{},{},{},{},{},{},{ds},{dt},{}",
                    ecc.label(),
                    s.mean,
                    s.std,
                    s.first,
                    t.mean,
                    t.std,
                    t.first,
                    f.mean
                );
            }
            let n = settings.speeds.len() as f64;
            incr.push((surface, ecc, ds_sum / n, dt_sum / n));
        }
    }
    write_atomic(&tab.join("fig8_9_braking.csv"), csv.as_bytes())?;
    write_atomic(&tab.join("fig8_9_braking.md"), md.as_bytes())?;
    files.push(tab.join("fig8_9_braking.csv"));
    files.push(tab.join("fig8_9_braking.md"));
    for (stem, metric, title, ylabel) in [
        (
            "fig8_braking_distance",
            metric::BRAKING_DISTANCE,
            "Fig. 8  Braking distance, ISO-A (mean over seeds)",
            "braking distance S_bra [m]",
        ),
        (
            "fig9_braking_duration",
            metric::BRAKING_DURATION,
            "Fig. 9  Braking duration, ISO-A (mean over seeds)",
            "braking duration t_bra [s]",
        ),
    ] {
        let mut series = Vec::new();
        for surface in ["dry_asphalt", "dry_cobblestone"] {
            for ecc in Ecc::ALL {
                let c = Config { dvas: false, class: "A", surface, ecc };
                let stats: Vec<_> = settings.speeds.iter().map(|&v| (v, ens.stat(&c, v, metric))).collect();
                let pts = stats.iter().map(|(v, st)| (*v, st.mean)).collect();
                let errors = stats.iter().map(|(_, st)| st.std).collect();
                series.push(Series::new(format!("{}, {}", surface.replace("dry_", ""), ecc.symbol()), pts).with_errors(errors));
            }
        }
        let chart = Chart::new(title, "initial speed v₀ [km/h]", ylabel, series).legend(Legend::UpperLeft).markers(true);
        files.extend(render(&chart, &fig.join(stem))?.iter().map(|f| fig.join(f)));
        items.push(Item::Figure {
            file: format!("figures/{stem}.png"),
            caption: format!(
                "{}: dry asphalt and dry cobblestone, ε_x ∈ {{0, ε_x(D), 0.4}}, traditional structure, mean over {} road seeds.",
                &title[..6],
                settings.seeds
            ),
        });
    }
    let mut summary =
        String::from("| surface | eccentricity | mean ΔS_bra (ours) | paper | mean Δt_bra (ours) | paper |\n|---|---|---|---|---|---|\n");
    for (surface, ecc, ds, dt) in &incr {
        if *ecc == Ecc::Zero {
            continue;
        }
        let (ps, pt) = match (*surface, ecc) {
            ("dry_asphalt", Ecc::Static) => ("+24 %", "+26 %"),
            ("dry_cobblestone", Ecc::Static) => ("+18 %", "+23 %"),
            _ => ("≈ 0", "≈ 0"),
        };
        let _ = writeln!(
            summary,
            "| {} | {} | {:+.1} % | {ps} | {:+.1} % | {pt} |",
            surface.replace('_', " "),
            ecc.label(),
            100.0 * ds,
            100.0 * dt
        );
    }
    write_atomic(&tab.join("eccentricity_effect.md"), summary.as_bytes())?;
    files.push(tab.join("eccentricity_effect.md"));
    items.push(Item::Text(format!(
        "Effect of eccentricity on the stop, averaged over {} km/h (k_u = 0.643 was calibrated on the dry-asphalt ΔS_bra; every other cell is a prediction):",
        settings.speeds.iter().map(|v| format!("{v}")).collect::<Vec<_>>().join(", ")
    )));
    items.push(Item::Table { markdown: summary });
    items.push(Item::Text(format!("Per speed. {}", stat_caption(settings.seeds))));
    items.push(Item::Table { markdown: md });
    Ok(())
}

/// Tables 3–5 (sprung-mass acceleration, rattle space and tire deflection, with the braking
/// distance and duration for the DVAS) from `ens`, into `tab`, each file added to `files` and
/// each table to `items`.
pub(super) fn ride(ens: &Ensemble, settings: &Settings, tab: &Path, files: &mut Vec<PathBuf>, items: &mut Vec<Item>) -> Result<()> {
    // ---- Tables 3, 4, 5
    items.push(Item::Heading("Tables 3–5 — vertical responses".into()));
    let ride = |title: &str,
                parts: &[(&str, Config, Option<usize>)],
                with_braking: bool,
                stem: &str,
                files: &mut Vec<PathBuf>,
                items: &mut Vec<Item>|
     -> Result<()> {
        let mut md = String::new();
        let mut csv = stat_header(
            "part,configuration,v0 [km/h],n_seeds",
            [("S_bra", "m"), ("t_bra", "s"), ("SMA", "m/s^2"), ("RS", "mm"), ("TD", "mm")],
        );
        csv.push_str(",SMA paper [m/s^2],RS paper [mm],TD paper [mm]\n");
        for (part, config, paper) in parts {
            let _ = writeln!(md, "\n**({part}) {}**\n", config.describe());
            if with_braking {
                md.push_str("| v0 [km/h] | S_bra [m] | t_bra [s] | SMA [m/s²] | RS [mm] | TD [mm] |\n|---|---|---|---|---|---|\n");
            } else {
                md.push_str("| v0 [km/h] | SMA [m/s²] | RS [mm] | TD [mm] | paper SMA / RS / TD |\n|---|---|---|---|---|\n");
            }
            for &v in &settings.speeds {
                let st = |m: metric::Of| ens.stat(config, v, m);
                let (s, t, a, r, d) = (
                    st(metric::BRAKING_DISTANCE),
                    st(metric::BRAKING_DURATION),
                    st(metric::SMA_RMS),
                    st(metric::RS_RMS),
                    st(metric::TD_RMS),
                );
                let p = paper.and_then(|k| paper_table3(k, v));
                if with_braking {
                    let _ = writeln!(
                        md,
                        "| {v} | {} | {} | {} | {} | {} |",
                        s.md(1.0, 3),
                        t.md(1.0, 3),
                        a.md(1.0, 3),
                        r.md(1e3, 2),
                        d.md(1e3, 2)
                    );
                } else {
                    let ptxt = p.map_or("–".to_string(), |p| format!("{} / {} / {}", p[0], p[1], p[2]));
                    let _ = writeln!(md, "| {v} | {} | {} | {} | {ptxt} |", a.md(1.0, 3), r.md(1e3, 2), d.md(1e3, 2));
                }
                let _ = write!(csv, "{part},{},{v},{}", config.describe().replace(',', ";"), a.n);
                for (x, scale) in [(s, 1.0), (t, 1.0), (a, 1.0), (r, 1e3), (d, 1e3)] {
                    let _ = write!(csv, ",{},{},{}", x.mean * scale, x.std * scale, x.first * scale);
                }
                match p {
                    Some(p) => {
                        let _ = writeln!(csv, ",{},{},{}", p[0], p[1], p[2]);
                    }
                    None => csv.push_str(",,,\n"),
                }
            }
        }
        write_atomic(&tab.join(format!("{stem}.csv")), csv.as_bytes())?;
        write_atomic(&tab.join(format!("{stem}.md")), md.as_bytes())?;
        files.push(tab.join(format!("{stem}.csv")));
        files.push(tab.join(format!("{stem}.md")));
        items.push(Item::Text(format!("{title} {}", stat_caption(settings.seeds))));
        items.push(Item::Table { markdown: md });
        Ok(())
    };
    let t = |surface, class, ecc| Config { dvas: false, class, surface, ecc };
    ride(
        "**Table 3** — traditional structure, dry asphalt, RMS over the braking window.",
        &[
            ("a", t("dry_asphalt", "A", Ecc::Zero), Some(0)),
            ("b", t("dry_asphalt", "A", Ecc::Dynamic), Some(1)),
            ("c", t("dry_asphalt", "A", Ecc::Static), Some(2)),
            ("d", t("dry_asphalt", "C", Ecc::Zero), Some(3)),
        ],
        false,
        "table3_traditional_dry_asphalt",
        &mut *files,
        &mut *items,
    )?;
    ride(
        "**Table 4** — traditional structure, dry cobblestone (the paper's numbers were lost in its text extraction).",
        &[
            ("a", t("dry_cobblestone", "A", Ecc::Zero), None),
            ("b", t("dry_cobblestone", "A", Ecc::Dynamic), None),
            ("c", t("dry_cobblestone", "A", Ecc::Static), None),
        ],
        false,
        "table4_traditional_dry_cobblestone",
        &mut *files,
        &mut *items,
    )?;
    let d = |ecc| Config { dvas: true, class: "C", surface: "dry_asphalt", ecc };
    ride(
        "**Table 5** — DVAS, ISO-C, dry asphalt, with the braking distance and duration (compare part a with Table 3d; the paper's numbers were lost).",
        &[
            ("a", d(Ecc::Zero), None),
            ("b", d(Ecc::Dynamic), None),
            ("c", d(Ecc::Static), None),
            ("3d", t("dry_asphalt", "C", Ecc::Zero), None),
        ],
        true,
        "table5_dvas_iso_c",
        &mut *files,
        &mut *items,
    )?;
    Ok(())
}

//! The analyses of one scenario: `accuracy`, `srm-map`, `stability`, `modes` and `frf`.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::Result;
use iwmsim::core::road::IsoClass;
use iwmsim::{accuracy, srm_map, stability, torque_map};

use iwmsim::number::quantity;

use crate::{ScenarioArgs, overrides, parse_class};

/// A ratio as a share in per cent, unsigned (0.184 → 18.4 %).
fn percent_of(r: f64) -> String {
    iwmsim::number::percent(r).trim_start_matches('+').to_string()
}

#[derive(clap::Args)]
pub(crate) struct AccuracyArgs {
    #[command(flatten)]
    scenario: ScenarioArgs,
    /// Run the study's cases instead of one scenario.
    #[arg(long, conflicts_with_all = ["scenario", "preset"])]
    study: bool,
    /// Print the comparison as JSON.
    #[arg(long)]
    json: bool,
}

#[derive(clap::Args)]
pub(crate) struct SrmMapArgs {
    /// The scenario whose `[motor]` section is mapped (e.g. --preset srm-6-4).
    #[command(flatten)]
    scenario: ScenarioArgs,
    /// Output folder (default: out/srm-map for the default scenario and settings, else
    /// out/srm-map-<hash>).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Replace the output of other inputs in the folder (a re-run with the same inputs replaces
    /// its own without it; another command's folder is refused).
    #[arg(long)]
    force: bool,
    /// Vehicle speed of the Fig. 5 map [km/h]; the paper's trends show at low speed.
    #[arg(long, default_value_t = srm_map::DEFAULT_SPEED_KMH)]
    speed_kmh: f64,
    /// Step of the Fig. 5 runs [s], by the scenario's integrator (the multirate current update by
    /// default, RK4 with --set simulation.integrator=reference).
    #[arg(long, default_value_t = srm_map::DEFAULT_DT)]
    dt: f64,
    /// Also write the torque-map machine's tables of this SRM (motor.kind = "map"): T_b(omega)
    /// under the braking chopper and T(omega, command) under the drive map, each cell by the
    /// Fig. 5 engine, as a TOML file for motor.map.file (default: <out>/map.toml).
    #[arg(long, value_name = "FILE", num_args = 0..=1)]
    export_map: Option<Option<PathBuf>>,
    /// Print nothing on success.
    #[arg(long, short)]
    quiet: bool,
}

#[derive(clap::Args)]
pub(crate) struct StabilityArgs {
    /// The scenario whose structure and motor are analysed (default: the embedded one).
    #[command(flatten)]
    scenario: ScenarioArgs,
    /// Lowest speed [km/h].
    #[arg(long, default_value_t = stability::DEFAULT_RANGE.0)]
    from_kmh: f64,
    /// Highest speed [km/h].
    #[arg(long, default_value_t = stability::DEFAULT_RANGE.1)]
    to_kmh: f64,
    /// Speed step [km/h]: resonance bands can be 1–2 km/h wide.
    #[arg(long, default_value_t = stability::DEFAULT_RANGE.2)]
    step_kmh: f64,
    /// The chopping analysed: `braking` (motor.control), `drive` (the drive's at a steady cruise
    /// at each speed), or `auto`, the scenario's own (drive for a driven cruise).
    #[arg(long, default_value = "auto")]
    mode: String,
    /// Output folder (default: out/stability for the default scenario and settings, else
    /// out/stability-<hash>).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Replace the output of other inputs in the folder (a re-run with the same inputs replaces
    /// its own without it; another command's folder is refused).
    #[arg(long)]
    force: bool,
    /// Print nothing on success.
    #[arg(long, short)]
    quiet: bool,
}

#[derive(clap::Args)]
pub(crate) struct ModesArgs {
    #[command(flatten)]
    scenario: ScenarioArgs,
    /// Also the modes with the UEMF stiffness linearised at this speed [km/h].
    #[arg(long)]
    speed_kmh: Option<f64>,
    /// Output folder of modes.csv and modes.json (default: out/modes for the default scenario
    /// and settings, else out/modes-<hash>).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Replace the output of other inputs in the folder (a re-run with the same inputs replaces
    /// its own without it; another command's folder is refused).
    #[arg(long)]
    force: bool,
    /// Print the modes as JSON instead of a table.
    #[arg(long)]
    json: bool,
}

#[derive(clap::Args)]
pub(crate) struct FrfArgs {
    #[command(flatten)]
    scenario: ScenarioArgs,
    /// Speed [km/h] (default: the scenario's).
    #[arg(long)]
    speed_kmh: Option<f64>,
    /// ISO 8608 class A-H of the ride RMS (default: the scenario road's, or A).
    #[arg(long, value_parser = parse_class, alias = "class")]
    iso_class: Option<IsoClass>,
    /// Include the linearised UEMF stiffness of the chopping steady state at that speed.
    #[arg(long)]
    uemf: bool,
    /// Lowest frequency [Hz].
    #[arg(long, default_value_t = iwmsim::linear::FRF_DEFAULT_RANGE.0)]
    from_hz: f64,
    /// Highest frequency [Hz].
    #[arg(long, default_value_t = iwmsim::linear::FRF_DEFAULT_RANGE.1)]
    to_hz: f64,
    /// Number of log-spaced frequencies.
    #[arg(long, default_value_t = iwmsim::linear::FRF_DEFAULT_RANGE.2)]
    points: usize,
    /// Output folder of frf.csv, frf.json and the frf-road and frf-force plots (default:
    /// out/frf for the default scenario and settings, else out/frf-<hash>).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Replace the output of other inputs in the folder (a re-run with the same inputs replaces
    /// its own without it; another command's folder is refused).
    #[arg(long)]
    force: bool,
    /// Print the RMS and peaks as JSON instead of a table.
    #[arg(long)]
    json: bool,
}

/// `iwmsim accuracy`.
pub(crate) fn accuracy(args: AccuracyArgs) -> Result<()> {
    let AccuracyArgs { scenario, study, json } = args;
    let judged: Vec<(String, accuracy::Judged)> = if study {
        accuracy::study(&overrides(&scenario.sets)?)?.into_iter().map(|(c, cmp)| (c.name.to_string(), c.judge(cmp))).collect()
    } else {
        let cmp = accuracy::compare(&scenario.resolve()?)?;
        vec![(cmp.scenario.clone(), accuracy::Judged::new(cmp, None))]
    };
    if json {
        let all: Vec<&accuracy::Judged> = judged.iter().map(|(_, j)| j).collect();
        println!("{}", serde_json::to_string_pretty(&all).map_err(|e| anyhow::anyhow!("{e}"))?);
    } else {
        for (name, j) in &judged {
            let cmp = &j.comparison;
            let label = match j.verdict {
                accuracy::Verdict::Pass => "pass".to_string(),
                accuracy::Verdict::KnownException => format!(
                    "pass with the documented exception ({} beyond the tolerance, within twice the reference's own change at ±1e-4 A; docs/MODEL.md §8)",
                    j.known_exception.unwrap_or_default()
                ),
                accuracy::Verdict::Fail => "FAIL".to_string(),
            };
            println!("{name}: {label} (reference {:.3} s, multirate {:.3} s)", cmp.reference_wall_s, cmp.multirate_wall_s);
            println!(
                "  {:<26} {:>15} {:>15} {:>10} {:>10} {:>10} {:>10}",
                "metric", "reference", "multirate", "|diff|", "floor", "tolerance", "wide floor"
            );
            for m in &cmp.metrics {
                let mark = if m.pass {
                    ""
                } else if j.is_excepted(m) {
                    "  <- beyond the tolerance: the documented exception"
                } else {
                    "  <- beyond the tolerance"
                };
                println!(
                    "  {:<26} {:>15.9e} {:>15.9e} {:>10.2e} {:>10.2e} {:>10.2e} {:>10.2e}{mark}",
                    m.metric, m.reference, m.multirate, m.difference, m.floor, m.tolerance, m.wide_floor,
                );
            }
        }
    }
    if judged.iter().all(|(_, j)| j.verdict != accuracy::Verdict::Fail) {
        Ok(())
    } else {
        Err(anyhow::anyhow!(
            "the multirate integrator is beyond the tolerance on some metric (above); run with simulation.integrator = \"reference\""
        ))
    }
}

/// `iwmsim srm-map`.
pub(crate) fn srm_map(args: SrmMapArgs) -> Result<()> {
    let SrmMapArgs { scenario, out, force, speed_kmh, dt, export_map, quiet } = args;
    let resolved = scenario.resolve()?;
    let out = match out {
        Some(out) => out,
        None => srm_map::default_out(&resolved, speed_kmh, dt)?,
    };
    let started = Instant::now();
    // The map first: an SRM it cannot be computed from is refused before Fig. 5 runs.
    let map = match &export_map {
        Some(path) => Some((path.clone().unwrap_or_else(|| out.join("map.toml")), torque_map::export(&resolved, dt)?)),
        None => None,
    };
    let r = srm_map::run(&resolved, speed_kmh, dt, &out, force)?;
    if let Some((path, map)) = &map {
        torque_map::write(map, path)?;
    }
    if !quiet {
        println!(
            "srm-map         Fig. 3 and Fig. 5 at {speed_kmh} km/h ({} cells) in {:.2} s -> {}",
            r.cells.len(),
            started.elapsed().as_secs_f64(),
            out.display()
        );
        for (label, c) in [("strongest", r.strongest), ("smoothest", r.smoothest)] {
            println!(
                "{label:<15} theta_on {} deg, theta_off {} deg: T_b-mean {:.2} N*m, T_b-std {:.2} N*m",
                c.theta_on_deg, c.theta_off_deg, c.stats.mean, c.stats.std
            );
        }
        println!("files           {}", r.files.join(", "));
        if let Some((path, map)) = &map {
            println!(
                "torque map      {} speeds x {} commands, tau {:.2} ms -> {} (use: --set motor.kind=map --set motor.map.file=<path>)",
                map.speeds_rad_s.len(),
                map.demands_n_m.len(),
                map.time_constant * 1e3,
                path.display()
            );
        }
    }
    Ok(())
}

/// `iwmsim stability`.
pub(crate) fn stability(args: StabilityArgs) -> Result<()> {
    let StabilityArgs { scenario, from_kmh, to_kmh, step_kmh, mode, out, force, quiet } = args;
    let mode = stability::Mode::parse(&mode)?;
    let resolved = scenario.resolve()?;
    let range = (from_kmh, to_kmh, step_kmh);
    let out = match out {
        Some(out) => out,
        None => stability::default_out(&resolved, range, mode)?,
    };
    let (scan, csv) = stability::run(&resolved, range, mode, &out, force)?;
    let structure = resolved.suspension.structure.as_str();
    if !quiet {
        println!(
            "stability       {structure}, {from_kmh}-{to_kmh} km/h every {step_kmh} km/h ({} speeds): largest growth rate {:+.2} 1/s -> {}",
            scan.speeds_kmh.len(),
            scan.worst(),
            csv.display()
        );
        if scan.bands.is_empty() {
            println!("unstable bands  none: every small stator-rotor offset decays");
        }
        for (a, b, g) in &scan.bands {
            println!("unstable band   {a}-{b} km/h, growth up to {g:+.2} 1/s (e-folding in {:.3} s)", 1.0 / g);
        }
    }
    Ok(())
}

/// `iwmsim modes`.
pub(crate) fn modes(args: ModesArgs) -> Result<()> {
    let ModesArgs { scenario, speed_kmh, out, force, json } = args;
    let resolved = scenario.resolve()?;
    let out = match out {
        Some(out) => out,
        None => iwmsim::linear::modes_default_out(&resolved, speed_kmh)?,
    };
    let report = iwmsim::linear::modes_report(&resolved, speed_kmh)?;
    let files = report.write(&out, force)?;
    if json {
        println!("{}", serde_json::to_string_pretty(&report.to_json())?);
        return Ok(());
    }
    let mut cases = vec![("without the UEMF", &report.modes)];
    if let (Some(with), Some((k_e, k_b))) = (&report.modes_with_uemf, report.uemf_stiffness) {
        println!(
            "UEMF stiffness  k_e {} at {} km/h ({} of the bearing's {})",
            quantity(k_e, "N/m"),
            speed_kmh.unwrap_or(0.0),
            percent_of(k_e / k_b),
            quantity(k_b, "N/m")
        );
        cases.push(("with the UEMF", with));
    }
    if let (Some(with), false) = (&report.modes_with_uemf, report.corners.is_empty()) {
        for c in &report.corners {
            println!(
                "UEMF stiffness  {:<12} k_e {} at {} km/h ({} of its bearing's {})",
                c.name,
                quantity(c.uemf_stiffness, "N/m"),
                speed_kmh.unwrap_or(0.0),
                percent_of(c.uemf_stiffness / c.bearing_stiffness),
                quantity(c.bearing_stiffness, "N/m")
            );
        }
        cases.push(("with the UEMF", with));
    }
    let vehicle = !report.corners.is_empty();
    for (case, modes) in cases {
        println!("{} modes, {case}:", report.structure);
        let what = if vehicle { format!("{:<34}  largest components", "mode") } else { "shape".into() };
        println!("  {:>4} {:>12} {:>12} {:>9}  {what}", "mode", "f_n [Hz]", "f_d [Hz]", "zeta [-]");
        for (k, m) in modes.iter().enumerate() {
            let shape: Vec<String> = if vehicle {
                // A vehicle has a dozen coordinates: its label and the three that move most.
                let mut big: Vec<&(&str, f64)> = m.shape.iter().collect();
                big.sort_by(|a, b| b.1.abs().total_cmp(&a.1.abs()));
                let top: Vec<String> = big.iter().take(3).map(|(d, v)| format!("{d} {v:+.3}")).collect();
                vec![format!("{:<34}  {}", m.label, top.join(", "))]
            } else {
                m.shape.iter().map(|(d, v)| format!("{d} {v:+.3}")).collect()
            };
            println!(
                "  {:>4} {:>12.4} {:>12.4} {:>9.4}  {}",
                k + 1,
                m.frequency_hz,
                m.damped_frequency_hz,
                m.damping_ratio,
                shape.join(", ")
            );
        }
    }
    println!("files           {}", files.iter().map(|f| f.display().to_string()).collect::<Vec<_>>().join(", "));
    Ok(())
}

/// `iwmsim frf`.
pub(crate) fn frf(args: FrfArgs) -> Result<()> {
    let FrfArgs { scenario, speed_kmh, iso_class, uemf, from_hz, to_hz, points, out, force, json } = args;
    let resolved = scenario.resolve()?;
    let range = (from_hz, to_hz, points);
    let out = match out {
        Some(out) => out,
        None => iwmsim::linear::frf_default_out(&resolved, speed_kmh, iso_class, uemf, range)?,
    };
    if !resolved.vehicle.is_quarter() {
        return vehicle_frf(&resolved, speed_kmh, iso_class, uemf, range, &out, force, json);
    }
    let report = iwmsim::linear::frf_report(&resolved, speed_kmh, iso_class, uemf, range)?;
    let files = report.write(&out, force)?;
    if json {
        println!("{}", serde_json::to_string_pretty(&report.to_json())?);
        return Ok(());
    }
    let r = &report.rms;
    println!(
        "frf             {}, {} km/h, ISO {:?} (G_d(n0) {}, {}-{} cycles/m){}",
        report.structure,
        report.speed_kmh,
        report.band.class,
        quantity(report.band.g_n0, "m³"),
        report.band.n_min,
        report.band.n_max,
        if uemf { format!(", UEMF stiffness {}", quantity(report.uemf_stiffness, "N/m")) } else { String::new() }
    );
    println!(
        "ride RMS        SMA {:.4} m/s², RS {:.3} mm, TD {:.3} mm, eps_y {:.4} mm (analytic)",
        r.sma_m_s2,
        1e3 * r.rs_m,
        1e3 * r.td_m,
        1e3 * r.eps_y_m
    );
    for (name, gain, f) in &report.peaks {
        println!("peak            {name:<14} {} at {}", quantity(*gain, iwmsim::linear::peak_unit(name)), quantity(*f, "Hz"));
    }
    println!("files           {}", files.iter().map(|f| f.display().to_string()).collect::<Vec<_>>().join(", "));
    Ok(())
}

/// `iwmsim frf` on a half car or a full vehicle.
#[allow(clippy::too_many_arguments)]
fn vehicle_frf(
    resolved: &iwmsim::ResolvedScenario,
    speed_kmh: Option<f64>,
    iso_class: Option<iwmsim::core::road::IsoClass>,
    uemf: bool,
    range: (f64, f64, usize),
    out: &std::path::Path,
    force: bool,
    json: bool,
) -> Result<()> {
    let report = iwmsim::linear::vehicle_frf_report(resolved, speed_kmh, iso_class, uemf, range)?;
    let files = report.write(out, force)?;
    if json {
        println!("{}", serde_json::to_string_pretty(&report.to_json())?);
        return Ok(());
    }
    println!(
        "frf             {}, {} km/h, ISO {:?} (G_d(n0) {}, {}-{} cycles/m), {} tracks",
        report.kind,
        report.speed_kmh,
        report.band.class,
        quantity(report.band.g_n0, "m³"),
        report.band.n_min,
        report.band.n_max,
        if report.same_track { "the same road under both" } else { "independent left and right" }
    );
    if uemf {
        for c in &report.corners {
            println!("UEMF stiffness  {:<12} {}", c.name, quantity(c.uemf_stiffness, "N/m"));
        }
    }
    let body: Vec<String> = report
        .outputs
        .iter()
        .zip(&report.rms)
        .filter(|((n, _), _)| n.ends_with("_accel"))
        .map(|((n, u), x)| format!("{n} {x:.4} {u}"))
        .collect();
    println!("ride RMS        {} (analytic)", body.join(", "));
    let suffixes = iwmsim::core::corner_suffixes(report.corners.len());
    for (c, suffix) in report.corners.iter().zip(suffixes) {
        let get = |name: &str| report.outputs.iter().position(|(n, _)| *n == format!("{name}{suffix}")).map_or(f64::NAN, |k| report.rms[k]);
        println!("  {:<13} RS {:.3} mm, TD {:.3} mm, eps_y {:.4} mm", c.name, 1e3 * get("rs"), 1e3 * get("td"), 1e3 * get("eps_y"));
    }
    for (name, gain, unit, f) in &report.peaks {
        println!("peak            {name:<22} {} at {}", quantity(*gain, unit), quantity(*f, "Hz"));
    }
    println!("files           {}", files.iter().map(|f| f.display().to_string()).collect::<Vec<_>>().join(", "));
    Ok(())
}

#[derive(clap::Args)]
pub(crate) struct TireArgs {
    /// The tyre's property file (.tir, MF 5.2, 6.1 or 6.2).
    file: PathBuf,
    /// Output folder of report.json and the curves' CSV and plots (default: out/tire-<file
    /// name>).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Replace the output of another tyre file in the folder (a re-run with the same file
    /// replaces its own without it; another command's folder is refused).
    #[arg(long)]
    force: bool,
    /// Print the report as JSON instead of a table.
    #[arg(long)]
    json: bool,
}

pub(crate) fn tire(args: TireArgs) -> Result<()> {
    let TireArgs { file, out, force, json } = args;
    let report = iwmsim::tire_report::tire_report(&file)?;
    let out = out.unwrap_or_else(|| report.default_out());
    report.write(&out, force)?;
    if json {
        println!("{}", serde_json::to_string_pretty(&report.to_json())?);
        return Ok(());
    }
    let t = &report.file.tire;
    println!(
        "tyre            {} ({}), FNOMIN {}, R0 {}",
        report.file.file,
        t.version.as_str(),
        quantity(t.c.FNOMIN, "N"),
        quantity(t.c.UNLOADED_RADIUS, "m")
    );
    let keys = iwmsim::core::tire::mf::MF_KEYS.len();
    println!("defaults        {} of {keys} keys at their documented defaults (listed in report.json)", report.file.defaulted.len());
    if report.file.warnings.is_empty() {
        println!("warnings        none");
    }
    for w in &report.file.warnings {
        println!("warning         {w}");
    }
    println!(
        "  {:>9} {:>12} {:>9} {:>12} {:>9} {:>8} {:>11}",
        "F_z [N]", "mu_x brake", "kappa", "mu_x drive", "kappa", "mu_y", "alpha [deg]"
    );
    for p in &report.peaks {
        println!(
            "  {:>9.0} {:>12.4} {:>9.4} {:>12.4} {:>9.4} {:>8.4} {:>11.2}",
            p.f_z,
            p.braking.mu,
            p.braking.slip,
            p.driving.mu,
            p.driving.slip,
            p.lateral.mu,
            p.lateral.slip.to_degrees()
        );
    }
    let length = |x: Option<f64>| x.map_or("-".to_string(), |x| format!("{x:.3}"));
    if report.peaks.iter().any(|p| p.sigma_kappa.is_some() || p.sigma_alpha.is_some()) {
        let at = |f: fn(&iwmsim::tire_report::LoadPeaks) -> Option<f64>| {
            report.peaks.iter().map(|p| length(f(p))).collect::<Vec<_>>().join(", ")
        };
        println!("relaxation      sigma_kappa [m] {} and sigma_alpha [m] {} at these loads", at(|p| p.sigma_kappa), at(|p| p.sigma_alpha));
    } else {
        println!("relaxation      the file gives no relaxation length (tire.relaxation.kind = \"length\" sets one)");
    }
    println!("written         {}", out.display());
    Ok(())
}

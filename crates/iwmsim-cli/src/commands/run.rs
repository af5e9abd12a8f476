//! `iwmsim run`, `check` and `fmu`: a scenario run into its folder, a scenario checked, a
//! scenario written as an FMU.

use std::path::{Path, PathBuf};

use anyhow::Result;
use iwmsim::table::Format;
use iwmsim::{ResolvedScenario, Source, run};

use crate::{ScenarioArgs, parse_format, resolve, source_of};

#[derive(clap::Args)]
pub(crate) struct RunArgs {
    /// Scenario file (TOML).
    scenario: Option<PathBuf>,
    /// Run an embedded preset instead of a file (see `iwmsim presets`).
    #[arg(long, conflicts_with = "scenario")]
    preset: Option<String>,
    /// Override a field: --set manoeuvre.speed_kmh=60 (repeatable).
    #[arg(long = "set", value_name = "PATH=VALUE")]
    sets: Vec<String>,
    /// Output folder (default: out/<scenario name>, or out/<name>-<hash> with --set).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Do not write the time series, only summary.json.
    #[arg(long)]
    no_timeseries: bool,
    /// Leave the lead-in's rows (negative times) out of the time series.
    #[arg(long)]
    no_lead_in: bool,
    /// Table format: csv, parquet or mat (the time series: timeseries.csv, .parquet or .mat).
    #[arg(long, default_value = "csv", value_parser = parse_format)]
    format: Format,
    /// Replace the results of a run from other inputs in the folder (a re-run of the same
    /// scenario replaces its own without it; another command's folder is refused).
    #[arg(long)]
    force: bool,
    /// Print nothing on success.
    #[arg(long, short)]
    quiet: bool,
}

#[derive(clap::Args)]
pub(crate) struct FmuArgs {
    #[command(flatten)]
    scenario: ScenarioArgs,
    /// The FMU to write.
    #[arg(long, value_name = "FILE.fmu")]
    out: PathBuf,
    /// Print nothing on success.
    #[arg(long, short)]
    quiet: bool,
}

#[derive(clap::Args)]
pub(crate) struct CheckArgs {
    /// Scenario file (TOML).
    scenario: PathBuf,
    /// Override a field (repeatable).
    #[arg(long = "set", value_name = "PATH=VALUE")]
    sets: Vec<String>,
}

/// `iwmsim run`.
pub(crate) fn run(args: RunArgs) -> Result<()> {
    let RunArgs { scenario, preset, sets, out, no_timeseries, no_lead_in, format, force, quiet } = args;
    let source = source_of(scenario, preset);
    let options = run::RunOptions { timeseries: !no_timeseries, lead_in_rows: !no_lead_in, force, format };
    run_cmd(&source, &sets, out, &options, quiet)
}

/// `iwmsim fmu`.
pub(crate) fn fmu(args: FmuArgs) -> Result<()> {
    let FmuArgs { scenario, out, quiet } = args;
    let resolved = scenario.resolve()?;
    let report =
        iwmsim::fmu::write_fmu(&resolved, &iwmsim::fmu::find_binary(Some(std::path::Path::new(env!("IWMSIM_BUILD_DEPS_DIR"))))?, &out)?;
    if !quiet {
        let (parameters, inputs, outputs) = report.counts;
        println!(
            "wrote {} ({:.1} MB): FMI 2.0 Co-Simulation, GUID {}, {parameters} parameters, {inputs} inputs, {outputs} outputs",
            report.path.display(),
            report.bytes as f64 / 1e6,
            report.guid
        );
    }
    Ok(())
}

/// `iwmsim check`.
pub(crate) fn check(args: CheckArgs) -> Result<()> {
    let CheckArgs { scenario, sets } = args;
    check_file(&scenario, &sets)
}

fn run_cmd(source: &Source, sets: &[String], out: Option<PathBuf>, options: &run::RunOptions, quiet: bool) -> Result<()> {
    let resolved = resolve(source, sets)?;
    let out = out.unwrap_or_else(|| run::default_out_dir(&resolved, !sets.is_empty()));
    let report = run::run_to_folder(&resolved, &out, options)?;
    if !quiet {
        print_summary(&resolved, &report);
    }
    for w in &report.outcome.warnings {
        eprintln!("warning: {w}");
    }
    if run::unfinished(&report.outcome) && !run::accelerated(&report.outcome) {
        eprintln!(
            "warning: the window ended at simulation.t_max = {} s before the manoeuvre completed (v = {:.3} m/s); braking metrics are absent. Raise simulation.t_max.",
            resolved.simulation.t_max, report.outcome.final_state.body.v
        );
    }
    Ok(())
}

fn print_summary(sc: &ResolvedScenario, r: &run::RunReport) {
    let o = &r.outcome;
    let v = &o.metrics.vehicle;
    let opt = |v: Option<f64>, scale: f64, digits: usize| v.map_or("-".to_string(), |x| format!("{:.*}", digits, x * scale));
    println!("scenario        {} ({})", sc.name, o.stop.as_str());
    println!("structure       {}, surface {}, v0 {:.1} km/h", structures(sc), sc.road.surface, sc.manoeuvre.speed_kmh());
    if let iwmsim::core::VehicleConfig::Half(h) = &sc.vehicle {
        println!(
            "vehicle         half car: L {} m, a {:.3} m, h {} m, I_y {:.0} kg*m^2{}; peak pitch {} deg, front brake energy share {}",
            h.wheelbase,
            h.a(),
            h.cg_height,
            h.pitch_inertia.unwrap_or(0.0),
            if h.lock_pitch { " (pitch locked)" } else { "" },
            opt(v.pitch_at_peak_rad, 180.0 / std::f64::consts::PI, 3),
            opt(v.front_brake_energy_share, 1.0, 3)
        );
    }
    if let iwmsim::core::VehicleConfig::Full(f) = &sc.vehicle {
        let deg = 180.0 / std::f64::consts::PI;
        println!(
            "vehicle         full: L {} m, a {:.3} m, h {} m, tracks {}/{} m, I_x {:.0}, I_y {:.0}, I_z {:.0} kg*m^2, anti-roll {:.0}/{:.0} N*m/rad, steer {} deg",
            f.wheelbase,
            f.a(),
            f.cg_height,
            f.track_front,
            f.track_rear,
            f.roll_inertia.unwrap_or(0.0),
            f.pitch_inertia.unwrap_or(0.0),
            f.yaw_inertia.unwrap_or(0.0),
            f.anti_roll_front,
            f.anti_roll_rear,
            f.steer_deg
        );
        println!(
            "motion          peak pitch {} deg, peak roll {} deg, peak yaw rate {} deg/s, peak a_y {} m/s^2, lateral deviation {} m, heading change {} deg, front brake energy share {}",
            opt(v.pitch_at_peak_rad, deg, 3),
            opt(v.peak_roll_rad, deg, 3),
            opt(v.peak_yaw_rate_rad_s, deg, 3),
            opt(v.peak_lateral_accel_m_s2, 1.0, 3),
            opt(v.lateral_deviation_m, 1.0, 3),
            opt(v.heading_change_rad, deg, 3),
            opt(v.front_brake_energy_share, 1.0, 3)
        );
    }
    let m = &r.summary.model;
    if let Some(source) = &m.tire_source {
        println!(
            "tyre            magic_formula {source}, peak mu {:.3} at slip {:.3}, {} keys at their defaults",
            m.surface_peak_mu,
            m.surface_peak_slip,
            m.tire_defaulted_keys.as_ref().map_or(0, Vec::len)
        );
    }
    if let Some(sigma) = m.tire_relaxation_length_m {
        println!("transient slip  relaxation length {sigma:.3} m at the static load");
    }
    let driven = o.metrics.corner().drive_saturated_s.is_some();
    match sc.manoeuvre.kind() {
        "emergency_braking" => {
            println!(
                "braking         distance {} m, duration {} s, mean decel {} m/s^2",
                opt(v.braking_distance_m, 1.0, 3),
                opt(v.braking_duration_s, 1.0, 3),
                opt(v.mean_deceleration_m_s2, 1.0, 2)
            );
            println!("vs ideal        {} x v0^2/(2 mu_p g)", opt(v.braking_distance_ratio, 1.0, 4));
        }
        "acceleration" => {
            println!(
                "acceleration    time {} s, distance {} m, mean {} m/s^2 (traction control {})",
                opt(v.acceleration_time_s, 1.0, 3),
                opt(v.acceleration_distance_m, 1.0, 2),
                opt(v.mean_acceleration_m_s2, 1.0, 3),
                if sc.motor.drive.traction_control { "on" } else { "off" }
            );
        }
        _ => {
            println!(
                "cruise          {:.3} s, {:.1} m; speed mean {:.2} km/h (min {:.2}, max {:.2}); motor {}",
                v.window_duration_s,
                v.window_distance_m,
                v.mean_speed_m_s * 3.6,
                v.min_speed_m_s * 3.6,
                v.peak_speed_m_s * 3.6,
                if driven { "driving" } else { "idle (speed prescribed)" }
            );
        }
    }
    let names = iwmsim::core::plant::corner_names(o.metrics.corners.len());
    if names.len() > 1 {
        println!("ride (RMS)      SMA {:.3} m/s^2", v.sma_rms_m_s2);
    }
    for (c, name) in o.metrics.corners.iter().zip(names) {
        // "slip" for the quarter car's one corner, "slip (front)" for a vehicle's.
        // As wide as the longest ("bearing (rear right)") and a space, at least the summary's 16.
        let width = (names.iter().map(|n| n.len()).max().unwrap_or(0) + 11).max(16);
        let label = |what: &str| format!("{:<width$}", if name.is_empty() { what.to_string() } else { format!("{what} ({name})") });
        match sc.manoeuvre.kind() {
            "emergency_braking" => println!(
                "{}peak {:.3}, ABS mean {}, target {}",
                label("slip"),
                c.peak_slip,
                opt(c.abs_mean_slip, 1.0, 3),
                opt(c.target_slip, 1.0, 3)
            ),
            "acceleration" => println!("{}peak spin {:.3}", label("slip"), c.peak_spin),
            _ => {}
        }
        if name.is_empty() {
            println!("ride (RMS)      SMA {:.3} m/s^2, RS {:.3} mm, TD {:.3} mm", v.sma_rms_m_s2, c.rs_rms_m * 1e3, c.td_rms_m * 1e3);
        } else {
            println!("{}RS RMS {:.3} mm, TD RMS {:.3} mm", label("ride"), c.rs_rms_m * 1e3, c.td_rms_m * 1e3);
        }
        print_machine(sc, c, driven, v.energy_per_km_wh, &label);
    }
    if sc.motor.enabled && sc.motor.kind == iwmsim::core::motor::MachineKind::Srm {
        println!("model           {}", paper_values_note(sc.motor.srm.uemf_scale, sc.suspension.traditional.c_sa));
    }
    if sc.motor.enabled && sc.motor.kind == iwmsim::core::motor::MachineKind::Map {
        println!("machine         torque map with a first-order lag (motor.kind = \"map\"): no electrics, no UEMF; docs/MODEL.md §14");
    }
    println!("run             {} steps in {:.3} s -> {}", o.steps, r.wall_time_s, r.out.display());
}

/// The structure, or a vehicle's at each axle (`traditional (front), dvas (rear)`), with the
/// vehicle's kind for a vehicle.
fn structures(sc: &ResolvedScenario) -> String {
    match sc.axles() {
        [front, rear] => format!("{} (front), {} (rear)", front.suspension.structure.as_str(), rear.suspension.structure.as_str()),
        _ => sc.suspension.structure.as_str().to_string(),
    }
}

/// One corner's machine lines: its motor, and an SRM's UEMF and bearing.
fn print_machine(
    sc: &ResolvedScenario,
    c: &iwmsim::core::metrics::CornerMetrics,
    driven: bool,
    energy_per_km_wh: Option<f64>,
    label: &dyn Fn(&str) -> String,
) {
    if !sc.motor.enabled {
        return;
    }
    let opt = |v: Option<f64>, digits: usize| v.map_or("-".to_string(), |x| format!("{x:.digits$}"));
    // A machine without electrics has no currents, bus or copper energy: "-" there.
    let joules = |e: Option<f64>| e.map_or("-".to_string(), |x| format!("{x:.0} J"));
    let amperes = |i: Option<f64>| i.map_or("-".to_string(), |x| format!("{x:.1} A"));
    if driven {
        println!(
            "{}mean torque {:.1} N*m, peak current {}, bus {}, work {:.0} J, copper {}, efficiency {}, {} Wh/km",
            label("motor"),
            c.motor_torque_mean_n_m,
            amperes(c.peak_phase_current_a),
            joules(c.bus_energy_j),
            c.motor_work_j,
            joules(c.copper_loss_j),
            opt(c.motor_efficiency, 3),
            opt(energy_per_km_wh, 2)
        );
    } else {
        println!(
            "{}mean torque {:.1} N*m, peak current {}, braking energy {:.0} J, recovered {}",
            label("motor"),
            c.motor_torque_mean_n_m,
            amperes(c.peak_phase_current_a),
            c.motor_braking_energy_j,
            joules(c.recovered_energy_j)
        );
    }
    if sc.motor.kind == iwmsim::core::motor::MachineKind::Srm {
        println!(
            "{}vertical RMS {:.1} N (peak {:.0}), longitudinal mean {:.1} N (peak {:.0}), eccentricity {}, F_ul path {}",
            label("UEMF"),
            c.uemf_vertical_rms_n,
            c.uemf_vertical_peak_n,
            c.uemf_longitudinal_mean_n,
            c.uemf_longitudinal_peak_n,
            sc.motor.eccentricity.case(),
            sc.motor.longitudinal_uemf.as_str()
        );
        println!(
            "{}dynamic vertical force RMS {:.1} N (peak {:.0}); longitudinal load F_ul RMS {:.1} N; air-gap margin {}",
            label("bearing"),
            c.bearing_force_rms_n,
            c.bearing_force_peak_n,
            c.uemf_longitudinal_rms_n,
            c.min_air_gap_m.map_or("-".to_string(), |g| format!("{:.3} mm", g * 1e3))
        );
    }
}

/// Which of the two values that are not the paper's this run uses: k_u on Eq. 14 (the paper's
/// is 1, the default is the calibrated value) and the bearing damping c_sa (absent from Eq. 1, so
/// the paper's is 0; the default is assumed). A run on the paper's own values says so.
fn paper_values_note(k_u: f64, c_sa: f64) -> String {
    let defaults = iwmsim::Scenario::default();
    let mut differ = Vec::new();
    if k_u != 1.0 {
        let why = if k_u == defaults.motor.srm.uemf_scale { " (calibrated)" } else { "" };
        differ.push(format!("k_u = motor.srm.uemf_scale = {k_u}{why} on Eq. 14 (paper: 1)"));
    }
    if c_sa != 0.0 {
        let why = if c_sa == defaults.suspension.traditional.c_sa { " (assumed)" } else { "" };
        differ.push(format!("bearing damping c_sa = {c_sa} N*s/m{why}, absent from Eq. 1"));
    }
    if differ.is_empty() {
        "the paper's equations: k_u = 1 on Eq. 14 and no bearing damping (c_sa = 0), as in Eq. 1; docs/MODEL.md".to_string()
    } else {
        format!("not the paper's: {}; docs/MODEL.md", differ.join("; "))
    }
}

fn check_file(path: &Path, sets: &[String]) -> Result<()> {
    // Every error at once (each later one found with the earlier fields at their defaults).
    let resolved = match iwmsim::check::check_all(&Source::File(path.to_path_buf()), &crate::overrides(sets)?) {
        Ok(resolved) => resolved,
        Err(mut errors) if errors.len() == 1 => return Err(errors.remove(0).into()),
        Err(errors) => {
            for e in &errors {
                eprintln!("error: {e}");
            }
            anyhow::bail!("{}: {} errors", path.display(), errors.len());
        }
    };
    let sim = resolved.build().map_err(|error| iwmsim::Error::Scenario { origin: path.display().to_string(), error })?;
    println!(
        "{}: ok ({}{}, {}, {:.1} km/h)",
        path.display(),
        if resolved.vehicle.is_quarter() { String::new() } else { format!("{} car, ", resolved.vehicle.as_str()) },
        structures(&resolved),
        resolved.road.surface,
        resolved.manoeuvre.speed_kmh()
    );
    if let Some(r) = sim.uemf_stability_ratio() {
        let t = resolved.topology();
        let (on, off) = resolved.window_deg();
        println!(
            "motor: SRM {}/{} on ({} phases of {} pole pair{}, stroke {} deg, window {on}-{off} deg), eccentricity {}, F_ul path {}; static UEMF stiffness {:.2} x the bearing's (stable below 1)",
            t.stator_poles,
            t.rotor_poles,
            t.phases,
            t.pole_pairs,
            if t.pole_pairs == 1 { "" } else { "s" },
            360.0 / f64::from(t.strokes_per_rev()),
            resolved.motor.eccentricity.case(),
            resolved.motor.longitudinal_uemf.as_str(),
            r
        );
        if r > 0.8 {
            println!(
                "caution: the static margin is thin (above 0.8): the road and the commutation can still close the gap in a run; see `iwmsim stability` and docs/MODEL.md §11"
            );
        }
    }
    if let Some(f) = iwmsim::stability::driven_cruise_in_band(&resolved)? {
        println!(
            "warning: the driven cruise at {:.1} km/h sits in a parametric resonance band of the air gap: under the drive's chopping (mean UEMF stiffness {:.3} x the bearing's) a stator-rotor offset grows at {:+.2} 1/s, so a run is a saturated limit cycle, not a ride. Move the speed out of the band (`iwmsim stability --mode drive`), or raise the bearing damping",
            resolved.manoeuvre.speed_kmh(),
            f.mean_stiffness_ratio,
            f.growth_rate
        );
    }
    Ok(())
}

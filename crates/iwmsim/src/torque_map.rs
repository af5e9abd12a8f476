//! The map machine's tables (`motor.kind = "map"`): computed from a scenario's SRM by the
//! constant-speed engine of paper Fig. 5 (`iwmsim srm-map --export-map`), written as a TOML file,
//! and read back into a scenario that names the file (`motor.map.file`, relative to the scenario
//! file).
//!
//! # What the tables hold
//!
//! - `braking_torque_n_m[i]`: the SRM's mean torque over four electrical periods (after two of
//!   warm-up) at the wheel speed `speeds_rad_s[i]`, under the scenario's braking chopper
//!   (`[motor.control]`: its window, current and band), as [`iwmsim_core::analysis::constant_speed_torque`]
//!   forms each cell of Fig. 5. The cut-off is the map machine's (`cutoff_speed`, the chopper's).
//! - `torque_n_m[i][j]`: the mean torque when the drive asks for `demands_n_m[j]`: the chopper
//!   settings the SRM's drive map gives that command at that speed ([`SrmDrive::chopping_for`]:
//!   the motoring window of the angle table, or the generating window for a negative command, and
//!   the current from the static torque curve), run the same way. Where the machine cannot give
//!   the command (above the static curve, or at speed where the back-EMF limits the current) the
//!   table holds what it gives.
//! - `time_constant`: τ = L_u i_lim / V_dc, the time the bus takes to drive the chopping current
//!   into the unaligned inductance, the delay a phase's torque has after its switch-on.
//!
//! The speed grid runs from 1 to 160 km/h at the scenario's R_e (held below and above); the
//! command grid from the largest generating torque of the drive map to its largest motoring
//! torque, 0 included.

use std::path::Path;

use iwmsim_core::analysis::constant_speed_torque;
use iwmsim_core::motor::srm::{Srm, SrmDrive};
use iwmsim_core::motor::{MachineKind, MapParams};
use iwmsim_core::units::kmh_to_ms;
use iwmsim_core::{Integrator, ResolvedScenario};
use rayon::prelude::*;

use crate::error::{Error, IoContext, Result};
use crate::write::write_atomic;

/// Vehicle speeds of the exported tables \[km/h\]: dense at low speed, where the braking torque
/// changes fastest (paper Fig. 5's trends).
pub const SPEEDS_KMH: [f64; 23] = [
    1.0, 2.0, 3.0, 5.0, 7.5, 10.0, 15.0, 20.0, 25.0, 30.0, 40.0, 50.0, 60.0, 70.0, 80.0, 90.0, 100.0, 110.0, 120.0, 130.0, 140.0, 150.0,
    160.0,
];

/// Motoring commands of the exported table, as fractions of the drive map's largest torque
/// (generating commands take −¼, −½, −¾, −1 of its largest generating torque).
const MOTORING_FRACTIONS: [f64; 8] = [0.125, 0.25, 0.375, 0.5, 0.625, 0.75, 0.875, 1.0];

/// Electrical periods of warm-up and of measurement of each cell (as `iwmsim srm-map`).
const WARMUP: u32 = 2;
const MEASURE: u32 = 4;

/// The map machine's tables of `resolved`'s SRM with steps `dt` \[s\] by `resolved`'s integrator
/// (module docs). The cells run in parallel; the result does not depend on the thread count.
pub fn export(resolved: &ResolvedScenario, dt: f64) -> Result<MapParams> {
    if resolved.motor.kind != MachineKind::Srm || !resolved.motor.enabled {
        return Err(Error::Input(format!(
            "motor.kind = \"{}\" (enabled = {}): --export-map computes the table from an enabled SRM (motor.kind = \"srm\")",
            resolved.motor.kind.as_str(),
            resolved.motor.enabled
        )));
    }
    if !(dt.is_finite() && (1e-7..=1e-4).contains(&dt)) {
        return Err(Error::Input(format!("invalid --dt {dt}: expected a step in [1e-7, 1e-4] s")));
    }
    let motor = &resolved.motor;
    let r_e = resolved.quarter_car.r_e;
    let integrator: Integrator = resolved.simulation.integrator;
    let srm = Srm::new(&motor.srm, Default::default(), motor.longitudinal_uemf);
    let drive = SrmDrive::new(&srm, &motor.drive, &motor.control);
    let (motoring, generating) = (drive.torque_max(), drive.regen_max());
    let mut demands: Vec<f64> = [-1.0, -0.75, -0.5, -0.25].iter().map(|f| f * generating).collect();
    demands.push(0.0);
    demands.extend(MOTORING_FRACTIONS.iter().map(|f| f * motoring));
    let speeds: Vec<f64> = SPEEDS_KMH.iter().map(|&v| kmh_to_ms(v) / r_e).collect();
    let mean = |control: &iwmsim_core::motor::srm::ChoppingParams, omega: f64| {
        constant_speed_torque(&srm, control, omega, dt, WARMUP, MEASURE, integrator).mean
    };
    let braking: Vec<f64> = speeds.par_iter().map(|&omega| mean(&motor.control, omega)).collect();
    let cells: Vec<(f64, f64)> = speeds.iter().flat_map(|&w| demands.iter().map(move |&d| (w, d))).collect();
    let torques: Vec<f64> = cells.par_iter().map(|&(omega, d)| mean(&drive.chopping_for(d, omega * r_e), omega)).collect();
    let torque_n_m = torques.chunks(demands.len()).map(<[f64]>::to_vec).collect();
    // The unaligned incremental inductance at zero current: where a phase's current rises.
    let l_u = srm.magnetics.eval(0.0, 0.0).dpsi_di;
    let time_constant = l_u * motor.control.current_limit / motor.srm.dc_voltage;
    let source = format!(
        "iwmsim srm-map --export-map: the {}/{} SRM of scenario `{}` at {} speeds of 1-160 km/h (R_e = {r_e} m); braking chopper \
         window {:?} deg at {} A; drive map to {:.1} N*m; each cell by the {:?} current update at dt = {dt} s, the mean over \
         {MEASURE} electrical periods after {WARMUP}",
        motor.srm.stator_poles,
        motor.srm.rotor_poles,
        resolved.name,
        SPEEDS_KMH.len(),
        motor.control.window_deg(&resolved.topology()),
        motor.control.current_limit,
        motoring,
        integrator,
    );
    let map = MapParams {
        file: None,
        source,
        speeds_rad_s: speeds,
        demands_n_m: demands,
        torque_n_m,
        braking_torque_n_m: braking,
        time_constant,
        cutoff_speed: motor.control.cutoff_speed,
    };
    map.validate("motor.map").map_err(|e| Error::Input(format!("the exported map fails its own check: {e}")))?;
    Ok(map)
}

/// `map` as the TOML text of `[motor.map]`'s keys (without `file`), one table row per line.
pub fn to_toml(map: &MapParams) -> String {
    let num = |x: f64| toml::Value::Float(x).to_string();
    let list = |xs: &[f64]| format!("[{}]", xs.iter().map(|&x| num(x)).collect::<Vec<_>>().join(", "));
    let rows: Vec<String> = map.torque_n_m.iter().map(|r| format!("    {},", list(r))).collect();
    format!(
        "source = {}\nspeeds_rad_s = {}\ndemands_n_m = {}\n# one row per speed, one column per command\ntorque_n_m = [\n{}\n]\n\
         braking_torque_n_m = {}\ntime_constant = {}\ncutoff_speed = {}\n",
        toml::Value::String(map.source.clone()),
        list(&map.speeds_rad_s),
        list(&map.demands_n_m),
        rows.join("\n"),
        list(&map.braking_torque_n_m),
        num(map.time_constant),
        num(map.cutoff_speed),
    )
}

/// Writes `map` to `path` as a TOML file of `[motor.map]`'s keys ([`to_toml`]), atomically.
pub fn write(map: &MapParams, path: &Path) -> Result<()> {
    let text = format!(
        "# The map machine's tables (motor.kind = \"map\"): the keys of [motor.map]. Name this file in a\n\
         # scenario with motor.map.file (relative to the scenario file). Units: rad/s, N*m, s, m/s.\n{}",
        to_toml(map)
    );
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).io("create the map's folder", dir)?;
    }
    write_atomic(path, text.as_bytes())
}

/// Puts the tables of the file that `table`'s `motor.map.file` names into `table` (a scenario's
/// TOML tree), the file read relative to `base` (the scenario file's folder; the working folder
/// for a preset or scenario text), and removes the key. A key both in the scenario's
/// `[motor.map]` and in the file is an error, as is an unknown key in the file. Returns the file
/// read, if any.
pub fn inline(table: &mut toml::Table, base: &Path, defaults: &toml::Value) -> Result<Option<std::path::PathBuf>> {
    let Some(map) = table.get_mut("motor").and_then(|m| m.as_table_mut()).and_then(|m| m.get_mut("map")).and_then(|m| m.as_table_mut())
    else {
        return Ok(None);
    };
    let Some(file) = map.remove("file") else { return Ok(None) };
    let Some(name) = file.as_str() else {
        return Err(Error::Input(format!("motor.map.file = {file}: expected the path of a TOML file, as a string")));
    };
    let path = base.join(name);
    let text = std::fs::read_to_string(&path).io("read the map file (motor.map.file)", &path)?;
    let origin = path.display().to_string();
    let mut tables: toml::Table =
        toml::from_str(&text).map_err(|e| Error::Parse { what: "map file", origin: origin.clone(), message: e.to_string() })?;
    // The file's keys against the metadata of [motor.map], under their scenario names.
    let mut wrapped = toml::Table::new();
    wrapped.insert("motor".into(), toml::Value::Table(toml::Table::from_iter([("map".to_string(), toml::Value::Table(tables.clone()))])));
    crate::overrides::check_tree(&mut wrapped, defaults).map_err(|(field, message, allowed)| Error::Key {
        origin: origin.clone(),
        field,
        message,
        allowed,
    })?;
    if tables.contains_key("file") {
        return Err(Error::Input(format!("{origin}: a map file cannot name another (motor.map.file)")));
    }
    for (key, value) in std::mem::take(&mut tables) {
        if map.contains_key(&key) {
            return Err(Error::Input(format!(
                "motor.map.{key} is set both in the scenario and in the map file {origin}: keep one (the file's tables, or motor.map.file unset)"
            )));
        }
        map.insert(key, value);
    }
    Ok(Some(path))
}

//! The torque-map machine (`motor.kind = "map"`) against the SRM it is exported from: the
//! exported tables, the map file and its reading, the stop within 1 % of the SRM's, and the
//! FMU of a map scenario (no chopper inputs). Its speed is a benchmark
//! (`cargo bench -p iwmsim --bench map`, docs/PERFORMANCE.md), not a test.

use iwmsim::fmu::ModelVariables;
use iwmsim::{NoRecorder, Override, Source, scenario_file, torque_map};

/// The map machine's steps (docs/MODEL.md §14): 200 µs sub-steps in 1 ms macro steps.
fn map_steps(file: &std::path::Path) -> Vec<Override> {
    vec![
        Override::new("motor.kind", "map"),
        Override::new("motor.map.file", file.display().to_string().as_str()),
        Override::new("simulation.dt", 2e-4),
        Override::new("simulation.macro_dt", 1e-3),
        Override::new("simulation.lead_in_dt", 1e-3),
    ]
}

fn run(source: &Source, sets: &[Override]) -> iwmsim::core::Outcome {
    scenario_file::resolve(source, sets).unwrap().build().unwrap().run(&mut NoRecorder).unwrap()
}

/// The preset's tables are what `--export-map` writes for the default SRM today: the preset is
/// regenerated when the SRM's model changes (the test names the command).
#[test]
fn the_map_preset_holds_the_default_srms_exported_tables() {
    let srm = scenario_file::resolve(&Source::Default, &[]).unwrap();
    let exported = torque_map::export(&srm, 1e-5).unwrap();
    let preset = scenario_file::resolve(&Source::Preset("map-default".into()), &[]).unwrap();
    let held = preset.motor.map.as_ref().expect("the preset has tables");
    assert_eq!(
        held, &exported,
        "scenarios/map-default.toml's [motor.map] is no longer the default SRM's: rewrite it from `iwmsim srm-map --export-map`"
    );
}

/// The exported tables: T(ω, 0) = 0 (no current, no torque); at every speed the table does not
/// fall as the command rises (it levels off where the current saturates, at speed) and meets
/// the command where the machine can give it (at low speed); the braking torque brakes, and its low-speed value is paper Fig. 5's cell
/// (28°, 60°) at 10 km/h within the two runs' difference of grid (`iwmsim srm-map` prints
/// −23.32 N·m there).
#[test]
fn the_exported_tables_are_the_machines_characteristics() {
    let srm = scenario_file::resolve(&Source::Default, &[]).unwrap();
    let m = torque_map::export(&srm, 1e-5).unwrap();
    let zero = m.demands_n_m.iter().position(|d| *d == 0.0).expect("0 is a command of the grid");
    for (i, row) in m.torque_n_m.iter().enumerate() {
        assert_eq!(row[zero], 0.0, "speed {}", m.speeds_rad_s[i]);
        for w in row.windows(2) {
            assert!(w[1] >= w[0], "row {i} falls: {row:?}");
        }
    }
    // At 10 km/h every command of the grid is met: motoring within 0.5 %, generating within
    // 1.5 % (the drive map's static curves leave out the current's rise and fall, which the
    // generating window's flux, falling towards the unaligned position, feels more).
    let ten = m.speeds_rad_s.iter().position(|w| (w * srm.quarter_car.r_e * 3.6 - 10.0).abs() < 1e-9).unwrap();
    for (d, t) in m.demands_n_m.iter().zip(&m.torque_n_m[ten]) {
        let tolerance = if *d < 0.0 { 0.015 } else { 0.005 };
        assert!((t - d).abs() <= tolerance * d.abs(), "command {d} gives {t}");
    }
    assert!(m.braking_torque_n_m.iter().all(|t| *t < 0.0));
    assert!((m.braking_torque_n_m[ten] + 23.32).abs() < 0.05, "{}", m.braking_torque_n_m[ten]);
    // τ = L_u i_lim / V_dc of the default machine: 5 mH × 23 A / 96 V.
    assert!((m.time_constant - 5e-3 * 23.0 / 96.0).abs() < 1e-12, "{}", m.time_constant);
}

/// A scenario file names its map file relative to itself; the run uses the tables (no currents).
/// A key in both, an unknown key in the file and a missing file are refused by name.
#[test]
fn a_map_file_is_read_relative_to_its_scenario() {
    let tmp = tempfile::tempdir().unwrap();
    let srm = scenario_file::resolve(&Source::Default, &[]).unwrap();
    let map = torque_map::export(&srm, 1e-5).unwrap();
    torque_map::write(&map, &tmp.path().join("study/tables/map.toml")).unwrap();
    let scenario = tmp.path().join("study/stop.toml");
    let text = "name = \"stop\"\n[motor]\nkind = \"map\"\n[motor.map]\nfile = \"tables/map.toml\"\n";
    std::fs::write(&scenario, text).unwrap();
    let resolved = scenario_file::resolve(&Source::File(scenario.clone()), &[]).unwrap();
    assert_eq!(resolved.motor.map.as_ref(), Some(&map));
    let out = resolved.build().unwrap().run(&mut NoRecorder).unwrap();
    assert_eq!(out.metrics.corner().peak_phase_current_a, None);
    assert!(out.metrics.corner().motor_braking_energy_j > 100.0);

    std::fs::write(&scenario, format!("{text}time_constant = 0.003\n")).unwrap();
    let e = scenario_file::resolve(&Source::File(scenario.clone()), &[]).unwrap_err().to_string();
    assert!(e.contains("motor.map.time_constant is set both in the scenario and in the map file"), "{e}");

    let tables = tmp.path().join("study/tables/map.toml");
    let original = std::fs::read_to_string(&tables).unwrap();
    std::fs::write(&tables, format!("{original}time_konstant = 0.003\n")).unwrap();
    std::fs::write(&scenario, text).unwrap();
    let e = scenario_file::resolve(&Source::File(scenario.clone()), &[]).unwrap_err().to_string();
    assert!(e.contains("motor.map.time_konstant") && e.contains("map.toml"), "{e}");

    std::fs::remove_file(&tables).unwrap();
    let e = scenario_file::resolve(&Source::File(scenario), &[]).unwrap_err().to_string();
    assert!(e.contains("motor.map.file") && e.contains("tables/map.toml"), "{e}");
}

/// The map machine's stop is the SRM's within 1 % (braking distance) when the table comes from
/// the same machine, braking (with the ABS, on the traditional and the DVAS structure) and with
/// the wheel locked; the motor's braking energy within 2 %.
#[test]
fn the_map_machines_stop_is_the_srms_within_one_per_cent() {
    let tmp = tempfile::tempdir().unwrap();
    for preset in ["default", "dvas-asphalt-60kmh", "locked-wheel-asphalt-80kmh"] {
        let source = Source::Preset(preset.into());
        let srm = scenario_file::resolve(&source, &[]).unwrap();
        let file = tmp.path().join(format!("{preset}.toml"));
        torque_map::write(&torque_map::export(&srm, 1e-5).unwrap(), &file).unwrap();
        let (a, b) = (run(&source, &[]), run(&source, &map_steps(&file)));
        let (da, db) = (a.metrics.vehicle.braking_distance_m.unwrap(), b.metrics.vehicle.braking_distance_m.unwrap());
        assert!((db / da - 1.0).abs() < 0.01, "{preset}: braking distance SRM {da} m, map {db} m");
        let (ea, eb) = (a.metrics.corner().motor_braking_energy_j, b.metrics.corner().motor_braking_energy_j);
        assert!((eb / ea - 1.0).abs() < 0.02, "{preset}: motor braking energy SRM {ea} J, map {eb} J");
        assert!(a.metrics.corner().peak_phase_current_a.is_some() && b.metrics.corner().peak_phase_current_a.is_none());
    }
}

/// A map scenario's FMU has the general inputs and none of the SRM chopper's; its parameters
/// include the map's scalars and no chopper parameter as tunable.
#[test]
fn a_map_fmu_has_no_chopper_inputs() {
    let srm = ModelVariables::new(&scenario_file::resolve(&Source::Default, &[]).unwrap()).unwrap();
    let map = ModelVariables::new(&scenario_file::resolve(&Source::Preset("map-default".into()), &[]).unwrap()).unwrap();
    for name in ["theta_on_deg", "theta_off_deg", "current_limit"] {
        assert!(srm.by_name(name).is_some(), "the SRM's FMU lacks {name}");
        assert!(map.by_name(name).is_none(), "the map's FMU has the chopper input {name}");
    }
    for name in ["brake_torque_cmd", "road_z", "motor_torque_demand", "motor.map.time_constant"] {
        assert!(map.by_name(name).is_some(), "the map's FMU lacks {name}");
    }
}

/// RK4 on the lag is stable to h = 2.78 τ: a lead-in step (RK4 in every run) or a reference
/// window step beyond 2.5 τ is refused by name; the multirate window's exact update is not held
/// to it.
#[test]
fn a_step_the_lag_cannot_take_is_refused() {
    let preset = Source::Preset("map-default".into());
    let e = scenario_file::resolve(&preset, &[Override::new("motor.map.time_constant", 3e-4)]).unwrap_err().to_string();
    assert!(e.contains("simulation.lead_in_dt") && e.contains("7.500e-4 s"), "{e}");
    let sets = [Override::new("motor.map.time_constant", 5e-4), Override::new("simulation.lead_in_dt", 2e-4)];
    assert!(scenario_file::resolve(&preset, &sets).is_ok());
    let reference =
        [sets[0].clone(), sets[1].clone(), Override::new("simulation.integrator", "reference"), Override::new("simulation.dt", 2e-3)];
    let e = scenario_file::resolve(&preset, &reference).unwrap_err().to_string();
    assert!(e.contains("simulation.dt"), "{e}");
}

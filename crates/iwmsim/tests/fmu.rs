//! The FMU's library side: its variables against the metadata tables, the co-simulation instance
//! against `Simulation::run` (bit for bit), the step grid, the end of the window, FMU states and
//! their serialisation, parameter checks. The C ABI and FMPy are tested from Python
//! (crates/iwmsim-py/tests/test_fmu.py).

use iwmsim::fmu::{BaseType, Causality, FmiVariability, ModelVariables, Phase, Slave, StepStatus, Value, model_description};
use iwmsim::{Override, Source, VecRecorder, scenario_file};

fn resolve(sets: &[(&str, toml::Value)]) -> iwmsim::ResolvedScenario {
    let overrides: Vec<Override> = sets.iter().map(|(p, v)| Override::new(*p, v.clone())).collect();
    scenario_file::resolve(&Source::Default, &overrides).expect("valid scenario")
}

fn slave(sets: &[(&str, toml::Value)]) -> Slave {
    let text = scenario_file::to_toml(resolve(sets).scenario()).unwrap();
    Slave::new(&text, Some(&iwmsim::fmu::guid(&text))).unwrap()
}

fn vr(s: &Slave, name: &str) -> u32 {
    s.variables().by_name(name).unwrap_or_else(|| panic!("no variable {name}")).value_reference
}

fn real(s: &mut Slave, name: &str) -> f64 {
    match s.get(vr(s, name), BaseType::Real).unwrap() {
        Value::Real(x) => x,
        other => panic!("{other:?}"),
    }
}

fn initialised(mut s: Slave) -> Slave {
    s.setup_experiment(0.0).unwrap();
    s.enter_initialization().unwrap();
    s.exit_initialization().unwrap();
    s
}

/// Steps by `h` until the window ends, returning (t, v, x, i_1, f_uv) after every step.
fn trajectory(s: &mut Slave, h: f64, max_steps: usize) -> Vec<[f64; 5]> {
    let mut out = Vec::new();
    for _ in 0..max_steps {
        let t = s.time();
        let status = s.do_step(t, h).unwrap();
        out.push([s.time(), real(s, "v"), real(s, "x"), real(s, "i_1"), real(s, "f_uv")]);
        if let StepStatus::Ended(_) = status {
            break;
        }
    }
    out
}

#[test]
fn the_variables_are_the_metadata_tables() {
    let resolved = resolve(&[]);
    let vars = ModelVariables::new(&resolved).unwrap();
    let list = vars.list();
    for (i, v) in list.iter().enumerate() {
        assert_eq!(v.value_reference as usize, i);
        assert_eq!(list.iter().filter(|w| w.name == v.name).count(), 1, "{} is not unique", v.name);
    }
    // Every numeric parameter of the default scenario, with its value as start.
    let m_b = vars.by_name("quarter_car.m_b").unwrap();
    assert_eq!((m_b.causality, m_b.variability, m_b.unit), (Causality::Parameter, FmiVariability::Fixed, Some("kg")));
    assert_eq!(m_b.start, Some(Value::Real(resolved.quarter_car.m_b)));
    assert_eq!(vars.by_name("seed").unwrap().start, Some(Value::Integer(resolved.seed as i32)));
    assert_eq!(vars.by_name("motor.control.theta_on_deg").unwrap().variability, FmiVariability::Tunable);
    // The inputs (every model's, then the SRM's chopper overrides), and every channel but the
    // time as an output; the two channels named like an input carry `_out`.
    let inputs: Vec<&str> = list.iter().filter(|v| v.causality == Causality::Input).map(|v| v.name.as_str()).collect();
    assert_eq!(inputs, ["brake_torque_cmd", "road_z", "motor_torque_demand", "theta_on_deg", "theta_off_deg", "current_limit"]);
    // Without a machine there is no chopper to override, nor a tunable chopper parameter.
    let bare = ModelVariables::new(&resolve(&[("motor.enabled", false.into())])).unwrap();
    let inputs: Vec<&str> = bare.list().iter().filter(|v| v.causality == Causality::Input).map(|v| v.name.as_str()).collect();
    assert_eq!(inputs, ["brake_torque_cmd", "road_z", "motor_torque_demand"]);
    assert_eq!(bare.by_name("motor.control.theta_on_deg").unwrap().variability, FmiVariability::Fixed);
    let columns = resolved.build().unwrap().columns();
    let outputs = list.iter().filter(|v| v.causality == Causality::Output).count();
    assert_eq!(outputs, columns.len() - 1 + 1, "every channel but t, and `done`");
    assert!(vars.by_name("brake_torque_cmd_out").is_some() && vars.by_name("road_z_out").is_some());
    // Every unit is declared in the description.
    let xml = model_description(&resolved, resolved.build().unwrap().plan(), &vars, "{g}").unwrap();
    for unit in vars.units() {
        assert!(xml.contains(&format!("<Unit name=\"{unit}\">")), "{unit}");
    }
    assert_eq!(xml.matches("<ScalarVariable ").count(), list.len());
    assert_eq!(xml.matches("<Unknown ").count(), 2 * outputs, "each output in Outputs and InitialUnknowns");
}

#[test]
fn the_instance_reproduces_the_run_bit_for_bit() {
    let resolved = resolve(&[("manoeuvre.speed_kmh", 30.0.into())]);
    let mut rec = VecRecorder::default();
    let outcome = resolved.build().unwrap().run(&mut rec).unwrap();
    let mut s = initialised(slave(&[("manoeuvre.speed_kmh", 30.0.into())]));
    let traj = trajectory(&mut s, 1e-3, 100_000);
    let window: Vec<_> = rec.samples.iter().filter(|r| r.t > 0.0).collect();
    // Samples every 1 ms and the final one at the end: the FMU's states after each step.
    assert_eq!(window.len(), traj.len());
    for (r, f) in window.iter().zip(&traj) {
        let want = [r.t, r.body.v, r.body.x, r.corner().state.machine[0], r.corner().outputs.motor.f_uv];
        assert_eq!(want.map(f64::to_bits), f.map(f64::to_bits), "at t = {}", r.t);
    }
    assert_eq!(outcome.stop, iwmsim::StopReason::Stopped);
    assert_eq!(outcome.final_state.body.x.to_bits(), traj.last().unwrap()[2].to_bits());
    assert!(s.ended());
    // A step after the end is refused, unless the FMU holds.
    let err = s.do_step(s.time(), 1e-3).unwrap_err().to_string();
    assert!(err.contains("fmu.hold_after_end"), "{err}");
}

#[test]
fn with_hold_after_end_the_final_state_is_held() {
    let mut s = slave(&[("manoeuvre.speed_kmh", 20.0.into())]);
    s.set(vr(&s, "fmu.hold_after_end"), Value::Boolean(true)).unwrap();
    let mut s = initialised(s);
    let mut t = 0.0;
    let mut last = f64::NAN;
    while !s.ended() {
        assert_eq!(s.do_step(t, 0.01).unwrap(), StepStatus::Complete);
        t += 0.01;
        last = real(&mut s, "v");
    }
    for _ in 0..5 {
        assert_eq!(s.do_step(s.time(), 0.01).unwrap(), StepStatus::Complete);
        assert_eq!(real(&mut s, "v").to_bits(), last.to_bits());
    }
    assert!(matches!(s.get(vr(&s, "done"), BaseType::Boolean).unwrap(), Value::Boolean(true)));
}

#[test]
fn communication_steps_off_the_internal_grid_are_refused() {
    let mut s = initialised(slave(&[]));
    let err = s.do_step(0.0, 1.5e-4).unwrap_err().to_string();
    assert!(err.contains("0.00015 s") && err.contains("whole multiple of the internal step 0.0001 s"), "{err}");
    let err = s.do_step(0.1, 1e-3).unwrap_err().to_string();
    assert!(err.contains("is not the FMU's time 0"), "{err}");
    // Nothing moved; a whole multiple of any size is taken.
    assert_eq!(s.time(), 0.0);
    s.do_step(0.0, 1e-4).unwrap();
    s.do_step(s.time(), 3.5e-3).unwrap();
    assert!((s.time() - 3.6e-3).abs() < 1e-12);
}

#[test]
fn a_restored_state_replays_the_same_trajectory_bit_for_bit() {
    let mut s = initialised(slave(&[]));
    trajectory(&mut s, 1e-3, 200);
    let snap = s.snapshot();
    let bytes = s.serialize().unwrap();
    let a = trajectory(&mut s, 1e-3, 150);
    s.restore(&snap).unwrap();
    let b = trajectory(&mut s, 1e-3, 150);
    let mut r = s.deserialize(&bytes).unwrap();
    let c = trajectory(&mut r, 1e-3, 150);
    let bits = |v: &Vec<[f64; 5]>| v.iter().map(|x| x.map(f64::to_bits)).collect::<Vec<_>>();
    assert_eq!(bits(&a), bits(&b), "set state");
    assert_eq!(bits(&a), bits(&c), "deserialised state");
    assert!(bytes.len() < 4096, "{} bytes", bytes.len());
    assert!(s.deserialize(b"not a state").is_err());
    assert!(slave(&[("manoeuvre.speed_kmh", 50.0.into())]).deserialize(&bytes).unwrap_err().to_string().contains("GUID"));
}

/// A crafted state whose journal claims more steps than the window holds (10^15, or more than
/// 2^64 in sum) is refused before any replay, and so is one that steps past the window's end
/// within the bound; the genuine state still restores.
#[test]
fn a_crafted_journal_is_refused_without_replaying_it() {
    let mut s = initialised(slave(&[]));
    trajectory(&mut s, 1e-3, 20);
    let bytes = s.serialize().unwrap();
    let text = String::from_utf8(bytes.clone()).unwrap();
    // The journal's one Steps entry (20 communication steps of the internal step), swapped out.
    let at = text.find("{\"Steps\":").expect("a journal of steps");
    let end = at + text[at..].find('}').unwrap() + 1;
    let crafted = |steps: &str| format!("{}{steps}{}", &text[..at], &text[end..]).into_bytes();
    let started = std::time::Instant::now();
    let e = s.deserialize(&crafted("{\"Steps\":1000000000000000}")).unwrap_err().to_string();
    assert!(e.contains("claims 1000000000000000 steps") && e.contains("at most"), "{e}");
    let e = s.deserialize(&crafted("{\"Steps\":18446744073709551615},{\"Steps\":2}")).unwrap_err().to_string();
    assert!(e.contains("more than 2^64"), "{e}");
    assert!(started.elapsed().as_secs() < 5, "refused before replaying");
    // Within t_max (20 s, 200 000 steps) but past the 40 km/h stop's end (about 1.3 s).
    let e = s.deserialize(&crafted("{\"Steps\":30000}")).unwrap_err().to_string();
    assert!(e.contains("steps past the end of the window"), "{e}");
    assert!(s.deserialize(&bytes).is_ok());
}

#[test]
fn input_changes_are_journaled_and_replayed() {
    let mut s = initialised(slave(&[("brake.controller.kind", "external".into())]));
    let cmd = vr(&s, "brake_torque_cmd");
    for k in 0..300 {
        s.set(cmd, Value::Real(-(k as f64) * 5.0)).unwrap();
        s.do_step(s.time(), 1e-3).unwrap();
    }
    let bytes = s.serialize().unwrap();
    let mut r = s.deserialize(&bytes).unwrap();
    for name in ["v", "x", "omega", "brake_torque_hyd", "i_2", "sma"] {
        assert_eq!(real(&mut s, name).to_bits(), real(&mut r, name).to_bits(), "{name}");
    }
    // The size docs/FMU.md states: about 2.4 KB for the parameters and values, plus about 150 B
    // per input change in the journal (300 changes here).
    let base = initialised(slave(&[("brake.controller.kind", "external".into())])).serialize().unwrap().len();
    let per_change = (bytes.len() - base) as f64 / 300.0;
    eprintln!("serialised state: {base} B, {per_change:.0} B per input change");
    assert!((2000..3000).contains(&base), "{base} B");
    assert!((100.0..200.0).contains(&per_change), "{per_change} B per change");
}

#[test]
fn parameters_are_checked_and_set_in_the_right_state() {
    let mut s = slave(&[]);
    let m_b = vr(&s, "quarter_car.m_b");
    let err = s.set(m_b, Value::Real(-3.0)).unwrap_err().to_string();
    assert!(err.contains("quarter_car.m_b") && err.contains("kg"), "{err}");
    let err = s.set(vr(&s, "road.profile.class"), Value::String("Z".into())).unwrap_err().to_string();
    assert!(err.contains("road.profile.class") && err.contains("one of A, B"), "{err}");
    assert!(s.set(m_b, Value::Integer(3)).unwrap_err().to_string().contains("not a Integer"));
    assert!(s.set(vr(&s, "v"), Value::Real(1.0)).unwrap_err().to_string().contains("output"));
    // A parameter set before initialisation is the scenario override of the same value.
    s.set(vr(&s, "manoeuvre.speed_kmh"), Value::Real(30.0)).unwrap();
    let mut s = initialised(s);
    let mut direct = initialised(slave(&[("manoeuvre.speed_kmh", 30.0.into())]));
    let (a, b) = (trajectory(&mut s, 1e-3, 50), trajectory(&mut direct, 1e-3, 50));
    assert_eq!(a, b);
    // Fixed parameters are fixed once stepping; the tunable chopper window is not.
    assert!(s.set(m_b, Value::Real(400.0)).unwrap_err().to_string().contains("not allowed in state StepMode"));
    s.set(vr(&s, "motor.control.theta_off_deg"), Value::Real(50.0)).unwrap();
    s.set(vr(&s, "motor.control.theta_on_deg"), Value::Real(55.0)).unwrap();
    let err = s.do_step(s.time(), 1e-3).unwrap_err().to_string();
    assert!(err.contains("theta_off_deg"), "a window with theta_on after theta_off is refused: {err}");
    assert_eq!(s.phase(), Phase::StepMode, "and nothing was stepped");
    s.set(vr(&s, "motor.control.theta_on_deg"), Value::Real(20.0)).unwrap();
    s.do_step(s.time(), 1e-3).unwrap();
    // A chopper input out of its own range is refused where it is set, naming it and showing the
    // number readably; nothing is kept, so the next step runs.
    for (name, bad, shown) in
        [("theta_on_deg", -1.0, "-1"), ("theta_on_deg", 1e300, "1e300"), ("theta_off_deg", 0.0, "0"), ("current_limit", -5.0, "-5")]
    {
        let err = s.set(vr(&s, name), Value::Real(bad)).unwrap_err().to_string();
        assert!(err.contains(&format!("inputs.{name}")) && err.contains(shown), "{name} = {bad}: {err}");
    }
    let err = s.set(vr(&s, "motor.control.theta_on_deg"), Value::Real(1e300)).unwrap_err().to_string();
    assert!(err.contains("theta_on_deg") && err.contains("1e300"), "{err}");
    s.do_step(s.time(), 1e-3).unwrap();
    // One angle at a time through an invalid pair is allowed; the pair is checked at the step.
    s.set(vr(&s, "theta_off_deg"), Value::Real(15.0)).unwrap();
    s.set(vr(&s, "theta_on_deg"), Value::Real(5.0)).unwrap();
    s.do_step(s.time(), 1e-3).unwrap();
}

#[test]
fn reset_starts_the_same_run_again() {
    let mut s = initialised(slave(&[]));
    let a = trajectory(&mut s, 2e-3, 100);
    s.terminate().unwrap();
    s.reset();
    let b = trajectory(&mut initialised(s), 2e-3, 100);
    assert_eq!(a, b);
}

#[test]
fn a_tampered_guid_is_refused() {
    let text = scenario_file::to_toml(resolve(&[]).scenario()).unwrap();
    let err = Slave::new(&text, Some("{00000000-0000-0000-0000-000000000000}")).unwrap_err().to_string();
    assert!(err.contains("does not match"), "{err}");
}

#[test]
fn the_structure_cannot_change_under_the_outputs() {
    let mut s = slave(&[]);
    s.set(vr(&s, "suspension.structure"), Value::String("dvas".into())).unwrap();
    s.setup_experiment(0.0).unwrap();
    s.enter_initialization().unwrap();
    let err = s.exit_initialization().unwrap_err().to_string();
    assert!(err.contains("suspension.structure") && err.contains("generate an FMU"), "{err}");
}

/// A Magic Formula tyre goes into the FMU as its coefficients (the resolved scenario carries
/// them; no file is needed beside the FMU), with its transient slip, and the instance
/// reproduces the run bit for bit.
#[test]
fn a_magic_formula_tyre_travels_inside_the_fmu() {
    let sets = [Override::new("tire.relaxation.kind", "length"), Override::new("tire.relaxation.length", 0.2)];
    let resolved = scenario_file::resolve(&Source::Preset("mf-dry-asphalt".into()), &sets).unwrap();
    let text = scenario_file::to_toml(resolved.scenario()).unwrap();
    assert!(text.contains("[tire.mf]") && text.contains("PKX1 = ") && !text.contains("file = "), "{text}");
    assert!(text.contains("[tire.relaxation]") && text.contains("length = 0.2"), "{text}");
    let mut rec = VecRecorder::default();
    resolved.build().unwrap().run(&mut rec).unwrap();
    let mut s = initialised(Slave::new(&text, Some(&iwmsim::fmu::guid(&text))).unwrap());
    let traj = trajectory(&mut s, 1e-3, 100_000);
    let window: Vec<_> = rec.samples.iter().filter(|r| r.t > 0.0).collect();
    assert_eq!(window.len(), traj.len());
    let (r, f) = (window.last().unwrap(), traj.last().unwrap());
    assert_eq!([r.t, r.body.v, r.body.x].map(f64::to_bits), [f[0], f[1], f[2]].map(f64::to_bits));
}

/// A full vehicle's FMU: each corner's brake command and the steering are inputs, every corner's
/// channels (suffixed) and the body's yaw are outputs; the instance with the left wheels braked
/// through their own inputs is the stepping API's run with the same inputs, bit for bit, and the
/// car yaws to the braked side; a serialised state replays the per-corner inputs; the vehicle
/// cannot change under the outputs.
#[test]
fn a_full_vehicle_fmu_takes_each_corners_inputs() {
    let sets: [(&str, toml::Value); 5] = [
        ("vehicle.kind", "full".into()),
        ("suspension.structure", "dvas".into()),
        ("road.profile.kind", "flat".into()),
        ("brake.controller.kind", "external".into()),
        ("manoeuvre.speed_kmh", 60.0.into()),
    ];
    let resolved = resolve(&sets);
    let vars = ModelVariables::new(&resolved).unwrap();
    for name in ["brake_torque_cmd_fl", "brake_torque_cmd_rr", "motor_torque_demand_fr", "steer"] {
        assert_eq!(vars.by_name(name).map(|v| v.causality), Some(Causality::Input), "{name}");
    }
    for name in ["omega_fl", "omega_rr", "slip_rl", "yaw_rate", "roll", "pitch"] {
        assert_eq!(vars.by_name(name).map(|v| v.causality), Some(Causality::Output), "{name}");
    }
    let xml = model_description(&resolved, resolved.build().unwrap().plan(), &vars, "{g}").unwrap();
    assert!(xml.contains(r#"modelName="iwmsim full vehicle: "#), "{}", &xml[..400]);

    let mut s = initialised(slave(&sets));
    for name in ["brake_torque_cmd_fl", "brake_torque_cmd_rl"] {
        s.set(vr(&s, name), Value::Real(-400.0)).unwrap();
    }
    for _ in 0..400 {
        s.do_step(s.time(), 1e-3).unwrap();
    }
    let sim = resolved.build().unwrap();
    let mut st = sim.start();
    let mut inputs = iwmsim_core::ExternalInputs::default();
    for c in [0, 2] {
        inputs.corners[c].brake_torque_cmd = Some(-400.0);
    }
    st.advance_to(0.0, &mut iwmsim_core::NoRecorder).unwrap();
    st.set_inputs(inputs).unwrap();
    st.advance_to(s.time(), &mut iwmsim_core::NoRecorder).unwrap();
    let sample = st.sample();
    assert_eq!(real(&mut s, "yaw_rate").to_bits(), sample.body.r.to_bits());
    assert_eq!(real(&mut s, "omega_fl").to_bits(), sample.corners[0].state.omega.to_bits());
    assert_eq!(real(&mut s, "omega_fr").to_bits(), sample.corners[1].state.omega.to_bits());
    assert!(sample.body.r > 1e-3, "the braked left side yaws the car left: {} rad/s", sample.body.r);
    assert!(real(&mut s, "omega_fl") < real(&mut s, "omega_fr"), "the braked wheel turns slower");

    // The steering and a right wheel's command, then a restored state replays them.
    s.set(vr(&s, "steer"), Value::Real(0.02)).unwrap();
    s.set(vr(&s, "brake_torque_cmd_fr"), Value::Real(-300.0)).unwrap();
    for _ in 0..100 {
        s.do_step(s.time(), 1e-3).unwrap();
    }
    let mut r = s.deserialize(&s.serialize().unwrap()).unwrap();
    for name in ["v", "yaw_rate", "y_global", "omega_fr", "brake_torque_hyd_fr", "roll"] {
        assert_eq!(real(&mut s, name).to_bits(), real(&mut r, name).to_bits(), "{name}");
    }

    // The vehicle cannot change under the outputs (a quarter car's FMU has no `vehicle.kind`).
    assert!(slave(&[]).variables().by_name("vehicle.kind").is_none());
    let mut h = slave(&sets);
    h.set(vr(&h, "vehicle.kind"), Value::String("half".into())).unwrap();
    h.setup_experiment(0.0).unwrap();
    h.enter_initialization().unwrap();
    let err = h.exit_initialization().unwrap_err().to_string();
    assert!(err.contains("vehicle.kind = \"half\"") && err.contains("generate an FMU"), "{err}");
}

//! The study library used from Rust with no CLI: runs, the stepping API with an external
//! controller in the loop, sweeps, and the recorded metrics of every preset.

use std::path::Path;

use iwmsim::core::SrmInputs;
use iwmsim::core::control::{BrakeControllerSpec, SlipPidParams};
use iwmsim::core::road::ProfileSpec;
use iwmsim::core::tire::slip_ratio;
use iwmsim::core::{Manoeuvre, Window};
use iwmsim::sweep::{SweepFile, SweepOptions, run_sweep};
use iwmsim::{ExternalInputs, NoRecorder, Override, PRESETS, Source, StopReason, VecRecorder, scenario_file};

fn resolve(sets: &[(&str, toml::Value)]) -> iwmsim::ResolvedScenario {
    let overrides: Vec<Override> = sets.iter().map(|(p, v)| Override::new(*p, v.clone())).collect();
    scenario_file::resolve(&Source::Default, &overrides).unwrap()
}

/// A `Simulation` is not changed by running it: the second run of the default stop equals the
/// first to the last bit (it once kept the PID's state and stopped 6.7 cm shorter).
#[test]
fn running_the_same_simulation_twice_gives_the_same_result() {
    let sim = resolve(&[]).build().unwrap();
    let (mut a, mut b) = (VecRecorder::default(), VecRecorder::default());
    let first = sim.run(&mut a).unwrap();
    let second = sim.run(&mut b).unwrap();
    assert_eq!(first, second);
    assert_eq!(a.samples, b.samples);
    assert!(first.metrics.vehicle.braking_distance_m.unwrap() > 5.0);
}

/// Stepping by hand, one step at a time or in 1 ms communication steps, is the same run as
/// `run`, sample for sample and metric for metric.
#[test]
fn stepping_by_hand_is_the_run() {
    let sim = resolve(&[("road.profile.class", "C".into())]).build().unwrap();
    let mut reference = VecRecorder::default();
    let expected = sim.run(&mut reference).unwrap();

    let mut stepper = sim.start();
    let mut rec = VecRecorder::default();
    while !stepper.done() {
        stepper.step(&mut rec).unwrap();
    }
    assert_eq!(stepper.steps(), expected.steps);
    assert_eq!(stepper.finish(&mut rec), expected);
    assert_eq!(rec.samples, reference.samples);

    let mut stepper = sim.start();
    let mut rec = VecRecorder::default();
    stepper.advance_to(0.0, &mut rec).unwrap();
    assert_eq!(stepper.time(), 0.0);
    let mut k = 0;
    while !stepper.done() {
        k += 1;
        stepper.advance_to(k as f64 * 1e-3, &mut rec).unwrap();
        // Every channel is readable after each communication step, from the same evaluation
        // the time series records.
        let s = stepper.sample();
        assert_eq!(stepper.channel("v"), Some(s.body.v));
        assert_eq!(stepper.channel("slip"), Some(s.corner().outputs.slip));
        assert_eq!(stepper.channel("no_such_channel"), None);
    }
    assert_eq!(stepper.finish(&mut rec), expected);
    assert_eq!(rec.samples, reference.samples);
}

/// `advance_to` takes only times on the step grid, never backwards; bad inputs are refused
/// with the field named, and nothing changes.
#[test]
fn off_grid_times_and_bad_inputs_are_refused() {
    let sim = resolve(&[]).build().unwrap();
    let mut st = sim.start();
    assert_eq!(st.time(), -2.0, "the 2 s lead-in runs at negative times");
    let e = st.advance_to(0.5e-5, &mut NoRecorder).unwrap_err().to_string();
    assert!(e.contains("`t`") && e.contains("step grid"), "{e}");
    st.advance_to(0.01, &mut NoRecorder).unwrap();
    let e = st.advance_to(0.005, &mut NoRecorder).unwrap_err().to_string();
    assert!(e.contains("not before the current time"), "{e}");
    for (inputs, field) in [
        (ExternalInputs { brake_torque_cmd: f64::NAN, ..Default::default() }, "inputs.brake_torque_cmd"),
        (
            ExternalInputs { srm: SrmInputs { theta_off_deg: Some(20.0), ..Default::default() }, ..Default::default() },
            "inputs.theta_off_deg",
        ),
        (
            ExternalInputs { srm: SrmInputs { current_limit: Some(-1.0), ..Default::default() }, ..Default::default() },
            "inputs.current_limit",
        ),
    ] {
        let e = st.set_inputs(inputs).unwrap_err().to_string();
        assert!(e.contains(field), "{e}");
        assert_eq!(st.inputs(), &ExternalInputs::default());
    }
}

/// The slip PID of the brake written here, outside the library, with the built-in's gains
/// and sample period, closes the loop through the `external` brake input, and the stop is the
/// built-in ABS's stop.
#[test]
fn an_external_pid_closes_the_brake_loop_like_the_built_in_one() {
    let builtin = resolve(&[]);
    let expected = builtin.build().unwrap().run(&mut NoRecorder).unwrap();
    let BrakeControllerSpec::AbsPid(p) = builtin.brake.controller else { panic!("the default brake is the ABS") };
    let target = builtin.abs_target().unwrap();
    let mut scenario = builtin.scenario().clone();
    scenario.brake.controller = BrakeControllerSpec::External;
    let sim = scenario.build().unwrap();
    let (r_e, v_min) = (scenario.quarter_car.r_e, scenario.tire.slip_v_min);

    /// Eq. (17) in incremental form with the onset pre-fill, the gain roll-off and the hand-over
    /// (docs/MODEL.md §6).
    struct Pid {
        p: SlipPidParams,
        target: f64,
        t_max: f64,
        prefill: f64,
        prev: f64,
        deriv: f64,
        k: u64,
        out: f64,
    }
    impl Pid {
        fn sample(&mut self, slip: f64, v: f64) -> f64 {
            if v < self.p.handover_speed {
                return self.out;
            }
            let ts = self.p.sample_period;
            let e = slip - self.target;
            if self.k == 0 {
                (self.out, self.prev) = (-self.prefill.min(self.t_max), e);
            }
            let de = if self.k > 0 { (e - self.prev) / ts } else { 0.0 };
            let deriv = self.deriv + ts / (self.p.derivative_filter + ts) * (de - self.deriv);
            let g = if v < self.p.gain_rolloff_speed { v / self.p.gain_rolloff_speed } else { 1.0 };
            let inc = g * (self.p.kp * (e - self.prev) + self.p.ki * ts * e + self.p.kd * (deriv - self.deriv));
            self.out = (self.out + inc).clamp(-self.t_max, 0.0);
            (self.prev, self.deriv) = (e, deriv);
            let pulse = if (self.k as f64) * ts < self.p.prefill_boost_s - 0.5 * ts { -self.prefill } else { 0.0 };
            self.k += 1;
            (self.out + pulse).clamp(-self.t_max, 0.0)
        }
    }
    // The feed-forward torque that holds the target slip at the static load.
    let prefill = p.prefill * builtin.friction().mu(target, 0.0) * sim.corners()[0].static_load() * r_e;
    let mut pid = Pid { p, target, t_max: scenario.brake.actuator.torque_max, prefill, prev: 0.0, deriv: 0.0, k: 0, out: 0.0 };
    let mut st = sim.start();
    st.advance_to(0.0, &mut NoRecorder).unwrap();
    let mut k = 0u64;
    while !st.done() {
        let s = st.state();
        let (v, omega) = (s.body.v, s.corner().omega);
        let cmd = pid.sample(slip_ratio(v, omega * r_e, v_min), v);
        st.set_inputs(ExternalInputs { brake_torque_cmd: cmd, ..Default::default() }).unwrap();
        k += 1;
        st.advance_to(k as f64 * p.sample_period, &mut NoRecorder).unwrap();
    }
    let got = st.finish(&mut NoRecorder);
    assert_eq!(got.stop, StopReason::Stopped);
    for (name, a, b) in [
        ("distance", got.metrics.vehicle.braking_distance_m.unwrap(), expected.metrics.vehicle.braking_distance_m.unwrap()),
        ("duration", got.metrics.vehicle.braking_duration_s.unwrap(), expected.metrics.vehicle.braking_duration_s.unwrap()),
        ("hydraulic energy", got.metrics.corner().hydraulic_brake_energy_j, expected.metrics.corner().hydraulic_brake_energy_j),
    ] {
        assert!((a / b - 1.0).abs() < 1e-9, "{name}: external {a} vs built-in {b}");
    }
    // Without the loop closed (no command) the car barely slows: the input really brakes.
    let mut idle = sim.start();
    idle.advance_to(0.5, &mut NoRecorder).unwrap();
    assert!(idle.state().body.v > 0.9 * 40.0 / 3.6, "{}", idle.state().body.v);
}

/// The chopper overrides act between steps: a lower current limit lowers the peak current and
/// the motor's braking torque.
#[test]
fn chopper_overrides_change_the_motor_between_steps() {
    let sim = resolve(&[]).build().unwrap();
    let run = |limit: Option<f64>| {
        let mut st = sim.start();
        st.set_inputs(ExternalInputs { srm: SrmInputs { current_limit: limit, ..Default::default() }, ..Default::default() }).unwrap();
        while !st.done() {
            st.step(&mut NoRecorder).unwrap();
        }
        st.finish(&mut NoRecorder).metrics
    };
    let (base, low) = (run(None), run(Some(12.0)));
    assert!(
        base.corner().peak_phase_current_a.unwrap() > 22.0 && low.corner().peak_phase_current_a.unwrap() < 13.0,
        "{:?} {:?}",
        base.corner().peak_phase_current_a,
        low.corner().peak_phase_current_a
    );
    assert!(low.corner().motor_torque_mean_n_m > base.corner().motor_torque_mean_n_m, "less braking torque (negative brakes)");
}

/// An external road: the corner follows a 10 mm step in the road height set between steps, to
/// static equilibrium over it.
#[test]
fn an_external_road_height_drives_the_corner() {
    let mut scenario = resolve(&[]).scenario().clone();
    scenario.road.profile = ProfileSpec::External;
    scenario.manoeuvre = Manoeuvre::Cruise { speed_kmh: 40.0, duration_s: Some(3.0), distance_m: None, lead_in_s: 0.0 };
    let sim = scenario.build().unwrap();
    assert!(matches!(sim.plan().window, Window::Cruise { .. }));
    let mut st = sim.start();
    st.set_inputs(ExternalInputs { road_z: 0.01, ..Default::default() }).unwrap();
    st.advance_to(2.5, &mut NoRecorder).unwrap();
    let s = st.sample();
    assert_eq!(s.corner().outputs.road_z, 0.01);
    for name in ["z_b", "z_sa", "z_wa"] {
        let z = st.channel(name).unwrap();
        assert!((z - 0.01).abs() < 2e-4, "{name} = {z}");
    }
}

/// A sweep from Rust: the grid × seeds, each case's metrics equal to the same scenario run on
/// its own, and a second invocation reads every record back.
#[test]
fn a_sweep_from_rust_equals_its_cases_run_alone() {
    let dir = tempfile::tempdir().unwrap();
    let spec: SweepFile = toml::from_str(
        "seeds = [1, 2]\n[set]\n\"road.profile.class\" = \"C\"\n\"manoeuvre.lead_in_s\" = 0.5\n[grid]\n\"manoeuvre.speed_kmh\" = [20.0, 30.0]\n",
    )
    .unwrap();
    let report = run_sweep(&spec, &Source::Default, "t", dir.path(), &SweepOptions { jobs: Some(2), shard: None }, &|_, _| true).unwrap();
    assert_eq!((report.cases.len(), report.failed(), report.computed()), (4, 0, 4));
    for (case, result) in report.cases.iter().zip(&report.results) {
        let alone = scenario_file::resolve(&Source::Default, &case.overrides).unwrap().build().unwrap().run(&mut NoRecorder).unwrap();
        assert_eq!(result.metrics.as_ref(), Some(&alone.metrics), "{}", case.id());
    }
    let again = run_sweep(&spec, &Source::Default, "t", dir.path(), &SweepOptions { jobs: Some(1), shard: None }, &|_, _| true).unwrap();
    assert_eq!(again.computed(), 0);
    // The records read back are the computed ones, every metric to the bit.
    for (kept, computed) in again.results.iter().zip(&report.results) {
        assert_eq!(
            (&kept.status, &kept.metrics, &kept.seed, &kept.warnings),
            (&computed.status, &computed.metrics, &computed.seed, &computed.warnings)
        );
    }
    assert_eq!(std::fs::read_to_string(dir.path().join("results.csv")).unwrap().lines().count(), 5);
}

/// Every preset reproduces the metrics recorded before the library boundary was drawn, to the
/// last bit (`tests/baseline/README.md`), with the reference integrator (the records predate
/// the multirate one) and the ABS onset pre-fill (added since) off; metrics added later are
/// checked elsewhere.
#[test]
fn recorded_metrics_of_every_preset_are_reproduced_bit_for_bit() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/baseline");
    // The machine presets came after the records (srm-8-6 is the default's machine, checked
    // against the default in the motor tests; map-default against the SRM in tests/map.rs; the
    // Magic Formula presets by their golden records, tests/golden.rs).
    let added_since = ["srm-6-4", "srm-8-6", "srm-10-8", "srm-12-8", "traction-8-6", "map-default", "mf-dry-asphalt", "mf-wet-asphalt"];
    for preset in PRESETS.iter().filter(|p| !added_since.contains(&p.name)) {
        let text = std::fs::read_to_string(dir.join(format!("{}.json", preset.name))).unwrap();
        let recorded: serde_json::Value = serde_json::from_str(&text).unwrap();
        // The records predate the ABS onset pre-fill and the 0.5 m/s hand-over: without them the
        // model is the recorded one.
        let before_prefill = [
            Override::new("brake.controller.prefill", 0.0),
            Override::new("brake.controller.prefill_boost_s", 0.0),
            Override::new("brake.controller.handover_speed", 0.3),
        ];
        let source = Source::Preset(preset.name.into());
        let mut overrides: Vec<Override> = match scenario_file::load(&source, &[]).unwrap().brake.controller {
            BrakeControllerSpec::AbsPid(_) => before_prefill.to_vec(),
            _ => Vec::new(),
        };
        overrides.push(Override::new("simulation.integrator", "reference"));
        // The records predate the drive: a cruise then ran with the motor idle.
        overrides.push(Override::new("motor.mode", "idle"));
        let outcome = scenario_file::resolve(&source, &overrides).unwrap().build().unwrap().run(&mut NoRecorder).unwrap();
        let now = serde_json::to_value(&outcome.metrics).unwrap();
        // Every recorded metric, to the last bit (metrics added since are not in the record).
        for (name, value) in recorded["metrics"].as_object().unwrap() {
            assert_eq!(&now[name], value, "preset {}: {name}", preset.name);
        }
    }
}

/// Regressions: results that must not pass as valid are flagged. A static ε_x of 0.9
/// makes the `paper` path's F_ul outweigh the brake, and the "stopping" car speeds up; soft
/// chopping lets a braking current run far past the fitted flux range. The default stop, and
/// the paper's ε_x = 0.4, are not flagged.
#[test]
fn implausible_results_are_flagged() {
    use iwmsim::core::metrics::Warning;
    let run = |sets: &[(&str, toml::Value)]| resolve(sets).build().unwrap().run(&mut NoRecorder).unwrap();
    let o = run(&[("motor.eccentricity.static_x", 0.9.into()), ("simulation.t_max", 3.0.into())]);
    match o.warnings.as_slice() {
        [Warning::AcceleratedUnderBraking { v0, peak_speed, uemf_work, .. }] => {
            assert!(*peak_speed > 1.2 * v0 && *uemf_work > 0.0, "{peak_speed} {uemf_work}");
            assert_eq!(*uemf_work, o.metrics.corner().uemf_longitudinal_work_j);
        }
        w => panic!("{w:?}"),
    }
    let o = run(&[("motor.control.mode", "soft".into())]);
    assert!(
        matches!(o.warnings.as_slice(), [Warning::CurrentBeyondFit { peak_current, fitted_max }] if *peak_current > 40.0 && *fitted_max == 30.0),
        "{:?}",
        o.warnings
    );
    assert!(run(&[]).warnings.is_empty());
    let o = run(&[("motor.eccentricity.static_x", 0.4.into())]);
    assert!(o.warnings.is_empty(), "{:?}", o.warnings);
    assert!(o.metrics.corner().uemf_longitudinal_work_j > 0.0, "the paper path's work is reported");
    let none = run(&[("motor.eccentricity.static_x", 0.4.into()), ("motor.longitudinal_uemf", "none".into())]);
    assert_eq!(none.metrics.corner().uemf_longitudinal_work_j, 0.0, "an internal force does no work on the vehicle");
}

/// The multirate integrator reproduces the reference on every headline metric of every study
/// case within max(1e-4 relative, 2 × the reference's floor) (docs/MODEL.md §8). Two cases are
/// the exceptions the study documents: DVAS with soft chopping at 80 km/h on its UEMF RMS, where
/// no chopper decision moves when the current limit moves by ±1e-5 A (floor 0) but one does at
/// +1e-4 A, and the traditional driven cruise on its UEMF peak, a driven window that no move of
/// the current limit reaches (floor 0) and whose reference peak moves at ±1e-6 km/h of the
/// initial speed; there the difference must stay within twice that wider change. Each exception
/// is still needed (its metric is beyond the strict tolerance): were it not, it should be
/// removed.
#[test]
fn multirate_reproduces_the_reference_on_every_study_case() {
    use iwmsim::accuracy::Verdict;
    let results = iwmsim::accuracy::study(&[]).unwrap();
    assert_eq!(results.len(), iwmsim::accuracy::study_cases().len());
    let excepted: Vec<_> = results.iter().filter(|(c, _)| c.known_exception.is_some()).map(|(c, _)| c.name).collect();
    assert_eq!(excepted, ["DVAS, soft chopping, 80 km/h", "driven cruise, traditional, ISO-A, 40 km/h"]);
    for (case, cmp) in &results {
        assert!(!cmp.metrics.is_empty(), "{}", case.name);
        let expected = if case.known_exception.is_some() { Verdict::KnownException } else { Verdict::Pass };
        assert_eq!(case.judge(cmp.clone()).verdict, expected, "{}", case.name);
        for m in &cmp.metrics {
            let known = case.known_exception == Some(m.metric);
            if known {
                assert!(!m.pass && m.difference <= 2.0 * m.wide_floor, "{}: {m:?}", case.name);
            } else {
                assert!(
                    m.pass,
                    "{}: {} differs by {:e} (tolerance {:e}, floor {:e})",
                    case.name, m.metric, m.difference, m.tolerance, m.floor
                );
            }
        }
    }
}

/// The multirate integrator steps on its macro grid: a time off it is refused, a run stepped to
/// the end equals `run` bit for bit, and the step count is in fine steps of dt.
#[test]
fn multirate_stepper_uses_the_macro_grid() {
    let sim = scenario_file::resolve(&Source::Default, &[Override::new("manoeuvre.lead_in_s", 0.0)]).unwrap().build().unwrap();
    let mut st = sim.start();
    assert!((st.next_step_size() - 1e-4).abs() < 1e-15);
    assert!(st.advance_to(5e-5, &mut NoRecorder).is_err(), "5e-5 s is not on the 100 us grid");
    st.advance_to(2e-4, &mut NoRecorder).unwrap();
    assert_eq!(st.steps(), 20);
    while !st.done() {
        st.step(&mut NoRecorder).unwrap();
    }
    let stepped = st.finish(&mut NoRecorder);
    let whole = sim.run(&mut NoRecorder).unwrap();
    assert_eq!(stepped.metrics, whole.metrics);
    assert_eq!(stepped.steps, whole.steps);
}

/// An air-gap closure is an event both integrators find at the same instant, within one fine
/// step: a UEMF four times the paper's (run anyway) closes the gap within 14 ms of the onset.
#[test]
fn air_gap_closure_is_found_at_the_same_instant_by_both_integrators() {
    let closure = |integrator: &str| {
        let overrides = [
            Override::new("motor.srm.uemf_scale", 4.0),
            Override::new("motor.allow_unstable", true),
            Override::new("simulation.integrator", integrator),
        ];
        let sim = scenario_file::resolve(&Source::Default, &overrides).unwrap().build().unwrap();
        match sim.run(&mut NoRecorder) {
            Err(iwmsim::core::Error::AirGapClosed { t, axis, .. }) => (t, axis),
            other => panic!("{integrator}: expected the air gap to close, got {other:?}"),
        }
    };
    let (t_ref, axis_ref) = closure("reference");
    let (t_mr, axis_mr) = closure("multirate");
    assert_eq!(axis_ref, axis_mr);
    assert!((t_ref - t_mr).abs() <= 1.5e-5, "reference {t_ref} s, multirate {t_mr} s");
    assert!(t_ref > 0.0 && t_ref < 0.05, "{t_ref}");
}

/// A stepped run finished early (as the FMU does for its metrics at each communication step)
/// reports every sub-step up to that instant. The multirate integrator adds a macro step's
/// per-sub-step metrics during the next one, so its last macro step's are added by `finish`.
/// Without them the metrics at 0.3 s lack the last 5 of 30 000 sub-steps: the mean motor torque
/// then differs from the reference integrator's by 1.5·10⁻⁴ and the longitudinal UEMF's RMS by
/// 2.4·10⁻⁵ (measured with that addition left out), against 1.9·10⁻⁶ and 9·10⁻⁷ with it.
#[test]
fn a_stepped_run_finished_early_counts_every_sub_step() {
    let early = |integrator: &str| {
        let sim = resolve(&[
            ("manoeuvre.speed_kmh", 80.0.into()),
            ("manoeuvre.lead_in_s", 0.0.into()),
            ("motor.eccentricity.static_x", 0.4.into()),
            ("simulation.integrator", integrator.into()),
        ])
        .build()
        .unwrap();
        let mut st = sim.start();
        st.advance_to(0.3, &mut NoRecorder).unwrap();
        assert!(!st.done());
        st.clone().finish(&mut NoRecorder).metrics
    };
    let (fast, reference) = (early("multirate"), early("reference"));
    let rel = |a: f64, b: f64| ((a - b) / b).abs();
    let torque = rel(fast.corner().motor_torque_mean_n_m, reference.corner().motor_torque_mean_n_m);
    let uemf_y = rel(fast.corner().uemf_vertical_rms_n, reference.corner().uemf_vertical_rms_n);
    let uemf_x = rel(fast.corner().uemf_longitudinal_rms_n, reference.corner().uemf_longitudinal_rms_n);
    assert!(torque < 2e-5 && uemf_y < 2e-5 && uemf_x < 2e-5, "relative differences: torque {torque:e}, F_uv {uemf_y:e}, F_ul {uemf_x:e}");
}

/// `stability --mode drive` analyses the drive's chopping: the driven cruise's mean UEMF stiffness
/// (0.27 of the bearing's at 60 km/h, against 0.14 under braking chopping) moves the principal band
/// from 64.5–66.5 km/h (braking) down over 60 km/h, so the README's old 60 km/h driven cruise sits
/// in it; `check`'s test (`driven_cruise_in_band`) says so at 60 km/h and not at 50 km/h. `auto`
/// on a driven cruise is `drive`, on the braking default `braking`.
#[test]
fn the_drive_s_chopping_has_its_own_band_and_a_cruise_in_it_is_caught() {
    use iwmsim::stability::{Mode, driven_cruise_in_band, scan_with};
    let base = resolve(&[]);
    let range = (55.0, 70.0, 0.5);
    let braking = scan_with(&base, range, Mode::Braking).unwrap();
    let drive = scan_with(&base, range, Mode::Drive).unwrap();
    let band_of = |s: &iwmsim::stability::StabilityScan| s.bands.iter().map(|b| (b.0, b.1)).collect::<Vec<_>>();
    assert!(band_of(&braking).iter().all(|&(a, b)| !(a..=b).contains(&60.0)), "braking: {:?}", band_of(&braking));
    assert!(band_of(&braking).iter().any(|&(a, b)| (a..=b).contains(&65.0)), "braking: {:?}", band_of(&braking));
    assert!(band_of(&drive).iter().any(|&(a, b)| (a..=b).contains(&60.0)), "drive: {:?}", band_of(&drive));
    let ratio_at =
        |s: &iwmsim::stability::StabilityScan, v: f64| s.results[s.speeds_kmh.iter().position(|&x| x == v).unwrap()].mean_stiffness_ratio;
    let (kb, kd) = (ratio_at(&braking, 60.0), ratio_at(&drive, 60.0));
    assert!(kb > 0.1 && kb < 0.2 && kd > 0.22 && kd < 0.32, "mean stiffness ratios: braking {kb}, drive {kd}");
    assert_eq!(scan_with(&base, range, Mode::Auto).unwrap().bands, braking.bands, "auto on a braking scenario");
    let cruise =
        |v: f64| resolve(&[("manoeuvre.kind", "cruise".into()), ("manoeuvre.speed_kmh", v.into()), ("manoeuvre.duration_s", 2.0.into())]);
    assert_eq!(scan_with(&cruise(60.0), range, Mode::Auto).unwrap().bands, drive.bands, "auto on a driven cruise");
    let f = driven_cruise_in_band(&cruise(60.0)).unwrap().expect("60 km/h is in the drive's band");
    assert!(f.growth_rate > 1.0, "{}", f.growth_rate);
    assert!(driven_cruise_in_band(&cruise(50.0)).unwrap().is_none());
    assert!(driven_cruise_in_band(&base).unwrap().is_none(), "a braking stop is not a cruise");
}

/// The vehicle study (`iwmsim vehicle-study`), quick with one seed: both tables have a row for
/// every configuration, a value is the direct run's to the bit, the predictions have the signs
/// the mechanics give (docs/VALIDATION.md §8–§9), a run that closes its air gap is reported by
/// name, and the folder is guarded: other settings are refused without `force`, a bad setting
/// is refused by name before anything is written.
#[test]
fn the_vehicle_study_writes_its_predictions() {
    use iwmsim::paper::vehicle::{VehicleStudy, run};
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("vs");
    let mut study = VehicleStudy::quick();
    study.seeds = 1;
    let report = run(&out, &study, None, false, &|_, _| true).unwrap();
    // Load transfer: 2 structures × 2 surfaces × (a quarter car + 2 half-car corners); the
    // eccentric motor: the DVAS's 4 cases and the traditional's 2 on each of 2 surfaces.
    assert_eq!(report.runs, 2 * 2 * 2 + 2 * (4 + 2));
    // Each line's fields, a quoted field's commas and doubled quotes kept.
    let fields = |line: &str| -> Vec<String> {
        let (mut out, mut cur, mut quoted) = (Vec::new(), String::new(), false);
        let mut chars = line.chars().peekable();
        while let Some(ch) = chars.next() {
            match (ch, quoted) {
                ('"', true) if chars.peek() == Some(&'"') => cur.push(chars.next().unwrap()),
                ('"', _) => quoted = !quoted,
                (',', false) => out.push(std::mem::take(&mut cur)),
                _ => cur.push(ch),
            }
        }
        out.push(cur);
        out
    };
    let table =
        |name: &str| -> Vec<Vec<String>> { std::fs::read_to_string(out.join("tables").join(name)).unwrap().lines().map(fields).collect() };
    let (transfer, yaw) = (table("load_transfer.csv"), table("eccentric_motor.csv"));
    assert_eq!((transfer.len() - 1, yaw.len() - 1), (12, 12));
    let col = |t: &[Vec<String>], name: &str| t[0].iter().position(|h| h == name).unwrap_or_else(|| panic!("{name}: {:?}", t[0]));
    let row = |t: &'_ [Vec<String>], key: &[&str]| -> Vec<String> {
        t.iter().find(|r| r.iter().zip(key).all(|(a, b)| a == b)).unwrap_or_else(|| panic!("{key:?}")).clone()
    };
    let num = |s: &str| s.parse::<f64>().unwrap();

    // The DVAS half car's front margin on dry asphalt is the direct run's, to the bit.
    let direct = resolve(&[
        ("suspension.structure", "dvas".into()),
        ("road.surface", "dry_asphalt".into()),
        ("vehicle.kind", "half".into()),
        ("manoeuvre.speed_kmh", 40.0.into()),
        ("seed", 1.into()),
    ])
    .build()
    .unwrap()
    .run(&mut NoRecorder)
    .unwrap();
    let front = row(&transfer, &["dvas", "dry_asphalt", "half", "front"]);
    let margin = num(&front[col(&transfer, "air-gap margin seed1 [mm]")]);
    assert_eq!(margin.to_bits(), (direct.metrics.corners[0].min_air_gap_m.unwrap() * 1e3).to_bits());
    // The front axle does most of the braking; the body dives (pitch nose down is negative).
    assert!(num(&front[col(&transfer, "front brake energy share mean [-]")]) > 0.6);
    assert!(num(&front[col(&transfer, "pitch at peak mean [deg]")]) < -3.0);
    // The traditional half car's air gap closes in the dry stop, and the table says so.
    let closed = row(&transfer, &["traditional", "dry_asphalt", "half", "front"]);
    assert_eq!(closed[col(&transfer, "finished")], "0");
    assert!(closed.last().unwrap().contains("air gap closed"), "{closed:?}");
    assert!(report.failure_summary.as_deref().is_some_and(|s| s.contains("load transfer")), "{:?}", report.failure_summary);

    // One eccentric front left motor yaws the open-loop car to the right, far beyond the healthy
    // car's drift; the driver takes most of the heading back; on split μ the healthy car yaws
    // toward the dry (left) side.
    let heading = |surface: &str, motors: &str, driver: &str| {
        let r = yaw.iter().find(|r| r[0] == "dvas" && r[1] == surface && r[4] == motors && r[5] == driver).unwrap();
        num(&r[col(&yaw, "heading change mean [deg]")])
    };
    let (healthy, eccentric) = (heading("dry asphalt", "healthy", "none"), heading("dry asphalt", "front left ε_x = 0.4", "none"));
    assert!(eccentric < -2.0 && eccentric.abs() > 10.0 * healthy.abs(), "{healthy} {eccentric}");
    assert!(heading("dry asphalt", "front left ε_x = 0.4", "path").abs() < 0.2 * eccentric.abs());
    assert!(heading("split μ", "healthy", "none") > 5.0);

    let index = std::fs::read_to_string(out.join("index.md")).unwrap();
    assert!(index.contains("predictions of the model, not comparisons") && index.contains("| DVAS | split μ | healthy | path |"));
    assert!(out.join("index.html").is_file() && out.join("runs/results.csv").is_file());

    // The same settings again: its own folder, re-used. Other settings: refused without force.
    run(&out, &study, None, false, &|_, _| true).unwrap();
    let mut other = study.clone();
    other.seeds = 2;
    let refused = run(&out, &other, None, false, &|_, _| true).unwrap_err().to_string();
    assert!(refused.contains("--force"), "{refused}");
    // A bad setting is refused by name, before anything is written.
    let mut bad = study.clone();
    bad.eccentricity_x = 1.2;
    let refused = run(&tmp.path().join("bad"), &bad, None, false, &|_, _| true).unwrap_err().to_string();
    assert!(refused.contains("eccentricity = 1.2"), "{refused}");
    assert!(!tmp.path().join("bad").exists());
}

//! Tests of the machine topologies (docs/MODEL.md §11, "Topology"): the shipped 6/4, 8/6, 10/8
//! and 12/8 presets against the scaling rule they are built by, their static characteristics,
//! co-energy consistency, energy balance and UEMF, and the paper's machine unchanged.

#![allow(clippy::field_reassign_with_default)]

use iwmsim_core::motor::srm::*;
use iwmsim_core::*;

mod common;

/// The shipped machine presets: name and file.
const PRESETS: [(&str, &str); 4] = [
    ("srm-6-4", include_str!("../../../scenarios/srm-6-4.toml")),
    ("srm-8-6", include_str!("../../../scenarios/srm-8-6.toml")),
    ("srm-10-8", include_str!("../../../scenarios/srm-10-8.toml")),
    ("srm-12-8", include_str!("../../../scenarios/srm-12-8.toml")),
];

fn preset(name: &str) -> Scenario {
    let text = PRESETS.iter().find(|p| p.0 == name).unwrap().1;
    toml::from_str(text).unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * b.abs().max(1e-300)
}

/// Every preset is the paper's machine rescaled by the rule of docs/MODEL.md §11: flux × 6/N_r,
/// current × 4/m, resistance × m/4, arcs × 6/N_r, the rest the paper's (the 6/4's bearing × 2,
/// its one figure outside the motor).
#[test]
fn presets_are_the_paper_machine_rescaled() {
    let paper = Scenario::default();
    let p = &paper.motor;
    for (name, _) in PRESETS {
        let s = preset(name);
        let t = s.motor.srm.topology("motor.srm").unwrap();
        let (a, b) = (6.0 / t.n_r, 4.0 / t.phases as f64);
        let m = &s.motor;
        for (what, got, want) in [
            ("resistance", m.srm.resistance, p.srm.resistance / b),
            ("dc_voltage", m.srm.dc_voltage, p.srm.dc_voltage),
            ("air_gap", m.srm.air_gap, p.srm.air_gap),
            ("stator_pole_arc_deg", m.srm.stator_pole_arc_deg, p.srm.stator_pole_arc_deg * a),
            ("rotor_pole_arc_deg", m.srm.rotor_pole_arc_deg, p.srm.rotor_pole_arc_deg * a),
            ("uemf_scale", m.srm.uemf_scale, p.srm.uemf_scale),
            ("current_limit", m.control.current_limit, p.control.current_limit * b),
            ("hysteresis_band", m.control.hysteresis_band, p.control.hysteresis_band * b),
            ("cutoff_speed", m.control.cutoff_speed, p.control.cutoff_speed),
        ] {
            assert!(close(got, want, 1e-12), "{name}: {what} = {got}, the rule gives {want}");
        }
        assert_eq!(
            (m.control.theta_on_deg, m.control.theta_off_deg, &m.srm.phase_structure_deg),
            (None, None, &None),
            "{name}: the topology's defaults"
        );
        common::assert_rescaled_flux(name, &m.srm.magnetics, &p.srm.magnetics, a, b);
        let bearing = if name == "srm-6-4" { 2.0 } else { 1.0 };
        assert!(close(s.suspension.traditional.k_sa, bearing * paper.suspension.traditional.k_sa, 1e-12), "{name}: k_sa");
        assert!(close(s.suspension.dvas.k_b, bearing * paper.suspension.dvas.k_b, 1e-12), "{name}: k_b");
    }
}

/// The 8/6 preset is the default machine: its stop is the default stop, bit for bit.
#[test]
fn the_8_6_preset_runs_as_the_default_bit_for_bit() {
    let mut a = preset("srm-8-6");
    let mut b = Scenario::default();
    for s in [&mut a, &mut b] {
        s.manoeuvre = Manoeuvre::EmergencyBraking { speed_kmh: 40.0, lead_in_s: 0.0 };
    }
    let (ra, rb) = (a.build().unwrap().run(&mut NoRecorder).unwrap(), b.build().unwrap().run(&mut NoRecorder).unwrap());
    assert_eq!(format!("{:?}", ra.metrics), format!("{:?}", rb.metrics));
    assert_eq!(ra.final_state, rb.final_state);
}

/// For every preset: the static torque is periodic in the rotor pole pitch 360°/N_r and zero
/// at the unaligned and aligned positions; T = ∂W′/∂θ and ψ = ∂W′/∂i to 1e-6; the m·N_r strokes
/// of a revolution cover it, each phase a stroke behind the one before.
#[test]
fn every_preset_has_a_consistent_static_characteristic() {
    for (name, _) in PRESETS {
        let s = preset(name);
        let t = s.motor.srm.topology("motor.srm").unwrap();
        let m = Magnetics::new(&s.motor.srm.magnetics, t.n_r);
        let (pitch, i_max) = (t.pole_pitch, m.fitted_current_max());
        let mut worst = 0.0f64;
        for k in 1..=12 {
            let i = i_max * k as f64 / 10.0; // past the fit, the tangent continuation
            let (unaligned, aligned) = (m.eval(0.0, i).torque, m.eval(0.5 * pitch, i).torque);
            let scale = m.eval(0.25 * pitch, i).torque.abs();
            assert!(
                unaligned.abs() < 1e-9 * scale && aligned.abs() < 1e-9 * scale,
                "{name}: zero torque at 0 and α_r/2 ({unaligned}, {aligned})"
            );
            for a in 0..40 {
                let th = pitch * (a as f64 + 0.37) / 40.0;
                let (h_th, h_i) = (1e-6 * pitch, 1e-5 * i_max);
                let p = m.eval(th, i);
                let dw_dth = (m.eval(th + h_th, i).coenergy - m.eval(th - h_th, i).coenergy) / (2.0 * h_th);
                let dw_di = (m.eval(th, i + h_i).coenergy - m.eval(th, i - h_i).coenergy) / (2.0 * h_i);
                worst = worst.max((p.torque - dw_dth).abs() / scale.max(1.0)).max((p.psi - dw_di).abs() / p.psi.abs().max(1e-3));
                // Motoring before aligned, braking after it.
                if a > 0 && a < 20 {
                    assert!(p.torque > 0.0, "{name}: motoring at {th} rad");
                } else if a > 20 {
                    assert!(p.torque < 0.0, "{name}: braking at {th} rad");
                }
            }
        }
        assert!(worst < 1e-6, "{name}: co-energy derivatives off by {worst:e}");
        // The machine's torque with every phase at one current repeats every pitch.
        let srm = Srm::new(&s.motor.srm, Eccentricity::default(), LongitudinalUemf::None);
        let cur: [f64; MAX_PHASES] = std::array::from_fn(|k| if k < t.phases { 0.4 * i_max + k as f64 } else { 0.0 });
        let sw = [PhaseSwitch::On; MAX_PHASES];
        for a in 0..30 {
            let th = 0.1 + a as f64 * 0.071;
            let e0 = srm.electrics(th, 10.0, &cur, &sw, &mut [0.0; MAX_PHASES]);
            let e1 = srm.electrics(th + pitch, 10.0, &cur, &sw, &mut [0.0; MAX_PHASES]);
            assert!((e0.torque - e1.torque).abs() < 1e-9 * (1.0 + e0.torque.abs()), "{name}: periodic in 360°/N_r");
            assert!(e0.phase_torque[t.phases..].iter().all(|&x| x == 0.0), "{name}: lanes past the phases stay empty");
        }
        assert!((t.strokes_per_rev() as f64 * t.stroke - std::f64::consts::TAU).abs() < 1e-12, "{name}");
        let angles = t.phase_angles(0.3);
        for k in 1..t.phases {
            let lag = (angles[k - 1] - angles[k]).rem_euclid(pitch);
            assert!((lag - t.stroke).abs() < 1e-12, "{name}: phase {k} a stroke behind");
        }
    }
}

/// A stop of every preset brakes with the paper machine's mean torque (the presets share its
/// rating: within 1 %), closes the motor's energy balance with a static ε_x = 0.4 (bus energy =
/// mechanical work + copper loss + the magnetic energy left at the end, to 1e-3 of the braking
/// work), and without eccentricity has no UEMF.
#[test]
fn every_preset_stops_with_the_papers_torque_and_a_closed_energy_balance() {
    let mut torques = Vec::new();
    for (name, _) in PRESETS {
        let mut s = preset(name);
        s.manoeuvre = Manoeuvre::EmergencyBraking { speed_kmh: 40.0, lead_in_s: 0.0 };
        // The rating, with the default eccentricity (ε_y from the ride only).
        torques.push((name, s.build().unwrap().run(&mut NoRecorder).unwrap().metrics.corner().motor_torque_mean_n_m));
        s.motor.eccentricity.static_x = 0.4;
        let sim = s.build().unwrap();
        let o = sim.run(&mut NoRecorder).unwrap();
        let f = *o.final_state.corner();
        let m = sim.corners()[0].machine().and_then(|m| m.srm()).unwrap();
        let angles = m.topology.phase_angles(f.theta + m.initial_angle);
        let w_mag: f64 = (0..m.topology.phases).map(|k| m.magnetics.eval(angles[k], f.machine[k]).energy(f.machine[k])).sum();
        let residual = f.energy_electrical - f.energy_mechanical - f.energy_copper - w_mag;
        assert!(f.energy_mechanical < -200.0, "{name}: the motor brakes ({} J)", f.energy_mechanical);
        assert!(residual.abs() < 1e-3 * f.energy_mechanical.abs(), "{name}: residual {residual} J of {} J", f.energy_mechanical);
        assert!(o.metrics.corner().uemf_longitudinal_rms_n > 0.0, "{name}: the static ε_x pulls");

        s.motor.eccentricity = Eccentricity { dynamic_y: false, ..Default::default() };
        let o = s.build().unwrap().run(&mut NoRecorder).unwrap();
        assert_eq!(
            (o.metrics.corner().uemf_vertical_rms_n, o.metrics.corner().uemf_longitudinal_rms_n),
            (0.0, 0.0),
            "{name}: no eccentricity, no UEMF"
        );
    }
    let paper = torques.iter().find(|t| t.0 == "srm-8-6").unwrap().1;
    for (name, t) in &torques {
        assert!(close(*t, paper, 0.01), "{name}: mean torque {t} N·m against the 8/6 machine's {paper}");
    }
}

/// The UEMF of the 12/8 machine (two pole pairs per phase) equals the paper's two-fraction form
/// summed over both pairs, and each pair carries half the phase's pull: with both pairs at the
/// same angle it is the one-pair machine's force.
#[test]
fn two_pair_phases_sum_eq_15_16_over_their_pairs() {
    let s = preset("srm-12-8");
    let ecc = Eccentricity { static_x: 0.3, static_y: 0.2, dynamic_y: false, ..Default::default() };
    let m = Srm::new(&s.motor.srm, ecc, LongitudinalUemf::Paper);
    assert_eq!((m.topology.phases, m.topology.pole_pairs), (3, 2));
    let g = [3.0, 1.5, 2.2, 0.0, 0.0, 0.0];
    let (ex, ey) = m.eccentricities(0.0);
    let (f_uv, f_ul) = m.forces(&g, ex, ey);
    let (r_uv, r_ul) = m.uemf(&g, ex, ey);
    assert!(close(f_uv, r_uv, 1e-9) && close(f_ul, r_ul, 1e-9), "{f_uv} {f_ul} vs {r_uv} {r_ul}");
    // Phase 1's pairs at 0° and 90°: the vertical pull is the 0° pair's, the longitudinal the 90°'s.
    let g1 = [3.0, 0.0, 0.0, 0.0, 0.0, 0.0];
    let lg = m.air_gap;
    let (uv, ul) = m.forces(&g1, ex, ey);
    assert!(close(uv, -2.0 * 3.0 * ey / (lg * lg - ey * ey), 1e-9), "{uv}");
    assert!(close(ul, 2.0 * 3.0 * ex / (lg * lg - ex * ex), 1e-9), "{ul}");
    // Both pairs of each phase at one angle: a one-pair machine of twice the pull per pair.
    let mut one = s.motor.srm.clone();
    one.phase_structure_deg = Some(vec![10.0, 10.0, 40.0, 40.0, 70.0, 70.0]);
    let two = Srm::new(&one, ecc, LongitudinalUemf::Paper);
    let mut single = Scenario::default().motor.srm;
    single.stator_poles = 6;
    single.rotor_poles = 4;
    single.phase_structure_deg = Some(vec![10.0, 40.0, 70.0]);
    single.stator_pole_arc_deg = 30.0;
    single.rotor_pole_arc_deg = 34.0;
    let base = Srm::new(&single, ecc, LongitudinalUemf::Paper);
    let g2: [f64; MAX_PHASES] = std::array::from_fn(|k| 2.0 * g[k]);
    let (a, b) = (two.forces(&g, ex, ey), base.forces(&g2, ex, ey));
    assert!(close(a.0, b.0, 1e-12) && close(a.1, b.1, 1e-12), "{a:?} vs {b:?}");
}

/// Bad topologies and angles outside the machine's pitch are refused, naming the field.
#[test]
fn bad_topologies_are_named() {
    for (set, field) in [
        (Box::new(|s: &mut Scenario| s.motor.srm.stator_poles = 7) as Box<dyn Fn(&mut Scenario)>, "motor.srm.stator_poles"),
        (Box::new(|s: &mut Scenario| s.motor.srm.rotor_poles = 8), "motor.srm.rotor_poles"),
        (Box::new(|s: &mut Scenario| s.motor.srm.rotor_poles = 4), "motor.srm.rotor_poles"),
        (Box::new(|s: &mut Scenario| s.motor.srm.phase_structure_deg = Some(vec![0.0, 45.0, 90.0])), "motor.srm.phase_structure_deg"),
        (Box::new(|s: &mut Scenario| s.motor.srm.rotor_pole_arc_deg = 40.0), "motor.srm.rotor_pole_arc_deg"),
        (Box::new(|s: &mut Scenario| s.motor.control.theta_off_deg = Some(61.0)), "motor.control.theta_off_deg"),
        (
            Box::new(|s: &mut Scenario| {
                s.motor.srm.stator_poles = 10;
                s.motor.srm.rotor_poles = 8;
                s.motor.srm.stator_pole_arc_deg = 15.0;
                s.motor.srm.rotor_pole_arc_deg = 17.0;
                s.motor.control.theta_off_deg = Some(60.0); // the 8/6 value, past the 45° pitch
            }),
            "motor.control.theta_off_deg",
        ),
    ] {
        let mut s = Scenario::default();
        set(&mut s);
        let e = s.resolve().unwrap_err().to_string();
        assert!(e.contains(field), "{field}: {e}");
    }
    // Unset, the window scales with the pitch: 21° and 45° for a 10/8 machine.
    let mut s = preset("srm-10-8");
    s.motor.control.theta_on_deg = None;
    let r = s.resolve().unwrap();
    assert_eq!(r.window_deg(), (21.0, 45.0));
    assert_eq!(r.motor.srm.phase_structure_deg.as_deref(), Some(&[0.0, 36.0, 72.0, 108.0, 144.0][..]));
}

/// The 6/4 preset's vertical UEMF in a 40 km/h stop, explained (docs/VALIDATION.md, "Machine
/// topologies"): F_uv = −k_e(t) ε_y(t) but for the nonlinearity of Eq. 15, which is bounded
/// exactly, |F_uv + k_e ε_y| ≤ |k_e ε_y| ε_y²/(l_g² − ε_y²) (cos²β ≤ 1), at every sample; the
/// 6/4 pulls harder than the 8/6 by the rule's k_e ∝ 12/N_r, 1.5× (within 10 %); its bearing,
/// twice as stiff, halves ε_y (within 15 %); so its F_uv RMS lies near 1.5 × 0.5 = 0.75 of the
/// 8/6 machine's, above it by the larger swing of its k_e (three phases, one at β = 0):
/// between 0.6 and 1.1 of the 8/6's.
#[test]
fn the_6_4_uemf_follows_from_its_pull_and_its_bearing() {
    let stats = |name: &str| {
        let mut s = preset(name);
        s.manoeuvre = Manoeuvre::EmergencyBraking { speed_kmh: 40.0, lead_in_s: 0.0 };
        s.simulation.output_interval = 1e-5;
        let sim = s.build().unwrap();
        let mut rec = VecRecorder::default();
        let o = sim.run(&mut rec).unwrap();
        let m = sim.corners()[0].machine().and_then(|m| m.srm()).unwrap();
        let lg2 = m.air_gap * m.air_gap;
        let (mut n, mut ke, mut ey2, mut f2) = (0.0, 0.0, 0.0, 0.0);
        for x in rec.samples.iter().filter(|x| x.t >= 0.0) {
            let k = m.uemf_stiffness(x.corner().state.theta, &x.corner().state.machine);
            let (ey, f) = (x.corner().outputs.motor.eps_y, x.corner().outputs.motor.f_uv);
            n += 1.0;
            ke += k;
            ey2 += ey * ey;
            f2 += f * f;
            let bound = (k * ey).abs() * ey * ey / (lg2 - ey * ey);
            assert!((f + k * ey).abs() <= bound * (1.0 + 1e-6) + 1e-9, "{name} at {} s: F_uv {f} against −k_e ε_y {}", x.t, -k * ey);
        }
        assert!(o.metrics.corner().uemf_vertical_rms_n > 0.0);
        (ke / n, (ey2 / n).sqrt(), (f2 / n).sqrt())
    };
    let (k64, e64, f64_) = stats("srm-6-4");
    let (k86, e86, f86) = stats("srm-8-6");
    assert!((k64 / k86 / 1.5 - 1.0).abs() < 0.1, "pull ratio {}", k64 / k86);
    assert!((e64 / e86 / 0.5 - 1.0).abs() < 0.15, "eccentricity ratio {}", e64 / e86);
    assert!((0.6..1.1).contains(&(f64_ / f86)), "F_uv ratio {}", f64_ / f86);
}

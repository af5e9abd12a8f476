//! Tests of the switched reluctance motor (paper §3) and its coupling: closed forms, invariants
//! and full runs. Every reference value says where it comes from.

#![allow(clippy::field_reassign_with_default)]

use iwmsim_core::analysis::*;
use iwmsim_core::control::*;
use iwmsim_core::integrate::rk4_step;
use iwmsim_core::motor::srm::*;
use iwmsim_core::road::*;
use iwmsim_core::suspension::*;
use iwmsim_core::tire::*;
use iwmsim_core::*;

fn deg(x: f64) -> f64 {
    x.to_radians()
}

fn fourier() -> Magnetics {
    Magnetics::new(&MagneticsSpec::default(), 6.0)
}

/// The four phases of the 8/6 machine in the lanes of a per-phase array (the rest zero).
fn pad<T: Copy + Default>(a: [T; 4]) -> [T; MAX_PHASES] {
    std::array::from_fn(|k| if k < 4 { a[k] } else { T::default() })
}

/// The electrical positions of the 8/6 machine's phases at rotor angle `theta`.
fn phase_angles(theta: f64) -> [f64; MAX_PHASES] {
    Topology::default().phase_angles(theta)
}

/// A table sampled from the Fourier model on 1° × 0.5 A (as a user would bring FEA data).
fn table_from_fourier() -> Magnetics {
    let m = fourier();
    let flux: Vec<Vec<f64>> = (0..=30).map(|j| (0..=80).map(|k| m.eval(deg(j as f64), 0.5 * k as f64).psi).collect()).collect();
    Magnetics::new(&MagneticsSpec::Table { current_max: 40.0, flux }, 6.0)
}

/// A 60 km/h stop with `magnetics` and static eccentricity `static_x`: the outcome and the
/// residual of the motor's energy balance, ∫ΣUi − ∫Tω − ∫Ri² − W_end \[J\].
fn stop_energy_residual(magnetics: MagneticsSpec, static_x: f64) -> (Outcome, f64) {
    let mut s = Scenario::default();
    s.manoeuvre = Manoeuvre::EmergencyBraking { speed_kmh: 60.0, lead_in_s: 0.2 };
    s.motor.eccentricity.static_x = static_x;
    s.motor.srm.magnetics = magnetics;
    let sim = s.build().unwrap();
    let o = sim.run(&mut NoRecorder).unwrap();
    let f = *o.final_state.corner();
    let m = sim.corners()[0].machine().and_then(|m| m.srm()).unwrap();
    let angles = phase_angles(f.theta + m.initial_angle);
    let w_mag: f64 = (0..4).map(|k| m.magnetics.eval(angles[k], f.machine[k]).energy(f.machine[k])).sum();
    let residual = f.energy_electrical - f.energy_mechanical - f.energy_copper - w_mag;
    (o, residual)
}

/// The generic model from its default figures (read off the Fourier model's aligned curve).
fn generic() -> Magnetics {
    Magnetics::new(&generic_spec(), 6.0)
}

fn generic_spec() -> MagneticsSpec {
    toml::from_str::<MagneticsSpec>("kind = \"generic\"").unwrap()
}

fn srm(ecc: Eccentricity) -> Srm {
    Srm::new(&SrmParams::default(), ecc, LongitudinalUemf::Paper)
}

// ---------------------------------------------------------------- magnetics (Eq. 7–13)

/// Eq. (9) at its three defining positions: ψ(0°) = L_u i (unaligned), ψ(15°) = ψ_m(i)
/// (midway), ψ(30°) = ψ_a(i) (aligned), with the docs/MODEL.md §0.2 polynomials evaluated here by hand.
#[test]
fn flux_at_unaligned_midway_and_aligned() {
    let m = fourier();
    let c = [5.932600e-02, -3.838135e-03, 1.578709e-04, -3.537548e-06, 3.311214e-08];
    let d = [2.495373e-02, -9.289215e-04, 2.735912e-05, -4.821426e-07, 3.850686e-09];
    let poly = |k: &[f64], i: f64| k.iter().enumerate().map(|(n, kn)| kn * i.powi(n as i32 + 1)).sum::<f64>();
    for i in [0.5, 5.0, 12.0, 23.0, 29.0] {
        assert!((m.eval(0.0, i).psi - 5e-3 * i).abs() < 1e-12, "unaligned at {i} A");
        assert!((m.eval(deg(15.0), i).psi - poly(&d, i)).abs() < 1e-12, "midway at {i} A");
        assert!((m.eval(deg(30.0), i).psi - poly(&c, i)).abs() < 1e-12, "aligned at {i} A");
    }
    // docs/MODEL.md §0.2: ≈ 0.478 Wb aligned and ≈ 0.305 Wb midway at 23 A.
    assert!((m.eval(deg(30.0), 23.0).psi - 0.478).abs() < 0.005);
    assert!((m.eval(deg(15.0), 23.0).psi - 0.305).abs() < 0.005);
    // Aligned is the maximum of ψ over angle, unaligned the minimum, and ψ is even about both.
    for a in 1..30 {
        let p = m.eval(deg(a as f64), 20.0).psi;
        assert!(p > m.eval(0.0, 20.0).psi && p < m.eval(deg(30.0), 20.0).psi, "{a}°");
        assert!((p - m.eval(deg(60.0 - a as f64), 20.0).psi).abs() < 1e-12, "even about 30° at {a}°");
    }
}

/// The closed-form torque equals a central difference of the co-energy, T = ∂W′/∂θ at constant
/// i (Eq. 12, with the i^{N+1} terms of E10), and ∂W′/∂i = ψ, ∂ψ/∂i and ∂ψ/∂θ equal the
/// differences of ψ, at many (θ, i) for the Fourier model and for a tabulated one.
#[test]
fn torque_is_the_co_energy_derivative() {
    for (name, m) in [("fourier", fourier()), ("table", table_from_fourier()), ("generic", generic())] {
        let (h_th, h_i) = (1e-6, 1e-5);
        let mut worst = [0.0f64; 4];
        for a in 0..60 {
            let th = deg(0.37 + a as f64 * 0.99);
            for k in 1..=16 {
                let i = 2.13 * k as f64; // up to 34.1 A: two points past the 30 A fit (the tangent)
                let p = m.eval(th, i);
                let (pp, pm) = (m.eval(th + h_th, i), m.eval(th - h_th, i));
                let (ip, im) = (m.eval(th, i + h_i), m.eval(th, i - h_i));
                let scale_t = 1.0 + p.torque.abs();
                worst[0] = worst[0].max((p.torque - (pp.coenergy - pm.coenergy) / (2.0 * h_th)).abs() / scale_t);
                worst[1] = worst[1].max((p.psi - (ip.coenergy - im.coenergy) / (2.0 * h_i)).abs());
                worst[2] = worst[2].max((p.dpsi_di - (ip.psi - im.psi) / (2.0 * h_i)).abs());
                worst[3] = worst[3].max((p.dpsi_dtheta - (pp.psi - pm.psi) / (2.0 * h_th)).abs());
            }
        }
        assert!(worst.iter().all(|w| *w < 1e-6), "{name}: worst errors {worst:?}");
    }
}

/// Static torque (Fig. 3c): motoring (positive) from unaligned to aligned, braking (negative)
/// from aligned to the next unaligned position, zero at both.
#[test]
fn static_torque_sign_over_the_pole_pitch() {
    for m in [fourier(), generic()] {
        for i in [5.0, 15.0, 23.0] {
            assert!(m.eval(0.0, i).torque.abs() < 1e-12 && m.eval(deg(30.0), i).torque.abs() < 1e-9);
            for a in 1..30 {
                assert!(m.eval(deg(a as f64), i).torque > 0.0, "{a}° at {i} A");
                assert!(m.eval(deg(30.0 + a as f64), i).torque < 0.0, "{}° at {i} A", 30 + a);
            }
            // Periodic in the rotor pole pitch, 60°.
            for a in [7.0, 22.0, 41.0] {
                let (p, q) = (m.eval(deg(a), i), m.eval(deg(a + 60.0), i));
                assert!((p.torque - q.torque).abs() < 1e-9 * p.torque.abs() && (p.psi - q.psi).abs() < 1e-12);
            }
        }
    }
}

/// The generic model meets its five figures: ψ/i → L_u unaligned and → L_a aligned at low
/// current (the chord over 1 mA, within 1e-4), ∂ψ/∂i → L_s aligned at high current (the
/// exponential has decayed: within 1 % at 3 i_max), and ψ = ψ_max aligned at i_max exactly (to
/// rounding). With the defaults it shares the Fourier model's aligned curve at 0 (slope) and at
/// 30 A (value), and lies within 6 % of it between.
#[test]
fn generic_magnetics_meet_their_figures() {
    let m = generic();
    let (l_u, l_a, l_s, i_max, psi_max) = (5e-3, 5.932600e-02, 7.338313e-03, 30.0, 0.527_183_922);
    let i0 = 1e-3;
    assert!((m.eval(0.0, i0).psi / i0 / l_u - 1.0).abs() < 1e-12, "unaligned");
    assert!((m.eval(deg(30.0), i0).psi / i0 / l_a - 1.0).abs() < 1e-4, "aligned unsaturated");
    assert!((m.eval(deg(30.0), i_max).psi / psi_max - 1.0).abs() < 1e-14, "flux at i_max");
    assert!((m.eval(deg(30.0), 3.0 * i_max).dpsi_di / l_s - 1.0).abs() < 0.01, "saturated slope");
    assert_eq!(m.fitted_current_max(), i_max);
    let f = fourier();
    for k in 1..30 {
        let i = k as f64;
        let (a, b) = (m.eval(deg(30.0), i).psi, f.eval(deg(30.0), i).psi);
        assert!((a / b - 1.0).abs() < 0.06, "{i} A: generic {a} Wb, Fourier {b} Wb");
    }
    // Inconsistent figures are refused, naming the field, the value and the rule.
    let bad = |spec: &str| {
        let s: MagneticsSpec = toml::from_str(spec).unwrap();
        s.validate("motor.srm.magnetics", 6.0).unwrap_err().to_string()
    };
    let e = bad("kind = \"generic\"\nmax_flux = 3.0");
    assert!(e.contains("motor.srm.magnetics.max_flux") && e.contains("secant"), "{e}");
    let e = bad("kind = \"generic\"\nl_unaligned = 0.07");
    assert!(e.contains("motor.srm.magnetics.l_unaligned") && e.contains("below l_aligned"), "{e}");
    generic_spec().validate("motor.srm.magnetics", 6.0).unwrap();
}

/// A stop with the generic model: the motor brakes and its energy balance closes as with the
/// Fourier model (bus = mechanical + copper + stored magnetic energy).
#[test]
fn generic_magnetics_energy_balance_closes_in_a_stop() {
    let (o, residual) = stop_energy_residual(generic_spec(), 0.0);
    let f = *o.final_state.corner();
    assert!(f.energy_mechanical < -500.0, "the motor brakes: {} J", f.energy_mechanical);
    assert!(residual.abs() < 1e-3 * f.energy_mechanical.abs(), "residual {residual} J of {} J", f.energy_mechanical);
    assert!(o.metrics.vehicle.braking_distance_m.is_some_and(|d| d > 10.0));
}

/// A table built from the Fourier model reproduces it between its nodes (1° × 0.5 A grid).
#[test]
fn tabulated_flux_reproduces_the_model_it_was_sampled_from() {
    let (f, t) = (fourier(), table_from_fourier());
    for a in 0..120 {
        let th = deg(0.25 + a as f64 * 0.5);
        for k in 0..30 {
            let i = 0.33 + k as f64 * 0.97;
            let (pf, pt) = (f.eval(th, i), t.eval(th, i));
            assert!((pf.psi - pt.psi).abs() < 5e-4 * pf.psi + 1e-6, "ψ at {a} {k}: {} vs {}", pf.psi, pt.psi);
            assert!((pf.torque - pt.torque).abs() < 0.01 * (1.0 + pf.torque.abs()), "T at {a} {k}: {} vs {}", pf.torque, pt.torque);
        }
    }
}

/// Bad magnetics are refused with the field named: a table whose flux falls with current
/// (negative incremental inductance).
#[test]
fn bad_magnetics_are_refused() {
    let mut s = Scenario::default();
    s.motor.srm.magnetics = MagneticsSpec::Table { current_max: 20.0, flux: vec![vec![0.0, 0.1, 0.05]; 3] };
    match s.build().unwrap_err() {
        Error::InvalidParameter { name, expected, .. } => {
            assert_eq!(name, "motor.srm.magnetics");
            assert!(expected.contains("incremental inductance"), "{expected}");
        }
        e => panic!("{e}"),
    }
    s.motor.srm.magnetics = MagneticsSpec::Table { current_max: 20.0, flux: vec![vec![0.0, 0.1]; 2] };
    assert!(matches!(s.build().unwrap_err(), Error::InvalidParameter { name, .. } if name == "motor.srm.magnetics.flux"));
}

// ---------------------------------------------------------------- electrical dynamics (Eq. 10–11)

/// Locked rotor, constant inductance (a table with ψ = L i at every angle), +V applied: the
/// current is the RL step response i(t) = (V/R)(1 − e^{−Rt/L}) (closed form).
#[test]
fn locked_rotor_rl_step_response() {
    let l = 0.02;
    let flux = vec![(0..=10).map(|k| l * 4.0 * k as f64).collect::<Vec<f64>>(); 4];
    let p = SrmParams { magnetics: MagneticsSpec::Table { current_max: 40.0, flux }, ..Default::default() };
    let m = Srm::new(&p, Eccentricity::default(), LongitudinalUemf::None);
    let (v, r) = (p.dc_voltage, p.resistance);
    let sw = pad([PhaseSwitch::On, PhaseSwitch::Off, PhaseSwitch::Off, PhaseSwitch::Off]);
    let h = 1e-5;
    let mut i = [0.0; MAX_PHASES];
    for n in 1..=20_000 {
        let mut k1 = [0.0; MAX_PHASES];
        m.derivative(0.4, 0.0, &i, &sw, 0.0, &mut k1);
        rk4_step(&mut i, h, &k1, |y, d| {
            m.derivative(0.4, 0.0, y, &sw, 0.0, d);
        });
        if n % 2000 == 0 {
            let t = n as f64 * h;
            let exact = v / r * (1.0 - (-r * t / l).exp());
            assert!((i[0] - exact).abs() < 1e-9 * exact, "t = {t}: {} vs {exact}", i[0]);
        }
    }
    assert_eq!(i[1..], [0.0; MAX_PHASES - 1], "open phases carry no current");
}

/// Current chopping holds each excited phase in its band (±0.5 A around 23 A, widened by the
/// largest change one 10 µs sample can make), never conducts outside \[θ_on, θ_off + tail\],
/// and brakes.
#[test]
fn chopping_keeps_the_current_in_its_band() {
    let m = srm(Eccentricity::default());
    let c = ChoppingParams::default();
    for kmh in [10.0, 40.0, 80.0] {
        let omega = kmh / 3.6 / 0.316;
        let stats = constant_speed_torque(&m, &c, omega, 1e-5, 2, 4, iwmsim_core::Integrator::Reference);
        // Per sample the current can rise by at most V/L_u · T_s (the smallest inductance):
        // 96 V / 5 mH · 10 µs = 0.19 A, plus the back-EMF share at speed (≤ 0.13 A).
        assert!(stats.peak_current <= 23.5 + 0.33, "{kmh} km/h: peak {} A", stats.peak_current);
        assert!(stats.peak_current >= 23.5 - 0.05, "{kmh} km/h: the band is reached ({} A)", stats.peak_current);
        assert!(stats.mean < -10.0, "{kmh} km/h: braking torque {}", stats.mean);
    }
    // In a full run, while braking: once a phase has risen into the band in a conduction
    // window it stays there until θ_off; a phase carries current only in its window or its
    // demagnetisation tail.
    let mut s = Scenario::default();
    s.manoeuvre = Manoeuvre::EmergencyBraking { speed_kmh: 40.0, lead_in_s: 0.1 };
    s.simulation.output_interval = 1e-5;
    s.simulation.t_max = 0.3;
    let mut rec = VecRecorder::default();
    s.build().unwrap().run(&mut rec).unwrap();
    let mut checked = 0;
    let mut reached = [false; 4];
    for x in rec.samples.iter().filter(|x| x.t >= 0.0) {
        let angles = phase_angles(x.corner().state.theta);
        for k in 0..4 {
            let a = angles[k].to_degrees();
            let i = x.corner().state.machine[k];
            if (28.0..59.9).contains(&a) {
                if reached[k] {
                    assert!((22.5 - 0.35..=23.5 + 0.35).contains(&i), "t = {}: phase {k} at {a:.2}° carries {i} A", x.t);
                    checked += 1;
                }
                reached[k] |= i >= 22.5;
            } else {
                reached[k] = false;
            }
            if (12.0..27.0).contains(&a) {
                assert_eq!(i, 0.0, "t = {}: phase {k} conducts at {a:.2}°", x.t);
            }
        }
    }
    assert!(checked > 10_000, "{checked}");
}

/// The motor's energy balance over a full coupled braking run closes: electrical energy in =
/// mechanical work out + copper loss + stored magnetic energy at the end (all integrated by the
/// same RK4 steps; the magnetic energy from the final currents).
#[test]
fn motor_energy_balance_closes() {
    let (o, residual) = stop_energy_residual(MagneticsSpec::default(), 0.4);
    let f = *o.final_state.corner();
    assert!(f.energy_mechanical < -500.0, "the motor brakes: {} J", f.energy_mechanical);
    // Each demagnetisation ends with the current clamped at zero, removing at most
    // ½ L_u (0.19 A)² ≈ 1e-4 J per stroke end; ~100 stroke ends per second per phase.
    assert!(residual.abs() < 1e-3 * f.energy_mechanical.abs(), "residual {residual} J of {} J", f.energy_mechanical);
    let met = &o.metrics;
    assert!(
        (met.corner().motor_braking_energy_j + f.energy_mechanical).abs() < 1e-9 * met.corner().motor_braking_energy_j,
        "window is the whole run here"
    );
    assert!(
        met.corner().recovered_energy_j.unwrap() > 0.5 * met.corner().motor_braking_energy_j
            && met.corner().recovered_energy_j.unwrap() < met.corner().motor_braking_energy_j,
        "regeneration with copper loss"
    );
}

// ---------------------------------------------------------------- UEMF (Eq. 14–16)

/// Without eccentricity there is no UEMF; with it F_uv and F_ul are odd in ε, F_uv always
/// attractive (a negative stiffness: F_uv·ε_y < 0, pulling the bodies further apart, the sign
/// convention of Eq. 1's F_d) and F_ul along ε_x. Checked over angles, currents and ε.
#[test]
fn uemf_is_zero_without_eccentricity_odd_and_attractive() {
    let sw = pad([PhaseSwitch::On; 4]);
    let mut count = 0;
    for a in 0..60 {
        let theta = deg(a as f64 + 0.3);
        for i in [3.0, 12.0, 23.0] {
            let cur = pad([i, 0.7 * i, 0.4 * i, i]);
            let mut d = [0.0; MAX_PHASES];
            let none = Srm::new(&SrmParams::default(), Eccentricity { dynamic_y: false, ..Default::default() }, LongitudinalUemf::Paper);
            let o = none.derivative(theta, 50.0, &cur, &sw, 1e-4, &mut d);
            assert_eq!((o.f_uv, o.f_ul), (0.0, 0.0), "no eccentricity, no force");
            for e in [0.05, 0.2, 0.4, 0.7] {
                let plus = srm(Eccentricity { static_x: e, static_y: e, dynamic_y: false, ..Default::default() })
                    .derivative(theta, 50.0, &cur, &sw, 0.0, &mut d);
                let minus = srm(Eccentricity { static_x: -e, static_y: -e, dynamic_y: false, ..Default::default() })
                    .derivative(theta, 50.0, &cur, &sw, 0.0, &mut d);
                assert!((plus.f_uv + minus.f_uv).abs() <= 1e-9 * plus.f_uv.abs().max(1.0), "F_uv odd");
                assert!((plus.f_ul + minus.f_ul).abs() <= 1e-9 * plus.f_ul.abs().max(1.0), "F_ul odd");
                if plus.torque != 0.0 && plus.phase_torque.iter().zip(angles_overlap(theta)).any(|(t, ov)| *t != 0.0 && ov) {
                    assert!(plus.f_uv < 0.0, "attractive: ε_y > 0 pulls the stator up, the rotor down (F_uv on the rotor < 0)");
                    assert!(plus.f_ul > 0.0, "F_ul along +ε_x");
                    count += 1;
                }
            }
        }
    }
    assert!(count > 300, "{count}");
}

fn angles_overlap(theta: f64) -> [bool; MAX_PHASES] {
    let m = srm(Eccentricity::default());
    phase_angles(theta).map(|a| m.overlap(a) > 0.0)
}

/// The derivative's −2e/(l_g² − e²) form equals the paper's two-fraction form of Eq. (15)–(16).
#[test]
fn uemf_matches_the_two_fraction_form_of_eq_15_16() {
    let ecc = Eccentricity { static_x: 0.4, static_y: 0.1, dynamic_y: true, ..Default::default() };
    let m = srm(ecc);
    let cur = pad([23.0, 11.0, 0.0, 22.0]);
    let sw = pad([PhaseSwitch::On; 4]);
    for a in 0..60 {
        let theta = deg(a as f64 + 0.45);
        let mut d = [0.0; MAX_PHASES];
        let eps_dyn = 1.3e-4;
        let o = m.derivative(theta, 30.0, &cur, &sw, eps_dyn, &mut d);
        let angles = phase_angles(theta);
        // Eq. (14) with |T_k| (E11) and the strength factor k_u, one pole pair per phase.
        let k_u = SrmParams::default().uemf_scale;
        assert_eq!(m.topology.pole_pairs, 1);
        let g: [f64; MAX_PHASES] = std::array::from_fn(|k| k_u * o.phase_torque[k].abs() * m.overlap(angles[k]));
        let (fuv, ful) = m.uemf(&g, 0.4 * 8e-4, 0.1 * 8e-4 + eps_dyn);
        assert!(
            (o.f_uv - fuv).abs() < 1e-9 * (1.0 + fuv.abs()) && (o.f_ul - ful).abs() < 1e-9 * (1.0 + ful.abs()),
            "{a}°: {} {} vs {fuv} {ful}",
            o.f_uv,
            o.f_ul
        );
    }
}

/// Pole overlap δ(θ) from the 21°/23° pole arcs: zero until 8° from unaligned, rising 1:1,
/// the full 21° within 1° of aligned (docs/MODEL.md §0.2).
#[test]
fn pole_overlap_from_the_pole_arcs() {
    let m = srm(Eccentricity::default());
    let od = |a: f64| m.overlap(deg(a)).to_degrees();
    assert!(od(0.0) == 0.0 && od(7.9) == 0.0 && od(52.1) == 0.0);
    assert!((od(10.0) - 2.0).abs() < 1e-9 && (od(20.0) - 12.0).abs() < 1e-9 && (od(45.0) - 7.0).abs() < 1e-9);
    assert!((od(29.5) - 21.0).abs() < 1e-9 && (od(30.0) - 21.0).abs() < 1e-9 && (od(30.9) - 21.0).abs() < 1e-9);
}

/// The static stability check passes the calibrated defaults for both structures, and trips
/// for an oversized motor (twice the UEMF strength at a 30 A limit), naming the bearing and
/// the way out; `allow_unstable` lets it run anyway.
#[test]
fn stability_check_trips_for_an_oversized_motor() {
    for structure in [Structure::Traditional, Structure::Dvas] {
        let mut s = Scenario::default();
        s.suspension.structure = structure;
        let ratio = s.build().unwrap().uemf_stability_ratio().unwrap();
        assert!(ratio > 0.3 && ratio < 0.8, "{structure:?}: {ratio}");
        s.motor.srm.uemf_scale = 1.3;
        s.motor.control.current_limit = 30.0;
        match s.build().unwrap_err() {
            Error::InvalidParameter { name, value, expected, .. } => {
                assert_eq!(name, "motor");
                assert!(
                    value.contains(if structure == Structure::Dvas { "suspension.dvas.k_b" } else { "suspension.traditional.k_sa" }),
                    "{value}"
                );
                assert!(expected.contains("allow_unstable"), "{expected}");
            }
            e => panic!("{e}"),
        }
        s.motor.allow_unstable = true;
        assert!(s.build().unwrap().uemf_stability_ratio().unwrap() >= 1.0);
    }
}

/// Regression: a static vertical offset was left out of the static check, which
/// called static_y = 0.2 stable though every run closed the gap within 50 ms. The offset's
/// static equilibrium now enters it: 0.2 is refused, the refused scenario run anyway closes the
/// gap, and without an offset the ratio is the centred one, unchanged.
#[test]
fn the_static_check_includes_a_static_vertical_offset() {
    let ratio = |y: f64| {
        let mut s = Scenario::default();
        s.motor.eccentricity.static_y = y;
        s.motor.allow_unstable = true;
        s.build().unwrap().uemf_stability_ratio().unwrap()
    };
    let centred = ratio(0.0);
    assert!(centred > 0.4 && centred < 0.7, "{centred}");
    assert!(ratio(0.05) >= centred && ratio(0.1) > ratio(0.05), "the offset lowers the margin");
    assert!(ratio(0.2) > 1.0, "{}", ratio(0.2));
    let mut s = Scenario::default();
    s.motor.eccentricity.static_y = 0.2;
    let e = s.build().unwrap_err().to_string();
    assert!(e.contains("static_y = 0.2") && e.contains("below 1"), "{e}");
    s.motor.allow_unstable = true;
    s.manoeuvre = Manoeuvre::EmergencyBraking { speed_kmh: 40.0, lead_in_s: 0.2 };
    match s.build().unwrap().run(&mut NoRecorder) {
        Err(Error::AirGapClosed { axis: "y", .. }) => {}
        other => panic!("expected the gap to close: {other:?}"),
    }
}

/// The linearised stiffness (2/l_g²) Σ k_u |T_k| δ_k cos² β_k (docs/MODEL.md §0.2) is the slope of
/// the vertical UEMF at ε = 0 (central difference of the full nonlinear force).
#[test]
fn linearised_uemf_stiffness_is_the_force_slope() {
    let cur = pad([23.0, 20.0, 0.0, 23.0]);
    let sw = pad([PhaseSwitch::On; 4]);
    for a in [3.0, 17.0, 33.0, 49.0] {
        let theta = deg(a);
        let m = srm(Eccentricity::default());
        let k = m.uemf_stiffness(theta, &cur);
        let e = 1e-8;
        let f = |eps: f64| m.derivative(theta, 0.0, &cur, &sw, eps, &mut [0.0; MAX_PHASES]).f_uv;
        let slope = (f(e) - f(-e)) / (2.0 * e);
        assert!((slope + k).abs() < 1e-6 * k.max(1.0), "{a}°: slope {slope} vs −{k}");
    }
}

// ---------------------------------------------------------------- full coupled runs

/// The air gap closing is a physical failure, reported loudly: the paper's own UEMF strength
/// (k_u = 1) makes the undamped traditional bearing of Eq. (1) (c_sa = 0) parametrically unstable
/// at 40 km/h (docs/MODEL.md §11, inside the Floquet band 28.5–65 km/h), though the static check
/// passes. Held at 40 km/h with the motor braking, the gap closes.
#[test]
fn an_unstable_bearing_closes_the_air_gap_and_is_reported() {
    let mut s = Scenario::default();
    s.motor.srm.uemf_scale = 1.0;
    s.suspension.traditional.c_sa = 0.0;
    // A constant 40 km/h: the motor excites only while braking, so the window is a braking one
    // whose hydraulic brake is off and whose speed stays in the band for the run's first second.
    s.brake.controller = BrakeControllerSpec::None;
    s.simulation.t_max = 2.0;
    let sim = s.build().unwrap();
    assert!(sim.uemf_stability_ratio().unwrap() < 1.0, "statically stable");
    match sim.run(&mut NoRecorder).unwrap_err() {
        Error::AirGapClosed { corner, axis, air_gap, eccentricity, t } => {
            assert_eq!(corner, "", "the quarter car's message names no corner");
            assert_eq!(axis, "y");
            assert!(eccentricity.abs() >= air_gap && t > 0.0);
        }
        e => panic!("{e}"),
    }
}

/// A large bump closes the 0.8 mm gap of the traditional structure (the 1.4e7 N/m bearing
/// carries the tire's impact); the DVAS, whose stator hangs on its absorber, keeps it open.
#[test]
fn a_large_bump_closes_the_air_gap() {
    let mut s = Scenario::default();
    s.manoeuvre = Manoeuvre::Cruise { speed_kmh: 60.0, duration_s: Some(1.5), distance_m: None, lead_in_s: 0.0 };
    s.road.profile = ProfileSpec::Bump { height: 0.08, length: 0.4, start: 5.0 };
    s.brake.controller = BrakeControllerSpec::None;
    assert!(matches!(s.build().unwrap().run(&mut NoRecorder), Err(Error::AirGapClosed { .. })));
    s.suspension.structure = Structure::Dvas;
    let m = s.build().unwrap().run(&mut NoRecorder).unwrap().metrics;
    assert!(m.corner().min_air_gap_m.unwrap() > 0.0);
}

/// With the calibrated defaults both structures stay stable over 20–80 km/h in all three of
/// the paper's eccentricity cases, and the slip PID keeps tracking λ* with the motor braking.
#[test]
fn both_structures_stable_and_tracking_over_the_paper_speeds() {
    for structure in [Structure::Traditional, Structure::Dvas] {
        for v in [20.0, 50.0, 80.0] {
            for (static_x, dynamic_x) in [(0.0, false), (0.0, true), (0.4, false)] {
                let mut s = Scenario::default();
                s.suspension.structure = structure;
                s.manoeuvre = Manoeuvre::EmergencyBraking { speed_kmh: v, lead_in_s: 0.5 };
                s.motor.eccentricity.static_x = static_x;
                s.motor.eccentricity.dynamic_x = dynamic_x;
                let o = s.build().unwrap().run(&mut NoRecorder).unwrap_or_else(|e| panic!("{structure:?} {v} {static_x} {dynamic_x}: {e}"));
                let m = &o.metrics;
                assert!(m.corner().min_air_gap_m.unwrap() > 0.5 * 8e-4, "{structure:?} {v}: gap {:?}", m.corner().min_air_gap_m);
                assert!(
                    (m.corner().abs_mean_slip.unwrap() - 0.17).abs() < 0.02,
                    "{structure:?} {v}: mean slip {:?}",
                    m.corner().abs_mean_slip
                );
                assert!(m.corner().motor_torque_mean_n_m < -10.0, "the motor brakes: {}", m.corner().motor_torque_mean_n_m);
            }
        }
    }
}

/// Static ε_x lengthens the stop through the `paper` path (E16) and not through `none`;
/// dynamic ε_x (zero mean) barely changes it (paper Figs. 8–9).
#[test]
fn static_eccentricity_lengthens_the_stop_only_through_the_paper_path() {
    let dist = |static_x: f64, dynamic_x: bool, mode: LongitudinalUemf| {
        let mut s = Scenario::default();
        s.manoeuvre = Manoeuvre::EmergencyBraking { speed_kmh: 40.0, lead_in_s: 0.5 };
        s.motor.eccentricity.static_x = static_x;
        s.motor.eccentricity.dynamic_x = dynamic_x;
        s.motor.longitudinal_uemf = mode;
        s.build().unwrap().run(&mut NoRecorder).unwrap().metrics
    };
    let base = dist(0.0, false, LongitudinalUemf::Paper);
    let stat = dist(0.4, false, LongitudinalUemf::Paper);
    let dynx = dist(0.0, true, LongitudinalUemf::Paper);
    let none = dist(0.4, false, LongitudinalUemf::None);
    let s0 = base.vehicle.braking_distance_m.unwrap();
    assert!(stat.vehicle.braking_distance_m.unwrap() > 1.1 * s0, "{:?} vs {s0}", stat.vehicle.braking_distance_m);
    assert!(stat.corner().uemf_longitudinal_mean_n > 500.0, "{}", stat.corner().uemf_longitudinal_mean_n);
    assert!((dynx.vehicle.braking_distance_m.unwrap() / s0 - 1.0).abs() < 0.01, "{:?} vs {s0}", dynx.vehicle.braking_distance_m);
    assert!(dynx.corner().uemf_longitudinal_mean_n.abs() < 0.1 * stat.corner().uemf_longitudinal_mean_n, "zero-mean ε_x(D)");
    assert!((none.vehicle.braking_distance_m.unwrap() / s0 - 1.0).abs() < 0.005, "an internal force does not slow the car");
    assert_eq!(base.corner().uemf_longitudinal_rms_n, 0.0);
}

/// Paper Fig. 5 trends at a low speed (10 km/h; docs/VALIDATION.md shows how they move with
/// speed): the mean braking torque peaks for θ_on near the aligned position (28–30°), and at
/// θ_on = 28° a larger θ_off gives a larger mean braking torque with less ripple.
#[test]
fn fig_5_trends_at_low_speed() {
    let m = srm(Eccentricity::default());
    let omega = 10.0 / 3.6 / 0.316;
    let stats = |on: f64, off: f64| {
        let c = ChoppingParams { theta_on_deg: Some(on), theta_off_deg: Some(off), ..Default::default() };
        constant_speed_torque(&m, &c, omega, 1e-5, 2, 4, iwmsim_core::Integrator::Reference)
    };
    let ons: Vec<f64> = (22..=34).map(|x| x as f64).collect();
    let best = ons.iter().copied().min_by(|a, b| stats(*a, 60.0).mean.total_cmp(&stats(*b, 60.0).mean)).unwrap();
    assert!((27.0..=31.0).contains(&best), "largest braking torque at θ_on = {best}°");
    let (a, b) = (stats(28.0, 52.0), stats(28.0, 60.0));
    assert!(b.mean < a.mean, "θ_off 60° brakes harder: {} vs {}", b.mean, a.mean);
    assert!(b.std < a.std, "with less ripple: {} vs {}", b.std, a.std);
}

/// Disabling the motor leaves the motor-free model: no current, torque, force or energy.
#[test]
fn a_disabled_motor_contributes_nothing() {
    let mut s = Scenario::default();
    s.motor.enabled = false;
    s.motor.eccentricity.static_x = 0.4;
    let sim = s.build().unwrap();
    assert!(sim.corners()[0].machine().is_none() && sim.uemf_stability_ratio().is_none());
    let m = sim.run(&mut NoRecorder).unwrap().metrics;
    assert_eq!(
        (
            m.corner().motor_braking_energy_j,
            m.corner().uemf_vertical_rms_n,
            m.corner().peak_phase_current_a.unwrap(),
            m.corner().min_air_gap_m
        ),
        (0.0, 0.0, 0.0, None)
    );
}

// ---------------------------------------------------------------- Floquet stability

/// Without UEMF (k_u = 0) the vertical system is time-invariant, so the largest Floquet
/// multiplier is max |e^{λ T}| over the eigenvalues λ of its state matrix (closed form; the
/// state matrix from the linear vertical derivative, eigenvalues by nalgebra).
#[test]
fn floquet_without_uemf_is_the_exponential_of_the_state_matrix() {
    for structure in [Structure::Traditional, Structure::Dvas] {
        let mut s = Scenario::default();
        s.suspension.structure = structure;
        s.motor.srm.uemf_scale = 0.0;
        let sim = s.build().unwrap();
        let f = sim.floquet(50.0 / 3.6).unwrap();
        let susp = sim.corners()[0].suspension();
        // The structure's own slots, the first 2 × bodies.
        let m = susp.state_vars().len();
        assert_eq!(m, if structure == Structure::Traditional { 6 } else { 8 });
        let a = nalgebra::DMatrix::from_fn(m, m, |i, j| {
            let mut y = [0.0; VERTICAL_LEN];
            y[j] = 1.0;
            let mut dy = [0.0; VERTICAL_LEN];
            susp.derivative(&y, RoadInput::default(), 0.0, TireLoad::Static, sim.corners()[0].static_load(), &mut dy);
            dy[i]
        });
        let expected = a.complex_eigenvalues().iter().map(|l| (l.re * f.period).exp()).fold(0.0, f64::max);
        assert!((f.multiplier / expected - 1.0).abs() < 1e-7, "{structure:?}: ρ {} vs {expected}", f.multiplier);
        assert!(f.growth_rate < 0.0);
    }
}

/// Gelfand's formula gives the spectral radius of the monodromy matrix (checked against its
/// eigenvalues by nalgebra) in a parametric resonance: the paper's undamped bearing and Eq. (14)
/// strength at 62 km/h, where the full model's braking runs close the gap.
#[test]
fn floquet_finds_the_parametric_resonance_of_the_undamped_bearing() {
    let mut s = Scenario::default();
    s.suspension.traditional.c_sa = 0.0;
    s.motor.srm.uemf_scale = 1.0;
    let sim = s.build().unwrap();
    let f = sim.floquet(62.0 / 3.6).unwrap();
    let m = f.monodromy.len();
    let phi = nalgebra::DMatrix::from_fn(m, m, |i, j| f.monodromy[i][j]);
    let rho = phi.complex_eigenvalues().iter().map(|l| l.norm()).fold(0.0, f64::max);
    assert!((f.multiplier / rho - 1.0).abs() < 1e-6, "Gelfand {} vs eigenvalues {rho}", f.multiplier);
    assert!(f.growth_rate > 10.0, "unstable: growth {} 1/s", f.growth_rate);
    // The defaults (c_sa = 500 N·s/m, k_u = 0.643) are stable there.
    assert!(Scenario::default().build().unwrap().floquet(62.0 / 3.6).unwrap().growth_rate < 0.0);
}

// ---------------------------------------------------------------- the constant-speed engine

/// The multirate current update advances the rotor angle with RK4's own operations on the
/// constant rate, so at every step both integrators see the same angle to the last bit: a turn-on
/// or turn-off edge that falls exactly on a sample (a whole number of steps per period puts it
/// there) is decided alike. 68.5 km/h is such a speed for the Floquet analysis.
#[test]
fn the_constant_speed_engines_see_the_same_angle_to_the_last_bit() {
    let m = srm(Eccentricity::default());
    let omega = 68.5 / 3.6 / 0.316;
    let angles = |integrator: Integrator| {
        let chopper = CurrentChopper::new(ChoppingParams::default(), m.topology, m.initial_angle, 1.0).without_cutoff();
        let mut theta = Vec::new();
        run_constant_speed(&m, chopper, omega, 1e-5, 20_000, 1, integrator, |_, t, _, _| theta.push(t.to_bits()));
        theta
    };
    assert_eq!(angles(Integrator::Multirate), angles(Integrator::Reference));
}

/// The Fig. 5 statistics from the multirate current update against RK4 at 10 and 40 km/h, with
/// the window's criterion (docs/MODEL.md §8): within max(10⁻⁴ |reference|, 2 × floor), the floor
/// being the reference's own change when the current limit moves by ±10⁻⁵ A. The paper's cell
/// (28°/60°), the map's corners and its middle pass it; 23°/58° at 10 km/h is one of the four
/// cells of the 117 that pass only the documented exception (twice the reference's change for
/// ±10⁻⁴ A), as the study `examples/constant_speed_accuracy.rs` prints.
#[test]
fn the_multirate_fig_5_statistics_match_the_reference() {
    let m = srm(Eccentricity::default());
    let stats = |c: &ChoppingParams, omega: f64, integrator: Integrator| {
        let s = constant_speed_torque(&m, c, omega, 1e-5, 2, 4, integrator);
        [s.mean, s.std, s.peak_current]
    };
    let floor = |c: &ChoppingParams, omega: f64, r: &[f64; 3], delta: f64| {
        let mut f = [0.0f64; 3];
        for d in [-delta, delta] {
            let x = stats(&ChoppingParams { current_limit: c.current_limit + d, ..*c }, omega, Integrator::Reference);
            for k in 0..3 {
                f[k] = f[k].max((x[k] - r[k]).abs());
            }
        }
        f
    };
    let cells = [(28.0, 60.0), (22.0, 52.0), (34.0, 60.0), (22.0, 60.0), (34.0, 52.0), (28.0, 56.0)];
    for kmh in [10.0, 40.0] {
        let omega = kmh / 3.6 / 0.316;
        for (on, off) in cells {
            let c = ChoppingParams { theta_on_deg: Some(on), theta_off_deg: Some(off), ..Default::default() };
            let (r, x) = (stats(&c, omega, Integrator::Reference), stats(&c, omega, Integrator::Multirate));
            let f = floor(&c, omega, &r, 1e-5);
            for k in 0..3 {
                let tol = (1e-4 * r[k].abs()).max(2.0 * f[k]);
                assert!((x[k] - r[k]).abs() <= tol, "{kmh} km/h {on}°/{off}° statistic {k}: {} vs {} (tolerance {tol:e})", x[k], r[k]);
            }
        }
    }
    let omega = 10.0 / 3.6 / 0.316;
    let c = ChoppingParams { theta_on_deg: Some(23.0), theta_off_deg: Some(58.0), ..Default::default() };
    let (r, x) = (stats(&c, omega, Integrator::Reference), stats(&c, omega, Integrator::Multirate));
    let (f, wide) = (floor(&c, omega, &r, 1e-5), floor(&c, omega, &r, 1e-4));
    assert!((x[1] - r[1]).abs() > (1e-4 * r[1].abs()).max(2.0 * f[1]), "beyond the strict tolerance");
    for k in 0..3 {
        assert!(
            (x[k] - r[k]).abs() <= (1e-4 * r[k].abs()).max(2.0 * wide[k]),
            "statistic {k}: {} vs {} (±1e-4 A change {:e})",
            x[k],
            r[k],
            wide[k]
        );
    }
}

/// The Floquet analysis with the multirate current update against RK4: the multiplier ρ and
/// the mean and peak stiffness ratios within 10⁻⁴ relative, and the same verdict. 20 km/h is
/// the benchmark's speed, 68.5 km/h one where a window edge falls on a sample, and 62 km/h with
/// the undamped bearing at the Eq. (14) strength a parametric resonance.
#[test]
fn the_multirate_floquet_analysis_matches_the_reference() {
    let sims = |c_sa: Option<f64>| {
        [Integrator::Reference, Integrator::Multirate].map(|integrator| {
            let mut s = Scenario::default();
            if let Some(c) = c_sa {
                s.suspension.traditional.c_sa = c;
                s.motor.srm.uemf_scale = 1.0;
            }
            s.simulation.integrator = integrator;
            s.build().unwrap()
        })
    };
    let (default, resonant) = (sims(None), sims(Some(0.0)));
    for (sims, kmh) in [(&default, 20.0), (&default, 68.5), (&resonant, 62.0)] {
        let [r, m] = sims.each_ref().map(|s| s.floquet(kmh / 3.6).unwrap());
        for (name, a, b) in [
            ("ρ", m.multiplier, r.multiplier),
            ("mean stiffness ratio", m.mean_stiffness_ratio, r.mean_stiffness_ratio),
            ("peak stiffness ratio", m.peak_stiffness_ratio, r.peak_stiffness_ratio),
        ] {
            assert!((a / b - 1.0).abs() < 1e-4, "{kmh} km/h {name}: {a} vs {b}");
        }
        assert_eq!(m.growth_rate > 0.0, r.growth_rate > 0.0, "{kmh} km/h: growth {} vs {}", m.growth_rate, r.growth_rate);
    }
}

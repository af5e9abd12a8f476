//! The linear analysis against independent references: the eigenvalues of M and K written here
//! from paper Eq. (1) and Eq. (3), and long time-domain cruises for the analytic ride RMS.

use iwmsim::core::road::IsoClass;
use iwmsim::linear::{self, IsoBand, Linearised};
use iwmsim::{Override, Source, scenario_file};

fn resolved(sets: &[(&str, toml::Value)]) -> iwmsim::ResolvedScenario {
    let o: Vec<Override> = sets.iter().map(|(p, v)| Override::new(*p, v.clone())).collect();
    scenario_file::resolve(&Source::Default, &o).unwrap()
}

fn lin(structure: &str, extra: &[(&str, toml::Value)]) -> Linearised {
    let mut sets = vec![("suspension.structure", toml::Value::from(structure))];
    sets.extend_from_slice(extra);
    linear::linearise(&resolved(&sets)).unwrap()
}

/// Undamped modes against the generalised eigenvalues of (K, M) written from Eq. (1) and (3) by
/// hand (nalgebra's symmetric solver on M^-1/2 K M^-1/2), and the shapes against K φ = ω² M φ.
#[test]
fn undamped_modes_are_the_eigenvalues_of_m_and_k() {
    use nalgebra::DMatrix;
    let d = iwmsim::Scenario::default();
    let (c, t, v) = (d.quarter_car, d.suspension.traditional, d.suspension.dvas);
    #[rustfmt::skip]
    let cases = [
        ("traditional", vec![c.m_b, t.m_sa, t.m_wa], DMatrix::from_row_slice(3, 3, &[
            c.k_s, -c.k_s, 0.0,
            -c.k_s, c.k_s + t.k_sa, -t.k_sa,
            0.0, -t.k_sa, t.k_sa + c.k_t,
        ]), vec!["suspension.traditional.c_sa"]),
        ("dvas", vec![c.m_b, v.m_s1, v.m_s, v.m_r], DMatrix::from_row_slice(4, 4, &[
            c.k_s, -c.k_s, 0.0, 0.0,
            -c.k_s, c.k_s + c.k_t + v.k_d, -v.k_d, 0.0,
            0.0, -v.k_d, v.k_d + v.k_b, -v.k_b,
            0.0, 0.0, -v.k_b, v.k_b,
        ]), vec!["suspension.dvas.c_d", "suspension.dvas.c_b"]),
    ];
    for (structure, m, k, dampers) in cases {
        let mut sets: Vec<(&str, toml::Value)> = vec![("quarter_car.c_s", 0.0.into())];
        sets.extend(dampers.iter().map(|p| (*p, toml::Value::from(0.0))));
        let l = lin(structure, &sets);
        let modes = linear::modes(&l.model);
        let n = m.len();
        let a = DMatrix::from_fn(n, n, |i, j| k[(i, j)] / (m[i] * m[j]).sqrt());
        let mut reference: Vec<f64> = a.symmetric_eigenvalues().iter().map(|l| l.sqrt() / std::f64::consts::TAU).collect();
        reference.sort_by(f64::total_cmp);
        assert_eq!(modes.len(), n, "{structure}");
        for (mode, f) in modes.iter().zip(&reference) {
            assert!((mode.frequency_hz / f - 1.0).abs() < 1e-9, "{structure}: {} vs {f}", mode.frequency_hz);
            assert!(mode.damping_ratio.abs() < 1e-9);
            // K φ = ω² M φ with the reported real shape.
            let phi: Vec<f64> = mode.shape.iter().map(|s| s.1).collect();
            let w2 = (std::f64::consts::TAU * mode.frequency_hz).powi(2);
            for i in 0..n {
                let kphi: f64 = (0..n).map(|j| k[(i, j)] * phi[j]).sum();
                assert!((kphi - w2 * m[i] * phi[i]).abs() < 1e-6 * k.amax(), "{structure} mode {f} Hz row {i}");
            }
            assert!(phi.contains(&1.0) && phi.iter().all(|x| x.abs() <= 1.0 + 1e-12));
        }
    }
}

/// With damping the modes are the closed-loop poles: every reported eigenvalue makes the
/// dynamic stiffness λ² M + λ C + K singular, and the traditional structure's body bounce has the
/// familiar 1–1.5 Hz, 20–40 % damping of a passenger car.
#[test]
fn damped_modes_are_roots_of_the_dynamic_stiffness() {
    use nalgebra::{Complex, DMatrix};
    for structure in ["traditional", "dvas"] {
        let l = lin(structure, &[]);
        let lm = &l.model;
        let n = lm.bodies();
        for mode in linear::modes(lm) {
            let lam = Complex::new(mode.eigenvalue.0, mode.eigenvalue.1);
            let z = DMatrix::from_fn(n, n, |i, j| lam * lam * if i == j { lm.m[i] } else { 0.0 } + lam * lm.c[i][j] + lm.k[i][j]);
            let scale = (0..n).map(|i| lm.k[i][i]).fold(0.0, f64::max);
            let phi = nalgebra::DVector::from_fn(n, |i, _| Complex::new(mode.components[i].0, mode.components[i].1));
            for i in 0..n {
                assert_eq!(mode.shape[i].1, mode.components[i].0);
                let phase = mode.components[i].1.atan2(mode.components[i].0).to_degrees();
                assert!((mode.phase_deg[i].1 - phase).abs() < 1e-9 || phi[i].norm() < 1e-12);
            }
            let r = (&z * &phi).norm() / (scale * phi.norm());
            assert!(r < 1e-8, "{structure} {mode:?}: residual {r}");
        }
        let body = &linear::modes(lm)[0];
        assert!((1.0..1.5).contains(&body.frequency_hz) && (0.2..0.4).contains(&body.damping_ratio), "{structure} {body:?}");
    }
}

/// The analytic ride RMS against long cruises. A cruise over one full period of the road's
/// harmonic sum, 1/Δn = M/(n2 − n1) = 709.5 m, averages every cross term between harmonics
/// out, so the time-domain mean square is the PSD's midpoint sum of |H|² G Δn; the analytic
/// figure is the band integral. ISO A and B keep the tire on the ground (the linear model).
#[test]
fn analytic_ride_rms_matches_long_cruises_within_one_percent() {
    let period_m = 2000.0 / (2.83 - 0.011);
    for (structure, class, speed) in [("traditional", "A", 60.0), ("dvas", "B", 40.0), ("traditional", "B", 90.0)] {
        let sets: Vec<(&str, toml::Value)> = vec![
            ("suspension.structure", structure.into()),
            ("manoeuvre.kind", "cruise".into()),
            ("manoeuvre.speed_kmh", speed.into()),
            ("manoeuvre.distance_m", period_m.into()),
            ("manoeuvre.lead_in_s", 6.0.into()),
            ("simulation.t_max", 120.0.into()),
            ("road.profile.kind", "iso8608".into()),
            ("road.profile.class", class.into()),
            ("brake.controller.kind", "none".into()),
            ("motor.enabled", false.into()),
            ("seed", 3i64.into()),
        ];
        let r = resolved(&sets);
        let outcome = r.build().unwrap().run(&mut iwmsim::NoRecorder).unwrap();
        let m = &outcome.metrics;
        assert!(m.corner().min_tire_load_n > 0.0, "the tire stayed on the ground");
        let l = linear::linearise(&r).unwrap();
        let band = IsoBand::of(&r, None);
        assert_eq!(band.class, if class == "A" { IsoClass::A } else { IsoClass::B });
        let a = linear::ride_rms(&l.model, &band, iwmsim::core::units::kmh_to_ms(speed));
        for (name, td, an) in
            [("SMA", m.vehicle.sma_rms_m_s2, a.sma_m_s2), ("RS", m.corner().rs_rms_m, a.rs_m), ("TD", m.corner().td_rms_m, a.td_m)]
        {
            let rel = td / an - 1.0;
            eprintln!("{structure} ISO-{class} {speed} km/h {name}: time domain {td:.6e}, analytic {an:.6e}, {rel:+.2e}");
            assert!(rel.abs() < 0.01, "{structure} ISO-{class} {speed} km/h {name}: {td} vs {an}");
        }
    }
}

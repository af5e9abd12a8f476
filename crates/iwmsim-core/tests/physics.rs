//! Physics tests of the core: closed-form cases, physical invariants and full runs.
//! Every reference value says where it comes from.

#![allow(clippy::field_reassign_with_default)]

use iwmsim_core::control::*;
use iwmsim_core::integrate::rk4_step;
use iwmsim_core::motor::MotorMode;
use iwmsim_core::road::*;
use iwmsim_core::suspension::*;
use iwmsim_core::tire::*;
use iwmsim_core::units::*;
use iwmsim_core::*;

fn braking(surface: &str, speed_kmh: f64) -> Scenario {
    let mut s = Scenario::default();
    s.road.surface = surface.into();
    s.manoeuvre = Manoeuvre::EmergencyBraking { speed_kmh, lead_in_s: 0.5 };
    s
}

fn run(s: &Scenario) -> Outcome {
    s.build().expect("valid scenario").run(&mut NoRecorder).expect("run completes")
}

// ---------------------------------------------------------------- friction (paper Table 1)

/// The closed-form peak λ_p = ln(c1 c2 / c3)/c2 is where a dense numerical search finds the
/// maximum of μ(λ), and it matches the λ* column of Table 1 once E1 (rows swapped) is applied.
#[test]
fn burckhardt_peaks_match_closed_form_and_table_1() {
    for s in SURFACES {
        let c = s.coefficients;
        let (mut best_l, mut best_mu) = (0.0, f64::MIN);
        for i in 0..=200_000 {
            let l = i as f64 / 200_000.0;
            if c.mu(l) > best_mu {
                best_mu = c.mu(l);
                best_l = l;
            }
        }
        assert!((c.peak_mu() - best_mu).abs() < 1e-9, "{}", s.name);
        if c.c3 > 0.0 {
            assert!((c.peak_slip() - best_l).abs() < 1e-4, "{}: closed form {} vs search {}", s.name, c.peak_slip(), best_l);
            // Table 1 rounds λ*; the largest differences are wet cobblestone (0.140 vs 0.12) and
            // wet asphalt (0.131 vs 0.12). A swapped row (E1) would be off by 0.24.
            assert!(
                (c.peak_slip() - s.printed_target_slip).abs() < 0.025,
                "{}: λ_p {} vs Table 1 λ* {}",
                s.name,
                c.peak_slip(),
                s.printed_target_slip
            );
        } else {
            // Ice (c3 = 0, E2): monotone, so the maximum on [0, 1] is at λ = 1.
            assert_eq!(c.peak_slip(), 1.0);
            assert!((0..1000).all(|i| c.mu(i as f64 / 1000.0) <= c.mu((i + 1) as f64 / 1000.0)));
        }
    }
    // E1: dry cobblestone is the curve that peaks at 0.40 (hand computation: ln(1.37·6.46/0.67)/6.46 = 0.3995).
    let cobble = surface_preset("dry_cobblestone").unwrap().coefficients;
    assert!((cobble.peak_slip() - 0.3995).abs() < 1e-4);
}

#[test]
fn friction_is_odd_and_zero_at_zero_slip() {
    let c = surface_preset("dry_asphalt").unwrap().coefficients;
    assert_eq!(c.mu(0.0), 0.0);
    for l in [0.01, 0.1, 0.5, 1.0] {
        assert_eq!(c.mu(-l), -c.mu(l));
    }
    assert_eq!(c.mu(2.0), c.mu(1.0), "|λ| clamps to 1");
}

#[test]
fn slip_is_bounded_and_finite_at_standstill() {
    for (v, wr) in [(0.0, 0.0), (0.0, 1.0), (1.0, 0.0), (1e-9, 0.0), (5.0, 4.0), (4.0, 5.0), (0.05, 0.01)] {
        let l = slip_ratio(v, wr, 0.1);
        assert!(l.is_finite() && (-1.0..=1.0).contains(&l), "λ({v}, {wr}) = {l}");
    }
    assert_eq!(slip_ratio(10.0, 8.0, 0.1), 0.2, "paper Eq. (2)");
    assert_eq!(slip_ratio(10.0, 0.0, 0.1), 1.0, "locked wheel");
    assert_eq!(slip_ratio(0.05, 0.0, 0.1), 0.5, "regularised below v_min: 0.05/0.1");
}

// ---------------------------------------------------------------- road (ISO 8608, Eq. 6)

fn iso_road(class: IsoClass, harmonics: usize, grid_step: f64, seed: u64) -> IsoRoad {
    IsoRoad::new(class.geometric_mean(), 2.0, 0.011, 2.83, harmonics, grid_step, seed)
}

/// σ² = G_d(n0)·n0²·(1/n1 − 1/n2) (closed-form integral of the ISO PSD with w = 2) against the
/// harmonic set and against the sample variance of a long generated profile.
#[test]
fn road_variance_matches_iso_integral() {
    let class = IsoClass::C;
    let sigma2 = iso_variance_w2(class.geometric_mean(), 0.011, 2.83);
    let mut road = iso_road(class, 2000, 0.05, 42);
    assert!((road.variance() / sigma2 - 1.0).abs() < 0.01, "harmonic set {} vs {}", road.variance(), sigma2);
    let length = 30_000.0;
    road.ensure(length);
    let h = &road.heights()[..(length / 0.05) as usize];
    let mean = h.iter().sum::<f64>() / h.len() as f64;
    let var = h.iter().map(|q| (q - mean).powi(2)).sum::<f64>() / h.len() as f64;
    assert!((var / sigma2 - 1.0).abs() < 0.05, "sample variance {var} vs {sigma2}");
}

/// The Welch PSD of a generated profile falls with slope −w = −2 and sits at G_d(n0) at n0.
#[test]
fn road_psd_slope_and_level() {
    use realfft::RealFftPlanner;
    let dx = 0.05;
    let seg = 1 << 14; // 819 m per segment → Δn = 0.0012 cycles/m
    let nseg = 24;
    let class = IsoClass::B;
    let mut road = iso_road(class, 2000, dx, 7);
    road.ensure(seg as f64 * dx * nseg as f64 + 10.0);
    let h = road.heights();
    let mut planner = RealFftPlanner::<f64>::new();
    let fft = planner.plan_fft_forward(seg);
    let window: Vec<f64> = (0..seg).map(|i| 0.5 - 0.5 * (std::f64::consts::TAU * i as f64 / seg as f64).cos()).collect();
    let wpow: f64 = window.iter().map(|w| w * w).sum();
    let mut psd = vec![0.0; seg / 2 + 1];
    let mut count = 0;
    for k in 0..(2 * nseg - 1) {
        let start = k * seg / 2;
        let mut buf: Vec<f64> = (0..seg).map(|i| h[start + i] * window[i]).collect();
        let mut spec = fft.make_output_vec();
        fft.process(&mut buf, &mut spec).unwrap();
        for (p, c) in psd.iter_mut().zip(&spec) {
            *p += 2.0 * c.norm_sqr() * dx / wpow; // one-sided PSD [m³]
        }
        count += 1;
    }
    let dn = 1.0 / (seg as f64 * dx);
    let (mut sx, mut sy, mut sxx, mut sxy, mut m) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for (i, p) in psd.iter().enumerate() {
        let n = i as f64 * dn;
        if (0.05..=2.0).contains(&n) {
            let (x, y) = (n.ln(), (p / count as f64).ln());
            sx += x;
            sy += y;
            sxx += x * x;
            sxy += x * y;
            m += 1.0;
        }
    }
    let slope = (m * sxy - sx * sy) / (m * sxx - sx * sx);
    let intercept = (sy - slope * sx) / m;
    assert!((slope + 2.0).abs() < 0.1, "PSD slope {slope}");
    let level = (intercept + slope * N0.ln()).exp();
    assert!((level / class.geometric_mean() - 1.0).abs() < 0.15, "G_d(n0) {level} vs {}", class.geometric_mean());
}

/// Beyond the generated grid a road is never held at its last value: it is the exact harmonic
/// sum, height and slope (the slope against a central difference of the exact height).
#[test]
fn a_road_sampled_beyond_its_generated_grid_is_exact() {
    let mut a = iso_road(IsoClass::C, 500, 0.025, 4);
    a.ensure(10.0);
    let r = Road::Iso(a.clone());
    let covered = (a.heights().len() - 2) as f64 * a.grid_step();
    let mut last = f64::NAN;
    for k in 0..50 {
        let x = covered + 0.5 + 0.37 * k as f64;
        let (q, dq) = r.sample(x);
        assert_eq!(q, a.exact(x), "x = {x}");
        let h = 1e-5;
        let fd = (a.exact(x + h) - a.exact(x - h)) / (2.0 * h);
        assert!((dq - fd).abs() < 1e-6 * (1.0 + fd.abs()), "x = {x}: slope {dq} vs {fd}");
        assert_ne!(q, last, "held at a constant");
        last = q;
    }
}

/// With a road cache a second run on the same road reuses the chunks the first generated (the
/// cache does not grow) and gets the very heights and slopes a fresh generation gives; a road
/// that differs in any parameter is generated anew; a road without the cache keeps nothing.
#[test]
fn shared_road_chunks_are_reused_and_identical_to_fresh_ones() {
    let cache = std::sync::Arc::new(RoadCache::default());
    let fresh = |seed: u64, shared: bool| {
        let mut r = Road::Iso(iso_road(IsoClass::A, 500, 0.025, seed));
        if shared {
            r.share(&cache);
        }
        r.ensure(60.0);
        match r {
            Road::Iso(r) => r,
            _ => unreachable!(),
        }
    };
    let reference = fresh(7, false);
    let chunks = reference.heights().len() / 1024;
    assert!(chunks >= 3, "{chunks}");
    assert!(cache.is_empty());
    let first = fresh(7, true);
    assert_eq!(cache.len(), chunks);
    let second = fresh(7, true);
    assert_eq!(cache.len(), chunks, "the second road reused the first's chunks");
    for r in [&first, &second] {
        assert!(r.heights().iter().zip(reference.heights()).all(|(a, b)| a.to_bits() == b.to_bits()));
        for i in 0..200 {
            let x = 0.2913 * i as f64;
            let (a, b) = (Road::Iso(r.clone()).sample(x), Road::Iso(reference.clone()).sample(x));
            assert!(a.0.to_bits() == b.0.to_bits() && a.1.to_bits() == b.1.to_bits(), "x = {x}");
        }
    }
    let other = fresh(8, true);
    assert_eq!(cache.len(), 2 * chunks, "another seed is another road");
    assert!(other.heights()[1..].iter().zip(&reference.heights()[1..]).all(|(a, b)| a != b));
    // Without the cache nothing is shared or kept.
    let _ = fresh(9, false);
    assert_eq!(cache.len(), 2 * chunks);
}

/// The Hermite-interpolated grid agrees with the exact harmonic sum in height and slope, and lazy
/// chunked generation does not depend on how far ahead the profile was generated.
#[test]
fn road_grid_matches_exact_sum_and_is_chunk_independent() {
    let mut a = iso_road(IsoClass::A, 2000, 0.025, 3);
    a.ensure(260.0);
    let sigma = a.variance().sqrt();
    let r = Road::Iso(a.clone());
    let mut slope_ms = 0.0;
    let mut slope_err = 0.0f64;
    for i in 0..2000 {
        let x = 0.1173 * i as f64;
        let (q, dq) = r.sample(x);
        assert!((q - a.exact(x)).abs() < 1e-4 * sigma, "x = {x}: grid {q} vs exact {}", a.exact(x));
        // Central difference of the exact sum (h = 0.1 mm: truncation ~1e-9 relative).
        let h = 1e-4;
        let exact_slope = (a.exact(x + h) - a.exact(x - h)) / (2.0 * h);
        slope_ms += exact_slope * exact_slope;
        slope_err = slope_err.max((dq - exact_slope).abs());
    }
    let slope_rms = (slope_ms / 2000.0).sqrt();
    assert!(slope_err < 1e-2 * slope_rms, "slope error {slope_err:e} vs RMS slope {slope_rms:e}");
    let mut b = iso_road(IsoClass::A, 2000, 0.025, 3);
    for step in 0..600 {
        b.ensure(0.1 * step as f64);
    }
    let n = b.heights().len().min(a.heights().len());
    assert!(n > 2_000);
    assert_eq!(&a.heights()[..n], &b.heights()[..n], "bitwise identical");
    let c = iso_road(IsoClass::A, 2000, 0.025, 4);
    assert_ne!(a.exact(1.0), c.exact(1.0), "another seed gives another road");
}

// ---------------------------------------------------------------- vertical structures

fn structures() -> [Suspension; 2] {
    let d = Scenario::default();
    [Structure::Traditional, Structure::Dvas].map(|st| Suspension::new(st, d.quarter_car, d.suspension.traditional, d.suspension.dvas))
}

/// Natural frequencies: (a) the crate's Jacobi solver against nalgebra on mass and stiffness
/// matrices written here by hand from Eq. (1) and Eq. (3); (b) the eigenvalues of the numerically
/// linearised, undamped derivative against the same reference.
#[test]
fn natural_frequencies_match_eigen_analysis() {
    use nalgebra::DMatrix;
    let d = Scenario::default();
    let (c, t, v) = (d.quarter_car, d.suspension.traditional, d.suspension.dvas);
    // Traditional, bodies (b, sa, wa), paper Eq. (1).
    let m_t = [c.m_b, t.m_sa, t.m_wa];
    let k_t = DMatrix::from_row_slice(3, 3, &[c.k_s, -c.k_s, 0.0, -c.k_s, c.k_s + t.k_sa, -t.k_sa, 0.0, -t.k_sa, t.k_sa + c.k_t]);
    // DVAS, bodies (b, s1, s, r), paper Eq. (3).
    let m_d = [c.m_b, v.m_s1, v.m_s, v.m_r];
    #[rustfmt::skip]
    let k_d = DMatrix::from_row_slice(4, 4, &[
        c.k_s, -c.k_s, 0.0, 0.0,
        -c.k_s, c.k_s + c.k_t + v.k_d, -v.k_d, 0.0,
        0.0, -v.k_d, v.k_d + v.k_b, -v.k_b,
        0.0, 0.0, -v.k_b, v.k_b,
    ]);
    let reference = |m: &[f64], k: &DMatrix<f64>| {
        let n = m.len();
        let a = DMatrix::from_fn(n, n, |i, j| k[(i, j)] / (m[i] * m[j]).sqrt());
        let mut f: Vec<f64> = a.symmetric_eigenvalues().iter().map(|l| l.sqrt() / std::f64::consts::TAU).collect();
        f.sort_by(f64::total_cmp);
        f
    };
    let refs = [reference(&m_t, &k_t), reference(&m_d, &k_d)];
    for (s, r) in structures().iter().zip(&refs) {
        let f = s.natural_frequencies();
        for (a, b) in f.iter().zip(r) {
            assert!((a / b - 1.0).abs() < 1e-9, "{:?}: {f:?} vs {r:?}", s.structure());
        }
        // Linearise the derivative (dampers off) by central differences: ÿ = −A y.
        let undamped = match *s {
            Suspension::Traditional(mut x) => {
                x.car.c_s = 0.0;
                x.p.c_sa = 0.0;
                Suspension::Traditional(x)
            }
            Suspension::Dvas(mut x) => {
                x.car.c_s = 0.0;
                x.p.c_d = 0.0;
                x.p.c_b = 0.0;
                Suspension::Dvas(x)
            }
        };
        let n = s.bodies();
        let mut a = DMatrix::zeros(n, n);
        for j in 0..n {
            let h = 1e-7;
            let mut acc = [[0.0; VERTICAL_LEN]; 2];
            for (side, sign) in [1.0, -1.0].iter().enumerate() {
                let mut y = [0.0; VERTICAL_LEN];
                y[j] = sign * h;
                undamped.derivative(&y, RoadInput::default(), 0.0, TireLoad::Dynamic, 4000.0, &mut acc[side]);
            }
            for i in 0..n {
                // Slots: the n positions, then the n velocities (their derivatives, the accelerations).
                a[(i, j)] = -(acc[0][n + i] - acc[1][n + i]) / (2.0 * h);
            }
        }
        let mut f: Vec<f64> = a.complex_eigenvalues().iter().map(|l| l.re.sqrt() / std::f64::consts::TAU).collect();
        f.sort_by(f64::total_cmp);
        for (a, b) in f.iter().zip(r) {
            assert!((a / b - 1.0).abs() < 1e-5, "linearised derivative {f:?} vs {r:?}");
        }
    }
    // Body bounce near 1 Hz and the bearing mode near 120 Hz for the traditional structure.
    let f = structures()[0].natural_frequencies();
    assert!((0.8..1.3).contains(&f[0]) && (100.0..140.0).contains(&f[2]), "{f:?}");
}

/// The linear model (M, C, K and the input maps) is the derivative with the tire in contact:
/// for arbitrary states, road inputs and stator–rotor forces (tire damping on, so every term
/// shows), M⁻¹(e_t (k_t z_r + c_t ż_r) + b F_sr − C ẋ − K x) equals the accelerations of
/// `derivative`, and its outputs equal the ride outputs. A linearised UEMF stiffness k_e equals
/// feeding F_sr = −k_e ε_y back.
#[test]
fn linear_model_is_the_derivative_with_the_tire_in_contact() {
    let mut rng = 0x2545_f491_4f6c_dd1du64;
    let mut next = move || {
        rng ^= rng << 13;
        rng ^= rng >> 7;
        rng ^= rng << 17;
        (rng >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    for s in structures() {
        let s = match s {
            Suspension::Traditional(mut x) => {
                x.car.c_t = 150.0;
                Suspension::Traditional(x)
            }
            Suspension::Dvas(mut x) => {
                x.car.c_t = 150.0;
                Suspension::Dvas(x)
            }
        };
        let lm = s.linear_model();
        let n = lm.bodies();
        assert_eq!(n, s.bodies());
        for _ in 0..20 {
            let mut y = [0.0; VERTICAL_LEN];
            for v in y.iter_mut().take(2 * n) {
                *v = 0.01 * next();
            }
            let road = RoadInput { z: 0.01 * next(), vz: 0.1 * next() };
            let (f_sr, k_e) = (200.0 * next(), 3e5 * (next() + 0.5));
            let mut dy = [0.0; VERTICAL_LEN];
            let (out, sprung_accel) = s.derivative(&y, road, f_sr, TireLoad::Static, 4000.0, &mut dy);
            let lk = lm.with_uemf_stiffness(k_e);
            let eps = y[lm.stator_body] - y[lm.rotor_body];
            let mut dy_fb = [0.0; VERTICAL_LEN];
            s.derivative(&y, road, f_sr - k_e * eps, TireLoad::Static, 4000.0, &mut dy_fb);
            for i in 0..n {
                let mut f = if i == lm.tire_body { lm.k_t * road.z + lm.c_t * road.vz } else { 0.0 };
                f += if i == lm.rotor_body {
                    f_sr
                } else if i == lm.stator_body {
                    -f_sr
                } else {
                    0.0
                };
                let mut f_k = f;
                for j in 0..n {
                    f -= lm.c[i][j] * y[n + j] + lm.k[i][j] * y[j];
                    f_k -= lm.c[i][j] * y[n + j] + lk.k[i][j] * y[j];
                }
                let (a, a_k) = (f / lm.m[i], f_k / lm.m[i]);
                assert!((a - dy[n + i]).abs() <= 1e-9 * dy[n + i].abs().max(1.0), "{:?} body {i}: {a} vs {}", s.structure(), dy[n + i]);
                assert!((a_k - dy_fb[n + i]).abs() <= 1e-9 * dy_fb[n + i].abs().max(1.0), "with k_e, body {i}");
                assert_eq!(dy[i], y[n + i]);
                assert!((lm.c[i][0] - lm.c[0][i]).abs() == 0.0 && lm.k[i][0] == lm.k[0][i]);
            }
            assert_eq!(sprung_accel, dy[n]);
            assert_eq!(out.rattle, y[0] - y[lm.rattle_body]);
            assert_eq!(out.tire_deflection, y[lm.tire_body] - road.z);
            assert_eq!(out.stator_rotor_offset, eps);
            // The bearing force on the rotor from the linear model's coupling between the two
            // bodies: −K[r][s] (z_s − z_r) − C[r][s] (ż_s − ż_r), i.e. k_b δ + c_b δ̇.
            let (r, st) = (lm.rotor_body, lm.stator_body);
            let bearing = -lm.k[r][st] * (y[st] - y[r]) - lm.c[r][st] * (y[n + st] - y[n + r]);
            assert!(
                (out.bearing_force - bearing).abs() <= 1e-9 * bearing.abs().max(1.0),
                "{:?}: {} vs {bearing}",
                s.structure(),
                out.bearing_force
            );
            assert!(out.bearing_force != 0.0, "the state has a bearing deflection");
        }
    }
}

/// Static equilibrium is a fixed point: zero derivative, and a flat-road cruise stays at rest.
#[test]
fn static_equilibrium_is_a_fixed_point() {
    for s in structures() {
        let mut dy = [1.0; VERTICAL_LEN];
        let (out, _) = s.derivative(&[0.0; VERTICAL_LEN], RoadInput::default(), 0.0, TireLoad::Dynamic, 4000.0, &mut dy);
        assert!(dy.iter().all(|d| *d == 0.0), "{dy:?}");
        assert_eq!(out.f_z, 4000.0);
    }
    for structure in [Structure::Traditional, Structure::Dvas] {
        let mut sc = Scenario::default();
        sc.suspension.structure = structure;
        sc.road.profile = ProfileSpec::Flat;
        sc.manoeuvre = Manoeuvre::Cruise { speed_kmh: 50.0, duration_s: Some(1.0), distance_m: None, lead_in_s: 0.0 };
        // The speed prescribed (the drive holds it only on average).
        sc.motor.mode = MotorMode::Idle;
        let o = run(&sc);
        assert!(o.final_state.body.z == 0.0 && o.final_state.body.vz == 0.0);
        assert!(o.final_state.corner().vertical.iter().all(|y| *y == 0.0));
        assert_eq!(o.metrics.vehicle.sma_rms_m_s2, 0.0);
        assert!((o.final_state.body.v - 50.0 / 3.6).abs() < 1e-12, "cruise holds the speed");
        assert!((o.metrics.vehicle.window_distance_m - 50.0 / 3.6).abs() < 1e-6);
    }
}

/// The passive vertical system's energy balance closes: stored energy now = stored energy at
/// the start + work done by the road through the tire − energy dissipated by the dampers, with
/// the integrals taken by the trapezoid rule over a bump crossing (lift-off included).
#[test]
fn passive_energy_balance_closes() {
    for s in structures() {
        for load in [TireLoad::Static, TireLoad::Dynamic] {
            let f_z0 = s.total_mass() * G;
            let road = Road::Bump { height: 0.08, length: 0.4, start: 1.0 };
            let v = 15.0;
            let dt = 2e-6;
            let mut y = [0.0; VERTICAL_LEN];
            let power = |y: &[f64; VERTICAL_LEN], t: f64| {
                let (q, dq) = road.sample(v * t);
                let mut dy = [0.0; VERTICAL_LEN];
                let (out, _) = s.derivative(y, RoadInput { z: q, vz: dq * v }, 0.0, load, f_z0, &mut dy);
                let f_t = match load {
                    TireLoad::Static => s.car().k_t * (-out.tire_deflection),
                    TireLoad::Dynamic => out.f_z - f_z0,
                };
                (f_t * dq * v, s.damper_power(y), out.f_z)
            };
            let e0 = s.stored_energy(&y, 0.0, load, f_z0);
            let (mut w_road, mut w_damp, mut min_fz) = (0.0, 0.0, f64::INFINITY);
            let steps = (0.5 / dt) as usize;
            let mut e_peak: f64 = 0.0;
            for k in 0..steps {
                let t = k as f64 * dt;
                let (p0, d0, fz) = power(&y, t);
                min_fz = min_fz.min(fz);
                let f = |yy: &[f64; VERTICAL_LEN], dd: &mut [f64; VERTICAL_LEN], tt: f64| {
                    let (q, dq) = road.sample(v * tt);
                    s.derivative(yy, RoadInput { z: q, vz: dq * v }, 0.0, load, f_z0, dd);
                };
                let mut k1 = [0.0; VERTICAL_LEN];
                f(&y, &mut k1, t);
                // Stages at t + dt/2 and t + dt: the road moves with time inside the step.
                let mut stage = 0;
                rk4_step(&mut y, dt, &k1, |yy, dd| {
                    stage += 1;
                    f(yy, dd, t + if stage < 3 { 0.5 * dt } else { dt });
                });
                let (p1, d1, _) = power(&y, t + dt);
                w_road += 0.5 * (p0 + p1) * dt;
                w_damp += 0.5 * (d0 + d1) * dt;
                e_peak = e_peak.max(s.stored_energy(&y, road.sample(v * (t + dt)).0, load, f_z0));
            }
            let e1 = s.stored_energy(&y, road.sample(v * steps as f64 * dt).0, load, f_z0);
            let residual = e1 - (e0 + w_road - w_damp);
            assert!(e_peak > 1.0, "the bump must excite the system");
            assert!(residual.abs() < 1e-4 * e_peak, "{:?} {load:?}: residual {residual} J of {e_peak} J", s.structure());
            if load == TireLoad::Dynamic {
                assert!(min_fz == 0.0, "an 8 cm bump at 15 m/s lifts the wheel off");
            }
        }
    }
}

// ---------------------------------------------------------------- braking

/// Constant friction (Burckhardt with c3 = 0 and a steep c2: μ = 0.8 for λ > 0.01), a locked
/// wheel, an ideal actuator, no drag, no rolling resistance, static load: the stop must match
/// S = (v0² − v_s²)/(2 μ g) and t = (v0 − v_s)/(μ g).
#[test]
fn constant_friction_stop_matches_closed_form() {
    let mu = 0.8;
    for v0_kmh in [30.0, 60.0, 90.0] {
        let mut s = Scenario::default();
        s.manoeuvre = Manoeuvre::EmergencyBraking { speed_kmh: v0_kmh, lead_in_s: 0.0 };
        s.road.profile = ProfileSpec::Flat;
        s.road.friction = Some(Burckhardt { c1: mu, c2: 2000.0, c3: 0.0 });
        s.tire.load = TireLoad::Static;
        s.tire.rolling_resistance = 0.0;
        s.aero.cd = 0.0;
        s.brake.controller = BrakeControllerSpec::Constant { torque: 3000.0 };
        s.brake.actuator.tau = 0.0;
        let o = run(&s);
        let (v0, vs) = (v0_kmh / 3.6, s.simulation.v_stop);
        let dist = (v0 * v0 - vs * vs) / (2.0 * mu * G);
        let dur = (v0 - vs) / (mu * G);
        let m = &o.metrics;
        assert_eq!(o.stop, StopReason::Stopped);
        assert!(
            (m.vehicle.braking_distance_m.unwrap() / dist - 1.0).abs() < 2e-3,
            "{v0_kmh}: {} vs {dist}",
            m.vehicle.braking_distance_m.unwrap()
        );
        assert!(
            (m.vehicle.braking_duration_s.unwrap() / dur - 1.0).abs() < 5e-3,
            "{v0_kmh}: {} vs {dur}",
            m.vehicle.braking_duration_s.unwrap()
        );
        assert!(m.corner().peak_slip > 0.99, "the wheel locks");
    }
}

/// On a slope α the same locked-wheel stop obeys S = (v0² − v_s²)/(2 g (μ cos α + sin α)):
/// uphill shortens it, downhill lengthens it.
#[test]
fn slope_changes_the_stop_as_in_closed_form() {
    let mu = 0.8;
    for slope_deg in [-8.0f64, 5.0] {
        let mut s = Scenario::default();
        s.manoeuvre = Manoeuvre::EmergencyBraking { speed_kmh: 60.0, lead_in_s: 0.0 };
        s.road.profile = ProfileSpec::Flat;
        s.road.friction = Some(Burckhardt { c1: mu, c2: 2000.0, c3: 0.0 });
        s.road.slope_deg = slope_deg;
        s.tire.load = TireLoad::Static;
        s.tire.rolling_resistance = 0.0;
        s.aero.cd = 0.0;
        s.brake.controller = BrakeControllerSpec::Constant { torque: 3000.0 };
        s.brake.actuator.tau = 0.0;
        let m = run(&s).metrics;
        let a = slope_deg.to_radians();
        let (v0, vs) = (60.0 / 3.6, s.simulation.v_stop);
        let dist = (v0 * v0 - vs * vs) / (2.0 * G * (mu * a.cos() + a.sin()));
        assert!(
            (m.vehicle.braking_distance_m.unwrap() / dist - 1.0).abs() < 2e-3,
            "{slope_deg}°: {} vs {dist}",
            m.vehicle.braking_distance_m.unwrap()
        );
        assert!(
            (m.vehicle.braking_distance_ratio.unwrap() - m.vehicle.braking_distance_m.unwrap() / dist).abs() < 1e-9,
            "ideal bound includes the slope"
        );
    }
}

/// The slip PID tracks λ* and stops within 3 % of the ideal bound v0²/(2 μ_p g) on dry asphalt
/// and dry cobblestone (paper Fig. 7), at 40, 60 and 80 km/h.
#[test]
fn abs_tracks_target_slip_and_stops_near_ideal_bound() {
    for surface in ["dry_asphalt", "dry_cobblestone"] {
        let target = surface_preset(surface).unwrap().printed_target_slip;
        for v in [40.0, 60.0, 80.0] {
            let o = run(&braking(surface, v));
            let m = &o.metrics;
            let mean = m.corner().abs_mean_slip.unwrap();
            assert!((mean - target).abs() < 0.02, "{surface} {v}: mean slip {mean} vs λ* {target}");
            assert!(m.corner().abs_slip_error_rms.unwrap() < 0.06, "{surface} {v}: tracking error {:?}", m.corner().abs_slip_error_rms);
            let ratio = m.vehicle.braking_distance_ratio.unwrap();
            assert!(ratio < 1.03, "{surface} {v}: {ratio} of the ideal bound");
            assert!(ratio > 0.95, "{surface} {v}: drag cannot explain {ratio}");
            assert!(m.corner().abs_peak_slip.unwrap() < 0.6, "{surface} {v}: ABS let the wheel lock");
        }
    }
}

/// Regression: the ABS lost time at the brake onset (1.025 × the ideal bound at 40 km/h on a flat
/// road with the motor, drag and rolling resistance off). With the onset pre-fill the 40 and
/// 80 km/h stops land within 1.02 of the closed-form bound (v0² − v_s²)/(2 μ_p g), the actuator
/// lag kept, and the slip tracking on ISO-A is no worse than Eq. (17) started from zero.
#[test]
fn the_abs_onset_loses_little_against_the_ideal_bound() {
    let flat = |v: f64, prefill: bool| {
        let mut s = braking("dry_asphalt", v);
        s.motor.enabled = false;
        s.road.profile = ProfileSpec::Flat;
        s.aero.cd = 0.0;
        s.tire.rolling_resistance = 0.0;
        if !prefill {
            before_prefill(&mut s);
        }
        s
    };
    for v in [40.0, 80.0] {
        let ratio = run(&flat(v, true)).metrics.vehicle.braking_distance_ratio.unwrap();
        assert!(ratio < 1.02 && ratio > 1.0, "{v} km/h: {ratio} × the ideal bound");
        let from_zero = run(&flat(v, false)).metrics.vehicle.braking_distance_ratio.unwrap();
        assert!(from_zero > ratio, "{v} km/h: the pre-fill gains ({from_zero} before)");
        let mut iso = braking("dry_asphalt", v);
        iso.manoeuvre = Manoeuvre::EmergencyBraking { speed_kmh: v, lead_in_s: 2.0 };
        let with = run(&iso).metrics.corner().abs_slip_error_rms.unwrap();
        before_prefill(&mut iso);
        let without = run(&iso).metrics.corner().abs_slip_error_rms.unwrap();
        assert!(with <= without, "{v} km/h: slip error {with} with the pre-fill, {without} without");
    }
}

/// The ABS as it was before the onset pre-fill: Eq. (17) from zero, hand-over at 0.3 m/s.
fn before_prefill(s: &mut Scenario) {
    if let BrakeControllerSpec::AbsPid(p) = &mut s.brake.controller {
        (p.prefill, p.prefill_boost_s, p.handover_speed) = (0.0, 0.0, 0.3);
    }
}

/// Over 20–80 km/h the braking duration grows linearly with v0 and the distance quadratically:
/// t/v0 and S/v0² stay nearly constant (paper Figs. 8–9).
#[test]
fn duration_linear_and_distance_quadratic_in_speed() {
    let speeds = [20.0, 40.0, 60.0, 80.0];
    let res: Vec<(f64, f64, f64)> = speeds
        .iter()
        .map(|&v| {
            let m = run(&braking("dry_asphalt", v)).metrics;
            (v / 3.6, m.vehicle.braking_duration_s.unwrap(), m.vehicle.braking_distance_m.unwrap())
        })
        .collect();
    let t_per_v: Vec<f64> = res.iter().map(|(v, t, _)| t / v).collect();
    let s_per_v2: Vec<f64> = res.iter().map(|(v, _, s)| s / (v * v)).collect();
    let spread = |x: &[f64]| {
        let (lo, hi) = x.iter().fold((f64::MAX, f64::MIN), |(a, b), v| (a.min(*v), b.max(*v)));
        hi / lo - 1.0
    };
    assert!(spread(&t_per_v) < 0.08, "t/v0 {t_per_v:?}");
    assert!(spread(&s_per_v2) < 0.08, "S/v0² {s_per_v2:?}");
    for w in res.windows(2) {
        assert!(w[1].1 > w[0].1 && w[1].2 > w[0].2, "monotone in v0");
    }
}

/// Speed never rises during braking, the load is never negative, slip stays in \[0, 1\], on the
/// paper's roughest road (ISO-C) with the full motor model.
#[test]
fn braking_invariants_hold_at_every_sample() {
    let mut s = braking("dry_asphalt", 60.0);
    s.road.profile = ProfileSpec::iso(IsoClass::C);
    let mut rec = VecRecorder::default();
    s.build().unwrap().run(&mut rec).unwrap();
    let braking: Vec<&Sample> = rec.samples.iter().filter(|x| x.t >= 0.0).collect();
    assert!(braking.len() > 100);
    for w in braking.windows(2) {
        assert!(w[1].body.v <= w[0].body.v + 1e-9, "speed rose at t = {}", w[1].t);
    }
    for x in &braking {
        assert!(x.corner().outputs.vertical.f_z >= 0.0);
        assert!((0.0..=1.0).contains(&x.corner().outputs.slip), "slip {} at {}", x.corner().outputs.slip, x.t);
        assert!(x.corner().inputs.brake_torque_cmd <= 0.0 && x.corner().inputs.brake_torque_cmd >= -3000.0);
    }
}

/// Bitwise determinism for a seed; another seed changes the ride metrics.
#[test]
fn runs_are_bitwise_deterministic() {
    let collect = |seed: u64| {
        let mut s = braking("dry_asphalt", 60.0);
        s.seed = seed;
        let mut rec = VecRecorder::default();
        let o = s.build().unwrap().run(&mut rec).unwrap();
        (o, rec.samples)
    };
    let (a, sa) = collect(5);
    let (b, sb) = collect(5);
    assert_eq!(a, b);
    assert_eq!(sa.len(), sb.len());
    for (x, y) in sa.iter().zip(&sb) {
        assert_eq!(x.body.to_array().map(f64::to_bits), y.body.to_array().map(f64::to_bits));
        assert_eq!(x.corner().state.to_array().map(f64::to_bits), y.corner().state.to_array().map(f64::to_bits));
    }
    let (c, _) = collect(6);
    assert_ne!(a.metrics.vehicle.sma_rms_m_s2, c.metrics.vehicle.sma_rms_m_s2);
}

/// A rougher road gives larger ride responses (paper Table 3a vs 3d) and the DVAS lowers SMA
/// against the traditional structure on the same road (Table 5).
#[test]
fn rougher_road_worse_ride_and_dvas_lowers_sma() {
    let ride = |class: IsoClass, structure: Structure| {
        let mut s = Scenario::default();
        s.manoeuvre = Manoeuvre::Cruise { speed_kmh: 60.0, duration_s: Some(4.0), distance_m: None, lead_in_s: 1.0 };
        // The paper's ride tables: the ride alone at a prescribed speed (driving on ISO-C, the
        // paper's machine closes its air gap: docs/MODEL.md §13).
        s.motor.mode = MotorMode::Idle;
        s.road.profile = ProfileSpec::iso(class);
        s.suspension.structure = structure;
        s.brake.controller = BrakeControllerSpec::None;
        run(&s).metrics
    };
    let a = ride(IsoClass::A, Structure::Traditional);
    let c = ride(IsoClass::C, Structure::Traditional);
    assert!(
        c.vehicle.sma_rms_m_s2 > 3.0 * a.vehicle.sma_rms_m_s2 && c.corner().td_rms_m > 3.0 * a.corner().td_rms_m,
        "ISO-C ×4 amplitude of ISO-A"
    );
    let d = ride(IsoClass::C, Structure::Dvas);
    assert!(
        d.vehicle.sma_rms_m_s2 < c.vehicle.sma_rms_m_s2,
        "DVAS SMA {} vs traditional {}",
        d.vehicle.sma_rms_m_s2,
        c.vehicle.sma_rms_m_s2
    );
}

// ---------------------------------------------------------------- loop and numerics

/// Halving the step (10 → 5 µs, the chopper still sampling at 100 kHz) changes the braking
/// metrics of the full coupled model by less than 0.1 %.
#[test]
fn metrics_converge_with_the_step() {
    let metric = |dt: f64| {
        let mut s = braking("dry_asphalt", 60.0);
        s.simulation.dt = dt;
        s.simulation.output_interval = 1e-3;
        run(&s).metrics
    };
    let (a, b) = (metric(1e-5), metric(5e-6));
    for (x, y) in [
        (a.vehicle.braking_distance_m.unwrap(), b.vehicle.braking_distance_m.unwrap()),
        (a.vehicle.braking_duration_s.unwrap(), b.vehicle.braking_duration_s.unwrap()),
        (a.vehicle.sma_rms_m_s2, b.vehicle.sma_rms_m_s2),
        (a.corner().td_rms_m, b.corner().td_rms_m),
    ] {
        assert!((x / y - 1.0).abs() < 1e-3, "{x} vs {y}");
    }
}

/// A step far too large for a stiff bearing diverges, and the error names the state and time.
#[test]
fn divergence_is_detected_and_named() {
    let mut s = braking("dry_asphalt", 40.0);
    s.suspension.traditional.k_sa = 1e10; // bearing mode ≈ 3 kHz: RK4 at 1 ms is unstable
    s.simulation.dt = 1e-3;
    s.brake.controller = BrakeControllerSpec::AbsPid(SlipPidParams { sample_period: 1e-3, ..Default::default() });
    s.motor.enabled = false; // the chopper cannot sample at 100 kHz on a 1 ms step
    let err = s.build().unwrap().run(&mut NoRecorder).unwrap_err();
    match err {
        Error::Diverged { t, state, .. } => {
            assert!(t > -0.5 && t < 1.0, "t = {t}");
            assert!(["z_sa", "z_wa", "vz_sa", "vz_wa", "z_b", "vz_b"].contains(&state), "state {state}");
        }
        other => panic!("expected divergence, got {other}"),
    }
}

/// The ABS samples at 1 kHz: its command changes only on sample instants (zero-order hold).
#[test]
fn abs_command_is_held_between_samples() {
    let mut s = braking("dry_asphalt", 40.0);
    s.simulation.output_interval = 1e-5;
    s.simulation.t_max = 0.05;
    let mut rec = VecRecorder::default();
    s.build().unwrap().run(&mut rec).unwrap();
    let mut changes = 0;
    for w in rec.samples.windows(2) {
        if w[1].corner().inputs.brake_torque_cmd != w[0].corner().inputs.brake_torque_cmd {
            changes += 1;
            let k = (w[1].t / 1e-3).round();
            assert!((w[1].t - k * 1e-3).abs() < 1e-9, "command changed off-sample at t = {}", w[1].t);
        }
    }
    assert!(changes > 30, "{changes} changes in 50 ms");
}

/// Wheel lift-off: crossing a large bump fast gives F_z = 0 for a while, never below.
#[test]
fn lift_off_is_reported() {
    let mut s = Scenario::default();
    s.manoeuvre = Manoeuvre::Cruise { speed_kmh: 60.0, duration_s: Some(1.5), distance_m: None, lead_in_s: 0.0 };
    s.road.profile = ProfileSpec::Bump { height: 0.08, length: 0.4, start: 5.0 };
    s.brake.controller = BrakeControllerSpec::None;
    // Vertical only: with the motor modelled this bump closes the 0.8 mm air gap of the
    // traditional structure (`a_large_bump_closes_the_air_gap` in tests/motor.rs).
    s.motor.enabled = false;
    let m = run(&s).metrics;
    assert_eq!(m.corner().min_tire_load_n, 0.0);
    assert!(m.corner().liftoff_duration_s > 0.005, "{}", m.corner().liftoff_duration_s);
    s.tire.load = TireLoad::Static;
    let m = run(&s).metrics;
    assert!(m.corner().liftoff_duration_s == 0.0, "static load never lifts off");
}

// ---------------------------------------------------------------- validation errors

fn err_of(s: &Scenario) -> (String, String) {
    match s.build().unwrap_err() {
        Error::InvalidParameter { name, expected, .. } => (name, expected),
        other => panic!("expected InvalidParameter, got {other}"),
    }
}

#[test]
fn invalid_parameters_are_named() {
    let mut s = Scenario::default();
    s.quarter_car.m_b = -1.0;
    assert_eq!(err_of(&s).0, "quarter_car.m_b");
    let mut s = Scenario::default();
    s.suspension.dvas.k_d = f64::NAN;
    assert_eq!(err_of(&s).0, "suspension.dvas.k_d");
    let mut s = Scenario::default();
    s.manoeuvre = Manoeuvre::EmergencyBraking { speed_kmh: 0.0, lead_in_s: 0.0 };
    assert_eq!(err_of(&s).0, "manoeuvre.speed_kmh");
    let mut s = Scenario::default();
    s.road.surface = "gravel".into();
    let (name, expected) = err_of(&s);
    assert_eq!(name, "road.surface");
    assert!(expected.contains("dry_asphalt"));
    let mut s = Scenario::default();
    s.simulation.output_interval = 1.5e-5;
    assert_eq!(err_of(&s).0, "simulation.output_interval");
    let mut s = Scenario::default();
    s.manoeuvre = Manoeuvre::Cruise { speed_kmh: 40.0, duration_s: None, distance_m: None, lead_in_s: 0.0 };
    assert_eq!(err_of(&s).0, "manoeuvre");
    let mut s = Scenario::default();
    s.road.profile = ProfileSpec::Iso8608 {
        class: IsoClass::A,
        level: IsoLevel::GeometricMean,
        n_min: 0.011,
        n_max: 2.83,
        harmonics: 2000,
        grid_step: 0.2,
        waviness: 2.0,
    };
    assert_eq!(err_of(&s).0, "road.profile.grid_step");
    let mut s = Scenario::default();
    s.manoeuvre = Manoeuvre::Cruise { speed_kmh: 36.0, duration_s: None, distance_m: Some(500.0), lead_in_s: 0.0 };
    let (name, expected) = err_of(&s);
    assert_eq!(name, "simulation.t_max");
    assert!(expected.contains("50.000 s"), "500 m at 10 m/s: {expected}");
}

/// Sharing a store ([`Shared`]), a run whose scenario differs from an earlier one only in what
/// acts in the window alone (the surface and its friction, the ABS target slip, the static and
/// dynamic longitudinal eccentricity) starts its window from the kept onset, and its outcome is
/// the one it has on its own to the last bit; a run whose lead-in differs (here the road class)
/// runs its own. The onset states of those variants are the same bit for bit, which is what
/// the sharing rests on.
#[test]
fn shared_lead_ins_change_no_result() {
    let scenario = |f: &dyn Fn(&mut Scenario)| {
        let mut s = Scenario::default();
        s.manoeuvre = Manoeuvre::EmergencyBraking { speed_kmh: 40.0, lead_in_s: 0.5 };
        f(&mut s);
        s.resolve().unwrap().build().unwrap()
    };
    let base = scenario(&|_| {});
    let same: Vec<Simulation> = vec![
        scenario(&|s| s.road.surface = "dry_cobblestone".into()),
        scenario(&|s| s.road.friction = Some(Burckhardt { c1: 0.9, c2: 30.0, c3: 0.3 })),
        scenario(&|s| s.motor.eccentricity.static_x = 0.4),
        scenario(&|s| s.motor.eccentricity.dynamic_x = true),
        scenario(&|s| {
            if let BrakeControllerSpec::AbsPid(p) = &mut s.brake.controller {
                p.target_slip = Some(0.12);
            }
        }),
    ];
    let other = scenario(&|s| {
        if let ProfileSpec::Iso8608 { class, .. } = &mut s.road.profile {
            *class = IsoClass::C;
        }
    });
    let onset = |sim: &Simulation| {
        let mut st = sim.start();
        st.advance_to(0.0, &mut NoRecorder).unwrap();
        st.state()
    };
    let base_onset = onset(&base);
    for sim in &same {
        assert_eq!(format!("{:?}", onset(sim)), format!("{base_onset:?}"));
    }
    assert_ne!(format!("{:?}", onset(&other)), format!("{base_onset:?}"));
    let alone: Vec<Outcome> = same.iter().chain([&other, &base]).map(|s| s.run(&mut NoRecorder).unwrap()).collect();
    let store = Shared::default();
    assert_eq!(base.run_shared(&mut NoRecorder, &store).unwrap(), alone[alone.len() - 1]);
    assert_eq!(store.lead_ins(), 1, "the base's lead-in is kept");
    for (sim, expected) in same.iter().zip(&alone) {
        assert_eq!(&sim.run_shared(&mut NoRecorder, &store).unwrap(), expected);
    }
    assert_eq!(store.lead_ins(), 1, "the variants took the base's lead-in");
    assert_eq!(other.run_shared(&mut NoRecorder, &store).unwrap(), alone[alone.len() - 2]);
    assert_eq!(store.lead_ins(), 2, "another road is another lead-in");
    // A recorder that wants the lead-in's samples runs its own.
    let mut rec = VecRecorder::default();
    assert_eq!(same[0].run_shared(&mut rec, &store).unwrap(), alone[0]);
    assert!(rec.samples.iter().any(|s| s.t < 0.0));
    // Without the store nothing is shared or kept.
    let _ = base.run(&mut NoRecorder).unwrap();
    assert_eq!(store.lead_ins(), 2);
}

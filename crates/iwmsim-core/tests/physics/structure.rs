//! The suspension structures: natural frequencies, the linear model, equilibrium, energy.

use iwmsim_core::integrate::rk4_step;
use iwmsim_core::motor::MotorMode;
use iwmsim_core::road::*;
use iwmsim_core::suspension::*;
use iwmsim_core::tire::*;
use iwmsim_core::units::*;
use iwmsim_core::*;

use super::*;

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

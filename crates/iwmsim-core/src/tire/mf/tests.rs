//! The Magic Formula against values worked by hand from the equations, and its invariants.
//!
//! The hand values were evaluated from the equations as the module docs write them, term by
//! term in double precision with Python's `math` (a calculator, not this code), for the
//! coefficients of [`test_tire`]: a made-up but plausible passenger-car set in which every
//! term the test exercises is non-zero. They agree to 1e-9: the ε = 1e-6 N that keeps the
//! stiffness factors' denominators off zero moves them by about 1e-10.

use super::*;

/// A made-up MF 6.1 tyre, FNOMIN 4000 N at 2.2 bar, with load, pressure and camber terms.
pub(crate) fn test_tire() -> MagicFormula {
    let c = MfCoefficients {
        FNOMIN: 4000.0,
        UNLOADED_RADIUS: 0.31,
        NOMPRES: 2.2e5,
        INFLPRES: 2.2e5,
        LONGVL: 16.7,
        PCX1: 1.6,
        PDX1: 1.2,
        PDX2: -0.08,
        PEX1: 0.3,
        PEX2: 0.1,
        PEX3: 0.05,
        PEX4: 0.02,
        PKX1: 25.0,
        PKX2: -2.0,
        PKX3: 0.2,
        PHX1: 0.001,
        PHX2: 0.0005,
        PVX1: 0.01,
        PVX2: 0.005,
        PPX1: -0.3,
        PPX2: 0.2,
        PPX3: -0.1,
        PPX4: 0.05,
        RBX1: 12.0,
        RBX2: -10.0,
        RCX1: 1.1,
        REX1: 0.2,
        REX2: -0.1,
        RHX1: 0.002,
        PCY1: 1.3,
        PDY1: 1.0,
        PDY2: -0.1,
        PDY3: 2.0,
        PEY1: -0.5,
        PEY2: -0.3,
        PEY3: 0.1,
        PEY4: -2.0,
        PEY5: 1.0,
        PKY1: -18.0,
        PKY2: 1.8,
        PKY3: 0.5,
        PKY4: 2.0,
        PKY5: 0.3,
        PKY6: -0.9,
        PKY7: -0.2,
        PHY1: 0.002,
        PHY2: 0.001,
        PVY1: 0.03,
        PVY2: -0.01,
        PVY3: -0.3,
        PVY4: 0.1,
        PPY1: -0.5,
        PPY2: 0.8,
        PPY3: -0.2,
        PPY4: 0.1,
        PPY5: -0.3,
        RBY1: 7.0,
        RBY2: 2.5,
        RBY3: 0.02,
        RCY1: 1.05,
        REY1: -0.1,
        REY2: 0.05,
        RHY1: 0.003,
        RHY2: 0.001,
        RVY1: 0.05,
        RVY2: 0.02,
        RVY4: 10.0,
        RVY5: 1.9,
        RVY6: 5.0,
        QBZ1: 10.0,
        QBZ2: -1.5,
        QCZ1: 1.15,
        QDZ1: 0.1,
        QDZ2: -0.01,
        QEZ1: -1.5,
        QBZ9: 15.0,
        QDZ6: 0.002,
        SSZ1: 0.02,
        QSX1: 0.01,
        QSY1: 0.01,
        QSY7: 0.85,
        ..MfCoefficients::default()
    };
    MagicFormula { version: MfVersion::Mf61, c }
}

/// The same tyre with every shift, curvature asymmetry and load, pressure and camber term
/// removed: a curve odd in its slip.
fn symmetric_tire() -> MagicFormula {
    let mut t = test_tire();
    for k in ["PHX1", "PHX2", "PVX1", "PVX2", "PEX4", "RHX1", "PHY1", "PHY2", "PVY1", "PVY2", "PVY3", "PVY4", "PEY3", "PEY4"] {
        t.c.set(k, 0.0);
    }
    for k in ["RHY1", "RHY2", "RVY1", "RVY2", "RBY3", "QDZ6", "SSZ1", "PKY6", "PKY7"] {
        t.c.set(k, 0.0);
    }
    t
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

fn at(t: &MagicFormula, kappa: f64, alpha: f64, gamma: f64, f_z: f64, pressure: Option<f64>) -> MfOutput {
    t.evaluate(&MfInput { kappa, alpha, gamma, f_z, v_x: 20.0, pressure })
}

/// F_x0 at 1.5 times the nominal load and 2.6 bar (dfz = 0.5, dpi = 0.18): every load and
/// pressure term of (4.E9)–(4.E18) is in play; μ_x and K_xκ too.
#[test]
fn pure_longitudinal_force_matches_the_hand_values() {
    let t = test_tire();
    for (kappa, hand) in [(-0.1, -6678.395446610536), (0.05, 5648.245681605965), (0.3, 6231.603084964128)] {
        let o = at(&t, kappa, 0.0, 0.0, 6000.0, Some(2.6e5));
        assert!(rel(o.f_x0, hand) < 1e-9, "κ {kappa}: {} vs {hand}", o.f_x0);
        assert_eq!(o.f_x.to_bits(), o.f_x0.to_bits(), "no side slip: F_x = F_x0 (G_xα = 1)");
    }
    let o = at(&t, 0.0, 0.0, 0.0, 6000.0, Some(2.6e5));
    assert!(rel(o.mu_x, 1.1408264462809916) < 1e-13 && rel(o.k_xk, 151516.192774986) < 1e-12, "{o:?}");
}

/// F_y0 at 3000 N, 2.0 bar and γ = 0.05 rad: the MF 6.1 camber terms (K_yγ0, S_Vyγ, the
/// camber-dependent curvature) and the pressure terms of (4.E19)–(4.E30).
#[test]
fn pure_lateral_force_matches_the_hand_values() {
    let t = test_tire();
    for (alpha, hand) in [(-0.08, 2836.976185085773), (0.02, -1169.111649451865), (0.15, -3068.182336365636)] {
        let o = at(&t, 0.0, alpha, 0.05, 3000.0, Some(2.0e5));
        assert!(rel(o.f_y0, hand) < 1e-9, "α {alpha}: {} vs {hand}", o.f_y0);
    }
    let o = at(&t, 0.0, 0.0, 0.05, 3000.0, Some(2.0e5));
    assert!(rel(o.k_ya, -54861.20973373294) < 1e-12 && rel(o.mu_y, 1.0392654042830585) < 1e-12, "{o:?}");
}

/// Combined slip at the nominal load: braking at κ = −0.1 with α = 0.05 rad, F_x = G_xα F_x0
/// and F_y = G_yκ F_y0 + S_Vyκ (4.E50–4.E67).
#[test]
fn combined_forces_match_the_hand_values() {
    let o = at(&test_tire(), -0.1, 0.05, 0.0, 4000.0, None);
    for (name, got, hand) in [
        ("F_x0", o.f_x0, -4676.505593290465),
        ("F_x", o.f_x, -4206.230897248994),
        ("F_y0", o.f_y0, -2577.603165303632),
        ("F_y", o.f_y, -2219.9885642631666),
        ("K_yα", o.k_ya, -61132.07547169812),
    ] {
        assert!(rel(got, hand) < 1e-9, "{name}: {got} vs {hand}");
    }
}

/// F_x0 at κ = −S_Hx is S_Vx, and F_y0 at α* = −S_Hy is S_Vy: the shifts move the curve and
/// nothing else (4.E9, 4.E19), at a load and pressure off nominal.
#[test]
fn the_force_at_the_shifted_origin_is_the_vertical_shift() {
    let t = test_tire();
    let c = &t.c;
    let (f_z, dfz) = (5000.0, 0.25);
    let s_hx = c.PHX1 + c.PHX2 * dfz;
    let s_vx = f_z * (c.PVX1 + c.PVX2 * dfz);
    let o = at(&t, -s_hx, 0.0, 0.0, f_z, None);
    assert!((o.f_x0 - s_vx).abs() < 1e-9 * f_z, "{} vs {s_vx}", o.f_x0);
    let s_hy = c.PHY1 + c.PHY2 * dfz;
    let s_vy = f_z * (c.PVY1 + c.PVY2 * dfz);
    let o = at(&t, 0.0, (-s_hy).atan(), 0.0, f_z, None);
    assert!((o.f_y0 - s_vy).abs() < 1e-9 * f_z, "{} vs {s_vy}", o.f_y0);
}

/// With zero shifts the curves are odd: F_x0(−κ) = −F_x0(κ), F_y0(−α) = −F_y0(α), and the
/// aligning moment is odd in α too; at zero slip every force is zero.
#[test]
fn a_tyre_without_shifts_is_symmetric() {
    let t = symmetric_tire();
    for s in [0.01, 0.08, 0.25, 0.7] {
        let (p, n) = (at(&t, s, 0.0, 0.0, 4500.0, None), at(&t, -s, 0.0, 0.0, 4500.0, None));
        assert!((p.f_x0 + n.f_x0).abs() < 1e-9 * p.f_x0.abs(), "κ {s}: {} {}", p.f_x0, n.f_x0);
        let (p, n) = (at(&t, 0.0, s, 0.0, 4500.0, None), at(&t, 0.0, -s, 0.0, 4500.0, None));
        assert!((p.f_y0 + n.f_y0).abs() < 1e-9 * p.f_y0.abs(), "α {s}: {} {}", p.f_y0, n.f_y0);
        assert!((p.m_z + n.m_z).abs() < 1e-9 * p.m_z.abs(), "α {s}: M_z {} {}", p.m_z, n.m_z);
    }
    let o = at(&t, 0.0, 0.0, 0.0, 4500.0, None);
    assert!(o.f_x.abs() < 1e-9 && o.f_y.abs() < 1e-9 && o.m_z.abs() < 1e-9, "{o:?}");
}

/// Combined slip never exceeds the pure-slip peak: on a grid of κ × α (both signs) at three
/// loads, |F_x| ≤ max |F_x0| and |F_y| ≤ max |F_y0| of the symmetric tyre (no κ-induced side
/// force), and F_x, F_y shrink as the other slip grows.
#[test]
fn combined_forces_stay_within_the_pure_slip_peaks() {
    let t = symmetric_tire();
    for f_z in [2000.0, 4000.0, 7000.0] {
        let px = t.peak_longitudinal(f_z, false).mu * f_z;
        let py = t.peak_lateral(f_z).mu * f_z;
        for i in -20..=20 {
            let kappa = i as f64 * 0.05;
            let mut last_fx = f64::INFINITY;
            for j in 0..=20 {
                let alpha = j as f64 * 0.02;
                let o = at(&t, kappa, alpha, 0.0, f_z, None);
                assert!(o.f_x.abs() <= px * (1.0 + 1e-12) && o.f_y.abs() <= py * (1.0 + 1e-12), "{f_z} N, κ {kappa}, α {alpha}: {o:?}");
                assert!(o.f_x.abs() <= last_fx + 1e-9, "F_x grows with α at κ {kappa}, α {alpha}");
                last_fx = o.f_x.abs();
            }
        }
    }
}

/// With E = 0 and no shifts the peak is closed form: C atan(B κ) = π/2, so κ_p = tan(π/(2C))/B
/// and μ_p = D/F_z; the search finds both (braking and driving, and laterally).
#[test]
fn the_peaks_match_their_closed_form() {
    let mut t = symmetric_tire();
    for k in ["PEX1", "PEX2", "PEX3", "PEY1", "PEY2", "PEY5"] {
        t.c.set(k, 0.0);
    }
    let f_z = t.c.FNOMIN;
    let b_x = t.c.PKX1 / (t.c.PCX1 * t.c.PDX1);
    let k_p = (std::f64::consts::PI / (2.0 * t.c.PCX1)).tan() / b_x;
    for driving in [true, false] {
        let p = t.peak_longitudinal(f_z, driving);
        assert!((p.slip.abs() - k_p).abs() < 1e-7 && rel(p.mu, t.c.PDX1) < 1e-12, "{p:?} vs κ_p {k_p}");
        assert_eq!(p.slip > 0.0, driving);
    }
    let b_y = (t.c.PKY1 * (2.0 * (1.0 / t.c.PKY2).atan()).sin() / (t.c.PCY1 * t.c.PDY1)).abs();
    let a_p = ((std::f64::consts::PI / (2.0 * t.c.PCY1)).tan() / b_y).atan();
    let p = t.peak_lateral(f_z);
    assert!((p.slip - a_p).abs() < 1e-7 && rel(p.mu, t.c.PDY1) < 1e-12, "{p:?} vs α_p {a_p}");
}

/// At small slip the aligning moment is the trail times the side force: M_z → −D_t K_yα α
/// (4.E33, with the residual torque, its shift and the moment arm s zero), and M_x, M_y are
/// their closed forms R0 F_z QSX1 and −R0 F_z0 QSY1 (F_z/F_z0)^QSY7.
#[test]
fn moments_match_their_closed_forms() {
    let t = symmetric_tire();
    let c = &t.c;
    let (f_z, alpha) = (c.FNOMIN, 1e-5);
    let o = at(&t, 0.0, alpha, 0.0, f_z, None);
    let d_t = c.QDZ1 * c.UNLOADED_RADIUS; // at F_z = F_z0
    assert!(rel(o.m_z, -d_t * o.k_ya * alpha) < 1e-6, "M_z {} vs {}", o.m_z, -d_t * o.k_ya * alpha);
    assert!(rel(o.trail, d_t) < 1e-6, "trail {}", o.trail);
    let f_z = 5200.0;
    let o = at(&t, 0.0, 0.0, 0.0, f_z, None);
    assert!(rel(o.m_x, c.UNLOADED_RADIUS * f_z * c.QSX1) < 1e-12, "M_x {}", o.m_x);
    let m_y = -c.UNLOADED_RADIUS * c.FNOMIN * c.QSY1 * (f_z / c.FNOMIN).powf(c.QSY7);
    assert!(rel(o.m_y, m_y) < 1e-12, "M_y {} vs {m_y}", o.m_y);
    let slow = t.evaluate(&MfInput { v_x: 0.25 * c.VXLOW, ..MfInput::lateral(&t, 0.0, f_z) });
    assert!(rel(slow.m_y, 0.25 * m_y) < 1e-12, "faded in below VXLOW: {}", slow.m_y);
    assert_eq!(t.evaluate(&MfInput { v_x: 0.0, ..MfInput::lateral(&t, 0.0, f_z) }).m_y, 0.0);
}

/// MF 5.2 takes the camber shift as PHY3 γ (no K_yγ0): F_y0 at α* = −(PHY1 + PHY3 γ) is
/// S_Vy = F_z (PVY1 + PVY3 γ), where MF 6.1 puts the origin elsewhere.
#[test]
fn mf52_shifts_the_lateral_curve_by_phy3() {
    let mut t = test_tire();
    t.version = MfVersion::Mf52;
    t.c.PHY3 = 0.03;
    let (g, f_z) = (0.04, t.c.FNOMIN);
    let o = at(&t, 0.0, (-(t.c.PHY1 + t.c.PHY3 * g)).atan(), g, f_z, None);
    let s_vy = f_z * (t.c.PVY1 + t.c.PVY3 * g);
    assert!((o.f_y0 - s_vy).abs() < 1e-9 * f_z, "{} vs {s_vy}", o.f_y0);
    t.version = MfVersion::Mf61;
    let o61 = at(&t, 0.0, (-(t.c.PHY1 + t.c.PHY3 * g)).atan(), g, f_z, None);
    assert!((o61.f_y0 - o.f_y0).abs() > 10.0, "6.1 differs: {} vs {}", o61.f_y0, o.f_y0);
}

/// No load, no force; and the checks name the key that cannot work.
#[test]
fn a_tyre_off_the_ground_carries_nothing_and_bad_values_are_named() {
    let t = test_tire();
    assert_eq!(at(&t, -0.2, 0.1, 0.0, 0.0, None), MfOutput::default());
    assert_eq!(at(&t, -0.2, 0.1, 0.0, -5.0, None), MfOutput::default());
    assert!(t.validate().is_ok());
    let mut bad = t.clone();
    bad.c.FNOMIN = 0.0;
    let e = bad.validate().unwrap_err();
    assert!(e.key == "FNOMIN" && e.message.starts_with("FNOMIN = 0 N"), "{e:?}");
    let mut bad = t;
    bad.c.PDX1 = f64::NAN;
    let e = bad.validate().unwrap_err();
    assert!(e.key == "PDX1" && e.message.starts_with("PDX1 = NaN"), "{e:?}");
}

/// The corner's projection is the full evaluation's F_x0, as μ = −F_x0/F_z of the slip ratio
/// (braking κ = −λ, driving κ = −λ/(1 + λ)), off the nominal load and pressure; its slope is
/// the central difference of μ; and ∂F_x0/∂κ is the difference quotient of F_x0.
#[test]
fn the_corners_curve_is_the_pure_longitudinal_force() {
    let t = test_tire();
    let q = MfLongitudinal::new(&t, Some(2.6e5)).unwrap();
    for f_z in [900.0, 4000.0, 6500.0] {
        for slip in [-0.6, -0.2, -0.03, 0.0, 0.02, 0.12, 0.5, 1.0] {
            let kappa = if slip >= 0.0 { -slip } else { -slip / (1.0 + slip) };
            let full = at(&t, kappa, 0.0, 0.0, f_z, Some(2.6e5)).f_x0;
            let (mu, dmu) = q.mu_slope(slip, f_z);
            assert!((mu * f_z + full).abs() <= 1e-12 * full.abs().max(1.0), "{f_z} N, λ {slip}: {} vs {full}", -mu * f_z);
            let h = 1e-7;
            if slip != 0.0 {
                let fd = (q.mu_slope(slip + h, f_z).0 - q.mu_slope(slip - h, f_z).0) / (2.0 * h);
                assert!((dmu - fd).abs() <= 1e-6 * fd.abs().max(1.0), "{f_z} N, λ {slip}: {dmu} vs {fd}");
            }
        }
    }
    let mut speedy = t;
    speedy.c.LMUV = 0.1;
    let e = MfLongitudinal::new(&speedy, None).unwrap_err();
    assert!(e.key == "LMUV" && e.message.starts_with("LMUV = 0.1"), "{e:?}");
}

/// A vehicle wheel's combined slip is the full evaluation's: −μ_x F_z and −μ_y F_z are its
/// combined F_x and F_y at κ of the slip ratio and α = atan s_y, off the nominal load and
/// pressure, within 1e-12 (α's round trip through atan and tan moves the last bit); ∂μ_x/∂λ at
/// a held s_y is the central difference of μ_x (G_xα's dependence on κ included).
#[test]
fn the_corners_combined_slip_is_the_full_evaluations() {
    let t = test_tire();
    let q = MfLongitudinal::new(&t, Some(2.6e5)).unwrap();
    for f_z in [900.0, 4000.0, 6500.0] {
        for slip in [-0.6, -0.03, 0.0, 0.02, 0.12, 0.5, 1.0] {
            for slip_y in [-0.4, -0.05, 0.0, 0.02, 0.15] {
                let kappa = if slip >= 0.0 { -slip } else { -slip / (1.0 + slip) };
                let full = at(&t, kappa, f64::atan(slip_y), 0.0, f_z, Some(2.6e5));
                let (mu_x, dmu, mu_y) = q.combined_slope(slip, slip_y, f_z);
                let scale = full.f_x.abs().max(full.f_y.abs()).max(1.0);
                let case = format!("{f_z} N, λ {slip}, s_y {slip_y}");
                assert!((mu_x * f_z + full.f_x).abs() <= 1e-12 * scale, "{case}: F_x {} vs {}", -mu_x * f_z, full.f_x);
                assert!((mu_y * f_z + full.f_y).abs() <= 1e-12 * scale, "{case}: F_y {} vs {}", -mu_y * f_z, full.f_y);
                let h = 1e-7;
                if slip != 0.0 {
                    let fd = (q.combined_slope(slip + h, slip_y, f_z).0 - q.combined_slope(slip - h, slip_y, f_z).0) / (2.0 * h);
                    assert!((dmu - fd).abs() <= 1e-6 * fd.abs().max(1.0), "{case}: ∂μ_x/∂λ {dmu} vs {fd}");
                }
            }
        }
    }
    // Straight ahead, a tyre without the shift RHX1 gives the pure curve to the bit, and no
    // side force without lateral shifts.
    let s = MfLongitudinal::new(&symmetric_tire(), None).unwrap();
    for slip in [-0.3, 0.0, 0.05, 0.9] {
        let (mu_x, dmu, mu_y) = s.combined_slope(slip, 0.0, 3500.0);
        assert_eq!((mu_x, dmu), s.mu_slope(slip, 3500.0), "λ {slip}");
        assert_eq!(mu_y, 0.0, "λ {slip}");
    }
}

//! The tire (Burckhardt friction, slip) and the ISO 8608 road: closed forms and invariants.

use iwmsim_core::road::*;
use iwmsim_core::tire::*;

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

//! Small numerical kernels of the hot loop.

use std::f64::consts::FRAC_PI_2;

// π/2 split for Cody–Waite reduction: the high part has 33 significant bits, so k·PIO2_HI is exact
// for |k| < 2²⁰ (|x| < 1.6e6 rad).
const PIO2_HI: f64 = 1.570_796_326_734_125_614_166_259_765_625;
const PIO2_LO: f64 = 6.077_100_506_506_192_249_853_029_847_145_080_566_406_25e-11;

/// max(a, b) for finite numbers: one `maxsd`, without the NaN handling of `f64::max` (a NaN
/// state is caught by the loop's divergence check, not here).
#[inline(always)]
pub fn fmax(a: f64, b: f64) -> f64 {
    if a > b { a } else { b }
}

/// min(a, b) for finite numbers (see [`fmax`]).
#[inline(always)]
pub fn fmin(a: f64, b: f64) -> f64 {
    if a < b { a } else { b }
}

/// clamp(x, lo, hi) for finite numbers with lo ≤ hi (see [`fmax`]).
#[inline(always)]
pub fn fclamp(x: f64, lo: f64, hi: f64) -> f64 {
    fmin(fmax(x, lo), hi)
}

/// (sin x, cos x), agreeing with the standard library to a few ulp for |x| < 1e6 (tested), in
/// a fraction of its time: one Cody–Waite reduction to |r| ≤ π/4 and two Taylor polynomials to
/// r¹⁷ and r¹⁶ (truncation below 1e-18). The rotor angle of a run stays far inside that range
/// (1e6 rad is ≈ 2000 km of travel).
#[inline(always)]
pub fn sin_cos(x: f64) -> (f64, f64) {
    // Round to nearest by the 1.5·2⁵² trick (one add and one subtract; exact for |x| < 2⁵⁰).
    const SHIFTER: f64 = 6_755_399_441_055_744.0;
    let k = (x * (1.0 / FRAC_PI_2) + SHIFTER) - SHIFTER;
    let r = (x - k * PIO2_HI) - k * PIO2_LO;
    let r2 = r * r;
    // sin r = r (1 − r²/3! + r⁴/5! − …), cos r = 1 − r²/2! + r⁴/4! − …
    let s = r
        * (1.0
            + r2 * (-1.0 / 6.0
                + r2 * (1.0 / 120.0
                    + r2 * (-1.0 / 5040.0
                        + r2 * (1.0 / 362_880.0
                            + r2 * (-1.0 / 39_916_800.0
                                + r2 * (1.0 / 6_227_020_800.0
                                    + r2 * (-1.0 / 1_307_674_368_000.0 + r2 * (1.0 / 355_687_428_096_000.0)))))))));
    let c = 1.0
        + r2 * (-0.5
            + r2 * (1.0 / 24.0
                + r2 * (-1.0 / 720.0
                    + r2 * (1.0 / 40_320.0
                        + r2 * (-1.0 / 3_628_800.0
                            + r2 * (1.0 / 479_001_600.0 + r2 * (-1.0 / 87_178_291_200.0 + r2 * (1.0 / 20_922_789_888_000.0))))))));
    match (k as i64) & 3 {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

/// 1/n! for n = 0 to 13: the Taylor coefficients of e^r the exponentials sum.
const EXP_TAYLOR: [f64; 14] = [
    1.0,
    1.0,
    0.5,
    1.0 / 6.0,
    1.0 / 24.0,
    1.0 / 120.0,
    1.0 / 720.0,
    1.0 / 5040.0,
    1.0 / 40_320.0,
    1.0 / 362_880.0,
    1.0 / 3_628_800.0,
    1.0 / 39_916_800.0,
    1.0 / 479_001_600.0,
    1.0 / 6_227_020_800.0,
];

/// e^x for x ≤ 0 from e^r by `poly`: x = k ln 2 + r with |r| ≤ ln 2 / 2 and 2^k put into the
/// exponent bits; below −708 (where e^x is subnormal) 0.
#[inline(always)]
fn exp_neg_by(x: f64, poly: impl Fn(f64) -> f64) -> f64 {
    // ln 2 split (fdlibm): the high part's low 32 bits are zero, so k·LN2_HI is exact.
    const LN2_HI: f64 = f64::from_bits(0x3fe6_2e42_fee0_0000);
    const LN2_LO: f64 = f64::from_bits(0x3dea_39ef_3579_3c76);
    const SHIFTER: f64 = 6_755_399_441_055_744.0;
    if x < -708.0 {
        return 0.0;
    }
    let k = (x * std::f64::consts::LOG2_E + SHIFTER) - SHIFTER;
    let r = (x - k * LN2_HI) - k * LN2_LO;
    let scale = f64::from_bits(((k as i64 + 1023) as u64) << 52);
    poly(r) * scale
}

/// e^x for x ≤ 0 (the Burckhardt friction curve's e^{−c₂λ}), agreeing with the standard library
/// to a few ulp (tested) in a fraction of its time: x = k ln 2 + r with |r| ≤ ln 2 / 2, a Taylor
/// polynomial to r¹³ (truncation below 2e-17) by Horner's scheme, and 2^k put into the exponent
/// bits. Below −708 (where e^x is subnormal) it returns 0.
#[inline(always)]
pub fn exp_neg(x: f64) -> f64 {
    exp_neg_by(x, |r| {
        let mut p = EXP_TAYLOR[13];
        for c in EXP_TAYLOR[..13].iter().rev() {
            p = p * r + c;
        }
        p
    })
}

/// [`exp_neg`] with its polynomial by Estrin's scheme: the same reduction and the same Taylor
/// polynomial to r¹³, its terms paired and combined by powers of r² (four levels instead of a
/// chain of thirteen), so the result waits about a third as long. Not the same rounding: it
/// agrees with [`exp_neg`] to a few ulp (tested).
#[inline(always)]
pub fn exp_neg_estrin(x: f64) -> f64 {
    exp_neg_by(x, |r| {
        let c = &EXP_TAYLOR;
        let (r2, pair) = (r * r, |n: usize| c[n] + c[n + 1] * r);
        let r4 = r2 * r2;
        let r8 = r4 * r4;
        let q0 = pair(0) + pair(2) * r2;
        let q1 = pair(4) + pair(6) * r2;
        let q2 = pair(8) + pair(10) * r2;
        (q0 + q1 * r4) + (q2 + pair(12) * r4) * r8
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Against the standard library over the range the friction curve uses and beyond.
    #[test]
    fn exp_neg_matches_std() {
        let mut worst = 0.0f64;
        for n in 0..400_000 {
            let x = -(n as f64) * 1.7e-3 - (n % 11) as f64 * 1e-7;
            let (a, b) = (exp_neg(x), x.exp());
            worst = worst.max(((a - b) / b.max(1e-300)).abs());
        }
        assert!(worst < 4e-16, "worst relative error {worst:e}");
        assert_eq!(exp_neg(0.0), 1.0);
        assert_eq!(exp_neg(-800.0), 0.0);
    }

    /// Estrin's evaluation of the same polynomial: within a few ulp of the standard library
    /// and of the Horner evaluation, over the same range.
    #[test]
    fn exp_neg_estrin_matches_std() {
        let (mut worst, mut worst_horner) = (0.0f64, 0.0f64);
        for n in 0..400_000 {
            let x = -(n as f64) * 1.7e-3 - (n % 11) as f64 * 1e-7;
            let (a, b, h) = (exp_neg_estrin(x), x.exp(), exp_neg(x));
            worst = worst.max(((a - b) / b.max(1e-300)).abs());
            worst_horner = worst_horner.max(((a - h) / h.max(1e-300)).abs());
        }
        assert!(worst < 5e-16 && worst_horner < 5e-16, "worst relative error {worst:e} (against Horner {worst_horner:e})");
        assert_eq!(exp_neg_estrin(0.0), 1.0);
        assert_eq!(exp_neg_estrin(-800.0), 0.0);
    }

    /// Against the standard library over the range a run's rotor angle can take.
    #[test]
    fn sin_cos_matches_std() {
        let mut worst = 0.0f64;
        for n in 0..200_000 {
            let x = -3.0e3 + n as f64 * 0.0300017 + (n % 7) as f64 * 1e-3;
            let (s, c) = sin_cos(x);
            worst = worst.max((s - x.sin()).abs()).max((c - x.cos()).abs());
        }
        for x in [0.0, 1e-300, FRAC_PI_2, std::f64::consts::PI, 1e5 + 0.3, -7.5e5] {
            let (s, c) = sin_cos(x);
            worst = worst.max((s - x.sin()).abs()).max((c - x.cos()).abs());
        }
        assert!(worst < 2e-15, "worst error {worst:e}");
    }
}

//! Magnetics of one SRM phase.
//!
//! # Flux linkage (paper Eq. 7–9, parametrised as in E9)
//!
//! With `x = N_r θ_k`, `c = cos x`, `s = sin x`:
//!
//! ```text
//! ψ(θ, i) = A(θ) ψ_a(i) + B(θ) ψ_m(i) + C(θ) L_u i,
//! A = ½(c² − c),  B = s²,  C = ½(c² + c),       A + B + C = 1
//! ψ_a(i) = Σ c_n iⁿ,  ψ_m(i) = Σ d_n iⁿ   (n = 1..N)
//! ```
//!
//! This is Eq. (9) exactly: `ψ(0°) = L_u i`, `ψ(15°) = ψ_m(i)`, `ψ(30°) = ψ_a(i)` for the 8/6
//! machine (N_r = 6); for any N_r the same three electrical positions, unaligned, midway and
//! aligned, at 0, 90° and 180° of `x`.
//!
//! # Co-energy, torque and the incremental inductance (Eq. 12–13 with E8, E10)
//!
//! ```text
//! W′(θ, i) = ∫₀ⁱ ψ di = A W_a(i) + B W_m(i) + C L_u i²/2,   W_a = Σ c_n i^{n+1}/(n+1)
//! T(θ, i)  = ∂W′/∂θ  = A′ W_a + B′ W_m + C′ L_u i²/2
//! A′ = N_r s(½ − c),  B′ = 2 N_r s c,  C′ = −N_r s(c + ½)
//! ∂ψ/∂i    = A ψ_a′ + B ψ_m′ + C L_u,     ∂ψ/∂θ = A′ ψ_a + B′ ψ_m + C′ L_u i
//! ```
//!
//! The co-energy has terms up to i^{N+1} (E10). Outside the fitted range `[0, i_fit]` each flux
//! curve continues as its tangent at `i_fit` (a constant incremental inductance, the behaviour
//! of a saturated iron path), and `ψ(−i) = −ψ(i)`.
//!
//! A tabulated `ψ(θ_j, i_m)` (from FEA or a measurement) over 0–180°/N_r (unaligned to aligned:
//! 0–30° for N_r = 6) and 0–i_max is the other
//! option: it is interpolated by a tensor-product Catmull–Rom cubic, with the mirror symmetries
//! about the unaligned and aligned positions and `ψ(−i) = −ψ(i)`; its co-energy is the exact
//! integral of the same interpolant, so `T = ∂W′/∂θ` and `ψ = ∂W′/∂i` hold to rounding.
//!
//! # The generic model (from five figures of a data sheet)
//!
//! From the unaligned inductance L_u, the aligned unsaturated inductance L_a, the aligned
//! saturated inductance L_s, the maximum current i_max and the flux linkage ψ_max at i_max with
//! the rotor aligned, the aligned curve is a line plus a saturating exponential, as in the
//! generic switched reluctance machine of Simscape Electrical:
//!
//! ```text
//! ψ_a(i) = L_s i + ψ_k (1 − e^{−K i}),   ψ_a′(0) = L_s + ψ_k K = L_a,   ψ_a(i_max) = ψ_max
//! ```
//!
//! Both conditions hold exactly: with x = K i_max, (1 − e^{−x})/x = (ψ_max − L_s i_max) /
//! ((L_a − L_s) i_max) =: r fixes x (a unique root for 0 < r < 1, i.e. L_s < ψ_max/i_max < L_a;
//! solved by Newton's method to rounding), then K = x/i_max and ψ_k = (L_a − L_s)/K. Simscape
//! takes ψ_k = ψ_max − L_s i_max, which meets ψ_max only as e^{−K i_max} → 0; this form meets it
//! exactly. The angle enters through `f(θ) = (1 − cos N_r θ)/2` (0 unaligned, 1 aligned), and
//! everything follows from one co-energy, so `T = ∂W′/∂θ` and `ψ = ∂W′/∂i` hold exactly:
//!
//! ```text
//! ψ(θ, i)  = L_u i + (ψ_a(i) − L_u i) f(θ)
//! W′(θ, i) = L_u i²/2 + (W_a(i) − L_u i²/2) f(θ),   W_a = L_s i²/2 + ψ_k (i − (1 − e^{−K i})/K)
//! T(θ, i)  = (W_a(i) − L_u i²/2) f′(θ),   f′ = (N_r/2) sin N_r θ
//! ```
//!

use serde::{Deserialize, Serialize};

use super::MAX_PHASES;
use crate::error::Result;
use crate::math::fmin;
use crate::params::{check, invalid};
use crate::units::deg_to_rad;

/// How the flux linkage ψ(θ, i) of one phase is given.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum MagneticsSpec {
    /// Paper Eq. (9): the three-position Fourier model from the aligned and midway flux
    /// polynomials and the unaligned inductance (E9, §2).
    Fourier {
        /// L_u — unaligned inductance \[H\]. Assumption, docs/MODEL.md §0.2 (default: 5e-3).
        #[serde(default = "default_l_u")]
        l_u: f64,
        /// c_1..c_N — aligned flux ψ_a(i) = Σ c_n iⁿ \[Wb/Aⁿ\]. docs/MODEL.md §0.2.
        #[serde(default = "default_psi_aligned")]
        psi_aligned: Vec<f64>,
        /// d_1..d_N — midway flux ψ_m(i) = Σ d_n iⁿ \[Wb/Aⁿ\]. docs/MODEL.md §0.2.
        #[serde(default = "default_psi_midway")]
        psi_midway: Vec<f64>,
        /// Upper end of the fitted current range \[A\]; above it each curve continues as its
        /// tangent (default: 30).
        #[serde(default = "default_fit_current")]
        fit_current_max: f64,
    },
    /// The generic model from five data-sheet figures (module docs).
    Generic {
        /// L_u — unaligned inductance \[H\] (default: 5e-3, the Fourier model's).
        #[serde(default = "default_l_u")]
        l_unaligned: f64,
        /// L_a — aligned unsaturated inductance \[H\] (default: 0.059326, the slope at 0 of the
        /// Fourier model's aligned curve).
        #[serde(default = "default_generic_l_aligned")]
        l_aligned: f64,
        /// L_s — aligned saturated inductance \[H\] (default: 0.0073383, that curve's slope at
        /// 30 A).
        #[serde(default = "default_generic_l_saturated")]
        l_saturated: f64,
        /// i_max — maximum current \[A\] (default: 30).
        #[serde(default = "default_fit_current")]
        max_current: f64,
        /// ψ_max — aligned flux linkage at i_max \[Wb\] (default: 0.52718, that curve at 30 A).
        #[serde(default = "default_generic_max_flux")]
        max_flux: f64,
    },
    /// A table ψ(θ_j, i_m) \[Wb\] on a uniform grid: θ from 0° (unaligned) to 180°/N_r (aligned;
    /// 30° for the 8/6 machine), i from 0 to `current_max`; `flux[j][m]`, one row per angle,
    /// `flux[j][0] = 0`.
    Table {
        /// Number of angle rows spanning 0–180°/N_r is `flux.len()`; the largest current \[A\].
        current_max: f64,
        /// ψ \[Wb\], rows by angle (0..180°/N_r uniformly), columns by current (0..current_max
        /// uniformly).
        flux: Vec<Vec<f64>>,
    },
}

fn default_l_u() -> f64 {
    5e-3
}
fn default_psi_aligned() -> Vec<f64> {
    vec![5.932600e-02, -3.838135e-03, 1.578709e-04, -3.537548e-06, 3.311214e-08]
}
fn default_psi_midway() -> Vec<f64> {
    vec![2.495373e-02, -9.289215e-04, 2.735912e-05, -4.821426e-07, 3.850686e-09]
}
fn default_fit_current() -> f64 {
    30.0
}
fn default_generic_l_aligned() -> f64 {
    5.932600e-02
}
fn default_generic_l_saturated() -> f64 {
    7.338313e-03
}
fn default_generic_max_flux() -> f64 {
    0.527_183_922
}

impl Default for MagneticsSpec {
    fn default() -> Self {
        MagneticsSpec::Fourier {
            l_u: default_l_u(),
            psi_aligned: default_psi_aligned(),
            psi_midway: default_psi_midway(),
            fit_current_max: default_fit_current(),
        }
    }
}

/// ψ, its partial derivatives, the co-energy and the torque of one phase at one (θ, i).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PhasePoint {
    /// ψ — flux linkage \[Wb\].
    pub psi: f64,
    /// ∂ψ/∂i — incremental inductance \[H\].
    pub dpsi_di: f64,
    /// ∂ψ/∂θ \[Wb/rad\].
    pub dpsi_dtheta: f64,
    /// W′ — co-energy \[J\].
    pub coenergy: f64,
    /// T = ∂W′/∂θ — phase torque \[N·m\].
    pub torque: f64,
}

impl PhasePoint {
    /// W = ψ i − W′ — stored magnetic energy \[J\].
    pub fn energy(&self, i: f64) -> f64 {
        self.psi * i - self.coenergy
    }
}

/// Largest number of polynomial terms of a flux curve.
pub const MAX_FLUX_TERMS: usize = 8;

/// The Fourier magnetics of paper Eq. (9): both flux polynomials with their derivative and
/// integral coefficients precomputed (no division in the hot loop), evaluated for the four
/// phases in lock-step (four independent Horner chains per coefficient: the phases pipeline).
#[derive(Debug, Clone, PartialEq)]
pub struct FourierMagnetics {
    /// L_u \[H\].
    pub l_u: f64,
    /// Fitted current range \[A\].
    pub i_fit: f64,
    /// N_r — rotor poles, the factor of the angle derivatives.
    pub n_r: f64,
    // 2 N_r and −N_r, the other factors (the same products, fewer operations per lane).
    two_n_r: f64,
    neg_n_r: f64,
    n: usize,
    // [aligned, midway] × (c_n, n c_n, c_n/(n+1)), zero-padded to the longer polynomial.
    c: [[f64; MAX_FLUX_TERMS]; 2],
    dc: [[f64; MAX_FLUX_TERMS]; 2],
    wc: [[f64; MAX_FLUX_TERMS]; 2],
}

/// ψ, ∂ψ/∂i, ∂ψ/∂θ, W′ and T of `M` phases (structure of arrays).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PhasePoints<const M: usize = MAX_PHASES> {
    /// ψ \[Wb\].
    pub psi: [f64; M],
    /// ∂ψ/∂i \[H\].
    pub dpsi_di: [f64; M],
    /// ∂ψ/∂θ \[Wb/rad\].
    pub dpsi_dtheta: [f64; M],
    /// W′ \[J\].
    pub coenergy: [f64; M],
    /// T \[N·m\].
    pub torque: [f64; M],
}

impl<const M: usize> Default for PhasePoints<M> {
    fn default() -> Self {
        Self { psi: [0.0; M], dpsi_di: [0.0; M], dpsi_dtheta: [0.0; M], coenergy: [0.0; M], torque: [0.0; M] }
    }
}

impl<const M: usize> PhasePoints<M> {
    /// Lane `k` as one point.
    pub fn lane(&self, k: usize) -> PhasePoint {
        PhasePoint {
            psi: self.psi[k],
            dpsi_di: self.dpsi_di[k],
            dpsi_dtheta: self.dpsi_dtheta[k],
            coenergy: self.coenergy[k],
            torque: self.torque[k],
        }
    }
}

impl FourierMagnetics {
    /// From the aligned and midway coefficients (each at most [`MAX_FLUX_TERMS`]), L_u \[H\],
    /// the fitted current range \[A\] and the rotor poles N_r.
    pub fn new(l_u: f64, aligned: &[f64], midway: &[f64], i_fit: f64, n_r: f64) -> Self {
        let n = aligned.len().max(midway.len()).min(MAX_FLUX_TERMS);
        let mut m = Self {
            l_u,
            i_fit,
            n_r,
            two_n_r: 2.0 * n_r,
            neg_n_r: -n_r,
            n,
            c: [[0.0; MAX_FLUX_TERMS]; 2],
            dc: [[0.0; MAX_FLUX_TERMS]; 2],
            wc: [[0.0; MAX_FLUX_TERMS]; 2],
        };
        for (curve, coef) in [aligned, midway].into_iter().enumerate() {
            for (k, &ck) in coef.iter().take(MAX_FLUX_TERMS).enumerate() {
                let order = (k + 1) as f64;
                m.c[curve][k] = ck;
                m.dc[curve][k] = order * ck;
                m.wc[curve][k] = ck / (order + 1.0);
            }
        }
        m
    }

    /// (ψ, dψ/di, ∫₀ⁱ ψ di) of both flux curves (`[aligned, midway]`) at the four currents
    /// `i` ≥ 0: the polynomial up to i_fit, its tangent beyond. Dispatches to a version with the
    /// polynomial length fixed at compile time, so the 6·M Horner chains unroll and pipeline:
    /// five terms (the default and every preset) or [`MAX_FLUX_TERMS`]. A shorter polynomial runs
    /// in the longer version to the same bits: its missing leading coefficients are zero, and
    /// Horner's rule from a zero stays at +0 (`0·i + 0`, with i ≥ 0) until the first real
    /// coefficient, which it then takes exactly (tested). One version per length would multiply
    /// the hot loop's code by eight at every evaluation (docs/PERFORMANCE.md).
    #[inline(always)]
    fn curves<const M: usize>(&self, i: &[f64; M]) -> [[[f64; M]; 3]; 2] {
        match self.n {
            5 => self.curves_n::<5, M>(i),
            _ => self.curves_n::<MAX_FLUX_TERMS, M>(i),
        }
    }

    #[inline(always)]
    fn curves_n<const N: usize, const M: usize>(&self, i: &[f64; M]) -> [[[f64; M]; 3]; 2] {
        // Inside the fitted range (always, in practice: the chopping limit is below it) the
        // polynomials alone; beyond it, the tangent continuation.
        let beyond = i.iter().any(|&x| x > self.i_fit);
        let mut ic = *i;
        if beyond {
            for x in &mut ic {
                *x = fmin(*x, self.i_fit);
            }
        }
        let mut out = [[[0.0; M]; 3]; 2];
        for (curve, o) in out.iter_mut().enumerate() {
            let (c, dc, wc) = (&self.c[curve], &self.dc[curve], &self.wc[curve]);
            // Local accumulators (not slices of `out`): the chains stay in registers.
            let (mut p, mut dp, mut w) = ([0.0; M], [0.0; M], [0.0; M]);
            for n in (0..N).rev() {
                for k in 0..M {
                    p[k] = p[k] * ic[k] + c[n];
                    dp[k] = dp[k] * ic[k] + dc[n];
                    w[k] = w[k] * ic[k] + wc[n];
                }
            }
            for k in 0..M {
                p[k] *= ic[k];
                w[k] *= ic[k] * ic[k];
            }
            if beyond {
                for k in 0..M {
                    let d = i[k] - ic[k];
                    w[k] += p[k] * d + 0.5 * dp[k] * d * d;
                    p[k] += dp[k] * d;
                }
            }
            *o = [p, dp, w];
        }
        out
    }

    /// The points of `M` phases at currents `i` ≥ 0 with `c, s = cos, sin(N_r θ_k)`.
    #[inline(always)]
    pub fn eval_phases<const M: usize>(&self, c: &[f64; M], s: &[f64; M], i: &[f64; M]) -> PhasePoints<M> {
        let [[pa, dpa, wa], [pm, dpm, wm]] = self.curves(i);
        let mut o = PhasePoints::<M>::default();
        let (n_r, two_n_r, neg_n_r) = (self.n_r, self.two_n_r, self.neg_n_r);
        for k in 0..M {
            let (ck, sk) = (c[k], s[k]);
            let a = 0.5 * (ck * ck - ck);
            let b = sk * sk;
            let cc = 0.5 * (ck * ck + ck);
            let da = n_r * sk * (0.5 - ck);
            let db = two_n_r * sk * ck;
            let dcc = neg_n_r * sk * (ck + 0.5);
            let lu_i = self.l_u * i[k];
            let wu = 0.5 * self.l_u * i[k] * i[k];
            o.psi[k] = a * pa[k] + b * pm[k] + cc * lu_i;
            o.coenergy[k] = a * wa[k] + b * wm[k] + cc * wu;
            o.dpsi_di[k] = a * dpa[k] + b * dpm[k] + cc * self.l_u;
            o.dpsi_dtheta[k] = da * pa[k] + db * pm[k] + dcc * lu_i;
            o.torque[k] = da * wa[k] + db * wm[k] + dcc * wu;
        }
        o
    }
}

/// A tabulated ψ(θ, i), interpolated by tensor-product Catmull–Rom (module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct FluxTable {
    /// Rows by angle (0..180°/N_r), columns by current (0..i_max).
    flux: Vec<Vec<f64>>,
    /// α_r — the rotor pole pitch \[rad\].
    pitch: f64,
    /// ∫₀^{i_m} ψ di along each row, at every node.
    cum: Vec<Vec<f64>>,
    h_theta: f64,
    h_i: f64,
}

/// Catmull–Rom weights at u ∈ \[0, 1\] for nodes j−1, j, j+1, j+2: value, d/du, ∫₀ᵘ.
#[inline]
fn catmull_rom(u: f64) -> ([f64; 4], [f64; 4], [f64; 4]) {
    let u2 = u * u;
    let u3 = u2 * u;
    let u4 = u3 * u;
    let w = [0.5 * (-u3 + 2.0 * u2 - u), 0.5 * (3.0 * u3 - 5.0 * u2 + 2.0), 0.5 * (-3.0 * u3 + 4.0 * u2 + u), 0.5 * (u3 - u2)];
    let d = [0.5 * (-3.0 * u2 + 4.0 * u - 1.0), 0.5 * (9.0 * u2 - 10.0 * u), 0.5 * (-9.0 * u2 + 8.0 * u + 1.0), 0.5 * (3.0 * u2 - 2.0 * u)];
    let s = [
        0.5 * (-0.25 * u4 + 2.0 / 3.0 * u3 - 0.5 * u2),
        0.5 * (0.75 * u4 - 5.0 / 3.0 * u3 + 2.0 * u),
        0.5 * (-0.75 * u4 + 4.0 / 3.0 * u3 + 0.5 * u2),
        0.5 * (0.25 * u4 - 1.0 / 3.0 * u3),
    ];
    (w, d, s)
}

impl FluxTable {
    /// Builds the table for N_r rotor poles; `flux[j][m]` at θ_j = j·(180°/N_r)/(rows−1),
    /// i_m = m·current_max/(cols−1).
    pub fn new(current_max: f64, flux: Vec<Vec<f64>>, n_r: f64) -> Self {
        let rows = flux.len();
        let cols = flux[0].len();
        let h_theta = deg_to_rad(180.0 / n_r) / (rows - 1) as f64;
        let h_i = current_max / (cols - 1) as f64;
        let mut table = Self { flux, pitch: std::f64::consts::TAU / n_r, cum: Vec::new(), h_theta, h_i };
        let (_, _, s1) = catmull_rom(1.0);
        let cum = (0..rows)
            .map(|r| {
                let mut acc = vec![0.0; cols];
                for m in 0..cols - 1 {
                    let seg: f64 = (0..4).map(|q| s1[q] * table.node(r, m as isize - 1 + q as isize)).sum();
                    acc[m + 1] = acc[m] + seg * h_i;
                }
                acc
            })
            .collect();
        table.cum = cum;
        table
    }

    /// Node value with the ghost rules: quadratic extrapolation below i = 0 (exact for the
    /// i and i² terms of a flux curve, so the first segment is as accurate as the others;
    /// negative currents are handled by odd symmetry, not by this node), linear beyond i_max.
    #[inline]
    fn node(&self, r: usize, m: isize) -> f64 {
        let row = &self.flux[r];
        let n = row.len() as isize;
        if m < 0 {
            3.0 * row[0] - 3.0 * row[1] + row[2]
        } else if m >= n {
            let last = row[(n - 1) as usize];
            last + (m - n + 1) as f64 * (last - row[(n - 2) as usize])
        } else {
            row[m as usize]
        }
    }

    /// (ψ, ∂ψ/∂i, ∫₀ⁱ ψ di) along row `r`, for i ≥ 0.
    #[inline]
    fn row_eval(&self, r: usize, i: f64) -> (f64, f64, f64) {
        let cols = self.flux[r].len();
        let u_all = i / self.h_i;
        if u_all >= (cols - 1) as f64 {
            // Tangent continuation beyond the table (the Catmull–Rom end slope).
            let last = self.flux[r][cols - 1];
            let slope = (last - self.flux[r][cols - 2]) / self.h_i;
            let d = i - (cols - 1) as f64 * self.h_i;
            return (last + slope * d, slope, self.cum[r][cols - 1] + last * d + 0.5 * slope * d * d);
        }
        let m = u_all as usize;
        let u = u_all - m as f64;
        let (w, dw, sw) = catmull_rom(u);
        let mut p = 0.0;
        let mut dp = 0.0;
        let mut s = 0.0;
        for q in 0..4 {
            let f = self.node(r, m as isize - 1 + q as isize);
            p += w[q] * f;
            dp += dw[q] * f;
            s += sw[q] * f;
        }
        (p, dp / self.h_i, self.cum[r][m] + s * self.h_i)
    }

    /// The phase point at electrical position `theta_k` ∈ [0, α_r) \[rad\] and current `i` \[A\].
    #[inline]
    fn eval(&self, theta_k: f64, i: f64) -> PhasePoint {
        // Mirror α_r/2..α_r onto α_r/2..0: ψ is even about the aligned position.
        let half = 0.5 * self.pitch;
        let (th, sign) = if theta_k <= half { (theta_k, 1.0) } else { (self.pitch - theta_k, -1.0) };
        let rows = self.flux.len();
        let v_all = (th / self.h_theta).clamp(0.0, (rows - 1) as f64);
        let j = (v_all as usize).min(rows - 2);
        let v = v_all - j as f64;
        let (w, dw, _) = catmull_rom(v);
        let a = i.abs();
        let mut pt = PhasePoint::default();
        for q in 0..4 {
            // Ghost rows by the even symmetry about the unaligned and aligned positions.
            let r = j as isize - 1 + q as isize;
            let r = if r < 0 {
                (-r) as usize
            } else if r as usize >= rows {
                2 * (rows - 1) - r as usize
            } else {
                r as usize
            };
            let (p, dp, s) = self.row_eval(r, a);
            pt.psi += w[q] * p;
            pt.dpsi_di += w[q] * dp;
            pt.coenergy += w[q] * s;
            pt.dpsi_dtheta += dw[q] * p / self.h_theta;
            pt.torque += dw[q] * s / self.h_theta;
        }
        pt.dpsi_dtheta *= sign;
        pt.torque *= sign;
        // ψ and ∂ψ/∂θ are odd in i, the rest even.
        if i < 0.0 {
            pt.psi = -pt.psi;
            pt.dpsi_dtheta = -pt.dpsi_dtheta;
        }
        pt
    }
}

/// The generic model (module docs), built.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GenericMagnetics {
    n_r: f64,
    l_u: f64,
    l_s: f64,
    psi_k: f64,
    k: f64,
    i_max: f64,
}

impl GenericMagnetics {
    /// From validated figures (L_s < ψ_max/i_max < L_a) for N_r rotor poles.
    pub fn new(l_u: f64, l_a: f64, l_s: f64, i_max: f64, psi_max: f64, n_r: f64) -> Self {
        // (1 − e^{−x})/x = r by Newton's method from the side where g is convex: g is
        // decreasing and convex, so from x₀ below the root the iterates increase monotonically.
        let r = (psi_max - l_s * i_max) / ((l_a - l_s) * i_max);
        let g = |x: f64| if x < 1e-8 { 1.0 - 0.5 * x } else { -(-x).exp_m1() / x };
        let dg = |x: f64| if x < 1e-8 { -0.5 } else { ((-x).exp() * (x + 1.0) - 1.0) / (x * x) };
        let mut x = 0.0;
        for _ in 0..200 {
            let step = (g(x) - r) / dg(x);
            x -= step;
            if step.abs() <= 1e-15 * x.abs().max(1.0) {
                break;
            }
        }
        let k = x / i_max;
        Self { n_r, l_u, l_s, psi_k: (l_a - l_s) / k, k, i_max }
    }

    /// (ψ_a, ψ_a′, W_a) at i ≥ 0.
    #[inline]
    fn aligned(&self, i: f64) -> (f64, f64, f64) {
        let x = self.k * i;
        let e = (-x).exp();
        // i − (1 − e^{−x})/K = (x − (1 − e^{−x}))/K, by its series where it cancels.
        let tail = if x < 1e-3 { x * x * (0.5 - x * (1.0 / 6.0 - x * (1.0 / 24.0 - x / 120.0))) } else { x + (-x).exp_m1() };
        (self.l_s * i - self.psi_k * (-x).exp_m1(), self.l_s + self.psi_k * self.k * e, 0.5 * self.l_s * i * i + self.psi_k * tail / self.k)
    }

    /// The phase point at `c, s = cos, sin(N_r θ_k)` and current `i` ≥ 0.
    #[inline]
    fn point(&self, c: f64, s: f64, i: f64) -> PhasePoint {
        let (pa, dpa, wa) = self.aligned(i);
        let (f, df) = (0.5 * (1.0 - c), 0.5 * self.n_r * s);
        let (lu_i, wu) = (self.l_u * i, 0.5 * self.l_u * i * i);
        PhasePoint {
            psi: lu_i + (pa - lu_i) * f,
            dpsi_di: self.l_u + (dpa - self.l_u) * f,
            dpsi_dtheta: (pa - lu_i) * df,
            coenergy: wu + (wa - wu) * f,
            torque: (wa - wu) * df,
        }
    }
}

/// The built magnetics of one phase.
#[derive(Debug, Clone, PartialEq)]
#[allow(clippy::large_enum_variant)] // the hot loop reads the Fourier data in place, no pointer chase
pub enum Magnetics {
    /// Paper Eq. (9).
    Fourier(FourierMagnetics),
    /// Tabulated ψ(θ, i).
    Table(FluxTable),
    /// The generic model from five figures.
    Generic(GenericMagnetics),
}

impl Magnetics {
    /// Builds from a validated spec for a machine of N_r rotor poles `n_r`.
    pub fn new(spec: &MagneticsSpec, n_r: f64) -> Self {
        match spec {
            MagneticsSpec::Fourier { l_u, psi_aligned, psi_midway, fit_current_max } => {
                Magnetics::Fourier(FourierMagnetics::new(*l_u, psi_aligned, psi_midway, *fit_current_max, n_r))
            }
            MagneticsSpec::Table { current_max, flux } => Magnetics::Table(FluxTable::new(*current_max, flux.clone(), n_r)),
            MagneticsSpec::Generic { l_unaligned, l_aligned, l_saturated, max_current, max_flux } => {
                Magnetics::Generic(GenericMagnetics::new(*l_unaligned, *l_aligned, *l_saturated, *max_current, *max_flux, n_r))
            }
        }
    }

    /// N_r — the rotor poles the magnetics were built for.
    pub fn n_r(&self) -> f64 {
        match self {
            Magnetics::Fourier(f) => f.n_r,
            Magnetics::Table(t) => std::f64::consts::TAU / t.pitch,
            Magnetics::Generic(g) => g.n_r,
        }
    }

    /// The phase point at electrical position `theta_k` ∈ [0, α_r) \[rad\] and current `i` \[A\]
    /// (ψ and ∂ψ/∂θ odd in i, the rest even).
    pub fn eval(&self, theta_k: f64, i: f64) -> PhasePoint {
        match self {
            Magnetics::Fourier(f) => {
                let (s, c) = (f.n_r * theta_k).sin_cos();
                let mut p = f.eval_phases::<1>(&[c], &[s], &[i.abs()]).lane(0);
                if i < 0.0 {
                    p.psi = -p.psi;
                    p.dpsi_dtheta = -p.dpsi_dtheta;
                }
                p
            }
            Magnetics::Table(t) => t.eval(theta_k, i),
            Magnetics::Generic(g) => {
                let (s, c) = (g.n_r * theta_k).sin_cos();
                let mut p = g.point(c, s, i.abs());
                if i < 0.0 {
                    p.psi = -p.psi;
                    p.dpsi_dtheta = -p.dpsi_dtheta;
                }
                p
            }
        }
    }

    /// The points of `M` phases at electrical positions `angles` \[rad\] with
    /// `c, s = cos, sin(N_r θ_k)` and currents `i` ≥ 0.
    #[inline(always)]
    pub fn eval_phases<const M: usize>(&self, angles: &[f64; M], c: &[f64; M], s: &[f64; M], i: &[f64; M]) -> PhasePoints<M> {
        match self {
            Magnetics::Fourier(f) => f.eval_phases(c, s, i),
            Magnetics::Table(t) => {
                let mut o = PhasePoints::<M>::default();
                for k in 0..M {
                    if i[k] > 0.0 {
                        let p = t.eval(angles[k], i[k]);
                        (o.psi[k], o.dpsi_di[k], o.dpsi_dtheta[k], o.coenergy[k], o.torque[k]) =
                            (p.psi, p.dpsi_di, p.dpsi_dtheta, p.coenergy, p.torque);
                    } else {
                        o.dpsi_di[k] = t.eval(angles[k], 0.0).dpsi_di;
                    }
                }
                o
            }
            Magnetics::Generic(g) => {
                let mut o = PhasePoints::<M>::default();
                for k in 0..M {
                    let p = g.point(c[k], s[k], i[k]);
                    (o.psi[k], o.dpsi_di[k], o.dpsi_dtheta[k], o.coenergy[k], o.torque[k]) =
                        (p.psi, p.dpsi_di, p.dpsi_dtheta, p.coenergy, p.torque);
                }
                o
            }
        }
    }

    /// The top of the current range the magnetics were fitted or tabulated over \[A\]; beyond it
    /// each flux curve continues along its tangent, an extrapolation.
    pub fn fitted_current_max(&self) -> f64 {
        match self {
            Magnetics::Fourier(f) => f.i_fit,
            Magnetics::Table(t) => t.h_i * (t.flux[0].len() - 1) as f64,
            Magnetics::Generic(g) => g.i_max,
        }
    }

    /// Secant inductance ψ/i at (θ_k, i) \[H\] (i ≠ 0), as plotted in paper Fig. 3b.
    pub fn inductance(&self, theta_k: f64, i: f64) -> f64 {
        self.eval(theta_k, i).psi / i
    }
}

impl MagneticsSpec {
    /// Validates the spec for a machine of N_r rotor poles `n_r`; errors named under `prefix`.
    /// Beyond ranges, it checks on a grid over the unaligned-to-aligned half pitch 0–180°/N_r and
    /// 0–1.5·i_max that the incremental inductance stays positive, so the current equation is
    /// well posed everywhere.
    pub fn validate(&self, prefix: &str, n_r: f64) -> Result<()> {
        let (i_max, name) = match self {
            MagneticsSpec::Fourier { l_u, psi_aligned, psi_midway, fit_current_max } => {
                check(&format!("{prefix}.l_u"), *l_u)?;
                check(&format!("{prefix}.fit_current_max"), *fit_current_max)?;
                for (field, c) in [("psi_aligned", psi_aligned), ("psi_midway", psi_midway)] {
                    if c.is_empty() || c.len() > MAX_FLUX_TERMS || c.iter().any(|v| !v.is_finite()) {
                        return Err(invalid(
                            &format!("{prefix}.{field}"),
                            format!("{c:?}"),
                            format!("1 to {MAX_FLUX_TERMS} finite polynomial coefficients c_1..c_N"),
                        ));
                    }
                }
                (*fit_current_max, "the flux polynomials")
            }
            MagneticsSpec::Table { current_max, flux } => {
                check(&format!("{prefix}.current_max"), *current_max)?;
                let cols = flux.first().map_or(0, Vec::len);
                if flux.len() < 3 || cols < 3 || flux.iter().any(|r| r.len() != cols) {
                    return Err(invalid(
                        &format!("{prefix}.flux"),
                        format!("{} rows", flux.len()),
                        format!("at least 3 rows (angles 0..{}°) of equal length, each at least 3 currents (0..current_max)", 180.0 / n_r),
                    ));
                }
                for (j, row) in flux.iter().enumerate() {
                    if row.iter().any(|v| !v.is_finite()) || row[0] != 0.0 {
                        return Err(invalid(
                            &format!("{prefix}.flux[{j}]"),
                            format!("{row:?}"),
                            "finite values starting with ψ = 0 at i = 0",
                        ));
                    }
                }
                (*current_max, "the flux table")
            }
            MagneticsSpec::Generic { l_unaligned, l_aligned, l_saturated, max_current, max_flux } => {
                for (field, v) in [
                    ("l_unaligned", l_unaligned),
                    ("l_aligned", l_aligned),
                    ("l_saturated", l_saturated),
                    ("max_current", max_current),
                    ("max_flux", max_flux),
                ] {
                    check(&format!("{prefix}.{field}"), *v)?;
                }
                let secant = max_flux / max_current;
                if !(*l_saturated < secant && secant < *l_aligned) {
                    return Err(invalid(
                        &format!("{prefix}.max_flux"),
                        *max_flux,
                        format!(
                            "a flux whose secant inductance max_flux/max_current lies between l_saturated = {l_saturated} H and l_aligned = {l_aligned} H (now {secant} H): a saturating aligned curve"
                        ),
                    ));
                }
                if *l_unaligned >= *l_aligned {
                    return Err(invalid(
                        &format!("{prefix}.l_unaligned"),
                        *l_unaligned,
                        format!("an inductance below l_aligned = {l_aligned} H"),
                    ));
                }
                (*max_current, "the generic model")
            }
        };
        let m = Magnetics::new(self, n_r);
        let step_deg = 180.0 / n_r / 60.0;
        for a in 0..=60 {
            let th = deg_to_rad(a as f64 * step_deg);
            for k in 1..=60 {
                let i = i_max * 1.5 * k as f64 / 60.0;
                let p = m.eval(th, i);
                if p.dpsi_di.is_nan() || p.psi.is_nan() || p.dpsi_di <= 0.0 || p.psi <= 0.0 {
                    return Err(invalid(
                        prefix,
                        format!("ψ = {:.4e} Wb, ∂ψ/∂i = {:.4e} H at θ = {:.2}°, i = {i:.2} A", p.psi, p.dpsi_di, a as f64 * step_deg),
                        format!("{name} to give a positive flux and incremental inductance at every angle and current"),
                    ));
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// [`FourierMagnetics::curves`] runs a polynomial of any length but five in the longest
    /// version: its results must be those of the version of its own length, to the bit.
    #[test]
    fn padded_polynomials_are_bit_identical_to_their_own_length() {
        let aligned = [5.9e-2, -3.8e-3, 1.6e-4, -3.5e-6, 3.3e-8, -2.1e-10, 7.0e-13, -1.1e-15];
        let midway = [2.5e-2, -9.3e-4, 2.7e-5, -4.8e-7, 3.9e-9, -1.7e-11, 4.4e-14, -6.0e-17];
        // Inside the fitted range, at zero, and beyond it (the tangent continuation).
        let i = [0.0, 0.3, 17.25, 45.0];
        for n in 1..=MAX_FLUX_TERMS {
            let m = FourierMagnetics::new(5e-3, &aligned[..n], &midway[..n], 30.0, 6.0);
            let own = match n {
                1 => m.curves_n::<1, 4>(&i),
                2 => m.curves_n::<2, 4>(&i),
                3 => m.curves_n::<3, 4>(&i),
                4 => m.curves_n::<4, 4>(&i),
                5 => m.curves_n::<5, 4>(&i),
                6 => m.curves_n::<6, 4>(&i),
                7 => m.curves_n::<7, 4>(&i),
                _ => m.curves_n::<8, 4>(&i),
            };
            let got = m.curves::<4>(&i);
            for (curve, (a, b)) in own.iter().zip(&got).enumerate() {
                for (q, (x, y)) in a.iter().zip(b).enumerate() {
                    let (x, y) = (x.map(f64::to_bits), y.map(f64::to_bits));
                    assert_eq!(x, y, "{n} terms, curve {curve}, quantity {q}");
                }
            }
            // And the curves are not trivially zero (the comparison would then be empty).
            assert!(got[0][0][1] > 0.0 && got[1][2][3] != 0.0);
        }
    }
}

//! The switched reluctance in-wheel motor (paper §3): magnetics, phase electrical dynamics, the
//! asymmetric half-bridge converter, current chopping control and the unbalanced electromagnetic
//! force (UEMF) from air-gap eccentricity.
//!
//! # Machine and angles
//!
//! An 8/6 four-phase exterior-rotor SRM, direct drive: the rotor turns with the wheel, angle θ.
//! Phase `k` (1..4) sits at the electrical position
//!
//! ```text
//! θ_k = (θ + θ_0 − (k − 1)·15°) mod 60°,      0° unaligned, 30° aligned
//! ```
//!
//! (rotor pole pitch 360°/N_r = 60°, stroke 60°/4 = 15°; θ_0 the initial rotor angle).
//!
//! # Flux linkage (paper Eq. 7–9, parametrised as in MODEL-NOTES E9)
//!
//! With `x = N_r θ_k`, `c = cos x`, `s = sin x`:
//!
//! ```text
//! ψ(θ, i) = A(θ) ψ_a(i) + B(θ) ψ_m(i) + C(θ) L_u i,
//! A = ½(c² − c),  B = s²,  C = ½(c² + c),       A + B + C = 1
//! ψ_a(i) = Σ c_n iⁿ,  ψ_m(i) = Σ d_n iⁿ   (n = 1..N)
//! ```
//!
//! This is Eq. (9) exactly: `ψ(0°) = L_u i`, `ψ(15°) = ψ_m(i)`, `ψ(30°) = ψ_a(i)`.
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
//! A tabulated `ψ(θ_j, i_m)` (from FEA or a measurement) over 0–30° and 0–i_max is the other
//! option: it is interpolated by a tensor-product Catmull–Rom cubic, with the mirror symmetries
//! about the unaligned and aligned positions and `ψ(−i) = −ψ(i)`; its co-energy is the exact
//! integral of the same interpolant, so `T = ∂W′/∂θ` and `ψ = ∂W′/∂i` hold to rounding.
//!
//! # Electrical dynamics (Eq. 10–11 with E8) and the converter
//!
//! ```text
//! U_k = R i_k + ∂ψ/∂i · di_k/dt + ω ∂ψ/∂θ
//! ```
//!
//! integrated for the current with the incremental inductance. The asymmetric half bridge gives
//! `U_k ∈ {+V_dc (both switches on), 0 (one on: freewheel), −V_dc (both off: the diodes
//! conduct)}`; with both switches off and no current the phase is open (`i_k` stays 0, the diodes
//! block a reverse current).
//!
//! # UEMF (Eq. 14–16 with E11, E12)
//!
//! ```text
//! g_k  = k_u |T_k| δ_k                                   (|T_k|: magnetic pull is attractive)
//! F_uv = Σ g_k [1/(l_g + ε_y cos β_k) − 1/(l_g − ε_y cos β_k)] cos β_k
//! F_ul = Σ g_k [1/(l_g − ε_x sin β_k) − 1/(l_g + ε_x sin β_k)] sin β_k
//! ```
//!
//! δ_k is the stator/rotor pole overlap [rad]: `clamp((β_s + β_r)/2 − |θ_k − 30°|, 0, min(β_s, β_r))`.
//! `k_u` is a strength factor (1 = the paper's Eq. 14). `F_uv` acts `+F_uv` on the rotor and
//! `−F_uv` on the stator (the `F_d` of Eq. 1), with `ε_y = z_stator − z_rotor`: for `ε_y > 0` it
//! is negative, so it pulls the bodies further apart, a negative stiffness whose linearisation is
//! `k_u = (2/l_g²) Σ g_k cos² β_k`.

use serde::{Deserialize, Serialize};

use crate::control::{Controller, Inputs, Measurements};
use crate::error::{Result, check_range, invalid};
use crate::integrate::rk4_step;
use crate::math::{fclamp, fmax, fmin, sin_cos};
use crate::units::deg_to_rad;

/// Number of phases.
pub const N_PHASES: usize = 4;
/// N_r — rotor poles.
pub const ROTOR_POLES: f64 = 6.0;
/// Rotor pole pitch, 360°/N_r [rad].
pub const POLE_PITCH: f64 = std::f64::consts::TAU / ROTOR_POLES;
/// Stroke angle, one pole pitch over the four phases [rad].
pub const STROKE: f64 = POLE_PITCH / N_PHASES as f64;

// ---------------------------------------------------------------------------------------------
// Magnetics
// ---------------------------------------------------------------------------------------------

/// How the flux linkage ψ(θ, i) of one phase is given.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum MagneticsSpec {
    /// Paper Eq. (9): the three-position Fourier model from the aligned and midway flux
    /// polynomials and the unaligned inductance (MODEL-NOTES E9, §2).
    Fourier {
        /// L_u — unaligned inductance [H]. Assumption, MODEL-NOTES §2 (default: 5e-3).
        #[serde(default = "default_l_u")]
        l_u: f64,
        /// c_1..c_N — aligned flux ψ_a(i) = Σ c_n iⁿ [Wb/Aⁿ]. MODEL-NOTES §2.
        #[serde(default = "default_psi_aligned")]
        psi_aligned: Vec<f64>,
        /// d_1..d_N — midway flux ψ_m(i) = Σ d_n iⁿ [Wb/Aⁿ]. MODEL-NOTES §2.
        #[serde(default = "default_psi_midway")]
        psi_midway: Vec<f64>,
        /// Upper end of the fitted current range [A]; above it each curve continues as its
        /// tangent (default: 30).
        #[serde(default = "default_fit_current")]
        fit_current_max: f64,
    },
    /// A table ψ(θ_j, i_m) [Wb] on a uniform grid: θ from 0° (unaligned) to 30° (aligned), i from
    /// 0 to `current_max`; `flux[j][m]`, one row per angle, `flux[j][0] = 0`.
    Table {
        /// Number of angle rows spanning 0–30° is `flux.len()`; the largest current [A].
        current_max: f64,
        /// ψ [Wb], rows by angle (0..30° uniformly), columns by current (0..current_max uniformly).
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
    /// ψ — flux linkage [Wb].
    pub psi: f64,
    /// ∂ψ/∂i — incremental inductance [H].
    pub dpsi_di: f64,
    /// ∂ψ/∂θ [Wb/rad].
    pub dpsi_dtheta: f64,
    /// W′ — co-energy [J].
    pub coenergy: f64,
    /// T = ∂W′/∂θ — phase torque [N·m].
    pub torque: f64,
}

impl PhasePoint {
    /// W = ψ i − W′ — stored magnetic energy [J].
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
    /// L_u [H].
    pub l_u: f64,
    /// Fitted current range [A].
    pub i_fit: f64,
    n: usize,
    // [aligned, midway] × (c_n, n c_n, c_n/(n+1)), zero-padded to the longer polynomial.
    c: [[f64; MAX_FLUX_TERMS]; 2],
    dc: [[f64; MAX_FLUX_TERMS]; 2],
    wc: [[f64; MAX_FLUX_TERMS]; 2],
}

/// ψ, ∂ψ/∂i, ∂ψ/∂θ, W′ and T of the four phases (structure of arrays).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PhasePoints {
    /// ψ [Wb].
    pub psi: [f64; N_PHASES],
    /// ∂ψ/∂i [H].
    pub dpsi_di: [f64; N_PHASES],
    /// ∂ψ/∂θ [Wb/rad].
    pub dpsi_dtheta: [f64; N_PHASES],
    /// W′ [J].
    pub coenergy: [f64; N_PHASES],
    /// T [N·m].
    pub torque: [f64; N_PHASES],
}

impl PhasePoints {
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
    /// From the aligned and midway coefficients (each at most [`MAX_FLUX_TERMS`]), L_u [H] and
    /// the fitted current range [A].
    pub fn new(l_u: f64, aligned: &[f64], midway: &[f64], i_fit: f64) -> Self {
        let n = aligned.len().max(midway.len()).min(MAX_FLUX_TERMS);
        let mut m = Self { l_u, i_fit, n, c: [[0.0; MAX_FLUX_TERMS]; 2], dc: [[0.0; MAX_FLUX_TERMS]; 2], wc: [[0.0; MAX_FLUX_TERMS]; 2] };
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
    /// polynomial length fixed at compile time, so the 24 Horner chains unroll and pipeline.
    #[inline(always)]
    fn curves(&self, i: &[f64; N_PHASES]) -> [[[f64; N_PHASES]; 3]; 2] {
        match self.n {
            1 => self.curves_n::<1>(i),
            2 => self.curves_n::<2>(i),
            3 => self.curves_n::<3>(i),
            4 => self.curves_n::<4>(i),
            5 => self.curves_n::<5>(i),
            6 => self.curves_n::<6>(i),
            7 => self.curves_n::<7>(i),
            _ => self.curves_n::<8>(i),
        }
    }

    #[inline(always)]
    fn curves_n<const N: usize>(&self, i: &[f64; N_PHASES]) -> [[[f64; N_PHASES]; 3]; 2] {
        // Inside the fitted range (always, in practice: the chopping limit is below it) the
        // polynomials alone; beyond it, the tangent continuation.
        let beyond = i.iter().any(|&x| x > self.i_fit);
        let mut ic = *i;
        if beyond {
            for x in &mut ic {
                *x = fmin(*x, self.i_fit);
            }
        }
        let mut out = [[[0.0; N_PHASES]; 3]; 2];
        for (curve, o) in out.iter_mut().enumerate() {
            let (c, dc, wc) = (&self.c[curve], &self.dc[curve], &self.wc[curve]);
            let [p, dp, w] = o;
            for n in (0..N).rev() {
                for k in 0..N_PHASES {
                    p[k] = p[k] * ic[k] + c[n];
                    dp[k] = dp[k] * ic[k] + dc[n];
                    w[k] = w[k] * ic[k] + wc[n];
                }
            }
            for k in 0..N_PHASES {
                p[k] *= ic[k];
                w[k] *= ic[k] * ic[k];
            }
            if beyond {
                for k in 0..N_PHASES {
                    let d = i[k] - ic[k];
                    w[k] += p[k] * d + 0.5 * dp[k] * d * d;
                    p[k] += dp[k] * d;
                }
            }
        }
        out
    }

    /// The four phase points at currents `i` ≥ 0 with `c, s = cos, sin(N_r θ_k)`.
    #[inline(always)]
    pub fn eval4(&self, c: &[f64; N_PHASES], s: &[f64; N_PHASES], i: &[f64; N_PHASES]) -> PhasePoints {
        let [[pa, dpa, wa], [pm, dpm, wm]] = self.curves(i);
        let mut o = PhasePoints::default();
        for k in 0..N_PHASES {
            let (ck, sk) = (c[k], s[k]);
            let a = 0.5 * (ck * ck - ck);
            let b = sk * sk;
            let cc = 0.5 * (ck * ck + ck);
            let da = ROTOR_POLES * sk * (0.5 - ck);
            let db = 2.0 * ROTOR_POLES * sk * ck;
            let dcc = -ROTOR_POLES * sk * (ck + 0.5);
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
    /// Rows by angle (0..30°), columns by current (0..i_max).
    flux: Vec<Vec<f64>>,
    /// ∫₀^{i_m} ψ di along each row, at every node.
    cum: Vec<Vec<f64>>,
    h_theta: f64,
    h_i: f64,
}

/// Catmull–Rom weights at u ∈ [0, 1] for nodes j−1, j, j+1, j+2: value, d/du, ∫₀ᵘ.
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
    /// Builds the table; `flux[j][m]` at θ_j = j·30°/(rows−1), i_m = m·current_max/(cols−1).
    pub fn new(current_max: f64, flux: Vec<Vec<f64>>) -> Self {
        let rows = flux.len();
        let cols = flux[0].len();
        let h_theta = deg_to_rad(30.0) / (rows - 1) as f64;
        let h_i = current_max / (cols - 1) as f64;
        let mut table = Self { flux, cum: Vec::new(), h_theta, h_i };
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

    /// The phase point at electrical position `theta_k` ∈ [0, 60°) [rad] and current `i` [A].
    #[inline]
    fn eval(&self, theta_k: f64, i: f64) -> PhasePoint {
        // Mirror 30–60° onto 30–0°: ψ is even about the aligned position.
        let half = 0.5 * POLE_PITCH;
        let (th, sign) = if theta_k <= half { (theta_k, 1.0) } else { (POLE_PITCH - theta_k, -1.0) };
        let rows = self.flux.len();
        let v_all = (th / self.h_theta).clamp(0.0, (rows - 1) as f64);
        let j = (v_all as usize).min(rows - 2);
        let v = v_all - j as f64;
        let (w, dw, _) = catmull_rom(v);
        let a = i.abs();
        let mut pt = PhasePoint::default();
        for q in 0..4 {
            // Ghost rows by the even symmetry about 0° and 30°.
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

/// The built magnetics of one phase.
#[derive(Debug, Clone, PartialEq)]
#[allow(clippy::large_enum_variant)] // the hot loop reads the Fourier data in place, no pointer chase
pub enum Magnetics {
    /// Paper Eq. (9).
    Fourier(FourierMagnetics),
    /// Tabulated ψ(θ, i).
    Table(FluxTable),
}

impl Magnetics {
    /// Builds from a validated spec.
    pub fn new(spec: &MagneticsSpec) -> Self {
        match spec {
            MagneticsSpec::Fourier { l_u, psi_aligned, psi_midway, fit_current_max } => {
                Magnetics::Fourier(FourierMagnetics::new(*l_u, psi_aligned, psi_midway, *fit_current_max))
            }
            MagneticsSpec::Table { current_max, flux } => Magnetics::Table(FluxTable::new(*current_max, flux.clone())),
        }
    }

    /// The phase point at electrical position `theta_k` ∈ [0, 60°) [rad] and current `i` [A]
    /// (ψ and ∂ψ/∂θ odd in i, the rest even).
    pub fn eval(&self, theta_k: f64, i: f64) -> PhasePoint {
        match self {
            Magnetics::Fourier(f) => {
                let (s, c) = (ROTOR_POLES * theta_k).sin_cos();
                let mut p = f.eval4(&[c; N_PHASES], &[s; N_PHASES], &[i.abs(); N_PHASES]).lane(0);
                if i < 0.0 {
                    p.psi = -p.psi;
                    p.dpsi_dtheta = -p.dpsi_dtheta;
                }
                p
            }
            Magnetics::Table(t) => t.eval(theta_k, i),
        }
    }

    /// The four phase points at electrical positions `angles` [rad] with `c, s = cos, sin(N_r θ_k)`
    /// and currents `i` ≥ 0.
    #[inline(always)]
    pub fn eval4(&self, angles: &[f64; N_PHASES], c: &[f64; N_PHASES], s: &[f64; N_PHASES], i: &[f64; N_PHASES]) -> PhasePoints {
        match self {
            Magnetics::Fourier(f) => f.eval4(c, s, i),
            Magnetics::Table(t) => {
                let mut o = PhasePoints::default();
                for k in 0..N_PHASES {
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
        }
    }

    /// Secant inductance ψ/i at (θ_k, i) [H] (i ≠ 0), as plotted in paper Fig. 3b.
    pub fn inductance(&self, theta_k: f64, i: f64) -> f64 {
        self.eval(theta_k, i).psi / i
    }
}

impl MagneticsSpec {
    /// Validates the spec; errors named under `prefix`. Beyond ranges, it checks on a grid over
    /// 0–30° and 0–1.5·i_max that the incremental inductance stays positive, so the current
    /// equation is well posed everywhere.
    pub fn validate(&self, prefix: &str) -> Result<()> {
        let (i_max, name) = match self {
            MagneticsSpec::Fourier { l_u, psi_aligned, psi_midway, fit_current_max } => {
                check_range(&format!("{prefix}.l_u"), *l_u, 1e-6, 10.0)?;
                check_range(&format!("{prefix}.fit_current_max"), *fit_current_max, 0.1, 1e4)?;
                for (field, c) in [("psi_aligned", psi_aligned), ("psi_midway", psi_midway)] {
                    if c.is_empty() || c.len() > MAX_FLUX_TERMS || c.iter().any(|v| !v.is_finite()) {
                        return Err(invalid(
                            &format!("{prefix}.{field}"),
                            format!("{c:?}"),
                            "1 to 12 finite polynomial coefficients c_1..c_N",
                        ));
                    }
                }
                (*fit_current_max, "the flux polynomials")
            }
            MagneticsSpec::Table { current_max, flux } => {
                check_range(&format!("{prefix}.current_max"), *current_max, 0.1, 1e4)?;
                let cols = flux.first().map_or(0, Vec::len);
                if flux.len() < 3 || cols < 3 || flux.iter().any(|r| r.len() != cols) {
                    return Err(invalid(
                        &format!("{prefix}.flux"),
                        format!("{} rows", flux.len()),
                        "at least 3 rows (angles 0..30°) of equal length, each at least 3 currents (0..current_max)",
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
        };
        let m = Magnetics::new(self);
        for a in 0..=60 {
            let th = deg_to_rad(a as f64 * 0.5);
            for k in 1..=60 {
                let i = i_max * 1.5 * k as f64 / 60.0;
                let p = m.eval(th, i);
                if p.dpsi_di.is_nan() || p.psi.is_nan() || p.dpsi_di <= 0.0 || p.psi <= 0.0 {
                    return Err(invalid(
                        prefix,
                        format!("ψ = {:.4e} Wb, ∂ψ/∂i = {:.4e} H at θ = {:.1}°, i = {i:.2} A", p.psi, p.dpsi_di, a as f64 * 0.5),
                        format!("{name} to give a positive flux and incremental inductance at every angle and current"),
                    ));
                }
            }
        }
        Ok(())
    }
}

// ---------------------------------------------------------------------------------------------
// Parameters
// ---------------------------------------------------------------------------------------------

/// The machine: magnetics, electrical and geometric data.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SrmParams {
    /// Flux linkage model (default: the Fourier model of paper Eq. 9 with MODEL-NOTES §2 data).
    pub magnetics: MagneticsSpec,
    /// R — phase resistance [Ω]. Assumption, MODEL-NOTES §2 (default: 0.15).
    pub resistance: f64,
    /// V_dc — DC bus voltage [V]. Assumption, MODEL-NOTES §2 (default: 96).
    pub dc_voltage: f64,
    /// l_g — nominal air gap [m]. Paper §3.2 (default: 8e-4).
    pub air_gap: f64,
    /// β_s — stator pole arc [deg]. Assumption, MODEL-NOTES §2 (default: 21).
    pub stator_pole_arc_deg: f64,
    /// β_r — rotor pole arc [deg]. Assumption, MODEL-NOTES §2 (default: 23).
    pub rotor_pole_arc_deg: f64,
    /// β_1..β_4 — phase structure angles [deg]. Paper §3.2 (default: 0, 45, 90, 135).
    pub phase_structure_deg: [f64; N_PHASES],
    /// θ_0 — rotor angle at the start of the run [deg]; it shifts the UEMF phase (default: 0).
    pub initial_angle_deg: f64,
    /// k_u — UEMF strength factor on Eq. (14) [–]; 1 is the paper's equation. The one
    /// calibrated parameter: 0.643 makes ε_x = 0.4 lengthen the dry-asphalt stop by the paper's
    /// 24 % (docs/MODEL.md, `examples/uemf_calibration.rs`) (default: 0.643).
    pub uemf_scale: f64,
}

impl Default for SrmParams {
    fn default() -> Self {
        Self {
            magnetics: MagneticsSpec::default(),
            resistance: 0.15,
            dc_voltage: 96.0,
            air_gap: 8e-4,
            stator_pole_arc_deg: 21.0,
            rotor_pole_arc_deg: 23.0,
            phase_structure_deg: [0.0, 45.0, 90.0, 135.0],
            initial_angle_deg: 0.0,
            uemf_scale: 0.643,
        }
    }
}

impl SrmParams {
    /// Validates; errors named under `prefix`.
    pub fn validate(&self, prefix: &str) -> Result<()> {
        self.magnetics.validate(&format!("{prefix}.magnetics"))?;
        check_range(&format!("{prefix}.resistance"), self.resistance, 0.0, 100.0)?;
        check_range(&format!("{prefix}.dc_voltage"), self.dc_voltage, 1.0, 2000.0)?;
        check_range(&format!("{prefix}.air_gap"), self.air_gap, 1e-5, 0.01)?;
        check_range(&format!("{prefix}.stator_pole_arc_deg"), self.stator_pole_arc_deg, 1.0, 30.0)?;
        check_range(&format!("{prefix}.rotor_pole_arc_deg"), self.rotor_pole_arc_deg, 1.0, 30.0)?;
        for (k, b) in self.phase_structure_deg.iter().enumerate() {
            check_range(&format!("{prefix}.phase_structure_deg[{k}]"), *b, -360.0, 360.0)?;
        }
        check_range(&format!("{prefix}.initial_angle_deg"), self.initial_angle_deg, -360.0, 360.0)?;
        check_range(&format!("{prefix}.uemf_scale"), self.uemf_scale, 0.0, 10.0)
    }
}

/// What the converter does when the current rises above the band.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Chopping {
    /// Both switches off: −V_dc (paper's current chopping; default).
    Hard,
    /// One switch off: 0 V, the current freewheels.
    Soft,
}

/// Current chopping control (paper §3.3).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ChoppingParams {
    /// θ_on — turn-on angle [deg], 0° unaligned. Paper §3.3 (default: 28).
    pub theta_on_deg: f64,
    /// θ_off — turn-off angle [deg]. Paper §3.3 (default: 60).
    pub theta_off_deg: f64,
    /// i_ref — chopping current limit [A]. Paper §3.3 (default: 23).
    pub current_limit: f64,
    /// Full width of the hysteresis band around i_ref [A]. MODEL-NOTES §2 (default: 1, i.e. ±0.5).
    pub hysteresis_band: f64,
    /// Hard (−V_dc) or soft (0 V) chopping (default: hard).
    pub mode: Chopping,
    /// Sample period of the chopping controller [s]; a whole multiple of simulation.dt
    /// (default: 1e-5, 100 kHz).
    pub sample_period: f64,
    /// Wheel surface speed ω R_e below which the motor stops exciting [m/s], the regenerative
    /// cut-off of a production drive (≈ 5 km/h): near standstill the SRM's braking torque is a
    /// disturbance the slip PID, whose gains roll off at low speed, cannot reject, and it
    /// locks the wheel (docs/MODEL.md) (default: 1.5).
    pub cutoff_speed: f64,
}

impl Default for ChoppingParams {
    fn default() -> Self {
        Self {
            theta_on_deg: 28.0,
            theta_off_deg: 60.0,
            current_limit: 23.0,
            hysteresis_band: 1.0,
            mode: Chopping::Hard,
            sample_period: 1e-5,
            cutoff_speed: 1.5,
        }
    }
}

impl ChoppingParams {
    /// Validates; errors named under `prefix`.
    pub fn validate(&self, prefix: &str) -> Result<()> {
        check_range(&format!("{prefix}.theta_on_deg"), self.theta_on_deg, 0.0, 60.0)?;
        check_range(&format!("{prefix}.theta_off_deg"), self.theta_off_deg, self.theta_on_deg, 60.0).map_err(|_| {
            invalid(
                &format!("{prefix}.theta_off_deg"),
                self.theta_off_deg,
                format!("a number in ({}, 60] (after theta_on_deg)", self.theta_on_deg),
            )
        })?;
        if self.theta_off_deg <= self.theta_on_deg {
            return Err(invalid(
                &format!("{prefix}.theta_off_deg"),
                self.theta_off_deg,
                format!("a number in ({}, 60] (after theta_on_deg)", self.theta_on_deg),
            ));
        }
        check_range(&format!("{prefix}.current_limit"), self.current_limit, 0.0, 1e4)?;
        check_range(&format!("{prefix}.hysteresis_band"), self.hysteresis_band, 0.0, self.current_limit.max(1e-9))?;
        check_range(&format!("{prefix}.sample_period"), self.sample_period, 1e-7, 1e-3)?;
        check_range(&format!("{prefix}.cutoff_speed"), self.cutoff_speed, 0.0, 50.0)
    }
}

/// Air-gap eccentricity (paper §3.2, MODEL-NOTES E12, E14, E15).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Eccentricity {
    /// Static ε_x as a fraction of the air gap [–] (the paper's 0.4) (default: 0).
    pub static_x: f64,
    /// Static ε_y as a fraction of the air gap [–] (default: 0).
    pub static_y: f64,
    /// Dynamic ε_x(D) (MODEL-NOTES E15): `ε_x(t) = static + dynamic_x_scale · ε_y,dyn(t)`, a
    /// zero-mean signal with the variance of ε_y (scale 1) (default: false).
    pub dynamic_x: bool,
    /// Ratio of the std of ε_x(D) to that of ε_y [–] (default: 1).
    pub dynamic_x_scale: f64,
    /// Dynamic ε_y from the suspension, z_stator − z_rotor (E12, E14) (default: true).
    pub dynamic_y: bool,
}

impl Default for Eccentricity {
    fn default() -> Self {
        Self { static_x: 0.0, static_y: 0.0, dynamic_x: false, dynamic_x_scale: 1.0, dynamic_y: true }
    }
}

impl Eccentricity {
    /// Validates; errors named under `prefix`.
    pub fn validate(&self, prefix: &str) -> Result<()> {
        check_range(&format!("{prefix}.static_x"), self.static_x, -0.95, 0.95)?;
        check_range(&format!("{prefix}.static_y"), self.static_y, -0.95, 0.95)?;
        check_range(&format!("{prefix}.dynamic_x_scale"), self.dynamic_x_scale, 0.0, 10.0)
    }

    /// The eccentricity case in the paper's words: `none`, `static`, `dynamic` or `mixed`
    /// (counting the x direction, the one the paper varies; the dynamic ε_y is on by default).
    pub fn case(&self) -> &'static str {
        let s = self.static_x != 0.0 || self.static_y != 0.0;
        let d = self.dynamic_x || self.dynamic_y;
        match (s, d) {
            (false, false) => "none",
            (true, false) => "static",
            (false, true) => "dynamic",
            (true, true) => "mixed",
        }
    }
}

/// How the longitudinal UEMF enters the longitudinal balance (MODEL-NOTES E16).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LongitudinalUemf {
    /// Internal stator–rotor force: reacted in the bearing, no effect on the vehicle speed.
    None,
    /// Added to the vehicle's longitudinal force balance (what the paper's results imply):
    /// `M v̇ = F_x − F_roll − F_air − M g sin α + F_ul` (default).
    Paper,
}

/// The motor section of a scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MotorConfig {
    /// Whether the SRM is modelled; `false` leaves only the hydraulic brake (default: true).
    pub enabled: bool,
    /// The machine.
    pub srm: SrmParams,
    /// Current chopping control.
    pub control: ChoppingParams,
    /// Air-gap eccentricity.
    pub eccentricity: Eccentricity,
    /// Path of the longitudinal UEMF (MODEL-NOTES E16) (default: paper).
    pub longitudinal_uemf: LongitudinalUemf,
    /// Run a scenario that fails the static UEMF stability check (default: false).
    pub allow_unstable: bool,
}

impl Default for MotorConfig {
    fn default() -> Self {
        Self {
            enabled: true,
            srm: SrmParams::default(),
            control: ChoppingParams::default(),
            eccentricity: Eccentricity::default(),
            longitudinal_uemf: LongitudinalUemf::Paper,
            allow_unstable: false,
        }
    }
}

impl MotorConfig {
    /// Validates; errors named under `prefix`.
    pub fn validate(&self, prefix: &str) -> Result<()> {
        self.srm.validate(&format!("{prefix}.srm"))?;
        self.control.validate(&format!("{prefix}.control"))?;
        self.eccentricity.validate(&format!("{prefix}.eccentricity"))
    }
}

// ---------------------------------------------------------------------------------------------
// The built machine
// ---------------------------------------------------------------------------------------------

/// State of one half bridge.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum PhaseSwitch {
    /// Both switches off: −V_dc through the diodes while current flows, open at zero current.
    #[default]
    Off,
    /// Both switches on: +V_dc.
    On,
    /// One switch on: 0 V.
    Freewheel,
}

/// Everything the motor computes in one derivative evaluation.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct MotorOutputs {
    /// T_m — motor torque on the wheel [N·m] (negative brakes).
    pub torque: f64,
    /// T_k — phase torques [N·m].
    pub phase_torque: [f64; N_PHASES],
    /// U_k — phase voltages [V].
    pub phase_voltage: [f64; N_PHASES],
    /// ψ_k — phase flux linkages [Wb].
    pub phase_flux: [f64; N_PHASES],
    /// F_uv — vertical UEMF [N] (+ on the rotor).
    pub f_uv: f64,
    /// F_ul — longitudinal UEMF [N].
    pub f_ul: f64,
    /// ε_x — longitudinal eccentricity in use [m].
    pub eps_x: f64,
    /// ε_y — vertical eccentricity in use [m].
    pub eps_y: f64,
    /// P_e = Σ U_k i_k — electrical power drawn from the bus [W] (negative: returned).
    pub power_electrical: f64,
    /// P_cu = R Σ i_k² — copper loss [W].
    pub power_copper: f64,
    /// P_m = T_m ω — mechanical power delivered to the wheel [W] (negative when braking).
    pub power_mechanical: f64,
    /// W = Σ (ψ_k i_k − W′_k) — stored magnetic energy [J].
    pub magnetic_energy: f64,
}

/// The built SRM, ready for the derivative.
#[derive(Debug, Clone, PartialEq)]
pub struct Srm {
    /// Magnetics.
    pub magnetics: Magnetics,
    /// R [Ω].
    pub resistance: f64,
    /// V_dc [V].
    pub dc_voltage: f64,
    /// l_g [m].
    pub air_gap: f64,
    /// θ_0 [rad].
    pub initial_angle: f64,
    /// k_u [–].
    pub uemf_scale: f64,
    /// Eccentricity settings.
    pub eccentricity: Eccentricity,
    /// Longitudinal UEMF path.
    pub longitudinal: LongitudinalUemf,
    half_arc_sum: f64,
    min_arc: f64,
    cos_beta: [f64; N_PHASES],
    sin_beta: [f64; N_PHASES],
}

/// The electrical position θ_k ∈ [0, 60°) [rad] of each phase at rotor angle `theta` (θ_0 included).
#[inline]
pub fn phase_angles(theta: f64) -> [f64; N_PHASES] {
    // One reduction by truncation (neither the slow fmod nor a software floor), then each phase
    // steps back by a stroke.
    let mut base = theta - POLE_PITCH * ((theta / POLE_PITCH) as i64 as f64);
    if base < 0.0 {
        base += POLE_PITCH;
    }
    let base = fclamp(base, 0.0, POLE_PITCH);
    let mut a = [0.0; N_PHASES];
    for (k, ak) in a.iter_mut().enumerate() {
        let x = base - k as f64 * STROKE;
        *ak = if x < 0.0 { x + POLE_PITCH } else { x };
        if *ak >= POLE_PITCH {
            *ak -= POLE_PITCH;
        }
    }
    a
}

impl Srm {
    /// Builds from validated parameters.
    pub fn new(p: &SrmParams, eccentricity: Eccentricity, longitudinal: LongitudinalUemf) -> Self {
        let mut cos_beta = [0.0; N_PHASES];
        let mut sin_beta = [0.0; N_PHASES];
        for k in 0..N_PHASES {
            let b = deg_to_rad(p.phase_structure_deg[k]);
            cos_beta[k] = b.cos();
            sin_beta[k] = b.sin();
        }
        let (bs, br) = (deg_to_rad(p.stator_pole_arc_deg), deg_to_rad(p.rotor_pole_arc_deg));
        Self {
            magnetics: Magnetics::new(&p.magnetics),
            resistance: p.resistance,
            dc_voltage: p.dc_voltage,
            air_gap: p.air_gap,
            initial_angle: deg_to_rad(p.initial_angle_deg),
            uemf_scale: p.uemf_scale,
            eccentricity,
            longitudinal,
            half_arc_sum: 0.5 * (bs + br),
            min_arc: bs.min(br),
            cos_beta,
            sin_beta,
        }
    }

    /// δ — pole overlap [rad] at electrical position `theta_k` ∈ [0, 60°).
    #[inline]
    pub fn overlap(&self, theta_k: f64) -> f64 {
        fclamp(self.half_arc_sum - (theta_k - 0.5 * POLE_PITCH).abs(), 0.0, self.min_arc)
    }

    /// The eccentricities (ε_x, ε_y) [m] given the suspension's dynamic ε_y,dyn.
    #[inline]
    pub fn eccentricities(&self, eps_y_dyn: f64) -> (f64, f64) {
        let e = &self.eccentricity;
        let dyn_y = if e.dynamic_y { eps_y_dyn } else { 0.0 };
        let dyn_x = if e.dynamic_x { e.dynamic_x_scale * eps_y_dyn } else { 0.0 };
        (e.static_x * self.air_gap + dyn_x, e.static_y * self.air_gap + dyn_y)
    }

    /// The UEMF (F_uv, F_ul) [N] of paper Eq. (15)–(16) from the per-phase pull factors
    /// g_k = k_u |T_k| δ_k [N·m] and the eccentricities [m], in the two-fraction form of the paper
    /// (a reference for tests; the derivative uses the equivalent `−2e/(l_g² − e²)` form).
    pub fn uemf(&self, g: &[f64; N_PHASES], eps_x: f64, eps_y: f64) -> (f64, f64) {
        let lg = self.air_gap;
        let mut f_uv = 0.0;
        let mut f_ul = 0.0;
        for ((gk, cb), sb) in g.iter().zip(self.cos_beta).zip(self.sin_beta) {
            f_uv += (-gk / (lg - eps_y * cb) + gk / (lg + eps_y * cb)) * cb;
            f_ul += (gk / (lg - eps_x * sb) - gk / (lg + eps_x * sb)) * sb;
        }
        (f_uv, f_ul)
    }

    /// The motor part of the derivative: phase current rates `di`, and the outputs.
    /// `theta` and `omega` are the wheel angle and speed, `currents` the phase currents,
    /// `switches` the held converter states, `eps_y_dyn` the suspension's ε_y.
    #[inline(always)]
    pub fn derivative(
        &self,
        theta: f64,
        omega: f64,
        currents: &[f64; N_PHASES],
        switches: &[PhaseSwitch; N_PHASES],
        eps_y_dyn: f64,
        di: &mut [f64; N_PHASES],
    ) -> MotorOutputs {
        let mut o = MotorOutputs::default();
        let (eps_x, eps_y) = self.eccentricities(eps_y_dyn);
        o.eps_x = eps_x;
        o.eps_y = eps_y;
        *di = [0.0; N_PHASES];
        // A phase conducts if it carries current or is switched on; an open phase (no current,
        // switches off or freewheeling) stays at zero: the diodes block a reverse current.
        let mut i = [0.0; N_PHASES];
        let mut u = [0.0; N_PHASES];
        let mut on = [0.0; N_PHASES];
        for k in 0..N_PHASES {
            i[k] = fmax(currents[k], 0.0);
            u[k] = match switches[k] {
                PhaseSwitch::On => self.dc_voltage,
                PhaseSwitch::Freewheel => 0.0,
                PhaseSwitch::Off => -self.dc_voltage,
            };
            on[k] = if i[k] > 0.0 || switches[k] == PhaseSwitch::On { 1.0 } else { 0.0 };
        }
        if on == [0.0; N_PHASES] {
            return o; // de-energised: no flux, torque or force
        }
        let th = theta + self.initial_angle;
        // One sin/cos serves all four phases: phase k is (k−1)·90° electrical behind phase 1.
        let (s1, c1) = sin_cos(ROTOR_POLES * th);
        let c = [c1, s1, -c1, -s1];
        let s = [s1, -c1, -s1, c1];
        let angles = phase_angles(th);
        let p = self.magnetics.eval4(&angles, &c, &s, &i);
        let lg2 = self.air_gap * self.air_gap;
        // Floor the gap products so the force stays finite; the loop reports a closed gap.
        let floor = 1e-6 * lg2;
        // Branch-free passes over the four lanes (they vectorise).
        let mut uk = [0.0; N_PHASES];
        let mut g = [0.0; N_PHASES];
        let mut fy = [0.0; N_PHASES];
        let mut fx = [0.0; N_PHASES];
        for k in 0..N_PHASES {
            uk[k] = u[k] * on[k];
            di[k] = on[k] * (uk[k] - self.resistance * i[k] - omega * p.dpsi_dtheta[k]) / p.dpsi_di[k];
            // Eq. (14)–(16) with |T_k| (E11): 1/(l_g + e) − 1/(l_g − e) = −2e/(l_g² − e²).
            g[k] = self.uemf_scale * p.torque[k].abs() * self.overlap(angles[k]);
        }
        // Each axis only when it has an eccentricity (no static ε_x and no ε_x(D) is the default).
        if eps_y != 0.0 {
            for k in 0..N_PHASES {
                let ey = eps_y * self.cos_beta[k];
                fy[k] = -2.0 * g[k] * ey * self.cos_beta[k] / fmax(lg2 - ey * ey, floor);
            }
        }
        if eps_x != 0.0 {
            for k in 0..N_PHASES {
                let ex = eps_x * self.sin_beta[k];
                fx[k] = 2.0 * g[k] * ex * self.sin_beta[k] / fmax(lg2 - ex * ex, floor);
            }
        }
        for k in 0..N_PHASES {
            o.torque += p.torque[k];
            o.power_electrical += uk[k] * i[k];
            o.power_copper += self.resistance * i[k] * i[k];
            o.magnetic_energy += p.psi[k] * i[k] - p.coenergy[k];
            o.f_uv += fy[k];
            o.f_ul += fx[k];
        }
        o.phase_torque = p.torque;
        o.phase_voltage = uk;
        o.phase_flux = p.psi;
        o.power_mechanical = o.torque * omega;
        o
    }

    /// The linearised vertical UEMF stiffness k_u = (2/l_g²) Σ k_u |T_k| δ_k cos² β_k [N/m]
    /// (a negative stiffness: it softens the bearing) with phase currents `currents`.
    pub fn uemf_stiffness(&self, theta: f64, currents: &[f64; N_PHASES]) -> f64 {
        let angles = phase_angles(theta + self.initial_angle);
        let lg2 = self.air_gap * self.air_gap;
        (0..N_PHASES)
            .map(|k| {
                let p = self.magnetics.eval(angles[k], currents[k]);
                2.0 / lg2 * self.uemf_scale * p.torque.abs() * self.overlap(angles[k]) * self.cos_beta[k].powi(2)
            })
            .sum()
    }

    /// The largest linearised UEMF stiffness over a stroke [N/m] when every phase inside the
    /// conduction window `[θ_on, θ_off)` carries `current` and the others none: a static
    /// worst case of the chopping controller.
    pub fn peak_uemf_stiffness(&self, control: &ChoppingParams, current: f64) -> f64 {
        let (on, off) = (deg_to_rad(control.theta_on_deg), deg_to_rad(control.theta_off_deg));
        (0..=240)
            .map(|n| {
                let theta = POLE_PITCH * n as f64 / 240.0 - self.initial_angle;
                let angles = phase_angles(theta + self.initial_angle);
                let mut i = [0.0; N_PHASES];
                for k in 0..N_PHASES {
                    if angles[k] >= on && angles[k] < off {
                        i[k] = current;
                    }
                }
                self.uemf_stiffness(theta, &i)
            })
            .fold(0.0, f64::max)
    }
}

// ---------------------------------------------------------------------------------------------
// Current chopping controller
// ---------------------------------------------------------------------------------------------

/// Current chopping control with θ_on/θ_off (paper §3.3): each phase is excited inside its
/// conduction window `[θ_on, θ_off)`, held in a hysteresis band around i_ref by switching
/// between +V_dc and −V_dc (hard) or 0 V (soft), and demagnetised (both switches off) outside it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CurrentChopper {
    p: ChoppingParams,
    theta_on: f64,
    theta_off: f64,
    initial_angle: f64,
    cutoff_omega: f64,
    state: [PhaseSwitch; N_PHASES],
}

impl CurrentChopper {
    /// A chopper for a machine with initial angle `initial_angle` [rad] on a wheel of radius
    /// `r_e` [m].
    pub fn new(p: ChoppingParams, initial_angle: f64, r_e: f64) -> Self {
        Self {
            p,
            theta_on: deg_to_rad(p.theta_on_deg),
            theta_off: deg_to_rad(p.theta_off_deg),
            initial_angle,
            cutoff_omega: p.cutoff_speed / r_e,
            state: [PhaseSwitch::Off; N_PHASES],
        }
    }

    /// One decision for rotor angle `theta`, speed `omega` and phase currents `currents`.
    #[inline]
    pub fn decide(&mut self, theta: f64, omega: f64, currents: &[f64; N_PHASES]) -> [PhaseSwitch; N_PHASES] {
        let angles = phase_angles(theta + self.initial_angle);
        let active = omega > self.cutoff_omega;
        let hi = self.p.current_limit + 0.5 * self.p.hysteresis_band;
        let lo = self.p.current_limit - 0.5 * self.p.hysteresis_band;
        let chop = match self.p.mode {
            Chopping::Hard => PhaseSwitch::Off,
            Chopping::Soft => PhaseSwitch::Freewheel,
        };
        for k in 0..N_PHASES {
            let in_window = angles[k] >= self.theta_on && angles[k] < self.theta_off;
            self.state[k] = if !active || !in_window {
                PhaseSwitch::Off
            } else if currents[k] >= hi {
                chop
            } else if currents[k] <= lo {
                PhaseSwitch::On
            } else {
                self.state[k]
            };
        }
        self.state
    }
}

impl Controller for CurrentChopper {
    fn sample(&mut self, m: &Measurements, u: &mut Inputs) {
        u.phase_switch = self.decide(m.theta, m.omega, &m.currents);
    }
}

// ---------------------------------------------------------------------------------------------
// Constant-speed characteristics (paper Fig. 5)
// ---------------------------------------------------------------------------------------------

/// Mean and standard deviation of the motor torque at a constant speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TorqueStats {
    /// T_b-mean [N·m].
    pub mean: f64,
    /// T_b-std [N·m].
    pub std: f64,
    /// Largest phase current [A].
    pub peak_current: f64,
}

/// Runs the motor alone at constant wheel speed `omega` [rad/s] under `chopper` (sampling every
/// `every` steps) for `steps` RK4 steps of `h` [s], from zero current at rotor angle 0 (θ_0
/// included). `visit(step, theta, currents, outputs)` sees the state and the motor outputs at the
/// start of every step. The shared engine of the Fig. 5 map and the Floquet analysis.
pub fn run_constant_speed(
    srm: &Srm,
    mut chopper: CurrentChopper,
    omega: f64,
    h: f64,
    steps: u64,
    every: u64,
    mut visit: impl FnMut(u64, f64, &[f64; N_PHASES], &MotorOutputs),
) {
    // The state is the four currents and the rotor angle, which advances at constant speed.
    let mut y = [0.0; N_PHASES + 1];
    y[N_PHASES] = -srm.initial_angle;
    let mut sw = [PhaseSwitch::Off; N_PHASES];
    let f = |y: &[f64; N_PHASES + 1], dy: &mut [f64; N_PHASES + 1], sw: &[PhaseSwitch; N_PHASES]| -> MotorOutputs {
        let mut d = [0.0; N_PHASES];
        let i: [f64; N_PHASES] = std::array::from_fn(|k| y[k]);
        let o = srm.derivative(y[N_PHASES], omega, &i, sw, 0.0, &mut d);
        dy[..N_PHASES].copy_from_slice(&d);
        dy[N_PHASES] = omega;
        o
    };
    for n in 0..steps {
        let i: [f64; N_PHASES] = std::array::from_fn(|k| y[k]);
        if n.is_multiple_of(every.max(1)) {
            sw = chopper.decide(y[N_PHASES], omega, &i);
        }
        let mut k1 = [0.0; N_PHASES + 1];
        let o = f(&y, &mut k1, &sw);
        visit(n, y[N_PHASES], &i, &o);
        rk4_step(&mut y, h, &k1, |yy, dy| {
            f(yy, dy, &sw);
        });
        // The diodes block a reverse current.
        for current in &mut y[..N_PHASES] {
            *current = current.max(0.0);
        }
    }
}

/// Runs the motor alone at constant wheel speed `omega` [rad/s] under current chopping, with
/// RK4 steps `dt` [s] (the controller sampling at `control.sample_period`), for `warmup` and
/// then `measure` electrical periods (60° of rotor angle each), and returns the torque
/// statistics over the measured periods (the braking torque of paper Fig. 5).
pub fn constant_speed_torque(srm: &Srm, control: &ChoppingParams, omega: f64, dt: f64, warmup: u32, measure: u32) -> TorqueStats {
    let mut chopper = CurrentChopper::new(*control, srm.initial_angle, 1.0);
    chopper.cutoff_omega = 0.0;
    let period = POLE_PITCH / omega;
    let steps_warm = (warmup as f64 * period / dt).round() as u64;
    let steps_meas = (measure as f64 * period / dt).round().max(1.0) as u64;
    let every = (control.sample_period / dt).round().max(1.0) as u64;
    let (mut sum, mut sum2, mut peak) = (0.0, 0.0, 0.0f64);
    run_constant_speed(srm, chopper, omega, dt, steps_warm + steps_meas, every, |n, _, i, o| {
        if n >= steps_warm {
            sum += o.torque;
            sum2 += o.torque * o.torque;
            peak = peak.max(i.iter().copied().fold(0.0, f64::max));
        }
    });
    let n = steps_meas as f64;
    let mean = sum / n;
    TorqueStats { mean, std: (sum2 / n - mean * mean).max(0.0).sqrt(), peak_current: peak }
}

/// Checks the static UEMF stability of a built machine against a bearing stiffness `k_bearing`
/// [N/m]: returns the ratio of the peak linearised UEMF stiffness (at the top of the chopping
/// band) to the bearing stiffness. A ratio ≥ 1 means the stator–rotor gap has no static
/// restoring stiffness left: the model is statically unstable.
pub fn stability_ratio(srm: &Srm, control: &ChoppingParams, k_bearing: f64) -> f64 {
    srm.peak_uemf_stiffness(control, control.current_limit + 0.5 * control.hysteresis_band) / k_bearing
}

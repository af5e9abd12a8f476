//! Tire: slip ratio, Burckhardt friction μ(λ), and the vertical tire force with lift-off.
//!
//! # Equations
//!
//! Slip ratio, paper Eq. (2), regularised near standstill (E21):
//!
//! ```text
//! braking (ωR_e ≤ v):   λ = (v − ωR_e) / max(v, v_min)        ∈ [0, 1]
//! traction (ωR_e > v):  λ = (v − ωR_e) / max(ωR_e, v_min)     ∈ [−1, 0)
//! ```
//!
//! The braking branch is the paper's definition; the traction branch is the usual SAE one and is
//! only used while cruising. Both are clamped to \[−1, 1\].
//!
//! Burckhardt friction, paper Eq. (5), extended as an odd function for traction slip:
//!
//! ```text
//! μ(λ) = sign(λ) · [c1 (1 − e^{−c2 |λ|}) − c3 |λ|]
//! ```
//!
//! Longitudinal tire force on the vehicle (x forward): `F_x = −μ(λ) F_z`, so braking slip gives a
//! rearward force (paper Eq. (4), `F_x = μ F_Z`, written with the sign of our frame).
//!
//! Peak slip (E3): `dμ/dλ = c1 c2 e^{−c2 λ} − c3 = 0` ⇒ `λ_p = ln(c1 c2 / c3) / c2`,
//! clamped to (0, 1]; with `c3 = 0` (ice, E2) the curve is monotone and the maximum on \[0, 1\] is
//! at λ = 1.
//!
//! Vertical tire force (E7): `F_z = max(0, F_z0 + k_t (z_r − z_w) + c_t (ż_r − ż_w))`,
//! displacements measured from static equilibrium, `F_z0` the static load. With lift-off the
//! force is zero, never negative.
//!
//! | symbol | field | unit |
//! |---|---|---|
//! | c1, c2, c3 | [`Burckhardt::c1`] … | –, –, – |
//! | λ | `slip` | – |
//! | v_min | `tire.slip_v_min` | m/s |

pub mod mf;
pub mod relaxation;

use crate::math::{exp_neg, exp_neg_estrin, fclamp, fmax, fmin};
use serde::{Deserialize, Serialize};

/// Burckhardt friction coefficients, paper Eq. (5).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Burckhardt {
    /// c1 — maximum friction asymptote \[–\]. Paper Table 1.
    pub c1: f64,
    /// c2 — friction curve shape \[–\]. Paper Table 1.
    pub c2: f64,
    /// c3 — friction decrease with slip \[–\]. Paper Table 1.
    pub c3: f64,
}

impl Burckhardt {
    /// μ(λ) for braking slip λ ∈ \[0, 1\]; odd extension for λ < 0; |λ| clamped to 1.
    #[inline(always)]
    pub fn mu(&self, slip: f64) -> f64 {
        let a = fmin(slip.abs(), 1.0);
        let m = self.c1 * (1.0 - exp_neg(-self.c2 * a)) - self.c3 * a;
        if slip < 0.0 { -m } else { m }
    }

    /// (μ(λ), dμ/dλ) from one exponential, for the multirate integrator's wheel: the slope is
    /// zero where |λ| is clamped to 1, and μ is [`Burckhardt::mu`] to a few ulp (the
    /// exponential by Estrin's scheme, whose result is ready sooner on the
    /// wheel's chain of dependencies from one sub-step to the next).
    #[inline(always)]
    pub fn mu_slope(&self, slip: f64) -> (f64, f64) {
        let a = fmin(slip.abs(), 1.0);
        let e = exp_neg_estrin(-self.c2 * a);
        let m = self.c1 * (1.0 - e) - self.c3 * a;
        let d = if slip.abs() < 1.0 { self.c1 * self.c2 * e - self.c3 } else { 0.0 };
        (if slip < 0.0 { -m } else { m }, d)
    }

    /// dμ/dλ at braking slip λ ≥ 0.
    #[inline]
    pub fn dmu_dslip(&self, slip: f64) -> f64 {
        let a = slip.abs().min(1.0);
        self.c1 * self.c2 * (-self.c2 * a).exp() - self.c3
    }

    /// Slip of maximum friction on \[0, 1\] (closed form, E3).
    pub fn peak_slip(&self) -> f64 {
        if self.c3 <= 0.0 {
            return 1.0;
        }
        let arg = self.c1 * self.c2 / self.c3;
        if arg <= 1.0 {
            // μ'(0) ≤ 0: friction never rises; the peak is at the origin.
            return 0.0;
        }
        (arg.ln() / self.c2).min(1.0)
    }

    /// Maximum friction coefficient μ_p = μ(λ_p).
    pub fn peak_mu(&self) -> f64 {
        self.mu(self.peak_slip())
    }
}

/// A road surface preset: Burckhardt coefficients and the paper's reference slip λ*.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfacePreset {
    /// Identifier used in scenario files (`surface = "dry_asphalt"`).
    pub name: &'static str,
    /// Description as in the paper's Table 1.
    pub label: &'static str,
    /// Coefficients.
    pub coefficients: Burckhardt,
    /// λ* as printed in Table 1 (rounded; the default ABS target).
    pub printed_target_slip: f64,
    /// Where the numbers come from.
    pub source: &'static str,
}

/// Paper Table 1 with the corrections of E1 (the dry-concrete and dry-cobblestone
/// coefficient rows swapped back) and E2 (ice c3 printed "Ω" read as 0).
pub const SURFACES: &[SurfacePreset] = &[
    SurfacePreset {
        name: "dry_asphalt",
        label: "Dry asphalt",
        coefficients: Burckhardt { c1: 1.28, c2: 23.99, c3: 0.52 },
        printed_target_slip: 0.17,
        source: "paper Table 1",
    },
    SurfacePreset {
        name: "wet_asphalt",
        label: "Wet asphalt",
        coefficients: Burckhardt { c1: 0.86, c2: 33.82, c3: 0.35 },
        printed_target_slip: 0.12,
        source: "paper Table 1",
    },
    SurfacePreset {
        name: "dry_concrete",
        label: "Dry concrete",
        coefficients: Burckhardt { c1: 1.20, c2: 25.17, c3: 0.54 },
        printed_target_slip: 0.16,
        source: "paper Table 1, coefficient row swapped with dry cobblestone (E1)",
    },
    SurfacePreset {
        name: "wet_cobblestone",
        label: "Cobble wet",
        coefficients: Burckhardt { c1: 0.40, c2: 33.71, c3: 0.12 },
        printed_target_slip: 0.12,
        source: "paper Table 1",
    },
    SurfacePreset {
        name: "dry_cobblestone",
        label: "Cobble dry",
        coefficients: Burckhardt { c1: 1.37, c2: 6.46, c3: 0.67 },
        printed_target_slip: 0.40,
        source: "paper Table 1, coefficient row swapped with dry concrete (E1)",
    },
    SurfacePreset {
        name: "snow",
        label: "Snow",
        coefficients: Burckhardt { c1: 0.19, c2: 94.13, c3: 0.06 },
        printed_target_slip: 0.07,
        source: "paper Table 1",
    },
    SurfacePreset {
        name: "ice",
        label: "Ice",
        coefficients: Burckhardt { c1: 0.05, c2: 306.39, c3: 0.0 },
        printed_target_slip: 0.04,
        source: "paper Table 1, c3 printed \"Ω\" read as 0 (E2)",
    },
];

/// Looks a surface preset up by name.
pub fn surface_preset(name: &str) -> Option<&'static SurfacePreset> {
    SURFACES.iter().find(|s| s.name == name)
}

/// Slip ratio λ from vehicle speed `v` \[m/s\] and wheel circumferential speed `omega_r` = ωR_e
/// \[m/s\] (module docs). Result in \[−1, 1\].
#[inline]
pub fn slip_ratio(v: f64, omega_r: f64, v_min: f64) -> f64 {
    let (den, _) = slip_denominator(v, omega_r, v_min);
    fclamp((v - omega_r) / den, -1.0, 1.0)
}

/// [`slip_ratio`] and its derivative ∂λ/∂(ωR_e) \[s/m\] at the same arguments: λ bit for bit,
/// and the slope zero where λ is clamped at ±1 (the derivative of the branch in use; the floor
/// `v_min` of the denominator has none).
#[inline(always)]
pub fn slip_ratio_slope(v: f64, omega_r: f64, v_min: f64) -> (f64, f64) {
    let (den, dden) = slip_denominator(v, omega_r, v_min);
    let q = (v - omega_r) / den;
    let slope = if q.abs() < 1.0 { -(1.0 + q * dden) / den } else { 0.0 };
    (fclamp(q, -1.0, 1.0), slope)
}

/// The slip ratio's denominator and its derivative in ωR_e: braking (ωR_e ≤ v) divides by the
/// vehicle speed, driving by the wheel's, which moves with ω; each floored at `v_min`.
#[inline(always)]
fn slip_denominator(v: f64, omega_r: f64, v_min: f64) -> (f64, f64) {
    if omega_r <= v {
        (fmax(v, v_min), 0.0)
    } else if omega_r > v_min {
        (omega_r, 1.0)
    } else {
        (v_min, 0.0)
    }
}

/// How the normal load used by the friction force is computed (E7).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TireLoad {
    /// `F_z = F_z0` (paper Eq. 4) for the friction force; the vertical tire spring is linear and
    /// can pull (paper Eq. 1).
    Static,
    /// `F_z = max(0, F_z0 + k_t·deflection + c_t·rate)` for both the friction force and the
    /// vertical dynamics: the load varies and the wheel can lift off.
    Dynamic,
}

/// Normal tire force \[N\] and the dynamic part that acts on the wheel body in equilibrium
/// coordinates \[N\] (module docs). `compression` = z_r − z_w \[m\], `rate` its time derivative.
#[inline]
pub fn tire_forces(load: TireLoad, f_z0: f64, k_t: f64, c_t: f64, compression: f64, rate: f64) -> (f64, f64) {
    let linear = k_t * compression + c_t * rate;
    match load {
        TireLoad::Static => (f_z0, linear),
        TireLoad::Dynamic => {
            let f_z = fmax(f_z0 + linear, 0.0);
            (f_z, f_z - f_z0)
        }
    }
}

/// The tire spring's force \[N\] at compression `d` = z_r − z_w \[m\]: the slope of its potential
/// (the suspension's stored energy), `k_t d`, saturating at −F_z0 once a `Dynamic` tyre lifts
/// off. What [`tire_forces`] gives beyond it is the tyre's vertical damping.
#[inline]
pub fn tire_spring_force(load: TireLoad, f_z0: f64, k_t: f64, d: f64) -> f64 {
    match load {
        TireLoad::Static => k_t * d,
        TireLoad::Dynamic => fmax(k_t * d, -f_z0),
    }
}

/// Which friction model a tyre uses (`tire.kind`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TireKind {
    /// Burckhardt's μ(λ) of the road surface (paper Eq. 5).
    #[default]
    Burckhardt,
    /// The Magic Formula of a property file ([`mf`]).
    MagicFormula,
}

impl TireKind {
    /// The name as a scenario file writes it.
    pub fn as_str(self) -> &'static str {
        match self {
            TireKind::Burckhardt => "burckhardt",
            TireKind::MagicFormula => "magic_formula",
        }
    }
}

/// Where a Magic Formula tyre's vertical stiffness and rolling radius come from
/// (`tire.geometry`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TireGeometry {
    /// The file's: k_t = VERTICAL_STIFFNESS (1 + PFZ1 dpi) and R_e its effective rolling
    /// radius at the static load (where the file gives a vertical stiffness).
    File,
    /// The scenario's `quarter_car.k_t` and `quarter_car.r_e`.
    Scenario,
}

/// Burckhardt's combined slip (docs/MODEL.md §16): the friction coefficients (μ_x, μ_y)
/// along and across the wheel at longitudinal slip `slip` (λ, braking positive) and lateral
/// slip `slip_y` (s_y = v_y / |v_x| = tan α, the wheel sliding left positive), with the
/// friction ellipse's ratio `ratio` (k_y, the lateral semi-axis over the longitudinal). The
/// resultant slip `s = √(λ² + s_y²)` takes the curve's μ(s), shared in the slips' direction:
///
/// ```text
/// μ_x = μ(s) λ / s,   μ_y = k_y μ(s) s_y / s     (μ(s)/s → dμ/dλ(0) = c1 c2 − c3 as s → 0)
/// ```
///
/// The forces on the vehicle are `F_x = −μ_x F_z` and `F_y = −μ_y F_z`: the resultant lies on
/// the ellipse of semi-axes μ(s) F_z and k_y μ(s) F_z. With `slip_y = 0`, μ_x is
/// [`Burckhardt::mu`] of λ.
#[inline(always)]
pub fn combined(b: &Burckhardt, slip: f64, slip_y: f64, ratio: f64) -> (f64, f64) {
    if slip_y == 0.0 {
        return (b.mu(slip), 0.0);
    }
    let s = (slip * slip + slip_y * slip_y).sqrt();
    // μ(s)/s, with its limit at s → 0 (the curve's slope at zero slip).
    let per_slip = if s > 1e-9 { b.mu(s) / s } else { b.c1 * b.c2 - b.c3 };
    (per_slip * slip, ratio * per_slip * slip_y)
}

/// [`combined`] with ∂μ_x/∂λ, for the multirate integrator's wheel: (μ_x, ∂μ_x/∂λ, μ_y),
/// from one exponential ([`Burckhardt::mu_slope`]):
/// `∂μ_x/∂λ = μ'(s) (λ/s)² + (μ(s)/s) (s_y/s)²`.
#[inline(always)]
pub fn combined_slope(b: &Burckhardt, slip: f64, slip_y: f64, ratio: f64) -> (f64, f64, f64) {
    if slip_y == 0.0 {
        let (m, d) = b.mu_slope(slip);
        return (m, d, 0.0);
    }
    let s = (slip * slip + slip_y * slip_y).sqrt();
    let slope0 = b.c1 * b.c2 - b.c3;
    let (per_slip, d) = if s > 1e-9 {
        let (m, d) = b.mu_slope(s);
        (m / s, d)
    } else {
        (slope0, slope0)
    };
    let (cx, cy) = if s > 1e-9 { (slip / s, slip_y / s) } else { (1.0, 0.0) };
    (per_slip * slip, d * cx * cx + per_slip * cy * cy, ratio * per_slip * slip_y)
}

/// The range a tyre's fit holds over (a Magic Formula file's `*_RANGE` sections), as the
/// corner's metrics accumulator checks it: the normal load \[N\], the slip ratio λ (from the
/// file's κ range: braking λ = −κ, driving λ = −κ/(1 + κ)) and the slip angle α = atan s_y
/// \[rad\] (a full vehicle's; the quarter car's and the half car's is 0).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FitRange {
    /// (FZMIN, FZMAX) \[N\].
    pub load: (f64, f64),
    /// The λ range of (KPUMIN, KPUMAX).
    pub slip: (f64, f64),
    /// (ALPMIN, ALPMAX) \[rad\].
    pub slip_angle: (f64, f64),
}

/// The friction curve a corner's wheel uses: `F_x = −μ(λ, F_z) F_z`.
#[derive(Debug, Clone, PartialEq)]
pub enum Friction {
    /// Burckhardt's curve, the same at every load.
    Burckhardt(Burckhardt),
    /// The Magic Formula's pure longitudinal curve, which depends on the load.
    MagicFormula(Box<mf::MfLongitudinal>),
}

impl Friction {
    /// μ at slip λ and load `f_z` \[N\].
    #[inline(always)]
    pub fn mu(&self, slip: f64, f_z: f64) -> f64 {
        match self {
            Friction::Burckhardt(b) => b.mu(slip),
            Friction::MagicFormula(m) => m.mu_slope(slip, f_z).0,
        }
    }

    /// (μ, dμ/dλ) at slip λ and load `f_z` \[N\] (for Burckhardt, [`Burckhardt::mu_slope`]).
    #[inline(always)]
    pub fn mu_slope(&self, slip: f64, f_z: f64) -> (f64, f64) {
        match self {
            Friction::Burckhardt(b) => b.mu_slope(slip),
            Friction::MagicFormula(m) => m.mu_slope(slip, f_z),
        }
    }

    /// The braking peak at load `f_z` \[N\]: (λ_p, μ_p) on λ ∈ \[0, 1\]. Closed form for
    /// Burckhardt (E3); for the Magic Formula a scan refined by golden sections, as
    /// [`mf::MagicFormula::peak_longitudinal`].
    pub fn peak(&self, f_z: f64) -> (f64, f64) {
        match self {
            Friction::Burckhardt(b) => (b.peak_slip(), b.peak_mu()),
            Friction::MagicFormula(m) => mf::maximise(|l| m.mu_slope(l, f_z).0, 1.0),
        }
    }

    /// λ_p of [`Friction::peak`].
    pub fn peak_slip(&self, f_z: f64) -> f64 {
        self.peak(f_z).0
    }

    /// μ_p of [`Friction::peak`].
    pub fn peak_mu(&self, f_z: f64) -> f64 {
        self.peak(f_z).1
    }

    /// The range the Magic Formula's fit holds over ([`FitRange`]); `None` for Burckhardt's
    /// curve, which has none.
    pub fn fit_range(&self) -> Option<FitRange> {
        match self {
            Friction::Burckhardt(_) => None,
            Friction::MagicFormula(m) => {
                let c = &m.tire().c;
                let lambda = |k: f64| if k <= 0.0 { -k } else { -k / (1.0 + k) };
                Some(FitRange { load: (c.FZMIN, c.FZMAX), slip: (lambda(c.KPUMAX), lambda(c.KPUMIN)), slip_angle: (c.ALPMIN, c.ALPMAX) })
            }
        }
    }
}

//! The Magic Formula's pure longitudinal curve as the corner's wheel uses it: upright, at a
//! fixed pressure, as a friction coefficient of the slip ratio λ and the load, with its slope.

use super::eval::{RollingInput, exp_or_one, pressure_factor, rolling_moment};
use super::{MagicFormula, MfError};

/// F_x0(κ, F_z) of a [`MagicFormula`] at γ = 0 and a fixed pressure, with every factor that
/// does not depend on the load folded in (4.E9–4.E18). Upright, MF 5.2 and 6.x share this
/// curve.
#[derive(Debug, Clone, PartialEq)]
pub struct MfLongitudinal {
    fz0p: f64,
    cx: f64,
    mu0: f64,
    mu1: f64,
    k0: f64,
    k1: f64,
    k_exp: f64,
    e0: f64,
    e1: f64,
    e2: f64,
    e_asym: f64,
    h0: f64,
    h1: f64,
    v0: f64,
    v1: f64,
    /// (p/p_0)^QSY8 at the curve's pressure.
    pressure_my: f64,
    /// The curve's inflation pressure \[Pa\].
    pressure: f64,
    /// The tyre it came from.
    tire: MagicFormula,
}

/// The smallest 1 + λ of the driving branch: κ = −λ/(1 + λ) stays ≤ 99.
const DRIVE_FLOOR: f64 = 0.01;

impl MfLongitudinal {
    /// The curve of `tire` at inflation pressure `pressure` \[Pa\] (`None`: the file's
    /// INFLPRES). Fails when the file's friction decays with slip speed (LMUV ≠ 0), which this
    /// projection, without the wheel's speed, cannot hold.
    pub fn new(tire: &MagicFormula, pressure: Option<f64>) -> Result<Self, MfError> {
        let c = &tire.c;
        if c.LMUV != 0.0 {
            return Err(MfError {
                key: "LMUV",
                message: format!("LMUV = {}: speed-decaying friction is not part of the corner's tyre (set LMUV = 0)", c.LMUV),
            });
        }
        let p = pressure.unwrap_or(c.INFLPRES);
        let dpi = c.dpi(p);
        let mu_p = (1.0 + c.PPX3 * dpi + c.PPX4 * dpi * dpi) * c.LMUX;
        let k_p = (1.0 + c.PPX1 * dpi + c.PPX2 * dpi * dpi) * c.LKX;
        Ok(Self {
            fz0p: c.LFZO * c.FNOMIN,
            cx: c.PCX1 * c.LCX,
            mu0: c.PDX1 * mu_p,
            mu1: c.PDX2 * mu_p,
            k0: c.PKX1 * k_p,
            k1: c.PKX2 * k_p,
            k_exp: c.PKX3,
            e0: c.PEX1 * c.LEX,
            e1: c.PEX2 * c.LEX,
            e2: c.PEX3 * c.LEX,
            e_asym: c.PEX4,
            h0: c.PHX1 * c.LHX,
            h1: c.PHX2 * c.LHX,
            v0: c.PVX1 * c.LVX * c.LMUX,
            v1: c.PVX2 * c.LVX * c.LMUX,
            pressure_my: pressure_factor(c, Some(p)),
            pressure: p,
            tire: tire.clone(),
        })
    }

    /// M_y \[N·m\], the upright tyre's rolling resistance moment at load `f_z` \[N\], speed `v`
    /// \[m/s\] and longitudinal force `f_x` \[N\] (forward positive), at the curve's pressure:
    /// the full evaluation's, negative when rolling forward.
    #[inline]
    pub fn rolling_moment(&self, f_z: f64, v: f64, f_x: f64) -> f64 {
        let input = RollingInput { f_z, v_x: v, f_x, gamma: 0.0 };
        rolling_moment(&self.tire.c, self.tire.version, input, self.pressure_my)
    }

    /// The tyre the curve came from.
    pub fn tire(&self) -> &MagicFormula {
        &self.tire
    }

    /// K_xκ — the slip stiffness \[N\] at load `f_z` \[N\] (4.E15): F_z (PKX1 + PKX2 dfz)
    /// exp(PKX3 dfz), with the pressure and LKX folded in.
    #[inline(always)]
    pub fn slip_stiffness(&self, f_z: f64) -> f64 {
        let dfz = (f_z - self.fz0p) / self.fz0p;
        f_z * (self.k0 + self.k1 * dfz) * exp_or_one(self.k_exp * dfz)
    }

    /// (F_x0, ∂F_x0/∂κ) \[N\], \[N\] at slip κ and load `f_z` \[N\] > 0.
    #[inline(always)]
    pub fn force_slope(&self, kappa: f64, f_z: f64) -> (f64, f64) {
        let dfz = (f_z - self.fz0p) / self.fz0p;
        let mu = self.mu0 + self.mu1 * dfz;
        let d = mu * f_z;
        let k = self.slip_stiffness(f_z);
        let b = k / (self.cx * d + 1e-6 * if d >= 0.0 { 1.0 } else { -1.0 });
        let x = kappa + self.h0 + self.h1 * dfz;
        let e_sign = if x >= 0.0 { 1.0 } else { -1.0 };
        let e = ((self.e0 + self.e1 * dfz + self.e2 * dfz * dfz) * (1.0 - self.e_asym * e_sign)).min(1.0);
        let bx = b * x;
        let psi = bx - e * (bx - bx.atan());
        let phi = self.cx * psi.atan();
        let force = d * phi.sin() + f_z * (self.v0 + self.v1 * dfz);
        let dpsi = b * (1.0 - e + e / (1.0 + bx * bx));
        let slope = d * phi.cos() * self.cx / (1.0 + psi * psi) * dpsi;
        (force, slope)
    }

    /// (μ, dμ/dλ) at the slip ratio λ (braking positive, [`crate::tire::slip_ratio`]) and
    /// load `f_z` \[N\], where `F_x = −μ F_z` as for Burckhardt's curve. Braking, κ = −λ;
    /// driving, λ's denominator is the wheel's speed and κ's the vehicle's, so
    /// κ = −λ/(1 + λ) (1 + λ floored at 0.01). A load ≤ 1 N is taken as 1 N (the force,
    /// −μ F_z, is then all but zero).
    #[inline(always)]
    pub fn mu_slope(&self, slip: f64, f_z: f64) -> (f64, f64) {
        let f_z = f_z.max(1.0);
        let (kappa, dkappa) = kappa_of(slip);
        let (force, slope) = self.force_slope(kappa, f_z);
        (-force / f_z, -slope * dkappa / f_z)
    }

    /// (μ_x, ∂μ_x/∂λ, μ_y) at combined slip, for a vehicle's wheel: the slip ratio λ `slip`
    /// (as [`MfLongitudinal::mu_slope`]), the lateral slip s_y = tan α `slip_y` (the wheel
    /// sliding to its left positive) and load `f_z` \[N\], where `F_x = −μ_x F_z` and
    /// `F_y = −μ_y F_z` in the wheel's frame (x along its heading, y to its left: the ISO frame
    /// the file is fitted in). `F_x = G_xα(κ, α) F_x0(κ)` with F_x0 this curve's, and
    /// `F_y = G_yκ(κ, α) F_y0(α) + S_Vyκ` (4.E19–4.E30, 4.E50–4.E67), upright at the curve's
    /// pressure; ∂μ_x/∂λ holds G_xα's dependence on κ. With s_y = 0 and RHX1 = 0, (μ_x,
    /// ∂μ_x/∂λ) are [`MfLongitudinal::mu_slope`]'s to the bit.
    #[inline(always)]
    pub fn combined_slope(&self, slip: f64, slip_y: f64, f_z: f64) -> (f64, f64, f64) {
        let f_z = f_z.max(1.0);
        let (kappa, dkappa) = kappa_of(slip);
        let (f_x0, df_x0) = self.force_slope(kappa, f_z);
        let b = self.tire.basic_upright(f_z, self.pressure, slip_y);
        let (g, dg) = self.tire.g_xa(&b, kappa);
        let lateral = self.tire.fy0(&b, 0.0);
        let (f_y, _, _) = self.tire.fy_combined(&b, &lateral, kappa);
        (-(g * f_x0) / f_z, -(dg * f_x0 + g * df_x0) * dkappa / f_z, -f_y / f_z)
    }
}

/// κ and dκ/dλ at the slip ratio λ `slip` ([`MfLongitudinal::mu_slope`]).
#[inline(always)]
fn kappa_of(slip: f64) -> (f64, f64) {
    if slip >= 0.0 {
        (-slip, -1.0)
    } else {
        let q = (1.0 + slip).max(DRIVE_FLOOR);
        (-slip / q, if 1.0 + slip > DRIVE_FLOOR { -1.0 / (q * q) } else { 0.0 })
    }
}

//! The Magic Formula's steady-state forces and moments (module docs of [`super`] for the
//! equations and the choices among their published forms).

use super::{MagicFormula, MfCoefficients, MfVersion};
use std::f64::consts::FRAC_2_PI;

/// What the Magic Formula is evaluated at, in the tyre's W-axis system (ISO sign convention as
/// the MF-Tyre documentation uses it: κ > 0 drives, α > 0 gives a negative side force on a
/// tyre with PKY1 < 0).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MfInput {
    /// κ — longitudinal slip, `(ωR_e − V_x)/|V_x|` \[–\]; positive when driving.
    pub kappa: f64,
    /// α — slip angle \[rad\].
    pub alpha: f64,
    /// γ — inclination angle \[rad\].
    pub gamma: f64,
    /// F_z — normal load \[N\]; a load ≤ 0 (the tyre off the ground) gives no force.
    pub f_z: f64,
    /// V_x — forward speed of the contact centre \[m/s\] (rolling resistance and the
    /// speed-dependent friction, LMUV); the tyre rolls forwards, V_x ≥ 0.
    pub v_x: f64,
    /// p — inflation pressure \[Pa\]; `None` takes the file's INFLPRES.
    pub pressure: Option<f64>,
}

impl MfInput {
    /// Pure longitudinal slip `kappa` at load `f_z` \[N\], upright, at the file's pressure and
    /// its measurement speed LONGVL.
    pub fn longitudinal(tire: &MagicFormula, kappa: f64, f_z: f64) -> Self {
        Self { kappa, alpha: 0.0, gamma: 0.0, f_z, v_x: tire.c.LONGVL, pressure: None }
    }

    /// Pure side slip `alpha` \[rad\] at load `f_z` \[N\], upright, at the file's pressure and
    /// its measurement speed LONGVL.
    pub fn lateral(tire: &MagicFormula, alpha: f64, f_z: f64) -> Self {
        Self { kappa: 0.0, alpha, gamma: 0.0, f_z, v_x: tire.c.LONGVL, pressure: None }
    }
}

/// The forces and moments at one [`MfInput`], with the pure-slip values and the stiffnesses
/// they came from.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MfOutput {
    /// F_x — longitudinal force, combined slip \[N\].
    pub f_x: f64,
    /// F_y — lateral force, combined slip \[N\].
    pub f_y: f64,
    /// M_x — overturning moment \[N·m\].
    pub m_x: f64,
    /// M_y — rolling resistance moment \[N·m\]; negative while rolling forwards.
    pub m_y: f64,
    /// M_z — self-aligning moment, combined slip \[N·m\].
    pub m_z: f64,
    /// F_x0 — longitudinal force at pure longitudinal slip \[N\].
    pub f_x0: f64,
    /// F_y0 — lateral force at pure side slip \[N\].
    pub f_y0: f64,
    /// μ_x — longitudinal peak friction coefficient \[–\].
    pub mu_x: f64,
    /// μ_y — lateral peak friction coefficient \[–\].
    pub mu_y: f64,
    /// K_xκ — longitudinal slip stiffness \[N\].
    pub k_xk: f64,
    /// K_yα — cornering stiffness \[N/rad\].
    pub k_ya: f64,
    /// t — pneumatic trail \[m\].
    pub trail: f64,
}

/// Keeps a denominator away from zero with the sign of the value (the MF documentation's ε).
const EPS: f64 = 1e-6;

#[inline(always)]
fn sgn(x: f64) -> f64 {
    if x >= 0.0 { 1.0 } else { -1.0 }
}

/// The Magic Formula itself, `D sin(C atan(B x − E (B x − atan(B x))))`.
#[inline(always)]
fn magic(b: f64, c: f64, d: f64, e: f64, x: f64) -> f64 {
    let bx = b * x;
    d * (c * (bx - e * (bx - bx.atan())).atan()).sin()
}

/// The combined-slip weighting `cos(C atan(B x − E (B x − atan(B x))))`; exactly 1 at x = 0.
#[inline(always)]
fn weight(b: f64, c: f64, e: f64, x: f64) -> f64 {
    if x == 0.0 {
        return 1.0;
    }
    let bx = b * x;
    (c * (bx - e * (bx - bx.atan())).atan()).cos()
}

/// [`weight`] (to the bit) and its derivative in B: −sin(C atan z) C/(1 + z²) · x (1 − E +
/// E/(1 + (Bx)²)), z = B x − E (B x − atan(B x)); exactly (1, 0) at x = 0.
#[inline(always)]
fn weight_db(b: f64, c: f64, e: f64, x: f64) -> (f64, f64) {
    if x == 0.0 {
        return (1.0, 0.0);
    }
    let bx = b * x;
    let z = bx - e * (bx - bx.atan());
    let (sin, cos) = (c * z.atan()).sin_cos();
    (cos, -sin * c / (1.0 + z * z) * x * (1.0 - e + e / (1.0 + bx * bx)))
}

/// x^e, exactly 1 for e = 0 and x for e = 1 without a call to `powf`.
#[inline(always)]
fn pow(x: f64, e: f64) -> f64 {
    if e == 0.0 {
        1.0
    } else if e == 1.0 {
        x
    } else {
        x.powf(e)
    }
}

/// e^x, exactly 1 at x = 0 without a call to `exp`.
#[inline(always)]
pub(super) fn exp_or_one(x: f64) -> f64 {
    if x == 0.0 { 1.0 } else { x.exp() }
}

/// cos(atan x) = 1/√(1 + x²).
#[inline(always)]
fn cos_atan(x: f64) -> f64 {
    1.0 / (1.0 + x * x).sqrt()
}

/// What the forces share: the load and pressure increments and the friction scalings.
#[derive(Debug, Clone, Copy)]
pub(super) struct Basic {
    f_z: f64,
    fz0p: f64,
    dfz: f64,
    dpi: f64,
    alpha_s: f64,
    gamma_s: f64,
    lmux_s: f64,
    lmuy_s: f64,
}

/// The pure lateral force's parts that the aligning moment reuses.
#[derive(Debug, Clone, Copy)]
pub(super) struct Lateral {
    f_y0: f64,
    mu_y: f64,
    k_ya: f64,
    s_hy: f64,
    s_vy: f64,
    b_y: f64,
    c_y: f64,
}

impl MagicFormula {
    /// [`MagicFormula::basic`] of an upright tyre at load `f_z` \[N\], pressure `pressure`
    /// \[Pa\] and tan α `tan_alpha`, its friction independent of the slip speed (LMUV = 0).
    pub(super) fn basic_upright(&self, f_z: f64, pressure: f64, tan_alpha: f64) -> Basic {
        let c = &self.c;
        debug_assert!(c.LMUV == 0.0, "no speed-decaying friction");
        let fz0p = c.LFZO * c.FNOMIN;
        let dfz = (f_z - fz0p) / fz0p;
        Basic { f_z, fz0p, dfz, dpi: c.dpi(pressure), alpha_s: tan_alpha, gamma_s: 0.0, lmux_s: c.LMUX, lmuy_s: c.LMUY }
    }

    fn basic(&self, i: &MfInput) -> Basic {
        let c = &self.c;
        let fz0p = c.LFZO * c.FNOMIN; // (4.E1)
        let dfz = (i.f_z - fz0p) / fz0p; // (4.E2a)
        let p = i.pressure.unwrap_or(c.INFLPRES);
        let dpi = c.dpi(p); // (4.E2b)
        let v = i.v_x.abs();
        let slip_speed = v * i.kappa.hypot(i.alpha.tan()); // |V_s| from (4.E5) and (2.12)
        let decay = 1.0 + c.LMUV * slip_speed / c.LONGVL; // (4.E7)
        let (alpha_s, gamma_s) = match self.version {
            MfVersion::Mf52 => (i.alpha.tan(), i.gamma),
            MfVersion::Mf61 | MfVersion::Mf62 => (i.alpha.tan(), i.gamma.sin()), // (4.E3), (4.E4)
        };
        Basic { f_z: i.f_z, fz0p, dfz, dpi, alpha_s, gamma_s, lmux_s: c.LMUX / decay, lmuy_s: c.LMUY / decay }
    }

    /// F_x0, μ_x and K_xκ at pure longitudinal slip κ (4.E9–4.E18; MF 5.2 with γ·LGAX).
    fn fx0(&self, b: &Basic, kappa: f64, gamma: f64) -> (f64, f64, f64) {
        let c = &self.c;
        let (dfz, dpi) = (b.dfz, b.dpi);
        let gamma = if self.version == MfVersion::Mf52 { gamma * c.LGAX } else { gamma };
        let cx = c.PCX1 * c.LCX; // (4.E11)
        let mu_x = (c.PDX1 + c.PDX2 * dfz) * (1.0 + c.PPX3 * dpi + c.PPX4 * dpi * dpi) * (1.0 - c.PDX3 * gamma * gamma) * b.lmux_s; // (4.E13)
        let dx = mu_x * b.f_z; // (4.E12)
        let k_xk = b.f_z * (c.PKX1 + c.PKX2 * dfz) * exp_or_one(c.PKX3 * dfz) * (1.0 + c.PPX1 * dpi + c.PPX2 * dpi * dpi) * c.LKX; // (4.E15)
        let bx = k_xk / (cx * dx + EPS * sgn(dx)); // (4.E16)
        let s_hx = (c.PHX1 + c.PHX2 * dfz) * c.LHX; // (4.E17)
        let s_vx = b.f_z * (c.PVX1 + c.PVX2 * dfz) * c.LVX * b.lmux_s; // (4.E18), λ'μx = λ*μx
        let kx = kappa + s_hx; // (4.E10)
        let ex = ((c.PEX1 + c.PEX2 * dfz + c.PEX3 * dfz * dfz) * (1.0 - c.PEX4 * sgn(kx)) * c.LEX).min(1.0); // (4.E14)
        (magic(bx, cx, dx, ex, kx) + s_vx, mu_x, k_xk) // (4.E9)
    }

    /// F_y0 and the parts the aligning moment reuses, at pure side slip (4.E19–4.E30; MF 5.2's
    /// camber terms with γ·LGAY). `gamma_s` is γ* (γ for MF 5.2).
    pub(super) fn fy0(&self, b: &Basic, gamma_s: f64) -> Lateral {
        let c = &self.c;
        let (dfz, dpi, fz0p) = (b.dfz, b.dpi, b.fz0p);
        let mf52 = self.version == MfVersion::Mf52;
        let g = if mf52 { gamma_s * c.LGAY } else { gamma_s };
        let k_ya = c.PKY1
            * fz0p
            * (1.0 + c.PPY1 * dpi)
            * (1.0 - c.PKY3 * g.abs())
            * (c.PKY4 * ((b.f_z / fz0p) / ((c.PKY2 + c.PKY5 * g * g) * (1.0 + c.PPY2 * dpi))).atan()).sin()
            * c.LKY; // (4.E25)
        let (s_hy, s_vy) = if mf52 {
            let s_hy = (c.PHY1 + c.PHY2 * dfz) * c.LHY + c.PHY3 * g;
            let s_vy = b.f_z * ((c.PVY1 + c.PVY2 * dfz) * c.LVY + (c.PVY3 + c.PVY4 * dfz) * g) * b.lmuy_s;
            (s_hy, s_vy)
        } else {
            let s_vyg = b.f_z * (c.PVY3 + c.PVY4 * dfz) * g * c.LKYC * b.lmuy_s; // (4.E28)
            let k_yg0 = b.f_z * (c.PKY6 + c.PKY7 * dfz) * (1.0 + c.PPY5 * dpi) * c.LKYC; // (4.E30)
            let s_hy = (c.PHY1 + c.PHY2 * dfz) * c.LHY + (k_yg0 * g - s_vyg) / (k_ya + EPS * sgn(k_ya)); // (4.E27)
            let s_vy = b.f_z * (c.PVY1 + c.PVY2 * dfz) * c.LVY * b.lmuy_s + s_vyg; // (4.E29)
            (s_hy, s_vy)
        };
        let ay = b.alpha_s + s_hy; // (4.E20)
        let c_y = c.PCY1 * c.LCY; // (4.E21)
        let mu_y = (c.PDY1 + c.PDY2 * dfz) * (1.0 + c.PPY3 * dpi + c.PPY4 * dpi * dpi) * (1.0 - c.PDY3 * g * g) * b.lmuy_s; // (4.E23)
        let dy = mu_y * b.f_z; // (4.E22)
        let ey = if mf52 {
            (c.PEY1 + c.PEY2 * dfz) * (1.0 - (c.PEY3 + c.PEY4 * g) * sgn(ay)) * c.LEY
        } else {
            (c.PEY1 + c.PEY2 * dfz) * (1.0 + c.PEY5 * g * g - (c.PEY3 + c.PEY4 * g) * sgn(ay)) * c.LEY // (4.E24)
        }
        .min(1.0);
        let b_y = k_ya / (c_y * dy + EPS * sgn(dy)); // (4.E26)
        Lateral { f_y0: magic(b_y, c_y, dy, ey, ay) + s_vy, mu_y, k_ya, s_hy, s_vy, b_y, c_y } // (4.E19)
    }

    /// The forces and moments at `input` (module docs of [`super`]).
    pub fn evaluate(&self, input: &MfInput) -> MfOutput {
        if input.f_z <= 0.0 || input.f_z.is_nan() {
            return MfOutput::default();
        }
        let b = self.basic(input);
        let (kappa, gs) = (input.kappa, b.gamma_s);
        let (f_x0, mu_x, k_xk) = self.fx0(&b, kappa, input.gamma);
        let lat = self.fy0(&b, gs);

        // Combined slip: F_x = G_xα F_x0, F_y = G_yκ F_y0 + S_Vyκ.
        let f_x = self.g_xa(&b, kappa).0 * f_x0;
        let (f_y, g_yk, s_vyk) = self.fy_combined(&b, &lat, kappa);

        let (m_z, trail) = self.mz(input, &b, &lat, (k_xk, f_x, f_y, g_yk, s_vyk));
        MfOutput {
            f_x,
            f_y,
            m_x: self.mx(input, &b, f_y),
            m_y: self.my(input, f_x),
            m_z,
            f_x0,
            f_y0: lat.f_y0,
            mu_x,
            mu_y: lat.mu_y,
            k_xk,
            k_ya: lat.k_ya,
            trail,
        }
    }

    /// G_xα, the longitudinal force's combined-slip weight, and ∂G_xα/∂κ at slip κ
    /// (4.E50–4.E57).
    #[inline(always)]
    pub(super) fn g_xa(&self, b: &Basic, kappa: f64) -> (f64, f64) {
        let c = &self.c;
        let gs = b.gamma_s;
        let e_xa = (c.REX1 + c.REX2 * b.dfz).min(1.0);
        let u = c.RBX2 * kappa;
        let b_xa = (c.RBX1 + c.RBX3 * gs * gs) * cos_atan(u) * c.LXAL;
        let (num, den) = (b.alpha_s + c.RHX1, c.RHX1);
        let ((w_num, dw_num), (w_den, dw_den)) = (weight_db(b_xa, c.RCX1, e_xa, num), weight_db(b_xa, c.RCX1, e_xa, den));
        let g = w_num / w_den;
        // ∂B_xα/∂κ: d cos(atan u)/dκ = −RBX2 u / (1 + u²)^(3/2), u = RBX2 κ.
        let db = -(c.RBX1 + c.RBX3 * gs * gs) * c.LXAL * c.RBX2 * u * cos_atan(u).powi(3);
        let dg = (dw_num * w_den - w_num * dw_den) / (w_den * w_den) * db;
        (g, dg)
    }

    /// F_y at combined slip κ with its pure-slip parts `lat`, and the G_yκ and S_Vyκ it took
    /// (4.E58–4.E67).
    #[inline(always)]
    pub(super) fn fy_combined(&self, b: &Basic, lat: &Lateral, kappa: f64) -> (f64, f64, f64) {
        let c = &self.c;
        let gs = b.gamma_s;
        let d_vyk = lat.mu_y * b.f_z * (c.RVY1 + c.RVY2 * b.dfz + c.RVY3 * gs) * cos_atan(c.RVY4 * b.alpha_s);
        let s_vyk = if d_vyk == 0.0 { 0.0 } else { d_vyk * (c.RVY5 * (c.RVY6 * kappa).atan()).sin() * c.LVYKA };
        let s_hyk = c.RHY1 + c.RHY2 * b.dfz;
        let e_yk = (c.REY1 + c.REY2 * b.dfz).min(1.0);
        let b_yk = (c.RBY1 + c.RBY4 * gs * gs) * cos_atan(c.RBY2 * (b.alpha_s - c.RBY3)) * c.LYKA;
        let g_yk = weight(b_yk, c.RCY1, e_yk, kappa + s_hyk) / weight(b_yk, c.RCY1, e_yk, s_hyk);
        (g_yk * lat.f_y0 + s_vyk, g_yk, s_vyk)
    }

    /// M_z at combined slip and the pneumatic trail (4.E31–4.E49, 4.E71–4.E78; the trail's
    /// stiffness and peak factors in the MF-Tyre 6.1 form with QBZ4 and a signed QDZ3 γ).
    fn mz(&self, i: &MfInput, b: &Basic, lat: &Lateral, (k_xk, f_x, f_y, g_yk, s_vyk): (f64, f64, f64, f64, f64)) -> (f64, f64) {
        let c = &self.c;
        let (dfz, dpi, gs) = (b.dfz, b.dpi, b.gamma_s);
        let g = if self.version == MfVersion::Mf52 { i.gamma * c.LGAZ } else { i.gamma };
        let r0 = c.UNLOADED_RADIUS;
        let k_ya_p = lat.k_ya + EPS * sgn(lat.k_ya); // (4.E39)
        let s_hf = lat.s_hy + lat.s_vy / k_ya_p; // (4.E38)
        let a_r = b.alpha_s + s_hf; // (4.E37)
        let s_ht = c.QHZ1 + c.QHZ2 * dfz + (c.QHZ3 + c.QHZ4 * dfz) * gs; // (4.E35)
        let a_t = b.alpha_s + s_ht; // (4.E34)
        let b_t = (c.QBZ1 + c.QBZ2 * dfz + c.QBZ3 * dfz * dfz) * (1.0 + c.QBZ4 * g + c.QBZ5 * g.abs()) * c.LKY / b.lmuy_s; // (4.E40)
        let c_t = c.QCZ1; // (4.E41)
        let d_t = (c.QDZ1 + c.QDZ2 * dfz) * (1.0 - c.PPZ1 * dpi) * (1.0 + c.QDZ3 * g + c.QDZ4 * g * g) * b.f_z * (r0 / b.fz0p) * c.LTR; // (4.E42)
        let e_t =
            ((c.QEZ1 + c.QEZ2 * dfz + c.QEZ3 * dfz * dfz) * (1.0 + (c.QEZ4 + c.QEZ5 * gs) * FRAC_2_PI * (b_t * c_t * a_t).atan())).min(1.0); // (4.E44)
        let b_r = c.QBZ9 * c.LKY / b.lmuy_s + c.QBZ10 * lat.b_y * lat.c_y; // (4.E45)
        let d_r = if self.version == MfVersion::Mf52 {
            b.f_z * r0 * ((c.QDZ6 + c.QDZ7 * dfz) * c.LRES + (c.QDZ8 + c.QDZ9 * dfz) * g) * b.lmuy_s
        } else {
            b.f_z
                * r0
                * ((c.QDZ6 + c.QDZ7 * dfz) * c.LRES
                    + ((c.QDZ8 + c.QDZ9 * dfz) * (1.0 + c.PPZ2 * dpi) + (c.QDZ10 + c.QDZ11 * dfz) * gs.abs()) * gs * c.LKZC)
                * b.lmuy_s
                * cos_atan(b.alpha_s)
        }; // (4.E47)
        // The equivalent slip angles of combined slip (4.E77, 4.E78).
        let kk = (k_xk / k_ya_p * i.kappa).powi(2);
        let a_teq = ((a_t.tan().powi(2) + kk).sqrt()).atan() * sgn(a_t);
        let a_req = ((a_r.tan().powi(2) + kk).sqrt()).atan() * sgn(a_r);
        let cos_a = cos_atan(b.alpha_s); // cos α' (4.E6) with V_cy = V_sy; cos α = 1/√(1 + tan²α)
        let trail = magic_cos(b_t, c_t, d_t, e_t, a_teq) * cos_a; // (4.E73)
        let m_zr = if d_r == 0.0 { 0.0 } else { d_r * cos_atan(b_r * a_req) }; // (4.E75), C_r = 1
        let s = r0 * (c.SSZ1 + c.SSZ2 * (f_y / b.fz0p) + (c.SSZ3 + c.SSZ4 * dfz) * gs) * c.LS; // (4.E76)
        let m_z = match self.version {
            MfVersion::Mf52 => -trail * (f_y - s_vyk) + m_zr + s * f_x,
            MfVersion::Mf61 | MfVersion::Mf62 => {
                // F'_y: the lateral force at zero inclination (4.E74).
                let upright = if gs == 0.0 { *lat } else { self.fy0(&Basic { gamma_s: 0.0, ..*b }, 0.0) };
                -trail * g_yk * upright.f_y0 + m_zr + s * f_x // (4.E71), (4.E72)
            }
        };
        (m_z, trail)
    }

    /// M_x, the overturning moment (the MF-Tyre 6.1 form, which reduces to MF 5.2's when QSX4 …
    /// QSX14 and PPMX1 are zero).
    fn mx(&self, i: &MfInput, b: &Basic, f_y: f64) -> f64 {
        let c = &self.c;
        let (fz, fz0, g) = (b.f_z, c.FNOMIN, i.gamma);
        c.UNLOADED_RADIUS
            * fz
            * c.LMX
            * (c.QSX1 * c.LVMX - c.QSX2 * g * (1.0 + c.PPMX1 * b.dpi)
                + c.QSX3 * f_y / fz0
                + if c.QSX4 == 0.0 {
                    0.0
                } else {
                    c.QSX4
                        * (c.QSX5 * ((c.QSX6 * fz / fz0).powi(2)).atan()).cos()
                        * (c.QSX7 * g + c.QSX8 * (c.QSX9 * f_y / fz0).atan()).sin()
                }
                + c.QSX10 * (c.QSX11 * fz / fz0).atan() * g)
            + c.UNLOADED_RADIUS * c.LMX * (f_y * (c.QSX13 + c.QSX14 * g.abs()) - fz * c.QSX12 * g * g.abs())
    }

    /// M_y, the rolling resistance moment ([`rolling_moment`]).
    fn my(&self, i: &MfInput, f_x: f64) -> f64 {
        let c = &self.c;
        rolling_moment(c, self.version, RollingInput { f_z: i.f_z, v_x: i.v_x, f_x, gamma: i.gamma }, pressure_factor(c, i.pressure))
    }
}

/// (p/p_0)^QSY8, the rolling resistance's pressure factor at `pressure` \[Pa\] (`None`: INFLPRES).
pub(crate) fn pressure_factor(c: &MfCoefficients, pressure: Option<f64>) -> f64 {
    let p = pressure.unwrap_or(c.INFLPRES);
    if c.NOMPRES > 0.0 && p > 0.0 { pow(p / c.NOMPRES, c.QSY8) } else { 1.0 }
}

/// What the rolling resistance moment depends on: F_z, V_x, F_x \[N, m/s, N\] and γ \[rad\].
#[derive(Debug, Clone, Copy)]
pub(crate) struct RollingInput {
    pub f_z: f64,
    pub v_x: f64,
    pub f_x: f64,
    pub gamma: f64,
}

/// M_y \[N·m\], the rolling resistance moment (4.E70 in its MF-Tyre 6.1 form; MF 5.2's in
/// proportion to F_z) with the pressure factor `pressure` = (p/p_0)^QSY8, faded in over the
/// first VXLOW of speed so that it vanishes at standstill instead of jumping with the sign of
/// V_x. Negative when rolling forward: it opposes the spin.
#[inline]
pub(crate) fn rolling_moment(c: &MfCoefficients, version: MfVersion, i: RollingInput, pressure: f64) -> f64 {
    let (fz0, v) = (c.FNOMIN, i.v_x / c.LONGVL);
    let speed_terms = c.QSY1 + c.QSY2 * i.f_x / fz0 + c.QSY3 * v.abs() + c.QSY4 * v.powi(4);
    let m = match version {
        MfVersion::Mf52 => -c.UNLOADED_RADIUS * i.f_z * c.LMY * speed_terms,
        MfVersion::Mf61 | MfVersion::Mf62 => {
            -c.UNLOADED_RADIUS
                * fz0
                * c.LMY
                * (speed_terms + (c.QSY5 + c.QSY6 * i.f_z / fz0) * i.gamma * i.gamma)
                * pow(i.f_z / fz0, c.QSY7)
                * pressure
        }
    };
    m * (i.v_x / c.VXLOW).clamp(-1.0, 1.0)
}

/// The trail's cosine form, `D cos(C atan(B x − E (B x − atan(B x))))`.
#[inline(always)]
fn magic_cos(b: f64, c: f64, d: f64, e: f64, x: f64) -> f64 {
    d * weight(b, c, e, x)
}

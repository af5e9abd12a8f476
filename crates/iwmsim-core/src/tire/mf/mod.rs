//! The Magic Formula tyre (MF 5.2, 6.1 and 6.2): steady-state forces and moments from a
//! property file's coefficients.
//!
//! # Equations
//!
//! The numbers are those of Pacejka, *Tire and Vehicle Dynamics* (3rd ed., 2012), §4.3.2 and
//! Appendix 3 ("4.E1" …), which the MF-Tyre 6.1 documentation follows. Turn slip is out of
//! scope (all ζ = 1): iwmsim's tyres do not spin about their vertical axis.
//!
//! ```text
//! F'z0 = LFZO·FNOMIN,  dfz = (Fz − F'z0)/F'z0,  dpi = (p − NOMPRES)/NOMPRES      (4.E1, 4.E2)
//! α* = tan α,  γ* = sin γ (MF 5.2: γ* = γ)                                      (4.E3, 4.E4)
//! λ*μ = λμ / (1 + LMUV·Vs/LONGVL)                                               (4.E7)
//!
//! Fx0 = Dx sin(Cx atan(Bx κx − Ex (Bx κx − atan(Bx κx)))) + SVx                 (4.E9)
//!   κx = κ + SHx,  Cx = PCX1·LCX,  Dx = μx Fz
//!   μx = (PDX1 + PDX2 dfz)(1 + PPX3 dpi + PPX4 dpi²)(1 − PDX3 γ²) λ*μx
//!   Ex = (PEX1 + PEX2 dfz + PEX3 dfz²)(1 − PEX4 sgn κx) LEX ≤ 1
//!   Kxκ = Fz (PKX1 + PKX2 dfz) e^{PKX3 dfz} (1 + PPX1 dpi + PPX2 dpi²) LKX,  Bx = Kxκ/(Cx Dx)
//!   SHx = (PHX1 + PHX2 dfz) LHX,  SVx = Fz (PVX1 + PVX2 dfz) LVX λ'μx
//!
//! Fy0 = Dy sin(Cy atan(By αy − Ey (By αy − atan(By αy)))) + SVy                 (4.E19)
//!   Kyα = PKY1 F'z0 (1 + PPY1 dpi)(1 − PKY3 |γ*|) sin(PKY4 atan(Fz/F'z0 / ((PKY2 + PKY5 γ*²)(1 + PPY2 dpi)))) LKY
//!   SHy = (PHY1 + PHY2 dfz) LHY + (Kyγ0 γ* − SVyγ)/Kyα,  SVy = Fz (PVY1 + PVY2 dfz) LVY λ'μy + SVyγ
//!   (MF 5.2: SHy = … + PHY3 γ,  SVy = Fz ((PVY1 + PVY2 dfz) LVY + (PVY3 + PVY4 dfz) γ) λ'μy)
//!
//! Fx = Gxα Fx0,  Gxα = cos(Cxα atan(Bxα αs − …)) / cos(Cxα atan(Bxα SHxα − …))    (4.E50–4.E57)
//! Fy = Gyκ Fy0 + SVyκ                                                           (4.E58–4.E67)
//! Mz = −t F'y + Mzr + s Fx  (MF 5.2: −t (Fy − SVyκ) + Mzr + s Fx)               (4.E71–4.E78)
//! ```
//!
//! The choices among the published forms, each where the book and the MF-Tyre implementation
//! differ, are the implementation's (so that a file gives what its fitting tool gave):
//! - λ'μ = λ*μ (the digressive friction factor with A_μ = 1; the book suggests A_μ = 10,
//!   which differs only when LMUX or LMUY ≠ 1, and then only in the vertical shifts);
//! - the trail's B_t and D_t use QBZ4·γ + QBZ5·|γ| and QDZ3·γ (the form the coefficients of a
//!   6.1 file are fitted to) rather than the book's QBZ5·|γ*| + QBZ6·γ*² and QDZ3·|γ*|;
//! - cos α' = cos α: the contact centre's side speed is the slip's (`V_cy = V_sy`);
//! - M_y is (4.E70) with F_z0 = FNOMIN in front and (F_z/F_z0)^QSY7 (p/p_0)^QSY8 after, and is
//!   faded in linearly over the first VXLOW of speed, so that it is zero at standstill;
//! - M_x is the MF-Tyre 6.1 form with QSX1 … QSX14.
//!
//! MF 6.1 and 6.2 share these steady-state equations; 6.2 differs in the low-speed and loaded
//! radius models, which iwmsim does not take from the file.

mod coefficients;
mod eval;
mod quarter;

pub use coefficients::{Dimension, MF_IGNORED_SECTIONS, MF_KEYS, MfCoefficients, MfKey, mf_key};
pub use eval::{MfInput, MfOutput};
pub use quarter::MfLongitudinal;

use serde::{Deserialize, Serialize};

/// The Magic Formula version a property file is fitted to (`[MODEL] FITTYP`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MfVersion {
    /// MF 5.2 (FITTYP 6, 21 or 52, or a PAC2002 file).
    Mf52,
    /// MF 6.1 (FITTYP 61).
    Mf61,
    /// MF 6.2 (FITTYP 62).
    Mf62,
}

impl MfVersion {
    /// The version for a FITTYP, or `None` for one the model does not know.
    pub fn from_fittyp(fittyp: f64) -> Option<Self> {
        if fittyp == 6.0 || fittyp == 21.0 || fittyp == 52.0 {
            Some(Self::Mf52)
        } else if fittyp == 61.0 {
            Some(Self::Mf61)
        } else if fittyp == 62.0 {
            Some(Self::Mf62)
        } else {
            None
        }
    }

    /// The version as people write it ("MF 6.1").
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Mf52 => "MF 5.2",
            Self::Mf61 => "MF 6.1",
            Self::Mf62 => "MF 6.2",
        }
    }
}

/// A Magic Formula tyre: its version and coefficients (SI).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MagicFormula {
    /// The equations' version.
    pub version: MfVersion,
    /// The coefficients, by their property-file names.
    pub c: MfCoefficients,
}

impl MfCoefficients {
    /// dpi — the pressure increment (p − NOMPRES)/NOMPRES at pressure `p` \[Pa\] (4.E2b); 0
    /// where the file gives no nominal pressure.
    #[inline]
    pub fn dpi(&self, p: f64) -> f64 {
        if self.NOMPRES > 0.0 { (p - self.NOMPRES) / self.NOMPRES } else { 0.0 }
    }
}

/// A tyre that cannot be evaluated: the key at fault and what is wrong with it.
#[derive(Debug, Clone, PartialEq)]
pub struct MfError {
    /// The property-file key (`FNOMIN`).
    pub key: &'static str,
    /// What is wrong and what is allowed, starting with `KEY = value`.
    pub message: String,
}

impl std::fmt::Display for MfError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

/// A peak of a pure-slip curve: the friction coefficient |F|/F_z and the slip where it is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MfPeak {
    /// |F|/F_z at the peak \[–\].
    pub mu: f64,
    /// κ \[–\] or α \[rad\] of the peak.
    pub slip: f64,
}

impl MagicFormula {
    /// The tyre of coefficients `c`, its version from `c.FITTYP`, checked
    /// ([`MagicFormula::validate`]).
    pub fn new(c: MfCoefficients) -> Result<Self, MfError> {
        let version = MfVersion::from_fittyp(c.FITTYP).ok_or_else(|| MfError {
            key: "FITTYP",
            message: format!("FITTYP = {}: allowed are 6, 21 or 52 (MF 5.2), 61 (MF 6.1) and 62 (MF 6.2)", c.FITTYP),
        })?;
        let tire = Self { version, c };
        tire.validate()?;
        Ok(tire)
    }

    /// Checks what the equations divide by: FNOMIN, UNLOADED_RADIUS and LONGVL above zero, VXLOW
    /// above zero, and each value finite or an infinite range limit. Names the key.
    pub fn validate(&self) -> Result<(), MfError> {
        for k in MF_KEYS {
            let v = self.c.get(k.name).unwrap_or(f64::NAN);
            let range_limit = k.section.ends_with("_RANGE");
            if v.is_nan() || (v.is_infinite() && !range_limit) {
                return Err(MfError { key: k.name, message: format!("{} = {v}: must be a finite number", k.name) });
            }
        }
        for (name, v, unit) in [
            ("FNOMIN", self.c.FNOMIN, "N"),
            ("UNLOADED_RADIUS", self.c.UNLOADED_RADIUS, "m"),
            ("LONGVL", self.c.LONGVL, "m/s"),
            ("VXLOW", self.c.VXLOW, "m/s"),
            ("LFZO", self.c.LFZO, "-"),
        ] {
            if v <= 0.0 {
                return Err(MfError { key: name, message: format!("{name} = {v} {unit}: must be above zero") });
            }
        }
        Ok(())
    }

    /// The vertical stiffness C_z = VERTICAL_STIFFNESS (1 + PFZ1 dpi) \[N/m\] at the file's
    /// pressure, and the effective rolling radius of the free-rolling tyre at load `f_z` \[N\]
    /// at rest (Ω = 0): R_e = R0 Q_RE0 − (F_z0/C_z)(DREFF atan(BREFF F_z/F_z0) + FREFF F_z/F_z0)
    /// \[m\] (Pacejka 2012, A3; the MF-Tyre 6.1 form). `None` where the file gives no
    /// vertical stiffness.
    pub fn vertical(&self, f_z: f64) -> Option<(f64, f64)> {
        let c = &self.c;
        if c.VERTICAL_STIFFNESS <= 0.0 {
            return None;
        }
        let dpi = c.dpi(c.INFLPRES);
        let c_z = c.VERTICAL_STIFFNESS * (1.0 + c.PFZ1 * dpi);
        let rho = f_z / c.FNOMIN;
        let r_e = c.UNLOADED_RADIUS * c.Q_RE0 - c.FNOMIN / c_z * (c.DREFF * (c.BREFF * rho).atan() + c.FREFF * rho);
        Some((c_z, r_e))
    }

    /// The peak of |F_x0(κ)|/F_z over κ ∈ \[0, 1\] (`driving`) or \[−1, 0\] (braking), at load
    /// `f_z` \[N\], upright, at the file's pressure: a scan of 400 points refined by golden
    /// sections to 1e-9 in κ.
    pub fn peak_longitudinal(&self, f_z: f64, driving: bool) -> MfPeak {
        let s = if driving { 1.0 } else { -1.0 };
        let mu = |k: f64| (self.evaluate(&MfInput::longitudinal(self, s * k, f_z)).f_x0 / f_z).abs();
        let (slip, mu_p) = maximise(mu, 1.0);
        MfPeak { mu: mu_p, slip: s * slip }
    }

    /// The peak of |F_y0(α)|/F_z over α ∈ \[0, π/4\] at load `f_z` \[N\], upright (as
    /// [`MagicFormula::peak_longitudinal`]).
    pub fn peak_lateral(&self, f_z: f64) -> MfPeak {
        let mu = |a: f64| (self.evaluate(&MfInput::lateral(self, a, f_z)).f_y0 / f_z).abs();
        let (slip, mu_p) = maximise(mu, std::f64::consts::FRAC_PI_4);
        MfPeak { mu: mu_p, slip }
    }
}

/// The maximum of `f` on \[0, `hi`\]: the best of a 400-point scan (the last of equal
/// values), refined by golden sections between its neighbours; `f` is evaluated once per
/// point. Returns (argument, value).
pub(crate) fn maximise(f: impl Fn(f64) -> f64, hi: f64) -> (f64, f64) {
    const N: usize = 400;
    let x = |i: usize| hi * i as f64 / N as f64;
    let (best, f_best) = (0..=N).map(|i| (i, f(x(i)))).max_by(|a, b| a.1.total_cmp(&b.1)).unwrap_or((0, f(0.0)));
    let (mut a, mut b) = (x(best.saturating_sub(1)), x((best + 1).min(N)));
    let r = (5f64.sqrt() - 1.0) / 2.0;
    while b - a > 1e-9 * hi {
        let (c, d) = (b - r * (b - a), a + r * (b - a));
        if f(c) >= f(d) { b = d } else { a = c }
    }
    let m = 0.5 * (a + b);
    let f_m = f(m);
    if f_m >= f_best { (m, f_m) } else { (x(best), f_best) }
}

#[cfg(test)]
mod tests;

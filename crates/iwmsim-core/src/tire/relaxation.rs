//! Transient longitudinal slip: the tyre's force follows the slip through its carcass, with a
//! relaxation length σ_κ (`tire.relaxation`; docs/MODEL.md §3, "Transient slip").
//!
//! # Equations
//!
//! The single contact point model of Pacejka, *Tire and Vehicle Dynamics* (3rd ed., 2012),
//! §7.2, in the MF sign of κ (positive driving), with V_sx = v − ωR_e the slip speed:
//!
//! ```text
//! σ_κ dκ'/dt + |v| κ' = −V_sx = ωR_e − v
//! κ_eff = κ' + d_low(v) (ωR_e − v),    d_low(v) = d_0 · ½ (1 + cos(π |v| / V_low))  for |v| < V_low, else 0
//! λ     = −κ_eff (κ_eff ≤ 0),  −κ_eff / (1 + κ_eff) (κ_eff > 0),    clamped to [−1, 1]
//! F_x   = −μ(λ, F_z) F_z
//! ```
//!
//! In steady state κ' is the kinematic slip (ωR_e − v)/|v|, and λ the slip ratio of
//! [`super::slip_ratio`]. The equation has no division by the speed: at standstill the carcass
//! is a spring of stiffness C_Fκ/σ_κ (C_Fκ the slip stiffness), which the wheel's inertia would
//! set ringing. Below V_low a slip-speed damping `C_Fκ d_low` fades in, the low-speed treatment
//! of the book (§8.6, the damping k_Vlow added to the slip): `d_0 = 2 ζ √(J / (R_e² σ_κ C_Fκ))`
//! damps the wheel on the carcass spring by the ratio ζ (`tire.relaxation.damping_ratio`,
//! 1: critical) at the static load.
//!
//! The relaxation length:
//!
//! - `length`: a constant, `tire.relaxation.length`;
//! - `file`, MF 6.1 and 6.2: σ_κ = K_xκ / C_x (Pacejka 2012, A3.9), with the slip stiffness
//!   K_xκ(F_z) of the curve and the carcass's longitudinal stiffness C_x = LONGITUDINAL_STIFFNESS
//!   (1 + PCFX1 dfz + PCFX2 dfz²)(1 + PCFX3 dpi) (A3.10);
//! - `file`, MF 5.2: σ_κ = F_z (PTX1 + PTX2 dfz) exp(PTX3 dfz) (R0 / F_z0') LSGKP.

use super::Friction;
use super::mf::{MagicFormula, MfVersion};
use serde::{Deserialize, Serialize};

/// Where the relaxation length comes from (`tire.relaxation.kind`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RelaxationKind {
    /// No relaxation: the force follows the kinematic slip at once (the paper's tyre).
    #[default]
    Off,
    /// The Magic Formula file's: K_xκ/C_x (MF 6.x) or PTX1–PTX3 (MF 5.2).
    File,
    /// A constant length, `tire.relaxation.length`.
    Length,
}

impl RelaxationKind {
    /// The name as a scenario file writes it.
    pub fn as_str(self) -> &'static str {
        match self {
            RelaxationKind::Off => "off",
            RelaxationKind::File => "file",
            RelaxationKind::Length => "length",
        }
    }
}

/// `tire.relaxation`: the transient slip's settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RelaxationParams {
    /// Where σ_κ comes from (default: off).
    pub kind: RelaxationKind,
    /// σ_κ with `kind = "length"` \[m\].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub length: Option<f64>,
    /// V_low — the speed below which the low-speed damping fades in \[m/s\] (default: the
    /// Magic Formula file's VXLOW, else 1 m/s).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub v_low: Option<f64>,
    /// ζ — the low-speed damping of the wheel on the carcass spring, as a ratio of critical
    /// \[–\] (default: 1).
    pub damping_ratio: f64,
    /// σ_y — the lateral relaxation length of a full vehicle's tyre \[m\] (None: off, the lateral
    /// force follows the kinematic slip angle at once): the force follows the relaxed lateral
    /// slip s_y' of `σ_y ṡ_y' + |v_x| s_y' = v_y` (docs/MODEL.md §16, "Lateral relaxation").
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lateral_length: Option<f64>,
}

impl Default for RelaxationParams {
    fn default() -> Self {
        Self { kind: RelaxationKind::Off, length: None, v_low: None, damping_ratio: 1.0, lateral_length: None }
    }
}

impl RelaxationParams {
    /// Whether relaxation is off and nothing else is set (the section is then not written).
    pub fn is_default(&self) -> bool {
        *self == Self::default()
    }
}

/// How σ_κ depends on the load.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Length {
    Constant(f64),
    /// K_xκ(F_z) / C_x(F_z): C_x = c0 (1 + c1 dfz + c2 dfz²), pressure folded into c0.
    Stiffness {
        c0: f64,
        c1: f64,
        c2: f64,
        fz0p: f64,
    },
    /// F_z (p1 + p2 dfz) exp(p3 dfz) · scale, scale = R0 LSGKP / F_z0'.
    Mf52 {
        p1: f64,
        p2: f64,
        p3: f64,
        scale: f64,
        fz0p: f64,
    },
}

/// A corner's resolved transient slip (module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct Relaxation {
    length: Length,
    /// V_low \[m/s\].
    v_low: f64,
    /// d_0 \[s/m\].
    d0: f64,
}

/// The smallest relaxation length \[m\]: a load near zero gives K_xκ → 0.
const SIGMA_MIN: f64 = 1e-3;

/// Why a relaxation cannot be built: the field at fault, its value and what is allowed.
#[derive(Debug, Clone, PartialEq)]
pub struct RelaxationError {
    /// The scenario path (`tire.relaxation.length`, `tire.mf.LONGITUDINAL_STIFFNESS`).
    pub field: String,
    /// The value as written.
    pub value: String,
    /// What is allowed.
    pub expected: String,
}

impl Relaxation {
    /// The relaxation of `p` for the friction curve `friction` at the static load `f_z0` \[N\],
    /// on a wheel of inertia `j_wheel` \[kg·m²\] and rolling radius `r_e` \[m\]; `None` when off.
    /// The values' ranges are the parameter table's, checked with the scenario
    /// (`TireParams::validate`); this checks what needs the curve: a length where one is
    /// needed, a file that gives one.
    pub fn new(p: &RelaxationParams, friction: &Friction, f_z0: f64, j_wheel: f64, r_e: f64) -> Result<Option<Self>, RelaxationError> {
        let err = |field: &str, value: String, expected: &str| RelaxationError { field: field.into(), value, expected: expected.into() };
        let mf = match friction {
            Friction::MagicFormula(m) => Some(m.tire()),
            Friction::Burckhardt(_) => None,
        };
        let length = match p.kind {
            RelaxationKind::Off => return Ok(None),
            RelaxationKind::Length => match p.length {
                Some(l) => Length::Constant(l),
                None => {
                    return Err(err(
                        "tire.relaxation.length",
                        "(not set)".into(),
                        "the longitudinal relaxation length σ_κ in m with tire.relaxation.kind = \"length\" (a passenger car's is of the order of 0.1 to 0.3 m)",
                    ));
                }
            },
            RelaxationKind::File => {
                let Some(t) = mf else {
                    return Err(err(
                        "tire.relaxation.kind",
                        "\"file\"".into(),
                        "\"off\" or \"length\" with tire.kind = \"burckhardt\": only a Magic Formula file gives a relaxation length",
                    ));
                };
                Self::of_file(t)
                    .map_err(|(key, expected)| err(&format!("tire.mf.{key}"), t.c.get(key).unwrap_or(0.0).to_string(), &expected))?
            }
        };
        let v_low = p.v_low.or(mf.map(|t| t.c.VXLOW)).unwrap_or(1.0);
        let mut r = Self { length, v_low, d0: 0.0 };
        // C_Fκ at the static load: F_z0 |dμ/dλ| at λ = 0.
        let c_fk = f_z0 * friction.mu_slope(0.0, f_z0).1.abs();
        if c_fk > 0.0 {
            r.d0 = 2.0 * p.damping_ratio * (j_wheel / (r_e * r_e * r.sigma(f_z0, friction) * c_fk)).sqrt();
        }
        Ok(Some(r))
    }

    /// σ_κ of a property file, or the key that is missing and why.
    fn of_file(t: &MagicFormula) -> Result<Length, (&'static str, String)> {
        let c = &t.c;
        let fz0p = c.LFZO * c.FNOMIN;
        let dpi = c.dpi(c.INFLPRES);
        match t.version {
            MfVersion::Mf52 => {
                if c.PTX1 <= 0.0 {
                    return Err(("PTX1", "a relaxation length coefficient above zero in [LONGITUDINAL_COEFFICIENTS] for tire.relaxation.kind = \"file\" (or use kind = \"length\")".into()));
                }
                Ok(Length::Mf52 { p1: c.PTX1, p2: c.PTX2, p3: c.PTX3, scale: c.UNLOADED_RADIUS * c.LSGKP / fz0p, fz0p })
            }
            _ => {
                if c.LONGITUDINAL_STIFFNESS <= 0.0 {
                    return Err(("LONGITUDINAL_STIFFNESS", "the carcass's longitudinal stiffness in N/m above zero in [STRUCTURAL] for tire.relaxation.kind = \"file\" (or use kind = \"length\")".into()));
                }
                let c0 = c.LONGITUDINAL_STIFFNESS * (1.0 + c.PCFX3 * dpi);
                Ok(Length::Stiffness { c0, c1: c.PCFX1, c2: c.PCFX2, fz0p })
            }
        }
    }

    /// σ_κ \[m\] at load `f_z` \[N\] on the curve `friction` (whose slip stiffness the MF 6.x
    /// length divides), at least 1 mm.
    #[inline]
    pub fn sigma(&self, f_z: f64, friction: &Friction) -> f64 {
        let sigma = match self.length {
            Length::Constant(l) => l,
            Length::Stiffness { c0, c1, c2, fz0p } => {
                let dfz = (f_z - fz0p) / fz0p;
                let c_x = c0 * (1.0 + dfz * (c1 + c2 * dfz));
                let k = match friction {
                    Friction::MagicFormula(m) => m.slip_stiffness(f_z.max(0.0)),
                    Friction::Burckhardt(_) => 0.0,
                };
                if c_x > 0.0 { k / c_x } else { SIGMA_MIN }
            }
            Length::Mf52 { p1, p2, p3, scale, fz0p } => {
                let dfz = (f_z - fz0p) / fz0p;
                f_z.max(0.0) * (p1 + p2 * dfz) * (p3 * dfz).exp() * scale
            }
        };
        sigma.max(SIGMA_MIN)
    }

    /// d_low(v) \[s/m\]: the low-speed damping's weight on the slip speed at speed `v` \[m/s\]
    /// (module docs).
    #[inline(always)]
    pub fn low_speed(&self, v: f64) -> f64 {
        let a = v.abs();
        if a < self.v_low { 0.5 * self.d0 * (1.0 + (std::f64::consts::PI * a / self.v_low).cos()) } else { 0.0 }
    }

    /// V_low \[m/s\].
    pub fn v_low(&self) -> f64 {
        self.v_low
    }

    /// d_0 \[s/m\].
    pub fn damping(&self) -> f64 {
        self.d0
    }
}

/// σ_κ \[m\] of a property file at load `f_z` \[N\], upright at the file's pressure (module
/// docs: K_xκ/C_x for MF 6.x, PTX1–PTX3 for MF 5.2), or `None` where the file gives neither
/// LONGITUDINAL_STIFFNESS (6.x) nor PTX1 (5.2).
pub fn file_longitudinal_length(t: &MagicFormula, f_z: f64) -> Option<f64> {
    let length = Relaxation::of_file(t).ok()?;
    let curve = Friction::MagicFormula(Box::new(super::mf::MfLongitudinal::new(t, None).ok()?));
    Some(Relaxation { length, v_low: 1.0, d0: 0.0 }.sigma(f_z, &curve))
}

/// σ_α \[m\], the lateral relaxation length of a property file at load `f_z` \[N\], upright at
/// the file's pressure: MF 6.x K_yα/C_y with C_y = LATERAL_STIFFNESS (1 + PCFY1 dfz + PCFY2
/// dfz²)(1 + PCFY3 dpi) (Pacejka 2012, A3.9–A3.10); MF 5.2 PTY1 sin(2 atan(F_z/(PTY2 F_z0')))
/// R0 LFZO LSGAL. `None` where the file gives neither LATERAL_STIFFNESS (6.x) nor PTY1 (5.2).
/// For the vehicle's slip angles; the quarter car has none.
pub fn file_lateral_length(t: &MagicFormula, f_z: f64) -> Option<f64> {
    let c = &t.c;
    let fz0p = c.LFZO * c.FNOMIN;
    let sigma = match t.version {
        MfVersion::Mf52 => {
            if c.PTY1 <= 0.0 || c.PTY2 == 0.0 {
                return None;
            }
            c.PTY1 * (2.0 * (f_z / (c.PTY2 * fz0p)).atan()).sin() * c.UNLOADED_RADIUS * c.LFZO * c.LSGAL
        }
        _ => {
            if c.LATERAL_STIFFNESS <= 0.0 {
                return None;
            }
            let dfz = (f_z - fz0p) / fz0p;
            let dpi = c.dpi(c.INFLPRES);
            let c_y = c.LATERAL_STIFFNESS * (1.0 + dfz * (c.PCFY1 + c.PCFY2 * dfz)) * (1.0 + c.PCFY3 * dpi);
            let k_ya = t.evaluate(&super::mf::MfInput::lateral(t, 0.0, f_z)).k_ya.abs();
            if c_y > 0.0 { k_ya / c_y } else { return None }
        }
    };
    Some(sigma.max(SIGMA_MIN))
}

/// dκ'/dt \[1/s\] at transient slip `kappa`, speed `v` \[m/s\], wheel rim speed `omega_r` = ωR_e
/// \[m/s\] and relaxation length `sigma` \[m\].
#[inline(always)]
pub fn transient_rate(kappa: f64, v: f64, omega_r: f64, sigma: f64) -> f64 {
    (omega_r - v - v.abs() * kappa) / sigma
}

/// The slip ratio λ of the MF slip κ and dλ/dκ: braking λ = −κ, driving λ = −κ/(1 + κ),
/// clamped to \[−1, 1\] (slope zero where clamped).
#[inline(always)]
pub fn slip_of_kappa(kappa: f64) -> (f64, f64) {
    if kappa <= 0.0 {
        if kappa >= -1.0 { (-kappa, -1.0) } else { (1.0, 0.0) }
    } else {
        let q = 1.0 + kappa;
        (-kappa / q, -1.0 / (q * q))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tire::Burckhardt;

    fn dry() -> Friction {
        Friction::Burckhardt(Burckhardt { c1: 1.2801, c2: 23.99, c3: 0.52 })
    }

    #[test]
    fn the_slip_map_inverts_the_mf_map_and_its_slope_is_the_derivative() {
        for kappa in [-1.0, -0.3, -0.01, 0.0, 0.01, 0.2, 3.0] {
            let (l, dl) = slip_of_kappa(kappa);
            // The MF curve's map back: braking κ = −λ, driving κ = −λ/(1 + λ).
            let back = if l >= 0.0 { -l } else { -l / (1.0 + l) };
            assert!((back - kappa).abs() < 1e-12 * (1.0 + kappa.abs()), "κ {kappa} → λ {l} → {back}");
            let h = 1e-7;
            let fd = (slip_of_kappa(kappa + h).0 - slip_of_kappa(kappa - h).0) / (2.0 * h);
            // Not at the kinks: κ = 0 (the branches meet) and κ = −1 (the clamp).
            if kappa != 0.0 && kappa != -1.0 {
                assert!((fd - dl).abs() < 1e-6, "κ {kappa}: {dl} vs {fd}");
            }
        }
        assert_eq!(slip_of_kappa(-1.5), (1.0, 0.0));
    }

    #[test]
    fn the_transient_slip_settles_on_the_kinematic_slip_with_time_constant_sigma_over_v() {
        // Closed form at constant v and ωR: κ'(t) = κ_ss (1 − e^{−v t/σ}).
        let (v, omega_r, sigma) = (20.0, 18.0, 0.2);
        let kss = (omega_r - v) / v;
        let (mut k, dt) = (0.0, 1e-6);
        let t_end = 0.01;
        for _ in 0..(t_end / dt) as usize {
            // RK2 (midpoint), error O(dt²).
            let mid = k + 0.5 * dt * transient_rate(k, v, omega_r, sigma);
            k += dt * transient_rate(mid, v, omega_r, sigma);
        }
        let exact = kss * (1.0 - (-v * t_end / sigma).exp());
        assert!((k - exact).abs() < 1e-9, "{k} vs {exact}");
    }

    #[test]
    fn a_constant_length_damps_critically_at_the_static_load() {
        let f = dry();
        let p = RelaxationParams { kind: RelaxationKind::Length, length: Some(0.15), ..RelaxationParams::default() };
        let r = Relaxation::new(&p, &f, 3000.0, 0.9, 0.316).unwrap().unwrap();
        assert_eq!(r.sigma(5000.0, &f), 0.15);
        // The wheel on the carcass spring at standstill: m = J/R², k = C/σ, c = C d_0 = 2√(mk).
        let c_fk = 3000.0 * f.mu_slope(0.0, 3000.0).1;
        let (m, k) = (0.9 / (0.316 * 0.316), c_fk / 0.15);
        assert!((c_fk * r.damping() - 2.0 * (m * k).sqrt()).abs() < 1e-9 * c_fk * r.damping());
        // Full at standstill, half at V_low/2, none from V_low on.
        assert_eq!(r.low_speed(0.0), r.damping());
        assert!((r.low_speed(0.5) - 0.5 * r.damping()).abs() < 1e-15);
        assert_eq!(r.low_speed(1.0), 0.0);
        assert_eq!(r.v_low(), 1.0);
    }

    #[test]
    fn bad_settings_name_their_field() {
        let f = dry();
        let none = RelaxationParams { kind: RelaxationKind::Length, ..RelaxationParams::default() };
        assert_eq!(Relaxation::new(&none, &f, 3000.0, 0.9, 0.3).unwrap_err().field, "tire.relaxation.length");
        let file = RelaxationParams { kind: RelaxationKind::File, ..RelaxationParams::default() };
        assert_eq!(Relaxation::new(&file, &f, 3000.0, 0.9, 0.3).unwrap_err().field, "tire.relaxation.kind");
        assert_eq!(Relaxation::new(&RelaxationParams::default(), &f, 3000.0, 0.9, 0.3), Ok(None));
    }
}

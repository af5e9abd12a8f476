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
//! Submodules: [`magnetics`] (ψ, co-energy, torque), [`converter`] (half bridge and current
//! chopping), [`uemf`] (eccentricity and the unbalanced electromagnetic force).

pub mod converter;
pub mod magnetics;
pub mod uemf;

pub use converter::{Chopping, ChoppingParams, CurrentChopper, PhaseSwitch};
pub use magnetics::{FluxTable, FourierMagnetics, MAX_FLUX_TERMS, Magnetics, MagneticsSpec, PhasePoint, PhasePoints};
pub use uemf::{Eccentricity, LongitudinalUemf, stability_ratio};

use serde::{Deserialize, Serialize};

use crate::error::{Result, check};
use crate::math::{fclamp, fmax, sin_cos};
use crate::units::deg_to_rad;

/// Number of phases.
pub const N_PHASES: usize = 4;
/// N_r — rotor poles.
pub const ROTOR_POLES: f64 = 6.0;
/// Rotor pole pitch, 360°/N_r \[rad\].
pub const POLE_PITCH: f64 = std::f64::consts::TAU / ROTOR_POLES;
/// Stroke angle, one pole pitch over the four phases \[rad\].
pub const STROKE: f64 = POLE_PITCH / N_PHASES as f64;

/// The machine: magnetics, electrical and geometric data.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SrmParams {
    /// Flux linkage model (default: the Fourier model of paper Eq. 9 with docs/MODEL.md §0.2 data).
    pub magnetics: MagneticsSpec,
    /// R — phase resistance \[Ω\]. Assumption, docs/MODEL.md §0.2 (default: 0.15).
    pub resistance: f64,
    /// V_dc — DC bus voltage \[V\]. Assumption, docs/MODEL.md §0.2 (default: 96).
    pub dc_voltage: f64,
    /// l_g — nominal air gap \[m\]. Paper §3.2 (default: 8e-4).
    pub air_gap: f64,
    /// β_s — stator pole arc \[deg\]. Assumption, docs/MODEL.md §0.2 (default: 21).
    pub stator_pole_arc_deg: f64,
    /// β_r — rotor pole arc \[deg\]. Assumption, docs/MODEL.md §0.2 (default: 23).
    pub rotor_pole_arc_deg: f64,
    /// β_1..β_4 — phase structure angles \[deg\]. Paper §3.2 (default: 0, 45, 90, 135).
    pub phase_structure_deg: [f64; N_PHASES],
    /// θ_0 — rotor angle at the start of the run \[deg\]; it shifts the UEMF phase (default: 0).
    pub initial_angle_deg: f64,
    /// k_u — UEMF strength factor on Eq. (14) \[–\]; 1 is the paper's equation. The one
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
        let Self {
            magnetics,
            resistance,
            dc_voltage,
            air_gap,
            stator_pole_arc_deg,
            rotor_pole_arc_deg,
            phase_structure_deg,
            initial_angle_deg,
            uemf_scale,
        } = self;
        magnetics.validate(&format!("{prefix}.magnetics"))?;
        for (key, value) in [
            ("resistance", resistance),
            ("dc_voltage", dc_voltage),
            ("air_gap", air_gap),
            ("stator_pole_arc_deg", stator_pole_arc_deg),
            ("rotor_pole_arc_deg", rotor_pole_arc_deg),
            ("initial_angle_deg", initial_angle_deg),
            ("uemf_scale", uemf_scale),
        ] {
            check(&format!("{prefix}.{key}"), *value)?;
        }
        for (k, b) in phase_structure_deg.iter().enumerate() {
            check(&format!("{prefix}.phase_structure_deg[{k}]"), *b)?;
        }
        Ok(())
    }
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
    /// Path of the longitudinal UEMF (E16) (default: paper).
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
        // `longitudinal_uemf` is an enum and the flags are plain booleans: serde admitted them.
        let Self { enabled: _, srm, control, eccentricity, longitudinal_uemf: _, allow_unstable: _ } = self;
        srm.validate(&format!("{prefix}.srm"))?;
        control.validate(&format!("{prefix}.control"))?;
        eccentricity.validate(&format!("{prefix}.eccentricity"))
    }
}

/// Everything the motor computes in one derivative evaluation.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct MotorOutputs {
    /// T_m — motor torque on the wheel \[N·m\] (negative brakes).
    pub torque: f64,
    /// T_k — phase torques \[N·m\].
    pub phase_torque: [f64; N_PHASES],
    /// U_k — phase voltages \[V\].
    pub phase_voltage: [f64; N_PHASES],
    /// ψ_k — phase flux linkages \[Wb\].
    pub phase_flux: [f64; N_PHASES],
    /// F_uv — vertical UEMF \[N\] (+ on the rotor).
    pub f_uv: f64,
    /// F_ul — longitudinal UEMF \[N\].
    pub f_ul: f64,
    /// ε_x — longitudinal eccentricity in use \[m\].
    pub eps_x: f64,
    /// ε_y — vertical eccentricity in use \[m\].
    pub eps_y: f64,
    /// P_e = Σ U_k i_k — electrical power drawn from the bus \[W\] (negative: returned).
    pub power_electrical: f64,
    /// P_cu = R Σ i_k² — copper loss \[W\].
    pub power_copper: f64,
    /// P_m = T_m ω — mechanical power delivered to the wheel \[W\] (negative when braking).
    pub power_mechanical: f64,
    /// W = Σ (ψ_k i_k − W′_k) — stored magnetic energy \[J\].
    pub magnetic_energy: f64,
}

/// The electrical part of one motor evaluation ([`Srm::electrics`]): everything that does not
/// depend on the eccentricity.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Electrics {
    /// Whether any phase conducts (all else is zero otherwise).
    pub energised: bool,
    /// T_m — motor torque \[N·m\].
    pub torque: f64,
    /// g_k = k_u |T_k| δ_k — the UEMF pull factors of the phases \[N·m\].
    pub pull: [f64; N_PHASES],
    /// T_k — phase torques \[N·m\].
    pub phase_torque: [f64; N_PHASES],
    /// U_k — phase voltages \[V\].
    pub phase_voltage: [f64; N_PHASES],
    /// ψ_k — phase flux linkages \[Wb\].
    pub phase_flux: [f64; N_PHASES],
    /// ∂ψ_k/∂i — incremental inductances \[H\].
    pub inductance: [f64; N_PHASES],
    /// ∂ψ_k/∂θ \[Wb/rad\], also ∂T_k/∂i (the co-energy's mixed derivative).
    pub dpsi_dtheta: [f64; N_PHASES],
    /// δ_k — pole overlaps \[rad\].
    pub overlap: [f64; N_PHASES],
    /// P_e = Σ U_k i_k \[W\].
    pub power_electrical: f64,
    /// P_cu = R Σ i_k² \[W\].
    pub power_copper: f64,
    /// W = Σ (ψ_k i_k − W′_k) \[J\].
    pub magnetic_energy: f64,
}

/// The built SRM, ready for the derivative.
#[derive(Debug, Clone, PartialEq)]
pub struct Srm {
    /// Magnetics.
    pub magnetics: Magnetics,
    /// R \[Ω\].
    pub resistance: f64,
    /// V_dc \[V\].
    pub dc_voltage: f64,
    /// l_g \[m\].
    pub air_gap: f64,
    /// θ_0 \[rad\].
    pub initial_angle: f64,
    /// k_u \[–\].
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

/// The electrical position θ_k ∈ [0, 60°) \[rad\] of each phase at rotor angle `theta` (θ_0 included).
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

    /// The motor part of the derivative: phase current rates `di`, and the outputs.
    /// `theta` and `omega` are the wheel angle and speed, `currents` the phase currents,
    /// `switches` the held converter states, `eps_y_dyn` the suspension's ε_y. It is
    /// [`Srm::electrics`] followed by [`Srm::forces`].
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
        let e = self.electrics(theta, omega, currents, switches, di);
        self.outputs(&e, omega, eps_y_dyn)
    }

    /// The motor outputs from the electrical evaluation `e` at wheel speed `omega` and the
    /// suspension's ε_y `eps_y_dyn` (the UEMF of [`Srm::forces`]).
    #[inline(always)]
    pub fn outputs(&self, e: &Electrics, omega: f64, eps_y_dyn: f64) -> MotorOutputs {
        let (eps_x, eps_y) = self.eccentricities(eps_y_dyn);
        let mut o = MotorOutputs { eps_x, eps_y, ..MotorOutputs::default() };
        if !e.energised {
            return o; // de-energised: no flux, torque or force
        }
        (o.f_uv, o.f_ul) = self.forces(&e.pull, eps_x, eps_y);
        o.torque = e.torque;
        o.power_electrical = e.power_electrical;
        o.power_copper = e.power_copper;
        o.magnetic_energy = e.magnetic_energy;
        o.phase_torque = e.phase_torque;
        o.phase_voltage = e.phase_voltage;
        o.phase_flux = e.phase_flux;
        o.power_mechanical = o.torque * omega;
        o
    }

    /// The electrical part: phase current rates `di` (Eq. 10–11) and the torque, powers and
    /// UEMF pull factors g_k at rotor angle `theta`, speed `omega`, with phase currents
    /// `currents` and converter states `switches`. It does not depend on the eccentricity.
    #[inline(always)]
    pub fn electrics(
        &self,
        theta: f64,
        omega: f64,
        currents: &[f64; N_PHASES],
        switches: &[PhaseSwitch; N_PHASES],
        di: &mut [f64; N_PHASES],
    ) -> Electrics {
        let mut o = Electrics::default();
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
            return o;
        }
        o.energised = true;
        let th = theta + self.initial_angle;
        // One sin/cos serves all four phases: phase k is (k−1)·90° electrical behind phase 1.
        let (s1, c1) = sin_cos(ROTOR_POLES * th);
        let c = [c1, s1, -c1, -s1];
        let s = [s1, -c1, -s1, c1];
        let angles = phase_angles(th);
        let p = self.magnetics.eval4(&angles, &c, &s, &i);
        // Branch-free passes over the four lanes (they vectorise).
        let mut uk = [0.0; N_PHASES];
        for k in 0..N_PHASES {
            uk[k] = u[k] * on[k];
            di[k] = on[k] * (uk[k] - self.resistance * i[k] - omega * p.dpsi_dtheta[k]) / p.dpsi_di[k];
            // Eq. (14)–(16) with |T_k| (E11).
            o.overlap[k] = self.overlap(angles[k]);
            o.pull[k] = self.uemf_scale * p.torque[k].abs() * o.overlap[k];
        }
        for k in 0..N_PHASES {
            o.torque += p.torque[k];
            o.power_electrical += uk[k] * i[k];
            o.power_copper += self.resistance * i[k] * i[k];
            o.magnetic_energy += p.psi[k] * i[k] - p.coenergy[k];
        }
        o.phase_torque = p.torque;
        o.phase_voltage = uk;
        o.phase_flux = p.psi;
        o.inductance = p.dpsi_di;
        o.dpsi_dtheta = p.dpsi_dtheta;
        o
    }

    /// The UEMF (F_uv, F_ul) \[N\] of Eq. (15)–(16) from the pull factors g_k = k_u |T_k| δ_k
    /// \[N·m\] and the eccentricities ε_x, ε_y \[m\], in the form
    /// 1/(l_g + e) − 1/(l_g − e) = −2e/(l_g² − e²). Each axis is evaluated only when it has an
    /// eccentricity (no static ε_x and no ε_x(D) is the default).
    #[inline(always)]
    pub fn forces(&self, g: &[f64; N_PHASES], eps_x: f64, eps_y: f64) -> (f64, f64) {
        let lg2 = self.air_gap * self.air_gap;
        // Floor the gap products so the force stays finite; the loop reports a closed gap.
        let floor = 1e-6 * lg2;
        let mut fy = [0.0; N_PHASES];
        let mut fx = [0.0; N_PHASES];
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
        let (mut f_uv, mut f_ul) = (0.0, 0.0);
        for k in 0..N_PHASES {
            f_uv += fy[k];
            f_ul += fx[k];
        }
        (f_uv, f_ul)
    }
}

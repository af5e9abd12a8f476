//! The switched reluctance in-wheel motor (paper §3): magnetics, phase electrical dynamics, the
//! asymmetric half-bridge converter, current chopping control and the unbalanced electromagnetic
//! force (UEMF) from air-gap eccentricity.
//!
//! # Machine and angles
//!
//! An exterior-rotor SRM, direct drive: the rotor turns with the wheel, angle θ. The default is
//! the paper's 8/6 four-phase machine; [`topology`] gives the phases, pole pairs and angles of
//! any N_s/N_r machine. Phase `k` (1..m) sits at the electrical position
//!
//! ```text
//! θ_k = (θ + θ_0 − (k − 1)·ε) mod α_r,      0 unaligned, α_r/2 aligned
//! ```
//!
//! (rotor pole pitch α_r = 360°/N_r, stroke ε = α_r/m; for the 8/6 machine 60° and 15°; θ_0 the
//! initial rotor angle).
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
//! Every per-phase array has [`MAX_PHASES`] lanes; those past the machine's phase count stay
//! zero. The hot evaluation is compiled for each phase count, so a machine's loops have its own
//! fixed length.
//!
//! Submodules: [`magnetics`] (ψ, co-energy, torque), [`converter`] (half bridge and current
//! chopping), [`uemf`] (eccentricity and the unbalanced electromagnetic force), [`topology`]
//! (phases and pole geometry from N_s and N_r), [`drive`] (the torque command into a chopper
//! command), `fast` (the multirate integrator's current update, shared by the time loop and
//! the constant-speed analyses).

pub mod converter;
pub mod drive;
pub(crate) mod fast;
pub mod magnetics;
pub mod topology;
pub mod uemf;

pub use converter::{Chopping, ChoppingParams, CurrentChopper, PhaseSwitch, in_window, normalised_window};
pub use drive::{AnglePoint, SrmDrive};
pub use magnetics::{FluxTable, FourierMagnetics, MAX_FLUX_TERMS, Magnetics, MagneticsSpec, PhasePoint, PhasePoints};
pub use topology::{MAX_PHASES, MAX_POLE_PAIRS, Topology};
pub use uemf::{Eccentricity, LongitudinalUemf, stability_ratio};

use super::MotorOutputs;

use serde::{Deserialize, Serialize};

use crate::error::Result;
use crate::math::{fmax, sin_cos};
use crate::params::{check, invalid};
use crate::units::deg_to_rad;

/// The machine: magnetics, electrical and geometric data.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SrmParams {
    /// N_s — stator poles; with N_r it gives the phases and pole pairs (docs/MODEL.md §11)
    /// (default: 8, the paper's).
    pub stator_poles: u32,
    /// N_r — rotor poles (default: 6, the paper's).
    pub rotor_poles: u32,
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
    /// β — the angles of the phases' diametral pole pairs on the stator \[deg\], phase-major
    /// (m·q values). Paper §3.2 for the 8/6 machine (0, 45, 90, 135); unset, the winding rule
    /// of [`topology`] gives them (default: unset, the rule's).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub phase_structure_deg: Option<Vec<f64>>,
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
            stator_poles: topology::PAPER_STATOR_POLES,
            rotor_poles: topology::PAPER_ROTOR_POLES,
            magnetics: MagneticsSpec::default(),
            resistance: 0.15,
            dc_voltage: 96.0,
            air_gap: 8e-4,
            stator_pole_arc_deg: 21.0,
            rotor_pole_arc_deg: 23.0,
            phase_structure_deg: None,
            initial_angle_deg: 0.0,
            uemf_scale: 0.643,
        }
    }
}

impl SrmParams {
    /// Validates; errors named under `prefix`.
    pub fn validate(&self, prefix: &str) -> Result<()> {
        let Self {
            stator_poles: _,
            rotor_poles: _,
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
        let topology = self.topology(prefix)?;
        magnetics.validate(&format!("{prefix}.magnetics"), topology.n_r)?;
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
        let (stator_pitch, rotor_pitch) = (360.0 / topology.stator_poles as f64, topology.pole_pitch_deg());
        if *stator_pole_arc_deg >= stator_pitch {
            return Err(invalid(
                &format!("{prefix}.stator_pole_arc_deg"),
                *stator_pole_arc_deg,
                format!("an arc below the stator pole pitch 360/N_s = {stator_pitch} deg (room for the slot)"),
            ));
        }
        if stator_pole_arc_deg + rotor_pole_arc_deg > rotor_pitch {
            return Err(invalid(
                &format!("{prefix}.rotor_pole_arc_deg"),
                *rotor_pole_arc_deg,
                format!(
                    "an arc with stator_pole_arc_deg + rotor_pole_arc_deg at most the rotor pole pitch 360/N_r = {rotor_pitch} deg (now {}), so the poles do not overlap at the unaligned position",
                    stator_pole_arc_deg + rotor_pole_arc_deg
                ),
            ));
        }
        if let Some(beta) = phase_structure_deg {
            let want = topology.phases * topology.pole_pairs;
            if beta.len() != want {
                return Err(invalid(
                    &format!("{prefix}.phase_structure_deg"),
                    format!("{beta:?}"),
                    format!(
                        "{want} angles in deg, one per pole pair, phase by phase ({} phases of {} pairs for a {}/{} machine), or leave it unset for the winding rule's {:?}",
                        topology.phases,
                        topology.pole_pairs,
                        topology.stator_poles,
                        topology.rotor_poles,
                        topology.phase_structure_deg()
                    ),
                ));
            }
            for (k, b) in beta.iter().enumerate() {
                check(&format!("{prefix}.phase_structure_deg[{k}]"), *b)?;
            }
        }
        Ok(())
    }

    /// The machine's topology from N_s and N_r; errors named under `prefix`.
    pub fn topology(&self, prefix: &str) -> Result<Topology> {
        Topology::new(self.stator_poles, self.rotor_poles, prefix)
    }

    /// The pole-pair angles β \[deg\]: the given ones, or the winding rule's.
    pub fn phase_structure(&self, topology: &Topology) -> Vec<f64> {
        self.phase_structure_deg.clone().unwrap_or_else(|| topology.phase_structure_deg())
    }
}

/// The electrical part of one motor evaluation ([`Srm::electrics`]): everything that does not
/// depend on the eccentricity.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Electrics {
    /// Whether any phase conducts (all else is zero otherwise).
    pub energised: bool,
    /// T_m — motor torque \[N·m\].
    pub torque: f64,
    /// g_k = (k_u/q) |T_k| δ_k — the UEMF pull factor of each of a phase's q pole pairs \[N·m\].
    pub pull: [f64; MAX_PHASES],
    /// T_k — phase torques \[N·m\].
    pub phase_torque: [f64; MAX_PHASES],
    /// U_k — phase voltages \[V\].
    pub phase_voltage: [f64; MAX_PHASES],
    /// ψ_k — phase flux linkages \[Wb\].
    pub phase_flux: [f64; MAX_PHASES],
    /// ∂ψ_k/∂i — incremental inductances \[H\].
    pub inductance: [f64; MAX_PHASES],
    /// ∂ψ_k/∂θ \[Wb/rad\], also ∂T_k/∂i (the co-energy's mixed derivative).
    pub dpsi_dtheta: [f64; MAX_PHASES],
    /// δ_k — pole overlaps \[rad\].
    pub overlap: [f64; MAX_PHASES],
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
    /// Eccentricity settings.
    pub eccentricity: Eccentricity,
    /// Longitudinal UEMF path.
    pub longitudinal: LongitudinalUemf,
    /// Phases, pole pairs and angles.
    pub topology: Topology,
    /// k_u/q — the UEMF pull factor of each of a phase's q pole pairs per unit of |T_k| δ_k
    /// ([`Srm::pull_factor`]).
    pub pull_scale: f64,
    half_arc_sum: f64,
    min_arc: f64,
    // cos β, sin β of pair j of phase k at [j][k] (the phases contiguous: the force loops
    // vectorise over them).
    cos_beta: [[f64; MAX_PHASES]; MAX_POLE_PAIRS],
    sin_beta: [[f64; MAX_PHASES]; MAX_POLE_PAIRS],
}

impl Srm {
    /// Builds from validated parameters.
    ///
    /// # Panics
    /// If the parameters were not validated (an invalid topology).
    pub fn new(p: &SrmParams, eccentricity: Eccentricity, longitudinal: LongitudinalUemf) -> Self {
        let topology = p.topology("motor.srm").expect("validated SRM parameters");
        let beta = p.phase_structure(&topology);
        let q = topology.pole_pairs;
        let mut cos_beta = [[0.0; MAX_PHASES]; MAX_POLE_PAIRS];
        let mut sin_beta = [[0.0; MAX_PHASES]; MAX_POLE_PAIRS];
        for k in 0..topology.phases {
            for j in 0..q {
                let b = deg_to_rad(beta[k * q + j]);
                cos_beta[j][k] = b.cos();
                sin_beta[j][k] = b.sin();
            }
        }
        let (bs, br) = (deg_to_rad(p.stator_pole_arc_deg), deg_to_rad(p.rotor_pole_arc_deg));
        Self {
            magnetics: Magnetics::new(&p.magnetics, topology.n_r),
            resistance: p.resistance,
            dc_voltage: p.dc_voltage,
            air_gap: p.air_gap,
            initial_angle: deg_to_rad(p.initial_angle_deg),
            eccentricity,
            longitudinal,
            topology,
            pull_scale: p.uemf_scale / q as f64,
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
        currents: &[f64; MAX_PHASES],
        switches: &[PhaseSwitch; MAX_PHASES],
        eps_y_dyn: f64,
        di: &mut [f64; MAX_PHASES],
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
        currents: &[f64; MAX_PHASES],
        switches: &[PhaseSwitch; MAX_PHASES],
        di: &mut [f64; MAX_PHASES],
    ) -> Electrics {
        match self.topology.phases {
            3 => self.electrics_m::<3, true>(theta, omega, currents, switches, di),
            4 => self.electrics_m::<4, true>(theta, omega, currents, switches, di),
            5 => self.electrics_m::<5, true>(theta, omega, currents, switches, di),
            _ => self.electrics_m::<MAX_PHASES, true>(theta, omega, currents, switches, di),
        }
    }

    /// [`Srm::electrics`] for a machine of `M` phases (`M` its phase count). With `FULL` false
    /// only what the multirate integrator's current update reads is formed (the energising flag,
    /// the torques, pull factors, overlaps, fluxes and the two flux derivatives): `di`, the phase
    /// voltages, the powers and the magnetic energy stay zero. Every value it does form is the
    /// full evaluation's, by the same operations in the same order.
    #[inline(always)]
    pub(crate) fn electrics_m<const M: usize, const FULL: bool>(
        &self,
        theta: f64,
        omega: f64,
        currents: &[f64; MAX_PHASES],
        switches: &[PhaseSwitch; MAX_PHASES],
        di: &mut [f64; MAX_PHASES],
    ) -> Electrics {
        self.electrics_at::<M, FULL>(theta, None, omega, currents, switches, di)
    }

    /// [`Srm::electrics_m`] with the phases' electrical positions already known: `angles` is
    /// [`Topology::phase_angles_m`] at `theta` plus the initial angle, or None to form them here
    /// (once the motor is known to be energised).
    #[inline(always)]
    pub(crate) fn electrics_at<const M: usize, const FULL: bool>(
        &self,
        theta: f64,
        angles: Option<&[f64; MAX_PHASES]>,
        omega: f64,
        currents: &[f64; MAX_PHASES],
        switches: &[PhaseSwitch; MAX_PHASES],
        di: &mut [f64; MAX_PHASES],
    ) -> Electrics {
        let mut o = Electrics::default();
        self.electrics_into::<M, FULL>(theta, angles, omega, currents, switches, di, &mut o);
        o
    }

    /// [`Srm::electrics_at`] written into `o` (every field): the multirate loop evaluates its
    /// node in place, where a returned `Electrics` (376 bytes) would be copied at every
    /// sub-step.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn electrics_into<const M: usize, const FULL: bool>(
        &self,
        theta: f64,
        angles: Option<&[f64; MAX_PHASES]>,
        omega: f64,
        currents: &[f64; MAX_PHASES],
        switches: &[PhaseSwitch; MAX_PHASES],
        di: &mut [f64; MAX_PHASES],
        o: &mut Electrics,
    ) {
        *o = Electrics::default();
        *di = [0.0; MAX_PHASES];
        // A phase conducts if it carries current or is switched on; an open phase (no current,
        // switches off or freewheeling) stays at zero: the diodes block a reverse current.
        let mut i = [0.0; M];
        let mut u = [0.0; M];
        let mut on = [0.0; M];
        for k in 0..M {
            i[k] = fmax(currents[k], 0.0);
            u[k] = match switches[k] {
                PhaseSwitch::On => self.dc_voltage,
                PhaseSwitch::Freewheel => 0.0,
                PhaseSwitch::Off => -self.dc_voltage,
            };
            on[k] = if i[k] > 0.0 || switches[k] == PhaseSwitch::On { 1.0 } else { 0.0 };
        }
        if on == [0.0; M] {
            return;
        }
        o.energised = true;
        let th = theta + self.initial_angle;
        // One sin/cos serves all phases: phase k is k·360°/m electrical behind phase 1.
        let (s1, c1) = sin_cos(self.topology.n_r * th);
        let (c, s) = self.topology.lanes::<M>(c1, s1);
        let all = match angles {
            Some(a) => *a,
            None => self.topology.phase_angles_m::<M>(th),
        };
        let mut angles = [0.0; M];
        angles.copy_from_slice(&all[..M]);
        let p = self.magnetics.eval_phases::<M>(&angles, &c, &s, &i);
        // Branch-free passes over the lanes (they vectorise).
        let mut uk = [0.0; M];
        for k in 0..M {
            if FULL {
                uk[k] = u[k] * on[k];
                di[k] = on[k] * (uk[k] - self.resistance * i[k] - omega * p.dpsi_dtheta[k]) / p.dpsi_di[k];
            }
            // Eq. (14)–(16) with |T_k| (E11), per pole pair.
            o.overlap[k] = self.overlap(angles[k]);
            o.pull[k] = self.pull_factor(p.torque[k], o.overlap[k]);
        }
        for k in 0..M {
            o.torque += p.torque[k];
            if FULL {
                o.power_electrical += uk[k] * i[k];
                o.power_copper += self.resistance * i[k] * i[k];
                o.magnetic_energy += p.psi[k] * i[k] - p.coenergy[k];
            }
        }
        o.phase_torque[..M].copy_from_slice(&p.torque);
        if FULL {
            o.phase_voltage[..M].copy_from_slice(&uk);
        }
        o.phase_flux[..M].copy_from_slice(&p.psi);
        o.inductance[..M].copy_from_slice(&p.dpsi_di);
        o.dpsi_dtheta[..M].copy_from_slice(&p.dpsi_dtheta);
    }

    /// The UEMF (F_uv, F_ul) \[N\] of Eq. (15)–(16) from the pull factors g_k = (k_u/q) |T_k| δ_k
    /// \[N·m\] of each pole pair of phase k and the eccentricities ε_x, ε_y \[m\], in the form
    /// 1/(l_g + e) − 1/(l_g − e) = −2e/(l_g² − e²), summed over the phases and their pairs. Each
    /// axis is evaluated only when it has an eccentricity (no static ε_x and no ε_x(D) is the
    /// default).
    #[inline(always)]
    pub fn forces(&self, g: &[f64; MAX_PHASES], eps_x: f64, eps_y: f64) -> (f64, f64) {
        match (self.topology.phases, self.topology.pole_pairs) {
            (3, 1) => self.forces_m::<3, 1>(g, eps_x, eps_y),
            (4, 1) => self.forces_m::<4, 1>(g, eps_x, eps_y),
            (5, 1) => self.forces_m::<5, 1>(g, eps_x, eps_y),
            (6, 1) => self.forces_m::<6, 1>(g, eps_x, eps_y),
            _ => self.forces_m::<MAX_PHASES, MAX_POLE_PAIRS>(g, eps_x, eps_y),
        }
    }

    /// [`Srm::forces`] over `M` phases of `Q` pairs (lanes past the machine's are zero: their
    /// pull is zero and so is their β's cosine and sine).
    #[inline(always)]
    fn forces_m<const M: usize, const Q: usize>(&self, g: &[f64; MAX_PHASES], eps_x: f64, eps_y: f64) -> (f64, f64) {
        let lg2 = self.air_gap * self.air_gap;
        // Floor the gap products so the force stays finite; the loop reports a closed gap.
        let floor = 1e-6 * lg2;
        let mut fy = [0.0; M];
        let mut fx = [0.0; M];
        if eps_y != 0.0 {
            for cos_beta in &self.cos_beta[..Q] {
                for k in 0..M {
                    let ey = eps_y * cos_beta[k];
                    fy[k] += -2.0 * g[k] * ey * cos_beta[k] / fmax(lg2 - ey * ey, floor);
                }
            }
        }
        if eps_x != 0.0 {
            for sin_beta in &self.sin_beta[..Q] {
                for k in 0..M {
                    let ex = eps_x * sin_beta[k];
                    fx[k] += 2.0 * g[k] * ex * sin_beta[k] / fmax(lg2 - ex * ex, floor);
                }
            }
        }
        let (mut f_uv, mut f_ul) = (0.0, 0.0);
        for k in 0..M {
            f_uv += fy[k];
            f_ul += fx[k];
        }
        (f_uv, f_ul)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The multirate integrator's lean evaluation forms what it reads bit for bit as the full
    /// one does, over angles, currents (inside and beyond the fitted range) and switch states,
    /// and leaves what it does not read at zero.
    #[test]
    fn lean_electrics_match_the_full_evaluation_bit_for_bit() {
        let srm = Srm::new(&SrmParams::default(), Eccentricity::default(), LongitudinalUemf::Paper);
        assert_eq!(srm.topology.phases, 4);
        let switches = [PhaseSwitch::On, PhaseSwitch::Off, PhaseSwitch::Freewheel];
        let mut compared = 0;
        for a in 0..37 {
            let theta = a as f64 * 0.0173;
            for c in 0..9 {
                let base = c as f64 * 4.3; // up to 34.4 A: past the 30 A fit
                let currents = [base, 0.0, 0.5 * base, 1.3 * base + 0.1, 0.0, 0.0];
                for s in 0..3 {
                    let sw =
                        [switches[s], switches[(s + 1) % 3], PhaseSwitch::Off, switches[(s + 2) % 3], PhaseSwitch::Off, PhaseSwitch::Off];
                    let omega = 20.0 + a as f64;
                    let mut di_full = [0.0; MAX_PHASES];
                    let full = srm.electrics_m::<4, true>(theta, omega, &currents, &sw, &mut di_full);
                    let mut di_lean = [1.0; MAX_PHASES];
                    let lean = srm.electrics_m::<4, false>(theta, omega, &currents, &sw, &mut di_lean);
                    assert_eq!(lean.energised, full.energised);
                    let bits = |x: &[f64]| x.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
                    assert_eq!(lean.torque.to_bits(), full.torque.to_bits(), "θ {theta}, i {currents:?}");
                    for (name, l, f) in [
                        ("pull", &lean.pull, &full.pull),
                        ("phase_torque", &lean.phase_torque, &full.phase_torque),
                        ("phase_flux", &lean.phase_flux, &full.phase_flux),
                        ("inductance", &lean.inductance, &full.inductance),
                        ("dpsi_dtheta", &lean.dpsi_dtheta, &full.dpsi_dtheta),
                        ("overlap", &lean.overlap, &full.overlap),
                    ] {
                        assert_eq!(bits(l), bits(f), "{name} at θ {theta}, i {currents:?}, {sw:?}");
                    }
                    assert_eq!((lean.power_electrical, lean.power_copper, lean.magnetic_energy), (0.0, 0.0, 0.0));
                    assert_eq!((lean.phase_voltage, di_lean), ([0.0; MAX_PHASES], [0.0; MAX_PHASES]));
                    if full.energised {
                        compared += 1;
                        assert!(full.power_copper > 0.0 || currents == [0.0; MAX_PHASES]);
                    }
                }
            }
        }
        assert!(compared > 900, "{compared} energised points");
    }
}

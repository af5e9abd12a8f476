//! The SRM's current update of the multirate integrator (docs/MODEL.md §8, "one motor evaluation
//! per sub-step"), written once: the time loop's fast group and the constant-speed analyses
//! ([`crate::analysis`]) both advance the phase currents by it.
//!
//! One step of length `dt` at rotor angle θ:
//!
//! 1. the phases' electrical positions at θ ([`super::Topology::phase_angles_m`]);
//! 2. the lean motor evaluation at the predicted currents ([`evaluate_node`]);
//! 3. but at a run's or a macro step's first node, its correction onto the flux targets by one
//!    Newton step per phase ([`CurrentUpdate::node`]);
//! 4. the chopper's decision on the corrected currents, and the evaluation again where it
//!    switched a phase on from rest ([`CurrentUpdate::switched`]);
//! 5. the next flux targets by the midpoint rule and the Euler prediction of the currents
//!    ([`CurrentUpdate::advance`]).
//!
//! Step 4 is the caller's (its chopper samples on its own period); the others are here.

use super::{Electrics, MAX_PHASES, PhaseSwitch, Srm};

/// The machine's lean evaluation at a node, into `out`: the rotor angle `theta`, the phases'
/// electrical positions `angles` at that angle, the wheel speed `omega`, the phase currents
/// `currents` and the converter states `switches` ([`Srm::electrics_at`]). Written in place: an
/// `Electrics` is 376 bytes, and a copy of it at every sub-step costs the multirate window
/// several per cent. A function of its own in each build (the AVX2 one if `WIDE`, which the loop
/// it runs in was chosen by, else the baseline), not inlined into the loop: the hottest piece of
/// the sub-step is then compiled apart from the loop around it, the same whatever that loop
/// holds (docs/PERFORMANCE.md). The same operations either way.
#[inline(always)]
#[allow(unsafe_code)]
pub(crate) fn evaluate_node<const M: usize, const WIDE: bool>(
    m: &Srm,
    theta: f64,
    angles: &[f64; MAX_PHASES],
    omega: f64,
    currents: &[f64; MAX_PHASES],
    switches: &[PhaseSwitch; MAX_PHASES],
    out: &mut Electrics,
) {
    let node = (m, theta, angles, omega, currents, switches);
    #[cfg(target_arch = "x86_64")]
    if WIDE {
        // SAFETY: `WIDE` is true only in the AVX2 builds of the loops, which run only when the
        // processor has AVX2 and FMA (detected at run time), the features `evaluate_node_wide`
        // is compiled for.
        return unsafe { evaluate_node_wide::<M>(node, out) };
    }
    evaluate_node_baseline::<M>(node, out)
}

/// What [`evaluate_node`] evaluates: the motor, the angle, the phases' positions, the speed, the
/// currents and the converter states.
type Node<'a> = (&'a Srm, f64, &'a [f64; MAX_PHASES], f64, &'a [f64; MAX_PHASES], &'a [PhaseSwitch; MAX_PHASES]);

/// [`evaluate_node`] compiled with AVX2 and FMA.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
#[inline(never)]
fn evaluate_node_wide<const M: usize>(node: Node<'_>, out: &mut Electrics) {
    evaluate_lean::<M>(node, out)
}

/// [`evaluate_node`] in the baseline build.
#[inline(never)]
fn evaluate_node_baseline<const M: usize>(node: Node<'_>, out: &mut Electrics) {
    evaluate_lean::<M>(node, out)
}

#[inline(always)]
fn evaluate_lean<const M: usize>((m, theta, angles, omega, currents, switches): Node<'_>, out: &mut Electrics) {
    m.electrics_into::<M, false>(theta, Some(angles), omega, currents, switches, &mut [0.0; MAX_PHASES], out)
}

/// The state of the current update between its steps: the flux-linkage target of each of the
/// machine's `M` phases.
#[derive(Debug, Clone, Copy)]
pub(crate) struct CurrentUpdate<const M: usize> {
    psi_target: [f64; M],
}

impl<const M: usize> Default for CurrentUpdate<M> {
    fn default() -> Self {
        Self { psi_target: [0.0; M] }
    }
}

impl<const M: usize> CurrentUpdate<M> {
    /// Step 3 (module docs): corrects the node `e`, evaluated at the predicted `currents` (step
    /// 2, [`evaluate_node`]), onto the flux targets; rewrites `currents`. In place: an
    /// `Electrics` is 376 bytes, and a copy of it at every sub-step costs the multirate window
    /// several per cent (so the evaluation is written into its caller's place and corrected
    /// there).
    #[inline(always)]
    pub(crate) fn correct(&self, srm: &Srm, e: &mut Electrics, currents: &mut [f64; MAX_PHASES]) {
        correct_onto_flux::<M>(srm, e, currents, &self.psi_target);
    }

    /// Step 4's second half (module docs): a phase switched on from rest was not evaluated (a
    /// de-energised motor returns nothing), so the node is evaluated again with the new
    /// `switches`.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn switched<const WIDE: bool>(
        &self,
        srm: &Srm,
        e: &mut Electrics,
        theta: f64,
        angles: &[f64; MAX_PHASES],
        omega: f64,
        currents: &[f64; MAX_PHASES],
        switches: &[PhaseSwitch; MAX_PHASES],
    ) {
        if !e.energised && switches.contains(&PhaseSwitch::On) {
            evaluate_node::<M, WIDE>(srm, theta, angles, omega, currents, switches, e);
        }
    }

    /// Step 5 (module docs): the currents over one step `dt` from the corrected node `e` at
    /// speed `omega`. Per conducting phase, the next flux target `ψ* = ψ + dt (U − R i_mid)` by
    /// the midpoint rule, with `i_mid = i + ½ dt di/dt`, and the Euler prediction `i + dt di/dt`
    /// into `currents`, where the next node is evaluated; an open phase goes to zero. Returns
    /// `Σ U i_mid` and `Σ R i_mid²` (the electrical and copper powers over the step).
    #[inline(always)]
    pub(crate) fn advance(
        &mut self,
        srm: &Srm,
        e: &Electrics,
        currents: &mut [f64; MAX_PHASES],
        omega: f64,
        switches: &[PhaseSwitch; MAX_PHASES],
        dt: f64,
    ) -> (f64, f64) {
        let (v_dc, resistance) = (srm.dc_voltage, srm.resistance);
        let mut energy_e = 0.0;
        let mut energy_cu = 0.0;
        for p in 0..M {
            let i0 = currents[p];
            let on = i0 > 0.0 || switches[p] == PhaseSwitch::On;
            if !on || e.inductance[p] <= 0.0 {
                self.psi_target[p] = 0.0;
                currents[p] = 0.0;
                continue;
            }
            let volts = match switches[p] {
                PhaseSwitch::On => v_dc,
                PhaseSwitch::Freewheel => 0.0,
                PhaseSwitch::Off => -v_dc,
            };
            let di = (volts - resistance * i0 - omega * e.dpsi_dtheta[p]) / e.inductance[p];
            let i_mid = (i0 + 0.5 * dt * di).max(0.0);
            self.psi_target[p] = e.phase_flux[p] + dt * (volts - resistance * i_mid);
            energy_e += volts * i_mid;
            energy_cu += resistance * i_mid * i_mid;
            currents[p] = (i0 + dt * di).max(0.0);
        }
        (energy_e, energy_cu)
    }
}

/// Corrects the electrics `e`, evaluated at the predicted `currents`, onto the flux-linkage
/// targets `psi_target` by one Newton step per phase, `δi = −(ψ(θ, i_p) − ψ*)/(∂ψ/∂i)`: writes
/// the corrected currents (the diodes keep them ≥ 0) and moves the phase torques by
/// `∂T/∂i · δi = ∂ψ/∂θ · δi` (the co-energy's mixed derivative), the fluxes by `∂ψ/∂i · δi` and
/// the UEMF pull factors ([`Srm::pull_factor`]) with the torques, over the machine's `M`
/// phases. A phase that was not evaluated (zero inductance: the motor de-energised) stays at
/// zero current.
#[inline(always)]
fn correct_onto_flux<const M: usize>(srm: &Srm, e: &mut Electrics, currents: &mut [f64; MAX_PHASES], psi_target: &[f64; M]) {
    if !e.energised {
        *currents = [0.0; MAX_PHASES];
        return;
    }
    let mut torque = 0.0;
    for p in 0..M {
        let l = e.inductance[p];
        let i_p = currents[p];
        let i_new = if l > 0.0 { (i_p - (e.phase_flux[p] - psi_target[p]) / l).max(0.0) } else { 0.0 };
        let d = i_new - i_p;
        e.phase_torque[p] += e.dpsi_dtheta[p] * d;
        e.phase_flux[p] += l * d;
        e.pull[p] = srm.pull_factor(e.phase_torque[p], e.overlap[p]);
        torque += e.phase_torque[p];
        currents[p] = i_new;
    }
    e.torque = torque;
}

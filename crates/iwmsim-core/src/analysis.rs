//! Constant-speed analyses of the motor and the air gap: the braking-torque characteristics of
//! paper Fig. 5 and the Floquet stability of the stator–rotor gap. Both run on one engine,
//! [`run_constant_speed`]: the motor alone at a fixed wheel speed under current chopping.
//!
//! # Floquet stability of the stator–rotor gap
//!
//! At constant speed under current chopping the phase currents settle into a pattern that repeats
//! every rotor pole pitch (α_r = 360°/N_r of rotor angle, 60° for the 8/6 machine, period
//! `T = α_r/ω`), and with them the linearised UEMF stiffness
//! `k_e(t) = (2/l_g²) Σ_k Σ_j (k_u/q) |T_k| δ_k cos² β_kj` (docs/MODEL.md §11), which pulls the
//! stator and rotor apart: `F_uv ≈ −k_e(t) ε_y`. The vertical structure with this periodic
//! negative stiffness is a linear periodic system `ẏ = A(t) y`. Its monodromy matrix `Φ(T)` (the
//! state after one period from each unit initial state) has eigenvalues, the Floquet multipliers;
//! the largest modulus ρ decides: ρ < 1 every small stator–rotor offset dies out, ρ > 1 it grows
//! (parametric resonance) until the gap closes. A static check of the peak stiffness cannot see
//! this; a Floquet analysis can, without a braking run.
//!
//! Method: the motor alone runs at ω under the scenario's chopping for a few periods to settle
//! (at the scenario step, by the scenario's integrator: RK4 on the currents for the reference, the
//! multirate integrator's current update otherwise; docs/MODEL.md §8), then `k_e(t)` is sampled
//! over one period from each step's own motor evaluation (its phase torques); the vertical
//! derivative of the scenario's structure (road flat, tire in contact) is integrated over the
//! period with
//! `F_sr = −k_e(t) ε_y` by RK4 on a step of twice the motor's (so every stage lands on a sample),
//! from each unit vector; ρ is the spectral radius of Φ by Gelfand's formula
//! `ρ = lim ‖Φⁿ‖^{1/n}`, with n = 2³⁰ periods by repeated squaring (its error in ln ρ falls like
//! 1/n; tested against the eigenvalues of Φ). The growth rate is `ln ρ / T`
//! \[1/s\]: positive is unstable.

use crate::Integrator;
use crate::integrate::{Rates, rk4_step, rk4_step_rates};
use crate::motor::srm::fast::{CurrentUpdate, evaluate_node};
use crate::motor::srm::{ChoppingParams, CurrentChopper, Electrics, MAX_PHASES, PhaseSwitch, Srm};
use crate::motor::{MachineControl, MotorOutputs};
use crate::sim::Simulation;
use crate::suspension::{RoadInput, VERTICAL_LEN};
use crate::tire::TireLoad;

/// The Floquet analysis at one speed.
#[derive(Debug, Clone, PartialEq)]
pub struct Floquet {
    /// Vehicle speed \[m/s\].
    pub speed: f64,
    /// T — period of the UEMF stiffness pattern, one rotor pole pitch \[s\].
    pub period: f64,
    /// ρ — largest Floquet multiplier modulus \[–\]; above 1 is unstable.
    pub multiplier: f64,
    /// ln ρ / T — growth rate of the least stable mode \[1/s\]; positive is unstable.
    pub growth_rate: f64,
    /// Mean of k_e(t) over the period against the bearing stiffness \[–\].
    pub mean_stiffness_ratio: f64,
    /// Peak of k_e(t) over the period against the bearing stiffness \[–\].
    pub peak_stiffness_ratio: f64,
    /// Φ(T) — the monodromy matrix over the structure's used vertical slots (row-major; the
    /// slots in state order, the traditional structure's two unused slots left out).
    pub monodromy: Vec<Vec<f64>>,
}

/// The chopping a Floquet analysis linearises about.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FloquetChopping {
    /// The scenario's braking chopping (`motor.control`: θ_on, θ_off, i_ref).
    #[default]
    Braking,
    /// The drive's chopping at a steady cruise at the speed: the window and current its drive map
    /// gives for the road load there (a motoring window on the flat, the regenerative one
    /// downhill). Needs a driven window (a cruise with `motor.mode = "drive"`).
    Drive,
}

impl Simulation {
    /// Floquet analysis of the stator–rotor gap at constant speed `speed` \[m/s\] (module docs),
    /// with the scenario's motor, braking chopping, structure and step. `None` without a motor.
    pub fn floquet(&self, speed: f64) -> Option<Floquet> {
        self.floquet_with(speed, FloquetChopping::Braking)
    }

    /// [`Simulation::floquet`] about the chopping `mode`; `None` without an SRM, or for
    /// [`FloquetChopping::Drive`] without a driven window.
    pub fn floquet_with(&self, speed: f64, mode: FloquetChopping) -> Option<Floquet> {
        self.floquet_of(0, speed, mode)
    }

    /// [`Simulation::floquet_with`] of corner `c`'s machine and structure (a vehicle's
    /// corners each have their own); `None` also for a corner the plant does not have, and for
    /// [`FloquetChopping::Drive`] on a vehicle (its drive's feedforward is the whole vehicle's).
    pub fn floquet_of(&self, c: usize, speed: f64, mode: FloquetChopping) -> Option<Floquet> {
        if mode == FloquetChopping::Drive && self.corners().len() > 1 {
            return None;
        }
        let corner = self.corners().get(c)?;
        let srm = corner.machine()?.srm()?;
        let Some(MachineControl::Srm(control)) = self.machine_control(c) else { return None };
        let mut chopper = control.chopper.clone();
        if mode == FloquetChopping::Drive {
            let torque = corner.suspension().car().r_e * self.road_load(speed);
            control.drive.as_ref()?.command(&mut chopper.controller, torque, speed);
        }
        let chopper = &chopper;
        let dt = self.plan().dt;
        let suspension = corner.suspension();
        let r_e = suspension.car().r_e;
        let omega = speed / r_e;
        let period = srm.topology.pole_pitch / omega;
        let k_bearing = suspension.bearing_stiffness();

        // 1. The chopping steady state, then k_e(t) at every motor step over one period.
        // An even number of motor steps per period, each within rounding of the scenario's step.
        let n = 2 * ((period / dt / 2.0).round().max(1.0) as usize);
        let h = period / n as f64;
        let integrator = if self.plan().multirate { Integrator::Multirate } else { Integrator::Reference };
        let samples = stiffness_over_period(srm, chopper.controller, omega, h, n, chopper.every, integrator);
        let mean = samples.iter().sum::<f64>() / samples.len() as f64;
        let peak = samples.iter().copied().fold(0.0, f64::max);

        // 2. Monodromy of the linear periodic vertical system over the used slots.
        // The structure's own slots (the first 2 × bodies); unused slots stay zero.
        let m = suspension.state_vars().len();
        let f_z0 = corner.static_load();
        let f = |y: &[f64; VERTICAL_LEN], k: f64, dy: &mut [f64; VERTICAL_LEN]| {
            let f_sr = -k * suspension.stator_rotor_offset(y);
            suspension.derivative(y, RoadInput::default(), f_sr, TireLoad::Static, f_z0, dy);
        };
        // The columns advance side by side, one RK4 step of each per step: each column's
        // operations are those it would see alone, and the independent columns overlap.
        let mut columns: Vec<[f64; VERTICAL_LEN]> = (0..m)
            .map(|col| {
                let mut y = [0.0; VERTICAL_LEN];
                y[col] = 1.0;
                y
            })
            .collect();
        // RK4 with step 2h: the stages at t, t + h, t + 2h are sample instants.
        for s in 0..n / 2 {
            let (k0, k1, k2) = (samples[2 * s], samples[2 * s + 1], samples[(2 * s + 2) % n]);
            for y in columns.iter_mut() {
                let mut d1 = [0.0; VERTICAL_LEN];
                f(y, k0, &mut d1);
                let mut stage = 0;
                rk4_step(y, 2.0 * h, &d1, |yy, dd| {
                    stage += 1;
                    f(yy, if stage < 3 { k1 } else { k2 }, dd);
                });
            }
        }
        let mut phi = vec![vec![0.0; m]; m];
        for (col, y) in columns.iter().enumerate() {
            for (row, yi) in y.iter().take(m).enumerate() {
                phi[row][col] = *yi;
            }
        }

        // 3. Spectral radius by repeated squaring with rescaling (Gelfand's formula).
        let squarings = 30;
        let monodromy = phi.clone();
        let mut a = phi;
        let mut log_scale = 0.0;
        for _ in 0..squarings {
            let mut b = vec![vec![0.0; m]; m];
            for (bi, ai) in b.iter_mut().zip(&a) {
                for (aik, ak) in ai.iter().zip(&a) {
                    for (bij, akj) in bi.iter_mut().zip(ak) {
                        *bij += aik * akj;
                    }
                }
            }
            let norm = b.iter().flatten().fold(0.0f64, |x, v| x.max(v.abs()));
            if norm == 0.0 || !norm.is_finite() {
                break;
            }
            for v in b.iter_mut().flatten() {
                *v /= norm;
            }
            log_scale = 2.0 * log_scale + norm.ln();
            a = b;
        }
        let ln_rho = log_scale / f64::from(1u32 << squarings);
        Some(Floquet {
            speed,
            period,
            multiplier: ln_rho.exp(),
            growth_rate: ln_rho / period,
            mean_stiffness_ratio: mean / k_bearing,
            peak_stiffness_ratio: peak / k_bearing,
            monodromy,
        })
    }
}

/// k_e(t) at `n` instants spaced `h` over one period, after the chopping has settled for
/// three periods; the chopper samples every `every` steps.
fn stiffness_over_period(srm: &Srm, chopper: CurrentChopper, omega: f64, h: f64, n: usize, every: u64, integrator: Integrator) -> Vec<f64> {
    let warm = 3 * n as u64;
    let mut samples = Vec::with_capacity(n);
    // The stiffness from the step's own motor evaluation: its phase torques.
    run_constant_speed(srm, chopper, omega, h, warm + n as u64, every, integrator, |step, theta, _, o| {
        if step >= warm {
            samples.push(srm.uemf_stiffness_of(theta, &o.phase_torque));
        }
    });
    samples
}

/// Mean and standard deviation of the motor torque at a constant speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TorqueStats {
    /// T_b-mean \[N·m\].
    pub mean: f64,
    /// T_b-std \[N·m\].
    pub std: f64,
    /// Largest phase current \[A\].
    pub peak_current: f64,
}

/// Runs the motor alone at constant wheel speed `omega` \[rad/s\] under `chopper` (sampling every
/// `every` steps) for `steps` steps of `h` \[s\] by `integrator` (RK4 on the currents for
/// [`Integrator::Reference`], one motor evaluation per step for [`Integrator::Multirate`]), from
/// zero current at rotor angle 0 (θ_0 included). `visit(step, theta, currents, outputs)` sees the state and the motor outputs at the
/// start of every step. The shared engine of the Fig. 5 map and the Floquet analysis.
#[allow(clippy::too_many_arguments)] // the run's settings, each a plain number or choice
pub fn run_constant_speed(
    srm: &Srm,
    chopper: CurrentChopper,
    omega: f64,
    h: f64,
    steps: u64,
    every: u64,
    integrator: Integrator,
    visit: impl FnMut(u64, f64, &[f64; MAX_PHASES], &MotorOutputs),
) {
    ConstantSpeed { srm, chopper, omega, h, steps, every, integrator }.run(visit)
}

/// One run of [`run_constant_speed`]: its settings, so that its two builds take them whole.
struct ConstantSpeed<'a> {
    srm: &'a Srm,
    chopper: CurrentChopper,
    omega: f64,
    h: f64,
    steps: u64,
    every: u64,
    integrator: Integrator,
}

impl ConstantSpeed<'_> {
    #[allow(unsafe_code)]
    fn run(self, visit: impl FnMut(u64, f64, &[f64; MAX_PHASES], &MotorOutputs)) {
        #[cfg(target_arch = "x86_64")]
        if crate::simd::wide() {
            // SAFETY: `wide()` holds only when the processor has AVX2 and FMA (detected at run
            // time), the features `run_wide` is compiled for.
            return unsafe { self.run_wide(visit) };
        }
        self.run_baseline(visit)
    }

    /// [`ConstantSpeed::run`] compiled with AVX2 and FMA (module docs of [`crate::simd`]).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn run_wide(self, visit: impl FnMut(u64, f64, &[f64; MAX_PHASES], &MotorOutputs)) {
        self.run_in::<true>(visit)
    }

    /// [`ConstantSpeed::run`] in the baseline build.
    #[inline(always)]
    fn run_baseline(self, visit: impl FnMut(u64, f64, &[f64; MAX_PHASES], &MotorOutputs)) {
        self.run_in::<false>(visit)
    }

    /// The body of [`ConstantSpeed::run`], inlined into each of its builds (`WIDE` names the
    /// AVX2 one): the phase count is chosen once per run, not at every evaluation.
    #[inline(always)]
    fn run_in<const WIDE: bool>(self, visit: impl FnMut(u64, f64, &[f64; MAX_PHASES], &MotorOutputs)) {
        match (self.integrator, self.srm.topology.phases) {
            (Integrator::Reference, 3) => self.run_m::<3>(visit),
            (Integrator::Reference, 4) => self.run_m::<4>(visit),
            (Integrator::Reference, 5) => self.run_m::<5>(visit),
            (Integrator::Reference, _) => self.run_m::<MAX_PHASES>(visit),
            (Integrator::Multirate, 3) => self.run_fast_m::<3, WIDE>(visit),
            (Integrator::Multirate, 4) => self.run_fast_m::<4, WIDE>(visit),
            (Integrator::Multirate, 5) => self.run_fast_m::<5, WIDE>(visit),
            (Integrator::Multirate, _) => self.run_fast_m::<MAX_PHASES, WIDE>(visit),
        }
    }

    /// [`ConstantSpeed::run`] for a machine of `M` phases with the multirate integrator's
    /// current update ([`crate::motor::srm::fast`], docs/MODEL.md §8): one lean motor
    /// evaluation per step at the predicted currents, corrected onto the flux targets by one
    /// Newton step, the chopper deciding on the corrected currents, then the midpoint rule for
    /// the next targets. The rotor angle advances with RK4's operations on its constant rate, so
    /// it is the reference's at every step.
    #[inline(always)]
    fn run_fast_m<const M: usize, const WIDE: bool>(self, mut visit: impl FnMut(u64, f64, &[f64; MAX_PHASES], &MotorOutputs)) {
        let Self { srm, mut chopper, omega, h, steps, every, .. } = self;
        let mut currents = [0.0; MAX_PHASES];
        let mut sw = [PhaseSwitch::Off; MAX_PHASES];
        let mut update = CurrentUpdate::<M>::default();
        let mut e = Electrics::default();
        let mut theta = -srm.initial_angle;
        for n in 0..steps {
            let angles = srm.topology.phase_angles_m::<M>(theta + srm.initial_angle);
            evaluate_node::<M, WIDE>(srm, theta, &angles, omega, &currents, &sw, &mut e);
            if n > 0 {
                update.correct(srm, &mut e, &mut currents);
            }
            if n.is_multiple_of(every.max(1)) {
                sw = chopper.decide_at::<M>(&angles, omega, &currents);
                update.switched::<WIDE>(srm, &mut e, theta, &angles, omega, &currents, &sw);
            }
            visit(n, theta, &currents, &srm.outputs(&e, omega, 0.0));
            update.advance(srm, &e, &mut currents, omega, &sw, h);
            // The angle advances as RK4 advances it in the reference (the same operations on
            // the constant rate), so a window edge that falls on a sample is decided alike.
            theta += h / 6.0 * (omega + 2.0 * (omega + omega) + omega);
        }
    }

    /// [`ConstantSpeed::run`] for a machine of `M` phases. The evaluations are the ones
    /// [`Srm::derivative`] and [`CurrentChopper::decide`] dispatch to for that phase count, and
    /// the RK4 stages form the current rates alone (the outputs only at the start of a step,
    /// for `visit`), so every value is the same to the last bit.
    #[inline(always)]
    fn run_m<const M: usize>(self, mut visit: impl FnMut(u64, f64, &[f64; MAX_PHASES], &MotorOutputs)) {
        let Self { srm, mut chopper, omega, h, steps, every, .. } = self;
        // The state is the phase currents and the rotor angle, which advances at constant speed.
        let mut y = [0.0; MAX_PHASES + 1];
        y[MAX_PHASES] = -srm.initial_angle;
        let mut f = MotorRates::<M> { srm, omega, sw: [PhaseSwitch::Off; MAX_PHASES] };
        for n in 0..steps {
            let i: [f64; MAX_PHASES] = std::array::from_fn(|k| y[k]);
            if n.is_multiple_of(every.max(1)) {
                f.sw = chopper.decide_m::<M>(y[MAX_PHASES], omega, &i);
            }
            let mut k1 = [0.0; MAX_PHASES + 1];
            let e = f.electrics(&y, &mut k1);
            visit(n, y[MAX_PHASES], &i, &srm.outputs(&e, omega, 0.0));
            rk4_step_rates(&mut y, h, &k1, &mut f);
            // The diodes block a reverse current.
            for current in &mut y[..MAX_PHASES] {
                *current = current.max(0.0);
            }
        }
    }
}

/// Runs the motor alone at constant wheel speed `omega` \[rad/s\] under current chopping, with
/// steps `dt` \[s\] by `integrator` ([`run_constant_speed`]; the controller samples at
/// `control.sample_period`), for `warmup` and then `measure` electrical periods (one rotor pole
/// pitch each), and returns the torque statistics over the measured periods (the braking torque
/// of paper Fig. 5).
pub fn constant_speed_torque(
    srm: &Srm,
    control: &ChoppingParams,
    omega: f64,
    dt: f64,
    warmup: u32,
    measure: u32,
    integrator: Integrator,
) -> TorqueStats {
    let chopper = CurrentChopper::new(*control, srm.topology, srm.initial_angle, 1.0).without_cutoff();
    let period = srm.topology.pole_pitch / omega;
    let steps_warm = (warmup as f64 * period / dt).round() as u64;
    let steps_meas = (measure as f64 * period / dt).round().max(1.0) as u64;
    let every = (control.sample_period / dt).round().max(1.0) as u64;
    let (mut sum, mut sum2, mut peak) = (0.0, 0.0, 0.0f64);
    run_constant_speed(srm, chopper, omega, dt, steps_warm + steps_meas, every, integrator, |n, _, i, o| {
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

/// The motor alone, `M` phases, at constant speed `omega` \[rad/s\] under the held switches
/// `sw`: the state is the currents and the rotor angle.
struct MotorRates<'a, const M: usize> {
    srm: &'a Srm,
    omega: f64,
    sw: [PhaseSwitch; MAX_PHASES],
}

impl<const M: usize> MotorRates<'_, M> {
    /// The rates at `y` into `dy`, and the electrical evaluation there.
    #[inline(always)]
    fn electrics(&self, y: &[f64; MAX_PHASES + 1], dy: &mut [f64; MAX_PHASES + 1]) -> Electrics {
        let mut d = [0.0; MAX_PHASES];
        let i: [f64; MAX_PHASES] = std::array::from_fn(|k| y[k]);
        let e = self.srm.electrics_m::<M, true>(y[MAX_PHASES], self.omega, &i, &self.sw, &mut d);
        dy[..MAX_PHASES].copy_from_slice(&d);
        dy[MAX_PHASES] = self.omega;
        e
    }
}

impl<const M: usize> Rates<{ MAX_PHASES + 1 }> for MotorRates<'_, M> {
    #[inline(always)]
    fn rates(&mut self, y: &[f64; MAX_PHASES + 1], dy: &mut [f64; MAX_PHASES + 1]) {
        self.electrics(y, dy);
    }
}

//! The parts of the multirate integrator (docs/MODEL.md §8), the default one. The time loop that
//! drives them is [`crate::sim::Stepper`].
//!
//! The corner's states split in two groups by their time scale:
//!
//! - the **fast group**: the phase currents, the wheel speed ω and angle θ, the hydraulic torque
//!   and the energy integrals. The currents switch with the chopper at 100 kHz and the wheel's
//!   slip dynamics become stiff near lock and at low speed. They advance at the fine step `dt`,
//!   the chopper sampling on its own period as in the reference: the currents by one motor
//!   evaluation per sub-step corrected onto the flux ([`correct_onto_flux`],
//!   [`advance_currents`]), the wheel by the linearly implicit trapezoid rule
//!   ([`Corner::advance_wheel`]);
//! - the **slow group**: the distance x, the speed v and the vertical structure. They advance by
//!   RK4 at the macro step `H = K·dt`.
//!
//! Over one macro step the fast group sees the slow quantities it needs, the speed and the tire
//! load, extrapolated: `v(τ) = v_n + v̇_n τ`, and F_z by the parabola through its values at the
//! last three macro steps' starts ([`SlowTrend::load`]).
//! The motor and the chopper see the rotor angle extrapolated from the macro step's start,
//! `θ(τ) = θ_n + ω_n τ + ½ ω̇_n τ²`, while θ itself advances with the wheel: so a sub-step's
//! motor evaluation does not wait for the previous sub-step's wheel, and the angle state stays
//! the integral of ω. (The two differ by what ω̇ changes within the step: at most 5.9·10⁻⁷ rad
//! at the end of a 100 µs macro step in the 80 km/h stop, a few millionths of a stroke.)
//! The slow group sees the fast quantities it needs, the friction coefficient μ and the four UEMF
//! pull factors g_k, as a mean plus a slope over the macro step, `q(τ) = q̄ + q′ (τ − H/2)`,
//! fitted to the fast sub-steps by their own (trapezoid) quadrature: the impulse and the first
//! moment of each force are those of the fast trajectory. The UEMF itself is formed at each slow
//! stage from the fitted g_k and that stage's eccentricity, so the UEMF's negative stiffness acts
//! on the slow states exactly.
//!
//! The slow states between the macro steps come from RK4's third-order dense output, which gives
//! the eccentricity at every fine sub-step for the UEMF metrics and the air-gap event, and the
//! speed for the instant of the stop.

use crate::control::Inputs;
use crate::motor::{Electrics, MAX_PHASES, PhaseSwitch, Srm};
use crate::suspension::{RoadInput, VERTICAL_LEN};
use crate::vehicle::{Corner, State, Wheel};

/// Length of the slow state: x, v and the vertical slots.
pub(crate) const SLOW_LEN: usize = 2 + VERTICAL_LEN;

/// Fast state index of ω (the currents come first).
pub(crate) const OMEGA: usize = MAX_PHASES;
/// Fast state index of θ.
pub(crate) const THETA: usize = OMEGA + 1;
/// Fast state index of T_hyd.
pub(crate) const HYD: usize = OMEGA + 2;
/// Fast state index of the electrical energy integral.
pub(crate) const E_ELEC: usize = OMEGA + 3;
/// Fast state index of the copper loss integral.
pub(crate) const E_CU: usize = OMEGA + 4;
/// Fast state index of the mechanical work integral.
pub(crate) const E_MECH: usize = OMEGA + 5;
/// Length of the fast state: the currents, ω, θ, T_hyd and the three energy integrals.
pub(crate) const FAST_LEN: usize = MAX_PHASES + 6;

/// A quantity over a macro step as a mean and a slope: `q(τ) = mean + slope (τ − H/2)`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct Linear {
    pub mean: f64,
    pub slope: f64,
}

impl Linear {
    #[inline(always)]
    pub fn at(&self, c: f64) -> f64 {
        self.mean + self.slope * c
    }
}

/// The weighted least-squares line through a macro step's nodes: `Σ w q` and `Σ w q c` over
/// nodes of weight `w` at centred times `c = τ − H/2` (the trapezoid weights: the mean is the
/// trapezoid integral over H, and a line is reproduced exactly). The nodes' own sums, shared by
/// every quantity fitted on them, are [`Nodes`].
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Moments {
    m0: f64,
    m1: f64,
}

impl Moments {
    /// Adds a node: weight `w` \[s\], value `q`, centred time `c = τ − H/2` \[s\].
    #[inline(always)]
    pub fn add(&mut self, w: f64, q: f64, c: f64) {
        self.m0 += w * q;
        self.m1 += w * q * c;
    }

    /// The line on `nodes` (they are symmetric about the step's middle, so mean and slope
    /// decouple).
    #[inline(always)]
    pub fn fit(&self, nodes: &Nodes) -> Linear {
        Linear { mean: self.m0 / nodes.w, slope: if nodes.c2 > 0.0 { self.m1 / nodes.c2 } else { 0.0 } }
    }
}

/// A macro step's nodes: `Σ w` and `Σ w c²` (module docs of [`Moments`]).
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Nodes {
    w: f64,
    c2: f64,
}

impl Nodes {
    /// Adds a node of weight `w` \[s\] at centred time `c` \[s\].
    #[inline(always)]
    pub fn add(&mut self, w: f64, c: f64) {
        self.w += w;
        self.c2 += w * c * c;
    }
}

/// The fast quantities the slow group sees over a macro step.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct FastFit {
    pub mu: Linear,
    pub pull: [Linear; MAX_PHASES],
}

/// The slow quantities the fast group sees over a macro step: `v(τ) = v + dv τ` and
/// `F_z(τ) = f_z + τ (df_z + d2f_z τ)`.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct SlowTrend {
    pub v: f64,
    pub dv: f64,
    pub f_z: f64,
    pub df_z: f64,
    pub d2f_z: f64,
}

impl SlowTrend {
    /// The load's trend from its value `f_z` \[N\] at this macro step's start and `prev`, its
    /// values at the starts of the last two (the latest first), `h` \[s\] apart: the parabola
    /// through the three (backward differences, error O(H³)), the line through two, or the
    /// value held (docs/MODEL.md §8, "Coupling"). Returns (df_z, d2f_z).
    #[inline(always)]
    pub fn load(f_z: f64, prev: [Option<f64>; 2], h: f64) -> (f64, f64) {
        match prev {
            [Some(p1), Some(p2)] => ((3.0 * f_z - 4.0 * p1 + p2) / (2.0 * h), (f_z - 2.0 * p1 + p2) / (2.0 * h * h)),
            [Some(p1), None] => ((f_z - p1) / h, 0.0),
            _ => (0.0, 0.0),
        }
    }

    /// (v, F_z) at `tau` \[s\] into the macro step; the load stays ≥ 0 (lift-off).
    #[inline(always)]
    pub fn at(&self, tau: f64) -> (f64, f64) {
        (self.v + self.dv * tau, (self.f_z + tau * (self.df_z + self.d2f_z * tau)).max(0.0))
    }
}

/// The fast state of `s`.
#[inline(always)]
pub(crate) fn fast_of(s: &State) -> [f64; FAST_LEN] {
    let mut y = [0.0; FAST_LEN];
    y[..MAX_PHASES].copy_from_slice(&s.currents);
    y[OMEGA] = s.omega;
    y[THETA] = s.theta;
    y[HYD] = s.hydraulic_torque;
    y[E_ELEC] = s.energy_electrical;
    y[E_CU] = s.energy_copper;
    y[E_MECH] = s.energy_mechanical;
    y
}

/// The phase currents of the fast state `y`.
#[inline(always)]
pub(crate) fn currents_of(y: &[f64; FAST_LEN]) -> [f64; MAX_PHASES] {
    let mut i = [0.0; MAX_PHASES];
    i.copy_from_slice(&y[..MAX_PHASES]);
    i
}

/// The slow state of `s`.
#[inline(always)]
pub(crate) fn slow_of(s: &State) -> [f64; SLOW_LEN] {
    let mut y = [0.0; SLOW_LEN];
    y[0] = s.x;
    y[1] = s.v;
    y[2..].copy_from_slice(&s.vertical);
    y
}

/// The state from its two groups.
#[inline(always)]
pub(crate) fn join(fast: &[f64; FAST_LEN], slow: &[f64; SLOW_LEN]) -> State {
    let currents = currents_of(fast);
    let mut vertical = [0.0; VERTICAL_LEN];
    vertical.copy_from_slice(&slow[2..]);
    State {
        x: slow[0],
        v: slow[1],
        omega: fast[OMEGA],
        theta: fast[THETA],
        hydraulic_torque: fast[HYD],
        currents,
        energy_electrical: fast[E_ELEC],
        energy_copper: fast[E_CU],
        energy_mechanical: fast[E_MECH],
        vertical,
    }
}

/// The weights of RK4's dense output at `theta` ∈ \[0, 1\] of the step:
/// `y(θH) = y_n + H Σ b_i(θ) k_i`, third order; at θ = 1 they are RK4's own (1, 2, 2, 1)/6.
#[inline(always)]
pub(crate) fn dense_weights(theta: f64) -> [f64; 4] {
    let t2 = theta * theta;
    let t3 = t2 * theta;
    let b23 = t2 - 2.0 * t3 / 3.0;
    [theta - 1.5 * t2 + 2.0 * t3 / 3.0, b23, b23, -0.5 * t2 + 2.0 * t3 / 3.0]
}

/// The motor's lean evaluation at a fast node: the fast state `y` (its angle, speed and
/// currents), the phases' electrical positions `angles` at that angle and the converter states
/// `switches` ([`Srm::electrics_at`]). A function of its own in each build (the AVX2 one if
/// `WIDE`, which the macro step it runs in was chosen by, else the baseline), not inlined into
/// the fast group: the hottest piece of the sub-step is then compiled apart from the loop around
/// it, the same whatever that loop holds (docs/PERFORMANCE.md). The same operations either way.
#[inline(always)]
#[allow(unsafe_code)]
pub(crate) fn evaluate_node<const M: usize, const WIDE: bool>(
    m: &Srm,
    theta: f64,
    angles: &[f64; MAX_PHASES],
    y: &[f64; FAST_LEN],
    switches: &[PhaseSwitch; MAX_PHASES],
) -> Electrics {
    let node = (m, theta, angles, y, switches);
    #[cfg(target_arch = "x86_64")]
    if WIDE {
        // SAFETY: `WIDE` is true only in the AVX2 build of the macro step, which runs only when
        // the processor has AVX2 and FMA (detected at run time), the features
        // `evaluate_node_wide` is compiled for.
        return unsafe { evaluate_node_wide::<M>(node) };
    }
    evaluate_node_baseline::<M>(node)
}

/// What [`evaluate_node`] evaluates: the motor, the angle, the phases' positions, the fast state
/// and the converter states.
type Node<'a> = (&'a Srm, f64, &'a [f64; MAX_PHASES], &'a [f64; FAST_LEN], &'a [PhaseSwitch; MAX_PHASES]);

/// [`evaluate_node`] compiled with AVX2 and FMA.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
#[inline(never)]
fn evaluate_node_wide<const M: usize>(node: Node<'_>) -> Electrics {
    evaluate_lean::<M>(node)
}

/// [`evaluate_node`] in the baseline build.
#[inline(never)]
fn evaluate_node_baseline<const M: usize>(node: Node<'_>) -> Electrics {
    evaluate_lean::<M>(node)
}

#[inline(always)]
fn evaluate_lean<const M: usize>((m, theta, angles, y, switches): Node<'_>) -> Electrics {
    m.electrics_at::<M, false>(theta, Some(angles), y[OMEGA], &currents_of(y), switches, &mut [0.0; MAX_PHASES])
}

/// Corrects the electrics `e`, evaluated at the predicted currents in `y`, onto the flux-linkage
/// targets `psi_target` by one Newton step per phase, `δi = −(ψ(θ, i_p) − ψ*)/(∂ψ/∂i)`: writes
/// the corrected currents into `y` (the diodes keep them ≥ 0) and moves the phase torques by
/// `∂T/∂i · δi = ∂ψ/∂θ · δi` (the co-energy's mixed derivative), the fluxes by `∂ψ/∂i · δi` and
/// the UEMF pull factors (`pull_scale` = k_u/q per unit |T_k| δ_k) with the torques, over the
/// machine's `M` phases. A phase that was not evaluated (zero inductance: the motor de-energised)
/// stays at zero current.
#[inline(always)]
pub(crate) fn correct_onto_flux<const M: usize>(e: &mut Electrics, y: &mut [f64; FAST_LEN], psi_target: &[f64; M], pull_scale: f64) {
    if !e.energised {
        for i in y.iter_mut().take(MAX_PHASES) {
            *i = 0.0;
        }
        return;
    }
    let mut torque = 0.0;
    for p in 0..M {
        let l = e.inductance[p];
        let i_p = y[p];
        let i_new = if l > 0.0 { (i_p - (e.phase_flux[p] - psi_target[p]) / l).max(0.0) } else { 0.0 };
        let d = i_new - i_p;
        e.phase_torque[p] += e.dpsi_dtheta[p] * d;
        e.phase_flux[p] += l * d;
        e.pull[p] = pull_scale * e.phase_torque[p].abs() * e.overlap[p];
        torque += e.phase_torque[p];
        y[p] = i_new;
    }
    e.torque = torque;
}

/// The currents over one fine step `dt` from the corrected node `e` of the fast state `y`
/// (docs/MODEL.md §8, "one motor evaluation per sub-step"): per conducting
/// phase, the next flux target `ψ* = ψ + dt (U − R i_mid)` by the midpoint rule, with
/// `i_mid = i + ½ dt di/dt`, into `psi_target`, and the Euler prediction `i + dt di/dt` into
/// `y`, where the next node is evaluated; an open phase goes to zero. `supply` is the DC voltage
/// and the phase resistance. Returns `Σ U i_mid` and `Σ R i_mid²` (the electrical and copper
/// powers over the step).
#[inline(always)]
pub(crate) fn advance_currents<const M: usize>(
    e: &Electrics,
    y: &mut [f64; FAST_LEN],
    switches: &[PhaseSwitch; MAX_PHASES],
    (v_dc, resistance): (f64, f64),
    dt: f64,
    psi_target: &mut [f64; M],
) -> (f64, f64) {
    let mut energy_e = 0.0;
    let mut energy_cu = 0.0;
    for p in 0..M {
        let i0 = y[p];
        let on = i0 > 0.0 || switches[p] == PhaseSwitch::On;
        if !on || e.inductance[p] <= 0.0 {
            psi_target[p] = 0.0;
            y[p] = 0.0;
            continue;
        }
        let volts = match switches[p] {
            PhaseSwitch::On => v_dc,
            PhaseSwitch::Freewheel => 0.0,
            PhaseSwitch::Off => -v_dc,
        };
        let di = (volts - resistance * i0 - y[OMEGA] * e.dpsi_dtheta[p]) / e.inductance[p];
        let i_mid = (i0 + 0.5 * dt * di).max(0.0);
        psi_target[p] = e.phase_flux[p] + dt * (volts - resistance * i_mid);
        energy_e += volts * i_mid;
        energy_cu += resistance * i_mid * i_mid;
        y[p] = (i0 + dt * di).max(0.0);
    }
    (energy_e, energy_cu)
}

/// The wheel at a fast node, as [`Corner::advance_wheel`] needs it: its [`Wheel`], the slip's
/// derivative ∂λ/∂ω \[s/rad\] ([`Corner::slip_slope`]), the friction curve's dμ/dλ there and
/// the load F_z \[N\].
#[derive(Debug, Clone, Copy)]
pub(crate) struct WheelNode {
    pub wheel: Wheel,
    pub dslip: f64,
    pub dmu: f64,
    pub f_z: f64,
}

impl Corner {
    /// The wheel over one fine step `dt` \[s\] from `node` (docs/MODEL.md §8, "The wheel"):
    /// ω by the linearly implicit trapezoid rule, a one-stage Rosenbrock method, second order
    /// and A-stable, `ω_{j+1} = ω_j + Δt f(t_j + Δt/2, ω_j) / (1 − ½ Δt ∂f/∂ω)`, with f the
    /// wheel's ω̇ at the inputs of the step's middle `(v, F_z, T_m)` (\[m/s\], \[N\], \[N·m\])
    /// and ∂f/∂ω at the node ([`Corner::wheel_stiffness`]); T_hyd by the explicit midpoint rule
    /// (its equation is linear: Heun's result); θ by the trapezoid of ω. μ at the middle is the
    /// node's plus its slope times the change of slip, an error second order in that change.
    /// Updates ω, θ and T_hyd in the fast state `y`.
    #[inline(always)]
    pub(crate) fn advance_wheel(
        &self,
        node: &WheelNode,
        (v_mid, f_z_mid, torque_mid): (f64, f64, f64),
        u: &Inputs,
        dt: f64,
        y: &mut [f64; FAST_LEN],
    ) {
        let a = &node.wheel;
        let omega = y[OMEGA];
        let hyd_mid = y[HYD] + 0.5 * dt * a.d_hydraulic;
        let slip_m = self.slip(v_mid, omega);
        let m = self.wheel_at(slip_m, a.mu + node.dmu * (slip_m - a.slip), omega, hyd_mid, f_z_mid, torque_mid, u);
        // The step's gain Δt / (1 − ½ Δt ∂f/∂ω) is formed beside the middle's rate, not after it.
        let gain = dt / (1.0 - 0.5 * dt * self.wheel_stiffness(node.dslip, node.dmu, omega, y[HYD], node.f_z, u));
        let omega_new = omega + gain * m.d_omega;
        y[THETA] += 0.5 * dt * (omega + omega_new);
        y[OMEGA] = omega_new;
        y[HYD] += dt * m.d_hydraulic;
    }

    /// The slow group's rates at `c = τ − H/2` into the macro step with the fitted fast
    /// quantities `fit`: writes `dy`. The same model as [`Corner::mechanics`]: the road, the
    /// UEMF of [`crate::motor::Srm::forces`] at this stage's eccentricity, the vertical structure
    /// and [`Corner::longitudinal`] with F_x = −μ F_z.
    #[inline(always)]
    pub(crate) fn slow_rates(&self, c: f64, y: &[f64; SLOW_LEN], fit: &FastFit, hold_speed: bool, dy: &mut [f64; SLOW_LEN]) {
        let (x, v) = (y[0], y[1]);
        let mut vertical = [0.0; VERTICAL_LEN];
        vertical.copy_from_slice(&y[2..]);
        let (q, dq_dx) = self.road.sample(x);
        let road = RoadInput { z: q, vz: dq_dx * v };
        let (f_uv, f_ul) = match &self.motor {
            Some(m) => {
                let g = fit.pull.map(|p| p.at(c));
                let (eps_x, eps_y) = m.eccentricities(self.suspension.stator_rotor_offset(&vertical));
                m.forces(&g, eps_x, eps_y)
            }
            None => (0.0, 0.0),
        };
        let mut dvert = [0.0; VERTICAL_LEN];
        let vert = self.suspension.derivative(&vertical, road, f_uv, self.tire.load, self.static_load(), &mut dvert);
        let f_x = -fit.mu.at(c) * vert.f_z;
        let (_, _, accel) = self.longitudinal(v, f_x, vert.f_z, self.uemf_on_vehicle(f_ul), hold_speed);
        dy[0] = v;
        dy[1] = accel;
        dy[2..].copy_from_slice(&dvert);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The load's trend from the last three macro steps' starts: a parabola in time is
    /// extrapolated exactly over the next step (closed form), a line from two values, a constant
    /// from one; and against a sine of the wheel-hop's frequency its error over the step falls
    /// with the cube of H where the line's fell with the square.
    #[test]
    fn the_load_trend_extrapolates_a_parabola_exactly() {
        let h = 1e-4;
        let parabola = |t: f64| 5000.0 + 3.0e4 * t - 2.0e8 * t * t;
        let at = |prev: [Option<f64>; 2], f: &dyn Fn(f64) -> f64, h: f64, tau: f64| {
            let (d1, d2) = SlowTrend::load(f(0.0), prev, h);
            SlowTrend { v: 0.0, dv: 0.0, f_z: f(0.0), df_z: d1, d2f_z: d2 }.at(tau).1
        };
        let three = [Some(parabola(-h)), Some(parabola(-2.0 * h))];
        for tau in [0.0, 0.3 * h, h] {
            let exact = parabola(tau);
            assert!((at(three, &parabola, h, tau) - exact).abs() <= 1e-9 * exact, "τ = {tau}");
        }
        let line = |t: f64| 5000.0 + 3.0e4 * t;
        assert!((at([Some(line(-h)), None], &line, h, h) - line(h)).abs() < 1e-9);
        assert_eq!(at([None, None], &line, h, h), 5000.0);
        // Third order: halving H divides the error at the step's end by about 8 (the line's by 4).
        let wave = |t: f64| 5000.0 + 800.0 * (2.0 * std::f64::consts::PI * 180.0 * t + 1.0).sin();
        let err = |h: f64, two: bool| {
            let prev = if two { [Some(wave(-h)), Some(wave(-2.0 * h))] } else { [Some(wave(-h)), None] };
            (at(prev, &wave, h, h) - wave(h)).abs()
        };
        let (q, l) = (err(1e-4, true) / err(5e-5, true), err(1e-4, false) / err(5e-5, false));
        assert!((7.0..9.0).contains(&q), "parabola: {q}");
        assert!((3.5..4.5).contains(&l), "line: {l}");
    }

    /// The trapezoid-weighted line through the nodes of a macro step reproduces a line exactly,
    /// whatever its mean and slope, and its mean is the trapezoid integral of any curve.
    #[test]
    fn moments_fit_reproduces_a_line() {
        let (h, k) = (1e-4, 10);
        let dt = h / k as f64;
        let fit = |q: &dyn Fn(f64) -> f64| {
            let (mut m, mut nodes) = (Moments::default(), Nodes::default());
            for j in 0..=k {
                let tau = j as f64 * dt;
                let w = if j == 0 || j == k { 0.5 * dt } else { dt };
                m.add(w, q(tau), tau - 0.5 * h);
                nodes.add(w, tau - 0.5 * h);
            }
            m.fit(&nodes)
        };
        let l = fit(&|tau| 3.0 - 2.0e4 * (tau - 0.5 * h));
        assert!((l.mean - 3.0).abs() < 1e-12 && (l.slope + 2.0e4).abs() < 1e-6, "{l:?}");
        // q = τ²: trapezoid integral over [0, H] = H³/3 + H dt²/6.
        let l = fit(&|tau| tau * tau);
        let want = h * h / 3.0 + dt * dt / 6.0;
        assert!((l.mean - want).abs() < 1e-12 * want, "{} vs {want}", l.mean);
    }

    fn default_corner() -> Corner {
        crate::Scenario::default().build().unwrap().corner().clone()
    }

    /// [`crate::tire::slip_ratio_slope`] returns the slip ratio bit for bit and its derivative
    /// in ωR_e on every branch: braking above and below the denominator's floor, driving above
    /// and below it, and zero where the slip is clamped (a wheel turning backwards).
    #[test]
    fn the_slip_slope_is_the_slip_ratios_derivative() {
        use crate::tire::{slip_ratio, slip_ratio_slope};
        let v_min = 0.1;
        for (v, wr) in [(20.0, 18.5), (20.0, 0.3), (0.05, 0.02), (10.0, 11.0), (0.02, 0.06), (0.0, 0.05), (5.0, -1.0)] {
            let (slip, slope) = slip_ratio_slope(v, wr, v_min);
            assert_eq!(slip.to_bits(), slip_ratio(v, wr, v_min).to_bits(), "({v}, {wr})");
            let h = 1e-7;
            let fd = (slip_ratio(v, wr + h, v_min) - slip_ratio(v, wr - h, v_min)) / (2.0 * h);
            assert!((slope - fd).abs() <= 1e-6 * fd.abs().max(1.0), "({v}, {wr}): {slope} vs {fd}");
        }
        assert_eq!(slip_ratio_slope(5.0, -1.0, v_min), (1.0, 0.0), "clamped: no slope");
    }

    /// [`Corner::wheel_stiffness`] is ∂ω̇/∂ω of [`Corner::wheel`] (central differences), inside
    /// the brake's regularisation and outside it, braking and driving.
    #[test]
    fn the_wheel_stiffness_is_the_wheels_derivative() {
        let c = default_corner();
        let u = Inputs::default();
        let (f_z, t_m) = (3500.0, -40.0);
        for (v, omega, hyd) in [(20.0, 60.0, -900.0), (20.0, 0.02, -900.0), (3.0, 8.0, -300.0), (10.0, 33.0, 0.0), (0.05, 0.1, -200.0)] {
            let (slip, dslip) = c.slip_slope(v, omega);
            let (_, dmu) = c.friction.mu_slope(slip);
            let k = c.wheel_stiffness(dslip, dmu, omega, hyd, f_z, &u);
            let h = 1e-6;
            let f = |w: f64| c.wheel(v, w, hyd, f_z, t_m, &u).d_omega;
            let fd = (f(omega + h) - f(omega - h)) / (2.0 * h);
            assert!((k - fd).abs() <= 1e-5 * fd.abs().max(1.0), "v {v}, ω {omega}: {k} vs {fd}");
        }
        assert_eq!(c.wheel_stiffness(-0.01, 20.0, 60.0, -900.0, f_z, &Inputs { hold_speed: true, ..u }), 0.0);
    }

    /// ω of a braked wheel with constant inputs from `omega0` over `t_end` \[s\] by
    /// [`Corner::advance_wheel`] at step `dt`.
    fn wheel_by_rosenbrock(c: &Corner, u: &Inputs, (v, f_z, t_m): (f64, f64, f64), omega0: f64, t_end: f64, dt: f64) -> f64 {
        let mut y = [0.0; FAST_LEN];
        y[OMEGA] = omega0;
        for _ in 0..(t_end / dt).round() as usize {
            let (slip, dslip) = c.slip_slope(v, y[OMEGA]);
            let (mu, dmu) = c.friction.mu_slope(slip);
            let wheel = c.wheel_at(slip, mu, y[OMEGA], y[HYD], f_z, t_m, u);
            c.advance_wheel(&WheelNode { wheel, dslip, dmu, f_z }, (v, f_z, t_m), u, dt, &mut y);
        }
        y[OMEGA]
    }

    /// The wheel's update is second order: halving the step quarters the error against RK4 at a
    /// hundredth of the step (an independent method on the full wheel model), while the brake
    /// torque builds up through the actuator's lag and the slip grows towards the friction peak.
    #[test]
    fn the_wheel_update_converges_at_second_order() {
        let c = default_corner();
        let u = Inputs { brake_torque_cmd: -1200.0, ..Default::default() };
        let inputs = (20.0, 3500.0, -30.0);
        let (t_end, omega0) = (10e-3, 20.0 / 0.316);
        let rk4 = |dt: f64| {
            let mut y = [omega0, 0.0];
            let f = |y: [f64; 2]| {
                let w = c.wheel(inputs.0, y[0], y[1], inputs.1, inputs.2, &u);
                [w.d_omega, w.d_hydraulic]
            };
            for _ in 0..(t_end / dt).round() as usize {
                let k1 = f(y);
                let k2 = f([y[0] + 0.5 * dt * k1[0], y[1] + 0.5 * dt * k1[1]]);
                let k3 = f([y[0] + 0.5 * dt * k2[0], y[1] + 0.5 * dt * k2[1]]);
                let k4 = f([y[0] + dt * k3[0], y[1] + dt * k3[1]]);
                for i in 0..2 {
                    y[i] += dt / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
                }
            }
            y
        };
        let exact = rk4(1e-7);
        let errors: Vec<f64> =
            [2e-5, 1e-5, 5e-6].iter().map(|&dt| (wheel_by_rosenbrock(&c, &u, inputs, omega0, t_end, dt) - exact[0]).abs()).collect();
        assert!(exact[0] < omega0 - 1.0, "the wheel decelerates: {} from {omega0}", exact[0]);
        for pair in errors.windows(2) {
            let ratio = pair[0] / pair[1];
            assert!((3.5..4.5).contains(&ratio), "errors {errors:?}: ratio {ratio}");
        }
    }

    /// The update is A-stable: a wheel rolling at 1 cm/s at 1 % slip, with the slip's floor lowered to
    /// 1 mm/s, where the tire's slip stiffness is beyond the stability bound of any explicit
    /// two-stage method at this step (Heun's needs |∂ω̇/∂ω| Δt ≤ 2), returns to free rolling
    /// instead of diverging.
    #[test]
    fn the_wheel_update_is_stable_where_the_slip_is_stiff() {
        let mut c = default_corner();
        c.tire.slip_v_min = 1e-3;
        let u = Inputs::default();
        let r_e = c.suspension.car().r_e;
        let (v, f_z, t_m) = (0.01, 3500.0, 0.0);
        let dt = 1e-5;
        let mut y = [0.0; FAST_LEN];
        y[OMEGA] = 0.99 * v / r_e;
        let (slip, dslip) = c.slip_slope(v, y[OMEGA]);
        let (_, dmu) = c.friction.mu_slope(slip);
        let z = c.wheel_stiffness(dslip, dmu, y[OMEGA], y[HYD], f_z, &u) * dt;
        assert!(z < -5.0, "∂ω̇/∂ω Δt = {z}");
        for _ in 0..200 {
            let (slip, dslip) = c.slip_slope(v, y[OMEGA]);
            let (mu, dmu) = c.friction.mu_slope(slip);
            let wheel = c.wheel_at(slip, mu, y[OMEGA], y[HYD], f_z, t_m, &u);
            c.advance_wheel(&WheelNode { wheel, dslip, dmu, f_z }, (v, f_z, t_m), &u, dt, &mut y);
            assert!((y[OMEGA] * r_e - v).abs() <= 0.1 * v, "ω R_e = {} at v = {v}", y[OMEGA] * r_e);
        }
        assert!(c.slip(v, y[OMEGA]).abs() < 1e-9, "free rolling: slip {}", c.slip(v, y[OMEGA]));
    }

    /// The dense output's weights sum to θ (a constant rate is integrated exactly), are RK4's
    /// at the end of the step and zero at its start.
    #[test]
    fn dense_weights_are_consistent_with_rk4() {
        for theta in [0.0, 0.3, 0.5, 1.0] {
            let b = dense_weights(theta);
            assert!((b.iter().sum::<f64>() - theta).abs() < 1e-15, "{theta}: {b:?}");
        }
        let b = dense_weights(1.0);
        for (bi, want) in b.iter().zip([1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0]) {
            assert!((bi - want).abs() < 1e-15);
        }
        assert_eq!(dense_weights(0.0), [0.0; 4]);
    }
}

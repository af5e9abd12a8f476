//! The numerical pieces of the multirate integrator: the fast and slow states, the fits of fast
//! quantities over a macro step, the extrapolated slow trend and RK4's dense output.

use crate::motor::MACHINE_SLOTS;
use crate::plant::{BODY_LEN, BodyState, CornerState, PlantState};
use crate::suspension::CORNER_VERTICAL_LEN;

/// Fast state index of ω (the machine's slots come first).
pub(crate) const OMEGA: usize = MACHINE_SLOTS;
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
/// Fast state index of the tyre's transient slip κ'.
pub(crate) const KAPPA: usize = OMEGA + 6;
/// Length of a corner's fast state: the machine's slots, ω, θ, T_hyd, the three energy
/// integrals and κ'.
pub(crate) const FAST_LEN: usize = MACHINE_SLOTS + 7;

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
    /// μ_y, the lateral friction coefficient of a vehicle's corner in the plane.
    pub mu_y: Linear,
    /// T_w, the wheel torque from brake and motor, whose reaction pitches a body with axles.
    pub wheel_torque: Linear,
    pub pull: [Linear; MACHINE_SLOTS],
}

/// The slow quantities the fast group sees over a macro step: `v(τ) = v + dv τ` and
/// `F_z(τ) = f_z + τ (df_z + d2f_z τ)`; for a vehicle's corner in the plane `v` is its wheel
/// centre's speed along the wheel's heading and `w(τ) = w + dw τ` its speed to the wheel's left.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct SlowTrend {
    pub v: f64,
    pub dv: f64,
    pub w: f64,
    pub dw: f64,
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

    /// w at `tau` \[s\] into the macro step.
    #[inline(always)]
    pub fn lateral_at(&self, tau: f64) -> f64 {
        self.w + self.dw * tau
    }

    /// (v, F_z) at `tau` \[s\] into the macro step; the load stays ≥ 0 (lift-off).
    #[inline(always)]
    pub fn at(&self, tau: f64) -> (f64, f64) {
        (self.v + self.dv * tau, (self.f_z + tau * (self.df_z + self.d2f_z * tau)).max(0.0))
    }
}

/// The fast state of a corner's state `s`.
#[inline(always)]
pub(crate) fn fast_of(s: &CornerState) -> [f64; FAST_LEN] {
    let mut y = [0.0; FAST_LEN];
    y[..MACHINE_SLOTS].copy_from_slice(&s.machine);
    y[OMEGA] = s.omega;
    y[THETA] = s.theta;
    y[HYD] = s.hydraulic_torque;
    y[E_ELEC] = s.energy_electrical;
    y[E_CU] = s.energy_copper;
    y[E_MECH] = s.energy_mechanical;
    y[KAPPA] = s.slip_transient;
    y
}

/// The machine's slots of the fast state `y`.
#[inline(always)]
pub(crate) fn slots_of(y: &[f64; FAST_LEN]) -> &[f64; MACHINE_SLOTS] {
    // A reference, not a copy: a wide load of slots just written lane by lane stalls on the
    // store forwarding (docs/PERFORMANCE.md).
    (&y[..MACHINE_SLOTS]).try_into().expect("the fast state starts with the machine's slots")
}

/// The machine's slots of the fast state `y`, to change them.
#[inline(always)]
pub(crate) fn slots_mut(y: &mut [f64; FAST_LEN]) -> &mut [f64; MACHINE_SLOTS] {
    (&mut y[..MACHINE_SLOTS]).try_into().expect("the fast state starts with the machine's slots")
}

/// The slow state of a plant: the body's states and each corner's vertical slots.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Slow<const N: usize> {
    pub body: [f64; BODY_LEN],
    pub corners: [[f64; CORNER_VERTICAL_LEN]; N],
}

impl<const N: usize> Default for Slow<N> {
    fn default() -> Self {
        Self { body: [0.0; BODY_LEN], corners: [[0.0; CORNER_VERTICAL_LEN]; N] }
    }
}

impl<const N: usize> Slow<N> {
    /// The slow state of `s`.
    #[inline(always)]
    pub fn of(s: &PlantState<N>) -> Self {
        let mut corners = [[0.0; CORNER_VERTICAL_LEN]; N];
        for (x, cs) in corners.iter_mut().zip(&s.corners) {
            *x = cs.vertical;
        }
        Self { body: s.body.to_array(), corners }
    }

    /// `self + a k`, component by component (`y_i + a k_i`).
    #[inline(always)]
    pub fn plus(&self, a: f64, k: &Self) -> Self {
        let mut out = *self;
        for i in 0..BODY_LEN {
            out.body[i] = self.body[i] + a * k.body[i];
        }
        for c in 0..N {
            for i in 0..CORNER_VERTICAL_LEN {
                out.corners[c][i] = self.corners[c][i] + a * k.corners[c][i];
            }
        }
        out
    }

    /// RK4's update `y + h/6 (k1 + 2 (k2 + k3) + k4)`, component by component.
    #[inline(always)]
    pub fn rk4(&self, h: f64, k: &[Self; 4]) -> Self {
        let mut out = *self;
        for i in 0..BODY_LEN {
            out.body[i] += h / 6.0 * (k[0].body[i] + 2.0 * (k[1].body[i] + k[2].body[i]) + k[3].body[i]);
        }
        for c in 0..N {
            for i in 0..CORNER_VERTICAL_LEN {
                out.corners[c][i] += h / 6.0 * (k[0].corners[c][i] + 2.0 * (k[1].corners[c][i] + k[2].corners[c][i]) + k[3].corners[c][i]);
            }
        }
        out
    }
}

/// The state from its groups: each corner's fast state `fast` and the slow state `slow`.
#[inline(always)]
pub(crate) fn join<const N: usize>(fast: &[[f64; FAST_LEN]; N], slow: &Slow<N>) -> PlantState<N> {
    let mut s = PlantState { body: BodyState::from_array(&slow.body), ..PlantState::default() };
    for ((cs, y), vertical) in s.corners.iter_mut().zip(fast).zip(&slow.corners) {
        *cs = CornerState {
            omega: y[OMEGA],
            theta: y[THETA],
            hydraulic_torque: y[HYD],
            slip_transient: y[KAPPA],
            machine: *slots_of(y),
            energy_electrical: y[E_ELEC],
            energy_copper: y[E_CU],
            energy_mechanical: y[E_MECH],
            vertical: *vertical,
        };
    }
    s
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
            SlowTrend { v: 0.0, dv: 0.0, w: 0.0, dw: 0.0, f_z: f(0.0), df_z: d1, d2f_z: d2 }.at(tau).1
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

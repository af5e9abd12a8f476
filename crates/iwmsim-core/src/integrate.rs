//! Fixed-step classic Runge–Kutta (RK4) on flat arrays.
//!
//! The caller supplies the first stage (`k1 = f(t, x)`), because the simulation loop evaluates it
//! anyway to record outputs at the step's start; the three further stages are evaluated here. The
//! inputs are held over the whole step (zero-order hold), so a controller switch always lands on
//! a step boundary, never on a stage.

/// A right-hand side `dx = f(x)` for [`rk4_step_rates`].
///
/// The time loop's own right-hand sides implement it with `#[inline(always)]`, so the whole step
/// is compiled into each build of the loop (the AVX2 one among them, [`crate::simd`]); a closure
/// passed to [`rk4_step`] is compiled once, in the baseline instruction set.
pub trait Rates<const N: usize> {
    /// Writes the rates at `x` into `dx`.
    fn rates(&mut self, x: &[f64; N], dx: &mut [f64; N]);
}

/// A closure as [`Rates`].
struct Closure<F>(F);

impl<const N: usize, F: FnMut(&[f64; N], &mut [f64; N])> Rates<N> for Closure<F> {
    #[inline(always)]
    fn rates(&mut self, x: &[f64; N], dx: &mut [f64; N]) {
        (self.0)(x, dx)
    }
}

/// Advances `x` by one RK4 step of size `h`, given `k1 = f(x)` at the step's start.
#[inline]
pub fn rk4_step<const N: usize>(x: &mut [f64; N], h: f64, k1: &[f64; N], f: impl FnMut(&[f64; N], &mut [f64; N])) {
    rk4_step_rates(x, h, k1, &mut Closure(f));
}

/// [`rk4_step`] with the right-hand side as [`Rates`].
#[inline(always)]
pub fn rk4_step_rates<const N: usize>(x: &mut [f64; N], h: f64, k1: &[f64; N], f: &mut impl Rates<N>) {
    let mut tmp = [0.0; N];
    let mut k2 = [0.0; N];
    let mut k3 = [0.0; N];
    let mut k4 = [0.0; N];
    for i in 0..N {
        tmp[i] = x[i] + 0.5 * h * k1[i];
    }
    f.rates(&tmp, &mut k2);
    for i in 0..N {
        tmp[i] = x[i] + 0.5 * h * k2[i];
    }
    f.rates(&tmp, &mut k3);
    for i in 0..N {
        tmp[i] = x[i] + h * k3[i];
    }
    f.rates(&tmp, &mut k4);
    for i in 0..N {
        x[i] += h / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// RK4 on ẋ = −x has global error O(h⁴): halving h divides the error by ≈ 16.
    #[test]
    fn fourth_order_convergence_on_exponential_decay() {
        let err = |h: f64| {
            let mut x = [1.0];
            let n = (1.0 / h).round() as usize;
            for _ in 0..n {
                let k1 = [-x[0]];
                rk4_step(&mut x, h, &k1, |y, d| d[0] = -y[0]);
            }
            (x[0] - (-1.0f64).exp()).abs()
        };
        let (e1, e2) = (err(0.1), err(0.05));
        let ratio = e1 / e2;
        assert!((14.0..18.0).contains(&ratio), "error ratio {ratio}");
    }

    /// A harmonic oscillator keeps its energy to O(h⁴) per unit time.
    #[test]
    fn harmonic_oscillator_phase_and_amplitude() {
        let h = 1e-3;
        let mut x = [1.0, 0.0];
        let f = |y: &[f64; 2], d: &mut [f64; 2]| {
            d[0] = y[1];
            d[1] = -y[0];
        };
        let n = (std::f64::consts::TAU / h).round() as usize;
        for _ in 0..n {
            let mut k1 = [0.0; 2];
            f(&x, &mut k1);
            rk4_step(&mut x, h, &k1, f);
        }
        let t = n as f64 * h;
        assert!((x[0] - t.cos()).abs() < 1e-10 && (x[1] + t.sin()).abs() < 1e-10, "{x:?}");
    }
}

//! RK4 on a plant's flat state vector: the reference integrator's step.

use crate::plant::{BODY_LEN, CORNER_LEN, Inputs, Plant, PlantState};

/// RK4 on the plant's states (every component `y_i + a k_i`, then `y_i + h/6 (k1 + 2 (k2 + k3) +
/// k4)`), as [`crate::integrate::rk4_step_rates`] on the flat vector: the body's and each
/// corner's components, each by the same operations.
#[derive(Debug, Clone, Copy)]
pub(super) struct Flat<const N: usize> {
    body: [f64; BODY_LEN],
    corners: [[f64; CORNER_LEN]; N],
}

impl<const N: usize> Flat<N> {
    #[inline(always)]
    pub(super) fn of(s: &PlantState<N>) -> Self {
        let mut corners = [[0.0; CORNER_LEN]; N];
        for (x, cs) in corners.iter_mut().zip(&s.corners) {
            *x = cs.to_array();
        }
        Self { body: s.body.to_array(), corners }
    }

    #[inline(always)]
    pub(super) fn state(&self) -> PlantState<N> {
        let mut s = PlantState { body: crate::plant::BodyState::from_array(&self.body), ..PlantState::default() };
        for (cs, x) in s.corners.iter_mut().zip(&self.corners) {
            *cs = crate::plant::CornerState::from_array(x);
        }
        s
    }
}

/// The rates of `plant` with the inputs `u` held at `y`.
#[inline(always)]
fn rates<const N: usize>(plant: &Plant<N>, u: &[Inputs; N], y: &Flat<N>) -> Flat<N> {
    let mut d = PlantState::default();
    plant.derivative(&y.state(), u, &mut d);
    Flat::of(&d)
}

impl<const N: usize> Flat<N> {
    #[inline(always)]
    fn plus(&self, a: f64, k: &Self) -> Self {
        let mut out = *self;
        for i in 0..BODY_LEN {
            out.body[i] = self.body[i] + a * k.body[i];
        }
        for c in 0..N {
            for i in 0..CORNER_LEN {
                out.corners[c][i] = self.corners[c][i] + a * k.corners[c][i];
            }
        }
        out
    }
}

/// One RK4 step of `plant` with the inputs `u` held, from `x` with `k1 = f(x)` given.
#[inline(always)]
pub(super) fn rk4_plant<const N: usize>(plant: &Plant<N>, u: &[Inputs; N], x: &mut Flat<N>, h: f64, k1: &Flat<N>) {
    // A function, not a closure: the compiler may leave a closure out of line in the AVX2 build.
    let k2 = rates(plant, u, &x.plus(0.5 * h, k1));
    let k3 = rates(plant, u, &x.plus(0.5 * h, &k2));
    let k4 = rates(plant, u, &x.plus(h, &k3));
    for i in 0..BODY_LEN {
        x.body[i] += h / 6.0 * (k1.body[i] + 2.0 * (k2.body[i] + k3.body[i]) + k4.body[i]);
    }
    for c in 0..N {
        for i in 0..CORNER_LEN {
            x.corners[c][i] += h / 6.0 * (k1.corners[c][i] + 2.0 * (k2.corners[c][i] + k3.corners[c][i]) + k4.corners[c][i]);
        }
    }
}

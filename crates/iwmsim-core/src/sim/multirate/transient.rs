//! The wheel's fast group with the tyre's transient slip on ([`crate::tire::relaxation`];
//! docs/MODEL.md §8, "The wheel with transient slip").
//!
//! The force follows the relaxed slip κ', whose time scale is σ_κ/|v| (milliseconds), not the
//! kinematic slip's (tens of microseconds near lock). So the friction curve is evaluated once
//! per macro step, as its tangent at the step's predicted middle in the slip and the load,
//!
//! ```text
//! μ(λ, F_z) ≈ μ_c + ∂μ/∂λ (λ − λ_c) + ∂μ/∂F_z (F_z − F_z,c),
//! ```
//!
//! (λ_c, F_z,c) where the start's rates put the middle of the step; the error is second order
//! in the change of the tyre's slip and load from there. ω and κ' advance together by the
//! linearly implicit trapezoid rule on the pair, `z_{j+1} = z_j + Δt (I − ½ Δt A)⁻¹ f(t_j + Δt/2, z_j)`,
//! A the pair's Jacobian at the node: second order and A-stable, as the wheel's update without
//! transient slip.

use super::fast::FastStart;
use super::parts::{FAST_LEN, HYD, KAPPA, OMEGA, THETA};
use crate::plant::{Corner, Inputs, Wheel};
use crate::tire::Friction;
use crate::tire::relaxation::{Relaxation, transient_rate};

/// The friction curve's tangent over one macro step (module docs), with the relaxation length
/// there.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Tangent {
    slip: f64,
    f_z: f64,
    mu: f64,
    dmu: f64,
    dload: f64,
    sigma: f64,
}

impl Tangent {
    /// The tangent of `corner`'s curve at the predicted middle of the macro step from `start`.
    #[inline(always)]
    pub fn new(corner: &Corner, r: &Relaxation, start: &FastStart<'_>) -> Self {
        let s = start.s;
        let half = 0.5 * start.k as f64 * start.dt;
        let (v0, f_z0) = start.trend.at(0.0);
        let (v, f_z) = start.trend.at(half);
        let sigma0 = r.sigma(f_z0, corner.friction());
        let kappa = s.slip_transient + half * transient_rate(s.slip_transient, v0, s.omega * corner.r_e(), sigma0);
        let omega = s.omega + half * start.alpha;
        let slip = corner.tire_slip(r, v, omega, kappa).slip;
        let (mu, dmu) = corner.friction().mu_slope(slip, f_z);
        let dload = match corner.friction() {
            Friction::Burckhardt(_) => 0.0,
            Friction::MagicFormula(_) => {
                let df = (1e-3 * f_z).max(1.0);
                (corner.friction().mu(slip, f_z + df) - mu) / df
            }
        };
        Self { slip, f_z, mu, dmu, dload, sigma: r.sigma(f_z, corner.friction()) }
    }

    /// μ at slip ratio `slip` and load `f_z` \[N\].
    #[inline(always)]
    fn at(&self, slip: f64, f_z: f64) -> f64 {
        self.mu + self.dmu * (slip - self.slip) + self.dload * (f_z - self.f_z)
    }
}

/// The wheel at a fast node with transient slip: its [`Wheel`], ∂μ/∂κ_eff and d_low there.
#[derive(Debug, Clone, Copy)]
pub(crate) struct TransientNode {
    pub wheel: Wheel,
    dmu: f64,
    damping: f64,
}

impl Corner {
    /// The wheel at speed `v` \[m/s\], load `f_z` \[N\] and motor torque `torque` \[N·m\] with the
    /// fast state `y`, on the macro step's tangent `tan`.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn transient_node(
        &self,
        r: &Relaxation,
        tan: &Tangent,
        v: f64,
        y: &[f64; FAST_LEN],
        f_z: f64,
        torque: f64,
        u: &Inputs,
    ) -> TransientNode {
        let t = self.tire_slip(r, v, y[OMEGA], y[KAPPA]);
        let wheel = self.wheel_at(self.slip(v, y[OMEGA]), tan.at(t.slip, f_z), y[OMEGA], y[HYD], f_z, torque, u);
        TransientNode { wheel, dmu: tan.dmu * t.dslip, damping: t.damping }
    }

    /// ω, κ', θ and T_hyd over one fine step `dt` \[s\] from `node` (module docs), the inputs of
    /// the step's middle `(v, F_z, T_m)` (\[m/s\], \[N\], \[N·m\]); θ by the trapezoid of ω, T_hyd
    /// by the explicit midpoint rule, as [`Corner::advance_wheel`].
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn advance_transient(
        &self,
        r: &Relaxation,
        tan: &Tangent,
        node: &TransientNode,
        (v_mid, f_z_mid, torque_mid): (f64, f64, f64),
        u: &Inputs,
        dt: f64,
        y: &mut [f64; FAST_LEN],
    ) {
        let (omega, kappa) = (y[OMEGA], y[KAPPA]);
        let r_e = self.r_e();
        let hyd_mid = y[HYD] + 0.5 * dt * node.wheel.d_hydraulic;
        let t = self.tire_slip(r, v_mid, omega, kappa);
        let m = self.wheel_at(node.wheel.slip, tan.at(t.slip, f_z_mid), omega, hyd_mid, f_z_mid, torque_mid, u);
        let f = [m.d_omega, transient_rate(kappa, v_mid, omega * r_e, tan.sigma)];
        // The pair's Jacobian at the node. ω̇ = (T_wheel + R_e μ F_z)/J, μ of κ_eff = κ' +
        // d_low (ωR_e − v); σ κ̇' = ωR_e − v − |v| κ'.
        let (a11, a12) = if u.hold_speed {
            (0.0, 0.0)
        } else {
            let g = r_e * f_z_mid.max(0.0) * node.dmu / self.suspension().car().j_wheel;
            (self.wheel_stiffness(0.0, 0.0, omega, y[HYD], f_z_mid, u) + g * node.damping * r_e, g)
        };
        let (a21, a22) = (r_e / tan.sigma, -v_mid.abs() / tan.sigma);
        let h = 0.5 * dt;
        let (m11, m12, m21, m22) = (1.0 - h * a11, -h * a12, -h * a21, 1.0 - h * a22);
        let det = m11 * m22 - m12 * m21;
        let omega_new = omega + dt * (f[0] * m22 - m12 * f[1]) / det;
        y[KAPPA] = kappa + dt * (m11 * f[1] - m21 * f[0]) / det;
        y[THETA] += 0.5 * dt * (omega + omega_new);
        y[OMEGA] = omega_new;
        y[HYD] += dt * m.d_hydraulic;
    }
}

//! The wheel with the tyre's transient slip ([`crate::tire::relaxation`]): the friction curve
//! sees the relaxed slip κ', not the kinematic slip, and κ' is a state of the corner.

use super::corner::{Corner, CornerState, Inputs, Wheel};
use crate::tire::relaxation::{Relaxation, slip_of_kappa, transient_rate};

/// The slip the friction curve sees with transient slip on, at one state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TireSlip {
    /// λ_t — the slip ratio of κ_eff \[–\].
    pub slip: f64,
    /// dλ_t/dκ_eff \[–\].
    pub dslip: f64,
    /// d_low(v) \[s/m\], by which κ_eff moves with the slip speed (∂κ_eff/∂(ωR_e)).
    pub damping: f64,
}

impl Corner {
    /// The slip the curve sees at speed `v` \[m/s\], wheel speed `omega` \[rad/s\] and transient
    /// slip `kappa`: κ_eff = κ' + d_low(v) (ωR_e − v), as a slip ratio.
    #[inline(always)]
    pub fn tire_slip(&self, r: &Relaxation, v: f64, omega: f64, kappa: f64) -> TireSlip {
        let damping = r.low_speed(v);
        let (slip, dslip) = slip_of_kappa(kappa + damping * (omega * self.r_e() - v));
        TireSlip { slip, dslip, damping }
    }

    /// The wheel at speed `v` \[m/s\] and corner state `s` under load `f_z` \[N\] and motor
    /// torque `motor_torque` \[N·m\] with transient slip `r`: the [`Wheel`] (its `slip` the
    /// kinematic slip ratio, what the ABS measures; its `mu` the curve's at the tyre's slip) and
    /// dκ'/dt \[1/s\] (0 with the speed held).
    #[inline(always)]
    pub fn wheel_transient(&self, r: &Relaxation, v: f64, s: &CornerState, f_z: f64, motor_torque: f64, u: &Inputs) -> (Wheel, f64) {
        let t = self.tire_slip(r, v, s.omega, s.slip_transient);
        let mu = self.friction.mu(t.slip, f_z);
        let w = self.wheel_at(self.slip(v, s.omega), mu, s.omega, s.hydraulic_torque, f_z, motor_torque, u);
        // With the speed held (the lead-in, an idle cruise) the wheel rolls freely and κ' stays:
        // its relaxation there would only integrate the round-off of ωR_e − v.
        let rate = if u.hold_speed { 0.0 } else { transient_rate(s.slip_transient, v, s.omega * self.r_e(), r.sigma(f_z, &self.friction)) };
        (w, rate)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tire::relaxation::{RelaxationKind, RelaxationParams};

    /// The default corner with transient slip of length `sigma` \[m\] and damping ratio `zeta`.
    fn corner(sigma: f64, zeta: f64) -> Corner {
        let mut s = crate::Scenario::default();
        s.tire.relaxation =
            RelaxationParams { kind: RelaxationKind::Length, length: Some(sigma), damping_ratio: zeta, ..RelaxationParams::default() };
        s.build().unwrap().corners()[0].clone()
    }

    /// The wheel at standstill (v = 0, no brake, no motor) from a carcass deflection κ'_0,
    /// by RK4 at `dt` \[s\] for `steps`: κ' at each step.
    fn ring(c: &Corner, kappa0: f64, dt: f64, steps: usize) -> Vec<f64> {
        let r = c.relaxation().unwrap();
        let f_z = c.static_load();
        let u = Inputs::default();
        let rate = |z: [f64; 2]| {
            let s = CornerState { omega: z[0], slip_transient: z[1], ..CornerState::default() };
            let (w, dk) = c.wheel_transient(r, 0.0, &s, f_z, 0.0, &u);
            [w.d_omega, dk]
        };
        let add = |z: [f64; 2], a: f64, k: [f64; 2]| [z[0] + a * k[0], z[1] + a * k[1]];
        let mut z = [0.0, kappa0];
        let mut out = vec![kappa0];
        for _ in 0..steps {
            let k1 = rate(z);
            let k2 = rate(add(z, 0.5 * dt, k1));
            let k3 = rate(add(z, 0.5 * dt, k2));
            let k4 = rate(add(z, dt, k3));
            z = [0, 1].map(|i| z[i] + dt / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]));
            out.push(z[1]);
        }
        out
    }

    /// At standstill the carcass is a spring C_Fκ/σ_κ on the wheel's inertia J/R_e²: without
    /// the low-speed damping it rings at ω_n = √(C_Fκ R_e² / (J σ_κ)) (closed form, within
    /// 0.5 % in the linear range), with it (ζ = 1, critical) the deflection decays to zero
    /// without crossing it.
    #[test]
    fn at_standstill_the_carcass_rings_undamped_and_the_low_speed_damping_stops_it() {
        let (sigma, dt) = (0.15, 1e-5);
        let c0 = corner(sigma, 0.0);
        let car = c0.suspension().car();
        let c_fk = c0.static_load() * c0.friction().mu_slope(0.0, c0.static_load()).1;
        let omega_n = (c_fk * car.r_e * car.r_e / (car.j_wheel * sigma)).sqrt();
        let period = 2.0 * std::f64::consts::PI / omega_n;
        let k = ring(&c0, -1e-4, dt, (3.0 * period / dt) as usize);
        // Upward zero crossings, interpolated.
        let ups: Vec<f64> = k
            .windows(2)
            .enumerate()
            .filter(|(_, w)| w[0] < 0.0 && w[1] >= 0.0)
            .map(|(i, w)| (i as f64 + w[0] / (w[0] - w[1])) * dt)
            .collect();
        assert!(ups.len() >= 2, "{ups:?}");
        let measured = ups[1] - ups[0];
        assert!((measured / period - 1.0).abs() < 5e-3, "period {measured} s vs closed form {period} s");
        let amplitude = k[k.len() - (period / dt) as usize..].iter().fold(0.0_f64, |m, x| m.max(x.abs()));
        assert!(amplitude > 0.99e-4, "undamped: the amplitude stays ({amplitude})");

        let c1 = corner(sigma, 1.0);
        let k = ring(&c1, -1e-4, dt, (3.0 * period / dt) as usize);
        assert!(k.iter().all(|&x| x <= 0.0), "critically damped: no crossing");
        assert!(k.last().unwrap().abs() < 0.02e-4, "decayed: {}", k.last().unwrap());
    }

    /// The relaxation's values are checked against the parameter table with the scenario, each
    /// error naming its field.
    #[test]
    fn bad_relaxation_values_name_their_field() {
        for (field, set) in [
            ("tire.relaxation.damping_ratio", &(|p: &mut RelaxationParams| p.damping_ratio = -1.0) as &dyn Fn(&mut RelaxationParams)),
            ("tire.relaxation.length", &|p: &mut RelaxationParams| p.length = Some(0.0)),
            ("tire.relaxation.v_low", &|p: &mut RelaxationParams| p.v_low = Some(f64::NAN)),
        ] {
            let mut s = crate::Scenario::default();
            s.tire.relaxation = RelaxationParams { kind: RelaxationKind::Length, length: Some(0.1), ..RelaxationParams::default() };
            set(&mut s.tire.relaxation);
            match s.resolve().unwrap_err() {
                crate::Error::InvalidParameter { name, .. } => assert_eq!(name, field),
                other => panic!("{field}: {other}"),
            }
        }
    }

    /// The corner's rates are the equations': dκ'/dt = (ωR_e − v − |v| κ')/σ, and the force is
    /// the curve's at κ_eff (above V_low, κ' itself).
    #[test]
    fn the_transient_wheel_is_the_curve_at_the_relaxed_slip() {
        let c = corner(0.2, 1.0);
        let r = c.relaxation().unwrap();
        let (v, f_z) = (20.0, 4000.0);
        let s = CornerState { omega: 0.9 * v / c.r_e(), slip_transient: -0.05, hydraulic_torque: -500.0, ..CornerState::default() };
        let (w, dk) = c.wheel_transient(r, v, &s, f_z, 0.0, &Inputs::default());
        assert_eq!(dk, (0.9 * v - v - v * -0.05) / 0.2);
        assert_eq!(w.mu, c.friction().mu(0.05, f_z));
        assert_eq!(w.slip, c.slip(v, s.omega), "the wheel's slip is the kinematic one, what the ABS measures");
        assert_eq!(w.f_x, -w.mu * f_z);
        let held = Inputs { hold_speed: true, ..Inputs::default() };
        assert_eq!(c.wheel_transient(r, v, &s, f_z, 0.0, &held).1, 0.0, "with the speed held κ' stays");
    }
}

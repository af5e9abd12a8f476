//! The frequency responses and the stationary ride RMS of a half car or a full vehicle
//! (`iwmsim frf` on `vehicle.kind = "half"` or `"full"`), from its linear model
//! ([`super::linearise_vehicle`]).
//!
//! # Inputs
//!
//! At speed `v` a harmonic road of spatial frequency `n` excites the temporal frequency
//! `f = n v`. Corner c, standing `a_c` ahead on its road when the vehicle starts (the front axle a
//! wheelbase ahead of the rear), sees `z_r,c = e^{jω a_c / v}` per unit road height: the rear
//! wheels meet what the front wheels met `L/v` earlier (the wheelbase filter). Three inputs:
//! - `road`: the same unit road under both tracks (a half car's one track);
//! - `road_left`: the left track alone, the right one flat (a full vehicle): it rolls the body;
//! - `force`: a unit stator–rotor force `F_sr` (+ on the rotor, − on the stator) at the first
//!   corner (the front left, a half car's front): one eccentric motor.
//!
//! At angular frequency ω the coordinates' response is `X = (K − ω² M + jω C)⁻¹ F`, by LU.
//!
//! # Outputs
//!
//! `body_accel` (the heave acceleration of the sprung mass's centre of mass, the quarter car's
//! SMA), `pitch_accel` and `roll_accel` (where the body has them), then per corner `rs` (its
//! mount's displacement less its rattle body's), `td` (its tire body's less its road) and `eps_y`
//! (stator less rotor), each with the corner's suffix.
//!
//! # Ride RMS
//!
//! On the scenario's ISO 8608 band at constant speed, `σ² = ∫ S(n) G_d(n) dn` with
//! `S = |H_L + H_R|²` where both tracks are the same road (a half car's one track,
//! `vehicle.roads = "same"`) and `S = |H_L|² + |H_R|²` where they are independent
//! (`vehicle.roads = "independent"`, the default: their cross-spectrum is zero), `H_L`, `H_R`
//! the responses to each track alone; Simpson's rule in ln n with the quarter car's
//! [`super::RMS_PANELS`].

use std::f64::consts::TAU;

use nalgebra::{Complex, DMatrix};

use super::ride::simpson_in_ln_n;
use super::{IsoBand, LinearisedVehicle, RMS_PANELS};

/// The responses of every output to each input at one frequency, in [`outputs`] order.
#[derive(Debug, Clone, PartialEq)]
pub struct VehicleResponses {
    /// To a unit road under the left track alone (a half car's one track).
    pub left: Vec<Complex<f64>>,
    /// To a unit road under the right track alone (zero for a half car).
    pub right: Vec<Complex<f64>>,
    /// To a unit stator–rotor force at the first corner.
    pub force: Vec<Complex<f64>>,
}

impl VehicleResponses {
    /// To the same unit road under both tracks.
    pub fn road(&self) -> Vec<Complex<f64>> {
        self.left.iter().zip(&self.right).map(|(l, r)| l + r).collect()
    }
}

/// The outputs' names and units (per unit response, before the input's unit), in order
/// (module docs).
pub fn outputs(v: &LinearisedVehicle) -> Vec<(String, &'static str)> {
    let lm = &v.model;
    let mut out: Vec<(String, &'static str)> = vec![("body_accel".into(), "m/s²")];
    for d in &lm.dofs[1..lm.body_dofs] {
        out.push((format!("{d}_accel"), "rad/s²"));
    }
    let suffixes = iwmsim_core::corner_suffixes(lm.corners.len());
    for suffix in suffixes {
        for name in ["rs", "td", "eps_y"] {
            out.push((format!("{name}{suffix}"), "m"));
        }
    }
    out
}

/// The responses of `v` at `f_hz` and speed `speed` \[m/s\] (module docs). NaN where the
/// dynamic stiffness is singular.
// The responses are read off the solution by coordinate: index loops say it plainest.
#[allow(clippy::needless_range_loop)]
pub fn vehicle_response(v: &LinearisedVehicle, speed: f64, f_hz: f64) -> VehicleResponses {
    let lm = &v.model;
    let n = lm.len();
    let omega = TAU * f_hz;
    let j = Complex::new(0.0, 1.0);
    let d =
        DMatrix::from_fn(n, n, |a, b| Complex::new(lm.k[a][b] - if a == b { omega * omega * lm.m[a] } else { 0.0 }, omega * lm.c[a][b]));
    // The roads under each corner per unit road on its track.
    let road: Vec<Complex<f64>> = v.corners.iter().map(|c| (j * omega * c.road_ahead / speed).exp()).collect();
    let mut rhs = DMatrix::from_element(n, 3, Complex::new(0.0, 0.0));
    for ((corner, lc), z) in lm.corners.iter().zip(&v.corners).zip(&road) {
        let col = if lc.left { 0 } else { 1 };
        rhs[(corner.tire, col)] += Complex::new(corner.k_t, omega * corner.c_t) * z;
    }
    let first = &lm.corners[0];
    rhs[(first.rotor, 2)] += 1.0;
    rhs[(first.stator, 2)] -= 1.0;
    let nan = Complex::new(f64::NAN, f64::NAN);
    let x = d.lu().solve(&rhs).unwrap_or_else(|| DMatrix::from_element(n, 3, nan));
    let pick = |col: usize| -> Vec<Complex<f64>> {
        let mut out = Vec::with_capacity(lm.body_dofs + 3 * lm.corners.len());
        for b in 0..lm.body_dofs {
            out.push(-omega * omega * x[(b, col)]);
        }
        for ((corner, lc), z) in lm.corners.iter().zip(&v.corners).zip(&road) {
            let mount: Complex<f64> = corner.mount.iter().enumerate().map(|(i, w)| x[(i, col)] * *w).sum();
            let on_track = (col == 0 && lc.left) || (col == 1 && !lc.left);
            out.push(mount - x[(corner.rattle, col)]);
            out.push(x[(corner.tire, col)] - if on_track { *z } else { Complex::new(0.0, 0.0) });
            out.push(x[(corner.stator, col)] - x[(corner.rotor, col)]);
        }
        out
    };
    VehicleResponses { left: pick(0), right: pick(1), force: pick(2) }
}

/// The stationary RMS of every output of `v` (in [`outputs`] order) on `band` at `speed` \[m/s\]
/// over tracks that are the same road (`same`) or independent (module docs).
pub fn vehicle_ride_rms(v: &LinearisedVehicle, band: &IsoBand, speed: f64, same: bool) -> Vec<f64> {
    vehicle_ride_rms_panels(v, band, speed, same, RMS_PANELS)
}

/// [`vehicle_ride_rms`] with `panels` Simpson panels (even).
pub fn vehicle_ride_rms_panels(v: &LinearisedVehicle, band: &IsoBand, speed: f64, same: bool, panels: usize) -> Vec<f64> {
    let mut sum = vec![0.0; outputs(v).len()];
    let h = simpson_in_ln_n(band, panels, |n, g| {
        let r = vehicle_response(v, speed, n * speed);
        for (k, s) in sum.iter_mut().enumerate() {
            let power = if same { (r.left[k] + r.right[k]).norm_sqr() } else { r.left[k].norm_sqr() + r.right[k].norm_sqr() };
            *s += power * g;
        }
    });
    sum.iter().map(|s| (s * h / 3.0).sqrt()).collect()
}

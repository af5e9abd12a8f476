//! Metrics accumulated on the fly over a run's measurement window (from the brake onset to the
//! stop, or over the cruise), without storing the time series.
//!
//! RMS values are `sqrt(Σ y_k² Δt / T)` over the integration steps of the window (every step, not
//! only the recorded samples), with `y` measured from static equilibrium. Braking distance and
//! duration are measured from the brake onset to the instant the speed crosses `v_stop`, found by
//! linear interpolation inside the step that crosses it.

use serde::{Deserialize, Serialize};

use crate::units::G;
use crate::vehicle::Outputs;

/// The metrics of one run (all SI; `None` where a metric does not apply to the manoeuvre).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Metrics {
    /// v0 — speed at the start of the window [m/s].
    pub initial_speed_m_s: f64,
    /// S_bra — braking distance, brake onset to v_stop [m].
    pub braking_distance_m: Option<f64>,
    /// t_bra — braking duration, brake onset to v_stop [s].
    pub braking_duration_s: Option<f64>,
    /// (v0 − v_stop) / t_bra [m/s²].
    pub mean_deceleration_m_s2: Option<f64>,
    /// Ideal bound (v0² − v_stop²) / (2 μ_p g cos α + 2 g sin α) with μ_p the surface's peak friction [m].
    pub ideal_braking_distance_m: Option<f64>,
    /// S_bra / ideal bound [–].
    pub braking_distance_ratio: Option<f64>,
    /// Largest slip ratio in the window [–].
    pub peak_slip: f64,
    /// Target slip λ* of the ABS [–].
    pub target_slip: Option<f64>,
    /// Largest slip while the ABS is active [–].
    pub abs_peak_slip: Option<f64>,
    /// Mean slip while the ABS is active [–].
    pub abs_mean_slip: Option<f64>,
    /// RMS of λ − λ* while the ABS is active [–].
    pub abs_slip_error_rms: Option<f64>,
    /// RMS of the sprung-mass acceleration (SMA) [m/s²].
    pub sma_rms_m_s2: f64,
    /// RMS of the rattle space (RS) [m].
    pub rs_rms_m: f64,
    /// RMS of the tire deflection (TD) [m].
    pub td_rms_m: f64,
    /// Largest |SMA| [m/s²].
    pub sma_peak_m_s2: f64,
    /// Largest |RS| [m].
    pub rs_peak_m: f64,
    /// Largest |TD| [m].
    pub td_peak_m: f64,
    /// Smallest normal tire load [N].
    pub min_tire_load_n: f64,
    /// Time with the wheel off the ground (F_z = 0) [s].
    pub liftoff_duration_s: f64,
    /// Length of the window [s].
    pub window_duration_s: f64,
    /// Distance covered in the window [m].
    pub window_distance_m: f64,
}

/// Running sums for [`Metrics`].
#[derive(Debug, Clone, Default)]
pub struct Accumulator {
    time: f64,
    sma2: f64,
    rs2: f64,
    td2: f64,
    sma_peak: f64,
    rs_peak: f64,
    td_peak: f64,
    peak_slip: f64,
    min_load: f64,
    liftoff: f64,
    abs_time: f64,
    abs_slip: f64,
    abs_err2: f64,
    abs_peak: f64,
    started: bool,
}

impl Accumulator {
    /// Adds one step of length `dt` with the outputs at its start. `abs_target` is `Some(λ*)`
    /// while the ABS is active.
    #[inline]
    pub fn add(&mut self, dt: f64, o: &Outputs, abs_target: Option<f64>) {
        if !self.started {
            self.started = true;
            self.min_load = f64::INFINITY;
        }
        let v = &o.vertical;
        self.time += dt;
        self.sma2 += v.sprung_accel * v.sprung_accel * dt;
        self.rs2 += v.rattle * v.rattle * dt;
        self.td2 += v.tire_deflection * v.tire_deflection * dt;
        self.sma_peak = self.sma_peak.max(v.sprung_accel.abs());
        self.rs_peak = self.rs_peak.max(v.rattle.abs());
        self.td_peak = self.td_peak.max(v.tire_deflection.abs());
        self.peak_slip = self.peak_slip.max(o.slip);
        self.min_load = self.min_load.min(v.f_z);
        if v.f_z <= 0.0 {
            self.liftoff += dt;
        }
        if let Some(target) = abs_target {
            self.abs_time += dt;
            self.abs_slip += o.slip * dt;
            self.abs_err2 += (o.slip - target).powi(2) * dt;
            self.abs_peak = self.abs_peak.max(o.slip);
        }
    }

    /// The metrics: `v0` the initial speed [m/s], `window_distance` the distance covered in the
    /// window [m], `braking` the completed stop if there was one, `target` the ABS target slip.
    pub fn finish(&self, v0: f64, window_distance: f64, braking: Option<BrakingWindow>, target: Option<f64>) -> Metrics {
        let rms = |s: f64| if self.time > 0.0 { (s / self.time).sqrt() } else { 0.0 };
        let mut m = Metrics {
            initial_speed_m_s: v0,
            peak_slip: self.peak_slip,
            target_slip: target,
            sma_rms_m_s2: rms(self.sma2),
            rs_rms_m: rms(self.rs2),
            td_rms_m: rms(self.td2),
            sma_peak_m_s2: self.sma_peak,
            rs_peak_m: self.rs_peak,
            td_peak_m: self.td_peak,
            min_tire_load_n: if self.started { self.min_load } else { 0.0 },
            liftoff_duration_s: self.liftoff,
            window_duration_s: self.time,
            window_distance_m: window_distance,
            ..Default::default()
        };
        if self.abs_time > 0.0 {
            m.abs_mean_slip = Some(self.abs_slip / self.abs_time);
            m.abs_peak_slip = Some(self.abs_peak);
            m.abs_slip_error_rms = Some((self.abs_err2 / self.abs_time).sqrt());
        }
        if let Some(b) = braking {
            let ideal = ideal_braking_distance(v0, b.v_stop, b.peak_mu, b.slope);
            m.braking_distance_m = Some(b.distance);
            m.braking_duration_s = Some(b.duration);
            m.mean_deceleration_m_s2 = Some((v0 - b.v_stop) / b.duration);
            m.ideal_braking_distance_m = Some(ideal);
            m.braking_distance_ratio = Some(b.distance / ideal);
        }
        m
    }
}

/// A completed stop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BrakingWindow {
    /// Speed at which the stop was declared [m/s].
    pub v_stop: f64,
    /// t_bra [s].
    pub duration: f64,
    /// S_bra [m].
    pub distance: f64,
    /// μ_p of the surface [–].
    pub peak_mu: f64,
    /// Road slope [rad].
    pub slope: f64,
}

/// Distance to slow from `v0` to `v_stop` at the friction limit μ_p on slope α (no drag, no
/// rolling resistance): (v0² − v_stop²) / (2 g (μ_p cos α + sin α)) [m].
pub fn ideal_braking_distance(v0: f64, v_stop: f64, peak_mu: f64, slope: f64) -> f64 {
    (v0 * v0 - v_stop * v_stop) / (2.0 * G * (peak_mu * slope.cos() + slope.sin()))
}

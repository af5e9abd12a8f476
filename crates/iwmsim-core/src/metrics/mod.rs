//! Metrics accumulated on the fly over a run's measurement window (from the brake onset to the
//! stop, or over the cruise), without storing the time series: the vehicle's ([`VehicleMetrics`])
//! and each corner's ([`CornerMetrics`]), and the warnings that flag an implausible result
//! ([`warnings`]).
//!
//! RMS values are `sqrt(Σ y_k² Δt / T)` over the integration steps of the window (every step, not
//! only the recorded samples), with `y` measured from static equilibrium. Braking distance and
//! duration are measured from the brake onset to the instant the speed crosses `v_stop`, found by
//! linear interpolation inside the step that crosses it.

pub mod warnings;

pub use crate::tire::FitRange;
pub use warnings::Warning;

use serde::{Deserialize, Serialize};

use crate::motor::MACHINE_SLOTS;
use crate::plant::{BodyOutputs, BodyState, CornerOutputs};
use crate::units::G;

/// The metrics of one run: the vehicle's and each corner's, in the corners' order. A plant of
/// one corner serialises them as one flat table (a corner's metrics beside the vehicle's, as
/// in `summary.json`); with more corners the corners' follow as a list.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Metrics {
    /// The vehicle's.
    pub vehicle: VehicleMetrics,
    /// Each corner's.
    pub corners: Vec<CornerMetrics>,
}

impl Metrics {
    /// The first corner's metrics (the quarter car's only corner).
    ///
    /// # Panics
    /// Without a corner.
    pub fn corner(&self) -> &CornerMetrics {
        &self.corners[0]
    }
}

impl Serialize for Metrics {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> std::result::Result<S::Ok, S::Error> {
        #[derive(Serialize)]
        struct One<'a> {
            #[serde(flatten)]
            vehicle: &'a VehicleMetrics,
            #[serde(flatten)]
            corner: &'a CornerMetrics,
        }
        #[derive(Serialize)]
        struct Many<'a> {
            #[serde(flatten)]
            vehicle: &'a VehicleMetrics,
            corners: &'a [CornerMetrics],
        }
        match self.corners.as_slice() {
            [corner] => One { vehicle: &self.vehicle, corner }.serialize(serializer),
            corners => Many { vehicle: &self.vehicle, corners }.serialize(serializer),
        }
    }
}

/// Reads what [`Metrics`]'s `Serialize` writes: the flat table of one corner, or the vehicle's
/// with a list of `corners`.
impl<'de> Deserialize<'de> for Metrics {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> std::result::Result<Self, D::Error> {
        #[derive(Deserialize)]
        struct Any {
            #[serde(flatten)]
            vehicle: VehicleMetrics,
            #[serde(default)]
            corners: Option<Vec<CornerMetrics>>,
            #[serde(flatten)]
            corner: Option<CornerMetrics>,
        }
        let Any { vehicle, corners, corner } = Any::deserialize(deserializer)?;
        match (corners, corner) {
            (Some(corners), _) => Ok(Metrics { vehicle, corners }),
            (None, Some(corner)) => Ok(Metrics { vehicle, corners: vec![corner] }),
            (None, None) => Err(serde::de::Error::custom("metrics without a corner's (neither a flat table nor `corners`)")),
        }
    }
}

/// The vehicle's metrics (all SI; `None` where a metric does not apply to the manoeuvre).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct VehicleMetrics {
    /// v0 — speed at the start of the window \[m/s\].
    pub initial_speed_m_s: f64,
    /// S_bra — braking distance, brake onset to v_stop \[m\].
    pub braking_distance_m: Option<f64>,
    /// t_bra — braking duration, brake onset to v_stop \[s\].
    pub braking_duration_s: Option<f64>,
    /// (v0 − v_stop) / t_bra \[m/s²\].
    pub mean_deceleration_m_s2: Option<f64>,
    /// Ideal bound (v0² − v_stop²) / (2 μ_p g cos α + 2 g sin α) with μ_p the surface's peak friction \[m\].
    pub ideal_braking_distance_m: Option<f64>,
    /// S_bra / ideal bound \[–\].
    pub braking_distance_ratio: Option<f64>,
    /// RMS of the sprung-mass acceleration (SMA) \[m/s²\].
    pub sma_rms_m_s2: f64,
    /// Largest |SMA| \[m/s²\].
    pub sma_peak_m_s2: f64,
    /// Length of the window \[s\].
    pub window_duration_s: f64,
    /// Distance covered in the window \[m\].
    pub window_distance_m: f64,
    /// Largest vehicle speed in the window \[m/s\].
    pub peak_speed_m_s: f64,
    /// Smallest vehicle speed in the window \[m/s\].
    pub min_speed_m_s: f64,
    /// Mean vehicle speed over the window \[m/s\].
    pub mean_speed_m_s: f64,
    /// Time from the start of an acceleration to its target speed \[s\].
    pub acceleration_time_s: Option<f64>,
    /// Distance from the start of an acceleration to its target speed \[m\].
    pub acceleration_distance_m: Option<f64>,
    /// (v_target − v0) / acceleration time \[m/s²\].
    pub mean_acceleration_m_s2: Option<f64>,
    /// Bus energy of every machine per distance in a driven window (cruise with the drive,
    /// acceleration) \[Wh/km\].
    pub energy_per_km_wh: Option<f64>,
    /// Largest |θ|, the body's pitch, in the window \[rad\] (a vehicle with axles).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub peak_pitch_rad: Option<f64>,
    /// The pitch at the largest |θ|, signed (nose up positive) \[rad\] (a vehicle with axles).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pitch_at_peak_rad: Option<f64>,
    /// The front axle's share of the brake energy, hydraulic and motor, of every corner \[–\]
    /// (a vehicle with axles that braked).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub front_brake_energy_share: Option<f64>,
    /// The yaw rate at the largest |r| in the window, signed (counter-clockwise positive)
    /// \[rad/s\] (a full vehicle).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub peak_yaw_rate_rad_s: Option<f64>,
    /// The roll at the largest |φ|, signed (left side up positive) \[rad\] (a full vehicle).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub peak_roll_rad: Option<f64>,
    /// Largest |a_y| in the window \[m/s²\] (a full vehicle).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub peak_lateral_accel_m_s2: Option<f64>,
    /// Y at the window's end less Y at its start: how far the centre of mass moved to the left
    /// of the start's heading \[m\] (a full vehicle).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lateral_deviation_m: Option<f64>,
    /// ψ at the window's end less ψ at its start \[rad\] (a full vehicle).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub heading_change_rad: Option<f64>,
}

/// A corner's metrics (all SI; `None` where a metric does not apply to the manoeuvre or the
/// machine: the electrical ones need a machine with electrics).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct CornerMetrics {
    /// Largest slip ratio in the window \[–\].
    pub peak_slip: f64,
    /// Target slip λ* of the ABS \[–\].
    pub target_slip: Option<f64>,
    /// Largest slip while the ABS is active \[–\].
    pub abs_peak_slip: Option<f64>,
    /// Mean slip while the ABS is active \[–\].
    pub abs_mean_slip: Option<f64>,
    /// RMS of λ − λ* while the ABS is active \[–\].
    pub abs_slip_error_rms: Option<f64>,
    /// RMS of the rattle space (RS) \[m\].
    pub rs_rms_m: f64,
    /// RMS of the tire deflection (TD) \[m\].
    pub td_rms_m: f64,
    /// Largest |RS| \[m\].
    pub rs_peak_m: f64,
    /// Largest |TD| \[m\].
    pub td_peak_m: f64,
    /// Smallest normal tire load \[N\].
    pub min_tire_load_n: f64,
    /// Time with the wheel off the ground (F_z = 0) \[s\].
    pub liftoff_duration_s: f64,
    /// RMS of the vertical UEMF F_uv \[N\].
    pub uemf_vertical_rms_n: f64,
    /// Largest |F_uv| \[N\].
    pub uemf_vertical_peak_n: f64,
    /// RMS of the longitudinal UEMF F_ul \[N\].
    pub uemf_longitudinal_rms_n: f64,
    /// Mean of F_ul \[N\].
    pub uemf_longitudinal_mean_n: f64,
    /// Largest |F_ul| \[N\].
    pub uemf_longitudinal_peak_n: f64,
    /// RMS of the vertical eccentricity ε_y in use \[m\].
    pub eps_y_rms_m: f64,
    /// Smallest air gap seen, l_g − max(|ε_x|, |ε_y|) \[m\] (None without a machine with an
    /// air gap).
    pub min_air_gap_m: Option<f64>,
    /// Mean motor torque on the wheel \[N·m\] (negative brakes).
    pub motor_torque_mean_n_m: f64,
    /// Largest phase current \[A\] (None for a machine without electrics).
    pub peak_phase_current_a: Option<f64>,
    /// −∫ T_m ω dt — mechanical energy the motor took from the wheel \[J\].
    pub motor_braking_energy_j: f64,
    /// −∫ Σ U_k i_k dt — electrical energy returned to the DC bus \[J\].
    pub recovered_energy_j: Option<f64>,
    /// ∫ R Σ i_k² dt — copper loss \[J\].
    pub copper_loss_j: Option<f64>,
    /// −∫ T_brake ω dt — energy dissipated by the hydraulic brake \[J\].
    pub hydraulic_brake_energy_j: f64,
    /// ∫ F_ul v dt — work of the longitudinal UEMF on the vehicle \[J\] (the `paper` path; 0 in
    /// `none`): energy no source in the model supplies, positive when it opposes the braking.
    pub uemf_longitudinal_work_j: f64,
    /// ∫ Σ U_k i_k dt — electrical energy drawn from the DC bus \[J\] (negative: returned).
    pub bus_energy_j: Option<f64>,
    /// ∫ T_m ω dt — mechanical work of the motor on the wheel \[J\] (negative when braking).
    pub motor_work_j: f64,
    /// ΔW — change of the magnetic energy stored in the phases over the window \[J\]: the bus
    /// energy is the work, the copper loss and this.
    pub magnetic_energy_change_j: Option<f64>,
    /// η — motor efficiency over the window \[–\]: work over bus energy when driving, energy
    /// returned over work taken when generating (None when the two have opposite signs).
    pub motor_efficiency: Option<f64>,
    /// Largest wheel spin, the traction slip magnitude max(−λ, 0) \[–\].
    pub peak_spin: f64,
    /// Time the drive's demand was at the machine's torque limit in a driven window \[s\].
    pub drive_saturated_s: Option<f64>,
    /// RMS of the motor bearing's dynamic vertical force (spring and damper across the
    /// stator–rotor offset, from static equilibrium) \[N\].
    pub bearing_force_rms_n: f64,
    /// Largest |bearing force| \[N\].
    pub bearing_force_peak_n: f64,
}

/// Energy integrals of a machine over the window (differences of the energy states) \[J\].
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct MotorEnergy {
    /// ∫ Σ U i dt.
    pub electrical: f64,
    /// ∫ R Σ i² dt.
    pub copper: f64,
    /// ∫ T_m ω dt.
    pub mechanical: f64,
    /// W(end) − W(start), the stored magnetic energy.
    pub magnetic: f64,
}

/// Running sums for [`VehicleMetrics`].
#[derive(Debug, Clone, Default)]
pub struct Accumulator {
    time: f64,
    sma2: f64,
    sma_peak: f64,
    started: bool,
    peak_speed: f64,
    min_speed: f64,
    distance_speed: f64,
    peak_pitch: f64,
    peak_yaw_rate: f64,
    peak_roll: f64,
    peak_lateral_accel: f64,
}

impl Accumulator {
    /// The window's time so far \[s\].
    pub fn time(&self) -> f64 {
        self.time
    }

    /// A step of length `dt` with the body's outputs `o` and state `s` at its start: the
    /// window's time, the ride and the speed.
    #[inline]
    pub fn add(&mut self, dt: f64, o: &BodyOutputs, s: &BodyState) {
        if !self.started {
            self.started = true;
            self.min_speed = f64::INFINITY;
        }
        self.time += dt;
        self.sma2 += o.sprung_accel * o.sprung_accel * dt;
        self.sma_peak = self.sma_peak.max(o.sprung_accel.abs());
        self.peak_speed = self.peak_speed.max(s.v);
        self.min_speed = self.min_speed.min(s.v);
        self.distance_speed += s.v * dt;
        if s.theta.abs() > self.peak_pitch.abs() {
            self.peak_pitch = s.theta;
        }
        if s.r.abs() > self.peak_yaw_rate.abs() {
            self.peak_yaw_rate = s.r;
        }
        if s.phi.abs() > self.peak_roll.abs() {
            self.peak_roll = s.phi;
        }
        self.peak_lateral_accel = self.peak_lateral_accel.max(o.lateral_accel.abs());
    }

    /// The pitch of the largest |θ| so far, signed \[rad\].
    pub fn peak_pitch(&self) -> f64 {
        self.peak_pitch
    }

    /// The yaw rate of the largest |r|, the roll of the largest |φ| (both signed) and the
    /// largest |a_y| so far (\[rad/s\], \[rad\], \[m/s²\]).
    pub fn peak_plane(&self) -> (f64, f64, f64) {
        (self.peak_yaw_rate, self.peak_roll, self.peak_lateral_accel)
    }

    /// The vehicle's metrics: `v0` the initial speed \[m/s\], `window_distance` the distance
    /// covered in the window \[m\], `braking` the completed stop if there was one.
    pub fn finish(&self, v0: f64, window_distance: f64, braking: Option<BrakingWindow>) -> VehicleMetrics {
        let rms = |s: f64| if self.time > 0.0 { (s / self.time).sqrt() } else { 0.0 };
        let mut m = VehicleMetrics {
            initial_speed_m_s: v0,
            sma_rms_m_s2: rms(self.sma2),
            sma_peak_m_s2: self.sma_peak,
            window_duration_s: self.time,
            window_distance_m: window_distance,
            peak_speed_m_s: self.peak_speed,
            min_speed_m_s: if self.started { self.min_speed } else { v0 },
            mean_speed_m_s: if self.time > 0.0 { self.distance_speed / self.time } else { v0 },
            ..Default::default()
        };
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

/// How long a window spent outside its tyre's [`FitRange`], and how far it went.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FitTally {
    /// The range.
    pub range: FitRange,
    /// Time with the load outside its range \[s\] (macro steps).
    pub load_s: f64,
    /// Time with the slip outside its range \[s\] (the wheel's steps).
    pub slip_s: f64,
    /// The smallest and the largest load \[N\].
    pub load_seen: (f64, f64),
    /// The smallest and the largest slip λ.
    pub slip_seen: (f64, f64),
    /// Time with the slip angle outside its range \[s\] (macro steps).
    pub slip_angle_s: f64,
    /// The smallest and the largest slip angle \[rad\].
    pub slip_angle_seen: (f64, f64),
}

/// Running sums for [`CornerMetrics`].
#[derive(Debug, Clone, Default)]
pub struct CornerAccumulator {
    fit: Option<FitRange>,
    outside_load: f64,
    outside_slip: f64,
    outside_angle: f64,
    angle_seen: (f64, f64),
    max_load: f64,
    started: bool,
    rs2: f64,
    td2: f64,
    rs_peak: f64,
    td_peak: f64,
    min_load: f64,
    liftoff: f64,
    bearing2: f64,
    bearing_peak: f64,
    uemf_work: f64,
    peak_slip: f64,
    min_slip: f64,
    motor_torque: f64,
    peak_current: f64,
    hydraulic: f64,
    abs_time: f64,
    abs_slip: f64,
    abs_err2: f64,
    abs_peak: f64,
    fuv2: f64,
    fuv_peak: f64,
    ful: f64,
    ful2: f64,
    ful_peak: f64,
    eps_y2: f64,
    eps_peak: f64,
}

impl CornerAccumulator {
    /// An accumulator that also counts the time outside the tyre's fit range `fit`.
    pub fn with_fit(fit: Option<FitRange>) -> Self {
        Self { fit, ..Self::default() }
    }

    /// The time outside the fit range and the extremes, for a tyre that has one.
    pub fn fit_tally(&self) -> Option<FitTally> {
        self.fit.map(|range| FitTally {
            range,
            load_s: self.outside_load,
            slip_s: self.outside_slip,
            load_seen: (if self.started { self.min_load } else { 0.0 }, self.max_load),
            slip_seen: (self.min_slip, self.peak_slip),
            slip_angle_s: self.outside_angle,
            slip_angle_seen: if self.started { self.angle_seen } else { (0.0, 0.0) },
        })
    }

    /// Adds one step of length `dt` with the corner's outputs `o`, its wheel speed `omega`
    /// \[rad/s\] and machine slots `slots`, and the vehicle speed `v` \[m/s\] at its start.
    /// `abs_target` is `Some(λ*)` while the ABS is active. It is [`CornerAccumulator::add_ride`],
    /// [`CornerAccumulator::add_wheel`] and [`CornerAccumulator::add_uemf`] over the same step.
    #[inline]
    pub fn add(&mut self, dt: f64, o: &CornerOutputs, v: f64, omega: f64, slots: &[f64; MACHINE_SLOTS], abs_target: Option<f64>) {
        self.add_ride(dt, o, v);
        let m = &o.motor;
        self.add_wheel(dt, o.slip, o.brake_torque, omega, m.torque, slots, abs_target);
        self.add_uemf(dt, m.f_uv, m.f_ul, m.eps_x, m.eps_y);
    }

    /// The slowly varying part of a step of length `dt` (the ride, the tire load and the work of
    /// F_ul on the vehicle), with the corner's outputs `o` and the vehicle speed `v` \[m/s\] at
    /// its start.
    #[inline]
    pub fn add_ride(&mut self, dt: f64, o: &CornerOutputs, v: f64) {
        if !self.started {
            self.started = true;
            self.min_load = f64::INFINITY;
            self.angle_seen = (f64::INFINITY, f64::NEG_INFINITY);
        }
        let vert = &o.vertical;
        self.rs2 += vert.rattle * vert.rattle * dt;
        self.td2 += vert.tire_deflection * vert.tire_deflection * dt;
        self.rs_peak = self.rs_peak.max(vert.rattle.abs());
        self.td_peak = self.td_peak.max(vert.tire_deflection.abs());
        self.bearing2 += vert.bearing_force * vert.bearing_force * dt;
        self.bearing_peak = self.bearing_peak.max(vert.bearing_force.abs());
        self.min_load = self.min_load.min(vert.f_z);
        if vert.f_z <= 0.0 {
            self.liftoff += dt;
        }
        if let Some(fit) = &self.fit {
            self.max_load = self.max_load.max(vert.f_z);
            if vert.f_z < fit.load.0 || vert.f_z > fit.load.1 {
                self.outside_load += dt;
            }
            let alpha = o.slip_lateral.atan();
            self.angle_seen = (self.angle_seen.0.min(alpha), self.angle_seen.1.max(alpha));
            if alpha < fit.slip_angle.0 || alpha > fit.slip_angle.1 {
                self.outside_angle += dt;
            }
        }
        self.uemf_work += o.f_ul_vehicle * v * dt;
    }

    /// The wheel and machine part of a step of length `dt`: slip λ, hydraulic brake torque on
    /// the wheel \[N·m\], wheel speed ω \[rad/s\], motor torque \[N·m\] and the machine's slots
    /// (the SRM's phase currents \[A\]) at its start; `abs_target` is `Some(λ*)` while the ABS is
    /// active.
    #[inline]
    #[allow(clippy::too_many_arguments)]
    pub fn add_wheel(
        &mut self,
        dt: f64,
        slip: f64,
        brake_torque: f64,
        omega: f64,
        motor_torque: f64,
        currents: &[f64; MACHINE_SLOTS],
        abs_target: Option<f64>,
    ) {
        self.peak_slip = self.peak_slip.max(slip);
        self.min_slip = self.min_slip.min(slip);
        if let Some(fit) = &self.fit
            && (slip < fit.slip.0 || slip > fit.slip.1)
        {
            self.outside_slip += dt;
        }
        self.motor_torque += motor_torque * dt;
        // The phases' largest current by pairs, then the running peak: a maximum ignores the
        // order of its arguments, so this is the running fold's value with a shorter chain.
        let [a, b, c, d, e, f] = *currents;
        self.peak_current = self.peak_current.max(a.max(b).max(c.max(d)).max(e.max(f)));
        self.hydraulic -= brake_torque * omega * dt;
        if let Some(target) = abs_target {
            self.abs_time += dt;
            self.abs_slip += slip * dt;
            self.abs_err2 += (slip - target).powi(2) * dt;
            self.abs_peak = self.abs_peak.max(slip);
        }
    }

    /// The UEMF part of a step of length `dt`: F_uv, F_ul \[N\] and the eccentricities ε_x, ε_y
    /// \[m\] at its start.
    #[inline]
    pub fn add_uemf(&mut self, dt: f64, f_uv: f64, f_ul: f64, eps_x: f64, eps_y: f64) {
        self.fuv2 += f_uv * f_uv * dt;
        self.fuv_peak = self.fuv_peak.max(f_uv.abs());
        self.ful += f_ul * dt;
        self.ful2 += f_ul * f_ul * dt;
        self.ful_peak = self.ful_peak.max(f_ul.abs());
        self.eps_y2 += eps_y * eps_y * dt;
        self.eps_peak = self.eps_peak.max(eps_y.abs().max(eps_x.abs()));
    }

    /// The corner's metrics over a window of `time` \[s\]: `target` the ABS target slip,
    /// `machine` what the machine was (the air gap l_g of one that has one, and its energy
    /// integrals, the electrical ones if it has electrics).
    pub fn finish(&self, time: f64, target: Option<f64>, machine: MachineFacts) -> CornerMetrics {
        let rms = |s: f64| if time > 0.0 { (s / time).sqrt() } else { 0.0 };
        let energy = machine.energy;
        let electrics = machine.electrics;
        let mut m = CornerMetrics {
            peak_slip: self.peak_slip,
            target_slip: target,
            rs_rms_m: rms(self.rs2),
            td_rms_m: rms(self.td2),
            rs_peak_m: self.rs_peak,
            td_peak_m: self.td_peak,
            min_tire_load_n: if self.started { self.min_load } else { 0.0 },
            liftoff_duration_s: self.liftoff,
            uemf_vertical_rms_n: rms(self.fuv2),
            uemf_vertical_peak_n: self.fuv_peak,
            uemf_longitudinal_rms_n: rms(self.ful2),
            uemf_longitudinal_mean_n: if time > 0.0 { self.ful / time } else { 0.0 },
            uemf_longitudinal_peak_n: self.ful_peak,
            eps_y_rms_m: rms(self.eps_y2),
            min_air_gap_m: machine.air_gap.map(|g| g - self.eps_peak),
            motor_torque_mean_n_m: if time > 0.0 { self.motor_torque / time } else { 0.0 },
            peak_phase_current_a: electrics.then_some(self.peak_current),
            motor_braking_energy_j: -energy.mechanical,
            recovered_energy_j: electrics.then_some(-energy.electrical),
            copper_loss_j: electrics.then_some(energy.copper),
            hydraulic_brake_energy_j: self.hydraulic,
            uemf_longitudinal_work_j: self.uemf_work,
            bus_energy_j: electrics.then_some(energy.electrical),
            motor_work_j: energy.mechanical,
            magnetic_energy_change_j: electrics.then_some(energy.magnetic),
            motor_efficiency: if electrics { efficiency(energy) } else { None },
            peak_spin: (-self.min_slip).max(0.0),
            bearing_force_rms_n: rms(self.bearing2),
            bearing_force_peak_n: self.bearing_peak,
            ..Default::default()
        };
        if self.abs_time > 0.0 {
            m.abs_mean_slip = Some(self.abs_slip / self.abs_time);
            m.abs_peak_slip = Some(self.abs_peak);
            m.abs_slip_error_rms = Some((self.abs_err2 / self.abs_time).sqrt());
        }
        m
    }
}

/// What a corner's machine was, for its metrics.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct MachineFacts {
    /// l_g \[m\], for a machine with an air gap.
    pub air_gap: Option<f64>,
    /// Whether the energies' electrical part is modelled (a machine with electrics, or none:
    /// no machine has no bus energy to report, zero). False for the map machine.
    pub electrics: bool,
    /// The energy integrals over the window.
    pub energy: MotorEnergy,
}

/// η over a window (see [`CornerMetrics::motor_efficiency`]).
fn efficiency(e: MotorEnergy) -> Option<f64> {
    if e.mechanical > 0.0 && e.electrical > 0.0 {
        Some(e.mechanical / e.electrical)
    } else if e.mechanical < 0.0 && e.electrical < 0.0 {
        Some(e.electrical / e.mechanical)
    } else {
        None
    }
}

/// A completed stop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BrakingWindow {
    /// Speed at which the stop was declared \[m/s\].
    pub v_stop: f64,
    /// t_bra \[s\].
    pub duration: f64,
    /// S_bra \[m\].
    pub distance: f64,
    /// μ_p of the surface \[–\].
    pub peak_mu: f64,
    /// Road slope \[rad\].
    pub slope: f64,
}

/// Distance to slow from `v0` to `v_stop` at the friction limit μ_p on slope α (no drag, no
/// rolling resistance): (v0² − v_stop²) / (2 g (μ_p cos α + sin α)) \[m\].
pub fn ideal_braking_distance(v0: f64, v_stop: f64, peak_mu: f64, slope: f64) -> f64 {
    (v0 * v0 - v_stop * v_stop) / (2.0 * G * (peak_mu * slope.cos() + slope.sin()))
}

//! Metrics accumulated on the fly over a run's measurement window (from the brake onset to the
//! stop, or over the cruise), without storing the time series.
//!
//! RMS values are `sqrt(Σ y_k² Δt / T)` over the integration steps of the window (every step, not
//! only the recorded samples), with `y` measured from static equilibrium. Braking distance and
//! duration are measured from the brake onset to the instant the speed crosses `v_stop`, found by
//! linear interpolation inside the step that crosses it.

use serde::{Deserialize, Serialize};

use crate::motor::MAX_PHASES;
use crate::units::G;
use crate::vehicle::{Outputs, State};

/// The metrics of one run (all SI; `None` where a metric does not apply to the manoeuvre).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Metrics {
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
    /// RMS of the sprung-mass acceleration (SMA) \[m/s²\].
    pub sma_rms_m_s2: f64,
    /// RMS of the rattle space (RS) \[m\].
    pub rs_rms_m: f64,
    /// RMS of the tire deflection (TD) \[m\].
    pub td_rms_m: f64,
    /// Largest |SMA| \[m/s²\].
    pub sma_peak_m_s2: f64,
    /// Largest |RS| \[m\].
    pub rs_peak_m: f64,
    /// Largest |TD| \[m\].
    pub td_peak_m: f64,
    /// Smallest normal tire load \[N\].
    pub min_tire_load_n: f64,
    /// Time with the wheel off the ground (F_z = 0) \[s\].
    pub liftoff_duration_s: f64,
    /// Length of the window \[s\].
    pub window_duration_s: f64,
    /// Distance covered in the window \[m\].
    pub window_distance_m: f64,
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
    /// Smallest air gap seen, l_g − max(|ε_x|, |ε_y|) \[m\] (None without a motor).
    pub min_air_gap_m: Option<f64>,
    /// Mean motor torque on the wheel \[N·m\] (negative brakes).
    pub motor_torque_mean_n_m: f64,
    /// Largest phase current \[A\].
    pub peak_phase_current_a: f64,
    /// −∫ T_m ω dt — mechanical energy the motor took from the wheel \[J\].
    pub motor_braking_energy_j: f64,
    /// −∫ Σ U_k i_k dt — electrical energy returned to the DC bus \[J\].
    pub recovered_energy_j: f64,
    /// ∫ R Σ i_k² dt — copper loss \[J\].
    pub copper_loss_j: f64,
    /// −∫ T_brake ω dt — energy dissipated by the hydraulic brake \[J\].
    pub hydraulic_brake_energy_j: f64,
    /// Largest vehicle speed in the window \[m/s\].
    pub peak_speed_m_s: f64,
    /// ∫ F_ul v dt — work of the longitudinal UEMF on the vehicle \[J\] (the `paper` path; 0 in
    /// `none`): energy no source in the model supplies, positive when it opposes the braking.
    pub uemf_longitudinal_work_j: f64,
    /// ∫ Σ U_k i_k dt — electrical energy drawn from the DC bus \[J\] (negative: returned).
    pub bus_energy_j: f64,
    /// ∫ T_m ω dt — mechanical work of the motor on the wheel \[J\] (negative when braking).
    pub motor_work_j: f64,
    /// ΔW — change of the magnetic energy stored in the phases over the window \[J\]: the bus
    /// energy is the work, the copper loss and this.
    pub magnetic_energy_change_j: f64,
    /// η — motor efficiency over the window \[–\]: work over bus energy when driving, energy
    /// returned over work taken when generating (None when the two have opposite signs).
    pub motor_efficiency: Option<f64>,
    /// Bus energy per distance in a driven window (cruise with the drive, acceleration) \[Wh/km\].
    pub energy_per_km_wh: Option<f64>,
    /// Largest wheel spin, the traction slip magnitude max(−λ, 0) \[–\].
    pub peak_spin: f64,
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
    /// Time the drive's demand was at the machine's torque limit in a driven window \[s\].
    pub drive_saturated_s: Option<f64>,
    /// RMS of the motor bearing's dynamic vertical force (spring and damper across the
    /// stator–rotor offset, from static equilibrium) \[N\].
    pub bearing_force_rms_n: f64,
    /// Largest |bearing force| \[N\].
    pub bearing_force_peak_n: f64,
}

/// Energy integrals of the motor over the window (differences of the energy states) \[J\].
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
    fuv2: f64,
    fuv_peak: f64,
    ful: f64,
    ful2: f64,
    ful_peak: f64,
    eps_y2: f64,
    eps_peak: f64,
    motor_torque: f64,
    peak_current: f64,
    hydraulic: f64,
    peak_speed: f64,
    min_speed: f64,
    distance_speed: f64,
    uemf_work: f64,
    min_slip: f64,
    bearing2: f64,
    bearing_peak: f64,
}

impl Accumulator {
    /// Adds one step of length `dt` with the outputs at its start. `abs_target` is `Some(λ*)`
    /// while the ABS is active. It is [`Accumulator::add_ride`], [`Accumulator::add_wheel`] and
    /// [`Accumulator::add_uemf`] over the same step.
    #[inline]
    pub fn add(&mut self, dt: f64, o: &Outputs, s: &State, abs_target: Option<f64>) {
        self.add_ride(dt, o, s);
        let m = &o.motor;
        self.add_wheel(dt, o.slip, o.brake_torque, s.omega, m.torque, &s.currents, abs_target);
        self.add_uemf(dt, m.f_uv, m.f_ul, m.eps_x, m.eps_y);
    }

    /// The slowly varying part of a step of length `dt` (the window's time, the ride, the tire
    /// load, the speed and the work of F_ul on the vehicle), with the outputs `o` and state `s`
    /// at its start.
    #[inline]
    pub fn add_ride(&mut self, dt: f64, o: &Outputs, s: &State) {
        if !self.started {
            self.started = true;
            self.min_load = f64::INFINITY;
            self.min_speed = f64::INFINITY;
        }
        let v = &o.vertical;
        self.time += dt;
        self.sma2 += v.sprung_accel * v.sprung_accel * dt;
        self.rs2 += v.rattle * v.rattle * dt;
        self.td2 += v.tire_deflection * v.tire_deflection * dt;
        self.sma_peak = self.sma_peak.max(v.sprung_accel.abs());
        self.rs_peak = self.rs_peak.max(v.rattle.abs());
        self.td_peak = self.td_peak.max(v.tire_deflection.abs());
        self.bearing2 += v.bearing_force * v.bearing_force * dt;
        self.bearing_peak = self.bearing_peak.max(v.bearing_force.abs());
        self.min_load = self.min_load.min(v.f_z);
        if v.f_z <= 0.0 {
            self.liftoff += dt;
        }
        self.peak_speed = self.peak_speed.max(s.v);
        self.min_speed = self.min_speed.min(s.v);
        self.distance_speed += s.v * dt;
        self.uemf_work += o.f_ul_vehicle * s.v * dt;
    }

    /// The wheel and motor part of a step of length `dt`: slip λ, hydraulic brake torque on
    /// the wheel \[N·m\], wheel speed ω \[rad/s\], motor torque \[N·m\] and phase currents \[A\] at
    /// its start; `abs_target` is `Some(λ*)` while the ABS is active.
    #[inline]
    #[allow(clippy::too_many_arguments)]
    pub fn add_wheel(
        &mut self,
        dt: f64,
        slip: f64,
        brake_torque: f64,
        omega: f64,
        motor_torque: f64,
        currents: &[f64; MAX_PHASES],
        abs_target: Option<f64>,
    ) {
        self.peak_slip = self.peak_slip.max(slip);
        self.min_slip = self.min_slip.min(slip);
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

    /// The metrics: `v0` the initial speed \[m/s\], `window_distance` the distance covered in the
    /// window \[m\], `braking` the completed stop if there was one, `target` the ABS target slip.
    /// `air_gap` is the motor's l_g (None without a motor) and `energy` its energy integrals.
    pub fn finish(
        &self,
        v0: f64,
        window_distance: f64,
        braking: Option<BrakingWindow>,
        target: Option<f64>,
        air_gap: Option<f64>,
        energy: MotorEnergy,
    ) -> Metrics {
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
            uemf_vertical_rms_n: rms(self.fuv2),
            uemf_vertical_peak_n: self.fuv_peak,
            uemf_longitudinal_rms_n: rms(self.ful2),
            uemf_longitudinal_mean_n: if self.time > 0.0 { self.ful / self.time } else { 0.0 },
            uemf_longitudinal_peak_n: self.ful_peak,
            eps_y_rms_m: rms(self.eps_y2),
            min_air_gap_m: air_gap.map(|g| g - self.eps_peak),
            motor_torque_mean_n_m: if self.time > 0.0 { self.motor_torque / self.time } else { 0.0 },
            peak_phase_current_a: self.peak_current,
            motor_braking_energy_j: -energy.mechanical,
            recovered_energy_j: -energy.electrical,
            copper_loss_j: energy.copper,
            hydraulic_brake_energy_j: self.hydraulic,
            peak_speed_m_s: self.peak_speed,
            uemf_longitudinal_work_j: self.uemf_work,
            bus_energy_j: energy.electrical,
            motor_work_j: energy.mechanical,
            magnetic_energy_change_j: energy.magnetic,
            motor_efficiency: efficiency(energy),
            peak_spin: (-self.min_slip).max(0.0),
            min_speed_m_s: if self.started { self.min_speed } else { v0 },
            mean_speed_m_s: if self.time > 0.0 { self.distance_speed / self.time } else { v0 },
            bearing_force_rms_n: rms(self.bearing2),
            bearing_force_peak_n: self.bearing_peak,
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

/// η over a window (see [`Metrics::motor_efficiency`]).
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

/// A result that is physically implausible or outside a model's validity, flagged with the
/// outcome (never silently reported).
#[derive(Debug, Clone, PartialEq)]
pub enum Warning {
    /// The vehicle sped up during a braking window.
    AcceleratedUnderBraking {
        /// v0 \[m/s\].
        v0: f64,
        /// The largest speed reached \[m/s\].
        peak_speed: f64,
        /// Mean of F_ul over the window \[N\].
        f_ul_mean: f64,
        /// ∫ F_ul v dt over the window \[J\].
        uemf_work: f64,
    },
    /// The drive could not hold a cruise's speed: its speed loop sat at the machine's torque
    /// limit for a share of the window.
    DriveSaturated {
        /// Time at the limit \[s\].
        saturated_s: f64,
        /// Length of the window \[s\].
        window_s: f64,
        /// The cruise speed \[m/s\].
        target: f64,
        /// The smallest speed in the window \[m/s\].
        min_speed: f64,
    },
    /// In a driven window, the longitudinal UEMF did a sizeable share of the work that moves the
    /// vehicle (the `paper` path, where F_ul is an outside force on the vehicle): the motor's
    /// torque, work and energy per km are then understated by a force no source supplies.
    UemfPropulsion {
        /// ∫ F_ul v dt over the window \[J\].
        uemf_work: f64,
        /// ∫ T_m ω dt over the window \[J\].
        motor_work: f64,
        /// Mean of F_ul over the window \[N\].
        f_ul_mean: f64,
    },
    /// A phase current left the range the magnetics were fitted over.
    CurrentBeyondFit {
        /// The largest phase current \[A\].
        peak_current: f64,
        /// The top of the fitted range \[A\].
        fitted_max: f64,
    },
}

impl Warning {
    /// A short stable code (`accelerated_under_braking`, `current_beyond_fit`, `drive_saturated`,
    /// `uemf_propulsion`).
    pub fn code(&self) -> &'static str {
        match self {
            Warning::AcceleratedUnderBraking { .. } => "accelerated_under_braking",
            Warning::CurrentBeyondFit { .. } => "current_beyond_fit",
            Warning::DriveSaturated { .. } => "drive_saturated",
            Warning::UemfPropulsion { .. } => "uemf_propulsion",
        }
    }
}

impl std::fmt::Display for Warning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self {
            Warning::AcceleratedUnderBraking { v0, peak_speed, f_ul_mean, uemf_work } => write!(
                f,
                "the vehicle accelerated under braking, from {v0:.2} to {peak_speed:.2} m/s: the longitudinal UEMF (mean {f_ul_mean:.0} N) \
                 outweighed the braking force. In the `paper` path F_ul acts on the vehicle as an outside force, and it injected \
                 {uemf_work:.0} J that no source in the model supplies. This is not a physical stop: lower \
                 motor.eccentricity.static_x, or set motor.longitudinal_uemf = \"none\" (F_ul as an internal force)"
            ),
            Warning::DriveSaturated { saturated_s, window_s, target, min_speed } => write!(
                f,
                "the drive was at the machine's torque limit for {saturated_s:.2} of the {window_s:.2} s cruise: the motor cannot \
                 hold {:.1} km/h against this road load (the speed fell to {:.1} km/h), so this is not a cruise at that speed. \
                 Lower the speed or the slope, raise motor.drive.current_max, or use a stronger machine",
                target * 3.6,
                min_speed * 3.6
            ),
            Warning::UemfPropulsion { uemf_work, motor_work, f_ul_mean } => write!(
                f,
                "the longitudinal UEMF (mean {f_ul_mean:.1} N) did {uemf_work:.0} J of work on the vehicle beside the motor's \
                 {motor_work:.0} J: in the `paper` path F_ul is an outside force on the vehicle, so part of the propulsion came \
                 from no source in the model, and the motor torque, efficiency and energy per km understate what the road load \
                 needs. For the drive's energy set motor.longitudinal_uemf = \"none\" (F_ul as an internal force)"
            ),
            Warning::CurrentBeyondFit { peak_current, fitted_max } => write!(
                f,
                "a phase current reached {peak_current:.1} A, past the {fitted_max:.1} A the magnetics were fitted over: the flux \
                 there is the tangent continuation, an extrapolation, so torque and UEMF are uncertain (soft chopping does not \
                 limit a braking current; consider motor.control.mode = \"hard\" or a lower current limit)"
            ),
        }
    }
}

//! The drive: a speed loop or a torque demand, and traction control, turning what the vehicle is
//! asked for into a torque command for the corner's machine (docs/MODEL.md §13). What the
//! machine does with the command (the SRM's chopping, the map machine's lag) is the machine's
//! ([`crate::motor`]); the drive sees only the torque it can give at the speed.
//!
//! ```text
//! cruise:        T* = T_ff + K_P (v* − v) + I,   I ← I + K_I T_s (v* − v)    (anti-windup: I is
//!                held when T* is saturated and the error would drive it further)
//!                T_ff = R_e (f_r F_z0 + ½ ρ C_d A v*² + M g sin α)          (the road load at v*)
//! acceleration:  T* = the manoeuvre's torque (default: the machine's largest)
//! both:          T* clamped to [T_min(v), T_max(v)], the machine's envelope at the speed
//! traction:      T_cmd = min(T*, C),  C ← clamp(C − g(v) [K_P,tc Δe + K_I,tc T_s e], 0, T_max),
//!                e = max(−λ, 0) − λ*_tc                                       (a torque cap)
//! ```

use super::Measurements;

/// What the drive is asked for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DriveDemand {
    /// Hold the speed v* \[m/s\] (cruise).
    Speed(f64),
    /// Deliver a torque \[N·m\] (acceleration: a pedal or torque command).
    Torque(f64),
}

/// The torques a machine can give at a speed \[N·m\]: `max` ≥ 0 motoring, `min` ≤ 0 generating.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TorqueEnvelope {
    /// T_max — the largest motoring torque \[N·m\].
    pub max: f64,
    /// T_min — the largest generating torque, negative \[N·m\].
    pub min: f64,
}

/// The drive's gains (from the scenario's `motor.drive`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DriveGains {
    /// K_P — speed loop proportional gain \[N·m per m/s\].
    pub speed_kp: f64,
    /// K_I — speed loop integral gain \[N·m/s per m/s\].
    pub speed_ki: f64,
    /// T_s — sample period \[s\].
    pub sample_period: f64,
    /// Traction control, if on.
    pub traction: Option<TractionGains>,
}

/// Traction control's gains.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TractionGains {
    /// λ*_tc — the spin it holds \[–\].
    pub target: f64,
    /// K_P,tc \[N·m per unit slip\].
    pub kp: f64,
    /// K_I,tc \[N·m/s per unit slip\].
    pub ki: f64,
    /// v_g — below this speed the gains scale by v / v_g \[m/s\].
    pub rolloff: f64,
}

/// The traction control torque cap (module docs), in incremental form as the slip PID.
#[derive(Debug, Clone, Copy, PartialEq)]
struct TractionControl {
    g: TractionGains,
    cap: f64,
    prev_error: f64,
    started: bool,
}

/// The drive controller (module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct DriveController {
    demand: DriveDemand,
    kp: f64,
    ki: f64,
    ts: f64,
    feedforward: f64,
    integral: f64,
    tc: Option<TractionControl>,
    saturated: bool,
    external: Option<f64>,
}

/// Whether the demand `t` \[N·m\] is at or past the motoring limit, or past the generating limit,
/// of `envelope`.
fn at_a_limit(t: f64, envelope: TorqueEnvelope) -> bool {
    t >= envelope.max || t < envelope.min
}

impl DriveController {
    /// A controller for `demand` with gains `g`, the feed-forward road-load torque
    /// `feedforward` \[N·m\] and the machine's largest torque `torque_max` \[N·m\] (traction
    /// control's cap starts there).
    pub fn new(g: &DriveGains, demand: DriveDemand, feedforward: f64, torque_max: f64) -> Self {
        Self {
            demand,
            kp: g.speed_kp,
            ki: g.speed_ki,
            ts: g.sample_period,
            feedforward,
            integral: 0.0,
            tc: g.traction.map(|g| TractionControl { g, cap: torque_max, prev_error: 0.0, started: false }),
            saturated: false,
            external: None,
        }
    }

    /// What the drive is asked for.
    pub fn demand(&self) -> DriveDemand {
        self.demand
    }

    /// A torque demand from outside \[N·m\] (a co-simulated vehicle controller, a driver model),
    /// replacing the speed loop's or the manoeuvre's from the next sample while set; None hands
    /// back to the drive's own demand. The speed loop's integral tracks the outside demand
    /// meanwhile, so the hand-back is bumpless.
    pub fn set_external_demand(&mut self, torque: Option<f64>) {
        self.external = torque;
    }

    /// The speed loop's integral term \[N·m\].
    pub(crate) fn integral(&self) -> f64 {
        self.integral
    }

    /// Sets the speed loop's integral term \[N·m\] (a vehicle's corners handed back together
    /// share theirs: [`crate::Stepper::set_inputs`]).
    pub(crate) fn set_integral(&mut self, integral: f64) {
        self.integral = integral;
    }

    /// Whether the last sample's demand was past what the machine can give: at or beyond its
    /// largest motoring torque, or beyond its largest generating torque (a speed loop that
    /// cannot hold the speed downhill, the regeneration pinned at its limit).
    pub fn saturated(&self) -> bool {
        self.saturated
    }

    /// The feed-forward road-load torque T_ff \[N·m\].
    pub fn feedforward(&self) -> f64 {
        self.feedforward
    }

    /// One sample with the machine's envelope `envelope` at the measured speed: the torque
    /// command \[N·m\].
    pub fn sample(&mut self, m: &Measurements, envelope: TorqueEnvelope) -> f64 {
        let v = m.v;
        let (t_max, t_min) = (envelope.max, envelope.min);
        let demand = match (self.external, self.demand) {
            (Some(t), demand) => {
                self.saturated = at_a_limit(t, envelope);
                let t = t.clamp(t_min, t_max);
                // Tracking: the integral the speed loop would need to give this command now.
                if let DriveDemand::Speed(target) = demand {
                    let e = target - v;
                    self.integral = t - self.feedforward - self.kp * e;
                }
                t
            }
            (None, DriveDemand::Speed(target)) => {
                let e = target - v;
                let step = self.ki * self.ts * e;
                let raw = self.feedforward + self.kp * e + self.integral + step;
                // Conditional integration: no integration that drives a saturated command further.
                let winds_up = (raw > t_max && e > 0.0) || (raw < t_min && e < 0.0);
                if !winds_up {
                    self.integral += step;
                }
                let t = self.feedforward + self.kp * e + self.integral;
                self.saturated = at_a_limit(t, envelope);
                t.clamp(t_min, t_max)
            }
            (None, DriveDemand::Torque(t)) => {
                self.saturated = at_a_limit(t, envelope);
                t.clamp(t_min, t_max)
            }
        };
        let mut command = demand;
        if let Some(tc) = &mut self.tc {
            let spin = (-m.slip).max(0.0);
            let e = spin - tc.g.target;
            let de = if tc.started { e - tc.prev_error } else { 0.0 };
            let g = if v < tc.g.rolloff { (v / tc.g.rolloff).max(0.0) } else { 1.0 };
            tc.cap = (tc.cap - g * (tc.g.kp * de + tc.g.ki * self.ts * e)).clamp(0.0, t_max);
            tc.prev_error = e;
            tc.started = true;
            if command > tc.cap {
                command = tc.cap;
            }
        }
        command
    }
}

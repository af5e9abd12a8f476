//! Motoring: the SRM driving the wheel (cruise and acceleration), a model beyond the paper,
//! which studies braking only (docs/MODEL.md §13).
//!
//! # Control structure
//!
//! A drive controller samples at `sample_period` (1 kHz by default) and turns a torque demand
//! into a command for the same current chopper that brakes ([`super::CurrentChopper`], 100 kHz):
//!
//! ```text
//! cruise:        T* = T_ff + K_P (v* − v) + I,   I ← I + K_I T_s (v* − v)    (anti-windup: I is
//!                held when T* is saturated and the error would drive it further)
//!                T_ff = R_e (f_r F_z0 + ½ ρ C_d A v*² + M g sin α)          (the road load at v*)
//! acceleration:  T* = the manoeuvre's torque (default: the machine's largest)
//! traction:      T_cmd = min(T*, C),  C ← clamp(C − g(v) [K_P,tc Δe + K_I,tc T_s e], 0, T_max),
//!                e = max(−λ, 0) − λ*_tc                                       (a torque cap)
//! ```
//!
//! `T_cmd ≥ 0` selects the motoring window (θ_on, θ_off) of the angle table at the measured
//! speed (linear in speed, held past its ends), `T_cmd < 0` the generating window of
//! `motor.control` (regeneration, e.g. downhill). The chopping current follows from the
//! machine's static torque curve over the window in use,
//!
//! ```text
//! T̄(i) = (1/α_r) ∫₀^{α_r} Σ_k T(θ_k, i) [θ_k ∈ window] dθ,     i_ref = T̄⁻¹(|T_cmd|)
//! ```
//!
//! (flat-topped currents; tabulated on a grid of currents for each row of the angle table and
//! interpolated like the angles). The speed loop's integral absorbs what the static curve misses
//! (current rise and fall, the single pulse). At high speed the back-EMF outgrows the bus, the
//! current never reaches the band and the chopper leaves both switches on through the window:
//! single-pulse (angle position) operation, with the advance of θ_on in the table.
//!
//! # The default angle table
//!
//! For the paper's 8/6 machine: the window of the largest mean torque at the 23 A chopping
//! current on a 1° grid (θ_on −12…6°, θ_off 16…30°), from the constant-speed motor model
//! ([`crate::analysis::constant_speed_torque`]; `examples/motoring_angles.rs` recomputes it).
//! Other machines take the same electrical angles (scaled by α_r/60°).

use serde::{Deserialize, Serialize};

use super::converter::normalised_window;
use super::{ChoppingParams, Srm, Topology};
use crate::control::{Inputs, Measurements};
use crate::error::{Result, check, invalid};
use crate::units::{deg_to_rad, kmh_to_ms};

/// The default motoring angle table of the 8/6 machine (60° pitch): (speed \[km/h\], θ_on
/// \[deg\], θ_off \[deg\]) (module docs).
pub const PAPER_MOTORING_TABLE: [(f64, f64, f64); 6] =
    [(10.0, 0.0, 29.0), (30.0, -1.0, 28.0), (60.0, -2.0, 26.0), (80.0, -3.0, 25.0), (100.0, -6.0, 24.0), (130.0, -7.0, 22.0)];

/// One row of the motoring angle table.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AnglePoint {
    /// Vehicle speed of the row \[km/h\].
    pub speed_kmh: f64,
    /// θ_on \[deg\], 0° unaligned; negative opens the window before the unaligned position.
    pub theta_on_deg: f64,
    /// θ_off \[deg\].
    pub theta_off_deg: f64,
}

/// How the motor is used outside braking.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MotorMode {
    /// The motor drives the wheel at cruise and holds the speed (default: an in-wheel-motor
    /// vehicle at cruise is driven by its motors, and the UEMF they produce is what a ride study
    /// of one needs).
    #[default]
    Drive,
    /// The motor is de-energised at cruise and the speed is prescribed: the ride alone, as
    /// before the drive existed.
    Idle,
}

impl MotorMode {
    /// Lower-case name, as in a scenario file.
    pub fn as_str(self) -> &'static str {
        match self {
            MotorMode::Drive => "drive",
            MotorMode::Idle => "idle",
        }
    }
}

/// Settings of the drive: angles, current, the speed loop and traction control.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DriveParams {
    /// Motoring windows against speed, in increasing speed (one row: a fixed window). Unset:
    /// the measured table of the 8/6 machine scaled to the machine's pitch (module docs),
    /// filled in when resolved.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub angle_table: Option<Vec<AnglePoint>>,
    /// i_max — the largest phase current of the drive \[A\]: the band's centre is at most
    /// i_max − band, so its upper edge and the chopper's overshoot of one sample stay within it;
    /// it sets the largest torque. Unset: the top of
    /// the magnetics' fitted range (30 A for the paper's machine), filled in when resolved.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub current_max: Option<f64>,
    /// K_P — speed loop proportional gain \[N·m per m/s\]. Tuned, docs/MODEL.md §13 (default: 300).
    pub speed_kp: f64,
    /// K_I — speed loop integral gain \[N·m/s per m/s\]. Tuned (default: 150).
    pub speed_ki: f64,
    /// T_s — sample period of the drive controller \[s\], a whole multiple of simulation.dt
    /// (default: 0.001).
    pub sample_period: f64,
    /// Whether traction control caps the torque when the wheel spins (default: true).
    pub traction_control: bool,
    /// λ*_tc — the spin (traction slip magnitude) traction control holds \[–\]. Unset: the
    /// surface's λ* (as the ABS's), filled in when resolved.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tc_target_slip: Option<f64>,
    /// K_P,tc — traction control proportional gain \[N·m per unit slip\]. Tuned (default: 2000).
    pub tc_kp: f64,
    /// K_I,tc — traction control integral gain \[N·m/s per unit slip\]. Tuned (default: 40000).
    pub tc_ki: f64,
    /// v_g — below this speed the traction control gains scale by v / v_g \[m/s\] (default: 5).
    pub tc_gain_rolloff_speed: f64,
}

impl Default for DriveParams {
    fn default() -> Self {
        Self {
            angle_table: None,
            current_max: None,
            speed_kp: 300.0,
            speed_ki: 150.0,
            sample_period: 1e-3,
            traction_control: true,
            tc_target_slip: None,
            tc_kp: 2000.0,
            tc_ki: 40_000.0,
            tc_gain_rolloff_speed: 5.0,
        }
    }
}

impl DriveParams {
    /// The angle table in use: the given one or the default scaled to `topology`'s pitch.
    pub fn table(&self, topology: &Topology) -> Vec<AnglePoint> {
        self.angle_table.clone().unwrap_or_else(|| {
            let scale = topology.pole_pitch_deg() / 60.0;
            PAPER_MOTORING_TABLE
                .iter()
                .map(|&(speed_kmh, on, off)| AnglePoint { speed_kmh, theta_on_deg: on * scale, theta_off_deg: off * scale })
                .collect()
        })
    }

    /// Validates for a machine of topology `topology`; errors named under `prefix`.
    pub fn validate(&self, prefix: &str, topology: &Topology) -> Result<()> {
        let Self {
            angle_table: _,
            current_max,
            speed_kp,
            speed_ki,
            sample_period,
            traction_control: _,
            tc_target_slip,
            tc_kp,
            tc_ki,
            tc_gain_rolloff_speed,
        } = self;
        let key = |k: &str| format!("{prefix}.{k}");
        for (k, v) in [
            ("speed_kp", speed_kp),
            ("speed_ki", speed_ki),
            ("sample_period", sample_period),
            ("tc_kp", tc_kp),
            ("tc_ki", tc_ki),
            ("tc_gain_rolloff_speed", tc_gain_rolloff_speed),
        ] {
            check(&key(k), *v)?;
        }
        if let Some(i) = current_max {
            check(&key("current_max"), *i)?;
            if *i <= 0.0 {
                return Err(invalid(&key("current_max"), *i, "a positive current in A"));
            }
        }
        if let Some(l) = tc_target_slip {
            check(&key("tc_target_slip"), *l)?;
            if !(*l > 0.0 && *l <= 1.0) {
                return Err(invalid(&key("tc_target_slip"), *l, "a slip in (0, 1]"));
            }
        }
        let table = self.table(topology);
        if table.is_empty() {
            return Err(invalid(&key("angle_table"), "[]", "at least one row {speed_kmh, theta_on_deg, theta_off_deg}"));
        }
        let pitch = topology.pole_pitch_deg();
        let mut prev = f64::NEG_INFINITY;
        for (r, row) in table.iter().enumerate() {
            let rk = |k: &str| format!("{prefix}.angle_table[{r}].{k}");
            for (k, v) in [("speed_kmh", row.speed_kmh), ("theta_on_deg", row.theta_on_deg), ("theta_off_deg", row.theta_off_deg)] {
                if !v.is_finite() {
                    return Err(invalid(&rk(k), v, "a finite number"));
                }
            }
            if !(0.0..=300.0).contains(&row.speed_kmh) {
                return Err(invalid(&rk("speed_kmh"), row.speed_kmh, "a speed in [0, 300] km/h"));
            }
            if row.speed_kmh <= prev {
                return Err(invalid(
                    &rk("speed_kmh"),
                    row.speed_kmh,
                    format!("a speed above the previous row's {prev} km/h (rows in increasing speed)"),
                ));
            }
            prev = row.speed_kmh;
            let (on, off) = (row.theta_on_deg, row.theta_off_deg);
            if !(-0.5 * pitch..0.5 * pitch).contains(&on) {
                return Err(invalid(
                    &rk("theta_on_deg"),
                    on,
                    format!(
                        "an angle in [{}, {}) deg: a motoring window opens within half the {pitch}° pole pitch of the unaligned position (0°)",
                        -0.5 * pitch,
                        0.5 * pitch
                    ),
                ));
            }
            if !(off > on && off <= (on + pitch).min(pitch)) {
                return Err(invalid(
                    &rk("theta_off_deg"),
                    off,
                    format!(
                        "an angle in ({on}, {}] deg (after theta_on_deg, the window at most one {pitch}° pole pitch long)",
                        (on + pitch).min(pitch)
                    ),
                ));
            }
        }
        Ok(())
    }
}

/// Number of currents in each tabulated static torque curve.
const CURVE_POINTS: usize = 49;

/// T̄ — the static mean torque over a pole pitch \[N·m\] with every phase inside the window
/// (θ_on, θ_off) \[rad\] (normalised, [`normalised_window`]) carrying the flat current `i` \[A\]
/// and the others none (module docs): 240 positions of a pitch.
pub fn window_torque(srm: &Srm, window: (f64, f64), i: f64) -> f64 {
    let (on, off) = window;
    let pitch = srm.topology.pole_pitch;
    let n = 240;
    let mut sum = 0.0;
    for j in 0..n {
        let angles = srm.topology.phase_angles((j as f64 + 0.5) * pitch / n as f64);
        for &a in angles.iter().take(srm.topology.phases) {
            if super::converter::in_window(a, on, off, pitch) {
                sum += srm.magnetics.eval(a, i).torque;
            }
        }
    }
    sum / n as f64
}

/// One row of the built angle table: speed, window and its static torque curve.
#[derive(Debug, Clone, PartialEq)]
struct Row {
    speed: f64,
    on_deg: f64,
    off_deg: f64,
    curve: [f64; CURVE_POINTS],
}

/// The torque curve of a window on the current grid (monotone: the largest so far, so the
/// inversion is well defined even where a window's torque dips).
fn curve(srm: &Srm, window_deg: (f64, f64), current_max: f64, sign: f64) -> [f64; CURVE_POINTS] {
    let w = normalised_window((deg_to_rad(window_deg.0), deg_to_rad(window_deg.1)), srm.topology.pole_pitch);
    let mut c = [0.0; CURVE_POINTS];
    let mut best = 0.0f64;
    for (j, cj) in c.iter_mut().enumerate() {
        let i = current_max * j as f64 / (CURVE_POINTS - 1) as f64;
        best = best.max(sign * window_torque(srm, w, i));
        *cj = best;
    }
    c
}

/// The current \[A\] at which a curve on the grid 0..`current_max` reaches `torque` \[N·m\]
/// (linear between grid points; `current_max` past its top).
fn invert(curve: &[f64; CURVE_POINTS], current_max: f64, torque: f64) -> f64 {
    if torque <= 0.0 {
        return 0.0;
    }
    let step = current_max / (CURVE_POINTS - 1) as f64;
    for j in 1..CURVE_POINTS {
        if curve[j] >= torque {
            let (a, b) = (curve[j - 1], curve[j]);
            let frac = if b > a { (torque - a) / (b - a) } else { 1.0 };
            return step * (j as f64 - 1.0 + frac);
        }
    }
    current_max
}

/// What the drive is asked for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DriveDemand {
    /// Hold the speed v* \[m/s\] (cruise).
    Speed(f64),
    /// Deliver a torque \[N·m\] (acceleration: a pedal or torque command).
    Torque(f64),
}

/// The traction control torque cap (module docs), in incremental form as the slip PID.
#[derive(Debug, Clone, Copy, PartialEq)]
struct TractionControl {
    target: f64,
    kp: f64,
    ki: f64,
    rolloff: f64,
    cap: f64,
    prev_error: f64,
    started: bool,
}

/// The drive controller (module docs): a speed loop or a torque demand, traction control, and
/// the chopper command from the static torque curves.
#[derive(Debug, Clone, PartialEq)]
pub struct DriveController {
    demand: DriveDemand,
    kp: f64,
    ki: f64,
    ts: f64,
    feedforward: f64,
    integral: f64,
    current_max: f64,
    rows: Vec<Row>,
    regen_window_deg: (f64, f64),
    regen: [f64; CURVE_POINTS],
    base: ChoppingParams,
    tc: Option<TractionControl>,
    saturated: bool,
    external: Option<f64>,
}

impl DriveController {
    /// A controller for machine `srm` with drive settings `p` (resolved: table, current and
    /// target slip filled in), the braking chopper settings `control` (its generating window,
    /// band and mode), the demand, and the feed-forward road-load torque `feedforward` \[N·m\].
    ///
    /// # Panics
    /// If `p` was not resolved.
    pub fn new(srm: &Srm, p: &DriveParams, control: &ChoppingParams, demand: DriveDemand, feedforward: f64) -> Self {
        // The band's centre at most i_max − band: its upper edge and the chopper's overshoot of
        // one sample stay within i_max.
        let current_max = (p.current_max.expect("a resolved drive current") - control.hysteresis_band).max(0.0);
        let rows = p
            .table(&srm.topology)
            .iter()
            .map(|r| Row {
                speed: kmh_to_ms(r.speed_kmh),
                on_deg: r.theta_on_deg,
                off_deg: r.theta_off_deg,
                curve: curve(srm, (r.theta_on_deg, r.theta_off_deg), current_max, 1.0),
            })
            .collect::<Vec<_>>();
        let regen_window_deg = control.window_deg(&srm.topology);
        let regen = curve(srm, regen_window_deg, current_max, -1.0);
        let torque_max = rows.iter().map(|r| r.curve[CURVE_POINTS - 1]).fold(0.0, f64::max);
        let tc = p.traction_control.then(|| TractionControl {
            target: p.tc_target_slip.expect("a resolved traction control target"),
            kp: p.tc_kp,
            ki: p.tc_ki,
            rolloff: p.tc_gain_rolloff_speed,
            cap: torque_max,
            prev_error: 0.0,
            started: false,
        });
        Self {
            demand,
            kp: p.speed_kp,
            ki: p.speed_ki,
            ts: p.sample_period,
            feedforward,
            integral: 0.0,
            current_max,
            rows,
            regen_window_deg,
            regen,
            base: *control,
            tc,
            saturated: false,
            external: None,
        }
    }

    /// The row weights at speed `v` \[m/s\]: (lower row, upper row, weight of the upper).
    fn rows_at(&self, v: f64) -> (usize, usize, f64) {
        let last = self.rows.len() - 1;
        if v <= self.rows[0].speed {
            return (0, 0, 0.0);
        }
        if v >= self.rows[last].speed {
            return (last, last, 0.0);
        }
        let j = self.rows.iter().position(|r| r.speed > v).unwrap_or(last);
        let (a, b) = (&self.rows[j - 1], &self.rows[j]);
        (j - 1, j, (v - a.speed) / (b.speed - a.speed))
    }

    /// The motoring window (θ_on, θ_off) \[deg\] of the table at speed `v` \[m/s\].
    pub fn window_deg_at(&self, v: f64) -> (f64, f64) {
        let (a, b, w) = self.rows_at(v);
        let (ra, rb) = (&self.rows[a], &self.rows[b]);
        (ra.on_deg + w * (rb.on_deg - ra.on_deg), ra.off_deg + w * (rb.off_deg - ra.off_deg))
    }

    /// T_max — the largest motoring torque of the static curve at speed `v` \[m/s\] \[N·m\].
    pub fn torque_max_at(&self, v: f64) -> f64 {
        let (a, b, w) = self.rows_at(v);
        let (ta, tb) = (self.rows[a].curve[CURVE_POINTS - 1], self.rows[b].curve[CURVE_POINTS - 1]);
        ta + w * (tb - ta)
    }

    /// The largest regenerative torque magnitude of the generating window's static curve \[N·m\].
    pub fn regen_max(&self) -> f64 {
        self.regen[CURVE_POINTS - 1]
    }

    /// The chopping current \[A\] that gives the torque `torque` \[N·m\] at speed `v` \[m/s\] by the
    /// static curves (motoring for `torque ≥ 0`, generating below).
    pub fn current_for(&self, torque: f64, v: f64) -> f64 {
        if torque < 0.0 {
            return invert(&self.regen, self.current_max, -torque);
        }
        let (a, b, w) = self.rows_at(v);
        let ia = invert(&self.rows[a].curve, self.current_max, torque);
        let ib = invert(&self.rows[b].curve, self.current_max, torque);
        ia + w * (ib - ia)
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

    /// Whether the last sample's demand was past what the machine can give (the speed loop
    /// saturated at the torque limit).
    pub fn saturated(&self) -> bool {
        self.saturated
    }

    /// The feed-forward road-load torque T_ff \[N·m\].
    pub fn feedforward(&self) -> f64 {
        self.feedforward
    }

    /// One sample: the torque command into `u.motor_torque_cmd`, and the chopper settings that
    /// realise it (window, current, band).
    pub fn sample(&mut self, m: &Measurements, u: &mut Inputs) -> ChoppingParams {
        let v = m.v;
        let t_max = self.torque_max_at(v);
        let t_min = -self.regen_max();
        let demand = match (self.external, self.demand) {
            (Some(t), demand) => {
                self.saturated = t >= t_max;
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
                self.saturated = t >= t_max;
                t.clamp(t_min, t_max)
            }
            (None, DriveDemand::Torque(t)) => {
                self.saturated = t >= t_max;
                t.clamp(t_min, t_max)
            }
        };
        let mut command = demand;
        if let Some(tc) = &mut self.tc {
            let spin = (-m.slip).max(0.0);
            let e = spin - tc.target;
            let de = if tc.started { e - tc.prev_error } else { 0.0 };
            let g = if v < tc.rolloff { (v / tc.rolloff).max(0.0) } else { 1.0 };
            tc.cap = (tc.cap - g * (tc.kp * de + tc.ki * self.ts * e)).clamp(0.0, t_max);
            tc.prev_error = e;
            tc.started = true;
            if command > tc.cap {
                command = tc.cap;
            }
        }
        u.motor_torque_cmd = command;
        let current = self.current_for(command, v);
        let (on, off) = if command < 0.0 { self.regen_window_deg } else { self.window_deg_at(v) };
        ChoppingParams {
            theta_on_deg: Some(on),
            theta_off_deg: Some(off),
            current_limit: current,
            hysteresis_band: self.base.hysteresis_band.min(current),
            ..self.base
        }
    }
}

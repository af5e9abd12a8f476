//! The SRM motoring (docs/MODEL.md §13), a model beyond the paper, which studies braking only:
//! how the torque command of the drive ([`crate::control::drive`]) becomes a command for the
//! same current chopper that brakes ([`super::CurrentChopper`], 100 kHz).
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
//! single-pulse (angle position) operation, with the advance of θ_on in the table. The same
//! curves give the drive its envelope: the largest motoring torque at the speed and the largest
//! generating torque.
//!
//! # The default angle table
//!
//! For the paper's 8/6 machine: the window of the largest mean torque at the 23 A chopping
//! current on a 1° grid (θ_on −12…6°, θ_off 16…30°), from the constant-speed motor model
//! ([`crate::analysis::constant_speed_torque`]; `examples/motoring_angles.rs` recomputes it).
//! Other machines take the same electrical angles (scaled by α_r/60°).

use serde::{Deserialize, Serialize};

use super::converter::normalised_window;
use super::{ChoppingParams, CurrentChopper, Srm, Topology};
use crate::control::TorqueEnvelope;
use crate::error::Result;
use crate::motor::DriveParams;
use crate::params::invalid;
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

    /// Validates the SRM's part of the drive for a machine of topology `topology` (its angle
    /// table and current); errors named under `prefix`.
    pub fn validate_srm(&self, prefix: &str, topology: &Topology) -> Result<()> {
        let key = |k: &str| format!("{prefix}.{k}");
        if let Some(i) = self.current_max {
            crate::params::check(&key("current_max"), i)?;
            if i <= 0.0 {
                return Err(invalid(&key("current_max"), i, "a positive current in A"));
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

/// The SRM's drive map (module docs): the static torque curves of the angle table's windows and
/// of the generating window, which turn the drive's torque command into a chopper command and
/// give the drive the machine's envelope.
#[derive(Debug, Clone, PartialEq)]
pub struct SrmDrive {
    current_max: f64,
    rows: Vec<Row>,
    regen_window_deg: (f64, f64),
    regen: [f64; CURVE_POINTS],
    base: ChoppingParams,
}

impl SrmDrive {
    /// The map of machine `srm` with drive settings `p` (resolved: table and current filled in)
    /// and the braking chopper settings `control` (its generating window, band and mode).
    ///
    /// # Panics
    /// If `p` was not resolved.
    pub fn new(srm: &Srm, p: &DriveParams, control: &ChoppingParams) -> Self {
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
        Self { current_max, rows, regen_window_deg, regen, base: *control }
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

    /// The largest motoring torque of any row's static curve \[N·m\].
    pub fn torque_max(&self) -> f64 {
        self.rows.iter().map(|r| r.curve[CURVE_POINTS - 1]).fold(0.0, f64::max)
    }

    /// The largest regenerative torque magnitude of the generating window's static curve \[N·m\].
    pub fn regen_max(&self) -> f64 {
        self.regen[CURVE_POINTS - 1]
    }

    /// The envelope at speed `v` \[m/s\]: [`SrmDrive::torque_max_at`] and −[`SrmDrive::regen_max`].
    pub fn envelope(&self, v: f64) -> TorqueEnvelope {
        TorqueEnvelope { max: self.torque_max_at(v), min: -self.regen_max() }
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

    /// The chopper settings that realise the torque command `command` \[N·m\] at speed `v`
    /// \[m/s\] (window, current, band).
    pub fn chopping_for(&self, command: f64, v: f64) -> ChoppingParams {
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

    /// Moves `chopper` to the settings that realise `command` \[N·m\] at speed `v` \[m/s\]
    /// ([`SrmDrive::chopping_for`]), the regenerative cut-off lifted for a motoring command
    /// ([`CurrentChopper::configure`]): the one place a drive command reaches the chopper.
    pub fn command(&self, chopper: &mut CurrentChopper, command: f64, v: f64) {
        chopper.configure(&self.chopping_for(command, v), command >= 0.0);
    }
}

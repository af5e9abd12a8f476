//! The torque-map machine (`motor.kind = "map"`): the torque an in-wheel machine delivers as a
//! table over its speed and its command, reached through a first-order lag, with no electrics.
//! It is the fast machine for vehicle studies: no phase currents to resolve at 100 kHz, so the
//! run can take the wheel's step. `iwmsim srm-map --export-map` writes the table of an SRM from
//! the constant-speed engine of paper Fig. 5 (the study library's `srm_map`).
//!
//! # Model
//!
//! ```text
//! τ Ṫ_m = T*(ω, c) − T_m                         (first-order lag, T_m the torque on the wheel)
//! T*(ω, Brake)      = T_b(ω)  if ω R_e > v_c, else 0       (a braking window)
//! T*(ω, Demand(d))  = T(ω, d)                              (a driven window: the drive's torque command d)
//! ```
//!
//! `T_b(ω)` (`braking_torque_n_m`) and `T(ω, d)` (`torque_n_m`) are tabulated on the speed grid
//! `speeds_rad_s` (and the command grid `demands_n_m`), interpolated linearly (bilinearly) and
//! held past the grid's ends. `T(ω, d)` is what the machine gives in the steady state when the
//! drive asks for `d` at that speed: the torque a real machine's static map and its controller
//! deliver, which may fall short of `d` (at high speed, where the back-EMF limits the current),
//! so the drive's envelope is the table's range at the speed. `v_c` is the regenerative cut-off
//! of a production drive, as the SRM's chopper has. The work `∫ T_m ω dt` is a state; there is
//! no bus, copper loss or UEMF: those need the electrical model (`motor.kind = "srm"`).

use serde::{Deserialize, Serialize};

use super::MotorOutputs;
use crate::control::TorqueEnvelope;
use crate::error::Result;
use crate::params::{check, invalid};

/// The map machine's table and dynamics (scenario `[motor.map]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MapParams {
    /// A TOML file holding this section's tables (the keys below), read by the study library
    /// relative to the scenario file and replaced by the tables it holds when the scenario is
    /// resolved (default: unset: the tables are given here).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub file: Option<String>,
    /// Where the tables come from, free text (e.g. the machine and settings they were
    /// computed from) (default: empty).
    #[serde(skip_serializing_if = "String::is_empty")]
    pub source: String,
    /// ω grid — wheel speeds of the tables \[rad/s\], ≥ 0 and increasing, at least two.
    pub speeds_rad_s: Vec<f64>,
    /// d grid — torque commands of the drive table \[N·m\], increasing, at least two.
    pub demands_n_m: Vec<f64>,
    /// T(ω, d) — the torque delivered for command d at speed ω \[N·m\]: one row per speed, one
    /// column per command.
    pub torque_n_m: Vec<Vec<f64>>,
    /// T_b(ω) — the torque in a braking window at speed ω \[N·m\] (≤ 0 brakes), one per speed.
    pub braking_torque_n_m: Vec<f64>,
    /// τ — time constant of the torque's first-order lag \[s\] (default: 0.002).
    pub time_constant: f64,
    /// v_c — wheel surface speed ω R_e below which the braking torque is off \[m/s\] (default:
    /// 1.5, the SRM chopper's `motor.control.cutoff_speed`).
    pub cutoff_speed: f64,
}

impl Default for MapParams {
    fn default() -> Self {
        Self {
            file: None,
            source: String::new(),
            speeds_rad_s: Vec::new(),
            demands_n_m: Vec::new(),
            torque_n_m: Vec::new(),
            braking_torque_n_m: Vec::new(),
            time_constant: 0.002,
            cutoff_speed: 1.5,
        }
    }
}

/// Checks that `grid` is at least two finite numbers, increasing, each at least `lo`.
fn check_grid(name: &str, grid: &[f64], lo: f64, unit: &str) -> Result<()> {
    if grid.len() < 2 {
        return Err(invalid(name, format!("{grid:?}"), format!("at least two values in {unit}, increasing")));
    }
    for (k, w) in grid.iter().enumerate() {
        if !w.is_finite() || *w < lo {
            return Err(invalid(&format!("{name}[{k}]"), w, format!("a finite number >= {lo} {unit}")));
        }
        if k > 0 && *w <= grid[k - 1] {
            return Err(invalid(&format!("{name}[{k}]"), w, format!("a value above the one before, {} {unit} (increasing)", grid[k - 1])));
        }
    }
    Ok(())
}

impl MapParams {
    /// Validates; errors named under `prefix`.
    pub fn validate(&self, prefix: &str) -> Result<()> {
        let Self { file, source: _, speeds_rad_s, demands_n_m, torque_n_m, braking_torque_n_m, time_constant, cutoff_speed } = self;
        let key = |k: &str| format!("{prefix}.{k}");
        if let Some(f) = file {
            return Err(invalid(
                &key("file"),
                format!("\"{f}\""),
                "a file read by the study library (the iwmsim command, Python, the FMU) when it loads the scenario; the core takes the tables themselves",
            ));
        }
        if speeds_rad_s.is_empty() && torque_n_m.is_empty() {
            return Err(invalid(
                prefix,
                "no table",
                "the tables speeds_rad_s, demands_n_m, torque_n_m and braking_torque_n_m, or motor.map.file naming a file that holds them (iwmsim srm-map --export-map writes one)",
            ));
        }
        check_grid(&key("speeds_rad_s"), speeds_rad_s, 0.0, "rad/s")?;
        check_grid(&key("demands_n_m"), demands_n_m, f64::NEG_INFINITY, "N*m")?;
        if torque_n_m.len() != speeds_rad_s.len() {
            return Err(invalid(
                &key("torque_n_m"),
                format!("{} rows", torque_n_m.len()),
                format!("one row per speed of speeds_rad_s ({} rows)", speeds_rad_s.len()),
            ));
        }
        for (r, row) in torque_n_m.iter().enumerate() {
            if row.len() != demands_n_m.len() {
                return Err(invalid(
                    &format!("{}[{r}]", key("torque_n_m")),
                    format!("{} values", row.len()),
                    format!("one torque in N*m per command of demands_n_m ({} values)", demands_n_m.len()),
                ));
            }
            if let Some((c, t)) = row.iter().enumerate().find(|(_, t)| !t.is_finite()) {
                return Err(invalid(&format!("{}[{r}][{c}]", key("torque_n_m")), t, "a finite torque in N*m"));
            }
        }
        if braking_torque_n_m.len() != speeds_rad_s.len() {
            return Err(invalid(
                &key("braking_torque_n_m"),
                format!("{} values", braking_torque_n_m.len()),
                format!("one torque in N*m per speed of speeds_rad_s ({} values)", speeds_rad_s.len()),
            ));
        }
        if let Some((k, t)) = braking_torque_n_m.iter().enumerate().find(|(_, t)| !t.is_finite()) {
            return Err(invalid(&format!("{}[{k}]", key("braking_torque_n_m")), t, "a finite torque in N*m"));
        }
        check(&key("time_constant"), *time_constant)?;
        check(&key("cutoff_speed"), *cutoff_speed)
    }
}

/// What the map machine is told to do, held over a step.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub enum MapCommand {
    /// No torque (lead-in, outside a window).
    #[default]
    Off,
    /// A braking window: T_b(ω) above the cut-off.
    Brake,
    /// A driven window: the drive's torque command \[N·m\].
    Demand(f64),
}

/// The built map machine (module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct MapMachine {
    speeds: Vec<f64>,
    demands: Vec<f64>,
    /// T(ω, d), row-major (speed-major).
    torque: Vec<f64>,
    braking: Vec<f64>,
    /// τ \[s\].
    pub time_constant: f64,
    /// The cut-off as a wheel speed, v_c / R_e \[rad/s\].
    cutoff_omega: f64,
}

/// The interval of `grid` holding `x` and the weight of its upper end (held past the ends).
#[inline]
fn locate(grid: &[f64], x: f64) -> (usize, f64) {
    let last = grid.len() - 1;
    if x <= grid[0] {
        return (0, 0.0);
    }
    if x >= grid[last] {
        return (last - 1, 1.0);
    }
    let j = grid.partition_point(|g| *g <= x).clamp(1, last);
    (j - 1, (x - grid[j - 1]) / (grid[j] - grid[j - 1]))
}

impl MapMachine {
    /// Builds from validated parameters on a wheel of radius `r_e` \[m\].
    pub fn new(p: &MapParams, r_e: f64) -> Self {
        Self {
            speeds: p.speeds_rad_s.clone(),
            demands: p.demands_n_m.clone(),
            torque: p.torque_n_m.iter().flatten().copied().collect(),
            braking: p.braking_torque_n_m.clone(),
            time_constant: p.time_constant,
            cutoff_omega: p.cutoff_speed / r_e,
        }
    }

    /// T(ω, d) \[N·m\] at wheel speed `omega` \[rad/s\] (|ω|: the table is for forward rolling)
    /// and command `demand` \[N·m\], bilinear.
    pub fn torque_at(&self, omega: f64, demand: f64) -> f64 {
        let (i, wi) = locate(&self.speeds, omega.abs());
        let (j, wj) = locate(&self.demands, demand);
        let n = self.demands.len();
        let at = |r: usize, c: usize| self.torque[r * n + c];
        let lo = at(i, j) + wj * (at(i, j + 1) - at(i, j));
        let hi = at(i + 1, j) + wj * (at(i + 1, j + 1) - at(i + 1, j));
        lo + wi * (hi - lo)
    }

    /// T_b(ω) \[N·m\] at wheel speed `omega` \[rad/s\] (zero at or below the cut-off).
    pub fn braking_at(&self, omega: f64) -> f64 {
        if omega <= self.cutoff_omega {
            return 0.0;
        }
        let (i, w) = locate(&self.speeds, omega);
        self.braking[i] + w * (self.braking[i + 1] - self.braking[i])
    }

    /// T* — the torque the lag approaches under `command` at wheel speed `omega` \[rad/s\].
    #[inline]
    pub fn target(&self, omega: f64, command: MapCommand) -> f64 {
        match command {
            MapCommand::Off => 0.0,
            MapCommand::Brake => self.braking_at(omega),
            MapCommand::Demand(d) => self.torque_at(omega, d),
        }
    }

    /// The drive's envelope at wheel speed `omega` \[rad/s\]: the largest and the smallest torque
    /// of the table at that speed.
    pub fn envelope(&self, omega: f64) -> TorqueEnvelope {
        let row = |d: f64| self.torque_at(omega, d);
        let values = self.demands.iter().map(|&d| row(d));
        let (max, min) = values.fold((f64::NEG_INFINITY, f64::INFINITY), |(a, b), t| (a.max(t), b.min(t)));
        TorqueEnvelope { max: max.max(0.0), min: min.min(0.0) }
    }

    /// The largest torque anywhere in the table \[N·m\] (traction control's first cap).
    pub fn torque_max(&self) -> f64 {
        self.torque.iter().copied().fold(0.0, f64::max)
    }

    /// The lag's rate and the outputs at torque state `torque` \[N·m\], wheel speed `omega`
    /// \[rad/s\] and `command`: Ṫ_m into `d_torque`. Inlined: a machine's outputs returned
    /// from a call would keep the compiler from dropping the SRM's unused outputs in the
    /// enum's other arm (docs/PERFORMANCE.md).
    #[inline(always)]
    pub fn derivative(&self, torque: f64, omega: f64, command: MapCommand, d_torque: &mut f64) -> MotorOutputs {
        *d_torque = (self.target(omega, command) - torque) / self.time_constant;
        MotorOutputs { torque, power_mechanical: torque * omega, ..MotorOutputs::default() }
    }

    /// The torque after a step `dt` \[s\] from `torque` towards the target `target` held over the
    /// step: the lag's exact solution `T* + (T − T*) e^{−dt/τ}` (stable at any step).
    #[inline]
    pub fn advance(&self, torque: f64, target: f64, dt: f64) -> f64 {
        target + (torque - target) * (-dt / self.time_constant).exp()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 3 × 3 table: T(ω, d) = 2 d + ω / 10 on ω ∈ {0, 10, 30}, d ∈ {−10, 0, 20} (bilinear
    /// interpolation reproduces a function linear in each variable exactly), and the braking
    /// torque −(5 + ω).
    fn machine() -> MapMachine {
        let speeds = vec![0.0, 10.0, 30.0];
        let demands = vec![-10.0, 0.0, 20.0];
        let p = MapParams {
            torque_n_m: speeds.iter().map(|w| demands.iter().map(|d| 2.0 * d + w / 10.0).collect()).collect(),
            braking_torque_n_m: speeds.iter().map(|w| -(5.0 + w)).collect(),
            speeds_rad_s: speeds,
            demands_n_m: demands,
            time_constant: 0.004,
            cutoff_speed: 1.0,
            ..MapParams::default()
        };
        p.validate("motor.map").unwrap();
        MapMachine::new(&p, 0.5)
    }

    #[test]
    fn the_table_is_interpolated_bilinearly_and_held_past_its_ends() {
        let m = machine();
        for (w, d) in [(0.0, -10.0), (10.0, 0.0), (30.0, 20.0), (4.0, 7.5), (25.0, -3.0), (12.5, 19.0)] {
            assert!((m.torque_at(w, d) - (2.0 * d + w / 10.0)).abs() < 1e-12, "({w}, {d})");
        }
        // Held: past the top speed and the top command; the table is for forward rolling (|ω|).
        assert_eq!(m.torque_at(50.0, 40.0), m.torque_at(30.0, 20.0));
        assert_eq!(m.torque_at(-4.0, 7.5), m.torque_at(4.0, 7.5));
        assert_eq!(m.torque_at(4.0, -50.0), m.torque_at(4.0, -10.0));
        let e = m.envelope(10.0);
        assert!((e.max - 41.0).abs() < 1e-12 && (e.min + 19.0).abs() < 1e-12, "{e:?}");
    }

    /// The braking torque is off at or below the cut-off ω_c = v_c / R_e = 2 rad/s, linear above.
    #[test]
    fn the_braking_torque_is_off_below_the_cut_off() {
        let m = machine();
        assert_eq!(m.braking_at(2.0), 0.0);
        assert_eq!(m.braking_at(1.0), 0.0);
        assert!((m.braking_at(2.0 + 1e-9) + 7.0).abs() < 1e-8);
        assert!((m.braking_at(20.0) + 25.0).abs() < 1e-12);
        assert_eq!(m.target(20.0, MapCommand::Off), 0.0);
        assert_eq!(m.target(20.0, MapCommand::Brake), m.braking_at(20.0));
        assert_eq!(m.target(20.0, MapCommand::Demand(5.0)), m.torque_at(20.0, 5.0));
    }

    /// The lag's update is its exact solution: two half steps are one whole (to rounding), and
    /// over a vanishing step it moves at the derivative's rate (T* − T) / τ.
    #[test]
    fn the_lag_is_advanced_by_its_exact_solution() {
        let m = machine();
        let (t0, target, h) = (3.0, -12.0, 0.003);
        let whole = m.advance(t0, target, h);
        let halves = m.advance(m.advance(t0, target, h / 2.0), target, h / 2.0);
        assert!((whole - halves).abs() < 1e-13, "{whole} {halves}");
        assert!((whole - (target + (t0 - target) * (-h / 0.004f64).exp())).abs() < 1e-14);
        let mut rate = 0.0;
        let out = m.derivative(t0, 10.0, MapCommand::Demand(-6.5), &mut rate);
        assert_eq!(out.torque, t0);
        assert_eq!(out.power_mechanical, t0 * 10.0);
        let eps = 1e-8;
        assert!(((m.advance(t0, target, eps) - t0) / eps - rate).abs() < 1e-4 * rate.abs(), "{rate}");
    }

    #[test]
    fn a_bad_table_is_refused_by_name() {
        let mut p = MapParams {
            speeds_rad_s: vec![0.0, 10.0, 10.0],
            demands_n_m: vec![0.0, 1.0],
            torque_n_m: vec![vec![0.0, 1.0]; 3],
            braking_torque_n_m: vec![0.0; 3],
            ..MapParams::default()
        };
        let e = p.validate("motor.map").unwrap_err().to_string();
        assert!(e.contains("motor.map.speeds_rad_s[2]") && e.contains("increasing"), "{e}");
        p.speeds_rad_s[2] = 20.0;
        p.torque_n_m[1] = vec![0.0];
        let e = p.validate("motor.map").unwrap_err().to_string();
        assert!(e.contains("motor.map.torque_n_m[1]") && e.contains("2 values"), "{e}");
        p.torque_n_m[1] = vec![0.0, f64::NAN];
        let e = p.validate("motor.map").unwrap_err().to_string();
        assert!(e.contains("motor.map.torque_n_m[1][1]"), "{e}");
        let e = MapParams::default().validate("motor.map").unwrap_err().to_string();
        assert!(e.contains("--export-map"), "{e}");
    }
}

//! The time-series channels: one metadata table (name, unit, meaning, FMI variability,
//! accessor) that feeds the CSV header and its values, the stepping API's outputs by name and
//! the bindings, so a header can never disagree with its column.

use crate::motor::MAX_PHASES;
use crate::sim::Sample;
use crate::suspension::{DvasState, Structure, TraditionalState};

/// How a channel varies in time, as an FMI 2.0 `variability` (every channel has causality
/// `output`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variability {
    /// Changes continuously (a state or a function of the states).
    Continuous,
    /// Changes only at controller sample instants (a held input).
    Discrete,
}

/// One column of the time series.
#[derive(Debug, Clone, Copy)]
pub struct Column {
    /// Column name.
    pub name: &'static str,
    /// SI unit (ASCII).
    pub unit: &'static str,
    /// Meaning.
    pub description: &'static str,
    /// FMI variability.
    pub variability: Variability,
    get: Get,
}

#[derive(Debug, Clone, Copy)]
enum Get {
    Fixed(fn(&Sample) -> f64),
    Vertical(usize),
}

impl Column {
    /// The column's value in `s`.
    #[inline]
    pub fn value(&self, s: &Sample) -> f64 {
        match self.get {
            Get::Fixed(f) => f(s),
            Get::Vertical(i) => s.state.vertical[i],
        }
    }

    /// `name [unit]`, as written in the CSV header.
    pub fn header(&self) -> String {
        format!("{} [{}]", self.name, self.unit)
    }
}

const fn c(name: &'static str, unit: &'static str, description: &'static str, f: fn(&Sample) -> f64) -> Column {
    Column { name, unit, description, variability: Variability::Continuous, get: Get::Fixed(f) }
}

const fn held(name: &'static str, unit: &'static str, description: &'static str, f: fn(&Sample) -> f64) -> Column {
    Column { name, unit, description, variability: Variability::Discrete, get: Get::Fixed(f) }
}

const FIXED_HEAD: &[Column] = &[
    c("t", "s", "time, 0 at the brake onset", |s| s.t),
    c("x", "m", "distance from the start of the run", |s| s.state.x),
    c("v", "m/s", "vehicle speed", |s| s.state.v),
    c("omega", "rad/s", "wheel angular speed", |s| s.state.omega),
    c("theta", "rad", "wheel angle", |s| s.state.theta),
    c("slip", "-", "slip ratio", |s| s.outputs.slip),
    c("mu", "-", "friction coefficient in use", |s| s.outputs.mu),
    c("f_x", "N", "longitudinal tire force, forward positive", |s| s.outputs.f_x),
    c("f_z", "N", "normal tire load", |s| s.outputs.vertical.f_z),
    c("f_roll", "N", "rolling resistance", |s| s.outputs.f_roll),
    c("f_air", "N", "air drag", |s| s.outputs.f_air),
    c("accel", "m/s^2", "longitudinal acceleration", |s| s.outputs.accel),
    held("brake_torque_cmd", "N*m", "commanded hydraulic brake torque (signed, <= 0 brakes), held between samples", |s| {
        s.inputs.brake_torque_cmd
    }),
    c("brake_torque_hyd", "N*m", "hydraulic actuator torque T_hyd (signed, <= 0 brakes)", |s| s.state.hydraulic_torque),
    c("brake_torque", "N*m", "brake torque acting on the wheel", |s| s.outputs.brake_torque),
    c("motor_torque", "N*m", "SRM torque on the wheel (negative brakes)", |s| s.outputs.motor.torque),
    c("wheel_torque", "N*m", "total torque on the wheel", |s| s.outputs.wheel_torque),
    c("road_z", "m", "road height under the tire", |s| s.outputs.road_z),
];

const FIXED_TAIL: &[Column] = &[
    c("sma", "m/s^2", "sprung-mass acceleration", |s| s.outputs.vertical.sprung_accel),
    c("rs", "m", "rattle space (suspension deflection)", |s| s.outputs.vertical.rattle),
    c("td", "m", "tire deflection", |s| s.outputs.vertical.tire_deflection),
    c("eps_y", "m", "vertical air-gap eccentricity in use (static + z_stator - z_rotor)", |s| s.outputs.motor.eps_y),
    c("eps_x", "m", "longitudinal air-gap eccentricity in use", |s| s.outputs.motor.eps_x),
    c("f_uv", "N", "vertical UEMF (+ on the rotor, - on the stator)", |s| s.outputs.motor.f_uv),
    c("f_ul", "N", "longitudinal UEMF", |s| s.outputs.motor.f_ul),
];

/// The phase currents i_1..i_6 and voltages u_1..u_6; a run has its machine's phase count of each.
const PHASE_CURRENTS: [Column; MAX_PHASES] = [
    c("i_1", "A", "phase 1 current", |s| s.state.currents[0]),
    c("i_2", "A", "phase 2 current", |s| s.state.currents[1]),
    c("i_3", "A", "phase 3 current", |s| s.state.currents[2]),
    c("i_4", "A", "phase 4 current", |s| s.state.currents[3]),
    c("i_5", "A", "phase 5 current", |s| s.state.currents[4]),
    c("i_6", "A", "phase 6 current", |s| s.state.currents[5]),
];
const PHASE_VOLTAGES: [Column; MAX_PHASES] = [
    c("u_1", "V", "phase 1 voltage", |s| s.outputs.motor.phase_voltage[0]),
    c("u_2", "V", "phase 2 voltage", |s| s.outputs.motor.phase_voltage[1]),
    c("u_3", "V", "phase 3 voltage", |s| s.outputs.motor.phase_voltage[2]),
    c("u_4", "V", "phase 4 voltage", |s| s.outputs.motor.phase_voltage[3]),
    c("u_5", "V", "phase 5 voltage", |s| s.outputs.motor.phase_voltage[4]),
    c("u_6", "V", "phase 6 voltage", |s| s.outputs.motor.phase_voltage[5]),
];

const FIXED_END: &[Column] = &[
    c("p_electrical", "W", "electrical power drawn from the DC bus (negative: recovered)", |s| s.outputs.motor.power_electrical),
    c("p_mechanical", "W", "motor mechanical power on the wheel (negative when braking)", |s| s.outputs.motor.power_mechanical),
    c("energy_recovered", "J", "electrical energy returned to the bus since the start of the run", |s| -s.state.energy_electrical),
    held("motor_torque_cmd", "N*m", "the drive's motor torque command (0 outside a driven window), held between samples", |s| {
        s.inputs.motor_torque_cmd
    }),
    c(
        "bearing_force",
        "N",
        "the motor bearing's dynamic force on the rotor, upward positive (spring and damper across the stator-rotor offset, from static equilibrium)",
        |s| s.outputs.vertical.bearing_force,
    ),
];

/// Every column for a run of the given structure and motor phase count (the 8/6 machine's 4),
/// in CSV order.
pub fn columns(structure: Structure, phases: usize) -> Vec<Column> {
    let vars = match structure {
        Structure::Traditional => &TraditionalState::VARS[..],
        Structure::Dvas => &DvasState::VARS[..],
    };
    let mut cols = FIXED_HEAD.to_vec();
    cols.extend(vars.iter().enumerate().map(|(slot, v)| Column {
        name: v.name,
        unit: v.unit,
        description: v.description,
        variability: Variability::Continuous,
        get: Get::Vertical(slot),
    }));
    cols.extend_from_slice(FIXED_TAIL);
    let phases = phases.min(MAX_PHASES);
    cols.extend_from_slice(&PHASE_CURRENTS[..phases]);
    cols.extend_from_slice(&PHASE_VOLTAGES[..phases]);
    cols.extend_from_slice(FIXED_END);
    cols
}

//! The time series: a recorded sample ([`Sample`]: the body's and each corner's state, outputs
//! and held inputs) and its channels: one metadata table (name, unit, meaning, FMI variability,
//! accessor) that feeds the CSV header and its values, the stepping API's outputs by name and
//! the bindings, so a header can never disagree with its column.

use crate::motor::MACHINE_SLOTS;
use crate::plant::{BodyOutputs, BodyState, CornerOutputs, CornerState, Inputs, PlantOutputs, PlantState};
use crate::suspension::{DvasState, Structure, TraditionalState};

/// One corner of a recorded sample: its state, the outputs of the same evaluation and its held
/// inputs.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct CornerSample {
    /// State.
    pub state: CornerState,
    /// Outputs.
    pub outputs: CornerOutputs,
    /// Held inputs.
    pub inputs: Inputs,
}

/// One recorded sample: the time, the body's state and outputs, and each corner's.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Sample {
    /// t \[s\].
    pub t: f64,
    /// The body's state.
    pub body: BodyState,
    /// The body's outputs.
    pub body_outputs: BodyOutputs,
    /// Each corner's, in the corners' order.
    pub corners: Vec<CornerSample>,
}

impl Sample {
    /// The sample of state `s` with outputs `o` of the same evaluation and held inputs `u` at
    /// time `t` \[s\].
    pub(crate) fn of<const N: usize>(t: f64, s: &PlantState<N>, o: &PlantOutputs<N>, u: &[Inputs; N]) -> Self {
        Self {
            t,
            body: s.body,
            body_outputs: o.body,
            corners: (0..N).map(|c| CornerSample { state: s.corners[c], outputs: o.corners[c], inputs: u[c] }).collect(),
        }
    }

    /// The first corner's (the quarter car's only corner).
    ///
    /// # Panics
    /// Without a corner.
    pub fn corner(&self) -> &CornerSample {
        &self.corners[0]
    }
}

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
    /// A vertical slot of the first corner.
    Vertical(usize),
}

impl Column {
    /// The column's value in `s`.
    #[inline]
    pub fn value(&self, s: &Sample) -> f64 {
        match self.get {
            Get::Fixed(f) => f(s),
            Get::Vertical(i) => s.corners[0].state.vertical[i],
        }
    }

    /// `name [unit]`, as written in the CSV header.
    pub fn header(&self) -> String {
        format!("{} [{}]", self.name, self.unit)
    }
}

/// The first corner of a sample (the quarter car's only one).
#[inline(always)]
fn c0(s: &Sample) -> &CornerSample {
    &s.corners[0]
}

const fn c(name: &'static str, unit: &'static str, description: &'static str, f: fn(&Sample) -> f64) -> Column {
    Column { name, unit, description, variability: Variability::Continuous, get: Get::Fixed(f) }
}

const fn held(name: &'static str, unit: &'static str, description: &'static str, f: fn(&Sample) -> f64) -> Column {
    Column { name, unit, description, variability: Variability::Discrete, get: Get::Fixed(f) }
}

const FIXED_HEAD: &[Column] = &[
    c("t", "s", "time, 0 at the brake onset", |s| s.t),
    c("x", "m", "distance from the start of the run", |s| s.body.x),
    c("v", "m/s", "vehicle speed", |s| s.body.v),
    c("omega", "rad/s", "wheel angular speed", |s| c0(s).state.omega),
    c("theta", "rad", "wheel angle", |s| c0(s).state.theta),
    c("slip", "-", "slip ratio", |s| c0(s).outputs.slip),
    c("mu", "-", "friction coefficient in use", |s| c0(s).outputs.mu),
    c("f_x", "N", "longitudinal tire force, forward positive", |s| c0(s).outputs.f_x),
    c("f_z", "N", "normal tire load", |s| c0(s).outputs.vertical.f_z),
    c("f_roll", "N", "rolling resistance", |s| c0(s).outputs.f_roll),
    c("f_air", "N", "air drag", |s| s.body_outputs.f_air),
    c("accel", "m/s^2", "longitudinal acceleration", |s| s.body_outputs.accel),
    held("brake_torque_cmd", "N*m", "commanded hydraulic brake torque (signed, <= 0 brakes), held between samples", |s| {
        c0(s).inputs.brake_torque_cmd
    }),
    c("brake_torque_hyd", "N*m", "hydraulic actuator torque T_hyd (signed, <= 0 brakes)", |s| c0(s).state.hydraulic_torque),
    c("brake_torque", "N*m", "brake torque acting on the wheel", |s| c0(s).outputs.brake_torque),
    c("motor_torque", "N*m", "SRM torque on the wheel (negative brakes)", |s| c0(s).outputs.motor.torque),
    c("wheel_torque", "N*m", "total torque on the wheel", |s| c0(s).outputs.wheel_torque),
    c("road_z", "m", "road height under the tire", |s| c0(s).outputs.road_z),
];

const FIXED_TAIL: &[Column] = &[
    c("sma", "m/s^2", "sprung-mass acceleration", |s| s.body_outputs.sprung_accel),
    c("rs", "m", "rattle space (suspension deflection)", |s| c0(s).outputs.vertical.rattle),
    c("td", "m", "tire deflection", |s| c0(s).outputs.vertical.tire_deflection),
    c("eps_y", "m", "vertical air-gap eccentricity in use (static + z_stator - z_rotor)", |s| c0(s).outputs.motor.eps_y),
    c("eps_x", "m", "longitudinal air-gap eccentricity in use", |s| c0(s).outputs.motor.eps_x),
    c("f_uv", "N", "vertical UEMF (+ on the rotor, - on the stator)", |s| c0(s).outputs.motor.f_uv),
    c("f_ul", "N", "longitudinal UEMF", |s| c0(s).outputs.motor.f_ul),
];

/// The phase currents i_1..i_6 and voltages u_1..u_6; a run has its machine's phase count of each.
const PHASE_CURRENTS: [Column; MACHINE_SLOTS] = [
    c("i_1", "A", "phase 1 current", |s| c0(s).state.machine[0]),
    c("i_2", "A", "phase 2 current", |s| c0(s).state.machine[1]),
    c("i_3", "A", "phase 3 current", |s| c0(s).state.machine[2]),
    c("i_4", "A", "phase 4 current", |s| c0(s).state.machine[3]),
    c("i_5", "A", "phase 5 current", |s| c0(s).state.machine[4]),
    c("i_6", "A", "phase 6 current", |s| c0(s).state.machine[5]),
];
const PHASE_VOLTAGES: [Column; MACHINE_SLOTS] = [
    c("u_1", "V", "phase 1 voltage", |s| c0(s).outputs.motor.phase_voltage[0]),
    c("u_2", "V", "phase 2 voltage", |s| c0(s).outputs.motor.phase_voltage[1]),
    c("u_3", "V", "phase 3 voltage", |s| c0(s).outputs.motor.phase_voltage[2]),
    c("u_4", "V", "phase 4 voltage", |s| c0(s).outputs.motor.phase_voltage[3]),
    c("u_5", "V", "phase 5 voltage", |s| c0(s).outputs.motor.phase_voltage[4]),
    c("u_6", "V", "phase 6 voltage", |s| c0(s).outputs.motor.phase_voltage[5]),
];

const FIXED_END: &[Column] = &[
    c("p_electrical", "W", "electrical power drawn from the DC bus (negative: recovered)", |s| c0(s).outputs.motor.power_electrical),
    c("p_mechanical", "W", "motor mechanical power on the wheel (negative when braking)", |s| c0(s).outputs.motor.power_mechanical),
    c("energy_recovered", "J", "electrical energy returned to the bus since the start of the run", |s| -c0(s).state.energy_electrical),
    held("motor_torque_cmd", "N*m", "the drive's motor torque command (0 outside a driven window), held between samples", |s| {
        c0(s).inputs.motor_torque_cmd
    }),
    c(
        "bearing_force",
        "N",
        "the motor bearing's dynamic force on the rotor, upward positive (spring and damper across the stator-rotor offset, from static equilibrium)",
        |s| c0(s).outputs.vertical.bearing_force,
    ),
];

/// Every column for a run of the given structure and machine phase count (the 8/6 machine's 4;
/// 0 for a machine without phases), in CSV order.
pub fn columns(structure: Structure, phases: usize) -> Vec<Column> {
    // The quarter car's vertical states in the order of its slots: the body's heave, then the
    // corner's (their slots in the corner's state).
    let vertical = |v: crate::suspension::StateVar, get: Get| Column {
        name: v.name,
        unit: v.unit,
        description: v.description,
        variability: Variability::Continuous,
        get,
    };
    let body_z = |s: &Sample| s.body.z;
    let body_vz = |s: &Sample| s.body.vz;
    let vars: Vec<Column> = match structure {
        Structure::Traditional => {
            let v = TraditionalState::VARS;
            vec![
                vertical(v[0], Get::Fixed(body_z)),
                vertical(v[1], Get::Vertical(0)),
                vertical(v[2], Get::Vertical(1)),
                vertical(v[3], Get::Fixed(body_vz)),
                vertical(v[4], Get::Vertical(2)),
                vertical(v[5], Get::Vertical(3)),
            ]
        }
        Structure::Dvas => {
            let v = DvasState::VARS;
            vec![
                vertical(v[0], Get::Fixed(body_z)),
                vertical(v[1], Get::Vertical(0)),
                vertical(v[2], Get::Vertical(1)),
                vertical(v[3], Get::Vertical(2)),
                vertical(v[4], Get::Fixed(body_vz)),
                vertical(v[5], Get::Vertical(3)),
                vertical(v[6], Get::Vertical(4)),
                vertical(v[7], Get::Vertical(5)),
            ]
        }
    };
    let mut cols = FIXED_HEAD.to_vec();
    cols.extend(vars);
    cols.extend_from_slice(FIXED_TAIL);
    let phases = phases.min(MACHINE_SLOTS);
    cols.extend_from_slice(&PHASE_CURRENTS[..phases]);
    cols.extend_from_slice(&PHASE_VOLTAGES[..phases]);
    cols.extend_from_slice(FIXED_END);
    cols
}

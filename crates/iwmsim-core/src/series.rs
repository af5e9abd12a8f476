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
    /// Column name (a vehicle's corner channels end in their corner's suffix: `slip_f`,
    /// `slip_r`).
    pub name: &'static str,
    /// SI unit (ASCII).
    pub unit: &'static str,
    /// Meaning.
    pub description: &'static str,
    /// FMI variability.
    pub variability: Variability,
    get: Get,
    /// The corner a corner channel reads.
    corner: usize,
}

#[derive(Debug, Clone, Copy)]
enum Get {
    /// A quantity of the body (or the time).
    Body(fn(&Sample) -> f64),
    /// A quantity of the column's corner.
    Corner(fn(&CornerSample) -> f64),
    /// A vertical slot of the column's corner.
    Vertical(usize),
}

impl Column {
    /// The column's value in `s`.
    #[inline]
    pub fn value(&self, s: &Sample) -> f64 {
        match self.get {
            Get::Body(f) => f(s),
            Get::Corner(f) => f(&s.corners[self.corner]),
            Get::Vertical(i) => s.corners[self.corner].state.vertical[i],
        }
    }

    /// `name [unit]`, as written in the CSV header.
    pub fn header(&self) -> String {
        format!("{} [{}]", self.name, self.unit)
    }

    /// Whether it is a corner's channel (false: the body's, or the time).
    pub fn is_corner(&self) -> bool {
        !matches!(self.get, Get::Body(_))
    }

    /// This corner channel for corner `corner`, named with `suffix`.
    fn of_corner(self, corner: usize, suffix: &str) -> Self {
        Self { corner, name: crate::plant::intern(self.name, suffix), ..self }
    }
}

const fn c(name: &'static str, unit: &'static str, description: &'static str, f: fn(&Sample) -> f64) -> Column {
    Column { name, unit, description, variability: Variability::Continuous, get: Get::Body(f), corner: 0 }
}

const fn cc(name: &'static str, unit: &'static str, description: &'static str, f: fn(&CornerSample) -> f64) -> Column {
    Column { name, unit, description, variability: Variability::Continuous, get: Get::Corner(f), corner: 0 }
}

const fn heldc(name: &'static str, unit: &'static str, description: &'static str, f: fn(&CornerSample) -> f64) -> Column {
    Column { name, unit, description, variability: Variability::Discrete, get: Get::Corner(f), corner: 0 }
}

const FIXED_HEAD: &[Column] = &[
    c("t", "s", "time, 0 at the brake onset", |s| s.t),
    c("x", "m", "distance from the start of the run", |s| s.body.x),
    c("v", "m/s", "vehicle speed", |s| s.body.v),
    cc("omega", "rad/s", "wheel angular speed", |s| s.state.omega),
    cc("theta", "rad", "wheel angle", |s| s.state.theta),
    cc("slip", "-", "slip ratio", |s| s.outputs.slip),
    cc("mu", "-", "friction coefficient in use", |s| s.outputs.mu),
    cc("f_x", "N", "longitudinal tire force, forward positive", |s| s.outputs.f_x),
    cc("f_z", "N", "normal tire load", |s| s.outputs.vertical.f_z),
    cc("f_roll", "N", "rolling resistance", |s| s.outputs.f_roll),
    c("f_air", "N", "air drag", |s| s.body_outputs.f_air),
    c("accel", "m/s^2", "longitudinal acceleration", |s| s.body_outputs.accel),
    heldc("brake_torque_cmd", "N*m", "commanded hydraulic brake torque (signed, <= 0 brakes), held between samples", |s| {
        s.inputs.brake_torque_cmd
    }),
    cc("brake_torque_hyd", "N*m", "hydraulic actuator torque T_hyd (signed, <= 0 brakes)", |s| s.state.hydraulic_torque),
    cc("brake_torque", "N*m", "brake torque acting on the wheel", |s| s.outputs.brake_torque),
    cc("motor_torque", "N*m", "SRM torque on the wheel (negative brakes)", |s| s.outputs.motor.torque),
    cc("wheel_torque", "N*m", "total torque on the wheel", |s| s.outputs.wheel_torque),
    cc("road_z", "m", "road height under the tire", |s| s.outputs.road_z),
];

const FIXED_TAIL: &[Column] = &[
    c("sma", "m/s^2", "sprung-mass acceleration", |s| s.body_outputs.sprung_accel),
    cc("rs", "m", "rattle space (suspension deflection)", |s| s.outputs.vertical.rattle),
    cc("td", "m", "tire deflection", |s| s.outputs.vertical.tire_deflection),
    cc("eps_y", "m", "vertical air-gap eccentricity in use (static + z_stator - z_rotor)", |s| s.outputs.motor.eps_y),
    cc("eps_x", "m", "longitudinal air-gap eccentricity in use", |s| s.outputs.motor.eps_x),
    cc("f_uv", "N", "vertical UEMF (+ on the rotor, - on the stator)", |s| s.outputs.motor.f_uv),
    cc("f_ul", "N", "longitudinal UEMF", |s| s.outputs.motor.f_ul),
];

/// The phase currents i_1..i_6 and voltages u_1..u_6; a run has its machine's phase count of each.
const PHASE_CURRENTS: [Column; MACHINE_SLOTS] = [
    cc("i_1", "A", "phase 1 current", |s| s.state.machine[0]),
    cc("i_2", "A", "phase 2 current", |s| s.state.machine[1]),
    cc("i_3", "A", "phase 3 current", |s| s.state.machine[2]),
    cc("i_4", "A", "phase 4 current", |s| s.state.machine[3]),
    cc("i_5", "A", "phase 5 current", |s| s.state.machine[4]),
    cc("i_6", "A", "phase 6 current", |s| s.state.machine[5]),
];
const PHASE_VOLTAGES: [Column; MACHINE_SLOTS] = [
    cc("u_1", "V", "phase 1 voltage", |s| s.outputs.motor.phase_voltage[0]),
    cc("u_2", "V", "phase 2 voltage", |s| s.outputs.motor.phase_voltage[1]),
    cc("u_3", "V", "phase 3 voltage", |s| s.outputs.motor.phase_voltage[2]),
    cc("u_4", "V", "phase 4 voltage", |s| s.outputs.motor.phase_voltage[3]),
    cc("u_5", "V", "phase 5 voltage", |s| s.outputs.motor.phase_voltage[4]),
    cc("u_6", "V", "phase 6 voltage", |s| s.outputs.motor.phase_voltage[5]),
];

const FIXED_END: &[Column] = &[
    cc("p_electrical", "W", "electrical power drawn from the DC bus (negative: recovered)", |s| s.outputs.motor.power_electrical),
    cc("p_mechanical", "W", "motor mechanical power on the wheel (negative when braking)", |s| s.outputs.motor.power_mechanical),
    cc("energy_recovered", "J", "electrical energy returned to the bus since the start of the run", |s| -s.state.energy_electrical),
    heldc("motor_torque_cmd", "N*m", "the drive's motor torque command (0 outside a driven window), held between samples", |s| {
        s.inputs.motor_torque_cmd
    }),
    cc(
        "bearing_force",
        "N",
        "the motor bearing's dynamic force on the rotor, upward positive (spring and damper across the stator-rotor offset, from static equilibrium)",
        |s| s.outputs.vertical.bearing_force,
    ),
];

/// The pitch channels of a body that pitches.
const PITCH: &[Column] = &[
    c("pitch", "rad", "sprung-mass pitch, nose up positive", |s| s.body.theta),
    c("pitch_rate", "rad/s", "sprung-mass pitch rate", |s| s.body.q),
    c("pitch_accel", "rad/s^2", "sprung-mass pitch acceleration", |s| s.body_outputs.pitch_accel),
];

/// The channels of a body that moves in the plane and rolls.
const PLANE: &[Column] = &[
    c("v_y", "m/s", "lateral velocity in the body frame, left positive", |s| s.body.vy),
    c("lateral_accel", "m/s^2", "lateral acceleration, left positive", |s| s.body_outputs.lateral_accel),
    c("yaw", "rad", "yaw (heading), counter-clockwise positive", |s| s.body.psi),
    c("yaw_rate", "rad/s", "yaw rate", |s| s.body.r),
    c("roll", "rad", "sprung-mass roll, left side up positive", |s| s.body.phi),
    c("roll_rate", "rad/s", "sprung-mass roll rate", |s| s.body.p),
    c("x_global", "m", "position along the start's heading", |s| s.body.gx),
    c("y_global", "m", "position left of the start's heading (lateral deviation)", |s| s.body.gy),
    heldc("steer", "rad", "the wheel's steering angle, left positive, held between samples", |s| s.inputs.steer),
    cc("f_y", "N", "lateral tire force in the wheel's frame, left positive", |s| s.outputs.f_y),
    cc("slip_lateral", "-", "lateral slip tan(alpha), the wheel sliding to its left positive", |s| s.outputs.slip_lateral),
];

/// Every column for a run of the given structure and machine phase count (the 8/6 machine's 4;
/// 0 for a machine without phases), in CSV order: the quarter car's.
pub fn columns(structure: Structure, phases: usize) -> Vec<Column> {
    one_corner(structure, phases).into_iter().map(|c| if c.is_corner() { c.of_corner(0, "") } else { c }).collect()
}

/// Every column of a vehicle whose corners have the structures `structures` and whose corner
/// channels carry the suffixes `suffixes` (both in the corners' order): for one corner the
/// quarter car's columns in its order ([`columns`]); for more, the body's channels (of the first
/// corner's list) and its pitch (and for four corners its lateral, yaw and roll channels), then
/// every corner's channels, corner by corner, each of its own structure (and for four corners
/// its steering, lateral force and lateral slip).
///
/// # Panics
/// If the two lists differ in length.
pub fn vehicle_columns(structures: &[Structure], phases: usize, suffixes: &[&str]) -> Vec<Column> {
    assert_eq!(structures.len(), suffixes.len(), "a structure and a suffix per corner");
    if let ([structure], [suffix]) = (structures, suffixes) {
        return one_corner(*structure, phases).into_iter().map(|c| if c.is_corner() { c.of_corner(0, suffix) } else { c }).collect();
    }
    let plane = structures.len() == 4;
    let mut cols: Vec<Column> = one_corner(structures[0], phases).into_iter().filter(|c| !c.is_corner()).collect();
    cols.extend_from_slice(PITCH);
    if plane {
        cols.extend(PLANE.iter().filter(|c| !c.is_corner()).copied());
    }
    for (k, (structure, suffix)) in structures.iter().zip(suffixes).enumerate() {
        cols.extend(one_corner(*structure, phases).into_iter().filter(|c| c.is_corner()).map(|c| c.of_corner(k, suffix)));
        if plane {
            cols.extend(PLANE.iter().filter(|c| c.is_corner()).map(|c| c.of_corner(k, suffix)));
        }
    }
    cols
}

/// The columns of one corner of `structure` under its body, in the quarter car's order.
fn one_corner(structure: Structure, phases: usize) -> Vec<Column> {
    // The quarter car's vertical states in the order of its slots: the body's heave, then the
    // corner's (their slots in the corner's state).
    let vertical = |v: crate::suspension::StateVar, get: Get| Column {
        name: v.name,
        unit: v.unit,
        description: v.description,
        variability: Variability::Continuous,
        get,
        corner: 0,
    };
    let body_z = |s: &Sample| s.body.z;
    let body_vz = |s: &Sample| s.body.vz;
    let vars: Vec<Column> = match structure {
        Structure::Traditional => {
            let v = TraditionalState::VARS;
            vec![
                vertical(v[0], Get::Body(body_z)),
                vertical(v[1], Get::Vertical(0)),
                vertical(v[2], Get::Vertical(1)),
                vertical(v[3], Get::Body(body_vz)),
                vertical(v[4], Get::Vertical(2)),
                vertical(v[5], Get::Vertical(3)),
            ]
        }
        Structure::Dvas => {
            let v = DvasState::VARS;
            vec![
                vertical(v[0], Get::Body(body_z)),
                vertical(v[1], Get::Vertical(0)),
                vertical(v[2], Get::Vertical(1)),
                vertical(v[3], Get::Vertical(2)),
                vertical(v[4], Get::Body(body_vz)),
                vertical(v[5], Get::Vertical(3)),
                vertical(v[6], Get::Vertical(4)),
                vertical(v[7], Get::Vertical(5)),
            ]
        }
    };
    let mut one = FIXED_HEAD.to_vec();
    one.extend(vars);
    one.extend_from_slice(FIXED_TAIL);
    let phases = phases.min(MACHINE_SLOTS);
    one.extend_from_slice(&PHASE_CURRENTS[..phases]);
    one.extend_from_slice(&PHASE_VOLTAGES[..phases]);
    one.extend_from_slice(FIXED_END);
    one
}

/// The suffixes of the corner channels of a vehicle of `n` corners: none for the quarter car,
/// `_f`/`_r` for the half car's front and rear, `_fl`, `_fr`, `_rl`, `_rr` for the full
/// vehicle's.
///
/// # Panics
/// For a number of corners no vehicle has.
pub fn corner_suffixes(n: usize) -> &'static [&'static str] {
    match n {
        1 => &[""],
        2 => &["_f", "_r"],
        4 => &["_fl", "_fr", "_rl", "_rr"],
        _ => panic!("no vehicle has {n} corners"),
    }
}

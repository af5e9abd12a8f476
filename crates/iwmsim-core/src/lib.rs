//! # iwmsim-core
//!
//! Physics and simulation of the coupled longitudinal–vertical braking dynamics of an
//! in-wheel-motor electric vehicle: a body and its corners (the quarter car: one corner), after *Study of Longitudinal–Vertical
//! Dynamics for In-Wheel Motor-Driven Electric Vehicles*: the traditional 3-mass suspension
//! (paper Eq. 1) and the dynamic vibration absorbing system (DVAS, Eq. 3), Burckhardt friction
//! (Table 1), ISO 8608 roads (Eq. 6), the switched reluctance in-wheel motor with current
//! chopping control and the unbalanced electromagnetic force from air-gap eccentricity
//! (Eq. 7–16, [`motor::srm::Srm`]), and the slip-tracking PID of the hydraulic brake (Eq. 17).
//!
//! No file formats, no printing: the study library `iwmsim` and its shells (the CLI, Python,
//! the FMU) do the I/O.
//!
//! ## Layout
//!
//! The root holds the path from a scenario to a result: [`Scenario`] → [`ResolvedScenario`] →
//! [`Simulation`] → [`Stepper`] or [`Simulation::run`] → [`Outcome`] with its [`Metrics`]; the
//! parameter metadata ([`PARAMS`]) and the time-series channels ([`columns`]). The models are in
//! their modules: [`plant`] (a body and its corners, their states), [`suspension`] (Eq. 1 and 3),
//! [`tire`] (slip, Burckhardt friction, normal load), [`road`] (ISO 8608 and closed-form
//! profiles), [`motor`] (the machines behind one interface: the SRM with its magnetics,
//! converter and chopping, drive map and UEMF; the torque map), [`control`] (the brake with its
//! slip PID and actuator, the drive), [`sim`] (the time loop: the reference step and the
//! multirate macro step), [`analysis`] (constant-speed characteristics, Floquet stability),
//! [`metrics`], [`integrate`] (RK4) and [`units`].
//!
//! ## Frames and signs (stated once)
//!
//! x forward, z up; vertical displacements from static equilibrium; braking slip
//! λ = (v − ωR_e)/v ∈ \[0, 1\]; torques on the wheel positive forward (a brake torque is negative);
//! the longitudinal tire force on the vehicle is forward positive (negative when braking).
//!
//! ## Use
//!
//! ```
//! use iwmsim_core::{NoRecorder, Scenario};
//!
//! let scenario = Scenario::default();   // 40 km/h, dry asphalt, ISO-A, SRM on, 10 µs step
//! let mut sim = scenario.build().expect("valid scenario");
//! let outcome = sim.run(&mut NoRecorder).expect("run");
//! let m = &outcome.metrics;
//! let distance = m.vehicle.braking_distance_m.expect("the vehicle stopped");
//! assert!(distance > 5.0 && distance < 7.0, "{distance}");
//! assert!(m.corner().motor_braking_energy_j > 0.0, "the in-wheel motor brakes too");
//! ```
#![deny(missing_docs)]

pub mod analysis;
pub mod control;
mod error;
pub mod integrate;
mod linalg;
mod math;
pub mod metrics;
pub mod motor;
mod params;
pub mod plant;
pub mod road;
mod scenario;
mod series;
pub mod sim;
pub mod simd;
pub mod suspension;
pub mod tire;
pub mod units;

pub use analysis::{Floquet, FloquetChopping};
pub use error::{Error, Result};
pub use metrics::Metrics;
pub use params::{AXLE_SECTIONS, AXLES, Allowed, PARAMS, ParamInfo, axle_key, is_section, param};
pub use scenario::{
    AxleConfig, AxleMotor, BrakeConfig, Driver, FULL_CORNERS, FullCar, HalfCar, Integrator, Manoeuvre, RIGHT_TRACK_SEED, ResolvedScenario,
    RoadConfig, Scenario, SimulationConfig, SuspensionConfig, Tracks, VehicleConfig,
};
pub use series::{Column, Variability, columns, corner_suffixes, vehicle_columns};
pub use sim::{
    CornerInputs, CornerSample, ExternalInputs, InputVar, NoRecorder, Outcome, Plan, Recorder, Sample, Shared, Simulation, SrmInputs,
    State, Stepper, StopReason, VecRecorder, Window,
};

//! # iwmsim-core
//!
//! Physics and simulation of the coupled longitudinal–vertical braking dynamics of an
//! in-wheel-motor electric-vehicle corner (quarter car), after *Study of Longitudinal–Vertical
//! Dynamics for In-Wheel Motor-Driven Electric Vehicles*: the traditional 3-mass suspension
//! (paper Eq. 1) and the dynamic vibration absorbing system (DVAS, Eq. 3), Burckhardt friction
//! (Table 1), ISO 8608 roads (Eq. 6), the switched reluctance in-wheel motor with current
//! chopping control and the unbalanced electromagnetic force from air-gap eccentricity
//! (Eq. 7–16, [`Srm`]), and the slip-tracking PID of the hydraulic brake (Eq. 17).
//!
//! No file formats, no printing: the CLI (`iwmsim`) and later bindings do the I/O.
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
//! let distance = m.braking_distance_m.expect("the vehicle stopped");
//! assert!(distance > 5.0 && distance < 7.0, "{distance}");
//! assert!(m.motor_braking_energy_j > 0.0, "the in-wheel motor brakes too");
//! ```
#![deny(missing_docs)]

mod analysis;
mod control;
mod error;
mod integrate;
mod linalg;
mod math;
mod metrics;
mod motor;
mod params;
mod road;
mod scenario;
mod series;
mod sim;
mod suspension;
mod tire;
mod units;
mod vehicle;

pub use analysis::{Floquet, TorqueStats, constant_speed_torque, run_constant_speed};
pub use control::{
    Actuator, BrakeController, BrakeControllerSpec, ConstantBrake, Controller, Inputs, Measurements, Sampled, SlipPid, SlipPidParams,
    whole_steps,
};
pub use error::{Error, Result};
pub use integrate::rk4_step;
pub use linalg::symmetric_eigenvalues;
pub use metrics::{Accumulator, BrakingWindow, Metrics, MotorEnergy, ideal_braking_distance};
pub use motor::{
    Chopping, ChoppingParams, CurrentChopper, Eccentricity, FluxTable, FourierMagnetics, LongitudinalUemf, MAX_FLUX_TERMS, Magnetics,
    MagneticsSpec, MotorConfig, MotorOutputs, N_PHASES, POLE_PITCH, PhasePoint, PhasePoints, PhaseSwitch, ROTOR_POLES, STROKE, Srm,
    SrmParams, phase_angles, stability_ratio,
};
pub use params::{Allowed, PARAMS, ParamInfo, param};
pub use road::{IsoClass, IsoLevel, IsoRoad, N0, ProfileSpec, Road, iso_variance_w2};
pub use scenario::{BrakeConfig, Manoeuvre, ResolvedScenario, RoadConfig, Scenario, SimulationConfig, SuspensionConfig};
pub use series::{Column, Variability, columns};
pub use sim::{ExternalInputs, NoRecorder, Outcome, Plan, Recorder, Sample, Simulation, Stepper, StopReason, VecRecorder, Window};
pub use suspension::{
    Dvas, DvasParams, DvasState, QuarterCar, RoadInput, Structure, Suspension, Traditional, TraditionalParams, TraditionalState,
    VERTICAL_LEN, VerticalOutputs,
};
pub use tire::{Burckhardt, SURFACES, SurfacePreset, TireLoad, slip_ratio, surface_preset, tire_forces};
pub use units::{G, deg_to_rad, kmh_to_ms, ms_to_kmh};
pub use vehicle::{Aero, Corner, HEAD_LEN, Outputs, STATE_LEN, State, TireParams};

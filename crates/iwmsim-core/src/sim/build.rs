//! From a resolved scenario to a runnable simulation: the plant (body and corners), each corner's
//! sampled controllers and the plan of the run. The scenario module describes and validates; this
//! one builds, so that the scenario depends on no part of the time loop.

use super::shared::LeadInKey;
use super::{CornerControl, Model, Plan, Simulation, Window};
use crate::control::{BrakeController, ConstantBrake, DriveController, DriveDemand, LoadProportionalBrake, Sampled, SlipPid, whole_steps};
use crate::error::Result;
use crate::motor::srm::{ChoppingParams, CurrentChopper, Srm, SrmDrive, stability_ratio};
use crate::motor::{Machine, MachineControl, MachineKind, MapMachine, MotorMode, SrmControl};
use crate::params::invalid;
use crate::plant::{Aero, AntiRollBar, Body, Corner, MountPoint, Pitch, Plane, Plant};
use crate::scenario::{FULL_CORNERS, FullCar, HalfCar, Integrator, Manoeuvre, ResolvedBrake, ResolvedScenario, Scenario, VehicleConfig};
use crate::suspension::Suspension;
use crate::units::{deg_to_rad, kmh_to_ms};

impl Scenario {
    /// Resolves, validates and builds a runnable simulation (`self.resolve()?.build()`).
    pub fn build(&self) -> Result<Simulation> {
        self.resolve()?.build()
    }
}

impl ResolvedScenario {
    /// Builds a runnable simulation. Fails only on what needs the built model: the static UEMF
    /// stability check and the whole-step rules of the sample periods.
    pub fn build(&self) -> Result<Simulation> {
        match (&self.scenario.vehicle, self.axles.as_slice()) {
            (VehicleConfig::Half(half), [front, rear]) => Ok(Simulation::half(self.build_half(half, front, rear)?)),
            (VehicleConfig::Full(full), [fl, fr, rl, rr]) => Ok(Simulation::full(self.build_full(full, [fl, fr, rl, rr])?)),
            _ => Ok(Simulation::new(self.build_corner()?)),
        }
    }

    /// The half car: each axle's corner and controllers as its quarter car builds them, under
    /// one body of the whole sprung mass that pitches (module `vehicle` of the scenario).
    fn build_half(&self, half: &HalfCar, front: &ResolvedScenario, rear: &ResolvedScenario) -> Result<Model<2>> {
        let s = &self.scenario;
        let (f, r) = (front.build_corner()?, rear.build_corner()?);
        let (a, b) = (half.a(), half.b());
        let inertia = half.pitch_inertia.expect("resolved");
        let mount = |corner: &Corner, x: f64| MountPoint {
            x,
            y: 0.0,
            depth: half.cg_height - corner.r_e(),
            unsprung: corner.suspension().unsprung_masses().iter().sum(),
            radius: corner.r_e(),
        };
        let front_corner = f.plant.corners()[0].clone().with_road_ahead(half.wheelbase);
        let rear_corner = r.plant.corners()[0].clone();
        let mounts = vec![mount(&front_corner, a), mount(&rear_corner, -b)];
        let unsprung = front_corner.suspension().unsprung_masses().into_iter().chain(rear_corner.suspension().unsprung_masses());
        // Each corner's share of the frontal area, as the quarter car's.
        let aero = Aero { area: 2.0 * s.aero.area, ..s.aero };
        let m_s = 2.0 * s.quarter_car.m_b;
        let body =
            Body::new(m_s, unsprung, aero, deg_to_rad(s.road.slope_deg)).with_pitch(Some(Pitch::new(inertia, mounts, half.lock_pitch)));
        let ratio = match (f.uemf_stability_ratio, r.uemf_stability_ratio) {
            (Some(x), Some(y)) => Some(x.max(y)),
            (x, y) => x.or(y),
        };
        let [fc, rc] = [f.controls, r.controls].map(|[c]| c);
        Ok(Model {
            plant: Plant::new(body, [front_corner, rear_corner]),
            controls: [fc, rc],
            uemf_stability_ratio: ratio,
            plan: f.plan,
            phases: f.phases,
            lead_in_key: Some(LeadInKey(Box::new(self.lead_in_key()))),
        })
    }

    /// The full vehicle: each corner and its controllers as its quarter car builds them, under
    /// one body of the whole sprung mass that moves in the plane, yaws, pitches and rolls
    /// (module `vehicle` of the scenario).
    fn build_full(&self, full: &FullCar, corners: [&ResolvedScenario; 4]) -> Result<Model<4>> {
        let s = &self.scenario;
        let built = corners.map(|c| c.build_corner());
        let mut models = Vec::with_capacity(4);
        for m in built {
            models.push(m?);
        }
        let corner = |c: usize| {
            let corner = models[c].plant.corners()[0].clone();
            if FULL_CORNERS[c].3 { corner.with_road_ahead(full.wheelbase) } else { corner }
        };
        let corners: [Corner; 4] = std::array::from_fn(corner);
        let mounts: Vec<MountPoint> = (0..4)
            .map(|c| {
                let (x, y) = full.place(c);
                let k = &corners[c];
                MountPoint {
                    x,
                    y,
                    depth: full.cg_height - k.r_e(),
                    unsprung: k.suspension().unsprung_masses().iter().sum(),
                    radius: k.r_e(),
                }
            })
            .collect();
        let unsprung: Vec<f64> = corners.iter().flat_map(|k| k.suspension().unsprung_masses()).collect();
        let aero = Aero { area: 4.0 * s.aero.area, ..s.aero };
        let m_s = 4.0 * s.quarter_car.m_b;
        let mut bars = Vec::new();
        for (left, right, k, t) in [(0, 1, full.anti_roll_front, full.track_front), (2, 3, full.anti_roll_rear, full.track_rear)] {
            if k > 0.0 {
                bars.push(AntiRollBar { left, right, stiffness: k / (t * t) });
            }
        }
        let plane = Plane {
            yaw_inertia: full.yaw_inertia.expect("resolved"),
            roll_inertia: full.roll_inertia.expect("resolved"),
            lock_roll: full.lock_roll,
            bars,
        };
        let body = Body::new(m_s, unsprung, aero, deg_to_rad(s.road.slope_deg))
            .with_pitch(Some(Pitch::new(full.pitch_inertia.expect("resolved"), mounts, full.lock_pitch)))
            .with_plane(Some(plane));
        let ratio = models.iter().filter_map(|m| m.uemf_stability_ratio).reduce(f64::max);
        // The driver aims the rear axle: its distance behind the vehicle's centre of mass.
        let to_rear = full.b() + body.centre_of_mass().0;
        let plan = Plan { steer: Some(full.steering(to_rear)), ..models[0].plan };
        let phases = models[0].phases;
        let mut controls = models.into_iter().map(|m| {
            let [c] = m.controls;
            c
        });
        let controls: [_; 4] = std::array::from_fn(|_| controls.next().expect("four corners"));
        Ok(Model {
            plant: Plant::new(body, corners),
            controls,
            uemf_stability_ratio: ratio,
            plan,
            phases,
            lead_in_key: Some(LeadInKey(Box::new(self.lead_in_key()))),
        })
    }

    /// The quarter car of this scenario's corner.
    fn build_corner(&self) -> Result<Model<1>> {
        let s = &self.scenario;
        let suspension = self.suspension();
        let road = s.road.profile.build(s.seed);
        let dt = s.simulation.dt;
        let slope = deg_to_rad(s.road.slope_deg);
        // The drive is used in a driven cruise and in an acceleration (with the motor modelled).
        let demand = match s.manoeuvre {
            Manoeuvre::Cruise { speed_kmh, .. } if s.motor.enabled && s.motor.mode == MotorMode::Drive => {
                Some(DriveDemand::Speed(kmh_to_ms(speed_kmh)))
            }
            Manoeuvre::Acceleration { torque, .. } if s.motor.enabled => Some(DriveDemand::Torque(torque.unwrap_or(f64::INFINITY))),
            _ => None,
        };
        let (machine, control, ratio) = match (s.motor.enabled, s.motor.kind) {
            (false, _) => (None, None, None),
            (true, MachineKind::Srm) => {
                let (srm, control, ratio) = self.build_srm(&suspension, demand.is_some())?;
                (Some(Machine::Srm(srm)), Some(control), Some(ratio))
            }
            (true, MachineKind::Map) => {
                let map = MapMachine::new(s.motor.map.as_ref().expect("a validated map machine has its table"), s.quarter_car.r_e);
                (Some(Machine::Map(map.clone())), Some(MachineControl::Map(map)), None)
            }
        };
        // The body over its one corner: the corner carries the whole sprung mass, and its static
        // load is the quarter car's weight on the slope.
        let body = Body::new(s.quarter_car.m_b, suspension.unsprung_masses(), s.aero, slope);
        let f_z0 = s.static_load();
        let corner = Corner::new(suspension, road, self.friction.clone(), s.tire.clone(), s.brake.actuator, machine, f_z0)
            .with_relaxation(self.relaxation.clone());
        let plant = Plant::new(body, [corner]);
        let torque_max = s.brake.actuator.torque_max;
        let (controller, period, period_name) = match self.brake {
            ResolvedBrake::None => (BrakeController::None, dt, "simulation.dt"),
            ResolvedBrake::Constant { torque } => {
                (BrakeController::Constant(ConstantBrake { command: -torque.min(torque_max) }), dt, "simulation.dt")
            }
            ResolvedBrake::External => (BrakeController::External(ConstantBrake { command: 0.0 }), dt, "simulation.dt"),
            ResolvedBrake::LoadProportional { rate } => {
                let brake = LoadProportionalBrake { rate, r_e: s.quarter_car.r_e, torque_max, load: f_z0 };
                (BrakeController::LoadProportional(brake), dt, "simulation.dt")
            }
            ResolvedBrake::AbsPid { params, target } => {
                // T_ff = μ(λ*) F_z0 R_e: the brake torque that holds the target slip on this surface.
                let feedforward = self.friction.mu(target, f_z0) * f_z0 * s.quarter_car.r_e;
                (
                    BrakeController::AbsPid(SlipPid::new(params, target, torque_max, feedforward)),
                    params.sample_period,
                    "brake.controller.sample_period",
                )
            }
        };
        let brake = Sampled::new(controller, period, dt, period_name)?;
        let output_every = whole_steps(s.simulation.output_interval, dt, "simulation.output_interval")?;
        let macro_every = match s.simulation.integrator {
            Integrator::Reference => 1,
            Integrator::Multirate => {
                let macro_dt = s.simulation.macro_dt.unwrap_or(dt);
                let k = whole_steps(macro_dt, dt, "simulation.macro_dt")?;
                let must_divide = |every: u64, what: &str, value: f64| {
                    if every.is_multiple_of(k) {
                        Ok(())
                    } else {
                        Err(invalid(
                            what,
                            value,
                            format!(
                                "a whole multiple of simulation.macro_dt = {macro_dt} s with the multirate integrator (or set simulation.integrator = \"reference\")"
                            ),
                        ))
                    }
                };
                must_divide(output_every, "simulation.output_interval", s.simulation.output_interval)?;
                if let BrakeController::AbsPid(_) = brake.controller {
                    must_divide(brake.every, "brake.controller.sample_period", period)?;
                }
                k
            }
        };
        let lead_in_dt = self.lead_in_dt;
        whole_steps(lead_in_dt, dt, "simulation.lead_in_dt")?;
        let lead_in_steps = (s.manoeuvre.lead_in_s() / lead_in_dt).round() as u64;
        let lead_in_output_every = if s.simulation.output_interval <= lead_in_dt {
            1
        } else {
            whole_steps(s.simulation.output_interval, lead_in_dt, "simulation.output_interval")?
        };
        let window = match s.manoeuvre {
            Manoeuvre::EmergencyBraking { .. } => Window::Braking,
            Manoeuvre::Cruise { duration_s, distance_m, .. } => Window::Cruise { duration: duration_s, distance: distance_m },
            Manoeuvre::Acceleration { target_speed_kmh, .. } => Window::Acceleration { target: kmh_to_ms(target_speed_kmh) },
        };
        // The drive controller: T_ff = R_e (f_r F_z0 + ½ ρ C_d A v*² + M g sin α), the road load
        // at the cruise speed (none for a torque demand).
        let drive = match (demand, &control) {
            (Some(demand), Some(machine)) => {
                let feedforward = match demand {
                    DriveDemand::Speed(v) => s.quarter_car.r_e * plant.road_load(v),
                    DriveDemand::Torque(_) => 0.0,
                };
                let gains = s.motor.drive.gains();
                let controller = DriveController::new(&gains, demand, feedforward, machine.torque_max());
                let sampled = Sampled { every: whole_steps(s.motor.drive.sample_period, dt, "motor.drive.sample_period")?, controller };
                if macro_every > 1 && !sampled.every.is_multiple_of(macro_every) {
                    return Err(invalid(
                        "motor.drive.sample_period",
                        s.motor.drive.sample_period,
                        format!(
                            "a whole multiple of simulation.macro_dt = {} s with the multirate integrator (or set simulation.integrator = \"reference\")",
                            s.simulation.macro_dt.unwrap_or(dt)
                        ),
                    ));
                }
                Some(sampled)
            }
            _ => None,
        };
        let plan = Plan {
            dt,
            output_every,
            multirate: s.simulation.integrator == Integrator::Multirate,
            macro_every,
            lead_in_steps,
            lead_in_dt,
            lead_in_output_every,
            v0: kmh_to_ms(s.manoeuvre.speed_kmh()),
            window,
            v_stop: s.simulation.v_stop,
            t_max: s.simulation.t_max,
            steer: None,
        };
        let controls = [CornerControl { brake, machine: control, drive }];
        let model = Model {
            plant,
            controls,
            uemf_stability_ratio: ratio,
            plan,
            phases: self.phases(),
            lead_in_key: Some(LeadInKey(Box::new(self.lead_in_key()))),
        };
        Ok(model)
    }

    /// The SRM, its controllers and its static UEMF stability ratio against the bearing of
    /// `suspension` (refused at or above 1 unless allowed), with its drive map when `driven`.
    fn build_srm(&self, suspension: &Suspension, driven: bool) -> Result<(Srm, MachineControl, f64)> {
        let s = &self.scenario;
        let dt = s.simulation.dt;
        let srm = Srm::new(&s.motor.srm, s.motor.eccentricity, s.motor.longitudinal_uemf);
        let k_bearing = suspension.bearing_stiffness();
        let ratio = if driven {
            // Driving, every motoring window of the table and the generating one (the
            // regeneration) at the drive's largest current.
            let current_limit = s.motor.drive.current_max.expect("resolved");
            let hysteresis_band = s.motor.control.hysteresis_band.min(current_limit);
            let generating = ChoppingParams { current_limit, hysteresis_band, ..s.motor.control };
            s.motor.drive.table(&self.topology).iter().fold(stability_ratio(&srm, &generating, k_bearing), |worst, row| {
                let c = ChoppingParams { theta_on_deg: Some(row.theta_on_deg), theta_off_deg: Some(row.theta_off_deg), ..generating };
                worst.max(stability_ratio(&srm, &c, k_bearing))
            })
        } else {
            stability_ratio(&srm, &s.motor.control, k_bearing)
        };
        if ratio >= 1.0 && !s.motor.allow_unstable {
            return Err(invalid(
                "motor",
                format!(
                    "a peak linearised UEMF stiffness {:.3e} N/m = {:.2} × the bearing stiffness {} = {:.3e} N/m{}{}",
                    ratio * k_bearing,
                    ratio,
                    suspension.bearing_stiffness_name(),
                    k_bearing,
                    if driven { " with the drive at motor.drive.current_max" } else { "" },
                    if s.motor.eccentricity.static_y != 0.0 {
                        format!(
                            " at the static equilibrium of the offset motor.eccentricity.static_y = {} (above 1: the pull outgrows the bearing before any equilibrium)",
                            s.motor.eccentricity.static_y
                        )
                    } else {
                        String::new()
                    }
                ),
                "a ratio below 1 (statically stable stator-rotor gap): lower motor.srm.uemf_scale, motor.control.current_limit (motor.drive.current_max when driving) or the static offset, stiffen the bearing, or set motor.allow_unstable = true to run it anyway",
            ));
        }
        let chopper = CurrentChopper::new(s.motor.control, srm.topology, srm.initial_angle, s.quarter_car.r_e);
        let chopper = Sampled::new(chopper, s.motor.control.sample_period, dt, "motor.control.sample_period")?;
        let drive = driven.then(|| SrmDrive::new(&srm, &s.motor.drive, &s.motor.control));
        Ok((srm, MachineControl::Srm(SrmControl { chopper, chopping: s.motor.control, drive }), ratio))
    }
}

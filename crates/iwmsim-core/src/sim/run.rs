//! One run of a plant of `N` corners ([`Run`], from a built [`Model`]): the stepping API, the
//! lead-in and reference step (classic RK4 on every state), the corners' controllers, and the
//! end of a run with its metrics and warnings. The multirate integrator's macro step is in
//! [`super::multirate`].

use super::flat::{Flat, rk4_plant};
use super::multirate::SubStep;
use super::record::{Recorder, Sample, State};
use super::shared::{LeadInKey, Shared};
use super::{ExternalInputs, Outcome, Plan, StopReason, Window};
use crate::control::{BrakeController, DriveController, Measurements, Sampled};
use crate::error::{Error, Result};
use crate::metrics::warnings::{self, CornerFacts, RunFacts};
use crate::metrics::{Accumulator, BrakingWindow, CornerAccumulator, MachineFacts, Metrics, MotorEnergy};
use crate::motor::srm::ChoppingParams;
use crate::motor::srm::converter::as_input_error;
use crate::motor::{Machine, MachineControl};
use crate::params::invalid;
use crate::plant::{Inputs, Plant, PlantOutputs, PlantState, PowerFlows, StateLimits, StoredEnergy};
use crate::series::{Column, corner_suffixes, vehicle_columns};

/// A corner's controllers: its brake, its machine's, and its drive in a driven window.
#[derive(Debug, Clone)]
pub(crate) struct CornerControl {
    /// The brake controller and its sample period in steps.
    pub brake: Sampled<BrakeController>,
    /// The machine's controllers (with a machine modelled).
    pub machine: Option<MachineControl>,
    /// The drive and its sample period in steps, in a driven window.
    pub drive: Option<Sampled<DriveController>>,
}

/// A built model of `N` corners: the plant, each corner's controllers and the plan.
#[derive(Debug, Clone)]
pub(crate) struct Model<const N: usize> {
    pub plant: Plant<N>,
    pub controls: [CornerControl; N],
    pub uemf_stability_ratio: Option<f64>,
    pub plan: Plan,
    /// The machine's phase count (of the configured machine, modelled or not): the phase
    /// channels.
    pub phases: usize,
    /// What the lead-in depends on ([`Shared`]).
    pub lead_in_key: Option<LeadInKey>,
}

impl<const N: usize> Model<N> {
    /// The ABS target slip of corner `c`, if its brake is an ABS.
    pub fn abs_target(&self, c: usize) -> Option<f64> {
        match &self.controls[c].brake.controller {
            BrakeController::AbsPid(p) => Some(p.target()),
            _ => None,
        }
    }

    /// The time-series channels, in CSV order.
    pub fn columns(&self) -> Vec<Column> {
        let structures = self.plant.corners().each_ref().map(|c| c.suspension().structure());
        vehicle_columns(&structures, self.phases, corner_suffixes(N))
    }

    /// A fresh run at the start of the lead-in, its roads sharing `shared`'s chunks if given,
    /// else a vehicle's a cache of the run's own: each track is synthesised once per run.
    pub fn start_with(&self, shared: Option<&Shared>) -> Run<N> {
        let mut plant = self.plant.clone();
        let own = (shared.is_none() && N > 1).then(|| std::sync::Arc::new(crate::road::RoadCache::default()));
        if let Some(cache) = shared.map(Shared::roads).or(own.as_ref()) {
            for c in &mut plant.corners {
                c.road.share(cache);
            }
        }
        let plan = self.plan;
        let s = plant.initial_state(plan.v0);
        let limits = plant.state_limits();
        let peak_mu = plant.corners[0].friction.peak_mu(plant.corners[0].static_load());
        let macro_steps = plan.macro_every as usize + 1;
        let hold = Inputs { hold_speed: true, ..Default::default() };
        Run {
            targets: std::array::from_fn(|c| self.abs_target(c)),
            plant,
            controls: self.controls.clone(),
            plan,
            phases: self.phases,
            limits,
            peak_mu,
            n: 0,
            s,
            u: [hold; N],
            inputs: ExternalInputs::default(),
            acc: Accumulator::default(),
            corner_acc: std::array::from_fn(|c| CornerAccumulator::with_fit(self.plant.corners[c].friction.fit_range())),
            x_onset: 0.0,
            e_onset: s,
            end: None,
            failed: None,
            fz_prev: [[None; 2]; N],
            ride_pending: 0.0,
            subs: std::array::from_fn(|_| Vec::with_capacity(macro_steps)),
            pending: std::array::from_fn(|_| Vec::with_capacity(macro_steps)),
            dense: (0..=plan.macro_every).map(|j| super::multirate::dense_weights(j as f64 / plan.macro_every as f64)).collect(),
            saturated_time: [0.0; N],
        }
    }

    /// [`Model::start_with`] sharing nothing.
    pub fn start(&self) -> Run<N> {
        self.start_with(None)
    }

    /// Runs to the end of the window, sending samples to `rec`, sharing `shared`'s road chunks
    /// and lead-ins if given ([`super::Simulation::run_shared`]).
    pub fn run(&self, rec: &mut dyn Recorder, shared: Option<&Shared>) -> Result<Outcome> {
        let mut run = self.start_with(shared);
        // With a store, the window may start from a kept onset.
        let lead = self.plan.lead_in_steps;
        let mut keep = None;
        if lead > 0
            && !rec.records_lead_in()
            && let (Some(store), Some(key)) = (shared, &self.lead_in_key)
        {
            match store.onset(key).and_then(|s| s.plant::<N>()) {
                Some(onset) => run.skip_lead_in(onset),
                None => keep = Some((store, key)),
            }
        }
        while !run.done() {
            run.step(rec)?;
            if run.n == lead
                && let Some((store, key)) = keep.take()
            {
                store.keep(key, State::of(&run.s));
            }
        }
        Ok(run.finish(rec))
    }
}

/// How a run ended: the reason, the completed stop if any, and the end time \[s\].
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct End {
    pub stop: StopReason,
    pub braking: Option<BrakingWindow>,
    /// An acceleration's (duration \[s\], distance \[m\]) to its target speed.
    pub reached: Option<(f64, f64)>,
    pub t: f64,
}

/// One run in progress of a plant of `N` corners (module docs of [`super`]).
#[derive(Debug, Clone)]
pub(crate) struct Run<const N: usize> {
    pub(super) plant: Plant<N>,
    pub(super) controls: [CornerControl; N],
    pub(super) plan: Plan,
    phases: usize,
    pub(super) limits: StateLimits<N>,
    peak_mu: f64,
    targets: [Option<f64>; N],
    pub(super) n: u64,
    pub(super) s: PlantState<N>,
    pub(super) u: [Inputs; N],
    inputs: ExternalInputs,
    pub(super) acc: Accumulator,
    pub(super) corner_acc: [CornerAccumulator; N],
    pub(super) x_onset: f64,
    pub(super) e_onset: PlantState<N>,
    pub(super) end: Option<End>,
    pub(super) failed: Option<Error>,
    /// F_z at the starts of the last two macro steps, the latest first, per corner (multirate).
    pub(super) fz_prev: [[Option<f64>; 2]; N],
    /// The weight \[s\] the ride metrics still owe the current state: half of the last macro
    /// step (multirate).
    pub(super) ride_pending: f64,
    /// The fine sub-steps of the current macro step per corner (multirate), kept to spare an
    /// allocation.
    pub(super) subs: [Vec<SubStep>; N],
    /// The counted sub-steps of the last macro step per corner, whose wheel and UEMF metrics
    /// the next macro step's fast group adds (or [`Run::finish`]), in their order.
    pub(super) pending: [Vec<SubStep>; N],
    /// RK4's dense-output weights at the sub-steps `j/K` of a whole macro step (multirate),
    /// formed once.
    pub(super) dense: Vec<[f64; 4]>,
    /// Time \[s\] each corner's drive spent saturated at its machine's torque limit.
    saturated_time: [f64; N],
}

impl<const N: usize> Run<N> {
    /// Starts the window from `onset`, the state a run of the same lead-in reached at the brake
    /// onset: the lead-in changes nothing of a fresh run but its state and step count (and the
    /// road it generates, which the window generates again the same).
    fn skip_lead_in(&mut self, onset: PlantState<N>) {
        self.s = onset;
        self.n = self.plan.lead_in_steps;
    }

    /// Time of the current state \[s\] (negative during the lead-in, 0 at the brake onset).
    pub fn time(&self) -> f64 {
        if let Some(end) = self.end {
            return end.t;
        }
        let plan = &self.plan;
        let lead = plan.lead_in_steps;
        if self.n >= lead { (self.n - lead) as f64 * plan.dt } else { -(lead as f64) * plan.lead_in_dt + self.n as f64 * plan.lead_in_dt }
    }

    /// The step that the next [`Run::step`] takes \[s\].
    pub fn next_step_size(&self) -> f64 {
        if self.n >= self.plan.lead_in_steps { self.plan.dt * self.plan.macro_every as f64 } else { self.plan.lead_in_dt }
    }

    /// Whether the window has ended (a stop, a complete cruise or the time limit).
    pub fn done(&self) -> bool {
        self.end.is_some()
    }

    /// Integration steps taken so far (lead-in included).
    pub fn steps(&self) -> u64 {
        self.n
    }

    /// The current state.
    pub fn state(&self) -> State {
        State::of(&self.s)
    }

    /// The inputs held over the last step, per corner.
    pub fn held_inputs(&self) -> &[Inputs] {
        &self.u
    }

    /// The stored energy and the power flows at the current state, with the inputs held over
    /// the last step ([`crate::plant::energy`]).
    pub fn energy(&self) -> (StoredEnergy, PowerFlows) {
        (self.plant.stored_energy(&self.s), self.plant.power_flows(&self.s, &self.u))
    }

    /// The external inputs in force.
    pub fn inputs(&self) -> &ExternalInputs {
        &self.inputs
    }

    /// Whether the window is driven (some corner has a drive).
    pub(super) fn driving(&self) -> bool {
        self.controls.iter().any(|c| c.drive.is_some())
    }

    /// Checks the value of one input `name` (an [`InputVar`](super::InputVar)'s name) alone,
    /// before it is set: finite, and a chopper override within its own range on each SRM corner
    /// ([`ChoppingParams::check_input`]).
    pub fn check_input(&self, name: &str, value: f64) -> Result<()> {
        if !value.is_finite() {
            return Err(invalid(&format!("inputs.{name}"), value, "a finite number"));
        }
        for ctl in &self.controls {
            if let Some(MachineControl::Srm(sc)) = &ctl.machine
                && matches!(name, "theta_on_deg" | "theta_off_deg" | "current_limit")
            {
                ChoppingParams::check_input(name, value, sc.chopper.controller.topology())?;
            }
        }
        Ok(())
    }

    /// Sets the external inputs for the following steps (see [`super::Stepper::set_inputs`]).
    /// Everything is checked before anything changes.
    pub fn set_inputs(&mut self, inputs: ExternalInputs) -> Result<()> {
        let demand = inputs.motor_torque_demand.unwrap_or(0.0);
        for (name, v) in
            [("inputs.brake_torque_cmd", inputs.brake_torque_cmd), ("inputs.road_z", inputs.road_z), ("inputs.motor_torque_demand", demand)]
        {
            if !v.is_finite() {
                return Err(invalid(name, v, "a finite number"));
            }
        }
        // A vehicle's own inputs: each corner's (named with its suffix) and the steering.
        let suffixes = corner_suffixes(N);
        for (c, own) in inputs.corners.iter().enumerate() {
            for (name, v) in [("brake_torque_cmd", own.brake_torque_cmd), ("motor_torque_demand", own.motor_torque_demand)] {
                let Some(v) = v else { continue };
                if N == 1 || c >= N {
                    return Err(invalid(
                        &format!("inputs.corners[{c}].{name}"),
                        v,
                        format!("unset: a corner's own input needs a vehicle with that corner (this model has {N}); set {name}"),
                    ));
                }
                if !v.is_finite() {
                    return Err(invalid(&format!("inputs.{name}{}", suffixes[c]), v, "a finite number"));
                }
            }
        }
        if let Some(d) = inputs.steer {
            if self.plant.body.plane().is_none() {
                return Err(invalid("inputs.steer", d, "unset: only a full vehicle (vehicle.kind = \"full\") steers"));
            }
            let max = crate::control::steer::MAX_STEER_DEG;
            if !(d.is_finite() && d.abs() <= crate::units::deg_to_rad(max)) {
                return Err(invalid(
                    "inputs.steer",
                    d,
                    format!("a steering angle within ±{:.4} rad ({max}°)", crate::units::deg_to_rad(max)),
                ));
            }
        }
        // The SRM's chopper overrides: a braking window's chopper (a driven window's is
        // commanded by the drive), checked against the scenario's own rules, the error renamed
        // to the input.
        let srm = inputs.srm;
        let mut windows: [Option<ChoppingParams>; N] = [None; N];
        for (c, ctl) in self.controls.iter().enumerate() {
            match &ctl.machine {
                Some(MachineControl::Srm(sc)) => {
                    if ctl.drive.is_none() {
                        let base = sc.chopping;
                        let p = ChoppingParams {
                            theta_on_deg: srm.theta_on_deg.or(base.theta_on_deg),
                            theta_off_deg: srm.theta_off_deg.or(base.theta_off_deg),
                            current_limit: srm.current_limit.unwrap_or(base.current_limit),
                            ..base
                        };
                        p.validate("motor.control", sc.chopper.controller.topology()).map_err(as_input_error)?;
                        windows[c] = Some(p);
                    }
                }
                _ => {
                    for (name, v) in
                        [("theta_on_deg", srm.theta_on_deg), ("theta_off_deg", srm.theta_off_deg), ("current_limit", srm.current_limit)]
                    {
                        if let Some(v) = v {
                            return Err(invalid(
                                &format!("inputs.{name}"),
                                v,
                                "unset: it overrides the SRM's current chopper, and this corner has no SRM (motor.kind = \"srm\")",
                            ));
                        }
                    }
                }
            }
        }
        // A vehicle's corners that hand back to their drives together share their speed loops'
        // integrals (their mean): the total torque carries on without a bump, a torque
        // difference between them (torque vectoring) does not outlive the demands.
        let released: Vec<usize> =
            (0..N).filter(|&c| self.inputs.motor_torque_demand_at(c).is_some() && inputs.motor_torque_demand_at(c).is_none()).collect();
        let drives: Vec<f64> = released.iter().filter_map(|&c| self.controls[c].drive.as_ref().map(|d| d.controller.integral())).collect();
        if drives.len() > 1 {
            let mean = drives.iter().sum::<f64>() / drives.len() as f64;
            for &c in &released {
                if let Some(d) = &mut self.controls[c].drive {
                    d.controller.set_integral(mean);
                }
            }
        }
        for (c, (ctl, window)) in self.controls.iter_mut().zip(windows).enumerate() {
            if let Some(d) = &mut ctl.drive {
                d.controller.set_external_demand(inputs.motor_torque_demand_at(c));
            }
            if let (Some(MachineControl::Srm(sc)), Some(p)) = (&mut ctl.machine, window) {
                sc.chopper.controller.set_window(&p);
            }
        }
        for c in &mut self.plant.corners {
            c.road.set_external(inputs.road_z);
        }
        self.inputs = inputs;
        Ok(())
    }

    /// The outputs at the current state with the inputs held over the last step, as the
    /// time series records them.
    pub fn sample(&self) -> Sample {
        let mut ds = PlantState::default();
        let outputs = self.plant.derivative(&self.s, &self.u, &mut ds);
        Sample::of(self.time(), &self.s, &outputs, &self.u)
    }

    /// One time-series channel by name at the current state, or None for an unknown name.
    pub fn channel(&self, name: &str) -> Option<f64> {
        let structures = self.plant.corners().each_ref().map(|c| c.suspension().structure());
        let column = vehicle_columns(&structures, self.phases, corner_suffixes(N)).into_iter().find(|c| c.name == name)?;
        Some(column.value(&self.sample()))
    }

    /// The speed level a window ends at, if speed `v` \[m/s\] has crossed it: a braking window's
    /// v_stop from above, an acceleration's target from below.
    pub(super) fn speed_crossed(&self, v: f64) -> Option<f64> {
        match self.plan.window {
            Window::Braking if v < self.plan.v_stop => Some(self.plan.v_stop),
            Window::Acceleration { target } if v >= target => Some(target),
            _ => None,
        }
    }

    /// The end of a window whose speed crossed `level` \[m/s\] after `duration` \[s\] and
    /// `distance` \[m\], at the end time `t` \[s\]: a stop, or an acceleration's target reached.
    pub(super) fn crossing_end(&self, level: f64, duration: f64, distance: f64, t: f64) -> End {
        match self.plan.window {
            Window::Acceleration { .. } => End { stop: StopReason::TargetReached, braking: None, reached: Some((duration, distance)), t },
            _ => {
                let bw = BrakingWindow { v_stop: level, duration, distance, peak_mu: self.peak_mu, slope: self.plant.body.slope() };
                End { stop: StopReason::Stopped, braking: Some(bw), reached: None, t }
            }
        }
    }

    /// Every corner's controllers at window step `w` and time `t` in state `s` (module docs of
    /// [`super`], step 2): the brake in a braking window (an external brake takes the input),
    /// the drive in a driven one, and the machine's in either.
    #[inline(always)]
    pub(super) fn sample_controllers(&mut self, w: u64, t: f64, s: &PlantState<N>, braking: bool, driving: bool) {
        for c in 0..N {
            let m = self.plant.measure(c, t, s, self.u[c].steer);
            if braking {
                let ctl = &mut self.controls[c];
                match &mut ctl.brake.controller {
                    BrakeController::External(b) => {
                        b.command = self.inputs.brake_torque_cmd_at(c).clamp(-self.plant.corners[c].actuator.torque_max, 0.0);
                    }
                    BrakeController::LoadProportional(b) => b.load = self.plant.corners[c].tire_load(&s.corners[c], s.body.x, s.body.v),
                    _ => {}
                }
                ctl.brake.tick(w, &m, &mut self.u[c].brake_torque_cmd);
            }
            if driving {
                self.drive_tick(c, w, &m);
            }
            if (braking || driving)
                && let Some(mc) = &mut self.controls[c].machine
            {
                let cs = &s.corners[c];
                mc.tick(w, braking, cs.theta, cs.omega, &cs.machine, &mut self.u[c].machine);
            }
        }
    }

    /// Corner `c`'s drive sample at window step `w`, when one is due: the torque command into
    /// the held inputs, realised by the machine's controller.
    fn drive_tick(&mut self, c: usize, w: u64, m: &Measurements) {
        let ctl = &mut self.controls[c];
        if let Some(d) = &mut ctl.drive
            && d.due(w)
            && let Some(machine) = &mut ctl.machine
        {
            let envelope = machine.envelope(m.v, self.plant.corners[c].r_e());
            let command = d.controller.sample(m, envelope);
            self.u[c].motor_torque_cmd = command;
            if d.controller.saturated() {
                self.saturated_time[c] += d.every as f64 * self.plan.dt;
            }
            machine.drive(command, m.v, &mut self.u[c].machine);
        }
    }

    /// The front wheels' steering angle \[rad\] at time `t` with the body in state `b`: the
    /// input's while set, else the scenario's ([`crate::control::steer::Steering::in_run`]);
    /// None for a body that does not steer.
    #[inline(always)]
    pub(super) fn steering(&self, in_window: bool, t: f64, b: &crate::plant::BodyState) -> Option<f64> {
        self.inputs.steer.or_else(|| Some(self.plan.steer?.in_run(in_window, t, b.gx, b.gy, b.psi, b.v)))
    }

    /// The ABS target of corner `c` if its brake is an ABS and the window brakes (`braking`),
    /// active at speed `v` \[m/s\] when `active_only`.
    #[inline(always)]
    pub(super) fn abs_of(&self, c: usize, braking: bool) -> Option<crate::control::SlipPid> {
        match &self.controls[c].brake.controller {
            BrakeController::AbsPid(p) if braking => Some(*p),
            _ => None,
        }
    }

    /// Advances by one step (module docs of [`super`]), sending the step's sample to `rec` at
    /// the output rate.
    #[allow(unsafe_code)]
    pub fn step(&mut self, rec: &mut dyn Recorder) -> Result<()> {
        #[cfg(target_arch = "x86_64")]
        if crate::simd::wide() {
            // SAFETY: `wide()` holds only when the processor has AVX2 and FMA (detected at run
            // time), the features `step_wide` is compiled for.
            return unsafe { self.step_wide(rec) };
        }
        self.step_baseline(rec)
    }

    /// [`Run::step`] compiled with AVX2 and FMA (module docs of [`crate::simd`]).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn step_wide(&mut self, rec: &mut dyn Recorder) -> Result<()> {
        self.step_body::<true>(rec)
    }

    /// [`Run::step`] in the baseline build.
    #[inline(always)]
    fn step_baseline(&mut self, rec: &mut dyn Recorder) -> Result<()> {
        self.step_body::<false>(rec)
    }

    /// The body of [`Run::step`], inlined into each of its builds (`WIDE`: the AVX2 one).
    #[inline(always)]
    fn step_body<const WIDE: bool>(&mut self, rec: &mut dyn Recorder) -> Result<()> {
        if let Some(e) = &self.failed {
            return Err(e.clone());
        }
        if self.end.is_some() {
            return Ok(());
        }
        let plan = self.plan;
        if plan.multirate && self.n >= plan.lead_in_steps {
            return self.macro_step::<WIDE>(rec);
        }
        let braking = matches!(plan.window, Window::Braking);
        let driving = self.driving();
        let lead = plan.lead_in_steps;
        let n = self.n;
        let in_window = n >= lead;
        let t = self.time();
        let dt = self.next_step_size();
        let mut s = self.s;
        if n == lead {
            self.x_onset = s.body.x;
            self.e_onset = s;
        }
        let hold = !in_window || !(braking || driving);
        for u in &mut self.u {
            u.hold_speed = hold;
        }
        if let Some(delta) = self.steering(in_window, t, &s.body) {
            // The front wheels (the first two corners) steer.
            for u in self.u.iter_mut().take(2) {
                u.steer = delta;
            }
        }
        self.plant.ensure_roads(s.body.x + 4.0 * dt * s.body.v.abs() + 1.0);
        if in_window {
            self.sample_controllers(n - lead, t, &s, braking, driving);
        }
        for (corner, (cs, u)) in self.plant.corners.iter().zip(s.corners.iter_mut().zip(&self.u)) {
            corner.apply_ideal_actuator(cs, u);
        }
        let mut ds = PlantState::default();
        let out = self.plant.derivative(&s, &self.u, &mut ds);
        let record = if in_window { (n - lead).is_multiple_of(plan.output_every) } else { n.is_multiple_of(plan.lead_in_output_every) };
        if record && rec.records() {
            rec.record(Sample::of(t, &s, &out, &self.u));
        }
        if in_window {
            self.acc.add(dt, &out.body, &s.body);
            for c in 0..N {
                let abs_on = self.abs_of(c, braking).filter(|p| p.active(s.body.v)).map(|p| p.target());
                let cs = &s.corners[c];
                let currents = self.plant.corners[c].phase_currents(cs);
                self.corner_acc[c].add(dt, &out.corners[c], s.body.v, cs.omega, &currents, abs_on);
            }
        }

        let prev = s;
        let mut x = Flat::of(&s);
        rk4_plant(&self.plant, &self.u, &mut x, dt, &Flat::of(&ds));
        let t_new = t + dt;
        let mut next = x.state();
        if let Err(e) = self.plant.check_step(t_new, &next, &self.limits) {
            self.failed = Some(e.clone());
            return Err(e);
        }
        for (corner, cs) in self.plant.corners.iter().zip(next.corners.iter_mut()) {
            corner.clamp_diodes(cs);
        }
        self.s = next;
        self.n += 1;
        let s = next.body;

        if !in_window {
            return Ok(());
        }
        if let Some(level) = self.speed_crossed(s.v) {
            // Interpolate the crossing inside the step.
            let frac = ((prev.body.v - level) / (prev.body.v - s.v)).clamp(0.0, 1.0);
            let duration = t_new - dt * (1.0 - frac);
            let distance = prev.body.x + frac * (s.x - prev.body.x) - self.x_onset;
            self.end = Some(self.crossing_end(level, duration, distance, t_new));
        } else if let Window::Cruise { duration, distance } = plan.window
            && (duration.is_some_and(|d| t_new >= d - 0.5 * dt) || distance.is_some_and(|d| s.x - self.x_onset >= d))
        {
            self.end = Some(End { stop: StopReason::WindowComplete, braking: None, reached: None, t: t_new });
        } else if t_new >= plan.t_max - 0.5 * dt {
            self.end = Some(End { stop: StopReason::TimeLimit, braking: None, reached: None, t: t_new });
        }
        Ok(())
    }

    /// Steps until the time reaches `t` \[s\] or the window ends (see
    /// [`super::Stepper::advance_to`]).
    pub fn advance_to(&mut self, t: f64, rec: &mut dyn Recorder) -> Result<()> {
        self.advance_toward(t, u64::MAX, rec).map(|_| ())
    }

    /// [`Run::advance_to`] in at most `budget` steps: whether `t` (or the end) was reached. The
    /// steps are the same however the advance is split.
    pub fn advance_toward(&mut self, t: f64, budget: u64, rec: &mut dyn Recorder) -> Result<bool> {
        let target = self.step_index(t)?;
        if target < self.n && self.end.is_none() {
            return Err(invalid("t", t, format!("a time not before the current time {} s", self.time())));
        }
        let mut taken = 0;
        while self.n < target && self.end.is_none() {
            if taken == budget {
                return Ok(false);
            }
            self.step(rec)?;
            taken += 1;
        }
        Ok(true)
    }

    /// The step count at which the time is `t`, if `t` is on the grid.
    fn step_index(&self, t: f64) -> Result<u64> {
        let plan = &self.plan;
        let lead = plan.lead_in_steps;
        let t0 = -(lead as f64) * plan.lead_in_dt;
        let h_window = plan.dt * plan.macro_every as f64;
        let (k, base, h) = if t >= 0.0 { (t / h_window, lead, h_window) } else { ((t - t0) / plan.lead_in_dt, 0, plan.lead_in_dt) };
        let whole = k.round();
        if !t.is_finite() || t < t0 - 1e-6 * h || (k - whole).abs() > 1e-6 * whole.max(1.0) {
            return Err(invalid(
                "t",
                t,
                format!("a time on the step grid: from {t0} s in steps of {} s, then from 0 s in steps of {h_window} s", plan.lead_in_dt),
            ));
        }
        let scale = if t >= 0.0 { plan.macro_every } else { 1 };
        Ok(base + whole.max(0.0) as u64 * scale)
    }

    /// Ends the run: records the final sample into `rec` and returns the metrics over the
    /// window (see [`super::Stepper::finish`]).
    pub fn finish(self, rec: &mut dyn Recorder) -> Outcome {
        let unfinished = if self.failed.is_some() { StopReason::Failed } else { StopReason::Incomplete };
        let end = self.end.unwrap_or(End { stop: unfinished, braking: None, reached: None, t: self.time() });
        let s = self.s;
        let mut ds = PlantState::default();
        let out: PlantOutputs<N> = self.plant.derivative(&s, &self.u, &mut ds);
        if rec.records() {
            rec.record(Sample::of(end.t, &s, &out, &self.u));
        }
        let mut acc = self.acc;
        let mut corner_acc = self.corner_acc;
        let dt = self.plan.dt;
        for ((corner, ca), pending) in self.plant.corners.iter().zip(corner_acc.iter_mut()).zip(&self.pending) {
            for sub in pending {
                super::multirate::add_sub_step(ca, corner.machine(), dt, sub);
            }
        }
        if self.ride_pending > 0.0 {
            acc.add(self.ride_pending, &out.body, &s.body);
            for (ca, o) in corner_acc.iter_mut().zip(&out.corners) {
                ca.add_ride(self.ride_pending, o, s.body.v);
            }
        }
        let distance = end.braking.map(|b| b.distance).or(end.reached.map(|r| r.1)).unwrap_or(s.body.x - self.x_onset);
        let e0 = &self.e_onset;
        // The stored magnetic energy depends on the currents and the angle only: the onset's
        // from a fresh evaluation there.
        let onset = self.plant.derivative(e0, &[Inputs::default(); N], &mut PlantState::default());
        let vehicle = acc.finish(self.plan.v0, distance, end.braking);
        let mut metrics = Metrics { vehicle, corners: Vec::with_capacity(N) };
        let mut corner_facts = Vec::with_capacity(N);
        let mut bus = None;
        #[allow(clippy::needless_range_loop)] // the loop indexes several per-corner arrays at once
        for c in 0..N {
            let (cs, c0) = (&s.corners[c], &e0.corners[c]);
            let corner = &self.plant.corners[c];
            let energy = MotorEnergy {
                electrical: cs.energy_electrical - c0.energy_electrical,
                copper: cs.energy_copper - c0.energy_copper,
                mechanical: cs.energy_mechanical - c0.energy_mechanical,
                magnetic: out.corners[c].motor.magnetic_energy - onset.corners[c].motor.magnetic_energy,
            };
            let machine = corner.machine();
            let facts =
                MachineFacts { air_gap: machine.and_then(Machine::air_gap), electrics: machine.is_none_or(Machine::has_electrics), energy };
            let mut m = corner_acc[c].finish(acc.time(), self.targets[c], facts);
            let drive = self.controls[c].drive.as_ref();
            if drive.is_some() {
                m.drive_saturated_s = Some(self.saturated_time[c]);
                // Summed from the first corner's (one corner's is its own, to the bit).
                bus = Some(bus.map_or(energy.electrical, |b: f64| b + energy.electrical));
            }
            corner_facts.push(CornerFacts {
                drive: drive.map(|d| (d.controller.demand(), self.saturated_time[c])),
                fitted_current_max: machine.and_then(Machine::srm).map(|m| m.magnetics.fitted_current_max()),
                tire_fit: corner_acc[c].fit_tally(),
            });
            metrics.corners.push(m);
        }
        if let Some(electrical) = bus
            && distance > 0.0
            && self.plant.corners.iter().all(|c| c.machine().is_some_and(Machine::has_electrics))
        {
            metrics.vehicle.energy_per_km_wh = Some(electrical / 3600.0 / (distance / 1000.0));
        }
        if self.plant.body.pitch().is_some() {
            metrics.vehicle.peak_pitch_rad = Some(acc.peak_pitch().abs());
            metrics.vehicle.pitch_at_peak_rad = Some(acc.peak_pitch());
            // The front axle's corners are the first half (front, then rear).
            let braked = |m: &crate::metrics::CornerMetrics| m.hydraulic_brake_energy_j + m.motor_braking_energy_j;
            let total: f64 = metrics.corners.iter().map(braked).sum();
            let front: f64 = metrics.corners[..N / 2].iter().map(braked).sum();
            if total > 0.0 {
                metrics.vehicle.front_brake_energy_share = Some(front / total);
            }
        }
        if self.plant.body.plane().is_some() {
            let (yaw_rate, roll, lateral) = acc.peak_plane();
            let v = &mut metrics.vehicle;
            (v.peak_yaw_rate_rad_s, v.peak_roll_rad, v.peak_lateral_accel_m_s2) = (Some(yaw_rate), Some(roll), Some(lateral));
            v.lateral_deviation_m = Some(self.s.body.gy - self.e_onset.body.gy);
            v.heading_change_rad = Some(self.s.body.psi - self.e_onset.body.psi);
        }
        if let Some((duration, reached_distance)) = end.reached {
            metrics.vehicle.acceleration_time_s = Some(duration);
            metrics.vehicle.acceleration_distance_m = Some(reached_distance);
            if let Window::Acceleration { target } = self.plan.window {
                metrics.vehicle.mean_acceleration_m_s2 = Some((target - self.plan.v0) / duration);
            }
        }
        let facts = RunFacts {
            v0: self.plan.v0,
            braking: matches!(self.plan.window, Window::Braking),
            cruise: matches!(self.plan.window, Window::Cruise { .. }),
        };
        let warnings = warnings::check(facts, &metrics, &corner_facts);
        Outcome { metrics, stop: end.stop, final_state: State::of(&s), steps: self.n, warnings, failure: self.failed }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plant::Body;
    use crate::{Integrator, Scenario};

    /// The model of `n` copies of the quarter car `sim`'s corner side by side under one body
    /// that heaves, of `n` times its masses and frontal area: each corner then carries what the
    /// quarter car's does, and every force on the body is `n` times the quarter car's (exact in
    /// floating point for `n` = 2, a power of two).
    fn side_by_side<const N: usize>(sim: &super::super::Simulation) -> Model<N> {
        let q = sim.quarter().expect("a quarter car");
        let (body, corner) = (q.plant.body(), &q.plant.corners()[0]);
        let n = N as f64;
        // The body of N corners: N times the sprung mass, each unsprung mass scaled so that the
        // sum is N times the quarter car's in the quarter car's order of summation.
        let scaled: Vec<f64> = corner.suspension().unsprung_masses().iter().map(|m| n * m).collect();
        let aero = crate::plant::Aero { area: n * body.aero().area, ..*body.aero() };
        let big = Body::new(n * body.sprung_mass(), scaled, aero, body.slope());
        assert_eq!(big.mass().to_bits(), (n * body.mass()).to_bits());
        Model {
            plant: Plant::new(big, std::array::from_fn(|_| corner.clone())),
            controls: std::array::from_fn(|_| q.controls[0].clone()),
            uemf_stability_ratio: q.uemf_stability_ratio,
            plan: q.plan,
            phases: q.phases,
            lead_in_key: None,
        }
    }

    /// The plant's seam: two corners under one body, each the quarter car's corner, the body
    /// twice the quarter car's, run as the quarter car runs, to the last bit: every vehicle
    /// metric, every corner's metrics (each the quarter car's corner's), the stop and the step
    /// count, for both structures, both integrators, braking with the UEMF and eccentricity.
    #[test]
    fn two_corners_under_a_doubled_body_are_the_quarter_car_to_the_bit() {
        for (structure, integrator) in [
            (crate::suspension::Structure::Traditional, Integrator::Multirate),
            (crate::suspension::Structure::Dvas, Integrator::Multirate),
            (crate::suspension::Structure::Traditional, Integrator::Reference),
        ] {
            let mut s = Scenario::default();
            s.suspension.structure = structure;
            s.simulation.integrator = integrator;
            s.motor.eccentricity.static_x = 0.4;
            s.manoeuvre = crate::Manoeuvre::EmergencyBraking { speed_kmh: 60.0, lead_in_s: 0.3 };
            let sim = s.build().unwrap();
            let one = sim.run(&mut super::super::NoRecorder).unwrap();
            let two = side_by_side::<2>(&sim).run(&mut super::super::NoRecorder, None).unwrap();
            assert_eq!(two.stop, one.stop);
            assert_eq!(two.steps, one.steps);
            assert_eq!(format!("{:?}", two.metrics.vehicle), format!("{:?}", one.metrics.vehicle), "{structure:?} {integrator:?}");
            assert_eq!(two.metrics.corners.len(), 2);
            for c in &two.metrics.corners {
                assert_eq!(format!("{c:?}"), format!("{:?}", one.metrics.corner()), "{structure:?} {integrator:?}");
            }
            assert!(one.metrics.vehicle.braking_distance_m.unwrap() > 10.0 && one.metrics.corner().uemf_longitudinal_mean_n > 100.0);
        }
    }
}

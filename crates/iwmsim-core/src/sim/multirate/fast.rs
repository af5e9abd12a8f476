//! The fast group of a multirate macro step (module docs of [`super`]): one corner's machine
//! and wheel over the macro step's K fine sub-steps, for any machine. What a machine does in a
//! sub-step (its node's evaluation, its controller inside the step, its slots' update) is its
//! [`FastMachine`]; the wheel's update is the same for every machine ([`Corner::advance_wheel`]).
//!
//! Each machine's fast group is compiled for its kind (and the SRM's for its phase count): the
//! macro step is chosen by [`Kind`] once per step, as the SRM's phase count was before machines
//! had an interface, so the SRM's sub-step is the same code.

use super::parts::{
    E_CU, E_ELEC, E_MECH, FAST_LEN, FastFit, HYD, KAPPA, Linear, Moments, Nodes, OMEGA, SlowTrend, THETA, slots_mut, slots_of,
};
use super::transient::{Tangent, TransientNode};
use crate::control::{Sampled, SlipPid};
use crate::metrics::CornerAccumulator;
use crate::motor::srm::fast::{CurrentUpdate, evaluate_node};
use crate::motor::srm::{CurrentChopper, Electrics, MAX_PHASES, PhaseSwitch, Srm};
use crate::motor::{MACHINE_SLOTS, Machine, MachineCommand, MachineControl, MapCommand, MapMachine, MotorOutputs};
use crate::plant::{Corner, CornerState, Inputs, Wheel, WheelVelocity};

/// A machine's part of the fast group (module docs).
pub(crate) trait FastMachine {
    /// What one node's evaluation yields.
    type Node: Copy + Default;
    /// How many of the machine's pull factors couple into the slow group (the SRM's phases).
    const PULLS: usize;

    /// The node at rotor angle `theta` \[rad\] with the fast state `y`: the machine evaluated
    /// there, into `node` (in place: an SRM's node is 376 bytes).
    fn node<const WIDE: bool>(&mut self, theta: f64, y: &[f64; FAST_LEN], node: &mut Self::Node);

    /// The node corrected (but at the macro step's first node) onto what the last sub-step's
    /// update aimed at, in place, with the slots of `y`.
    fn correct(&self, node: &mut Self::Node, y: &mut [f64; FAST_LEN]);

    /// The machine's controller inside the macro step, at window step `step` (the SRM's
    /// chopper, when it runs), with the node `node` at angle `theta` \[rad\] and fast state `y`:
    /// the node evaluated again where the controller changed what it depends on.
    fn control<const WIDE: bool>(&mut self, node: &mut Self::Node, step: u64, theta: f64, y: &[f64; FAST_LEN]);

    /// T_m \[N·m\] at the node.
    fn torque(node: &Self::Node) -> f64;

    /// The pull factors at the node (the SRM's g_k \[N·m\]; zero for a machine without a UEMF).
    fn pull(node: &Self::Node) -> [f64; MACHINE_SLOTS];

    /// The phase currents \[A\] of the fast state `y` (zero for a machine without electrics).
    fn currents(y: &[f64; FAST_LEN]) -> [f64; MACHINE_SLOTS];

    /// The machine's outputs at the node at wheel speed `omega` \[rad/s\] and stator–rotor
    /// offset `offset` \[m\] (the derivative at the macro step's start).
    fn outputs(&self, node: &Self::Node, omega: f64, offset: f64) -> MotorOutputs;

    /// The machine's slots over one sub-step `dt` \[s\] from the node: returns the electrical and
    /// copper powers \[W\] over the step.
    fn advance(&mut self, node: &Self::Node, y: &mut [f64; FAST_LEN], dt: f64) -> (f64, f64);

    /// The machine's command at the end of the macro step (held into the next).
    fn command(&self) -> MachineCommand;
}

/// A kind of machine, as the macro step is compiled for it: it makes the corner's
/// [`FastMachine`] for one macro step.
pub(crate) trait Kind {
    /// The fast group's machine.
    type Fast<'a>: FastMachine;

    /// Corner `corner`'s machine for one macro step of fine step `dt` \[s\], with its held
    /// `command` and its controllers `control`, which run inside the step when `controlled`.
    fn fast<'a>(
        corner: &'a Corner,
        control: Option<&'a mut MachineControl>,
        command: MachineCommand,
        controlled: bool,
        dt: f64,
    ) -> Self::Fast<'a>;
}

/// The SRM of `M` phases.
#[derive(Debug)]
pub(crate) struct SrmKind<const M: usize>;

/// The map machine.
#[derive(Debug)]
pub(crate) struct MapKind;

/// No machine.
#[derive(Debug)]
pub(crate) struct NoKind;

/// The SRM's fast group: its current update ([`crate::motor::srm::fast`]), its converter's
/// switches, the phases' electrical positions at the last node and, when it runs inside the
/// step, its chopper.
pub(crate) struct SrmFast<'a, const M: usize> {
    srm: &'a Srm,
    update: CurrentUpdate<M>,
    switches: [PhaseSwitch; MAX_PHASES],
    angles: [f64; MAX_PHASES],
    chopper: Option<&'a mut Sampled<CurrentChopper>>,
}

impl<const M: usize> Kind for SrmKind<M> {
    type Fast<'a> = SrmFast<'a, M>;

    #[inline(always)]
    fn fast<'a>(
        corner: &'a Corner,
        control: Option<&'a mut MachineControl>,
        command: MachineCommand,
        controlled: bool,
        _dt: f64,
    ) -> SrmFast<'a, M> {
        let Some(Machine::Srm(srm)) = corner.machine() else { unreachable!("the SRM kind is chosen for an SRM") };
        let chopper = match control {
            Some(MachineControl::Srm(c)) if controlled => Some(&mut c.chopper),
            _ => None,
        };
        SrmFast { srm, update: CurrentUpdate::default(), switches: command.switches(), angles: [0.0; MAX_PHASES], chopper }
    }
}

impl<const M: usize> FastMachine for SrmFast<'_, M> {
    type Node = Electrics;
    const PULLS: usize = M;

    #[inline(always)]
    fn node<const WIDE: bool>(&mut self, theta: f64, y: &[f64; FAST_LEN], e: &mut Electrics) {
        // The phases' electrical positions, formed once for the motor and the chopper.
        self.angles = self.srm.topology.phase_angles_m::<M>(theta + self.srm.initial_angle);
        evaluate_node::<M, WIDE>(self.srm, theta, &self.angles, y[OMEGA], slots_of(y), &self.switches, e)
    }

    #[inline(always)]
    fn correct(&self, e: &mut Electrics, y: &mut [f64; FAST_LEN]) {
        self.update.correct(self.srm, e, slots_mut(y));
    }

    #[inline(always)]
    fn control<const WIDE: bool>(&mut self, e: &mut Electrics, step: u64, theta: f64, y: &[f64; FAST_LEN]) {
        if let Some(c) = &mut self.chopper {
            let currents = slots_of(y);
            c.tick_at::<M>(step, &self.angles, y[OMEGA], currents, &mut self.switches);
            // A phase switched on from rest was not evaluated (a de-energised motor returns
            // nothing): evaluate again with the new switches.
            self.update.switched::<WIDE>(self.srm, e, theta, &self.angles, y[OMEGA], currents, &self.switches);
        }
    }

    #[inline(always)]
    fn torque(e: &Electrics) -> f64 {
        e.torque
    }

    #[inline(always)]
    fn pull(e: &Electrics) -> [f64; MACHINE_SLOTS] {
        e.pull
    }

    #[inline(always)]
    fn currents(y: &[f64; FAST_LEN]) -> [f64; MACHINE_SLOTS] {
        *slots_of(y)
    }

    #[inline(always)]
    fn outputs(&self, e: &Electrics, omega: f64, offset: f64) -> MotorOutputs {
        self.srm.outputs(e, omega, offset)
    }

    #[inline(always)]
    fn advance(&mut self, e: &Electrics, y: &mut [f64; FAST_LEN], dt: f64) -> (f64, f64) {
        // The currents: dψ/dt = U − R i by the midpoint rule gives the flux the next node's
        // current is corrected onto; the Euler prediction of the current is where it is
        // evaluated.
        let omega = y[OMEGA];
        self.update.advance(self.srm, e, slots_mut(y), omega, &self.switches, dt)
    }

    #[inline(always)]
    fn command(&self) -> MachineCommand {
        MachineCommand::Srm(self.switches)
    }
}

/// The map machine's fast group: the lag over each sub-step by its exact solution towards the
/// target at the sub-step's start.
pub(crate) struct MapFast<'a> {
    map: &'a MapMachine,
    command: MapCommand,
    /// e^{−dt/τ}.
    decay: f64,
}

impl Kind for MapKind {
    type Fast<'a> = MapFast<'a>;

    #[inline(always)]
    fn fast<'a>(
        corner: &'a Corner,
        _control: Option<&'a mut MachineControl>,
        command: MachineCommand,
        _controlled: bool,
        dt: f64,
    ) -> MapFast<'a> {
        let Some(Machine::Map(map)) = corner.machine() else { unreachable!("the map kind is chosen for a map machine") };
        MapFast { map, command: command.map(), decay: (-dt / map.time_constant).exp() }
    }
}

impl FastMachine for MapFast<'_> {
    type Node = f64;
    const PULLS: usize = 0;

    #[inline(always)]
    fn node<const WIDE: bool>(&mut self, _theta: f64, y: &[f64; FAST_LEN], torque: &mut f64) {
        *torque = y[0];
    }

    #[inline(always)]
    fn correct(&self, _torque: &mut f64, _y: &mut [f64; FAST_LEN]) {}

    #[inline(always)]
    fn control<const WIDE: bool>(&mut self, _node: &mut f64, _step: u64, _theta: f64, _y: &[f64; FAST_LEN]) {}

    #[inline(always)]
    fn torque(node: &f64) -> f64 {
        *node
    }

    #[inline(always)]
    fn pull(_node: &f64) -> [f64; MACHINE_SLOTS] {
        [0.0; MACHINE_SLOTS]
    }

    #[inline(always)]
    fn currents(_y: &[f64; FAST_LEN]) -> [f64; MACHINE_SLOTS] {
        [0.0; MACHINE_SLOTS]
    }

    #[inline(always)]
    fn outputs(&self, node: &f64, omega: f64, _offset: f64) -> MotorOutputs {
        MotorOutputs { torque: *node, power_mechanical: *node * omega, ..MotorOutputs::default() }
    }

    #[inline(always)]
    fn advance(&mut self, _node: &f64, y: &mut [f64; FAST_LEN], _dt: f64) -> (f64, f64) {
        let target = self.map.target(y[OMEGA], self.command);
        y[0] = target + (y[0] - target) * self.decay;
        (0.0, 0.0)
    }

    #[inline(always)]
    fn command(&self) -> MachineCommand {
        MachineCommand::Map(self.command)
    }
}

/// No machine's fast group: no torque, no slots.
pub(crate) struct NoFast;

impl Kind for NoKind {
    type Fast<'a> = NoFast;

    #[inline(always)]
    fn fast<'a>(
        _corner: &'a Corner,
        _control: Option<&'a mut MachineControl>,
        _command: MachineCommand,
        _controlled: bool,
        _dt: f64,
    ) -> NoFast {
        NoFast
    }
}

impl FastMachine for NoFast {
    type Node = ();
    const PULLS: usize = 0;

    #[inline(always)]
    fn node<const WIDE: bool>(&mut self, _theta: f64, _y: &[f64; FAST_LEN], _node: &mut ()) {}

    #[inline(always)]
    fn correct(&self, _node: &mut (), _y: &mut [f64; FAST_LEN]) {}

    #[inline(always)]
    fn control<const WIDE: bool>(&mut self, _node: &mut (), _step: u64, _theta: f64, _y: &[f64; FAST_LEN]) {}

    #[inline(always)]
    fn torque(_node: &()) -> f64 {
        0.0
    }

    #[inline(always)]
    fn pull(_node: &()) -> [f64; MACHINE_SLOTS] {
        [0.0; MACHINE_SLOTS]
    }

    #[inline(always)]
    fn currents(y: &[f64; FAST_LEN]) -> [f64; MACHINE_SLOTS] {
        *slots_of(y)
    }

    #[inline(always)]
    fn outputs(&self, _node: &(), _omega: f64, _offset: f64) -> MotorOutputs {
        MotorOutputs::default()
    }

    #[inline(always)]
    fn advance(&mut self, _node: &(), _y: &mut [f64; FAST_LEN], _dt: f64) -> (f64, f64) {
        (0.0, 0.0)
    }

    #[inline(always)]
    fn command(&self) -> MachineCommand {
        MachineCommand::Off
    }
}

/// What the metrics need of one fine sub-step of a macro step, at its start.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct SubStep {
    pub pull: [f64; MACHINE_SLOTS],
    pub slip: f64,
    pub brake_torque: f64,
    pub omega: f64,
    pub torque: f64,
    pub currents: [f64; MACHINE_SLOTS],
    pub abs_target: Option<f64>,
    pub offset: f64,
}

/// Adds the wheel and UEMF metrics of the sub-step `sub` of length `dt` \[s\] of a corner whose
/// machine is `machine` to its accumulator `acc`.
#[inline(always)]
pub(crate) fn add_sub_step(acc: &mut CornerAccumulator, machine: Option<&Machine>, dt: f64, sub: &SubStep) {
    acc.add_wheel(dt, sub.slip, sub.brake_torque, sub.omega, sub.torque, &sub.currents, sub.abs_target);
    match machine {
        Some(Machine::Srm(motor)) => {
            let (ex, ey) = motor.eccentricities(sub.offset);
            let (f_uv, f_ul) = if sub.pull == [0.0; MACHINE_SLOTS] { (0.0, 0.0) } else { motor.forces(&sub.pull, ex, ey) };
            acc.add_uemf(dt, f_uv, f_ul, ex, ey);
        }
        _ => acc.add_uemf(dt, 0.0, 0.0, 0.0, 0.0),
    }
}

/// Where a corner's fast group of a multirate macro step starts (module docs of [`super`]).
#[derive(Debug, Clone, Copy)]
pub(crate) struct FastStart<'a> {
    /// The corner's state at the macro step's start.
    pub s: &'a CornerState,
    /// The start's step in the window.
    pub w: u64,
    /// The macro step's sub-steps.
    pub k: usize,
    /// The fine step \[s\].
    pub dt: f64,
    /// The ABS while braking.
    pub abs: Option<SlipPid>,
    /// The slow quantities the corner sees over the macro step.
    pub trend: SlowTrend,
    /// ω̇ at the start \[rad/s²\], by which the angle the machine sees is extrapolated.
    pub alpha: f64,
}

/// The angle the machine and its controller see at `tau` \[s\] into the macro step, extrapolated
/// from its start (module docs of [`super`]): it does not wait for the wheel's sub-steps.
#[inline(always)]
pub(crate) fn angle_at(s: &CornerState, alpha: f64, tau: f64) -> f64 {
    s.theta + tau * (s.omega + 0.5 * tau * alpha)
}

/// The corner's buffers of a fast group: its held inputs, its metrics and its sub-steps (this
/// macro step's, and the last one's still to be added).
pub(crate) struct FastBuffers<'a> {
    pub u: &'a mut Inputs,
    pub acc: &'a mut CornerAccumulator,
    pub subs: &'a mut Vec<SubStep>,
    pub pending: &'a mut Vec<SubStep>,
}

/// What a fast group carries from one sub-step to the next (besides the machine's own state):
/// the fast state, the last node's torque and the running fits.
struct FastLoop {
    y: [f64; FAST_LEN],
    /// The friction curve's tangent over the macro step, with transient slip on.
    tangent: Tangent,
    torque_prev: f64,
    nodes: Nodes,
    fit_mu: Moments,
    fit_mu_y: Moments,
    fit_wheel_torque: Moments,
    fit_pull: [Moments; MACHINE_SLOTS],
}

/// A corner's fast group of a macro step from `start`, its node `e` holding the first node
/// (evaluated before, for the derivative at the start; each sub-step's is then evaluated into
/// it): fills the sub-steps' records, adds the last macro step's per-sub-step metrics on the
/// way, holds the machine's command at the end into the inputs, and returns the fast state at
/// the end and the fitted fast quantities the slow group sees.
#[inline(always)]
pub(crate) fn fast_group<F: FastMachine, const WIDE: bool, const TRANSIENT: bool, const LATERAL: bool>(
    corner: &Corner,
    machine: &mut F,
    e: &mut F::Node,
    start: &FastStart<'_>,
    mut b: FastBuffers<'_>,
) -> ([f64; FAST_LEN], FastFit) {
    let FastStart { s, k, dt, .. } = *start;
    let tangent = match corner.relaxation() {
        Some(r) if TRANSIENT => Tangent::new(corner, r, start),
        _ => Tangent::default(),
    };
    let mut l = FastLoop {
        y: super::parts::fast_of(s),
        tangent,
        torque_prev: f64::NAN,
        nodes: Nodes::default(),
        fit_mu: Moments::default(),
        fit_mu_y: Moments::default(),
        fit_wheel_torque: Moments::default(),
        fit_pull: [Moments::default(); MACHINE_SLOTS],
    };
    b.subs.clear();
    // One node, evaluated in place, and one call of the sub-step: a second inlined copy of it
    // doubles the loop's code, which then no longer fits the instruction cache
    // (docs/PERFORMANCE.md).
    for j in 0..=k {
        if j > 0 {
            machine.node::<WIDE>(angle_at(s, start.alpha, j as f64 * dt), &l.y, e);
            machine.correct(e, &mut l.y);
        }
        if !sub_step::<F, WIDE, TRANSIENT, LATERAL>(corner, machine, start, &mut b, &mut l, j, e) {
            break;
        }
    }
    let FastBuffers { u, acc, pending, .. } = b;
    // What is left of the last macro step's metrics (a longer one than this).
    for sub in pending.get(k..).unwrap_or(&[]) {
        add_sub_step(acc, corner.machine(), dt, sub);
    }
    pending.clear();
    u.machine = machine.command();
    // Lanes past the machine's pull factors have no nodes: their pull is zero.
    let fit = FastFit {
        mu: l.fit_mu.fit(&l.nodes),
        mu_y: if LATERAL { l.fit_mu_y.fit(&l.nodes) } else { Linear::default() },
        wheel_torque: l.fit_wheel_torque.fit(&l.nodes),
        pull: std::array::from_fn(|p| if p < F::PULLS { l.fit_pull[p].fit(&l.nodes) } else { Linear::default() }),
    };
    (l.y, fit)
}

/// Sub-step `j` of a fast group from its node `e` (module docs of [`super`]): the machine's
/// controller, the wheel, the machine's slots and the records; at the macro step's last node
/// only its share of the fits. Returns whether the fast group goes on.
#[allow(clippy::needless_range_loop)] // the loops index several per-phase arrays at once
#[inline(always)]
fn sub_step<F: FastMachine, const WIDE: bool, const TRANSIENT: bool, const LATERAL: bool>(
    corner: &Corner,
    machine: &mut F,
    start: &FastStart<'_>,
    b: &mut FastBuffers<'_>,
    l: &mut FastLoop,
    j: usize,
    e: &mut F::Node,
) -> bool {
    let FastStart { s, w, k, dt, abs, trend, alpha } = *start;
    let u = &*b.u;
    let half = 0.5 * k as f64 * dt;
    let tau = j as f64 * dt;
    let y = &mut l.y;
    let (v_tau, f_z_tau) = trend.at(tau);
    // The node's trapezoid weight over the macro step.
    let weight = if j == 0 || j == k { 0.5 * dt } else { dt };
    let relaxation = if TRANSIENT { corner.relaxation() } else { None };
    if j == k {
        let (wz, mu_y) = match relaxation {
            Some(r) => (corner.transient_node(r, &l.tangent, v_tau, y, f_z_tau, F::torque(e), u).wheel, 0.0),
            None if LATERAL => {
                let wv = WheelVelocity { v_x: v_tau, v_y: trend.lateral_at(tau) };
                let slip_y = corner.lateral_slip(wv, y[KAPPA]);
                corner.wheel_combined(wv, slip_y, y[OMEGA], y[HYD], f_z_tau, F::torque(e), u)
            }
            None => (corner.wheel(v_tau, y[OMEGA], y[HYD], f_z_tau, F::torque(e), u), 0.0),
        };
        l.nodes.add(weight, half);
        l.fit_mu.add(weight, wz.mu, half);
        if LATERAL {
            l.fit_mu_y.add(weight, mu_y, half);
        }
        l.fit_wheel_torque.add(weight, wz.wheel_torque, half);
        let pull = F::pull(e);
        for p in 0..F::PULLS {
            l.fit_pull[p].add(weight, pull[p], half);
        }
        y[E_MECH] += weight * F::torque(e) * y[OMEGA];
        return false;
    }
    if j > 0 {
        machine.control::<WIDE>(e, w + j as u64, angle_at(s, alpha, tau), y);
    }
    let torque = F::torque(e);
    let pull = F::pull(e);
    // The wheel at the node: with transient slip on the macro step's tangent of the curve,
    // without it the curve itself (and its slope, for the update).
    let mut mu_y = 0.0;
    let (wa, node) = match relaxation {
        Some(r) => {
            let n = corner.transient_node(r, &l.tangent, v_tau, y, f_z_tau, torque, u);
            (n.wheel, Node::Transient(n))
        }
        None => {
            let (slip_a, dslip) = corner.slip_slope(v_tau, y[OMEGA]);
            let (mu_a, mu_slope) = if LATERAL {
                let slip_y = corner.lateral_slip(WheelVelocity { v_x: v_tau, v_y: trend.lateral_at(tau) }, y[KAPPA]);
                let (mu_x, d, m_y) = corner.combined_slope_at(slip_a, slip_y, f_z_tau);
                mu_y = m_y;
                (mu_x, d)
            } else {
                corner.friction.mu_slope(slip_a, f_z_tau)
            };
            let wa = corner.wheel_at(slip_a, mu_a, y[OMEGA], y[HYD], f_z_tau, torque, u);
            (wa, Node::Kinematic(WheelNode { wheel: wa, dslip, dmu: mu_slope, f_z: f_z_tau }))
        }
    };
    b.subs.push(SubStep {
        pull,
        slip: wa.slip,
        brake_torque: wa.brake_torque,
        omega: y[OMEGA],
        torque,
        currents: F::currents(y),
        abs_target: abs.as_ref().filter(|p| p.active(v_tau)).map(|p| p.target()),
        offset: 0.0,
    });
    l.nodes.add(weight, tau - half);
    l.fit_mu.add(weight, wa.mu, tau - half);
    if LATERAL {
        l.fit_mu_y.add(weight, mu_y, tau - half);
    }
    l.fit_wheel_torque.add(weight, wa.wheel_torque, tau - half);
    for p in 0..F::PULLS {
        l.fit_pull[p].add(weight, pull[p], tau - half);
    }
    y[E_MECH] += weight * torque * y[OMEGA];
    let (energy_e, energy_cu) = machine.advance(e, y, dt);
    y[E_ELEC] += dt * energy_e;
    y[E_CU] += dt * energy_cu;
    // The last macro step's metrics, one sub-step per sub-step.
    if let Some(sub) = b.pending.get(j) {
        add_sub_step(b.acc, corner.machine(), dt, sub);
    }
    // The wheel by the linearly implicit trapezoid rule, the inputs at the sub-step's middle
    // and the motor torque there extrapolated from the last two nodes.
    let torque_mid = if l.torque_prev.is_nan() { torque } else { 1.5 * torque - 0.5 * l.torque_prev };
    l.torque_prev = torque;
    let (v_mid, f_z_mid) = trend.at(tau + 0.5 * dt);
    if LATERAL && let Some(sigma) = corner.tire().relaxation.lateral_length {
        // The relaxed lateral slip σ_y ṡ' + |v_x| s' = v_y by the trapezoid rule, the speeds
        // at the sub-step's middle (second order, A-stable; docs/MODEL.md §16).
        let a = 0.5 * v_mid.abs() * dt / sigma;
        y[KAPPA] = (y[KAPPA] * (1.0 - a) + dt * trend.lateral_at(tau + 0.5 * dt) / sigma) / (1.0 + a);
    }
    match (node, relaxation) {
        (Node::Kinematic(node), _) => corner.advance_wheel(&node, (v_mid, f_z_mid, torque_mid), u, dt, y),
        (Node::Transient(node), Some(r)) => corner.advance_transient(r, &l.tangent, &node, (v_mid, f_z_mid, torque_mid), u, dt, y),
        (Node::Transient(_), None) => unreachable!("a transient node comes with its relaxation"),
    }
    true
}

/// The wheel at a fast node, as its update needs it.
enum Node {
    /// Without transient slip ([`Corner::advance_wheel`]).
    Kinematic(WheelNode),
    /// With it ([`Corner::advance_transient`]).
    Transient(TransientNode),
}

/// The wheel at a fast node, as [`Corner::advance_wheel`] needs it: its [`Wheel`], the slip's
/// derivative ∂λ/∂ω \[s/rad\] ([`Corner::slip_slope`]), the friction curve's dμ/dλ there and
/// the load F_z \[N\].
#[derive(Debug, Clone, Copy)]
pub(crate) struct WheelNode {
    pub wheel: Wheel,
    pub dslip: f64,
    pub dmu: f64,
    pub f_z: f64,
}

impl Corner {
    /// The wheel over one fine step `dt` \[s\] from `node` (docs/MODEL.md §8, "The wheel"):
    /// ω by the linearly implicit trapezoid rule, a one-stage Rosenbrock method, second order
    /// and A-stable, `ω_{j+1} = ω_j + Δt f(t_j + Δt/2, ω_j) / (1 − ½ Δt ∂f/∂ω)`, with f the
    /// wheel's ω̇ at the inputs of the step's middle `(v, F_z, T_m)` (\[m/s\], \[N\], \[N·m\])
    /// and ∂f/∂ω at the node ([`Corner::wheel_stiffness`]); T_hyd by the explicit midpoint rule
    /// (its equation is linear: Heun's result); θ by the trapezoid of ω. μ at the middle is the
    /// node's plus its slope times the change of slip, an error second order in that change.
    /// Updates ω, θ and T_hyd in the fast state `y`.
    #[inline(always)]
    pub(crate) fn advance_wheel(
        &self,
        node: &WheelNode,
        (v_mid, f_z_mid, torque_mid): (f64, f64, f64),
        u: &Inputs,
        dt: f64,
        y: &mut [f64; FAST_LEN],
    ) {
        let a = &node.wheel;
        let omega = y[OMEGA];
        let hyd_mid = y[HYD] + 0.5 * dt * a.d_hydraulic;
        let slip_m = self.slip(v_mid, omega);
        let m = self.wheel_at(slip_m, a.mu + node.dmu * (slip_m - a.slip), omega, hyd_mid, f_z_mid, torque_mid, u);
        // The step's gain Δt / (1 − ½ Δt ∂f/∂ω) is formed beside the middle's rate, not after it.
        let gain = dt / (1.0 - 0.5 * dt * self.wheel_stiffness(node.dslip, node.dmu, omega, y[HYD], node.f_z, u));
        let omega_new = omega + gain * m.d_omega;
        y[THETA] += 0.5 * dt * (omega + omega_new);
        y[OMEGA] = omega_new;
        y[HYD] += dt * m.d_hydraulic;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn default_corner() -> Corner {
        crate::Scenario::default().build().unwrap().corners()[0].clone()
    }

    /// [`crate::tire::slip_ratio_slope`] returns the slip ratio bit for bit and its derivative
    /// in ωR_e on every branch: braking above and below the denominator's floor, driving above
    /// and below it, and zero where the slip is clamped (a wheel turning backwards).
    #[test]
    fn the_slip_slope_is_the_slip_ratios_derivative() {
        use crate::tire::{slip_ratio, slip_ratio_slope};
        let v_min = 0.1;
        for (v, wr) in [(20.0, 18.5), (20.0, 0.3), (0.05, 0.02), (10.0, 11.0), (0.02, 0.06), (0.0, 0.05), (5.0, -1.0)] {
            let (slip, slope) = slip_ratio_slope(v, wr, v_min);
            assert_eq!(slip.to_bits(), slip_ratio(v, wr, v_min).to_bits(), "({v}, {wr})");
            let h = 1e-7;
            let fd = (slip_ratio(v, wr + h, v_min) - slip_ratio(v, wr - h, v_min)) / (2.0 * h);
            assert!((slope - fd).abs() <= 1e-6 * fd.abs().max(1.0), "({v}, {wr}): {slope} vs {fd}");
        }
        assert_eq!(slip_ratio_slope(5.0, -1.0, v_min), (1.0, 0.0), "clamped: no slope");
    }

    /// [`Corner::wheel_stiffness`] is ∂ω̇/∂ω of [`Corner::wheel`] (central differences), inside
    /// the brake's regularisation and outside it, braking and driving.
    #[test]
    fn the_wheel_stiffness_is_the_wheels_derivative() {
        let c = default_corner();
        let u = Inputs::default();
        let (f_z, t_m) = (3500.0, -40.0);
        for (v, omega, hyd) in [(20.0, 60.0, -900.0), (20.0, 0.02, -900.0), (3.0, 8.0, -300.0), (10.0, 33.0, 0.0), (0.05, 0.1, -200.0)] {
            let (slip, dslip) = c.slip_slope(v, omega);
            let (_, dmu) = c.friction.mu_slope(slip, f_z);
            let k = c.wheel_stiffness(dslip, dmu, omega, hyd, f_z, &u);
            let h = 1e-6;
            let f = |w: f64| c.wheel(v, w, hyd, f_z, t_m, &u).d_omega;
            let fd = (f(omega + h) - f(omega - h)) / (2.0 * h);
            assert!((k - fd).abs() <= 1e-5 * fd.abs().max(1.0), "v {v}, ω {omega}: {k} vs {fd}");
        }
        assert_eq!(c.wheel_stiffness(-0.01, 20.0, 60.0, -900.0, f_z, &Inputs { hold_speed: true, ..u }), 0.0);
    }

    /// ω of a braked wheel with constant inputs from `omega0` over `t_end` \[s\] by
    /// [`Corner::advance_wheel`] at step `dt`.
    fn wheel_by_rosenbrock(c: &Corner, u: &Inputs, (v, f_z, t_m): (f64, f64, f64), omega0: f64, t_end: f64, dt: f64) -> f64 {
        let mut y = [0.0; FAST_LEN];
        y[OMEGA] = omega0;
        for _ in 0..(t_end / dt).round() as usize {
            let (slip, dslip) = c.slip_slope(v, y[OMEGA]);
            let (mu, dmu) = c.friction.mu_slope(slip, f_z);
            let wheel = c.wheel_at(slip, mu, y[OMEGA], y[HYD], f_z, t_m, u);
            c.advance_wheel(&WheelNode { wheel, dslip, dmu, f_z }, (v, f_z, t_m), u, dt, &mut y);
        }
        y[OMEGA]
    }

    /// The wheel's update is second order: halving the step quarters the error against RK4 at a
    /// hundredth of the step (an independent method on the full wheel model), while the brake
    /// torque builds up through the actuator's lag and the slip grows towards the friction peak.
    #[test]
    fn the_wheel_update_converges_at_second_order() {
        let c = default_corner();
        let u = Inputs { brake_torque_cmd: -1200.0, ..Default::default() };
        let inputs = (20.0, 3500.0, -30.0);
        let (t_end, omega0) = (10e-3, 20.0 / 0.316);
        let rk4 = |dt: f64| {
            let mut y = [omega0, 0.0];
            let f = |y: [f64; 2]| {
                let w = c.wheel(inputs.0, y[0], y[1], inputs.1, inputs.2, &u);
                [w.d_omega, w.d_hydraulic]
            };
            for _ in 0..(t_end / dt).round() as usize {
                let k1 = f(y);
                let k2 = f([y[0] + 0.5 * dt * k1[0], y[1] + 0.5 * dt * k1[1]]);
                let k3 = f([y[0] + 0.5 * dt * k2[0], y[1] + 0.5 * dt * k2[1]]);
                let k4 = f([y[0] + dt * k3[0], y[1] + dt * k3[1]]);
                for i in 0..2 {
                    y[i] += dt / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
                }
            }
            y
        };
        let exact = rk4(1e-7);
        let errors: Vec<f64> =
            [2e-5, 1e-5, 5e-6].iter().map(|&dt| (wheel_by_rosenbrock(&c, &u, inputs, omega0, t_end, dt) - exact[0]).abs()).collect();
        assert!(exact[0] < omega0 - 1.0, "the wheel decelerates: {} from {omega0}", exact[0]);
        for pair in errors.windows(2) {
            let ratio = pair[0] / pair[1];
            assert!((3.5..4.5).contains(&ratio), "errors {errors:?}: ratio {ratio}");
        }
    }

    /// The update is A-stable: a wheel rolling at 1 cm/s at 1 % slip, with the slip's floor lowered to
    /// 1 mm/s, where the tire's slip stiffness is beyond the stability bound of any explicit
    /// two-stage method at this step (Heun's needs |∂ω̇/∂ω| Δt ≤ 2), returns to free rolling
    /// instead of diverging.
    #[test]
    fn the_wheel_update_is_stable_where_the_slip_is_stiff() {
        let mut c = default_corner();
        c.tire.slip_v_min = 1e-3;
        let u = Inputs::default();
        let r_e = c.suspension.car().r_e;
        let (v, f_z, t_m) = (0.01, 3500.0, 0.0);
        let dt = 1e-5;
        let mut y = [0.0; FAST_LEN];
        y[OMEGA] = 0.99 * v / r_e;
        let (slip, dslip) = c.slip_slope(v, y[OMEGA]);
        let (_, dmu) = c.friction.mu_slope(slip, f_z);
        let z = c.wheel_stiffness(dslip, dmu, y[OMEGA], y[HYD], f_z, &u) * dt;
        assert!(z < -5.0, "∂ω̇/∂ω Δt = {z}");
        for _ in 0..200 {
            let (slip, dslip) = c.slip_slope(v, y[OMEGA]);
            let (mu, dmu) = c.friction.mu_slope(slip, f_z);
            let wheel = c.wheel_at(slip, mu, y[OMEGA], y[HYD], f_z, t_m, &u);
            c.advance_wheel(&WheelNode { wheel, dslip, dmu, f_z }, (v, f_z, t_m), &u, dt, &mut y);
            assert!((y[OMEGA] * r_e - v).abs() <= 0.1 * v, "ω R_e = {} at v = {v}", y[OMEGA] * r_e);
        }
        assert!(c.slip(v, y[OMEGA]).abs() < 1e-9, "free rolling: slip {}", c.slip(v, y[OMEGA]));
    }
}

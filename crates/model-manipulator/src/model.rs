//! The manipulator as a [`Model`]: trajectory mode and follow mode, outputs from the kinematics.

mod model_exchange;

pub use model_exchange::INTERFACE as MODEL_EXCHANGE;

use nalgebra::{Matrix3x4, Vector3};

use prrr_fmi_export::state::{self, Reader, StateError, Writer};
use prrr_fmi_export::variables::Var;
use prrr_fmi_export::{persistent, EventUpdate, Logger, Model, ModelError, ValueRef, Values};
use prrr_kinematics::{
    forward_kinematics, forward_kinematics_near, inverse_dynamics, linear_bound,
    nonlinear_worst_case, Evaluation, ForwardError, ForwardSolution, Indices, InverseSolution,
    Jacobian, Motion, Point, Pose, PoseEvaluator,
};
use prrr_planning::optimiser::{
    optimise_pattern, optimise_segment, OptimiserSettings, PreparedSegment,
};
use prrr_planning::trajectory::{Sampling, Trajectory};

use super::config::{Config, DeltaSource, OperatingMode};
use super::handshake::{Handshake, Released};
use super::motion::TrapezoidalMove;
use super::timeline::{MotionLimits, Timeline};
use super::variables::{vr, MAX_CORNERS, VARIABLES};

/// Version of the manipulator's state bytes: 7 with the joint accelerations (output
/// derivatives of order 2); 6 with the physical pose, the in-position
/// handshake and follow mode's accelerations; 5 held Model Exchange's latched
/// discrete outputs; 4 followed the `persistent!` declarations below; 3 wrote the warning
/// flags last.
const STATE_VERSION: u8 = 7;

/// A δ switch in progress (follow mode): a trapezoidal move from `from` to `to` starting at `start`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Switch {
    start: f64,
    from: f64,
    to: f64,
}

impl Switch {
    /// δ, δ̇ and whether the switch is still running at time `t`.
    fn at(&self, t: f64, limits: &MotionLimits) -> (f64, f64, bool) {
        let m = self.profile(limits);
        let (d, rate) = m.at(t - self.start);
        let sign = self.sign();
        (
            self.from + sign * d,
            sign * rate,
            t - self.start < m.duration(),
        )
    }

    /// δ̈ at time `t`.
    fn acceleration(&self, t: f64, limits: &MotionLimits) -> f64 {
        self.sign() * self.profile(limits).acceleration_at(t - self.start)
    }

    fn profile(&self, limits: &MotionLimits) -> TrapezoidalMove {
        TrapezoidalMove::new(
            self.to - self.from,
            limits.delta_speed,
            limits.delta_acceleration,
        )
    }

    fn sign(&self) -> f64 {
        if self.to >= self.from {
            1.0
        } else {
            -1.0
        }
    }
}

/// The outputs that are held when the desired pose is unreachable.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct Held {
    /// The commanded pose of this configuration and its Jacobian J (eq 10): where the forward
    /// kinematics of the measured joints starts.
    pose: Pose,
    j: Matrix3x4<f64>,
    theta: [f64; 3],
    psi: [f64; 3],
    delta: f64,
    det_a: f64,
    kappa: f64,
    eta: f64,
    gamma: f64,
    err: [f64; 4],
    /// (Δxy, Δφ) of the nonlinear worst case, once computed.
    nonlinear: [f64; 2],
    /// The configuration whose nonlinear worst case is still to be computed: it costs 16 forward
    /// kinematics, so it is computed only when `nl_err_*` is read or the state is saved
    /// ([`Model::complete_outputs`]).
    nonlinear_pending: Option<InverseSolution>,
    /// J′ whose indices κ, η, γ are still to be computed (on demand like the nonlinear worst
    /// case: a closed loop reads the setpoints every step, the indices rarely).
    indices_pending: Option<Matrix3x4<f64>>,
    singular: bool,
}

impl Held {
    /// (κ, η, γ), computed now if they are pending.
    fn indices_now(&self) -> [f64; 3] {
        match &self.indices_pending {
            Some(homogenised) => {
                let i = Indices::of(homogenised);
                [i.kappa, i.eta, i.gain]
            }
            None => [self.kappa, self.eta, self.gamma],
        }
    }

    /// Computes whatever of the on-demand outputs `wanted` names is pending and writes it.
    fn complete(&mut self, c: &Config, v: &mut Values, wanted: impl Fn(&[Var<f64>]) -> bool) {
        if self.indices_pending.is_some() && wanted(&[vr::KAPPA, vr::ETA, vr::GAMMA]) {
            [self.kappa, self.eta, self.gamma] = self.indices_now();
            self.indices_pending = None;
            v.set(vr::KAPPA, unbounded_as_max(self.kappa));
            v.set(vr::ETA, self.eta);
            v.set(vr::GAMMA, unbounded_as_max(self.gamma));
        }
        if self.nonlinear_pending.is_some() && wanted(&[vr::NL_ERR_XY, vr::NL_ERR_PHI]) {
            self.nonlinear = self.nonlinear_now(c);
            self.nonlinear_pending = None;
            v.set(vr::NL_ERR_XY, unbounded_as_max(self.nonlinear[0]));
            v.set(vr::NL_ERR_PHI, unbounded_as_max(self.nonlinear[1]));
        }
    }

    /// The nonlinear worst case, computed now if it is pending.
    fn nonlinear_now(&self, c: &Config) -> [f64; 2] {
        match &self.nonlinear_pending {
            Some(ik) => match nonlinear_worst_case(&c.geometry, ik, &c.errors) {
                Ok(n) => [n.xy, n.phi],
                Err(_) => [f64::INFINITY; 2],
            },
            None => self.nonlinear,
        }
    }
}

/// Valid parameters and what they make of the model: the configuration it steps with.
#[derive(Debug, Clone)]
struct Ready {
    config: Config,
    schedule: Schedule,
}

#[derive(Debug, Clone)]
enum Schedule {
    /// Trajectory mode: the built-in trajectory with its switching pattern.
    Timeline(Timeline),
    /// Follow mode: the pose comes from the inputs.
    Follow,
}

/// The commanded configuration at one instant.
#[derive(Debug, Clone, Copy)]
struct Command {
    pose: Pose,
    /// (ẋ, ẏ, φ̇) of the desired pose.
    velocity: [f64; 3],
    /// (ẍ, ÿ, φ̈) of the desired pose.
    acceleration: [f64; 3],
    delta: f64,
    delta_rate: f64,
    delta_acceleration: f64,
    segment: i32,
    switching: bool,
}

/// Follow mode's state between steps.
#[derive(Debug, Clone, Default)]
struct Follow {
    /// δ when no switch is running (last valid `delta_cmd`, or the last switch's target).
    delta: f64,
    switch: Option<Switch>,
    last_request: i32,
    switches_done: i32,
    /// (time, [x, y, φ, δ]) commanded at the end of the last step, and the rate over that step.
    previous_reference: Option<(f64, [f64; 4])>,
    reference_rate: [f64; 4],
    /// The change of `reference_rate` over the last step divided by it: the accelerations
    /// follow mode hands to the inverse dynamics (a backward difference, one step old).
    reference_acceleration: [f64; 4],
    delta_warned: bool,
}

impl Follow {
    /// The desired pose from the inputs and δ from the configured source, at time `t`.
    fn command(&mut self, c: &Config, v: &Values, t: f64, log: Option<&Logger>) -> Command {
        let pose = Pose::new(v.get(vr::X_REF), v.get(vr::Y_REF), v.get(vr::PHI_REF));
        let (delta, switch_rate, switching) = match c.delta_source {
            DeltaSource::Hold => (c.delta_hold, 0.0, false),
            DeltaSource::Input => {
                let cmd = v.get(vr::DELTA_CMD);
                let (lo, hi) = c.geometry.delta_range();
                if (lo..=hi).contains(&cmd) {
                    self.delta_warned = false;
                    self.delta = cmd;
                } else if !self.delta_warned {
                    if let Some(log) = log {
                        log.warning(&format!(
                            "delta_cmd = {cmd} m is outside [delta_min, delta_max] = [{lo}, {hi}] m; holding delta = {} m",
                            self.delta
                        ));
                        self.delta_warned = true;
                    }
                }
                (self.delta, 0.0, false)
            }
            DeltaSource::Switched => match self.switch {
                Some(s) => s.at(t, &c.limits),
                None => (self.delta, 0.0, false),
            },
        };
        // Rates of the commanded configuration over the last communication step (backward
        // difference); a switch's δ rate is known exactly.
        let reference = [pose.x, pose.y, pose.phi, delta];
        // The accelerations as `step` will store them: the change of the rate over the same
        // interval (so that re-evaluating at the end of a step, or after a restore, reads the
        // same loads).
        let (rate, acc): ([f64; 4], [f64; 4]) = match self.previous_reference {
            Some((t0, r0)) if t > t0 => {
                let rate: [f64; 4] = std::array::from_fn(|k| (reference[k] - r0[k]) / (t - t0));
                let old = self.reference_rate;
                let acc = std::array::from_fn(|k| {
                    let a = (rate[k] - old[k]) / (t - t0);
                    if a.is_finite() {
                        a
                    } else {
                        0.0
                    }
                });
                (rate, acc)
            }
            _ => (self.reference_rate, self.reference_acceleration),
        };
        let switched = c.delta_source == DeltaSource::Switched;
        Command {
            pose,
            velocity: [rate[0], rate[1], rate[2]],
            acceleration: [acc[0], acc[1], acc[2]],
            delta,
            delta_rate: if switched { switch_rate } else { rate[3] },
            delta_acceleration: match (switched, self.switch) {
                (true, Some(s)) => s.acceleration(t, &c.limits),
                (true, None) => 0.0,
                _ => acc[3],
            },
            segment: self.switches_done,
            switching,
        }
    }

    /// Starts a δ switch when `switch_request` was incremented (delta_source = 2): optimises δ for
    /// the segment from the current pose to (target_x, target_y). Returns whether it optimised.
    fn handle_switch_request(&mut self, c: &Config, v: &Values, t: f64, log: &Logger) -> bool {
        let request = v.get(vr::SWITCH_REQUEST);
        if request == self.last_request {
            return false;
        }
        self.last_request = request;
        // Settle a switch still in progress at its current value.
        if let Some(s) = self.switch.take() {
            self.delta = s.at(t, &c.limits).0;
        }
        let from = Point::new(v.get(vr::X_REF), v.get(vr::Y_REF));
        let to = Point::new(v.get(vr::TARGET_X), v.get(vr::TARGET_Y));
        let phi = v.get(vr::PHI_REF);
        let target = match c.criterion {
            None => Some(0.0),
            Some(criterion) => {
                let settings = OptimiserSettings {
                    criterion,
                    mode: c.mode,
                    ..OptimiserSettings::default()
                };
                let samples = if (to - from).norm() > 0.0 {
                    Trajectory::polyline("request", vec![from, to], phi)
                        .and_then(|t| t.samples(Sampling::Count(c.samples_per_side)))
                        .map(|mut s| s.swap_remove(0))
                        .unwrap_or_default()
                } else {
                    vec![Pose::new(from.x, from.y, phi)]
                };
                PreparedSegment::new(&c.geometry, &samples, c.mode)
                    .ok()
                    .and_then(|seg| optimise_segment(&c.geometry, &seg, &settings).best)
                    .map(|(d, _)| d)
            }
        };
        match target {
            Some(to_delta) => {
                self.switches_done += 1;
                log.event(&format!("switch {request}: delta {} -> {to_delta} m", self.delta));
                self.switch = Some(Switch {
                    start: t,
                    from: self.delta,
                    to: to_delta,
                });
            }
            None => log.warning(&format!(
                "switch_request {request}: no feasible delta for the segment ({}, {}) -> ({}, {}); delta kept at {} m",
                from.x, from.y, to.x, to.y, self.delta
            )),
        }
        c.criterion.is_some()
    }
}

/// The outputs computed from the measured joints.
const ACTUAL: [Var<f64>; 7] = [
    vr::X_ACT,
    vr::Y_ACT,
    vr::PHI_ACT,
    vr::DEV_X,
    vr::DEV_Y,
    vr::DEV_PHI,
    vr::DEV_XY,
];

/// The physical pose error from the true joints (use_true).
const PHYSICAL: [Var<f64>; 4] = [
    vr::DEV_PHYS_X,
    vr::DEV_PHYS_Y,
    vr::DEV_PHYS_PHI,
    vr::DEV_PHYS_XY,
];

/// The joint inputs one forward kinematics reads and the outputs it writes.
#[derive(Debug, Clone, Copy)]
struct Sensor {
    theta: [Var<f64>; 3],
    delta: Var<f64>,
    /// x_act, y_act, phi_act (the measured joints only).
    pose: Option<[Var<f64>; 3]>,
    /// The deviations in x, y, φ and xy.
    dev: [Var<f64>; 4],
    what: &'static str,
}

/// The encoders' view: `x_act, …, dev_*` from `theta*_meas, delta_meas`.
const ENCODERS: Sensor = Sensor {
    theta: vr::THETA_MEAS,
    delta: vr::DELTA_MEAS,
    pose: Some([vr::X_ACT, vr::Y_ACT, vr::PHI_ACT]),
    dev: [vr::DEV_X, vr::DEV_Y, vr::DEV_PHI, vr::DEV_XY],
    what: "measured",
};

/// The physical pose error: `dev_phys_*` from `theta*_true, delta_true`.
const TRUE_JOINTS: Sensor = Sensor {
    theta: vr::THETA_TRUE,
    delta: vr::DELTA_TRUE,
    pose: None,
    dev: PHYSICAL,
    what: "true",
};

/// The actual pose from the measured joints (use_measured), or from the true ones (use_true). It costs a forward kinematics, so
/// it is computed only when one of [`ACTUAL`] is read or the state is saved
/// ([`Model::complete_outputs`]), from the inputs current then. Its Newton starts from the
/// commanded configuration ([`forward_kinematics_near`]), never from an earlier result, so the
/// bits read do not depend on when or how often the outputs were read.
#[derive(Debug, Clone, Copy, Default)]
struct Measured {
    /// The outputs of [`ACTUAL`] are still to be computed.
    pending: bool,
    /// The last actual pose found: held while forward kinematics fails.
    pose: Option<Pose>,
    warned: bool,
}

impl Measured {
    /// Forward kinematics of `theta*_meas, delta_meas` near the commanded configuration `held`,
    /// else from the desired pose, in the assembly mode of `held` (the same joints also close
    /// the loops in other assembly modes, which are not the robot's); writes the actual pose
    /// and the deviation from the desired pose.
    fn complete(
        &mut self,
        v: &mut Values,
        c: &Config,
        held: Option<&Held>,
        log: &Logger,
        sensor: &Sensor,
    ) {
        self.pending = false;
        let desired = Pose::new(v.get(vr::X), v.get(vr::Y), v.get(vr::PHI));
        let theta = sensor.theta.map(|r| v.get(r));
        let delta = v.get(sensor.delta);
        let assembly = held.map(|h| h.det_a).filter(|d| *d != 0.0).map(f64::signum);
        // The same orientation as the desired one up to whole turns, so that dev_phi is the
        // angular deviation.
        let near_desired = |pose: Pose| {
            let turns = ((pose.phi - desired.phi) / std::f64::consts::TAU).round();
            Pose::new(pose.x, pose.y, pose.phi - turns * std::f64::consts::TAU)
        };
        let accept = |fk: Result<ForwardSolution, ForwardError>| -> Result<Pose, String> {
            let fk = fk.map_err(|e| e.to_string())?;
            if assembly.is_some_and(|sign| fk.det_a * sign <= 0.0) {
                return Err(
                    "the solution is in another assembly mode than the desired pose".into(),
                );
            }
            Ok(near_desired(fk.pose))
        };
        let from_desired = || accept(forward_kinematics(&c.geometry, theta, delta, &desired));
        let solution = match held {
            Some(h) => {
                let joints = [h.theta[0], h.theta[1], h.theta[2], h.delta];
                let near =
                    forward_kinematics_near(&c.geometry, theta, delta, &h.pose, joints, &h.j);
                // Far from the commanded joints (drives starting elsewhere) the desired pose
                // may be the better start.
                accept(near).or_else(|e| from_desired().map_err(|_| e))
            }
            None => from_desired(),
        };
        let actual = match solution {
            Ok(pose) => {
                self.warned = false;
                self.pose = Some(pose);
                pose
            }
            Err(e) => {
                if !self.warned {
                    log.warning(&format!(
                        "forward kinematics of the {} joints ({theta:?}, delta {delta}): {e}; holding the last pose found",
                        sensor.what
                    ));
                    self.warned = true;
                }
                self.pose.unwrap_or(desired)
            }
        };
        let dev = [
            actual.x - desired.x,
            actual.y - desired.y,
            actual.phi - desired.phi,
        ];
        if let Some([x, y, phi]) = sensor.pose {
            v.set(x, actual.x);
            v.set(y, actual.y);
            v.set(phi, actual.phi);
        }
        v.set(sensor.dev[0], dev[0]);
        v.set(sensor.dev[1], dev[1]);
        v.set(sensor.dev[2], dev[2]);
        v.set(sensor.dev[3], dev[0].hypot(dev[1]));
    }
}

/// The manipulator model's state.
///
/// `ready` holds the configuration the model steps with; it exists only once parameters are
/// valid and (trajectory mode) the pattern is planned, so no output is ever computed from a
/// half-made configuration. The pattern is saved with the state, so that a restored instance
/// rebuilds its schedule from the restored parameters without re-optimising.
#[derive(Debug, Clone, Default)]
pub struct Manipulator {
    /// None until initialization succeeds; after a restore, until the next step or evaluation
    /// rebuilds it from the restored parameters.
    ready: Option<Ready>,
    /// The state was restored and `ready` is not rebuilt yet.
    restored: bool,
    /// Trajectory mode: δ per side (the switching pattern), kept across re-initialization.
    pattern: Vec<f64>,
    /// Parameters (as bits) `pattern` was optimised for (a cheap cache key).
    pattern_key: Vec<u64>,
    /// Every side has a δ and every corner switch is feasible (`pattern_feasible`).
    pattern_feasible: bool,
    start_time: f64,
    follow: Follow,
    held: Option<Held>,
    unreachable_warned: bool,
    measured: Measured,
    /// The physical pose from the true joints (use_true), like `measured`.
    physical: Measured,
    /// Trajectory mode with use_measured and wait_in_position: the in-position handshake.
    handshake: Handshake,
    /// What the outputs were last computed from (see [`command_key`]).
    commanded: Option<CommandKey>,
    /// Pattern and segment optimisations this instance ran (diagnostics; not in the state).
    optimisations: usize,
    /// Model Exchange: the discrete outputs until the next event ([`model_exchange`]).
    latched: Option<model_exchange::Latched>,
    /// (θ̈1..3, δ̈) of the commanded motion at the last update: the output derivatives of order
    /// 2 of theta1..3 and delta and of order 1 of their rates (0 while unreachable or singular).
    joint_acceleration: [f64; 4],
}

impl Manipulator {
    /// How many switching-pattern (trajectory mode) and segment (switch request) optimisations
    /// this instance ran: `doStep` in trajectory mode runs none.
    pub fn optimisations(&self) -> usize {
        self.optimisations
    }

    /// The parameters that determine the pattern, as bits.
    fn parameter_key(v: &Values) -> Vec<u64> {
        VARIABLES
            .iter()
            .filter(|var| matches!(var.causality, prrr_fmi_export::Causality::Parameter))
            .map(|var| v.bits(var))
            .collect()
    }

    /// The built-in trajectory's schedule (trajectory mode), from the cached pattern when the
    /// parameters are those it was optimised for, else from a new optimisation.
    fn plan(&mut self, c: &Config, v: &Values, log: &Logger) -> Result<Timeline, ModelError> {
        let trajectory = Trajectory::polygon("built-in", c.corners.clone(), c.trajectory_phi)
            .map_err(|e| {
                ModelError::error(format!(
                    "built-in trajectory (corner1..{}): {e}",
                    c.corners.len()
                ))
            })?;
        // The polygon is travelled clockwise: its corner order is the schedule's.
        let corners = trajectory.corners();
        let key = Self::parameter_key(v);
        if key != self.pattern_key || self.pattern.len() != corners.len() {
            (self.pattern, self.pattern_feasible) = switching_pattern(c, &trajectory, log)?;
            self.optimisations += usize::from(c.criterion.is_some());
            self.pattern_key = key;
            log.event(&format!(
                "switching pattern (delta per side, m): {:?}",
                self.pattern
            ));
        }
        Ok(Timeline::new(
            corners,
            c.trajectory_phi,
            &self.pattern,
            &c.limits,
        ))
    }

    fn write_pattern(&self, v: &mut Values) {
        for k in 0..MAX_CORNERS {
            v.set(
                vr::PATTERN_DELTA[k],
                self.pattern.get(k).copied().unwrap_or(0.0),
            );
        }
        let period = match &self.ready {
            Some(Ready {
                schedule: Schedule::Timeline(timeline),
                ..
            }) => timeline.period(),
            _ => 0.0,
        };
        v.set(vr::CYCLE_TIME, period);
        v.set(vr::PATTERN_FEASIBLE, self.pattern_feasible);
    }

    /// Computes and writes every output at time `t` (nothing before the model is ready; the
    /// on-demand ones are marked pending).
    fn update(&mut self, v: &mut Values, t: f64, log: Option<&Logger>) {
        let Some(Ready {
            config: c,
            schedule,
        }) = &self.ready
        else {
            return;
        };
        let cmd = match schedule {
            Schedule::Timeline(timeline) => {
                let sp = timeline.at(self.handshake.clock(t - self.start_time));
                Command {
                    pose: sp.pose,
                    velocity: sp.velocity,
                    acceleration: sp.acceleration,
                    delta: sp.delta,
                    delta_rate: sp.delta_rate,
                    delta_acceleration: sp.delta_acceleration,
                    segment: sp.segment as i32,
                    switching: sp.switching,
                }
            }
            Schedule::Follow => self.follow.command(c, v, t, log),
        };
        let (pose, delta) = (cmd.pose, cmd.delta);
        v.set(vr::X, pose.x);
        v.set(vr::Y, pose.y);
        v.set(vr::PHI, pose.phi);
        v.set(vr::SEGMENT, cmd.segment);
        v.set(vr::SWITCHING, cmd.switching);
        v.set(vr::WAIT_TIME, self.handshake.wait_time());
        v.set(vr::WAITING, self.handshake.waiting());
        let (loads, theta_acceleration) = robot_loads(c, &cmd);
        for (r, x) in vr::TAU.iter().zip(loads) {
            v.set(*r, x);
        }
        v.set(vr::F_DELTA, loads[3]);
        let evaluation =
            PoseEvaluator::new(&c.geometry, &pose, c.mode).and_then(|e| e.jacobians(delta));
        match evaluation {
            Ok((ik, jacobian, homogenised)) => {
                self.unreachable_warned = false;
                let bound = linear_bound(&jacobian.j, &c.errors);
                let held = Held {
                    pose,
                    j: jacobian.j,
                    theta: ik.theta(),
                    psi: ik.psi(),
                    delta,
                    det_a: jacobian.det_a,
                    // 0 until computed: never observable, complete_outputs comes first (and
                    // finite, as the export layer checks every output after a step).
                    kappa: 0.0,
                    eta: 0.0,
                    gamma: 0.0,
                    indices_pending: Some(homogenised),
                    err: [bound.x, bound.y, bound.phi, bound.xy],
                    nonlinear: [0.0; 2],
                    nonlinear_pending: c.compute_nonlinear.then_some(ik),
                    singular: jacobian.singular(),
                };
                let rates = joint_rates(&jacobian, cmd.velocity, cmd.delta_rate);
                write_held(v, &held);
                for (r, rate) in vr::THETA_DOT.iter().zip(rates) {
                    v.set(*r, rate);
                }
                v.set(vr::DELTA_DOT, cmd.delta_rate);
                v.set(vr::REACHABLE, true);
                // Without the rotary accelerations (a singularity) none is given: δ̈ alone would
                // not be the motion the rates describe.
                self.joint_acceleration = match theta_acceleration {
                    Some([a1, a2, a3]) => [a1, a2, a3, cmd.delta_acceleration],
                    None => [0.0; 4],
                };
                self.held = Some(held);
            }
            Err(e) => {
                if !self.unreachable_warned {
                    if let Some(log) = log {
                        log.warning(&format!(
                            "desired pose x = {}, y = {}, phi = {} with delta = {delta}: {e}; holding the last valid setpoints",
                            pose.x, pose.y, pose.phi
                        ));
                        self.unreachable_warned = true;
                    }
                }
                write_held(v, &self.held.unwrap_or_default());
                for r in vr::THETA_DOT {
                    v.set(r, 0.0);
                }
                v.set(vr::DELTA_DOT, 0.0);
                v.set(vr::REACHABLE, false);
                self.joint_acceleration = [0.0; 4];
            }
        }
        write_actual(&mut self.measured, v, c, pose);
        write_physical(&mut self.physical, v, c);
        self.apply_latch(v);
        self.commanded = Some(command_key(v, t));
    }

    /// After a restore: rebuilds the configuration and the schedule from the restored parameters
    /// and pattern (without optimising).
    fn rebuild_after_restore(&mut self, v: &Values) {
        if !self.restored {
            return;
        }
        let Ok(config) = Config::read(v) else {
            return;
        };
        let schedule = match config.operating_mode {
            OperatingMode::Follow => Schedule::Follow,
            OperatingMode::Trajectory => {
                let trajectory =
                    Trajectory::polygon("built-in", config.corners.clone(), config.trajectory_phi);
                match trajectory {
                    Ok(t) if t.corners().len() == self.pattern.len() => {
                        self.pattern_key = Self::parameter_key(v);
                        self.pattern_feasible = v.get(vr::PATTERN_FEASIBLE);
                        Schedule::Timeline(Timeline::new(
                            t.corners(),
                            config.trajectory_phi,
                            &self.pattern,
                            &config.limits,
                        ))
                    }
                    // Saved by an instance that was never planned: it stays unconfigured.
                    _ => return,
                }
            }
        };
        self.ready = Some(Ready { config, schedule });
        self.restored = false;
    }
}

/// The switching pattern of the built-in trajectory and whether it is feasible (the
/// non-redundant robot, δ = 0, has no pattern to fail, as in `MethodRun::feasible`).
fn switching_pattern(
    c: &Config,
    trajectory: &Trajectory,
    log: &Logger,
) -> Result<(Vec<f64>, bool), ModelError> {
    let Some(criterion) = c.criterion else {
        return Ok((vec![0.0; trajectory.corners().len()], true));
    };
    let settings = OptimiserSettings {
        criterion,
        mode: c.mode,
        sampling: Sampling::Count(c.samples_per_side),
        ..OptimiserSettings::default()
    };
    let p = optimise_pattern(&c.geometry, trajectory, &settings)
        .map_err(|e| ModelError::error(format!("switching pattern: {e}")))?;
    for (k, note) in p.segment_notes.iter().enumerate() {
        if !note.is_empty() {
            log.warning(&format!(
                "side {} of the built-in trajectory: {note}; delta = 0 used",
                k + 1
            ));
        }
    }
    if !p.infeasible_corners.is_empty() {
        log.warning(&format!(
            "switching pattern: the delta switch at corner(s) {:?} crosses an unreachable or singular configuration",
            p.infeasible_corners.iter().map(|c| c + 1).collect::<Vec<_>>()
        ));
    }
    if p.corner_adjusted {
        log.event(&format!(
            "switching pattern re-chosen over the whole trajectory so that every corner switch is feasible (largest cost x{:.3})",
            p.adjustment_cost_ratio
        ));
    }
    Ok((p.deltas_or(0.0), p.feasible))
}

/// The time and the inputs the commanded configuration and everything derived from it
/// (setpoints, indices, bounds) depend on: every input but the measured joints.
type CommandKey = [u64; 8];

fn command_key(v: &Values, t: f64) -> CommandKey {
    [
        t.to_bits(),
        v.get(vr::X_REF).to_bits(),
        v.get(vr::Y_REF).to_bits(),
        v.get(vr::PHI_REF).to_bits(),
        v.get(vr::DELTA_CMD).to_bits(),
        v.get(vr::TARGET_X).to_bits(),
        v.get(vr::TARGET_Y).to_bits(),
        u64::from(v.get(vr::SWITCH_REQUEST) as u32),
    ]
}

/// The actual pose and its deviation from `desired`: forward kinematics of the measured joints
/// (use_measured), left pending until read ([`Measured`]), else the desired pose itself.
fn write_actual(measured: &mut Measured, v: &mut Values, c: &Config, desired: Pose) {
    if c.use_measured {
        measured.pending = true;
    } else {
        v.set(vr::X_ACT, desired.x);
        v.set(vr::Y_ACT, desired.y);
        v.set(vr::PHI_ACT, desired.phi);
        for r in [vr::DEV_X, vr::DEV_Y, vr::DEV_PHI, vr::DEV_XY] {
            v.set(r, 0.0);
        }
    }
}

/// The physical pose error from the true joints (use_true), left pending until read, else 0:
/// without the true joints the model cannot know it, and 0 says "not computed" (an unconnected
/// input would hold its start value, whose forward kinematics is no pose of the robot).
fn write_physical(physical: &mut Measured, v: &mut Values, c: &Config) {
    if c.use_true {
        physical.pending = true;
    } else {
        for r in PHYSICAL {
            v.set(r, 0.0);
        }
    }
}

/// The actuator efforts of the commanded motion (rigid-body inverse dynamics,
/// [`prrr_kinematics::dynamics`]): τ1..3 [N·m] and f_δ [N]; zero where the motion has none (a
/// pose out of reach, a type-I or type-II singularity); with the joint accelerations θ̈1..3 of
/// the motion where they are finite.
fn robot_loads(c: &Config, cmd: &Command) -> ([f64; 4], Option<[f64; 3]>) {
    let motion = Motion {
        pose: cmd.pose,
        velocity: cmd.velocity,
        acceleration: cmd.acceleration,
        delta: cmd.delta,
        delta_rate: cmd.delta_rate,
        delta_acceleration: cmd.delta_acceleration,
    };
    match inverse_dynamics(&c.geometry, &c.mass, c.mode, &motion) {
        Ok(d) => {
            let accelerations = d
                .theta_acceleration
                .iter()
                .all(|x| x.is_finite())
                .then_some(d.theta_acceleration);
            if d.torque.iter().chain([&d.force]).all(|x| x.is_finite()) {
                (
                    [d.torque[0], d.torque[1], d.torque[2], d.force],
                    accelerations,
                )
            } else {
                ([0.0; 4], accelerations)
            }
        }
        Err(_) => ([0.0; 4], None),
    }
}

/// The measured joints are within the joint errors of their setpoints (written at the current
/// communication point): the condition the handshake waits for. Rotary joints compare modulo a
/// turn (the setpoints are reported in (−π, π]).
fn in_position(c: &Config, v: &Values) -> bool {
    let errors = c.errors.values();
    let rotary = (0..3).all(|i| {
        let d = v.get(vr::THETA_MEAS[i]) - v.get(vr::THETA[i]);
        let d = d - std::f64::consts::TAU * (d / std::f64::consts::TAU).round();
        d.abs() <= errors[i]
    });
    rotary && (v.get(vr::DELTA_MEAS) - v.get(vr::DELTA)).abs() <= errors[3]
}

/// θ̇ = B_rot⁻¹ (A ẋ − b_δ δ̇): eq 9 written as A ẋ = B q̇ and solved for the rotary joints,
/// whose block of B is diagonal (eq 12), so no matrix is inverted. Zero where J is unbounded
/// (type II) or a b_ii vanishes (type I).
fn joint_rates(jacobian: &Jacobian, velocity: [f64; 3], delta_rate: f64) -> [f64; 3] {
    if jacobian.type_two_singular() {
        return [0.0; 3];
    }
    let (a, b) = (&jacobian.a, &jacobian.b);
    let ax = a * Vector3::from(velocity);
    let mut rates = [0.0; 3];
    for (i, rate) in rates.iter_mut().enumerate() {
        let b_ii = b[(i, i)];
        if b_ii == 0.0 || !b_ii.is_finite() {
            return [0.0; 3];
        }
        *rate = (ax[i] - b[(i, 3)] * delta_rate) / b_ii;
    }
    rates
}

/// What an output reports for a quantity that is unbounded (+∞ in the kinematics: κ, γ and the
/// error bounds at a singularity, the nonlinear worst case where a corner has no pose): the
/// largest finite Float64, so that no output is ever non-finite (`singular` says why).
#[inline]
fn unbounded_as_max(x: f64) -> f64 {
    if x == f64::INFINITY {
        f64::MAX
    } else {
        x
    }
}

fn write_held(v: &mut Values, h: &Held) {
    for k in 0..3 {
        v.set(vr::THETA[k], h.theta[k]);
        v.set(vr::PSI[k], h.psi[k]);
    }
    v.set(vr::DELTA, h.delta);
    v.set(vr::DET_A, h.det_a);
    v.set(vr::KAPPA, unbounded_as_max(h.kappa));
    v.set(vr::ETA, h.eta);
    v.set(vr::GAMMA, unbounded_as_max(h.gamma));
    for (r, x) in [vr::ERR_X, vr::ERR_Y, vr::ERR_PHI, vr::ERR_XY]
        .iter()
        .zip(h.err)
    {
        v.set(*r, unbounded_as_max(x));
    }
    v.set(vr::NL_ERR_XY, unbounded_as_max(h.nonlinear[0]));
    v.set(vr::NL_ERR_PHI, unbounded_as_max(h.nonlinear[1]));
    v.set(vr::SINGULAR, h.singular);
}

impl Model for Manipulator {
    fn initialize(&mut self, v: &mut Values, log: &Logger) -> Result<(), ModelError> {
        let config = Config::read(v)?;
        let delta = match (config.operating_mode, config.delta_source) {
            (OperatingMode::Follow, DeltaSource::Hold) => config.delta_hold,
            (OperatingMode::Follow, DeltaSource::Input) => {
                let (lo, hi) = config.geometry.delta_range();
                v.get(vr::DELTA_CMD).clamp(lo, hi)
            }
            _ => 0.0,
        };
        // A fresh state; only the pattern cache survives.
        *self = Manipulator {
            pattern: std::mem::take(&mut self.pattern),
            pattern_key: std::mem::take(&mut self.pattern_key),
            pattern_feasible: self.pattern_feasible,
            optimisations: self.optimisations,
            start_time: v.time(),
            follow: Follow {
                delta,
                last_request: v.get(vr::SWITCH_REQUEST),
                ..Follow::default()
            },
            ..Manipulator::default()
        };
        let schedule = match config.operating_mode {
            OperatingMode::Trajectory => match self.plan(&config, v, log) {
                Ok(timeline) => Schedule::Timeline(timeline),
                Err(e) => {
                    // Nothing of a failed plan may be reused.
                    self.pattern.clear();
                    self.pattern_key.clear();
                    return Err(e);
                }
            },
            OperatingMode::Follow => {
                self.pattern.clear();
                self.pattern_key.clear();
                self.pattern_feasible = true;
                Schedule::Follow
            }
        };
        let follow = matches!(schedule, Schedule::Follow);
        self.ready = Some(Ready { config, schedule });
        self.write_pattern(v);
        let t = v.time();
        self.update(v, t, Some(log));
        if follow {
            self.follow.previous_reference = Some((
                t,
                [v.get(vr::X), v.get(vr::Y), v.get(vr::PHI), v.get(vr::DELTA)],
            ));
        }
        Ok(())
    }

    fn evaluate(&mut self, v: &mut Values) {
        self.rebuild_after_restore(v);
        let t = v.time();
        if self.commanded != Some(command_key(v, t)) {
            self.update(v, t, None);
            return;
        }
        // Only the measured joints changed (a closed loop sets them after every step): the
        // commanded configuration stands, only the actual pose is redone.
        if let Some(ready) = &self.ready {
            let desired = Pose::new(v.get(vr::X), v.get(vr::Y), v.get(vr::PHI));
            write_actual(&mut self.measured, v, &ready.config, desired);
            write_physical(&mut self.physical, v, &ready.config);
        }
    }

    fn complete_outputs(&mut self, v: &mut Values, requested: Option<&[ValueRef]>, log: &Logger) {
        let Some(ready) = &self.ready else {
            return;
        };
        let wanted = |outputs: &[Var<f64>]| {
            requested.is_none_or(|vrs| vrs.iter().any(|r| outputs.iter().any(|o| o == r)))
        };
        if self.measured.pending && wanted(&ACTUAL) {
            self.measured
                .complete(v, &ready.config, self.held.as_ref(), log, &ENCODERS);
        }
        if self.physical.pending && wanted(&PHYSICAL) {
            self.physical
                .complete(v, &ready.config, self.held.as_ref(), log, &TRUE_JOINTS);
        }
        if let Some(held) = &mut self.held {
            held.complete(&ready.config, v, wanted);
        }
    }

    fn step(&mut self, v: &mut Values, t: f64, h: f64, log: &Logger) -> Result<(), ModelError> {
        self.rebuild_after_restore(v);
        let Some(ready) = &self.ready else {
            return Err(ModelError::error(
                "the manipulator is not configured (its initialization failed)",
            ));
        };
        let follow = matches!(ready.schedule, Schedule::Follow);
        let c = &ready.config;
        if let Schedule::Timeline(timeline) = &ready.schedule {
            if c.waits_in_position() {
                let released = self.handshake.step(
                    timeline,
                    t - self.start_time,
                    h,
                    || in_position(c, v),
                    c.in_position_timeout,
                );
                if let Released::TimedOut(waited) = released {
                    log.warning(&format!(
                        "t = {t} s: the joints were not in position after waiting {waited} s (in_position_timeout); the trajectory goes on"
                    ));
                }
            }
        }
        if follow && ready.config.delta_source == DeltaSource::Switched {
            let optimised = self.follow.handle_switch_request(&ready.config, v, t, log);
            self.optimisations += usize::from(optimised);
        }
        self.update(v, t + h, Some(log));
        if follow {
            self.follow.record_reference(v, t + h)?;
        }
        Ok(())
    }

    fn partial_derivative(&self, v: &Values, unknown: ValueRef, known: ValueRef) -> Option<f64> {
        match &self.ready {
            Some(ready) => partials(&ready.config, v, unknown, known),
            // Right after a restore the configuration is not rebuilt yet (this takes `&self`);
            // the restored parameters are in `v`.
            None if self.restored => partials(&Config::read(v).ok()?, v, unknown, known),
            None => None,
        }
    }

    /// Output derivatives (eq 9 and its time derivative): order 1 of theta1..3 and delta are
    /// their rates (the `*_dot` outputs), order 2 of them, and order 1 of the rates, the joint
    /// accelerations of the commanded motion, which the inverse dynamics solves for. In
    /// trajectory mode both are exact (the motion profile's velocity and acceleration); in follow
    /// mode they are those of the backward differences of the inputs (the rates over the last
    /// step, the accelerations the change of those rates, one step old).
    fn output_derivative(&self, v: &Values, output: ValueRef, order: i32) -> Option<f64> {
        self.ready.as_ref()?;
        let joint = |o: ValueRef, of: &[Var<f64>; 4]| of.iter().position(|r| r.vr() == o);
        let positions = [vr::THETA[0], vr::THETA[1], vr::THETA[2], vr::DELTA];
        let rates = [
            vr::THETA_DOT[0],
            vr::THETA_DOT[1],
            vr::THETA_DOT[2],
            vr::DELTA_DOT,
        ];
        match (joint(output, &positions), joint(output, &rates), order) {
            (Some(k), _, 1) => Some(v.get(rates[k])),
            (Some(k), _, 2) | (_, Some(k), 1) => Some(self.joint_acceleration[k]),
            _ => None,
        }
    }

    fn save_state(&self, w: &mut Writer) {
        state::save_versioned(STATE_VERSION, self, w);
    }

    fn update_discrete_states(
        &mut self,
        v: &mut Values,
        log: &Logger,
    ) -> Result<EventUpdate, ModelError> {
        self.event_iteration(v, log)
    }

    fn completed_integrator_step(
        &mut self,
        v: &mut Values,
        _log: &Logger,
    ) -> Result<bool, ModelError> {
        self.accepted_step(v)
    }

    fn load_state(&mut self, r: &mut Reader<'_>) -> Result<(), StateError> {
        let restored: Manipulator = state::load_versioned("manipulator", STATE_VERSION, r)?;
        if restored.pattern.len() > MAX_CORNERS {
            return Err(StateError::Invalid(format!(
                "manipulator state holds {} pattern values, at most {MAX_CORNERS}",
                restored.pattern.len()
            )));
        }
        *self = Manipulator {
            restored: true,
            ..restored
        };
        Ok(())
    }
}

// The saved state: what a restored instance needs to continue bit-identically. Left out, and
// rebuilt from the restored values: the configuration and schedule (`ready`), the pattern's
// cache key and feasibility, the command key and the counters. Nothing is pending when the
// layer saves: it completes every output first (`Model::complete_outputs` with `None`), so
// the on-demand values are saved as computed.
persistent!(Manipulator {
    start_time,
    pattern,
    follow,
    held,
    measured,
    unreachable_warned,
    latched,
    physical,
    handshake,
    joint_acceleration,
    ..
});
persistent!(Follow {
    delta,
    switch,
    last_request,
    switches_done,
    previous_reference,
    reference_rate,
    delta_warned,
    reference_acceleration,
});
persistent!(Switch { start, from, to });
persistent!(Held {
    pose with pose_bits,
    j with matrix_bits,
    theta,
    psi,
    delta,
    det_a,
    kappa,
    eta,
    gamma,
    err,
    nonlinear,
    singular,
    ..
});
persistent!(Measured {
    pose with optional_pose_bits,
    warned,
    ..
});

/// A pose as (x, y, φ).
mod pose_bits {
    use super::{Pose, Reader, StateError, Writer};
    use prrr_fmi_export::state::Persist;

    pub fn save(p: &Pose, w: &mut Writer) {
        [p.x, p.y, p.phi].save(w);
    }

    pub fn load(r: &mut Reader<'_>) -> Result<Pose, StateError> {
        let [x, y, phi] = Persist::load(r)?;
        Ok(Pose::new(x, y, phi))
    }
}

/// An optional pose: a flag, then (x, y, φ).
mod optional_pose_bits {
    use super::{Pose, Reader, StateError, Writer};
    use prrr_fmi_export::state::Persist;

    pub fn save(p: &Option<Pose>, w: &mut Writer) {
        p.map(|p| [p.x, p.y, p.phi]).save(w);
    }

    pub fn load(r: &mut Reader<'_>) -> Result<Option<Pose>, StateError> {
        let p: Option<[f64; 3]> = Persist::load(r)?;
        Ok(p.map(|[x, y, phi]| Pose::new(x, y, phi)))
    }
}

/// A 3×4 matrix, column by column.
mod matrix_bits {
    use super::{Matrix3x4, Reader, StateError, Writer};
    use prrr_fmi_export::state::Persist;

    pub fn save(m: &Matrix3x4<f64>, w: &mut Writer) {
        m.iter().for_each(|x| x.save(w));
    }

    pub fn load(r: &mut Reader<'_>) -> Result<Matrix3x4<f64>, StateError> {
        let entries: [f64; 12] = Persist::load(r)?;
        Ok(Matrix3x4::from_column_slice(&entries))
    }
}

/// Analytic partial derivatives of the kinematic outputs w.r.t. the inputs (eq 9 and FK).
fn partials(c: &Config, v: &Values, unknown: ValueRef, known: ValueRef) -> Option<f64> {
    let follow = c.operating_mode == OperatingMode::Follow;
    let pose_input = [vr::X_REF, vr::Y_REF, vr::PHI_REF]
        .iter()
        .position(|&r| r == known);
    let delta_input = known == vr::DELTA_CMD;
    let measured_input = vr::THETA_MEAS
        .iter()
        .chain(std::iter::once(&vr::DELTA_MEAS))
        .position(|&r| r == known);
    let input_drives_delta =
        follow && c.delta_source == DeltaSource::Input && v.get(vr::DELTA_CMD) == v.get(vr::DELTA);
    // The direction in (x, y, φ, δ) that the known input moves the commanded configuration.
    let command_direction: Option<[f64; 4]> = match (pose_input, delta_input) {
        (Some(k), _) if follow => Some(std::array::from_fn(|i| f64::from(u8::from(i == k)))),
        (_, true) if input_drives_delta => Some([0.0, 0.0, 0.0, 1.0]),
        (Some(_), _) | (_, true) => Some([0.0; 4]),
        _ => None,
    };
    let pose = Pose::new(v.get(vr::X), v.get(vr::Y), v.get(vr::PHI));
    if let Some(dir) = command_direction {
        // Outputs of the commanded configuration.
        if let Some(k) = [vr::X, vr::Y, vr::PHI, vr::DELTA]
            .iter()
            .position(|&r| r == unknown)
        {
            return Some(dir[k]);
        }
        if let Some(k) = [vr::DEV_X, vr::DEV_Y, vr::DEV_PHI]
            .iter()
            .position(|&r| r == unknown)
        {
            return Some(if c.use_measured { -dir[k] } else { 0.0 });
        }
        if unknown == vr::DEV_XY {
            let (dx, dy) = (v.get(vr::DEV_X), v.get(vr::DEV_Y));
            let n = dx.hypot(dy);
            return Some(if c.use_measured && n > 0.0 {
                -(dx * dir[0] + dy * dir[1]) / n
            } else {
                0.0
            });
        }
        if let Some(k) = [vr::X_ACT, vr::Y_ACT, vr::PHI_ACT]
            .iter()
            .position(|&r| r == unknown)
        {
            return Some(if c.use_measured { 0.0 } else { dir[k] });
        }
        let theta = vr::THETA.iter().position(|&r| r == unknown);
        let psi = vr::PSI.iter().position(|&r| r == unknown);
        if theta.is_none() && psi.is_none() {
            return None;
        }
        if dir == [0.0; 4] {
            return Some(0.0);
        }
        let ev = PoseEvaluator::new(&c.geometry, &pose, c.mode)
            .ok()?
            .at(v.get(vr::DELTA), &c.errors)
            .ok()?;
        let rates = joint_rates(&ev.jacobian, [dir[0], dir[1], dir[2]], dir[3]);
        if let Some(i) = theta {
            return Some(rates[i]);
        }
        let i = psi?;
        return Some(elbow_rate(c, &ev, i, dir, rates[i]));
    }
    let k = measured_input?;
    if !c.use_measured {
        return ACTUAL.iter().any(|&r| r == unknown).then_some(0.0);
    }
    // x_act = FK(θ_meas, δ_meas): its derivative is J at the actual configuration.
    let actual = Pose::new(v.get(vr::X_ACT), v.get(vr::Y_ACT), v.get(vr::PHI_ACT));
    let (_, jac, _) = PoseEvaluator::new(&c.geometry, &actual, c.mode)
        .ok()?
        .jacobians(v.get(vr::DELTA_MEAS))
        .ok()?;
    let j: Matrix3x4<f64> = jac.j;
    if !j.iter().all(|x| x.is_finite()) {
        return None;
    }
    let row = [vr::X_ACT, vr::Y_ACT, vr::PHI_ACT]
        .iter()
        .position(|&r| r == unknown)
        .or_else(|| {
            [vr::DEV_X, vr::DEV_Y, vr::DEV_PHI]
                .iter()
                .position(|&r| r == unknown)
        });
    if let Some(r) = row {
        return Some(j[(r, k)]);
    }
    if unknown == vr::DEV_XY {
        let (dx, dy) = (v.get(vr::DEV_X), v.get(vr::DEV_Y));
        let n = dx.hypot(dy);
        return Some(if n > 0.0 {
            (dx * j[(0, k)] + dy * j[(1, k)]) / n
        } else {
            0.0
        });
    }
    None
}

/// ψ̇_i for a configuration rate `dir` = (ẋ, ẏ, φ̇, δ̇) with θ̇_i = `theta_rate`:
/// ψ_i = ∠(B_i − M_i) − θ_i, and d∠e/dt = (e × ė)/|e|².
fn elbow_rate(c: &Config, ev: &Evaluation, i: usize, dir: [f64; 4], theta_rate: f64) -> f64 {
    let chain = &ev.ik.chains[i];
    let arm = ev.ik.joints.arm[i];
    let joint_velocity = Point::new(dir[0] - dir[2] * arm.y, dir[1] + dir[2] * arm.x);
    let base_velocity = if i == 0 {
        c.geometry.axis() * dir[3]
    } else {
        Point::zeros()
    };
    let d = chain.direction;
    let elbow_velocity =
        base_velocity + Point::new(-d.y, d.x) * (c.geometry.proximal(i) * theta_rate);
    let e = chain.distal;
    let e_dot = joint_velocity - elbow_velocity;
    e.perp(&e_dot) / e.norm_squared() - theta_rate
}

#[cfg(test)]
mod tests {
    use super::*;
    use prrr_fmi_export::logger::Sink;
    use prrr_fmi_export::Catalog;

    fn start_values() -> Values {
        static CATALOG: Catalog = Catalog::new(&[crate::ENTRY]);
        CATALOG.models()[0].start_values.clone()
    }

    /// Steps `m` at 1 ms from `v.time()` for `duration`, as the layer does.
    fn run(m: &mut Manipulator, v: &mut Values, duration: f64, log: &Logger) {
        let h = 1e-3;
        let steps = (duration / h).ceil() as usize;
        for _ in 0..steps {
            let t = v.time();
            m.step(v, t, h, log).unwrap();
            v.set_time(t + h);
        }
    }

    #[test]
    fn trajectory_mode_optimises_at_initialization_only() {
        let log = Logger::new(Sink::None, false);
        let mut v = start_values();
        let mut m = Manipulator::default();
        m.initialize(&mut v, &log).unwrap();
        assert_eq!(m.optimisations(), 1);
        // Initialization mode re-initializes on every read after a set: unchanged parameters
        // reuse the pattern.
        m.initialize(&mut v, &log).unwrap();
        assert_eq!(m.optimisations(), 1);
        // One and a half cycles, through every corner switch.
        let period = v.get(vr::CYCLE_TIME);
        assert!(period > 1.0);
        run(&mut m, &mut v, 1.5 * period, &log);
        assert_eq!(m.optimisations(), 1, "doStep never optimises");
        // A changed parameter is optimised again, at initialization.
        v.set(vr::CRITERION, 1);
        m.initialize(&mut v, &log).unwrap();
        assert_eq!(m.optimisations(), 2);
    }

    #[test]
    fn a_restored_state_rebuilds_its_schedule_without_optimising() {
        let log = Logger::new(Sink::None, false);
        let mut v = start_values();
        let mut m = Manipulator::default();
        m.initialize(&mut v, &log).unwrap();
        run(&mut m, &mut v, 3.0, &log);
        // As the layer saves: every output completed first.
        m.complete_outputs(&mut v, None, &log);
        let mut w = Writer::default();
        m.save_state(&mut w);
        let mut restored = Manipulator::default();
        restored.load_state(&mut Reader::new(&w.bytes)).unwrap();
        let mut u = v.clone();
        run(&mut m, &mut v, 5.0, &log);
        run(&mut restored, &mut u, 5.0, &log);
        assert_eq!(restored.optimisations(), 0);
        // Every output as an importer reads it (the on-demand ones computed).
        m.complete_outputs(&mut v, None, &log);
        restored.complete_outputs(&mut u, None, &log);
        assert_eq!(u, v, "the restored instance continues identically");
    }

    #[test]
    fn follow_mode_optimises_once_per_switch_request() {
        let log = Logger::new(Sink::None, false);
        let mut v = start_values();
        v.set(vr::OPERATING_MODE, 1);
        v.set(vr::DELTA_SOURCE, 2);
        v.set(vr::TARGET_X, 0.3);
        v.set(vr::TARGET_Y, 0.7);
        let mut m = Manipulator::default();
        m.initialize(&mut v, &log).unwrap();
        assert_eq!(m.optimisations(), 0, "follow mode has no built-in pattern");
        run(&mut m, &mut v, 0.1, &log);
        assert_eq!(m.optimisations(), 0);
        v.set(vr::SWITCH_REQUEST, 1);
        run(&mut m, &mut v, 2.0, &log);
        assert_eq!(m.optimisations(), 1);
        v.set(vr::SWITCH_REQUEST, 2);
        run(&mut m, &mut v, 0.1, &log);
        assert_eq!(m.optimisations(), 2);
    }
}

#[cfg(test)]
mod handshake_tests {
    use super::*;
    use prrr_fmi_export::logger::Sink;
    use prrr_fmi_export::Catalog;

    fn start_values() -> Values {
        static CATALOG: Catalog = Catalog::new(&[crate::ENTRY]);
        CATALOG.models()[0].start_values.clone()
    }

    /// Steps at 1 ms for `steps`, the measured joints set to the setpoints plus `offset` before
    /// each step (an ideal drive off by `offset`).
    fn run(m: &mut Manipulator, v: &mut Values, steps: usize, offset: [f64; 4], log: &Logger) {
        let h = 1e-3;
        for _ in 0..steps {
            for ((meas, set), d) in vr::THETA_MEAS.iter().zip(vr::THETA).zip(offset) {
                v.set(*meas, v.get(set) + d);
            }
            v.set(vr::DELTA_MEAS, v.get(vr::DELTA) + offset[3]);
            m.evaluate(v);
            let t = v.time();
            m.step(v, t, h, log).unwrap();
            v.set_time(t + h);
        }
    }

    #[test]
    fn the_trajectory_waits_at_a_switch_end_until_delta_is_in_position() {
        let log = Logger::new(Sink::None, false);
        let mut v = start_values();
        v.set(vr::USE_MEASURED, true);
        let mut m = Manipulator::default();
        m.initialize(&mut v, &log).unwrap();
        // In position throughout: less than one step lost per switch end.
        let period = v.get(vr::CYCLE_TIME);
        let mut ideal = m.clone();
        let mut u = v.clone();
        run(&mut ideal, &mut u, (period / 1e-3) as usize, [0.0; 4], &log);
        let corners = 3.0;
        assert!(
            u.get(vr::WAIT_TIME) < corners * 1e-3,
            "{}",
            u.get(vr::WAIT_TIME)
        );
        // δ off by 2 Δδ: held at the first switch end until the timeout (default 1 s).
        let first_end = match &m.ready.as_ref().unwrap().schedule {
            Schedule::Timeline(t) => t.next_switch_end_after(-1.0),
            Schedule::Follow => unreachable!(),
        };
        let steps = (first_end / 1e-3) as usize + 500;
        run(&mut m, &mut v, steps, [0.0, 0.0, 0.0, 2e-5], &log);
        assert!(v.get(vr::WAITING));
        let waited = v.get(vr::WAIT_TIME);
        assert!((0.49..0.51).contains(&waited), "{waited}");
        // The pose is held at the corner, at rest: no platform load, the setpoints stand.
        let (x, theta) = (v.get(vr::X), v.get(vr::THETA[0]));
        // Saved mid-wait, restored, continued: identical.
        m.complete_outputs(&mut v, None, &log);
        let mut w = Writer::default();
        m.save_state(&mut w);
        let mut restored = Manipulator::default();
        restored.load_state(&mut Reader::new(&w.bytes)).unwrap();
        let mut r = v.clone();
        run(&mut m, &mut v, 100, [0.0, 0.0, 0.0, 2e-5], &log);
        run(&mut restored, &mut r, 100, [0.0, 0.0, 0.0, 2e-5], &log);
        assert_eq!((v.get(vr::X), v.get(vr::THETA[0])), (x, theta));
        m.complete_outputs(&mut v, None, &log);
        restored.complete_outputs(&mut r, None, &log);
        assert_eq!(r, v);
        // In position now: released at once, the platform moves off.
        run(&mut m, &mut v, 200, [0.0; 4], &log);
        assert!(!v.get(vr::WAITING));
        assert!(v.get(vr::X) != x);
        assert!((v.get(vr::WAIT_TIME) - waited - 0.1).abs() < 2e-3);
    }

    #[test]
    fn without_use_measured_nothing_waits() {
        let log = Logger::new(Sink::None, false);
        let mut v = start_values();
        let mut m = Manipulator::default();
        m.initialize(&mut v, &log).unwrap();
        run(&mut m, &mut v, 8000, [0.0, 0.0, 0.0, 1.0], &log);
        assert_eq!(v.get(vr::WAIT_TIME), 0.0);
    }
}

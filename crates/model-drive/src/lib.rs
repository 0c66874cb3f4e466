//! A position-controlled servo axis: the drive behind each actuated joint of the manipulator.
//! docs/drives.md states the equations, derives the defaults from the robot's loads and gives
//! the loop figures; this comment is the summary.
//!
//! **Plant** (at the joint side of the gear): `J·dω/dt = τ − τ_load − b·ω − F_c·tanh(ω/ω_s)`,
//! `dp/dt = ω`, with `J = inertia + gear_ratio²·rotor_inertia` and the load `load_torque`
//! opposing the actuator (the inverse-dynamics effort of the joint). The smooth Coulomb friction
//! keeps the fixed-step integration from chattering at ω = 0 (`ω_s`: the stick region). The
//! effort τ follows the controller's command through a first-order current loop
//! (`current_time_constant`) one sample after it was computed. An optional backlash (play of
//! width `backlash`) sits between gear output and joint: the joint is dragged along once the gap
//! closes.
//!
//! **Encoder** on the motor, homed at 0: `encoder_counts` per motor turn behind the gear, joint
//! quantum `q = 2π/(gear_ratio·encoder_counts)` (`joint_quantum`; the linear axis's gear is motor
//! rad per metre), `count = ⌊p/q⌋`, `position_meas = count·q`. `encoder_counts = 0` selects the
//! former joint-side encoder of `counts_per_rev` / `counts_per_metre`.
//!
//! **Controller** — sampled at ticks `t_0 + k·T_s` (`sample_time`): velocity estimated from
//! encoder count differences with a first-order filter (no tachometer); position P
//! (`ω_cmd = k_p·(r − θ_meas) + v_ff`, limited to `speed_limit`), velocity PI with gain
//! `K_v = J·ω_v` and integral time `T_i`, plus `torque_ff + J·acceleration_ff`, effort saturation
//! `±τ_max` and conditional integration as anti-windup (the integrator holds while saturated and
//! pushing further).
//!
//! **Modulo axis** — with `position_modulo = m > 0` the position error `r − θ_meas` is taken in
//! `(−m/2, m/2]` (for the controller and the `following_error` output): a reference reported as
//! an angle in one turn, which jumps by 2π where it wraps, is followed the short way while the
//! position and the encoder count on continuously over turns.
//!
//! **Units** — one model serves rotary joints (`axis_kind = 0`: rad, rad/s, N·m, kg·m²) and the
//! prismatic axis (`axis_kind = 1`: m, m/s, N, kg). Axis quantities are therefore declared
//! *without* a unit attribute (documented per variable): a fixed `rad` would be wrong for the
//! prismatic axis and make unit-checking importers (SSP tools) refuse an m → rad connection.
//! Quantities that are the same for both kinds (s, 1/s) carry their SI unit.
//!
//! **Time** — the state advances on a fixed grid `t_0 + n·h`, `h = T_s/M`,
//! `M = ⌈T_s/internal_step⌉`, with a tick every M steps, independent of the communication step.
//! A `doStep` to `t + h_c` performs every grid step up to and including `t + h_c` (tolerance
//! 10⁻⁶ h) with the inputs held at their values at `t`, except `position_ref` and `velocity_ff`,
//! which FMI 2 input derivatives (order 1, 2; for that doStep only) extrapolate to each tick. The
//! outputs are the state at the last grid point. Hence with held inputs, any sequence of
//! communication steps yields bit-identical outputs at time points on the grid.

use std::f64::consts::PI;

use prrr_fmi_export::model::{DefaultExperiment, ModelContext, ModelEntry, ModelInfo, Resource};
use prrr_fmi_export::state::{self, Reader, StateError, Writer};
use prrr_fmi_export::units;
use prrr_fmi_export::variables::Decl;
use prrr_fmi_export::{Causality, Logger, Model, ModelError, ValueRef, Values};

use Causality::{CalculatedParameter as Calc, Input, Local, Output, Parameter};

mod model_exchange;

/// Bound of every position-like input and parameter [rad | m]: past the Int32 encoder count of
/// the coarsest encoder (one count per turn or per metre: 2^31 · 2π ≈ 1.3·10^10), and small
/// enough that no product of the controller overflows.
const AXIS_RANGE: f64 = 1e10;

/// Most internal steps one `doStep` performs (about 30 ms of work): a longer communication
/// step is refused with Discard before anything changes, so the master can retry smaller.
pub const MAX_INTERNAL_STEPS_PER_CALL: u64 = 1_000_000;

prrr_fmi_export::variables! {
    /// The variable table (the drive's whole interface).
    pub const VARIABLES;
    /// Typed handles of the drive's variables.
    pub mod vr;
    POSITION_REF: f64 = Decl::float64(
        "position_ref",
        Input,
        "Commanded position [rad | m]; |position_ref| <= 1e10, beyond any encoder's Int32 count",
    )
    .start(0.0)
    .range(-AXIS_RANGE, AXIS_RANGE)
    .interpolated(2);
    VELOCITY_FF: f64 = Decl::float64(
        "velocity_ff",
        Input,
        "Velocity feed-forward [rad/s | m/s]; |velocity_ff| <= 1e10",
    )
    .start(0.0)
    .range(-AXIS_RANGE, AXIS_RANGE)
    .interpolated(2);
    @ 10
    POSITION_MEAS: f64 = Decl::float64(
        "position_meas",
        Output,
        "Encoder position (quantised) [rad | m]",
    );
    POSITION: f64 = Decl::float64(
        "position",
        Output,
        "True joint position, after backlash [rad | m]",
    );
    VELOCITY: f64 = Decl::float64("velocity", Output, "Motor velocity [rad/s | m/s]");
    TORQUE: f64 = Decl::float64(
        "torque",
        Output,
        "Actuator effort applied in the last internal step [N.m | N]",
    );
    FOLLOWING_ERROR: f64 = Decl::float64(
        "following_error",
        Output,
        "position_ref - position_meas (modulo position_modulo when set) [rad | m]",
    )
    .depends_on(&[vr::POSITION_REF.vr()]);
    ENCODER_COUNT: i32 = Decl::int32(
        "encoder_count",
        Output,
        "Encoder count since homing at position 0",
    );
    SATURATED: bool = Decl::boolean("saturated", Output, "Effort limited in the last internal step");
    MOTOR_POSITION: f64 = Decl::float64(
        "motor_position",
        Output,
        "True motor position, before backlash [rad | m]",
    );
    @ 20
    AXIS_KIND: i32 = Decl::int32(
        "axis_kind",
        Parameter,
        "0 = rotary joint (rad, N.m, kg.m2), 1 = linear axis (m, N, kg)",
    )
    .start(0)
    .range(0, 1);
    INERTIA: f64 = Decl::float64(
        "inertia",
        Parameter,
        "Inertia at the joint moved by the drive besides the rotor and not in load_torque (gear output side) [kg.m2 | kg]",
    )
        .start(0.005)
        .range(1e-9, 1e6);
    VISCOUS_FRICTION: f64 = Decl::float64(
        "viscous_friction",
        Parameter,
        "Viscous friction coefficient [N.m.s/rad | N.s/m]",
    )
    .start(0.01)
    .range(0.0, 1e9);
    COULOMB_FRICTION: f64 = Decl::float64(
        "coulomb_friction",
        Parameter,
        "Coulomb friction effort [N.m | N]",
    )
    .start(0.2)
    .range(0.0, 1e9);
    COULOMB_VELOCITY: f64 = Decl::float64(
        "coulomb_velocity",
        Parameter,
        "Velocity scale of the smooth Coulomb friction tanh(v/v_s) [rad/s | m/s]",
    )
    .start(0.01)
    .range(1e-9, 1e6);
    BACKLASH: f64 = Decl::float64(
        "backlash",
        Parameter,
        "Backlash (total play) between motor and joint; 0 = none [rad | m]",
    )
    .start(0.0)
    .range(0.0, 1e3);
    EFFORT_LIMIT: f64 = Decl::float64(
        "effort_limit",
        Parameter,
        "Actuator saturation |torque| <= effort_limit [N.m | N]",
    )
    .start(25.0)
    .range(1e-9, 1e9);
    POSITION_GAIN: f64 = Decl::float64("position_gain", Parameter, "Position loop gain k_p")
        .tunable()
        .start(125.0)
        .range(0.0, 1e4)
        .unit(&units::PER_S);
    VELOCITY_BANDWIDTH: f64 = Decl::float64(
        "velocity_bandwidth",
        Parameter,
        "Velocity loop bandwidth w_v (gain K_v = inertia * w_v)",
    )
    .tunable()
    .start(500.0)
    .range(0.0, 1e6)
    .unit(&units::PER_S);
    INTEGRAL_TIME: f64 = Decl::float64(
        "integral_time",
        Parameter,
        "Velocity loop integral time T_i",
    )
    .tunable()
    .start(8e-3)
    .range(1e-6, 1e6)
    .unit(&units::S);
    COUNTS_PER_REV: i32 = Decl::int32(
        "counts_per_rev",
        Parameter,
        "Encoder counts per revolution (rotary axis; 3600 = 0.1 deg)",
    )
    .start(3600)
    .range(1, i32::MAX);
    COUNTS_PER_METRE: i32 = Decl::int32(
        "counts_per_metre",
        Parameter,
        "Encoder counts per metre (linear axis; 100000 = 10 um)",
    )
    .start(100_000)
    .range(1, i32::MAX);
    INTERNAL_STEP: f64 = Decl::float64(
        "internal_step",
        Parameter,
        "Largest integration step: the plant is integrated with ceil(sample_time / internal_step) equal steps per controller sample; one doStep performs at most 1000000 of them (larger communication steps are discarded: retry smaller)",
    )
    .start(1e-4)
    .range(1e-7, 1e-2)
    .unit(&units::S);
    INITIAL_POSITION: f64 = Decl::float64(
        "initial_position",
        Parameter,
        "Motor and joint position at the start time [rad | m]; it must lie within the encoder's Int32 count range",
    )
    .start(0.0)
    .range(-AXIS_RANGE, AXIS_RANGE);
    POSITION_MODULO: f64 = Decl::float64(
        "position_modulo",
        Parameter,
        "Modulo axis: the position error is taken in (-m/2, m/2] of this span, so a reference given as an angle in one turn (2*pi) is reached the short way across the wrap; 0 = off, else at least encoder_quantum [rad | m]",
    )
    .start(0.0)
    .range(0.0, AXIS_RANGE);
    @ 40
    ENCODER_QUANTUM: f64 = Decl::float64(
        "encoder_quantum",
        Calc,
        "Position quantum of the encoder, 2*pi/counts_per_rev or 1/counts_per_metre [rad | m]",
    );
    @ 50
    LOAD_TORQUE: f64 = Decl::float64(
        "load_torque",
        Input,
        "Effort the mechanism demands at the joint (inverse-dynamics torque or force); it opposes the actuator: J a = torque - load_torque - friction [N.m | N]",
    )
    .start(0.0)
    .range(-AXIS_RANGE, AXIS_RANGE);
    TORQUE_FF: f64 = Decl::float64(
        "torque_ff",
        Input,
        "Effort feed-forward added to the controller output before the limit [N.m | N]",
    )
    .start(0.0)
    .range(-AXIS_RANGE, AXIS_RANGE);
    ACCELERATION_FF: f64 = Decl::float64(
        "acceleration_ff",
        Input,
        "Acceleration feed-forward: total_inertia * acceleration_ff is added to the controller output before the limit [rad/s2 | m/s2]",
    )
    .start(0.0)
    .range(-AXIS_RANGE, AXIS_RANGE);
    @ 60
    IN_POSITION: bool = Decl::boolean(
        "in_position",
        Output,
        "|position_ref - position_meas| <= in_position_window and |velocity| <= position_gain * in_position_window",
    )
    .depends_on(&[vr::POSITION_REF.vr()]);
    VELOCITY_ESTIMATE: f64 = Decl::float64(
        "velocity_estimate",
        Output,
        "Velocity the controller uses: encoder count differences over sample_time, first-order filtered [rad/s | m/s]",
    );
    TORQUE_COMMAND: f64 = Decl::float64(
        "torque_command",
        Output,
        "Effort command of the last tick, limited; the current loop follows it from the next tick on [N.m | N]",
    );
    @ 70
    IN_POSITION_WINDOW: f64 = Decl::float64(
        "in_position_window",
        Parameter,
        "Window of in_position; 0 = one joint error quantum of the paper: 0.1 deg (rotary) or 10 um (linear) [rad | m]",
    )
    .start(0.0)
    .range(0.0, AXIS_RANGE);
    GEAR_RATIO: f64 = Decl::float64(
        "gear_ratio",
        Parameter,
        "Motor radians per joint radian (rotary) or per metre (linear: 2*pi / screw lead) [1 | rad/m]",
    )
    .start(50.0)
    .range(1e-3, 1e6);
    ENCODER_COUNTS: i32 = Decl::int32(
        "encoder_counts",
        Parameter,
        "Motor encoder counts per motor revolution (joint_quantum = 2*pi / (gear_ratio * encoder_counts)); 0 = the former joint-side encoder of counts_per_rev / counts_per_metre",
    )
    .start(131_072)
    .range(0, i32::MAX);
    ROTOR_INERTIA: f64 = Decl::float64(
        "rotor_inertia",
        Parameter,
        "Motor rotor inertia (with the gear's input side); reflected to the joint as gear_ratio^2 * rotor_inertia",
    )
    .start(4e-6)
    .range(0.0, 1e3)
    .unit(&units::KG_M2);
    SAMPLE_TIME: f64 = Decl::float64(
        "sample_time",
        Parameter,
        "Controller sample time: ticks at t0 + k * sample_time; the plant is integrated with ceil(sample_time / internal_step) equal steps per sample",
    )
    .start(2.5e-4)
    .range(1e-6, 1e-2)
    .unit(&units::S);
    VELOCITY_FILTER_TIME: f64 = Decl::float64(
        "velocity_filter_time",
        Parameter,
        "Time constant of the first-order filter of the encoder velocity estimate; 0 = unfiltered count differences",
    )
    .start(2.5e-4)
    .range(0.0, 1.0)
    .unit(&units::S);
    CURRENT_TIME_CONSTANT: f64 = Decl::float64(
        "current_time_constant",
        Parameter,
        "Time constant of the current (torque) loop, a first-order lag; 0 = ideal",
    )
    .start(1e-4)
    .range(0.0, 1.0)
    .unit(&units::S);
    SPEED_LIMIT: f64 = Decl::float64(
        "speed_limit",
        Parameter,
        "Limit of the velocity command |position loop + velocity_ff| [rad/s | m/s]",
    )
    .start(10.0)
    .range(1e-9, AXIS_RANGE);
    @ 90
    JOINT_QUANTUM: f64 = Decl::float64(
        "joint_quantum",
        Calc,
        "Position quantum of the encoder seen at the joint [rad | m]",
    );
    TOTAL_INERTIA: f64 = Decl::float64(
        "total_inertia",
        Calc,
        "J = inertia + gear_ratio^2 * rotor_inertia, the inertia the plant and the velocity loop gain use [kg.m2 | kg]",
    );
    @ 100
    DER_MOTOR_POSITION: f64 = Decl::float64(
        "der(motor_position)",
        Local,
        "Model Exchange: time derivative of the state motor_position, = velocity [rad/s | m/s]",
    );
    DER_VELOCITY: f64 = Decl::float64(
        "der(velocity)",
        Local,
        "Model Exchange: time derivative of the state velocity, (torque - load_torque - viscous_friction velocity - coulomb_friction tanh(velocity / coulomb_velocity)) / total_inertia [rad/s2 | m/s2]",
    );
    DER_TORQUE: f64 = Decl::float64(
        "der(torque)",
        Local,
        "Model Exchange: time derivative of the state torque, the current loop (command of the previous tick - torque) / current_time_constant; 0 without lag (torque is then reset at each tick) [N.m/s | N/s]",
    );
    BACKLASH_CLOSING_UP: f64 = Decl::float64(
        "backlash_closing_up",
        Local,
        "Model Exchange event indicator: with the joint free, the play left before the motor pushes it up (backlash/2 - (motor_position - position)); while pushing up, velocity; constant 1 without backlash [rad | m, or rad/s | m/s]",
    );
    BACKLASH_CLOSING_DOWN: f64 = Decl::float64(
        "backlash_closing_down",
        Local,
        "Model Exchange event indicator: with the joint free, the play left before the motor pushes it down (backlash/2 + (motor_position - position)); while pushing down, -velocity; constant 1 without backlash [rad | m, or rad/s | m/s]",
    );
    CONTROLLER_TICKS: i32 = Decl::int32(
        "controller_ticks",
        Local,
        "Controller ticks done since the start time (the tick at the start time included)",
    );
}

/// Parameters of the prismatic axis δ derived in docs/drives.md (set `axis_kind` = 1 besides):
/// a 10 mm-lead ball screw (gear_ratio 2π/0.01 m = 628.3 rad/m) driven by a 100 W servo motor
/// (rotor 6.6·10⁻⁶ kg·m², 0.95 N·m peak → 597 N, 6000 rpm → 1 m/s); 0.5 kg of screw and
/// coupling not in the robot's inverse dynamics (the carriage is); friction 20 N·s/m and 5 N
/// (stick region 2 mm/s). The loop gains are the defaults (J is taken into K_v).
pub const LINEAR_AXIS: [(&str, f64); 8] = [
    ("inertia", 0.5),
    ("gear_ratio", 2.0 * PI / 0.01),
    ("rotor_inertia", 6.6e-6),
    ("viscous_friction", 20.0),
    ("coulomb_friction", 5.0),
    ("coulomb_velocity", 2e-3),
    ("effort_limit", 500.0),
    ("speed_limit", 1.0),
];

const README: &str = "prrr drive FMU\n\
\n\
A position-controlled servo axis (plant, cascaded P/PI controller with saturation, incremental\n\
encoder). Parameters, inputs and outputs are listed in documentation/index.html and in\n\
modelDescription.xml. This folder holds no data the model needs; the model reports through the\n\
log category logEvents whether it could read this file, which checks the resource location.\n";

/// The registry entry.
pub const ENTRY: ModelEntry = ModelEntry {
    info: ModelInfo {
        name: "drive",
        model_identifier: "prrr_drive",
        model_name: "prrr drive: position-controlled servo axis",
        description: "Servo axis for a joint of the redundant 3(P)RRR manipulator: geared motor and load inertia with viscous and Coulomb friction, load input, optional backlash, sampled cascaded P/PI controller with encoder velocity estimate, current-loop lag, computation delay, speed and effort limits, quantising motor encoder",
        variables: VARIABLES,
        default_experiment: DefaultExperiment {
            start_time: 0.0,
            stop_time: 2.0,
            step_size: 1e-3,
        },
        resources: &[Resource {
            file: "README.txt",
            contents: README,
        }],
        documentation: "A position-controlled servo axis (docs/drives.md of the prrr project derives the equations and defaults). Connect a joint setpoint of the manipulator (theta1..3 in rad with axis_kind = 0, or delta in m with axis_kind = 1) to position_ref, its rate (theta1_dot.., delta_dot) to velocity_ff, the joint's inverse-dynamics effort to load_torque (and to torque_ff to feed it forward), and position_meas back to the manipulator's measured-joint input. The manipulator reports each theta in (-pi, pi]: give rotary joints position_modulo = 2*pi so that a setpoint crossing the wrap is followed the short way.\n\nPlant at the joint: J dw/dt = torque - load_torque - viscous_friction w - coulomb_friction tanh(w / coulomb_velocity), J = inertia + gear_ratio^2 rotor_inertia; torque follows the controller's command through a first-order current loop (current_time_constant) one sample later. Encoder on the motor: joint_quantum = 2 pi / (gear_ratio encoder_counts). Controller every sample_time (ticks at t0 + k sample_time): velocity estimated from encoder count differences, first-order filtered (velocity_filter_time); P position loop with velocity_ff, speed_limit, PI velocity loop (gain J velocity_bandwidth, integral_time) with conditional-integration anti-windup, plus torque_ff + J acceleration_ff, limited to effort_limit. The plant is integrated with ceil(sample_time / internal_step) equal steps per sample of the classic 4th-order Runge-Kutta method, the torque at its stages from the current loop's exact solution. With FMI 2, position_ref and velocity_ff are extrapolated inside a communication step with the derivatives (order 1 and 2) set by fmi2SetRealInputDerivatives, valid for the next doStep only; otherwise they are held. One doStep performs at most 1000000 integration steps; a longer communication step returns Discard with a message, before anything changes, so that the master can retry with a smaller step.\n\nAxis quantities carry no unit attribute because one model serves rad (rotary) and m (linear); their descriptions name both. Suggested parameters for the prismatic axis: axis_kind 1, inertia 0.5 kg, gear_ratio 628.3 rad/m, rotor_inertia 6.6e-6 kg.m2, viscous_friction 20 N.s/m, coulomb_friction 5 N, coulomb_velocity 0.002 m/s, effort_limit 500 N, speed_limit 1 m/s.",
        model_exchange: Some(model_exchange::INTERFACE),
    },
    create,
};

fn create(ctx: &ModelContext) -> Result<Box<dyn Model>, ModelError> {
    Ok(Box::new(Drive {
        readme_found: ctx.read_resource("README.txt").is_ok(),
        ..Drive::default()
    }))
}

/// The parameters as the controller and the plant use them: read and checked at initialization,
/// and again only when a tunable one changed or a state was restored.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Params {
    /// Total inertia at the joint, J = inertia + gear_ratio² · rotor_inertia.
    inertia: f64,
    viscous: f64,
    coulomb: f64,
    coulomb_velocity: f64,
    backlash: f64,
    limit: f64,
    speed_limit: f64,
    kp: f64,
    kv: f64,
    ti: f64,
    /// Controller sample time T_s.
    ts: f64,
    /// Integration steps per sample, M = ⌈T_s / internal_step⌉, each of h = T_s / M.
    substeps: u64,
    h: f64,
    /// Velocity filter factor α = 1 − exp(−T_s/T_f) (1 without filter).
    alpha: f64,
    /// Current-loop factor β = 1 − exp(−h/T_c) over one integration step (1 without lag):
    /// τ(h) = τ0 + β·(τ_ref − τ0), the loop's exact solution at the end of the step.
    beta: f64,
    /// The same over half a step, 1 − exp(−h/(2·T_c)) (1 without lag): τ at the midpoint
    /// stages of the Runge–Kutta step.
    beta_half: f64,
    /// h/6, the weight of the Runge–Kutta step's stage sum.
    h_sixth: f64,
    /// 1/T_c of the current loop, 0 without lag (Model Exchange's dτ/dt = (τ_ref − τ)/T_c).
    inv_current_time_constant: f64,
    quantum: f64,
    modulo: f64,
    window: f64,
    inv_inertia: f64,
    inv_quantum: f64,
    inv_ts: f64,
    inv_ti: f64,
    inv_coulomb_velocity: f64,
}

/// The tunable parameters' bits: what can change between steps.
type TunableKey = [u64; 3];

fn tunable_key(v: &Values) -> TunableKey {
    [
        v.get(vr::POSITION_GAIN).to_bits(),
        v.get(vr::VELOCITY_BANDWIDTH).to_bits(),
        v.get(vr::INTEGRAL_TIME).to_bits(),
    ]
}

/// J = inertia + gear_ratio² · rotor_inertia [kg·m² | kg].
fn total_inertia(v: &Values) -> f64 {
    let n = v.get(vr::GEAR_RATIO);
    v.get(vr::INERTIA) + n * n * v.get(vr::ROTOR_INERTIA)
}

/// 1 − exp(−step/time_constant), or 1 for a time constant of 0 (no lag).
fn lag_factor(step: f64, time_constant: f64) -> f64 {
    if time_constant > 0.0 {
        -(-step / time_constant).exp_m1()
    } else {
        1.0
    }
}

impl Params {
    fn read(v: &Values) -> Self {
        let inertia = total_inertia(v);
        let ts = v.get(vr::SAMPLE_TIME);
        // ⌈T_s/Δt⌉ with a tolerance, so that T_s = 3Δt gives 3 however the quotient rounds.
        let substeps = ((ts / v.get(vr::INTERNAL_STEP)) * (1.0 - 1e-9))
            .ceil()
            .max(1.0);
        let h = ts / substeps;
        let q = quantum(v);
        Params {
            inertia,
            viscous: v.get(vr::VISCOUS_FRICTION),
            coulomb: v.get(vr::COULOMB_FRICTION),
            coulomb_velocity: v.get(vr::COULOMB_VELOCITY),
            backlash: v.get(vr::BACKLASH),
            limit: v.get(vr::EFFORT_LIMIT),
            speed_limit: v.get(vr::SPEED_LIMIT),
            kp: v.get(vr::POSITION_GAIN),
            kv: inertia * v.get(vr::VELOCITY_BANDWIDTH),
            ti: v.get(vr::INTEGRAL_TIME),
            ts,
            // At most 1e5 (T_s ≤ 1e-2 s, internal_step ≥ 1e-7 s).
            substeps: substeps as u64,
            h,
            alpha: lag_factor(ts, v.get(vr::VELOCITY_FILTER_TIME)),
            beta: lag_factor(h, v.get(vr::CURRENT_TIME_CONSTANT)),
            beta_half: lag_factor(0.5 * h, v.get(vr::CURRENT_TIME_CONSTANT)),
            h_sixth: h / 6.0,
            inv_current_time_constant: match v.get(vr::CURRENT_TIME_CONSTANT) {
                tc if tc > 0.0 => 1.0 / tc,
                _ => 0.0,
            },
            quantum: q,
            inv_quantum: 1.0 / q,
            modulo: v.get(vr::POSITION_MODULO),
            window: in_position_window(v),
            inv_inertia: 1.0 / inertia,
            inv_ts: 1.0 / ts,
            inv_ti: 1.0 / v.get(vr::INTEGRAL_TIME),
            inv_coulomb_velocity: 1.0 / v.get(vr::COULOMB_VELOCITY),
        }
    }

    /// The explicit fixed-step scheme is stable and chatter-free only if the friction slope is
    /// resolved by the integration step, and the sampled loops only if their gains are resolved
    /// by the sample time. For the friction, z = −h·(b + F_c/ω_s)/J is the step's eigenvalue on
    /// the real axis: the classic Runge–Kutta step multiplies the velocity deviation by
    /// R(z) = 1 + z + z²/2 + z³/6 + z⁴/24, which is positive for every real z (no sign
    /// flipping: no chatter) and below 1 down to z ≈ −2.785 (forward Euler's limit is −2), so
    /// the bound |z| ≤ 0.5 keeps a wide margin (R(−0.5) = 0.6068 against e^(−0.5) = 0.6065).
    fn check(&self) -> Result<(), ModelError> {
        let friction_slope =
            self.h * (self.viscous + self.coulomb / self.coulomb_velocity) / self.inertia;
        if friction_slope > 0.5 {
            return Err(ModelError::error(format!(
                "h * (viscous_friction + coulomb_friction / coulomb_velocity) / J = \
                 {friction_slope:.3} > 0.5 (h = sample_time / ceil(sample_time / internal_step), \
                 J = inertia + gear_ratio^2 * rotor_inertia): the friction is too stiff for the \
                 integration step; decrease internal_step or increase coulomb_velocity"
            )));
        }
        let loop_gain = self.ts * self.kv / self.inertia;
        if loop_gain > 0.5 {
            return Err(ModelError::error(format!(
                "sample_time * velocity_bandwidth = {loop_gain:.3} > 0.5: the velocity loop is \
                 not resolved by the controller's sample time; decrease one of them"
            )));
        }
        let position_gain = self.ts * self.kp;
        if position_gain > 0.1 {
            return Err(ModelError::error(format!(
                "sample_time * position_gain = {position_gain:.3} > 0.1: decrease one of them"
            )));
        }
        if self.modulo != 0.0 && self.modulo < self.quantum {
            return Err(ModelError::error(format!(
                "position_modulo = {:e} is neither 0 (off) nor at least one encoder quantum \
                 ({:e}): a modulo axis spans at least one count",
                self.modulo, self.quantum
            )));
        }
        if !(self.quantum.is_finite() && self.quantum > 0.0) {
            return Err(ModelError::error(format!(
                "joint_quantum = {:e}: gear_ratio * encoder_counts must give a positive finite \
                 quantum",
                self.quantum
            )));
        }
        Ok(())
    }
}

/// `error` in `(−modulo/2, modulo/2]`, or unchanged when `modulo` is 0.
#[inline]
fn position_error(error: f64, modulo: f64) -> f64 {
    if modulo > 0.0 && !(-0.5 * modulo < error && error <= 0.5 * modulo) {
        error - modulo * (error / modulo - 0.5).ceil()
    } else {
        error
    }
}

/// tanh(x) from one `exp` instead of libm's `tanh` (twice as fast here): (1 − e)/(1 + e) with
/// e = exp(−2|x|), the sign of x restored. Its absolute error is below 2.3·10⁻¹⁶ (one unit in
/// the last place of 1), which is what the friction effort F_c·tanh needs.
///
/// From |x| = [`TANH_SATURATION`] on, e < 2⁻⁵⁴ vanishes against 1 and the formula gives ±1
/// exactly, so the `exp` is skipped there: the friction of a moving axis costs no call.
#[inline]
fn tanh(x: f64) -> f64 {
    if x.abs() >= TANH_SATURATION {
        return 1.0f64.copysign(x);
    }
    let e = (-2.0 * x.abs()).exp();
    ((1.0 - e) / (1.0 + e)).copysign(x)
}

/// Where the formula of [`tanh`] reaches ±1 exactly (e^(−38) ≈ 3.1·10⁻¹⁷ < 2⁻⁵⁴).
const TANH_SATURATION: f64 = 19.0;

/// ⌊x⌋ by a round trip through `i64` where x is small enough (every encoder count is),
/// else libm's. x86-64 without SSE4.1 has no rounding instruction, so `f64::floor` is a call;
/// this is two conversions and a compare, exact for |x| < 2⁶², NaN and ±∞ pass through.
#[inline]
fn floor(x: f64) -> f64 {
    const LIMIT: f64 = 4_611_686_018_427_387_904.0; // 2^62
    if x.abs() < LIMIT {
        let t = x as i64 as f64;
        // The sign of x keeps ⌊−0⌋ = −0 (every other result already has it).
        (if t > x { t - 1.0 } else { t }).copysign(x)
    } else {
        x.floor()
    }
}

/// The encoder count at `position`: the largest integer c with c·q ≤ position (the product as
/// computed, so that position_meas = count·quantum never exceeds the position). Found from
/// position·(1/q), no division, and moved by one where that product rounded across a count.
#[inline]
fn count_of(position: f64, q: f64, inv_q: f64) -> f64 {
    let c = floor(position * inv_q);
    if c * q > position {
        c - 1.0
    } else if (c + 1.0) * q <= position {
        c + 1.0
    } else {
        c
    }
}

/// [`count_of`] for a position that moved from where `count` was right: the axis moves less
/// than a count per internal step at any sensible speed, so the count is stepped by one at most
/// with two multiplications and no rounding; a larger move falls back on [`count_of`].
#[inline]
fn recount(count: f64, position: f64, q: f64, inv_q: f64) -> f64 {
    if (count + 1.0) * q <= position {
        if (count + 2.0) * q <= position {
            return count_of(position, q, inv_q);
        }
        count + 1.0
    } else if count * q > position {
        if (count - 1.0) * q > position {
            return count_of(position, q, inv_q);
        }
        count - 1.0
    } else {
        count
    }
}

/// The joint-side quantum of the encoder: 2π/(gear_ratio · encoder_counts) for a motor encoder
/// of `encoder_counts` per motor revolution (rotary and linear alike, the gear of the linear
/// axis being motor radians per metre, 2π/lead), or with `encoder_counts = 0` the former
/// joint-side encoder, 2π/counts_per_rev or 1/counts_per_metre.
fn quantum(v: &Values) -> f64 {
    match v.get(vr::ENCODER_COUNTS) {
        0 if v.get(vr::AXIS_KIND) == 0 => 2.0 * PI / f64::from(v.get(vr::COUNTS_PER_REV)),
        0 => 1.0 / f64::from(v.get(vr::COUNTS_PER_METRE)),
        counts => 2.0 * PI / (v.get(vr::GEAR_RATIO) * f64::from(counts)),
    }
}

/// The inputs over one communication step from `t`: position_ref and velocity_ff extrapolated
/// with the derivatives the importer set (fmi2SetRealInputDerivatives), the others held.
#[derive(Clone, Copy, Debug)]
struct Inputs {
    t: f64,
    r: f64,
    vff: f64,
    /// (d/dt, d²/dt²) of position_ref and of velocity_ff.
    dr: [f64; 2],
    dvff: [f64; 2],
    load: f64,
    tff: f64,
    aff: f64,
}

impl Inputs {
    /// position_ref and velocity_ff at `time`: u + u'·τ + u''·τ²/2, τ = time − t.
    #[inline]
    fn setpoint(&self, time: f64) -> (f64, f64) {
        let tau = time - self.t;
        let at = |u: f64, d: [f64; 2]| u + tau * (d[0] + 0.5 * tau * d[1]);
        (at(self.r, self.dr), at(self.vff, self.dvff))
    }
}

/// `in_position_window`, or one joint error quantum of the paper (0.1°, 10 µm) when it is 0.
fn in_position_window(v: &Values) -> f64 {
    match v.get(vr::IN_POSITION_WINDOW) {
        w if w > 0.0 => w,
        _ if v.get(vr::AXIS_KIND) == 0 => PI / 1800.0,
        _ => 1e-5,
    }
}

/// The drive's internal state (everything not in the value store).
///
/// Continuous (what a Model Exchange port integrates): `motor_position` p, `velocity` ω (both
/// at the joint, before the backlash), `effort` τ (the current loop's output). Discrete (changed
/// at the controller's ticks only): `integral`, `velocity_estimate`, `tick_count`,
/// `effort_ref` (the command the current loop follows now) and `effort_cmd` (the command the
/// last tick computed, applied at the next: one sample of computation delay). The joint
/// position is the backlash's hysteresis state, dragged along by p.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Drive {
    motor_position: f64,
    velocity: f64,
    joint_position: f64,
    integral: f64,
    effort: f64,
    effort_ref: f64,
    effort_cmd: f64,
    velocity_estimate: f64,
    /// The encoder count read at the last tick.
    tick_count: f64,
    saturated: bool,
    /// Integration steps done since the start time (the grid index; a tick every
    /// `Params::substeps`).
    steps: u64,
    /// The input derivatives for the next doStep: d/dt and d²/dt² of position_ref, then of
    /// velocity_ff (consumed by that doStep).
    input_derivatives: [f64; 4],
    /// The encoder count at `motor_position` ([`count_of`]), kept with it while `params` is
    /// known: stepped along the motion by [`recount`], read by the ticks and the outputs.
    count: f64,
    start_time: f64,
    /// Model Exchange: set by the first event iteration (a Co-Simulation instance has none);
    /// from then on the continuous states are the importer's (read from the value store) and
    /// the encoder and in_position are those of the last tick.
    exchange: bool,
    /// Ticks done; the next is at `t_0 + ticks·T_s` (Model Exchange's next time event).
    ticks: u64,
    /// Model Exchange: the backlash's contact, 0 free (the joint rests at `joint_position`),
    /// +1 / −1 pushed up / down by the motor at `motor_position − contact_offset`.
    contact: i32,
    contact_offset: f64,
    /// Model Exchange: position_ref at the last tick (for in_position, a discrete output).
    tick_ref: f64,
    readme_found: bool,
    /// The checked parameters and the tunable values they were made with (`None` after a
    /// restore, whose values may differ).
    params: Option<(Params, TunableKey)>,
}

/// Version of the drive's state bytes.
const STATE_VERSION: u8 = 3;

// The state: what the integration and the ticks update, the grid index and the pending input
// derivatives. The encoder count and the checked parameters are recomputed from the restored
// values on the next step.
prrr_fmi_export::persistent!(Drive {
    motor_position,
    velocity,
    joint_position,
    integral,
    effort,
    effort_ref,
    effort_cmd,
    velocity_estimate,
    tick_count,
    saturated,
    steps,
    input_derivatives,
    start_time,
    exchange,
    ticks,
    contact,
    contact_offset,
    tick_ref,
    ..
});

/// Whether an encoder count fits the Int32 output `encoder_count` (false for NaN).
fn in_count_range(count: f64) -> bool {
    (f64::from(i32::MIN)..=f64::from(i32::MAX)).contains(&count)
}

/// The plant's acceleration at the joint, dω/dt = (τ − τ_load − b·ω − F_c·tanh(ω/ω_s)) / J:
/// the right-hand side of the velocity state (the position's is ω, the current loop's
/// (τ_ref − τ)/T_c).
#[inline]
fn acceleration(p: &Params, velocity: f64, effort: f64, load: f64) -> f64 {
    let friction = p.viscous * velocity + p.coulomb * tanh(velocity * p.inv_coulomb_velocity);
    (effort - load - friction) * p.inv_inertia
}

impl Drive {
    fn encoder_count(&self, q: f64, inv_q: f64) -> f64 {
        count_of(self.motor_position, q, inv_q)
    }

    /// After a step: every state value finite and the encoder count inside Int32, or an Error
    /// naming the first that is not.
    fn check_state(&self) -> Result<(), ModelError> {
        let state = [
            ("motor_position", self.motor_position),
            ("velocity", self.velocity),
            ("position", self.joint_position),
            ("velocity loop integral", self.integral),
            ("torque", self.effort),
            ("torque command", self.effort_cmd),
            ("velocity estimate", self.velocity_estimate),
        ];
        if let Some((name, x)) = state.into_iter().find(|(_, x)| !x.is_finite()) {
            return Err(ModelError::error(format!(
                "the drive's {name} became {x}: the simulation diverged for these inputs and \
                 parameters (inertia, friction, gains, effort_limit, sample_time, internal_step)"
            )));
        }
        if !in_count_range(self.count) {
            return Err(ModelError::error(format!(
                "encoder_count {:e} at motor_position = {:e} left the Int32 range of the encoder",
                self.count, self.motor_position
            )));
        }
        Ok(())
    }

    /// The controller's update at a tick, with setpoint `r`, velocity feed-forward `vff`: the
    /// encoder read, the velocity estimate, the P/PI cascade and the one-sample delay.
    #[inline]
    fn tick(&mut self, p: &Params, r: f64, vff: f64, u: &Inputs) {
        let count = self.count;
        // Whole counts since the last tick: exact, whatever the position's magnitude.
        let raw = (count - self.tick_count) * p.quantum * p.inv_ts;
        self.tick_count = count;
        self.velocity_estimate += p.alpha * (raw - self.velocity_estimate);
        let measured = count * p.quantum;
        let velocity_cmd = (p.kp * position_error(r - measured, p.modulo) + vff)
            .clamp(-p.speed_limit, p.speed_limit);
        let velocity_error = velocity_cmd - self.velocity_estimate;
        let demand = p.kv * (velocity_error + self.integral * p.inv_ti) + u.tff + p.inertia * u.aff;
        self.saturated = demand.abs() > p.limit;
        // Conditional integration: hold the integrator while saturated and pushing further.
        if !self.saturated || velocity_error * demand < 0.0 {
            self.integral += velocity_error * p.ts;
        }
        self.effort_ref = self.effort_cmd;
        self.effort_cmd = demand.clamp(-p.limit, p.limit);
    }

    /// One integration step h between ticks: the classic 4th-order Runge–Kutta step of
    /// (p, ω) with dp/dt = ω and dω/dt = [`acceleration`] (Model Exchange's right-hand side),
    /// the effort at each stage taken from the current loop's exact solution
    /// τ(s) = τ_ref + (τ0 − τ_ref)·e^(−s/T_c) at s = 0, h/2, h (its reference is constant
    /// between ticks; without lag τ = τ_ref throughout, set at the tick); then the encoder and
    /// the backlash at the new position.
    #[inline]
    fn substep(&mut self, p: &Params, load: f64) {
        let (h, half) = (p.h, 0.5 * p.h);
        let (w0, tau0) = (self.velocity, self.effort);
        let gap = self.effort_ref - tau0;
        let tau_mid = tau0 + p.beta_half * gap;
        let tau_end = tau0 + p.beta * gap;
        let a1 = acceleration(p, w0, tau0, load);
        let w2 = w0 + half * a1;
        let a2 = acceleration(p, w2, tau_mid, load);
        let w3 = w0 + half * a2;
        let a3 = acceleration(p, w3, tau_mid, load);
        let w4 = w0 + h * a3;
        let a4 = acceleration(p, w4, tau_end, load);
        self.motor_position += p.h_sixth * (w0 + 2.0 * (w2 + w3) + w4);
        self.velocity = w0 + p.h_sixth * (a1 + 2.0 * (a2 + a3) + a4);
        self.effort = tau_end;
        self.count = recount(self.count, self.motor_position, p.quantum, p.inv_quantum);
        let half_gap = 0.5 * p.backlash;
        let slack = self.motor_position - self.joint_position;
        if slack > half_gap {
            self.joint_position = self.motor_position - half_gap;
        } else if slack < -half_gap {
            self.joint_position = self.motor_position + half_gap;
        }
    }

    /// The parameters for the next step, read and checked again if a tunable one changed.
    fn params(&mut self, v: &Values) -> Result<Params, ModelError> {
        let key = tunable_key(v);
        match self.params {
            Some((p, k)) if k == key => Ok(p),
            _ => {
                let p = Params::read(v);
                p.check()?;
                self.params = Some((p, key));
                self.count = self.encoder_count(p.quantum, p.inv_quantum);
                Ok(p)
            }
        }
    }

    fn write_outputs(&self, v: &mut Values) {
        let (q, count) = match self.params {
            Some((p, _)) => (p.quantum, self.count),
            // Restored, not stepped yet: no cached count.
            None => {
                let q = quantum(v);
                (q, self.encoder_count(q, 1.0 / q))
            }
        };
        // Model Exchange: the encoder as the last tick read it (a discrete state).
        let count = if self.exchange {
            self.tick_count
        } else {
            count
        };
        let measured = count * q;
        v.set(vr::ENCODER_QUANTUM, q);
        v.set(vr::JOINT_QUANTUM, q);
        v.set(vr::TOTAL_INERTIA, total_inertia(v));
        let error = position_error(
            v.get(vr::POSITION_REF) - measured,
            v.get(vr::POSITION_MODULO),
        );
        let window = in_position_window(v);
        let in_position_error = if self.exchange {
            position_error(self.tick_ref - measured, v.get(vr::POSITION_MODULO))
        } else {
            error
        };
        v.set(
            vr::IN_POSITION,
            in_position_error.abs() <= window
                && self.velocity_estimate.abs() <= v.get(vr::POSITION_GAIN) * window,
        );
        v.set(vr::POSITION_MEAS, measured);
        v.set(vr::POSITION, self.joint());
        v.set(vr::MOTOR_POSITION, self.motor_position);
        v.set(vr::VELOCITY, self.velocity);
        v.set(vr::VELOCITY_ESTIMATE, self.velocity_estimate);
        v.set(vr::TORQUE, self.effort);
        v.set(vr::TORQUE_COMMAND, self.effort_cmd);
        v.set(vr::FOLLOWING_ERROR, error);
        v.set(
            vr::ENCODER_COUNT,
            count.clamp(f64::from(i32::MIN), f64::from(i32::MAX)) as i32,
        );
        v.set(vr::SATURATED, self.saturated);
        self.write_exchange(v);
    }
}

/// Value references of the inputs whose derivatives the drive takes (order 1 and 2): the
/// setpoint and its velocity feed-forward.
const INTERPOLATED: [prrr_fmi_export::variables::Var<f64>; 2] = [vr::POSITION_REF, vr::VELOCITY_FF];

/// The drive's inputs (the knowns of its directional derivatives besides the states).
const INPUTS: [prrr_fmi_export::variables::Var<f64>; 5] = [
    vr::POSITION_REF,
    vr::VELOCITY_FF,
    vr::LOAD_TORQUE,
    vr::TORQUE_FF,
    vr::ACCELERATION_FF,
];

impl Model for Drive {
    fn initialize(&mut self, v: &mut Values, log: &Logger) -> Result<(), ModelError> {
        let p = Params::read(v);
        p.check()?;
        let x0 = v.get(vr::INITIAL_POSITION);
        *self = Drive {
            motor_position: x0,
            joint_position: x0,
            start_time: v.time(),
            readme_found: self.readme_found,
            // Set during initialization for the first doStep.
            input_derivatives: self.input_derivatives,
            params: Some((p, tunable_key(v))),
            ..Drive::default()
        };
        self.count = self.encoder_count(p.quantum, p.inv_quantum);
        self.tick_count = self.count;
        if !in_count_range(self.count) {
            return Err(ModelError::error(format!(
                "initial_position = {x0:e} is beyond the encoder: its count {:e} does not fit \
                 encoder_count (Int32); with joint_quantum = {:e} the axis spans \
                 ±{:e}",
                self.count,
                p.quantum,
                f64::from(i32::MAX) * p.quantum
            )));
        }
        if !self.readme_found {
            log.event("resources/README.txt not readable (no or unusable resource location)");
        }
        self.write_outputs(v);
        Ok(())
    }

    fn evaluate(&mut self, v: &mut Values) {
        if self.exchange {
            self.read_states(v);
        }
        self.write_outputs(v);
    }

    fn update_discrete_states(
        &mut self,
        v: &mut Values,
        _log: &Logger,
    ) -> Result<prrr_fmi_export::model::EventUpdate, ModelError> {
        self.event_iteration(v)
    }

    fn step(&mut self, v: &mut Values, t: f64, h: f64, _log: &Logger) -> Result<(), ModelError> {
        let p = self.params(v)?;
        let d = self.input_derivatives;
        let u = Inputs {
            t,
            r: v.get(vr::POSITION_REF),
            vff: v.get(vr::VELOCITY_FF),
            dr: [d[0], d[1]],
            dvff: [d[2], d[3]],
            load: v.get(vr::LOAD_TORQUE),
            tff: v.get(vr::TORQUE_FF),
            aff: v.get(vr::ACCELERATION_FF),
        };
        let target = floor((t + h - self.start_time) / p.h + 1e-6);
        // Saturating: a target beyond u64 (h of 1e300 s) is u64::MAX.
        let target = if target > 0.0 { target as u64 } else { 0 };
        let needed = target.saturating_sub(self.steps);
        if needed > MAX_INTERNAL_STEPS_PER_CALL {
            return Err(ModelError::retry(format!(
                "a communication step of {h:e} s needs {needed} internal steps of {:e} s \
                 (sample_time / ceil(sample_time / internal_step)), more than the \
                 {MAX_INTERNAL_STEPS_PER_CALL} one doStep performs; nothing was computed: retry \
                 with a step of at most {:e} s",
                p.h,
                MAX_INTERNAL_STEPS_PER_CALL as f64 * p.h
            )));
        }
        while self.steps < target {
            if self.steps % p.substeps == 0 {
                // Tick k = steps / M at t_0 + k·T_s, computed from the index (not accumulated).
                let time = self.start_time + (self.steps / p.substeps) as f64 * p.ts;
                let (r, vff) = u.setpoint(time);
                self.tick(&p, r, vff, &u);
                if p.inv_current_time_constant == 0.0 {
                    // An ideal current loop: the effort is the new reference from the tick on
                    // (as Model Exchange sets its state there).
                    self.effort = self.effort_ref;
                }
                self.ticks = self.steps / p.substeps + 1;
            }
            self.substep(&p, u.load);
            self.steps += 1;
        }
        self.input_derivatives = [0.0; 4];
        self.check_state()?;
        self.write_outputs(v);
        Ok(())
    }

    fn set_input_derivative(
        &mut self,
        _v: &Values,
        input: ValueRef,
        order: i32,
        value: f64,
    ) -> Result<(), ModelError> {
        let Some(which) = INTERPOLATED.iter().position(|i| i.vr() == input) else {
            return Err(ModelError::error(format!(
                "value reference {input} is not an input the drive interpolates (position_ref, \
                 velocity_ff)"
            )));
        };
        if !(1..=2).contains(&order) || value.abs() > AXIS_RANGE {
            return Err(ModelError::error(format!(
                "derivative of order {order} = {value:e}: the drive takes orders 1 and 2 of at \
                 most 1e10"
            )));
        }
        self.input_derivatives[2 * which + order as usize - 1] = value;
        Ok(())
    }

    fn partial_derivative(&self, v: &Values, unknown: ValueRef, known: ValueRef) -> Option<f64> {
        if let Some(p) = self.state_partial(v, unknown, known) {
            return Some(p);
        }
        let is_input = INPUTS.iter().any(|i| *i == known);
        let continuous_output = [
            vr::POSITION_MEAS,
            vr::POSITION,
            vr::MOTOR_POSITION,
            vr::VELOCITY,
            vr::VELOCITY_ESTIMATE,
            vr::TORQUE,
            vr::TORQUE_COMMAND,
            vr::FOLLOWING_ERROR,
        ]
        .iter()
        .any(|o| *o == unknown);
        if !(is_input && continuous_output) {
            return None;
        }
        // Outputs are functions of the state only, except the following error, which is
        // position_ref minus a state function.
        Some(
            if unknown == vr::FOLLOWING_ERROR && known == vr::POSITION_REF {
                1.0
            } else {
                0.0
            },
        )
    }

    fn save_state(&self, w: &mut Writer) {
        state::save_versioned(STATE_VERSION, self, w);
    }

    fn load_state(&mut self, r: &mut Reader<'_>) -> Result<(), StateError> {
        let restored: Drive = state::load_versioned("drive", STATE_VERSION, r)?;
        let d = restored.input_derivatives;
        let fields = [
            restored.motor_position,
            restored.velocity,
            restored.joint_position,
            restored.integral,
            restored.effort,
            restored.effort_ref,
            restored.effort_cmd,
            restored.velocity_estimate,
            restored.tick_count,
            restored.start_time,
            restored.contact_offset,
            restored.tick_ref,
            d[0],
            d[1],
            d[2],
            d[3],
        ];
        if fields.iter().any(|x| !x.is_finite()) {
            return Err(StateError::Invalid(
                "drive state holds a non-finite value".into(),
            ));
        }
        // The resource check belongs to this instance, not to the one that saved.
        *self = Drive {
            readme_found: self.readme_found,
            ..restored
        };
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use prrr_fmi_export::logger::Sink;
    use prrr_fmi_export::Catalog;

    fn steps(d: &mut Drive, v: &mut Values, n: usize, log: &Logger) {
        for _ in 0..n {
            let t = v.time();
            d.step(v, t, 1e-3, log).unwrap();
            v.set_time(t + 1e-3);
        }
    }

    #[test]
    fn the_state_is_the_integrated_values_and_restores_bit_exactly() {
        static CATALOG: Catalog = Catalog::new(&[crate::ENTRY]);
        let log = Logger::new(Sink::None, false);
        let mut v = CATALOG.models()[0].start_values.clone();
        let mut d = Drive {
            readme_found: true,
            ..Drive::default()
        };
        d.initialize(&mut v, &log).unwrap();
        v.set(vr::POSITION_REF, 0.3);
        steps(&mut d, &mut v, 40, &log);
        let mut w = Writer::default();
        d.save_state(&mut w);
        // Version 3 of the drive's state: the version, nine f64 (motor position, velocity,
        // joint position, integral, effort, effort reference, effort command, velocity
        // estimate, count at the last tick), the saturation flag, the step count (u64), four
        // input derivatives and the start time; then Model Exchange's flag, tick count (u64),
        // contact mode (i32), contact offset and setpoint at the last tick.
        assert_eq!(
            w.bytes.len(),
            1 + 9 * 8 + 1 + 8 + 4 * 8 + 8 + 1 + 8 + 4 + 8 + 8
        );
        assert_eq!(w.bytes[0], STATE_VERSION);
        assert_eq!(w.bytes[1..9], d.motor_position.to_bits().to_le_bytes());
        // 40 ms at the default sample time of 0.25 ms, three integration steps per sample
        // (internal_step 0.1 ms).
        assert_eq!(w.bytes[74..82], 480u64.to_le_bytes());

        let mut restored = Drive::default();
        restored.load_state(&mut Reader::new(&w.bytes)).unwrap();
        assert!(
            !restored.readme_found,
            "the resource check is the restoring instance's"
        );
        let mut again = Writer::default();
        restored.save_state(&mut again);
        assert_eq!(again.bytes, w.bytes);
        let mut u = v.clone();
        steps(&mut d, &mut v, 40, &log);
        steps(&mut restored, &mut u, 40, &log);
        assert_eq!(u, v, "the restored drive continues identically");

        let mut not_finite = w.bytes.clone();
        not_finite[9..17].copy_from_slice(&f64::INFINITY.to_bits().to_le_bytes());
        assert!(matches!(
            Drive::default().load_state(&mut Reader::new(&not_finite)),
            Err(StateError::Invalid(_))
        ));
        let mut other_version = w.bytes.clone();
        other_version[0] = STATE_VERSION + 1;
        assert_eq!(
            Drive::default().load_state(&mut Reader::new(&other_version)),
            Err(StateError::ModelVersion {
                model: "drive",
                found: STATE_VERSION + 1,
                expected: STATE_VERSION
            })
        );
    }

    #[test]
    fn floor_equals_libm_bit_for_bit() {
        let mut values = vec![
            0.0,
            -0.0,
            0.5,
            -0.5,
            1.0,
            -1.0,
            -1.0 - f64::EPSILON,
            1.0 - f64::EPSILON / 2.0,
            4.5e15,
            -4.5e15 - 0.5,
            9.2e18,
            -1e300,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::MIN_POSITIVE,
            -f64::MIN_POSITIVE,
        ];
        let mut x = 0.123_f64;
        for _ in 0..100_000 {
            x = (x * 3.7 + 0.31).fract();
            values.push((x - 0.5) * 1e7);
            values.push((x - 0.5) * 3.0);
        }
        for v in values {
            assert_eq!(floor(v).to_bits(), v.floor().to_bits(), "floor({v:e})");
        }
        assert!(floor(f64::NAN).is_nan());
    }

    #[test]
    fn count_is_the_largest_whole_number_of_quanta_not_past_the_position() {
        let mut x = 0.377_f64;
        for q in [
            std::f64::consts::TAU / 3600.0,
            std::f64::consts::TAU / 131_072.0,
            1e-6,
            std::f64::consts::PI / 180.0,
        ] {
            let inv_q = 1.0 / q;
            let mut positions: Vec<f64> = (-2000..2000).map(|k| f64::from(k) * q).collect();
            positions.extend(
                positions
                    .clone()
                    .iter()
                    .flat_map(|p| [p.next_up(), p.next_down()]),
            );
            for _ in 0..100_000 {
                x = (x * 3.7 + 0.31).fract();
                positions.push((x - 0.5) * 20.0);
            }
            for p in positions {
                let c = count_of(p, q, inv_q);
                assert_eq!(c, c.round(), "whole count at {p:e}");
                assert!(
                    c * q <= p && (c + 1.0) * q > p,
                    "count {c} at {p:e}, q {q:e}"
                );
            }
        }
        assert!(count_of(f64::NAN, 1e-3, 1e3).is_nan());
        // Stepping the count along a motion gives the same counts, whatever the move per step.
        let q = std::f64::consts::TAU / 3600.0;
        for step in [1e-7, 3e-4, q, 2.5 * q, 40.0 * q] {
            let (mut position, mut count) = (-0.3, count_of(-0.3, q, 1.0 / q));
            for k in 0..20_000 {
                position += if k % 7000 < 3500 { step } else { -step };
                count = recount(count, position, q, 1.0 / q);
                assert_eq!(count, count_of(position, q, 1.0 / q), "at {position:e}");
            }
        }
    }

    #[test]
    fn tanh_is_within_one_unit_of_libm() {
        for k in -400_000..=400_000 {
            let x = f64::from(k) * 1e-4;
            assert!((tanh(x) - x.tanh()).abs() <= 2.3e-16, "tanh({x})");
        }
        assert_eq!(tanh(-0.0).to_bits(), (-0.0f64).to_bits());
        assert_eq!(tanh(1e300), 1.0);
        // The shortcut from TANH_SATURATION on gives what the formula gives.
        let formula = |x: f64| {
            let e = (-2.0 * x.abs()).exp();
            ((1.0 - e) / (1.0 + e)).copysign(x)
        };
        for x in [19.0, 19.5, 40.0, 1e10, -19.0, -25.0] {
            assert_eq!(tanh(x).to_bits(), formula(x).to_bits(), "tanh({x})");
        }
        let below = TANH_SATURATION.next_down();
        assert_eq!(tanh(below).to_bits(), formula(below).to_bits());
        assert_eq!(
            formula(below),
            1.0,
            "the formula is saturated before the shortcut"
        );
        assert!(tanh(f64::NAN).is_nan());
    }
}

//! The manipulator FMU's variable table: its whole interface (names shared with `prrr kinematics`).

use prrr_fmi_export::units;
use prrr_fmi_export::{Causality, Variable};

/// Value references.
pub mod vr {
    use prrr_fmi_export::ValueRef;
    // Inputs.
    pub const X_REF: ValueRef = 1;
    pub const Y_REF: ValueRef = 2;
    pub const PHI_REF: ValueRef = 3;
    pub const DELTA_CMD: ValueRef = 4;
    pub const TARGET_X: ValueRef = 5;
    pub const TARGET_Y: ValueRef = 6;
    pub const SWITCH_REQUEST: ValueRef = 7;
    pub const THETA_MEAS: [ValueRef; 3] = [8, 9, 10];
    pub const DELTA_MEAS: ValueRef = 11;
    // Outputs.
    pub const THETA: [ValueRef; 3] = [20, 21, 22];
    pub const DELTA: ValueRef = 23;
    pub const PSI: [ValueRef; 3] = [24, 25, 26];
    pub const X: ValueRef = 27;
    pub const Y: ValueRef = 28;
    pub const PHI: ValueRef = 29;
    pub const ERR_X: ValueRef = 30;
    pub const ERR_Y: ValueRef = 31;
    pub const ERR_PHI: ValueRef = 32;
    pub const ERR_XY: ValueRef = 33;
    pub const KAPPA: ValueRef = 34;
    pub const ETA: ValueRef = 35;
    pub const GAMMA: ValueRef = 36;
    pub const DET_A: ValueRef = 37;
    pub const REACHABLE: ValueRef = 38;
    pub const SINGULAR: ValueRef = 39;
    pub const SEGMENT: ValueRef = 40;
    pub const SWITCHING: ValueRef = 41;
    pub const THETA_DOT: [ValueRef; 3] = [42, 43, 44];
    pub const DELTA_DOT: ValueRef = 45;
    pub const X_ACT: ValueRef = 46;
    pub const Y_ACT: ValueRef = 47;
    pub const PHI_ACT: ValueRef = 48;
    pub const DEV_X: ValueRef = 49;
    pub const DEV_Y: ValueRef = 50;
    pub const DEV_PHI: ValueRef = 51;
    pub const DEV_XY: ValueRef = 52;
    pub const NL_ERR_XY: ValueRef = 53;
    pub const NL_ERR_PHI: ValueRef = 54;
    // Parameters.
    pub const OPERATING_MODE: ValueRef = 100;
    pub const CRITERION: ValueRef = 101;
    pub const DELTA_SOURCE: ValueRef = 102;
    pub const DELTA_HOLD: ValueRef = 103;
    pub const USE_MEASURED: ValueRef = 104;
    pub const COMPUTE_NONLINEAR: ValueRef = 105;
    pub const MODE: [ValueRef; 3] = [106, 107, 108];
    pub const DTHETA: [ValueRef; 3] = [109, 110, 111];
    pub const DDELTA: ValueRef = 112;
    /// x_A1, y_A1, x_A2, y_A2, x_A3, y_A3.
    pub const BASE: [ValueRef; 6] = [120, 121, 122, 123, 124, 125];
    /// x_B1p, y_B1p, …: platform joints in the platform frame.
    pub const PLATFORM: [ValueRef; 6] = [126, 127, 128, 129, 130, 131];
    /// l11, l12, l21, l22, l31, l32.
    pub const LINKS: [ValueRef; 6] = [132, 133, 134, 135, 136, 137];
    pub const ALPHA: ValueRef = 138;
    pub const DELTA_MIN: ValueRef = 139;
    pub const DELTA_MAX: ValueRef = 140;
    pub const N_CORNERS: ValueRef = 150;
    pub const TRAJECTORY_PHI: ValueRef = 151;
    /// corner1_x, corner1_y, …, corner8_y.
    pub const CORNERS: [ValueRef; 16] = [
        152, 153, 154, 155, 156, 157, 158, 159, 160, 161, 162, 163, 164, 165, 166, 167,
    ];
    pub const SPEED: ValueRef = 170;
    pub const ACCELERATION: ValueRef = 171;
    pub const DELTA_SPEED: ValueRef = 172;
    pub const DELTA_ACCELERATION: ValueRef = 173;
    pub const SAMPLES_PER_SIDE: ValueRef = 174;
    // Calculated parameters.
    pub const CYCLE_TIME: ValueRef = 200;
    /// The switching pattern: δ per side (pattern_delta1 … 8).
    pub const PATTERN_DELTA: [ValueRef; 8] = [201, 202, 203, 204, 205, 206, 207, 208];
    pub const PATTERN_FEASIBLE: ValueRef = 209;
}

/// Most corners a built-in trajectory can have.
pub const MAX_CORNERS: usize = 8;

use Causality::{CalculatedParameter as Calc, Input, Output, Parameter};

// Direct dependencies of the outputs on the inputs (ModelStructure). The union over every
// configuration: an output that depends on an input in follow mode lists it, though trajectory
// mode ignores the input. tests/hostile.rs observes them by perturbing every input.

/// The desired pose.
const POSE: &[prrr_fmi_export::ValueRef] = &[vr::X_REF, vr::Y_REF, vr::PHI_REF];
/// The desired pose and δ: the commanded configuration (and whether it is reachable).
const FOLLOW_INPUTS: &[prrr_fmi_export::ValueRef] =
    &[vr::X_REF, vr::Y_REF, vr::PHI_REF, vr::DELTA_CMD];
/// The actual pose: forward kinematics of the measured joints, its root chosen near the
/// desired pose (and the desired pose itself without use_measured).
const POSE_AND_MEASURED: &[prrr_fmi_export::ValueRef] = &[
    vr::X_REF,
    vr::Y_REF,
    vr::PHI_REF,
    vr::THETA_MEAS[0],
    vr::THETA_MEAS[1],
    vr::THETA_MEAS[2],
    vr::DELTA_MEAS,
];

/// An angle output of the commanded configuration (depends on the pose and δ unless narrowed).
const fn angle_out(
    vr: prrr_fmi_export::ValueRef,
    name: &'static str,
    text: &'static str,
) -> Variable {
    Variable::float64(vr, name, Output, text)
        .unit(&units::RAD)
        .depends_on(FOLLOW_INPUTS)
}

/// A length output of the commanded configuration (depends on the pose and δ unless narrowed).
const fn length_out(
    vr: prrr_fmi_export::ValueRef,
    name: &'static str,
    text: &'static str,
) -> Variable {
    Variable::float64(vr, name, Output, text)
        .unit(&units::M)
        .depends_on(FOLLOW_INPUTS)
}

const fn length_param(
    vr: prrr_fmi_export::ValueRef,
    name: &'static str,
    text: &'static str,
    start: f64,
) -> Variable {
    Variable::float64(vr, name, Parameter, text)
        .start(start)
        .unit(&units::M)
}

const fn link(vr: prrr_fmi_export::ValueRef, name: &'static str, text: &'static str) -> Variable {
    Variable::float64(vr, name, Parameter, text)
        .start(0.6)
        .range(1e-6, 100.0)
        .unit(&units::M)
}

const fn corner(vr: prrr_fmi_export::ValueRef, name: &'static str, start: f64) -> Variable {
    Variable::float64(
        vr,
        name,
        Parameter,
        "Corner of the built-in trajectory (trajectory mode)",
    )
    .start(start)
    .unit(&units::M)
}

const fn pattern_delta(vr: prrr_fmi_export::ValueRef, name: &'static str) -> Variable {
    Variable::float64(
        vr,
        name,
        Calc,
        "Optimised delta of this side of the built-in trajectory (0 beyond n_corners)",
    )
    .unit(&units::M)
}

/// The variable table.
pub const VARIABLES: &[Variable] = &[
    // ---- Inputs (follow mode and measured joints).
    Variable::float64(vr::X_REF, "x_ref", Input, "Desired x of the platform point E = B1 (follow mode)")
        .start(0.37)
        .unit(&units::M),
    Variable::float64(vr::Y_REF, "y_ref", Input, "Desired y of E (follow mode)")
        .start(0.55)
        .unit(&units::M),
    Variable::float64(vr::PHI_REF, "phi_ref", Input, "Desired platform orientation (follow mode)")
        .start(0.0)
        .unit(&units::RAD),
    Variable::float64(
        vr::DELTA_CMD,
        "delta_cmd",
        Input,
        "Commanded prismatic position (follow mode, delta_source = 0); outside [delta_min, delta_max] it is refused with a warning and the last valid value held",
    )
    .start(0.0)
    .unit(&units::M),
    Variable::float64(
        vr::TARGET_X,
        "target_x",
        Input,
        "x of the end of the next straight segment (follow mode, delta_source = 2)",
    )
    .start(0.37)
    .unit(&units::M),
    Variable::float64(vr::TARGET_Y, "target_y", Input, "y of the end of the next straight segment")
        .start(0.55)
        .unit(&units::M),
    Variable::int32(
        vr::SWITCH_REQUEST,
        "switch_request",
        Input,
        "Request counter (delta_source = 2): each increment optimises delta for the segment from the current pose to (target_x, target_y) and switches; hold the pose while switching is true",
    )
    .start_i32(0),
    Variable::float64(vr::THETA_MEAS[0], "theta1_meas", Input, "Measured theta1 from a drive (use_measured)")
        .start(0.0)
        .unit(&units::RAD),
    Variable::float64(vr::THETA_MEAS[1], "theta2_meas", Input, "Measured theta2 (use_measured)")
        .start(0.0)
        .unit(&units::RAD),
    Variable::float64(vr::THETA_MEAS[2], "theta3_meas", Input, "Measured theta3 (use_measured)")
        .start(0.0)
        .unit(&units::RAD),
    Variable::float64(vr::DELTA_MEAS, "delta_meas", Input, "Measured delta (use_measured)")
        .start(0.0)
        .unit(&units::M),
    // ---- Outputs.
    angle_out(vr::THETA[0], "theta1", "Actuator setpoint theta1 (eq 8), for a drive model"),
    // δ moves only A1 (eq 6): chains 2 and 3 see the pose alone.
    angle_out(vr::THETA[1], "theta2", "Actuator setpoint theta2").depends_on(POSE),
    angle_out(vr::THETA[2], "theta3", "Actuator setpoint theta3").depends_on(POSE),
    length_out(vr::DELTA, "delta", "Prismatic actuator setpoint delta (eq 6)").depends_on(&[vr::DELTA_CMD]),
    angle_out(vr::PSI[0], "psi1", "Passive elbow angle psi1 (eq 7)"),
    angle_out(vr::PSI[1], "psi2", "Passive elbow angle psi2").depends_on(POSE),
    angle_out(vr::PSI[2], "psi3", "Passive elbow angle psi3").depends_on(POSE),
    length_out(vr::X, "x", "Desired x of E").depends_on(&[vr::X_REF]),
    length_out(vr::Y, "y", "Desired y of E").depends_on(&[vr::Y_REF]),
    angle_out(vr::PHI, "phi", "Desired orientation").depends_on(&[vr::PHI_REF]),
    length_out(vr::ERR_X, "err_x", "Linear error bound on x (eq 14; 1.7976931348623157e308, the largest Float64, where unbounded at a singularity)"),
    length_out(vr::ERR_Y, "err_y", "Linear error bound on y (eq 14; largest Float64 where unbounded)"),
    angle_out(vr::ERR_PHI, "err_phi", "Linear error bound on phi (eq 14; largest Float64 where unbounded)"),
    length_out(vr::ERR_XY, "err_xy", "Translational error bound sqrt(err_x^2 + err_y^2) (eq 21; largest Float64 where unbounded)"),
    Variable::float64(vr::KAPPA, "kappa", Output, "Condition number of the rotary block of J' (eq 15; 1.7976931348623157e308, the largest Float64, at a singularity)")
        .depends_on(FOLLOW_INPUTS),
    Variable::float64(vr::ETA, "eta", Output, "Dexterity 1/kappa (eq 19)").depends_on(FOLLOW_INPUTS),
    Variable::float64(vr::GAMMA, "gamma", Output, "Gain of the rotary block of J' (eq 20; largest Float64 at a singularity)")
        .unit(&units::M_PER_RAD)
        .depends_on(FOLLOW_INPUTS),
    Variable::float64(
        vr::DET_A,
        "det_a",
        Output,
        "det A / (l12 l22 l32 |B1B3|): sign = assembly mode, 0 = type-II singularity",
    )
    .depends_on(FOLLOW_INPUTS),
    Variable::boolean(vr::REACHABLE, "reachable", Output, "The desired pose is reachable (else the last valid setpoints are held)")
        .depends_on(FOLLOW_INPUTS),
    Variable::boolean(vr::SINGULAR, "singular", Output, "The configuration is at a type-I or type-II singularity")
        .depends_on(FOLLOW_INPUTS),
    Variable::int32(vr::SEGMENT, "segment", Output, "Side of the built-in trajectory being travelled (1-based; follow mode: switches done)"),
    Variable::boolean(vr::SWITCHING, "switching", Output, "delta is travelling to a new value; the pose is held"),
    // θ̇ = B⁻¹(A ẋ − b δ̇) (eq 9): the rate of the pose is that of the last step, but A and B
    // are those of the current pose, so the rates move with the follow inputs at once.
    Variable::float64(vr::THETA_DOT[0], "theta1_dot", Output, "Rate of theta1 (velocity feed-forward for a drive)")
        .unit(&units::RAD_PER_S)
        .depends_on(FOLLOW_INPUTS),
    Variable::float64(vr::THETA_DOT[1], "theta2_dot", Output, "Rate of theta2")
        .unit(&units::RAD_PER_S)
        .depends_on(FOLLOW_INPUTS),
    Variable::float64(vr::THETA_DOT[2], "theta3_dot", Output, "Rate of theta3")
        .unit(&units::RAD_PER_S)
        .depends_on(FOLLOW_INPUTS),
    // 0 while the pose is unreachable, which the follow inputs decide at once.
    Variable::float64(vr::DELTA_DOT, "delta_dot", Output, "Rate of delta (0 while the pose is unreachable)")
        .unit(&units::M_PER_S)
        .depends_on(FOLLOW_INPUTS),
    // Without use_measured the actual pose is the desired one: the desired pose counts too.
    Variable::float64(vr::X_ACT, "x_act", Output, "Actual x from the measured joints by forward kinematics (use_measured; else x)")
        .unit(&units::M)
        .depends_on(POSE_AND_MEASURED),
    Variable::float64(vr::Y_ACT, "y_act", Output, "Actual y (use_measured; else y)")
        .unit(&units::M)
        .depends_on(POSE_AND_MEASURED),
    Variable::float64(vr::PHI_ACT, "phi_act", Output, "Actual phi (use_measured; else phi)")
        .unit(&units::RAD)
        .depends_on(POSE_AND_MEASURED),
    Variable::float64(vr::DEV_X, "dev_x", Output, "x_act - x (use_measured)")
        .unit(&units::M)
        .depends_on(POSE_AND_MEASURED),
    Variable::float64(vr::DEV_Y, "dev_y", Output, "y_act - y (use_measured)")
        .unit(&units::M)
        .depends_on(POSE_AND_MEASURED),
    Variable::float64(vr::DEV_PHI, "dev_phi", Output, "phi_act - phi (use_measured)")
        .unit(&units::RAD)
        .depends_on(POSE_AND_MEASURED),
    Variable::float64(vr::DEV_XY, "dev_xy", Output, "sqrt(dev_x^2 + dev_y^2) (use_measured)")
        .unit(&units::M)
        .depends_on(POSE_AND_MEASURED),
    length_out(vr::NL_ERR_XY, "nl_err_xy", "Nonlinear worst case of the translational error over the 16 corners of the joint-error box (compute_nonlinear; 1.7976931348623157e308, the largest Float64, where a corner has no pose)"),
    angle_out(vr::NL_ERR_PHI, "nl_err_phi", "Nonlinear worst case of the orientation error (compute_nonlinear; largest Float64 where a corner has no pose)"),
    // ---- Parameters: operation.
    Variable::int32(vr::OPERATING_MODE, "operating_mode", Parameter, "0 = trajectory mode (built-in trajectory and switching pattern), 1 = follow mode (pose from the inputs)")
        .start_i32(0)
        .range(0.0, 1.0),
    Variable::int32(vr::CRITERION, "criterion", Parameter, "Switching-pattern criterion: 0 = none (non-redundant 3RRR, delta = 0, ddelta ignored), 1 = dexterity eta, 2 = gain gamma")
        .start_i32(2)
        .range(0.0, 2.0),
    Variable::int32(vr::DELTA_SOURCE, "delta_source", Parameter, "Follow mode: 0 = input delta_cmd, 1 = parameter delta_hold, 2 = switched by the FMU on switch_request")
        .start_i32(0)
        .range(0.0, 2.0),
    Variable::float64(vr::DELTA_HOLD, "delta_hold", Parameter, "delta held in follow mode with delta_source = 1")
        .start(0.0)
        .unit(&units::M),
    Variable::boolean(vr::USE_MEASURED, "use_measured", Parameter, "Compute the actual pose from theta*_meas, delta_meas by forward kinematics")
        .start_bool(false),
    Variable::boolean(vr::COMPUTE_NONLINEAR, "compute_nonlinear", Parameter, "Also compute the nonlinear worst case (16 forward kinematics per step)")
        .start_bool(false),
    Variable::int32(vr::MODE[0], "mode1", Parameter, "Working mode of chain 1: sign of psi1 (+1 or -1)")
        .start_i32(1)
        .range(-1.0, 1.0),
    Variable::int32(vr::MODE[1], "mode2", Parameter, "Working mode of chain 2 (+1 or -1)")
        .start_i32(1)
        .range(-1.0, 1.0),
    Variable::int32(vr::MODE[2], "mode3", Parameter, "Working mode of chain 3 (+1 or -1)")
        .start_i32(1)
        .range(-1.0, 1.0),
    Variable::float64(vr::DTHETA[0], "dtheta1", Parameter, "Joint error of theta1 (eq 14; paper: 0.1 deg)")
        .start(0.001_745_329_251_994_329_5)
        .range(0.0, 1.0)
        .unit(&units::RAD),
    Variable::float64(vr::DTHETA[1], "dtheta2", Parameter, "Joint error of theta2")
        .start(0.001_745_329_251_994_329_5)
        .range(0.0, 1.0)
        .unit(&units::RAD),
    Variable::float64(vr::DTHETA[2], "dtheta3", Parameter, "Joint error of theta3")
        .start(0.001_745_329_251_994_329_5)
        .range(0.0, 1.0)
        .unit(&units::RAD),
    Variable::float64(vr::DDELTA, "ddelta", Parameter, "Joint error of delta (paper: 10 um)")
        .start(1e-5)
        .range(0.0, 1.0)
        .unit(&units::M),
    // ---- Parameters: geometry xi (Table I).
    length_param(vr::BASE[0], "x_A1", "Base joint A1 at delta = 0, x", 0.6),
    length_param(vr::BASE[1], "y_A1", "Base joint A1 at delta = 0, y", 1.039_230_484_541_326_4),
    length_param(vr::BASE[2], "x_A2", "Base joint A2, x", 0.0),
    length_param(vr::BASE[3], "y_A2", "Base joint A2, y", 0.0),
    length_param(vr::BASE[4], "x_A3", "Base joint A3, x", 1.2),
    length_param(vr::BASE[5], "y_A3", "Base joint A3, y", 0.0),
    length_param(vr::PLATFORM[0], "x_B1p", "Platform joint B1 in the platform frame, x (the pose is that of E; E = B1 when 0)", 0.0),
    length_param(vr::PLATFORM[1], "y_B1p", "Platform joint B1 in the platform frame, y", 0.0),
    length_param(vr::PLATFORM[2], "x_B2p", "Platform joint B2 in the platform frame, x", -0.1),
    length_param(vr::PLATFORM[3], "y_B2p", "Platform joint B2 in the platform frame, y", -0.173_205_080_756_887_72),
    length_param(vr::PLATFORM[4], "x_B3p", "Platform joint B3 in the platform frame, x", 0.1),
    length_param(vr::PLATFORM[5], "y_B3p", "Platform joint B3 in the platform frame, y", -0.173_205_080_756_887_72),
    link(vr::LINKS[0], "l11", "Proximal link of chain 1"),
    link(vr::LINKS[1], "l12", "Distal link of chain 1"),
    link(vr::LINKS[2], "l21", "Proximal link of chain 2"),
    link(vr::LINKS[3], "l22", "Distal link of chain 2"),
    link(vr::LINKS[4], "l31", "Proximal link of chain 3"),
    link(vr::LINKS[5], "l32", "Distal link of chain 3"),
    Variable::float64(vr::ALPHA, "alpha", Parameter, "Direction of the prismatic actuator against the x axis (eq 6)")
        .start(0.0)
        .unit(&units::RAD),
    length_param(vr::DELTA_MIN, "delta_min", "Lower limit of delta", -0.5),
    length_param(vr::DELTA_MAX, "delta_max", "Upper limit of delta", 0.5),
    // ---- Parameters: the built-in trajectory (default: trajectory I at phi = 0).
    Variable::int32(vr::N_CORNERS, "n_corners", Parameter, "Corners of the built-in closed trajectory (3 to 8), travelled clockwise")
        .start_i32(3)
        .range(3.0, 8.0),
    Variable::float64(vr::TRAJECTORY_PHI, "trajectory_phi", Parameter, "Constant platform orientation along the built-in trajectory")
        .start(0.0)
        .unit(&units::RAD),
    corner(vr::CORNERS[0], "corner1_x", 0.555),
    corner(vr::CORNERS[1], "corner1_y", 0.572),
    corner(vr::CORNERS[2], "corner2_x", 0.185),
    corner(vr::CORNERS[3], "corner2_y", 0.525),
    corner(vr::CORNERS[4], "corner3_x", 0.293),
    corner(vr::CORNERS[5], "corner3_y", 0.821),
    corner(vr::CORNERS[6], "corner4_x", 0.0),
    corner(vr::CORNERS[7], "corner4_y", 0.0),
    corner(vr::CORNERS[8], "corner5_x", 0.0),
    corner(vr::CORNERS[9], "corner5_y", 0.0),
    corner(vr::CORNERS[10], "corner6_x", 0.0),
    corner(vr::CORNERS[11], "corner6_y", 0.0),
    corner(vr::CORNERS[12], "corner7_x", 0.0),
    corner(vr::CORNERS[13], "corner7_y", 0.0),
    corner(vr::CORNERS[14], "corner8_x", 0.0),
    corner(vr::CORNERS[15], "corner8_y", 0.0),
    Variable::float64(vr::SPEED, "speed", Parameter, "Platform path speed limit")
        .start(0.1)
        .range(1e-6, 10.0)
        .unit(&units::M_PER_S),
    Variable::float64(vr::ACCELERATION, "acceleration", Parameter, "Platform path acceleration limit")
        .start(0.5)
        .range(1e-6, 100.0)
        .unit(&units::M_PER_S2),
    Variable::float64(vr::DELTA_SPEED, "delta_speed", Parameter, "Speed limit of delta during a switch")
        .start(0.1)
        .range(1e-6, 10.0)
        .unit(&units::M_PER_S),
    Variable::float64(vr::DELTA_ACCELERATION, "delta_acceleration", Parameter, "Acceleration limit of delta during a switch")
        .start(0.5)
        .range(1e-6, 100.0)
        .unit(&units::M_PER_S2),
    Variable::int32(vr::SAMPLES_PER_SIDE, "samples_per_side", Parameter, "Samples per side for the switching-pattern optimisation (paper: 51)")
        .start_i32(51)
        .range(2.0, 10000.0),
    // ---- Calculated parameters: the switching pattern.
    Variable::float64(vr::CYCLE_TIME, "cycle_time", Calc, "Duration of one cycle of the built-in trajectory, switches included")
        .unit(&units::S),
    pattern_delta(vr::PATTERN_DELTA[0], "pattern_delta1"),
    pattern_delta(vr::PATTERN_DELTA[1], "pattern_delta2"),
    pattern_delta(vr::PATTERN_DELTA[2], "pattern_delta3"),
    pattern_delta(vr::PATTERN_DELTA[3], "pattern_delta4"),
    pattern_delta(vr::PATTERN_DELTA[4], "pattern_delta5"),
    pattern_delta(vr::PATTERN_DELTA[5], "pattern_delta6"),
    pattern_delta(vr::PATTERN_DELTA[6], "pattern_delta7"),
    pattern_delta(vr::PATTERN_DELTA[7], "pattern_delta8"),
    Variable::boolean(vr::PATTERN_FEASIBLE, "pattern_feasible", Calc, "Every side has a feasible delta and every corner switch is feasible"),
];

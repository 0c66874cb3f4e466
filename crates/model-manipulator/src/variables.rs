//! The manipulator FMU's variable table: its whole interface (names shared with `prrr kinematics`),
//! declared once; the value references follow from the order of declaration.

use prrr_fmi_export::units;
use prrr_fmi_export::variables::{refs, Decl};
use prrr_fmi_export::{Causality, ValueRef};

/// Most corners a built-in trajectory can have.
pub const MAX_CORNERS: usize = 8;

use Causality::{CalculatedParameter as Calc, Input, Output, Parameter};

// Direct dependencies of the outputs on the inputs (ModelStructure). The union over every
// configuration: an output that depends on an input in follow mode lists it, though trajectory
// mode ignores the input. tests/hostile.rs observes them by perturbing every input.

/// The desired pose.
const POSE: &[ValueRef] = &refs([vr::X_REF, vr::Y_REF, vr::PHI_REF]);
/// The desired pose and δ: the commanded configuration (and whether it is reachable).
const FOLLOW_INPUTS: &[ValueRef] = &refs([vr::X_REF, vr::Y_REF, vr::PHI_REF, vr::DELTA_CMD]);
/// The actual pose: forward kinematics of the measured joints, its root chosen near the
/// desired pose (and the desired pose itself without use_measured).
const POSE_AND_MEASURED: &[ValueRef] = &refs([
    vr::X_REF,
    vr::Y_REF,
    vr::PHI_REF,
    vr::THETA_MEAS[0],
    vr::THETA_MEAS[1],
    vr::THETA_MEAS[2],
    vr::DELTA_MEAS,
]);

/// The physical pose: forward kinematics of the true joints, root chosen near the desired pose.
const POSE_AND_TRUE: &[ValueRef] = &refs([
    vr::X_REF,
    vr::Y_REF,
    vr::PHI_REF,
    vr::THETA_TRUE[0],
    vr::THETA_TRUE[1],
    vr::THETA_TRUE[2],
    vr::DELTA_TRUE,
]);

const fn mass(name: &'static str, text: &'static str, start: f64) -> Decl<f64> {
    Decl::float64(name, Parameter, text)
        .start(start)
        .range(0.0, 1e4)
        .unit(&units::KG)
}

const fn inertia(name: &'static str, text: &'static str, start: f64) -> Decl<f64> {
    Decl::float64(name, Parameter, text)
        .start(start)
        .range(0.0, 1e4)
        .unit(&units::KG_M2)
}

/// An angle output of the commanded configuration (depends on the pose and δ unless narrowed).
const fn angle_out(name: &'static str, text: &'static str) -> Decl<f64> {
    Decl::float64(name, Output, text)
        .unit(&units::RAD)
        .depends_on(FOLLOW_INPUTS)
}

/// A length output of the commanded configuration (depends on the pose and δ unless narrowed).
const fn length_out(name: &'static str, text: &'static str) -> Decl<f64> {
    Decl::float64(name, Output, text)
        .unit(&units::M)
        .depends_on(FOLLOW_INPUTS)
}

const fn length_param(name: &'static str, text: &'static str, start: f64) -> Decl<f64> {
    Decl::float64(name, Parameter, text)
        .start(start)
        .unit(&units::M)
}

const fn link(name: &'static str, text: &'static str) -> Decl<f64> {
    Decl::float64(name, Parameter, text)
        .start(0.6)
        .range(1e-6, 100.0)
        .unit(&units::M)
}

const fn corner(name: &'static str, start: f64) -> Decl<f64> {
    Decl::float64(
        name,
        Parameter,
        "Corner of the built-in trajectory (trajectory mode)",
    )
    .start(start)
    .unit(&units::M)
}

const fn pattern_delta(name: &'static str) -> Decl<f64> {
    Decl::float64(
        name,
        Calc,
        "Optimised delta of this side of the built-in trajectory (0 beyond n_corners)",
    )
    .unit(&units::M)
}

prrr_fmi_export::variables! {
    /// The variable table.
    pub const VARIABLES;
    /// Typed handles of the manipulator's variables.
    pub mod vr;
    // ---- Inputs (follow mode and measured joints).
    X_REF: f64 = Decl::float64(
        "x_ref",
        Input,
        "Desired x of the platform point E = B1 (follow mode)",
    )
    .start(0.37)
    .unit(&units::M);
    Y_REF: f64 = Decl::float64("y_ref", Input, "Desired y of E (follow mode)")
        .start(0.55)
        .unit(&units::M);
    PHI_REF: f64 = Decl::float64("phi_ref", Input, "Desired platform orientation (follow mode)")
        .start(0.0)
        .unit(&units::RAD);
    DELTA_CMD: f64 = Decl::float64(
        "delta_cmd",
        Input,
        "Commanded prismatic position (follow mode, delta_source = 0); outside [delta_min, delta_max] it is refused with a warning and the last valid value held",
    )
    .start(0.0)
    .unit(&units::M);
    TARGET_X: f64 = Decl::float64(
        "target_x",
        Input,
        "x of the end of the next straight segment (follow mode, delta_source = 2)",
    )
    .start(0.37)
    .unit(&units::M);
    TARGET_Y: f64 = Decl::float64("target_y", Input, "y of the end of the next straight segment")
        .start(0.55)
        .unit(&units::M);
    SWITCH_REQUEST: i32 = Decl::int32(
        "switch_request",
        Input,
        "Request counter (delta_source = 2): each increment optimises delta for the segment from the current pose to (target_x, target_y) and switches; hold the pose while switching is true",
    )
    .start(0);
    THETA_MEAS: [f64; 3] = [
        Decl::float64("theta1_meas", Input, "Measured theta1 from a drive (use_measured)")
            .start(0.0)
            .unit(&units::RAD),
        Decl::float64("theta2_meas", Input, "Measured theta2 (use_measured)")
            .start(0.0)
            .unit(&units::RAD),
        Decl::float64("theta3_meas", Input, "Measured theta3 (use_measured)")
            .start(0.0)
            .unit(&units::RAD),
    ];
    DELTA_MEAS: f64 = Decl::float64("delta_meas", Input, "Measured delta (use_measured)")
        .start(0.0)
        .unit(&units::M);
    // ---- Outputs.
    @ 20
    // Output derivatives (fmi2GetRealOutputDerivatives): order 1 = the `*_dot` outputs, order
    // 2 = the joint accelerations of the commanded motion (Model::output_derivative).
    THETA: [f64; 3] = [
        angle_out("theta1", "Actuator setpoint theta1 (eq 8), for a drive model").with_derivatives(2),
        // δ moves only A1 (eq 6): chains 2 and 3 see the pose alone.
        angle_out("theta2", "Actuator setpoint theta2")
            .depends_on(POSE)
            .with_derivatives(2),
        angle_out("theta3", "Actuator setpoint theta3")
            .depends_on(POSE)
            .with_derivatives(2),
    ];
    DELTA: f64 = length_out("delta", "Prismatic actuator setpoint delta (eq 6)")
        .depends_on(&[vr::DELTA_CMD.vr()])
        .with_derivatives(2);
    PSI: [f64; 3] = [
        angle_out("psi1", "Passive elbow angle psi1 (eq 7)"),
        angle_out("psi2", "Passive elbow angle psi2").depends_on(POSE),
        angle_out("psi3", "Passive elbow angle psi3").depends_on(POSE),
    ];
    X: f64 = length_out("x", "Desired x of E").depends_on(&[vr::X_REF.vr()]);
    Y: f64 = length_out("y", "Desired y of E").depends_on(&[vr::Y_REF.vr()]);
    PHI: f64 = angle_out("phi", "Desired orientation").depends_on(&[vr::PHI_REF.vr()]);
    ERR_X: f64 = length_out(
        "err_x",
        "Linear error bound on x (eq 14; 1.7976931348623157e308, the largest Float64, where unbounded at a singularity)",
    );
    ERR_Y: f64 = length_out(
        "err_y",
        "Linear error bound on y (eq 14; largest Float64 where unbounded)",
    );
    ERR_PHI: f64 = angle_out(
        "err_phi",
        "Linear error bound on phi (eq 14; largest Float64 where unbounded)",
    );
    ERR_XY: f64 = length_out(
        "err_xy",
        "Translational error bound sqrt(err_x^2 + err_y^2) (eq 21; largest Float64 where unbounded)",
    );
    KAPPA: f64 = Decl::float64(
        "kappa",
        Output,
        "Condition number of the rotary block of J' (eq 15; 1.7976931348623157e308, the largest Float64, at a singularity)",
    )
    .depends_on(FOLLOW_INPUTS);
    ETA: f64 = Decl::float64("eta", Output, "Dexterity 1/kappa (eq 19)").depends_on(FOLLOW_INPUTS);
    GAMMA: f64 = Decl::float64(
        "gamma",
        Output,
        "Gain of the rotary block of J' (eq 20; largest Float64 at a singularity)",
    )
    .unit(&units::M_PER_RAD)
    .depends_on(FOLLOW_INPUTS);
    DET_A: f64 = Decl::float64(
        "det_a",
        Output,
        "det A / (l12 l22 l32 |B1B3|): sign = assembly mode, 0 = type-II singularity",
    )
    .depends_on(FOLLOW_INPUTS);
    REACHABLE: bool = Decl::boolean(
        "reachable",
        Output,
        "The desired pose is reachable (else the last valid setpoints are held)",
    )
    .depends_on(FOLLOW_INPUTS);
    SINGULAR: bool = Decl::boolean(
        "singular",
        Output,
        "The configuration is at a type-I or type-II singularity",
    )
    .depends_on(FOLLOW_INPUTS);
    SEGMENT: i32 = Decl::int32(
        "segment",
        Output,
        "Side of the built-in trajectory being travelled (1-based; follow mode: switches done)",
    );
    SWITCHING: bool = Decl::boolean(
        "switching",
        Output,
        "delta is travelling to a new value; the pose is held",
    );
    // θ̇ = B⁻¹(A ẋ − b δ̇) (eq 9): the rate of the pose is that of the last step, but A and B
    // are those of the current pose, so the rates move with the follow inputs at once.
    THETA_DOT: [f64; 3] = [
        Decl::float64("theta1_dot", Output, "Rate of theta1 (velocity feed-forward for a drive)")
            .unit(&units::RAD_PER_S)
            .depends_on(FOLLOW_INPUTS)
            .with_derivatives(1),
        Decl::float64("theta2_dot", Output, "Rate of theta2")
            .unit(&units::RAD_PER_S)
            .depends_on(FOLLOW_INPUTS)
            .with_derivatives(1),
        Decl::float64("theta3_dot", Output, "Rate of theta3")
            .unit(&units::RAD_PER_S)
            .depends_on(FOLLOW_INPUTS)
            .with_derivatives(1),
    ];
    // 0 while the pose is unreachable, which the follow inputs decide at once.
    DELTA_DOT: f64 = Decl::float64(
        "delta_dot",
        Output,
        "Rate of delta (0 while the pose is unreachable)",
    )
    .unit(&units::M_PER_S)
    .depends_on(FOLLOW_INPUTS)
    .with_derivatives(1);
    // Without use_measured the actual pose is the desired one: the desired pose counts too.
    X_ACT: f64 = Decl::float64(
        "x_act",
        Output,
        "Actual x from the measured joints by forward kinematics (use_measured; else x)",
    )
    .unit(&units::M)
    .depends_on(POSE_AND_MEASURED);
    Y_ACT: f64 = Decl::float64("y_act", Output, "Actual y (use_measured; else y)")
        .unit(&units::M)
        .depends_on(POSE_AND_MEASURED);
    PHI_ACT: f64 = Decl::float64("phi_act", Output, "Actual phi (use_measured; else phi)")
        .unit(&units::RAD)
        .depends_on(POSE_AND_MEASURED);
    DEV_X: f64 = Decl::float64("dev_x", Output, "x_act - x (use_measured)")
        .unit(&units::M)
        .depends_on(POSE_AND_MEASURED);
    DEV_Y: f64 = Decl::float64("dev_y", Output, "y_act - y (use_measured)")
        .unit(&units::M)
        .depends_on(POSE_AND_MEASURED);
    DEV_PHI: f64 = Decl::float64("dev_phi", Output, "phi_act - phi (use_measured)")
        .unit(&units::RAD)
        .depends_on(POSE_AND_MEASURED);
    DEV_XY: f64 = Decl::float64("dev_xy", Output, "sqrt(dev_x^2 + dev_y^2) (use_measured)")
        .unit(&units::M)
        .depends_on(POSE_AND_MEASURED);
    NL_ERR_XY: f64 = length_out(
        "nl_err_xy",
        "Nonlinear worst case of the translational error over the 16 corners of the joint-error box (compute_nonlinear; 1.7976931348623157e308, the largest Float64, where a corner has no pose)",
    );
    NL_ERR_PHI: f64 = angle_out(
        "nl_err_phi",
        "Nonlinear worst case of the orientation error (compute_nonlinear; largest Float64 where a corner has no pose)",
    );
    // ---- Parameters: operation.
    @ 100
    OPERATING_MODE: i32 = Decl::int32(
        "operating_mode",
        Parameter,
        "0 = trajectory mode (built-in trajectory and switching pattern), 1 = follow mode (pose from the inputs)",
    )
    .start(0)
    .range(0, 1);
    CRITERION: i32 = Decl::int32(
        "criterion",
        Parameter,
        "Switching-pattern criterion: 0 = none (non-redundant 3RRR, delta = 0, ddelta ignored), 1 = dexterity eta, 2 = gain gamma",
    )
    .start(2)
    .range(0, 2);
    DELTA_SOURCE: i32 = Decl::int32(
        "delta_source",
        Parameter,
        "Follow mode: 0 = input delta_cmd, 1 = parameter delta_hold, 2 = switched by the FMU on switch_request",
    )
    .start(0)
    .range(0, 2);
    DELTA_HOLD: f64 = Decl::float64(
        "delta_hold",
        Parameter,
        "delta held in follow mode with delta_source = 1",
    )
    .start(0.0)
    .unit(&units::M);
    USE_MEASURED: bool = Decl::boolean(
        "use_measured",
        Parameter,
        "Compute the actual pose from theta*_meas, delta_meas by forward kinematics",
    )
    .start(false);
    COMPUTE_NONLINEAR: bool = Decl::boolean(
        "compute_nonlinear",
        Parameter,
        "Also compute the nonlinear worst case (16 forward kinematics per step)",
    )
    .start(false);
    MODE: [i32; 3] = [
        Decl::int32("mode1", Parameter, "Working mode of chain 1: sign of psi1 (+1 or -1)")
            .start(1)
            .range(-1, 1),
        Decl::int32("mode2", Parameter, "Working mode of chain 2 (+1 or -1)")
            .start(1)
            .range(-1, 1),
        Decl::int32("mode3", Parameter, "Working mode of chain 3 (+1 or -1)")
            .start(1)
            .range(-1, 1),
    ];
    DTHETA: [f64; 3] = [
        Decl::float64("dtheta1", Parameter, "Joint error of theta1 (eq 14; paper: 0.1 deg)")
            .start(0.001_745_329_251_994_329_5)
            .range(0.0, 1.0)
            .unit(&units::RAD),
        Decl::float64("dtheta2", Parameter, "Joint error of theta2")
            .start(0.001_745_329_251_994_329_5)
            .range(0.0, 1.0)
            .unit(&units::RAD),
        Decl::float64("dtheta3", Parameter, "Joint error of theta3")
            .start(0.001_745_329_251_994_329_5)
            .range(0.0, 1.0)
            .unit(&units::RAD),
    ];
    DDELTA: f64 = Decl::float64("ddelta", Parameter, "Joint error of delta (paper: 10 um)")
        .start(1e-5)
        .range(0.0, 1.0)
        .unit(&units::M);
    // ---- Parameters: geometry xi (Table I).
    @ 120
    /// x_A1, y_A1, x_A2, y_A2, x_A3, y_A3.
    BASE: [f64; 6] = [
        length_param("x_A1", "Base joint A1 at delta = 0, x", 0.6),
        length_param("y_A1", "Base joint A1 at delta = 0, y", 1.039_230_484_541_326_4),
        length_param("x_A2", "Base joint A2, x", 0.0),
        length_param("y_A2", "Base joint A2, y", 0.0),
        length_param("x_A3", "Base joint A3, x", 1.2),
        length_param("y_A3", "Base joint A3, y", 0.0),
    ];
    /// x_B1p, y_B1p, …: platform joints in the platform frame.
    PLATFORM: [f64; 6] = [
        length_param(
            "x_B1p",
            "Platform joint B1 in the platform frame, x (the pose is that of E; E = B1 when 0)",
            0.0,
        ),
        length_param("y_B1p", "Platform joint B1 in the platform frame, y", 0.0),
        length_param("x_B2p", "Platform joint B2 in the platform frame, x", -0.1),
        length_param(
            "y_B2p",
            "Platform joint B2 in the platform frame, y",
            -0.173_205_080_756_887_72,
        ),
        length_param("x_B3p", "Platform joint B3 in the platform frame, x", 0.1),
        length_param(
            "y_B3p",
            "Platform joint B3 in the platform frame, y",
            -0.173_205_080_756_887_72,
        ),
    ];
    /// l11, l12, l21, l22, l31, l32.
    LINKS: [f64; 6] = [
        link("l11", "Proximal link of chain 1"),
        link("l12", "Distal link of chain 1"),
        link("l21", "Proximal link of chain 2"),
        link("l22", "Distal link of chain 2"),
        link("l31", "Proximal link of chain 3"),
        link("l32", "Distal link of chain 3"),
    ];
    ALPHA: f64 = Decl::float64(
        "alpha",
        Parameter,
        "Direction of the prismatic actuator against the x axis (eq 6)",
    )
    .start(0.0)
    .unit(&units::RAD);
    DELTA_MIN: f64 = length_param("delta_min", "Lower limit of delta", -0.5);
    DELTA_MAX: f64 = length_param("delta_max", "Upper limit of delta", 0.5);
    // ---- Parameters: the built-in trajectory (default: trajectory I at phi = 0).
    @ 150
    N_CORNERS: i32 = Decl::int32(
        "n_corners",
        Parameter,
        "Corners of the built-in closed trajectory (3 to 8), travelled clockwise",
    )
    .start(3)
    .range(3, 8);
    TRAJECTORY_PHI: f64 = Decl::float64(
        "trajectory_phi",
        Parameter,
        "Constant platform orientation along the built-in trajectory",
    )
    .start(0.0)
    .unit(&units::RAD);
    /// corner1_x, corner1_y, …, corner8_y.
    CORNERS: [f64; 16] = [
        corner("corner1_x", 0.555),
        corner("corner1_y", 0.572),
        corner("corner2_x", 0.185),
        corner("corner2_y", 0.525),
        corner("corner3_x", 0.293),
        corner("corner3_y", 0.821),
        corner("corner4_x", 0.0),
        corner("corner4_y", 0.0),
        corner("corner5_x", 0.0),
        corner("corner5_y", 0.0),
        corner("corner6_x", 0.0),
        corner("corner6_y", 0.0),
        corner("corner7_x", 0.0),
        corner("corner7_y", 0.0),
        corner("corner8_x", 0.0),
        corner("corner8_y", 0.0),
    ];
    @ 170
    SPEED: f64 = Decl::float64("speed", Parameter, "Platform path speed limit")
        .start(0.1)
        .range(1e-6, 10.0)
        .unit(&units::M_PER_S);
    ACCELERATION: f64 = Decl::float64("acceleration", Parameter, "Platform path acceleration limit")
        .start(0.5)
        .range(1e-6, 100.0)
        .unit(&units::M_PER_S2);
    DELTA_SPEED: f64 = Decl::float64(
        "delta_speed",
        Parameter,
        "Speed limit of delta during a switch",
    )
    .start(0.1)
    .range(1e-6, 10.0)
    .unit(&units::M_PER_S);
    DELTA_ACCELERATION: f64 = Decl::float64(
        "delta_acceleration",
        Parameter,
        "Acceleration limit of delta during a switch",
    )
    .start(0.5)
    .range(1e-6, 100.0)
    .unit(&units::M_PER_S2);
    SAMPLES_PER_SIDE: i32 = Decl::int32(
        "samples_per_side",
        Parameter,
        "Samples per side for the switching-pattern optimisation (paper: 51)",
    )
    .start(51)
    .range(2, 10000);
    // ---- Calculated parameters: the switching pattern.
    @ 200
    CYCLE_TIME: f64 = Decl::float64(
        "cycle_time",
        Calc,
        "Duration of one cycle of the built-in trajectory, switches included",
    )
    .unit(&units::S);
    /// The switching pattern: δ per side (pattern_delta1 … 8).
    PATTERN_DELTA: [f64; 8] = [
        pattern_delta("pattern_delta1"),
        pattern_delta("pattern_delta2"),
        pattern_delta("pattern_delta3"),
        pattern_delta("pattern_delta4"),
        pattern_delta("pattern_delta5"),
        pattern_delta("pattern_delta6"),
        pattern_delta("pattern_delta7"),
        pattern_delta("pattern_delta8"),
    ];
    PATTERN_FEASIBLE: bool = Decl::boolean(
        "pattern_feasible",
        Calc,
        "Every side has a feasible delta and every corner switch is feasible",
    );
    // ---- Inputs: the true joint positions wired from the drives, for the physical pose error.
    @ 220
    THETA_TRUE: [f64; 3] = [
        Decl::float64(
            "theta1_true",
            Input,
            "True (load-side) theta1 from a drive's position (use_true)",
        )
        .start(0.0)
        .unit(&units::RAD),
        Decl::float64("theta2_true", Input, "True theta2 (use_true)")
            .start(0.0)
            .unit(&units::RAD),
        Decl::float64("theta3_true", Input, "True theta3 (use_true)")
            .start(0.0)
            .unit(&units::RAD),
    ];
    DELTA_TRUE: f64 = Decl::float64("delta_true", Input, "True delta (use_true)")
        .start(0.0)
        .unit(&units::M);
    // ---- Outputs: physical pose error, robot loads, in-position handshake.
    @ 230
    DEV_PHYS_X: f64 = Decl::float64(
        "dev_phys_x",
        Output,
        "Physical pose error in x: forward kinematics of theta*_true, delta_true minus x (use_true; else 0)",
    )
    .unit(&units::M)
    .depends_on(POSE_AND_TRUE);
    DEV_PHYS_Y: f64 = Decl::float64("dev_phys_y", Output, "Physical pose error in y (use_true; else 0)")
        .unit(&units::M)
        .depends_on(POSE_AND_TRUE);
    DEV_PHYS_PHI: f64 = Decl::float64(
        "dev_phys_phi",
        Output,
        "Physical orientation error (use_true; else 0)",
    )
    .unit(&units::RAD)
    .depends_on(POSE_AND_TRUE);
    DEV_PHYS_XY: f64 = Decl::float64(
        "dev_phys_xy",
        Output,
        "sqrt(dev_phys_x^2 + dev_phys_y^2) (use_true; else 0)",
    )
    .unit(&units::M)
    .depends_on(POSE_AND_TRUE);
    TAU: [f64; 3] = [
        Decl::float64(
            "tau1",
            Output,
            "Joint torque of theta1 that the commanded motion needs (rigid-body inverse dynamics, for a drive's load_torque; 0 where it has none)",
        )
        .unit(&units::N_M)
        .depends_on(FOLLOW_INPUTS),
        Decl::float64("tau2", Output, "Joint torque of theta2 for the commanded motion")
            .unit(&units::N_M)
            .depends_on(FOLLOW_INPUTS),
        Decl::float64("tau3", Output, "Joint torque of theta3 for the commanded motion")
            .unit(&units::N_M)
            .depends_on(FOLLOW_INPUTS),
    ];
    F_DELTA: f64 = Decl::float64(
        "f_delta",
        Output,
        "Force of the prismatic actuator delta for the commanded motion (the carriage carries A1)",
    )
    .unit(&units::N)
    .depends_on(FOLLOW_INPUTS);
    WAIT_TIME: f64 = Decl::float64(
        "wait_time",
        Output,
        "Time the built-in trajectory has waited at corners and switch ends for the joints to be in position (trajectory mode, use_measured, wait_in_position)",
    )
    .unit(&units::S);
    WAITING: bool = Decl::boolean(
        "waiting",
        Output,
        "The built-in trajectory is held at a corner or switch end until the measured joints are in position",
    );
    // ---- Parameters: true joints, handshake, mass properties.
    @ 250
    USE_TRUE: bool = Decl::boolean(
        "use_true",
        Parameter,
        "Compute dev_phys_* from theta*_true, delta_true by forward kinematics (else they are 0)",
    )
    .start(false);
    WAIT_IN_POSITION: bool = Decl::boolean(
        "wait_in_position",
        Parameter,
        "Trajectory mode with use_measured: leave a corner or the end of a delta switch only once |theta*_meas - theta*| <= dtheta* and |delta_meas - delta| <= ddelta",
    )
    .start(true);
    IN_POSITION_TIMEOUT: f64 = Decl::float64(
        "in_position_timeout",
        Parameter,
        "Longest wait for the joints to be in position at one corner or switch end; then the trajectory goes on with a warning",
    )
    .start(1.0)
    .range(0.0, 1e6)
    .unit(&units::S);
    /// Mass and inertia (about the centre of mass, mid-length) of the proximal links 1..3.
    PROXIMAL_MASS: [f64; 6] = [
        mass("m_proximal1", "Mass of proximal link 1", 1.2),
        inertia("i_proximal1", "Inertia of proximal link 1 about its middle (rod: m l^2 / 12)", 0.036),
        mass("m_proximal2", "Mass of proximal link 2", 1.2),
        inertia("i_proximal2", "Inertia of proximal link 2 about its middle", 0.036),
        mass("m_proximal3", "Mass of proximal link 3", 1.2),
        inertia("i_proximal3", "Inertia of proximal link 3 about its middle", 0.036),
    ];
    /// Mass and inertia of the distal links 1..3.
    DISTAL_MASS: [f64; 6] = [
        mass("m_distal1", "Mass of distal link 1", 0.8),
        inertia("i_distal1", "Inertia of distal link 1 about its middle (rod: m l^2 / 12)", 0.024),
        mass("m_distal2", "Mass of distal link 2", 0.8),
        inertia("i_distal2", "Inertia of distal link 2 about its middle", 0.024),
        mass("m_distal3", "Mass of distal link 3", 0.8),
        inertia("i_distal3", "Inertia of distal link 3 about its middle", 0.024),
    ];
    M_PLATFORM: f64 = mass("m_platform", "Platform mass", 2.0);
    I_PLATFORM: f64 = inertia(
        "i_platform",
        "Platform inertia about its centre of mass (triangle of side s: m s^2 / 12)",
        0.006_666_666_666_666_667,
    );
    PLATFORM_COM: [f64; 2] = [
        length_param(
            "x_platform_com",
            "Platform centre of mass in the platform frame, x (default: centroid of B'1 B'2 B'3)",
            0.0,
        ),
        length_param(
            "y_platform_com",
            "Platform centre of mass in the platform frame, y",
            -0.115_470_053_837_925_15,
        ),
    ];
    M_CARRIAGE: f64 = mass(
        "m_carriage",
        "Mass moved with delta: carriage, A1 bearing, motor and gear of chain 1",
        6.0,
    );
    // ---- Parameters: Model Exchange.
    @ 280
    IN_POSITION_POLL: f64 = Decl::float64(
        "in_position_poll",
        Parameter,
        "Model Exchange: while the trajectory waits at a corner or switch end (wait_in_position), the in-position condition is checked at time events this far apart",
    )
    .start(1e-3)
    .range(1e-6, 1.0)
    .unit(&units::S);
}

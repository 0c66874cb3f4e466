//! The 3(P)RRR machine as a [`System`]: the manipulator FMU in trajectory mode and four drive
//! FMUs, three rotary joints and the linear axis of δ.
//!
//! Wiring per joint `j` (θ1, θ2, θ3, δ): manipulator setpoint → drive `position_ref`, its rate →
//! `velocity_ff` (without feed-forward a P position loop lags by v/k_p), drive `position_meas` →
//! manipulator `theta*_meas` / `delta_meas` (with `use_measured`), so that the manipulator's
//! `dev_*` is the pose error the encoders see, drive `position` (the true, load-side joint) →
//! `theta*_true` / `delta_true` (with `use_true`), so that `dev_phys_*` is the physical pose
//! error, and the manipulator's inverse dynamics `tau*` / `f_delta` → drive `load_torque`, so the
//! drives carry the robot (the 3RRR's δ carriage is clamped: its force is not wired). Each drive starts where its setpoint starts (as a real machine is
//! homed), read from a probe instance of the manipulator. The manipulator comes first in the
//! component order.

use std::path::Path;

use crate::harness::master::FmuCache;
use crate::harness::system::{Component, Connection, Port, System, SystemExperiment};
use crate::harness::{Logging, Value};
use crate::planning::method::Method;

use super::fmus::FmuSet;
use super::SystemError;

/// The manipulator's component name.
pub const MANIPULATOR: &str = "manipulator";

/// One actuated joint: its drive component and the manipulator variables wired to it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Joint {
    pub drive: &'static str,
    pub setpoint: &'static str,
    pub rate: &'static str,
    pub measured: &'static str,
    /// The manipulator input of the true joint position.
    pub truth: &'static str,
    /// The manipulator output of the effort this joint carries.
    pub load: &'static str,
    pub linear: bool,
}

/// θ1, θ2, θ3 (rotary, rad) and δ (linear, m).
pub const JOINTS: [Joint; 4] = [
    Joint {
        drive: "drive1",
        setpoint: "theta1",
        rate: "theta1_dot",
        measured: "theta1_meas",
        truth: "theta1_true",
        load: "tau1",
        linear: false,
    },
    Joint {
        drive: "drive2",
        setpoint: "theta2",
        rate: "theta2_dot",
        measured: "theta2_meas",
        truth: "theta2_true",
        load: "tau2",
        linear: false,
    },
    Joint {
        drive: "drive3",
        setpoint: "theta3",
        rate: "theta3_dot",
        measured: "theta3_meas",
        truth: "theta3_true",
        load: "tau3",
        linear: false,
    },
    Joint {
        drive: "drive_delta",
        setpoint: "delta",
        rate: "delta_dot",
        measured: "delta_meas",
        truth: "delta_true",
        load: "f_delta",
        linear: true,
    },
];

/// Drive parameters of the prismatic axis: the drive's own derivation (docs/drives.md, a 10 mm
/// lead ball screw behind a 100 W motor); the rotary joints use the drive's defaults (a 50:1
/// harmonic drive, 2¹⁷ counts per motor turn) as modulo axes (`position_modulo` = 2π), since the
/// manipulator reports each θ in (−π, π].
pub const LINEAR_AXIS: [(&str, f64); 8] = crate::models::drive::LINEAR_AXIS;

/// The drives' internal integration step in this system [s]: two steps per 1 ms communication
/// step instead of the drive's default ten. It resolves the 500 rad/s velocity loop
/// (ω_v·Δt = 0.25) and the friction slope (0.2 rotary, 0.026 linear) within the drive's own
/// stability limits (0.5), and the co-simulated pose error does not depend on it: over one cycle
/// of trajectory I the mean |dev_xy| at 0.5 ms is within 0.1 % of the 0.1 ms run (a test checks
/// 2 %). It makes the drives, the largest cost of the system run, five times cheaper.
pub const DRIVE_INTERNAL_STEP: f64 = 5e-4;

/// The drives' error sources the demo can show (`prrr demo --scenario`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, clap::ValueEnum)]
pub enum Scenario {
    /// The drives' defaults.
    Default,
    /// A backlash of [`BACKLASH_COUNTS`] joint errors (Δθ, Δδ) between motor and joint: the
    /// encoders (motor side) see the joints in position while the joints are not.
    Backlash,
    /// A joint-side encoder of 3600 counts per joint revolution and 10 µm on δ
    /// (`encoder_counts` = 0): one count is the error model's Δθ, Δδ (the default drive of earlier versions).
    CoarseEncoder,
    /// Near-ideal drives: no backlash, 2²⁴ counts per motor revolution and the default
    /// loop ten times faster ([`IDEAL_SERVO`]: every time constant / 10, every gain × 10, so
    /// the same margins): the physical error tends to zero with the communication step.
    Ideal,
}

/// The `ideal` scenario's servo: the drive's default loop (docs/drives.md) ten times faster.
pub const IDEAL_SERVO: [(&str, f64); 7] = [
    ("position_gain", 1250.0),
    ("velocity_bandwidth", 5000.0),
    ("integral_time", 8e-4),
    ("sample_time", 2.5e-5),
    ("current_time_constant", 1e-5),
    ("velocity_filter_time", 2.5e-5),
    ("speed_limit", 100.0),
];

/// Backlash of the `backlash` scenario, in joint errors of the paper (Δθ = 0.1°, Δδ = 10 µm).
pub const BACKLASH_COUNTS: f64 = 3.0;

/// The paper's joint errors Δθ [rad] and Δδ [m] (the manipulator's `dtheta*`, `ddelta`).
pub const DTHETA: f64 = std::f64::consts::PI / 1800.0;
pub const DDELTA: f64 = 1e-5;

impl Scenario {
    pub const ALL: [Scenario; 4] = [
        Scenario::Default,
        Scenario::Backlash,
        Scenario::CoarseEncoder,
        Scenario::Ideal,
    ];

    /// Its name on the command line and in file names.
    pub fn name(self) -> &'static str {
        match self {
            Scenario::Default => "default",
            Scenario::Backlash => "backlash",
            Scenario::CoarseEncoder => "coarse-encoder",
            Scenario::Ideal => "ideal",
        }
    }

    /// The drive parameters this scenario sets on a rotary (`linear` false) or the linear axis.
    pub fn drive_parameters(self, linear: bool) -> Vec<(String, Value)> {
        let real = |name: &str, x: f64| (name.to_string(), Value::Real(x));
        let int = |name: &str, n: i64| (name.to_string(), Value::Integer(n));
        let counts = if linear {
            "counts_per_metre"
        } else {
            "counts_per_rev"
        };
        match self {
            Scenario::Default => Vec::new(),
            Scenario::Backlash => vec![real(
                "backlash",
                BACKLASH_COUNTS * if linear { DDELTA } else { DTHETA },
            )],
            Scenario::CoarseEncoder => vec![
                int("encoder_counts", 0),
                int(counts, if linear { 100_000 } else { 3600 }),
            ],
            Scenario::Ideal => {
                let mut p = vec![int("encoder_counts", 1 << 24), real("backlash", 0.0)];
                p.extend(IDEAL_SERVO.iter().map(|&(name, x)| real(name, x)));
                p
            }
        }
    }

    /// The drives' internal step of this scenario [s] (`ideal`: 10 µs, as the default's 0.1 ms
    /// against its ten times slower loop).
    pub fn drive_step(self) -> f64 {
        match self {
            Scenario::Ideal => 1e-5,
            _ => DRIVE_INTERNAL_STEP,
        }
    }
}

impl std::fmt::Display for Scenario {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// What to build.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobotOptions {
    pub method: Method,
    /// The drives' error sources.
    pub scenario: Scenario,
    /// Communication step [s].
    pub step: f64,
    /// Let the manipulator compute the nonlinear worst case (16 forward kinematics per step).
    pub compute_nonlinear: bool,
    /// The drives' internal step [s] (default [`DRIVE_INTERNAL_STEP`]).
    pub drive_step: f64,
    /// Time between recorded points [s], rounded to whole communication steps (at least one).
    pub output_interval: f64,
    /// Threads of the master ([`MasterOptions::threads`](crate::harness::master::MasterOptions)).
    pub threads: usize,
    /// The master passes the manipulator's output derivatives on to the drives' setpoints (FMI 2
    /// input derivatives: the setpoints are interpolated inside the step); `false` holds them
    /// ([`MasterOptions::no_input_derivatives`](crate::harness::master::MasterOptions)).
    pub input_derivatives: bool,
}

impl RobotOptions {
    /// The demo's settings: 1 ms step, nonlinear worst case on, drives at
    /// [`DRIVE_INTERNAL_STEP`], every step recorded, one thread, the default scenario, input
    /// derivatives on.
    pub fn new(method: Method) -> Self {
        Self {
            method,
            scenario: Scenario::Default,
            step: 1e-3,
            compute_nonlinear: true,
            drive_step: DRIVE_INTERNAL_STEP,
            output_interval: 0.0,
            threads: 1,
            input_derivatives: true,
        }
    }

    /// [`RobotOptions::new`] with the drives of `scenario` (and its internal step).
    pub fn with_scenario(method: Method, scenario: Scenario) -> Self {
        Self {
            scenario,
            drive_step: scenario.drive_step(),
            ..Self::new(method)
        }
    }

    /// The master's `record_every` for [`RobotOptions::output_interval`].
    pub fn record_every(&self) -> u64 {
        let n = (self.output_interval / self.step).round();
        if n >= 1.0 {
            n as u64
        } else {
            1
        }
    }
}

/// The manipulator's state at the start time, read from a probe instance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Start {
    /// θ1, θ2, θ3 [rad] and δ [m] at t = 0.
    pub joints: [f64; 4],
    /// One cycle of the built-in trajectory with this method's pattern [s].
    pub cycle_time: f64,
}

fn criterion_value(method: Method) -> i64 {
    match method {
        Method::NonRedundant => 0,
        Method::Dexterity => 1,
        Method::Gain => 2,
    }
}

/// The manipulator's parameters for `options` (trajectory mode, the built-in trajectory I).
pub fn manipulator_parameters(options: &RobotOptions) -> Vec<(String, Value)> {
    vec![
        (
            "criterion".into(),
            Value::Integer(criterion_value(options.method)),
        ),
        ("use_measured".into(), Value::Boolean(true)),
        ("use_true".into(), Value::Boolean(true)),
        (
            "compute_nonlinear".into(),
            Value::Boolean(options.compute_nonlinear),
        ),
    ]
}

/// Instantiates and initializes the manipulator alone to read its initial setpoints and cycle
/// time (the pattern is optimised at initialization, so only the FMU knows them).
pub fn probe(
    cache: &mut FmuCache,
    manipulator: &Path,
    method: Method,
) -> Result<Start, SystemError> {
    let fmu = cache.open(manipulator)?;
    let mut m = fmu.instantiate("probe", Logging::Off)?;
    m.set("criterion", &Value::Integer(criterion_value(method)))?;
    m.setup_experiment(0.0, None, None)?;
    m.enter_initialization_mode()?;
    m.exit_initialization_mode()?;
    let mut joints = [0.0; 4];
    for (value, joint) in joints.iter_mut().zip(&JOINTS) {
        *value = m.get_real_by_name(joint.setpoint)?;
    }
    let cycle_time = m.get_real_by_name("cycle_time")?;
    m.terminate()?;
    Ok(Start { joints, cycle_time })
}

/// The system for `options`: one cycle of the trajectory from the probed start.
pub fn robot_system(
    fmus: &FmuSet,
    cache: &mut FmuCache,
    options: &RobotOptions,
) -> Result<System, SystemError> {
    let start = probe(cache, &fmus.manipulator, options.method)?;
    Ok(system_from(fmus, options, &start))
}

/// The system for `options`, starting the drives at `start`.
pub fn system_from(fmus: &FmuSet, options: &RobotOptions, start: &Start) -> System {
    // The measured-joint inputs start where the drives do, so that the manipulator's forward
    // kinematics has a meaningful configuration before the first transfer.
    let mut parameters = manipulator_parameters(options);
    parameters.extend(
        JOINTS
            .iter()
            .zip(&start.joints)
            .flat_map(|(joint, &initial)| {
                [joint.measured, joint.truth].map(|name| (name.to_string(), Value::Real(initial)))
            }),
    );
    let mut components = vec![Component {
        name: MANIPULATOR.into(),
        fmu: fmus.manipulator.clone(),
        parameters,
    }];
    let mut connections = Vec::new();
    for (joint, &initial) in JOINTS.iter().zip(&start.joints) {
        let mut parameters = Vec::new();
        if !joint.linear {
            // The manipulator reports θ in (−π, π]; θ1 of trajectory I crosses ±π.
            parameters.push((
                "position_modulo".to_string(),
                Value::Real(std::f64::consts::TAU),
            ));
        }
        if joint.linear {
            parameters.push(("axis_kind".to_string(), Value::Integer(1)));
            parameters.extend(
                LINEAR_AXIS
                    .iter()
                    .map(|&(name, value)| (name.to_string(), Value::Real(value))),
            );
        }
        parameters.extend(options.scenario.drive_parameters(joint.linear));
        parameters.push(("internal_step".into(), Value::Real(options.drive_step)));
        parameters.push(("initial_position".into(), Value::Real(initial)));
        components.push(Component {
            name: joint.drive.into(),
            fmu: fmus.drive.clone(),
            parameters,
        });
        let wire = |from: (&str, &str), to: (&str, &str)| Connection {
            from: Port::new(from.0, from.1),
            to: Port::new(to.0, to.1),
        };
        connections.push(wire(
            (MANIPULATOR, joint.setpoint),
            (joint.drive, "position_ref"),
        ));
        connections.push(wire(
            (MANIPULATOR, joint.rate),
            (joint.drive, "velocity_ff"),
        ));
        connections.push(wire(
            (joint.drive, "position_meas"),
            (MANIPULATOR, joint.measured),
        ));
        connections.push(wire((joint.drive, "position"), (MANIPULATOR, joint.truth)));
        // The non-redundant 3RRR has no prismatic actuator: its A1 is fixed (the carriage is
        // clamped), so the δ force goes into the frame, not into the δ drive, which holds 0.
        if !(joint.linear && options.method == Method::NonRedundant) {
            connections.push(wire(
                (MANIPULATOR, joint.load),
                (joint.drive, "load_torque"),
            ));
        }
    }
    System {
        name: format!("prrr-{}", options.method.name()),
        components,
        connections,
        experiment: SystemExperiment {
            start: 0.0,
            stop: start.cycle_time,
            step: options.step,
        },
    }
}

/// The manipulator outputs recorded by the demo, in CSV column order.
#[rustfmt::skip]
pub const MANIPULATOR_RECORDED: [&str; 29] = [
    "x", "y", "phi", "theta1", "theta2", "theta3", "delta", "segment", "switching",
    "err_x", "err_y", "err_xy", "err_phi", "nl_err_xy", "nl_err_phi",
    "dev_x", "dev_y", "dev_xy", "dev_phi",
    "dev_phys_x", "dev_phys_y", "dev_phys_xy", "dev_phys_phi",
    "tau1", "tau2", "tau3", "f_delta", "wait_time", "waiting",
];

/// The drive outputs recorded per joint.
pub const DRIVE_RECORDED: [&str; 5] = [
    "following_error",
    "position_meas",
    "position",
    "saturated",
    "in_position",
];

/// Everything the demo records: the manipulator's desired pose, setpoints, bounds and actual
/// deviation, and each drive's following error, measured and true position and saturation flag.
pub fn recorded() -> Vec<Port> {
    let mut ports: Vec<Port> = MANIPULATOR_RECORDED
        .iter()
        .map(|v| Port::new(MANIPULATOR, v))
        .collect();
    for joint in &JOINTS {
        ports.extend(DRIVE_RECORDED.iter().map(|v| Port::new(joint.drive, v)));
    }
    ports
}

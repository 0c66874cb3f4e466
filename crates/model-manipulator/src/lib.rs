//! The 3(P)RRR as an FMU model, over [`prrr_kinematics`] and [`prrr_planning`].
//!
//! **Trajectory mode** (`operating_mode = 0`, the default; runs with nothing connected): at the
//! end of initialisation the built-in closed trajectory (`corner1..n`, `trajectory_phi`; default
//! trajectory I at φ = 0) gets its switching pattern for `criterion` (none / dexterity / gain).
//! The platform then moves corner to corner with trapezoidal velocity (`speed`, `acceleration`),
//! stops, and δ switches with its own limits (`delta_speed`, `delta_acceleration`) while the pose
//! is held; the cycle repeats. Without the in-position handshake every output is a function of
//! time only, so results do not depend on the communication step; `doStep` never re-optimises.
//!
//! **Follow mode** (`operating_mode = 1`): the desired pose comes from `x_ref, y_ref, phi_ref`;
//! δ from `delta_cmd` (`delta_source = 0`), from `delta_hold` (1), or switched by the FMU (2): on
//! each increment of `switch_request` it optimises δ for the segment from the current pose to
//! `(target_x, target_y)` and moves δ there, `switching` true until done (hold the pose meanwhile).
//!
//! **Outputs** in both modes: the actuator setpoints θ1..3, δ (and their rates, for drive
//! feed-forward), ψ1..3, the desired pose, the eq 14/21 bounds, κ, η, γ, det A, flags. With
//! `use_measured`, forward kinematics of `theta*_meas, delta_meas` gives the actual pose and its
//! deviation (the encoders' view); with `use_true`, forward kinematics of `theta*_true,
//! delta_true` gives the physical pose error `dev_phys_*` (0 without it). `tau1..3`, `f_delta`
//! are the rigid-body inverse dynamics of the commanded motion ([`prrr_kinematics::dynamics`]).
//! In trajectory mode with `use_measured` the in-position handshake ([`handshake`]) holds the
//! platform at each corner until the measured joints are within the joint errors; the schedule
//! then runs late by `wait_time`. An unreachable desired pose sets `reachable` false, logs a warning once per episode
//! and holds the last valid setpoints — the simulation goes on.
//!
//! **Directional derivatives** are analytic (eq 9 and the FK Jacobian) for θ, δ, ψ, the pose, the
//! actual pose and the deviations; the indices and bounds (second derivatives of the kinematics),
//! the physical error and the loads have none and such a request fails with a message.

pub mod config;
pub mod handshake;
pub mod model;
pub mod motion;
pub mod timeline;
pub mod variables;

use prrr_fmi_export::model::{DefaultExperiment, ModelContext, ModelEntry, ModelInfo, Resource};
use prrr_fmi_export::{Model, ModelError};

pub use model::Manipulator;

const README: &str = "prrr manipulator FMU\n\
\n\
The redundant 3(P)RRR planar parallel manipulator (Kotlarski et al.): kinematics, switching\n\
patterns and the eq 14 pose-error bound. Variables: documentation/index.html and\n\
modelDescription.xml. The model needs no file from this folder.\n";

/// The registry entry.
pub const ENTRY: ModelEntry = ModelEntry {
    info: ModelInfo {
        name: "manipulator",
        model_identifier: "prrr_manipulator",
        model_name: "prrr manipulator: redundant 3(P)RRR with switching patterns",
        description: "Kinematically redundant planar 3(P)RRR parallel manipulator: inverse and forward kinematics, Jacobians, kappa/eta/gamma, eq 14 pose-error bounds and optimised switching patterns of the prismatic actuator",
        variables: variables::VARIABLES,
        default_experiment: DefaultExperiment {
            start_time: 0.0,
            stop_time: DEFAULT_CYCLE_TIME,
            step_size: 1e-3,
        },
        resources: &[Resource {
            file: "README.txt",
            contents: README,
        }],
        documentation: "The redundant 3(P)RRR: a 3RRR planar parallel robot whose base joint A1 slides on a prismatic actuator delta that is locked between moves. Before each change of direction delta switches to the value of the switching pattern, optimised per side by the gain gamma (or the dexterity eta) of the homogenised Jacobian; this reduces the worst-case pose error caused by actuator resolution.\n\nTrajectory mode (operating_mode = 0, default) runs the built-in trajectory (default: trajectory I at phi = 0, gain criterion) with nothing connected; outputs are functions of time only and the default experiment covers one cycle. Follow mode (operating_mode = 1) takes the desired pose from x_ref, y_ref, phi_ref and delta from delta_cmd, delta_hold or an FMU-side switch on switch_request.\n\nConnect theta1..3 (rad, reported in (-pi, pi]: rotary drives take them modulo one turn) and delta (m) to drive models (their rates theta1_dot.. delta_dot are velocity feed-forwards), and with use_measured = true the drives' measured positions back to theta1_meas.. delta_meas: x_act, y_act, phi_act and dev_* then show the pose error the encoders see next to the linear bound err_* (and, with compute_nonlinear, the nonlinear worst case nl_err_*). With use_true = true the drives' true positions into theta1_true.. delta_true give the physical pose error dev_phys_*. tau1..3 and f_delta (rigid-body inverse dynamics of the commanded motion; masses are parameters) go to the drives' load inputs. In trajectory mode with use_measured the platform leaves a corner only once the measured joints are within dtheta*/ddelta (wait_in_position; wait_time reports the time waited; in Model Exchange the check is an event, repeated every in_position_poll while waiting).\n\nAll values are SI (m, rad, s); display units mm and deg are declared.",
        model_exchange: Some(model::MODEL_EXCHANGE),
    },
    create,
};

/// One cycle of the default trajectory (I at φ = 0, gain pattern, default limits) [s]; a test
/// checks it against `cycle_time`.
pub const DEFAULT_CYCLE_TIME: f64 = 19.85;

fn create(_ctx: &ModelContext) -> Result<Box<dyn Model>, ModelError> {
    Ok(Box::new(Manipulator::default()))
}

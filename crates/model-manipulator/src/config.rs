//! The manipulator's parameters, read from the value store and validated into typed values; every
//! refusal names the FMU variable.

use prrr_fmi_export::variables::Var;
use prrr_fmi_export::{ModelError, Values};
use prrr_kinematics::dynamics::{Link, MassProperties};
use prrr_kinematics::{Branch, Geometry, GeometryParams, JointErrors, Point, WorkingMode};
use prrr_planning::criterion::Criterion;

use super::timeline::MotionLimits;
use super::variables::{vr, MAX_CORNERS};

/// Trajectory mode (built-in path and pattern) or follow mode (pose from the inputs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OperatingMode {
    Trajectory,
    Follow,
}

/// Where δ comes from in follow mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DeltaSource {
    Input,
    Hold,
    Switched,
}

/// Every parameter of the manipulator, validated.
#[derive(Debug, Clone, PartialEq)]
pub struct Config {
    pub operating_mode: OperatingMode,
    /// None: the non-redundant 3RRR (δ = 0, no prismatic error).
    pub criterion: Option<Criterion>,
    pub delta_source: DeltaSource,
    pub delta_hold: f64,
    pub use_measured: bool,
    /// Forward kinematics of the true joints gives the physical pose error (`dev_phys_*`).
    pub use_true: bool,
    /// Trajectory mode with `use_measured`: the in-position handshake is on.
    pub wait_in_position: bool,
    /// Longest wait at one corner or switch end [s].
    pub in_position_timeout: f64,
    /// Model Exchange: the interval of the in-position checks while the trajectory waits.
    pub in_position_poll: f64,
    pub compute_nonlinear: bool,
    /// Link, platform and carriage masses for the robot loads `tau*`, `f_delta`.
    pub mass: MassProperties,
    pub mode: WorkingMode,
    pub errors: JointErrors,
    pub geometry: Geometry,
    pub corners: Vec<Point>,
    pub trajectory_phi: f64,
    pub limits: MotionLimits,
    pub samples_per_side: usize,
}

fn refuse(message: String) -> ModelError {
    ModelError::error(message)
}

impl Config {
    /// Trajectory mode's in-position handshake is on: measured joints, and waiting for them.
    pub fn waits_in_position(&self) -> bool {
        self.use_measured && self.wait_in_position
    }

    /// Reads and validates the parameters.
    pub fn read(v: &Values) -> Result<Self, ModelError> {
        let operating_mode = match v.get(vr::OPERATING_MODE) {
            0 => OperatingMode::Trajectory,
            _ => OperatingMode::Follow,
        };
        let criterion = match v.get(vr::CRITERION) {
            0 => None,
            1 => Some(Criterion::Dexterity),
            _ => Some(Criterion::Gain),
        };
        let delta_source = match v.get(vr::DELTA_SOURCE) {
            0 => DeltaSource::Input,
            1 => DeltaSource::Hold,
            _ => DeltaSource::Switched,
        };
        let mut branches = [Branch::Positive; 3];
        for (k, b) in branches.iter_mut().enumerate() {
            *b = Branch::from_sign(i64::from(v.get(vr::MODE[k]))).ok_or_else(|| {
                refuse(format!(
                    "mode{} must be +1 or -1, got {}",
                    k + 1,
                    v.get(vr::MODE[k])
                ))
            })?;
        }
        let prismatic_error = if criterion.is_none() {
            0.0
        } else {
            v.get(vr::DDELTA)
        };
        let errors = JointErrors::new([
            v.get(vr::DTHETA[0]),
            v.get(vr::DTHETA[1]),
            v.get(vr::DTHETA[2]),
            prismatic_error,
        ])
        .map_err(|e| refuse(format!("joint errors: {e}")))?;
        let point =
            |refs: &[Var<f64>; 6], i: usize| Point::new(v.get(refs[2 * i]), v.get(refs[2 * i + 1]));
        let params = GeometryParams {
            base: std::array::from_fn(|i| point(&vr::BASE, i)),
            platform: std::array::from_fn(|i| point(&vr::PLATFORM, i)),
            proximal: std::array::from_fn(|i| v.get(vr::LINKS[2 * i])),
            distal: std::array::from_fn(|i| v.get(vr::LINKS[2 * i + 1])),
            alpha: v.get(vr::ALPHA),
            delta_min: v.get(vr::DELTA_MIN),
            delta_max: v.get(vr::DELTA_MAX),
        };
        let geometry = Geometry::new(params).map_err(|e| refuse(format!("geometry: {e}")))?;
        let delta_hold = v.get(vr::DELTA_HOLD);
        if operating_mode == OperatingMode::Follow
            && delta_source == DeltaSource::Hold
            && !(params.delta_min..=params.delta_max).contains(&delta_hold)
        {
            return Err(refuse(format!(
                "delta_hold = {delta_hold} m is outside [delta_min, delta_max] = [{}, {}] m",
                params.delta_min, params.delta_max
            )));
        }
        let n = (v.get(vr::N_CORNERS).max(3) as usize).min(MAX_CORNERS);
        let corners = (0..n)
            .map(|k| Point::new(v.get(vr::CORNERS[2 * k]), v.get(vr::CORNERS[2 * k + 1])))
            .collect();
        let link = |refs: &[Var<f64>; 6], i: usize| Link {
            mass: v.get(refs[2 * i]),
            inertia: v.get(refs[2 * i + 1]),
            com: 0.5,
        };
        let mass = MassProperties {
            proximal: std::array::from_fn(|i| link(&vr::PROXIMAL_MASS, i)),
            distal: std::array::from_fn(|i| link(&vr::DISTAL_MASS, i)),
            platform_mass: v.get(vr::M_PLATFORM),
            platform_inertia: v.get(vr::I_PLATFORM),
            platform_com: Point::new(v.get(vr::PLATFORM_COM[0]), v.get(vr::PLATFORM_COM[1])),
            carriage_mass: v.get(vr::M_CARRIAGE),
        };
        Ok(Config {
            operating_mode,
            criterion,
            delta_source,
            delta_hold,
            use_measured: v.get(vr::USE_MEASURED),
            use_true: v.get(vr::USE_TRUE),
            wait_in_position: v.get(vr::WAIT_IN_POSITION),
            in_position_timeout: v.get(vr::IN_POSITION_TIMEOUT),
            in_position_poll: v.get(vr::IN_POSITION_POLL),
            mass,
            compute_nonlinear: v.get(vr::COMPUTE_NONLINEAR),
            mode: WorkingMode(branches),
            errors,
            geometry,
            corners,
            trajectory_phi: v.get(vr::TRAJECTORY_PHI),
            limits: MotionLimits {
                speed: v.get(vr::SPEED),
                acceleration: v.get(vr::ACCELERATION),
                delta_speed: v.get(vr::DELTA_SPEED),
                delta_acceleration: v.get(vr::DELTA_ACCELERATION),
            },
            samples_per_side: v.get(vr::SAMPLES_PER_SIDE).max(2) as usize,
        })
    }
}

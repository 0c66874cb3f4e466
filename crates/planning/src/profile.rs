//! A switching pattern evaluated along its trajectory: the pose-error bounds (eq 14, 21), the
//! indices and the nonlinear worst case at every sample — the data of Fig. 4 and of Tables II/III.

use prrr_kinematics::{
    nonlinear_worst_case, Geometry, JointErrors, Pose, PoseError, PoseEvaluator, WorkingMode,
};

use super::trajectory::{Sampling, Trajectory, TrajectoryError};

/// One sample of a trajectory under a pattern.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProfilePoint {
    pub segment: usize,
    /// Path length from the start of the trajectory [m].
    pub path: f64,
    pub pose: Pose,
    pub delta: f64,
    pub reachable: bool,
    pub singular: bool,
    pub det_a: f64,
    pub kappa: f64,
    pub eta: f64,
    pub gamma: f64,
    /// The linear bound Δx̄, Δȳ, Δφ̄, Δxy̅ (eq 14, 21).
    pub bound: PoseError,
    /// The worst of the 16 joint-error corners through the nonlinear FK, when asked for.
    pub nonlinear: Option<PoseError>,
}

/// The largest errors along a trajectory and whether it met a singularity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProfileSummary {
    /// max Δxy̅ [m].
    pub dxy_max: f64,
    /// max Δφ̅ [rad].
    pub dphi_max: f64,
    /// max nonlinear Δxy and Δφ (NaN-free; +∞ where FK failed), when computed.
    pub nonlinear_dxy_max: Option<f64>,
    pub nonlinear_dphi_max: Option<f64>,
    /// A sample is unreachable or singular, or det A changes sign within a segment.
    pub singular: bool,
    /// Every sample reachable.
    pub reachable: bool,
}

/// The samples of a trajectory with δ held per segment at `deltas`.
#[derive(Debug, Clone, PartialEq)]
pub struct Profile {
    pub points: Vec<ProfilePoint>,
    pub summary: ProfileSummary,
}

/// Evaluates `trajectory` on `geometry` with δ = `deltas[k]` on segment k and joint errors
/// `errors`; `nonlinear` adds the 16-corner FK worst case at every sample (slower).
pub fn profile(
    geometry: &Geometry,
    trajectory: &Trajectory,
    sampling: Sampling,
    deltas: &[f64],
    mode: WorkingMode,
    errors: &JointErrors,
    nonlinear: bool,
) -> Result<Profile, TrajectoryError> {
    let segments = trajectory.segments().len();
    if segments != deltas.len() {
        return Err(TrajectoryError::PatternLength {
            segments,
            deltas: deltas.len(),
        });
    }
    profile_with(
        geometry,
        trajectory,
        sampling,
        mode,
        errors,
        nonlinear,
        |k, _| deltas[k],
    )
}

/// Like [`profile`], with δ chosen per sample by `delta_of(segment, pose)` (e.g. continuous
/// redundancy resolution).
pub fn profile_with(
    geometry: &Geometry,
    trajectory: &Trajectory,
    sampling: Sampling,
    mode: WorkingMode,
    errors: &JointErrors,
    nonlinear: bool,
    delta_of: impl Fn(usize, &Pose) -> f64,
) -> Result<Profile, TrajectoryError> {
    let samples = trajectory.samples(sampling)?;
    let mut points = Vec::with_capacity(samples.iter().map(Vec::len).sum());
    let mut path_start = 0.0;
    let mut crossing = false;
    for (segment, poses) in samples.iter().enumerate() {
        let mut sign = 0.0;
        let start = poses[0].position();
        for pose in poses {
            let delta = delta_of(segment, pose);
            let path = path_start + (pose.position() - start).norm();
            let evaluation =
                PoseEvaluator::new(geometry, pose, mode).and_then(|e| e.at(delta, errors));
            let point = match evaluation {
                Ok(ev) => {
                    let s = ev.jacobian.det_a.signum();
                    crossing |= sign != 0.0 && s != sign;
                    sign = s;
                    let nonlinear = nonlinear.then(|| {
                        nonlinear_worst_case(geometry, &ev.ik, errors)
                            .unwrap_or(PoseError::INFINITE)
                    });
                    ProfilePoint {
                        segment,
                        path,
                        pose: *pose,
                        delta,
                        reachable: true,
                        singular: ev.singular(),
                        det_a: ev.jacobian.det_a,
                        kappa: ev.indices.kappa,
                        eta: ev.indices.eta,
                        gamma: ev.indices.gain,
                        bound: ev.bound,
                        nonlinear,
                    }
                }
                Err(_) => ProfilePoint {
                    segment,
                    path,
                    pose: *pose,
                    delta,
                    reachable: false,
                    singular: true,
                    det_a: 0.0,
                    kappa: f64::INFINITY,
                    eta: 0.0,
                    gamma: f64::INFINITY,
                    bound: PoseError::INFINITE,
                    nonlinear: nonlinear.then_some(PoseError::INFINITE),
                },
            };
            points.push(point);
        }
        path_start += (poses[poses.len() - 1].position() - start).norm();
    }
    let max = |f: &dyn Fn(&ProfilePoint) -> f64| points.iter().map(f).fold(0.0, f64::max);
    let summary = ProfileSummary {
        dxy_max: max(&|p| p.bound.xy),
        dphi_max: max(&|p| p.bound.phi),
        nonlinear_dxy_max: nonlinear.then(|| max(&|p| p.nonlinear.map_or(0.0, |n| n.xy))),
        nonlinear_dphi_max: nonlinear.then(|| max(&|p| p.nonlinear.map_or(0.0, |n| n.phi))),
        singular: crossing || points.iter().any(|p| p.singular),
        reachable: points.iter().all(|p| p.reachable),
    };
    Ok(Profile { points, summary })
}

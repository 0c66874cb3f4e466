//! Forward kinematics: the pose from θ_1..θ_3 and δ by Newton's method on the loop closure.
//!
//! With the elbows M_i = A_i(δ) + l_i1 (cos θ_i, sin θ_i) fixed, the pose solves the three equations
//! f_i(x) = |B_i(x) − M_i|² − l_i2² = 0, whose Jacobian is 2A (eq 11). Newton from a guess converges
//! to the assembly mode of the guess; a converged pose in another mode (det A of another sign) is
//! reported, not returned.

use nalgebra::{Matrix3, Matrix3x4, Vector3, Vector4};

use super::error::ForwardError;
use super::geometry::{Geometry, Point};
use super::inverse::PlatformJoints;
use super::jacobian::adjugate;
use super::pose::Pose;

/// Newton iterations before giving up.
pub const MAX_ITERATIONS: usize = 50;

/// Convergence tolerance on the Newton step [m, rad] (and, times l_12², on the residual).
const TOLERANCE: f64 = 1e-13;

/// Whether Newton, after a full step of size `previous`, now proposes a step of size `size`
/// so much smaller that it converges quadratically, `size ≈ C·previous²`, and the error left
/// after taking this step, `≈ C·size²`, is below a hundredth of [`TOLERANCE`]. This saves the
/// last residual evaluation when the guess is good (the typical last step is 10⁻⁸ here, its
/// successor 10⁻¹⁶). Only a clear contraction (by 10³ at least) counts, so a slowly converging
/// Newton near a singularity falls back on the plain test.
#[inline]
fn quadratic_convergence_done(previous: Option<f64>, size: f64) -> bool {
    match previous {
        Some(previous) if previous > 0.0 && size <= 1e-3 * previous => {
            let c = size / (previous * previous);
            c * size * size <= 1e-2 * TOLERANCE
        }
        _ => false,
    }
}

/// A converged forward-kinematics solution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForwardSolution {
    pub pose: Pose,
    pub iterations: usize,
    /// det A at the solution (unscaled), its sign the assembly mode.
    pub det_a: f64,
}

/// Loop-closure residuals and their Jacobian (2A) at `pose`.
#[inline]
pub(crate) fn residual(
    geometry: &Geometry,
    elbows: &[Point; 3],
    pose: &Pose,
) -> (Vector3<f64>, Matrix3<f64>) {
    let joints = PlatformJoints::new(geometry, pose);
    let mut f = Vector3::zeros();
    let mut jac = Matrix3::zeros();
    for i in 0..3 {
        let e = joints.position[i] - elbows[i];
        let l2 = geometry.distal(i);
        f[i] = e.norm_squared() - l2 * l2;
        jac[(i, 0)] = 2.0 * e.x;
        jac[(i, 1)] = 2.0 * e.y;
        jac[(i, 2)] = 2.0 * joints.arm[i].perp(&e);
    }
    (f, jac)
}

/// The pose reached with active joints `theta` and prismatic position `delta`, starting Newton from
/// `guess` (typically the desired pose or the last solution).
pub fn forward_kinematics(
    geometry: &Geometry,
    theta: [f64; 3],
    delta: f64,
    guess: &Pose,
) -> Result<ForwardSolution, ForwardError> {
    check_finite(theta, delta, guess)?;
    solve(
        geometry,
        &elbows(geometry, theta, delta),
        &Guess::plain(*guess),
        None,
    )
}

/// Forward kinematics of joints near a solved configuration: pose `from` at joints
/// `from_joints` (θ1..3, δ) with Jacobian `j` (eq 10). Newton starts from the first-order
/// prediction `from + J·Δq` ([`Guess::predicted`]), which leaves it one or two iterations.
/// Angle differences are taken the short way round (θ wraps at ±π); a joint change too large
/// for the prediction to be good (over [`NEAR`] rad or m), or a prediction Newton does not
/// converge from, starts from `from` itself.
///
/// The result depends on its arguments only, not on any earlier solution: an FMU can compute
/// it whenever the output is read and always get the same bits.
pub fn forward_kinematics_near(
    geometry: &Geometry,
    theta: [f64; 3],
    delta: f64,
    from: &Pose,
    from_joints: [f64; 4],
    j: &Matrix3x4<f64>,
) -> Result<ForwardSolution, ForwardError> {
    let short_way = |d: f64| d - (d / std::f64::consts::TAU).round() * std::f64::consts::TAU;
    let dq = [
        short_way(theta[0] - from_joints[0]),
        short_way(theta[1] - from_joints[1]),
        short_way(theta[2] - from_joints[2]),
        delta - from_joints[3],
    ];
    let near = dq.iter().all(|d| d.abs() <= NEAR) && j.iter().all(|x| x.is_finite());
    if !near {
        return forward_kinematics(geometry, theta, delta, from);
    }
    let guess = Guess::predicted(from, j, dq);
    check_finite(theta, delta, &guess.pose)?;
    // Where J is large the prediction can overshoot; Newton from `from` is the fallback.
    solve(geometry, &elbows(geometry, theta, delta), &guess, None)
        .or_else(|_| forward_kinematics(geometry, theta, delta, from))
}

/// The largest joint change [rad, m] from which [`forward_kinematics_near`] predicts.
pub const NEAR: f64 = 1e-2;

/// Every input of a forward kinematics must be finite.
fn check_finite(theta: [f64; 3], delta: f64, guess: &Pose) -> Result<(), ForwardError> {
    const NAMES: [&str; 3] = ["theta1", "theta2", "theta3"];
    for (name, value) in NAMES.into_iter().zip(theta) {
        if !value.is_finite() {
            return Err(ForwardError::NonFinite { name, value });
        }
    }
    for (name, value) in [
        ("delta", delta),
        ("guess.x", guess.x),
        ("guess.y", guess.y),
        ("guess.phi", guess.phi),
    ] {
        if !value.is_finite() {
            return Err(ForwardError::NonFinite { name, value });
        }
    }
    Ok(())
}

/// The elbows M_i = A_i(δ) + l_i1 (cos θ_i, sin θ_i).
fn elbows(geometry: &Geometry, theta: [f64; 3], delta: f64) -> [Point; 3] {
    std::array::from_fn(|i| {
        let (s, c) = theta[i].sin_cos();
        geometry.base_joint(i, delta) + Point::new(c, s) * geometry.proximal(i)
    })
}

/// Where Newton starts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Guess {
    pub pose: Pose,
    /// When `pose` is a first-order prediction `x₀ + J·Δq` from a solved configuration `x₀`,
    /// the size of `J·Δq`. The prediction is Newton's first step from `x₀` up to second-order
    /// terms, so it counts as the last full step in [`quadratic_convergence_done`].
    pub predicted_step: Option<f64>,
}

impl Guess {
    pub fn plain(pose: Pose) -> Self {
        Self {
            pose,
            predicted_step: None,
        }
    }

    /// `from + J·Δq`: the pose of `from`'s configuration moved by the joint change `dq`.
    pub fn predicted(from: &Pose, j: &Matrix3x4<f64>, dq: [f64; 4]) -> Self {
        let step = j * Vector4::from(dq);
        Self {
            pose: Pose::new(from.x + step[0], from.y + step[1], from.phi + step[2]),
            predicted_step: Some(step.amax()),
        }
    }
}

/// Newton's first step from a predicted `guess` ([`Guess::predicted`]): where it leads, as the
/// guess to go on from, and a bound on the error left there (max-norm), or `None` where the step is not at least ten times
/// smaller than the prediction (then only [`solve`] can tell). The bound is the quadratic
/// estimate of [`quadratic_convergence_done`], `C·size²` with `C = size / predicted²`, times a
/// safety factor of 10³, plus [`TOLERANCE`] for the solver's own stopping error. `None` too
/// where det A does not have the sign `mode` (the step may head for another assembly mode).
pub(crate) fn first_step(
    geometry: &Geometry,
    elbows: &[Point; 3],
    guess: &Guess,
    mode: f64,
) -> Option<(Guess, f64)> {
    let predicted = guess.predicted_step.filter(|p| *p > 0.0)?;
    let (f, jac) = residual(geometry, elbows, &guess.pose);
    let det = jac.determinant();
    if det.signum() != mode.signum() {
        return None;
    }
    let step = adjugate(&jac) * f * det.recip();
    let size = step.amax();
    // A clear contraction: Newton is in its quadratic regime.
    if !(size.is_finite() && size <= 0.1 * predicted) {
        return None;
    }
    let c = size / (predicted * predicted);
    let error = 1e3 * c * size * size + TOLERANCE;
    let pose = &guess.pose;
    let next = Guess {
        pose: Pose::new(pose.x - step[0], pose.y - step[1], pose.phi - step[2]),
        // The step just taken is Newton's last full step for the solve that goes on.
        predicted_step: Some(size),
    };
    Some((next, error))
}

/// Newton on the loop closure for given elbows `M_i`, from `guess`. The solution must lie in the
/// assembly mode whose det A has the sign `mode` (by default that of the guess).
pub(crate) fn solve(
    geometry: &Geometry,
    elbows: &[Point; 3],
    guess: &Guess,
    mode: Option<f64>,
) -> Result<ForwardSolution, ForwardError> {
    let scale = geometry.distal(0).powi(2);
    let mut pose = guess.pose;
    let (mut f, mut jac) = residual(geometry, elbows, &pose);
    let guess_det = mode.unwrap_or_else(|| jac.determinant());
    // The size of the last full Newton step, if the last step was one.
    let mut last_full_step: Option<f64> = guess.predicted_step;
    for iteration in 1..=MAX_ITERATIONS {
        // Cramer's rule: one division instead of the nine of an explicit inverse.
        let det = jac.determinant();
        if det == 0.0 {
            return Err(ForwardError::Singular { iteration });
        }
        let step = adjugate(&jac) * f * det.recip();
        if !step.iter().all(|v| v.is_finite()) {
            return Err(ForwardError::Singular { iteration });
        }
        let size = step.amax();
        let at_tolerance = size <= TOLERANCE && f.amax() <= TOLERANCE * scale;
        if at_tolerance || quadratic_convergence_done(last_full_step, size) {
            // Converged: the remaining Newton step is at (or, converging quadratically, leaves
            // an error below) the tolerance; take it without evaluating the residual once more.
            if det.signum() != guess_det.signum() {
                return Err(ForwardError::AssemblyModeChanged);
            }
            return Ok(ForwardSolution {
                pose: Pose::new(pose.x - step[0], pose.y - step[1], pose.phi - step[2]),
                iterations: iteration,
                det_a: det / 8.0,
            });
        }
        // Backtracking: halve the Newton step until the residual decreases (keeps Newton in the
        // basin of the guess's assembly mode instead of jumping across the workspace).
        let mut t = 1.0;
        let previous = f.norm_squared();
        loop {
            let trial = Pose::new(
                pose.x - t * step[0],
                pose.y - t * step[1],
                pose.phi - t * step[2],
            );
            let (tf, tjac) = residual(geometry, elbows, &trial);
            if tf.norm_squared() < previous || t < 1e-3 {
                last_full_step = (t == 1.0).then_some(size);
                (pose, f, jac) = (trial, tf, tjac);
                break;
            }
            t *= 0.5;
        }
    }
    Err(ForwardError::NotConverged {
        iterations: MAX_ITERATIONS,
        residual: f.amax(),
    })
}

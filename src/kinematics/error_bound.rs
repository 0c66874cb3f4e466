//! The pose error caused by actuator errors: the paper's linear bound (eq 14, 21) and the
//! nonlinear worst case through the real forward kinematics.

use nalgebra::Matrix3x4;

use super::error::ForwardError;
use super::forward::{forward_kinematics, residual, solve, Guess};
use super::geometry::{Geometry, Point};
use super::inverse::InverseSolution;
use super::jacobian::jacobian;
use super::pose::JointErrors;

/// Magnitudes of a pose error: |Δx|, |Δy| [m], |Δφ| [rad] and Δxy = √(Δx² + Δy²) (eq 21).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoseError {
    pub x: f64,
    pub y: f64,
    pub phi: f64,
    pub xy: f64,
}

impl PoseError {
    /// The error of a configuration that cannot be evaluated (unreachable or singular).
    pub const INFINITE: PoseError = PoseError {
        x: f64::INFINITY,
        y: f64::INFINITY,
        phi: f64::INFINITY,
        xy: f64::INFINITY,
    };

    /// Component-wise maximum (Δxy is the maximum of the Δxy, not recomputed).
    pub fn max(self, other: PoseError) -> PoseError {
        PoseError {
            x: self.x.max(other.x),
            y: self.y.max(other.y),
            phi: self.phi.max(other.phi),
            xy: self.xy.max(other.xy),
        }
    }

    /// The zero error, neutral for [`PoseError::max`].
    pub const ZERO: PoseError = PoseError {
        x: 0.0,
        y: 0.0,
        phi: 0.0,
        xy: 0.0,
    };
}

/// Eq 14: Δx̄ = |J|·|Δθ|, and eq 21. Infinite J gives an infinite bound.
#[inline]
pub fn linear_bound(j: &Matrix3x4<f64>, errors: &JointErrors) -> PoseError {
    let e = errors.values();
    let row = |r: usize| (0..4).map(|c| j[(r, c)].abs() * e[c]).sum::<f64>();
    let (x, y, phi) = (row(0), row(1), row(2));
    if !(x.is_finite() && y.is_finite() && phi.is_finite()) {
        return PoseError::INFINITE;
    }
    PoseError {
        x,
        y,
        phi,
        xy: (x * x + y * y).sqrt(),
    }
}

/// FK at `nominal + offset` from the pose at `nominal`: directly, and where Newton does not
/// converge in one leap, by continuation — walking the joints there in 8, then 64 steps, each
/// solution the next guess. A corner that continuation cannot reach has no pose in the guess's
/// assembly mode.
fn forward_with_continuation(
    geometry: &Geometry,
    nominal: &[f64; 4],
    offset: &[f64; 4],
    start: &crate::kinematics::Pose,
) -> Result<crate::kinematics::Pose, ForwardError> {
    let at = |t: f64| -> ([f64; 3], f64) {
        (
            std::array::from_fn(|i| nominal[i] + t * offset[i]),
            nominal[3] + t * offset[3],
        )
    };
    let (theta, delta) = at(1.0);
    let mut last = match forward_kinematics(geometry, theta, delta, start) {
        Ok(fk) => return Ok(fk.pose),
        Err(e) => e,
    };
    for steps in [8, 64] {
        let mut pose = *start;
        let walked = (1..=steps).try_for_each(|k| {
            let (theta, delta) = at(k as f64 / steps as f64);
            pose = forward_kinematics(geometry, theta, delta, &pose)?.pose;
            Ok::<(), ForwardError>(())
        });
        match walked {
            Ok(()) => return Ok(pose),
            Err(e) => last = e,
        }
    }
    Err(last)
}

/// The largest pose deviation over the 16 corners of the joint-error box, through the nonlinear
/// forward kinematics (Newton in the nominal pose's assembly mode). Eq 14 is its first-order
/// approximation: this is what the robot really does at those corners. Each component is
/// maximised separately, Δxy per corner.
///
/// Each corner starts Newton from the first-order prediction `x + J·Δ` ([`Guess::predicted`]),
/// with its elbows rotated from the nominal link directions (no trigonometry per
/// corner); a corner that does not converge so is solved from the nominal pose by continuation.
pub fn nonlinear_worst_case(
    geometry: &Geometry,
    ik: &InverseSolution,
    errors: &JointErrors,
) -> Result<PoseError, ForwardError> {
    let nominal = ik.actuators();
    let e = errors.values();
    let j = jacobian(geometry, ik).j;
    let predict = j.iter().all(|v| v.is_finite());
    let turn: [(f64, f64); 3] = std::array::from_fn(|i| e[i].sin_cos());
    let nominal_elbows: [Point; 3] = std::array::from_fn(|i| {
        geometry.base_joint(i, nominal[3]) + ik.chains[i].direction * geometry.proximal(i)
    });
    let mode = residual(geometry, &nominal_elbows, &ik.pose)
        .1
        .determinant();
    let mut worst = PoseError::ZERO;
    for corner in 0..16u32 {
        let sign = |k: u32| if corner >> k & 1 == 0 { 1.0 } else { -1.0 };
        let offset: [f64; 4] = std::array::from_fn(|i| sign(i as u32) * e[i]);
        let elbows: [Point; 3] = std::array::from_fn(|i| {
            let d = ik.chains[i].direction;
            let (s, c) = (sign(i as u32) * turn[i].0, turn[i].1);
            let rotated = Point::new(d.x * c - d.y * s, d.y * c + d.x * s);
            geometry.base_joint(i, nominal[3] + offset[3]) + rotated * geometry.proximal(i)
        });
        let guess = Guess::predicted(&ik.pose, &j, offset);
        let direct = if predict {
            solve(geometry, &elbows, &guess, Some(mode)).ok()
        } else {
            None
        };
        let reached = match direct {
            Some(fk) => fk.pose,
            None => forward_with_continuation(geometry, &nominal, &offset, &ik.pose)?,
        };
        let (dx, dy) = ((reached.x - ik.pose.x).abs(), (reached.y - ik.pose.y).abs());
        worst = worst.max(PoseError {
            x: dx,
            y: dy,
            phi: (reached.phi - ik.pose.phi).abs(),
            // Millimetre-sized: no overflow for hypot to guard against, at a fraction of its cost.
            xy: (dx * dx + dy * dy).sqrt(),
        });
    }
    Ok(worst)
}

//! The pose error caused by actuator errors: the paper's linear bound (eq 14, 21) and the
//! nonlinear worst case through the real forward kinematics.

use nalgebra::Matrix3x4;

use super::error::ForwardError;
use super::forward::{first_step, forward_kinematics, residual, solve, Guess};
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
    start: &crate::Pose,
) -> Result<crate::Pose, ForwardError> {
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

/// Where Newton stands at one corner of the joint-error box: its prediction or, where the
/// first step contracts, where that step led, with the deviation there and its error bound.
#[derive(Clone, Copy)]
struct Corner {
    guess: Guess,
    estimate: Option<(PoseError, f64)>,
}

/// The 16 corners around one configuration.
struct ErrorBox<'a> {
    ik: &'a InverseSolution,
    errors: [f64; 4],
    /// sin and cos of the rotary errors: each corner's links are the nominal ones turned by them.
    turn: [(f64, f64); 3],
    /// J is finite: the corners start from its prediction.
    predict: bool,
    /// det A at the nominal configuration: the assembly mode every corner must stay in.
    mode: f64,
    corners: [Corner; 16],
}

impl<'a> ErrorBox<'a> {
    fn new(geometry: &Geometry, ik: &'a InverseSolution, errors: &JointErrors) -> Self {
        let nominal = ik.actuators();
        let e = errors.values();
        let j = jacobian(geometry, ik).j;
        let nominal_elbows: [Point; 3] = std::array::from_fn(|i| {
            geometry.base_joint(i, nominal[3]) + ik.chains[i].direction * geometry.proximal(i)
        });
        let mode = residual(geometry, &nominal_elbows, &ik.pose)
            .1
            .determinant();
        let mut error_box = Self {
            ik,
            errors: e,
            turn: [e[0].sin_cos(), e[1].sin_cos(), e[2].sin_cos()],
            predict: j.iter().all(|v| v.is_finite()),
            mode,
            corners: [Corner {
                guess: Guess::plain(ik.pose),
                estimate: None,
            }; 16],
        };
        for k in 0..16 {
            let predicted = Guess::predicted(&ik.pose, &j, error_box.offset(k));
            let first = if error_box.predict {
                first_step(geometry, &error_box.elbows(geometry, k), &predicted, mode)
            } else {
                None
            };
            error_box.corners[k] = match first {
                Some((next, error)) => Corner {
                    guess: next,
                    estimate: Some((deviation(&next.pose, &ik.pose), error)),
                },
                None => Corner {
                    guess: predicted,
                    estimate: None,
                },
            };
        }
        error_box
    }

    /// The joint offset of corner `k`: bit i of `k` set means −Δq_i.
    #[inline]
    fn offset(&self, k: usize) -> [f64; 4] {
        std::array::from_fn(|i| {
            if k >> i & 1 == 0 {
                self.errors[i]
            } else {
                -self.errors[i]
            }
        })
    }

    /// The elbows of corner `k`: the nominal links turned by ±Δθ_i, on A_1 moved by ±Δδ.
    #[inline]
    fn elbows(&self, geometry: &Geometry, k: usize) -> [Point; 3] {
        let delta = self.ik.delta + self.offset(k)[3];
        std::array::from_fn(|i| {
            let d = self.ik.chains[i].direction;
            let sign = if k >> i & 1 == 0 { 1.0 } else { -1.0 };
            let (s, c) = (sign * self.turn[i].0, self.turn[i].1);
            let rotated = Point::new(d.x * c - d.y * s, d.y * c + d.x * s);
            geometry.base_joint(i, delta) + rotated * geometry.proximal(i)
        })
    }

    /// The deviation at corner `k`, solved to the end: Newton on from where it stands, else by
    /// continuation from the nominal pose.
    fn solve(&self, geometry: &Geometry, k: usize) -> Result<PoseError, ForwardError> {
        let direct = if self.predict {
            let elbows = self.elbows(geometry, k);
            solve(geometry, &elbows, &self.corners[k].guess, Some(self.mode)).ok()
        } else {
            None
        };
        let reached = match direct {
            Some(fk) => fk.pose,
            None => forward_with_continuation(
                geometry,
                &self.ik.actuators(),
                &self.offset(k),
                &self.ik.pose,
            )?,
        };
        Ok(deviation(&reached, &self.ik.pose))
    }
}

/// |reached − nominal| per component, Δxy of the two.
fn deviation(reached: &crate::Pose, nominal: &crate::Pose) -> PoseError {
    let (dx, dy) = ((reached.x - nominal.x).abs(), (reached.y - nominal.y).abs());
    PoseError {
        x: dx,
        y: dy,
        phi: (reached.phi - nominal.phi).abs(),
        // Millimetre-sized: no overflow for hypot to guard against, at a fraction of its cost.
        xy: (dx * dx + dy * dy).sqrt(),
    }
}

/// The largest pose deviation over the 16 corners of the joint-error box, through the nonlinear
/// forward kinematics (Newton in the nominal pose's assembly mode). Eq 14 is its first-order
/// approximation: this is what the robot really does at those corners. Each component is
/// maximised separately, Δxy per corner.
///
/// Each corner starts Newton from the first-order prediction `x + J·Δ` ([`Guess::predicted`]).
/// One Newton step at every corner locates each deviation to about 10⁻⁹ or better
/// ([`first_step`]); only the corners that may hold a component's maximum (along trajectory I,
/// 28 % of them) go on to convergence, so the result is that of solving all 16. The elbows are rotated from the nominal
/// link directions (no trigonometry per corner); a corner that does not converge so is solved
/// from the nominal pose by continuation.
pub fn nonlinear_worst_case(
    geometry: &Geometry,
    ik: &InverseSolution,
    errors: &JointErrors,
) -> Result<PoseError, ForwardError> {
    let error_box = ErrorBox::new(geometry, ik, errors);
    let corners = &error_box.corners;
    // A corner may hold a component's maximum unless its estimate, raised by its error bound,
    // stays below what another corner certainly reaches. Only those corners are solved to the
    // end (their values are then exactly those of a full solve at every corner).
    let components = [
        |d: &PoseError| d.x,
        |d: &PoseError| d.y,
        |d: &PoseError| d.phi,
        |d: &PoseError| d.xy,
    ];
    // Δxy's error is at most √2 times the max-norm error of the pose.
    let slack = [1.0, 1.0, 1.0, std::f64::consts::SQRT_2];
    let certain: [f64; 4] = std::array::from_fn(|k| {
        corners
            .iter()
            .filter_map(|c| c.estimate)
            .map(|(d, error)| components[k](&d) - slack[k] * error)
            .fold(0.0, f64::max)
    });
    let mut worst = PoseError::ZERO;
    for (k, corner) in corners.iter().enumerate() {
        let wanted = match corner.estimate {
            None => true,
            Some((d, error)) => (0..4).any(|k| components[k](&d) + slack[k] * error >= certain[k]),
        };
        if wanted {
            worst = worst.max(error_box.solve(geometry, k)?);
        }
    }
    Ok(worst)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{evaluate, Pose, WorkingMode};
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Every corner solved to the end.
    fn all_corners(
        geometry: &Geometry,
        ik: &InverseSolution,
        errors: &JointErrors,
    ) -> Result<PoseError, ForwardError> {
        let error_box = ErrorBox::new(geometry, ik, errors);
        let mut worst = PoseError::ZERO;
        for k in 0..16 {
            worst = worst.max(error_box.solve(geometry, k)?);
        }
        Ok(worst)
    }

    /// What the pruning relies on: where Newton's first step gives a corner an estimate, the
    /// estimate lies within its error bound of the corner's solved deviation (√2 times it for
    /// Δxy), over random configurations and error boxes from 0.3 to 3 times the paper's, near
    /// singularities too. Almost always: the bound is a heuristic, see the assertion.
    #[test]
    fn first_step_estimates_lie_within_their_bounds() {
        let g = Geometry::table_i();
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let (mut estimates, mut beyond, mut largest) = (0, 0, 0.0f64);
        for _ in 0..4000 {
            let pose = Pose::new(
                rng.random_range(-0.2..1.4),
                rng.random_range(-0.3..1.4),
                rng.random_range(-1.6..1.6),
            );
            let delta = rng.random_range(-0.5..=0.5);
            let mode = WorkingMode::all()[rng.random_range(0..8)];
            let scale = [0.3, 1.0, 3.0][rng.random_range(0..3)];
            let errors =
                JointErrors::new(JointErrors::paper().values().map(|x| x * scale)).unwrap();
            let Ok(ev) = evaluate(&g, &pose, delta, mode, &errors) else {
                continue;
            };
            let error_box = ErrorBox::new(&g, &ev.ik, &errors);
            for k in 0..16 {
                let Some((d, error)) = error_box.corners[k].estimate else {
                    continue;
                };
                let Ok(solved) = error_box.solve(&g, k) else {
                    continue;
                };
                estimates += 1;
                let off = [
                    (d.x - solved.x).abs(),
                    (d.y - solved.y).abs(),
                    (d.phi - solved.phi).abs(),
                    (d.xy - solved.xy).abs() / std::f64::consts::SQRT_2,
                ];
                for o in off {
                    largest = largest.max(o / error);
                    beyond += usize::from(o > error);
                }
            }
        }
        assert!(estimates > 20_000, "{estimates} estimates");
        // The bound is heuristic (a quadratic estimate times 10³): here it fails for 1 of the
        // 98436 components, by 6 %.
        assert!(
            beyond * 4000 <= estimates && largest < 2.0,
            "{beyond} of {} components beyond their bound, by up to {largest:.2}×",
            4 * estimates
        );
    }

    /// Pruning the corners changes nothing: every component is that of solving all 16 corners,
    /// over random configurations and error boxes from a tenth to three times the paper's.
    #[test]
    fn pruned_corners_give_the_worst_case_of_all_corners() {
        let g = Geometry::table_i();
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let mut compared = 0;
        for _ in 0..20_000 {
            let pose = Pose::new(
                rng.random_range(-0.2..1.4),
                rng.random_range(-0.3..1.4),
                rng.random_range(-1.6..1.6),
            );
            let delta = rng.random_range(-0.5..=0.5);
            let mode = WorkingMode::all()[rng.random_range(0..8)];
            let scale = [1.0, 0.1, 3.0][rng.random_range(0..3)];
            let errors =
                JointErrors::new(JointErrors::paper().values().map(|x| x * scale)).unwrap();
            let Ok(ev) = evaluate(&g, &pose, delta, mode, &errors) else {
                continue;
            };
            let (Ok(pruned), Ok(full)) = (
                nonlinear_worst_case(&g, &ev.ik, &errors),
                all_corners(&g, &ev.ik, &errors),
            ) else {
                continue;
            };
            compared += 1;
            assert_eq!(pruned, full, "at {pose:?}, delta {delta}, {errors:?}");
        }
        assert!(compared > 3000, "{compared} configurations compared");
    }
}

//! One full evaluation of a configuration: IK, J, J′, κ, η, γ and the linear error bound — the
//! innermost loop of the optimiser, the FMUs and the analyses. Allocation-free.

use nalgebra::Matrix3x4;

use super::error::KinematicsError;
use super::error_bound::{linear_bound, PoseError};
use super::geometry::Geometry;
use super::homogenised::{homogenised_jacobian, homogenising_matrix};
use super::indices::Indices;
use super::inverse::{check_delta, solve_chain, ChainSolution, InverseSolution, PlatformJoints};
use super::jacobian::{jacobian, Jacobian};
use super::pose::{JointErrors, Pose, WorkingMode};

/// Everything the paper computes at one pose and δ.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Evaluation {
    pub ik: InverseSolution,
    pub jacobian: Jacobian,
    /// J′ = R·J (eq 18).
    pub homogenised: Matrix3x4<f64>,
    pub indices: Indices,
    /// Δx̄ of eq 14 and Δxy̅ of eq 21.
    pub bound: PoseError,
}

impl Evaluation {
    /// True at a type-I or type-II singularity.
    pub fn singular(&self) -> bool {
        self.jacobian.singular()
    }
}

/// Evaluates pose `pose` at prismatic position `delta` in working mode `mode`.
pub fn evaluate(
    geometry: &Geometry,
    pose: &Pose,
    delta: f64,
    mode: WorkingMode,
    errors: &JointErrors,
) -> Result<Evaluation, KinematicsError> {
    PoseEvaluator::new(geometry, pose, mode)?.at(delta, errors)
}

/// A pose prepared for evaluation at many δ: only chain 1 depends on δ (eq 6), so chains 2 and 3
/// are solved once. This is what a δ scan of the optimiser uses.
#[derive(Debug, Clone, Copy)]
pub struct PoseEvaluator<'g> {
    geometry: &'g Geometry,
    pose: Pose,
    sign_1: f64,
    joints: PlatformJoints,
    /// Chains 2 and 3, or the error that makes every δ fail.
    fixed_chains: Result<[ChainSolution; 2], KinematicsError>,
    homogenising: nalgebra::Matrix3<f64>,
}

impl<'g> PoseEvaluator<'g> {
    /// Prepares `pose` (refused if not finite). An unreachable chain 2 or 3 is reported by every
    /// later evaluation.
    pub fn new(
        geometry: &'g Geometry,
        pose: &Pose,
        mode: WorkingMode,
    ) -> Result<Self, KinematicsError> {
        pose.check_finite()?;
        let joints = PlatformJoints::new(geometry, pose);
        let signs = mode.signs();
        let solve = |i: usize| {
            solve_chain(
                geometry,
                i,
                geometry.base_joint(i, 0.0),
                joints.position[i],
                signs[i],
            )
        };
        let fixed_chains = solve(1).and_then(|c2| Ok([c2, solve(2)?]));
        Ok(Self {
            geometry,
            pose: *pose,
            sign_1: signs[0],
            joints,
            fixed_chains,
            homogenising: homogenising_matrix(geometry, &joints),
        })
    }

    /// Inverse kinematics at `delta`.
    #[inline]
    pub fn inverse(&self, delta: f64) -> Result<InverseSolution, KinematicsError> {
        check_delta(self.geometry, delta)?;
        let chain_1 = solve_chain(
            self.geometry,
            0,
            self.geometry.base_joint(0, delta),
            self.joints.position[0],
            self.sign_1,
        )?;
        let [c2, c3] = self.fixed_chains?;
        Ok(InverseSolution {
            pose: self.pose,
            delta,
            joints: self.joints,
            chains: [chain_1, c2, c3],
        })
    }

    /// IK, Jacobians and J′ at `delta`, without indices or bounds (for callers that need only
    /// some of them).
    #[inline]
    pub fn jacobians(
        &self,
        delta: f64,
    ) -> Result<(InverseSolution, Jacobian, Matrix3x4<f64>), KinematicsError> {
        let ik = self.inverse(delta)?;
        let jac = jacobian(self.geometry, &ik);
        let homogenised = homogenised_jacobian(&self.homogenising, &jac.j);
        Ok((ik, jac, homogenised))
    }

    /// The full evaluation at `delta`.
    #[inline]
    pub fn at(&self, delta: f64, errors: &JointErrors) -> Result<Evaluation, KinematicsError> {
        let (ik, jacobian, homogenised) = self.jacobians(delta)?;
        Ok(Evaluation {
            ik,
            jacobian,
            homogenised,
            indices: Indices::of(&homogenised),
            bound: linear_bound(&jacobian.j, errors),
        })
    }
}

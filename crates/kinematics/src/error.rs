//! Typed errors of the kinematics: every failure names what went wrong, nothing returns NaN.

use thiserror::Error;

/// Why a kinematic evaluation has no answer.
#[derive(Debug, Clone, Copy, PartialEq, Error)]
pub enum KinematicsError {
    #[error("{name} is not finite ({value})")]
    NonFinite { name: &'static str, value: f64 },
    #[error("joint error {name} must be non-negative, got {value}")]
    NegativeJointError { name: &'static str, value: f64 },
    #[error("delta = {delta} m is outside the actuator range [{min}, {max}] m")]
    DeltaOutOfRange { delta: f64, min: f64, max: f64 },
    /// Chain `chain` (1-based) cannot close: |cos ψ| > 1 in eq 7, or its platform joint sits on its
    /// base joint so θ is undefined.
    #[error("pose unreachable for chain {chain} (cos psi = {cos_psi})")]
    Unreachable { chain: usize, cos_psi: f64 },
}

/// Why forward kinematics found no pose.
#[derive(Debug, Clone, Copy, PartialEq, Error)]
pub enum ForwardError {
    #[error("{name} is not finite ({value})")]
    NonFinite { name: &'static str, value: f64 },
    #[error(
        "forward kinematics did not converge in {iterations} iterations (residual {residual:e})"
    )]
    NotConverged { iterations: usize, residual: f64 },
    #[error("forward kinematics met a type-II singularity (det A = 0) at iteration {iteration}")]
    Singular { iteration: usize },
    #[error(
        "forward kinematics converged to another assembly mode than the guess (det A changed sign)"
    )]
    AssemblyModeChanged,
}

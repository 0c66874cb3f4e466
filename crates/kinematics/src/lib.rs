//! Kinematics of the 3(P)RRR (paper §II–III-A): pure math on nalgebra, no FMI, no `unsafe`.
//!
//! | paper | module |
//! |---|---|
//! | Table I, ξ, eq 6 | [`geometry`] |
//! | eq 1–2, working modes (sign of eq 7), Δθ | [`pose`] |
//! | eq 3–8 inverse kinematics | [`inverse`] |
//! | forward kinematics (loop closure, Newton) | [`forward`] |
//! | eq 9–12 A, B, J | [`jacobian`] |
//! | eq 16–18 R, J′ | [`homogenised`] |
//! | eq 15, 19, 20 κ, η, γ | [`indices`] |
//! | eq 13, 14, 21 error bounds, nonlinear worst case | [`error_bound`] |
//! | rigid-body inverse dynamics (not in the paper): the drives' loads | [`dynamics`] |
//! | all of it at once | [`evaluation`] |

pub mod dynamics;
pub mod error;
pub mod error_bound;
pub mod evaluation;
pub mod forward;
pub mod geometry;
pub mod homogenised;
pub mod indices;
pub mod inverse;
pub mod jacobian;
pub mod pose;

pub use dynamics::{inverse_dynamics, DynamicsError, MassProperties, Motion};
pub use error::{ForwardError, KinematicsError};
pub use error_bound::{linear_bound, nonlinear_worst_case, PoseError};
pub use evaluation::{evaluate, Evaluation, PoseEvaluator};
pub use forward::{forward_kinematics, forward_kinematics_near, ForwardSolution};
pub use geometry::{Geometry, GeometryError, GeometryParams, Point};
pub use homogenised::{homogenised_jacobian, homogenising_matrix};
pub use indices::{condition_number, gain, Indices};
pub use inverse::{inverse_kinematics, ChainSolution, InverseSolution, PlatformJoints};
pub use jacobian::{jacobian, Jacobian, SINGULARITY_TOLERANCE};
pub use pose::{Branch, JointErrors, Pose, WorkingMode};

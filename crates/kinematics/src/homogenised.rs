//! The homogenised Jacobian J′ = R·J (paper eq 16–18).
//!
//! Eq 17 is garbled in the text; this is its derivation. Let β = φ + ∠(B'1→B'3) be the direction of
//! B1→B3 in (CF)_0, u = (cos β, sin β), n = (−sin β, cos β), r_k = B_k − E. A platform twist
//! (v_E, ω) moves B_k with v_E + ω·(−r_k,y, r_k,x). The three homogeneous velocities (all m/s) are
//!
//! - u·v_B1 = u·v_E − ω (u × r_1)  — B1 along B1→B3,
//! - n·v_B1 = n·v_E + ω (u · r_1)  — B1 across it,
//! - n·v_B3 = n·v_E + ω (u · r_3)  — B3 across it,
//!
//! so R = [[u_x, u_y, −u×r_1], [n_x, n_y, u·r_1], [n_x, n_y, u·r_3]]. For B'_1 = 0 (E = B1) this is
//! the matrix printed in `docs/conventions.md` with |B1B3| in the corner. The fourth (prismatic) column of J′
//! stays dimensionless.

use nalgebra::{Matrix3, Matrix3x4};

use super::geometry::Geometry;
use super::inverse::{rotate, PlatformJoints};

/// R of eq 17 (general form, any B'_1) at the platform orientation of `joints`.
#[inline]
pub fn homogenising_matrix(geometry: &Geometry, joints: &PlatformJoints) -> Matrix3<f64> {
    let (c, s) = (joints.rotation.x, joints.rotation.y);
    let u = rotate(geometry.b13_unit(), c, s);
    let (r1, r3) = (joints.arm[0], joints.arm[2]);
    Matrix3::new(
        u.x,
        u.y,
        -u.perp(&r1),
        -u.y,
        u.x,
        u.dot(&r1),
        -u.y,
        u.x,
        u.dot(&r3),
    )
}

/// J′ = R·J (eq 18); all entries +∞ where J is (type-II singularity).
#[inline]
pub fn homogenised_jacobian(r: &Matrix3<f64>, j: &Matrix3x4<f64>) -> Matrix3x4<f64> {
    if j.iter().any(|v| v.is_infinite()) {
        return Matrix3x4::repeat(f64::INFINITY);
    }
    r * j
}

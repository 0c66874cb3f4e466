//! The Jacobians A, B and J = A⁻¹B of the 3(P)RRR (paper eq 9–12).
//!
//! Differentiating the squared loop closure |B_i − M_i|² = l_i2² (M_i the elbow) in time gives
//! A·ẋ = B·θ̇ with, per chain, the row a_i = [e_x, e_y, r_i × e] (e = B_i − M_i, r_i = B_i − E;
//! eq 11) and b_ii = l_i1 (e × (cos θ_i, sin θ_i))·(−1) = l_i1 l_i2 sin ψ_i,
//! b_14 = e_1 · (cos α, sin α). These are the *negatives* of the printed eq 12: with the printed
//! signs J would map θ̇ to −ẋ (`docs/conventions.md`, "Sign of B"). |J|, eq 14, κ and γ do not depend
//! on it.

use nalgebra::{Matrix3, Matrix3x4};

use super::geometry::Geometry;
use super::inverse::InverseSolution;

/// Below this, det A (scaled) or |sin ψ_i| counts as a singularity: the first-order quantities are
/// then meaningless and are reported as infinite.
pub const SINGULARITY_TOLERANCE: f64 = 1e-9;

/// A, B and J = A⁻¹B at one configuration, with the singularity measures.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Jacobian {
    /// The direct Jacobian A (3×3), eq 11.
    pub a: Matrix3<f64>,
    /// The inverse Jacobian B (3×4), eq 12 with the sign that makes ẋ = J θ̇ true.
    pub b: Matrix3x4<f64>,
    /// J = A⁻¹B (eq 9); all entries +∞ at a type-II singularity.
    pub j: Matrix3x4<f64>,
    /// det A / (l_12 l_22 l_32 |B'1B'3|): dimensionless, comparable across geometries; its sign is
    /// the assembly mode, zero a type-II (parallel) singularity.
    pub det_a: f64,
    /// min_i |b_ii| / (l_i1 l_i2) = min_i |sin ψ_i|: zero at a type-I (serial) singularity.
    pub type_one: f64,
}

impl Jacobian {
    /// True at a type-I or type-II singularity (within [`SINGULARITY_TOLERANCE`]).
    pub fn singular(&self) -> bool {
        self.type_two_singular() || self.type_one < SINGULARITY_TOLERANCE
    }

    /// True where det A vanishes: J is unbounded.
    pub fn type_two_singular(&self) -> bool {
        self.det_a.is_nan() || self.det_a.abs() < SINGULARITY_TOLERANCE
    }
}

/// Eq 10–12 from an inverse-kinematics solution, J = A⁻¹B by the adjugate (closed form).
#[inline]
pub fn jacobian(geometry: &Geometry, ik: &InverseSolution) -> Jacobian {
    let rows: [[f64; 3]; 3] = std::array::from_fn(|i| {
        let e = ik.chains[i].distal;
        [e.x, e.y, ik.joints.arm[i].perp(&e)]
    });
    let a = Matrix3::from_fn(|r, c| rows[r][c]);
    let b_diag: [f64; 3] =
        std::array::from_fn(|i| geometry.proximal(i) * geometry.distal(i) * ik.chains[i].sin_psi);
    let b14 = ik.chains[0].distal.dot(&geometry.axis());
    let mut b = Matrix3x4::zeros();
    for i in 0..3 {
        b[(i, i)] = b_diag[i];
    }
    b[(0, 3)] = b14;

    let det = a.determinant();
    let det_a = det / geometry.det_a_scale();
    let type_one = (0..3)
        .map(|i| ik.chains[i].sin_psi.abs())
        .fold(f64::INFINITY, f64::min);
    let j = if det_a.abs() >= SINGULARITY_TOLERANCE {
        let inv = adjugate(&a) * det.recip();
        let mut j = Matrix3x4::zeros();
        for r in 0..3 {
            for c in 0..3 {
                j[(r, c)] = inv[(r, c)] * b_diag[c];
            }
            j[(r, 3)] = inv[(r, 0)] * b14;
        }
        j
    } else {
        Matrix3x4::repeat(f64::INFINITY)
    };
    Jacobian {
        a,
        b,
        j,
        det_a,
        type_one,
    }
}

/// The adjugate (transposed cofactor matrix) of a 3×3 matrix: adj(M)·M = det(M)·I.
#[inline]
pub fn adjugate(m: &Matrix3<f64>) -> Matrix3<f64> {
    let c = |r0: usize, r1: usize, c0: usize, c1: usize| {
        m[(r0, c0)] * m[(r1, c1)] - m[(r0, c1)] * m[(r1, c0)]
    };
    Matrix3::new(
        c(1, 2, 1, 2),
        -c(0, 2, 1, 2),
        c(0, 1, 1, 2),
        -c(1, 2, 0, 2),
        c(0, 2, 0, 2),
        -c(0, 1, 0, 2),
        c(1, 2, 0, 1),
        -c(0, 2, 0, 1),
        c(0, 1, 0, 1),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn adjugate_inverts() {
        let m = Matrix3::new(2.0, -1.0, 0.5, 0.3, 4.0, 1.0, -2.0, 0.7, 3.0);
        let p = adjugate(&m) * m / m.determinant();
        assert!((p - Matrix3::identity()).amax() < 1e-14);
    }
}

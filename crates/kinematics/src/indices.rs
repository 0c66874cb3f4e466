//! Performance indices of the homogenised Jacobian: condition number κ, dexterity η (eq 15, 19)
//! and the gain γ (eq 20), all on the 3×3 rotary block J′[:, 0..3].

use nalgebra::{Matrix3, Matrix3x4};

use super::jacobian::adjugate;

/// κ, η and γ of one configuration. Singular or unreachable: κ = ∞, η = 0, γ = ∞.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Indices {
    /// Two-norm condition number κ = ‖K‖₂‖K⁻¹‖₂ ≥ 1 (eq 15).
    pub kappa: f64,
    /// Dexterity η = 1/κ ∈ [0, 1] (eq 19).
    pub eta: f64,
    /// Gain γ = ‖(Σ_j |K_ij|)_i‖₂ (eq 20) [m/rad].
    pub gain: f64,
}

impl Indices {
    /// The indices of a pose that cannot be evaluated.
    pub const INFEASIBLE: Indices = Indices {
        kappa: f64::INFINITY,
        eta: 0.0,
        gain: f64::INFINITY,
    };

    /// κ, η, γ of the rotary block of J′.
    #[inline]
    pub fn of(homogenised: &Matrix3x4<f64>) -> Indices {
        if homogenised.iter().any(|v| !v.is_finite()) {
            return Self::INFEASIBLE;
        }
        let k: Matrix3<f64> = homogenised.fixed_view::<3, 3>(0, 0).into_owned();
        let kappa = condition_number(&k);
        Indices {
            kappa,
            eta: 1.0 / kappa,
            gain: gain(&k),
        }
    }
}

/// Eq 20: the Euclidean norm of the row sums of absolute values.
#[inline]
pub fn gain(k: &Matrix3<f64>) -> f64 {
    let row = |i: usize| k[(i, 0)].abs() + k[(i, 1)].abs() + k[(i, 2)].abs();
    (row(0).powi(2) + row(1).powi(2) + row(2).powi(2)).sqrt()
}

/// Two-norm condition number σ_max/σ_min without an SVD.
///
/// With M = KᵀK and λ_1 = λ_max(M) (closed form), the two smaller eigenvalues have the sum
/// s = tr M − λ_1 and the product P = det(K)²/λ_1, so λ_min = P / (s/2 + √(s²/4 − P)) — free of
/// cancellation while λ_2 is not negligible against λ_1. Where it is (M close to rank one), the
/// adjugate route is used: adj K = det K · K⁻¹, so λ_max(adj K adj Kᵀ) = (det K / σ_min)² and
/// κ = √(λ_1 λ_max(adj K adj Kᵀ)) / |det K|. Exactly singular K gives +∞; κ ≥ 1 always.
#[inline]
pub fn condition_number(k: &Matrix3<f64>) -> f64 {
    let det = k.determinant();
    if det == 0.0 {
        return f64::INFINITY;
    }
    let m = k.transpose() * k;
    let top = largest_eigenvalue_sym(&m);
    let rest = m.trace() - top;
    if rest > 1e-6 * top {
        let product = det * det / top;
        let discriminant = (0.25 * rest * rest - product).max(0.0);
        let bottom = product / (0.5 * rest + discriminant.sqrt());
        return (top / bottom).sqrt().max(1.0);
    }
    let adj = adjugate(k);
    let inverse_top = largest_eigenvalue_sym(&(adj * adj.transpose()));
    ((top * inverse_top).sqrt() / det.abs()).max(1.0)
}

/// Largest eigenvalue of a symmetric 3×3 matrix (trigonometric closed form of the characteristic
/// cubic, Smith 1961): one `acos` and one `cos`.
#[inline]
pub fn largest_eigenvalue_sym(m: &Matrix3<f64>) -> f64 {
    let (a, b, c) = (m[(0, 0)], m[(1, 1)], m[(2, 2)]);
    let (d, e, f) = (m[(0, 1)], m[(0, 2)], m[(1, 2)]);
    let q = (a + b + c) / 3.0;
    let (a, b, c) = (a - q, b - q, c - q);
    let p2 = a * a + b * b + c * c + 2.0 * (d * d + e * e + f * f);
    if p2 <= f64::MIN_POSITIVE * q.abs() {
        return q;
    }
    let p = (p2 / 6.0).sqrt();
    // det(M − qI) / p³, halved.
    let det = a * (b * c - f * f) - d * (d * c - f * e) + e * (d * f - b * e);
    let r = (det / (2.0 * p * p * p)).clamp(-1.0, 1.0);
    q + 2.0 * p * (r.acos() / 3.0).cos()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eigenvalue_matches_nalgebra() {
        let ms = [
            Matrix3::new(2.0, -1.0, 0.5, 0.3, 4.0, 1.0, -2.0, 0.7, 3.0),
            Matrix3::new(1e-3, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1e3),
            Matrix3::identity() * 2.0,
            Matrix3::new(1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0),
        ];
        for k in ms {
            let m = k.transpose() * k;
            let reference = m.symmetric_eigenvalues().max();
            assert!((largest_eigenvalue_sym(&m) - reference).abs() <= 1e-12 * reference);
            let sv = k.singular_values();
            let kappa = sv.max() / sv.min();
            let ours = condition_number(&k);
            if kappa.is_finite() && kappa < 1e12 {
                assert!((ours - kappa).abs() <= 1e-9 * kappa, "{ours} vs {kappa}");
            } else {
                assert!(ours > 1e12);
            }
        }
    }

    #[test]
    fn gain_of_identity_is_sqrt3() {
        assert!((gain(&Matrix3::identity()) - 3f64.sqrt()).abs() < 1e-15);
    }
}

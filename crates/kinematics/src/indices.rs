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

    /// κ against nalgebra's SVD and λ_max against its symmetric eigen-decomposition, for random
    /// matrices of every conditioning: both branches of `condition_number` (M close to rank one
    /// or not) and the cases of `largest_eigenvalue_sym` with repeated eigenvalues.
    #[test]
    fn condition_number_and_eigenvalue_match_nalgebra_on_random_matrices() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(15);
        let mut random = |scale: f64| Matrix3::from_fn(|_, _| scale * rng.random_range(-1.0..1.0));
        let mut branches = [0, 0];
        for n in 0..3000 {
            // K = U Σ Vᵀ with σ = (1, spread^(j/6), spread): up to 7 decades, σ_2 anywhere
            // between σ_1 and σ_3.
            let (u, v) = (random(1.0).qr().q(), random(1.0).qr().q());
            let spread = [1.0, 1e-1, 1e-3, 1e-5, 1e-7][n % 5];
            let sigma = Matrix3::from_diagonal(&nalgebra::Vector3::new(
                1.0,
                f64::powf(spread, (n % 7) as f64 / 6.0),
                spread,
            ));
            let k = u * sigma * v.transpose() * 10f64.powi(n as i32 % 9 - 4);
            let sv = k.singular_values();
            let kappa = sv.max() / sv.min();
            let ours = condition_number(&k);
            // Both routes divide by det K, whose rounding error is about ε σ_1³: relative to
            // det K = σ_1 σ_2 σ_3 that is ε σ_1² / (σ_2 σ_3) (2·10⁻⁵ at σ = (1, 10⁻⁶, 10⁻⁷)).
            // Where σ_2 = σ_3 the discriminant s²/4 − P is a difference of equals: about √ε κ
            // (the first route runs only for σ_2 ≳ 10⁻³ σ_1).
            let det_error = f64::EPSILON * sv.max().powi(3) / sv.iter().product::<f64>();
            assert!(
                (ours - kappa).abs() <= (1e-12 + 32.0 * det_error + 1e-7 * kappa.min(1e3)) * kappa,
                "{n}: κ {ours} against {kappa}"
            );
            let m = k.transpose() * k;
            let top = largest_eigenvalue_sym(&m);
            branches[usize::from(m.trace() - top > 1e-6 * top)] += 1;
            let s = random(1.0);
            let sym = s + s.transpose() + Matrix3::identity() * [0.0, 3.0, -3.0][n % 3];
            let reference = sym.symmetric_eigenvalues().max();
            let top = largest_eigenvalue_sym(&sym);
            assert!(
                (top - reference).abs() <= 1e-12 * sym.abs().max(),
                "{n}: λ_max {top} against {reference}"
            );
        }
        assert!(branches[0] > 300 && branches[1] > 300, "{branches:?}");
        // Repeated eigenvalues: a multiple of I (p = 0, exact), a double largest and a double
        // smallest (acos near its ends: √ε).
        assert_eq!(largest_eigenvalue_sym(&(Matrix3::identity() * -2.5)), -2.5);
        for (m, top) in [
            (Matrix3::identity() * -2.5, -2.5),
            (
                Matrix3::from_diagonal(&nalgebra::Vector3::new(3.0, 3.0, 1.0)),
                3.0,
            ),
            (
                Matrix3::from_diagonal(&nalgebra::Vector3::new(1.0, 3.0, 1.0)),
                3.0,
            ),
        ] {
            let u = random(1.0).qr().q();
            for m in [m, u * m * u.transpose()] {
                let ours = largest_eigenvalue_sym(&m);
                assert!((ours - top).abs() < 1e-7, "{ours} against {top}");
            }
        }
        // κ ≥ 1 also where rounding would give less (K orthogonal), and ∞ when det K = 0.
        assert_eq!(condition_number(&Matrix3::identity()), 1.0);
        for _ in 0..50 {
            let kappa = condition_number(&(random(1.0).qr().q() * 3.0));
            assert!((1.0..1.0 + 1e-7).contains(&kappa), "{kappa}");
        }
        assert_eq!(condition_number(&Matrix3::repeat(2.0)), f64::INFINITY);
    }

    /// γ of eq 20 from its definition, signs included.
    #[test]
    fn gain_is_the_norm_of_the_absolute_row_sums() {
        let k = Matrix3::new(1.0, -2.0, 3.0, -4.0, 5.0, -6.0, 0.5, 0.0, -0.25);
        let rows: [f64; 3] = [6.0, 15.0, 0.75];
        let expected = rows.iter().map(|r| r * r).sum::<f64>().sqrt();
        assert!((gain(&k) - expected).abs() < 1e-14 * expected);
        let h = Matrix3x4::from_fn(|r, c| if c == 3 { 100.0 } else { k[(r, c)] });
        let indices = Indices::of(&h);
        assert!((indices.gain - expected).abs() < 1e-14 * expected);
        let sv = k.singular_values();
        assert!((indices.kappa - sv.max() / sv.min()).abs() < 1e-9 * indices.kappa);
        assert_eq!(indices.eta, 1.0 / indices.kappa);
        let mut bad = h;
        bad[(1, 2)] = f64::NAN;
        assert_eq!(Indices::of(&bad), Indices::INFEASIBLE);
        bad[(1, 2)] = f64::INFINITY;
        assert_eq!(Indices::of(&bad), Indices::INFEASIBLE);
    }

    #[test]
    fn gain_of_identity_is_sqrt3() {
        assert!((gain(&Matrix3::identity()) - 3f64.sqrt()).abs() < 1e-15);
    }
}

//! The design parameters ξ of the 3(P)RRR (paper §II, Table I), validated at construction.

use nalgebra::Vector2;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use thiserror::Error;

/// A planar point or vector in metres.
pub type Point = Vector2<f64>;

/// Why a set of design parameters was refused.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum GeometryError {
    #[error("geometry parameter {name} is not finite ({value})")]
    NotFinite { name: String, value: f64 },
    #[error("link length {name} must be positive, got {value} m")]
    NonPositiveLength { name: String, value: f64 },
    #[error("delta range is empty: delta_min = {min} m must be below delta_max = {max} m")]
    EmptyDeltaRange { min: f64, max: f64 },
    #[error("platform joints B'1, B'2, B'3 are collinear or coincident (area {area} m^2)")]
    DegeneratePlatform { area: f64 },
    #[error("mistune amplitude must be finite and non-negative, got {0} m")]
    BadMistune(f64),
}

/// Raw design parameters ξ as a user writes them; [`Geometry::new`] validates them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GeometryParams {
    /// Base joints A_i in (CF)_0; A_1 at δ = 0 [m].
    pub base: [Point; 3],
    /// Platform joints B'_i in the platform frame (CF)_E [m].
    pub platform: [Point; 3],
    /// Proximal link lengths l_i1 [m].
    pub proximal: [f64; 3],
    /// Distal link lengths l_i2 [m].
    pub distal: [f64; 3],
    /// Direction α of the prismatic actuator against the x axis [rad] (eq 6).
    pub alpha: f64,
    /// Lower limit of the prismatic actuator δ [m].
    pub delta_min: f64,
    /// Upper limit of the prismatic actuator δ [m].
    pub delta_max: f64,
}

impl GeometryParams {
    /// Table I of the paper: α = 0, −0.5 m ≤ δ ≤ 0.5 m.
    pub fn table_i() -> Self {
        let s3 = 3f64.sqrt();
        Self {
            base: [
                Point::new(0.6, 27f64.sqrt() / 5.0),
                Point::new(0.0, 0.0),
                Point::new(1.2, 0.0),
            ],
            platform: [
                Point::new(0.0, 0.0),
                Point::new(-0.1, -s3 / 10.0),
                Point::new(0.1, -s3 / 10.0),
            ],
            proximal: [0.6; 3],
            distal: [0.6; 3],
            alpha: 0.0,
            delta_min: -0.5,
            delta_max: 0.5,
        }
    }

    /// Every named scalar, in a fixed order (used for validation and mistuning).
    fn named_values(&self) -> [(String, f64); 21] {
        let mut out: [(String, f64); 21] = std::array::from_fn(|_| (String::new(), 0.0));
        let mut k = 0;
        let mut push = |name: String, v: f64| {
            out[k] = (name, v);
            k += 1;
        };
        for i in 0..3 {
            push(format!("x_A{}", i + 1), self.base[i].x);
            push(format!("y_A{}", i + 1), self.base[i].y);
            push(format!("x_B{}p", i + 1), self.platform[i].x);
            push(format!("y_B{}p", i + 1), self.platform[i].y);
            push(format!("l{}1", i + 1), self.proximal[i]);
            push(format!("l{}2", i + 1), self.distal[i]);
        }
        push("alpha".into(), self.alpha);
        push("delta_min".into(), self.delta_min);
        push("delta_max".into(), self.delta_max);
        out
    }
}

impl Default for GeometryParams {
    fn default() -> Self {
        Self::table_i()
    }
}

/// Validated design parameters ξ with the derived quantities the kinematics needs in its inner loop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Geometry {
    params: GeometryParams,
    /// (cos α, sin α): the direction of the prismatic actuator.
    axis: Point,
    /// |B'1 B'3|: the length that homogenises the Jacobian (eq 17).
    b13_length: f64,
    /// Direction angle of B'1→B'3 in the platform frame; β = φ + this (eq 17).
    b13_angle: f64,
    /// Unit vector B'1→B'3 in the platform frame, (cos, sin) of `b13_angle`.
    b13_unit: Point,
    /// 1 / (2 l_i1 l_i2), the denominator of eq 7.
    inverse_elbow_product: [f64; 3],
    /// A length scale that makes det A dimensionless: l_12 · l_22 · l_32 · |B'1 B'3|.
    det_a_scale: f64,
}

impl Geometry {
    /// Validates ξ: all values finite, link lengths positive, δ_min < δ_max and a platform of
    /// non-zero area.
    pub fn new(params: GeometryParams) -> Result<Self, GeometryError> {
        for (name, value) in params.named_values() {
            if !value.is_finite() {
                return Err(GeometryError::NotFinite { name, value });
            }
        }
        for i in 0..3 {
            for (kind, value) in [(1, params.proximal[i]), (2, params.distal[i])] {
                if value <= 0.0 {
                    return Err(GeometryError::NonPositiveLength {
                        name: format!("l{}{}", i + 1, kind),
                        value,
                    });
                }
            }
        }
        if params.delta_min >= params.delta_max {
            return Err(GeometryError::EmptyDeltaRange {
                min: params.delta_min,
                max: params.delta_max,
            });
        }
        let [p1, p2, p3] = params.platform;
        let area = 0.5 * (p2 - p1).perp(&(p3 - p1));
        let size = (p2 - p1).norm().max((p3 - p1).norm()).max((p3 - p2).norm());
        if area.abs() <= 1e-9 * size * size || size == 0.0 {
            return Err(GeometryError::DegeneratePlatform { area });
        }
        let b13 = p3 - p1;
        let b13_length = b13.norm();
        Ok(Self {
            params,
            axis: Point::new(params.alpha.cos(), params.alpha.sin()),
            b13_length,
            b13_angle: b13.y.atan2(b13.x),
            b13_unit: b13 / b13_length,
            inverse_elbow_product: std::array::from_fn(|i| {
                0.5 / (params.proximal[i] * params.distal[i])
            }),
            det_a_scale: params.distal.iter().product::<f64>() * b13_length,
        })
    }

    /// Table I of the paper.
    pub fn table_i() -> Self {
        Self::new(GeometryParams::table_i()).expect("Table I is a valid geometry")
    }

    /// The parameters this geometry was built from.
    pub fn params(&self) -> &GeometryParams {
        &self.params
    }

    /// Base joint A_i (index 0..3) for the prismatic position δ (eq 6; only A_1 moves).
    #[inline]
    pub fn base_joint(&self, chain: usize, delta: f64) -> Point {
        if chain == 0 {
            self.params.base[0] + self.axis * delta
        } else {
            self.params.base[chain]
        }
    }

    /// Unit vector of the prismatic actuator, (cos α, sin α).
    #[inline]
    pub fn axis(&self) -> Point {
        self.axis
    }

    /// Platform joint B'_i in the platform frame.
    #[inline]
    pub fn platform_joint(&self, chain: usize) -> Point {
        self.params.platform[chain]
    }

    #[inline]
    pub fn proximal(&self, chain: usize) -> f64 {
        self.params.proximal[chain]
    }

    #[inline]
    pub fn distal(&self, chain: usize) -> f64 {
        self.params.distal[chain]
    }

    /// 1 / (2 l_i1 l_i2), the denominator of eq 7.
    #[inline]
    pub fn inverse_elbow_product(&self, chain: usize) -> f64 {
        self.inverse_elbow_product[chain]
    }

    /// |B'1 B'3| [m].
    #[inline]
    pub fn b13_length(&self) -> f64 {
        self.b13_length
    }

    /// Angle of B'1→B'3 in the platform frame [rad].
    #[inline]
    pub fn b13_angle(&self) -> f64 {
        self.b13_angle
    }

    /// Unit vector B'1→B'3 in the platform frame.
    #[inline]
    pub fn b13_unit(&self) -> Point {
        self.b13_unit
    }

    /// The scale that makes det A dimensionless (see [`crate::Jacobian::det_a`]).
    #[inline]
    pub fn det_a_scale(&self) -> f64 {
        self.det_a_scale
    }

    /// Range of the prismatic actuator [m].
    #[inline]
    pub fn delta_range(&self) -> (f64, f64) {
        (self.params.delta_min, self.params.delta_max)
    }

    /// A "mistuned" copy for Table III: every base-joint coordinate, platform-joint coordinate and
    /// link length perturbed by an independent uniform error in [−ε, ε], reproducibly from `seed`.
    /// B'_1 stays at the origin (it defines the pose) and α and the δ range are kept.
    pub fn mistuned(&self, epsilon: f64, seed: u64) -> Result<Self, GeometryError> {
        if !(epsilon.is_finite() && epsilon >= 0.0) {
            return Err(GeometryError::BadMistune(epsilon));
        }
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut e = || {
            if epsilon == 0.0 {
                0.0
            } else {
                rng.random_range(-epsilon..=epsilon)
            }
        };
        let mut p = self.params;
        for i in 0..3 {
            p.base[i].x += e();
            p.base[i].y += e();
            if i > 0 {
                p.platform[i].x += e();
                p.platform[i].y += e();
            }
            p.proximal[i] += e();
            p.distal[i] += e();
        }
        Self::new(p)
    }
}

impl Default for Geometry {
    fn default() -> Self {
        Self::table_i()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_i_is_valid_and_has_b13_of_0_2() {
        let g = Geometry::table_i();
        assert!((g.b13_length() - 0.2).abs() < 1e-15);
        assert!((g.b13_angle() + std::f64::consts::FRAC_PI_3).abs() < 1e-15);
    }

    #[test]
    fn bad_parameters_are_named() {
        let mut p = GeometryParams::table_i();
        p.distal[1] = -0.1;
        assert_eq!(
            Geometry::new(p),
            Err(GeometryError::NonPositiveLength {
                name: "l22".into(),
                value: -0.1
            })
        );
        let mut p = GeometryParams::table_i();
        p.base[2].y = f64::NAN;
        assert!(
            matches!(Geometry::new(p), Err(GeometryError::NotFinite { name, .. }) if name == "y_A3")
        );
        let mut p = GeometryParams::table_i();
        p.delta_min = 0.5;
        assert!(matches!(
            Geometry::new(p),
            Err(GeometryError::EmptyDeltaRange { .. })
        ));
        let mut p = GeometryParams::table_i();
        p.platform[2] = p.platform[1] * 2.0;
        assert!(matches!(
            Geometry::new(p),
            Err(GeometryError::DegeneratePlatform { .. })
        ));
        let mut p = GeometryParams::table_i();
        p.platform[2] = p.platform[1];
        assert!(matches!(
            Geometry::new(p),
            Err(GeometryError::DegeneratePlatform { .. })
        ));
    }

    #[test]
    fn mistune_is_seeded_bounded_and_keeps_b1_at_origin() {
        let g = Geometry::table_i();
        let a = g.mistuned(1e-3, 7).unwrap();
        let b = g.mistuned(1e-3, 7).unwrap();
        let c = g.mistuned(1e-3, 8).unwrap();
        assert_eq!(a, b);
        assert_ne!(a, c);
        assert_eq!(a.platform_joint(0), Point::zeros());
        let (pa, p0) = (a.params(), g.params());
        // Every coordinate but B'1's moves, by at most ε (a uniform draw is never exactly 0).
        let moved = |a: f64, b: f64| a != b && (a - b).abs() <= 1e-3;
        for i in 0..3 {
            assert!(moved(pa.base[i].x, p0.base[i].x) && moved(pa.base[i].y, p0.base[i].y));
            assert!(moved(pa.proximal[i], p0.proximal[i]));
            assert!(moved(pa.distal[i], p0.distal[i]));
            if i > 0 {
                assert!(moved(pa.platform[i].x, p0.platform[i].x));
                assert!(moved(pa.platform[i].y, p0.platform[i].y));
            }
        }
        assert_eq!(
            (pa.alpha, pa.delta_min, pa.delta_max),
            (p0.alpha, p0.delta_min, p0.delta_max)
        );
        assert_eq!(g.mistuned(0.0, 1).unwrap(), g);
        for bad in [f64::NAN, f64::INFINITY, -1e-3] {
            assert!(
                matches!(g.mistuned(bad, 1), Err(GeometryError::BadMistune(_))),
                "{bad}"
            );
        }
    }
}

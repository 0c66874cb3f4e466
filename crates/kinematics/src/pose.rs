//! Poses, working modes and joint-error vectors: the small value types of the kinematics.

use super::error::KinematicsError;
use super::geometry::Point;

/// Platform pose x = [x_E, y_E, φ] (eq 1) with E = B_1: metres and radians.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Pose {
    pub x: f64,
    pub y: f64,
    pub phi: f64,
}

impl Pose {
    pub const fn new(x: f64, y: f64, phi: f64) -> Self {
        Self { x, y, phi }
    }

    /// The position of E as a point.
    #[inline]
    pub fn position(&self) -> Point {
        Point::new(self.x, self.y)
    }

    /// Refuses NaN and infinite components, naming the first bad one.
    pub fn check_finite(&self) -> Result<(), KinematicsError> {
        for (name, value) in [("x", self.x), ("y", self.y), ("phi", self.phi)] {
            if !value.is_finite() {
                return Err(KinematicsError::NonFinite { name, value });
            }
        }
        Ok(())
    }
}

/// The branch of one chain's elbow: the sign of ψ_i in eq 7.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Branch {
    /// ψ_i = +arccos(·).
    #[default]
    Positive,
    /// ψ_i = −arccos(·).
    Negative,
}

impl Branch {
    /// +1 or −1.
    #[inline]
    pub fn sign(self) -> f64 {
        match self {
            Branch::Positive => 1.0,
            Branch::Negative => -1.0,
        }
    }

    /// The branch of a sign (+1 / −1 as an integer, as in CSV files and FMU parameters).
    pub fn from_sign(sign: i64) -> Option<Self> {
        match sign {
            1 => Some(Branch::Positive),
            -1 => Some(Branch::Negative),
            _ => None,
        }
    }
}

/// The working mode: one elbow branch per chain. The default (+,+,+) is the one that reproduces the
/// paper's Table II (`docs/conventions.md`, "Working mode").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct WorkingMode(pub [Branch; 3]);

impl WorkingMode {
    /// All eight working modes, (+,+,+) first.
    pub fn all() -> [WorkingMode; 8] {
        std::array::from_fn(|k| {
            WorkingMode(std::array::from_fn(|i| {
                if k >> (2 - i) & 1 == 0 {
                    Branch::Positive
                } else {
                    Branch::Negative
                }
            }))
        })
    }

    /// The mode with every branch flipped (the mirror image).
    pub fn flipped(self) -> Self {
        WorkingMode(self.0.map(|b| match b {
            Branch::Positive => Branch::Negative,
            Branch::Negative => Branch::Positive,
        }))
    }

    /// The signs as ±1.
    pub fn signs(self) -> [f64; 3] {
        self.0.map(Branch::sign)
    }
}

/// The actuator errors Δθ = [Δθ_1, Δθ_2, Δθ_3, Δδ] (rad, rad, rad, m) of eq 13–14, all ≥ 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointErrors([f64; 4]);

impl JointErrors {
    /// Validates four non-negative finite magnitudes.
    pub fn new(values: [f64; 4]) -> Result<Self, KinematicsError> {
        const NAMES: [&str; 4] = ["dtheta1", "dtheta2", "dtheta3", "ddelta"];
        for (name, value) in NAMES.into_iter().zip(values) {
            if !value.is_finite() {
                return Err(KinematicsError::NonFinite { name, value });
            }
            if value < 0.0 {
                return Err(KinematicsError::NegativeJointError { name, value });
            }
        }
        Ok(Self(values))
    }

    /// The paper's Δθ = [0.1°, 0.1°, 0.1°, 10 µm] (§IV-A).
    pub fn paper() -> Self {
        let d = 0.1f64.to_radians();
        Self([d, d, d, 10e-6])
    }

    /// The same rotary errors with the prismatic error replaced (0 for the non-redundant 3RRR).
    pub fn with_prismatic(self, ddelta: f64) -> Result<Self, KinematicsError> {
        Self::new([self.0[0], self.0[1], self.0[2], ddelta])
    }

    #[inline]
    pub fn values(&self) -> [f64; 4] {
        self.0
    }
}

impl Default for JointErrors {
    fn default() -> Self {
        Self::paper()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn all_modes_are_distinct_and_start_with_default() {
        let all = WorkingMode::all();
        assert_eq!(all[0], WorkingMode::default());
        for i in 0..8 {
            for j in 0..i {
                assert_ne!(all[i], all[j]);
            }
        }
        assert_eq!(all[0].flipped(), all[7]);
    }

    /// `from_sign` inverts `sign` (eq 7's ±arccos) and refuses every other integer.
    #[test]
    fn branches_parse_from_their_signs_only() {
        for b in [Branch::Positive, Branch::Negative] {
            assert_eq!(Branch::from_sign(b.sign() as i64), Some(b));
        }
        for s in [0, 2, -2, i64::MAX, i64::MIN] {
            assert_eq!(Branch::from_sign(s), None, "{s}");
        }
    }

    /// `with_prismatic` keeps the rotary errors and replaces Δδ, validating it.
    #[test]
    fn with_prismatic_replaces_the_prismatic_error_only() {
        let e = JointErrors::new([1e-3, 2e-3, 3e-3, 4e-6]).unwrap();
        assert_eq!(
            e.with_prismatic(0.0).unwrap().values(),
            [1e-3, 2e-3, 3e-3, 0.0]
        );
        assert_eq!(
            e.with_prismatic(7e-5).unwrap().values(),
            [1e-3, 2e-3, 3e-3, 7e-5]
        );
        assert!(matches!(
            e.with_prismatic(-1e-6),
            Err(KinematicsError::NegativeJointError { name: "ddelta", .. })
        ));
    }

    #[test]
    fn joint_errors_are_validated() {
        assert!(JointErrors::new([0.0, 0.0, 0.0, 0.0]).is_ok());
        assert!(matches!(
            JointErrors::new([0.0, -1.0, 0.0, 0.0]),
            Err(KinematicsError::NegativeJointError {
                name: "dtheta2",
                ..
            })
        ));
        assert!(matches!(
            JointErrors::new([0.0, 0.0, 0.0, f64::NAN]),
            Err(KinematicsError::NonFinite { name: "ddelta", .. })
        ));
    }
}

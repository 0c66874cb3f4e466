//! Inverse kinematics of the 3(P)RRR (paper eq 3–8).

use super::error::KinematicsError;
use super::geometry::{Geometry, Point};
use super::pose::{Pose, WorkingMode};

/// The platform joints of one pose: B_i in (CF)_0 and r_i = Rot(φ)·B'_i (eq 5).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlatformJoints {
    /// B_i in (CF)_0.
    pub position: [Point; 3],
    /// B_i − E, the platform vectors rotated into (CF)_0.
    pub arm: [Point; 3],
    /// (cos φ, sin φ).
    pub rotation: Point,
}

impl PlatformJoints {
    /// Eq 5 for the three platform joints (one sin/cos of φ).
    #[inline]
    pub fn new(geometry: &Geometry, pose: &Pose) -> Self {
        let (s, c) = pose.phi.sin_cos();
        let e = pose.position();
        let arm = std::array::from_fn(|i| rotate(geometry.platform_joint(i), c, s));
        Self {
            position: std::array::from_fn(|i| e + arm[i]),
            arm,
            rotation: Point::new(c, s),
        }
    }
}

/// Rotates `p` by the angle whose cosine and sine are `c`, `s`.
#[inline]
pub(crate) fn rotate(p: Point, c: f64, s: f64) -> Point {
    Point::new(c * p.x - s * p.y, s * p.x + c * p.y)
}

/// One closed chain A_i M_i B_i: its joint angles (as cosine/sine pairs; the angles themselves
/// are computed on demand, the Jacobian needs none) and the vectors the Jacobian is made of.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChainSolution {
    /// cos ψ_i, the argument of eq 7.
    pub cos_psi: f64,
    /// sin ψ_i, its sign the chain's branch (type-I singularity where it vanishes).
    pub sin_psi: f64,
    /// (cos θ_i, sin θ_i).
    pub direction: Point,
    /// B_i − M_i = (a_i1, a_i2) of eq 11: the distal link as a vector.
    pub distal: Point,
}

/// Solves chain `chain` (0-based) for base joint `base` and platform joint `joint` (eq 7–8).
///
/// θ comes from one `atan2`: rotating B_i − A_i back by the angle of the elbow triangle,
/// (l_1 + l_2 cos ψ, l_2 sin ψ), is eq 8.
#[inline]
pub fn solve_chain(
    geometry: &Geometry,
    chain: usize,
    base: Point,
    joint: Point,
    sign: f64,
) -> Result<ChainSolution, KinematicsError> {
    let (l1, l2) = (geometry.proximal(chain), geometry.distal(chain));
    let d = joint - base;
    let d2 = d.norm_squared();
    let cos_psi = (d2 - l1 * l1 - l2 * l2) * geometry.inverse_elbow_product(chain);
    // A NaN cos ψ is impossible here (finite inputs), but `> 1.0` must not let one through.
    if cos_psi.is_nan() || cos_psi.abs() > 1.0 || d2 == 0.0 {
        return Err(KinematicsError::Unreachable {
            chain: chain + 1,
            cos_psi,
        });
    }
    let sin_psi = sign * (1.0 - cos_psi * cos_psi).sqrt();
    let (kx, ky) = (l1 + l2 * cos_psi, l2 * sin_psi);
    // |k| = |d|, so (cos θ, sin θ) = (d · k, k × d) / |d|².
    let direction = Point::new(d.x * kx + d.y * ky, d.y * kx - d.x * ky) * d2.recip();
    Ok(ChainSolution {
        cos_psi,
        sin_psi,
        direction,
        distal: d - direction * l1,
    })
}

impl ChainSolution {
    /// Active joint angle θ_i [rad] in (−π, π] (eq 8).
    #[inline]
    pub fn theta(&self) -> f64 {
        self.direction.y.atan2(self.direction.x)
    }

    /// Passive elbow angle ψ_i [rad] in [−π, π] (eq 7), its sign the chain's branch. (acos is
    /// as accurate as atan2 here — sin ψ was computed from cos ψ — and half the cost.)
    #[inline]
    pub fn psi(&self) -> f64 {
        self.cos_psi.acos().copysign(self.sin_psi)
    }
}

/// The inverse-kinematics solution of all three chains at one pose and δ.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InverseSolution {
    pub pose: Pose,
    pub delta: f64,
    pub joints: PlatformJoints,
    pub chains: [ChainSolution; 3],
}

impl InverseSolution {
    /// θ_1..θ_3 [rad].
    pub fn theta(&self) -> [f64; 3] {
        self.chains.map(|c| c.theta())
    }

    /// ψ_1..ψ_3 [rad].
    pub fn psi(&self) -> [f64; 3] {
        self.chains.map(|c| c.psi())
    }

    /// The actuator vector θ = [θ_1, θ_2, θ_3, δ] of eq 2.
    pub fn actuators(&self) -> [f64; 4] {
        let t = self.theta();
        [t[0], t[1], t[2], self.delta]
    }
}

/// Checks δ against the geometry's range and refuses non-finite values.
pub fn check_delta(geometry: &Geometry, delta: f64) -> Result<(), KinematicsError> {
    if !delta.is_finite() {
        return Err(KinematicsError::NonFinite {
            name: "delta",
            value: delta,
        });
    }
    let (min, max) = geometry.delta_range();
    if delta < min || delta > max {
        return Err(KinematicsError::DeltaOutOfRange { delta, min, max });
    }
    Ok(())
}

/// Inverse kinematics (eq 3–8): the joint angles for pose `pose`, prismatic position `delta` and
/// working mode `mode`, or the first chain that cannot reach.
pub fn inverse_kinematics(
    geometry: &Geometry,
    pose: &Pose,
    delta: f64,
    mode: WorkingMode,
) -> Result<InverseSolution, KinematicsError> {
    pose.check_finite()?;
    check_delta(geometry, delta)?;
    let joints = PlatformJoints::new(geometry, pose);
    let signs = mode.signs();
    let mut chains = [solve_chain(
        geometry,
        0,
        geometry.base_joint(0, delta),
        joints.position[0],
        signs[0],
    )?; 3];
    for i in 1..3 {
        chains[i] = solve_chain(
            geometry,
            i,
            geometry.base_joint(i, delta),
            joints.position[i],
            signs[i],
        )?;
    }
    Ok(InverseSolution {
        pose: *pose,
        delta,
        joints,
        chains,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Eq 3–4 evaluated forward: the chain must end at B_i.
    #[test]
    fn chains_close_for_both_branches() {
        let g = Geometry::table_i();
        let pose = Pose::new(0.5, 0.6, 0.3);
        for mode in WorkingMode::all() {
            let ik = inverse_kinematics(&g, &pose, 0.1, mode).unwrap();
            for (i, ch) in ik.chains.iter().enumerate() {
                let a = g.base_joint(i, 0.1);
                let (l1, l2) = (g.proximal(i), g.distal(i));
                let b = a
                    + Point::new(ch.theta().cos(), ch.theta().sin()) * l1
                    + Point::new((ch.theta() + ch.psi()).cos(), (ch.theta() + ch.psi()).sin()) * l2;
                assert!((b - ik.joints.position[i]).norm() < 1e-14);
                assert_eq!(ch.psi().signum(), mode.signs()[i]);
                assert!((ch.psi().abs() - ch.cos_psi.acos()).abs() < 1e-14);
            }
        }
    }

    #[test]
    fn unreachable_names_the_chain() {
        let g = Geometry::table_i();
        // 3 m above the base: beyond chain 1 first.
        let err = inverse_kinematics(&g, &Pose::new(0.6, 3.0, 0.0), 0.0, Default::default());
        assert!(matches!(
            err,
            Err(KinematicsError::Unreachable { chain: 1, .. })
        ));
        let err = inverse_kinematics(&g, &Pose::new(1.3, 0.9, 0.0), 0.0, Default::default());
        assert!(matches!(
            err,
            Err(KinematicsError::Unreachable { chain: 2, .. })
        ));
    }

    #[test]
    fn bad_inputs_are_typed_errors() {
        let g = Geometry::table_i();
        let m = WorkingMode::default();
        assert!(matches!(
            inverse_kinematics(&g, &Pose::new(f64::NAN, 0.5, 0.0), 0.0, m),
            Err(KinematicsError::NonFinite { name: "x", .. })
        ));
        assert!(matches!(
            inverse_kinematics(&g, &Pose::new(0.5, 0.5, f64::INFINITY), 0.0, m),
            Err(KinematicsError::NonFinite { name: "phi", .. })
        ));
        assert!(matches!(
            inverse_kinematics(&g, &Pose::new(0.5, 0.5, 0.0), 0.6, m),
            Err(KinematicsError::DeltaOutOfRange { .. })
        ));
        assert!(matches!(
            inverse_kinematics(&g, &Pose::new(0.5, 0.5, 0.0), f64::NAN, m),
            Err(KinematicsError::NonFinite { name: "delta", .. })
        ));
    }
}

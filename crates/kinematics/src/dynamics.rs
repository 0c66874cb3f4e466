//! Rigid-body inverse dynamics of the 3(P)RRR in its plane: the actuator efforts (torques
//! τ_1..3 of the rotary drives, force f of the prismatic actuator δ) that a commanded motion of
//! the platform and of δ needs. Not in the paper, which treats kinematics only; it gives the
//! drives the load of the robot they move.
//!
//! The robot works in a horizontal plane (gravity is normal to it and carried by the bearings).
//! Bodies: per chain the proximal link A_i M_i (turning about A_i) and the distal link M_i B_i,
//! the platform, and the δ carriage that carries A_1 (and the drive of chain 1). Joints are
//! frictionless; motor-side inertia and friction belong to the drives.
//!
//! Method: virtual power (d'Alembert). With q = (x, y, φ, δ) and the joint rates linear in q̇
//! (θ̇ = A⁻¹B-style maps of eq 9, here per chain from the loop-closure constraint), the efforts
//! satisfy, for every virtual q̇,
//! Σ τ_i θ̇_i(q̇) + f δ̇ = Σ_bodies (m a_c · v_c(q̇) + I α ω(q̇)),
//! four equations (unit q̇) for the four unknowns. Velocities and accelerations of every body
//! are exact (closed-form derivatives of the loop closure |B_i − M_i| = l_i2), so the result
//! satisfies the power balance Σ τ_i θ̇_i + f δ̇ = dE_kin/dt exactly along any motion.

use nalgebra::{Matrix4, Vector4};
use thiserror::Error;

use super::error::KinematicsError;
use super::geometry::{Geometry, Point};
use super::inverse::{inverse_kinematics, rotate, InverseSolution};
use super::pose::{Pose, WorkingMode};

/// Why a motion has no actuator efforts.
#[derive(Debug, Clone, Copy, PartialEq, Error)]
pub enum DynamicsError {
    #[error(transparent)]
    Kinematics(#[from] KinematicsError),
    /// The elbow of chain `chain` (1-based) is stretched or folded (type-I singularity): its
    /// actuator cannot move it.
    #[error("chain {chain}: the elbow is stretched or folded (type-I singularity)")]
    Elbow { chain: usize },
    #[error("parallel (type-II) singularity: no finite efforts produce this motion")]
    Parallel,
}

/// Mass and rotary inertia of one link.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Link {
    /// Mass [kg].
    pub mass: f64,
    /// Moment of inertia about the link's centre of mass, normal to the plane [kg·m²].
    pub inertia: f64,
    /// Position of the centre of mass along the link, as a fraction of its length from the
    /// joint nearer the base (0.5: in the middle).
    pub com: f64,
}

impl Link {
    /// A uniform slender rod of `mass` and `length`: I = m l² / 12 about its middle.
    pub fn rod(mass: f64, length: f64) -> Self {
        Self {
            mass,
            inertia: mass * length * length / 12.0,
            com: 0.5,
        }
    }
}

/// Mass properties of the whole robot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MassProperties {
    /// Proximal links A_i M_i.
    pub proximal: [Link; 3],
    /// Distal links M_i B_i.
    pub distal: [Link; 3],
    /// Platform mass [kg].
    pub platform_mass: f64,
    /// Platform inertia about its centre of mass [kg·m²].
    pub platform_inertia: f64,
    /// Platform centre of mass in the platform frame (CF)_E [m].
    pub platform_com: Point,
    /// Mass moved with δ: the carriage with A_1 and the drive of chain 1 [kg].
    pub carriage_mass: f64,
}

impl MassProperties {
    /// Estimates for the Table I robot (0.6 m links, a 0.2 m triangular platform), as aluminium
    /// parts of a laboratory robot: proximal links 40 × 40 mm hollow profiles (1.2 kg, rods),
    /// distal links 30 × 30 mm (0.8 kg, rods), a 10 mm plate as platform (2.0 kg, the inertia of
    /// a uniform equilateral triangle of side 0.2 m, m s² / 12) with its centre of mass at the
    /// centroid of B'_1 B'_2 B'_3, and a 6 kg carriage (slide, A_1 bearing, motor and gear of
    /// chain 1).
    pub fn table_i(geometry: &Geometry) -> Self {
        let side = (geometry.platform_joint(1) - geometry.platform_joint(2)).norm();
        let centroid =
            (geometry.platform_joint(0) + geometry.platform_joint(1) + geometry.platform_joint(2))
                / 3.0;
        Self {
            proximal: std::array::from_fn(|i| Link::rod(1.2, geometry.proximal(i))),
            distal: std::array::from_fn(|i| Link::rod(0.8, geometry.distal(i))),
            platform_mass: 2.0,
            platform_inertia: 2.0 * side * side / 12.0,
            platform_com: centroid,
            carriage_mass: 6.0,
        }
    }
}

/// A motion of the robot at one instant: pose, δ and their first and second time derivatives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Motion {
    pub pose: Pose,
    /// (ẋ, ẏ, φ̇) [m/s, m/s, rad/s].
    pub velocity: [f64; 3],
    /// (ẍ, ÿ, φ̈) [m/s², m/s², rad/s²].
    pub acceleration: [f64; 3],
    pub delta: f64,
    pub delta_rate: f64,
    pub delta_acceleration: f64,
}

impl Motion {
    /// The robot at rest at `pose` and `delta`.
    pub fn at_rest(pose: Pose, delta: f64) -> Self {
        Self {
            pose,
            velocity: [0.0; 3],
            acceleration: [0.0; 3],
            delta,
            delta_rate: 0.0,
            delta_acceleration: 0.0,
        }
    }

    fn rates(&self) -> [f64; 4] {
        let v = self.velocity;
        [v[0], v[1], v[2], self.delta_rate]
    }

    fn accelerations(&self) -> [f64; 4] {
        let a = self.acceleration;
        [a[0], a[1], a[2], self.delta_acceleration]
    }
}

/// What [`inverse_dynamics`] returns.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dynamics {
    /// Torques of the rotary actuators θ_1..3 [N·m], positive in the direction of θ.
    pub torque: [f64; 3],
    /// Force of the prismatic actuator along its axis [N], positive in the direction of δ.
    pub force: f64,
    /// Joint rates θ̇_1..3 of the motion [rad/s].
    pub theta_rate: [f64; 3],
    /// Joint accelerations θ̈_1..3 of the motion [rad/s²].
    pub theta_acceleration: [f64; 3],
    /// Kinetic energy of all bodies [J].
    pub kinetic_energy: f64,
}

impl Dynamics {
    /// Power the actuators deliver, Σ τ_i θ̇_i + f δ̇ [W]: equals dE_kin/dt.
    pub fn actuator_power(&self, delta_rate: f64) -> f64 {
        (0..3)
            .map(|i| self.torque[i] * self.theta_rate[i])
            .sum::<f64>()
            + self.force * delta_rate
    }
}

/// Velocities (or accelerations) of the points and bodies of the robot for one set of
/// generalised rates q̇ = (ẋ, ẏ, φ̇, δ̇): the body velocities are linear in q̇.
struct BodyRates {
    theta: [f64; 3],
    proximal_com: [Point; 3],
    distal_com: [Point; 3],
    distal_omega: [f64; 3],
    platform_com: Point,
    platform_omega: f64,
    carriage: Point,
}

/// Per chain, what the rate and acceleration formulas need: the base direction u_i, the distal
/// vector d_i = B_i − M_i and l_i1 d_i · u_i⊥ (zero at a type-I singularity).
struct ChainFrame {
    u: Point,
    d: Point,
    lever: f64,
}

fn perp(p: Point) -> Point {
    Point::new(-p.y, p.x)
}

fn frames(geometry: &Geometry, ik: &InverseSolution) -> Result<[ChainFrame; 3], DynamicsError> {
    let mut out = [0, 1, 2].map(|i| {
        let u = ik.chains[i].direction;
        let d = ik.chains[i].distal;
        ChainFrame {
            u,
            d,
            lever: geometry.proximal(i) * d.dot(&perp(u)),
        }
    });
    for (i, f) in out.iter_mut().enumerate() {
        // d · u⊥ = l_i2 sin ψ_i: a stretched or folded elbow cannot transmit motion.
        if f.lever.abs() <= 1e-12 * geometry.proximal(i) * geometry.distal(i) {
            return Err(DynamicsError::Elbow { chain: i + 1 });
        }
    }
    Ok(out)
}

/// The velocities of every body for the rates `q` (exact: from the derivative of the loop
/// closure d_i · d_i = l_i2², d_i · ḋ_i = 0).
fn velocities(
    geometry: &Geometry,
    mass: &MassProperties,
    ik: &InverseSolution,
    frames: &[ChainFrame; 3],
    q: [f64; 4],
) -> BodyRates {
    let omega = q[2];
    let v_e = Point::new(q[0], q[1]);
    let axis = geometry.axis();
    let mut out = BodyRates {
        theta: [0.0; 3],
        proximal_com: [Point::zeros(); 3],
        distal_com: [Point::zeros(); 3],
        distal_omega: [0.0; 3],
        platform_com: v_e + perp(platform_arm(ik, mass)) * omega,
        platform_omega: omega,
        carriage: axis * q[3],
    };
    for (i, f) in frames.iter().enumerate() {
        let l1 = geometry.proximal(i);
        let v_a = if i == 0 { axis * q[3] } else { Point::zeros() };
        let v_b = v_e + perp(ik.joints.arm[i]) * omega;
        let theta = f.d.dot(&(v_b - v_a)) / f.lever;
        let v_m = v_a + perp(f.u) * (l1 * theta);
        let d_dot = v_b - v_m;
        out.theta[i] = theta;
        out.proximal_com[i] = v_a + perp(f.u) * (mass.proximal[i].com * l1 * theta);
        out.distal_com[i] = v_m + d_dot * mass.distal[i].com;
        out.distal_omega[i] = f.d.perp(&d_dot) / f.d.norm_squared();
    }
    out
}

/// The accelerations of every body for the motion (rates `q`, accelerations `qa`), given the
/// velocities `v` of the same rates: from the second derivative of the loop closure,
/// d_i · d̈_i + |ḋ_i|² = 0.
fn accelerations(
    geometry: &Geometry,
    mass: &MassProperties,
    ik: &InverseSolution,
    frames: &[ChainFrame; 3],
    q: [f64; 4],
    qa: [f64; 4],
    v: &BodyRates,
) -> BodyRates {
    let (omega, alpha) = (q[2], qa[2]);
    let a_e = Point::new(qa[0], qa[1]);
    let v_e = Point::new(q[0], q[1]);
    let axis = geometry.axis();
    let arm_c = platform_arm(ik, mass);
    let mut out = BodyRates {
        theta: [0.0; 3],
        proximal_com: [Point::zeros(); 3],
        distal_com: [Point::zeros(); 3],
        distal_omega: [0.0; 3],
        platform_com: a_e + perp(arm_c) * alpha - arm_c * (omega * omega),
        platform_omega: alpha,
        carriage: axis * qa[3],
    };
    for (i, f) in frames.iter().enumerate() {
        let l1 = geometry.proximal(i);
        let (v_a, a_a) = if i == 0 {
            (axis * q[3], axis * qa[3])
        } else {
            (Point::zeros(), Point::zeros())
        };
        let r = ik.joints.arm[i];
        let v_b = v_e + perp(r) * omega;
        let a_b = a_e + perp(r) * alpha - r * (omega * omega);
        let theta_dot = v.theta[i];
        let v_m = v_a + perp(f.u) * (l1 * theta_dot);
        let d_dot = v_b - v_m;
        let centripetal = f.u * (l1 * theta_dot * theta_dot);
        let theta_acc = (f.d.dot(&(a_b - a_a + centripetal)) + d_dot.norm_squared()) / f.lever;
        let a_m = a_a + perp(f.u) * (l1 * theta_acc) - centripetal;
        let d_acc = a_b - a_m;
        let c1 = mass.proximal[i].com * l1;
        out.theta[i] = theta_acc;
        out.proximal_com[i] =
            a_a + perp(f.u) * (c1 * theta_acc) - f.u * (c1 * theta_dot * theta_dot);
        out.distal_com[i] = a_m + d_acc * mass.distal[i].com;
        out.distal_omega[i] = f.d.perp(&d_acc) / f.d.norm_squared();
    }
    out
}

/// The platform's centre of mass relative to E, in (CF)_0.
fn platform_arm(ik: &InverseSolution, mass: &MassProperties) -> Point {
    let (c, s) = (ik.joints.rotation.x, ik.joints.rotation.y);
    rotate(mass.platform_com, c, s)
}

/// Σ m a · v + I α ω over all bodies: the power of the inertial forces of the accelerations `a`
/// along the velocities `v`.
fn inertial_power(mass: &MassProperties, a: &BodyRates, v: &BodyRates) -> f64 {
    let mut p = mass.platform_mass * a.platform_com.dot(&v.platform_com)
        + mass.platform_inertia * a.platform_omega * v.platform_omega
        + mass.carriage_mass * a.carriage.dot(&v.carriage);
    for i in 0..3 {
        let (pl, dl) = (mass.proximal[i], mass.distal[i]);
        p += pl.mass * a.proximal_com[i].dot(&v.proximal_com[i])
            + pl.inertia * a.theta[i] * v.theta[i];
        p += dl.mass * a.distal_com[i].dot(&v.distal_com[i])
            + dl.inertia * a.distal_omega[i] * v.distal_omega[i];
    }
    p
}

/// Kinetic energy of the bodies moving with velocities `v`.
fn kinetic_energy(mass: &MassProperties, v: &BodyRates) -> f64 {
    0.5 * inertial_power(mass, v, v)
}

/// The actuator efforts for `motion` in working mode `mode`, or why there are none: a pose out
/// of reach, an elbow stretched or folded (type-I singularity) or a parallel (type-II)
/// singularity, where finite efforts cannot produce every platform acceleration.
pub fn inverse_dynamics(
    geometry: &Geometry,
    mass: &MassProperties,
    mode: WorkingMode,
    motion: &Motion,
) -> Result<Dynamics, DynamicsError> {
    let ik = inverse_kinematics(geometry, &motion.pose, motion.delta, mode)?;
    let frames = frames(geometry, &ik)?;
    let (q, qa) = (motion.rates(), motion.accelerations());
    let v = velocities(geometry, mass, &ik, &frames, q);
    let a = accelerations(geometry, mass, &ik, &frames, q, qa, &v);
    // One virtual rate per generalised coordinate: row k holds the actuator rates (θ̇_1..3, δ̇)
    // of q̇ = e_k, the right-hand side the inertial power along it.
    let mut transmission = Matrix4::zeros();
    let mut power = Vector4::zeros();
    for k in 0..4 {
        let mut e = [0.0; 4];
        e[k] = 1.0;
        let virtual_rates = velocities(geometry, mass, &ik, &frames, e);
        for i in 0..3 {
            transmission[(k, i)] = virtual_rates.theta[i];
        }
        transmission[(k, 3)] = e[3];
        power[k] = inertial_power(mass, &a, &virtual_rates);
    }
    let efforts = transmission
        .lu()
        .solve(&power)
        .filter(|x| x.iter().all(|v| v.is_finite()))
        .ok_or(DynamicsError::Parallel)?;
    Ok(Dynamics {
        torque: [efforts[0], efforts[1], efforts[2]],
        force: efforts[3],
        theta_rate: v.theta,
        theta_acceleration: a.theta,
        kinetic_energy: kinetic_energy(mass, &v),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn at_rest_needs_no_effort_and_has_no_energy() {
        let g = Geometry::table_i();
        let m = MassProperties::table_i(&g);
        let d = inverse_dynamics(
            &g,
            &m,
            WorkingMode::default(),
            &Motion::at_rest(Pose::new(0.6, 0.5, 0.1), 0.05),
        )
        .unwrap();
        assert_eq!(d.torque, [0.0; 3]);
        assert_eq!(d.force, 0.0);
        assert_eq!(d.kinetic_energy, 0.0);
    }
}

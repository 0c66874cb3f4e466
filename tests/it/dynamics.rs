//! The rigid-body inverse dynamics (`prrr::kinematics::dynamics`) against an independent
//! reference: the kinetic energy of every body computed from positions only (inverse
//! kinematics at neighbouring instants, velocities by finite differences), whose time derivative
//! must equal the power the actuators deliver, Σ τ_i θ̇_i + f δ̇, along trajectory I.

use prrr::kinematics::dynamics::{inverse_dynamics, DynamicsError, Link, MassProperties, Motion};
use prrr::kinematics::{inverse_kinematics, Geometry, Point, Pose, WorkingMode};
use prrr::planning::trajectory::{PaperTrajectory, Trajectory};

/// A motion along trajectory I: corner to corner with a minimum-jerk profile (rest at every
/// corner), φ and δ swinging smoothly, all with exact first and second derivatives.
struct TrajectoryMotion {
    corners: Vec<Point>,
    segment_time: f64,
}

impl TrajectoryMotion {
    fn new() -> Self {
        let t = Trajectory::paper(PaperTrajectory::I, 0.0);
        Self {
            corners: t.corners().to_vec(),
            segment_time: 0.8,
        }
    }

    fn duration(&self) -> f64 {
        self.segment_time * self.corners.len() as f64
    }

    /// (value, rate, acceleration) of the minimum-jerk blend 10τ³ − 15τ⁴ + 6τ⁵.
    fn blend(&self, t: f64) -> (usize, f64, f64, f64) {
        let k = ((t / self.segment_time).floor() as usize).min(self.corners.len() - 1);
        let tau = t / self.segment_time - k as f64;
        let s = tau * tau * tau * (10.0 - 15.0 * tau + 6.0 * tau * tau);
        let ds = 30.0 * tau * tau * (1.0 - tau) * (1.0 - tau) / self.segment_time;
        let dds = 60.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau) / self.segment_time.powi(2);
        (k, s, ds, dds)
    }

    fn at(&self, t: f64) -> Motion {
        let (k, s, ds, dds) = self.blend(t);
        let a = self.corners[k];
        let b = self.corners[(k + 1) % self.corners.len()];
        let e = b - a;
        let w = std::f64::consts::TAU / self.duration();
        let phi0 = 0.15;
        let (delta0, ddelta) = (0.05, 0.08);
        let p = a + e * s;
        Motion {
            pose: Pose::new(p.x, p.y, phi0 * (w * t).sin()),
            velocity: [e.x * ds, e.y * ds, phi0 * w * (w * t).cos()],
            acceleration: [e.x * dds, e.y * dds, -phi0 * w * w * (w * t).sin()],
            delta: delta0 + ddelta * (2.0 * w * t).sin(),
            delta_rate: ddelta * 2.0 * w * (2.0 * w * t).cos(),
            delta_acceleration: -ddelta * 4.0 * w * w * (2.0 * w * t).sin(),
        }
    }

    /// The pose and δ at `t` (what the reference may use: positions only).
    fn position(&self, t: f64) -> (Pose, f64) {
        let m = self.at(t);
        (m.pose, m.delta)
    }
}

/// Every body's position (centre of mass) and angle at one instant, from inverse kinematics.
struct Configuration {
    points: Vec<Point>,
    angles: Vec<f64>,
}

fn configuration(g: &Geometry, m: &MassProperties, pose: Pose, delta: f64) -> Configuration {
    let ik = inverse_kinematics(g, &pose, delta, WorkingMode::default()).expect("reachable");
    let (s, c) = pose.phi.sin_cos();
    let rot = |p: Point| Point::new(c * p.x - s * p.y, s * p.x + c * p.y);
    let mut points = vec![pose.position() + rot(m.platform_com), g.axis() * delta];
    let mut angles = vec![pose.phi];
    for i in 0..3 {
        let a = g.base_joint(i, delta);
        let theta = ik.theta()[i];
        let u = Point::new(theta.cos(), theta.sin());
        let elbow = a + u * g.proximal(i);
        let b = pose.position() + rot(g.platform_joint(i));
        points.push(a + u * (m.proximal[i].com * g.proximal(i)));
        points.push(elbow + (b - elbow) * m.distal[i].com);
        angles.push(theta);
        angles.push((b - elbow).y.atan2((b - elbow).x));
    }
    Configuration { points, angles }
}

/// The angle difference b − a in (−π, π].
fn angle_step(a: f64, b: f64) -> f64 {
    let d = (b - a).rem_euclid(std::f64::consts::TAU);
    if d > std::f64::consts::PI {
        d - std::f64::consts::TAU
    } else {
        d
    }
}

/// Kinetic energy at `t` from positions at t ± h, t ± 2h (fourth-order central differences).
fn reference_energy(g: &Geometry, m: &MassProperties, motion: &TrajectoryMotion, t: f64) -> f64 {
    let h = 2e-5;
    let at = |k: f64| {
        let (pose, delta) = motion.position(t + k * h);
        configuration(g, m, pose, delta)
    };
    let (m2, m1, p1, p2) = (at(-2.0), at(-1.0), at(1.0), at(2.0));
    let fd = |f: &dyn Fn(&Configuration) -> f64| {
        (f(&m2) - 8.0 * f(&m1) + 8.0 * f(&p1) - f(&p2)) / (12.0 * h)
    };
    // Body order: platform, carriage, then per chain proximal, distal.
    let mut masses = vec![m.platform_mass, m.carriage_mass];
    let mut inertias = vec![m.platform_inertia];
    for i in 0..3 {
        masses.extend([m.proximal[i].mass, m.distal[i].mass]);
        inertias.extend([m.proximal[i].inertia, m.distal[i].inertia]);
    }
    let mut energy = 0.0;
    for (k, mass) in masses.iter().enumerate() {
        let vx = fd(&|c: &Configuration| c.points[k].x);
        let vy = fd(&|c: &Configuration| c.points[k].y);
        energy += 0.5 * mass * (vx * vx + vy * vy);
    }
    let mid = at(0.0);
    for (k, inertia) in inertias.iter().enumerate() {
        let omega = fd(&|c: &Configuration| angle_step(mid.angles[k], c.angles[k]));
        energy += 0.5 * inertia * omega * omega;
    }
    energy
}

#[test]
fn power_balance_along_trajectory_i() {
    let g = Geometry::table_i();
    let m = MassProperties::table_i(&g);
    let motion = TrajectoryMotion::new();
    let h = 2e-3;
    let mut worst: f64 = 0.0;
    let mut largest: f64 = 0.0;
    let mut checked = 0;
    let steps = 240;
    for n in 0..steps {
        let t = motion.duration() * (n as f64 + 0.5) / steps as f64;
        // Stay inside one segment: the profile is C² at the corners, but finite differences
        // across them lose accuracy for nothing.
        let k = (t / motion.segment_time).floor();
        if ((t - 3.0 * h) / motion.segment_time).floor() != k
            || ((t + 3.0 * h) / motion.segment_time).floor() != k
        {
            continue;
        }
        let d = inverse_dynamics(&g, &m, WorkingMode::default(), &motion.at(t)).unwrap();
        let power = d.actuator_power(motion.at(t).delta_rate);
        let e = |k: f64| reference_energy(&g, &m, &motion, t + k * h);
        let de_dt = (e(-2.0) - 8.0 * e(-1.0) + 8.0 * e(1.0) - e(2.0)) / (12.0 * h);
        assert!(
            (d.kinetic_energy - e(0.0)).abs() <= 1e-7 * d.kinetic_energy.max(1e-3),
            "t = {t}: kinetic energy {} against {}",
            d.kinetic_energy,
            e(0.0)
        );
        worst = worst.max((power - de_dt).abs());
        largest = largest.max(power.abs());
        checked += 1;
    }
    assert!(checked > 150, "only {checked} instants checked");
    assert!(
        largest > 1.0,
        "the motion must need real power ({largest} W)"
    );
    assert!(
        worst <= 1e-6 * largest,
        "power balance off by {worst} W (largest power {largest} W)"
    );
}

#[test]
fn joint_rates_equal_finite_differences_of_the_inverse_kinematics() {
    let g = Geometry::table_i();
    let m = MassProperties::table_i(&g);
    let motion = TrajectoryMotion::new();
    // Inside segments: at a corner the jerk jumps, and a second difference is only O(h) there.
    for t in [0.13, 0.5, 1.1, 1.9, 2.05] {
        let d = inverse_dynamics(&g, &m, WorkingMode::default(), &motion.at(t)).unwrap();
        let h = 1e-4;
        let theta = |k: f64| {
            let (pose, delta) = motion.position(t + k * h);
            inverse_kinematics(&g, &pose, delta, WorkingMode::default())
                .unwrap()
                .theta()
        };
        let (m2, m1, p1, p2) = (theta(-2.0), theta(-1.0), theta(1.0), theta(2.0));
        let mid = theta(0.0);
        for i in 0..3 {
            let rate = (angle_step(mid[i], m2[i]) - 8.0 * angle_step(mid[i], m1[i])
                + 8.0 * angle_step(mid[i], p1[i])
                - angle_step(mid[i], p2[i]))
                / (12.0 * h);
            let acc = (angle_step(mid[i], m1[i]) + angle_step(mid[i], p1[i])) / (h * h);
            assert!((d.theta_rate[i] - rate).abs() < 1e-8, "θ̇{} at {t}", i + 1);
            assert!(
                (d.theta_acceleration[i] - acc).abs() < 1e-4 * (1.0 + acc.abs()),
                "θ̈{} at {t}: {} against {acc}",
                i + 1,
                d.theta_acceleration[i]
            );
        }
    }
}

/// Only the carriage has mass and only δ moves with constant acceleration: f = m δ̈, no torque
/// (the links are massless), by Newton alone.
#[test]
fn a_lone_carriage_needs_m_times_acceleration() {
    let g = Geometry::table_i();
    let massless = Link {
        mass: 0.0,
        inertia: 0.0,
        com: 0.5,
    };
    let m = MassProperties {
        proximal: [massless; 3],
        distal: [massless; 3],
        platform_mass: 0.0,
        platform_inertia: 0.0,
        platform_com: Point::zeros(),
        carriage_mass: 6.0,
    };
    let mut motion = Motion::at_rest(Pose::new(0.5, 0.6, 0.0), 0.02);
    motion.delta_rate = 0.3;
    motion.delta_acceleration = 2.5;
    let d = inverse_dynamics(&g, &m, WorkingMode::default(), &motion).unwrap();
    assert!((d.force - 6.0 * 2.5).abs() < 1e-12, "{}", d.force);
    assert!(d.torque.iter().all(|t| t.abs() < 1e-12), "{:?}", d.torque);
    assert!((d.kinetic_energy - 0.5 * 6.0 * 0.3 * 0.3).abs() < 1e-12);
}

#[test]
fn an_unreachable_pose_is_an_error() {
    let g = Geometry::table_i();
    let m = MassProperties::table_i(&g);
    let far = Motion::at_rest(Pose::new(5.0, 5.0, 0.0), 0.0);
    assert!(matches!(
        inverse_dynamics(&g, &m, WorkingMode::default(), &far),
        Err(DynamicsError::Kinematics(_))
    ));
}

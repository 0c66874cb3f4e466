//! The drive's default sizing (docs/drives.md) against the robot's rigid-body loads: the peak
//! joint torques, δ force and joint speeds of trajectory I at the manipulator's default path
//! profile (0.1 m/s, 0.5 m/s², rest at every corner) and of a δ switch (0.1 m/s, 0.5 m/s²), from
//! `inverse_dynamics` with the Table I mass estimates. The defaults must carry these with
//! margin, and an aggressive profile must be able to saturate them.

use prrr::kinematics::dynamics::{inverse_dynamics, MassProperties, Motion};
use prrr::kinematics::{Geometry, Pose, WorkingMode};
use prrr::models::drive::{LINEAR_AXIS, VARIABLES};
use prrr::planning::trajectory::{PaperTrajectory, Trajectory};

/// (distance, rate, acceleration) at `t` of a rest-to-rest trapezoidal profile over `length`.
fn trapezoid(t: f64, length: f64, speed: f64, accel: f64) -> (f64, f64, f64, f64) {
    let (mut ta, mut v) = (speed / accel, speed);
    if length < v * ta {
        ta = (length / accel).sqrt();
        v = accel * ta;
    }
    let tc = (length - v * ta) / v;
    let total = 2.0 * ta + tc;
    let t = t.clamp(0.0, total);
    let s = if t < ta {
        (0.5 * accel * t * t, accel * t, accel)
    } else if t < ta + tc {
        (0.5 * accel * ta * ta + v * (t - ta), v, 0.0)
    } else {
        let r = total - t;
        (length - 0.5 * accel * r * r, accel * r, -accel)
    };
    (s.0, s.1, s.2, total)
}

/// Peak |τ_1..3|, |f|, |θ̇_1..3|, |δ̇| along trajectory I at φ = 0, δ = `delta`, and over a δ
/// switch from 0 to 0.1 m at its first corner.
fn peaks(speed: f64, accel: f64) -> ([f64; 4], [f64; 4]) {
    let g = Geometry::table_i();
    let mass = MassProperties::table_i(&g);
    let corners = Trajectory::paper(PaperTrajectory::I, 0.0)
        .corners()
        .to_vec();
    let (mut effort, mut rate) = ([0.0f64; 4], [0.0f64; 4]);
    let mut take = |m: &Motion| {
        let d = inverse_dynamics(&g, &mass, WorkingMode::default(), m).expect("no singularity");
        for i in 0..3 {
            effort[i] = effort[i].max(d.torque[i].abs());
            rate[i] = rate[i].max(d.theta_rate[i].abs());
        }
        effort[3] = effort[3].max(d.force.abs());
        rate[3] = rate[3].max(m.delta_rate.abs());
    };
    let delta = 0.05;
    for k in 0..corners.len() {
        let (a, b) = (corners[k], corners[(k + 1) % corners.len()]);
        let e = b - a;
        let length = e.norm();
        let u = e / length;
        let total = trapezoid(0.0, length, speed, accel).3;
        for j in 0..=400 {
            let (s, ds, dds, _) = trapezoid(total * f64::from(j) / 400.0, length, speed, accel);
            let p = a + u * s;
            let mut m = Motion::at_rest(Pose::new(p.x, p.y, 0.0), delta);
            m.velocity = [u.x * ds, u.y * ds, 0.0];
            m.acceleration = [u.x * dds, u.y * dds, 0.0];
            take(&m);
        }
    }
    let total = trapezoid(0.0, 0.1, speed, accel).3;
    for j in 0..=400 {
        let (s, ds, dds, _) = trapezoid(total * f64::from(j) / 400.0, 0.1, speed, accel);
        let mut m = Motion::at_rest(Pose::new(corners[0].x, corners[0].y, 0.0), s);
        m.delta_rate = ds;
        m.delta_acceleration = dds;
        take(&m);
    }
    (effort, rate)
}

fn start(name: &str) -> f64 {
    let v = VARIABLES.iter().find(|v| v.name == name).expect(name);
    prrr::fmi::variables::start_as_f64(v.start).expect("a start value")
}

#[test]
fn the_default_drives_carry_trajectory_i_and_an_aggressive_profile_saturates_them() {
    let (effort, rate) = peaks(0.1, 0.5);
    eprintln!(
        "default profile: peak |tau| {:?} N.m, |f| {:.3} N",
        &effort[..3],
        effort[3]
    );
    eprintln!(
        "  peak |theta_dot| {:?} rad/s, |delta_dot| {:.3} m/s",
        &rate[..3],
        rate[3]
    );
    let linear = |name: &str| {
        LINEAR_AXIS
            .iter()
            .find(|(n, _)| *n == name)
            .map_or_else(|| start(name), |(_, x)| *x)
    };
    let rotary_limit = start("effort_limit");
    for i in 0..3 {
        assert!(
            effort[i] * 10.0 < rotary_limit && rate[i] * 2.0 < start("speed_limit"),
            "joint {}: {} N.m, {} rad/s",
            i + 1,
            effort[i],
            rate[i]
        );
    }
    assert!(effort[3] * 10.0 < linear("effort_limit") && rate[3] * 2.0 < linear("speed_limit"));
    // 5 m/s² and 0.5 m/s along the path: still within the speed limits, the efforts grow with
    // the acceleration; at 50 m/s² (the manipulator accepts up to 100) the rotary drives saturate.
    let (hard, hard_rate) = peaks(0.5, 50.0);
    eprintln!(
        "aggressive profile: peak |tau| {:?} N.m, |f| {:.3} N, rates {hard_rate:?}",
        &hard[..3],
        hard[3]
    );
    assert!(hard[..3].iter().any(|&t| t > rotary_limit), "{hard:?}");
}

//! The error budget of the co-simulated system against independent references: the
//! manipulator's robot loads against the library's inverse dynamics of the motion rebuilt from
//! its own sampled pose, the physical pose error against the Jacobian image of the true joint
//! errors (with backlash), its convergence to zero with ideal drives, and δ inside its error
//! band while the platform moves.

use crate::harness_common;
use std::sync::OnceLock;

use prrr::fmi::description::FmiVersion;
use prrr::harness::master::{simulate_system, Coupling, FmuCache, MasterOptions};
use prrr::harness::simulation::SimulationResult;
use prrr::harness::system::Port;
use prrr::harness::{Logging, Value};
use prrr::kinematics::dynamics::{inverse_dynamics, MassProperties, Motion};
use prrr::kinematics::{Geometry, Pose, PoseEvaluator, WorkingMode};
use prrr::planning::method::Method;
use prrr::system::fmus::FmuSet;
use prrr::system::robot::{recorded, robot_system, RobotOptions, Scenario, DDELTA, DTHETA, JOINTS};

fn fmus() -> &'static FmuSet {
    static FMUS: OnceLock<FmuSet> = OnceLock::new();
    FMUS.get_or_init(|| FmuSet::in_dir(harness_common::packaged(), FmiVersion::Fmi2))
}

fn column(r: &SimulationResult, name: &str) -> Vec<f64> {
    r.column(name).unwrap_or_else(|| panic!("no column {name}"))
}

/// One cycle of `options`, each drive's rotary (linear) axis given `extra` parameters last
/// (they override the scenario's), recording also each drive's `motor_position`.
fn run(options: &RobotOptions, extra: impl Fn(bool) -> Vec<(String, Value)>) -> SimulationResult {
    let mut cache = FmuCache::new();
    let mut system = robot_system(fmus(), &mut cache, options).unwrap();
    for joint in &JOINTS {
        let c = system
            .components
            .iter_mut()
            .find(|c| c.name == joint.drive)
            .unwrap();
        c.parameters.extend(extra(joint.linear));
    }
    let mut record = recorded();
    record.extend(JOINTS.iter().map(|j| Port::new(j.drive, "motor_position")));
    let master = MasterOptions {
        coupling: Coupling::Jacobi,
        record,
        no_input_derivatives: !options.input_derivatives,
        ..MasterOptions::default()
    };
    simulate_system(&system, &mut cache, &master, |_, _| {}).unwrap()
}

fn wrap(d: f64) -> f64 {
    d - std::f64::consts::TAU * (d / std::f64::consts::TAU).round()
}

/// Rows where the platform moves: not switching and the desired pose changed since the last row.
fn moving(r: &SimulationResult) -> Vec<usize> {
    let (x, y, s) = (
        column(r, "manipulator.x"),
        column(r, "manipulator.y"),
        column(r, "manipulator.switching"),
    );
    (1..x.len())
        .filter(|&k| s[k] == 0.0 && (x[k] != x[k - 1] || y[k] != y[k - 1]))
        .collect()
}

#[test]
fn in_the_default_demo_delta_stays_within_its_joint_error_while_the_platform_moves() {
    let r = run(&RobotOptions::new(Method::Gain), |_| Vec::new());
    let fe = column(&r, "drive_delta.following_error");
    let rows = moving(&r);
    assert!(
        rows.len() > r.times.len() / 3,
        "the platform moves most of the cycle"
    );
    let worst = rows.iter().map(|&k| fe[k].abs()).fold(0.0, f64::max);
    assert!(
        worst <= DDELTA,
        "δ following error {worst:e} m > Δδ while moving"
    );
    // The handshake waited, and no more than a few tens of ms per corner.
    let wait = column(&r, "manipulator.wait_time");
    let total = wait.last().unwrap();
    assert!(*total > 0.0 && *total < 0.1, "{total}");
}

#[test]
fn with_ideal_drives_the_physical_error_tends_to_zero() {
    // Ideal drives (no quantisation, no backlash, a stiff servo on a fine internal step) with
    // the setpoints held over the step: what is left is the lag of the sampled-and-held
    // setpoint, proportional to the step.
    let run_at = |step: f64, input_derivatives: bool| {
        let options = RobotOptions {
            step,
            input_derivatives,
            ..RobotOptions::with_scenario(Method::Gain, Scenario::Ideal)
        };
        let r = run(&options, |_| Vec::new());
        let phys = column(&r, "manipulator.dev_phys_xy");
        let bound = column(&r, "manipulator.err_xy");
        (
            phys.iter().copied().fold(0.0, f64::max),
            bound.iter().copied().fold(0.0, f64::max),
        )
    };
    let at = |step: f64| run_at(step, false);
    let (coarse, bound) = at(1e-3);
    let (fine, _) = at(2.5e-4);
    // Interpolated setpoints (the master's input derivatives, the default) remove that lag at
    // the coarse step already.
    let (interpolated, _) = run_at(1e-3, true);
    assert!(
        interpolated < coarse,
        "interpolated {interpolated} vs held {coarse}"
    );
    assert!(coarse <= 0.02 * bound, "{coarse} vs bound {bound}");
    assert!(
        fine <= 0.35 * coarse,
        "{fine} vs {coarse}: not converging with the step"
    );
    assert!(fine > 0.0);
}

#[test]
fn backlash_adds_the_pose_error_the_jacobian_predicts() {
    let geometry = Geometry::table_i();
    let mut worst = Vec::new();
    for counts in [0.0, 2.0, 4.0] {
        let b = |linear: bool| counts * if linear { DDELTA } else { DTHETA };
        let r = run(
            &RobotOptions::with_scenario(Method::Gain, Scenario::Ideal),
            |linear| vec![("backlash".to_string(), Value::Real(b(linear)))],
        );
        let col = |n: &str| column(&r, n);
        let (x, y, phi) = (
            col("manipulator.x"),
            col("manipulator.y"),
            col("manipulator.phi"),
        );
        let dev = [
            col("manipulator.dev_phys_x"),
            col("manipulator.dev_phys_y"),
            col("manipulator.dev_phys_phi"),
        ];
        let truth: Vec<Vec<f64>> = JOINTS
            .iter()
            .map(|j| col(&format!("{}.position", j.drive)))
            .collect();
        let motor: Vec<Vec<f64>> = JOINTS
            .iter()
            .map(|j| col(&format!("{}.motor_position", j.drive)))
            .collect();
        let setpoint: Vec<Vec<f64>> = JOINTS
            .iter()
            .map(|j| col(&format!("manipulator.{}", j.setpoint)))
            .collect();
        // The play is traversed: the joint sits up to b/2 from the motor, and gets there.
        for (k, joint) in JOINTS.iter().enumerate() {
            let gap = truth[k]
                .iter()
                .zip(&motor[k])
                .map(|(t, m)| wrap(t - m).abs())
                .fold(0.0, f64::max);
            assert!(
                gap <= 0.5 * b(joint.linear) + 1e-12,
                "{}: {gap}",
                joint.drive
            );
            if counts > 0.0 && !joint.linear {
                assert!(gap >= 0.45 * b(joint.linear), "{}: {gap}", joint.drive);
            }
        }
        // Pointwise: the physical pose error is J (q_true − q_cmd) to first order.
        let mut largest: f64 = 0.0;
        for i in (0..r.times.len()).step_by(20) {
            let pose = Pose::new(x[i], y[i], phi[i]);
            let (_, jac, _) = PoseEvaluator::new(&geometry, &pose, WorkingMode::default())
                .unwrap()
                .jacobians(setpoint[3][i])
                .unwrap();
            let dq: [f64; 4] = std::array::from_fn(|k| {
                let d = truth[k][i] - setpoint[k][i];
                if JOINTS[k].linear {
                    d
                } else {
                    wrap(d)
                }
            });
            let predicted = jac.j * nalgebra::Vector4::from(dq);
            let norm_q = dq[..3]
                .iter()
                .fold(dq[3].abs() / 0.6, |m, v| m.max(v.abs()));
            for a in 0..3 {
                // Second-order remainder: of the order of a link length times |Δq|².
                let tolerance = 0.6 * 10.0 * norm_q * norm_q * jac.j.abs().max() + 1e-10;
                assert!(
                    (dev[a][i] - predicted[a]).abs() <= tolerance,
                    "backlash {counts} counts, t = {}: axis {a}: {} vs J dq {}",
                    r.times[i],
                    dev[a][i],
                    predicted[a]
                );
            }
            largest = largest.max(dev[0][i].hypot(dev[1][i]));
        }
        worst.push(largest);
    }
    // It grows with the play.
    assert!(
        worst[0] < worst[1] && worst[1] < worst[2],
        "largest physical error per backlash: {worst:?}"
    );
    assert!(worst[2] > 5.0 * worst[0], "{worst:?}");
}

#[test]
fn the_manipulators_loads_are_the_inverse_dynamics_of_its_commanded_motion() {
    let mut cache = FmuCache::new();
    let fmu = cache.open(&fmus().manipulator).unwrap();
    let mut m = fmu.instantiate("loads", Logging::Off).unwrap();
    m.setup_experiment(0.0, None, None).unwrap();
    m.enter_initialization_mode().unwrap();
    m.exit_initialization_mode().unwrap();
    let names = ["x", "y", "phi", "delta", "tau1", "tau2", "tau3", "f_delta"];
    let h = 1e-3;
    let steps = (m.get_real_by_name("cycle_time").unwrap() / h) as usize;
    let mut rows: Vec<[f64; 8]> = Vec::with_capacity(steps);
    for k in 0..steps {
        let mut row = [0.0; 8];
        for (v, n) in row.iter_mut().zip(names) {
            *v = m.get_real_by_name(n).unwrap();
        }
        rows.push(row);
        m.do_step(k as f64 * h, h).unwrap();
    }
    // The reference: the pose and δ as sampled, differentiated where the motion is quadratic
    // over [t − 2h, t + 2h] (then central differences are exact up to rounding).
    let geometry = Geometry::table_i();
    let mass = MassProperties::table_i(&geometry);
    let (mut compared, mut largest) = (0, 0.0f64);
    for k in 2..rows.len() - 2 {
        let second =
            |j: usize, c: usize| (rows[j + 1][c] - 2.0 * rows[j][c] + rows[j - 1][c]) / (h * h);
        let quadratic = (0..4).all(|c| {
            let a = [second(k - 1, c), second(k, c), second(k + 1, c)];
            (a[0] - a[1]).abs() <= 1e-4 && (a[2] - a[1]).abs() <= 1e-4
        });
        if !quadratic {
            continue;
        }
        let rate = |c: usize| (rows[k + 1][c] - rows[k - 1][c]) / (2.0 * h);
        let motion = Motion {
            pose: Pose::new(rows[k][0], rows[k][1], rows[k][2]),
            velocity: [rate(0), rate(1), rate(2)],
            acceleration: [second(k, 0), second(k, 1), second(k, 2)],
            delta: rows[k][3],
            delta_rate: rate(3),
            delta_acceleration: second(k, 3),
        };
        let d = inverse_dynamics(&geometry, &mass, WorkingMode::default(), &motion).unwrap();
        let expected = [d.torque[0], d.torque[1], d.torque[2], d.force];
        for (c, e) in expected.iter().enumerate() {
            let got = rows[k][4 + c];
            // Rounding of the second differences: 1e-16 · 0.5 m / h² ≈ 5e-11 m/s².
            assert!(
                (got - e).abs() <= 1e-6 * e.abs().max(1.0),
                "t = {}: {} = {got} vs {e}",
                k as f64 * h,
                names[4 + c]
            );
            largest = largest.max(e.abs());
        }
        compared += 1;
    }
    assert!(compared > steps / 2, "{compared} of {steps}");
    assert!(largest > 0.1, "the motion loads the drives: {largest}");
}

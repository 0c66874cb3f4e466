//! The manipulator's output derivatives through the FMI 2 and FMI 3 C ABI
//! (`fmi2GetRealOutputDerivatives`, `fmi3GetOutputDerivatives`): in trajectory mode order 1 is
//! the rate outputs and order 2 the accelerations of the motion profile, both checked against
//! finite differences of the outputs themselves; refusals name the function and the variable.

use crate::abi::fmi2::*;
use crate::abi::fmi3::*;
use crate::common::*;
use prrr::models::manipulator::variables::vr;

const H: f64 = 1e-3;

fn derivatives(fmu: &Fmu2, vrs: &[u32], orders: &[i32]) -> (u32, Vec<f64>) {
    let mut out = vec![f64::NAN; vrs.len()];
    // SAFETY (test): arrays of vrs.len() elements.
    let status = unsafe {
        fmi2GetRealOutputDerivatives(
            fmu.c,
            vrs.as_ptr(),
            vrs.len(),
            orders.as_ptr(),
            out.as_mut_ptr(),
        )
    };
    (status, out)
}

/// The joint outputs (θ1..3, δ) and their rates.
fn joints() -> [(u32, u32); 4] {
    [
        (vr::THETA[0].vr(), vr::THETA_DOT[0].vr()),
        (vr::THETA[1].vr(), vr::THETA_DOT[1].vr()),
        (vr::THETA[2].vr(), vr::THETA_DOT[2].vr()),
        (vr::DELTA.vr(), vr::DELTA_DOT.vr()),
    ]
}

/// Angle difference taken across the (−π, π] wrap of the reported setpoints.
fn wrapped(d: f64) -> f64 {
    d - std::f64::consts::TAU * (d / std::f64::consts::TAU).round()
}

/// One cycle of the built-in trajectory: at every communication point order 1 of each joint
/// equals its rate output bit for bit and order 1 of the rate equals order 2 of the joint; away
/// from the profile's phase boundaries (where the acceleration jumps) the central differences
/// of the outputs over ±h agree with orders 1 and 2; δ's acceleration is that of the
/// trapezoidal move (0 or ±delta_acceleration).
#[test]
fn trajectory_mode_derivatives_are_the_motion_profile_and_match_finite_differences() {
    let fmu = Fmu2::of(manipulator(), "output_derivatives_trajectory", None);
    fmu.init(0.0, None);
    let a_delta = fmu.real(vr::DELTA_ACCELERATION.vr());
    let period = fmu.real(vr::CYCLE_TIME.vr());
    let n = (period / H).round() as usize;
    let (mut values, mut d1, mut d2) = (Vec::new(), Vec::new(), Vec::new());
    for k in 0..=n {
        if k > 0 {
            assert_eq!(fmu.step((k - 1) as f64 * H, H), OK, "{:?}", fmu.errors());
        }
        let mut row = [[0.0; 4]; 3];
        for (j, (q, rate)) in joints().into_iter().enumerate() {
            let (s, d) = derivatives(&fmu, &[q, q, rate], &[1, 2, 1]);
            assert_eq!(s, OK, "{:?}", fmu.errors());
            assert_eq!(
                d[0].to_bits(),
                fmu.real(rate).to_bits(),
                "order 1 = the rate"
            );
            assert_eq!(d[1].to_bits(), d[2].to_bits(), "d(rate)/dt = order 2");
            row[0][j] = fmu.real(q);
            row[1][j] = d[0];
            row[2][j] = d[1];
        }
        values.push(row[0]);
        d1.push(row[1]);
        d2.push(row[2]);
        let a = d2[k][3];
        assert!(
            a == 0.0 || (a.abs() - a_delta).abs() <= 1e-12 * a_delta,
            "t = {}: delta'' = {a}, not 0 or ±{a_delta}",
            k as f64 * H
        );
    }
    let (mut checked, mut largest_acceleration) = (0, 0.0f64);
    for k in 1..n {
        for j in 0..4 {
            let jump = (d2[k + 1][j] - d2[k - 1][j]).abs();
            // A phase boundary within ±h: the second difference mixes two accelerations.
            if jump > 1e-3 * (1.0 + d2[k][j].abs()) {
                continue;
            }
            let diff = |a: f64, b: f64| if j < 3 { wrapped(a - b) } else { a - b };
            let fd1 = diff(values[k + 1][j], values[k - 1][j]) / (2.0 * H);
            let fd2 = (diff(values[k + 1][j], values[k][j]) - diff(values[k][j], values[k - 1][j]))
                / (H * H);
            let scale1 = 1e-3 * (1e-3 + d1[k][j].abs());
            assert!(
                (fd1 - d1[k][j]).abs() <= scale1,
                "joint {j} at t = {}: central difference {fd1} vs order 1 {}",
                k as f64 * H,
                d1[k][j]
            );
            assert!(
                (fd2 - d2[k][j]).abs() <= 2e-2 * (1e-2 + d2[k][j].abs()),
                "joint {j} at t = {}: second difference {fd2} vs order 2 {}",
                k as f64 * H,
                d2[k][j]
            );
            largest_acceleration = largest_acceleration.max(d2[k][j].abs());
            checked += 1;
        }
    }
    assert!(
        checked > 3 * n,
        "only {checked} points away from the phase boundaries"
    );
    assert!(
        largest_acceleration > 0.1,
        "the cycle accelerates the joints: {largest_acceleration}"
    );
}

/// Orders the output does not declare, variables that are no such output, and calls before
/// step mode fail with Error naming the function and the variable (each on an instance of its
/// own: an Error ends its simulation).
#[test]
fn undeclared_orders_and_variables_are_refused_by_name() {
    let theta1 = vr::THETA[0].vr();
    let cases: [(&str, u32, i32, &str); 5] = [
        (
            "order3",
            theta1,
            3,
            "`theta1` provides output derivatives of order 1..=2 only, not 3",
        ),
        ("order0", theta1, 0, "not 0"),
        (
            "rate2",
            vr::THETA_DOT[0].vr(),
            2,
            "`theta1_dot` provides output derivatives of order 1..=1 only, not 2",
        ),
        (
            "input",
            vr::X_REF.vr(),
            1,
            "`x_ref` provides output derivatives of order 1..=0",
        ),
        (
            "bound",
            vr::ERR_X.vr(),
            1,
            "`err_x` provides output derivatives of order 1..=0",
        ),
    ];
    for (name, v, order, why) in cases {
        let fmu = Fmu2::of(manipulator(), &format!("output_derivatives_{name}"), None);
        fmu.init(0.0, None);
        let (s, _) = derivatives(&fmu, &[v], &[order]);
        assert_eq!(s, ERROR, "{name}");
        assert!(
            fmu.errors()
                .iter()
                .any(|m| m.contains("fmi2GetRealOutputDerivatives") && m.contains(why)),
            "{name}: {:?}",
            fmu.errors()
        );
    }
    let unknown = Fmu2::of(manipulator(), "output_derivatives_unknown_vr", None);
    unknown.init(0.0, None);
    assert_eq!(derivatives(&unknown, &[999_999], &[1]).0, ERROR);
    // Initialization mode is not step mode.
    let early = Fmu2::of(manipulator(), "output_derivatives_initialization", None);
    unsafe {
        assert_eq!(fmi2SetupExperiment(early.c, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!(fmi2EnterInitializationMode(early.c), OK);
    }
    assert_eq!(derivatives(&early, &[theta1], &[1]).0, ERROR);
    assert!(
        early
            .errors()
            .iter()
            .any(|m| m.contains("fmi2GetRealOutputDerivatives")),
        "{:?}",
        early.errors()
    );
}

/// FMI 3 `fmi3GetOutputDerivatives` gives the same values as FMI 2 at the same point, and
/// checks nValues.
#[test]
fn fmi3_gives_the_same_output_derivatives() {
    let two = Fmu2::of(manipulator(), "output_derivatives_fmi3_reference", None);
    two.init(0.0, None);
    let three = Fmu3::of(manipulator(), None);
    three.init(0.0, None);
    for k in 0..200 {
        assert_eq!(two.step(k as f64 * H, H), OK);
        assert_eq!(three.step(k as f64 * H, H), OK);
    }
    let vrs: Vec<u32> = joints().iter().flat_map(|&(q, r)| [q, q, r]).collect();
    let orders: Vec<i32> = joints().iter().flat_map(|_| [1, 2, 1]).collect();
    let (s, expected) = derivatives(&two, &vrs, &orders);
    assert_eq!(s, OK);
    let mut got = vec![f64::NAN; vrs.len()];
    // SAFETY (test): arrays of vrs.len() elements.
    let s = unsafe {
        fmi3GetOutputDerivatives(
            three.inst,
            vrs.as_ptr(),
            vrs.len(),
            orders.as_ptr(),
            got.as_mut_ptr(),
            got.len(),
        )
    };
    assert_eq!(s, OK);
    for (a, b) in expected.iter().zip(&got) {
        assert_eq!(a.to_bits(), b.to_bits());
    }
    // SAFETY (test): nValues larger than the array is never read past (refused first).
    let s = unsafe {
        fmi3GetOutputDerivatives(
            three.inst,
            vrs.as_ptr(),
            1,
            orders.as_ptr(),
            got.as_mut_ptr(),
            2,
        )
    };
    assert_eq!(s, ERROR);
}

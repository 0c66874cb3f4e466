//! Random FMI call sequences on the manipulator, both ABIs called directly: random order, NULL
//! pointers, unknown value references, NaN/Inf, h ≤ 0, out-of-range parameters, unreachable poses,
//! invalid trajectories and corrupted states. No call may panic (the layer turns a panic into
//! Fatal, so no call may return Fatal), and every call that does not return OK has logged a
//! Warning or Error.

use std::ptr::null;

use crate::abi::fmi2::*;
use crate::abi::fmi3::*;
use crate::common::fuzz::{fmi2_call, fmi3_call, Target};
use crate::common::*;
use prrr::models::manipulator::variables::vr;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const VRS: [u32; 36] = [
    0,
    vr::X_REF.vr(),
    vr::Y_REF.vr(),
    vr::PHI_REF.vr(),
    vr::DELTA_CMD.vr(),
    vr::TARGET_X.vr(),
    vr::SWITCH_REQUEST.vr(),
    vr::THETA_MEAS[0].vr(),
    vr::DELTA_MEAS.vr(),
    vr::THETA[0].vr(),
    vr::DELTA.vr(),
    vr::KAPPA.vr(),
    vr::REACHABLE.vr(),
    vr::SEGMENT.vr(),
    vr::SWITCHING.vr(),
    vr::X_ACT.vr(),
    vr::DEV_XY.vr(),
    vr::OPERATING_MODE.vr(),
    vr::CRITERION.vr(),
    vr::DELTA_SOURCE.vr(),
    vr::DELTA_HOLD.vr(),
    vr::USE_MEASURED.vr(),
    vr::COMPUTE_NONLINEAR.vr(),
    vr::MODE[0].vr(),
    vr::DTHETA[0].vr(),
    vr::LINKS[0].vr(),
    vr::DELTA_MAX.vr(),
    vr::N_CORNERS.vr(),
    vr::CORNERS[2].vr(),
    vr::SPEED.vr(),
    vr::SAMPLES_PER_SIDE.vr(),
    vr::PATTERN_DELTA[0].vr(),
    vr::CYCLE_TIME.vr(),
    vr::PATTERN_FEASIBLE.vr(),
    999,
    u32::MAX,
];

/// Poses in and far outside the workspace, bad parameters, NaN and infinities.
fn real(rng: &mut ChaCha8Rng) -> f64 {
    match rng.random_range(0..12) {
        0 => f64::NAN,
        1 => f64::NEG_INFINITY,
        2 => 5.0,
        3 => -1e300,
        4 => 0.0,
        5 => 0.555, // corner1_x: with corner2_x, a side of zero length
        6 | 7 => rng.random_range(-0.6..0.6),
        _ => rng.random_range(0.2..0.9),
    }
}

/// Modes, criteria, sources, signs and counts, in and out of their ranges (small sample counts
/// keep re-planning cheap).
fn int(rng: &mut ChaCha8Rng) -> i32 {
    match rng.random_range(0..10) {
        0 => 9,
        1 => i32::MIN,
        _ => rng.random_range(-2..4),
    }
}

const MANIPULATOR: Target = Target {
    vrs: &VRS,
    known: vr::X_REF.vr(),
    real,
    int,
};

#[test]
fn fmi3_random_calls_never_panic_and_every_refusal_is_logged() {
    let mut rng = ChaCha8Rng::seed_from_u64(0x3a);
    let (mut calls, mut refused, mut warnings) = (0, 0, 0);
    for _ in 0..60 {
        let fmu = Fmu3::of(manipulator(), None);
        // SAFETY (test): valid instance.
        unsafe { fmi3SetDebugLogging(fmu.inst, false, 0, null()) };
        let (mut states, mut blob) = (Vec::new(), Vec::new());
        for _ in 0..5_000 {
            let before = fmu.error_count();
            let status = fmi3_call(&fmu, &MANIPULATOR, &mut rng, &mut states, &mut blob);
            calls += 1;
            assert!(status < FATAL, "status {status}: {:?}", fmu.messages());
            if status != OK {
                refused += 1;
                warnings += usize::from(status == WARNING);
                assert!(
                    fmu.error_count() > before,
                    "status {status} without a logged message; last: {:?}",
                    fmu.messages().last()
                );
            }
            fmu.log.lock().unwrap().clear();
        }
    }
    assert!(calls >= 100_000);
    assert!(refused > calls / 10, "{refused} of {calls} refused");
    assert!(warnings > 0, "model warnings are exercised");
}

#[test]
fn fmi2_random_calls_never_panic_and_every_refusal_is_logged() {
    let mut rng = ChaCha8Rng::seed_from_u64(0x2a);
    let (mut refused, mut warnings) = (0, 0);
    for run in 0..10 {
        let fmu = Fmu2::of(manipulator(), &format!("fuzz_manipulator_{run}"), None);
        // SAFETY (test): valid instance.
        unsafe { fmi2SetDebugLogging(fmu.c, 0, 0, null()) };
        for _ in 0..10_000 {
            let before = fmi2_problem_count(&fmu.name);
            let status = fmi2_call(&fmu, &MANIPULATOR, &mut rng);
            assert!(status < FATAL, "status {status}: {:?}", fmu.errors().last());
            if status != OK {
                refused += 1;
                warnings += usize::from(status == WARNING);
                assert!(
                    fmi2_problem_count(&fmu.name) > before,
                    "status {status} without a logged message"
                );
            }
        }
    }
    assert!(refused > 10_000, "{refused} refused");
    assert!(warnings > 0, "model warnings are exercised");
}

/// Sets a desired pose (follow mode) and steps from `t`; returns the step's status.
fn fmi2_pose_step(fmu: &Fmu2, x: f64, y: f64, t: f64) -> u32 {
    assert_eq!(fmu.set_real(vr::X_REF.vr(), x), OK);
    assert_eq!(fmu.set_real(vr::Y_REF.vr(), y), OK);
    fmu.step(t, 1e-3)
}

#[test]
fn an_unreachable_pose_makes_the_step_return_warning_once_per_episode() {
    let fmu = Fmu2::of(manipulator(), "unreachable_status", None);
    // SAFETY (test): valid instance and pointers.
    assert_eq!(
        unsafe { fmi2SetInteger(fmu.c, &vr::OPERATING_MODE.vr(), 1, &1) },
        OK
    );
    fmu.init(0.0, None);
    assert_eq!(fmi2_pose_step(&fmu, 0.4, 0.6, 0.0), OK);
    let before = fmu.errors().len();
    assert_eq!(fmi2_pose_step(&fmu, 5.0, 5.0, 1e-3), WARNING);
    let logged = fmu.errors();
    assert_eq!(logged.len(), before + 1);
    assert!(logged[before].contains("holding the last valid setpoints"));
    assert_eq!(fmi2_pose_step(&fmu, 5.0, 5.0, 2e-3), OK, "not repeated");
    assert_eq!(fmi2_pose_step(&fmu, 0.4, 0.6, 3e-3), OK);
    assert_eq!(
        fmi2_pose_step(&fmu, 5.0, 5.0, 4e-3),
        WARNING,
        "a new episode"
    );

    let fmu = Fmu3::of(manipulator(), None);
    assert_eq!(
        unsafe { fmi3SetInt32(fmu.inst, &vr::OPERATING_MODE.vr(), 1, &1, 1) },
        OK
    );
    fmu.init(0.0, None);
    let step = |x: f64, t: f64| {
        assert_eq!(fmu.set(vr::X_REF.vr(), x), OK);
        fmu.step(t, 1e-3)
    };
    assert_eq!(step(0.4, 0.0), OK);
    assert_eq!(step(5.0, 1e-3), WARNING);
    assert_eq!(fmu.error_count(), 1, "{:?}", fmu.messages());
    assert_eq!(step(5.0, 2e-3), OK);
}

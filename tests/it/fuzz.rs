//! Random FMI call sequences (random order, NULL pointers, unknown value references, NaN/Inf,
//! h ≤ 0, foreign and corrupted FMU states): no crash, and every refused call (status other than
//! OK) leaves a Warning/Error message in the instance's log. A NULL instance handle is the one
//! refusal that cannot be logged (there is no logger without an instance).

use std::ptr::{null, null_mut};

use crate::abi::fmi2::*;
use crate::abi::fmi3::*;
use crate::common::fuzz::{any_real, fmi2_call, fmi3_call, Target};
use crate::common::*;
use prrr::models::drive::vr;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const VRS: [u32; 10] = [
    0,
    vr::POSITION_REF.vr(),
    vr::POSITION.vr(),
    vr::INERTIA.vr(),
    vr::POSITION_GAIN.vr(),
    vr::AXIS_KIND.vr(),
    vr::SATURATED.vr(),
    vr::ENCODER_QUANTUM.vr(),
    999,
    u32::MAX,
];

const DRIVE: Target = Target {
    vrs: &VRS,
    known: vr::POSITION_REF.vr(),
    real: any_real,
    int: |rng| rng.random_range(-2..3),
};

#[test]
fn fmi3_random_calls_never_crash_and_every_refusal_is_logged() {
    let mut rng = ChaCha8Rng::seed_from_u64(0x5eed);
    let mut calls = 0;
    let mut refused = 0;
    for _ in 0..20 {
        let fmu = Fmu3::new();
        // SAFETY (test): valid instance.
        unsafe { fmi3SetDebugLogging(fmu.inst, false, 0, null()) };
        let (mut states, mut blob) = (Vec::new(), Vec::new());
        for _ in 0..5_000 {
            let before = fmu.error_count();
            let status = fmi3_call(&fmu, &DRIVE, &mut rng, &mut states, &mut blob);
            calls += 1;
            assert!(status <= FATAL);
            if status != OK {
                refused += 1;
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
    assert!(
        refused > calls / 10,
        "the fuzzer exercises refusals ({refused} of {calls})"
    );
    // A NULL instance is refused without a crash.
    assert_eq!(
        unsafe {
            fmi3DoStep(
                null_mut(),
                0.0,
                1e-3,
                true,
                null_mut(),
                null_mut(),
                null_mut(),
                null_mut(),
            )
        },
        ERROR
    );
}

#[test]
fn fmi2_random_calls_never_crash_and_every_refusal_is_logged() {
    let mut rng = ChaCha8Rng::seed_from_u64(0xf2);
    let fmu = Fmu2::new("fuzz_fmi2");
    // SAFETY (test): valid instance.
    unsafe { fmi2SetDebugLogging(fmu.c, 0, 0, null()) };
    let mut refused = 0;
    for _ in 0..20_000 {
        let before = fmi2_problem_count(&fmu.name);
        let status = fmi2_call(&fmu, &DRIVE, &mut rng);
        if status != OK {
            refused += 1;
            assert!(
                fmi2_problem_count(&fmu.name) > before,
                "status {status} without a logged message"
            );
        }
    }
    assert!(refused > 1000);
}

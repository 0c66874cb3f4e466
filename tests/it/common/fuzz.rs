//! Random FMI calls for the fuzz tests of every model: random order, NULL pointers, unknown value
//! references, NaN/Inf, h ≤ 0, foreign and corrupted FMU states. A [`Target`] says which value
//! references and values to draw from; the callers check that nothing crashes and that every
//! refused call is logged.

use std::ffi::c_void;
use std::ptr::{null, null_mut};

use crate::abi::fmi2::*;
use crate::abi::fmi3::*;
use rand::Rng;
use rand_chacha::ChaCha8Rng;

use super::{cstring, Fmu2, Fmu3, OK};

/// What to fuzz a model with.
pub struct Target {
    /// Value references drawn at random: variables of every type and causality, and unknown ones.
    pub vrs: &'static [u32],
    /// The known of directional-derivative calls (an input of the model).
    pub known: u32,
    /// A random Float64 value: ordinary, out of range, NaN, ±Inf.
    pub real: fn(&mut ChaCha8Rng) -> f64,
    /// A random Int32 value.
    pub int: fn(&mut ChaCha8Rng) -> i32,
}

/// A value for any Float64: mostly small, sometimes NaN, Inf or huge.
pub fn any_real(rng: &mut ChaCha8Rng) -> f64 {
    match rng.random_range(0..8) {
        0 => f64::NAN,
        1 => f64::INFINITY,
        2 => -1e300,
        3 => 0.0,
        _ => rng.random_range(-2.0..2.0),
    }
}

/// A communication step size: mostly valid, sometimes 0, negative or NaN.
pub fn step_size(rng: &mut ChaCha8Rng) -> f64 {
    match rng.random_range(0..10) {
        0 => 0.0,
        1 => -1e-3,
        2 => f64::NAN,
        _ => rng.random_range(1e-4..2e-3),
    }
}

/// The instance's time, read without disturbing the log when the read is refused.
pub fn fmi3_time_or_zero(fmu: &Fmu3) -> f64 {
    let mut t = 0.0;
    let before = fmu.log.lock().unwrap().len();
    // SAFETY (test): valid pointers for one value.
    if unsafe { fmi3GetFloat64(fmu.inst, &0, 1, &mut t, 1) } != OK {
        fmu.log.lock().unwrap().truncate(before);
        return 0.0;
    }
    t
}

/// One random FMI 3 call; returns its status. `states` are the live FMU states of the instance,
/// `blob` the last serialized one.
pub fn fmi3_call(
    fmu: &Fmu3,
    target: &Target,
    rng: &mut ChaCha8Rng,
    states: &mut Vec<*mut c_void>,
    blob: &mut Vec<u8>,
) -> u32 {
    let i = fmu.inst;
    let vr = target.vrs[rng.random_range(0..target.vrs.len())];
    let n = rng.random_range(0..3usize);
    let vrs = [vr; 2];
    let null_vr = rng.random_bool(0.1);
    let p_vr = if null_vr { null() } else { vrs.as_ptr() };
    let mut f = [0.0f64; 2];
    let (mut e, mut t, mut r, mut last) = (false, false, false, 0.0);
    // SAFETY (test): every pointer is either valid for `n` elements or deliberately NULL.
    unsafe {
        match rng.random_range(0..22) {
            0 => fmi3EnterInitializationMode(
                i,
                false,
                0.0,
                if rng.random_bool(0.9) { 0.0 } else { f64::NAN },
                rng.random_bool(0.3),
                1.0,
            ),
            1 => fmi3ExitInitializationMode(i),
            2 => fmi3Terminate(i),
            3 => fmi3Reset(i),
            4 => fmi3GetFloat64(
                i,
                p_vr,
                n,
                f.as_mut_ptr(),
                if rng.random_bool(0.9) { n } else { n + 1 },
            ),
            5 | 6 => {
                let x = [(target.real)(rng); 2];
                fmi3SetFloat64(
                    i,
                    p_vr,
                    n,
                    if rng.random_bool(0.1) {
                        null()
                    } else {
                        x.as_ptr()
                    },
                    n,
                )
            }
            7 => {
                let mut k = [0i32; 2];
                fmi3GetInt32(i, p_vr, n, k.as_mut_ptr(), n)
            }
            8 => {
                let k = [(target.int)(rng); 2];
                fmi3SetInt32(i, p_vr, n, k.as_ptr(), n)
            }
            9 => {
                let b = [rng.random_bool(0.5); 2];
                fmi3SetBoolean(i, p_vr, n, b.as_ptr(), n)
            }
            10..=12 => {
                let now = fmi3_time_or_zero(fmu);
                let t0 = if rng.random_bool(0.9) { now } else { now + 0.5 };
                fmi3DoStep(
                    i,
                    t0,
                    step_size(rng),
                    true,
                    &mut e,
                    if rng.random_bool(0.05) {
                        null_mut()
                    } else {
                        &mut t
                    },
                    &mut r,
                    &mut last,
                )
            }
            13 => {
                let mut s = null_mut();
                let status = fmi3GetFMUState(
                    i,
                    if rng.random_bool(0.05) {
                        null_mut()
                    } else {
                        &mut s
                    },
                );
                if !s.is_null() {
                    states.push(s);
                }
                status
            }
            14 => {
                let s = if states.is_empty() || rng.random_bool(0.1) {
                    0x1234 as *mut _
                } else {
                    states[rng.random_range(0..states.len())]
                };
                fmi3SetFMUState(i, s)
            }
            15 => {
                if states.is_empty() {
                    fmi3FreeFMUState(i, null_mut())
                } else {
                    let k = rng.random_range(0..states.len());
                    let mut s = states.swap_remove(k);
                    fmi3FreeFMUState(i, &mut s)
                }
            }
            16 => {
                if let Some(&s) = states.last() {
                    let mut size = 0;
                    let status = fmi3SerializedFMUStateSize(i, s, &mut size);
                    if status == OK {
                        blob.resize(size, 0);
                        let st = fmi3SerializeFMUState(i, s, blob.as_mut_ptr(), size);
                        if st != OK {
                            return st;
                        }
                    }
                    status
                } else {
                    fmi3SerializedFMUStateSize(i, null_mut(), null_mut())
                }
            }
            17 => {
                let mut copy = blob.clone();
                if !copy.is_empty() && rng.random_bool(0.5) {
                    let k = rng.random_range(0..copy.len());
                    copy[k] ^= 1 << rng.random_range(0..8);
                }
                let mut s = null_mut();
                let status = fmi3DeserializeFMUState(
                    i,
                    if rng.random_bool(0.05) {
                        null()
                    } else {
                        copy.as_ptr()
                    },
                    copy.len(),
                    &mut s,
                );
                if !s.is_null() {
                    states.push(s);
                }
                status
            }
            18 => {
                let seed = [(target.real)(rng); 2];
                fmi3GetDirectionalDerivative(
                    i,
                    p_vr,
                    n,
                    [target.known; 2].as_ptr(),
                    n,
                    seed.as_ptr(),
                    n,
                    f.as_mut_ptr(),
                    n,
                )
            }
            19 => {
                let names = [cstring("logEvents"), cstring("bogus")];
                let p = [names[rng.random_range(0..2)].as_ptr()];
                fmi3SetDebugLogging(i, rng.random_bool(0.5), rng.random_range(0..2), p.as_ptr())
            }
            20 => fmi3SetTime(i, 0.0),
            _ => {
                let mut s: *const std::ffi::c_char = null();
                fmi3GetString(i, p_vr, n, &mut s, n)
            }
        }
    }
}

/// One random FMI 2 call; returns its status.
pub fn fmi2_call(fmu: &Fmu2, target: &Target, rng: &mut ChaCha8Rng) -> u32 {
    let vr = target.vrs[rng.random_range(0..target.vrs.len())];
    let n = rng.random_range(0..3usize);
    let vrs = [vr; 2];
    let p_vr = if rng.random_bool(0.1) {
        null()
    } else {
        vrs.as_ptr()
    };
    let mut f = [0.0; 2];
    let mut k = [0; 2];
    let mut t = 0.0;
    // SAFETY (test): every pointer is valid for `n` elements or deliberately NULL.
    unsafe {
        match rng.random_range(0..13) {
            0 => fmi2SetupExperiment(fmu.c, 0, 0.0, 0.0, 0, 0.0),
            1 => fmi2EnterInitializationMode(fmu.c),
            2 => fmi2ExitInitializationMode(fmu.c),
            3 => fmi2Reset(fmu.c),
            4 => fmi2GetReal(fmu.c, p_vr, n, f.as_mut_ptr()),
            5 => fmi2SetReal(fmu.c, p_vr, n, [(target.real)(rng); 2].as_ptr()),
            6 | 7 => {
                let ok = fmi2GetRealStatus(
                    fmu.c,
                    fmi_sys::fmi2::fmi2StatusKind_fmi2LastSuccessfulTime,
                    &mut t,
                ) == OK;
                let t0 = if ok && rng.random_bool(0.9) { t } else { 0.25 };
                fmi2DoStep(fmu.c, t0, step_size(rng), 1)
            }
            8 => fmi2GetInteger(fmu.c, p_vr, n, k.as_mut_ptr()),
            9 => fmi2SetInteger(fmu.c, p_vr, n, [(target.int)(rng); 2].as_ptr()),
            10 => fmi2SetBoolean(fmu.c, p_vr, n, [rng.random_range(0..2); 2].as_ptr()),
            11 => fmi2GetDirectionalDerivative(
                fmu.c,
                p_vr,
                n,
                [target.known; 2].as_ptr(),
                n,
                [(target.real)(rng); 2].as_ptr(),
                f.as_mut_ptr(),
            ),
            _ => fmi2Terminate(fmu.c),
        }
    }
}

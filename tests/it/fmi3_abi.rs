//! The FMI 3.0 C ABI called directly: lifecycle, call-order guard, argument checks, derivatives,
//! dependencies, resources, re-entrancy, handles. The FMU-state round trip through the C ABI
//! is in `tiny_model.rs`, instances in parallel threads in `manipulator_fmu.rs` (docs/mutants.md,
//! "Fewer copies of the same test").

use crate::abi::fmi3::*;
use crate::common::*;
use prrr::models::drive::vr;

fn contains(messages: &[String], needle: &str) -> bool {
    messages.iter().any(|m| m.contains(needle))
}

#[test]
fn lifecycle_and_instance_environment() {
    let fmu = Fmu3::new();
    fmu.init(0.0, Some(1.0));
    assert_eq!(fmu.set(vr::POSITION_REF.vr(), -0.4), OK);
    let h = 1e-3;
    for i in 0..1000 {
        assert_eq!(fmu.step(i as f64 * h, h), OK, "{:?}", fmu.messages());
    }
    assert!((fmu.get(0) - 1.0).abs() < 1e-12);
    // Settling is drive_physics' job; here: the setpoint reached the model through the ABI.
    assert!(fmu.get(vr::POSITION.vr()) < 0.0);
    let (mut count, mut saturated) = (0, true);
    assert_eq!(
        unsafe { fmi3GetInt32(fmu.inst, &vr::ENCODER_COUNT.vr(), 1, &mut count, 1) },
        OK
    );
    assert_eq!(
        unsafe { fmi3GetBoolean(fmu.inst, &vr::SATURATED.vr(), 1, &mut saturated, 1) },
        OK
    );
    assert!(!saturated);
    // Messages arrived through the environment pointer we passed, with declared categories.
    let log = fmu.log.lock().unwrap();
    assert!(log
        .iter()
        .any(|(_, c, m)| c == "logEvents" && m.contains("initialized at t = 0")));
    drop(log);
    assert_eq!(unsafe { fmi3Terminate(fmu.inst) }, OK);
    assert_eq!(unsafe { fmi3Reset(fmu.inst) }, OK);
}

#[test]
fn call_order_and_arguments_are_checked() {
    let fmu = Fmu3::new();
    assert_eq!(fmu.step(0.0, 1e-3), ERROR);
    assert!(contains(
        &fmu.messages(),
        "fmi3DoStep: illegal call sequence"
    ));
    assert_eq!(unsafe { fmi3EnterStepMode(fmu.inst) }, ERROR);
    assert!(contains(
        &fmu.messages(),
        "fmi3EnterStepMode: illegal call sequence"
    ));
    fmu.init(0.0, None);
    let mut x = [0.0; 2];
    assert_eq!(
        unsafe {
            fmi3GetFloat64(
                fmu.inst,
                [vr::POSITION.vr(), vr::VELOCITY.vr()].as_ptr(),
                2,
                x.as_mut_ptr(),
                1,
            )
        },
        ERROR
    );
    assert!(contains(
        &fmu.messages(),
        "nValues = 1 but 2 scalar value references"
    ));
    assert_eq!(unsafe { fmi3Reset(fmu.inst) }, OK);
    fmu.init(0.0, None);
    assert_eq!(
        unsafe { fmi3GetFloat64(fmu.inst, &12345, 1, x.as_mut_ptr(), 1) },
        ERROR
    );
    assert!(contains(&fmu.messages(), "unknown value reference 12345"));
    assert_eq!(unsafe { fmi3Reset(fmu.inst) }, OK);
    fmu.init(0.0, None);
    let mut s: *const std::ffi::c_char = std::ptr::null();
    assert_eq!(
        unsafe { fmi3GetString(fmu.inst, &vr::POSITION.vr(), 1, &mut s, 1) },
        ERROR
    );
    assert!(contains(
        &fmu.messages(),
        "`position` (vr 11) is Float64, not String"
    ));
    assert_eq!(unsafe { fmi3Reset(fmu.inst) }, OK);
    fmu.init(0.0, None);
    assert_eq!(fmu.set(vr::VELOCITY_FF.vr(), f64::INFINITY), ERROR);
    assert!(contains(
        &fmu.messages(),
        "value inf for `velocity_ff` is not finite"
    ));
    assert_eq!(unsafe { fmi3Reset(fmu.inst) }, OK);
    fmu.init(0.0, None);
    let (mut e, mut t, mut r, mut last) = (false, false, false, 0.0);
    assert_eq!(
        unsafe {
            fmi3DoStep(
                fmu.inst,
                0.0,
                1e-3,
                true,
                &mut e,
                std::ptr::null_mut(),
                &mut r,
                &mut last,
            )
        },
        ERROR
    );
    assert!(contains(&fmu.messages(), "must not be NULL"));
    assert_eq!(unsafe { fmi3Reset(fmu.inst) }, OK);
    fmu.init(0.0, None);
    assert_eq!(
        unsafe {
            fmi3DoStep(
                fmu.inst, 0.0, 0.002, true, &mut e, &mut t, &mut r, &mut last,
            )
        },
        OK
    );
    assert_eq!((e, t, r), (false, false, false));
    assert_eq!(last, 0.002);
    assert_eq!(unsafe { fmi3EnterEventMode(fmu.inst) }, ERROR);
    assert!(contains(&fmu.messages(), "hasEventMode = false"));
}

#[test]
fn instantiate_refuses_wrong_tokens_and_other_interfaces() {
    let log: Box<Log3> = Box::new(std::sync::Mutex::new(Vec::new()));
    let env = &*log as *const Log3 as *mut std::ffi::c_void;
    let name = cstring("x");
    let token = cstring(&drive().fmi2.token); // the FMI 2 GUID is not an FMI 3 token
    let inst = unsafe {
        fmi3InstantiateCoSimulation(
            name.as_ptr(),
            token.as_ptr(),
            std::ptr::null(),
            false,
            false,
            false,
            false,
            std::ptr::null(),
            0,
            env,
            Some(log3),
            None,
        )
    };
    assert!(inst.is_null());
    let token = cstring(&drive().fmi3.token);
    let me = unsafe {
        fmi3InstantiateModelExchange(
            name.as_ptr(),
            token.as_ptr(),
            std::ptr::null(),
            false,
            false,
            env,
            Some(log3),
        )
    };
    // The drive offers Model Exchange too (a Co-Simulation-only model's refusal:
    // tiny_model::a_co_simulation_only_model_refuses_model_exchange).
    assert!(!me.is_null());
    unsafe { fmi3FreeInstance(me) };
    let messages: Vec<String> = log.lock().unwrap().iter().map(|m| m.2.clone()).collect();
    assert!(contains(&messages, "matches no model"), "{messages:?}");
    // A NULL logger is allowed in FMI 3.
    let quiet = unsafe {
        fmi3InstantiateCoSimulation(
            name.as_ptr(),
            token.as_ptr(),
            std::ptr::null(),
            false,
            false,
            false,
            false,
            std::ptr::null(),
            0,
            std::ptr::null_mut(),
            None,
            None,
        )
    };
    assert!(!quiet.is_null());
    unsafe { fmi3FreeInstance(quiet) };
}

#[test]
fn resource_path_without_trailing_separator() {
    let dir = tempfile::tempdir().unwrap();
    let resources = dir.path().join("a b").join("resources");
    std::fs::create_dir_all(&resources).unwrap();
    std::fs::write(resources.join("README.txt"), "readme").unwrap();
    let fmu = Fmu3::with_resources(Some(resources.to_str().unwrap()));
    fmu.init(0.0, None);
    assert!(
        !contains(&fmu.messages(), "not readable"),
        "{:?}",
        fmu.messages()
    );
}

#[test]
fn directional_and_adjoint_derivatives_are_the_analytic_partials() {
    let a = Fmu3::new();
    a.init(0.0, None);
    a.set(vr::POSITION_REF.vr(), 0.7);
    for i in 0..100 {
        assert_eq!(a.step(i as f64 * 1e-3, 1e-3), OK);
    }

    // Directional and adjoint derivative agree with the analytic partials (transposes).
    let unknowns = [vr::FOLLOWING_ERROR.vr(), vr::POSITION.vr()];
    let knowns = [vr::POSITION_REF.vr(), vr::VELOCITY_FF.vr()];
    let mut dir = [f64::NAN; 2];
    let st = unsafe {
        fmi3GetDirectionalDerivative(
            a.inst,
            unknowns.as_ptr(),
            2,
            knowns.as_ptr(),
            2,
            [2.0, 5.0].as_ptr(),
            2,
            dir.as_mut_ptr(),
            2,
        )
    };
    assert_eq!(st, OK, "{:?}", a.messages());
    assert_eq!(dir, [2.0, 0.0]);
    let mut adj = [f64::NAN; 2];
    let st = unsafe {
        fmi3GetAdjointDerivative(
            a.inst,
            unknowns.as_ptr(),
            2,
            knowns.as_ptr(),
            2,
            [3.0, 1.0].as_ptr(),
            2,
            adj.as_mut_ptr(),
            2,
        )
    };
    assert_eq!(st, OK);
    assert_eq!(adj, [3.0, 0.0]);
}

#[test]
fn variable_dependencies_match_the_model_structure() {
    let fmu = Fmu3::new();
    let mut n = 99;
    assert_eq!(
        unsafe { fmi3GetNumberOfVariableDependencies(fmu.inst, vr::FOLLOWING_ERROR.vr(), &mut n) },
        OK
    );
    assert_eq!(n, 1);
    let (mut e, mut ind, mut ei, mut k) = (9usize, 0u32, 9usize, 9u32);
    assert_eq!(
        unsafe {
            fmi3GetVariableDependencies(
                fmu.inst,
                vr::FOLLOWING_ERROR.vr(),
                &mut e,
                &mut ind,
                &mut ei,
                &mut k,
                1,
            )
        },
        OK
    );
    assert_eq!(
        (e, ind, ei, k),
        (
            0,
            vr::POSITION_REF.vr(),
            0,
            fmi_sys::fmi3::fmi3DependencyKind_fmi3Dependent
        )
    );
    assert_eq!(
        unsafe { fmi3GetNumberOfVariableDependencies(fmu.inst, vr::POSITION_MEAS.vr(), &mut n) },
        OK
    );
    assert_eq!(n, 0);
}

/// The environment of an importer whose log callback calls back into the FMU.
struct Reentrant {
    instance: std::sync::atomic::AtomicPtr<std::ffi::c_void>,
    free_inside: std::sync::atomic::AtomicBool,
    nested: std::sync::Mutex<Vec<u32>>,
    messages: std::sync::Mutex<Vec<String>>,
}

unsafe extern "C" fn reenter(
    env: *mut std::ffi::c_void,
    _status: fmi_sys::fmi3::fmi3Status,
    _category: *const std::ffi::c_char,
    message: *const std::ffi::c_char,
) {
    use std::sync::atomic::Ordering::SeqCst;
    // SAFETY (test): `env` is the `Reentrant` passed at instantiation; `message` a C string.
    let r = unsafe { &*(env as *const Reentrant) };
    let text = unsafe { std::ffi::CStr::from_ptr(message) };
    r.messages
        .lock()
        .unwrap()
        .push(text.to_string_lossy().into_owned());
    let inst = r.instance.load(SeqCst);
    if inst.is_null() {
        return;
    }
    let mut t = f64::NAN;
    // SAFETY (test): a call into the instance that is logging: refused, never aliased.
    let status = unsafe { fmi3GetFloat64(inst, &0, 1, &mut t, 1) };
    r.nested.lock().unwrap().push(status);
    if r.free_inside.load(SeqCst) {
        // SAFETY (test): freeing the instance while its call is running.
        unsafe { fmi3FreeInstance(inst) };
    }
}

#[test]
fn calls_from_inside_a_call_are_refused_and_a_free_inside_waits_for_the_call() {
    use std::sync::atomic::Ordering::SeqCst;
    let env = Box::new(Reentrant {
        instance: std::sync::atomic::AtomicPtr::new(std::ptr::null_mut()),
        free_inside: std::sync::atomic::AtomicBool::new(false),
        nested: std::sync::Mutex::new(Vec::new()),
        messages: std::sync::Mutex::new(Vec::new()),
    });
    let (name, token) = (cstring("reentrant"), cstring(&drive().fmi3.token));
    let inst = unsafe {
        fmi3InstantiateCoSimulation(
            name.as_ptr(),
            token.as_ptr(),
            std::ptr::null(),
            false,
            false,
            false,
            false,
            std::ptr::null(),
            0,
            &*env as *const Reentrant as *mut std::ffi::c_void,
            Some(reenter),
            None,
        )
    };
    assert!(!inst.is_null());
    env.instance.store(inst, SeqCst);
    // A refused set logs an Error; the callback's nested get is refused.
    assert_eq!(fmu_set(inst, vr::POSITION_REF.vr(), f64::NAN), ERROR);
    assert_eq!(*env.nested.lock().unwrap(), [ERROR]);
    assert!(contains(&env.messages.lock().unwrap(), "is not finite"));
    // Not busy any more: the same get from outside succeeds.
    assert_eq!(unsafe { fmi3Reset(inst) }, OK);
    let mut t = f64::NAN;
    assert_eq!(unsafe { fmi3GetFloat64(inst, &0, 1, &mut t, 1) }, OK);
    assert_eq!(t, 0.0);
    // A free from inside the callback ends the handle at once and the instance after the call.
    env.free_inside.store(true, SeqCst);
    assert_eq!(fmu_set(inst, vr::POSITION_REF.vr(), f64::INFINITY), ERROR);
    assert_eq!(*env.nested.lock().unwrap(), [ERROR, ERROR]);
    env.instance.store(std::ptr::null_mut(), SeqCst);
    assert_eq!(unsafe { fmi3GetFloat64(inst, &0, 1, &mut t, 1) }, ERROR);
    unsafe { fmi3FreeInstance(inst) };
}

fn fmu_set(inst: *mut std::ffi::c_void, vr: u32, x: f64) -> u32 {
    unsafe { fmi3SetFloat64(inst, &vr, 1, &x, 1) }
}

#[test]
fn freed_and_foreign_instance_and_state_handles_are_refused() {
    let a = Fmu3::new();
    a.init(0.0, None);
    let stale = Fmu3::new().inst;
    let mut word = 0u64;
    let foreign = (&mut word as *mut u64).cast::<std::ffi::c_void>();
    let mut state = std::ptr::null_mut();
    assert_eq!(unsafe { fmi3GetFMUState(a.inst, &mut state) }, OK);
    for handle in [stale, foreign, state] {
        let (mut e, mut t, mut r, mut last) = (false, false, false, 0.0);
        unsafe {
            assert_eq!(
                fmi3DoStep(handle, 0.0, 1e-3, true, &mut e, &mut t, &mut r, &mut last),
                ERROR
            );
            assert_eq!(
                fmi3EnterInitializationMode(handle, false, 0.0, 0.0, false, 0.0),
                ERROR
            );
            fmi3FreeInstance(handle);
        }
    }
    assert_eq!(word, 0, "nothing was written");
    let b = Fmu3::new();
    let mut size = 0;
    unsafe {
        assert_eq!(fmi3SerializedFMUStateSize(b.inst, state, &mut size), ERROR);
        assert_eq!(fmi3SerializedFMUStateSize(a.inst, state, &mut size), OK);
        assert!(size > 0);
        let copy = state;
        assert_eq!(fmi3FreeFMUState(a.inst, &mut state), OK);
        assert!(state.is_null());
        assert_eq!(fmi3SetFMUState(a.inst, copy), ERROR, "freed");
    }
    assert!(contains(
        &b.messages(),
        "FMUState was not created by this instance"
    ));
}

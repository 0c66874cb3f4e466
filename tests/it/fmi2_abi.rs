//! The FMI 2.0 C ABI called directly: lifecycle, call-order guard, argument checks, directional
//! derivatives, resources, logging, handles. The FMU-state round trip through the C ABI
//! is in `tiny_model.rs`, instances in parallel threads in `manipulator_fmu.rs` (docs/mutants.md,
//! "Fewer copies of the same test").

use crate::abi::fmi2::*;
use crate::common::*;
use prrr::models::drive::vr;

fn contains(messages: &[String], needle: &str) -> bool {
    messages.iter().any(|m| m.contains(needle))
}

#[test]
fn lifecycle_steps_the_drive_to_its_setpoint() {
    let fmu = Fmu2::new("fmi2_lifecycle");
    fmu.init(0.0, Some(2.0));
    assert_eq!(fmu.set_real(vr::POSITION_REF.vr(), 0.5), OK);
    let h = 1e-3;
    for i in 0..1000 {
        assert_eq!(fmu.step(i as f64 * h, h), OK, "{:?}", fmu.errors());
    }
    assert!(
        (fmu.real(0) - 1.0).abs() < 1e-12,
        "time is the new communication point"
    );
    // That the axis settles is drive_physics::step_response_settles_within_one_encoder_quantum's
    // job; here the ABI: the outputs read back consistently after the steps.
    let q = fmu.real(vr::ENCODER_QUANTUM.vr());
    assert!(
        fmu.real(vr::POSITION.vr()) > 0.0,
        "the setpoint moved the axis"
    );
    let mut count = 0;
    assert_eq!(
        unsafe { fmi2GetInteger(fmu.c, &vr::ENCODER_COUNT.vr(), 1, &mut count) },
        OK
    );
    assert_eq!(f64::from(count) * q, fmu.real(vr::POSITION_MEAS.vr()));
    let mut saturated = 7;
    assert_eq!(
        unsafe { fmi2GetBoolean(fmu.c, &vr::SATURATED.vr(), 1, &mut saturated) },
        OK
    );
    assert_eq!(saturated, 0);
    let mut last = 0.0;
    assert_eq!(
        unsafe {
            fmi2GetRealStatus(
                fmu.c,
                fmi_sys::fmi2::fmi2StatusKind_fmi2LastSuccessfulTime,
                &mut last,
            )
        },
        OK
    );
    assert!((last - 1.0).abs() < 1e-12);
    assert_eq!(unsafe { fmi2Terminate(fmu.c) }, OK);
    assert!(
        fmu.real(vr::POSITION.vr()).is_finite(),
        "outputs readable after terminate"
    );
    assert_eq!(unsafe { fmi2Reset(fmu.c) }, OK);
    fmu.init(0.0, None);
    assert_eq!(
        fmu.real(vr::POSITION.vr()),
        0.0,
        "reset restores start values"
    );
}

#[test]
fn platform_and_version() {
    let s = |p| {
        unsafe { std::ffi::CStr::from_ptr(p) }
            .to_str()
            .unwrap()
            .to_string()
    };
    assert_eq!(s(unsafe { fmi2GetVersion() }), "2.0");
    assert_eq!(s(unsafe { fmi2GetTypesPlatform() }), "default");
}

#[test]
fn wrong_call_order_is_an_illegal_call_sequence() {
    let fmu = Fmu2::new("fmi2_order");
    assert_eq!(fmu.step(0.0, 1e-3), ERROR);
    assert!(contains(&fmu.errors(), "fmi2DoStep: illegal call sequence"));
    assert_eq!(unsafe { fmi2ExitInitializationMode(fmu.c) }, ERROR);
    assert!(contains(
        &fmu.errors(),
        "fmi2ExitInitializationMode: illegal call sequence"
    ));
    let mut x = 0.0;
    assert_eq!(
        unsafe { fmi2GetReal(fmu.c, &vr::POSITION.vr(), 1, &mut x) },
        ERROR
    );
    assert!(contains(
        &fmu.errors(),
        "fmi2GetReal: illegal call sequence"
    ));
    // The refused calls changed nothing: the normal sequence still works.
    fmu.init(0.0, None);
    assert_eq!(
        unsafe { fmi2SetupExperiment(fmu.c, 0, 0.0, 0.0, 0, 0.0) },
        ERROR
    );
    assert!(contains(
        &fmu.errors(),
        "fmi2SetupExperiment: illegal call sequence"
    ));
    assert_eq!(unsafe { fmi2CancelStep(fmu.c) }, ERROR);
    assert_eq!(unsafe { fmi2SetTime(fmu.c, 0.0) }, ERROR);
    assert!(contains(
        &fmu.errors(),
        "fmi2SetTime: a Model Exchange function, but this instance was instantiated for Co-Simulation"
    ));
}

#[test]
fn null_pointers_and_unknown_references_are_refused_with_a_message() {
    let fmu = Fmu2::new("fmi2_null");
    fmu.init(0.0, None);
    let mut x = 0.0;
    assert_eq!(
        unsafe { fmi2GetReal(fmu.c, std::ptr::null(), 0, std::ptr::null_mut()) },
        OK
    );
    assert_eq!(
        unsafe { fmi2GetReal(fmu.c, std::ptr::null(), 1, &mut x) },
        ERROR
    );
    assert!(contains(&fmu.errors(), "argument `vr` must not be NULL"));
    assert_eq!(unsafe { fmi2Reset(fmu.c) }, OK);
    fmu.init(0.0, None);
    assert_eq!(unsafe { fmi2GetReal(fmu.c, &999, 1, &mut x) }, ERROR);
    assert!(contains(&fmu.errors(), "unknown value reference 999"));
    assert_eq!(
        unsafe { fmi2GetReal(std::ptr::null_mut(), &vr::POSITION.vr(), 1, &mut x) },
        ERROR
    );
    let mut size = 0;
    assert_eq!(
        unsafe { fmi2SerializedFMUstateSize(fmu.c, std::ptr::null_mut(), &mut size) },
        ERROR
    );
    assert!(contains(&fmu.errors(), "`FMUState` must not be NULL"));
}

#[test]
fn instantiate_returns_null_and_says_why() {
    let callbacks = fmi2_callbacks();
    let name = cstring("fmi2_bad_guid");
    let bad = cstring("not-a-guid");
    let c = unsafe {
        fmi2Instantiate(
            name.as_ptr(),
            1,
            bad.as_ptr(),
            std::ptr::null(),
            &callbacks,
            0,
            0,
        )
    };
    assert!(c.is_null());
    assert!(fmi2_messages("fmi2_bad_guid")
        .iter()
        .any(|(_, m)| m.contains("matches no model")));
    let guid = cstring(&drive().fmi2.token);
    let name = cstring("fmi2_bad_uri");
    let uri = cstring("http://example.org/resources");
    let c = unsafe {
        fmi2Instantiate(
            name.as_ptr(),
            1,
            guid.as_ptr(),
            uri.as_ptr(),
            &callbacks,
            0,
            0,
        )
    };
    assert!(c.is_null());
    assert!(fmi2_messages("fmi2_bad_uri")
        .iter()
        .any(|(_, m)| m.contains("not a file: URI")));
    let name = cstring("fmi2_me");
    let c = unsafe {
        fmi2Instantiate(
            name.as_ptr(),
            0,
            guid.as_ptr(),
            std::ptr::null(),
            &callbacks,
            0,
            0,
        )
    };
    // The drive offers Model Exchange too (a Co-Simulation-only model's refusal:
    // tiny_model::a_co_simulation_only_model_refuses_model_exchange).
    assert!(!c.is_null(), "{:?}", fmi2_messages("fmi2_me"));
    unsafe { fmi2FreeInstance(c) };
    let c = unsafe {
        fmi2Instantiate(
            name.as_ptr(),
            1,
            guid.as_ptr(),
            std::ptr::null(),
            std::ptr::null(),
            0,
            0,
        )
    };
    assert!(c.is_null());
}

#[test]
fn values_are_checked_before_they_are_set() {
    let fmu = Fmu2::new("fmi2_values");
    assert_eq!(fmu.set_real(vr::INERTIA.vr(), -1.0), ERROR);
    assert!(contains(&fmu.errors(), "value -1 for `inertia` is outside"));
    assert_eq!(unsafe { fmi2Reset(fmu.c) }, OK);
    assert_eq!(fmu.set_real(vr::INERTIA.vr(), 0.1), OK);
    fmu.init(0.0, None);
    assert_eq!(fmu.real(vr::POSITION.vr()), 0.0);
    assert_eq!(fmu.set_real(vr::INERTIA.vr(), 0.2), ERROR);
    assert!(contains(
        &fmu.errors(),
        "cannot set `inertia` in Step Mode: fixed parameters"
    ));
    assert_eq!(unsafe { fmi2Reset(fmu.c) }, OK);
    fmu.init(0.0, None);
    assert_eq!(fmu.set_real(vr::POSITION.vr(), 1.0), ERROR);
    assert!(contains(&fmu.errors(), "outputs cannot be set"));
    assert_eq!(unsafe { fmi2Reset(fmu.c) }, OK);
    fmu.init(0.0, None);
    assert_eq!(fmu.set_real(vr::POSITION_REF.vr(), f64::NAN), ERROR);
    assert!(contains(
        &fmu.errors(),
        "value NaN for `position_ref` is not finite"
    ));
    assert_eq!(
        fmu.real(vr::POSITION_REF.vr()),
        0.0,
        "a refused value is not written"
    );
    assert_eq!(unsafe { fmi2Reset(fmu.c) }, OK);
    fmu.init(0.0, None);
    // A tunable parameter may change in step mode; a wrong type is refused.
    assert_eq!(fmu.set_real(vr::POSITION_GAIN.vr(), 20.0), OK);
    assert_eq!(fmu.real(vr::POSITION_GAIN.vr()), 20.0);
    let i = 3;
    assert_eq!(
        unsafe { fmi2SetInteger(fmu.c, &vr::INERTIA.vr(), 1, &i) },
        ERROR
    );
    assert!(contains(
        &fmu.errors(),
        "`inertia` (vr 21) is Float64, not Int32"
    ));
}

#[test]
fn do_step_checks_time_step_and_stop_time() {
    let fmu = Fmu2::new("fmi2_dostep");
    fmu.init(0.0, Some(0.01));
    assert_eq!(fmu.step(0.0, 0.0), ERROR);
    assert!(contains(
        &fmu.errors(),
        "communication step size 0 must be finite and > 0"
    ));
    let reset = |f: &Fmu2| {
        assert_eq!(unsafe { fmi2Reset(f.c) }, OK);
        f.init(0.0, Some(0.01));
    };
    reset(&fmu);
    assert_eq!(fmu.step(0.0, -1e-3), ERROR);
    reset(&fmu);
    assert_eq!(fmu.step(0.5, 1e-3), ERROR);
    assert!(contains(
        &fmu.errors(),
        "currentCommunicationPoint 0.5 differs"
    ));
    reset(&fmu);
    assert_eq!(fmu.step(0.0, 0.02), ERROR);
    assert!(contains(&fmu.errors(), "would pass the stop time"));
    reset(&fmu);
    // Variable steps up to the stop time, with importer-style rounding on the last one.
    let mut t = 0.0;
    for h in [1e-3, 2.5e-3, 0.5e-3, 3e-3] {
        assert_eq!(fmu.step(t, h), OK);
        t += h;
    }
    assert_eq!(fmu.step(t, 0.01 - t), OK);
}

#[test]
fn directional_derivatives_match_finite_differences() {
    let fmu = Fmu2::new("fmi2_derivatives");
    fmu.init(0.0, None);
    fmu.set_real(vr::POSITION_REF.vr(), 0.3);
    for i in 0..50 {
        assert_eq!(fmu.step(i as f64 * 1e-3, 1e-3), OK);
    }
    let unknowns = [
        vr::FOLLOWING_ERROR.vr(),
        vr::POSITION_MEAS.vr(),
        vr::TORQUE.vr(),
    ];
    let knowns = [vr::POSITION_REF.vr(), vr::VELOCITY_FF.vr()];
    for (j, known) in knowns.iter().enumerate() {
        let mut seed = [0.0; 2];
        seed[j] = 1.0;
        let mut analytic = [f64::NAN; 3];
        let status = unsafe {
            fmi2GetDirectionalDerivative(
                fmu.c,
                unknowns.as_ptr(),
                3,
                knowns.as_ptr(),
                2,
                seed.as_ptr(),
                analytic.as_mut_ptr(),
            )
        };
        assert_eq!(status, OK, "{:?}", fmu.errors());
        let x0 = fmu.real(*known);
        let eps = 1e-6;
        let before: Vec<f64> = unknowns.iter().map(|u| fmu.real(*u)).collect();
        fmu.set_real(*known, x0 + eps);
        let after: Vec<f64> = unknowns.iter().map(|u| fmu.real(*u)).collect();
        fmu.set_real(*known, x0);
        for i in 0..3 {
            let fd = (after[i] - before[i]) / eps;
            assert!(
                (fd - analytic[i]).abs() < 1e-6,
                "d{}/d{known}: fd {fd}, analytic {}",
                unknowns[i],
                analytic[i]
            );
        }
    }
    // Unknowns that are not outputs are refused.
    let mut out = 0.0;
    let status = unsafe {
        fmi2GetDirectionalDerivative(
            fmu.c,
            &vr::INERTIA.vr(),
            1,
            &vr::POSITION_REF.vr(),
            1,
            &1.0,
            &mut out,
        )
    };
    assert_eq!(status, ERROR);
    assert!(contains(
        &fmu.errors(),
        "unknown `inertia` is not an output or state derivative"
    ));
}

#[test]
fn resources_are_found_through_a_percent_encoded_uri() {
    let dir = tempfile::tempdir().unwrap();
    let resources = dir.path().join("with space").join("resources");
    std::fs::create_dir_all(&resources).unwrap();
    std::fs::write(resources.join("README.txt"), "readme").unwrap();
    let encoded = resources.to_str().unwrap().replace(' ', "%20");
    let fmu = Fmu2::with_resources("fmi2_resources", Some(&format!("file://{encoded}/")));
    fmu.init(0.0, None);
    let messages = fmu.messages();
    assert!(contains(&messages, "resources at "), "{messages:?}");
    assert!(!contains(&messages, "not readable"), "{messages:?}");

    let missing = Fmu2::with_resources("fmi2_no_resources", Some("file:///nonexistent/x"));
    missing.init(0.0, None);
    assert!(contains(&missing.errors(), "is not a folder"));
    assert!(contains(&missing.messages(), "README.txt not readable"));
}

#[test]
fn debug_logging_honours_categories() {
    let fmu = Fmu2::new("fmi2_logging");
    let unknown = cstring("logNonsense");
    assert_eq!(
        unsafe { fmi2SetDebugLogging(fmu.c, 1, 1, &unknown.as_ptr()) },
        ERROR
    );
    assert!(contains(
        &fmu.errors(),
        "unknown log category `logNonsense`"
    ));
    assert_eq!(unsafe { fmi2Reset(fmu.c) }, OK);
    let events = cstring("logEvents");
    assert_eq!(
        unsafe { fmi2SetDebugLogging(fmu.c, 0, 1, &events.as_ptr()) },
        OK
    );
    let before = fmu.messages().len();
    fmu.init(0.0, None);
    assert!(!fmu.messages()[before..]
        .iter()
        .any(|m| m.contains("initialized at")));
    assert_eq!(
        unsafe { fmi2SetDebugLogging(fmu.c, 1, 0, std::ptr::null()) },
        OK
    );
    fmu.set_real(vr::POSITION_GAIN.vr(), 10.0);
    assert!(contains(
        &fmu.messages(),
        "tunable parameter `position_gain` changed"
    ));
}

#[test]
fn freed_foreign_and_misused_handles_are_refused_without_being_read() {
    let live = Fmu2::new("fmi2_handles_live");
    live.init(0.0, None);
    let stale = {
        let freed = Fmu2::new("fmi2_handles_freed");
        freed.init(0.0, None);
        freed.c
    };
    let later = Fmu2::new("fmi2_handles_later");
    assert_ne!(later.c, stale, "a handle is never handed out twice");
    let mut junk = [0xa5u8; 256];
    let foreign = junk.as_mut_ptr().cast::<std::ffi::c_void>();
    let mut state = std::ptr::null_mut();
    assert_eq!(unsafe { fmi2GetFMUstate(live.c, &mut state) }, OK);
    for handle in [stale, foreign, state] {
        let mut x = 0.0;
        unsafe {
            assert_eq!(fmi2DoStep(handle, 0.0, 1e-3, 1), ERROR);
            assert_eq!(fmi2GetReal(handle, &vr::POSITION.vr(), 1, &mut x), ERROR);
            assert_eq!(fmi2Reset(handle), ERROR);
            assert_eq!(fmi2SetDebugLogging(handle, 1, 0, std::ptr::null()), ERROR);
            fmi2FreeInstance(handle);
        }
    }
    assert!(junk.iter().all(|&b| b == 0xa5), "nothing was written");
    assert!(later.errors().is_empty(), "{:?}", later.errors());
    // The state survived being passed as an instance (and freed as one).
    assert_eq!(unsafe { fmi2SetFMUstate(live.c, state) }, OK);

    // State handles are only accepted by the instance that made them, until freed.
    let other = Fmu2::new("fmi2_handles_other");
    let mut size = 0;
    let mut bytes = [0i8; 8];
    let mut copy = state;
    unsafe {
        assert_eq!(fmi2SetFMUstate(other.c, state), ERROR);
        assert_eq!(fmi2Reset(other.c), OK);
        assert_eq!(fmi2SerializedFMUstateSize(other.c, state, &mut size), ERROR);
        assert_eq!(fmi2Reset(other.c), OK);
        assert_eq!(
            fmi2SerializeFMUstate(other.c, state, bytes.as_mut_ptr(), 8),
            ERROR
        );
        assert_eq!(fmi2Reset(other.c), OK);
        assert_eq!(fmi2FreeFMUstate(other.c, &mut copy), ERROR);
        assert_eq!(
            copy, state,
            "a refused free leaves the importer's variable alone"
        );
        assert_eq!(
            fmi2SetFMUstate(other.c, live.c),
            ERROR,
            "an instance is no state"
        );
    }
    let refusals = other
        .errors()
        .iter()
        .filter(|m| m.contains("FMUState was not created by this instance"))
        .count();
    assert_eq!(refusals, 5, "{:?}", other.errors());
    unsafe {
        assert_eq!(fmi2SetFMUstate(live.c, state), OK, "still the live one's");
        assert_eq!(fmi2FreeFMUstate(live.c, &mut state), OK);
        assert!(state.is_null());
        assert_eq!(fmi2SetFMUstate(live.c, copy), ERROR, "freed");
    }
    assert!(contains(&live.errors(), "(or was freed)"));
}

/// fmi2SetRealInputDerivatives: position_ref and velocity_ff take orders 1 and 2 for the next
/// doStep (the drive extrapolates them to its ticks inside the step), everything else is refused
/// with Error and changes nothing; the manipulator, which declares no interpolated input,
/// refuses every one.
#[test]
fn input_derivatives_extrapolate_the_setpoint_inside_the_next_step_only() {
    let set = |fmu: &Fmu2, vrs: &[u32], orders: &[i32], values: &[f64]| unsafe {
        fmi2SetRealInputDerivatives(
            fmu.c,
            vrs.as_ptr(),
            vrs.len(),
            orders.as_ptr(),
            values.as_ptr(),
        )
    };
    let held = Fmu2::new("fmi2_derivatives_held");
    let ramped = Fmu2::new("fmi2_derivatives_ramped");
    for fmu in [&held, &ramped] {
        fmu.init(0.0, None);
    }
    let r = vr::POSITION_REF.vr();
    // Each refusal on an instance of its own (an Error ends the instance's simulation).
    type Refusal<'a> = (&'a [u32], &'a [i32], &'a [f64], &'a str);
    let refusals: [Refusal; 5] = [
        (
            &[vr::LOAD_TORQUE.vr()],
            &[1],
            &[1.0],
            "`load_torque` takes input derivatives of order 1..=0",
        ),
        (&[r], &[3], &[1.0], "not 3"),
        (&[r], &[0], &[1.0], "not 0"),
        (&[r], &[1], &[f64::NAN], "not finite"),
        (&[r, r], &[1, 5], &[1.0, 1.0], "not 5"),
    ];
    for (k, (vrs, orders, values, why)) in refusals.into_iter().enumerate() {
        let fmu = Fmu2::new(&format!("fmi2_derivatives_refused_{k}"));
        fmu.init(0.0, None);
        assert_eq!(set(&fmu, vrs, orders, values), ERROR);
        assert!(contains(&fmu.errors(), why), "{why}: {:?}", fmu.errors());
    }
    let h = 1e-3;
    assert_eq!(held.step(0.0, h), OK);
    assert_eq!(ramped.step(0.0, h), OK);
    // A ramp of 2 rad/s announced for the next step: the ticks inside it see r + 2 (t_k - t).
    assert_eq!(
        set(&ramped, &[r, r], &[1, 2], &[2.0, 0.0]),
        OK,
        "{:?}",
        ramped.errors()
    );
    assert_eq!(held.step(h, h), OK);
    assert_eq!(ramped.step(h, h), OK);
    let (a, b) = (
        held.real(vr::TORQUE_COMMAND.vr()),
        ramped.real(vr::TORQUE_COMMAND.vr()),
    );
    assert!(b > a, "the extrapolated setpoint runs ahead: {b} vs {a}");
    // Consumed by that step: the next step holds the inputs as if derivatives 0 were set.
    let zeroed = Fmu2::new("fmi2_derivatives_zeroed");
    zeroed.init(0.0, None);
    assert_eq!(zeroed.step(0.0, h), OK);
    assert_eq!(set(&zeroed, &[r], &[1], &[2.0]), OK);
    assert_eq!(zeroed.step(h, h), OK);
    assert_eq!(set(&zeroed, &[r, r], &[1, 2], &[0.0, 0.0]), OK);
    assert_eq!(zeroed.step(2.0 * h, h), OK);
    assert_eq!(ramped.step(2.0 * h, h), OK);
    for v in [vr::POSITION, vr::VELOCITY, vr::TORQUE, vr::TORQUE_COMMAND] {
        assert_eq!(zeroed.real(v.vr()).to_bits(), ramped.real(v.vr()).to_bits());
    }
    let manipulator = Fmu2::of(manipulator(), "fmi2_derivatives_manipulator", None);
    manipulator.init(0.0, None);
    assert_eq!(set(&manipulator, &[1], &[1], &[1.0]), ERROR);
}

//! A third model, declared here in the tests only, exported through the same ABI: a first-order
//! lag `τ·ẏ = u − y` with a step counter. Adding it touches no file of the export layer: its
//! `ModelEntry` and variable table live in this file, `export_fmu!` makes its C functions, and
//! they are exercised through those functions — instantiate with its own token (the drive's is
//! refused, and the drive's library refuses its token), set, doStep, get, typed access, and the
//! FMU-state round trip within and across instances and FMI versions.

use std::ffi::c_void;
use std::sync::Mutex;

use prrr::fmi::model::{DefaultExperiment, ModelContext, ModelEntry, ModelError, ModelInfo};
use prrr::fmi::state::{self, Reader, StateError, Writer};
use prrr::fmi::variables::{Causality, Decl};
use prrr::fmi::{units, Logger, Model, Values};

use crate::common::{cstring, fmi2_callbacks, fmi2_messages, log3, Log3, ERROR, OK};

prrr::fmi::variables! {
    /// The lag's variables (value references 1 to 5, in this order).
    const VARIABLES;
    mod vr;
    U: f64 = Decl::float64("u", Causality::Input, "Input").start(0.0);
    TAU: f64 = Decl::float64("tau", Causality::Parameter, "Time constant")
        .start(1.0)
        .range(1e-6, 1e6)
        .unit(&units::S);
    Y0: f64 = Decl::float64("y0", Causality::Parameter, "Output at the start").start(0.0);
    Y: f64 = Decl::float64("y", Causality::Output, "Output, lagging u");
    STEPS: i32 = Decl::int32("steps", Causality::Output, "doSteps since the start");
}

/// The lag's registry entry.
const TINY: ModelEntry = ModelEntry {
    info: ModelInfo {
        name: "tiny",
        model_identifier: "tiny_lag",
        model_name: "first-order lag (test model)",
        description: "tau dy/dt = u - y, integrated exactly for u held over a step",
        variables: VARIABLES,
        default_experiment: DefaultExperiment {
            start_time: 0.0,
            stop_time: 1.0,
            step_size: 0.1,
        },
        resources: &[],
        documentation: "A first-order lag for the export layer's tests.",
        model_exchange: None,
    },
    create: |_: &ModelContext| Ok(Box::new(Lag::default())),
};

/// The lag's own state (the layer saves `values`; this is what it does not see).
#[derive(Default)]
struct Lag {
    y: f64,
    steps: i32,
}

prrr::fmi::persistent!(Lag { y, steps });

impl Lag {
    fn publish(&self, values: &mut Values) {
        values.set(vr::Y, self.y);
        values.set(vr::STEPS, self.steps);
    }
}

impl Model for Lag {
    fn initialize(&mut self, values: &mut Values, _: &Logger) -> Result<(), ModelError> {
        self.y = values.get(vr::Y0);
        self.steps = 0;
        self.publish(values);
        Ok(())
    }

    fn evaluate(&mut self, values: &mut Values) {
        self.publish(values);
    }

    fn step(&mut self, values: &mut Values, _t: f64, h: f64, _: &Logger) -> Result<(), ModelError> {
        let (u, tau) = (values.get(vr::U), values.get(vr::TAU));
        self.y = u + (self.y - u) * (-h / tau).exp();
        self.steps += 1;
        self.publish(values);
        Ok(())
    }

    fn partial_derivative(&self, _: &Values, unknown: u32, known: u32) -> Option<f64> {
        // No direct feedthrough: y depends on u only through the state.
        (unknown == vr::Y && known == vr::U).then_some(0.0)
    }

    fn save_state(&self, w: &mut Writer) {
        state::save_versioned(1, self, w);
    }

    fn load_state(&mut self, r: &mut Reader<'_>) -> Result<(), StateError> {
        *self = state::load_versioned("lag", 1, r)?;
        Ok(())
    }
}

/// The lag's FMI 2 / FMI 3 ABI, made as a model's FMU library makes it.
mod tiny_abi {
    prrr::fmi::export_fmu!(in_process: &[super::TINY]);
}

use tiny_abi::fmi2::*;
use tiny_abi::fmi3::*;

fn tiny() -> &'static prrr::fmi::registry::Prepared {
    tiny_abi::CATALOG
        .by_name("tiny")
        .expect("the lag is in its catalog")
}

/// An FMI 2 instance of the lag, or NULL.
fn instantiate2(name: &str, guid: &str) -> *mut c_void {
    let callbacks = Box::leak(Box::new(fmi2_callbacks()));
    let (name, guid) = (cstring(name), cstring(guid));
    // SAFETY (test): valid strings; the callbacks live for the rest of the process.
    unsafe {
        fmi2Instantiate(
            name.as_ptr(),
            fmi_sys::fmi2::fmi2Type_fmi2CoSimulation,
            guid.as_ptr(),
            std::ptr::null(),
            callbacks,
            0,
            0,
        )
    }
}

/// An FMI 3 instance of the lag logging into `log`, or NULL.
fn instantiate3(token: &str, log: &Log3) -> *mut c_void {
    let (name, token) = (cstring("tiny3"), cstring(token));
    // SAFETY (test): valid strings; `log` outlives the instance.
    unsafe {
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
            log as *const Log3 as *mut c_void,
            Some(log3),
            None,
        )
    }
}

/// The exact solution for u held from y0 = 0: y(t) = u (1 − e^(−t/τ)).
fn exact(u: f64, tau: f64, t: f64) -> f64 {
    u * (1.0 - (-t / tau).exp())
}

fn real2(c: *mut c_void, vr: u32) -> f64 {
    let mut x = f64::NAN;
    // SAFETY (test): one value reference, one value.
    assert_eq!(unsafe { fmi2GetReal(c, &vr, 1, &mut x) }, OK);
    x
}

#[test]
fn fmi2_steps_the_lag_to_its_exact_solution() {
    let c = instantiate2("tiny_lag_fmi2", &tiny().fmi2.token);
    assert!(!c.is_null(), "{:?}", fmi2_messages("tiny_lag_fmi2"));
    let (u, tau, h) = (2.0, 0.25, 0.01);
    // SAFETY (test): a live instance and valid pointers throughout.
    unsafe {
        assert_eq!(fmi2SetReal(c, &vr::TAU.vr(), 1, &tau), OK);
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!(fmi2EnterInitializationMode(c), OK);
        assert_eq!(fmi2ExitInitializationMode(c), OK);
        assert_eq!(fmi2SetReal(c, &vr::U.vr(), 1, &u), OK);
        for i in 0..100 {
            assert_eq!(fmi2DoStep(c, f64::from(i) * h, h, 1), OK);
        }
        let y = real2(c, vr::Y.vr());
        assert!((y - exact(u, tau, 1.0)).abs() < 1e-12, "y = {y}");
        let mut steps = 0;
        assert_eq!(fmi2GetInteger(c, &vr::STEPS.vr(), 1, &mut steps), OK);
        assert_eq!(steps, 100);
        // Typed access: the Float64 output is no Int32, the Int32 output no Real.
        assert_eq!(fmi2GetInteger(c, &vr::Y.vr(), 1, &mut steps), ERROR);
        let mut x = 0.0;
        assert_eq!(fmi2GetReal(c, &vr::STEPS.vr(), 1, &mut x), ERROR);
        let messages = fmi2_messages("tiny_lag_fmi2");
        assert!(
            messages
                .iter()
                .any(|(_, m)| m
                    .contains("fmi2GetInteger: variable `y` (vr 4) is Float64, not Int32")),
            "{messages:?}"
        );
        fmi2FreeInstance(c);
    }
}

#[test]
fn fmu_states_round_trip_within_and_across_instances_and_versions() {
    let log: Box<Log3> = Box::new(Mutex::new(Vec::new()));
    let a = instantiate3(&tiny().fmi3.token, &log);
    assert!(!a.is_null(), "{:?}", log.lock().unwrap());
    let h = 0.05;
    let (mut e, mut t, mut r, mut last) = (false, false, false, 0.0);
    let mut step = |inst: *mut c_void, i: u32| {
        // SAFETY (test): a live instance and valid out-pointers.
        let s = unsafe {
            fmi3DoStep(
                inst,
                f64::from(i) * h,
                h,
                true,
                &mut e,
                &mut t,
                &mut r,
                &mut last,
            )
        };
        assert_eq!(s, OK);
        let mut y = f64::NAN;
        // SAFETY (test): as above.
        assert_eq!(
            unsafe { fmi3GetFloat64(inst, &vr::Y.vr(), 1, &mut y, 1) },
            OK
        );
        y.to_bits()
    };
    // SAFETY (test): a live instance and valid pointers throughout.
    unsafe {
        assert_eq!(
            fmi3EnterInitializationMode(a, false, 0.0, 0.0, false, 0.0),
            OK
        );
        assert_eq!(fmi3ExitInitializationMode(a), OK);
        assert_eq!(fmi3SetFloat64(a, &vr::U.vr(), 1, &1.0, 1), OK);
    }
    for i in 0..5 {
        step(a, i);
    }
    let mut state = std::ptr::null_mut();
    // SAFETY (test): as above.
    assert_eq!(unsafe { fmi3GetFMUState(a, &mut state) }, OK);
    let first: Vec<u64> = (5..10).map(|i| step(a, i)).collect();
    // SAFETY (test): a state of `a`.
    assert_eq!(unsafe { fmi3SetFMUState(a, state) }, OK);
    let again: Vec<u64> = (5..10).map(|i| step(a, i)).collect();
    assert_eq!(first, again, "restored in the same instance");
    assert!((f64::from_bits(first[4]) - exact(1.0, 1.0, 0.5)).abs() < 1e-12);

    // Serialized, the state continues in an FMI 2 instance of the same model.
    let mut size = 0;
    let mut bytes = Vec::new();
    // SAFETY (test): as above.
    unsafe {
        assert_eq!(fmi3SerializedFMUStateSize(a, state, &mut size), OK);
        bytes.resize(size, 0u8);
        assert_eq!(
            fmi3SerializeFMUState(a, state, bytes.as_mut_ptr(), size),
            OK
        );
        assert_eq!(fmi3FreeFMUState(a, &mut state), OK);
    }
    let b = instantiate2("tiny_lag_state_b", &tiny().fmi2.token);
    assert!(!b.is_null());
    let mut restored = std::ptr::null_mut();
    // SAFETY (test): a live instance and valid pointers.
    unsafe {
        assert_eq!(
            fmi2DeSerializeFMUstate(b, bytes.as_ptr().cast(), size, &mut restored),
            OK
        );
        assert_eq!(fmi2SetFMUstate(b, restored), OK);
        let mut steps = 0;
        assert_eq!(fmi2GetInteger(b, &vr::STEPS.vr(), 1, &mut steps), OK);
        assert_eq!(steps, 5, "the model's own state came along");
        let mut y = Vec::new();
        for i in 5..10 {
            assert_eq!(fmi2DoStep(b, f64::from(i) * h, h, 1), OK);
            y.push(real2(b, vr::Y.vr()).to_bits());
        }
        assert_eq!(y, first, "restored in another instance, through FMI 2");

        // Corrupt bytes are refused with the reason, and so is a state of another instance.
        let mut bad = std::ptr::null_mut();
        bytes[0] ^= 1;
        assert_eq!(
            fmi2DeSerializeFMUstate(b, bytes.as_ptr().cast(), size, &mut bad),
            ERROR
        );
        assert!(bad.is_null());
        let said = |instance: &str, what: &str| {
            fmi2_messages(instance)
                .iter()
                .any(|(_, m)| m.contains(what))
        };
        assert!(said("tiny_lag_state_b", "bad magic"));
        let c = instantiate2("tiny_lag_state_c", &tiny().fmi2.token);
        assert_eq!(fmi2SetFMUstate(c, restored), ERROR);
        assert!(said("tiny_lag_state_c", "not created by this instance"));
        fmi2FreeInstance(c);
        fmi2FreeInstance(b);

        // A buffer smaller than the state is refused (an Error: it ends the instance).
        assert_eq!(fmi3GetFMUState(a, &mut state), OK);
        assert_eq!(
            fmi3SerializeFMUState(a, state, bytes.as_mut_ptr(), 3),
            ERROR
        );
        assert!(log
            .lock()
            .unwrap()
            .iter()
            .any(|(_, _, m)| m.contains("smaller than the state")));
        fmi3FreeInstance(a);
    }
}

#[test]
fn each_library_instantiates_only_its_own_models() {
    let drive = crate::common::drive();
    // The lag's library refuses the drive's GUID and names what it carries.
    let c = instantiate2("tiny_refuses_drive", &drive.fmi2.token);
    assert!(c.is_null());
    let messages = fmi2_messages("tiny_refuses_drive");
    assert!(
        messages.iter().any(|(_, m)| m.contains("matches no model")
            && m.contains("tiny_lag")
            && !m.contains("prrr_drive (")),
        "{messages:?}"
    );
    let log: Box<Log3> = Box::new(Mutex::new(Vec::new()));
    assert!(instantiate3(&drive.fmi3.token, &log).is_null());
    // The drive's and the manipulator's library (the tests' in-process copy) refuses the lag's.
    let callbacks = fmi2_callbacks();
    let (name, guid) = (cstring("drive_refuses_tiny"), cstring(&tiny().fmi2.token));
    // SAFETY (test): valid strings and callbacks.
    let c = unsafe {
        crate::abi::fmi2::fmi2Instantiate(
            name.as_ptr(),
            fmi_sys::fmi2::fmi2Type_fmi2CoSimulation,
            guid.as_ptr(),
            std::ptr::null(),
            &callbacks,
            0,
            0,
        )
    };
    assert!(c.is_null());
    assert!(fmi2_messages("drive_refuses_tiny")
        .iter()
        .any(|(_, m)| m.contains("matches no model") && m.contains("prrr_drive")));
}

#[test]
fn the_lag_has_the_same_functions_as_every_model() {
    // The symbol list is the export layer's, whatever the model.
    assert_eq!(prrr::fmi::fmi2::FUNCTIONS.len(), 44);
    assert_eq!(prrr::fmi::fmi3::FUNCTIONS.len(), 75);
    let xml = &tiny().fmi3.xml;
    assert!(xml.contains("modelIdentifier=\"tiny_lag\""), "{xml}");
    assert!(xml.contains("name=\"steps\""));
}

/// A model without `model_exchange` (the lag here; both shipped models declare it) is refused
/// for Model Exchange through both ABIs, with the reason.
#[test]
fn a_co_simulation_only_model_refuses_model_exchange() {
    let callbacks = Box::leak(Box::new(fmi2_callbacks()));
    let (name, guid) = (cstring("tiny_me2"), cstring(&tiny().fmi2.token));
    // SAFETY (test): valid strings; the callbacks live for the rest of the process.
    let c = unsafe {
        fmi2Instantiate(
            name.as_ptr(),
            fmi_sys::fmi2::fmi2Type_fmi2ModelExchange,
            guid.as_ptr(),
            std::ptr::null(),
            callbacks,
            0,
            0,
        )
    };
    assert!(c.is_null());
    assert!(fmi2_messages("tiny_me2")
        .iter()
        .any(|(_, m)| m.contains("Co-Simulation only")));
    let log: Box<Log3> = Box::new(Mutex::new(Vec::new()));
    let (name, token) = (cstring("tiny_me3"), cstring(&tiny().fmi3.token));
    // SAFETY (test): valid strings; `log` outlives the call.
    let me = unsafe {
        fmi3InstantiateModelExchange(
            name.as_ptr(),
            token.as_ptr(),
            std::ptr::null(),
            false,
            false,
            &*log as *const Log3 as *mut c_void,
            Some(log3),
        )
    };
    assert!(me.is_null());
    assert!(log
        .lock()
        .unwrap()
        .iter()
        .any(|m| m.2.contains("Co-Simulation only")));
}

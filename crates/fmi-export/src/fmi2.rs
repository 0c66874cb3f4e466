//! The FMI 2.0 Co-Simulation C ABI, one implementation per row of the table in [`crate::abi`]
//! (which generates the exported `extern "C"` functions): each
//! unpacks C arguments, guards the call order with [`allowed`] and calls the version-neutral
//! [`Instance`]. Model Exchange functions exist (importers resolve every symbol) and log an Error.

#![allow(non_snake_case)]
// Every export is `unsafe extern "C"`: its safety contract is the FMI 2.0 calling convention
// (valid pointers and lengths as the standard defines them, one thread per instance at a time).
#![allow(clippy::missing_safety_doc)]
// The argument lists are the C signatures of the standard.
#![allow(clippy::too_many_arguments)]

use std::ffi::{c_char, c_int};

use fmi_sys::fmi2::*;

use super::common;
use super::description::FmiVersion;
use super::ffi::{boundary, call, null_argument, refuse, slice, slice_mut, string, ANY_MODE};
use super::instance::{Instance, Mode, ModeMask};
use super::logger::{Logger, Sink};
use super::registry::Catalog;
use super::resources::fmi2_resource_dir;
use super::status::Status;

/// The allowed-state table of FMI 2.0 Co-Simulation (standard §4.2.4), one mask per function.
/// `stepCanceled`/`stepInProgress` never occur (steps are synchronous). A `doStep` the model
/// refuses before computing anything (more internal steps than it allows per call) returns
/// Discard with the time unchanged (`fmi2LastSuccessfulTime` = the communication point): the
/// instance stays in step mode, so the master may retry with a smaller step at once, which
/// is more than the standard's `stepFailed` state requires. The standard's `error` state is
/// [`Mode::Terminated`] here.
pub mod allowed {
    use super::*;
    const I: ModeMask = Mode::Instantiated.bit();
    const N: ModeMask = Mode::InitializationMode.bit();
    const S: ModeMask = Mode::StepMode.bit();
    const T: ModeMask = Mode::Terminated.bit();

    pub const SET_DEBUG_LOGGING: ModeMask = ANY_MODE;
    pub const SETUP_EXPERIMENT: ModeMask = I;
    pub const ENTER_INITIALIZATION_MODE: ModeMask = I;
    pub const EXIT_INITIALIZATION_MODE: ModeMask = N;
    pub const TERMINATE: ModeMask = S;
    pub const RESET: ModeMask = ANY_MODE;
    pub const GET: ModeMask = N | S | T;
    pub const SET: ModeMask = I | N | S;
    pub const FMU_STATE: ModeMask = ANY_MODE;
    pub const DIRECTIONAL_DERIVATIVE: ModeMask = N | S | T;
    pub const SET_REAL_INPUT_DERIVATIVES: ModeMask = I | N | S;
    pub const GET_REAL_OUTPUT_DERIVATIVES: ModeMask = S | T;
    pub const DO_STEP: ModeMask = S;
    pub const CANCEL_STEP: ModeMask = 0;
    pub const GET_STATUS: ModeMask = S | T;
}

fn st(s: Status) -> fmi2Status {
    s.to_fmi2()
}

const FATAL: fmi2Status = fmi2Status_fmi2Fatal;

/// Runs one instance call behind the boundary and converts the status.
fn run(
    c: fmi2Component,
    function: &'static str,
    mask: ModeMask,
    body: impl FnOnce(&mut Instance) -> Status,
) -> fmi2Status {
    boundary(FATAL, || st(call(c, function, mask, body)))
}

// ---- Inquire platform and version ---------------------------------------------------------------

pub unsafe fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

pub unsafe fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

pub unsafe fn fmi2SetDebugLogging(
    c: fmi2Component,
    loggingOn: fmi2Boolean,
    nCategories: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    run(
        c,
        "fmi2SetDebugLogging",
        allowed::SET_DEBUG_LOGGING,
        |inst| {
            common::set_debug_logging(
                inst,
                "fmi2SetDebugLogging",
                loggingOn != 0,
                categories,
                nCategories,
            )
        },
    )
}

// ---- Creation and destruction -------------------------------------------------------------------

pub unsafe fn fmi2Instantiate(
    catalog: &'static Catalog,
    instanceName: fmi2String,
    fmuType: fmi2Type,
    fmuGUID: fmi2String,
    fmuResourceLocation: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    loggingOn: fmi2Boolean,
) -> fmi2Component {
    boundary(std::ptr::null_mut(), || {
        const F: &str = "fmi2Instantiate";
        // SAFETY: NULL or the importer's callback struct, valid during the call.
        let Some(callbacks) = (unsafe { functions.as_ref() }) else {
            eprintln!("{F}: functions (fmi2CallbackFunctions) is NULL; returning NULL");
            return std::ptr::null_mut();
        };
        let Some(logger) = callbacks.logger else {
            eprintln!("{F}: functions->logger is NULL; returning NULL");
            return std::ptr::null_mut();
        };
        // SAFETY: NULL or NUL-terminated strings from the importer, valid during the call.
        let name = unsafe { string(instanceName) };
        let log = Logger::new(
            Sink::Fmi2 {
                log: logger,
                env: callbacks.componentEnvironment,
                instance_name: std::ffi::CString::new(
                    name.as_deref().unwrap_or("").replace('\0', " "),
                )
                .expect("NULs were replaced"),
            },
            loggingOn != 0,
        );
        if fmuType != fmi2Type_fmi2CoSimulation {
            log.error(&format!(
                "{F}: this FMU implements Co-Simulation only (fmuType {fmuType}); returning NULL"
            ));
            return std::ptr::null_mut();
        }
        // SAFETY: as above.
        let guid = unsafe { string(fmuGUID) };
        // SAFETY: as above.
        let location = unsafe { string(fmuResourceLocation) };
        common::instantiate(
            catalog,
            FmiVersion::Fmi2,
            F,
            name.as_deref(),
            guid.as_deref(),
            fmi2_resource_dir(location.as_deref()),
            log,
        )
    })
}

pub unsafe fn fmi2FreeInstance(c: fmi2Component) {
    // SAFETY: the importer passes NULL or a live handle from fmi2Instantiate, not used afterwards.
    boundary((), || unsafe { common::free_instance(c) })
}

// ---- Initialization, termination, reset ---------------------------------------------------------

pub unsafe fn fmi2SetupExperiment(
    c: fmi2Component,
    _toleranceDefined: fmi2Boolean,
    _tolerance: fmi2Real,
    startTime: fmi2Real,
    stopTimeDefined: fmi2Boolean,
    stopTime: fmi2Real,
) -> fmi2Status {
    run(
        c,
        "fmi2SetupExperiment",
        allowed::SETUP_EXPERIMENT,
        |inst| inst.setup_experiment(startTime, (stopTimeDefined != 0).then_some(stopTime)),
    )
}

pub unsafe fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
    run(
        c,
        "fmi2EnterInitializationMode",
        allowed::ENTER_INITIALIZATION_MODE,
        Instance::enter_initialization,
    )
}

pub unsafe fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
    run(
        c,
        "fmi2ExitInitializationMode",
        allowed::EXIT_INITIALIZATION_MODE,
        |inst| inst.exit_initialization_in("fmi2ExitInitializationMode"),
    )
}

pub unsafe fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
    run(c, "fmi2Terminate", allowed::TERMINATE, Instance::terminate)
}

pub unsafe fn fmi2Reset(c: fmi2Component) -> fmi2Status {
    run(c, "fmi2Reset", allowed::RESET, Instance::reset)
}

// ---- Getting and setting variable values --------------------------------------------------------

/// Unpacks `(vr, nvr, value)` of a getter and hands checked slices to `get`.
fn getter<T>(
    c: fmi2Component,
    function: &'static str,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut T,
    get: impl FnOnce(&mut Instance, &[u32], &mut [T]) -> Status,
) -> fmi2Status {
    run(c, function, allowed::GET, |inst| {
        // SAFETY: FMI passes nvr value references and nvr writable values (or nvr = 0).
        let Some(vrs) = (unsafe { slice(vr, nvr) }) else {
            return null_argument(inst, function, "vr");
        };
        // SAFETY: as above.
        let Some(out) = (unsafe { slice_mut(value, nvr) }) else {
            return null_argument(inst, function, "value");
        };
        get(inst, vrs, out)
    })
}

/// Unpacks `(vr, nvr, value)` of a setter and hands checked slices to `set`.
fn setter<T>(
    c: fmi2Component,
    function: &'static str,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const T,
    set: impl FnOnce(&mut Instance, &[u32], &[T]) -> Status,
) -> fmi2Status {
    run(c, function, allowed::SET, |inst| {
        // SAFETY: FMI passes nvr value references and nvr values (or nvr = 0).
        let Some(vrs) = (unsafe { slice(vr, nvr) }) else {
            return null_argument(inst, function, "vr");
        };
        // SAFETY: as above.
        let Some(vals) = (unsafe { slice(value, nvr) }) else {
            return null_argument(inst, function, "value");
        };
        set(inst, vrs, vals)
    })
}

pub unsafe fn fmi2GetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    getter(c, "fmi2GetReal", vr, nvr, value, |inst, vrs, out| {
        inst.get_f64("fmi2GetReal", vrs, out)
    })
}

pub unsafe fn fmi2GetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Integer,
) -> fmi2Status {
    getter(c, "fmi2GetInteger", vr, nvr, value, |inst, vrs, out| {
        inst.get_i32("fmi2GetInteger", vrs, out)
    })
}

/// Booleans are read into a small stack buffer in chunks, so no allocation is needed.
const BOOL_CHUNK: usize = 64;

pub unsafe fn fmi2GetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    getter(c, "fmi2GetBoolean", vr, nvr, value, |inst, vrs, out| {
        let mut buf = [false; BOOL_CHUNK];
        for (vrs, out) in vrs.chunks(BOOL_CHUNK).zip(out.chunks_mut(BOOL_CHUNK)) {
            let s = inst.get_bool("fmi2GetBoolean", vrs, &mut buf[..vrs.len()]);
            if s != Status::Ok {
                return s;
            }
            for (o, b) in out.iter_mut().zip(&buf) {
                *o = c_int::from(*b);
            }
        }
        Status::Ok
    })
}

pub unsafe fn fmi2GetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    getter(c, "fmi2GetString", vr, nvr, value, |inst, vrs, _| {
        inst.refuse_type("fmi2GetString", vrs, "String")
    })
}

pub unsafe fn fmi2SetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    setter(c, "fmi2SetReal", vr, nvr, value, |inst, vrs, vals| {
        inst.set_f64("fmi2SetReal", vrs, vals)
    })
}

pub unsafe fn fmi2SetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    setter(c, "fmi2SetInteger", vr, nvr, value, |inst, vrs, vals| {
        inst.set_i32("fmi2SetInteger", vrs, vals)
    })
}

pub unsafe fn fmi2SetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Boolean,
) -> fmi2Status {
    setter(c, "fmi2SetBoolean", vr, nvr, value, |inst, vrs, vals| {
        // All values are checked before any is written, so a chunked set is only atomic per
        // chunk; more than BOOL_CHUNK Booleans in one call take the allocating path instead.
        if vals.len() <= BOOL_CHUNK {
            let mut buf = [false; BOOL_CHUNK];
            for (b, v) in buf.iter_mut().zip(vals) {
                *b = *v != 0;
            }
            inst.set_bool("fmi2SetBoolean", vrs, &buf[..vals.len()])
        } else {
            let all: Vec<bool> = vals.iter().map(|v| *v != 0).collect();
            inst.set_bool("fmi2SetBoolean", vrs, &all)
        }
    })
}

pub unsafe fn fmi2SetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2String,
) -> fmi2Status {
    setter(c, "fmi2SetString", vr, nvr, value, |inst, vrs, _| {
        inst.refuse_type("fmi2SetString", vrs, "String")
    })
}

// ---- FMU state ----------------------------------------------------------------------------------

pub unsafe fn fmi2GetFMUstate(c: fmi2Component, FMUstate: *mut fmi2FMUstate) -> fmi2Status {
    run(c, "fmi2GetFMUstate", allowed::FMU_STATE, |inst| {
        common::get_fmu_state(inst, "fmi2GetFMUstate", FMUstate)
    })
}

pub unsafe fn fmi2SetFMUstate(c: fmi2Component, FMUstate: fmi2FMUstate) -> fmi2Status {
    run(c, "fmi2SetFMUstate", allowed::FMU_STATE, |inst| {
        common::set_fmu_state(inst, "fmi2SetFMUstate", FMUstate)
    })
}

pub unsafe fn fmi2FreeFMUstate(c: fmi2Component, FMUstate: *mut fmi2FMUstate) -> fmi2Status {
    run(c, "fmi2FreeFMUstate", allowed::FMU_STATE, |inst| {
        common::free_fmu_state(inst, "fmi2FreeFMUstate", FMUstate)
    })
}

pub unsafe fn fmi2SerializedFMUstateSize(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    run(
        c,
        "fmi2SerializedFMUstateSize",
        allowed::FMU_STATE,
        |inst| common::serialized_size(inst, "fmi2SerializedFMUstateSize", FMUstate, size),
    )
}

pub unsafe fn fmi2SerializeFMUstate(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    serializedState: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    run(c, "fmi2SerializeFMUstate", allowed::FMU_STATE, |inst| {
        common::serialize(
            inst,
            "fmi2SerializeFMUstate",
            FMUstate,
            serializedState as *mut u8,
            size,
        )
    })
}

pub unsafe fn fmi2DeSerializeFMUstate(
    c: fmi2Component,
    serializedState: *const fmi2Byte,
    size: usize,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    run(c, "fmi2DeSerializeFMUstate", allowed::FMU_STATE, |inst| {
        common::deserialize(
            inst,
            "fmi2DeSerializeFMUstate",
            serializedState as *const u8,
            size,
            FMUstate,
        )
    })
}

// ---- Directional derivatives --------------------------------------------------------------------

pub unsafe fn fmi2GetDirectionalDerivative(
    c: fmi2Component,
    vUnknown_ref: *const fmi2ValueReference,
    nUnknown: usize,
    vKnown_ref: *const fmi2ValueReference,
    nKnown: usize,
    dvKnown: *const fmi2Real,
    dvUnknown: *mut fmi2Real,
) -> fmi2Status {
    const F: &str = "fmi2GetDirectionalDerivative";
    run(c, F, allowed::DIRECTIONAL_DERIVATIVE, |inst| {
        // SAFETY: FMI passes nUnknown / nKnown references, nKnown seeds, nUnknown outputs.
        let (Some(unknowns), Some(knowns), Some(seed), Some(out)) = (unsafe {
            (
                slice(vUnknown_ref, nUnknown),
                slice(vKnown_ref, nKnown),
                slice(dvKnown, nKnown),
                slice_mut(dvUnknown, nUnknown),
            )
        }) else {
            return null_argument(inst, F, "vUnknown_ref, vKnown_ref, dvKnown or dvUnknown");
        };
        inst.derivative(F, unknowns, knowns, seed, out, false)
    })
}

// ---- Model Exchange (not implemented: the symbols exist, the calls log and fail) ------------------

const NO_ME: &str = "not supported: this FMU implements Co-Simulation only";

pub unsafe fn fmi2EnterEventMode(c: fmi2Component) -> fmi2Status {
    boundary(FATAL, || st(refuse(c, "fmi2EnterEventMode", NO_ME)))
}

pub unsafe fn fmi2NewDiscreteStates(
    c: fmi2Component,
    _eventInfo: *mut fmi2EventInfo,
) -> fmi2Status {
    boundary(FATAL, || st(refuse(c, "fmi2NewDiscreteStates", NO_ME)))
}

pub unsafe fn fmi2EnterContinuousTimeMode(c: fmi2Component) -> fmi2Status {
    boundary(FATAL, || {
        st(refuse(c, "fmi2EnterContinuousTimeMode", NO_ME))
    })
}

pub unsafe fn fmi2CompletedIntegratorStep(
    c: fmi2Component,
    _noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
    _enterEventMode: *mut fmi2Boolean,
    _terminateSimulation: *mut fmi2Boolean,
) -> fmi2Status {
    boundary(FATAL, || {
        st(refuse(c, "fmi2CompletedIntegratorStep", NO_ME))
    })
}

pub unsafe fn fmi2SetTime(c: fmi2Component, _time: fmi2Real) -> fmi2Status {
    boundary(FATAL, || st(refuse(c, "fmi2SetTime", NO_ME)))
}

pub unsafe fn fmi2SetContinuousStates(
    c: fmi2Component,
    _x: *const fmi2Real,
    _nx: usize,
) -> fmi2Status {
    boundary(FATAL, || st(refuse(c, "fmi2SetContinuousStates", NO_ME)))
}

pub unsafe fn fmi2GetDerivatives(
    c: fmi2Component,
    _derivatives: *mut fmi2Real,
    _nx: usize,
) -> fmi2Status {
    boundary(FATAL, || st(refuse(c, "fmi2GetDerivatives", NO_ME)))
}

pub unsafe fn fmi2GetEventIndicators(
    c: fmi2Component,
    _eventIndicators: *mut fmi2Real,
    _ni: usize,
) -> fmi2Status {
    boundary(FATAL, || st(refuse(c, "fmi2GetEventIndicators", NO_ME)))
}

pub unsafe fn fmi2GetContinuousStates(
    c: fmi2Component,
    _x: *mut fmi2Real,
    _nx: usize,
) -> fmi2Status {
    boundary(FATAL, || st(refuse(c, "fmi2GetContinuousStates", NO_ME)))
}

pub unsafe fn fmi2GetNominalsOfContinuousStates(
    c: fmi2Component,
    _x_nominal: *mut fmi2Real,
    _nx: usize,
) -> fmi2Status {
    boundary(FATAL, || {
        st(refuse(c, "fmi2GetNominalsOfContinuousStates", NO_ME))
    })
}

// ---- Co-Simulation ------------------------------------------------------------------------------

pub unsafe fn fmi2SetRealInputDerivatives(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _nvr: usize,
    _order: *const fmi2Integer,
    _value: *const fmi2Real,
) -> fmi2Status {
    const F: &str = "fmi2SetRealInputDerivatives";
    run(c, F, allowed::SET_REAL_INPUT_DERIVATIVES, |inst| {
        inst.fail(
            Status::Error,
            &format!("{F}: not supported (canInterpolateInputs = false)"),
        )
    })
}

pub unsafe fn fmi2GetRealOutputDerivatives(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _nvr: usize,
    _order: *const fmi2Integer,
    _value: *mut fmi2Real,
) -> fmi2Status {
    const F: &str = "fmi2GetRealOutputDerivatives";
    run(c, F, allowed::GET_REAL_OUTPUT_DERIVATIVES, |inst| {
        inst.fail(
            Status::Error,
            &format!("{F}: not supported (maxOutputDerivativeOrder = 0)"),
        )
    })
}

pub unsafe fn fmi2DoStep(
    c: fmi2Component,
    currentCommunicationPoint: fmi2Real,
    communicationStepSize: fmi2Real,
    _noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
) -> fmi2Status {
    run(c, "fmi2DoStep", allowed::DO_STEP, |inst| {
        inst.do_step(
            "fmi2DoStep",
            currentCommunicationPoint,
            communicationStepSize,
        )
    })
}

pub unsafe fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
    // Steps are synchronous, so there is never one to cancel: every state is illegal.
    run(c, "fmi2CancelStep", allowed::CANCEL_STEP, |_| Status::Ok)
}

pub unsafe fn fmi2GetStatus(
    c: fmi2Component,
    _s: fmi2StatusKind,
    _value: *mut fmi2Status,
) -> fmi2Status {
    const F: &str = "fmi2GetStatus";
    run(c, F, allowed::GET_STATUS, |inst| {
        inst.fail(
            Status::Discard,
            &format!("{F}: no status available: steps are never pending"),
        )
    })
}

pub unsafe fn fmi2GetRealStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Real,
) -> fmi2Status {
    const F: &str = "fmi2GetRealStatus";
    run(c, F, allowed::GET_STATUS, |inst| {
        if s != fmi2StatusKind_fmi2LastSuccessfulTime {
            return inst.fail(
                Status::Discard,
                &format!("{F}: status kind {s} has no Real value"),
            );
        }
        if value.is_null() {
            return null_argument(inst, F, "value");
        }
        // SAFETY: non-null pointer to the importer's variable.
        unsafe { *value = inst.values().time() };
        Status::Ok
    })
}

pub unsafe fn fmi2GetIntegerStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    _value: *mut fmi2Integer,
) -> fmi2Status {
    const F: &str = "fmi2GetIntegerStatus";
    run(c, F, allowed::GET_STATUS, |inst| {
        inst.fail(
            Status::Discard,
            &format!("{F}: status kind {s} has no Integer value"),
        )
    })
}

pub unsafe fn fmi2GetBooleanStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    const F: &str = "fmi2GetBooleanStatus";
    run(c, F, allowed::GET_STATUS, |inst| {
        if s != fmi2StatusKind_fmi2Terminated {
            return inst.fail(
                Status::Discard,
                &format!("{F}: status kind {s} has no Boolean value"),
            );
        }
        if value.is_null() {
            return null_argument(inst, F, "value");
        }
        // SAFETY: non-null pointer to the importer's variable. The FMU never asks to terminate.
        unsafe { *value = fmi2False as fmi2Boolean };
        Status::Ok
    })
}

pub unsafe fn fmi2GetStringStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    _value: *mut fmi2String,
) -> fmi2Status {
    const F: &str = "fmi2GetStringStatus";
    run(c, F, allowed::GET_STATUS, |inst| {
        inst.fail(
            Status::Discard,
            &format!("{F}: status kind {s} has no String value"),
        )
    })
}

/// Names of every function of the table (for the export tests).
pub const FUNCTIONS: &[&str] = crate::__fmi2_table!(__fmi_names());

//! The FMI 3.0 Co-Simulation C ABI, one implementation per row of the table in [`crate::abi`]
//! (which generates the exported `extern "C"` functions): each
//! unpacks C arguments, guards the call order with [`allowed`] and calls the version-neutral
//! [`Instance`]. Model Exchange, Scheduled Execution, event mode, clocks and configuration mode
//! are not declared; their functions exist and log an Error.

#![allow(non_snake_case)]
// Every export is `unsafe extern "C"`: its safety contract is the FMI 3.0 calling convention
// (valid pointers and lengths as the standard defines them, one thread per instance at a time).
#![allow(clippy::missing_safety_doc)]
// The argument lists are the C signatures of the standard.
#![allow(clippy::too_many_arguments)]

use std::ffi::c_char;

use fmi_sys::fmi3::*;

use super::common;
use super::description::FmiVersion;
use super::ffi::{boundary, call, null_argument, refuse, slice, slice_mut, string, ANY_MODE};
use super::instance::{Instance, Mode, ModeMask};
use super::logger::{Logger, Sink};
use super::registry::Catalog;
use super::resources::fmi3_resource_dir;
use super::status::Status;
use super::variables::Causality;

/// The allowed-state table of FMI 3.0 Co-Simulation (standard §4.2.4 / §2.3), one mask per
/// function. Event mode, configuration modes and intermediate update never occur; the
/// standard's consequence of Error (and our Terminated) is [`Mode::Terminated`].
pub mod allowed {
    use super::*;
    const I: ModeMask = Mode::Instantiated.bit();
    const N: ModeMask = Mode::InitializationMode.bit();
    const S: ModeMask = Mode::StepMode.bit();
    const T: ModeMask = Mode::Terminated.bit();

    pub const SET_DEBUG_LOGGING: ModeMask = ANY_MODE;
    pub const ENTER_INITIALIZATION_MODE: ModeMask = I;
    pub const EXIT_INITIALIZATION_MODE: ModeMask = N;
    pub const TERMINATE: ModeMask = S;
    pub const RESET: ModeMask = ANY_MODE;
    pub const GET: ModeMask = I | N | S | T;
    pub const SET: ModeMask = I | N | S;
    pub const DEPENDENCIES: ModeMask = ANY_MODE;
    pub const FMU_STATE: ModeMask = ANY_MODE;
    pub const DERIVATIVES: ModeMask = N | S | T;
    pub const GET_OUTPUT_DERIVATIVES: ModeMask = S | T;
    pub const DO_STEP: ModeMask = S;
    /// Step mode is entered from event mode, which this FMU never uses.
    pub const ENTER_STEP_MODE: ModeMask = 0;
}

fn st(s: Status) -> fmi3Status {
    s.to_fmi3()
}

const FATAL: fmi3Status = fmi3Status_fmi3Fatal;

fn run(
    instance: fmi3Instance,
    function: &'static str,
    mask: ModeMask,
    body: impl FnOnce(&mut Instance) -> Status,
) -> fmi3Status {
    boundary(FATAL, || st(call(instance, function, mask, body)))
}

fn unsupported(instance: fmi3Instance, function: &'static str, why: &str) -> fmi3Status {
    boundary(FATAL, || st(refuse(instance, function, why)))
}

// ---- Inquire version, logging -------------------------------------------------------------------

pub unsafe fn fmi3GetVersion() -> *const c_char {
    c"3.0".as_ptr()
}

pub unsafe fn fmi3SetDebugLogging(
    instance: fmi3Instance,
    loggingOn: fmi3Boolean,
    nCategories: usize,
    categories: *const fmi3String,
) -> fmi3Status {
    run(
        instance,
        "fmi3SetDebugLogging",
        allowed::SET_DEBUG_LOGGING,
        |inst| {
            common::set_debug_logging(
                inst,
                "fmi3SetDebugLogging",
                loggingOn,
                categories,
                nCategories,
            )
        },
    )
}

// ---- Creation and destruction -------------------------------------------------------------------

fn logger(env: fmi3InstanceEnvironment, log: fmi3LogMessageCallback, on: bool) -> Option<Logger> {
    log.map(|log| Logger::new(Sink::Fmi3 { log, env }, on))
}

pub unsafe fn fmi3InstantiateModelExchange(
    _catalog: &'static Catalog,
    _instanceName: fmi3String,
    _instantiationToken: fmi3String,
    _resourcePath: fmi3String,
    _visible: fmi3Boolean,
    loggingOn: fmi3Boolean,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
) -> fmi3Instance {
    boundary(std::ptr::null_mut(), || {
        let why = "fmi3InstantiateModelExchange: this FMU implements Co-Simulation only; \
                   returning NULL";
        match logger(instanceEnvironment, logMessage, loggingOn) {
            Some(log) => log.error(why),
            None => eprintln!("{why}"),
        }
        std::ptr::null_mut()
    })
}

pub unsafe fn fmi3InstantiateCoSimulation(
    catalog: &'static Catalog,
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    resourcePath: fmi3String,
    _visible: fmi3Boolean,
    loggingOn: fmi3Boolean,
    _eventModeUsed: fmi3Boolean,
    _earlyReturnAllowed: fmi3Boolean,
    _requiredIntermediateVariables: *const fmi3ValueReference,
    _nRequiredIntermediateVariables: usize,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
    _intermediateUpdate: fmi3IntermediateUpdateCallback,
) -> fmi3Instance {
    // eventModeUsed is allowed and harmless: this FMU has no events, so it never asks for event
    // mode. Intermediate update is not provided (providesIntermediateUpdate = false).
    boundary(std::ptr::null_mut(), || {
        const F: &str = "fmi3InstantiateCoSimulation";
        let log = match logger(instanceEnvironment, logMessage, loggingOn) {
            Some(log) => log,
            // FMI 3 allows a NULL logMessage: the instance then logs nothing.
            None => Logger::new(Sink::None, false),
        };
        // SAFETY: NULL or NUL-terminated strings from the importer, valid during the call.
        let (name, token, path) = unsafe {
            (
                string(instanceName),
                string(instantiationToken),
                string(resourcePath),
            )
        };
        common::instantiate(
            catalog,
            FmiVersion::Fmi3,
            F,
            name.as_deref(),
            token.as_deref(),
            Ok(fmi3_resource_dir(path.as_deref())),
            log,
        )
    })
}

pub unsafe fn fmi3InstantiateScheduledExecution(
    _catalog: &'static Catalog,
    _instanceName: fmi3String,
    _instantiationToken: fmi3String,
    _resourcePath: fmi3String,
    _visible: fmi3Boolean,
    loggingOn: fmi3Boolean,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
    _clockUpdate: fmi3ClockUpdateCallback,
    _lockPreemption: fmi3LockPreemptionCallback,
    _unlockPreemption: fmi3UnlockPreemptionCallback,
) -> fmi3Instance {
    boundary(std::ptr::null_mut(), || {
        let why = "fmi3InstantiateScheduledExecution: this FMU implements Co-Simulation only; \
                   returning NULL";
        match logger(instanceEnvironment, logMessage, loggingOn) {
            Some(log) => log.error(why),
            None => eprintln!("{why}"),
        }
        std::ptr::null_mut()
    })
}

pub unsafe fn fmi3FreeInstance(instance: fmi3Instance) {
    // SAFETY: the importer passes NULL or a live handle, not used afterwards.
    boundary((), || unsafe { common::free_instance(instance) })
}

// ---- Initialization, termination, reset ---------------------------------------------------------

pub unsafe fn fmi3EnterInitializationMode(
    instance: fmi3Instance,
    _toleranceDefined: fmi3Boolean,
    _tolerance: fmi3Float64,
    startTime: fmi3Float64,
    stopTimeDefined: fmi3Boolean,
    stopTime: fmi3Float64,
) -> fmi3Status {
    run(
        instance,
        "fmi3EnterInitializationMode",
        allowed::ENTER_INITIALIZATION_MODE,
        |inst| match inst.setup_experiment(startTime, stopTimeDefined.then_some(stopTime)) {
            Status::Ok => inst.enter_initialization(),
            failed => failed,
        },
    )
}

pub unsafe fn fmi3ExitInitializationMode(instance: fmi3Instance) -> fmi3Status {
    run(
        instance,
        "fmi3ExitInitializationMode",
        allowed::EXIT_INITIALIZATION_MODE,
        |inst| inst.exit_initialization_in("fmi3ExitInitializationMode"),
    )
}

pub unsafe fn fmi3EnterEventMode(instance: fmi3Instance) -> fmi3Status {
    unsupported(
        instance,
        "fmi3EnterEventMode",
        "not supported (hasEventMode = false)",
    )
}

pub unsafe fn fmi3Terminate(instance: fmi3Instance) -> fmi3Status {
    run(
        instance,
        "fmi3Terminate",
        allowed::TERMINATE,
        Instance::terminate,
    )
}

pub unsafe fn fmi3Reset(instance: fmi3Instance) -> fmi3Status {
    run(instance, "fmi3Reset", allowed::RESET, Instance::reset)
}

// ---- Getting and setting variable values --------------------------------------------------------

/// Checks `nValues == nValueReferences` (all variables are scalars).
fn scalar_count(inst: &Instance, function: &str, nvr: usize, nvalues: usize) -> Result<(), Status> {
    if nvr == nvalues {
        Ok(())
    } else {
        Err(inst.fail(
            Status::Error,
            &format!("{function}: nValues = {nvalues} but {nvr} scalar value references"),
        ))
    }
}

fn getter<T>(
    instance: fmi3Instance,
    function: &'static str,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *mut T,
    nvalues: usize,
    get: impl FnOnce(&mut Instance, &[u32], &mut [T]) -> Status,
) -> fmi3Status {
    run(instance, function, allowed::GET, |inst| {
        if let Err(s) = scalar_count(inst, function, nvr, nvalues) {
            return s;
        }
        // SAFETY: FMI passes nvr value references and nValues (= nvr) writable values.
        let Some(vrs) = (unsafe { slice(vr, nvr) }) else {
            return null_argument(inst, function, "valueReferences");
        };
        // SAFETY: as above.
        let Some(out) = (unsafe { slice_mut(values, nvr) }) else {
            return null_argument(inst, function, "values");
        };
        get(inst, vrs, out)
    })
}

fn setter<T>(
    instance: fmi3Instance,
    function: &'static str,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *const T,
    nvalues: usize,
    set: impl FnOnce(&mut Instance, &[u32], &[T]) -> Status,
) -> fmi3Status {
    run(instance, function, allowed::SET, |inst| {
        if let Err(s) = scalar_count(inst, function, nvr, nvalues) {
            return s;
        }
        // SAFETY: FMI passes nvr value references and nValues (= nvr) values.
        let Some(vrs) = (unsafe { slice(vr, nvr) }) else {
            return null_argument(inst, function, "valueReferences");
        };
        // SAFETY: as above.
        let Some(vals) = (unsafe { slice(values, nvr) }) else {
            return null_argument(inst, function, "values");
        };
        set(inst, vrs, vals)
    })
}

pub unsafe fn fmi3GetFloat64(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Float64,
    nValues: usize,
) -> fmi3Status {
    const F: &str = "fmi3GetFloat64";
    getter(
        instance,
        F,
        valueReferences,
        nValueReferences,
        values,
        nValues,
        |inst, v, o| inst.get_f64(F, v, o),
    )
}

pub unsafe fn fmi3GetInt32(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Int32,
    nValues: usize,
) -> fmi3Status {
    const F: &str = "fmi3GetInt32";
    getter(
        instance,
        F,
        valueReferences,
        nValueReferences,
        values,
        nValues,
        |inst, v, o| inst.get_i32(F, v, o),
    )
}

pub unsafe fn fmi3GetBoolean(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Boolean,
    nValues: usize,
) -> fmi3Status {
    const F: &str = "fmi3GetBoolean";
    getter(
        instance,
        F,
        valueReferences,
        nValueReferences,
        values,
        nValues,
        |inst, v, o| inst.get_bool(F, v, o),
    )
}

pub unsafe fn fmi3SetFloat64(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Float64,
    nValues: usize,
) -> fmi3Status {
    const F: &str = "fmi3SetFloat64";
    setter(
        instance,
        F,
        valueReferences,
        nValueReferences,
        values,
        nValues,
        |inst, v, x| inst.set_f64(F, v, x),
    )
}

pub unsafe fn fmi3SetInt32(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Int32,
    nValues: usize,
) -> fmi3Status {
    const F: &str = "fmi3SetInt32";
    setter(
        instance,
        F,
        valueReferences,
        nValueReferences,
        values,
        nValues,
        |inst, v, x| inst.set_i32(F, v, x),
    )
}

/// Largest Boolean set handled without allocation.
const BOOL_CHUNK: usize = 64;

pub unsafe fn fmi3SetBoolean(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Boolean,
    nValues: usize,
) -> fmi3Status {
    const F: &str = "fmi3SetBoolean";
    // Read as bytes: a C caller may pass bytes other than 0/1, which are no valid Rust `bool`.
    setter(
        instance,
        F,
        valueReferences,
        nValueReferences,
        values as *const u8,
        nValues,
        |inst, v, bytes| {
            if bytes.len() <= BOOL_CHUNK {
                let mut buf = [false; BOOL_CHUNK];
                for (b, x) in buf.iter_mut().zip(bytes) {
                    *b = *x != 0;
                }
                inst.set_bool(F, v, &buf[..bytes.len()])
            } else {
                let all: Vec<bool> = bytes.iter().map(|x| *x != 0).collect();
                inst.set_bool(F, v, &all)
            }
        },
    )
}

/// Getters and setters of types no model variable has: `n = 0` is OK, anything else is refused
/// naming the variable's real type (or the unknown value reference).
macro_rules! absent_type {
    ($get:ident, $set:ident, $t:ty, $name:literal) => {
        pub unsafe fn $get(
            instance: fmi3Instance,
            valueReferences: *const fmi3ValueReference,
            nValueReferences: usize,
            values: *mut $t,
            nValues: usize,
        ) -> fmi3Status {
            const F: &str = stringify!($get);
            getter(
                instance,
                F,
                valueReferences,
                nValueReferences,
                values,
                nValues,
                |inst, v, _| inst.refuse_type(F, v, $name),
            )
        }

        pub unsafe fn $set(
            instance: fmi3Instance,
            valueReferences: *const fmi3ValueReference,
            nValueReferences: usize,
            values: *const $t,
            nValues: usize,
        ) -> fmi3Status {
            const F: &str = stringify!($set);
            setter(
                instance,
                F,
                valueReferences,
                nValueReferences,
                values,
                nValues,
                |inst, v, _| inst.refuse_type(F, v, $name),
            )
        }
    };
}

absent_type!(fmi3GetFloat32, fmi3SetFloat32, fmi3Float32, "Float32");
absent_type!(fmi3GetInt8, fmi3SetInt8, fmi3Int8, "Int8");
absent_type!(fmi3GetUInt8, fmi3SetUInt8, fmi3UInt8, "UInt8");
absent_type!(fmi3GetInt16, fmi3SetInt16, fmi3Int16, "Int16");
absent_type!(fmi3GetUInt16, fmi3SetUInt16, fmi3UInt16, "UInt16");
absent_type!(fmi3GetUInt32, fmi3SetUInt32, fmi3UInt32, "UInt32");
absent_type!(fmi3GetInt64, fmi3SetInt64, fmi3Int64, "Int64");
absent_type!(fmi3GetUInt64, fmi3SetUInt64, fmi3UInt64, "UInt64");
absent_type!(fmi3GetString, fmi3SetString, fmi3String, "String");

pub unsafe fn fmi3GetBinary(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    _valueSizes: *mut usize,
    values: *mut fmi3Binary,
    nValues: usize,
) -> fmi3Status {
    const F: &str = "fmi3GetBinary";
    getter(
        instance,
        F,
        valueReferences,
        nValueReferences,
        values,
        nValues,
        |inst, v, _| inst.refuse_type(F, v, "Binary"),
    )
}

pub unsafe fn fmi3SetBinary(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    _valueSizes: *const usize,
    values: *const fmi3Binary,
    nValues: usize,
) -> fmi3Status {
    const F: &str = "fmi3SetBinary";
    setter(
        instance,
        F,
        valueReferences,
        nValueReferences,
        values,
        nValues,
        |inst, v, _| inst.refuse_type(F, v, "Binary"),
    )
}

pub unsafe fn fmi3GetClock(
    instance: fmi3Instance,
    _valueReferences: *const fmi3ValueReference,
    _nValueReferences: usize,
    _values: *mut fmi3Clock,
) -> fmi3Status {
    unsupported(instance, "fmi3GetClock", "this FMU has no clocks")
}

pub unsafe fn fmi3SetClock(
    instance: fmi3Instance,
    _valueReferences: *const fmi3ValueReference,
    _nValueReferences: usize,
    _values: *const fmi3Clock,
) -> fmi3Status {
    unsupported(instance, "fmi3SetClock", "this FMU has no clocks")
}

// ---- Variable dependencies ----------------------------------------------------------------------

/// The declared direct dependencies of `vr` (outputs only; others have none).
fn dependencies(inst: &Instance, function: &str, vr: u32) -> Result<&'static [u32], Status> {
    let prepared: &'static super::registry::Prepared = inst.prepared;
    match prepared.variable(vr) {
        None => Err(inst.fail(
            Status::Error,
            &format!("{function}: unknown value reference {vr}"),
        )),
        Some(v) if v.causality == Causality::Output => Ok(v.depends_on),
        Some(_) => Ok(&[]),
    }
}

pub unsafe fn fmi3GetNumberOfVariableDependencies(
    instance: fmi3Instance,
    valueReference: fmi3ValueReference,
    nDependencies: *mut usize,
) -> fmi3Status {
    const F: &str = "fmi3GetNumberOfVariableDependencies";
    run(instance, F, allowed::DEPENDENCIES, |inst| {
        if nDependencies.is_null() {
            return null_argument(inst, F, "nDependencies");
        }
        match dependencies(inst, F, valueReference) {
            Ok(deps) => {
                // SAFETY: non-null pointer to the importer's variable.
                unsafe { *nDependencies = deps.len() };
                Status::Ok
            }
            Err(s) => s,
        }
    })
}

pub unsafe fn fmi3GetVariableDependencies(
    instance: fmi3Instance,
    dependent: fmi3ValueReference,
    elementIndicesOfDependent: *mut usize,
    independents: *mut fmi3ValueReference,
    elementIndicesOfIndependents: *mut usize,
    dependencyKinds: *mut fmi3DependencyKind,
    nDependencies: usize,
) -> fmi3Status {
    const F: &str = "fmi3GetVariableDependencies";
    run(instance, F, allowed::DEPENDENCIES, |inst| {
        let deps = match dependencies(inst, F, dependent) {
            Ok(d) => d,
            Err(s) => return s,
        };
        if nDependencies != deps.len() {
            return inst.fail(
                Status::Error,
                &format!(
                    "{F}: nDependencies = {nDependencies}, but vr {dependent} has {}",
                    deps.len()
                ),
            );
        }
        // SAFETY: FMI passes four arrays of nDependencies elements (or nDependencies = 0).
        let arrays = unsafe {
            (
                slice_mut(elementIndicesOfDependent, nDependencies),
                slice_mut(independents, nDependencies),
                slice_mut(elementIndicesOfIndependents, nDependencies),
                slice_mut(dependencyKinds, nDependencies),
            )
        };
        let (Some(e_dep), Some(ind), Some(e_ind), Some(kinds)) = arrays else {
            return null_argument(inst, F, "one of the output arrays");
        };
        for (i, vr) in deps.iter().enumerate() {
            e_dep[i] = 0;
            ind[i] = *vr;
            e_ind[i] = 0;
            kinds[i] = fmi3DependencyKind_fmi3Dependent;
        }
        Status::Ok
    })
}

// ---- FMU state ----------------------------------------------------------------------------------

pub unsafe fn fmi3GetFMUState(instance: fmi3Instance, FMUState: *mut fmi3FMUState) -> fmi3Status {
    run(instance, "fmi3GetFMUState", allowed::FMU_STATE, |inst| {
        common::get_fmu_state(inst, "fmi3GetFMUState", FMUState)
    })
}

pub unsafe fn fmi3SetFMUState(instance: fmi3Instance, FMUState: fmi3FMUState) -> fmi3Status {
    run(instance, "fmi3SetFMUState", allowed::FMU_STATE, |inst| {
        common::set_fmu_state(inst, "fmi3SetFMUState", FMUState)
    })
}

pub unsafe fn fmi3FreeFMUState(instance: fmi3Instance, FMUState: *mut fmi3FMUState) -> fmi3Status {
    run(instance, "fmi3FreeFMUState", allowed::FMU_STATE, |inst| {
        common::free_fmu_state(inst, "fmi3FreeFMUState", FMUState)
    })
}

pub unsafe fn fmi3SerializedFMUStateSize(
    instance: fmi3Instance,
    FMUState: fmi3FMUState,
    size: *mut usize,
) -> fmi3Status {
    run(
        instance,
        "fmi3SerializedFMUStateSize",
        allowed::FMU_STATE,
        |inst| common::serialized_size(inst, "fmi3SerializedFMUStateSize", FMUState, size),
    )
}

pub unsafe fn fmi3SerializeFMUState(
    instance: fmi3Instance,
    FMUState: fmi3FMUState,
    serializedState: *mut fmi3Byte,
    size: usize,
) -> fmi3Status {
    run(
        instance,
        "fmi3SerializeFMUState",
        allowed::FMU_STATE,
        |inst| {
            common::serialize(
                inst,
                "fmi3SerializeFMUState",
                FMUState,
                serializedState,
                size,
            )
        },
    )
}

pub unsafe fn fmi3DeserializeFMUState(
    instance: fmi3Instance,
    serializedState: *const fmi3Byte,
    size: usize,
    FMUState: *mut fmi3FMUState,
) -> fmi3Status {
    run(
        instance,
        "fmi3DeserializeFMUState",
        allowed::FMU_STATE,
        |inst| {
            common::deserialize(
                inst,
                "fmi3DeserializeFMUState",
                serializedState,
                size,
                FMUState,
            )
        },
    )
}

// ---- Derivatives --------------------------------------------------------------------------------

#[allow(clippy::too_many_arguments)]
fn derivative(
    instance: fmi3Instance,
    function: &'static str,
    unknowns: *const fmi3ValueReference,
    n_unknowns: usize,
    knowns: *const fmi3ValueReference,
    n_knowns: usize,
    seed: *const fmi3Float64,
    n_seed: usize,
    sensitivity: *mut fmi3Float64,
    n_sensitivity: usize,
    adjoint: bool,
) -> fmi3Status {
    run(instance, function, allowed::DERIVATIVES, |inst| {
        let (want_seed, want_sens) = if adjoint {
            (n_unknowns, n_knowns)
        } else {
            (n_knowns, n_unknowns)
        };
        if n_seed != want_seed || n_sensitivity != want_sens {
            return inst.fail(
                Status::Error,
                &format!(
                    "{function}: nSeed = {n_seed}, nSensitivity = {n_sensitivity}, expected \
                     {want_seed} and {want_sens} for scalar variables"
                ),
            );
        }
        // SAFETY: FMI passes arrays of the lengths checked above (or length 0).
        let arrays = unsafe {
            (
                slice(unknowns, n_unknowns),
                slice(knowns, n_knowns),
                slice(seed, n_seed),
                slice_mut(sensitivity, n_sensitivity),
            )
        };
        let (Some(u), Some(k), Some(s), Some(out)) = arrays else {
            return null_argument(inst, function, "unknowns, knowns, seed or sensitivity");
        };
        inst.derivative(function, u, k, s, out, adjoint)
    })
}

pub unsafe fn fmi3GetDirectionalDerivative(
    instance: fmi3Instance,
    unknowns: *const fmi3ValueReference,
    nUnknowns: usize,
    knowns: *const fmi3ValueReference,
    nKnowns: usize,
    seed: *const fmi3Float64,
    nSeed: usize,
    sensitivity: *mut fmi3Float64,
    nSensitivity: usize,
) -> fmi3Status {
    derivative(
        instance,
        "fmi3GetDirectionalDerivative",
        unknowns,
        nUnknowns,
        knowns,
        nKnowns,
        seed,
        nSeed,
        sensitivity,
        nSensitivity,
        false,
    )
}

pub unsafe fn fmi3GetAdjointDerivative(
    instance: fmi3Instance,
    unknowns: *const fmi3ValueReference,
    nUnknowns: usize,
    knowns: *const fmi3ValueReference,
    nKnowns: usize,
    seed: *const fmi3Float64,
    nSeed: usize,
    sensitivity: *mut fmi3Float64,
    nSensitivity: usize,
) -> fmi3Status {
    derivative(
        instance,
        "fmi3GetAdjointDerivative",
        unknowns,
        nUnknowns,
        knowns,
        nKnowns,
        seed,
        nSeed,
        sensitivity,
        nSensitivity,
        true,
    )
}

// ---- Configuration mode, clocks (not declared) --------------------------------------------------

const NO_CONFIG: &str = "not supported: this FMU has no structural parameters";
const NO_CLOCKS: &str = "not supported: this FMU has no clocks";
const NO_ME: &str = "not supported: this FMU implements Co-Simulation only";

pub unsafe fn fmi3EnterConfigurationMode(instance: fmi3Instance) -> fmi3Status {
    unsupported(instance, "fmi3EnterConfigurationMode", NO_CONFIG)
}

pub unsafe fn fmi3ExitConfigurationMode(instance: fmi3Instance) -> fmi3Status {
    unsupported(instance, "fmi3ExitConfigurationMode", NO_CONFIG)
}

pub unsafe fn fmi3GetIntervalDecimal(
    instance: fmi3Instance,
    _valueReferences: *const fmi3ValueReference,
    _nValueReferences: usize,
    _intervals: *mut fmi3Float64,
    _qualifiers: *mut fmi3IntervalQualifier,
) -> fmi3Status {
    unsupported(instance, "fmi3GetIntervalDecimal", NO_CLOCKS)
}

pub unsafe fn fmi3GetIntervalFraction(
    instance: fmi3Instance,
    _valueReferences: *const fmi3ValueReference,
    _nValueReferences: usize,
    _counters: *mut fmi3UInt64,
    _resolutions: *mut fmi3UInt64,
    _qualifiers: *mut fmi3IntervalQualifier,
) -> fmi3Status {
    unsupported(instance, "fmi3GetIntervalFraction", NO_CLOCKS)
}

pub unsafe fn fmi3GetShiftDecimal(
    instance: fmi3Instance,
    _valueReferences: *const fmi3ValueReference,
    _nValueReferences: usize,
    _shifts: *mut fmi3Float64,
) -> fmi3Status {
    unsupported(instance, "fmi3GetShiftDecimal", NO_CLOCKS)
}

pub unsafe fn fmi3GetShiftFraction(
    instance: fmi3Instance,
    _valueReferences: *const fmi3ValueReference,
    _nValueReferences: usize,
    _counters: *mut fmi3UInt64,
    _resolutions: *mut fmi3UInt64,
) -> fmi3Status {
    unsupported(instance, "fmi3GetShiftFraction", NO_CLOCKS)
}

pub unsafe fn fmi3SetIntervalDecimal(
    instance: fmi3Instance,
    _valueReferences: *const fmi3ValueReference,
    _nValueReferences: usize,
    _intervals: *const fmi3Float64,
) -> fmi3Status {
    unsupported(instance, "fmi3SetIntervalDecimal", NO_CLOCKS)
}

pub unsafe fn fmi3SetIntervalFraction(
    instance: fmi3Instance,
    _valueReferences: *const fmi3ValueReference,
    _nValueReferences: usize,
    _counters: *const fmi3UInt64,
    _resolutions: *const fmi3UInt64,
) -> fmi3Status {
    unsupported(instance, "fmi3SetIntervalFraction", NO_CLOCKS)
}

pub unsafe fn fmi3SetShiftDecimal(
    instance: fmi3Instance,
    _valueReferences: *const fmi3ValueReference,
    _nValueReferences: usize,
    _shifts: *const fmi3Float64,
) -> fmi3Status {
    unsupported(instance, "fmi3SetShiftDecimal", NO_CLOCKS)
}

pub unsafe fn fmi3SetShiftFraction(
    instance: fmi3Instance,
    _valueReferences: *const fmi3ValueReference,
    _nValueReferences: usize,
    _counters: *const fmi3UInt64,
    _resolutions: *const fmi3UInt64,
) -> fmi3Status {
    unsupported(instance, "fmi3SetShiftFraction", NO_CLOCKS)
}

pub unsafe fn fmi3EvaluateDiscreteStates(instance: fmi3Instance) -> fmi3Status {
    unsupported(instance, "fmi3EvaluateDiscreteStates", NO_CLOCKS)
}

pub unsafe fn fmi3UpdateDiscreteStates(
    instance: fmi3Instance,
    _discreteStatesNeedUpdate: *mut fmi3Boolean,
    _terminateSimulation: *mut fmi3Boolean,
    _nominalsOfContinuousStatesChanged: *mut fmi3Boolean,
    _valuesOfContinuousStatesChanged: *mut fmi3Boolean,
    _nextEventTimeDefined: *mut fmi3Boolean,
    _nextEventTime: *mut fmi3Float64,
) -> fmi3Status {
    unsupported(
        instance,
        "fmi3UpdateDiscreteStates",
        "not supported (hasEventMode = false)",
    )
}

// ---- Model Exchange (not declared) --------------------------------------------------------------

pub unsafe fn fmi3EnterContinuousTimeMode(instance: fmi3Instance) -> fmi3Status {
    unsupported(instance, "fmi3EnterContinuousTimeMode", NO_ME)
}

pub unsafe fn fmi3CompletedIntegratorStep(
    instance: fmi3Instance,
    _noSetFMUStatePriorToCurrentPoint: fmi3Boolean,
    _enterEventMode: *mut fmi3Boolean,
    _terminateSimulation: *mut fmi3Boolean,
) -> fmi3Status {
    unsupported(instance, "fmi3CompletedIntegratorStep", NO_ME)
}

pub unsafe fn fmi3SetTime(instance: fmi3Instance, _time: fmi3Float64) -> fmi3Status {
    unsupported(instance, "fmi3SetTime", NO_ME)
}

pub unsafe fn fmi3SetContinuousStates(
    instance: fmi3Instance,
    _continuousStates: *const fmi3Float64,
    _nContinuousStates: usize,
) -> fmi3Status {
    unsupported(instance, "fmi3SetContinuousStates", NO_ME)
}

pub unsafe fn fmi3GetContinuousStateDerivatives(
    instance: fmi3Instance,
    _derivatives: *mut fmi3Float64,
    _nContinuousStates: usize,
) -> fmi3Status {
    unsupported(instance, "fmi3GetContinuousStateDerivatives", NO_ME)
}

pub unsafe fn fmi3GetEventIndicators(
    instance: fmi3Instance,
    _eventIndicators: *mut fmi3Float64,
    _nEventIndicators: usize,
) -> fmi3Status {
    unsupported(instance, "fmi3GetEventIndicators", NO_ME)
}

pub unsafe fn fmi3GetContinuousStates(
    instance: fmi3Instance,
    _continuousStates: *mut fmi3Float64,
    _nContinuousStates: usize,
) -> fmi3Status {
    unsupported(instance, "fmi3GetContinuousStates", NO_ME)
}

pub unsafe fn fmi3GetNominalsOfContinuousStates(
    instance: fmi3Instance,
    _nominals: *mut fmi3Float64,
    _nContinuousStates: usize,
) -> fmi3Status {
    unsupported(instance, "fmi3GetNominalsOfContinuousStates", NO_ME)
}

/// Writes 0 to `*n`: a Co-Simulation FMU has neither event indicators nor continuous states
/// visible to the importer.
fn zero_count(instance: fmi3Instance, function: &'static str, n: *mut usize) -> fmi3Status {
    run(instance, function, ANY_MODE, |inst| {
        if n.is_null() {
            return null_argument(inst, function, "count");
        }
        // SAFETY: non-null pointer to the importer's variable.
        unsafe { *n = 0 };
        Status::Ok
    })
}

pub unsafe fn fmi3GetNumberOfEventIndicators(
    instance: fmi3Instance,
    nEventIndicators: *mut usize,
) -> fmi3Status {
    zero_count(instance, "fmi3GetNumberOfEventIndicators", nEventIndicators)
}

pub unsafe fn fmi3GetNumberOfContinuousStates(
    instance: fmi3Instance,
    nContinuousStates: *mut usize,
) -> fmi3Status {
    zero_count(
        instance,
        "fmi3GetNumberOfContinuousStates",
        nContinuousStates,
    )
}

// ---- Co-Simulation ------------------------------------------------------------------------------

pub unsafe fn fmi3EnterStepMode(instance: fmi3Instance) -> fmi3Status {
    run(
        instance,
        "fmi3EnterStepMode",
        allowed::ENTER_STEP_MODE,
        |_| Status::Ok,
    )
}

pub unsafe fn fmi3GetOutputDerivatives(
    instance: fmi3Instance,
    _valueReferences: *const fmi3ValueReference,
    _nValueReferences: usize,
    _orders: *const fmi3Int32,
    _values: *mut fmi3Float64,
    _nValues: usize,
) -> fmi3Status {
    const F: &str = "fmi3GetOutputDerivatives";
    run(instance, F, allowed::GET_OUTPUT_DERIVATIVES, |inst| {
        inst.fail(
            Status::Error,
            &format!("{F}: not supported (maxOutputDerivativeOrder = 0)"),
        )
    })
}

pub unsafe fn fmi3DoStep(
    instance: fmi3Instance,
    currentCommunicationPoint: fmi3Float64,
    communicationStepSize: fmi3Float64,
    _noSetFMUStatePriorToCurrentPoint: fmi3Boolean,
    eventHandlingNeeded: *mut fmi3Boolean,
    terminateSimulation: *mut fmi3Boolean,
    earlyReturn: *mut fmi3Boolean,
    lastSuccessfulTime: *mut fmi3Float64,
) -> fmi3Status {
    const F: &str = "fmi3DoStep";
    run(instance, F, allowed::DO_STEP, |inst| {
        if eventHandlingNeeded.is_null()
            || terminateSimulation.is_null()
            || earlyReturn.is_null()
            || lastSuccessfulTime.is_null()
        {
            return null_argument(
                inst,
                F,
                "eventHandlingNeeded, terminateSimulation, earlyReturn or lastSuccessfulTime",
            );
        }
        let status = inst.do_step(F, currentCommunicationPoint, communicationStepSize);
        // SAFETY: all four pointers are non-null (checked) and point to the importer's variables.
        unsafe {
            *eventHandlingNeeded = false;
            *terminateSimulation = false;
            *earlyReturn = false;
            *lastSuccessfulTime = inst.values().time();
        }
        status
    })
}

pub unsafe fn fmi3ActivateModelPartition(
    instance: fmi3Instance,
    _clockReference: fmi3ValueReference,
    _activationTime: fmi3Float64,
) -> fmi3Status {
    unsupported(
        instance,
        "fmi3ActivateModelPartition",
        "not supported: this FMU implements Co-Simulation only",
    )
}

/// Names of every function of the table (for the export tests).
pub const FUNCTIONS: &[&str] = crate::__fmi3_table!(__fmi_names());

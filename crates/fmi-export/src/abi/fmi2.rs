//! The FMI 2.0 table (Co-Simulation and Model Exchange): one row per function of `fmi2Functions.h` (see
//! [`crate::abi`] for the row kinds), and the few bodies only FMI 2 has.
//!
//! Allowed modes follow the state tables of FMI 2.0 Co-Simulation (standard §4.2.4) and
//! Model Exchange (§3.2.3), the latter for models that declare it
//! ([`ModelInfo::model_exchange`](crate::model::ModelInfo::model_exchange)); a Model Exchange
//! function on a Co-Simulation instance, or on an FMU without Model Exchange, logs an Error.
//! `stepCanceled`/`stepInProgress` never occur (steps are synchronous). A `doStep` the model
//! refuses before computing anything (more internal steps than it allows per call) returns
//! Discard with the time unchanged (`fmi2LastSuccessfulTime` = the communication point): the
//! instance stays in step mode, so the master may retry with a smaller step at once, which is
//! more than the standard's `stepFailed` state requires. The standard's `error` state is
//! [`Mode::Terminated`](crate::instance::Mode::Terminated) here.

#![allow(non_snake_case)]

use std::ffi::c_char;
use std::mem::MaybeUninit;

use fmi_sys::fmi2::*;

use super::ffi::convert::fill;
use super::ffi::string;
use super::modes::{ANY, C, E, I, N, NEVER, S, T};
use super::shared;
use crate::description::FmiVersion;
use crate::instance::{Instance, Interface, ModeMask};
use crate::logger::{Logger, Sink};
use crate::registry::Catalog;
use crate::resources::fmi2_resource_dir;
use crate::status::Status;

/// Getting values, directional derivatives (§3.2.3, §4.2.4: not before initialization).
const GET: ModeMask = N | S | T | E | C;
/// Setting values (which ones, per mode, [`crate::access`] decides).
const SET: ModeMask = I | N | S | E | C;
/// Model Exchange: states, derivatives and indicators can be read once initialization began.
/// (`S` in the mask of a Model Exchange row only lets a Co-Simulation instance, the only one in
/// Step Mode, reach the row's refusal that names the interface.)
const ME_GET: ModeMask = N | E | C | T;

/// The FMI 2.0 table: calls `$crate::$callback! { $pass fmi2 rows… }`, the FMU-state rows
/// added by [`__fmi_state_rows!`](crate::__fmi_state_rows) from the header's names and types.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi2_table {
    ($callback:ident $pass:tt) => {
        $crate::__fmi_state_rows! { $callback $pass fmi2
            (c: fmi2Component, fmi2FMUstate, fmi2Byte) -> fmi2Status
            [fmi2GetFMUstate fmi2SetFMUstate fmi2FreeFMUstate fmi2SerializedFMUstateSize fmi2SerializeFMUstate fmi2DeSerializeFMUstate]
            fmi2GetTypesPlatform() -> *const c_char => text { c"default" };
            fmi2GetVersion() -> *const c_char => text { c"2.0" };
            fmi2SetDebugLogging(c: fmi2Component, loggingOn: fmi2Boolean, nCategories: usize, categories: *const fmi2String) -> fmi2Status
                => call { [ANY] (categories: names[nCategories]) |inst, f| shared::set_debug_logging(inst, f, loggingOn != 0, &categories) };
            fmi2Instantiate(instanceName: fmi2String, fmuType: fmi2Type, fmuGUID: fmi2String, fmuResourceLocation: fmi2String, functions: *const fmi2CallbackFunctions, visible: fmi2Boolean, loggingOn: fmi2Boolean) -> fmi2Component
                => new { |catalog, f| instantiate(catalog, f, instanceName, fmuType, fmuGUID, fmuResourceLocation, functions, loggingOn) };
            fmi2FreeInstance(c: fmi2Component) => free {};

            fmi2SetupExperiment(c: fmi2Component, toleranceDefined: fmi2Boolean, tolerance: fmi2Real, startTime: fmi2Real, stopTimeDefined: fmi2Boolean, stopTime: fmi2Real) -> fmi2Status
                => call { [I] () |inst, f| inst.setup_experiment(startTime, (stopTimeDefined != 0).then_some(stopTime)) };
            fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status => call { [I] () |inst, f| inst.enter_initialization() };
            fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status => call { [N] () |inst, f| inst.exit_initialization_in(f) };
            fmi2Terminate(c: fmi2Component) -> fmi2Status => call { [S | E | C] () |inst, f| inst.terminate() };
            fmi2Reset(c: fmi2Component) -> fmi2Status => call { [ANY] () |inst, f| inst.reset() };

            fmi2GetReal(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *mut fmi2Real) -> fmi2Status
                => call { [GET] (vr: read[nvr], value: write[nvr]) |inst, f| shared::get::<f64, _>(inst, f, vr, value) };
            fmi2GetInteger(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *mut fmi2Integer) -> fmi2Status
                => call { [GET] (vr: read[nvr], value: write[nvr]) |inst, f| shared::get::<i32, _>(inst, f, vr, value) };
            fmi2GetBoolean(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *mut fmi2Boolean) -> fmi2Status
                => call { [GET] (vr: read[nvr], value: write[nvr]) |inst, f| shared::get::<bool, _>(inst, f, vr, value) };
            fmi2GetString(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *mut fmi2String) -> fmi2Status
                => call { [GET] (vr: read[nvr], value: present[nvr]) |inst, f| inst.refuse_type(f, vr, "String") };
            fmi2SetReal(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *const fmi2Real) -> fmi2Status
                => call { [SET] (vr: read[nvr], value: read[nvr]) |inst, f| shared::set::<f64, _>(inst, f, vr, value) };
            fmi2SetInteger(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *const fmi2Integer) -> fmi2Status
                => call { [SET] (vr: read[nvr], value: read[nvr]) |inst, f| shared::set::<i32, _>(inst, f, vr, value) };
            fmi2SetBoolean(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *const fmi2Boolean) -> fmi2Status
                => call { [SET] (vr: read[nvr], value: read[nvr]) |inst, f| shared::set::<bool, _>(inst, f, vr, value) };
            fmi2SetString(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *const fmi2String) -> fmi2Status
                => call { [SET] (vr: read[nvr], value: present[nvr]) |inst, f| inst.refuse_type(f, vr, "String") };

            fmi2GetDirectionalDerivative(c: fmi2Component, vUnknown_ref: *const fmi2ValueReference, nUnknown: usize, vKnown_ref: *const fmi2ValueReference, nKnown: usize, dvKnown: *const fmi2Real, dvUnknown: *mut fmi2Real) -> fmi2Status
                => call { [GET] (vUnknown_ref: read[nUnknown], vKnown_ref: read[nKnown], dvKnown: read[nKnown], dvUnknown: write[nUnknown])
                    |inst, f| shared::derivative(inst, f, vUnknown_ref, vKnown_ref, dvKnown, dvUnknown, false) };

            // Model Exchange (§3.2).
            fmi2EnterEventMode(c: fmi2Component) -> fmi2Status => call { [S | E | C] () |inst, f| inst.enter_event_mode(f) };
            fmi2NewDiscreteStates(c: fmi2Component, eventInfo: *mut fmi2EventInfo) -> fmi2Status
                => call { [S | E] (eventInfo: out) |inst, f| new_discrete_states(inst, f, eventInfo) };
            fmi2EnterContinuousTimeMode(c: fmi2Component) -> fmi2Status => call { [S | E] () |inst, f| inst.enter_continuous_time_mode(f) };
            fmi2CompletedIntegratorStep(c: fmi2Component, noSetFMUStatePriorToCurrentPoint: fmi2Boolean, enterEventMode: *mut fmi2Boolean, terminateSimulation: *mut fmi2Boolean) -> fmi2Status
                => call { [S | C] (enterEventMode: out, terminateSimulation: out) |inst, f| match inst.completed_integrator_step(f) {
                    Ok(event) => {
                        enterEventMode.write(fmi2Boolean::from(event));
                        terminateSimulation.write(fmi2False as fmi2Boolean);
                        Status::Ok
                    }
                    Err(s) => s,
                } };
            fmi2SetTime(c: fmi2Component, time: fmi2Real) -> fmi2Status => call { [S | E | C] () |inst, f| inst.set_time(f, time) };
            fmi2SetContinuousStates(c: fmi2Component, x: *const fmi2Real, nx: usize) -> fmi2Status
                => call { [S | C] (x: read[nx]) |inst, f| inst.set_continuous_states(f, x) };
            fmi2GetDerivatives(c: fmi2Component, derivatives: *mut fmi2Real, nx: usize) -> fmi2Status
                => call { [S | ME_GET] (derivatives: write[nx]) |inst, f| inst.get_derivatives(f, fill(derivatives, 0.0)) };
            fmi2GetEventIndicators(c: fmi2Component, eventIndicators: *mut fmi2Real, ni: usize) -> fmi2Status
                => call { [S | ME_GET] (eventIndicators: write[ni]) |inst, f| inst.get_event_indicators(f, fill(eventIndicators, 0.0)) };
            fmi2GetContinuousStates(c: fmi2Component, x: *mut fmi2Real, nx: usize) -> fmi2Status
                => call { [S | ME_GET] (x: write[nx]) |inst, f| inst.get_continuous_states(f, fill(x, 0.0)) };
            fmi2GetNominalsOfContinuousStates(c: fmi2Component, x_nominal: *mut fmi2Real, nx: usize) -> fmi2Status
                => call { [I | S | ME_GET] (x_nominal: write[nx]) |inst, f| inst.get_nominals(f, fill(x_nominal, 0.0)) };

            fmi2SetRealInputDerivatives(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, order: *const fmi2Integer, value: *const fmi2Real) -> fmi2Status
                => call { [SET] (vr: read[nvr], order: read[nvr], value: read[nvr]) |inst, f| inst.set_input_derivatives(f, vr, order, value) };
            fmi2GetRealOutputDerivatives(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, order: *const fmi2Integer, value: *mut fmi2Real) -> fmi2Status
                => refuse { [S | T] "not supported (maxOutputDerivativeOrder = 0)" };
            fmi2DoStep(c: fmi2Component, currentCommunicationPoint: fmi2Real, communicationStepSize: fmi2Real, noSetFMUStatePriorToCurrentPoint: fmi2Boolean) -> fmi2Status
                => call { [S] () |inst, f| inst.do_step(f, currentCommunicationPoint, communicationStepSize) };
            // Steps are synchronous, so there is never one to cancel.
            fmi2CancelStep(c: fmi2Component) -> fmi2Status => call { [NEVER] () |inst, f| Status::Ok };
            fmi2GetStatus(c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Status) -> fmi2Status
                => refuse { [S | T] Discard "no status available: steps are never pending" };
            fmi2GetRealStatus(c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Real) -> fmi2Status
                => call { [S | T] (value: out) |inst, f| status_value(inst, f, s, fmi2StatusKind_fmi2LastSuccessfulTime, "Real", value, inst.values().time()) };
            fmi2GetIntegerStatus(c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Integer) -> fmi2Status
                => call { [S | T] () |inst, f| no_status(inst, f, s, "Integer") };
            // The FMU never asks to terminate.
            fmi2GetBooleanStatus(c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Boolean) -> fmi2Status
                => call { [S | T] (value: out) |inst, f| status_value(inst, f, s, fmi2StatusKind_fmi2Terminated, "Boolean", value, fmi2False as fmi2Boolean) };
            fmi2GetStringStatus(c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2String) -> fmi2Status
                => call { [S | T] () |inst, f| no_status(inst, f, s, "String") };
        }
    };
}

crate::__fmi2_table!(__fmi_impls());

/// Names of every function of the table (for the export tests).
pub const FUNCTIONS: &[&str] = crate::__fmi2_table!(__fmi_names());

/// `fmi2Instantiate`: unpacks the callbacks and strings and instantiates a Co-Simulation or
/// Model Exchange instance of the catalog's model with that GUID.
///
/// # Safety
/// Each pointer is NULL or valid for the call: `functions` a callback struct, the strings
/// NUL-terminated.
#[allow(clippy::too_many_arguments)]
unsafe fn instantiate(
    catalog: &'static Catalog,
    function: &str,
    instanceName: fmi2String,
    fmuType: fmi2Type,
    fmuGUID: fmi2String,
    fmuResourceLocation: fmi2String,
    functions: *const fmi2CallbackFunctions,
    loggingOn: fmi2Boolean,
) -> fmi2Component {
    // SAFETY: NULL or the importer's callback struct, valid during the call (contract).
    let Some(callbacks) = (unsafe { functions.as_ref() }) else {
        eprintln!("{function}: functions (fmi2CallbackFunctions) is NULL; returning NULL");
        return std::ptr::null_mut();
    };
    let Some(logger) = callbacks.logger else {
        eprintln!("{function}: functions->logger is NULL; returning NULL");
        return std::ptr::null_mut();
    };
    // SAFETY: NULL or NUL-terminated strings (contract).
    let (name, guid, location) = unsafe {
        (
            string(instanceName),
            string(fmuGUID),
            string(fmuResourceLocation),
        )
    };
    let log = Logger::new(
        Sink::Fmi2 {
            log: logger,
            env: callbacks.componentEnvironment,
            instance_name: std::ffi::CString::new(name.as_deref().unwrap_or("").replace('\0', " "))
                .expect("NULs were replaced"),
        },
        loggingOn != 0,
    );
    #[allow(non_upper_case_globals)]
    let interface = match fmuType {
        fmi2Type_fmi2CoSimulation => Interface::CoSimulation,
        fmi2Type_fmi2ModelExchange => Interface::ModelExchange,
        other => {
            log.error(&format!(
                "{function}: fmuType {other} is neither fmi2ModelExchange nor fmi2CoSimulation; \
                 returning NULL"
            ));
            return std::ptr::null_mut();
        }
    };
    shared::instantiate(
        catalog,
        FmiVersion::Fmi2,
        interface,
        function,
        name.as_deref(),
        guid.as_deref(),
        fmi2_resource_dir(location.as_deref()),
        log,
    )
}

/// `fmi2NewDiscreteStates`: one event iteration, reported in `eventInfo` (written on success
/// only).
fn new_discrete_states(
    inst: &mut Instance,
    function: &str,
    event_info: &mut MaybeUninit<fmi2EventInfo>,
) -> Status {
    match inst.update_discrete_states(function) {
        Ok(u) => {
            event_info.write(fmi2EventInfo {
                newDiscreteStatesNeeded: fmi2Boolean::from(u.discrete_states_need_update),
                terminateSimulation: fmi2Boolean::from(u.terminate_simulation),
                nominalsOfContinuousStatesChanged: fmi2False as fmi2Boolean,
                valuesOfContinuousStatesChanged: fmi2Boolean::from(
                    u.values_of_continuous_states_changed,
                ),
                nextEventTimeDefined: fmi2Boolean::from(u.next_event_time.is_some()),
                nextEventTime: u.next_event_time.unwrap_or(0.0),
            });
            Status::Ok
        }
        Err(s) => s,
    }
}

/// `fmi2Get…Status` of the one status kind `kind` that has a value of this type.
#[allow(clippy::too_many_arguments)]
fn status_value<V>(
    inst: &Instance,
    function: &str,
    s: fmi2StatusKind,
    kind: fmi2StatusKind,
    type_name: &str,
    out: &mut MaybeUninit<V>,
    value: V,
) -> Status {
    if s != kind {
        return no_status(inst, function, s, type_name);
    }
    out.write(value);
    Status::Ok
}

/// `fmi2Get…Status` of a status kind without a value of this type.
fn no_status(inst: &Instance, function: &str, s: fmi2StatusKind, type_name: &str) -> Status {
    inst.fail(
        Status::Discard,
        &format!("{function}: status kind {s} has no {type_name} value"),
    )
}

//! The FMI 3.0 table (Co-Simulation and Model Exchange): one row per function of `fmi3Functions.h` (see
//! [`crate::abi`] for the row kinds), and the few bodies only FMI 3 has.
//!
//! Allowed modes follow the state machines of FMI 3.0 Co-Simulation (standard §4.2.4 / §2.3)
//! and Model Exchange (§3.2), the latter for models that declare it
//! ([`ModelInfo::model_exchange`](crate::model::ModelInfo::model_exchange)). Co-Simulation
//! never enters event mode (`hasEventMode = false`); configuration modes and intermediate
//! update never occur; the standard's consequence of Error (and our Terminated) is
//! [`Mode::Terminated`](crate::instance::Mode::Terminated). Scheduled Execution, clocks and
//! configuration mode are not declared; their functions exist and log an Error.

#![allow(non_snake_case)]

use std::ffi::c_char;
use std::mem::MaybeUninit;

use fmi_sys::fmi3::*;

use super::ffi::convert::fill;
use super::ffi::string;
use super::modes::{ANY, C, E, I, N, NEVER, S, T};
use super::shared;
use crate::description::FmiVersion;
use crate::instance::{Instance, Interface, ModeMask};
use crate::logger::{Logger, Sink};
use crate::registry::Catalog;
use crate::resources::fmi3_resource_dir;
use crate::status::Status;
use crate::variables::ValueRef;

/// Getting values (FMI 3 allows it already in Instantiated).
const GET: ModeMask = I | N | S | T | E | C;
/// Setting values (which ones, per mode, [`crate::access`] decides).
const SET: ModeMask = I | N | S | E | C;
/// Derivatives (not before initialization).
const DERIVATIVES: ModeMask = N | S | T | E | C;
/// Model Exchange: states, derivatives and indicators can be read once initialization began.
/// (`S` in the mask of a Model Exchange row only lets a Co-Simulation instance, the only one in
/// Step Mode, reach the row's refusal that names the interface.)
const ME_GET: ModeMask = N | E | C | T;

const NO_CONFIG: &str = "not supported: this FMU has no structural parameters";
const NO_CLOCKS: &str = "not supported: this FMU has no clocks";
const NO_EVENTS: &str = "not supported (hasEventMode = false)";
const NO_SE: &str = "not supported: this FMU implements Co-Simulation and Model Exchange only";

/// The FMI 3.0 table: calls `$crate::$callback! { $pass fmi3 rows… }`, the FMU-state rows
/// added by [`__fmi_state_rows!`](crate::__fmi_state_rows) from the header's names and types.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi3_table {
    ($callback:ident $pass:tt) => {
        $crate::__fmi_state_rows! { $callback $pass fmi3
            (instance: fmi3Instance, fmi3FMUState, fmi3Byte) -> fmi3Status
            [fmi3GetFMUState fmi3SetFMUState fmi3FreeFMUState fmi3SerializedFMUStateSize fmi3SerializeFMUState fmi3DeserializeFMUState]
            fmi3GetVersion() -> *const c_char => text { c"3.0" };
            fmi3SetDebugLogging(instance: fmi3Instance, loggingOn: fmi3Boolean, nCategories: usize, categories: *const fmi3String) -> fmi3Status
                => call { [ANY] (categories: names[nCategories]) |inst, f| shared::set_debug_logging(inst, f, loggingOn, &categories) };
            fmi3InstantiateModelExchange(instanceName: fmi3String, instantiationToken: fmi3String, resourcePath: fmi3String, visible: fmi3Boolean, loggingOn: fmi3Boolean, instanceEnvironment: fmi3InstanceEnvironment, logMessage: fmi3LogMessageCallback) -> fmi3Instance
                => new { |catalog, f| instantiate(catalog, f, Interface::ModelExchange, instanceName, instantiationToken, resourcePath, loggingOn, instanceEnvironment, logMessage) };
            fmi3InstantiateCoSimulation(instanceName: fmi3String, instantiationToken: fmi3String, resourcePath: fmi3String, visible: fmi3Boolean, loggingOn: fmi3Boolean, eventModeUsed: fmi3Boolean, earlyReturnAllowed: fmi3Boolean, requiredIntermediateVariables: *const fmi3ValueReference, nRequiredIntermediateVariables: usize, instanceEnvironment: fmi3InstanceEnvironment, logMessage: fmi3LogMessageCallback, intermediateUpdate: fmi3IntermediateUpdateCallback) -> fmi3Instance
                => new { |catalog, f| instantiate(catalog, f, Interface::CoSimulation, instanceName, instantiationToken, resourcePath, loggingOn, instanceEnvironment, logMessage) };
            fmi3InstantiateScheduledExecution(instanceName: fmi3String, instantiationToken: fmi3String, resourcePath: fmi3String, visible: fmi3Boolean, loggingOn: fmi3Boolean, instanceEnvironment: fmi3InstanceEnvironment, logMessage: fmi3LogMessageCallback, clockUpdate: fmi3ClockUpdateCallback, lockPreemption: fmi3LockPreemptionCallback, unlockPreemption: fmi3UnlockPreemptionCallback) -> fmi3Instance
                => new { |catalog, f| refuse_instantiation(f, loggingOn, instanceEnvironment, logMessage) };
            fmi3FreeInstance(instance: fmi3Instance) => free {};

            fmi3EnterInitializationMode(instance: fmi3Instance, toleranceDefined: fmi3Boolean, tolerance: fmi3Float64, startTime: fmi3Float64, stopTimeDefined: fmi3Boolean, stopTime: fmi3Float64) -> fmi3Status
                => call { [I] () |inst, f| match inst.setup_experiment(startTime, stopTimeDefined.then_some(stopTime)) {
                    Status::Ok => inst.enter_initialization(),
                    failed => failed,
                } };
            fmi3ExitInitializationMode(instance: fmi3Instance) -> fmi3Status => call { [N] () |inst, f| inst.exit_initialization_in(f) };
            // Co-Simulation has no event mode; Model Exchange enters it from Continuous-Time Mode.
            fmi3EnterEventMode(instance: fmi3Instance) -> fmi3Status => call { [S | C] () |inst, f| match inst.interface() {
                    Interface::CoSimulation => inst.fail(Status::Error, &format!("{f}: {NO_EVENTS}")),
                    Interface::ModelExchange => inst.enter_event_mode(f),
                } };
            fmi3Terminate(instance: fmi3Instance) -> fmi3Status => call { [S | E | C] () |inst, f| inst.terminate() };
            fmi3Reset(instance: fmi3Instance) -> fmi3Status => call { [ANY] () |inst, f| inst.reset() };

            fmi3GetFloat64(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *mut fmi3Float64, nValues: usize) -> fmi3Status
                => call { [GET] (valueReferences: read[nValueReferences], values: write[nValues]) |inst, f| shared::get::<f64, _>(inst, f, valueReferences, values) };
            fmi3GetInt32(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *mut fmi3Int32, nValues: usize) -> fmi3Status
                => call { [GET] (valueReferences: read[nValueReferences], values: write[nValues]) |inst, f| shared::get::<i32, _>(inst, f, valueReferences, values) };
            fmi3GetBoolean(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *mut fmi3Boolean, nValues: usize) -> fmi3Status
                => call { [GET] (valueReferences: read[nValueReferences], values: write[nValues]) |inst, f| shared::get::<bool, _>(inst, f, valueReferences, values) };
            fmi3SetFloat64(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *const fmi3Float64, nValues: usize) -> fmi3Status
                => call { [SET] (valueReferences: read[nValueReferences], values: read[nValues]) |inst, f| shared::set::<f64, _>(inst, f, valueReferences, values) };
            fmi3SetInt32(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *const fmi3Int32, nValues: usize) -> fmi3Status
                => call { [SET] (valueReferences: read[nValueReferences], values: read[nValues]) |inst, f| shared::set::<i32, _>(inst, f, valueReferences, values) };
            fmi3SetBoolean(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *const fmi3Boolean, nValues: usize) -> fmi3Status
                => call { [SET] (valueReferences: read[nValueReferences], values: bytes[nValues]) |inst, f| shared::set::<bool, _>(inst, f, valueReferences, values) };
            fmi3GetFloat32(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *mut fmi3Float32, nValues: usize) -> fmi3Status => absent { [GET] "Float32" };
            fmi3SetFloat32(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *const fmi3Float32, nValues: usize) -> fmi3Status => absent { [SET] "Float32" };
            fmi3GetInt8(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *mut fmi3Int8, nValues: usize) -> fmi3Status => absent { [GET] "Int8" };
            fmi3SetInt8(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *const fmi3Int8, nValues: usize) -> fmi3Status => absent { [SET] "Int8" };
            fmi3GetUInt8(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *mut fmi3UInt8, nValues: usize) -> fmi3Status => absent { [GET] "UInt8" };
            fmi3SetUInt8(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *const fmi3UInt8, nValues: usize) -> fmi3Status => absent { [SET] "UInt8" };
            fmi3GetInt16(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *mut fmi3Int16, nValues: usize) -> fmi3Status => absent { [GET] "Int16" };
            fmi3SetInt16(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *const fmi3Int16, nValues: usize) -> fmi3Status => absent { [SET] "Int16" };
            fmi3GetUInt16(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *mut fmi3UInt16, nValues: usize) -> fmi3Status => absent { [GET] "UInt16" };
            fmi3SetUInt16(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *const fmi3UInt16, nValues: usize) -> fmi3Status => absent { [SET] "UInt16" };
            fmi3GetUInt32(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *mut fmi3UInt32, nValues: usize) -> fmi3Status => absent { [GET] "UInt32" };
            fmi3SetUInt32(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *const fmi3UInt32, nValues: usize) -> fmi3Status => absent { [SET] "UInt32" };
            fmi3GetInt64(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *mut fmi3Int64, nValues: usize) -> fmi3Status => absent { [GET] "Int64" };
            fmi3SetInt64(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *const fmi3Int64, nValues: usize) -> fmi3Status => absent { [SET] "Int64" };
            fmi3GetUInt64(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *mut fmi3UInt64, nValues: usize) -> fmi3Status => absent { [GET] "UInt64" };
            fmi3SetUInt64(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *const fmi3UInt64, nValues: usize) -> fmi3Status => absent { [SET] "UInt64" };
            fmi3GetString(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *mut fmi3String, nValues: usize) -> fmi3Status => absent { [GET] "String" };
            fmi3SetString(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *const fmi3String, nValues: usize) -> fmi3Status => absent { [SET] "String" };
            fmi3GetBinary(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, valueSizes: *mut usize, values: *mut fmi3Binary, nValues: usize) -> fmi3Status => absent { [GET] "Binary" };
            fmi3SetBinary(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, valueSizes: *const usize, values: *const fmi3Binary, nValues: usize) -> fmi3Status => absent { [SET] "Binary" };
            fmi3GetClock(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *mut fmi3Clock) -> fmi3Status => refuse { "this FMU has no clocks" };
            fmi3SetClock(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *const fmi3Clock) -> fmi3Status => refuse { "this FMU has no clocks" };

            fmi3GetNumberOfVariableDependencies(instance: fmi3Instance, valueReference: fmi3ValueReference, nDependencies: *mut usize) -> fmi3Status
                => call { [ANY] (nDependencies: out) |inst, f| match dependencies(inst, f, valueReference) {
                    Ok(deps) => {
                        nDependencies.write(deps.len());
                        Status::Ok
                    }
                    Err(s) => s,
                } };
            fmi3GetVariableDependencies(instance: fmi3Instance, dependent: fmi3ValueReference, elementIndicesOfDependent: *mut usize, independents: *mut fmi3ValueReference, elementIndicesOfIndependents: *mut usize, dependencyKinds: *mut fmi3DependencyKind, nDependencies: usize) -> fmi3Status
                => call { [ANY] (elementIndicesOfDependent: write[nDependencies], independents: write[nDependencies], elementIndicesOfIndependents: write[nDependencies], dependencyKinds: write[nDependencies])
                    |inst, f| variable_dependencies(inst, f, dependent, elementIndicesOfDependent, independents, elementIndicesOfIndependents, dependencyKinds) };

            fmi3GetDirectionalDerivative(instance: fmi3Instance, unknowns: *const fmi3ValueReference, nUnknowns: usize, knowns: *const fmi3ValueReference, nKnowns: usize, seed: *const fmi3Float64, nSeed: usize, sensitivity: *mut fmi3Float64, nSensitivity: usize) -> fmi3Status
                => call { [DERIVATIVES] (unknowns: read[nUnknowns], knowns: read[nKnowns], seed: read[nSeed], sensitivity: write[nSensitivity])
                    |inst, f| shared::derivative(inst, f, unknowns, knowns, seed, sensitivity, false) };
            fmi3GetAdjointDerivative(instance: fmi3Instance, unknowns: *const fmi3ValueReference, nUnknowns: usize, knowns: *const fmi3ValueReference, nKnowns: usize, seed: *const fmi3Float64, nSeed: usize, sensitivity: *mut fmi3Float64, nSensitivity: usize) -> fmi3Status
                => call { [DERIVATIVES] (unknowns: read[nUnknowns], knowns: read[nKnowns], seed: read[nSeed], sensitivity: write[nSensitivity])
                    |inst, f| shared::derivative(inst, f, unknowns, knowns, seed, sensitivity, true) };

            fmi3EnterConfigurationMode(instance: fmi3Instance) -> fmi3Status => refuse { NO_CONFIG };
            fmi3ExitConfigurationMode(instance: fmi3Instance) -> fmi3Status => refuse { NO_CONFIG };
            fmi3GetIntervalDecimal(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, intervals: *mut fmi3Float64, qualifiers: *mut fmi3IntervalQualifier) -> fmi3Status => refuse { NO_CLOCKS };
            fmi3GetIntervalFraction(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, counters: *mut fmi3UInt64, resolutions: *mut fmi3UInt64, qualifiers: *mut fmi3IntervalQualifier) -> fmi3Status => refuse { NO_CLOCKS };
            fmi3GetShiftDecimal(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, shifts: *mut fmi3Float64) -> fmi3Status => refuse { NO_CLOCKS };
            fmi3GetShiftFraction(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, counters: *mut fmi3UInt64, resolutions: *mut fmi3UInt64) -> fmi3Status => refuse { NO_CLOCKS };
            fmi3SetIntervalDecimal(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, intervals: *const fmi3Float64) -> fmi3Status => refuse { NO_CLOCKS };
            fmi3SetIntervalFraction(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, counters: *const fmi3UInt64, resolutions: *const fmi3UInt64) -> fmi3Status => refuse { NO_CLOCKS };
            fmi3SetShiftDecimal(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, shifts: *const fmi3Float64) -> fmi3Status => refuse { NO_CLOCKS };
            fmi3SetShiftFraction(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, counters: *const fmi3UInt64, resolutions: *const fmi3UInt64) -> fmi3Status => refuse { NO_CLOCKS };
            fmi3EvaluateDiscreteStates(instance: fmi3Instance) -> fmi3Status => refuse { NO_CLOCKS };
            fmi3UpdateDiscreteStates(instance: fmi3Instance, discreteStatesNeedUpdate: *mut fmi3Boolean, terminateSimulation: *mut fmi3Boolean, nominalsOfContinuousStatesChanged: *mut fmi3Boolean, valuesOfContinuousStatesChanged: *mut fmi3Boolean, nextEventTimeDefined: *mut fmi3Boolean, nextEventTime: *mut fmi3Float64) -> fmi3Status
                => call { [S | E] (discreteStatesNeedUpdate: out, terminateSimulation: out, nominalsOfContinuousStatesChanged: out, valuesOfContinuousStatesChanged: out, nextEventTimeDefined: out, nextEventTime: out)
                    |inst, f| match inst.interface() {
                        Interface::CoSimulation => inst.fail(Status::Error, &format!("{f}: {NO_EVENTS}")),
                        Interface::ModelExchange => match inst.update_discrete_states(f) {
                            Ok(u) => {
                                discreteStatesNeedUpdate.write(u.discrete_states_need_update);
                                terminateSimulation.write(u.terminate_simulation);
                                nominalsOfContinuousStatesChanged.write(false);
                                valuesOfContinuousStatesChanged.write(u.values_of_continuous_states_changed);
                                nextEventTimeDefined.write(u.next_event_time.is_some());
                                nextEventTime.write(u.next_event_time.unwrap_or(0.0));
                                Status::Ok
                            }
                            Err(s) => s,
                        },
                    } };

            // Model Exchange (§3.2).
            fmi3EnterContinuousTimeMode(instance: fmi3Instance) -> fmi3Status => call { [S | E] () |inst, f| inst.enter_continuous_time_mode(f) };
            fmi3CompletedIntegratorStep(instance: fmi3Instance, noSetFMUStatePriorToCurrentPoint: fmi3Boolean, enterEventMode: *mut fmi3Boolean, terminateSimulation: *mut fmi3Boolean) -> fmi3Status
                => call { [S | C] (enterEventMode: out, terminateSimulation: out) |inst, f| match inst.completed_integrator_step(f) {
                    Ok(event) => {
                        enterEventMode.write(event);
                        terminateSimulation.write(false);
                        Status::Ok
                    }
                    Err(s) => s,
                } };
            fmi3SetTime(instance: fmi3Instance, time: fmi3Float64) -> fmi3Status => call { [S | E | C] () |inst, f| inst.set_time(f, time) };
            fmi3SetContinuousStates(instance: fmi3Instance, continuousStates: *const fmi3Float64, nContinuousStates: usize) -> fmi3Status
                => call { [S | C] (continuousStates: read[nContinuousStates]) |inst, f| inst.set_continuous_states(f, continuousStates) };
            fmi3GetContinuousStateDerivatives(instance: fmi3Instance, derivatives: *mut fmi3Float64, nContinuousStates: usize) -> fmi3Status
                => call { [S | ME_GET] (derivatives: write[nContinuousStates]) |inst, f| inst.get_derivatives(f, fill(derivatives, 0.0)) };
            fmi3GetEventIndicators(instance: fmi3Instance, eventIndicators: *mut fmi3Float64, nEventIndicators: usize) -> fmi3Status
                => call { [S | ME_GET] (eventIndicators: write[nEventIndicators]) |inst, f| inst.get_event_indicators(f, fill(eventIndicators, 0.0)) };
            fmi3GetContinuousStates(instance: fmi3Instance, continuousStates: *mut fmi3Float64, nContinuousStates: usize) -> fmi3Status
                => call { [S | ME_GET] (continuousStates: write[nContinuousStates]) |inst, f| inst.get_continuous_states(f, fill(continuousStates, 0.0)) };
            fmi3GetNominalsOfContinuousStates(instance: fmi3Instance, nominals: *mut fmi3Float64, nContinuousStates: usize) -> fmi3Status
                => call { [I | S | ME_GET] (nominals: write[nContinuousStates]) |inst, f| inst.get_nominals(f, fill(nominals, 0.0)) };
            // Importers ask before and after instantiation; a Co-Simulation instance has none
            // visible to the importer.
            fmi3GetNumberOfEventIndicators(instance: fmi3Instance, nEventIndicators: *mut usize) -> fmi3Status
                => call { [ANY] (nEventIndicators: out) |inst, f| { nEventIndicators.write(inst.number_of_event_indicators()); Status::Ok } };
            fmi3GetNumberOfContinuousStates(instance: fmi3Instance, nContinuousStates: *mut usize) -> fmi3Status
                => call { [ANY] (nContinuousStates: out) |inst, f| { nContinuousStates.write(inst.number_of_continuous_states()); Status::Ok } };

            // Step mode is entered from event mode, which this FMU never uses.
            fmi3EnterStepMode(instance: fmi3Instance) -> fmi3Status => call { [NEVER] () |inst, f| Status::Ok };
            fmi3GetOutputDerivatives(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, orders: *const fmi3Int32, values: *mut fmi3Float64, nValues: usize) -> fmi3Status
                => call { [S | T] (valueReferences: read[nValueReferences], orders: read[nValueReferences], values: write[nValues]) |inst, f| inst.get_output_derivatives(f, valueReferences, orders, fill(values, 0.0)) };
            fmi3DoStep(instance: fmi3Instance, currentCommunicationPoint: fmi3Float64, communicationStepSize: fmi3Float64, noSetFMUStatePriorToCurrentPoint: fmi3Boolean, eventHandlingNeeded: *mut fmi3Boolean, terminateSimulation: *mut fmi3Boolean, earlyReturn: *mut fmi3Boolean, lastSuccessfulTime: *mut fmi3Float64) -> fmi3Status
                => call { [S] (eventHandlingNeeded: out, terminateSimulation: out, earlyReturn: out, lastSuccessfulTime: out) |inst, f| {
                    let status = inst.do_step(f, currentCommunicationPoint, communicationStepSize);
                    eventHandlingNeeded.write(false);
                    terminateSimulation.write(false);
                    earlyReturn.write(false);
                    lastSuccessfulTime.write(inst.values().time());
                    status
                } };
            fmi3ActivateModelPartition(instance: fmi3Instance, clockReference: fmi3ValueReference, activationTime: fmi3Float64) -> fmi3Status => refuse { NO_SE };
        }
    };
}

crate::__fmi3_table!(__fmi_impls());

/// Names of every function of the table (for the export tests).
pub const FUNCTIONS: &[&str] = crate::__fmi3_table!(__fmi_names());

fn logger(env: fmi3InstanceEnvironment, log: fmi3LogMessageCallback, on: bool) -> Option<Logger> {
    log.map(|log| Logger::new(Sink::Fmi3 { log, env }, on))
}

/// `fmi3InstantiateCoSimulation` / `fmi3InstantiateModelExchange`: unpacks the strings and
/// instantiates the catalog's model with that token for `interface`. In Co-Simulation
/// `eventModeUsed` is allowed and harmless (`hasEventMode = false`: the FMU never asks for
/// event mode); intermediate update is not provided (`providesIntermediateUpdate = false`).
///
/// # Safety
/// The strings are NULL or NUL-terminated, valid for the call.
#[allow(clippy::too_many_arguments)]
unsafe fn instantiate(
    catalog: &'static Catalog,
    function: &str,
    interface: Interface,
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    resourcePath: fmi3String,
    loggingOn: fmi3Boolean,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
) -> fmi3Instance {
    // FMI 3 allows a NULL logMessage: the instance then logs nothing.
    let log = logger(instanceEnvironment, logMessage, loggingOn)
        .unwrap_or_else(|| Logger::new(Sink::None, false));
    // SAFETY: NULL or NUL-terminated strings (contract).
    let (name, token, path) = unsafe {
        (
            string(instanceName),
            string(instantiationToken),
            string(resourcePath),
        )
    };
    shared::instantiate(
        catalog,
        FmiVersion::Fmi3,
        interface,
        function,
        name.as_deref(),
        token.as_deref(),
        Ok(fmi3_resource_dir(path.as_deref())),
        log,
    )
}

/// Scheduled Execution: logs why not and returns NULL.
fn refuse_instantiation(
    function: &str,
    loggingOn: fmi3Boolean,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
) -> fmi3Instance {
    let why = format!(
        "{function}: this FMU implements Co-Simulation (and Model Exchange where declared) only; \
         returning NULL"
    );
    match logger(instanceEnvironment, logMessage, loggingOn) {
        Some(log) => log.error(&why),
        None => eprintln!("{why}"),
    }
    std::ptr::null_mut()
}

/// The declared direct dependencies of `vr` (outputs only; others have none).
fn dependencies(inst: &Instance, function: &str, vr: ValueRef) -> Result<&'static [u32], Status> {
    let prepared = inst.prepared();
    match prepared.variable(vr) {
        None => Err(inst.fail(
            Status::Error,
            &format!("{function}: unknown value reference {vr}"),
        )),
        Some(_) => Ok(prepared.dependencies(vr)),
    }
}

/// `fmi3GetVariableDependencies`: every dependency is a scalar's, of kind `dependent`.
fn variable_dependencies(
    inst: &Instance,
    function: &str,
    dependent: ValueRef,
    element_of_dependent: &mut [MaybeUninit<usize>],
    independents: &mut [MaybeUninit<ValueRef>],
    element_of_independents: &mut [MaybeUninit<usize>],
    kinds: &mut [MaybeUninit<fmi3DependencyKind>],
) -> Status {
    let deps = match dependencies(inst, function, dependent) {
        Ok(d) => d,
        Err(s) => return s,
    };
    if independents.len() != deps.len() {
        return inst.fail(
            Status::Error,
            &format!(
                "{function}: nDependencies = {}, but vr {dependent} has {}",
                independents.len(),
                deps.len()
            ),
        );
    }
    for (i, vr) in deps.iter().enumerate() {
        element_of_dependent[i].write(0);
        independents[i].write(*vr);
        element_of_independents[i].write(0);
        kinds[i].write(fmi3DependencyKind_fmi3Dependent);
    }
    Status::Ok
}

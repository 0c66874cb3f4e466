//! The C ABI as one table per FMI version: a row per function of `fmi2Functions.h` /
//! `fmi3Functions.h`, its C signature and, in brackets, what the model-agnostic implementation in
//! [`crate::fmi2`] / [`crate::fmi3`] takes before the C arguments (the binary's [`Catalog`] for
//! the instantiate functions).
//!
//! The tables expand through callback macros into the exported `extern "C"` functions (with the
//! compile-time check of each signature against the official header's `…TYPE` typedef), and into
//! [`crate::fmi2::FUNCTIONS`] / [`crate::fmi3::FUNCTIONS`]: each name is written once, here.
//!
//! [`Catalog`]: crate::registry::Catalog

/// The FMI 2.0 table: calls `$crate::$callback! { $pass fmi2 rows… }`.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi2_table {
    ($callback:ident $pass:tt) => {
        $crate::$callback! { $pass fmi2
            fmi2GetTypesPlatform [] () -> *const c_char;
            fmi2GetVersion [] () -> *const c_char;
            fmi2SetDebugLogging [] (c: fmi2Component, loggingOn: fmi2Boolean, nCategories: usize, categories: *const fmi2String) -> fmi2Status;
            fmi2Instantiate [&CATALOG] (instanceName: fmi2String, fmuType: fmi2Type, fmuGUID: fmi2String, fmuResourceLocation: fmi2String, functions: *const fmi2CallbackFunctions, visible: fmi2Boolean, loggingOn: fmi2Boolean) -> fmi2Component;
            fmi2FreeInstance [] (c: fmi2Component);
            fmi2SetupExperiment [] (c: fmi2Component, toleranceDefined: fmi2Boolean, tolerance: fmi2Real, startTime: fmi2Real, stopTimeDefined: fmi2Boolean, stopTime: fmi2Real) -> fmi2Status;
            fmi2EnterInitializationMode [] (c: fmi2Component) -> fmi2Status;
            fmi2ExitInitializationMode [] (c: fmi2Component) -> fmi2Status;
            fmi2Terminate [] (c: fmi2Component) -> fmi2Status;
            fmi2Reset [] (c: fmi2Component) -> fmi2Status;
            fmi2GetReal [] (c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *mut fmi2Real) -> fmi2Status;
            fmi2GetInteger [] (c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *mut fmi2Integer) -> fmi2Status;
            fmi2GetBoolean [] (c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *mut fmi2Boolean) -> fmi2Status;
            fmi2GetString [] (c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *mut fmi2String) -> fmi2Status;
            fmi2SetReal [] (c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *const fmi2Real) -> fmi2Status;
            fmi2SetInteger [] (c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *const fmi2Integer) -> fmi2Status;
            fmi2SetBoolean [] (c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *const fmi2Boolean) -> fmi2Status;
            fmi2SetString [] (c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *const fmi2String) -> fmi2Status;
            fmi2GetFMUstate [] (c: fmi2Component, FMUstate: *mut fmi2FMUstate) -> fmi2Status;
            fmi2SetFMUstate [] (c: fmi2Component, FMUstate: fmi2FMUstate) -> fmi2Status;
            fmi2FreeFMUstate [] (c: fmi2Component, FMUstate: *mut fmi2FMUstate) -> fmi2Status;
            fmi2SerializedFMUstateSize [] (c: fmi2Component, FMUstate: fmi2FMUstate, size: *mut usize) -> fmi2Status;
            fmi2SerializeFMUstate [] (c: fmi2Component, FMUstate: fmi2FMUstate, serializedState: *mut fmi2Byte, size: usize) -> fmi2Status;
            fmi2DeSerializeFMUstate [] (c: fmi2Component, serializedState: *const fmi2Byte, size: usize, FMUstate: *mut fmi2FMUstate) -> fmi2Status;
            fmi2GetDirectionalDerivative [] (c: fmi2Component, vUnknown_ref: *const fmi2ValueReference, nUnknown: usize, vKnown_ref: *const fmi2ValueReference, nKnown: usize, dvKnown: *const fmi2Real, dvUnknown: *mut fmi2Real) -> fmi2Status;
            fmi2EnterEventMode [] (c: fmi2Component) -> fmi2Status;
            fmi2NewDiscreteStates [] (c: fmi2Component, eventInfo: *mut fmi2EventInfo) -> fmi2Status;
            fmi2EnterContinuousTimeMode [] (c: fmi2Component) -> fmi2Status;
            fmi2CompletedIntegratorStep [] (c: fmi2Component, noSetFMUStatePriorToCurrentPoint: fmi2Boolean, enterEventMode: *mut fmi2Boolean, terminateSimulation: *mut fmi2Boolean) -> fmi2Status;
            fmi2SetTime [] (c: fmi2Component, time: fmi2Real) -> fmi2Status;
            fmi2SetContinuousStates [] (c: fmi2Component, x: *const fmi2Real, nx: usize) -> fmi2Status;
            fmi2GetDerivatives [] (c: fmi2Component, derivatives: *mut fmi2Real, nx: usize) -> fmi2Status;
            fmi2GetEventIndicators [] (c: fmi2Component, eventIndicators: *mut fmi2Real, ni: usize) -> fmi2Status;
            fmi2GetContinuousStates [] (c: fmi2Component, x: *mut fmi2Real, nx: usize) -> fmi2Status;
            fmi2GetNominalsOfContinuousStates [] (c: fmi2Component, x_nominal: *mut fmi2Real, nx: usize) -> fmi2Status;
            fmi2SetRealInputDerivatives [] (c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, order: *const fmi2Integer, value: *const fmi2Real) -> fmi2Status;
            fmi2GetRealOutputDerivatives [] (c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, order: *const fmi2Integer, value: *mut fmi2Real) -> fmi2Status;
            fmi2DoStep [] (c: fmi2Component, currentCommunicationPoint: fmi2Real, communicationStepSize: fmi2Real, noSetFMUStatePriorToCurrentPoint: fmi2Boolean) -> fmi2Status;
            fmi2CancelStep [] (c: fmi2Component) -> fmi2Status;
            fmi2GetStatus [] (c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Status) -> fmi2Status;
            fmi2GetRealStatus [] (c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Real) -> fmi2Status;
            fmi2GetIntegerStatus [] (c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Integer) -> fmi2Status;
            fmi2GetBooleanStatus [] (c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Boolean) -> fmi2Status;
            fmi2GetStringStatus [] (c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2String) -> fmi2Status;
        }
    };
}

/// The FMI 3.0 table: calls `$crate::$callback! { $pass fmi3 rows… }`.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi3_table {
    ($callback:ident $pass:tt) => {
        $crate::$callback! { $pass fmi3
            fmi3GetVersion [] () -> *const c_char;
            fmi3SetDebugLogging [] (instance: fmi3Instance, loggingOn: fmi3Boolean, nCategories: usize, categories: *const fmi3String) -> fmi3Status;
            fmi3InstantiateModelExchange [&CATALOG] (instanceName: fmi3String, instantiationToken: fmi3String, resourcePath: fmi3String, visible: fmi3Boolean, loggingOn: fmi3Boolean, instanceEnvironment: fmi3InstanceEnvironment, logMessage: fmi3LogMessageCallback) -> fmi3Instance;
            fmi3InstantiateCoSimulation [&CATALOG] (instanceName: fmi3String, instantiationToken: fmi3String, resourcePath: fmi3String, visible: fmi3Boolean, loggingOn: fmi3Boolean, eventModeUsed: fmi3Boolean, earlyReturnAllowed: fmi3Boolean, requiredIntermediateVariables: *const fmi3ValueReference, nRequiredIntermediateVariables: usize, instanceEnvironment: fmi3InstanceEnvironment, logMessage: fmi3LogMessageCallback, intermediateUpdate: fmi3IntermediateUpdateCallback) -> fmi3Instance;
            fmi3InstantiateScheduledExecution [&CATALOG] (instanceName: fmi3String, instantiationToken: fmi3String, resourcePath: fmi3String, visible: fmi3Boolean, loggingOn: fmi3Boolean, instanceEnvironment: fmi3InstanceEnvironment, logMessage: fmi3LogMessageCallback, clockUpdate: fmi3ClockUpdateCallback, lockPreemption: fmi3LockPreemptionCallback, unlockPreemption: fmi3UnlockPreemptionCallback) -> fmi3Instance;
            fmi3FreeInstance [] (instance: fmi3Instance);
            fmi3EnterInitializationMode [] (instance: fmi3Instance, toleranceDefined: fmi3Boolean, tolerance: fmi3Float64, startTime: fmi3Float64, stopTimeDefined: fmi3Boolean, stopTime: fmi3Float64) -> fmi3Status;
            fmi3ExitInitializationMode [] (instance: fmi3Instance) -> fmi3Status;
            fmi3EnterEventMode [] (instance: fmi3Instance) -> fmi3Status;
            fmi3Terminate [] (instance: fmi3Instance) -> fmi3Status;
            fmi3Reset [] (instance: fmi3Instance) -> fmi3Status;
            fmi3GetFloat64 [] (instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *mut fmi3Float64, nValues: usize) -> fmi3Status;
            fmi3GetInt32 [] (instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *mut fmi3Int32, nValues: usize) -> fmi3Status;
            fmi3GetBoolean [] (instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *mut fmi3Boolean, nValues: usize) -> fmi3Status;
            fmi3SetFloat64 [] (instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *const fmi3Float64, nValues: usize) -> fmi3Status;
            fmi3SetInt32 [] (instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *const fmi3Int32, nValues: usize) -> fmi3Status;
            fmi3SetBoolean [] (instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *const fmi3Boolean, nValues: usize) -> fmi3Status;
            fmi3GetFloat32 [] (instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *mut fmi3Float32, nValues: usize) -> fmi3Status;
            fmi3SetFloat32 [] (instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *const fmi3Float32, nValues: usize) -> fmi3Status;
            fmi3GetInt8 [] (instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *mut fmi3Int8, nValues: usize) -> fmi3Status;
            fmi3SetInt8 [] (instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *const fmi3Int8, nValues: usize) -> fmi3Status;
            fmi3GetUInt8 [] (instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *mut fmi3UInt8, nValues: usize) -> fmi3Status;
            fmi3SetUInt8 [] (instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *const fmi3UInt8, nValues: usize) -> fmi3Status;
            fmi3GetInt16 [] (instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *mut fmi3Int16, nValues: usize) -> fmi3Status;
            fmi3SetInt16 [] (instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *const fmi3Int16, nValues: usize) -> fmi3Status;
            fmi3GetUInt16 [] (instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *mut fmi3UInt16, nValues: usize) -> fmi3Status;
            fmi3SetUInt16 [] (instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *const fmi3UInt16, nValues: usize) -> fmi3Status;
            fmi3GetUInt32 [] (instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *mut fmi3UInt32, nValues: usize) -> fmi3Status;
            fmi3SetUInt32 [] (instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *const fmi3UInt32, nValues: usize) -> fmi3Status;
            fmi3GetInt64 [] (instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *mut fmi3Int64, nValues: usize) -> fmi3Status;
            fmi3SetInt64 [] (instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *const fmi3Int64, nValues: usize) -> fmi3Status;
            fmi3GetUInt64 [] (instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *mut fmi3UInt64, nValues: usize) -> fmi3Status;
            fmi3SetUInt64 [] (instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *const fmi3UInt64, nValues: usize) -> fmi3Status;
            fmi3GetString [] (instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *mut fmi3String, nValues: usize) -> fmi3Status;
            fmi3SetString [] (instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *const fmi3String, nValues: usize) -> fmi3Status;
            fmi3GetBinary [] (instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, valueSizes: *mut usize, values: *mut fmi3Binary, nValues: usize) -> fmi3Status;
            fmi3SetBinary [] (instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, valueSizes: *const usize, values: *const fmi3Binary, nValues: usize) -> fmi3Status;
            fmi3GetClock [] (instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *mut fmi3Clock) -> fmi3Status;
            fmi3SetClock [] (instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *const fmi3Clock) -> fmi3Status;
            fmi3GetNumberOfVariableDependencies [] (instance: fmi3Instance, valueReference: fmi3ValueReference, nDependencies: *mut usize) -> fmi3Status;
            fmi3GetVariableDependencies [] (instance: fmi3Instance, dependent: fmi3ValueReference, elementIndicesOfDependent: *mut usize, independents: *mut fmi3ValueReference, elementIndicesOfIndependents: *mut usize, dependencyKinds: *mut fmi3DependencyKind, nDependencies: usize) -> fmi3Status;
            fmi3GetFMUState [] (instance: fmi3Instance, FMUState: *mut fmi3FMUState) -> fmi3Status;
            fmi3SetFMUState [] (instance: fmi3Instance, FMUState: fmi3FMUState) -> fmi3Status;
            fmi3FreeFMUState [] (instance: fmi3Instance, FMUState: *mut fmi3FMUState) -> fmi3Status;
            fmi3SerializedFMUStateSize [] (instance: fmi3Instance, FMUState: fmi3FMUState, size: *mut usize) -> fmi3Status;
            fmi3SerializeFMUState [] (instance: fmi3Instance, FMUState: fmi3FMUState, serializedState: *mut fmi3Byte, size: usize) -> fmi3Status;
            fmi3DeserializeFMUState [] (instance: fmi3Instance, serializedState: *const fmi3Byte, size: usize, FMUState: *mut fmi3FMUState) -> fmi3Status;
            fmi3GetDirectionalDerivative [] (instance: fmi3Instance, unknowns: *const fmi3ValueReference, nUnknowns: usize, knowns: *const fmi3ValueReference, nKnowns: usize, seed: *const fmi3Float64, nSeed: usize, sensitivity: *mut fmi3Float64, nSensitivity: usize) -> fmi3Status;
            fmi3GetAdjointDerivative [] (instance: fmi3Instance, unknowns: *const fmi3ValueReference, nUnknowns: usize, knowns: *const fmi3ValueReference, nKnowns: usize, seed: *const fmi3Float64, nSeed: usize, sensitivity: *mut fmi3Float64, nSensitivity: usize) -> fmi3Status;
            fmi3EnterConfigurationMode [] (instance: fmi3Instance) -> fmi3Status;
            fmi3ExitConfigurationMode [] (instance: fmi3Instance) -> fmi3Status;
            fmi3GetIntervalDecimal [] (instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, intervals: *mut fmi3Float64, qualifiers: *mut fmi3IntervalQualifier) -> fmi3Status;
            fmi3GetIntervalFraction [] (instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, counters: *mut fmi3UInt64, resolutions: *mut fmi3UInt64, qualifiers: *mut fmi3IntervalQualifier) -> fmi3Status;
            fmi3GetShiftDecimal [] (instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, shifts: *mut fmi3Float64) -> fmi3Status;
            fmi3GetShiftFraction [] (instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, counters: *mut fmi3UInt64, resolutions: *mut fmi3UInt64) -> fmi3Status;
            fmi3SetIntervalDecimal [] (instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, intervals: *const fmi3Float64) -> fmi3Status;
            fmi3SetIntervalFraction [] (instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, counters: *const fmi3UInt64, resolutions: *const fmi3UInt64) -> fmi3Status;
            fmi3SetShiftDecimal [] (instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, shifts: *const fmi3Float64) -> fmi3Status;
            fmi3SetShiftFraction [] (instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, counters: *const fmi3UInt64, resolutions: *const fmi3UInt64) -> fmi3Status;
            fmi3EvaluateDiscreteStates [] (instance: fmi3Instance) -> fmi3Status;
            fmi3UpdateDiscreteStates [] (instance: fmi3Instance, discreteStatesNeedUpdate: *mut fmi3Boolean, terminateSimulation: *mut fmi3Boolean, nominalsOfContinuousStatesChanged: *mut fmi3Boolean, valuesOfContinuousStatesChanged: *mut fmi3Boolean, nextEventTimeDefined: *mut fmi3Boolean, nextEventTime: *mut fmi3Float64) -> fmi3Status;
            fmi3EnterContinuousTimeMode [] (instance: fmi3Instance) -> fmi3Status;
            fmi3CompletedIntegratorStep [] (instance: fmi3Instance, noSetFMUStatePriorToCurrentPoint: fmi3Boolean, enterEventMode: *mut fmi3Boolean, terminateSimulation: *mut fmi3Boolean) -> fmi3Status;
            fmi3SetTime [] (instance: fmi3Instance, time: fmi3Float64) -> fmi3Status;
            fmi3SetContinuousStates [] (instance: fmi3Instance, continuousStates: *const fmi3Float64, nContinuousStates: usize) -> fmi3Status;
            fmi3GetContinuousStateDerivatives [] (instance: fmi3Instance, derivatives: *mut fmi3Float64, nContinuousStates: usize) -> fmi3Status;
            fmi3GetEventIndicators [] (instance: fmi3Instance, eventIndicators: *mut fmi3Float64, nEventIndicators: usize) -> fmi3Status;
            fmi3GetContinuousStates [] (instance: fmi3Instance, continuousStates: *mut fmi3Float64, nContinuousStates: usize) -> fmi3Status;
            fmi3GetNominalsOfContinuousStates [] (instance: fmi3Instance, nominals: *mut fmi3Float64, nContinuousStates: usize) -> fmi3Status;
            fmi3GetNumberOfEventIndicators [] (instance: fmi3Instance, nEventIndicators: *mut usize) -> fmi3Status;
            fmi3GetNumberOfContinuousStates [] (instance: fmi3Instance, nContinuousStates: *mut usize) -> fmi3Status;
            fmi3EnterStepMode [] (instance: fmi3Instance) -> fmi3Status;
            fmi3GetOutputDerivatives [] (instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, orders: *const fmi3Int32, values: *mut fmi3Float64, nValues: usize) -> fmi3Status;
            fmi3DoStep [] (instance: fmi3Instance, currentCommunicationPoint: fmi3Float64, communicationStepSize: fmi3Float64, noSetFMUStatePriorToCurrentPoint: fmi3Boolean, eventHandlingNeeded: *mut fmi3Boolean, terminateSimulation: *mut fmi3Boolean, earlyReturn: *mut fmi3Boolean, lastSuccessfulTime: *mut fmi3Float64) -> fmi3Status;
            fmi3ActivateModelPartition [] (instance: fmi3Instance, clockReference: fmi3ValueReference, activationTime: fmi3Float64) -> fmi3Status;
        }
    };
}

/// Table callback: the names, as `&[&str]`.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi_names {
    ($pass:tt $version:ident $( $name:ident [$($pre:expr)?] ($($arg:ident : $ty:ty),*) $(-> $ret:ty)?; )*) => {
        &[$(stringify!($name)),*]
    };
}

/// Table callback: a module `$version` of `unsafe extern "C"` functions that forward to the
/// implementation, each checked against the header's typedef. `$attrs` is `(#[no_mangle])` for a
/// shipped library and `()` for an in-process copy (tests).
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi_exports {
    ($attrs:tt $version:ident $( $name:ident [$($pre:expr)?] ($($arg:ident : $ty:ty),*) $(-> $ret:ty)?; )*) => {
        /// The exported functions of this FMI version (see `prrr_fmi_export::abi`).
        #[allow(non_snake_case, clippy::missing_safety_doc, clippy::too_many_arguments)]
        pub mod $version {
            #[allow(unused_imports)]
            use $crate::__private::fmi_sys::$version::*;
            #[allow(unused_imports)]
            use ::std::ffi::c_char;
            #[allow(unused_imports)]
            use super::CATALOG;
            $(
                $crate::__fmi_export_fn! { $attrs $version $name [$($pre)?] ($($arg: $ty),*) $(-> $ret)? }
            )*
            $crate::__private::pastey::paste! {
                /// Compile-time proof that every export has the signature of the official header.
                const _: () = { $( let _: [<$name TYPE>] = Some($name); )* };
            }
        }
    };
}

/// One exported function of [`__fmi_exports!`].
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi_export_fn {
    (($($attr:tt)*) $version:ident $name:ident [$($pre:expr)?] ($($arg:ident : $ty:ty),*) $(-> $ret:ty)?) => {
        $($attr)*
        pub unsafe extern "C" fn $name($($arg: $ty),*) $(-> $ret)? {
            // SAFETY: the caller keeps the FMI calling convention, which is the implementation's
            // contract too.
            unsafe { $crate::$version::$name($($pre,)? $($arg),*) }
        }
    };
}

/// Exports the FMI 2.0 and 3.0 Co-Simulation ABI of the given models (`&'static [ModelEntry]`)
/// from the crate that invokes it: the one line of a model's FMU library,
///
/// ```ignore
/// prrr_fmi_export::export_fmu!(&[prrr_model_drive::ENTRY]);
/// ```
///
/// Instantiate accepts only the GUID / instantiation token of these models and returns NULL with
/// a message naming them for any other. `export_fmu!(in_process: …)` makes the same functions
/// without `#[no_mangle]`, callable from Rust (tests).
#[macro_export]
macro_rules! export_fmu {
    (in_process: $entries:expr) => {
        $crate::export_fmu!(@emit () $entries);
    };
    ($entries:expr) => {
        $crate::export_fmu!(@emit (#[no_mangle]) $entries);
    };
    (@emit ($($attr:tt)*) $entries:expr) => {
        /// The models this binary instantiates.
        pub static CATALOG: $crate::registry::Catalog = $crate::registry::Catalog::new($entries);
        $crate::__fmi2_table!(__fmi_exports ($($attr)*));
        $crate::__fmi3_table!(__fmi_exports ($($attr)*));
    };
}

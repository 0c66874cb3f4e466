//! One instance (Co-Simulation or Model Exchange) of either FMI version, written once.
//!
//! FMI 2.0 and 3.0 give most functions the same C shape (a handle, then the arguments; a status
//! back): [`Session`] makes those calls for both, through the function types of this module, and
//! asks its [`Version`] only for what differs — instantiation, `doStep`, how the experiment is
//! set up, the scalar types beyond FMI 2's four, the event update of Model Exchange. The per-version modules (`fmi2`, `fmi3`) hold
//! just that; every function pointer is resolved by [`common_functions!`] or [`function!`] under
//! the fmi-sys type of its name, so a shape that disagrees with the standard's header does not
//! compile.

use std::ffi::{c_char, c_void, CStr, CString};
use std::path::Path;
use std::sync::Arc;

use libloading::Library;
use prrr_fmi_vocabulary::FmiVersion;

use super::backend::{self, Backend, CallGuard, EventInfo, IntegratorStep, StepOutcome};
use super::error::{HarnessError, Result};
use super::library::{self, NullableFn};
use super::logger::{Environment, LogSink};
use super::model_description::{ModelDescription, Value, ValueType};
use super::Interface;

/// `fmi2Component` / `fmi3Instance`.
pub(crate) type Handle = *mut c_void;
/// `fmi2FMUstate` / `fmi3FMUState`.
pub(crate) type StateHandle = *mut c_void;
/// `fmi2Status` / `fmi3Status`, as the C function returns it.
pub(crate) type RawStatus = u32;

/// `FreeInstance`.
pub(crate) type FreeFn = unsafe extern "C" fn(Handle);
/// `ExitInitializationMode`, `Terminate`, `Reset` (and FMI 2's `EnterInitializationMode`).
pub(crate) type PlainFn = unsafe extern "C" fn(Handle) -> RawStatus;
/// `SetDebugLogging(instance, loggingOn, nCategories, categories)`.
pub(crate) type DebugLoggingFn<B> =
    unsafe extern "C" fn(Handle, B, usize, *const *const c_char) -> RawStatus;
/// `(instance, toleranceDefined, tolerance, startTime, stopTimeDefined, stopTime)`: FMI 2's
/// `fmi2SetupExperiment`, FMI 3's `fmi3EnterInitializationMode`.
pub(crate) type ExperimentFn<B> = unsafe extern "C" fn(Handle, B, f64, f64, B, f64) -> RawStatus;
/// `GetFMUstate` and `FreeFMUstate` (the state is written or cleared through the pointer).
pub(crate) type StateOutFn = unsafe extern "C" fn(Handle, *mut StateHandle) -> RawStatus;
/// `SetFMUstate`.
pub(crate) type StateInFn = unsafe extern "C" fn(Handle, StateHandle) -> RawStatus;
/// `SerializedFMUstateSize`.
pub(crate) type StateSizeFn = unsafe extern "C" fn(Handle, StateHandle, *mut usize) -> RawStatus;
/// `SerializeFMUstate`; `B` is `fmi2Byte` (char) or `fmi3Byte` (uint8_t).
pub(crate) type SerializeFn<B> =
    unsafe extern "C" fn(Handle, StateHandle, *mut B, usize) -> RawStatus;
/// `DeSerializeFMUstate` / `DeserializeFMUState`.
pub(crate) type DeserializeFn<B> =
    unsafe extern "C" fn(Handle, *const B, usize, *mut StateHandle) -> RawStatus;
/// Model Exchange `SetTime(instance, time)`.
pub(crate) type TimeFn = unsafe extern "C" fn(Handle, f64) -> RawStatus;
/// Model Exchange `SetContinuousStates(instance, x, nx)`.
pub(crate) type VectorInFn = unsafe extern "C" fn(Handle, *const f64, usize) -> RawStatus;
/// Model Exchange `GetContinuousStates`, `GetDerivatives` (FMI 3
/// `GetContinuousStateDerivatives`), `GetEventIndicators`, `GetNominalsOfContinuousStates`.
pub(crate) type VectorOutFn = unsafe extern "C" fn(Handle, *mut f64, usize) -> RawStatus;
/// Model Exchange `CompletedIntegratorStep(instance, noSetFMUStatePriorToCurrentPoint,
/// enterEventMode, terminateSimulation)`.
pub(crate) type CompletedFn<B> = unsafe extern "C" fn(Handle, B, *mut B, *mut B) -> RawStatus;
/// FMI 2 `fmi2Get<Type>(c, vr, nvr, values)`.
pub(crate) type Get2<T> = unsafe extern "C" fn(Handle, *const u32, usize, *mut T) -> RawStatus;
/// FMI 2 `fmi2Set<Type>(c, vr, nvr, values)`.
pub(crate) type Set2<T> = unsafe extern "C" fn(Handle, *const u32, usize, *const T) -> RawStatus;
/// FMI 3 `fmi3Get<Type>(instance, vr, nvr, values, nValues)`.
pub(crate) type Get3<T> =
    unsafe extern "C" fn(Handle, *const u32, usize, *mut T, usize) -> RawStatus;
/// FMI 3 `fmi3Set<Type>(instance, vr, nvr, values, nValues)`.
pub(crate) type Set3<T> =
    unsafe extern "C" fn(Handle, *const u32, usize, *const T, usize) -> RawStatus;
/// FMI 2 `fmi2GetDirectionalDerivative(c, unknowns, n, knowns, n, seed, sensitivity)`.
pub(crate) type Derivative2 = unsafe extern "C" fn(
    Handle,
    *const u32,
    usize,
    *const u32,
    usize,
    *const f64,
    *mut f64,
) -> RawStatus;
/// FMI 3 `fmi3GetDirectionalDerivative`, which also passes the lengths of seed and sensitivity.
pub(crate) type Derivative3 = unsafe extern "C" fn(
    Handle,
    *const u32,
    usize,
    *const u32,
    usize,
    *const f64,
    usize,
    *mut f64,
    usize,
) -> RawStatus;

/// A getter of either version's shape.
pub(crate) trait GetFn<T>: Copy + Send + Sync + 'static {
    /// # Safety
    /// `handle` is a live instance of the library the function came from; `out` has one slot per
    /// value reference.
    unsafe fn get(self, handle: Handle, vrs: &[u32], out: &mut [T]) -> RawStatus;
}

/// A setter of either version's shape.
pub(crate) trait SetFn<T>: Copy + Send + Sync + 'static {
    /// # Safety
    /// As [`GetFn::get`], with one value per value reference.
    unsafe fn set(self, handle: Handle, vrs: &[u32], values: &[T]) -> RawStatus;
}

impl<T: 'static> GetFn<T> for Get2<T> {
    unsafe fn get(self, handle: Handle, vrs: &[u32], out: &mut [T]) -> RawStatus {
        // SAFETY: the caller's contract; the lengths are those of the slices.
        unsafe { self(handle, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) }
    }
}

impl<T: 'static> SetFn<T> for Set2<T> {
    unsafe fn set(self, handle: Handle, vrs: &[u32], values: &[T]) -> RawStatus {
        // SAFETY: the caller's contract; the lengths are those of the slices.
        unsafe { self(handle, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
    }
}

impl<T: 'static> GetFn<T> for Get3<T> {
    unsafe fn get(self, handle: Handle, vrs: &[u32], out: &mut [T]) -> RawStatus {
        // SAFETY: the caller's contract; the lengths are those of the slices.
        unsafe { self(handle, vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), out.len()) }
    }
}

impl<T: 'static> SetFn<T> for Set3<T> {
    unsafe fn set(self, handle: Handle, vrs: &[u32], values: &[T]) -> RawStatus {
        // SAFETY: the caller's contract; the lengths are those of the slices.
        unsafe {
            self(
                handle,
                vrs.as_ptr(),
                vrs.len(),
                values.as_ptr(),
                values.len(),
            )
        }
    }
}

/// `GetDirectionalDerivative` of either version's shape.
pub(crate) trait DerivativeFn: Copy + Send + Sync + 'static {
    /// # Safety
    /// `handle` is a live instance of the library the function came from; `seed` has one value per
    /// known, `sensitivity` one slot per unknown.
    unsafe fn derivative(
        self,
        handle: Handle,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        sensitivity: &mut [f64],
    ) -> RawStatus;
}

impl DerivativeFn for Derivative2 {
    unsafe fn derivative(
        self,
        handle: Handle,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        sensitivity: &mut [f64],
    ) -> RawStatus {
        let (u, k) = (unknowns, knowns);
        // SAFETY: the caller's contract; the lengths are those of the slices.
        unsafe {
            self(
                handle,
                u.as_ptr(),
                u.len(),
                k.as_ptr(),
                k.len(),
                seed.as_ptr(),
                sensitivity.as_mut_ptr(),
            )
        }
    }
}

impl DerivativeFn for Derivative3 {
    unsafe fn derivative(
        self,
        handle: Handle,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        sensitivity: &mut [f64],
    ) -> RawStatus {
        let (u, k, s) = (unknowns, knowns, sensitivity);
        // SAFETY: the caller's contract; the lengths are those of the slices.
        unsafe {
            self(
                handle,
                u.as_ptr(),
                u.len(),
                k.as_ptr(),
                k.len(),
                seed.as_ptr(),
                seed.len(),
                s.as_mut_ptr(),
                s.len(),
            )
        }
    }
}

/// `fmi2Boolean` (a C int) or `fmi3Boolean` (a C bool).
pub(crate) trait CBoolean: Copy + Default + From<bool> + Send + Sync + 'static {
    fn is_true(self) -> bool;
}

impl CBoolean for i32 {
    fn is_true(self) -> bool {
        self != 0
    }
}

impl CBoolean for bool {
    fn is_true(self) -> bool {
        self
    }
}

/// A resolved function (`F`) or one the library may lack (`Option<F>`), and its name for messages.
#[derive(Clone, Copy)]
pub(crate) struct Function<F> {
    pub f: F,
    pub name: &'static str,
}

impl<F: Copy> Function<F> {
    /// A function the harness cannot work without; `T` is the fmi-sys type of `name`.
    pub fn required<T: NullableFn<Fn = F>>(library: &Library, name: &'static str) -> Result<Self> {
        Ok(Self {
            f: library::required::<T>(library, name)?,
            name,
        })
    }

    /// A function of an optional capability, checked when it is called.
    pub fn optional<T: NullableFn<Fn = F>>(
        library: &Library,
        name: &'static str,
    ) -> Function<Option<F>> {
        Function {
            f: library::optional::<T>(library, name),
            name,
        }
    }
}

impl<F: Copy> Function<Option<F>> {
    /// Required when `needed` (an interface the FMU declares uses it), else optional.
    pub fn needed_if<T: NullableFn<Fn = F>>(
        needed: bool,
        library: &Library,
        name: &'static str,
    ) -> Result<Self> {
        if needed {
            let f = Function::<F>::required::<T>(library, name)?;
            Ok(Function { f: Some(f.f), name })
        } else {
            Ok(Function::<F>::optional::<T>(library, name))
        }
    }

    /// The function, or the error for calling one the library does not export.
    pub fn need(self) -> Result<Function<F>> {
        match self.f {
            Some(f) => Ok(Function { f, name: self.name }),
            None => Err(HarnessError::NotSupported {
                function: self.name,
                reason: "the library does not export it",
            }),
        }
    }
}

/// The getter and setter of one scalar type, and the type's name in the standard.
#[derive(Clone, Copy)]
pub(crate) struct Accessors<G, S> {
    pub get: Function<Option<G>>,
    pub set: Function<Option<S>>,
    pub type_name: &'static str,
}

/// The FMU-state functions (capability `canGetAndSetFMUstate` / `canSerializeFMUstate`).
pub(crate) struct States<B> {
    pub get: Function<Option<StateOutFn>>,
    pub set: Function<Option<StateInFn>>,
    pub free: Function<Option<StateOutFn>>,
    pub size: Function<Option<StateSizeFn>>,
    pub serialize: Function<Option<SerializeFn<B>>>,
    pub deserialize: Function<Option<DeserializeFn<B>>>,
}

/// The functions both versions have, in the types of version `V`.
pub(crate) struct Common<V: Version> {
    pub free_instance: Function<FreeFn>,
    pub set_debug_logging: Function<DebugLoggingFn<V::Boolean>>,
    pub exit_initialization_mode: Function<PlainFn>,
    pub terminate: Function<PlainFn>,
    pub reset: Function<PlainFn>,
    /// FMI 2 `Real`, FMI 3 `Float64`.
    pub float64: Accessors<V::Get<f64>, V::Set<f64>>,
    /// FMI 2 `Integer`, FMI 3 `Int32`.
    pub int32: Accessors<V::Get<i32>, V::Set<i32>>,
    pub boolean: Accessors<V::Get<V::Boolean>, V::Set<V::Boolean>>,
    pub string: Accessors<V::Get<*const c_char>, V::Set<*const c_char>>,
    pub states: States<V::Byte>,
    pub directional_derivative: Function<Option<V::Derivative>>,
    pub model_exchange: ModelExchangeFns<V::Boolean>,
}

/// The Model Exchange functions both versions shape alike (required when the FMU declares
/// `<ModelExchange>`).
pub(crate) struct ModelExchangeFns<B> {
    pub enter_event_mode: Function<Option<PlainFn>>,
    pub enter_continuous_time_mode: Function<Option<PlainFn>>,
    pub completed_integrator_step: Function<Option<CompletedFn<B>>>,
    pub set_time: Function<Option<TimeFn>>,
    pub set_continuous_states: Function<Option<VectorInFn>>,
    pub get_continuous_states: Function<Option<VectorOutFn>>,
    /// FMI 2 `fmi2GetDerivatives`, FMI 3 `fmi3GetContinuousStateDerivatives`.
    pub get_derivatives: Function<Option<VectorOutFn>>,
    pub get_event_indicators: Function<Option<VectorOutFn>>,
    pub get_nominals: Function<Option<VectorOutFn>>,
}

/// The interfaces a model description declares: their functions are required at load.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Interfaces {
    pub co_simulation: bool,
    pub model_exchange: bool,
}

impl Interfaces {
    pub fn of(description: &ModelDescription) -> Self {
        Self {
            co_simulation: description.co_simulation.is_some(),
            model_exchange: description.model_exchange.is_some(),
        }
    }
}

/// Resolves one function under the fmi-sys type of its name: `function!(required, library, sys,
/// fmi2Terminate)`; `optional` gives a `Function<Option<_>>`.
macro_rules! function {
    (required, $l:expr, $sys:ident, $name:ident) => {
        pastey::paste! {
            $crate::session::Function::required::<$sys::[<$name TYPE>]>($l, stringify!($name))?
        }
    };
    (optional, $l:expr, $sys:ident, $name:ident) => {
        pastey::paste! {
            $crate::session::Function::optional::<$sys::[<$name TYPE>]>($l, stringify!($name))
        }
    };
    (if $needed:expr, $l:expr, $sys:ident, $name:ident) => {
        pastey::paste! {
            $crate::session::Function::needed_if::<$sys::[<$name TYPE>]>(
                $needed,
                $l,
                stringify!($name),
            )?
        }
    };
}

/// The getter and setter of `$type` (`fmi2GetReal` / `fmi2SetReal` for `fmi2 Real`).
macro_rules! accessors {
    ($must:ident, $l:expr, $sys:ident, $p:ident $type:ident) => {
        pastey::paste! {
            $crate::session::Accessors {
                get: $crate::session::Function {
                    f: $crate::session::accessors!(@ $must, $l, $sys, [<$p Get $type>]),
                    name: stringify!([<$p Get $type>]),
                },
                set: $crate::session::Function {
                    f: $crate::session::accessors!(@ $must, $l, $sys, [<$p Set $type>]),
                    name: stringify!([<$p Set $type>]),
                },
                type_name: stringify!($type),
            }
        }
    };
    (@ required, $l:expr, $sys:ident, $name:ident) => {
        Some($crate::session::function!(required, $l, $sys, $name).f)
    };
    (@ optional, $l:expr, $sys:ident, $name:ident) => {
        $crate::session::function!(optional, $l, $sys, $name).f
    };
}

/// Resolves the [`Common`] functions of version `$p` (`fmi2` / `fmi3`): the names differ in the
/// prefix and in the words given (FMI 2 `FMUstate`, `DeSerialize`, `Real`, `Integer`,
/// `Derivatives`); the Model Exchange ones are required when `$me` is true.
macro_rules! common_functions {
    ($l:expr, $me:expr, $sys:ident, $p:ident, $state:ident, $deserialize:ident, $float64:ident, $int32:ident, $derivatives:ident) => {
        pastey::paste! {
            $crate::session::Common {
                free_instance: $crate::session::function!(required, $l, $sys, [<$p FreeInstance>]),
                set_debug_logging: $crate::session::function!(required, $l, $sys, [<$p SetDebugLogging>]),
                exit_initialization_mode: $crate::session::function!(required, $l, $sys, [<$p ExitInitializationMode>]),
                terminate: $crate::session::function!(required, $l, $sys, [<$p Terminate>]),
                reset: $crate::session::function!(required, $l, $sys, [<$p Reset>]),
                float64: $crate::session::accessors!(required, $l, $sys, $p $float64),
                int32: $crate::session::accessors!(required, $l, $sys, $p $int32),
                boolean: $crate::session::accessors!(required, $l, $sys, $p Boolean),
                string: $crate::session::accessors!(required, $l, $sys, $p String),
                states: $crate::session::States {
                    get: $crate::session::function!(optional, $l, $sys, [<$p Get $state>]),
                    set: $crate::session::function!(optional, $l, $sys, [<$p Set $state>]),
                    free: $crate::session::function!(optional, $l, $sys, [<$p Free $state>]),
                    size: $crate::session::function!(optional, $l, $sys, [<$p Serialized $state Size>]),
                    serialize: $crate::session::function!(optional, $l, $sys, [<$p Serialize $state>]),
                    deserialize: $crate::session::function!(optional, $l, $sys, [<$p $deserialize $state>]),
                },
                directional_derivative: $crate::session::function!(optional, $l, $sys, [<$p GetDirectionalDerivative>]),
                model_exchange: $crate::session::ModelExchangeFns {
                    enter_event_mode: $crate::session::function!(if $me, $l, $sys, [<$p EnterEventMode>]),
                    enter_continuous_time_mode: $crate::session::function!(if $me, $l, $sys, [<$p EnterContinuousTimeMode>]),
                    completed_integrator_step: $crate::session::function!(if $me, $l, $sys, [<$p CompletedIntegratorStep>]),
                    set_time: $crate::session::function!(if $me, $l, $sys, [<$p SetTime>]),
                    set_continuous_states: $crate::session::function!(if $me, $l, $sys, [<$p SetContinuousStates>]),
                    get_continuous_states: $crate::session::function!(if $me, $l, $sys, [<$p GetContinuousStates>]),
                    get_derivatives: $crate::session::function!(if $me, $l, $sys, [<$p Get $derivatives>]),
                    get_event_indicators: $crate::session::function!(if $me, $l, $sys, [<$p GetEventIndicators>]),
                    get_nominals: $crate::session::function!(if $me, $l, $sys, [<$p GetNominalsOfContinuousStates>]),
                },
            }
        }
    };
}

pub(crate) use {accessors, common_functions, function};

/// What differs between FMI 2.0 and 3.0; [`Session`] does the rest once for both.
pub(crate) trait Version: Sized + Send + Sync + 'static {
    const VERSION: FmiVersion;
    /// Whether `FreeInstance` may still be called after Fatal (FMI 3: yes, FMI 2: no call at all).
    const FREE_AFTER_FATAL: bool;
    type Boolean: CBoolean;
    /// `fmi2Byte` / `fmi3Byte` of serialized states.
    type Byte: 'static;
    type Get<T: 'static>: GetFn<T>;
    type Set<T: 'static>: SetFn<T>;
    type Derivative: DerivativeFn;
    /// The functions this version alone has (or has in its own shape).
    type Own: Send + Sync;
    /// What the instance must keep alive besides the log environment (FMI 2: the callbacks).
    type Keep;

    /// Resolves the functions of a loaded library; those of the declared `interfaces` are
    /// required.
    fn load(library: &Library, interfaces: Interfaces) -> Result<(Common<Self>, Self::Own)>;

    /// The resource location this version passes at instantiation, if any.
    fn resource_location(resources: &Path) -> Option<String>;

    /// Calls the version's instantiate function of `arguments.interface`; a null handle is
    /// refused by the caller.
    fn instantiate(api: &Api<Self>, arguments: Instantiation<'_>) -> Result<(Handle, Self::Keep)>;
    /// Model Exchange's event update: FMI 2 `fmi2NewDiscreteStates`, FMI 3
    /// `fmi3UpdateDiscreteStates`.
    fn update_discrete_states(s: &mut Session<Self>) -> Result<EventInfo>;
    /// The number of continuous states (`continuous`) or event indicators: FMI 2 has them from
    /// the model description (`described`), FMI 3 asks the instance.
    fn count(s: &mut Session<Self>, continuous: bool, described: usize) -> Result<usize>;

    /// After [`Session::experiment`] is set: FMI 2 passes it on at once.
    fn setup_experiment(s: &mut Session<Self>) -> Result<()>;
    fn enter_initialization_mode(s: &mut Session<Self>) -> Result<()>;
    fn do_step(s: &mut Session<Self>, t: f64, h: f64) -> Result<StepOutcome>;
    /// Reads a variable of a type other than Float64, Int32, Boolean and String.
    fn get_other(s: &mut Session<Self>, value_type: ValueType, vr: u32) -> Result<Value>;
    fn set_other(
        s: &mut Session<Self>,
        value_type: ValueType,
        vr: u32,
        value: &Value,
    ) -> Result<()>;
    /// `fmi2GetRealOutputDerivatives`; versions without it refuse.
    fn get_output_derivatives(
        _s: &mut Session<Self>,
        _vrs: &[u32],
        _orders: &[i32],
        _out: &mut [f64],
    ) -> Result<()> {
        Err(HarnessError::NotSupported {
            function: "get_output_derivatives",
            reason: "only FMI 2 output derivatives are imported",
        })
    }
    /// `fmi2SetRealInputDerivatives`; FMI 3 has no input derivatives.
    fn set_input_derivatives(
        _s: &mut Session<Self>,
        _vrs: &[u32],
        _orders: &[i32],
        _values: &[f64],
    ) -> Result<()> {
        Err(HarnessError::NotSupported {
            function: "set_input_derivatives",
            reason: "FMI 3 Co-Simulation has no input derivatives",
        })
    }
}

/// Start, stop and tolerance of the experiment (`setup_experiment`).
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Experiment {
    pub start: f64,
    pub stop: Option<f64>,
    pub tolerance: Option<f64>,
}

/// What instantiation passes, as C strings; `environment` is the log environment's address.
pub(crate) struct Instantiation<'a> {
    pub interface: Interface,
    pub name: &'a CStr,
    pub token: &'a CStr,
    /// The version's resource location, if any.
    pub resources: Option<&'a CStr>,
    pub logging_on: bool,
    pub environment: *mut c_void,
}

/// A loaded FMU library of version `V`: its functions, valid while it holds the library.
pub(crate) struct Api<V: Version> {
    pub common: Common<V>,
    pub own: V::Own,
    /// Keeps every pointer above valid; dropped last.
    _library: Library,
}

impl<V: Version> Api<V> {
    /// Resolves the functions of a loaded library. The ones the declared interfaces always use
    /// are required; those of optional capabilities and types are checked when called.
    pub fn load(library: Library, interfaces: Interfaces) -> Result<Self> {
        let (common, own) = V::load(&library, interfaces)?;
        Ok(Self {
            common,
            own,
            _library: library,
        })
    }
}

fn c_string(text: &str, what: &str) -> Result<CString> {
    CString::new(text)
        .map_err(|_| HarnessError::InvalidArgument(format!("{what} {text:?} contains a NUL byte")))
}

/// One instance of version `V`. Dropping it frees the instance.
pub(crate) struct Session<V: Version> {
    api: Arc<Api<V>>,
    handle: Handle,
    guard: CallGuard,
    /// Scratch space for FMI 2's `fmi2Boolean` conversions; grows once, then is reused.
    booleans: Vec<V::Boolean>,
    /// The experiment as `setup_experiment` left it, for `enter_initialization_mode`.
    pub experiment: Experiment,
    /// The callbacks and the environment they point to must outlive the instance.
    _keep: V::Keep,
    _environment: Box<Environment>,
}

// SAFETY: FMI lets an instance be used from any thread as long as calls on it do not overlap;
// `Session` is not `Sync` and every call takes `&mut self`, so they cannot overlap.
unsafe impl<V: Version> Send for Session<V> {}

impl<V: Version> Session<V> {
    /// Instantiates the FMU; `resources` is its `resources` folder.
    pub fn new(
        api: Arc<Api<V>>,
        interface: Interface,
        name: &str,
        token: &str,
        resources: &Path,
        logging_on: bool,
        sink: Arc<LogSink>,
    ) -> Result<Self> {
        let c_name = c_string(name, "instance name")?;
        let c_token = c_string(token, "instantiation token")?;
        let c_resources = V::resource_location(resources)
            .map(|r| c_string(&r, "resource location"))
            .transpose()?;
        let environment = Environment::new(sink.clone());
        let arguments = Instantiation {
            interface,
            name: &c_name,
            token: &c_token,
            resources: c_resources.as_deref(),
            logging_on,
            environment: &*environment as *const Environment as *mut c_void,
        };
        let (handle, keep) = V::instantiate(&api, arguments)?;
        if handle.is_null() {
            return Err(HarnessError::Instantiation {
                instance: name.to_owned(),
                log: sink.messages(),
            });
        }
        Ok(Self {
            api,
            handle,
            guard: CallGuard::new(sink, V::VERSION),
            booleans: Vec::new(),
            experiment: Experiment::default(),
            _keep: keep,
            _environment: environment,
        })
    }

    pub fn api(&self) -> &Api<V> {
        &self.api
    }

    /// Calls `f` on the handle between the guard's checks: refused after Fatal, and any status
    /// but OK and Warning becomes an error with the messages logged during the call.
    #[inline]
    pub fn call(&mut self, name: &'static str, f: impl FnOnce(Handle) -> RawStatus) -> Result<()> {
        let mark = self.guard.begin()?;
        let raw = f(self.handle);
        self.guard.finish(name, raw, mark)
    }

    /// Like [`Self::call`], but `f` also returns what it read, and `outcome` decides what the
    /// status and that mean: `None` is the error for the status.
    #[inline]
    pub fn call_with<X, T>(
        &mut self,
        name: &'static str,
        f: impl FnOnce(Handle) -> (RawStatus, X),
        outcome: impl FnOnce(&mut Self, backend::Decoded, X) -> Option<T>,
    ) -> Result<T> {
        let mark = self.guard.begin()?;
        let (raw, read) = f(self.handle);
        let status = self.guard.status(raw);
        outcome(self, status, read).ok_or_else(|| self.guard.error(name, status, mark))
    }

    /// Refuses after Fatal; for calls that do not reach the FMU.
    pub fn check_usable(&self) -> Result<()> {
        self.guard.begin().map(|_| ())
    }

    /// A function of the form `f(instance)`.
    pub fn plain(&mut self, f: Function<PlainFn>) -> Result<()> {
        // SAFETY: `handle` is a live instance of the library `f` came from.
        self.call(f.name, |h| unsafe { (f.f)(h) })
    }

    /// `fmi2SetupExperiment` / `fmi3EnterInitializationMode` with [`Self::experiment`].
    pub fn pass_experiment(&mut self, f: Function<ExperimentFn<V::Boolean>>) -> Result<()> {
        let Experiment {
            start,
            stop,
            tolerance,
        } = self.experiment;
        let defined = |x: Option<f64>| V::Boolean::from(x.is_some());
        let (tol, stop_time) = (tolerance.unwrap_or(0.0), stop.unwrap_or(0.0));
        // SAFETY: `handle` is a live instance of the library `f` came from; plain values.
        self.call(f.name, |h| unsafe {
            (f.f)(h, defined(tolerance), tol, start, defined(stop), stop_time)
        })
    }

    /// `Get<Type>` of any scalar type.
    #[inline]
    pub fn get<T, G: GetFn<T>>(
        &mut self,
        f: Function<Option<G>>,
        vrs: &[u32],
        out: &mut [T],
    ) -> Result<()> {
        let f = f.need()?;
        // SAFETY: live handle of `f`'s library; `out` has one slot per value reference (checked by
        // `FmuInstance`, or one of each here).
        self.call(f.name, |h| unsafe { f.f.get(h, vrs, out) })
    }

    /// `Set<Type>` of any scalar type.
    #[inline]
    pub fn set<T, S: SetFn<T>>(
        &mut self,
        f: Function<Option<S>>,
        vrs: &[u32],
        values: &[T],
    ) -> Result<()> {
        let f = f.need()?;
        // SAFETY: live handle of `f`'s library; one value per value reference.
        self.call(f.name, |h| unsafe { f.f.set(h, vrs, values) })
    }

    /// One value of any scalar type.
    pub fn get_one<T: Default + Copy, G: GetFn<T>>(
        &mut self,
        f: Function<Option<G>>,
        vr: u32,
    ) -> Result<T> {
        let mut value = [T::default()];
        self.get(f, &[vr], &mut value)?;
        Ok(value[0])
    }

    pub fn set_one<T, S: SetFn<T>>(
        &mut self,
        f: Function<Option<S>>,
        vr: u32,
        value: T,
    ) -> Result<()> {
        self.set(f, &[vr], &[value])
    }

    /// An integer variable read through `a`, as a [`Value`].
    pub fn get_integer_as<T, G>(&mut self, a: Accessors<G, impl Copy>, vr: u32) -> Result<Value>
    where
        T: Default + Copy + Into<i64>,
        G: GetFn<T>,
    {
        Ok(Value::Integer(self.get_one(a.get, vr)?.into()))
    }

    /// An integer variable written through `a`, if `value` is an integer in its type's range.
    pub fn set_integer_as<T, S>(
        &mut self,
        a: Accessors<impl Copy, S>,
        vr: u32,
        value: &Value,
    ) -> Result<()>
    where
        T: TryFrom<i64>,
        S: SetFn<T>,
    {
        let v = backend::integer_of(value, a.type_name)?;
        self.set_one(a.set, vr, v)
    }

    /// `f(instance, values, n)` for a Model Exchange vector the FMU fills.
    fn vector_out(&mut self, f: Function<Option<VectorOutFn>>, out: &mut [f64]) -> Result<()> {
        let f = f.need()?;
        // SAFETY: live handle of `f`'s library; `out` is writable for its length, passed as n.
        self.call(f.name, |h| unsafe { (f.f)(h, out.as_mut_ptr(), out.len()) })
    }

    fn free_instance(&mut self) {
        let free = self.api.common.free_instance.f;
        // SAFETY: the handle came from the version's instantiate and is freed exactly once, here.
        unsafe { free(self.handle) };
    }
}

impl<V: Version> Drop for Session<V> {
    fn drop(&mut self) {
        if V::FREE_AFTER_FATAL || !self.guard.fatal {
            self.free_instance();
        }
    }
}

impl<V: Version> Backend for Session<V> {
    fn get_output_derivatives(
        &mut self,
        vrs: &[u32],
        orders: &[i32],
        out: &mut [f64],
    ) -> Result<()> {
        V::get_output_derivatives(self, vrs, orders, out)
    }

    fn set_input_derivatives(&mut self, vrs: &[u32], orders: &[i32], values: &[f64]) -> Result<()> {
        V::set_input_derivatives(self, vrs, orders, values)
    }

    fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Result<()> {
        let owned = categories
            .iter()
            .map(|c| c_string(c, "log category"))
            .collect::<Result<Vec<_>>>()?;
        let pointers: Vec<*const c_char> = owned.iter().map(|c| c.as_ptr()).collect();
        let f = self.api.common.set_debug_logging;
        // SAFETY: live handle of `f`'s library; `pointers` holds valid C strings alive during the
        // call.
        self.call(f.name, |h| unsafe {
            (f.f)(h, on.into(), pointers.len(), pointers.as_ptr())
        })
    }

    fn setup_experiment(
        &mut self,
        start: f64,
        stop: Option<f64>,
        tolerance: Option<f64>,
    ) -> Result<()> {
        self.check_usable()?;
        self.experiment = Experiment {
            start,
            stop,
            tolerance,
        };
        V::setup_experiment(self)
    }

    fn enter_initialization_mode(&mut self) -> Result<()> {
        V::enter_initialization_mode(self)
    }

    fn exit_initialization_mode(&mut self) -> Result<()> {
        self.plain(self.api.common.exit_initialization_mode)
    }

    #[inline]
    fn do_step(&mut self, t: f64, h: f64) -> Result<StepOutcome> {
        V::do_step(self, t, h)
    }

    fn terminate(&mut self) -> Result<()> {
        self.plain(self.api.common.terminate)
    }

    fn reset(&mut self) -> Result<()> {
        self.plain(self.api.common.reset)
    }

    #[inline]
    fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Result<()> {
        self.get(self.api.common.float64.get, vrs, out)
    }

    #[inline]
    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<()> {
        self.set(self.api.common.float64.set, vrs, values)
    }

    fn get_integer(&mut self, vrs: &[u32], out: &mut [i32]) -> Result<()> {
        self.get(self.api.common.int32.get, vrs, out)
    }

    fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Result<()> {
        self.set(self.api.common.int32.set, vrs, values)
    }

    fn get_boolean(&mut self, vrs: &[u32], out: &mut [bool]) -> Result<()> {
        let mut booleans = std::mem::take(&mut self.booleans);
        booleans.resize(vrs.len(), V::Boolean::default());
        let result = self.get(self.api.common.boolean.get, vrs, &mut booleans);
        if result.is_ok() {
            for (o, b) in out.iter_mut().zip(&booleans) {
                *o = b.is_true();
            }
        }
        self.booleans = booleans;
        result
    }

    fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> Result<()> {
        let mut booleans = std::mem::take(&mut self.booleans);
        booleans.clear();
        booleans.extend(values.iter().map(|&b| V::Boolean::from(b)));
        let result = self.set(self.api.common.boolean.set, vrs, &booleans);
        self.booleans = booleans;
        result
    }

    fn get_string(&mut self, vrs: &[u32]) -> Result<Vec<String>> {
        let mut pointers: Vec<*const c_char> = vec![std::ptr::null(); vrs.len()];
        self.get(self.api.common.string.get, vrs, &mut pointers)?;
        Ok(pointers
            .into_iter()
            .map(|p| {
                if p.is_null() {
                    String::new()
                } else {
                    // SAFETY: the FMU returned a NUL-terminated string, valid until its next call;
                    // it is copied right away.
                    unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
                }
            })
            .collect())
    }

    fn set_string(&mut self, vrs: &[u32], values: &[&str]) -> Result<()> {
        let owned = values
            .iter()
            .map(|v| c_string(v, "string value"))
            .collect::<Result<Vec<_>>>()?;
        let pointers: Vec<*const c_char> = owned.iter().map(|c| c.as_ptr()).collect();
        self.set(self.api.common.string.set, vrs, &pointers)
    }

    fn get_value(&mut self, value_type: ValueType, vr: u32) -> Result<Value> {
        Ok(match value_type {
            ValueType::Float64 => Value::Real(self.get_one(self.api.common.float64.get, vr)?),
            ValueType::Int32 => self.get_integer_as(self.api.common.int32, vr)?,
            ValueType::Boolean => {
                let mut v = [false];
                self.get_boolean(&[vr], &mut v)?;
                Value::Boolean(v[0])
            }
            ValueType::String => Value::String(self.get_string(&[vr])?.remove(0)),
            other => V::get_other(self, other, vr)?,
        })
    }

    fn set_value(&mut self, value_type: ValueType, vr: u32, value: &Value) -> Result<()> {
        match value_type {
            ValueType::Float64 => {
                let v = backend::real_of(value, self.api.common.float64.type_name)?;
                self.set_one(self.api.common.float64.set, vr, v)
            }
            ValueType::Int32 => self.set_integer_as(self.api.common.int32, vr, value),
            ValueType::Boolean => self.set_boolean(&[vr], &[backend::boolean_of(value)?]),
            ValueType::String => self.set_string(&[vr], &[backend::string_of(value)?]),
            other => V::set_other(self, other, vr, value),
        }
    }

    fn get_state(&mut self, mut state: StateHandle) -> Result<StateHandle> {
        let f = self.api.common.states.get.need()?;
        // SAFETY: live handle of `f`'s library; `state` is NULL or a state of this instance.
        self.call(f.name, |h| unsafe { (f.f)(h, &mut state) })?;
        Ok(state)
    }

    fn set_state(&mut self, state: StateHandle) -> Result<()> {
        let f = self.api.common.states.set.need()?;
        // SAFETY: live handle of `f`'s library; `state` is a live state of this instance.
        self.call(f.name, |h| unsafe { (f.f)(h, state) })
    }

    fn free_state(&mut self, mut state: StateHandle) -> Result<()> {
        let f = self.api.common.states.free.need()?;
        // SAFETY: live handle of `f`'s library; `state` is a live state of this instance, freed
        // once.
        self.call(f.name, |h| unsafe { (f.f)(h, &mut state) })
    }

    fn serialize_state(&mut self, state: StateHandle) -> Result<Vec<u8>> {
        let size_of = self.api.common.states.size.need()?;
        let serialize = self.api.common.states.serialize.need()?;
        let mut size = 0usize;
        // SAFETY: live handle and state; `size` is a local.
        self.call(size_of.name, |h| unsafe {
            (size_of.f)(h, state, &mut size)
        })?;
        let mut bytes = vec![0u8; size];
        // SAFETY: `bytes` has exactly the `size` bytes the FMU asked for (`fmi2Byte` and
        // `fmi3Byte` are both one byte).
        self.call(serialize.name, |h| unsafe {
            (serialize.f)(h, state, bytes.as_mut_ptr().cast(), size)
        })?;
        Ok(bytes)
    }

    fn deserialize_state(&mut self, bytes: &[u8]) -> Result<StateHandle> {
        let f = self.api.common.states.deserialize.need()?;
        let mut state = std::ptr::null_mut();
        // SAFETY: live handle; `bytes` is readable for its length; the FMU writes a new state.
        self.call(f.name, |h| unsafe {
            (f.f)(h, bytes.as_ptr().cast(), bytes.len(), &mut state)
        })?;
        Ok(state)
    }

    fn directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        sensitivity: &mut [f64],
    ) -> Result<()> {
        let f = self.api.common.directional_derivative.need()?;
        // SAFETY: live handle; `seed` matches `knowns`, `sensitivity` matches `unknowns` (checked
        // by `FmuInstance`).
        self.call(f.name, |h| unsafe {
            f.f.derivative(h, unknowns, knowns, seed, sensitivity)
        })
    }

    fn sink(&self) -> &Arc<LogSink> {
        &self.guard.sink
    }

    fn enter_event_mode(&mut self) -> Result<()> {
        let f = self.api.common.model_exchange.enter_event_mode.need()?;
        self.plain(f)
    }

    fn update_discrete_states(&mut self) -> Result<EventInfo> {
        V::update_discrete_states(self)
    }

    fn enter_continuous_time_mode(&mut self) -> Result<()> {
        let f = self
            .api
            .common
            .model_exchange
            .enter_continuous_time_mode
            .need()?;
        self.plain(f)
    }

    fn completed_integrator_step(&mut self, no_set_state_prior: bool) -> Result<IntegratorStep> {
        let f = self
            .api
            .common
            .model_exchange
            .completed_integrator_step
            .need()?;
        let (mut enter, mut terminate) = (V::Boolean::default(), V::Boolean::default());
        // SAFETY: live handle of `f`'s library; the out pointers point to locals.
        self.call(f.name, |h| unsafe {
            (f.f)(h, no_set_state_prior.into(), &mut enter, &mut terminate)
        })?;
        Ok(IntegratorStep {
            enter_event_mode: enter.is_true(),
            terminate_simulation: terminate.is_true(),
        })
    }

    fn set_time(&mut self, time: f64) -> Result<()> {
        let f = self.api.common.model_exchange.set_time.need()?;
        // SAFETY: live handle of `f`'s library; a plain value.
        self.call(f.name, |h| unsafe { (f.f)(h, time) })
    }

    fn set_continuous_states(&mut self, x: &[f64]) -> Result<()> {
        let f = self
            .api
            .common
            .model_exchange
            .set_continuous_states
            .need()?;
        // SAFETY: live handle of `f`'s library; `x` is readable for its length, passed as nx.
        self.call(f.name, |h| unsafe { (f.f)(h, x.as_ptr(), x.len()) })
    }

    fn get_continuous_states(&mut self, x: &mut [f64]) -> Result<()> {
        self.vector_out(self.api.common.model_exchange.get_continuous_states, x)
    }

    fn get_derivatives(&mut self, dx: &mut [f64]) -> Result<()> {
        self.vector_out(self.api.common.model_exchange.get_derivatives, dx)
    }

    fn get_event_indicators(&mut self, z: &mut [f64]) -> Result<()> {
        self.vector_out(self.api.common.model_exchange.get_event_indicators, z)
    }

    fn get_nominals_of_continuous_states(&mut self, nominals: &mut [f64]) -> Result<()> {
        self.vector_out(self.api.common.model_exchange.get_nominals, nominals)
    }

    fn count(&mut self, continuous: bool, described: usize) -> Result<usize> {
        V::count(self, continuous, described)
    }
}

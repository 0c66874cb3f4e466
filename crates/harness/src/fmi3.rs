//! FMI 3.0 co-simulation: the library's functions and one instance over them.

use std::ffi::{c_char, c_void, CStr, CString};
use std::sync::Arc;

use fmi_sys::fmi3 as sys;
use libloading::Library;

use super::backend::{self, Backend, CallGuard, StepOutcome};
use super::error::{HarnessError, Result};
use super::library::{optional, required, FnOf};
use super::logger::{fmi3_log, Environment, LogSink};
use super::model_description::{Value, ValueType};
use super::status::Status;

/// Every `fmi3Get<Type>` of a scalar type has this shape.
type Getter<T> = unsafe extern "C" fn(
    sys::fmi3Instance,
    *const sys::fmi3ValueReference,
    usize,
    *mut T,
    usize,
) -> sys::fmi3Status;
/// Every `fmi3Set<Type>` of a scalar type has this shape.
type Setter<T> = unsafe extern "C" fn(
    sys::fmi3Instance,
    *const sys::fmi3ValueReference,
    usize,
    *const T,
    usize,
) -> sys::fmi3Status;

/// The get/set pair of one scalar type and the names for messages.
struct Accessors<T> {
    get: Option<Getter<T>>,
    set: Option<Setter<T>>,
    get_name: &'static str,
    set_name: &'static str,
}

impl<T> Accessors<T> {
    /// Resolves `fmi3Get<Type>` / `fmi3Set<Type>`; with `must`, their absence fails the load.
    fn load(
        library: &Library,
        get_name: &'static str,
        set_name: &'static str,
        must: bool,
    ) -> Result<Self> {
        let (get, set) = if must {
            (
                Some(required::<Option<Getter<T>>>(library, get_name)?),
                Some(required::<Option<Setter<T>>>(library, set_name)?),
            )
        } else {
            (
                optional::<Option<Getter<T>>>(library, get_name),
                optional::<Option<Setter<T>>>(library, set_name),
            )
        };
        Ok(Self {
            get,
            set,
            get_name: get_name.trim_end_matches('\0'),
            set_name: set_name.trim_end_matches('\0'),
        })
    }
}

// The standard's types have the shapes above: these fail to compile if fmi-sys disagrees.
const _: Option<Getter<f64>> = None::<FnOf<sys::fmi3GetFloat64TYPE>>;
const _: Option<Setter<f64>> = None::<FnOf<sys::fmi3SetFloat64TYPE>>;
const _: Option<Getter<bool>> = None::<FnOf<sys::fmi3GetBooleanTYPE>>;
const _: Option<Setter<bool>> = None::<FnOf<sys::fmi3SetBooleanTYPE>>;
const _: Option<Getter<u64>> = None::<FnOf<sys::fmi3GetUInt64TYPE>>;
const _: Option<Setter<i8>> = None::<FnOf<sys::fmi3SetInt8TYPE>>;

/// The FMI 3 functions, resolved once when the library is loaded.
pub(crate) struct Api {
    instantiate: FnOf<sys::fmi3InstantiateCoSimulationTYPE>,
    free_instance: FnOf<sys::fmi3FreeInstanceTYPE>,
    set_debug_logging: FnOf<sys::fmi3SetDebugLoggingTYPE>,
    enter_initialization_mode: FnOf<sys::fmi3EnterInitializationModeTYPE>,
    exit_initialization_mode: FnOf<sys::fmi3ExitInitializationModeTYPE>,
    terminate: FnOf<sys::fmi3TerminateTYPE>,
    reset: FnOf<sys::fmi3ResetTYPE>,
    do_step: FnOf<sys::fmi3DoStepTYPE>,
    float64: Accessors<f64>,
    float32: Accessors<f32>,
    int8: Accessors<i8>,
    uint8: Accessors<u8>,
    int16: Accessors<i16>,
    uint16: Accessors<u16>,
    int32: Accessors<i32>,
    uint32: Accessors<u32>,
    int64: Accessors<i64>,
    uint64: Accessors<u64>,
    boolean: Accessors<bool>,
    get_string: FnOf<sys::fmi3GetStringTYPE>,
    set_string: FnOf<sys::fmi3SetStringTYPE>,
    get_fmu_state: Option<FnOf<sys::fmi3GetFMUStateTYPE>>,
    set_fmu_state: Option<FnOf<sys::fmi3SetFMUStateTYPE>>,
    free_fmu_state: Option<FnOf<sys::fmi3FreeFMUStateTYPE>>,
    serialized_size: Option<FnOf<sys::fmi3SerializedFMUStateSizeTYPE>>,
    serialize: Option<FnOf<sys::fmi3SerializeFMUStateTYPE>>,
    deserialize: Option<FnOf<sys::fmi3DeserializeFMUStateTYPE>>,
    directional_derivative: Option<FnOf<sys::fmi3GetDirectionalDerivativeTYPE>>,
    /// Keeps every pointer above valid; dropped last.
    _library: Library,
}

impl Api {
    /// Resolves the functions of a loaded FMI 3 library. The ones co-simulation always uses are
    /// required; other scalar types and optional capabilities are checked when called.
    pub fn load(library: Library) -> Result<Self> {
        let l = &library;
        Ok(Self {
            instantiate: required::<sys::fmi3InstantiateCoSimulationTYPE>(
                l,
                "fmi3InstantiateCoSimulation\0",
            )?,
            free_instance: required::<sys::fmi3FreeInstanceTYPE>(l, "fmi3FreeInstance\0")?,
            set_debug_logging: required::<sys::fmi3SetDebugLoggingTYPE>(
                l,
                "fmi3SetDebugLogging\0",
            )?,
            enter_initialization_mode: required::<sys::fmi3EnterInitializationModeTYPE>(
                l,
                "fmi3EnterInitializationMode\0",
            )?,
            exit_initialization_mode: required::<sys::fmi3ExitInitializationModeTYPE>(
                l,
                "fmi3ExitInitializationMode\0",
            )?,
            terminate: required::<sys::fmi3TerminateTYPE>(l, "fmi3Terminate\0")?,
            reset: required::<sys::fmi3ResetTYPE>(l, "fmi3Reset\0")?,
            do_step: required::<sys::fmi3DoStepTYPE>(l, "fmi3DoStep\0")?,
            float64: Accessors::load(l, "fmi3GetFloat64\0", "fmi3SetFloat64\0", true)?,
            float32: Accessors::load(l, "fmi3GetFloat32\0", "fmi3SetFloat32\0", false)?,
            int8: Accessors::load(l, "fmi3GetInt8\0", "fmi3SetInt8\0", false)?,
            uint8: Accessors::load(l, "fmi3GetUInt8\0", "fmi3SetUInt8\0", false)?,
            int16: Accessors::load(l, "fmi3GetInt16\0", "fmi3SetInt16\0", false)?,
            uint16: Accessors::load(l, "fmi3GetUInt16\0", "fmi3SetUInt16\0", false)?,
            int32: Accessors::load(l, "fmi3GetInt32\0", "fmi3SetInt32\0", true)?,
            uint32: Accessors::load(l, "fmi3GetUInt32\0", "fmi3SetUInt32\0", false)?,
            int64: Accessors::load(l, "fmi3GetInt64\0", "fmi3SetInt64\0", false)?,
            uint64: Accessors::load(l, "fmi3GetUInt64\0", "fmi3SetUInt64\0", false)?,
            boolean: Accessors::load(l, "fmi3GetBoolean\0", "fmi3SetBoolean\0", true)?,
            get_string: required::<sys::fmi3GetStringTYPE>(l, "fmi3GetString\0")?,
            set_string: required::<sys::fmi3SetStringTYPE>(l, "fmi3SetString\0")?,
            get_fmu_state: optional::<sys::fmi3GetFMUStateTYPE>(l, "fmi3GetFMUState\0"),
            set_fmu_state: optional::<sys::fmi3SetFMUStateTYPE>(l, "fmi3SetFMUState\0"),
            free_fmu_state: optional::<sys::fmi3FreeFMUStateTYPE>(l, "fmi3FreeFMUState\0"),
            serialized_size: optional::<sys::fmi3SerializedFMUStateSizeTYPE>(
                l,
                "fmi3SerializedFMUStateSize\0",
            ),
            serialize: optional::<sys::fmi3SerializeFMUStateTYPE>(l, "fmi3SerializeFMUState\0"),
            deserialize: optional::<sys::fmi3DeserializeFMUStateTYPE>(
                l,
                "fmi3DeserializeFMUState\0",
            ),
            directional_derivative: optional::<sys::fmi3GetDirectionalDerivativeTYPE>(
                l,
                "fmi3GetDirectionalDerivative\0",
            ),
            _library: library,
        })
    }
}

fn c_string(text: &str, what: &str) -> Result<CString> {
    CString::new(text)
        .map_err(|_| HarnessError::InvalidArgument(format!("{what} {text:?} contains a NUL byte")))
}

fn need<T>(function: Option<T>, name: &'static str) -> Result<T> {
    function.ok_or(HarnessError::NotSupported {
        function: name,
        reason: "the library does not export it",
    })
}

/// An FMI 3 co-simulation instance. Dropping it frees the instance.
pub(crate) struct Instance {
    api: Arc<Api>,
    instance: sys::fmi3Instance,
    guard: CallGuard,
    /// Start, stop and tolerance from `setup_experiment`, passed to enterInitializationMode.
    experiment: (f64, Option<f64>, Option<f64>),
    /// The environment the FMU hands back to the logger; must outlive the instance.
    _environment: Box<Environment>,
}

// SAFETY: FMI 3 lets an instance be used from any thread as long as calls on it do not overlap;
// `Instance` is not `Sync` and every call takes `&mut self`, so they cannot overlap.
unsafe impl Send for Instance {}

impl Instance {
    /// `resource_path` is the resources directory with a trailing separator, or `None`.
    pub fn new(
        api: Arc<Api>,
        name: &str,
        token: &str,
        resource_path: Option<&str>,
        logging_on: bool,
        sink: Arc<LogSink>,
    ) -> Result<Self> {
        let c_name = c_string(name, "instance name")?;
        let c_token = c_string(token, "instantiation token")?;
        let c_resources = resource_path
            .map(|p| c_string(p, "resource path"))
            .transpose()?;
        let environment = Environment::new(sink.clone());
        // SAFETY: the strings are NUL-terminated (or NULL for no resources) and live across the
        // call; the environment is boxed and kept until after fmi3FreeInstance in `drop`.
        let instance = unsafe {
            (api.instantiate)(
                c_name.as_ptr(),
                c_token.as_ptr(),
                c_resources
                    .as_ref()
                    .map_or(std::ptr::null(), |c| c.as_ptr()),
                false,
                logging_on,
                false,
                false,
                std::ptr::null(),
                0,
                &*environment as *const Environment as *mut c_void,
                Some(fmi3_log),
                None,
            )
        };
        if instance.is_null() {
            return Err(HarnessError::Instantiation {
                instance: name.to_owned(),
                log: sink.messages(),
            });
        }
        Ok(Self {
            api,
            instance,
            guard: CallGuard::new(sink),
            experiment: (0.0, None, None),
            _environment: environment,
        })
    }

    fn get_one<T: Default + Copy>(&mut self, a: fn(&Api) -> &Accessors<T>, vr: u32) -> Result<T> {
        let mut value = [T::default()];
        get_scalars(
            &mut self.guard,
            self.instance,
            a(&self.api),
            &[vr],
            &mut value,
        )?;
        Ok(value[0])
    }

    fn set_one<T>(&mut self, a: fn(&Api) -> &Accessors<T>, vr: u32, value: T) -> Result<()> {
        set_scalars(
            &mut self.guard,
            self.instance,
            a(&self.api),
            &[vr],
            &[value],
        )
    }
}

/// `fmi3Get<Type>` through the instance's guard.
#[inline]
fn get_scalars<T>(
    guard: &mut CallGuard,
    instance: sys::fmi3Instance,
    a: &Accessors<T>,
    vrs: &[u32],
    out: &mut [T],
) -> Result<()> {
    let get = need(a.get, a.get_name)?;
    let mark = guard.begin()?;
    // SAFETY: valid instance; `out` has one slot per value reference (checked by the caller).
    let raw = unsafe {
        get(
            instance,
            vrs.as_ptr(),
            vrs.len(),
            out.as_mut_ptr(),
            out.len(),
        )
    };
    guard.finish(a.get_name, raw, mark)
}

/// `fmi3Set<Type>` through the instance's guard.
#[inline]
fn set_scalars<T>(
    guard: &mut CallGuard,
    instance: sys::fmi3Instance,
    a: &Accessors<T>,
    vrs: &[u32],
    values: &[T],
) -> Result<()> {
    let set = need(a.set, a.set_name)?;
    let mark = guard.begin()?;
    // SAFETY: valid instance; one value per value reference (checked by the caller).
    let raw = unsafe {
        set(
            instance,
            vrs.as_ptr(),
            vrs.len(),
            values.as_ptr(),
            values.len(),
        )
    };
    guard.finish(a.set_name, raw, mark)
}

impl Drop for Instance {
    fn drop(&mut self) {
        // SAFETY: the instance came from fmi3InstantiateCoSimulation and is freed exactly once,
        // here; FMI 3 allows fmi3FreeInstance in every state, even after Fatal.
        unsafe { (self.api.free_instance)(self.instance) };
    }
}

impl Backend for Instance {
    fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Result<()> {
        let owned = categories
            .iter()
            .map(|c| c_string(c, "log category"))
            .collect::<Result<Vec<_>>>()?;
        let pointers: Vec<*const c_char> = owned.iter().map(|c| c.as_ptr()).collect();
        let mark = self.guard.begin()?;
        // SAFETY: valid instance; `pointers` holds valid C strings alive during the call.
        let raw = unsafe {
            (self.api.set_debug_logging)(self.instance, on, pointers.len(), pointers.as_ptr())
        };
        self.guard.finish("fmi3SetDebugLogging", raw, mark)
    }

    fn setup_experiment(
        &mut self,
        start: f64,
        stop: Option<f64>,
        tolerance: Option<f64>,
    ) -> Result<()> {
        self.guard.begin()?;
        self.experiment = (start, stop, tolerance);
        Ok(())
    }

    fn enter_initialization_mode(&mut self) -> Result<()> {
        let (start, stop, tolerance) = self.experiment;
        let mark = self.guard.begin()?;
        // SAFETY: valid instance; plain values.
        let raw = unsafe {
            (self.api.enter_initialization_mode)(
                self.instance,
                tolerance.is_some(),
                tolerance.unwrap_or(0.0),
                start,
                stop.is_some(),
                stop.unwrap_or(0.0),
            )
        };
        self.guard.finish("fmi3EnterInitializationMode", raw, mark)
    }

    fn exit_initialization_mode(&mut self) -> Result<()> {
        let mark = self.guard.begin()?;
        // SAFETY: valid instance.
        let raw = unsafe { (self.api.exit_initialization_mode)(self.instance) };
        self.guard.finish("fmi3ExitInitializationMode", raw, mark)
    }

    #[inline]
    fn do_step(&mut self, t: f64, h: f64) -> Result<StepOutcome> {
        let mark = self.guard.begin()?;
        let (mut event, mut terminate, mut early) = (false, false, false);
        let mut last = t;
        // SAFETY: valid instance; the out pointers point to locals of the right types.
        let raw = unsafe {
            (self.api.do_step)(
                self.instance,
                t,
                h,
                true,
                &mut event,
                &mut terminate,
                &mut early,
                &mut last,
            )
        };
        match self.guard.status(raw) {
            status if status.is_success() && terminate => Ok(StepOutcome::Terminated { at: last }),
            status if status.is_success() => Ok(StepOutcome::Completed),
            Status::Discard if terminate => Ok(StepOutcome::Terminated { at: last }),
            status => Err(self.guard.error("fmi3DoStep", status, mark)),
        }
    }

    fn terminate(&mut self) -> Result<()> {
        let mark = self.guard.begin()?;
        // SAFETY: valid instance.
        let raw = unsafe { (self.api.terminate)(self.instance) };
        self.guard.finish("fmi3Terminate", raw, mark)
    }

    fn reset(&mut self) -> Result<()> {
        let mark = self.guard.begin()?;
        // SAFETY: valid instance.
        let raw = unsafe { (self.api.reset)(self.instance) };
        self.guard.finish("fmi3Reset", raw, mark)
    }

    #[inline]
    fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Result<()> {
        get_scalars(&mut self.guard, self.instance, &self.api.float64, vrs, out)
    }

    #[inline]
    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<()> {
        set_scalars(
            &mut self.guard,
            self.instance,
            &self.api.float64,
            vrs,
            values,
        )
    }

    fn get_integer(&mut self, vrs: &[u32], out: &mut [i32]) -> Result<()> {
        get_scalars(&mut self.guard, self.instance, &self.api.int32, vrs, out)
    }

    fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Result<()> {
        set_scalars(&mut self.guard, self.instance, &self.api.int32, vrs, values)
    }

    fn get_boolean(&mut self, vrs: &[u32], out: &mut [bool]) -> Result<()> {
        get_scalars(&mut self.guard, self.instance, &self.api.boolean, vrs, out)
    }

    fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> Result<()> {
        set_scalars(
            &mut self.guard,
            self.instance,
            &self.api.boolean,
            vrs,
            values,
        )
    }

    fn get_string(&mut self, vrs: &[u32]) -> Result<Vec<String>> {
        let mut pointers: Vec<sys::fmi3String> = vec![std::ptr::null(); vrs.len()];
        let mark = self.guard.begin()?;
        // SAFETY: valid instance; `pointers` has one slot per value reference.
        let raw = unsafe {
            (self.api.get_string)(
                self.instance,
                vrs.as_ptr(),
                vrs.len(),
                pointers.as_mut_ptr(),
                pointers.len(),
            )
        };
        self.guard.finish("fmi3GetString", raw, mark)?;
        Ok(pointers
            .into_iter()
            .map(|p| {
                if p.is_null() {
                    String::new()
                } else {
                    // SAFETY: a NUL-terminated string owned by the FMU, valid until its next call;
                    // copied right away.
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
        let pointers: Vec<sys::fmi3String> = owned.iter().map(|c| c.as_ptr()).collect();
        let mark = self.guard.begin()?;
        // SAFETY: valid instance; one string per value reference, alive during the call.
        let raw = unsafe {
            (self.api.set_string)(
                self.instance,
                vrs.as_ptr(),
                vrs.len(),
                pointers.as_ptr(),
                pointers.len(),
            )
        };
        self.guard.finish("fmi3SetString", raw, mark)
    }

    fn get_value(&mut self, value_type: ValueType, vr: u32) -> Result<Value> {
        Ok(match value_type {
            ValueType::Float64 => Value::Real(self.get_one(|a| &a.float64, vr)?),
            ValueType::Float32 => Value::Real(self.get_one(|a| &a.float32, vr)?.into()),
            ValueType::Int8 => Value::Integer(self.get_one(|a| &a.int8, vr)?.into()),
            ValueType::UInt8 => Value::Integer(self.get_one(|a| &a.uint8, vr)?.into()),
            ValueType::Int16 => Value::Integer(self.get_one(|a| &a.int16, vr)?.into()),
            ValueType::UInt16 => Value::Integer(self.get_one(|a| &a.uint16, vr)?.into()),
            ValueType::Int32 => Value::Integer(self.get_one(|a| &a.int32, vr)?.into()),
            ValueType::UInt32 => Value::Integer(self.get_one(|a| &a.uint32, vr)?.into()),
            ValueType::Int64 | ValueType::Enumeration => {
                Value::Integer(self.get_one(|a| &a.int64, vr)?)
            }
            ValueType::UInt64 => {
                let v = self.get_one(|a| &a.uint64, vr)?;
                Value::Integer(i64::try_from(v).map_err(|_| {
                    HarnessError::InvalidArgument(format!("UInt64 value {v} exceeds i64"))
                })?)
            }
            ValueType::Boolean => Value::Boolean(self.get_one(|a| &a.boolean, vr)?),
            ValueType::String => Value::String(self.get_string(&[vr])?.remove(0)),
            other => return Err(backend::unsupported_type(other)),
        })
    }

    fn set_value(&mut self, value_type: ValueType, vr: u32, value: &Value) -> Result<()> {
        use backend::{integer_of, real_of};
        match value_type {
            ValueType::Float64 => self.set_one(|a| &a.float64, vr, real_of(value, "Float64")?),
            ValueType::Float32 => {
                self.set_one(|a| &a.float32, vr, real_of(value, "Float32")? as f32)
            }
            ValueType::Int8 => self.set_one(|a| &a.int8, vr, integer_of(value, "Int8")?),
            ValueType::UInt8 => self.set_one(|a| &a.uint8, vr, integer_of(value, "UInt8")?),
            ValueType::Int16 => self.set_one(|a| &a.int16, vr, integer_of(value, "Int16")?),
            ValueType::UInt16 => self.set_one(|a| &a.uint16, vr, integer_of(value, "UInt16")?),
            ValueType::Int32 => self.set_one(|a| &a.int32, vr, integer_of(value, "Int32")?),
            ValueType::UInt32 => self.set_one(|a| &a.uint32, vr, integer_of(value, "UInt32")?),
            ValueType::Int64 | ValueType::Enumeration => {
                self.set_one(|a| &a.int64, vr, integer_of(value, "Int64")?)
            }
            ValueType::UInt64 => self.set_one(|a| &a.uint64, vr, integer_of(value, "UInt64")?),
            ValueType::Boolean => self.set_one(|a| &a.boolean, vr, backend::boolean_of(value)?),
            ValueType::String => self.set_string(&[vr], &[backend::string_of(value)?]),
            other => Err(backend::unsupported_type(other)),
        }
    }

    fn get_state(&mut self, mut state: *mut c_void) -> Result<*mut c_void> {
        let get = need(self.api.get_fmu_state, "fmi3GetFMUState")?;
        let mark = self.guard.begin()?;
        // SAFETY: valid instance; `state` is NULL or a state of this instance.
        let raw = unsafe { get(self.instance, &mut state) };
        self.guard.finish("fmi3GetFMUState", raw, mark)?;
        Ok(state)
    }

    fn set_state(&mut self, state: *mut c_void) -> Result<()> {
        let set = need(self.api.set_fmu_state, "fmi3SetFMUState")?;
        let mark = self.guard.begin()?;
        // SAFETY: valid instance; `state` is a live state of this instance.
        let raw = unsafe { set(self.instance, state) };
        self.guard.finish("fmi3SetFMUState", raw, mark)
    }

    fn free_state(&mut self, mut state: *mut c_void) -> Result<()> {
        let free_state = need(self.api.free_fmu_state, "fmi3FreeFMUState")?;
        let mark = self.guard.begin()?;
        // SAFETY: valid instance; `state` is a live state of this instance, freed once.
        let raw = unsafe { free_state(self.instance, &mut state) };
        self.guard.finish("fmi3FreeFMUState", raw, mark)
    }

    fn serialize_state(&mut self, state: *mut c_void) -> Result<Vec<u8>> {
        let size_of = need(self.api.serialized_size, "fmi3SerializedFMUStateSize")?;
        let serialize = need(self.api.serialize, "fmi3SerializeFMUState")?;
        let mark = self.guard.begin()?;
        let mut size = 0usize;
        // SAFETY: valid instance and state; `size` is a local.
        let raw = unsafe { size_of(self.instance, state, &mut size) };
        self.guard.finish("fmi3SerializedFMUStateSize", raw, mark)?;
        let mut bytes = vec![0u8; size];
        let mark = self.guard.begin()?;
        // SAFETY: `bytes` has exactly the `size` bytes the FMU asked for.
        let raw = unsafe { serialize(self.instance, state, bytes.as_mut_ptr(), size) };
        self.guard.finish("fmi3SerializeFMUState", raw, mark)?;
        Ok(bytes)
    }

    fn deserialize_state(&mut self, bytes: &[u8]) -> Result<*mut c_void> {
        let deserialize = need(self.api.deserialize, "fmi3DeserializeFMUState")?;
        let mut state = std::ptr::null_mut();
        let mark = self.guard.begin()?;
        // SAFETY: valid instance; `bytes` is readable for its length; the FMU writes a new state.
        let raw = unsafe { deserialize(self.instance, bytes.as_ptr(), bytes.len(), &mut state) };
        self.guard.finish("fmi3DeserializeFMUState", raw, mark)?;
        Ok(state)
    }

    fn directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        sensitivity: &mut [f64],
    ) -> Result<()> {
        let derivative = need(
            self.api.directional_derivative,
            "fmi3GetDirectionalDerivative",
        )?;
        let mark = self.guard.begin()?;
        // SAFETY: valid instance; `seed` matches `knowns`, `sensitivity` matches `unknowns`.
        let raw = unsafe {
            derivative(
                self.instance,
                unknowns.as_ptr(),
                unknowns.len(),
                knowns.as_ptr(),
                knowns.len(),
                seed.as_ptr(),
                seed.len(),
                sensitivity.as_mut_ptr(),
                sensitivity.len(),
            )
        };
        self.guard.finish("fmi3GetDirectionalDerivative", raw, mark)
    }

    fn sink(&self) -> &Arc<LogSink> {
        &self.guard.sink
    }
}

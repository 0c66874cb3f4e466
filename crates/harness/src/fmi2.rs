//! FMI 2.0 co-simulation: the library's functions and one instance over them.

use std::ffi::{c_char, c_void, CStr, CString};
use std::path::Path;
use std::sync::Arc;

use fmi_sys::fmi2 as sys;
use libloading::Library;

use super::backend::{self, Backend, CallGuard, StepOutcome};
use super::error::{HarnessError, Result};
use super::library::{optional, required, FnOf};
use super::logger::{prrr_harness_fmi2_logger, Environment, LogSink};
use super::model_description::{Value, ValueType};
use super::status::Status;

extern "C" {
    fn calloc(nobj: usize, size: usize) -> *mut c_void;
    fn free(pointer: *mut c_void);
}

/// The FMI 2 functions, resolved once when the library is loaded.
pub(crate) struct Api {
    instantiate: FnOf<sys::fmi2InstantiateTYPE>,
    free_instance: FnOf<sys::fmi2FreeInstanceTYPE>,
    set_debug_logging: FnOf<sys::fmi2SetDebugLoggingTYPE>,
    setup_experiment: FnOf<sys::fmi2SetupExperimentTYPE>,
    enter_initialization_mode: FnOf<sys::fmi2EnterInitializationModeTYPE>,
    exit_initialization_mode: FnOf<sys::fmi2ExitInitializationModeTYPE>,
    terminate: FnOf<sys::fmi2TerminateTYPE>,
    reset: FnOf<sys::fmi2ResetTYPE>,
    get_real: FnOf<sys::fmi2GetRealTYPE>,
    get_integer: FnOf<sys::fmi2GetIntegerTYPE>,
    get_boolean: FnOf<sys::fmi2GetBooleanTYPE>,
    get_string: FnOf<sys::fmi2GetStringTYPE>,
    set_real: FnOf<sys::fmi2SetRealTYPE>,
    set_integer: FnOf<sys::fmi2SetIntegerTYPE>,
    set_boolean: FnOf<sys::fmi2SetBooleanTYPE>,
    set_string: FnOf<sys::fmi2SetStringTYPE>,
    do_step: FnOf<sys::fmi2DoStepTYPE>,
    get_real_status: Option<FnOf<sys::fmi2GetRealStatusTYPE>>,
    get_boolean_status: Option<FnOf<sys::fmi2GetBooleanStatusTYPE>>,
    get_fmu_state: Option<FnOf<sys::fmi2GetFMUstateTYPE>>,
    set_fmu_state: Option<FnOf<sys::fmi2SetFMUstateTYPE>>,
    free_fmu_state: Option<FnOf<sys::fmi2FreeFMUstateTYPE>>,
    serialized_size: Option<FnOf<sys::fmi2SerializedFMUstateSizeTYPE>>,
    serialize: Option<FnOf<sys::fmi2SerializeFMUstateTYPE>>,
    deserialize: Option<FnOf<sys::fmi2DeSerializeFMUstateTYPE>>,
    directional_derivative: Option<FnOf<sys::fmi2GetDirectionalDerivativeTYPE>>,
    /// Keeps every pointer above valid; dropped last.
    _library: Library,
}

impl Api {
    /// Resolves the functions of a loaded FMI 2 library. The ones co-simulation always uses are
    /// required; those of optional capabilities are looked up and checked when called.
    pub fn load(library: Library) -> Result<Self> {
        let l = &library;
        Ok(Self {
            instantiate: required::<sys::fmi2InstantiateTYPE>(l, "fmi2Instantiate\0")?,
            free_instance: required::<sys::fmi2FreeInstanceTYPE>(l, "fmi2FreeInstance\0")?,
            set_debug_logging: required::<sys::fmi2SetDebugLoggingTYPE>(
                l,
                "fmi2SetDebugLogging\0",
            )?,
            setup_experiment: required::<sys::fmi2SetupExperimentTYPE>(l, "fmi2SetupExperiment\0")?,
            enter_initialization_mode: required::<sys::fmi2EnterInitializationModeTYPE>(
                l,
                "fmi2EnterInitializationMode\0",
            )?,
            exit_initialization_mode: required::<sys::fmi2ExitInitializationModeTYPE>(
                l,
                "fmi2ExitInitializationMode\0",
            )?,
            terminate: required::<sys::fmi2TerminateTYPE>(l, "fmi2Terminate\0")?,
            reset: required::<sys::fmi2ResetTYPE>(l, "fmi2Reset\0")?,
            get_real: required::<sys::fmi2GetRealTYPE>(l, "fmi2GetReal\0")?,
            get_integer: required::<sys::fmi2GetIntegerTYPE>(l, "fmi2GetInteger\0")?,
            get_boolean: required::<sys::fmi2GetBooleanTYPE>(l, "fmi2GetBoolean\0")?,
            get_string: required::<sys::fmi2GetStringTYPE>(l, "fmi2GetString\0")?,
            set_real: required::<sys::fmi2SetRealTYPE>(l, "fmi2SetReal\0")?,
            set_integer: required::<sys::fmi2SetIntegerTYPE>(l, "fmi2SetInteger\0")?,
            set_boolean: required::<sys::fmi2SetBooleanTYPE>(l, "fmi2SetBoolean\0")?,
            set_string: required::<sys::fmi2SetStringTYPE>(l, "fmi2SetString\0")?,
            do_step: required::<sys::fmi2DoStepTYPE>(l, "fmi2DoStep\0")?,
            get_real_status: optional::<sys::fmi2GetRealStatusTYPE>(l, "fmi2GetRealStatus\0"),
            get_boolean_status: optional::<sys::fmi2GetBooleanStatusTYPE>(
                l,
                "fmi2GetBooleanStatus\0",
            ),
            get_fmu_state: optional::<sys::fmi2GetFMUstateTYPE>(l, "fmi2GetFMUstate\0"),
            set_fmu_state: optional::<sys::fmi2SetFMUstateTYPE>(l, "fmi2SetFMUstate\0"),
            free_fmu_state: optional::<sys::fmi2FreeFMUstateTYPE>(l, "fmi2FreeFMUstate\0"),
            serialized_size: optional::<sys::fmi2SerializedFMUstateSizeTYPE>(
                l,
                "fmi2SerializedFMUstateSize\0",
            ),
            serialize: optional::<sys::fmi2SerializeFMUstateTYPE>(l, "fmi2SerializeFMUstate\0"),
            deserialize: optional::<sys::fmi2DeSerializeFMUstateTYPE>(
                l,
                "fmi2DeSerializeFMUstate\0",
            ),
            directional_derivative: optional::<sys::fmi2GetDirectionalDerivativeTYPE>(
                l,
                "fmi2GetDirectionalDerivative\0",
            ),
            _library: library,
        })
    }
}

/// The `file://` URI of a directory, percent-encoded as FMI 2 requires.
pub fn file_uri(path: &Path) -> String {
    use percent_encoding::{utf8_percent_encode, AsciiSet, NON_ALPHANUMERIC};
    // RFC 3986 unreserved characters and the path separator stay as they are.
    const PATH: &AsciiSet = &NON_ALPHANUMERIC
        .remove(b'-')
        .remove(b'.')
        .remove(b'_')
        .remove(b'~')
        .remove(b'/');
    format!(
        "file://{}",
        utf8_percent_encode(&path.to_string_lossy(), PATH)
    )
}

fn c_string(text: &str, what: &str) -> Result<CString> {
    CString::new(text)
        .map_err(|_| HarnessError::InvalidArgument(format!("{what} {text:?} contains a NUL byte")))
}

/// An FMI 2 co-simulation instance. Dropping it frees the instance.
pub(crate) struct Instance {
    api: Arc<Api>,
    component: sys::fmi2Component,
    guard: CallGuard,
    /// Scratch space for `fmi2Boolean` (a C int) conversions; grows once, then is reused.
    booleans: Vec<sys::fmi2Boolean>,
    /// The callbacks and the environment they point to must outlive the component.
    _callbacks: Box<sys::fmi2CallbackFunctions>,
    _environment: Box<Environment>,
}

// SAFETY: FMI 2 lets an instance be used from any thread as long as calls on it do not overlap;
// `Instance` is not `Sync` and every call takes `&mut self`, so they cannot overlap.
unsafe impl Send for Instance {}

impl Instance {
    pub fn new(
        api: Arc<Api>,
        name: &str,
        guid: &str,
        resource_uri: &str,
        logging_on: bool,
        sink: Arc<LogSink>,
    ) -> Result<Self> {
        let c_name = c_string(name, "instance name")?;
        let c_guid = c_string(guid, "GUID")?;
        let c_uri = c_string(resource_uri, "resource location")?;
        let environment = Environment::new(sink.clone());
        let callbacks = Box::new(sys::fmi2CallbackFunctions {
            logger: Some(prrr_harness_fmi2_logger),
            allocateMemory: Some(calloc),
            freeMemory: Some(free),
            stepFinished: None,
            componentEnvironment: &*environment as *const Environment as *mut c_void,
        });
        // SAFETY: all strings are NUL-terminated and live across the call; `callbacks` and the
        // environment it points to are boxed (stable addresses) and kept until after
        // fmi2FreeInstance in `drop`.
        let component = unsafe {
            (api.instantiate)(
                c_name.as_ptr(),
                sys::fmi2Type_fmi2CoSimulation,
                c_guid.as_ptr(),
                c_uri.as_ptr(),
                &*callbacks,
                0,
                i32::from(logging_on),
            )
        };
        if component.is_null() {
            return Err(HarnessError::Instantiation {
                instance: name.to_owned(),
                log: sink.messages(),
            });
        }
        Ok(Self {
            api,
            component,
            guard: CallGuard::new(sink),
            booleans: Vec::new(),
            _callbacks: callbacks,
            _environment: environment,
        })
    }

    fn lookup_status(&mut self) -> Option<StepOutcome> {
        let (get_bool, get_real) = (self.api.get_boolean_status?, self.api.get_real_status?);
        let mut terminated: sys::fmi2Boolean = 0;
        let mut time: sys::fmi2Real = f64::NAN;
        // SAFETY: valid component; the out pointers point to locals of the right types.
        let ok = unsafe {
            get_bool(
                self.component,
                sys::fmi2StatusKind_fmi2Terminated,
                &mut terminated,
            ) == 0
                && get_real(
                    self.component,
                    sys::fmi2StatusKind_fmi2LastSuccessfulTime,
                    &mut time,
                ) == 0
        };
        (ok && terminated != 0).then_some(StepOutcome::Terminated { at: time })
    }

    fn need<T>(function: Option<T>, name: &'static str) -> Result<T> {
        function.ok_or(HarnessError::NotSupported {
            function: name,
            reason: "the library does not export it",
        })
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        // After Fatal the standard allows no further call, not even fmi2FreeInstance.
        if !self.guard.fatal {
            // SAFETY: the component came from fmi2Instantiate and is freed exactly once, here.
            unsafe { (self.api.free_instance)(self.component) };
        }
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
        // SAFETY: valid component; `pointers` holds `len` valid C strings alive during the call.
        let raw = unsafe {
            (self.api.set_debug_logging)(
                self.component,
                i32::from(on),
                pointers.len(),
                pointers.as_ptr(),
            )
        };
        self.guard.finish("fmi2SetDebugLogging", raw, mark)
    }

    fn setup_experiment(
        &mut self,
        start: f64,
        stop: Option<f64>,
        tolerance: Option<f64>,
    ) -> Result<()> {
        let mark = self.guard.begin()?;
        // SAFETY: valid component; plain values.
        let raw = unsafe {
            (self.api.setup_experiment)(
                self.component,
                i32::from(tolerance.is_some()),
                tolerance.unwrap_or(0.0),
                start,
                i32::from(stop.is_some()),
                stop.unwrap_or(0.0),
            )
        };
        self.guard.finish("fmi2SetupExperiment", raw, mark)
    }

    fn enter_initialization_mode(&mut self) -> Result<()> {
        let mark = self.guard.begin()?;
        // SAFETY: valid component.
        let raw = unsafe { (self.api.enter_initialization_mode)(self.component) };
        self.guard.finish("fmi2EnterInitializationMode", raw, mark)
    }

    fn exit_initialization_mode(&mut self) -> Result<()> {
        let mark = self.guard.begin()?;
        // SAFETY: valid component.
        let raw = unsafe { (self.api.exit_initialization_mode)(self.component) };
        self.guard.finish("fmi2ExitInitializationMode", raw, mark)
    }

    #[inline]
    fn do_step(&mut self, t: f64, h: f64) -> Result<StepOutcome> {
        let mark = self.guard.begin()?;
        // SAFETY: valid component; plain values.
        let raw = unsafe { (self.api.do_step)(self.component, t, h, 1) };
        match self.guard.status(raw) {
            status if status.is_success() => Ok(StepOutcome::Completed),
            Status::Discard => self
                .lookup_status()
                .ok_or_else(|| self.guard.error("fmi2DoStep", Status::Discard, mark)),
            status => Err(self.guard.error("fmi2DoStep", status, mark)),
        }
    }

    fn terminate(&mut self) -> Result<()> {
        let mark = self.guard.begin()?;
        // SAFETY: valid component.
        let raw = unsafe { (self.api.terminate)(self.component) };
        self.guard.finish("fmi2Terminate", raw, mark)
    }

    fn reset(&mut self) -> Result<()> {
        let mark = self.guard.begin()?;
        // SAFETY: valid component.
        let raw = unsafe { (self.api.reset)(self.component) };
        self.guard.finish("fmi2Reset", raw, mark)
    }

    #[inline]
    fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Result<()> {
        let mark = self.guard.begin()?;
        // SAFETY: valid component; `vrs` and `out` have the same length (checked by the caller).
        let raw = unsafe {
            (self.api.get_real)(self.component, vrs.as_ptr(), vrs.len(), out.as_mut_ptr())
        };
        self.guard.finish("fmi2GetReal", raw, mark)
    }

    #[inline]
    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<()> {
        let mark = self.guard.begin()?;
        // SAFETY: valid component; `vrs` and `values` have the same length.
        let raw = unsafe {
            (self.api.set_real)(self.component, vrs.as_ptr(), vrs.len(), values.as_ptr())
        };
        self.guard.finish("fmi2SetReal", raw, mark)
    }

    fn get_integer(&mut self, vrs: &[u32], out: &mut [i32]) -> Result<()> {
        let mark = self.guard.begin()?;
        // SAFETY: valid component; equal lengths; fmi2Integer is i32.
        let raw = unsafe {
            (self.api.get_integer)(self.component, vrs.as_ptr(), vrs.len(), out.as_mut_ptr())
        };
        self.guard.finish("fmi2GetInteger", raw, mark)
    }

    fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Result<()> {
        let mark = self.guard.begin()?;
        // SAFETY: valid component; equal lengths.
        let raw = unsafe {
            (self.api.set_integer)(self.component, vrs.as_ptr(), vrs.len(), values.as_ptr())
        };
        self.guard.finish("fmi2SetInteger", raw, mark)
    }

    fn get_boolean(&mut self, vrs: &[u32], out: &mut [bool]) -> Result<()> {
        self.booleans.resize(vrs.len(), 0);
        let mark = self.guard.begin()?;
        // SAFETY: valid component; `booleans` has been resized to `vrs.len()`.
        let raw = unsafe {
            (self.api.get_boolean)(
                self.component,
                vrs.as_ptr(),
                vrs.len(),
                self.booleans.as_mut_ptr(),
            )
        };
        self.guard.finish("fmi2GetBoolean", raw, mark)?;
        for (o, &b) in out.iter_mut().zip(&self.booleans) {
            *o = b != 0;
        }
        Ok(())
    }

    fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> Result<()> {
        self.booleans.clear();
        self.booleans.extend(values.iter().map(|&b| i32::from(b)));
        let mark = self.guard.begin()?;
        // SAFETY: valid component; `booleans` holds `vrs.len()` values.
        let raw = unsafe {
            (self.api.set_boolean)(
                self.component,
                vrs.as_ptr(),
                vrs.len(),
                self.booleans.as_ptr(),
            )
        };
        self.guard.finish("fmi2SetBoolean", raw, mark)
    }

    fn get_string(&mut self, vrs: &[u32]) -> Result<Vec<String>> {
        let mut pointers: Vec<sys::fmi2String> = vec![std::ptr::null(); vrs.len()];
        let mark = self.guard.begin()?;
        // SAFETY: valid component; `pointers` has `vrs.len()` slots.
        let raw = unsafe {
            (self.api.get_string)(
                self.component,
                vrs.as_ptr(),
                vrs.len(),
                pointers.as_mut_ptr(),
            )
        };
        self.guard.finish("fmi2GetString", raw, mark)?;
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
        let pointers: Vec<sys::fmi2String> = owned.iter().map(|c| c.as_ptr()).collect();
        let mark = self.guard.begin()?;
        // SAFETY: valid component; `pointers` holds `vrs.len()` strings alive during the call.
        let raw = unsafe {
            (self.api.set_string)(self.component, vrs.as_ptr(), vrs.len(), pointers.as_ptr())
        };
        self.guard.finish("fmi2SetString", raw, mark)
    }

    fn get_value(&mut self, value_type: ValueType, vr: u32) -> Result<Value> {
        Ok(match value_type {
            ValueType::Float64 => {
                let mut v = [0.0];
                self.get_real(&[vr], &mut v)?;
                Value::Real(v[0])
            }
            ValueType::Int32 | ValueType::Enumeration => {
                let mut v = [0];
                self.get_integer(&[vr], &mut v)?;
                Value::Integer(v[0].into())
            }
            ValueType::Boolean => {
                let mut v = [false];
                self.get_boolean(&[vr], &mut v)?;
                Value::Boolean(v[0])
            }
            ValueType::String => Value::String(self.get_string(&[vr])?.remove(0)),
            other => return Err(backend::unsupported_type(other)),
        })
    }

    fn set_value(&mut self, value_type: ValueType, vr: u32, value: &Value) -> Result<()> {
        match value_type {
            ValueType::Float64 => self.set_real(&[vr], &[backend::real_of(value, "Real")?]),
            ValueType::Int32 | ValueType::Enumeration => {
                self.set_integer(&[vr], &[backend::integer_of(value, "Integer")?])
            }
            ValueType::Boolean => self.set_boolean(&[vr], &[backend::boolean_of(value)?]),
            ValueType::String => self.set_string(&[vr], &[backend::string_of(value)?]),
            other => Err(backend::unsupported_type(other)),
        }
    }

    fn get_state(&mut self, mut state: *mut c_void) -> Result<*mut c_void> {
        let get = Self::need(self.api.get_fmu_state, "fmi2GetFMUstate")?;
        let mark = self.guard.begin()?;
        // SAFETY: valid component; `state` is NULL or a state of this instance.
        let raw = unsafe { get(self.component, &mut state) };
        self.guard.finish("fmi2GetFMUstate", raw, mark)?;
        Ok(state)
    }

    fn set_state(&mut self, state: *mut c_void) -> Result<()> {
        let set = Self::need(self.api.set_fmu_state, "fmi2SetFMUstate")?;
        let mark = self.guard.begin()?;
        // SAFETY: valid component; `state` is a live state of this instance.
        let raw = unsafe { set(self.component, state) };
        self.guard.finish("fmi2SetFMUstate", raw, mark)
    }

    fn free_state(&mut self, mut state: *mut c_void) -> Result<()> {
        let free_state = Self::need(self.api.free_fmu_state, "fmi2FreeFMUstate")?;
        let mark = self.guard.begin()?;
        // SAFETY: valid component; `state` is a live state of this instance, freed once.
        let raw = unsafe { free_state(self.component, &mut state) };
        self.guard.finish("fmi2FreeFMUstate", raw, mark)
    }

    fn serialize_state(&mut self, state: *mut c_void) -> Result<Vec<u8>> {
        let size_of = Self::need(self.api.serialized_size, "fmi2SerializedFMUstateSize")?;
        let serialize = Self::need(self.api.serialize, "fmi2SerializeFMUstate")?;
        let mark = self.guard.begin()?;
        let mut size = 0usize;
        // SAFETY: valid component and state; `size` is a local.
        let raw = unsafe { size_of(self.component, state, &mut size) };
        self.guard.finish("fmi2SerializedFMUstateSize", raw, mark)?;
        let mut bytes = vec![0u8; size];
        let mark = self.guard.begin()?;
        // SAFETY: `bytes` has exactly the `size` bytes the FMU asked for.
        let raw = unsafe { serialize(self.component, state, bytes.as_mut_ptr().cast(), size) };
        self.guard.finish("fmi2SerializeFMUstate", raw, mark)?;
        Ok(bytes)
    }

    fn deserialize_state(&mut self, bytes: &[u8]) -> Result<*mut c_void> {
        let deserialize = Self::need(self.api.deserialize, "fmi2DeSerializeFMUstate")?;
        let mut state = std::ptr::null_mut();
        let mark = self.guard.begin()?;
        // SAFETY: valid component; `bytes` is readable for its length; the FMU writes a new state.
        let raw = unsafe {
            deserialize(
                self.component,
                bytes.as_ptr().cast(),
                bytes.len(),
                &mut state,
            )
        };
        self.guard.finish("fmi2DeSerializeFMUstate", raw, mark)?;
        Ok(state)
    }

    fn directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        sensitivity: &mut [f64],
    ) -> Result<()> {
        let derivative = Self::need(
            self.api.directional_derivative,
            "fmi2GetDirectionalDerivative",
        )?;
        let mark = self.guard.begin()?;
        // SAFETY: valid component; `seed` matches `knowns`, `sensitivity` matches `unknowns`.
        let raw = unsafe {
            derivative(
                self.component,
                unknowns.as_ptr(),
                unknowns.len(),
                knowns.as_ptr(),
                knowns.len(),
                seed.as_ptr(),
                sensitivity.as_mut_ptr(),
            )
        };
        self.guard.finish("fmi2GetDirectionalDerivative", raw, mark)
    }

    fn sink(&self) -> &Arc<LogSink> {
        &self.guard.sink
    }
}

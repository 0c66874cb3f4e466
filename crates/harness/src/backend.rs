//! What an instance of either FMI version can do: the interface [`super::FmuInstance`] dispatches
//! to, and the status bookkeeping both versions share.

use std::ffi::c_void;
use std::sync::Arc;

use super::error::{HarnessError, Result};
use super::logger::LogSink;
use super::model_description::{Value, ValueType};
use prrr_fmi_vocabulary::{FmiVersion, Status, UnknownStatus};

/// How a `doStep` ended when it did not fail.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StepOutcome {
    /// The step reached `t + h`.
    Completed,
    /// The FMU asked to end the simulation; `at` is the last time it reached.
    Terminated { at: f64 },
}

/// What a Model Exchange event update reported (FMI 2 `fmi2EventInfo`, FMI 3 the out arguments
/// of `fmi3UpdateDiscreteStates`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EventInfo {
    /// FMI 2 `newDiscreteStatesNeeded`, FMI 3 `discreteStatesNeedUpdate`: iterate again.
    pub discrete_states_need_update: bool,
    pub terminate_simulation: bool,
    pub nominals_of_continuous_states_changed: bool,
    pub values_of_continuous_states_changed: bool,
    /// The next time event, if the FMU announced one.
    pub next_event_time: Option<f64>,
}

/// What `CompletedIntegratorStep` reported.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct IntegratorStep {
    /// A step event: the FMU asks for Event Mode now.
    pub enter_event_mode: bool,
    pub terminate_simulation: bool,
}

/// One FMI version's calls on one instance. Slice lengths are checked by the caller.
pub(crate) trait Backend: Send {
    fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Result<()>;
    /// FMI 2 calls `fmi2SetupExperiment`; FMI 3 keeps the values for `enterInitializationMode`.
    fn setup_experiment(
        &mut self,
        start: f64,
        stop: Option<f64>,
        tolerance: Option<f64>,
    ) -> Result<()>;
    fn enter_initialization_mode(&mut self) -> Result<()>;
    fn exit_initialization_mode(&mut self) -> Result<()>;
    fn do_step(&mut self, t: f64, h: f64) -> Result<StepOutcome>;
    fn terminate(&mut self) -> Result<()>;
    fn reset(&mut self) -> Result<()>;

    fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Result<()>;
    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<()>;
    fn get_integer(&mut self, vrs: &[u32], out: &mut [i32]) -> Result<()>;
    fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Result<()>;
    fn get_boolean(&mut self, vrs: &[u32], out: &mut [bool]) -> Result<()>;
    fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> Result<()>;
    fn get_string(&mut self, vrs: &[u32]) -> Result<Vec<String>>;
    fn set_string(&mut self, vrs: &[u32], values: &[&str]) -> Result<()>;
    /// Any scalar type of this version, one value (the slow, general path).
    fn get_value(&mut self, value_type: ValueType, vr: u32) -> Result<Value>;
    fn set_value(&mut self, value_type: ValueType, vr: u32, value: &Value) -> Result<()>;

    /// `state` is NULL (a new state) or one this instance made and has not freed.
    fn get_state(&mut self, state: *mut c_void) -> Result<*mut c_void>;
    fn set_state(&mut self, state: *mut c_void) -> Result<()>;
    fn free_state(&mut self, state: *mut c_void) -> Result<()>;
    fn serialize_state(&mut self, state: *mut c_void) -> Result<Vec<u8>>;
    fn deserialize_state(&mut self, bytes: &[u8]) -> Result<*mut c_void>;
    fn directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        sensitivity: &mut [f64],
    ) -> Result<()>;

    /// FMI 2 `fmi2GetRealOutputDerivatives` (slices of one length, checked by the caller).
    fn get_output_derivatives(
        &mut self,
        vrs: &[u32],
        orders: &[i32],
        out: &mut [f64],
    ) -> Result<()>;
    /// FMI 2 `fmi2SetRealInputDerivatives` (slices of one length, checked by the caller).
    fn set_input_derivatives(&mut self, vrs: &[u32], orders: &[i32], values: &[f64]) -> Result<()>;

    fn sink(&self) -> &Arc<LogSink>;

    // Model Exchange.
    fn enter_event_mode(&mut self) -> Result<()>;
    fn update_discrete_states(&mut self) -> Result<EventInfo>;
    fn enter_continuous_time_mode(&mut self) -> Result<()>;
    fn completed_integrator_step(&mut self, no_set_state_prior: bool) -> Result<IntegratorStep>;
    fn set_time(&mut self, time: f64) -> Result<()>;
    fn set_continuous_states(&mut self, x: &[f64]) -> Result<()>;
    fn get_continuous_states(&mut self, x: &mut [f64]) -> Result<()>;
    fn get_derivatives(&mut self, dx: &mut [f64]) -> Result<()>;
    fn get_event_indicators(&mut self, z: &mut [f64]) -> Result<()>;
    fn get_nominals_of_continuous_states(&mut self, nominals: &mut [f64]) -> Result<()>;
    /// The number of continuous states (`continuous`) or of event indicators; `described` is
    /// the model description's.
    fn count(&mut self, continuous: bool, described: usize) -> Result<usize>;
}

/// A raw status, read: one of the five, or a number that is none of them.
pub(crate) type Decoded = std::result::Result<Status, UnknownStatus>;

/// Turns raw statuses into `Result`s with the messages logged during the call, and remembers a
/// Fatal (or a status the standard does not define) so that no further call reaches the FMU.
#[derive(Debug)]
pub(crate) struct CallGuard {
    pub sink: Arc<LogSink>,
    version: FmiVersion,
    pub fatal: bool,
}

impl CallGuard {
    pub fn new(sink: Arc<LogSink>, version: FmiVersion) -> Self {
        Self {
            sink,
            version,
            fatal: false,
        }
    }

    /// Before a call: refuses after Fatal, else returns the log mark for [`Self::finish`].
    #[inline]
    pub fn begin(&self) -> Result<usize> {
        if self.fatal {
            Err(HarnessError::InstanceUnusable)
        } else {
            Ok(self.sink.count())
        }
    }

    /// Reads a raw status of this guard's version; remembers Fatal.
    #[inline]
    pub fn status(&mut self, raw: u32) -> Decoded {
        let status = Status::from_raw(self.version, raw);
        if status.map_or_else(UnknownStatus::is_fatal, |s| s == Status::Fatal) {
            self.fatal = true;
        }
        status
    }

    /// After a call: OK and Warning succeed, anything else is an error with the call's messages.
    #[inline]
    pub fn finish(&mut self, function: &'static str, raw: u32, mark: usize) -> Result<()> {
        match self.status(raw) {
            Ok(status) if status.is_success() => Ok(()),
            other => Err(self.error(function, other, mark)),
        }
    }

    pub fn error(&self, function: &'static str, status: Decoded, mark: usize) -> HarnessError {
        let log = self.sink.since(mark);
        match status {
            Ok(status) => HarnessError::Status {
                function,
                status,
                log,
            },
            Err(status) => HarnessError::UnknownStatus {
                function,
                status,
                log,
            },
        }
    }
}

/// Converts a value to `f64` for a float variable.
pub(crate) fn real_of(value: &Value, name: &'static str) -> Result<f64> {
    match *value {
        Value::Real(v) => Ok(v),
        Value::Integer(v) => Ok(v as f64),
        _ => Err(mismatch(value, name)),
    }
}

/// Converts a value to an integer type `T`, checking its range.
pub(crate) fn integer_of<T: TryFrom<i64>>(value: &Value, name: &'static str) -> Result<T> {
    match *value {
        Value::Integer(v) => T::try_from(v)
            .map_err(|_| HarnessError::InvalidArgument(format!("{v} is out of range for {name}"))),
        _ => Err(mismatch(value, name)),
    }
}

pub(crate) fn boolean_of(value: &Value) -> Result<bool> {
    match *value {
        Value::Boolean(v) => Ok(v),
        _ => Err(mismatch(value, "Boolean")),
    }
}

pub(crate) fn string_of(value: &Value) -> Result<&str> {
    match value {
        Value::String(v) => Ok(v),
        _ => Err(mismatch(value, "String")),
    }
}

fn mismatch(value: &Value, name: &'static str) -> HarnessError {
    HarnessError::InvalidArgument(format!("{value:?} is not a value for a {name} variable"))
}

/// The error for a value type this FMI version cannot read or write.
pub(crate) fn unsupported_type(value_type: ValueType) -> HarnessError {
    HarnessError::NotSupported {
        function: "get/set",
        reason: match value_type {
            ValueType::Binary => "Binary variables are not supported by the harness",
            ValueType::Clock => "Clock variables are not supported by the harness",
            _ => "this type does not exist in FMI 2.0",
        },
    }
}

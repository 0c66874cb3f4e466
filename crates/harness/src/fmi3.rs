//! FMI 3.0 (Co-Simulation and Model Exchange): what this version does its own way. [`Session`] makes the calls both
//! versions share.

use std::ffi::CStr;
use std::path::Path;

use fmi_sys::fmi3 as sys;
use libloading::Library;
use prrr_fmi_vocabulary::{FmiVersion, Status};

use super::backend::{self, EventInfo, StepOutcome};
use super::error::{HarnessError, Result};
use super::library::FnOf;
use super::logger::fmi3_log;
use super::model_description::{Value, ValueType};
use super::session::{
    accessors, common_functions, function, Accessors, Api, Common, Derivative3, ExperimentFn,
    Function, Get3, Handle, Instantiation, Interfaces, Session, Set3, Version,
};
use super::Interface;

/// FMI 3.0 (the [`Version`] of a [`Session`]).
pub(crate) enum Fmi3 {}

/// The getter and setter of one FMI 3 scalar type.
type Scalar<T> = Accessors<Get3<T>, Set3<T>>;

/// The functions FMI 2 lacks or shapes differently: the scalar types beyond FMI 2's four are
/// optional (checked when a variable of the type is read or written).
#[derive(Clone, Copy)]
pub(crate) struct Own {
    /// The functions of one interface are required when the FMU declares it.
    instantiate_co_simulation: Function<Option<FnOf<sys::fmi3InstantiateCoSimulationTYPE>>>,
    instantiate_model_exchange: Function<Option<FnOf<sys::fmi3InstantiateModelExchangeTYPE>>>,
    enter_initialization_mode: Function<ExperimentFn<sys::fmi3Boolean>>,
    do_step: Function<Option<FnOf<sys::fmi3DoStepTYPE>>>,
    update_discrete_states: Function<Option<FnOf<sys::fmi3UpdateDiscreteStatesTYPE>>>,
    number_of_continuous_states: Function<Option<FnOf<sys::fmi3GetNumberOfContinuousStatesTYPE>>>,
    number_of_event_indicators: Function<Option<FnOf<sys::fmi3GetNumberOfEventIndicatorsTYPE>>>,
    float32: Scalar<f32>,
    int8: Scalar<i8>,
    uint8: Scalar<u8>,
    int16: Scalar<i16>,
    uint16: Scalar<u16>,
    uint32: Scalar<u32>,
    int64: Scalar<i64>,
    uint64: Scalar<u64>,
}

impl Version for Fmi3 {
    const VERSION: FmiVersion = FmiVersion::Fmi3;
    /// FMI 3 allows `fmi3FreeInstance` in every state, even after Fatal.
    const FREE_AFTER_FATAL: bool = true;
    type Boolean = sys::fmi3Boolean;
    type Byte = sys::fmi3Byte;
    type Get<T: 'static> = Get3<T>;
    type Set<T: 'static> = Set3<T>;
    type Derivative = Derivative3;
    type Own = Own;
    type Keep = ();

    fn load(l: &Library, interfaces: Interfaces) -> Result<(Common<Self>, Own)> {
        let (cs, me) = (interfaces.co_simulation, interfaces.model_exchange);
        // Instantiation first: a library that is no FMU fails on it.
        let own = Own {
            instantiate_co_simulation: function!(if cs, l, sys, fmi3InstantiateCoSimulation),
            instantiate_model_exchange: function!(if me, l, sys, fmi3InstantiateModelExchange),
            enter_initialization_mode: function!(required, l, sys, fmi3EnterInitializationMode),
            do_step: function!(if cs, l, sys, fmi3DoStep),
            update_discrete_states: function!(if me, l, sys, fmi3UpdateDiscreteStates),
            number_of_continuous_states: function!(if me, l, sys, fmi3GetNumberOfContinuousStates),
            number_of_event_indicators: function!(if me, l, sys, fmi3GetNumberOfEventIndicators),
            float32: accessors!(optional, l, sys, fmi3 Float32),
            int8: accessors!(optional, l, sys, fmi3 Int8),
            uint8: accessors!(optional, l, sys, fmi3 UInt8),
            int16: accessors!(optional, l, sys, fmi3 Int16),
            uint16: accessors!(optional, l, sys, fmi3 UInt16),
            uint32: accessors!(optional, l, sys, fmi3 UInt32),
            int64: accessors!(optional, l, sys, fmi3 Int64),
            uint64: accessors!(optional, l, sys, fmi3 UInt64),
        };
        let common = common_functions!(
            l,
            me,
            sys,
            fmi3,
            FMUState,
            Deserialize,
            Float64,
            Int32,
            ContinuousStateDerivatives
        );
        Ok((common, own))
    }

    /// A plain path with a trailing separator, or none without a resources folder.
    fn resource_location(resources: &Path) -> Option<String> {
        resources
            .is_dir()
            .then(|| format!("{}/", resources.to_string_lossy()))
    }

    fn instantiate(api: &Api<Self>, a: Instantiation<'_>) -> Result<(Handle, ())> {
        let resources = a.resources.map_or(std::ptr::null(), CStr::as_ptr);
        let instance = match a.interface {
            Interface::CoSimulation => {
                let f = api.own.instantiate_co_simulation.need()?;
                // SAFETY: the strings are NUL-terminated (or NULL for no resources) and live
                // across the call; the environment is boxed and kept until after
                // fmi3FreeInstance.
                unsafe {
                    (f.f)(
                        a.name.as_ptr(),
                        a.token.as_ptr(),
                        resources,
                        false,
                        a.logging_on,
                        false,
                        false,
                        std::ptr::null(),
                        0,
                        a.environment,
                        Some(fmi3_log),
                        None,
                    )
                }
            }
            Interface::ModelExchange => {
                let f = api.own.instantiate_model_exchange.need()?;
                // SAFETY: as above.
                unsafe {
                    (f.f)(
                        a.name.as_ptr(),
                        a.token.as_ptr(),
                        resources,
                        false,
                        a.logging_on,
                        a.environment,
                        Some(fmi3_log),
                    )
                }
            }
        };
        Ok((instance, ()))
    }

    /// The experiment waits for `fmi3EnterInitializationMode`.
    fn setup_experiment(_: &mut Session<Self>) -> Result<()> {
        Ok(())
    }

    fn enter_initialization_mode(s: &mut Session<Self>) -> Result<()> {
        let f = s.api().own.enter_initialization_mode;
        s.pass_experiment(f)
    }

    fn do_step(s: &mut Session<Self>, t: f64, h: f64) -> Result<StepOutcome> {
        let f = s.api().own.do_step.need()?;
        let step = |instance| {
            let (mut event, mut terminate, mut early, mut last) = (false, false, false, t);
            // SAFETY: live instance of `f`'s library; the out pointers point to locals.
            let raw = unsafe {
                (f.f)(
                    instance,
                    t,
                    h,
                    true,
                    &mut event,
                    &mut terminate,
                    &mut early,
                    &mut last,
                )
            };
            (raw, (terminate, last))
        };
        s.call_with(f.name, step, |_, status, (terminate, at)| match status {
            Ok(status) if status.is_success() && terminate => Some(StepOutcome::Terminated { at }),
            Ok(status) if status.is_success() => Some(StepOutcome::Completed),
            Ok(Status::Discard) if terminate => Some(StepOutcome::Terminated { at }),
            _ => None,
        })
    }

    fn update_discrete_states(s: &mut Session<Self>) -> Result<EventInfo> {
        let f = s.api().own.update_discrete_states.need()?;
        let (mut again, mut terminate, mut nominals, mut values, mut defined) =
            (false, false, false, false, false);
        let mut next = 0.0;
        // SAFETY: live instance of `f`'s library; the out pointers point to locals.
        s.call(f.name, |i| unsafe {
            (f.f)(
                i,
                &mut again,
                &mut terminate,
                &mut nominals,
                &mut values,
                &mut defined,
                &mut next,
            )
        })?;
        Ok(EventInfo {
            discrete_states_need_update: again,
            terminate_simulation: terminate,
            nominals_of_continuous_states_changed: nominals,
            values_of_continuous_states_changed: values,
            next_event_time: defined.then_some(next),
        })
    }

    /// `fmi3GetNumberOfContinuousStates` / `fmi3GetNumberOfEventIndicators`.
    fn count(s: &mut Session<Self>, continuous: bool, _described: usize) -> Result<usize> {
        let own = s.api().own;
        let f = if continuous {
            own.number_of_continuous_states
        } else {
            own.number_of_event_indicators
        }
        .need()?;
        let mut n = 0usize;
        // SAFETY: live instance of `f`'s library; the out pointer points to a local.
        s.call(f.name, |i| unsafe { (f.f)(i, &mut n) })?;
        Ok(n)
    }

    /// The other scalar types; enumerations are read as Int64.
    fn get_other(s: &mut Session<Self>, value_type: ValueType, vr: u32) -> Result<Value> {
        let own = s.api().own;
        match value_type {
            ValueType::Float32 => Ok(Value::Real(s.get_one(own.float32.get, vr)?.into())),
            ValueType::Int8 => s.get_integer_as(own.int8, vr),
            ValueType::UInt8 => s.get_integer_as(own.uint8, vr),
            ValueType::Int16 => s.get_integer_as(own.int16, vr),
            ValueType::UInt16 => s.get_integer_as(own.uint16, vr),
            ValueType::UInt32 => s.get_integer_as(own.uint32, vr),
            ValueType::Int64 | ValueType::Enumeration => s.get_integer_as(own.int64, vr),
            ValueType::UInt64 => {
                let v = s.get_one(own.uint64.get, vr)?;
                let v = i64::try_from(v).map_err(|_| {
                    HarnessError::InvalidArgument(format!("UInt64 value {v} exceeds i64"))
                })?;
                Ok(Value::Integer(v))
            }
            other => Err(backend::unsupported_type(other)),
        }
    }

    fn set_other(
        s: &mut Session<Self>,
        value_type: ValueType,
        vr: u32,
        value: &Value,
    ) -> Result<()> {
        let own = s.api().own;
        match value_type {
            ValueType::Float32 => {
                let v = backend::real_of(value, own.float32.type_name)? as f32;
                s.set_one(own.float32.set, vr, v)
            }
            ValueType::Int8 => s.set_integer_as(own.int8, vr, value),
            ValueType::UInt8 => s.set_integer_as(own.uint8, vr, value),
            ValueType::Int16 => s.set_integer_as(own.int16, vr, value),
            ValueType::UInt16 => s.set_integer_as(own.uint16, vr, value),
            ValueType::UInt32 => s.set_integer_as(own.uint32, vr, value),
            ValueType::Int64 | ValueType::Enumeration => s.set_integer_as(own.int64, vr, value),
            ValueType::UInt64 => s.set_integer_as(own.uint64, vr, value),
            other => Err(backend::unsupported_type(other)),
        }
    }
}

//! FMI 2.0 (Co-Simulation and Model Exchange): what this version does its own way. [`Session`] makes the calls both
//! versions share.

use std::ffi::{c_void, CStr};
use std::path::Path;

use fmi_sys::fmi2 as sys;
use libloading::Library;
use prrr_fmi_vocabulary::{FmiVersion, Status};

use super::backend::{self, EventInfo, StepOutcome};
use super::error::Result;
use super::library::FnOf;
use super::logger::prrr_harness_fmi2_logger;
use super::model_description::{Value, ValueType};
use super::session::{
    common_functions, function, Api, Common, Derivative2, ExperimentFn, Function, Get2, Handle,
    Instantiation, Interfaces, PlainFn, Session, Set2, Version,
};
use super::Interface;

extern "C" {
    fn calloc(nobj: usize, size: usize) -> *mut c_void;
    fn free(pointer: *mut c_void);
}

/// FMI 2.0 (the [`Version`] of a [`Session`]).
pub(crate) enum Fmi2 {}

/// The functions FMI 3 lacks or shapes differently.
pub(crate) struct Own {
    instantiate: Function<FnOf<sys::fmi2InstantiateTYPE>>,
    setup_experiment: Function<ExperimentFn<sys::fmi2Boolean>>,
    enter_initialization_mode: Function<PlainFn>,
    /// Co-Simulation only (required when the FMU declares it).
    do_step: Function<Option<FnOf<sys::fmi2DoStepTYPE>>>,
    /// Model Exchange only (required when the FMU declares it).
    new_discrete_states: Function<Option<FnOf<sys::fmi2NewDiscreteStatesTYPE>>>,
    get_real_status: Function<Option<FnOf<sys::fmi2GetRealStatusTYPE>>>,
    get_boolean_status: Function<Option<FnOf<sys::fmi2GetBooleanStatusTYPE>>>,
    get_output_derivatives: Function<Option<FnOf<sys::fmi2GetRealOutputDerivativesTYPE>>>,
    set_input_derivatives: Function<Option<FnOf<sys::fmi2SetRealInputDerivativesTYPE>>>,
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

/// After a Discarded `fmi2DoStep`: the FMU asked to end the simulation if it reports
/// `fmi2Terminated`, at its `fmi2LastSuccessfulTime`.
fn terminated(s: &mut Session<Fmi2>) -> Option<StepOutcome> {
    let own = &s.api().own;
    let (kind, time) = (
        own.get_boolean_status.need().ok()?,
        own.get_real_status.need().ok()?,
    );
    let (mut terminated, mut at): (sys::fmi2Boolean, f64) = (0, f64::NAN);
    // SAFETY: live component of the functions' library; the out pointers point to locals.
    s.call(kind.name, |c| unsafe {
        (kind.f)(c, sys::fmi2StatusKind_fmi2Terminated, &mut terminated)
    })
    .ok()?;
    // SAFETY: as above.
    s.call(time.name, |c| unsafe {
        (time.f)(c, sys::fmi2StatusKind_fmi2LastSuccessfulTime, &mut at)
    })
    .ok()?;
    (terminated != 0).then_some(StepOutcome::Terminated { at })
}

impl Version for Fmi2 {
    const VERSION: FmiVersion = FmiVersion::Fmi2;
    /// After Fatal the standard allows no further call, not even `fmi2FreeInstance`.
    const FREE_AFTER_FATAL: bool = false;
    type Boolean = sys::fmi2Boolean;
    type Byte = sys::fmi2Byte;
    type Get<T: 'static> = Get2<T>;
    type Set<T: 'static> = Set2<T>;
    type Derivative = Derivative2;
    type Own = Own;
    type Keep = Box<sys::fmi2CallbackFunctions>;

    fn load(l: &Library, interfaces: Interfaces) -> Result<(Common<Self>, Own)> {
        let (cs, me) = (interfaces.co_simulation, interfaces.model_exchange);
        // Instantiation first: a library that is no FMU fails on it.
        let own = Own {
            instantiate: function!(required, l, sys, fmi2Instantiate),
            setup_experiment: function!(required, l, sys, fmi2SetupExperiment),
            enter_initialization_mode: function!(required, l, sys, fmi2EnterInitializationMode),
            do_step: function!(if cs, l, sys, fmi2DoStep),
            new_discrete_states: function!(if me, l, sys, fmi2NewDiscreteStates),
            get_real_status: function!(optional, l, sys, fmi2GetRealStatus),
            get_boolean_status: function!(optional, l, sys, fmi2GetBooleanStatus),
            get_output_derivatives: function!(optional, l, sys, fmi2GetRealOutputDerivatives),
            set_input_derivatives: function!(optional, l, sys, fmi2SetRealInputDerivatives),
        };
        let common = common_functions!(
            l,
            me,
            sys,
            fmi2,
            FMUstate,
            DeSerialize,
            Real,
            Integer,
            Derivatives
        );
        Ok((common, own))
    }

    fn resource_location(resources: &Path) -> Option<String> {
        Some(file_uri(resources))
    }

    fn instantiate(api: &Api<Self>, a: Instantiation<'_>) -> Result<(Handle, Self::Keep)> {
        let kind = match a.interface {
            Interface::CoSimulation => sys::fmi2Type_fmi2CoSimulation,
            Interface::ModelExchange => sys::fmi2Type_fmi2ModelExchange,
        };
        let callbacks = Box::new(sys::fmi2CallbackFunctions {
            logger: Some(prrr_harness_fmi2_logger),
            allocateMemory: Some(calloc),
            freeMemory: Some(free),
            stepFinished: None,
            componentEnvironment: a.environment,
        });
        let resources = a.resources.map_or(std::ptr::null(), CStr::as_ptr);
        // SAFETY: all strings are NUL-terminated (or NULL) and live across the call; `callbacks`
        // is boxed (a stable address) and kept, like the environment it points to, until after
        // fmi2FreeInstance.
        let component = unsafe {
            (api.own.instantiate.f)(
                a.name.as_ptr(),
                kind,
                a.token.as_ptr(),
                resources,
                &*callbacks,
                0,
                i32::from(a.logging_on),
            )
        };
        Ok((component, callbacks))
    }

    /// `fmi2SetupExperiment` is a call of its own.
    fn setup_experiment(s: &mut Session<Self>) -> Result<()> {
        let f = s.api().own.setup_experiment;
        s.pass_experiment(f)
    }

    fn enter_initialization_mode(s: &mut Session<Self>) -> Result<()> {
        let f = s.api().own.enter_initialization_mode;
        s.plain(f)
    }

    fn do_step(s: &mut Session<Self>, t: f64, h: f64) -> Result<StepOutcome> {
        let f = s.api().own.do_step.need()?;
        // SAFETY: live component of `f`'s library; plain values.
        let step = |c| (unsafe { (f.f)(c, t, h, 1) }, ());
        s.call_with(f.name, step, |s, status, ()| match status {
            Ok(status) if status.is_success() => Some(StepOutcome::Completed),
            Ok(Status::Discard) => terminated(s),
            _ => None,
        })
    }

    fn update_discrete_states(s: &mut Session<Self>) -> Result<EventInfo> {
        let f = s.api().own.new_discrete_states.need()?;
        let mut info = sys::fmi2EventInfo {
            newDiscreteStatesNeeded: 0,
            terminateSimulation: 0,
            nominalsOfContinuousStatesChanged: 0,
            valuesOfContinuousStatesChanged: 0,
            nextEventTimeDefined: 0,
            nextEventTime: 0.0,
        };
        // SAFETY: live component of `f`'s library; `info` is a local the FMU fills.
        s.call(f.name, |c| unsafe { (f.f)(c, &mut info) })?;
        Ok(EventInfo {
            discrete_states_need_update: info.newDiscreteStatesNeeded != 0,
            terminate_simulation: info.terminateSimulation != 0,
            nominals_of_continuous_states_changed: info.nominalsOfContinuousStatesChanged != 0,
            values_of_continuous_states_changed: info.valuesOfContinuousStatesChanged != 0,
            next_event_time: (info.nextEventTimeDefined != 0).then_some(info.nextEventTime),
        })
    }

    /// FMI 2 has no function for the counts: the model description's.
    fn count(s: &mut Session<Self>, _continuous: bool, described: usize) -> Result<usize> {
        s.check_usable()?;
        Ok(described)
    }

    fn get_output_derivatives(
        s: &mut Session<Self>,
        vrs: &[u32],
        orders: &[i32],
        out: &mut [f64],
    ) -> Result<()> {
        let f = s.api().own.get_output_derivatives.need()?;
        // SAFETY: live component of `f`'s library; the three slices have one length (checked
        // by `FmuInstance`), which is passed as nvr.
        s.call(f.name, |c| unsafe {
            (f.f)(
                c,
                vrs.as_ptr(),
                vrs.len(),
                orders.as_ptr(),
                out.as_mut_ptr(),
            )
        })
    }

    fn set_input_derivatives(
        s: &mut Session<Self>,
        vrs: &[u32],
        orders: &[i32],
        values: &[f64],
    ) -> Result<()> {
        let f = s.api().own.set_input_derivatives.need()?;
        // SAFETY: as above.
        s.call(f.name, |c| unsafe {
            (f.f)(c, vrs.as_ptr(), vrs.len(), orders.as_ptr(), values.as_ptr())
        })
    }

    /// Enumerations are read as Integer.
    fn get_other(s: &mut Session<Self>, value_type: ValueType, vr: u32) -> Result<Value> {
        match value_type {
            ValueType::Enumeration => s.get_integer_as(s.api().common.int32, vr),
            other => Err(backend::unsupported_type(other)),
        }
    }

    fn set_other(
        s: &mut Session<Self>,
        value_type: ValueType,
        vr: u32,
        value: &Value,
    ) -> Result<()> {
        match value_type {
            ValueType::Enumeration => s.set_integer_as(s.api().common.int32, vr, value),
            other => Err(backend::unsupported_type(other)),
        }
    }
}

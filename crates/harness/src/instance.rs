//! The safe, version-neutral instance API.

use std::ffi::c_void;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;

use super::backend::{Backend, EventInfo, IntegratorStep, StepOutcome};
use super::error::{HarnessError, Result};
use super::fmu::Shared;
use super::logger::{LogMessage, LogSink};
use super::model_description::{
    CoSimulation, ModelDescription, ModelExchange, ScalarVariable, Value, ValueType,
};

/// Which of the FMI interfaces an instance was instantiated for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Interface {
    /// The FMU integrates itself (`doStep`).
    #[default]
    CoSimulation,
    /// The importer integrates the continuous states and handles the events.
    ModelExchange,
}

impl Interface {
    pub fn name(self) -> &'static str {
        match self {
            Interface::CoSimulation => "Co-Simulation",
            Interface::ModelExchange => "Model Exchange",
        }
    }
}

/// The capability flags of the instance's interface that [`FmuInstance`] checks before a call.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub(crate) struct Capabilities {
    can_get_and_set_fmu_state: bool,
    can_serialize_fmu_state: bool,
    provides_directional_derivatives: bool,
    /// Co-Simulation only.
    can_interpolate_inputs: bool,
    /// Co-Simulation only.
    max_output_derivative_order: u32,
}

impl From<&CoSimulation> for Capabilities {
    fn from(cs: &CoSimulation) -> Self {
        Self {
            can_get_and_set_fmu_state: cs.can_get_and_set_fmu_state,
            can_serialize_fmu_state: cs.can_serialize_fmu_state,
            provides_directional_derivatives: cs.provides_directional_derivatives,
            can_interpolate_inputs: cs.can_interpolate_inputs,
            max_output_derivative_order: cs.max_output_derivative_order,
        }
    }
}

impl From<&ModelExchange> for Capabilities {
    fn from(me: &ModelExchange) -> Self {
        Self {
            can_get_and_set_fmu_state: me.can_get_and_set_fmu_state,
            can_serialize_fmu_state: me.can_serialize_fmu_state,
            provides_directional_derivatives: me.provides_directional_derivatives,
            can_interpolate_inputs: false,
            max_output_derivative_order: 0,
        }
    }
}

/// A saved FMU state, usable only with the instance that made it. Freed by
/// [`FmuInstance::free_state`] or, at the latest, when the instance drops.
#[derive(Debug)]
pub struct FmuState {
    owner: u64,
    pointer: *mut c_void,
}

/// One instance of an imported FMU (FMI 2 or 3, Co-Simulation or Model Exchange), as the
/// importer uses it; the functions of the other interface are refused. Every FMU status other than OK/Warning
/// becomes an error carrying the messages logged during the call; after a Fatal no further call
/// reaches the FMU. Dropping it frees the FMU states it made and the instance.
pub struct FmuInstance {
    // Field order matters: the backend (the FMU instance) drops before the shared files.
    backend: Box<dyn Backend>,
    id: u64,
    name: String,
    states: Vec<*mut c_void>,
    capabilities: Capabilities,
    interface: Interface,
    shared: Arc<Shared>,
}

// SAFETY: the backend is `Send` (FMI allows moving an instance between threads); the state
// pointers are only handed back to that same instance.
unsafe impl Send for FmuInstance {}

static NEXT_ID: AtomicU64 = AtomicU64::new(1);

fn check_lengths(what: &str, references: usize, values: usize) -> Result<()> {
    if references == values {
        Ok(())
    } else {
        Err(HarnessError::InvalidArgument(format!(
            "{what}: {references} value references but {values} values"
        )))
    }
}

impl FmuInstance {
    pub(crate) fn new(
        name: &str,
        backend: Box<dyn Backend>,
        interface: Interface,
        capabilities: Capabilities,
        shared: Arc<Shared>,
    ) -> Self {
        Self {
            capabilities,
            interface,
            backend,
            id: NEXT_ID.fetch_add(1, Ordering::Relaxed),
            name: name.to_owned(),
            states: Vec::new(),
            shared,
        }
    }

    pub fn name(&self) -> &str {
        &self.name
    }

    /// The interface this instance was instantiated for.
    pub fn interface(&self) -> Interface {
        self.interface
    }

    /// Refuses `function` unless the instance is of `interface`.
    #[inline]
    fn require_interface(&self, interface: Interface, function: &'static str) -> Result<()> {
        if self.interface == interface {
            Ok(())
        } else {
            Err(HarnessError::NotSupported {
                function,
                reason: match interface {
                    Interface::CoSimulation => "the instance is a Model Exchange one",
                    Interface::ModelExchange => "the instance is a Co-Simulation one",
                },
            })
        }
    }

    pub fn model_description(&self) -> &ModelDescription {
        &self.shared.description
    }

    /// The variable with this name.
    pub fn variable(&self, name: &str) -> Result<&ScalarVariable> {
        self.shared.variable(name)
    }

    /// Every message the FMU logged so far (the latest [`super::RETAINED_MESSAGES`]).
    pub fn log(&self) -> Vec<LogMessage> {
        self.backend.sink().messages()
    }

    /// The live message collector, e.g. to read it from another thread.
    pub fn log_sink(&self) -> Arc<LogSink> {
        self.backend.sink().clone()
    }

    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Result<()> {
        self.backend.set_debug_logging(on, categories)
    }

    /// FMI 2: `fmi2SetupExperiment`. FMI 3: the values go to `enterInitializationMode`.
    pub fn setup_experiment(
        &mut self,
        start: f64,
        stop: Option<f64>,
        tolerance: Option<f64>,
    ) -> Result<()> {
        self.backend.setup_experiment(start, stop, tolerance)
    }

    pub fn enter_initialization_mode(&mut self) -> Result<()> {
        self.backend.enter_initialization_mode()
    }

    pub fn exit_initialization_mode(&mut self) -> Result<()> {
        self.backend.exit_initialization_mode()
    }

    /// One communication step from `t` to `t + h` (Co-Simulation).
    #[inline]
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<StepOutcome> {
        self.require_interface(Interface::CoSimulation, "do_step")?;
        self.backend.do_step(t, h)
    }

    /// Model Exchange: Continuous-Time Mode → Event Mode (`EnterEventMode`).
    pub fn enter_event_mode(&mut self) -> Result<()> {
        self.require_interface(Interface::ModelExchange, "enter_event_mode")?;
        self.backend.enter_event_mode()
    }

    /// Model Exchange, in Event Mode: one event iteration (FMI 2 `fmi2NewDiscreteStates`, FMI 3
    /// `fmi3UpdateDiscreteStates`).
    pub fn update_discrete_states(&mut self) -> Result<EventInfo> {
        self.require_interface(Interface::ModelExchange, "update_discrete_states")?;
        self.backend.update_discrete_states()
    }

    /// Model Exchange: Event Mode → Continuous-Time Mode.
    pub fn enter_continuous_time_mode(&mut self) -> Result<()> {
        self.require_interface(Interface::ModelExchange, "enter_continuous_time_mode")?;
        self.backend.enter_continuous_time_mode()
    }

    /// Model Exchange: the integrator accepted a step (`CompletedIntegratorStep`); says whether
    /// the FMU wants Event Mode now (a step event) or the simulation to end.
    #[inline]
    pub fn completed_integrator_step(
        &mut self,
        no_set_state_prior: bool,
    ) -> Result<IntegratorStep> {
        self.require_interface(Interface::ModelExchange, "completed_integrator_step")?;
        self.backend.completed_integrator_step(no_set_state_prior)
    }

    #[inline]
    pub fn set_time(&mut self, time: f64) -> Result<()> {
        self.require_interface(Interface::ModelExchange, "set_time")?;
        self.backend.set_time(time)
    }

    /// The continuous states, in the order of the model description's derivatives.
    #[inline]
    pub fn set_continuous_states(&mut self, x: &[f64]) -> Result<()> {
        self.require_interface(Interface::ModelExchange, "set_continuous_states")?;
        self.backend.set_continuous_states(x)
    }

    #[inline]
    pub fn get_continuous_states(&mut self, x: &mut [f64]) -> Result<()> {
        self.require_interface(Interface::ModelExchange, "get_continuous_states")?;
        self.backend.get_continuous_states(x)
    }

    /// The state derivatives (FMI 2 `fmi2GetDerivatives`, FMI 3
    /// `fmi3GetContinuousStateDerivatives`).
    #[inline]
    pub fn get_derivatives(&mut self, dx: &mut [f64]) -> Result<()> {
        self.require_interface(Interface::ModelExchange, "get_derivatives")?;
        self.backend.get_derivatives(dx)
    }

    #[inline]
    pub fn get_event_indicators(&mut self, z: &mut [f64]) -> Result<()> {
        self.require_interface(Interface::ModelExchange, "get_event_indicators")?;
        self.backend.get_event_indicators(z)
    }

    pub fn get_nominals_of_continuous_states(&mut self, nominals: &mut [f64]) -> Result<()> {
        self.require_interface(
            Interface::ModelExchange,
            "get_nominals_of_continuous_states",
        )?;
        self.backend.get_nominals_of_continuous_states(nominals)
    }

    /// Model Exchange: how many continuous states (FMI 2: the model description's, FMI 3:
    /// `fmi3GetNumberOfContinuousStates`).
    pub fn number_of_continuous_states(&mut self) -> Result<usize> {
        self.require_interface(Interface::ModelExchange, "number_of_continuous_states")?;
        let described = self.shared.description.continuous_states.len();
        self.backend.count(true, described)
    }

    /// Model Exchange: how many event indicators (FMI 2: `numberOfEventIndicators`, FMI 3:
    /// `fmi3GetNumberOfEventIndicators`).
    pub fn number_of_event_indicators(&mut self) -> Result<usize> {
        self.require_interface(Interface::ModelExchange, "number_of_event_indicators")?;
        let described = self.shared.description.number_of_event_indicators;
        self.backend.count(false, described)
    }

    pub fn terminate(&mut self) -> Result<()> {
        self.backend.terminate()
    }

    pub fn reset(&mut self) -> Result<()> {
        self.backend.reset()
    }

    /// FMI 2 `Real` / FMI 3 `Float64` values.
    #[inline]
    pub fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Result<()> {
        check_lengths("get_real", vrs.len(), out.len())?;
        self.backend.get_real(vrs, out)
    }

    #[inline]
    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<()> {
        check_lengths("set_real", vrs.len(), values.len())?;
        self.backend.set_real(vrs, values)
    }

    /// FMI 2 `Integer` / FMI 3 `Int32` values.
    pub fn get_integer(&mut self, vrs: &[u32], out: &mut [i32]) -> Result<()> {
        check_lengths("get_integer", vrs.len(), out.len())?;
        self.backend.get_integer(vrs, out)
    }

    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Result<()> {
        check_lengths("set_integer", vrs.len(), values.len())?;
        self.backend.set_integer(vrs, values)
    }

    pub fn get_boolean(&mut self, vrs: &[u32], out: &mut [bool]) -> Result<()> {
        check_lengths("get_boolean", vrs.len(), out.len())?;
        self.backend.get_boolean(vrs, out)
    }

    pub fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> Result<()> {
        check_lengths("set_boolean", vrs.len(), values.len())?;
        self.backend.set_boolean(vrs, values)
    }

    pub fn get_string(&mut self, vrs: &[u32]) -> Result<Vec<String>> {
        self.backend.get_string(vrs)
    }

    pub fn set_string(&mut self, vrs: &[u32], values: &[&str]) -> Result<()> {
        check_lengths("set_string", vrs.len(), values.len())?;
        self.backend.set_string(vrs, values)
    }

    /// The real (FMI 2 `Real`, FMI 3 `Float64`) variable `name`.
    pub fn get_real_by_name(&mut self, name: &str) -> Result<f64> {
        let vr = self.reference(name, ValueType::Float64)?;
        let mut value = [0.0];
        self.backend.get_real(&[vr], &mut value)?;
        Ok(value[0])
    }

    pub fn set_real_by_name(&mut self, name: &str, value: f64) -> Result<()> {
        let vr = self.reference(name, ValueType::Float64)?;
        self.backend.set_real(&[vr], &[value])
    }

    /// Any scalar variable by name, as a [`Value`].
    pub fn get(&mut self, name: &str) -> Result<Value> {
        let (value_type, vr) = self.typed_reference(name)?;
        self.backend.get_value(value_type, vr)
    }

    /// Sets any scalar variable by name; the value must fit the variable's type.
    pub fn set(&mut self, name: &str, value: &Value) -> Result<()> {
        let (value_type, vr) = self.typed_reference(name)?;
        self.backend.set_value(value_type, vr, value)
    }

    fn typed_reference(&self, name: &str) -> Result<(ValueType, u32)> {
        let v = self.shared.variable(name)?;
        if v.is_array {
            return Err(HarnessError::NotSupported {
                function: "get/set",
                reason: "array variables are not supported by the harness",
            });
        }
        Ok((v.value_type, v.value_reference))
    }

    fn reference(&self, name: &str, expected: ValueType) -> Result<u32> {
        let (actual, vr) = self.typed_reference(name)?;
        if actual == expected {
            Ok(vr)
        } else {
            Err(HarnessError::TypeMismatch {
                name: name.to_owned(),
                expected: expected.name(),
                actual: actual.name(),
            })
        }
    }

    fn require(
        &self,
        declared: bool,
        function: &'static str,
        capability: &'static str,
    ) -> Result<()> {
        if declared {
            Ok(())
        } else {
            Err(HarnessError::NotSupported {
                function,
                reason: capability,
            })
        }
    }

    fn capabilities(&self) -> &Capabilities {
        &self.capabilities
    }

    fn own_state(&self, state: &FmuState) -> Result<()> {
        if state.owner == self.id && self.states.contains(&state.pointer) {
            Ok(())
        } else {
            Err(HarnessError::InvalidArgument(
                "the FMU state belongs to another instance or was freed".into(),
            ))
        }
    }

    /// Saves the current state (needs `canGetAndSetFMUstate`).
    pub fn get_state(&mut self) -> Result<FmuState> {
        let declared = self.capabilities().can_get_and_set_fmu_state;
        self.require(
            declared,
            "get_state",
            "canGetAndSetFMUstate is not declared",
        )?;
        let pointer = self.backend.get_state(std::ptr::null_mut())?;
        self.states.push(pointer);
        Ok(FmuState {
            owner: self.id,
            pointer,
        })
    }

    /// Overwrites a saved state with the current one.
    pub fn update_state(&mut self, state: &mut FmuState) -> Result<()> {
        self.own_state(state)?;
        let pointer = self.backend.get_state(state.pointer)?;
        if pointer != state.pointer {
            // The FMU may move the state; track the new address.
            self.states.retain(|&p| p != state.pointer);
            self.states.push(pointer);
            state.pointer = pointer;
        }
        Ok(())
    }

    /// Restores a saved state.
    pub fn set_state(&mut self, state: &FmuState) -> Result<()> {
        self.own_state(state)?;
        self.backend.set_state(state.pointer)
    }

    pub fn free_state(&mut self, state: FmuState) -> Result<()> {
        self.own_state(&state)?;
        self.states.retain(|&p| p != state.pointer);
        self.backend.free_state(state.pointer)
    }

    /// The state's bytes (needs `canSerializeFMUstate`).
    pub fn serialize_state(&mut self, state: &FmuState) -> Result<Vec<u8>> {
        let declared = self.capabilities().can_serialize_fmu_state;
        self.require(
            declared,
            "serialize_state",
            "canSerializeFMUstate is not declared",
        )?;
        self.own_state(state)?;
        self.backend.serialize_state(state.pointer)
    }

    /// A state from bytes made by [`Self::serialize_state`] (of any instance of this FMU).
    pub fn deserialize_state(&mut self, bytes: &[u8]) -> Result<FmuState> {
        let declared = self.capabilities().can_serialize_fmu_state;
        self.require(
            declared,
            "deserialize_state",
            "canSerializeFMUstate is not declared",
        )?;
        let pointer = self.backend.deserialize_state(bytes)?;
        self.states.push(pointer);
        Ok(FmuState {
            owner: self.id,
            pointer,
        })
    }

    /// `sensitivity = (∂ unknowns / ∂ knowns) · seed` (needs the directional-derivative capability).
    pub fn directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        sensitivity: &mut [f64],
    ) -> Result<()> {
        let declared = self.capabilities().provides_directional_derivatives;
        self.require(
            declared,
            "directional_derivative",
            "providesDirectionalDerivative(s) is not declared",
        )?;
        check_lengths("directional_derivative knowns", knowns.len(), seed.len())?;
        check_lengths(
            "directional_derivative unknowns",
            unknowns.len(),
            sensitivity.len(),
        )?;
        self.backend
            .directional_derivative(unknowns, knowns, seed, sensitivity)
    }

    /// FMI 2 `fmi2GetRealOutputDerivatives`: the `orders[k]`-th time derivative of the output
    /// `vrs[k]` at the current communication point (needs `maxOutputDerivativeOrder` ≥ every
    /// order).
    pub fn get_output_derivatives(
        &mut self,
        vrs: &[u32],
        orders: &[i32],
        out: &mut [f64],
    ) -> Result<()> {
        check_lengths("get_output_derivatives orders", vrs.len(), orders.len())?;
        check_lengths("get_output_derivatives", vrs.len(), out.len())?;
        let max = self.capabilities().max_output_derivative_order;
        self.require(
            orders.iter().all(|&k| k >= 1 && k as u32 <= max),
            "get_output_derivatives",
            "an order is beyond maxOutputDerivativeOrder",
        )?;
        self.backend.get_output_derivatives(vrs, orders, out)
    }

    /// FMI 2 `fmi2SetRealInputDerivatives`: the `orders[k]`-th time derivative of the input
    /// `vrs[k]` for the next `doStep` (needs `canInterpolateInputs`).
    pub fn set_input_derivatives(
        &mut self,
        vrs: &[u32],
        orders: &[i32],
        values: &[f64],
    ) -> Result<()> {
        check_lengths("set_input_derivatives orders", vrs.len(), orders.len())?;
        check_lengths("set_input_derivatives", vrs.len(), values.len())?;
        let declared = self.capabilities().can_interpolate_inputs;
        self.require(
            declared,
            "set_input_derivatives",
            "canInterpolateInputs is not declared",
        )?;
        self.backend.set_input_derivatives(vrs, orders, values)
    }
}

impl Drop for FmuInstance {
    fn drop(&mut self) {
        for pointer in std::mem::take(&mut self.states) {
            // Errors cannot be reported from drop; the FMU has logged them.
            let _ = self.backend.free_state(pointer);
        }
    }
}

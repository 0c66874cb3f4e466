//! What a model provides to the export layer: a static description ([`ModelInfo`]) and an
//! implementation of [`Model`], bundled as a [`ModelEntry`] that the model's FMU library passes to [`crate::export_fmu!`].
//!
//! The layer does everything version-specific: state machine, argument and value checks, logging,
//! time keeping, FMU-state framing. A model only sees checked values in a [`Values`] store.

use std::path::{Path, PathBuf};

use super::logger::Logger;
use super::state::{Reader, StateError, Writer};
use super::values::Values;
use super::variables::{Causality, ValueRef, Variable};

/// A model's behaviour. Implementations must not allocate in `step`/`evaluate` where avoidable:
/// they run in the importer's hot loop.
pub trait Model: Send {
    /// Derives the initial state from parameters and start values and computes calculated
    /// parameters and outputs. The layer calls it whenever a value is read during initialization
    /// mode after a set, and a last time in exit-initialization: it must depend only on `values`.
    /// `values.time()` is the start time.
    fn initialize(&mut self, values: &mut Values, log: &Logger) -> Result<(), ModelError>;

    /// Recomputes outputs and calculated parameters from the current state and the current inputs
    /// and tunable parameters, without advancing time (called lazily before a read after a set).
    fn evaluate(&mut self, values: &mut Values);

    /// Completes outputs the model computes only on demand (costly ones an importer may never
    /// read): the layer calls it before it reads `requested` (or uses them for derivatives)
    /// and, with `None` (all of them), before it saves the state. Models whose outputs are
    /// always complete keep the default.
    fn complete_outputs(
        &mut self,
        _values: &mut Values,
        _requested: Option<&[ValueRef]>,
        _log: &Logger,
    ) {
    }

    /// Advances the state from `t` to `t + h` and writes the outputs at `t + h`. The layer has
    /// checked `h > 0` and the communication point; it sets `values.time()` after success.
    fn step(&mut self, values: &mut Values, t: f64, h: f64, log: &Logger)
        -> Result<(), ModelError>;

    /// The analytic partial derivative ∂`unknown`/∂`known` at the current point, for directional
    /// derivatives; `None` when the model cannot provide it (the call then fails with Error).
    /// The layer only asks for outputs, calculated parameters and (Model Exchange) state
    /// derivatives w.r.t. inputs, parameters and (Model Exchange) continuous states; in Model
    /// Exchange `values` holds the states the importer set.
    fn partial_derivative(
        &self,
        values: &Values,
        unknown: ValueRef,
        known: ValueRef,
    ) -> Option<f64>;

    /// Appends the model's internal state (everything not in `values`) to `w`: a version byte of
    /// the model's own and the fields its [`persistent!`](crate::persistent!) declaration lists
    /// ([`crate::state::save_versioned`]). The layer calls [`Model::complete_outputs`] with
    /// `None` first, so nothing is pending.
    fn save_state(&self, w: &mut Writer);

    /// Restores what `save_state` wrote ([`crate::state::load_versioned`]) into an instance
    /// freshly made by the model's `create`.
    fn load_state(&mut self, r: &mut Reader<'_>) -> Result<(), StateError>;

    /// Takes the `order`-th time derivative `value` of the Float64 input `input` for the next
    /// `step` (FMI 2 `fmi2SetRealInputDerivatives`). The layer has checked that the input
    /// declares that order ([`Variable::input_derivative_order`]) and that `value` is finite.
    /// Models without interpolated inputs keep the default refusal.
    fn set_input_derivative(
        &mut self,
        _values: &Values,
        input: ValueRef,
        order: i32,
        _value: f64,
    ) -> Result<(), ModelError> {
        Err(ModelError::error(format!(
            "the model takes no derivative of order {order} of value reference {input}"
        )))
    }

    /// The `order`-th time derivative of the Float64 output `output` at the current
    /// communication point (FMI 2 `fmi2GetRealOutputDerivatives`, FMI 3
    /// `fmi3GetOutputDerivatives`). The layer has checked that the output declares that order
    /// ([`Variable::output_derivative_order`]) and brought the outputs up to date; `None` (the
    /// default) fails the call with Error naming the function and the variable.
    fn output_derivative(&self, _values: &Values, _output: ValueRef, _order: i32) -> Option<f64> {
        None
    }

    // ---- Model Exchange (only called on instances of models that declare
    // [`ModelInfo::model_exchange`]). The continuous states, their derivatives and the event
    // indicators are variables of the table ([`ModelExchange`]): the layer gets and sets them
    // in `values` (`setContinuousStates` writes the state variables and marks the outputs
    // stale, so the next read calls [`Model::evaluate`], which must then compute the
    // derivative and indicator variables from `values.time()`, the states and the inputs).
    // The defaults fit a model without discrete behaviour.

    /// An event iteration at `values.time()` (`fmi2NewDiscreteStates` /
    /// `fmi3UpdateDiscreteStates`, Event Mode): updates the discrete states (the values of
    /// discrete outputs may change only here), recomputes every output and says when the next
    /// time event is. Called repeatedly until it returns `discrete_states_need_update = false`.
    /// The default only evaluates.
    fn update_discrete_states(
        &mut self,
        values: &mut Values,
        _log: &Logger,
    ) -> Result<EventUpdate, ModelError> {
        self.evaluate(values);
        Ok(EventUpdate::default())
    }

    /// The importer accepted the integrator step ending at `values.time()` (Continuous-Time
    /// Mode; outputs are up to date). Returns whether the model wants Event Mode now (a step
    /// event). The default wants none.
    fn completed_integrator_step(
        &mut self,
        _values: &mut Values,
        _log: &Logger,
    ) -> Result<bool, ModelError> {
        Ok(false)
    }
}

/// What an event iteration ([`Model::update_discrete_states`]) reports, as
/// `fmi2EventInfo` / the out-arguments of `fmi3UpdateDiscreteStates`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct EventUpdate {
    /// Another iteration is needed at the same time (a discrete state changed others).
    pub discrete_states_need_update: bool,
    pub terminate_simulation: bool,
    /// The continuous states were changed by the event (re-initialised).
    pub values_of_continuous_states_changed: bool,
    /// The next time event (strictly after the current time), if any; re-announced at every
    /// iteration.
    pub next_event_time: Option<f64>,
}

/// One continuous state of a Model Exchange model: two Float64 variables of the table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContinuousState {
    /// The state variable (a local or output, variability continuous).
    pub state: ValueRef,
    /// Its time derivative (a local, variability continuous), computed by [`Model::evaluate`].
    pub derivative: ValueRef,
    /// Nominal magnitude of the state (for the integrator's error control; written as the
    /// state variable's `nominal`).
    pub nominal: f64,
    /// What the derivative depends on directly (states and inputs); `None`: on everything.
    pub depends_on: Option<&'static [ValueRef]>,
}

/// What variable `v` depends on directly, in ascending value references: for an output, the
/// inputs its declaration names and, with Model Exchange, the continuous states the interface
/// names for it; nothing for the others. The model description's `dependencies` and
/// `fmi3GetVariableDependencies` both report this.
pub fn direct_dependencies(v: &Variable, me: Option<&ModelExchange>) -> Vec<ValueRef> {
    if v.causality != Causality::Output {
        return Vec::new();
    }
    let states = me.into_iter().flat_map(|me| me.states_of_output(v.vr));
    let mut deps: Vec<ValueRef> = v.depends_on.iter().copied().chain(states).collect();
    deps.sort_unstable();
    deps.dedup();
    deps
}

/// An output that, in Model Exchange, depends directly on continuous states (beside the inputs its
/// variable declares): the importer sets those states before it reads the output.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StateDependency {
    pub output: ValueRef,
    pub states: &'static [ValueRef],
}

/// A model's Model Exchange interface ([`ModelInfo::model_exchange`]): its continuous states in
/// the order of the state vector, and its event indicators (Float64 locals) in the order of the
/// indicator vector. A model without either still has a Model Exchange interface: every
/// output is then a function of time, inputs and parameters, discrete ones changing at time
/// events.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModelExchange {
    pub continuous_states: &'static [ContinuousState],
    pub event_indicators: &'static [ValueRef],
    /// The outputs that depend on continuous states, and on which (written into the outputs'
    /// `dependencies` with their inputs); an output not listed depends on no state.
    pub output_dependencies: &'static [StateDependency],
    /// The model uses [`Model::completed_integrator_step`] (FMI 3
    /// `needsCompletedIntegratorStep`, FMI 2 `completedIntegratorStepNotNeeded` negated).
    pub needs_completed_integrator_step: bool,
}

impl ModelExchange {
    /// The continuous states output `output` depends on directly.
    pub fn states_of_output(&self, output: ValueRef) -> impl Iterator<Item = ValueRef> + '_ {
        self.output_dependencies
            .iter()
            .filter(move |d| d.output == output)
            .flat_map(|d| d.states.iter().copied())
    }
    /// No states, no indicators: outputs are functions of time, inputs and parameters.
    pub const STATELESS: ModelExchange = ModelExchange {
        continuous_states: &[],
        event_indicators: &[],
        output_dependencies: &[],
        needs_completed_integrator_step: false,
    };
}

/// A model failure reported by `create`, `initialize` or `step`.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{message}")]
pub struct ModelError {
    /// Fatal errors make the instance unusable; others terminate it (it can still be reset).
    pub fatal: bool,
    /// The model refused the call before changing anything, and the same call with other
    /// arguments (a smaller communication step) may succeed: the layer returns Discard and the
    /// instance stays in its mode.
    pub retry: bool,
    pub message: String,
}

impl ModelError {
    pub fn error(message: impl Into<String>) -> Self {
        ModelError {
            fatal: false,
            retry: false,
            message: message.into(),
        }
    }

    /// A refusal that left the state unchanged and may be retried (Discard, see the `retry` field).
    pub fn retry(message: impl Into<String>) -> Self {
        ModelError {
            retry: true,
            ..ModelError::error(message)
        }
    }
}

/// What a model learns at instantiation.
#[derive(Debug, Clone)]
pub struct ModelContext {
    pub instance_name: String,
    /// The unpacked FMU's `resources/` folder, if the importer gave a usable location.
    pub resource_dir: Option<PathBuf>,
}

impl ModelContext {
    /// Reads a file from the FMU's `resources/` folder.
    pub fn read_resource(&self, file: &str) -> std::io::Result<String> {
        let dir = self.resource_dir.as_deref().ok_or_else(|| {
            std::io::Error::new(
                std::io::ErrorKind::NotFound,
                "the importer gave no resource location",
            )
        })?;
        std::fs::read_to_string(dir.join(file))
    }

    /// The resource folder, if any.
    pub fn resource_dir(&self) -> Option<&Path> {
        self.resource_dir.as_deref()
    }
}

/// `<DefaultExperiment>` of the model descriptions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DefaultExperiment {
    pub start_time: f64,
    pub stop_time: f64,
    pub step_size: f64,
}

/// A file shipped in the FMU's `resources/` folder.
#[derive(Debug, Clone, Copy)]
pub struct Resource {
    pub file: &'static str,
    pub contents: &'static str,
}

/// The static description of a model.
#[derive(Debug, Clone, Copy)]
pub struct ModelInfo {
    /// Short name used for file names: `fmus/<name>-fmi2.fmu`, `modelDescription/<name>-fmi3.xml`.
    pub name: &'static str,
    /// FMI `modelIdentifier`: the name of the shared library inside the FMU.
    pub model_identifier: &'static str,
    /// FMI `modelName`.
    pub model_name: &'static str,
    pub description: &'static str,
    /// The variables (value reference 0 is reserved for `time`, which the layer adds).
    pub variables: &'static [Variable],
    pub default_experiment: DefaultExperiment,
    /// Files shipped in `resources/` (a README at least).
    pub resources: &'static [Resource],
    /// Plain-text paragraphs (separated by blank lines) for `documentation/index.html`.
    pub documentation: &'static str,
    /// `Some`: the FMUs offer Model Exchange beside Co-Simulation (one binary, both
    /// interfaces in one description); `None`: Co-Simulation only.
    pub model_exchange: Option<ModelExchange>,
}

/// One registered model: its description and a constructor.
#[derive(Debug, Clone, Copy)]
pub struct ModelEntry {
    pub info: ModelInfo,
    pub create: fn(&ModelContext) -> Result<Box<dyn Model>, ModelError>,
}

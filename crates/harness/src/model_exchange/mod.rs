//! Model Exchange from start to stop: the importer's side of the FMI 2.0 / 3.0 Model Exchange
//! algorithm, with the harness's own integrators.
//!
//! Sequence: instantiate for Model Exchange → start values → setup experiment → enter/exit
//! initialization (now in Event Mode) → record at the start time → event iteration until no
//! discrete state needs an update → Continuous-Time Mode. Then, repeatedly: integrate toward the
//! earliest of the next output time, the announced time event and the stop time; after every
//! accepted step `CompletedIntegratorStep` (a step event if it asks for Event Mode) and the
//! event indicators (a state event where one changes between z > 0 and z ≤ 0, located by
//! bisection on the step); at an event, Event Mode and the event iteration again, which
//! re-announces the next time event; the states and nominals are read again when the FMU says
//! they changed, the indicators always. The solver restarts after every event.
//!
//! **Outputs at an output time are read before an event at that same time** (after the step
//! that reaches it, before Event Mode), so they are what Co-Simulation returns at that
//! communication point: its `doStep` from there handles the event. The start time's row is read
//! before the initial event iteration, and an event at the stop time is not handled. Output
//! times are `start + k·h` as in [`crate::simulation`]; a time event within 1e-9·h of one is
//! taken to be at it.
//!
//! Every loop is bounded: [`ModelExchangeOptions::max_event_iterations`] per event,
//! [`ModelExchangeOptions::max_steps`] integrator steps in all, 200 bisections per state event;
//! each pass of the main loop takes at least one step or passes an output time, and a time
//! event announced for now or earlier is an error.

mod continuous;
mod solver;

pub use solver::SolverKind;

use continuous::{End, Model};

use super::backend::EventInfo;
use super::error::{HarnessError, Result};
use super::fmu::Fmu;
use super::simulation::{self, Experiment, SimulationOptions, SimulationResult, Trace};

/// How far (relative to the output step) a time event may be from an output time and still be
/// at it.
const TIME_EPSILON: f64 = 1e-9;

/// The Model Exchange settings beside the experiment's ([`SimulationOptions`]).
#[derive(Debug, Clone, PartialEq)]
pub struct ModelExchangeOptions {
    pub solver: SolverKind,
    /// Euler: the fixed step [s] (default: the output step). Dopri5: the largest step (default:
    /// up to the next stop of the integration).
    pub solver_step: Option<f64>,
    /// Dopri5's relative tolerance; the absolute one is `rtol` × each state's nominal. Default:
    /// the experiment's tolerance, else 1e-6.
    pub rtol: Option<f64>,
    /// A state event is located to this time [s]; default 1e-9 × (stop − start).
    pub event_tolerance: Option<f64>,
    /// The most event iterations (`NewDiscreteStates` / `UpdateDiscreteStates` calls) at one
    /// event.
    pub max_event_iterations: u32,
    /// The most integrator steps of the whole run (bisections' included).
    pub max_steps: u64,
}

impl Default for ModelExchangeOptions {
    fn default() -> Self {
        Self {
            solver: SolverKind::default(),
            solver_step: None,
            rtol: None,
            event_tolerance: None,
            max_event_iterations: 1000,
            max_steps: 100_000_000,
        }
    }
}

/// What happened during a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Statistics {
    /// Accepted integrator steps, those of bisections included.
    pub steps: u64,
    /// Announced time events handled (not the initial event iteration).
    pub time_events: u64,
    pub state_events: u64,
    pub step_events: u64,
    /// Event-iteration calls, the initial event's included.
    pub event_iterations: u64,
}

/// The recorded outputs and what happened.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelExchangeResult {
    pub result: SimulationResult,
    pub statistics: Statistics,
}

/// Simulates `fmu` through its Model Exchange interface.
pub fn simulate(
    fmu: &Fmu,
    options: &SimulationOptions,
    me: &ModelExchangeOptions,
) -> Result<ModelExchangeResult> {
    let experiment = Experiment::resolve(fmu, options)?;
    let positive = |x: Option<f64>, what: &str| match x {
        Some(v) if !(v.is_finite() && v > 0.0) => Err(HarnessError::InvalidArgument(format!(
            "{what} {v} must be a positive number"
        ))),
        _ => Ok(()),
    };
    positive(me.solver_step, "solver step")?;
    positive(me.rtol, "rtol")?;
    positive(me.event_tolerance, "event tolerance")?;
    let identifier = fmu
        .model_description()
        .model_exchange
        .as_ref()
        .ok_or(HarnessError::NotModelExchange)?
        .model_identifier
        .clone();

    let mut instance = fmu.instantiate_model_exchange(&identifier, options.logging)?;
    simulation::initialize(fmu, &mut instance, options, &experiment)?;
    let nx = instance.number_of_continuous_states()?;
    let nz = instance.number_of_event_indicators()?;

    let schedule = experiment.schedule(true);
    let mut trace = Trace::new(fmu, options, schedule.steps)?;
    trace.record(&mut instance, experiment.start)?;

    let step = match me.solver {
        SolverKind::Euler => Some(me.solver_step.unwrap_or(experiment.step)),
        SolverKind::Dopri5 => me.solver_step,
    };
    let rtol = me.rtol.or(experiment.tolerance).unwrap_or(1e-6);
    let mut solver = solver::solver(me.solver, step, rtol);
    let tolerance = me
        .event_tolerance
        .unwrap_or(1e-9 * (experiment.stop - experiment.start));

    let mut model = Model::new(&mut instance, experiment.start, nx, nz, me.max_steps);
    let mut terminated_at = None;
    let mut info = event_iteration(&mut model, me.max_event_iterations)?;
    if info.terminate_simulation {
        terminated_at = Some(experiment.start);
    } else {
        model.instance.enter_continuous_time_mode()?;
        model.restart(true, true)?;
    }

    let mut k = 1;
    while terminated_at.is_none() && k <= schedule.steps {
        let output = experiment.point(k, schedule);
        let (target, time_event, at_output) = match info.next_event_time {
            Some(te) if te <= model.t => {
                return Err(HarnessError::ModelExchange {
                    time: model.t,
                    message: format!("the FMU announced a time event at {te}, not after now"),
                })
            }
            Some(te) if te < output - TIME_EPSILON * experiment.step => (te, true, false),
            Some(te) if te <= output + TIME_EPSILON * experiment.step => (te, true, true),
            _ => (output, false, true),
        };
        let end = model.advance(solver.as_mut(), target, tolerance)?;
        let event = match end {
            End::Reached => {
                if at_output {
                    trace.record(&mut *model.instance, output)?;
                    k += 1;
                }
                // No event at the stop time: the run ends there.
                time_event && k <= schedule.steps
            }
            End::StateEvent => {
                model.statistics.state_events += 1;
                true
            }
            End::StepEvent => {
                model.statistics.step_events += 1;
                true
            }
            End::Terminate => {
                terminated_at = Some(model.t);
                false
            }
        };
        if event {
            if end == End::Reached {
                model.statistics.time_events += 1;
            }
            model.instance.enter_event_mode()?;
            info = event_iteration(&mut model, me.max_event_iterations)?;
            if info.terminate_simulation {
                terminated_at = Some(model.t);
                break;
            }
            model.instance.enter_continuous_time_mode()?;
            model.restart(
                info.values_of_continuous_states_changed,
                info.nominals_of_continuous_states_changed,
            )?;
        }
    }
    let statistics = model.statistics;
    instance.terminate()?;

    Ok(ModelExchangeResult {
        result: trace.finish(terminated_at, Vec::new(), instance.log()),
        statistics,
    })
}

/// In Event Mode: `update_discrete_states` until no discrete state needs another update (or the
/// FMU asks to terminate), at most `limit` times. The flags of all iterations are combined; the
/// next event time is the last iteration's.
fn event_iteration(model: &mut Model<'_>, limit: u32) -> Result<EventInfo> {
    let mut combined = EventInfo::default();
    for _ in 0..limit {
        let info = model.instance.update_discrete_states()?;
        model.statistics.event_iterations += 1;
        combined.nominals_of_continuous_states_changed |=
            info.nominals_of_continuous_states_changed;
        combined.values_of_continuous_states_changed |= info.values_of_continuous_states_changed;
        combined.next_event_time = info.next_event_time;
        combined.terminate_simulation = info.terminate_simulation;
        if info.terminate_simulation || !info.discrete_states_need_update {
            return Ok(combined);
        }
    }
    Err(HarnessError::ModelExchange {
        time: model.t,
        message: format!("the event iteration did not end within {limit} iterations"),
    })
}

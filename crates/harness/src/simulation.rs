//! Running one FMU from start to stop with a fixed communication step and recording outputs.
//!
//! Sequence: instantiate → set start values → setup experiment → enter/exit initialization →
//! record at the start time → `doStep` and record until the stop time → terminate. Communication
//! points are `start + k·h` (no accumulated rounding); the last point snaps to the stop time
//! when it is within a relative 1e-9 of a step, so `(stop − start)/h` that is "almost" an integer
//! never adds a sliver step. Times are never compared for exact equality.

use std::io::Write;

use super::backend::StepOutcome;
use super::error::{HarnessError, Result};
use super::fmu::{Fmu, Logging};
use super::instance::FmuInstance;
use super::logger::LogMessage;
use super::model_description::{ScalarVariable, Value, ValueType};

/// How far (relative to the step) a time may be off and still count as the same point.
const TIME_EPSILON: f64 = 1e-9;

/// What to simulate; `None` falls back to the model's `DefaultExperiment`.
#[derive(Debug, Clone, Default)]
pub struct SimulationOptions {
    pub start_time: Option<f64>,
    pub stop_time: Option<f64>,
    /// Communication step; default `stepSize`, else `(stop − start) / 500`.
    pub step_size: Option<f64>,
    pub tolerance: Option<f64>,
    /// `name = value` start values, parsed by each variable's type (SI units).
    pub start_values: Vec<(String, String)>,
    /// Variables to record; default: every `<ModelStructure>` output.
    pub record: Option<Vec<String>>,
    pub logging: Logging,
}

/// Recorded values: one row per communication point, columns in `names` order.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulationResult {
    pub names: Vec<String>,
    pub units: Vec<Option<String>>,
    pub times: Vec<f64>,
    /// Row-major, `names.len()` values per time; booleans as 0/1.
    pub values: Vec<f64>,
    /// Set when the FMU asked to stop before the stop time.
    pub terminated_at: Option<f64>,
    /// Things the caller should know (e.g. a shortened last step).
    pub notes: Vec<String>,
    /// What the FMU logged.
    pub log: Vec<LogMessage>,
}

impl SimulationResult {
    /// The values recorded at time index `i`.
    pub fn row(&self, i: usize) -> &[f64] {
        let n = self.names.len();
        &self.values[i * n..(i + 1) * n]
    }

    /// The last recorded row, if any.
    pub fn last_row(&self) -> Option<&[f64]> {
        self.times.len().checked_sub(1).map(|i| self.row(i))
    }

    /// One variable over time.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let j = self.names.iter().position(|n| n == name)?;
        Some((0..self.times.len()).map(|i| self.row(i)[j]).collect())
    }

    /// Writes `time,<names…>` and one line per communication point.
    pub fn write_csv<W: Write>(&self, writer: W) -> Result<()> {
        let mut csv = csv::Writer::from_writer(writer);
        csv.write_record(std::iter::once("time").chain(self.names.iter().map(String::as_str)))?;
        let mut line = Vec::with_capacity(self.names.len() + 1);
        for (i, t) in self.times.iter().enumerate() {
            line.clear();
            line.push(t.to_string());
            line.extend(self.row(i).iter().map(f64::to_string));
            csv.write_record(&line)?;
        }
        csv.flush()
            .map_err(|e| HarnessError::Csv(csv::Error::from(e)))?;
        Ok(())
    }
}

/// Splits `name=value`.
pub fn parse_assignment(text: &str) -> Result<(String, String)> {
    match text.split_once('=') {
        Some((name, value)) if !name.trim().is_empty() => {
            Ok((name.trim().to_owned(), value.trim().to_owned()))
        }
        _ => Err(HarnessError::InvalidArgument(format!(
            "{text:?} is not of the form name=value"
        ))),
    }
}

/// The experiment actually run, after defaults.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Experiment {
    pub start: f64,
    pub stop: f64,
    pub step: f64,
    pub tolerance: Option<f64>,
}

impl Experiment {
    /// Options first, then `DefaultExperiment`, then start 0, stop 1, step (stop − start)/500.
    pub fn resolve(fmu: &Fmu, options: &SimulationOptions) -> Result<Self> {
        let default = fmu.model_description().default_experiment;
        let start = options.start_time.or(default.start_time).unwrap_or(0.0);
        let stop = options
            .stop_time
            .or(default.stop_time)
            .unwrap_or(start + 1.0);
        let step = options
            .step_size
            .or(default.step_size)
            .unwrap_or((stop - start) / 500.0);
        if !(start.is_finite() && stop.is_finite() && stop > start) {
            return Err(HarnessError::InvalidArgument(format!(
                "stop time {stop} must be a number after the start time {start}"
            )));
        }
        if !(step.is_finite() && step > 0.0) {
            return Err(HarnessError::InvalidArgument(format!(
                "step size {step} must be a positive number"
            )));
        }
        Ok(Self {
            start,
            stop,
            step,
            tolerance: options.tolerance.or(default.tolerance),
        })
    }

    /// Number of full steps, counting a step that ends within rounding of `stop` as full.
    pub fn full_steps(&self) -> u64 {
        let steps = (self.stop - self.start) / self.step;
        (steps + TIME_EPSILON).floor() as u64
    }

    /// Whether a shorter last step is needed to reach `stop` exactly.
    pub fn has_partial_step(&self) -> bool {
        let remaining = self.stop - (self.start + self.full_steps() as f64 * self.step);
        remaining > TIME_EPSILON * self.step
    }

    /// The communication points after the start: how many, and whether the last one is `stop`
    /// itself (it is not when the stop time is off the step grid and the step cannot vary).
    pub fn schedule(&self, can_vary_step: bool) -> Schedule {
        let full = self.full_steps();
        match (self.has_partial_step(), can_vary_step) {
            (false, _) => Schedule {
                steps: full,
                ends_at_stop: true,
            },
            (true, true) => Schedule {
                steps: full + 1,
                ends_at_stop: true,
            },
            (true, false) => Schedule {
                steps: full,
                ends_at_stop: false,
            },
        }
    }

    /// Communication point `k` of `schedule`: `start + k·h`, the last one snapped to `stop`.
    pub fn point(&self, k: u64, schedule: Schedule) -> f64 {
        if k == schedule.steps && schedule.ends_at_stop {
            self.stop
        } else {
            self.start + k as f64 * self.step
        }
    }
}

/// See [`Experiment::schedule`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Schedule {
    pub steps: u64,
    pub ends_at_stop: bool,
}

/// Parses a textual start value by the variable's type.
pub fn parse_value(variable: &ScalarVariable, text: &str) -> Result<Value> {
    Value::parse(variable.value_type, text)
        .map_err(|e| HarnessError::InvalidArgument(format!("value for {:?}: {e}", variable.name)))
}

/// Reads recorded variables of one instance with pre-resolved references and buffers (no
/// allocation per point for Float64, Int32 and Boolean variables) into given columns of a row.
pub(crate) struct Recorder {
    real: (Vec<u32>, Vec<usize>, Vec<f64>),
    integer: (Vec<u32>, Vec<usize>, Vec<i32>),
    boolean: (Vec<u32>, Vec<usize>, Vec<bool>),
    /// Other numeric types (FMI 3 Float32, Int8, …): read one by one.
    other: Vec<(String, usize)>,
    width: usize,
}

impl Recorder {
    /// Records `variables` into columns `0..variables.len()`.
    pub fn new(variables: &[&ScalarVariable]) -> Result<Self> {
        let columns: Vec<(usize, &ScalarVariable)> =
            variables.iter().copied().enumerate().collect();
        Self::with_columns(&columns, variables.len())
    }

    /// Records each `(column, variable)` into that column of a row of `width` values.
    pub fn with_columns(variables: &[(usize, &ScalarVariable)], width: usize) -> Result<Self> {
        let mut r = Recorder {
            real: Default::default(),
            integer: Default::default(),
            boolean: Default::default(),
            other: Vec::new(),
            width,
        };
        for &(column, v) in variables {
            if v.is_array || !v.value_type.is_numeric() {
                return Err(HarnessError::InvalidArgument(format!(
                    "{:?} ({}{}) cannot be recorded: only numeric scalars can",
                    v.name,
                    v.value_type.name(),
                    if v.is_array { " array" } else { "" }
                )));
            }
            let group = match v.value_type {
                ValueType::Float64 => Some((&mut r.real.0, &mut r.real.1)),
                ValueType::Int32 => Some((&mut r.integer.0, &mut r.integer.1)),
                ValueType::Boolean => Some((&mut r.boolean.0, &mut r.boolean.1)),
                _ => None,
            };
            match group {
                Some((references, columns)) => {
                    references.push(v.value_reference);
                    columns.push(column);
                }
                None => r.other.push((v.name.clone(), column)),
            }
        }
        r.real.2 = vec![0.0; r.real.0.len()];
        r.integer.2 = vec![0; r.integer.0.len()];
        r.boolean.2 = vec![false; r.boolean.0.len()];
        Ok(r)
    }

    /// The columns this recorder fills.
    pub fn columns(&self) -> impl Iterator<Item = usize> + '_ {
        self.real
            .1
            .iter()
            .chain(&self.integer.1)
            .chain(&self.boolean.1)
            .copied()
            .chain(self.other.iter().map(|(_, c)| *c))
    }

    /// Appends one row of `width` values to `values`.
    pub(crate) fn record(
        &mut self,
        instance: &mut FmuInstance,
        values: &mut Vec<f64>,
    ) -> Result<()> {
        let row = values.len();
        values.resize(row + self.width, 0.0);
        self.read(instance, &mut values[row..])
    }

    /// Writes this recorder's columns of `row`; booleans as 0/1.
    pub fn read(&mut self, instance: &mut FmuInstance, row: &mut [f64]) -> Result<()> {
        if !self.real.0.is_empty() {
            instance.get_real(&self.real.0, &mut self.real.2)?;
            for (&c, &v) in self.real.1.iter().zip(&self.real.2) {
                row[c] = v;
            }
        }
        if !self.integer.0.is_empty() {
            instance.get_integer(&self.integer.0, &mut self.integer.2)?;
            for (&c, &v) in self.integer.1.iter().zip(&self.integer.2) {
                row[c] = f64::from(v);
            }
        }
        if !self.boolean.0.is_empty() {
            instance.get_boolean(&self.boolean.0, &mut self.boolean.2)?;
            for (&c, &v) in self.boolean.1.iter().zip(&self.boolean.2) {
                row[c] = f64::from(u8::from(v));
            }
        }
        for (name, c) in &self.other {
            row[*c] = instance.get(name)?.as_f64().unwrap_or(f64::NAN);
        }
        Ok(())
    }
}

/// One FMU's recorded run as it grows: a row of the recorded variables per time, then the
/// [`SimulationResult`] (both interfaces' runs fill one).
pub(crate) struct Trace {
    recorder: Recorder,
    names: Vec<String>,
    units: Vec<Option<String>>,
    times: Vec<f64>,
    values: Vec<f64>,
}

impl Trace {
    /// For the variables `options` record, with room for `steps + 1` rows (at most 2^20 ahead).
    pub fn new(fmu: &Fmu, options: &SimulationOptions, steps: u64) -> Result<Self> {
        let recorded = recorded(fmu, options)?;
        let capacity = usize::try_from(steps + 1)
            .unwrap_or(usize::MAX)
            .min(1 << 20);
        Ok(Trace {
            recorder: Recorder::new(&recorded)?,
            names: recorded.iter().map(|v| v.name.clone()).collect(),
            units: recorded.iter().map(|v| v.unit.clone()).collect(),
            times: Vec::with_capacity(capacity),
            values: Vec::with_capacity(capacity.saturating_mul(recorded.len())),
        })
    }

    /// Appends the row of time `t`, read from `instance` now.
    pub fn record(&mut self, instance: &mut FmuInstance, t: f64) -> Result<()> {
        self.times.push(t);
        self.recorder.record(instance, &mut self.values)
    }

    pub fn finish(
        self,
        terminated_at: Option<f64>,
        notes: Vec<String>,
        log: Vec<LogMessage>,
    ) -> SimulationResult {
        SimulationResult {
            names: self.names,
            units: self.units,
            times: self.times,
            values: self.values,
            terminated_at,
            notes,
            log,
        }
    }
}

/// The variables `options` record: those named, else every output.
pub(crate) fn recorded<'a>(
    fmu: &'a Fmu,
    options: &SimulationOptions,
) -> Result<Vec<&'a ScalarVariable>> {
    match &options.record {
        Some(names) => names.iter().map(|n| fmu.variable(n)).collect(),
        None => Ok(fmu.model_description().output_variables().collect()),
    }
}

/// A fresh instance through initialization, either interface: the `name = value` start
/// values of `options`, the experiment, Initialization Mode entered and left.
pub(crate) fn initialize(
    fmu: &Fmu,
    instance: &mut FmuInstance,
    options: &SimulationOptions,
    experiment: &Experiment,
) -> Result<()> {
    for (name, text) in &options.start_values {
        let value = parse_value(fmu.variable(name)?, text)?;
        instance.set(name, &value)?;
    }
    instance.setup_experiment(
        experiment.start,
        Some(experiment.stop),
        experiment.tolerance,
    )?;
    instance.enter_initialization_mode()?;
    instance.exit_initialization_mode()
}

/// Simulates `fmu` as `options` say.
pub fn simulate(fmu: &Fmu, options: &SimulationOptions) -> Result<SimulationResult> {
    let experiment = Experiment::resolve(fmu, options)?;
    let description = fmu.model_description();
    let co_simulation = description
        .co_simulation
        .as_ref()
        .ok_or(HarnessError::NotCoSimulation)?;
    let can_vary = co_simulation.can_handle_variable_communication_step_size;

    let mut instance = fmu.instantiate(&co_simulation.model_identifier, options.logging)?;
    initialize(fmu, &mut instance, options, &experiment)?;

    let schedule = experiment.schedule(can_vary);
    let mut notes = Vec::new();
    if !schedule.ends_at_stop {
        notes.push(format!(
            "stopped at t = {}: the stop time is not a multiple of the step and the FMU cannot \
             vary its communication step size",
            experiment.point(schedule.steps, schedule)
        ));
    }
    let mut trace = Trace::new(fmu, options, schedule.steps)?;
    let mut terminated_at = None;

    trace.record(&mut instance, experiment.start)?;
    let mut t = experiment.start;
    for k in 1..=schedule.steps {
        let next = experiment.point(k, schedule);
        if let StepOutcome::Terminated { at } = instance.do_step(t, next - t)? {
            terminated_at = Some(at);
            break;
        }
        t = next;
        trace.record(&mut instance, t)?;
    }
    instance.terminate()?;
    Ok(trace.finish(terminated_at, notes, instance.log()))
}

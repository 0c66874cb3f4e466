//! The master itself: instances, initialization, the step loop and recording.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use super::coupling::Coupling;
use super::exchange::Exchange;
use super::parallel::{self, Member, Plan, CALIBRATION_STEPS};
use crate::backend::StepOutcome;
use crate::error::{HarnessError, Result};
use crate::fmu::{Fmu, Logging};
use crate::instance::FmuInstance;
use crate::logger::LogMessage;
use crate::model_description::{ScalarVariable, ValueType};
use crate::simulation::{Experiment, Recorder, Schedule, SimulationResult};
use crate::system::{Port, System};
use crate::ModelDescription;
use prrr_fmi_vocabulary::FmiVersion;

/// How to run a system; `None` takes the system's default experiment.
#[derive(Debug, Clone, Default)]
pub struct MasterOptions {
    pub coupling: Coupling,
    pub step: Option<f64>,
    pub stop: Option<f64>,
    /// Variables recorded, as columns named `component.variable`.
    pub record: Vec<Port>,
    /// Record every n-th communication point (0 and 1: every one); the start and the last point
    /// are always recorded. Reading outputs costs FMI calls, and some outputs are computed only
    /// when read, so an output interval longer than the step makes long runs cheaper.
    pub record_every: u64,
    pub logging: Logging,
    /// Threads that step the components with [`Coupling::Jacobi`] (see [`super::parallel`]):
    /// 0 and 1 step them in the calling thread; more are used only for runs longer than
    /// [`super::parallel::CALIBRATION_STEPS`], at most one per component. Gauss–Seidel is serial
    /// by nature and ignores it. The results do not depend on it.
    pub threads: usize,
    /// Hold every input over the communication step: pass no output derivatives on as input
    /// derivatives (see [`derivative_order`]), to compare with interpolated inputs.
    pub no_input_derivatives: bool,
}

/// Up to which order a connection passes the source's output derivatives on as input
/// derivatives of the target before each of its steps (FMI 2 `fmi2GetRealOutputDerivatives` →
/// `fmi2SetRealInputDerivatives`): both FMI 2, continuous Real variables, the source declaring
/// `maxOutputDerivativeOrder` ≥ 1 and the target `canInterpolateInputs`, and both variables'
/// own orders ([`ScalarVariable::derivative_order`]; the standard declares no per-variable
/// order, so a variable without that annotation passes none). 0: the input is held.
pub fn derivative_order(
    from: &ModelDescription,
    output: &str,
    to: &ModelDescription,
    input: &str,
) -> u32 {
    let (Some(source), Some(target)) = (from.co_simulation.as_ref(), to.co_simulation.as_ref())
    else {
        return 0;
    };
    let (Some(out), Some(inp)) = (from.variable(output), to.variable(input)) else {
        return 0;
    };
    let continuous_real = |v: &ScalarVariable| {
        v.value_type == ValueType::Float64
            && v.variability == crate::model_description::Variability::Continuous
    };
    let fmi2 = from.fmi_version == FmiVersion::Fmi2 && to.fmi_version == FmiVersion::Fmi2;
    if !(fmi2 && target.can_interpolate_inputs && continuous_real(out) && continuous_real(inp)) {
        return 0;
    }
    source
        .max_output_derivative_order
        .min(out.derivative_order)
        .min(inp.derivative_order)
}

/// FMUs opened once (unpacked, library loaded) and shared by every run that uses them.
#[derive(Default)]
pub struct FmuCache {
    fmus: HashMap<PathBuf, Fmu>,
}

impl FmuCache {
    pub fn new() -> Self {
        Self::default()
    }

    /// The FMU at `path`, opened on first use.
    pub fn open(&mut self, path: &Path) -> Result<&Fmu> {
        if !self.fmus.contains_key(path) {
            let fmu = Fmu::open(path)?;
            self.fmus.insert(path.to_path_buf(), fmu);
        }
        Ok(&self.fmus[path])
    }

    /// Opens every FMU of `system`.
    pub fn open_system(&mut self, system: &System) -> Result<()> {
        for c in &system.components {
            self.open(&c.fmu)?;
        }
        Ok(())
    }

    fn get(&self, path: &Path) -> Result<&Fmu> {
        self.fmus.get(path).ok_or_else(|| {
            HarnessError::InvalidArgument(format!("{} was not opened", path.display()))
        })
    }
}

/// Where one component's recorded columns come from.
struct ComponentRecorder {
    component: usize,
    recorder: Recorder,
}

/// A system being co-simulated, between communication points.
pub struct Master {
    names: Vec<String>,
    instances: Vec<FmuInstance>,
    exchange: Exchange,
    coupling: Coupling,
    experiment: Experiment,
    schedule: Schedule,
    steps_done: u64,
    time: f64,
    terminated_at: Option<f64>,
    recorders: Vec<ComponentRecorder>,
    columns: Vec<(String, Option<String>)>,
}

impl Master {
    /// Instantiates and initializes every component (see the module docs), opening its FMU in
    /// `fmus` if needed.
    pub fn new(system: &System, fmus: &mut FmuCache, options: &MasterOptions) -> Result<Self> {
        fmus.open_system(system)?;
        let fmus = &*fmus;
        let opened = system
            .components
            .iter()
            .map(|c| fmus.get(&c.fmu))
            .collect::<Result<Vec<_>>>()?;
        let fmu_of = |i: usize| opened[i];
        let descriptions: Vec<_> = opened.iter().map(|f| f.model_description()).collect();
        system.validate(&descriptions)?;

        let experiment = Experiment {
            start: system.experiment.start,
            stop: options.stop.unwrap_or(system.experiment.stop),
            step: options.step.unwrap_or(system.experiment.step),
            tolerance: None,
        };
        if !(experiment.stop > experiment.start && experiment.step > 0.0) {
            return Err(HarnessError::InvalidArgument(format!(
                "the experiment needs stop > start and step > 0 (start {}, stop {}, step {})",
                experiment.start, experiment.stop, experiment.step
            )));
        }
        let can_vary = descriptions.iter().all(|d| {
            d.co_simulation
                .as_ref()
                .is_some_and(|cs| cs.can_handle_variable_communication_step_size)
        });
        let schedule = experiment.schedule(can_vary);

        let mut instances = Vec::with_capacity(system.components.len());
        for (i, c) in system.components.iter().enumerate() {
            let mut instance = fmu_of(i).instantiate(&c.name, options.logging)?;
            for (name, value) in &c.parameters {
                instance.set(name, value)?;
            }
            instances.push(instance);
        }

        let component = |name: &str| {
            system
                .component_index(name)
                .expect("the system was validated")
        };
        let exchange = Exchange::new(
            system,
            |i, name| Ok(fmu_of(i).variable(name)?.value_reference),
            |connection| {
                if options.no_input_derivatives {
                    return 0;
                }
                let (from, to) = (&connection.from, &connection.to);
                derivative_order(
                    descriptions[component(&from.component)],
                    &from.variable,
                    descriptions[component(&to.component)],
                    &to.variable,
                )
            },
        )?;
        let (recorders, columns) = recorders(system, &descriptions, &options.record)?;

        let mut master = Self {
            names: system.components.iter().map(|c| c.name.clone()).collect(),
            instances,
            exchange,
            coupling: options.coupling,
            experiment,
            schedule,
            steps_done: 0,
            time: experiment.start,
            terminated_at: None,
            recorders,
            columns,
        };
        master.initialize()?;
        Ok(master)
    }

    fn initialize(&mut self) -> Result<()> {
        let e = self.experiment;
        for instance in &mut self.instances {
            instance.setup_experiment(e.start, Some(e.stop), e.tolerance)?;
            instance.enter_initialization_mode()?;
        }
        for _ in 0..self.instances.len() {
            if !self.exchange.transfer_all(&mut self.instances)? {
                break;
            }
        }
        for instance in &mut self.instances {
            instance.exit_initialization_mode()?;
        }
        // Output derivatives can be read from step mode on: the first step interpolates too.
        self.exchange.set_derivatives(true);
        self.exchange.transfer_all(&mut self.instances)?;
        Ok(())
    }

    /// The input derivatives passed on before each step (see [`derivative_order`]), as
    /// (component, input value reference, order), and the `fmi2SetRealInputDerivatives` calls
    /// made so far.
    pub fn input_derivatives(&self) -> (Vec<(String, u32, i32)>, u64) {
        let inputs = self
            .exchange
            .derivative_inputs()
            .into_iter()
            .map(|(c, vr, k)| (self.names[c].clone(), vr, k))
            .collect();
        (inputs, self.exchange.derivative_sets())
    }

    /// The current communication point.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Communication steps done so far, and in the whole run.
    pub fn progress(&self) -> (u64, u64) {
        (self.steps_done, self.schedule.steps)
    }

    /// Whether the run reached its stop time or a component asked to end it.
    pub fn is_done(&self) -> bool {
        self.terminated_at.is_some() || self.steps_done >= self.schedule.steps
    }

    /// The component instance called `name`, e.g. to read a variable that is not recorded.
    pub fn instance(&mut self, name: &str) -> Option<&mut FmuInstance> {
        let i = self.names.iter().position(|n| n == name)?;
        Some(&mut self.instances[i])
    }

    /// One communication step with the chosen coupling, then the transfer after it.
    pub fn step(&mut self) -> Result<()> {
        self.step_timed(None)
    }

    /// [`Master::step`]; with `costs`, adds each component's time (its transfers and its step)
    /// to its entry.
    fn step_timed(&mut self, mut costs: Option<&mut [Duration]>) -> Result<()> {
        if self.is_done() {
            return Err(HarnessError::InvalidArgument(
                "the run has ended: no step after the stop time".into(),
            ));
        }
        let t = self.time;
        let next = self.experiment.point(self.steps_done + 1, self.schedule);
        let h = next - t;
        for c in 0..self.instances.len() {
            if self.coupling == Coupling::GaussSeidel {
                timed(&mut costs, c, || {
                    self.exchange.transfer_into(c, &mut self.instances)
                })?;
            }
            let outcome = timed(&mut costs, c, || self.instances[c].do_step(t, h))?;
            if let StepOutcome::Terminated { at } = outcome {
                self.terminated_at = Some(at);
            }
        }
        if self.terminated_at.is_some() {
            return Ok(());
        }
        // The transfer of every connection: all outputs read before any input is set.
        for c in 0..self.instances.len() {
            timed(&mut costs, c, || {
                self.exchange.publish(c, &mut self.instances, 0)
            })?;
        }
        for c in 0..self.instances.len() {
            timed(&mut costs, c, || {
                self.exchange.apply(c, &mut self.instances, 0)
            })?;
        }
        self.steps_done += 1;
        self.time = next;
        Ok(())
    }

    /// The rest of the run on one thread per group of components; the calling thread takes the
    /// first group and calls `progress(done)` after every step. Appends the recorded points.
    fn run_parallel(
        &mut self,
        groups: &[Vec<usize>],
        record_every: u64,
        times: &mut Vec<f64>,
        values: &mut Vec<f64>,
        progress: impl FnMut(u64),
    ) -> Result<()> {
        let plan = Plan {
            experiment: self.experiment,
            schedule: self.schedule,
            first: self.steps_done,
            record_every,
            width: self.columns.len(),
        };
        let mut group_of = vec![0; self.instances.len()];
        for (g, members) in groups.iter().enumerate() {
            for &c in members {
                group_of[c] = g;
            }
        }
        let (links, banks) = self.exchange.parts();
        let mut recorders: Vec<Option<&mut Recorder>> =
            (0..self.instances.len()).map(|_| None).collect();
        for r in &mut self.recorders {
            recorders[r.component] = Some(&mut r.recorder);
        }
        let mut members: Vec<Vec<Member<'_>>> = groups.iter().map(|_| Vec::new()).collect();
        for (c, ((instance, links), recorder)) in self
            .instances
            .iter_mut()
            .zip(links.iter_mut())
            .zip(recorders)
            .enumerate()
        {
            members[group_of[c]].push(Member {
                instance,
                links,
                recorder,
            });
        }
        let outcome = parallel::run(members, banks, plan, progress)?;
        // Every group recorded the same points; each column comes from its component's group.
        let mut column_group = vec![0; plan.width];
        for r in &self.recorders {
            for column in r.recorder.columns() {
                column_group[column] = group_of[r.component];
            }
        }
        let recorded = (plan.first + 1..=outcome.steps_done).filter(|&d| plan.recorded(d));
        for (row, done) in recorded.enumerate() {
            times.push(self.experiment.point(done, self.schedule));
            values.extend(
                column_group
                    .iter()
                    .enumerate()
                    .map(|(column, &g)| outcome.rows[g][row * plan.width + column]),
            );
        }
        self.steps_done = outcome.steps_done;
        self.time = self.experiment.point(self.steps_done, self.schedule);
        self.terminated_at = outcome.terminated_at;
        Ok(())
    }

    /// The recorded columns: `component.variable` and its unit.
    pub fn columns(&self) -> &[(String, Option<String>)] {
        &self.columns
    }

    /// Appends the recorded variables at the current point to `row`.
    pub fn record(&mut self, row: &mut Vec<f64>) -> Result<()> {
        self.record_timed(row, None)
    }

    /// [`Master::record`]; with `costs`, adds each recorded component's time to its entry.
    fn record_timed(
        &mut self,
        row: &mut Vec<f64>,
        mut costs: Option<&mut [Duration]>,
    ) -> Result<()> {
        let start = row.len();
        row.resize(start + self.columns.len(), 0.0);
        for r in &mut self.recorders {
            timed(&mut costs, r.component, || {
                r.recorder
                    .read(&mut self.instances[r.component], &mut row[start..])
            })?;
        }
        Ok(())
    }

    /// Terminates every component; returns where a component ended the run early, if one did.
    pub fn terminate(mut self) -> Result<Option<f64>> {
        for instance in &mut self.instances {
            instance.terminate()?;
        }
        Ok(self.terminated_at)
    }

    /// Everything the components logged so far.
    pub fn log(&self) -> Vec<LogMessage> {
        self.instances.iter().flat_map(FmuInstance::log).collect()
    }
}

/// `f()`, its time added to `costs[c]` when costs are kept.
fn timed<T>(costs: &mut Option<&mut [Duration]>, c: usize, f: impl FnOnce() -> T) -> T {
    match costs {
        Some(costs) => {
            let clock = Instant::now();
            let result = f();
            costs[c] += clock.elapsed();
            result
        }
        None => f(),
    }
}

type Columns = Vec<(String, Option<String>)>;

/// One recorder per component that has recorded variables, columns in `record` order.
fn recorders(
    system: &System,
    descriptions: &[&ModelDescription],
    record: &[Port],
) -> Result<(Vec<ComponentRecorder>, Columns)> {
    let mut per_component: Vec<Vec<(usize, &ScalarVariable)>> =
        vec![Vec::new(); system.components.len()];
    let mut columns = Vec::with_capacity(record.len());
    for (column, port) in record.iter().enumerate() {
        let i = system.component_index(&port.component).ok_or_else(|| {
            HarnessError::InvalidArgument(format!("cannot record {port}: no such component"))
        })?;
        let v = descriptions[i].variable(&port.variable).ok_or_else(|| {
            HarnessError::InvalidArgument(format!("cannot record {port}: no such variable"))
        })?;
        if v.value_type == ValueType::String {
            return Err(HarnessError::InvalidArgument(format!(
                "cannot record {port}: a String"
            )));
        }
        per_component[i].push((column, v));
        columns.push((port.to_string(), v.unit.clone()));
    }
    let recorders = per_component
        .iter()
        .enumerate()
        .filter(|(_, vars)| !vars.is_empty())
        .map(|(component, vars)| {
            Ok(ComponentRecorder {
                component,
                recorder: Recorder::with_columns(vars, record.len())?,
            })
        })
        .collect::<Result<_>>()?;
    Ok((recorders, columns))
}

/// Runs `system` from start to stop, recording `options.record` at every
/// `options.record_every`-th communication point, the start and the end.
/// `progress(done, total)` is called after every 1 % of the steps (and at the end).
pub fn simulate_system(
    system: &System,
    fmus: &mut FmuCache,
    options: &MasterOptions,
    mut progress: impl FnMut(u64, u64),
) -> Result<SimulationResult> {
    let mut master = Master::new(system, fmus, options)?;
    let (_, total) = master.progress();
    let every_record = options.record_every.max(1);
    let capacity = usize::try_from(total / every_record + 2)
        .unwrap_or(usize::MAX)
        .min(1 << 22);
    let mut times = Vec::with_capacity(capacity);
    let mut values = Vec::with_capacity(capacity.saturating_mul(master.columns().len()));
    let every = (total / 100).max(1);
    let threads = match options.coupling {
        Coupling::Jacobi => options.threads.min(master.instances.len()),
        Coupling::GaussSeidel => 1,
    };
    let parallel = threads > 1 && total > CALIBRATION_STEPS;
    let mut costs = vec![Duration::ZERO; master.instances.len()];
    times.push(master.time());
    master.record(&mut values)?;
    while !master.is_done() {
        let calibrating = parallel && master.steps_done < CALIBRATION_STEPS;
        if !calibrating && parallel {
            let groups = parallel::partition(&costs, threads);
            master.run_parallel(&groups, every_record, &mut times, &mut values, |done| {
                if done % every == 0 || done == total {
                    progress(done, total);
                }
            })?;
            break;
        }
        master.step_timed(calibrating.then_some(&mut costs[..]))?;
        if master.terminated_at.is_some() {
            break;
        }
        let (done, _) = master.progress();
        if done % every_record == 0 || master.is_done() {
            times.push(master.time());
            master.record_timed(&mut values, calibrating.then_some(&mut costs[..]))?;
        }
        if done % every == 0 || done == total {
            progress(done, total);
        }
    }
    let mut notes = Vec::new();
    if !master.schedule.ends_at_stop {
        notes.push(format!(
            "stopped at t = {}: the stop time is not a multiple of the step and a component \
             cannot vary its communication step size",
            master.time()
        ));
    }
    let (names, units) = master.columns().iter().cloned().unzip();
    let log = master.log();
    let terminated_at = master.terminate()?;
    Ok(SimulationResult {
        names,
        units,
        times,
        values,
        terminated_at,
        notes,
        log,
    })
}

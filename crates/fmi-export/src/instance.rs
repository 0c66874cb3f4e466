//! One FMU instance, version-neutral: mode, values, the model, time keeping, every check on values
//! and the FMU-state framing. The tables of [`crate::abi`] translate C types, guard the call order
//! with their allowed-mode masks and call into this.

mod model_exchange;

use super::abi::handles::Handle;
use super::access::set_refusal;
use super::logger::Logger;
use super::model::{Model, ModelContext, ModelError};
use super::registry::Prepared;
use super::state::{self, Reader, Writer};
use super::status::Status;
use super::values::Values;
use super::variables::{Causality, ValueRef, VarType, Variable};

/// The instance's mode; each is one bit so that allowed-state tables are bitmasks.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum Mode {
    Instantiated = 1 << 0,
    InitializationMode = 1 << 1,
    /// FMI 2 `stepComplete` / FMI 3 Step Mode.
    StepMode = 1 << 2,
    Terminated = 1 << 3,
    /// After a Fatal error: only `freeInstance` is allowed.
    Fatal = 1 << 4,
    /// Model Exchange: Event Mode (discrete states updated by event iterations).
    EventMode = 1 << 5,
    /// Model Exchange: Continuous-Time Mode (the importer integrates; discrete values hold).
    ContinuousTimeMode = 1 << 6,
}

/// The interface an instance was created for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Interface {
    CoSimulation,
    ModelExchange,
}

impl Mode {
    pub const fn bit(self) -> u8 {
        self as u8
    }

    fn from_byte(b: u8) -> Option<Mode> {
        [
            Mode::Instantiated,
            Mode::InitializationMode,
            Mode::StepMode,
            Mode::Terminated,
            Mode::EventMode,
            Mode::ContinuousTimeMode,
        ]
        .into_iter()
        .find(|m| m.bit() == b)
    }

    pub fn name(self) -> &'static str {
        match self {
            Mode::Instantiated => "Instantiated",
            Mode::InitializationMode => "Initialization Mode",
            Mode::StepMode => "Step Mode",
            Mode::Terminated => "Terminated",
            Mode::Fatal => "Fatal (unusable)",
            Mode::EventMode => "Event Mode",
            Mode::ContinuousTimeMode => "Continuous-Time Mode",
        }
    }
}

/// A set of modes (bit-or of [`Mode::bit`]).
pub type ModeMask = u8;

/// Relative tolerance for comparing communication points and the stop time.
pub const TIME_TOLERANCE: f64 = 1e-9;

/// A value type of the variable table, as get and set see it.
pub trait Scalar: Copy {
    const TYPE: VarType;
    fn read(values: &Values, vr: ValueRef) -> Self;
    fn write(values: &mut Values, vr: ValueRef, x: Self);
    /// The value as a number for the finiteness and range checks (`None`: not a number).
    fn as_number(self) -> Option<f64>;
}

impl Scalar for f64 {
    const TYPE: VarType = VarType::Float64;
    fn read(values: &Values, vr: ValueRef) -> Self {
        values.f64(vr)
    }
    fn write(values: &mut Values, vr: ValueRef, x: Self) {
        values.set_f64(vr, x)
    }
    fn as_number(self) -> Option<f64> {
        Some(self)
    }
}

impl Scalar for i32 {
    const TYPE: VarType = VarType::Int32;
    fn read(values: &Values, vr: ValueRef) -> Self {
        values.i32(vr)
    }
    fn write(values: &mut Values, vr: ValueRef, x: Self) {
        values.set_i32(vr, x)
    }
    fn as_number(self) -> Option<f64> {
        Some(f64::from(self))
    }
}

impl Scalar for bool {
    const TYPE: VarType = VarType::Boolean;
    fn read(values: &Values, vr: ValueRef) -> Self {
        values.bool(vr)
    }
    fn write(values: &mut Values, vr: ValueRef, x: Self) {
        values.set_bool(vr, x)
    }
    fn as_number(self) -> Option<f64> {
        None
    }
}

/// One instance of one model.
pub struct Instance {
    prepared: &'static Prepared,
    ctx: ModelContext,
    log: Logger,
    mode: Mode,
    interface: Interface,
    model: Box<dyn Model>,
    values: Values,
    /// Inputs or tunables were set since outputs were last computed.
    dirty: bool,
    start_time: f64,
    stop_time: Option<f64>,
    /// FMU states handed out and not yet freed, by handle.
    states: Vec<(Handle, Vec<u8>)>,
}

impl Instance {
    /// Creates the model for Co-Simulation; on failure the reason comes back with the logger
    /// to report it.
    pub fn new(
        prepared: &'static Prepared,
        ctx: ModelContext,
        log: Logger,
    ) -> Result<Self, (String, Logger)> {
        Self::with_interface(prepared, ctx, log, Interface::CoSimulation)
    }

    /// Creates the model for `interface` (Model Exchange only for models that declare it).
    pub fn with_interface(
        prepared: &'static Prepared,
        ctx: ModelContext,
        log: Logger,
        interface: Interface,
    ) -> Result<Self, (String, Logger)> {
        if interface == Interface::ModelExchange && prepared.info().model_exchange.is_none() {
            return Err((
                format!(
                    "the FMU {} implements Co-Simulation only",
                    prepared.info().model_identifier
                ),
                log,
            ));
        }
        let model = match (prepared.entry.create)(&ctx) {
            Ok(m) => m,
            Err(why) => return Err((why.to_string(), log)),
        };
        Ok(Instance {
            prepared,
            ctx,
            log,
            mode: Mode::Instantiated,
            interface,
            model,
            values: prepared.start_values.clone(),
            dirty: true,
            start_time: 0.0,
            stop_time: None,
            states: Vec::new(),
        })
    }

    pub fn values(&self) -> &Values {
        &self.values
    }

    /// The model this is an instance of.
    pub fn prepared(&self) -> &'static Prepared {
        self.prepared
    }

    /// The logger (categories are switched through a shared reference).
    pub fn log(&self) -> &Logger {
        &self.log
    }

    pub fn mode(&self) -> Mode {
        self.mode
    }

    /// The interface this instance was created for.
    pub fn interface(&self) -> Interface {
        self.interface
    }

    /// After a panic inside a call: only `freeInstance` is allowed from now on.
    pub(crate) fn set_fatal(&mut self) {
        self.mode = Mode::Fatal;
    }

    /// Back to the state right after instantiation (start values, new model state).
    pub fn reset(&mut self) -> Status {
        match (self.prepared.entry.create)(&self.ctx) {
            Ok(model) => {
                self.model = model;
                self.values = self.prepared.start_values.clone();
                self.dirty = true;
                self.start_time = 0.0;
                self.stop_time = None;
                self.mode = Mode::Instantiated;
                Status::Ok
            }
            Err(e) => self.fail(Status::Error, &format!("reset failed: {e}")),
        }
    }

    /// Logs `message` with `status` and returns `status`.
    pub fn fail(&self, status: Status, message: &str) -> Status {
        let category = match status {
            Status::Fatal => super::logger::Category::Fatal,
            Status::Error | Status::Discard => super::logger::Category::Error,
            _ => super::logger::Category::Warning,
        };
        self.log.log(status, category, message);
        status
    }

    /// Applies the standard's consequence of a call's status: Error terminates the instance (it
    /// can still be read, reset, restored or freed), Fatal makes it unusable.
    pub fn conclude(&mut self, status: Status) -> Status {
        let status = status.max(self.log.worst());
        match status {
            Status::Error => self.mode = Mode::Terminated,
            Status::Fatal => self.mode = Mode::Fatal,
            _ => {}
        }
        status
    }

    /// Logs "illegal call sequence" unless the current mode is in `allowed`.
    pub fn check_mode(&self, function: &str, allowed: ModeMask) -> Result<(), Status> {
        if self.mode == Mode::Fatal {
            return Err(self.fail(
                Status::Error,
                &format!("{function}: instance is unusable after a fatal error; free it"),
            ));
        }
        if allowed & self.mode.bit() == 0 {
            return Err(self.fail(
                Status::Error,
                &format!(
                    "{function}: illegal call sequence ({function} is not allowed in {})",
                    self.mode.name()
                ),
            ));
        }
        Ok(())
    }

    /// Records the experiment (FMI 2 setupExperiment / FMI 3 enterInitializationMode).
    pub fn setup_experiment(&mut self, start_time: f64, stop_time: Option<f64>) -> Status {
        if !start_time.is_finite() {
            return self.fail(
                Status::Error,
                &format!("startTime {start_time} is not finite"),
            );
        }
        if let Some(stop) = stop_time {
            if !(stop.is_finite() || stop == f64::INFINITY) || stop < start_time {
                return self.fail(
                    Status::Error,
                    &format!("stopTime {stop} is not a time after startTime {start_time}"),
                );
            }
        }
        self.start_time = start_time;
        self.stop_time = stop_time;
        self.values.set_time(start_time);
        self.dirty = true;
        Status::Ok
    }

    pub fn enter_initialization(&mut self) -> Status {
        self.mode = Mode::InitializationMode;
        self.dirty = true;
        Status::Ok
    }

    /// [`Instance::exit_initialization_in`] for callers outside an FMI function.
    pub fn exit_initialization(&mut self) -> Status {
        self.exit_initialization_in("exitInitializationMode")
    }

    /// Leaves initialization mode: the model initializes and every computed value must be
    /// finite; messages name `function`.
    pub fn exit_initialization_in(&mut self, function: &str) -> Status {
        self.values.set_time(self.start_time);
        if let Err(e) = self.model.initialize(&mut self.values, &self.log) {
            return self.model_failure(function, e);
        }
        self.dirty = false;
        if let Err(s) = self.check_finite(function) {
            return s;
        }
        self.mode = match self.interface {
            Interface::CoSimulation => Mode::StepMode,
            // FMI 2 §3.2.3 / FMI 3 §3.2.1: initialization ends in Event Mode.
            Interface::ModelExchange => Mode::EventMode,
        };
        self.log.event(&format!(
            "initialized at t = {} (stop time {})",
            self.start_time,
            self.stop_time
                .map_or_else(|| "not defined".to_string(), |t| t.to_string())
        ));
        Status::Ok
    }

    pub fn terminate(&mut self) -> Status {
        self.mode = Mode::Terminated;
        Status::Ok
    }

    fn model_failure(&self, what: &str, e: ModelError) -> Status {
        let status = if e.fatal {
            Status::Fatal
        } else if e.retry {
            Status::Discard
        } else {
            Status::Error
        };
        self.fail(status, &format!("{what}: {}", e.message))
    }

    /// Brings outputs up to date with what was set (lazily, before any read); fails if that
    /// leaves a computed value non-finite.
    fn refresh(&mut self, function: &str) -> Result<(), Status> {
        if !self.dirty {
            return Ok(());
        }
        match self.mode {
            Mode::Instantiated => {}
            Mode::InitializationMode => {
                if let Err(e) = self.model.initialize(&mut self.values, &self.log) {
                    return Err(self.model_failure(function, e));
                }
            }
            _ => self.model.evaluate(&mut self.values),
        }
        self.dirty = false;
        self.check_finite(function)
    }

    /// The variable `vr` if it exists and has type `ty`; otherwise logs why and fails.
    fn lookup(
        &self,
        function: &str,
        vr: ValueRef,
        ty: VarType,
    ) -> Result<&'static Variable, Status> {
        let prepared: &'static Prepared = self.prepared;
        match prepared.variable(vr) {
            None => Err(self.fail(
                Status::Error,
                &format!("{function}: unknown value reference {vr}"),
            )),
            Some(v) if v.ty != ty => Err(self.fail(
                Status::Error,
                &format!(
                    "{function}: variable `{}` (vr {vr}) is {:?}, not {:?}",
                    v.name, v.ty, ty
                ),
            )),
            Some(v) => Ok(v),
        }
    }

    /// A variable already known to exist.
    fn prepared_variable(&self, vr: ValueRef) -> &'static Variable {
        let prepared: &'static Prepared = self.prepared;
        prepared.variable(vr).expect("looked up before")
    }

    /// Checks one value to be set; `x` is the value as a number for range checks (`None` for
    /// Booleans).
    fn check_set(&self, function: &str, v: &Variable, x: Option<f64>) -> Result<(), Status> {
        if let Some(why) = set_refusal(v, self.mode) {
            return Err(self.fail(
                Status::Error,
                &format!(
                    "{function}: cannot set `{}` in {}: {why}",
                    v.name,
                    self.mode.name()
                ),
            ));
        }
        if let Some(x) = x {
            if !x.is_finite() {
                return Err(self.fail(
                    Status::Error,
                    &format!("{function}: value {x} for `{}` is not finite", v.name),
                ));
            }
            let below = v.min.is_some_and(|m| x < m);
            let above = v.max.is_some_and(|m| x > m);
            if below || above {
                return Err(self.fail(
                    Status::Error,
                    &format!(
                        "{function}: value {x} for `{}` is outside [{}, {}]",
                        v.name,
                        v.min.map_or("-inf".into(), |m| m.to_string()),
                        v.max.map_or("inf".into(), |m| m.to_string()),
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Reads the values of `vrs` (of type `T`) and hands each to `store` with its slot of `out`
    /// (same length). A Float64 value that is not finite (an on-demand output whose arithmetic
    /// overflowed) fails the call with Error instead of reaching the importer with OK.
    pub fn get_as<T: Scalar, W>(
        &mut self,
        function: &str,
        vrs: &[ValueRef],
        out: &mut [W],
        store: impl Fn(&mut W, T),
    ) -> Status {
        let ty = T::TYPE;
        if let Err(s) = self.refresh(function) {
            return s;
        }
        let access = &self.prepared.access;
        if let Some(&vr) = vrs.iter().find(|&&vr| access.get(vr).ty != Some(ty)) {
            return match self.lookup(function, vr, ty) {
                Err(status) => status,
                // The access table and the lookup disagree: a bug, but refused all the same.
                Ok(_) => self.fail(
                    Status::Error,
                    &format!("{function}: value reference {vr} cannot be read"),
                ),
            };
        }
        self.model
            .complete_outputs(&mut self.values, Some(vrs), &self.log);
        for (o, &vr) in out.iter_mut().zip(vrs) {
            let x = T::read(&self.values, vr);
            if let Some(n) = x.as_number().filter(|n| !n.is_finite()) {
                let v = self.prepared_variable(vr);
                return self.non_finite(function, v, n);
            }
            store(o, x);
        }
        Status::Ok
    }

    /// Reads Float64 values (see [`Instance::get_as`]).
    pub fn get_f64(&mut self, function: &str, vrs: &[ValueRef], out: &mut [f64]) -> Status {
        self.get_as(function, vrs, out, |o, x| *o = x)
    }

    pub fn get_i32(&mut self, function: &str, vrs: &[ValueRef], out: &mut [i32]) -> Status {
        self.get_as(function, vrs, out, |o, x| *o = x)
    }

    pub fn get_bool(&mut self, function: &str, vrs: &[ValueRef], out: &mut [bool]) -> Status {
        self.get_as(function, vrs, out, |o, x| *o = x)
    }

    /// For types no model variable has (String, Binary, …): `n = 0` is OK, every listed value
    /// reference is refused with the reason.
    pub fn refuse_type(&self, function: &str, vrs: &[ValueRef], type_name: &str) -> Status {
        match vrs.first() {
            None => Status::Ok,
            Some(&vr) => match self.prepared.variable(vr) {
                None => self.fail(
                    Status::Error,
                    &format!("{function}: unknown value reference {vr}"),
                ),
                Some(v) => self.fail(
                    Status::Error,
                    &format!(
                        "{function}: variable `{}` (vr {vr}) is {:?}, not {type_name}",
                        v.name, v.ty
                    ),
                ),
            },
        }
    }

    /// Sets `vrs` to `vals` (same length) converted by `value`, of type `T`. Checks every value
    /// first and writes only if all pass: a refused call changes nothing.
    pub fn set_as<T: Scalar, C: Copy>(
        &mut self,
        function: &str,
        vrs: &[ValueRef],
        vals: &[C],
        value: impl Fn(C) -> T,
    ) -> Status {
        let ty = T::TYPE;
        let prepared: &'static Prepared = self.prepared;
        let mode = self.mode;
        let refused = vrs.iter().zip(vals).position(|(&vr, &x)| {
            !prepared
                .access
                .get(vr)
                .admits(ty, mode, value(x).as_number())
        });
        if let Some(k) = refused {
            return self.refuse_set(function, ty, vrs[k], value(vals[k]).as_number());
        }
        for (&vr, &x) in vrs.iter().zip(vals) {
            T::write(&mut self.values, vr, value(x));
            if matches!(mode, Mode::StepMode | Mode::EventMode)
                && prepared.access.get(vr).logged_in_step_mode
            {
                let name = self.prepared_variable(vr).name;
                self.log
                    .event(&format!("tunable parameter `{name}` changed"));
            }
        }
        if !vrs.is_empty() {
            self.dirty = true;
        }
        Status::Ok
    }

    /// Logs why setting `vr` to `x` is refused (the checks the access table stands for).
    #[cold]
    fn refuse_set(&self, function: &str, ty: VarType, vr: ValueRef, x: Option<f64>) -> Status {
        let checked = self
            .lookup(function, vr, ty)
            .and_then(|v| self.check_set(function, v, x));
        match checked {
            Err(status) => status,
            // The access table and the checks disagree: a bug, but refused all the same.
            Ok(()) => self.fail(
                Status::Error,
                &format!("{function}: value reference {vr} cannot be set now"),
            ),
        }
    }

    pub fn set_f64(&mut self, function: &str, vrs: &[ValueRef], vals: &[f64]) -> Status {
        self.set_as(function, vrs, vals, |x| x)
    }

    pub fn set_i32(&mut self, function: &str, vrs: &[ValueRef], vals: &[i32]) -> Status {
        self.set_as(function, vrs, vals, |x| x)
    }

    pub fn set_bool(&mut self, function: &str, vrs: &[ValueRef], vals: &[bool]) -> Status {
        self.set_as(function, vrs, vals, |x| x)
    }

    /// The first computed Float64 value (output, calculated parameter, local) that is not
    /// finite, with its variable.
    fn first_non_finite(&self) -> Option<(&'static Variable, f64)> {
        let prepared: &'static Prepared = self.prepared;
        // Fast path without a branch per value (this runs after every doStep): 0·x is ±0 for
        // every finite x and NaN for ±∞ and NaN, so the sum is 0 exactly when all are finite.
        let probe: f64 = prepared
            .computed_f64
            .iter()
            .map(|&vr| 0.0 * self.values.f64(vr))
            .sum();
        if probe == 0.0 {
            return None;
        }
        prepared
            .computed_f64
            .iter()
            .map(|&vr| (vr, self.values.f64(vr)))
            .find(|(_, x)| !x.is_finite())
            .map(|(vr, x)| (prepared.variable(vr).expect("from the table"), x))
    }

    /// The FFI invariant: a call that computed outputs returns OK or Warning only if every
    /// computed value is finite. Otherwise it fails with Error naming the variable and value:
    /// the model's arithmetic overflowed for finite inputs and parameters.
    fn check_finite(&self, function: &str) -> Result<(), Status> {
        match self.first_non_finite() {
            None => Ok(()),
            Some((v, x)) => Err(self.non_finite(function, v, x)),
        }
    }

    #[cold]
    fn non_finite(&self, function: &str, v: &Variable, x: f64) -> Status {
        self.fail(
            Status::Error,
            &format!(
                "{function}: `{}` = {x} at t = {} is not finite: the model's arithmetic \
                 overflowed for the current inputs and parameters; reset the instance or \
                 restore a saved state",
                v.name,
                self.values.time()
            ),
        )
    }

    /// Hands the model the `orders[k]`-th time derivative `vals[k]` of input `vrs[k]` for the
    /// next `doStep` (FMI 2 `fmi2SetRealInputDerivatives`). Checks every item first (a Float64
    /// input declaring that order, a finite value) and passes none if one fails.
    pub fn set_input_derivatives(
        &mut self,
        function: &str,
        vrs: &[ValueRef],
        orders: &[i32],
        vals: &[f64],
    ) -> Status {
        let prepared: &'static Prepared = self.prepared;
        for ((&vr, &order), &x) in vrs.iter().zip(orders).zip(vals) {
            let Some(v) = prepared.variable(vr) else {
                return self.fail(
                    Status::Error,
                    &format!("{function}: no variable has value reference {vr}"),
                );
            };
            let max = i32::from(v.input_derivative_order);
            if v.causality != Causality::Input || order < 1 || order > max {
                return self.fail(
                    Status::Error,
                    &format!(
                        "{function}: `{}` takes input derivatives of order 1..={max} only, \
                         not {order} (canInterpolateInputs covers the inputs that declare them)",
                        v.name
                    ),
                );
            }
            if !x.is_finite() {
                return self.fail(
                    Status::Error,
                    &format!("{function}: derivative {x} of `{}` is not finite", v.name),
                );
            }
        }
        for ((&vr, &order), &x) in vrs.iter().zip(orders).zip(vals) {
            if let Err(e) = self.model.set_input_derivative(&self.values, vr, order, x) {
                return self.model_failure(function, e);
            }
        }
        Status::Ok
    }

    /// The `orders[k]`-th time derivatives of the Float64 outputs `vrs[k]` at the current
    /// communication point into `out` (FMI 2 `fmi2GetRealOutputDerivatives`, FMI 3
    /// `fmi3GetOutputDerivatives`). Checks every item first (an output declaring that order,
    /// [`Variable::output_derivative_order`]); a derivative the model cannot give
    /// ([`Model::output_derivative`] `None`) fails with Error naming it.
    pub fn get_output_derivatives(
        &mut self,
        function: &str,
        vrs: &[ValueRef],
        orders: &[i32],
        out: &mut [f64],
    ) -> Status {
        if vrs.len() != out.len() {
            return self.fail(
                Status::Error,
                &format!(
                    "{function}: {} values for {} scalar value references",
                    out.len(),
                    vrs.len()
                ),
            );
        }
        let prepared: &'static Prepared = self.prepared;
        for (&vr, &order) in vrs.iter().zip(orders) {
            let Some(v) = prepared.variable(vr) else {
                return self.fail(
                    Status::Error,
                    &format!("{function}: no variable has value reference {vr}"),
                );
            };
            let max = i32::from(v.output_derivative_order);
            if v.causality != Causality::Output || order < 1 || order > max {
                return self.fail(
                    Status::Error,
                    &format!(
                        "{function}: `{}` provides output derivatives of order 1..={max} only, \
                         not {order} (maxOutputDerivativeOrder covers the outputs that declare them)",
                        v.name
                    ),
                );
            }
        }
        if let Err(s) = self.refresh(function) {
            return s;
        }
        self.model
            .complete_outputs(&mut self.values, Some(vrs), &self.log);
        for ((&vr, &order), o) in vrs.iter().zip(orders).zip(out.iter_mut()) {
            match self.model.output_derivative(&self.values, vr, order) {
                Some(x) if x.is_finite() => *o = x,
                other => {
                    let name = prepared.variable(vr).map_or("?", |v| v.name);
                    return self.fail(
                        Status::Error,
                        &format!(
                            "{function}: the model gives no derivative of order {order} of `{name}` \
                             now{}",
                            match other {
                                Some(x) => format!(" ({x} is not finite)"),
                                None => String::new(),
                            }
                        ),
                    );
                }
            }
        }
        Status::Ok
    }

    /// One communication step from `t` to `t + h`.
    pub fn do_step(&mut self, function: &str, t: f64, h: f64) -> Status {
        let now = self.values.time();
        if !(h > 0.0 && h.is_finite()) {
            return self.fail(
                Status::Error,
                &format!("{function}: communication step size {h} must be finite and > 0"),
            );
        }
        let tol = TIME_TOLERANCE * now.abs().max(h).max(1.0);
        if !t.is_finite() || (t - now).abs() > tol {
            return self.fail(
                Status::Error,
                &format!(
                    "{function}: currentCommunicationPoint {t} differs from the FMU's time {now}"
                ),
            );
        }
        let end = t + h;
        if let Some(stop) = self.stop_time {
            if end > stop + TIME_TOLERANCE * stop.abs().max(1.0) {
                return self.fail(
                    Status::Error,
                    &format!("{function}: step to {end} would pass the stop time {stop}"),
                );
            }
        }
        if let Err(e) = self.model.step(&mut self.values, t, h, &self.log) {
            return self.model_failure(function, e);
        }
        self.values.set_time(end);
        self.dirty = false;
        match self.check_finite(function) {
            Ok(()) => Status::Ok,
            Err(s) => s,
        }
    }

    /// Directional (`adjoint == false`) or adjoint derivative from the model's partials:
    /// `out[i] = Σ_j ∂unknown_i/∂known_j · seed_j`, or `out[j] = Σ_i seed_i · ∂unknown_i/∂known_j`.
    pub fn derivative(
        &mut self,
        function: &str,
        unknowns: &[ValueRef],
        knowns: &[ValueRef],
        seed: &[f64],
        out: &mut [f64],
        adjoint: bool,
    ) -> Status {
        if let Err(s) = self.refresh(function) {
            return s;
        }
        // Model Exchange adds the state derivatives as unknowns and the states as knowns (the
        // Jacobian an implicit integrator asks for).
        let states = self
            .prepared()
            .info()
            .model_exchange
            .map_or(&[][..], |me| me.continuous_states);
        for &u in unknowns {
            let v = match self.lookup(function, u, VarType::Float64) {
                Ok(v) => v,
                Err(s) => return s,
            };
            let derivative = states.iter().any(|s| s.derivative == u);
            if !(derivative
                || matches!(
                    v.causality,
                    Causality::Output | Causality::CalculatedParameter
                ))
            {
                return self.fail(
                    Status::Error,
                    &format!(
                        "{function}: unknown `{}` is not an output or state derivative",
                        v.name
                    ),
                );
            }
        }
        for &k in knowns {
            let v = match self.lookup(function, k, VarType::Float64) {
                Ok(v) => v,
                Err(s) => return s,
            };
            let state = states.iter().any(|s| s.state == k);
            if !(state || matches!(v.causality, Causality::Input | Causality::Parameter)) {
                return self.fail(
                    Status::Error,
                    &format!(
                        "{function}: known `{}` is not an input, parameter or continuous state",
                        v.name
                    ),
                );
            }
        }
        if let Some(x) = seed.iter().find(|x| !x.is_finite()) {
            return self.fail(
                Status::Error,
                &format!("{function}: seed {x} is not finite"),
            );
        }
        // The partials of on-demand outputs read those outputs.
        self.model
            .complete_outputs(&mut self.values, Some(unknowns), &self.log);
        out.iter_mut().for_each(|o| *o = 0.0);
        for (i, &u) in unknowns.iter().enumerate() {
            for (j, &k) in knowns.iter().enumerate() {
                let Some(p) = self.model.partial_derivative(&self.values, u, k) else {
                    let (un, kn) = (
                        self.prepared_variable(u).name,
                        self.prepared_variable(k).name,
                    );
                    return self.fail(
                        Status::Error,
                        &format!("{function}: the model provides no ∂{un}/∂{kn}"),
                    );
                };
                if adjoint {
                    out[j] += seed[i] * p;
                } else {
                    out[i] += p * seed[j];
                }
            }
        }
        if let Some(x) = out.iter().find(|x| !x.is_finite()) {
            return self.fail(
                Status::Error,
                &format!(
                    "{function}: a derivative is {x}: the partials overflow for these seeds at \
                     the current point"
                ),
            );
        }
        Status::Ok
    }

    /// Serializes the whole instance (mode, experiment, values, model state) in the versioned
    /// format of [`super::state`].
    pub fn save(&mut self, function: &str) -> Result<Vec<u8>, Status> {
        self.refresh(function)?;
        self.model
            .complete_outputs(&mut self.values, None, &self.log);
        self.check_finite(function)?;
        let mut w = state::framed_writer();
        let token = self.token();
        w.u16(token.len() as u16);
        w.bytes.extend_from_slice(token.as_bytes());
        w.u8(self.mode.bit());
        w.f64(self.start_time);
        w.bool(self.stop_time.is_some());
        w.f64(self.stop_time.unwrap_or(0.0));
        self.values.write(&mut w.bytes);
        let mut model = Writer::default();
        self.model.save_state(&mut model);
        w.bytes(&model.bytes);
        Ok(state::frame(w))
    }

    /// The GUID / token of the interface this instance was created for (state compatibility key).
    fn token(&self) -> &'static str {
        // Both versions share the model; the FMI 3 token identifies the interface for both.
        let p: &'static Prepared = self.prepared;
        &p.fmi3.token
    }

    /// Restores what [`Instance::save`] wrote; on failure nothing changes.
    pub fn restore(&mut self, bytes: &[u8]) -> Result<(), String> {
        let parsed = self.parse_state(bytes)?;
        let (mode, start, stop, values, model) = parsed;
        self.mode = mode;
        self.start_time = start;
        self.stop_time = stop;
        self.values = values;
        self.model = model;
        self.dirty = false;
        Ok(())
    }

    /// Checks that `bytes` is a complete state of this interface.
    pub fn validate_state(&self, bytes: &[u8]) -> Result<(), String> {
        self.parse_state(bytes).map(|_| ())
    }

    #[allow(clippy::type_complexity)]
    fn parse_state(
        &self,
        bytes: &[u8],
    ) -> Result<(Mode, f64, Option<f64>, Values, Box<dyn Model>), String> {
        let mut r = Reader::new(state::unframe(bytes)?);
        let n = r.u16()? as usize;
        let mut token = vec![0u8; n];
        for b in &mut token {
            *b = r.u8()?;
        }
        if token != self.token().as_bytes() {
            return Err(format!(
                "FMU state belongs to another model or another version of its variable table \
                 (state token `{}`, this model's `{}`; states of the FMI 2 and FMI 3 FMU of one \
                 model are interchangeable)",
                String::from_utf8_lossy(&token),
                self.token()
            ));
        }
        let mode = Mode::from_byte(r.u8()?).ok_or("invalid mode in FMU state")?;
        let foreign = match mode {
            Mode::StepMode => self.interface != Interface::CoSimulation,
            Mode::EventMode | Mode::ContinuousTimeMode => {
                self.interface != Interface::ModelExchange
            }
            _ => false,
        };
        if foreign {
            return Err(format!(
                "FMU state was saved in {} by an instance of the other interface (this one is {:?})",
                mode.name(),
                self.interface
            ));
        }
        let start = r.f64()?;
        let has_stop = r.bool()?;
        let stop = r.f64()?;
        if !start.is_finite() || (has_stop && (stop.is_nan() || stop < start)) {
            return Err(format!(
                "FMU state holds an invalid experiment (start time {start}, stop time {stop})"
            ));
        }
        let mut values = self.prepared.start_values.clone();
        values.read(&mut r)?;
        self.check_restored_values(&values)?;
        let model_bytes = r.bytes()?;
        r.finish()?;
        let mut model = (self.prepared.entry.create)(&self.ctx).map_err(|e| e.to_string())?;
        let mut mr = Reader::new(model_bytes);
        model.load_state(&mut mr)?;
        mr.finish()?;
        Ok((mode, start, has_stop.then_some(stop), values, model))
    }

    /// Every value of a state must be one a set could have made or a call could have returned
    /// OK with: finite, and for inputs and parameters inside their bounds.
    fn check_restored_values(&self, values: &Values) -> Result<(), String> {
        for v in &self.prepared.variables {
            let x = match v.ty {
                VarType::Float64 => values.f64(v.vr),
                VarType::Int32 => f64::from(values.i32(v.vr)),
                VarType::Boolean => continue,
            };
            let bounded = matches!(v.causality, Causality::Input | Causality::Parameter);
            let outside = bounded && (v.min.is_some_and(|m| x < m) || v.max.is_some_and(|m| x > m));
            if !x.is_finite() || outside {
                return Err(format!(
                    "FMU state holds the invalid value {x} for `{}`",
                    v.name
                ));
            }
        }
        Ok(())
    }

    /// Keeps a saved state (the bytes of [`Instance::save`]) under a new handle; `None` when no
    /// handle is left.
    pub(crate) fn adopt_state(&mut self, bytes: Vec<u8>) -> Option<Handle> {
        let handle = Handle::fresh()?;
        self.states.push((handle, bytes));
        Some(handle)
    }

    /// The saved state `handle`, if this instance handed it out and it is not freed.
    pub(crate) fn state(&self, handle: Handle) -> Option<&Vec<u8>> {
        self.states
            .iter()
            .find(|(h, _)| *h == handle)
            .map(|(_, bytes)| bytes)
    }

    /// The saved state `handle`, to overwrite.
    pub(crate) fn state_mut(&mut self, handle: Handle) -> Option<&mut Vec<u8>> {
        self.states
            .iter_mut()
            .find(|(h, _)| *h == handle)
            .map(|(_, bytes)| bytes)
    }

    /// Frees the saved state `handle`; false if it is not one of this instance's.
    pub(crate) fn free_state(&mut self, handle: Handle) -> bool {
        match self.states.iter().position(|(h, _)| *h == handle) {
            Some(i) => {
                self.states.swap_remove(i);
                true
            }
            None => false,
        }
    }
}

//! Model Exchange on an [`Instance`]: time, continuous states and their derivatives, event
//! indicators and the event iteration (FMI 2.0 §3.2, FMI 3.0 §3.2). The tables guard the
//! modes; each call here also refuses a Co-Simulation instance, and checks every array length
//! against the model's declaration ([`ModelExchange`]). The states, derivatives and
//! indicators are variables of the table, read and written in the value store.

use super::{Instance, Interface, Mode};
use crate::model::{EventUpdate, ModelExchange};
use crate::status::Status;

impl Instance {
    /// The model's Model Exchange declaration, or the Error that this instance is a
    /// Co-Simulation one.
    fn model_exchange(&self, function: &str) -> Result<&'static ModelExchange, Status> {
        let declared = self.prepared.info().model_exchange.as_ref();
        match (self.interface, declared) {
            (Interface::ModelExchange, Some(me)) => Ok(me),
            _ => Err(self.fail(
                Status::Error,
                &format!(
                    "{function}: a Model Exchange function, but this instance was instantiated \
                     for Co-Simulation"
                ),
            )),
        }
    }

    /// Checks that an array argument has the declared length.
    fn declared_length(
        &self,
        function: &str,
        what: &str,
        passed: usize,
        declared: usize,
    ) -> Result<(), Status> {
        if passed == declared {
            Ok(())
        } else {
            Err(self.fail(
                Status::Error,
                &format!("{function}: {passed} {what} passed, the model has {declared}"),
            ))
        }
    }

    /// Number of continuous states (0 for a Co-Simulation instance, whose states are internal).
    pub fn number_of_continuous_states(&self) -> usize {
        match (self.interface, &self.prepared.info().model_exchange) {
            (Interface::ModelExchange, Some(me)) => me.continuous_states.len(),
            _ => 0,
        }
    }

    /// Number of event indicators (0 for a Co-Simulation instance).
    pub fn number_of_event_indicators(&self) -> usize {
        match (self.interface, &self.prepared.info().model_exchange) {
            (Interface::ModelExchange, Some(me)) => me.event_indicators.len(),
            _ => 0,
        }
    }

    /// `setTime`: the independent variable; every output is stale until the next read.
    pub fn set_time(&mut self, function: &str, time: f64) -> Status {
        if let Err(s) = self.model_exchange(function) {
            return s;
        }
        if !time.is_finite() {
            return self.fail(
                Status::Error,
                &format!("{function}: time {time} is not finite"),
            );
        }
        self.values.set_time(time);
        self.dirty = true;
        Status::Ok
    }

    /// `setContinuousStates`: writes the state variables (all finite, or none is written).
    pub fn set_continuous_states(&mut self, function: &str, x: &[f64]) -> Status {
        let me = match self.model_exchange(function) {
            Ok(me) => me,
            Err(s) => return s,
        };
        let n = me.continuous_states.len();
        if let Err(s) = self.declared_length(function, "states", x.len(), n) {
            return s;
        }
        if let Some((k, v)) = x.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return self.fail(
                Status::Error,
                &format!("{function}: state {k} = {v} is not finite"),
            );
        }
        for (s, &v) in me.continuous_states.iter().zip(x) {
            self.values.set_f64(s.state, v);
        }
        if !x.is_empty() {
            self.dirty = true;
        }
        Status::Ok
    }

    /// Reads the variables `vrs` (brought up to date first) into `out`, of the declared length.
    fn read_declared(
        &mut self,
        function: &str,
        what: &str,
        vrs: impl ExactSizeIterator<Item = u32>,
        out: &mut [f64],
    ) -> Status {
        if let Err(s) = self.declared_length(function, what, out.len(), vrs.len()) {
            return s;
        }
        if let Err(s) = self.refresh(function) {
            return s;
        }
        for (o, vr) in out.iter_mut().zip(vrs) {
            *o = self.values.f64(vr);
        }
        Status::Ok
    }

    /// `getContinuousStates`.
    pub fn get_continuous_states(&mut self, function: &str, out: &mut [f64]) -> Status {
        match self.model_exchange(function) {
            Ok(me) => {
                let vrs = me.continuous_states.iter().map(|s| s.state);
                self.read_declared(function, "states", vrs, out)
            }
            Err(s) => s,
        }
    }

    /// `getDerivatives` / `getContinuousStateDerivatives`: ẋ at the current time, states and
    /// inputs.
    pub fn get_derivatives(&mut self, function: &str, out: &mut [f64]) -> Status {
        match self.model_exchange(function) {
            Ok(me) => {
                let vrs = me.continuous_states.iter().map(|s| s.derivative);
                self.read_declared(function, "derivatives", vrs, out)
            }
            Err(s) => s,
        }
    }

    /// `getEventIndicators`.
    pub fn get_event_indicators(&mut self, function: &str, out: &mut [f64]) -> Status {
        match self.model_exchange(function) {
            Ok(me) => {
                let vrs = me.event_indicators.iter().copied();
                self.read_declared(function, "event indicators", vrs, out)
            }
            Err(s) => s,
        }
    }

    /// `getNominalsOfContinuousStates`: the declared nominals (they never change).
    pub fn get_nominals(&mut self, function: &str, out: &mut [f64]) -> Status {
        let me = match self.model_exchange(function) {
            Ok(me) => me,
            Err(s) => return s,
        };
        let n = me.continuous_states.len();
        if let Err(s) = self.declared_length(function, "nominals", out.len(), n) {
            return s;
        }
        for (o, s) in out.iter_mut().zip(me.continuous_states) {
            *o = s.nominal;
        }
        Status::Ok
    }

    /// `enterEventMode`.
    pub fn enter_event_mode(&mut self, function: &str) -> Status {
        if let Err(s) = self.model_exchange(function) {
            return s;
        }
        self.mode = Mode::EventMode;
        Status::Ok
    }

    /// `enterContinuousTimeMode`.
    pub fn enter_continuous_time_mode(&mut self, function: &str) -> Status {
        if let Err(s) = self.model_exchange(function) {
            return s;
        }
        self.mode = Mode::ContinuousTimeMode;
        Status::Ok
    }

    /// `newDiscreteStates` / `updateDiscreteStates`: one event iteration of the model at the
    /// current time. A next event time that is not after the current time would stall the
    /// importer, so it fails the call.
    pub fn update_discrete_states(&mut self, function: &str) -> Result<EventUpdate, Status> {
        self.model_exchange(function)?;
        // Inputs set in Event Mode are part of this iteration.
        self.refresh(function)?;
        let update = self
            .model
            .update_discrete_states(&mut self.values, &self.log)
            .map_err(|e| self.model_failure(function, e))?;
        self.dirty = false;
        self.check_finite(function)?;
        let now = self.values.time();
        if let Some(next) = update.next_event_time {
            if !(next > now && next.is_finite()) {
                return Err(self.fail(
                    Status::Error,
                    &format!(
                        "{function}: the model announced the next time event at {next}, not \
                         after the current time {now}"
                    ),
                ));
            }
        }
        if update.terminate_simulation {
            self.log
                .event(&format!("the model asks to terminate at t = {now}"));
        }
        Ok(update)
    }

    /// `completedIntegratorStep`: outputs are brought up to date at the accepted step, then
    /// the model is told; returns whether it wants Event Mode.
    pub fn completed_integrator_step(&mut self, function: &str) -> Result<bool, Status> {
        self.model_exchange(function)?;
        self.refresh(function)?;
        let event = self
            .model
            .completed_integrator_step(&mut self.values, &self.log)
            .map_err(|e| self.model_failure(function, e))?;
        self.check_finite(function)?;
        Ok(event)
    }
}

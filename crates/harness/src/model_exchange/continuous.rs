//! Continuous-Time Mode: the instance as the [`Ode`] the solvers integrate, the checks after
//! every accepted step (`CompletedIntegratorStep`, event-indicator signs) and the location of a
//! state event by bisection on the step.

use super::solver::{Ode, Solver};
use super::Statistics;
use crate::error::{HarnessError, Result};
use crate::instance::FmuInstance;

/// How an integration toward a target time ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum End {
    /// The target time was reached without an event.
    Reached,
    /// An event indicator changed its sign during the last step.
    StateEvent,
    /// `CompletedIntegratorStep` asked for Event Mode.
    StepEvent,
    /// `CompletedIntegratorStep` asked to end the simulation.
    Terminate,
}

/// The last accepted point, from which the next step (and a bisection) starts.
struct Point {
    t: f64,
    x: Vec<f64>,
    /// The event indicators there.
    z: Vec<f64>,
}

/// A Model Exchange instance in Continuous-Time Mode with its state vector.
pub(super) struct Model<'a> {
    pub instance: &'a mut FmuInstance,
    /// The continuous states at [`Self::t`].
    pub x: Vec<f64>,
    pub t: f64,
    nominals: Vec<f64>,
    last: Point,
    /// The indicators at the end of the current step (before it is accepted).
    z_new: Vec<f64>,
    /// What the FMU was last given: time and states (the calls are skipped when unchanged).
    given: Option<(f64, Vec<f64>)>,
    end: End,
    /// During bisection: steps are not checked (only the integrated state is used).
    locating: bool,
    pub statistics: Statistics,
    max_steps: u64,
}

/// Whether indicator `new` lies in another domain (z > 0 or z ≤ 0) than `old`.
fn crossed(old: &[f64], new: &[f64]) -> bool {
    old.iter().zip(new).any(|(a, b)| (*a > 0.0) != (*b > 0.0))
}

impl<'a> Model<'a> {
    /// After initialization (in Event Mode): `nx` states, `nz` indicators, at most
    /// `max_steps` integrator steps in all.
    pub fn new(
        instance: &'a mut FmuInstance,
        t: f64,
        nx: usize,
        nz: usize,
        max_steps: u64,
    ) -> Self {
        Self {
            instance,
            x: vec![0.0; nx],
            t,
            nominals: vec![1.0; nx],
            last: Point {
                t,
                x: vec![0.0; nx],
                z: vec![0.0; nz],
            },
            z_new: vec![0.0; nz],
            given: None,
            end: End::Reached,
            locating: false,
            statistics: Statistics::default(),
            max_steps,
        }
    }

    /// After an event (now in Continuous-Time Mode): reads the states if they changed (or
    /// `all`), the nominals if they changed (or `all`), and always the indicators.
    pub fn restart(&mut self, states: bool, nominals: bool) -> Result<()> {
        if !self.x.is_empty() {
            if states {
                self.instance.get_continuous_states(&mut self.x)?;
                self.check_finite("states", self.t)?;
            }
            if nominals {
                self.instance
                    .get_nominals_of_continuous_states(&mut self.nominals)?;
            }
        }
        self.given = Some((self.t, self.x.clone()));
        if !self.last.z.is_empty() {
            self.instance.get_event_indicators(&mut self.last.z)?;
        }
        self.last.t = self.t;
        self.last.x.clone_from(&self.x);
        Ok(())
    }

    fn check_finite(&self, what: &str, t: f64) -> Result<()> {
        if self.x.iter().all(|v| v.is_finite()) {
            Ok(())
        } else {
            Err(HarnessError::ModelExchange {
                time: t,
                message: format!("the FMU's continuous {what} are not finite: {:?}", self.x),
            })
        }
    }

    /// Gives the FMU time `t` and states `x`, unless it has them already.
    fn give(&mut self, t: f64, x: &[f64]) -> Result<()> {
        let (time_known, states_known) = match &self.given {
            Some((tg, xg)) => (*tg == t, xg.as_slice() == x),
            None => (false, false),
        };
        if !time_known {
            self.instance.set_time(t)?;
        }
        if !states_known && !x.is_empty() {
            self.instance.set_continuous_states(x)?;
        }
        match &mut self.given {
            Some((tg, xg)) => {
                *tg = t;
                xg.clear();
                xg.extend_from_slice(x);
            }
            None => self.given = Some((t, x.to_vec())),
        }
        Ok(())
    }

    /// Integrates from [`Self::t`] toward `target`: stops at the target, at a step event, a
    /// termination request or a state event (located to `tolerance` [s] by bisection; the
    /// states are then those just after the crossing). The instance is left at the end point.
    pub fn advance(&mut self, solver: &mut dyn Solver, target: f64, tolerance: f64) -> Result<End> {
        if target <= self.t {
            return Ok(End::Reached);
        }
        self.end = End::Reached;
        let mut x = std::mem::take(&mut self.x);
        let t = self.t;
        let outcome = solver.integrate(self, t, &mut x, target);
        self.x = x;
        let reached = outcome?;
        self.t = reached;
        if self.end == End::StateEvent {
            self.locate(solver, tolerance)?;
        }
        self.give(self.t, &self.x.clone())?;
        Ok(self.end)
    }

    /// Bisection of the step from the last accepted point to (`self.t`, `self.x`), where an
    /// indicator changed its domain: halves the bracket until it is at most `tolerance` long
    /// (the solver re-integrating from its left end), and ends at its right end.
    fn locate(&mut self, solver: &mut dyn Solver, tolerance: f64) -> Result<()> {
        let (mut a, mut xa, mut za) = (self.last.t, self.last.x.clone(), self.last.z.clone());
        let (mut b, mut xb) = (self.t, self.x.clone());
        let mut z = vec![0.0; za.len()];
        self.locating = true;
        // 2^-200 of any step is below every tolerance: the bound is never what ends it.
        for _ in 0..200 {
            if b - a <= tolerance {
                break;
            }
            let m = 0.5 * (a + b);
            if m <= a || m >= b {
                break;
            }
            let mut xm = xa.clone();
            let outcome = solver.integrate(self, a, &mut xm, m);
            if let Err(e) = outcome {
                self.locating = false;
                return Err(e);
            }
            self.give(m, &xm)?;
            self.instance.get_event_indicators(&mut z)?;
            if crossed(&za, &z) {
                (b, xb) = (m, xm);
            } else {
                (a, xa) = (m, xm);
                za.clone_from(&z);
            }
        }
        self.locating = false;
        (self.t, self.x) = (b, xb);
        Ok(())
    }

    fn count_step(&mut self, t: f64) -> Result<()> {
        self.statistics.steps += 1;
        if self.statistics.steps > self.max_steps {
            return Err(HarnessError::ModelExchange {
                time: t,
                message: format!(
                    "more than {} integrator steps (raise the limit, or the step)",
                    self.max_steps
                ),
            });
        }
        Ok(())
    }
}

impl Ode for Model<'_> {
    fn derivatives(&mut self, t: f64, x: &[f64], dx: &mut [f64]) -> Result<()> {
        self.give(t, x)?;
        self.instance.get_derivatives(dx)
    }

    fn accepted(&mut self, t: f64, x: &[f64]) -> Result<bool> {
        self.count_step(t)?;
        if self.locating {
            return Ok(false);
        }
        self.give(t, x)?;
        let step = self.instance.completed_integrator_step(true)?;
        if !self.z_new.is_empty() {
            self.instance.get_event_indicators(&mut self.z_new)?;
            if crossed(&self.last.z, &self.z_new) {
                // `last` stays the step's start: the bisection's bracket.
                self.end = End::StateEvent;
                return Ok(true);
            }
            std::mem::swap(&mut self.last.z, &mut self.z_new);
        }
        self.last.t = t;
        self.last.x.clear();
        self.last.x.extend_from_slice(x);
        if step.terminate_simulation {
            self.end = End::Terminate;
            return Ok(true);
        }
        if step.enter_event_mode {
            self.end = End::StepEvent;
            return Ok(true);
        }
        Ok(false)
    }

    fn nominals(&self) -> &[f64] {
        &self.nominals
    }
}

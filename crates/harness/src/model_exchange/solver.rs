//! The integrators of the Model Exchange loop: explicit Euler with a fixed step and Dormand–Prince
//! 5(4) with step-size control (the `ode_solvers` crate). Both integrate an [`Ode`] from one
//! time to another and hand every accepted step to it, which may stop the integration there
//! (an event); the loop restarts them after every event.

use std::cell::{Cell, RefCell};

use ode_solvers::{DVector, Dopri5 as Dp5, OutputType, System};

use crate::error::{HarnessError, Result};

/// Which integrator `prrr simulate --interface me` uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SolverKind {
    /// Explicit Euler, fixed step (the last one before a stop shortened).
    Euler,
    /// Dormand–Prince 5(4), relative tolerance `rtol`, absolute `rtol` × each state's nominal.
    #[default]
    Dopri5,
}

impl SolverKind {
    pub fn name(self) -> &'static str {
        match self {
            SolverKind::Euler => "euler",
            SolverKind::Dopri5 => "dopri5",
        }
    }
}

impl std::str::FromStr for SolverKind {
    type Err = String;
    fn from_str(text: &str) -> std::result::Result<Self, String> {
        match text {
            "euler" => Ok(SolverKind::Euler),
            "dopri5" => Ok(SolverKind::Dopri5),
            other => Err(format!("unknown solver {other:?} (euler or dopri5)")),
        }
    }
}

/// The system the solvers integrate: ẋ = f(t, x), with a look at every accepted step.
pub(super) trait Ode {
    /// `dx` = f(t, x).
    fn derivatives(&mut self, t: f64, x: &[f64], dx: &mut [f64]) -> Result<()>;
    /// After each accepted step, ending at (t, x): `true` stops the integration there.
    fn accepted(&mut self, t: f64, x: &[f64]) -> Result<bool>;
    /// The states' nominal magnitudes (the scale of the absolute tolerance).
    fn nominals(&self) -> &[f64];
}

/// One integrator.
pub(super) trait Solver {
    /// Integrates `x` from `t0` to `t1` (> `t0`), or to the end of the step after which
    /// [`Ode::accepted`] said stop; returns the time reached, `x` holds the state there.
    fn integrate(&mut self, ode: &mut dyn Ode, t0: f64, x: &mut [f64], t1: f64) -> Result<f64>;
}

/// The solver of `kind`: Euler with step `step`; Dopri5 with `rtol` and at most `step` per step.
pub(super) fn solver(kind: SolverKind, step: Option<f64>, rtol: f64) -> Box<dyn Solver> {
    match kind {
        SolverKind::Euler => Box::new(Euler {
            h: step.unwrap_or(f64::INFINITY),
            dx: Vec::new(),
        }),
        SolverKind::Dopri5 => Box::new(Dopri5 { rtol, h_max: step }),
    }
}

/// Explicit Euler: x(t + h) = x(t) + h·f(t, x), steps `t0 + k·h` (computed from k), the last
/// one ending at `t1`.
pub(super) struct Euler {
    pub h: f64,
    dx: Vec<f64>,
}

impl Solver for Euler {
    fn integrate(&mut self, ode: &mut dyn Ode, t0: f64, x: &mut [f64], t1: f64) -> Result<f64> {
        // A step that would end within 1e-9·h of t1 ends on it (no sliver step).
        let steps = ((t1 - t0) / self.h - 1e-9).ceil().max(1.0);
        self.dx.resize(x.len(), 0.0);
        let mut previous = t0;
        let mut k = 1.0;
        while k <= steps {
            let t = if k == steps { t1 } else { t0 + k * self.h };
            ode.derivatives(previous, x, &mut self.dx)?;
            for (xi, di) in x.iter_mut().zip(&self.dx) {
                *xi += (t - previous) * di;
            }
            if ode.accepted(t, x)? {
                return Ok(t);
            }
            previous = t;
            k += 1.0;
        }
        Ok(t1)
    }
}

/// Dormand–Prince 5(4) of `ode_solvers` on the states divided by their nominals, so that one
/// absolute tolerance (`rtol`) is `rtol` × nominal for each state.
pub(super) struct Dopri5 {
    pub rtol: f64,
    pub h_max: Option<f64>,
}

/// The [`Ode`] as `ode_solvers` sees it: scaled states, errors kept until the solver returns
/// (its callbacks cannot fail), the last accepted time (both outside: the solver owns this).
struct Scaled<'a> {
    ode: RefCell<&'a mut dyn Ode>,
    nominals: &'a [f64],
    buffers: RefCell<(Vec<f64>, Vec<f64>)>,
    error: &'a RefCell<Option<HarnessError>>,
    t1: f64,
    tolerance: f64,
    reached: &'a Cell<f64>,
}

impl Scaled<'_> {
    fn fail(&self, error: HarnessError) {
        self.error.borrow_mut().get_or_insert(error);
    }
}

impl System<f64, DVector<f64>> for Scaled<'_> {
    fn system(&self, t: f64, y: &DVector<f64>, dy: &mut DVector<f64>) {
        dy.fill(0.0);
        if self.error.borrow().is_some() {
            return;
        }
        let mut buffers = self.buffers.borrow_mut();
        let (x, dx) = &mut *buffers;
        for ((xi, yi), n) in x.iter_mut().zip(y.iter()).zip(self.nominals) {
            *xi = yi * n;
        }
        let result = self.ode.borrow_mut().derivatives(t, x, dx);
        match result {
            Ok(()) if dx.iter().all(|d| d.is_finite()) => {
                for ((di, dxi), n) in dy.iter_mut().zip(dx.iter()).zip(self.nominals) {
                    *di = dxi / n;
                }
            }
            Ok(()) => self.fail(HarnessError::ModelExchange {
                time: t,
                message: format!("the FMU returned non-finite derivatives {dx:?}"),
            }),
            Err(e) => self.fail(e),
        }
    }

    fn solout(&mut self, t: f64, y: &DVector<f64>, _dy: &DVector<f64>) -> bool {
        if self.error.borrow().is_some() {
            return true;
        }
        // The solver's last step ends at t0 + Σh, within rounding of t1: on t1 exactly.
        let t = if (self.t1 - t).abs() <= self.tolerance {
            self.t1
        } else {
            t
        };
        let mut buffers = self.buffers.borrow_mut();
        let x = &mut buffers.0;
        for ((xi, yi), n) in x.iter_mut().zip(y.iter()).zip(self.nominals) {
            *xi = yi * n;
        }
        let result = self.ode.borrow_mut().accepted(t, x);
        match result {
            Ok(stop) => {
                self.reached.set(t);
                stop
            }
            Err(e) => {
                self.fail(e);
                true
            }
        }
    }
}

impl Solver for Dopri5 {
    fn integrate(&mut self, ode: &mut dyn Ode, t0: f64, x: &mut [f64], t1: f64) -> Result<f64> {
        let span = t1 - t0;
        // Nothing to integrate, or an interval below the solver's step-size floor (a few
        // hundred ulp of t): Euler steps, exact enough there and never refused.
        if x.is_empty() || span <= 1e3 * f64::EPSILON * t0.abs().max(t1.abs()) {
            let h = self.h_max.unwrap_or(span);
            let mut euler = Euler { h, dx: Vec::new() };
            return euler.integrate(ode, t0, x, t1);
        }
        let nominals: Vec<f64> = ode
            .nominals()
            .iter()
            .map(|&n| if n.is_finite() && n > 0.0 { n } else { 1.0 })
            .collect();
        let y = DVector::from_iterator(x.len(), x.iter().zip(&nominals).map(|(x, n)| x / n));
        let n = x.len();
        let (error, reached) = (RefCell::new(None), Cell::new(t0));
        let system = Scaled {
            ode: RefCell::new(ode),
            nominals: &nominals,
            buffers: RefCell::new((vec![0.0; n], vec![0.0; n])),
            error: &error,
            t1,
            tolerance: 1e-9 * span,
            reached: &reached,
        };
        let h_max = self.h_max.map_or(span, |h| h.min(span));
        let mut stepper = Dp5::from_param(
            system,
            t0,
            t1,
            span,
            y,
            self.rtol,
            self.rtol,
            0.9,
            0.04,
            0.2,
            10.0,
            h_max,
            0.0,
            // Steps per interval (rejected ones too); the loop bounds the total.
            1_000_000,
            // No stiffness test: a stiff stretch is slow, not wrong.
            u32::MAX,
            OutputType::Sparse,
        );
        let outcome = stepper.integrate();
        let end = stepper.y_out().last().cloned();
        drop(stepper);
        let reached = reached.get();
        if let Some(e) = error.into_inner() {
            return Err(e);
        }
        if let Err(e) = outcome {
            return Err(HarnessError::ModelExchange {
                time: reached,
                message: format!("dopri5: {e}"),
            });
        }
        if let Some(end) = end {
            for ((xi, yi), n) in x.iter_mut().zip(end.iter()).zip(&nominals) {
                *xi = yi * n;
            }
        }
        Ok(reached)
    }
}

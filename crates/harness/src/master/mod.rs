//! The co-simulation master: runs a [`System`] of FMUs with a fixed communication step `h`.
//!
//! # Sequence
//! **Initialization** — every component is instantiated (one unpacked copy per distinct `.fmu`,
//! kept in a [`FmuCache`] that later runs reuse),
//! its parameter values are set, then `setupExperiment` and `enterInitializationMode`. Inside
//! initialization mode the connections are transferred until no input changes (at most once per
//! component, as libcosim does), so that every FMU leaves initialization with consistent inputs;
//! then `exitInitializationMode`, one more transfer, and the first row is recorded at `t_0`.
//!
//! **One communication step** `t_k → t_{k+1} = t_0 + (k+1)·h`:
//! - [`Coupling::Jacobi`]: every component does `doStep(t_k, h)` with the inputs of the last
//!   transfer (the outputs at `t_k`); the steps are independent of one another.
//! - [`Coupling::GaussSeidel`]: components step one after another in the system's order; just
//!   before its step a component's inputs are refreshed from the current outputs of its sources —
//!   at `t_{k+1}` for the components already stepped, at `t_k` for the others.
//!
//! Both then transfer every connection once more (all outputs read before any input is set), and
//! the row at `t_{k+1}` is recorded after that transfer: an output with direct feedthrough (the
//! manipulator's `dev_*` from `theta*_meas`) is recorded with the inputs of the same instant.
//! An input is set only when its value changed, so an unchanged input costs no re-evaluation.
//! Each component's connected outputs are read with one `get` (module `exchange`).
//!
//! **Input derivatives** — from the transfer after `exitInitializationMode` on, a connection
//! between FMI 2 FMUs that declare them ([`run::derivative_order`]) also reads the source's
//! output derivatives with its outputs and sets them on the target with
//! `fmi2SetRealInputDerivatives` at every application (they hold for the next `doStep` only),
//! so the target interpolates the input inside the step instead of holding it;
//! [`MasterOptions::no_input_derivatives`] turns this off.
//!
//! **Threads** — with [`Coupling::Jacobi`] and [`MasterOptions::threads`] > 1 the components
//! are stepped by several threads after the first steps ([`parallel`]): the same calls reach
//! every instance in the same order, so the results are bit-identical to one thread.
//!
//! # What this means for the manipulator and its drives
//! In trajectory mode the manipulator's setpoints (`theta1..3`, `delta`, the rates) are functions
//! of time alone, and its measured-joint inputs affect only its forward-kinematics outputs. So
//! with the manipulator first in the order, Gauss–Seidel hands each drive the setpoint of the
//! *end* of the step, `r(t_{k+1})`, while Jacobi holds `r(t_k)` over the step (a zero-order hold,
//! as a sampled servo controller sees it; with input derivatives the drives extrapolate
//! `r(t_k) + ṙ·τ + r̈·τ²/2` inside the step). The two differ by a shift of the reference by one step,
//! about `θ̇·h` in joint position. (With the drives first, Gauss–Seidel would equal Jacobi.)
//!
//! # Compared with libcosim's fixed-step algorithm
//! libcosim steps like [`Coupling::Jacobi`], but caches each FMU's outputs right after its
//! `doStep` and applies transferred inputs only at the start of the next step. Its observers
//! therefore report a feedthrough output at `t_{k+1}` computed with the inputs of `t_k`: its
//! `x_act(t_{k+1})` is this master's `x_act(t_k)`. Outputs that depend on the state alone are
//! the same in both.

mod coupling;
mod exchange;
pub mod parallel;
mod run;

pub use coupling::Coupling;
pub use run::{derivative_order, simulate_system, FmuCache, Master, MasterOptions};

#[doc(no_inline)]
pub use super::system::System;

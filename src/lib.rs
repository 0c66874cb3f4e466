//! # prrr — the redundant 3(P)RRR planar parallel manipulator
//!
//! Kinematics, accuracy analysis and switching-pattern optimisation of the kinematically redundant
//! 3(P)RRR manipulator of Kotlarski, Abdellatif and Heimann ("Improving the pose accuracy of a planar
//! 3RRR parallel manipulator using kinematic redundancy and optimized switching patterns"), and FMI
//! co-simulation FMUs built on them.
//!
//! The workspace's layers are crates, re-exported here under short names; data flows one way:
//! [`kinematics`] (`prrr-kinematics`, paper §II–III-A) is pure math; [`planning`]
//! (`prrr-planning`) optimises switching patterns and reproduces the paper's analyses; [`models`]
//! (`prrr-model-manipulator`, `prrr-model-drive`) are the FMU models as plain state machines;
//! [`fmi`] (`prrr-fmi-export`) exports a model as FMI 2.0 / 3.0 Co-Simulation, one model per
//! shared library (`crates/fmu-*`); [`package`] writes the `.fmu` archives; [`harness`]
//! (`prrr-harness`) imports and runs FMUs, alone or as a co-simulated system; [`system`] wires the
//! manipulator FMU to four drive FMUs and compares the actual pose error with its bounds
//! (`prrr demo`). `fmi` and `harness` are the only crates with `unsafe` code.

#![deny(unsafe_op_in_unsafe_fn)]

pub mod cli;
pub mod models;
pub mod package;
pub mod plots;
pub mod system;

pub use prrr_fmi_export as fmi;
pub use prrr_harness as harness;
pub use prrr_kinematics as kinematics;
pub use prrr_planning as planning;

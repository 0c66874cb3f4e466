//! The importer side: open an FMU (FMI 2.0 or 3.0, Co-Simulation or Model Exchange),
//! instantiate it and step it or integrate it.
//!
//! ```no_run
//! use prrr_harness::{Fmu, Logging};
//! # fn main() -> prrr_harness::Result<()> {
//! let fmu = Fmu::open("fmus/drive-fmi3.fmu")?;
//! let mut instance = fmu.instantiate("drive", Logging::Off)?;
//! instance.setup_experiment(0.0, Some(1.0), None)?;
//! instance.enter_initialization_mode()?;
//! instance.exit_initialization_mode()?;
//! instance.do_step(0.0, 1e-3)?;
//! # Ok(()) }
//! ```
//!
//! Layers, each in its own module: [`archive`] unpacks safely, [`model_description`] reads the
//! XML into typed values, `library` resolves the functions once, `session` makes the calls both
//! FMI versions share and `fmi2` / `fmi3` the ones each does its own way (every `unsafe` block
//! of the importer lives in these three), [`FmuInstance`] is the version-neutral safe API, and
//! [`simulation`] steps an instance from start to stop; [`model_exchange`] integrates a
//! Model Exchange instance from start to stop with its own solver and event handling. The words both FMI versions and both
//! sides of the ABI share ([`Status`], [`Causality`], …) come from `prrr-fmi-vocabulary`.
//! [`system`] describes a system of connected FMUs, which [`master`] co-simulates and [`ssp`]
//! writes as an SSP archive.

pub mod archive;
mod backend;
pub mod error;
mod fmi2;
mod fmi3;
mod fmu;
mod instance;
mod library;
pub mod logger;
pub mod master;
pub mod model_description;
pub mod model_exchange;
mod session;
pub mod simulation;
pub mod ssp;
pub mod system;

pub use backend::{EventInfo, IntegratorStep, StepOutcome};
pub use error::{HarnessError, Result};
pub use fmu::{binary_path, Fmu, Logging};
pub use instance::{FmuInstance, FmuState, Interface};
pub use logger::{LogMessage, LogSink, RETAINED_MESSAGES};
pub use model_description::{ModelDescription, ScalarVariable, Value, ValueError, ValueType};
pub use prrr_fmi_vocabulary::{Causality, FmiVersion, Initial, Status, UnknownStatus, Variability};

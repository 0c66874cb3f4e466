//! The whole machine co-simulated: the manipulator FMU wired to four drive FMUs, run by the
//! harness's [master](crate::harness::master) for the non-redundant and the optimised switching
//! patterns, with the actual pose error next to the bounds. This is what `prrr demo` runs.
//!
//! [`fmus`] finds or builds the FMUs, [`robot`] describes the system, [`report`] summarises a
//! run and [`plot`] draws the runs side by side.

pub mod fmus;
pub mod plot;
pub mod report;
pub mod robot;

use std::path::PathBuf;

use crate::harness::master::{simulate_system, Coupling, FmuCache, MasterOptions};
use crate::harness::simulation::SimulationResult;
use crate::harness::system::System;
use crate::harness::HarnessError;
use crate::package::PackageError;

use fmus::FmuSet;
use report::Summary;
use robot::RobotOptions;

/// Why the system could not be built, run or reported.
#[derive(Debug, thiserror::Error)]
pub enum SystemError {
    #[error("packaging the FMUs: {0}")]
    Package(#[from] PackageError),
    #[error(transparent)]
    Harness(#[from] HarnessError),
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("the run recorded no column {0}")]
    MissingColumn(String),
    #[error("plot: {0}")]
    Plot(String),
}

/// One method co-simulated: its system, the recorded run and its summary.
#[derive(Debug, Clone)]
pub struct SystemRun {
    pub system: System,
    pub result: SimulationResult,
    pub summary: Summary,
}

/// Builds the system for `options` and runs one cycle with `coupling`, recording
/// [`robot::recorded`]; `progress(done, total)` reports communication steps.
pub fn run(
    fmus: &FmuSet,
    cache: &mut FmuCache,
    options: &RobotOptions,
    coupling: Coupling,
    progress: impl FnMut(u64, u64),
) -> Result<SystemRun, SystemError> {
    let system = robot::robot_system(fmus, cache, options)?;
    let master = MasterOptions {
        coupling,
        record: robot::recorded(),
        record_every: options.record_every(),
        threads: options.threads,
        ..MasterOptions::default()
    };
    let result = simulate_system(&system, cache, &master, progress)?;
    let summary = Summary::of(options.method, options.scenario, &result)?;
    Ok(SystemRun {
        system,
        result,
        summary,
    })
}

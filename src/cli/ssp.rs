//! `prrr ssp`: the demo's system (manipulator + four drives, FMI 2 FMUs) as an SSP 1.0 archive
//! that SSP tools such as libcosim load.

use std::path::PathBuf;

use clap::Args;

use crate::fmi::description::FmiVersion;
use crate::harness::master::FmuCache;
use crate::harness::ssp::write_ssp;
use crate::planning::method::Method;
use crate::system::fmus::ensure_fmus;
use crate::system::robot::{robot_system, RobotOptions, Scenario};
use crate::system::SystemError;

/// Options of `prrr ssp`.
#[derive(Debug, Args)]
pub struct SspArgs {
    /// The archive to write.
    #[arg(long, default_value = "results/system.ssp")]
    pub out: PathBuf,
    /// Switching pattern of the manipulator: 3rrr, dexterity or gain.
    #[arg(long, default_value_t = Method::Gain)]
    pub method: Method,
    /// Folder of the FMUs; they are packaged there from this build first if missing or stale.
    #[arg(long, default_value = "fmus")]
    pub fmu_dir: PathBuf,
    /// The drives' error sources (as `prrr demo --scenario`).
    #[arg(long, value_enum, default_value_t = Scenario::Default)]
    pub scenario: Scenario,
    /// Communication step [s] of the default experiment.
    #[arg(long, default_value_t = 1e-3)]
    pub step: f64,
}

/// Runs `prrr ssp`.
pub fn run(args: &SspArgs) -> Result<(), String> {
    ssp(args).map_err(|e| e.to_string())
}

fn ssp(args: &SspArgs) -> Result<(), SystemError> {
    // libcosim, the SSP engine this is tested with, loads FMI 1.0 and 2.0 only.
    let (fmus, _) = ensure_fmus(&args.fmu_dir, FmiVersion::Fmi2)?;
    let options = RobotOptions {
        step: args.step,
        ..RobotOptions::with_scenario(args.method, args.scenario)
    };
    let system = robot_system(&fmus, &mut FmuCache::new(), &options)?;
    if let Some(dir) = args.out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|source| SystemError::Io {
            path: dir.to_path_buf(),
            source,
        })?;
    }
    write_ssp(&system, &args.out)?;
    let names: Vec<&str> = system.components.iter().map(|c| c.name.as_str()).collect();
    println!(
        "wrote {}: system {} of {} components ({}), {} connections, FMI 2.0 FMUs; \
         default experiment 0 to {} s, step {} s",
        args.out.display(),
        system.name,
        names.len(),
        names.join(", "),
        system.connections.len(),
        system.experiment.stop,
        system.experiment.step
    );
    Ok(())
}

//! `prrr package`: writes `fmus/<name>-fmi2.fmu` and `<name>-fmi3.fmu` for every registered model,
//! or (with `--write-descriptions`) regenerates the checked-in `modelDescription/*.xml`.
//! Each model's FMU gets that model's library (`lib<modelIdentifier>.so` from `--library-dir`);
//! `--binary PLATFORM=PATH` adds a library built on another machine to the FMU its file name
//! names (`prrr_drive.dll` → the drive), one platform folder each.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;

use crate::package::{
    default_library_dir, libraries_in, model_of_library, package_platforms, write_descriptions,
    Binary, Target,
};

/// Options of `prrr package`.
#[derive(Debug, Args)]
pub struct PackageArgs {
    /// Folder the .fmu files are written to.
    #[arg(long, default_value = "fmus")]
    pub out_dir: PathBuf,
    /// The folder of this platform's FMU libraries, one per model under cargo's names
    /// (libprrr_manipulator.so, libprrr_drive.so) [default: this executable's folder].
    #[arg(long, value_name = "DIR")]
    pub library_dir: Option<PathBuf>,
    /// Platform of those libraries, as an FMI 3 tuple (x86_64-linux, aarch64-linux, x86_64-windows,
    /// x86_64-darwin, aarch64-darwin) [default: this machine].
    #[arg(long)]
    pub target: Option<String>,
    /// A library built for another platform, as PLATFORM=PATH with an FMI 3 platform tuple
    /// (e.g. x86_64-windows=prrr_drive.dll, aarch64-darwin=libprrr_manipulator.dylib);
    /// repeatable. Its file name names the model; it is checked for its object format,
    /// architecture and FMI exports and goes into that model's two FMUs.
    #[arg(long, value_name = "PLATFORM=PATH")]
    pub binary: Vec<String>,
    /// Instead of packaging, regenerate the model descriptions in this folder
    /// (`modelDescription` in the repository).
    #[arg(long, value_name = "DIR", num_args = 0..=1, default_missing_value = "modelDescription")]
    pub write_descriptions: Option<PathBuf>,
}

/// Runs `prrr package`.
pub fn run(args: PackageArgs) -> ExitCode {
    match package(args) {
        Ok(files) => {
            for f in files {
                println!("wrote {}", f.display());
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("prrr package: {e}");
            ExitCode::FAILURE
        }
    }
}

fn package(args: PackageArgs) -> Result<Vec<PathBuf>, Box<dyn std::error::Error>> {
    if let Some(dir) = args.write_descriptions {
        return Ok(write_descriptions(&dir)?);
    }
    let target = match args.target.as_deref() {
        None => Target::host().ok_or("this machine is no platform FMI defines; pass --target")?,
        Some(name) => platform(name, "--target")?,
    };
    let lib_dir = match args.library_dir {
        Some(dir) => dir,
        None => default_library_dir()?,
    };
    let mut models = libraries_in(&lib_dir, target)?;
    for spec in &args.binary {
        let (name, path) = spec
            .split_once('=')
            .ok_or_else(|| format!("--binary {spec}: expected PLATFORM=PATH"))?;
        let path: &std::path::Path = path.as_ref();
        let prepared = model_of_library(path)?;
        let binary = Binary::read(platform(name, "--binary")?, path)?;
        models
            .iter_mut()
            .find(|m| std::ptr::eq(m.prepared, prepared))
            .expect("every model has an entry")
            .binaries
            .push(binary);
    }
    Ok(package_platforms(&args.out_dir, &models)?)
}

fn platform(name: &str, option: &str) -> Result<Target, String> {
    Target::from_name(name).ok_or_else(|| {
        let known: Vec<&str> = Target::ALL.iter().map(|t| t.fmi3_folder()).collect();
        format!(
            "{option} {name}: unknown platform (one of {})",
            known.join(", ")
        )
    })
}

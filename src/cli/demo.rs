//! `prrr demo`: the main job. Co-simulates the manipulator FMU with its four drive FMUs over one
//! cycle of trajectory I at φ = 0, for the non-redundant 3RRR and the γ-optimised 3(P)RRR, prints
//! the largest pose errors (linear bound, nonlinear worst case, co-simulated actual) and writes
//! one CSV per method and a figure.

use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};

use crate::fmi::description::FmiVersion;
use crate::harness::master::{Coupling, FmuCache};
use crate::planning::method::Method;
use crate::system::fmus::ensure_fmus;
use crate::system::plot::{render, SystemErrorFigure};
use crate::system::report::{label, table};
use crate::system::robot::{RobotOptions, Scenario};
use crate::system::{self, SystemError, SystemRun};

/// The methods the demo compares.
pub const METHODS: [Method; 2] = [Method::NonRedundant, Method::Gain];

/// Options of `prrr demo`.
#[derive(Debug, Args)]
pub struct DemoArgs {
    /// Folder the CSV files and the figure are written to.
    #[arg(long, default_value = "results")]
    pub out_dir: PathBuf,
    /// Folder of the FMUs; they are packaged there from this build first if missing or stale.
    #[arg(long, default_value = "fmus")]
    pub fmu_dir: PathBuf,
    /// Communication step [s].
    #[arg(long, default_value_t = 1e-3)]
    pub step: f64,
    /// Time between the points recorded in the CSV files [s] (rounded to whole steps; the
    /// nonlinear worst case is computed at these points only).
    #[arg(long, default_value_t = 1e-3)]
    pub output_interval: f64,
    /// Coupling algorithm: jacobi or gauss-seidel.
    #[arg(long, default_value_t = Coupling::Jacobi)]
    pub coupling: Coupling,
    /// Threads that step the components (Jacobi coupling only; the results do not depend on
    /// it, bit for bit). More than one pays off where the cores exchange data quickly; on a
    /// two-core VM it is within the noise of one.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..))]
    pub threads: u32,
    /// FMI version of the FMUs co-simulated: 2 or 3.
    #[arg(long, default_value_t = 2, value_parser = clap::value_parser!(u8).range(2..=3))]
    pub fmi: u8,
    /// The drives' error sources: default, backlash (a few Δθ, Δδ of play: the error model is
    /// violated while the encoders see nothing), coarse-encoder (3600 counts per joint turn,
    /// 10 µm: one count is Δθ, Δδ) or ideal.
    #[arg(long, value_enum, default_value_t = Scenario::Default)]
    pub scenario: Scenario,
    /// No progress bars.
    #[arg(long)]
    pub quiet: bool,
}

/// Runs `prrr demo`.
pub fn run(args: &DemoArgs) -> Result<(), String> {
    demo(args).map_err(|e| e.to_string())
}

/// The CSV file of one method's run (`system_<method>.csv`, in a scenario other than the
/// default `system_<scenario>_<method>.csv`).
pub fn csv_path(out_dir: &Path, method: Method, scenario: Scenario) -> PathBuf {
    match scenario {
        Scenario::Default => out_dir.join(format!("system_{}.csv", method.name())),
        other => out_dir.join(format!(
            "system_{}_{}.csv",
            other.name().replace('-', "_"),
            method.name()
        )),
    }
}

fn bar(quiet: bool, total: u64, method: Method) -> ProgressBar {
    if quiet {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(total);
    bar.set_style(
        ProgressStyle::with_template("{prefix:<24} {bar:40} {pos}/{len} steps {elapsed_precise}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar.set_prefix(label(method));
    bar
}

fn demo(args: &DemoArgs) -> Result<(), SystemError> {
    let version = if args.fmi == 2 {
        FmiVersion::Fmi2
    } else {
        FmiVersion::Fmi3
    };
    let (fmus, written) = ensure_fmus(&args.fmu_dir, version)?;
    if written.is_empty() {
        println!("FMUs up to date in {}", args.fmu_dir.display());
    } else {
        println!(
            "packaged {} FMUs from this build into {}",
            written.len(),
            args.fmu_dir.display()
        );
    }
    println!(
        "co-simulating {} + 4 x {}: trajectory I at phi = 0, one cycle per method, step {} s, {} coupling, {} drives",
        fmus.manipulator.display(),
        fmus.drive.display(),
        args.step,
        args.coupling,
        args.scenario,
    );

    // Unpacking the FMUs and loading their libraries is set-up, not simulation: done before the
    // clock starts.
    let mut cache = FmuCache::new();
    cache.open(&fmus.manipulator)?;
    cache.open(&fmus.drive)?;
    let threads = args.threads as usize;
    let mut runs: Vec<SystemRun> = Vec::new();
    let started = Instant::now();
    for method in METHODS {
        let options = RobotOptions {
            step: args.step,
            output_interval: args.output_interval,
            threads,
            ..RobotOptions::with_scenario(method, args.scenario)
        };
        let mut progress: Option<ProgressBar> = None;
        let run = system::run(&fmus, &mut cache, &options, args.coupling, |done, total| {
            let bar = progress.get_or_insert_with(|| bar(args.quiet, total, method));
            bar.set_position(done);
        })?;
        if let Some(bar) = progress {
            bar.finish();
        }
        runs.push(run);
    }
    let elapsed = started.elapsed().as_secs_f64();
    let simulated: f64 = runs.iter().map(|r| r.summary.duration).sum();

    println!();
    print!(
        "{}",
        table(&runs.iter().map(|r| r.summary.clone()).collect::<Vec<_>>())
    );
    println!();
    println!(
        "{simulated:.2} s simulated in {elapsed:.2} s wall-clock ({:.0}x real time, {threads} thread{}; packaging and unpacking the FMUs excluded)",
        simulated / elapsed,
        if threads == 1 { "" } else { "s" },
    );

    std::fs::create_dir_all(&args.out_dir).map_err(|source| SystemError::Io {
        path: args.out_dir.clone(),
        source,
    })?;
    for run in &runs {
        let path = csv_path(&args.out_dir, run.summary.method, args.scenario);
        let file = File::create(&path).map_err(|source| SystemError::Io {
            path: path.clone(),
            source,
        })?;
        run.result.write_csv(BufWriter::new(file))?;
        println!(
            "wrote {} ({} communication points)",
            path.display(),
            run.result.times.len()
        );
    }
    let figure = SystemErrorFigure::new(&runs)?;
    for path in render(&figure, &args.out_dir)? {
        println!("wrote {}", path.display());
    }
    Ok(())
}

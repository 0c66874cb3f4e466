//! `prrr simulate FMU`: run an FMU (FMI 2.0 or 3.0, Co-Simulation or Model Exchange) and write
//! its outputs.

use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, ValueEnum};

use crate::harness::model_exchange::{self, ModelExchangeOptions, SolverKind};
use crate::harness::simulation::{self, SimulationOptions, SimulationResult};
use crate::harness::{Fmu, HarnessError, Logging, Result};

/// Which FMI interface runs the FMU.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum InterfaceArg {
    /// Co-Simulation: the FMU integrates itself, one doStep per output step.
    Cs,
    /// Model Exchange: prrr integrates the states and handles the events.
    Me,
}

/// Simulate an FMU from start to stop, recording its outputs every step.
#[derive(Debug, Args)]
pub struct SimulateArgs {
    /// The .fmu archive (or an unpacked FMU directory).
    pub fmu: PathBuf,
    /// Start time [s] (default: the model's DefaultExperiment, else 0).
    #[arg(long)]
    pub start: Option<f64>,
    /// Stop time [s] (default: the model's DefaultExperiment, else start + 1).
    #[arg(long)]
    pub stop: Option<f64>,
    /// Communication step [s] (default: DefaultExperiment stepSize, else (stop − start)/500).
    #[arg(long)]
    pub step: Option<f64>,
    /// Start value, parsed by the variable's type, in SI units; repeatable.
    #[arg(long = "set", value_name = "NAME=VALUE", value_parser = simulation::parse_assignment)]
    pub set: Vec<(String, String)>,
    /// Variables to record, comma-separated (default: every output).
    #[arg(long, value_delimiter = ',')]
    pub record: Option<Vec<String>>,
    /// Write the results as CSV to this file, or `-` for stdout (default: a summary table).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Turn the FMU's debug logging on and print its messages to stderr.
    #[arg(long)]
    pub log: bool,
    /// The interface: cs (the FMU steps itself) or me (prrr integrates it).
    #[arg(long, value_enum, default_value = "cs")]
    pub interface: InterfaceArg,
    /// Model Exchange integrator: euler (fixed step) or dopri5 (adaptive).
    #[arg(long, value_parser = clap::value_parser!(SolverKind))]
    pub solver: Option<SolverKind>,
    /// Model Exchange: euler's step, dopri5's largest step [s] (default: euler the output step).
    #[arg(long)]
    pub solver_step: Option<f64>,
    /// Model Exchange: dopri5's relative tolerance (default: DefaultExperiment tolerance, else
    /// 1e-6; absolute: rtol × each state's nominal).
    #[arg(long)]
    pub rtol: Option<f64>,
}

/// Runs the command; errors are printed to stderr and give a failing exit code.
pub fn run(args: SimulateArgs) -> ExitCode {
    match simulate(args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(error) => {
            eprintln!("error: {error}");
            ExitCode::FAILURE
        }
    }
}

fn simulate(args: SimulateArgs) -> Result<()> {
    let fmu = if args.fmu.is_dir() {
        Fmu::from_directory(&args.fmu)?
    } else {
        Fmu::open(&args.fmu)?
    };
    let options = SimulationOptions {
        start_time: args.start,
        stop_time: args.stop,
        step_size: args.step,
        tolerance: None,
        start_values: args.set,
        record: args.record,
        logging: if args.log {
            Logging::Echo
        } else {
            Logging::Off
        },
    };
    let me_options = [
        ("--solver", args.solver.is_some()),
        ("--solver-step", args.solver_step.is_some()),
        ("--rtol", args.rtol.is_some()),
    ];
    let result = match args.interface {
        InterfaceArg::Cs => {
            if let Some((flag, _)) = me_options.iter().find(|(_, given)| *given) {
                return Err(HarnessError::InvalidArgument(format!(
                    "{flag} is a Model Exchange option: add --interface me"
                )));
            }
            simulation::simulate(&fmu, &options)?
        }
        InterfaceArg::Me => {
            let me = ModelExchangeOptions {
                solver: args.solver.unwrap_or_default(),
                solver_step: args.solver_step,
                rtol: args.rtol,
                ..ModelExchangeOptions::default()
            };
            let run = model_exchange::simulate(&fmu, &options, &me)?;
            let s = run.statistics;
            eprintln!(
                "note: Model Exchange with {}: {} steps, {} time events, {} state events, {} \
                 step events",
                me.solver.name(),
                s.steps,
                s.time_events,
                s.state_events,
                s.step_events
            );
            run.result
        }
    };
    for note in &result.notes {
        eprintln!("note: {note}");
    }
    if let Some(at) = result.terminated_at {
        eprintln!("note: the FMU ended the simulation at t = {at}");
    }
    match args.out {
        Some(path) if path.as_os_str() == "-" => match result.write_csv(io::stdout().lock()) {
            // `prrr simulate … --out - | head` closes the pipe early: not an error.
            Err(HarnessError::Csv(e)) if is_broken_pipe(&e) => Ok(()),
            other => other,
        },
        Some(path) => {
            let file = File::create(&path).map_err(|e| HarnessError::Io {
                path: path.clone(),
                source: e,
            })?;
            result.write_csv(BufWriter::new(file))?;
            eprintln!("wrote {} points to {}", result.times.len(), path.display());
            Ok(())
        }
        None => write_summary(
            &mut io::stdout().lock(),
            fmu.model_description().model_name.as_str(),
            match args.interface {
                InterfaceArg::Cs => "communication points",
                InterfaceArg::Me => "output points",
            },
            &result,
        )
        .map_err(|e| HarnessError::Io {
            path: "<stdout>".into(),
            source: e,
        }),
    }
}

/// The final value of every recorded variable, one per line, after how many `points` were
/// recorded.
fn write_summary(
    out: &mut impl Write,
    model: &str,
    points: &str,
    result: &SimulationResult,
) -> io::Result<()> {
    let end = result.times.last().copied().unwrap_or(f64::NAN);
    writeln!(
        out,
        "{model}: {} {points}, final time {end}",
        result.times.len()
    )?;
    let width = result
        .names
        .iter()
        .map(String::len)
        .max()
        .unwrap_or(0)
        .max(8);
    writeln!(out, "{:<width$}  {:>24}  unit", "variable", "final value")?;
    if let Some(row) = result.last_row() {
        for ((name, unit), value) in result.names.iter().zip(&result.units).zip(row) {
            writeln!(
                out,
                "{name:<width$}  {:>24}  {}",
                compact(*value),
                unit.as_deref().unwrap_or("")
            )?;
        }
    }
    Ok(())
}

fn is_broken_pipe(error: &csv::Error) -> bool {
    matches!(error.kind(), csv::ErrorKind::Io(e) if e.kind() == io::ErrorKind::BrokenPipe)
}

/// Shortest round-trip form; exponent notation for very small or very large magnitudes.
fn compact(value: f64) -> String {
    let magnitude = value.abs();
    if value == 0.0 || !value.is_finite() || (1e-4..1e9).contains(&magnitude) {
        value.to_string()
    } else {
        format!("{value:e}")
    }
}

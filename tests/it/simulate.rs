//! The simulation driver and `prrr simulate`, on the C lag FMU.

use crate::harness_common::{self as common, prrr};

use prrr::harness::simulation::{simulate, Experiment, SimulationOptions};
use prrr::harness::{Fmu, HarnessError};

fn run(version: &str, options: SimulationOptions) -> prrr::harness::simulation::SimulationResult {
    simulate(&Fmu::open(common::lag_fmu(version)).unwrap(), &options).unwrap()
}

fn set(pairs: &[(&str, &str)]) -> Vec<(String, String)> {
    pairs
        .iter()
        .map(|(n, v)| (n.to_string(), v.to_string()))
        .collect()
}

#[test]
fn default_experiment_records_every_output() {
    for version in ["fmi2", "fmi3"] {
        let result = run(version, SimulationOptions::default());
        assert_eq!(result.names, ["y", "steps", "saturated"], "{version}");
        assert_eq!(result.units[0].as_deref(), Some("rad"));
        // 0 to 2 s at 0.01 s: 200 steps, 201 points, the last exactly at the stop time.
        assert_eq!(result.times.len(), 201, "{version}");
        assert_eq!(*result.times.last().unwrap(), 2.0);
        let last = result.last_row().unwrap();
        let exact = 1.0 - (-2.0f64 / 0.5).exp();
        assert!((last[0] - exact).abs() < 1e-12, "{version}");
        assert_eq!(last[1], 200.0);
        assert_eq!(last[2], 0.0);
        assert_eq!(result.row(0), [0.0, 0.0, 0.0]);
        assert!(result.notes.is_empty() && result.terminated_at.is_none());
    }
}

#[test]
fn start_values_stop_step_and_chosen_columns() {
    for version in ["fmi2", "fmi3"] {
        let result = run(
            version,
            SimulationOptions {
                stop_time: Some(1.0),
                step_size: Some(0.1),
                start_values: set(&[("u", "12"), ("T", "0.25")]),
                record: Some(vec!["saturated".into(), "u".into(), "y".into()]),
                ..Default::default()
            },
        );
        assert_eq!(result.names, ["saturated", "u", "y"]);
        assert_eq!(result.times.len(), 11, "{version}: {:?}", result.times);
        let y = result.column("y").unwrap();
        let exact = 12.0 * (1.0 - (-1.0f64 / 0.25).exp());
        assert!((y[10] - exact).abs() < 1e-12, "{version}");
        assert_eq!(result.column("u").unwrap()[5], 12.0);
        // |y| crosses 10 on the way: the boolean column switches to 1.
        let saturated = result.column("saturated").unwrap();
        assert_eq!((saturated[0], saturated[10]), (0.0, 1.0));
    }
}

#[test]
fn times_are_start_plus_k_h_without_sliver_steps() {
    // 0.3 / 0.1 is 2.9999999999999996 in floating point: still three steps.
    let result = run(
        "fmi2",
        SimulationOptions {
            stop_time: Some(0.3),
            step_size: Some(0.1),
            ..Default::default()
        },
    );
    assert_eq!(result.times, [0.0, 0.1, 0.2, 0.3]);
    assert_eq!(result.last_row().unwrap()[1], 3.0);
}

#[test]
fn a_stop_time_off_the_grid_takes_a_short_last_step_when_allowed() {
    let result = run(
        "fmi3",
        SimulationOptions {
            stop_time: Some(0.25),
            step_size: Some(0.1),
            ..Default::default()
        },
    );
    assert_eq!(result.times, [0.0, 0.1, 0.2, 0.25]);
    let exact = 1.0 - (-0.25f64 / 0.5).exp();
    assert!((result.last_row().unwrap()[0] - exact).abs() < 1e-12);
}

#[test]
fn a_fixed_step_fmu_stops_on_the_grid_and_says_so() {
    let path = common::lag_fmu_with("fmi2", "fixed-step", |md| {
        md.replace(
            "canHandleVariableCommunicationStepSize=\"true\"",
            "canHandleVariableCommunicationStepSize=\"false\"",
        )
    });
    let options = SimulationOptions {
        stop_time: Some(0.25),
        step_size: Some(0.1),
        ..Default::default()
    };
    let result = simulate(&Fmu::open(path).unwrap(), &options).unwrap();
    assert_eq!(result.times, [0.0, 0.1, 0.2]);
    assert_eq!(result.notes.len(), 1);
    assert!(result.notes[0].contains("t = 0.2"), "{}", result.notes[0]);
}

#[test]
fn the_fmu_may_end_the_run_early() {
    // mode 1 ("off") makes the lag request termination at its first step.
    for version in ["fmi2", "fmi3"] {
        let result = run(
            version,
            SimulationOptions {
                start_values: set(&[("mode", "1")]),
                ..Default::default()
            },
        );
        assert_eq!(result.terminated_at, Some(0.0), "{version}");
        assert_eq!(result.times, [0.0]);
    }
}

#[test]
fn default_step_is_a_five_hundredth_of_the_interval() {
    let path = common::lag_fmu_with("fmi3", "no-step-size", |md| {
        md.replace(" stepSize=\"0.01\"", "")
    });
    let fmu = Fmu::open(path).unwrap();
    let experiment = Experiment::resolve(&fmu, &SimulationOptions::default()).unwrap();
    assert_eq!((experiment.start, experiment.stop), (0.0, 2.0));
    assert!((experiment.step - 0.004).abs() < 1e-15);
    let result = simulate(&fmu, &SimulationOptions::default()).unwrap();
    assert_eq!(result.times.len(), 501);
}

#[test]
fn bad_options_are_errors() {
    let fmu = Fmu::open(common::lag_fmu("fmi2")).unwrap();
    let with = |options: SimulationOptions| simulate(&fmu, &options).unwrap_err();
    let err = with(SimulationOptions {
        start_values: set(&[("u", "twelve")]),
        ..Default::default()
    });
    assert!(err.to_string().contains("twelve"), "{err}");
    let err = with(SimulationOptions {
        start_values: set(&[("nope", "1")]),
        ..Default::default()
    });
    assert!(matches!(err, HarnessError::UnknownVariable(_)), "{err}");
    let err = with(SimulationOptions {
        step_size: Some(-0.1),
        ..Default::default()
    });
    assert!(matches!(err, HarnessError::InvalidArgument(_)), "{err}");
    let err = with(SimulationOptions {
        stop_time: Some(-1.0),
        ..Default::default()
    });
    assert!(matches!(err, HarnessError::InvalidArgument(_)), "{err}");
    let err = with(SimulationOptions {
        record: Some(vec!["label".into()]),
        ..Default::default()
    });
    assert!(err.to_string().contains("cannot be recorded"), "{err}");
    // An FMU error during the run surfaces with its message.
    let err = with(SimulationOptions {
        start_values: set(&[("T", "-1")]),
        ..Default::default()
    });
    assert!(err.to_string().contains("T = -1 must be positive"), "{err}");
}

#[test]
fn cli_writes_csv_to_stdout() {
    let fmu = common::lag_fmu("fmi3");
    let out = prrr(&[
        "simulate",
        fmu.to_str().unwrap(),
        "--stop",
        "0.5",
        "--step",
        "0.1",
        "--set",
        "u=2",
        "--out",
        "-",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], "time,y,steps,saturated");
    assert_eq!(lines.len(), 7, "{text}");
    assert!(lines[6].starts_with("0.5,"), "{}", lines[6]);
    let y: f64 = lines[6].split(',').nth(1).unwrap().parse().unwrap();
    assert!((y - 2.0 * (1.0 - (-1.0f64).exp())).abs() < 1e-12);
}

#[test]
fn cli_writes_a_csv_file_and_prints_a_summary() {
    let fmu = common::lag_fmu("fmi2");
    let csv = common::scratch().join("cli results.csv");
    let out = prrr(&[
        "simulate",
        fmu.to_str().unwrap(),
        "--out",
        csv.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut reader = csv::Reader::from_path(&csv).unwrap();
    assert_eq!(
        reader.headers().unwrap(),
        vec!["time", "y", "steps", "saturated"]
    );
    assert_eq!(reader.records().count(), 201);

    let out = prrr(&["simulate", fmu.to_str().unwrap()]);
    assert!(out.status.success());
    let summary = String::from_utf8(out.stdout).unwrap();
    assert!(
        summary.contains("lag: 201 communication points, final time 2"),
        "{summary}"
    );
    assert!(
        summary
            .lines()
            .any(|l| l.starts_with("steps") && l.contains("200")),
        "{summary}"
    );
    assert!(
        summary
            .lines()
            .any(|l| l.starts_with("y ") && l.ends_with("rad")),
        "{summary}"
    );
}

#[test]
fn cli_reports_errors_with_a_failing_exit_code() {
    let fmu = common::lag_fmu("fmi2");
    let out = prrr(&["simulate", fmu.to_str().unwrap(), "--set", "u"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("name=value"));
    let out = prrr(&["simulate", "/nonexistent.fmu"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).starts_with("error: "));
}

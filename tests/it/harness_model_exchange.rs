//! prrr's own Model Exchange importer (`prrr_harness::model_exchange`, `prrr simulate
//! --interface me`) on the shipped FMUs, against their Co-Simulation runs through the same
//! harness: the manipulator (no states, time events at its segment boundaries) equals CS; the
//! drive (3 states, a time event per controller tick, backlash indicators) follows CS within
//! the integration error of the two; one time event per tick; the interfaces refuse each
//! other's calls.

use crate::harness_common::{lag_fmu, packaged, prrr};
use prrr::harness::model_exchange::{self, ModelExchangeOptions, SolverKind, Statistics};
use prrr::harness::simulation::{simulate, SimulationOptions, SimulationResult};
use prrr::harness::{Fmu, HarnessError, Interface, Logging, Value, ValueType};

fn open(name: &str) -> Fmu {
    Fmu::open(packaged().join(name)).unwrap()
}

fn start_values(pairs: &[(&str, f64)]) -> Vec<(String, String)> {
    pairs
        .iter()
        .map(|(n, v)| (n.to_string(), v.to_string()))
        .collect()
}

fn me(
    fmu: &Fmu,
    options: &SimulationOptions,
    me: ModelExchangeOptions,
) -> (SimulationResult, Statistics) {
    let run = model_exchange::simulate(fmu, options, &me).unwrap();
    (run.result, run.statistics)
}

fn solver(solver: SolverKind, solver_step: Option<f64>, rtol: Option<f64>) -> ModelExchangeOptions {
    ModelExchangeOptions {
        solver,
        solver_step,
        rtol,
        ..Default::default()
    }
}

/// max |ME − CS| / range(CS) of `name` over the common times (the range 1 where CS is
/// constant).
fn deviation(me: &SimulationResult, cs: &SimulationResult, name: &str) -> f64 {
    assert_eq!(me.times.len(), cs.times.len());
    for (a, b) in me.times.iter().zip(&cs.times) {
        assert!((a - b).abs() <= 1e-12 * b.abs().max(1.0), "{a} vs {b}");
    }
    let (x, y) = (me.column(name).unwrap(), cs.column(name).unwrap());
    let (lo, hi) = y
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
            (l.min(*v), h.max(*v))
        });
    let range = if hi > lo { hi - lo } else { 1.0 };
    x.iter()
        .zip(&y)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max)
        / range
}

fn float_outputs(fmu: &Fmu) -> Vec<String> {
    fmu.model_description()
        .output_variables()
        .filter(|v| v.value_type == ValueType::Float64)
        .map(|v| v.name.clone())
        .collect()
}

/// The manipulator has no continuous state: ME only moves its time, and its outputs at each
/// output time must be CS's at that communication point to rounding, with either solver; its
/// trajectory's segment boundaries come as announced time events.
#[test]
fn manipulator_me_equals_its_cs_over_the_default_experiment() {
    for version in [2, 3] {
        let fmu = open(&format!("manipulator-fmi{version}.fmu"));
        let outputs = float_outputs(&fmu);
        assert!(outputs.len() > 20);
        let options = SimulationOptions::default();
        let cs = simulate(&fmu, &options).unwrap();
        for (kind, step) in [(SolverKind::Euler, Some(1e-3)), (SolverKind::Dopri5, None)] {
            let (me, stats) = me(&fmu, &options, solver(kind, step, None));
            assert!(stats.time_events >= 2, "{stats:?}");
            assert_eq!((stats.state_events, stats.step_events), (0, 0));
            let worst = outputs
                .iter()
                .map(|o| (deviation(&me, &cs, o), o))
                .fold((0.0, &outputs[0]), |a, b| if b.0 > a.0 { b } else { a });
            // Measured: 0 (bit-identical) for both versions and solvers: in trajectory mode
            // the outputs are functions of the time, which ME hits exactly at output points.
            println!(
                "manipulator FMI {version} {kind:?}: worst {} {:.1e}",
                worst.1, worst.0
            );
            assert!(
                worst.0 <= 1e-9,
                "FMI {version} {kind:?}: {} {:e}",
                worst.1,
                worst.0
            );
        }
    }
}

/// The drive moved and loaded (position_ref 0.5 rad against load_torque 0.4 N·m).
const DRIVE_START: [(&str, f64); 2] = [("position_ref", 0.5), ("load_torque", 0.4)];
/// The states: integrated by the importer in ME.
const CONTINUOUS: [&str; 4] = ["position", "motor_position", "velocity", "torque"];
/// Changed at the controller ticks only (ME: in Event Mode; CS: in its steps).
const SAMPLED: [&str; 4] = [
    "velocity_estimate",
    "torque_command",
    "position_meas",
    "following_error",
];

fn drive_options(stop: f64, step: f64, internal_step: Option<f64>) -> SimulationOptions {
    let mut pairs = DRIVE_START.to_vec();
    pairs.extend(internal_step.map(|h| ("internal_step", h)));
    SimulationOptions {
        stop_time: Some(stop),
        step_size: Some(step),
        start_values: start_values(&pairs),
        ..Default::default()
    }
}

fn report(label: &str, me: &SimulationResult, cs: &SimulationResult) -> Vec<(String, f64)> {
    let d: Vec<(String, f64)> = CONTINUOUS
        .iter()
        .chain(&SAMPLED)
        .map(|o| (o.to_string(), deviation(me, cs, o)))
        .collect();
    let text: Vec<String> = d
        .iter()
        .map(|(o, x)| format!("{o} {:.3}%", 100.0 * x))
        .collect();
    println!("{label}: {}", text.join(", "));
    d
}

/// Over the default experiment (2 s), Dopri5 at rtol 1e-9 against CS at its default
/// internal_step (3 Runge–Kutta steps per sample). Measured (FMI 2 = FMI 3): position,
/// motor_position 0.0002 %, velocity 0.004 %, torque 0.056 % (encoder counts read differently
/// at a tick, docs/drives.md "Model Exchange"); the tick-sampled velocity_estimate 0.032 %,
/// torque_command 0.058 %, position_meas and following_error 0.52 % (ME reads those two
/// before the tick at an output time, the encoder of the previous tick; CS reads the encoder at
/// every communication point).
#[test]
fn drive_dopri5_follows_its_cs_run() {
    for version in [2, 3] {
        let fmu = open(&format!("drive-fmi{version}.fmu"));
        let stop = fmu
            .model_description()
            .default_experiment
            .stop_time
            .unwrap();
        let cs = simulate(&fmu, &drive_options(stop, 1e-3, None)).unwrap();
        let options = drive_options(stop, 1e-3, None);
        let (me, stats) = me(&fmu, &options, solver(SolverKind::Dopri5, None, Some(1e-9)));
        assert_eq!(stats.state_events, 0, "no backlash, no state event");
        for (o, d) in report(
            &format!("drive FMI {version} dopri5 1e-9 vs CS 83 us"),
            &me,
            &cs,
        ) {
            let bound = if CONTINUOUS.contains(&o.as_str()) {
                0.002
            } else {
                0.02
            };
            assert!(d < bound, "FMI {version} {o}: {:.3}%", 100.0 * d);
        }
    }
}

/// Euler at 10 µs against CS at internal_step 10 µs over 0.1 s. Measured (FMI 2 = FMI 3):
/// position 0.009 %, velocity 0.058 %, torque 0.099 %, velocity_estimate 0.096 %,
/// torque_command 0.13 % (Euler's own error; CS's Runge–Kutta steps are exact to far below),
/// position_meas and following_error 0.53 %.
#[test]
fn drive_euler_follows_its_cs_run() {
    for version in [2, 3] {
        let fmu = open(&format!("drive-fmi{version}.fmu"));
        let cs = simulate(&fmu, &drive_options(0.1, 1e-3, Some(1e-5))).unwrap();
        let options = drive_options(0.1, 1e-3, None);
        let (me, _) = me(&fmu, &options, solver(SolverKind::Euler, Some(1e-5), None));
        for (o, d) in report(
            &format!("drive FMI {version} euler 10 us vs CS 10 us"),
            &me,
            &cs,
        ) {
            assert!(d < 0.02, "FMI {version} {o}: {:.3}%", 100.0 * d);
        }
    }
}

/// One time event per controller tick t0 + k·Ts, none between: recorded every Ts/2, before an
/// event at the output time, the tick counter at t is the number of ticks in [0, t), and the
/// run handles a time event at every tick after the start's (the initial event iteration) and
/// before the stop.
#[test]
fn the_drive_gives_one_time_event_per_controller_tick() {
    for version in [2, 3] {
        let fmu = open(&format!("drive-fmi{version}.fmu"));
        let ts = match fmu.variable("sample_time").unwrap().start {
            Some(Value::Real(ts)) => ts,
            ref other => panic!("{other:?}"),
        };
        let stop = 0.02;
        let mut options = drive_options(stop, ts / 2.0, None);
        options.record = Some(vec!["controller_ticks".into()]);
        for kind in [SolverKind::Euler, SolverKind::Dopri5] {
            let (me, stats) = me(&fmu, &options, solver(kind, Some(1e-5), None));
            let ticks = (stop / ts).round() as u64;
            assert_eq!(stats.time_events, ticks - 1, "FMI {version} {kind:?}");
            for (t, n) in me.times.iter().zip(me.column("controller_ticks").unwrap()) {
                let expected = (t / ts - 1e-9).ceil().max(0.0);
                assert_eq!(n, expected, "FMI {version} {kind:?} at t = {t}");
            }
            assert_eq!(*me.last_row().unwrap(), [ticks as f64]);
        }
    }
}

/// With backlash the contact changes are state events (the event indicators change sign),
/// located by bisection; the states then follow CS as without backlash.
/// Measured (2 mrad, 0.5 s, FMI 2 = FMI 3, dopri5 1e-9 against CS at 1 µs): 2 state events;
/// position 0.002 %, velocity 0.011 %, torque 0.056 %, torque_command 0.081 %, position_meas
/// 0.52 %.
#[test]
fn drive_backlash_contacts_are_state_events() {
    for version in [2, 3] {
        let fmu = open(&format!("drive-fmi{version}.fmu"));
        let with_backlash = |mut o: SimulationOptions| {
            o.start_values.push(("backlash".into(), "2e-3".into()));
            o
        };
        let cs = simulate(&fmu, &with_backlash(drive_options(0.5, 1e-3, Some(1e-6)))).unwrap();
        let options = with_backlash(drive_options(0.5, 1e-3, None));
        let (me, stats) = me(&fmu, &options, solver(SolverKind::Dopri5, None, Some(1e-9)));
        assert!(stats.state_events >= 1, "{stats:?}");
        let label = format!(
            "drive FMI {version} backlash, {} state events",
            stats.state_events
        );
        for (o, d) in report(&label, &me, &cs) {
            assert!(d < 0.02, "FMI {version} {o}: {:.3}%", 100.0 * d);
        }
    }
}

#[test]
fn the_interfaces_refuse_each_others_calls() {
    let fmu = open("drive-fmi3.fmu");
    let mut cs = fmu.instantiate("cs", Logging::Off).unwrap();
    assert_eq!(cs.interface(), Interface::CoSimulation);
    let refused = cs.set_time(0.0).unwrap_err();
    assert!(
        matches!(
            refused,
            HarnessError::NotSupported {
                function: "set_time",
                ..
            }
        ),
        "{refused}"
    );
    let mut me = fmu.instantiate_model_exchange("me", Logging::Off).unwrap();
    assert_eq!(me.interface(), Interface::ModelExchange);
    let refused = me.do_step(0.0, 1e-3).unwrap_err();
    assert!(
        matches!(
            refused,
            HarnessError::NotSupported {
                function: "do_step",
                ..
            }
        ),
        "{refused}"
    );
    // The counts: FMI 3 asks the instance, which agrees with the description.
    assert_eq!(me.number_of_continuous_states().unwrap(), 3);
    assert_eq!(me.number_of_event_indicators().unwrap(), 2);
    // Both versions' descriptions name the same states (FMI 2 by index, FMI 3 by value
    // reference) and derivatives; the manipulator has none.
    for (name, states, indicators) in [
        ("drive-fmi2.fmu", 3, 2),
        ("drive-fmi3.fmu", 3, 2),
        ("manipulator-fmi2.fmu", 0, 0),
        ("manipulator-fmi3.fmu", 0, 0),
    ] {
        let fmu = open(name);
        let d = fmu.model_description();
        let names: Vec<(&str, &str)> = d
            .continuous_states
            .iter()
            .map(|s| {
                (
                    d.variables[s.state].name.as_str(),
                    d.variables[s.derivative].name.as_str(),
                )
            })
            .collect();
        let expected = [
            ("motor_position", "der(motor_position)"),
            ("velocity", "der(velocity)"),
            ("torque", "der(torque)"),
        ];
        assert_eq!(names, expected[..states], "{name}");
        assert_eq!(d.number_of_event_indicators, indicators, "{name}");
        assert!(
            d.model_exchange.is_some() && d.co_simulation.is_some(),
            "{name}"
        );
    }
    // The lag test FMU is Co-Simulation only.
    for version in ["fmi2", "fmi3"] {
        let lag = Fmu::open(lag_fmu(version)).unwrap();
        let err =
            model_exchange::simulate(&lag, &SimulationOptions::default(), &Default::default())
                .unwrap_err();
        assert!(matches!(err, HarnessError::NotModelExchange), "{err}");
    }
}

/// `prrr simulate --interface me` writes the CSV of the library's ME run; ME options without
/// it are refused.
#[test]
fn cli_simulates_through_model_exchange() {
    let path = packaged().join("drive-fmi2.fmu");
    let path = path.to_str().unwrap();
    let args = [
        "simulate",
        path,
        "--interface",
        "me",
        "--solver",
        "euler",
        "--solver-step",
        "1e-5",
        "--stop",
        "0.01",
        "--set",
        "position_ref=0.5",
        "--set",
        "load_torque=0.4",
        "--out",
        "-",
    ];
    let out = prrr(&args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    // 0.01 s / 250 µs = 40 ticks: the start's and 39 time events.
    assert!(
        stderr.contains("39 time events, 0 state events"),
        "{stderr}"
    );
    let fmu = Fmu::open(path).unwrap();
    let options = SimulationOptions {
        stop_time: Some(0.01),
        start_values: start_values(&DRIVE_START),
        ..Default::default()
    };
    let (expected, _) = me(&fmu, &options, solver(SolverKind::Euler, Some(1e-5), None));
    let mut csv = Vec::new();
    expected.write_csv(&mut csv).unwrap();
    assert_eq!(
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&csv)
    );
    assert!(!expected.times.is_empty());

    let out = prrr(&["simulate", path, "--solver", "dopri5"]);
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("--solver is a Model Exchange option"),
        "{stderr}"
    );
    let out = prrr(&["simulate", path, "--interface", "me", "--rtol=0"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("rtol 0 must be a positive number"));
}

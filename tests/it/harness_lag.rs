//! The harness against a real shared library: the hand-written C lag FMU, FMI 2.0 and 3.0.

use crate::harness_common as common;

use prrr::harness::{Fmu, FmuInstance, HarnessError, Logging, Status, StepOutcome, Value};

const VERSIONS: [&str; 2] = ["fmi2", "fmi3"];

fn initialized(version: &str, logging: Logging) -> FmuInstance {
    let fmu = Fmu::open(common::lag_fmu(version)).unwrap();
    let mut instance = fmu.instantiate("lag1", logging).unwrap();
    instance.setup_experiment(0.0, Some(2.0), None).unwrap();
    instance.enter_initialization_mode().unwrap();
    instance.exit_initialization_mode().unwrap();
    instance
}

fn status_error(result: Result<impl std::fmt::Debug, HarnessError>) -> (Status, Vec<String>) {
    match result {
        Err(HarnessError::Status { status, log, .. }) => {
            (status, log.into_iter().map(|m| m.message).collect())
        }
        other => panic!("expected a status error, got {other:?}"),
    }
}

#[test]
fn steps_match_the_exact_solution() {
    for version in VERSIONS {
        let mut lag = initialized(version, Logging::Off);
        let vr = lag.variable("y").unwrap().value_reference;
        let (h, tau) = (0.01, 0.5);
        let mut y = [0.0];
        for k in 0..100 {
            assert_eq!(
                lag.do_step(k as f64 * h, h).unwrap(),
                StepOutcome::Completed
            );
        }
        lag.get_real(&[vr], &mut y).unwrap();
        let exact = 1.0 - (-1.0f64 / tau).exp();
        assert!(
            (y[0] - exact).abs() < 1e-12,
            "{version}: {} vs {exact}",
            y[0]
        );
        assert_eq!(lag.get("steps").unwrap(), Value::Integer(100), "{version}");
        assert_eq!(lag.get("saturated").unwrap(), Value::Boolean(false));
        assert_eq!(lag.get_real_by_name("y").unwrap(), y[0]);
        lag.terminate().unwrap();
    }
}

#[test]
fn typed_access_by_name() {
    for version in VERSIONS {
        let mut lag = initialized(version, Logging::Off);
        lag.set_real_by_name("u", 2.5).unwrap();
        assert_eq!(lag.get_real_by_name("u").unwrap(), 2.5);
        assert_eq!(lag.get("label").unwrap(), Value::String("lag one".into()));
        lag.set("label", &Value::String("renamed".into())).unwrap();
        assert_eq!(lag.get("label").unwrap(), Value::String("renamed".into()));
        assert_eq!(lag.get("mode").unwrap(), Value::Integer(2));
        let err = lag.get_real_by_name("steps").unwrap_err();
        assert!(matches!(err, HarnessError::TypeMismatch { .. }), "{err}");
        let err = lag.get("nope").unwrap_err();
        assert!(matches!(err, HarnessError::UnknownVariable(_)), "{err}");
        let err = lag.get_real(&[1, 2], &mut [0.0]).unwrap_err();
        assert!(matches!(err, HarnessError::InvalidArgument(_)), "{err}");
    }
}

#[test]
fn fmi3_types_beyond_fmi2() {
    let mut lag = initialized("fmi3", Logging::Off);
    assert_eq!(lag.get("gain32").unwrap(), Value::Real(1.5));
    lag.set("gain32", &Value::Real(0.25)).unwrap();
    assert_eq!(lag.get("gain32").unwrap(), Value::Real(0.25));
    assert_eq!(lag.get("small").unwrap(), Value::Integer(255));
    let err = lag.set("small", &Value::Integer(256)).unwrap_err();
    assert!(matches!(err, HarnessError::InvalidArgument(_)), "{err}");
    assert_eq!(lag.get("big").unwrap(), Value::Integer(-9_000_000_000));
    let err = lag.get("vec").unwrap_err();
    assert!(matches!(err, HarnessError::NotSupported { .. }), "{err}");
}

#[test]
fn a_failing_step_is_an_error_with_the_formatted_message() {
    for version in VERSIONS {
        let mut lag = initialized(version, Logging::Off);
        for k in 0..3 {
            lag.do_step(k as f64 * 0.5, 0.5).unwrap();
        }
        lag.set_real_by_name("u", f64::NAN).unwrap();
        let (status, log) = status_error(lag.do_step(1.5, 0.5));
        assert_eq!(status, Status::Error, "{version}");
        // The variadic arguments (%f, %g, %d) arrive formatted, exactly once.
        assert_eq!(
            log,
            ["input u = nan is not a number at t = 1.5 (step 3)"],
            "{version}"
        );
        let (_, log) = status_error(lag.do_step(2.0, -1.0));
        assert_eq!(log.len(), 1, "{version}: only this call's messages");
        let all = lag.log();
        assert_eq!(all.len(), 2, "{version}: {all:?}");
        assert_eq!(all[0].instance, "lag1");
        assert_eq!(all[0].category, "logStatusError");
        assert_eq!(all[0].status, Ok(Status::Error));
    }
}

#[test]
fn debug_logging_is_collected_when_on() {
    for version in VERSIONS {
        let mut lag = initialized(version, Logging::On);
        lag.do_step(0.0, 0.25).unwrap();
        let log = lag.log();
        assert!(
            log.iter()
                .any(|m| m.message == "step 1 to t = 0.25" && m.status == Ok(Status::Ok)),
            "{version}: {log:?}"
        );
        lag.set_debug_logging(false, &[]).unwrap();
        let before = lag.log().len();
        lag.do_step(0.25, 0.25).unwrap();
        assert_eq!(lag.log().len(), before, "{version}: logging off");
    }
}

#[test]
fn after_fatal_nothing_reaches_the_fmu() {
    for version in VERSIONS {
        let mut lag = initialized(version, Logging::Off);
        lag.set("label", &Value::String("fatal".into())).unwrap();
        let (status, log) = status_error(lag.do_step(0.0, 0.1));
        assert_eq!(
            (status, log),
            (Status::Fatal, vec!["label says fatal".into()])
        );
        let err = lag.get_real_by_name("y").unwrap_err();
        assert!(
            matches!(err, HarnessError::InstanceUnusable),
            "{version}: {err}"
        );
        drop(lag); // must not call into the FMU after an FMI 2 Fatal, nor crash
    }
}

#[test]
fn termination_request_is_an_outcome_not_an_error() {
    for version in VERSIONS {
        let mut lag = initialized(version, Logging::Off);
        lag.do_step(0.0, 0.1).unwrap();
        lag.set("mode", &Value::Integer(1)).unwrap();
        match lag.do_step(0.1, 0.1).unwrap() {
            StepOutcome::Terminated { at } => assert!((at - 0.1).abs() < 1e-15, "{version}"),
            other => panic!("{version}: {other:?}"),
        }
    }
}

#[test]
fn initialization_errors_carry_the_fmu_message() {
    for version in VERSIONS {
        let fmu = Fmu::open(common::lag_fmu(version)).unwrap();
        let mut lag = fmu.instantiate("bad", Logging::Off).unwrap();
        lag.set_real_by_name("T", 0.0).unwrap();
        lag.setup_experiment(0.0, None, None).unwrap();
        lag.enter_initialization_mode().unwrap();
        let (status, log) = status_error(lag.exit_initialization_mode());
        assert_eq!(status, Status::Error);
        assert_eq!(log, ["T = 0 must be positive"], "{version}");
    }
}

#[test]
fn a_wrong_token_fails_instantiation_with_the_reason() {
    for (version, token) in [("fmi2", "0123456789abcdef"), ("fmi3", "fedcba9876543210")] {
        let path = common::lag_fmu_with(version, &format!("wrong-token-{version}"), |md| {
            md.replace(token, "not-the-token")
        });
        let fmu = Fmu::open(path).unwrap();
        match fmu.instantiate("x", Logging::Off) {
            Err(HarnessError::Instantiation { instance, log }) => {
                assert_eq!(instance, "x");
                assert!(
                    log[0].message.contains("not-the-token"),
                    "{version}: {log:?}"
                );
            }
            other => panic!("{version}: {:?}", other.map(|_| ())),
        }
    }
}

#[test]
fn state_save_restore_and_serialization() {
    for version in VERSIONS {
        let fmu = Fmu::open(common::lag_fmu(version)).unwrap();
        let start = |name: &str| {
            let mut i = fmu.instantiate(name, Logging::Off).unwrap();
            i.setup_experiment(0.0, None, None).unwrap();
            i.enter_initialization_mode().unwrap();
            i.exit_initialization_mode().unwrap();
            i
        };
        let mut a = start("a");
        a.do_step(0.0, 0.3).unwrap();
        let y_saved = a.get_real_by_name("y").unwrap();
        let saved = a.get_state().unwrap();
        a.do_step(0.3, 0.3).unwrap();
        assert_ne!(a.get_real_by_name("y").unwrap(), y_saved);
        a.set_state(&saved).unwrap();
        assert_eq!(a.get_real_by_name("y").unwrap(), y_saved, "{version}");

        let bytes = a.serialize_state(&saved).unwrap();
        let mut b = start("b");
        let restored = b.deserialize_state(&bytes).unwrap();
        b.set_state(&restored).unwrap();
        assert_eq!(b.get_real_by_name("y").unwrap(), y_saved, "{version}");
        assert_eq!(b.get("steps").unwrap(), Value::Integer(1));

        // A state of one instance is refused by another; freeing twice is impossible.
        let err = b.set_state(&saved).unwrap_err();
        assert!(matches!(err, HarnessError::InvalidArgument(_)), "{err}");
        a.free_state(saved).unwrap();
        let (_, log) = status_error(b.deserialize_state(&bytes[1..]));
        assert!(log[0].contains("deserialize"), "{version}: {log:?}");
        // `restored` is freed when `b` drops.
    }
}

#[test]
fn directional_derivative_uses_the_seed() {
    for version in VERSIONS {
        let mut lag = initialized(version, Logging::Off);
        lag.do_step(0.0, 0.1).unwrap();
        let (u, y) = (
            lag.variable("u").unwrap().value_reference,
            lag.variable("y").unwrap().value_reference,
        );
        let mut dy = [0.0];
        lag.directional_derivative(&[y], &[u], &[2.0], &mut dy)
            .unwrap();
        let expected = 2.0 * (1.0 - (-0.1f64 / 0.5).exp());
        assert!((dy[0] - expected).abs() < 1e-14, "{version}: {}", dy[0]);
    }
}

#[test]
fn fmi2_resource_location_is_a_percent_encoded_uri() {
    // Unpack into a directory whose name has a space and load from there.
    let dir = common::scratch().join(format!("unpacked lag {}", std::process::id()));
    std::fs::create_dir_all(dir.join("binaries/linux64")).unwrap();
    std::fs::create_dir_all(dir.join("resources")).unwrap();
    std::fs::write(
        dir.join("modelDescription.xml"),
        common::model_description("fmi2"),
    )
    .unwrap();
    std::fs::copy(common::lag_library(), dir.join("binaries/linux64/lag.so")).unwrap();
    let fmu = Fmu::from_directory(&dir).unwrap();
    let lag = fmu.instantiate("uri", Logging::On).unwrap();
    let message = &lag.log()[0].message;
    assert!(
        message.starts_with("instantiated with resources at file:///"),
        "{message}"
    );
    assert!(message.contains("unpacked%20lag%20"), "{message}");
    assert!(!message.contains(' ') || message.rfind(' ') < message.find("file://"));
}

#[test]
fn fmi2_messages_longer_than_the_stack_buffer_arrive_whole() {
    let long = "g".repeat(3000);
    let path = common::lag_fmu_with("fmi2", "long-guid", |md| {
        md.replace("0123456789abcdef", &long)
    });
    let fmu = Fmu::open(path).unwrap();
    match fmu.instantiate("x", Logging::Off) {
        Err(HarnessError::Instantiation { log, .. }) => {
            assert_eq!(log[0].message, format!("wrong GUID {long} or type 1"));
        }
        other => panic!("{:?}", other.map(|_| ())),
    }
}

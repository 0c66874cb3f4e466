//! The harness against the project's own drive FMU (FMI 2 and 3), packaged from this build.

use crate::harness_common as common;

use prrr::harness::simulation::{simulate, SimulationOptions};
use prrr::harness::{FmiVersion, Fmu, FmuInstance, HarnessError, Logging, Status, Value};

fn both() -> [Fmu; 2] {
    let (fmi2, fmi3) = common::drive_fmus();
    [Fmu::open(fmi2).unwrap(), Fmu::open(fmi3).unwrap()]
}

fn initialized(fmu: &Fmu, name: &str, set: &[(&str, f64)]) -> FmuInstance {
    let mut drive = fmu.instantiate(name, Logging::Off).unwrap();
    for (variable, value) in set {
        drive.set_real_by_name(variable, *value).unwrap();
    }
    drive.setup_experiment(0.0, Some(2.0), None).unwrap();
    drive.enter_initialization_mode().unwrap();
    drive.exit_initialization_mode().unwrap();
    drive
}

#[test]
fn both_versions_describe_the_same_interface() {
    let [fmi2, fmi3] = both();
    let (a, b) = (fmi2.model_description(), fmi3.model_description());
    assert_eq!(
        (a.fmi_version, b.fmi_version),
        (FmiVersion::Fmi2, FmiVersion::Fmi3)
    );
    for md in [a, b] {
        let cs = md.co_simulation.as_ref().unwrap();
        assert_eq!(cs.model_identifier, "prrr_drive");
        assert!(cs.can_handle_variable_communication_step_size);
        assert!(md.default_experiment.step_size.is_some());
    }
    let outputs = |md: &prrr::harness::ModelDescription| {
        md.output_variables()
            .map(|v| (v.name.clone(), v.value_type))
            .collect::<Vec<_>>()
    };
    assert_eq!(outputs(a), outputs(b));
    assert!(outputs(a).iter().any(|(n, _)| n == "position_meas"));
}

#[test]
fn a_step_response_is_identical_through_fmi2_and_fmi3() {
    let options = SimulationOptions {
        stop_time: Some(0.5),
        start_values: vec![("position_ref".into(), "0.1".into())],
        ..Default::default()
    };
    let [fmi2, fmi3] = both();
    let a = simulate(&fmi2, &options).unwrap();
    let b = simulate(&fmi3, &options).unwrap();
    assert_eq!(a.times.len(), 501);
    assert_eq!(a.names, b.names);
    assert_eq!(a.times, b.times);
    assert_eq!(a.values, b.values, "one model core behind both ABIs");
    // (That it settles is drive_physics::step_response_settles_within_one_encoder_quantum's.)
    let measured = a.column("position_meas").unwrap();
    assert_eq!(measured[0], 0.0);
    assert!(measured[500] > 0.0, "the setpoint moved the axis");
}

#[test]
fn out_of_range_parameters_are_refused_with_the_variable_named() {
    for fmu in both() {
        let mut drive = fmu.instantiate("bad", Logging::Off).unwrap();
        match drive.set_real_by_name("inertia", -1.0) {
            Err(HarnessError::Status { status, log, .. }) => {
                assert_eq!(status, Status::Error);
                assert!(log.iter().any(|m| m.message.contains("inertia")), "{log:?}");
            }
            other => panic!("{other:?}"),
        }
        // After Error the FMU refuses further calls until it is reset (FMI's Terminated state).
        assert!(drive.set_real_by_name("inertia", 0.1).is_err());
        drive.reset().unwrap();
        drive.set_real_by_name("inertia", 0.1).unwrap();
    }
}

#[test]
fn state_round_trip_across_instances() {
    for fmu in both() {
        let mut a = initialized(&fmu, "a", &[("position_ref", 0.2)]);
        for k in 0..100 {
            a.do_step(k as f64 * 1e-3, 1e-3).unwrap();
        }
        let state = a.get_state().unwrap();
        let bytes = a.serialize_state(&state).unwrap();
        let mut reference = Vec::new();
        for k in 100..200 {
            a.do_step(k as f64 * 1e-3, 1e-3).unwrap();
            reference.push(a.get_real_by_name("position").unwrap());
        }

        let mut b = initialized(&fmu, "b", &[]);
        let restored = b.deserialize_state(&bytes).unwrap();
        b.set_state(&restored).unwrap();
        let mut replay = Vec::new();
        for k in 100..200 {
            b.do_step(k as f64 * 1e-3, 1e-3).unwrap();
            replay.push(b.get_real_by_name("position").unwrap());
        }
        assert_eq!(
            reference, replay,
            "bit-exact continuation in another instance"
        );

        a.set_state(&state).unwrap();
        a.do_step(0.1, 1e-3).unwrap();
        assert_eq!(a.get_real_by_name("position").unwrap(), reference[0]);
    }
}

#[test]
fn directional_derivative_agrees_with_a_finite_difference() {
    for fmu in both() {
        let mut drive = initialized(&fmu, "dd", &[("position_ref", 0.05)]);
        drive.do_step(0.0, 1e-3).unwrap();
        let vr = |name| fmu.variable(name).unwrap().value_reference;
        let (error, reference) = (vr("following_error"), vr("position_ref"));
        let mut sensitivity = [0.0];
        drive
            .directional_derivative(&[error], &[reference], &[1.0], &mut sensitivity)
            .unwrap();
        let before = drive.get_real_by_name("following_error").unwrap();
        drive.set_real_by_name("position_ref", 0.05 + 1e-6).unwrap();
        let after = drive.get_real_by_name("following_error").unwrap();
        let difference = (after - before) / 1e-6;
        assert!(
            (sensitivity[0] - difference).abs() < 1e-6,
            "{:?}: analytic {} vs finite difference {difference}",
            fmu.model_description().fmi_version,
            sensitivity[0]
        );
    }
}

#[test]
fn integer_and_boolean_outputs_read_back() {
    for fmu in both() {
        let mut drive = initialized(&fmu, "io", &[("position_ref", 0.1)]);
        for k in 0..50 {
            drive.do_step(k as f64 * 1e-3, 1e-3).unwrap();
        }
        let count = drive.get("encoder_count").unwrap();
        let position = drive.get_real_by_name("position_meas").unwrap();
        let quantum = drive.get_real_by_name("encoder_quantum").unwrap();
        match count {
            Value::Integer(n) => assert!((n as f64 * quantum - position).abs() < 1e-12),
            other => panic!("{other:?}"),
        }
        assert!(matches!(drive.get("saturated").unwrap(), Value::Boolean(_)));
    }
}

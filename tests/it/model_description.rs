//! Reading hand-written FMI 2.0 and 3.0 model descriptions, and rejecting malformed ones.

use std::path::Path;

use prrr::harness::model_description::{ParseError, ValueType};
use prrr::harness::{
    Causality, FmiVersion, HarnessError, Initial, ModelDescription, Value, Variability,
};

fn fixture(version: &str) -> ModelDescription {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures")
        .join(version)
        .join("modelDescription.xml");
    ModelDescription::from_file(&path).unwrap()
}

#[test]
fn fmi2_header_capabilities_and_experiment() {
    let md = fixture("fmi2");
    assert_eq!(md.fmi_version, FmiVersion::Fmi2);
    assert_eq!(md.model_name, "lag");
    assert_eq!(md.instantiation_token, "0123456789abcdef");
    assert_eq!(
        md.description.as_deref(),
        Some("First-order lag & step counter")
    );
    let cs = md.co_simulation.as_ref().unwrap();
    assert_eq!(cs.model_identifier, "lag");
    assert!(cs.can_handle_variable_communication_step_size);
    assert!(cs.can_get_and_set_fmu_state);
    assert!(cs.can_serialize_fmu_state);
    assert!(cs.provides_directional_derivatives);
    assert!(!cs.needs_execution_tool);
    let de = md.default_experiment;
    assert_eq!(
        (de.start_time, de.stop_time, de.tolerance, de.step_size),
        (Some(0.0), Some(2.0), Some(1e-6), Some(0.01))
    );
    assert_eq!(md.log_categories, ["logEvents", "logStatusError"]);
}

#[test]
fn fmi2_units_types_and_variables() {
    let md = fixture("fmi2");
    let rad = md.unit("rad").unwrap();
    assert_eq!(rad.base_unit.unwrap().rad, 1);
    assert_eq!(rad.display_units[0].name, "deg");
    assert!((rad.display_units[0].factor - 57.29577951308232).abs() < 1e-12);
    assert_eq!(md.variables.len(), 8);

    let u = md.variable("u").unwrap();
    assert_eq!(u.value_reference, 1);
    assert_eq!(u.value_type, ValueType::Float64);
    assert_eq!(u.causality, Causality::Input);
    assert_eq!(u.variability, Variability::Continuous);
    assert_eq!(u.start, Some(Value::Real(1.0)));
    assert_eq!(u.declared_type.as_deref(), Some("Angle"));
    // unit, min and max are inherited from the declared type
    assert_eq!(u.unit.as_deref(), Some("rad"));
    assert_eq!(u.min, Some(Value::Real(-10.0)));
    assert_eq!(u.max, Some(Value::Real(10.0)));
    assert_eq!(u.description.as_deref(), Some("input angle"));

    let t = md.variable("T").unwrap();
    assert_eq!(t.variability, Variability::Fixed);
    assert_eq!(t.initial, Some(Initial::Exact));
    assert_eq!(t.max, Some(Value::Real(f64::INFINITY)));

    let steps = md.variable("steps").unwrap();
    assert_eq!(steps.value_type, ValueType::Int32);
    assert_eq!(steps.start, Some(Value::Integer(0)));
    assert_eq!(
        md.variable("saturated").unwrap().start,
        Some(Value::Boolean(false))
    );
    assert_eq!(
        md.variable("label").unwrap().start,
        Some(Value::String("lag one".into()))
    );
    let mode = md.variable("mode").unwrap();
    assert_eq!(mode.value_type, ValueType::Enumeration);
    assert_eq!(mode.start, Some(Value::Integer(2)));
}

#[test]
fn fmi2_model_structure_uses_one_based_indices() {
    let md = fixture("fmi2");
    let outputs: Vec<&str> = md.output_variables().map(|v| v.name.as_str()).collect();
    assert_eq!(outputs, ["y", "steps", "saturated"]);
    assert_eq!(md.initial_unknowns, [2]);
}

#[test]
fn fmi3_header_and_capabilities() {
    let md = fixture("fmi3");
    assert_eq!(md.fmi_version, FmiVersion::Fmi3);
    assert_eq!(md.instantiation_token, "fedcba9876543210");
    let cs = md.co_simulation.as_ref().unwrap();
    assert!(cs.can_get_and_set_fmu_state && cs.can_serialize_fmu_state);
    assert!(cs.provides_directional_derivatives);
    assert_eq!(md.default_experiment.tolerance, None);
    assert_eq!(md.default_experiment.step_size, Some(0.01));
}

#[test]
fn fmi3_scalar_types_and_arrays() {
    let md = fixture("fmi3");
    let types: Vec<(&str, ValueType)> = md
        .variables
        .iter()
        .map(|v| (v.name.as_str(), v.value_type))
        .collect();
    assert_eq!(
        types,
        [
            ("time", ValueType::Float64),
            ("u", ValueType::Float64),
            ("y", ValueType::Float64),
            ("T", ValueType::Float64),
            ("steps", ValueType::Int32),
            ("saturated", ValueType::Boolean),
            ("label", ValueType::String),
            ("mode", ValueType::Enumeration),
            ("gain32", ValueType::Float32),
            ("small", ValueType::UInt8),
            ("big", ValueType::Int64),
            ("vec", ValueType::Float64),
        ]
    );
    assert_eq!(md.variable("u").unwrap().unit.as_deref(), Some("rad"));
    assert_eq!(
        md.variable("label").unwrap().start,
        Some(Value::String("lag one".into()))
    );
    assert_eq!(
        md.variable("small").unwrap().start,
        Some(Value::Integer(255))
    );
    assert_eq!(
        md.variable("big").unwrap().start,
        Some(Value::Integer(-9_000_000_000))
    );
    assert_eq!(md.variable("gain32").unwrap().start, Some(Value::Real(1.5)));
    assert!(md.variable("vec").unwrap().is_array);
    assert!(!md.variable("u").unwrap().is_array);
    assert_eq!(
        md.variable("steps").unwrap().variability,
        Variability::Discrete
    );
}

#[test]
fn fmi3_model_structure_uses_value_references() {
    let md = fixture("fmi3");
    let outputs: Vec<&str> = md.output_variables().map(|v| v.name.as_str()).collect();
    assert_eq!(outputs, ["y", "steps", "saturated"]);
    assert_eq!(md.initial_unknowns, [2]);
}

/// The FMI 2 fixture with one substitution applied.
fn fmi2_with(from: &str, to: &str) -> Result<ModelDescription, ParseError> {
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/fmi2/modelDescription.xml"),
    )
    .unwrap();
    assert!(text.contains(from), "fixture lacks {from:?}");
    ModelDescription::parse(&text.replacen(from, to, 1))
}

fn invalid_message(result: Result<ModelDescription, ParseError>) -> String {
    match result {
        Err(ParseError::Invalid(message)) => message,
        other => panic!("expected an invalid-description error, got {other:?}"),
    }
}

#[test]
fn malformed_xml_is_an_xml_error() {
    assert!(matches!(
        fmi2_with("</ModelVariables>", "</ModelVariable>"),
        Err(ParseError::Xml(_))
    ));
    assert!(matches!(
        ModelDescription::parse("<fmiModelDescription fmiVersion=\"2.0\">"),
        Err(ParseError::Xml(_))
    ));
    assert!(matches!(
        ModelDescription::parse(""),
        Err(ParseError::Xml(_))
    ));
}

#[test]
fn semantic_errors_name_the_element_and_attribute() {
    let message = invalid_message(fmi2_with(
        "valueReference=\"3\"",
        "valueReference=\"three\"",
    ));
    assert!(message.contains("ScalarVariable name=\"T\""), "{message}");
    assert!(message.contains("valueReference"), "{message}");

    let message = invalid_message(fmi2_with(" guid=\"0123456789abcdef\"", ""));
    assert!(message.contains("guid"), "{message}");

    let message = invalid_message(fmi2_with("causality=\"input\"", "causality=\"sideways\""));
    assert!(message.contains("sideways"), "{message}");

    let message = invalid_message(fmi2_with("start=\"0.5\"", "start=\"half\""));
    assert!(
        message.contains("start") && message.contains("half"),
        "{message}"
    );

    let message = invalid_message(fmi2_with(
        "<Unknown index=\"5\"/>",
        "<Unknown index=\"99\"/>",
    ));
    assert!(message.contains("99"), "{message}");

    let message = invalid_message(fmi2_with(
        "declaredType=\"Angle\" start=\"1\"",
        "declaredType=\"Nope\"",
    ));
    assert!(message.contains("Nope"), "{message}");

    let message = invalid_message(fmi2_with("name=\"steps\"", "name=\"y\""));
    assert!(message.contains("used twice"), "{message}");

    let message = invalid_message(fmi2_with("stepSize=\"0.01\"", "stepSize=\"-1\""));
    assert!(message.contains("stepSize"), "{message}");
}

#[test]
fn unknown_versions_and_roots_are_rejected() {
    assert_eq!(
        fmi2_with("fmiVersion=\"2.0\"", "fmiVersion=\"1.0\"").unwrap_err(),
        ParseError::UnsupportedVersion("1.0".into())
    );
    assert!(matches!(
        ModelDescription::parse("<other fmiVersion=\"2.0\"/>"),
        Err(ParseError::Invalid(_))
    ));
}

#[test]
fn missing_file_is_an_io_error() {
    let err =
        ModelDescription::from_file(Path::new("/nonexistent/modelDescription.xml")).unwrap_err();
    assert!(matches!(err, HarnessError::Io { .. }), "{err}");
}

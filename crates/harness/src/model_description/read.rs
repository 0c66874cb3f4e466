//! Typed attribute readers and the parts both FMI versions share. Every error names the element,
//! its line and the attribute.

use super::xml_tree::Element;
use super::{
    BaseUnit, Causality, CoSimulation, ContinuousState, DefaultExperiment, DisplayUnit, FmiVersion,
    Initial, ModelDescription, ModelExchange, ParseError, ScalarVariable, TypeDefinition,
    UnitDefinition, Value, ValueError, ValueType, Variability,
};

pub type Parsed<T> = Result<T, ParseError>;

/// "line 12: <ScalarVariable name="x">" — where an error was found.
pub fn at(element: &Element) -> String {
    match element.attribute("name") {
        Some(name) => format!("line {}: <{} name={name:?}>", element.line, element.name),
        None => format!("line {}: <{}>", element.line, element.name),
    }
}

pub fn invalid(element: &Element, message: impl std::fmt::Display) -> ParseError {
    ParseError::Invalid(format!("{}: {message}", at(element)))
}

pub fn required<'a>(element: &'a Element, attribute: &str) -> Parsed<&'a str> {
    element
        .attribute(attribute)
        .ok_or_else(|| invalid(element, format!("missing attribute {attribute}")))
}

pub fn optional_string(element: &Element, attribute: &str) -> Option<String> {
    element.attribute(attribute).map(str::to_owned)
}

/// An `xs:double`: Rust's float syntax plus the schema's `INF`, `-INF` and `NaN`.
pub fn float(text: &str) -> Result<f64, ValueError> {
    match text.trim() {
        "INF" | "+INF" => Ok(f64::INFINITY),
        "-INF" => Ok(f64::NEG_INFINITY),
        "NaN" => Ok(f64::NAN),
        t => t.parse().map_err(|_| ValueError::NotNumber(t.to_owned())),
    }
}

pub fn optional_f64(element: &Element, attribute: &str) -> Parsed<Option<f64>> {
    element
        .attribute(attribute)
        .map(|text| {
            float(text).map_err(|e| invalid(element, format!("attribute {attribute}: {e}")))
        })
        .transpose()
}

pub fn f64_or(element: &Element, attribute: &str, default: f64) -> Parsed<f64> {
    Ok(optional_f64(element, attribute)?.unwrap_or(default))
}

pub fn i32_or(element: &Element, attribute: &str, default: i32) -> Parsed<i32> {
    element.attribute(attribute).map_or(Ok(default), |text| {
        text.trim().parse().map_err(|_| {
            invalid(
                element,
                format!("attribute {attribute}: {text:?} is not an integer"),
            )
        })
    })
}

pub fn bool_or(element: &Element, attribute: &str, default: bool) -> Parsed<bool> {
    match element.attribute(attribute).map(str::trim) {
        None => Ok(default),
        Some("true" | "1") => Ok(true),
        Some("false" | "0") => Ok(false),
        Some(other) => Err(invalid(
            element,
            format!("attribute {attribute}: {other:?} is not a boolean"),
        )),
    }
}

pub fn value_reference(element: &Element) -> Parsed<u32> {
    let text = required(element, "valueReference")?;
    text.trim().parse().map_err(|_| {
        invalid(
            element,
            format!("valueReference {text:?} is not an unsigned 32-bit integer"),
        )
    })
}

pub fn optional_value(
    element: &Element,
    attribute: &str,
    value_type: ValueType,
) -> Parsed<Option<Value>> {
    element
        .attribute(attribute)
        .map(|text| {
            Value::parse(value_type, text)
                .map_err(|e| invalid(element, format!("attribute {attribute}: {e}")))
        })
        .transpose()
}

fn causality(element: &Element) -> Parsed<Causality> {
    let text = element.attribute("causality").unwrap_or("local");
    Causality::from_attribute(text)
        .ok_or_else(|| invalid(element, format!("unknown causality {text:?}")))
}

fn variability(element: &Element, value_type: ValueType) -> Parsed<Variability> {
    let default = match value_type {
        ValueType::Float64 | ValueType::Float32 => Variability::Continuous,
        _ => Variability::Discrete,
    };
    element
        .attribute("variability")
        .map_or(Ok(default), |text| {
            Variability::from_attribute(text)
                .ok_or_else(|| invalid(element, format!("unknown variability {text:?}")))
        })
}

fn initial(element: &Element) -> Parsed<Option<Initial>> {
    element
        .attribute("initial")
        .map(|text| {
            Initial::from_attribute(text)
                .ok_or_else(|| invalid(element, format!("unknown initial {text:?}")))
        })
        .transpose()
}

/// Builds a variable from the attributes both versions share. `outer` carries name, causality,
/// …; `typed` carries start, unit, min, max (the same element in FMI 3, the type child in FMI 2).
pub fn variable(
    outer: &Element,
    typed: &Element,
    value_type: ValueType,
    types: &[TypeDefinition],
) -> Parsed<ScalarVariable> {
    let declared_type = optional_string(typed, "declaredType");
    let declared = match &declared_type {
        Some(name) => Some(
            types
                .iter()
                .find(|t| &t.name == name)
                .ok_or_else(|| invalid(outer, format!("declaredType {name:?} is not defined")))?,
        ),
        None => None,
    };
    let inherited = |own: Option<Value>, from: fn(&TypeDefinition) -> &Option<Value>| {
        own.or_else(|| declared.and_then(|t| from(t).clone()))
    };
    Ok(ScalarVariable {
        name: required(outer, "name")?.to_owned(),
        value_reference: value_reference(outer)?,
        value_type,
        causality: causality(outer)?,
        variability: variability(outer, value_type)?,
        initial: initial(outer)?,
        start: optional_value(typed, "start", value_type)?,
        unit: optional_string(typed, "unit").or_else(|| declared.and_then(|t| t.unit.clone())),
        min: inherited(optional_value(typed, "min", value_type)?, |t| &t.min),
        max: inherited(optional_value(typed, "max", value_type)?, |t| &t.max),
        declared_type,
        description: optional_string(outer, "description"),
        is_array: false,
        derivative_order: 0,
        derivative_of: None,
    })
}

/// A type definition's name, unit, min and max, read from the element carrying them.
pub fn type_definition(
    named: &Element,
    typed: &Element,
    value_type: ValueType,
) -> Parsed<TypeDefinition> {
    Ok(TypeDefinition {
        name: required(named, "name")?.to_owned(),
        value_type,
        unit: optional_string(typed, "unit"),
        min: optional_value(typed, "min", value_type)?,
        max: optional_value(typed, "max", value_type)?,
    })
}

pub fn default_experiment(root: &Element) -> Parsed<DefaultExperiment> {
    let Some(e) = root.child("DefaultExperiment") else {
        return Ok(DefaultExperiment::default());
    };
    let experiment = DefaultExperiment {
        start_time: optional_f64(e, "startTime")?,
        stop_time: optional_f64(e, "stopTime")?,
        tolerance: optional_f64(e, "tolerance")?,
        step_size: optional_f64(e, "stepSize")?,
    };
    if let Some(h) = experiment.step_size {
        if !(h > 0.0 && h.is_finite()) {
            return Err(invalid(e, format!("stepSize {h} is not a positive number")));
        }
    }
    Ok(experiment)
}

pub fn unit_definitions(root: &Element) -> Parsed<Vec<UnitDefinition>> {
    let Some(units) = root.child("UnitDefinitions") else {
        return Ok(Vec::new());
    };
    units
        .children_named("Unit")
        .map(|unit| {
            let base_unit = unit
                .child("BaseUnit")
                .map(|b| -> Parsed<BaseUnit> {
                    Ok(BaseUnit {
                        kg: i32_or(b, "kg", 0)?,
                        m: i32_or(b, "m", 0)?,
                        s: i32_or(b, "s", 0)?,
                        a: i32_or(b, "A", 0)?,
                        k: i32_or(b, "K", 0)?,
                        mol: i32_or(b, "mol", 0)?,
                        cd: i32_or(b, "cd", 0)?,
                        rad: i32_or(b, "rad", 0)?,
                        factor: f64_or(b, "factor", 1.0)?,
                        offset: f64_or(b, "offset", 0.0)?,
                    })
                })
                .transpose()?;
            let display_units = unit
                .children_named("DisplayUnit")
                .map(|d| {
                    Ok(DisplayUnit {
                        name: required(d, "name")?.to_owned(),
                        factor: f64_or(d, "factor", 1.0)?,
                        offset: f64_or(d, "offset", 0.0)?,
                    })
                })
                .collect::<Parsed<_>>()?;
            Ok(UnitDefinition {
                name: required(unit, "name")?.to_owned(),
                base_unit,
                display_units,
            })
        })
        .collect()
}

pub fn log_categories(root: &Element) -> Parsed<Vec<String>> {
    root.child("LogCategories").map_or(Ok(Vec::new()), |c| {
        c.children_named("Category")
            .map(|cat| required(cat, "name").map(str::to_owned))
            .collect()
    })
}

/// How one FMI version spells what both versions have.
pub struct Spelling {
    pub version: FmiVersion,
    /// `guid` (FMI 2) or `instantiationToken` (FMI 3).
    pub token: &'static str,
    pub capabilities: CapabilityNames,
}

/// What each version's parser reads its own way.
pub struct VersionParts {
    pub types: Vec<TypeDefinition>,
    pub variables: Vec<ScalarVariable>,
    pub outputs: Vec<usize>,
    pub initial_unknowns: Vec<usize>,
    /// The derivatives of the continuous states, in the state vector's order.
    pub derivatives: Vec<usize>,
    pub number_of_event_indicators: usize,
}

/// The model description: the root's attributes and the elements both versions write alike,
/// with `parts` read by the version's parser.
pub fn model_description(
    root: &Element,
    version: &str,
    spelling: &Spelling,
    parts: VersionParts,
) -> Parsed<ModelDescription> {
    Ok(ModelDescription {
        fmi_version: spelling.version,
        fmi_version_string: version.to_owned(),
        model_name: required(root, "modelName")?.to_owned(),
        instantiation_token: required(root, spelling.token)?.to_owned(),
        description: optional_string(root, "description"),
        generation_tool: optional_string(root, "generationTool"),
        co_simulation: co_simulation(root, &spelling.capabilities)?,
        model_exchange: model_exchange(root, spelling)?,
        continuous_states: continuous_states(&parts.variables, &parts.derivatives)?,
        number_of_event_indicators: parts.number_of_event_indicators,
        default_experiment: default_experiment(root)?,
        unit_definitions: unit_definitions(root)?,
        type_definitions: parts.types,
        log_categories: log_categories(root)?,
        variables: parts.variables,
        outputs: parts.outputs,
        initial_unknowns: parts.initial_unknowns,
    })
}

/// How each version spells the capability flags that differ.
pub struct CapabilityNames {
    pub get_and_set_state: &'static str,
    pub serialize_state: &'static str,
    pub directional_derivatives: &'static str,
}

/// The `<CoSimulation>` element.
pub fn co_simulation(root: &Element, names: &CapabilityNames) -> Parsed<Option<CoSimulation>> {
    let Some(cs) = root.child("CoSimulation") else {
        return Ok(None);
    };
    Ok(Some(CoSimulation {
        model_identifier: required(cs, "modelIdentifier")?.to_owned(),
        can_handle_variable_communication_step_size: bool_or(
            cs,
            "canHandleVariableCommunicationStepSize",
            false,
        )?,
        can_get_and_set_fmu_state: bool_or(cs, names.get_and_set_state, false)?,
        can_serialize_fmu_state: bool_or(cs, names.serialize_state, false)?,
        provides_directional_derivatives: bool_or(cs, names.directional_derivatives, false)?,
        needs_execution_tool: bool_or(cs, "needsExecutionTool", false)?,
        can_be_instantiated_only_once_per_process: bool_or(
            cs,
            "canBeInstantiatedOnlyOncePerProcess",
            false,
        )?,
        has_event_mode: bool_or(cs, "hasEventMode", false)?,
        can_interpolate_inputs: bool_or(cs, "canInterpolateInputs", false)?,
        max_output_derivative_order: u32_or(cs, "maxOutputDerivativeOrder", 0)?,
    }))
}

/// The `<ModelExchange>` element.
pub fn model_exchange(root: &Element, spelling: &Spelling) -> Parsed<Option<ModelExchange>> {
    let Some(me) = root.child("ModelExchange") else {
        return Ok(None);
    };
    let names = &spelling.capabilities;
    let needs_completed_integrator_step = match spelling.version {
        FmiVersion::Fmi2 => !bool_or(me, "completedIntegratorStepNotNeeded", false)?,
        FmiVersion::Fmi3 => bool_or(me, "needsCompletedIntegratorStep", false)?,
    };
    Ok(Some(ModelExchange {
        model_identifier: required(me, "modelIdentifier")?.to_owned(),
        needs_completed_integrator_step,
        can_get_and_set_fmu_state: bool_or(me, names.get_and_set_state, false)?,
        can_serialize_fmu_state: bool_or(me, names.serialize_state, false)?,
        provides_directional_derivatives: bool_or(me, names.directional_derivatives, false)?,
        needs_execution_tool: bool_or(me, "needsExecutionTool", false)?,
        can_be_instantiated_only_once_per_process: bool_or(
            me,
            "canBeInstantiatedOnlyOncePerProcess",
            false,
        )?,
    }))
}

/// The continuous states of the listed derivatives: each must be a Float64 variable naming its
/// state in `derivative`.
fn continuous_states(
    variables: &[ScalarVariable],
    derivatives: &[usize],
) -> Parsed<Vec<ContinuousState>> {
    derivatives
        .iter()
        .map(|&derivative| {
            let v = &variables[derivative];
            match v.derivative_of {
                Some(state) if v.value_type == ValueType::Float64 => {
                    Ok(ContinuousState { state, derivative })
                }
                _ => Err(ParseError::Invalid(format!(
                    "{:?} is listed as a state derivative but is no Float64 variable with a \
                     derivative attribute",
                    v.name
                ))),
            }
        })
        .collect()
}

/// An `xs:unsignedInt` attribute, `default` when absent.
pub fn u32_or(element: &Element, attribute: &str, default: u32) -> Parsed<u32> {
    match element.attribute(attribute) {
        None => Ok(default),
        Some(text) => text.trim().parse().map_err(|_| {
            invalid(
                element,
                format!("attribute {attribute}: {text:?} is not an unsigned integer"),
            )
        }),
    }
}

/// Each variable's derivative order from `<VendorAnnotations><Tool name="org.prrr">
/// <Derivatives><Variable name="…" order="n"/>` ([`ScalarVariable::derivative_order`]); the
/// variables it does not name keep 0.
pub fn derivative_orders(root: &Element, variables: &mut [ScalarVariable]) -> Parsed<()> {
    let Some(annotations) = root.child("VendorAnnotations") else {
        return Ok(());
    };
    for tool in annotations.children_named("Tool") {
        if tool.attribute("name") != Some("org.prrr") {
            continue;
        }
        let Some(list) = tool.child("Derivatives") else {
            continue;
        };
        for entry in list.children_named("Variable") {
            let name = required(entry, "name")?;
            let order = u32_or(entry, "order", 0)?;
            match variables.iter_mut().find(|v| v.name == name) {
                Some(v) => v.derivative_order = order,
                None => {
                    return Err(invalid(
                        entry,
                        format!("derivative order of {name:?}, which is no variable"),
                    ))
                }
            }
        }
    }
    Ok(())
}

/// Rejects two variables with one name (value references may be shared: FMI 2 aliases).
pub fn check_unique_names(variables: &[ScalarVariable]) -> Parsed<()> {
    let mut names = std::collections::HashSet::new();
    match variables.iter().find(|v| !names.insert(v.name.as_str())) {
        Some(v) => Err(ParseError::Invalid(format!(
            "variable name {:?} is used twice",
            v.name
        ))),
        None => Ok(()),
    }
}

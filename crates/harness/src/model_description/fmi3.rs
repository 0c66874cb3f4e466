//! FMI 3.0 specifics: one element per type (`<Float64>`, `<Int32>`, …), string start values as
//! `<Start>` children, `ModelStructure` by value reference.

use std::collections::HashMap;

use super::read::{self, invalid, Parsed, VersionParts};
use super::xml_tree::Element;
use super::{FmiVersion, ModelDescription, Value, ValueType};

fn value_type(name: &str) -> Option<ValueType> {
    Some(match name {
        "Float64" => ValueType::Float64,
        "Float32" => ValueType::Float32,
        "Int8" => ValueType::Int8,
        "UInt8" => ValueType::UInt8,
        "Int16" => ValueType::Int16,
        "UInt16" => ValueType::UInt16,
        "Int32" => ValueType::Int32,
        "UInt32" => ValueType::UInt32,
        "Int64" => ValueType::Int64,
        "UInt64" => ValueType::UInt64,
        "Boolean" => ValueType::Boolean,
        "String" => ValueType::String,
        "Enumeration" => ValueType::Enumeration,
        "Binary" => ValueType::Binary,
        "Clock" => ValueType::Clock,
        _ => return None,
    })
}

pub fn parse(root: &Element, version: &str) -> Parsed<ModelDescription> {
    let types = root
        .child("TypeDefinitions")
        .map_or(Ok(Vec::new()), |defs| {
            defs.children
                .iter()
                .filter_map(|d| {
                    let t = d.name.strip_suffix("Type").and_then(value_type)?;
                    Some(read::type_definition(d, d, t))
                })
                .collect::<Parsed<Vec<_>>>()
        })?;
    let mut variables = Vec::new();
    let mut elements = Vec::new();
    if let Some(list) = root.child("ModelVariables") {
        for element in &list.children {
            let Some(t) = value_type(&element.name) else {
                continue;
            };
            elements.push(element);
            let mut variable = read::variable(element, element, t, &types)?;
            variable.is_array = element.child("Dimension").is_some();
            if t == ValueType::String && !variable.is_array {
                if let Some(start) = element.child("Start") {
                    let text = read::required(start, "value")?;
                    variable.start = Some(Value::String(text.to_owned()));
                }
            }
            variables.push(variable);
        }
    }
    read::check_unique_names(&variables)?;
    let mut by_reference = HashMap::new();
    for (index, v) in variables.iter().enumerate() {
        if by_reference.insert(v.value_reference, index).is_some() {
            return Err(super::ParseError::Invalid(format!(
                "value reference {} is used by more than one variable",
                v.value_reference
            )));
        }
    }
    // `derivative` names the state by value reference.
    for (variable, element) in variables.iter_mut().zip(&elements) {
        if let Some(text) = element.attribute("derivative") {
            let state = text
                .trim()
                .parse::<u32>()
                .ok()
                .and_then(|vr| by_reference.get(&vr));
            variable.derivative_of = Some(*state.ok_or_else(|| {
                invalid(
                    element,
                    format!("derivative {text:?} is no variable's value reference"),
                )
            })?);
        }
    }
    let structure = root.child("ModelStructure");
    let unknowns = |kind: &str| -> Parsed<Vec<usize>> {
        let Some(structure) = structure else {
            return Ok(Vec::new());
        };
        structure
            .children_named(kind)
            .map(|unknown| {
                let vr = read::value_reference(unknown)?;
                by_reference.get(&vr).copied().ok_or_else(|| {
                    invalid(unknown, format!("no variable has value reference {vr}"))
                })
            })
            .collect()
    };
    let outputs = unknowns("Output")?;
    let initial_unknowns = unknowns("InitialUnknown")?;
    let derivatives = unknowns("ContinuousStateDerivative")?;
    let number_of_event_indicators = unknowns("EventIndicator")?.len();
    let parts = VersionParts {
        types,
        variables,
        outputs,
        initial_unknowns,
        derivatives,
        number_of_event_indicators,
    };
    read::model_description(root, version, &SPELLING, parts)
}

const SPELLING: read::Spelling = read::Spelling {
    version: FmiVersion::Fmi3,
    token: "instantiationToken",
    capabilities: read::CapabilityNames {
        get_and_set_state: "canGetAndSetFMUState",
        serialize_state: "canSerializeFMUState",
        directional_derivatives: "providesDirectionalDerivatives",
    },
};

//! FMI 2.0 specifics: one `<ScalarVariable>` with a type child, 1-based `ModelStructure` indices.

use super::read::{self, invalid, required, Parsed, VersionParts};
use super::xml_tree::Element;
use super::{FmiVersion, ModelDescription, TypeDefinition, ValueType};

fn value_type(name: &str) -> Option<ValueType> {
    Some(match name {
        "Real" => ValueType::Float64,
        "Integer" => ValueType::Int32,
        "Boolean" => ValueType::Boolean,
        "String" => ValueType::String,
        "Enumeration" => ValueType::Enumeration,
        _ => return None,
    })
}

/// The type child (`<Real>`, `<Integer>`, …) of a `ScalarVariable` or `SimpleType`.
fn typed_child(element: &Element) -> Parsed<(&Element, ValueType)> {
    element
        .children
        .iter()
        .find_map(|c| value_type(&c.name).map(|t| (c, t)))
        .ok_or_else(|| {
            invalid(
                element,
                "no type element (Real, Integer, Boolean, String, Enumeration)",
            )
        })
}

/// A `<Real derivative="n">`'s state, as a 0-based index (`n` is 1-based among the `count`
/// `<ScalarVariable>`s).
fn state_index(typed: &Element, count: usize) -> Parsed<Option<usize>> {
    let Some(text) = typed.attribute("derivative") else {
        return Ok(None);
    };
    match text.trim().parse::<usize>() {
        Ok(i) if (1..=count).contains(&i) => Ok(Some(i - 1)),
        _ => Err(invalid(
            typed,
            format!("derivative {text:?} is not a 1-based index into the {count} model variables"),
        )),
    }
}

pub fn parse(root: &Element, version: &str) -> Parsed<ModelDescription> {
    let types = root
        .child("TypeDefinitions")
        .map_or(Ok(Vec::new()), |defs| {
            defs.children_named("SimpleType")
                .map(|simple| {
                    let (typed, t) = typed_child(simple)?;
                    read::type_definition(simple, typed, t)
                })
                .collect::<Parsed<Vec<TypeDefinition>>>()
        })?;
    let variables = match root.child("ModelVariables") {
        Some(list) => {
            let count = list.children_named("ScalarVariable").count();
            list.children_named("ScalarVariable")
                .map(|sv| {
                    let (typed, t) = typed_child(sv)?;
                    let mut variable = read::variable(sv, typed, t, &types)?;
                    variable.derivative_of = state_index(typed, count)?;
                    Ok(variable)
                })
                .collect::<Parsed<Vec<_>>>()?
        }
        None => Vec::new(),
    };
    let mut variables = variables;
    read::derivative_orders(root, &mut variables)?;
    read::check_unique_names(&variables)?;
    let structure = root.child("ModelStructure");
    let unknowns = |list: &str| -> Parsed<Vec<usize>> {
        let Some(list) = structure.and_then(|s| s.child(list)) else {
            return Ok(Vec::new());
        };
        list.children_named("Unknown")
            .map(|unknown| {
                let text = required(unknown, "index")?;
                match text.trim().parse::<usize>() {
                    Ok(i) if (1..=variables.len()).contains(&i) => Ok(i - 1),
                    _ => Err(invalid(
                        unknown,
                        format!(
                            "index {text:?} is not a 1-based index into the {} model variables",
                            variables.len()
                        ),
                    )),
                }
            })
            .collect()
    };
    let outputs = unknowns("Outputs")?;
    let initial_unknowns = unknowns("InitialUnknowns")?;
    let derivatives = unknowns("Derivatives")?;
    let number_of_event_indicators = read::u32_or(root, "numberOfEventIndicators", 0)? as usize;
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
    version: FmiVersion::Fmi2,
    token: "guid",
    capabilities: read::CapabilityNames {
        get_and_set_state: "canGetAndSetFMUstate",
        serialize_state: "canSerializeFMUstate",
        directional_derivatives: "providesDirectionalDerivative",
    },
};

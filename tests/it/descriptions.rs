//! The checked-in model descriptions are current, and every rendered description is a sane FMI
//! interface: unique names, legal triples, start values where required, units defined, the right
//! ModelStructure sets (FMI 2: 1-based indices, FMI 3: value references), one independent `time`.
//!
//! Regenerate the checked-in files with `prrr package --write-descriptions` or
//! `PRRR_WRITE_DESCRIPTIONS=1 cargo test --release --test it descriptions::`.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use prrr::fmi::description::FmiVersion;
use prrr::package::description_file_name;
use quick_xml::events::Event;
use quick_xml::Reader;

#[test]
fn checked_in_descriptions_are_current() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("modelDescription");
    if std::env::var_os("PRRR_WRITE_DESCRIPTIONS").is_some() {
        prrr::package::write_descriptions(&dir).unwrap();
    }
    for p in prrr::models::catalog().models() {
        for version in FmiVersion::BOTH {
            let path = dir.join(description_file_name(p, version));
            let on_disk = std::fs::read_to_string(&path).unwrap_or_default();
            assert!(
                on_disk == p.rendered(version).xml,
                "{} is stale: run `prrr package --write-descriptions` (or \
                 PRRR_WRITE_DESCRIPTIONS=1 cargo test --release --test it descriptions::) and commit it",
                path.display()
            );
        }
    }
}

/// One parsed element: name and attributes.
#[derive(Debug, Clone)]
struct Element {
    path: String,
    name: String,
    attrs: BTreeMap<String, String>,
}

fn parse(xml: &str) -> Vec<Element> {
    let mut reader = Reader::from_str(xml);
    let mut stack: Vec<String> = Vec::new();
    let mut out = Vec::new();
    loop {
        match reader.read_event().expect("well-formed XML") {
            Event::Start(e) => {
                out.push(element(&stack, &e));
                stack.push(String::from_utf8_lossy(e.name().as_ref().as_bytes()).into_owned());
            }
            Event::Empty(e) => out.push(element(&stack, &e)),
            Event::End(_) => {
                stack.pop();
            }
            Event::Eof => break,
            _ => {}
        }
    }
    out
}

fn element(stack: &[String], e: &quick_xml::events::BytesStart) -> Element {
    Element {
        path: stack.join("/"),
        name: String::from_utf8_lossy(e.name().as_ref().as_bytes()).into_owned(),
        attrs: e
            .attributes()
            .map(|a| {
                let a = a.unwrap();
                (
                    String::from_utf8_lossy(a.key.as_ref().as_bytes()).into_owned(),
                    a.normalized_value(quick_xml::XmlVersion::Implicit1_0)
                        .unwrap()
                        .into_owned(),
                )
            })
            .collect(),
    }
}

/// A variable as read back from the XML.
#[derive(Debug, Clone)]
struct Var {
    name: String,
    vr: u32,
    causality: String,
    variability: String,
    initial: Option<String>,
    start: Option<String>,
    unit: Option<String>,
    display_unit: Option<String>,
    /// Model Exchange: the state this variable is the derivative of.
    derivative: Option<String>,
}

fn variables(elements: &[Element], version: FmiVersion) -> Vec<Var> {
    let mut vars = Vec::new();
    for (i, e) in elements.iter().enumerate() {
        let is_var = match version {
            FmiVersion::Fmi2 => e.name == "ScalarVariable",
            FmiVersion::Fmi3 => e.path == "fmiModelDescription/ModelVariables",
        };
        if !is_var {
            continue;
        }
        let typed = match version {
            FmiVersion::Fmi2 => &elements[i + 1],
            FmiVersion::Fmi3 => e,
        };
        vars.push(Var {
            name: e.attrs["name"].clone(),
            vr: e.attrs["valueReference"].parse().unwrap(),
            causality: e.attrs.get("causality").cloned().unwrap_or("local".into()),
            variability: e
                .attrs
                .get("variability")
                .cloned()
                .unwrap_or("continuous".into()),
            initial: e.attrs.get("initial").cloned(),
            start: typed.attrs.get("start").cloned(),
            unit: typed
                .attrs
                .get("unit")
                .cloned()
                .or_else(|| declared(elements, typed, "unit")),
            display_unit: typed
                .attrs
                .get("displayUnit")
                .cloned()
                .or_else(|| declared(elements, typed, "displayUnit")),
            derivative: typed.attrs.get("derivative").cloned(),
        });
    }
    vars
}

/// An attribute of the FMI 3 type definition named by `e`'s `declaredType`.
fn declared(elements: &[Element], e: &Element, attr: &str) -> Option<String> {
    let name = e.attrs.get("declaredType")?;
    let t = elements
        .iter()
        .find(|t| t.path.ends_with("TypeDefinitions") && &t.attrs["name"] == name)
        .unwrap_or_else(|| panic!("declaredType {name} is not defined"));
    t.attrs.get(attr).cloned()
}

/// The effective initial (explicit or the standard's default).
fn initial(v: &Var) -> Option<&str> {
    if let Some(i) = &v.initial {
        return Some(i);
    }
    match (v.causality.as_str(), v.variability.as_str()) {
        (_, "constant") | ("parameter", _) => Some("exact"),
        ("calculatedParameter" | "output" | "local", _) => Some("calculated"),
        _ => None,
    }
}

fn legal(c: &str, v: &str, i: Option<&str>) -> bool {
    matches!(
        (c, v, i),
        ("parameter", "fixed" | "tunable", Some("exact"))
            | (
                "calculatedParameter",
                "fixed" | "tunable",
                Some("calculated" | "approx")
            )
            | ("input", "discrete" | "continuous", None)
            | ("output", "constant", Some("exact"))
            | ("output", "discrete" | "continuous", Some(_))
            | ("local", "discrete" | "continuous", Some(_))
            | ("independent", "continuous", None)
    )
}

#[test]
fn descriptions_are_sane_fmi_interfaces() {
    for p in prrr::models::catalog().models() {
        for version in FmiVersion::BOTH {
            let rendered = p.rendered(version);
            let elements = parse(&rendered.xml);
            let root = &elements[0];
            let token_attr = if version == FmiVersion::Fmi2 {
                "guid"
            } else {
                "instantiationToken"
            };
            assert_eq!(root.attrs[token_attr], rendered.token);
            assert!(!rendered.token.contains('{') && rendered.token.len() == 32);
            let cs = elements.iter().find(|e| e.name == "CoSimulation").unwrap();
            assert_eq!(cs.attrs["modelIdentifier"], p.info().model_identifier);

            let vars = variables(&elements, version);
            assert_eq!(vars.len(), p.variables.len());
            let names: BTreeSet<_> = vars.iter().map(|v| v.name.clone()).collect();
            let vrs: BTreeSet<_> = vars.iter().map(|v| v.vr).collect();
            assert_eq!(names.len(), vars.len(), "unique names");
            assert_eq!(vrs.len(), vars.len(), "unique value references");
            let independent: Vec<_> = vars
                .iter()
                .filter(|v| v.causality == "independent")
                .collect();
            assert_eq!(independent.len(), 1);
            assert_eq!(independent[0].name, "time");

            let units: BTreeMap<String, BTreeSet<String>> = elements
                .iter()
                .enumerate()
                .filter(|(_, e)| e.name == "Unit")
                .map(|(i, e)| {
                    let displays = elements[i + 1..]
                        .iter()
                        .take_while(|d| d.name != "Unit" && d.path.ends_with("/Unit"))
                        .filter(|d| d.name == "DisplayUnit")
                        .map(|d| d.attrs["name"].clone())
                        .collect();
                    (e.attrs["name"].clone(), displays)
                })
                .collect();
            for v in &vars {
                let i = initial(v);
                assert!(
                    legal(&v.causality, &v.variability, i),
                    "{}: illegal triple",
                    v.name
                );
                let needs_start = v.causality == "input" || matches!(i, Some("exact" | "approx"));
                assert_eq!(v.start.is_some(), needs_start, "{}: start", v.name);
                if let Some(u) = &v.unit {
                    let displays = units
                        .get(u)
                        .unwrap_or_else(|| panic!("{}: unit {u} undefined", v.name));
                    if let Some(d) = &v.display_unit {
                        assert!(displays.contains(d), "{}: display unit {d}", v.name);
                    }
                }
            }

            // ModelStructure: outputs in order, then initial unknowns, exactly the expected sets.
            let structure: Vec<&Element> = elements
                .iter()
                .filter(|e| e.path.contains("ModelStructure"))
                .collect();
            let position = |name: &str| vars.iter().position(|v| v.name == name).unwrap() + 1;
            let expected_outputs: Vec<&Var> =
                vars.iter().filter(|v| v.causality == "output").collect();
            let expected_initial: Vec<&Var> = vars
                .iter()
                .filter(|v| {
                    (v.causality == "output" && matches!(initial(v), Some("approx" | "calculated")))
                        || v.causality == "calculatedParameter"
                        // Model Exchange's state derivatives.
                        || v.derivative.is_some()
                })
                .collect();
            let (outputs, initials): (Vec<String>, Vec<String>) = match version {
                FmiVersion::Fmi2 => (
                    structure
                        .iter()
                        .filter(|e| e.path.ends_with("Outputs"))
                        .map(|e| e.attrs["index"].clone())
                        .collect(),
                    structure
                        .iter()
                        .filter(|e| e.path.ends_with("InitialUnknowns"))
                        .map(|e| e.attrs["index"].clone())
                        .collect(),
                ),
                FmiVersion::Fmi3 => (
                    structure
                        .iter()
                        .filter(|e| e.name == "Output")
                        .map(|e| e.attrs["valueReference"].clone())
                        .collect(),
                    structure
                        .iter()
                        .filter(|e| e.name == "InitialUnknown")
                        .map(|e| e.attrs["valueReference"].clone())
                        .collect(),
                ),
            };
            let key = |v: &&Var| match version {
                FmiVersion::Fmi2 => position(&v.name).to_string(),
                FmiVersion::Fmi3 => v.vr.to_string(),
            };
            assert_eq!(
                outputs,
                expected_outputs.iter().map(key).collect::<Vec<_>>()
            );
            assert_eq!(
                initials,
                expected_initial.iter().map(key).collect::<Vec<_>>()
            );
            // Output dependencies name inputs and continuous states (the variables a
            // derivative refers to), in ascending order.
            let states: Vec<&String> = vars.iter().filter_map(|v| v.derivative.as_ref()).collect();
            for e in structure
                .iter()
                .filter(|e| e.name == "Output" || e.path.ends_with("Outputs"))
            {
                let deps: Vec<u32> = e.attrs["dependencies"]
                    .split_whitespace()
                    .map(|d| d.parse().unwrap())
                    .collect();
                assert!(deps.windows(2).all(|w| w[0] < w[1]), "{deps:?}");
                for d in deps.iter().map(u32::to_string) {
                    let dep = match version {
                        FmiVersion::Fmi2 => &vars[d.parse::<usize>().unwrap() - 1],
                        FmiVersion::Fmi3 => vars.iter().find(|v| v.vr.to_string() == d).unwrap(),
                    };
                    assert!(
                        dep.causality == "input" || states.contains(&&d),
                        "dependency {d} is neither an input nor a state"
                    );
                }
            }
            let experiment = elements
                .iter()
                .find(|e| e.name == "DefaultExperiment")
                .unwrap();
            assert!(experiment.attrs.contains_key("stepSize"));
            let categories: Vec<_> = elements
                .iter()
                .filter(|e| e.name == "Category")
                .map(|e| e.attrs["name"].clone())
                .collect();
            assert!(categories.contains(&"logStatusError".to_string()));
        }
    }
}

#[test]
fn the_token_changes_with_the_interface() {
    let p = &prrr::models::catalog().models()[0];
    let mut vars = p.variables.clone();
    vars[1].description = "changed";
    let changed = prrr::fmi::description::render(p.info(), &vars, FmiVersion::Fmi3);
    assert_ne!(changed.token, p.fmi3.token);
    assert_ne!(p.fmi2.token, p.fmi3.token);
}

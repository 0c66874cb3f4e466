//! `modelDescription.xml` for FMI 2.0 and FMI 3.0, written with quick-xml from the variable
//! table, and the GUID / instantiation token derived from it: Co-Simulation, and Model Exchange
//! beside it (one binary, one description) for models that declare it
//! ([`ModelInfo::model_exchange`]), with their states' derivatives and event indicators in the
//! model structure.
//!
//! The token is the hex of the first 16 bytes of the SHA-256 of the description rendered with an
//! empty token: it changes whenever anything in the interface changes, has no braces and is safe as
//! a folder name (libcosim unpacks into a folder named after it).

use std::io;

use quick_xml::Writer;
use sha2::{Digest, Sha256};

use super::logger::Category;
use super::model::{direct_dependencies, ModelExchange, ModelInfo};
use super::units::Unit;
use super::variables::{Causality, Initial, Start, VarType, Variability, Variable};

pub use prrr_fmi_vocabulary::FmiVersion;

/// Name of the generating tool written into every description.
pub const GENERATION_TOOL: &str = concat!("prrr ", env!("CARGO_PKG_VERSION"));

/// The rendered description and its token.
#[derive(Debug, Clone)]
pub struct Rendered {
    pub xml: String,
    pub token: String,
}

/// Renders the description of `info` (whose `variables` must start with `time`) for `version`.
pub fn render(info: &ModelInfo, vars: &[Variable], version: FmiVersion) -> Rendered {
    let unhashed = write(info, vars, version, "").expect("writing to a Vec cannot fail");
    let digest = Sha256::digest(unhashed.as_bytes());
    let token: String = digest[..16].iter().map(|b| format!("{b:02x}")).collect();
    let xml = write(info, vars, version, &token).expect("writing to a Vec cannot fail");
    Rendered { xml, token }
}

fn num(x: f64) -> String {
    format!("{x:?}")
}

fn causality_name(c: Causality) -> &'static str {
    match c {
        Causality::Parameter => "parameter",
        Causality::CalculatedParameter => "calculatedParameter",
        Causality::Input => "input",
        Causality::Output => "output",
        Causality::Local => "local",
        Causality::Independent => "independent",
        Causality::StructuralParameter => "structuralParameter",
    }
}

fn variability_name(v: Variability) -> &'static str {
    match v {
        Variability::Constant => "constant",
        Variability::Fixed => "fixed",
        Variability::Tunable => "tunable",
        Variability::Discrete => "discrete",
        Variability::Continuous => "continuous",
    }
}

fn initial_name(i: Initial) -> &'static str {
    match i {
        Initial::Exact => "exact",
        Initial::Approx => "approx",
        Initial::Calculated => "calculated",
    }
}

/// The units used by `vars`, each once, in order of first use.
pub fn units_of(vars: &[Variable]) -> Vec<&'static Unit> {
    let mut units: Vec<&'static Unit> = Vec::new();
    for u in vars.iter().filter_map(|v| v.unit) {
        if !units.iter().any(|k| k.name == u.name) {
            units.push(u);
        }
    }
    units
}

/// Whether a variable is an initial unknown (both versions, both interfaces): outputs with
/// initial approx/calculated, calculated parameters, and (Model Exchange) the states'
/// derivatives and the states with initial approx/calculated (FMI 2 §2.2.8, FMI 3 §2.4.8).
pub fn is_initial_unknown(v: &Variable, me: Option<&ModelExchange>) -> bool {
    let approx_or_calculated = matches!(
        v.initial_or_default(),
        Some(Initial::Approx | Initial::Calculated)
    );
    if let Some(me) = me {
        if me.continuous_states.iter().any(|s| s.derivative == v.vr)
            || (me.continuous_states.iter().any(|s| s.state == v.vr) && approx_or_calculated)
        {
            return true;
        }
    }
    match v.causality {
        Causality::Output => matches!(
            v.initial_or_default(),
            Some(Initial::Approx | Initial::Calculated)
        ),
        Causality::CalculatedParameter => true,
        _ => false,
    }
}

type Attrs = Vec<(&'static str, String)>;

fn element(w: &mut Writer<Vec<u8>>, name: &str, attrs: &Attrs) -> io::Result<()> {
    w.create_element(name)
        .with_attributes(attrs.iter().map(|(k, v)| (*k, v.as_str())))
        .write_empty()?;
    Ok(())
}

fn write(
    info: &ModelInfo,
    vars: &[Variable],
    version: FmiVersion,
    token: &str,
) -> io::Result<String> {
    let mut w = Writer::new_with_indent(Vec::new(), b' ', 2);
    w.get_mut()
        .extend_from_slice(b"<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let fmi2 = version == FmiVersion::Fmi2;
    let mut root: Attrs = vec![
        ("fmiVersion", if fmi2 { "2.0" } else { "3.0" }.into()),
        ("modelName", info.model_name.into()),
        (
            if fmi2 { "guid" } else { "instantiationToken" },
            token.into(),
        ),
        ("description", info.description.into()),
        ("generationTool", GENERATION_TOOL.into()),
        ("version", env!("CARGO_PKG_VERSION").into()),
        ("variableNamingConvention", "flat".into()),
    ];
    let me = info.model_exchange.as_ref();
    if fmi2 {
        let indicators = me.map_or(0, |me| me.event_indicators.len());
        root.push(("numberOfEventIndicators", indicators.to_string()));
    }
    w.create_element("fmiModelDescription")
        .with_attributes(root.iter().map(|(k, v)| (*k, v.as_str())))
        .write_inner_content(|w| {
            write_capabilities(w, info, fmi2)?;
            write_units(w, vars, fmi2)?;
            if !fmi2 {
                write_type_definitions_fmi3(w, vars)?;
            }
            w.create_element("LogCategories").write_inner_content(|w| {
                for c in Category::ALL {
                    let name = c.name().to_str().expect("category names are ASCII");
                    element(
                        w,
                        "Category",
                        &vec![
                            ("name", name.into()),
                            ("description", c.description().into()),
                        ],
                    )?;
                }
                Ok(())
            })?;
            let e = info.default_experiment;
            element(
                w,
                "DefaultExperiment",
                &vec![
                    ("startTime", num(e.start_time)),
                    ("stopTime", num(e.stop_time)),
                    ("stepSize", num(e.step_size)),
                ],
            )?;
            if fmi2 {
                write_derivative_annotations(w, vars)?;
            }
            w.create_element("ModelVariables")
                .write_inner_content(|w| {
                    for v in vars {
                        let state = state_attrs(v, vars, me, fmi2);
                        if fmi2 {
                            write_variable_fmi2(w, v, state)?;
                        } else {
                            write_variable_fmi3(w, v, state)?;
                        }
                    }
                    Ok(())
                })?;
            w.create_element("ModelStructure")
                .write_inner_content(|w| {
                    if fmi2 {
                        write_structure_fmi2(w, vars, me)
                    } else {
                        write_structure_fmi3(w, vars, me)
                    }
                })?;
            Ok(())
        })?;
    let mut bytes = w.into_inner();
    bytes.push(b'\n');
    Ok(String::from_utf8(bytes).expect("quick-xml writes UTF-8"))
}

/// The capability flags both interfaces declare alike: instances, FMU states, derivatives.
fn instance_capabilities(fmi2: bool) -> Attrs {
    let t = || "true".to_string();
    let f = || "false".to_string();
    if fmi2 {
        vec![
            ("canBeInstantiatedOnlyOncePerProcess", f()),
            ("canNotUseMemoryManagementFunctions", t()),
            ("canGetAndSetFMUstate", t()),
            ("canSerializeFMUstate", t()),
            ("providesDirectionalDerivative", t()),
        ]
    } else {
        vec![
            ("canBeInstantiatedOnlyOncePerProcess", f()),
            ("canGetAndSetFMUState", t()),
            ("canSerializeFMUState", t()),
            ("providesDirectionalDerivatives", t()),
            ("providesAdjointDerivatives", t()),
        ]
    }
}

fn write_capabilities(w: &mut Writer<Vec<u8>>, info: &ModelInfo, fmi2: bool) -> io::Result<()> {
    let t = || "true".to_string();
    let f = || "false".to_string();
    if let Some(me) = &info.model_exchange {
        let mut attrs: Attrs = vec![
            ("modelIdentifier", info.model_identifier.into()),
            ("needsExecutionTool", f()),
        ];
        if fmi2 {
            if !me.needs_completed_integrator_step {
                attrs.push(("completedIntegratorStepNotNeeded", t()));
            }
            attrs.extend(instance_capabilities(true));
        } else {
            attrs.extend(instance_capabilities(false));
            attrs.extend([(
                "needsCompletedIntegratorStep",
                me.needs_completed_integrator_step.to_string(),
            )]);
        }
        element(w, "ModelExchange", &attrs)?;
    }
    let max_output_order = info
        .variables
        .iter()
        .filter(|v| v.causality == Causality::Output)
        .map(|v| v.output_derivative_order)
        .max()
        .unwrap_or(0);
    let mut attrs: Attrs = vec![("modelIdentifier", info.model_identifier.into())];
    if fmi2 {
        attrs.extend([
            ("needsExecutionTool", f()),
            ("canHandleVariableCommunicationStepSize", t()),
            (
                "canInterpolateInputs",
                if info
                    .variables
                    .iter()
                    .any(|v| v.causality == Causality::Input && v.input_derivative_order > 0)
                {
                    t()
                } else {
                    f()
                },
            ),
            ("maxOutputDerivativeOrder", max_output_order.to_string()),
            ("canRunAsynchronuously", f()),
        ]);
        attrs.extend(instance_capabilities(true));
    } else {
        attrs.extend([("needsExecutionTool", f())]);
        attrs.extend(instance_capabilities(false));
        attrs.extend([
            ("canHandleVariableCommunicationStepSize", t()),
            ("maxOutputDerivativeOrder", max_output_order.to_string()),
            ("hasEventMode", f()),
            ("providesIntermediateUpdate", f()),
            ("canReturnEarlyAfterIntermediateUpdate", f()),
        ]);
    }
    element(w, "CoSimulation", &attrs)
}

fn write_units(w: &mut Writer<Vec<u8>>, vars: &[Variable], _fmi2: bool) -> io::Result<()> {
    let units = units_of(vars);
    if units.is_empty() {
        return Ok(());
    }
    w.create_element("UnitDefinitions")
        .write_inner_content(|w| {
            for u in &units {
                w.create_element("Unit")
                    .with_attribute(("name", u.name))
                    .write_inner_content(|w| {
                        let b = u.base;
                        let mut base: Attrs = Vec::new();
                        for (name, e) in [("kg", b.kg), ("m", b.m), ("s", b.s), ("rad", b.rad)] {
                            if e != 0 {
                                base.push((name, e.to_string()));
                            }
                        }
                        element(w, "BaseUnit", &base)?;
                        for d in u.display {
                            let mut attrs: Attrs =
                                vec![("name", d.name.into()), ("factor", num(d.factor))];
                            if d.offset != 0.0 {
                                attrs.push(("offset", num(d.offset)));
                            }
                            element(w, "DisplayUnit", &attrs)?;
                        }
                        Ok(())
                    })?;
            }
            Ok(())
        })?;
    Ok(())
}

/// FMI 3 name of the `<Float64Type>` carrying a variable's unit and display unit: the
/// quantity, suffixed with the display unit when it is not the unit's first one.
pub fn declared_type(v: &Variable) -> Option<String> {
    let u = v.unit?;
    let default_display = u.display.first().map(|d| d.name);
    Some(match v.display_unit {
        d if d == default_display => u.quantity.to_string(),
        Some(d) => format!("{}_{}", u.quantity, d),
        None => format!("{}_si", u.quantity),
    })
}

/// FMI 3 puts units on type definitions (`declaredType`), as the Reference FMUs do; importers
/// with strict schemas (rust-fmi) accept units only there.
fn write_type_definitions_fmi3(w: &mut Writer<Vec<u8>>, vars: &[Variable]) -> io::Result<()> {
    let mut seen: Vec<String> = Vec::new();
    let mut types: Vec<Attrs> = Vec::new();
    for v in vars {
        let (Some(name), Some(u)) = (declared_type(v), v.unit) else {
            continue;
        };
        if seen.contains(&name) {
            continue;
        }
        seen.push(name.clone());
        let mut attrs: Attrs = vec![
            ("name", name),
            ("quantity", u.quantity.into()),
            ("unit", u.name.into()),
        ];
        if let Some(d) = v.display_unit {
            attrs.push(("displayUnit", d.into()));
        }
        types.push(attrs);
    }
    if types.is_empty() {
        return Ok(());
    }
    w.create_element("TypeDefinitions")
        .write_inner_content(|w| {
            for attrs in &types {
                element(w, "Float64Type", attrs)?;
            }
            Ok(())
        })?;
    Ok(())
}

fn common_attrs(v: &Variable) -> Attrs {
    let mut attrs: Attrs = vec![
        ("name", v.name.into()),
        ("valueReference", v.vr.to_string()),
    ];
    if !v.description.is_empty() {
        attrs.push(("description", v.description.into()));
    }
    attrs.push(("causality", causality_name(v.causality).into()));
    attrs.push(("variability", variability_name(v.variability).into()));
    // Written explicitly only where the standard's default differs or is ambiguous for readers.
    if let Some(i) = v.initial {
        attrs.push(("initial", initial_name(i).into()));
    }
    attrs
}

fn type_attrs(v: &Variable, fmi2: bool) -> Attrs {
    let mut attrs: Attrs = Vec::new();
    if fmi2 {
        if let Some(u) = v.unit {
            attrs.push(("unit", u.name.into()));
        }
        if let Some(d) = v.display_unit {
            attrs.push(("displayUnit", d.into()));
        }
    } else if let Some(t) = declared_type(v) {
        attrs.push(("declaredType", t));
    }
    let bound = |x: f64| match v.ty {
        VarType::Int32 => format!("{}", x as i32),
        _ => num(x),
    };
    if let Some(m) = v.min {
        attrs.push(("min", bound(m)));
    }
    if let Some(m) = v.max {
        attrs.push(("max", bound(m)));
    }
    if v.needs_start() {
        match v.start {
            Start::None => {}
            Start::Float64(x) => attrs.push(("start", num(x))),
            Start::Int32(i) => attrs.push(("start", i.to_string())),
            Start::Boolean(b) => attrs.push(("start", b.to_string())),
        }
    }
    attrs
}

/// Model Exchange: `derivative` on a state's derivative (FMI 2 the state's index, FMI 3 its
/// value reference) and `nominal` on the state.
fn state_attrs(v: &Variable, vars: &[Variable], me: Option<&ModelExchange>, fmi2: bool) -> Attrs {
    let mut attrs: Attrs = Vec::new();
    let Some(me) = me else {
        return attrs;
    };
    for s in me.continuous_states {
        if s.derivative == v.vr {
            let of = if fmi2 {
                index_of(vars, s.state).to_string()
            } else {
                s.state.to_string()
            };
            attrs.push(("derivative", of));
        }
        if s.state == v.vr && s.nominal != 1.0 {
            attrs.push(("nominal", num(s.nominal)));
        }
    }
    attrs
}

/// FMI 2's 1-based index of the variable `vr`.
fn index_of(vars: &[Variable], vr: u32) -> usize {
    vars.iter()
        .position(|v| v.vr == vr)
        .expect("states, derivatives and dependencies were checked against the table")
        + 1
}

fn write_variable_fmi2(w: &mut Writer<Vec<u8>>, v: &Variable, state: Attrs) -> io::Result<()> {
    let attrs = common_attrs(v);
    w.create_element("ScalarVariable")
        .with_attributes(attrs.iter().map(|(k, v)| (*k, v.as_str())))
        .write_inner_content(|w| {
            let name = match v.ty {
                VarType::Float64 => "Real",
                VarType::Int32 => "Integer",
                VarType::Boolean => "Boolean",
            };
            let mut attrs = type_attrs(v, true);
            attrs.extend(state);
            element(w, name, &attrs)
        })?;
    Ok(())
}

/// Tool name of the per-variable annotations this layer writes.
pub const ANNOTATION_TOOL: &str = "org.prrr";

/// FMI 2 declares input and output derivatives for the whole FMU only
/// (`canInterpolateInputs`, `maxOutputDerivativeOrder`); a master that must not ask a variable
/// for an order it lacks learns each variable's own order from
/// `<VendorAnnotations><Tool name="org.prrr"><Derivatives><Variable name="…" order="n"/>`: for
/// an input the highest order `fmi2SetRealInputDerivatives` takes, for an output the highest
/// `fmi2GetRealOutputDerivatives` gives. (Model-level, not per `ScalarVariable`: strict
/// importers such as rust-fmi refuse annotations inside a variable.)
fn write_derivative_annotations(w: &mut Writer<Vec<u8>>, vars: &[Variable]) -> io::Result<()> {
    let ordered: Vec<(&str, u8)> = vars
        .iter()
        .filter_map(|v| {
            let order = match v.causality {
                Causality::Input => v.input_derivative_order,
                Causality::Output => v.output_derivative_order,
                _ => 0,
            };
            (order > 0).then_some((v.name, order))
        })
        .collect();
    if ordered.is_empty() {
        return Ok(());
    }
    w.create_element("VendorAnnotations")
        .write_inner_content(|w| {
            w.create_element("Tool")
                .with_attribute(("name", ANNOTATION_TOOL))
                .write_inner_content(|w| {
                    w.create_element("Derivatives").write_inner_content(|w| {
                        for (name, order) in &ordered {
                            element(
                                w,
                                "Variable",
                                &vec![("name", (*name).to_string()), ("order", order.to_string())],
                            )?;
                        }
                        Ok(())
                    })?;
                    Ok(())
                })?;
            Ok(())
        })?;
    Ok(())
}

fn write_variable_fmi3(w: &mut Writer<Vec<u8>>, v: &Variable, state: Attrs) -> io::Result<()> {
    let mut attrs = common_attrs(v);
    attrs.extend(type_attrs(v, false));
    attrs.extend(state);
    let name = match v.ty {
        VarType::Float64 => "Float64",
        VarType::Int32 => "Int32",
        VarType::Boolean => "Boolean",
    };
    element(w, name, &attrs)
}

fn join<I: IntoIterator<Item = String>>(items: I) -> String {
    items.into_iter().collect::<Vec<_>>().join(" ")
}

/// An output's [`direct_dependencies`] as the `dependencies` attribute: keys (FMI 2 indices,
/// FMI 3 value references) in ascending order.
fn output_dependencies(
    v: &Variable,
    me: Option<&ModelExchange>,
    key: impl Fn(u32) -> usize,
) -> String {
    let mut keys: Vec<usize> = direct_dependencies(v, me).into_iter().map(key).collect();
    keys.sort_unstable();
    join(keys.into_iter().map(|k| k.to_string()))
}

fn write_structure_fmi2(
    w: &mut Writer<Vec<u8>>,
    vars: &[Variable],
    me: Option<&ModelExchange>,
) -> io::Result<()> {
    let index = |vr: u32| index_of(vars, vr);
    let outputs: Vec<(usize, &Variable)> = vars
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Output)
        .collect();
    if !outputs.is_empty() {
        w.create_element("Outputs").write_inner_content(|w| {
            for (i, v) in &outputs {
                let deps = output_dependencies(v, me, index);
                element(
                    w,
                    "Unknown",
                    &vec![("index", (i + 1).to_string()), ("dependencies", deps)],
                )?;
            }
            Ok(())
        })?;
    }
    let states = me.map_or(&[][..], |me| me.continuous_states);
    if !states.is_empty() {
        w.create_element("Derivatives").write_inner_content(|w| {
            for s in states {
                let mut attrs: Attrs = vec![("index", index(s.derivative).to_string())];
                if let Some(deps) = s.depends_on {
                    attrs.push((
                        "dependencies",
                        join(deps.iter().map(|d| index(*d).to_string())),
                    ));
                }
                element(w, "Unknown", &attrs)?;
            }
            Ok(())
        })?;
    }
    let initial: Vec<usize> = vars
        .iter()
        .enumerate()
        .filter(|(_, v)| is_initial_unknown(v, me))
        .map(|(i, _)| i + 1)
        .collect();
    if !initial.is_empty() {
        w.create_element("InitialUnknowns")
            .write_inner_content(|w| {
                for i in &initial {
                    element(w, "Unknown", &vec![("index", i.to_string())])?;
                }
                Ok(())
            })?;
    }
    Ok(())
}

fn write_structure_fmi3(
    w: &mut Writer<Vec<u8>>,
    vars: &[Variable],
    me: Option<&ModelExchange>,
) -> io::Result<()> {
    for v in vars.iter().filter(|v| v.causality == Causality::Output) {
        let deps = output_dependencies(v, me, |vr| vr as usize);
        element(
            w,
            "Output",
            &vec![("valueReference", v.vr.to_string()), ("dependencies", deps)],
        )?;
    }
    let states = me.map_or(&[][..], |me| me.continuous_states);
    for s in states {
        let mut attrs: Attrs = vec![("valueReference", s.derivative.to_string())];
        if let Some(deps) = s.depends_on {
            attrs.push(("dependencies", join(deps.iter().map(|d| d.to_string()))));
        }
        element(w, "ContinuousStateDerivative", &attrs)?;
    }
    for v in vars.iter().filter(|v| is_initial_unknown(v, me)) {
        element(
            w,
            "InitialUnknown",
            &vec![("valueReference", v.vr.to_string())],
        )?;
    }
    for vr in me.map_or(&[][..], |me| me.event_indicators) {
        element(
            w,
            "EventIndicator",
            &vec![("valueReference", vr.to_string())],
        )?;
    }
    Ok(())
}

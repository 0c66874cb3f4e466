//! A [`System`] as an SSP 1.0 archive (Modelica Association, "System Structure and
//! Parameterization"): `SystemStructure.ssd`, every FMU under `resources/`, and one parameter set
//! (`resources/<component>.ssv`) per component that has parameter values, all named
//! [`PARAMETER_SET_NAME`] so that importers applying one named set (ecos) apply every one.
//!
//! The `.ssd` holds one system whose elements are the components (`application/x-fmu-sharedlibrary`),
//! each with a connector for every variable it connects (kind from the FMU's causality, type
//! `ssc:Real`/`Integer`/`Boolean`/`String`), its parameter binding, the connections, and the default
//! experiment (start and stop time). SSP 1.0 has no place for a communication step, so it goes into
//! the Open Simulation Platform annotation libcosim reads (`osp:FixedStepAlgorithm baseStepSize`).
//! The archive is reproducible: fixed timestamps, entries in a fixed order.

use std::fmt::Write as _;
use std::fs::File;
use std::io::Write as _;
use std::path::Path;

use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, DateTime, ZipWriter};

use super::error::{HarnessError, Result};
use super::model_description::{Causality, ModelDescription, Value, ValueType};
use super::system::{Port, System};

/// The `.ssd` file's name inside the archive.
pub const SSD_NAME: &str = "SystemStructure.ssd";

const SSD_NS: &str = "http://ssp-standard.org/SSP1/SystemStructureDescription";
const SSC_NS: &str = "http://ssp-standard.org/SSP1/SystemStructureCommon";
const SSV_NS: &str = "http://ssp-standard.org/SSP1/SystemStructureParameterValues";
/// The namespace of the Open Simulation Platform's SSP annotations.
const OSP_NS: &str = "http://opensimulationplatform.com/SSP/OSPAnnotations";

fn escape(text: &str) -> String {
    quick_xml::escape::escape(text).into_owned()
}

/// `name="value"` pairs, escaped.
fn attributes(pairs: &[(&str, &str)]) -> String {
    pairs
        .iter()
        .map(|(k, v)| format!(" {k}=\"{}\"", escape(v)))
        .collect()
}

/// A number as XML Schema `xs:double`, exactly (Rust's shortest round-trip form).
fn double(x: f64) -> String {
    format!("{x:?}")
}

/// The archive paths of the FMUs: `resources/<file name>`, made unique if two differ.
pub fn fmu_sources(system: &System) -> Vec<String> {
    let mut distinct: Vec<(&Path, String)> = Vec::new();
    system
        .components
        .iter()
        .map(|c| {
            if let Some((_, source)) = distinct.iter().find(|(p, _)| *p == c.fmu.as_path()) {
                return source.clone();
            }
            let file = c
                .fmu
                .file_name()
                .map_or_else(|| "model.fmu".into(), |f| f.to_string_lossy().into_owned());
            let mut source = format!("resources/{file}");
            let mut n = 2;
            while distinct.iter().any(|(_, s)| *s == source) {
                source = format!("resources/{n}-{file}");
                n += 1;
            }
            distinct.push((c.fmu.as_path(), source.clone()));
            source
        })
        .collect()
}

/// The parameter set file of component `name`.
pub fn parameter_set_source(name: &str) -> String {
    format!("resources/{name}.ssv")
}

fn kind(causality: Causality) -> &'static str {
    match causality {
        Causality::Input => "input",
        Causality::Output => "output",
        Causality::CalculatedParameter => "calculatedParameter",
        _ => "parameter",
    }
}

fn connector_type(value_type: ValueType) -> &'static str {
    match value_type {
        ValueType::Boolean => "ssc:Boolean",
        ValueType::String => "ssc:String",
        t if t.is_numeric() && !matches!(t, ValueType::Float32 | ValueType::Float64) => {
            "ssc:Integer"
        }
        _ => "ssc:Real",
    }
}

/// The text of `SystemStructure.ssd` (`descriptions[i]` belongs to `components[i]`,
/// `sources[i]` is its FMU's path in the archive).
pub fn system_structure(
    system: &System,
    descriptions: &[&ModelDescription],
    sources: &[String],
) -> Result<String> {
    system.validate(descriptions)?;
    let mut x = String::new();
    let _ = writeln!(x, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(
        x,
        "<ssd:SystemStructureDescription{}>",
        attributes(&[
            ("xmlns:ssd", SSD_NS),
            ("xmlns:ssc", SSC_NS),
            ("xmlns:ssv", SSV_NS),
            ("xmlns:osp", OSP_NS),
            ("version", "1.0"),
            ("name", &system.name),
            (
                "generationTool",
                concat!("prrr ", env!("CARGO_PKG_VERSION"))
            ),
        ])
    );
    let _ = writeln!(x, "  <ssd:System{}>", attributes(&[("name", &system.name)]));
    let _ = writeln!(x, "    <ssd:Elements>");
    for (i, component) in system.components.iter().enumerate() {
        let _ = writeln!(
            x,
            "      <ssd:Component{}>",
            attributes(&[
                ("name", &component.name),
                ("type", "application/x-fmu-sharedlibrary"),
                ("source", &sources[i]),
            ])
        );
        let mut connected: Vec<&Port> = Vec::new();
        for connection in &system.connections {
            for port in [&connection.from, &connection.to] {
                if port.component == component.name && !connected.contains(&port) {
                    connected.push(port);
                }
            }
        }
        if !connected.is_empty() {
            let _ = writeln!(x, "        <ssd:Connectors>");
            for port in connected {
                let v = descriptions[i]
                    .variable(&port.variable)
                    .expect("validated above");
                let _ = writeln!(
                    x,
                    "          <ssd:Connector{}><{}/></ssd:Connector>",
                    attributes(&[("name", &port.variable), ("kind", kind(v.causality))]),
                    connector_type(v.value_type)
                );
            }
            let _ = writeln!(x, "        </ssd:Connectors>");
        }
        if !component.parameters.is_empty() {
            let _ = writeln!(x, "        <ssd:ParameterBindings>");
            let _ = writeln!(
                x,
                "          <ssd:ParameterBinding{}/>",
                attributes(&[("source", &parameter_set_source(&component.name))])
            );
            let _ = writeln!(x, "        </ssd:ParameterBindings>");
        }
        let _ = writeln!(x, "      </ssd:Component>");
    }
    let _ = writeln!(x, "    </ssd:Elements>");
    if !system.connections.is_empty() {
        let _ = writeln!(x, "    <ssd:Connections>");
        for c in &system.connections {
            let _ = writeln!(
                x,
                "      <ssd:Connection{}/>",
                attributes(&[
                    ("startElement", &c.from.component),
                    ("startConnector", &c.from.variable),
                    ("endElement", &c.to.component),
                    ("endConnector", &c.to.variable),
                ])
            );
        }
        let _ = writeln!(x, "    </ssd:Connections>");
    }
    let _ = writeln!(x, "  </ssd:System>");
    let e = system.experiment;
    let _ = writeln!(
        x,
        "  <ssd:DefaultExperiment{}>",
        attributes(&[
            ("startTime", &double(e.start)),
            ("stopTime", &double(e.stop))
        ])
    );
    let _ = writeln!(x, "    <ssd:Annotations>");
    let _ = writeln!(
        x,
        "      <ssc:Annotation type=\"com.opensimulationplatform\">"
    );
    let _ = writeln!(
        x,
        "        <osp:Algorithm><osp:FixedStepAlgorithm{}/></osp:Algorithm>",
        attributes(&[("baseStepSize", &double(e.step))])
    );
    let _ = writeln!(x, "      </ssc:Annotation>");
    let _ = writeln!(x, "    </ssd:Annotations>");
    let _ = writeln!(x, "  </ssd:DefaultExperiment>");
    let _ = writeln!(x, "</ssd:SystemStructureDescription>");
    Ok(x)
}

/// The name every component's parameter set carries. Importers that apply one named parameter
/// set to the whole system at initialisation (ecos: `--parameterSet prrr`) then apply them all.
pub const PARAMETER_SET_NAME: &str = "prrr";

/// The `.ssv` parameter set (named [`PARAMETER_SET_NAME`]) of one component's parameter values.
pub fn parameter_set(parameters: &[(String, Value)]) -> String {
    let mut x = String::new();
    let _ = writeln!(x, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(
        x,
        "<ssv:ParameterSet{}>",
        attributes(&[
            ("xmlns:ssv", SSV_NS),
            ("version", "1.0"),
            ("name", PARAMETER_SET_NAME)
        ])
    );
    let _ = writeln!(x, "  <ssv:Parameters>");
    for (parameter, value) in parameters {
        let (element, text) = match value {
            Value::Real(v) => ("ssv:Real", double(*v)),
            Value::Integer(v) => ("ssv:Integer", v.to_string()),
            Value::Boolean(v) => ("ssv:Boolean", v.to_string()),
            Value::String(v) => ("ssv:String", v.clone()),
        };
        let _ = writeln!(
            x,
            "    <ssv:Parameter{}><{element}{}/></ssv:Parameter>",
            attributes(&[("name", parameter)]),
            attributes(&[("value", &text)])
        );
    }
    let _ = writeln!(x, "  </ssv:Parameters>");
    let _ = writeln!(x, "</ssv:ParameterSet>");
    x
}

/// Reads `modelDescription.xml` straight from an `.fmu` archive.
pub fn read_model_description(fmu: &Path) -> Result<ModelDescription> {
    let file = File::open(fmu).map_err(|e| HarnessError::io(fmu, e))?;
    let zip_error = |source| HarnessError::Zip {
        path: fmu.to_path_buf(),
        source,
    };
    let mut archive = zip::ZipArchive::new(file).map_err(zip_error)?;
    let mut entry = archive.by_name("modelDescription.xml").map_err(zip_error)?;
    let mut text = String::new();
    std::io::Read::read_to_string(&mut entry, &mut text).map_err(|e| HarnessError::io(fmu, e))?;
    ModelDescription::parse(&text).map_err(|e| e.located(fmu))
}

/// Writes `system` as an SSP archive at `out`.
pub fn write_ssp(system: &System, out: &Path) -> Result<()> {
    let descriptions = system
        .components
        .iter()
        .map(|c| read_model_description(&c.fmu))
        .collect::<Result<Vec<_>>>()?;
    let sources = fmu_sources(system);
    let ssd = system_structure(system, &descriptions.iter().collect::<Vec<_>>(), &sources)?;

    let io_error = |e| HarnessError::io(out, e);
    let zip_error = |source| HarnessError::Zip {
        path: out.to_path_buf(),
        source,
    };
    let xml = SimpleFileOptions::default()
        .compression_method(CompressionMethod::Deflated)
        .last_modified_time(DateTime::default())
        .unix_permissions(0o644);
    // FMUs are zip archives already: store them as they are.
    let stored = xml.compression_method(CompressionMethod::Stored);
    let mut zip = ZipWriter::new(File::create(out).map_err(io_error)?);
    zip.start_file(SSD_NAME, xml).map_err(zip_error)?;
    zip.write_all(ssd.as_bytes()).map_err(io_error)?;
    for component in &system.components {
        if !component.parameters.is_empty() {
            zip.start_file(parameter_set_source(&component.name), xml)
                .map_err(zip_error)?;
            zip.write_all(parameter_set(&component.parameters).as_bytes())
                .map_err(io_error)?;
        }
    }
    let mut written: Vec<&String> = Vec::new();
    for (component, source) in system.components.iter().zip(&sources) {
        if written.contains(&source) {
            continue;
        }
        written.push(source);
        let bytes =
            std::fs::read(&component.fmu).map_err(|e| HarnessError::io(&component.fmu, e))?;
        zip.start_file(source.as_str(), stored).map_err(zip_error)?;
        zip.write_all(&bytes).map_err(io_error)?;
    }
    zip.finish().map_err(zip_error)?;
    Ok(())
}

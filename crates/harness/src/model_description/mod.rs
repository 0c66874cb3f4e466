//! `modelDescription.xml` as typed Rust values, for FMI 2.0 and FMI 3.0 alike.
//!
//! [`ModelDescription::parse`] detects the version from `fmiVersion` and reads the parts an
//! importer needs (both interfaces, the continuous states and event indicators of Model
//! Exchange); elements it does not know (annotations, …) are skipped. Both versions map onto one set of types, so the rest of the harness is version-neutral:
//! FMI 2's 1-based `ModelStructure` indices and FMI 3's value references both become indices into
//! [`ModelDescription::variables`].

mod fmi2;
mod fmi3;
mod read;
mod xml_tree;

use std::path::Path;

pub use prrr_fmi_vocabulary::{Causality, FmiVersion, Initial, Variability};

use super::error::{HarnessError, Result};

/// The parsed `modelDescription.xml`.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelDescription {
    pub fmi_version: FmiVersion,
    /// The `fmiVersion` attribute as written ("2.0", "3.0", …).
    pub fmi_version_string: String,
    pub model_name: String,
    /// FMI 2 `guid` or FMI 3 `instantiationToken`: passed back at instantiation.
    pub instantiation_token: String,
    pub description: Option<String>,
    pub generation_tool: Option<String>,
    /// `None` when the FMU offers no `<CoSimulation>` interface.
    pub co_simulation: Option<CoSimulation>,
    /// `None` when the FMU offers no `<ModelExchange>` interface.
    pub model_exchange: Option<ModelExchange>,
    /// The continuous states in the order of the state vector (FMI 2 `<Derivatives>`, FMI 3
    /// `<ContinuousStateDerivative>`).
    pub continuous_states: Vec<ContinuousState>,
    /// FMI 2 `numberOfEventIndicators`, FMI 3 the number of `<EventIndicator>` elements.
    pub number_of_event_indicators: usize,
    pub default_experiment: DefaultExperiment,
    pub unit_definitions: Vec<UnitDefinition>,
    pub type_definitions: Vec<TypeDefinition>,
    pub log_categories: Vec<String>,
    pub variables: Vec<ScalarVariable>,
    /// `<ModelStructure>` outputs, as indices into `variables`.
    pub outputs: Vec<usize>,
    /// `<ModelStructure>` initial unknowns, as indices into `variables`.
    pub initial_unknowns: Vec<usize>,
}

/// The `<CoSimulation>` element.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct CoSimulation {
    pub model_identifier: String,
    pub can_handle_variable_communication_step_size: bool,
    pub can_get_and_set_fmu_state: bool,
    pub can_serialize_fmu_state: bool,
    /// FMI 2 `providesDirectionalDerivative`, FMI 3 `providesDirectionalDerivatives`.
    pub provides_directional_derivatives: bool,
    pub needs_execution_tool: bool,
    pub can_be_instantiated_only_once_per_process: bool,
    /// FMI 3 only (`false` for FMI 2).
    pub has_event_mode: bool,
    /// FMI 2 only (`false` for FMI 3, which has no input derivatives).
    pub can_interpolate_inputs: bool,
    pub max_output_derivative_order: u32,
}

/// The `<ModelExchange>` element.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ModelExchange {
    pub model_identifier: String,
    /// FMI 2 `completedIntegratorStepNotNeeded` negated, FMI 3 `needsCompletedIntegratorStep`.
    pub needs_completed_integrator_step: bool,
    pub can_get_and_set_fmu_state: bool,
    pub can_serialize_fmu_state: bool,
    /// FMI 2 `providesDirectionalDerivative`, FMI 3 `providesDirectionalDerivatives`.
    pub provides_directional_derivatives: bool,
    pub needs_execution_tool: bool,
    pub can_be_instantiated_only_once_per_process: bool,
}

/// One continuous state: the state variable and its derivative, as indices into
/// [`ModelDescription::variables`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ContinuousState {
    pub state: usize,
    pub derivative: usize,
}

/// `<DefaultExperiment>`: every attribute is optional.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DefaultExperiment {
    pub start_time: Option<f64>,
    pub stop_time: Option<f64>,
    pub tolerance: Option<f64>,
    pub step_size: Option<f64>,
}

/// A `<Unit>` with its SI base-unit exponents and display units.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct UnitDefinition {
    pub name: String,
    /// `<BaseUnit>` exponents and factor/offset; `None` when the element is absent.
    pub base_unit: Option<BaseUnit>,
    pub display_units: Vec<DisplayUnit>,
}

/// SI exponents (kg, m, s, A, K, mol, cd, rad) and `value_SI = factor * value + offset`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BaseUnit {
    pub kg: i32,
    pub m: i32,
    pub s: i32,
    pub a: i32,
    pub k: i32,
    pub mol: i32,
    pub cd: i32,
    pub rad: i32,
    pub factor: f64,
    pub offset: f64,
}

/// A `<DisplayUnit>`: `value_display = factor * value_unit + offset`.
#[derive(Debug, Clone, PartialEq)]
pub struct DisplayUnit {
    pub name: String,
    pub factor: f64,
    pub offset: f64,
}

/// A simple type from `<TypeDefinitions>`, referenced by a variable's `declaredType`.
#[derive(Debug, Clone, PartialEq)]
pub struct TypeDefinition {
    pub name: String,
    pub value_type: ValueType,
    pub unit: Option<String>,
    pub min: Option<Value>,
    pub max: Option<Value>,
}

/// The data type of a variable: FMI 2's five types and FMI 3's scalar types.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ValueType {
    /// FMI 2 `Real`, FMI 3 `Float64`.
    Float64,
    Float32,
    Int8,
    UInt8,
    Int16,
    UInt16,
    /// FMI 2 `Integer`, FMI 3 `Int32`.
    Int32,
    UInt32,
    Int64,
    UInt64,
    Boolean,
    String,
    /// FMI 2 (set/get as Integer) and FMI 3 (set/get as Int64) enumerations.
    Enumeration,
    /// FMI 3 `Binary` and `Clock`: listed, but not read or written by this harness.
    Binary,
    Clock,
}

impl ValueType {
    /// The element name the standard uses, for messages.
    pub fn name(self) -> &'static str {
        match self {
            ValueType::Float64 => "Float64",
            ValueType::Float32 => "Float32",
            ValueType::Int8 => "Int8",
            ValueType::UInt8 => "UInt8",
            ValueType::Int16 => "Int16",
            ValueType::UInt16 => "UInt16",
            ValueType::Int32 => "Int32",
            ValueType::UInt32 => "UInt32",
            ValueType::Int64 => "Int64",
            ValueType::UInt64 => "UInt64",
            ValueType::Boolean => "Boolean",
            ValueType::String => "String",
            ValueType::Enumeration => "Enumeration",
            ValueType::Binary => "Binary",
            ValueType::Clock => "Clock",
        }
    }

    /// Whether a value of this type is a number (recordable as `f64` in results).
    pub fn is_numeric(self) -> bool {
        !matches!(
            self,
            ValueType::String | ValueType::Binary | ValueType::Clock
        )
    }
}

/// Why a text is not a value of a type.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ValueError {
    #[error("{0:?} is not a number")]
    NotNumber(String),
    #[error("{0:?} is not an integer")]
    NotInteger(String),
    #[error("{value} is out of range for {type_name}")]
    OutOfRange {
        value: i128,
        type_name: &'static str,
    },
    #[error("{0} does not fit in a 64-bit signed integer")]
    TooLarge(i128),
    #[error("{0:?} is not a boolean (true/false/1/0)")]
    NotBoolean(String),
    #[error("values of type {0} are not supported")]
    Unsupported(&'static str),
}

/// A typed scalar value: a start value, min/max, or a value read from or written to an FMU.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    Real(f64),
    Integer(i64),
    Boolean(bool),
    String(String),
}

impl Value {
    /// Parses `text` as a value of `value_type` (XML schema lexical forms).
    pub fn parse(value_type: ValueType, text: &str) -> std::result::Result<Value, ValueError> {
        let text = text.trim();
        let integer = |min: i128, max: i128| -> std::result::Result<Value, ValueError> {
            let v: i128 = text
                .parse()
                .map_err(|_| ValueError::NotInteger(text.to_owned()))?;
            if v < min || v > max {
                return Err(ValueError::OutOfRange {
                    value: v,
                    type_name: value_type.name(),
                });
            }
            i64::try_from(v)
                .map(Value::Integer)
                .map_err(|_| ValueError::TooLarge(v))
        };
        match value_type {
            ValueType::Float64 | ValueType::Float32 => read::float(text).map(Value::Real),
            ValueType::Int8 => integer(i8::MIN.into(), i8::MAX.into()),
            ValueType::UInt8 => integer(0, u8::MAX.into()),
            ValueType::Int16 => integer(i16::MIN.into(), i16::MAX.into()),
            ValueType::UInt16 => integer(0, u16::MAX.into()),
            ValueType::Int32 => integer(i32::MIN.into(), i32::MAX.into()),
            ValueType::UInt32 => integer(0, u32::MAX.into()),
            ValueType::Int64 | ValueType::Enumeration => integer(i64::MIN.into(), i64::MAX.into()),
            ValueType::UInt64 => integer(0, u64::MAX.into()),
            ValueType::Boolean => match text {
                "true" | "1" => Ok(Value::Boolean(true)),
                "false" | "0" => Ok(Value::Boolean(false)),
                _ => Err(ValueError::NotBoolean(text.to_owned())),
            },
            ValueType::String => Ok(Value::String(text.to_owned())),
            ValueType::Binary | ValueType::Clock => Err(ValueError::Unsupported(value_type.name())),
        }
    }

    /// The value as a number: booleans are 0/1, strings are `None`.
    pub fn as_f64(&self) -> Option<f64> {
        match *self {
            Value::Real(v) => Some(v),
            Value::Integer(v) => Some(v as f64),
            Value::Boolean(v) => Some(f64::from(u8::from(v))),
            Value::String(_) => None,
        }
    }
}

impl std::fmt::Display for Value {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Value::Real(v) => write!(f, "{v}"),
            Value::Integer(v) => write!(f, "{v}"),
            Value::Boolean(v) => write!(f, "{v}"),
            Value::String(v) => f.write_str(v),
        }
    }
}

/// One scalar variable of `<ModelVariables>`.
#[derive(Debug, Clone, PartialEq)]
pub struct ScalarVariable {
    pub name: String,
    pub value_reference: u32,
    pub value_type: ValueType,
    pub causality: Causality,
    pub variability: Variability,
    pub initial: Option<Initial>,
    pub start: Option<Value>,
    /// The variable's own `unit`, else that of its declared type.
    pub unit: Option<String>,
    pub declared_type: Option<String>,
    pub min: Option<Value>,
    pub max: Option<Value>,
    pub description: Option<String>,
    /// FMI 3 array variables (with `<Dimension>`) are listed but not read or written.
    pub is_array: bool,
    /// FMI 2, from `<VendorAnnotations><Tool name="org.prrr"><Derivatives><Variable
    /// name="…" order="n"/>` (0 where it names none): for an input the highest order of `fmi2SetRealInputDerivatives` it takes, for an
    /// output the highest of `fmi2GetRealOutputDerivatives` it gives. The standard declares
    /// both for the whole FMU only.
    pub derivative_order: u32,
    /// For a state derivative, the state it is the derivative of (an index into
    /// [`ModelDescription::variables`]; FMI 2's 1-based `derivative` index, FMI 3's value
    /// reference).
    pub derivative_of: Option<usize>,
}

impl ModelDescription {
    /// Reads and parses a `modelDescription.xml` file.
    pub fn from_file(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| HarnessError::io(path, e))?;
        Self::parse(&text).map_err(|e| e.located(path))
    }

    /// Parses the text of a model description of either FMI version.
    pub fn parse(text: &str) -> std::result::Result<Self, ParseError> {
        let root = xml_tree::parse(text).map_err(ParseError::Xml)?;
        if root.name != "fmiModelDescription" {
            return Err(ParseError::Invalid(format!(
                "root element is <{}>, not <fmiModelDescription>",
                root.name
            )));
        }
        let version = root
            .attribute("fmiVersion")
            .ok_or_else(|| ParseError::Invalid("<fmiModelDescription> has no fmiVersion".into()))?;
        if version == "2.0" {
            fmi2::parse(&root, version)
        } else if version.starts_with("3.") {
            fmi3::parse(&root, version)
        } else {
            Err(ParseError::UnsupportedVersion(version.to_owned()))
        }
    }

    /// The variable with this name.
    pub fn variable(&self, name: &str) -> Option<&ScalarVariable> {
        self.variables.iter().find(|v| v.name == name)
    }

    /// The unit definition with this name.
    pub fn unit(&self, name: &str) -> Option<&UnitDefinition> {
        self.unit_definitions.iter().find(|u| u.name == name)
    }

    /// The output variables of `<ModelStructure>`, in its order.
    pub fn output_variables(&self) -> impl Iterator<Item = &ScalarVariable> + '_ {
        self.outputs.iter().map(|&i| &self.variables[i])
    }
}

/// A parse failure before the file's path is known.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ParseError {
    #[error("malformed XML: {0}")]
    Xml(String),
    #[error("invalid model description: {0}")]
    Invalid(String),
    #[error("unsupported fmiVersion {0:?}")]
    UnsupportedVersion(String),
}

impl ParseError {
    pub(crate) fn located(self, path: &Path) -> HarnessError {
        let path = path.to_path_buf();
        match self {
            ParseError::Xml(message) => HarnessError::Xml { path, message },
            ParseError::Invalid(message) => HarnessError::ModelDescription { path, message },
            ParseError::UnsupportedVersion(v) => HarnessError::UnsupportedVersion(v),
        }
    }
}

//! A co-simulation system as data: FMU components with parameter values, connections from outputs
//! to inputs, and a default experiment. The master ([`super::master`]) runs it and the SSP writer
//! ([`super::ssp`]) writes it; both read the same description.
//!
//! The order of [`System::components`] is the Gauss–Seidel order of the master.

use std::fmt;
use std::path::PathBuf;

use super::error::{HarnessError, Result};
use super::model_description::{Causality, ModelDescription, ScalarVariable, Value, ValueType};

/// A variable of a component, written `component.variable`.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct Port {
    pub component: String,
    pub variable: String,
}

impl Port {
    pub fn new(component: &str, variable: &str) -> Self {
        Self {
            component: component.to_owned(),
            variable: variable.to_owned(),
        }
    }
}

impl fmt::Display for Port {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}.{}", self.component, self.variable)
    }
}

/// One FMU instance of the system and the values its parameters (or inputs) start with.
#[derive(Debug, Clone, PartialEq)]
pub struct Component {
    pub name: String,
    /// The `.fmu` archive; components may share one.
    pub fmu: PathBuf,
    /// Set after instantiation, before initialization, in this order.
    pub parameters: Vec<(String, Value)>,
}

/// An output of one component feeding an input of another.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Connection {
    pub from: Port,
    pub to: Port,
}

/// The time span and communication step a system is meant to run with.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SystemExperiment {
    pub start: f64,
    pub stop: f64,
    pub step: f64,
}

/// Components, connections and the default experiment.
#[derive(Debug, Clone, PartialEq)]
pub struct System {
    pub name: String,
    pub components: Vec<Component>,
    pub connections: Vec<Connection>,
    pub experiment: SystemExperiment,
}

impl System {
    /// The index of the component called `name`.
    pub fn component_index(&self, name: &str) -> Option<usize> {
        self.components.iter().position(|c| c.name == name)
    }

    /// Checks the description against the components' model descriptions (`descriptions[i]`
    /// belongs to `components[i]`): unique component names; every parameter names a parameter
    /// or input of its component; every connection runs from an output to an input of the same
    /// value type; no input has two sources. Every message names the offending port.
    pub fn validate(&self, descriptions: &[&ModelDescription]) -> Result<()> {
        let invalid = |message: String| Err(HarnessError::InvalidArgument(message));
        if descriptions.len() != self.components.len() {
            return invalid(format!(
                "{} model descriptions for {} components",
                descriptions.len(),
                self.components.len()
            ));
        }
        for (i, c) in self.components.iter().enumerate() {
            if c.name.is_empty() || c.name.contains('.') {
                return invalid(format!(
                    "component name {:?} must be non-empty and contain no '.'",
                    c.name
                ));
            }
            if self.components[..i].iter().any(|d| d.name == c.name) {
                return invalid(format!("two components are called {:?}", c.name));
            }
            for (name, _) in &c.parameters {
                let v = lookup(descriptions[i], &Port::new(&c.name, name))?;
                if !matches!(v.causality, Causality::Parameter | Causality::Input) {
                    return invalid(format!(
                        "{}.{name} is a {:?}, not a parameter or input",
                        c.name, v.causality
                    ));
                }
            }
        }
        for (k, connection) in self.connections.iter().enumerate() {
            let end = |port: &Port| -> Result<&ScalarVariable> {
                let i = self.component_index(&port.component).ok_or_else(|| {
                    HarnessError::InvalidArgument(format!(
                        "connection {} -> {}: no component {:?}",
                        connection.from, connection.to, port.component
                    ))
                })?;
                lookup(descriptions[i], port)
            };
            let (from, to) = (end(&connection.from)?, end(&connection.to)?);
            if from.causality != Causality::Output {
                return invalid(format!(
                    "connection source {} is a {:?}, not an output",
                    connection.from, from.causality
                ));
            }
            if to.causality != Causality::Input {
                return invalid(format!(
                    "connection target {} is a {:?}, not an input",
                    connection.to, to.causality
                ));
            }
            if from.value_type != to.value_type {
                return invalid(format!(
                    "connection {} -> {} joins a {} to a {}",
                    connection.from,
                    connection.to,
                    from.value_type.name(),
                    to.value_type.name()
                ));
            }
            if from.value_type != ValueType::Float64 {
                return invalid(format!(
                    "connection {} -> {}: only real (FMI 2 Real, FMI 3 Float64) signals are connected",
                    connection.from, connection.to
                ));
            }
            if self.connections[..k].iter().any(|c| c.to == connection.to) {
                return invalid(format!("input {} has two sources", connection.to));
            }
        }
        Ok(())
    }
}

fn lookup<'a>(description: &'a ModelDescription, port: &Port) -> Result<&'a ScalarVariable> {
    description.variable(&port.variable).ok_or_else(|| {
        HarnessError::InvalidArgument(format!(
            "{port}: {} has no variable {:?}",
            description.model_name, port.variable
        ))
    })
}

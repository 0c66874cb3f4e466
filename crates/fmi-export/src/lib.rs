//! The FMI export layer, model-agnostic: a model declares its variables ([`variables!`]) and its
//! saved state ([`persistent!`]) and implements [`Model`]; this layer turns it into FMI 2.0 and
//! FMI 3.0 FMUs: Co-Simulation, and Model Exchange beside it for models that declare it
//! ([`ModelInfo::model_exchange`]).
//!
//! | module | job |
//! | --- | --- |
//! | [`variables`], [`units`] | each model's variables, declared once ([`variables!`]): table, value references, typed handles |
//! | [`model`] | the [`Model`] trait, [`ModelInfo`], [`ModelEntry`] |
//! | [`description`] | both `modelDescription.xml` and their GUID / instantiation token |
//! | [`registry`] | the models this library carries, prepared once |
//! | [`instance`] | one instance: modes, checks, time, derivatives, FMU-state framing |
//! | [`access`] | per value reference, what get and set check (derived from the table) |
//! | [`values`], [`state`] | typed value store; versioned byte format of FMU states, model states from [`persistent!`] |
//! | [`logger`], [`status`] | logging through the importer's callback; call status |
//! | [`resources`] | the importer's resource location as a folder |
//! | [`abi`] | the C ABI as one table per FMI version ([`fmi2`], [`fmi3`]), the handle registry, [`export_fmu!`] |
//!
//! The layer names no model: each model's FMU library (a cdylib crate of one line) invokes
//! [`export_fmu!`] with its [`ModelEntry`], so each FMU's binary carries its model only and
//! refuses any other GUID / instantiation token.

pub mod abi;
pub mod access;
pub mod description;
pub mod instance;
pub mod logger;
pub mod model;
pub mod registry;
pub mod resources;
pub mod state;
pub mod status;
pub mod units;
pub mod values;
pub mod variables;

pub use abi::{fmi2, fmi3};
pub use description::FmiVersion;
pub use logger::Logger;
pub use model::{
    ContinuousState, DefaultExperiment, EventUpdate, Model, ModelContext, ModelEntry, ModelError,
    ModelExchange, ModelInfo, Resource,
};
pub use registry::Catalog;
pub use state::StateError;
pub use status::Status;
pub use values::Values;
pub use variables::{Causality, Decl, Initial, ValueRef, Var, Variability, Variable};

#[doc(hidden)]
pub mod __private {
    pub use fmi_sys;
    pub use pastey;
}

//! The FMU models this project ships, each its own crate (`prrr-model-manipulator`,
//! `prrr-model-drive`) and its own FMU library (`crates/fmu-*`).
//!
//! [`MODELS`] is the list `prrr package` packages and the CLI knows; adding a model is a model
//! crate, its one-line FMU library and one entry here (nothing in the export layer).

pub use prrr_model_drive as drive;
pub use prrr_model_manipulator as manipulator;

use crate::fmi::{Catalog, ModelEntry};

/// Every model this project ships.
pub static MODELS: &[ModelEntry] = &[manipulator::ENTRY, drive::ENTRY];

/// [`MODELS`], prepared (variable tables checked, descriptions rendered) on first use.
pub fn catalog() -> &'static Catalog {
    static CATALOG: Catalog = Catalog::new(MODELS);
    &CATALOG
}

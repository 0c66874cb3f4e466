//! The vocabulary of FMI 2.0 and 3.0 that both sides of the C ABI speak: the exporter
//! (`prrr-fmi-export`, which returns statuses and writes model descriptions) and the importer
//! (`prrr-harness`, which reads them). Each word is defined once, here, with its conversions to
//! and from the C headers' numbers and the model description's attribute values.
//!
//! ```
//! use prrr_fmi_vocabulary::{Causality, FmiVersion, Status};
//! assert_eq!(Status::from_fmi3(Status::Discard.to_fmi3()), Ok(Status::Discard));
//! assert!(Status::from_fmi2(5).unwrap_err().is_pending());
//! assert_eq!(Causality::from_attribute("calculatedParameter"), Some(Causality::CalculatedParameter));
//! assert_eq!(FmiVersion::Fmi3.tag(), "fmi3");
//! ```

mod attributes;
mod status;
mod version;

pub use attributes::{Causality, Initial, Variability};
pub use status::{Status, UnknownStatus};
pub use version::FmiVersion;

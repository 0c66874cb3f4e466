//! The status of an FMI call: the word both sides share, defined in `prrr-fmi-vocabulary` with its
//! `fmi2Status` / `fmi3Status` numbers (ordered: a worse status compares greater). The export
//! layer never returns FMI 2's Pending (no asynchronous steps).

pub use prrr_fmi_vocabulary::Status;

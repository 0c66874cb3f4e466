//! Every way the harness can fail, as one typed error.

use std::path::PathBuf;

use prrr_fmi_vocabulary::{Status, UnknownStatus};

use super::logger::LogMessage;

/// Result of every fallible harness operation.
pub type Result<T, E = HarnessError> = std::result::Result<T, E>;

/// Why an FMU could not be opened, loaded, instantiated or stepped.
#[derive(Debug, thiserror::Error)]
pub enum HarnessError {
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },

    #[error("{path}: not a readable zip archive: {source}")]
    Zip {
        path: PathBuf,
        source: zip::result::ZipError,
    },

    #[error("{path}: unsafe entry name {entry:?} (absolute, or leaves the unpack directory)")]
    UnsafeEntry { path: PathBuf, entry: String },

    #[error("{path}: malformed XML: {message}")]
    Xml { path: PathBuf, message: String },

    #[error("{path}: invalid model description: {message}")]
    ModelDescription { path: PathBuf, message: String },

    #[error("unsupported fmiVersion {0:?} (expected 2.0 or 3.x)")]
    UnsupportedVersion(String),

    #[error("the FMU does not provide co-simulation")]
    NotCoSimulation,

    #[error("the FMU does not provide model exchange")]
    NotModelExchange,

    #[error("no binary for this platform: {0} is missing")]
    MissingBinary(PathBuf),

    #[error("cannot load {path}: {source}")]
    LoadLibrary {
        path: PathBuf,
        source: libloading::Error,
    },

    #[error("the library does not export {symbol}: {source}")]
    MissingSymbol {
        symbol: &'static str,
        source: libloading::Error,
    },

    #[error("{function} is not available: {reason}")]
    NotSupported {
        function: &'static str,
        reason: &'static str,
    },

    #[error("instantiation of {instance:?} failed{}", format_log(.log))]
    Instantiation {
        instance: String,
        log: Vec<LogMessage>,
    },

    #[error("{function} returned {status}{}", format_log(.log))]
    Status {
        function: &'static str,
        status: Status,
        log: Vec<LogMessage>,
    },

    /// The FMU returned a number that is no status of its version (or FMI 2's Pending, which the
    /// harness never asks for); all but Pending make the instance unusable, as Fatal does.
    #[error("{function} returned {status}{}", format_log(.log))]
    UnknownStatus {
        function: &'static str,
        status: UnknownStatus,
        log: Vec<LogMessage>,
    },

    #[error("the instance is unusable after an earlier fatal error")]
    InstanceUnusable,

    #[error("no variable named {0:?}")]
    UnknownVariable(String),

    #[error("variable {name:?} is of type {actual}, not {expected}")]
    TypeMismatch {
        name: String,
        expected: &'static str,
        actual: &'static str,
    },

    /// The Model Exchange loop could not go on: the solver failed, a limit was reached, or the
    /// FMU announced something the algorithm cannot follow.
    #[error("Model Exchange at t = {time} s: {message}")]
    ModelExchange { time: f64, message: String },

    #[error("invalid argument: {0}")]
    InvalidArgument(String),

    #[error("CSV output: {0}")]
    Csv(#[from] csv::Error),
}

fn format_log(log: &[LogMessage]) -> String {
    log.iter().map(|m| format!("\n  {m}")).collect()
}

impl HarnessError {
    pub(crate) fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Self::Io {
            path: path.into(),
            source,
        }
    }
}

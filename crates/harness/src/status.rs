//! The status codes an FMU returns, version-neutral (FMI 2 and FMI 3 share codes 0–4).

use std::fmt;

/// A function's return status. FMI 2 and 3 number OK..Fatal alike; Pending exists in FMI 2 only.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    Ok,
    Warning,
    Discard,
    Error,
    Fatal,
    Pending,
    /// A number outside the standard: treated like Fatal.
    Invalid(u32),
}

impl Status {
    /// Reads a raw status code of either FMI version.
    pub fn from_raw(code: u32) -> Self {
        match code {
            0 => Status::Ok,
            1 => Status::Warning,
            2 => Status::Discard,
            3 => Status::Error,
            4 => Status::Fatal,
            5 => Status::Pending,
            other => Status::Invalid(other),
        }
    }

    /// OK and Warning let the caller go on; everything else is an error to it.
    pub fn is_success(self) -> bool {
        matches!(self, Status::Ok | Status::Warning)
    }

    /// After Fatal (or a status the standard does not define) no further call is allowed.
    pub fn is_fatal(self) -> bool {
        matches!(self, Status::Fatal | Status::Invalid(_))
    }
}

impl fmt::Display for Status {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Status::Ok => f.write_str("OK"),
            Status::Warning => f.write_str("Warning"),
            Status::Discard => f.write_str("Discard"),
            Status::Error => f.write_str("Error"),
            Status::Fatal => f.write_str("Fatal"),
            Status::Pending => f.write_str("Pending"),
            Status::Invalid(code) => write!(f, "invalid status {code}"),
        }
    }
}

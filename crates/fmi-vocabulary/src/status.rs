//! The status of an FMI call, and its numbers in both C headers.

use fmi_sys::{fmi2, fmi3};

use super::FmiVersion;

/// The status of an FMI call (FMI 2.0 §2.1.3, FMI 3.0 §2.2.3), ordered: a worse status compares
/// greater. Both headers number these five alike (0–4); FMI 2's `fmi2Pending` (an asynchronous
/// `fmi2DoStep`, which neither side of this project uses) is an [`UnknownStatus`] here.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Status {
    Ok,
    Warning,
    Discard,
    Error,
    Fatal,
}

impl Status {
    /// Every status, best first.
    pub const ALL: [Status; 5] = [
        Status::Ok,
        Status::Warning,
        Status::Discard,
        Status::Error,
        Status::Fatal,
    ];

    /// The `fmi2Status` value.
    pub fn to_fmi2(self) -> fmi2::fmi2Status {
        match self {
            Status::Ok => fmi2::fmi2Status_fmi2OK,
            Status::Warning => fmi2::fmi2Status_fmi2Warning,
            Status::Discard => fmi2::fmi2Status_fmi2Discard,
            Status::Error => fmi2::fmi2Status_fmi2Error,
            Status::Fatal => fmi2::fmi2Status_fmi2Fatal,
        }
    }

    /// The `fmi3Status` value.
    pub fn to_fmi3(self) -> fmi3::fmi3Status {
        match self {
            Status::Ok => fmi3::fmi3Status_fmi3OK,
            Status::Warning => fmi3::fmi3Status_fmi3Warning,
            Status::Discard => fmi3::fmi3Status_fmi3Discard,
            Status::Error => fmi3::fmi3Status_fmi3Error,
            Status::Fatal => fmi3::fmi3Status_fmi3Fatal,
        }
    }

    /// The status an `fmi2Status` value stands for.
    pub fn from_fmi2(code: fmi2::fmi2Status) -> Result<Status, UnknownStatus> {
        Self::ALL
            .into_iter()
            .find(|s| s.to_fmi2() == code)
            .ok_or(UnknownStatus {
                version: FmiVersion::Fmi2,
                code,
            })
    }

    /// The status an `fmi3Status` value stands for.
    pub fn from_fmi3(code: fmi3::fmi3Status) -> Result<Status, UnknownStatus> {
        Self::ALL
            .into_iter()
            .find(|s| s.to_fmi3() == code)
            .ok_or(UnknownStatus {
                version: FmiVersion::Fmi3,
                code,
            })
    }

    /// The status a raw value of `version`'s header stands for.
    pub fn from_raw(version: FmiVersion, code: u32) -> Result<Status, UnknownStatus> {
        match version {
            FmiVersion::Fmi2 => Self::from_fmi2(code),
            FmiVersion::Fmi3 => Self::from_fmi3(code),
        }
    }

    /// OK and Warning let the caller go on; the others mean the call did not do its job.
    pub fn is_success(self) -> bool {
        matches!(self, Status::Ok | Status::Warning)
    }
}

impl std::fmt::Display for Status {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Status::Ok => "OK",
            Status::Warning => "Warning",
            Status::Discard => "Discard",
            Status::Error => "Error",
            Status::Fatal => "Fatal",
        })
    }
}

/// A raw status value that is none of the five [`Status`]es: FMI 2's `fmi2Pending` (5), or a
/// number the version's header does not define.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, thiserror::Error)]
#[error("{}", self.describe())]
pub struct UnknownStatus {
    pub version: FmiVersion,
    pub code: u32,
}

impl UnknownStatus {
    /// `fmi2Pending`: the FMU runs `fmi2DoStep` asynchronously and is not finished.
    pub fn is_pending(self) -> bool {
        self.version == FmiVersion::Fmi2 && self.code == fmi2::fmi2Status_fmi2Pending
    }

    /// Whether an importer must treat the FMU as after Fatal: every undefined number (not
    /// Pending, which FMI 2 defines).
    pub fn is_fatal(self) -> bool {
        !self.is_pending()
    }

    fn describe(self) -> String {
        if self.is_pending() {
            "Pending".to_owned()
        } else {
            format!("invalid status {}", self.code)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The numbers of the headers, written out (FMI 2.0 fmi2FunctionTypes.h, FMI 3.0
    /// fmi3FunctionTypes.h): OK 0, Warning 1, Discard 2, Error 3, Fatal 4; FMI 2 Pending 5.
    #[test]
    fn numbers_are_the_headers() {
        let expected = [
            (Status::Ok, 0),
            (Status::Warning, 1),
            (Status::Discard, 2),
            (Status::Error, 3),
            (Status::Fatal, 4),
        ];
        for (status, code) in expected {
            assert_eq!(status.to_fmi2(), code);
            assert_eq!(status.to_fmi3(), code);
            for version in FmiVersion::BOTH {
                assert_eq!(Status::from_raw(version, code), Ok(status));
            }
        }
        assert_eq!(fmi2::fmi2Status_fmi2Pending, 5);
    }

    #[test]
    fn other_numbers_are_unknown() {
        let pending = Status::from_fmi2(5).unwrap_err();
        assert!(pending.is_pending() && !pending.is_fatal());
        assert_eq!(pending.to_string(), "Pending");
        // FMI 3 has no Pending: 5 is as undefined there as 7 is in both.
        let five = Status::from_fmi3(5).unwrap_err();
        assert!(!five.is_pending() && five.is_fatal());
        assert_eq!(five.to_string(), "invalid status 5");
        for version in FmiVersion::BOTH {
            let seven = Status::from_raw(version, 7).unwrap_err();
            assert!(seven.is_fatal());
            assert_eq!(seven.to_string(), "invalid status 7");
            assert!(Status::from_raw(version, u32::MAX).is_err());
        }
    }

    #[test]
    fn worse_compares_greater() {
        for pair in Status::ALL.windows(2) {
            assert!(pair[0] < pair[1]);
        }
        assert_eq!(Status::Ok.max(Status::Discard), Status::Discard);
        let successes: Vec<Status> = Status::ALL.into_iter().filter(|s| s.is_success()).collect();
        assert_eq!(successes, [Status::Ok, Status::Warning]);
    }
}

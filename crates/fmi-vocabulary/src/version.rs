//! The FMI major version.

/// The FMI major version of an FMU, a model description or an ABI.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum FmiVersion {
    Fmi2,
    Fmi3,
}

impl FmiVersion {
    pub const BOTH: [FmiVersion; 2] = [FmiVersion::Fmi2, FmiVersion::Fmi3];

    /// `fmi2` / `fmi3`, as used in file names and function prefixes.
    pub fn tag(self) -> &'static str {
        match self {
            FmiVersion::Fmi2 => "fmi2",
            FmiVersion::Fmi3 => "fmi3",
        }
    }
}

impl std::fmt::Display for FmiVersion {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            FmiVersion::Fmi2 => "FMI 2.0",
            FmiVersion::Fmi3 => "FMI 3.0",
        })
    }
}

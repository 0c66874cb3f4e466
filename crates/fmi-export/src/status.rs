//! The version-neutral status of an FMI call (ordered: a worse status compares greater).

/// Status of an FMI call; FMI 2's Pending is never produced (no asynchronous steps).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Status {
    Ok = 0,
    Warning = 1,
    Discard = 2,
    Error = 3,
    Fatal = 4,
}

impl Status {
    /// The `fmi2Status` value (same numbering as the header).
    pub fn to_fmi2(self) -> u32 {
        self as u32
    }

    /// The `fmi3Status` value (same numbering as the header).
    pub fn to_fmi3(self) -> u32 {
        self as u32
    }
}

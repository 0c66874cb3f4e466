//! Checks a shared library built for an FMU platform before it is packaged: its object format
//! and architecture match the platform (ELF x86-64/AArch64 for Linux, PE x86-64 for Windows,
//! Mach-O for macOS), and it exports every FMI function the model description promises.

use object::{Architecture, BinaryFormat, Object as _};

use super::Target;
use crate::fmi::description::FmiVersion;

/// Why a library cannot go into a platform folder.
#[derive(Debug, thiserror::Error)]
pub enum BinaryError {
    #[error("not a shared library object format can read: {0}")]
    Unreadable(object::Error),
    #[error("is a {found_format:?} {found_arch:?} binary, but {platform} needs a {format:?} {arch:?} one")]
    WrongPlatform {
        platform: &'static str,
        format: BinaryFormat,
        arch: Architecture,
        found_format: BinaryFormat,
        found_arch: Architecture,
    },
    #[error("does not export {} of the FMI functions its model description promises: {}", .0.len(), .0.join(", "))]
    MissingExports(Vec<&'static str>),
}

impl Target {
    /// The object format and architecture of a library for this platform.
    pub fn binary_kind(self) -> (BinaryFormat, Architecture) {
        match self {
            Target::X86_64Linux => (BinaryFormat::Elf, Architecture::X86_64),
            Target::Aarch64Linux => (BinaryFormat::Elf, Architecture::Aarch64),
            Target::X86_64Windows => (BinaryFormat::Pe, Architecture::X86_64),
            Target::X86_64Darwin => (BinaryFormat::MachO, Architecture::X86_64),
            Target::Aarch64Darwin => (BinaryFormat::MachO, Architecture::Aarch64),
        }
    }
}

/// Functions of one interface type only, as the standard's headers group them
/// (`fmi2Functions.h`, `fmi3Functions.h`: "Functions for Model Exchange / Co-Simulation /
/// Scheduled Execution"); every other function is common to all interface types, the FMI 3
/// instantiate functions included.
fn interface_of(version: FmiVersion, function: &str) -> Option<&'static str> {
    const FMI2_ME: &[&str] = &[
        "fmi2EnterEventMode",
        "fmi2NewDiscreteStates",
        "fmi2EnterContinuousTimeMode",
        "fmi2CompletedIntegratorStep",
        "fmi2SetTime",
        "fmi2SetContinuousStates",
        "fmi2GetDerivatives",
        "fmi2GetEventIndicators",
        "fmi2GetContinuousStates",
        "fmi2GetNominalsOfContinuousStates",
    ];
    const FMI2_CS: &[&str] = &[
        "fmi2SetRealInputDerivatives",
        "fmi2GetRealOutputDerivatives",
        "fmi2DoStep",
        "fmi2CancelStep",
        "fmi2GetStatus",
        "fmi2GetRealStatus",
        "fmi2GetIntegerStatus",
        "fmi2GetBooleanStatus",
        "fmi2GetStringStatus",
    ];
    const FMI3_ME: &[&str] = &[
        "fmi3EnterContinuousTimeMode",
        "fmi3CompletedIntegratorStep",
        "fmi3SetTime",
        "fmi3SetContinuousStates",
        "fmi3GetContinuousStateDerivatives",
        "fmi3GetEventIndicators",
        "fmi3GetContinuousStates",
        "fmi3GetNominalsOfContinuousStates",
        "fmi3GetNumberOfEventIndicators",
        "fmi3GetNumberOfContinuousStates",
    ];
    const FMI3_CS: &[&str] = &[
        "fmi3EnterStepMode",
        "fmi3GetOutputDerivatives",
        "fmi3DoStep",
    ];
    const FMI3_SE: &[&str] = &["fmi3ActivateModelPartition"];
    let groups: [(&[&str], &str); 3] = match version {
        FmiVersion::Fmi2 => [
            (FMI2_ME, "ModelExchange"),
            (FMI2_CS, "CoSimulation"),
            (&[], ""),
        ],
        FmiVersion::Fmi3 => [
            (FMI3_ME, "ModelExchange"),
            (FMI3_CS, "CoSimulation"),
            (FMI3_SE, "ScheduledExecution"),
        ],
    };
    groups
        .into_iter()
        .find(|(names, _)| names.contains(&function))
        .map(|(_, interface)| interface)
}

/// The functions a library must export for the model description `xml` of `version`: the
/// standard's common functions and those of every interface type the description declares
/// (`<CoSimulation>`, `<ModelExchange>`, `<ScheduledExecution>`).
pub fn required_functions(xml: &str, version: FmiVersion) -> Vec<&'static str> {
    let all = match version {
        FmiVersion::Fmi2 => crate::fmi::fmi2::FUNCTIONS,
        FmiVersion::Fmi3 => crate::fmi::fmi3::FUNCTIONS,
    };
    let declares = |interface: &str| {
        xml.contains(&format!("<{interface} ")) || xml.contains(&format!("<{interface}>"))
    };
    all.iter()
        .copied()
        .filter(|f| interface_of(version, f).is_none_or(declares))
        .collect()
}

/// The names a library exports (Mach-O's leading underscore removed).
pub fn exported_names(bytes: &[u8]) -> Result<Vec<String>, BinaryError> {
    let file = object::File::parse(bytes).map_err(BinaryError::Unreadable)?;
    let strip = file.format() == BinaryFormat::MachO;
    let mut names = Vec::new();
    for export in file.exports().map_err(BinaryError::Unreadable)? {
        let export = export.map_err(BinaryError::Unreadable)?;
        let object::NameOrOrdinal::Name(name) = export.name() else {
            continue; // exported by ordinal only (PE): no name an importer could look up
        };
        let name = String::from_utf8_lossy(name);
        names.push(match name.strip_prefix('_') {
            Some(rest) if strip => rest.to_string(),
            _ => name.into_owned(),
        });
    }
    Ok(names)
}

/// Checks that `bytes` is a library for `target` exporting every name in `required`.
pub fn check_binary(
    target: Target,
    bytes: &[u8],
    required: &[&'static str],
) -> Result<(), BinaryError> {
    let file = object::File::parse(bytes).map_err(BinaryError::Unreadable)?;
    let (format, arch) = target.binary_kind();
    if (file.format(), file.architecture()) != (format, arch) {
        return Err(BinaryError::WrongPlatform {
            platform: target.fmi3_folder(),
            format,
            arch,
            found_format: file.format(),
            found_arch: file.architecture(),
        });
    }
    let exported = exported_names(bytes)?;
    let missing: Vec<&'static str> = required
        .iter()
        .copied()
        .filter(|name| !exported.iter().any(|e| e == name))
        .collect();
    if missing.is_empty() {
        Ok(())
    } else {
        Err(BinaryError::MissingExports(missing))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_co_simulation_description_needs_no_model_exchange_function() {
        let xml =
            r#"<fmiModelDescription><CoSimulation modelIdentifier="m"/></fmiModelDescription>"#;
        let fmi2 = required_functions(xml, FmiVersion::Fmi2);
        assert!(fmi2.contains(&"fmi2DoStep") && fmi2.contains(&"fmi2GetReal"));
        assert!(!fmi2.contains(&"fmi2GetDerivatives"));
        assert_eq!(fmi2.len(), crate::fmi::fmi2::FUNCTIONS.len() - 10);
        let fmi3 = required_functions(xml, FmiVersion::Fmi3);
        assert!(fmi3.contains(&"fmi3DoStep") && fmi3.contains(&"fmi3InstantiateCoSimulation"));
        assert!(!fmi3.contains(&"fmi3SetContinuousStates"));
        assert!(!fmi3.contains(&"fmi3ActivateModelPartition"));
        assert_eq!(fmi3.len(), crate::fmi::fmi3::FUNCTIONS.len() - 11);
    }

    #[test]
    fn text_is_no_library() {
        let err = check_binary(Target::X86_64Linux, b"not a library", &[]).unwrap_err();
        assert!(matches!(err, BinaryError::Unreadable(_)), "{err}");
    }
}

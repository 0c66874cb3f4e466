//! The FMUs the system runs: found in a folder, and packaged in-process from this program's own
//! libraries next to this program (as `prrr package` does) when they are missing or stale.

use std::path::{Path, PathBuf};

use crate::fmi::description::FmiVersion;
use crate::models::catalog;
use crate::package::{default_library_dir, fmu_file_name, package_if_stale, Target};

use super::SystemError;

/// The two FMUs of the system, of one FMI version.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FmuSet {
    pub manipulator: PathBuf,
    pub drive: PathBuf,
}

impl FmuSet {
    /// Where `prrr package` puts them in `dir`.
    pub fn in_dir(dir: &Path, version: FmiVersion) -> Self {
        let file = |model: &str| {
            let prepared = catalog().by_name(model).expect("the model is registered");
            dir.join(fmu_file_name(prepared, version))
        };
        Self {
            manipulator: file("manipulator"),
            drive: file("drive"),
        }
    }
}

/// The FMUs in `dir`, after packaging every model there if any archive is missing or differs
/// from what this build would write, from the FMU libraries next to this program (`target/ship/`
/// for `target/ship/prrr`). Returns them and the files (re)written.
pub fn ensure_fmus(dir: &Path, version: FmiVersion) -> Result<(FmuSet, Vec<PathBuf>), SystemError> {
    let lib_dir = default_library_dir().map_err(|source| SystemError::Io {
        path: PathBuf::from("<current executable>"),
        source,
    })?;
    ensure_fmus_from(dir, &lib_dir, version)
}

/// [`ensure_fmus`] with the FMU libraries (cargo's file names) taken from `lib_dir`.
pub fn ensure_fmus_from(
    dir: &Path,
    lib_dir: &Path,
    version: FmiVersion,
) -> Result<(FmuSet, Vec<PathBuf>), SystemError> {
    let target = Target::host().ok_or(crate::package::PackageError::UnknownHost)?;
    let written = package_if_stale(dir, lib_dir, target)?;
    Ok((FmuSet::in_dir(dir, version), written))
}

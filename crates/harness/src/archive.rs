//! Unpacking an `.fmu` (a zip archive) into a private temporary directory.
//!
//! Entry names are untrusted: an absolute name, a `..` component, a backslash-separated escape or
//! a symbolic link would let an archive write outside the directory, so any of them rejects the
//! whole archive before anything is written.

use std::fs::{self, File};
use std::io;
use std::path::{Component, Path, PathBuf};

use tempfile::TempDir;

use super::error::{HarnessError, Result};

/// Unpacks the archive at `fmu` into a fresh temporary directory, deleted when the value drops.
pub fn unpack(fmu: &Path) -> Result<TempDir> {
    let file = File::open(fmu).map_err(|e| HarnessError::io(fmu, e))?;
    let zip_error = |source| HarnessError::Zip {
        path: fmu.to_path_buf(),
        source,
    };
    let mut archive = zip::ZipArchive::new(file).map_err(zip_error)?;

    // Validate every name first, so a bad archive leaves nothing behind.
    let mut targets = Vec::with_capacity(archive.len());
    for index in 0..archive.len() {
        let entry = archive.by_index_raw(index).map_err(zip_error)?;
        let name = entry.name().map_err(zip_error)?;
        let unsafe_entry = || HarnessError::UnsafeEntry {
            path: fmu.to_path_buf(),
            entry: name.clone().into_owned(),
        };
        if entry.is_symlink() {
            return Err(unsafe_entry());
        }
        let relative = safe_relative_path(&name).ok_or_else(unsafe_entry)?;
        targets.push((relative, entry.is_dir()));
    }

    let dir = tempfile::Builder::new()
        .prefix("prrr-fmu-")
        .tempdir()
        .map_err(|e| HarnessError::io(std::env::temp_dir(), e))?;
    for (index, (relative, is_dir)) in targets.into_iter().enumerate() {
        let target = dir.path().join(&relative);
        if is_dir {
            fs::create_dir_all(&target).map_err(|e| HarnessError::io(&target, e))?;
            continue;
        }
        if let Some(parent) = target.parent() {
            fs::create_dir_all(parent).map_err(|e| HarnessError::io(parent, e))?;
        }
        let mut entry = archive.by_index(index).map_err(zip_error)?;
        let mut out = File::create(&target).map_err(|e| HarnessError::io(&target, e))?;
        io::copy(&mut entry, &mut out).map_err(|e| HarnessError::io(&target, e))?;
    }
    Ok(dir)
}

/// The entry name as a relative path that stays inside the unpack directory, or `None`.
///
/// Zip names use `/`; a `\` is treated as a separator too, so a name made on Windows cannot
/// smuggle a `..` past the check.
pub fn safe_relative_path(name: &str) -> Option<PathBuf> {
    if name.is_empty() || name.contains('\0') {
        return None;
    }
    let normalized = name.replace('\\', "/");
    let path = Path::new(&normalized);
    let mut relative = PathBuf::new();
    for component in path.components() {
        match component {
            Component::Normal(part) => relative.push(part),
            Component::CurDir => {}
            Component::ParentDir | Component::RootDir | Component::Prefix(_) => return None,
        }
    }
    // A drive letter ("C:foo") is not a Prefix on Unix; refuse it explicitly.
    let first = normalized.split('/').next().unwrap_or_default();
    if first.len() == 2 && first.ends_with(':') {
        return None;
    }
    (!relative.as_os_str().is_empty()).then_some(relative)
}

#[cfg(test)]
mod tests {
    use super::safe_relative_path;

    #[test]
    fn accepts_ordinary_names() {
        assert_eq!(
            safe_relative_path("binaries/linux64/m.so").unwrap(),
            std::path::Path::new("binaries/linux64/m.so")
        );
        assert!(safe_relative_path("./modelDescription.xml").is_some());
        assert!(safe_relative_path("resources/").is_some());
    }

    #[test]
    fn rejects_escaping_names() {
        for name in [
            "../evil.so",
            "a/../../evil",
            "/etc/passwd",
            "..\\evil",
            "a\\..\\..\\evil",
            "C:/evil",
            "",
            ".",
            "bad\0name",
        ] {
            assert!(safe_relative_path(name).is_none(), "{name:?} accepted");
        }
    }
}

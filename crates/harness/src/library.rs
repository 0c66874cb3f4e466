//! Loading an FMU's shared library and resolving its functions once, up front.

use std::path::Path;

use libloading::Library;

use super::error::{HarnessError, Result};

/// A nullable C function pointer type (`Option<unsafe extern "C" fn(..)>`, as fmi-sys declares
/// the standard's `fmi2…TYPE` / `fmi3…TYPE`), and the plain function pointer inside it.
pub trait NullableFn: Copy {
    type Fn: Copy;
    fn into_fn(self) -> Option<Self::Fn>;
}

impl<F: Copy> NullableFn for Option<F> {
    type Fn = F;
    fn into_fn(self) -> Option<F> {
        self
    }
}

/// The non-null function pointer of a standard function type.
pub type FnOf<T> = <T as NullableFn>::Fn;

/// Opens a shared library.
pub fn open(path: &Path) -> Result<Library> {
    if !path.is_file() {
        return Err(HarnessError::MissingBinary(path.to_path_buf()));
    }
    // SAFETY: loading runs the library's initialisers. An FMU's binary is code the user chose to
    // run; the harness cannot make that safe, only keep everything after it checked.
    unsafe { Library::new(path) }.map_err(|source| HarnessError::LoadLibrary {
        path: path.to_path_buf(),
        source,
    })
}

/// Resolves a function the harness cannot work without.
///
/// `T` must be the standard's type for `name`; the pointer is valid while `library` is loaded,
/// which its owner guarantees by keeping both together.
pub fn required<T: NullableFn>(library: &Library, name: &'static str) -> Result<FnOf<T>> {
    // SAFETY: `T` is the function type the FMI standard declares for this symbol (the caller
    // pairs each name with its fmi-sys `…TYPE`), so reading the symbol as `T` is sound.
    let symbol = unsafe { library.get::<T>(name.as_bytes()) }.map_err(|source| {
        HarnessError::MissingSymbol {
            symbol: name,
            source,
        }
    })?;
    (*symbol).into_fn().ok_or(HarnessError::NotSupported {
        function: name,
        reason: "the library exports it as a null pointer",
    })
}

/// Resolves a function that only some capabilities need; `None` if absent.
pub fn optional<T: NullableFn>(library: &Library, name: &'static str) -> Option<FnOf<T>> {
    required::<T>(library, name).ok()
}

//! One model per shipped library: each FMU's binary instantiates its own model only. Given the
//! GUID / instantiation token of the other model it returns NULL and logs a message that names
//! the FMU it is; given its own, it instantiates.

use std::ffi::{c_char, c_void, CStr};
use std::path::PathBuf;
use std::sync::Mutex;

use fmi_sys::fmi2 as sys2;
use fmi_sys::fmi3 as sys3;
use prrr::fmi::description::FmiVersion;
use prrr::fmi::registry::Prepared;
use prrr::package::{fmu_file_name, Target};

use crate::common::{cstring, fmi2_callbacks, fmi2_messages};
use crate::harness_common::packaged;

/// The host library of `prepared`'s FMU of `version`, unpacked into a folder of its own (a new
/// one per call: the libraries stay loaded, `-z nodelete`, and rewriting a mapped file would
/// change code under the running process).
fn shipped_library(prepared: &Prepared, version: FmiVersion) -> PathBuf {
    static CALLS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let call = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let target = Target::host().unwrap();
    let fmu = packaged().join(fmu_file_name(prepared, version));
    let mut zip = zip::ZipArchive::new(std::fs::File::open(&fmu).unwrap()).unwrap();
    let entry = format!(
        "binaries/{}/{}",
        target.folder(version).unwrap(),
        target.library_name(prepared.info().model_identifier)
    );
    let mut bytes = Vec::new();
    std::io::Read::read_to_end(&mut zip.by_name(&entry).unwrap(), &mut bytes).unwrap();
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("one-model-{}", std::process::id()))
        .join(format!("{}-{call}", version.tag()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(target.library_name(prepared.info().model_identifier));
    std::fs::write(&path, bytes).unwrap();
    path
}

static FMI3_LOG: Mutex<Vec<String>> = Mutex::new(Vec::new());

unsafe extern "C" fn fmi3_log(
    _env: *mut c_void,
    _status: sys3::fmi3Status,
    _category: *const c_char,
    message: *const c_char,
) {
    // SAFETY (test): the FMU passes a NUL-terminated message.
    let text = unsafe { CStr::from_ptr(message) }
        .to_string_lossy()
        .into_owned();
    FMI3_LOG.lock().unwrap().push(text);
}

/// The function `name` of `library`, typed by the header's `…TYPE` (an `Option` of the pointer).
///
/// # Safety
/// `T` must be the header's type of `name`.
unsafe fn function<T: Copy>(library: &libloading::Library, name: &str) -> T {
    // SAFETY: the caller names the symbol's type.
    *unsafe { library.get::<T>(name.as_bytes()) }.unwrap()
}

/// Instantiates `library`'s FMI 2 model with `token`; frees a non-NULL instance.
fn fmi2_instantiate(library: &libloading::Library, name: &str, token: &str) -> bool {
    let callbacks = Box::new(fmi2_callbacks());
    let (n, guid) = (cstring(name), cstring(token));
    // SAFETY (test): the header's types; the strings and callbacks outlive the calls.
    unsafe {
        let instantiate: sys2::fmi2InstantiateTYPE = function(library, "fmi2Instantiate");
        let free: sys2::fmi2FreeInstanceTYPE = function(library, "fmi2FreeInstance");
        let c = instantiate.unwrap()(
            n.as_ptr(),
            sys2::fmi2Type_fmi2CoSimulation,
            guid.as_ptr(),
            std::ptr::null(),
            &*callbacks,
            0,
            0,
        );
        let made = !c.is_null();
        free.unwrap()(c);
        made
    }
}

/// A Co-Simulation instance of `library`'s FMI 3 model for `token` (NULL if refused).
fn fmi3_new(library: &libloading::Library, name: &str, token: &str) -> sys3::fmi3Instance {
    let (n, token) = (cstring(name), cstring(token));
    // SAFETY (test): the header's type; the strings outlive the call.
    unsafe {
        let instantiate: sys3::fmi3InstantiateCoSimulationTYPE =
            function(library, "fmi3InstantiateCoSimulation");
        instantiate.unwrap()(
            n.as_ptr(),
            token.as_ptr(),
            std::ptr::null(),
            false,
            false,
            false,
            false,
            std::ptr::null(),
            0,
            std::ptr::null_mut(),
            Some(fmi3_log),
            None,
        )
    }
}

/// Instantiates `library`'s FMI 3 model with `token`; frees a non-NULL instance.
fn fmi3_instantiate(library: &libloading::Library, name: &str, token: &str) -> bool {
    let c = fmi3_new(library, name, token);
    // SAFETY (test): the header's type; `c` is NULL or a live instance.
    unsafe {
        let free: sys3::fmi3FreeInstanceTYPE = function(library, "fmi3FreeInstance");
        free.unwrap()(c);
    }
    !c.is_null()
}

#[test]
fn each_shipped_library_refuses_the_other_models_token() {
    let models = prrr::models::catalog().models();
    assert!(models.len() >= 2);
    for own in models {
        let identifier = own.info().model_identifier;
        for version in FmiVersion::BOTH {
            let path = shipped_library(own, version);
            // SAFETY (test): loading an FMU library runs no initialiser with preconditions.
            let library = unsafe { libloading::Library::new(&path) }.unwrap();
            for other in models {
                let name = format!(
                    "one-model {identifier} {} {}",
                    version.tag(),
                    other.info().name
                );
                let token = &other.rendered(version).token;
                FMI3_LOG.lock().unwrap().clear();
                let made = match version {
                    FmiVersion::Fmi2 => fmi2_instantiate(&library, &name, token),
                    FmiVersion::Fmi3 => fmi3_instantiate(&library, &name, token),
                };
                let messages: Vec<String> = match version {
                    FmiVersion::Fmi2 => fmi2_messages(&name).into_iter().map(|(_, m)| m).collect(),
                    FmiVersion::Fmi3 => FMI3_LOG.lock().unwrap().clone(),
                };
                if std::ptr::eq(own, other) {
                    assert!(made, "{identifier} refused its own token: {messages:?}");
                } else {
                    assert!(!made, "{identifier} instantiated {}", other.info().name);
                    assert!(
                        messages.iter().any(|m| m.contains(identifier)
                            && m.contains(token.as_str())
                            && m.contains("returning NULL")),
                        "{identifier} {version:?}: no message naming the FMU: {messages:?}"
                    );
                }
            }
        }
    }
}

/// An importer may close and reopen an FMU's library between instantiations (ecos does, for an
/// FMU instantiated several times). The library stays loaded (`-z nodelete`), so the instances
/// of before the reopen stay live and distinct from those made after it.
#[test]
fn instances_survive_the_library_being_closed_and_opened_again() {
    let drive = prrr::models::catalog().by_name("drive").unwrap();
    let path = shipped_library(drive, FmiVersion::Fmi3);
    let token = &drive.rendered(FmiVersion::Fmi3).token;
    let mut instances = Vec::new();
    for k in 0..3 {
        // SAFETY (test): loading an FMU library runs no initialiser with preconditions.
        let library = unsafe { libloading::Library::new(&path) }.unwrap();
        let c = fmi3_new(&library, &format!("reopened {k}"), token);
        assert!(!c.is_null());
        instances.push(c);
        // `library` is closed here, as such an importer does.
    }
    assert!(
        instances[0] != instances[1] && instances[1] != instances[2],
        "{instances:?}"
    );
    // SAFETY (test): the header's types; the instances are live.
    unsafe {
        let library = libloading::Library::new(&path).unwrap();
        let enter: sys3::fmi3EnterInitializationModeTYPE =
            function(&library, "fmi3EnterInitializationMode");
        let free: sys3::fmi3FreeInstanceTYPE = function(&library, "fmi3FreeInstance");
        for &c in &instances {
            // Each instance is in its own Instantiated mode: entering initialization works once.
            let status = enter.unwrap()(c, false, 0.0, 0.0, false, 0.0);
            assert_eq!(status, sys3::fmi3Status_fmi3OK);
        }
        for &c in &instances {
            free.unwrap()(c);
        }
    }
}

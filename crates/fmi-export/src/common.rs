//! Operations both ABI layers share once the C arguments are unpacked: instantiation, debug
//! logging, and the FMU-state functions (whose C types are identical in FMI 2 and 3).

use std::ffi::{c_char, c_void, CStr};
use std::path::PathBuf;

use super::description::FmiVersion;
use super::ffi::{null_argument, slice, slice_mut};
use super::instance::{Instance, SavedState};
use super::logger::{Category, Logger};
use super::model::ModelContext;
use super::registry::Catalog;
use super::status::Status;

/// Creates an instance of the model whose `version` token is `token`, or logs why not through
/// `log` and returns NULL.
pub(crate) fn instantiate(
    catalog: &'static Catalog,
    version: FmiVersion,
    function: &str,
    instance_name: Option<&str>,
    token: Option<&str>,
    resource_dir: Result<Option<PathBuf>, String>,
    log: Logger,
) -> *mut c_void {
    let refuse = |log: &Logger, why: String| {
        log.error(&format!("{function}: {why}; returning NULL"));
        std::ptr::null_mut()
    };
    let Some(name) = instance_name else {
        return refuse(&log, "instanceName is NULL".into());
    };
    let Some(token) = token else {
        return refuse(&log, "the GUID / instantiation token is NULL".into());
    };
    let Some(prepared) = catalog.find(version, token) else {
        let known: Vec<String> = catalog
            .models()
            .iter()
            .map(|p| {
                format!(
                    "{} ({})",
                    p.info().model_identifier,
                    p.rendered(version).token
                )
            })
            .collect();
        return refuse(
            &log,
            format!(
                "GUID / instantiation token `{token}` matches no model of this library, which \
                 carries only the FMU {} (is the modelDescription.xml from another FMU or another \
                 build?)",
                known.join(", ")
            ),
        );
    };
    let resource_dir = match resource_dir {
        Ok(dir) => dir,
        Err(why) => return refuse(&log, why),
    };
    let resource_dir = match resource_dir {
        Some(dir) if !dir.is_dir() => {
            log.warning(&format!(
                "{function}: resource location {} is not a folder; continuing without resources",
                dir.display()
            ));
            None
        }
        other => other,
    };
    if let Some(dir) = &resource_dir {
        log.event(&format!("resources at {}", dir.display()));
    }
    let ctx = ModelContext {
        instance_name: name.to_string(),
        resource_dir,
    };
    match Instance::new(prepared, ctx, log) {
        Ok(inst) => Box::into_raw(Box::new(inst)) as *mut c_void,
        Err((why, log)) => refuse(&log, format!("the model could not be created: {why}")),
    }
}

/// Frees an instance handle (NULL is ignored).
///
/// # Safety
/// `handle` must be NULL or a live handle from `instantiate`; it is invalid afterwards.
pub(crate) unsafe fn free_instance(handle: *mut c_void) {
    // SAFETY: handle is NULL or a live instance (contract); `instance` checks both.
    if unsafe { super::ffi::instance(handle) }.is_some() {
        // SAFETY: live handles are Box<Instance> pointers from `instantiate`, freed only here.
        drop(unsafe { Box::from_raw(handle as *mut Instance) });
    }
}

/// `setDebugLogging`: `n == 0` switches every category, otherwise only the named ones; an
/// unknown category name is an Error and changes nothing.
pub(crate) fn set_debug_logging(
    inst: &mut Instance,
    function: &str,
    on: bool,
    categories: *const *const c_char,
    n: usize,
) -> Status {
    // SAFETY: FMI passes `n` category strings (or n = 0).
    let Some(names) = (unsafe { slice(categories, n) }) else {
        return null_argument(inst, function, "categories");
    };
    let mut chosen = Vec::with_capacity(names.len());
    for &p in names {
        if p.is_null() {
            return null_argument(inst, function, "categories[i]");
        }
        // SAFETY: non-null category entries are NUL-terminated strings (FMI convention).
        let name = unsafe { CStr::from_ptr(p) };
        match Category::from_name(name) {
            Some(c) => chosen.push(c),
            None => {
                return inst.fail(
                    Status::Error,
                    &format!(
                        "{function}: unknown log category `{}`",
                        name.to_string_lossy()
                    ),
                )
            }
        }
    }
    if chosen.is_empty() {
        inst.log.set_all(on);
    } else {
        chosen.into_iter().for_each(|c| inst.log.set(c, on));
    }
    Status::Ok
}

/// `getFMUState`: saves into `*state` (reusing it if it is one of ours, else a new one).
pub(crate) fn get_fmu_state(
    inst: &mut Instance,
    function: &str,
    state: *mut *mut c_void,
) -> Status {
    if state.is_null() {
        return null_argument(inst, function, "FMUState");
    }
    let bytes = match inst.save(function) {
        Ok(b) => b,
        Err(s) => return s,
    };
    // SAFETY: `state` is non-null and points to the importer's FMUstate variable.
    let current = unsafe { *state } as *mut SavedState;
    if !current.is_null() {
        if let Some(saved) = inst.saved_state(current) {
            saved.bytes = bytes;
            return Status::Ok;
        }
        return inst.fail(
            Status::Error,
            &format!("{function}: *FMUState is neither NULL nor a state of this instance"),
        );
    }
    let p = inst.adopt_state(SavedState { bytes });
    // SAFETY: `state` is non-null and writable (FMI convention).
    unsafe { *state = p as *mut c_void };
    Status::Ok
}

/// `setFMUState`: restores a state saved (or deserialized) by this instance.
pub(crate) fn set_fmu_state(inst: &mut Instance, function: &str, state: *mut c_void) -> Status {
    if state.is_null() {
        return null_argument(inst, function, "FMUState");
    }
    let Some(saved) = inst.saved_state(state as *mut SavedState) else {
        return inst.fail(
            Status::Error,
            &format!("{function}: FMUState was not created by this instance (or was freed)"),
        );
    };
    let bytes = std::mem::take(&mut saved.bytes);
    let result = inst.restore(&bytes);
    if let Some(saved) = inst.saved_state(state as *mut SavedState) {
        saved.bytes = bytes;
    }
    match result {
        Ok(()) => Status::Ok,
        Err(why) => inst.fail(Status::Error, &format!("{function}: {why}")),
    }
}

/// `freeFMUState`: frees `*state` and sets it to NULL; NULL is a no-op.
pub(crate) fn free_fmu_state(
    inst: &mut Instance,
    function: &str,
    state: *mut *mut c_void,
) -> Status {
    if state.is_null() {
        return null_argument(inst, function, "FMUState");
    }
    // SAFETY: non-null pointer to the importer's FMUstate variable.
    let p = unsafe { *state };
    if p.is_null() {
        return Status::Ok;
    }
    if !inst.free_state(p as *mut SavedState) {
        return inst.fail(
            Status::Error,
            &format!("{function}: FMUState was not created by this instance (or was freed)"),
        );
    }
    // SAFETY: as above, writable.
    unsafe { *state = std::ptr::null_mut() };
    Status::Ok
}

fn saved<'a>(
    inst: &'a mut Instance,
    function: &str,
    state: *mut c_void,
) -> Result<&'a [u8], Status> {
    if state.is_null() {
        return Err(null_argument(inst, function, "FMUState"));
    }
    if inst.saved_state(state as *mut SavedState).is_none() {
        return Err(inst.fail(
            Status::Error,
            &format!("{function}: FMUState was not created by this instance (or was freed)"),
        ));
    }
    Ok(&inst
        .saved_state(state as *mut SavedState)
        .expect("checked above")
        .bytes)
}

/// `serializedFMUStateSize`.
pub(crate) fn serialized_size(
    inst: &mut Instance,
    function: &str,
    state: *mut c_void,
    size: *mut usize,
) -> Status {
    if size.is_null() {
        return null_argument(inst, function, "size");
    }
    match saved(inst, function, state) {
        Ok(bytes) => {
            // SAFETY: `size` is non-null and writable.
            unsafe { *size = bytes.len() };
            Status::Ok
        }
        Err(s) => s,
    }
}

/// `serializeFMUState` into the importer's buffer of `size` bytes.
pub(crate) fn serialize(
    inst: &mut Instance,
    function: &str,
    state: *mut c_void,
    buffer: *mut u8,
    size: usize,
) -> Status {
    let len = match saved(inst, function, state) {
        Ok(bytes) => bytes.len(),
        Err(s) => return s,
    };
    if size < len {
        return inst.fail(
            Status::Error,
            &format!("{function}: buffer of {size} bytes is smaller than the state ({len} bytes)"),
        );
    }
    // SAFETY: the importer provides `size` writable bytes (or NULL, rejected by slice_mut).
    let Some(out) = (unsafe { slice_mut(buffer, len) }) else {
        return null_argument(inst, function, "serializedState");
    };
    let bytes = saved(inst, function, state).expect("checked above");
    out.copy_from_slice(bytes);
    Status::Ok
}

/// `deSerializeFMUState`: checks the bytes completely and stores them as a new state in `*state`.
pub(crate) fn deserialize(
    inst: &mut Instance,
    function: &str,
    buffer: *const u8,
    size: usize,
    state: *mut *mut c_void,
) -> Status {
    if state.is_null() {
        return null_argument(inst, function, "FMUState");
    }
    // SAFETY: the importer provides `size` readable bytes (or NULL, rejected by slice).
    let Some(bytes) = (unsafe { slice(buffer, size) }) else {
        return null_argument(inst, function, "serializedState");
    };
    if let Err(why) = inst.validate_state(bytes) {
        return inst.fail(Status::Error, &format!("{function}: {why}"));
    }
    let bytes = bytes.to_vec();
    // SAFETY: `state` is non-null and points to the importer's FMUstate variable.
    let current = unsafe { *state } as *mut SavedState;
    if !current.is_null() {
        if let Some(saved) = inst.saved_state(current) {
            saved.bytes = bytes;
            return Status::Ok;
        }
    }
    let p = inst.adopt_state(SavedState { bytes });
    // SAFETY: non-null and writable.
    unsafe { *state = p as *mut c_void };
    Status::Ok
}

//! Helpers shared by the `extern "C"` layers: the panic boundary, null-checked slices and strings,
//! and the one place instance handles are turned back into references.

use std::any::Any;
use std::ffi::{c_char, c_void, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};

use super::instance::{Instance, Mode, ModeMask};
use super::logger::Category;
use super::status::Status;

/// Every mode except Fatal.
pub const ANY_MODE: ModeMask = Mode::Instantiated.bit()
    | Mode::InitializationMode.bit()
    | Mode::StepMode.bit()
    | Mode::Terminated.bit();

/// A slice from a C pointer and length: `n == 0` is always an empty slice (the pointer may then be
/// NULL); a NULL pointer with `n > 0` gives `None`.
///
/// # Safety
/// If `p` is not NULL it must point to `n` initialised values that stay valid and unaliased by
/// writes for `'a` (the FMI calling convention guarantees this for the duration of a call).
pub unsafe fn slice<'a, T>(p: *const T, n: usize) -> Option<&'a [T]> {
    if n == 0 {
        Some(&[])
    } else if p.is_null() {
        None
    } else {
        // SAFETY: p is non-null and, by this function's contract, valid for n reads.
        Some(unsafe { std::slice::from_raw_parts(p, n) })
    }
}

/// A mutable slice from a C pointer and length, with the rules of [`slice`].
///
/// # Safety
/// If `p` is not NULL it must point to `n` writable values, not otherwise accessed during `'a`.
pub unsafe fn slice_mut<'a, T>(p: *mut T, n: usize) -> Option<&'a mut [T]> {
    if n == 0 {
        Some(&mut [])
    } else if p.is_null() {
        None
    } else {
        // SAFETY: p is non-null and, by this function's contract, valid for n exclusive writes.
        Some(unsafe { std::slice::from_raw_parts_mut(p, n) })
    }
}

/// A C string as `&str`; `None` for NULL, lossy-free only for UTF-8 (others are replaced).
///
/// # Safety
/// If `p` is not NULL it must point to a NUL-terminated string valid for `'a`.
pub unsafe fn string<'a>(p: *const c_char) -> Option<std::borrow::Cow<'a, str>> {
    if p.is_null() {
        None
    } else {
        // SAFETY: non-null and NUL-terminated by this function's contract.
        Some(unsafe { CStr::from_ptr(p) }.to_string_lossy())
    }
}

/// The text of a panic payload.
pub fn panic_message(payload: &(dyn Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into())
}

/// Runs `f` behind the panic boundary: a panic gives `fallback` and never unwinds into C.
pub fn boundary<T>(fallback: T, f: impl FnOnce() -> T) -> T {
    catch_unwind(AssertUnwindSafe(f)).unwrap_or(fallback)
}

/// The instance behind a handle, or `None` for NULL or a handle that is not a live instance.
///
/// # Safety
/// `handle` must be NULL or a pointer returned by this library's instantiate and not yet freed.
pub unsafe fn instance<'a>(handle: *mut c_void) -> Option<&'a mut Instance> {
    if handle.is_null() {
        return None;
    }
    // SAFETY: non-null handles are `Box<Instance>` pointers from instantiate (contract above);
    // the importer must not call into one instance from two threads at once (FMI rule).
    let inst = unsafe { &mut *(handle as *mut Instance) };
    inst.is_valid().then_some(inst)
}

/// One FMI call on an instance: NULL check, call trace, the allowed-mode guard, the body behind
/// the panic boundary, and the standard's consequence of the resulting status.
pub(crate) fn call(
    handle: *mut c_void,
    function: &'static str,
    allowed: ModeMask,
    body: impl FnOnce(&mut Instance) -> Status,
) -> Status {
    // SAFETY: the importer passes a handle from our instantiate (FMI calling convention).
    let Some(inst) = (unsafe { instance(handle) }) else {
        // No instance, so no logger to report through.
        return Status::Error;
    };
    let result = catch_unwind(AssertUnwindSafe(|| {
        inst.log.begin_call();
        if inst.log.is_enabled(Category::Calls) {
            inst.log.log(Status::Ok, Category::Calls, function);
        }
        if let Err(status) = inst.check_mode(function, allowed) {
            return status;
        }
        let status = body(inst);
        inst.conclude(status)
    }));
    match result {
        Ok(status) => status,
        Err(payload) => {
            let message = panic_message(payload.as_ref());
            boundary((), || {
                inst.mode = Mode::Fatal;
                inst.fail(
                    Status::Fatal,
                    &format!("{function}: internal error ({message}); the instance is unusable"),
                );
            });
            Status::Fatal
        }
    }
}

/// A refused call that needs no state: logs `why` as an Error through the instance's logger.
pub(crate) fn refuse(handle: *mut c_void, function: &'static str, why: &str) -> Status {
    call(handle, function, ANY_MODE, |inst| {
        inst.fail(Status::Error, &format!("{function}: {why}"))
    })
}

/// Logs and fails when a required pointer argument is NULL.
pub fn null_argument(inst: &Instance, function: &str, argument: &str) -> Status {
    inst.fail(
        Status::Error,
        &format!("{function}: argument `{argument}` must not be NULL"),
    )
}

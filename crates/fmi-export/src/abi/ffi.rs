//! What every row of the tables shares: the panic boundary, the call on a live instance (handle
//! lookup, trace, mode guard, the standard's consequence of the status), and [`convert`], the
//! only code that reads or writes through an importer's pointer.

use std::any::Any;
use std::ffi::{c_uint, c_void};
use std::panic::{catch_unwind, AssertUnwindSafe};

use super::handles;
use crate::instance::{Instance, ModeMask};
use crate::logger::Category;
use crate::status::Status;

/// The wire value of a status: `fmi2Status` and `fmi3Status` number them alike.
pub fn wire(status: Status) -> c_uint {
    status as c_uint
}

const _: () = {
    use fmi_sys::{fmi2, fmi3};
    assert!(fmi2::fmi2Status_fmi2OK == Status::Ok as c_uint);
    assert!(fmi3::fmi3Status_fmi3OK == Status::Ok as c_uint);
    assert!(fmi2::fmi2Status_fmi2Warning == Status::Warning as c_uint);
    assert!(fmi3::fmi3Status_fmi3Warning == Status::Warning as c_uint);
    assert!(fmi2::fmi2Status_fmi2Discard == Status::Discard as c_uint);
    assert!(fmi3::fmi3Status_fmi3Discard == Status::Discard as c_uint);
    assert!(fmi2::fmi2Status_fmi2Error == Status::Error as c_uint);
    assert!(fmi3::fmi3Status_fmi3Error == Status::Error as c_uint);
    assert!(fmi2::fmi2Status_fmi2Fatal == Status::Fatal as c_uint);
    assert!(fmi3::fmi3Status_fmi3Fatal == Status::Fatal as c_uint);
};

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

/// One FMI call on the instance behind `handle`: the handle check (a NULL, freed or foreign
/// handle, or an instance inside another call, is refused with Error without being read), the
/// call trace, the allowed-mode guard, `body` behind the panic boundary, and the standard's
/// consequence of the resulting status.
pub fn call(
    handle: *mut c_void,
    function: &'static str,
    allowed: ModeMask,
    body: impl FnOnce(&mut Instance) -> Status,
) -> c_uint {
    boundary(wire(Status::Fatal), || {
        // No live instance, so no logger to report through.
        let Ok(mut held) = handles::hold(handle) else {
            return wire(Status::Error);
        };
        let inst = held.instance();
        let result = catch_unwind(AssertUnwindSafe(|| {
            inst.log().begin_call();
            if inst.log().is_enabled(Category::Calls) {
                inst.log().log(Status::Ok, Category::Calls, function);
            }
            if let Err(status) = inst.check_mode(function, allowed) {
                return status;
            }
            let status = body(inst);
            inst.conclude(status)
        }));
        wire(match result {
            Ok(status) => status,
            Err(payload) => {
                let message = panic_message(payload.as_ref());
                boundary((), || {
                    inst.set_fatal();
                    inst.fail(
                        Status::Fatal,
                        &format!(
                            "{function}: internal error ({message}); the instance is unusable"
                        ),
                    );
                });
                Status::Fatal
            }
        })
    })
}

/// `freeInstance`: frees a live instance (now, or when the call using it returns); NULL and
/// handles that are not live are ignored.
pub fn free_instance(handle: *mut c_void) {
    handles::release(handle);
}

/// A C string as text; `None` for NULL (invalid UTF-8 is replaced).
///
/// # Safety
/// `p` is NULL or a NUL-terminated string valid during `'a`.
pub unsafe fn string<'a>(p: *const std::ffi::c_char) -> Option<std::borrow::Cow<'a, str>> {
    // SAFETY: non-null pointers are NUL-terminated strings (contract).
    (!p.is_null()).then(|| unsafe { std::ffi::CStr::from_ptr(p) }.to_string_lossy())
}

/// Logs and fails the call whose pointer argument `argument` was NULL.
pub fn missing(inst: &Instance, function: &str, argument: &str, what: convert::Missing) -> Status {
    let argument = match what {
        convert::Missing::Pointer => argument.to_string(),
        convert::Missing::Element => format!("{argument}[i]"),
    };
    inst.fail(
        Status::Error,
        &format!("{function}: argument `{argument}` must not be NULL"),
    )
}

/// The argument conversions of the table rows (`arg: kind[length]`): each turns a pointer (and
/// length) of the C signature into a Rust value, or says that a required pointer is NULL. A
/// length of 0 never needs a pointer. Outputs are `MaybeUninit`: the importer's memory is only
/// written, never read.
pub mod convert {
    use std::ffi::{c_char, c_void, CStr};
    use std::mem::MaybeUninit;

    use super::super::handles::Handle;

    /// A required pointer was NULL: the argument itself, or an element of an array of pointers.
    #[derive(Clone, Copy, Debug, PartialEq, Eq)]
    pub enum Missing {
        Pointer,
        Element,
    }

    /// `read[n]`: `n` values to read.
    ///
    /// # Safety
    /// `p` is NULL or valid for `n` reads of initialised `T`, not written during `'a`.
    pub unsafe fn read<'a, T>(p: *const T, n: usize) -> Result<&'a [T], Missing> {
        if n == 0 {
            Ok(&[])
        } else if p.is_null() {
            Err(Missing::Pointer)
        } else {
            // SAFETY: non-null and valid for n reads (contract).
            Ok(unsafe { std::slice::from_raw_parts(p, n) })
        }
    }

    /// `bytes[n]`: `n` bytes to read, whatever the C type of a byte (`fmi2Byte` is `char`, an
    /// FMI 3 Boolean array is read as bytes since a C caller may pass other values than 0 and 1).
    ///
    /// # Safety
    /// As [`read`] for `n` bytes.
    pub unsafe fn bytes<'a, T>(p: *const T, n: usize) -> Result<&'a [u8], Missing> {
        const { assert!(size_of::<T>() == 1) };
        // SAFETY: T is one byte wide, so p is valid for n byte reads (contract).
        unsafe { read(p.cast::<u8>(), n) }
    }

    /// `write[n]`: `n` values to write.
    ///
    /// # Safety
    /// `p` is NULL or valid for `n` writes of `T`, not otherwise accessed during `'a`.
    pub unsafe fn write<'a, T>(p: *mut T, n: usize) -> Result<&'a mut [MaybeUninit<T>], Missing> {
        if n == 0 {
            Ok(&mut [])
        } else if p.is_null() {
            Err(Missing::Pointer)
        } else {
            // SAFETY: non-null and valid for n writes (contract); MaybeUninit<T> has T's layout
            // and no validity requirement, so whatever the memory holds is a valid value.
            Ok(unsafe { std::slice::from_raw_parts_mut(p.cast::<MaybeUninit<T>>(), n) })
        }
    }

    /// `write_bytes[n]`: `n` bytes to write, whatever the C type of a byte.
    ///
    /// # Safety
    /// As [`write`] for `n` bytes.
    pub unsafe fn write_bytes<'a, T>(
        p: *mut T,
        n: usize,
    ) -> Result<&'a mut [MaybeUninit<u8>], Missing> {
        const { assert!(size_of::<T>() == 1) };
        // SAFETY: T is one byte wide (contract of `write` for n bytes).
        unsafe { write(p.cast::<u8>(), n) }
    }

    /// `out`: one value to write.
    ///
    /// # Safety
    /// `p` is NULL or valid for one write of `T`, not otherwise accessed during `'a`.
    pub unsafe fn out<'a, T>(p: *mut T) -> Result<&'a mut MaybeUninit<T>, Missing> {
        // SAFETY: as `write` for one value.
        unsafe { write(p, 1) }.map(|s| &mut s[0])
    }

    /// `present[n]`: only checks that the pointer of `n` values is not NULL (the row refuses
    /// the call without touching the values).
    ///
    /// # Safety
    /// Always safe (the pointer is compared, not used); `unsafe` like every conversion.
    pub unsafe fn present<T>(p: *const T, n: usize) -> Result<(), Missing> {
        if n > 0 && p.is_null() {
            Err(Missing::Pointer)
        } else {
            Ok(())
        }
    }

    /// `names[n]`: an array of `n` NUL-terminated strings, none of them NULL.
    ///
    /// # Safety
    /// `p` is NULL or valid for `n` reads; each non-NULL element is a NUL-terminated string
    /// valid during `'a`.
    pub unsafe fn names<'a>(p: *const *const c_char, n: usize) -> Result<Vec<&'a CStr>, Missing> {
        // SAFETY: contract.
        let pointers = unsafe { read(p, n) }?;
        pointers
            .iter()
            .map(|&s| {
                if s.is_null() {
                    Err(Missing::Element)
                } else {
                    // SAFETY: non-null elements are NUL-terminated strings (contract).
                    Ok(unsafe { CStr::from_ptr(s) })
                }
            })
            .collect()
    }

    /// `state`: an FMU-state handle (compared with the instance's states, never dereferenced).
    ///
    /// # Safety
    /// Always safe (only the pointer's value is used); `unsafe` like every conversion.
    pub unsafe fn state(p: *mut c_void) -> Result<Handle, Missing> {
        Handle::from_ptr(p).ok_or(Missing::Pointer)
    }

    /// `slot`: the importer's FMU-state variable (`*FMUState`), read and written as a handle.
    ///
    /// # Safety
    /// `p` is NULL or points to the importer's initialised state variable (NULL or a handle),
    /// not otherwise accessed during `'a`.
    pub unsafe fn slot<'a>(p: *mut *mut c_void) -> Result<StateSlot<'a>, Missing> {
        if p.is_null() {
            Err(Missing::Pointer)
        } else {
            // SAFETY: non-null, initialised and exclusive for 'a (contract).
            Ok(StateSlot(unsafe { &mut *p }))
        }
    }

    /// The importer's FMU-state variable.
    #[derive(Debug)]
    pub struct StateSlot<'a>(&'a mut *mut c_void);

    impl StateSlot<'_> {
        /// The handle it holds (`None`: NULL).
        pub fn current(&self) -> Option<Handle> {
            Handle::from_ptr(*self.0)
        }

        /// Stores `handle` (`None`: NULL).
        pub fn set(&mut self, handle: Option<Handle>) {
            *self.0 = handle.map_or(std::ptr::null_mut(), Handle::to_ptr);
        }
    }

    /// Initialises every element of `out` to `x` and returns it as initialised values.
    pub fn fill<T: Copy>(out: &mut [MaybeUninit<T>], x: T) -> &mut [T] {
        for o in out.iter_mut() {
            o.write(x);
        }
        // SAFETY: every element was just initialised; MaybeUninit<T> has T's layout.
        unsafe { &mut *(out as *mut [MaybeUninit<T>] as *mut [T]) }
    }
}

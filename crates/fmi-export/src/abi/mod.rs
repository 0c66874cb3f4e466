//! The C ABI as one table per FMI version ([`fmi2`], [`fmi3`]): a row per function of
//! `fmi2Functions.h` / `fmi3Functions.h`, written once, that states
//!
//! - the C signature (checked at compile time against the header's `…TYPE` typedef),
//! - the modes in which the call is allowed (a [`ModeMask`]),
//! - how its pointer arguments become Rust values (NULL-checked slices, strings, state handles:
//!   [`ffi::convert`]), and
//! - the version-neutral call on the [`Instance`](crate::instance::Instance), or a refusal with
//!   its message.
//!
//! A row is `name(c signature) -> ret => kind { … };` with one of the kinds
//!
//! | kind | what the function does |
//! | --- | --- |
//! | `text { c"…" }` | returns a static string |
//! | `new { \|catalog, f\| … }` | instantiates (the binary's [`Catalog`], the function's name) |
//! | `free {}` | frees the instance handle |
//! | `call { [modes] (arg: conversion, …) \|inst, f\| … }` | a call on a live instance |
//! | `refuse { [modes] Status "why" }` | logs `name: why`; `[modes]` defaults to any mode, the status to Error |
//! | `absent { [modes] "Type" }` | a getter / setter of a type no variable has (`n = 0` is OK) |
//!
//! The six FMU-state functions, alike in both versions but for names and C types, are one
//! header line of each table that [`__fmi_state_rows!`](crate::__fmi_state_rows) turns into rows.
//!
//! Each table is a macro that hands its rows to a callback: [`__fmi_impls!`](crate::__fmi_impls)
//! (inside this crate) makes one `pub unsafe fn` per row with the mode guard, the panic boundary
//! and the argument conversions; [`__fmi_exports!`](crate::__fmi_exports) (in the model's FMU
//! library, through [`export_fmu!`](crate::export_fmu)) makes the `extern "C"` functions that
//! forward to them, and the signature check; [`__fmi_names!`](crate::__fmi_names) makes the
//! list of names ([`fmi2::FUNCTIONS`], [`fmi3::FUNCTIONS`]).
//!
//! Raw pointers stay in this module: the row implementations are `unsafe fn`s whose contract is
//! the FMI calling convention, the conversions are the only code that reads or writes through
//! an importer's pointer, and instance and FMU-state handles are numbers looked up in registries
//! ([`handles`]), never dereferenced.
//!
//! [`Catalog`]: crate::registry::Catalog
//! [`ModeMask`]: crate::instance::ModeMask

pub mod ffi;
pub mod fmi2;
pub mod fmi3;
pub mod handles;
pub mod shared;

/// The modes of the allowed-mode masks of the tables.
pub mod modes {
    use crate::instance::{Mode, ModeMask};

    /// Instantiated.
    pub const I: ModeMask = Mode::Instantiated.bit();
    /// Initialization Mode.
    pub const N: ModeMask = Mode::InitializationMode.bit();
    /// Step Mode (FMI 2 `stepComplete`).
    pub const S: ModeMask = Mode::StepMode.bit();
    /// Terminated (also the standard's `error` state).
    pub const T: ModeMask = Mode::Terminated.bit();
    /// Event Mode (Model Exchange).
    pub const E: ModeMask = Mode::EventMode.bit();
    /// Continuous-Time Mode (Model Exchange).
    pub const C: ModeMask = Mode::ContinuousTimeMode.bit();
    /// Every mode except Fatal.
    pub const ANY: ModeMask = I | N | S | T | E | C;
    /// No mode: a function whose precondition never holds here (always an illegal call).
    pub const NEVER: ModeMask = 0;
}

/// The six FMU-state rows, alike in both versions but for their names and C types: a table
/// names them in a header (`(handle: type, state type, byte type) -> status [get set free size
/// serialize deserialize]`) before its other rows, and this adds them and calls the callback.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi_state_rows {
    ($callback:ident $pass:tt $version:ident
        ($handle:ident : $handle_ty:ty, $state:ty, $byte:ty) -> $status:ty
        [$get:ident $set:ident $free:ident $size:ident $serialize:ident $deserialize:ident]
        $($rows:tt)*) => {
        $crate::$callback! { $pass $version
            $($rows)*
            $get($handle: $handle_ty, FMUState: *mut $state) -> $status
                => call { [$crate::abi::modes::ANY] (FMUState: slot)
                    |inst, f| $crate::abi::shared::get_fmu_state(inst, f, FMUState) };
            $set($handle: $handle_ty, FMUState: $state) -> $status
                => call { [$crate::abi::modes::ANY] (FMUState: state)
                    |inst, f| $crate::abi::shared::set_fmu_state(inst, f, FMUState) };
            $free($handle: $handle_ty, FMUState: *mut $state) -> $status
                => call { [$crate::abi::modes::ANY] (FMUState: slot)
                    |inst, f| $crate::abi::shared::free_fmu_state(inst, f, FMUState) };
            $size($handle: $handle_ty, FMUState: $state, size: *mut usize) -> $status
                => call { [$crate::abi::modes::ANY] (size: out, FMUState: state)
                    |inst, f| $crate::abi::shared::serialized_size(inst, f, FMUState, size) };
            $serialize($handle: $handle_ty, FMUState: $state, serializedState: *mut $byte, size: usize) -> $status
                => call { [$crate::abi::modes::ANY] (FMUState: state, serializedState: write_bytes[size])
                    |inst, f| $crate::abi::shared::serialize(inst, f, FMUState, serializedState) };
            $deserialize($handle: $handle_ty, serializedState: *const $byte, size: usize, FMUState: *mut $state) -> $status
                => call { [$crate::abi::modes::ANY] (FMUState: slot, serializedState: bytes[size])
                    |inst, f| $crate::abi::shared::deserialize(inst, f, FMUState, serializedState) };
        }
    };
}

/// Table callback: the names, as `&[&str]`.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi_names {
    ($pass:tt $version:ident $( $name:ident ($($arg:ident : $ty:ty),*) $(-> $ret:ty)? => $kind:ident { $($body:tt)* }; )*) => {
        &[$(stringify!($name)),*]
    };
}

/// Table callback: one `pub unsafe fn` per row, in the module that invokes it.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi_impls {
    ($pass:tt $version:ident $( $name:ident ($($arg:ident : $ty:ty),*) $(-> $ret:ty)? => $kind:ident { $($body:tt)* }; )*) => {
        $( $crate::__fmi_impl! { $name ($($arg: $ty),*) $(-> $ret)? ; $kind { $($body)* } } )*
    };
}

/// One row's implementation (see the kinds in [`crate::abi`]).
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi_impl {
    ($name:ident () -> $ret:ty ; text { $text:expr }) => {
        #[doc = concat!("`", stringify!($name), "`: a static string.")]
        ///
        /// # Safety
        /// Always safe; `unsafe` like every row of the table.
        pub unsafe fn $name(_catalog: &'static $crate::registry::Catalog) -> $ret {
            $text.as_ptr()
        }
    };

    ($name:ident ($($arg:ident : $ty:ty),*) -> $ret:ty ;
        new { |$catalog:ident, $f:ident| $body:expr }) => {
        #[doc = concat!("`", stringify!($name), "`: instantiates a model of the catalog, or says why not.")]
        ///
        /// # Safety
        /// The FMI calling convention: each pointer argument is NULL or valid as the standard
        /// defines it, for the duration of the call.
        #[allow(unused_variables, unused_unsafe, clippy::too_many_arguments)]
        pub unsafe fn $name(
            $catalog: &'static $crate::registry::Catalog,
            $($arg: $ty),*
        ) -> $ret {
            let $f: &'static str = stringify!($name);
            // SAFETY: this function's contract is the body's.
            $crate::abi::ffi::boundary(::std::ptr::null_mut(), || unsafe { $body })
        }
    };

    ($name:ident ($handle:ident : $handle_ty:ty) ; free {}) => {
        #[doc = concat!("`", stringify!($name), "`: frees a live instance; anything else is ignored.")]
        ///
        /// # Safety
        /// Always safe (the handle is looked up, not dereferenced); `unsafe` like every row.
        pub unsafe fn $name(_catalog: &'static $crate::registry::Catalog, $handle: $handle_ty) {
            $crate::abi::ffi::boundary((), || $crate::abi::ffi::free_instance($handle))
        }
    };

    ($name:ident ($handle:ident : $handle_ty:ty $(, $arg:ident : $ty:ty)*) -> $ret:ty ;
        call { [$mask:expr] ($($conv:ident : $kind:ident $([$n:ident])?),*) |$inst:ident, $f:ident| $body:expr }) => {
        #[doc = concat!("`", stringify!($name), "` on a live instance.")]
        ///
        /// # Safety
        /// The FMI calling convention: each pointer argument is NULL or valid as the standard
        /// defines it (arrays for the lengths passed with them), for the duration of the call.
        #[allow(unused_variables, clippy::too_many_arguments)]
        pub unsafe fn $name(
            _catalog: &'static $crate::registry::Catalog,
            $handle: $handle_ty
            $(, $arg: $ty)*
        ) -> $ret {
            $crate::abi::ffi::call($handle, stringify!($name), $mask, |$inst| {
                let $f: &'static str = stringify!($name);
                $(
                    // SAFETY: this function's contract: the pointer is NULL (refused unless
                    // the length is 0) or valid for the length passed with it.
                    let $conv = match unsafe {
                        $crate::abi::ffi::convert::$kind($conv $(, $n)?)
                    } {
                        Ok(value) => value,
                        Err(missing) => {
                            return $crate::abi::ffi::missing($inst, $f, stringify!($conv), missing)
                        }
                    };
                )*
                $body
            })
        }
    };

    ($name:ident ($($arg:ident : $ty:ty),*) -> $ret:ty ;
        refuse { [$mask:expr] $status:ident $why:expr }) => {
        $crate::__fmi_impl! { $name ($($arg: $ty),*) -> $ret ; call { [$mask] ()
            |inst, f| inst.fail($crate::Status::$status, &format!("{f}: {}", $why)) } }
    };
    ($name:ident ($($arg:ident : $ty:ty),*) -> $ret:ty ; refuse { [$mask:expr] $why:expr }) => {
        $crate::__fmi_impl! { $name ($($arg: $ty),*) -> $ret ; refuse { [$mask] Error $why } }
    };
    ($name:ident ($($arg:ident : $ty:ty),*) -> $ret:ty ; refuse { $why:expr }) => {
        $crate::__fmi_impl! { $name ($($arg: $ty),*) -> $ret ;
            refuse { [$crate::abi::modes::ANY] Error $why } }
    };

    ($name:ident ($handle:ident : $handle_ty:ty, $vr:ident : $vr_ty:ty, $nvr:ident : $nvr_ty:ty,
        $values:ident : $values_ty:ty, $nvalues:ident : $nvalues_ty:ty) -> $ret:ty ;
        absent { [$mask:expr] $type_name:literal }) => {
        $crate::__fmi_impl! { $name ($handle: $handle_ty, $vr: $vr_ty, $nvr: $nvr_ty,
            $values: $values_ty, $nvalues: $nvalues_ty) -> $ret ;
            call { [$mask] ($vr: read[$nvr], $values: present[$nvalues])
                |inst, f| $crate::abi::shared::refuse_type(inst, f, $vr, $nvalues, $type_name) } }
    };
    ($name:ident ($handle:ident : $handle_ty:ty, $vr:ident : $vr_ty:ty, $nvr:ident : $nvr_ty:ty,
        $sizes:ident : $sizes_ty:ty, $values:ident : $values_ty:ty,
        $nvalues:ident : $nvalues_ty:ty) -> $ret:ty ;
        absent { [$mask:expr] $type_name:literal }) => {
        $crate::__fmi_impl! { $name ($handle: $handle_ty, $vr: $vr_ty, $nvr: $nvr_ty,
            $sizes: $sizes_ty, $values: $values_ty, $nvalues: $nvalues_ty) -> $ret ;
            call { [$mask] ($vr: read[$nvr], $values: present[$nvalues])
                |inst, f| $crate::abi::shared::refuse_type(inst, f, $vr, $nvalues, $type_name) } }
    };
}

/// Table callback: a module `$version` of `unsafe extern "C"` functions that forward to the
/// row implementations with the binary's `CATALOG`, each checked against the header's typedef.
/// `$attrs` is `(#[no_mangle])` for a shipped library and `()` for an in-process copy (tests).
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi_exports {
    ($attrs:tt $version:ident $( $name:ident ($($arg:ident : $ty:ty),*) $(-> $ret:ty)? => $kind:ident { $($body:tt)* }; )*) => {
        /// The exported functions of this FMI version (see `prrr_fmi_export::abi`).
        #[allow(non_snake_case, clippy::missing_safety_doc, clippy::too_many_arguments)]
        pub mod $version {
            #[allow(unused_imports)]
            use $crate::__private::fmi_sys::$version::*;
            #[allow(unused_imports)]
            use ::std::ffi::c_char;
            $(
                $crate::__fmi_export_fn! { $attrs $version $name ($($arg: $ty),*) $(-> $ret)? }
            )*
            $crate::__private::pastey::paste! {
                /// Compile-time proof that every export has the signature of the official header.
                const _: () = { $( let _: [<$name TYPE>] = Some($name); )* };
            }
        }
    };
}

/// One exported function of [`__fmi_exports!`].
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi_export_fn {
    (($($attr:tt)*) $version:ident $name:ident ($($arg:ident : $ty:ty),*) $(-> $ret:ty)?) => {
        $($attr)*
        pub unsafe extern "C" fn $name($($arg: $ty),*) $(-> $ret)? {
            // SAFETY: the caller keeps the FMI calling convention, which is the implementation's
            // contract too.
            unsafe { $crate::abi::$version::$name(&super::CATALOG, $($arg),*) }
        }
    };
}

/// Exports the FMI 2.0 and 3.0 ABI (Co-Simulation, and Model Exchange for the models that
/// declare it) of the given models (`&'static [ModelEntry]`)
/// from the crate that invokes it: the one line of a model's FMU library,
///
/// ```ignore
/// prrr_fmi_export::export_fmu!(&[prrr_model_drive::ENTRY]);
/// ```
///
/// Instantiate accepts only the GUID / instantiation token of these models and returns NULL with
/// a message naming them for any other. `export_fmu!(in_process: …)` makes the same functions
/// without `#[no_mangle]`, callable from Rust (tests).
#[macro_export]
macro_rules! export_fmu {
    (in_process: $entries:expr) => {
        $crate::export_fmu!(@emit () $entries);
    };
    ($entries:expr) => {
        $crate::export_fmu!(@emit (#[no_mangle]) $entries);
    };
    (@emit ($($attr:tt)*) $entries:expr) => {
        /// The models this binary instantiates.
        pub static CATALOG: $crate::registry::Catalog = $crate::registry::Catalog::new($entries);
        $crate::__fmi2_table!(__fmi_exports ($($attr)*));
        $crate::__fmi3_table!(__fmi_exports ($($attr)*));
    };
}

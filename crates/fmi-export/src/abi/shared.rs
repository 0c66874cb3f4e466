//! The row bodies both tables share once the arguments are converted: instantiation, debug
//! logging, get and set of every type (one generic each, with the C representation of a value
//! as a type parameter), refusals of absent types, derivatives, and the FMU-state functions.

use std::ffi::{c_int, c_void, CStr};
use std::mem::MaybeUninit;
use std::path::PathBuf;

use super::ffi::convert::{fill, StateSlot};
use super::handles::{self, Handle};
use crate::description::FmiVersion;
use crate::instance::{Instance, Interface, Scalar};
use crate::logger::{Category, Logger};
use crate::model::ModelContext;
use crate::registry::Catalog;
use crate::status::Status;
use crate::variables::ValueRef;

/// Creates an instance (for `interface`) of the model whose `version` token is `token` and
/// returns its handle, or logs why not through `log` and returns NULL.
#[allow(clippy::too_many_arguments)]
pub fn instantiate(
    catalog: &'static Catalog,
    version: FmiVersion,
    interface: Interface,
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
    let Some(handle) = Handle::fresh() else {
        return refuse(&log, "no instance handle is left".into());
    };
    match Instance::with_interface(prepared, ctx, log, interface) {
        Ok(inst) => {
            handles::register(handle, inst);
            handle.to_ptr()
        }
        Err((why, log)) => refuse(&log, format!("the model could not be created: {why}")),
    }
}

/// `setDebugLogging`: no category switches every one, otherwise only the named ones; an
/// unknown category name is an Error and changes nothing.
pub fn set_debug_logging(inst: &mut Instance, function: &str, on: bool, names: &[&CStr]) -> Status {
    let mut chosen = Vec::with_capacity(names.len());
    for name in names {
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
        inst.log().set_all(on);
    } else {
        chosen.into_iter().for_each(|c| inst.log().set(c, on));
    }
    Status::Ok
}

/// How a value of type `T` is represented in a C array of one FMI version.
pub trait Wire<T>: Copy {
    fn from_value(x: T) -> Self;
    fn to_value(self) -> T;
}

impl Wire<f64> for f64 {
    fn from_value(x: f64) -> Self {
        x
    }
    fn to_value(self) -> f64 {
        self
    }
}

impl Wire<i32> for i32 {
    fn from_value(x: i32) -> Self {
        x
    }
    fn to_value(self) -> i32 {
        self
    }
}

/// `fmi2Boolean`: an `int`, true for every value but 0.
impl Wire<bool> for c_int {
    fn from_value(x: bool) -> Self {
        c_int::from(x)
    }
    fn to_value(self) -> bool {
        self != 0
    }
}

/// `fmi3Boolean` as the layer reads it: a byte, true for every value but 0.
impl Wire<bool> for u8 {
    fn from_value(x: bool) -> Self {
        u8::from(x)
    }
    fn to_value(self) -> bool {
        self != 0
    }
}

/// `fmi3Boolean` as the layer writes it.
impl Wire<bool> for bool {
    fn from_value(x: bool) -> Self {
        x
    }
    fn to_value(self) -> bool {
        self
    }
}

/// Checks `nValues == nValueReferences` (every variable is a scalar); in FMI 2 both are `nvr`.
fn scalars(inst: &Instance, function: &str, nvr: usize, nvalues: usize) -> Result<(), Status> {
    if nvr == nvalues {
        Ok(())
    } else {
        Err(inst.fail(
            Status::Error,
            &format!("{function}: nValues = {nvalues} but {nvr} scalar value references"),
        ))
    }
}

/// A getter: the values of `vrs`, of type `T`, into the importer's array.
pub fn get<T: Scalar, C: Wire<T>>(
    inst: &mut Instance,
    function: &str,
    vrs: &[ValueRef],
    out: &mut [MaybeUninit<C>],
) -> Status {
    if let Err(s) = scalars(inst, function, vrs.len(), out.len()) {
        return s;
    }
    inst.get_as(function, vrs, out, |o, x: T| {
        o.write(C::from_value(x));
    })
}

/// A setter: every value checked before any is written.
pub fn set<T: Scalar, C: Wire<T>>(
    inst: &mut Instance,
    function: &str,
    vrs: &[ValueRef],
    values: &[C],
) -> Status {
    if let Err(s) = scalars(inst, function, vrs.len(), values.len()) {
        return s;
    }
    inst.set_as(function, vrs, values, C::to_value)
}

/// A getter or setter of a type no variable has: `n = 0` is OK, anything else is refused naming
/// the variable's real type (or the unknown value reference).
pub fn refuse_type(
    inst: &mut Instance,
    function: &str,
    vrs: &[ValueRef],
    nvalues: usize,
    type_name: &str,
) -> Status {
    match scalars(inst, function, vrs.len(), nvalues) {
        Ok(()) => inst.refuse_type(function, vrs, type_name),
        Err(s) => s,
    }
}

/// Directional (`adjoint == false`) or adjoint derivative; the array lengths must be those of
/// scalar variables (FMI 3 passes them, FMI 2 implies them).
pub fn derivative(
    inst: &mut Instance,
    function: &str,
    unknowns: &[ValueRef],
    knowns: &[ValueRef],
    seed: &[f64],
    sensitivity: &mut [MaybeUninit<f64>],
    adjoint: bool,
) -> Status {
    let (want_seed, want_sens) = if adjoint {
        (unknowns.len(), knowns.len())
    } else {
        (knowns.len(), unknowns.len())
    };
    if seed.len() != want_seed || sensitivity.len() != want_sens {
        return inst.fail(
            Status::Error,
            &format!(
                "{function}: nSeed = {}, nSensitivity = {}, expected {want_seed} and {want_sens} \
                 for scalar variables",
                seed.len(),
                sensitivity.len()
            ),
        );
    }
    let out = fill(sensitivity, 0.0);
    inst.derivative(function, unknowns, knowns, seed, out, adjoint)
}

fn not_ours(inst: &Instance, function: &str) -> Status {
    inst.fail(
        Status::Error,
        &format!("{function}: FMUState was not created by this instance (or was freed)"),
    )
}

/// A new state of `inst` holding `bytes`, or the Error that no handle is left.
fn adopt(inst: &mut Instance, function: &str, bytes: Vec<u8>) -> Result<Handle, Status> {
    inst.adopt_state(bytes).ok_or_else(|| {
        inst.fail(
            Status::Error,
            &format!("{function}: no FMU-state handle is left"),
        )
    })
}

/// `getFMUState`: saves into `*FMUState` (reusing it if it is a state of this instance, else a
/// new one when it is NULL).
pub fn get_fmu_state(inst: &mut Instance, function: &str, mut slot: StateSlot<'_>) -> Status {
    let bytes = match inst.save(function) {
        Ok(b) => b,
        Err(s) => return s,
    };
    match slot.current() {
        Some(current) => match inst.state_mut(current) {
            Some(saved) => {
                *saved = bytes;
                Status::Ok
            }
            None => inst.fail(
                Status::Error,
                &format!("{function}: *FMUState is neither NULL nor a state of this instance"),
            ),
        },
        None => match adopt(inst, function, bytes) {
            Ok(handle) => {
                slot.set(Some(handle));
                Status::Ok
            }
            Err(s) => s,
        },
    }
}

/// `setFMUState`: restores a state saved (or deserialized) by this instance.
pub fn set_fmu_state(inst: &mut Instance, function: &str, state: Handle) -> Status {
    let Some(saved) = inst.state_mut(state) else {
        return not_ours(inst, function);
    };
    let bytes = std::mem::take(saved);
    let result = inst.restore(&bytes);
    if let Some(saved) = inst.state_mut(state) {
        *saved = bytes;
    }
    match result {
        Ok(()) => Status::Ok,
        Err(why) => inst.fail(Status::Error, &format!("{function}: {why}")),
    }
}

/// `freeFMUState`: frees `*FMUState` and sets it to NULL; NULL is a no-op.
pub fn free_fmu_state(inst: &mut Instance, function: &str, mut slot: StateSlot<'_>) -> Status {
    let Some(state) = slot.current() else {
        return Status::Ok;
    };
    if !inst.free_state(state) {
        return not_ours(inst, function);
    }
    slot.set(None);
    Status::Ok
}

/// `serializedFMUStateSize`.
pub fn serialized_size(
    inst: &mut Instance,
    function: &str,
    state: Handle,
    size: &mut MaybeUninit<usize>,
) -> Status {
    match inst.state(state) {
        Some(bytes) => {
            size.write(bytes.len());
            Status::Ok
        }
        None => not_ours(inst, function),
    }
}

/// `serializeFMUState` into the importer's buffer.
pub fn serialize(
    inst: &mut Instance,
    function: &str,
    state: Handle,
    buffer: &mut [MaybeUninit<u8>],
) -> Status {
    let Some(bytes) = inst.state(state) else {
        return not_ours(inst, function);
    };
    if buffer.len() < bytes.len() {
        let len = bytes.len();
        return inst.fail(
            Status::Error,
            &format!(
                "{function}: buffer of {} bytes is smaller than the state ({len} bytes)",
                buffer.len()
            ),
        );
    }
    for (o, b) in buffer.iter_mut().zip(bytes) {
        o.write(*b);
    }
    Status::Ok
}

/// `deSerializeFMUState`: checks the bytes completely and stores them in `*FMUState` (a state
/// of this instance is overwritten, anything else replaced by a new state).
pub fn deserialize(
    inst: &mut Instance,
    function: &str,
    mut slot: StateSlot<'_>,
    bytes: &[u8],
) -> Status {
    if let Err(why) = inst.validate_state(bytes) {
        return inst.fail(Status::Error, &format!("{function}: {why}"));
    }
    if let Some(saved) = slot.current().and_then(|h| inst.state_mut(h)) {
        *saved = bytes.to_vec();
        return Status::Ok;
    }
    match adopt(inst, function, bytes.to_vec()) {
        Ok(handle) => {
            slot.set(Some(handle));
            Status::Ok
        }
        Err(s) => s,
    }
}

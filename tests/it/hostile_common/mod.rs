//! A version-neutral instance for the hostile-input tests: every FMI call of interest returns its
//! raw status (nothing asserts inside), and the messages logged since the last look can be read.
//! Built on the instantiation and log capture of `tests/common`.

#![allow(dead_code)]

use std::ffi::c_void;
use std::sync::atomic::{AtomicUsize, Ordering};

use crate::abi::fmi2::*;
use crate::abi::fmi3::*;
use prrr::fmi::registry::Prepared;
use prrr::fmi::variables::{VarType, Variable};
use prrr::fmi::FmiVersion;

use super::common::{fmi2_messages, fmi2_problem_count, Fmu2, Fmu3};

pub const OK: u32 = 0;
pub const WARNING: u32 = 1;
pub const DISCARD: u32 = 2;
pub const ERROR: u32 = 3;

/// A value of any variable type (Booleans of FMI 2 as the C `int` an importer passes).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Value {
    F64(f64),
    I32(i32),
    Bool(i32),
}

enum Raw {
    V2(Fmu2),
    V3(Fmu3),
}

/// One instance of either FMI version.
pub struct Inst {
    raw: Raw,
    pub model: &'static Prepared,
    pub version: FmiVersion,
    seen: usize,
}

unsafe impl Send for Inst {}

static NAMES: AtomicUsize = AtomicUsize::new(0);

impl Inst {
    pub fn new(model: &'static Prepared, version: FmiVersion) -> Self {
        // Debug logging off: Errors and Warnings are logged all the same.
        let raw = match version {
            FmiVersion::Fmi2 => {
                let n = NAMES.fetch_add(1, Ordering::Relaxed);
                let name = format!("hostile-{}-{n}", model.info().name);
                let f = Fmu2::of(model, &name, None);
                // SAFETY (test): live instance, no categories.
                assert_eq!(
                    unsafe { fmi2SetDebugLogging(f.c, 0, 0, std::ptr::null()) },
                    OK
                );
                Raw::V2(f)
            }
            FmiVersion::Fmi3 => {
                let f = Fmu3::of(model, None);
                // SAFETY (test): live instance, no categories.
                assert_eq!(
                    unsafe { fmi3SetDebugLogging(f.inst, false, 0, std::ptr::null()) },
                    OK
                );
                Raw::V3(f)
            }
        };
        Inst {
            raw,
            model,
            version,
            seen: 0,
        }
    }

    pub fn label(&self) -> String {
        format!("{} {:?}", self.model.info().name, self.version)
    }

    /// Every message logged so far.
    pub fn messages(&self) -> Vec<String> {
        match &self.raw {
            Raw::V2(f) => fmi2_messages(&f.name).into_iter().map(|(_, m)| m).collect(),
            Raw::V3(f) => f.messages(),
        }
    }

    /// The messages logged since the last call of `news`. (FMI 2 messages live in one list
    /// for the whole process, so this scans it: bulk loops use [`Inst::refusal_logged`].)
    pub fn news(&mut self) -> Vec<String> {
        match &self.raw {
            Raw::V2(f) => {
                let all: Vec<String> = fmi2_messages(&f.name).into_iter().map(|(_, m)| m).collect();
                let new = all[self.seen.min(all.len())..].to_vec();
                self.seen = all.len();
                new
            }
            Raw::V3(f) => {
                let log = f.log.lock().unwrap();
                let new = log[self.seen.min(log.len())..]
                    .iter()
                    .map(|(_, _, m)| m.clone())
                    .collect();
                self.seen = log.len();
                new
            }
        }
    }

    /// Number of Error/Warning messages so far (FMI 2 only, where it is cheap; 0 for FMI 3).
    pub fn problem_count(&self) -> usize {
        match &self.raw {
            Raw::V2(f) => fmi2_problem_count(&f.name),
            Raw::V3(_) => 0,
        }
    }

    /// Whether a refusal was logged since `before` (= [`Inst::problem_count`] then): a new
    /// message containing `needle`, or for FMI 2 with `read_text` false just a new Error.
    pub fn refusal_logged(&mut self, before: usize, needle: &str, read_text: bool) -> bool {
        match (&self.raw, read_text) {
            (Raw::V2(f), false) => fmi2_problem_count(&f.name) > before,
            _ => self.news().iter().any(|m| m.contains(needle)),
        }
    }

    /// The name of `function` in this version (`"DoStep"` → `fmi2DoStep` / `fmi3DoStep`).
    pub fn function(&self, fmi2: &str, fmi3: &str) -> String {
        match self.version {
            FmiVersion::Fmi2 => fmi2.to_string(),
            FmiVersion::Fmi3 => fmi3.to_string(),
        }
    }

    pub fn enter_init(&self, stop: Option<f64>) -> u32 {
        let (defined, stop) = (stop.is_some(), stop.unwrap_or(0.0));
        // SAFETY (test): live instance.
        unsafe {
            match &self.raw {
                Raw::V2(f) => {
                    let s = fmi2SetupExperiment(f.c, 0, 0.0, 0.0, i32::from(defined), stop);
                    if s != OK {
                        return s;
                    }
                    fmi2EnterInitializationMode(f.c)
                }
                Raw::V3(f) => fmi3EnterInitializationMode(f.inst, false, 0.0, 0.0, defined, stop),
            }
        }
    }

    pub fn exit_init(&self) -> u32 {
        // SAFETY (test): live instance.
        unsafe {
            match &self.raw {
                Raw::V2(f) => fmi2ExitInitializationMode(f.c),
                Raw::V3(f) => fmi3ExitInitializationMode(f.inst),
            }
        }
    }

    pub fn step(&self, t: f64, h: f64) -> u32 {
        match &self.raw {
            // SAFETY (test): live instance.
            Raw::V2(f) => unsafe { fmi2DoStep(f.c, t, h, 1) },
            Raw::V3(f) => f.step(t, h),
        }
    }

    pub fn reset(&self) -> u32 {
        // SAFETY (test): live instance.
        unsafe {
            match &self.raw {
                Raw::V2(f) => fmi2Reset(f.c),
                Raw::V3(f) => fmi3Reset(f.inst),
            }
        }
    }

    pub fn set(&self, vr: u32, x: Value) -> u32 {
        // SAFETY (test): one value reference and one value.
        unsafe {
            match (&self.raw, x) {
                (Raw::V2(f), Value::F64(x)) => fmi2SetReal(f.c, &vr, 1, &x),
                (Raw::V2(f), Value::I32(x)) => fmi2SetInteger(f.c, &vr, 1, &x),
                (Raw::V2(f), Value::Bool(x)) => fmi2SetBoolean(f.c, &vr, 1, &x),
                (Raw::V3(f), Value::F64(x)) => fmi3SetFloat64(f.inst, &vr, 1, &x, 1),
                (Raw::V3(f), Value::I32(x)) => fmi3SetInt32(f.inst, &vr, 1, &x, 1),
                (Raw::V3(f), Value::Bool(x)) => fmi3SetBoolean(f.inst, &vr, 1, &(x != 0), 1),
            }
        }
    }

    /// Reads `vrs` (all of type Float64) in one call.
    pub fn get_f64s(&self, vrs: &[u32]) -> (u32, Vec<f64>) {
        let mut out = vec![f64::NAN; vrs.len()];
        // SAFETY (test): `vrs.len()` value references and values.
        let s = unsafe {
            match &self.raw {
                Raw::V2(f) => fmi2GetReal(f.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()),
                Raw::V3(f) => {
                    fmi3GetFloat64(f.inst, vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), vrs.len())
                }
            }
        };
        (s, out)
    }

    /// Reads one variable of any type.
    pub fn get(&self, v: &Variable) -> (u32, Value) {
        let vr = v.vr;
        // SAFETY (test): one value reference and one value.
        unsafe {
            match (&self.raw, v.ty) {
                (_, VarType::Float64) => {
                    let (s, x) = self.get_f64s(&[vr]);
                    (s, Value::F64(x[0]))
                }
                (Raw::V2(f), VarType::Int32) => {
                    let mut x = 0;
                    (fmi2GetInteger(f.c, &vr, 1, &mut x), Value::I32(x))
                }
                (Raw::V2(f), VarType::Boolean) => {
                    let mut x = 0;
                    (fmi2GetBoolean(f.c, &vr, 1, &mut x), Value::Bool(x))
                }
                (Raw::V3(f), VarType::Int32) => {
                    let mut x = 0;
                    (fmi3GetInt32(f.inst, &vr, 1, &mut x, 1), Value::I32(x))
                }
                (Raw::V3(f), VarType::Boolean) => {
                    let mut x = false;
                    (
                        fmi3GetBoolean(f.inst, &vr, 1, &mut x, 1),
                        Value::Bool(i32::from(x)),
                    )
                }
            }
        }
    }

    /// Saves the state and serializes it (`None` if a call fails).
    pub fn serialized_state(&self) -> Option<Vec<u8>> {
        let mut state: *mut c_void = std::ptr::null_mut();
        let mut size = 0usize;
        // SAFETY (test): live instance, valid out pointers and a buffer of the reported size.
        unsafe {
            match &self.raw {
                Raw::V2(f) => {
                    let mut ok = fmi2GetFMUstate(f.c, &mut state) <= WARNING;
                    ok &= fmi2SerializedFMUstateSize(f.c, state, &mut size) == OK;
                    let mut buf = vec![0u8; size];
                    ok &= fmi2SerializeFMUstate(f.c, state, buf.as_mut_ptr().cast(), size) == OK;
                    ok &= fmi2FreeFMUstate(f.c, &mut state) == OK;
                    ok.then_some(buf)
                }
                Raw::V3(f) => {
                    let mut ok = fmi3GetFMUState(f.inst, &mut state) <= WARNING;
                    ok &= fmi3SerializedFMUStateSize(f.inst, state, &mut size) == OK;
                    let mut buf = vec![0u8; size];
                    ok &= fmi3SerializeFMUState(f.inst, state, buf.as_mut_ptr(), size) == OK;
                    ok &= fmi3FreeFMUState(f.inst, &mut state) == OK;
                    ok.then_some(buf)
                }
            }
        }
    }

    /// Deserializes `bytes` and sets the state; returns the first status that is not OK (and
    /// which of the two calls gave it).
    pub fn restore(&self, bytes: &[u8]) -> (u32, &'static str) {
        let mut state: *mut c_void = std::ptr::null_mut();
        // SAFETY (test): `bytes` is readable for its length; valid out pointers.
        unsafe {
            match &self.raw {
                Raw::V2(f) => {
                    let s = fmi2DeSerializeFMUstate(
                        f.c,
                        bytes.as_ptr().cast(),
                        bytes.len(),
                        &mut state,
                    );
                    if s != OK {
                        return (s, "fmi2DeSerializeFMUstate");
                    }
                    let s = fmi2SetFMUstate(f.c, state);
                    fmi2FreeFMUstate(f.c, &mut state);
                    (s, "fmi2SetFMUstate")
                }
                Raw::V3(f) => {
                    let s =
                        fmi3DeserializeFMUState(f.inst, bytes.as_ptr(), bytes.len(), &mut state);
                    if s != OK {
                        return (s, "fmi3DeserializeFMUState");
                    }
                    let s = fmi3SetFMUState(f.inst, state);
                    fmi3FreeFMUState(f.inst, &mut state);
                    (s, "fmi3SetFMUState")
                }
            }
        }
    }
}

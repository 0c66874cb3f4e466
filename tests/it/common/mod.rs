//! Test helpers: the drive model's tokens, log capture for both ABIs, and thin owners of FMI 2 /
//! FMI 3 instances that call the exported `extern "C"` functions directly.

#![allow(dead_code)]

pub mod fuzz;

use std::collections::BTreeMap;
use std::ffi::{c_char, c_void, CStr, CString};
use std::sync::{Mutex, Once};

use crate::abi::fmi2::*;
use crate::abi::fmi3::*;
use fmi_sys::fmi2 as sys2;
use fmi_sys::fmi3 as sys3;
use prrr::fmi::registry::Prepared;

pub const OK: u32 = 0;
pub const WARNING: u32 = 1;
pub const DISCARD: u32 = 2;
pub const ERROR: u32 = 3;
pub const FATAL: u32 = 4;

pub fn drive() -> &'static Prepared {
    prrr::models::catalog()
        .by_name("drive")
        .expect("drive is registered")
}

pub fn manipulator() -> &'static Prepared {
    prrr::models::catalog()
        .by_name("manipulator")
        .expect("manipulator is registered")
}

pub fn cstring(s: &str) -> CString {
    CString::new(s).unwrap()
}

// ---- FMI 2 logging: fmi-sys's C handler formats the variadic call and forwards to `log` --------

struct Capture;

static RECORDS: Mutex<Vec<(String, log::Level, String)>> = Mutex::new(Vec::new());
/// Warning-or-worse messages per instance name (cheap to query in the fuzz loop).
static PROBLEMS: Mutex<BTreeMap<String, usize>> = Mutex::new(BTreeMap::new());

impl log::Log for Capture {
    fn enabled(&self, _: &log::Metadata) -> bool {
        true
    }
    fn log(&self, record: &log::Record) {
        if record.level() <= log::Level::Warn {
            *PROBLEMS
                .lock()
                .unwrap()
                .entry(record.target().to_string())
                .or_default() += 1;
        }
        RECORDS.lock().unwrap().push((
            record.target().to_string(),
            record.level(),
            record.args().to_string(),
        ));
    }
    fn flush(&self) {}
}

fn init_log() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        log::set_logger(&Capture).unwrap();
        log::set_max_level(log::LevelFilter::Trace);
    });
}

/// Number of Warning-or-worse messages logged so far by the FMI 2 instance `instance`.
pub fn fmi2_problem_count(instance: &str) -> usize {
    PROBLEMS.lock().unwrap().get(instance).copied().unwrap_or(0)
}

/// Every message logged so far by the FMI 2 instance named `instance`.
pub fn fmi2_messages(instance: &str) -> Vec<(log::Level, String)> {
    RECORDS
        .lock()
        .unwrap()
        .iter()
        .filter(|(target, _, _)| target == instance)
        .map(|(_, level, msg)| (*level, msg.clone()))
        .collect()
}

pub fn fmi2_callbacks() -> sys2::fmi2CallbackFunctions {
    init_log();
    sys2::fmi2CallbackFunctions {
        logger: Some(sys2::logger::callback_logger_handler),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: std::ptr::null_mut(),
    }
}

/// An FMI 2 instance (of the drive unless made by `of`), freed on drop. Instance names must be
/// unique per test.
pub struct Fmu2 {
    pub c: *mut c_void,
    pub name: String,
    callbacks: Box<sys2::fmi2CallbackFunctions>,
}

impl Fmu2 {
    pub fn new(name: &str) -> Self {
        Self::with_resources(name, None)
    }

    pub fn with_resources(name: &str, uri: Option<&str>) -> Self {
        Self::of(drive(), name, uri)
    }

    /// An instance of `model` (resources at `uri`, if any).
    pub fn of(model: &Prepared, name: &str, uri: Option<&str>) -> Self {
        let callbacks = Box::new(fmi2_callbacks());
        let n = cstring(name);
        let guid = cstring(&model.fmi2.token);
        let uri = uri.map(cstring);
        // SAFETY (test): valid strings and callbacks that outlive the instance.
        let c = unsafe {
            fmi2Instantiate(
                n.as_ptr(),
                sys2::fmi2Type_fmi2CoSimulation,
                guid.as_ptr(),
                uri.as_ref().map_or(std::ptr::null(), |u| u.as_ptr()),
                &*callbacks,
                0,
                1,
            )
        };
        assert!(
            !c.is_null(),
            "instantiate failed: {:?}",
            fmi2_messages(name)
        );
        Fmu2 {
            c,
            name: name.to_string(),
            callbacks,
        }
    }

    pub fn messages(&self) -> Vec<String> {
        fmi2_messages(&self.name)
            .into_iter()
            .map(|(_, m)| m)
            .collect()
    }

    pub fn errors(&self) -> Vec<String> {
        fmi2_messages(&self.name)
            .into_iter()
            .filter(|(l, _)| *l <= log::Level::Warn)
            .map(|(_, m)| m)
            .collect()
    }

    /// setup → enter → exit initialization.
    pub fn init(&self, start: f64, stop: Option<f64>) {
        unsafe {
            assert_eq!(
                fmi2SetupExperiment(
                    self.c,
                    0,
                    0.0,
                    start,
                    stop.is_some() as i32,
                    stop.unwrap_or(0.0)
                ),
                OK
            );
            assert_eq!(fmi2EnterInitializationMode(self.c), OK);
            assert_eq!(
                fmi2ExitInitializationMode(self.c),
                OK,
                "{:?}",
                self.messages()
            );
        }
    }

    pub fn set_real(&self, vr: u32, x: f64) -> u32 {
        unsafe { fmi2SetReal(self.c, &vr, 1, &x) }
    }

    pub fn real(&self, vr: u32) -> f64 {
        let mut x = f64::NAN;
        assert_eq!(
            unsafe { fmi2GetReal(self.c, &vr, 1, &mut x) },
            OK,
            "{:?}",
            self.messages()
        );
        x
    }

    pub fn step(&self, t: f64, h: f64) -> u32 {
        unsafe { fmi2DoStep(self.c, t, h, 1) }
    }
}

impl Drop for Fmu2 {
    fn drop(&mut self) {
        unsafe { fmi2FreeInstance(self.c) };
        let _ = &self.callbacks;
    }
}

// ---- FMI 3: the log callback writes into the instance environment we pass ------------------------

/// Messages of one FMI 3 instance: (status, category, message).
pub type Log3 = Mutex<Vec<(u32, String, String)>>;

pub unsafe extern "C" fn log3(
    env: *mut c_void,
    status: sys3::fmi3Status,
    category: *const c_char,
    message: *const c_char,
) {
    let log = unsafe { &*(env as *const Log3) };
    let s = |p: *const c_char| unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned();
    log.lock().unwrap().push((status, s(category), s(message)));
}

/// An FMI 3 instance (of the drive unless made by `of`), freed on drop.
pub struct Fmu3 {
    pub inst: *mut c_void,
    pub log: Box<Log3>,
}

unsafe impl Send for Fmu3 {}

impl Fmu3 {
    pub fn new() -> Self {
        Self::with_resources(None)
    }

    pub fn with_resources(path: Option<&str>) -> Self {
        Self::of(drive(), path)
    }

    /// An instance of `model` (resources at `path`, if any).
    pub fn of(model: &Prepared, path: Option<&str>) -> Self {
        let log: Box<Log3> = Box::new(Mutex::new(Vec::new()));
        let name = cstring("fmi3-test");
        let token = cstring(&model.fmi3.token);
        let path = path.map(cstring);
        let inst = unsafe {
            fmi3InstantiateCoSimulation(
                name.as_ptr(),
                token.as_ptr(),
                path.as_ref().map_or(std::ptr::null(), |p| p.as_ptr()),
                false,
                true,
                false,
                false,
                std::ptr::null(),
                0,
                &*log as *const Log3 as *mut c_void,
                Some(log3),
                None,
            )
        };
        assert!(
            !inst.is_null(),
            "instantiate failed: {:?}",
            log.lock().unwrap()
        );
        Fmu3 { inst, log }
    }

    pub fn messages(&self) -> Vec<String> {
        self.log
            .lock()
            .unwrap()
            .iter()
            .map(|(_, _, m)| m.clone())
            .collect()
    }

    /// Number of messages with status ≥ Warning.
    pub fn error_count(&self) -> usize {
        self.log
            .lock()
            .unwrap()
            .iter()
            .filter(|(s, _, _)| *s >= WARNING)
            .count()
    }

    pub fn init(&self, start: f64, stop: Option<f64>) {
        unsafe {
            assert_eq!(
                fmi3EnterInitializationMode(
                    self.inst,
                    false,
                    0.0,
                    start,
                    stop.is_some(),
                    stop.unwrap_or(0.0)
                ),
                OK
            );
            assert_eq!(
                fmi3ExitInitializationMode(self.inst),
                OK,
                "{:?}",
                self.messages()
            );
        }
    }

    pub fn set(&self, vr: u32, x: f64) -> u32 {
        unsafe { fmi3SetFloat64(self.inst, &vr, 1, &x, 1) }
    }

    pub fn get(&self, vr: u32) -> f64 {
        let mut x = f64::NAN;
        assert_eq!(
            unsafe { fmi3GetFloat64(self.inst, &vr, 1, &mut x, 1) },
            OK,
            "{:?}",
            self.messages()
        );
        x
    }

    pub fn step(&self, t: f64, h: f64) -> u32 {
        let (mut event, mut terminate, mut early, mut last) = (false, false, false, 0.0);
        unsafe {
            fmi3DoStep(
                self.inst,
                t,
                h,
                true,
                &mut event,
                &mut terminate,
                &mut early,
                &mut last,
            )
        }
    }
}

impl Drop for Fmu3 {
    fn drop(&mut self) {
        unsafe { fmi3FreeInstance(self.inst) };
    }
}

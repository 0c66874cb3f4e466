//! Logging through the importer's callback, with the log categories of `<LogCategories>`.
//!
//! Error and Fatal messages are always sent (if the importer gave a callback); every other category
//! is sent only while enabled, by `loggingOn` at instantiation and by `setDebugLogging`.

use std::cell::Cell;
use std::ffi::{c_char, c_void, CStr, CString};

use super::status::Status;

/// The log categories declared in every model description; `setDebugLogging` accepts exactly these.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Category {
    /// Model and instance events: initialization, resources, parameter changes in step mode.
    Events,
    /// Warnings.
    Warning,
    /// Errors (always logged).
    Error,
    /// Fatal errors (always logged).
    Fatal,
    /// A trace line for every FMI call (verbose).
    Calls,
}

impl Category {
    pub const ALL: [Category; 5] = [
        Category::Events,
        Category::Warning,
        Category::Error,
        Category::Fatal,
        Category::Calls,
    ];

    pub fn name(self) -> &'static CStr {
        match self {
            Category::Events => c"logEvents",
            Category::Warning => c"logStatusWarning",
            Category::Error => c"logStatusError",
            Category::Fatal => c"logStatusFatal",
            Category::Calls => c"logCalls",
        }
    }

    pub fn description(self) -> &'static str {
        match self {
            Category::Events => {
                "Instance and model events (initialization, resources, tunable changes)"
            }
            Category::Warning => "Warnings",
            Category::Error => "Errors: refused calls and model failures (always logged)",
            Category::Fatal => "Fatal errors (always logged)",
            Category::Calls => "Every FMI function call (verbose)",
        }
    }

    /// The category of that name, if declared.
    pub fn from_name(name: &CStr) -> Option<Category> {
        Category::ALL.into_iter().find(|c| c.name() == name)
    }

    fn bit(self) -> u8 {
        1 << self as u8
    }
}

/// FMI 2 logger: `(env, instanceName, status, category, format, ...)`.
pub type Fmi2LogFn =
    unsafe extern "C" fn(*mut c_void, *const c_char, u32, *const c_char, *const c_char, ...);
/// FMI 3 logger: `(instanceEnvironment, status, category, message)`.
pub type Fmi3LogFn = unsafe extern "C" fn(*mut c_void, u32, *const c_char, *const c_char);

/// Where messages go.
#[derive(Debug)]
pub enum Sink {
    None,
    Fmi2 {
        log: Fmi2LogFn,
        env: *mut c_void,
        instance_name: CString,
    },
    Fmi3 {
        log: Fmi3LogFn,
        env: *mut c_void,
    },
}

/// One instance's logger. Also remembers the worst status logged during the current call, so that
/// a model warning turns the call's result into Warning.
#[derive(Debug)]
pub struct Logger {
    sink: Sink,
    enabled: Cell<u8>,
    worst: Cell<Status>,
}

impl Logger {
    /// A logger; `logging_on` enables every category (otherwise only warnings and errors).
    pub fn new(sink: Sink, logging_on: bool) -> Self {
        let logger = Logger {
            sink,
            enabled: Cell::new(0),
            worst: Cell::new(Status::Ok),
        };
        logger.set_all(logging_on);
        logger
    }

    /// Enables or disables every category (warnings and errors stay on when disabling all, as
    /// after instantiation with `loggingOn = false`).
    pub fn set_all(&self, on: bool) {
        let always = Category::Warning.bit() | Category::Error.bit() | Category::Fatal.bit();
        self.enabled.set(if on { 0xff } else { always });
    }

    pub fn set(&self, category: Category, on: bool) {
        let bits = self.enabled.get();
        self.enabled.set(if on {
            bits | category.bit()
        } else {
            bits & !category.bit()
        });
    }

    #[inline]
    pub fn is_enabled(&self, category: Category) -> bool {
        matches!(category, Category::Error | Category::Fatal)
            || self.enabled.get() & category.bit() != 0
    }

    /// Starts a new FMI call: forgets the worst status of the previous one.
    pub fn begin_call(&self) {
        self.worst.set(Status::Ok);
    }

    /// The worst status logged since [`Logger::begin_call`].
    pub fn worst(&self) -> Status {
        self.worst.get()
    }

    /// Sends `message` if its category is enabled; records `status` either way.
    pub fn log(&self, status: Status, category: Category, message: &str) {
        // Read `enabled` before writing `worst`, its neighbour: the other order stalls a wide
        // load on the narrow store just made (store forwarding), on every FMI call.
        let enabled = self.is_enabled(category);
        self.worst.set(self.worst.get().max(status));
        if !enabled {
            return;
        }
        let text = CString::new(message.replace('\0', " ")).expect("NULs were replaced");
        match &self.sink {
            Sink::None => {}
            Sink::Fmi2 {
                log,
                env,
                instance_name,
            } => {
                // SAFETY: `log` is the importer's logger from fmi2CallbackFunctions; every pointer
                // passed is a valid NUL-terminated string for the duration of the call, and the
                // message goes through a "%s" format, never as the format itself.
                unsafe {
                    log(
                        *env,
                        instance_name.as_ptr(),
                        status.to_fmi2(),
                        category.name().as_ptr(),
                        c"%s".as_ptr(),
                        text.as_ptr(),
                    )
                }
            }
            Sink::Fmi3 { log, env } => {
                // SAFETY: `log` is the importer's logMessage callback; `env` is its own
                // instanceEnvironment passed back unchanged; the strings live through the call.
                unsafe {
                    log(
                        *env,
                        status.to_fmi3(),
                        category.name().as_ptr(),
                        text.as_ptr(),
                    )
                }
            }
        }
    }

    pub fn error(&self, message: &str) {
        self.log(Status::Error, Category::Error, message);
    }

    pub fn warning(&self, message: &str) {
        self.log(Status::Warning, Category::Warning, message);
    }

    pub fn event(&self, message: &str) {
        self.log(Status::Ok, Category::Events, message);
    }
}

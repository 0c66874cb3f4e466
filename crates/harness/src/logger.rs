//! Collecting what an FMU logs through its callback, per instance.
//!
//! Each instance owns a boxed [`Environment`] whose address is the FMI 2 `componentEnvironment` /
//! FMI 3 `instanceEnvironment`. The FMI 2 logger is variadic and lives in `fmi2_logger.c`; it
//! formats the message and calls [`Environment::forward`]. The FMI 3 logger is [`fmi3_log`].

use std::collections::VecDeque;
use std::ffi::{c_char, c_uint, c_void, CStr};
use std::fmt;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

use prrr_fmi_vocabulary::{Status, UnknownStatus};

/// How many messages an instance keeps; older ones are dropped (a chatty FMU in a long run must
/// not grow memory without bound).
pub const RETAINED_MESSAGES: usize = 10_000;

/// One message an FMU logged.
#[derive(Debug, Clone, PartialEq)]
pub struct LogMessage {
    pub instance: String,
    /// The status the FMU logged with, or the number it passed if that is no status.
    pub status: Result<Status, UnknownStatus>,
    pub category: String,
    pub message: String,
}

impl fmt::Display for LogMessage {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let status: &dyn fmt::Display = match &self.status {
            Ok(status) => status,
            Err(unknown) => unknown,
        };
        write!(
            f,
            "[{}] {} {}: {}",
            self.instance, status, self.category, self.message
        )
    }
}

/// The messages of one instance, shared with whoever wants to read them.
#[derive(Debug)]
pub struct LogSink {
    instance: String,
    echo: bool,
    total: AtomicUsize,
    messages: Mutex<VecDeque<LogMessage>>,
}

impl LogSink {
    /// A sink for `instance`; with `echo`, every message is also printed to stderr.
    pub fn new(instance: &str, echo: bool) -> Arc<Self> {
        Arc::new(Self {
            instance: instance.to_owned(),
            echo,
            total: AtomicUsize::new(0),
            messages: Mutex::new(VecDeque::new()),
        })
    }

    /// The retained messages, oldest first.
    pub fn messages(&self) -> Vec<LogMessage> {
        self.lock().iter().cloned().collect()
    }

    /// How many messages were logged so far (including dropped ones). Cheap: no lock.
    pub fn count(&self) -> usize {
        self.total.load(Ordering::Acquire)
    }

    /// The retained messages logged after the first `count`.
    pub fn since(&self, count: usize) -> Vec<LogMessage> {
        let messages = self.lock();
        let new = self.count().saturating_sub(count).min(messages.len());
        messages
            .iter()
            .skip(messages.len() - new)
            .cloned()
            .collect()
    }

    pub fn push(&self, message: LogMessage) {
        if self.echo {
            eprintln!("{message}");
        }
        let mut messages = self.lock();
        if messages.len() == RETAINED_MESSAGES {
            messages.pop_front();
        }
        messages.push_back(message);
        self.total.fetch_add(1, Ordering::Release);
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, VecDeque<LogMessage>> {
        // A panic while holding the lock cannot leave the deque inconsistent: keep using it.
        self.messages.lock().unwrap_or_else(|e| e.into_inner())
    }
}

/// Signature of the Rust function the C logger calls with the finished message.
type ForwardFn = unsafe extern "C" fn(
    environment: *mut c_void,
    instance_name: *const c_char,
    status: c_uint,
    category: *const c_char,
    message: *const c_char,
);

/// What the FMU gets as its environment pointer. `repr(C)` with `forward` first: the C logger
/// reads that field (see `fmi2_logger.c`).
#[repr(C)]
pub struct Environment {
    forward: ForwardFn,
    pub sink: Arc<LogSink>,
}

impl Environment {
    pub fn new(sink: Arc<LogSink>) -> Box<Self> {
        Box::new(Self {
            forward: forward_fmi2,
            sink,
        })
    }
}

extern "C" {
    /// The variadic FMI 2 logger of `fmi2_logger.c`.
    pub(crate) fn prrr_harness_fmi2_logger(
        environment: *mut c_void,
        instance_name: *const c_char,
        status: fmi_sys::fmi2::fmi2Status,
        category: *const c_char,
        format: *const c_char,
        ...
    );
}

/// Copies a C string the FMU gave us; NULL and invalid UTF-8 are tolerated.
///
/// # Safety
/// `text` is NULL or points to a NUL-terminated string valid for the duration of the call.
unsafe fn owned(text: *const c_char) -> String {
    if text.is_null() {
        return String::new();
    }
    // SAFETY: non-null and NUL-terminated by the caller's contract (the FMI logger's arguments).
    unsafe { CStr::from_ptr(text) }
        .to_string_lossy()
        .into_owned()
}

/// Called by the C logger with a formatted message.
unsafe extern "C" fn forward_fmi2(
    environment: *mut c_void,
    instance_name: *const c_char,
    status: c_uint,
    category: *const c_char,
    message: *const c_char,
) {
    // No panic may unwind into the FMU's C frames.
    let _ = std::panic::catch_unwind(|| {
        // SAFETY: `environment` is the address of the instance's boxed `Environment`, alive until
        // after the instance is freed; the C side has checked it for NULL.
        let environment = unsafe { &*(environment as *const Environment) };
        // SAFETY: the strings are the logger's arguments, valid during this call.
        let (instance, category, message) =
            unsafe { (owned(instance_name), owned(category), owned(message)) };
        environment.sink.push(LogMessage {
            instance,
            status: Status::from_fmi2(status),
            category,
            message,
        });
    });
}

/// The FMI 3 `fmi3LogMessageCallback` (not variadic: the FMU formats the message).
pub(crate) unsafe extern "C" fn fmi3_log(
    environment: *mut c_void,
    status: fmi_sys::fmi3::fmi3Status,
    category: *const c_char,
    message: *const c_char,
) {
    let _ = std::panic::catch_unwind(|| {
        if environment.is_null() {
            return;
        }
        // SAFETY: non-null, and the FMU passes back our `instanceEnvironment`: the address of the
        // instance's boxed `Environment`, alive until after the instance is freed.
        let environment = unsafe { &*(environment as *const Environment) };
        // SAFETY: the strings are the callback's arguments, valid during this call.
        let (category, message) = unsafe { (owned(category), owned(message)) };
        environment.sink.push(LogMessage {
            instance: environment.sink.instance.clone(),
            status: Status::from_fmi3(status),
            category,
            message,
        });
    });
}

//! The handles the importer holds — `fmi2Component` / `fmi3Instance` and `fmi2FMUstate` /
//! `fmi3FMUState` — and the registry of live instances behind them.
//!
//! A handle is not an address: it is a number drawn once per process from a counter and never
//! reused, carried in a pointer without provenance. Nothing is ever read through it. An instance
//! handle is looked up in the registry of live instances, so a freed, foreign or NULL handle —
//! or the handle of an FMU state passed as an instance — is refused without touching memory; an
//! FMU-state handle is looked up among the states of the instance it is passed to, so a state of
//! another instance, or a freed one, is refused the same way. On 64-bit targets every handle has
//! its top 16 bits set to a tag that no user-space address has, so no real pointer equals one.
//!
//! The registry keeps each instance behind a reference count and a busy flag: a call holds the
//! instance for its duration, a second call into the same instance meanwhile (a re-entrant call
//! from a log callback, or another thread breaking the FMI rule of one call at a time per
//! instance) is refused, and freeing an instance during a call (same causes) removes its handle
//! at once but drops the instance only when that call returns.

use std::cell::UnsafeCell;
use std::collections::BTreeMap;
use std::ffi::c_void;
use std::num::NonZeroUsize;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, MutexGuard, PoisonError};

use crate::instance::Instance;

/// An opaque handle value: unique in the process, never reused.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Handle(NonZeroUsize);

/// The top bits of every handle on 64-bit targets (no user-space address has them).
const TAG: usize = if usize::BITS == 64 {
    0x7072_usize.wrapping_shl(48)
} else {
    0
};
/// Handles are multiples of 16 below the tag (pointer-like alignment).
const SHIFT: u32 = 4;
/// Numbers are drawn below this bound; beyond it no handle is made (never in practice).
const LIMIT: usize = if usize::BITS == 64 {
    1_usize.wrapping_shl(48 - SHIFT)
} else {
    usize::MAX >> SHIFT
};

static NEXT: AtomicUsize = AtomicUsize::new(1);

impl Handle {
    /// A handle never handed out before, or `None` once the counter is exhausted.
    pub fn fresh() -> Option<Handle> {
        let n = NEXT.fetch_add(1, Ordering::Relaxed);
        if n >= LIMIT {
            // Keep the counter from wrapping around into numbers already handed out.
            NEXT.store(LIMIT, Ordering::Relaxed);
            return None;
        }
        NonZeroUsize::new(TAG | (n << SHIFT)).map(Handle)
    }

    /// The handle a pointer carries (`None` for NULL). Reads only the pointer's value.
    pub fn from_ptr(p: *mut c_void) -> Option<Handle> {
        NonZeroUsize::new(p.addr()).map(Handle)
    }

    /// The pointer value given to the importer.
    pub fn to_ptr(self) -> *mut c_void {
        std::ptr::without_provenance_mut(self.0.get())
    }
}

/// One live instance: the instance and whether a call is using it.
struct Slot {
    busy: AtomicBool,
    instance: UnsafeCell<Instance>,
}

// SAFETY: `instance` is only reached through `Held`, and a `Held` exists only while `busy` was
// swapped from false to true by it (acquire) and is reset when it drops (release): at most one
// thread accesses the instance at a time. An instance may move between threads as FMI permits
// (one call at a time, from any thread); its logger's raw pointers are the importer's callback
// and environment, which FMI requires to be usable from the threads that call the FMU.
unsafe impl Send for Slot {}
// SAFETY: as above.
unsafe impl Sync for Slot {}

/// The live instances, by handle.
static LIVE: Mutex<BTreeMap<Handle, Arc<Slot>>> = Mutex::new(BTreeMap::new());

fn live() -> MutexGuard<'static, BTreeMap<Handle, Arc<Slot>>> {
    // A panic never happens while the map is locked (no user code runs under the lock), but if
    // one did, the map itself is still consistent.
    LIVE.lock().unwrap_or_else(PoisonError::into_inner)
}

/// Registers `instance` under `handle` (a fresh one).
pub fn register(handle: Handle, instance: Instance) {
    let slot = Arc::new(Slot {
        busy: AtomicBool::new(false),
        instance: UnsafeCell::new(instance),
    });
    live().insert(handle, slot);
}

/// Unregisters the instance behind `p`; it is dropped now, or when the call using it returns.
/// Returns false for NULL and for pointers that are not live handles.
pub fn release(p: *mut c_void) -> bool {
    let Some(handle) = Handle::from_ptr(p) else {
        return false;
    };
    let slot = live().remove(&handle);
    // Dropped here, outside the lock: the instance's drop runs model code.
    slot.is_some()
}

/// Exclusive use of one live instance for the duration of a call.
pub struct Held {
    slot: Arc<Slot>,
}

/// Why a handle gives no instance.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Refused {
    /// NULL, freed, or never a handle of this library.
    NotLive,
    /// The instance is inside another call.
    Busy,
}

/// Takes the instance behind `p` for one call.
pub fn hold(p: *mut c_void) -> Result<Held, Refused> {
    let handle = Handle::from_ptr(p).ok_or(Refused::NotLive)?;
    let slot = live().get(&handle).cloned().ok_or(Refused::NotLive)?;
    if slot
        .busy
        .compare_exchange(false, true, Ordering::Acquire, Ordering::Relaxed)
        .is_err()
    {
        return Err(Refused::Busy);
    }
    Ok(Held { slot })
}

impl Held {
    /// The held instance.
    pub fn instance(&mut self) -> &mut Instance {
        // SAFETY: this `Held` set `busy` (see `hold`), so no other `Held` of this slot exists
        // until it drops, and `&mut self` makes this the only reference derived from it.
        unsafe { &mut *self.slot.instance.get() }
    }
}

impl Drop for Held {
    fn drop(&mut self) {
        self.slot.busy.store(false, Ordering::Release);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn handles_are_unique_tagged_and_round_trip() {
        let a = Handle::fresh().unwrap();
        let b = Handle::fresh().unwrap();
        assert_ne!(a, b);
        assert_eq!(Handle::from_ptr(a.to_ptr()), Some(a));
        assert_eq!(Handle::from_ptr(std::ptr::null_mut()), None);
        if usize::BITS == 64 {
            assert_eq!(a.to_ptr().addr() >> 48, 0x7072);
        }
        assert_eq!(a.to_ptr().addr() % 16, 0);
    }

    #[test]
    fn unknown_pointers_are_not_live() {
        let mut local = 0u64;
        let p = (&mut local as *mut u64).cast::<c_void>();
        assert_eq!(hold(p).err(), Some(Refused::NotLive));
        assert_eq!(hold(std::ptr::null_mut()).err(), Some(Refused::NotLive));
        assert!(!release(p));
        let unused = Handle::fresh().unwrap();
        assert_eq!(hold(unused.to_ptr()).err(), Some(Refused::NotLive));
    }
}

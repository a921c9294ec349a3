//! The registry of live instances: the only global state of the layer. An `fmi2Component` is a
//! counter handed out here, never an address, so a freed, foreign or made-up component is looked
//! up and refused, never dereferenced; a double fmi2FreeInstance is a clean no-op; and each
//! instance sits behind its own lock, so two threads calling one instance at once (which FMI
//! forbids) get fmi2Error instead of a data race.

use super::instance::Instance;
use super::logger::Logger;
use crate::model::Model;
use std::any::Any;
use std::collections::BTreeMap;
use std::ffi::c_void;
use std::sync::{Arc, Mutex, MutexGuard};

/// One live instance: its logger (usable while the instance is busy) and the instance.
pub struct Slot<M: Model> {
    pub logger: Arc<Logger>,
    pub instance: Mutex<Instance<M>>,
}

struct Registry {
    next: usize,
    live: BTreeMap<usize, Arc<dyn Any + Send + Sync>>,
}

static LIVE: Mutex<Registry> = Mutex::new(Registry { next: 1, live: BTreeMap::new() });

fn registry() -> MutexGuard<'static, Registry> {
    // The lock is never held while model code runs, so poisoning cannot hide a broken registry.
    LIVE.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// A fresh handle, never handed out before in this process (it also prefixes the instance's
/// FMU-state handles, so that a state of one instance is refused by another).
pub fn reserve() -> usize {
    let mut r = registry();
    let handle = r.next;
    r.next += 1;
    handle
}

/// Makes `slot` live under a [`reserve`]d handle: the `fmi2Component` the importer holds.
pub fn register<M: Model>(handle: usize, slot: Slot<M>) -> *mut c_void {
    registry().live.insert(handle, Arc::new(slot));
    std::ptr::without_provenance_mut(handle)
}

/// The live instance behind `c`, if `c` is one of ours and of model `M`.
pub fn lookup<M: Model>(c: *mut c_void) -> Option<Arc<Slot<M>>> {
    let any = registry().live.get(&c.addr())?.clone();
    any.downcast::<Slot<M>>().ok()
}

/// Ends the instance behind `c` (it is dropped when the last call on it returns).
pub fn unregister(c: *mut c_void) {
    registry().live.remove(&c.addr());
}

/// How many instances are live (for tests and leak checks).
pub fn live_count() -> usize {
    registry().live.len()
}

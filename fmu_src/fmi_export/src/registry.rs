//! The registry of live instances: the only global state of the layer. An instance handle (and
//! an FMU state) is a number handed out here once, never an address, so a freed, foreign or
//! made-up handle is looked up and refused, never dereferenced; a double FreeInstance is a
//! clean no-op; and each instance sits behind its own lock, so two threads calling one instance
//! at once (which FMI forbids) get Error instead of a data race.
//!
//! The registry lives in the library's static memory, so the library must not be unloaded while
//! its instances live: Ecos, for one, closes and reopens the library between two instantiations.
//! `build_fmu` links every library with `-z nodelete`, which makes such a dlclose a no-op.

use crate::instance::Instance;
use crate::logger::Logger;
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

static LIVE: Mutex<Registry> = Mutex::new(Registry { next: 0, live: BTreeMap::new() });

fn registry() -> MutexGuard<'static, Registry> {
    // The lock is never held while model code runs, so poisoning cannot hide a broken registry.
    LIVE.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// A fresh handle, never handed out before by this library (instances and FMU states share the
/// sequence, so a state of one instance is refused by another), never NULL. The sequence starts
/// at a base derived from where this library's registry sits in memory, so that two copies of a
/// library loaded into one process (an importer that unpacks the FMU twice) hand out different
/// numbers.
pub fn reserve() -> usize {
    let mut r = registry();
    r.next += 1;
    let base = (std::ptr::addr_of!(LIVE) as usize).wrapping_shl(16);
    base.wrapping_add(r.next.wrapping_mul(16)).max(16)
}

/// Makes `slot` live under a [`reserve`]d handle: the instance handle the importer holds.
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

//! The registry of the live instances and FMU states this library made: what lets every entry
//! point refuse a freed, stale or foreign handle instead of touching it (crate docs).

use std::collections::{BTreeMap, BTreeSet};
use std::ffi::c_void;
use std::sync::{Mutex, MutexGuard};

use iwmsim::fmu::Slave;

use crate::{Component, Instance, refuse};

/// The live instances and FMU states (by address), each state with the instance that made it.
pub(crate) struct Registry {
    pub(crate) instances: BTreeSet<usize>,
    pub(crate) states: BTreeMap<usize, usize>,
}

static REGISTRY: Mutex<Registry> = Mutex::new(Registry { instances: BTreeSet::new(), states: BTreeMap::new() });

/// The registry (a panic while it was held leaves it consistent: each change is one insert or
/// remove).
pub(crate) fn registry() -> MutexGuard<'static, Registry> {
    REGISTRY.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// An instance made live: its handle.
pub(crate) fn register(instance: Box<Instance>) -> Component {
    let c: Component = Box::into_raw(instance).cast();
    registry().instances.insert(c as usize);
    c
}

/// A new FMU state of instance `c`, made live: its handle.
pub(crate) fn register_state(c: Component, state: Slave) -> *mut c_void {
    let s: *mut c_void = Box::into_raw(Box::new(state)).cast();
    registry().states.insert(s as usize, c as usize);
    s
}

/// The FMU state `state`, if it is live.
pub(crate) fn live_state<'a>(state: *mut c_void) -> iwmsim::Result<&'a mut Slave> {
    if state.is_null() {
        return Err(refuse("FMUstate is NULL"));
    }
    if !registry().states.contains_key(&(state as usize)) {
        return Err(refuse(format!(
            "FMUstate {state:p} is not a live state of this FMU (freed, or not made by fmi2GetFMUstate or fmi2DeSerializeFMUstate)"
        )));
    }
    // SAFETY: a live state is a `Slave` this library boxed and has not freed; the standard
    // forbids concurrent calls on one instance and its states.
    Ok(unsafe { &mut *state.cast::<Slave>() })
}

//! The one guard every instance function of every FMI version goes through.

use crate::instance::Instance;
use crate::logger::LogCategory;
use crate::model::Model;
use crate::registry;
use crate::state_machine::{Allowed, Interface, ModelState};
use crate::status::{FmiError, Status};
use std::ffi::c_void;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::TryLockError;

/// A function of a version's list (`fmi2::Call`, `fmi3::Call`): its name and its entry in the
/// version's table of allowed states.
pub trait CallInfo: Copy {
    fn name(self) -> &'static str;
    fn allowed(self) -> Allowed;
    /// Where the version's standard has the state machine, for the refusal message.
    const STATE_MACHINE: &'static str;
}

/// Live-instance lookup (never a dereference of the importer's pointer), the instance's lock,
/// the allowed states for the instance's interface, logging of the call and of its error, and
/// `catch_unwind`, so that no panic crosses the C boundary. A refused call leaves the instance as
/// it was; a failure or a panic puts it in the error state.
///
/// # Safety
/// `body` may dereference the raw pointers of its call as the FMI standard defines them.
pub unsafe fn guard<M: Model, C: CallInfo>(
    handle: *mut c_void,
    call: C,
    arguments: &dyn Fn() -> String,
    body: impl FnOnce(&mut Instance<M>) -> Result<(), FmiError>,
) -> Status {
    let Some(slot) = registry::lookup::<M>(handle) else {
        return Status::Error; // not a live instance of this FMU: nothing to log to
    };
    let name = call.name();
    let logger = &slot.logger;
    let mut inst = match slot.instance.try_lock() {
        Ok(inst) => inst,
        Err(TryLockError::Poisoned(poisoned)) => poisoned.into_inner(),
        Err(TryLockError::WouldBlock) => {
            logger.log(
                Status::Error,
                LogCategory::StatusError,
                &format!("{name}: refused: another call on this instance has not returned (an instance must not be called from two threads at once or from its own logger)"),
            );
            return Status::Error;
        }
    };
    let allowed = call.allowed();
    if !allowed.permits(inst.interface, inst.state) {
        logger.log(
            Status::Error,
            LogCategory::StatusError,
            &refusal(name, allowed, inst.interface, inst.state, C::STATE_MACHINE),
        );
        return Status::Error;
    }
    if logger.is_enabled(LogCategory::Calls) {
        logger.log(Status::Ok, LogCategory::Calls, &arguments());
    }
    inst.warned = false;
    let status = match catch_unwind(AssertUnwindSafe(|| body(&mut inst))) {
        Ok(Ok(())) if inst.warned => Status::Warning,
        Ok(Ok(())) => Status::Ok,
        Ok(Err(e)) => {
            if e.enters_error_state {
                inst.state = ModelState::Error;
            }
            logger.log(e.status, LogCategory::of_status(e.status), &format!("{name}: {}", e.message));
            e.status
        }
        Err(panic) => {
            let what = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_default();
            inst.state = ModelState::Error;
            logger.log(
                Status::Error,
                LogCategory::StatusError,
                &format!("{name}: internal error ({what}); the instance is now in the error state"),
            );
            Status::Error
        }
    };
    if inst.free_requested {
        drop(inst);
        registry::unregister(handle);
    }
    status
}

/// Why a call is refused in this state: the other interface's function, or the wrong state.
fn refusal(name: &str, allowed: Allowed, interface: Interface, state: ModelState, section: &str) -> String {
    match interface {
        Interface::CoSimulation if allowed.co_simulation.is_empty() => {
            format!("{name} is a Model Exchange function; this instance was instantiated for Co-Simulation")
        }
        Interface::ModelExchange if allowed.model_exchange.is_empty() => {
            format!("{name} is a Co-Simulation function; this instance was instantiated for Model Exchange")
        }
        _ => format!("{name} is not allowed in state {state:?} ({section})"),
    }
}

//! FMU states (fmi2GetFMUstate and friends): a snapshot of everything that determines the
//! instance's future, and its byte form for fmi2SerializeFMUstate.

use super::state_machine::ModelState;
use super::status::{FmiError, FmiResult};
use crate::model::simulation::Simulation;
use crate::variables::Settings;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;

/// Everything that makes up an instance's state (logging settings are not part of it).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Snapshot {
    pub state: ModelState,
    pub settings: Settings,
    pub simulation: Option<Simulation>,
    pub start_time: f64,
    pub stop_time: Option<f64>,
}

/// Leading bytes of a serialized state, then the format version.
const MAGIC: [u8; 4] = *b"UAVF";
const FORMAT_VERSION: u16 = 1;

#[derive(Serialize, Deserialize)]
struct Serialized<'a> {
    magic: [u8; 4],
    version: u16,
    /// The GUID of the FMU that wrote it: a state only fits an FMU with the same interface.
    guid: &'a str,
    snapshot: Snapshot,
}

impl Snapshot {
    pub fn to_bytes(&self, guid: &str) -> FmiResult<Vec<u8>> {
        let s = Serialized { magic: MAGIC, version: FORMAT_VERSION, guid, snapshot: self.clone() };
        postcard::to_allocvec(&s).map_err(|e| FmiError::error(format!("cannot serialize the FMU state: {e}")))
    }

    pub fn from_bytes(bytes: &[u8], guid: &str) -> FmiResult<Snapshot> {
        if bytes.len() < MAGIC.len() || bytes[..MAGIC.len()] != MAGIC {
            return Err(FmiError::error("serializedState is not a UavFormation FMU state (bad magic bytes)"));
        }
        let s: Serialized = postcard::from_bytes(bytes)
            .map_err(|e| FmiError::error(format!("serializedState is corrupt or truncated: {e}")))?;
        if s.version != FORMAT_VERSION {
            return Err(FmiError::error(format!(
                "serializedState has format version {}, this FMU reads version {FORMAT_VERSION}",
                s.version
            )));
        }
        if s.guid != guid {
            return Err(FmiError::error(format!(
                "serializedState was written by an FMU with GUID {} (this one is {guid}): different interface",
                s.guid
            )));
        }
        Ok(s.snapshot)
    }
}

/// The opaque handle an importer holds for an FMU state: the address of its boxed snapshot.
pub type StateHandle = usize;

/// The FMU states an instance has handed out and not yet freed, keyed by their handles. A handle
/// that is not here (foreign, already freed) is refused with fmi2Error; nothing is ever
/// dereferenced from the importer's pointer.
#[derive(Default)]
pub struct SnapshotRegistry {
    live: HashMap<StateHandle, Box<Snapshot>>,
}

impl SnapshotRegistry {
    /// Hands out a new state; its handle stays valid until `free` (or the instance is freed).
    pub fn issue(&mut self, snapshot: Snapshot) -> StateHandle {
        let boxed = Box::new(snapshot);
        let handle = std::ptr::from_ref::<Snapshot>(&boxed) as StateHandle;
        self.live.insert(handle, boxed);
        handle
    }

    /// Overwrites a state this instance issued (fmi2GetFMUstate with a non-NULL pointer).
    pub fn overwrite(&mut self, handle: StateHandle, snapshot: Snapshot) -> FmiResult {
        **self.live.get_mut(&handle).ok_or_else(unknown_state)? = snapshot;
        Ok(())
    }

    pub fn get(&self, handle: StateHandle) -> FmiResult<&Snapshot> {
        self.live.get(&handle).map(|b| &**b).ok_or_else(unknown_state)
    }

    pub fn free(&mut self, handle: StateHandle) -> FmiResult {
        self.live.remove(&handle).map(drop).ok_or_else(unknown_state)
    }
}

fn unknown_state() -> FmiError {
    FmiError::error(
        "FMUstate was not created by this instance with fmi2GetFMUstate/fmi2DeSerializeFMUstate, or was already freed",
    )
}

//! FMU states (GetFMUstate and friends): a snapshot of everything that determines an
//! instance's future, the registry of the states an instance handed out, and their byte form.

use crate::model::Model;
use crate::state_machine::ModelState;
use crate::status::{FmiError, FmiResult};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The layer's clock: the importer's start and stop times and the time elapsed since the start
/// as the sum of the communication steps. The model only sees elapsed time, so a run started at
/// t = 1.7e9 s does exactly the arithmetic of the same run started at 0.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Clock {
    pub start: f64,
    pub stop: Option<f64>,
    pub elapsed: f64,
}

impl Clock {
    pub const ZERO: Clock = Clock { start: 0.0, stop: None, elapsed: 0.0 };

    /// The current communication point in model time.
    pub fn now(&self) -> f64 {
        self.start + self.elapsed
    }
}

/// Everything that makes up an instance's state (logging settings are not part of it).
#[derive(Serialize, Deserialize)]
#[serde(bound = "")]
pub struct Snapshot<M: Model> {
    pub state: ModelState,
    pub settings: M::Settings,
    pub run: Option<M>,
    pub clock: Clock,
}

impl<M: Model> Clone for Snapshot<M> {
    fn clone(&self) -> Self {
        Snapshot { state: self.state, settings: self.settings.clone(), run: self.run.clone(), clock: self.clock }
    }
}

/// Leading bytes of a serialized state, then the format version.
const MAGIC: [u8; 4] = *b"FMXS";
/// Version 3: Model Exchange (new instance states, the interface's runs). Version 4: the runs of
/// UavFormation's kinematic aircraft lost a field and gained one (models carry no version of
/// their own: the layer's number covers every model's run).
const FORMAT_VERSION: u16 = 4;

#[derive(Serialize, Deserialize)]
#[serde(bound = "")]
struct Serialized<'a, M: Model> {
    magic: [u8; 4],
    version: u16,
    /// The GUID of the FMU that wrote it: a state only fits an FMU with the same interface.
    guid: &'a str,
    snapshot: Snapshot<M>,
}

impl<M: Model> Snapshot<M> {
    pub fn to_bytes(&self, guid: &str) -> FmiResult<Vec<u8>> {
        let s = Serialized::<M> { magic: MAGIC, version: FORMAT_VERSION, guid, snapshot: self.clone() };
        postcard::to_allocvec(&s).map_err(|e| FmiError::refused(format!("cannot serialize the FMU state: {e}")))
    }

    /// Parses a serialized state; its content is checked by the instance before it is used.
    pub fn from_bytes(bytes: &[u8], guid: &str) -> FmiResult<Self> {
        if bytes.len() < MAGIC.len() + 2 || bytes[..MAGIC.len()] != MAGIC {
            return Err(FmiError::refused(format!(
                "serializedState is not a {} FMU state (bad magic bytes)",
                M::INFO.name
            )));
        }
        // The header first, so that a state of another format version is named as such, not
        // reported as corrupt.
        let (header, _) = postcard::take_from_bytes::<([u8; 4], u16)>(bytes)
            .map_err(|e| FmiError::refused(format!("serializedState is corrupt or truncated: {e}")))?;
        if header.1 != FORMAT_VERSION {
            return Err(FmiError::refused(format!(
                "serializedState has format version {}, this FMU reads version {FORMAT_VERSION}",
                header.1
            )));
        }
        let s: Serialized<M> = postcard::from_bytes(bytes)
            .map_err(|e| FmiError::refused(format!("serializedState is corrupt or truncated: {e}")))?;
        if s.guid != guid {
            return Err(FmiError::refused(format!(
                "serializedState was written by an FMU with GUID {} (this one is {guid}): different interface",
                s.guid
            )));
        }
        Ok(s.snapshot)
    }
}

/// The FMU states an instance handed out and has not freed. A handle is a number from the
/// library's registry, unique among all instances and states, never an address: a state of
/// another instance, a freed state or a made-up pointer is refused with Error, never
/// dereferenced.
pub struct StateRegistry<M: Model> {
    live: BTreeMap<StateHandle, Snapshot<M>>,
}

pub type StateHandle = usize;

impl<M: Model> Default for StateRegistry<M> {
    fn default() -> Self {
        StateRegistry { live: BTreeMap::new() }
    }
}

impl<M: Model> StateRegistry<M> {
    /// Hands out a new state; its handle stays valid until `free` (or the instance is freed).
    pub fn issue(&mut self, snapshot: Snapshot<M>) -> StateHandle {
        let handle = crate::registry::reserve();
        self.live.insert(handle, snapshot);
        handle
    }

    /// Overwrites a state this instance issued (GetFMUstate with a non-NULL state).
    pub fn overwrite(&mut self, handle: StateHandle, snapshot: Snapshot<M>) -> FmiResult {
        *self.live.get_mut(&handle).ok_or_else(unknown_state)? = snapshot;
        Ok(())
    }

    pub fn get(&self, handle: StateHandle) -> FmiResult<&Snapshot<M>> {
        self.live.get(&handle).ok_or_else(unknown_state)
    }

    pub fn free(&mut self, handle: StateHandle) -> FmiResult {
        self.live.remove(&handle).map(drop).ok_or_else(unknown_state)
    }
}

fn unknown_state() -> FmiError {
    FmiError::refused(
        "FMUstate was not created by this instance with GetFMUstate/DeSerializeFMUstate, or was already freed",
    )
}

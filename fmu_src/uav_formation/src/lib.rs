//! UavFormation: the decentralized fault-tolerant UAV circular formation of T. Muslimov,
//! "Adaptation Strategy for a Distributed Autonomous UAV Formation in Case of Aircraft Loss",
//! as an FMI 2.0 Co-Simulation FMU.
//!
//! Three layers that never mix:
//! - [`model`]: pure Rust (no FFI types): the formation, its aircraft and the loss scenario;
//! - [`variables`]: the one table of FMU variables (value references, start values, rules, XML);
//! - [`fmi`]: the FMI instance (state machine, status, logging, snapshots) and the thin
//!   `extern "C"` surface in which every function goes through one guard.

pub mod fmi;
pub mod model;
pub mod variables;

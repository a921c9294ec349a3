//! The FMI 2.0 Co-Simulation layer: instance (state machine, status, logging, FMU states) and
//! the thin `extern "C"` surface.

pub mod build_config;
mod exports;
pub mod instance;
pub mod logger;
pub mod snapshot;
pub mod state_machine;
pub mod status;
#[cfg(test)]
mod tests;

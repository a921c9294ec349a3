//! The model: pure Rust, no FFI types. Phase coordination, adaptation, guidance, aircraft,
//! integrator and the loss scenario (model.md).

pub mod aircraft;
pub mod angles;
pub mod environment;
pub mod error;
pub mod formation;
pub mod guidance;
pub mod integrator;
pub mod lanes;
pub mod outputs;
pub mod params;
pub mod phase;
pub mod simulation;
pub mod topology;
pub mod vector_math;

#[cfg(test)]
mod tests;

#[cfg(test)]
mod six_dof_tests;

#[cfg(test)]
mod gust_tests;

#[cfg(test)]
mod moving_target_tests;

#[cfg(test)]
mod behaviour_tests;

#[cfg(test)]
mod exchange_tests;

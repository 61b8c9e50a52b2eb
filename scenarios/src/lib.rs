//! The scenarios that springmesh's host tests and its firmware both run, so that a chip and a
//! PC step exactly the same code and must print the same hashes: the golden scenarios
//! (`golden`, `fixed_golden`), the haptic loop (`haptic`), real tissue stepped implicitly with
//! its coupling in the solve (`stiff`), the meshes the firmware times
//! (`timing`, `timing_mesh`), and, for the Cortex-M, the instruction-count markers and stack
//! painting (`markers`, `stack`, feature `cortex-m`) and the plain C steps (`c_ffi`, feature
//! `c-step`). Core only: no `std`, no allocation.
#![no_std]
#![deny(missing_docs)]

#[cfg(feature = "c-step")]
pub mod c_ffi;
pub mod fixed_golden;
pub mod golden;
pub mod haptic;
#[cfg(feature = "cortex-m")]
pub mod markers;
#[cfg(feature = "cortex-m")]
pub mod stack;
pub mod stiff;
pub mod timing;
pub mod timing_mesh;

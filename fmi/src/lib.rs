//! # The FMI export layer
//!
//! Everything an FMU of this workspace needs at its C boundary, written
//! once and shared by the models of this workspace (the AMC ROV-IV plant and
//! its PID/LOS controller):
//!
//! - [`Model`]: the small trait a model implements — its variables, how to
//!   get and set them, initialize, step, and save/restore its state — in
//!   safe Rust, with no C types;
//! - [`export_fmi2!`]: expands, in the model's `cdylib`, to every
//!   `#[no_mangle] extern "C" fn fmi2…` of the common, Co-Simulation and Model Exchange API,
//!   each a one-line forward to the generic functions of [`fmi2::ffi`];
//! - [`fmi2::ffi`]: the generic C-facing functions (the only `unsafe` code: NULL
//!   checks, pointer-to-slice conversion, `catch_unwind` so no panic crosses
//!   into the importer);
//! - `Instance` (private): the FMI semantics of every call — the
//!   calling-sequence state machine (FMI 2.0.4 §4.2.4), value-reference and
//!   causality/variability checks, atomic refusal of bad values, FMU states
//!   and their serialization, logging.
//!
//! Policy at the boundary: a refused call returns `fmi2Error`, logs a line
//! naming the function and the problem, and leaves the instance exactly as
//! it was; a failed computation puts the instance in the `Error` state, from
//! which `fmi2SetFMUstate` or `fmi2Reset` recover.

mod core;
pub mod fmi2;
pub mod fmi3;
mod logger;
mod model;
mod serialize;
mod uri;

pub use logger::LOG_CATEGORIES;
pub use model::{Access, Model, StepFailure, VarType, Variable};
pub use uri::resource_file;

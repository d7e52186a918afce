//! FMI 3.0: the C types, the calling-sequence state machine of Model
//! Exchange and Co-Simulation, the instance semantics and the generic C
//! functions behind [`export_fmi3!`](crate::export_fmi3).

pub mod types;

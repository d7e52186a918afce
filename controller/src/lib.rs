//! # The AMC ROV-IV controller FMU (`amc_rov_pid`)
//!
//! A sampled-data PID / line-of-sight (LOS) controller for the AMC ROV-IV
//! (two horizontal thrusters, one vertical), exported as an FMI 2.0
//! Co-Simulation FMU next to the plant FMU `amc_rov_iv`:
//!
//! - the control laws are the workspace crate [`amc_rov_control`] (`control/`),
//!   a pure library (no FMI, no `unsafe`, no allocation in a step): depth,
//!   heading and surge-speed PID loops, a thruster mixer with heading
//!   priority, waypoint parsing and (integral) LOS guidance with waypoint
//!   switching and station keeping;
//! - [`fmu`]: the controller as an [`fmi_export::Model`] (variables, fixed
//!   and tunable parameters, FMU-state encoding);
//! - [`fmi`]: the C exports, generated from the workspace's shared FMI 2.0
//!   layer (crate `fmi/`), exactly as for the plant.
//!
//! The model description is `controller/modelDescription/modelDescription.xml`.
//!
//! References (for the laws): T. I. Fossen, *Handbook of Marine Craft Hydrodynamics and
//! Motion Control*, Wiley 2011 (ch. 10 guidance, ch. 12 PID control), and its
//! 2nd edition (2021) for the integral LOS law.

pub mod fmu;

/// The FMI 2.0 Co-Simulation C API of the controller (generated; see [`fmu`]).
pub mod fmi {
    fmi_export::export_fmi2!(crate::fmu::PidFmu);
}

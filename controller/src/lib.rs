//! # Control laws of the AMC ROV-IV controller (`amc_rov_pid`)
//!
//! A sampled-data PID / line-of-sight (LOS) controller for the AMC ROV-IV
//! (two horizontal thrusters, one vertical): depth, heading and surge-speed
//! PID loops, a thruster mixer with heading priority, waypoint parsing and
//! (integral) LOS guidance with waypoint switching and station keeping.
//!
//! This crate is a pure library: no FMI, no `unsafe`, no allocation in
//! [`control::Controller::step`]. The controller FMU calls it once per
//! communication step with the measurement at the start of the step.
//!
//! References: T. I. Fossen, *Handbook of Marine Craft Hydrodynamics and
//! Motion Control*, Wiley 2011 (ch. 10 guidance, ch. 12 PID control), and its
//! 2nd edition (2021) for the integral LOS law.

pub mod control;

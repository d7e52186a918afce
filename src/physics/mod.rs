//! The vehicle's physics: Fossen's marine-craft equations for the AMC ROV-IV,
//! free of any FMI concern.
//!
//! Each module holds one group of terms of
//!
//! ```text
//! η̇ = J(η) ν                                               (paper eq. 1-6)
//! M ν̇_r + C_RB(ν_r) ν_r + C_A(ν_r) ν_r + D(ν_r) ν_r + g(η) = τ   (Fossen 2011, eq. 8.1)
//! ```
//!
//! and [`vehicle`] puts them together into the right-hand side that
//! [`integrator`] advances with classical RK4.

pub mod added_mass;
pub mod damping;
pub mod external;
pub mod integrator;
pub mod kinematics;
pub mod model_exchange;
pub mod restoring;
pub mod rigid_body;
pub mod thrusters;
pub mod vehicle;

use nalgebra::{Matrix3, Vector3};

/// The skew-symmetric cross-product matrix: `S(a) b = a × b` (Fossen eq. 2.10).
pub fn skew(a: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

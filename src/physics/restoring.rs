//! Gravitational and buoyancy forces and moments (Fossen 2011, §4.1).

use super::skew;
use nalgebra::{Matrix3, Matrix6x3, Vector3, Vector6};

/// Restoring forces `g(η)` of a submerged vehicle (Fossen eq. 4.6):
///
/// ```text
/// g = [ (W−B) sθ, −(W−B) cθ sφ, −(W−B) cθ cφ,
///       −(y_g W − y_b B) cθ cφ + (z_g W − z_b B) cθ sφ, … ]
/// ```
///
/// written as `g = −[ (W−B) k ; (W r_g − B r_b) × k ]`, where
/// `k = Rᵀ e_z = [−sθ, cθ sφ, cθ cφ]` is the third row of the rotation matrix
/// (the NED down direction seen in the body frame), so no trigonometry is
/// needed.
pub fn restoring_forces(
    weight: f64,
    buoyancy: f64,
    r_g: &Vector3<f64>,
    r_b: &Vector3<f64>,
    down_in_body: &Vector3<f64>,
) -> Vector6<f64> {
    let force = down_in_body * (weight - buoyancy);
    let moment = (r_g * weight - r_b * buoyancy).cross(down_in_body);
    -Vector6::new(force.x, force.y, force.z, moment.x, moment.y, moment.z)
}

/// Jacobian `∂g/∂k` of [`restoring_forces`] with respect to the down
/// direction in the body frame `k` (6×3): `−[(W−B) I₃ ; S(W r_g − B r_b)]`.
pub fn restoring_forces_jacobian(
    weight: f64,
    buoyancy: f64,
    r_g: &Vector3<f64>,
    r_b: &Vector3<f64>,
) -> Matrix6x3<f64> {
    let mut j = Matrix6x3::zeros();
    j.fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&(Matrix3::identity() * -(weight - buoyancy)));
    j.fixed_view_mut::<3, 3>(3, 0)
        .copy_from(&(-skew(&(r_g * weight - r_b * buoyancy))));
    j
}

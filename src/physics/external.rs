//! The external force ports (issue 13): a force given in NED and applied at
//! an attachment point on the body (a tether, a diver's push), a generalized
//! force given in the body frame about CO (a manipulator, a contact, waves),
//! and the kinematics of the attachment point that a cable model needs as
//! its end condition.

use super::skew;
use nalgebra::{Matrix3, Matrix6x3, Vector3, Vector6};

/// External forces held over a communication step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExternalForces {
    /// `f_n`: the force in NED applied at the attachment point \[N\].
    pub ned: Vector3<f64>,
    /// `τ_ext = [X, Y, Z, K, M, N]`: the generalized force in the body frame
    /// about CO \[N, N m\].
    pub body: Vector6<f64>,
}

impl ExternalForces {
    /// Whether every component is zero (then the forces are left out of the
    /// right-hand side altogether, so results without them stay bit for bit
    /// those of the plant without ports).
    pub fn is_zero(&self) -> bool {
        self.ned.iter().chain(self.body.iter()).all(|&f| f == 0.0)
    }
}

/// The generalized force about CO of a force `f` (body frame) acting at the
/// point `r` (body, relative to CO): `τ = [f; r × f]` (Fossen 2021, eq. 3.35
/// and the moment of a force about a point).
pub fn point_force_about_co(r: &Vector3<f64>, f: &Vector3<f64>) -> Vector6<f64> {
    let m = r.cross(f);
    Vector6::new(f.x, f.y, f.z, m.x, m.y, m.z)
}

/// `∂τ/∂f` (6×3) of [`point_force_about_co`]: `[I; S(r)]`.
pub fn point_force_about_co_jacobian(r: &Vector3<f64>) -> Matrix6x3<f64> {
    let mut j = Matrix6x3::zeros();
    j.fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&Matrix3::identity());
    j.fixed_view_mut::<3, 3>(3, 0).copy_from(&skew(r));
    j
}

/// NED position of the body point `r`: `p + R(Θ) r` (Fossen 2021, eq. 2.18
/// applied to a point fixed in the body).
pub fn point_position(
    position: &Vector3<f64>,
    rot: &Matrix3<f64>,
    r: &Vector3<f64>,
) -> Vector3<f64> {
    position + rot * r
}

/// Body-frame velocity over ground of the body point `r`: `v + ω × r`
/// (rigid-body velocity field, Fossen 2021, eq. 3.9).
pub fn point_velocity_body(
    v: &Vector3<f64>,
    omega: &Vector3<f64>,
    r: &Vector3<f64>,
) -> Vector3<f64> {
    v + omega.cross(r)
}

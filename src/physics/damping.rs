//! Hydrodynamic damping (Fossen 2011, §6.4).

use crate::variables::Parameters;
use nalgebra::{Matrix6, Vector6};

/// Linear damping derivatives `[X_u, Y_v, Z_w, K_p, M_q, N_r]` (≤ 0).
pub fn linear_derivatives(p: &Parameters) -> Vector6<f64> {
    Vector6::new(p.X_u, p.Y_v, p.Z_w, p.K_p, p.M_q, p.N_r)
}

/// Quadratic damping derivatives `[X_uu, Y_vv, Z_ww, K_pp, M_qq, N_rr]` (≤ 0).
pub fn quadratic_derivatives(p: &Parameters) -> Vector6<f64> {
    Vector6::new(p.X_uu, p.Y_vv, p.Z_ww, p.K_pp, p.M_qq, p.N_rr)
}

/// Damping matrix `D(ν_r) = −diag(X_u, …, N_r) − diag(X_uu|u_r|, …, N_rr|r|)`
/// (Fossen eq. 6.70 with the diagonal linear and quadratic terms).
pub fn damping_matrix(
    linear: &Vector6<f64>,
    quadratic: &Vector6<f64>,
    nu_r: &Vector6<f64>,
) -> Matrix6<f64> {
    Matrix6::from_diagonal(&-(linear + quadratic.component_mul(&nu_r.abs())))
}

/// The damping force `D(ν_r) ν_r` without forming the matrix (the hot-path
/// form): `−(linear + quadratic ∘ |ν_r|) ∘ ν_r`.
#[inline]
pub fn damping_forces(
    linear: &Vector6<f64>,
    quadratic: &Vector6<f64>,
    nu_r: &Vector6<f64>,
) -> Vector6<f64> {
    -(linear + quadratic.component_mul(&nu_r.abs())).component_mul(nu_r)
}

/// Diagonal of the Jacobian `∂(D(ν_r) ν_r)/∂ν_r` of [`damping_forces`]:
/// `d/dx [−(l + q|x|) x] = −(l + 2 q |x|)` per degree of freedom (continuous
/// at x = 0, where `x|x|` is once differentiable).
pub fn damping_forces_jacobian(
    linear: &Vector6<f64>,
    quadratic: &Vector6<f64>,
    nu_r: &Vector6<f64>,
) -> Vector6<f64> {
    -(linear + quadratic.component_mul(&nu_r.abs()) * 2.0)
}

//! Hydrodynamic added mass and its Coriolis–centripetal matrix (Fossen 2011, §6.3).

use super::skew;
use crate::variables::Parameters;
use nalgebra::{Matrix6, Vector3, Vector6};

/// Added-mass matrix `M_A = −diag(X_u̇, Y_v̇, Z_ẇ, K_ṗ, M_q̇, N_ṙ)`
/// (Fossen eq. 6.49 with the off-diagonal terms neglected; SNAME signs).
pub fn mass_matrix_a(p: &Parameters) -> Matrix6<f64> {
    Matrix6::from_diagonal(&added_mass_diagonal(p))
}

/// Added-mass Coriolis–centripetal matrix
/// `C_A(ν) = [[0, −S(A₁₁ν₁ + A₁₂ν₂)], [−S(A₁₁ν₁ + A₁₂ν₂), −S(A₂₁ν₁ + A₂₂ν₂)]]`
/// (Fossen eq. 6.43), skew-symmetric for any ν.
pub fn coriolis_a(m_a: &Matrix6<f64>, nu: &Vector6<f64>) -> Matrix6<f64> {
    let a = m_a * nu;
    let s1 = -skew(&a.fixed_rows::<3>(0).into_owned());
    let s2 = -skew(&a.fixed_rows::<3>(3).into_owned());
    let mut c = Matrix6::zeros();
    c.fixed_view_mut::<3, 3>(0, 3).copy_from(&s1);
    c.fixed_view_mut::<3, 3>(3, 0).copy_from(&s1);
    c.fixed_view_mut::<3, 3>(3, 3).copy_from(&s2);
    c
}

/// Diagonal of `M_A`: `−[X_u̇, Y_v̇, Z_ẇ, K_ṗ, M_q̇, N_ṙ]`.
pub fn added_mass_diagonal(p: &Parameters) -> Vector6<f64> {
    -Vector6::new(p.X_udot, p.Y_vdot, p.Z_wdot, p.K_pdot, p.M_qdot, p.N_rdot)
}

/// The added-mass Coriolis–centripetal force `C_A(ν) ν` of eq. 6.43 for the
/// diagonal `M_A`, without forming the matrix (the hot-path form): with
/// `a = A₁₁ν₁`, `b = A₂₂ν₂`, it is `[−a×ω ; −a×ν₁ − b×ω]`.
#[inline]
pub fn coriolis_a_forces(m_a_diagonal: &Vector6<f64>, nu: &Vector6<f64>) -> Vector6<f64> {
    let am = m_a_diagonal.component_mul(nu);
    let v = Vector3::new(nu[0], nu[1], nu[2]);
    let w = Vector3::new(nu[3], nu[4], nu[5]);
    let a = Vector3::new(am[0], am[1], am[2]);
    let b = Vector3::new(am[3], am[4], am[5]);
    let force = -a.cross(&w);
    let moment = -a.cross(&v) - b.cross(&w);
    Vector6::new(force.x, force.y, force.z, moment.x, moment.y, moment.z)
}

/// Jacobian `∂(C_A(ν) ν)/∂ν` of [`coriolis_a_forces`] (6×6): with
/// `a = A₁₁ν₁`, `b = A₂₂ν₂`,
///
/// ```text
/// ∂f/∂v = S(ω) A₁₁              ∂f/∂ω = −S(a)
/// ∂n/∂v = S(v) A₁₁ − S(a)       ∂n/∂ω = S(ω) A₂₂ − S(b)
/// ```
pub fn coriolis_a_forces_jacobian(m_a_diagonal: &Vector6<f64>, nu: &Vector6<f64>) -> Matrix6<f64> {
    let am = m_a_diagonal.component_mul(nu);
    let v = Vector3::new(nu[0], nu[1], nu[2]);
    let w = Vector3::new(nu[3], nu[4], nu[5]);
    let a = Vector3::new(am[0], am[1], am[2]);
    let b = Vector3::new(am[3], am[4], am[5]);
    let a11 = nalgebra::Matrix3::from_diagonal(&m_a_diagonal.fixed_rows::<3>(0).into_owned());
    let a22 = nalgebra::Matrix3::from_diagonal(&m_a_diagonal.fixed_rows::<3>(3).into_owned());
    let mut j = Matrix6::zeros();
    j.fixed_view_mut::<3, 3>(0, 0).copy_from(&(skew(&w) * a11));
    j.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-skew(&a)));
    j.fixed_view_mut::<3, 3>(3, 0)
        .copy_from(&(skew(&v) * a11 - skew(&a)));
    j.fixed_view_mut::<3, 3>(3, 3)
        .copy_from(&(skew(&w) * a22 - skew(&b)));
    j
}

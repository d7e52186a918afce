//! Rigid-body mass and Coriolis–centripetal matrices (Fossen 2011, §3.3).

use super::skew;
use crate::variables::Parameters;
use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

/// Position of the centre of gravity relative to CO, `r_g` (body frame).
pub fn centre_of_gravity(p: &Parameters) -> Vector3<f64> {
    Vector3::new(p.x_g, p.y_g, p.z_g)
}

/// Inertia tensor about G, `I_g` (Fossen eq. 3.33, products with minus signs).
pub fn inertia_about_g(p: &Parameters) -> Matrix3<f64> {
    Matrix3::new(
        p.I_x, -p.I_xy, -p.I_xz, //
        -p.I_xy, p.I_y, -p.I_yz, //
        -p.I_xz, -p.I_yz, p.I_z,
    )
}

/// Inertia tensor about CO by the parallel-axis theorem:
/// `I_o = I_g − m S(r_g)²` (Fossen eq. 3.37).
pub fn inertia_about_co(p: &Parameters) -> Matrix3<f64> {
    let s = skew(&centre_of_gravity(p));
    inertia_about_g(p) - p.m * s * s
}

/// Rigid-body mass matrix about CO,
/// `M_RB = [[m I₃, −m S(r_g)], [m S(r_g), I_o]]` (Fossen eq. 3.44).
pub fn mass_matrix_rb(p: &Parameters) -> Matrix6<f64> {
    let s = skew(&centre_of_gravity(p)) * p.m;
    let mut m = Matrix6::zeros();
    m.fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&(Matrix3::identity() * p.m));
    m.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-s));
    m.fixed_view_mut::<3, 3>(3, 0).copy_from(&s);
    m.fixed_view_mut::<3, 3>(3, 3)
        .copy_from(&inertia_about_co(p));
    m
}

/// Rigid-body Coriolis–centripetal matrix in the linear-velocity-independent
/// form, `C_RB(ν) = [[m S(ν₂), −m S(ν₂) S(r_g)], [m S(r_g) S(ν₂), −S(I_o ν₂)]]`
/// (Fossen eq. 3.60), which makes Property 8.1 (relative velocity with an
/// irrotational current) hold.
pub fn coriolis_rb(
    m: f64,
    r_g: &Vector3<f64>,
    inertia_co: &Matrix3<f64>,
    nu: &Vector6<f64>,
) -> Matrix6<f64> {
    let w = nu.fixed_rows::<3>(3).into_owned();
    let sw = skew(&w);
    let sr = skew(r_g);
    let mut c = Matrix6::zeros();
    c.fixed_view_mut::<3, 3>(0, 0).copy_from(&(sw * m));
    c.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-(sw * sr) * m));
    c.fixed_view_mut::<3, 3>(3, 0).copy_from(&((sr * sw) * m));
    c.fixed_view_mut::<3, 3>(3, 3)
        .copy_from(&(-skew(&(inertia_co * w))));
    c
}

/// The rigid-body Coriolis–centripetal force `C_RB(ν) ν` of eq. 3.60 without
/// forming the matrix (the hot-path form):
/// `[m ω×ν₁ − m ω×(r_g×ω) ; m r_g×(ω×ν₁) − (I_o ω)×ω]`.
#[inline]
pub fn coriolis_rb_forces(
    m: f64,
    r_g: &Vector3<f64>,
    inertia_co: &Matrix3<f64>,
    nu: &Vector6<f64>,
) -> Vector6<f64> {
    let v = Vector3::new(nu[0], nu[1], nu[2]);
    let w = Vector3::new(nu[3], nu[4], nu[5]);
    let wxv = w.cross(&v);
    let force = (wxv - w.cross(&r_g.cross(&w))) * m;
    let moment = r_g.cross(&wxv) * m - (inertia_co * w).cross(&w);
    Vector6::new(force.x, force.y, force.z, moment.x, moment.y, moment.z)
}

/// Jacobian `∂(C_RB(ν) ν)/∂ν` of [`coriolis_rb_forces`] (6×6), from
/// differentiating eq. 3.60's force form term by term, with `ν = [v; ω]`:
///
/// ```text
/// ∂f/∂v = m S(ω)            ∂f/∂ω = −m S(v) + m S(r_g×ω) − m S(ω) S(r_g)
/// ∂n/∂v = m S(r_g) S(ω)     ∂n/∂ω = −m S(r_g) S(v) + S(ω) I_o − S(I_o ω)
/// ```
pub fn coriolis_rb_forces_jacobian(
    m: f64,
    r_g: &Vector3<f64>,
    inertia_co: &Matrix3<f64>,
    nu: &Vector6<f64>,
) -> Matrix6<f64> {
    let v = Vector3::new(nu[0], nu[1], nu[2]);
    let w = Vector3::new(nu[3], nu[4], nu[5]);
    let (sv, sw, sr) = (skew(&v), skew(&w), skew(r_g));
    let mut j = Matrix6::zeros();
    j.fixed_view_mut::<3, 3>(0, 0).copy_from(&(sw * m));
    j.fixed_view_mut::<3, 3>(0, 3)
        .copy_from(&((skew(&r_g.cross(&w)) - sv - sw * sr) * m));
    j.fixed_view_mut::<3, 3>(3, 0).copy_from(&(sr * sw * m));
    j.fixed_view_mut::<3, 3>(3, 3)
        .copy_from(&(-(sr * sv) * m + sw * inertia_co - skew(&(inertia_co * w))));
    j
}

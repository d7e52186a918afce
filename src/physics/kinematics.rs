//! Kinematics (paper eq. 1–6; Fossen 2011, §2.2): rotation matrix, Euler-angle
//! and unit-quaternion attitude representations.
//!
//! Quaternions are `q = [η, ε₁, ε₂, ε₃]` (Fossen's notation, scalar first).

use super::skew;
use nalgebra::{Matrix3, Matrix3x4, Matrix4, Matrix4x3, RowVector4, Vector3, Vector4};

/// Rotation matrix from BODY to NED for Zyx Euler angles,
/// `R = R_z,ψ R_y,θ R_x,φ` (paper eq. 4–5, with element (1,2) read as
/// `−sψ cφ + cψ sθ sφ`, the product of eq. 4; the printed eq. 5 has a typo).
pub fn rotation_from_euler(phi: f64, theta: f64, psi: f64) -> Matrix3<f64> {
    let (sf, cf) = phi.sin_cos();
    let (st, ct) = theta.sin_cos();
    let (ss, cs) = psi.sin_cos();
    Matrix3::new(
        cs * ct,
        -ss * cf + cs * st * sf,
        ss * sf + cs * cf * st,
        ss * ct,
        cs * cf + sf * st * ss,
        -cs * sf + st * ss * cf,
        -st,
        ct * sf,
        ct * cf,
    )
}

/// Euler-angle attitude transformation `T(Θ)` with `Θ̇ = T(Θ) ω`
/// (Fossen eq. 2.29); singular at θ = ±90°.
pub fn euler_rate_matrix(phi: f64, theta: f64) -> Matrix3<f64> {
    let (sf, cf) = phi.sin_cos();
    let (st, ct) = theta.sin_cos();
    let tt = st / ct;
    Matrix3::new(1.0, sf * tt, cf * tt, 0.0, cf, -sf, 0.0, sf / ct, cf / ct)
}

/// Rotation matrix of a unit quaternion, `R(q) = I₃ + 2η S(ε) + 2 S(ε)²`
/// (Fossen eq. 2.72), written out element by element with
/// `S(ε)² = εεᵀ − |ε|² I₃`: 12 multiplications and 12 additions instead of
/// 3×3 products that multiply the zeros of `S(ε)` too.
pub fn rotation_from_quaternion(q: &Vector4<f64>) -> Matrix3<f64> {
    let (eta, e1, e2, e3) = (q.x, q.y, q.z, q.w);
    let (a, b, c) = (2.0 * e1, 2.0 * e2, 2.0 * e3);
    Matrix3::new(
        1.0 - (b * e2 + c * e3),
        a * e2 - c * eta,
        a * e3 + b * eta,
        a * e2 + c * eta,
        1.0 - (a * e1 + c * e3),
        b * e3 - a * eta,
        a * e3 - b * eta,
        b * e3 + a * eta,
        1.0 - (a * e1 + b * e2),
    )
}

/// Quaternion rate `q̇ = ½ [−εᵀ; ηI₃ + S(ε)] ω` (Fossen eq. 2.85).
pub fn quaternion_rate(q: &Vector4<f64>, omega: &Vector3<f64>) -> Vector4<f64> {
    let eta = q.x;
    let eps = Vector3::new(q.y, q.z, q.w);
    let d_eps = (omega * eta + eps.cross(omega)) * 0.5;
    Vector4::new(-0.5 * eps.dot(omega), d_eps.x, d_eps.y, d_eps.z)
}

/// Unit quaternion of Zyx Euler angles (Fossen eq. 2.93, the product of the
/// three principal rotations).
pub fn quaternion_from_euler(phi: f64, theta: f64, psi: f64) -> Vector4<f64> {
    let (sf, cf) = (0.5 * phi).sin_cos();
    let (st, ct) = (0.5 * theta).sin_cos();
    let (ss, cs) = (0.5 * psi).sin_cos();
    Vector4::new(
        cf * ct * cs + sf * st * ss,
        sf * ct * cs - cf * st * ss,
        cf * st * cs + sf * ct * ss,
        cf * ct * ss - sf * st * cs,
    )
}

/// Zyx Euler angles `[φ, θ, ψ]` of a unit quaternion, with φ, ψ in (−π, π]
/// and θ in [−π/2, π/2] (Fossen eq. 2.105–2.107 on the elements of R(q)).
pub fn euler_from_quaternion(q: &Vector4<f64>) -> Vector3<f64> {
    Vector3::new(
        roll_from_quaternion(q),
        pitch_from_quaternion(q),
        yaw_from_quaternion(q),
    )
}

/// Roll `φ = atan2(R₃₂, R₃₃)` of a unit quaternion, in (−π, π]
/// (Fossen eq. 2.105).
pub fn roll_from_quaternion(q: &Vector4<f64>) -> f64 {
    let (eta, e1, e2, e3) = (q.x, q.y, q.z, q.w);
    let r32 = 2.0 * (e2 * e3 + eta * e1);
    let r33 = 1.0 - 2.0 * (e1 * e1 + e2 * e2);
    half_open_angle(r32.atan2(r33))
}

/// Pitch `θ = −asin(R₃₁)` of a unit quaternion, in [−π/2, π/2]
/// (Fossen eq. 2.106).
pub fn pitch_from_quaternion(q: &Vector4<f64>) -> f64 {
    let (eta, e1, e2, e3) = (q.x, q.y, q.z, q.w);
    let r31 = 2.0 * (e1 * e3 - eta * e2);
    -r31.clamp(-1.0, 1.0).asin()
}

/// Yaw `ψ = atan2(R₂₁, R₁₁)` of a unit quaternion, in (−π, π]
/// (Fossen eq. 2.107).
pub fn yaw_from_quaternion(q: &Vector4<f64>) -> f64 {
    let (eta, e1, e2, e3) = (q.x, q.y, q.z, q.w);
    let r21 = 2.0 * (e1 * e2 + eta * e3);
    let r11 = 1.0 - 2.0 * (e2 * e2 + e3 * e3);
    half_open_angle(r21.atan2(r11))
}

/// Maps the one value `atan2` can return outside (−π, π], namely −π, to π.
fn half_open_angle(a: f64) -> f64 {
    if a <= -std::f64::consts::PI {
        std::f64::consts::PI
    } else {
        a
    }
}

/// `∂(R(q) v)/∂q` (3×4) of the polynomial `R(q) v = v + 2η ε×v + 2 ε×(ε×v)`
/// (eq. 2.72), exact for any q: column η is `2 ε×v`, the ε columns are
/// `−2η S(v) − 2 S(ε×v) − 2 S(ε) S(v)`.
pub fn rotate_jacobian(q: &Vector4<f64>, v: &Vector3<f64>) -> Matrix3x4<f64> {
    quaternion_product_jacobian(q, v, 1.0)
}

/// `∂(R(q)ᵀ v)/∂q` (3×4) of `R(q)ᵀ v = v − 2η ε×v + 2 ε×(ε×v)`: column η is
/// `−2 ε×v`, the ε columns are `2η S(v) − 2 S(ε×v) − 2 S(ε) S(v)`.
pub fn rotate_to_body_jacobian(q: &Vector4<f64>, v: &Vector3<f64>) -> Matrix3x4<f64> {
    quaternion_product_jacobian(q, v, -1.0)
}

/// The two Jacobians above: `sign` = +1 for R v, −1 for Rᵀ v (only the
/// odd term `2η ε×v` changes sign).
fn quaternion_product_jacobian(q: &Vector4<f64>, v: &Vector3<f64>, sign: f64) -> Matrix3x4<f64> {
    let eta = q.x;
    let eps = Vector3::new(q.y, q.z, q.w);
    let e_x_v = eps.cross(v);
    let d_eta = e_x_v * (2.0 * sign);
    let d_eps = skew(v) * (-2.0 * sign * eta) - skew(&e_x_v) * 2.0 - skew(&eps) * skew(v) * 2.0;
    let mut j = Matrix3x4::zeros();
    j.set_column(0, &d_eta);
    j.fixed_view_mut::<3, 3>(0, 1).copy_from(&d_eps);
    j
}

/// `∂q̇/∂q` (4×4) of [`quaternion_rate`] at fixed ω, which is linear in q:
/// `½ [[0, −ωᵀ], [ω, −S(ω)]]`.
pub fn quaternion_rate_jacobian_q(omega: &Vector3<f64>) -> Matrix4<f64> {
    let mut j = Matrix4::zeros();
    j.fixed_view_mut::<1, 3>(0, 1)
        .copy_from(&(-omega.transpose() * 0.5));
    j.fixed_view_mut::<3, 1>(1, 0).copy_from(&(omega * 0.5));
    j.fixed_view_mut::<3, 3>(1, 1)
        .copy_from(&(-skew(omega) * 0.5));
    j
}

/// `∂q̇/∂ω` (4×3) of [`quaternion_rate`]: `½ [−εᵀ; ηI₃ + S(ε)]`.
pub fn quaternion_rate_jacobian_omega(q: &Vector4<f64>) -> Matrix4x3<f64> {
    let eps = Vector3::new(q.y, q.z, q.w);
    let mut j = Matrix4x3::zeros();
    j.fixed_view_mut::<1, 3>(0, 0)
        .copy_from(&(-eps.transpose() * 0.5));
    j.fixed_view_mut::<3, 3>(1, 0)
        .copy_from(&((Matrix3::identity() * q.x + skew(&eps)) * 0.5));
    j
}

/// Gain λ \[1/s\] of the norm-stabilizing term of [`quaternion_norm_restoring`]:
/// a quaternion of norm `1 + δ` returns to unit norm as `δ̇ ≈ −2λ δ`.
pub const QUATERNION_NORM_GAIN: f64 = 1.0;

/// The norm-stabilizing term `λ (1 − |q|²) q` added to q̇ when an importer's
/// integrator carries the quaternion (Model Exchange): zero on the unit
/// sphere, it pulls a drifting norm back to 1 (the rate ½Q(q/|q|)ω is
/// orthogonal to q and leaves the norm alone).
pub fn quaternion_norm_restoring(q: &Vector4<f64>) -> Vector4<f64> {
    q * (QUATERNION_NORM_GAIN * (1.0 - q.norm_squared()))
}

/// `∂/∂q` of [`quaternion_norm_restoring`]: `λ [(1 − |q|²) I₄ − 2 q qᵀ]`.
pub fn quaternion_norm_restoring_jacobian(q: &Vector4<f64>) -> Matrix4<f64> {
    (Matrix4::identity() * (1.0 - q.norm_squared()) - q * q.transpose() * 2.0)
        * QUATERNION_NORM_GAIN
}

/// `∂(q/|q|)/∂q = (I₄ − q̂ q̂ᵀ)/|q|`, the chain-rule factor of everything
/// computed from the normalized quaternion.
pub fn normalization_jacobian(q: &Vector4<f64>) -> Matrix4<f64> {
    let n = q.norm();
    let u = q / n;
    (Matrix4::identity() - u * u.transpose()) / n
}

/// Gradient of [`roll_from_quaternion`] with respect to q (its formula
/// differentiated; on the unit sphere it is the true gradient):
/// `dφ = (R₃₃ dR₃₂ − R₃₂ dR₃₃)/(R₃₂² + R₃₃²)`.
pub fn roll_gradient(q: &Vector4<f64>) -> RowVector4<f64> {
    let (eta, e1, e2, e3) = (q.x, q.y, q.z, q.w);
    let r32 = 2.0 * (e2 * e3 + eta * e1);
    let r33 = 1.0 - 2.0 * (e1 * e1 + e2 * e2);
    let d32 = RowVector4::new(2.0 * e1, 2.0 * eta, 2.0 * e3, 2.0 * e2);
    let d33 = RowVector4::new(0.0, -4.0 * e1, -4.0 * e2, 0.0);
    (d32 * r33 - d33 * r32) / (r32 * r32 + r33 * r33)
}

/// Gradient of [`pitch_from_quaternion`]: `dθ = −dR₃₁/√(1 − R₃₁²)`, not
/// finite at θ = ±90° (where the Euler angles are singular).
pub fn pitch_gradient(q: &Vector4<f64>) -> RowVector4<f64> {
    let (eta, e1, e2, e3) = (q.x, q.y, q.z, q.w);
    let r31 = 2.0 * (e1 * e3 - eta * e2);
    let d31 = RowVector4::new(-2.0 * e2, 2.0 * e3, -2.0 * eta, 2.0 * e1);
    -d31 / (1.0 - r31 * r31).sqrt()
}

/// Gradient of [`yaw_from_quaternion`]:
/// `dψ = (R₁₁ dR₂₁ − R₂₁ dR₁₁)/(R₂₁² + R₁₁²)`.
pub fn yaw_gradient(q: &Vector4<f64>) -> RowVector4<f64> {
    let (eta, e1, e2, e3) = (q.x, q.y, q.z, q.w);
    let r21 = 2.0 * (e1 * e2 + eta * e3);
    let r11 = 1.0 - 2.0 * (e2 * e2 + e3 * e3);
    let d21 = RowVector4::new(2.0 * e3, 2.0 * e2, 2.0 * e1, 2.0 * eta);
    let d11 = RowVector4::new(0.0, 0.0, -4.0 * e2, -4.0 * e3);
    (d21 * r11 - d11 * r21) / (r21 * r21 + r11 * r11)
}

//! What an ideal (error-free) sensor at a point of the rigid body measures,
//! from the vehicle's motion: pure functions, no FMI types, no allocation.
//!
//! Frames and conventions (T. I. Fossen, *Handbook of Marine Craft
//! Hydrodynamics and Motion Control*, Wiley 2011, ch. 2): NED `{n}` with z
//! down, body `{b}` with x forward, y starboard, z down, origin CO; Euler
//! angles Θ = (φ, θ, ψ) in the zyx convention, R(Θ) = R_z(ψ) R_y(θ) R_x(φ)
//! maps body components to NED components (Fossen eq. 2.18). ν₁ = (u, v, w)
//! is the velocity of CO over ground and ν₂ = ω = (p, q, r) the angular
//! velocity, both in body axes; ν̇ are the time derivatives of those body
//! components, as the plant's equations of motion give them.

/// A vector of three components.
pub type Vec3 = [f64; 3];
/// A 3 × 3 matrix, rows first.
pub type Mat3 = [[f64; 3]; 3];

/// The vehicle's motion at one instant (the sensor FMU's inputs).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Motion {
    /// η₁ = (x, y, z) \[m\]: NED position of CO.
    pub position: Vec3,
    /// Θ = (φ, θ, ψ) \[rad\]: zyx Euler angles.
    pub euler: Vec3,
    /// ν₁ = (u, v, w) \[m/s\]: body velocity of CO over ground.
    pub velocity: Vec3,
    /// ω = (p, q, r) \[rad/s\]: body angular velocity.
    pub rates: Vec3,
    /// d(u, v, w)/dt \[m/s²\]: derivative of the body velocity components.
    pub velocity_dot: Vec3,
    /// d(p, q, r)/dt \[rad/s²\]: derivative of the body rate components.
    pub rates_dot: Vec3,
}

/// The cross product a × b.
pub fn cross(a: Vec3, b: Vec3) -> Vec3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// The component-wise sum a + b.
pub fn add(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

/// R(Θ), body to NED, zyx convention (Fossen 2011, eq. 2.18).
pub fn rotation(euler: Vec3) -> Mat3 {
    let [phi, theta, psi] = euler;
    let (sphi, cphi) = phi.sin_cos();
    let (sth, cth) = theta.sin_cos();
    let (spsi, cpsi) = psi.sin_cos();
    [
        [
            cpsi * cth,
            -spsi * cphi + cpsi * sth * sphi,
            spsi * sphi + cpsi * cphi * sth,
        ],
        [
            spsi * cth,
            cpsi * cphi + sphi * sth * spsi,
            -cpsi * sphi + sth * spsi * cphi,
        ],
        [-sth, cth * sphi, cth * cphi],
    ]
}

/// R v: body components to NED components.
pub fn body_to_ned(r: &Mat3, v: Vec3) -> Vec3 {
    [
        r[0][0] * v[0] + r[0][1] * v[1] + r[0][2] * v[2],
        r[1][0] * v[0] + r[1][1] * v[1] + r[1][2] * v[2],
        r[2][0] * v[0] + r[2][1] * v[1] + r[2][2] * v[2],
    ]
}

/// Rᵀ v: NED components to body components.
pub fn ned_to_body(r: &Mat3, v: Vec3) -> Vec3 {
    [
        r[0][0] * v[0] + r[1][0] * v[1] + r[2][0] * v[2],
        r[0][1] * v[0] + r[1][1] * v[1] + r[2][1] * v[2],
        r[0][2] * v[0] + r[1][2] * v[1] + r[2][2] * v[2],
    ]
}

/// ω × v₁: the transport term of CO's inertial acceleration in body axes
/// (the body components of the velocity change also because the axes turn).
pub fn transport_acceleration(m: &Motion) -> Vec3 {
    cross(m.rates, m.velocity)
}

/// ω̇ × r: the tangential acceleration of a point at r from CO.
pub fn tangential_acceleration(m: &Motion, r: Vec3) -> Vec3 {
    cross(m.rates_dot, r)
}

/// ω × (ω × r): the centripetal acceleration of a point at r from CO.
pub fn centripetal_acceleration(m: &Motion, r: Vec3) -> Vec3 {
    cross(m.rates, cross(m.rates, r))
}

/// Rᵀ g_n with g_n = (0, 0, g): gravity in body axes.
pub fn gravity_in_body(m: &Motion, g: f64) -> Vec3 {
    gravity_in_body_of(&rotation(m.euler), g)
}

/// [`gravity_in_body`] with the rotation `r = R(Θ)` already formed.
pub fn gravity_in_body_of(r: &Mat3, g: f64) -> Vec3 {
    ned_to_body(r, [0.0, 0.0, g])
}

/// a_P = ν̇₁ + ω × ν₁ + ω̇ × r + ω × (ω × r): the inertial acceleration of
/// the point at r (body, from CO) in body axes (rigid-body kinematics, e.g.
/// Fossen 2011 §3.1; r constant in `{b}`).
pub fn point_acceleration(m: &Motion, r: Vec3) -> Vec3 {
    add(
        add(m.velocity_dot, transport_acceleration(m)),
        add(
            tangential_acceleration(m, r),
            centripetal_acceleration(m, r),
        ),
    )
}

/// f = a_P − Rᵀ g_n: the specific force an accelerometer at r measures, in
/// body axes. A level vehicle at rest reads (0, 0, −g): body z points down.
pub fn specific_force(m: &Motion, r: Vec3, g: f64) -> Vec3 {
    specific_force_of(m, &rotation(m.euler), r, g)
}

/// [`specific_force`] with the rotation `rot = R(Θ)` of `m` already formed
/// (one rotation for every sensor sampled in a step).
pub fn specific_force_of(m: &Motion, rot: &Mat3, r: Vec3, g: f64) -> Vec3 {
    let a = point_acceleration(m, r);
    let gb = gravity_in_body_of(rot, g);
    [a[0] - gb[0], a[1] - gb[1], a[2] - gb[2]]
}

/// v_P = ν₁ + ω × r: velocity over ground of the point at r, body axes.
pub fn point_velocity(m: &Motion, r: Vec3) -> Vec3 {
    add(m.velocity, cross(m.rates, r))
}

/// p_P = η₁ + R(Θ) r: NED position of the point at r.
pub fn point_position(m: &Motion, r: Vec3) -> Vec3 {
    point_position_of(m, &rotation(m.euler), r)
}

/// [`point_position`] with the rotation `rot = R(Θ)` of `m` already formed.
pub fn point_position_of(m: &Motion, rot: &Mat3, r: Vec3) -> Vec3 {
    add(m.position, body_to_ned(rot, r))
}

/// The depth (NED z) of the point at r: the third component of
/// [`point_position`].
pub fn point_depth(m: &Motion, r: Vec3) -> f64 {
    point_position(m, r)[2]
}

/// The angle a, wrapped to (−π, π].
pub fn wrap_angle(a: f64) -> f64 {
    let two_pi = 2.0 * std::f64::consts::PI;
    let w = a.rem_euclid(two_pi);
    if w > std::f64::consts::PI {
        w - two_pi
    } else {
        w
    }
}

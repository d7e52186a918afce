//! The analytical estimate of every model parameter from a vehicle
//! description: mass properties exactly, hydrodynamics by component build-up.
//!
//! - **Mass, CG, volume, CB, inertia**: sums over the components; the inertia
//!   of each about its own centre (tube, box, ellipsoid formulas) moved to G
//!   by the parallel-axis theorem. CO is placed at G, so `x_g = y_g = z_g = 0`
//!   and every position (CB, thrusters) is relative to G.
//! - **Added mass**: per component and direction — circular cylinders by 2-D
//!   strip theory (DNV-RP-C205 App. D Table D-1, `Ca = 1` across, about 0
//!   along an open pipe; a sealed cylinder along its axis as the spheroid of
//!   the same length/diameter), boxes by the Table D-1 rectangle, ellipsoids
//!   by Lamb's coefficients; the water in the bore of a flooded pipe moves
//!   with it across its axis and is counted with the added mass. Rotational
//!   terms: each component's own added inertia plus its translational added
//!   mass times the squared arm (strip theory about G). Interaction between
//!   components (shielding, blockage) and off-diagonal terms are neglected.
//! - **Quadratic damping**: `½ ρ C_d A` of every component's projection for
//!   flow along each axis; rotation from the same projected strips integrated
//!   over the arm, `½ ρ C_d ∫|s|³ dA`, the two velocity components of a
//!   rotation about an axis taken independently.
//! - **Linear damping**: the quadratic drag of every strip linearised at one
//!   local flow speed `U_lin` (`\[hydrodynamics\] linearisation_speed`):
//!   `½ ρ C_d U_lin A` in translation, `½ ρ C_d U_lin ∫ s² dA` in rotation.
//! - **Thrusters**: as given, positions relative to G, directions normalized.

use super::vehicle::{
    Cuboid, Cylinder, DescriptionError, Ellipsoid, Ends, VehicleDescription, MEASURED_TOLERANCE,
};
use amc_rov_iv::physics::vehicle::THRUSTER_PARAMS;
use amc_rov_iv::variables::{Param, Parameters};
use nalgebra::{Matrix3, Vector3};
use std::f64::consts::PI;
use std::fmt::Write as _;

// ------------------------------------------------------------------------
// Formulas, one per function.
// ------------------------------------------------------------------------

/// Carlson's symmetric elliptic integral of the second kind,
/// `R_D(x, y, z) = 3/2 ∫₀^∞ dt / ((t + z) √((t + x)(t + y)(t + z)))`, by the
/// duplication theorem (B. C. Carlson, "Numerical computation of real or
/// complex elliptic integrals", Numer. Algorithms 10, 1995, §2, Algorithm 4).
/// Relative error below 1e-15 for the arguments used here.
pub fn carlson_rd(x: f64, y: f64, z: f64) -> f64 {
    let (mut x, mut y, mut z) = (x, y, z);
    let mut sum = 0.0;
    let mut factor = 1.0;
    for _ in 0..100 {
        let mean = (x + y + 3.0 * z) / 5.0;
        let dev = [(mean - x) / mean, (mean - y) / mean, (mean - z) / mean];
        if dev.iter().all(|d| d.abs() < 1e-4) {
            break;
        }
        let (sx, sy, sz) = (x.sqrt(), y.sqrt(), z.sqrt());
        let lambda = sx * (sy + sz) + sy * sz;
        sum += factor / (sz * (z + lambda));
        factor *= 0.25;
        x = 0.25 * (x + lambda);
        y = 0.25 * (y + lambda);
        z = 0.25 * (z + lambda);
    }
    let mean = (x + y + 3.0 * z) / 5.0;
    let (dx, dy, dz) = ((mean - x) / mean, (mean - y) / mean, (mean - z) / mean);
    let ea = dx * dy;
    let eb = dz * dz;
    let ec = ea - eb;
    let ed = ea - 6.0 * eb;
    let ee = ed + ec + ec;
    let (c1, c2, c3, c4) = (3.0 / 14.0, 1.0 / 6.0, 9.0 / 22.0, 3.0 / 26.0);
    let (c5, c6) = (0.25 * c3, 1.5 * c4);
    3.0 * sum
        + factor
            * (1.0
                + ed * (-c1 + c5 * ed - c6 * dz * ee)
                + dz * (c2 * ee + dz * (-c3 * ec + dz * c4 * ea)))
            / (mean * mean.sqrt())
}

/// Lamb's integrals `α₀, β₀, γ₀` of the ellipsoid with semi-axes `a, b, c`
/// (Lamb, *Hydrodynamics*, 6th ed., §114 and §373):
/// `α₀ = abc ∫₀^∞ dλ / ((a² + λ) Δ)`, `Δ = √((a²+λ)(b²+λ)(c²+λ))`, which is
/// `(2/3) abc R_D(b², c², a²)`. They add up to 2.
pub fn lamb_integrals(a: f64, b: f64, c: f64) -> [f64; 3] {
    let (a2, b2, c2) = (a * a, b * b, c * c);
    let k = 2.0 / 3.0 * a * b * c;
    [
        k * carlson_rd(b2, c2, a2),
        k * carlson_rd(c2, a2, b2),
        k * carlson_rd(a2, b2, c2),
    ]
}

/// Lamb's translational added-mass coefficient of an ellipsoid moving along
/// the axis with integral `α₀`: `k = α₀ / (2 − α₀)`, added mass `k ρ V`
/// (Lamb §373; 1/2 for a sphere).
pub fn lamb_translational_coefficient(alpha0: f64) -> f64 {
    alpha0 / (2.0 - alpha0)
}

/// Lamb's rotational added inertia of an ellipsoid about the axis normal to
/// its semi-axes `b` and `c`, divided by `ρ V`:
/// `(1/5) (b² − c²)² (γ₀ − β₀) / (2 (b² − c²) + (b² + c²)(β₀ − γ₀))`
/// (Lamb §373); 0 for a body of revolution about that axis.
pub fn lamb_rotational_coefficient(b: f64, c: f64, beta0: f64, gamma0: f64) -> f64 {
    let d = b * b - c * c;
    if d.abs() <= 1e-12 * (b * b + c * c) {
        return 0.0;
    }
    d * d * (gamma0 - beta0) / (2.0 * d + (b * b + c * c) * (beta0 - gamma0)) / 5.0
}

/// Added mass per unit length of a circular cylinder in cross-flow,
/// `Ca ρ π D²/4` with `Ca = 1` (DNV-RP-C205 App. D Table D-1, circle).
pub fn circle_added_mass_per_length(rho: f64, diameter: f64) -> f64 {
    rho * PI * diameter * diameter / 4.0
}

/// Mass per unit length of the water in the bore of a flooded pipe, which
/// moves with the pipe across its axis: `ρ π d_i²/4`.
pub fn entrained_water_per_length(rho: f64, inner_diameter: f64) -> f64 {
    rho * PI * inner_diameter * inner_diameter / 4.0
}

/// Linear interpolation in a table of `(x, y)` with increasing `x`, held
/// constant outside it.
fn interpolate(table: &[(f64, f64)], x: f64) -> f64 {
    let (first, last) = match (table.first(), table.last()) {
        (Some(f), Some(l)) => (*f, *l),
        _ => return f64::NAN,
    };
    if x <= first.0 {
        return first.1;
    }
    for w in table.windows(2) {
        if let [(x0, y0), (x1, y1)] = *w {
            if x <= x1 {
                return y0 + (y1 - y0) * (x - x0) / (x1 - x0);
            }
        }
    }
    last.1
}

/// Added-mass coefficient of a rectangular section (DNV-RP-C205 App. D
/// Table D-1, rectangle): side `2a` normal to the flow, `2b` along it,
/// added mass per unit length `Ca ρ π a²`, tabulated against `a/b`
/// (∞: 1.0, 10: 1.14, 5: 1.21, 2: 1.36, 1: 1.51, 0.5: 1.70, 0.2: 1.98,
/// 0.1: 2.23), here interpolated in `b/a`.
pub fn rectangle_added_mass_coefficient(b_over_a: f64) -> f64 {
    const TABLE: [(f64, f64); 8] = [
        (0.0, 1.0),
        (0.1, 1.14),
        (0.2, 1.21),
        (0.5, 1.36),
        (1.0, 1.51),
        (2.0, 1.70),
        (5.0, 1.98),
        (10.0, 2.23),
    ];
    interpolate(&TABLE, b_over_a)
}

/// Drag coefficient of an infinitely long circular cylinder in cross-flow,
/// curve fit `C_d = 1 + 10 Re^(−2/3)` for `1 < Re < 2·10⁵`
/// (F. M. White, *Viscous Fluid Flow*, 3rd ed., 2006, §3-9, the fit to the
/// measured curve); 1.0–1.2 at the Reynolds numbers of small-ROV members.
pub fn cylinder_cross_flow_cd(reynolds: f64) -> f64 {
    1.0 + 10.0 * reynolds.max(1.0).powf(-2.0 / 3.0)
}

/// Reduction of the cross-flow drag of a circular cylinder with free ends,
/// `C_d(L/D) / C_d(∞)` from White's table of finite cylinders at
/// subcritical Reynolds number (F. M. White, *Fluid Mechanics*, Table 7.2:
/// L/D 1: 0.64, 2: 0.68, 3: 0.72, 5: 0.74, 10: 0.82, 20: 0.91, 40: 0.98,
/// ∞: 1.20).
pub fn finite_cylinder_factor(length_over_diameter: f64) -> f64 {
    const TABLE: [(f64, f64); 8] = [
        (1.0, 0.64),
        (2.0, 0.68),
        (3.0, 0.72),
        (5.0, 0.74),
        (10.0, 0.82),
        (20.0, 0.91),
        (40.0, 0.98),
        (1e9, 1.20),
    ];
    interpolate(&TABLE, length_over_diameter) / 1.20
}

/// Drag coefficient of a flat-ended circular cylinder in axial flow, on its
/// end area, friction included (F. M. White, *Fluid Mechanics*, Table 7.3:
/// L/D 0.5: 1.15, 1: 0.90, 2: 0.85, 4: 0.87, 8: 0.99).
pub fn cylinder_axial_cd(length_over_diameter: f64) -> f64 {
    const TABLE: [(f64, f64); 5] = [
        (0.5, 1.15),
        (1.0, 0.90),
        (2.0, 0.85),
        (4.0, 0.87),
        (8.0, 0.99),
    ];
    interpolate(&TABLE, length_over_diameter)
}

/// Drag coefficient of an ellipsoid of revolution on its frontal area
/// against its fineness (length along the flow / diameter), subcritical
/// (F. M. White, *Fluid Mechanics*, Table 7.3: disk 1.17; ellipsoid
/// 0.75: 0.5, 1 (sphere): 0.47, 2: 0.27, 4: 0.25, 8: 0.2).
pub fn ellipsoid_cd(fineness: f64) -> f64 {
    const TABLE: [(f64, f64); 6] = [
        (0.0, DISC_CD),
        (0.75, 0.5),
        (1.0, 0.47),
        (2.0, 0.27),
        (4.0, 0.25),
        (8.0, 0.2),
    ];
    interpolate(&TABLE, fineness)
}

/// Drag coefficient of a thin disk or flat ring normal to the flow
/// (F. M. White, *Fluid Mechanics*, Table 7.3).
pub const DISC_CD: f64 = 1.17;

/// Drag coefficient of a cube with a face normal to the flow, used for
/// boxes (F. M. White, *Fluid Mechanics*, Table 7.3).
pub const BOX_CD: f64 = 1.07;

/// Turbulent skin-friction coefficient, ITTC-1957 line
/// `C_f = 0.075 / (log₁₀ Re − 2)²` (Re ≥ 10⁴ assumed; an open frame trips
/// its boundary layers).
pub fn ittc_friction(reynolds: f64) -> f64 {
    let l = reynolds.max(1e4).log10() - 2.0;
    0.075 / (l * l)
}

/// Moments of inertia of a thick-walled tube (solid if `inner_radius = 0`)
/// about its centre: `[axial, transverse] = [m (r_o² + r_i²)/2,
/// m (3 (r_o² + r_i²) + L²)/12]`.
pub fn tube_inertia(mass: f64, outer_radius: f64, inner_radius: f64, length: f64) -> [f64; 2] {
    let r2 = outer_radius * outer_radius + inner_radius * inner_radius;
    [mass * r2 / 2.0, mass * (3.0 * r2 + length * length) / 12.0]
}

/// Moments of inertia of a solid box with edges `a, b, c` along x, y, z
/// about its centre: `m (b² + c²)/12`, `m (a² + c²)/12`, `m (a² + b²)/12`.
pub fn box_inertia(mass: f64, size: [f64; 3]) -> [f64; 3] {
    let [a, b, c] = size.map(|s| s * s);
    [
        mass * (b + c) / 12.0,
        mass * (a + c) / 12.0,
        mass * (a + b) / 12.0,
    ]
}

/// Moments of inertia of a solid ellipsoid with semi-axes `a, b, c` about its
/// centre: `m (b² + c²)/5`, `m (a² + c²)/5`, `m (a² + b²)/5`.
pub fn ellipsoid_inertia(mass: f64, semi_axes: [f64; 3]) -> [f64; 3] {
    let [a, b, c] = semi_axes.map(|s| s * s);
    [
        mass * (b + c) / 5.0,
        mass * (a + c) / 5.0,
        mass * (a + b) / 5.0,
    ]
}

/// Inertia tensor about G of a body with principal moments `own` (body axes)
/// at `r` from G: `J = diag(own) + m (|r|² E − r rᵀ)` (parallel-axis
/// theorem, Fossen 2011 eq. 3.37).
pub fn parallel_axis(own: [f64; 3], mass: f64, r: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::from_diagonal(&Vector3::from(own))
        + (Matrix3::identity() * r.norm_squared() - r * r.transpose()) * mass
}

/// Diagonal added inertia about G of a component with translational added
/// masses `a[0..3]` and own added inertias `a[3..6]` at `r` from G:
/// `A₄₄ = a₄ + a₂ z² + a₃ y²`, `A₅₅ = a₅ + a₁ z² + a₃ x²`,
/// `A₆₆ = a₆ + a₁ y² + a₂ x²` (the diagonal of `Hᵀ A H`, Fossen 2011
/// eq. 7.29, off-diagonal coupling neglected).
pub fn added_inertia_about_g(a: [f64; 6], r: &Vector3<f64>) -> [f64; 3] {
    let (x2, y2, z2) = (r.x * r.x, r.y * r.y, r.z * r.z);
    [
        a[3] + a[1] * z2 + a[2] * y2,
        a[4] + a[0] * z2 + a[2] * x2,
        a[5] + a[0] * y2 + a[1] * x2,
    ]
}

/// `∫ |x|ⁿ dx` from `lo` to `hi`.
fn power_integral(lo: f64, hi: f64, n: i32) -> f64 {
    let f = |x: f64| x.signum() * x.abs().powi(n + 1) / f64::from(n + 1);
    f(hi) - f(lo)
}

/// `∫ |s|ⁿ dA` over an ellipse with centre `c` and semi-axis `a` along `s`
/// and `b` across, by `s = c + a sin θ` and composite Simpson's rule
/// (2000 intervals; the integrand is smooth to third order).
fn ellipse_moment(c: f64, a: f64, b: f64, n: i32) -> f64 {
    const N: usize = 2000;
    let h = PI / N as f64;
    let f = |theta: f64| {
        let cos = theta.cos();
        (c + a * theta.sin()).abs().powi(n) * 2.0 * a * b * cos * cos
    };
    let mut sum = f(-PI / 2.0) + f(PI / 2.0);
    for k in 1..N {
        let w = if k % 2 == 1 { 4.0 } else { 2.0 };
        sum += w * f(-PI / 2.0 + k as f64 * h);
    }
    sum * h / 3.0
}

// ------------------------------------------------------------------------
// Components turned into parts.
// ------------------------------------------------------------------------

/// A projected shape, in body axes relative to G once shifted.
#[derive(Clone, Copy, Debug)]
enum Shape {
    /// Rectangle with half extents along each axis (the flow axis ignored).
    Rect { half: [f64; 3] },
    /// Ellipse with semi-axes along each axis (the flow axis ignored).
    Ellipse { semi: [f64; 3] },
    /// Circular ring.
    Ring { outer: f64, inner: f64 },
}

/// One projected face seen by the flow along one axis.
#[derive(Clone, Copy, Debug)]
struct Face {
    shape: Shape,
    cd: f64,
}

/// A component reduced to what the sums need.
#[derive(Clone, Debug)]
struct Part {
    name: String,
    mass: f64,
    volume: f64,
    centre: Vector3<f64>,
    inertia: [f64; 3],
    added: [f64; 6],
    faces: [Vec<Face>; 3],
    trim: bool,
}

/// The other two axes of `f`, in increasing order.
fn others(f: usize) -> [usize; 2] {
    match f {
        0 => [1, 2],
        1 => [0, 2],
        _ => [0, 1],
    }
}

impl Face {
    /// Projected area.
    fn area(&self, flow: usize) -> f64 {
        let [i, j] = others(flow);
        match self.shape {
            Shape::Rect { half } => 4.0 * half[i] * half[j],
            Shape::Ellipse { semi } => PI * semi[i] * semi[j],
            Shape::Ring { outer, inner } => PI * (outer * outer - inner * inner),
        }
    }

    /// `∫ |s|ⁿ dA` along in-plane axis `s` for a face centred at `centre`
    /// (relative to G) and seen by the flow along `flow`.
    fn moment(&self, centre: &Vector3<f64>, flow: usize, s: usize, n: i32) -> f64 {
        let o = 3 - flow - s;
        let c = centre[s];
        match self.shape {
            Shape::Rect { half } => power_integral(c - half[s], c + half[s], n) * 2.0 * half[o],
            Shape::Ellipse { semi } => ellipse_moment(c, semi[s], semi[o], n),
            Shape::Ring { outer, inner } => {
                ellipse_moment(c, outer, outer, n) - ellipse_moment(c, inner, inner, n)
            }
        }
    }
}

fn cylinder_part(c: &Cylinder, d: &VehicleDescription) -> Part {
    let rho = d.water.density;
    let nu = d.water.kinematic_viscosity;
    let speed = d.hydrodynamics.reynolds_speed;
    let ax = c.axis.index();
    let ro = c.diameter / 2.0;
    let ri = c.wall.map_or(0.0, |w| ro - w);
    let outer_volume = PI * ro * ro * c.length;
    let material = match c.wall {
        None => outer_volume,
        Some(_) if c.flooded => PI * (ro * ro - ri * ri) * c.length,
        Some(w) => PI * (ro * ro - ri * ri) * (c.length - 2.0 * w) + 2.0 * PI * ro * ro * w,
    };
    let volume = if c.flooded { material } else { outer_volume };
    let mass = c
        .mass
        .unwrap_or_else(|| c.density.unwrap_or(0.0) * material);
    let [i_axial, i_trans] = tube_inertia(mass, ro, ri, c.length);
    let mut inertia = [i_trans; 3];
    inertia[ax] = i_axial;

    // Added mass: across, strip theory plus entrained bore water; along,
    // nothing for an open pipe, the equivalent spheroid for a sealed one.
    let across = circle_added_mass_per_length(rho, c.diameter)
        + if c.flooded {
            entrained_water_per_length(rho, 2.0 * ri)
        } else {
            0.0
        };
    let along = if c.flooded {
        0.0
    } else {
        let [alpha, ..] = lamb_integrals(c.length / 2.0, ro, ro);
        lamb_translational_coefficient(alpha) * rho * outer_volume
    };
    let mut added = [across * c.length; 6];
    added[ax] = along;
    // Own added inertia: about the axis none; across, the strips over the length.
    let rot = across * c.length.powi(3) / 12.0;
    added[3] = rot;
    added[4] = rot;
    added[5] = rot;
    added[3 + ax] = 0.0;

    // Drag faces.
    let re_d = speed * c.diameter / nu;
    let cross_cd = c.cd_cross.unwrap_or_else(|| {
        cylinder_cross_flow_cd(re_d)
            * match c.ends {
                Ends::Free => finite_cylinder_factor(c.length / c.diameter),
                Ends::Joined => 1.0,
            }
    });
    let faces = [0, 1, 2].map(|f| {
        if f == ax {
            if c.flooded {
                // Flat ring plus friction inside and outside, as an
                // equivalent coefficient on the ring.
                let ring = PI * (ro * ro - ri * ri);
                let wetted = 2.0 * PI * (ro + ri) * c.length;
                let cf = ittc_friction(speed * c.length / nu);
                let cd = c.cd_axial.unwrap_or(DISC_CD + cf * wetted / ring);
                vec![Face {
                    shape: Shape::Ring {
                        outer: ro,
                        inner: ri,
                    },
                    cd,
                }]
            } else {
                let cd = c
                    .cd_axial
                    .unwrap_or_else(|| cylinder_axial_cd(c.length / c.diameter));
                vec![Face {
                    shape: Shape::Ring {
                        outer: ro,
                        inner: 0.0,
                    },
                    cd,
                }]
            }
        } else {
            let mut half = [ro; 3];
            half[ax] = c.length / 2.0;
            vec![Face {
                shape: Shape::Rect { half },
                cd: cross_cd,
            }]
        }
    });
    Part {
        name: c.name.clone(),
        mass,
        volume,
        centre: Vector3::from(c.centre),
        inertia,
        added,
        faces,
        trim: c.trim,
    }
}

fn box_part(b: &Cuboid, d: &VehicleDescription) -> Part {
    let rho = d.water.density;
    let volume = b.size.iter().product::<f64>();
    let mass = b.mass.unwrap_or_else(|| b.density.unwrap_or(0.0) * volume);
    // Added mass in direction f: the rectangle section normal to the
    // longest other edge (the strip axis), 2a normal to the flow, 2b along.
    let mut added = [0.0; 6];
    for (f, added_f) in added.iter_mut().take(3).enumerate() {
        let [i, j] = others(f);
        let (strip, normal) = if b.size[i] >= b.size[j] {
            (i, j)
        } else {
            (j, i)
        };
        let a = b.size[normal] / 2.0;
        let bb = b.size[f] / 2.0;
        *added_f = rectangle_added_mass_coefficient(bb / a) * rho * PI * a * a * b.size[strip];
    }
    // Own added inertia: the translational added masses spread over the edges.
    for k in 0..3 {
        let [i, j] = others(k);
        added[3 + k] = added[i] * b.size[j].powi(2) / 12.0 + added[j] * b.size[i].powi(2) / 12.0;
    }
    let half = b.size.map(|s| s / 2.0);
    let cd = b.cd.unwrap_or([BOX_CD; 3]);
    let wet = !b.internal;
    Part {
        name: b.name.clone(),
        mass,
        volume: if wet { volume } else { 0.0 },
        centre: Vector3::from(b.centre),
        inertia: box_inertia(mass, b.size),
        added: if wet { added } else { [0.0; 6] },
        faces: [0, 1, 2].map(|f| {
            if wet {
                vec![Face {
                    shape: Shape::Rect { half },
                    cd: cd[f],
                }]
            } else {
                Vec::new()
            }
        }),
        trim: b.trim,
    }
}

fn ellipsoid_part(e: &Ellipsoid, d: &VehicleDescription) -> Part {
    let rho = d.water.density;
    let semi = e.size.map(|s| s / 2.0);
    let volume = 4.0 / 3.0 * PI * semi[0] * semi[1] * semi[2];
    let mass = e.mass.unwrap_or_else(|| e.density.unwrap_or(0.0) * volume);
    let lamb = lamb_integrals(semi[0], semi[1], semi[2]);
    let rv = rho * volume;
    let mut added = [0.0; 6];
    for f in 0..3 {
        added[f] = lamb_translational_coefficient(lamb[f]) * rv;
        let [i, j] = others(f);
        added[3 + f] = lamb_rotational_coefficient(semi[i], semi[j], lamb[i], lamb[j]) * rv;
    }
    let faces = [0, 1, 2].map(|f| {
        let [i, j] = others(f);
        let fineness = e.size[f] / ((e.size[i] + e.size[j]) / 2.0);
        let cd = e.cd.map_or_else(|| ellipsoid_cd(fineness), |c| c[f]);
        vec![Face {
            shape: Shape::Ellipse { semi },
            cd,
        }]
    });
    Part {
        name: e.name.clone(),
        mass,
        volume,
        centre: Vector3::from(e.centre),
        inertia: ellipsoid_inertia(mass, semi),
        added,
        faces,
        trim: e.trim,
    }
}

// ------------------------------------------------------------------------
// The estimate.
// ------------------------------------------------------------------------

/// One estimated parameter with its derivation.
#[derive(Clone, Debug, PartialEq)]
pub struct Coefficient {
    /// The model parameter.
    pub param: Param,
    /// Its value, in the model description's unit.
    pub value: f64,
    /// How it was obtained (one line).
    pub method: String,
    /// What it is made of: (component, part of the value), largest first;
    /// empty where the value is not a sum over components.
    pub contributions: Vec<(String, f64)>,
}

/// The estimate of every Real parameter except the numerical `h_max`.
#[derive(Clone, Debug, PartialEq)]
pub struct Estimate {
    /// The vehicle's name.
    pub vehicle: String,
    /// Coefficients in model-description order.
    pub coefficients: Vec<Coefficient>,
    /// G in the description's design frame \[m\].
    pub design_cg: [f64; 3],
    /// CB in the design frame \[m\].
    pub design_cb: [f64; 3],
    /// How far the components marked `trim` were slid along x \[m\].
    pub trim_shift: f64,
}

/// The parameters the estimator does not set (numerical settings).
pub const NOT_ESTIMATED: [Param; 1] = [Param::h_max];

/// Round-off of a symmetric layout (a sum of ± terms) shown as exact zero.
fn clean(value: f64, scale: f64) -> f64 {
    if value.abs() <= 1e-12 * scale {
        0.0
    } else {
        value + 0.0
    }
}

struct Builder {
    rows: Vec<Coefficient>,
}

impl Builder {
    fn set(
        &mut self,
        param: Param,
        value: f64,
        method: String,
        mut contributions: Vec<(String, f64)>,
    ) {
        contributions.retain(|(_, v)| *v != 0.0);
        contributions.sort_by(|a, b| b.1.abs().total_cmp(&a.1.abs()));
        self.rows.push(Coefficient {
            param,
            value: value + 0.0,
            method,
            contributions,
        });
    }
}

/// Sum with contributions: `-(sum)` for SNAME-signed hydrodynamic terms.
fn signed_sum(parts: &[Part], sign: f64, f: impl Fn(&Part) -> f64) -> (f64, Vec<(String, f64)>) {
    let contributions: Vec<(String, f64)> = parts
        .iter()
        .map(|p| (p.name.clone(), sign * f(p)))
        .collect();
    let total = contributions.iter().map(|(_, v)| v).sum();
    (total, contributions)
}

const TRANSLATION: [(Param, Param, Param, Param); 3] = [
    (Param::X_udot, Param::X_u, Param::X_uu, Param::x_b),
    (Param::Y_vdot, Param::Y_v, Param::Y_vv, Param::y_b),
    (Param::Z_wdot, Param::Z_w, Param::Z_ww, Param::z_b),
];

const ROTATION: [(Param, Param, Param, Param); 3] = [
    (Param::K_pdot, Param::K_p, Param::K_pp, Param::I_x),
    (Param::M_qdot, Param::M_q, Param::M_qq, Param::I_y),
    (Param::N_rdot, Param::N_r, Param::N_rr, Param::I_z),
];

/// Rotation about axis `k`: the two (flow axis, arm axis) pairs whose strips
/// resist it (flow along `i` with arm along `j` and vice versa).
fn rotation_strips(k: usize) -> [(usize, usize); 2] {
    let [i, j] = others(k);
    [(i, j), (j, i)]
}

/// The model's total: the measured one where given (checked against the
/// component sum), else the sum.
fn total_or_measured(
    what: &str,
    sum: f64,
    measured: Option<f64>,
    method: &str,
) -> Result<(f64, String), DescriptionError> {
    match measured {
        None => Ok((sum, method.to_string())),
        Some(value) => {
            let diff = (sum - value) / value;
            if diff.abs() > MEASURED_TOLERANCE {
                return Err(DescriptionError(format!(
                    "the components' {what} {sum} differs from the measured {value} by {:.2} % (more than {} %): is a component missing?",
                    100.0 * diff,
                    100.0 * MEASURED_TOLERANCE
                )));
            }
            Ok((
                value,
                format!(
                    "Measured ([measured] {what}); the components add up to {} ({:+.4} %). {method}",
                    format_significant(sum, 7),
                    100.0 * diff
                ),
            ))
        }
    }
}

/// The distance along x to slide the components marked `trim` so that CB
/// is above G: with `m_t`, `V_t` their mass and volume,
/// `δ = −(x_B − x_G) / (V_t/V − m_t/M)`; 0 if none is marked.
fn trim_shift(parts: &[Part], mass: f64, volume: f64) -> Result<f64, DescriptionError> {
    let (m_t, v_t) = parts
        .iter()
        .filter(|p| p.trim)
        .fold((0.0, 0.0), |(m, v), p| (m + p.mass, v + p.volume));
    if m_t == 0.0 && v_t == 0.0 {
        return Ok(0.0);
    }
    let x_g = parts.iter().map(|p| p.centre.x * p.mass).sum::<f64>() / mass;
    let x_b = parts.iter().map(|p| p.centre.x * p.volume).sum::<f64>() / volume;
    let lever = v_t / volume - m_t / mass;
    if lever.abs() < 1e-9 {
        return Err(DescriptionError(
            "the components marked `trim` have the vehicle's mean density: sliding them cannot trim it".into(),
        ));
    }
    Ok(-(x_b - x_g) / lever)
}

/// Estimates every model parameter from a vehicle description.
pub fn estimate(d: &VehicleDescription) -> Result<Estimate, DescriptionError> {
    d.check()?;
    let rho = d.water.density;
    let u_lin = d.hydrodynamics.linearisation_speed;
    let mut parts: Vec<Part> = Vec::new();
    parts.extend(d.cylinders.iter().map(|c| cylinder_part(c, d)));
    parts.extend(d.boxes.iter().map(|b| box_part(b, d)));
    parts.extend(d.ellipsoids.iter().map(|e| ellipsoid_part(e, d)));

    let mass: f64 = parts.iter().map(|p| p.mass).sum();
    let volume: f64 = parts.iter().map(|p| p.volume).sum();
    if !(mass > 0.0 && volume > 0.0 && mass.is_finite() && volume.is_finite()) {
        return Err(DescriptionError(format!(
            "total mass {mass} kg and volume {volume} m3 must be > 0"
        )));
    }
    let shift = trim_shift(&parts, mass, volume)?;
    for p in parts.iter_mut().filter(|p| p.trim) {
        p.centre.x += shift;
    }
    let cg: Vector3<f64> = parts
        .iter()
        .map(|p| p.centre * p.mass)
        .sum::<Vector3<f64>>()
        / mass;
    let cb_design: Vector3<f64> = parts
        .iter()
        .map(|p| p.centre * p.volume)
        .sum::<Vector3<f64>>()
        / volume;
    // From here on, centres relative to G.
    for p in &mut parts {
        p.centre -= cg;
    }
    let size = parts
        .iter()
        .map(|p| p.centre.norm())
        .fold(0.0, f64::max)
        .max(1.0);

    let mut b = Builder { rows: Vec::new() };
    let by_mass: Vec<(String, f64)> = parts.iter().map(|p| (p.name.clone(), p.mass)).collect();
    let by_volume: Vec<(String, f64)> = parts.iter().map(|p| (p.name.clone(), p.volume)).collect();
    let measured = d.measured.as_ref();
    let (model_mass, mass_method) = total_or_measured(
        "mass",
        mass,
        measured.and_then(|m| m.mass),
        "Sum of the component masses (density x material volume, or given).",
    )?;
    let (model_volume, volume_method) = total_or_measured(
        "volume",
        volume,
        measured.and_then(|m| m.volume),
        "Sum of the displaced volumes: sealed bodies their outer volume, flooded pipes their material.",
    )?;
    b.set(Param::m, model_mass, mass_method, by_mass);
    b.set(Param::volume, model_volume, volume_method, by_volume);
    b.set(
        Param::rho,
        rho,
        "Description, [water] density.".into(),
        vec![],
    );
    b.set(
        Param::g,
        d.water.gravity,
        "Description, [water] gravity.".into(),
        vec![],
    );
    for (param, axis) in [(Param::x_g, 0), (Param::y_g, 1), (Param::z_g, 2)] {
        b.set(
            param,
            0.0,
            format!(
                "CO is placed at G, which lies at {:.4} m along {} in the design frame.",
                cg[axis],
                ["x", "y", "z"][axis]
            ),
            vec![],
        );
    }
    for (axis, (.., cb_param)) in TRANSLATION.iter().enumerate() {
        let (sum, contributions) = signed_sum(&parts, 1.0 / volume, |p| p.volume * p.centre[axis]);
        b.set(
            *cb_param,
            clean(sum, size),
            if axis == 0 && shift != 0.0 {
                format!("Centre of the displaced volumes relative to G: sum V_i r_i / V; the components marked `trim` slid by {} m along x to put CB above G.", format_significant(shift, 3))
            } else {
                "Centre of the displaced volumes relative to G: sum V_i r_i / V.".into()
            },
            contributions,
        );
    }

    // Inertia tensor about G.
    let tensors: Vec<Matrix3<f64>> = parts
        .iter()
        .map(|p| parallel_axis(p.inertia, p.mass, &p.centre))
        .collect();
    let total: Matrix3<f64> = tensors.iter().sum();
    let trace = total.trace().max(f64::MIN_POSITIVE);
    for (k, (.., i_param)) in ROTATION.iter().enumerate() {
        b.set(
            *i_param,
            total[(k, k)],
            "Own inertia of each component (tube, box, ellipsoid) plus m_i times its squared distance from the axis through G (parallel axis).".into(),
            parts.iter().zip(&tensors).map(|(p, t)| (p.name.clone(), t[(k, k)])).collect(),
        );
    }
    for (param, (r, c)) in [
        (Param::I_xy, (0, 1)),
        (Param::I_xz, (0, 2)),
        (Param::I_yz, (1, 2)),
    ] {
        b.set(
            param,
            clean(-total[(r, c)], trace),
            "Product of inertia about G, sum m_i x_i y_i (Fossen's sign: the tensor holds -I_xy)."
                .into(),
            parts
                .iter()
                .zip(&tensors)
                .map(|(p, t)| (p.name.clone(), -t[(r, c)]))
                .collect(),
        );
    }

    // Added mass.
    for (f, (am, ..)) in TRANSLATION.iter().enumerate() {
        let (sum, contributions) = signed_sum(&parts, -1.0, |p| p.added[f]);
        b.set(
            *am,
            sum,
            "Minus the sum of the components' added masses: cylinders rho pi D^2/4 per length across (DNV-RP-C205 Table D-1, Ca = 1) plus the water in flooded bores, along: 0 for open pipes, the spheroid of the same L/D (Lamb) for sealed ones; boxes Table D-1 rectangles; ellipsoids Lamb; interaction neglected.".into(),
            contributions,
        );
    }
    for (k, (am, ..)) in ROTATION.iter().enumerate() {
        let (sum, contributions) = signed_sum(&parts, -1.0, |p| {
            added_inertia_about_g(p.added, &p.centre)[k]
        });
        b.set(
            *am,
            sum,
            "Minus the sum of each component's own added inertia (strips over its length, Lamb for ellipsoids) and its translational added masses times the squared arms about G.".into(),
            contributions,
        );
    }

    // Linear and quadratic damping.
    let half_rho = 0.5 * rho;
    for (f, (_, lin, quad, _)) in TRANSLATION.iter().enumerate() {
        let (q, qc) = signed_sum(&parts, -half_rho, |p| {
            p.faces[f].iter().map(|fc| fc.cd * fc.area(f)).sum()
        });
        let (l, lc) = signed_sum(&parts, -half_rho * u_lin, |p| {
            p.faces[f].iter().map(|fc| fc.cd * fc.area(f)).sum()
        });
        b.set(
            *lin,
            l,
            format!("-1/2 rho U_lin sum Cd A: every strip's quadratic drag linearised at the local flow speed U_lin = {u_lin} m/s."),
            lc,
        );
        b.set(
            *quad,
            q,
            "-1/2 rho sum Cd A over the projections (cylinders across: Cd = 1 + 10 Re^(-2/3), White, times White's finite-length factor for free ends; along: White Table 7.3 or ring + ITTC friction for open pipes; boxes 1.07; ellipsoids White Table 7.3).".into(),
            qc,
        );
    }
    for (k, (_, lin, quad, _)) in ROTATION.iter().enumerate() {
        let strips = rotation_strips(k);
        let moment = |p: &Part, n: i32| -> f64 {
            strips
                .iter()
                .map(|&(flow, arm)| {
                    p.faces[flow]
                        .iter()
                        .map(|fc| fc.cd * fc.moment(&p.centre, flow, arm, n))
                        .sum::<f64>()
                })
                .sum()
        };
        let (q, qc) = signed_sum(&parts, -half_rho, |p| moment(p, 3));
        let (l, lc) = signed_sum(&parts, -half_rho * u_lin, |p| moment(p, 2));
        let axes = ["x", "y", "z"];
        let [(f1, a1), (f2, a2)] = strips;
        let which = format!(
            "flow along {} over the arm {}, and along {} over {}",
            axes[f1], axes[a1], axes[f2], axes[a2]
        );
        b.set(
            *lin,
            l,
            format!("-1/2 rho U_lin sum Cd int s^2 dA: the strips ({which}) linearised at the local speed U_lin = {u_lin} m/s."),
            lc,
        );
        b.set(
            *quad,
            q,
            format!("-1/2 rho sum Cd int |s|^3 dA: the projected strips ({which}), the two velocity components taken independently."),
            qc,
        );
    }

    // Thrusters.
    for (t, params) in d.thrusters.iter().zip(THRUSTER_PARAMS) {
        let pos = Vector3::from_fn(|i, _| t.position[i].relative_to_g(cg[i]));
        let dir = Vector3::from(t.direction);
        let dir = dir / dir.norm();
        let values = [
            clean(pos.x, size),
            clean(pos.y, size),
            clean(pos.z, size),
            dir.x,
            dir.y,
            dir.z,
            t.k_fwd,
            t.k_rev,
            t.u_max,
            t.tau,
        ];
        for (k, (param, value)) in params.iter().zip(values).enumerate() {
            let method = match k {
                0..=2 => format!(
                    "Thruster \"{}\": position in the description relative to G.",
                    t.name
                ),
                3..=5 => format!(
                    "Thruster \"{}\": direction in the description, normalized.",
                    t.name
                ),
                _ => format!(
                    "Thruster \"{}\": as in the description (see its comments).",
                    t.name
                ),
            };
            b.set(*param, value, method, vec![]);
        }
    }

    // Model-description order.
    let mut rows = b.rows;
    rows.sort_by_key(|c| c.param.index());
    Ok(Estimate {
        vehicle: d.name.clone(),
        coefficients: rows,
        design_cg: [cg.x, cg.y, cg.z],
        design_cb: [cb_design.x, cb_design.y, cb_design.z],
        trim_shift: shift,
    })
}

impl Estimate {
    /// The value of one estimated parameter.
    pub fn get(&self, param: Param) -> Option<f64> {
        self.coefficients
            .iter()
            .find(|c| c.param == param)
            .map(|c| c.value)
    }

    /// The model parameters: the estimate, and the model description's start
    /// values for what it does not set (`h_max`).
    pub fn parameters(&self) -> Parameters {
        let mut p = Parameters::default();
        for c in &self.coefficients {
            *p.get_mut(c.param) = c.value;
        }
        p
    }

    /// The estimate as a parameter file.
    pub fn parameter_file(&self, source: &str) -> String {
        let values: Vec<(Param, f64)> = self
            .coefficients
            .iter()
            .map(|c| (c.param, c.value))
            .collect();
        super::parameter_file_text(
            &format!(
                "Analytical estimate of the {} by `rov estimate {source}` (component build-up: strip theory, DNV-RP-C205, Lamb, White).",
                self.vehicle
            ),
            &values,
        )
    }

    /// The table the CLI prints: every coefficient, its value and unit, and
    /// its largest contributions (share of the value, by component).
    pub fn table(&self, top: usize) -> String {
        let mut out = String::new();
        let _ = writeln!(out, "Estimate for {}", self.vehicle);
        let _ = writeln!(
            out,
            "G in the design frame: ({:.5}, {:.5}, {:.5}) m; CB: ({:.5}, {:.5}, {:.5}) m; trim: {} m",
            self.design_cg[0],
            self.design_cg[1],
            self.design_cg[2],
            self.design_cb[0],
            self.design_cb[1],
            self.design_cb[2],
            format_significant(self.trim_shift, 3)
        );
        let _ = writeln!(
            out,
            "{:<10} {:>14} {:<8} contributions",
            "parameter", "value", "unit"
        );
        for c in &self.coefficients {
            let _ = writeln!(
                out,
                "{:<10} {:>14} {:<8} {}",
                c.param.name(),
                format_significant(c.value, 6),
                c.param.unit(),
                contribution_summary(c, top)
            );
        }
        out
    }
}

/// Contributions summed by kind of component: a component named
/// `"kind, where"` (e.g. `"rail, port top"`) counts under `"kind"`; largest
/// magnitude first.
pub fn by_kind(contributions: &[(String, f64)]) -> Vec<(String, f64)> {
    let mut kinds: Vec<(String, f64)> = Vec::new();
    for (name, value) in contributions {
        let kind = name.split_once(", ").map_or(name.as_str(), |(k, _)| k);
        match kinds.iter_mut().find(|(k, _)| k == kind) {
            Some((_, sum)) => *sum += value,
            None => kinds.push((kind.to_string(), *value)),
        }
    }
    kinds.sort_by(|a, b| b.1.abs().total_cmp(&a.1.abs()));
    kinds
}

/// The largest contributions by kind of component (see [`by_kind`]) as
/// "rail 41 %, float 20 %, … n more"; where the terms nearly cancel (a
/// position, a product of inertia) the terms themselves, in the unit.
pub fn contribution_summary(c: &Coefficient, top: usize) -> String {
    if c.contributions.is_empty() || c.value == 0.0 {
        return String::new();
    }
    let kinds = by_kind(&c.contributions);
    let largest = kinds.iter().map(|(_, v)| v.abs()).fold(0.0, f64::max);
    let absolute = largest > 2.0 * c.value.abs();
    let mut parts: Vec<String> = kinds
        .iter()
        .take(top)
        .map(|(name, v)| {
            if absolute {
                format!("{name} {} {}", format_significant(*v, 3), c.param.unit())
            } else {
                format!("{name} {:.0} %", 100.0 * v / c.value)
            }
        })
        .collect();
    if kinds.len() > top {
        parts.push(format!("{} more", kinds.len() - top));
    }
    parts.join(", ")
}

/// A number with `digits` significant digits, like C's `%g`.
pub fn format_significant(value: f64, digits: usize) -> String {
    if value == 0.0 || !value.is_finite() {
        return format!("{value}");
    }
    let exp = value.abs().log10().floor() as i32;
    if !(-4..digits as i32).contains(&exp) {
        let s = format!("{:.*e}", digits.saturating_sub(1), value);
        // Trim zeros of the mantissa: 1.50000e-7 -> 1.5e-7.
        return match s.split_once('e') {
            Some((mantissa, e)) if mantissa.contains('.') => {
                format!(
                    "{}e{e}",
                    mantissa.trim_end_matches('0').trim_end_matches('.')
                )
            }
            _ => s,
        };
    }
    let decimals = (digits as i32 - 1 - exp).max(0) as usize;
    let s = format!("{value:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// How a start value is written into the model description: Rust's shortest
/// round-trip representation, so parsing it gives back exactly the value.
pub fn format_start(value: f64) -> String {
    format!("{:?}", value + 0.0)
}

/// The start value of a Real parameter in model-description text, as written.
pub fn start_value(xml: &str, name: &str) -> Option<String> {
    let (start, end) = start_value_span(xml, name)?;
    xml.get(start..end).map(str::to_string)
}

/// Byte range of the `start` attribute's value of parameter `name`.
fn start_value_span(xml: &str, name: &str) -> Option<(usize, usize)> {
    let tag = format!("<ScalarVariable name=\"{name}\"");
    let mut from = 0;
    while let Some(found) = xml.get(from..)?.find(&tag) {
        let at = from + found;
        let rest = xml.get(at..)?;
        let element_end = rest.find("</ScalarVariable>")?;
        let element = rest.get(..element_end)?;
        let head_end = element.find('>')?;
        let head = element.get(..head_end)?;
        if head.contains("causality=\"parameter\"") {
            let real = element.find("<Real ")?;
            let attr = element.get(real..)?.find("start=\"")? + real + "start=\"".len();
            let len = element.get(attr..)?.find('"')?;
            return Some((at + attr, at + attr + len));
        }
        from = at + tag.len();
    }
    None
}

/// The model description with every estimated parameter's start value
/// replaced by the estimate (formatted by [`format_start`]); all else is
/// kept byte for byte.
pub fn update_model_description(xml: &str, estimate: &Estimate) -> Result<String, String> {
    let mut spans: Vec<(usize, usize, String)> = Vec::new();
    for c in &estimate.coefficients {
        let (s, e) = start_value_span(xml, c.param.name()).ok_or_else(|| {
            format!(
                "parameter {} with a Real start value not found in the model description",
                c.param.name()
            )
        })?;
        spans.push((s, e, format_start(c.value)));
    }
    spans.sort_by_key(|s| s.0);
    let mut out = String::with_capacity(xml.len());
    let mut pos = 0;
    for (s, e, text) in spans {
        out.push_str(xml.get(pos..s).ok_or("overlapping start values")?);
        out.push_str(&text);
        pos = e;
    }
    out.push_str(xml.get(pos..).ok_or("bad span")?);
    Ok(out)
}

/// Markdown table cell text: `|` escaped.
fn cell(text: &str) -> String {
    text.replace('|', "\\|")
}

/// The document `docs/parameters.md`: every Real parameter, its default
/// value, unit and derivation.
pub fn parameters_markdown(estimate: &Estimate, description_path: &str) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "# Default parameters of the {}\n", estimate.vehicle);
    let _ = writeln!(
        out,
        "Generated by `rov estimate {description_path} --update-model-description` (do not edit by hand):"
    );
    let _ = writeln!(
        out,
        "the FMU's start values are these numbers, and `coefficients/tests/coefficients.rs` fails if the model"
    );
    let _ = writeln!(
        out,
        "description, this file and the estimate for `{description_path}` disagree. The vehicle"
    );
    let _ = writeln!(
        out,
        "description states every assumption about the components; [`coefficients.md`](coefficients.md)"
    );
    let _ = writeln!(
        out,
        "shows the contributions of each component, the stability margins and the sensitivity.\n"
    );
    let _ = writeln!(
        out,
        "| parameter | value | unit | derivation | largest contributions |"
    );
    let _ = writeln!(out, "|---|---|---|---|---|");
    for c in &estimate.coefficients {
        let _ = writeln!(
            out,
            "| `{}` | {} | {} | {} | {} |",
            c.param.name(),
            format_significant(c.value, 6),
            c.param.unit(),
            cell(&c.method),
            cell(&contribution_summary(c, 3))
        );
    }
    let p = Parameters::default();
    for param in NOT_ESTIMATED {
        let _ = writeln!(
            out,
            "| `{}` | {} | {} | Numerical setting of the integrator, not a vehicle property: kept from the model description. | |",
            param.name(),
            format_significant(p.get(param), 6),
            param.unit()
        );
    }
    let est = estimate.parameters();
    let weight = est.m * est.g;
    let buoyancy = est.rho * est.g * est.volume;
    let _ = writeln!(
        out,
        "\nW = {weight:.4} N, B = {buoyancy:.4} N: the vehicle is {:.4} N {} in water.",
        (weight - buoyancy).abs(),
        if weight >= buoyancy { "heavy" } else { "light" }
    );
    out
}

/// The margins of the two straight-line stability criteria.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StabilityMargins {
    /// Analytic full-voltage surge speed, root of `2 k_fwd u_max = −X_u u − X_uu u²` \[m/s\].
    pub surge_speed: f64,
    /// Sway–yaw damping product `Y_v N_r` \[kg²·m/s²\].
    pub yaw_damping: f64,
    /// Destabilising Munk yaw term `(m − X_u̇)(X_u̇ − Y_v̇) u₀²`.
    pub yaw_munk: f64,
    /// Pitch restoring stiffness `z_g W − z_b B` \[N·m/rad\].
    pub pitch_restoring: f64,
    /// Destabilising Munk pitch moment per radian `(X_u̇ − Z_ẇ) u₀²` \[N·m/rad\].
    pub pitch_munk: f64,
}

/// Full-voltage surge speed of the two main thrusters: the positive root of
/// `T₁ + T₂ = −X_u u − X_uu u²`.
pub fn analytic_surge_speed(p: &Parameters) -> f64 {
    let thrust = p.t1_k_fwd * p.t1_u_max * p.t1_dx + p.t2_k_fwd * p.t2_u_max * p.t2_dx;
    let (a, b) = (-p.X_uu, -p.X_u);
    if a > 0.0 {
        (-b + (b * b + 4.0 * a * thrust).sqrt()) / (2.0 * a)
    } else if b > 0.0 {
        thrust / b
    } else {
        f64::INFINITY
    }
}

impl StabilityMargins {
    /// The margins of parameter set `p`.
    pub fn of(p: &Parameters) -> StabilityMargins {
        let u0 = analytic_surge_speed(p);
        StabilityMargins {
            surge_speed: u0,
            yaw_damping: p.Y_v * p.N_r,
            yaw_munk: (p.m - p.X_udot) * (p.X_udot - p.Y_vdot) * u0 * u0,
            pitch_restoring: p.z_g * p.m * p.g - p.z_b * p.rho * p.g * p.volume,
            pitch_munk: (p.X_udot - p.Z_wdot) * u0 * u0,
        }
    }
}

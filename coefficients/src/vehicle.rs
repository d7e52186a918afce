//! The vehicle description file: a vehicle as a list of simple components
//! (TOML, read with serde).
//!
//! ```toml
//! name = "my ROV"
//!
//! \[water\]
//! density = 1000.0              # kg/m3
//! kinematic_viscosity = 1.0e-6  # m2/s
//!
//! \[measured\]                  # optional: weighed and displaced totals
//! mass = 3.1                    # kg
//! volume = 3.0e-3               # m3
//!
//! \[hydrodynamics\]
//! reynolds_speed = 0.5          # m/s, speed at which drag coefficients are taken
//! linearisation_speed = 0.25    # m/s, local speed of the linear damping
//!
//! [[cylinder]]
//! name = "port top rail"
//! axis = "x"
//! centre = [0.0, -0.134, -0.079]  # m, design frame: x forward, y starboard, z down
//! length = 0.48
//! diameter = 0.0213
//! wall = 0.002
//! density = 1400.0                # material; or `mass = ...` \[kg\]
//! flooded = true
//! ends = "joined"
//!
//! [[box]]
//! name = "ballast"
//! size = [0.05, 0.03, 0.01]
//! centre = [0.0, 0.0, 0.08]
//! density = 11340.0
//!
//! [[ellipsoid]]
//! name = "float"
//! size = [0.1, 0.09, 0.09]        # full axes (diameters) along x, y, z
//! centre = [0.0, 0.0, -0.1]
//! density = 150.0
//! trim = true                     # slid along x until CB is above G
//!
//! [[thruster]]
//! name = "port"
//! position = [-0.2, -0.095, "G"]  # "G": at G's coordinate
//! direction = [1.0, 0.0, 0.0]
//! k_fwd = 0.43
//! k_rev = 0.26
//! u_max = 12.0
//! tau = 0.2
//! ```
//!
//! Name components `"kind, where"` (`"rail, port top"`): the contribution
//! tables sum the components of one kind.
//!
//! Positions are in a design frame of the user's choosing (x forward,
//! y starboard, z down); the estimator moves the origin to the centre of
//! gravity G, which becomes the model's CO.

use serde::Deserialize;
use std::fmt;
use std::path::Path;

/// A body axis.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum Axis {
    /// Forward.
    X,
    /// Starboard.
    Y,
    /// Down.
    Z,
}

impl Axis {
    /// Index 0, 1 or 2.
    pub fn index(self) -> usize {
        match self {
            Axis::X => 0,
            Axis::Y => 1,
            Axis::Z => 2,
        }
    }
}

/// How a cylinder's ends meet the flow in cross-flow.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum Ends {
    /// Free ends: the flow passes round them (finite-length drag reduction).
    #[default]
    Free,
    /// Ends in joints of the frame: two-dimensional cross-flow drag.
    Joined,
}

/// The water.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Water {
    /// Density ρ \[kg/m³\].
    pub density: f64,
    /// Kinematic viscosity ν \[m²/s\], for Reynolds numbers.
    pub kinematic_viscosity: f64,
    /// Acceleration of gravity \[m/s²\].
    #[serde(default = "standard_gravity")]
    pub gravity: f64,
}

fn standard_gravity() -> f64 {
    9.81
}

/// Speeds at which the drag is evaluated.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Hydrodynamics {
    /// Speed for the Reynolds numbers of the drag coefficients \[m/s\].
    pub reynolds_speed: f64,
    /// Local flow speed at which the quadratic drag of every strip is
    /// linearised into the linear damping \[m/s\].
    pub linearisation_speed: f64,
}

/// Totals measured on the real vehicle (weighing in air, displacement).
/// Where given, the model uses them for `m` and `volume`, and the component
/// sums must agree with them within [`MEASURED_TOLERANCE`].
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Measured {
    /// Mass (weight in air) \[kg\].
    pub mass: Option<f64>,
    /// Displaced volume \[m³\].
    pub volume: Option<f64>,
}

/// Largest relative difference allowed between a measured total and the
/// sum over the components (a larger one means a missing component).
pub const MEASURED_TOLERANCE: f64 = 0.01;

/// A circular cylinder: a PVC pipe (flooded or sealed), a pressure housing,
/// a motor can.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Cylinder {
    /// Label in the contribution tables.
    pub name: String,
    /// The body axis the cylinder lies along.
    pub axis: Axis,
    /// Centre in the design frame \[m\].
    pub centre: [f64; 3],
    /// Length \[m\].
    pub length: f64,
    /// Outer diameter \[m\].
    pub diameter: f64,
    /// Wall thickness \[m\]; absent = solid. A sealed cylinder with a wall has
    /// end caps of the same thickness.
    pub wall: Option<f64>,
    /// Material density \[kg/m³\] (mass = density × material volume).
    pub density: Option<f64>,
    /// Mass \[kg\], instead of `density` (a housing with its contents).
    pub mass: Option<f64>,
    /// Flooded (bore full of water, displaces only its material) or sealed
    /// (displaces its whole outer volume).
    #[serde(default)]
    pub flooded: bool,
    /// Free or joined ends (cross-flow drag).
    #[serde(default)]
    pub ends: Ends,
    /// Override of the drag coefficient in cross-flow.
    pub cd_cross: Option<f64>,
    /// Override of the drag coefficient in axial flow (on the end area).
    pub cd_axial: Option<f64>,
    /// Slid along x by the estimator until CB is above G (see [`Ellipsoid::trim`]).
    #[serde(default)]
    pub trim: bool,
}

/// A rectangular box: a ballast weight, a strut, a joint.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Cuboid {
    /// Label in the contribution tables.
    pub name: String,
    /// Edge lengths along x, y, z \[m\].
    pub size: [f64; 3],
    /// Centre in the design frame \[m\].
    pub centre: [f64; 3],
    /// Material density \[kg/m³\] (solid box).
    pub density: Option<f64>,
    /// Mass \[kg\], instead of `density`.
    pub mass: Option<f64>,
    /// Override of the drag coefficients for flow along x, y, z.
    pub cd: Option<[f64; 3]>,
    /// Inside a sealed housing (electronics, a battery): mass and inertia
    /// only, no displaced volume, added mass or drag.
    #[serde(default)]
    pub internal: bool,
    /// Slid along x by the estimator until CB is above G (see [`Ellipsoid::trim`]).
    #[serde(default)]
    pub trim: bool,
}

/// A triaxial ellipsoid: a float, a streamlined housing.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Ellipsoid {
    /// Label in the contribution tables.
    pub name: String,
    /// Full axes (diameters) along x, y, z \[m\].
    pub size: [f64; 3],
    /// Centre in the design frame \[m\].
    pub centre: [f64; 3],
    /// Material density \[kg/m³\] (solid).
    pub density: Option<f64>,
    /// Mass \[kg\], instead of `density`.
    pub mass: Option<f64>,
    /// Override of the drag coefficients for flow along x, y, z.
    pub cd: Option<[f64; 3]>,
    /// Slid along x by the estimator until CB is above G (zero trim), as one
    /// slides locatable floats on the real vehicle: all components marked
    /// so move together by the one distance that makes `x_b = x_g`.
    #[serde(default)]
    pub trim: bool,
}

/// A coordinate of a thruster: a number in the design frame, or `"G"` for
/// G's coordinate (the thrust line through G's height, a thruster at G).
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum Coordinate {
    /// In the design frame \[m\].
    Value(f64),
    /// `"G"`: G's coordinate, whatever the components make it.
    AtG(String),
}

impl Coordinate {
    /// The coordinate relative to G, given G's coordinate in the design frame.
    pub fn relative_to_g(&self, g: f64) -> f64 {
        match self {
            Coordinate::Value(v) => v - g,
            Coordinate::AtG(_) => 0.0,
        }
    }
}

/// A thruster, as the model sees it (its body is a separate component).
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Thruster {
    /// Label.
    pub name: String,
    /// Position in the design frame \[m\]; a coordinate may be `"G"`.
    pub position: [Coordinate; 3],
    /// Thrust direction for positive voltage (body frame).
    pub direction: [f64; 3],
    /// Gain for positive voltage \[N/V\].
    pub k_fwd: f64,
    /// Gain (magnitude) for negative voltage \[N/V\].
    pub k_rev: f64,
    /// Voltage limit \[V\].
    pub u_max: f64,
    /// First-order lag time constant \[s\].
    pub tau: f64,
}

/// A whole vehicle description file.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct VehicleDescription {
    /// Name of the vehicle.
    pub name: String,
    /// The water it swims in.
    pub water: Water,
    /// Evaluation speeds of the drag.
    pub hydrodynamics: Hydrodynamics,
    /// Measured totals, if any.
    #[serde(default)]
    pub measured: Option<Measured>,
    /// Cylinders (`[[cylinder]]`).
    #[serde(default, rename = "cylinder")]
    pub cylinders: Vec<Cylinder>,
    /// Boxes (`[[box]]`).
    #[serde(default, rename = "box")]
    pub boxes: Vec<Cuboid>,
    /// Ellipsoids (`[[ellipsoid]]`).
    #[serde(default, rename = "ellipsoid")]
    pub ellipsoids: Vec<Ellipsoid>,
    /// Exactly three thrusters (`[[thruster]]`): the model's t1, t2, t3.
    #[serde(default, rename = "thruster")]
    pub thrusters: Vec<Thruster>,
}

/// A description that cannot be read or makes no physical sense.
#[derive(Clone, Debug, PartialEq)]
pub struct DescriptionError(pub String);

impl fmt::Display for DescriptionError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for DescriptionError {}

fn positive(what: &str, name: &str, value: f64) -> Result<(), DescriptionError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(DescriptionError(format!(
            "{name}: {what} = {value} must be a finite number > 0"
        )))
    }
}

fn finite3(what: &str, name: &str, v: &[f64; 3]) -> Result<(), DescriptionError> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(DescriptionError(format!(
            "{name}: {what} = {v:?} must be finite"
        )))
    }
}

/// Exactly one of `mass` and `density`, positive.
fn mass_or_density(
    name: &str,
    mass: Option<f64>,
    density: Option<f64>,
) -> Result<(), DescriptionError> {
    match (mass, density) {
        (Some(m), None) => positive("mass", name, m),
        (None, Some(d)) => positive("density", name, d),
        _ => Err(DescriptionError(format!(
            "{name}: give exactly one of `mass` and `density`"
        ))),
    }
}

impl VehicleDescription {
    /// Parses a description from TOML text.
    pub fn parse(text: &str, origin: &str) -> Result<VehicleDescription, DescriptionError> {
        let d: VehicleDescription =
            toml::from_str(text).map_err(|e| DescriptionError(format!("{origin}: {e}")))?;
        d.check()
            .map_err(|e| DescriptionError(format!("{origin}: {e}")))?;
        Ok(d)
    }

    /// Reads and parses a description file.
    pub fn load(path: &Path) -> Result<VehicleDescription, DescriptionError> {
        let origin = path.display().to_string();
        let text = std::fs::read_to_string(path)
            .map_err(|e| DescriptionError(format!("cannot read {origin}: {e}")))?;
        VehicleDescription::parse(&text, &origin)
    }

    /// Checks every number for physical sense.
    pub fn check(&self) -> Result<(), DescriptionError> {
        positive("water density", "water", self.water.density)?;
        positive(
            "kinematic viscosity",
            "water",
            self.water.kinematic_viscosity,
        )?;
        if !(self.water.gravity.is_finite() && self.water.gravity >= 0.0) {
            return Err(DescriptionError("water: gravity must be >= 0".into()));
        }
        positive(
            "reynolds_speed",
            "hydrodynamics",
            self.hydrodynamics.reynolds_speed,
        )?;
        positive(
            "linearisation_speed",
            "hydrodynamics",
            self.hydrodynamics.linearisation_speed,
        )?;
        if let Some(m) = &self.measured {
            for (what, v) in [("mass", m.mass), ("volume", m.volume)] {
                if let Some(v) = v {
                    positive(what, "measured", v)?;
                }
            }
        }
        for c in &self.cylinders {
            positive("length", &c.name, c.length)?;
            positive("diameter", &c.name, c.diameter)?;
            finite3("centre", &c.name, &c.centre)?;
            if let Some(w) = c.wall {
                positive("wall", &c.name, w)?;
                if 2.0 * w > c.diameter {
                    return Err(DescriptionError(format!(
                        "{}: wall {w} is thicker than the radius",
                        c.name
                    )));
                }
            } else if c.flooded {
                return Err(DescriptionError(format!(
                    "{}: a flooded cylinder needs a `wall`",
                    c.name
                )));
            }
            mass_or_density(&c.name, c.mass, c.density)?;
            for cd in [c.cd_cross, c.cd_axial].into_iter().flatten() {
                positive("drag coefficient", &c.name, cd)?;
            }
        }
        for b in &self.boxes {
            for s in b.size {
                positive("size", &b.name, s)?;
            }
            finite3("centre", &b.name, &b.centre)?;
            mass_or_density(&b.name, b.mass, b.density)?;
            for cd in b.cd.iter().flatten() {
                positive("drag coefficient", &b.name, *cd)?;
            }
        }
        for e in &self.ellipsoids {
            for s in e.size {
                positive("size", &e.name, s)?;
            }
            finite3("centre", &e.name, &e.centre)?;
            mass_or_density(&e.name, e.mass, e.density)?;
            for cd in e.cd.iter().flatten() {
                positive("drag coefficient", &e.name, *cd)?;
            }
        }
        if self.thrusters.len() != 3 {
            return Err(DescriptionError(format!(
                "the model has exactly three thrusters; the description has {}",
                self.thrusters.len()
            )));
        }
        for t in &self.thrusters {
            for c in &t.position {
                match c {
                    Coordinate::Value(v) if !v.is_finite() => {
                        return Err(DescriptionError(format!(
                            "{}: position coordinate {v} must be finite",
                            t.name
                        )))
                    }
                    Coordinate::AtG(s) if s != "G" => {
                        return Err(DescriptionError(format!(
                            "{}: a position coordinate is a number or \"G\", not \"{s}\"",
                            t.name
                        )))
                    }
                    _ => {}
                }
            }
            finite3("direction", &t.name, &t.direction)?;
            if t.direction.iter().all(|d| *d == 0.0) {
                return Err(DescriptionError(format!(
                    "{}: the thrust direction must not be zero",
                    t.name
                )));
            }
            for (what, v) in [
                ("k_fwd", t.k_fwd),
                ("k_rev", t.k_rev),
                ("u_max", t.u_max),
                ("tau", t.tau),
            ] {
                if !(v.is_finite() && v >= 0.0) {
                    return Err(DescriptionError(format!(
                        "{}: {what} = {v} must be a finite number >= 0",
                        t.name
                    )));
                }
            }
        }
        if self.cylinders.is_empty() && self.boxes.is_empty() && self.ellipsoids.is_empty() {
            return Err(DescriptionError("the vehicle has no components".into()));
        }
        Ok(())
    }
}

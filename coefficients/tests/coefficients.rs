//! The analytical estimator (`amc_rov_coefficients::estimate`) and the documents it
//! generates: the FMU's default start values, `docs/parameters.md` and
//! `docs/coefficients.md` are its output for `resources/amc_rov_iv.toml`,
//! and its formulas agree with closed forms computed independently here.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

use amc_rov_coefficients::estimate::{
    box_inertia, estimate, lamb_integrals, lamb_rotational_coefficient,
    lamb_translational_coefficient, parameters_markdown, start_value, update_model_description,
    Estimate, StabilityMargins,
};
use amc_rov_coefficients::sensitivity::report;
use amc_rov_coefficients::vehicle::VehicleDescription;
use amc_rov_iv::variables::{Param, Parameters};
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

const DESCRIPTION: &str = "resources/amc_rov_iv.toml";

/// The workspace root (the parent of this crate's directory): the files
/// checked here are the plant's.
fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_path_buf()
}

fn amc() -> (VehicleDescription, Estimate) {
    let d = VehicleDescription::load(&root().join(DESCRIPTION)).unwrap();
    let e = estimate(&d).unwrap();
    (d, e)
}

fn read(path: &str) -> String {
    std::fs::read_to_string(root().join(path)).unwrap()
}

const REGENERATE: &str = "regenerate with `cargo run --release --bin rov -- estimate \
     resources/amc_rov_iv.toml --update-model-description`";

#[test]
fn the_model_description_start_values_are_the_estimate() {
    let (_, est) = amc();
    let xml = read("modelDescription/modelDescription.xml");
    let defaults = Parameters::default();
    let mut wrong = Vec::new();
    for c in &est.coefficients {
        let written: f64 = start_value(&xml, c.param.name())
            .unwrap_or_else(|| panic!("{} has no start value", c.param.name()))
            .parse()
            .unwrap();
        // Bit for bit: the start value is written in round-trip form.
        if written.to_bits() != c.value.to_bits()
            || defaults.get(c.param).to_bits() != c.value.to_bits()
        {
            wrong.push(format!(
                "{}: model description {written}, estimate {}",
                c.param.name(),
                c.value
            ));
        }
    }
    assert!(wrong.is_empty(), "{REGENERATE}: {wrong:#?}");
    // And rewriting the start values changes nothing else either.
    assert_eq!(
        update_model_description(&xml, &est).unwrap(),
        xml,
        "{REGENERATE}"
    );
    // Every Real parameter is estimated but the numerical h_max and the
    // attachment point of the external force (where a user hooks a cable
    // on: not a property of the vehicle's geometry).
    let not_estimated = [Param::h_max, Param::att_x, Param::att_y, Param::att_z];
    for param in Param::ALL {
        assert_eq!(
            est.get(param).is_some(),
            !not_estimated.contains(&param),
            "{}",
            param.name()
        );
    }
}

#[test]
fn docs_parameters_md_is_the_estimate() {
    let (_, est) = amc();
    assert!(
        read("docs/parameters.md") == parameters_markdown(&est, DESCRIPTION),
        "docs/parameters.md differs from the estimate: {REGENERATE}"
    );
}

#[test]
fn docs_coefficients_md_is_the_generated_report() {
    let (d, est) = amc();
    assert!(
        read("docs/coefficients.md") == report(&d, &est, DESCRIPTION).unwrap(),
        "docs/coefficients.md is stale: regenerate with `cargo run --release --bin rov -- \
         sensitivity resources/amc_rov_iv.toml --out docs/coefficients.md`"
    );
}

#[test]
fn the_written_parameter_file_reads_back_exactly() {
    let (_, est) = amc();
    let text = est.parameter_file(DESCRIPTION);
    let values = amc_rov_iv::parameter_file::parse(&text, "estimate").unwrap();
    assert_eq!(values.len(), est.coefficients.len());
    for (param, value) in values {
        assert_eq!(
            value.to_bits(),
            est.get(param).unwrap().to_bits(),
            "{}",
            param.name()
        );
    }
}

/// Prolate spheroid of semi-axes `a > b = c`: Lamb's closed forms
/// (Lamb, Hydrodynamics §373) with eccentricity `e = √(1 − b²/a²)`.
fn prolate(a_over_b: f64) -> (f64, f64, f64) {
    let e = (1.0 - 1.0 / (a_over_b * a_over_b)).sqrt();
    let l = ((1.0 + e) / (1.0 - e)).ln();
    let alpha = 2.0 * (1.0 - e * e) / e.powi(3) * (0.5 * l - e);
    let beta = 1.0 / (e * e) - (1.0 - e * e) / (2.0 * e.powi(3)) * l;
    let k_rot = e.powi(4) * (beta - alpha)
        / ((2.0 - e * e) * (2.0 * e * e - (2.0 - e * e) * (beta - alpha)));
    (alpha, beta, k_rot)
}

#[test]
fn lamb_coefficients_match_the_closed_forms() {
    // Sphere: 1/2 in every direction, no rotational added inertia.
    let [a0, b0, c0] = lamb_integrals(1.0, 1.0, 1.0);
    for x in [a0, b0, c0] {
        assert!((x - 2.0 / 3.0).abs() < 1e-12);
        assert!((lamb_translational_coefficient(x) - 0.5).abs() < 1e-12);
    }
    assert_eq!(lamb_rotational_coefficient(1.0, 1.0, b0, c0), 0.0);
    for ratio in [1.5, 2.0, 5.0, 10.0] {
        let (alpha, beta, k_rot) = prolate(ratio);
        let [a0, b0, c0] = lamb_integrals(ratio, 1.0, 1.0);
        assert!((a0 - alpha).abs() < 1e-12, "{ratio}: alpha {a0} vs {alpha}");
        assert!((b0 - beta).abs() < 1e-12 && (c0 - beta).abs() < 1e-12);
        assert!((a0 + b0 + c0 - 2.0).abs() < 1e-12);
        // Rotation about y, normal to the long axis: k' times the inertia of
        // the displaced water, (a² + c²)/5 per unit ρV.
        let inertia = (ratio * ratio + 1.0) / 5.0;
        let got = lamb_rotational_coefficient(ratio, 1.0, a0, c0) / inertia;
        assert!((got - k_rot).abs() < 1e-10, "{ratio}: k' {got} vs {k_rot}");
    }
    // L/D = 2: k₁ = 0.2100, k₂ = 0.7042, k' = 0.2394 (Lamb's table).
    let [a0, b0, _] = lamb_integrals(2.0, 1.0, 1.0);
    assert!((lamb_translational_coefficient(a0) - 0.2100).abs() < 1e-4);
    assert!((lamb_translational_coefficient(b0) - 0.7042).abs() < 1e-4);
}

/// A vehicle whose every number is known by hand: a sealed solid sphere of
/// radius 0.1 m (an ellipsoid of equal axes) with a small dense box 0.2 m
/// below it, and three thrusters.
const HAND: &str = r#"
name = "hand"
[water]
density = 1000.0
kinematic_viscosity = 1.0e-6
[hydrodynamics]
reynolds_speed = 0.5
linearisation_speed = 0.2
[[ellipsoid]]
name = "sphere"
size = [0.2, 0.2, 0.2]
centre = [0.0, 0.0, 0.0]
density = 500.0
cd = [0.5, 0.5, 0.5]
[[box]]
name = "weight"
size = [0.01, 0.01, 0.01]
centre = [0.0, 0.0, 0.2]
mass = 1.0
cd = [1.0, 1.0, 1.0]
[[thruster]]
name = "a"
position = [-0.1, -0.1, "G"]
direction = [2.0, 0.0, 0.0]
k_fwd = 0.5
k_rev = 0.3
u_max = 12.0
tau = 0.1
[[thruster]]
name = "b"
position = [-0.1, 0.1, "G"]
direction = [1.0, 0.0, 0.0]
k_fwd = 0.5
k_rev = 0.3
u_max = 12.0
tau = 0.1
[[thruster]]
name = "c"
position = ["G", 0.0, 0.0]
direction = [0.0, 0.0, 1.0]
k_fwd = 0.5
k_rev = 0.3
u_max = 12.0
tau = 0.1
"#;

#[test]
fn a_hand_computable_vehicle() {
    let d = VehicleDescription::parse(HAND, "hand").unwrap();
    let e = estimate(&d).unwrap();
    let rho = 1000.0;
    let r: f64 = 0.1;
    let v_sphere = 4.0 / 3.0 * PI * r.powi(3);
    let v_box = 1e-6;
    let m_sphere = 500.0 * v_sphere;
    let mass = m_sphere + 1.0;
    let z_g = 0.2 / mass; // G below the sphere's centre
    let close = |param: Param, want: f64| {
        let got = e.get(param).unwrap();
        assert!(
            (got - want).abs() <= 1e-9 * want.abs().max(1e-6),
            "{}: {got} vs {want}",
            param.name()
        );
    };
    close(Param::m, mass);
    close(Param::volume, v_sphere + v_box);
    close(Param::z_g, 0.0);
    close(Param::z_b, (0.2 * v_box) / (v_sphere + v_box) - z_g);
    // Parallel axis: sphere 2/5 m r² plus m z_g², box own + 1 kg (0.2 − z_g)².
    let own_box = box_inertia(1.0, [0.01; 3])[0];
    let i_x = 0.4 * m_sphere * r * r + m_sphere * z_g * z_g + own_box + (0.2 - z_g).powi(2);
    close(Param::I_x, i_x);
    close(Param::I_z, 0.4 * m_sphere * r * r + own_box);
    // Sphere added mass ρV/2; the box by DNV Table D-1 square, Ca = 1.51 on
    // ρ π a² L with a = 5 mm, L = 10 mm.
    let box_added = 1.51 * rho * PI * 0.005f64.powi(2) * 0.01;
    close(Param::X_udot, -(0.5 * rho * v_sphere + box_added));
    // Quadratic drag ½ ρ Cd A; linear = the same at U_lin = 0.2 m/s.
    let x_uu = -0.5 * rho * (0.5 * PI * r * r + 1.0 * 1e-4);
    close(Param::X_uu, x_uu);
    close(Param::X_u, 0.2 * x_uu);
    // Thrusters: relative to G, directions normalised.
    close(Param::t1_x, -0.1);
    close(Param::t1_z, 0.0);
    close(Param::t1_dx, 1.0);
    close(Param::t3_z, -z_g);
}

#[test]
fn linear_damping_is_the_quadratic_drag_linearised_at_u_lin() {
    let (d, est) = amc();
    let u_lin = d.hydrodynamics.linearisation_speed;
    for (lin, quad) in [
        (Param::X_u, Param::X_uu),
        (Param::Y_v, Param::Y_vv),
        (Param::Z_w, Param::Z_ww),
    ] {
        let ratio = est.get(lin).unwrap() / est.get(quad).unwrap();
        assert!((ratio - u_lin).abs() < 1e-12, "{}: {ratio}", lin.name());
    }
}

/// The estimate of the AMC ROV-IV with another linearisation speed.
fn margins_at(u_lin: f64) -> StabilityMargins {
    let (mut d, _) = amc();
    d.hydrodynamics.linearisation_speed = u_lin;
    StabilityMargins::of(&estimate(&d).unwrap().parameters())
}

#[test]
fn linearising_at_0_25_m_s_makes_the_vehicle_directionally_stable_and_0_1_m_s_does_not() {
    let stable = margins_at(0.25);
    assert!(
        stable.yaw_damping > 1.5 * stable.yaw_munk,
        "U_lin 0.25: Y_v N_r {} vs Munk {}",
        stable.yaw_damping,
        stable.yaw_munk
    );
    assert!(stable.pitch_restoring > 1.5 * stable.pitch_munk);
    let low = margins_at(0.1);
    assert!(
        low.yaw_damping < low.yaw_munk,
        "U_lin 0.1: Y_v N_r {} vs Munk {}",
        low.yaw_damping,
        low.yaw_munk
    );
}

#[test]
fn descriptions_that_make_no_sense_are_refused_naming_the_problem() {
    let bad = HAND.replace("density = 500.0", "density = 500.0\nmystery = 1");
    let err = VehicleDescription::parse(&bad, "hand")
        .unwrap_err()
        .to_string();
    assert!(err.contains("mystery"), "{err}");
    let bad = HAND.replace("mass = 1.0", "mass = -1.0");
    let err = VehicleDescription::parse(&bad, "hand")
        .unwrap_err()
        .to_string();
    assert!(err.contains("weight") && err.contains("mass"), "{err}");
    let two = HAND.rsplit_once("[[thruster]]").unwrap().0;
    let err = VehicleDescription::parse(two, "hand")
        .unwrap_err()
        .to_string();
    assert!(err.contains("three thrusters"), "{err}");
    // A measured mass the components do not reach: a component is missing.
    let measured = HAND.replace("[hydrodynamics]", "[measured]\nmass = 3.0\n[hydrodynamics]");
    let d = VehicleDescription::parse(&measured, "hand").unwrap();
    let err = estimate(&d).unwrap_err().to_string();
    assert!(err.contains("measured") && err.contains("missing"), "{err}");
}

#[test]
fn the_other_vehicle_of_the_python_test_is_a_valid_different_stable_vehicle() {
    let d =
        VehicleDescription::load(Path::new(&root().join("tests/data/other_vehicle.toml"))).unwrap();
    let other = estimate(&d).unwrap().parameters();
    let (_, amc) = amc();
    let amc = amc.parameters();
    assert!(amc_rov_iv::physics::vehicle::Vehicle::new(&other).is_ok());
    assert!(other.m > 2.0 * amc.m && other.X_uu < amc.X_uu && other.Z_ww < 1.5 * amc.Z_ww);
    // Neutral (its steady speeds are analytic) and directionally stable.
    assert!(((other.m - other.rho * other.volume) / other.m).abs() < 1e-8);
    let margins = StabilityMargins::of(&other);
    assert!(margins.yaw_damping > 1.5 * margins.yaw_munk);
    assert!(margins.pitch_restoring > 1.5 * margins.pitch_munk);
}

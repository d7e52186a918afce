//! The plant's force ports and extra outputs (issue 13, part 1): external
//! forces in NED at an attachment point and in the body frame about CO, the
//! body accelerations, the NED velocity of CO, and the attachment point's
//! NED position and velocity.
//!
//! Through the exported C functions in-process (the importer's code path).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

mod common;

use common::{output_vrs, vr, Slave};

/// Variable names and values.
type Values = Vec<(&'static str, f64)>;

/// Manoeuvres whose outputs were hashed with the plant before the ports were
/// added (commit f629e65): each is (start values, input values, steps of
/// 0.05 s). The general vehicle has CO away from G and B, products of
/// inertia, tilted and lag-free thrusters, and a 3-D current.
fn manoeuvres() -> Vec<(Values, Values, usize)> {
    let general = vec![
        ("x_g", 0.02),
        ("y_g", -0.01),
        ("z_g", 0.03),
        ("x_b", -0.01),
        ("y_b", 0.015),
        ("z_b", -0.03),
        ("I_xy", 0.004),
        ("I_xz", -0.006),
        ("I_yz", 0.003),
        ("t1_dx", 0.96),
        ("t1_dz", 0.28),
        ("t2_tau", 0.0),
        ("t3_dx", 0.28),
        ("t3_dz", 0.96),
        ("phi", 0.1),
        ("theta", -0.2),
        ("psi", 2.0),
        ("u", 0.1),
        ("r", 0.05),
    ];
    vec![
        (vec![], vec![("u1", 12.0), ("u2", 12.0)], 1200),
        (
            vec![],
            vec![("u1", 10.0), ("u2", -6.0), ("u3", 8.0), ("current_n", 0.2)],
            1200,
        ),
        (
            general,
            vec![
                ("u1", 9.0),
                ("u2", 11.0),
                ("u3", -7.0),
                ("current_n", 0.15),
                ("current_e", -0.1),
                ("current_d", 0.05),
            ],
            1200,
        ),
    ]
}

/// CRC-32 of the bits of every output at every step of a manoeuvre.
fn trajectory_hash(
    starts: &[(&'static str, f64)],
    inputs: &[(&'static str, f64)],
    steps: usize,
    extra: &[(&'static str, f64)],
) -> u32 {
    let starts: Vec<(u32, f64)> = starts.iter().map(|&(n, v)| (vr(n), v)).collect();
    let mut s = Slave::new("ports", &starts);
    for &(n, v) in inputs.iter().chain(extra) {
        s.set(&[vr(n)], &[v]);
    }
    let outs = output_vrs();
    let mut values = vec![0.0; outs.len()];
    let mut crc = crc32fast::Hasher::new();
    for _ in 0..steps {
        s.step(0.05);
        s.get(&outs, &mut values);
        for v in &values {
            crc.update(&v.to_bits().to_le_bytes());
        }
    }
    crc.finalize()
}

/// The hashes the plant of commit f629e65 (before the ports) gave for
/// [`manoeuvres`], measured with this very function on that commit.
const BEFORE_THE_PORTS: [u32; 3] = [826674641, 1144848891, 97317522];

#[test]
fn zero_external_inputs_reproduce_the_trajectories_from_before_the_ports_bit_for_bit() {
    let hashes: Vec<u32> = manoeuvres()
        .iter()
        .map(|(s, i, n)| trajectory_hash(s, i, *n, &[]))
        .collect();
    assert_eq!(hashes, BEFORE_THE_PORTS);
}

fn start(name: &str) -> f64 {
    let p = amc_rov_iv::variables::Parameters::default();
    amc_rov_iv::variables::Param::ALL
        .iter()
        .find(|v| v.name() == name)
        .map(|&v| p.get(v))
        .unwrap()
}

fn get(s: &Slave, name: &str) -> f64 {
    let mut v = [0.0];
    s.get(&[vr(name)], &mut v);
    v[0]
}

/// Runs `s` for `seconds` in steps of 0.05 s.
fn run(s: &mut Slave, seconds: f64) {
    for _ in 0..(seconds / 0.05).round() as usize {
        s.step(0.05);
    }
}

/// Neutral buoyancy: ρ g ∇ = m g (to round-off).
fn neutral() -> (&'static str, f64) {
    ("volume", start("m") / start("rho"))
}

/// The root u > 0 of F + X_u u + X_uu u|u| = 0 (thrust-free surge against
/// linear and quadratic damping), by the quadratic formula.
fn analytic_surge_speed(force: f64) -> f64 {
    let (a, b) = (-start("X_uu"), -start("X_u"));
    (-b + (b * b + 4.0 * a * force).sqrt()) / (2.0 * a)
}

#[test]
fn a_constant_external_force_gives_the_analytic_steady_speed_through_either_port() {
    let force = 1.5;
    let want = analytic_surge_speed(force);
    // The NED port on a vehicle heading north, the NED port on a vehicle
    // heading east (the force is rotated into the body frame), the body port.
    for (psi, input) in [
        (0.0, "F_ext_n"),
        (std::f64::consts::FRAC_PI_2, "F_ext_e"),
        (1.0, "X_ext"),
    ] {
        let mut s = Slave::new(
            "steady",
            &[(vr(neutral().0), neutral().1), (vr("psi"), psi)],
        );
        s.set(&[vr(input)], &[force]);
        run(&mut s, 300.0);
        let u = get(&s, "u");
        assert!(
            (u - want).abs() < 1e-9 * want,
            "{input}: u = {u}, analytic {want}"
        );
        for other in ["v", "w", "p", "q", "r", "phi", "theta"] {
            assert!(
                get(&s, other).abs() < 1e-9,
                "{input}: {other} = {}",
                get(&s, other)
            );
        }
        assert!((get(&s, "psi") - psi).abs() < 1e-9, "{input}: heading kept");
        assert!(
            get(&s, "u_dot").abs() < 1e-9,
            "{input}: u_dot at the steady state"
        );
        // The NED velocity of CO is the surge speed along the heading.
        let (vn, ve) = (get(&s, "x_dot"), get(&s, "y_dot"));
        assert!((vn - want * psi.cos()).abs() < 1e-9 && (ve - want * psi.sin()).abs() < 1e-9);
    }
}

/// Restoring pitch moment coefficient `z_g W − z_b B` (Fossen's g(η), fifth
/// row, with x_g = x_b = 0: g₅ = (z_g W − z_b B) sin θ).
fn pitch_stiffness(volume: f64) -> f64 {
    let (m, g, rho) = (start("m"), start("g"), start("rho"));
    start("z_g") * m * g - start("z_b") * rho * g * volume
}

#[test]
fn an_upward_pull_at_the_bow_trims_the_vehicle_to_the_analytic_pitch() {
    // The default vehicle is heavy (W > B). A NED force F_d = B − W < 0 (up)
    // at att_x = a ahead of CO cancels the net weight, so the vehicle can
    // come to rest; in body axes f = F (−sin θ, 0, cos θ) and its moment
    // about CO is (r × f)_y = −a F cos θ, which the restoring moment
    // (z_g W − z_b B) sin θ balances: tan θ = −a F / (z_g W − z_b B).
    let a = 0.3;
    let volume = start("volume");
    let (w, b) = (start("m") * start("g"), start("rho") * start("g") * volume);
    let force = b - w;
    let want = (-a * force / pitch_stiffness(volume)).atan();
    assert!(want > 0.01, "the bow is pulled up: {want}");
    let mut s = Slave::new("trim", &[(vr("att_x"), a)]);
    s.set(&[vr("F_ext_d")], &[force]);
    run(&mut s, 400.0);
    let theta = get(&s, "theta");
    assert!((theta - want).abs() < 1e-9, "θ = {theta}, analytic {want}");
    for still in ["u", "v", "w", "p", "q", "r", "phi", "psi"] {
        assert!(get(&s, still).abs() < 1e-9, "{still} = {}", get(&s, still));
    }
    // The attachment point: p + R r_att with R e_x = (cos θ, 0, −sin θ).
    let (x, z) = (get(&s, "x"), get(&s, "z"));
    assert!((get(&s, "att_n") - (x + a * theta.cos())).abs() < 1e-12);
    assert!(get(&s, "att_e").abs() < 1e-9);
    assert!((get(&s, "att_d") - (z - a * theta.sin())).abs() < 1e-12);
}

#[test]
fn a_body_pitch_moment_trims_a_neutral_vehicle_to_the_analytic_pitch() {
    // Neutral buoyancy: the restoring pitch moment is W (z_g − z_b) sin θ.
    let (name, volume) = neutral();
    let moment = 0.4;
    let want = (moment / pitch_stiffness(volume)).asin();
    let mut s = Slave::new("moment", &[(vr(name), volume)]);
    s.set(&[vr("M_ext")], &[moment]);
    run(&mut s, 400.0);
    let theta = get(&s, "theta");
    assert!((theta - want).abs() < 1e-9, "θ = {theta}, analytic {want}");
}

#[test]
fn a_ned_force_at_a_point_equals_its_body_force_and_moment_about_co() {
    // At an attitude with all three angles non-zero, the accelerations
    // produced by f_n at r through the NED port equal those of the body
    // port given [Rᵀ f_n; r × Rᵀ f_n] computed here from the Euler angles.
    let (phi, theta, psi): (f64, f64, f64) = (0.3, -0.2, 2.1);
    let r = [0.2, -0.1, 0.15];
    let f_n = [1.0, -2.0, 0.5];
    let (cf, sf, ct, st, cp, sp) = (
        phi.cos(),
        phi.sin(),
        theta.cos(),
        theta.sin(),
        psi.cos(),
        psi.sin(),
    );
    // R = Rz(ψ) Ry(θ) Rx(φ) (Fossen eq. 2.18), rows.
    let rot = [
        [cp * ct, -sp * cf + cp * st * sf, sp * sf + cp * cf * st],
        [sp * ct, cp * cf + sf * st * sp, -cp * sf + st * sp * cf],
        [-st, ct * sf, ct * cf],
    ];
    let f_b: Vec<f64> = (0..3)
        .map(|j| (0..3).map(|i| rot[i][j] * f_n[i]).sum())
        .collect();
    let m_b = [
        r[1] * f_b[2] - r[2] * f_b[1],
        r[2] * f_b[0] - r[0] * f_b[2],
        r[0] * f_b[1] - r[1] * f_b[0],
    ];
    let starts = [
        (vr("phi"), phi),
        (vr("theta"), theta),
        (vr("psi"), psi),
        (vr("u"), 0.2),
        (vr("q"), 0.1),
        (vr("att_x"), r[0]),
        (vr("att_y"), r[1]),
        (vr("att_z"), r[2]),
    ];
    let accelerations = ["u_dot", "v_dot", "w_dot", "p_dot", "q_dot", "r_dot"];
    let ned = Slave::new("ned", &starts);
    ned.set(&["F_ext_n", "F_ext_e", "F_ext_d"].map(vr), &f_n);
    let body = Slave::new("body", &starts);
    body.set(
        &["X_ext", "Y_ext", "Z_ext", "K_ext", "M_ext", "N_ext"].map(vr),
        &[f_b[0], f_b[1], f_b[2], m_b[0], m_b[1], m_b[2]],
    );
    let none = Slave::new("none", &starts);
    for a in accelerations {
        let (x, y, z) = (get(&ned, a), get(&body, a), get(&none, a));
        assert!((x - y).abs() < 1e-13, "{a}: NED port {x}, body port {y}");
        assert!(
            (x - z).abs() > 1e-3,
            "{a}: the force changes it ({x} vs {z})"
        );
    }
}

#[test]
fn the_accelerations_are_the_time_derivatives_of_the_velocities() {
    // Central differences of u … r over ±h around t = 3 s of a manoeuvre
    // with every input non-zero: error O(h²) ≈ 1e-8 at h = 1 ms.
    let h = 1e-3;
    let starts = [(vr("att_x"), 0.2), (vr("att_z"), 0.1)];
    let inputs = [
        ("u1", 10.0),
        ("u2", 4.0),
        ("u3", -6.0),
        ("current_n", 0.1),
        ("current_e", -0.2),
        ("F_ext_n", 0.8),
        ("F_ext_e", -0.5),
        ("F_ext_d", 0.3),
        ("Y_ext", 0.2),
        ("N_ext", -0.05),
    ];
    let velocities = ["u", "v", "w", "p", "q", "r"];
    let mut s = Slave::new("derivative", &starts);
    for (n, v) in inputs {
        s.set(&[vr(n)], &[v]);
    }
    for _ in 0..2999 {
        s.step(h);
    }
    let read = |s: &Slave, names: &[&str]| names.iter().map(|n| get(s, n)).collect::<Vec<f64>>();
    let positions = ["x", "y", "z", "att_n", "att_e", "att_d"];
    let (v_before, p_before) = (read(&s, &velocities), read(&s, &positions));
    s.step(h);
    let rates = read(&s, &["u_dot", "v_dot", "w_dot", "p_dot", "q_dot", "r_dot"]);
    let ned_rates = read(
        &s,
        &["x_dot", "y_dot", "z_dot", "att_vn", "att_ve", "att_vd"],
    );
    s.step(h);
    let (v_after, p_after) = (read(&s, &velocities), read(&s, &positions));
    for k in 0..6 {
        let fd = (v_after[k] - v_before[k]) / (2.0 * h);
        assert!(
            (fd - rates[k]).abs() < 1e-6,
            "d{}/dt: output {}, central difference {fd}",
            velocities[k],
            rates[k]
        );
        assert!(rates[k].abs() > 1e-4, "{} is still changing", velocities[k]);
        let fd = (p_after[k] - p_before[k]) / (2.0 * h);
        assert!(
            (fd - ned_rates[k]).abs() < 1e-6,
            "d{}/dt: output {}, central difference {fd}",
            positions[k],
            ned_rates[k]
        );
    }
}

#[test]
fn the_two_ports_superpose() {
    // ν̇ is affine in the external generalized force (M ν̇ = τ_ext + the rest), so
    // with every one of the nine inputs non-zero the accelerations are those of
    // the NED force alone plus those of the body force alone minus those of
    // neither, to round-off.
    let starts = [
        (vr("phi"), 0.2),
        (vr("theta"), 0.1),
        (vr("psi"), -1.3),
        (vr("v"), 0.1),
        (vr("r"), -0.2),
        (vr("att_x"), -0.2),
        (vr("att_z"), 0.05),
    ];
    let ned = (["F_ext_n", "F_ext_e", "F_ext_d"].map(vr), [0.7, -0.4, 0.3]);
    let body = (
        ["X_ext", "Y_ext", "Z_ext", "K_ext", "M_ext", "N_ext"].map(vr),
        [0.5, 0.2, -0.6, 0.03, -0.02, 0.04],
    );
    let accelerations = ["u_dot", "v_dot", "w_dot", "p_dot", "q_dot", "r_dot"];
    let none = Slave::new("none", &starts);
    let only_ned = Slave::new("ned", &starts);
    only_ned.set(&ned.0, &ned.1);
    let only_body = Slave::new("body", &starts);
    only_body.set(&body.0, &body.1);
    let both = Slave::new("both", &starts);
    both.set(&ned.0, &ned.1);
    both.set(&body.0, &body.1);
    for a in accelerations {
        let want = get(&only_ned, a) + get(&only_body, a) - get(&none, a);
        let got = get(&both, a);
        assert!(
            (got - want).abs() < 1e-13,
            "{a}: both ports {got}, superposed {want}"
        );
        assert!((got - get(&none, a)).abs() > 1e-3, "{a}: the forces act");
    }
}

//! FMI 2.0 Model Exchange and directional derivatives through the built
//! library, as an importer calls them (`libloading`, C signatures of
//! `tests/loader`).
//!
//! The physics is checked as physics: the Euler start values give the
//! quaternion of Fossen eq. 2.93 (computed here independently, as a product
//! of three rotations); scaling the quaternion changes no output and no force;
//! the derivatives of the thrust lag are the first-order law; the declared
//! `ModelStructure` dependencies are exactly the non-zero pattern of the
//! Jacobian; the directional derivatives equal central finite differences of
//! `fmi2GetDerivatives` and `fmi2GetReal`.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

mod loader;

use loader::*;
use std::collections::BTreeSet;
use std::ffi::c_int;

/// The continuous states, in the order of the Model Exchange state vector.
const STATES: [&str; 16] = [
    "x", "y", "z", "quat_w", "quat_x", "quat_y", "quat_z", "u", "v", "w", "p", "q", "r", "T1_lag",
    "T2_lag", "T3_lag",
];
const ALL_INPUTS: [&str; 15] = [
    "u1",
    "u2",
    "u3",
    "current_n",
    "current_e",
    "current_d",
    "F_ext_n",
    "F_ext_e",
    "F_ext_d",
    "X_ext",
    "Y_ext",
    "Z_ext",
    "K_ext",
    "M_ext",
    "N_ext",
];
/// The calculated outputs: accelerations, NED velocity, attachment point.
const SIGNALS: [&str; 15] = [
    "u_dot", "v_dot", "w_dot", "p_dot", "q_dot", "r_dot", "x_dot", "y_dot", "z_dot", "att_n",
    "att_e", "att_d", "att_vn", "att_ve", "att_vd",
];

/// Every output: the states' (OUTPUTS), then the calculated ones.
fn all_outputs() -> Vec<&'static str> {
    OUTPUTS.iter().chain(SIGNALS.iter()).copied().collect()
}

fn derivative_names() -> Vec<String> {
    STATES.iter().map(|s| format!("der({s})")).collect()
}

/// `(unknown index, dependency indices)` of one `ModelStructure` section.
fn structure(section: &str) -> Vec<(usize, BTreeSet<usize>)> {
    let xml = model_description();
    let start = xml
        .find(&format!("<{section}>"))
        .unwrap_or_else(|| panic!("no <{section}>"));
    let end = start + xml[start..].find(&format!("</{section}>")).unwrap();
    xml[start..end]
        .split("<Unknown ")
        .skip(1)
        .map(|u| {
            let attr = |k: &str| {
                u.find(&format!("{k}=\"")).map(|i| {
                    let rest = &u[i + k.len() + 2..];
                    rest[..rest.find('"').unwrap()].to_string()
                })
            };
            let index: usize = attr("index").unwrap().parse().unwrap();
            let deps = attr("dependencies")
                .map(|d| d.split_whitespace().map(|t| t.parse().unwrap()).collect())
                .unwrap_or_default();
            (index, deps)
        })
        .collect()
}

/// The name of the variable with 1-based index `i`.
fn name_at(i: usize) -> &'static str {
    &variables()[i - 1].name
}

/// A deterministic generator of uniform numbers in [lo, hi).
struct Rng(u64);

impl Rng {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        lo + (hi - lo) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
    }
}

/// A vehicle with nothing symmetric: CO away from G and from B, all products
/// of inertia, tilted thrusters, an attachment point away from CO, and a
/// choice of thrust lags.
fn general_vehicle(taus: [f64; 3]) -> Vec<(&'static str, f64)> {
    vec![
        ("x_g", 0.012),
        ("y_g", -0.007),
        ("z_g", 0.021),
        ("x_b", -0.004),
        ("y_b", 0.003),
        ("z_b", -0.015),
        ("I_xy", 0.0031),
        ("I_xz", -0.0047),
        ("I_yz", 0.0022),
        ("volume", start("volume") * 1.01),
        ("t1_dy", 0.1),
        ("t1_dz", 0.05),
        ("t2_dz", -0.08),
        ("t3_dx", 0.07),
        ("t3_dy", -0.04),
        ("att_x", 0.15),
        ("att_y", -0.05),
        ("att_z", 0.1),
        ("t1_tau", taus[0]),
        ("t2_tau", taus[1]),
        ("t3_tau", taus[2]),
    ]
}

/// A Model Exchange instance of `vehicle`, initialized and in
/// Continuous-Time Mode.
fn me_instance(name: &str, vehicle: &[(&str, f64)]) -> Fmu {
    let fmu = Fmu::model_exchange(name);
    for &(n, v) in vehicle {
        assert_eq!(fmu.set_named(n, v), OK, "{n} = {v}");
    }
    assert_eq!(fmu.setup(0.0, None), OK);
    assert_eq!(fmu.enter(), OK);
    // Tilted thruster directions are normalized with a warning.
    let status = fmu.exit();
    assert!(
        status == OK || status == WARNING,
        "{:#?}",
        fmu.importer.entries()
    );
    fmu.to_continuous_time();
    fmu
}

/// A random state (quaternion of norm 0.8 … 1.25, velocities away from
/// zero so `|ν_r|` has no kink nearby) and random inputs inside the voltage
/// limits, away from 0 (where the thrust gain switches).
fn randomize(fmu: &Fmu, rng: &mut Rng) {
    let mut x: Vec<f64> = (0..16).map(|_| rng.uniform(-1.0, 1.0)).collect();
    let scale = rng.uniform(0.8, 1.25);
    let norm = x[3..7].iter().map(|v| v * v).sum::<f64>().sqrt();
    for q in &mut x[3..7] {
        *q *= scale / norm;
    }
    for (i, v) in x[7..13].iter_mut().enumerate() {
        let magnitude = if i < 3 { 0.4 } else { 0.6 };
        *v = v.signum() * rng.uniform(0.1, magnitude);
    }
    for t in &mut x[13..16] {
        *t *= 4.0;
    }
    assert_eq!(fmu.set_states(&x), OK);
    let mut inputs = Vec::new();
    for _ in 0..3 {
        let sign = if rng.uniform(0.0, 1.0) < 0.5 {
            -1.0
        } else {
            1.0
        };
        inputs.push(sign * rng.uniform(1.0, 11.0));
    }
    // |ν_r| = |ν − Rᵀv_c| stays above 0.1 − 0.052 per component.
    for _ in 0..3 {
        inputs.push(rng.uniform(-0.03, 0.03));
    }
    // External NED force, body force and body moment.
    for bound in [2.0, 2.0, 2.0, 1.0, 1.0, 1.0, 0.2, 0.2, 0.2] {
        inputs.push(rng.uniform(-bound, bound));
    }
    assert_eq!(fmu.set(&vrs(&ALL_INPUTS), &inputs), OK);
}

/// Column `known` of the Jacobian of all unknowns (derivatives, outputs).
fn jacobian_column(fmu: &Fmu, unknowns: &[u32], known: u32) -> Vec<f64> {
    let (status, column) = fmu.directional(unknowns, &[known], &[1.0]);
    assert_eq!(status, OK, "{:#?}", fmu.importer.entries());
    column
}

fn all_unknowns() -> (Vec<&'static str>, Vec<u32>) {
    let ders = derivative_names();
    let names: Vec<&'static str> = all_outputs()
        .into_iter()
        .chain(ders.iter().map(|d| var(d).name.as_str()))
        .collect();
    let refs = names.iter().map(|n| vr(n)).collect();
    (names, refs)
}

fn all_knowns() -> Vec<&'static str> {
    STATES.iter().chain(ALL_INPUTS.iter()).copied().collect()
}

#[test]
fn the_state_vector_is_declared_in_the_order_of_its_derivatives() {
    let vars = variables();
    let xml = model_description();
    for (k, state) in STATES.iter().enumerate() {
        let der = format!("der({state})");
        let chunk_start = xml.find(&format!("name=\"{der}\"")).unwrap();
        let chunk = &xml[chunk_start..chunk_start + xml[chunk_start..].find("</Scalar").unwrap()];
        let index: usize = chunk
            .split("derivative=\"")
            .nth(1)
            .and_then(|r| r.split('"').next())
            .unwrap()
            .parse()
            .unwrap();
        assert_eq!(
            vars[index - 1].name,
            *state,
            "der({state}) names another state"
        );
        // The Derivatives section lists them in this order.
        let (idx, _) = &structure("Derivatives")[k];
        assert_eq!(name_at(*idx), der);
    }
    assert_eq!(
        structure("Derivatives").len(),
        16,
        "numberOfContinuousStates"
    );
}

/// The quaternion of Zyx Euler angles as the product q_z(ψ) ⊗ q_y(θ) ⊗ q_x(φ)
/// of three principal rotations (Hamilton product, scalar first).
fn quaternion_of(phi: f64, theta: f64, psi: f64) -> [f64; 4] {
    let mul = |a: [f64; 4], b: [f64; 4]| {
        [
            a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
            a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
            a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
            a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0],
        ]
    };
    let axis = |angle: f64, k: usize| {
        let mut q = [(angle / 2.0).cos(), 0.0, 0.0, 0.0];
        q[k] = (angle / 2.0).sin();
        q
    };
    mul(mul(axis(psi, 3), axis(theta, 2)), axis(phi, 1))
}

#[test]
fn euler_start_values_define_the_quaternion_states() {
    let (phi, theta, psi) = (0.3, -0.2, 2.5);
    let fmu = Fmu::model_exchange("euler start");
    for (n, v) in [("phi", phi), ("theta", theta), ("psi", psi), ("T1", 1.5)] {
        assert_eq!(fmu.set_named(n, v), OK);
    }
    assert_eq!(fmu.setup(0.0, None), OK);
    assert_eq!(fmu.enter(), OK);
    // In initialization mode the calculated states are already what the
    // start values give.
    let (status, early) = fmu.read_array(api().get_continuous_states, 16);
    assert_eq!(status, OK);
    assert_eq!(fmu.exit(), OK);
    let (status, x) = fmu.read_array(api().get_continuous_states, 16);
    assert_eq!(status, OK);
    assert_eq!(early, x);
    let q = quaternion_of(phi, theta, psi);
    for k in 0..4 {
        assert!(
            (x[3 + k] - q[k]).abs() < 1e-15,
            "quaternion {k}: {} vs {}",
            x[3 + k],
            q[k]
        );
    }
    assert_eq!(x[13], 1.5, "T1_lag starts at T1's start value");
    let (_, angles) = fmu.get(&vrs(&["phi", "theta", "psi"]));
    for (got, want) in angles.iter().zip([phi, theta, psi]) {
        assert!((got - want).abs() < 1e-15, "{got} vs {want}");
    }
    let (_, locals) = fmu.get(&vrs(&["quat_w", "quat_x", "quat_y", "quat_z"]));
    assert_eq!(locals, x[3..7].to_vec());
}

#[test]
fn the_quaternion_norm_changes_no_output_and_no_force() {
    let fmu = me_instance("norm", &general_vehicle([0.2, 0.0, 0.5]));
    let mut rng = Rng(7);
    randomize(&fmu, &mut rng);
    let (_, x) = fmu.read_array(api().get_continuous_states, 16);
    let (_, dx) = fmu.read_array(api().get_derivatives, 16);
    let (_, y) = fmu.get(&vrs(&all_outputs()));
    let norm = x[3..7].iter().map(|v| v * v).sum::<f64>().sqrt();
    let scale = 1.7;
    let mut scaled = x.clone();
    for q in &mut scaled[3..7] {
        *q *= scale;
    }
    assert_eq!(fmu.set_states(&scaled), OK);
    let (_, dx2) = fmu.read_array(api().get_derivatives, 16);
    let (_, y2) = fmu.get(&vrs(&all_outputs()));
    for (k, (a, b)) in y.iter().zip(&y2).enumerate() {
        assert!(
            (a - b).abs() <= 1e-14 * a.abs().max(1.0),
            "output {}: {a} vs {b}",
            all_outputs()[k]
        );
    }
    for k in (0..3).chain(7..16) {
        assert!(
            (dx[k] - dx2[k]).abs() <= 1e-13 * dx[k].abs().max(1.0),
            "der({}): {} vs {}",
            STATES[k],
            dx[k],
            dx2[k]
        );
    }
    // q̇ = ½Q(q̂)ω + λ(1 − |q|²)q: the first part is the same for q and 1.7 q,
    // and orthogonal to q; the second is the norm restoring term (λ = 1/s).
    let restoring = |q: &[f64], n2: f64| -> Vec<f64> { q.iter().map(|v| (1.0 - n2) * v).collect() };
    let n2 = norm * norm;
    let r1 = restoring(&x[3..7], n2);
    let r2 = restoring(&scaled[3..7], n2 * scale * scale);
    let kinematic: Vec<f64> = (0..4).map(|k| dx[3 + k] - r1[k]).collect();
    let along: f64 = kinematic.iter().zip(&x[3..7]).map(|(a, b)| a * b).sum();
    assert!(
        along.abs() < 1e-15,
        "the kinematic rate has a radial part {along}"
    );
    for k in 0..4 {
        let want = kinematic[k] + r2[k];
        assert!(
            (dx2[3 + k] - want).abs() < 1e-14,
            "der(quat) {k}: {} vs {want}",
            dx2[3 + k]
        );
    }
}

#[test]
fn inputs_and_lag_states_act_through_the_first_order_law() {
    let fmu = me_instance("lag", &[]);
    let k_fwd = start("t1_k_fwd");
    let tau = start("t1_tau");
    let k_rev = start("t2_k_rev");
    let tau2 = start("t2_tau");
    // Inputs change between integrator steps: the next derivative sees them.
    for (u1, u2) in [(6.0, -3.0), (9.5, -7.25)] {
        assert_eq!(fmu.set(&vrs(&["u1", "u2"]), &[u1, u2]), OK);
        let (_, x) = fmu.read_array(api().get_continuous_states, 16);
        let (_, dx) = fmu.read_array(api().get_derivatives, 16);
        assert_eq!(dx[13], (k_fwd * u1 - x[13]) / tau);
        assert_eq!(dx[14], (k_rev * u2 - x[14]) / tau2);
    }
    // Tunable parameters: refused in Continuous-Time Mode (which moves the
    // instance to state Error; the FMU state saved before brings it back),
    // taken in Event Mode.
    let mut saved: FmuState = std::ptr::null_mut();
    assert_eq!(fmu.get_state(&mut saved), OK);
    assert_eq!(fmu.set_named("t1_k_fwd", 2.0 * k_fwd), ERROR);
    assert!(fmu
        .importer
        .error_with(&["t1_k_fwd", "Continuous-Time Mode", "fmi2EnterEventMode"])
        .is_some());
    assert_eq!(fmu.get(&[vr("t1_k_fwd")]), (OK, vec![k_fwd]));
    assert!(fmu.in_error_state_me());
    assert_eq!(fmu.set_state(saved), OK);
    assert_eq!(fmu.free_state(&mut saved), OK);
    assert_eq!(fmu.call(api().enter_event_mode), OK);
    assert_eq!(fmu.set_named("t1_k_fwd", 2.0 * k_fwd), OK);
    fmu.to_continuous_time();
    let (_, x) = fmu.read_array(api().get_continuous_states, 16);
    let (_, dx) = fmu.read_array(api().get_derivatives, 16);
    assert_eq!(dx[13], (2.0 * k_fwd * 9.5 - x[13]) / tau);
}

#[test]
fn a_thruster_without_lag_freezes_its_state_and_settles_at_events() {
    let fmu = me_instance("no lag", &[("t2_tau", 0.0)]);
    let k_fwd = start("t2_k_fwd");
    assert_eq!(fmu.set_named("u2", 5.0), OK);
    let (_, dx) = fmu.read_array(api().get_derivatives, 16);
    assert_eq!(dx[14], 0.0, "der(T2_lag) with t2_tau = 0");
    let (_, t2) = fmu.get(&[vr("T2")]);
    assert_eq!(
        t2[0],
        k_fwd * 5.0,
        "the delivered thrust follows u2 at once"
    );
    assert_eq!(fmu.call(api().enter_event_mode), OK);
    let info = fmu.to_continuous_time();
    assert_eq!(info.values_of_continuous_states_changed, TRUE);
    let (_, x) = fmu.read_array(api().get_continuous_states, 16);
    assert_eq!(x[14], k_fwd * 5.0, "T2_lag took the steady thrust");
    // A second event with nothing changed reports no change.
    assert_eq!(fmu.call(api().enter_event_mode), OK);
    assert_eq!(
        fmu.to_continuous_time().values_of_continuous_states_changed,
        FALSE
    );
}

/// The non-zero pattern of the Jacobian at many random points of `vehicle`,
/// as (unknown name, known name) pairs.
fn observed_pattern(vehicle: &[(&str, f64)], points: usize) -> BTreeSet<(String, String)> {
    let fmu = me_instance("pattern", vehicle);
    let (unknown_names, unknowns) = all_unknowns();
    let mut rng = Rng(42);
    let mut pattern = BTreeSet::new();
    for _ in 0..points {
        randomize(&fmu, &mut rng);
        for known in all_knowns() {
            let column = jacobian_column(&fmu, &unknowns, vr(known));
            for (u, value) in unknown_names.iter().zip(column) {
                assert!(value.is_finite());
                if value != 0.0 {
                    pattern.insert((u.to_string(), known.to_string()));
                }
            }
        }
    }
    pattern
}

#[test]
fn declared_dependencies_are_exactly_the_jacobian_pattern() {
    let mut declared = BTreeSet::new();
    for section in ["Outputs", "Derivatives"] {
        for (unknown, deps) in structure(section) {
            for d in deps {
                declared.insert((name_at(unknown).to_string(), name_at(d).to_string()));
            }
        }
    }
    // Lagged and unlagged thrusters realize different entries (T_i depends
    // on T_i_lag or on u_i): the union over both is what is declared.
    let mut observed = observed_pattern(&general_vehicle([0.2, 0.3, 0.5]), 4);
    observed.extend(observed_pattern(&general_vehicle([0.0, 0.0, 0.0]), 4));
    let undeclared: Vec<_> = observed.difference(&declared).collect();
    assert!(
        undeclared.is_empty(),
        "non-zero but not declared: {undeclared:?}"
    );
    let unrealized: Vec<_> = declared.difference(&observed).collect();
    assert!(
        unrealized.is_empty(),
        "declared but zero at every point: {unrealized:?}"
    );
}

/// Central difference of `f` along `known` with step `h`, Richardson
/// extrapolated: `(4 D(h/2) − D(h))/3`, truncation error O(h⁴).
fn richardson(fmu: &Fmu, known: &str, h: f64, f: impl Fn(&Fmu) -> Vec<f64>) -> Vec<f64> {
    let coarse = central(fmu, known, h, &f);
    let fine = central(fmu, known, h / 2.0, &f);
    fine.iter()
        .zip(&coarse)
        .map(|(a, b)| (4.0 * a - b) / 3.0)
        .collect()
}

/// Central difference of `f` along `known` with step `h`.
fn central(fmu: &Fmu, known: &str, h: f64, f: &impl Fn(&Fmu) -> Vec<f64>) -> Vec<f64> {
    let (state_index, input) = (STATES.iter().position(|s| *s == known), vr(known));
    let (_, x0) = fmu.read_array(api().get_continuous_states, 16);
    let (_, u0) = fmu.get(&[input]);
    let shift = |delta: f64| {
        match state_index {
            Some(k) => {
                let mut x = x0.clone();
                x[k] += delta;
                assert_eq!(fmu.set_states(&x), OK);
            }
            None => assert_eq!(fmu.set(&[input], &[u0[0] + delta]), OK),
        }
        f(fmu)
    };
    let plus = shift(h);
    let minus = shift(-h);
    match state_index {
        Some(_) => assert_eq!(fmu.set_states(&x0), OK),
        None => assert_eq!(fmu.set(&[input], &u0), OK),
    }
    plus.iter()
        .zip(&minus)
        .map(|(p, m)| (p - m) / (2.0 * h))
        .collect()
}

#[test]
fn directional_derivatives_equal_central_finite_differences() {
    let unknowns_of = |fmu: &Fmu| {
        let (_, mut values) = fmu.get(&vrs(&all_outputs()));
        let (_, dx) = fmu.read_array(api().get_derivatives, 16);
        values.extend(dx);
        values
    };
    let (unknown_names, unknowns) = all_unknowns();
    let mut worst: f64 = 0.0;
    let mut checked = 0;
    for taus in [[0.2, 0.0, 0.5], [0.0, 0.3, 0.0]] {
        let fmu = me_instance("finite differences", &general_vehicle(taus));
        let mut rng = Rng(99);
        for _ in 0..3 {
            randomize(&fmu, &mut rng);
            for known in all_knowns() {
                let exact = jacobian_column(&fmu, &unknowns, vr(known));
                let fd = richardson(&fmu, known, 1e-4, unknowns_of);
                for (k, (e, d)) in exact.iter().zip(&fd).enumerate() {
                    // The extrapolated differences at h = 1e-4 are good to
                    // ~1e-11 absolute here (rounding ~1e-16 |f|/h, truncation
                    // h⁴ f⁽⁵⁾); entries below 1e-4 are checked absolutely.
                    if e.abs() < 1e-4 {
                        assert!(
                            (e - d).abs() < 1e-10,
                            "∂{}/∂{known}: exact {e}, finite difference {d}",
                            unknown_names[k]
                        );
                    } else {
                        let rel = (e - d).abs() / e.abs();
                        worst = worst.max(rel);
                        checked += 1;
                        assert!(
                            rel <= 1e-7,
                            "∂{}/∂{known}: exact {e}, finite difference {d}, relative error {rel:e}",
                            unknown_names[k]
                        );
                    }
                }
            }
        }
    }
    println!("{checked} entries checked relatively; worst relative error {worst:e}");
    assert!(checked > 500);
}

#[test]
fn a_directional_derivative_is_the_seeded_sum_of_columns() {
    let fmu = me_instance("seed", &general_vehicle([0.2, 0.0, 0.5]));
    randomize(&fmu, &mut Rng(3));
    let (_, unknowns) = all_unknowns();
    let knowns = vrs(&["quat_x", "v", "r", "u2", "current_e"]);
    let seed = [0.3, -1.2, 2.0, 0.7, -0.4];
    let (status, combined) = fmu.directional(&unknowns, &knowns, &seed);
    assert_eq!(status, OK);
    let columns: Vec<Vec<f64>> = knowns
        .iter()
        .map(|&k| jacobian_column(&fmu, &unknowns, k))
        .collect();
    for (i, c) in combined.iter().enumerate() {
        let want: f64 = columns.iter().zip(&seed).map(|(col, s)| col[i] * s).sum();
        assert!(
            (c - want).abs() <= 1e-15 * want.abs().max(1.0),
            "{c} vs {want}"
        );
    }
}

#[test]
fn bad_directional_derivative_calls_are_refused_naming_the_problem() {
    let fmu = me_instance("bad dd", &[]);
    let (_, unknowns) = all_unknowns();
    for (unknowns, knowns, seed, parts) in [
        (
            vec![vr("m")],
            vec![vr("u")],
            vec![1.0],
            vec!["201", "m", "not an unknown"],
        ),
        (
            vec![vr("der(u)")],
            vec![vr("phi")],
            vec![1.0],
            vec!["phi", "not a known"],
        ),
        (
            vec![vr("der(u)")],
            vec![vr("u1")],
            vec![f64::NAN],
            vec!["dvKnown[0]", "NaN"],
        ),
        (
            vec![vr("der(u)")],
            vec![9999],
            vec![1.0],
            vec!["9999", "not a known"],
        ),
    ] {
        fmu.importer.clear();
        let (status, out) = fmu.directional(&unknowns, &knowns, &seed);
        assert_eq!(status, ERROR, "{parts:?}");
        assert!(
            out.iter().all(|v| v.is_nan()),
            "nothing written when refused"
        );
        assert!(
            fmu.importer.error_with(&parts).is_some(),
            "{:#?}",
            fmu.importer.entries()
        );
    }
    assert_eq!(fmu.directional(&unknowns, &[vr("u")], &[1.0]).0, OK);
}

#[test]
fn continuous_state_calls_check_their_arguments() {
    let fmu = me_instance("bad states", &[]);
    let (_, x) = fmu.read_array(api().get_continuous_states, 16);
    // Each refusal moves the instance to state Error; the FMU state saved
    // here (Continuous-Time Mode) brings it back for the next case.
    let mut saved: FmuState = std::ptr::null_mut();
    assert_eq!(fmu.get_state(&mut saved), OK);
    let recover = |what: &str| {
        assert!(
            fmu.in_error_state_me(),
            "{what}: {:#?}",
            fmu.importer.entries()
        );
        assert_eq!(fmu.set_state(saved), OK, "{what}");
    };
    for (bad, parts) in [
        (x[..15].to_vec(), vec!["nx = 15", "16 continuous states"]),
        (
            {
                let mut b = x.clone();
                b[9] = f64::NAN;
                b
            },
            vec!["x[9] = NaN"],
        ),
        (
            {
                let mut b = x.clone();
                b[3..7].copy_from_slice(&[0.0; 4]);
                b
            },
            vec!["quat_w", "norm 0"],
        ),
    ] {
        fmu.importer.clear();
        assert_eq!(fmu.set_states(&bad), ERROR);
        assert!(
            fmu.importer.error_with(&parts).is_some(),
            "{parts:?}: {:#?}",
            fmu.importer.entries()
        );
        // Read in state Error, where the states can be read.
        let (status, after) = fmu.read_array(api().get_continuous_states, 16);
        assert_eq!(status, OK);
        assert_eq!(
            after, x,
            "a refused fmi2SetContinuousStates changes nothing"
        );
        recover(&format!("{parts:?}"));
    }
    assert_eq!(fmu.read_array(api().get_derivatives, 17).0, ERROR);
    recover("17 derivatives");
    assert_eq!(
        fmu.read_array(api().get_nominals_of_continuous_states, 3).0,
        ERROR
    );
    recover("3 nominals");
    assert_eq!(fmu.read_array(api().get_event_indicators, 1).0, ERROR);
    recover("1 event indicator");
    assert_eq!(fmu.read_array(api().get_event_indicators, 0).0, OK);
    let (status, nominals) = fmu.read_array(api().get_nominals_of_continuous_states, 16);
    assert_eq!((status, nominals), (OK, vec![1.0; 16]));
    // SAFETY: NULL arrays with n > 0 are the arguments under test.
    unsafe {
        assert_eq!(
            (api().set_continuous_states)(fmu.c, std::ptr::null(), 16),
            ERROR
        );
        recover("NULL states set");
        assert_eq!(
            (api().get_derivatives)(fmu.c, std::ptr::null_mut(), 16),
            ERROR
        );
        recover("NULL derivatives");
        // fmi2NewDiscreteStates is an Event Mode function.
        assert_eq!(fmu.call(api().enter_event_mode), OK);
        assert_eq!(
            (api().new_discrete_states)(fmu.c, std::ptr::null_mut()),
            ERROR
        );
    }
    assert!(fmu
        .importer
        .error_with(&["fmi2NewDiscreteStates", "NULL"])
        .is_some());
    recover("NULL event info");
    assert_eq!(fmu.free_state(&mut saved), OK);
}

#[test]
fn each_interface_refuses_the_others_functions_and_states() {
    let me = me_instance("me", &[]);
    let mut before: FmuState = std::ptr::null_mut();
    assert_eq!(me.get_state(&mut before), OK);
    assert_eq!(me.step(0.0, 0.01), ERROR);
    assert!(me
        .importer
        .error_with(&["fmi2DoStep is a Co-Simulation function", "Model Exchange"])
        .is_some());
    // The refusal moved the instance to state Error; back to Continuous-Time Mode.
    assert!(me.in_error_state_me());
    assert_eq!(me.set_state(before), OK);
    assert_eq!(me.free_state(&mut before), OK);
    let cs = Fmu::new("cs");
    cs.initialize();
    assert_eq!(cs.read_array(api().get_derivatives, 16).0, ERROR);
    assert!(cs
        .importer
        .error_with(&["fmi2GetDerivatives is a Model Exchange function"])
        .is_some());
    // An ME state restores into ME, not into CS.
    let mut state: FmuState = std::ptr::null_mut();
    assert_eq!(me.get_state(&mut state), OK);
    let bytes = me.serialize(state).unwrap();
    let mut copy: FmuState = std::ptr::null_mut();
    assert_eq!(cs.deserialize(&bytes, &mut copy), OK);
    assert_eq!(cs.set_state(copy), ERROR);
    assert!(cs
        .importer
        .error_with(&["Model Exchange instance"])
        .is_some());
    let other = me_instance("me 2", &[]);
    let mut copy2: FmuState = std::ptr::null_mut();
    assert_eq!(other.deserialize(&bytes, &mut copy2), OK);
    assert_eq!(other.set_state(copy2), OK);
    let (_, a) = me.read_array(api().get_derivatives, 16);
    let (_, b) = other.read_array(api().get_derivatives, 16);
    assert_eq!(a, b);
    assert_eq!(cs.free_state(&mut copy), OK);
    assert_eq!(other.free_state(&mut copy2), OK);
    assert_eq!(me.free_state(&mut state), OK);
}

#[test]
fn the_model_exchange_calling_sequence_is_enforced() {
    let fmu = Fmu::model_exchange("sequence");
    // Each refusal moves the instance to state Error (issue 20), from which
    // fmi2Reset or an FMU state saved before brings it back.
    // Before initialization: no states can be set, time cannot be set.
    let x = [0.0; 16];
    assert_eq!(fmu.set_states(&x), ERROR);
    assert!(fmu.in_error_state_me());
    assert_eq!(fmu.reset(), OK);
    // SAFETY: `c` is live.
    assert_eq!(unsafe { (api().set_time)(fmu.c, 1.0) }, ERROR);
    assert!(fmu.in_error_state_me());
    assert_eq!(fmu.reset(), OK);
    fmu.initialize();
    let mut in_event_mode: FmuState = std::ptr::null_mut();
    assert_eq!(fmu.get_state(&mut in_event_mode), OK);
    // Event Mode after initialization: states are set only in Continuous-Time Mode.
    assert_eq!(fmu.set_states(&x), ERROR);
    assert!(fmu
        .importer
        .error_with(&["fmi2SetContinuousStates must not be called in state EventMode"])
        .is_some());
    assert!(fmu.in_error_state_me());
    assert_eq!(fmu.set_state(in_event_mode), OK);
    // Nor the time (only in Continuous-Time Mode, issue 20).
    // SAFETY: `c` is live.
    assert_eq!(unsafe { (api().set_time)(fmu.c, 0.0) }, ERROR);
    assert!(fmu
        .importer
        .error_with(&["fmi2SetTime must not be called in state EventMode"])
        .is_some());
    assert!(fmu.in_error_state_me());
    assert_eq!(fmu.set_state(in_event_mode), OK);
    let mut event: c_int = 7;
    let mut terminate: c_int = 7;
    // SAFETY: both out-pointers are live locals.
    let completed = |e: &mut c_int, t: &mut c_int| unsafe {
        (api().completed_integrator_step)(fmu.c, TRUE, e, t)
    };
    assert_eq!(completed(&mut event, &mut terminate), ERROR);
    assert!(fmu.in_error_state_me());
    assert_eq!(fmu.set_state(in_event_mode), OK);
    assert_eq!(fmu.free_state(&mut in_event_mode), OK);
    fmu.to_continuous_time();
    assert_eq!(completed(&mut event, &mut terminate), OK);
    assert_eq!((event, terminate), (FALSE, FALSE));
    // SAFETY: `c` is live.
    assert_eq!(unsafe { (api().set_time)(fmu.c, 0.5) }, OK);
    assert_eq!(completed(&mut event, &mut terminate), OK);
    let mut at_half: FmuState = std::ptr::null_mut();
    assert_eq!(fmu.get_state(&mut at_half), OK);
    // Not back past the last completed integrator step (at t = 0.5).
    // SAFETY: `c` is live.
    assert_eq!(unsafe { (api().set_time)(fmu.c, 0.25) }, ERROR);
    assert!(fmu.importer.error_with(&["fmi2SetTime"]).is_some());
    assert!(fmu.in_error_state_me());
    assert_eq!(fmu.set_state(at_half), OK);
    assert_eq!(
        fmu.time(),
        None,
        "fmi2GetRealStatus is a Co-Simulation function"
    );
    assert!(fmu.in_error_state_me());
    assert_eq!(fmu.set_state(at_half), OK);
    assert_eq!(fmu.free_state(&mut at_half), OK);
    assert_eq!(fmu.terminate(), OK);
    assert_eq!(fmu.read_array(api().get_derivatives, 16).0, OK);
    assert_eq!(fmu.reset(), OK);
    // After reset the instance is still Model Exchange.
    fmu.initialize();
    fmu.to_continuous_time();
    assert_eq!(fmu.read_array(api().get_derivatives, 16).0, OK);
}

#[test]
fn initialization_mode_answers_derivatives_of_the_start_values() {
    let fmu = Fmu::model_exchange("init mode");
    assert_eq!(fmu.setup(0.0, None), OK);
    assert_eq!(fmu.enter(), OK);
    for (n, v) in [("u", 0.3), ("theta", 0.1), ("u1", 8.0), ("current_e", 0.1)] {
        assert_eq!(fmu.set_named(n, v), OK);
    }
    let (_, unknowns) = all_unknowns();
    let before: Vec<Vec<f64>> = ["u", "quat_y", "u1"]
        .iter()
        .map(|k| jacobian_column(&fmu, &unknowns, vr(k)))
        .collect();
    let (_, dx_before) = fmu.read_array(api().get_derivatives, 16);
    assert_eq!(fmu.exit(), OK);
    let after: Vec<Vec<f64>> = ["u", "quat_y", "u1"]
        .iter()
        .map(|k| jacobian_column(&fmu, &unknowns, vr(k)))
        .collect();
    let (_, dx_after) = fmu.read_array(api().get_derivatives, 16);
    assert_eq!(before, after, "the provisional point is the initial point");
    assert_eq!(dx_before, dx_after);
    assert!(
        dx_after[7] != 0.0,
        "der(u) with u = 0.3 and 8 V on thruster 1"
    );
}

#[test]
fn a_seed_and_result_sharing_memory_are_refused() {
    let fmu = me_instance("overlap", &[]);
    let unknowns = vrs(&["der(u)", "der(v)"]);
    let knowns = vrs(&["u", "v"]);
    let mut buffer = [1.0, 0.0];
    // SAFETY: all arrays hold 2 elements; the overlap is the case under test.
    let status = unsafe {
        (api().get_directional_derivative)(
            fmu.c,
            unknowns.as_ptr(),
            2,
            knowns.as_ptr(),
            2,
            buffer.as_ptr(),
            buffer.as_mut_ptr(),
        )
    };
    assert_eq!(status, ERROR);
    assert_eq!(buffer, [1.0, 0.0]);
    assert!(fmu
        .importer
        .error_with(&["dvKnown and dvUnknown overlap"])
        .is_some());
}

#[test]
fn nominals_are_answered_from_instantiation_to_termination() {
    // The standard allows fmi2GetNominalsOfContinuousStates in Instantiated,
    // EventMode, ContinuousTimeMode, Terminated and Error; they are 1 for
    // every state here.
    let fmu = Fmu::model_exchange("nominals");
    let check = |fmu: &Fmu, when: &str| {
        let (status, nominals) = fmu.read_array(api().get_nominals_of_continuous_states, 16);
        assert_eq!(status, OK, "{when}: {:#?}", fmu.importer.entries());
        assert_eq!(nominals, vec![1.0; 16], "{when}");
    };
    check(&fmu, "Instantiated");
    fmu.initialize();
    check(&fmu, "EventMode");
    fmu.to_continuous_time();
    check(&fmu, "ContinuousTimeMode");
    assert_eq!(fmu.terminate(), OK);
    check(&fmu, "Terminated");
}

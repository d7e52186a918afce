//! The plant's force ports and extra outputs (issue 13, part 1): external
//! forces in NED at an attachment point and in the body frame about CO, the
//! body accelerations, the NED velocity of CO, and the attachment point's
//! NED position and velocity.
//!
//! Through the exported C functions in-process (the importer's code path).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

mod common;

use common::{output_vrs, vr, Slave};

/// Manoeuvres whose outputs were hashed with the plant before the ports were
/// added (commit f629e65): each is (start values, input values, steps of
/// 0.05 s). The general vehicle has CO away from G and B, products of
/// inertia, tilted and lag-free thrusters, and a 3-D current.
fn manoeuvres() -> Vec<(Vec<(&'static str, f64)>, Vec<(&'static str, f64)>, usize)> {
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

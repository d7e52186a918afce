//! Every measurement of the noise-free sensors against an analytic value
//! (in process, through the `Model` the C layer forwards to).
//!
//! Tolerances: where the analytic value is computed in a different order of
//! floating-point operations than the model's, the bound is 8 ulp of the
//! largest term (`ROUNDING * scale`); that is rounding only, no modelling
//! slack. Where the operations are the same, equality is exact.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

mod common;
use amc_rov_sensors::physics::{self, Motion};
use amc_rov_sensors::suite::{Config, Truth};
use common::*;
use std::f64::consts::PI;

const ROUNDING: f64 = 8.0 * f64::EPSILON;
const G: f64 = 9.81;

type M3 = [[f64; 3]; 3];

fn matmul(a: M3, b: M3) -> M3 {
    let mut c = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            c[i][j] = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    c
}

/// R = Rz(ψ) Ry(θ) Rx(φ), from the three elementary rotations (independent
/// of the model's closed form).
fn rotation(phi: f64, theta: f64, psi: f64) -> M3 {
    let rx = [
        [1.0, 0.0, 0.0],
        [0.0, phi.cos(), -phi.sin()],
        [0.0, phi.sin(), phi.cos()],
    ];
    let ry = [
        [theta.cos(), 0.0, theta.sin()],
        [0.0, 1.0, 0.0],
        [-theta.sin(), 0.0, theta.cos()],
    ];
    let rz = [
        [psi.cos(), -psi.sin(), 0.0],
        [psi.sin(), psi.cos(), 0.0],
        [0.0, 0.0, 1.0],
    ];
    matmul(rz, matmul(ry, rx))
}

fn apply(r: M3, v: [f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|i| (0..3).map(|k| r[i][k] * v[k]).sum())
}

fn transpose(r: M3) -> M3 {
    [0, 1, 2].map(|i| [0, 1, 2].map(|j| r[j][i]))
}

/// A quiet sensor suite with the IMU, DVL, USBL and pressure sensor at the
/// given points, initialized on `motion`.
fn sampled(motion: [f64; 18], mounts: &[(&str, [f64; 3])]) -> Sim {
    let mut s = Sim::quiet(0.0);
    for (sensor, r) in mounts {
        for (axis, v) in ["x", "y", "z"].iter().zip(r) {
            s.set(&format!("{sensor}_{axis}"), *v);
        }
    }
    s.motion(motion);
    s.init();
    s
}

const ACCEL: [&str; 3] = ["accel_x", "accel_y", "accel_z"];
const GYRO: [&str; 3] = ["gyro_x", "gyro_y", "gyro_z"];
const DVL: [&str; 3] = ["dvl_u", "dvl_v", "dvl_w"];
const USBL: [&str; 3] = ["usbl_n", "usbl_e", "usbl_d"];

#[test]
fn a_level_vehicle_at_rest_reads_minus_g_on_the_accelerometer_exactly() {
    let mut motion = [0.0; 18];
    motion[2] = 5.0;
    let s = sampled(motion, &[]);
    assert_eq!(s.get3(ACCEL), [0.0, 0.0, -G]);
    assert_eq!(s.get3(GYRO), [0.0; 3]);
    assert_eq!(s.get3(DVL), [0.0; 3]);
    // Depth of the pressure sensor at its default z = -0.05 m above CO.
    assert_eq!(s.get("pressure_depth"), 5.0 - 0.05);
    assert_eq!(s.get3(USBL), [-0.10, 0.0, 5.0 - 0.15]);
    assert_eq!(s.get("compass_heading"), 0.0);
    for c in [
        "pressure_count",
        "imu_count",
        "compass_count",
        "dvl_count",
        "usbl_count",
    ] {
        assert_eq!(s.get_int(c), 1, "{c}: the first sample at initialization");
    }
}

#[test]
fn a_rolled_and_pitched_vehicle_at_rest_reads_minus_r_transpose_g() {
    for (phi, theta, psi) in [
        (0.3, 0.0, 0.0),
        (0.0, -0.4, 0.0),
        (0.25, 0.5, 2.0),
        (-1.2, 1.0, -2.5),
    ] {
        let mut motion = [0.0; 18];
        motion[3..6].copy_from_slice(&[phi, theta, psi]);
        let s = sampled(motion, &[]);
        // −Rᵀ (0, 0, g) = g (sin θ, −cos θ sin φ, −cos θ cos φ): independent of ψ.
        let f = [
            G * theta.sin(),
            -G * theta.cos() * phi.sin(),
            -G * theta.cos() * phi.cos(),
        ];
        let got = s.get3(ACCEL);
        for i in 0..3 {
            close(
                got[i],
                f[i],
                ROUNDING * G,
                &format!("accel[{i}] at {phi} {theta} {psi}"),
            );
        }
        // Its magnitude is g.
        let norm = got.iter().map(|v| v * v).sum::<f64>().sqrt();
        close(norm, G, ROUNDING * G, "|f|");
    }
}

#[test]
fn a_spinning_vehicle_adds_the_centripetal_and_transport_terms_at_the_imu() {
    // Constant rates ω, body velocity v, no ν̇; the IMU at r off CO.
    let r = [0.3, -0.2, 0.1];
    let (p, q, rr) = (0.4, -0.3, 0.8);
    let (u, v, w) = (1.2, -0.3, 0.2);
    let mut motion = [0.0; 18];
    motion[6..12].copy_from_slice(&[u, v, w, p, q, rr]);
    let s = sampled(motion, &[("imu", r)]);
    // ω × (ω × r) = ω (ω·r) − r |ω|², and ω × v written out.
    let om = [p, q, rr];
    let dot = p * r[0] + q * r[1] + rr * r[2];
    let w2 = p * p + q * q + rr * rr;
    let transport = [q * w - rr * v, rr * u - p * w, p * v - q * u];
    let got = s.get3(ACCEL);
    for i in 0..3 {
        let centripetal = om[i] * dot - r[i] * w2;
        let gravity = if i == 2 { -G } else { 0.0 };
        close(
            got[i],
            transport[i] + centripetal + gravity,
            ROUNDING * G,
            &format!("accel[{i}]"),
        );
    }
    // The gyros read ω exactly (no lever arm for a rate).
    assert_eq!(s.get3(GYRO), [p, q, rr]);
}

#[test]
fn a_pure_yaw_spin_reads_minus_r_squared_times_the_radius() {
    // Level, r constant about z: the IMU at (x, y) feels −r² (x, y) exactly.
    let (x, y) = (0.05, 0.12);
    let rr = 2.0;
    let mut motion = [0.0; 18];
    motion[11] = rr;
    let s = sampled(motion, &[("imu", [x, y, 0.0])]);
    let got = s.get3(ACCEL);
    close(got[0], -rr * rr * x, ROUNDING, "centripetal x");
    close(got[1], -rr * rr * y, ROUNDING, "centripetal y");
    assert_eq!(got[2], -G);
}

#[test]
fn an_angular_acceleration_adds_the_tangential_term() {
    // At rest, level, ω = 0, ω̇ = (ṗ, q̇, ṙ), ν̇ = (a, b, c): f = ν̇ + ω̇ × r − g_b.
    let r = [0.3, -0.2, 0.1];
    let (pd, qd, rd) = (0.5, -1.5, 2.5);
    let (a, b, c) = (0.1, -0.2, 0.3);
    let mut motion = [0.0; 18];
    motion[12..18].copy_from_slice(&[a, b, c, pd, qd, rd]);
    let s = sampled(motion, &[("imu", r)]);
    let tangential = [
        qd * r[2] - rd * r[1],
        rd * r[0] - pd * r[2],
        pd * r[1] - qd * r[0],
    ];
    let expect = [a + tangential[0], b + tangential[1], c + tangential[2] - G];
    let got = s.get3(ACCEL);
    for i in 0..3 {
        close(got[i], expect[i], ROUNDING * G, &format!("accel[{i}]"));
    }
}

#[test]
fn the_dvl_reads_the_velocity_of_its_point_v_plus_omega_cross_r() {
    let r = [0.2, -0.1, 0.15];
    let (u, v, w, p, q, rr) = (0.8, -0.2, 0.1, 0.3, -0.6, 0.9);
    let mut motion = [0.0; 18];
    motion[3..12].copy_from_slice(&[0.1, -0.2, 1.0, u, v, w, p, q, rr]);
    let s = sampled(motion, &[("dvl", r)]);
    // Attitude does not enter: body-axis velocity of a body-fixed point.
    let expect = [
        u + q * r[2] - rr * r[1],
        v + rr * r[0] - p * r[2],
        w + p * r[1] - q * r[0],
    ];
    let got = s.get3(DVL);
    for i in 0..3 {
        close(got[i], expect[i], ROUNDING, &format!("dvl[{i}]"));
    }
}

#[test]
fn the_usbl_reads_the_ned_position_of_its_point_eta_plus_r_times_lever() {
    let lever = [-0.10, 0.05, -0.15];
    // Pure yaw by 90°: R r = (−r_y, r_x, r_z).
    let mut motion = [0.0; 18];
    motion[0..6].copy_from_slice(&[10.0, -4.0, 3.0, 0.0, 0.0, PI / 2.0]);
    let s = sampled(motion, &[("usbl", lever)]);
    let got = s.get3(USBL);
    close(got[0], 10.0 - lever[1], ROUNDING * 10.0, "north, 90° yaw");
    close(got[1], -4.0 + lever[0], ROUNDING * 10.0, "east, 90° yaw");
    assert_eq!(got[2], 3.0 + lever[2]);
    // A general attitude: against Rz Ry Rx composed here.
    let (phi, theta, psi) = (0.4, -0.3, 2.2);
    motion[3..6].copy_from_slice(&[phi, theta, psi]);
    let s = sampled(motion, &[("usbl", lever)]);
    let rl = apply(rotation(phi, theta, psi), lever);
    let got = s.get3(USBL);
    for (i, eta) in [10.0, -4.0, 3.0].iter().enumerate() {
        close(got[i], eta + rl[i], ROUNDING * 10.0, &format!("usbl[{i}]"));
    }
}

#[test]
fn the_pressure_sensor_reads_the_depth_of_its_offset_point_when_pitched() {
    let r = [-0.10, 0.05, -0.05];
    for theta in [0.2, -0.5, 1.0] {
        let mut motion = [0.0; 18];
        motion[2] = 2.0;
        motion[4] = theta;
        let s = sampled(motion, &[("pressure", r)]);
        // Pitch only: z_P = z − sin θ r_x + cos θ r_z (the bow rises when θ > 0).
        let expect = 2.0 - theta.sin() * r[0] + theta.cos() * r[2];
        close(
            s.get("pressure_depth"),
            expect,
            ROUNDING * 2.0,
            &format!("depth at θ = {theta}"),
        );
    }
    // Roll and pitch: the third row of R times r.
    let (phi, theta) = (0.3, 0.2);
    let mut motion = [0.0; 18];
    motion[2..5].copy_from_slice(&[2.0, phi, theta]);
    let s = sampled(motion, &[("pressure", r)]);
    let expect =
        2.0 - theta.sin() * r[0] + theta.cos() * phi.sin() * r[1] + theta.cos() * phi.cos() * r[2];
    close(
        s.get("pressure_depth"),
        expect,
        ROUNDING * 2.0,
        "depth, rolled and pitched",
    );
}

#[test]
fn the_compass_heading_is_wrapped_to_minus_pi_exclusive_pi_inclusive() {
    for psi in [
        0.5,
        3.0 * PI / 2.0,
        -3.0 * PI / 2.0,
        7.0,
        -7.0,
        20.0 * PI + 0.1,
        PI,
        -PI,
    ] {
        let mut motion = [0.0; 18];
        motion[5] = psi;
        let s = sampled(motion, &[]);
        let h = s.get("compass_heading");
        assert!(h > -PI && h <= PI, "ψ = {psi}: heading {h} outside (−π, π]");
        // The same direction: h − ψ is a whole number of turns.
        let turns = (psi - h) / (2.0 * PI);
        close(turns, turns.round(), 1e-12, &format!("ψ = {psi}: turns"));
    }
    let mut motion = [0.0; 18];
    motion[5] = -PI;
    assert_eq!(
        sampled(motion, &[]).get("compass_heading"),
        PI,
        "−π maps to π"
    );
}

#[test]
fn with_every_error_zero_the_outputs_are_the_truth_bit_for_bit() {
    // A general motion within every range; the truth from the physics module,
    // which the tests above check against the analytic formulas.
    let motion = [
        3.0, -2.0, 7.5, 0.2, -0.1, 1.3, 0.9, -0.2, 0.1, 0.05, -0.08, 0.3, 0.02, 0.01, -0.03, 0.1,
        -0.2, 0.05,
    ];
    let mut s = sampled(motion, &[]);
    for _ in 0..60 {
        s.step(0.02);
    }
    let c = Config::default();
    let m = Motion {
        position: [3.0, -2.0, 7.5],
        euler: [0.2, -0.1, 1.3],
        velocity: [0.9, -0.2, 0.1],
        rates: [0.05, -0.08, 0.3],
        velocity_dot: [0.02, 0.01, -0.03],
        rates_dot: [0.1, -0.2, 0.05],
    };
    let t = Truth::of(&m, &c);
    let expect = [
        t.depth[0],
        t.imu[0],
        t.imu[1],
        t.imu[2],
        t.imu[3],
        t.imu[4],
        t.imu[5],
        physics::wrap_angle(t.heading[0]),
        t.dvl[0],
        t.dvl[1],
        t.dvl[2],
        t.usbl[0],
        t.usbl[1],
        t.usbl[2],
    ];
    assert_eq!(outputs(&s), expect);
    // And the truth is the analytic one to rounding: the specific force
    // from the independent rotation and the vector identities.
    let r = c.imu_mount;
    let om = m.rates;
    let rt = transpose(rotation(0.2, -0.1, 1.3));
    let gb = apply(rt, [0.0, 0.0, G]);
    let cr = |a: [f64; 3], b: [f64; 3]| {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    };
    let a1 = cr(om, m.velocity);
    let a2 = cr(m.rates_dot, r);
    let a3 = cr(om, cr(om, r));
    for i in 0..3 {
        let f = m.velocity_dot[i] + a1[i] + a2[i] + a3[i] - gb[i];
        close(t.imu[3 + i], f, ROUNDING * G, &format!("f[{i}]"));
    }
}

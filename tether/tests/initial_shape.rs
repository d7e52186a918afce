//! The initial shape (docs/tether.md, eq. 11) for any pair of ends: every
//! segment at its unstretched length when the ends are closer than the
//! line is long (down to coincident ends, in any direction), finite nodes,
//! the end nodes exactly at the ends, a slack shape in the vertical plane
//! through the ends bulging where the wet weight pulls, and no more force
//! on the vehicle at t = 0 than the line's own loads; then the three slack
//! starts that were broken (a vehicle next to its reel) through the C API,
//! in-process: bounded after the first step and over 20 s.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

use amc_rov_tether::fmi::types::*;
use amc_rov_tether::fmi::*;
use amc_rov_tether::fmu::GUID;
use amc_rov_tether::line::{Ends, Line, LineProperties};
use amc_rov_tether::variables::vr;
use std::ffi::CString;
use std::ptr::{null, null_mut};

type Vec3 = [f64; 3];

fn sub(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn dot(a: Vec3, b: Vec3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn norm(a: Vec3) -> f64 {
    dot(a, a).sqrt()
}

/// SplitMix64: a fixed, dependency-free pseudo-random sequence.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform on the unit sphere.
    fn direction(&mut self) -> Vec3 {
        let z = 2.0 * self.next() - 1.0;
        let phi = 2.0 * std::f64::consts::PI * self.next();
        let r = (1.0 - z * z).sqrt();
        [r * phi.cos(), r * phi.sin(), z]
    }
}

/// A physical bound on the force on the vehicle end of a line whose
/// segments carry (almost) no tension: at most the wet weight of the whole
/// line plus the drag of the whole line held across the current `u`
/// (normal and tangential coefficients both counted in full), plus the
/// tension `EA · stretch` of a segment stretched by `stretch`.
fn unstrained_bound(p: &LineProperties, u: f64, stretch: f64) -> f64 {
    let w = p.wet_weight_per_length().abs() * p.length;
    let drag = 0.5 * p.rho * (p.cdn + std::f64::consts::PI * p.cdt) * p.diameter * p.length * u * u;
    w + drag + p.ea * stretch
}

#[test]
fn every_segment_starts_unstretched_for_any_ends_closer_than_the_length() {
    let mut rng = Rng(0x7e7e_2026);
    let (mut worst_stretch, mut slack_cases, mut worst_force_ratio) = (0.0f64, 0, 0.0f64);
    for case in 0..4000 {
        // Buoyant (the default, −0.023 N/m), neutral, heavy (1.5 N/m).
        let mass = [0.043, 0.0454, 0.2][case % 3];
        let props = LineProperties {
            length: 5.0 + 45.0 * rng.next(),
            mass_per_length: mass,
            segments: 2 + (rng.next() * 49.0) as usize,
            ..LineProperties::default()
        };
        let length = props.length;
        let top = [
            20.0 * rng.next() - 10.0,
            20.0 * rng.next() - 10.0,
            20.0 * rng.next(),
        ];
        // Directions: random, and every 7th straight down/up, every 11th
        // horizontal; distances: uniform on [0, 1.2 L], with exactly
        // coincident ends, 1e-12 L, exactly L and just below L mixed in.
        let mut direction = rng.direction();
        if case % 7 == 0 {
            direction = [0.0, 0.0, if case % 2 == 0 { 1.0 } else { -1.0 }];
        } else if case % 11 == 0 {
            direction[2] = 0.0;
            let h = norm(direction);
            direction = [direction[0] / h, direction[1] / h, 0.0];
        }
        let distance = match case % 13 {
            0 => 0.0,
            1 => 1e-12 * length,
            2 => length,
            3 => length * (1.0 - 1e-9),
            _ => 1.2 * length * rng.next(),
        };
        let vehicle = [
            top[0] + distance * direction[0],
            top[1] + distance * direction[1],
            top[2] + distance * direction[2],
        ];
        let ends = Ends {
            top,
            vehicle,
            ..Ends::default()
        };
        let mut line = Line::new(props, &ends).unwrap();
        let n = props.segments;
        let l = props.segment_length();
        let nodes: Vec<Vec3> = (0..=n).map(|i| line.node(i).unwrap()).collect();
        let what = format!("case {case}: {props:?}, {ends:?}");
        assert!(nodes.iter().flatten().all(|c| c.is_finite()), "{what}");
        assert_eq!(nodes[0], top, "{what}");
        assert_eq!(nodes[n], vehicle, "{what}");
        let d = norm(sub(vehicle, top));
        let lengths: Vec<f64> = nodes.windows(2).map(|w| norm(sub(w[1], w[0]))).collect();
        let current = 0.5 * rng.next();
        line.evaluate([0.0, current, 0.0]);
        let force = norm(line.vehicle_force());
        if d < length {
            slack_cases += 1;
            for (j, lj) in lengths.iter().enumerate() {
                let stretch = (lj - l).abs() / l;
                worst_stretch = worst_stretch.max(stretch);
                assert!(stretch <= 1e-9, "{what}: segment {j} is {lj} m, l = {l} m");
            }
            let bound = unstrained_bound(&props, current, 1e-9);
            worst_force_ratio = worst_force_ratio.max(force / bound);
            assert!(force <= bound, "{what}: |F| = {force} N > {bound} N");
            // The plane and the side of the bulge: the vertical plane
            // through the ends (the north-down plane when the ends are
            // vertically aligned or coincide), the centroid of the nodes
            // displaced from the chord's midpoint, normal to the chord,
            // towards where the wet weight pulls (north when aligned
            // vertically).
            let sink = if props.wet_weight_per_length() < 0.0 {
                -1.0
            } else {
                1.0
            };
            let (normal, bulge) = if d == 0.0 {
                ([0.0, 1.0, 0.0], [0.0, 0.0, sink])
            } else {
                let along = sub(vehicle, top).map(|c| c / d);
                let h = along[0].hypot(along[1]);
                if h > 1e-6 {
                    let across = sub([0.0, 0.0, sink], along.map(|c| c * along[2] * sink));
                    let a = norm(across);
                    ([-along[1] / h, along[0] / h, 0.0], across.map(|c| c / a))
                } else {
                    ([0.0, 1.0, 0.0], [1.0, 0.0, 0.0])
                }
            };
            let centroid = nodes
                .iter()
                .fold([0.0; 3], |a, r| [a[0] + r[0], a[1] + r[1], a[2] + r[2]])
                .map(|c| c / (n + 1) as f64);
            let middle = [
                0.5 * (top[0] + vehicle[0]),
                0.5 * (top[1] + vehicle[1]),
                0.5 * (top[2] + vehicle[2]),
            ];
            for r in &nodes {
                let off = dot(sub(*r, top), normal).abs();
                assert!(off <= 1e-9 * length, "{what}: a node {off} m off the plane");
            }
            // A real bulge, not a fold onto the chord: more than 1 % of
            // the length while the ends are less than 90 % of it apart, on
            // the right side up to 1 − 10⁻⁶ of it (closer to L the sag,
            // ~ L √(3 (1 − d/L) / 8), is within round-off of the chord).
            let side = dot(sub(centroid, middle), bulge);
            if d < 0.9 * length {
                assert!(side > 0.01 * length, "{what}: bulge {side} m");
            } else if d < (1.0 - 1e-6) * length {
                assert!(side > 0.0, "{what}: bulge {side} m");
            }
        } else {
            // Straight and evenly stretched along the chord.
            for (j, lj) in lengths.iter().enumerate() {
                assert!(
                    (lj - d / n as f64).abs() <= 1e-12 * d,
                    "{what}: segment {j}"
                );
            }
            let expected = props.ea * (d / n as f64 - l) / l;
            assert!(
                (line.tension_vehicle() - expected).abs() <= 1e-9 * props.ea,
                "{what}: {} N, expected {expected} N",
                line.tension_vehicle()
            );
        }
    }
    println!(
        "{slack_cases} slack cases: worst stretch {worst_stretch:e}, worst |F(0)| / bound {worst_force_ratio:.3}"
    );
    assert!(slack_cases > 3000, "{slack_cases}");
}

const OK: fmi2Status = fmi2Status::fmi2OK;

/// The three slack starts of the bug report (the default line, top end at
/// (0, 0, 0.2) m, current 0.2 m/s east): the vehicle end 1.3 m below, 0.28 m
/// up and north-west (d = 0.28 m), and 2.5 m away.
const STARTS: [Vec3; 3] = [[0.0, 0.0, 1.5], [-0.2, 0.0, 0.0], [2.0, 0.0, 1.5]];
const CURRENT: f64 = 0.2;

/// Runs the default FMU in-process from `vehicle` for `steps` steps of
/// 0.02 s with fixed ends and returns `F_ext` at t = 0, after the first
/// step, and the largest `tension_top`/`tension_vehicle` and `|F_ext|` over
/// the run; panics on a non-finite output or a failed step.
fn run(vehicle: Vec3, steps: usize) -> (Vec3, Vec3, f64, f64) {
    let callbacks = Box::new(fmi2CallbackFunctions {
        logger: None,
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: null_mut(),
    });
    let name = CString::new("start").unwrap();
    let guid = CString::new(GUID).unwrap();
    // SAFETY: valid strings and callbacks that outlive the instance.
    let c = unsafe { fmi2Instantiate(name.as_ptr(), 1, guid.as_ptr(), null(), &*callbacks, 0, 0) };
    assert!(!c.is_null());
    let inputs = [vr::att_n, vr::att_e, vr::att_d, vr::top_d, vr::current_e];
    let values = [vehicle[0], vehicle[1], vehicle[2], 0.2, CURRENT];
    let outputs = [
        vr::F_ext_n,
        vr::F_ext_e,
        vr::F_ext_d,
        vr::tension_top,
        vr::tension_vehicle,
    ];
    let mut out = [0.0; 5];
    let read = |out: &mut [f64; 5]| {
        // SAFETY: a live instance; the arrays are as long as announced.
        let status = unsafe { fmi2GetReal(c, outputs.as_ptr(), 5, out.as_mut_ptr()) };
        assert_eq!(status, OK);
        assert!(out.iter().all(|v| v.is_finite()), "{vehicle:?}: {out:?}");
    };
    // SAFETY: as above.
    unsafe {
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!(fmi2EnterInitializationMode(c), OK);
        assert_eq!(fmi2SetReal(c, inputs.as_ptr(), 5, values.as_ptr()), OK);
        assert_eq!(fmi2ExitInitializationMode(c), OK);
    }
    read(&mut out);
    let at_start = [out[0], out[1], out[2]];
    let (mut first, mut tension, mut force) = ([0.0; 3], 0.0f64, 0.0f64);
    for k in 0..steps {
        // SAFETY: as above.
        let status = unsafe { fmi2DoStep(c, k as f64 * 0.02, 0.02, 1) };
        assert_eq!(status, OK, "{vehicle:?}: step {k}");
        read(&mut out);
        if k == 0 {
            first = [out[0], out[1], out[2]];
        }
        tension = tension.max(out[3]).max(out[4]);
        force = force.max(norm([out[0], out[1], out[2]]));
    }
    // SAFETY: freed once.
    unsafe { fmi2FreeInstance(c) };
    (at_start, first, tension, force)
}

#[test]
fn a_vehicle_next_to_its_reel_starts_without_a_snap() {
    let p = LineProperties::default();
    // Nothing is strained at t = 0 and the first step cannot build more
    // than the line's own loads: its wet weight (0.46 N) and its drag across
    // the current (3.7 N), 4.2 N in all.
    let bound = unstrained_bound(&p, CURRENT, 1e-9);
    for vehicle in STARTS {
        let (at_start, first, _, _) = run(vehicle, 1);
        println!("{vehicle:?}: F_ext(0) = {at_start:?} N, F_ext(0.02 s) = {first:?} N");
        assert!(
            norm(at_start) <= bound,
            "{vehicle:?}: {at_start:?} N > {bound} N"
        );
        assert!(norm(first) <= bound, "{vehicle:?}: {first:?} N > {bound} N");
    }
}

#[test]
fn twenty_seconds_from_a_slack_start_stay_finite_and_within_the_line_loads() {
    let p = LineProperties::default();
    let bound = unstrained_bound(&p, CURRENT, 1e-9);
    for vehicle in STARTS {
        let (_, _, tension, force) = run(vehicle, 1000);
        println!("{vehicle:?}: over 20 s, max tension {tension} N, max |F_ext| {force} N");
        assert!(
            tension <= bound,
            "{vehicle:?}: tension {tension} N > {bound} N"
        );
        assert!(force <= bound, "{vehicle:?}: |F_ext| {force} N > {bound} N");
    }
}

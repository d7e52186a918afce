//! Cross-platform results (docs/platforms.md): the same manoeuvre and the
//! same serialized FMU state through the linux64, win64 and aarch64-linux
//! builds of the plant, each loaded through its C API (`tests/loader`).
//!
//! `tools/cross/test.sh` runs this file three times and then compares:
//!
//! 1. natively (x86_64-linux) with `AMC_ROV_PLATFORM_OUT=DIR/x86_64-linux`;
//! 2. under Wine (`--target x86_64-pc-windows-gnu`) and under qemu
//!    (`--target aarch64-unknown-linux-gnu`), each with its own
//!    `AMC_ROV_PLATFORM_OUT` and with `AMC_ROV_STATE_FROM` naming the state
//!    file the linux64 run wrote;
//! 3. natively with `AMC_ROV_PLATFORM_COMPARE=DIR`: every platform's files
//!    against linux64's, bit for bit (`compare_platforms`).
//!
//! Each run writes, as little-endian f64s, the 15 outputs (x … r, T1 … T3)
//! at every communication point of a 60 s manoeuvre (`trajectory.bin`), the
//! FMU state serialized at t = 30 s (`state.bin`), and, when given another
//! platform's state, the outputs of a fresh instance restored from it and
//! stepped on to 60 s (`continued.bin`). Without the environment variables
//! the tests still run the manoeuvre and check it against itself.
//!
//! The manoeuvre: thrusters driven beyond saturation both ways by triangle
//! waves (computed with `floor` and arithmetic only, so the inputs are the
//! same bits on every platform whatever its libm) in a (0.2, −0.1, 0.05) m/s
//! current, 10 ms communication steps, default RK4 (h_max = 5 ms).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

mod loader;

use loader::*;
use std::path::{Path, PathBuf};
use std::ptr::null_mut;

/// Communication step [s].
const DT: f64 = 0.01;
/// Steps of the 60 s manoeuvre.
const STEPS: usize = 6000;
/// The step after which the state is saved (t = 30 s).
const SAVE_AT: usize = 3000;
/// The outputs recorded, in this order.
const OUTPUTS: [&str; 15] = [
    "x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r", "T1", "T2", "T3",
];
/// The inputs set before each step, in this order.
const INPUTS: [&str; 6] = ["u1", "u2", "u3", "current_n", "current_e", "current_d"];
/// The platforms compared with linux64's results, as `tools/cross/test.sh` names their folders.
const OTHERS: [&str; 2] = ["x86_64-windows", "aarch64-linux"];

/// A triangle wave of period `period` in [−1, 1], from arithmetic only.
fn triangle(t: f64, period: f64) -> f64 {
    let phase = t / period - (t / period).floor();
    4.0 * (phase - 0.5).abs() - 1.0
}

/// The inputs held over the step starting at `t`: voltages beyond the ±12 V
/// limits in both directions, and a constant current.
fn inputs(t: f64) -> [f64; 6] {
    [
        15.0 * triangle(t, 20.0),
        15.0 - 25.0 * triangle(t, 13.0),
        14.0 * triangle(t, 8.0),
        0.2,
        -0.1,
        0.05,
    ]
}

/// The time of communication point `k`.
fn time(k: usize) -> f64 {
    k as f64 * DT
}

/// An initialized instance.
fn instance(name: &str) -> Fmu {
    let fmu = Fmu::new(name);
    fmu.initialize();
    fmu
}

/// The outputs now.
fn outputs(fmu: &Fmu) -> [f64; 15] {
    let (status, values) = fmu.get(&vrs(&OUTPUTS));
    assert_eq!(status, OK, "fmi2GetReal of the outputs");
    values.try_into().unwrap()
}

/// Steps `fmu` from communication point `from` to `to`, recording the
/// outputs after each step.
fn fly(fmu: &Fmu, from: usize, to: usize, record: &mut Vec<[f64; 15]>) {
    let input_vrs = vrs(&INPUTS);
    for k in from..to {
        let t = time(k);
        assert_eq!(fmu.set(&input_vrs, &inputs(t)), OK, "inputs at t = {t}");
        assert_eq!(fmu.step(t, DT), OK, "fmi2DoStep at t = {t}");
        record.push(outputs(fmu));
    }
}

/// The serialized state of `fmu` now.
fn serialized_state(fmu: &Fmu) -> Vec<u8> {
    let mut state: FmuState = null_mut();
    assert_eq!(fmu.get_state(&mut state), OK);
    let bytes = fmu.serialize(state).expect("fmi2SerializeFMUstate");
    assert_eq!(fmu.free_state(&mut state), OK);
    bytes
}

/// A fresh instance restored from serialized `bytes`.
fn restored(bytes: &[u8]) -> Fmu {
    let fmu = Fmu::new("restored");
    let mut state: FmuState = null_mut();
    assert_eq!(
        fmu.deserialize(bytes, &mut state),
        OK,
        "fmi2DeSerializeFMUstate; log: {:#?}",
        fmu.importer.entries()
    );
    assert_eq!(fmu.set_state(state), OK, "fmi2SetFMUstate");
    assert_eq!(fmu.free_state(&mut state), OK);
    fmu
}

/// The manoeuvre's outputs at t = 0, DT, …, 60 s and the state serialized at 30 s.
fn manoeuvre() -> (Vec<[f64; 15]>, Vec<u8>) {
    let fmu = instance("manoeuvre");
    let mut record = vec![outputs(&fmu)];
    fly(&fmu, 0, SAVE_AT, &mut record);
    let state = serialized_state(&fmu);
    fly(&fmu, SAVE_AT, STEPS, &mut record);
    (record, state)
}

/// The outputs after each step from 30 s to 60 s of an instance restored
/// from `state` (saved at 30 s), preceded by its outputs at 30 s.
fn continued(state: &[u8]) -> Vec<[f64; 15]> {
    let fmu = restored(state);
    // The FMU's own time is the sum of its steps (30 s + 4e-15 on x86-64,
    // accepted by fmi2DoStep as the communication point 30 s).
    let t = fmu
        .time()
        .expect("fmi2GetRealStatus(fmi2LastSuccessfulTime)");
    assert!((t - time(SAVE_AT)).abs() < 1e-12, "the restored time {t}");
    let mut record = vec![outputs(&fmu)];
    fly(&fmu, SAVE_AT, STEPS, &mut record);
    record
}

fn to_bytes(rows: &[[f64; 15]]) -> Vec<u8> {
    rows.iter()
        .flatten()
        .flat_map(|v| v.to_le_bytes())
        .collect()
}

fn from_bytes(bytes: &[u8]) -> Vec<[f64; 15]> {
    assert_eq!(bytes.len() % (15 * 8), 0, "whole rows of 15 f64");
    bytes
        .chunks_exact(15 * 8)
        .map(|row| {
            let mut out = [0.0; 15];
            for (v, b) in out.iter_mut().zip(row.chunks_exact(8)) {
                *v = f64::from_le_bytes(b.try_into().unwrap());
            }
            out
        })
        .collect()
}

fn env_path(name: &str) -> Option<PathBuf> {
    std::env::var_os(name)
        .filter(|v| !v.is_empty())
        .map(PathBuf::from)
}

fn read(path: &Path) -> Vec<u8> {
    std::fs::read(path).unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()))
}

/// Runs the manoeuvre, checks it is the saturating one and that the state
/// saved halfway restores to the same second half bit for bit; writes the
/// files when `AMC_ROV_PLATFORM_OUT` is set.
#[test]
fn manoeuvre_and_state() {
    let (record, state) = manoeuvre();
    assert_eq!(record.len(), STEPS + 1);
    assert!(record.iter().flatten().all(|v| v.is_finite()));

    // The thrusters saturate: thruster 1's thrust (first-order lag,
    // tau = 0.2 s, behind commands held beyond ±u_max for 2 s at a time)
    // comes within 0.1 % of k_fwd·u_max forward and k_rev·u_max in
    // reverse, and never beyond.
    let k_fwd = start("t1_k_fwd");
    let k_rev = start("t1_k_rev");
    let u_max = start("t1_u_max");
    let t1 = |row: &[f64; 15]| row[12];
    let t1_max = record.iter().map(t1).fold(f64::MIN, f64::max);
    let t1_min = record.iter().map(t1).fold(f64::MAX, f64::min);
    let (fwd, rev) = (k_fwd * u_max, -k_rev * u_max);
    assert!(
        t1_max <= fwd && t1_max > 0.999 * fwd,
        "T1 max {t1_max}, limit {fwd}"
    );
    assert!(
        t1_min >= rev && t1_min < 0.999 * rev,
        "T1 min {t1_min}, limit {rev}"
    );
    // It really moves and turns: more than 1 m from the start and through
    // more than one full turn of heading changes.
    let last = record[STEPS];
    assert!(last[0].hypot(last[1]) > 1.0, "final position {last:?}");
    let turned: f64 = record
        .windows(2)
        .map(|w| {
            let d = w[1][5] - w[0][5];
            (d + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI
        })
        .map(f64::abs)
        .sum();
    assert!(
        turned > std::f64::consts::TAU,
        "heading changes {turned} rad"
    );

    // This platform's own state restores into a fresh instance and flies
    // the second half identically.
    let again = continued(&state);
    assert_eq!(again, record[SAVE_AT..], "restored from its own state");

    if let Some(dir) = env_path("AMC_ROV_PLATFORM_OUT") {
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("trajectory.bin"), to_bytes(&record)).unwrap();
        std::fs::write(dir.join("state.bin"), &state).unwrap();
        if let Some(from) = env_path("AMC_ROV_STATE_FROM") {
            let other = continued(&read(&from));
            std::fs::write(dir.join("continued.bin"), to_bytes(&other)).unwrap();
        }
    }
}

/// The difference in units in the last place between two finite f64 of the same sign
/// (`u64::MAX` across signs).
fn ulps(a: f64, b: f64) -> u64 {
    if a.is_sign_negative() != b.is_sign_negative() {
        return if a == b { 0 } else { u64::MAX };
    }
    a.to_bits().abs_diff(b.to_bits())
}

/// The outputs computed with libm (`atan2`, `asin`) from the integrated
/// quaternion: the Euler angles φ, θ, ψ (indices into [`OUTPUTS`]).
const LIBM_OUTPUTS: [usize; 3] = [3, 4, 5];

/// How two trajectories differ.
#[derive(Debug, Default)]
struct Difference {
    /// Values whose bits differ.
    count: usize,
    /// Of those, the ones that are Euler angles 1 ulp apart.
    angles_one_ulp: usize,
    /// Per output, the values that differ.
    per_output: [usize; 15],
    /// The largest difference, in ulps and absolute.
    max_ulps: u64,
    max_abs: f64,
}

fn difference(a: &[[f64; 15]], b: &[[f64; 15]]) -> Difference {
    assert_eq!(a.len(), b.len(), "trajectory lengths");
    let mut d = Difference::default();
    for (ra, rb) in a.iter().zip(b) {
        for (j, (x, y)) in ra.iter().zip(rb).enumerate() {
            if x.to_bits() == y.to_bits() {
                continue;
            }
            let u = ulps(*x, *y);
            d.count += 1;
            d.per_output[j] += 1;
            d.max_ulps = d.max_ulps.max(u);
            d.max_abs = d.max_abs.max((x - y).abs());
            if u == 1 && LIBM_OUTPUTS.contains(&j) {
                d.angles_one_ulp += 1;
            }
        }
    }
    d
}

impl Difference {
    fn describe(&self, values: usize) -> String {
        let which: Vec<String> = self
            .per_output
            .iter()
            .zip(OUTPUTS)
            .filter(|(n, _)| **n > 0)
            .map(|(n, name)| format!("{name} {n}"))
            .collect();
        format!(
            "{} of {values} values differ ({}), max {} ulp = {:e}",
            self.count,
            if which.is_empty() {
                "none".to_owned()
            } else {
                which.join(", ")
            },
            self.max_ulps,
            self.max_abs
        )
    }
}

/// With `AMC_ROV_PLATFORM_COMPARE=DIR`, against linux64's files:
///
/// - every platform's state serialized at 30 s is linux64's byte for byte
///   (the integrated state is bit-identical: the right-hand side, RK4 and the
///   quaternion use only IEEE-exact arithmetic and `sqrt`);
/// - aarch64-linux (glibc's libm, like linux64) matches bit for bit: the
///   trajectory and the continuation from linux64's state;
/// - x86_64-windows may differ only in the Euler-angle outputs, which are
///   computed from the quaternion with `atan2`/`asin` of the platform's libm
///   (MinGW-w64's, not glibc's), and then by exactly 1 ulp; every other
///   output is bit-identical.
#[test]
fn compare_platforms() {
    let Some(dir) = env_path("AMC_ROV_PLATFORM_COMPARE") else {
        println!("AMC_ROV_PLATFORM_COMPARE not set: nothing to compare");
        return;
    };
    let reference = from_bytes(&read(&dir.join("x86_64-linux/trajectory.bin")));
    let reference_state = read(&dir.join("x86_64-linux/state.bin"));
    assert_eq!(reference.len(), STEPS + 1);
    let mut failures = Vec::new();
    for platform in OTHERS {
        let libm_may_differ = platform == "x86_64-windows";
        let check = |what: &str, d: &Difference, values: usize, failures: &mut Vec<String>| {
            let line = format!("{platform}: {what}: {}", d.describe(values));
            println!("{line}");
            let explained = libm_may_differ && d.count == d.angles_one_ulp;
            if d.count > 0 && !explained {
                failures.push(line);
            }
        };
        let trajectory = from_bytes(&read(&dir.join(platform).join("trajectory.bin")));
        let d = difference(&reference, &trajectory);
        check("60 s trajectory", &d, reference.len() * 15, &mut failures);

        let state = read(&dir.join(platform).join("state.bin"));
        let same_state = state == reference_state;
        println!(
            "{platform}: state serialized at 30 s ({} bytes): {}",
            state.len(),
            if same_state {
                "identical to linux64's"
            } else {
                "DIFFERENT from linux64's"
            }
        );
        if !same_state {
            failures.push(format!(
                "{platform}: serialized state differs from linux64's"
            ));
        }

        let continued = from_bytes(&read(&dir.join(platform).join("continued.bin")));
        let d = difference(&reference[SAVE_AT..], &continued);
        check(
            "restored from linux64's state, 30 s on",
            &d,
            continued.len() * 15,
            &mut failures,
        );
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

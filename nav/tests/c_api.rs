//! The navigation FMU as an importer sees it: `target/<profile>/libamc_rov_nav.so`
//! loaded with `libloading` through the loader shared with the plant's and
//! the controller's tests (`tests/loader`), every call made through the C
//! function pointers.
//!
//! The controller's hardening checks, applied to the navigation filter: the
//! model description and the binary agree on every variable; the calling
//! sequence, NULL pointers, unknown value references, non-finite values,
//! fixed parameters after initialization and bad parameters are refused
//! with a log line that names the problem, leaving every value unchanged
//! and the instance in state Error (FMI 2.0.4 §2.1.3), from which
//! fmi2Reset or fmi2SetFMUstate make it usable again; FMU states
//! round-trip (also serialized, across instances)
//! and corrupt or forged ones are refused; a long random call sequence
//! never crashes the host.
//!
//! Build the library first: `cargo build --release -p amc_rov_nav` for
//! `cargo test --release`.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

#[path = "../../tests/loader/mod.rs"]
mod loader;

use loader::*;
use std::ffi::c_char;
use std::ptr::{null, null_mut};

const ESTIMATES: [&str; 12] = [
    "x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r",
];
const SAMPLES: [&str; 14] = [
    "pressure_depth",
    "gyro_x",
    "gyro_y",
    "gyro_z",
    "accel_x",
    "accel_y",
    "accel_z",
    "compass_heading",
    "dvl_u",
    "dvl_v",
    "dvl_w",
    "usbl_n",
    "usbl_e",
    "usbl_d",
];
const COUNTS: [&str; 5] = [
    "pressure_count",
    "imu_count",
    "compass_count",
    "dvl_count",
    "usbl_count",
];
const G: f64 = 9.81;

fn assert_error(fmu: &Fmu, parts: &[&str]) {
    assert!(
        fmu.importer.error_with(parts).is_some(),
        "no error log containing {parts:?}; the log holds {:#?}",
        fmu.importer.entries()
    );
}

fn value(fmu: &Fmu, name: &str) -> f64 {
    let (status, v) = fmu.get(&[vr(name)]);
    assert_eq!(status, OK, "fmi2GetReal({name})");
    v[0]
}

/// Samples of a vehicle moving slowly ahead, level, turning: exact for the
/// default mounting only where the test says so; reproducible.
fn samples(k: usize) -> [f64; 14] {
    let t = k as f64 * 0.02;
    let psi = 0.05 * t;
    [
        2.0 + 0.01 * t,
        0.0,
        0.0,
        0.05,
        0.0,
        0.015,
        -G,
        (psi + std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI) - std::f64::consts::PI,
        0.3,
        0.0,
        0.01,
        0.3 * t * psi.cos(),
        0.3 * t * psi.sin(),
        2.0 + 0.01 * t,
    ]
}

/// Feeds the samples of step `k` (every sensor sampled) and steps once.
fn feed(fmu: &Fmu, k: usize, t: f64, h: f64) -> i32 {
    assert_eq!(fmu.set(&vrs(&SAMPLES), &samples(k)), OK);
    for name in COUNTS {
        assert_eq!(fmu.set_int(vr(name), k as i32 + 1), OK);
    }
    fmu.step(t, h)
}

#[test]
fn the_model_description_and_the_binary_agree_on_every_variable() {
    let fmu = Fmu::new("description");
    assert_eq!(fmu.setup(0.0, None), OK);
    assert_eq!(fmu.enter(), OK);
    let vars = variables();
    assert_eq!(vars.len(), 60, "the interface has 60 variables");
    for v in vars {
        match v.kind.as_str() {
            "Real" => {
                let got = value(&fmu, &v.name);
                match v.start {
                    Some(start) => assert_eq!(got, start, "{}: start value", v.name),
                    // Before initialization the estimate is the launch pose
                    // (0 by default) at rest, the bias estimate 0.
                    None => assert_eq!(got, 0.0, "{}: output before initialization", v.name),
                }
            }
            "Integer" => {
                let (status, got) = fmu.get_int(v.vr);
                assert_eq!(status, OK, "{}", v.name);
                assert_eq!(f64::from(got), v.start.unwrap_or(0.0), "{}", v.name);
            }
            other => panic!("{}: unexpected type {other}", v.name),
        }
    }
    for probe in 0..1000u32 {
        let declared = |kind: &str| vars.iter().any(|v| v.vr == probe && v.kind == kind);
        let (real, _) = fmu.get(&[probe]);
        let (int, _) = fmu.get_int(probe);
        let (string, _) = fmu.get_str(probe);
        assert_eq!(real == OK, declared("Real"), "Real vr {probe}");
        assert_eq!(int == OK, declared("Integer"), "Integer vr {probe}");
        assert_ne!(string, OK, "String vr {probe}");
    }
    // Outputs named like the plant's outputs (the controller's inputs).
    for name in ESTIMATES {
        assert_eq!(var(name).causality, "output", "{name}");
    }
    for name in SAMPLES.iter().chain(&COUNTS) {
        assert_eq!(var(name).causality, "input", "{name}");
    }
}

#[test]
fn causality_and_variability_are_enforced_after_initialization() {
    let fmu = Fmu::new("access");
    fmu.initialize();
    let mut initialized = null_mut();
    assert_eq!(fmu.get_state(&mut initialized), OK);
    for v in variables() {
        let status = match v.kind.as_str() {
            "Real" => {
                let before = value(&fmu, &v.name);
                let status = fmu.set(&[v.vr], &[before]);
                assert_eq!(value(&fmu, &v.name), before, "{}", v.name);
                status
            }
            _ => fmu.set_int(v.vr, v.start.unwrap_or(0.0) as i32),
        };
        let settable = v.causality == "input" || v.variability == "tunable";
        assert_eq!(
            status == OK,
            settable,
            "{} ({}, {})",
            v.name,
            v.causality,
            v.variability
        );
        if !settable {
            assert_error(&fmu, &[&v.name]);
            fmu.assert_in_error_state();
            assert_eq!(fmu.set_state(initialized), OK, "{}", v.name);
        }
    }
    assert_eq!(fmu.free_state(&mut initialized), OK);
}

#[test]
fn calls_in_the_wrong_state_and_null_arguments_are_refused() {
    let fmu = Fmu::new("sequence");
    assert_eq!(fmu.step(0.0, 0.02), ERROR);
    assert_error(&fmu, &["fmi2DoStep", "Instantiated"]);
    // The error moved the instance to state Error, saying so once.
    assert_error(
        &fmu,
        &["fmi2DoStep", "the instance is now in state Error", "Reset"],
    );
    fmu.assert_in_error_state();
    // fmi2Reset goes back to Instantiated.
    assert_eq!(fmu.reset(), OK);
    fmu.importer.clear();
    assert_eq!(fmu.exit(), ERROR);
    assert_error(&fmu, &["fmi2ExitInitializationMode", "Instantiated"]);
    fmu.assert_in_error_state();
    assert_eq!(fmu.reset(), OK);
    fmu.initialize();
    let mut initialized = null_mut();
    assert_eq!(fmu.get_state(&mut initialized), OK);
    fmu.importer.clear();
    assert_eq!(fmu.setup(0.0, None), ERROR);
    assert_error(&fmu, &["fmi2SetupExperiment"]);
    fmu.assert_in_error_state();
    assert_eq!(fmu.set_state(initialized), OK);

    let api = api();
    let one = vr("x");
    let mut v = 0.0;
    fmu.importer.clear();
    // SAFETY: NULL instance and NULL arrays are the arguments under test;
    // the other pointers are valid for one element.
    unsafe {
        assert_eq!((api.do_step)(null_mut(), 0.0, 0.02, TRUE), ERROR);
        assert_eq!((api.get_real)(null_mut(), &one, 1, &mut v), ERROR);
        (api.free_instance)(null_mut());
    }
    // A NULL instance reaches no instance: this one is still usable.
    assert!(
        fmu.importer.entries().is_empty(),
        "{:#?}",
        fmu.importer.entries()
    );
    assert_eq!(feed(&fmu, 0, 0.0, 0.02), OK);
    assert_eq!(fmu.set_state(initialized), OK);
    // SAFETY: as above.
    unsafe {
        assert_eq!((api.get_real)(fmu.c, null(), 1, &mut v), ERROR);
    }
    assert_error(&fmu, &["fmi2GetReal", "NULL"]);
    fmu.assert_in_error_state();
    assert_eq!(fmu.set_state(initialized), OK);
    fmu.importer.clear();
    // SAFETY: as above.
    unsafe {
        assert_eq!((api.set_real)(fmu.c, &one, 1, null()), ERROR);
    }
    assert_error(&fmu, &["fmi2SetReal", "NULL"]);
    fmu.assert_in_error_state();
    assert_eq!(fmu.set_state(initialized), OK);
    // SAFETY: no element is read or written.
    unsafe {
        assert_eq!((api.get_real)(fmu.c, null(), 0, null_mut()), OK);
    }
    // Usable again after fmi2SetFMUstate.
    assert_eq!(feed(&fmu, 0, 0.0, 0.02), OK);
    assert_eq!(fmu.free_state(&mut initialized), OK);
}

#[test]
fn unknown_references_and_non_finite_values_are_refused_leaving_values_unchanged() {
    let fmu = Fmu::new("values");
    fmu.initialize();
    let mut initialized = null_mut();
    assert_eq!(fmu.get_state(&mut initialized), OK);
    assert_eq!(fmu.set(&[vr("gyro_z"), 9999], &[0.2, 1.0]), ERROR);
    assert_error(&fmu, &["fmi2SetReal", "9999"]);
    assert_eq!(value(&fmu, "gyro_z"), 0.0, "a refused call set gyro_z");
    fmu.assert_in_error_state();
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        for name in ["compass_heading", "tau_tilt"] {
            assert_eq!(fmu.set_state(initialized), OK);
            fmu.importer.clear();
            assert_eq!(fmu.set(&[vr(name)], &[bad]), ERROR, "{name} = {bad}");
            assert_error(&fmu, &["fmi2SetReal", name]);
            if bad.is_nan() {
                assert_error(&fmu, &["fmi2SetReal", name, "NaN"]);
            }
            fmu.assert_in_error_state();
        }
    }
    assert_eq!(value(&fmu, "compass_heading"), 0.0);
    assert_eq!(value(&fmu, "tau_tilt"), 5.0);
    assert_eq!(fmu.set_state(initialized), OK);
    let mut flag = 0;
    // SAFETY: `flag` is writable; the vr is the argument under test.
    let status = unsafe { (api().get_boolean)(fmu.c, &vr("x"), 1, &mut flag) };
    assert_eq!(status, ERROR, "there are no Boolean variables");
    fmu.assert_in_error_state();
    assert_eq!(fmu.free_state(&mut initialized), OK);
}

#[test]
fn bad_parameters_are_refused_at_initialization_naming_the_parameter() {
    // Outside the declared range: refused at once by fmi2SetReal /
    // fmi2SetInteger (before: at fmi2ExitInitializationMode), value kept.
    let out_of_range: [(&str, f64, &str); 4] = [
        ("tau_heading", -2.0, "[0, 1000000]"),
        ("tau_bias", -1.0, "[0, 1000000]"),
        ("usbl_gain", 1.5, "[0, 1]"),
        ("depth_gain", -0.1, "[0, 1]"),
    ];
    for (name, bad, range) in out_of_range {
        let fmu = Fmu::new("range");
        assert_eq!(fmu.set(&[vr(name)], &[bad]), ERROR, "{name} = {bad}");
        let what = format!("{name} = {bad} is outside its range {range}");
        assert_error(&fmu, &["fmi2SetReal", &what, "the previous value is kept"]);
        assert_eq!(value(&fmu, name), start(name), "{name}");
        fmu.assert_in_error_state();
    }
    for name in ["accel_compensation", "init_from_sensors"] {
        let fmu = Fmu::new("flags");
        assert_eq!(fmu.set_int(vr(name), 2), ERROR, "{name}");
        let what = format!("{name} = 2 is outside its range [0, 1]");
        assert_error(
            &fmu,
            &["fmi2SetInteger", &what, "the previous value is kept"],
        );
        assert_eq!(fmu.get_int(vr(name)), (OK, start(name) as i32), "{name}");
        fmu.assert_in_error_state();
    }
    // In range (or without one) but invalid: refused at
    // fmi2ExitInitializationMode.
    let reals: [(&str, f64, &str); 5] = [
        ("tau_tilt", 0.0, "must be positive"),
        ("g", 0.0, "must be positive"),
        ("dvl_z", 25.0, "mounting offset"),
        ("theta0", 1.6, "singular"),
        ("phi0", 4.0, "within [-pi, pi]"),
    ];
    for (name, bad, why) in reals {
        let fmu = Fmu::new("params");
        assert_eq!(fmu.set(&[vr(name)], &[bad]), OK);
        assert_eq!(fmu.setup(0.0, None), OK);
        assert_eq!(fmu.enter(), OK);
        let mut entered = null_mut();
        assert_eq!(fmu.get_state(&mut entered), OK);
        assert_eq!(fmu.exit(), ERROR, "{name} = {bad}");
        assert_error(&fmu, &["fmi2ExitInitializationMode", name, why]);
        fmu.assert_in_error_state();
        // Fixable in initialization mode, restored with fmi2SetFMUstate.
        assert_eq!(fmu.set_state(entered), OK, "{name}");
        assert_eq!(value(&fmu, name), bad, "{name}");
        assert_eq!(fmu.set(&[vr(name)], &[start(name)]), OK);
        assert_eq!(fmu.exit(), OK, "{name}");
        assert_eq!(fmu.free_state(&mut entered), OK);
    }
}

#[test]
fn a_bad_gain_after_initialization_is_refused_atomically() {
    let fmu = Fmu::new("tunable");
    fmu.initialize();
    let names = ["tau_heading", "usbl_gain"];
    let before: Vec<f64> = names.iter().map(|n| value(&fmu, n)).collect();
    let mut initialized = null_mut();
    assert_eq!(fmu.get_state(&mut initialized), OK);
    assert_eq!(fmu.set(&vrs(&names), &[2.0, -0.5]), ERROR);
    assert_error(&fmu, &["fmi2SetReal", "usbl_gain"]);
    let after: Vec<f64> = names.iter().map(|n| value(&fmu, n)).collect();
    assert_eq!(after, before, "a refused change of two gains applied one");
    fmu.assert_in_error_state();
    assert_eq!(fmu.set_state(initialized), OK);
    assert_eq!(fmu.free_state(&mut initialized), OK);
    assert_eq!(fmu.set(&vrs(&names), &[2.0, 0.3]), OK);
    assert_eq!(value(&fmu, "usbl_gain"), 0.3);
}

#[test]
fn initialization_from_the_samples_gives_the_pose_with_the_lever_arms_removed() {
    // A vehicle at rest, tilted (φ, θ, ψ) = (0.1, −0.2, 2.5), CO at
    // (4, −3, 6): its exact samples with the default mounting.
    let (phi, theta, psi) = (0.1f64, -0.2f64, 2.5f64);
    let (sf, cf, st, ct, sp, cp) = (
        phi.sin(),
        phi.cos(),
        theta.sin(),
        theta.cos(),
        psi.sin(),
        psi.cos(),
    );
    let r = [
        [cp * ct, -sp * cf + cp * st * sf, sp * sf + cp * cf * st],
        [sp * ct, cp * cf + sf * st * sp, -cp * sf + st * sp * cf],
        [-st, ct * sf, ct * cf],
    ];
    let at = |p: [f64; 3]| [0, 1, 2].map(|i| (0..3).map(|k| r[i][k] * p[k]).sum::<f64>());
    let pos = [4.0, -3.0, 6.0];
    let rp = at([-0.10, 0.05, -0.05]);
    let ru = at([-0.10, 0.0, -0.15]);
    let values = [
        pos[2] + rp[2],
        0.0,
        0.0,
        0.0,
        G * st,
        -G * ct * sf,
        -G * ct * cf,
        psi,
        0.0,
        0.0,
        0.0,
        pos[0] + ru[0],
        pos[1] + ru[1],
        pos[2] + ru[2],
    ];
    let fmu = Fmu::new("init");
    assert_eq!(fmu.set(&vrs(&SAMPLES), &values), OK);
    for name in COUNTS {
        assert_eq!(fmu.set_int(vr(name), 1), OK);
    }
    fmu.initialize();
    let want = [pos[0], pos[1], pos[2], phi, theta, psi];
    for (name, w) in ESTIMATES.iter().zip(want) {
        let got = value(&fmu, name);
        assert!((got - w).abs() < 1e-14, "{name} = {got}, truth {w}");
    }
    // A second step with the same (held) samples and counts changes nothing.
    assert_eq!(fmu.step(0.0, 0.02), OK);
    for (name, w) in ESTIMATES.iter().zip(want) {
        assert!((value(&fmu, name) - w).abs() < 1e-14, "{name}");
    }
}

#[test]
fn fmu_states_reproduce_the_run_also_serialized_into_another_instance() {
    let a = Fmu::new("a");
    a.initialize();
    let mut t = 0.0;
    for k in 0..50 {
        assert_eq!(feed(&a, k, t, 0.02), OK);
        t += 0.02;
    }
    let mut state = null_mut();
    assert_eq!(a.get_state(&mut state), OK);
    let bytes = a.serialize(state).expect("serialized");
    let outputs: Vec<&str> = ESTIMATES
        .iter()
        .copied()
        .chain(["gyro_bias_est_x", "gyro_bias_est_y", "gyro_bias_est_z"])
        .collect();
    let run = |fmu: &Fmu, t0: f64| -> Vec<u64> {
        let mut out = Vec::new();
        let mut t = t0;
        for k in 50..150 {
            assert_eq!(feed(fmu, k, t, 0.02), OK);
            t += 0.02;
            out.extend(outputs.iter().map(|n| value(fmu, n).to_bits()));
        }
        out
    };
    let first = run(&a, t);
    assert_eq!(a.set_state(state), OK);
    assert_eq!(
        run(&a, t),
        first,
        "fmi2SetFMUstate did not reproduce the run"
    );

    let b = Fmu::new("b");
    let mut restored = null_mut();
    assert_eq!(b.deserialize(&bytes, &mut restored), OK);
    assert_eq!(b.set_state(restored), OK);
    assert_eq!(
        run(&b, t),
        first,
        "the serialized state did not reproduce the run"
    );
    assert_eq!(b.free_state(&mut restored), OK);
    assert_eq!(a.free_state(&mut state), OK);
}

#[test]
fn corrupt_or_foreign_fmu_states_are_refused() {
    let fmu = Fmu::new("bytes");
    fmu.initialize();
    assert_eq!(feed(&fmu, 3, 0.0, 0.02), OK);
    let mut state = null_mut();
    assert_eq!(fmu.get_state(&mut state), OK);
    let good = fmu.serialize(state).expect("serialized");
    let fingerprint = fmu.fingerprint();
    for i in 0..good.len() {
        for bit in 0..8 {
            let mut bad = good.clone();
            bad[i] ^= 1 << bit;
            let mut slot = null_mut();
            assert_eq!(
                fmu.deserialize(&bad, &mut slot),
                ERROR,
                "flip {bit} of byte {i}"
            );
            assert!(slot.is_null());
        }
    }
    for n in 0..good.len() {
        let mut slot = null_mut();
        assert_eq!(
            fmu.deserialize(&good[..n], &mut slot),
            ERROR,
            "truncated to {n}"
        );
    }
    assert_error(&fmu, &["fmi2DeSerializeFMUstate"]);
    let mut foreign = 0x1234_usize as FmuState;
    assert_eq!(fmu.set_state(foreign), ERROR);
    assert_eq!(fmu.free_state(&mut foreign), ERROR);
    let mut small = vec![0u8; good.len() - 1];
    // SAFETY: `small` holds `len - 1` writable bytes.
    let status = unsafe {
        (api().serialize_fmu_state)(
            fmu.c,
            state,
            small.as_mut_ptr().cast::<c_char>(),
            small.len(),
        )
    };
    assert_eq!(status, ERROR);
    // The refusals moved the instance to state Error and changed nothing
    // else: neither what it holds nor the saved state.
    let fingerprint = fingerprint.expect("fingerprint");
    let now = fmu
        .fingerprint()
        .expect("fmi2GetFMUstate works in state Error");
    assert_eq!(
        state_body(&now),
        state_body(&fingerprint),
        "a refusal changed the instance"
    );
    assert_ne!(now, fingerprint, "the calling-sequence state is Error");
    fmu.assert_in_error_state();
    assert_eq!(
        fmu.serialize(state),
        Some(good),
        "a refusal changed the saved state"
    );
    assert_eq!(fmu.set_state(state), OK);
    assert_eq!(fmu.fingerprint(), Some(fingerprint));
    assert_eq!(feed(&fmu, 4, 0.02, 0.02), OK);
    assert_eq!(fmu.free_state(&mut state), OK);
}

/// `bytes` with the `f64` at body offset `at` replaced and the checksum
/// recomputed: a state that passes the envelope's CRC, so only the
/// filter's own checks can refuse it.
fn forged(bytes: &[u8], at: usize, value: f64) -> Vec<u8> {
    const HEADER: usize = 20;
    let mut out = bytes.to_vec();
    let n = out.len();
    out[HEADER + at..HEADER + at + 8].copy_from_slice(&value.to_le_bytes());
    let crc = crc32fast::hash(&out[..n - 4]);
    out[n - 4..].copy_from_slice(&crc.to_le_bytes());
    out
}

#[test]
fn forged_states_with_a_valid_checksum_are_refused_by_the_filters_own_checks() {
    let fmu = Fmu::new("forged");
    fmu.initialize();
    let mut t = 0.0;
    for k in 0..40 {
        assert_eq!(feed(&fmu, k, t, 0.02), OK);
        t += 0.02;
    }
    let mut state = null_mut();
    assert_eq!(fmu.get_state(&mut state), OK);
    let good = fmu.serialize(state).expect("serialized");
    // Body layout (nav/src/fmu.rs, encode): 12 mounting values, g, 5 gains,
    // 6 pose values, 14 samples, 5 counts, time, accel_compensation,
    // init_from_sensors, the filter flag, then the filter state: position,
    // attitude, velocity, bias (3 each), 5 counts, 5 sample times.
    let f = |i: usize| 8 * i;
    assert_eq!(good.len(), 20 + f(47 + 22) + 4, "the layout above");
    let mut slot = null_mut();
    assert_eq!(fmu.deserialize(&forged(&good, f(13), 5.0), &mut slot), OK);
    assert_eq!(fmu.free_state(&mut slot), OK);
    let cases: [(&str, usize, f64, &[&str]); 7] = [
        ("tau_tilt = -1", f(13), -1.0, &["tau_tilt"]),
        ("usbl_gain = 3", f(16), 3.0, &["usbl_gain"]),
        ("an input NaN", f(24), f64::NAN, &["non-finite"]),
        (
            "accel_compensation = 5",
            f(44),
            5.0,
            &["accel_compensation"],
        ),
        ("filter flag 2", f(46), 2.0, &["filter flag"]),
        ("pitch 2 rad", f(51), 2.0, &["attitude"]),
        ("count 0.5", f(59), 0.5, &["sample count"]),
    ];
    for (what, at, value, parts) in cases {
        fmu.importer.clear();
        let mut slot = null_mut();
        assert_eq!(
            fmu.deserialize(&forged(&good, at, value), &mut slot),
            ERROR,
            "{what}"
        );
        assert!(slot.is_null(), "{what}: a state was made");
        let mut expected = vec!["fmi2DeSerializeFMUstate"];
        expected.extend_from_slice(parts);
        assert_error(&fmu, &expected);
    }
    assert_eq!(fmu.free_state(&mut state), OK);
}

#[test]
fn a_long_random_call_sequence_never_takes_the_host_down() {
    let mut rng = Lcg(0x000a_11ce);
    let mut statuses = [0usize; 6];
    for round in 0..20 {
        let fmu = Fmu::new("random");
        let mut t = 0.0;
        // After an error the importer goes on as the standard allows: by
        // fmi2Reset in even rounds, in odd rounds by fmi2SetFMUstate to the
        // state saved after the last successful step (or at instantiation).
        let mut saved = null_mut();
        let mut saved_t = 0.0;
        assert_eq!(fmu.get_state(&mut saved), OK);
        for _ in 0..300 {
            let pick = rng.next_byte();
            let x = f64::from(rng.next_byte()) - 128.0;
            let vr_any = u32::from(rng.next_byte()) * 2;
            let status = match pick % 12 {
                0 => fmu.setup(t, None),
                1 => fmu.enter(),
                2 => fmu.exit(),
                3 => {
                    let s = fmu.step(t, 0.02 * (1.0 + f64::from(pick % 3)));
                    if s == OK {
                        t = fmu.time().unwrap_or(t);
                    }
                    s
                }
                4 => fmu.set(&[vr_any], &[x]),
                5 => fmu.get(&[vr_any]).0,
                6 => fmu.set_int(vr(COUNTS[usize::from(pick) % 5]), i32::from(pick)),
                7 => fmu.set_int(vr("accel_compensation"), i32::from(pick % 3)),
                8 => fmu.set(&vrs(&SAMPLES), &samples(pick as usize)),
                9 => fmu.terminate(),
                10 if round % 2 == 0 => {
                    t = 0.0;
                    fmu.reset()
                }
                _ => fmu.set(&[vr("tau_heading")], &[x]),
            };
            assert!((0..=5).contains(&status), "status {status}");
            statuses[status as usize] += 1;
            if status == OK && pick % 12 == 3 {
                assert_eq!(fmu.get_state(&mut saved), OK);
                saved_t = t;
            }
            let (s, values) = fmu.get(&vrs(&ESTIMATES));
            if s == OK {
                assert!(values.iter().all(|v| v.is_finite()), "{values:?}");
                assert!(
                    values[5] > -std::f64::consts::PI && values[5] <= std::f64::consts::PI,
                    "{values:?}"
                );
            }
            if (status == ERROR || s == ERROR) && rng.next_byte() % 2 == 0 {
                assert_eq!(fmu.step(t, 0.02), ERROR, "a step in state Error");
                if round % 2 == 0 {
                    assert_eq!(fmu.reset(), OK, "fmi2Reset after an error");
                    t = 0.0;
                } else {
                    assert_eq!(fmu.set_state(saved), OK, "fmi2SetFMUstate after an error");
                    t = saved_t;
                }
            }
        }
        assert_eq!(fmu.free_state(&mut saved), OK);
    }
    assert!(
        statuses[OK as usize] > 1000,
        "too few successful calls: {statuses:?}"
    );
    assert!(
        statuses[ERROR as usize] > 100,
        "too few refusals exercised: {statuses:?}"
    );
}

#[test]
fn model_exchange_is_refused() {
    let importer = Importer::new();
    let c = importer.instantiate(Some(c"me"), MODEL_EXCHANGE, Some(&guid()), false);
    assert!(
        c.is_null(),
        "the navigation filter has no Model Exchange interface"
    );
    assert!(importer
        .error_with(&[
            "fmi2Instantiate",
            "fmi2ModelExchange",
            "supports only Co-Simulation"
        ])
        .is_some());
}

#[test]
fn the_launch_pose_is_the_estimate_where_no_sample_is_used() {
    let pose = [
        ("x0", 1.5),
        ("y0", -2.0),
        ("z0", 0.5),
        ("phi0", 0.02),
        ("theta0", -0.03),
        ("psi0", 3.5),
    ];
    // 3.5 rad is reported wrapped into (-pi, pi].
    let want = [
        1.5,
        -2.0,
        0.5,
        0.02,
        -0.03,
        3.5 - 2.0 * std::f64::consts::PI,
    ];
    // (a) No sensor has a sample yet (all counters 0).
    let fmu = Fmu::new("launch");
    for (name, v) in pose {
        assert_eq!(fmu.set(&[vr(name)], &[v]), OK);
    }
    fmu.initialize();
    for (name, w) in ESTIMATES.iter().zip(want) {
        assert!((value(&fmu, name) - w).abs() < 1e-15, "{name}");
    }
    // (b) Samples taken, but init_from_sensors = 0: the launch pose again,
    // and the first new samples then start correcting it.
    let fmu = Fmu::new("launch2");
    for (name, v) in pose {
        assert_eq!(fmu.set(&[vr(name)], &[v]), OK);
    }
    assert_eq!(fmu.set_int(vr("init_from_sensors"), 0), OK);
    assert_eq!(fmu.set(&vrs(&SAMPLES), &samples(0)), OK);
    for name in COUNTS {
        assert_eq!(fmu.set_int(vr(name), 1), OK);
    }
    fmu.initialize();
    for (name, w) in ESTIMATES.iter().zip(want) {
        assert!((value(&fmu, name) - w).abs() < 1e-15, "{name}");
    }
    // One new compass sample (heading 0 rad) at t = 0.02 s, 0.02 s after
    // the last: ψ̂ moves by a = 1 − exp(−0.02/5) of the wrapped innovation
    // e, and the bias integrator's k e (k = 0.02/(τ τ_b)) becomes a rate
    // that propagates ψ̂ by h k e over the step (the gyro reads 0).
    assert_eq!(
        fmu.set(&vrs(&["gyro_x", "gyro_y", "gyro_z"]), &[0.0; 3]),
        OK
    );
    assert_eq!(fmu.step(0.0, 0.02), OK);
    assert_eq!(fmu.set(&[vr("compass_heading")], &[0.0]), OK);
    assert_eq!(fmu.set_int(vr("compass_count"), 2), OK);
    assert_eq!(fmu.step(0.02, 0.02), OK);
    let a = -(-0.02f64 / 5.0).exp_m1();
    let k = 0.02 / (5.0 * 20.0);
    let e = 0.0 - want[5];
    let expected = want[5] + a * e + 0.02 * k * e;
    assert!(
        (value(&fmu, "psi") - expected).abs() < 1e-12,
        "{} vs {expected}",
        value(&fmu, "psi")
    );
}

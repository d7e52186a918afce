//! The sensor FMU as an importer sees it: `target/<profile>/libamc_rov_sensors.so`
//! loaded with `libloading` through the loader shared with the plant's and
//! the controller's tests (`tests/loader`), every call made through the C
//! function pointers.
//!
//! The controller's hardening checks, applied to the sensors: the model
//! description and the binary agree on every variable; the calling sequence,
//! NULL pointers, unknown value references, non-finite values, fixed
//! parameters after initialization and bad parameters are refused with a log
//! line that names the problem, leaving every value unchanged and the
//! instance in state Error (FMI 2.0.4 §2.1.3), from which fmi2Reset or
//! fmi2SetFMUstate make it usable again; FMU states
//! round-trip (also serialized, across instances) and continue the noise
//! sequence bit for bit; corrupt and forged states are refused; a long
//! random call sequence never crashes the host.
//!
//! Build the library first: `cargo build --release -p amc_rov_sensors` for
//! `cargo test --release`.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

#[path = "../../tests/loader/mod.rs"]
mod loader;

use loader::*;
use std::ptr::{null, null_mut};

const INPUTS: [&str; 18] = [
    "x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r", "u_dot", "v_dot", "w_dot",
    "p_dot", "q_dot", "r_dot",
];
const OUTPUTS: [&str; 14] = [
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

/// A reproducible motion.
fn motion(k: usize) -> [f64; 18] {
    let t = k as f64 * 0.02;
    let mut m = [0.0; 18];
    m[0] = 0.3 * t;
    m[2] = 5.0 + 0.2 * (0.5 * t).cos();
    m[3] = 0.05 * t.sin();
    m[5] = 0.4 * (0.2 * t).sin();
    m[6] = 0.3;
    m[11] = 0.08 * (0.2 * t).cos();
    m[12] = 0.01 * t.cos();
    m
}

fn feed(fmu: &Fmu, t: f64, h: f64, m: [f64; 18]) -> i32 {
    assert_eq!(fmu.set(&vrs(&INPUTS), &m), OK);
    fmu.step(t, h)
}

/// The bits of every output after each of `steps` steps from `t0`.
fn run(fmu: &Fmu, t0: f64, from: usize, steps: usize) -> Vec<u64> {
    let mut out = Vec::new();
    let mut t = t0;
    for k in from..from + steps {
        assert_eq!(feed(fmu, t, 0.02, motion(k)), OK);
        t += 0.02;
        let (s, v) = fmu.get(&vrs(&OUTPUTS));
        assert_eq!(s, OK);
        out.extend(v.iter().map(|x| x.to_bits()));
        out.extend(COUNTS.iter().map(|c| fmu.get_int(vr(c)).1 as u64));
    }
    out
}

#[test]
fn the_model_description_and_the_binary_agree_on_every_variable() {
    let fmu = Fmu::new("description");
    assert_eq!(fmu.setup(0.0, None), OK);
    assert_eq!(fmu.enter(), OK);
    let vars = variables();
    assert_eq!(
        vars.len(),
        93,
        "18 inputs, 14 + 5 outputs, 55 + 1 parameters"
    );
    for v in vars {
        match v.kind.as_str() {
            "Real" => {
                let got = value(&fmu, &v.name);
                match v.start {
                    Some(start) => assert_eq!(got, start, "{}: start value", v.name),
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
    let mut entered = null_mut();
    assert_eq!(fmu.get_state(&mut entered), OK);
    for probe in 0..1000u32 {
        let declared = |kind: &str| vars.iter().any(|v| v.vr == probe && v.kind == kind);
        let (real, _) = fmu.get(&[probe]);
        let (int, _) = fmu.get_int(probe);
        let (string, _) = fmu.get_str(probe);
        assert_eq!(real == OK, declared("Real"), "Real vr {probe}");
        assert_eq!(int == OK, declared("Integer"), "Integer vr {probe}");
        assert_eq!(string == OK, declared("String"), "String vr {probe}");
    }
    // The refused probes left the instance in state Error; the state saved
    // in initialization mode makes it usable again.
    fmu.assert_in_error_state();
    assert_eq!(fmu.set_state(entered), OK);
    assert_eq!(fmu.free_state(&mut entered), OK);
    for name in INPUTS {
        assert_eq!(var(name).causality, "input", "{name}");
    }
    for name in OUTPUTS.iter().chain(&COUNTS) {
        assert_eq!(var(name).causality, "output", "{name}");
    }
    // After initialization each sensor has its first sample: a level
    // vehicle at rest at 3 m, quiet accelerometer: accel_z = −g up to noise.
    assert_eq!(fmu.set(&[vr("z")], &[3.0]), OK);
    assert_eq!(fmu.exit(), OK);
    for c in COUNTS {
        assert_eq!(fmu.get_int(vr(c)), (OK, 1), "{c}");
    }
    // σ = 300 µg/√Hz / √0.02 s ≈ 0.021 m/s²; 6σ is 0.125.
    let az = value(&fmu, "accel_z");
    assert!((az + 9.81).abs() < 0.125, "accel_z = {az}");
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
                assert_eq!(
                    value(&fmu, &v.name).to_bits(),
                    before.to_bits(),
                    "{}",
                    v.name
                );
                status
            }
            _ => fmu.set_int(v.vr, v.start.unwrap_or(0.0) as i32),
        };
        let settable = v.causality == "input";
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
    assert_eq!(feed(&fmu, 0.0, 0.02, motion(0)), OK);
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
    // Usable again after fmi2SetFMUstate.
    assert_eq!(fmu.set_state(initialized), OK);
    assert_eq!(feed(&fmu, 0.0, 0.02, motion(0)), OK);
    assert_eq!(fmu.free_state(&mut initialized), OK);
}

#[test]
fn non_finite_values_and_bad_parameters_are_refused_naming_the_variable() {
    let fmu = Fmu::new("values");
    assert_eq!(fmu.setup(0.0, None), OK);
    assert_eq!(fmu.enter(), OK);
    let mut entered = null_mut();
    assert_eq!(fmu.get_state(&mut entered), OK);
    assert_eq!(fmu.set(&[vr("gyro_noise_density")], &[f64::NAN]), ERROR);
    assert_error(&fmu, &["fmi2SetReal", "gyro_noise_density", "NaN"]);
    assert_eq!(
        value(&fmu, "gyro_noise_density"),
        start("gyro_noise_density")
    );
    fmu.assert_in_error_state();
    assert_eq!(fmu.set_state(entered), OK);
    fmu.importer.clear();
    assert_eq!(fmu.set(&[vr("psi")], &[f64::INFINITY]), ERROR);
    assert_error(&fmu, &["fmi2SetReal", "psi"]);
    assert_eq!(value(&fmu, "psi"), start("psi"));
    fmu.assert_in_error_state();
    assert_eq!(fmu.set_state(entered), OK);
    // A negative period: refused at fmi2ExitInitializationMode, fixable.
    assert_eq!(fmu.set(&[vr("dvl_period")], &[-0.2]), OK);
    let mut bad_period = null_mut();
    assert_eq!(fmu.get_state(&mut bad_period), OK);
    assert_eq!(fmu.exit(), ERROR);
    assert_error(
        &fmu,
        &[
            "fmi2ExitInitializationMode",
            "dvl_period = -0.2",
            "positive",
        ],
    );
    fmu.assert_in_error_state();
    // Back in initialization mode with the state saved there, fixable.
    assert_eq!(fmu.set_state(bad_period), OK);
    assert_eq!(value(&fmu, "dvl_period"), -0.2);
    assert_eq!(fmu.set(&[vr("dvl_period")], &[0.2]), OK);
    assert_eq!(fmu.exit(), OK);
    assert_eq!(feed(&fmu, 0.0, 0.02, motion(1)), OK);
    assert_eq!(fmu.free_state(&mut bad_period), OK);
    assert_eq!(fmu.free_state(&mut entered), OK);
}

#[test]
fn fmu_states_continue_the_noise_sequence_also_serialized_into_another_instance() {
    let a = Fmu::new("a");
    assert_eq!(a.set(&[vr("accel_bias_walk")], &[0.05]), OK);
    assert_eq!(a.set_int(vr("seed"), 42), OK);
    a.initialize();
    run(&a, 0.0, 0, 50);
    let t = 50.0 * 0.02;
    let mut state = null_mut();
    assert_eq!(a.get_state(&mut state), OK);
    let bytes = a.serialize(state).expect("serialized");
    let first = run(&a, t, 50, 200);
    assert_eq!(a.set_state(state), OK);
    assert_eq!(run(&a, t, 50, 200), first, "fmi2SetFMUstate");

    let b = Fmu::new("b");
    let mut restored = null_mut();
    assert_eq!(b.deserialize(&bytes, &mut restored), OK);
    assert_eq!(b.set_state(restored), OK);
    assert_eq!(b.get_int(vr("seed")), (OK, 42));
    assert_eq!(run(&b, t, 50, 200), first, "the serialized state");
    assert_eq!(b.free_state(&mut restored), OK);
    assert_eq!(a.free_state(&mut state), OK);

    // The same seed in a fresh instance gives the same run; another seed not.
    let c = Fmu::new("c");
    assert_eq!(c.set(&[vr("accel_bias_walk")], &[0.05]), OK);
    assert_eq!(c.set_int(vr("seed"), 42), OK);
    c.initialize();
    let whole = run(&c, 0.0, 0, 250);
    assert_eq!(whole[50 * 19..], first[..], "same seed, same outputs");
    let d = Fmu::new("d");
    assert_eq!(d.set(&[vr("accel_bias_walk")], &[0.05]), OK);
    assert_eq!(d.set_int(vr("seed"), 43), OK);
    d.initialize();
    assert_ne!(run(&d, 0.0, 0, 250), whole, "another seed");
}

/// `bytes` with `patch` written at body offset `at` and the checksum
/// recomputed: a state that passes the envelope's CRC, so only the sensor
/// model's own checks can refuse it.
fn forged(bytes: &[u8], at: usize, patch: &[u8]) -> Vec<u8> {
    const HEADER: usize = 20;
    let mut out = bytes.to_vec();
    let n = out.len();
    out[HEADER + at..HEADER + at + patch.len()].copy_from_slice(patch);
    let crc = crc32fast::hash(&out[..n - 4]);
    out[n - 4..].copy_from_slice(&crc.to_le_bytes());
    out
}

#[test]
fn corrupt_or_forged_fmu_states_are_refused() {
    let fmu = Fmu::new("bytes");
    fmu.initialize();
    run(&fmu, 0.0, 0, 10);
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
    // Body layout (sensors/src/fmu.rs, encode): 55 parameters, the seed (4
    // bytes), 18 inputs, start and time, the initialized flag (1 byte), then
    // per sensor its count (8 bytes), outputs, walks, word position.
    let params = 0;
    let flag = 8 * 55 + 4 + 8 * 20;
    let pressure_count = flag + 1;
    let pressure_output = pressure_count + 8;
    let mut slot = null_mut();
    assert_eq!(
        fmu.deserialize(&forged(&good, flag, &[1]), &mut slot),
        OK,
        "the forging is sound"
    );
    assert_eq!(fmu.free_state(&mut slot), OK);
    let cases: [(&str, usize, Vec<u8>, &[&str]); 8] = [
        (
            "g = -1",
            params,
            (-1.0f64).to_le_bytes().to_vec(),
            &["g = -1"],
        ),
        ("flag 2", flag, vec![2], &["initialization flag"]),
        (
            "count 0",
            pressure_count,
            0u64.to_le_bytes().to_vec(),
            &["pressure: 0 samples", "gives 3"],
        ),
        (
            "count 4",
            pressure_count,
            4u64.to_le_bytes().to_vec(),
            &["pressure: 4 samples"],
        ),
        (
            "depth -1",
            pressure_output,
            (-1.0f64).to_le_bytes().to_vec(),
            &["pressure: output -1"],
        ),
        (
            "word 2^70",
            pressure_output + 16,
            (1u128 << 70).to_le_bytes().to_vec(),
            &["beyond the stream"],
        ),
        (
            "output NaN",
            pressure_output,
            f64::NAN.to_le_bytes().to_vec(),
            &["non-finite"],
        ),
        (
            "an input inf",
            8 * 55 + 4,
            f64::INFINITY.to_le_bytes().to_vec(),
            &["non-finite"],
        ),
    ];
    for (what, at, patch, parts) in cases {
        fmu.importer.clear();
        let mut slot = null_mut();
        assert_eq!(
            fmu.deserialize(&forged(&good, at, &patch), &mut slot),
            ERROR,
            "{what}"
        );
        assert!(slot.is_null(), "{what}: a state was made");
        let mut expected = vec!["fmi2DeSerializeFMUstate"];
        expected.extend_from_slice(parts);
        assert_error(&fmu, &expected);
    }
    let mut foreign = 0x1234_usize as FmuState;
    assert_eq!(fmu.set_state(foreign), ERROR);
    assert_eq!(fmu.free_state(&mut foreign), ERROR);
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
    assert_eq!(feed(&fmu, 0.2, 0.02, motion(10)), OK);
    assert_eq!(fmu.free_state(&mut state), OK);
}

#[test]
fn a_long_random_call_sequence_never_takes_the_host_down() {
    let mut rng = Lcg(0x5e_4503);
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
            let vr_any = u32::from(rng.next_byte()) + 50;
            let status = match pick % 11 {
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
                4 => fmu.set(&[vr_any], &[x / 100.0]),
                5 => fmu.get(&[vr_any]).0,
                6 => fmu.set_int(vr("seed"), i32::from(pick)),
                7 => fmu.set(&vrs(&INPUTS), &motion(pick as usize)),
                8 => fmu.terminate(),
                9 if round % 2 == 0 => {
                    t = 0.0;
                    fmu.reset()
                }
                _ => fmu.set(&[vr("imu_period")], &[x / 1000.0]),
            };
            assert!((0..=5).contains(&status), "status {status}");
            statuses[status as usize] += 1;
            if status == OK && pick % 11 == 3 {
                assert_eq!(fmu.get_state(&mut saved), OK);
                saved_t = t;
            }
            let (s, values) = fmu.get(&vrs(&OUTPUTS));
            if s == OK {
                assert!(values.iter().all(|v| v.is_finite()), "{values:?}");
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
    assert!(c.is_null(), "the sensors have no Model Exchange interface");
    assert!(importer
        .error_with(&[
            "fmi2Instantiate",
            "fmi2ModelExchange",
            "supports only Co-Simulation"
        ])
        .is_some());
}

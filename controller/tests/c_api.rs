//! The controller FMU as an importer sees it: `target/<profile>/libamc_rov_pid.so`
//! loaded with `libloading` through the loader shared with the plant's
//! tests (`tests/loader`), every call made through the C function pointers.
//!
//! These are the plant's hardening checks, applied to the controller: the
//! model description and the binary agree on every variable; the calling
//! sequence, NULL pointers, unknown value references, non-finite values,
//! fixed parameters after initialization, bad waypoints and bad gains are
//! refused with a log line that names the problem, leaving every value
//! unchanged and the instance in state Error (FMI 2.0.4 §2.1.3), from which
//! fmi2Reset or fmi2SetFMUstate make it usable again; FMU states round-trip
//! (also serialized, across instances) and corrupt ones are refused; a long
//! random call sequence never crashes the host.
//!
//! Build the library first: `cargo build --release -p amc_rov_pid` for
//! `cargo test --release`.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

#[path = "../../tests/loader/mod.rs"]
mod loader;

use loader::*;
use std::ffi::{c_char, CString};
use std::ptr::{null, null_mut};

const MEASUREMENTS: [&str; 12] = [
    "x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r",
];
const COMMANDS: [&str; 3] = ["u1", "u2", "u3"];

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

fn cstr(s: &str) -> CString {
    CString::new(s).unwrap()
}

/// A controller set up for LOS guidance through `waypoints`, initialized.
fn guided(name: &str, waypoints: &str) -> Fmu {
    let fmu = Fmu::new(name);
    assert_eq!(fmu.set_int(vr("guidance"), 1), OK);
    assert_eq!(fmu.set_str(vr("waypoints"), Some(&cstr(waypoints))), OK);
    fmu.initialize();
    fmu
}

/// Feeds a measurement and steps once.
fn feed(fmu: &Fmu, t: f64, h: f64, eta_nu: [f64; 12]) -> i32 {
    assert_eq!(fmu.set(&vrs(&MEASUREMENTS), &eta_nu), OK);
    fmu.step(t, h)
}

/// A pseudo-random but reproducible measurement.
fn measurement(k: usize) -> [f64; 12] {
    let t = k as f64 * 0.02;
    [
        0.3 * t,
        0.1 * (0.3 * t).sin(),
        1.0 + 0.2 * (0.5 * t).cos(),
        0.01,
        -0.02,
        0.4 * (0.2 * t).sin(),
        0.25,
        0.01,
        0.02 * t.cos(),
        0.0,
        0.0,
        0.05 * t.sin(),
    ]
}

#[test]
fn the_model_description_and_the_binary_agree_on_every_variable() {
    let fmu = Fmu::new("description");
    assert_eq!(fmu.setup(0.0, None), OK);
    assert_eq!(fmu.enter(), OK);
    let vars = variables();
    assert_eq!(vars.len(), 42, "the interface has 42 variables");
    for v in vars {
        match v.kind.as_str() {
            "Real" => {
                let got = value(&fmu, &v.name);
                match v.start {
                    Some(start) => assert_eq!(got, start, "{}: start value", v.name),
                    None => assert_eq!(got, 0.0, "{}: output before the first step", v.name),
                }
            }
            "Integer" => {
                let (status, got) = fmu.get_int(v.vr);
                assert_eq!(status, OK, "{}", v.name);
                assert_eq!(f64::from(got), v.start.unwrap_or(0.0), "{}", v.name);
            }
            "String" => {
                let (status, got) = fmu.get_str(v.vr);
                assert_eq!((status, got.as_deref()), (OK, Some("")), "{}", v.name);
            }
            other => panic!("{}: unexpected type {other}", v.name),
        }
    }
    // No value reference is answered that the description does not declare.
    for probe in 0..1000u32 {
        let declared = |kind: &str| vars.iter().any(|v| v.vr == probe && v.kind == kind);
        let (real, _) = fmu.get(&[probe]);
        let (int, _) = fmu.get_int(probe);
        let (string, _) = fmu.get_str(probe);
        assert_eq!(real == OK, declared("Real"), "Real vr {probe}");
        assert_eq!(int == OK, declared("Integer"), "Integer vr {probe}");
        assert_eq!(string == OK, declared("String"), "String vr {probe}");
    }
    // Inputs named like the plant's outputs, outputs like the plant's inputs.
    for name in MEASUREMENTS {
        assert_eq!(var(name).causality, "input", "{name}");
    }
    for name in COMMANDS {
        assert_eq!(var(name).causality, "output", "{name}");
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
            "Integer" => fmu.set_int(v.vr, v.start.unwrap_or(0.0) as i32),
            _ => fmu.set_str(v.vr, Some(&cstr(""))),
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
    let (status, _) = fmu.get(&[vr("u1")]);
    assert_eq!(status, ERROR);
    assert_error(&fmu, &["fmi2GetReal", "Instantiated"]);
    fmu.assert_in_error_state();
    assert_eq!(fmu.reset(), OK);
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
    assert_eq!(feed(&fmu, 0.0, 0.02, measurement(0)), OK);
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
    assert_eq!(feed(&fmu, 0.0, 0.02, measurement(0)), OK);
    assert_eq!(fmu.free_state(&mut initialized), OK);
}

#[test]
fn unknown_references_and_non_finite_values_are_refused_leaving_values_unchanged() {
    let fmu = Fmu::new("values");
    fmu.initialize();
    let mut initialized = null_mut();
    assert_eq!(fmu.get_state(&mut initialized), OK);
    assert_eq!(fmu.set(&[vr("z_ref"), 9999], &[2.0, 1.0]), ERROR);
    assert_error(&fmu, &["fmi2SetReal", "9999"]);
    assert_eq!(value(&fmu, "z_ref"), 0.0, "a refused call set z_ref");
    fmu.assert_in_error_state();
    let kp_z = value(&fmu, "Kp_z");
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        for name in ["psi", "Kp_z"] {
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
    assert_eq!(value(&fmu, "psi"), 0.0);
    assert_eq!(value(&fmu, "Kp_z"), kp_z);
    assert_eq!(fmu.set_state(initialized), OK);
    let mut flag = 0;
    // SAFETY: `flag` is writable; the vr is the argument under test.
    let status = unsafe { (api().get_boolean)(fmu.c, &vr("x"), 1, &mut flag) };
    assert_eq!(status, ERROR, "there are no Boolean variables");
    fmu.assert_in_error_state();
    assert_eq!(fmu.free_state(&mut initialized), OK);
}

#[test]
fn invalid_gains_are_refused_naming_the_parameter() {
    // Outside its declared range [0, 1e6]: refused at once, value kept.
    let fmu = Fmu::new("range");
    assert_eq!(fmu.set(&[vr("Kp_z")], &[-1.0]), ERROR);
    assert_error(
        &fmu,
        &[
            "fmi2SetReal",
            "Kp_z = -1 is outside its range [0, 1000000]",
            "the previous value is kept",
        ],
    );
    assert_eq!(value(&fmu, "Kp_z"), start("Kp_z"));
    fmu.assert_in_error_state();

    // In its range but invalid (u_max = 0): refused at
    // fmi2ExitInitializationMode, fixable.
    let fmu = Fmu::new("gains");
    assert_eq!(fmu.set(&[vr("u_max")], &[0.0]), OK);
    assert_eq!(fmu.setup(0.0, None), OK);
    assert_eq!(fmu.enter(), OK);
    let mut entered = null_mut();
    assert_eq!(fmu.get_state(&mut entered), OK);
    assert_eq!(fmu.exit(), ERROR);
    assert_error(&fmu, &["fmi2ExitInitializationMode", "u_max"]);
    fmu.assert_in_error_state();
    // Back in initialization mode with the state saved there, fixable.
    assert_eq!(fmu.set_state(entered), OK);
    assert_eq!(value(&fmu, "u_max"), 0.0);
    assert_eq!(fmu.set(&[vr("u_max")], &[12.0]), OK);
    assert_eq!(fmu.exit(), OK);
    assert_eq!(fmu.free_state(&mut entered), OK);

    // After initialization: tunable, but refused atomically if invalid.
    let mut initialized = null_mut();
    assert_eq!(fmu.get_state(&mut initialized), OK);
    fmu.importer.clear();
    let names = ["Kp_psi", "u_max"];
    let before: Vec<f64> = names.iter().map(|n| value(&fmu, n)).collect();
    assert_eq!(fmu.set(&vrs(&names), &[3.0, 0.0]), ERROR);
    assert_error(&fmu, &["fmi2SetReal", "u_max"]);
    let after: Vec<f64> = names.iter().map(|n| value(&fmu, n)).collect();
    assert_eq!(
        after, before,
        "a refused change of two gains applied one of them"
    );
    fmu.assert_in_error_state();
    assert_eq!(fmu.set_state(initialized), OK);
    assert_eq!(fmu.free_state(&mut initialized), OK);
    assert_eq!(fmu.set(&vrs(&names), &[3.0, 10.0]), OK);
    assert_eq!(value(&fmu, "u_max"), 10.0);
}

#[test]
fn bad_guidance_settings_are_refused_at_initialization_naming_the_problem() {
    let cases: [(i32, &str, &str, &[&str]); 4] = [
        (1, "", "", &["guidance = 1 needs waypoints"]),
        (1, "0,0,1;5,abc,1", "", &["waypoint 2", "abc"]),
        (1, "0,0", "", &["waypoint 1", "2 coordinates"]),
        (
            1,
            "",
            "no_such_file.csv",
            &["waypoints_file", "no_such_file.csv"],
        ),
    ];
    for (guidance, waypoints, file, parts) in cases {
        let fmu = Fmu::new("guidance");
        assert_eq!(fmu.set_int(vr("guidance"), guidance), OK);
        assert_eq!(fmu.set_str(vr("waypoints"), Some(&cstr(waypoints))), OK);
        assert_eq!(fmu.set_str(vr("waypoints_file"), Some(&cstr(file))), OK);
        assert_eq!(fmu.setup(0.0, None), OK);
        assert_eq!(fmu.enter(), OK);
        let mut entered = null_mut();
        assert_eq!(fmu.get_state(&mut entered), OK);
        assert_eq!(fmu.exit(), ERROR, "{parts:?}");
        assert_error(&fmu, parts);
        fmu.assert_in_error_state();
        // Fixable in initialization mode, restored with fmi2SetFMUstate.
        assert_eq!(fmu.set_state(entered), OK, "{parts:?}");
        assert_eq!(fmu.set_int(vr("guidance"), 1), OK);
        assert_eq!(fmu.set_str(vr("waypoints"), Some(&cstr("1,0,1"))), OK);
        assert_eq!(fmu.exit(), OK, "{parts:?}");
        assert_eq!(fmu.free_state(&mut entered), OK);
    }
    // guidance = 2 is outside the declared range [0, 1]: refused at once by
    // fmi2SetInteger (before: at fmi2ExitInitializationMode), value kept.
    let fmu = Fmu::new("guidance 2");
    assert_eq!(fmu.set_int(vr("guidance"), 2), ERROR);
    assert_error(
        &fmu,
        &[
            "fmi2SetInteger",
            "guidance = 2 is outside its range [0, 1]",
            "the previous value is kept",
        ],
    );
    assert_eq!(fmu.get_int(vr("guidance")), (OK, 0));
    fmu.assert_in_error_state();
    assert_eq!(fmu.reset(), OK);
    assert_eq!(fmu.set_int(vr("guidance"), 1), OK);
    assert_eq!(fmu.set_str(vr("waypoints"), Some(&cstr("1,0,1"))), OK);
    fmu.initialize();
    let fmu = Fmu::new("null string");
    assert_eq!(fmu.set_str(vr("waypoints"), None), ERROR);
    assert_error(&fmu, &["fmi2SetString", "waypoints", "NULL"]);
}

#[test]
fn the_waypoint_file_in_the_resources_is_flown() {
    let fmu = Fmu::new("file");
    assert_eq!(fmu.set_int(vr("guidance"), 1), OK);
    assert_eq!(
        fmu.set_str(vr("waypoints_file"), Some(&cstr("survey_10x6.csv"))),
        OK
    );
    fmu.initialize();
    // At the first waypoint (0, 0, 1.5): it is reached at once, the vehicle
    // steers to the second (10, 0, 1.5) straight north.
    assert_eq!(feed(&fmu, 0.0, 0.02, [0.0; 12]), OK);
    let (status, index) = fmu.get_int(vr("waypoint_index"));
    assert_eq!((status, index), (OK, 1));
    assert_eq!(value(&fmu, "z_d"), 1.5);
    assert!(
        value(&fmu, "psi_d").abs() < 1e-12,
        "psi_d = {}",
        value(&fmu, "psi_d")
    );
    assert!(
        value(&fmu, "u3") > 0.0,
        "the vertical thruster pushes down toward 1.5 m"
    );
}

#[test]
fn manual_references_drive_the_thrusters_with_the_signs_of_the_plant() {
    let fmu = Fmu::new("signs");
    fmu.initialize();
    assert_eq!(
        fmu.set(&vrs(&["z_ref", "psi_ref", "u_ref"]), &[2.0, 0.5, 0.3]),
        OK
    );
    assert_eq!(feed(&fmu, 0.0, 0.02, [0.0; 12]), OK);
    let u: Vec<f64> = COMMANDS.iter().map(|n| value(&fmu, n)).collect();
    assert!(u[2] > 0.0, "deeper reference: u3 = {} must push down", u[2]);
    assert!(
        u[0] > u[1],
        "starboard turn: u1 = {} must exceed u2 = {}",
        u[0],
        u[1]
    );
    assert!(
        u[0] + u[1] > 0.0,
        "forward reference: common mode {} > 0",
        u[0] + u[1]
    );
    for x in &u {
        assert!(x.abs() <= 12.0, "{u:?} exceeds u_max");
    }
}

#[test]
fn fmu_states_reproduce_the_run_also_serialized_into_another_instance() {
    let a = guided("a", "0,0,1;10,0,1;10,4,1");
    let mut t = 0.0;
    for k in 0..50 {
        assert_eq!(feed(&a, t, 0.02, measurement(k)), OK);
        t += 0.02;
    }
    let mut state = null_mut();
    assert_eq!(a.get_state(&mut state), OK);
    let bytes = a.serialize(state).expect("serialized");
    let outputs = ["u1", "u2", "u3", "psi_d", "z_d", "u_d", "cross_track_error"];
    let run = |fmu: &Fmu, t0: f64| -> Vec<u64> {
        let mut out = Vec::new();
        let mut t = t0;
        for k in 50..150 {
            assert_eq!(feed(fmu, t, 0.02, measurement(k)), OK);
            t += 0.02;
            out.extend(outputs.iter().map(|n| value(fmu, n).to_bits()));
            out.push(fmu.get_int(vr("waypoint_index")).1 as u64);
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
    let (_, waypoints) = b.get_str(vr("waypoints"));
    assert_eq!(waypoints.as_deref(), Some("0,0,1;10,0,1;10,4,1"));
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
    let fmu = guided("bytes", "0,0,1;5,5,1");
    assert_eq!(feed(&fmu, 0.0, 0.02, measurement(3)), OK);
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
    // A pointer that is not one of its states.
    let mut foreign = 0x1234_usize as FmuState;
    assert_eq!(fmu.set_state(foreign), ERROR);
    assert_eq!(fmu.free_state(&mut foreign), ERROR);
    // A too small buffer.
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
    assert_eq!(feed(&fmu, 0.02, 0.02, measurement(4)), OK);
    assert_eq!(fmu.free_state(&mut state), OK);
}

/// `bytes` with the `f64` at body offset `at` replaced and the checksum
/// recomputed: a state that passes the envelope's CRC, so only the
/// controller's own checks can refuse it.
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
fn forged_states_with_a_valid_checksum_are_refused_by_the_controllers_own_checks() {
    // Guidance through two waypoints, after some steps, so every part of
    // the encoding is populated.
    let fmu = guided("forged", "0,0,1;5,5,1");
    let mut t = 0.0;
    for k in 0..40 {
        assert_eq!(feed(&fmu, t, 0.02, measurement(k)), OK);
        t += 0.02;
    }
    let mut state = null_mut();
    assert_eq!(fmu.get_state(&mut state), OK);
    let good = fmu.serialize(state).expect("serialized");
    // Body layout (controller/src/fmu.rs, encode): 15 settings, 15 inputs,
    // 7 outputs, waypoint_index, time, guidance, station_keeping, the
    // waypoint count n, 3n waypoint coordinates, 13 controller-state values
    // (depth integral first, held heading last), then the two strings.
    let f = |i: usize| 8 * i;
    let n = 2;
    let state_at = f(15 + 15 + 7 + 5 + 3 * n);
    // The forging itself is sound: the unchanged value is accepted.
    let mut slot = null_mut();
    assert_eq!(fmu.deserialize(&forged(&good, f(9), 12.0), &mut slot), OK);
    assert_eq!(fmu.free_state(&mut slot), OK);
    let cases: [(&str, usize, f64, &[&str]); 7] = [
        ("u_max = -1", f(9), -1.0, &["u_max"]),
        ("an input NaN", f(15), f64::NAN, &["non-finite"]),
        ("waypoint_index 99", f(37), 99.0, &["waypoint_index 99"]),
        ("guidance = 5", f(39), 5.0, &["guidance"]),
        ("station_keeping = 7", f(40), 7.0, &["guidance settings"]),
        ("depth integral 1e6 V", state_at, 1e6, &["depth integral"]),
        (
            "held heading 10 rad",
            state_at + f(12),
            10.0,
            &["held heading"],
        ),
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
fn lowering_u_max_after_initialization_bounds_integrals_and_commands() {
    let fmu = Fmu::new("u_max");
    fmu.initialize();
    // A 0.1 m depth error: 8 V proportional, and the integral grows until
    // the sum saturates at 12 V (then conditional integration freezes it at
    // about 4 V).
    assert_eq!(fmu.set(&[vr("z_ref")], &[0.1]), OK);
    let mut t = 0.0;
    for _ in 0..2000 {
        assert_eq!(feed(&fmu, t, 0.02, [0.0; 12]), OK);
        t += 0.02;
    }
    assert_eq!(value(&fmu, "u3"), 12.0);
    assert_eq!(fmu.set(&[vr("u_max")], &[3.0]), OK);
    // A state saved now is restorable: the integral was clamped to the new
    // limit at once (a 4 V integral under u_max = 3 V would be refused as
    // inconsistent by fmi2DeSerializeFMUstate).
    let mut state = null_mut();
    assert_eq!(fmu.get_state(&mut state), OK);
    let bytes = fmu.serialize(state).expect("serialized");
    let mut copy = null_mut();
    assert_eq!(fmu.deserialize(&bytes, &mut copy), OK);
    // With the error gone, the integral alone gives at most 3 V.
    assert_eq!(fmu.set(&[vr("z_ref")], &[0.0]), OK);
    assert_eq!(feed(&fmu, t, 0.02, [0.0; 12]), OK);
    let u3 = value(&fmu, "u3");
    assert!(u3.abs() <= 3.0, "u3 = {u3} beyond the lowered u_max");
    assert!(
        u3 > 2.9,
        "u3 = {u3}: the wound-up integral should still push at 3 V"
    );
    assert_eq!(fmu.free_state(&mut copy), OK);
    assert_eq!(fmu.free_state(&mut state), OK);
}

#[test]
fn a_long_random_call_sequence_never_takes_the_host_down() {
    let mut rng = Lcg(0xc0_ffee);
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
                6 => fmu.set_int(vr("guidance"), i32::from(pick % 3)),
                7 => fmu.set_str(
                    vr("waypoints"),
                    Some(&cstr(&format!("{x},1,{};0,0,1", x / 7.0))),
                ),
                8 => fmu.set(&vrs(&MEASUREMENTS), &measurement(pick as usize)),
                9 => fmu.terminate(),
                10 if round % 2 == 0 => {
                    t = 0.0;
                    fmu.reset()
                }
                _ => fmu.set(&[vr("los_lookahead")], &[x]),
            };
            assert!((0..=5).contains(&status), "status {status}");
            statuses[status as usize] += 1;
            if status == OK && pick % 12 == 3 {
                assert_eq!(fmu.get_state(&mut saved), OK);
                saved_t = t;
            }
            // Every output is finite whenever it can be read.
            let (s, values) = fmu.get(&vrs(&["u1", "u2", "u3", "u_max"]));
            if s == OK {
                let limit = values[3];
                assert!(
                    values[..3]
                        .iter()
                        .all(|v| v.is_finite() && v.abs() <= limit.max(0.0)),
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
fn model_exchange_is_refused_and_its_functions_too() {
    let importer = Importer::new();
    let c = importer.instantiate(Some(c"me"), MODEL_EXCHANGE, Some(&guid()), false);
    assert!(
        c.is_null(),
        "the controller has no Model Exchange interface"
    );
    assert!(importer
        .error_with(&[
            "fmi2Instantiate",
            "fmi2ModelExchange",
            "supports only Co-Simulation"
        ])
        .is_some());
    let fmu = Fmu::new("cs");
    fmu.initialize();
    assert_eq!(fmu.read_array(api().get_derivatives, 0).0, ERROR);
    assert!(fmu
        .importer
        .error_with(&["fmi2GetDerivatives is a Model Exchange function"])
        .is_some());
    let (status, _) = fmu.directional(&[vr("u1")], &[vr("x")], &[1.0]);
    assert_eq!(status, ERROR);
    assert!(fmu
        .importer
        .error_with(&["providesDirectionalDerivative=\"false\""])
        .is_some());
}

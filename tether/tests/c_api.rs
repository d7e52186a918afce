//! The tether FMU as an importer sees it: `target/<profile>/libamc_rov_tether.so`
//! loaded with `libloading` through the loader shared with the plant's and
//! the controller's tests (`tests/loader`), every call made through the C
//! function pointers.
//!
//! The plant's and the controller's hardening checks, applied to the
//! tether: the model description and the binary agree on every variable;
//! the calling sequence, NULL pointers, unknown value references,
//! non-finite values and fixed parameters after initialization are refused,
//! leaving the instance in state Error (FMI 2.0.4 §2.1.3), from which
//! fmi2Reset or fmi2SetFMUstate make it usable again; parameters outside
//! their declared range are refused when set, other bad parameters at
//! initialization, with a message naming the parameter; FMU states round-trip (also serialized, across instances) and
//! corrupt ones are refused; a long random call sequence never crashes the
//! host.
//!
//! Build the library first: `cargo build --release -p amc_rov_tether` for
//! `cargo test --release`.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

#[path = "../../tests/loader/mod.rs"]
mod loader;

use loader::*;
use std::ptr::{null, null_mut};

const MOTION: [&str; 6] = ["att_n", "att_e", "att_d", "att_vn", "att_ve", "att_vd"];
const FORCES: [&str; 3] = ["F_ext_n", "F_ext_e", "F_ext_d"];

fn assert_error(fmu: &Fmu, parts: &[&str]) {
    assert!(
        fmu.importer.error_with(parts).is_some(),
        "no error log containing {parts:?}; the log holds {:#?}",
        fmu.importer.entries()
    );
}

/// The declared `[min, max]` of `name` in the model description, as the
/// layer's range message writes it.
fn declared_range(name: &str) -> String {
    let xml = model_description();
    let at = xml
        .find(&format!("name=\"{name}\""))
        .unwrap_or_else(|| panic!("no variable {name}"));
    let chunk = &xml[at..at + xml[at..].find("</ScalarVariable>").unwrap()];
    let attr = |key: &str| -> f64 {
        let from = chunk.find(&format!(" {key}=\"")).expect(key) + key.len() + 3;
        let len = chunk[from..].find('"').unwrap();
        chunk[from..from + len].parse().unwrap()
    };
    format!("[{}, {}]", attr("min"), attr("max"))
}

fn value(fmu: &Fmu, name: &str) -> f64 {
    let (status, v) = fmu.get(&[vr(name)]);
    assert_eq!(status, OK, "fmi2GetReal({name})");
    v[0]
}

/// The vehicle end's motion at step `k`: a surge of 0.5 m at 0.6 rad/s
/// about the start position (12, 0, 8).
fn motion(k: usize) -> [f64; 6] {
    let t = k as f64 * 0.02;
    [
        12.0 + 0.5 * (0.6 * t).sin(),
        0.0,
        8.0,
        0.3 * (0.6 * t).cos(),
        0.0,
        0.0,
    ]
}

fn feed(fmu: &Fmu, t: f64, k: usize) -> i32 {
    assert_eq!(fmu.set(&vrs(&MOTION), &motion(k)), OK);
    fmu.step(t, 0.02)
}

#[test]
fn the_model_description_and_the_binary_agree_on_every_variable() {
    let fmu = Fmu::new("description");
    assert_eq!(fmu.setup(0.0, None), OK);
    assert_eq!(fmu.enter(), OK);
    let vars = variables();
    // 15 inputs, 13 outputs (F_end since issue 22), 153 node coordinates,
    // substeps and reshapes, 14 Real and 4 Integer parameters (coupling and
    // force_output since issue 22).
    assert_eq!(vars.len(), 15 + 13 + 153 + 2 + 14 + 4);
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
    for probe in 0..1200u32 {
        let declared = |kind: &str| vars.iter().any(|v| v.vr == probe && v.kind == kind);
        let (real, _) = fmu.get(&[probe]);
        let (int, _) = fmu.get_int(probe);
        assert_eq!(real == OK, declared("Real"), "Real vr {probe}");
        assert_eq!(int == OK, declared("Integer"), "Integer vr {probe}");
    }
}

#[test]
fn after_initialization_the_outputs_are_the_initial_shapes() {
    let fmu = Fmu::new("shape");
    fmu.initialize();
    // The default line: 20 segments between (0, 0, 0) and (12, 0, 8).
    let first = [
        value(&fmu, "node_0_n"),
        value(&fmu, "node_0_e"),
        value(&fmu, "node_0_d"),
    ];
    assert_eq!(first, [0.0, 0.0, 0.0]);
    let last = [
        value(&fmu, "node_20_n"),
        value(&fmu, "node_20_e"),
        value(&fmu, "node_20_d"),
    ];
    assert_eq!(last, [12.0, 0.0, 8.0]);
    // Nodes past `segments` report the vehicle end.
    for i in 21..=50 {
        let p = [
            value(&fmu, &format!("node_{i}_n")),
            value(&fmu, &format!("node_{i}_e")),
            value(&fmu, &format!("node_{i}_d")),
        ];
        assert_eq!(p, last, "node {i}");
    }
    // Every segment starts at its unstretched 1 m (the slack initial shape).
    let mut stretched = 0.0;
    for i in 0..20 {
        let a: Vec<f64> = ["n", "e", "d"]
            .iter()
            .map(|x| value(&fmu, &format!("node_{i}_{x}")))
            .collect();
        let b: Vec<f64> = ["n", "e", "d"]
            .iter()
            .map(|x| value(&fmu, &format!("node_{}_{x}", i + 1)))
            .collect();
        let l = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2) + (b[2] - a[2]).powi(2)).sqrt();
        assert!((l - 1.0).abs() < 1e-9, "segment {i}: {l} m");
        stretched += l;
    }
    assert!((value(&fmu, "stretched_length") - stretched).abs() < 1e-12);
    assert_eq!(value(&fmu, "payout_length"), 20.0);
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
    let one = vr("att_n");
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
    assert_eq!(feed(&fmu, 0.0, 0), OK);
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
    assert_eq!(feed(&fmu, 0.0, 0), OK);
    assert_eq!(fmu.free_state(&mut initialized), OK);
}

#[test]
fn unknown_references_and_non_finite_values_are_refused_leaving_values_unchanged() {
    let fmu = Fmu::new("values");
    fmu.initialize();
    let mut initialized = null_mut();
    assert_eq!(fmu.get_state(&mut initialized), OK);
    assert_eq!(fmu.set(&[vr("current_n"), 9999], &[0.5, 1.0]), ERROR);
    assert_error(&fmu, &["fmi2SetReal", "9999"]);
    assert_eq!(
        value(&fmu, "current_n"),
        0.0,
        "a refused call set current_n"
    );
    fmu.assert_in_error_state();
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        assert_eq!(fmu.set_state(initialized), OK);
        fmu.importer.clear();
        assert_eq!(fmu.set(&[vr("att_n")], &[bad]), ERROR, "{bad}");
        assert_error(&fmu, &["fmi2SetReal", "att_n"]);
        if bad.is_nan() {
            assert_error(&fmu, &["fmi2SetReal", "att_n", "NaN"]);
        }
        fmu.assert_in_error_state();
    }
    assert_eq!(value(&fmu, "att_n"), 12.0);
    assert_eq!(fmu.free_state(&mut initialized), OK);
}

#[test]
fn bad_parameters_are_refused_at_initialization_naming_the_parameter() {
    // Outside the declared range: refused at once by fmi2SetReal /
    // fmi2SetInteger (before: at fmi2ExitInitializationMode, with the
    // model's own message), the previous value kept.
    let reals: [(&str, f64); 8] = [
        ("EA", 0.0),
        ("EA", -5.0),
        ("length", 0.0),
        ("diameter", -0.01),
        ("Cdn", -1.0),
        ("Can", -0.5),
        ("rho", -1000.0),
        ("seabed_stiffness", -1.0),
    ];
    for (name, bad) in reals {
        let fmu = Fmu::new("bad");
        assert_eq!(fmu.set(&[vr(name)], &[bad]), ERROR, "{name} = {bad}");
        let what = format!(
            "{name} = {bad} is outside its range {}",
            declared_range(name)
        );
        assert_error(&fmu, &["fmi2SetReal", &what, "the previous value is kept"]);
        assert_eq!(value(&fmu, name), start(name), "{name}");
        fmu.assert_in_error_state();
        // Usable again after fmi2Reset.
        assert_eq!(fmu.reset(), OK);
        fmu.initialize();
        assert_eq!(feed(&fmu, 0.0, 0), OK, "{name}");
    }
    let integers: [(&str, i32); 4] = [
        ("segments", 0),
        ("segments", -3),
        ("segments", 51),
        ("seabed_contact", 2),
    ];
    for (name, bad) in integers {
        let fmu = Fmu::new("bad");
        assert_eq!(fmu.set_int(vr(name), bad), ERROR, "{name} = {bad}");
        let what = format!(
            "{name} = {bad} is outside its range {}",
            declared_range(name)
        );
        assert_error(
            &fmu,
            &["fmi2SetInteger", &what, "the previous value is kept"],
        );
        assert_eq!(fmu.get_int(vr(name)), (OK, start(name) as i32), "{name}");
        fmu.assert_in_error_state();
    }
    // In range but invalid: refused at fmi2ExitInitializationMode with the
    // model's message, fixable in initialization mode.
    let fmu = Fmu::new("bad");
    let name = "mass_per_length";
    assert_eq!(fmu.set(&[vr(name)], &[0.0]), OK);
    assert_eq!(fmu.setup(0.0, None), OK);
    assert_eq!(fmu.enter(), OK);
    let mut entered = null_mut();
    assert_eq!(fmu.get_state(&mut entered), OK);
    assert_eq!(fmu.exit(), ERROR, "{name} = 0");
    assert_error(
        &fmu,
        &[
            "fmi2ExitInitializationMode",
            "mass_per_length = 0 must be positive",
        ],
    );
    fmu.assert_in_error_state();
    assert_eq!(fmu.set_state(entered), OK);
    assert_eq!(value(&fmu, name), 0.0);
    assert_eq!(fmu.set(&[vr(name)], &[start(name)]), OK);
    assert_eq!(fmu.exit(), OK, "{name} restored");
    assert_eq!(feed(&fmu, 0.0, 0), OK);
    assert_eq!(fmu.free_state(&mut entered), OK);
}

#[test]
fn a_step_beyond_the_substep_limit_is_refused_and_set_fmu_state_makes_the_instance_usable_again() {
    let fmu = Fmu::new("long");
    fmu.initialize();
    let mut initialized = null_mut();
    assert_eq!(fmu.get_state(&mut initialized), OK);
    let fingerprint = fmu.fingerprint().expect("fingerprint");
    // The default line needs ~85 substeps per 0.02 s: 10^6 are 235 s.
    assert_eq!(fmu.step(0.0, 1000.0), ERROR);
    assert_error(&fmu, &["fmi2DoStep", "substeps", "1000000"]);
    // Nothing moved (the time, the line, the outputs): only the state is Error.
    let now = fmu
        .fingerprint()
        .expect("fmi2GetFMUstate works in state Error");
    assert_eq!(
        state_body(&now),
        state_body(&fingerprint),
        "the refused step changed the instance"
    );
    assert_ne!(now, fingerprint, "the calling-sequence state is Error");
    fmu.assert_in_error_state();
    assert_eq!(fmu.set_state(initialized), OK);
    assert_eq!(fmu.fingerprint(), Some(fingerprint));
    assert_eq!(fmu.time(), Some(0.0));
    assert_eq!(fmu.free_state(&mut initialized), OK);
    assert_eq!(feed(&fmu, 0.0, 0), OK);
    let (status, n) = fmu.get_int(vr("substeps"));
    assert_eq!(status, OK);
    assert!((50..200).contains(&n), "{n} substeps per 0.02 s");
}

#[test]
fn the_seabed_holds_a_heavy_line_up() {
    // A heavy line (0.3 kg/m) laid between two ends on a seabed at 10 m:
    // with contact on, no node sinks more than the contact's static
    // penetration below the seabed; without, the line sags below it.
    let lowest = |contact: i32| {
        let fmu = Fmu::new("bed");
        assert_eq!(fmu.set_int(vr("seabed_contact"), contact), OK);
        let names = ["seabed_depth", "mass_per_length", "att_n", "att_d", "top_d"];
        assert_eq!(fmu.set(&vrs(&names), &[10.0, 0.3, 12.0, 10.0, 10.0]), OK);
        fmu.initialize();
        for k in 0..1500 {
            assert_eq!(fmu.step(k as f64 * 0.02, 0.02), OK);
        }
        (0..=20)
            .map(|i| value(&fmu, &format!("node_{i}_d")))
            .fold(f64::MIN, f64::max)
    };
    // Wet weight 2.50 N/m on 3e6 Pa/m x 7.6 mm: 0.11 mm static penetration.
    let with = lowest(1);
    assert!(with < 10.0 + 1e-3, "lowest node at {with} m");
    let without = lowest(0);
    assert!(without > 11.0, "lowest node at {without} m");
}

#[test]
fn fmu_states_reproduce_the_run_also_serialized_into_another_instance() {
    let a = Fmu::new("a");
    assert_eq!(a.set(&[vr("current_e")], &[0.3]), OK);
    a.initialize();
    let mut t = 0.0;
    for k in 0..50 {
        assert_eq!(feed(&a, t, k), OK);
        t += 0.02;
    }
    let mut state = null_mut();
    assert_eq!(a.get_state(&mut state), OK);
    let bytes = a.serialize(state).expect("serialized");
    let outputs = ["F_ext_n", "F_ext_e", "F_ext_d", "tension_top", "node_7_e"];
    let run = |fmu: &Fmu, t0: f64| -> Vec<u64> {
        let mut out = Vec::new();
        let mut t = t0;
        for k in 50..150 {
            assert_eq!(feed(fmu, t, k), OK);
            t += 0.02;
            out.extend(outputs.iter().map(|n| value(fmu, n).to_bits()));
        }
        out
    };
    let first = run(&a, t);
    assert!(first.iter().any(|&b| f64::from_bits(b) != 0.0));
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
    assert_eq!(value(&b, "current_e"), 0.3);
    assert_eq!(
        run(&b, t),
        first,
        "the serialized state did not reproduce the run"
    );
    assert_eq!(b.free_state(&mut restored), OK);
    assert_eq!(a.free_state(&mut state), OK);
}

#[test]
fn corrupt_or_truncated_fmu_states_are_refused() {
    let fmu = Fmu::new("bytes");
    fmu.initialize();
    assert_eq!(feed(&fmu, 0.0, 3), OK);
    let mut state = null_mut();
    assert_eq!(fmu.get_state(&mut state), OK);
    let good = fmu.serialize(state).expect("serialized");
    let before = value(&fmu, "F_ext_n");
    for cut in [0, 8, good.len() / 2, good.len() - 1] {
        let mut slot = null_mut();
        assert_eq!(
            fmu.deserialize(&good[..cut], &mut slot),
            ERROR,
            "cut at {cut}"
        );
    }
    let mut longer = good.clone();
    longer.push(0);
    let mut slot = null_mut();
    assert_eq!(fmu.deserialize(&longer, &mut slot), ERROR);
    for i in (0..good.len()).step_by(97) {
        let mut bad = good.clone();
        bad[i] ^= 0x40;
        let mut slot = null_mut();
        assert_eq!(fmu.deserialize(&bad, &mut slot), ERROR, "byte {i} flipped");
    }
    assert_eq!(value(&fmu, "F_ext_n"), before);
    fmu.assert_in_error_state();
    assert_eq!(
        fmu.serialize(state),
        Some(good),
        "a refusal changed the saved state"
    );
    assert_eq!(fmu.set_state(state), OK);
    assert_eq!(feed(&fmu, 0.02, 4), OK);
    assert_eq!(fmu.free_state(&mut state), OK);
}

#[test]
fn a_long_random_call_sequence_never_takes_the_host_down() {
    let mut rng = Lcg(0x7e7e_7e7e);
    let mut statuses = [0usize; 6];
    for round in 0..10 {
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
                4 => fmu.set(&[vr_any], &[x]),
                5 => fmu.get(&[vr_any]).0,
                6 => fmu.set_int(vr("segments"), i32::from(pick % 60) - 5),
                7 => fmu.set(&vrs(&MOTION), &motion(pick as usize)),
                8 => fmu.terminate(),
                9 if round % 2 == 0 => {
                    t = 0.0;
                    fmu.reset()
                }
                _ => fmu.set(&[vr("EA")], &[x * 1000.0]),
            };
            assert!((0..=5).contains(&status), "status {status}");
            statuses[status as usize] += 1;
            if status == OK && pick % 11 == 3 {
                assert_eq!(fmu.get_state(&mut saved), OK);
                saved_t = t;
            }
            let (s, values) = fmu.get(&vrs(&FORCES));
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
        statuses[OK as usize] > 500,
        "too few successful calls: {statuses:?}"
    );
    assert!(
        statuses[ERROR as usize] > 50,
        "too few refusals exercised: {statuses:?}"
    );
}

#[test]
fn model_exchange_is_refused() {
    let importer = Importer::new();
    let c = importer.instantiate(Some(c"me"), MODEL_EXCHANGE, Some(&guid()), false);
    assert!(c.is_null(), "the tether has no Model Exchange interface");
    assert!(importer
        .error_with(&["fmi2Instantiate", "supports only Co-Simulation"])
        .is_some());
}

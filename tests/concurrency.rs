//! Instances are independent: 8 threads × 100 instances stepping at once give
//! bit-identical results to the same runs done one after another, for
//! Co-Simulation instances (`fmi2DoStep`) and for Model Exchange instances
//! integrated by the importer (an RK4 loop over `fmi2SetContinuousStates` /
//! `fmi2GetDerivatives`, then a directional derivative).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

mod common;
mod parallel;
use common::*;

/// Runs instance `k` of a batch for 2 s and returns its outputs' bits.
fn run(k: usize) -> Vec<u64> {
    let mut s = Slave::new(&format!("rov{k}"), &[(vr("X_uu"), -20.0 - k as f64 * 0.01)]);
    // The voltages and the current (the first six inputs).
    let inputs = &input_vrs()[..6];
    let outputs = output_vrs();
    let mut values = vec![0.0; outputs.len()];
    let kf = k as f64;
    for step in 0..200 {
        let t = step as f64 * 0.01;
        s.set(
            inputs,
            &[
                12.0 * (0.1 * kf + t).sin(),
                10.0,
                -5.0 + 0.01 * kf,
                0.1,
                -0.05,
                0.0,
            ],
        );
        s.step(0.01);
    }
    s.get(&outputs, &mut values);
    values.iter().map(|v| v.to_bits()).collect()
}

#[test]
fn eight_threads_of_a_hundred_instances_match_the_serial_runs_bit_for_bit() {
    const THREADS: usize = 8;
    const PER_THREAD: usize = 100;
    parallel::assert_threads_match_serial(THREADS, PER_THREAD, run);
    // Read by tools/reliability.py (run with --nocapture).
    println!(
        "concurrency: {THREADS} threads x {PER_THREAD} instances x 200 steps bit-identical to the serial runs"
    );
}

/// Model Exchange instance `k` of a batch, integrated for 2 s by the
/// importer's RK4 (h = 10 ms, 800 `fmi2GetDerivatives`), then its outputs,
/// states, derivatives and the column `∂der(x)/∂u1` of the Jacobian, as bits.
fn run_model_exchange(k: usize) -> Vec<u64> {
    let me = Me::new(&format!("me{k}"), &[(vr("X_uu"), -20.0 - k as f64 * 0.01)]);
    // The voltages and the current (the first six inputs).
    let inputs = &input_vrs()[..6];
    let outputs = output_vrs();
    let kf = k as f64;
    let h = 0.01;
    for step in 0..200 {
        let t = step as f64 * h;
        me.set(
            inputs,
            &[
                12.0 * (0.1 * kf + t).sin(),
                10.0,
                -5.0 + 0.01 * kf,
                0.1,
                -0.05,
                0.0,
            ],
        );
        me.rk4_step(t, h);
    }
    let mut y = vec![0.0; outputs.len()];
    me.get(&outputs, &mut y);
    let (mut x, mut dx) = ([0.0; NX], [0.0; NX]);
    me.states(&mut x);
    me.derivatives(&mut dx);
    let mut column = [0.0; NX];
    me.directional(&derivative_vrs(), &[vr("u1")], &[1.0], &mut column);
    assert!(
        y.iter()
            .chain(&x)
            .chain(&dx)
            .chain(&column)
            .all(|v| v.is_finite()),
        "run {k}: {y:?} {x:?} {dx:?} {column:?}"
    );
    // The thrusters pushed the vehicle forward (north).
    assert!(x[0] > 0.0, "run {k}: x = {}", x[0]);
    y.iter()
        .chain(&x)
        .chain(&dx)
        .chain(&column)
        .map(|v| v.to_bits())
        .collect()
}

#[test]
fn eight_threads_of_a_hundred_model_exchange_instances_match_the_serial_runs_bit_for_bit() {
    const THREADS: usize = 8;
    const PER_THREAD: usize = 100;
    parallel::assert_threads_match_serial(THREADS, PER_THREAD, run_model_exchange);
    // Read by tools/reliability.py (run with --nocapture).
    println!(
        "concurrency (Model Exchange): {THREADS} threads x {PER_THREAD} instances x 200 RK4 steps (fmi2GetDerivatives/fmi2SetContinuousStates) bit-identical to the serial runs"
    );
}

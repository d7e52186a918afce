//! Instances are independent: 8 threads × 100 instances stepping at once give
//! bit-identical results to the same runs done one after another.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

mod common;
mod parallel;
use common::*;

/// Runs instance `k` of a batch for 2 s and returns its outputs' bits.
fn run(k: usize) -> Vec<u64> {
    let mut s = Slave::new(&format!("rov{k}"), &[(vr("X_uu"), -20.0 - k as f64 * 0.01)]);
    let inputs = input_vrs();
    let outputs = output_vrs();
    let mut values = vec![0.0; outputs.len()];
    let kf = k as f64;
    for step in 0..200 {
        let t = step as f64 * 0.01;
        s.set(
            &inputs,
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

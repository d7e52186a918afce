//! Instances are independent: the same runs made on several threads at once
//! and one after another must agree bit for bit. Shared by the plant
//! (`tests/concurrency.rs`) and the controller (`controller/tests/in_process.rs`).
#![allow(clippy::unwrap_used, missing_docs)]

/// Runs `run(k)` for `k` in `0..threads * per_thread`, serially and then
/// with `threads` threads of `per_thread` runs each, and asserts the results
/// are equal run by run and not all the same (so the check is not trivially
/// true).
pub fn assert_threads_match_serial(threads: usize, per_thread: usize, run: fn(usize) -> Vec<u64>) {
    let serial: Vec<Vec<u64>> = (0..threads * per_thread).map(run).collect();
    let parallel: Vec<Vec<u64>> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..threads)
            .map(|t| {
                scope.spawn(move || {
                    (0..per_thread)
                        .map(|i| run(t * per_thread + i))
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().unwrap())
            .collect()
    });
    assert_eq!(serial.len(), parallel.len());
    for (k, (a, b)) in serial.iter().zip(&parallel).enumerate() {
        assert_eq!(a, b, "run {k} differs between serial and threaded runs");
    }
    assert_ne!(
        serial[0],
        serial[threads * per_thread - 1],
        "the runs do not depend on k"
    );
}

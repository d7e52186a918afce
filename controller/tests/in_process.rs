//! The controller's C API called in-process (the exports of the rlib), for
//! two checks the plant has too: the hot path (set the measurement, step,
//! read the commands) makes no heap allocation, counted with a global
//! allocator; and instances are independent: 8 threads × 50 instances give
//! bit-identical commands to the same runs one after another.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

use amc_rov_pid::fmi::types::*;
use amc_rov_pid::fmi::*;
use amc_rov_pid::fmu::GUID;
use std::ffi::CString;
use std::ptr::{null, null_mut};

#[path = "../../tests/counting_alloc/mod.rs"]
mod counting_alloc;
#[path = "../../tests/parallel/mod.rs"]
mod parallel;

use counting_alloc::allocations;

const OK: fmi2Status = fmi2Status::fmi2OK;
/// x … r (value references 1–12).
const MEASUREMENT: [u32; 12] = [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12];
/// u1, u2, u3, psi_d, z_d, u_d, cross_track_error.
const COMMANDS: [u32; 7] = [101, 102, 103, 111, 112, 113, 114];

/// One in-process instance, LOS-guided through `waypoints`, initialized.
struct Controller {
    c: fmi2Component,
    _callbacks: Box<fmi2CallbackFunctions>,
    t: f64,
}

impl Controller {
    fn new(name: &str, waypoints: &str) -> Controller {
        let callbacks = Box::new(fmi2CallbackFunctions {
            logger: None,
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: null_mut(),
        });
        let name = CString::new(name).unwrap();
        let guid = CString::new(GUID).unwrap();
        let text = CString::new(waypoints).unwrap();
        // SAFETY: valid strings and callbacks that outlive the instance.
        let c =
            unsafe { fmi2Instantiate(name.as_ptr(), 1, guid.as_ptr(), null(), &*callbacks, 0, 0) };
        assert!(!c.is_null());
        // SAFETY: a live instance; the arrays hold one element each.
        unsafe {
            assert_eq!(fmi2SetInteger(c, &301, 1, &1), OK);
            assert_eq!(fmi2SetString(c, &401, 1, &text.as_ptr()), OK);
            assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), OK);
            assert_eq!(fmi2EnterInitializationMode(c), OK);
            assert_eq!(fmi2ExitInitializationMode(c), OK);
        }
        Controller {
            c,
            _callbacks: callbacks,
            t: 0.0,
        }
    }

    /// Sets the measurement, steps 20 ms, reads the commands into `out`.
    fn step(&mut self, measurement: &[f64; 12], out: &mut [f64; 7]) -> i32 {
        let mut index = -1;
        // SAFETY: a live instance; every array is as long as announced.
        unsafe {
            assert_eq!(
                fmi2SetReal(self.c, MEASUREMENT.as_ptr(), 12, measurement.as_ptr()),
                OK
            );
            assert_eq!(fmi2DoStep(self.c, self.t, 0.02, 1), OK);
            assert_eq!(
                fmi2GetReal(self.c, COMMANDS.as_ptr(), 7, out.as_mut_ptr()),
                OK
            );
            assert_eq!(fmi2GetInteger(self.c, &121, 1, &mut index), OK);
        }
        self.t += 0.02;
        index
    }
}

impl Drop for Controller {
    fn drop(&mut self) {
        // SAFETY: freed once; the callbacks are dropped after it.
        unsafe { fmi2FreeInstance(self.c) }
    }
}

/// A vehicle that moves as commanded, crudely: enough to exercise the
/// guidance (waypoint switches) with a reproducible measurement.
fn measurement(k: usize, seed: f64) -> [f64; 12] {
    let t = k as f64 * 0.02;
    let psi = (0.3 * t + seed).sin();
    [
        0.25 * t * psi.cos(),
        0.25 * t * psi.sin(),
        1.0 + 0.1 * (0.2 * t).sin(),
        0.01,
        -0.01,
        psi,
        0.25,
        0.0,
        0.01,
        0.0,
        0.0,
        0.3 * (0.3 * t + seed).cos(),
    ]
}

#[test]
fn setting_the_measurement_stepping_and_reading_the_commands_do_not_allocate() {
    let mut ctl = Controller::new("hot", "0,0,1;3,0,1;3,3,1;0,3,1");
    let mut out = [0.0; 7];
    ctl.step(&measurement(0, 0.0), &mut out);
    let before = allocations();
    let mut last = 0;
    for k in 1..3000 {
        last = last.max(ctl.step(&measurement(k, 0.0), &mut out));
    }
    let made = allocations() - before;
    assert_eq!(
        made, 0,
        "{made} heap allocations in 3000 steps of the hot path"
    );
    // The steps ran the guidance: the commands are finite and within u_max,
    // and the vehicle model got past the first waypoints.
    assert!(out.iter().all(|v| v.is_finite()), "{out:?}");
    assert!(out[..3].iter().all(|v| v.abs() <= 12.0), "{out:?}");
    assert!(last >= 1, "never switched waypoints (index {last})");
}

/// The command bits of instance `k` over 10 s.
fn run(k: usize) -> Vec<u64> {
    let seed = k as f64 * 0.01;
    let mut ctl = Controller::new(&format!("pid{k}"), "0,0,1;3,0,1;3,3,1");
    let mut out = [0.0; 7];
    let mut bits = Vec::new();
    for step in 0..500 {
        let index = ctl.step(&measurement(step, seed), &mut out);
        bits.extend(out.iter().map(|v| v.to_bits()));
        bits.push(index as u64);
    }
    bits
}

#[test]
fn eight_threads_of_fifty_instances_match_the_serial_runs_bit_for_bit() {
    parallel::assert_threads_match_serial(8, 50, run);
}

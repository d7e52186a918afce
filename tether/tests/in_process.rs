//! The tether's C API called in-process (the exports of the rlib): the hot
//! path — set the vehicle end's motion and the current, step, read the
//! forces and every node, save and restore an FMU state — makes no heap
//! allocation, counted with the workspace's counting global allocator.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

use amc_rov_tether::fmi::types::*;
use amc_rov_tether::fmi::*;
use amc_rov_tether::fmu::GUID;
use amc_rov_tether::variables::vr;
use std::ffi::CString;
use std::ptr::{null, null_mut};

#[path = "../../tests/counting_alloc/mod.rs"]
mod counting_alloc;

use counting_alloc::allocations;

const OK: fmi2Status = fmi2Status::fmi2OK;

#[test]
fn stepping_reading_every_output_and_restoring_a_state_do_not_allocate() {
    let callbacks = Box::new(fmi2CallbackFunctions {
        logger: None,
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: null_mut(),
    });
    let name = CString::new("hot").unwrap();
    let guid = CString::new(GUID).unwrap();
    // SAFETY: valid strings and callbacks that outlive the instance.
    let c = unsafe { fmi2Instantiate(name.as_ptr(), 1, guid.as_ptr(), null(), &*callbacks, 0, 0) };
    assert!(!c.is_null());
    let segments = 50;
    let inputs = [vr::att_n, vr::att_vn, vr::current_e];
    let mut outputs = vec![
        vr::F_ext_n,
        vr::F_ext_e,
        vr::F_ext_d,
        vr::tension_top,
        vr::tension_vehicle,
        vr::stretched_length,
    ];
    outputs.extend(vr::node_0_n..=vr::node_50_d);
    let mut values = vec![0.0; outputs.len()];
    let mut state = null_mut();
    // SAFETY: a live instance; every array is as long as announced.
    unsafe {
        assert_eq!(fmi2SetInteger(c, &vr::segments, 1, &segments), OK);
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!(fmi2EnterInitializationMode(c), OK);
        assert_eq!(fmi2ExitInitializationMode(c), OK);
        assert_eq!(fmi2GetFMUstate(c, &mut state), OK);
    }
    let before = allocations();
    let mut substeps = 0;
    for k in 0..500 {
        let t = k as f64 * 0.02;
        let u = [12.0 + 0.5 * (0.6 * t).sin(), 0.3 * (0.6 * t).cos(), 0.2];
        // SAFETY: as above.
        unsafe {
            assert_eq!(
                fmi2SetReal(c, inputs.as_ptr(), inputs.len(), u.as_ptr()),
                OK
            );
            assert_eq!(fmi2DoStep(c, t, 0.02, 1), OK);
            assert_eq!(
                fmi2GetReal(c, outputs.as_ptr(), outputs.len(), values.as_mut_ptr()),
                OK
            );
            assert_eq!(fmi2GetInteger(c, &vr::substeps, 1, &mut substeps), OK);
            if k % 100 == 99 {
                assert_eq!(fmi2GetFMUstate(c, &mut state), OK);
                assert_eq!(fmi2SetFMUstate(c, state), OK);
            }
        }
    }
    let made = allocations() - before;
    assert_eq!(
        made, 0,
        "{made} heap allocations in 500 steps of the hot path"
    );
    // The steps ran: finite forces, the current (east) pushes the vehicle
    // end east, the substeps are those of a 50-segment line (0.4 m).
    assert!(values.iter().all(|v| v.is_finite()), "{values:?}");
    assert!(values[1] > 0.0, "F_ext_e = {}", values[1]);
    assert!(substeps > 100, "{substeps}");
    // SAFETY: freed once, the state with it.
    unsafe {
        assert_eq!(fmi2FreeFMUstate(c, &mut state), OK);
        fmi2FreeInstance(c);
    }
}

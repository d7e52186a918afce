//! The hot path (set inputs, step, get outputs, save/restore a state) makes
//! no heap allocation: counted with a global allocator.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

mod common;
use common::*;
mod counting_alloc;
use counting_alloc::allocations;

#[test]
fn stepping_getting_setting_and_state_restore_do_not_allocate() {
    use amc_rov_iv::fmi::{fmi2GetFMUstate, fmi2SetFMUstate};
    let mut s = Slave::new("hot", &[]);
    let inputs = input_vrs();
    let outputs = output_vrs();
    let mut values = vec![0.0; outputs.len()];
    let tunable = [vr("X_uu"), vr("t1_k_fwd")];
    let mut state = std::ptr::null_mut();
    // SAFETY: live instance, valid out-pointer (allocates the state once).
    assert_eq!(unsafe { fmi2GetFMUstate(s.c, &mut state) }, OK);

    let before = allocations();
    for k in 0..1000 {
        let t = k as f64 * 0.01;
        s.set(&inputs, &[12.0 * t.sin(), 8.0, -3.0, 0.1, 0.0, 0.0]);
        s.step(0.01);
        s.get(&outputs, &mut values);
        if k % 100 == 0 {
            s.set(&tunable, &[-26.0 - t, 0.43]);
            // SAFETY: overwriting the instance's own state, then restoring it.
            unsafe {
                assert_eq!(fmi2GetFMUstate(s.c, &mut state), OK);
                assert_eq!(fmi2SetFMUstate(s.c, state), OK);
            }
        }
    }
    let made = allocations() - before;
    assert_eq!(
        made, 0,
        "{made} heap allocations in 1000 steps of the hot path"
    );
    // The steps ran: thruster 2, held at 8 V for 10 s (50 lag time
    // constants), delivers its steady thrust k_fwd 8 V, and thruster 2
    // (starboard) pushing harder than thruster 1 on average turned the
    // vehicle to port.
    let at = |o: amc_rov_iv::variables::Output| {
        values[amc_rov_iv::variables::Output::ALL
            .iter()
            .position(|candidate| *candidate == o)
            .unwrap()]
    };
    let defaults = amc_rov_iv::variables::Parameters::default();
    assert!(values.iter().all(|v| v.is_finite()), "{values:?}");
    let t2 = at(amc_rov_iv::variables::Output::T2);
    assert!(
        (t2 - defaults.t2_k_fwd * 8.0).abs() < 1e-9,
        "T2 = {t2}: {values:?}"
    );
    assert!(at(amc_rov_iv::variables::Output::psi) < 0.0, "{values:?}");
}

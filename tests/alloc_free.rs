//! The hot paths make no heap allocation, counted with a global allocator:
//! Co-Simulation (set inputs, step, get outputs, save/restore a state) and
//! Model Exchange (set inputs, set the continuous states, get the
//! derivatives, get outputs, directional derivatives).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

mod common;
use common::*;
mod counting_alloc;
use counting_alloc::allocations;

/// All inputs, the external forces non-zero (so their path is exercised; no
/// yaw moment, which would change the turn the test checks):
/// u1, u2, u3, current, NED force, body force and moment.
fn external_inputs(u1: f64) -> [f64; 15] {
    [
        u1, 8.0, -3.0, 0.1, 0.0, 0.0, 0.5, 0.0, 0.2, 0.1, 0.0, -0.1, 0.0, 0.01, 0.0,
    ]
}

#[test]
fn stepping_getting_setting_and_state_restore_do_not_allocate() {
    use amc_rov_iv::fmi::{fmi2GetFMUstate, fmi2SetFMUstate};
    let mut s = Slave::new("hot", &[]);
    let inputs = input_vrs();
    let outputs = output_vrs();
    let signals = signal_vrs();
    let mut values = vec![0.0; outputs.len()];
    let mut signal_values = vec![0.0; signals.len()];
    let tunable = [vr("X_uu"), vr("t1_k_fwd")];
    let mut state = std::ptr::null_mut();
    // SAFETY: live instance, valid out-pointer (allocates the state once).
    assert_eq!(unsafe { fmi2GetFMUstate(s.c, &mut state) }, OK);

    let before = allocations();
    for k in 0..1000 {
        let t = k as f64 * 0.01;
        s.set(&inputs, &external_inputs(12.0 * t.sin()));
        s.step(0.01);
        s.get(&outputs, &mut values);
        s.get(&signals, &mut signal_values);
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

#[test]
fn model_exchange_step_path_does_not_allocate() {
    let me = Me::new("hot_me", &[]);
    let inputs = input_vrs();
    let outputs = output_vrs();
    let states = state_vrs();
    let derivatives = derivative_vrs();
    let signals = signal_vrs();
    let mut y = vec![0.0; outputs.len()];
    let mut y_signals = vec![0.0; signals.len()];
    let (mut x, mut dx) = ([0.0; NX], [0.0; NX]);
    let mut column = [0.0; NX];
    let mut jdx = [0.0; NX];
    let seed = [1.0; NX];
    me.states(&mut x);
    let x_start = x;
    let h = 0.001;

    let before = allocations();
    for k in 0..1000 {
        let t = k as f64 * h;
        me.set(&inputs, &external_inputs(12.0 * (5.0 * t).sin()));
        me.set_time(t);
        me.set_states(&x);
        me.derivatives(&mut dx);
        me.get(&outputs, &mut y);
        me.get(&signals, &mut y_signals);
        // One column of ∂der/∂x (the state k mod 16), and the product of
        // the whole Jacobian with a seed of ones.
        me.directional(
            &derivatives,
            &states[k % NX..k % NX + 1],
            &[1.0],
            &mut column,
        );
        me.directional(&derivatives, &states, &seed, &mut jdx);
        me.completed_step();
        for i in 0..NX {
            x[i] += h * dx[i];
        }
    }
    let made = allocations() - before;
    assert_eq!(
        made, 0,
        "{made} heap allocations in 1000 Model Exchange steps"
    );
    // The loop integrated something: thruster 2 held at 8 V for 1 s moved
    // its lag state towards the steady thrust, every value is finite, and
    // the state moved.
    assert!(
        y.iter()
            .chain(&x)
            .chain(&dx)
            .chain(&column)
            .chain(&jdx)
            .all(|v| v.is_finite()),
        "{y:?} {x:?} {dx:?}"
    );
    assert_ne!(x, x_start);
    let t2_lag = states.iter().position(|&s| s == vr("T2_lag")).unwrap();
    assert!(x[t2_lag] > 0.0, "T2_lag = {}", x[t2_lag]);
}

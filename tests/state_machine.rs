//! Property test: random call sequences keep the FMI state machine and the
//! time invariant — the FMU's time is exactly the sum of the accepted steps,
//! refused calls change nothing, a saved state restores time, outputs and
//! the calling-sequence state, and any call that returns fmi2Error moves the
//! instance to state Error (issue 20), left only by fmi2SetFMUstate or
//! fmi2Reset. A second property covers Model Exchange's fmi2SetTime: only in
//! Continuous-Time Mode, and not back past the start, the last
//! fmi2EnterEventMode or the last fmi2CompletedIntegratorStep.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

mod common;
use amc_rov_iv::fmi::types::{fmi2EventInfo, fmi2Status, FMI2_FALSE, FMI2_TRUE};
use amc_rov_iv::fmi::*;
use common::*;
use proptest::prelude::*;

#[derive(Clone, Debug)]
enum Op {
    SetInputs([f64; 6]),
    Step(f64),
    StepAtWrongTime(f64),
    Save,
    Restore,
    Terminate,
    Reset,
}

fn value() -> impl Strategy<Value = f64> {
    prop_oneof![
        8 => -20.0..20.0f64,
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
    ]
}

fn op() -> impl Strategy<Value = Op> {
    prop_oneof![
        3 => prop::array::uniform6(value()).prop_map(Op::SetInputs),
        6 => prop_oneof![4 => 1e-4..0.2f64, 1 => Just(0.0), 1 => Just(-0.01), 1 => Just(f64::NAN)].prop_map(Op::Step),
        1 => (0.5..2.0f64).prop_map(Op::StepAtWrongTime),
        1 => Just(Op::Save),
        1 => Just(Op::Restore),
        1 => Just(Op::Terminate),
        1 => Just(Op::Reset),
    ]
}

fn status_time(c: fmi2Component) -> (fmi2Status, f64) {
    let mut t = f64::NAN;
    // SAFETY: live instance, valid out-pointer.
    let s = unsafe { fmi2GetRealStatus(c, 2, &mut t) };
    (s, t)
}

use amc_rov_iv::fmi::types::fmi2Component;

/// The model's calling-sequence state of a Co-Simulation instance.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Mode {
    StepComplete,
    Terminated,
    Error,
}

/// The next mode after a call made in `mode` that returned `status` and
/// would lead to `on_ok` if it succeeded: any fmi2Error leads to Error.
fn after(status: fmi2Status, on_ok: Mode) -> Mode {
    if status == fmi2Status::fmi2Error {
        Mode::Error
    } else {
        on_ok
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

    #[test]
    fn random_call_sequences_keep_the_state_machine_and_time(ops in prop::collection::vec(op(), 1..60)) {
        let s = Slave::new("prop", &[]);
        let inputs = input_vrs();
        let outputs = output_vrs();
        // Model of the instance: time, calling-sequence state, saved point.
        let mut time = 0.0f64;
        let mut mode = Mode::StepComplete;
        let mut saved: Option<(f64, Mode, Vec<f64>)> = None;
        let mut state = std::ptr::null_mut();
        let mut out = vec![0.0; outputs.len()];
        for op in ops {
            match op {
                Op::SetInputs(v) => {
                    let expect_ok = mode == Mode::StepComplete && v.iter().all(|x| x.is_finite());
                    // SAFETY: both arrays hold 6 elements.
                    let st = unsafe { fmi2SetReal(s.c, inputs.as_ptr(), 6, v.as_ptr()) };
                    prop_assert_eq!(st == fmi2Status::fmi2OK, expect_ok, "SetReal {:?} in {:?}", v, mode);
                    mode = after(st, mode);
                }
                Op::Step(h) => {
                    let expect_ok = mode == Mode::StepComplete && h.is_finite() && h > 0.0;
                    // SAFETY: live instance.
                    let st = unsafe { fmi2DoStep(s.c, time, h, 0) };
                    prop_assert_eq!(st == fmi2Status::fmi2OK, expect_ok, "DoStep({}, {}) in {:?}", time, h, mode);
                    if expect_ok {
                        time += h;
                    }
                    mode = after(st, mode);
                }
                Op::StepAtWrongTime(off) => {
                    // SAFETY: live instance.
                    let st = unsafe { fmi2DoStep(s.c, time + off, 0.01, 0) };
                    prop_assert_eq!(st, fmi2Status::fmi2Error);
                    mode = Mode::Error;
                }
                Op::Save => {
                    // Allowed in every state, Error included.
                    // SAFETY: live instance, valid out-pointer.
                    prop_assert_eq!(unsafe { fmi2GetFMUstate(s.c, &mut state) }, fmi2Status::fmi2OK);
                    s.get(&outputs, &mut out);
                    saved = Some((time, mode, out.clone()));
                }
                Op::Restore => {
                    if let Some((t, m, ref values)) = saved {
                        // SAFETY: the state was made by this instance.
                        prop_assert_eq!(unsafe { fmi2SetFMUstate(s.c, state) }, fmi2Status::fmi2OK);
                        time = t;
                        mode = m;
                        s.get(&outputs, &mut out);
                        prop_assert_eq!(&out, values);
                    }
                }
                Op::Terminate => {
                    // SAFETY: live instance.
                    let st = unsafe { fmi2Terminate(s.c) };
                    prop_assert_eq!(st == fmi2Status::fmi2OK, mode == Mode::StepComplete, "Terminate in {:?}", mode);
                    mode = after(st, Mode::Terminated);
                }
                Op::Reset => {
                    // SAFETY: live instance; back to a running simulation.
                    unsafe {
                        prop_assert_eq!(fmi2Reset(s.c), fmi2Status::fmi2OK);
                        prop_assert_eq!(fmi2EnterInitializationMode(s.c), fmi2Status::fmi2OK);
                        prop_assert_eq!(fmi2ExitInitializationMode(s.c), fmi2Status::fmi2OK);
                    }
                    time = 0.0;
                    mode = Mode::StepComplete;
                }
            }
            // fmi2GetRealStatus is allowed in StepComplete and Terminated, not
            // in Error (where its refusal changes nothing).
            let (st, t) = status_time(s.c);
            if mode == Mode::Error {
                prop_assert_eq!(st, fmi2Status::fmi2Error);
            } else {
                prop_assert_eq!(st, fmi2Status::fmi2OK);
                prop_assert_eq!(t.to_bits(), time.to_bits(), "time {} vs sum of accepted steps {}", t, time);
            }
            // The getters answer in every state, Error included.
            s.get(&outputs, &mut out);
            prop_assert!(out.iter().all(|v| v.is_finite()));
        }
    }
}

/// A Model Exchange call of the second property.
#[derive(Clone, Debug)]
enum MeOp {
    /// `fmi2SetTime(t + dt)` with `t` the instance's time.
    SetTime(f64),
    CompletedIntegratorStep,
    EnterEventMode,
    /// `fmi2NewDiscreteStates`, then `fmi2EnterContinuousTimeMode`.
    ToContinuousTime,
    /// `fmi2Reset`, then initialization (which ends in Event Mode at t = 0).
    Reset,
}

fn me_op() -> impl Strategy<Value = MeOp> {
    prop_oneof![
        6 => prop_oneof![1 => -0.3..-1e-6f64, 2 => 1e-6..0.3f64].prop_map(MeOp::SetTime),
        3 => Just(MeOp::CompletedIntegratorStep),
        1 => Just(MeOp::EnterEventMode),
        2 => Just(MeOp::ToContinuousTime),
        1 => Just(MeOp::Reset),
    ]
}

/// The model's calling-sequence state of a Model Exchange instance.
#[derive(Clone, Copy, Debug, PartialEq)]
enum MeMode {
    Event,
    Continuous,
    Error,
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

    #[test]
    fn set_time_only_in_continuous_time_mode_and_not_back_past_the_last_event_or_step(
        ops in prop::collection::vec(me_op(), 1..60)
    ) {
        let me = Me::new("prop me", &[]);
        // Model: mode, the instance's time, and the earliest time SetTime
        // may set (the start, the last EnterEventMode or initialization, the
        // last CompletedIntegratorStep).
        let mut mode = MeMode::Continuous;
        let mut time = 0.0f64;
        let mut floor = 0.0f64;
        let error_or = |st: fmi2Status, on_ok: MeMode| {
            if st == fmi2Status::fmi2Error { MeMode::Error } else { on_ok }
        };
        for op in ops {
            match op {
                MeOp::SetTime(dt) => {
                    let t = time + dt;
                    let expect_ok = mode == MeMode::Continuous && t >= floor;
                    // SAFETY: live instance.
                    let st = unsafe { fmi2SetTime(me.c, t) };
                    prop_assert_eq!(st == fmi2Status::fmi2OK, expect_ok,
                        "SetTime({}) in {:?}, time {}, floor {}", t, mode, time, floor);
                    if expect_ok {
                        time = t;
                    }
                    mode = error_or(st, mode);
                }
                MeOp::CompletedIntegratorStep => {
                    let (mut event, mut terminate) = (FMI2_TRUE, FMI2_TRUE);
                    // SAFETY: live instance, writable flags.
                    let st = unsafe { fmi2CompletedIntegratorStep(me.c, FMI2_TRUE, &mut event, &mut terminate) };
                    let expect_ok = mode == MeMode::Continuous;
                    prop_assert_eq!(st == fmi2Status::fmi2OK, expect_ok, "CompletedIntegratorStep in {:?}", mode);
                    if expect_ok {
                        prop_assert_eq!((event, terminate), (FMI2_FALSE, FMI2_FALSE));
                        floor = time;
                    }
                    mode = error_or(st, mode);
                }
                MeOp::EnterEventMode => {
                    // SAFETY: live instance.
                    let st = unsafe { fmi2EnterEventMode(me.c) };
                    let expect_ok = mode != MeMode::Error;
                    prop_assert_eq!(st == fmi2Status::fmi2OK, expect_ok, "EnterEventMode in {:?}", mode);
                    if expect_ok {
                        floor = time;
                    }
                    mode = error_or(st, MeMode::Event);
                }
                MeOp::ToContinuousTime => {
                    let mut info = fmi2EventInfo {
                        newDiscreteStatesNeeded: 1,
                        terminateSimulation: 1,
                        nominalsOfContinuousStatesChanged: 1,
                        valuesOfContinuousStatesChanged: 1,
                        nextEventTimeDefined: 1,
                        nextEventTime: f64::NAN,
                    };
                    // SAFETY: live instance, writable event info.
                    let st = unsafe { fmi2NewDiscreteStates(me.c, &mut info) };
                    prop_assert_eq!(st == fmi2Status::fmi2OK, mode == MeMode::Event, "NewDiscreteStates in {:?}", mode);
                    mode = error_or(st, mode);
                    if mode == MeMode::Event {
                        prop_assert_eq!(info.newDiscreteStatesNeeded, FMI2_FALSE);
                        // SAFETY: live instance.
                        prop_assert_eq!(unsafe { fmi2EnterContinuousTimeMode(me.c) }, fmi2Status::fmi2OK);
                        mode = MeMode::Continuous;
                    }
                }
                MeOp::Reset => {
                    // SAFETY: live instance; back to Event Mode at t = 0.
                    unsafe {
                        prop_assert_eq!(fmi2Reset(me.c), fmi2Status::fmi2OK);
                        prop_assert_eq!(fmi2SetupExperiment(me.c, 0, 0.0, 0.0, 0, 0.0), fmi2Status::fmi2OK);
                        prop_assert_eq!(fmi2EnterInitializationMode(me.c), fmi2Status::fmi2OK);
                        prop_assert_eq!(fmi2ExitInitializationMode(me.c), fmi2Status::fmi2OK);
                    }
                    mode = MeMode::Event;
                    time = 0.0;
                    floor = 0.0;
                }
            }
            // The continuous states and derivatives are readable in every
            // one of these states, Error included, and finite.
            let mut dx = [f64::NAN; NX];
            // SAFETY: live instance; `dx` holds NX elements.
            prop_assert_eq!(unsafe { fmi2GetDerivatives(me.c, dx.as_mut_ptr(), NX) }, fmi2Status::fmi2OK);
            prop_assert!(dx.iter().all(|v| v.is_finite()));
        }
    }
}

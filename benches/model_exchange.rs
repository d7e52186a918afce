//! Model Exchange and directional derivatives through the C ABI (the built
//! library loaded with `libloading`, as in `benches/fmi.rs`), next to the
//! bare right-hand side in the same run:
//!
//! - `rhs_derivative`: `Vehicle::derivative`, the right-hand side alone;
//! - `rhs_derivative_model_exchange`: `Vehicle::derivative_model_exchange`
//!   (the same at the normalized quaternion, plus the norm-stabilizing term),
//!   what `fmi2GetDerivatives` evaluates;
//! - `get_derivatives`: `fmi2GetDerivatives` (16 values);
//! - `set_states_get_derivatives`: `fmi2SetContinuousStates` +
//!   `fmi2GetDerivatives`, one right-hand-side evaluation of an importer's
//!   integrator, at a new point each call (two states alternate: the plant
//!   keeps what it computed while the state stays the same bit for bit);
//! - `jacobian_16_calls_new_point`: `fmi2SetContinuousStates` of the other
//!   of two states (which invalidates the cached linearization) + the full
//!   16×16 Jacobian of the
//!   state derivatives by 16 `fmi2GetDirectionalDerivative` calls, one
//!   state seeded each, 16 unknowns;
//! - `jacobian_16_calls_cached`: the same 16 calls at an unchanged point;
//! - `directional_16_knowns_new_point`: `fmi2SetContinuousStates` + one call
//!   with all 16 states seeded.
//!
//! All at the same generic state (moving and rotated in all six degrees of
//! freedom, thrust lagging, in a current), default parameters.
//! `cargo build --release --lib && cargo bench --bench model_exchange`; the
//! figures land in `target/criterion/model_exchange/`.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

mod ffi;

use amc_rov_iv::physics::vehicle::{StateVector, Vehicle};
use amc_rov_iv::variables::{Derivative, OutputValues, Parameters, STATE_VALUE_REFERENCES};
use criterion::{criterion_group, criterion_main, Criterion};
use ffi::{api, vr, Component, EventInfo, FALSE, MODEL_EXCHANGE, OK};
use nalgebra::Vector3;
use std::hint::black_box;
use std::time::Duration;

/// The number of continuous states.
const NX: usize = STATE_VALUE_REFERENCES.len();
/// Thruster voltages and current (NED) of the scenario.
const VOLTAGES: [f64; 3] = [10.0, 8.0, -6.0];
const CURRENT: [f64; 3] = [0.2, -0.1, 0.0];

/// The scenario's start values (as `benches/rhs.rs`).
fn start() -> OutputValues {
    OutputValues {
        x: 1.0,
        y: -2.0,
        z: 3.0,
        phi: 0.1,
        theta: -0.2,
        psi: 0.7,
        u: 0.4,
        v: 0.05,
        w: -0.03,
        p: 0.02,
        q: -0.01,
        r: 0.3,
        T1: 5.0,
        T2: 4.0,
        T3: -2.0,
    }
}

/// A Model Exchange instance with default parameters in Continuous-Time
/// Mode, its inputs set to the scenario's and its states to `x`.
fn instance(x: &StateVector) -> Component {
    let a = api();
    // SAFETY: static, NUL-terminated strings and callbacks that outlive
    // every instance; `c` is checked before use and every array holds the
    // announced number of elements.
    unsafe {
        let c = (a.instantiate)(
            c"bench_me".as_ptr(),
            MODEL_EXCHANGE,
            ffi::guid().as_ptr(),
            ffi::resource_uri().as_ptr(),
            ffi::callbacks(),
            FALSE,
            FALSE,
        );
        assert!(!c.is_null(), "fmi2Instantiate(ModelExchange) returned NULL");
        assert_eq!((a.setup_experiment)(c, FALSE, 0.0, 0.0, FALSE, 0.0), OK);
        assert_eq!((a.enter_initialization_mode)(c), OK);
        assert_eq!((a.exit_initialization_mode)(c), OK);
        let mut info = EventInfo::default();
        assert_eq!((a.new_discrete_states)(c, &mut info), OK);
        assert_eq!((a.enter_continuous_time_mode)(c), OK);
        let inputs = [
            vr("u1"),
            vr("u2"),
            vr("u3"),
            vr("current_n"),
            vr("current_e"),
            vr("current_d"),
        ];
        let values = [
            VOLTAGES[0],
            VOLTAGES[1],
            VOLTAGES[2],
            CURRENT[0],
            CURRENT[1],
            CURRENT[2],
        ];
        assert_eq!((a.set_real)(c, inputs.as_ptr(), 6, values.as_ptr()), OK);
        assert_eq!((a.set_continuous_states)(c, x.as_ptr(), NX), OK);
        c
    }
}

fn benches(c: &mut Criterion) {
    let a = api();
    let (vehicle, warnings) = Vehicle::new(&Parameters::default()).expect("default parameters");
    assert!(warnings.is_empty());
    let x = vehicle.initial_state(&start());
    // A second point, every state moved a little: the "new point" benches
    // alternate between the two.
    let points = [x, x.map(|v| v * (1.0 + 1e-3) + 1e-4)];
    let mut n = 0usize;
    let held = vehicle.hold_inputs(VOLTAGES, Vector3::from(CURRENT));
    let fmu = instance(&x);
    let derivatives: Vec<u32> = Derivative::ALL.iter().map(|d| vr(d.name())).collect();
    let states = STATE_VALUE_REFERENCES;

    // The FMU computes what the bare right-hand side computes.
    let mut dx = [0.0; NX];
    // SAFETY: `fmu` is a live instance; `dx` holds NX writable elements.
    assert_eq!(unsafe { (a.get_derivatives)(fmu, dx.as_mut_ptr(), NX) }, OK);
    let bare = vehicle.derivative_model_exchange(&x, &held);
    assert!(
        dx.iter()
            .zip(bare.iter())
            .all(|(f, b)| f.to_bits() == b.to_bits()),
        "fmi2GetDerivatives {dx:?} differs from the right-hand side {bare:?}"
    );

    let mut group = c.benchmark_group("model_exchange");
    group.bench_function("rhs_derivative", |b| {
        b.iter(|| black_box(&vehicle).derivative(black_box(&x), black_box(&held)))
    });
    group.bench_function("rhs_derivative_model_exchange", |b| {
        b.iter(|| black_box(&vehicle).derivative_model_exchange(black_box(&x), black_box(&held)))
    });
    // SAFETY (all closures below): `fmu` is a live instance in
    // Continuous-Time Mode; every array holds the announced elements.
    group.bench_function("get_derivatives", |b| {
        // SAFETY: as above.
        b.iter(|| unsafe { (a.get_derivatives)(fmu, black_box(dx.as_mut_ptr()), NX) })
    });
    group.bench_function("set_states_get_derivatives", |b| {
        b.iter(|| {
            n += 1;
            // SAFETY: as above.
            unsafe {
                (a.set_continuous_states)(fmu, black_box(points[n & 1].as_ptr()), NX);
                (a.get_derivatives)(fmu, dx.as_mut_ptr(), NX)
            }
        })
    });
    let one = 1.0f64;
    let mut jacobian = [[0.0f64; NX]; NX];
    let full_jacobian = |jacobian: &mut [[f64; NX]; NX]| {
        for (k, column) in jacobian.iter_mut().enumerate() {
            // SAFETY: as above.
            let status = unsafe {
                (a.get_directional_derivative)(
                    fmu,
                    derivatives.as_ptr(),
                    NX,
                    &states[k],
                    1,
                    &one,
                    column.as_mut_ptr(),
                )
            };
            debug_assert_eq!(status, OK);
        }
    };
    full_jacobian(&mut jacobian);
    assert!(jacobian.iter().flatten().all(|v| v.is_finite()));
    assert!(jacobian.iter().flatten().any(|&v| v != 0.0));
    group.bench_function("jacobian_16_calls_new_point", |b| {
        b.iter(|| {
            n += 1;
            // SAFETY: as above.
            unsafe { (a.set_continuous_states)(fmu, black_box(points[n & 1].as_ptr()), NX) };
            full_jacobian(black_box(&mut jacobian));
        })
    });
    group.bench_function("jacobian_16_calls_cached", |b| {
        b.iter(|| full_jacobian(black_box(&mut jacobian)))
    });
    let seed = [1.0f64; NX];
    let mut sum = [0.0f64; NX];
    group.bench_function("directional_16_knowns_new_point", |b| {
        b.iter(|| {
            n += 1;
            // SAFETY: as above.
            unsafe {
                (a.set_continuous_states)(fmu, black_box(points[n & 1].as_ptr()), NX);
                (a.get_directional_derivative)(
                    fmu,
                    derivatives.as_ptr(),
                    NX,
                    states.as_ptr(),
                    NX,
                    black_box(seed.as_ptr()),
                    sum.as_mut_ptr(),
                )
            }
        })
    });
    group.finish();
    // The seeded call is the sum of the columns, at the same point.
    // SAFETY: `fmu` is live; the arrays hold NX elements.
    unsafe {
        (a.set_continuous_states)(fmu, x.as_ptr(), NX);
        full_jacobian(&mut jacobian);
        (a.get_directional_derivative)(
            fmu,
            derivatives.as_ptr(),
            NX,
            states.as_ptr(),
            NX,
            seed.as_ptr(),
            sum.as_mut_ptr(),
        );
    }
    for (r, total) in sum.iter().enumerate() {
        let by_columns: f64 = jacobian.iter().map(|col| col[r]).sum();
        assert!((total - by_columns).abs() <= 1e-9 * (1.0 + by_columns.abs()));
    }
    // SAFETY: `fmu` is live and freed once.
    unsafe { (a.free_instance)(fmu) };
}

criterion_group! {
    name = model_exchange;
    config = Criterion::default()
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3))
        .noise_threshold(0.05);
    targets = benches
}
criterion_main!(model_exchange);

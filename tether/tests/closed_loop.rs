//! The tether in a closed loop with a vehicle (issue 22, `docs/tether.md`,
//! "Coupling"): a vehicle without thrust drifts in a 0.3 m/s current until
//! it hangs taut on a 12 m tether; the vehicle and the tether FMU exchanged
//! by a plain Jacobi master (both read the other's outputs at `t`, both step
//! over `[t, t + h]`, the vehicle holding the tether's force).
//!
//! The vehicle is a surrogate of the plant FMU (the plant crate cannot be
//! linked into this test: both libraries export the same `fmi2*` symbols):
//! a point mass with the AMC ROV-IV's mass, added mass and linear +
//! quadratic damping per axis (the plant's model description start values;
//! heading north, no rotation), its wet weight, integrated with RK4 at
//! 1 ms or finer. `tests/python/test_tether_closed_loop.py` flies the real
//! plant FMU.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

use amc_rov_tether::fmu::TetherFmu;
use amc_rov_tether::variables::vr;
use fmi_export::Model;

/// Mass [kg], displaced volume [m³] (plant: m, volume).
const MASS: f64 = 2.975;
const VOLUME: f64 = 0.002965;
/// Added mass per axis [kg] (plant: −X_udot, −Y_vdot, −Z_wdot).
const ADDED: [f64; 3] = [2.727697435436148, 3.3894984960326213, 3.7891843304686397];
/// Linear damping per axis [N·s/m] (plant: −X_u, −Y_v, −Z_w).
const LINEAR: [f64; 3] = [10.0108127244148, 11.053036153662365, 13.167174188017535];
/// Quadratic damping per axis [N·s²/m²] (plant: −X_uu, −Y_vv, −Z_ww).
const QUADRATIC: [f64; 3] = [40.0432508976592, 44.21214461464946, 52.66869675207014];
const CURRENT: [f64; 3] = [0.3, 0.0, 0.0];

/// The surrogate vehicle's acceleration at velocity `v` under the held
/// tether force `f`: damping on the velocity relative to the current, wet
/// weight, over mass plus added mass.
fn acceleration(v: [f64; 3], f: [f64; 3]) -> [f64; 3] {
    let weight = (MASS - 1000.0 * VOLUME) * 9.81;
    let mut a = [0.0; 3];
    for k in 0..3 {
        let u = v[k] - CURRENT[k];
        let mut force = f[k] - LINEAR[k] * u - QUADRATIC[k] * u.abs() * u;
        if k == 2 {
            force += weight;
        }
        a[k] = force / (MASS + ADDED[k]);
    }
    a
}

/// One RK4 step of the vehicle over `dt` with the force held.
fn rk4(x: &mut [f64; 3], v: &mut [f64; 3], f: [f64; 3], dt: f64) {
    let add =
        |a: [f64; 3], b: [f64; 3], s: f64| [a[0] + s * b[0], a[1] + s * b[1], a[2] + s * b[2]];
    let (x0, v0) = (*x, *v);
    let k1 = (v0, acceleration(v0, f));
    let k2 = (
        add(v0, k1.1, dt / 2.0),
        acceleration(add(v0, k1.1, dt / 2.0), f),
    );
    let k3 = (
        add(v0, k2.1, dt / 2.0),
        acceleration(add(v0, k2.1, dt / 2.0), f),
    );
    let k4 = (add(v0, k3.1, dt), acceleration(add(v0, k3.1, dt), f));
    for k in 0..3 {
        x[k] = x0[k] + dt / 6.0 * (k1.0[k] + 2.0 * k2.0[k] + 2.0 * k3.0[k] + k4.0[k]);
        v[k] = v0[k] + dt / 6.0 * (k1.1[k] + 2.0 * k2.1[k] + 2.0 * k3.1[k] + k4.1[k]);
    }
}

/// The closed loop at the communication step `h` for 120 s with
/// `coupling` and `force_output`; returns the vehicle-end tension's mean
/// and standard deviation over the last 20 s (every communication point).
fn drift(h: f64, coupling: i32, force_output: i32) -> (f64, f64) {
    let mut fmu = TetherFmu::new();
    fmu.set_real(vr::length, 12.0).unwrap();
    fmu.set_real(vr::mass_per_length, 0.05).unwrap();
    fmu.set_integer(vr::coupling, coupling);
    fmu.set_integer(vr::force_output, force_output);
    let (mut x, mut v) = ([1.0, 0.0, 2.0], [0.0; 3]);
    let inputs = [
        vr::att_n,
        vr::att_e,
        vr::att_d,
        vr::att_vn,
        vr::att_ve,
        vr::att_vd,
    ];
    let give = |fmu: &mut TetherFmu, x: [f64; 3], v: [f64; 3]| {
        for (r, value) in inputs.iter().zip(x.iter().chain(&v)) {
            fmu.set_real(*r, *value).unwrap();
        }
    };
    for (k, r) in [vr::top_n, vr::top_e, vr::top_d].into_iter().enumerate() {
        fmu.set_real(r, [0.0, 0.0, 0.2][k]).unwrap();
    }
    for (k, r) in [vr::current_n, vr::current_e, vr::current_d]
        .into_iter()
        .enumerate()
    {
        fmu.set_real(r, CURRENT[k]).unwrap();
    }
    give(&mut fmu, x, v);
    fmu.setup_experiment(0.0, None);
    fmu.initialize(None).unwrap();
    let steps = (120.0 / h).round() as usize;
    let from = (100.0 / h).round() as usize;
    let inner = (h / 1e-3).ceil() as usize;
    let mut tensions = Vec::new();
    for k in 0..steps {
        let f = [
            fmu.get_real(vr::F_ext_n),
            fmu.get_real(vr::F_ext_e),
            fmu.get_real(vr::F_ext_d),
        ];
        give(&mut fmu, x, v);
        for _ in 0..inner {
            rk4(&mut x, &mut v, f, h / inner as f64);
        }
        fmu.step(k as f64 * h, h).unwrap();
        if k + 1 >= from {
            tensions.push(fmu.get_real(vr::tension_vehicle));
        }
    }
    let n = tensions.len() as f64;
    let mean = tensions.iter().sum::<f64>() / n;
    let std = (tensions.iter().map(|t| (t - mean).powi(2)).sum::<f64>() / n).sqrt();
    (mean, std)
}

#[test]
fn the_taut_tether_gives_the_fine_step_tension_at_the_shipped_step() {
    let (mean2, std2) = drift(0.002, 2, 0);
    println!("2 ms (default coupling): tension {mean2:.4} ± {std2:.4} N");
    // The candidates at 20 ms (docs/tether.md, "Coupling"): linear end
    // paths (before issue 22), cubic paths with the step mean and with the
    // held force, quadratic paths, and the default (cubic, instantaneous).
    let mut at20 = Vec::new();
    for (coupling, output) in [(0, 0), (2, 1), (2, 2), (1, 0), (2, 0), (3, 0)] {
        let (mean, std) = drift(0.02, coupling, output);
        println!(
            "20 ms, coupling {coupling}, force_output {output}: tension {mean:.4} ± {std:.4} N"
        );
        at20.push((mean, std));
    }
    let (mean20, std20) = at20[4];
    // The bounds at 20 ms: the standard deviation at most twice the
    // 2 ms one plus 0.05 N, the mean within 1 %.
    assert!(
        std20 <= 2.0 * std2 + 0.05,
        "std {std20} N at 20 ms vs {std2} N at 2 ms"
    );
    assert!(
        (mean20 - mean2).abs() <= 0.01 * mean2,
        "mean {mean20} N at 20 ms vs {mean2} N"
    );
    // Taut: the tension is the current's drag on the vehicle (linear plus
    // quadratic damping at 0.3 m/s: 6.6 N).
    let drag = LINEAR[0] * 0.3 + QUADRATIC[0] * 0.09;
    assert!(
        (mean2 - drag).abs() < 0.05 * drag,
        "tension {mean2} N, drag {drag} N"
    );
    // The surrogate shows the chatter with the linear end paths.
    assert!(at20[0].1 > 1.0, "linear end paths: {:?}", at20[0]);
}

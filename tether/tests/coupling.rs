//! The tether's force as a function of the communication step (issue 22,
//! `docs/tether.md`, "Coupling"): the vehicle end driven along a prescribed
//! path, given to the FMU at each communication point as a master does
//! (position and velocity at the step's start), the instantaneous end force
//! at the communication points against the converged result of the same
//! FMU at a fine step.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

use amc_rov_tether::fmu::TetherFmu;
use amc_rov_tether::variables::vr;
use fmi_export::Model;

/// A vehicle-end motion: t -> (position, velocity), NED.
type Motion = fn(f64) -> ([f64; 3], [f64; 3]);

/// A line and a prescribed case.
struct Case {
    reals: &'static [(u32, f64)],
    segments: i32,
    top: [f64; 3],
    current: [f64; 3],
    motion: Motion,
    hold: f64,
    duration: f64,
}

/// The heavy stiff cable of the issue: 40 m, 0.6 kg/m, EA 3·10⁵ N, 20 mm
/// (wet weight 2.8 N/m), 20 segments of 2 m.
const HEAVY: &[(u32, f64)] = &[
    (vr::length, 40.0),
    (vr::mass_per_length, 0.6),
    (vr::EA, 3.0e5),
    (vr::diameter, 0.02),
];

/// A lighter cable of medium stiffness: 25 m, 0.2 kg/m, EA 10⁵ N, 12 mm
/// (wet weight 0.85 N/m), 25 segments of 1 m.
const MEDIUM: &[(u32, f64)] = &[
    (vr::length, 25.0),
    (vr::mass_per_length, 0.2),
    (vr::EA, 1.0e5),
    (vr::diameter, 0.012),
];

/// A C¹ ramp from 0 at t = 0 to 1 at t = `over`, and its rate.
fn ramp(t: f64, over: f64) -> (f64, f64) {
    let u = (t / over).clamp(0.0, 1.0);
    let rate = if t > 0.0 && t < over {
        6.0 * u * (1.0 - u) / over
    } else {
        0.0
    };
    (u * u * (3.0 - 2.0 * u), rate)
}

/// The path: an ellipse of heave (1 m) and sway (1.5 m), period
/// 6 s, about (30, 0, 20) m, its amplitude ramped in over the first period
/// (the motion starts from rest).
fn ellipse(t: f64) -> ([f64; 3], [f64; 3]) {
    let w = 2.0 * std::f64::consts::PI / 6.0;
    let (s, ds) = ramp(t, 6.0);
    let (e, de) = (1.5 * (w * t).sin(), 1.5 * w * (w * t).cos());
    let (d, dd) = (1.0 * (1.0 - (w * t).cos()), 1.0 * w * (w * t).sin());
    (
        [30.0, s * e, 20.0 + s * d],
        [0.0, ds * e + s * de, ds * d + s * dd],
    )
}

/// The second path: a horizontal circle of surge and sway (radius 1 m,
/// period 4 s) about (14, 3, 10) m, ramped in over a period.
fn circle(t: f64) -> ([f64; 3], [f64; 3]) {
    let w = 2.0 * std::f64::consts::PI / 4.0;
    let (s, ds) = ramp(t, 4.0);
    let (n, dn) = (1.0 - (w * t).cos(), w * (w * t).sin());
    let (e, de) = ((w * t).sin(), w * (w * t).cos());
    (
        [14.0 + s * n, 3.0 + s * e, 10.0],
        [ds * n + s * dn, ds * e + s * de, 0.0],
    )
}

const ELLIPSE: Case = Case {
    reals: HEAVY,
    segments: 20,
    top: [0.0, 0.0, 0.0],
    current: [0.3, 0.3, 0.0],
    motion: ellipse,
    hold: 40.0,
    duration: 18.0,
};

const CIRCLE: Case = Case {
    reals: MEDIUM,
    segments: 25,
    top: [0.0, 0.0, 1.0],
    current: [0.0, 0.3, 0.1],
    motion: circle,
    hold: 40.0,
    duration: 16.0,
};

/// The FMU stepped at `h` through the case with `coupling`: the hold
/// (vehicle end fixed at motion(0)), then the motion, the inputs set at each
/// communication point; returns the instantaneous end force `F_end` at
/// the motion phase's communication points (t = 0 at its start) and the
/// held force `F_ext` there.
fn run(case: &Case, h: f64, coupling: i32) -> (Vec<[f64; 3]>, Vec<[f64; 3]>) {
    let mut fmu = TetherFmu::new();
    for &(r, v) in case.reals {
        fmu.set_real(r, v).unwrap();
    }
    fmu.set_integer(vr::segments, case.segments);
    fmu.set_integer(vr::coupling, coupling);
    let (p0, _) = (case.motion)(0.0);
    let set = |fmu: &mut TetherFmu, p: [f64; 3], v: [f64; 3]| {
        for (k, r) in [vr::att_n, vr::att_e, vr::att_d].into_iter().enumerate() {
            fmu.set_real(r, p[k]).unwrap();
        }
        for (k, r) in [vr::att_vn, vr::att_ve, vr::att_vd].into_iter().enumerate() {
            fmu.set_real(r, v[k]).unwrap();
        }
    };
    set(&mut fmu, p0, [0.0; 3]);
    for (k, r) in [vr::top_n, vr::top_e, vr::top_d].into_iter().enumerate() {
        fmu.set_real(r, case.top[k]).unwrap();
    }
    for (k, r) in [vr::current_n, vr::current_e, vr::current_d]
        .into_iter()
        .enumerate()
    {
        fmu.set_real(r, case.current[k]).unwrap();
    }
    fmu.setup_experiment(0.0, None);
    fmu.initialize(None).unwrap();
    let mut t = 0.0;
    let hold = (case.hold / h).round() as usize;
    for k in 0..hold {
        fmu.step(k as f64 * h, h).unwrap();
        t = (k + 1) as f64 * h;
    }
    let read = |fmu: &TetherFmu, base: u32| {
        [
            fmu.get_real(base),
            fmu.get_real(base + 1),
            fmu.get_real(base + 2),
        ]
    };
    let (mut end, mut held) = (vec![read(&fmu, vr::F_end_n)], vec![read(&fmu, vr::F_ext_n)]);
    let steps = (case.duration / h).round() as usize;
    for k in 0..steps {
        let (p, v) = (case.motion)(k as f64 * h);
        set(&mut fmu, p, v);
        fmu.step(t, h).unwrap();
        t += h;
        end.push(read(&fmu, vr::F_end_n));
        held.push(read(&fmu, vr::F_ext_n));
    }
    (end, held)
}

/// Every `every`-th sample of `fine` (the reference at the coarse
/// communication points).
fn at_points(fine: &[[f64; 3]], every: usize) -> Vec<[f64; 3]> {
    fine.iter().step_by(every).copied().collect()
}

/// RMS of the vector difference over the RMS of `reference`'s magnitude.
fn relative_rms(test: &[[f64; 3]], reference: &[[f64; 3]]) -> f64 {
    assert_eq!(test.len(), reference.len());
    let (mut diff, mut scale) = (0.0, 0.0);
    for (a, b) in test.iter().zip(reference) {
        diff += (0..3).map(|k| (a[k] - b[k]).powi(2)).sum::<f64>();
        scale += (0..3).map(|k| b[k].powi(2)).sum::<f64>();
    }
    (diff / scale).sqrt()
}

/// RMS of the vector difference over the RMS of `reference`'s fluctuation
/// about its mean (a stricter scale: the force's swing, not its size).
fn relative_to_swing(test: &[[f64; 3]], reference: &[[f64; 3]]) -> f64 {
    let n = reference.len() as f64;
    let mean: Vec<f64> = (0..3)
        .map(|k| reference.iter().map(|f| f[k]).sum::<f64>() / n)
        .collect();
    let swing: f64 = reference
        .iter()
        .map(|f| (0..3).map(|k| (f[k] - mean[k]).powi(2)).sum::<f64>())
        .sum();
    let diff: f64 = test
        .iter()
        .zip(reference)
        .map(|(a, b)| (0..3).map(|k| (a[k] - b[k]).powi(2)).sum::<f64>())
        .sum();
    (diff / swing).sqrt()
}

/// The reference step: 0.5 ms, a fortieth of the shipped 20 ms.
const FINE: f64 = 0.0005;

/// The couplings compared: `coupling` = 0 (linear end paths, before issue
/// 22), 1 (continuous, quadratic extrapolation), 2 (continuous, cubic: the
/// default).
const COUPLINGS: [(i32, &str); 4] = [
    (0, "linear"),
    (1, "quadratic"),
    (2, "cubic"),
    (3, "hermite"),
];

/// The converged result: the default coupling at [`FINE`], checked against
/// twice that step (within 0.05 % RMS, a twentieth of the tightest bound).
fn reference(case: &Case, name: &str) -> Vec<[f64; 3]> {
    let (fine, _) = run(case, FINE, 2);
    let (half, _) = run(case, 2.0 * FINE, 2);
    let to_half = relative_rms(&half, &at_points(&fine, 2));
    println!("{name}: reference at 0.5 ms vs 1 ms: {to_half:.2e} RMS");
    assert!(
        to_half < 5e-4,
        "{name}: not converged at 0.5 ms: {to_half:.2e}"
    );
    fine
}

/// The mean of the fine series over each coarse step `[t_k, t_k + h]`
/// (trapezoidal rule), at the coarse points but the last.
fn step_means(fine: &[[f64; 3]], every: usize) -> Vec<[f64; 3]> {
    (0..(fine.len() - 1) / every)
        .map(|k| {
            let window = &fine[k * every..=(k + 1) * every];
            let mut m = [0.0; 3];
            for (j, f) in window.iter().enumerate() {
                let w = if j == 0 || j == every { 0.5 } else { 1.0 };
                (0..3).for_each(|a| m[a] += w * f[a] / every as f64);
            }
            m
        })
        .collect()
}

/// The instantaneous end force of each coupling at `h` against the
/// reference, relative RMS (printed with the held force against the
/// reference's mean over the next step); returned in the order of
/// [`COUPLINGS`].
fn errors(case: &Case, fine: &[[f64; 3]], h: f64, name: &str) -> Vec<f64> {
    let every = (h / FINE).round() as usize;
    let reference = at_points(fine, every);
    let means = step_means(fine, every);
    COUPLINGS
        .iter()
        .map(|&(coupling, label)| {
            let (end, held) = run(case, h, coupling);
            let e = relative_rms(&end, &reference);
            println!(
                "{name} at {} ms, {label}: F_end {:.3} % RMS ({:.3} % of the swing); F_ext (held) vs the next step's mean {:.3} % RMS",
                h * 1e3,
                100.0 * e,
                100.0 * relative_to_swing(&end, &reference),
                100.0 * relative_rms(&held[..means.len()], &means),
            );
            e
        })
        .collect()
}

fn check(case: &Case, name: &str) {
    let fine = reference(case, name);
    let at20 = errors(case, &fine, 0.02, name);
    let at50 = errors(case, &fine, 0.05, name);
    // The bounds for the default (cubic): 1 % RMS at 20 ms, 3 % at 50 ms.
    assert!(
        at20[2] < 0.01,
        "{name}: {:.3} % RMS at 20 ms",
        100.0 * at20[2]
    );
    assert!(
        at50[2] < 0.03,
        "{name}: {:.3} % RMS at 50 ms",
        100.0 * at50[2]
    );
    // The case shows the problem: the linear end paths are well off.
    assert!(
        at20[0] > 0.03 && at50[0] > 0.1,
        "{name}: linear {at20:?} {at50:?}"
    );
}

#[test]
fn a_heavy_stiff_cable_on_an_elliptic_path_gives_the_fine_step_force_at_20_and_50_ms() {
    check(&ELLIPSE, "heavy cable, ellipse");
}

#[test]
fn a_medium_cable_on_a_horizontal_circle_gives_the_fine_step_force_at_20_and_50_ms() {
    check(&CIRCLE, "medium cable, circle");
}

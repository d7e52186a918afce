//! The navigation filter against analytic trajectories: the measurements are
//! generated here, exactly, from the sensor formulas of the interface
//! (issue 13), with a rotation matrix built independently of the crate's
//! (the product Rz Ry Rx of elementary rotations), and the estimates are
//! compared with the truth or with the filter's analytic behaviour.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

use amc_rov_nav::filter::{
    first_order_gain, wrap_angle, Counts, Estimate, Mounting, Navigator, Pose, Samples, Settings,
};
use std::f64::consts::PI;

type V3 = [f64; 3];
type M3 = [[f64; 3]; 3];

fn mul(a: &M3, b: &M3) -> M3 {
    let mut c = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            c[i][j] = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    c
}

/// R(Θ) = Rz(ψ) Ry(θ) Rx(φ) as the product of the elementary rotations.
fn rot(phi: f64, theta: f64, psi: f64) -> M3 {
    let rx = [
        [1.0, 0.0, 0.0],
        [0.0, phi.cos(), -phi.sin()],
        [0.0, phi.sin(), phi.cos()],
    ];
    let ry = [
        [theta.cos(), 0.0, theta.sin()],
        [0.0, 1.0, 0.0],
        [-theta.sin(), 0.0, theta.cos()],
    ];
    let rz = [
        [psi.cos(), -psi.sin(), 0.0],
        [psi.sin(), psi.cos(), 0.0],
        [0.0, 0.0, 1.0],
    ];
    mul(&rz, &mul(&ry, &rx))
}

fn apply(m: &M3, v: V3) -> V3 {
    [0, 1, 2].map(|i| (0..3).map(|k| m[i][k] * v[k]).sum())
}

fn apply_t(m: &M3, v: V3) -> V3 {
    [0, 1, 2].map(|i| (0..3).map(|k| m[k][i] * v[k]).sum())
}

fn cross(a: V3, b: V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn add(a: V3, b: V3) -> V3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

/// The true motion at one instant.
#[derive(Clone, Copy, Debug)]
struct Truth {
    pos: V3,
    att: V3,
    v: V3,
    w: V3,
    v_dot: V3,
    w_dot: V3,
}

/// Exact sensor outputs of the interface for the truth `s`.
fn measure(s: &Truth, m: &Mounting, g: f64) -> Samples {
    let r = rot(s.att[0], s.att[1], s.att[2]);
    let a_p = add(
        add(s.v_dot, cross(s.w, s.v)),
        add(cross(s.w_dot, m.imu), cross(s.w, cross(s.w, m.imu))),
    );
    let gravity = apply_t(&r, [0.0, 0.0, g]);
    Samples {
        pressure_depth: s.pos[2] + apply(&r, m.pressure)[2],
        gyro: s.w,
        accel: [0, 1, 2].map(|i| a_p[i] - gravity[i]),
        compass_heading: wrap_angle(s.att[2]),
        dvl: add(s.v, cross(s.w, m.dvl)),
        usbl: add(s.pos, apply(&r, m.usbl)),
    }
}

/// At rest at `pos`, attitude `att`.
fn at_rest(pos: V3, att: V3) -> impl Fn(f64) -> Truth {
    move |_| Truth {
        pos,
        att,
        v: [0.0; 3],
        w: [0.0; 3],
        v_dot: [0.0; 3],
        w_dot: [0.0; 3],
    }
}

/// A level constant-rate turn at surge speed `u`, yaw rate `r`, depth `z`,
/// starting at the origin with heading `psi0`: the CO moves on a circle of
/// radius u/r.
fn turn(u: f64, r: f64, z: f64, psi0: f64) -> impl Fn(f64) -> Truth {
    move |t| {
        let psi = psi0 + r * t;
        let rad = u / r;
        Truth {
            pos: [
                rad * (psi.sin() - psi0.sin()),
                -rad * (psi.cos() - psi0.cos()),
                z,
            ],
            att: [0.0, 0.0, psi],
            v: [u, 0.0, 0.0],
            w: [0.0, 0.0, r],
            v_dot: [0.0; 3],
            w_dot: [0.0; 3],
        }
    }
}

/// Straight flight at constant attitude `att` and body velocity `v` from `p0`.
fn straight(p0: V3, att: V3, v: V3) -> impl Fn(f64) -> Truth {
    move |t| {
        let n = apply(&rot(att[0], att[1], att[2]), v);
        Truth {
            pos: [0, 1, 2].map(|i| p0[i] + n[i] * t),
            att,
            v,
            w: [0.0; 3],
            v_dot: [0.0; 3],
            w_dot: [0.0; 3],
        }
    }
}

/// What a test does to the fresh samples (which sensors are due).
type Corrupt<'a> = Box<dyn FnMut(&mut Samples, [bool; 5]) + 'a>;

/// Sample periods in steps: pressure, IMU, compass, DVL, USBL.
const RATES: [usize; 5] = [5, 1, 5, 10, 50];
const H: f64 = 0.02;

/// One run: the filter stepped over `steps` steps of `H`, every sensor
/// sampled every `RATES[i]` steps from `truth` (then passed through
/// `corrupt`); returns (t, estimate at t, truth at t) after each step.
struct Run<'a> {
    settings: Settings,
    nav: Navigator,
    samples: Samples,
    counts: Counts,
    k: usize,
    truth: &'a dyn Fn(f64) -> Truth,
    corrupt: Corrupt<'a>,
}

impl<'a> Run<'a> {
    fn new(
        settings: Settings,
        pose: [f64; 6],
        from_sensors: bool,
        truth: &'a dyn Fn(f64) -> Truth,
    ) -> Run<'a> {
        Run::with_noise(settings, pose, from_sensors, truth, Box::new(|_, _| {}))
    }

    fn with_noise(
        settings: Settings,
        pose: [f64; 6],
        from_sensors: bool,
        truth: &'a dyn Fn(f64) -> Truth,
        mut corrupt: Corrupt<'a>,
    ) -> Run<'a> {
        let mut samples = measure(&truth(0.0), &settings.mounting, settings.g);
        corrupt(&mut samples, [true; 5]);
        let counts = [1; 5];
        let nav = Navigator::new(
            &settings,
            &Pose { eta: pose },
            &samples,
            counts,
            0.0,
            from_sensors,
        );
        Run {
            settings,
            nav,
            samples,
            counts,
            k: 0,
            truth,
            corrupt,
        }
    }

    /// One step; returns the time reached, the estimate and the truth there.
    fn step(&mut self) -> (f64, Estimate, Truth) {
        let t = self.k as f64 * H;
        if self.k > 0 {
            let fresh = measure(&(self.truth)(t), &self.settings.mounting, self.settings.g);
            let due = RATES.map(|n| self.k % n == 0);
            let mut next = self.samples;
            if due[0] {
                next.pressure_depth = fresh.pressure_depth;
            }
            if due[1] {
                next.gyro = fresh.gyro;
                next.accel = fresh.accel;
            }
            if due[2] {
                next.compass_heading = fresh.compass_heading;
            }
            if due[3] {
                next.dvl = fresh.dvl;
            }
            if due[4] {
                next.usbl = fresh.usbl;
            }
            (self.corrupt)(&mut next, due);
            self.samples = next;
            for (c, d) in self.counts.iter_mut().zip(due) {
                *c += i32::from(d);
            }
        }
        self.nav
            .step(&self.settings, &self.samples, &self.counts, t, H);
        self.k += 1;
        let t1 = self.k as f64 * H;
        (t1, self.nav.estimate(&self.samples), (self.truth)(t1))
    }

    fn run_for(&mut self, seconds: f64) -> (f64, Estimate, Truth) {
        let n = (seconds / H).round() as usize;
        let mut last = self.step();
        for _ in 1..n {
            last = self.step();
        }
        last
    }
}

fn no_bias() -> Settings {
    Settings {
        tau_bias: 0.0,
        ..Settings::default()
    }
}

/// Largest error of position, attitude (wrapped), velocity and rates.
fn errors(e: &Estimate, s: &Truth) -> [f64; 4] {
    let max = |a: &[f64], b: &[f64]| {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max)
    };
    let att: Vec<f64> = (0..3)
        .map(|i| wrap_angle(e.eta[3 + i] - s.att[i]))
        .collect();
    [
        max(&e.eta[..3], &s.pos),
        max(&att, &[0.0; 3]),
        max(&e.nu[..3], &s.v),
        max(&e.nu[3..], &s.w),
    ]
}

// ---------------------------------------------------------------------------
// Lever arms and initialization
// ---------------------------------------------------------------------------

#[test]
fn initialization_from_the_first_samples_removes_every_lever_arm_to_round_off() {
    let truth = at_rest([12.0, -7.5, 31.0], [0.25, -0.35, -2.9]);
    let mut run = Run::new(Settings::default(), [0.0; 6], true, &truth);
    let e = run.nav.estimate(&run.samples);
    let [pos, att, vel, rates] = errors(&e, &truth(0.0));
    // Every term is a few products of O(1) numbers: a few ulps of 31 m.
    assert!(pos < 1e-13, "position error {pos} m");
    assert!(att < 1e-14, "attitude error {att} rad");
    assert_eq!((vel, rates), (0.0, 0.0));
    // and it stays there: exact samples of a vehicle at rest are a fixed point.
    let (_, e, s) = run.run_for(30.0);
    let [pos, att, vel, rates] = errors(&e, &s);
    assert!(
        pos < 1e-13 && att < 1e-14 && vel == 0.0 && rates == 0.0,
        "{e:?}"
    );
}

#[test]
fn the_dvl_lever_arm_is_removed_exactly_while_rotating_about_every_axis() {
    // One DVL sample while the vehicle rotates about all three axes: the
    // DVL point moves at v + ω × r_dvl; the estimate is the CO's v.
    let mounting = Mounting {
        dvl: [0.4, -0.3, 0.25],
        ..Mounting::default()
    };
    let settings = Settings {
        mounting,
        ..Settings::default()
    };
    let s = Truth {
        pos: [0.0; 3],
        att: [0.1, -0.2, 0.3],
        v: [0.31, -0.07, 0.12],
        w: [0.2, -0.15, 0.27],
        v_dot: [0.0; 3],
        w_dot: [0.0; 3],
    };
    let samples = measure(&s, &mounting, settings.g);
    let mut nav = Navigator::new(&settings, &Pose::default(), &samples, [0; 5], 0.0, false);
    nav.step(&settings, &samples, &[0, 0, 0, 1, 0], 0.0, H);
    let e = nav.estimate(&samples);
    for i in 0..3 {
        assert!((e.nu[i] - s.v[i]).abs() < 1e-16, "{:?} vs {:?}", e.nu, s.v);
        assert_eq!(e.nu[3 + i], s.w[i]);
    }
}

// ---------------------------------------------------------------------------
// Static tilted vehicle: first-order convergence with the set time constant
// ---------------------------------------------------------------------------

#[test]
fn tilt_and_heading_errors_decay_with_exactly_the_set_time_constants() {
    let att = [0.2, -0.15, 2.0];
    let truth = at_rest([3.0, -4.0, 12.0], att);
    let settings = Settings {
        tau_tilt: 3.0,
        tau_heading: 7.0,
        ..no_bias()
    };
    // Start level, heading 0 (init_from_sensors = 0): initial errors = att.
    let mut run = Run::new(settings, [3.0, -4.0, 12.0, 0.0, 0.0, 0.0], false, &truth);
    // Sample the errors at t = 1 s and t = 10 s (IMU every step, compass
    // every 5 steps: both on the grid) and fit τ = Δt / ln(e1/e2).
    let (t1, e1, _) = run.run_for(1.0);
    let (t2, e2, _) = run.run_for(9.0);
    let tau = |i: usize| (t2 - t1) / ((att[i] - e1.eta[3 + i]) / (att[i] - e2.eta[3 + i])).ln();
    // The sampled first-order lag e(t_k) = e(0) exp(−t_k/τ) holds exactly
    // at the samples; the tolerance is round-off in the logarithm.
    for (i, want) in [(0, 3.0), (1, 3.0), (2, 7.0)] {
        let got = tau(i);
        assert!(
            (got - want).abs() < 1e-9 * want,
            "axis {i}: measured tau {got} s, set {want} s"
        );
    }
    // The absolute error after 10 s: exp(−10/τ) of the initial one.
    // The absolute error after 10 s: the output at t holds the samples up
    // to t − h (IMU) and t − 5h (compass), each with the gain of the time
    // since the sample before it: e = e0 exp(−(t − Δ)/τ), Δ the sample period.
    let after = |i: usize, period: f64, tau: f64| att[i] * (-(t2 - period) / tau).exp();
    assert!(((att[0] - e2.eta[3]) - after(0, H, 3.0)).abs() < 1e-12);
    assert!(((att[2] - e2.eta[5]) - after(2, RATES[2] as f64 * H, 7.0)).abs() < 1e-12);
    // After 40 τ_heading, everything is the truth, depth and USBL included.
    let (_, e, s) = run.run_for(280.0);
    let [pos, attitude, _, _] = errors(&e, &s);
    assert!(pos < 1e-12 && attitude < 1e-12, "{pos} m, {attitude} rad");
}

#[test]
fn with_the_bias_integrator_the_tilt_error_follows_the_critically_damped_response() {
    // Default τ = 5 s, τ_b = 20 s = 4τ: a double pole at −1/(2τ); from
    // e(0) = e0, ė(0) = −e0/τ (no bias estimate yet):
    // e(t) = e0 (1 − t/2τ) exp(−t/2τ).
    let att = [0.1, 0.0, 0.0];
    let truth = at_rest([0.0; 3], att);
    let settings = Settings::default();
    let mut run = Run::new(settings, [0.0; 6], false, &truth);
    let mut worst: f64 = 0.0;
    for _ in 0..2000 {
        let (t, e, _) = run.step();
        let want = att[0] * (1.0 - t / 10.0) * (-t / 10.0).exp();
        worst = worst.max(((att[0] - e.eta[3]) - want).abs());
    }
    // The filter is the explicit discretization of the continuous loop with
    // Δ = 0.02 s: its deviation is O(Δ/τ) = 0.4 % of e0 = 4e-4 rad;
    // measured 3.99e-4 rad, bound 1e-3 rad.
    assert!(
        worst < 1e-3,
        "largest deviation {worst} rad from the analytic response"
    );
}

#[test]
fn a_constant_gyro_bias_is_estimated_and_removed() {
    let att = [0.05, -0.08, 1.2];
    let truth = at_rest([0.0, 0.0, 5.0], att);
    let bias = [0.01, -0.02, 0.005];
    let corrupt = Box::new(move |s: &mut Samples, _due: [bool; 5]| {
        s.gyro = [0, 1, 2].map(|i| s.gyro[i] + bias[i]);
    });
    let mut run = Run::with_noise(Settings::default(), [0.0; 6], true, &truth, corrupt);
    let (_, e, s) = run.run_for(400.0);
    // Critically damped double pole at 1/(2τ) = 0.1 /s: after 400 s the
    // transient is (1 + 40) e^(−40) ≈ 2e-16 of its start.
    for (i, b) in bias.iter().enumerate() {
        assert!((e.gyro_bias[i] - b).abs() < 1e-10, "{:?}", e.gyro_bias);
        assert!(e.nu[3 + i].abs() < 1e-10, "rates {:?}", &e.nu[3..]);
    }
    let [pos, attitude, _, _] = errors(&e, &s);
    assert!(attitude < 1e-9 && pos < 1e-9, "{pos} m, {attitude} rad");
}

#[test]
fn without_bias_estimation_a_gyro_bias_leaves_the_analytic_steady_error() {
    // Sampled first-order loop with a rate error b: the estimate at the
    // grid points stands off by ε = b h / a, a = 1 − exp(−h/τ) (≈ b τ).
    let truth = at_rest([0.0; 3], [0.0; 3]);
    let b = 0.004;
    let corrupt = Box::new(move |s: &mut Samples, _due: [bool; 5]| s.gyro[0] += b);
    let mut run = Run::with_noise(no_bias(), [0.0; 6], true, &truth, corrupt);
    let (_, e, _) = run.run_for(200.0);
    let a = first_order_gain(H, 5.0);
    let want = b * H / a;
    assert!(
        (e.eta[3] - want).abs() < 1e-12,
        "roll error {} rad, analytic {want} rad",
        e.eta[3]
    );
    assert!((want - b * 5.0).abs() < 0.01 * b * 5.0);
}

// ---------------------------------------------------------------------------
// Constant-rate turn: heading across ±π, accelerometer compensation
// ---------------------------------------------------------------------------

#[test]
fn in_a_constant_turn_across_pi_the_estimate_is_the_truth_without_jumps() {
    let truth = turn(0.3, 0.2, 5.0, 3.0);
    let settings = Settings {
        usbl_gain: 0.0,
        ..Settings::default()
    };
    let mut run = Run::new(settings, [0.0; 6], true, &truth);
    let mut previous = run.nav.estimate(&run.samples).eta[5];
    let mut crossings = 0;
    let mut worst = [0.0f64; 4];
    for _ in 0..5000 {
        let (_, e, s) = run.step();
        let psi = e.eta[5];
        assert!(psi > -PI && psi <= PI, "psi = {psi}");
        let jump = wrap_angle(psi - previous);
        assert!((jump - 0.2 * H).abs() < 1e-12, "heading step {jump} rad");
        if (psi - previous).abs() > PI {
            crossings += 1;
        }
        previous = psi;
        for (w, x) in worst.iter_mut().zip(errors(&e, &s)) {
            *w = w.max(x);
        }
    }
    // 100 s at 0.2 rad/s from 3.0 rad: ψ passes π at 0.71 s, 3π at 32.1 s,
    // 5π at 63.5 s and 7π at 94.9 s.
    assert_eq!(crossings, 4);
    // Attitude, velocity and rates: exact samples, exact kinematics (the
    // rates carry the round-off of the bias integrators, measured 3.6e-15
    // rad/s).
    assert!(
        worst[1] < 1e-12 && worst[2] < 1e-15 && worst[3] < 1e-14,
        "{worst:?}"
    );
    // Position: pure dead reckoning (usbl_gain = 0), trapezoidal in the
    // rotation; local error U r² h³ / 12 per step, so after T = 100 s at
    // most U r² h² T / 12 = 4e-6 m (measured 3.98e-6 m: the local errors
    // add up along the track).
    let bound = 0.3 * 0.04 * H * H * 100.0 / 12.0;
    assert!(
        worst[0] < bound,
        "position error {} m > {bound} m",
        worst[0]
    );
}

#[test]
fn uncompensated_accelerometer_in_a_turn_gives_the_analytic_steady_tilt() {
    // Without compensation the accelerometer reads the centripetal force:
    // f = (−r² x_imu, r u − r² y_imu, −g) → tilt (φ_a, θ_a). The Euler
    // filter propagates the tilt error through T(Θ̂) r: with k = τ r the
    // small-angle steady state is φ̂ = (φ_a + k θ_a)/(1 + k²),
    // θ̂ = (θ_a − k φ_a)/(1 + k²).
    let (u, r) = (0.3, 0.2);
    let truth = turn(u, r, 5.0, 0.0);
    let settings = Settings {
        accel_compensation: false,
        ..no_bias()
    };
    let m = settings.mounting;
    let f = [-r * r * m.imu[0], r * u - r * r * m.imu[1], -settings.g];
    let phi_a = (-f[1]).atan2(-f[2]);
    let theta_a = f[0].atan2((f[1] * f[1] + f[2] * f[2]).sqrt());
    let k = settings.tau_tilt * r;
    let phi_ss = (phi_a + k * theta_a) / (1.0 + k * k);
    let theta_ss = (theta_a - k * phi_a) / (1.0 + k * k);
    let mut run = Run::new(settings, [0.0; 6], true, &truth);
    let (_, e, _) = run.run_for(200.0);
    // Neglected: second-order terms in the angles (|φ_a| ≈ 6e-3 rad, so
    // relative 4e-5) and the O(h r, h/τ) discretization (4e-3 relative);
    // measured 0.09 % (φ) and 0.2 % (θ) of |φ_a|, bound 1 %.
    let tol = 0.01 * phi_a.abs();
    assert!(
        (e.eta[3] - phi_ss).abs() < tol,
        "phi {} vs {phi_ss}",
        e.eta[3]
    );
    assert!(
        (e.eta[4] - theta_ss).abs() < tol,
        "theta {} vs {theta_ss}",
        e.eta[4]
    );
    // and it is a real error: half of φ_a for k = 1.
    assert!((phi_ss - phi_a / 2.0).abs() < 0.05 * phi_a.abs());
}

// ---------------------------------------------------------------------------
// Dive, dead reckoning drift and the USBL correction
// ---------------------------------------------------------------------------

#[test]
fn in_a_pitched_dive_the_depth_is_exact() {
    let truth = straight([0.0, 0.0, 1.0], [0.02, -0.12, 0.6], [0.25, 0.01, 0.08]);
    let mut run = Run::new(Settings::default(), [0.0; 6], true, &truth);
    let mut worst = [0.0f64; 4];
    for _ in 0..3000 {
        let (_, e, s) = run.step();
        for (w, x) in worst.iter_mut().zip(errors(&e, &s)) {
            *w = w.max(x);
        }
    }
    // 60 s at 0.1 m/s down: z from 1 m to ~4.8 m, exact to round-off.
    assert!(worst[0] < 1e-12 && worst[1] < 1e-14, "{worst:?}");
}

#[test]
fn a_dvl_bias_drifts_the_dead_reckoning_as_predicted_and_the_usbl_bounds_it() {
    let att = [0.0, 0.0, 0.7];
    let truth = straight([0.0; 3], att, [0.3, 0.0, 0.0]);
    let delta = [0.01, -0.004, 0.0];
    let corrupt = || {
        Box::new(move |s: &mut Samples, _due: [bool; 5]| {
            s.dvl = [0, 1, 2].map(|i| s.dvl[i] + delta[i]);
        })
    };
    let drift = apply(&rot(att[0], att[1], att[2]), delta);
    let rate = (drift[0] * drift[0] + drift[1] * drift[1]).sqrt();

    // usbl_gain = 0: pure dead reckoning, error R δ t.
    let settings = Settings {
        usbl_gain: 0.0,
        ..Settings::default()
    };
    let mut run = Run::with_noise(settings, [0.0; 6], true, &truth, corrupt());
    let (t, e, s) = run.run_for(100.0);
    for (i, d) in drift.iter().enumerate().take(2) {
        let err = e.eta[i] - s.pos[i];
        assert!(
            (err - d * t).abs() < 1e-12,
            "axis {i}: {err} m vs {}",
            d * t
        );
    }

    // usbl_gain = k, fixes every T = 1 s: e⁺ₙ₊₁ = (1 − k)(e⁺ₙ + δ T), so the
    // steady error grows from (1 − k) |δ| T / k + |δ| h after a fix to
    // |δ| T / k just before the next.
    let k = 0.1;
    let settings = Settings {
        usbl_gain: k,
        ..Settings::default()
    };
    let period = RATES[4] as f64 * H;
    let mut run = Run::with_noise(settings, [0.0; 6], true, &truth, corrupt());
    run.run_for(500.0);
    let (mut lo, mut hi) = (f64::MAX, 0.0f64);
    for _ in 0..RATES[4] * 5 {
        let (_, e, s) = run.step();
        let err = ((e.eta[0] - s.pos[0]).powi(2) + (e.eta[1] - s.pos[1]).powi(2)).sqrt();
        lo = lo.min(err);
        hi = hi.max(err);
    }
    let want_hi = rate * period / k;
    let want_lo = (1.0 - k) * rate * period / k + rate * H;
    assert!(
        (hi - want_hi).abs() < 1e-9,
        "largest error {hi} m, analytic {want_hi} m"
    );
    assert!(
        (lo - want_lo).abs() < 1e-9,
        "smallest error {lo} m, analytic {want_lo} m"
    );
}

// ---------------------------------------------------------------------------
// Noise attenuation
// ---------------------------------------------------------------------------

/// SplitMix64 with Box–Muller: reproducible standard normal numbers.
struct Gauss(u64);

impl Gauss {
    fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }

    fn normal(&mut self) -> f64 {
        let u1 = 1.0 - self.uniform();
        let u2 = self.uniform();
        (-2.0 * u1.ln()).sqrt() * (2.0 * PI * u2).cos()
    }
}

#[test]
fn compass_noise_is_attenuated_by_the_analytic_variance_ratio() {
    // Compass sampled every step with white noise σ: the heading estimate
    // is x⁺ = (1 − a) x + a m, variance ratio a / (2 − a).
    let truth = at_rest([0.0; 3], [0.0, 0.0, 0.5]);
    let sigma = 0.05;
    let tau = 1.0;
    let mut noise = Gauss(20261218);
    let corrupt = Box::new(move |s: &mut Samples, _due: [bool; 5]| {
        s.compass_heading = wrap_angle(s.compass_heading + sigma * noise.normal());
    });
    let settings = Settings {
        tau_heading: tau,
        ..no_bias()
    };
    let mut run = Run::with_noise(
        settings,
        [0.0, 0.0, 0.0, 0.0, 0.0, 0.5],
        false,
        &truth,
        corrupt,
    );
    run.run_for(20.0);
    let n = 1_000_000;
    let (mut sum, mut sum2) = (0.0, 0.0);
    let mut k = 0;
    while k < n {
        let (_, e, _) = run.step();
        if run.k % RATES[2] == 0 {
            // Only the compass samples' instants are independent updates.
            let x = e.eta[5] - 0.5;
            sum += x;
            sum2 += x * x;
        }
        k += 1;
    }
    let m = (n / RATES[2]) as f64;
    let var = sum2 / m - (sum / m).powi(2);
    // The compass samples every RATES[2] steps: a = 1 − exp(−5h/τ).
    let a = first_order_gain(RATES[2] as f64 * H, tau);
    let want = a / (2.0 - a) * sigma * sigma;
    // AR(1) with ρ = 1 − a over m samples: relative standard error of the
    // sample variance √(2/m · (1 + ρ²)/(1 − ρ²)) (≈ 1 % here); bound 4 of them.
    eprintln!(
        "measured variance ratio {:.5}, analytic {:.5}",
        var / (sigma * sigma),
        a / (2.0 - a)
    );
    let rho = 1.0 - a;
    let se = (2.0 / m * (1.0 + rho * rho) / (1.0 - rho * rho)).sqrt();
    assert!(
        (var / want - 1.0).abs() < 4.0 * se,
        "variance ratio {} vs analytic {} (4 se = {})",
        var / (sigma * sigma),
        a / (2.0 - a),
        4.0 * se
    );
}

#[test]
fn a_heading_error_across_pi_is_corrected_the_short_way() {
    // True heading −3.1 rad, estimate starting at +3.1 rad: the wrapped
    // innovation is 2π − 6.2 = 0.0832 rad, so ψ̂ moves up through π and
    // the error decays as e0 exp(−(t − Δ)/τ) without ever being large.
    let truth = at_rest([0.0; 3], [0.0, 0.0, -3.1]);
    let settings = no_bias();
    let mut run = Run::new(settings, [0.0, 0.0, 0.0, 0.0, 0.0, 3.1], false, &truth);
    let e0 = 2.0 * PI - 6.2;
    let mut worst: f64 = 0.0;
    let mut t = 0.0;
    let mut e = run.nav.estimate(&run.samples);
    for _ in 0..1500 {
        (t, e, _) = run.step();
        let err = wrap_angle(-3.1 - e.eta[5]);
        assert!(err > 0.0 && err <= e0, "error {err} rad at t = {t} s");
        worst = worst.max(err);
    }
    let want = e0 * (-(t - RATES[2] as f64 * H) / settings.tau_heading).exp();
    let err = wrap_angle(-3.1 - e.eta[5]);
    assert!((err - want).abs() < 1e-12, "{err} vs {want}");
    assert!(e.eta[5] < 0.0, "the estimate crossed to -pi: {}", e.eta[5]);
}

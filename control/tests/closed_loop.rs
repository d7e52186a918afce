//! Closed-loop missions of the controller against the default AMC ROV-IV
//! plant, with the timing the controller FMU sees under a Jacobi
//! co-simulation master: communication step h = 0.02 s and one step of
//! delay (the command computed from the measurement at t_k drives the plant
//! over [t_k+1, t_k+2]; over the first step the command is 0).
//!
//! Run `cargo test -p amc_rov_control --release --test closed_loop -- --ignored
//! --nocapture` for the metrics table of the four missions.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

use amc_rov_control::{Command, Controller, Measurement, Mode, References, Settings};
use amc_rov_iv::plant::Plant;
use amc_rov_iv::variables::{Input, Output, Param, RealVar};
use std::f64::consts::FRAC_PI_2;

/// Communication step \[s\].
const H: f64 = 0.02;

const ETA: [Output; 6] = [
    Output::x,
    Output::y,
    Output::z,
    Output::phi,
    Output::theta,
    Output::psi,
];
const NU: [Output; 6] = [
    Output::u,
    Output::v,
    Output::w,
    Output::p,
    Output::q,
    Output::r,
];

/// One recorded communication point: time, measurement, command.
struct Sample {
    t: f64,
    m: Measurement,
    c: Command,
}

struct Scenario {
    mode: Mode,
    refs: References,
    /// Plant start values (initial conditions).
    start: Vec<(Output, f64)>,
    /// Current [north, east, down] \[m/s\].
    current: [f64; 3],
    duration: f64,
    /// Plant parameters changed from their defaults.
    params: Vec<(Param, f64)>,
}

fn measure(plant: &Plant) -> Measurement {
    Measurement {
        eta: ETA.map(|o| plant.get(RealVar::Output(o))),
        nu: NU.map(|o| plant.get(RealVar::Output(o))),
    }
}

/// Runs a scenario with the default settings.
fn run(sc: &Scenario) -> Vec<Sample> {
    run_with(sc, &Settings::default())
}

fn run_with(sc: &Scenario, settings: &Settings) -> Vec<Sample> {
    settings.validate().unwrap();
    let mut plant = Plant::new();
    for &(p, v) in &sc.params {
        plant.set(RealVar::Param(p), v).unwrap();
    }
    for &(o, v) in &sc.start {
        plant.set(RealVar::Output(o), v).unwrap();
    }
    for (i, v) in [Input::current_n, Input::current_e, Input::current_d]
        .into_iter()
        .zip(sc.current)
    {
        plant.set(RealVar::Input(i), v).unwrap();
    }
    plant.initialize(None).unwrap();
    let mut ctl = Controller::new(sc.mode.clone()).unwrap();
    let mut applied = [0.0; 3];
    let steps = (sc.duration / H).round() as usize;
    let mut out = Vec::with_capacity(steps);
    for _ in 0..steps {
        let t = plant.time();
        let m = measure(&plant);
        let c = ctl.step(settings, &m, &sc.refs, H);
        for (i, v) in [Input::u1, Input::u2, Input::u3].into_iter().zip(applied) {
            plant.set(RealVar::Input(i), v).unwrap();
        }
        plant.step(t, H).unwrap();
        applied = c.u; // applied from the next communication point on
        out.push(Sample { t, m, c });
    }
    out
}

/// First time after which |err| stays below `band` to the end (None if it
/// does not).
fn settling_time(s: &[Sample], band: f64, err: impl Fn(&Sample) -> f64) -> Option<f64> {
    let last_out = s.iter().rposition(|x| err(x).abs() >= band);
    match last_out {
        None => Some(0.0),
        Some(i) if i + 1 < s.len() => Some(s[i + 1].t),
        Some(_) => None,
    }
}

fn max_abs<'a>(s: impl Iterator<Item = &'a Sample>, f: impl Fn(&Sample) -> f64) -> f64 {
    s.map(f).fold(0.0, |a: f64, v| a.max(v.abs()))
}

fn rms<'a>(s: impl Iterator<Item = &'a Sample>, f: impl Fn(&Sample) -> f64) -> f64 {
    let (sum, n) = s.fold((0.0, 0usize), |(a, n), x| (a + f(x).powi(2), n + 1));
    (sum / n.max(1) as f64).sqrt()
}

// ---------------------------------------------------------------- missions

/// (a) Dive from the surface to 2 m and hold.
fn dive() -> Vec<Sample> {
    run(&dive_scenario())
}

fn dive_scenario() -> Scenario {
    Scenario {
        mode: Mode::Manual,
        refs: References {
            z: 2.0,
            psi: 0.0,
            u: 0.0,
        },
        start: vec![],
        current: [0.0; 3],
        duration: 60.0,
        params: vec![],
    }
}

/// (b) 90° heading change at 1 m depth.
fn turn() -> Vec<Sample> {
    run(&turn_scenario())
}

fn turn_scenario() -> Scenario {
    Scenario {
        mode: Mode::Manual,
        refs: References {
            z: 1.0,
            psi: FRAC_PI_2,
            u: 0.0,
        },
        start: vec![(Output::z, 1.0)],
        current: [0.0; 3],
        duration: 60.0,
        params: vec![],
    }
}

/// (c) Lawnmower over 10 m (north) × 6 m (east) at 1.5 m, legs at
/// y = 0, 2, 4, 6, in a 0.2 m/s current towards east.
fn lawnmower_waypoints() -> Vec<[f64; 3]> {
    let z = 1.5;
    vec![
        [10.0, 0.0, z],
        [10.0, 2.0, z],
        [0.0, 2.0, z],
        [0.0, 4.0, z],
        [10.0, 4.0, z],
        [10.0, 6.0, z],
        [0.0, 6.0, z],
    ]
}

fn lawnmower_scenario() -> Scenario {
    Scenario {
        mode: Mode::Guidance {
            waypoints: lawnmower_waypoints(),
            station_keeping: false,
        },
        refs: References::default(),
        start: vec![(Output::z, 1.5)],
        current: [0.0, 0.2, 0.0],
        duration: 400.0,
        params: vec![],
    }
}

fn lawnmower_with(settings: &Settings) -> Vec<Sample> {
    run_with(&lawnmower_scenario(), settings)
}

/// (d) Station keeping at (2, 0, 1.5) in a 0.1 m/s current.
fn station_with(current: [f64; 3]) -> Vec<Sample> {
    run(&Scenario {
        mode: Mode::Guidance {
            waypoints: vec![[2.0, 0.0, 1.5]],
            station_keeping: true,
        },
        refs: References::default(),
        start: vec![(Output::z, 1.5)],
        current,
        duration: 300.0,
        params: vec![],
    })
}

// ---------------------------------------------------------------- metrics

/// Time \[s\] from which the step missions count as settled for the
/// "error after settling" metric (a fixed time, so the metric is not
/// tautological with the settling time).
const AFTER_T: f64 = 15.0;

struct StepMetrics {
    /// settling time into the band
    settling: Option<f64>,
    /// settling time into a fifth of the band
    settling_tight: Option<f64>,
    overshoot: f64,
    /// max |error| from `AFTER_T` on
    after_settling: f64,
    /// max |error| over the last 10 s
    final_error: f64,
    /// max |depth − 1| over the run (heading mission only)
    depth_dev: f64,
}

fn step_metrics(
    s: &[Sample],
    band: f64,
    reference: f64,
    y: impl Fn(&Sample) -> f64,
) -> StepMetrics {
    let err = |x: &Sample| reference - y(x);
    let settling = settling_time(s, band, err);
    let settling_tight = settling_time(s, band / 5.0, err);
    let overshoot = s
        .iter()
        .map(|x| -err(x) * reference.signum())
        .fold(0.0, f64::max);
    let t_end = s.last().unwrap().t;
    let after = max_abs(s.iter().filter(|x| x.t >= AFTER_T), err);
    StepMetrics {
        settling,
        settling_tight,
        overshoot,
        after_settling: after,
        final_error: max_abs(s.iter().filter(|x| x.t >= t_end - 10.0), err),
        depth_dev: max_abs(s.iter(), |x| x.m.eta[2] - 1.0),
    }
}

struct SurveyMetrics {
    reached: usize,
    mission_time: Option<f64>,
    /// over the long legs, all samples
    xte_rms_all: f64,
    xte_max_all: f64,
    /// over the long legs, excluding the first `EXCLUDE_M` of each
    xte_rms: f64,
    xte_max: f64,
    depth_max: f64,
}

/// Along-track distance after a switch onto a long leg excluded from the
/// "steady" cross-track metrics: the 90° turn from the short leg and the
/// build-up of the crab angle.
const EXCLUDE_M: f64 = 2.0;

fn survey_metrics(s: &[Sample]) -> SurveyMetrics {
    let wps = lawnmower_waypoints();
    let n = wps.len();
    let reached = s.iter().map(|x| x.c.waypoint_index).max().unwrap_or(0);
    let mission_time = s.iter().find(|x| x.c.waypoint_index == n).map(|x| x.t);
    // Long legs: targets 0, 2, 4, 6 (north or south along x).
    let on_long = |x: &&Sample| x.c.waypoint_index < n && x.c.waypoint_index % 2 == 0;
    let steady = |x: &&Sample| {
        let i = x.c.waypoint_index;
        // Leg start: x = 0 for northbound legs (targets 0, 4), 10 for southbound.
        let start_x = if i % 4 == 0 { 0.0 } else { 10.0 };
        on_long(x) && (x.m.eta[0] - start_x).abs() >= EXCLUDE_M
    };
    let xte = |x: &Sample| x.c.cross_track_error;
    SurveyMetrics {
        reached,
        mission_time,
        xte_rms_all: rms(s.iter().filter(on_long), xte),
        xte_max_all: max_abs(s.iter().filter(on_long), xte),
        xte_rms: rms(s.iter().filter(steady), xte),
        xte_max: max_abs(s.iter().filter(steady), xte),
        depth_max: max_abs(s.iter(), |x| x.m.eta[2] - 1.5),
    }
}

struct StationMetrics {
    /// first time the horizontal error stays below 0.25 m
    settling: Option<f64>,
    rms: f64,
    max: f64,
    depth_max: f64,
}

/// Station-keeping errors over the last `window` seconds.
fn station_metrics(s: &[Sample], window: f64) -> StationMetrics {
    let herr = |x: &Sample| (x.m.eta[0] - 2.0).hypot(x.m.eta[1]);
    let t_end = s.last().unwrap().t;
    let tail = || s.iter().filter(move |x| x.t >= t_end - window);
    StationMetrics {
        settling: settling_time(s, 0.25, herr),
        rms: rms(tail(), herr),
        max: max_abs(tail(), herr),
        depth_max: max_abs(tail(), |x| x.m.eta[2] - 1.5),
    }
}

#[test]
#[ignore = "prints the metrics table"]
fn print_metrics() {
    let d = step_metrics(&dive(), 0.05, 2.0, |x| x.m.eta[2]);
    println!(
        "dive 0->2 m: settling(5 cm) {:?} s, settling(1 cm) {:?} s, overshoot {:.4} m, max|e| after 15 s {:.4} m, last 10 s {:.5} m",
        d.settling, d.settling_tight, d.overshoot, d.after_settling, d.final_error
    );
    let b = step_metrics(&turn(), 2f64.to_radians(), FRAC_PI_2, |x| x.m.eta[5]);
    println!(
        "turn 90 deg: settling(2 deg) {:?} s, settling(0.4 deg) {:?} s, overshoot {:.3} deg, max|e| after 15 s {:.4} deg, last 10 s {:.5} deg, depth max dev {:.4} m",
        b.settling,
        b.settling_tight,
        b.overshoot.to_degrees(),
        b.after_settling.to_degrees(),
        b.final_error.to_degrees(),
        b.depth_dev
    );
    let s = Settings::default();
    for (name, settings) in [("ILOS", s), ("plain LOS", Settings { los_ki: 0.0, ..s })] {
        let c = survey_metrics(&lawnmower_with(&settings));
        println!(
            "lawnmower {name}: reached {}/7, mission time {:?} s, XTE long legs all: rms {:.3} max {:.3} m; excluding first {EXCLUDE_M} m: rms {:.3} max {:.3} m; depth max dev {:.4} m",
            c.reached, c.mission_time, c.xte_rms_all, c.xte_max_all, c.xte_rms, c.xte_max, c.depth_max
        );
    }
    for (name, cur) in [
        ("north 0.1", [0.1, 0.0, 0.0]),
        ("diagonal 0.1", [0.0707, 0.0707, 0.0]),
        ("east 0.1", [0.0, 0.1, 0.0]),
        ("south-west 0.1", [-0.0707, -0.0707, 0.0]),
    ] {
        let st = station_metrics(&station_with(cur), 100.0);
        println!(
            "station {name}: settling(0.25 m) {:?} s, last 100 s rms {:.3e} max {:.3e} m, depth max {:.3e} m",
            st.settling, st.rms, st.max, st.depth_max
        );
    }
}

// ------------------------------------------------------------------ tests

#[test]
fn dive_to_two_metres_settles_without_overshoot_beyond_the_band() {
    let m = step_metrics(&dive(), 0.05, 2.0, |x| x.m.eta[2]);
    // Full vertical thrust dives at 0.216 m/s: 2 m take at least 9.3 s.
    // Measured 9.56 s into ±5 cm; bound 12 s (25 % over the physical limit).
    let ts = m.settling.expect("never settled into ±5 cm");
    assert!((9.0..12.0).contains(&ts), "settling into ±5 cm at {ts} s");
    // Measured 12.2 s into ±1 cm; bound 15 s.
    let ts1 = m.settling_tight.expect("never settled into ±1 cm");
    assert!(ts1 < 15.0, "settling into ±1 cm at {ts1} s");
    // Requirement: within 5 cm after settling, so the overshoot must stay
    // inside that band (measured 2.2 cm).
    assert!(m.overshoot < 0.05, "overshoot {} m", m.overshoot);
    // Requirement |e_z| < 5 cm after settling (from 15 s on).
    assert!(
        m.after_settling < 0.05,
        "max |e_z| after 15 s {}",
        m.after_settling
    );
    // Much tighter at the end: the integrator has cancelled the 0.1 N
    // excess weight; measured 1.2 mm over the last 10 s, bound 5 mm.
    assert!(
        m.final_error < 0.005,
        "max |e_z| over the last 10 s {}",
        m.final_error
    );
}

#[test]
fn ninety_degree_turn_at_constant_depth() {
    let m = step_metrics(&turn(), 2f64.to_radians(), FRAC_PI_2, |x| x.m.eta[5]);
    // The turn saturates the differential thrust (turn rate ~1 rad/s), so
    // 90° need ≥ 1.6 s; measured 2.98 s into ±2°; bound 5 s.
    let ts = m.settling.expect("never settled into ±2°");
    assert!(ts < 5.0, "settling into ±2° at {ts} s");
    // Measured overshoot 0.34°; bound 3° (a well-damped response).
    assert!(
        m.overshoot.to_degrees() < 3.0,
        "overshoot {}°",
        m.overshoot.to_degrees()
    );
    // Inside ±2° from 15 s on, and the last 10 s below 0.5° (measured 0.26°:
    // the small heading integral bleeds off slowly, time constant Kp/Ki).
    assert!(
        m.after_settling.to_degrees() < 2.0,
        "{}°",
        m.after_settling.to_degrees()
    );
    assert!(
        m.final_error.to_degrees() < 0.5,
        "{}°",
        m.final_error.to_degrees()
    );
    // Requirement: depth held within 5 cm during the turn (measured 5 mm).
    assert!(m.depth_dev < 0.05, "depth deviation {} m", m.depth_dev);
}

#[test]
fn lawnmower_survey_in_a_cross_current_with_ilos() {
    let m = survey_metrics(&lawnmower_with(&Settings::default()));
    // Requirement: every waypoint reached.
    assert_eq!(m.reached, 7, "waypoints reached");
    // 46 m of path at 0.25–0.45 m/s over ground: ~150 s; measured 155 s;
    // bound 200 s (a vehicle that loops round a waypoint would exceed it).
    let t = m.mission_time.expect("mission not finished");
    assert!(t < 200.0, "mission time {t} s");
    // Steady cross-track error on the long legs in the 0.2 m/s cross
    // current, excluding the first 2 m after each switch onto a long leg:
    // measured rms 0.020 m, max 0.089 m; bounds 0.05 m rms (2.5 % of the
    // 2 m line spacing, so the survey lines keep their overlap) and 0.15 m.
    assert!(m.xte_rms < 0.05, "steady cross-track rms {} m", m.xte_rms);
    assert!(m.xte_max < 0.15, "steady cross-track max {} m", m.xte_max);
    // Including the transients: the switch happens on the 0.5 m circle, so
    // a long leg starts up to 0.5 m off its line; measured rms 0.116, max
    // 0.490; bounds 0.2 m rms and acceptance radius + 0.1 m.
    assert!(
        m.xte_rms_all < 0.2,
        "cross-track rms incl. transients {}",
        m.xte_rms_all
    );
    assert!(
        m.xte_max_all < 0.6,
        "cross-track max incl. transients {}",
        m.xte_max_all
    );
    // Requirement: depth within 5 cm (measured 5 mm).
    assert!(m.depth_max < 0.05, "depth deviation {} m", m.depth_max);
}

#[test]
fn plain_los_keeps_the_steady_error_theory_predicts_and_ilos_removes_it() {
    let plain = survey_metrics(&lawnmower_with(&Settings {
        los_ki: 0.0,
        ..Settings::default()
    }));
    let ilos = survey_metrics(&lawnmower_with(&Settings::default()));
    assert_eq!(plain.reached, 7);
    // Plain LOS settles where atan(e/Δ) equals the crab angle β. Holding
    // u = 0.25 m/s (body x, over ground) against 0.2 m/s across needs a
    // water speed U with U − 0.04/U = 0.25 (U = 0.361 m/s), sin β = 0.2/U,
    // so e = Δ tan β = 0.333 m for Δ = 0.5 m. Measured 0.333 (max) and
    // 0.325 (rms); bound ±20 % of the prediction for the rms.
    let u_w = (0.25 + (0.25f64 * 0.25 + 0.16).sqrt()) / 2.0;
    let predicted = 0.5 * (0.2 / u_w).asin().tan();
    assert!(
        (plain.xte_rms - predicted).abs() < 0.2 * predicted,
        "plain LOS rms {} vs predicted {predicted}",
        plain.xte_rms
    );
    // ILOS: at least five times smaller (measured 16×).
    assert!(
        ilos.xte_rms < plain.xte_rms / 5.0,
        "{} vs {}",
        ilos.xte_rms,
        plain.xte_rms
    );
}

#[test]
fn station_keeping_in_a_current() {
    // Current along the approach (north, 0.1 m/s): the vehicle settles
    // facing the point from downstream; measured error below 1e-12 m.
    let north = station_metrics(&station_with([0.1, 0.0, 0.0]), 100.0);
    let ts = north.settling.expect("never within 0.25 m");
    assert!(ts < 20.0, "settling {ts} s (measured 8.0 s)");
    assert!(
        north.rms < 0.01 && north.max < 0.01,
        "{} {}",
        north.rms,
        north.max
    );
    // Currents across the approach (north-east, east; and south-west, from
    // behind): the vehicle has no sway thruster, so it can hold the point
    // only facing upstream; the weathervaning line turns until it does.
    // Before it (bearing-only law) the vehicle circled the point at 0.068 m
    // rms. Measured over the last 100 s of 300: rms 1.3 / 0.9 / 0.4 mm, max
    // 1.8 / 1.2 / 0.6 mm; settling 17.7 / 20.6 / 8.3 s. Bounds: 1 cm (about
    // 5x the largest), 35 s.
    for (name, current) in [
        ("north-east", [0.0707, 0.0707, 0.0]),
        ("east", [0.0, 0.1, 0.0]),
        ("south-west", [-0.0707, -0.0707, 0.0]),
    ] {
        let m = station_metrics(&station_with(current), 100.0);
        assert!(
            m.settling.is_some_and(|t| t < 35.0),
            "{name}: settling {:?}",
            m.settling
        );
        assert!(
            m.rms < 0.01 && m.max < 0.01,
            "{name}: rms {} max {} m",
            m.rms,
            m.max
        );
        // Requirement: depth within 5 cm (measured < 1 mm).
        assert!(m.depth_max < 0.05, "{name}: depth {}", m.depth_max);
    }
    assert!(north.depth_max < 0.05);
}

/// The plant's thrust coefficients scaled by `sk`, its surge, heave and
/// yaw damping by `sd`, and every thruster lag set to `tau` \[s\].
fn perturbed(sk: f64, sd: f64, tau: f64) -> Vec<(Param, f64)> {
    let p = *Plant::new().parameters();
    vec![
        (Param::t1_k_fwd, p.t1_k_fwd * sk),
        (Param::t2_k_fwd, p.t2_k_fwd * sk),
        (Param::t3_k_fwd, p.t3_k_fwd * sk),
        (Param::t1_k_rev, p.t1_k_rev * sk),
        (Param::t2_k_rev, p.t2_k_rev * sk),
        (Param::t3_k_rev, p.t3_k_rev * sk),
        (Param::X_u, p.X_u * sd),
        (Param::X_uu, p.X_uu * sd),
        (Param::Z_w, p.Z_w * sd),
        (Param::Z_ww, p.Z_ww * sd),
        (Param::N_r, p.N_r * sd),
        (Param::N_rr, p.N_rr * sd),
        (Param::t1_tau, tau),
        (Param::t2_tau, tau),
        (Param::t3_tau, tau),
    ]
}

#[test]
fn default_gains_tolerate_plant_uncertainty() {
    // Coefficients estimated from geometry are uncertain by tens of
    // percent: ±20 % on thrust and damping (all four corners) and a doubled
    // or vanishing thruster lag. The requirements must still hold: depth
    // within 5 cm without overshooting that band, a damped turn, all
    // waypoints, steady cross-track rms < 5 cm (the nominal bound).
    let corners = [
        (0.8, 0.8, 0.2),
        (1.2, 1.2, 0.2),
        (0.8, 1.2, 0.2),
        (1.2, 0.8, 0.2),
        (1.0, 1.0, 0.4),
        (1.0, 1.0, 0.0),
    ];
    for (sk, sd, tau) in corners {
        let params = perturbed(sk, sd, tau);
        let case = format!("thrust x{sk}, damping x{sd}, lag {tau} s");
        let d = run(&Scenario {
            params: params.clone(),
            ..dive_scenario()
        });
        let d = step_metrics(&d, 0.05, 2.0, |x| x.m.eta[2]);
        // Measured worst 12.5 s (weak thrust, strong damping: slower dive)
        // and 4.6 cm overshoot (doubled lag); bounds 15 s and the 5 cm band;
        // final error measured worst 1.9 mm, nominal bound 5 mm.
        assert!(
            d.settling.is_some_and(|t| t < 15.0),
            "{case}: dive {:?}",
            d.settling
        );
        assert!(d.overshoot < 0.05, "{case}: dive overshoot {}", d.overshoot);
        assert!(
            d.final_error < 0.005,
            "{case}: dive final {}",
            d.final_error
        );
        let b = run(&Scenario {
            params: params.clone(),
            ..turn_scenario()
        });
        let b = step_metrics(&b, 2f64.to_radians(), FRAC_PI_2, |x| x.m.eta[5]);
        // Measured worst 3.8 s and 0.68°; nominal bounds 5 s and 3°.
        assert!(
            b.settling.is_some_and(|t| t < 5.0),
            "{case}: turn {:?}",
            b.settling
        );
        assert!(b.overshoot.to_degrees() < 3.0, "{case}: turn overshoot");
        assert!(
            b.depth_dev < 0.05,
            "{case}: depth during the turn {}",
            b.depth_dev
        );
        let c = run(&Scenario {
            params,
            ..lawnmower_scenario()
        });
        let c = survey_metrics(&c);
        assert_eq!(c.reached, 7, "{case}");
        // Measured worst 196 s with 20 % less thrust (the crab against the
        // current then needs full thrust); bound 250 s.
        assert!(
            c.mission_time.is_some_and(|t| t < 250.0),
            "{case}: {:?}",
            c.mission_time
        );
        // Measured worst steady rms 0.042 m; nominal bound 0.05 m.
        assert!(c.xte_rms < 0.05, "{case}: cross-track rms {}", c.xte_rms);
        assert!(c.depth_max < 0.05, "{case}: depth {}", c.depth_max);
    }
}

//! Closed-loop missions of the controller against the default AMC ROV-IV
//! plant, with the timing the controller FMU sees under a Jacobi
//! co-simulation master: communication step h = 0.02 s and one step of
//! delay (the command computed from the measurement at t_k drives the plant
//! over [t_k+1, t_k+2]; over the first step the command is 0).
//!
//! Run `cargo test -p amc_rov_pid --release --test closed_loop -- --ignored
//! --nocapture` for the metrics table of the four missions.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

use amc_rov_iv::plant::Plant;
use amc_rov_iv::variables::{Input, Output, RealVar};
use amc_rov_pid::control::angles::ssa;
use amc_rov_pid::control::{Command, Controller, Measurement, Mode, References, Settings};
use std::f64::consts::FRAC_PI_2;

/// Communication step [s].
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
    /// Current [north, east, down] [m/s].
    current: [f64; 3],
    duration: f64,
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
    run(&Scenario {
        mode: Mode::Manual,
        refs: References {
            z: 2.0,
            psi: 0.0,
            u: 0.0,
        },
        start: vec![],
        current: [0.0; 3],
        duration: 60.0,
    })
}

/// (b) 90° heading change at 1 m depth.
fn turn() -> Vec<Sample> {
    run(&Scenario {
        mode: Mode::Manual,
        refs: References {
            z: 1.0,
            psi: FRAC_PI_2,
            u: 0.0,
        },
        start: vec![(Output::z, 1.0)],
        current: [0.0; 3],
        duration: 60.0,
    })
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

fn lawnmower_with(settings: &Settings) -> Vec<Sample> {
    run_with(
        &Scenario {
            mode: Mode::Guidance {
                waypoints: lawnmower_waypoints(),
                station_keeping: false,
            },
            refs: References::default(),
            start: vec![(Output::z, 1.5)],
            current: [0.0, 0.2, 0.0],
            duration: 400.0,
        },
        settings,
    )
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
    })
}

// ---------------------------------------------------------------- metrics

struct StepMetrics {
    settling: Option<f64>,
    overshoot: f64,
    /// max |error| after settling
    after_settling: f64,
    /// max |error| over the last 10 s
    final_error: f64,
    /// max |depth − 1| over the run (heading mission only)
    depth_dev: f64,
}

fn step_metrics(s: &[Sample], band: f64, reference: f64, y: impl Fn(&Sample) -> f64) -> StepMetrics {
    let err = |x: &Sample| reference - y(x);
    let settling = settling_time(s, band, err);
    let overshoot = s
        .iter()
        .map(|x| -err(x) * reference.signum())
        .fold(0.0, f64::max);
    let t_end = s.last().unwrap().t;
    let after = settling.map_or(f64::INFINITY, |ts| {
        max_abs(s.iter().filter(|x| x.t >= ts), err)
    });
    StepMetrics {
        settling,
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
        "dive 0->2 m: settling(5 cm) {:?} s, overshoot {:.4} m, max|e| after settling {:.4} m, last 10 s {:.5} m",
        d.settling, d.overshoot, d.after_settling, d.final_error
    );
    let b = step_metrics(&turn(), 2f64.to_radians(), FRAC_PI_2, |x| x.m.eta[5]);
    println!(
        "turn 90 deg: settling(2 deg) {:?} s, overshoot {:.3} deg, max|e| after settling {:.4} deg, last 10 s {:.5} deg, depth max dev {:.4} m",
        b.settling,
        b.overshoot.to_degrees(),
        b.after_settling.to_degrees(),
        b.final_error.to_degrees(),
        b.depth_dev
    );
    let s = Settings::default();
    for (name, settings) in [
        ("ILOS", s),
        ("plain LOS", Settings { los_ki: 0.0, ..s }),
    ] {
        let c = survey_metrics(&lawnmower_with(&settings));
        println!(
            "lawnmower {name}: reached {}/7, mission time {:?} s, XTE long legs all: rms {:.3} max {:.3} m; excluding first {EXCLUDE_M} m: rms {:.3} max {:.3} m; depth max dev {:.4} m",
            c.reached, c.mission_time, c.xte_rms_all, c.xte_max_all, c.xte_rms, c.xte_max, c.depth_max
        );
    }
    for (name, cur) in [("north 0.1", [0.1, 0.0, 0.0]), ("diagonal 0.1", [0.0707, 0.0707, 0.0])] {
        let st = station_metrics(&station_with(cur), 100.0);
        println!(
            "station {name}: settling(0.25 m) {:?} s, last 100 s rms {:.4} max {:.4} m, depth max {:.4} m",
            st.settling, st.rms, st.max, st.depth_max
        );
    }
}

#[test]
#[ignore = "debug dump"]
fn dump_debug() {
    use std::io::Write;
    let which = std::env::var("MISSION").unwrap_or_default();
    let s = match which.as_str() {
        "lawn" => lawnmower_with(&Settings::default()),
        "diag" => station_with([0.0707, 0.0707, 0.0]),
        "turn" => turn(),
        _ => dive(),
    };
    let mut f = std::fs::File::create("/tmp/ctl_dump.csv").unwrap();
    writeln!(f, "t,x,y,z,psi,u,v,r,u1,u2,u3,psi_d,z_d,u_d,e,wp").unwrap();
    for x in s.iter().step_by(25) {
        writeln!(f, "{:.2},{:.3},{:.3},{:.4},{:.2},{:.3},{:.3},{:.3},{:.2},{:.2},{:.2},{:.2},{:.3},{:.3},{:.3},{}", x.t, x.m.eta[0], x.m.eta[1], x.m.eta[2], x.m.eta[5].to_degrees(), x.m.nu[0], x.m.nu[1], x.m.nu[5], x.c.u[0], x.c.u[1], x.c.u[2], x.c.psi_d.to_degrees(), x.c.z_d, x.c.u_d, x.c.cross_track_error, x.c.waypoint_index).unwrap();
    }
}

#[test]
#[ignore = "tuning sweep"]
fn sweep_tmp() {
    for k in [0.1, 0.2, 0.3, 0.5, 1.0] {
        for kpu in [20.0, 40.0, 80.0] {
        let s = Settings { station_gain: k, kp_u: kpu, ..Settings::default() };
        for cur in [[0.1, 0.0, 0.0], [0.0707, 0.0707, 0.0], [0.0, 0.1, 0.0]] {
            let r = run_with(&Scenario { mode: Mode::Guidance { waypoints: vec![[2.0, 0.0, 1.5]], station_keeping: true }, refs: References::default(), start: vec![(Output::z, 1.5)], current: cur, duration: 300.0 }, &s);
            let st = station_metrics(&r, 100.0);
            println!("S k {k} kpu {kpu} cur {cur:?}: ts {:?} rms {:.4} max {:.4}", st.settling, st.rms, st.max);
        }
        }
    }
}

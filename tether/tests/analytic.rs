//! The line model against analytic results (docs/tether.md, "Analytic
//! checks"): the transverse wave speed √(T/m) of a taut line, the energy
//! balance without damping or drag, the steady drag of a straight taut
//! cable in uniform normal flow, the no-compression rule, and the static
//! tension of a vertical hanging line.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

use amc_rov_tether::line::{segment_tension, Ends, Line, LineProperties};

fn fixed(top: [f64; 3], vehicle: [f64; 3]) -> Ends {
    Ends {
        top,
        top_velocity: [0.0; 3],
        vehicle,
        vehicle_velocity: [0.0; 3],
    }
}

/// A line in vacuum without gravity: no weight, drag or added mass.
fn bare(length: f64, segments: usize, mass: f64, ea: f64) -> LineProperties {
    LineProperties {
        length,
        mass_per_length: mass,
        ea,
        damping: 0.0,
        cdn: 0.0,
        cdt: 0.0,
        can: 0.0,
        cat: 0.0,
        segments,
        rho: 0.0,
        g: 0.0,
        ..LineProperties::default()
    }
}

/// Times at which `x` crosses zero upwards (linear interpolation).
fn upward_crossings(t: &[f64], x: &[f64]) -> Vec<f64> {
    let mut out = Vec::new();
    for k in 1..x.len() {
        if x[k - 1] < 0.0 && x[k] >= 0.0 {
            let f = -x[k - 1] / (x[k] - x[k - 1]);
            out.push(t[k - 1] + f * (t[k] - t[k - 1]));
        }
    }
    out
}

#[test]
fn a_taut_line_carries_transverse_waves_at_the_speed_sqrt_t_over_m() {
    // 10 m, 50 segments, 0.1 kg/m, EA 1e5 N stretched by 1 %: T = 1000 N.
    let (length, n, mass, ea, strain) = (10.0, 50, 0.1, 1.0e5, 0.01);
    let props = bare(length, n, mass, ea);
    let stretched = length * (1.0 + strain);
    let ends = fixed([0.0; 3], [stretched, 0.0, 0.0]);
    let mut line = Line::new(props, &ends).unwrap();
    let tension = ea * strain;
    assert!((line.tension(n / 2) - tension).abs() < 1e-6 * tension);
    // Mode 1: a half sine, 1 mm across (east). On the stretched line the
    // mass per length is m / (1 + ε), so c = √(T (1 + ε) / m) and the
    // period of the fundamental is 2 L (1 + ε) / c.
    let amplitude = 1e-3;
    for i in 1..n {
        let x = stretched * i as f64 / n as f64;
        let y = amplitude * (std::f64::consts::PI * i as f64 / n as f64).sin();
        assert!(line.set_node(i, [x, y, 0.0], [0.0; 3]));
    }
    let c = (tension * (1.0 + strain) / mass).sqrt();
    let expected = 2.0 * stretched / c;
    let h = 1e-4;
    let (mut t, mut times, mut ys) = (0.0, vec![], vec![]);
    while t < 6.0 * expected {
        line.advance_stable(&ends, [0.0; 3], h).unwrap();
        t += h;
        times.push(t);
        ys.push(line.node(n / 2).unwrap()[1]);
    }
    let crossings = upward_crossings(&times, &ys);
    assert!(crossings.len() >= 5, "{crossings:?}");
    let period = (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64;
    // The lumped chain's fundamental is slower by sin(π/2N)/(π/2N):
    // 1.6e-4 for N = 50; the bound 1e-3 leaves room for the integrator.
    let error = (period - expected).abs() / expected;
    assert!(
        error < 1e-3,
        "period {period} s vs 2L/c = {expected} s (c = {c} m/s): relative error {error:e}"
    );
}

/// The largest energy error over `duration` of a heavy line swinging
/// without damping, drag or added mass, with `substeps` per 1 ms step, and
/// the largest kinetic energy (the scale of the energy exchanged).
fn energy_error(substeps: usize, duration: f64) -> (f64, f64) {
    let props = LineProperties {
        length: 10.0,
        mass_per_length: 0.5,
        ea: 2.0e4,
        damping: 0.0,
        cdn: 0.0,
        cdt: 0.0,
        can: 0.0,
        cat: 0.0,
        segments: 20,
        ..LineProperties::default()
    };
    let ends = fixed([0.0; 3], [8.0, 0.0, 0.0]);
    // The initial parabola sags down; flip it up so that the line falls
    // through its hanging shape and swings.
    let mut line = Line::new(props, &ends).unwrap();
    for i in 1..props.segments {
        let p = line.node(i).unwrap();
        assert!(line.set_node(i, [p[0], p[1], -p[2]], [0.0; 3]));
    }
    let total = |l: &Line| {
        let e = l.energy();
        e.kinetic + e.strain + e.potential
    };
    let e0 = total(&line);
    let h = 1e-3;
    let (mut worst, mut kinetic) = (0.0f64, 0.0f64);
    let steps = (duration / h).round() as usize;
    for _ in 0..steps {
        line.advance(&ends, [0.0; 3], h, substeps).unwrap();
        worst = worst.max((total(&line) - e0).abs());
        kinetic = kinetic.max(line.energy().kinetic);
    }
    (worst, kinetic)
}

#[test]
fn without_damping_or_drag_the_energy_is_conserved_to_first_order() {
    // A heavy line falls through its hanging shape, snaps taut and swings
    // for 3 s; the worst energy error for 2, 4, …, 32 substeps per 1 ms.
    let runs: Vec<(f64, f64, f64)> = [2usize, 4, 8, 16, 32]
        .iter()
        .map(|&n| {
            let (error, kinetic) = energy_error(n, 3.0);
            (n as f64, error, kinetic)
        })
        .collect();
    let kinetic = runs[0].2;
    // The fall converts ~ 140 J of potential energy into kinetic energy.
    assert!(kinetic > 100.0, "kinetic {kinetic} J");
    // Symplectic Euler is first order: the error falls as 1/n. The
    // least-squares slope of log(error) against log(n) is -1; the worst
    // error over a snapping, undamped swing is a noisy measure (its local
    // ratios were 2.1 … 2.5 and 1.7 when written), hence ±0.25.
    let xs: Vec<f64> = runs.iter().map(|r| r.0.ln()).collect();
    let ys: Vec<f64> = runs.iter().map(|r| r.1.ln()).collect();
    let (mx, my) = (
        xs.iter().sum::<f64>() / xs.len() as f64,
        ys.iter().sum::<f64>() / ys.len() as f64,
    );
    let slope = xs
        .iter()
        .zip(&ys)
        .map(|(x, y)| (x - mx) * (y - my))
        .sum::<f64>()
        / xs.iter().map(|x| (x - mx).powi(2)).sum::<f64>();
    assert!(
        (-1.25..=-0.75).contains(&slope),
        "energy errors {runs:?}: slope {slope}"
    );
    // And it is small: below 0.5 % of the energy exchanged with 32 substeps.
    let finest = runs[runs.len() - 1].1;
    assert!(finest < 5e-3 * kinetic, "{finest} J of {kinetic} J");
}

#[test]
fn a_straight_taut_cable_in_normal_flow_carries_half_the_drag_at_each_end() {
    // Neutrally buoyant (m = ρA), very taut (EA 1e7 N, strain 1e-3: 1e4 N),
    // so that it stays straight: its sag in the flow is w L²/(8T) = 6 mm,
    // its slope at most 2.3e-3, and the normal flow is U cos(slope):
    // the drag differs from ½ ρ Cdn d L U² by less than 1e-5.
    let base = LineProperties::default();
    let props = LineProperties {
        length: 10.0,
        mass_per_length: base.rho * base.area(),
        ea: 1.0e7,
        damping: -1.0,
        segments: 20,
        ..base
    };
    let ends = fixed([0.0; 3], [10.01, 0.0, 0.0]);
    let mut line = Line::new(props, &ends).unwrap();
    let current = [0.0, 1.0, 0.0];
    for _ in 0..100 {
        line.advance_stable(&ends, current, 0.02).unwrap();
    }
    let drag = 0.5 * props.rho * props.cdn * props.diameter * props.length * 1.0 * 1.0;
    let (top, vehicle) = (line.top_force(), line.vehicle_force());
    for (end, f) in [("top", top), ("vehicle", vehicle)] {
        assert!(
            (f[1] - drag / 2.0).abs() < 1e-3 * drag,
            "{end}: east force {} N, half the drag {} N",
            f[1],
            drag / 2.0
        );
    }
    assert!((top[1] + vehicle[1] - drag).abs() < 1e-3 * drag);
}

#[test]
fn a_segment_never_pushes() {
    // Shorter than unstretched: no force, even while it is being stretched.
    assert_eq!(segment_tension(1e5, 50.0, 1.0, 0.99, 10.0), 0.0);
    assert_eq!(segment_tension(1e5, 50.0, 1.0, 1.0, 10.0), 0.0);
    // Stretched but shortening fast: the damping would push; clamped at 0.
    assert_eq!(segment_tension(1e5, 50.0, 1.0, 1.001, -10.0), 0.0);
    // Stretched and still: EA ε.
    let t = segment_tension(1e5, 50.0, 1.0, 1.001, 0.0);
    assert!((t - 100.0).abs() < 1e-9, "{t}");
    // Stretched and lengthening: EA ε + BA ε̇.
    let t = segment_tension(1e5, 50.0, 2.0, 2.002, 0.4);
    assert!((t - (100.0 + 50.0 * 0.4 / 2.0)).abs() < 1e-9, "{t}");
}

#[test]
fn a_line_whose_ends_close_in_carries_no_compression() {
    let props = LineProperties {
        g: 0.0,
        ..LineProperties::default()
    };
    let mut ends = fixed([0.0; 3], [19.0, 0.0, 0.0]);
    ends.vehicle_velocity = [-2.0, 0.0, 0.0];
    let mut line = Line::new(props, &ends).unwrap();
    let l = props.segment_length();
    let mut slack_seen = 0;
    for _ in 0..200 {
        line.advance_stable(&ends, [0.0; 3], 0.02).unwrap();
        ends.vehicle = line.node(props.segments).unwrap();
        for s in 0..props.segments {
            let a = line.node(s).unwrap();
            let b = line.node(s + 1).unwrap();
            let stretched =
                ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2) + (b[2] - a[2]).powi(2)).sqrt();
            assert!(line.tension(s) >= 0.0);
            if stretched <= l {
                slack_seen += 1;
                assert_eq!(line.tension(s), 0.0, "segment {s}: {stretched} m of {l} m");
            }
        }
    }
    // The ends came 8 m closer and the segments near the vehicle end were
    // compressed (408 segment-steps of 4000 when written): the rule above
    // was exercised, not vacuous.
    assert!(slack_seen >= 100, "{slack_seen}");
}

#[test]
fn a_vertical_hanging_line_carries_the_wet_weight_below_each_point() {
    // A heavy line (0.3 kg/m, wet weight 2.50 N/m) hanging 10.1 m down
    // from the top: taut throughout. At rest, each segment's tension exceeds
    // the bottom segment's by the wet weight of the nodes between them, and
    // the two ends carry the line's whole wet weight.
    let props = LineProperties {
        length: 10.0,
        mass_per_length: 0.3,
        ea: 1.0e4,
        damping: -1.0,
        cdn: 2.0,
        segments: 20,
        ..LineProperties::default()
    };
    let ends = fixed([0.0; 3], [0.0, 0.0, 10.1]);
    let mut line = Line::new(props, &ends).unwrap();
    for _ in 0..1000 {
        line.advance_stable(&ends, [0.0; 3], 0.02).unwrap();
    }
    let w = props.wet_weight_per_length();
    let l = props.segment_length();
    let n = props.segments;
    let bottom = line.tension(n - 1);
    assert!(bottom > 0.0);
    for i in 0..n {
        let expected = bottom + w * l * (n - 1 - i) as f64;
        assert!(
            (line.tension(i) - expected).abs() < 1e-6 * w * props.length,
            "segment {i}: {} N, expected {expected} N",
            line.tension(i)
        );
    }
    let carried = line.top_force()[2] + line.vehicle_force()[2];
    assert!(
        (carried - w * props.length).abs() < 1e-6 * w * props.length,
        "the ends carry {carried} N of the wet weight {} N",
        w * props.length
    );
}

#[test]
fn moving_both_ends_through_still_water_is_holding_them_in_a_current() {
    // Galilean invariance: ends moving at V through still water are ends
    // held still in the current −V (uniform gravity, no seabed). This runs
    // the top end's motion inputs and the current through the same physics.
    let props = LineProperties::default();
    let start = fixed([0.0, 0.0, 1.0], [12.0, 0.0, 9.0]);
    let current = [0.3, -0.2, 0.05];
    let velocity = [-0.3, 0.2, -0.05];
    let mut still = Line::new(props, &start).unwrap();
    let mut moving = still.clone();
    let h = 0.02;
    for k in 0..250 {
        still.advance_stable(&start, current, h).unwrap();
        let shift = k as f64 * h;
        let moved = |p: [f64; 3]| {
            [
                p[0] + velocity[0] * shift,
                p[1] + velocity[1] * shift,
                p[2] + velocity[2] * shift,
            ]
        };
        let ends = Ends {
            top: moved(start.top),
            top_velocity: velocity,
            vehicle: moved(start.vehicle),
            vehicle_velocity: velocity,
        };
        if k == 0 {
            for i in 1..props.segments {
                let p = moving.node(i).unwrap();
                assert!(moving.set_node(i, p, velocity));
            }
        }
        moving.advance_stable(&ends, [0.0; 3], h).unwrap();
    }
    let t = 250.0 * h;
    let (a, b) = (still.vehicle_force(), moving.vehicle_force());
    let scale = a.iter().map(|x| x * x).sum::<f64>().sqrt();
    assert!(scale > 0.5, "{a:?}");
    for k in 0..3 {
        assert!((a[k] - b[k]).abs() < 1e-6 * scale, "F_ext {a:?} vs {b:?}");
    }
    for i in 0..=props.segments {
        let (p, q) = (still.node(i).unwrap(), moving.node(i).unwrap());
        for k in 0..3 {
            let expected = p[k] + velocity[k] * t;
            assert!(
                (q[k] - expected).abs() < 1e-6,
                "node {i}: {q:?} vs {p:?} shifted"
            );
        }
    }
}

//! A jump of the vehicle end between communication points (issue 22,
//! `docs/tether.md`, "Jumps"): a master that does not set the inputs
//! during initialization, so the line was shaped for the start values, or
//! a repositioned vehicle. A jump larger than a tenth of a segment is
//! re-shaped (the line placed between the new ends as at initialization);
//! a smaller one is blended out over the step by the continuous end path.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

use amc_rov_tether::fmu::TetherFmu;
use amc_rov_tether::line::{Ends, Line, LineProperties};
use amc_rov_tether::variables::vr;
use fmi_export::Model;

const ATT: [u32; 3] = [vr::att_n, vr::att_e, vr::att_d];
const CURRENT: [f64; 3] = [0.0, 0.2, 0.0];

/// The default FMU initialized with the vehicle end at its start value
/// (12, 0, 8) m, the top end at the origin, 0.2 m/s east.
fn initialized(coupling: i32) -> TetherFmu {
    let mut fmu = TetherFmu::new();
    fmu.set_integer(vr::coupling, coupling);
    fmu.set_real(vr::current_e, CURRENT[1]).unwrap();
    fmu.setup_experiment(0.0, None);
    fmu.initialize(None).unwrap();
    fmu
}

fn force(fmu: &TetherFmu) -> [f64; 3] {
    [
        fmu.get_real(vr::F_ext_n),
        fmu.get_real(vr::F_ext_e),
        fmu.get_real(vr::F_ext_d),
    ]
}

fn norm(f: [f64; 3]) -> f64 {
    (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt()
}

/// The bound of `tether/tests/initial_shape.rs` for the default line: its
/// whole wet weight and drag across the current, 4.2 N at 0.2 m/s and
/// below (`docs/tether.md`, eq. 11).
fn line_loads() -> f64 {
    let p = LineProperties::default();
    p.wet_weight_per_length().abs() * p.length
        + 0.5 * p.rho * (p.cdn + std::f64::consts::PI * p.cdt) * p.diameter * p.length * 0.04
}

#[test]
fn a_24_m_jump_re_shapes_the_line_and_the_run_goes_on() {
    let from = [12.0, 0.0, 8.0];
    let to = [-12.0, 0.0, 8.0];
    // What the line did before issue 22: stepped from its old shape with
    // the end 24 m away, its state became non-finite.
    let p = LineProperties::default();
    let start = Ends {
        vehicle: from,
        ..Ends::default()
    };
    let mut line = Line::new(p, &start).unwrap();
    let jumped = Ends {
        vehicle: to,
        ..Ends::default()
    };
    let err = line.advance_stable(&jumped, CURRENT, 0.02).unwrap_err();
    assert!(err.contains("non-finite"), "{err}");
    for coupling in [0, 1, 2, 3] {
        let mut fmu = initialized(coupling);
        for (k, r) in ATT.into_iter().enumerate() {
            fmu.set_real(r, to[k]).unwrap();
        }
        let mut largest: f64 = 0.0;
        for k in 0..1000 {
            fmu.step(k as f64 * 0.02, 0.02).unwrap();
            let f = force(&fmu);
            assert!(f.iter().all(|c| c.is_finite()));
            largest = largest.max(norm(f));
        }
        assert_eq!(fmu.get_integer(vr::reshapes), 1, "coupling {coupling}");
        // The line now ends at the new position and hangs from it: over
        // 20 s the force on the vehicle stays below the line's loads.
        let n = fmu.get_integer(vr::segments) as u32;
        let end = [0, 1, 2].map(|k| fmu.get_real(vr::node_0_n + 3 * n + k));
        assert_eq!(end, to, "coupling {coupling}");
        println!(
            "coupling {coupling}: largest |F_ext| after the jump {largest:.3} N (bound {:.2} N)",
            line_loads()
        );
        assert!(largest < line_loads(), "coupling {coupling}: {largest} N");
    }
}

#[test]
fn a_jump_beyond_the_tethers_reach_is_re_shaped_straight_and_stretched() {
    // 30 m from the top end of a 20 m line: straight, every segment
    // stretched by half, as an initialization there would give.
    let mut fmu = initialized(2);
    let to = [0.0, 30.0, 0.0];
    for (k, r) in ATT.into_iter().enumerate() {
        fmu.set_real(r, to[k]).unwrap();
    }
    fmu.step(0.0, 0.02).unwrap();
    assert_eq!(fmu.get_integer(vr::reshapes), 1);
    let tension = fmu.get_real(vr::tension_vehicle);
    let expected = 5.0e4 * 0.5;
    assert!((tension - expected).abs() < 0.01 * expected, "{tension} N");
    for k in 1..100 {
        fmu.step(k as f64 * 0.02, 0.02).unwrap();
        assert!(force(&fmu).iter().all(|c| c.is_finite()));
    }
}

#[test]
fn a_small_jump_on_a_taut_line_is_blended_over_the_step() {
    // The default line nearly straight (ends 19.9 m apart, 20 m long) in
    // the current; the vehicle end jumps 5 cm further (a twentieth of a
    // segment: no re-shape). The linear end path puts the end there at
    // once, and the end segment (EA / l = 50 kN/m) answers with a spike;
    // the continuous path moves it there over the step.
    let mut peaks = Vec::new();
    for coupling in [0, 2] {
        let mut fmu = initialized(coupling);
        let start = [19.8, 0.0, 2.0];
        for (k, r) in ATT.into_iter().enumerate() {
            fmu.set_real(r, start[k]).unwrap();
        }
        for k in 0..500 {
            fmu.step(k as f64 * 0.02, 0.02).unwrap();
        }
        let settled = norm(force(&fmu));
        fmu.set_real(vr::att_n, start[0] + 0.05).unwrap();
        let mut peak: f64 = 0.0;
        for k in 500..600 {
            fmu.step(k as f64 * 0.02, 0.02).unwrap();
            peak = peak.max(norm(force(&fmu)));
        }
        let after = norm(force(&fmu));
        assert_eq!(fmu.get_integer(vr::reshapes), 1, "only the start re-shapes");
        println!("coupling {coupling}: settled {settled:.3} N, peak after a 5 cm jump {peak:.3} N, 2 s later {after:.3} N");
        peaks.push((peak, after));
    }
    // Both settle to the same force; the continuous path's peak is lower.
    assert!(
        (peaks[0].1 - peaks[1].1).abs() < 0.01 * peaks[0].1,
        "{peaks:?}"
    );
    assert!(peaks[1].0 < peaks[0].0, "{peaks:?}");
}

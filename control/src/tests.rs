//! Tests of the controller as a whole (state, settings, robustness).
#![allow(clippy::unwrap_used)]

use super::*;

fn guidance_mode() -> Mode {
    Mode::Guidance {
        waypoints: vec![[5.0, 0.0, 1.0], [5.0, 3.0, 1.5]],
        station_keeping: true,
    }
}

fn meas(x: f64, y: f64, z: f64, psi: f64, u: f64, w: f64, r: f64) -> Measurement {
    Measurement {
        eta: [x, y, z, 0.0, 0.0, psi],
        nu: [u, 0.0, w, 0.0, 0.0, r],
    }
}

#[test]
fn state_round_trips_through_values() {
    let s = Settings::default();
    let mut c = Controller::new(guidance_mode()).unwrap();
    for k in 0..50 {
        let kf = f64::from(k);
        c.step(
            &s,
            &meas(0.1 * kf, 0.3, 0.5, 0.2, 0.1, 0.01, 0.02),
            &References::default(),
            0.02,
        );
    }
    let st = c.state();
    assert!(st.guidance.started && st.previous_surge.is_some());
    let back = ControllerState::from_values(&st.to_values()).unwrap();
    assert_eq!(back, st);
    assert_eq!(
        ControllerState::from_values(&ControllerState::default().to_values()).unwrap(),
        ControllerState::default()
    );
    // Restoring it into a fresh controller continues identically.
    let mut d = Controller::new(guidance_mode()).unwrap();
    d.set_state(back).unwrap();
    let m = meas(5.0, 0.2, 0.9, 0.1, 0.2, 0.0, 0.0);
    let r = References::default();
    assert_eq!(c.step(&s, &m, &r, 0.02), d.step(&s, &m, &r, 0.02));
}

#[test]
fn from_values_refuses_nan_bad_flags_and_bad_index() {
    let good = ControllerState::default().to_values();
    for i in 0..STATE_VALUES {
        for bad in [f64::NAN, f64::INFINITY] {
            let mut v = good;
            v[i] = bad;
            let err = ControllerState::from_values(&v).unwrap_err();
            assert!(err.contains(&format!("value {i} ")), "{err}");
        }
    }
    for (i, bad) in [(3, 0.5), (5, 2.0), (8, -1.0), (8, 1.5), (8, 1e12)] {
        let mut v = good;
        v[i] = bad;
        assert!(
            ControllerState::from_values(&v).is_err(),
            "value {i} = {bad}"
        );
    }
    // An index that parses but is beyond the waypoint list.
    let mut v = good;
    v[8] = 3.0;
    let st = ControllerState::from_values(&v).unwrap();
    let mut c = Controller::new(guidance_mode()).unwrap();
    let err = c.set_state(st).unwrap_err();
    assert!(err.contains("beyond the 2 waypoints"), "{err}");
    assert_eq!(c.state(), ControllerState::default());
    v[8] = 2.0; // = the count: "finished" is valid
    c.set_state(ControllerState::from_values(&v).unwrap())
        .unwrap();
    let mut manual = Controller::new(Mode::Manual).unwrap();
    v[8] = 1.0;
    assert!(manual
        .set_state(ControllerState::from_values(&v).unwrap())
        .is_err());
}

/// A change to the default settings.
type Change = fn(&mut Settings);

#[test]
fn settings_validation_names_the_parameter() {
    assert_eq!(Settings::default().validate(), Ok(()));
    let cases: [(Change, &str); 8] = [
        (|s| s.kp_z = -1.0, "Kp_z = -1 must be >= 0"),
        (|s| s.kd_psi = -0.1, "Kd_psi = -0.1 must be >= 0"),
        (|s| s.ki_u = f64::NAN, "Ki_u = NaN is not a finite number"),
        (|s| s.u_max = 0.0, "u_max = 0 must be > 0"),
        (
            |s| s.u_max = f64::INFINITY,
            "u_max = inf is not a finite number",
        ),
        (|s| s.los_lookahead = 0.0, "los_lookahead = 0 must be > 0"),
        (
            |s| s.acceptance_radius = -2.0,
            "acceptance_radius = -2 must be > 0",
        ),
        (
            |s| s.cruise_speed = -0.1,
            "cruise_speed = -0.1 must be >= 0",
        ),
    ];
    for (change, want) in cases {
        let mut s = Settings::default();
        change(&mut s);
        assert_eq!(s.validate(), Err(want.to_string()));
    }
}

#[test]
fn new_refuses_empty_or_non_finite_waypoints() {
    let empty = Mode::Guidance {
        waypoints: vec![],
        station_keeping: false,
    };
    assert!(Controller::new(empty).unwrap_err().contains("at least one"));
    let nan = Mode::Guidance {
        waypoints: vec![[0.0, 0.0, 0.0], [1.0, f64::NAN, 0.0]],
        station_keeping: false,
    };
    assert_eq!(
        Controller::new(nan).unwrap_err(),
        "waypoint 2 is not finite"
    );
}

#[test]
fn manual_mode_signs() {
    let s = Settings::default();
    let mut c = Controller::new(Mode::Manual).unwrap();
    // Too shallow, heading to port of the reference, too slow: dive (u3 > 0),
    // turn to starboard (u1 > u2), push forward (u1 + u2 > 0).
    let refs = References {
        z: 2.0,
        psi: 0.5,
        u: 0.2,
    };
    let cmd = c.step(&s, &meas(0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0), &refs, 0.02);
    assert!(
        cmd.u[2] > 0.0 && cmd.u[0] > cmd.u[1] && cmd.u[0] + cmd.u[1] > 0.0,
        "{cmd:?}"
    );
    assert_eq!((cmd.z_d, cmd.psi_d, cmd.u_d), (2.0, 0.5, 0.2));
    assert_eq!((cmd.cross_track_error, cmd.waypoint_index), (0.0, 0));
    // Across ±π the heading error takes the short way: reference 179°,
    // heading −179° → turn to port (u1 < u2).
    c.reset();
    let refs = References {
        z: 1.0,
        psi: 179f64.to_radians(),
        u: 0.0,
    };
    let cmd = c.step(
        &s,
        &meas(0.0, 0.0, 1.0, (-179f64).to_radians(), 0.0, 0.0, 0.0),
        &refs,
        0.02,
    );
    assert!(cmd.u[0] < cmd.u[1], "{cmd:?}");
}

#[test]
fn no_nan_and_no_panic_for_extreme_finite_inputs() {
    let values = [
        0.0,
        -0.0,
        1e-300,
        -1e-300,
        1.0,
        -7.5,
        1e300,
        -1e300,
        f64::MAX,
    ];
    let mut settings = vec![Settings::default()];
    // Also settings that validate() refuses: step must still be finite.
    settings.push(Settings {
        los_lookahead: 0.0,
        acceptance_radius: 0.0,
        u_max: 0.0,
        ..Settings::default()
    });
    settings.push(Settings {
        kp_z: 1e300,
        kd_z: 1e300,
        kp_psi: 1e300,
        kd_psi: 1e300,
        kd_u: 1e300,
        los_ki: 1e300,
        station_gain: 1e300,
        ..Settings::default()
    });
    let modes = [
        Mode::Manual,
        guidance_mode(),
        Mode::Guidance {
            waypoints: vec![[0.0, 0.0, 0.0]],
            station_keeping: true,
        },
        Mode::Guidance {
            waypoints: vec![[0.0, 0.0, 0.0], [0.0, 0.0, 0.0]],
            station_keeping: false,
        },
    ];
    let mut count = 0;
    for s in &settings {
        for mode in &modes {
            let mut c = Controller::new(mode.clone()).unwrap();
            for (i, &a) in values.iter().enumerate() {
                for (j, &b) in values.iter().enumerate() {
                    let m = Measurement {
                        eta: [a, b, a, b, a, b],
                        nu: [b, a, b, a, b, a],
                    };
                    let refs = References { z: b, psi: a, u: b };
                    let dt = [0.02, 1e-300, 0.0, 1e300][(i + j) % 4];
                    let cmd = c.step(s, &m, &refs, dt);
                    let outs = [
                        cmd.u[0],
                        cmd.u[1],
                        cmd.u[2],
                        cmd.psi_d,
                        cmd.z_d,
                        cmd.u_d,
                        cmd.cross_track_error,
                    ];
                    assert!(
                        outs.iter().all(|v| v.is_finite()),
                        "{mode:?} {m:?} {dt}: {cmd:?}"
                    );
                    assert!(cmd.u.iter().all(|v| v.abs() <= s.u_max.max(0.0)));
                    assert!(c.state().to_values().iter().all(|v| v.is_finite()));
                    count += 1;
                }
            }
        }
    }
    assert_eq!(count, 3 * 4 * 81);
}

#[test]
fn non_finite_inputs_give_zero_thrust_and_keep_the_state() {
    let s = Settings::default();
    let mut c = Controller::new(guidance_mode()).unwrap();
    c.step(
        &s,
        &meas(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
        &References::default(),
        0.02,
    );
    let before = c.state();
    let cmd = c.step(
        &s,
        &meas(f64::NAN, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
        &References::default(),
        0.02,
    );
    assert_eq!(cmd.u, [0.0; 3]);
    assert_eq!(c.state(), before);
}

//! `rov identify` end to end: CSV logs of a surge and a yaw test, flown by the
//! model with known coefficients (the defaults × 1.3) and a constant velocity
//! bias, read by the binary, fitted, and written as a parameter file that
//! holds the known coefficients.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

use amc_rov_iv::physics::vehicle::Vehicle;
use amc_rov_iv::variables::{OutputValues, Param, Parameters};
use nalgebra::Vector3;
use std::fmt::Write as _;
use std::process::Command;

const FITTED: [Param; 6] = [
    Param::X_udot,
    Param::X_u,
    Param::X_uu,
    Param::N_rdot,
    Param::N_r,
    Param::N_rr,
];

fn truth() -> Parameters {
    let mut p = Parameters::default();
    for param in FITTED {
        *p.get_mut(param) *= 1.3;
    }
    p
}

/// Voltage levels \[V\], 2 s each after 2 s at rest.
const LEVELS: [f64; 16] = [
    8.0, 3.0, 12.0, 0.0, -6.0, -12.0, -2.0, 6.0, 12.0, 4.0, 0.0, -10.0, -4.0, 10.0, 1.0, -8.0,
];

/// Rows `time,test,u1,u2,u3,u,r` of one run at 20 Hz, `u` with a +0.003 m/s bias.
fn log(csv: &mut String, test: &str, volts: impl Fn(f64) -> [f64; 2]) {
    let (v, _) = Vehicle::new(&truth()).unwrap();
    let mut x = v.initial_state(&OutputValues::default());
    let dt = 0.05;
    let steps = ((2.0 + 2.0 * LEVELS.len() as f64) / dt).round() as usize;
    for k in 0..=steps {
        let t = k as f64 * dt;
        let level = ((t - 2.0) / 2.0).floor();
        let command = if t < 2.0 || level as usize >= LEVELS.len() {
            0.0
        } else {
            LEVELS[level as usize]
        };
        let [u1, u2] = volts(command);
        let held = v.hold_inputs([u1, u2, 0.0], Vector3::zeros());
        let o = v.outputs(&x, &held);
        writeln!(csv, "{t},{test},{u1},{u2},0,{},{}", o.u + 0.003, o.r).unwrap();
        v.advance(&mut x, &held, dt).unwrap();
    }
    // An empty test ends the run.
    writeln!(csv, ",,,,,,").unwrap();
}

#[test]
fn identify_reads_csv_logs_and_writes_the_known_coefficients() {
    let dir = std::env::temp_dir().join(format!("rov_identify_cli_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut csv = String::from("# synthetic pool tests\ntime,test,u1,u2,u3,u,r\n");
    log(&mut csv, "surge", |v| [v, v]);
    // Turn on the spot: the reversed thruster 1/0.6 stronger (k_rev = 0.6 k_fwd).
    log(&mut csv, "yaw", |v| {
        let a = 0.6 * v;
        if a >= 0.0 {
            [a, -a / 0.6]
        } else {
            [a / 0.6, -a]
        }
    });
    let logs = dir.join("pool.csv");
    std::fs::write(&logs, csv).unwrap();
    let out = dir.join("fitted.toml");
    let run = Command::new(env!("CARGO_BIN_EXE_rov"))
        .arg("identify")
        .arg("--out")
        .arg(&out)
        .arg(&logs)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(
        run.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&run.stderr)
    );
    assert!(stdout.contains("surge: 1 run, yaw: 1 run"), "{stdout}");
    assert!(stdout.contains("condition number"), "{stdout}");
    let text = std::fs::read_to_string(&out).unwrap();
    let fitted = amc_rov_iv::parameter_file::parse(&text, "fitted").unwrap();
    let t = truth();
    assert_eq!(fitted.len(), FITTED.len(), "{text}");
    for (param, value) in fitted {
        assert!(FITTED.contains(&param), "{}", param.name());
        let rel = (value - t.get(param)) / t.get(param);
        // Noise-free logs: exact to the integration rule (the bias is fitted).
        assert!(
            rel.abs() < 0.02,
            "{}: {value} vs {}",
            param.name(),
            t.get(param)
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

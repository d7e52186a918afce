//! Cost of one communication step (0.02 s) of the default tether (20 m,
//! 20 segments): the line model alone (`Line::advance_stable`, which takes
//! as many substeps as the stability limit needs) and the FMU's `step`
//! through the `fmi_export::Model` implementation, the vehicle end surging
//! sinusoidally in a current. `cargo bench -p amc_rov_tether`.
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use amc_rov_tether::fmu::TetherFmu;
use amc_rov_tether::line::{Ends, Line, LineProperties};
use amc_rov_tether::variables::vr;
use criterion::{criterion_group, criterion_main, Criterion};
use fmi_export::Model;
use std::hint::black_box;

const H: f64 = 0.02;

fn ends(t: f64) -> Ends {
    Ends {
        top: [0.0, 0.0, 0.0],
        top_velocity: [0.0; 3],
        vehicle: [12.0 + 0.5 * (0.6 * t).sin(), 0.0, 8.0],
        vehicle_velocity: [0.3 * (0.6 * t).cos(), 0.0, 0.0],
    }
}

fn line_step(c: &mut Criterion) {
    let props = LineProperties::default();
    let mut line = Line::new(props, &ends(0.0)).unwrap();
    let mut t = 0.0;
    let substeps = line.substeps_for(H).unwrap();
    c.bench_function(
        &format!("tether line: one 0.02 s step ({substeps} substeps, 20 segments)"),
        |b| {
            b.iter(|| {
                line.advance_stable(&ends(t), [0.2, 0.0, 0.0], H).unwrap();
                t += H;
                black_box(line.vehicle_force())
            })
        },
    );
}

fn fmu_step(c: &mut Criterion) {
    let mut fmu = TetherFmu::new();
    fmu.set_real(vr::current_n, 0.2).unwrap();
    fmu.initialize(None).unwrap();
    let mut t = 0.0;
    c.bench_function("tether FMU: set inputs, step 0.02 s, get F_ext", |b| {
        b.iter(|| {
            let e = ends(t);
            fmu.set_real(vr::att_n, e.vehicle[0]).unwrap();
            fmu.set_real(vr::att_vn, e.vehicle_velocity[0]).unwrap();
            fmu.step(t, H).unwrap();
            t += H;
            black_box(fmu.get_real(vr::F_ext_n))
        })
    });
}

criterion_group!(benches, line_step, fmu_step);
criterion_main!(benches);

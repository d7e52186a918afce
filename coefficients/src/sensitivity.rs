//! How much each coefficient group matters: steady surge speed, steady turn
//! rate, sink rate and roll period of the model (the crate's own
//! [`Vehicle`], RK4) for a parameter set and with each group scaled by
//! ±20 %; and the report `docs/coefficients.md`.

use super::estimate::{contribution_summary, format_significant, Estimate, StabilityMargins};
use super::vehicle::VehicleDescription;
use amc_rov_iv::physics::vehicle::{HeldInputs, ParameterError, StateVector, Vehicle};
use amc_rov_iv::variables::{OutputValues, Param, Parameters};
use nalgebra::Vector3;
use std::fmt::Write as _;

/// A group of coefficients scaled together.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Group {
    /// `X_u̇, Y_v̇, Z_ẇ`.
    AddedMassTranslational,
    /// `K_ṗ, M_q̇, N_ṙ`.
    AddedMassRotational,
    /// `X_u … N_r`.
    LinearDamping,
    /// `X_uu … N_rr`.
    QuadraticDamping,
    /// `I_x … I_yz` (the mass itself is kept: it sets the weight).
    Inertia,
    /// The centre of buoyancy relative to G, `x_b, y_b, z_b` (BG).
    Restoring,
    /// `t{1,2,3}_k_fwd`, `t{1,2,3}_k_rev`.
    ThrustGains,
}

impl Group {
    /// Every group, in report order.
    pub const ALL: [Group; 7] = [
        Group::AddedMassTranslational,
        Group::AddedMassRotational,
        Group::LinearDamping,
        Group::QuadraticDamping,
        Group::Inertia,
        Group::Restoring,
        Group::ThrustGains,
    ];

    /// Label in the report.
    pub fn label(self) -> &'static str {
        match self {
            Group::AddedMassTranslational => "added mass, translational",
            Group::AddedMassRotational => "added mass, rotational",
            Group::LinearDamping => "linear damping",
            Group::QuadraticDamping => "quadratic damping",
            Group::Inertia => "inertia",
            Group::Restoring => "BG (restoring)",
            Group::ThrustGains => "thrust gains",
        }
    }

    /// The parameters of the group.
    pub fn params(self) -> &'static [Param] {
        match self {
            Group::AddedMassTranslational => &[Param::X_udot, Param::Y_vdot, Param::Z_wdot],
            Group::AddedMassRotational => &[Param::K_pdot, Param::M_qdot, Param::N_rdot],
            Group::LinearDamping => &[
                Param::X_u,
                Param::Y_v,
                Param::Z_w,
                Param::K_p,
                Param::M_q,
                Param::N_r,
            ],
            Group::QuadraticDamping => &[
                Param::X_uu,
                Param::Y_vv,
                Param::Z_ww,
                Param::K_pp,
                Param::M_qq,
                Param::N_rr,
            ],
            Group::Inertia => &[
                Param::I_x,
                Param::I_y,
                Param::I_z,
                Param::I_xy,
                Param::I_xz,
                Param::I_yz,
            ],
            Group::Restoring => &[Param::x_b, Param::y_b, Param::z_b],
            Group::ThrustGains => &[
                Param::t1_k_fwd,
                Param::t1_k_rev,
                Param::t2_k_fwd,
                Param::t2_k_rev,
                Param::t3_k_fwd,
                Param::t3_k_rev,
            ],
        }
    }

    /// `p` with this group multiplied by `factor`.
    pub fn scaled(self, p: &Parameters, factor: f64) -> Parameters {
        let mut q = *p;
        for &param in self.params() {
            *q.get_mut(param) *= factor;
        }
        q
    }
}

/// The four manoeuvre results.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Metrics {
    /// Steady surge speed with both main thrusters at 12 V \[m/s\].
    pub surge_speed: f64,
    /// Steady turn rate with u1 = 12 V, u2 = 4 V \[rad/s\].
    pub turn_rate: f64,
    /// Steady heave speed with the vertical thruster at 12 V (down > 0) \[m/s\].
    pub sink_rate: f64,
    /// Roll period of the free decay from 5° \[s\]; NaN if it does not
    /// oscillate within the simulated time.
    pub roll_period: f64,
}

/// Communication step of the manoeuvres \[s\] (RK4 substeps of `h_max`).
const STEP: f64 = 0.05;

fn settle(v: &Vehicle, held: &HeldInputs, seconds: f64) -> Result<OutputValues, ParameterError> {
    let mut x = v.initial_state(&OutputValues::default());
    let steps = (seconds / STEP).round() as usize;
    for _ in 0..steps {
        v.advance(&mut x, held, STEP).map_err(|e| step_failed(&e))?;
    }
    Ok(v.outputs(&x, held))
}

fn step_failed(e: &amc_rov_iv::physics::vehicle::StepError) -> ParameterError {
    ParameterError {
        name: "simulation",
        value: match e {
            amc_rov_iv::physics::vehicle::StepError::NonFinite { after } => *after,
            amc_rov_iv::physics::vehicle::StepError::OutOfDomain { value, .. } => *value,
            amc_rov_iv::physics::vehicle::StepError::Substeps(_)
            | amc_rov_iv::physics::vehicle::StepError::ToleranceNotMet => f64::NAN,
        },
        rule: "the manoeuvre could not be simulated with this parameter set",
    }
}

/// Period of the roll free decay from `phi0`: mean spacing of the downward
/// zero crossings of φ (interpolated), over at most three periods.
fn roll_period(v: &Vehicle, phi0: f64) -> Result<f64, ParameterError> {
    let held = v.hold_inputs([0.0; 3], Vector3::zeros());
    let mut x: StateVector = v.initial_state(&OutputValues {
        phi: phi0,
        ..OutputValues::default()
    });
    let dt = 0.002;
    let (mut t, mut last) = (0.0, phi0);
    let mut crossings: Vec<f64> = Vec::new();
    while t < 60.0 && crossings.len() < 4 {
        v.advance(&mut x, &held, dt).map_err(|e| step_failed(&e))?;
        t += dt;
        let phi = v.outputs(&x, &held).phi;
        if last > 0.0 && phi <= 0.0 {
            crossings.push(t - dt * phi / (phi - last));
        }
        last = phi;
    }
    Ok(match (crossings.first(), crossings.last()) {
        (Some(a), Some(b)) if crossings.len() >= 2 => (b - a) / (crossings.len() - 1) as f64,
        _ => f64::NAN,
    })
}

/// Simulates the four manoeuvres for parameter set `p`.
pub fn metrics(p: &Parameters) -> Result<Metrics, ParameterError> {
    let (v, _) = Vehicle::new(p)?;
    let surge = settle(
        &v,
        &v.hold_inputs([12.0, 12.0, 0.0], Vector3::zeros()),
        120.0,
    )?;
    let turn = settle(
        &v,
        &v.hold_inputs([12.0, 4.0, 0.0], Vector3::zeros()),
        120.0,
    )?;
    let sink = settle(
        &v,
        &v.hold_inputs([0.0, 0.0, 12.0], Vector3::zeros()),
        120.0,
    )?;
    Ok(Metrics {
        surge_speed: surge.u,
        turn_rate: turn.r,
        sink_rate: sink.w,
        roll_period: roll_period(&v, 5f64.to_radians())?,
    })
}

/// One row of the sensitivity table.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Row {
    /// The group changed.
    pub group: Group,
    /// The factor applied (0.8 or 1.2).
    pub factor: f64,
    /// The results.
    pub metrics: Metrics,
}

/// The defaults' results and every group at 0.8 and 1.2.
#[derive(Clone, Debug, PartialEq)]
pub struct Sensitivity {
    /// Results of the unchanged parameter set.
    pub base: Metrics,
    /// Results with one group changed.
    pub rows: Vec<Row>,
}

/// Runs the sensitivity study around `p`.
pub fn sensitivity(p: &Parameters) -> Result<Sensitivity, ParameterError> {
    let base = metrics(p)?;
    let mut rows = Vec::new();
    for group in Group::ALL {
        for factor in [0.8, 1.2] {
            rows.push(Row {
                group,
                factor,
                metrics: metrics(&group.scaled(p, factor))?,
            });
        }
    }
    Ok(Sensitivity { base, rows })
}

fn change(new: f64, base: f64) -> String {
    if !(new.is_finite() && base.is_finite()) || base == 0.0 {
        return "n/a".into();
    }
    let c = 100.0 * (new - base) / base.abs();
    if c.abs() < 0.05 {
        "0.0 %".into()
    } else {
        format!("{c:+.1} %")
    }
}

const METRIC_NAMES: [&str; 4] = [
    "surge speed (12 V, 12 V)",
    "turn rate (12 V, 4 V)",
    "sink rate (u3 = 12 V)",
    "roll period (5° decay)",
];

fn values(m: &Metrics) -> [f64; 4] {
    [m.surge_speed, m.turn_rate, m.sink_rate, m.roll_period]
}

impl Sensitivity {
    /// The sensitivity table in Markdown: base values, then the change of
    /// each result for each group at −20 % and +20 %.
    pub fn markdown(&self) -> String {
        let mut out = String::new();
        let b = self.base;
        let _ = writeln!(
            out,
            "| coefficient group | change | {} |",
            METRIC_NAMES.join(" | ")
        );
        let _ = writeln!(out, "|---|---|---|---|---|---|");
        let _ = writeln!(
            out,
            "| (defaults) | | {:.4} m/s | {:.2} °/s | {:.4} m/s | {} |",
            b.surge_speed,
            b.turn_rate.to_degrees(),
            b.sink_rate,
            if b.roll_period.is_finite() {
                format!("{:.3} s", b.roll_period)
            } else {
                "no oscillation".into()
            }
        );
        for r in &self.rows {
            let v = values(&r.metrics);
            let base = values(&b);
            let cells: Vec<String> = v.iter().zip(base).map(|(n, o)| change(*n, o)).collect();
            let _ = writeln!(
                out,
                "| {} | {} | {} |",
                r.group.label(),
                if r.factor < 1.0 { "−20 %" } else { "+20 %" },
                cells.join(" | ")
            );
        }
        out
    }

    /// For each result, the group with the largest effect and its change.
    pub fn dominant(&self) -> Vec<(&'static str, Group, f64)> {
        let base = values(&self.base);
        (0..4)
            .filter_map(|k| {
                let best = self
                    .rows
                    .iter()
                    .map(|r| (r.group, relative(values(&r.metrics)[k], base[k])))
                    .filter(|(_, c)| c.is_finite())
                    .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))?;
                Some((METRIC_NAMES[k], best.0, best.1))
            })
            .collect()
    }
}

fn relative(new: f64, base: f64) -> f64 {
    (new - base) / base.abs()
}

/// Published coefficients of the BlueROV2 (heavy configuration) in the
/// benchmark simulator of von Benzon et al. (2022), magnitudes.
pub struct Reference {
    /// Name and unit.
    pub param: Param,
    /// Magnitude in the reference.
    pub value: f64,
    /// Power of the length ratio the coefficient scales with.
    pub length_power: i32,
}

/// BlueROV2: mass 13.5 kg and displaced volume 0.0134 m³ (von Benzon et al.
/// 2022), the values used for the length scale.
pub const BLUEROV2_VOLUME: f64 = 0.0134;

/// The BlueROV2 coefficients of von Benzon et al. (2022), as transcribed in
/// public implementations of their benchmark (see docs/coefficients.md for
/// the caveat): added mass, linear and quadratic damping.
pub const BLUEROV2: [Reference; 18] = [
    Reference {
        param: Param::X_udot,
        value: 6.36,
        length_power: 3,
    },
    Reference {
        param: Param::Y_vdot,
        value: 7.12,
        length_power: 3,
    },
    Reference {
        param: Param::Z_wdot,
        value: 18.68,
        length_power: 3,
    },
    Reference {
        param: Param::K_pdot,
        value: 0.189,
        length_power: 5,
    },
    Reference {
        param: Param::M_qdot,
        value: 0.135,
        length_power: 5,
    },
    Reference {
        param: Param::N_rdot,
        value: 0.222,
        length_power: 5,
    },
    Reference {
        param: Param::X_u,
        value: 13.7,
        length_power: 2,
    },
    Reference {
        param: Param::Y_v,
        value: 0.0,
        length_power: 2,
    },
    Reference {
        param: Param::Z_w,
        value: 33.0,
        length_power: 2,
    },
    Reference {
        param: Param::K_p,
        value: 0.0,
        length_power: 4,
    },
    Reference {
        param: Param::M_q,
        value: 0.8,
        length_power: 4,
    },
    Reference {
        param: Param::N_r,
        value: 0.0,
        length_power: 4,
    },
    Reference {
        param: Param::X_uu,
        value: 141.0,
        length_power: 2,
    },
    Reference {
        param: Param::Y_vv,
        value: 217.0,
        length_power: 2,
    },
    Reference {
        param: Param::Z_ww,
        value: 190.0,
        length_power: 2,
    },
    Reference {
        param: Param::K_pp,
        value: 1.19,
        length_power: 5,
    },
    Reference {
        param: Param::M_qq,
        value: 0.47,
        length_power: 5,
    },
    Reference {
        param: Param::N_rr,
        value: 1.5,
        length_power: 5,
    },
];

/// The linearisation speeds whose stability margins the report compares \[m/s\].
pub const LINEARISATION_SPEEDS: [f64; 4] = [0.1, 0.15, 0.25, 0.5];

/// The report `docs/coefficients.md`.
pub fn report(
    description: &VehicleDescription,
    estimate: &Estimate,
    description_path: &str,
) -> Result<String, ParameterError> {
    let p = estimate.parameters();
    let s = sensitivity(&p)?;
    let m = StabilityMargins::of(&p);
    let mut out = String::new();
    let w = |out: &mut String, text: &str| {
        let _ = writeln!(out, "{text}");
    };
    w(
        &mut out,
        &format!("# Hydrodynamic coefficients of the {}\n", estimate.vehicle),
    );
    w(&mut out, &format!(
        "Generated by `rov sensitivity {description_path} --out docs/coefficients.md` (do not edit by hand).\n\
         The FMU's default parameters are the estimate below (`rov estimate {description_path}`), see\n\
         [`parameters.md`](parameters.md); the component list and every assumption about it are in\n\
         `{description_path}`.\n"
    ));
    w(&mut out, "## Method\n");
    w(&mut out, "The vehicle is a list of cylinders (PVC pipes, housings, motor cans), boxes and ellipsoids\n\
        (floats, weights). Each is reduced to mass, displaced volume, inertia about its own centre, added\n\
        mass per direction and projected areas with drag coefficients; the totals are sums over the\n\
        components, moved to G, which is the model's CO.\n\n\
        - **Added mass**: circular cylinders by 2-D strip theory with `Ca = 1` across the axis (DNV-RP-C205\n  \
        App. D, Table D-1), zero along an open pipe, the spheroid of the same length/diameter along a\n  \
        sealed one (Lamb); the water inside a flooded pipe moves with it across its axis and is added;\n  \
        boxes by the Table D-1 rectangle on their longest edge; ellipsoids (floats) by Lamb's\n  \
        coefficients. Rotation: each component's own added inertia plus its translational added mass\n  \
        times the squared arm about G. **Interaction between components (shielding, blockage of the\n  \
        frame) is neglected**, and so are the off-diagonal terms: the model has a diagonal `M_A`.\n\
        - **Quadratic damping** `½ ρ C_d A` per projection; cylinders across `C_d = 1 + 10 Re^(−2/3)`\n  \
        (White's fit, about 1.0–1.2 here) with White's finite-length factor for free ends, along them\n  \
        White's table for short cylinders or, for open pipes, the ring plus ITTC-1957 friction; boxes\n  \
        1.07, ellipsoids by fineness (White Table 7.3). Rotation: the same projected strips over the\n  \
        arm, `½ ρ C_d ∫|s|³ dA`, the two velocity components of a rotation taken independently.\n\
        - **Linear damping**: every strip's quadratic drag linearised at one local flow speed\n  \
        `U_lin` (`[hydrodynamics] linearisation_speed` of the description), `½ ρ C_d U_lin A` and\n  \
        `½ ρ C_d U_lin ∫ s² dA`; see the stability margins below for the choice of `U_lin`.\n");

    w(&mut out, "## The estimate\n");
    w(&mut out, &format!(
        "G lies at ({:.4}, {:.4}, {:.4}) m in the design frame and CB at ({:.4}, {:.4}, {:.4}) m.\n",
        estimate.design_cg[0], estimate.design_cg[1], estimate.design_cg[2],
        estimate.design_cb[0], estimate.design_cb[1], estimate.design_cb[2]
    ));
    w(
        &mut out,
        "| parameter | value | unit | largest contributions (share of the value) |",
    );
    w(&mut out, "|---|---|---|---|");
    for c in &estimate.coefficients {
        if c.contributions.is_empty() {
            continue;
        }
        w(
            &mut out,
            &format!(
                "| `{}` | {} | {} | {} |",
                c.param.name(),
                format_significant(c.value, 5),
                c.param.unit(),
                contribution_summary(c, 4)
            ),
        );
    }
    w(&mut out, "\nThe remaining parameters (thruster layout and gains, water) are taken from the description as\n\
        they stand; [`parameters.md`](parameters.md) lists them all.\n");

    w(&mut out, "\n## Straight-line stability margins\n");
    w(&mut out, &format!(
        "With the analytic full-voltage surge speed u₀ = {:.4} m/s (thrust = drag):\n\n\
         - **Yaw**: the sway–yaw damping product `Y_v N_r` = {:.4} against the destabilising Munk term\n  \
         `(m − X_u̇)(X_u̇ − Y_v̇) u₀²` = {:.4}: ratio {:.2} (the physics tests require > 1.5).\n\
         - **Pitch**: the restoring stiffness `z_g W − z_b B` = {:.4} N·m/rad against the Munk moment\n  \
         `(X_u̇ − Z_ẇ) u₀²` = {:.4} N·m/rad: ratio {:.2}.\n",
        m.surge_speed,
        m.yaw_damping,
        m.yaw_munk,
        m.yaw_damping / m.yaw_munk,
        m.pitch_restoring,
        m.pitch_munk,
        m.pitch_restoring / m.pitch_munk
    ));
    w(
        &mut out,
        &format!(
            "### Why the linear damping is linearised at {} m/s\n\n\
         The linearisation speed `U_lin` sets every linear damping term (`X_u = U_lin X_uu` in\n\
         translation). The margins of the same description with other values of `U_lin`:\n",
            format_significant(description.hydrodynamics.linearisation_speed, 3)
        ),
    );
    w(
        &mut out,
        "| `U_lin` | u₀ | `Y_v N_r` | yaw Munk term | yaw ratio | pitch ratio |",
    );
    w(&mut out, "|---|---|---|---|---|---|");
    for u_lin in LINEARISATION_SPEEDS {
        let mut d = description.clone();
        d.hydrodynamics.linearisation_speed = u_lin;
        let alternative = super::estimate::estimate(&d).map_err(|_| ParameterError {
            name: "linearisation_speed",
            value: u_lin,
            rule: "the description could not be estimated with this linearisation speed",
        })?;
        let k = StabilityMargins::of(&alternative.parameters());
        w(
            &mut out,
            &format!(
                "| {} m/s | {:.4} m/s | {:.4} | {:.4} | {:.2} | {:.2} |",
                format_significant(u_lin, 3),
                k.surge_speed,
                k.yaw_damping,
                k.yaw_munk,
                k.yaw_damping / k.yaw_munk,
                k.pitch_restoring / k.pitch_munk
            ),
        );
    }
    w(&mut out, "\nBelow a yaw ratio of 1 the straight course is unstable in the linear sense (a sway–yaw\n\
        disturbance grows); the physics tests require 1.5, which the lowest speeds miss. The diagonal\n\
        model has no sway–yaw cross-damping (`Y_r`, `N_v`), which on a real frame adds course\n\
        stability; the linear terms stand in for it as well as for the drag at the low speeds of\n\
        station keeping, where `|u| u` vanishes.\n");

    w(&mut out, "## Sensitivity\n");
    w(&mut out, "Each coefficient group multiplied by 0.8 and 1.2, everything else at the estimate; results of the\n\
        model itself (RK4, 0.05 s steps of at most `h_max`, 120 s from rest for the steady values).\n\
        Turn: u1 = 12 V, u2 = 4 V. Sink rate: vertical thruster at 12 V (down is positive; the vehicle\n\
        is also slightly heavy). Roll period: free decay from 5° with the thrusters off.\n");
    out.push_str(&s.markdown());
    w(
        &mut out,
        "\nWhat matters for which manoeuvre (largest change of each result):\n",
    );
    for (metric, group, c) in s.dominant() {
        w(
            &mut out,
            &format!("- {metric}: **{}** ({:+.1} %)", group.label(), 100.0 * c),
        );
    }
    w(&mut out, "\nSteady speeds depend only on thrust against damping: the inertia groups leave them unchanged\n\
        (the turn rate only through the small cross-coupling of the Munk and Coriolis terms). The roll\n\
        period depends on the restoring moment and the roll inertia (rigid plus added), `T ≈ 2π √((I_x − K_ṗ) / (−z_b B))`\n\
        for small damping. Thrust and damping errors are the ones a pool test should pin down first.\n");

    w(&mut out, "## Comparison with a published open-frame ROV\n");
    let lambda = (p.volume / BLUEROV2_VOLUME).cbrt();
    w(&mut out, &format!(
        "The BlueROV2 (heavy configuration: 13.5 kg, displaced volume 0.0134 m³) is a low-cost\n\
         open-frame ROV like the AMC ROV-IV. Its coefficients below are those of the benchmark\n\
         simulator of von Benzon, Sørensen, Uth, Jouffroy, Liniger and Pedersen, *An Open-Source\n\
         Benchmark Simulator: Control of a BlueROV2 Underwater Robot*, J. Mar. Sci. Eng. 10(12):1898,\n\
         2022, <https://doi.org/10.3390/jmse10121898>. **Caveat**: we could not read that paper's\n\
         parameter table itself; the numbers are as transcribed, identically, in two independent public\n\
         implementations of the benchmark that cite the paper, so treat them as unverified against the\n\
         original.\n\n\
         Scaling rule: geometric similarity with the length ratio λ = (∇_AMC / ∇_BlueROV2)^(1/3) =\n\
         {lambda:.4} from the displaced volumes, and the same speeds: added mass ∝ λ³, added inertia\n\
         ∝ λ⁵, quadratic drag ∝ λ² (area), its rotational terms ∝ λ⁵, linear damping ∝ λ² and its\n\
         rotational terms ∝ λ⁴. Magnitudes (the model's signs are negative):\n"
    ));
    w(
        &mut out,
        "| parameter | BlueROV2 | scaled to AMC ROV-IV | AMC ROV-IV estimate | estimate / scaled |",
    );
    w(&mut out, "|---|---|---|---|---|");
    for r in &BLUEROV2 {
        let scaled = r.value * lambda.powi(r.length_power);
        let own = p.get(r.param).abs();
        let ratio = if scaled > 0.0 {
            format!("{:.2}", own / scaled)
        } else {
            "(reference 0)".into()
        };
        w(
            &mut out,
            &format!(
                "| `{}` | {} | {} | {} | {} |",
                r.param.name(),
                format_significant(r.value, 4),
                format_significant(scaled, 3),
                format_significant(own, 3),
                ratio
            ),
        );
    }
    let range = |params: &[Param]| -> (f64, f64) {
        BLUEROV2
            .iter()
            .filter(|r| params.contains(&r.param) && r.value > 0.0)
            .map(|r| p.get(r.param).abs() / (r.value * lambda.powi(r.length_power)))
            .fold((f64::INFINITY, 0.0), |(lo, hi), x| (lo.min(x), hi.max(x)))
    };
    let (t_lo, t_hi) = range(&[
        Param::X_udot,
        Param::Y_vdot,
        Param::Z_wdot,
        Param::X_uu,
        Param::Y_vv,
        Param::Z_ww,
    ]);
    let (r_lo, r_hi) = range(&[
        Param::K_pdot,
        Param::M_qdot,
        Param::N_rdot,
        Param::K_pp,
        Param::M_qq,
        Param::N_rr,
    ]);
    w(&mut out, &format!(
        "\nTranslational added mass and quadratic drag agree with the scaled BlueROV2 within a factor\n\
         {:.2}–{:.2}; the rotational terms are {:.2}–{:.2} times the scaled ones. The volume rule\n\
         treats both vehicles as the same shape: the AMC ROV-IV is a sparse frame of thin pipes\n\
         whose members lie at the full length and breadth of its envelope, so for its displaced\n\
         volume its arms are long, and the rotational terms (∝ arm⁵) grow accordingly. Where the\n\
         BlueROV2's linear terms are zero, its fit attributed all damping to the quadratic terms; the\n\
         zero says nothing about the AMC ROV-IV.\n",
        t_lo, t_hi, r_lo, r_hi
    ));
    w(&mut out, "## Limits of the estimate\n");
    w(&mut out, "- Interaction between components is neglected: members in each other's wake (the rear rails\n  \
        behind the front ones) have less drag, so the drag is an upper estimate for the open frame.\n\
        - Off-diagonal added mass and damping (e.g. the sway–yaw coupling of the forward housing) are\n  \
        not in the model and not estimated.\n\
        - Drag coefficients are for steady flow; at the low Keulegan–Carpenter numbers of small\n  \
        oscillations (roll decay) the drag of cylinders differs (DNV-RP-C205 §6.9).\n\
        - The thrust gains come from momentum theory with an assumed motor power and figure of merit\n  \
        (see the description); the sensitivity above shows how much they move the steady speeds.\n\
        - `rov identify` ([`identification.md`](identification.md)) corrects added mass and damping\n  \
        from pool tests.\n");
    Ok(out)
}

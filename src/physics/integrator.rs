//! Fixed-step classical Runge–Kutta integration of the vehicle's state.

use nalgebra::SVector;

/// The largest number of internal substeps one communication step may take;
/// a step needing more is refused, so that `fmi2DoStep` returns in bounded
/// time (about 0.2 s of computation on a 2020s CPU).
pub const MAX_SUBSTEPS: u64 = 1_000_000;

/// Relative slack within which `Δt / h_max` counts as a whole number, so that
/// e.g. `0.035 / 0.005 = 7.000000000000001` gives 7 substeps, not 8.
const WHOLE_RATIO_SLACK: f64 = 1e-9;

/// Why a communication step cannot be split into substeps.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SubstepError {
    /// `Δt` or `h_max` is not a positive finite number.
    NotPositive,
    /// More than [`MAX_SUBSTEPS`] substeps would be needed.
    TooMany {
        /// The number that would be needed.
        needed: f64,
    },
}

/// Number of equal substeps of at most `h_max` in a step `dt`:
/// `ceil(dt / h_max)`, counting a ratio within a relative 1e-9 of a whole
/// number as that number.
pub fn substep_count(dt: f64, h_max: f64) -> Result<u64, SubstepError> {
    if !(dt.is_finite() && h_max.is_finite() && dt > 0.0 && h_max > 0.0) {
        return Err(SubstepError::NotPositive);
    }
    let ratio = dt / h_max;
    let nearest = ratio.round();
    let n = if nearest >= 1.0 && (ratio - nearest).abs() <= WHOLE_RATIO_SLACK * ratio {
        nearest
    } else {
        ratio.ceil()
    };
    if n > MAX_SUBSTEPS as f64 {
        return Err(SubstepError::TooMany { needed: n });
    }
    // In range 1..=MAX_SUBSTEPS by the checks above, so the cast is exact.
    Ok(n.max(1.0) as u64)
}

/// One classical fourth-order Runge–Kutta step of `ẋ = f(x)` with step `h`.
pub fn rk4_step<const N: usize>(
    f: impl Fn(&SVector<f64, N>) -> SVector<f64, N>,
    x: &SVector<f64, N>,
    h: f64,
) -> SVector<f64, N> {
    let k1 = f(x);
    let k2 = f(&(x + k1 * (0.5 * h)));
    let k3 = f(&(x + k2 * (0.5 * h)));
    let k4 = f(&(x + k3 * h));
    x + (k1 + (k2 + k3) * 2.0 + k4) * (h / 6.0)
}

/// How a communication step is integrated.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Method {
    /// Classical RK4 with `ceil(Δt/h_max)` equal substeps (`solver = 1`).
    Rk4 {
        /// Largest substep \[s\].
        h_max: f64,
    },
    /// Adaptive Dormand–Prince 5(4) with error control (`solver = 2`).
    Dopri5 {
        /// Largest step \[s\].
        h_max: f64,
        /// Relative and absolute tolerance of the local error.
        tolerance: f64,
    },
}

/// Dormand–Prince 5(4) coefficients (Dormand & Prince 1980; Hairer, Nørsett
/// & Wanner, *Solving ODEs I*, table 5.2). The right-hand side does not
/// depend on time, so the nodes `c` are not needed.
mod dp {
    pub const A: [[f64; 6]; 7] = [
        [0.0; 6],
        [0.2, 0.0, 0.0, 0.0, 0.0, 0.0],
        [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
        [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
        [
            19372.0 / 6561.0,
            -25360.0 / 2187.0,
            64448.0 / 6561.0,
            -212.0 / 729.0,
            0.0,
            0.0,
        ],
        [
            9017.0 / 3168.0,
            -355.0 / 33.0,
            46732.0 / 5247.0,
            49.0 / 176.0,
            -5103.0 / 18656.0,
            0.0,
        ],
        [
            35.0 / 384.0,
            0.0,
            500.0 / 1113.0,
            125.0 / 192.0,
            -2187.0 / 6784.0,
            11.0 / 84.0,
        ],
    ];
    /// 5th-order weights minus the embedded 4th-order ones (the error estimate).
    pub const E: [f64; 7] = [
        71.0 / 57600.0,
        0.0,
        -71.0 / 16695.0,
        71.0 / 1920.0,
        -17253.0 / 339200.0,
        22.0 / 525.0,
        -1.0 / 40.0,
    ];
}

/// One Dormand–Prince attempt: the 5th-order solution and the RMS norm of
/// the error estimate scaled by `tolerance (1 + |x|)` (≤ 1 means accepted).
fn dopri5_attempt<const N: usize>(
    f: &impl Fn(&SVector<f64, N>) -> SVector<f64, N>,
    x: &SVector<f64, N>,
    k1: &SVector<f64, N>,
    h: f64,
    tolerance: f64,
) -> (SVector<f64, N>, f64) {
    let mut k = [*k1; 7];
    // Stages 2…6; the 7th is evaluated at the 5th-order solution below.
    for (stage, a) in dp::A.iter().enumerate().take(6).skip(1) {
        let mut y = *x;
        for (kj, aj) in k.iter().zip(a).take(stage) {
            y += kj * (h * aj);
        }
        k[stage] = f(&y);
    }
    // Stage 7 is evaluated at the 5th-order solution (FSAL).
    let mut y = *x;
    for (kj, aj) in k.iter().zip(&dp::A[6]).take(6) {
        y += kj * (h * aj);
    }
    k[6] = f(&y);
    let mut err = SVector::<f64, N>::zeros();
    for (kj, ej) in k.iter().zip(&dp::E) {
        err += kj * (h * ej);
    }
    let norm = (err
        .iter()
        .zip(x.iter().zip(y.iter()))
        .map(|(e, (a, b))| {
            let scale = tolerance * (1.0 + a.abs().max(b.abs()));
            (e / scale) * (e / scale)
        })
        .sum::<f64>()
        / N as f64)
        .sqrt();
    (y, norm)
}

/// Why an adaptive integration stopped.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum AdaptiveError {
    /// More than [`MAX_SUBSTEPS`] attempts were needed.
    TooMany,
    /// The error control shrank the step below `1e-12 Δt` with the state
    /// still finite: the tolerance cannot be met (round-off dominates).
    StepUnderflow(f64),
    /// The state became non-finite at this time into the interval.
    NonFinite(f64),
}

/// Integrates `ẋ = f(x)` over `dt` with adaptive Dormand–Prince 5(4) steps
/// of at most `h_max`, ending exactly at `dt`; `after_step` runs after each
/// accepted step (quaternion re-normalization). Each call starts from
/// `min(h_max, dt)`, so the result depends only on the state and `dt`.
pub fn dopri5<const N: usize>(
    f: impl Fn(&SVector<f64, N>) -> SVector<f64, N>,
    x: &SVector<f64, N>,
    dt: f64,
    h_max: f64,
    tolerance: f64,
    after_step: impl Fn(&mut SVector<f64, N>),
) -> Result<SVector<f64, N>, AdaptiveError> {
    let mut y = *x;
    let mut t = 0.0;
    let mut h = h_max.min(dt);
    let mut k1 = f(&y);
    for _ in 0..MAX_SUBSTEPS {
        let last = t + h >= dt * (1.0 - 1e-12);
        let step = if last { dt - t } else { h };
        let (y_new, err) = dopri5_attempt(&f, &y, &k1, step, tolerance);
        // The state decides finiteness; the scaled error may overflow to +inf
        // for a tolerance near the smallest floats, which is a rejection.
        let finite = !err.is_nan() && y_new.iter().all(|v| v.is_finite());
        if finite && err <= 1.0 {
            y = y_new;
            after_step(&mut y);
            if last {
                return Ok(y);
            }
            k1 = f(&y);
            t += step;
            let grow = if err > 0.0 {
                (0.9 * err.powf(-0.2)).clamp(0.2, 5.0)
            } else {
                5.0
            };
            h = (step * grow).min(h_max);
        } else {
            let shrink = if finite {
                (0.9 * err.powf(-0.2)).clamp(0.2, 1.0)
            } else {
                0.2
            };
            h = step * shrink;
            if h <= dt * 1e-12 {
                return Err(if finite {
                    AdaptiveError::StepUnderflow(t)
                } else {
                    AdaptiveError::NonFinite(t)
                });
            }
        }
    }
    Err(AdaptiveError::TooMany)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn a_ratio_within_round_off_of_a_whole_number_is_that_number() {
        // 0.035 / 0.005 is 7.000000000000001 in doubles: seven substeps.
        assert!(std::hint::black_box(0.035) / 0.005 > 7.0);
        assert_eq!(substep_count(0.035, 0.005), Ok(7));
        // Just inside and just outside the relative slack of 1e-9.
        assert_eq!(substep_count(3.0 * (1.0 + 0.5e-9), 1.0), Ok(3));
        assert_eq!(substep_count(3.0 * (1.0 + 2e-9), 1.0), Ok(4));
        assert_eq!(substep_count(3.0 * (1.0 - 0.5e-9), 1.0), Ok(3));
        assert_eq!(substep_count(3.0 * (1.0 - 2e-9), 1.0), Ok(3));
        // Otherwise the ceiling; a step shorter than h_max is one substep.
        assert_eq!(substep_count(0.016, 0.005), Ok(4));
        assert_eq!(substep_count(0.001, 0.005), Ok(1));
        assert_eq!(substep_count(1e-300, 0.005), Ok(1));
    }

    #[test]
    fn the_substep_limit_is_inclusive() {
        assert_eq!(substep_count(5000.0, 0.005), Ok(MAX_SUBSTEPS));
        assert_eq!(
            substep_count(5000.01, 0.005),
            Err(SubstepError::TooMany {
                needed: 1_000_002.0
            })
        );
    }

    #[test]
    fn a_step_or_h_max_that_is_not_a_positive_finite_number_is_refused() {
        for (dt, h_max) in [
            (0.0, 0.005),
            (-0.01, 0.005),
            (f64::NAN, 0.005),
            (f64::INFINITY, 0.005),
            (0.01, 0.0),
            (0.01, -0.005),
            (0.01, f64::NAN),
            (0.01, f64::INFINITY),
        ] {
            assert_eq!(
                substep_count(dt, h_max),
                Err(SubstepError::NotPositive),
                "dt = {dt}, h_max = {h_max}"
            );
        }
    }

    /// Integrates N identical copies of ẋ = −x from 1 over 5 s with
    /// Dormand–Prince at tolerance 1e-6; returns the accepted steps and the
    /// first component at the end.
    fn decay_copies<const N: usize>() -> (u32, f64) {
        let accepted = std::cell::Cell::new(0);
        let x = SVector::<f64, N>::repeat(1.0);
        let y = dopri5(
            |x| -x,
            &x,
            5.0,
            5.0,
            1e-6,
            |_| accepted.set(accepted.get() + 1),
        )
        .unwrap();
        (accepted.get(), y[0])
    }

    #[test]
    fn the_error_norm_is_a_root_mean_square_over_the_components() {
        // Sixteen identical components (the plant's state size) take the
        // steps one component takes: the error control uses the RMS of the
        // scaled component errors, not a sum that grows with the state size.
        let (steps, end) = decay_copies::<1>();
        assert_eq!(decay_copies::<16>(), (steps, end));
        assert!(steps > 5, "{steps} accepted steps");
        assert!((end - (-5.0f64).exp()).abs() < 1e-5, "x(5) = {end}");
    }

    #[test]
    fn an_interval_of_a_whole_number_of_steps_takes_that_many() {
        // ẋ = 0 has no error, so every step is h_max: 1 s in steps of
        // 0.1 s is ten steps, although nine steps of 0.1 sum to
        // 0.8999999999999999 and ten to 0.9999999999999999 < 1 (the end
        // is snapped within 1e-12 of the interval instead of taking an
        // eleventh step of 1e-16 s).
        let mut t = 0.0;
        for _ in 0..10 {
            t += std::hint::black_box(0.1);
        }
        assert!(t < 1.0);
        let accepted = std::cell::Cell::new(0);
        let x = SVector::<f64, 2>::new(1.0, -2.0);
        let y = dopri5(
            |_| SVector::zeros(),
            &x,
            1.0,
            0.1,
            1e-6,
            |_| accepted.set(accepted.get() + 1),
        )
        .unwrap();
        assert_eq!((accepted.get(), y), (10, x));
    }

    #[test]
    fn rejected_steps_are_rare_on_a_smooth_problem() {
        // ẋ = −x over 10 s at tolerance 1e-8: the step grows by
        // 0.9·err^(−1/5) after each accepted step, so after the first step
        // has been cut to size almost every attempt is accepted.
        let (attempts, accepted) = (std::cell::Cell::new(0u32), std::cell::Cell::new(0u32));
        let x = SVector::<f64, 1>::new(1.0);
        let f = |x: &SVector<f64, 1>| {
            attempts.set(attempts.get() + 1);
            -x
        };
        let y = dopri5(f, &x, 10.0, 0.5, 1e-8, |_| accepted.set(accepted.get() + 1)).unwrap();
        // One evaluation to start, six per attempt, one after each accepted
        // step but the last (first-same-as-last is not reused here).
        let tried = (attempts.get() - 1 - (accepted.get() - 1)) / 6;
        let rejected = tried - accepted.get();
        // The global error stays below the sum of the per-step tolerances
        // (49 steps of about 1e-8 each; measured 1.5e-9).
        assert!((y[0] - (-10.0f64).exp()).abs() < 1e-7, "x(10) = {}", y[0]);
        assert!(rejected <= 3, "{rejected} rejected of {tried} attempts");
    }

    #[test]
    fn a_state_that_overflows_is_never_accepted() {
        // ẋ = 1e300·x from 1e10 overflows in the first attempt. The error
        // estimate scaled by |x| may then be 0 or NaN, but the step must be
        // refused on the state itself and the integration end as NonFinite.
        let x = SVector::<f64, 1>::new(1e10);
        let result = dopri5(|x| x * 1e300, &x, 1.0, 1.0, 1e-6, |_| {});
        assert!(
            matches!(result, Err(AdaptiveError::NonFinite(_))),
            "{result:?}"
        );
        // A constant rate of 1e308 from 1e308: every stage is finite and the
        // error estimate is 0 (the weights of a constant rate cancel), yet
        // the state overflows. An error within tolerance must not accept it.
        let x = SVector::<f64, 1>::new(1e308);
        let result = dopri5(
            |_| SVector::<f64, 1>::new(1e308),
            &x,
            10.0,
            10.0,
            1e-6,
            |_| {},
        );
        assert!(
            matches!(result, Err(AdaptiveError::NonFinite(_))),
            "{result:?}"
        );
    }
}

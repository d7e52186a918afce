//! One PID channel with derivative on measurement, output saturation and
//! anti-windup by conditional integration.
//!
//! Fossen (2011), ch. 12 (PID control of marine craft, "PID with derivative
//! on the measured rate" and integrator windup): the derivative term acts on
//! the measured rate of the controlled variable (yaw rate `r` for heading,
//! `dz/dt` for depth) rather than on a differentiated error, so a step in
//! the reference gives no derivative kick and no noise is amplified by
//! differencing.
//!
//! **Anti-windup: conditional integration (clamping).** The integrator is
//! frozen during a step whenever the actuator channel was saturated *and*
//! the error would drive it further into that bound; otherwise it integrates.
//! Chosen over back-calculation because (1) it needs no tracking time
//! constant to tune, (2) the horizontal channels saturate in the mixer
//! (heading priority takes authority from surge), and the mixer can report
//! *which* bound a channel hit, which is exactly what clamping needs, and
//! (3) the integral can then never grow while saturated, so it recovers
//! without the large overshoot of a wound-up integrator. In addition the
//! integral term itself is kept within the output limit.
//!
//! The integral is stored as its *contribution* to the output (volts, i.e.
//! `∫ ki e dt`), so changing `ki` between steps (a tunable FMU parameter)
//! does not make the output jump.

/// Gains and output limit of one PID channel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PidGains {
    /// Proportional gain \[output unit / error unit\].
    pub kp: f64,
    /// Integral gain \[output unit / (error unit · s)\].
    pub ki: f64,
    /// Derivative gain on the measured rate \[output unit · s / error unit\].
    pub kd: f64,
    /// Output saturation: the output is limited to ±`limit` (a negative or
    /// NaN limit counts as 0).
    pub limit: f64,
}

/// Which bound, if any, a channel's command was cut to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Saturation {
    /// The command was applied as requested.
    #[default]
    None,
    /// The command was cut to its upper bound.
    Upper,
    /// The command was cut to its lower bound.
    Lower,
}

impl Saturation {
    /// Compares the `requested` command with the one `applied`.
    pub fn of(requested: f64, applied: f64) -> Saturation {
        if requested > applied {
            Saturation::Upper
        } else if requested < applied {
            Saturation::Lower
        } else {
            Saturation::None
        }
    }
}

/// `value` limited to ±`limit`; a NaN `value` gives 0, a negative or NaN
/// `limit` counts as 0. Never panics (unlike `f64::clamp`).
pub fn limit_symmetric(value: f64, limit: f64) -> f64 {
    let lim = if limit > 0.0 { limit } else { 0.0 };
    if value > lim {
        lim
    } else if value < -lim {
        -lim
    } else if value.is_nan() {
        0.0
    } else {
        value
    }
}

/// The proportional term `kp · e`.
pub fn proportional(kp: f64, error: f64) -> f64 {
    kp * error
}

/// The derivative term on measurement, `−kd · ẏ`, where `ẏ` is the measured
/// rate of the controlled variable. For a constant reference `ė = −ẏ`, so
/// this equals `kd · ė` without differentiating the error.
pub fn derivative_on_measurement(kd: f64, measured_rate: f64) -> f64 {
    -kd * measured_rate
}

/// Whether conditional integration lets the integrator run: not when the
/// channel is saturated and the error (through `ki ≥ 0`) pushes further
/// into the same bound.
pub fn may_integrate(error: f64, saturation: Saturation) -> bool {
    match saturation {
        Saturation::None => true,
        Saturation::Upper => error < 0.0,
        Saturation::Lower => error > 0.0,
    }
}

/// One PID channel: its state is the integral contribution \[output unit\].
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Pid {
    /// `∫ ki e dt`, kept within ±limit.
    pub integral: f64,
}

impl Pid {
    /// The unsaturated output `kp e + ∫ki e dt − kd ẏ` with the integral at
    /// the start of the step (limited to ±limit). Not finite only if a product overflows; the
    /// caller saturates it with [`limit_symmetric`] (which maps NaN to 0).
    pub fn request(&self, gains: &PidGains, error: f64, measured_rate: f64) -> f64 {
        proportional(gains.kp, error)
            + limit_symmetric(self.integral, gains.limit)
            + derivative_on_measurement(gains.kd, measured_rate)
    }

    /// Advances the integral over `dt` by forward Euler, unless the channel
    /// was `saturation`-limited in the direction the error pushes
    /// (conditional integration); the result is kept within ±limit. A
    /// non-finite increment leaves the integral unchanged.
    pub fn integrate(&mut self, gains: &PidGains, error: f64, dt: f64, saturation: Saturation) {
        // A limit lowered since the last step (a tunable `u_max`) bounds the
        // integral at once, frozen or not.
        self.integral = limit_symmetric(self.integral, gains.limit);
        if !may_integrate(error, saturation) || dt <= 0.0 {
            return;
        }
        let next = self.integral + gains.ki * error * dt;
        if next.is_finite() {
            self.integral = limit_symmetric(next, gains.limit);
        }
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    const G: PidGains = PidGains {
        kp: 2.0,
        ki: 1.0,
        kd: 0.5,
        limit: 1.0,
    };

    #[test]
    fn terms_add_up_and_the_derivative_acts_on_the_measured_rate() {
        let pid = Pid { integral: 0.25 };
        // e = 0.1, measured rate 0.2: 0.2 + 0.25 - 0.1
        assert!((pid.request(&G, 0.1, 0.2) - 0.35).abs() < 1e-15);
        // A reference step changes the error but not the derivative term.
        assert!((pid.request(&G, 10.0, 0.0) - 20.25).abs() < 1e-12);
    }

    #[test]
    fn limit_symmetric_never_panics() {
        assert_eq!(limit_symmetric(5.0, 1.0), 1.0);
        assert_eq!(limit_symmetric(-5.0, 1.0), -1.0);
        assert_eq!(limit_symmetric(0.5, 1.0), 0.5);
        assert_eq!(limit_symmetric(f64::NAN, 1.0), 0.0);
        assert_eq!(limit_symmetric(3.0, -1.0), 0.0);
        assert_eq!(limit_symmetric(3.0, f64::NAN), 0.0);
        assert_eq!(limit_symmetric(f64::INFINITY, 2.0), 2.0);
    }

    #[test]
    fn integrator_does_not_grow_while_saturated_in_the_error_direction() {
        let mut pid = Pid { integral: 0.3 };
        for _ in 0..1000 {
            pid.integrate(&G, 5.0, 0.01, Saturation::Upper);
        }
        assert_eq!(pid.integral, 0.3);
        // An error of the other sign unwinds it even while saturated.
        pid.integrate(&G, -1.0, 0.1, Saturation::Upper);
        assert!((pid.integral - 0.2).abs() < 1e-15);
        // And unsaturated it never exceeds the limit.
        for _ in 0..1000 {
            pid.integrate(&G, 5.0, 0.01, Saturation::None);
        }
        assert_eq!(pid.integral, 1.0);
    }

    /// PI speed loop of a first-order plant `ẋ = (b u − x)/τ`, reference 1,
    /// saturated input: returns (max overshoot, the integral's largest value
    /// while the input was saturated), with and without anti-windup.
    fn saturated_step(anti_windup: bool) -> (f64, f64) {
        let gains = PidGains {
            kp: 2.0,
            ki: 4.0,
            kd: 0.0,
            limit: 1.0,
        };
        let (b, tau, dt) = (1.5, 1.0, 0.01);
        let (mut x, mut pid) = (0.0_f64, Pid::default());
        let (mut overshoot, mut integral_while_saturated) = (0.0_f64, 0.0_f64);
        for _ in 0..3000 {
            let e = 1.0 - x;
            let v = pid.request(&gains, e, 0.0);
            let u = limit_symmetric(v, gains.limit);
            let sat = Saturation::of(v, u);
            if anti_windup {
                pid.integrate(&gains, e, dt, sat);
            } else {
                // Naive integration, unbounded.
                pid.integral += gains.ki * e * dt;
            }
            if sat != Saturation::None {
                integral_while_saturated = integral_while_saturated.max(pid.integral);
            }
            x += dt * (b * u - x) / tau;
            overshoot = overshoot.max(x - 1.0);
        }
        assert!((x - 1.0).abs() < 1e-3, "did not settle: x = {x}");
        (overshoot, integral_while_saturated)
    }

    #[test]
    fn anti_windup_recovers_without_large_overshoot() {
        let (with, int_with) = saturated_step(true);
        let (without, int_without) = saturated_step(false);
        // The input can only just reach the reference (b·limit = 1.5, need 1):
        // a wound-up integrator overshoots by tens of percent; clamping must
        // stay below 5 % and below a fifth of the naive overshoot.
        assert!(with < 0.05, "overshoot with anti-windup {with}");
        assert!(with < 0.2 * without, "with {with}, without {without}");
        // While saturated the clamped integral never exceeded the limit,
        // the naive one ran far past it.
        assert!(
            int_with <= 1.0 && int_without > 1.0,
            "{int_with} {int_without}"
        );
    }

    #[test]
    fn a_lowered_limit_bounds_the_integral_at_once() {
        // Integral 0.9 under limit 1; the limit drops to 0.5 (u_max tuned
        // down): the output's integral part and the state obey it at once,
        // even while integration is frozen.
        let mut pid = Pid { integral: 0.9 };
        let low = PidGains { limit: 0.5, ..G };
        assert!((pid.request(&low, 0.0, 0.0) - 0.5).abs() < 1e-15);
        pid.integrate(&low, 1.0, 0.02, Saturation::Upper);
        assert_eq!(pid.integral, 0.5);
    }
}

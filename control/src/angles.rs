//! Angle arithmetic.
//!
//! Fossen (2011), ch. 10 and 12, and Fossen (2021), the "smallest signed
//! angle" used for every heading error so that a controller never turns the
//! long way round.

use std::f64::consts::PI;

/// The smallest signed angle equivalent to `a` \[rad\], in (−π, π].
///
/// For every finite `a` the result differs from `a` by a whole number of
/// turns (up to rounding). A non-finite `a` gives NaN.
pub fn ssa(a: f64) -> f64 {
    let wrapped = (a + PI).rem_euclid(2.0 * PI) - PI;
    if wrapped <= -PI {
        PI
    } else {
        wrapped
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn ssa_maps_into_the_half_open_interval() {
        let cases = [
            (0.0, 0.0),
            (PI, PI),
            (-PI, PI),
            (3.0 * PI, PI),
            (-3.0 * PI, PI),
            (1.5 * PI, -0.5 * PI),
            (-1.5 * PI, 0.5 * PI),
            (2.0 * PI + 0.1, 0.1),
            (-0.1, -0.1),
        ];
        for (a, want) in cases {
            let got = ssa(a);
            assert!((got - want).abs() < 1e-12, "ssa({a}) = {got}, want {want}");
        }
    }

    #[test]
    fn ssa_of_large_and_tiny_angles_stays_in_range() {
        for a in [1e6, -1e6, 1e15, -1e300, 5e-324, -5e-324, f64::MAX] {
            let got = ssa(a);
            assert!(got > -PI && got <= PI, "ssa({a}) = {got}");
        }
        // Whole turns are removed (within rounding of the input).
        let a = 1000.0 * 2.0 * PI + 0.25;
        assert!((ssa(a) - 0.25).abs() < 1e-9);
    }
}

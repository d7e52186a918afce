//! Thruster mixing of the AMC ROV-IV with heading priority.
//!
//! Fossen (2011), ch. 12 (control allocation for a vehicle with two
//! horizontal thrusters and one vertical): the port thruster (u1) and the
//! starboard thruster (u2) get a common mode (surge) and a differential mode
//! (yaw): `u1 = c + d`, `u2 = c − d`, so `d > 0` (u1 > u2) turns to
//! starboard (ψ increases). The vertical thruster u3 is the depth channel
//! (positive pushes the vehicle down, deeper).
//!
//! Heading priority: the differential part is limited to ±u_max first, then
//! the common part to what is left, `|c| ≤ u_max − |d|`, so neither voltage
//! exceeds u_max and a turn is never lost to a surge demand. The mixer does
//! not model the weaker reverse thrust of the bilge-pump thrusters
//! (0.26 against 0.434 N/V); the yaw PID's integrator absorbs that.

use super::pid::{limit_symmetric, Saturation};

/// The thruster voltages and which channel requests were cut.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Mix {
    /// Voltages \[u1 port, u2 starboard, u3 vertical\] \[V\], each within ±u_max.
    pub u: [f64; 3],
    /// How the surge (common-mode) request was cut.
    pub surge: Saturation,
    /// How the heading (differential) request was cut.
    pub heading: Saturation,
    /// How the depth (vertical) request was cut.
    pub depth: Saturation,
}

/// Mixes the surge request `common`, the heading request `differential` and
/// the depth request `vertical` \[V\] into thruster voltages limited to
/// ±`u_max`, with heading priority, and reports each channel's saturation so
/// the PID integrators can stop winding up. NaN requests give 0 V.
pub fn mix(common: f64, differential: f64, vertical: f64, u_max: f64) -> Mix {
    let d = limit_symmetric(differential, u_max);
    let c = limit_symmetric(common, u_max - d.abs());
    let v = limit_symmetric(vertical, u_max);
    Mix {
        u: [c + d, c - d, v],
        surge: Saturation::of(common, c),
        heading: Saturation::of(differential, d),
        depth: Saturation::of(vertical, v),
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn unsaturated_requests_pass_through() {
        let m = mix(3.0, 1.0, -2.0, 12.0);
        assert_eq!(m.u, [4.0, 2.0, -2.0]);
        assert_eq!(
            (m.surge, m.heading, m.depth),
            (Saturation::None, Saturation::None, Saturation::None)
        );
    }

    #[test]
    fn heading_has_priority_over_surge() {
        // Full surge plus a 4 V turn: surge gives way, the turn is kept.
        let m = mix(12.0, 4.0, 0.0, 12.0);
        assert_eq!(m.u, [12.0, 4.0, 0.0]);
        assert_eq!(m.surge, Saturation::Upper);
        assert_eq!(m.heading, Saturation::None);
        // Reverse surge with a port turn.
        let m = mix(-20.0, -5.0, 0.0, 12.0);
        assert_eq!(m.u, [-12.0, -2.0, 0.0]);
        assert_eq!(m.surge, Saturation::Lower);
        // A turn demand beyond u_max takes everything.
        let m = mix(6.0, -30.0, 0.0, 12.0);
        assert_eq!(m.u, [-12.0, 12.0, 0.0]);
        assert_eq!((m.surge, m.heading), (Saturation::Upper, Saturation::Lower));
    }

    #[test]
    fn voltages_never_exceed_u_max_and_depth_saturates_alone() {
        for c in [-50.0, -7.0, 0.0, 3.0, 40.0] {
            for d in [-30.0, -6.0, 0.0, 5.5, 13.0] {
                let m = mix(c, d, 99.0, 10.0);
                assert!(
                    m.u.iter().all(|v| v.abs() <= 10.0 + 1e-12),
                    "{c} {d}: {:?}",
                    m.u
                );
                assert_eq!(m.depth, Saturation::Upper);
            }
        }
        let m = mix(f64::NAN, 1.0, f64::NAN, 12.0);
        assert_eq!(m.u, [1.0, -1.0, 0.0]);
    }
}

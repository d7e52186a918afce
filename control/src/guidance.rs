//! Line-of-sight (LOS) guidance through waypoints, integral LOS (ILOS),
//! waypoint switching and station keeping.
//!
//! Sources: Fossen (2011), ch. 10 (LOS guidance for straight-line paths
//! between waypoints, lookahead-based steering, circle of acceptance), and
//! Fossen (2021), ch. 12 (integral LOS after Børhaug, Pavlov & Pettersen
//! 2008, with the integral dynamics that slow down for large errors).
//!
//! Conventions (NED, x north, y east, angles from north, positive towards
//! east): for the segment from `p_k` to `p_k+1` the path-tangential angle is
//! `π_p = atan2(y_k+1 − y_k, x_k+1 − x_k)`; the along-track distance `s` and
//! the cross-track error `e` are the vehicle's position relative to `p_k`
//! rotated into the path frame:
//! `s = (x − x_k) cos π_p + (y − y_k) sin π_p`,
//! `e = −(x − x_k) sin π_p + (y − y_k) cos π_p`,
//! so **`e > 0` means the vehicle is to the right (starboard side) of the
//! path** as seen travelling along it. The desired heading is
//! `ψ_d = π_p − atan(e/Δ + K_i e_int)` (lookahead Δ, `K_i` = `los_ki`), which
//! turns a vehicle right of the path to port, towards it. The ILOS integral
//! obeys `ė_int = Δ e / (Δ² + (e + κ e_int)²)`, `κ = K_i Δ`; with `K_i = 0`
//! this is plain LOS, which in a steady cross current keeps a steady
//! cross-track error `e = Δ tan β` (β the crab angle the current needs),
//! whereas ILOS drives it to zero.
//!
//! The LOS output is a *course* in the book; here it is used as the heading
//! reference, the sideslip the current causes being exactly what the ILOS
//! integral compensates.

use super::angles::ssa;
use super::pid::limit_symmetric;

/// The guidance parameters (a subset of the controller settings).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LosParams {
    /// Lookahead distance Δ \[m\] (> 0).
    pub lookahead: f64,
    /// ILOS integral gain `K_i` \[1/s\]; 0 = plain LOS.
    pub ki: f64,
    /// Radius of the circle of acceptance around each waypoint \[m\].
    pub acceptance_radius: f64,
    /// Surge-speed reference along the path \[m/s\]; also the station-keeping
    /// speed limit.
    pub cruise_speed: f64,
    /// Station-keeping gain: surge reference per metre of position error
    /// along the body x axis \[1/s\].
    pub station_gain: f64,
}

/// The path-tangential angle `π_p` \[rad\] of the segment from `from` to `to`
/// (north-east positions); 0 for a segment of zero length.
pub fn path_tangential_angle(from: [f64; 2], to: [f64; 2]) -> f64 {
    (to[1] - from[1]).atan2(to[0] - from[0])
}

/// The along-track distance `s` and the cross-track error `e` \[m\] of the
/// position `pos` relative to the segment starting at `from` with
/// path-tangential angle `pi_p`; `e > 0` to the right of the path.
pub fn track_errors(from: [f64; 2], pi_p: f64, pos: [f64; 2]) -> (f64, f64) {
    let (dx, dy) = (pos[0] - from[0], pos[1] - from[1]);
    let (sin, cos) = pi_p.sin_cos();
    (dx * cos + dy * sin, -dx * sin + dy * cos)
}

/// The (I)LOS desired heading `ψ_d = π_p − atan(e/Δ + K_i e_int)` in
/// (−π, π]. Computed as `atan2(e + Δ K_i e_int, Δ)`, identical for Δ > 0
/// and finite (±π/2 or 0) for Δ = 0.
pub fn los_heading(pi_p: f64, e: f64, lookahead: f64, ki: f64, e_int: f64) -> f64 {
    ssa(pi_p - (e + lookahead * ki * e_int).atan2(lookahead))
}

/// The ILOS integral rate `ė_int = Δ e / (Δ² + (e + κ e_int)²)`, `κ = K_i Δ`;
/// 0 where the denominator vanishes or the result is not finite.
pub fn ilos_integral_rate(e: f64, e_int: f64, lookahead: f64, ki: f64) -> f64 {
    let shifted = e + ki * lookahead * e_int;
    let den = lookahead * lookahead + shifted * shifted;
    let rate = lookahead * e / den;
    if den > 0.0 && rate.is_finite() {
        rate
    } else {
        0.0
    }
}

/// The crab-angle sine `sin β`, `β = atan(K_i e_int)`, that the ILOS
/// integral holds at zero cross-track error; 0 when `K_i ≤ 0`.
pub fn ilos_crab_sine(e_int: f64, ki: f64) -> f64 {
    if ki > 0.0 {
        (ki * e_int).atan().sin()
    } else {
        0.0
    }
}

/// The largest |sin β| a carried-over drift estimate may ask of a new
/// segment (β ≈ 72°), so that the ILOS integral stays finite.
const MAX_CRAB_SINE: f64 = 0.95;

/// Carries the ILOS state across a waypoint switch.
///
/// On a segment with unit normal `n = (−sin π_p, cos π_p)` (the `e > 0`
/// side) the integral holds the crab `β` that cancels the cross current,
/// `sin β ≈ c·n / U`. The `drift` vector (NED, ≈ c/U) keeps what every
/// segment flown so far has told about the current: on leaving a segment of
/// angle `pi_old` its normal component is replaced by that segment's
/// `sin β` (skipped when `old_valid` is false, for a segment of zero
/// length); the new segment's integral then starts at the crab its normal
/// component asks for. So in a lawnmower the crab learnt on one long leg is
/// not lost on the short leg along the current, and the next long leg
/// starts with the mirrored crab. An extension of the book's ILOS, which
/// restarts the integral: only the initial value changes, the ILOS
/// dynamics correct it. Returns `(drift, e_int)` for the new segment.
pub fn carry_over_switch(
    drift: [f64; 2],
    crab_sine_old: f64,
    pi_old: f64,
    old_valid: bool,
    pi_new: f64,
    ki: f64,
) -> ([f64; 2], f64) {
    let mut d = drift;
    if old_valid {
        let (s, c) = pi_old.sin_cos();
        let n = [-s, c];
        let known = d[0] * n[0] + d[1] * n[1];
        d = [
            d[0] + (crab_sine_old - known) * n[0],
            d[1] + (crab_sine_old - known) * n[1],
        ];
    }
    if !(d[0].is_finite() && d[1].is_finite()) {
        d = [0.0, 0.0];
    }
    if ki <= 0.0 {
        return (d, 0.0);
    }
    let (s, c) = pi_new.sin_cos();
    let sin_beta = limit_symmetric(-s * d[0] + c * d[1], MAX_CRAB_SINE);
    let e_int = sin_beta.asin().tan() / ki;
    (d, if e_int.is_finite() { e_int } else { 0.0 })
}

/// Whether the vehicle at `pos` has finished the segment from `from` to
/// `to`: inside the circle of acceptance of radius `radius` around `to`, or
/// past the segment's end along the track (so a current that keeps the
/// vehicle off the circle can never make it orbit the waypoint). A segment
/// of zero length is always finished.
pub fn segment_finished(pos: [f64; 2], from: [f64; 2], to: [f64; 2], radius: f64) -> bool {
    let distance = (to[0] - pos[0]).hypot(to[1] - pos[1]);
    let length = (to[0] - from[0]).hypot(to[1] - from[1]);
    let (s, _) = track_errors(from, path_tangential_angle(from, to), pos);
    distance <= radius || length <= 0.0 || s >= length
}

/// Station-keeping references at `point` for a vehicle at `pos` with
/// heading `psi`, weathervaning: the vehicle has no sway thruster, so it can
/// hold a point in a current only facing upstream, and the upstream
/// direction is not measured. Outside the circle of acceptance the heading
/// reference is the bearing to the point and the weathervane direction
/// `line` follows it; inside, the vehicle follows (LOS, lookahead Δ) the line
/// through the point with direction `line`, and `line` turns slowly toward
/// the vehicle's own heading (rate [`WEATHERVANE_RATE`]): holding the line in
/// a cross current takes a crab angle, which turns the line until the crab
/// vanishes, i.e. until it points upstream. The surge reference is
/// `station_gain · (position error along the body x axis)`, limited to
/// ±`cruise_speed`; the speed PID's integrator supplies the thrust that
/// cancels the current. Returns `(ψ_d, u_d, line)`.
pub fn station_keeping(
    pos: [f64; 2],
    psi: f64,
    point: [f64; 2],
    line: f64,
    params: &LosParams,
    dt: f64,
) -> (f64, f64, f64) {
    let (dx, dy) = (point[0] - pos[0], point[1] - pos[1]);
    let (sin, cos) = psi.sin_cos();
    let along_body_x = dx * cos + dy * sin;
    let u_d = limit_symmetric(params.station_gain * along_body_x, params.cruise_speed);
    if dx.hypot(dy) > params.acceptance_radius {
        let bearing = dy.atan2(dx);
        return (bearing, u_d, bearing);
    }
    let (_, e) = track_errors(point, line, pos);
    let psi_d = los_heading(line, e, params.lookahead, 0.0, 0.0);
    let turned = ssa(line + WEATHERVANE_RATE * dt.max(0.0) * ssa(psi - line));
    (psi_d, u_d, if turned.is_finite() { turned } else { line })
}

/// Rate [1/s] at which the station-keeping line turns toward the vehicle's
/// heading (see [`station_keeping`]).
pub const WEATHERVANE_RATE: f64 = 0.2;

/// The guidance state (part of the controller's FMU state).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct GuidanceState {
    /// Whether the first guidance step has been made (it fixes the start).
    pub started: bool,
    /// Start of the current segment: the vehicle's position at the first
    /// step, then the previous waypoint \[m, north-east\].
    pub segment_start: [f64; 2],
    /// Index of the waypoint steered to; the number of waypoints once the
    /// last one is reached.
    pub target: usize,
    /// The ILOS integral state `e_int` \[s\].
    pub ilos_integral: f64,
    /// Drift estimate (≈ current / speed, NED) carried across waypoint
    /// switches, see [`carry_over_switch`].
    pub drift: [f64; 2],
    /// Heading reference kept when no path defines one; in station keeping
    /// the direction of the weathervaning line (see [`station_keeping`]) \[rad\].
    pub held_heading: f64,
}

/// The references guidance produces for one step.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct GuidanceOutput {
    /// Heading reference \[rad\] in (−π, π].
    pub psi_d: f64,
    /// Depth reference \[m\]: the target waypoint's z.
    pub z_d: f64,
    /// Surge-speed reference \[m/s\].
    pub u_d: f64,
    /// Cross-track error of the current segment \[m\]; 0 after the last
    /// waypoint.
    pub cross_track_error: f64,
    /// Index of the waypoint steered to (= number of waypoints at the end).
    pub waypoint_index: usize,
}

/// Moves the target on past every finished segment, carrying the ILOS
/// ILOS state over with [`carry_over_switch`].
fn advance_target(
    state: &mut GuidanceState,
    waypoints: &[[f64; 3]],
    params: &LosParams,
    pos: [f64; 2],
) {
    while let Some(wp) = waypoints.get(state.target) {
        let to = [wp[0], wp[1]];
        if !segment_finished(pos, state.segment_start, to, params.acceptance_radius) {
            break;
        }
        let from = state.segment_start;
        let pi_old = path_tangential_angle(from, to);
        let old_valid = (to[0] - from[0]).hypot(to[1] - from[1]) > 0.0;
        let crab_sine = ilos_crab_sine(state.ilos_integral, params.ki);
        state.segment_start = to;
        state.target += 1;
        let pi_new = match waypoints.get(state.target) {
            Some(next) => path_tangential_angle(to, [next[0], next[1]]),
            None => pi_old,
        };
        (state.drift, state.ilos_integral) =
            carry_over_switch(state.drift, crab_sine, pi_old, old_valid, pi_new, params.ki);
    }
}

/// One guidance step from the position `pos` \[m, north-east\], heading `psi`
/// and depth measured at the start of the step, over `dt` \[s\]: switches
/// waypoints, computes the (I)LOS references and integrates the ILOS state.
/// After the last waypoint: station keeping at it, or (without station
/// keeping) surge reference 0 with the last heading reference and the last
/// waypoint's depth held. An empty waypoint list holds the heading at depth 0.
pub fn guide(
    state: &mut GuidanceState,
    waypoints: &[[f64; 3]],
    station_keeping_on: bool,
    params: &LosParams,
    pos: [f64; 2],
    psi: f64,
    dt: f64,
) -> GuidanceOutput {
    if !state.started {
        *state = GuidanceState {
            started: true,
            segment_start: pos,
            target: 0,
            ilos_integral: 0.0,
            drift: [0.0, 0.0],
            held_heading: ssa(psi),
        };
    }
    advance_target(state, waypoints, params, pos);
    let waypoint_index = state.target;
    if let Some(wp) = waypoints.get(state.target) {
        let pi_p = path_tangential_angle(state.segment_start, [wp[0], wp[1]]);
        let (_, e) = track_errors(state.segment_start, pi_p, pos);
        let psi_d = los_heading(pi_p, e, params.lookahead, params.ki, state.ilos_integral);
        if params.ki > 0.0 && dt > 0.0 {
            let rate = ilos_integral_rate(e, state.ilos_integral, params.lookahead, params.ki);
            let next = state.ilos_integral + dt * rate;
            if next.is_finite() {
                state.ilos_integral = next;
            }
        }
        state.held_heading = psi_d;
        return GuidanceOutput {
            psi_d,
            z_d: wp[2],
            u_d: params.cruise_speed,
            cross_track_error: e,
            waypoint_index,
        };
    }
    let Some(last) = waypoints.last() else {
        return GuidanceOutput {
            psi_d: state.held_heading,
            waypoint_index,
            ..GuidanceOutput::default()
        };
    };
    let (psi_d, u_d) = if station_keeping_on {
        let (psi_d, u_d, line) =
            station_keeping(pos, psi, [last[0], last[1]], state.held_heading, params, dt);
        state.held_heading = line;
        (psi_d, u_d)
    } else {
        (state.held_heading, 0.0)
    };
    GuidanceOutput {
        psi_d,
        z_d: last[2],
        u_d,
        cross_track_error: 0.0,
        waypoint_index,
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

    const P: LosParams = LosParams {
        lookahead: 2.0,
        ki: 0.0,
        acceptance_radius: 0.5,
        cruise_speed: 0.3,
        station_gain: 0.5,
    };

    #[test]
    fn cross_track_sign_right_of_the_path_is_positive() {
        // Path north along x: east (y > 0) is starboard.
        let pi_p = path_tangential_angle([0.0, 0.0], [10.0, 0.0]);
        assert_eq!(pi_p, 0.0);
        assert_eq!(track_errors([0.0, 0.0], pi_p, [3.0, 1.0]), (3.0, 1.0));
        // Path east along y: south (x < 0) is starboard.
        let pi_p = path_tangential_angle([0.0, 0.0], [0.0, 5.0]);
        assert!((pi_p - FRAC_PI_2).abs() < 1e-15);
        let (s, e) = track_errors([0.0, 0.0], pi_p, [-1.0, 2.0]);
        assert!((s - 2.0).abs() < 1e-15 && (e - 1.0).abs() < 1e-15);
        // Path south: west (y < 0) is starboard.
        let pi_p = path_tangential_angle([10.0, 2.0], [0.0, 2.0]);
        let (s, e) = track_errors([10.0, 2.0], pi_p, [7.0, 1.5]);
        assert!(
            (s - 3.0).abs() < 1e-12 && (e - 0.5).abs() < 1e-12,
            "{s} {e}"
        );
    }

    #[test]
    fn los_heading_on_a_known_geometry() {
        // Path north-east (45°), vehicle 2 m right of it, lookahead 2 m:
        // ψ_d = 45° − atan(1) = 0 (steer north, back towards the path).
        let from = [0.0, 0.0];
        let pi_p = path_tangential_angle(from, [10.0, 10.0]);
        assert!((pi_p - FRAC_PI_4).abs() < 1e-15);
        let pos = [-(2.0_f64.sqrt()), 2.0_f64.sqrt()]; // 2 m to the right (south-east)
        let (s, e) = track_errors(from, pi_p, pos);
        assert!(s.abs() < 1e-12 && (e - 2.0).abs() < 1e-12, "{s} {e}");
        assert!(los_heading(pi_p, e, 2.0, 0.0, 0.0).abs() < 1e-12);
        // Left of the path by Δ√3: ψ_d = 45° + 60°.
        let psi = los_heading(pi_p, -2.0 * 3.0_f64.sqrt(), 2.0, 0.0, 0.0);
        assert!((psi - (FRAC_PI_4 + PI / 3.0)).abs() < 1e-12);
        // Zero lookahead and zero error: finite.
        assert_eq!(los_heading(0.0, 0.0, 0.0, 0.1, 0.0), 0.0);
        assert!((los_heading(0.0, 1.0, 0.0, 0.0, 0.0) + FRAC_PI_2).abs() < 1e-15);
        // Wrapped into (−π, π].
        let psi = los_heading(PI, -1.0, 1.0, 0.0, 0.0); // π + 45°
        assert!((psi - (-0.75 * PI)).abs() < 1e-12, "{psi}");
    }

    #[test]
    fn switching_on_the_circle_or_past_the_end() {
        let (from, to) = ([0.0, 0.0], [10.0, 0.0]);
        assert!(!segment_finished([9.0, 0.0], from, to, 0.5));
        assert!(segment_finished([9.6, 0.2], from, to, 0.5));
        // Pushed 3 m off the path: never inside the circle, but past the end.
        assert!(!segment_finished([9.9, 3.0], from, to, 0.5));
        assert!(segment_finished([10.01, 3.0], from, to, 0.5));
        // Zero-length segment.
        assert!(segment_finished([5.0, 5.0], to, to, 0.5));
    }

    #[test]
    fn guide_starts_at_the_vehicle_and_walks_the_list() {
        let wps = [[10.0, 0.0, 1.5], [10.0, 2.0, 1.6]];
        let mut st = GuidanceState::default();
        let out = guide(&mut st, &wps, false, &P, [0.0, 1.0], 0.3, 0.02);
        assert_eq!(st.segment_start, [0.0, 1.0]);
        assert_eq!((out.waypoint_index, out.z_d, out.u_d), (0, 1.5, 0.3));
        assert!((out.cross_track_error - 0.0).abs() < 1e-15);
        // Near waypoint 0: on to waypoint 1 (segment east, starting at wp 0).
        let out = guide(&mut st, &wps, false, &P, [9.8, 0.1], 0.0, 0.02);
        assert_eq!((out.waypoint_index, out.z_d), (1, 1.6));
        assert_eq!(st.segment_start, [10.0, 0.0]);
        // 0.2 m south of the eastward segment = right of it: e = +0.2.
        assert!((out.cross_track_error - 0.2).abs() < 1e-12);
        // Past the end without station keeping: stop, hold heading and depth.
        let held = out.psi_d;
        let out = guide(&mut st, &wps, false, &P, [10.0, 2.2], 1.0, 0.02);
        assert_eq!(out.waypoint_index, 2);
        assert_eq!((out.psi_d, out.z_d, out.u_d), (held, 1.6, 0.0));
        assert_eq!(out.cross_track_error, 0.0);
    }

    #[test]
    fn station_keeping_approaches_by_bearing_then_weathervanes_on_a_line() {
        let p = LosParams {
            station_gain: 0.5,
            cruise_speed: 0.3,
            acceptance_radius: 0.5,
            lookahead: 0.5,
            ..P
        };
        // Outside the circle: point 1 m east, heading north: bearing 90°,
        // surge reference 0.5·1·cos(90°) = 0, and the line follows the bearing.
        let (psi_d, u_d, line) = station_keeping([0.0, 0.0], 0.0, [0.0, 1.0], 0.7, &p, 0.02);
        assert!((psi_d - FRAC_PI_2).abs() < 1e-15 && u_d.abs() < 1e-15);
        assert_eq!(line, psi_d);
        // Facing it: 0.5 m/s clamped to the cruise speed.
        let (_, u_d, _) = station_keeping([0.0, 0.0], FRAC_PI_2, [0.0, 1.0], 0.7, &p, 0.02);
        assert!((u_d - 0.3).abs() < 1e-15);
        // Behind the vehicle: negative surge reference.
        let (_, u_d, _) = station_keeping([0.0, 0.0], 0.0, [-0.4, 0.0], 0.7, &p, 0.02);
        assert!((u_d + 0.2).abs() < 1e-15);
        // Inside: LOS on the line through the point with direction `line`
        // (north): 0.1 m right (east) of it steers left by atan(0.1/0.5).
        let (psi_d, _, line) = station_keeping([0.0, 0.1], 0.3, [0.0, 0.0], 0.0, &p, 0.5);
        assert!(
            (psi_d + (0.1f64 / 0.5).atan()).abs() < 1e-12,
            "psi_d = {psi_d}"
        );
        // The line turns toward the heading 0.3 at WEATHERVANE_RATE per second.
        assert!(
            (line - WEATHERVANE_RATE * 0.5 * 0.3).abs() < 1e-15,
            "line = {line}"
        );
        // Exactly at the point: finite, on the line.
        let (psi_d, u_d, line) = station_keeping([1.0, 1.0], 2.0, [1.0, 1.0], 0.7, &p, 0.02);
        assert!(
            (psi_d - 0.7).abs() < 1e-15 && u_d == 0.0 && line.is_finite(),
            "{psi_d} {u_d} {line}"
        );
    }

    /// Kinematic vehicle with perfect heading tracking, water speed `U`
    /// along its heading, in a steady cross current, following a path north.
    /// Returns the cross-track error after `t_end` seconds.
    fn kinematic_cross_track(ki: f64, t_end: f64) -> f64 {
        let p = LosParams { ki, ..P };
        let (speed, current_e, dt) = (0.3, 0.2, 0.02);
        let wps = [[1.0e4, 0.0, 0.0]];
        let (mut st, mut pos) = (GuidanceState::default(), [0.0, 0.0]);
        let mut e = 0.0;
        for _ in 0..(t_end / dt) as usize {
            let out = guide(&mut st, &wps, false, &p, pos, 0.0, dt);
            e = out.cross_track_error;
            pos[0] += dt * speed * out.psi_d.cos();
            pos[1] += dt * (speed * out.psi_d.sin() + current_e);
        }
        e
    }

    #[test]
    fn ilos_removes_the_steady_cross_track_error_of_plain_los() {
        // Plain LOS settles where atan(e/Δ) equals the crab angle
        // β = asin(0.2/0.3): e = Δ tan β = 1.789 m.
        let beta = (0.2_f64 / 0.3).asin();
        let e_los = kinematic_cross_track(0.0, 300.0);
        assert!(
            (e_los - 2.0 * beta.tan()).abs() < 0.01,
            "plain LOS e = {e_los}"
        );
        // ILOS drives it to (practically) zero.
        let e_ilos = kinematic_cross_track(0.2, 300.0);
        assert!(e_ilos.abs() < 0.01, "ILOS e = {e_ilos}");
    }

    #[test]
    fn drift_estimate_carries_the_crab_over_a_switch() {
        let ki = 0.2;
        let e_int = 3.0;
        let sb = ilos_crab_sine(e_int, ki);
        // North leg → east leg (along the current): no crab needed there...
        let (d, e1) = carry_over_switch([0.0, 0.0], sb, 0.0, true, FRAC_PI_2, ki);
        assert!((d[1] - sb).abs() < 1e-12 && d[0].abs() < 1e-12, "{d:?}");
        assert!(e1.abs() < 1e-9, "{e1}");
        // ...and after it the south leg starts with the mirrored crab.
        let (_, e2) = carry_over_switch(d, ilos_crab_sine(e1, ki), FRAC_PI_2, true, PI, ki);
        assert!((e2 + e_int).abs() < 1e-9, "{e2}");
        // K_i = 0 gives 0; a zero-length old segment teaches nothing.
        assert_eq!(carry_over_switch(d, sb, 0.0, true, PI, 0.0).1, 0.0);
        let (d0, _) = carry_over_switch([0.0, 0.0], 0.9, 0.0, false, PI, ki);
        assert_eq!(d0, [0.0, 0.0]);
        assert!(ilos_integral_rate(0.0, 0.0, 0.0, 1.0) == 0.0);
    }
}

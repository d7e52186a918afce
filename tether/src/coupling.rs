//! How the line meets a co-simulation master (issue 22; `docs/tether.md`,
//! "Coupling"), free of FMI types: the path each end node follows over a
//! communication step, what a jump of an end between communication points
//! does, and which force is given to the vehicle.
//!
//! The master gives the ends' positions and velocities at the start `t` of
//! a step only. The line must move its end nodes over `[t, t + h]` along
//! some path, and gives back one force, held by the plant over the next
//! step:
//!
//! * [`Path::Linear`] (the coupling before issue 22): from the given
//!   position at the given velocity. At the next communication point the end
//!   jumps to the newly given position and velocity, and a stiff end segment
//!   turns each millimetre of jump into a spike of force.
//! * [`Path::Quadratic`], [`Path::Cubic`] (the default): the cubic Hermite
//!   (eq. 13) from where the end node is, at its velocity, to where the
//!   input history predicts the end at `t + h` (eq. 14: the given position
//!   and velocity with an acceleration from the last two velocities, or
//!   with the acceleration and jerk of the quadratic through the last three
//!   velocities). The end's path is C¹ across communication
//!   points; the discrepancy between the predicted and the given motion is
//!   blended out over one step instead of jumped.
//!
//! Force for the vehicle ([`ForceOutput`]): the instantaneous end force at
//! `t + h`, its mean over `[t, t + h]` (eq. 15), or the mean over the next
//! step `[t + h, t + 2h]` that the plant will hold it for, predicted by the
//! linear extrapolation of the end force through `t` and `t + h` (eq. 16:
//! `F(t + h) + ½ (F(t + h) − F(t))`). An explicit (Jacobi) exchange delays
//! the force by the time between where it is computed and where the plant
//! uses it; on the stiff spring of a taut cable that delay is a negative
//! damping, and the prediction removes it to second order.
//!
//! A jump larger than [`JUMP_RESHAPE`] segment lengths (a master that did
//! not set the inputs during initialization, a repositioned vehicle) is
//! not a motion: the line is re-shaped between the new ends as at
//! initialization (eq. 11) and [`Coupling::reshapes`] counts it.

use crate::line::{EndPath, Ends, Line, Vec3};

/// A discrepancy between an end node and its given position larger than
/// this many unstretched segment lengths is a jump: the line is re-shaped
/// (a motion-consistent discrepancy is the prediction's error, micrometres
/// to millimetres at ROV speeds and accelerations).
pub const JUMP_RESHAPE: f64 = 0.1;

/// The length of [`Coupling::encode`]'s state.
pub const STATE_LEN: usize = 2 * ENTRY_LEN + 4;
/// The numbers of one history entry in [`Coupling::encode`]'s state.
const ENTRY_LEN: usize = 14;

/// The path of the end nodes over a step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Path {
    /// From the given position at the given constant velocity (the coupling
    /// before issue 22; FMU parameter `coupling = 0`).
    Linear,
    /// C¹ across communication points: the Hermite blend from the end
    /// node's state to the prediction from the input history with the
    /// acceleration from the last two velocities (second order,
    /// `coupling = 1`).
    Quadratic,
    /// C¹ as [`Path::Quadratic`], the acceleration and jerk from the last
    /// three velocities (third order, `coupling = 2`).
    Cubic,
    /// C¹ as [`Path::Quadratic`], the acceleration of the cubic through the
    /// last two given positions and velocities (`coupling = 3`).
    Hermite,
}

/// The force given to the vehicle (`F_ext_*`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ForceOutput {
    /// The end force at the communication point `t + h`
    /// (`force_output = 0`; always also in `F_end_*`).
    Instantaneous,
    /// The mean over the step just taken, `[t, t + h]` (`force_output = 1`).
    StepMean,
    /// The mean over the next step `[t + h, t + 2h]`, predicted by linear
    /// extrapolation (`force_output = 2`).
    Held,
}

/// The coupling's own state: the input history and the forces it needs.
#[derive(Clone, Debug, PartialEq)]
pub struct Coupling {
    /// The end paths' kind.
    pub path: Path,
    /// Which force the vehicle receives.
    pub output: ForceOutput,
    /// The velocities given at the start of the last two steps, the last
    /// first, for the extrapolation (eq. 14); empty before the first step
    /// and after a re-shape.
    history: [Option<Given>; 2],
    /// The held force (eq. 16) after the last step \[N\].
    held: Vec3,
    /// Re-shapes after a jump so far.
    reshapes: u32,
}

/// The velocities given at a communication point (vehicle, top) and the
/// length of the step that started there.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Given {
    vehicle: EndState,
    top: EndState,
    h: f64,
}

/// An end's position and velocity given at a communication point.
type EndState = (Vec3, Vec3);

/// How far the mean velocity over the last step (its chord) may be from the
/// mean of the velocities given at its ends, relative to their difference,
/// for [`Path::Hermite`] to trust the positions (for a constant
/// acceleration they are equal; for a smooth motion `h² |jerk| / 12` apart).
pub const CONSISTENCY: f64 = 0.5;
/// The same, absolute \[m/s\] (a motion with no acceleration).
pub const CONSISTENCY_FLOOR: f64 = 1e-3;

/// The acceleration and jerk an end is extrapolated with at a
/// communication point (eq. 14), from its position and velocity `now`
/// there and those given at the last two communication points `history`
/// (the last first, with the lengths of the steps since):
///
/// * [`Path::Hermite`]: the acceleration at its end of the cubic through
///   the last step's two given positions and velocities (exact for a
///   motion whose acceleration is linear over the step; one step only, so
///   a thrust changed at the last communication point but one does not
///   enter), no jerk; when the positions do not fit the velocities
///   ([`CONSISTENCY`]: a position jump, a position given without its
///   velocity), as [`Path::Quadratic`];
/// * [`Path::Quadratic`] (or with one entry of history for
///   [`Path::Cubic`]): the last difference of velocities, no jerk;
/// * [`Path::Cubic`]: the derivatives at `now` of the quadratic through the
///   last three velocities (Newton's divided differences; exact for a cubic
///   motion);
/// * [`Path::Linear`] (or no history): none.
pub fn extrapolation(
    path: Path,
    now: EndState,
    history: [Option<(EndState, f64)>; 2],
) -> (Vec3, Vec3) {
    let zero = ([0.0; 3], [0.0; 3]);
    let difference = |a: Vec3, b: Vec3, h: f64| scale(sub(a, b), 1.0 / h);
    let length = |a: Vec3| (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
    match (path, history) {
        (Path::Linear, _) | (_, [None, _]) => zero,
        (Path::Hermite, [Some(((x0, v0), h0)), _]) => {
            let chord = difference(now.0, x0, h0);
            let mean = scale(add(v0, now.1), 0.5);
            let change = sub(now.1, v0);
            if length(sub(chord, mean)) <= CONSISTENCY * length(change) + CONSISTENCY_FLOOR {
                let mut a = [0.0; 3];
                for k in 0..3 {
                    a[k] = (2.0 * v0[k] + 4.0 * now.1[k] - 6.0 * chord[k]) / h0;
                }
                (a, [0.0; 3])
            } else {
                (difference(now.1, v0, h0), [0.0; 3])
            }
        }
        (Path::Quadratic, [Some(((_, v1), h1)), _])
        | (Path::Cubic, [Some(((_, v1), h1)), None]) => (difference(now.1, v1, h1), [0.0; 3]),
        (Path::Cubic, [Some(((_, v1), h1)), Some(((_, v2), h2))]) => {
            let d1 = difference(now.1, v1, h1);
            let d0 = difference(v1, v2, h2);
            let jerk = scale(sub(d1, d0), 2.0 / (h1 + h2));
            (add(d1, scale(jerk, 0.5 * h1)), jerk)
        }
    }
}

/// `a + b`.
fn add(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

/// `a − b`.
fn sub(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// `s a`.
fn scale(a: Vec3, s: f64) -> Vec3 {
    [a[0] * s, a[1] * s, a[2] * s]
}

/// The second-order prediction of an end's position and velocity `h` after
/// the communication point where it is at `position` with `velocity` and
/// `acceleration` (eq. 14).
pub fn predicted_end(
    position: Vec3,
    velocity: Vec3,
    acceleration: Vec3,
    jerk: Vec3,
    h: f64,
) -> (Vec3, Vec3) {
    (
        add(
            position,
            add(
                scale(velocity, h),
                add(
                    scale(acceleration, 0.5 * h * h),
                    scale(jerk, h * h * h / 6.0),
                ),
            ),
        ),
        add(
            velocity,
            add(scale(acceleration, h), scale(jerk, 0.5 * h * h)),
        ),
    )
}

/// The force to hold over the next step (eq. 16): the mean over
/// `[t + h, t + 2h]` of the straight line through the end force `start` at
/// `t` and `end` at `t + h`, `end + ½ (end − start)`.
pub fn held_force(start: Vec3, end: Vec3) -> Vec3 {
    add(end, scale(sub(end, start), 0.5))
}

impl Coupling {
    /// A coupling with no history.
    pub fn new(path: Path, output: ForceOutput) -> Coupling {
        Coupling {
            path,
            output,
            history: [None; 2],
            held: [0.0; 3],
            reshapes: 0,
        }
    }

    /// After initialization: no history; the held force is the line's.
    pub fn start(&mut self, line: &Line) {
        self.history = [None; 2];
        self.held = line.vehicle_force();
    }

    /// The number of re-shapes after a jump so far.
    pub fn reshapes(&self) -> u32 {
        self.reshapes
    }

    /// The force the vehicle receives (`F_ext_*`), by [`ForceOutput`].
    pub fn vehicle_force(&self, line: &Line) -> Vec3 {
        match self.output {
            ForceOutput::Instantaneous => line.vehicle_force(),
            ForceOutput::StepMean => line.mean_vehicle_force(),
            ForceOutput::Held => self.held,
        }
    }

    /// One communication step of `h` from the ends given at its start
    /// (`ends`: positions and velocities at `t`) in `current`: a jump
    /// re-shapes the line first, then the line advances along the paths of
    /// [`Path`] with the substeps its stability needs. `Err` as
    /// [`Line::advance_stable_along`] (the caller restores a copy of line
    /// and coupling).
    pub fn step(
        &mut self,
        line: &mut Line,
        ends: &Ends,
        current: Vec3,
        h: f64,
    ) -> Result<(), String> {
        let n = line.segments();
        let top_node = (line.node(0), line.node_velocity(0));
        let vehicle_node = (line.node(n), line.node_velocity(n));
        let (Some(top_at), Some(top_moving), Some(vehicle_at), Some(vehicle_moving)) =
            (top_node.0, top_node.1, vehicle_node.0, vehicle_node.1)
        else {
            return Err("the line has no end node".into());
        };
        let limit = JUMP_RESHAPE * line.properties().segment_length();
        let gap = |a: Vec3, b: Vec3| {
            let d = sub(a, b);
            (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
        };
        let jumped = !(gap(ends.top, top_at) <= limit && gap(ends.vehicle, vehicle_at) <= limit);
        let (top_from, vehicle_from) = if jumped {
            *line = Line::new(*line.properties(), ends)?;
            line.evaluate(current);
            self.history = [None; 2];
            self.reshapes = self.reshapes.saturating_add(1);
            (
                (ends.top, ends.top_velocity),
                (ends.vehicle, ends.vehicle_velocity),
            )
        } else {
            ((top_at, top_moving), (vehicle_at, vehicle_moving))
        };
        let start_force = line.vehicle_force();
        let (top, vehicle) = match self.path {
            Path::Linear => (
                EndPath::linear(ends.top, ends.top_velocity),
                EndPath::linear(ends.vehicle, ends.vehicle_velocity),
            ),
            Path::Quadratic | Path::Cubic | Path::Hermite => {
                let past =
                    |end: fn(&Given) -> EndState| self.history.map(|g| g.map(|g| (end(&g), g.h)));
                let (ta, tj) =
                    extrapolation(self.path, (ends.top, ends.top_velocity), past(|g| g.top));
                let (va, vj) = extrapolation(
                    self.path,
                    (ends.vehicle, ends.vehicle_velocity),
                    past(|g| g.vehicle),
                );
                let (top_to, top_to_velocity) =
                    predicted_end(ends.top, ends.top_velocity, ta, tj, h);
                let (vehicle_to, vehicle_to_velocity) =
                    predicted_end(ends.vehicle, ends.vehicle_velocity, va, vj, h);
                (
                    EndPath::hermite(top_from.0, top_from.1, top_to, top_to_velocity, h),
                    EndPath::hermite(
                        vehicle_from.0,
                        vehicle_from.1,
                        vehicle_to,
                        vehicle_to_velocity,
                        h,
                    ),
                )
            }
        };
        line.advance_stable_along(&top, &vehicle, current, h)?;
        self.history = [
            Some(Given {
                vehicle: (ends.vehicle, ends.vehicle_velocity),
                top: (ends.top, ends.top_velocity),
                h,
            }),
            self.history[0],
        ];
        self.held = held_force(start_force, line.vehicle_force());
        Ok(())
    }

    /// The state to serialize: per history entry a flag, both ends'
    /// positions and velocities and the step, then the held force and the
    /// re-shape count, [`STATE_LEN`] numbers.
    pub fn encode(&self) -> [f64; STATE_LEN] {
        let mut out = [0.0; STATE_LEN];
        for (g, at) in self.history.iter().zip([0, ENTRY_LEN]) {
            if let Some(g) = g {
                out[at] = 1.0;
                out[at + 1..at + 4].copy_from_slice(&g.vehicle.0);
                out[at + 4..at + 7].copy_from_slice(&g.vehicle.1);
                out[at + 7..at + 10].copy_from_slice(&g.top.0);
                out[at + 10..at + 13].copy_from_slice(&g.top.1);
                out[at + 13] = g.h;
            }
        }
        out[2 * ENTRY_LEN..2 * ENTRY_LEN + 3].copy_from_slice(&self.held);
        out[2 * ENTRY_LEN + 3] = f64::from(self.reshapes);
        out
    }

    /// Restores the state of [`Coupling::encode`]; `Err` if it is not one.
    pub fn decode(&mut self, v: &[f64; STATE_LEN]) -> Result<(), String> {
        if !v.iter().all(|x| x.is_finite()) {
            return Err("the serialized coupling state holds a non-finite value".into());
        }
        let triple = |at: usize| [v[at], v[at + 1], v[at + 2]];
        for (slot, at) in self.history.iter_mut().zip([0, ENTRY_LEN]) {
            *slot = match v[at] {
                0.0 => None,
                1.0 => Some(Given {
                    vehicle: (triple(at + 1), triple(at + 4)),
                    top: (triple(at + 7), triple(at + 10)),
                    h: v[at + 13],
                }),
                other => {
                    return Err(format!(
                        "the serialized state holds {other} where a coupling history flag belongs"
                    ))
                }
            };
        }
        if self.history[0].is_none() && self.history[1].is_some() {
            return Err("the serialized coupling history has a gap".into());
        }
        self.held = triple(2 * ENTRY_LEN);
        let count = v[2 * ENTRY_LEN + 3];
        if !(count >= 0.0 && count.fract() == 0.0 && count <= f64::from(u32::MAX)) {
            return Err(format!(
                "the serialized state holds {count} where the re-shape count belongs"
            ));
        }
        self.reshapes = count as u32;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    /// A cubic motion x = c t³ (per axis c = 1, −2, 0.5) and its velocity.
    fn cubic(t: f64) -> EndState {
        let c = [1.0, -2.0, 0.5];
        (c.map(|c| c * t * t * t), c.map(|c| 3.0 * c * t * t))
    }

    #[test]
    fn the_cubic_and_hermite_extrapolations_are_exact_for_a_cubic_motion() {
        let (h, t) = (0.02, 1.3);
        let history = [Some((cubic(t - h), h)), Some((cubic(t - 2.0 * h), h))];
        let c = [1.0, -2.0, 0.5];
        for path in [Path::Cubic, Path::Hermite] {
            let (a, j) = extrapolation(path, cubic(t), history);
            for k in 0..3 {
                assert!((a[k] - 6.0 * c[k] * t).abs() < 1e-9, "{path:?} a {a:?}");
            }
            if path == Path::Cubic {
                for k in 0..3 {
                    assert!((j[k] - 6.0 * c[k]).abs() < 1e-6, "j {j:?}");
                }
                let (p, v) = predicted_end(cubic(t).0, cubic(t).1, a, j, h);
                for k in 0..3 {
                    assert!((p[k] - cubic(t + h).0[k]).abs() < 1e-12);
                    assert!((v[k] - cubic(t + h).1[k]).abs() < 1e-10);
                }
            }
        }
    }

    #[test]
    fn a_position_jump_with_zero_velocities_moves_no_prediction() {
        // 5 cm in one step with both velocities 0 (a jump, or positions
        // given without their velocities): the positions do not fit the
        // velocities, so no mode extrapolates an acceleration from them.
        let now = ([12.05, 0.0, 8.0], [0.0; 3]);
        let before = (([12.0, 0.0, 8.0], [0.0; 3]), 0.02);
        for path in [Path::Linear, Path::Quadratic, Path::Cubic, Path::Hermite] {
            let (a, j) = extrapolation(path, now, [Some(before), Some(before)]);
            assert_eq!((a, j), ([0.0; 3], [0.0; 3]), "{path:?}");
        }
    }

    #[test]
    fn the_held_force_is_the_next_steps_mean_of_a_linear_force() {
        // F(t) = 2 + 3 t over steps of 1: F(0) = 2, F(1) = 5, mean over [1, 2] = 6.5.
        assert_eq!(held_force([2.0; 3], [5.0; 3]), [6.5; 3]);
    }
}

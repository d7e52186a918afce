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
pub const STATE_LEN: usize = 20;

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
    /// three velocities (third order, `coupling = 2`, the default).
    Cubic,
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
    vehicle: Vec3,
    top: Vec3,
    h: f64,
}

/// The acceleration and jerk an end is extrapolated with at a
/// communication point (eq. 14), from its velocity `now` there and the
/// velocities given at the last two communication points `history` (the
/// last first, with the lengths of the steps since): for [`Path::Cubic`]
/// the derivatives at `now` of the quadratic through the three velocities
/// (Newton's divided differences; exact for a cubic motion), for
/// [`Path::Quadratic`] (or with one velocity of history) the last
/// difference of velocities and no jerk, for [`Path::Linear`] (or no
/// history) none. Only velocities are extrapolated: a position jump, or a
/// position given without its velocity, moves no prediction.
pub fn extrapolation(path: Path, now: Vec3, history: [Option<(Vec3, f64)>; 2]) -> (Vec3, Vec3) {
    let zero = ([0.0; 3], [0.0; 3]);
    let difference = |a: Vec3, b: Vec3, h: f64| scale(sub(a, b), 1.0 / h);
    match (path, history) {
        (Path::Linear, _) | (_, [None, _]) => zero,
        (Path::Quadratic, [Some((v1, h1)), _]) | (Path::Cubic, [Some((v1, h1)), None]) => {
            (difference(now, v1, h1), [0.0; 3])
        }
        (Path::Cubic, [Some((v1, h1)), Some((v2, h2))]) => {
            let d1 = difference(now, v1, h1);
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
            Path::Quadratic | Path::Cubic => {
                let past =
                    |end: fn(&Given) -> Vec3| self.history.map(|g| g.map(|g| (end(&g), g.h)));
                let (ta, tj) = extrapolation(self.path, ends.top_velocity, past(|g| g.top));
                let (va, vj) = extrapolation(self.path, ends.vehicle_velocity, past(|g| g.vehicle));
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
                vehicle: ends.vehicle_velocity,
                top: ends.top_velocity,
                h,
            }),
            self.history[0],
        ];
        self.held = held_force(start_force, line.vehicle_force());
        Ok(())
    }

    /// The state to serialize: per history entry a flag, both ends'
    /// velocities and the step, then the held force and the re-shape
    /// count, [`STATE_LEN`] numbers.
    pub fn encode(&self) -> [f64; STATE_LEN] {
        let mut out = [0.0; STATE_LEN];
        for (g, at) in self.history.iter().zip([0, 8]) {
            if let Some(g) = g {
                out[at] = 1.0;
                out[at + 1..at + 4].copy_from_slice(&g.vehicle);
                out[at + 4..at + 7].copy_from_slice(&g.top);
                out[at + 7] = g.h;
            }
        }
        out[16..19].copy_from_slice(&self.held);
        out[19] = f64::from(self.reshapes);
        out
    }

    /// Restores the state of [`Coupling::encode`]; `Err` if it is not one.
    pub fn decode(&mut self, v: &[f64; STATE_LEN]) -> Result<(), String> {
        if !v.iter().all(|x| x.is_finite()) {
            return Err("the serialized coupling state holds a non-finite value".into());
        }
        let triple = |at: usize| [v[at], v[at + 1], v[at + 2]];
        for (slot, at) in self.history.iter_mut().zip([0, 8]) {
            *slot = match v[at] {
                0.0 => None,
                1.0 => Some(Given {
                    vehicle: triple(at + 1),
                    top: triple(at + 4),
                    h: v[at + 7],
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
        self.held = triple(16);
        if !(v[19] >= 0.0 && v[19].fract() == 0.0 && v[19] <= f64::from(u32::MAX)) {
            return Err(format!(
                "the serialized state holds {} where the re-shape count belongs",
                v[19]
            ));
        }
        self.reshapes = v[19] as u32;
        Ok(())
    }
}

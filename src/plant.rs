//! The plant as the FMI layer drives it: parameters, inputs and initial
//! conditions by variable, initialization, communication steps, snapshots.
//!
//! Nothing here knows about C or the FMI calling sequence; [`Plant`] only
//! guarantees that its values stay finite and physically valid.

use crate::parameter_file;
use crate::physics::external::ExternalForces;
use crate::physics::integrator::Method;
use crate::physics::kinematics::{euler_from_quaternion, quaternion_from_euler};
use crate::physics::model_exchange::{normalized, Linearization};
use crate::physics::vehicle::{
    HeldInputs, ParameterError, StateVector, StepError, Vehicle, QUAT, STATE_BOUND, STATE_LEN,
    THRUST,
};
use crate::variables::{
    Input, Inputs, IntParam, IntParameters, Local, Output, OutputValues, Param, Parameters,
    RealVar, Signal, StrParam,
};
use nalgebra::{Vector3, Vector6};
use std::fmt;
use std::path::Path;

/// Why a value could not be set.
#[derive(Clone, Debug, PartialEq)]
pub enum SetError {
    /// NaN or ±Inf.
    NotFinite,
    /// The new parameter value breaks a physical rule.
    Invalid(ParameterError),
}

impl fmt::Display for SetError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SetError::NotFinite => write!(f, "the value is not a finite number"),
            SetError::Invalid(e) => e.fmt(f),
        }
    }
}

/// Everything that defines the plant's situation: what an FMU state saves.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Snapshot {
    /// Real parameter values.
    pub params: Parameters,
    /// Integer parameter values.
    pub int_params: IntParameters,
    /// Error tolerance of the adaptive solver (from `fmi2SetupExperiment`).
    pub tolerance: f64,
    /// Input values.
    pub inputs: Inputs,
    /// Start values of the outputs (initial conditions).
    pub start: OutputValues,
    /// The integrated state (meaningful once initialized).
    pub state: StateVector,
    /// Simulation time \[s\].
    pub time: f64,
}

/// Number of `f64` values in a [`Snapshot`], in [`Snapshot::to_values`] order.
pub const SNAPSHOT_VALUES: usize = Param::ALL.len()
    + IntParam::ALL.len()
    + 1
    + Input::ALL.len()
    + Output::ALL.len()
    + STATE_LEN
    + 1;

/// Tolerance of the adaptive solver when the importer defines none.
pub const DEFAULT_TOLERANCE: f64 = 1e-8;

impl Snapshot {
    /// All values as one flat list: parameters, integer parameters,
    /// tolerance, inputs, start values, state, time.
    pub fn to_values(&self) -> [f64; SNAPSHOT_VALUES] {
        let mut out = [0.0; SNAPSHOT_VALUES];
        let values = Param::ALL
            .iter()
            .map(|&p| self.params.get(p))
            .chain(
                IntParam::ALL
                    .iter()
                    .map(|&p| f64::from(self.int_params.get(p))),
            )
            .chain(std::iter::once(self.tolerance))
            .chain(Input::ALL.iter().map(|&i| self.inputs.get(i)))
            .chain(Output::ALL.iter().map(|&o| self.start.get(o)))
            .chain(self.state.iter().copied())
            .chain(std::iter::once(self.time));
        for (slot, v) in out.iter_mut().zip(values) {
            *slot = v;
        }
        out
    }

    /// The inverse of [`Snapshot::to_values`].
    pub fn from_values(values: &[f64; SNAPSHOT_VALUES]) -> Snapshot {
        let mut it = values.iter().copied();
        let mut next = || it.next().unwrap_or(0.0);
        let mut params = Parameters::default();
        for p in Param::ALL {
            *params.get_mut(p) = next();
        }
        let mut int_params = IntParameters::default();
        for p in IntParam::ALL {
            // Serialized integers are whole f64 values; saturate anything else.
            *int_params.get_mut(p) = next() as i32;
        }
        let tolerance = next();
        let mut inputs = Inputs::default();
        for i in Input::ALL {
            *inputs.get_mut(i) = next();
        }
        let mut start = OutputValues::default();
        for o in Output::ALL {
            *start.get_mut(o) = next();
        }
        let state = StateVector::from_fn(|_, _| next());
        let time = next();
        Snapshot {
            params,
            int_params,
            tolerance,
            inputs,
            start,
            state,
            time,
        }
    }
}

/// Checks a snapshot's parameters and builds the vehicle and the
/// integration method from them.
fn build(snap: &Snapshot) -> Result<(Vehicle, Method, Vec<String>), ParameterError> {
    let (vehicle, warnings) = Vehicle::new(&snap.params)?;
    let h_max = snap.params.h_max;
    let method =
        match snap.int_params.solver {
            1 => Method::Rk4 { h_max },
            2 => Method::Dopri5 {
                h_max,
                tolerance: snap.tolerance,
            },
            other => return Err(ParameterError {
                name: IntParam::solver.name(),
                value: f64::from(other),
                rule: "solver must be 1 (RK4, fixed substeps) or 2 (Dormand-Prince 5(4), adaptive)",
            }),
        };
    Ok((vehicle, method, warnings))
}

/// Whether two snapshots hold bit-identical parameters, integer parameters
/// and tolerance, i.e. everything [`build`] reads.
fn same_build_inputs(a: &Snapshot, b: &Snapshot) -> bool {
    a.int_params == b.int_params
        && a.tolerance.to_bits() == b.tolerance.to_bits()
        && Param::ALL
            .iter()
            .all(|&p| a.params.get(p).to_bits() == b.params.get(p).to_bits())
}

/// The simulated AMC ROV-IV.
#[derive(Clone, Debug)]
pub struct Plant {
    snap: Snapshot,
    vehicle: Option<Vehicle>,
    method: Method,
    parameter_file: String,
    /// Parameters the importer set explicitly (they win over the file).
    explicit: [bool; Param::ALL.len()],
    /// Instantiated for Model Exchange: the importer integrates the state, so
    /// everything is computed from the normalized quaternion.
    model_exchange: bool,
    /// The Jacobians at the current point, once asked for; cleared by every
    /// change of state, input, parameter or time.
    jacobian: Option<Linearization>,
}

impl Default for Plant {
    fn default() -> Self {
        Plant {
            snap: Snapshot {
                params: Parameters::default(),
                int_params: IntParameters::default(),
                tolerance: DEFAULT_TOLERANCE,
                inputs: Inputs::default(),
                start: OutputValues::default(),
                state: StateVector::zeros(),
                time: 0.0,
            },
            vehicle: None,
            method: Method::Rk4 { h_max: 0.0 },
            parameter_file: StrParam::parameter_file.start().to_string(),
            explicit: [false; Param::ALL.len()],
            model_exchange: false,
            jacobian: None,
        }
    }
}

impl Plant {
    /// A plant with all start values of the model description.
    pub fn new() -> Plant {
        Plant::default()
    }

    /// Current simulation time \[s\].
    pub fn time(&self) -> f64 {
        self.snap.time
    }

    /// Sets the simulation time: the start time, or in Model Exchange the
    /// importer's time (the model is autonomous, so only the reported time
    /// changes).
    pub fn set_time(&mut self, t: f64) {
        self.snap.time = t;
    }

    /// Current parameter values.
    pub fn parameters(&self) -> &Parameters {
        &self.snap.params
    }

    /// The value of an Integer parameter.
    pub fn get_int(&self, p: IntParam) -> i32 {
        self.snap.int_params.get(p)
    }

    /// Sets an Integer parameter (before initialization; checked there).
    pub fn set_int(&mut self, p: IntParam, value: i32) {
        *self.snap.int_params.get_mut(p) = value;
    }

    /// The adaptive solver's tolerance.
    pub fn tolerance(&self) -> f64 {
        self.snap.tolerance
    }

    /// Sets the adaptive solver's tolerance (from `fmi2SetupExperiment`).
    pub fn set_tolerance(&mut self, tolerance: f64) {
        self.snap.tolerance = tolerance;
    }

    /// The vehicle, once initialized.
    pub fn vehicle(&self) -> Option<&Vehicle> {
        self.vehicle.as_ref()
    }

    /// The integrated state vector.
    pub fn state(&self) -> &StateVector {
        &self.snap.state
    }

    fn held(&self, vehicle: &Vehicle) -> HeldInputs {
        let i = &self.snap.inputs;
        vehicle
            .hold_inputs(
                [i.u1, i.u2, i.u3],
                Vector3::new(i.current_n, i.current_e, i.current_d),
            )
            .with_external(ExternalForces {
                ned: Vector3::new(i.F_ext_n, i.F_ext_e, i.F_ext_d),
                body: Vector6::new(i.X_ext, i.Y_ext, i.Z_ext, i.K_ext, i.M_ext, i.N_ext),
            })
    }

    /// A calculated output at the current state and inputs (before
    /// initialization at the provisional initial state; 0 if the
    /// parameters are invalid).
    fn signal(&self, s: Signal) -> f64 {
        match &self.vehicle {
            Some(v) if self.model_exchange => {
                v.signal(&normalized(&self.snap.state), &self.held(v), s)
            }
            Some(v) => v.signal(&self.snap.state, &self.held(v), s),
            None => self
                .provisional()
                .map_or(0.0, |(v, x)| v.signal(&x, &self.held(&v), s)),
        }
    }

    /// The value of any Real variable. Before initialization outputs are
    /// their start values.
    pub fn get(&self, var: RealVar) -> f64 {
        match var {
            RealVar::Param(p) => self.snap.params.get(p),
            RealVar::Input(i) => self.snap.inputs.get(i),
            RealVar::Output(o) => match &self.vehicle {
                Some(v) if self.model_exchange => {
                    v.output(&normalized(&self.snap.state), || self.held(v), o)
                }
                Some(v) => v.output(&self.snap.state, || self.held(v), o),
                None => self.snap.start.get(o),
            },
            RealVar::Local(l) => self.local(l),
            RealVar::Signal(s) => self.signal(s),
            // Before initialization with invalid parameters there are none: 0.
            RealVar::Derivative(d) => self
                .derivatives()
                .ok()
                .and_then(|dx| dx.get(d.index()).copied())
                .unwrap_or(0.0),
        }
    }

    /// A continuous state that is not an output (see
    /// [`Plant::continuous_states`]).
    fn local(&self, l: Local) -> f64 {
        let index = match l {
            Local::quat_w => QUAT,
            Local::quat_x => QUAT + 1,
            Local::quat_y => QUAT + 2,
            Local::quat_z => QUAT + 3,
            Local::T1_lag => THRUST,
            Local::T2_lag => THRUST + 1,
            Local::T3_lag => THRUST + 2,
        };
        match self.continuous_states() {
            Ok(x) => x.get(index).copied().unwrap_or(0.0),
            // Invalid parameters before initialization: what the start
            // values alone say (the quaternion of φ, θ, ψ; the thrusts).
            Err(_) => {
                let s = &self.snap.start;
                let q = quaternion_from_euler(s.phi, s.theta, s.psi);
                [q.x, q.y, q.z, q.w, s.T1, s.T2, s.T3]
                    .get(l.index())
                    .copied()
                    .unwrap_or(0.0)
            }
        }
    }

    /// Sets a variable. Before initialization every value is just stored
    /// (parameters are checked by [`Plant::initialize`]); afterwards a
    /// parameter change rebuilds the vehicle and is refused, leaving the old
    /// value, if the result is invalid. Output start values only take effect
    /// at initialization.
    pub fn set(&mut self, var: RealVar, value: f64) -> Result<Vec<String>, SetError> {
        if !value.is_finite() {
            return Err(SetError::NotFinite);
        }
        self.jacobian = None;
        match var {
            // Calculated: the FMI layer never sets them.
            RealVar::Local(_) | RealVar::Derivative(_) | RealVar::Signal(_) => {}
            RealVar::Input(i) => *self.snap.inputs.get_mut(i) = value,
            RealVar::Output(o) => *self.snap.start.get_mut(o) = value,
            RealVar::Param(p) => {
                if self.vehicle.is_none() {
                    *self.snap.params.get_mut(p) = value;
                    if let Some(flag) = self.explicit.get_mut(p.index()) {
                        *flag = true;
                    }
                } else {
                    let mut trial = self.snap;
                    *trial.params.get_mut(p) = value;
                    let (vehicle, method, warnings) = build(&trial).map_err(SetError::Invalid)?;
                    self.snap = trial;
                    self.vehicle = Some(vehicle);
                    self.method = method;
                    return Ok(warnings);
                }
            }
        }
        Ok(Vec::new())
    }

    /// The `parameter_file` parameter.
    pub fn parameter_file(&self) -> &str {
        &self.parameter_file
    }

    /// Sets the `parameter_file` parameter (read at initialization).
    pub fn set_parameter_file(&mut self, name: &str) {
        self.parameter_file = name.to_string();
    }

    /// Applies the parameter file, if any, under the parameters the importer
    /// set explicitly (precedence: defaults < file < explicit start values).
    fn apply_parameter_file(&mut self, resources: Option<&Path>) -> Result<(), String> {
        if self.parameter_file.is_empty() {
            return Ok(());
        }
        let path = parameter_file::resolve(&self.parameter_file, resources)?;
        for (p, value) in parameter_file::load(&path)? {
            let explicit = self.explicit.get(p.index()).copied().unwrap_or(false);
            if !explicit {
                *self.snap.params.get_mut(p) = value;
            }
        }
        Ok(())
    }

    /// Applies the parameter file, checks the parameters, builds the vehicle
    /// and sets the state from the start values. Returns warnings (e.g.
    /// normalized thruster directions), or why initialization is refused.
    /// On error nothing changes.
    pub fn initialize(&mut self, resources: Option<&Path>) -> Result<Vec<String>, String> {
        let before = self.snap;
        if let Err(why) = self.apply_parameter_file(resources) {
            self.snap = before;
            return Err(why);
        }
        let (vehicle, method, mut warnings) = match build(&self.snap) {
            Ok(built) => built,
            Err(e) => {
                self.snap = before;
                return Err(e.to_string());
            }
        };
        self.method = method;
        let mut x = vehicle.initial_state(&self.snap.start);
        warnings.extend(euler_range_note(&self.snap.start));
        vehicle.settle_unlagged_thrust(&mut x, &self.held(&vehicle));
        self.snap.state = x;
        self.vehicle = Some(vehicle);
        self.jacobian = None;
        Ok(warnings)
    }

    /// Advances from time `from` (the importer's communication point, which
    /// may differ from [`Plant::time`] by rounding) by `dt`. The time becomes
    /// `from + dt` only if the step is made; on error state and time are
    /// left as they were. Before initialization this does nothing and
    /// returns `Ok` (the FMI layer never calls it then).
    pub fn step(&mut self, from: f64, dt: f64) -> Result<(), StepError> {
        if let Some(v) = &self.vehicle {
            let held = self.held(v);
            let before = self.snap.state;
            v.advance_with(&mut self.snap.state, &held, dt, self.method)?;
            if let Some((index, &value)) = self
                .snap
                .state
                .iter()
                .enumerate()
                .find(|(_, x)| x.abs() > STATE_BOUND)
            {
                self.snap.state = before;
                return Err(StepError::OutOfDomain { index, value });
            }
            self.snap.time = from + dt;
            self.jacobian = None;
        }
        Ok(())
    }

    /// A copy of everything that defines the plant's situation.
    pub fn snapshot(&self) -> Snapshot {
        self.snap
    }

    /// Restores a snapshot. `initialized` says whether it was taken after
    /// initialization; if so the vehicle is rebuilt from its parameters.
    /// The vehicle is rebuilt only when the snapshot's parameters, integer
    /// parameters or tolerance differ (bit for bit) from the ones the current
    /// vehicle was built from: restoring a state of the same run is then a copy.
    /// The snapshot is first checked like a set of inputs
    /// ([`check_snapshot`]); a refused one changes nothing.
    pub fn restore(&mut self, snap: &Snapshot, initialized: bool) -> Result<(), String> {
        check_snapshot(snap, initialized, self.model_exchange)?;
        if initialized {
            if self.vehicle.is_none() || !same_build_inputs(&self.snap, snap) {
                let (vehicle, method, _) = build(snap).map_err(|e| e.to_string())?;
                self.vehicle = Some(vehicle);
                self.method = method;
            }
        } else {
            self.vehicle = None;
        }
        self.snap = *snap;
        self.jacobian = None;
        Ok(())
    }

    /// Switches the plant to Model Exchange: outputs and derivatives are
    /// computed from the normalized quaternion of the importer's state.
    pub fn use_model_exchange(&mut self) {
        self.model_exchange = true;
    }

    /// Sets the continuous states (Model Exchange, [`StateVector`] order;
    /// finite values). Refused, with nothing changed, for a quaternion whose
    /// norm is too small to normalize, or too large to compute (overflow).
    pub fn set_continuous_states(&mut self, x: &StateVector) -> Result<(), String> {
        let norm = x.fixed_rows::<4>(QUAT).norm();
        // A norm that overflows (components of 1e155 and more) cannot
        // normalize the quaternion either: q/|q| would be 0.
        if !norm.is_finite() || norm <= MIN_QUATERNION_NORM {
            return Err(format!(
                "the quaternion states (quat_w, quat_x, quat_y, quat_z) = ({}, {}, {}, {}) have norm {norm}, not a finite number above {MIN_QUATERNION_NORM}: no attitude can be computed from them",
                x[QUAT],
                x[QUAT + 1],
                x[QUAT + 2],
                x[QUAT + 3]
            ));
        }
        self.snap.state = *x;
        self.jacobian = None;
        Ok(())
    }

    /// Before initialization: the vehicle and the state that
    /// [`Plant::initialize`] would make of the parameters and start values
    /// as set now (a `parameter_file` is applied only by `initialize`).
    fn provisional(&self) -> Result<(Vehicle, StateVector), String> {
        let (vehicle, _, _) = build(&self.snap).map_err(|e| e.to_string())?;
        let mut x = vehicle.initial_state(&self.snap.start);
        vehicle.settle_unlagged_thrust(&mut x, &self.held(&vehicle));
        Ok((vehicle, x))
    }

    /// The continuous states ([`StateVector`] order): the state once
    /// initialized, before that the provisional initial state.
    pub fn continuous_states(&self) -> Result<StateVector, String> {
        match &self.vehicle {
            Some(_) => Ok(self.snap.state),
            None => self.provisional().map(|(_, x)| x),
        }
    }

    /// The Model Exchange state derivatives at the current state and inputs
    /// (before initialization, at the provisional initial state).
    pub fn derivatives(&self) -> Result<StateVector, String> {
        match &self.vehicle {
            Some(v) => Ok(v.derivative_model_exchange(&self.snap.state, &self.held(v))),
            None => {
                let (v, x) = self.provisional()?;
                Ok(v.derivative_model_exchange(&x, &self.held(&v)))
            }
        }
    }

    /// Event-mode update: the frozen lag state of each thruster without lag
    /// takes its steady thrust (as a Co-Simulation step ends). Returns
    /// whether a state changed.
    pub fn settle_thrust_at_event(&mut self) -> bool {
        let Some(v) = &self.vehicle else {
            return false;
        };
        let before = self.snap.state;
        let held = self.held(v);
        v.settle_unlagged_thrust(&mut self.snap.state, &held);
        let changed = self.snap.state != before;
        if changed {
            self.jacobian = None;
        }
        changed
    }

    /// Computes (once per point) the Jacobians of the Model Exchange
    /// right-hand side and the outputs; before initialization at the
    /// provisional initial state (`Err` if the parameters are invalid).
    pub fn linearization(&mut self) -> Result<&Linearization, String> {
        if self.jacobian.is_none() {
            let i = &self.snap.inputs;
            let voltages = [i.u1, i.u2, i.u3];
            let lin = match &self.vehicle {
                Some(v) => v.linearize(&self.snap.state, voltages, &self.held(v)),
                None => {
                    let (v, x) = self.provisional()?;
                    v.linearize(&x, voltages, &self.held(&v))
                }
            };
            self.jacobian = Some(lin);
        }
        self.jacobian
            .as_ref()
            .ok_or_else(|| "no Jacobian was computed".to_string())
    }

    /// The cached Jacobians, if [`Plant::linearization`] computed them for
    /// the current point.
    pub fn cached_linearization(&self) -> Option<&Linearization> {
        self.jacobian.as_ref()
    }
}

/// Smallest quaternion norm [`Plant::set_continuous_states`] accepts.
pub const MIN_QUATERNION_NORM: f64 = 1e-3;

/// Largest deviation from 1 of the quaternion norm of a Co-Simulation state
/// that [`Plant::restore`] accepts. The state is re-normalized after every
/// substep, which leaves |‖q‖ − 1| at a few 1e-16; 1e-12 leaves room for
/// that round-off and nothing else.
pub const QUATERNION_NORM_TOLERANCE: f64 = 1e-12;

/// Checks a snapshot to be restored as the setters check values: every value
/// finite and, once initialized, an attitude quaternion of unit norm within
/// [`QUATERNION_NORM_TOLERANCE`] (Co-Simulation, where the plant keeps it
/// normalized) or of a norm above [`MIN_QUATERNION_NORM`] (Model Exchange,
/// where the importer's state is normalized when used, as in
/// [`Plant::set_continuous_states`]). A snapshot taken before initialization
/// holds no state yet (zeros), so its quaternion is not checked.
pub fn check_snapshot(
    snap: &Snapshot,
    initialized: bool,
    model_exchange: bool,
) -> Result<(), String> {
    if let Some((i, v)) = snap
        .to_values()
        .iter()
        .enumerate()
        .find(|(_, v)| !v.is_finite())
    {
        return Err(format!(
            "value {i} of the FMU state (in the order parameters, integer parameters, tolerance, inputs, start values, state, time) is {v}, not a finite number"
        ));
    }
    if !initialized {
        return Ok(());
    }
    let q = snap.state.fixed_rows::<4>(QUAT);
    let norm = q.norm();
    let ok = if model_exchange {
        norm > MIN_QUATERNION_NORM
    } else {
        (norm - 1.0).abs() <= QUATERNION_NORM_TOLERANCE
    };
    if ok {
        Ok(())
    } else {
        let wanted = if model_exchange {
            format!("above {MIN_QUATERNION_NORM}")
        } else {
            format!("1 within {QUATERNION_NORM_TOLERANCE:e}")
        };
        Err(format!(
            "the attitude quaternion of the FMU state (quat_w, quat_x, quat_y, quat_z) = ({}, {}, {}, {}) has norm {norm}, not {wanted}",
            q[0], q[1], q[2], q[3]
        ))
    }
}

/// The note logged at initialization when the start values of φ, θ, ψ lie
/// outside the ranges of the outputs (φ, ψ in [−π, π], θ in [−π/2, π/2]).
/// They are accepted: they define the same attitude as the angles in range
/// that the outputs will show, which the note names (computed, as the
/// outputs are, from the initial quaternion).
pub fn euler_range_note(start: &OutputValues) -> Option<String> {
    use std::f64::consts::{FRAC_PI_2, PI};
    let (phi, theta, psi) = (start.phi, start.theta, start.psi);
    let inside = phi.abs() <= PI && theta.abs() <= FRAC_PI_2 && psi.abs() <= PI;
    if inside {
        return None;
    }
    let shown = euler_from_quaternion(&quaternion_from_euler(phi, theta, psi));
    Some(format!(
        "the start values (phi, theta, psi) = ({phi}, {theta}, {psi}) rad lie outside the ranges the outputs take (phi and psi in [-pi, pi], theta in [-pi/2, pi/2]); they are accepted as the same attitude, which the outputs show as the equivalent angles (phi, theta, psi) = ({}, {}, {}) rad",
        shown.x, shown.y, shown.z
    ))
}

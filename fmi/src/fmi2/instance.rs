//! One FMU instance: the FMI 2.0 semantics of every call, in safe Rust.
//!
//! The C exports ([`crate::fmi2::ffi`]) turn pointers into slices and references and
//! call these methods; everything here is checked Rust.
//!
//! Policy on errors (see the README's "Errors" section):
//! - a *refused* call (wrong state, bad argument, unknown value reference,
//!   non-finite or invalid value) returns `fmi2Error`, logs why, and leaves
//!   the instance exactly as it was, still usable;
//! - a *failed computation* (a step whose state would become non-finite, a
//!   caught panic) returns `fmi2Error` and puts the instance in the `Error`
//!   state, from which `fmi2SetFMUstate` (to a state saved earlier) or
//!   `fmi2Reset` recover.

use crate::fmi2::machine::{Call, Interface, MachineState};
use crate::fmi2::types::{
    fmi2CallbackLogger, fmi2ComponentEnvironment, fmi2EventInfo, fmi2Status, FMI2_FALSE, FMI2_TRUE,
};
use crate::logger::{Category, Logger};
use crate::model::{Access, Model, StepFailure, VarType, Variable};
use crate::serialize::{self, SavedState};
use std::collections::HashMap;
use std::ffi::CString;
use std::path::PathBuf;

use fmi2Status::{fmi2Discard, fmi2Error, fmi2OK, fmi2Warning};

/// Relative part of the tolerance on `currentCommunicationPoint`: a time
/// within a thousandth of the step of the FMU's time is the same point.
const TIME_SLACK_OF_STEP: f64 = 1e-3;
/// Absolute part, in units of the rounding error of the time itself.
const TIME_SLACK_ULPS: f64 = 64.0;

/// An FMU instance of model `M`.
#[derive(Debug)]
pub struct Instance<M: Model> {
    logger: Logger,
    interface: Interface,
    state: MachineState,
    model: M,
    stop_time: Option<f64>,
    resources: Option<PathBuf>,
    /// Strings handed out by `fmi2GetString`, valid until its next call.
    strings: Vec<CString>,
    saved: HashMap<usize, Box<SavedState<M::Snapshot>>>,
}

impl<M: Model> Instance<M> {
    /// A new instance in state `Instantiated`.
    pub fn new(
        name: &str,
        interface: Interface,
        callback: fmi2CallbackLogger,
        environment: fmi2ComponentEnvironment,
        logging_on: bool,
        resources: Option<PathBuf>,
    ) -> Instance<M> {
        Instance {
            logger: Logger::new(callback, environment, name, logging_on),
            interface,
            state: MachineState::Instantiated,
            model: Self::fresh_model(interface),
            stop_time: None,
            resources,
            strings: Vec::new(),
            saved: HashMap::new(),
        }
    }

    /// A model with every start value, told whether it serves Model Exchange.
    fn fresh_model(interface: Interface) -> M {
        let mut model = M::new();
        if interface == Interface::ModelExchange {
            model.use_model_exchange();
        }
        model
    }

    /// The instance's logger.
    pub fn logger(&self) -> &Logger {
        &self.logger
    }

    /// Logs a message for `call` with `status`.
    pub fn log(&self, call: Call, status: fmi2Status, text: &str) {
        self.logger.log(status, &format!("{}: {text}", call.name()));
    }

    /// Logs a refusal and returns `fmi2Error`.
    pub fn refuse(&self, call: Call, why: &str) -> fmi2Status {
        self.log(call, fmi2Error, why);
        fmi2Error
    }

    /// Checks the calling sequence; logs and refuses a call in the wrong state.
    pub fn check_state(&self, call: Call) -> Result<(), fmi2Status> {
        if let Some(own) = call.interface().filter(|&i| i != self.interface) {
            return Err(self.refuse(
                call,
                &format!(
                    "{} is a {own} function; this instance was instantiated for {}",
                    call.name(),
                    self.interface
                ),
            ));
        }
        if call.is_allowed_in(self.state) {
            Ok(())
        } else {
            Err(self.refuse(
                call,
                &format!("{} must not be called in state {}", call.name(), self.state),
            ))
        }
    }

    /// Marks the instance as failed after a caught panic or failed computation.
    pub fn fail(&mut self, call: Call, why: &str) -> fmi2Status {
        self.state = MachineState::Error;
        self.refuse(
            call,
            &format!("{why}; the instance is now in state Error: restore a saved FMU state or call fmi2Reset"),
        )
    }

    fn finish(&self, call: Call, warnings: &[String]) -> fmi2Status {
        for w in warnings {
            self.log(call, fmi2Warning, w);
        }
        if warnings.is_empty() {
            fmi2OK
        } else {
            fmi2Warning
        }
    }

    /// `fmi2SetDebugLogging`.
    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> fmi2Status {
        match self.logger.set_debug_logging(on, categories) {
            Ok(()) => fmi2OK,
            Err(why) => self.refuse(Call::SetDebugLogging, &why),
        }
    }

    /// `fmi2SetupExperiment`: checks the times and the tolerance and hands
    /// them to the model.
    pub fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> fmi2Status {
        let call = Call::SetupExperiment;
        if let Some(tol) = tolerance {
            if !(tol.is_finite() && tol > 0.0) {
                return self.refuse(
                    call,
                    &format!("tolerance = {tol} must be a positive finite number"),
                );
            }
        }
        if !start.is_finite() {
            return self.refuse(call, &format!("startTime = {start} is not a finite number"));
        }
        if let Some(stop) = stop {
            if !(stop.is_finite() && stop >= start) {
                return self.refuse(
                    call,
                    &format!("stopTime = {stop} must be a finite number >= startTime = {start}"),
                );
            }
        }
        self.model.setup_experiment(start, tolerance);
        self.stop_time = stop;
        fmi2OK
    }

    /// `fmi2EnterInitializationMode`.
    pub fn enter_initialization_mode(&mut self) -> fmi2Status {
        self.state = MachineState::InitializationMode;
        fmi2OK
    }

    /// `fmi2ExitInitializationMode`: checks the parameters and sets the
    /// initial state; invalid parameters are refused (the instance stays in
    /// initialization mode so they can be corrected).
    pub fn exit_initialization_mode(&mut self) -> fmi2Status {
        match self.model.initialize(self.resources.as_deref()) {
            Ok(warnings) => {
                self.state = match self.interface {
                    Interface::CoSimulation => MachineState::StepComplete,
                    Interface::ModelExchange => MachineState::EventMode,
                };
                self.finish(Call::ExitInitializationMode, &warnings)
            }
            Err(why) => self.refuse(Call::ExitInitializationMode, &why),
        }
    }

    /// `fmi2Terminate`.
    pub fn terminate(&mut self) -> fmi2Status {
        self.state = MachineState::Terminated;
        fmi2OK
    }

    /// `fmi2Reset`: back to `Instantiated` with every start value restored.
    /// Saved FMU states stay valid.
    pub fn reset(&mut self) -> fmi2Status {
        self.model = Self::fresh_model(self.interface);
        self.stop_time = None;
        self.state = MachineState::Instantiated;
        fmi2OK
    }

    /// The variable of type `kind` behind `vr`, or a logged refusal.
    fn lookup(&self, call: Call, kind: VarType, vr: u32) -> Result<Variable, fmi2Status> {
        M::variable(kind, vr).ok_or_else(|| {
            self.refuse(
                call,
                &format!(
                    "unknown value reference {vr} (no {} variable has it)",
                    kind.name()
                ),
            )
        })
    }

    /// Checks every value reference of a call before anything is done.
    fn lookup_all(&self, call: Call, kind: VarType, vrs: &[u32]) -> Result<(), fmi2Status> {
        for &vr in vrs {
            self.lookup(call, kind, vr)?;
        }
        Ok(())
    }

    /// Whether `var` may be set in the current state, per the FMI 2.0 rules
    /// for its causality, variability and initial attribute.
    fn check_settable(&self, var: Variable) -> Result<(), String> {
        match var.access {
            Access::Input => Ok(()),
            _ if self.state == MachineState::ContinuousTimeMode => Err(format!(
                "{} is not an input: in Continuous-Time Mode only continuous inputs may be set; call fmi2EnterEventMode first",
                var.name
            )),
            Access::TunableParameter => Ok(()),
            Access::CalculatedLocal => Err(format!(
                "{} is calculated by the model and cannot be set (continuous states are set with fmi2SetContinuousStates)",
                var.name
            )),
            _ if !self.state.is_initialized() && var.access != Access::CalculatedOutput => Ok(()),
            Access::FixedParameter => Err(format!(
                "parameter {} is fixed and cannot be set after initialization",
                var.name
            )),
            Access::OutputWithStart => Err(format!(
                "{} is an output; its start value (initial condition) can only be set before fmi2ExitInitializationMode",
                var.name
            )),
            Access::CalculatedOutput => Err(format!(
                "{} is a calculated output and cannot be set",
                var.name
            )),
        }
    }

    /// Checks every value reference of a setter before anything is set:
    /// known, settable now, and whatever `value_ok(i, variable)` adds for the
    /// `i`-th value (`Err` names the problem). The logged refusal of the
    /// first bad one, or `Ok`.
    fn check_settable_all(
        &self,
        call: Call,
        kind: VarType,
        vrs: &[u32],
        mut value_ok: impl FnMut(usize, Variable) -> Result<(), String>,
    ) -> Result<(), fmi2Status> {
        for (i, &vr) in vrs.iter().enumerate() {
            let var = self.lookup(call, kind, vr)?;
            if let Err(why) = self.check_settable(var).and_then(|()| value_ok(i, var)) {
                return Err(self.refuse(call, &why));
            }
        }
        Ok(())
    }

    /// A typed getter: all value references are checked before anything is
    /// written, then `get` reads each.
    fn read<T>(
        &self,
        call: Call,
        kind: VarType,
        vrs: &[u32],
        values: &mut [T],
        get: impl Fn(&M, u32) -> T,
    ) -> fmi2Status {
        if let Err(status) = self.lookup_all(call, kind, vrs) {
            return status;
        }
        for (slot, &vr) in values.iter_mut().zip(vrs) {
            *slot = get(&self.model, vr);
        }
        fmi2OK
    }

    /// `fmi2GetReal`.
    pub fn get_real(&self, vrs: &[u32], values: &mut [f64]) -> fmi2Status {
        self.read(Call::GetReal, VarType::Real, vrs, values, M::get_real)
    }

    /// `fmi2SetReal`: every value is checked first (value reference, whether
    /// it may be set now, finite); if any is refused nothing is set.
    /// Parameter changes after initialization are validated and applied
    /// atomically on a trial copy of the model.
    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> fmi2Status {
        let call = Call::SetReal;
        let mut any_parameter = false;
        let checked = self.check_settable_all(call, VarType::Real, vrs, |i, var| {
            let value = values.get(i).copied().unwrap_or(f64::NAN);
            any_parameter |= var.access == Access::TunableParameter;
            if value.is_finite() {
                Ok(())
            } else {
                Err(format!(
                    "{} = {value} is not a finite number; the previous value is kept",
                    var.name
                ))
            }
        });
        if let Err(status) = checked {
            return status;
        }
        let mut warnings = Vec::new();
        if any_parameter && self.state.is_initialized() {
            let mut trial = self.model.clone();
            for (&vr, &value) in vrs.iter().zip(values) {
                match trial.set_real(vr, value) {
                    Ok(w) => warnings.extend(w),
                    Err(e) => {
                        return self.refuse(call, &format!("{e}; the previous values are kept"))
                    }
                }
            }
            self.model = trial;
        } else {
            for (&vr, &value) in vrs.iter().zip(values) {
                match self.model.set_real(vr, value) {
                    Ok(w) => warnings.extend(w),
                    Err(e) => return self.refuse(call, &e),
                }
            }
        }
        self.finish(call, &warnings)
    }

    /// `fmi2GetInteger`.
    pub fn get_integer(&self, vrs: &[u32], values: &mut [i32]) -> fmi2Status {
        self.read(
            Call::GetInteger,
            VarType::Integer,
            vrs,
            values,
            M::get_integer,
        )
    }

    /// `fmi2SetInteger`: fixed Integer parameters only before
    /// initialization; values are checked at `fmi2ExitInitializationMode`.
    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> fmi2Status {
        if let Err(status) =
            self.check_settable_all(Call::SetInteger, VarType::Integer, vrs, |_, _| Ok(()))
        {
            return status;
        }
        for (&vr, &value) in vrs.iter().zip(values) {
            self.model.set_integer(vr, value);
        }
        fmi2OK
    }

    /// `fmi2GetString`: the returned strings stay valid until the next call.
    pub fn get_string(&mut self, vrs: &[u32]) -> Result<&[CString], fmi2Status> {
        self.lookup_all(Call::GetString, VarType::String, vrs)?;
        self.strings = vrs
            .iter()
            .map(|&vr| {
                CString::new(self.model.get_string(vr).replace('\0', "")).unwrap_or_default()
            })
            .collect();
        Ok(&self.strings)
    }

    /// `fmi2SetString`: fixed String parameters only before initialization;
    /// NULL values are refused; the values are checked (and files read) at
    /// `fmi2ExitInitializationMode`.
    pub fn set_string(&mut self, vrs: &[u32], values: &[Option<String>]) -> fmi2Status {
        let checked =
            self.check_settable_all(Call::SetString, VarType::String, vrs, |i, var| match values
                .get(i)
            {
                Some(Some(_)) => Ok(()),
                _ => Err(format!("the value for {} is NULL", var.name)),
            });
        if let Err(status) = checked {
            return status;
        }
        for (&vr, value) in vrs.iter().zip(values) {
            if let Some(v) = value {
                self.model.set_string(vr, v);
            }
        }
        fmi2OK
    }

    /// Refuses any Boolean value reference: the models have no Boolean variables.
    pub fn no_boolean_variables(&self, call: Call, vrs: &[u32]) -> fmi2Status {
        match vrs.first() {
            None => fmi2OK,
            Some(vr) => self.refuse(
                call,
                &format!(
                    "value reference {vr} is not a Boolean variable (this model has no Boolean variables: {})",
                    M::VARIABLES_SUMMARY
                ),
            ),
        }
    }

    /// `fmi2DoStep`. The importer's time may differ from ours by rounding
    /// (within a thousandth of the step, or 64 ulps of the time); it is then
    /// adopted.
    pub fn do_step(&mut self, current: f64, step: f64) -> fmi2Status {
        let call = Call::DoStep;
        if !(step.is_finite() && step > 0.0) {
            return self.refuse(
                call,
                &format!("communicationStepSize = {step} must be a positive finite number"),
            );
        }
        let now = self.model.time();
        let slack = TIME_SLACK_OF_STEP * step
            + TIME_SLACK_ULPS * f64::EPSILON * now.abs().max(current.abs());
        if !(current.is_finite() && (current - now).abs() <= slack) {
            return self.refuse(
                call,
                &format!(
                    "currentCommunicationPoint = {current} is not the FMU's time {now} (tolerance {slack:e})"
                ),
            );
        }
        if let Some(stop) = self.stop_time {
            let end = current + step;
            if end > stop + slack {
                return self.refuse(
                    call,
                    &format!("the step would end at {end}, past stopTime = {stop}"),
                );
            }
        }
        match self.model.step(current, step) {
            Ok(()) => fmi2OK,
            Err(StepFailure::Refused(why)) => self.refuse(call, &why),
            Err(StepFailure::Failed(why)) => self.fail(call, &why),
        }
    }

    /// `fmi2GetRealStatus`: only `fmi2LastSuccessfulTime` (2) is answered.
    pub fn real_status(&self, kind: i32) -> Result<f64, fmi2Status> {
        if kind == 2 {
            Ok(self.model.time())
        } else {
            self.log(
                Call::GetRealStatus,
                fmi2Discard,
                &format!("status kind {kind} has no Real value"),
            );
            Err(fmi2Discard)
        }
    }

    /// `fmi2GetBooleanStatus`: only `fmi2Terminated` (3) is answered.
    pub fn boolean_status(&self, kind: i32) -> Result<bool, fmi2Status> {
        if kind == 3 {
            Ok(false)
        } else {
            self.log(
                Call::GetBooleanStatus,
                fmi2Discard,
                &format!("status kind {kind} has no Boolean value"),
            );
            Err(fmi2Discard)
        }
    }

    /// `fmi2GetStatus`, `fmi2GetIntegerStatus`, `fmi2GetStringStatus`: steps
    /// are never asynchronous, so there is nothing to report.
    pub fn no_status(&self, call: Call) -> fmi2Status {
        self.log(
            call,
            fmi2Discard,
            "steps are synchronous: there is no pending or asynchronous status",
        );
        fmi2Discard
    }

    fn save(&self) -> SavedState<M::Snapshot> {
        SavedState {
            snapshot: self.model.snapshot(),
            machine: self.state,
        }
    }

    /// `fmi2GetFMUstate`: overwrites the state `existing` if it is one of
    /// ours, else allocates a new one. Returns the state's address.
    pub fn get_fmu_state(&mut self, existing: Option<usize>) -> Result<usize, fmi2Status> {
        let saved = self.save();
        self.store_state(Call::GetFMUstate, existing, saved)
    }

    fn store_state(
        &mut self,
        call: Call,
        existing: Option<usize>,
        saved: SavedState<M::Snapshot>,
    ) -> Result<usize, fmi2Status> {
        match existing {
            Some(key) => match self.saved.get_mut(&key) {
                Some(slot) => {
                    **slot = saved;
                    Ok(key)
                }
                None => Err(self.refuse(
                    call,
                    "*FMUstate is neither NULL nor a state of this instance; set it to NULL to get a new state",
                )),
            },
            None => {
                let boxed = Box::new(saved);
                let key = &*boxed as *const SavedState<M::Snapshot> as usize;
                self.saved.insert(key, boxed);
                Ok(key)
            }
        }
    }

    fn saved_state(&self, call: Call, key: usize) -> Result<&SavedState<M::Snapshot>, fmi2Status> {
        self.saved.get(&key).map(|b| &**b).ok_or_else(|| {
            self.refuse(
                call,
                "the FMU state was not made by this instance (or was freed)",
            )
        })
    }

    /// `fmi2SetFMUstate`.
    pub fn set_fmu_state(&mut self, key: usize) -> fmi2Status {
        let call = Call::SetFMUstate;
        let (snapshot, machine) = match self.saved_state(call, key) {
            Ok(s) => (s.snapshot.clone(), s.machine),
            Err(status) => return status,
        };
        if let Some(other) = machine.interface().filter(|&i| i != self.interface) {
            return self.refuse(
                call,
                &format!(
                    "the FMU state was saved in state {machine} of a {other} instance; this instance is {}",
                    self.interface
                ),
            );
        }
        match self.model.restore(&snapshot, machine.is_initialized()) {
            Ok(()) => {
                self.state = machine;
                fmi2OK
            }
            Err(e) => self.refuse(call, &format!("the saved state is not valid: {e}")),
        }
    }

    /// `fmi2FreeFMUstate` of a non-NULL state.
    pub fn free_fmu_state(&mut self, key: usize) -> fmi2Status {
        if self.saved.remove(&key).is_some() {
            fmi2OK
        } else {
            self.refuse(
                Call::FreeFMUstate,
                "the FMU state was not made by this instance (or was already freed)",
            )
        }
    }

    /// `fmi2SerializedFMUstateSize`.
    pub fn serialized_size(&self, key: usize) -> Result<usize, fmi2Status> {
        self.saved_state(Call::SerializedFMUstateSize, key)
            .map(serialize::size::<M>)
    }

    /// `fmi2SerializeFMUstate`.
    pub fn serialize_state(&self, key: usize, out: &mut [u8]) -> fmi2Status {
        let call = Call::SerializeFMUstate;
        match self.saved_state(call, key) {
            Ok(s) => match serialize::serialize::<M>(s, out) {
                Ok(()) => fmi2OK,
                Err(why) => self.refuse(call, &why),
            },
            Err(status) => status,
        }
    }

    /// `fmi2DeSerializeFMUstate`: checks the bytes completely before making
    /// (or overwriting) a state.
    pub fn deserialize_state(
        &mut self,
        bytes: &[u8],
        existing: Option<usize>,
    ) -> Result<usize, fmi2Status> {
        let call = Call::DeSerializeFMUstate;
        let saved = serialize::deserialize::<M>(bytes).map_err(|why| self.refuse(call, &why))?;
        self.store_state(call, existing, saved)
    }

    /// Refuses an array of the wrong length for the continuous states.
    fn check_nx(&self, call: Call, what: &str, n: usize) -> Result<(), fmi2Status> {
        if n == M::CONTINUOUS_STATES {
            Ok(())
        } else {
            Err(self.refuse(
                call,
                &format!(
                    "{what} = {n}, but the model has {} continuous states (numberOfContinuousStates)",
                    M::CONTINUOUS_STATES
                ),
            ))
        }
    }

    /// `fmi2SetTime`.
    pub fn set_time(&mut self, t: f64) -> fmi2Status {
        if !t.is_finite() {
            return self.refuse(Call::SetTime, &format!("time = {t} is not a finite number"));
        }
        self.model.set_time(t);
        fmi2OK
    }

    /// `fmi2SetContinuousStates`: all values are checked first (count,
    /// finite, and whatever the model requires); if one is refused nothing is
    /// set.
    pub fn set_continuous_states(&mut self, x: &[f64]) -> fmi2Status {
        let call = Call::SetContinuousStates;
        if let Err(status) = self.check_nx(call, "nx", x.len()) {
            return status;
        }
        if let Some((i, v)) = x.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return self.refuse(
                call,
                &format!("x[{i}] = {v} is not a finite number; the states are unchanged"),
            );
        }
        match self.model.set_continuous_states(x) {
            Ok(()) => fmi2OK,
            Err(why) => self.refuse(call, &format!("{why}; the states are unchanged")),
        }
    }

    /// `fmi2GetContinuousStates`.
    pub fn get_continuous_states(&self, x: &mut [f64]) -> fmi2Status {
        let call = Call::GetContinuousStates;
        if let Err(status) = self.check_nx(call, "nx", x.len()) {
            return status;
        }
        match self.model.get_continuous_states(x) {
            Ok(()) => fmi2OK,
            Err(why) => self.refuse(call, &why),
        }
    }

    /// `fmi2GetDerivatives`.
    pub fn get_derivatives(&self, dx: &mut [f64]) -> fmi2Status {
        let call = Call::GetDerivatives;
        if let Err(status) = self.check_nx(call, "nx", dx.len()) {
            return status;
        }
        match self.model.get_derivatives(dx) {
            Ok(()) => fmi2OK,
            Err(why) => self.refuse(call, &why),
        }
    }

    /// `fmi2GetNominalsOfContinuousStates`.
    pub fn get_nominals(&self, out: &mut [f64]) -> fmi2Status {
        if let Err(status) = self.check_nx(Call::GetNominalsOfContinuousStates, "nx", out.len()) {
            return status;
        }
        self.model.get_nominals(out);
        fmi2OK
    }

    /// `fmi2GetEventIndicators`: the models have none.
    pub fn get_event_indicators(&self, n: usize) -> fmi2Status {
        if n == 0 {
            fmi2OK
        } else {
            self.refuse(
                Call::GetEventIndicators,
                &format!(
                    "ni = {n}, but the model has no event indicators (numberOfEventIndicators = 0)"
                ),
            )
        }
    }

    /// `fmi2EnterEventMode`.
    pub fn enter_event_mode(&mut self) -> fmi2Status {
        self.state = MachineState::EventMode;
        fmi2OK
    }

    /// `fmi2NewDiscreteStates`: the model's event update; no time events,
    /// no further iteration.
    pub fn new_discrete_states(&mut self, info: &mut fmi2EventInfo) -> fmi2Status {
        let changed = self.model.update_discrete_states();
        *info = fmi2EventInfo {
            newDiscreteStatesNeeded: FMI2_FALSE,
            terminateSimulation: FMI2_FALSE,
            nominalsOfContinuousStatesChanged: FMI2_FALSE,
            valuesOfContinuousStatesChanged: if changed { FMI2_TRUE } else { FMI2_FALSE },
            nextEventTimeDefined: FMI2_FALSE,
            nextEventTime: 0.0,
        };
        fmi2OK
    }

    /// `fmi2EnterContinuousTimeMode`.
    pub fn enter_continuous_time_mode(&mut self) -> fmi2Status {
        self.state = MachineState::ContinuousTimeMode;
        fmi2OK
    }

    /// `fmi2GetDirectionalDerivative`: `dvUnknown = J dvKnown` with
    /// `J[i][j] = ∂unknown_i/∂known_j` from the model's exact partial
    /// derivatives. Every value reference and seed is checked before
    /// anything is written.
    pub fn get_directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        out: &mut [f64],
    ) -> fmi2Status {
        let call = Call::GetDirectionalDerivative;
        if !M::DIRECTIONAL_DERIVATIVES {
            return self.refuse(
                call,
                "not provided by this model (providesDirectionalDerivative=\"false\")",
            );
        }
        if let Some((j, v)) = seed.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return self.refuse(call, &format!("dvKnown[{j}] = {v} is not a finite number"));
        }
        if let Err(why) = self.model.linearize() {
            return self.refuse(call, &why);
        }
        if let (Some(&u0), Some(&k0)) = (unknowns.first(), knowns.first()) {
            let pairs = unknowns
                .iter()
                .map(|&u| (u, k0))
                .chain(knowns.iter().map(|&k| (u0, k)));
            for (u, k) in pairs {
                if let Err(why) = self.model.partial_derivative(u, k) {
                    return self.refuse(call, &why);
                }
            }
        }
        for (slot, &u) in out.iter_mut().zip(unknowns) {
            let mut sum = 0.0;
            for (&k, &dv) in knowns.iter().zip(seed) {
                match self.model.partial_derivative(u, k) {
                    Ok(partial) => sum += partial * dv,
                    Err(why) => return self.refuse(call, &why),
                }
            }
            *slot = sum;
        }
        fmi2OK
    }

    /// Logs the call (debug category `logCalls`) if enabled.
    pub fn trace(&self, call: Call, args: impl FnOnce() -> String) {
        if self.logger.debug_enabled(Category::Calls) {
            self.logger
                .log(fmi2OK, &format!("{}({})", call.name(), args()));
        }
    }
}

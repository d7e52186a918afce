//! What an instance does the same way in every FMI version: value-reference
//! and settability checks, atomic setters, typed getters, the strings handed
//! out by the String getter, and the store of FMU states (with their
//! serialization through [`crate::serialize`]).
//!
//! Each method takes the C function's name (for the log line) and returns
//! [`Refused`] once it has logged why a call is refused; the version's
//! instance turns that into its own error status. What may be set when is
//! the version's decision, passed in as a `settable` rule.

use crate::logger::{Category, Logger, Status};
use crate::model::{Access, Model, VarType, Variable};
use crate::serialize::{self, MachineCode, SavedState};
use std::collections::HashMap;
use std::ffi::CString;
use std::path::PathBuf;

/// What an instance says when it enters its `Error` state, in both versions:
/// after a call returned an error status the standard allows no further
/// simulation (FMI 2.0.4 §2.1.3 `fmi2Error`, FMI 3.0 §2.2.3 `fmi3Error`:
/// "the simulation must not be continued"), only reading values for
/// debugging, restoring an FMU state saved earlier, resetting or freeing
/// the instance.
pub const ERROR_STATE_NOTE: &str = "the instance is now in state Error, as the standard requires after an error status: read values for debugging, restore an FMU state saved earlier (SetFMUState) or reset the instance (Reset) to go on";

/// The time instants that bound how far back Model Exchange's `SetTime`
/// may go: the start time, the last event (`EnterEventMode`, or the end of
/// initialization, which leaves the instance in Event Mode) and the last two
/// completed integrator steps. Going back is allowed for the importer's
/// interpolation within the current step, never over an event (FMI 2.0.4
/// §3.2.2, FMI 3.0 §3.2.1 `fmi3SetTime`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TimeHistory {
    start: Option<f64>,
    event: Option<f64>,
    /// The times of the last and of the second-last completed step.
    completed: [Option<f64>; 2],
}

impl TimeHistory {
    /// Initialization ended at `t` (the start time) in Event Mode.
    pub fn initialized(&mut self, t: f64) {
        *self = TimeHistory {
            start: Some(t),
            event: Some(t),
            completed: [None; 2],
        };
    }

    /// `EnterEventMode` at `t`.
    pub fn event(&mut self, t: f64) {
        self.event = Some(t);
    }

    /// `CompletedIntegratorStep` at `t`.
    pub fn completed(&mut self, t: f64) {
        self.completed = [Some(t), self.completed[0]];
    }

    /// An FMU state saved at `t` was restored: nothing before it can be
    /// revisited (the history after it is gone).
    pub fn restored(&mut self, t: f64) {
        *self = TimeHistory {
            start: self.start.map(|s| s.min(t)),
            event: Some(t),
            completed: [None; 2],
        };
    }

    /// Why `t` is refused, if it lies before the start time, the last event,
    /// or the completed step `steps_back` steps ago (1: the last, as FMI 2.0
    /// says; 2: the second-last, as FMI 3.0 says).
    pub fn refusal(&self, t: f64, steps_back: usize, function: &str) -> Option<String> {
        let step = steps_back
            .checked_sub(1)
            .and_then(|k| self.completed.get(k).copied().flatten());
        let step_name = if steps_back == 1 {
            "the last CompletedIntegratorStep"
        } else {
            "the second-last CompletedIntegratorStep"
        };
        // Formatted only for a refusal: the accepted path allocates nothing.
        [
            (self.start, "the start time"),
            (self.event, "the last event (EnterEventMode)"),
            (step, step_name),
        ]
        .into_iter()
        .find_map(|(bound, what)| {
            bound.filter(|&b| t < b).map(|b| {
                format!(
                    "time = {t} lies before {what} at t = {b}; {function} may go back in time only as far as that"
                )
            })
        })
    }
}

/// The refusal of a call the calling sequence does not allow in `state`
/// (both versions say it alike); in state `Error` it says how to go on.
pub fn wrong_state(func: &str, state: &str) -> String {
    if state == "Error" {
        format!("{func} must not be called in state Error: an earlier call returned an error; restore an FMU state saved earlier (SetFMUState) or reset the instance (Reset) first")
    } else {
        format!("{func} must not be called in state {state}")
    }
}

/// A refused call whose reason has been logged; the instance is unchanged.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Refused;

/// The result of a checked operation.
pub type Checked<T> = Result<T, Refused>;

/// Refuses a value outside the variable's declared range (`min`/`max` of
/// the model description), naming the variable and the range.
fn in_range(var: Variable, value: f64) -> Result<(), String> {
    if (var.min..=var.max).contains(&value) {
        Ok(())
    } else {
        Err(format!(
            "{} = {value} is outside its range [{}, {}] (min and max of the model description); the previous value is kept",
            var.name, var.min, var.max
        ))
    }
}

/// The version-independent part of an instance of model `M` whose
/// calling-sequence state is `S`.
#[derive(Debug)]
pub struct Core<M: Model, S> {
    /// The instance's logger.
    pub logger: Logger,
    /// The model.
    pub model: M,
    /// The FMU's resources directory, if the importer gave a usable one.
    pub resources: Option<PathBuf>,
    /// How far back Model Exchange's `SetTime` may go.
    pub times: TimeHistory,
    /// Strings handed out by the String getter, valid until its next call.
    strings: Vec<CString>,
    saved: HashMap<usize, Box<SavedState<M::Snapshot, S>>>,
}

impl<M: Model, S: MachineCode> Core<M, S> {
    /// A core with every start value.
    pub fn new(logger: Logger, resources: Option<PathBuf>) -> Self {
        Core {
            logger,
            model: M::new(),
            resources,
            times: TimeHistory::default(),
            strings: Vec::new(),
            saved: HashMap::new(),
        }
    }

    /// Logs `text` for the function `func` with `status`.
    pub fn log(&self, func: &str, status: Status, text: &str) {
        self.logger.log(status, &format!("{func}: {text}"));
    }

    /// Logs a refusal (status Error) and returns [`Refused`].
    pub fn refuse(&self, func: &str, why: &str) -> Refused {
        self.log(func, Status::Error, why);
        Refused
    }

    /// Logs each warning; `Warning` if there were any, else `Ok`.
    pub fn finish(&self, func: &str, warnings: &[String]) -> Status {
        for w in warnings {
            self.log(func, Status::Warning, w);
        }
        if warnings.is_empty() {
            Status::Ok
        } else {
            Status::Warning
        }
    }

    /// Logs the call (debug category `logCalls`) if enabled. The name and
    /// the arguments are only formed then: every entry point traces, and on
    /// the usual path (logging off) this is one flag test.
    pub fn trace(&self, func: impl FnOnce() -> &'static str, args: impl FnOnce() -> String) {
        if self.logger.debug_enabled(Category::Calls) {
            self.logger
                .log(Status::Ok, &format!("{}({})", func(), args()));
        }
    }

    /// The variable of type `kind` behind `vr`, or a logged refusal.
    pub fn lookup(&self, func: &str, kind: VarType, vr: u32) -> Checked<Variable> {
        M::variable(kind, vr).ok_or_else(|| {
            self.refuse(
                func,
                &format!(
                    "unknown value reference {vr} (no {} variable has it)",
                    kind.name()
                ),
            )
        })
    }

    /// Checks every value reference of a call before anything is done.
    pub fn lookup_all(&self, func: &str, kind: VarType, vrs: &[u32]) -> Checked<()> {
        for &vr in vrs {
            self.lookup(func, kind, vr)?;
        }
        Ok(())
    }

    /// Checks every value reference of a setter before anything is set:
    /// known, `settable` now, and whatever `value_ok(i, variable)` adds for
    /// the `i`-th value (`Err` names the problem).
    fn check_settable_all(
        &self,
        func: &str,
        kind: VarType,
        vrs: &[u32],
        settable: &impl Fn(Variable) -> Result<(), String>,
        mut value_ok: impl FnMut(usize, Variable) -> Result<(), String>,
    ) -> Checked<()> {
        for (i, &vr) in vrs.iter().enumerate() {
            let var = self.lookup(func, kind, vr)?;
            if let Err(why) = settable(var).and_then(|()| value_ok(i, var)) {
                return Err(self.refuse(func, &why));
            }
        }
        Ok(())
    }

    /// A typed getter: all value references are checked before anything is
    /// written, then `get` reads each.
    pub fn read<T>(
        &self,
        func: &str,
        kind: VarType,
        vrs: &[u32],
        values: &mut [T],
        get: impl Fn(&M, u32) -> T,
    ) -> Checked<()> {
        self.lookup_all(func, kind, vrs)?;
        for (slot, &vr) in values.iter_mut().zip(vrs) {
            *slot = get(&self.model, vr);
        }
        Ok(())
    }

    /// Refuses values about to be handed to the importer if one is not
    /// finite, naming it (`name(i)` names the `i`-th value): no call answers
    /// OK with a non-finite output, state or derivative.
    pub fn finite_out(
        &self,
        func: &str,
        values: &[f64],
        name: impl Fn(usize) -> String,
    ) -> Checked<()> {
        match values.iter().position(|v| !v.is_finite()) {
            None => Ok(()),
            Some(i) => Err(self.refuse(
                func,
                &format!(
                    "{} = {} is not finite: the model cannot compute it at this point (its states, inputs or parameters have left the range it is valid for)",
                    name(i),
                    values.get(i).copied().unwrap_or(f64::NAN)
                ),
            )),
        }
    }

    /// The name of the Real variable `vr`, for messages.
    pub fn real_name(vr: u32) -> String {
        M::variable(VarType::Real, vr)
            .map_or_else(|| format!("value reference {vr}"), |v| v.name.to_string())
    }

    /// Sets Real (Float64) variables: every value is checked first (value
    /// reference, `settable`, finite, within the declared range); if any is
    /// refused nothing is set.
    /// Parameter changes of an `initialized` model are validated and applied
    /// atomically on a trial copy of the model.
    pub fn set_real(
        &mut self,
        func: &str,
        vrs: &[u32],
        values: &[f64],
        settable: impl Fn(Variable) -> Result<(), String>,
        initialized: bool,
    ) -> Checked<Status> {
        let mut any_parameter = false;
        self.check_settable_all(func, VarType::Real, vrs, &settable, |i, var| {
            let value = values.get(i).copied().unwrap_or(f64::NAN);
            any_parameter |= var.access == Access::TunableParameter;
            if value.is_finite() {
                in_range(var, value)
            } else {
                Err(format!(
                    "{} = {value} is not a finite number; the previous value is kept",
                    var.name
                ))
            }
        })?;
        let mut warnings = Vec::new();
        if any_parameter && initialized {
            let mut trial = self.model.clone();
            for (&vr, &value) in vrs.iter().zip(values) {
                match trial.set_real(vr, value) {
                    Ok(w) => warnings.extend(w),
                    Err(e) => {
                        return Err(self.refuse(func, &format!("{e}; the previous values are kept")))
                    }
                }
            }
            self.model = trial;
        } else {
            for (&vr, &value) in vrs.iter().zip(values) {
                match self.model.set_real(vr, value) {
                    Ok(w) => warnings.extend(w),
                    Err(e) => return Err(self.refuse(func, &e)),
                }
            }
        }
        Ok(self.finish(func, &warnings))
    }

    /// Sets Integer (Int32) variables once all are checked (value reference,
    /// `settable`, within the declared range); the model checks them further
    /// at initialization.
    pub fn set_integer(
        &mut self,
        func: &str,
        vrs: &[u32],
        values: &[i32],
        settable: impl Fn(Variable) -> Result<(), String>,
    ) -> Checked<()> {
        self.check_settable_all(func, VarType::Integer, vrs, &settable, |i, var| {
            values
                .get(i)
                .map_or(Ok(()), |&value| in_range(var, f64::from(value)))
        })?;
        for (&vr, &value) in vrs.iter().zip(values) {
            self.model.set_integer(vr, value);
        }
        Ok(())
    }

    /// The String values, valid until the next call.
    pub fn get_string(&mut self, func: &str, vrs: &[u32]) -> Checked<&[CString]> {
        self.lookup_all(func, VarType::String, vrs)?;
        self.strings = vrs
            .iter()
            .map(|&vr| {
                CString::new(self.model.get_string(vr).replace('\0', "")).unwrap_or_default()
            })
            .collect();
        Ok(&self.strings)
    }

    /// Sets String variables once all are checked; NULL values are refused.
    pub fn set_string(
        &mut self,
        func: &str,
        vrs: &[u32],
        values: &[Option<String>],
        settable: impl Fn(Variable) -> Result<(), String>,
    ) -> Checked<()> {
        self.check_settable_all(
            func,
            VarType::String,
            vrs,
            &settable,
            |i, var| match values.get(i) {
                Some(Some(_)) => Ok(()),
                _ => Err(format!("the value for {} is NULL", var.name)),
            },
        )?;
        for (&vr, value) in vrs.iter().zip(values) {
            if let Some(v) = value {
                self.model.set_string(vr, v);
            }
        }
        Ok(())
    }

    /// Refuses the first value reference of a type the models do not have
    /// (`type_name`, e.g. "Boolean"); no value references is fine.
    pub fn no_variables_of_type(&self, func: &str, type_name: &str, vrs: &[u32]) -> Checked<()> {
        match vrs.first() {
            None => Ok(()),
            Some(vr) => Err(self.refuse(
                func,
                &format!(
                    "value reference {vr} is not a {type_name} variable (this model has no {type_name} variables: {})",
                    M::VARIABLES_SUMMARY
                ),
            )),
        }
    }

    /// Saves the model with the calling-sequence state `machine`: overwrites
    /// the state `existing` if it is one of ours, else allocates a new one.
    /// Returns the state's address.
    pub fn get_state(&mut self, func: &str, existing: Option<usize>, machine: S) -> Checked<usize> {
        let saved = SavedState {
            snapshot: self.model.snapshot(),
            machine,
        };
        self.store_state(func, existing, saved)
    }

    fn store_state(
        &mut self,
        func: &str,
        existing: Option<usize>,
        saved: SavedState<M::Snapshot, S>,
    ) -> Checked<usize> {
        match existing {
            Some(key) => match self.saved.get_mut(&key) {
                Some(slot) => {
                    **slot = saved;
                    Ok(key)
                }
                None => Err(self.refuse(
                    func,
                    "*FMUstate is neither NULL nor a state of this instance; set it to NULL to get a new state",
                )),
            },
            None => {
                let boxed = Box::new(saved);
                let key = &*boxed as *const SavedState<M::Snapshot, S> as usize;
                self.saved.insert(key, boxed);
                Ok(key)
            }
        }
    }

    fn saved_state(&self, func: &str, key: usize) -> Checked<&SavedState<M::Snapshot, S>> {
        self.saved.get(&key).map(|b| &**b).ok_or_else(|| {
            self.refuse(
                func,
                "the FMU state was not made by this instance (or was freed)",
            )
        })
    }

    /// The calling-sequence state a saved state was taken in.
    pub fn saved_machine(&self, func: &str, key: usize) -> Checked<S> {
        self.saved_state(func, key).map(|s| s.machine)
    }

    /// Restores a saved state into the model; returns the calling-sequence
    /// state it was saved in (the caller adopts it).
    pub fn set_state(&mut self, func: &str, key: usize) -> Checked<S> {
        let (snapshot, machine) = {
            let s = self.saved_state(func, key)?;
            (s.snapshot.clone(), s.machine)
        };
        match self.model.restore(&snapshot, machine.is_initialized()) {
            Ok(()) => {
                self.times.restored(self.model.time());
                Ok(machine)
            }
            Err(e) => Err(self.refuse(func, &format!("the saved state is not valid: {e}"))),
        }
    }

    /// Frees a saved state.
    pub fn free_state(&mut self, func: &str, key: usize) -> Checked<()> {
        if self.saved.remove(&key).is_some() {
            Ok(())
        } else {
            Err(self.refuse(
                func,
                "the FMU state was not made by this instance (or was already freed)",
            ))
        }
    }

    /// The size in bytes of a saved state serialized.
    pub fn serialized_size(&self, func: &str, key: usize) -> Checked<usize> {
        self.saved_state(func, key).map(serialize::size::<M, S>)
    }

    /// Writes a saved state into `out`.
    pub fn serialize_state(&self, func: &str, key: usize, out: &mut [u8]) -> Checked<()> {
        let s = self.saved_state(func, key)?;
        serialize::serialize::<M, S>(s, out).map_err(|why| self.refuse(func, &why))
    }

    /// Checks serialized bytes completely before making (or overwriting) a state.
    pub fn deserialize_state(
        &mut self,
        func: &str,
        bytes: &[u8],
        existing: Option<usize>,
    ) -> Checked<usize> {
        let saved = serialize::deserialize::<M, S>(bytes).map_err(|why| self.refuse(func, &why))?;
        self.store_state(func, existing, saved)
    }
}

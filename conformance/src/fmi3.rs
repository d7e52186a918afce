//! An FMI 3.0 importer: the functions of `fmi3FunctionTypes.h` the suite
//! calls, declared with their C signatures, and an [`Instance`] that owns
//! one `fmi3Instance`. The FMI 3.0 model description of each FMU is
//! generated from its FMI 2.0 one with the same value references (`xtask
//! package --fmi-version 3`), so the suite reads the FMI 2.0 XML for both.

use crate::{Fmu, Importer, Interface, Log};
use libloading::Library;
use std::ffi::{c_char, c_int, c_uint, c_void, CStr, CString};
use std::ptr::{null, null_mut};

type Inst = *mut c_void;

/// `fmi3LogMessageCallback`.
type LogMessageFn = unsafe extern "C" fn(*mut c_void, c_int, *const c_char, *const c_char);

type InstantiateMeFn = unsafe extern "C" fn(
    *const c_char,
    *const c_char,
    *const c_char,
    bool,
    bool,
    *mut c_void,
    Option<LogMessageFn>,
) -> Inst;
type InstantiateCsFn = unsafe extern "C" fn(
    *const c_char,
    *const c_char,
    *const c_char,
    bool,
    bool,
    bool,
    bool,
    *const c_uint,
    usize,
    *mut c_void,
    Option<LogMessageFn>,
    *const c_void,
) -> Inst;
type InstFn = unsafe extern "C" fn(Inst) -> c_int;
type FreeFn = unsafe extern "C" fn(Inst);
type EnterInitFn = unsafe extern "C" fn(Inst, bool, f64, f64, bool, f64) -> c_int;
type GetF64Fn = unsafe extern "C" fn(Inst, *const c_uint, usize, *mut f64, usize) -> c_int;
type SetF64Fn = unsafe extern "C" fn(Inst, *const c_uint, usize, *const f64, usize) -> c_int;
type SetI32Fn = unsafe extern "C" fn(Inst, *const c_uint, usize, *const i32, usize) -> c_int;
type DoStepFn =
    unsafe extern "C" fn(Inst, f64, f64, bool, *mut bool, *mut bool, *mut bool, *mut f64) -> c_int;
type UpdateFn = unsafe extern "C" fn(
    Inst,
    *mut bool,
    *mut bool,
    *mut bool,
    *mut bool,
    *mut bool,
    *mut f64,
) -> c_int;
type SetTimeFn = unsafe extern "C" fn(Inst, f64) -> c_int;
type CompletedFn = unsafe extern "C" fn(Inst, bool, *mut bool, *mut bool) -> c_int;
type ArrayFn = unsafe extern "C" fn(Inst, *mut f64, usize) -> c_int;
type SetArrayFn = unsafe extern "C" fn(Inst, *const f64, usize) -> c_int;

/// The functions the suite calls.
struct Api {
    instantiate_me: Option<InstantiateMeFn>,
    instantiate_cs: InstantiateCsFn,
    free_instance: FreeFn,
    enter_initialization_mode: EnterInitFn,
    exit_initialization_mode: InstFn,
    reset: InstFn,
    get_float64: GetF64Fn,
    set_float64: SetF64Fn,
    set_int32: SetI32Fn,
    do_step: DoStepFn,
    enter_event_mode: InstFn,
    update_discrete_states: UpdateFn,
    enter_continuous_time_mode: InstFn,
    set_time: SetTimeFn,
    completed_integrator_step: CompletedFn,
    get_derivatives: ArrayFn,
    get_continuous_states: ArrayFn,
    set_continuous_states: SetArrayFn,
}

/// A loaded FMI 3.0 library.
pub struct Library3 {
    _lib: Library,
    api: Api,
    token: CString,
    resources: CString,
}

/// Resolves `name` as a `T`, or says which is missing.
///
/// # Safety
/// `T` must be the symbol's true C signature.
unsafe fn need<T: Copy>(lib: &Library, name: &str, fmu: &Fmu) -> Result<T, String> {
    // SAFETY: by this function's contract `T` is the symbol's real type.
    unsafe { lib.get::<T>(name.as_bytes()) }
        .map(|s| *s)
        .map_err(|e| format!("{} does not export {name}: {e}", fmu.library.display()))
}

impl Library3 {
    /// Loads the FMI 3.0 API of `fmu`'s library.
    pub fn load(fmu: &Fmu) -> Result<Library3, String> {
        // SAFETY: an FMU library of this workspace (no initializers to run).
        let lib = unsafe { Library::new(&fmu.library) }
            .map_err(|e| format!("cannot load {}: {e}", fmu.library.display()))?;
        // SAFETY: each type is the function's signature in fmi3FunctionTypes.h.
        let api = unsafe {
            Api {
                instantiate_me: need(&lib, "fmi3InstantiateModelExchange", fmu).ok(),
                instantiate_cs: need(&lib, "fmi3InstantiateCoSimulation", fmu)?,
                free_instance: need(&lib, "fmi3FreeInstance", fmu)?,
                enter_initialization_mode: need(&lib, "fmi3EnterInitializationMode", fmu)?,
                exit_initialization_mode: need(&lib, "fmi3ExitInitializationMode", fmu)?,
                reset: need(&lib, "fmi3Reset", fmu)?,
                get_float64: need(&lib, "fmi3GetFloat64", fmu)?,
                set_float64: need(&lib, "fmi3SetFloat64", fmu)?,
                set_int32: need(&lib, "fmi3SetInt32", fmu)?,
                do_step: need(&lib, "fmi3DoStep", fmu)?,
                enter_event_mode: need(&lib, "fmi3EnterEventMode", fmu)?,
                update_discrete_states: need(&lib, "fmi3UpdateDiscreteStates", fmu)?,
                enter_continuous_time_mode: need(&lib, "fmi3EnterContinuousTimeMode", fmu)?,
                set_time: need(&lib, "fmi3SetTime", fmu)?,
                completed_integrator_step: need(&lib, "fmi3CompletedIntegratorStep", fmu)?,
                get_derivatives: need(&lib, "fmi3GetContinuousStateDerivatives", fmu)?,
                get_continuous_states: need(&lib, "fmi3GetContinuousStates", fmu)?,
                set_continuous_states: need(&lib, "fmi3SetContinuousStates", fmu)?,
            }
        };
        let mut resources = fmu.crate_dir.join("resources").display().to_string();
        resources.push(std::path::MAIN_SEPARATOR);
        Ok(Library3 {
            _lib: lib,
            api,
            token: CString::new(fmu.md.guid.clone()).map_err(|e| e.to_string())?,
            resources: CString::new(resources).map_err(|e| e.to_string())?,
        })
    }

    /// A new instance (`loggingOn` as given, messages recorded in its [`Log`]).
    pub fn instantiate(&self, interface: Interface, logging_on: bool) -> Instance<'_> {
        let log = Box::new(Log::default());
        let env: *mut c_void = (&*log as *const Log).cast_mut().cast();
        let name = c"conformance".as_ptr();
        let inst = match interface {
            Interface::ModelExchange => match self.api.instantiate_me {
                // SAFETY: valid strings; the log outlives the instance.
                Some(f) => unsafe {
                    f(
                        name,
                        self.token.as_ptr(),
                        self.resources.as_ptr(),
                        false,
                        logging_on,
                        env,
                        Some(record),
                    )
                },
                None => null_mut(),
            },
            // SAFETY: valid strings, no intermediate variables, the log
            // outlives the instance.
            Interface::CoSimulation => unsafe {
                (self.api.instantiate_cs)(
                    name,
                    self.token.as_ptr(),
                    self.resources.as_ptr(),
                    false,
                    logging_on,
                    false,
                    false,
                    null(),
                    0,
                    env,
                    Some(record),
                    null(),
                )
            },
        };
        Instance {
            lib: self,
            inst,
            interface,
            log,
        }
    }
}

/// The `logMessage` callback: appends to the instance's [`Log`].
unsafe extern "C" fn record(
    env: *mut c_void,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    let text = |p: *const c_char| {
        if p.is_null() {
            String::new()
        } else {
            // SAFETY: NUL-terminated strings valid for the call.
            unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
        }
    };
    // SAFETY: `env` is the instance's `Log`, alive while the instance is.
    if let Some(log) = unsafe { env.cast::<Log>().as_ref() } {
        log.borrow_mut()
            .push((status, text(category), text(message)));
    }
}

/// One `fmi3Instance`, freed when dropped.
pub struct Instance<'a> {
    lib: &'a Library3,
    inst: Inst,
    interface: Interface,
    log: Box<Log>,
}

impl Drop for Instance<'_> {
    fn drop(&mut self) {
        if !self.inst.is_null() {
            // SAFETY: a live instance, freed once.
            unsafe { (self.lib.api.free_instance)(self.inst) }
        }
    }
}

impl Importer for Instance<'_> {
    fn version(&self) -> &'static str {
        "3.0"
    }

    fn is_live(&self) -> bool {
        !self.inst.is_null()
    }

    fn enter_initialization(&self) -> i32 {
        // SAFETY: a live instance; scalars.
        unsafe { (self.lib.api.enter_initialization_mode)(self.inst, false, 0.0, 0.0, false, 0.0) }
    }

    fn exit_initialization(&self) -> i32 {
        // SAFETY: a live instance.
        let status = unsafe { (self.lib.api.exit_initialization_mode)(self.inst) };
        if status > crate::WARNING || self.interface == Interface::CoSimulation {
            return status;
        }
        status.max(self.leave_event_mode())
    }

    fn set_real(&self, vr: u32, value: f64) -> i32 {
        // SAFETY: one value reference and one value.
        unsafe { (self.lib.api.set_float64)(self.inst, &vr, 1, &value, 1) }
    }

    fn set_integer(&self, vr: u32, value: i32) -> i32 {
        // SAFETY: as set_real.
        unsafe { (self.lib.api.set_int32)(self.inst, &vr, 1, &value, 1) }
    }

    fn get_reals(&self, vrs: &[u32]) -> (i32, Vec<f64>) {
        let mut values = vec![f64::NAN; vrs.len()];
        // SAFETY: both arrays have `vrs.len()` elements.
        let status = unsafe {
            (self.lib.api.get_float64)(
                self.inst,
                vrs.as_ptr(),
                vrs.len(),
                values.as_mut_ptr(),
                values.len(),
            )
        };
        (status, values)
    }

    fn do_step(&self, t: f64, h: f64) -> i32 {
        let (mut event, mut terminate, mut early, mut last) = (false, false, false, 0.0);
        // SAFETY: every out-pointer is writable.
        unsafe {
            (self.lib.api.do_step)(
                self.inst,
                t,
                h,
                true,
                &mut event,
                &mut terminate,
                &mut early,
                &mut last,
            )
        }
    }

    fn enter_event_mode(&self) -> i32 {
        // SAFETY: a live instance.
        unsafe { (self.lib.api.enter_event_mode)(self.inst) }
    }

    fn leave_event_mode(&self) -> i32 {
        let (mut a, mut b, mut c, mut d, mut e, mut f) = (false, false, false, false, false, 0.0);
        // SAFETY: every out-pointer is writable.
        let update = unsafe {
            (self.lib.api.update_discrete_states)(
                self.inst, &mut a, &mut b, &mut c, &mut d, &mut e, &mut f,
            )
        };
        if update > crate::WARNING {
            return update;
        }
        // SAFETY: a live instance.
        update.max(unsafe { (self.lib.api.enter_continuous_time_mode)(self.inst) })
    }

    fn set_time(&self, t: f64) -> i32 {
        // SAFETY: a live instance; a scalar.
        unsafe { (self.lib.api.set_time)(self.inst, t) }
    }

    fn completed_integrator_step(&self) -> i32 {
        let (mut event, mut terminate) = (false, false);
        // SAFETY: both out-pointers are writable.
        unsafe {
            (self.lib.api.completed_integrator_step)(self.inst, true, &mut event, &mut terminate)
        }
    }

    fn derivatives(&self, n: usize) -> (i32, Vec<f64>) {
        let mut dx = vec![f64::NAN; n];
        // SAFETY: `dx` has `n` elements.
        let status = unsafe { (self.lib.api.get_derivatives)(self.inst, dx.as_mut_ptr(), n) };
        (status, dx)
    }

    fn continuous_states(&self, n: usize) -> (i32, Vec<f64>) {
        let mut x = vec![f64::NAN; n];
        // SAFETY: `x` has `n` elements.
        let status = unsafe { (self.lib.api.get_continuous_states)(self.inst, x.as_mut_ptr(), n) };
        (status, x)
    }

    fn set_continuous_states(&self, x: &[f64]) -> i32 {
        // SAFETY: `x` has `x.len()` elements.
        unsafe { (self.lib.api.set_continuous_states)(self.inst, x.as_ptr(), x.len()) }
    }

    fn reset(&self) -> i32 {
        // SAFETY: a live instance.
        unsafe { (self.lib.api.reset)(self.inst) }
    }

    fn log(&self) -> &Log {
        &self.log
    }
}

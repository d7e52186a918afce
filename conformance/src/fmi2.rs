//! An FMI 2.0 importer: the functions of `fmi2FunctionTypes.h` the suite
//! calls, declared with their C signatures, and an [`Instance`] that owns
//! one `fmi2Component`.

use crate::{Fmu, Importer, Interface, Log, ERROR};
use libloading::Library;
use std::ffi::{c_char, c_int, c_uint, c_void, CStr, CString};
use std::path::Path;

type Component = *mut c_void;

/// The logger. The standard's is variadic; our FMUs never pass variadic
/// arguments (every `%` of a message is doubled), so the fixed arguments are
/// all there is to read, which a non-variadic definition reads
/// ABI-compatibly on the 64-bit targets.
type LoggerFn =
    unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char);

/// `fmi2CallbackFunctions`.
#[repr(C)]
struct CallbackFunctions {
    logger: Option<LoggerFn>,
    allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    step_finished: Option<unsafe extern "C" fn(*mut c_void, c_int)>,
    component_environment: *mut c_void,
}

/// `fmi2EventInfo`.
#[repr(C)]
#[derive(Default)]
struct EventInfo {
    new_discrete_states_needed: c_int,
    terminate_simulation: c_int,
    nominals_changed: c_int,
    values_changed: c_int,
    next_event_time_defined: c_int,
    next_event_time: f64,
}

extern "C" {
    fn calloc(count: usize, size: usize) -> *mut c_void;
    fn free(ptr: *mut c_void);
}

type InstantiateFn = unsafe extern "C" fn(
    *const c_char,
    c_int,
    *const c_char,
    *const c_char,
    *const CallbackFunctions,
    c_int,
    c_int,
) -> Component;
type ComponentFn = unsafe extern "C" fn(Component) -> c_int;
type FreeFn = unsafe extern "C" fn(Component);
type SetupFn = unsafe extern "C" fn(Component, c_int, f64, f64, c_int, f64) -> c_int;
type GetRealFn = unsafe extern "C" fn(Component, *const c_uint, usize, *mut f64) -> c_int;
type SetRealFn = unsafe extern "C" fn(Component, *const c_uint, usize, *const f64) -> c_int;
type SetIntegerFn = unsafe extern "C" fn(Component, *const c_uint, usize, *const c_int) -> c_int;
type DoStepFn = unsafe extern "C" fn(Component, f64, f64, c_int) -> c_int;
type NewDiscreteStatesFn = unsafe extern "C" fn(Component, *mut EventInfo) -> c_int;
type SetTimeFn = unsafe extern "C" fn(Component, f64) -> c_int;
type CompletedFn = unsafe extern "C" fn(Component, c_int, *mut c_int, *mut c_int) -> c_int;
type ArrayFn = unsafe extern "C" fn(Component, *mut f64, usize) -> c_int;
type SetArrayFn = unsafe extern "C" fn(Component, *const f64, usize) -> c_int;

/// The functions the suite calls, resolved once per library.
struct Api {
    instantiate: InstantiateFn,
    free_instance: FreeFn,
    setup_experiment: SetupFn,
    enter_initialization_mode: ComponentFn,
    exit_initialization_mode: ComponentFn,
    reset: ComponentFn,
    get_real: GetRealFn,
    set_real: SetRealFn,
    set_integer: SetIntegerFn,
    do_step: Option<DoStepFn>,
    enter_event_mode: Option<ComponentFn>,
    new_discrete_states: Option<NewDiscreteStatesFn>,
    enter_continuous_time_mode: Option<ComponentFn>,
    set_time: Option<SetTimeFn>,
    completed_integrator_step: Option<CompletedFn>,
    get_derivatives: Option<ArrayFn>,
    get_continuous_states: Option<ArrayFn>,
    set_continuous_states: Option<SetArrayFn>,
}

/// A loaded FMI 2.0 library.
pub struct Library2 {
    // Keeps the library mapped while the function pointers are used.
    _lib: Library,
    api: Api,
    guid: CString,
    resources: CString,
}

/// Resolves `name` in `lib` as a `T`, if exported.
///
/// # Safety
/// `T` must be the symbol's true C signature.
unsafe fn symbol<T: Copy>(lib: &Library, name: &str) -> Option<T> {
    // SAFETY: by this function's contract `T` is the symbol's real type.
    unsafe { lib.get::<T>(name.as_bytes()) }.ok().map(|s| *s)
}

impl Library2 {
    /// Loads the FMI 2.0 API of `fmu`'s library.
    pub fn load(fmu: &Fmu) -> Result<Library2, String> {
        // SAFETY: the library is an FMU of this workspace: loading it runs no
        // initializer beyond the Rust runtime's.
        let lib = unsafe { Library::new(&fmu.library) }
            .map_err(|e| format!("cannot load {}: {e}", fmu.library.display()))?;
        let need = |name: &str| format!("{} does not export {name}", fmu.library.display());
        // SAFETY: each type is the function's signature in fmi2FunctionTypes.h.
        let api = unsafe {
            Api {
                instantiate: symbol(&lib, "fmi2Instantiate")
                    .ok_or_else(|| need("fmi2Instantiate"))?,
                free_instance: symbol(&lib, "fmi2FreeInstance")
                    .ok_or_else(|| need("fmi2FreeInstance"))?,
                setup_experiment: symbol(&lib, "fmi2SetupExperiment")
                    .ok_or_else(|| need("fmi2SetupExperiment"))?,
                enter_initialization_mode: symbol(&lib, "fmi2EnterInitializationMode")
                    .ok_or_else(|| need("fmi2EnterInitializationMode"))?,
                exit_initialization_mode: symbol(&lib, "fmi2ExitInitializationMode")
                    .ok_or_else(|| need("fmi2ExitInitializationMode"))?,
                reset: symbol(&lib, "fmi2Reset").ok_or_else(|| need("fmi2Reset"))?,
                get_real: symbol(&lib, "fmi2GetReal").ok_or_else(|| need("fmi2GetReal"))?,
                set_real: symbol(&lib, "fmi2SetReal").ok_or_else(|| need("fmi2SetReal"))?,
                set_integer: symbol(&lib, "fmi2SetInteger")
                    .ok_or_else(|| need("fmi2SetInteger"))?,
                do_step: symbol(&lib, "fmi2DoStep"),
                enter_event_mode: symbol(&lib, "fmi2EnterEventMode"),
                new_discrete_states: symbol(&lib, "fmi2NewDiscreteStates"),
                enter_continuous_time_mode: symbol(&lib, "fmi2EnterContinuousTimeMode"),
                set_time: symbol(&lib, "fmi2SetTime"),
                completed_integrator_step: symbol(&lib, "fmi2CompletedIntegratorStep"),
                get_derivatives: symbol(&lib, "fmi2GetDerivatives"),
                get_continuous_states: symbol(&lib, "fmi2GetContinuousStates"),
                set_continuous_states: symbol(&lib, "fmi2SetContinuousStates"),
            }
        };
        let resources = file_uri(&fmu.crate_dir.join("resources"));
        Ok(Library2 {
            _lib: lib,
            api,
            guid: CString::new(fmu.md.guid.clone()).map_err(|e| e.to_string())?,
            resources: CString::new(resources).map_err(|e| e.to_string())?,
        })
    }

    /// A new instance (`loggingOn` as given, the logger recording into the
    /// instance's [`Log`]).
    pub fn instantiate(&self, interface: Interface, logging_on: bool) -> Instance<'_> {
        let log = Box::new(Log::default());
        let callbacks = Box::new(CallbackFunctions {
            logger: Some(record),
            allocate_memory: Some(calloc),
            free_memory: Some(free),
            step_finished: None,
            component_environment: (&*log as *const Log).cast_mut().cast(),
        });
        let kind = match interface {
            Interface::ModelExchange => 0,
            Interface::CoSimulation => 1,
        };
        // SAFETY: every string is NUL-terminated and outlives the call; the
        // callbacks (and the log they write to) live as long as the instance.
        let c = unsafe {
            (self.api.instantiate)(
                c"conformance".as_ptr(),
                kind,
                self.guid.as_ptr(),
                self.resources.as_ptr(),
                &*callbacks,
                0,
                c_int::from(logging_on),
            )
        };
        Instance {
            lib: self,
            c,
            interface,
            log,
            _callbacks: callbacks,
        }
    }
}

/// `file://` URI of a directory (the form `fmi2Instantiate` takes).
pub fn file_uri(dir: &Path) -> String {
    format!("file://{}", dir.display())
}

/// The logger the instances are given: appends to the [`Log`] that is its
/// environment.
unsafe extern "C" fn record(
    env: *mut c_void,
    _instance: *const c_char,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    let text = |p: *const c_char| {
        if p.is_null() {
            String::new()
        } else {
            // SAFETY: the FMU passes NUL-terminated strings valid for the call.
            unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
        }
    };
    // SAFETY: `env` is the `Log` given at instantiation, alive while the
    // instance is.
    if let Some(log) = unsafe { env.cast::<Log>().as_ref() } {
        log.borrow_mut()
            .push((status, text(category), text(message).replace("%%", "%")));
    }
}

/// One `fmi2Component`, freed when dropped.
pub struct Instance<'a> {
    lib: &'a Library2,
    c: Component,
    interface: Interface,
    log: Box<Log>,
    _callbacks: Box<CallbackFunctions>,
}

impl Drop for Instance<'_> {
    fn drop(&mut self) {
        if !self.c.is_null() {
            // SAFETY: a live instance of this library, freed once.
            unsafe { (self.lib.api.free_instance)(self.c) }
        }
    }
}

impl Instance<'_> {
    fn optional(&self, f: Option<ComponentFn>) -> i32 {
        // SAFETY: a live instance and the function's true signature.
        f.map_or(ERROR, |f| unsafe { f(self.c) })
    }
}

impl Importer for Instance<'_> {
    fn version(&self) -> &'static str {
        "2.0"
    }

    fn is_live(&self) -> bool {
        !self.c.is_null()
    }

    fn enter_initialization(&self) -> i32 {
        // SAFETY: a live instance; scalar arguments.
        let a = unsafe { (self.lib.api.setup_experiment)(self.c, 0, 0.0, 0.0, 0, 0.0) };
        // SAFETY: as above.
        let b = unsafe { (self.lib.api.enter_initialization_mode)(self.c) };
        a.max(b)
    }

    fn exit_initialization(&self) -> i32 {
        // SAFETY: a live instance.
        let status = unsafe { (self.lib.api.exit_initialization_mode)(self.c) };
        if status > crate::WARNING || self.interface == Interface::CoSimulation {
            return status;
        }
        status.max(self.leave_event_mode())
    }

    fn set_real(&self, vr: u32, value: f64) -> i32 {
        // SAFETY: one value reference and one value, both valid for the call.
        unsafe { (self.lib.api.set_real)(self.c, &vr, 1, &value) }
    }

    fn set_integer(&self, vr: u32, value: i32) -> i32 {
        // SAFETY: as set_real.
        unsafe { (self.lib.api.set_integer)(self.c, &vr, 1, &value) }
    }

    fn get_reals(&self, vrs: &[u32]) -> (i32, Vec<f64>) {
        let mut values = vec![f64::NAN; vrs.len()];
        // SAFETY: both arrays have `vrs.len()` elements.
        let status = unsafe {
            (self.lib.api.get_real)(self.c, vrs.as_ptr(), vrs.len(), values.as_mut_ptr())
        };
        (status, values)
    }

    fn do_step(&self, t: f64, h: f64) -> i32 {
        // SAFETY: a live instance; scalar arguments.
        self.lib
            .api
            .do_step
            .map_or(ERROR, |f| unsafe { f(self.c, t, h, 1) })
    }

    fn enter_event_mode(&self) -> i32 {
        self.optional(self.lib.api.enter_event_mode)
    }

    fn leave_event_mode(&self) -> i32 {
        let Some(update) = self.lib.api.new_discrete_states else {
            return ERROR;
        };
        let mut info = EventInfo::default();
        // SAFETY: `info` is a writable fmi2EventInfo.
        let a = unsafe { update(self.c, &mut info) };
        if a > crate::WARNING {
            return a;
        }
        a.max(self.optional(self.lib.api.enter_continuous_time_mode))
    }

    fn set_time(&self, t: f64) -> i32 {
        // SAFETY: a live instance; a scalar.
        self.lib
            .api
            .set_time
            .map_or(ERROR, |f| unsafe { f(self.c, t) })
    }

    fn completed_integrator_step(&self) -> i32 {
        let (mut event, mut terminate) = (0, 0);
        // SAFETY: both out-pointers are writable.
        self.lib
            .api
            .completed_integrator_step
            .map_or(ERROR, |f| unsafe {
                f(self.c, 1, &mut event, &mut terminate)
            })
    }

    fn derivatives(&self, n: usize) -> (i32, Vec<f64>) {
        let mut dx = vec![f64::NAN; n];
        // SAFETY: `dx` has `n` elements.
        let status = self
            .lib
            .api
            .get_derivatives
            .map_or(ERROR, |f| unsafe { f(self.c, dx.as_mut_ptr(), n) });
        (status, dx)
    }

    fn continuous_states(&self, n: usize) -> (i32, Vec<f64>) {
        let mut x = vec![f64::NAN; n];
        // SAFETY: `x` has `n` elements.
        let status = self
            .lib
            .api
            .get_continuous_states
            .map_or(ERROR, |f| unsafe { f(self.c, x.as_mut_ptr(), n) });
        (status, x)
    }

    fn set_continuous_states(&self, x: &[f64]) -> i32 {
        // SAFETY: `x` has `x.len()` elements.
        self.lib
            .api
            .set_continuous_states
            .map_or(ERROR, |f| unsafe { f(self.c, x.as_ptr(), x.len()) })
    }

    fn reset(&self) -> i32 {
        // SAFETY: a live instance.
        unsafe { (self.lib.api.reset)(self.c) }
    }

    fn log(&self) -> &Log {
        &self.log
    }
}

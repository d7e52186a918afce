//! A minimal FMI 2.0 importer for the benchmarks over the test suite's
//! loader (`tests/loader`): the built shared library is loaded with
//! `libloading` and every function is called through the pointer resolved by
//! its C name, with the C signatures of `fmi2FunctionTypes.h`, as an importer
//! does.
//!
//! The library is `target/release/libamc_rov_iv.so` (next to the bench
//! executable's `deps/` folder) unless `AMC_ROV_SO` names another file.
#![allow(
    dead_code,
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    missing_docs
)]

#[path = "../../tests/loader/mod.rs"]
mod loader;

// Each bench binary uses a subset of what this shared module offers.
#[allow(unused_imports)]
pub use loader::{
    api, CallbackFunctions, Component, EventInfo, FmuState, ValueReference, CO_SIMULATION, FALSE,
    MODEL_EXCHANGE, OK, TRUE,
};
use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::sync::OnceLock;

extern "C" {
    fn calloc(count: usize, size: usize) -> *mut c_void;
    fn free(ptr: *mut c_void);
}

/// Prints what the FMU logs (only errors and warnings arrive: logging is off).
///
/// # Safety
/// The strings are NULL or NUL-terminated.
unsafe extern "C" fn print_log(
    _env: *mut c_void,
    instance: *const c_char,
    status: c_int,
    _category: *const c_char,
    message: *const c_char,
) {
    let text = |p: *const c_char| {
        if p.is_null() {
            "<NULL>".to_string()
        } else {
            // SAFETY: non-NULL and NUL-terminated by this function's contract.
            unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
        }
    };
    eprintln!("[{} status {status}] {}", text(instance), text(message));
}

/// The callbacks every instance gets (static: they outlive all instances).
pub fn callbacks() -> &'static CallbackFunctions {
    struct Shared(CallbackFunctions);
    // SAFETY: the struct holds only function pointers and a NULL
    // environment, and is never written.
    unsafe impl Sync for Shared {}
    static CALLBACKS: Shared = Shared(CallbackFunctions {
        logger: Some(print_log),
        allocate_memory: Some(calloc),
        free_memory: Some(free),
        step_finished: None,
        component_environment: std::ptr::null_mut(),
    });
    &CALLBACKS.0
}

/// The model's GUID.
pub fn guid() -> &'static CStr {
    static GUID: OnceLock<CString> = OnceLock::new();
    GUID.get_or_init(loader::guid)
}

/// The value reference of the variable `name` (Real or Integer).
pub fn vr(name: &str) -> ValueReference {
    loader::vr(name)
}

pub const OUTPUTS: [&str; 15] = [
    "x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r", "T1", "T2", "T3",
];
pub const INPUTS: [&str; 6] = ["u1", "u2", "u3", "current_n", "current_e", "current_d"];

pub fn vrs<const N: usize>(names: &[&str; N]) -> [ValueReference; N] {
    names.map(vr)
}

/// A `file:` URI of the (unused) resources directory, as importers pass it.
pub fn resource_uri() -> &'static CStr {
    static URI: OnceLock<CString> = OnceLock::new();
    URI.get_or_init(loader::resource_uri)
}

/// How an instance is set up before `fmi2ExitInitializationMode`.
#[derive(Clone, Debug, Default)]
pub struct Setup {
    /// `fmi2SetupExperiment` tolerance (toleranceDefined = true) if given.
    pub tolerance: Option<f64>,
    /// Real start values / parameters `(name, value)`.
    pub reals: Vec<(&'static str, f64)>,
    /// Integer parameters `(name, value)`.
    pub integers: Vec<(&'static str, i32)>,
}

/// An instance through its lifetime; freed on drop.
pub struct Slave {
    pub c: Component,
    pub time: f64,
}

impl Slave {
    /// `fmi2Instantiate` only.
    pub fn instantiate(name: &CStr) -> Component {
        let a = api();
        // SAFETY: valid NUL-terminated strings and callbacks that outlive
        // every instance (static).
        let c = unsafe {
            (a.instantiate)(
                name.as_ptr(),
                CO_SIMULATION,
                guid().as_ptr(),
                resource_uri().as_ptr(),
                callbacks(),
                FALSE,
                FALSE,
            )
        };
        assert!(!c.is_null(), "fmi2Instantiate returned NULL");
        c
    }

    /// Instantiate, set up, enter and exit initialization mode.
    pub fn new(name: &CStr, setup: &Setup) -> Slave {
        let a = api();
        let c = Slave::instantiate(name);
        // SAFETY: `c` is a live instance; the arrays hold one element each.
        unsafe {
            let (defined, tol) = match setup.tolerance {
                Some(t) => (TRUE, t),
                None => (FALSE, 0.0),
            };
            assert_eq!((a.setup_experiment)(c, defined, tol, 0.0, FALSE, 0.0), OK);
            assert_eq!((a.enter_initialization_mode)(c), OK);
            for &(name, value) in &setup.reals {
                let r = vr(name);
                assert_eq!((a.set_real)(c, &r, 1, &value), OK, "set {name}");
            }
            for &(name, value) in &setup.integers {
                let r = vr(name);
                assert_eq!((a.set_integer)(c, &r, 1, &value), OK, "set {name}");
            }
            assert_eq!((a.exit_initialization_mode)(c), OK);
        }
        Slave { c, time: 0.0 }
    }

    pub fn set_real(&self, vrs: &[ValueReference], values: &[f64]) {
        assert_eq!(vrs.len(), values.len());
        // SAFETY: both arrays hold vrs.len() elements; `c` is live.
        let s = unsafe { (api().set_real)(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr()) };
        assert_eq!(s, OK);
    }

    pub fn get_real(&self, vrs: &[ValueReference], values: &mut [f64]) {
        assert_eq!(vrs.len(), values.len());
        // SAFETY: both arrays hold vrs.len() elements; `c` is live.
        let s = unsafe { (api().get_real)(self.c, vrs.as_ptr(), vrs.len(), values.as_mut_ptr()) };
        assert_eq!(s, OK);
    }

    /// One `fmi2DoStep` from the current time.
    pub fn step(&mut self, dt: f64) {
        // SAFETY: `c` is a live, initialized instance.
        let s = unsafe { (api().do_step)(self.c, self.time, dt, TRUE) };
        assert_eq!(s, OK, "fmi2DoStep({}, {dt})", self.time);
        self.time += dt;
    }
}

impl Drop for Slave {
    fn drop(&mut self) {
        // SAFETY: `c` is a live instance, freed exactly once here.
        unsafe { (api().free_instance)(self.c) }
    }
}

/// Resident set size of this process [bytes], from `/proc/self/statm`.
pub fn rss_bytes() -> u64 {
    let statm = std::fs::read_to_string("/proc/self/statm").expect("/proc/self/statm");
    let pages: u64 = statm
        .split_whitespace()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .expect("resident pages in /proc/self/statm");
    pages * page_size()
}

fn page_size() -> u64 {
    extern "C" {
        fn sysconf(name: c_int) -> std::ffi::c_long;
    }
    const SC_PAGESIZE: c_int = 30; // Linux
                                   // SAFETY: sysconf has no preconditions.
    let size = unsafe { sysconf(SC_PAGESIZE) };
    u64::try_from(size).unwrap_or(4096)
}

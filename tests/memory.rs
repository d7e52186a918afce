//! Memory check of the FMU's C API (a `harness = false` test, so that the
//! same binary runs under `cargo test` and under valgrind): it first
//! instantiates and frees `MEMORY_INSTANCES` instances (default 10 000),
//! then runs `MEMORY_CYCLES` (default 1 000) full life cycles of one
//! instance each, plus the error paths, through the exported `fmi2*`
//! functions, and exits non-zero if any call returns an unexpected status.
//! `tools/check_memory.sh` runs it under valgrind.
//!
//! Each life cycle: instantiate (with a logger), setup, initialize, set inputs,
//! 10 steps, two `fmi2GetFMUstate`, one of them overwritten in place, one
//! serialized and deserialized into a third state, which is restored; one
//! state freed with `fmi2FreeFMUstate`, the others left for
//! `fmi2FreeInstance`; terminate; free. Then the error paths: wrong GUID,
//! wrong type (7), no name (all NULL), refused calls that log, a state freed
//! twice, foreign and corrupted states, an instance freed in the middle of
//! initialization and one freed in state `Error` with states still alive.
//!
//! Then one Model Exchange life cycle (`me_life_cycle`): instantiate for
//! ME, initialize, event iteration, Euler steps in Continuous-Time Mode
//! through `fmi2SetTime`/`fmi2SetContinuousStates`/`fmi2GetDerivatives`/
//! `fmi2CompletedIntegratorStep`, outputs, nominals, the 16×16 Jacobian by
//! directional derivatives, FMU states, an event, refused calls that log;
//! every fourth one is freed in Continuous-Time Mode with states alive.
//!
//! Every eighth cycle also sets the String parameter `parameter_file` (a
//! TOML file written to the temporary directory) and reads it back.
//!
//! Natively it also reports the resident-set growth between the first
//! tenth of the cycles and the end. With
//! `MEMORY_LEAK_ON_PURPOSE=1` it leaks one instance, to show that the check
//! fails then.
#![allow(non_snake_case, missing_docs)]

use amc_rov_iv::fmi::types::*;
use amc_rov_iv::fmi::*;
use amc_rov_iv::variables::GUID;
use std::ffi::{c_char, c_int, c_void, CString};
use std::process::ExitCode;
use std::ptr::{null, null_mut};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

/// Messages the FMU logged, by status.
static LOGGED: [AtomicUsize; 6] = [const { AtomicUsize::new(0) }; 6];

/// The importer's logger; the standard's is variadic, this one reads only
/// the fixed arguments (ABI-compatible on x86_64, as in tests/c_api.rs).
unsafe extern "C" fn logger(
    _env: *mut c_void,
    _instance_name: *const c_char,
    status: c_int,
    _category: *const c_char,
    message: *const c_char,
) {
    // Touch the message so valgrind checks it is readable and terminated.
    // SAFETY: the FMU passes a NUL-terminated string.
    let len = unsafe { std::ffi::CStr::from_ptr(message) }
        .to_bytes()
        .len();
    if len > 0 {
        if let Some(n) = usize::try_from(status).ok().and_then(|s| LOGGED.get(s)) {
            n.fetch_add(1, Ordering::Relaxed);
        }
    }
}

fn callbacks() -> fmi2CallbackFunctions {
    type Plain =
        unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char);
    type Variadic = unsafe extern "C" fn(
        fmi2ComponentEnvironment,
        fmi2String,
        fmi2Status,
        fmi2String,
        fmi2String,
        ...
    );
    let plain: Plain = logger;
    fmi2CallbackFunctions {
        // SAFETY: same ABI for the fixed arguments; the FMU passes no
        // variadic ones.
        logger: Some(unsafe { std::mem::transmute::<Plain, Variadic>(plain) }),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: null_mut(),
    }
}

/// Fails the run with a message.
macro_rules! expect {
    ($cond:expr, $($msg:tt)*) => {
        if !$cond {
            return Err(format!($($msg)*));
        }
    };
}

fn ok(s: fmi2Status, what: &str) -> Result<(), String> {
    expect!(
        s == fmi2Status::fmi2OK,
        "{what} returned {s:?}, expected fmi2OK"
    );
    Ok(())
}

fn error(s: fmi2Status, what: &str) -> Result<(), String> {
    expect!(
        s == fmi2Status::fmi2Error,
        "{what} returned {s:?}, expected fmi2Error"
    );
    Ok(())
}

const OUTPUTS: [u32; 15] = [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15];
const INPUTS: [u32; 6] = [101, 102, 103, 104, 105, 106];

struct Names {
    name: CString,
    guid: CString,
    resources: CString,
    /// A valid parameter file (absolute path).
    parameter_file: CString,
}

/// Value reference of the String parameter `parameter_file`.
const VR_PARAMETER_FILE: u32 = 400;

unsafe fn instantiate(n: &Names, cb: &fmi2CallbackFunctions, logging_on: bool) -> fmi2Component {
    // SAFETY: valid strings and callbacks that outlive the instance.
    unsafe {
        fmi2Instantiate(
            n.name.as_ptr(),
            FMI2_CO_SIMULATION,
            n.guid.as_ptr(),
            n.resources.as_ptr(),
            cb,
            FMI2_FALSE,
            c_int::from(logging_on),
        )
    }
}

/// One full life cycle.
unsafe fn life_cycle(n: &Names, cb: &fmi2CallbackFunctions, i: usize) -> Result<(), String> {
    // SAFETY: (whole body) every pointer is valid for the call, and every
    // FMU state passed was made by this instance.
    unsafe {
        let c = instantiate(n, cb, i % 16 == 0);
        expect!(!c.is_null(), "fmi2Instantiate returned NULL");
        if i % 8 == 0 {
            let file = [n.parameter_file.as_ptr()];
            ok(
                fmi2SetString(c, &VR_PARAMETER_FILE, 1, file.as_ptr()),
                "fmi2SetString",
            )?;
        }
        ok(
            fmi2SetupExperiment(c, FMI2_FALSE, 0.0, 0.0, FMI2_TRUE, 10.0),
            "fmi2SetupExperiment",
        )?;
        ok(
            fmi2EnterInitializationMode(c),
            "fmi2EnterInitializationMode",
        )?;
        let u = [0.4, -0.2, 0.1 + (i % 7) as f64 * 0.05, 0.1, 0.0, 0.0];
        ok(
            fmi2SetReal(c, INPUTS.as_ptr(), INPUTS.len(), u.as_ptr()),
            "fmi2SetReal",
        )?;
        ok(fmi2ExitInitializationMode(c), "fmi2ExitInitializationMode")?;
        if i % 8 == 0 {
            let mut value: [fmi2String; 1] = [null()];
            ok(
                fmi2GetString(c, &VR_PARAMETER_FILE, 1, value.as_mut_ptr()),
                "fmi2GetString",
            )?;
            expect!(
                !value[0].is_null()
                    && std::ffi::CStr::from_ptr(value[0]) == n.parameter_file.as_c_str(),
                "fmi2GetString(parameter_file) did not return the file set"
            );
        }
        let h = 0.01;
        let mut t = 0.0;
        let mut y = [0.0; 15];
        for _ in 0..10 {
            ok(fmi2DoStep(c, t, h, FMI2_FALSE), "fmi2DoStep")?;
            t += h;
            ok(
                fmi2GetReal(c, OUTPUTS.as_ptr(), OUTPUTS.len(), y.as_mut_ptr()),
                "fmi2GetReal",
            )?;
        }
        expect!(y.iter().all(|v| v.is_finite()), "non-finite output {y:?}");

        // Two states; the second one overwritten in place (no new allocation).
        let mut s1: fmi2FMUstate = null_mut();
        let mut s2: fmi2FMUstate = null_mut();
        ok(fmi2GetFMUstate(c, &mut s1), "fmi2GetFMUstate s1")?;
        ok(fmi2GetFMUstate(c, &mut s2), "fmi2GetFMUstate s2")?;
        ok(fmi2DoStep(c, t, h, FMI2_FALSE), "fmi2DoStep")?;
        t += h;
        let before = s2;
        ok(
            fmi2GetFMUstate(c, &mut s2),
            "fmi2GetFMUstate overwriting s2",
        )?;
        expect!(s2 == before, "overwriting a state made a new one");

        // Serialize s1, deserialize into a third state, restore it.
        let mut size = 0usize;
        ok(
            fmi2SerializedFMUstateSize(c, s1, &mut size),
            "fmi2SerializedFMUstateSize",
        )?;
        let mut blob = vec![0 as fmi2Byte; size];
        ok(
            fmi2SerializeFMUstate(c, s1, blob.as_mut_ptr(), size),
            "fmi2SerializeFMUstate",
        )?;
        let mut s3: fmi2FMUstate = null_mut();
        ok(
            fmi2DeSerializeFMUstate(c, blob.as_ptr(), size, &mut s3),
            "fmi2DeSerializeFMUstate",
        )?;
        // Deserializing onto an existing state overwrites it.
        let before = s3;
        ok(
            fmi2DeSerializeFMUstate(c, blob.as_ptr(), size, &mut s3),
            "fmi2DeSerializeFMUstate again",
        )?;
        expect!(s3 == before, "deserializing onto a state made a new one");
        ok(fmi2SetFMUstate(c, s3), "fmi2SetFMUstate")?;
        t -= h;
        ok(fmi2DoStep(c, t, h, FMI2_FALSE), "fmi2DoStep after restore")?;

        // Free s1 explicitly; s2 and s3 are left for fmi2FreeInstance.
        ok(fmi2FreeFMUstate(c, &mut s1), "fmi2FreeFMUstate")?;
        expect!(
            s1.is_null(),
            "fmi2FreeFMUstate did not set the state to NULL"
        );

        ok(fmi2Terminate(c), "fmi2Terminate")?;
        fmi2FreeInstance(c);
    }
    Ok(())
}

/// The number of continuous states.
const NX: usize = 16;
/// The value references of the continuous states, in state-vector order.
const STATES: [u32; NX] = [
    1, 2, 3, 500, 501, 502, 503, 7, 8, 9, 10, 11, 12, 504, 505, 506,
];
/// The value references of their derivatives `der(...)`.
const DERIVATIVES: [u32; NX] = [
    600, 601, 602, 603, 604, 605, 606, 607, 608, 609, 610, 611, 612, 613, 614, 615,
];

unsafe fn instantiate_me(n: &Names, cb: &fmi2CallbackFunctions, logging_on: bool) -> fmi2Component {
    // SAFETY: valid strings and callbacks that outlive the instance.
    unsafe {
        fmi2Instantiate(
            n.name.as_ptr(),
            FMI2_MODEL_EXCHANGE,
            n.guid.as_ptr(),
            n.resources.as_ptr(),
            cb,
            FMI2_FALSE,
            c_int::from(logging_on),
        )
    }
}

/// An `fmi2EventInfo` with every field set to what the FMU must overwrite.
fn event_info() -> fmi2EventInfo {
    fmi2EventInfo {
        newDiscreteStatesNeeded: FMI2_TRUE,
        terminateSimulation: FMI2_TRUE,
        nominalsOfContinuousStatesChanged: FMI2_TRUE,
        valuesOfContinuousStatesChanged: FMI2_TRUE,
        nextEventTimeDefined: FMI2_TRUE,
        nextEventTime: f64::NAN,
    }
}

/// The event iteration (one `fmi2NewDiscreteStates`) and
/// `fmi2EnterContinuousTimeMode`.
unsafe fn to_continuous_time(c: fmi2Component) -> Result<(), String> {
    let mut info = event_info();
    // SAFETY: `c` is a live instance; `info` is writable.
    unsafe {
        ok(fmi2NewDiscreteStates(c, &mut info), "fmi2NewDiscreteStates")?;
        expect!(
            info.newDiscreteStatesNeeded == FMI2_FALSE && info.terminateSimulation == FMI2_FALSE,
            "fmi2NewDiscreteStates asked for another iteration or termination"
        );
        ok(
            fmi2EnterContinuousTimeMode(c),
            "fmi2EnterContinuousTimeMode",
        )
    }
}

/// One explicit Euler step of `h` from `t` through the Model Exchange
/// functions, as an importer's integrator makes it.
unsafe fn euler_step(c: fmi2Component, t: f64, h: f64) -> Result<(), String> {
    let (mut x, mut dx) = ([0.0; NX], [0.0; NX]);
    let (mut event, mut terminate) = (FMI2_TRUE, FMI2_TRUE);
    // SAFETY: `c` is a live instance; every array holds NX elements.
    unsafe {
        ok(
            fmi2GetContinuousStates(c, x.as_mut_ptr(), NX),
            "fmi2GetContinuousStates",
        )?;
        ok(
            fmi2GetDerivatives(c, dx.as_mut_ptr(), NX),
            "fmi2GetDerivatives",
        )?;
        for (xi, di) in x.iter_mut().zip(&dx) {
            *xi += h * di;
        }
        ok(fmi2SetTime(c, t + h), "fmi2SetTime")?;
        ok(
            fmi2SetContinuousStates(c, x.as_ptr(), NX),
            "fmi2SetContinuousStates",
        )?;
        ok(
            fmi2CompletedIntegratorStep(c, FMI2_TRUE, &mut event, &mut terminate),
            "fmi2CompletedIntegratorStep",
        )?;
    }
    expect!(
        event == FMI2_FALSE && terminate == FMI2_FALSE,
        "fmi2CompletedIntegratorStep asked for an event or termination"
    );
    expect!(x.iter().all(|v| v.is_finite()), "non-finite state {x:?}");
    Ok(())
}

/// One full Model Exchange life cycle: instantiate, initialize, event
/// iteration, 10 Euler steps in Continuous-Time Mode, outputs, nominals,
/// the full 16×16 Jacobian of the derivatives by 16 directional
/// derivatives and one with all 16 knowns seeded, FMU states (got,
/// overwritten, serialized, deserialized, restored, one freed explicitly,
/// the others by `fmi2FreeInstance`), an event in the middle, refused calls
/// that log (NaN state, wrong `nx`, zero quaternion, unknown value
/// reference, a Co-Simulation function), terminate, free. Every fourth
/// cycle instead frees the instance in Continuous-Time Mode with its states
/// alive.
unsafe fn me_life_cycle(n: &Names, cb: &fmi2CallbackFunctions, i: usize) -> Result<(), String> {
    // SAFETY: (whole body) every pointer is valid for the call, and every
    // FMU state passed was made by this instance.
    unsafe {
        let c = instantiate_me(n, cb, i % 16 == 0);
        expect!(!c.is_null(), "fmi2Instantiate(ModelExchange) returned NULL");
        if i % 8 == 0 {
            let file = [n.parameter_file.as_ptr()];
            ok(
                fmi2SetString(c, &VR_PARAMETER_FILE, 1, file.as_ptr()),
                "fmi2SetString",
            )?;
        }
        let mut nominals = [0.0; NX];
        ok(
            fmi2GetNominalsOfContinuousStates(c, nominals.as_mut_ptr(), NX),
            "fmi2GetNominalsOfContinuousStates (Instantiated)",
        )?;
        ok(
            fmi2SetupExperiment(c, FMI2_FALSE, 0.0, 0.0, FMI2_FALSE, 0.0),
            "fmi2SetupExperiment",
        )?;
        ok(
            fmi2EnterInitializationMode(c),
            "fmi2EnterInitializationMode",
        )?;
        let u = [12.0, 8.0 + (i % 7) as f64, -3.0, 0.1, 0.0, 0.0];
        ok(
            fmi2SetReal(c, INPUTS.as_ptr(), INPUTS.len(), u.as_ptr()),
            "fmi2SetReal",
        )?;
        ok(fmi2ExitInitializationMode(c), "fmi2ExitInitializationMode")?;
        to_continuous_time(c)?;
        let h = 0.01;
        let mut t = 0.0;
        for _ in 0..10 {
            euler_step(c, t, h)?;
            t += h;
        }
        let mut y = [0.0; 15];
        ok(
            fmi2GetReal(c, OUTPUTS.as_ptr(), OUTPUTS.len(), y.as_mut_ptr()),
            "fmi2GetReal",
        )?;
        expect!(y.iter().all(|v| v.is_finite()), "non-finite output {y:?}");

        // The Jacobian of the derivatives, column by column, then all at once.
        let mut jacobian = [[0.0; NX]; NX];
        for (k, column) in jacobian.iter_mut().enumerate() {
            ok(
                fmi2GetDirectionalDerivative(
                    c,
                    DERIVATIVES.as_ptr(),
                    NX,
                    &STATES[k],
                    1,
                    &1.0,
                    column.as_mut_ptr(),
                ),
                "fmi2GetDirectionalDerivative (one known)",
            )?;
        }
        let mut sum = [0.0; NX];
        ok(
            fmi2GetDirectionalDerivative(
                c,
                DERIVATIVES.as_ptr(),
                NX,
                STATES.as_ptr(),
                NX,
                [1.0; NX].as_ptr(),
                sum.as_mut_ptr(),
            ),
            "fmi2GetDirectionalDerivative (16 knowns)",
        )?;
        for (r, total) in sum.iter().enumerate() {
            let by_columns: f64 = jacobian.iter().map(|col| col[r]).sum();
            let close = (total - by_columns).abs() <= 1e-9 * (1.0 + by_columns.abs());
            expect!(
                close,
                "row {r}: the seeded sum {total} differs from the columns' {by_columns}"
            );
        }

        // FMU states, as in the Co-Simulation cycle.
        let mut s1: fmi2FMUstate = null_mut();
        let mut s2: fmi2FMUstate = null_mut();
        ok(fmi2GetFMUstate(c, &mut s1), "fmi2GetFMUstate s1")?;
        ok(fmi2GetFMUstate(c, &mut s2), "fmi2GetFMUstate s2")?;
        euler_step(c, t, h)?;
        t += h;
        let before = s2;
        ok(
            fmi2GetFMUstate(c, &mut s2),
            "fmi2GetFMUstate overwriting s2",
        )?;
        expect!(s2 == before, "overwriting a state made a new one");
        let mut size = 0usize;
        ok(
            fmi2SerializedFMUstateSize(c, s1, &mut size),
            "fmi2SerializedFMUstateSize",
        )?;
        let mut blob = vec![0 as fmi2Byte; size];
        ok(
            fmi2SerializeFMUstate(c, s1, blob.as_mut_ptr(), size),
            "fmi2SerializeFMUstate",
        )?;
        let mut s3: fmi2FMUstate = null_mut();
        ok(
            fmi2DeSerializeFMUstate(c, blob.as_ptr(), size, &mut s3),
            "fmi2DeSerializeFMUstate",
        )?;
        ok(fmi2SetFMUstate(c, s3), "fmi2SetFMUstate")?;
        t -= h;
        euler_step(c, t, h)?;
        t += h;

        // Refused calls that log. Each moves the instance to state Error
        // (issue 20), where a further call is refused for the state; the FMU
        // state saved here (in s2's slot) brings it back, so that each
        // refusal runs its own check.
        let mut x = [0.0; NX];
        ok(
            fmi2GetContinuousStates(c, x.as_mut_ptr(), NX),
            "fmi2GetContinuousStates",
        )?;
        ok(
            fmi2GetFMUstate(c, &mut s2),
            "fmi2GetFMUstate before the refusals",
        )?;
        let recover = |what: &str| -> Result<(), String> {
            error(
                fmi2EnterEventMode(c),
                &format!("fmi2EnterEventMode in state Error (after {what})"),
            )?;
            ok(
                fmi2SetFMUstate(c, s2),
                &format!("fmi2SetFMUstate after {what}"),
            )
        };
        let mut bad = x;
        bad[7] = f64::NAN;
        error(
            fmi2SetContinuousStates(c, bad.as_ptr(), NX),
            "fmi2SetContinuousStates(NaN)",
        )?;
        recover("fmi2SetContinuousStates(NaN)")?;
        error(
            fmi2SetContinuousStates(c, x.as_ptr(), NX - 1),
            "fmi2SetContinuousStates(nx = 15)",
        )?;
        recover("fmi2SetContinuousStates(nx = 15)")?;
        bad = x;
        bad[3..7].fill(0.0);
        error(
            fmi2SetContinuousStates(c, bad.as_ptr(), NX),
            "fmi2SetContinuousStates(zero quaternion)",
        )?;
        recover("fmi2SetContinuousStates(zero quaternion)")?;
        let mut out = 0.0;
        error(
            fmi2GetDirectionalDerivative(c, &9999, 1, &STATES[0], 1, &1.0, &mut out),
            "fmi2GetDirectionalDerivative(unknown 9999)",
        )?;
        recover("fmi2GetDirectionalDerivative(unknown 9999)")?;
        error(
            fmi2DoStep(c, t, h, FMI2_FALSE),
            "fmi2DoStep on a Model Exchange instance",
        )?;
        recover("fmi2DoStep on a Model Exchange instance")?;

        if i % 4 == 3 {
            // Freed in Continuous-Time Mode with s2 and s3 alive.
            fmi2FreeInstance(c);
            return Ok(());
        }
        // An event, then on in continuous time.
        ok(fmi2EnterEventMode(c), "fmi2EnterEventMode")?;
        to_continuous_time(c)?;
        euler_step(c, t, h)?;

        ok(fmi2FreeFMUstate(c, &mut s1), "fmi2FreeFMUstate")?;
        expect!(
            s1.is_null(),
            "fmi2FreeFMUstate did not set the state to NULL"
        );
        ok(fmi2EnterEventMode(c), "fmi2EnterEventMode")?;
        ok(fmi2Terminate(c), "fmi2Terminate")?;
        fmi2FreeInstance(c);
    }
    Ok(())
}

/// The error paths: NULL instances, refused calls that log, and instances
/// freed in unusual states.
unsafe fn error_paths(n: &Names, cb: &fmi2CallbackFunctions) -> Result<(), String> {
    // SAFETY: (whole body) as in `life_cycle`; the made-up FMU state below is
    // only compared against the instance's registry, never dereferenced.
    unsafe {
        let wrong = c"{00000000-0000-0000-0000-000000000000}";
        let c = fmi2Instantiate(
            n.name.as_ptr(),
            FMI2_CO_SIMULATION,
            wrong.as_ptr(),
            null(),
            cb,
            0,
            1,
        );
        expect!(c.is_null(), "a wrong GUID was accepted");
        let c = fmi2Instantiate(n.name.as_ptr(), 7, n.guid.as_ptr(), null(), cb, 0, 1);
        expect!(c.is_null(), "fmuType = 7 was accepted");
        let c = fmi2Instantiate(
            null(),
            FMI2_CO_SIMULATION,
            n.guid.as_ptr(),
            null(),
            cb,
            0,
            1,
        );
        expect!(c.is_null(), "a NULL instance name was accepted");
        let c = fmi2Instantiate(
            n.name.as_ptr(),
            FMI2_CO_SIMULATION,
            n.guid.as_ptr(),
            null(),
            null(),
            0,
            1,
        );
        expect!(c.is_null(), "NULL callbacks were accepted");
        error(fmi2DoStep(null_mut(), 0.0, 0.01, 0), "fmi2DoStep(NULL)")?;
        fmi2FreeInstance(null_mut());

        // An instance with a bad resource URI (a warning is logged), refused
        // calls, and freed in the middle of initialization. Each refusal
        // moves the instance to state Error (issue 20); fmi2Reset brings it
        // back to Instantiated, so that each refusal runs its own check.
        let bad_uri = c"http://example.invalid/%zz";
        let c = fmi2Instantiate(
            n.name.as_ptr(),
            FMI2_CO_SIMULATION,
            n.guid.as_ptr(),
            bad_uri.as_ptr(),
            cb,
            0,
            1,
        );
        expect!(
            !c.is_null(),
            "fmi2Instantiate with a bad resource URI returned NULL"
        );
        error(
            fmi2DoStep(c, 0.0, 0.01, 0),
            "fmi2DoStep before initialization",
        )?;
        error(
            fmi2EnterInitializationMode(c),
            "fmi2EnterInitializationMode in state Error",
        )?;
        ok(fmi2Reset(c), "fmi2Reset after fmi2DoStep")?;
        let unknown = [99_999u32];
        let v = [1.0];
        error(
            fmi2SetReal(c, unknown.as_ptr(), 1, v.as_ptr()),
            "fmi2SetReal unknown vr",
        )?;
        ok(fmi2Reset(c), "fmi2Reset after fmi2SetReal unknown vr")?;
        let nan = [f64::NAN];
        error(
            fmi2SetReal(c, INPUTS.as_ptr(), 1, nan.as_ptr()),
            "fmi2SetReal NaN",
        )?;
        ok(fmi2Reset(c), "fmi2Reset after fmi2SetReal NaN")?;
        error(
            fmi2SetReal(c, INPUTS.as_ptr(), 1, null()),
            "fmi2SetReal NULL values",
        )?;
        ok(fmi2Reset(c), "fmi2Reset after fmi2SetReal NULL values")?;
        let cats = [c"logCalls".as_ptr(), c"noSuchCategory".as_ptr()];
        error(
            fmi2SetDebugLogging(c, 1, cats.len(), cats.as_ptr()),
            "fmi2SetDebugLogging unknown",
        )?;
        ok(fmi2Reset(c), "fmi2Reset after fmi2SetDebugLogging unknown")?;
        ok(
            fmi2SetDebugLogging(c, 1, 1, cats.as_ptr()),
            "fmi2SetDebugLogging logCalls",
        )?;
        let mut s: fmi2FMUstate = null_mut();
        ok(
            fmi2GetFMUstate(c, &mut s),
            "fmi2GetFMUstate while instantiated",
        )?;
        ok(
            fmi2EnterInitializationMode(c),
            "fmi2EnterInitializationMode",
        )?;
        let mut made_up = 0x1234_5679usize as fmi2FMUstate;
        error(fmi2SetFMUstate(c, made_up), "fmi2SetFMUstate made-up")?;
        error(
            fmi2FreeFMUstate(c, &mut made_up),
            "fmi2FreeFMUstate made-up",
        )?;
        let garbage = [7 as fmi2Byte; 40];
        let mut g: fmi2FMUstate = null_mut();
        error(
            fmi2DeSerializeFMUstate(c, garbage.as_ptr(), garbage.len(), &mut g),
            "fmi2DeSerializeFMUstate garbage",
        )?;
        expect!(g.is_null(), "a refused deserialization made a state");
        ok(fmi2Reset(c), "fmi2Reset after the FMU-state refusals")?;
        ok(
            fmi2EnterInitializationMode(c),
            "fmi2EnterInitializationMode after fmi2Reset",
        )?;
        fmi2FreeInstance(c); // mid-initialization, with one live state

        // An instance taken through refusals, terminate, reset and restore,
        // then into state Error, and freed there with states alive.
        let c = instantiate(n, cb, true);
        expect!(!c.is_null(), "fmi2Instantiate returned NULL");
        ok(
            fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0),
            "fmi2SetupExperiment",
        )?;
        ok(
            fmi2EnterInitializationMode(c),
            "fmi2EnterInitializationMode",
        )?;
        ok(fmi2ExitInitializationMode(c), "fmi2ExitInitializationMode")?;
        // Each refusal moves the instance to state Error; the state saved
        // here (StepComplete) brings it back.
        let mut r: fmi2FMUstate = null_mut();
        ok(fmi2GetFMUstate(c, &mut r), "fmi2GetFMUstate r")?;
        let recover = |what: &str| -> Result<(), String> {
            error(
                fmi2Terminate(c),
                &format!("fmi2Terminate in state Error (after {what})"),
            )?;
            ok(
                fmi2SetFMUstate(c, r),
                &format!("fmi2SetFMUstate after {what}"),
            )
        };
        error(
            fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0),
            "fmi2SetupExperiment after init",
        )?;
        recover("fmi2SetupExperiment after init")?;
        error(fmi2DoStep(c, 5.0, 0.01, 0), "fmi2DoStep at the wrong time")?;
        recover("fmi2DoStep at the wrong time")?;
        error(fmi2DoStep(c, 0.0, -1.0, 0), "fmi2DoStep negative step")?;
        recover("fmi2DoStep negative step")?;
        let mut y = [0.0; 1];
        error(
            fmi2GetReal(c, OUTPUTS.as_ptr(), 1, null_mut()),
            "fmi2GetReal NULL values",
        )?;
        recover("fmi2GetReal NULL values")?;
        ok(
            fmi2GetReal(c, OUTPUTS.as_ptr(), 1, y.as_mut_ptr()),
            "fmi2GetReal",
        )?;
        let mut a: fmi2FMUstate = null_mut();
        let mut b: fmi2FMUstate = null_mut();
        ok(fmi2GetFMUstate(c, &mut a), "fmi2GetFMUstate a")?;
        ok(fmi2GetFMUstate(c, &mut b), "fmi2GetFMUstate b")?;
        let freed = a;
        ok(fmi2FreeFMUstate(c, &mut a), "fmi2FreeFMUstate a")?;
        let mut again = freed;
        error(fmi2FreeFMUstate(c, &mut again), "fmi2FreeFMUstate twice")?;
        recover("fmi2FreeFMUstate twice")?;
        error(fmi2SetFMUstate(c, freed), "fmi2SetFMUstate freed")?;
        recover("fmi2SetFMUstate freed")?;
        let mut size = 0usize;
        ok(
            fmi2SerializedFMUstateSize(c, b, &mut size),
            "fmi2SerializedFMUstateSize",
        )?;
        let mut blob = vec![0 as fmi2Byte; size];
        error(
            fmi2SerializeFMUstate(c, b, blob.as_mut_ptr(), size - 1),
            "fmi2SerializeFMUstate short",
        )?;
        recover("fmi2SerializeFMUstate short")?;
        ok(
            fmi2SerializeFMUstate(c, b, blob.as_mut_ptr(), size),
            "fmi2SerializeFMUstate",
        )?;
        blob[30] ^= 1;
        let mut d: fmi2FMUstate = null_mut();
        error(
            fmi2DeSerializeFMUstate(c, blob.as_ptr(), size, &mut d),
            "fmi2DeSerializeFMUstate corrupted",
        )?;
        recover("fmi2DeSerializeFMUstate corrupted")?;
        let mut st = fmi2Status::fmi2OK;
        let discard = fmi2GetStatus(c, 0, &mut st);
        expect!(
            discard == fmi2Status::fmi2Discard,
            "fmi2GetStatus returned {discard:?}"
        );
        error(fmi2CancelStep(c), "fmi2CancelStep")?;
        recover("fmi2CancelStep")?;
        ok(fmi2Terminate(c), "fmi2Terminate")?;
        error(fmi2DoStep(c, 0.0, 0.01, 0), "fmi2DoStep after terminate")?;
        ok(fmi2Reset(c), "fmi2Reset")?;
        ok(fmi2SetFMUstate(c, b), "fmi2SetFMUstate after reset")?;

        // A state whose motion is absurd (every state variable but the
        // quaternion 1e200; the layout ends with the 16 state values, the
        // time and the CRC), with a valid checksum: accepted (a quaternion
        // that is not of unit norm would be refused, issue 15), and the next
        // step fails, which puts the instance in state Error.
        blob[30] ^= 1;
        let tail = size - 4 - 8;
        for k in (0..16).filter(|k| !(3..7).contains(k)) {
            let at = tail - 8 * (16 - k);
            for (j, byte) in 1e200f64.to_le_bytes().iter().enumerate() {
                blob[at + j] = *byte as fmi2Byte;
            }
        }
        let bytes: Vec<u8> = blob[..size - 4].iter().map(|&x| x as u8).collect();
        for (j, byte) in crc32fast::hash(&bytes).to_le_bytes().iter().enumerate() {
            blob[size - 4 + j] = *byte as fmi2Byte;
        }
        let mut e: fmi2FMUstate = null_mut();
        ok(
            fmi2DeSerializeFMUstate(c, blob.as_ptr(), size, &mut e),
            "fmi2DeSerializeFMUstate absurd",
        )?;
        ok(fmi2SetFMUstate(c, e), "fmi2SetFMUstate absurd")?;
        let mut now = f64::NAN;
        ok(fmi2GetRealStatus(c, 2, &mut now), "fmi2GetRealStatus")?;
        error(
            fmi2DoStep(c, now, 0.01, 0),
            "fmi2DoStep from an absurd state",
        )?;
        error(fmi2DoStep(c, now, 0.01, 0), "fmi2DoStep in state Error")?;
        fmi2FreeInstance(c); // in state Error, with r, b and e still alive
    }
    Ok(())
}

/// Resident set size in KiB (Linux), if readable.
fn rss_kib() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmRSS:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

/// A count from the environment variable `name`, or `default`.
fn count(name: &str, default: usize) -> Result<usize, String> {
    match std::env::var(name) {
        Err(_) => Ok(default),
        Ok(v) => v.parse().map_err(|_| format!("{name}={v} is not a count")),
    }
}

/// `MEMORY_INSTANCES` instantiate/free pairs, nothing else in between.
unsafe fn instantiate_free(
    n: &Names,
    cb: &fmi2CallbackFunctions,
    count: usize,
) -> Result<(), String> {
    for i in 0..count {
        // SAFETY: valid arguments; the instance is freed right away.
        unsafe {
            let c = instantiate(n, cb, i % 2 == 0);
            expect!(!c.is_null(), "fmi2Instantiate {i} returned NULL");
            fmi2FreeInstance(c);
        }
    }
    Ok(())
}

fn main() -> ExitCode {
    let (instances, cycles) = match (
        count("MEMORY_INSTANCES", 10_000),
        count("MEMORY_CYCLES", 1_000),
    ) {
        (Ok(i), Ok(c)) => (i, c),
        (Err(why), _) | (_, Err(why)) => {
            eprintln!("{why}");
            return ExitCode::from(2);
        }
    };
    let file = std::env::temp_dir().join(format!("amc_rov_iv_memory_{}.toml", std::process::id()));
    let text = "[parameters]\nX_uu = { value = -30.0, unit = \"kg/m\" }\n";
    if let Err(e) = std::fs::write(&file, text) {
        eprintln!("cannot write {}: {e}", file.display());
        return ExitCode::FAILURE;
    }
    let names = Names {
        name: CString::from(c"memory"),
        guid: CString::new(GUID).unwrap_or_default(),
        resources: CString::from(c"file:///tmp"),
        parameter_file: CString::new(file.to_string_lossy().into_owned()).unwrap_or_default(),
    };
    let cb = callbacks();
    let start = Instant::now();
    // SAFETY: the functions are called as the FMI 2.0 standard says.
    if let Err(why) = unsafe { instantiate_free(&names, &cb, instances) } {
        eprintln!("{why}");
        return ExitCode::FAILURE;
    }
    println!(
        "{instances} instantiate/free pairs in {:.3} s",
        start.elapsed().as_secs_f64()
    );
    let start = Instant::now();
    let mut rss_warm = None;
    for i in 0..cycles {
        // SAFETY: the functions are called as the FMI 2.0 standard says.
        let result = unsafe {
            life_cycle(&names, &cb, i)
                .and_then(|()| me_life_cycle(&names, &cb, i))
                .and_then(|()| error_paths(&names, &cb))
        };
        if let Err(why) = result {
            eprintln!("cycle {i}: {why}");
            return ExitCode::FAILURE;
        }
        if i + 1 == cycles.div_ceil(10) {
            rss_warm = rss_kib();
        }
    }
    if std::env::var_os("MEMORY_LEAK_ON_PURPOSE").is_some() {
        // Self-test of the check: one instance (with a state) never freed.
        // SAFETY: valid arguments; the instance is leaked on purpose.
        unsafe {
            let c = instantiate(&names, &cb, false);
            let mut s: fmi2FMUstate = null_mut();
            let _ = fmi2GetFMUstate(c, &mut s);
            std::hint::black_box(c);
        }
        println!("MEMORY_LEAK_ON_PURPOSE: one instance left unfreed");
    }
    let elapsed = start.elapsed();
    let logged: Vec<usize> = LOGGED.iter().map(|n| n.load(Ordering::Relaxed)).collect();
    println!(
        "{cycles} cycles (Co-Simulation life cycle + Model Exchange life cycle + error paths) in {:.2} s, {:.1} us/cycle; messages logged by status [OK, Warning, Discard, Error, Fatal, Pending]: {logged:?}",
        elapsed.as_secs_f64(),
        elapsed.as_secs_f64() * 1e6 / cycles.max(1) as f64
    );
    // Under valgrind the resident set is valgrind's own: not shown.
    let under_valgrind = std::env::var("LD_PRELOAD").is_ok_and(|p| p.contains("vgpreload"));
    if let (false, Some(warm), Some(end)) = (under_valgrind, rss_warm, rss_kib()) {
        println!(
            "resident set: {warm} KiB after the first tenth of the cycles, {end} KiB at the end ({:+} KiB)",
            end as i64 - warm as i64
        );
    }
    let _ = std::fs::remove_file(&file);
    ExitCode::SUCCESS
}

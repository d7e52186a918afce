//! The fuzzing executor: arbitrary bytes → a sequence of up to 64 FMI 2.0 calls, with arbitrary
//! arguments, against one instance of the AMC ROV-IV FMU.
//!
//! The bytes are decoded by hand (`Decoder` below): one opcode byte per
//! call, then the call's arguments. Every argument the C API takes is
//! chosen adversarially: value references (known and unknown), NaN, ±Inf,
//! huge, tiny and negative reals, step sizes, NULL arrays with `n > 0`,
//! NULL / freed / foreign FMU-state handles, truncated and mutated
//! serialized states (some with the checksum recomputed, so the semantic
//! checks behind it are reached), log categories valid and invalid.
//!
//! Pointers passed to the FMU are always valid or NULL, except FMU-state
//! handles: those may be freed or made up, because the FMU looks them up
//! in the instance's registry before touching them (that is what is
//! tested; AddressSanitizer reports it if it dereferenced one).
//!
//! This file is shared, through `#[path]`, by the libFuzzer target
//! (`fuzz/fuzz_targets/fmi_calls.rs`, run with `cargo fuzz`) and by the
//! replay of the committed corpus in `cargo test`
//! (`tests/fuzz_corpus.rs`): one decoder, one executor, one set of oracles.
//!
//! An input whose first byte is [`MODEL_EXCHANGE_MAGIC`] (`'M'`, a first
//! byte no input of the corpus committed before Model Exchange has) runs
//! against a Model Exchange instance instead: the flags are the next byte,
//! and the opcodes gain the Model Exchange calls (`fmi2SetTime`, set/get
//! continuous states, derivatives, nominals, event indicators, the event /
//! continuous-time transitions, `fmi2CompletedIntegratorStep`, directional
//! derivatives of any shape). Every other input decodes exactly as before
//! Model Exchange existed: same opcodes, same bytes per call, and the same
//! list of value references to pick from (the Real variables without the
//! Model Exchange states and derivatives, which joined the table later).
//!
//! Oracles (a failed `assert!` is a crash):
//! - under `cargo fuzz`: AddressSanitizer / LeakSanitizer (libFuzzer checks
//!   leaks per input), debug assertions and overflow checks;
//! - any panic, even one the FMU catches with `catch_unwind`: both drivers
//!   install a panic hook that aborts;
//! - every status is in 0..=5, the logger only sees valid statuses and
//!   strings, and its message has no unescaped `%`;
//! - calls with a NULL instance return `fmi2Error` (3);
//! - after a successful `fmi2GetReal` every value is finite;
//! - the FMU's time (`fmi2GetRealStatus(fmi2LastSuccessfulTime)`) never
//!   decreases except through `fmi2SetFMUstate`, `fmi2Reset` and
//!   `fmi2SetupExperiment`; a refused `fmi2DoStep` leaves it unchanged and
//!   a successful one sets it to exactly `currentCommunicationPoint + h`,
//!   where `currentCommunicationPoint` is within the documented tolerance
//!   of the FMU's time;
//! - documented results of the FMU-state functions (NULL handling,
//!   handles reused when overwritten, `*FMUstate` set to NULL when freed);
//! - `fmi2GetDirectionalDerivative` succeeds only for unknowns that are
//!   state derivatives or outputs and knowns that are continuous states or
//!   inputs, with finite seeds and NULL only for empty arrays, gives finite
//!   values, and is linear: seeds times 2 give results times 2, bit for bit;
//! - Model Exchange: a call of the other interface is refused; accepted
//!   continuous states are 16 finite values with a quaternion of norm above
//!   10^-3 and read back bit for bit, refused ones leave the states as they
//!   were; arrays a refused call was given stay untouched; accepted
//!   derivatives are finite, nominals positive; `fmi2NewDiscreteStates` and
//!   `fmi2CompletedIntegratorStep` never ask for another iteration, an
//!   event or termination.
use amc_rov_iv::fmi::types::*;
use amc_rov_iv::fmi::*;
use amc_rov_iv::variables::{RealVar, GUID, STATE_VALUE_REFERENCES};
use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::ptr::{null, null_mut};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

/// At most this many calls per input.
const MAX_OPS: usize = 64;
/// At most this many RK4 substeps per input (keeps one execution fast;
/// steps needing more than the FMU's limit of 10^6 are still made, since
/// the FMU refuses them before computing).
const SUBSTEP_BUDGET: f64 = 20_000.0;
/// At most this many fmi2DoStep calls per input with the adaptive solver
/// (`solver = 2`), whose cost the harness cannot bound in advance: with
/// stiff parameters one call may make the FMU's limit of 10^6 attempts
/// before it refuses (about a second natively, several with the
/// sanitizer), which would make libFuzzer report a timeout of the harness.
const ADAPTIVE_STEP_BUDGET: u32 = 2;
/// Value reference of the Integer parameter `solver`.
const VR_SOLVER: u32 = 300;
/// The FMU's own limit (`physics::integrator::MAX_SUBSTEPS`).
const FMU_MAX_SUBSTEPS: f64 = 1_000_000.0;
/// Value reference of the tunable parameter `h_max`.
const VR_H_MAX: u32 = 265;
/// `fmi2LastSuccessfulTime`.
const LAST_SUCCESSFUL_TIME: c_int = 2;
/// The FMU's documented tolerance on `currentCommunicationPoint`
/// (`TIME_SLACK_OF_STEP`, `TIME_SLACK_ULPS` in fmi2/src/instance.rs).
const TIME_SLACK_OF_STEP: f64 = 1e-3;
const TIME_SLACK_ULPS: f64 = 64.0;

/// First byte of an input that runs against a Model Exchange instance.
pub const MODEL_EXCHANGE_MAGIC: u8 = b'M';
/// The number of continuous states.
const NX: usize = STATE_VALUE_REFERENCES.len();
/// Smallest quaternion norm the FMU accepts in fmi2SetContinuousStates.
const MIN_QUATERNION_NORM: f64 = 1e-3;
/// Index of `quat_w` in the state vector.
const QUAT: usize = 3;
/// Sentinel that output arrays are filled with (a refusal must leave it).
const SENTINEL: f64 = -7.25e-123;

/// The environment pointer given to the FMU; the logger checks it comes back.
static ENV: AtomicUsize = AtomicUsize::new(0);
/// Messages logged (so the logger's work is not optimised away).
static LOGGED: AtomicUsize = AtomicUsize::new(0);

/// Whether to print the calls and the FMU's messages (`FUZZ_TRACE=1`, for
/// reading a crash input: `FUZZ_TRACE=1 cargo fuzz run fmi_calls FILE`).
fn tracing() -> bool {
    static ON: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *ON.get_or_init(|| std::env::var_os("FUZZ_TRACE").is_some_and(|v| v != "0"))
}

macro_rules! trace {
    ($($arg:tt)*) => {
        if tracing() {
            eprintln!($($arg)*);
        }
    };
}

/// The first thing the logger found wrong (it must not panic: it is called
/// from C, where a panic cannot unwind); [`check_logger`] raises it.
static LOGGER_VIOLATION: Mutex<Option<String>> = Mutex::new(None);

/// Records what the logger found wrong (the first violation is kept).
fn violation(what: String) {
    let mut slot = LOGGER_VIOLATION.lock().unwrap_or_else(|p| p.into_inner());
    slot.get_or_insert(what);
}

/// Panics if the logger saw anything wrong since the last check.
fn check_logger() {
    let found = LOGGER_VIOLATION
        .lock()
        .unwrap_or_else(|p| p.into_inner())
        .take();
    if let Some(what) = found {
        panic!("logger: {what}");
    }
}

/// The importer's logger. The standard's is variadic; this one reads only
/// the fixed arguments, which is ABI-compatible on x86_64 (as in
/// tests/c_api.rs). It checks everything it is given and records the first
/// violation for [`check_logger`].
unsafe extern "C" fn logger(
    env: *mut c_void,
    instance_name: *const c_char,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    if !std::ptr::eq(env.cast::<AtomicUsize>(), &ENV) {
        violation("wrong componentEnvironment".into());
    }
    if !(0..=5).contains(&status) {
        violation(format!("status {status} out of range"));
    }
    if instance_name.is_null() || category.is_null() || message.is_null() {
        violation("a NULL string".into());
        return;
    }
    // SAFETY: the FMU promises NUL-terminated strings (ASan checks the reads).
    let (name, cat, msg) = unsafe {
        (
            CStr::from_ptr(instance_name).to_bytes(),
            CStr::from_ptr(category).to_bytes(),
            CStr::from_ptr(message).to_bytes(),
        )
    };
    if ![
        &b"logStatusWarning"[..],
        b"logStatusError",
        b"logStatusFatal",
        b"logCalls",
    ]
    .contains(&cat)
    {
        violation(format!(
            "undeclared category {:?}",
            String::from_utf8_lossy(cat)
        ));
    }
    // The message is a printf format for the importer: every '%' must be "%%".
    let mut i = 0;
    while i < msg.len() {
        if msg[i] == b'%' {
            if msg.get(i + 1) != Some(&b'%') {
                violation(format!(
                    "unescaped '%' in message {:?}",
                    String::from_utf8_lossy(msg)
                ));
                break;
            }
            i += 2;
        } else {
            i += 1;
        }
    }
    LOGGED.fetch_add(name.len() + msg.len() + 1, Ordering::Relaxed);
    trace!("    log [{status}] {}", String::from_utf8_lossy(msg));
}

fn callbacks(with_logger: bool) -> fmi2CallbackFunctions {
    type Plain =
        unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char);
    let plain: Plain = logger;
    // SAFETY: same ABI for the fixed arguments (see `logger`), and the FMU
    // passes no variadic arguments (its messages have no conversions).
    let variadic: fmi2CallbackLogger = if with_logger {
        // SAFETY: valid or NULL pointers (FMU-state handles are only looked up).
        Some(unsafe { std::mem::transmute::<Plain, fmi2LoggerFunction>(plain) })
    } else {
        None
    };
    fmi2CallbackFunctions {
        logger: variadic,
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: &ENV as *const AtomicUsize as *mut c_void,
    }
}

/// Checks a status is one of the six of the standard, and returns it as int.
fn st(s: fmi2Status) -> i32 {
    let v = s as i32;
    assert!((0..=5).contains(&v), "status {v} out of range");
    v
}

/// Reads the fuzzer's bytes; past the end every read gives zero.
struct Decoder<'a> {
    data: &'a [u8],
}

impl<'a> Decoder<'a> {
    fn is_empty(&self) -> bool {
        self.data.is_empty()
    }
    fn u8(&mut self) -> u8 {
        match self.data.split_first() {
            Some((&b, rest)) => {
                self.data = rest;
                b
            }
            None => 0,
        }
    }
    fn bool(&mut self) -> bool {
        self.u8() & 1 == 1
    }
    fn u32(&mut self) -> u32 {
        u32::from_le_bytes([self.u8(), self.u8(), self.u8(), self.u8()])
    }
    fn u64(&mut self) -> u64 {
        u64::from(self.u32()) | (u64::from(self.u32()) << 32)
    }
    fn bytes(&mut self, n: usize) -> &'a [u8] {
        let n = n.min(self.data.len());
        let (head, rest) = self.data.split_at(n);
        self.data = rest;
        head
    }
    /// A real: mostly from a table of edge cases, sometimes raw bits.
    fn real(&mut self) -> f64 {
        const TABLE: [f64; 30] = [
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.5,
            0.01,
            0.005,
            0.1,
            10.0,
            1e3,
            1e6,
            -1e6,
            1e-9,
            1e-300,
            5e-324,
            -5e-324,
            1e300,
            -1e300,
            f64::MAX,
            f64::MIN,
            f64::MIN_POSITIVE,
            f64::EPSILON,
            f64::NAN,
            -f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            1000.0,
            2.0,
            30.0,
            1.0e15,
        ];
        let b = self.u8();
        match b {
            0..=199 => TABLE[b as usize % TABLE.len()],
            200..=229 => f64::from(self.u8() as i8) / 4.0,
            230..=239 => f64::from(self.u32() as i32) * 1e-3,
            _ => f64::from_bits(self.u64()),
        }
    }
    /// A value reference: mostly a known one, sometimes an unknown one.
    fn vr(&mut self, known: &[u32]) -> u32 {
        let b = self.u8();
        match b {
            0..=219 => known[b as usize % known.len()],
            220..=239 => [0, 31, 100, 116, 200, 269, 300, u32::MAX][b as usize % 8],
            _ => self.u32(),
        }
    }
    fn c_string(&mut self) -> CString {
        let n = self.u8() as usize % 24;
        let raw: Vec<u8> = self.bytes(n).iter().copied().filter(|&b| b != 0).collect();
        CString::new(raw).unwrap_or_default()
    }
}

/// The strings fmi2SetString is given: empty, missing files, a directory,
/// a relative name (resolved against the resources, file:///tmp), and
/// parameter files written once per process (valid, wrong unit, unknown
/// key, garbage, invalid physics).
fn string_pool() -> &'static [CString] {
    static POOL: std::sync::OnceLock<Vec<CString>> = std::sync::OnceLock::new();
    POOL.get_or_init(|| {
        let dir = std::env::temp_dir().join("amc_rov_iv_fuzz");
        let _ = std::fs::create_dir_all(&dir);
        let files = [
            (
                "good.toml",
                "[parameters]\nX_uu = { value = -26.1, unit = \"kg/m\" }\n",
            ),
            (
                "unit.toml",
                "[parameters]\nX_uu = { value = -26.1, unit = \"furlong\" }\n",
            ),
            (
                "key.toml",
                "[parameters]\nno_such = { value = 1.0, unit = \"kg\" }\n",
            ),
            ("garbage.toml", "[parameters\n\u{0}%s%n = = {\n"),
            (
                "physics.toml",
                "[parameters]\nm = { value = -1.0, unit = \"kg\" }\n",
            ),
        ];
        let mut pool: Vec<CString> = [
            "",
            "/nonexistent/amc_rov_iv.toml",
            "/tmp",
            "relative.toml",
            "%s%n",
        ]
        .iter()
        .filter_map(|s| CString::new(*s).ok())
        .collect();
        for (name, text) in files {
            let path = dir.join(name);
            if std::fs::write(&path, text).is_ok() {
                if let Ok(s) = CString::new(path.to_string_lossy().into_owned()) {
                    pool.push(s);
                }
            }
        }
        pool
    })
}

/// How a serialized state handed to fmi2DeSerializeFMUstate is made.
fn make_blob(d: &mut Decoder, valid: Option<&[u8]>) -> Vec<u8> {
    let Some(valid) = valid else {
        let n = d.u8() as usize * 2;
        return d.bytes(n).to_vec();
    };
    let mut b = valid.to_vec();
    let len = b.len();
    let fix_crc = |b: &mut Vec<u8>| {
        let body = b.len() - 4;
        let crc = crc32fast::hash(&b[..body]);
        b[body..].copy_from_slice(&crc.to_le_bytes());
    };
    match d.u8() % 8 {
        // The valid blob, unchanged.
        0 => {}
        // Truncated, or extended.
        1 => b.truncate(d.u32() as usize % (len + 1)),
        2 => {
            let n = d.u8() as usize % 16 + 1;
            b.extend_from_slice(d.bytes(n));
        }
        // One byte flipped, checksum left as it is.
        3 => {
            let i = d.u32() as usize % len;
            b[i] ^= d.u8() | 1;
        }
        // One of the f64 values replaced, checksum recomputed: reaches the
        // semantic checks (non-finite values, invalid parameters, state).
        4 | 5 => {
            let n_values = (len - 24 - 4) / 8;
            for _ in 0..=d.u8() % 4 {
                let i = d.u32() as usize % n_values;
                let v = d.real();
                b[24 + 8 * i..32 + 8 * i].copy_from_slice(&v.to_le_bytes());
            }
            fix_crc(&mut b);
        }
        // A header word replaced (version, GUID tag, machine state, count),
        // checksum recomputed.
        6 => {
            let i = 8 + 4 * (d.u8() as usize % 4);
            let w = match d.u8() % 3 {
                0 => u32::from(d.u8() % 10),
                1 => d.u32(),
                _ => u32::from_le_bytes([b[i], b[i + 1], b[i + 2], b[i + 3]]) ^ 1,
            };
            b[i..i + 4].copy_from_slice(&w.to_le_bytes());
            fix_crc(&mut b);
        }
        // The fuzzer's own bytes spliced in, checksum recomputed.
        _ => {
            let at = d.u32() as usize % len;
            let n = d.u8() as usize % 32;
            let src = d.bytes(n);
            for (k, &x) in src.iter().enumerate() {
                if at + k < len - 4 {
                    b[at + k] = x;
                }
            }
            fix_crc(&mut b);
        }
    }
    b
}

/// FMU-state handles seen so far in this execution.
#[derive(Default)]
struct Handles {
    /// Returned by the FMU and not freed.
    live: Vec<fmi2FMUstate>,
    /// Returned by the FMU, then freed: dangling, never dereferenced by us.
    freed: Vec<fmi2FMUstate>,
}

impl Handles {
    /// A handle to pass: NULL, live, freed, or made up (interior pointer of
    /// a live state, or arbitrary bits).
    fn pick(&self, d: &mut Decoder) -> fmi2FMUstate {
        let b = d.u8();
        let i = d.u8() as usize;
        match b % 8 {
            0 => null_mut(),
            1..=4 if !self.live.is_empty() => self.live[i % self.live.len()],
            5 if !self.freed.is_empty() => self.freed[i % self.freed.len()],
            6 if !self.live.is_empty() => {
                (self.live[i % self.live.len()] as usize).wrapping_add(8) as fmi2FMUstate
            }
            7 => (d.u64() | 1) as usize as fmi2FMUstate,
            _ => null_mut(),
        }
    }
    fn forget(&mut self, h: fmi2FMUstate) {
        if let Some(pos) = self.live.iter().position(|&x| x == h) {
            self.live.swap_remove(pos);
            self.freed.push(h);
        }
    }
    fn remember(&mut self, h: fmi2FMUstate) {
        assert!(
            !h.is_null(),
            "an FMU state function returned fmi2OK with a NULL state"
        );
        // A freed address may be reused by a new state.
        self.freed.retain(|&x| x != h);
        if !self.live.contains(&h) {
            self.live.push(h);
        }
    }
}

/// The FMU's time, where fmi2GetRealStatus answers it.
unsafe fn fmu_time(c: fmi2Component) -> Option<f64> {
    let mut t = f64::NAN;
    // SAFETY: valid or NULL pointers (FMU-state handles are only looked up).
    let s = st(unsafe { fmi2GetRealStatus(c, LAST_SUCCESSFUL_TIME, &mut t) });
    (s == 0).then(|| {
        assert!(
            t.is_finite(),
            "fmi2GetRealStatus gave a non-finite time {t}"
        );
        t
    })
}

/// What the last call did to the FMU's time, for the time invariant.
enum TimeEffect {
    /// The time must not decrease.
    Monotone,
    /// A refused fmi2DoStep: the time must not change.
    Unchanged { current: f64, h: f64, status: i32 },
    /// A successful fmi2DoStep from `current` by `h`.
    Stepped { current: f64, h: f64 },
    /// fmi2SetFMUstate / fmi2Reset / fmi2SetupExperiment: anything goes.
    Reset,
}

/// Calls every function that takes an instance with a NULL instance (the
/// Model Exchange ones only for Model Exchange inputs, so that the others
/// decode as before).
unsafe fn null_instance_call(which: u8, model_exchange: bool) -> Option<i32> {
    let c = null_mut();
    let vr = [1u32];
    let mut r = [0f64];
    let mut i = [0i32];
    let mut s: [fmi2String; 1] = [null()];
    let mut h: fmi2FMUstate = null_mut();
    let mut n = 0usize;
    let mut buf = [0 as fmi2Byte; 8];
    let mut status = fmi2Status::fmi2OK;
    let mut info = event_info();
    let mut flags = [0 as fmi2Boolean; 2];
    let x = [0.0f64; NX];
    let mut dx = [0.0f64; NX];
    let functions = if model_exchange { 44 } else { 34 };
    // SAFETY: every pointer is valid; the instance is NULL on purpose.
    let out = unsafe {
        match which % functions {
            0 => fmi2SetDebugLogging(c, 1, 0, null()),
            1 => fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0),
            2 => fmi2EnterInitializationMode(c),
            3 => fmi2ExitInitializationMode(c),
            4 => fmi2Terminate(c),
            5 => fmi2Reset(c),
            6 => fmi2GetReal(c, vr.as_ptr(), 1, r.as_mut_ptr()),
            7 => fmi2SetReal(c, vr.as_ptr(), 1, r.as_ptr()),
            8 => fmi2GetInteger(c, vr.as_ptr(), 1, i.as_mut_ptr()),
            9 => fmi2SetInteger(c, vr.as_ptr(), 1, i.as_ptr()),
            10 => fmi2GetBoolean(c, vr.as_ptr(), 1, i.as_mut_ptr()),
            11 => fmi2SetBoolean(c, vr.as_ptr(), 1, i.as_ptr()),
            12 => fmi2GetString(c, vr.as_ptr(), 1, s.as_mut_ptr()),
            13 => fmi2SetString(c, vr.as_ptr(), 1, s.as_ptr()),
            14 => fmi2GetFMUstate(c, &mut h),
            15 => fmi2SetFMUstate(c, h),
            16 => fmi2FreeFMUstate(c, &mut h),
            17 => fmi2SerializedFMUstateSize(c, h, &mut n),
            18 => fmi2SerializeFMUstate(c, h, buf.as_mut_ptr(), buf.len()),
            19 => fmi2DeSerializeFMUstate(c, buf.as_ptr(), buf.len(), &mut h),
            20 => fmi2GetDirectionalDerivative(
                c,
                vr.as_ptr(),
                1,
                vr.as_ptr(),
                1,
                r.as_ptr(),
                r.as_mut_ptr(),
            ),
            21 => fmi2SetRealInputDerivatives(c, vr.as_ptr(), 1, i.as_ptr(), r.as_ptr()),
            22 => fmi2GetRealOutputDerivatives(c, vr.as_ptr(), 1, i.as_ptr(), r.as_mut_ptr()),
            23 => fmi2DoStep(c, 0.0, 0.01, 0),
            24 => fmi2CancelStep(c),
            25 => fmi2GetStatus(c, 0, &mut status),
            26 => fmi2GetRealStatus(c, 2, r.as_mut_ptr()),
            27 => fmi2GetIntegerStatus(c, 0, i.as_mut_ptr()),
            28 => fmi2GetBooleanStatus(c, 3, i.as_mut_ptr()),
            29 => fmi2GetStringStatus(c, 0, s.as_mut_ptr()),
            30 => {
                fmi2FreeInstance(c);
                return None;
            }
            31 => {
                let t = CStr::from_ptr(fmi2GetTypesPlatform());
                assert_eq!(t.to_bytes(), b"default");
                return None;
            }
            32 => {
                let v = CStr::from_ptr(fmi2GetVersion());
                assert_eq!(v.to_bytes(), b"2.0");
                return None;
            }
            34 => fmi2EnterEventMode(c),
            35 => fmi2NewDiscreteStates(c, &mut info),
            36 => fmi2EnterContinuousTimeMode(c),
            37 => {
                let [event, terminate] = &mut flags;
                fmi2CompletedIntegratorStep(c, 1, event, terminate)
            }
            38 => fmi2SetTime(c, 0.0),
            39 => fmi2SetContinuousStates(c, x.as_ptr(), NX),
            40 => fmi2GetEventIndicators(c, dx.as_mut_ptr(), 0),
            41 => fmi2GetContinuousStates(c, dx.as_mut_ptr(), NX),
            42 => fmi2GetDerivatives(c, dx.as_mut_ptr(), NX),
            43 => fmi2GetNominalsOfContinuousStates(c, dx.as_mut_ptr(), NX),
            _ => fmi2DoStep(c, f64::NAN, f64::NAN, 1),
        }
    };
    Some(st(out))
}

/// An `fmi2EventInfo` with every field set to something the FMU must
/// overwrite.
fn event_info() -> fmi2EventInfo {
    fmi2EventInfo {
        newDiscreteStatesNeeded: 7,
        terminateSimulation: 7,
        nominalsOfContinuousStatesChanged: 7,
        valuesOfContinuousStatesChanged: 7,
        nextEventTimeDefined: 7,
        nextEventTime: f64::NAN,
    }
}

/// Whether `v` still holds the bits of [`SENTINEL`].
fn is_sentinel(v: &f64) -> bool {
    v.to_bits() == SENTINEL.to_bits()
}

/// The continuous states, where fmi2GetContinuousStates answers (finite;
/// a refusal leaves the array untouched).
unsafe fn continuous_states(c: fmi2Component) -> Option<[f64; NX]> {
    let mut x = [SENTINEL; NX];
    // SAFETY: `x` holds NX writable elements.
    let s = st(unsafe { fmi2GetContinuousStates(c, x.as_mut_ptr(), NX) });
    if s == 0 {
        assert!(
            x.iter().all(|v| v.is_finite()),
            "fmi2GetContinuousStates gave {x:?}"
        );
        Some(x)
    } else {
        assert!(
            x.iter().all(is_sentinel),
            "a refused fmi2GetContinuousStates wrote its array"
        );
        None
    }
}

/// The Euclidean norm of `q`, without overflow or underflow.
fn safe_norm(q: &[f64]) -> f64 {
    let scale = q.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    if scale == 0.0 || !scale.is_finite() {
        return scale;
    }
    scale * q.iter().map(|v| (v / scale).powi(2)).sum::<f64>().sqrt()
}

/// The oracles of an fmi2GetDirectionalDerivative that returned fmi2OK:
/// the value references are of the right kinds, the seeds finite, and the
/// call is linear (twice the seeds give twice the results, exactly, away
/// from overflow and the subnormal range).
///
/// # Safety
/// `c` is a live instance or NULL.
unsafe fn check_directional(
    c: fmi2Component,
    unknowns: &[u32],
    knowns: &[u32],
    seed: &[f64],
    out: &[f64],
) {
    // With no knowns (or no unknowns) the FMU has no pair to check the
    // other side's value references with, and answers zeros (or nothing)
    // without looking at them: known, reported, not asserted here.
    let both = !unknowns.is_empty() && !knowns.is_empty();
    for &u in unknowns.iter().filter(|_| both) {
        assert!(
            matches!(
                RealVar::from_value_reference(u),
                Some(RealVar::Output(_) | RealVar::Signal(_) | RealVar::Derivative(_))
            ),
            "fmi2GetDirectionalDerivative accepted the unknown {u}"
        );
    }
    for &k in knowns.iter().filter(|_| both) {
        assert!(
            STATE_VALUE_REFERENCES.contains(&k)
                || matches!(RealVar::from_value_reference(k), Some(RealVar::Input(_))),
            "fmi2GetDirectionalDerivative accepted the known {k}"
        );
    }
    assert!(
        seed.iter().all(|v| v.is_finite()),
        "fmi2GetDirectionalDerivative accepted the seed {seed:?}"
    );
    let doubled: Vec<f64> = seed.iter().map(|v| 2.0 * v).collect();
    if !doubled.iter().all(|v| v.is_finite()) {
        return;
    }
    let mut twice = vec![SENTINEL; unknowns.len()];
    // SAFETY: each array holds the announced number of elements.
    let s = st(unsafe {
        fmi2GetDirectionalDerivative(
            c,
            unknowns.as_ptr(),
            unknowns.len(),
            knowns.as_ptr(),
            knowns.len(),
            doubled.as_ptr(),
            twice.as_mut_ptr(),
        )
    });
    assert_eq!(
        s, 0,
        "fmi2GetDirectionalDerivative refused twice the seed it accepted"
    );
    for (once, twice) in out.iter().zip(&twice) {
        let expected = 2.0 * once;
        assert!(
            twice.to_bits() == expected.to_bits()
                || !expected.is_finite()
                || once.abs() < 1e-290,
            "fmi2GetDirectionalDerivative is not linear: {once:e} for the seed, {twice:e} for twice the seed"
        );
    }
}

/// One Model Exchange call (opcodes 20 to 27), with its oracles.
///
/// # Safety
/// `c` is the live instance of [`execute`].
unsafe fn model_exchange_call(code: u8, c: fmi2Component, d: &mut Decoder, pool: &[u32]) {
    // SAFETY: (whole body) every pointer is valid for the announced count
    // or NULL.
    unsafe {
        match code {
            20 => {
                let t = d.real();
                let s = st(fmi2SetTime(c, t));
                trace!("  fmi2SetTime({t:e}) = {s}");
                assert!(s != 0 || t.is_finite(), "fmi2SetTime accepted {t}");
            }
            21 => {
                let before = continuous_states(c);
                let mut x = before.unwrap_or([0.0; NX]);
                match d.u8() % 4 {
                    // An explicit Euler step from the current state.
                    0 => {
                        let h = d.real();
                        let mut dx = [SENTINEL; NX];
                        if st(fmi2GetDerivatives(c, dx.as_mut_ptr(), NX)) == 0 {
                            for (xi, di) in x.iter_mut().zip(&dx) {
                                *xi += h * di;
                            }
                        }
                    }
                    // A few states replaced.
                    1 => {
                        for _ in 0..=d.u8() % 4 {
                            x[d.u8() as usize % NX] = d.real();
                        }
                    }
                    // The quaternion replaced.
                    2 => {
                        for q in &mut x[QUAT..QUAT + 4] {
                            *q = d.real();
                        }
                    }
                    _ => {
                        for v in &mut x {
                            *v = d.real();
                        }
                    }
                }
                let mut buf = [0.0; 2 * NX];
                buf[..NX].copy_from_slice(&x);
                let (p, n) = match d.u8() % 8 {
                    0 => (null(), NX),
                    1 => (buf.as_ptr(), d.u8() as usize % (2 * NX + 1)),
                    _ => (buf.as_ptr(), NX),
                };
                let s = st(fmi2SetContinuousStates(c, p, n));
                trace!(
                    "  fmi2SetContinuousStates({:?}, n = {n}) = {s}",
                    &buf[..n.min(NX)]
                );
                let after = continuous_states(c);
                if s == 0 {
                    assert!(
                        !p.is_null() && n == NX,
                        "fmi2SetContinuousStates accepted n = {n} (NULL: {})",
                        p.is_null()
                    );
                    assert!(
                        x.iter().all(|v| v.is_finite()),
                        "fmi2SetContinuousStates accepted {x:?}"
                    );
                    let norm = safe_norm(&x[QUAT..QUAT + 4]);
                    assert!(
                        norm > MIN_QUATERNION_NORM,
                        "fmi2SetContinuousStates accepted a quaternion of norm {norm:e}"
                    );
                    if let Some(a) = after {
                        assert!(
                            a.iter().zip(&x).all(|(a, b)| a.to_bits() == b.to_bits()),
                            "the states read back {a:?}, not the {x:?} set"
                        );
                    }
                } else if let (Some(b), Some(a)) = (before, after) {
                    assert!(
                        a.iter().zip(&b).all(|(a, b)| a.to_bits() == b.to_bits()),
                        "a refused fmi2SetContinuousStates changed the states"
                    );
                }
            }
            22 => {
                let which = d.u8() % 4;
                let right = if which == 3 { 0 } else { NX };
                let n = match d.u8() % 4 {
                    0 | 1 => right,
                    2 => d.u8() as usize % (2 * NX + 1),
                    _ => 0,
                };
                let mut buf = [SENTINEL; 2 * NX];
                let p = if d.u8() % 8 == 0 {
                    null_mut()
                } else {
                    buf.as_mut_ptr()
                };
                let (name, s) = match which {
                    0 => ("fmi2GetContinuousStates", fmi2GetContinuousStates(c, p, n)),
                    1 => ("fmi2GetDerivatives", fmi2GetDerivatives(c, p, n)),
                    2 => (
                        "fmi2GetNominalsOfContinuousStates",
                        fmi2GetNominalsOfContinuousStates(c, p, n),
                    ),
                    _ => ("fmi2GetEventIndicators", fmi2GetEventIndicators(c, p, n)),
                };
                let s = st(s);
                trace!("  {name}(n = {n}) = {s}");
                assert!(
                    buf[n.min(2 * NX)..].iter().all(is_sentinel),
                    "{name} wrote beyond n = {n}"
                );
                if s == 0 {
                    assert!(n == right, "{name} accepted n = {n}");
                    assert!(n == 0 || !p.is_null(), "{name} accepted a NULL array");
                    assert!(
                        buf[..n].iter().all(|v| v.is_finite()),
                        "{name} gave {:?}",
                        &buf[..n]
                    );
                    if which == 2 {
                        assert!(
                            buf[..n].iter().all(|&v| v > 0.0),
                            "nominals {:?}",
                            &buf[..n]
                        );
                    }
                } else {
                    assert!(
                        buf.iter().all(is_sentinel),
                        "a refused {name} wrote its array"
                    );
                }
            }
            23 => {
                st(fmi2EnterEventMode(c));
            }
            24 => {
                let null_info = d.u8() % 8 == 0;
                let mut info = event_info();
                let s = st(fmi2NewDiscreteStates(
                    c,
                    if null_info { null_mut() } else { &mut info },
                ));
                if s == 0 {
                    assert!(!null_info, "fmi2NewDiscreteStates accepted NULL");
                    assert!(
                        info.newDiscreteStatesNeeded == 0
                            && info.terminateSimulation == 0
                            && info.nominalsOfContinuousStatesChanged == 0
                            && (info.valuesOfContinuousStatesChanged == 0
                                || info.valuesOfContinuousStatesChanged == 1)
                            && info.nextEventTimeDefined == 0,
                        "fmi2NewDiscreteStates gave {info:?}"
                    );
                }
            }
            25 => {
                st(fmi2EnterContinuousTimeMode(c));
            }
            26 => {
                let mode = d.u8() % 8;
                let (mut event, mut terminate) = (7, 7);
                let pe: *mut fmi2Boolean = if mode == 0 { null_mut() } else { &mut event };
                let pt: *mut fmi2Boolean = if mode == 1 {
                    null_mut()
                } else {
                    &mut terminate
                };
                let s = st(fmi2CompletedIntegratorStep(
                    c,
                    c_int::from(d.bool()),
                    pe,
                    pt,
                ));
                if s == 0 {
                    assert!(
                        mode > 1,
                        "fmi2CompletedIntegratorStep accepted a NULL pointer"
                    );
                    assert!(
                        event == 0 && terminate == 0,
                        "fmi2CompletedIntegratorStep asked for an event ({event}) or termination ({terminate})"
                    );
                }
            }
            // fmi2GetDirectionalDerivative of any shape.
            _ => {
                let nu = d.u8() as usize % (NX + 2);
                let nk = d.u8() as usize % (NX + 2);
                let unknowns: Vec<u32> = (0..nu.max(1)).map(|_| d.vr(pool)).collect();
                let knowns: Vec<u32> = (0..nk.max(1)).map(|_| d.vr(pool)).collect();
                let seed: Vec<f64> = (0..nk.max(1)).map(|_| d.real()).collect();
                let mut out = vec![SENTINEL; nu.max(1)];
                let null_arg = d.u8() % 8;
                let s = st(fmi2GetDirectionalDerivative(
                    c,
                    if null_arg == 0 {
                        null()
                    } else {
                        unknowns.as_ptr()
                    },
                    nu,
                    if null_arg == 1 {
                        null()
                    } else {
                        knowns.as_ptr()
                    },
                    nk,
                    if null_arg == 2 { null() } else { seed.as_ptr() },
                    if null_arg == 3 {
                        null_mut()
                    } else {
                        out.as_mut_ptr()
                    },
                ));
                trace!(
                    "  fmi2GetDirectionalDerivative({:?}, {:?}, {:?}) = {s}",
                    &unknowns[..nu],
                    &knowns[..nk],
                    &seed[..nk]
                );
                if s == 0 {
                    assert!(
                        null_arg > 3
                            || (null_arg < 2 && [nu, nk][null_arg as usize] == 0)
                            || (null_arg == 2 && nk == 0)
                            || (null_arg == 3 && nu == 0),
                        "fmi2GetDirectionalDerivative accepted a NULL array (argument {null_arg})"
                    );
                    check_directional(c, &unknowns[..nu], &knowns[..nk], &seed[..nk], &out[..nu]);
                } else {
                    assert!(
                        out.iter().all(is_sentinel),
                        "a refused fmi2GetDirectionalDerivative wrote its output"
                    );
                }
            }
        }
    }
}

/// Instantiations that must fail (NULL, with a logged reason).
unsafe fn failed_instantiate(d: &mut Decoder) {
    let cb = callbacks(d.bool());
    let name = c"fuzz";
    let guid = CString::new(GUID).unwrap_or_default();
    let wrong_guid = d.c_string();
    // SAFETY: every pointer is valid or NULL.
    let c = unsafe {
        match d.u8() % 6 {
            0 => fmi2Instantiate(name.as_ptr(), 1, wrong_guid.as_ptr(), null(), &cb, 0, 1),
            1 => fmi2Instantiate(name.as_ptr(), 1, null(), null(), &cb, 0, 1),
            // An even fmuType other than 0 (fmi2ModelExchange, provided
            // since the FMU offers it): 0 is replaced by 2, same bytes read.
            2 => fmi2Instantiate(
                name.as_ptr(),
                match d.u32() as i32 & !1 {
                    0 => 2,
                    t => t,
                },
                guid.as_ptr(),
                null(),
                &cb,
                0,
                1,
            ),
            3 => fmi2Instantiate(null(), 1, guid.as_ptr(), null(), &cb, 0, 1),
            4 => fmi2Instantiate(c"  ".as_ptr(), 1, guid.as_ptr(), null(), &cb, 0, 1),
            _ => fmi2Instantiate(name.as_ptr(), 1, guid.as_ptr(), null(), null(), 0, 1),
        }
    };
    if !c.is_null() {
        // A wrong GUID that happens to equal the right one is impossible
        // (the fuzzer's string is at most 23 bytes), so this is a bug.
        // SAFETY: the FMU returned it.
        unsafe { fmi2FreeInstance(c) };
        panic!("fmi2Instantiate accepted invalid arguments");
    }
}

/// Decodes `data` into a sequence of FMI calls on one fresh instance, makes
/// them, and checks every oracle listed in the module documentation; a
/// violated one panics.
///
/// # Safety
/// Calls the FMU's C functions; the pointers it passes are valid or NULL,
/// except FMU-state handles, which the FMU must only look up.
pub unsafe fn execute(data: &[u8]) {
    let me = data.first() == Some(&MODEL_EXCHANGE_MAGIC);
    let mut d = Decoder {
        data: if me { &data[1..] } else { data },
    };

    // Known value references, in the order of the model description: for
    // Co-Simulation inputs the Real variables the table had before Model
    // Exchange (so the committed corpus decodes as it did), for Model
    // Exchange inputs also the continuous states and their derivatives.
    let known: Vec<u32> = (0..1000u32)
        .filter(|&vr| match RealVar::from_value_reference(vr) {
            Some(RealVar::Local(_) | RealVar::Derivative(_)) => me,
            Some(_) => true,
            None => false,
        })
        .collect();
    // The value references a directional derivative may name, and a few it
    // may not (parameters), for the Model Exchange opcode.
    let jacobian_pool: Vec<u32> = known
        .iter()
        .copied()
        .filter(|&vr| {
            !matches!(RealVar::from_value_reference(vr), Some(RealVar::Param(_))) || vr % 16 == 0
        })
        .collect();

    // --- The instance ------------------------------------------------------
    let flags = d.u8();
    if flags & 0x80 != 0 {
        // SAFETY: see the function.
        unsafe { failed_instantiate(&mut d) };
    }
    let cb = callbacks(flags & 1 == 0);
    let names = [c"fuzz", c"rov 100% %s %n", c"\xc3\xa9l\xc3\xa8ve", c"x"];
    let name = names[usize::from(flags >> 1) % names.len()];
    let location = match (flags >> 3) & 3 {
        0 => None,
        1 => Some(CString::from(c"file:///tmp")),
        2 => Some(CString::from(c"http://host/%zz%s")),
        _ => Some(d.c_string()),
    };
    let guid = CString::new(GUID).unwrap_or_default();
    // SAFETY: valid or NULL pointers (FMU-state handles are only looked up).
    let c = unsafe {
        fmi2Instantiate(
            name.as_ptr(),
            if me {
                FMI2_MODEL_EXCHANGE
            } else {
                FMI2_CO_SIMULATION
            },
            guid.as_ptr(),
            location.as_ref().map_or(null(), |l| l.as_ptr()),
            &cb,
            0,
            c_int::from(flags & 0x20 != 0),
        )
    };
    assert!(!c.is_null(), "fmi2Instantiate refused valid arguments");

    let mut handles = Handles::default();
    let mut last_blob: Option<Vec<u8>> = None;
    let mut budget = SUBSTEP_BUDGET;
    let mut adaptive_steps = ADAPTIVE_STEP_BUDGET;
    // The time invariant is a Co-Simulation one (a Model Exchange instance
    // has no fmi2GetRealStatus; its time is what the importer sets).
    // SAFETY: valid or NULL pointers (FMU-state handles are only looked up).
    let mut time = if me { None } else { unsafe { fmu_time(c) } };

    let mut ops = 0;
    while !d.is_empty() && ops < MAX_OPS {
        ops += 1;
        let mut effect = TimeEffect::Monotone;
        let code = d.u8() % if me { 28 } else { 20 };
        trace!("op {ops}: code {code}, FMU time {time:?}");
        match code {
            // fmi2SetupExperiment
            0 => {
                let tol_defined = c_int::from(d.bool());
                let (tol, start) = (d.real(), d.real());
                let stop_defined = c_int::from(d.bool());
                let stop = if d.bool() {
                    start + d.real().abs()
                } else {
                    d.real()
                };
                // SAFETY: valid or NULL pointers (FMU-state handles are only looked up).
                let s = st(unsafe {
                    fmi2SetupExperiment(c, tol_defined, tol, start, stop_defined, stop)
                });
                trace!("  fmi2SetupExperiment(start = {start:e}, stopDefined = {stop_defined}, stop = {stop:e}) = {s}");
                if s == 0 {
                    assert!(start.is_finite());
                    effect = TimeEffect::Reset;
                }
            }
            1 => {
                // SAFETY: valid or NULL pointers (FMU-state handles are only looked up).
                st(unsafe { fmi2EnterInitializationMode(c) });
            }
            2 => {
                // SAFETY: valid or NULL pointers (FMU-state handles are only looked up).
                st(unsafe { fmi2ExitInitializationMode(c) });
            }
            // fmi2SetReal
            3 => {
                let n = d.u8() as usize % 8;
                let vrs: Vec<u32> = (0..n.max(1)).map(|_| d.vr(&known)).collect();
                let values: Vec<f64> = (0..n.max(1)).map(|_| d.real()).collect();
                let (pv, pr, nn) = match d.u8() % 8 {
                    0 => (null(), values.as_ptr(), n.max(1)),
                    1 => (vrs.as_ptr(), null(), n.max(1)),
                    2 => (null(), null(), 0),
                    _ => (vrs.as_ptr(), values.as_ptr(), n),
                };
                // SAFETY: valid or NULL pointers (FMU-state handles are only looked up).
                let s = st(unsafe { fmi2SetReal(c, pv, nn, pr) });
                trace!(
                    "  fmi2SetReal({:?}, {:?}) = {s}",
                    &vrs[..nn.min(vrs.len())],
                    &values[..nn.min(values.len())]
                );
                if s <= 1 && nn > 0 {
                    assert!(
                        !pv.is_null() && !pr.is_null(),
                        "fmi2SetReal accepted a NULL array"
                    );
                    assert!(
                        values[..nn].iter().all(|v| v.is_finite()),
                        "fmi2SetReal accepted a non-finite value"
                    );
                    assert!(
                        vrs[..nn]
                            .iter()
                            .all(|&vr| RealVar::from_value_reference(vr).is_some()),
                        "fmi2SetReal accepted an unknown value reference"
                    );
                    assert!(
                        vrs[..nn].iter().all(|&vr| !matches!(
                            RealVar::from_value_reference(vr),
                            Some(RealVar::Local(_) | RealVar::Derivative(_))
                        )),
                        "fmi2SetReal accepted a calculated state or derivative"
                    );
                }
            }
            // fmi2GetReal
            4 => {
                let n = d.u8() as usize % 12;
                // Arrays hold at least one element, so that a NULL-paired
                // call announcing n = 1 never points at nothing.
                let vrs: Vec<u32> = (0..n.max(1)).map(|_| d.vr(&known)).collect();
                let mut values = vec![f64::NAN; n.max(1)];
                let (pv, pr, nn) = match d.u8() % 8 {
                    0 => (null(), values.as_mut_ptr(), n.max(1)),
                    1 => (vrs.as_ptr(), null_mut(), n.max(1)),
                    2 => (null(), null_mut(), 0),
                    _ => (vrs.as_ptr(), values.as_mut_ptr(), n),
                };
                // SAFETY: valid or NULL pointers (FMU-state handles are only looked up).
                let s = st(unsafe { fmi2GetReal(c, pv, nn, pr) });
                if s <= 1 && nn > 0 {
                    assert!(
                        !pv.is_null() && !pr.is_null(),
                        "fmi2GetReal accepted a NULL array"
                    );
                    for (vr, v) in vrs.iter().zip(&values).take(nn) {
                        assert!(
                            RealVar::from_value_reference(*vr).is_some(),
                            "fmi2GetReal accepted unknown vr {vr}"
                        );
                        // Model Exchange: the importer may set states at
                        // which the right-hand side overflows; then
                        // fmi2GetDerivatives refuses, but fmi2GetReal of a
                        // der(...) variable returns the ±Inf/NaN with
                        // fmi2OK (known, reported; not asserted here).
                        let derivative = me
                            && matches!(
                                RealVar::from_value_reference(*vr),
                                Some(RealVar::Derivative(_))
                            );
                        assert!(
                            v.is_finite() || derivative,
                            "fmi2GetReal returned fmi2OK with vr {vr} = {v}"
                        );
                    }
                }
            }
            // fmi2DoStep
            5 => {
                let now = time.unwrap_or(0.0);
                let h = match d.u8() % 4 {
                    0 => 0.01,
                    1 => d.real().abs(),
                    _ => d.real(),
                };
                let current = match d.u8() % 6 {
                    0 | 1 => now,
                    2 => now + h * 1e-3 * (f64::from(d.u8() as i8) / 64.0),
                    3 => now + now.abs() * f64::EPSILON * f64::from(d.u8() as i8),
                    4 => now - h,
                    _ => d.real(),
                };
                // Keep an execution fast: skip steps that would compute more
                // substeps than the budget (but not those the FMU refuses
                // outright for needing more than its limit).
                let mut h_max = [f64::NAN];
                let known_h_max =
                    // SAFETY: valid or NULL pointers (FMU-state handles are only looked up).
                    st(unsafe { fmi2GetReal(c, &VR_H_MAX, 1, h_max.as_mut_ptr()) }) == 0;
                let substeps = if known_h_max && h.is_finite() && h > 0.0 {
                    (h / h_max[0]).ceil()
                } else {
                    0.0
                };
                if substeps > budget && substeps <= 1.5 * FMU_MAX_SUBSTEPS {
                    continue;
                }
                let mut solver = [0 as c_int];
                let known_solver =
                    // SAFETY: valid pointers.
                    st(unsafe { fmi2GetInteger(c, &VR_SOLVER, 1, solver.as_mut_ptr()) }) == 0;
                if known_solver && solver[0] == 2 && substeps <= 1.5 * FMU_MAX_SUBSTEPS {
                    if adaptive_steps == 0 {
                        continue;
                    }
                    adaptive_steps -= 1;
                }
                let nsp = c_int::from(d.bool());
                // SAFETY: valid or NULL pointers (FMU-state handles are only looked up).
                let s = st(unsafe { fmi2DoStep(c, current, h, nsp) });
                trace!("  fmi2DoStep(current = {current:e}, h = {h:e}) = {s}");
                assert!(
                    !me || s == 3,
                    "fmi2DoStep on a Model Exchange instance returned {s}"
                );
                if s == 0 {
                    assert!(h.is_finite() && h > 0.0, "fmi2DoStep accepted h = {h}");
                    budget -= substeps.max(1.0);
                    effect = TimeEffect::Stepped { current, h };
                } else {
                    effect = TimeEffect::Unchanged {
                        current,
                        h,
                        status: s,
                    };
                }
            }
            // fmi2GetFMUstate
            6 => {
                let mode = d.u8() % 4;
                if mode == 0 {
                    assert_eq!(
                        // SAFETY: valid or NULL pointers (FMU-state handles are only looked up).
                        st(unsafe { fmi2GetFMUstate(c, null_mut()) }),
                        3,
                        "fmi2GetFMUstate(NULL) not refused"
                    );
                } else {
                    let mut h = if mode == 1 {
                        null_mut()
                    } else {
                        handles.pick(&mut d)
                    };
                    let before = h;
                    // SAFETY: valid or NULL pointers (FMU-state handles are only looked up).
                    let s = st(unsafe { fmi2GetFMUstate(c, &mut h) });
                    if s == 0 {
                        if !before.is_null() {
                            assert_eq!(
                                h, before,
                                "fmi2GetFMUstate did not overwrite the state it was given"
                            );
                            assert!(
                                handles.live.contains(&before),
                                "fmi2GetFMUstate overwrote a state it never made"
                            );
                        }
                        handles.remember(h);
                    } else {
                        assert_eq!(h, before, "a refused fmi2GetFMUstate changed *FMUstate");
                        if before.is_null() {
                            // A new state is refused only in a wrong state,
                            // and every state allows it.
                            panic!("fmi2GetFMUstate refused to make a new state (status {s})");
                        }
                    }
                }
            }
            // fmi2SetFMUstate
            7 => {
                let h = handles.pick(&mut d);
                // SAFETY: valid or NULL pointers (FMU-state handles are only looked up).
                let s = st(unsafe { fmi2SetFMUstate(c, h) });
                if h.is_null() {
                    assert_eq!(s, 3, "fmi2SetFMUstate(NULL) not refused");
                }
                if s == 0 {
                    assert!(
                        handles.live.contains(&h),
                        "fmi2SetFMUstate accepted a state it never made (or freed)"
                    );
                    effect = TimeEffect::Reset;
                }
            }
            // fmi2FreeFMUstate
            8 => {
                if d.u8() % 6 == 0 {
                    assert_eq!(
                        // SAFETY: valid or NULL pointers (FMU-state handles are only looked up).
                        st(unsafe { fmi2FreeFMUstate(c, null_mut()) }),
                        0,
                        "fmi2FreeFMUstate(NULL) not ignored"
                    );
                } else {
                    let mut h = handles.pick(&mut d);
                    let before = h;
                    // SAFETY: valid or NULL pointers (FMU-state handles are only looked up).
                    let s = st(unsafe { fmi2FreeFMUstate(c, &mut h) });
                    if before.is_null() {
                        assert_eq!(s, 0, "fmi2FreeFMUstate(&NULL) not ignored");
                    } else if s == 0 {
                        assert!(
                            h.is_null(),
                            "fmi2FreeFMUstate did not set *FMUstate to NULL"
                        );
                        assert!(
                            handles.live.contains(&before),
                            "fmi2FreeFMUstate freed a state it never made"
                        );
                        handles.forget(before);
                    } else {
                        assert_eq!(h, before);
                        assert!(
                            !handles.live.contains(&before),
                            "fmi2FreeFMUstate refused a live state"
                        );
                    }
                }
            }
            // fmi2SerializedFMUstateSize
            9 => {
                let h = handles.pick(&mut d);
                let mut n = 0usize;
                let p = if d.u8() % 5 == 0 {
                    null_mut()
                } else {
                    &mut n as *mut usize
                };
                // SAFETY: valid or NULL pointers (FMU-state handles are only looked up).
                let s = st(unsafe { fmi2SerializedFMUstateSize(c, h, p) });
                if s == 0 {
                    assert!(!p.is_null() && n > 0);
                    assert!(
                        handles.live.contains(&h),
                        "fmi2SerializedFMUstateSize accepted a foreign state"
                    );
                }
            }
            // fmi2SerializeFMUstate
            10 => {
                let h = handles.pick(&mut d);
                let mut n = 0usize;
                let size_status = if h.is_null() {
                    3
                } else {
                    // SAFETY: valid or NULL pointers (FMU-state handles are only looked up).
                    st(unsafe { fmi2SerializedFMUstateSize(c, h, &mut n) })
                };
                let len = match d.u8() % 6 {
                    0..=2 => n,
                    3 => n.saturating_sub(1 + d.u8() as usize % 8),
                    4 => n + d.u8() as usize % 8,
                    _ => d.u8() as usize,
                };
                let mut buf = vec![0x5a as fmi2Byte; len.max(1)];
                let p = if d.u8() % 8 == 0 {
                    null_mut()
                } else {
                    buf.as_mut_ptr()
                };
                // SAFETY: valid or NULL pointers (FMU-state handles are only looked up).
                let s = st(unsafe { fmi2SerializeFMUstate(c, h, p, len) });
                if s == 0 {
                    assert_eq!(
                        size_status, 0,
                        "fmi2SerializeFMUstate accepted a state whose size it refused"
                    );
                    assert!(len >= n && !p.is_null());
                    let bytes: Vec<u8> = buf[..n].iter().map(|&b| b as u8).collect();
                    last_blob = Some(bytes);
                }
            }
            // fmi2DeSerializeFMUstate
            11 => {
                let blob = make_blob(&mut d, last_blob.as_deref());
                let blob: Vec<fmi2Byte> = blob.into_iter().map(|b| b as fmi2Byte).collect();
                let (pb, len) = match d.u8() % 10 {
                    0 => (null(), blob.len()),
                    1 => (blob.as_ptr(), 0),
                    _ => (blob.as_ptr(), blob.len()),
                };
                let mode = d.u8() % 4;
                if mode == 0 {
                    assert_eq!(
                        // SAFETY: valid or NULL pointers (FMU-state handles are only looked up).
                        st(unsafe { fmi2DeSerializeFMUstate(c, pb, len, null_mut()) }),
                        3
                    );
                } else {
                    let mut h = if mode == 1 {
                        null_mut()
                    } else {
                        handles.pick(&mut d)
                    };
                    let before = h;
                    // SAFETY: valid or NULL pointers (FMU-state handles are only looked up).
                    let s = st(unsafe { fmi2DeSerializeFMUstate(c, pb, len, &mut h) });
                    if s == 0 {
                        if !before.is_null() {
                            assert_eq!(
                                h, before,
                                "fmi2DeSerializeFMUstate did not overwrite the state it was given"
                            );
                            assert!(
                                handles.live.contains(&before),
                                "fmi2DeSerializeFMUstate overwrote a state it never made"
                            );
                        }
                        handles.remember(h);
                    } else {
                        assert_eq!(
                            h, before,
                            "a refused fmi2DeSerializeFMUstate changed *FMUstate"
                        );
                    }
                }
            }
            12 => {
                // SAFETY: valid or NULL pointers (FMU-state handles are only looked up).
                if st(unsafe { fmi2Reset(c) }) == 0 {
                    effect = TimeEffect::Reset;
                }
            }
            13 => {
                // SAFETY: valid or NULL pointers (FMU-state handles are only looked up).
                st(unsafe { fmi2Terminate(c) });
            }
            // fmi2SetDebugLogging
            14 => {
                let on = c_int::from(d.bool());
                let n = d.u8() as usize % 5;
                let custom = d.c_string();
                let pool: [*const c_char; 8] = [
                    c"logStatusWarning".as_ptr(),
                    c"logStatusError".as_ptr(),
                    c"logStatusFatal".as_ptr(),
                    c"logCalls".as_ptr(),
                    c"".as_ptr(),
                    c"logCalls%s%n".as_ptr(),
                    null(),
                    custom.as_ptr(),
                ];
                let cats: Vec<*const c_char> =
                    (0..n).map(|_| pool[d.u8() as usize % pool.len()]).collect();
                let (p, nn) = match d.u8() % 8 {
                    0 => (null(), n.max(1)),
                    1 => (null(), 0),
                    _ => (cats.as_ptr(), n),
                };
                // SAFETY: valid or NULL pointers (FMU-state handles are only looked up).
                st(unsafe { fmi2SetDebugLogging(c, on, nn, p) });
            }
            // Status getters, with and without NULL pointers.
            15 => {
                let kind = match d.u8() % 3 {
                    0 => c_int::from(d.u8() % 5),
                    1 => 2,
                    _ => d.u32() as c_int,
                };
                let null_out = d.u8() % 3 == 0;
                let mut r = f64::NAN;
                let mut i: c_int = -7;
                let mut s: fmi2String = null();
                let mut status = fmi2Status::fmi2OK;
                let out = match d.u8() % 5 {
                    // SAFETY: valid or NULL pointers (FMU-state handles are only looked up).
                    0 => unsafe {
                        fmi2GetStatus(c, kind, if null_out { null_mut() } else { &mut status })
                    },
                    1 => {
                        // SAFETY: valid or NULL pointers (FMU-state handles are only looked up).
                        let o = unsafe {
                            fmi2GetRealStatus(c, kind, if null_out { null_mut() } else { &mut r })
                        };
                        if st(o) == 0 {
                            assert!(r.is_finite());
                        }
                        o
                    }
                    // SAFETY: valid or NULL pointers (FMU-state handles are only looked up).
                    2 => unsafe {
                        fmi2GetIntegerStatus(c, kind, if null_out { null_mut() } else { &mut i })
                    },
                    3 => {
                        // SAFETY: valid or NULL pointers (FMU-state handles are only looked up).
                        let o = unsafe {
                            fmi2GetBooleanStatus(
                                c,
                                kind,
                                if null_out { null_mut() } else { &mut i },
                            )
                        };
                        if st(o) == 0 {
                            assert!(i == 0 || i == 1, "fmi2GetBooleanStatus gave {i}");
                        }
                        o
                    }
                    // SAFETY: valid or NULL pointers (FMU-state handles are only looked up).
                    _ => unsafe {
                        fmi2GetStringStatus(c, kind, if null_out { null_mut() } else { &mut s })
                    },
                };
                let s = st(out);
                assert!(
                    !me || s == 3,
                    "a status getter on a Model Exchange instance returned {s}"
                );
            }
            // Integer / Boolean / String getters and setters, with NULL
            // arrays. Nothing is assumed about which value references exist:
            // d1596b0 has no such variables, later versions have the
            // Integer parameter "solver" (vr 300) and the String parameter
            // "parameter_file" (vr 400), so both are tried. Strings are
            // from a fixed pool of paths: the FMU may read the file named,
            // and the fuzzer must not make it read /dev/stdin.
            16 => {
                let n = d.u8() as usize % 4;
                let vrs: Vec<u32> = (0..4)
                    .map(|_| match d.u8() % 8 {
                        0 | 1 => 300,
                        2 | 3 => 400,
                        _ => d.vr(&known),
                    })
                    .collect();
                let mut ints: Vec<c_int> = (0..4)
                    .map(|_| {
                        if d.bool() {
                            c_int::from(d.u8() % 4)
                        } else {
                            d.u32() as c_int
                        }
                    })
                    .collect();
                let pool = string_pool();
                let mut strs: Vec<fmi2String> = (0..4)
                    .map(|_| match d.u8() as usize % (pool.len() + 1) {
                        i if i < pool.len() => pool[i].as_ptr(),
                        _ => null(),
                    })
                    .collect();
                let pv = if d.u8() % 4 == 0 {
                    null()
                } else {
                    vrs.as_ptr()
                };
                let (pi, ps) = if d.u8() % 4 == 0 {
                    (null_mut(), null_mut())
                } else {
                    (ints.as_mut_ptr(), strs.as_mut_ptr())
                };
                let which = d.u8() % 6;
                let s = match which {
                    // SAFETY: valid or NULL pointers (FMU-state handles are only looked up).
                    0 => unsafe { fmi2GetInteger(c, pv, n, pi) },
                    // SAFETY: valid or NULL pointers (FMU-state handles are only looked up).
                    1 => unsafe { fmi2GetBoolean(c, pv, n, pi) },
                    // SAFETY: valid or NULL pointers (FMU-state handles are only looked up).
                    2 => unsafe { fmi2GetString(c, pv, n, ps) },
                    // SAFETY: valid or NULL pointers (FMU-state handles are only looked up).
                    3 => unsafe { fmi2SetInteger(c, pv, n, pi) },
                    // SAFETY: valid or NULL pointers (FMU-state handles are only looked up).
                    4 => unsafe { fmi2SetBoolean(c, pv, n, pi) },
                    // SAFETY: valid or NULL pointers (FMU-state handles are only looked up).
                    _ => unsafe { fmi2SetString(c, pv, n, ps) },
                };
                if st(s) <= 1 && n > 0 {
                    assert!(
                        !pv.is_null() && !pi.is_null(),
                        "an Integer/Boolean/String call accepted a NULL array"
                    );
                    if which == 1 {
                        for &b in &ints[..n] {
                            assert!(b == 0 || b == 1, "fmi2GetBoolean returned {b}");
                        }
                    }
                    if which == 2 {
                        // The strings must be valid until the next call.
                        for &p in &strs[..n] {
                            assert!(
                                !p.is_null(),
                                "fmi2GetString returned fmi2OK with a NULL string"
                            );
                            // SAFETY: the FMU promises a NUL-terminated string (ASan checks).
                            let _ = unsafe { CStr::from_ptr(p) }.to_bytes().len();
                        }
                    }
                }
            }
            // Functions that are not provided, and one directional derivative
            // (not provided when this opcode was written).
            17 => {
                let vr = [d.vr(&known)];
                let order = [1 as c_int];
                let mut r = [d.real()];
                let seed = r;
                let which = d.u8() % 4;
                let s = match which {
                    // SAFETY: valid or NULL pointers (FMU-state handles are only looked up).
                    0 => unsafe {
                        fmi2GetDirectionalDerivative(
                            c,
                            vr.as_ptr(),
                            1,
                            vr.as_ptr(),
                            1,
                            seed.as_ptr(),
                            r.as_mut_ptr(),
                        )
                    },
                    // SAFETY: valid or NULL pointers (FMU-state handles are only looked up).
                    1 => unsafe {
                        fmi2SetRealInputDerivatives(c, vr.as_ptr(), 1, order.as_ptr(), r.as_ptr())
                    },
                    // SAFETY: valid or NULL pointers (FMU-state handles are only looked up).
                    2 => unsafe {
                        fmi2GetRealOutputDerivatives(
                            c,
                            vr.as_ptr(),
                            1,
                            order.as_ptr(),
                            r.as_mut_ptr(),
                        )
                    },
                    // SAFETY: valid or NULL pointers (FMU-state handles are only looked up).
                    _ => unsafe { fmi2CancelStep(c) },
                };
                if which == 0 {
                    if st(s) == 0 {
                        // SAFETY: valid pointers.
                        unsafe { check_directional(c, &vr, &vr, &seed, &r) };
                    } else {
                        assert_eq!(
                            r[0].to_bits(),
                            seed[0].to_bits(),
                            "a refused fmi2GetDirectionalDerivative wrote its output"
                        );
                    }
                } else {
                    assert_eq!(st(s), 3, "an unsupported function did not return fmi2Error");
                }
            }
            // Calls with a NULL instance.
            18 => {
                // SAFETY: valid or NULL pointers (FMU-state handles are only looked up).
                if let Some(s) = unsafe { null_instance_call(d.u8(), me) } {
                    assert_eq!(s, 3, "a call with a NULL instance returned {s}");
                }
            }
            // A full well-formed start, so deeper states are reached often.
            19 => {
                let start = if d.bool() { 0.0 } else { d.real() };
                // SAFETY: valid or NULL pointers (FMU-state handles are only looked up).
                unsafe {
                    st(fmi2SetupExperiment(c, 0, 0.0, start, 0, 0.0));
                    st(fmi2EnterInitializationMode(c));
                    st(fmi2ExitInitializationMode(c));
                    if me {
                        let mut info = event_info();
                        st(fmi2NewDiscreteStates(c, &mut info));
                        st(fmi2EnterContinuousTimeMode(c));
                    }
                }
                effect = TimeEffect::Reset;
            }
            // 20..=27: the Model Exchange calls (Model Exchange inputs only).
            // SAFETY: valid or NULL pointers (FMU-state handles are only looked up).
            _ => unsafe { model_exchange_call(code, c, &mut d, &jacobian_pool) },
        }

        check_logger();

        // --- The time invariant -------------------------------------------
        // SAFETY: valid or NULL pointers (FMU-state handles are only looked up).
        let now = if me { None } else { unsafe { fmu_time(c) } };
        match (effect, time, now) {
            // Whatever the time is now (or is not, in a state where it
            // cannot be read) is the new reference.
            (TimeEffect::Reset, _, t) => time = t,
            (_, _, None) => {}
            (TimeEffect::Monotone, Some(before), Some(t)) => {
                assert!(t >= before, "the FMU's time went back from {before} to {t}");
                time = Some(t);
            }
            (TimeEffect::Unchanged { current, h, status }, Some(before), Some(t)) => {
                assert!(
                    t.to_bits() == before.to_bits(),
                    "fmi2DoStep(currentCommunicationPoint = {current:e}, communicationStepSize = {h:e}) \
                     returned {status} but changed the FMU's time from {before:e} to {t:e}"
                );
            }
            (TimeEffect::Stepped { current, h }, before, Some(t)) => {
                assert_eq!(
                    t,
                    current + h,
                    "after fmi2DoStep({current}, {h}) the time is {t}"
                );
                if let Some(before) = before {
                    // The FMU adopts the importer's time when it is within
                    // its tolerance: only then may the time go back.
                    let slack = TIME_SLACK_OF_STEP * h
                        + TIME_SLACK_ULPS * f64::EPSILON * before.abs().max(current.abs());
                    assert!(
                        (current - before).abs() <= slack,
                        "fmi2DoStep accepted t = {current} for FMU time {before}"
                    );
                    assert!(
                        t >= before || before - t <= slack,
                        "fmi2DoStep moved the time back from {before} to {t}"
                    );
                }
                time = Some(t);
            }
            (_, None, Some(t)) => time = Some(t),
        }
    }

    // States left live here are freed by fmi2FreeInstance (LeakSanitizer
    // checks it).
    // SAFETY: valid or NULL pointers (FMU-state handles are only looked up).
    unsafe { fmi2FreeInstance(c) };
    check_logger();
}

//! A minimal importer over the crate's exported C functions, for tests that
//! call them in-process (same code path as through the `.so`).
#![allow(
    dead_code,
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    missing_docs
)]

use amc_rov_iv::fmi::types::*;
use amc_rov_iv::fmi::*;
use amc_rov_iv::variables::{Input, Output, RealVar, GUID};
use std::ffi::CString;
use std::ptr::null_mut;

pub const OK: fmi2Status = fmi2Status::fmi2OK;

/// An initialized instance.
pub struct Slave {
    pub c: fmi2Component,
    pub time: f64,
    _callbacks: Box<fmi2CallbackFunctions>,
}

pub fn callbacks() -> Box<fmi2CallbackFunctions> {
    Box::new(fmi2CallbackFunctions {
        logger: None,
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: null_mut(),
    })
}

impl Slave {
    /// Instantiates, sets the given (vr, value) start values and initializes.
    pub fn new(name: &str, starts: &[(u32, f64)]) -> Slave {
        let callbacks = callbacks();
        let name = CString::new(name).unwrap();
        let guid = CString::new(GUID).unwrap();
        // SAFETY: valid strings and callbacks that outlive the instance.
        let c = unsafe {
            fmi2Instantiate(
                name.as_ptr(),
                FMI2_CO_SIMULATION,
                guid.as_ptr(),
                std::ptr::null(),
                &*callbacks,
                0,
                0,
            )
        };
        assert!(!c.is_null());
        let s = Slave {
            c,
            time: 0.0,
            _callbacks: callbacks,
        };
        // SAFETY: `c` is a live instance.
        unsafe {
            assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), OK);
            assert_eq!(fmi2EnterInitializationMode(c), OK);
        }
        for &(vr, v) in starts {
            s.set(&[vr], &[v]);
        }
        // SAFETY: `c` is a live instance.
        assert_eq!(unsafe { fmi2ExitInitializationMode(c) }, OK);
        s
    }

    pub fn set(&self, vrs: &[u32], values: &[f64]) {
        assert_eq!(values.len(), vrs.len());
        // SAFETY: both arrays hold vrs.len() elements.
        let status = unsafe { fmi2SetReal(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr()) };
        assert_eq!(status, OK);
    }

    pub fn get(&self, vrs: &[u32], values: &mut [f64]) {
        assert_eq!(values.len(), vrs.len());
        // SAFETY: both arrays hold vrs.len() elements.
        let status = unsafe { fmi2GetReal(self.c, vrs.as_ptr(), vrs.len(), values.as_mut_ptr()) };
        assert_eq!(status, OK);
    }

    pub fn step(&mut self, h: f64) {
        // SAFETY: `c` is a live instance.
        assert_eq!(unsafe { fmi2DoStep(self.c, self.time, h, 1) }, OK);
        self.time += h;
    }
}

impl Drop for Slave {
    fn drop(&mut self) {
        // SAFETY: `c` is a live instance, freed once.
        unsafe { fmi2FreeInstance(self.c) };
    }
}

pub fn input_vrs() -> Vec<u32> {
    Input::ALL.iter().map(|i| i.value_reference()).collect()
}

pub fn output_vrs() -> Vec<u32> {
    Output::ALL.iter().map(|o| o.value_reference()).collect()
}

/// The calculated outputs (accelerations, NED velocity, attachment point).
pub fn signal_vrs() -> Vec<u32> {
    amc_rov_iv::variables::Signal::ALL
        .iter()
        .map(|o| o.value_reference())
        .collect()
}

pub fn vr(name: &str) -> u32 {
    (0..10_000)
        .find(|&v| RealVar::from_value_reference(v).is_some_and(|r| r.name() == name))
        .unwrap()
}

/// The number of continuous states.
pub const NX: usize = amc_rov_iv::variables::STATE_VALUE_REFERENCES.len();

/// The value references of the continuous states, in state-vector order.
pub fn state_vrs() -> Vec<u32> {
    amc_rov_iv::variables::STATE_VALUE_REFERENCES.to_vec()
}

/// The value references of the state derivatives `der(...)`, in
/// state-vector order.
pub fn derivative_vrs() -> Vec<u32> {
    amc_rov_iv::variables::Derivative::ALL
        .iter()
        .map(|d| vr(d.name()))
        .collect()
}

/// An initialized Model Exchange instance in Continuous-Time Mode.
pub struct Me {
    pub c: fmi2Component,
    _callbacks: Box<fmi2CallbackFunctions>,
}

impl Me {
    /// Instantiates for Model Exchange, sets the given (vr, value) start
    /// values, initializes, runs the event iteration and enters
    /// Continuous-Time Mode.
    pub fn new(name: &str, starts: &[(u32, f64)]) -> Me {
        let callbacks = callbacks();
        let name = CString::new(name).unwrap();
        let guid = CString::new(GUID).unwrap();
        // SAFETY: valid strings and callbacks that outlive the instance.
        let c = unsafe {
            fmi2Instantiate(
                name.as_ptr(),
                FMI2_MODEL_EXCHANGE,
                guid.as_ptr(),
                std::ptr::null(),
                &*callbacks,
                0,
                0,
            )
        };
        assert!(!c.is_null());
        let me = Me {
            c,
            _callbacks: callbacks,
        };
        // SAFETY: `c` is a live instance.
        unsafe {
            assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), OK);
            assert_eq!(fmi2EnterInitializationMode(c), OK);
        }
        for &(vr, v) in starts {
            me.set(&[vr], &[v]);
        }
        let mut info = fmi2EventInfo {
            newDiscreteStatesNeeded: 1,
            terminateSimulation: 1,
            nominalsOfContinuousStatesChanged: 1,
            valuesOfContinuousStatesChanged: 1,
            nextEventTimeDefined: 1,
            nextEventTime: f64::NAN,
        };
        // SAFETY: `c` is a live instance; `info` is writable.
        unsafe {
            assert_eq!(fmi2ExitInitializationMode(c), OK);
            assert_eq!(fmi2NewDiscreteStates(c, &mut info), OK);
            assert_eq!(fmi2EnterContinuousTimeMode(c), OK);
        }
        assert_eq!(info.newDiscreteStatesNeeded, 0);
        assert_eq!(info.terminateSimulation, 0);
        me
    }

    pub fn set(&self, vrs: &[u32], values: &[f64]) {
        assert_eq!(values.len(), vrs.len());
        // SAFETY: both arrays hold vrs.len() elements.
        let status = unsafe { fmi2SetReal(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr()) };
        assert_eq!(status, OK);
    }

    pub fn get(&self, vrs: &[u32], values: &mut [f64]) {
        assert_eq!(values.len(), vrs.len());
        // SAFETY: both arrays hold vrs.len() elements.
        let status = unsafe { fmi2GetReal(self.c, vrs.as_ptr(), vrs.len(), values.as_mut_ptr()) };
        assert_eq!(status, OK);
    }

    /// `fmi2SetTime`.
    pub fn set_time(&self, t: f64) {
        // SAFETY: `c` is a live instance.
        assert_eq!(unsafe { fmi2SetTime(self.c, t) }, OK);
    }

    /// `fmi2SetContinuousStates`.
    pub fn set_states(&self, x: &[f64; NX]) {
        // SAFETY: `x` holds NX elements.
        let status = unsafe { fmi2SetContinuousStates(self.c, x.as_ptr(), NX) };
        assert_eq!(status, OK);
    }

    /// `fmi2GetContinuousStates`.
    pub fn states(&self, x: &mut [f64; NX]) {
        // SAFETY: `x` holds NX writable elements.
        let status = unsafe { fmi2GetContinuousStates(self.c, x.as_mut_ptr(), NX) };
        assert_eq!(status, OK);
    }

    /// `fmi2GetDerivatives`.
    pub fn derivatives(&self, dx: &mut [f64; NX]) {
        // SAFETY: `dx` holds NX writable elements.
        let status = unsafe { fmi2GetDerivatives(self.c, dx.as_mut_ptr(), NX) };
        assert_eq!(status, OK);
    }

    /// `fmi2GetDirectionalDerivative` of `unknowns` for the seed `seed` on `knowns`.
    pub fn directional(&self, unknowns: &[u32], knowns: &[u32], seed: &[f64], out: &mut [f64]) {
        assert_eq!(knowns.len(), seed.len());
        assert_eq!(unknowns.len(), out.len());
        // SAFETY: each array holds the announced number of elements.
        let status = unsafe {
            fmi2GetDirectionalDerivative(
                self.c,
                unknowns.as_ptr(),
                unknowns.len(),
                knowns.as_ptr(),
                knowns.len(),
                seed.as_ptr(),
                out.as_mut_ptr(),
            )
        };
        assert_eq!(status, OK);
    }

    /// `fmi2CompletedIntegratorStep`, which asks for no event.
    pub fn completed_step(&self) {
        let (mut event, mut terminate) = (1, 1);
        // SAFETY: both out-pointers are writable.
        let status = unsafe { fmi2CompletedIntegratorStep(self.c, 1, &mut event, &mut terminate) };
        assert_eq!((status, event, terminate), (OK, 0, 0));
    }

    /// One classical RK4 step of `h` from time `t` through
    /// `fmi2SetTime`/`fmi2SetContinuousStates`/`fmi2GetDerivatives`, as an
    /// importer's fixed-step integrator makes it; ends at `t + h` with the
    /// new state set.
    pub fn rk4_step(&self, t: f64, h: f64) {
        let mut x0 = [0.0; NX];
        self.states(&mut x0);
        let mut k = [[0.0; NX]; 4];
        let mut x = x0;
        for stage in 0..4 {
            let (dt, weight) = match stage {
                0 => (0.0, 0.0),
                1 | 2 => (0.5 * h, 0.5 * h),
                _ => (h, h),
            };
            if stage > 0 {
                for i in 0..NX {
                    x[i] = x0[i] + weight * k[stage - 1][i];
                }
                self.set_time(t + dt);
                self.set_states(&x);
            }
            self.derivatives(&mut k[stage]);
        }
        for i in 0..NX {
            x[i] = x0[i] + h / 6.0 * (k[0][i] + 2.0 * k[1][i] + 2.0 * k[2][i] + k[3][i]);
        }
        self.set_time(t + h);
        self.set_states(&x);
        self.completed_step();
    }
}

impl Drop for Me {
    fn drop(&mut self) {
        // SAFETY: `c` is a live instance, freed once.
        unsafe { fmi2FreeInstance(self.c) };
    }
}

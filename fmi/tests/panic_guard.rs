//! A panic inside an FMI call is caught, and so is a second panic while the
//! first is being reported (issue 15): the call returns `Error`, the instance
//! is in state Error, and nothing unwinds into the importer.
//!
//! The model's step panics with a payload whose `Drop` panics again, so the
//! second panic happens after the first was caught, while the guard reports
//! it. The functions are called as Rust functions here (the exported
//! `extern "C"` wrappers would abort the test process on an escaping panic),
//! so a panic that escaped the guard would fail the test.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    non_snake_case,
    missing_docs
)]

use fmi_export::fmi2::ffi as f2;
use fmi_export::fmi2::types::*;
use fmi_export::fmi3::ffi as f3;
use fmi_export::fmi3::types::*;
use fmi_export::{Model, StepFailure, VarType, Variable};
use std::ffi::CString;
use std::path::Path;
use std::ptr::{null, null_mut};

/// A panic payload whose destructor panics: the second panic.
struct Bomb;
impl Drop for Bomb {
    fn drop(&mut self) {
        panic!("second panic, while the first was reported");
    }
}

/// The smallest model: no variables, a step that panics with a [`Bomb`].
#[derive(Clone, Debug)]
struct Panicky;

impl Model for Panicky {
    const MODEL_IDENTIFIER: &'static str = "panicky";
    const GUID: &'static str = "{panic-guard-test}";
    const STATE_MAGIC: [u8; 8] = *b"PANICKY0";
    const VARIABLES_SUMMARY: &'static str = "none";
    type Snapshot = ();
    fn new() -> Self {
        Panicky
    }
    fn variable(_: VarType, _: u32) -> Option<Variable> {
        None
    }
    fn get_real(&self, _: u32) -> f64 {
        0.0
    }
    fn set_real(&mut self, _: u32, _: f64) -> Result<Vec<String>, String> {
        Ok(Vec::new())
    }
    fn get_integer(&self, _: u32) -> i32 {
        0
    }
    fn set_integer(&mut self, _: u32, _: i32) {}
    fn get_string(&self, _: u32) -> String {
        String::new()
    }
    fn set_string(&mut self, _: u32, _: &str) {}
    fn time(&self) -> f64 {
        0.0
    }
    fn setup_experiment(&mut self, _: f64, _: Option<f64>) {}
    fn initialize(&mut self, _: Option<&Path>) -> Result<Vec<String>, String> {
        Ok(Vec::new())
    }
    fn step(&mut self, _: f64, _: f64) -> Result<(), StepFailure> {
        std::panic::panic_any(Bomb)
    }
    fn snapshot(&self) {}
    fn restore(&mut self, _: &(), _: bool) -> Result<(), String> {
        Ok(())
    }
    fn encode(_: &(), _: &mut Vec<u8>) {}
    fn decode(_: &[u8]) -> Result<(), String> {
        Ok(())
    }
}

#[test]
fn fmi2_second_panic_while_reporting_the_first_is_caught() {
    let name = CString::new("p").unwrap();
    let guid = CString::new(Panicky::GUID).unwrap();
    let callbacks = fmi2CallbackFunctions {
        logger: None,
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: null_mut(),
    };
    // SAFETY: valid strings and callbacks that outlive the instance.
    unsafe {
        let c = f2::fmi2Instantiate::<Panicky>(
            name.as_ptr(),
            FMI2_CO_SIMULATION,
            guid.as_ptr(),
            null(),
            &callbacks,
            FMI2_FALSE,
            FMI2_FALSE,
        );
        assert!(!c.is_null());
        assert_eq!(
            f2::fmi2EnterInitializationMode::<Panicky>(c),
            fmi2Status::fmi2OK
        );
        assert_eq!(
            f2::fmi2ExitInitializationMode::<Panicky>(c),
            fmi2Status::fmi2OK
        );
        assert_eq!(
            f2::fmi2DoStep::<Panicky>(c, 0.0, 0.1, FMI2_TRUE),
            fmi2Status::fmi2Error
        );
        // The instance was marked failed before the second panic: the next
        // step is refused by the calling-sequence check, without panicking.
        assert_eq!(
            f2::fmi2DoStep::<Panicky>(c, 0.0, 0.1, FMI2_TRUE),
            fmi2Status::fmi2Error
        );
        f2::fmi2FreeInstance::<Panicky>(c);
    }
}

#[test]
fn fmi3_second_panic_while_reporting_the_first_is_caught() {
    let name = CString::new("p").unwrap();
    let token = CString::new(Panicky::GUID).unwrap();
    // SAFETY: valid strings; no callbacks.
    unsafe {
        let c = f3::fmi3InstantiateCoSimulation::<Panicky>(
            name.as_ptr(),
            token.as_ptr(),
            null(),
            FMI3_FALSE,
            FMI3_FALSE,
            FMI3_FALSE,
            FMI3_FALSE,
            null(),
            0,
            null_mut(),
            None,
            None,
        );
        assert!(!c.is_null());
        assert_eq!(
            f3::fmi3EnterInitializationMode::<Panicky>(c, FMI3_FALSE, 0.0, 0.0, FMI3_FALSE, 0.0),
            fmi3Status::fmi3OK
        );
        assert_eq!(
            f3::fmi3ExitInitializationMode::<Panicky>(c),
            fmi3Status::fmi3OK
        );
        let (mut event, mut terminate, mut early, mut last) =
            (FMI3_FALSE, FMI3_FALSE, FMI3_FALSE, 0.0);
        let mut step = || {
            f3::fmi3DoStep::<Panicky>(
                c,
                0.0,
                0.1,
                FMI3_TRUE,
                &mut event,
                &mut terminate,
                &mut early,
                &mut last,
            )
        };
        assert_eq!(step(), fmi3Status::fmi3Error);
        assert_eq!(step(), fmi3Status::fmi3Error);
        f3::fmi3FreeInstance::<Panicky>(c);
    }
}

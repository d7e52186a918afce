//! Calling sequences the standards rule on, for every FMU × interface ×
//! FMI version (Model Exchange cases for the FMUs that offer it):
//!
//! * after any call returned Error the instance refuses to simulate on
//!   (FMI 2.0.4 §2.1.3, FMI 3.0 §2.2.3: "the simulation must not be
//!   continued") until `Reset`, which makes it usable again;
//! * with `loggingOn = false` the logger is called for errors only (FMI 3.0
//!   §2.3.1, followed in both versions); with it on, warnings are logged too;
//! * Model Exchange `SetTime`: refused in Event Mode, before the start time,
//!   before the last event, and behind the last (FMI 2.0.4 §3.2.2) or the
//!   second-last (FMI 3.0 §3.2.1) completed integrator step; accepted back to
//!   exactly that bound.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

use fmi_conformance::fmi2::Library2;
use fmi_conformance::fmi3::Library3;
use fmi_conformance::{fmus, logged, Fmu, Importer, Interface, ERROR, OK, WARNING};

/// Every FMU × interface × version, each case given a fresh instance maker.
fn for_every_instance(
    mut case: impl for<'a> FnMut(&'a Fmu, Interface, &'a dyn Fn(bool) -> Box<dyn Importer + 'a>),
) {
    for fmu in fmus().unwrap() {
        let lib2 = Library2::load(&fmu).unwrap();
        let lib3 = Library3::load(&fmu).unwrap();
        for interface in fmu.interfaces() {
            case(&fmu, interface, &|logging| {
                Box::new(lib2.instantiate(interface, logging))
            });
            case(&fmu, interface, &|logging| {
                Box::new(lib3.instantiate(interface, logging))
            });
        }
    }
}

fn initialize(inst: &dyn Importer) -> i32 {
    inst.enter_initialization().max(inst.exit_initialization())
}

/// One step of the interface: `DoStep` or `GetDerivatives`.
fn step(inst: &dyn Importer, fmu: &Fmu, interface: Interface) -> i32 {
    match interface {
        Interface::CoSimulation => inst.do_step(0.0, fmu.step_size()),
        Interface::ModelExchange => inst.derivatives(fmu.continuous_states()).0,
    }
}

/// The first input of the FMU (every FMU has one).
fn first_input(fmu: &Fmu) -> u32 {
    fmu.md
        .variables()
        .iter()
        .find(|v| v.causality() == "input" && v.real.is_some())
        .map(|v| v.value_reference)
        .unwrap()
}

#[test]
fn after_an_error_nothing_simulates_until_reset() {
    let mut instances = 0;
    for_every_instance(|fmu, interface, make| {
        let inst = make(true);
        let label = format!("{} {interface:?} FMI {}", fmu.id(), inst.version());
        assert!(initialize(&*inst) <= WARNING, "{label}");
        assert_eq!(step(&*inst, fmu, interface), OK, "{label}: the first step");
        // A refused value: the instance is unchanged, but the standard says
        // the simulation must not go on.
        assert_eq!(inst.set_real(first_input(fmu), f64::NAN), ERROR, "{label}");
        assert!(
            logged(inst.log(), ERROR, "state Error"),
            "{label}: {:?}",
            inst.log()
        );
        let before = inst.log().borrow().len();
        // Co-Simulation cannot step; Model Exchange cannot advance time (its
        // derivatives stay readable, for debugging, as the state tables allow).
        let advance = match interface {
            Interface::CoSimulation => step(&*inst, fmu, interface),
            Interface::ModelExchange => inst.set_time(0.01),
        };
        assert_eq!(advance, ERROR, "{label}: advancing after an error");
        assert_eq!(
            inst.set_real(first_input(fmu), 0.0),
            ERROR,
            "{label}: a set after an error"
        );
        let log = inst.log().borrow();
        assert!(
            log[before..]
                .iter()
                .any(|(s, _, m)| *s == ERROR && m.contains("state Error")),
            "{label}: the refusals say why: {:?}",
            &log[before..]
        );
        drop(log);
        // Values stay readable for debugging.
        assert_eq!(
            inst.get_reals(&[first_input(fmu)]).0,
            OK,
            "{label}: reading after an error"
        );
        assert_eq!(inst.reset(), OK, "{label}");
        assert!(
            initialize(&*inst) <= WARNING,
            "{label}: initialization after Reset"
        );
        assert_eq!(
            step(&*inst, fmu, interface),
            OK,
            "{label}: a step after Reset"
        );
        instances += 1;
    });
    assert!(instances >= 10, "{instances} instances");
}

#[test]
fn with_logging_off_only_errors_are_logged() {
    for_every_instance(|fmu, interface, make| {
        let quiet = make(false);
        let label = format!("{} {interface:?} FMI {}", fmu.id(), quiet.version());
        assert!(initialize(&*quiet) <= WARNING, "{label}");
        assert_eq!(step(&*quiet, fmu, interface), OK, "{label}");
        assert!(
            quiet.log().borrow().is_empty(),
            "{label}: {:?}",
            quiet.log()
        );
        assert_eq!(
            quiet.set_real(first_input(fmu), f64::INFINITY),
            ERROR,
            "{label}"
        );
        let log = quiet.log().borrow();
        assert!(
            !log.is_empty(),
            "{label}: an error is logged even with logging off"
        );
        assert!(
            log.iter().all(|(s, _, _)| *s == ERROR),
            "{label}: only errors: {log:?}"
        );
    });
}

/// A warning every version gives: the plant normalizes a thruster direction
/// that is not a unit vector, and says so at initialization.
#[test]
fn warnings_are_logged_only_with_logging_on() {
    for fmu in fmus()
        .unwrap()
        .into_iter()
        .filter(|f| f.id() == "amc_rov_iv")
    {
        let dx = fmu
            .md
            .variables()
            .iter()
            .find(|v| v.name == "t1_dx")
            .unwrap()
            .value_reference;
        let lib2 = Library2::load(&fmu).unwrap();
        let lib3 = Library3::load(&fmu).unwrap();
        for logging in [false, true] {
            let instances: [Box<dyn Importer + '_>; 2] = [
                Box::new(lib2.instantiate(Interface::CoSimulation, logging)),
                Box::new(lib3.instantiate(Interface::CoSimulation, logging)),
            ];
            for inst in instances {
                assert_eq!(inst.enter_initialization(), OK);
                assert_eq!(inst.set_real(dx, 2.0), OK);
                assert_eq!(
                    inst.exit_initialization(),
                    WARNING,
                    "FMI {}",
                    inst.version()
                );
                assert_eq!(
                    logged(inst.log(), WARNING, "t1"),
                    logging,
                    "FMI {} loggingOn = {logging}: {:?}",
                    inst.version(),
                    inst.log()
                );
            }
        }
    }
}

#[test]
fn model_exchange_set_time_goes_back_only_as_far_as_the_standard_allows() {
    let mut checked = 0;
    for_every_instance(|_fmu, interface, make| {
        if interface != Interface::ModelExchange {
            return;
        }
        let fresh = || {
            let inst = make(true);
            assert!(initialize(&*inst) <= WARNING);
            inst
        };
        let inst = fresh();
        let v = inst.version();
        // Before the start time.
        assert_eq!(inst.set_time(-0.01), ERROR, "FMI {v}");
        assert!(
            logged(inst.log(), ERROR, "start time"),
            "FMI {v}: {:?}",
            inst.log()
        );

        // Two completed steps, at 0.1 and 0.2.
        let inst = fresh();
        for t in [0.1, 0.2] {
            assert_eq!(inst.set_time(t), OK, "FMI {v}");
            assert_eq!(inst.completed_integrator_step(), OK, "FMI {v}");
        }
        // FMI 2.0: not behind the last completed step; FMI 3.0: not behind the second-last.
        let (bound, behind) = if v == "2.0" { (0.2, 0.15) } else { (0.1, 0.05) };
        assert_eq!(
            inst.set_time(bound),
            OK,
            "FMI {v}: back to the bound itself"
        );
        assert_eq!(inst.set_time(0.3), OK, "FMI {v}");
        assert_eq!(
            inst.set_time(behind),
            ERROR,
            "FMI {v}: behind the bound {bound}"
        );
        assert!(
            logged(inst.log(), ERROR, "CompletedIntegratorStep"),
            "FMI {v}: {:?}",
            inst.log()
        );

        // Not before the last event, and not in Event Mode at all.
        let inst = fresh();
        assert_eq!(inst.set_time(0.3), OK);
        assert_eq!(inst.enter_event_mode(), OK);
        assert_eq!(inst.set_time(0.35), ERROR, "FMI {v}: SetTime in Event Mode");
        let inst = fresh();
        assert_eq!(inst.set_time(0.3), OK);
        assert_eq!(inst.enter_event_mode(), OK);
        assert_eq!(inst.leave_event_mode(), OK);
        assert_eq!(
            inst.set_time(0.29),
            ERROR,
            "FMI {v}: before the last event at 0.3"
        );
        assert!(
            logged(inst.log(), ERROR, "last event"),
            "FMI {v}: {:?}",
            inst.log()
        );
        let inst = fresh();
        assert_eq!(inst.set_time(0.3), OK);
        assert_eq!(inst.enter_event_mode(), OK);
        assert_eq!(inst.leave_event_mode(), OK);
        assert_eq!(inst.set_time(0.3), OK, "FMI {v}: at the event itself");
        checked += 1;
    });
    assert!(checked >= 2, "{checked} Model Exchange instances");
}

//! The hardening cases of every FMU, generated from its model description:
//! every input, every tunable parameter and every fixed parameter of type
//! Real or Integer, in every interface the FMU offers, through FMI 2.0 and
//! FMI 3.0, gets
//!
//! * the values the FMU must refuse — NaN, ±Inf, and (where a range is
//!   declared: for every input and tunable parameter, by the build-time
//!   check) a value above `max` and one below `min` — before initialization
//!   and, for inputs and tunable parameters, after it: the call must return
//!   Error, log an error naming the variable, and leave an instance that
//!   `Reset` makes usable again (a fresh initialization and step succeed);
//! * the extreme values it must take — `min` and `max`, or ±1e300 where no
//!   range is declared — followed by initialization and steps (Co-Simulation:
//!   `DoStep`; Model Exchange: `SetTime`, `GetDerivatives`,
//!   `CompletedIntegratorStep`): each call may refuse (Error, with a log
//!   line), but none may answer OK while a value it hands out, or any Real
//!   variable read right after it, is not finite.
//!
//! A port added tomorrow is in these cases the day it is added: its range is
//! required by the build and read here from the XML. The counts per FMU are
//! printed and written to `target/conformance/hardening.json` for
//! docs/reliability.md (`make reliability`).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

use fmi_conformance::fmi2::Library2;
use fmi_conformance::fmi3::Library3;
use fmi_conformance::{fmus, logged, Fmu, Importer, Interface, ERROR, OK, WARNING};
use fmi_model_description::ScalarVariable;
use std::fmt::Write as _;

/// Steps run after an extreme value is set.
const STEPS: usize = 4;

/// The tally of one FMU × interface × version.
#[derive(Default)]
struct Tally {
    cases: usize,
    wrong: Vec<String>,
}

impl Tally {
    fn check(&mut self, ok: bool, what: impl FnOnce() -> String) {
        self.cases += 1;
        if !ok {
            self.wrong.push(what());
        }
    }
}

/// The variables whose values the importer sets: every Real or Integer
/// input and parameter.
fn settable(fmu: &Fmu) -> Vec<&ScalarVariable> {
    fmu.md
        .variables()
        .iter()
        .filter(|v| matches!(v.causality(), "input" | "parameter"))
        .filter(|v| v.real.is_some() || v.integer.is_some())
        .collect()
}

/// The values `v` must refuse, with a label each.
fn refused_values(v: &ScalarVariable) -> Vec<(String, f64)> {
    let range = v.range().ok().flatten();
    let mut values = Vec::new();
    if v.real.is_some() {
        values.extend([
            ("NaN".to_string(), f64::NAN),
            ("+Inf".to_string(), f64::INFINITY),
            ("-Inf".to_string(), f64::NEG_INFINITY),
        ]);
    }
    if let Some(r) = range {
        let int = v.integer.is_some();
        if r.max.is_finite() && (!int || r.max < f64::from(i32::MAX)) {
            let above = if int {
                r.max + 1.0
            } else {
                r.max + r.max.abs().max(1.0)
            };
            values.push((format!("above max {}", r.max), above));
        }
        if r.min.is_finite() && (!int || r.min > f64::from(i32::MIN)) {
            let below = if int {
                r.min - 1.0
            } else {
                r.min - r.min.abs().max(1.0)
            };
            values.push((format!("below min {}", r.min), below));
        }
    }
    values
}

/// The extreme values `v` may take.
fn extreme_values(v: &ScalarVariable) -> Vec<f64> {
    match v.range().ok().flatten() {
        Some(r) if r.min.is_finite() && r.max.is_finite() => vec![r.min, r.max],
        _ if v.integer.is_some() => vec![f64::from(i32::MIN), f64::from(i32::MAX)],
        Some(r) => [r.min, r.max, -1e300, 1e300]
            .into_iter()
            .filter(|x| x.is_finite() && (r.min..=r.max).contains(x))
            .collect(),
        None => vec![-1e300, 1e300],
    }
}

fn set(inst: &dyn Importer, v: &ScalarVariable, value: f64) -> i32 {
    if v.integer.is_some() {
        inst.set_integer(v.value_reference, value as i32)
    } else {
        inst.set_real(v.value_reference, value)
    }
}

/// Sets `v` on an initialized instance where the standard allows it: inputs
/// at once, parameters of a Model Exchange instance in Event Mode (which the
/// instance is then left in).
fn set_after_initialization(
    inst: &dyn Importer,
    v: &ScalarVariable,
    value: f64,
    interface: Interface,
) -> i32 {
    if interface == Interface::ModelExchange && v.causality() == "parameter" {
        let e = inst.enter_event_mode();
        if e > WARNING {
            return e;
        }
    }
    set(inst, v, value)
}

fn is_tunable_or_input(v: &ScalarVariable) -> bool {
    v.is_input_or_tunable()
}

/// Brings a fresh instance to the initialized state (CS: ready to step; ME:
/// Continuous-Time Mode); the status of the worst call.
fn initialize(inst: &dyn Importer) -> i32 {
    let a = inst.enter_initialization();
    if a > WARNING {
        return a;
    }
    a.max(inst.exit_initialization())
}

/// Whether every Real variable can be read, OK and finite; else why not.
fn all_reals_finite(inst: &dyn Importer, fmu: &Fmu) -> Result<(), String> {
    let vrs = fmu.real_value_references();
    let (status, values) = inst.get_reals(&vrs);
    if status > WARNING {
        return Err(format!("GetReal of every Real variable returned {status}"));
    }
    match values.iter().position(|x| !x.is_finite()) {
        None => Ok(()),
        Some(i) => Err(format!(
            "GetReal answered {status} with value reference {} = {}",
            vrs[i], values[i]
        )),
    }
}

/// Runs the steps after an extreme value and checks the rule: no call
/// answers OK while a value it hands out, or any Real variable right after
/// it, is not finite. An Error ends the run (it must have been logged).
fn steps_keep_the_rule(inst: &dyn Importer, fmu: &Fmu, interface: Interface) -> Result<(), String> {
    let h = fmu.step_size();
    let nx = fmu.continuous_states();
    for k in 0..STEPS {
        let t = k as f64 * h;
        let status = match interface {
            Interface::CoSimulation => inst.do_step(t, h),
            Interface::ModelExchange => {
                let (s, dx) = inst.derivatives(nx);
                if s <= WARNING {
                    if let Some(i) = dx.iter().position(|x| !x.is_finite()) {
                        return Err(format!(
                            "GetDerivatives answered {s} with derivative {i} = {}",
                            dx[i]
                        ));
                    }
                    // One explicit Euler step, as a simple importer takes it.
                    let (sx, x) = inst.continuous_states(nx);
                    if sx > WARNING {
                        return check_logged(inst, sx, "GetContinuousStates");
                    }
                    let next: Vec<f64> = x.iter().zip(&dx).map(|(x, d)| x + h * d).collect();
                    let st = inst.set_time(t + h);
                    let sc = if st <= WARNING {
                        inst.set_continuous_states(&next)
                    } else {
                        st
                    };
                    let done = if sc <= WARNING {
                        inst.completed_integrator_step()
                    } else {
                        sc
                    };
                    s.max(done)
                } else {
                    s
                }
            }
        };
        if status > WARNING {
            return check_logged(inst, status, "a step");
        }
        all_reals_finite(inst, fmu)?;
    }
    Ok(())
}

/// An Error must come with an error message in the log.
fn check_logged(inst: &dyn Importer, status: i32, what: &str) -> Result<(), String> {
    if status == ERROR && logged(inst.log(), ERROR, "") {
        Ok(())
    } else {
        Err(format!("{what} returned {status} without an error message"))
    }
}

/// After a refusal: `Reset` is OK, and a fresh initialization and one step succeed.
fn usable_after_reset(inst: &dyn Importer, fmu: &Fmu, interface: Interface) -> Result<(), String> {
    let r = inst.reset();
    if r != OK {
        return Err(format!("Reset returned {r}"));
    }
    let i = initialize(inst);
    if i > WARNING {
        return Err(format!("initialization after Reset returned {i}"));
    }
    let s = match interface {
        Interface::CoSimulation => inst.do_step(0.0, fmu.step_size()),
        Interface::ModelExchange => inst.derivatives(fmu.continuous_states()).0,
    };
    if s > WARNING {
        return Err(format!("the first step after Reset returned {s}"));
    }
    all_reals_finite(inst, fmu)
}

/// Every case for one FMU, one interface, one version; `make` makes a fresh
/// instance (logging on).
fn harden<'a, I: Importer + 'a>(fmu: &Fmu, interface: Interface, make: impl Fn() -> I) -> Tally {
    let mut tally = Tally::default();
    let label = |inst: &I, v: &ScalarVariable, what: &str| {
        format!(
            "{} {:?} FMI {}: {} {what}",
            fmu.id(),
            interface,
            inst.version(),
            v.name
        )
    };
    for v in settable(fmu) {
        let after_init = is_tunable_or_input(v);
        for (what, value) in refused_values(v) {
            for initialized in [false, true] {
                if initialized && !after_init {
                    continue;
                }
                let inst = make();
                assert!(inst.is_live(), "{} did not instantiate", fmu.id());
                if initialized {
                    let i = initialize(&inst);
                    assert!(
                        i <= WARNING,
                        "{}: initialization returned {i}: {:?}",
                        fmu.id(),
                        inst.log()
                    );
                }
                let status = if initialized {
                    set_after_initialization(&inst, v, value, interface)
                } else {
                    set(&inst, v, value)
                };
                let named = logged(inst.log(), ERROR, &v.name);
                let when = if initialized {
                    "after initialization"
                } else {
                    "before initialization"
                };
                tally.check(status == ERROR && named, || {
                    label(
                        &inst,
                        v,
                        &format!(
                            "= {what} {when}: status {status}, error naming it logged: {named}"
                        ),
                    )
                });
                let usable = usable_after_reset(&inst, fmu, interface);
                tally.check(usable.is_ok(), || {
                    label(
                        &inst,
                        v,
                        &format!("= {what} {when}: not usable after Reset: {usable:?}"),
                    )
                });
            }
        }
        for value in extreme_values(v) {
            let inst = make();
            let status = if after_init {
                let i = initialize(&inst);
                assert!(i <= WARNING, "{}: initialization returned {i}", fmu.id());
                let s = set_after_initialization(&inst, v, value, interface);
                if s <= WARNING
                    && interface == Interface::ModelExchange
                    && v.causality() == "parameter"
                {
                    s.max(inst.leave_event_mode())
                } else {
                    s
                }
            } else {
                let e = inst.enter_initialization();
                let s = set(&inst, v, value);
                if s <= WARNING && e <= WARNING {
                    s.max(inst.exit_initialization())
                } else {
                    s.max(e)
                }
            };
            let result = if status > WARNING {
                check_logged(&inst, status, "setting it or initializing")
            } else {
                all_reals_finite(&inst, fmu)
                    .and_then(|()| steps_keep_the_rule(&inst, fmu, interface))
            };
            tally.check(result.is_ok(), || {
                label(&inst, v, &format!("= {value}: {result:?}"))
            });
        }
    }
    tally
}

#[test]
fn every_input_and_parameter_of_every_fmu_is_hardened() {
    let fmus = fmus().unwrap();
    assert!(fmus.len() >= 5, "found only {} FMUs", fmus.len());
    let mut report = String::new();
    let mut wrong = Vec::new();
    let mut json = Vec::new();
    for fmu in &fmus {
        let lib2 = Library2::load(fmu).unwrap();
        let lib3 = Library3::load(fmu).unwrap();
        for interface in fmu.interfaces() {
            for (version, tally) in [
                (
                    "2.0",
                    harden(fmu, interface, || lib2.instantiate(interface, true)),
                ),
                (
                    "3.0",
                    harden(fmu, interface, || lib3.instantiate(interface, true)),
                ),
            ] {
                writeln!(
                    report,
                    "{:<16} {:<14} FMI {version}: {:>5} cases, {} wrong",
                    fmu.id(),
                    format!("{interface:?}"),
                    tally.cases,
                    tally.wrong.len()
                )
                .unwrap();
                json.push(format!(
                    "{{\"fmu\": \"{}\", \"interface\": \"{interface:?}\", \"fmi\": \"{version}\", \"cases\": {}, \"wrong\": {}}}",
                    fmu.id(),
                    tally.cases,
                    tally.wrong.len()
                ));
                wrong.extend(tally.wrong);
            }
        }
    }
    println!("{report}");
    let out = fmi_conformance::workspace_root().join("target/conformance");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(
        out.join("hardening.json"),
        format!("[\n  {}\n]\n", json.join(",\n  ")),
    )
    .unwrap();
    assert!(
        wrong.is_empty(),
        "{} wrong answers:\n{}",
        wrong.len(),
        wrong
            .iter()
            .take(60)
            .cloned()
            .collect::<Vec<_>>()
            .join("\n")
    );
}

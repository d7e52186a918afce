"""The controller FMU dist/amc_rov_pid.fmu against its binding interface.

The interface (/work/notes/controller_interface.md, issue 6) fixes names, value references,
types, causalities and variabilities; these tests check the model description declares
exactly that, that fmpy's validator finds no problem (the library function and the
``fmpy validate`` command), that the default bindings of ssp/SystemStructure.ssd are the
FMU's own start values, and that illegal calls are refused with fmi2Error and a log message
naming the problem, without crashing the process.

Run:  .venv/bin/python -m pytest -q tests/python/test_controller_fmu.py
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "python"))

CONTROLLER = REPO / "dist" / "amc_rov_pid.fmu"
SSD = REPO / "ssp" / "SystemStructure.ssd"

# name: (value reference, type, causality, variability)
STATE = ["x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r"]
INTERFACE: dict[str, tuple[int, str, str, str]] = {
    **{n: (i + 1, "Real", "input", "continuous") for i, n in enumerate(STATE)},
    "z_ref": (21, "Real", "input", "continuous"),
    "psi_ref": (22, "Real", "input", "continuous"),
    "u_ref": (23, "Real", "input", "continuous"),
    "u1": (101, "Real", "output", "continuous"),
    "u2": (102, "Real", "output", "continuous"),
    "u3": (103, "Real", "output", "continuous"),
    "psi_d": (111, "Real", "output", "continuous"),
    "z_d": (112, "Real", "output", "continuous"),
    "u_d": (113, "Real", "output", "continuous"),
    "cross_track_error": (114, "Real", "output", "continuous"),
    "waypoint_index": (121, "Integer", "output", "discrete"),
    **{n: (201 + i, "Real", "parameter", "tunable") for i, n in enumerate(
        ["Kp_z", "Ki_z", "Kd_z", "Kp_psi", "Ki_psi", "Kd_psi", "Kp_u", "Ki_u", "Kd_u", "u_max",
         "cruise_speed", "los_lookahead", "los_ki", "acceptance_radius", "station_gain"])},
    "guidance": (301, "Integer", "parameter", "fixed"),
    "station_keeping": (302, "Integer", "parameter", "fixed"),
    "waypoints": (401, "String", "parameter", "fixed"),
    "waypoints_file": (402, "String", "parameter", "fixed"),
}


@pytest.fixture(scope="module")
def controller_fmu() -> Path:
    if not CONTROLLER.is_file():
        pytest.fail(f"{CONTROLLER} does not exist: the controller FMU must be built first "
                    "(cargo xtask package of the amc_rov_pid crate)", pytrace=False)
    return CONTROLLER


@pytest.fixture(scope="module")
def md(controller_fmu):
    from fmpy import read_model_description

    return read_model_description(str(controller_fmu))


@pytest.fixture(scope="module")
def unzipped(controller_fmu, tmp_path_factory) -> str:
    from fmpy import extract

    return extract(str(controller_fmu), unzipdir=str(tmp_path_factory.mktemp("pid")))


class LoggedController:
    """An FMU2Slave of the controller whose FMU log messages are kept in ``messages``."""

    def __init__(self, md, unzipdir: str, name: str = "pid") -> None:
        from fmpy.fmi2 import FMU2Slave

        from amc_rov.fmpy_logging import logging_callbacks

        self.messages: list[tuple[int, str]] = []

        def log(status, category, message):
            self.messages.append((status, message))

        callbacks, self._log_key = logging_callbacks(log)
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir,
                             modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
        self.fmu.instantiate(callbacks=callbacks, loggingOn=False)

    def log_text(self) -> str:
        return "\n".join(m for _, m in self.messages)

    def close(self) -> None:
        self.fmu.freeInstance()


@pytest.fixture
def controller(md, unzipped):
    made = []

    def make(name: str = "pid") -> LoggedController:
        c = LoggedController(md, unzipped, name)
        made.append(c)
        return c

    yield make
    for c in made:
        try:
            c.fmu.terminate()
        except Exception:
            pass
        c.close()


def expect_error(call, *args, **kwargs) -> None:
    """The fmpy call must fail with fmi2Error (status 3)."""
    from fmpy.fmi2 import fmi2Error
    from fmpy.fmi1 import FMICallException

    with pytest.raises(FMICallException) as info:
        call(*args, **kwargs)
    assert info.value.status == fmi2Error, f"status {info.value.status}, expected fmi2Error"


# --------------------------------------------------------------------------
# Declaration
# --------------------------------------------------------------------------

def test_fmpy_validation_finds_no_problem(controller_fmu):
    from fmpy.validation import validate_fmu

    problems = validate_fmu(str(controller_fmu))
    assert problems == [], "\n".join(problems)


def test_fmpy_validate_command_finds_no_problem(controller_fmu):
    result = subprocess.run([sys.executable, "-m", "fmpy", "validate", str(controller_fmu)],
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "No problems found." in result.stdout, result.stdout


def test_model_description_declares_the_interface(md):
    assert md.fmiVersion == "2.0"
    assert md.coSimulation is not None and md.coSimulation.modelIdentifier == "amc_rov_pid"
    declared = {v.name: (v.valueReference, v.type, v.causality, v.variability) for v in md.modelVariables}
    missing = sorted(set(INTERFACE) - set(declared))
    assert not missing, f"not declared: {missing}"
    wrong = {n: (declared[n], want) for n, want in INTERFACE.items() if declared[n] != want}
    assert not wrong, "declared (vr, type, causality, variability) != interface: " + repr(wrong)
    extra_io = sorted(n for n, d in declared.items()
                      if n not in INTERFACE and d[2] in ("input", "output"))
    assert not extra_io, f"inputs/outputs that are not in the interface: {extra_io}"


def test_inputs_start_at_zero_and_limits(md):
    by_name = {v.name: v for v in md.modelVariables}
    for n, (_, _, causality, _) in INTERFACE.items():
        if causality == "input":
            assert float(by_name[n].start) == 0.0, n
    assert float(by_name["u_max"].start) == 12.0
    assert int(by_name["guidance"].start) in (0, 1)
    outputs = {u.variable.name for u in md.outputs}  # ModelStructure/Outputs
    assert outputs == {n for n, d in INTERFACE.items() if d[2] == "output"}


def test_ssd_default_bindings_are_the_fmus_start_values(md):
    """The controller's ParameterSet in ssp/SystemStructure.ssd repeats the FMU defaults."""
    from amc_rov.closed_loop import read_system

    bindings = read_system(SSD).component("controller").bindings
    assert {"guidance", "u_max"} <= set(bindings)
    starts = {v.name: v for v in md.modelVariables}
    for name, (type_, value) in bindings.items():
        v = starts[name]
        start = {"Real": float, "Integer": int, "String": str}[v.type](v.start if v.start is not None else 0)
        assert value == start, f"SSD binds {name} = {value!r}, the FMU's start value is {start!r}"


# --------------------------------------------------------------------------
# Illegal calls: fmi2Error, a message that names the problem, no crash
# --------------------------------------------------------------------------

def test_do_step_before_initialization_is_refused(controller):
    c = controller()
    expect_error(c.fmu.doStep, currentCommunicationPoint=0.0, communicationStepSize=0.02)
    text = c.log_text()
    assert "DoStep" in text or "doStep" in text, f"log does not name fmi2DoStep: {text!r}"
    # After an error the instance is in state Error (FMI 2.0.4 2.1.3): nothing simulates
    # until fmi2Reset, which makes it usable again for a normal life cycle.
    assert "state Error" in text, text
    expect_error(c.fmu.setupExperiment, startTime=0.0)
    c.fmu.reset()
    c.fmu.setupExperiment(startTime=0.0)
    c.fmu.enterInitializationMode()
    c.fmu.exitInitializationMode()
    c.fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.02)


def test_fixed_parameter_after_initialization_is_refused(controller):
    c = controller()
    c.fmu.setupExperiment(startTime=0.0)
    c.fmu.enterInitializationMode()
    c.fmu.exitInitializationMode()
    state = c.fmu.getFMUstate()
    expect_error(c.fmu.setInteger, [c.vr["guidance"]], [1])
    assert "guidance" in c.log_text(), f"log does not name the variable: {c.log_text()!r}"
    # In state Error until a saved state is restored (FMI 2.0.4 2.1.3).
    expect_error(c.fmu.doStep, currentCommunicationPoint=0.0, communicationStepSize=0.02)
    c.fmu.setFMUstate(state)
    n = len(c.messages)
    expect_error(c.fmu.setString, [c.vr["waypoints"]], ["1,0,1"])
    assert "waypoints" in "\n".join(m for _, m in c.messages[n:])
    c.fmu.setFMUstate(state)
    c.fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.02)  # usable again
    c.fmu.freeFMUstate(state)


@pytest.mark.parametrize("text", ["1,2;x,y,z", "1,2", "1,2,3;4,5", "1,2,nan", "a;b;c"])
def test_unparsable_waypoints_are_refused(controller, text):
    c = controller()
    c.fmu.setupExperiment(startTime=0.0)
    c.fmu.setInteger([c.vr["guidance"]], [1])
    c.fmu.enterInitializationMode()
    try:
        c.fmu.setString([c.vr["waypoints"]], [text])
    except Exception:
        pass  # refusing it when set is fine too
    else:
        expect_error(c.fmu.exitInitializationMode)
    assert "waypoint" in c.log_text().lower(), f"log does not name the waypoints: {c.log_text()!r}"


def test_empty_waypoints_with_guidance_are_refused(controller):
    c = controller()
    c.fmu.setupExperiment(startTime=0.0)
    c.fmu.setInteger([c.vr["guidance"]], [1])
    c.fmu.enterInitializationMode()
    c.fmu.setString([c.vr["waypoints"]], [""])
    expect_error(c.fmu.exitInitializationMode)
    assert "waypoint" in c.log_text().lower(), c.log_text()


def test_outputs_are_zero_before_the_first_step_and_set_by_it(controller):
    c = controller()
    c.fmu.setupExperiment(startTime=0.0)
    c.fmu.enterInitializationMode()
    c.fmu.setReal([c.vr["z_ref"]], [2.0])
    c.fmu.exitInitializationMode()
    out = [c.vr[n] for n in ("u1", "u2", "u3")]
    assert c.fmu.getReal(out) == [0.0, 0.0, 0.0]
    c.fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.02)
    u1, u2, u3 = c.fmu.getReal(out)
    assert u3 > 0.0, "2 m below the vehicle: the vertical thruster must push down (u3 > 0)"
    assert abs(u3) <= 12.0

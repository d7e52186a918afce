"""The navigation FMU dist/amc_rov_nav.fmu through fmpy.

Checks: fmpy's validator (library function and the ``fmpy validate`` command) finds no
problem in the FMI 2.0 and the FMI 3.0 FMU; the outputs carry exactly the plant's output names,
which are the controller's measurement inputs, so the controller connects unchanged; an
``fmpy.simulate_fmu`` run fed with exact samples of a constant-rate turn across +-pi (made here
from the sensor formulas of the interface, lever arms included) estimates the truth; bad
parameters are refused with fmi2Error and a log line naming the parameter, without crashing.

Build first: ``make dist/amc_rov_nav.fmu dist/amc_rov_nav_fmi3.fmu``.
Run:  .venv/bin/python -m pytest -q tests/python/test_nav_fmu.py
"""

from __future__ import annotations

import math
import subprocess
import sys
from ctypes import byref
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[2]
NAV = REPO / "dist" / "amc_rov_nav.fmu"
NAV3 = REPO / "dist" / "amc_rov_nav_fmi3.fmu"
ESTIMATES = ["x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r"]
SAMPLES = ["pressure_depth", "gyro_x", "gyro_y", "gyro_z", "accel_x", "accel_y", "accel_z",
           "compass_heading", "dvl_u", "dvl_v", "dvl_w", "usbl_n", "usbl_e", "usbl_d"]
COUNTS = ["pressure_count", "imu_count", "compass_count", "dvl_count", "usbl_count"]
G = 9.81
# The default mounting (the sensor FMU's): pressure sensor, IMU, DVL, USBL transponder.
R_P = np.array([-0.10, 0.05, -0.05])
R_IMU = np.array([0.05, 0.0, -0.05])
R_DVL = np.array([0.0, 0.0, 0.15])
R_USBL = np.array([-0.10, 0.0, -0.15])


@pytest.fixture(scope="module")
def nav_fmu() -> Path:
    if not NAV.is_file():
        pytest.fail(f"{NAV} does not exist: run `make dist/amc_rov_nav.fmu` first", pytrace=False)
    return NAV


@pytest.fixture(scope="module")
def md(nav_fmu):
    from fmpy import read_model_description

    return read_model_description(str(nav_fmu))


def test_fmpy_validation_finds_no_problem(nav_fmu):
    from fmpy.validation import validate_fmu

    problems = validate_fmu(str(nav_fmu))
    assert problems == [], "\n".join(problems)


def test_fmpy_validate_command_finds_no_problem(nav_fmu):
    result = subprocess.run([sys.executable, "-m", "fmpy", "validate", str(nav_fmu)],
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "No problems found." in result.stdout, result.stdout


def test_the_fmi3_fmu_validates_and_declares_the_same_variables(md):
    from fmpy import read_model_description
    from fmpy.validation import validate_fmu

    if not NAV3.is_file():
        pytest.fail(f"{NAV3} does not exist: run `make dist/amc_rov_nav_fmi3.fmu`", pytrace=False)
    assert validate_fmu(str(NAV3)) == []
    md3 = read_model_description(str(NAV3))
    assert md3.fmiVersion == "3.0"
    names2 = {v.name: v.causality for v in md.modelVariables}
    names3 = {v.name: v.causality for v in md3.modelVariables if v.name != "time"}
    assert names3 == names2


def test_outputs_are_the_plants_outputs_and_the_controllers_inputs(md):
    from fmpy import read_model_description

    plant = read_model_description(str(REPO / "modelDescription" / "modelDescription.xml"))
    pid = read_model_description(str(REPO / "controller" / "modelDescription" / "modelDescription.xml"))
    nav_out = {v.name: v for v in md.modelVariables if v.causality == "output"}
    plant_out = {v.name: v for v in plant.modelVariables if v.causality == "output"}
    pid_in = {v.name for v in pid.modelVariables if v.causality == "input"}
    assert set(ESTIMATES) <= set(nav_out)
    for name in ESTIMATES:
        assert name in plant_out and name in pid_in, name
        assert nav_out[name].type == plant_out[name].type == "Real"
        assert nav_out[name].unit == plant_out[name].unit, name
    inputs = {v.name: v.type for v in md.modelVariables if v.causality == "input"}
    assert inputs == {**{n: "Real" for n in SAMPLES}, **{n: "Integer" for n in COUNTS}}


def rot(phi: float, theta: float, psi: float) -> np.ndarray:
    """R(Theta) = Rz(psi) Ry(theta) Rx(phi)."""
    cx, sx, cy, sy, cz, sz = (math.cos(phi), math.sin(phi), math.cos(theta), math.sin(theta),
                              math.cos(psi), math.sin(psi))
    rx = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
    ry = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
    rz = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
    return rz @ ry @ rx


def wrap(a):
    """Angles into (-pi, pi]."""
    w = np.mod(a, 2 * np.pi)
    return np.where(w > np.pi, w - 2 * np.pi, w)


def turn_truth(t: np.ndarray, u: float, r: float, z: float, psi0: float):
    psi = psi0 + r * t
    rad = u / r
    pos = np.stack([rad * (np.sin(psi) - math.sin(psi0)), -rad * (np.cos(psi) - math.cos(psi0)),
                    np.full_like(t, z)], axis=1)
    return pos, psi


@pytest.mark.parametrize("version", ["2.0", "3.0"])
def test_simulate_a_constant_turn_across_pi_from_exact_samples(nav_fmu, version):
    """FMI 2.0 and the FMI 3.0 twin. Every sensor sampled every 20 ms with exact values of a level turn at 0.3 m/s and
    0.2 rad/s from heading 3.0 rad: the estimate is the truth (position to the dead-reckoning
    bound U r^2 h^2 T / 12 = 1.2e-5 m over 30 s, see docs/navigation.md), heading in (-pi, pi]."""
    from fmpy import simulate_fmu

    h, n, u, r, z, psi0 = 0.02, 1500, 0.3, 0.2, 2.0, 3.0
    t = np.arange(n + 1) * h
    pos, psi = turn_truth(t, u, r, z, psi0)
    w = np.array([0.0, 0.0, r])
    v = np.array([u, 0.0, 0.0])
    rows = []
    for k, tk in enumerate(t):
        R = rot(0.0, 0.0, psi[k])
        a_p = np.cross(w, v) + np.cross(w, np.cross(w, R_IMU))
        f = a_p - R.T @ np.array([0.0, 0.0, G])
        dvl = v + np.cross(w, R_DVL)
        usbl = pos[k] + R @ R_USBL
        depth = pos[k][2] + (R @ R_P)[2]
        rows.append((tk, depth, *w, *f, float(wrap(psi[k])), *dvl, *usbl, *([k + 1] * 5)))
    dtype = [("time", np.float64)] + [(s, np.float64) for s in SAMPLES] + [(c, np.int32) for c in COUNTS]
    signals = np.array(rows, dtype=dtype)
    fmu = nav_fmu if version == "2.0" else NAV3
    result = simulate_fmu(str(fmu), start_time=0.0, stop_time=n * h, step_size=h,
                          output_interval=h, input=signals,
                          output=ESTIMATES + ["gyro_bias_est_z"])
    assert len(result) == n + 1
    tr = result["time"]
    want_pos, want_psi = turn_truth(tr, u, r, z, psi0)
    assert np.all(result["psi"] > -np.pi) and np.all(result["psi"] <= np.pi)
    crossings = int(np.sum(np.abs(np.diff(result["psi"])) > np.pi))
    assert crossings == 1, "the truth crosses pi once (at 0.71 s) within 30 s"
    assert np.max(np.abs(wrap(result["psi"] - want_psi))) < 1e-9
    assert np.max(np.abs(result["phi"])) < 1e-9 and np.max(np.abs(result["theta"])) < 1e-9
    err = np.hypot(result["x"] - want_pos[:, 0], result["y"] - want_pos[:, 1])
    assert np.max(err) < u * r * r * h * h * (n * h) / 12, np.max(err)
    assert np.max(np.abs(result["z"] - z)) < 1e-9
    assert np.max(np.abs(result["u"] - u)) < 1e-12 and np.max(np.abs(result["r"] - r)) < 1e-12
    assert np.max(np.abs(result["gyro_bias_est_z"])) < 1e-12


class LoggedNav:
    """An FMU2Slave of the navigation FMU whose log messages are kept in ``messages``."""

    def __init__(self, md, unzipdir: str) -> None:
        from fmpy import calloc, free
        from fmpy.fmi2 import (FMU2Slave, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                               fmi2CallbackFunctions, fmi2CallbackLoggerTYPE)

        self.messages: list[str] = []

        def log(env, instance, status, category, message):
            self.messages.append((message or b"").decode(errors="replace"))

        self._callbacks = callbacks = fmi2CallbackFunctions()
        callbacks.logger = fmi2CallbackLoggerTYPE(log)
        callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        try:
            from fmpy.logging import addLoggerProxy
            addLoggerProxy(byref(callbacks))
        except Exception:
            pass
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir,
                             modelIdentifier=md.coSimulation.modelIdentifier, instanceName="nav")
        self.fmu.instantiate(callbacks=callbacks, loggingOn=False)


@pytest.mark.parametrize("name,value", [("tau_tilt", -1.0), ("usbl_gain", 2.0), ("theta0", 1.6),
                                        ("imu_x", 50.0)])
def test_bad_parameters_are_refused_naming_the_parameter(md, nav_fmu, tmp_path, name, value):
    from fmpy import extract
    from fmpy.fmi1 import FMICallException

    nav = LoggedNav(md, extract(str(nav_fmu), unzipdir=str(tmp_path)))
    nav.fmu.setupExperiment(startTime=0.0)
    # A value outside the declared range is refused when set; one inside it that the
    # filter cannot take, at initialization.
    with pytest.raises(FMICallException):
        nav.fmu.setReal([nav.vr[name]], [value])
        nav.fmu.enterInitializationMode()
        nav.fmu.exitInitializationMode()
    text = "\n".join(nav.messages)
    assert name in text, f"the log does not name {name}: {text!r}"
    # The instance is in state Error; fmi2Reset brings back the defaults, which initialize.
    nav.fmu.reset()
    nav.fmu.setupExperiment(startTime=0.0)
    nav.fmu.enterInitializationMode()
    nav.fmu.exitInitializationMode()
    nav.fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.02)
    nav.fmu.terminate()
    nav.fmu.freeInstance()

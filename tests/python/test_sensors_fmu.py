"""The sensor FMU dist/amc_rov_sensors.fmu (issue 13) through fmpy.

Checks that the model description declares the binding interface (names, value references,
types, causalities, the mounting and period defaults the navigation FMU assumes), that fmpy's
validator finds no problem in the FMI 2.0 and the FMI 3.0 FMU (the library function and the
``fmpy validate`` command), and that fmpy.simulate_fmu runs it: noise-free outputs are the
analytic values exactly, the sample counts follow t0 + k*period, and the default noise is
centred on the truth within a 99.9 % bound.

Run:  .venv/bin/python -m pytest -q tests/python/test_sensors_fmu.py
"""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "python"))
FMU2 = REPO / "dist" / "amc_rov_sensors.fmu"
FMU3 = REPO / "dist" / "amc_rov_sensors_fmi3.fmu"

INPUTS = ["x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r",
          "u_dot", "v_dot", "w_dot", "p_dot", "q_dot", "r_dot"]
REAL_OUTPUTS = {"pressure_depth": 101, "gyro_x": 111, "gyro_y": 112, "gyro_z": 113,
                "accel_x": 114, "accel_y": 115, "accel_z": 116, "compass_heading": 121,
                "dvl_u": 131, "dvl_v": 132, "dvl_w": 133, "usbl_n": 141, "usbl_e": 142,
                "usbl_d": 143}
COUNTS = {"pressure_count": 151, "imu_count": 152, "compass_count": 153, "dvl_count": 154,
          "usbl_count": 155}
# The defaults the navigation FMU assumes (binding).
MOUNTS = {"pressure": (-0.10, 0.05, -0.05), "imu": (0.05, 0.0, -0.05), "dvl": (0.0, 0.0, 0.15),
          "usbl": (-0.10, 0.0, -0.15)}
PERIODS = {"pressure": 0.1, "imu": 0.02, "compass": 0.1, "dvl": 0.2, "usbl": 1.0}


def require(path: Path) -> Path:
    if not path.is_file():
        pytest.fail(f"{path} does not exist: build it first (make fmu)", pytrace=False)
    return path


@pytest.fixture(scope="module")
def md():
    from fmpy import read_model_description

    return read_model_description(str(require(FMU2)))


@pytest.mark.parametrize("fmu", [FMU2, FMU3], ids=["fmi2", "fmi3"])
def test_fmpy_validation_finds_no_problem(fmu):
    from fmpy.validation import validate_fmu

    problems = validate_fmu(str(require(fmu)))
    assert problems == [], "\n".join(problems)


@pytest.mark.parametrize("fmu", [FMU2, FMU3], ids=["fmi2", "fmi3"])
def test_fmpy_validate_command_finds_no_problem(fmu):
    result = subprocess.run([sys.executable, "-m", "fmpy", "validate", str(require(fmu))],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "No problems found." in result.stdout, result.stdout


def test_model_description_declares_the_interface(md):
    assert md.fmiVersion == "2.0"
    assert md.coSimulation.modelIdentifier == "amc_rov_sensors"
    assert md.modelExchange is None
    v = {x.name: x for x in md.modelVariables}
    for i, name in enumerate(INPUTS):
        assert (v[name].valueReference, v[name].type, v[name].causality) == (i + 1, "Real", "input")
    for name, ref in REAL_OUTPUTS.items():
        assert (v[name].valueReference, v[name].type, v[name].causality) == (ref, "Real", "output")
    for name, ref in COUNTS.items():
        assert (v[name].valueReference, v[name].type, v[name].causality) == (ref, "Integer", "output")
    for sensor, xyz in MOUNTS.items():
        for axis, value in zip("xyz", xyz):
            assert float(v[f"{sensor}_{axis}"].start) == value, f"{sensor}_{axis}"
    for sensor, period in PERIODS.items():
        assert float(v[f"{sensor}_period"].start) == period
    assert float(v["g"].start) == 9.81
    assert v["seed"].type == "Integer" and v["seed"].causality == "parameter"
    # Every parameter is fixed; the datasheet sources are in the description text.
    assert all(x.variability == "fixed" for x in md.modelVariables if x.causality == "parameter")
    for source in ["MS5837", "MPU-9250", "BNO055", "DVL A50", "Underwater GPS"]:
        assert source in md.description, source


def quiet_start_values(md) -> dict[str, float]:
    return {x.name: 0.0 for x in md.modelVariables if x.causality == "parameter"
            and any(k in x.name for k in ("noise_density", "bias", "resolution"))}


def level_at_rest(depth: float, t_stop: float) -> np.ndarray:
    dtype = [("time", np.float64)] + [(n, np.float64) for n in INPUTS]
    row = tuple([0.0] + [depth if n == "z" else 0.0 for n in INPUTS])
    end = tuple([t_stop] + list(row[1:]))
    return np.array([row, end], dtype=dtype)


@pytest.mark.parametrize("fmu", [FMU2, FMU3], ids=["fmi2", "fmi3"])
def test_noise_free_outputs_are_the_analytic_values_and_counts_follow_the_periods(md, fmu):
    from fmpy import simulate_fmu

    t_stop = 3.0
    result = simulate_fmu(str(require(fmu)), start_time=0.0, stop_time=t_stop, step_size=0.02,
                          output_interval=0.02, input=level_at_rest(5.0, t_stop),
                          start_values=quiet_start_values(md),
                          output=list(REAL_OUTPUTS) + list(COUNTS))
    # Level at rest: f = −Rᵀ g_n = (0, 0, −g); the pressure sensor 5 cm above CO.
    assert np.all(result["accel_z"] == -9.81)
    assert np.all(result["accel_x"] == 0.0) and np.all(result["gyro_z"] == 0.0)
    assert np.all(result["pressure_depth"] == 5.0 - 0.05)
    assert np.all(result["usbl_d"] == 5.0 - 0.15) and np.all(result["usbl_n"] == -0.10)
    # Counts: 1 at initialization, then one per instant k*period <= t.
    t = result["time"]
    for sensor, period in PERIODS.items():
        expect = np.floor(np.round(t / 0.02) * 0.02 / period + 1e-6) + 1
        assert np.array_equal(result[f"{sensor}_count"], expect), sensor


def test_default_noise_is_centred_on_the_truth(md):
    from fmpy import simulate_fmu

    t_stop = 20.0
    # No bias walk: its drift is not white noise (tested in sensors/tests/noise.rs).
    walks = {x.name: 0.0 for x in md.modelVariables if x.name.endswith("_bias_walk")}
    result = simulate_fmu(str(FMU2), start_time=0.0, stop_time=t_stop, step_size=0.02,
                          output_interval=0.02, input=level_at_rest(5.0, t_stop),
                          start_values=walks, output=["accel_z", "imu_count"])
    # One IMU sample per step: 1001 samples of σ = N/√T each.
    v = {x.name: x for x in md.modelVariables}
    sigma = float(v["accel_noise_density"].start) / math.sqrt(0.02)
    az = result["accel_z"]
    assert len(az) == 1001 and result["imu_count"][-1] == 1001
    bound = 3.29 * sigma / math.sqrt(len(az))
    assert abs(az.mean() + 9.81) <= bound, (az.mean(), bound)
    assert 0.8 * sigma < az.std() < 1.2 * sigma  # 99.9 % of sample stds of 1001 are within ±7.4 %


def test_a_negative_period_is_refused_naming_the_parameter(md, tmp_path):

    from fmpy import extract
    from fmpy.fmi1 import FMICallException
    from fmpy.fmi2 import FMU2Slave, fmi2Error

    from amc_rov.fmpy_logging import logging_callbacks

    unzipdir = extract(str(FMU2), unzipdir=str(tmp_path / "sensors"))
    messages: list[str] = []

    def log(status, category, message):
        messages.append(message)

    callbacks, _ = logging_callbacks(log)
    slave = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir,
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName="bad")
    slave.instantiate(callbacks=callbacks, loggingOn=False)
    v = {x.name: x.valueReference for x in md.modelVariables}
    slave.setupExperiment(startTime=0.0)
    slave.enterInitializationMode()
    slave.setReal([v["usbl_period"]], [-1.0])
    with pytest.raises(FMICallException) as info:
        slave.exitInitializationMode()
    assert info.value.status == fmi2Error
    assert any("usbl_period = -1" in m for m in messages), messages
    # In state Error now (FMI 2.0.4 2.1.3); after fmi2Reset a valid period initializes,
    # and a 1 s step takes the USBL's second sample.
    assert any("state Error" in m for m in messages), messages
    slave.reset()
    slave.setupExperiment(startTime=0.0)
    slave.enterInitializationMode()
    slave.setReal([v["usbl_period"]], [1.0])
    slave.exitInitializationMode()
    slave.doStep(currentCommunicationPoint=0.0, communicationStepSize=1.0)
    assert slave.getInteger([v["usbl_count"]]) == [2]
    assert slave.getInteger([v["imu_count"]]) == [51]
    slave.terminate()
    slave.freeInstance()


def test_the_inputs_match_the_plants_outputs_and_accelerations(md):
    """Each motion input is a plant output of the same name and unit; each ν̇ input is the
    plant's der(·) of that velocity (a local of the plant today), in the same unit."""
    from fmpy import read_model_description

    plant = {v.name: v for v in read_model_description(str(REPO / "modelDescription" /
                                                            "modelDescription.xml")).modelVariables}
    ours = {v.name: v for v in md.modelVariables}
    for name in INPUTS[:12]:
        assert plant[name].causality == "output", name
        assert plant[name].unit == ours[name].unit, name
    for name in INPUTS[12:]:
        derivative = plant[f"der({name[:-4]})"]
        assert derivative.unit == ours[name].unit, name

"""Sensors and navigation in the loop (issue 13): the four missions flown through
dist/rov_closed_loop_sensors.ssp (plant -> sensors -> navigation -> controller).

* fmpy and libcosim give the same tables, bit for bit, for every mission;
* the noise is the sensors' seed's: the same seed flies the same mission bit for bit,
  another seed a different one;
* the missions still succeed on the estimate, and the navigation error stays within
  bounds. These are regression bounds: the figure measured at the commit that added the
  test (seed 1, default sensors and filter; docs/controller.md) with a margin of about
  50 %, said at each; the filter's analytic behaviour is tested in nav/tests.

Run:  .venv/bin/python -m pytest -q tests/python/test_missions_sensors.py
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "python"))

from amc_rov import closed_loop  # noqa: E402
from amc_rov import missions as ms  # noqa: E402

SSP = REPO / "dist" / "rov_closed_loop_sensors.ssp"


@pytest.fixture(scope="module")
def flights():
    if not SSP.exists():
        pytest.fail(f"{SSP} is missing: run `make fmu`")
    return {name: {b: ms.run_with_sensors(m, str(SSP), backend=b) for b in ("fmpy", "libcosim")}
            for name, m in ms.MISSIONS.items()}


@pytest.mark.parametrize("name", list(ms.MISSIONS))
def test_fmpy_and_libcosim_fly_the_sensor_loop_bit_for_bit(flights, name):
    a, b = flights[name]["fmpy"], flights[name]["libcosim"]
    assert list(a.columns) == list(b.columns)
    assert len(a) == len(b) == round(ms.MISSIONS[name].stop_time / 0.02) + 1
    diff = closed_loop.max_difference(a, b)
    assert max(diff.values()) == 0.0, {k: v for k, v in diff.items() if v}
    # the sensors really are in the loop: the readings move, the estimate is not the truth
    assert a["imu_count"].iloc[-1] == round(ms.MISSIONS[name].stop_time / 0.02) + 1
    assert a["usbl_count"].iloc[-1] == round(ms.MISSIONS[name].stop_time / 1.0) + 1
    assert np.abs(a["nav_x"] - a["x"]).max() > 1e-3


def test_the_noise_seed_decides_the_flight():
    m = ms.MISSIONS["heading"]
    one = ms.run_with_sensors(m, str(SSP), seed=1)
    again = ms.run_with_sensors(m, str(SSP), seed=1)
    other = ms.run_with_sensors(m, str(SSP), seed=2)
    assert max(closed_loop.max_difference(one, again).values()) == 0.0
    assert np.abs(one["gyro_z"] - other["gyro_z"]).max() > 1e-4
    assert np.abs(one["psi"] - other["psi"]).max() > 1e-6


def test_the_missions_succeed_on_the_estimate(flights):
    dive = ms.MISSIONS["dive"].evaluate(flights["dive"]["fmpy"])
    # measured 9.62 s (true-state feedback: docs/controller.md) and 1.0 %
    assert dive["settling_time_2pct_s"] < 15.0
    assert dive["overshoot_pct"] < 5.0
    heading = ms.MISSIONS["heading"].evaluate(flights["heading"]["fmpy"])
    # measured 3.0 s, steady error -0.41 deg
    assert heading["settling_time_2pct_s"] < 5.0
    assert abs(heading["steady_state_error_deg"]) < 1.0
    survey = ms.MISSIONS["survey"].evaluate(flights["survey"]["fmpy"])
    assert survey["waypoints_reached"] == survey["waypoints"] == 8
    # measured cross-track RMS 0.112 m, max 0.40 m
    assert survey["cross_track_rms_m"] < 0.17
    assert survey["cross_track_max_m"] < 0.6
    station = ms.MISSIONS["station"].evaluate(flights["station"]["fmpy"])
    # measured RMS 0.079 m, max 0.21 m on the true position
    assert station["station_error_rms_m"] < 0.12
    assert station["station_error_max_m"] < 0.32


@pytest.mark.parametrize("name, position_rms, heading_rms", [
    # measured position RMS 0.056, 0.063, 0.075, 0.080 m; heading RMS 0.10, 0.29, 0.29, 0.19 deg
    ("dive", 0.085, 0.15), ("heading", 0.095, 0.45), ("survey", 0.11, 0.45), ("station", 0.12, 0.3)])
def test_the_navigation_error_stays_bounded(flights, name, position_rms, heading_rms):
    e = ms.navigation_errors(flights[name]["fmpy"])
    assert e["position error rms [m]"] < position_rms
    assert e["heading error rms [deg]"] < heading_rms
    # depth from pressure: measured max 0.05 m, the sensor 5 cm above CO reading 0 at the surface
    assert e["depth error max [m]"] < 0.06

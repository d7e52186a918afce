"""The tethered closed loop (issue 14): the survey and the station keeping flown through
dist/rov_closed_loop_tether.ssp (plant + controller + tether FMU) in a 0.2 m/s current.

* fmpy and libcosim give the same tables, bit for bit;
* the tether acts on the plant as a force at the stern: the plant's F_ext_* inputs are the
  tether's outputs one step earlier, and the cable's vehicle end follows the plant's
  attachment point one step later (the Jacobi exchange), on the tether's prediction from the
  plant's last three velocities (issue 22);
* physics: the cable's drag and weight are work the thrusters must do on top of the free
  vehicle's, so the tethered vehicle spends more thrust energy on the same mission; the
  tension stays far below the tether's breaking load.

Run:  .venv/bin/python -m pytest -q tests/python/test_missions_tether.py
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

SSP = REPO / "dist" / "rov_closed_loop_tether.ssp"
FREE = REPO / "dist" / "rov_closed_loop.ssp"
# Blue Robotics' Fathom tether: breaking strength 350 lbf (the FMU's EA is derived from it)
BREAKING_LOAD_N = 350 * 4.448


@pytest.fixture(scope="module")
def flights():
    if not SSP.exists():
        pytest.fail(f"{SSP} is missing: run `make fmu`")
    out = {}
    for name, m in ms.TETHER_MISSIONS.items():
        out[name] = {"fmpy": ms.run_with_tether(m, str(SSP)),
                     "libcosim": ms.run_with_tether(m, str(SSP), backend="libcosim"),
                     "free": ms.run(m, str(FREE))}
    return out


@pytest.mark.parametrize("name", list(ms.TETHER_MISSIONS))
def test_fmpy_and_libcosim_fly_the_tethered_loop_bit_for_bit(flights, name):
    a, b = flights[name]["fmpy"], flights[name]["libcosim"]
    assert list(a.columns) == list(b.columns)
    diff = closed_loop.max_difference(a, b)
    assert max(diff.values()) == 0.0, {k: v for k, v in diff.items() if v}


@pytest.mark.parametrize("name", list(ms.TETHER_MISSIONS))
def test_the_cable_end_follows_the_attachment_point_one_step_late(flights, name):
    t = flights[name]["fmpy"]
    h = ms.TETHER_MISSIONS[name].step_size
    # node_20 is the vehicle end of the default 20-segment line. Over the step from t_k the
    # tether moves it to its prediction of the end at t_k+1 (docs/tether.md, eq. 14): from the
    # plant's att_* and att_v* read at t_k, with the acceleration and jerk of the quadratic
    # through the velocities read at t_k, t_k-1, t_k-2 (the last difference of velocities at
    # the first step, nothing before), to round-off.
    for c, v in zip("ned", ("att_vn", "att_ve", "att_vd")):
        x, u = t[f"att_{c}"].to_numpy(), t[v].to_numpy()
        d1 = np.diff(u, prepend=u[0]) / h  # (u_k - u_k-1) / h, 0 at k = 0
        d0 = np.concatenate([[0.0], d1[:-1]])
        jerk = (d1 - d0) / h
        jerk[:2] = 0.0
        acc = d1 + 0.5 * h * jerk
        predicted = x + h * u + 0.5 * h * h * acc + h**3 / 6.0 * jerk
        assert np.max(np.abs(t[f"node_20_{c}"].to_numpy()[1:] - predicted[:-1])) < 1e-12
    # the attachment point is the stern: 0.2 m behind CO along the body x axis
    arm = np.sqrt((t["att_n"] - t["x"]) ** 2 + (t["att_e"] - t["y"]) ** 2 + (t["att_d"] - t["z"]) ** 2)
    assert np.max(np.abs(arm - 0.2)) < 1e-12


@pytest.mark.parametrize("name", list(ms.TETHER_MISSIONS))
def test_the_cable_costs_thrust_energy_and_stays_far_from_breaking(flights, name):
    m = ms.TETHER_MISSIONS[name]
    t, free = flights[name]["fmpy"], flights[name]["free"]
    assert np.all(np.isfinite(t["tension_vehicle"]))
    # during the mission (the survey ends at its last waypoint; afterwards it drifts)
    end = m.evaluate(t).get("mission_time_s", t["time"].iloc[-1])
    during = t[(t["time"] >= 10.0) & (t["time"] <= end)]
    assert 0.0 < during["tension_vehicle"].mean()
    assert during["tension_vehicle"].max() < 0.01 * BREAKING_LOAD_N
    assert m.evaluate(t)["energy_J"] > m.evaluate(free)["energy_J"]

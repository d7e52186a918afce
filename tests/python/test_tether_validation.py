"""The tether FMU (dist/amc_rov_tether.fmu) validated live against its
references, each run here through the pinned packages (never numbers
copied from them):

* static: MoorPy 1.3.0's extensible catenary of the same line between the
  same fixed ends, for a taut-ish and a slack line (ends at different
  depths): the FMU, run with fixed ends until it is at rest, must put every
  node within 1 % of the span of MoorPy's node at the same unstretched arc
  length, and its end forces within 1 % of MoorPy's end tensions;
* dynamic: MoorDyn 2.7.2 (Python API) for the same line, the top end fixed,
  the vehicle end a coupled point surging sinusoidally in a cross current,
  the same motion given to the FMU: the RMS difference of the force on the
  vehicle, bounded (bound = measured + margin, see the test).

The measured figures are written to out/tether/validation.json (docs/tether.md
quotes them; tools/tether_plots.py draws the side views).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from amc_rov.tether_reference import TetherFmu, TetherLine, moorpy_static, run_fmu, run_moordyn, settle_fmu

REPO = Path(__file__).resolve().parents[2]
FMU = REPO / "dist" / "amc_rov_tether.fmu"
OUT = REPO / "out" / "tether"

#: A heavier line than the default (0.2 kg/m: 1.52 N/m wet) so that the
#: catenary is a real curve, 40 segments of 0.5 m, otherwise the defaults.
STATIC_LINE = TetherLine(mass_per_length=0.2, segments=40)
#: (name, top end, vehicle end), NED [m]: the ends 18.4 m apart (taut-ish,
#: 20 m line) and 11.7 m apart (slack, the low point between the ends).
STATIC_CASES = [
    ("taut", (0.0, 0.0, 2.0), (14.0, 0.0, 14.0)),
    ("slack", (0.0, 0.0, 2.0), (8.0, 0.0, 6.0)),
]


def record(key: str, value) -> None:
    OUT.mkdir(parents=True, exist_ok=True)
    path = OUT / "validation.json"
    data = json.loads(path.read_text()) if path.exists() else {}
    data[key] = value
    path.write_text(json.dumps(data, indent=2, sort_keys=True))


@pytest.fixture(scope="module")
def fmu_path() -> Path:
    if not FMU.exists():
        pytest.fail(f"{FMU} is missing: run `make fmu` first")
    return FMU


@pytest.mark.parametrize("name,top,vehicle", STATIC_CASES, ids=[c[0] for c in STATIC_CASES])
def test_the_line_at_rest_is_moorpys_catenary(fmu_path, name, top, vehicle):
    line = STATIC_LINE
    reference, ta, tb, fa, fb = moorpy_static(line, top, vehicle)
    fmu = TetherFmu(fmu_path, line, top, vehicle)
    try:
        # At rest: no node moves more than 0.1 mm in 5 s (drag and the
        # internal damping take the motion out).
        change = settle_fmu(fmu, tol=1e-4)
        assert change < 1e-4, f"not at rest after {fmu.t} s: {change} m in 5 s"
        nodes = fmu.nodes()
        f_vehicle, f_top = fmu.forces()
        tension_top, tension_vehicle = fmu.get("tension_top"), fmu.get("tension_vehicle")
    finally:
        fmu.free()
    span = math.dist(top, vehicle)
    position_error = float(np.linalg.norm(nodes - reference, axis=1).max()) / span
    top_error = abs(np.linalg.norm(f_top) - ta) / ta
    vehicle_error = abs(np.linalg.norm(f_vehicle) - tb) / tb
    record(f"static_{name}", {
        "span_m": span, "settle_time_s": fmu.t, "max_node_error_over_span": position_error,
        "moorpy_TA_N": ta, "fmu_top_force_N": float(np.linalg.norm(f_top)), "top_error": top_error,
        "moorpy_fA_N": fa.tolist(), "fmu_F_top_N": f_top.tolist(),
        "moorpy_fB_N": fb.tolist(), "fmu_F_ext_N": f_vehicle.tolist(),
        "moorpy_TB_N": tb, "fmu_vehicle_force_N": float(np.linalg.norm(f_vehicle)),
        "vehicle_error": vehicle_error,
        "tension_top_N": tension_top, "tension_vehicle_N": tension_vehicle,
    })
    assert position_error < 0.01, f"a node is {position_error:.2%} of the span from MoorPy's"
    # The end force (the end segment's tension plus the half segment lumped
    # at the end node) is the catenary's tension at the very end.
    assert top_error < 0.01, f"top: {np.linalg.norm(f_top)} N vs MoorPy TA {ta} N"
    assert vehicle_error < 0.01, f"vehicle: {np.linalg.norm(f_vehicle)} N vs MoorPy TB {tb} N"
    # And as vectors: the force on each end is MoorPy's (fA, fB) within
    # 1 % of the tension, so its direction too (the slack line pulls the
    # vehicle down towards its low point, the taut one up towards the top).
    for end, ours, theirs, tension in (("top", f_top, fa, ta), ("vehicle", f_vehicle, fb, tb)):
        miss = float(np.linalg.norm(ours - theirs))
        assert miss < 0.01 * tension, f"{end}: force {ours} N vs MoorPy {theirs} N"


#: The dynamic case: the default tether (20 m, 20 segments), the top end
#: fixed 1 m down, the vehicle end surging from (12, 0, 9) m to 2 m further
#: north and back, n = 12 + 1 - cos(2 pi t / 8 s) (starting from rest:
#: no velocity jump), in a 0.25 m/s cross current (east).
DYNAMIC_TOP = (0.0, 0.0, 1.0)
DYNAMIC_CURRENT = (0.0, 0.25, 0.0)
SURGE_AMPLITUDE, SURGE_PERIOD = 1.0, 8.0


def surge(t: float):
    w = 2.0 * math.pi / SURGE_PERIOD
    return ((12.0 + SURGE_AMPLITUDE * (1.0 - math.cos(w * t)), 0.0, 9.0),
            (SURGE_AMPLITUDE * w * math.sin(w * t), 0.0, 0.0))


def test_the_force_on_a_surging_vehicle_follows_moordyn(fmu_path, tmp_path):
    line = TetherLine()
    # Both first hold the vehicle end still for 60 s in the current (the
    # line settles into its bowed shape), then 3 surge periods.
    ours = run_fmu(fmu_path, line, DYNAMIC_TOP, surge, DYNAMIC_CURRENT, hold=60.0, duration=24.0)
    theirs = run_moordyn(line, DYNAMIC_TOP, surge, DYNAMIC_CURRENT, hold=60.0, duration=24.0,
                         folder=tmp_path / "moordyn", dtm=1e-4)
    assert ours.t.shape == theirs.t.shape
    diff = ours.f_vehicle - theirs.f_vehicle
    rms = math.sqrt(float(np.mean(np.sum(diff**2, axis=1))))
    scale = math.sqrt(float(np.mean(np.sum(theirs.f_vehicle**2, axis=1))))
    swing = float(np.ptp(np.linalg.norm(theirs.f_vehicle, axis=1)))
    per_axis = [math.sqrt(float(np.mean(diff[:, k] ** 2))) for k in range(3)]
    peak = float(np.linalg.norm(diff, axis=1).max())
    node_error = float(np.linalg.norm(ours.nodes - theirs.nodes, axis=2).max())
    record("dynamic_surge", {
        "rms_difference_N": rms, "rms_of_moordyn_force_N": scale, "relative_rms": rms / scale,
        "swing_of_moordyn_force_N": swing, "rms_difference_per_axis_N": per_axis,
        "peak_difference_N": peak, "max_node_distance_m": node_error,
        "fmu_substeps_per_step": ours.substeps, "moordyn_dtM_s": 1e-4,
    })
    # The motion matters: the force on the vehicle swings by several N.
    assert swing > 2.0, f"the surge moved the force by only {swing} N"
    # Bound = measured + margin: 0.030 N RMS, 0.83 % of MoorDyn's RMS force
    # (3.59 N) when written, bound 1.2 %; the differences come from the
    # no-compression clamp of the damping (MoorDyn lets the damping of a
    # slack segment push: without the clamp, tried by hand, 0.65 %) and the
    # integrators (symplectic Euler at the stability-sized substep vs
    # MoorDyn's RK2 at dtM = 1e-4 s).
    assert rms < 0.012 * scale, f"RMS difference {rms:.4f} N = {rms / scale:.2%} of {scale:.3f} N"
    # The largest difference at any instant: 0.073 N = 2.0 % of the RMS
    # force when written, bound 3.5 %.
    assert peak < 0.035 * scale, f"peak difference {peak:.4f} N = {peak / scale:.2%} of {scale:.3f} N"
    # The shapes agree too: every node within 12 cm of MoorDyn's at every
    # instant (measured 7.9 cm, 0.4 % of the length: the nearly neutral
    # line's shape is held by small forces, -0.023 N/m of wet weight).
    assert node_error < 0.12, f"a node is {node_error:.3f} m from MoorDyn's"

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
  vehicle, bounded (bound = measured + margin, see the test), both at a
  fine communication step (1 ms) and both at the shipped 20 ms with the end
  jumping at each communication point (the FMU's coupling = 0); and the
  FMU's default coupling at 20 ms against MoorDyn at 1 ms (issue 22), with
  MoorDyn at 20 ms against itself at 1 ms beside it.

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
from amc_rov.tether_reference import every as every_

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


def compare(ours, theirs) -> dict[str, float]:
    """The figures of one FMU run against one MoorDyn run at the same points."""
    assert ours.t.shape == theirs.t.shape
    diff = ours.f_vehicle - theirs.f_vehicle
    rms = math.sqrt(float(np.mean(np.sum(diff**2, axis=1))))
    scale = math.sqrt(float(np.mean(np.sum(theirs.f_vehicle**2, axis=1))))
    return {
        "rms_difference_N": rms, "rms_of_moordyn_force_N": scale, "relative_rms": rms / scale,
        "swing_of_moordyn_force_N": float(np.ptp(np.linalg.norm(theirs.f_vehicle, axis=1))),
        "rms_difference_per_axis_N": [math.sqrt(float(np.mean(diff[:, k] ** 2))) for k in range(3)],
        "peak_difference_N": float(np.linalg.norm(diff, axis=1).max()),
        "max_node_distance_m": float(np.linalg.norm(ours.nodes - theirs.nodes, axis=2).max()),
    }


#: The communication step of the shipped SSP, and the fine step at which
#: MoorDyn is the reference (its own coupling error, the end jumping to each
#: newly given position, is gone there: issue 22).
SHIPPED_STEP, FINE_STEP = 0.02, 0.001


def test_the_force_on_a_surging_vehicle_follows_moordyn(fmu_path, tmp_path):
    line = TetherLine()
    every = int(round(SHIPPED_STEP / FINE_STEP))
    run = dict(top=DYNAMIC_TOP, motion=surge, current=DYNAMIC_CURRENT, hold=60.0, duration=24.0)
    # Both first hold the vehicle end still for 60 s in the current (the
    # line settles into its bowed shape), then 3 surge periods. MoorDyn at
    # the fine step is the reference.
    theirs = every_(run_moordyn(line, **run, folder=tmp_path / "fine", h=FINE_STEP, dtm=1e-4), every)
    ours = run_fmu(fmu_path, line, **run, h=SHIPPED_STEP)
    ours_fine = every_(run_fmu(fmu_path, line, **run, h=FINE_STEP), every)
    # Beside it, both driven at the shipped step with the end jumping at
    # each communication point (the FMU's coupling = 0, as before issue 22):
    # MoorDyn at 20 ms against its fine-step self, and against that FMU.
    theirs_20 = run_moordyn(line, **run, folder=tmp_path / "shipped", h=SHIPPED_STEP, dtm=1e-4)
    ours_linear = run_fmu(fmu_path, line, **run, h=SHIPPED_STEP, integers={"coupling": 0})
    figures = {
        "fmu_20ms_vs_moordyn_1ms": compare(ours, theirs),
        "fmu_1ms_vs_moordyn_1ms": compare(ours_fine, theirs),
        "moordyn_20ms_vs_moordyn_1ms": compare(theirs_20, theirs),
        "fmu_linear_20ms_vs_moordyn_20ms": compare(ours_linear, theirs_20),
        "fmu_linear_20ms_vs_moordyn_1ms": compare(ours_linear, theirs),
        "fmu_substeps_per_step": ours.substeps, "moordyn_dtM_s": 1e-4,
    }
    record("dynamic_surge", figures)
    # The physics, both at the fine step: bound = measured + margin. When
    # written (both at 20 ms with the jumping end, before issue 22): 0.030 N
    # RMS, 0.83 % of MoorDyn's RMS force (3.59 N), bound 1.2 %; the
    # differences come from the no-compression clamp of the damping
    # (MoorDyn lets the damping of a slack segment push: without the clamp,
    # tried by hand, 0.65 %) and the integrators (symplectic Euler at the
    # stability-sized substep vs MoorDyn's RK2 at dtM = 1e-4 s). The same
    # scheme at 20 ms keeps that figure (coupling = 0 is the old FMU).
    for key in ("fmu_1ms_vs_moordyn_1ms", "fmu_linear_20ms_vs_moordyn_20ms"):
        f = figures[key]
        rms, scale, peak = f["rms_difference_N"], f["rms_of_moordyn_force_N"], f["peak_difference_N"]
        # The motion matters: the force on the vehicle swings by several N.
        assert f["swing_of_moordyn_force_N"] > 2.0, f"{key}: the surge moved the force by only {f}"
        assert rms < 0.012 * scale, f"{key}: RMS difference {rms:.4f} N = {rms / scale:.2%} of {scale:.3f} N"
        # The largest difference at any instant: 0.073 N = 2.0 % of the
        # RMS force when written, bound 3.5 %.
        assert peak < 0.035 * scale, f"{key}: peak difference {peak:.4f} N = {peak / scale:.2%}"
        # The shapes agree too: every node within 12 cm of MoorDyn's at
        # every instant (measured 7.9 cm, 0.4 % of the length: the nearly
        # neutral line's shape is held by small forces, -0.023 N/m).
        assert f["max_node_distance_m"] < 0.12, f"{key}: a node is {f['max_node_distance_m']:.3f} m off"
    # The coupling (issue 22): at the shipped step the FMU gives MoorDyn's
    # fine-step force within the same 1.2 % (measured 0.81 %), where MoorDyn
    # driven at that step is 4.2 % off its own fine-step result and the
    # FMU with the jumping end 4.6 %. (The largest instantaneous difference
    # at 20 ms, 0.34 N, for us as for MoorDyn at 20 ms, is in the first
    # 0.12 s: the surge's acceleration steps from 0 to 0.62 m/s^2 at its
    # start, between two communication points.)
    ours20 = figures["fmu_20ms_vs_moordyn_1ms"]
    theirs20 = figures["moordyn_20ms_vs_moordyn_1ms"]
    assert ours20["relative_rms"] < 0.012, ours20
    assert ours20["relative_rms"] < 0.25 * theirs20["relative_rms"], (ours20, theirs20)
    assert figures["fmu_linear_20ms_vs_moordyn_1ms"]["relative_rms"] > 0.02, figures

"""The real plant FMU (dist/amc_rov_iv.fmu) hanging on the tether FMU
(dist/amc_rov_tether.fmu) in a current, exchanged by a plain Jacobi master
through fmpy (issue 22): the plant without thrust drifts in 0.3 m/s until it
hangs taut on a 12 m tether; over the last 20 s of 120 s the vehicle-end
tension at the shipped 20 ms step must have a standard deviation of at most
twice the 2 ms one plus 0.05 N and a mean within 1 % of it.

The measured figures are written to out/tether/closed_loop.json
(docs/tether.md, "Coupling", quotes them).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from amc_rov.tether_reference import run_closed_loop

REPO = Path(__file__).resolve().parents[2]
PLANT = REPO / "dist" / "amc_rov_iv.fmu"
TETHER = REPO / "dist" / "amc_rov_tether.fmu"
OUT = REPO / "out" / "tether"

#: 12 m of the SSP's slightly heavy tether (0.05 kg/m), its top end fixed
#: 0.2 m down; the vehicle starts 1 m north of it, 2 m down, at rest.
LINE = {"length": 12.0, "mass_per_length": 0.05}
CURRENT = (0.3, 0.0, 0.0)
STOP, STEADY_FROM = 120.0, 100.0


def steady(h: float, **options: int) -> dict[str, float]:
    r = run_closed_loop(PLANT, TETHER, h, STOP, CURRENT, {**LINE, **options})
    w = r.t >= STEADY_FROM - 1e-9
    return {"mean_N": float(r.tension[w].mean()), "std_N": float(r.tension[w].std()),
            "max_N": float(r.tension[w].max()), "reshapes": r.reshapes,
            "distance_m": float(np.linalg.norm(r.attachment[-1] - np.array([0.0, 0.0, 0.2])))}


@pytest.fixture(scope="module")
def fmus():
    for path in (PLANT, TETHER):
        if not path.exists():
            pytest.fail(f"{path} is missing: run `make fmu` first")


def test_the_taut_tether_at_20_ms_gives_the_2_ms_tension(fmus):
    fine = steady(0.002)
    shipped = steady(0.02)
    # Beside them (docs/tether.md): the coupling before issue 22, the step
    # mean and the held force as F_ext, and 50 ms.
    others = {
        "linear_20ms": steady(0.02, coupling=0),
        "step_mean_20ms": steady(0.02, force_output=1),
        "held_20ms": steady(0.02, force_output=2),
        "default_50ms": steady(0.05),
        "linear_50ms": steady(0.05, coupling=0),
    }
    OUT.mkdir(parents=True, exist_ok=True)
    (OUT / "closed_loop.json").write_text(json.dumps(
        {"default_2ms": fine, "default_20ms": shipped, **others}, indent=2, sort_keys=True))
    # Taut: the tether holds the vehicle against the current's drag (6.6 N),
    # the vehicle the tether's length from the top end.
    assert fine["mean_N"] > 5.0 and fine["distance_m"] > 11.5, fine
    assert shipped["reshapes"] == 0 and fine["reshapes"] == 0
    assert shipped["std_N"] <= 2.0 * fine["std_N"] + 0.05, (shipped, fine)
    assert abs(shipped["mean_N"] - fine["mean_N"]) <= 0.01 * fine["mean_N"], (shipped, fine)
    # What issue 22 reported: the jumping end chatters at 20 ms.
    assert others["linear_20ms"]["std_N"] > 1.0, others["linear_20ms"]


def plant_and_tether_ssp(tmp: Path) -> Path:
    """ssp/SystemStructure_tether.ssd without the controller (the plant without thrust on the
    tether), packed with dist/'s plant and tether FMUs. (Edited as text: libcosim refuses the
    SSD as ElementTree writes it back.)"""
    import re

    from amc_rov.closed_loop import pack_ssp

    text = (REPO / "ssp" / "SystemStructure_tether.ssd").read_text()
    text, removed = re.subn(r'\s*<ssd:Component name="controller".*?</ssd:Component>', "", text,
                            flags=re.S)
    assert removed == 1
    text = "\n".join(line for line in text.splitlines()
                     if not ("<ssd:Connection " in line and '"controller"' in line))
    ssd = tmp / "SystemStructure.ssd"
    ssd.write_text(text)
    return pack_ssp(ssd, {"resources/amc_rov_iv.fmu": PLANT, "resources/amc_rov_tether.fmu": TETHER},
                    tmp / "plant_tether.ssp")


@pytest.mark.parametrize("backend", ["fmpy", "libcosim"])
def test_the_taut_tether_at_20_ms_in_the_projects_master_and_libcosim(fmus, tmp_path, backend):
    from amc_rov.closed_loop import simulate

    ssp = plant_and_tether_ssp(tmp_path)
    current = dict(zip(("current_n", "current_e", "current_d"), CURRENT))
    values = {"plant": {"x": 1.0, "y": 0.0, "z": 2.0, **current}, "tether": {**LINE, **current}}
    tension = {}
    for h in (0.002, 0.02):
        table = simulate(ssp, backend=backend, start_values=values, stop_time=STOP, step_size=h)
        late = table[table["time"] >= STEADY_FROM - 1e-9]["tension_vehicle"].to_numpy()
        tension[h] = (float(late.mean()), float(late.std()))
    record = OUT / "closed_loop.json"
    data = json.loads(record.read_text()) if record.exists() else {}
    data[f"ssp_{backend}"] = {f"{h * 1e3:g}ms": {"mean_N": m, "std_N": s} for h, (m, s) in tension.items()}
    OUT.mkdir(parents=True, exist_ok=True)
    record.write_text(json.dumps(data, indent=2, sort_keys=True))
    (m2, s2), (m20, s20) = tension[0.002], tension[0.02]
    assert m2 > 5.0, tension
    assert s20 <= 2.0 * s2 + 0.05, tension
    assert abs(m20 - m2) <= 0.01 * m2, tension

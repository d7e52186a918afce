"""The side views of docs/tether.md, each drawn from live runs of the FMU
and its references (the cases of tests/python/test_tether_validation.py):

* docs/img/tether_static.png: the taut-ish and the slack line at rest, the
  FMU's nodes on MoorPy's catenary (north-down side view);
* docs/img/tether_dynamic.png: the surge in a cross current, the force on
  the vehicle (FMU and MoorDyn) against time, and the line's side and plan
  views at four instants.

Run:  .venv/bin/python tools/tether_plots.py   (needs dist/amc_rov_tether.fmu)
"""

from __future__ import annotations

import math
import sys
import tempfile
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "python"))
sys.path.insert(0, str(REPO / "tests" / "python"))

from amc_rov.tether_reference import (TetherFmu, TetherLine, moorpy_static, run_fmu,  # noqa: E402
                                      run_moordyn, settle_fmu)
from test_tether_validation import (DYNAMIC_CURRENT, DYNAMIC_TOP, STATIC_CASES,  # noqa: E402
                                    STATIC_LINE, surge)

FMU = REPO / "dist" / "amc_rov_tether.fmu"
IMG = REPO / "docs" / "img"


def static_plot() -> None:
    fig, axes = plt.subplots(1, len(STATIC_CASES), figsize=(11, 4.5))
    for ax, (name, top, vehicle) in zip(axes, STATIC_CASES):
        ref, ta, tb, _, _ = moorpy_static(STATIC_LINE, top, vehicle)
        fmu = TetherFmu(FMU, STATIC_LINE, top, vehicle)
        settle_fmu(fmu, tol=1e-4)
        nodes = fmu.nodes()
        fv, ft = fmu.forces()
        fmu.free()
        ax.plot(ref[:, 0], ref[:, 2], "-", color="0.6", lw=3, label="MoorPy 1.3.0 catenary")
        ax.plot(nodes[:, 0], nodes[:, 2], "o", ms=3, color="C0", label="tether FMU nodes at rest")
        ax.plot([top[0], vehicle[0]], [top[2], vehicle[2]], "s", color="k", ms=6)
        ax.invert_yaxis()
        ax.set_aspect("equal")
        ax.set_xlabel("north [m]")
        ax.set_ylabel("down [m]")
        ax.set_title(f"{name}: TA {ta:.2f} N / {np.linalg.norm(ft):.2f} N, "
                     f"TB {tb:.2f} N / {np.linalg.norm(fv):.2f} N", fontsize=9)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="upper right")
    fig.suptitle("0.2 kg/m, 7.6 mm, EA 50 kN, 20 m line at rest (40 segments); end tensions MoorPy / FMU")
    fig.tight_layout()
    fig.savefig(IMG / "tether_static.png", dpi=110)


def dynamic_plot() -> None:
    line = TetherLine()
    ours = run_fmu(FMU, line, DYNAMIC_TOP, surge, DYNAMIC_CURRENT, hold=60.0, duration=24.0)
    theirs = run_moordyn(line, DYNAMIC_TOP, surge, DYNAMIC_CURRENT, hold=60.0, duration=24.0,
                         folder=Path(tempfile.mkdtemp()) / "moordyn", dtm=1e-4)
    fig = plt.figure(figsize=(12, 7.5))
    grid = fig.add_gridspec(2, 2)
    ax = fig.add_subplot(grid[0, :])
    for k, axis in enumerate("ned"):
        ax.plot(theirs.t, theirs.f_vehicle[:, k], "-", color=f"C{k}", lw=3, alpha=0.4,
                label=f"MoorDyn F_ext_{axis}")
        ax.plot(ours.t, ours.f_vehicle[:, k], "--", color=f"C{k}", lw=1.2, label=f"FMU F_ext_{axis}")
    diff = ours.f_vehicle - theirs.f_vehicle
    rms = math.sqrt(float(np.mean(np.sum(diff**2, axis=1))))
    ax.set_xlabel("time since the surge started [s]")
    ax.set_ylabel("force on the vehicle [N]")
    ax.set_title(f"surge 12 -> 14 -> 12 m north (8 s period) in 0.25 m/s current east: "
                 f"RMS difference {rms:.3f} N", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(ncol=3, fontsize=8)
    side, plan = fig.add_subplot(grid[1, 0]), fig.add_subplot(grid[1, 1])
    for j, t in enumerate((0.0, 4.0, 8.0, 12.0)):
        k = int(round(t / 0.02))
        for run, style, label in ((theirs, "-", "MoorDyn"), (ours, "o", "FMU")):
            kw = dict(color=f"C{j}", ms=3, lw=3, alpha=0.4 if style == "-" else 1.0)
            side.plot(run.nodes[k, :, 0], run.nodes[k, :, 2], style, label=f"{label} t = {t:.0f} s", **kw)
            plan.plot(run.nodes[k, :, 0], run.nodes[k, :, 1], style, **kw)
    side.invert_yaxis()
    side.set_xlabel("north [m]")
    side.set_ylabel("down [m]")
    side.set_title("side view", fontsize=10)
    plan.set_xlabel("north [m]")
    plan.set_ylabel("east [m]")
    plan.set_title("plan view (the current bows the line east)", fontsize=10)
    for a in (side, plan):
        a.grid(alpha=0.3)
    side.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    fig.savefig(IMG / "tether_dynamic.png", dpi=110)


if __name__ == "__main__":
    IMG.mkdir(parents=True, exist_ok=True)
    static_plot()
    dynamic_plot()
    print("wrote", IMG / "tether_static.png", IMG / "tether_dynamic.png")

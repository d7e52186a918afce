"""Cost of one communication step (0.02 s) of the tether FMU next to
MoorDyn's for the same line in the same run (`make tether-cost`):

the default tether (20 m, 20 segments, python/amc_rov/tether_reference.py:
TetherLine()), the top end fixed, the vehicle end surging in a 0.25 m/s
cross current (the dynamic validation case of
tests/python/test_tether_validation.py), after a 10 s hold. Timed: only the
stepping call, fmpy's FMU2Slave.doStep for the FMU (inputs set outside the
timer) and moordyn.Step for MoorDyn (which sets the coupled point's motion
itself), each interleaved round after round so that both see the same
machine load. MoorDyn is timed at dtM = 1e-4 s (the validation's setting)
and at dtM = the FMU's own substep (0.02 s / its substep count).

Prints a table and writes out/tether/cost.json.
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "python"))

from amc_rov.tether_reference import TetherFmu, TetherLine, moordyn_input, ned_to_xyz  # noqa: E402

H = 0.02
TOP = (0.0, 0.0, 1.0)
CURRENT = (0.0, 0.25, 0.0)


def surge(t: float):
    w = 2.0 * math.pi / 8.0
    return (12.0 + 1.0 - math.cos(w * t), 0.0, 9.0), (w * math.sin(w * t), 0.0, 0.0)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--fmu", default=str(REPO / "dist" / "amc_rov_tether.fmu"))
    ap.add_argument("--steps", type=int, default=500, help="timed steps per round")
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--out", default=str(REPO / "out" / "tether" / "cost.json"))
    args = ap.parse_args()

    import moordyn

    line = TetherLine()
    p0, _ = surge(0.0)
    fmu = TetherFmu(args.fmu, line, TOP, p0, CURRENT)
    for _ in range(500):
        fmu.step(H)
    fmu.step(H, *surge(0.0))
    substeps = int(fmu.slave.getInteger([fmu.vr["substeps"]])[0])
    dtms = {"1e-4": 1e-4, "fmu_substep": H / substeps}
    systems = {}
    tmp = Path(tempfile.mkdtemp(prefix="tether_cost_"))
    for key, dtm in dtms.items():
        path = moordyn_input(line, TOP, p0, dtm, tmp / key, CURRENT)
        s = moordyn.Create(str(path))
        moordyn.Init(s, ned_to_xyz(p0), [0.0, 0.0, 0.0])
        for k in range(500):
            moordyn.Step(s, ned_to_xyz(p0), [0.0, 0.0, 0.0], k * H, H)
        systems[key] = [s, 500 * H]

    times = {"fmu": [], **{f"moordyn_{k}": [] for k in dtms}}
    k_motion = 0
    for _ in range(args.rounds):
        # The FMU: doStep alone.
        total = 0.0
        for k in range(args.steps):
            pos, vel = surge((k_motion + k) * H)
            fmu.slave.setReal(fmu.motion_vrs, [*pos, *vel])
            t0 = time.perf_counter_ns()
            fmu.slave.doStep(currentCommunicationPoint=fmu.t, communicationStepSize=H)
            total += time.perf_counter_ns() - t0
            fmu.t += H
        times["fmu"].append(total / args.steps)
        for key in dtms:
            s, t = systems[key]
            total = 0.0
            for k in range(args.steps):
                pos, vel = surge((k_motion + k) * H)
                x, v = ned_to_xyz(pos), ned_to_xyz(vel)
                t0 = time.perf_counter_ns()
                moordyn.Step(s, x, v, t, H)
                total += time.perf_counter_ns() - t0
                t += H
            systems[key][1] = t
            times[f"moordyn_{key}"].append(total / args.steps)
        k_motion += args.steps
    fmu.free()
    for s, _ in systems.values():
        moordyn.Close(s)

    median = {k: statistics.median(v) for k, v in times.items()}
    result = {
        "line": "default tether, 20 m, 20 segments, surge in a 0.25 m/s cross current",
        "communication_step_s": H,
        "fmu_substeps_per_step": substeps,
        "fmu_substep_s": H / substeps,
        "ns_per_step_median": median,
        "ns_per_step_rounds": times,
        "moordyn_over_fmu": {k: median[f"moordyn_{k}"] / median["fmu"] for k in dtms},
        "moordyn_dtM_s": dtms,
    }
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(json.dumps(result, indent=2))
    print(f"one 0.02 s communication step, median of {args.rounds} rounds of {args.steps} steps")
    print(f"  tether FMU (fmpy doStep, {substeps} substeps of {H / substeps:.3e} s): {median['fmu'] / 1e3:9.1f} us")
    for key, dtm in dtms.items():
        m = median[f"moordyn_{key}"]
        print(f"  MoorDyn 2.7.2 (moordyn.Step, RK2, dtM = {dtm:.3e} s):     {m / 1e3:9.1f} us"
              f"  = {m / median['fmu']:.1f} x the FMU")


if __name__ == "__main__":
    main()

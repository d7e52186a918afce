"""Wall-clock cost of a closed-loop mission through both importers (docs/controller.md, "Speed").

    PYTHONPATH=python .venv/bin/python tools/time_missions.py [--mission survey] [--runs 3]

Runs the mission from dist/rov_closed_loop.ssp with our fmpy master and with libcosimpy,
`--runs` times each, and prints the median wall time, the real-time factor and the cost per
communication step (both FMUs plus the importer). A measurement to quote with the machine's
load, not a test.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

from amc_rov import missions as ms


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ssp", default="dist/rov_closed_loop.ssp")
    parser.add_argument("--mission", default="survey", choices=sorted(ms.MISSIONS))
    parser.add_argument("--runs", type=int, default=3)
    args = parser.parse_args()
    mission = ms.MISSIONS[args.mission]
    print(f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    for backend in ("fmpy", "libcosim"):
        times = []
        for _ in range(args.runs):
            t0 = time.perf_counter()
            table = ms.run(mission, args.ssp, backend=backend)
            times.append(time.perf_counter() - t0)
        steps = len(table) - 1
        median = statistics.median(times)
        print(f"{args.mission} {backend}: {mission.stop_time:g} s simulated, {steps} steps, "
              f"median {median:.3f} s of {args.runs} ({', '.join(f'{t:.3f}' for t in times)}), "
              f"{mission.stop_time / median:.0f}x real time, {median / steps * 1e6:.0f} us per step")


if __name__ == "__main__":
    main()

"""Fly the four closed-loop missions of issue 6 with fmpy and libcosim and compare them.

    PYTHONPATH=python .venv/bin/python examples/missions.py \\
        --ssp dist/rov_closed_loop.ssp --out out/missions [--backend fmpy|libcosim|both]

Per mission, in OUT/<name>/: fmpy.csv and/or libcosim.csv (time, plant outputs, controller
outputs), plots.png (top-down track against the planned path with x north up and y east
right, depth, heading, the three voltage commands), metrics.json (metrics of each backend,
their definitions and the max |fmpy - libcosim| per column). OUT/survey.png is the survey
track for the README. A metrics table and the max difference per mission are printed.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "python"))

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from amc_rov import closed_loop  # noqa: E402
from amc_rov.missions import (EFFORT_DOC, ENERGY_DOC, MISSIONS, Mission, format_metrics, run,  # noqa: E402
                              stand_in_controller, wrap_angle)

BACKENDS = {"fmpy": ["fmpy"], "libcosim": ["libcosim"], "both": ["fmpy", "libcosim"]}


def plot_track(ax, mission: Mission, table, label: str = "track", style: str = "-") -> None:
    """Top-down view: east (y) to the right, north (x) up."""
    path = mission.planned_path()
    if len(path) > 1:
        ax.plot([p[1] for p in path], [p[0] for p in path], "k--", lw=1, label="planned path")
    for i, w in enumerate(mission.waypoints):
        ax.add_patch(plt.Circle((w[1], w[0]), 0.5, fill=False, color="0.6", lw=0.8))
        ax.annotate(str(i), (w[1], w[0]), textcoords="offset points", xytext=(4, 4), fontsize=7)
    ax.plot(table["y"], table["x"], style, lw=1.4, label=label)
    ax.plot(table["y"].iloc[0], table["x"].iloc[0], "go", ms=5, label="start")
    ax.plot(table["y"].iloc[-1], table["x"].iloc[-1], "rs", ms=5, label="end")
    cn, ce = mission.plant.get("current_n", 0.0), mission.plant.get("current_e", 0.0)
    if cn or ce:
        x0, x1 = ax.get_xlim()
        y0, y1 = ax.get_ylim()
        scale = 5.0
        ax.annotate("", xy=(x0 + 0.1 * (x1 - x0) + scale * ce, y1 - 0.1 * (y1 - y0) + scale * cn),
                    xytext=(x0 + 0.1 * (x1 - x0), y1 - 0.1 * (y1 - y0)),
                    arrowprops=dict(arrowstyle="->", color="tab:blue"))
        ax.text(x0 + 0.1 * (x1 - x0), y1 - 0.05 * (y1 - y0), f"current {math.hypot(cn, ce):.1f} m/s",
                fontsize=7, color="tab:blue")
    ax.set_xlabel("y east [m]")
    ax.set_ylabel("x north [m]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, alpha=0.3)


def plot_mission(mission: Mission, tables: dict, out: Path) -> None:
    primary = next(iter(tables))
    t = tables[primary]
    fig, axes = plt.subplots(2, 2, figsize=(12, 8))
    plot_track(axes[0, 0], mission, t, label=primary)
    for name, other in list(tables.items())[1:]:
        axes[0, 0].plot(other["y"], other["x"], ":", lw=1, label=name)
    axes[0, 0].legend(fontsize=7, loc="best")
    axes[0, 0].set_title("track (top view)")

    ax = axes[0, 1]
    ax.plot(t["time"], t["z"], label="z")
    ax.plot(t["time"], t["z_d"], "--", label="z_d (controller)")
    ax.invert_yaxis()
    ax.set_ylabel("depth z [m] (down)")
    ax.set_title("depth")
    ax.legend(fontsize=7)

    ax = axes[1, 0]
    # unwrapped, and the reference drawn within half a turn of it, so a heading
    # that crosses +-180 deg is a continuous line
    psi = np.unwrap(t["psi"].to_numpy())
    psi_d = psi + wrap_angle(t["psi_d"].to_numpy() - psi)
    ax.plot(t["time"], np.degrees(psi), label="psi (unwrapped)")
    ax.plot(t["time"], np.degrees(psi_d), "--", label="psi_d (controller)")
    ax.set_ylabel("heading [deg]")
    ax.set_title("heading")
    ax.legend(fontsize=7)

    ax = axes[1, 1]
    for c in ("u1", "u2", "u3"):
        ax.plot(t["time"], t[c], lw=1, label=c)
    ax.set_ylabel("voltage command [V]")
    ax.set_title("thruster voltages")
    ax.legend(fontsize=7)
    for ax in (axes[0, 1], axes[1, 0], axes[1, 1]):
        ax.set_xlabel("time [s]")
        ax.grid(True, alpha=0.3)
    fig.suptitle(f"{mission.title} ({primary})")
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def plot_survey(mission: Mission, table, metrics: dict, out: Path) -> None:
    fig, ax = plt.subplots(figsize=(6, 7.5))
    t_end = metrics.get("mission_time_s", float("nan"))
    during = table if not math.isfinite(t_end) else table[table["time"] <= t_end]
    plot_track(ax, mission, during, label="vehicle until the last waypoint")
    if len(during) < len(table):
        after = table[table["time"] >= t_end]
        ax.plot(after["y"], after["x"], ":", color="0.5", lw=1, label="after (drifting, no station keeping)")
    xs = [w[0] for w in mission.waypoints]
    ys = [w[1] for w in mission.waypoints]
    ax.set_xlim(min(ys) - 3, max(ys) + 3)
    ax.set_ylim(min(xs) - 3, max(xs) + 3)
    ax.set_aspect("equal", adjustable="box")
    ax.set_title("Lawnmower survey, 1.5 m depth, 0.2 m/s cross current\n"
                 f"cross-track RMS {metrics.get('cross_track_rms_m', float('nan')):.3f} m, "
                 f"max {metrics.get('cross_track_max_m', float('nan')):.2f} m, "
                 f"mission time {metrics.get('mission_time_s', float('nan')):.0f} s", fontsize=9)
    ax.legend(fontsize=7, loc="lower right")
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)


def _json_safe(d):
    return {k: (None if isinstance(v, float) and not math.isfinite(v) else v) for k, v in d.items()}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--ssp", default=str(REPO / "dist" / "rov_closed_loop.ssp"),
                        help="the packaged system (default dist/rov_closed_loop.ssp)")
    parser.add_argument("--out", default=str(REPO / "out" / "missions"), help="output directory")
    parser.add_argument("--backend", choices=sorted(BACKENDS), default="both")
    parser.add_argument("--missions", default=",".join(MISSIONS),
                        help=f"comma-separated subset of {','.join(MISSIONS)}")
    parser.add_argument("--no-progress", action="store_true", help="no progress bars")
    parser.add_argument("--stand-in-controller", action="store_true",
                        help="development only: fly with the Python stand-in controller instead of "
                             "the controller FMU (fmpy backend only; the archive needs only the plant)")
    args = parser.parse_args(argv)

    ssp = Path(args.ssp)
    if not ssp.exists():
        parser.error(f"{ssp} does not exist (it is packaged from ssp/SystemStructure.ssd and the two FMUs)")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    if args.stand_in_controller and args.backend != "fmpy":
        parser.error("--stand-in-controller works with --backend fmpy only")
    names = [n.strip() for n in args.missions.split(",") if n.strip()]
    unknown = [n for n in names if n not in MISSIONS]
    if unknown:
        parser.error(f"unknown missions {unknown}; known: {list(MISSIONS)}")

    table_rows, differences = {}, {}
    for name in names:
        mission = MISSIONS[name]
        mdir = out / name
        mdir.mkdir(parents=True, exist_ok=True)
        tables, metrics = {}, {}
        for backend in BACKENDS[args.backend]:
            print(f"{name}: {mission.title} [{backend}]", flush=True)
            extra = {"substitutes": {"controller": stand_in_controller()}} if args.stand_in_controller else {}
            table = run(mission, str(ssp), backend=backend, progress=not args.no_progress, **extra)
            table.to_csv(mdir / f"{backend}.csv", index=False, float_format="%.17g")
            tables[backend] = table
            metrics[backend] = mission.evaluate(table)
            table_rows[f"{name} [{backend}]"] = metrics[backend]
        record = {"mission": mission.title, "notes": mission.notes,
                  "start_values": mission.start_values(), "stop_time": mission.stop_time,
                  "step_size": mission.step_size,
                  "metrics": {b: _json_safe(m) for b, m in metrics.items()},
                  "definitions": {"energy_J": ENERGY_DOC, "effort_V2s": EFFORT_DOC,
                                  "settling": "2 % of the step, or the absolute band in the name",
                                  "cross_track": "horizontal distance to the nearest planned segment",
                                  "cross_track_controller": "the controller's cross_track_error output "
                                                            "(against the segment being flown)"}}
        if len(tables) == 2:
            diff = closed_loop.max_difference(tables["fmpy"], tables["libcosim"])
            record["max_abs_difference_fmpy_libcosim"] = diff
            differences[name] = max(diff.values())
        (mdir / "metrics.json").write_text(json.dumps(record, indent=2))
        plot_mission(mission, tables, mdir / "plots.png")
        if name == "survey":
            first = next(iter(tables))
            plot_survey(mission, tables[first], metrics[first], out / "survey.png")

    print()
    print(format_metrics(table_rows))
    if differences:
        print()
        print("max |fmpy - libcosim| over all columns and samples:")
        for name, d in differences.items():
            print(f"  {name:<10s} {d:.3g}" + ("  (bit-identical)" if d == 0 else ""))
        if any(d != 0 for d in differences.values()):
            print("error: fmpy and libcosim disagree (same FMUs, same step): see the metrics.json "
                  "files; check the master ordering in python/amc_rov/closed_loop.py", file=sys.stderr)
            return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())

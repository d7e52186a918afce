"""Fly the survey and the station keeping on a 20 m tether in a 0.2 m/s current (issue 14).

    PYTHONPATH=python .venv/bin/python examples/missions_tether.py \\
        [--tether dist/rov_closed_loop_tether.ssp] [--free dist/rov_closed_loop.ssp] \\
        [--out out/missions_tether] [--report docs/tether.md --img-dir docs/img] [--workers 2]

For each of missions.TETHER_MISSIONS: flown free (dist/rov_closed_loop.ssp) and on the tether
(dist/rov_closed_loop_tether.ssp: plant + controller + tether FMU between a fixed top end
0.2 m below the surface above the launch point and the stern), the tethered flight with both
fmpy and libcosim. Then the largest lawnmower survey the vehicle still completes on the tether in
that current: the survey scaled by s (area 10 s x 6 s m) flown at a grid of scales on a Dask
LocalCluster (the sweep tool's cluster, amc_rov.sweep.start_local_cluster), refined by
bisection between the last scale that completes and the first that does not. "Completes" means
every waypoint reached within the acceptance radius before the stop time.

Writes OUT/<mission>/{free,tether_fmpy,tether_libcosim}.csv, OUT/metrics.json, the plots
tether_missions.png (tension over time, tracks) and tether_shape.png (side view of the cable),
and with --report rewrites the section between `<!-- tethered-missions:begin -->` and
`<!-- tethered-missions:end -->` of that Markdown file.
"""

from __future__ import annotations

import argparse
import json
import math
import subprocess
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "python"))

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from amc_rov import closed_loop  # noqa: E402
from amc_rov import missions as ms  # noqa: E402

TETHER_SEGMENTS = 20
BEGIN = "<!-- tethered-missions:begin -->"
END = "<!-- tethered-missions:end -->"


def tension_stats(table, t_to: float, t_from: float = 10.0) -> dict[str, float]:
    """Tension at the vehicle end from ``t_from`` s (the cable settling from its initial
    shape) to ``t_to`` (the end of the mission): mean, max, and the largest horizontal pull."""
    after = table[(table["time"] >= t_from) & (table["time"] <= t_to)]
    horizontal = np.hypot(after["F_ext_n"], after["F_ext_e"])
    return {"tension_mean_N": float(after["tension_vehicle"].mean()),
            "tension_max_N": float(after["tension_vehicle"].max()),
            "horizontal_pull_max_N": float(horizontal.max())}


def mission_end(m, table) -> float:
    """The last waypoint's time for a survey (afterwards the vehicle drifts: no station
    keeping), the stop time otherwise."""
    end = m.evaluate(table).get("mission_time_s", math.nan) if m.controller.get("station_keeping") == 0 else math.nan
    return end if math.isfinite(end) else float(table["time"].iloc[-1])


def survey_completes(scale: float, ssp: str) -> dict[str, float]:
    """One tethered survey at ``scale`` (run in a Dask worker)."""
    sys.path.insert(0, str(REPO / "python"))
    from amc_rov import missions

    m = missions.scaled_survey(scale)
    try:
        table = missions.run_with_tether(m, ssp)
    except Exception as e:  # a failed simulation does not complete the survey
        return {"scale": scale, "completed": False, "error": str(e)}
    metrics = m.evaluate(table)
    return {"scale": scale, "area_m2": 60.0 * scale * scale,
            "completed": bool(metrics["waypoints_reached"] == metrics["waypoints"]),
            "waypoints_reached": metrics["waypoints_reached"], "waypoints": metrics["waypoints"],
            "mission_time_s": metrics["mission_time_s"],
            "cross_track_rms_m": metrics["cross_track_rms_m"],
            "tension_max_N": tension_stats(table, mission_end(m, table))["tension_max_N"]}


def largest_survey(ssp: str, workers: int, grid: list[float], refinements: int) -> dict:
    """Grid, then bisection between the last completing and the first failing scale."""
    from distributed import Client

    from amc_rov.sweep import start_local_cluster

    runs = []
    with start_local_cluster(workers) as cluster, Client(cluster) as client:
        futures = client.map(survey_completes, grid, ssp=ssp, pure=False)
        runs += client.gather(futures)
        done = sorted(r["scale"] for r in runs if r["completed"])
        fail = sorted(r["scale"] for r in runs if not r["completed"] and r["scale"] > (done[-1] if done else 0))
        lo, hi = (done[-1] if done else None), (fail[0] if fail else None)
        for _ in range(refinements if lo is not None and hi is not None else 0):
            # two points per round, one per worker: the interval shrinks to a third
            mids = [lo + (hi - lo) / 3, lo + 2 * (hi - lo) / 3]
            res = client.gather(client.map(survey_completes, mids, ssp=ssp, pure=False))
            runs += res
            for r in sorted(res, key=lambda r: r["scale"]):
                if r["completed"] and r["scale"] > lo:
                    lo = r["scale"]
            failing = [r["scale"] for r in res if not r["completed"] and r["scale"] > lo]
            hi = min([hi] + failing)
    runs.sort(key=lambda r: r["scale"])
    return {"runs": runs, "largest_completed_scale": lo, "first_failing_scale": hi,
            "largest_area_m2": None if lo is None else 60.0 * lo * lo}


#: The taut phase's runs: (communication step [s], the tether's coupling, what it is).
TAUT_RUNS = ((0.02, 0, "before issue 22: the end jumps at each communication point"),
             (0.02, None, "the FMU's default coupling (continuous end paths)"),
             (0.005, None, "the FMU's default coupling"))


def taut_phase(ssp: str, t_from: float = 270.0) -> list[dict]:
    """The survey flown on past its last waypoint, at the shipped step with the coupling before
    issue 22 and with the default, and at a short step: the tension at the vehicle once the
    drifting vehicle has pulled the tether taut (from ``t_from``)."""
    import dataclasses

    out = []
    for h, coupling, what in TAUT_RUNS:
        m = dataclasses.replace(ms.TETHER_MISSIONS["survey"], step_size=h)
        values = ms.tether_start_values(m)
        if coupling is not None:
            values["tether"]["coupling"] = coupling
        ten = closed_loop.simulate(ssp, start_values=values, stop_time=m.stop_time, step_size=h)
        late = ten[ten["time"] >= t_from]["tension_vehicle"].to_numpy()
        out.append({"step_s": h, "what": what, "mean_N": float(late.mean()),
                    "std_N": float(late.std()), "max_N": float(late.max())})
    return out


def fmt(v) -> str:
    if isinstance(v, bool):
        return "yes" if v else "no"
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "—"
    return f"{v:.4g}" if isinstance(v, float) else str(v)


def plot_missions(results: dict, out: Path) -> None:
    fig, axes = plt.subplots(2, 2, figsize=(12, 9))
    for col, (name, r) in enumerate(results.items()):
        ax = axes[0, col]
        m = r["mission"]
        path = m.planned_path()
        if len(path) > 1:
            ax.plot([p[1] for p in path], [p[0] for p in path], "k--", lw=1, label="planned")
        else:
            ax.plot(path[-1][1], path[-1][0], "k+", ms=10)
        for w in m.waypoints:
            ax.plot(w[1], w[0], "kx", ms=5)
        ax.plot(r["free"]["y"], r["free"]["x"], lw=1.2, label="free")
        ax.plot(r["tether"]["y"], r["tether"]["x"], lw=1.2, label="on the 20 m tether")
        ax.plot(0, 0, "s", color="0.3", label="tether top end")
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_xlabel("y east [m]")
        ax.set_ylabel("x north [m]")
        ax.set_title(m.title, fontsize=9)
        ax.legend(fontsize=7)
        ax = axes[1, col]
        t = r["tether"]
        ax.plot(t["time"], t["tension_vehicle"], lw=1, label="tension at the vehicle")
        ax.plot(t["time"], np.hypot(t["F_ext_n"], t["F_ext_e"]), lw=1, label="horizontal pull on the vehicle")
        ax.set_ylim(0, max(1.0, 1.3 * float(t["tension_vehicle"][t["time"] >= 10].max())))
        ax.set_xlabel("time [s]")
        ax.set_ylabel("force [N]")
        ax.set_title("tether force on the vehicle", fontsize=9)
        ax.legend(fontsize=7)
    for a in axes.flat:
        a.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def plot_shape(table, segments: int, out: Path, title: str) -> None:
    """Side view: horizontal distance from the top end against depth, at a few times."""
    fig, ax = plt.subplots(figsize=(9, 4.5))
    stop = float(table["time"].iloc[-1])
    for tt in np.linspace(0, stop, 6):
        row = table.iloc[int(np.argmin(np.abs(table["time"] - tt)))]
        n = np.array([row[f"node_{i}_n"] for i in range(segments + 1)])
        e = np.array([row[f"node_{i}_e"] for i in range(segments + 1)])
        d = np.array([row[f"node_{i}_d"] for i in range(segments + 1)])
        ax.plot(np.hypot(n - n[0], e - e[0]), d, ".-", ms=3, lw=1, label=f"t = {row['time']:.0f} s")
        ax.plot(np.hypot(n[-1] - n[0], e[-1] - e[0]), d[-1], "ko", ms=4)
    ax.axhline(0, color="tab:blue", lw=0.8)
    ax.invert_yaxis()
    ax.set_xlabel("horizontal distance from the top end [m]")
    ax.set_ylabel("depth [m]")
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=7)
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def report(results: dict, search: dict | None, imgs: tuple[str, str], taut: list[dict]) -> str:
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=REPO, capture_output=True,
                            text=True).stdout.strip() or "unknown"
    lines = [BEGIN, "",
             "## In the loop: the survey and the station keeping on a 20 m tether",
             "",
             "Generated by `make missions-tether` (`examples/missions_tether.py`; do not edit by hand; "
             f"commit `{commit}`). `dist/rov_closed_loop_tether.ssp` adds this FMU to the plant and "
             "the controller: the plant's attachment point (the stern, att = (−0.2, 0, 0) m) drives the "
             "cable's vehicle end, the cable's force comes back into `F_ext_*`; the top end is fixed "
             "0.2 m below the surface above the launch point; 20 m of the default tether made slightly "
             "heavy (0.05 kg/m, wet weight +0.045 N/m: the FMU has no free surface, so its buoyant "
             "default line would float up out of the water); the cable feels the same current as "
             "the vehicle. Each connection crosses one communication step "
             "(Jacobi, 20 ms). Tensions are taken from 10 s (the cable settling from its initial "
             "shape, a circular arc of unstretched segments when the ends are close) to the end of "
             "the mission (the survey's last waypoint).", "",
             "After the survey's last waypoint the controller stops and the vehicle drifts with the "
             "current until the tether is taut (about 265 s), then hangs on it. A taut cable is a "
             "stiff spring (EA/L = 2.5 kN/m against ~6 kg of vehicle and added mass: period about "
             "0.3 s). Before issue 22 the cable's end jumped to each newly given position and the "
             "coupling chattered at 20 ms; the continuous end paths (\"Coupling\" above) give the "
             "short step's tension. The same flight from 270 s:", "",
             "| communication step | tether coupling | tension mean [N] | standard deviation [N] | max [N] |",
             "|---|---|---|---|---|"] + [
             f"| {r['step_s'] * 1000:g} ms | {r['what']} | {r['mean_N']:.4g} | {r['std_N']:.3g} | "
             f"{r['max_N']:.4g} |" for r in taut] + ["",
             "The mean (the current's drag on vehicle and cable) is the same; the oscillation was "
             "the explicit coupling's.", "",
             f"![Tethered and free missions, tension]({imgs[0]})", "",
             f"![Side view of the cable during the survey]({imgs[1]})", ""]
    for name, r in results.items():
        lines += [f"### {r['mission'].title}", "", "| metric | free | on the tether |", "|---|---|---|"]
        for k, v in r["metrics_free"].items():
            lines.append(f"| {k} | {fmt(v)} | {fmt(r['metrics_tether'].get(k))} |")
        for k, v in r["tension"].items():
            lines.append(f"| {k} | — | {fmt(v)} |")
        if "max_difference" in r:
            d = r["max_difference"]
            lines += ["", f"Tethered flight, fmpy against libcosim: max |difference| over all "
                          f"{len(r['tether'].columns)} columns and samples = {d:.3g}"
                      + (" (bit-identical)." if d == 0 else ".")]
        lines.append("")
    if search is not None:
        lo, hi = search["largest_completed_scale"], search["first_failing_scale"]
        lines += ["### The largest survey on the tether in 0.2 m/s", "",
                  "The survey (c) scaled by s (legs 10 s m long, 2 s m apart, area 60 s² m²), flown on "
                  "the tether at a grid of scales and refined by bisection, in parallel on a Dask "
                  "LocalCluster (`amc_rov.sweep.start_local_cluster`); *completed* = every waypoint "
                  "reached within the acceptance radius before the stop time (300 s · s).", "",
                  "| scale s | area [m²] | completed | waypoints | mission time [s] | cross-track RMS [m] | max tension [N] |",
                  "|---|---|---|---|---|---|---|"]
        for r in search["runs"]:
            lines.append(f"| {r['scale']:.4g} | {fmt(r.get('area_m2'))} | {fmt(r['completed'])} | "
                         f"{fmt(r.get('waypoints_reached'))}/{fmt(r.get('waypoints'))} | "
                         f"{fmt(r.get('mission_time_s'))} | {fmt(r.get('cross_track_rms_m'))} | "
                         f"{fmt(r.get('tension_max_N'))} |")
        if lo is not None:
            lines += ["", f"**Largest survey completed: s = {lo:.3g}, {10 * lo:.1f} m × {6 * lo:.1f} m = "
                          f"{60 * lo * lo:.0f} m²**" + (f"; s = {hi:.3g} fails." if hi is not None else
                                                         " (no failing scale in the grid).")]
            # The reach: the far corner (10 s, 6 s, 1.5) must come within the acceptance radius
            # (0.5 m) of CO, with CO 0.2 m ahead of the tether's attachment point and the cable
            # at most its length L = 20 m from the top end (0, 0, 0.2).
            reach = math.sqrt(((20.0 + 0.2 + ms.ACCEPTANCE_RADIUS) ** 2 - 1.3 ** 2) / 136.0)
            lines += ["", f"For comparison, the tether's reach alone: the far corner (10 s, 6 s) at 1.5 m "
                          f"depth is within {ms.ACCEPTANCE_RADIUS:g} m of a CO that is 0.2 m ahead of the "
                          f"end of a straight 20 m cable from the top end for s ≤ {reach:.3f}. The search "
                          "brackets the limit at that geometric bound: in 0.2 m/s the cable's drag "
                          "does not stop the survey, its length does (the last completing runs end with "
                          "the cable pulled taut, hence their peak tension)."]
        lines.append("")
    lines.append(END)
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--tether", default=str(REPO / "dist" / "rov_closed_loop_tether.ssp"))
    parser.add_argument("--free", default=str(REPO / "dist" / "rov_closed_loop.ssp"))
    parser.add_argument("--out", default=str(REPO / "out" / "missions_tether"))
    parser.add_argument("--report", help="Markdown file whose tethered-missions section is rewritten")
    parser.add_argument("--img-dir", help="where the plots go (default OUT)")
    parser.add_argument("--workers", type=int, default=None, help="Dask workers (default: one per core)")
    parser.add_argument("--grid", default="1,1.25,1.5,1.75,2,2.5",
                        help="survey scales of the search's first round")
    parser.add_argument("--refinements", type=int, default=2, help="bisection rounds after the grid")
    parser.add_argument("--no-search", action="store_true", help="skip the largest-survey search")
    args = parser.parse_args(argv)
    for ssp in (args.tether, args.free):
        if not Path(ssp).exists():
            parser.error(f"{ssp} does not exist; build it with `make fmu`")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    img_dir = Path(args.img_dir) if args.img_dir else out
    img_dir.mkdir(parents=True, exist_ok=True)

    results = {}
    for name, m in ms.TETHER_MISSIONS.items():
        t0 = time.perf_counter()
        free = ms.run(m, args.free)
        tether = ms.run_with_tether(m, args.tether)
        other = ms.run_with_tether(m, args.tether, backend="libcosim")
        r = {"mission": m, "free": free, "tether": tether,
             "metrics_free": m.evaluate(free), "metrics_tether": m.evaluate(tether),
             "tension": tension_stats(tether, mission_end(m, tether)),
             "max_difference": max(closed_loop.max_difference(tether, other).values())}
        results[name] = r
        mdir = out / name
        mdir.mkdir(exist_ok=True)
        free.to_csv(mdir / "free.csv", index=False, float_format="%.17g")
        tether.to_csv(mdir / "tether_fmpy.csv", index=False, float_format="%.17g")
        other.to_csv(mdir / "tether_libcosim.csv", index=False, float_format="%.17g")
        print(f"{name}: flown in {time.perf_counter() - t0:.1f} s; tension mean "
              f"{r['tension']['tension_mean_N']:.2f} N, max {r['tension']['tension_max_N']:.2f} N; "
              f"fmpy vs libcosim {r['max_difference']:.3g}", flush=True)
    search = None
    if not args.no_search:
        t0 = time.perf_counter()
        grid = [float(g) for g in args.grid.split(",")]
        search = largest_survey(args.tether, args.workers, grid, args.refinements)
        print(f"largest survey on the tether: scale {search['largest_completed_scale']} "
              f"(first failing {search['first_failing_scale']}), {len(search['runs'])} runs in "
              f"{time.perf_counter() - t0:.0f} s", flush=True)
    mission_png, shape_png = img_dir / "tether_missions.png", img_dir / "tether_shape.png"
    plot_missions(results, mission_png)
    # the SSP keeps the FMU's default of 20 segments (nodes 0..20; the slots beyond repeat the
    # vehicle end)
    plot_shape(results["survey"]["tether"], TETHER_SEGMENTS, shape_png,
               "Survey on the 20 m tether: side view of the cable (black dot: the vehicle end)")
    safe = lambda d: {k: (v if not isinstance(v, float) or math.isfinite(v) else None) for k, v in d.items()}  # noqa: E731
    (out / "metrics.json").write_text(json.dumps({
        name: {"mission": r["mission"].title, "free": safe(r["metrics_free"]),
               "tether": safe(r["metrics_tether"]), "tension": safe(r["tension"]),
               "max_abs_difference_fmpy_libcosim": r["max_difference"]} for name, r in results.items()}
        | ({"largest_survey": search} if search else {}), indent=2, default=str))
    print(f"wrote {out}/, {mission_png}, {shape_png}")
    if args.report:
        doc = Path(args.report)
        text = doc.read_text()
        rel = lambda p: str(Path(p).resolve().relative_to(doc.resolve().parent))  # noqa: E731
        taut = taut_phase(args.tether)
        section = report(results, search, (rel(mission_png), rel(shape_png)), taut)
        if BEGIN in text and END in text:
            text = text[:text.index(BEGIN)] + section + text[text.index(END) + len(END):]
        else:
            text = text.rstrip("\n") + "\n\n" + section + "\n"
        doc.write_text(text)
        print(f"rewrote the tethered-missions section of {doc}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

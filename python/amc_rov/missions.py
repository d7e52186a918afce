"""The four closed-loop missions of issue 6 and the metrics that judge them.

A :class:`Mission` is pure data: start values for the ``plant`` and the ``controller``
components of ``dist/rov_closed_loop.ssp`` (the plant's start values of x ... r are its
initial state; its current inputs are set once and held), the planned path, the duration
and the communication step. :func:`run` flies it with either backend of
:mod:`amc_rov.closed_loop`; :meth:`Mission.evaluate` turns the table into metrics.

Metric definitions (all computed on the table sampled at the communication step h):

* settling time: the first time after which the signal stays inside the band around the
  target for the rest of the run. The band is absolute (``band`` in the signal's unit) when
  given, else 2 % of the step |target - y(0)|. NaN when the last sample is outside the band.
* overshoot: the largest excursion past the target in the direction of the step, in % of
  the step |target - y(0)| (0 when the signal never passes the target).
* steady-state error: target minus the mean of the signal over the last ``window`` seconds
  (signed; heading errors are wrapped to (-pi, pi]).
* cross-track error: the horizontal distance from the position to the nearest segment of the
  planned path (polyline through the waypoints); RMS and max over the mission. Near a corner
  this is smaller than the error against the segment being flown, so the controller's own
  ``cross_track_error`` output (signed, against the current segment, which starts at the
  vehicle's position for the first one) is reported too: ``cross_track_controller_*``.
* waypoints reached: a waypoint counts as reached when the horizontal distance to it drops
  below the acceptance radius at some sample.
* mission time: the first time the controller's ``waypoint_index`` equals the number of
  waypoints (NaN if it never does).
* station-keeping error: horizontal distance to the station point, RMS and max, from
  ``settle`` seconds after the station was reached to the end.
* energy [J] = integral of sum_i |T_i * v_i| dt, with T1..T3 the plant's delivered thrusts and
  v_i = d_i . (v_o + omega x r_i) the velocity of thruster i's mount point along its axis d_i
  (with the default geometry: u + 0.095 r for the port thruster, u - 0.095 r for the starboard
  one, w for the vertical one), by the trapezoidal rule: the mechanical power the thrusters put
  into the vehicle's motion (the plant has no electrical model for sum |u_i I_i|).
* actuator effort [V^2 s] = integral of sum_i u_i^2 dt with u1..u3 the controller's voltage
  commands, which are held over each step (rectangle rule on the zero-order hold).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Callable, Mapping, Sequence

import numpy as np
import pandas as pd

ACCEPTANCE_RADIUS = 0.5  # [m] radius used by the metrics (the controller's own radius is its parameter)

ENERGY_DOC = ("energy = ∫ Σ|T_i·v_i| dt, v_i the thruster mount's velocity along its axis "
              "(u ± 0.095 r for T1, T2; w for T3), trapezoidal [J]")

THRUSTERS = (
    # (position r_i [m], direction d_i) in the body frame: the plant FMU's default
    # t{i}_x, t{i}_y, t{i}_z, t{i}_dx, t{i}_dy, t{i}_dz (a test checks them against it)
    ((-0.20659356074107096, -0.095, 0.0), (1.0, 0.0, 0.0)),
    ((-0.20659356074107096, 0.095, 0.0), (1.0, 0.0, 0.0)),
    ((0.0, 0.0, 0.0), (0.0, 0.0, 1.0)),
)
EFFORT_DOC = "effort = ∫ Σ u_i² dt over the held voltage commands [V²·s]"


# --------------------------------------------------------------------------
# Metrics on signals
# --------------------------------------------------------------------------

def wrap_angle(a: np.ndarray | float) -> np.ndarray | float:
    """Angle wrapped to (-pi, pi]."""
    w = np.mod(np.asarray(a, dtype=float) + np.pi, 2.0 * np.pi) - np.pi
    w = np.where(w == -np.pi, np.pi, w)
    return float(w) if np.ndim(w) == 0 else w


def settling_time(t: np.ndarray, y: np.ndarray, target: float, band: float | None = None,
                  fraction: float = 0.02) -> float:
    """First time after which |y - target| <= band for good (NaN if not settled at the end).

    ``band`` absolute; default ``fraction`` (2 %) of |target - y[0]|.
    """
    t, y = np.asarray(t, float), np.asarray(y, float)
    if band is None:
        band = fraction * abs(target - y[0])
    outside = np.abs(y - target) > band
    if outside[-1]:
        return math.nan
    if not outside.any():
        return float(t[0])
    last_out = np.nonzero(outside)[0][-1]
    return float(t[last_out + 1])


def overshoot(y: np.ndarray, target: float, y0: float | None = None) -> float:
    """Largest excursion beyond the target in the direction of the step, in % of the step."""
    y = np.asarray(y, float)
    y0 = y[0] if y0 is None else y0
    step = target - y0
    if step == 0:
        return 0.0
    past = (y - target) * np.sign(step)
    return float(max(0.0, past.max()) / abs(step) * 100.0)


def steady_state_error(t: np.ndarray, y: np.ndarray, target: float, window: float = 10.0,
                       angle: bool = False) -> float:
    """target - mean(y over the last ``window`` s); angles compared wrapped."""
    t, y = np.asarray(t, float), np.asarray(y, float)
    sel = t >= t[-1] - window
    err = target - y[sel]
    if angle:
        err = wrap_angle(err)
    return float(np.mean(err))


def max_abs_error_after(t: np.ndarray, y: np.ndarray, target: float, t_from: float,
                        angle: bool = False) -> float:
    """max |target - y| for t >= t_from (NaN when t_from is NaN or past the end)."""
    t, y = np.asarray(t, float), np.asarray(y, float)
    if not np.isfinite(t_from):
        return math.nan
    sel = t >= t_from
    if not sel.any():
        return math.nan
    err = target - y[sel]
    if angle:
        err = wrap_angle(err)
    return float(np.max(np.abs(err)))


def distance_to_path(px: np.ndarray, py: np.ndarray, path: Sequence[Sequence[float]]) -> np.ndarray:
    """Horizontal distance from each point (px, py) to the nearest segment of the polyline."""
    px, py = np.asarray(px, float), np.asarray(py, float)
    pts = np.asarray([(p[0], p[1]) for p in path], float)
    if len(pts) == 1:
        return np.hypot(px - pts[0, 0], py - pts[0, 1])
    best = np.full(px.shape, np.inf)
    for (ax, ay), (bx, by) in zip(pts[:-1], pts[1:]):
        dx, dy = bx - ax, by - ay
        length2 = dx * dx + dy * dy
        s = np.zeros_like(px) if length2 == 0 else np.clip(((px - ax) * dx + (py - ay) * dy) / length2, 0, 1)
        best = np.minimum(best, np.hypot(px - (ax + s * dx), py - (ay + s * dy)))
    return best


def rms(a: np.ndarray) -> float:
    a = np.asarray(a, float)
    return float(np.sqrt(np.mean(a * a))) if a.size else math.nan


def waypoints_reached(px: np.ndarray, py: np.ndarray, waypoints: Sequence[Sequence[float]],
                      radius: float = ACCEPTANCE_RADIUS) -> list[bool]:
    """Per waypoint: did the horizontal distance drop to <= radius at some sample."""
    px, py = np.asarray(px, float), np.asarray(py, float)
    return [bool(np.min(np.hypot(px - w[0], py - w[1])) <= radius) for w in waypoints]


def mission_time(t: np.ndarray, waypoint_index: np.ndarray, n_waypoints: int) -> float:
    """First time waypoint_index >= n_waypoints (NaN if never)."""
    idx = np.nonzero(np.asarray(waypoint_index) >= n_waypoints)[0]
    return float(np.asarray(t)[idx[0]]) if idx.size else math.nan


def energy(t: np.ndarray, thrusts: Sequence[np.ndarray], velocities: Sequence[np.ndarray]) -> float:
    """∫ Σ_i |T_i v_i| dt by the trapezoidal rule [J]."""
    t = np.asarray(t, float)
    power = sum(np.abs(np.asarray(T, float) * np.asarray(v, float)) for T, v in zip(thrusts, velocities))
    return float(np.sum(0.5 * (power[1:] + power[:-1]) * np.diff(t)))


def effort(t: np.ndarray, commands: Sequence[np.ndarray]) -> float:
    """∫ Σ_i u_i² dt, each sample held until the next (rectangle rule) [V² s]."""
    t = np.asarray(t, float)
    sq = sum(np.asarray(u, float) ** 2 for u in commands)
    return float(np.sum(sq[:-1] * np.diff(t)))


def thruster_axis_velocities(table: pd.DataFrame) -> list[np.ndarray]:
    """v_i = d_i . (v_o + omega x r_i) for each thruster of :data:`THRUSTERS`."""
    v = [table[c].to_numpy() for c in ("u", "v", "w")]
    w = [table[c].to_numpy() for c in ("p", "q", "r")]
    out = []
    for (rx, ry, rz), (dx, dy, dz) in THRUSTERS:
        vx = v[0] + w[1] * rz - w[2] * ry
        vy = v[1] + w[2] * rx - w[0] * rz
        vz = v[2] + w[0] * ry - w[1] * rx
        out.append(dx * vx + dy * vy + dz * vz)
    return out


def energy_and_effort(table: pd.DataFrame) -> dict[str, float]:
    t = table["time"].to_numpy()
    return {
        "energy_J": energy(t, [table[c].to_numpy() for c in ("T1", "T2", "T3")],
                           thruster_axis_velocities(table)),
        "effort_V2s": effort(t, [table[c].to_numpy() for c in ("u1", "u2", "u3")]),
    }


# --------------------------------------------------------------------------
# Missions
# --------------------------------------------------------------------------

def waypoint_string(waypoints: Sequence[Sequence[float]]) -> str:
    """The controller's ``waypoints`` format: "x,y,z;x,y,z;..." (m, NED)."""
    return ";".join(",".join(f"{c:g}" for c in w) for w in waypoints)


@dataclass
class Mission:
    name: str
    title: str
    plant: dict[str, Any]  # start values of the plant (initial state, currents)
    controller: dict[str, Any]  # start values of the controller (mode, references, waypoints)
    stop_time: float
    step_size: float = 0.02
    waypoints: list[tuple[float, float, float]] = field(default_factory=list)
    evaluate_fn: Callable[["Mission", pd.DataFrame], dict[str, float]] | None = None
    notes: str = ""

    def start_values(self) -> dict[str, dict[str, Any]]:
        controller = dict(self.controller)
        if self.waypoints:
            controller["waypoints"] = waypoint_string(self.waypoints)
        return {"plant": dict(self.plant), "controller": controller}

    def planned_path(self) -> list[tuple[float, float]]:
        """Start position followed by the waypoints (horizontal)."""
        start = (self.plant.get("x", 0.0), self.plant.get("y", 0.0))
        path = [start] + [(w[0], w[1]) for w in self.waypoints]
        return [p for i, p in enumerate(path) if i == 0 or p != path[i - 1]]

    def evaluate(self, table: pd.DataFrame) -> dict[str, float]:
        metrics = self.evaluate_fn(self, table) if self.evaluate_fn else {}
        metrics.update(energy_and_effort(table))
        return metrics


def _dive_metrics(m: Mission, table: pd.DataFrame) -> dict[str, float]:
    t, z = table["time"].to_numpy(), table["z"].to_numpy()
    target = m.controller["z_ref"]
    ts2 = settling_time(t, z, target)  # 2 % band of the 2 m step = 4 cm
    ts5cm = settling_time(t, z, target, band=0.05)
    return {
        "settling_time_2pct_s": ts2,
        "settling_time_5cm_s": ts5cm,
        "overshoot_pct": overshoot(z, target),
        "steady_state_error_m": steady_state_error(t, z, target),
        # the hold requirement: within 5 cm of 2 m from 30 s on (a fixed window, so it is not
        # implied by the settling time's own band)
        "hold_depth_error_max_m": max_abs_error_after(t, z, target, 30.0),
        "max_heading_error_deg": math.degrees(float(np.max(np.abs(wrap_angle(table["psi"].to_numpy()
                                                                             - m.controller["psi_ref"]))))),
        "max_horizontal_drift_m": float(np.max(np.hypot(table["x"] - m.plant.get("x", 0.0),
                                                        table["y"] - m.plant.get("y", 0.0)))),
    }


def _heading_metrics(m: Mission, table: pd.DataFrame) -> dict[str, float]:
    t, psi = table["time"].to_numpy(), table["psi"].to_numpy()
    target = m.controller["psi_ref"]
    # unwrap so that a 90 deg step is a step (heading stays within (-pi, pi] here anyway)
    psi_u = np.unwrap(psi)
    ts2 = settling_time(t, psi_u, target)  # 2 % of 90 deg = 1.8 deg
    return {
        "settling_time_2pct_s": ts2,
        "overshoot_pct": overshoot(psi_u, target),
        "steady_state_error_deg": math.degrees(steady_state_error(t, psi, target, angle=True)),
        "max_heading_error_after_settling_deg": math.degrees(max_abs_error_after(t, psi, target, ts2, angle=True)),
        "max_depth_error_m": float(np.max(np.abs(table["z"].to_numpy() - m.controller["z_ref"]))),
        "max_horizontal_drift_m": float(np.max(np.hypot(table["x"] - m.plant.get("x", 0.0),
                                                        table["y"] - m.plant.get("y", 0.0)))),
    }


def _path_metrics(m: Mission, table: pd.DataFrame) -> dict[str, float]:
    t = table["time"].to_numpy()
    x, y, z = table["x"].to_numpy(), table["y"].to_numpy(), table["z"].to_numpy()
    n = len(m.waypoints)
    t_mission = mission_time(t, table["waypoint_index"].to_numpy(), n)
    until = t <= (t_mission if np.isfinite(t_mission) else t[-1])
    xte = distance_to_path(x[until], y[until], m.planned_path())
    reached = waypoints_reached(x, y, m.waypoints)
    depth_ref = m.waypoints[0][2]
    settled_depth = t >= 30.0
    return {
        "waypoints_reached": float(sum(reached)),
        "waypoints": float(n),
        "mission_time_s": t_mission,
        "cross_track_rms_m": rms(xte),
        "cross_track_max_m": float(np.max(xte)),
        "cross_track_controller_rms_m": rms(table["cross_track_error"].to_numpy()[until]),
        "cross_track_controller_max_m": float(np.max(np.abs(table["cross_track_error"].to_numpy()[until]))),
        "depth_rms_error_m": rms(z[settled_depth & until] - depth_ref),
    }


def _station_metrics(m: Mission, table: pd.DataFrame, settle: float = 30.0) -> dict[str, float]:
    t = table["time"].to_numpy()
    x, y, z = table["x"].to_numpy(), table["y"].to_numpy(), table["z"].to_numpy()
    sx, sy, sz = m.waypoints[-1]
    n = len(m.waypoints)
    t_reached = mission_time(t, table["waypoint_index"].to_numpy(), n)
    d = np.hypot(x - sx, y - sy)
    if np.isfinite(t_reached):
        sel = t >= t_reached + settle
    else:
        sel = np.zeros_like(t, dtype=bool)
    return {
        "time_to_station_s": t_reached,
        "station_error_rms_m": rms(d[sel]) if sel.any() else math.nan,
        "station_error_max_m": float(np.max(d[sel])) if sel.any() else math.nan,
        "station_depth_error_max_m": float(np.max(np.abs(z[sel] - sz))) if sel.any() else math.nan,
        "final_distance_m": float(d[-1]),
    }


SURVEY_DEPTH = 1.5
SURVEY_WAYPOINTS = [(0.0, 0.0, SURVEY_DEPTH), (10.0, 0.0, SURVEY_DEPTH), (10.0, 2.0, SURVEY_DEPTH),
                    (0.0, 2.0, SURVEY_DEPTH), (0.0, 4.0, SURVEY_DEPTH), (10.0, 4.0, SURVEY_DEPTH),
                    (10.0, 6.0, SURVEY_DEPTH), (0.0, 6.0, SURVEY_DEPTH)]

MISSIONS: dict[str, Mission] = {
    "dive": Mission(
        name="dive", title="(a) dive from the surface to 2 m and hold",
        plant={"z": 0.0},
        controller={"guidance": 0, "z_ref": 2.0, "psi_ref": 0.0, "u_ref": 0.0},
        stop_time=60.0,
        evaluate_fn=_dive_metrics,
        notes="references from the inputs (guidance = 0); the vehicle starts at rest at the surface",
    ),
    "heading": Mission(
        name="heading", title="(b) 90 deg heading change at 1 m depth",
        plant={"z": 1.0},
        controller={"guidance": 0, "z_ref": 1.0, "psi_ref": math.pi / 2, "u_ref": 0.0},
        stop_time=40.0,
        evaluate_fn=_heading_metrics,
        notes="starts at rest at 1 m, heading north; turns on the spot to east",
    ),
    "survey": Mission(
        name="survey", title="(c) lawnmower survey 10 m x 6 m at 1.5 m in a 0.2 m/s cross current",
        plant={"z": SURVEY_DEPTH, "current_e": 0.2},
        controller={"guidance": 1, "station_keeping": 0},
        waypoints=SURVEY_WAYPOINTS,
        stop_time=300.0,
        evaluate_fn=_path_metrics,
        notes="legs along north (x) at y = 0, 2, 4, 6 m; the vehicle starts at rest at the first "
              "waypoint at survey depth; current 0.2 m/s towards east",
    ),
    "station": Mission(
        name="station", title="(d) station keeping at (2, 0, 1.5) in a 0.1 m/s diagonal current",
        plant={"z": 0.0, "current_n": 0.1 / math.sqrt(2), "current_e": 0.1 / math.sqrt(2)},
        controller={"guidance": 1, "station_keeping": 1},
        waypoints=[(2.0, 0.0, 1.5)],
        stop_time=120.0,
        evaluate_fn=_station_metrics,
        notes="goes from the surface at the origin to the point, then holds it; current 0.1 m/s "
              "towards north-east (45 deg off the approach, so it has to be held with the two surge "
              "thrusters alone); station errors from 30 s after the point was reached",
    ),
}


def run(mission: Mission, ssp: str, backend: str = "fmpy", progress: bool = False, **kwargs) -> pd.DataFrame:
    """Fly a mission with ``backend`` ("fmpy" or "libcosim")."""
    from amc_rov import closed_loop

    return closed_loop.simulate(ssp, backend=backend, start_values=mission.start_values(),
                                stop_time=mission.stop_time, step_size=mission.step_size,
                                progress=progress, **kwargs)


# --------------------------------------------------------------------------
# Sensors and navigation in the loop (issue 13)
# --------------------------------------------------------------------------

#: The estimated states the navigation FMU gives the controller (the plant's output names).
NAV_STATES = ["x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r"]


def sensor_start_values(mission: Mission, seed: int = 1) -> dict[str, dict[str, Any]]:
    """Start values for ``dist/rov_closed_loop_sensors.ssp``: the mission's, the navigation
    filter started at the launch pose the mission gives the plant (a vehicle is launched
    from a known point), and the sensors' noise seed."""
    values = mission.start_values()
    p = mission.plant
    values["nav"] = {"x0": p.get("x", 0.0), "y0": p.get("y", 0.0), "z0": p.get("z", 0.0),
                     "psi0": p.get("psi", 0.0)}
    values["sensors"] = {"seed": seed}
    return values


def run_with_sensors(mission: Mission, ssp: str, backend: str = "fmpy", seed: int = 1,
                     progress: bool = False) -> pd.DataFrame:
    """Fly a mission through the sensors-in-the-loop system (plant -> sensors -> navigation
    -> controller). The table has the true state under the plant's names (``x`` ...), so
    :meth:`Mission.evaluate` measures what the vehicle really did, and the estimates as
    ``nav_x`` ...; the sensor readings keep their own names."""
    from amc_rov import closed_loop

    table = closed_loop.simulate(ssp, backend=backend, start_values=sensor_start_values(mission, seed),
                                 stop_time=mission.stop_time, step_size=mission.step_size,
                                 progress=progress)
    rename = {}
    for n in NAV_STATES:
        rename[f"plant.{n}"] = n
        rename[f"nav.{n}"] = f"nav_{n}"
    return table.rename(columns=rename)


def navigation_errors(table: pd.DataFrame) -> dict[str, float]:
    """RMS and largest |estimate - truth| over the mission of the horizontal position error
    (m), depth, heading (wrapped, deg), surge speed and yaw rate."""
    e = {n: table[f"nav_{n}"].to_numpy() - table[n].to_numpy() for n in NAV_STATES}
    e["psi"] = np.degrees(wrap_angle(e["psi"]))
    horizontal = np.hypot(e["x"], e["y"])
    out = {"position error rms [m]": rms(horizontal),
           "position error max [m]": float(np.max(horizontal))}
    for n, label in [("z", "depth error"), ("psi", "heading error"), ("u", "surge speed error"),
                     ("r", "yaw rate error")]:
        unit = {"z": "m", "psi": "deg", "u": "m/s", "r": "rad/s"}[n]
        out[f"{label} rms [{unit}]"] = rms(e[n])
        out[f"{label} max [{unit}]"] = float(np.max(np.abs(e[n])))
    return out


# --------------------------------------------------------------------------
# On a tether (issue 14)
# --------------------------------------------------------------------------

#: The missions flown on the tether, all in a 0.2 m/s current: the survey as it is (cross
#: current towards east) and the station keeping with the current raised to 0.2 m/s, still
#: towards north-east.
TETHER_MISSIONS = {
    "survey": MISSIONS["survey"],
    "station": Mission(
        name="station", title="(d') station keeping at (2, 0, 1.5) in a 0.2 m/s diagonal current",
        plant={"z": 0.0, "current_n": 0.2 / math.sqrt(2), "current_e": 0.2 / math.sqrt(2)},
        controller={"guidance": 1, "station_keeping": 1},
        waypoints=[(2.0, 0.0, 1.5)],
        stop_time=120.0,
        evaluate_fn=_station_metrics,
        notes="as (d) with twice the current"),
}


def scaled_survey(scale: float) -> Mission:
    """The lawnmower survey (c) with its legs and their spacing scaled by ``scale`` (area
    10 s x 6 s m, same depth, same 0.2 m/s cross current) and the stop time scaled with it."""
    base = MISSIONS["survey"]
    return Mission(
        name=f"survey x{scale:g}", title=f"lawnmower survey {10 * scale:g} m x {6 * scale:g} m",
        plant=dict(base.plant), controller=dict(base.controller),
        waypoints=[(x * scale, y * scale, z) for x, y, z in base.waypoints],
        stop_time=base.stop_time * max(scale, 1.0), evaluate_fn=_path_metrics,
        notes=f"survey (c) scaled by {scale:g}")


def tether_start_values(mission: Mission, length: float | None = None) -> dict[str, dict[str, Any]]:
    """Start values for ``dist/rov_closed_loop_tether.ssp``: the mission's, the same current
    for the tether as for the plant, and optionally another tether length."""
    values = mission.start_values()
    tether = {f"current_{c}": mission.plant.get(f"current_{c}", 0.0) for c in "ned"}
    if length is not None:
        tether["length"] = length
    values["tether"] = tether
    return values


def run_with_tether(mission: Mission, ssp: str, backend: str = "fmpy", length: float | None = None,
                    progress: bool = False) -> pd.DataFrame:
    """Fly a mission through the tethered system (plant + controller + tether); the table has
    the plant's and controller's outputs as :func:`run` gives them, plus the tether's
    (``F_ext_n`` ..., ``tension_top``, ``tension_vehicle``)."""
    from amc_rov import closed_loop

    return closed_loop.simulate(ssp, backend=backend, start_values=tether_start_values(mission, length),
                                stop_time=mission.stop_time, step_size=mission.step_size,
                                progress=progress)


def format_metrics(rows: Mapping[str, Mapping[str, float]]) -> str:
    """A plain-text table: one block per mission, metric name and value."""
    lines = []
    for mission, metrics in rows.items():
        lines.append(f"{mission}")
        for k, v in metrics.items():
            lines.append(f"  {k:<40s} {v:12.5g}")
    lines.append(f"  ({ENERGY_DOC}; {EFFORT_DOC})")
    return "\n".join(lines)


__all__ = ["Mission", "MISSIONS", "run", "run_with_sensors", "sensor_start_values",
           "navigation_errors", "NAV_STATES", "TETHER_MISSIONS", "tether_start_values",
           "run_with_tether", "scaled_survey", "settling_time", "overshoot", "steady_state_error",
           "max_abs_error_after", "distance_to_path", "waypoints_reached", "mission_time", "energy",
           "effort", "energy_and_effort", "wrap_angle", "rms", "waypoint_string", "format_metrics",
           "ACCEPTANCE_RADIUS", "ENERGY_DOC", "EFFORT_DOC"]


# --------------------------------------------------------------------------
# A Python stand-in for the controller FMU (development only)
# --------------------------------------------------------------------------

def _stand_in_class():
    from amc_rov.closed_loop import PythonComponent

    state = ["x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r"]

    class StandInController(PythonComponent):
        """A rough PID + LOS controller with the FMU's variables (see controller_interface.md).

        Sampled like the FMU: ``step(t, h)`` reads the measurement at t and sets the
        commands, so the plant applies them one step later. Used only to exercise the
        missions, tables and plots while dist/amc_rov_pid.fmu is not available; its gains
        are guesses, not the FMU's.
        """

        VARIABLES = {
            **{n: ("Real", "input", 0.0) for n in state + ["z_ref", "psi_ref", "u_ref"]},
            **{n: ("Real", "output", 0.0) for n in ["u1", "u2", "u3", "psi_d", "z_d", "u_d",
                                                    "cross_track_error"]},
            "waypoint_index": ("Integer", "output", 0),
            "Kp_z": ("Real", "parameter", 30.0), "Ki_z": ("Real", "parameter", 3.0),
            "Kd_z": ("Real", "parameter", 60.0),
            "Kp_psi": ("Real", "parameter", 8.0), "Ki_psi": ("Real", "parameter", 0.2),
            "Kd_psi": ("Real", "parameter", 3.0),
            "Kp_u": ("Real", "parameter", 40.0), "Ki_u": ("Real", "parameter", 20.0),
            "Kd_u": ("Real", "parameter", 0.0),
            "u_max": ("Real", "parameter", 12.0), "cruise_speed": ("Real", "parameter", 0.3),
            "los_lookahead": ("Real", "parameter", 1.5), "los_ki": ("Real", "parameter", 0.05),
            "acceptance_radius": ("Real", "parameter", 0.4), "station_gain": ("Real", "parameter", 0.3),
            "guidance": ("Integer", "parameter", 0), "station_keeping": ("Integer", "parameter", 0),
            "waypoints": ("String", "parameter", ""), "waypoints_file": ("String", "parameter", ""),
        }

        def initialize(self) -> None:
            v = self.values
            self.wps = [tuple(float(c) for c in w.split(",")) for w in v["waypoints"].split(";") if w.strip()]
            if v["guidance"] == 1 and not self.wps:
                raise ValueError("guidance = 1 needs waypoints")
            self.i_z = self.i_psi = self.i_u = self.i_los = 0.0
            self.index = 0
            self.prev = (v["x"], v["y"])

        def step(self, t: float, h: float) -> None:
            v = self.values
            x, y, z, psi, u, w, r = (v[n] for n in ("x", "y", "z", "psi", "u", "w", "r"))
            xte = 0.0
            if v["guidance"] == 0:
                z_d, psi_d, u_d = v["z_ref"], v["psi_ref"], v["u_ref"]
            else:
                R = v["acceptance_radius"]
                def passed(i: int) -> bool:  # inside the radius, or beyond the waypoint along the leg
                    (ax, ay), (bx, by) = self.prev, self.wps[i][:2]
                    leg = math.hypot(bx - ax, by - ay)
                    along = ((x - ax) * (bx - ax) + (y - ay) * (by - ay)) / leg if leg > 0 else 0.0
                    return math.hypot(bx - x, by - y) < R or (leg > 0 and along >= leg)

                while self.index < len(self.wps) and passed(self.index):
                    self.prev = self.wps[self.index][:2]
                    self.index += 1
                if self.index < len(self.wps):
                    (ax, ay), (bx, by, bz) = self.prev, self.wps[self.index]
                    alpha = math.atan2(by - ay, bx - ax) if (bx, by) != (ax, ay) else math.atan2(by - y, bx - x)
                    xte = -(x - ax) * math.sin(alpha) + (y - ay) * math.cos(alpha)
                    self.i_los += v["los_ki"] * xte * h
                    psi_d = alpha + math.atan(-(xte + self.i_los) / v["los_lookahead"])
                    z_d, u_d = bz, v["cruise_speed"]
                else:
                    sx, sy, z_d = self.wps[-1]
                    d = math.hypot(sx - x, sy - y)
                    if v["station_keeping"] == 1 and d > 0.15:
                        psi_d = math.atan2(sy - y, sx - x)
                        u_d = min(v["cruise_speed"], v["station_gain"] * d) * max(0.0, math.cos(wrap_angle(psi_d - psi)))
                    else:
                        psi_d, u_d = psi, 0.0
            ez = z_d - z
            self.i_z = max(-2.0, min(2.0, self.i_z + ez * h))
            u3 = v["Kp_z"] * ez + v["Ki_z"] * self.i_z - v["Kd_z"] * w
            epsi = wrap_angle(psi_d - psi)
            self.i_psi = max(-2.0, min(2.0, self.i_psi + epsi * h))
            turn = v["Kp_psi"] * epsi + v["Ki_psi"] * self.i_psi - v["Kd_psi"] * r
            eu = u_d - u
            self.i_u = max(-0.5, min(0.5, self.i_u + eu * h))
            surge = (u_d / 0.4) * 12.0 + v["Kp_u"] * eu + v["Ki_u"] * self.i_u if u_d else 0.0
            um = v["u_max"]
            clamp = lambda a: max(-um, min(um, a))  # noqa: E731
            v.update(u1=clamp(surge + turn), u2=clamp(surge - turn), u3=clamp(u3), psi_d=psi_d,
                     z_d=z_d, u_d=u_d, cross_track_error=xte,
                     waypoint_index=self.index if v["guidance"] == 1 else 0)

    return StandInController


def stand_in_controller():
    """A fresh :class:`StandInController` named ``controller`` (see its docstring)."""
    return _stand_in_class()("controller")

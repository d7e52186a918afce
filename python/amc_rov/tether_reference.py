"""The tether FMU (dist/amc_rov_tether.fmu) next to its live references:
MoorPy's quasi-static catenary (moorpy 1.3.0) and MoorDyn's lumped-mass
line (moordyn 2.7.2, driven through its Python API), for the same line.

Used by tests/python/test_tether_validation.py (the validation figures),
tools/tether_cost.py (cost per communication step, FMU vs MoorDyn) and
tools/tether_plots.py (the side-view plots of docs/tether.md).

Frames: the FMU is NED (north, east, down); MoorPy and MoorDyn are
x, y, z with z up. The map is (x, y, z) = (n, -e, -d), a rotation by pi
about north (right-handed both ways).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Sequence

import numpy as np

Vec = Sequence[float]
#: A prescribed motion of the vehicle end: t -> (position NED, velocity NED).
Motion = Callable[[float], tuple[Vec, Vec]]


def ned_to_xyz(p: Vec) -> list[float]:
    """NED -> MoorPy/MoorDyn x, y, z (z up)."""
    return [float(p[0]), -float(p[1]), -float(p[2])]


def xyz_to_ned(p: Vec) -> np.ndarray:
    """MoorPy/MoorDyn x, y, z -> NED."""
    return np.array([p[0], -p[1], -p[2]], dtype=float)


@dataclass
class TetherLine:
    """One line, in the FMU's parameter names and conventions."""

    length: float = 20.0
    diameter: float = 0.0076
    mass_per_length: float = 0.043
    EA: float = 5.0e4
    damping: float = -0.8  # MoorDyn's BA convention (negative: -zeta)
    Cdn: float = 1.2
    Cdt: float = 0.008
    Can: float = 1.0
    Cat: float = 0.0
    segments: int = 20
    rho: float = 1000.0
    g: float = 9.81

    def fmu_start_values(self) -> dict[str, float | int]:
        """The FMU's parameter start values for this line."""
        return {k: getattr(self, k) for k in self.__dataclass_fields__}

    @property
    def area(self) -> float:
        return math.pi * self.diameter**2 / 4.0

    @property
    def wet_weight(self) -> float:
        """Wet weight per length [N/m]."""
        return (self.mass_per_length - self.rho * self.area) * self.g


def every(run: "Run", k: int) -> "Run":
    """Every `k`-th sample of a run (a fine run at a coarser run's points)."""
    return Run(run.t[::k], run.f_vehicle[::k], run.f_top[::k], run.nodes[::k], run.wall, run.steps,
               run.substeps)


@dataclass
class Run:
    """A time series of one run: times [s], the force on the vehicle end and
    on the top end [N, NED], node positions [m, NED] (n_t x (N+1) x 3), the
    wall-clock time of the stepping loop [s] and the steps made."""

    t: np.ndarray
    f_vehicle: np.ndarray
    f_top: np.ndarray
    nodes: np.ndarray
    wall: float
    steps: int
    substeps: list[int] = field(default_factory=list)


# ---------------------------------------------------------------------------
# The FMU, stepped through fmpy
# ---------------------------------------------------------------------------


class TetherFmu:
    """The tether FMU (fmpy FMU2Slave), instantiated and initialized for a
    line, the top end fixed at `top`, the vehicle end at `vehicle`."""

    def __init__(self, fmu_path: Path | str, line: TetherLine, top: Vec, vehicle: Vec,
                 current: Vec = (0.0, 0.0, 0.0), name: str = "tether",
                 integers: dict[str, int] | None = None):
        from fmpy import extract, read_model_description
        from fmpy.fmi2 import FMU2Slave

        self.path = str(fmu_path)
        self.md = read_model_description(self.path)
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.dir = extract(self.path)
        self.slave = FMU2Slave(guid=self.md.guid, unzipDirectory=self.dir,
                               modelIdentifier=self.md.coSimulation.modelIdentifier,
                               instanceName=name)
        self.slave.instantiate()
        self.slave.setupExperiment(startTime=0.0)
        self.slave.enterInitializationMode()
        reals = {k: float(v) for k, v in line.fmu_start_values().items() if k != "segments"}
        self._set(reals)
        self.slave.setInteger([self.vr["segments"]], [int(line.segments)])
        for key, value in (integers or {}).items():
            self.slave.setInteger([self.vr[key]], [int(value)])
        self.n = int(line.segments)
        self._set(dict(zip(("top_n", "top_e", "top_d"), top)))
        self._set(dict(zip(("att_n", "att_e", "att_d"), vehicle)))
        self._set(dict(zip(("current_n", "current_e", "current_d"), current)))
        self.slave.exitInitializationMode()
        self.t = 0.0
        axes = ("n", "e", "d")
        self.node_vrs = [self.vr[f"node_{i}_{a}"] for i in range(self.n + 1) for a in axes]
        # F_end: the instantaneous force at the communication point (F_ext is
        # the force for the plant to hold over the next step, issue 22).
        self.force_vrs = [self.vr[f"F_end_{a}"] for a in axes] + [self.vr[f"F_top_{a}"] for a in axes]
        self.motion_vrs = [self.vr[k] for k in ("att_n", "att_e", "att_d", "att_vn", "att_ve", "att_vd")]

    def _set(self, values: dict[str, float]) -> None:
        self.slave.setReal([self.vr[k] for k in values], [float(v) for v in values.values()])

    def get(self, name: str) -> float:
        return self.slave.getReal([self.vr[name]])[0]

    def nodes(self) -> np.ndarray:
        return np.array(self.slave.getReal(self.node_vrs)).reshape(self.n + 1, 3)

    def forces(self) -> tuple[np.ndarray, np.ndarray]:
        f = np.array(self.slave.getReal(self.force_vrs))
        return f[:3], f[3:]

    def step(self, h: float, pos: Vec | None = None, vel: Vec | None = None) -> None:
        if pos is not None:
            self.slave.setReal(self.motion_vrs, [*map(float, pos), *map(float, vel or (0, 0, 0))])
        self.slave.doStep(currentCommunicationPoint=self.t, communicationStepSize=h)
        self.t += h

    def free(self) -> None:
        self.slave.terminate()
        self.slave.freeInstance()


def settle_fmu(fmu: TetherFmu, h: float = 0.02, window: float = 5.0, tol: float = 1e-5,
               t_max: float = 600.0) -> float:
    """Steps with fixed ends until the node positions move less than `tol`
    (relative to the largest node coordinate scale, 1 m) over `window`
    seconds; returns the largest change of the last window [m]."""
    k = int(round(window / h))
    before = fmu.nodes()
    change = math.inf
    while fmu.t < t_max:
        for _ in range(k):
            fmu.step(h)
        now = fmu.nodes()
        change = float(np.abs(now - before).max())
        before = now
        if change < tol:
            break
    return change


def run_fmu(fmu_path, line: TetherLine, top: Vec, motion: Motion, current: Vec,
            hold: float, duration: float, h: float = 0.02,
            integers: dict[str, int] | None = None) -> Run:
    """The FMU with the top end fixed: `hold` seconds with the vehicle end at
    motion(0), then `duration` seconds of the prescribed motion; the series
    of the motion phase (t = 0 at its start). `integers`: Integer parameters
    (e.g. ``{"coupling": 0}``)."""
    p0, _ = motion(0.0)
    fmu = TetherFmu(fmu_path, line, top, p0, current, integers=integers)
    try:
        for _ in range(int(round(hold / h))):
            fmu.step(h)
        steps = int(round(duration / h))
        ts, fv, ft, nodes, subs = [0.0], [], [], [], []
        a, b = fmu.forces()
        fv.append(a)
        ft.append(b)
        nodes.append(fmu.nodes())
        start = time.perf_counter()
        for k in range(steps):
            pos, vel = motion(k * h)
            fmu.step(h, pos, vel)
            a, b = fmu.forces()
            fv.append(a)
            ft.append(b)
            nodes.append(fmu.nodes())
            ts.append((k + 1) * h)
        wall = time.perf_counter() - start
        subs.append(int(fmu.slave.getInteger([fmu.vr["substeps"]])[0]))
        return Run(np.array(ts), np.array(fv), np.array(ft), np.array(nodes), wall, steps, subs)
    finally:
        fmu.free()


# ---------------------------------------------------------------------------
# MoorPy: the static catenary
# ---------------------------------------------------------------------------


def moorpy_static(line: TetherLine, top: Vec, vehicle: Vec, depth: float = 500.0):
    """MoorPy's extensible catenary of the line between fixed ends (end A
    the top, end B the vehicle): node positions at the unstretched arc
    lengths i L / N [m, NED], the end tensions TA (top), TB (vehicle) [N]
    and the forces the line exerts on the top and on the vehicle end
    [N, NED] (MoorPy's fA, fB)."""
    import moorpy as mp

    ms = mp.System(depth=depth, rho=line.rho, g=line.g)
    ms.lineTypes["tether"] = {
        "name": "tether", "input_d": line.diameter, "d_vol": line.diameter,
        "m": line.mass_per_length, "EA": line.EA, "w": line.wet_weight,
        "MBL": 1e9, "Cd": line.Cdn, "Ca": line.Can, "CdAx": line.Cdt, "CaAx": line.Cat,
    }
    ms.addPoint(1, ned_to_xyz(top))
    ms.addPoint(1, ned_to_xyz(vehicle))
    ms.addLine(line.length, "tether", nSegs=line.segments, pointA=1, pointB=2)
    ms.initialize()
    ms.solveEquilibrium()
    ln = ms.lineList[0]
    xs, ys, zs, _ = ln.getLineCoords(0.0)
    nodes = np.array([xyz_to_ned(p) for p in zip(xs, ys, zs)])
    return nodes, float(ln.TA), float(ln.TB), xyz_to_ned(ln.fA), xyz_to_ned(ln.fB)


# ---------------------------------------------------------------------------
# MoorDyn: the dynamic reference
# ---------------------------------------------------------------------------


def moordyn_input(line: TetherLine, top: Vec, vehicle: Vec, dtm: float, folder: Path,
                  current: Vec = (0.0, 0.0, 0.0), depth: float = 500.0) -> Path:
    """Writes a MoorDyn v2 input file (and, with a current, the steady
    current profile it reads from the same folder) for the line between a
    fixed point (end A, the top) and a coupled point (end B, the vehicle)."""
    folder.mkdir(parents=True, exist_ok=True)
    t, v = ned_to_xyz(top), ned_to_xyz(vehicle)
    cur = ned_to_xyz(current)
    has_current = any(abs(c) > 0 for c in cur)
    text = f"""--------------------- MoorDyn Input File ------------------------------------
AMC ROV-IV tether, the reference of the tether FMU (generated)
----------------------- LINE TYPES ------------------------------------------
TypeName   Diam    Mass/m     EA     BA/-zeta    EI     Cd      Ca      CdAx    CaAx
(name)     (m)     (kg/m)     (N)    (N-s/-)     (N-m^2) (-)    (-)     (-)     (-)
tether     {line.diameter!r}  {line.mass_per_length!r}  {line.EA!r}  {line.damping!r}  0.0  {line.Cdn!r}  {line.Can!r}  {line.Cdt!r}  {line.Cat!r}
---------------------- POINTS --------------------------------
ID    Attachment  X       Y     Z      Mass   Volume  CdA    Ca
(#)   (-)         (m)     (m)   (m)    (kg)   (m^3)  (m^2)  (-)
1     Fixed       {t[0]!r} {t[1]!r} {t[2]!r}  0  0  0  0
2     Coupled     {v[0]!r} {v[1]!r} {v[2]!r}  0  0  0  0
---------------------- LINES --------------------------------------
ID   LineType   AttachA  AttachB  UnstrLen  NumSegs  Outputs
(#)  (name)     (#)      (#)      (m)       (-)      (-)
1    tether     1        2        {line.length!r}  {line.segments}  -
---------------------- OPTIONS -----------------------------------------
0        writeLog
{dtm!r}  dtM
{line.g!r}  g
{line.rho!r}  WtrDnsty
{depth!r}  WtrDpth
1.0      CdScaleIC
0.0001   threshIC
60.0     TmaxIC
{1 if has_current else 0}        Currents
1        disableOutput
------------------------- need this line -------------------------------------
"""
    path = folder / "tether.txt"
    path.write_text(text)
    if has_current:
        rows = "\n".join(f"{z!r} {cur[0]!r} {cur[1]!r} {cur[2]!r}" for z in (-depth, 0.0))
        (folder / "current_profile.txt").write_text(
            "--------------------- MoorDyn steady currents File ----------------------------------\n"
            "Uniform current of the tether FMU's validation (generated)\n"
            "z (m), ux (m/s), uy (m/s), uz (m/s)\n" + rows + "\n")
    return path


def run_moordyn(line: TetherLine, top: Vec, motion: Motion, current: Vec, hold: float,
                duration: float, folder: Path, h: float = 0.02, dtm: float = 1e-4) -> Run:
    """MoorDyn for the same line and the same run as :func:`run_fmu`: the
    vehicle end a coupled point moved through the Python API."""
    import moordyn

    p0, _ = motion(0.0)
    path = moordyn_input(line, top, p0, dtm, folder, current)
    system = moordyn.Create(str(path))
    try:
        x0 = ned_to_xyz(p0)
        moordyn.Init(system, x0, [0.0, 0.0, 0.0])
        t = 0.0
        for _ in range(int(round(hold / h))):
            moordyn.Step(system, x0, [0.0, 0.0, 0.0], t, h)
            t += h
        ln = moordyn.GetLine(system, 1)
        pa = moordyn.GetPoint(system, 1)

        def nodes() -> np.ndarray:
            return np.array([xyz_to_ned(moordyn.GetLineNodePos(ln, i)) for i in range(line.segments + 1)])

        steps = int(round(duration / h))
        ts = [0.0]
        fv = [xyz_to_ned(moordyn.GetPointForce(moordyn.GetPoint(system, 2)))]
        ft = [xyz_to_ned(moordyn.GetPointForce(pa))]
        ns = [nodes()]
        wall = 0.0
        for k in range(steps):
            pos, vel = motion(k * h)
            start = time.perf_counter()
            f = moordyn.Step(system, ned_to_xyz(pos), ned_to_xyz(vel), t, h)
            wall += time.perf_counter() - start
            t += h
            fv.append(xyz_to_ned(f))
            ft.append(xyz_to_ned(moordyn.GetPointForce(pa)))
            ns.append(nodes())
            ts.append((k + 1) * h)
        return Run(np.array(ts), np.array(fv), np.array(ft), np.array(ns), wall, steps)
    finally:
        moordyn.Close(system)


# ---------------------------------------------------------------------------
# The closed loop: the plant FMU hanging on the tether FMU (issue 22)
# ---------------------------------------------------------------------------


@dataclass
class ClosedLoop:
    """A plant + tether run: communication times [s], the vehicle-end
    segment tension [N], the force the plant received [N, NED] and the
    vehicle's attachment point [m, NED]."""

    t: np.ndarray
    tension: np.ndarray
    force: np.ndarray
    attachment: np.ndarray
    reshapes: int


def run_closed_loop(plant_fmu, tether_fmu, h: float, stop: float, current: Vec,
                    tether: dict[str, float | int], top: Vec = (0.0, 0.0, 0.2),
                    start: Vec = (1.0, 0.0, 2.0), attachment: Vec = (-0.2, 0.0, 0.0)) -> ClosedLoop:
    """The plant (no thrust) and the tether exchanged by a plain Jacobi
    master at the fixed step `h`: at each communication point both read
    the other's outputs of that point, then both step over [t, t + h].
    During initialization the tether gets the plant's initial attachment
    point (no jump at the first step). `tether` holds parameter start values
    (Real or Integer by the model description); the current goes to both."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    def open_(path, name):
        md = read_model_description(str(path))
        vr = {v.name: (v.valueReference, v.type) for v in md.modelVariables}
        slave = FMU2Slave(guid=md.guid, unzipDirectory=extract(str(path)),
                          modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
        slave.instantiate()
        slave.setupExperiment(startTime=0.0)
        return slave, vr

    def set_(slave, vr, values):
        for name, value in values.items():
            ref, kind = vr[name]
            if kind == "Integer":
                slave.setInteger([ref], [int(value)])
            else:
                slave.setReal([ref], [float(value)])

    plant, pvr = open_(plant_fmu, "plant")
    line, tvr = open_(tether_fmu, "tether")
    axes = ("n", "e", "d")
    att = [pvr[f"att_{a}"][0] for a in axes] + [pvr[f"att_v{a}"][0] for a in axes]
    t_att = [tvr[f"att_{a}"][0] for a in axes] + [tvr[f"att_v{a}"][0] for a in axes]
    f_out = [tvr[f"F_ext_{a}"][0] for a in axes]
    f_in = [pvr[f"F_ext_{a}"][0] for a in axes]
    tension = tvr["tension_vehicle"][0]
    try:
        set_(plant, pvr, {"x": start[0], "y": start[1], "z": start[2],
                          "att_x": attachment[0], "att_y": attachment[1], "att_z": attachment[2],
                          **{f"current_{a}": c for a, c in zip(axes, current)}})
        set_(line, tvr, {**tether, **{f"top_{a}": c for a, c in zip(axes, top)},
                         **{f"current_{a}": c for a, c in zip(axes, current)}})
        plant.enterInitializationMode()
        line.enterInitializationMode()
        line.setReal(t_att, plant.getReal(att))
        plant.exitInitializationMode()
        line.exitInitializationMode()
        n = int(round(stop / h))
        ts, ten, fs, ps = [], [], [], []
        for k in range(n + 1):
            a = plant.getReal(att)
            f = line.getReal(f_out)
            ts.append(k * h)
            ten.append(line.getReal([tension])[0])
            fs.append(f)
            ps.append(a[:3])
            if k == n:
                break
            line.setReal(t_att, a)
            plant.setReal(f_in, f)
            plant.doStep(currentCommunicationPoint=k * h, communicationStepSize=h)
            line.doStep(currentCommunicationPoint=k * h, communicationStepSize=h)
        reshapes = int(line.getInteger([tvr["reshapes"][0]])[0])
        return ClosedLoop(np.array(ts), np.array(ten), np.array(fs), np.array(ps), reshapes)
    finally:
        for slave in (plant, line):
            slave.terminate()
            slave.freeInstance()

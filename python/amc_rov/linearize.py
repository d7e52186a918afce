"""Trim the AMC ROV-IV and linearize it with the FMU's exact directional derivatives.

Run ``python -m amc_rov.linearize --help`` (with ``python/`` on ``PYTHONPATH``).

What "trim" means here
----------------------
Position never enters the equations (no column of A for x, y, z is non-zero), and
without a current neither does the heading: turning the vehicle about the NED
vertical by any angle maps solutions to solutions. So a trim is a *relative*
equilibrium: the velocity ν = [u, v, w, p, q, r], the thrust lags, roll φ and pitch θ
are constant, while x, y, z move and ψ turns at a constant rate ψ̇ (zero in straight
motion and in hover, the turn rate in a turn). In quaternion terms the attitude
moves along the yaw orbit, q(t) = q_z(ψ̇ t) ⊗ q*, and the trim solves

    q̇(q*, ν*, T*) − ψ̇ Ω q* = 0,  ν̇ = 0,  Ṫ = 0,  ψ(q*) = ψ₀,

for (q*, ν*, T*, ψ̇), where Ω q = ½ [0, 0, 0, 1] ⊗ q is the generator of yaw
rotations (a skew 4×4 matrix) and ψ₀ the heading chosen for the trim (any value
gives the same linear model). The solution is found by integrating the Model
Exchange derivatives to (near) steady state with RK4 and then Newton's method
on those 14 equations, with the Jacobian made of the FMU's directional derivatives.

With a horizontal ocean current the heading is no longer free (the body-frame current
depends on it; a vertical current does not break the symmetry): ψ̇ = 0 is imposed, the heading is an unknown of Newton started from
``heading`` (a weathervaning vehicle settles where the yaw moment vanishes), and a
turn in a current has no trim at all (the tool says so).

What is returned
----------------
* ``A`` (16×16), ``B`` (16×6), ``C`` (15×16), ``D`` (15×6): the FMU's exact
  Jacobians at the trim point (``fmi2GetDirectionalDerivative``, one unit seed per
  state or input; no finite differences anywhere).
* ``A_comoving = A − ψ̇ Ω`` (Ω on the quaternion rows and columns): the linear
  model in the frame that turns with the trim; for ψ̇ = 0 it is A itself. Its
  eigenvalues are the stability exponents of the trim.
* ``eigenvalues``: those of ``A_comoving`` (16): three zeros for x, y, z, −2λ = −2
  along the radial quaternion direction (the norm-stabilizing term), one zero for
  the free heading (without current) and the 11 modes of the vehicle.
* the reduced model (12 states φ, θ, ψ, u, v, w, p, q, r, T1, T2, T3, fewer when a
  thruster has no lag): positions are dropped (nothing depends on them) and the
  quaternion is replaced by Euler angles through the FMU's own output map. With
  C_E the rows of C for φ, θ, ψ (3×4, zero along q*, since no output depends on
  |q|) and G = pinv(C_E) (4×3, tangent to the unit sphere, C_E G = I):
  ``A_r = L A_comoving V``, ``B_r = L B``, ``C_r = C V``, ``D_r = D`` with
  V = diag(G, I, I) and L = diag(C_E, I, I). The tangent space is invariant under
  A_comoving, so ``eig(A_r)`` is ``eig(A_comoving)`` without the three position zeros
  and the radial −2. Outputs of the reduced model are φ … T3 (12; x, y, z are not
  functions of its states).
"""

from __future__ import annotations

import argparse
import csv
import ctypes
import os
import re
import math
import shutil
import subprocess
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np

# The inputs a trim is found at are the reference model's (one list).
from amc_rov.reference_model import INPUT_NAMES

__all__ = [
    "CASES",
    "INPUT_NAMES",
    "LinearizationError",
    "MEModel",
    "Trim",
    "Linearization",
    "trim",
    "linearize",
    "mode_table",
    "write_outputs",
    "write_report",
    "main",
]

REPO = Path(__file__).resolve().parents[2]
DEFAULT_FMU = REPO / "dist" / "amc_rov_iv.fmu"

REDUCED_STATES: tuple[str, ...] = ("phi", "theta", "psi", "u", "v", "w", "p", "q", "r",
                                   "T1", "T2", "T3")

#: The standard trims of the report: name -> (description, inputs).
CASES: dict[str, tuple[str, dict[str, float]]] = {
    "surge": ("straight surge at full voltage (u1 = u2 = 12 V)", {"u1": 12.0, "u2": 12.0}),
    "hover": ("hover, all inputs zero", {}),
    "turn": ("differential-thrust turn (u1 = 12 V, u2 = 4 V)", {"u1": 12.0, "u2": 4.0}),
}

# Slices of the 16-state vector.
_POS = slice(0, 3)
_QUAT = slice(3, 7)
_NU = slice(7, 13)
_LAG = slice(13, 16)
_N = 16

#: Ω: d/dα (q_z(α) ⊗ q) at α = 0 is Ω q, with q_z(α) the quaternion of a yaw α.
OMEGA_YAW = 0.5 * np.array([
    [0.0, 0.0, 0.0, -1.0],
    [0.0, 0.0, -1.0, 0.0],
    [0.0, 1.0, 0.0, 0.0],
    [1.0, 0.0, 0.0, 0.0],
])


class LinearizationError(RuntimeError):
    """A trim or linearization that cannot be done; the message says what to do."""


def _wrap(angle: float) -> float:
    return math.atan2(math.sin(angle), math.cos(angle))


def _yaw_rotate(quat: np.ndarray, alpha: float) -> np.ndarray:
    """q_z(α) ⊗ q = cos(α/2) q + 2 sin(α/2) Ω q."""
    return math.cos(alpha / 2) * quat + 2.0 * math.sin(alpha / 2) * (OMEGA_YAW @ quat)


# --------------------------------------------------------------------------
# The FMU as Model Exchange
# --------------------------------------------------------------------------

class MEModel:
    """The FMU loaded with fmpy as Model Exchange, initialized, in Continuous-Time Mode.

    ``parameters`` (name -> value) are set as start values before initialization;
    a String parameter (``parameter_file``) takes a string.
    """

    def __init__(self, fmu: str | Path = DEFAULT_FMU,
                 parameters: Mapping[str, float | str] | None = None) -> None:
        from fmpy import extract, read_model_description
        from fmpy.fmi2 import FMU2Model

        fmu = Path(fmu)
        if not fmu.is_file():
            raise LinearizationError(
                f"{fmu} does not exist: build it with `make fmu` (or pass --fmu PATH)")
        md = read_model_description(str(fmu))
        if md.modelExchange is None:
            raise LinearizationError(
                f"{fmu} has no Model Exchange interface; rebuild it from this "
                "repository with `make fmu`")
        if not md.modelExchange.providesDirectionalDerivative:
            raise LinearizationError(
                f"{fmu} does not provide directional derivatives "
                "(providesDirectionalDerivative); rebuild it with `make fmu`")
        self.path = fmu
        self.md = md
        self.variables = {v.name: v for v in md.modelVariables}
        self.states = [d.variable.derivative for d in md.derivatives]
        if len(self.states) != _N:
            raise LinearizationError(
                f"{fmu} has {len(self.states)} continuous states, this tool expects the "
                f"{_N} of the AMC ROV-IV FMU (x … T3_lag)")
        self.state_names = [s.name for s in self.states]
        self.state_vrs = [s.valueReference for s in self.states]
        self.der_vrs = [d.variable.valueReference for d in md.derivatives]
        # The outputs of the states (initial="exact"): C and D as before the
        # force ports. The calculated outputs (accelerations, attachment point)
        # are rows of A and B or kinematics of the state, not new dynamics.
        outputs = [o.variable for o in md.outputs if o.variable.initial != "calculated"]
        self.output_names = [v.name for v in outputs]
        self.output_vrs = [v.valueReference for v in outputs]
        try:
            self.input_vrs = [self.variables[n].valueReference for n in INPUT_NAMES]
        except KeyError as missing:
            raise LinearizationError(f"{fmu} lacks the input {missing}; is it the AMC ROV-IV FMU?")
        self._unzip = extract(str(fmu))
        self.fmu = FMU2Model(guid=md.guid, unzipDirectory=self._unzip,
                             modelIdentifier=md.modelExchange.modelIdentifier,
                             instanceName="linearize")
        self.fmu.instantiate()
        self.fmu.setupExperiment(startTime=0.0)
        for name, value in (parameters or {}).items():
            var = self.variables.get(name)
            if var is None or var.causality != "parameter":
                raise LinearizationError(
                    f"{name!r} is not a parameter of {fmu.name}; the parameters are listed "
                    "in docs/parameters.md")
            if var.type == "String":
                self.fmu.setString([var.valueReference], [str(value)])
            elif var.type == "Integer":
                self.fmu.setInteger([var.valueReference], [int(value)])
            else:
                self.fmu.setReal([var.valueReference], [float(value)])
        try:
            self.fmu.enterInitializationMode()
            self.fmu.exitInitializationMode()
        except Exception as error:  # fmpy raises FMICallException
            raise LinearizationError(
                f"the FMU refused these parameters ({error}); check their values and units "
                "against docs/parameters.md") from error
        while self.fmu.newDiscreteStates()[0]:
            pass
        self.fmu.enterContinuousTimeMode()
        self._nx = _N
        self._array_type = ctypes.c_double * _N
        self._buffer = self._array_type()

    # -- values -----------------------------------------------------------

    def parameter(self, name: str) -> float:
        """The value of a Real parameter as the instance uses it."""
        return float(self.fmu.getReal([self.variables[name].valueReference])[0])

    def set_inputs(self, inputs: Sequence[float]) -> None:
        self.fmu.setReal(self.input_vrs, [float(v) for v in inputs])

    def set_state(self, x: Sequence[float]) -> None:
        self.fmu.setContinuousStates(self._array_type(*[float(v) for v in x]), self._nx)

    def state(self) -> np.ndarray:
        self.fmu.getContinuousStates(self._buffer, self._nx)
        return np.array(self._buffer[:])

    def derivatives(self) -> np.ndarray:
        self.fmu.getDerivatives(self._buffer, self._nx)
        return np.array(self._buffer[:])

    def outputs(self) -> dict[str, float]:
        return dict(zip(self.output_names, self.fmu.getReal(self.output_vrs)))

    def rhs(self, x: np.ndarray) -> np.ndarray:
        self.set_state(x)
        return self.derivatives()

    # -- exact Jacobians -------------------------------------------------------

    def jacobians(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """A, B, C, D at the current state and inputs, one directional derivative per column."""
        unknowns = self.der_vrs + self.output_vrs
        knowns = self.state_vrs + self.input_vrs
        columns = np.array([self.fmu.getDirectionalDerivative(unknowns, [k], [1.0])
                            for k in knowns]).T
        n, m = _N, len(self.input_vrs)
        return (columns[:n, :n], columns[:n, n:n + m],
                columns[n:, :n], columns[n:, n:n + m])

    def close(self) -> None:
        try:
            self.fmu.terminate()
            self.fmu.freeInstance()
        finally:
            shutil.rmtree(self._unzip, ignore_errors=True)

    def __enter__(self) -> "MEModel":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


# --------------------------------------------------------------------------
# Trim
# --------------------------------------------------------------------------

@dataclass
class Trim:
    """A (relative) equilibrium: state ``x`` (16), ``inputs`` (6), turn rate ``yaw_rate``."""

    x: np.ndarray
    inputs: np.ndarray
    yaw_rate: float
    yaw_free: bool
    residual: float
    """max |F| of the trim equations at the solution (1/s, m/s², N/s)."""
    iterations: int
    settle_time: float
    settle_residual: float
    """max |F| after the settling integration, before Newton."""
    outputs: dict[str, float] = field(default_factory=dict)

    def comoving_derivatives(self, dx: np.ndarray) -> np.ndarray:
        """ẋ with the yaw rotation of the trim removed from q̇ (zero at a trim, except x, y, z)."""
        out = dx.copy()
        out[_QUAT] -= self.yaw_rate * (OMEGA_YAW @ self.x[_QUAT])
        return out


def _residual(model: MEModel, x: np.ndarray, yaw_rate: float, yaw_free: bool,
              heading: float) -> np.ndarray:
    dx = model.rhs(x)
    f = [dx[_QUAT] - yaw_rate * (OMEGA_YAW @ x[_QUAT]), dx[_NU], dx[_LAG]]
    if yaw_free:
        f.append([_wrap(model.outputs()["psi"] - heading)])
    return np.concatenate(f)


def _settle(model: MEModel, x: np.ndarray, seconds: float, h: float = 0.01) -> np.ndarray:
    """Classical RK4 on the Model Exchange derivatives (the importer's view)."""
    for _ in range(int(round(seconds / h))):
        k1 = model.rhs(x)
        k2 = model.rhs(x + 0.5 * h * k1)
        k3 = model.rhs(x + 0.5 * h * k2)
        k4 = model.rhs(x + h * k3)
        x = x + (h / 6.0) * (k1 + 2 * k2 + 2 * k3 + k4)
        if not np.all(np.isfinite(x)):
            raise LinearizationError(
                "the settling simulation diverged; check the parameters, or shorten --settle")
    return x


def trim(model: MEModel, inputs: Mapping[str, float] | None = None, *,
         heading: float = 0.0, settle: float = 20.0, tol: float = 1e-13,
         max_iterations: int = 40) -> Trim:
    """Find the trim at ``inputs`` (names of ``INPUT_NAMES``; missing ones are 0).

    ``heading`` [rad] is ψ₀ (without current) or Newton's starting heading (with one);
    ``settle`` [s] the length of the RK4 run from rest that gives Newton's start.
    """
    inputs = dict(inputs or {})
    unknown = set(inputs) - set(INPUT_NAMES)
    if unknown:
        raise LinearizationError(
            f"unknown inputs {sorted(unknown)}; the inputs are {', '.join(INPUT_NAMES)}")
    u = np.array([float(inputs.get(n, 0.0)) for n in INPUT_NAMES])
    # A vertical current is the same in every heading: only a horizontal one fixes ψ.
    yaw_free = not np.any(u[3:5])
    model.set_inputs(u)
    x0 = model.state()
    x0[_POS] = 0.0
    x0[_QUAT] = _yaw_rotate(np.array([1.0, 0.0, 0.0, 0.0]), heading)
    x0[_NU] = 0.0
    x = _settle(model, x0, settle)
    x[_POS] = 0.0
    x[_QUAT] /= np.linalg.norm(x[_QUAT])
    model.set_state(x)
    y = model.outputs()
    if yaw_free:
        yaw_rate = (y["q"] * math.sin(y["phi"]) + y["r"] * math.cos(y["phi"])) / math.cos(y["theta"])
        x[_QUAT] = _yaw_rotate(x[_QUAT], _wrap(heading - y["psi"]))
    else:
        yaw_rate = 0.0
    f = _residual(model, x, yaw_rate, yaw_free, heading)
    settle_residual = float(np.max(np.abs(f)))
    iterations = 0
    sub = slice(3, _N)
    while float(np.max(np.abs(f))) > tol and iterations < max_iterations:
        a, _, c, _ = model.jacobians()
        jac = a[sub, sub].copy()
        jac[0:4, 0:4] -= yaw_rate * OMEGA_YAW
        if yaw_free:
            column = np.zeros((13, 1))
            column[0:4, 0] = -(OMEGA_YAW @ x[_QUAT])
            psi_row = c[model.output_names.index("psi"), sub]
            jac = np.block([[jac, column], [psi_row[None, :], np.zeros((1, 1))]])
        step = np.linalg.lstsq(jac, -f, rcond=None)[0]
        x[sub] += step[:13]
        if yaw_free:
            yaw_rate += float(step[13])
        iterations += 1
        f_new = _residual(model, x, yaw_rate, yaw_free, heading)
        if np.max(np.abs(f_new)) >= np.max(np.abs(f)) and np.max(np.abs(f_new)) < 1e3 * tol:
            f = f_new
            break  # round-off floor reached
        f = f_new
    residual = float(np.max(np.abs(f)))
    if not residual < 1e-9:
        hint = ("with a current there is no steady turn (the current turns in the body frame): "
                "use equal main-thruster voltages or remove the current" if not yaw_free
                else "try a longer --settle, or check that the inputs give a steady motion")
        raise LinearizationError(
            f"no trim found at inputs {dict(zip(INPUT_NAMES, u))}: residual {residual:.3g} after "
            f"{iterations} Newton iterations; {hint}")
    model.set_state(x)
    return Trim(x=x.copy(), inputs=u, yaw_rate=yaw_rate, yaw_free=yaw_free,
                residual=residual, iterations=iterations, settle_time=settle,
                settle_residual=settle_residual, outputs=model.outputs())


# --------------------------------------------------------------------------
# Linearization
# --------------------------------------------------------------------------

@dataclass
class Linearization:
    """Linear models at a trim (see the module docstring)."""

    name: str
    description: str
    trim: Trim
    state_names: list[str]
    output_names: list[str]
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    A_comoving: np.ndarray
    eigenvalues: np.ndarray
    reduced_states: list[str]
    reduced_outputs: list[str]
    A_r: np.ndarray
    B_r: np.ndarray
    C_r: np.ndarray
    D_r: np.ndarray
    eigenvalues_r: np.ndarray
    eigenvectors_r: np.ndarray
    V: np.ndarray
    L: np.ndarray
    parameters: dict[str, float]


def _sort(values: np.ndarray, vectors: np.ndarray | None = None):
    order = np.lexsort((values.imag, -values.real))
    return (values[order], None if vectors is None else vectors[:, order])


def linearize(model: MEModel, inputs: Mapping[str, float] | None = None, *,
              name: str = "trim", description: str = "", heading: float = 0.0,
              settle: float = 20.0) -> Linearization:
    """Trim at ``inputs``, then the exact A, B, C, D, eigenvalues and the reduced model."""
    t = trim(model, inputs, heading=heading, settle=settle)
    model.set_inputs(t.inputs)
    model.set_state(t.x)
    a, b, c, d = model.jacobians()
    a_co = a.copy()
    a_co[_QUAT, _QUAT] -= t.yaw_rate * OMEGA_YAW
    eig = _sort(np.linalg.eigvals(a_co))[0]

    lagged = [model.parameter(f"t{i}_tau") > 0.0 for i in (1, 2, 3)]
    euler_rows = [model.output_names.index(n) for n in ("phi", "theta", "psi")]
    c_e = c[euler_rows, _QUAT]
    g = np.linalg.pinv(c_e)
    keep_lag = [13 + i for i in range(3) if lagged[i]]
    reduced_states = list(REDUCED_STATES[:9]) + [f"T{i + 1}" for i in range(3) if lagged[i]]
    nr = len(reduced_states)
    v = np.zeros((_N, nr))
    ell = np.zeros((nr, _N))
    v[_QUAT, 0:3] = g
    ell[0:3, _QUAT] = c_e
    for k in range(6):
        v[7 + k, 3 + k] = 1.0
        ell[3 + k, 7 + k] = 1.0
    for j, s in enumerate(keep_lag):
        v[s, 9 + j] = 1.0
        ell[9 + j, s] = 1.0
    out_keep = [model.output_names.index(n) for n in model.output_names
                if n not in ("x", "y", "z")]
    a_r = ell @ a_co @ v
    b_r = ell @ b
    c_r = c[out_keep] @ v
    d_r = d[out_keep]
    values, vectors = np.linalg.eig(a_r)
    values, vectors = _sort(values, vectors)
    names = [n for n in ("m", "volume", "rho", "g", "x_g", "y_g", "z_g", "x_b", "y_b", "z_b",
                         "I_x", "I_y", "I_z", "I_xy", "I_xz", "I_yz",
                         "X_udot", "Y_vdot", "Z_wdot", "K_pdot", "M_qdot", "N_rdot",
                         "X_u", "Y_v", "Z_w", "K_p", "M_q", "N_r",
                         "X_uu", "Y_vv", "Z_ww", "K_pp", "M_qq", "N_rr")]
    params = {n: model.parameter(n) for n in names}
    return Linearization(
        name=name, description=description, trim=t,
        state_names=model.state_names, output_names=model.output_names,
        A=a, B=b, C=c, D=d, A_comoving=a_co, eigenvalues=eig,
        reduced_states=reduced_states,
        reduced_outputs=[model.output_names[i] for i in out_keep],
        A_r=a_r, B_r=b_r, C_r=c_r, D_r=d_r, eigenvalues_r=values, eigenvectors_r=vectors,
        V=v, L=ell, parameters=params)


# --------------------------------------------------------------------------
# Modes
# --------------------------------------------------------------------------

_GROUPS: dict[str, tuple[str, ...]] = {
    "surge": ("u",), "sway": ("v",), "heave": ("w",), "roll": ("phi", "p"),
    "pitch": ("theta", "q"), "yaw": ("psi", "r"),
    "thrust 1": ("T1",), "thrust 2": ("T2",), "thrust 3": ("T3",),
}


@dataclass
class Mode:
    """One eigenvalue or conjugate pair of the reduced model."""

    eigenvalue: complex
    label: str
    """the dominant group, joined by the second when that holds >= 25 % ("sway-yaw")."""
    dominant: str
    share: float
    """fraction of the eigenvector's squared norm in the dominant group (SI units)."""
    participation: dict[str, float]

    @property
    def natural_frequency(self) -> float:
        return abs(self.eigenvalue)

    @property
    def damping_ratio(self) -> float:
        n = abs(self.eigenvalue)
        return -self.eigenvalue.real / n if n > 0 else float("nan")

    @property
    def time_constant(self) -> float:
        """−1/Re λ [s] (inf for Re λ = 0, negative if unstable)."""
        return -1.0 / self.eigenvalue.real if self.eigenvalue.real != 0 else math.inf

    @property
    def period(self) -> float:
        """Damped period 2π/|Im λ| [s] (nan for a real eigenvalue)."""
        return 2 * math.pi / abs(self.eigenvalue.imag) if self.eigenvalue.imag != 0 else math.nan

    def describe_eigenvalue(self) -> str:
        if self.eigenvalue.imag == 0:
            return f"{self.eigenvalue.real:.5g}"
        return f"{self.eigenvalue.real:.5g} ± {abs(self.eigenvalue.imag):.5g}i"


def mode_table(lin: Linearization, zero_tol: float = 1e-9) -> list[Mode]:
    """Modes of the reduced model, one per real eigenvalue or conjugate pair."""
    modes = []
    for k, lam in enumerate(lin.eigenvalues_r):
        if lam.imag < 0:
            continue
        if abs(lam.imag) <= 1e-12 * max(1.0, abs(lam)):
            lam = complex(lam.real, 0.0)
        if abs(lam) < zero_tol:
            lam = complex(0.0, 0.0)
        vec = np.abs(lin.eigenvectors_r[:, k]) ** 2
        total = float(vec.sum())
        part = {}
        for group, members in _GROUPS.items():
            idx = [lin.reduced_states.index(s) for s in members if s in lin.reduced_states]
            part[group] = float(vec[idx].sum()) / total if idx else 0.0
        ranked = sorted(part, key=part.get, reverse=True)
        label = ranked[0]
        if lam == 0:
            label = "heading" if part["yaw"] > 0.5 else label
        elif part[ranked[1]] >= 0.25:
            label = f"{ranked[0]}-{ranked[1]}"
        modes.append(Mode(eigenvalue=complex(lam), label=label, dominant=ranked[0],
                          share=part[ranked[0]],
                          participation=part))
    return modes


# --------------------------------------------------------------------------
# Output: CSV, PNG, summary
# --------------------------------------------------------------------------

def _write_matrix(path: Path, matrix: np.ndarray, rows: Sequence[str], cols: Sequence[str]) -> None:
    with path.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow([""] + list(cols))
        for name, row in zip(rows, matrix):
            w.writerow([name] + [repr(float(v)) for v in row])


def _write_eigenvalues(path: Path, values: np.ndarray, modes: list[Mode] | None = None) -> None:
    with path.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["real", "imag", "abs", "damping_ratio", "time_constant_s", "period_s",
                    "mode"])
        lookup = {}
        for m in modes or []:
            lookup[round(m.eigenvalue.real, 9), round(abs(m.eigenvalue.imag), 9)] = m.label
        for lam in values:
            n = abs(lam)
            zeta = -lam.real / n if n > 0 else math.nan
            tc = -1.0 / lam.real if lam.real != 0 else math.inf
            per = 2 * math.pi / abs(lam.imag) if lam.imag != 0 else math.nan
            label = lookup.get((round(lam.real, 9), round(abs(lam.imag), 9)), "")
            w.writerow([repr(float(lam.real)), repr(float(lam.imag)), repr(float(n)),
                        repr(zeta), repr(tc), repr(per), label])


def plot_eigenvalues(lins: Sequence[Linearization], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(lins), figsize=(5.2 * len(lins), 4.6), squeeze=False)
    for ax, lin in zip(axes[0], lins):
        full = lin.eigenvalues
        ax.scatter(full.real, full.imag, s=70, facecolors="none", edgecolors="0.6",
                   label="full 16-state model")
        ax.scatter(lin.eigenvalues_r.real, lin.eigenvalues_r.imag, s=22, color="C0",
                   label="reduced model (12 states)")
        labels: dict[complex, list[str]] = {}
        for m in mode_table(lin):
            key = complex(round(m.eigenvalue.real, 6), round(m.eigenvalue.imag, 6))
            labels.setdefault(key, []).append(m.label)
        real_keys = sorted(k.real for k in labels if k.imag == 0)
        for key, names in labels.items():
            text = " / ".join(names)
            if key.imag == 0:
                up = real_keys.index(key.real) % 2 == 0
                ax.annotate(text, (key.real, 0.0), textcoords="offset points",
                            xytext=(0, 6 if up else -6), rotation=90, ha="center",
                            va="bottom" if up else "top", fontsize=7)
            else:
                ax.annotate(text, (key.real, key.imag), textcoords="offset points",
                            xytext=(5, 3), fontsize=7)
        ax.annotate("radial |q| (full model only)", (-2.0, 0.0), textcoords="offset points",
                    xytext=(0, -62), ha="center", fontsize=6, color="0.45",
                    arrowprops=dict(arrowstyle="-", color="0.6", lw=0.5))
        ax.axvline(0.0, color="k", lw=0.6)
        ax.axhline(0.0, color="k", lw=0.6)
        ax.set_xlabel("Re λ [1/s]")
        ax.set_ylabel("Im λ [rad/s]")
        ax.set_title(lin.description or lin.name, fontsize=9)
        ax.grid(True, lw=0.3)
        ax.set_ylim(-4.0, 4.5)
    axes[0][0].legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    fig.savefig(path, dpi=110, metadata={"Software": None})
    plt.close(fig)


def write_outputs(lin: Linearization, folder: Path) -> None:
    """CSV of the matrices, eigenvalues and trim, and eigenvalues.png, into ``folder``."""
    folder.mkdir(parents=True, exist_ok=True)
    s, o, i = lin.state_names, lin.output_names, list(INPUT_NAMES)
    _write_matrix(folder / "A.csv", lin.A, s, s)
    _write_matrix(folder / "B.csv", lin.B, s, i)
    _write_matrix(folder / "C.csv", lin.C, o, s)
    _write_matrix(folder / "D.csv", lin.D, o, i)
    _write_matrix(folder / "A_comoving.csv", lin.A_comoving, s, s)
    rs, ro = lin.reduced_states, lin.reduced_outputs
    _write_matrix(folder / "A_reduced.csv", lin.A_r, rs, rs)
    _write_matrix(folder / "B_reduced.csv", lin.B_r, rs, i)
    _write_matrix(folder / "C_reduced.csv", lin.C_r, ro, rs)
    _write_matrix(folder / "D_reduced.csv", lin.D_r, ro, i)
    modes = mode_table(lin)
    _write_eigenvalues(folder / "eigenvalues.csv", lin.eigenvalues)
    _write_eigenvalues(folder / "eigenvalues_reduced.csv", lin.eigenvalues_r, modes)
    with (folder / "trim.csv").open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["name", "value"])
        for n, v in zip(INPUT_NAMES, lin.trim.inputs):
            w.writerow([n, repr(float(v))])
        for n, v in zip(lin.state_names, lin.trim.x):
            w.writerow([n, repr(float(v))])
        for n, v in lin.trim.outputs.items():
            if n in ("phi", "theta", "psi", "T1", "T2", "T3"):
                w.writerow([n, repr(float(v))])
        w.writerow(["yaw_rate", repr(lin.trim.yaw_rate)])
        w.writerow(["residual", repr(lin.trim.residual)])
        w.writerow(["newton_iterations", lin.trim.iterations])
    plot_eigenvalues([lin], folder / "eigenvalues.png")


def summary(lin: Linearization) -> str:
    t, y = lin.trim, lin.trim.outputs
    inputs = ", ".join(f"{n} = {v:g}" for n, v in zip(INPUT_NAMES, t.inputs) if v != 0) or "none"
    lines = [
        f"trim {lin.name}: {lin.description or inputs}",
        f"  inputs: {inputs}",
        f"  u = {y['u']:.6f} m/s, v = {y['v']:.6f} m/s, w = {y['w']:.6f} m/s, "
        f"p = {y['p']:.3e}, q = {y['q']:.3e}, r = {y['r']:.6f} rad/s",
        f"  phi = {math.degrees(y['phi']):.4f} deg, theta = {math.degrees(y['theta']):.4f} deg, "
        f"psi rate = {math.degrees(t.yaw_rate):.4f} deg/s",
        f"  thrust T1..T3 = {y['T1']:.4f}, {y['T2']:.4f}, {y['T3']:.4f} N",
        f"  residual max|F| = {t.residual:.2e} after {t.iterations} Newton iterations "
        f"(from {t.settle_residual:.2e} after {t.settle_time:g} s of RK4)",
        f"  eigenvalues of the reduced model ({len(lin.reduced_states)} states):",
        "    mode          eigenvalue [1/s]           tau [s]   period [s]  zeta",
    ]
    for m in mode_table(lin):
        tc = "inf" if math.isinf(m.time_constant) else f"{m.time_constant:.4g}"
        per = "" if math.isnan(m.period) else f"{m.period:.4g}"
        zeta = f"{m.damping_ratio:.3f}" if m.eigenvalue.imag != 0 else ""
        lines.append(f"    {m.label:<12}  {m.describe_eigenvalue():<25}  {tc:>8}  {per:>10}  {zeta}")
    stable = all(m.eigenvalue.real < 0 or m.eigenvalue == 0 for m in mode_table(lin))
    lines.append("  " + ("stable: every non-zero eigenvalue has a negative real part"
                         if stable else "UNSTABLE: an eigenvalue has a non-negative real part"))
    return "\n".join(lines)


# --------------------------------------------------------------------------
# The report (docs/linearization.md)
# --------------------------------------------------------------------------

def _mass_matrix(p: Mapping[str, float]) -> np.ndarray:
    from amc_rov import reference_model as rm

    return rm.rigid_body_mass_matrix(p) + rm.added_mass_matrix(p)


def stability_checks(surge: Linearization, hover: Linearization) -> dict[str, float]:
    """The numbers of docs/coefficients.md recomputed, next to what the eigenvalues say."""
    p = surge.parameters
    m = p["m"]
    W, B = m * p["g"], p["rho"] * p["g"] * p["volume"]
    u0 = surge.trim.outputs["u"]
    out: dict[str, float] = {"u0": u0}
    # Sway-yaw: the force Jacobian M A on the (v, r) rows and columns of the reduced model.
    mass = _mass_matrix(p)
    nu = slice(3, 9)
    forces = mass @ surge.A_r[nu, :]
    iv, ir = 1, 5  # v and r among ν
    cv, cr = 4, 8  # v and r among the reduced states
    f_vv, f_vr, f_rv, f_rr = forces[iv, cv], forces[iv, cr], forces[ir, cv], forces[ir, cr]
    out.update(f_vv=f_vv, f_vr=f_vr, f_rv=f_rv, f_rr=f_rr)
    out["yaw_damping_product"] = f_vv * f_rr
    out["yaw_munk_product"] = f_vr * f_rv
    out["yaw_ratio_jacobian"] = f_vv * f_rr / (f_vr * f_rv)
    munk_formula = (m - p["X_udot"]) * (p["X_udot"] - p["Y_vdot"]) * u0 ** 2
    out["yaw_munk_formula"] = munk_formula
    out["yaw_ratio_formula"] = p["Y_v"] * p["N_r"] / munk_formula
    two = np.array([[f_vv / (m - p["Y_vdot"]), f_vr / (m - p["Y_vdot"])],
                    [f_rv / (p["I_z"] - p["N_rdot"]), f_rr / (p["I_z"] - p["N_rdot"])]])
    out["sway_yaw_2x2_eigenvalues"] = np.sort_complex(np.linalg.eigvals(two))
    # Pitch and roll: restoring stiffness and the eigenvalue pairs.
    k_rest = p["z_g"] * W - p["z_b"] * B
    out["restoring_stiffness"] = k_rest
    out["pitch_munk"] = (p["X_udot"] - p["Z_wdot"]) * u0 ** 2
    out["pitch_ratio_formula"] = k_rest / out["pitch_munk"]
    for lin, tag in ((surge, "surge"), (hover, "hover")):
        for label, inertia in (("pitch", p["I_y"] - p["M_qdot"]),
                               ("roll", p["I_x"] - p["K_pdot"])):
            pair = [md for md in mode_table(lin) if md.dominant == label and md.eigenvalue.imag > 0]
            if len(pair) != 1:
                raise LinearizationError(
                    f"expected one oscillatory {label} mode in {tag}, found {len(pair)}")
            lam = pair[0].eigenvalue
            out[f"{label}_{tag}_eigenvalue"] = lam
            out[f"{label}_{tag}_natural_period"] = 2 * math.pi / abs(lam)
            out[f"{label}_{tag}_damped_period"] = 2 * math.pi / lam.imag
            out[f"{label}_{tag}_stiffness_from_eigenvalue"] = abs(lam) ** 2 * inertia
            out[f"{label}_formula_period"] = 2 * math.pi * math.sqrt(inertia / k_rest)
    out["pitch_surge_formula_period_with_munk"] = 2 * math.pi * math.sqrt(
        (p["I_y"] - p["M_qdot"]) / (k_rest - out["pitch_munk"]))
    return out


def _modes_markdown(lin: Linearization) -> list[str]:
    rows = ["| mode (dominant states) | eigenvalue λ [1/s] | time constant −1/Re λ [s] | "
            "damped period [s] | natural period 2π/|λ| [s] | damping ratio ζ |",
            "|---|---|---|---|---|---|"]
    for m in mode_table(lin):
        share = f"{100 * m.share:.0f} %"
        tc = "∞ (neutral)" if math.isinf(m.time_constant) else f"{m.time_constant:.4g}"
        per = "" if math.isnan(m.period) else f"{m.period:.4g}"
        nat = f"{2 * math.pi / abs(m.eigenvalue):.4g}" if m.eigenvalue.imag != 0 else ""
        zeta = f"{m.damping_ratio:.4f}" if m.eigenvalue.imag != 0 else ""
        rows.append(f"| {m.label} ({share}) | {m.describe_eigenvalue()} | {tc} | {per} | "
                    f"{nat} | {zeta} |")
    return rows


def _trim_markdown(lin: Linearization) -> list[str]:
    y, t = lin.trim.outputs, lin.trim
    return [
        f"Trim: u = {y['u']:.6f} m/s, v = {y['v']:.3e} m/s, w = {y['w']:.6f} m/s, "
        f"p = {y['p']:.3e} rad/s, q = {y['q']:.3e} rad/s, r = {y['r']:.6f} rad/s; "
        f"φ = {math.degrees(y['phi']):.4f}°, θ = {math.degrees(y['theta']):.4f}°, "
        f"ψ̇ = {math.degrees(t.yaw_rate):.4f} °/s; T = ({y['T1']:.4f}, {y['T2']:.4f}, "
        f"{y['T3']:.4f}) N. Residual of the trim equations {t.residual:.1e} after "
        f"{t.iterations} Newton iterations (it was {t.settle_residual:.1e} after "
        f"{t.settle_time:g} s of RK4 from rest).",
    ]


def _spectrum_gap(lin: Linearization) -> float:
    full = np.sort_complex(lin.eigenvalues)
    reduced = np.sort_complex(np.concatenate([lin.eigenvalues_r, [0, 0, 0, -2]]))
    return float(np.max(np.abs(full - reduced)))


def _git_commit() -> str:
    try:
        return subprocess.run(["git", "-C", str(REPO), "describe", "--always", "--dirty"],
                              capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def write_report(lins: Mapping[str, Linearization], path: Path, image: Path,
                 out_folder: Path, sweep: list[dict] | None = None,
                 fmu: Path = DEFAULT_FMU) -> str:
    surge, hover, turn = lins["surge"], lins["hover"], lins["turn"]
    chk = stability_checks(surge, hover)
    plot_eigenvalues([surge, hover, turn], image)
    rel_img = Path(os.path.relpath(image, path.parent)).as_posix()
    f = lambda v, d=4: f"{v:.{d}f}"  # noqa: E731
    lam = lambda z: f"{z.real:.4f} ± {abs(z.imag):.4f}i"  # noqa: E731
    sy = chk["sway_yaw_2x2_eigenvalues"]
    sway_yaw_full = [m for m in mode_table(surge)
                     if m.dominant in ("sway", "yaw") and m.eigenvalue != 0]
    lines = [
        "# Linearization of the AMC ROV-IV at three trims",
        "",
        "Generated by `make linearize`, i.e.",
        "`PYTHONPATH=python .venv/bin/python -m amc_rov.linearize --report docs/linearization.md`",
        f"(do not edit by hand; FMU `{_display(fmu)}` built from commit `{_git_commit()}`, "
        "default parameters). The matrices and eigenvalues of each trim are written as CSV to "
        f"`{out_folder.as_posix()}/<trim>/`.",
        "",
        "## Method",
        "",
        "- **Trim** is a relative equilibrium: ν = [u, v, w, p, q, r], roll φ, pitch θ and the "
        "three thrust lags constant; x, y, z and the heading ψ free (position never enters the "
        "equations, and without a current neither does the heading), ψ turning at a constant "
        "rate ψ̇ in a turn. The unknowns (quaternion, ν, thrusts, ψ̇) solve "
        "q̇ − ψ̇ Ω q = 0, ν̇ = 0, Ṫ = 0, ψ = 0, with Ω q = ½ [0, 0, 0, 1] ⊗ q the yaw "
        "generator: 20 s of RK4 (h = 10 ms) on the FMU's Model Exchange derivatives from rest, "
        "then Newton with the Jacobian from the FMU's directional derivatives.",
        "- **A, B, C, D** (16×16, 16×6, 15×16, 15×6) are `fmi2GetDirectionalDerivative` with a "
        "unit seed per state or input (22 calls), no finite differences. In a turn the state "
        "moves along the yaw orbit, so the linear model that is time-invariant is the one in "
        "the frame turning with the trim, A − ψ̇ Ω (Ω on the quaternion block); its "
        "eigenvalues are the stability exponents of the turn. For straight motion and hover "
        "ψ̇ = 0 and it is A. The inputs are the voltages and the current, the outputs those "
        "of the states (x … T3); the force ports and the calculated outputs (accelerations, "
        "attachment point) are left out: their rows and columns are rows of A and B or "
        "kinematics of the state.",
        "- **Reduced model** (12 states φ, θ, ψ, u, v, w, p, q, r, T1, T2, T3): positions "
        "dropped (their columns of A are zero), the quaternion replaced by Euler angles through "
        "the FMU's own output map C_E = ∂(φ, θ, ψ)/∂q (zero along q, since no output depends on "
        "|q|) and G = pinv(C_E), which is tangent to the unit sphere: A_r = L A V with "
        "V = diag(G, I, I), L = diag(C_E, I, I). The full model's 16 eigenvalues are the "
        "reduced model's 12, three zeros for x, y, z and −2 for the radial quaternion direction "
        "(the norm-stabilizing term λ(1 − |q|²)q with λ = 1/s); the reduced model keeps one "
        "zero, the free heading.",
        "- At full voltage the voltage inputs are at their limit u_max = 12 V, where the FMU's "
        "slope of the steady thrust is that of an increase (0): the B columns of u1 and u2 are "
        "zero in the surge and (u1) turn trims. A controller design that lowers the voltage "
        "needs k_fwd there instead.",
        "",
        "Each trim below lists the reduced model's eigenvalues (one row per real eigenvalue or "
        "conjugate pair; the dominant states are those holding the largest share of the "
        "eigenvector's squared norm, in SI units). Each full 16-state spectrum is these plus "
        "{0, 0, 0, −2}, to "
        f"{max(_spectrum_gap(v) for v in lins.values()):.0e} here "
        "(asserted in tests/python/test_linearization.py).",
        "",
        f"![Eigenvalues of the three trims]({rel_img})",
        "",
    ]
    for key in ("surge", "hover", "turn"):
        lin = lins[key]
        lines += [f"## {lin.description[0].upper() + lin.description[1:]}", ""]
        lines += _trim_markdown(lin) + [""] + _modes_markdown(lin) + [""]
        max_re = max(m.eigenvalue.real for m in mode_table(lin) if m.eigenvalue != 0)
        lines += [f"Slowest non-zero mode: Re λ = {max_re:.4f} 1/s; "
                  + ("all non-zero eigenvalues in the left half-plane (stable)."
                     if max_re < 0 else "**an eigenvalue is in the right half-plane (unstable)**."),
                  ""]
    lines += [
        "## The stability claims of docs/coefficients.md against the eigenvalues",
        "",
        f"At the surge trim u₀ = {chk['u0']:.5f} m/s (docs/coefficients.md uses the analytic "
        "0.4002 m/s). In short (details below):",
        "",
        "| claim in docs/coefficients.md | its number | what the linearization gives | holds |",
        "|---|---|---|---|",
        f"| straight surge is directionally stable at U_lin = 0.25 m/s | yaw ratio 7.10 | ratio "
        f"{chk['yaw_ratio_jacobian']:.2f} from the FMU Jacobian; sway–yaw eigenvalues "
        f"{', '.join(f'{m.eigenvalue.real:.4f}' for m in sway_yaw_full)} 1/s | "
        f"{'yes' if all(m.eigenvalue.real < 0 for m in sway_yaw_full) else '**no**'} |",
    ]
    if sweep is not None:
        low = min(sweep, key=lambda r: r["speed"])
        lines.append(
            f"| unstable at U_lin = {low['speed']:g} m/s | yaw ratio "
            f"{documented_margins().get(low['speed'], {}).get('yaw_ratio', math.nan):.2f} | "
            f"largest eigenvalue {low['max_real']:+.4f} 1/s (doubling time "
            f"{math.log(2) / low['max_real']:.1f} s) | "
            f"{'yes' if low['max_real'] > 0 else '**no**'} |" if low["max_real"] > 0 else
            f"| unstable at U_lin = {low['speed']:g} m/s | yaw ratio < 1 | largest eigenvalue "
            f"{low['max_real']:+.4f} 1/s | **no** |")
    lines += [
        f"| pitch restoring beats the Munk moment in surge | ratio 6.96 | pitch pair "
        f"{lam(chk['pitch_surge_eigenvalue'])} 1/s, stiffness from it "
        f"{f(chk['pitch_surge_stiffness_from_eigenvalue'])} N·m/rad (quasi-static "
        f"{f(chk['restoring_stiffness'] - chk['pitch_munk'])}) | "
        f"{'yes' if chk['pitch_surge_eigenvalue'].real < 0 else '**no**'} |",
        f"| roll period | 1.915 s (5° decay), formula {f(chk['roll_formula_period'], 3)} s | "
        f"damped {f(chk['roll_hover_damped_period'], 3)} s, natural "
        f"{f(chk['roll_hover_natural_period'], 3)} s (hover) | yes, within "
        f"{abs(chk['roll_hover_damped_period'] - 1.915) / 1.915 * 100:.1f} % |",
        "",
        "**Yaw (directional stability in surge).** The claim: the sway–yaw damping product "
        "Y_v N_r = 4.2911 beats the destabilising Munk term (m − X_u̇)(X_u̇ − Y_v̇) u₀² = 0.6044, "
        "ratio 7.10, so a sway–yaw disturbance in straight surge dies out. Here the force "
        "Jacobian M A_r of the FMU at the trim (M = M_RB + M_A) gives, on the sway and yaw rows "
        "and columns:",
        "",
        "| quantity | docs/coefficients.md | from the FMU Jacobian at the trim |",
        "|---|---|---|",
        f"| ∂Y/∂v · ∂N/∂r (= Y_v N_r) | 4.2911 | {f(chk['yaw_damping_product'])} |",
        f"| ∂Y/∂r · ∂N/∂v (= Munk term) | 0.6044 | {f(chk['yaw_munk_product'])} "
        f"(formula at this u₀: {f(chk['yaw_munk_formula'])}) |",
        f"| ratio | 7.10 | {chk['yaw_ratio_jacobian']:.3f} |",
        "",
        f"The sway–yaw 2×2 model made of these entries has eigenvalues "
        f"{', '.join(f'{z.real:.4f}' + (f' ± {abs(z.imag):.4f}i' if z.imag else '') for z in sy[sy.imag >= 0])} 1/s; the "
        f"full model's modes dominated by sway and yaw are "
        f"{', '.join(m.describe_eigenvalue() + ' (' + m.label + ')' for m in sway_yaw_full)} 1/s "
        "(they also carry roll through I_xz). Both negative: **the claim holds**, and the "
        "eigenvalues say by how much (the slowest sway–yaw time constant is "
        f"{max(-1 / m.eigenvalue.real for m in sway_yaw_full):.3f} s).",
        "",
        "**Pitch in surge.** The claim: the restoring stiffness z_g W − z_b B = 1.1831 N·m/rad "
        "beats the Munk moment (X_u̇ − Z_ẇ) u₀² = 0.1700 N·m/rad (ratio 6.96). The eigenvalues:",
        "",
        "| quantity | claim / formula | eigenvalue |",
        "|---|---|---|",
        f"| restoring stiffness z_g W − z_b B [N·m/rad] | {f(chk['restoring_stiffness'])} | |",
        f"| Munk moment (X_u̇ − Z_ẇ) u₀² [N·m/rad] | {f(chk['pitch_munk'])} (ratio "
        f"{chk['pitch_ratio_formula']:.2f}) | |",
        f"| pitch pair, surge | | {lam(chk['pitch_surge_eigenvalue'])} 1/s |",
        f"| pitch stiffness \\|λ\\|² (I_y − M_q̇), surge [N·m/rad] | stiffness − Munk = "
        f"{f(chk['restoring_stiffness'] - chk['pitch_munk'])} | "
        f"{f(chk['pitch_surge_stiffness_from_eigenvalue'])} |",
        f"| pitch stiffness \\|λ\\|² (I_y − M_q̇), hover [N·m/rad] | stiffness = "
        f"{f(chk['restoring_stiffness'])} | {f(chk['pitch_hover_stiffness_from_eigenvalue'])} |",
        f"| pitch natural period 2π/\\|λ\\|, hover [s] | 2π √((I_y − M_q̇)/stiffness) = "
        f"{f(chk['pitch_formula_period'], 3)} | {f(chk['pitch_hover_natural_period'], 3)} |",
        f"| pitch natural period, surge [s] | with the Munk moment: "
        f"{f(chk['pitch_surge_formula_period_with_munk'], 3)} | "
        f"{f(chk['pitch_surge_natural_period'], 3)} |",
        "",
        "**Roll.** docs/coefficients.md: roll period 1.915 s (free decay from 5°, simulated) and "
        "T ≈ 2π √((I_x − K_ṗ)/(−z_b B)) for small damping.",
        "",
        "| quantity | claim / formula | eigenvalue (hover) |",
        "|---|---|---|",
        f"| roll natural period [s] | 2π √((I_x − K_ṗ)/(z_g W − z_b B)) = "
        f"{f(chk['roll_formula_period'], 3)} | 2π/\\|λ\\| = {f(chk['roll_hover_natural_period'], 3)} |",
        f"| roll damped period [s] | 1.915 (5° decay) | 2π/Im λ = "
        f"{f(chk['roll_hover_damped_period'], 3)} |",
        f"| roll pair [1/s] | | {lam(chk['roll_hover_eigenvalue'])} |",
        f"| roll stiffness \\|λ\\|² (I_x − K_ṗ) [N·m/rad] | {f(chk['restoring_stiffness'])} | "
        f"{f(chk['roll_hover_stiffness_from_eigenvalue'])} |",
        "",
    ]
    if sweep is not None:
        lines += _sweep_markdown(sweep, documented_margins())
    lines += _report_notes(chk)
    text = "\n".join(lines) + "\n"
    path.write_text(text)
    return text


def _report_notes(chk: Mapping[str, float]) -> list[str]:
    return [
        "Notes on the comparison:",
        "",
        "- The sway–yaw entries of the FMU Jacobian are the formula's terms evaluated at the "
        "trim speed (the quadratic sway and yaw damping contribute nothing at v = r = 0).",
        "- The roll mode's |λ|² (I_x − K_ṗ) differs from the restoring stiffness because roll is "
        "coupled to yaw through the product of inertia I_xz (with I_xz = 0 the two agree to "
        "round-off: tests/python/test_linearization.py); the 5° decay period of "
        "docs/coefficients.md also includes the amplitude dependence of the quadratic roll "
        "damping, which the small-signal eigenvalue does not have.",
        "- Pitch at the surge trim is not a pure two-state oscillator: w and u couple to it, so "
        "'stiffness − Munk' is the quasi-static estimate the claim uses, not an exact identity.",
        "",
    ]


def _display(path: Path) -> str:
    try:
        return Path(path).resolve().relative_to(REPO).as_posix()
    except ValueError:
        return str(path)


DESCRIPTION = REPO / "resources" / "amc_rov_iv.toml"
COEFFICIENTS_DOC = REPO / "docs" / "coefficients.md"


def documented_margins(path: Path = COEFFICIENTS_DOC) -> dict[float, dict[str, float]]:
    """The U_lin table of docs/coefficients.md: U_lin -> u0, damping product, Munk, ratios."""
    rows = {}
    pattern = re.compile(r"^\| ([0-9.]+) m/s \| ([0-9.]+) m/s \| ([0-9.]+) \| ([0-9.]+) \| "
                         r"([0-9.]+) \| ([0-9.]+) \|$")
    for line in path.read_text().splitlines():
        match = pattern.match(line.strip())
        if match:
            v = [float(g) for g in match.groups()]
            rows[v[0]] = dict(u0=v[1], damping=v[2], munk=v[3], yaw_ratio=v[4], pitch_ratio=v[5])
    if not rows:
        raise LinearizationError(
            f"no U_lin table found in {path}; regenerate it with `rov sensitivity "
            "resources/amc_rov_iv.toml --out docs/coefficients.md`")
    return rows


def linearization_speed_sweep(fmu: Path, rov: Path, folder: Path,
                              speeds: Sequence[float]) -> list[dict]:
    """Straight surge of the vehicle estimated with other linearisation speeds U_lin.

    For each U_lin, resources/amc_rov_iv.toml with that ``linearisation_speed`` goes
    through ``rov estimate`` into a parameter file, which the FMU loads
    (``parameter_file``); then the surge trim and its eigenvalues.
    """
    if not rov.is_file():
        raise LinearizationError(
            f"{rov} does not exist: build it with `cargo build --release -p rov-cli --bin rov` "
            "(or pass --rov PATH)")
    folder.mkdir(parents=True, exist_ok=True)
    text = DESCRIPTION.read_text()
    key = re.compile(r"^linearisation_speed\s*=.*$", re.M)
    if len(key.findall(text)) != 1:
        raise LinearizationError(f"{DESCRIPTION} must set linearisation_speed exactly once")
    results = []
    for speed in speeds:
        description = folder / f"amc_rov_iv_ulin_{speed:g}.toml"
        description.write_text(key.sub(f"linearisation_speed = {speed!r}", text))
        parameters = folder / f"parameters_ulin_{speed:g}.toml"
        run = subprocess.run([str(rov), "estimate", str(description), "--out", str(parameters)],
                             capture_output=True, text=True)
        if run.returncode != 0:
            raise LinearizationError(f"`rov estimate` failed for U_lin = {speed}: {run.stderr}")
        with MEModel(fmu, {"parameter_file": str(parameters.resolve())}) as model:
            lin = linearize(model, CASES["surge"][1], name=f"surge, U_lin = {speed:g} m/s",
                            description=f"surge, U_lin = {speed:g} m/s")
        p = lin.parameters
        forces = _mass_matrix(p) @ lin.A_r[3:9, :]
        modes = [m for m in mode_table(lin) if m.eigenvalue != 0]
        sway_yaw = [m for m in modes if m.dominant in ("sway", "yaw")]
        pitch = [m for m in modes if m.dominant == "pitch"]
        results.append(dict(
            speed=speed, u0=lin.trim.outputs["u"],
            damping=forces[1, 4] * forces[5, 8], munk=forces[1, 8] * forces[5, 4],
            max_real=max(m.eigenvalue.real for m in modes),
            sway_yaw=[m.eigenvalue for m in sway_yaw],
            pitch=[m.eigenvalue for m in pitch]))
    return results


def _sweep_markdown(sweep: list[dict], documented: Mapping[float, Mapping[str, float]]) -> list[str]:
    lines = [
        "**Yaw: the threshold.** docs/coefficients.md also claims that with the linear damping "
        "linearised at U_lin = 0.1 m/s the straight course is *unstable* (ratio 0.85 < 1: a tiny "
        "perturbation grows into a steady turn). The same description with each U_lin of its "
        "table, through `rov estimate` and the FMU's `parameter_file`, trimmed in straight "
        "full-voltage surge (the trim exists for every U_lin: symmetric thrust keeps v = p = r = 0 "
        "exactly, stable or not):",
        "",
        "| U_lin | u₀ doc / trim [m/s] | yaw ratio doc / FMU Jacobian | sway–yaw eigenvalues "
        "[1/s] | largest Re λ [1/s] | pitch pair [1/s] | verdict |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in sweep:
        d = documented.get(r["speed"], {})
        ratio = r["damping"] / r["munk"]
        doc_ratio = d.get("yaw_ratio", math.nan)
        sy = ", ".join(f"{z.real:+.4f}" + (f" ± {abs(z.imag):.4f}i" if z.imag else "")
                       for z in sorted(r["sway_yaw"], key=lambda z: -z.real))
        pitch = ", ".join(f"{z.real:.3f} ± {abs(z.imag):.3f}i" for z in r["pitch"] if z.imag > 0)
        agree = (doc_ratio < 1) == (r["max_real"] > 0)
        verdict = ("unstable" if r["max_real"] > 0 else "stable") + (
            ", as the ratio says" if agree else ", **not what the ratio says**")
        lines.append(f"| {r['speed']:g} m/s | {d.get('u0', math.nan):.4f} / {r['u0']:.4f} | "
                     f"{doc_ratio:.2f} / {ratio:.2f} | {sy} | {r['max_real']:+.4f} | {pitch} | "
                     f"{verdict} |")
    lines.append("")
    return lines


# --------------------------------------------------------------------------
# Command line
# --------------------------------------------------------------------------

def _parse_assignment(text: str) -> tuple[str, float | str]:
    if "=" not in text:
        raise argparse.ArgumentTypeError(f"{text!r}: write NAME=VALUE, e.g. --set X_u=-12")
    name, value = text.split("=", 1)
    try:
        return name.strip(), float(value)
    except ValueError:
        return name.strip(), value


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="python -m amc_rov.linearize",
        description="Trim the AMC ROV-IV FMU at given inputs and linearize it with the FMU's "
                    "exact directional derivatives (Model Exchange): A, B, C, D, eigenvalues "
                    "and a reduced 12-state model (Euler angles, no positions), written as CSV "
                    "and PNG.",
        epilog="Examples: --case surge | --u1 12 --u2 4 | --case hover --current 0.2 0 0 | "
               "--report docs/linearization.md (the three standard trims and the report).")
    p.add_argument("--fmu", type=Path, default=DEFAULT_FMU, help="the FMU (default: %(default)s)")
    p.add_argument("--case", choices=sorted(CASES),
                   help="a standard trim: surge (12 V, 12 V), hover (no input), turn (12 V, 4 V)")
    for i in (1, 2, 3):
        p.add_argument(f"--u{i}", type=float, help=f"thruster {i} voltage [V] (overrides --case)")
    p.add_argument("--current", type=float, nargs=3, metavar=("N", "E", "D"),
                   help="ocean current, NED [m/s]")
    p.add_argument("--heading", type=float, default=0.0,
                   help="trim heading ψ₀ [deg] (with a horizontal current: Newton's starting "
                        "heading)")
    p.add_argument("--settle", type=float, default=20.0,
                   help="seconds of RK4 from rest before Newton (default: %(default)s)")
    p.add_argument("--set", dest="parameters", type=_parse_assignment, action="append",
                   default=[], metavar="NAME=VALUE", help="a parameter value (repeatable)")
    p.add_argument("--parameter-file", help="a TOML parameter file (the FMU's parameter_file)")
    p.add_argument("--out", type=Path, default=Path("out/linearization"),
                   help="output folder (default: %(default)s)")
    p.add_argument("--report", type=Path, metavar="MARKDOWN",
                   help="linearize the three standard trims and write this report "
                        "(plus one folder per trim under --out)")
    p.add_argument("--rov", type=Path, default=REPO / "target" / "release" / "rov",
                   help="the rov command, for the report's U_lin sweep (default: %(default)s)")
    p.add_argument("--image", type=Path, default=REPO / "docs" / "img" / "linearization.png",
                   help="eigenvalue map of the report (default: %(default)s)")
    return p


def main(argv: Sequence[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    parameters: dict[str, float | str] = dict(args.parameters)
    if args.parameter_file:
        parameters["parameter_file"] = str(Path(args.parameter_file).resolve())
    try:
        with MEModel(args.fmu, parameters) as model:
            if args.report:
                if args.case or any(getattr(args, f"u{i}") is not None for i in (1, 2, 3)) \
                        or args.current:
                    raise LinearizationError(
                        "--report linearizes the three standard trims; drop --case/--u*/--current "
                        "(or drop --report to linearize one trim)")
                lins = {}
                for key, (description, inputs) in CASES.items():
                    lins[key] = linearize(model, inputs, name=key, description=description,
                                          heading=math.radians(args.heading), settle=args.settle)
                    write_outputs(lins[key], args.out / key)
                    print(summary(lins[key]))
                sweep = linearization_speed_sweep(args.fmu, args.rov, args.out / "ulin",
                                                  sorted(documented_margins()))
                args.report.parent.mkdir(parents=True, exist_ok=True)
                args.image.parent.mkdir(parents=True, exist_ok=True)
                write_report(lins, args.report, args.image, args.out, sweep, args.fmu)
                print(f"wrote {args.report}, {args.image} and {args.out}/<trim>/")
                return 0
            description, inputs = CASES.get(args.case or "hover", ("", {}))
            inputs = dict(inputs)
            explicit = False
            for i in (1, 2, 3):
                value = getattr(args, f"u{i}")
                if value is not None:
                    inputs[f"u{i}"] = value
                    explicit = True
            if args.current:
                inputs.update(zip(("current_n", "current_e", "current_d"), args.current))
                explicit = True
            name = args.case or ("custom" if explicit else "hover")
            if explicit:
                description = ""
            lin = linearize(model, inputs, name=name, description=description,
                            heading=math.radians(args.heading), settle=args.settle)
            write_outputs(lin, args.out)
            print(summary(lin))
            print(f"wrote {args.out}/ (A, B, C, D, A_comoving, *_reduced, eigenvalues*.csv, "
                  "trim.csv, eigenvalues.png)")
            return 0
    except LinearizationError as error:
        print(f"linearize: error: {error}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())

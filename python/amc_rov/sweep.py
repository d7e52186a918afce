"""Monte-Carlo and parameter sweeps of the AMC ROV-IV FMU on Dask.

Run::

    PYTHONPATH=python .venv/bin/python -m amc_rov.sweep examples/sweep_demo.toml --out out/sweep

A *sweep spec* (TOML) names the FMU, a scenario (piecewise-constant inputs
held over a fixed communication step), the Real parameters to vary, the
number of samples, the seed, the outputs whose percentile envelope is kept
and the summary metrics of every sample::

    fmu = "../dist/amc_rov_iv.fmu"    # relative to the spec file
    samples = 200                     # per grid point when a grid is given
    seed = 20261215
    batch_size = 10                   # samples per Dask task (one FMU instance)
    outputs = ["x", "y", "z"]         # trajectory percentiles kept

    [scenario]
    stop_time = 100.0
    step = 0.1
    schedule = [                      # each row sets the inputs it names,
      { time = 0.0, u1 = 12.0, u2 = 12.0 },   # the others keep their value
      { time = 40.0, u2 = 4.0 },
    ]

    [parameters]                      # distributions (see ``Distribution``)
    X_u = { distribution = "uniform", percent = 20 }
    X_udot = { distribution = "normal", mean = -5.0, sd = 0.5 }
    N_rr = { distribution = "lognormal", percent = 20 }
    m = { grid = [30.0, -1.0] }       # or { grid_percent = [-10, 0, 10] }

    [metrics]                         # see ``Metric``
    surge_speed = { kind = "mean", output = "u", from = 35.0, to = 40.0 }
    max_roll_deg = { kind = "max_abs", output = "phi", degrees = true }

Execution: ``--serial`` runs a plain loop in this process; otherwise a
``LocalCluster`` with one single-threaded worker process per core is
started, or ``--scheduler tcp://HOST:PORT`` attaches to a running cluster
(``dask scheduler`` / ``dask worker``; the workers need this package on
their ``PYTHONPATH`` and fmpy installed). The FMU's bytes travel once, in a
worker plugin that extracts them once per worker (also into a worker that
joins or is restarted later); every task simulates a batch of samples with
one FMU instance, reset with ``fmi2Reset`` between samples.

Determinism: the parameters of sample ``i`` are drawn from
``numpy.random.SeedSequence(seed, spawn_key=(i,))`` (the ``i``-th child of
``SeedSequence(seed).spawn``), so they depend on the seed and the index
only, whatever the number of workers, the batch size or the order of
execution; the simulation itself is deterministic, so sample ``i`` gives
bit-identical results serially and on any cluster.

Faults: tasks are submitted with retries, and a worker that dies has its
tasks rerun elsewhere by the scheduler, so no sample is lost. A sample whose
simulation fails (the FMU refuses its parameters or a step) is kept, with
NaN metrics and the FMU's message in the ``error`` column.

Results in ``--out``: ``samples.parquet`` (one row per sample: ``sample``,
the varied parameters, the metrics, ``error``), ``percentiles.parquet``
(``output``, ``time``, ``n``, ``p5`` ... ``p95`` over the successful
samples), ``sweep.json`` (counts, timing, cluster) and, unless
``--no-plots``, ``fan_chart.png``, ``histograms.png`` and ``tornado.png``
(see ``amc_rov.sweep_plots``).
"""

from __future__ import annotations

import argparse
import hashlib
import io
import json
import math
import os
import shutil
import sys
import tempfile
import time
import tomllib
import uuid
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Iterable, Mapping, Sequence

import numpy as np
from distributed.diagnostics.plugin import WorkerPlugin

# Inputs of the FMU that a scenario schedule may set: the reference model's
# (one list).
from amc_rov.reference_model import INPUT_NAMES

#: Percentiles of the trajectory envelope (columns ``p5`` ... ``p95``).
PERCENTILES: tuple[int, ...] = (5, 25, 50, 75, 95)

#: Kinds of summary metric (see ``Metric``).
METRIC_KINDS: tuple[str, ...] = ("mean", "rms", "max", "min", "max_abs", "final")

#: Distributions of a varied parameter (see ``Distribution``).
DISTRIBUTIONS: tuple[str, ...] = ("uniform", "normal", "lognormal", "grid")

#: Slack when comparing times with the communication grid, in steps.
_TIME_SLACK = 1e-9


class SpecError(ValueError):
    """A sweep spec that cannot be run (the message names the offending entry)."""


# --------------------------------------------------------------------------
# The spec
# --------------------------------------------------------------------------

@dataclass(frozen=True)
class Distribution:
    """How one Real parameter varies.

    * ``uniform``: ``low``/``high`` absolute, or ``percent`` p: between
      default·(1 - p/100) and default·(1 + p/100);
    * ``normal``: ``mean``/``sd`` absolute, or ``percent`` p: mean = default,
      sd = |default|·p/100;
    * ``lognormal``: value = median·exp(sigma·z), z standard normal (the sign
      of the median is kept, so negative damping stays negative):
      ``median``/``sigma`` absolute, or ``percent`` p: median = default,
      sigma = ln(1 + p/100);
    * ``grid``: ``grid = [values]`` absolute or ``grid_percent = [p, ...]``
      giving default·(1 + p/100); the grids of all grid parameters form a
      full factorial design.

    ``a`` and ``b`` are the resolved numbers (low/high, mean/sd or
    median/sigma); ``values`` the resolved grid.
    """

    name: str
    kind: str
    a: float = 0.0
    b: float = 0.0
    values: tuple[float, ...] = ()

    def draw(self, rng: np.random.Generator) -> float:
        """One random value (not for grids)."""
        if self.kind == "uniform":
            return float(rng.uniform(self.a, self.b))
        if self.kind == "normal":
            return float(rng.normal(self.a, self.b))
        return float(self.a * math.exp(self.b * rng.standard_normal()))


@dataclass(frozen=True)
class Metric:
    """One summary number of a sample, from one output over a time window.

    ``kind`` is one of ``METRIC_KINDS``: mean, rms (root mean square of
    output - ``about``), max, min, max_abs (largest magnitude), final (value
    at the last row of the window). The window is ``from`` <= t <= ``to``
    (default: the whole run); ``degrees = true`` converts radians.
    """

    name: str
    kind: str
    output: str
    t_from: float
    t_to: float
    about: float = 0.0
    degrees: bool = False

    def evaluate(self, time_grid: np.ndarray, values: np.ndarray) -> float:
        """The metric of one output trajectory sampled at ``time_grid``."""
        inside = (time_grid >= self.t_from - _TIME_SLACK) & (time_grid <= self.t_to + _TIME_SLACK)
        window = values[inside]
        if self.kind == "mean":
            result = float(np.mean(window))
        elif self.kind == "rms":
            result = float(np.sqrt(np.mean((window - self.about) ** 2)))
        elif self.kind == "max":
            result = float(np.max(window))
        elif self.kind == "min":
            result = float(np.min(window))
        elif self.kind == "max_abs":
            result = float(np.max(np.abs(window)))
        else:
            result = float(window[-1])
        return math.degrees(result) if self.degrees else result


@dataclass(frozen=True)
class Scenario:
    """Piecewise-constant inputs over a fixed communication step.

    ``schedule`` holds (switch time, inputs set then) rows sorted by time;
    inputs not named keep their previous value (0 before the first row).
    Switch times lie on the communication grid t_k = k·step.
    """

    stop_time: float
    step: float
    schedule: tuple[tuple[float, tuple[tuple[str, float], ...]], ...]

    @property
    def n_steps(self) -> int:
        """Number of communication steps."""
        return int(round(self.stop_time / self.step))

    def time_grid(self) -> np.ndarray:
        """Communication points t_k = k·step, k = 0 ... n_steps."""
        return np.arange(self.n_steps + 1) * self.step

    def input_rows(self) -> dict[int, dict[str, float]]:
        """Inputs to set at step index k (only the indices where something switches)."""
        rows: dict[int, dict[str, float]] = {}
        for switch, values in self.schedule:
            rows.setdefault(int(round(switch / self.step)), {}).update(values)
        return rows


@dataclass(frozen=True)
class SweepSpec:
    """A parsed sweep spec (see the module docstring for the TOML form)."""

    fmu: Path
    scenario: Scenario
    distributions: tuple[Distribution, ...]
    samples_per_point: int
    seed: int
    outputs: tuple[str, ...]
    metrics: tuple[Metric, ...]
    batch_size: int = 10
    defaults: Mapping[str, float] = field(default_factory=dict)

    @property
    def grid(self) -> tuple[Distribution, ...]:
        """The grid parameters, in spec order."""
        return tuple(d for d in self.distributions if d.kind == "grid")

    @property
    def random(self) -> tuple[Distribution, ...]:
        """The randomly drawn parameters, in spec order (the draw order)."""
        return tuple(d for d in self.distributions if d.kind != "grid")

    @property
    def n_samples(self) -> int:
        """Samples in all: grid points times samples per point."""
        return math.prod(len(d.values) for d in self.grid) * self.samples_per_point

    @property
    def recorded(self) -> tuple[str, ...]:
        """Outputs recorded during a run: the kept ones and those of the metrics."""
        names = list(self.outputs)
        names += [m.output for m in self.metrics if m.output not in names]
        return tuple(names)


def fmu_variables(fmu: str | Path) -> dict[str, tuple[int, str, str, float | None]]:
    """name -> (value reference, causality, type, start) of every variable of the FMU."""
    from fmpy import read_model_description

    md = read_model_description(str(fmu))
    return {
        v.name: (v.valueReference, v.causality, v.type,
                 float(v.start) if v.type == "Real" and v.start is not None else None)
        for v in md.modelVariables
    }


def _number(entry: Mapping, key: str, where: str) -> float:
    """``entry[key]`` as a finite float, or SpecError naming ``where``."""
    value = entry.get(key)
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise SpecError(f"{where}: '{key}' must be a finite number, got {value!r}")
    return float(value)


def _numbers(entry: Mapping, key: str, where: str) -> tuple[float, ...]:
    """``entry[key]`` as a non-empty tuple of finite floats, or SpecError."""
    values = entry.get(key)
    if not isinstance(values, list) or not values:
        raise SpecError(f"{where}: '{key}' must be a non-empty list of numbers")
    return tuple(_number({key: v}, key, where) for v in values)


def _check_keys(entry: Mapping, allowed: Iterable[str], where: str) -> None:
    """SpecError naming the keys of ``entry`` that are not ``allowed``."""
    unknown = sorted(set(entry) - set(allowed))
    if unknown:
        raise SpecError(f"{where}: unknown keys {unknown}")


def parse_distribution(name: str, entry: Mapping, default: float) -> Distribution:
    """The ``Distribution`` of parameter ``name`` from its spec table."""
    where = f"parameters.{name}"
    if not isinstance(entry, Mapping):
        raise SpecError(f"{where} must be a table")
    if "grid" in entry or "grid_percent" in entry:
        _check_keys(entry, ("grid", "grid_percent"), where)
        if "grid" in entry and "grid_percent" in entry:
            raise SpecError(f"{where}: give 'grid' or 'grid_percent', not both")
        if "grid" in entry:
            return Distribution(name, "grid", values=_numbers(entry, "grid", where))
        percents = _numbers(entry, "grid_percent", where)
        return Distribution(name, "grid", values=tuple(default * (1.0 + p / 100.0) for p in percents))
    kind = entry.get("distribution")
    absolute = {"uniform": ("low", "high"), "normal": ("mean", "sd"),
                "lognormal": ("median", "sigma")}
    if kind not in absolute:
        raise SpecError(f"{where}: 'distribution' must be one of {DISTRIBUTIONS}, got {kind!r}")
    keys = absolute[kind]
    _check_keys(entry, ("distribution", "percent", *keys), where)
    if "percent" in entry:
        if any(k in entry for k in keys):
            raise SpecError(f"{where}: give 'percent' or {keys}, not both")
        p = _number(entry, "percent", where) / 100.0
        if p < 0.0:
            raise SpecError(f"{where}: 'percent' must be >= 0")
        if kind == "uniform":
            low, high = sorted((default * (1.0 - p), default * (1.0 + p)))
            return Distribution(name, kind, low, high)
        if kind == "normal":
            return Distribution(name, kind, default, abs(default) * p)
        return Distribution(name, kind, default, math.log1p(p))
    a, b = (_number(entry, k, where) for k in keys)
    if kind == "uniform" and not a <= b:
        raise SpecError(f"{where}: 'low' must not exceed 'high'")
    if kind != "uniform" and b < 0.0:
        raise SpecError(f"{where}: '{keys[1]}' must be >= 0")
    return Distribution(name, kind, a, b)


def parse_metric(name: str, entry: Mapping, outputs: Iterable[str], stop_time: float) -> Metric:
    """The ``Metric`` ``name`` from its spec table."""
    where = f"metrics.{name}"
    if not isinstance(entry, Mapping):
        raise SpecError(f"{where} must be a table")
    _check_keys(entry, ("kind", "output", "from", "to", "about", "degrees"), where)
    if entry.get("kind") not in METRIC_KINDS:
        raise SpecError(f"{where}: 'kind' must be one of {METRIC_KINDS}, got {entry.get('kind')!r}")
    if entry.get("output") not in outputs:
        raise SpecError(f"{where}: 'output' must be an output of the FMU, got {entry.get('output')!r}")
    t_from = _number(entry, "from", where) if "from" in entry else 0.0
    t_to = _number(entry, "to", where) if "to" in entry else stop_time
    if not 0.0 <= t_from <= t_to <= stop_time:
        raise SpecError(f"{where}: need 0 <= from <= to <= stop_time")
    about = _number(entry, "about", where) if "about" in entry else 0.0
    degrees = entry.get("degrees", False)
    if not isinstance(degrees, bool):
        raise SpecError(f"{where}: 'degrees' must be true or false")
    return Metric(name, entry["kind"], entry["output"], t_from, t_to, about, degrees)


def parse_scenario(entry: Mapping) -> Scenario:
    """The ``Scenario`` from the spec's ``[scenario]`` table."""
    if not isinstance(entry, Mapping):
        raise SpecError("[scenario] must be a table")
    _check_keys(entry, ("stop_time", "step", "schedule"), "scenario")
    stop_time = _number(entry, "stop_time", "scenario")
    step = _number(entry, "step", "scenario")
    if not (step > 0.0 and stop_time > 0.0):
        raise SpecError("scenario: 'stop_time' and 'step' must be > 0")
    if abs(stop_time / step - round(stop_time / step)) > 1e-6:
        raise SpecError("scenario: 'stop_time' must be a whole number of steps")
    rows = []
    for k, row in enumerate(entry.get("schedule", [])):
        where = f"scenario.schedule[{k}]"
        if not isinstance(row, Mapping):
            raise SpecError(f"{where} must be a table")
        _check_keys(row, ("time", *INPUT_NAMES), where)
        switch = _number(row, "time", where)
        if not 0.0 <= switch < stop_time or abs(switch / step - round(switch / step)) > 1e-6:
            raise SpecError(f"{where}: 'time' must be a communication point in [0, stop_time)")
        values = tuple((n, _number(row, n, where)) for n in INPUT_NAMES if n in row)
        rows.append((switch, values))
    if [r[0] for r in rows] != sorted(r[0] for r in rows):
        raise SpecError("scenario.schedule: rows must be sorted by time")
    return Scenario(stop_time, step, tuple(rows))


def load_spec(path: str | Path, fmu: str | Path | None = None,
              samples: int | None = None) -> SweepSpec:
    """Read and check a sweep spec; ``fmu`` and ``samples`` override the file.

    The FMU path in the file is relative to the spec's folder. Parameters
    are checked against the FMU's Real parameters, their defaults (start
    values) resolve the ``percent`` forms. Raises ``SpecError``.
    """
    path = Path(path)
    with path.open("rb") as handle:
        raw = tomllib.load(handle)
    _check_keys(raw, ("fmu", "samples", "seed", "batch_size", "outputs", "scenario",
                      "parameters", "metrics"), str(path))
    if fmu is None:
        if not isinstance(raw.get("fmu"), str):
            raise SpecError("'fmu' (path of the FMU) is missing")
        fmu = path.parent / raw["fmu"]
    fmu = Path(fmu).resolve()
    if not fmu.is_file():
        raise SpecError(f"FMU {fmu} does not exist (run `make fmu`)")
    variables = fmu_variables(fmu)
    outputs = [n for n, (_, causality, _, _) in variables.items() if causality == "output"]
    defaults = {n: start for n, (_, causality, kind, start) in variables.items()
                if causality == "parameter" and kind == "Real" and start is not None}

    scenario = parse_scenario(raw.get("scenario", {}))
    distributions = []
    for name, entry in raw.get("parameters", {}).items():
        if name not in defaults:
            raise SpecError(f"parameters.{name}: not a Real parameter of the FMU")
        distributions.append(parse_distribution(name, entry, defaults[name]))
    metrics = tuple(parse_metric(n, e, outputs, scenario.stop_time)
                    for n, e in raw.get("metrics", {}).items())
    time_grid = scenario.time_grid()
    for m in metrics:
        if not np.any((time_grid >= m.t_from - _TIME_SLACK) & (time_grid <= m.t_to + _TIME_SLACK)):
            raise SpecError(f"metrics.{m.name}: no communication point in [from, to]")
    kept = raw.get("outputs", [])
    if not isinstance(kept, list) or any(n not in outputs for n in kept):
        raise SpecError(f"'outputs' must list outputs of the FMU ({outputs})")
    count = raw.get("samples", 1) if samples is None else samples
    seed = raw.get("seed", 0)
    batch = raw.get("batch_size", 10)
    for key, value, least in (("samples", count, 1), ("seed", seed, 0), ("batch_size", batch, 1)):
        if isinstance(value, bool) or not isinstance(value, int) or value < least:
            raise SpecError(f"'{key}' must be an integer >= {least}")
    return SweepSpec(fmu=fmu, scenario=scenario, distributions=tuple(distributions),
                     samples_per_point=count, seed=seed, outputs=tuple(kept), metrics=metrics,
                     batch_size=batch, defaults=defaults)


# --------------------------------------------------------------------------
# Sampling
# --------------------------------------------------------------------------

def sample_parameters(spec: SweepSpec, index: int) -> dict[str, float]:
    """Parameters of sample ``index``: its grid point and its random draws.

    Grid point ``index // samples_per_point`` of the full factorial (first
    grid parameter slowest); random values drawn in spec order from
    ``SeedSequence(seed, spawn_key=(index,))``.
    """
    values: dict[str, float] = {}
    grid = spec.grid
    if grid:
        point = index // spec.samples_per_point
        sizes = [len(d.values) for d in grid]
        for d, size, stride in zip(grid, sizes, _strides(sizes)):
            values[d.name] = d.values[(point // stride) % size]
    rng = np.random.default_rng(np.random.SeedSequence(spec.seed, spawn_key=(index,)))
    for d in spec.random:
        values[d.name] = d.draw(rng)
    return {d.name: values[d.name] for d in spec.distributions}


def _strides(sizes: Sequence[int]) -> list[int]:
    """Row-major strides of a grid of the given sizes."""
    return [math.prod(sizes[k + 1:]) for k in range(len(sizes))]


# --------------------------------------------------------------------------
# Simulation of a batch with one FMU instance
# --------------------------------------------------------------------------

@dataclass(frozen=True)
class SampleResult:
    """Outcome of one sample: metrics in spec order (NaN on failure), the
    error message or None, and the kept trajectory (rows = communication
    points, columns = ``SweepSpec.outputs``) or None on failure."""

    index: int
    metrics: tuple[float, ...]
    error: str | None
    trajectory: np.ndarray | None


class _FmuLog:
    """Collects the FMU's warning and error messages through the logger callback."""

    def __init__(self) -> None:
        from fmpy.fmi2 import (fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                               fmi2CallbackFunctions, fmi2CallbackLoggerTYPE)
        from fmpy import calloc, free

        self.messages: list[str] = []
        self.callbacks = fmi2CallbackFunctions()
        self.callbacks.logger = fmi2CallbackLoggerTYPE(self._log)
        self.callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        self.callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)

    def _log(self, environment, instance: bytes, status: int, category: bytes,
             message: bytes) -> None:
        if status >= 1:  # warning, discard, error, fatal
            text = (message or b"").decode("utf-8", "replace").replace("%%", "%")
            self.messages.append(f"[{(category or b'').decode('utf-8', 'replace')}] {text}")

    def take(self) -> list[str]:
        """The messages since the last call."""
        taken, self.messages = self.messages, []
        return taken


class BatchRunner:
    """Simulates samples one after another with one FMU instance.

    The instance is created on first use and reset with ``fmi2Reset``
    before every further sample; after a failed sample it is freed and a
    fresh one is instantiated, so a failure cannot leak into the next sample.
    """

    def __init__(self, fmu_dir: str | Path, spec: SweepSpec) -> None:
        from fmpy import read_model_description

        self.fmu_dir = str(fmu_dir)
        self.spec = spec
        self.md = read_model_description(self.fmu_dir)
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.log = _FmuLog()
        self.slave = None
        self.used = False

    def _instance(self):
        from fmpy.fmi2 import FMU2Slave

        if self.slave is None:
            self.slave = FMU2Slave(guid=self.md.guid, unzipDirectory=self.fmu_dir,
                                   modelIdentifier=self.md.coSimulation.modelIdentifier,
                                   instanceName="sweep")
            self.slave.instantiate(callbacks=self.log.callbacks)
            self.used = False
        elif self.used:
            self.slave.reset()
        self.used = True
        return self.slave

    def _set(self, slave, values: Mapping[str, float]) -> None:
        if values:
            slave.setReal([self.vr[n] for n in values], [float(v) for v in values.values()])

    def _simulate(self, parameters: Mapping[str, float]) -> np.ndarray:
        scenario = self.spec.scenario
        slave = self._instance()
        recorded = [self.vr[n] for n in self.spec.recorded]
        inputs = scenario.input_rows()
        trajectory = np.empty((scenario.n_steps + 1, len(recorded)))
        slave.setupExperiment(startTime=0.0, stopTime=scenario.stop_time)
        self._set(slave, parameters)
        slave.enterInitializationMode()
        self._set(slave, inputs.get(0, {}))
        slave.exitInitializationMode()
        trajectory[0] = slave.getReal(recorded)
        for k in range(scenario.n_steps):
            if k > 0 and k in inputs:
                self._set(slave, inputs[k])
            slave.doStep(currentCommunicationPoint=k * scenario.step,
                         communicationStepSize=scenario.step)
            trajectory[k + 1] = slave.getReal(recorded)
        return trajectory

    def run(self, index: int, parameters: Mapping[str, float]) -> SampleResult:
        """Simulate one sample; an FMU failure is returned as its error message."""
        from fmpy.fmi1 import FMICallException

        self.log.take()
        try:
            trajectory = self._simulate(parameters)
        except FMICallException as failure:
            messages = self.log.take()
            self.close()
            error = "; ".join([str(failure), *messages])
            return SampleResult(index, tuple(math.nan for _ in self.spec.metrics), error, None)
        columns = {n: k for k, n in enumerate(self.spec.recorded)}
        time_grid = self.spec.scenario.time_grid()
        metrics = tuple(m.evaluate(time_grid, trajectory[:, columns[m.output]])
                        for m in self.spec.metrics)
        kept = trajectory[:, : len(self.spec.outputs)].copy()
        return SampleResult(index, metrics, None, kept)

    def close(self) -> None:
        """Free the instance (and unload the library) if there is one."""
        if self.slave is not None:
            slave, self.slave = self.slave, None
            slave.freeInstance()


def run_batch(fmu_dir: str | Path, spec: SweepSpec,
              batch: Sequence[tuple[int, Mapping[str, float]]]) -> list[SampleResult]:
    """Simulate (index, parameters) pairs in order with one ``BatchRunner``."""
    runner = BatchRunner(fmu_dir, spec)
    try:
        return [runner.run(index, parameters) for index, parameters in batch]
    finally:
        runner.close()


# --------------------------------------------------------------------------
# Dask: the FMU as a worker plugin, tasks of batches
# --------------------------------------------------------------------------

class FmuPlugin(WorkerPlugin):
    """Dask worker plugin carrying the FMU's bytes, extracted once per worker.

    Registered once with ``Client.register_plugin``: the scheduler sends it
    to every worker, including workers that join or restart later;
    ``setup`` unzips into a private temporary folder, ``teardown`` removes it.
    """

    def __init__(self, data: bytes) -> None:
        self.data = data
        self.name = "amc-rov-fmu-" + hashlib.sha256(data).hexdigest()[:16]
        self.directory: str | None = None

    def setup(self, worker=None) -> None:
        """Extract the FMU into a new temporary folder."""
        self.directory = tempfile.mkdtemp(prefix="amc_rov_fmu_")
        with zipfile.ZipFile(io.BytesIO(self.data)) as archive:
            archive.extractall(self.directory)

    def teardown(self, worker=None) -> None:
        """Remove the extracted FMU."""
        if self.directory is not None:
            shutil.rmtree(self.directory, ignore_errors=True)
            self.directory = None


def _worker_batch(plugin_name: str, spec: SweepSpec,
                  batch: Sequence[tuple[int, Mapping[str, float]]]) -> list[SampleResult]:
    """Task body: run a batch with the FMU extracted by this worker's plugin."""
    from distributed import get_worker

    plugin = get_worker().plugins[plugin_name]
    return run_batch(plugin.directory, spec, batch)


def make_batches(spec: SweepSpec) -> list[list[tuple[int, dict[str, float]]]]:
    """All samples with their parameters, cut into batches of ``batch_size``."""
    pairs = [(i, sample_parameters(spec, i)) for i in range(spec.n_samples)]
    return [pairs[k:k + spec.batch_size] for k in range(0, len(pairs), spec.batch_size)]


def run_serial(spec: SweepSpec, progress: bool = False) -> list[SampleResult]:
    """Every sample in order in this process: a plain loop, one FMU instance."""
    from tqdm import tqdm

    directory = tempfile.mkdtemp(prefix="amc_rov_fmu_")
    try:
        with zipfile.ZipFile(spec.fmu) as archive:
            archive.extractall(directory)
        runner = BatchRunner(directory, spec)
        try:
            pairs = (b for batch in make_batches(spec) for b in batch)
            return [runner.run(i, p) for i, p in tqdm(pairs, total=spec.n_samples,
                                                       disable=not progress, unit="sample")]
        finally:
            runner.close()
    finally:
        shutil.rmtree(directory, ignore_errors=True)


def run_distributed(spec: SweepSpec, client, progress: bool = False, retries: int = 3,
                    on_batch: Callable[[int], None] | None = None) -> list[SampleResult]:
    """Every sample on the Dask cluster of ``client``, in batches.

    The FMU goes to the workers once as an ``FmuPlugin``; each batch is a
    task with ``retries``. ``on_batch(samples_done)`` is called after each
    finished batch (the tests use it to kill a worker mid-sweep). Results
    are returned ordered by sample index.
    """
    from distributed import as_completed
    from tqdm import tqdm

    plugin = FmuPlugin(spec.fmu.read_bytes())
    client.register_plugin(plugin, name=plugin.name)
    token = uuid.uuid4().hex[:12]
    futures = [client.submit(_worker_batch, plugin.name, spec, batch, key=f"sweep-{token}-{k}",
                             retries=retries, pure=False)
               for k, batch in enumerate(make_batches(spec))]
    results: list[SampleResult] = []
    with tqdm(total=spec.n_samples, disable=not progress, unit="sample") as bar:
        for future in as_completed(futures):
            batch = future.result()
            results.extend(batch)
            bar.update(len(batch))
            if on_batch is not None:
                on_batch(len(results))
    return sorted(results, key=lambda r: r.index)


# --------------------------------------------------------------------------
# Tables
# --------------------------------------------------------------------------

def samples_table(spec: SweepSpec, results: Sequence[SampleResult]):
    """pandas DataFrame, one row per sample: sample, parameters, metrics, error."""
    import pandas as pd

    columns: dict[str, object] = {"sample": np.array([r.index for r in results], dtype=np.int64)}
    drawn = [sample_parameters(spec, r.index) for r in results]
    for d in spec.distributions:
        columns[d.name] = np.array([p[d.name] for p in drawn], dtype=np.float64)
    for k, m in enumerate(spec.metrics):
        columns[m.name] = np.array([r.metrics[k] for r in results], dtype=np.float64)
    columns["error"] = pd.array([r.error for r in results], dtype="string")
    return pd.DataFrame(columns)


def trajectories(spec: SweepSpec, results: Sequence[SampleResult]) -> np.ndarray:
    """Kept outputs of the successful samples, shape (samples, times, outputs)."""
    kept = [r.trajectory for r in results if r.trajectory is not None]
    shape = (0, spec.scenario.n_steps + 1, len(spec.outputs))
    return np.stack(kept) if kept else np.empty(shape)


def percentiles_table(spec: SweepSpec, results: Sequence[SampleResult]):
    """pandas DataFrame of the trajectory envelope: output, time, n, p5 ... p95.

    Percentiles (linear interpolation) over the successful samples at every
    communication point; NaN when no sample succeeded.
    """
    import pandas as pd

    stack = trajectories(spec, results)
    time_grid = spec.scenario.time_grid()
    frames = []
    for k, name in enumerate(spec.outputs):
        frame = {"output": name, "time": time_grid, "n": np.full(time_grid.size, stack.shape[0])}
        if stack.shape[0]:
            levels = np.percentile(stack[:, :, k], PERCENTILES, axis=0)
        else:
            levels = np.full((len(PERCENTILES), time_grid.size), np.nan)
        frame.update({f"p{p}": levels[j] for j, p in enumerate(PERCENTILES)})
        frames.append(pd.DataFrame(frame))
    if not frames:
        return pd.DataFrame(columns=["output", "time", "n", *(f"p{p}" for p in PERCENTILES)])
    return pd.concat(frames, ignore_index=True)


# --------------------------------------------------------------------------
# Command line
# --------------------------------------------------------------------------

def start_local_cluster(workers: int | None = None):
    """A ``LocalCluster`` of single-threaded worker processes, one per core by default."""
    from distributed import LocalCluster

    return LocalCluster(n_workers=workers or os.cpu_count() or 1, threads_per_worker=1,
                        processes=True, dashboard_address=None)


def parse_args(argv: Sequence[str] | None = None) -> argparse.Namespace:
    """Command-line options (see the module docstring)."""
    parser = argparse.ArgumentParser(prog="python -m amc_rov.sweep", description=__doc__.split("\n")[0])
    parser.add_argument("spec", type=Path, help="sweep spec (TOML)")
    parser.add_argument("--out", type=Path, default=Path("out/sweep"), help="output folder")
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--scheduler", help="address of a running Dask scheduler, tcp://HOST:PORT")
    where.add_argument("--serial", action="store_true", help="plain loop in this process, no Dask")
    parser.add_argument("--workers", type=int, help="LocalCluster worker processes (default: cores)")
    parser.add_argument("--samples", type=int, help="override the spec's samples")
    parser.add_argument("--fmu", type=Path, help="override the spec's FMU")
    parser.add_argument("--no-plots", action="store_true", help="write the Parquet files only")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    return parser.parse_args(argv)


def execute(spec: SweepSpec, args: argparse.Namespace) -> tuple[list[SampleResult], dict]:
    """Run the sweep where ``args`` says; returns the results and a run record."""
    progress = not args.no_progress
    if args.serial:
        started = time.perf_counter()
        results = run_serial(spec, progress=progress)
        return results, {"mode": "serial", "workers": 1,
                         "elapsed_s": time.perf_counter() - started}
    from distributed import Client

    cluster = None if args.scheduler else start_local_cluster(args.workers)
    try:
        with Client(args.scheduler or cluster, timeout="60s") as client:
            client.wait_for_workers(1, timeout=120)
            workers = len(client.nthreads())
            started = time.perf_counter()
            results = run_distributed(spec, client, progress=progress)
            elapsed = time.perf_counter() - started
    finally:
        if cluster is not None:
            cluster.close()
    return results, {"mode": "scheduler" if args.scheduler else "local", "workers": workers,
                     "elapsed_s": elapsed}


def write_results(spec: SweepSpec, results: Sequence[SampleResult], out: Path,
                  record: Mapping[str, object], plots: bool = True) -> dict:
    """Write samples.parquet, percentiles.parquet, sweep.json and the plots into ``out``."""
    out.mkdir(parents=True, exist_ok=True)
    table = samples_table(spec, results)
    envelope = percentiles_table(spec, results)
    table.to_parquet(out / "samples.parquet", index=False)
    envelope.to_parquet(out / "percentiles.parquet", index=False)
    failed = int(table["error"].notna().sum())
    summary = {"samples": len(results), "failed": failed, "seed": spec.seed,
               "fmu": str(spec.fmu), **record,
               "samples_per_s": len(results) / record["elapsed_s"] if record["elapsed_s"] else None}
    (out / "sweep.json").write_text(json.dumps(summary, indent=2) + "\n")
    if plots:
        from amc_rov import sweep_plots

        sweep_plots.fan_chart(envelope, out / "fan_chart.png")
        sweep_plots.histograms(table, [m.name for m in spec.metrics], out / "histograms.png")
        sweep_plots.tornado(table, [d.name for d in spec.distributions],
                            [m.name for m in spec.metrics], out / "tornado.png")
    return summary


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``python -m amc_rov.sweep``."""
    args = parse_args(argv)
    try:
        spec = load_spec(args.spec, fmu=args.fmu, samples=args.samples)
    except (SpecError, OSError, tomllib.TOMLDecodeError) as problem:
        print(f"sweep: {problem}", file=sys.stderr)
        return 2
    results, record = execute(spec, args)
    summary = write_results(spec, results, args.out, record, plots=not args.no_plots)
    print(f"{summary['samples']} samples ({summary['failed']} failed) in "
          f"{summary['elapsed_s']:.2f} s on {summary['workers']} worker(s) [{summary['mode']}]: "
          f"{summary['samples_per_s']:.1f} samples/s; results in {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

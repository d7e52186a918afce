"""Closed-loop co-simulation of an SSP system (plant + controller FMUs) with two importers.

The system file is an SSP 1.0 archive (``dist/rov_closed_loop.ssp``: ``SystemStructure.ssd``
and the FMUs under ``resources/``), an extracted directory or a bare ``.ssd`` next to its
resources. Two backends run it and return the same table:

* :func:`simulate_fmpy` - a small master of our own on fmpy's ``FMU2Slave``. It reads the
  ``.ssd`` itself (components, connectors, connections, inline or ``.ssv`` parameter
  bindings, default experiment) and reproduces libcosim's fixed-step algorithm call for call:

  1. every component: ``fmi2Instantiate``, ``fmi2SetupExperiment(t0, no stop time, no
     tolerance)``, ``fmi2EnterInitializationMode``;
  2. *initial values* are set in initialization mode: first the SSD's parameter bindings
     (libcosim uses the first ParameterSet of each component), then the caller's start
     values, which win;
  3. N = number of components initialization iterations: read every connected output,
     then set every connected input from it (so the controller sees the plant's
     initial state and the plant sees the controller's initialization-mode outputs);
  4. ``fmi2ExitInitializationMode``, outputs read and transferred once more;
  5. Jacobi steps: every component steps from t_k to t_k+1 with the inputs set at t_k,
     *then* all outputs are read and transferred. Time is kept like libcosim's, as integer
     nanoseconds: t_k = (k * h_ns) / 1e9 as a double, and the step handed to
     ``fmi2DoStep`` is t_k+1 - t_k (not exactly h).

* :func:`simulate_libcosim` - DNV's libcosim through libcosimpy:
  ``CosimExecution.from_ssp_file`` (which accepts the ``.ssp`` archive, an extracted
  directory or the ``.ssd`` file itself) with a fixed step, start values as
  ``*_initial_value`` calls (they override the SSD's bindings) and a buffered time-series
  observer read once at the end.

Both return a :class:`pandas.DataFrame` with a ``time`` column and one column per output
of every component (bare variable name if it is unique among the recorded outputs,
``component.name`` otherwise). Row 0 is t0, read after initialization (libcosim: the
sample its time-series observer takes at initialization), row k the outputs at t_k.
With the same FMUs and doubles both backends agree bit for bit (measured on the four
missions and on two coupled plants: max difference 0.0).

``fmpy.ssp.simulate_ssp`` is not used: it ignores the SSD's parameter bindings, cannot set
String variables, starts every connector at 0 instead of transferring initial outputs, and
(fmpy 0.3.32) connects an input connector that has no connection to the source of the
previous connection in the file.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import tempfile
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Iterator, Mapping, Sequence
from xml.etree import ElementTree as ET

import numpy as np
import pandas as pd

NS = {
    "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
    "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
    "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
}
SSV_TYPES = ("Real", "Integer", "Boolean", "String")
DEFAULT_STEP = 0.02  # [s] communication step when neither the caller nor the SSD gives one

StartValues = Mapping[str, Mapping[str, Any]]  # component name -> variable name -> value


# --------------------------------------------------------------------------
# Reading the system structure
# --------------------------------------------------------------------------

@dataclass
class Connector:
    name: str
    kind: str  # input | output | parameter | calculatedParameter | inout
    type: str  # Real | Integer | Boolean | String


@dataclass
class Component:
    name: str
    source: str  # path of the FMU inside the archive, e.g. resources/amc_rov_iv.fmu
    connectors: list[Connector] = field(default_factory=list)
    # the first parameter set of the component (what libcosim applies by default):
    # variable name -> (SSV type, value as a Python value)
    bindings: dict[str, tuple[str, Any]] = field(default_factory=dict)


@dataclass
class Connection:
    start_element: str
    start_connector: str
    end_element: str
    end_connector: str


@dataclass
class SystemStructure:
    name: str
    components: list[Component]
    connections: list[Connection]
    start_time: float = 0.0
    stop_time: float | None = None
    step_size: float | None = None  # from the OSP FixedStepAlgorithm annotation

    def component(self, name: str) -> Component:
        for c in self.components:
            if c.name == name:
                return c
        raise KeyError(f"no component {name!r} in system {self.name!r}")


def _ssv_value(type_: str, text: str) -> Any:
    if type_ == "Real":
        return float(text)
    if type_ == "Integer":
        return int(text)
    if type_ == "Boolean":
        return text.strip().lower() in ("true", "1")
    return text


def _parameter_set(element: ET.Element) -> dict[str, tuple[str, Any]]:
    values: dict[str, tuple[str, Any]] = {}
    for p in element.findall("ssv:Parameters/ssv:Parameter", NS):
        for t in SSV_TYPES:
            v = p.find(f"ssv:{t}", NS)
            if v is not None:
                values[p.get("name")] = (t, _ssv_value(t, v.get("value", "")))
                break
        else:
            raise ValueError(f"parameter {p.get('name')!r}: no Real/Integer/Boolean/String value")
    return values


def parse_ssd(xml: bytes, read_resource: Callable[[str], bytes]) -> SystemStructure:
    """Parse SystemStructure.ssd; ``read_resource(relative_path)`` opens referenced .ssv files."""
    root = ET.fromstring(xml)
    if root.tag != f"{{{NS['ssd']}}}SystemStructureDescription":
        raise ValueError(f"not an SSP 1.0 system structure description: root element {root.tag}")
    system = root.find("ssd:System", NS)
    components, connections = [], []
    for el in system.findall("ssd:Elements/ssd:Component", NS):
        comp = Component(name=el.get("name"), source=el.get("source"))
        for c in el.findall("ssd:Connectors/ssd:Connector", NS):
            type_ = next((t for t in SSV_TYPES if c.find(f"ssc:{t}", NS) is not None), "Real")
            comp.connectors.append(Connector(c.get("name"), c.get("kind"), type_))
        sets = []
        for b in el.findall("ssd:ParameterBindings/ssd:ParameterBinding", NS):
            if b.get("source"):
                sets.append(_parameter_set(ET.fromstring(read_resource(b.get("source")))))
            else:
                ps = b.find("ssd:ParameterValues/ssv:ParameterSet", NS)
                if ps is not None:
                    sets.append(_parameter_set(ps))
        if sets:
            comp.bindings = sets[0]
        components.append(comp)
    for c in system.findall("ssd:Connections/ssd:Connection", NS):
        connections.append(Connection(c.get("startElement"), c.get("startConnector"),
                                      c.get("endElement"), c.get("endConnector")))
    structure = SystemStructure(system.get("name"), components, connections)
    de = root.find("ssd:DefaultExperiment", NS)
    if de is not None:
        structure.start_time = float(de.get("startTime", 0.0))
        if de.get("stopTime") is not None:
            structure.stop_time = float(de.get("stopTime"))
        for algo in de.iter():
            if algo.tag.endswith("FixedStepAlgorithm") and algo.get("baseStepSize"):
                structure.step_size = float(algo.get("baseStepSize"))
    return structure


def _ssd_location(path: Path) -> tuple[Path | None, Path]:
    """(archive or None, ssd path inside it / on disk)."""
    if path.is_dir():
        return None, path / "SystemStructure.ssd"
    if zipfile.is_zipfile(path):
        return path, Path("SystemStructure.ssd")
    return None, path


def read_system(ssp: str | os.PathLike) -> SystemStructure:
    """The system structure of an .ssp archive, an extracted directory or an .ssd file."""
    path = Path(ssp)
    if not path.exists():
        raise FileNotFoundError(f"{path} does not exist")
    archive, ssd = _ssd_location(path)
    if archive is not None:
        with zipfile.ZipFile(archive) as zf:
            return parse_ssd(zf.read(str(ssd)), lambda r: zf.read(r))
    return parse_ssd(ssd.read_bytes(), lambda r: (ssd.parent / r).read_bytes())


@contextlib.contextmanager
def extracted(ssp: str | os.PathLike) -> Iterator[Path]:
    """A directory holding SystemStructure.ssd and the resources (a temporary one for archives)."""
    path = Path(ssp)
    archive, ssd = _ssd_location(path)
    if archive is None:
        yield ssd.parent
        return
    tmp = Path(tempfile.mkdtemp(prefix="ssp_"))
    try:
        with zipfile.ZipFile(archive) as zf:
            zf.extractall(tmp)
        yield tmp
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def pack_ssp(ssd: str | os.PathLike, resources: Mapping[str, str | os.PathLike],
             out: str | os.PathLike) -> Path:
    """Write an .ssp archive: ``ssd`` as SystemStructure.ssd plus ``{archive path: file}``.

    For tests and development only; the project's archive is made by the Rust xtask.
    """
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    with zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as zf:
        zf.write(ssd, "SystemStructure.ssd")
        for name, file in resources.items():
            zf.write(file, name)
    return out


# --------------------------------------------------------------------------
# Shared pieces of the two backends
# --------------------------------------------------------------------------

@dataclass
class _Var:
    component: str
    name: str
    vr: int
    type: str  # Real | Integer | Boolean | String | Enumeration
    causality: str


def _model_variables(fmu: Path) -> dict[str, _Var]:
    from fmpy import read_model_description

    md = read_model_description(str(fmu), validate=False)
    return {v.name: _Var("", v.name, v.valueReference, v.type, v.causality)
            for v in md.modelVariables}


def _time_grid(start_time: float, stop_time: float, step_size: float) -> tuple[int, int, int]:
    """(t0 in ns, step in ns, number of steps), libcosim's integer-nanosecond clock."""
    step_ns = int(round(step_size * 1e9))
    if step_ns <= 0:
        raise ValueError(f"step size {step_size} s is not positive")
    t0_ns = int(round(start_time * 1e9))
    n = int(round((stop_time - start_time) * 1e9 / step_ns))
    return t0_ns, step_ns, n


def _seconds(ns: int) -> float:
    """An integer-nanosecond time point as libcosim hands it to an FMU."""
    return ns / 1e9


def _resolve(structure: SystemStructure, stop_time: float | None, step_size: float | None,
             start_values: StartValues | None) -> tuple[float, float, dict[str, dict[str, Any]]]:
    stop = stop_time if stop_time is not None else structure.stop_time
    if stop is None:
        raise ValueError("no stop time: give stop_time or a DefaultExperiment stopTime")
    step = step_size or structure.step_size or DEFAULT_STEP
    names = {c.name for c in structure.components}
    values = {k: dict(v) for k, v in (start_values or {}).items()}
    unknown = set(values) - names
    if unknown:
        raise KeyError(f"start values for unknown components {sorted(unknown)}; the system has {sorted(names)}")
    return stop, step, values


def _initial_values(structure: SystemStructure, variables: Mapping[str, Mapping[str, _Var]],
                    start_values: Mapping[str, Mapping[str, Any]]) -> dict[str, dict[str, Any]]:
    """Per component: the bindings overridden by the caller's start values, checked by name."""
    result = {}
    for comp in structure.components:
        merged = {name: value for name, (_, value) in comp.bindings.items()}
        merged.update(start_values.get(comp.name, {}))
        for name in merged:
            if name not in variables[comp.name]:
                raise KeyError(f"{comp.name} has no variable {name!r}")
        result[comp.name] = merged
    return result


def _columns(structure: SystemStructure, variables: Mapping[str, Mapping[str, _Var]],
             outputs: Sequence[str] | None) -> list[tuple[str, _Var]]:
    """(column name, variable) of the recorded outputs, in component then model order."""
    chosen: list[_Var] = []
    for comp in structure.components:
        for v in variables[comp.name].values():
            if v.causality == "output" and v.type in ("Real", "Integer", "Boolean"):
                chosen.append(v)
    if outputs is not None:
        by_name = {f"{v.component}.{v.name}": v for v in chosen}
        picked = []
        for o in outputs:
            if o in by_name:
                picked.append(by_name[o])
            else:
                matches = [v for v in chosen if v.name == o]
                if len(matches) != 1:
                    raise KeyError(f"output {o!r} is {'ambiguous' if matches else 'unknown'}")
                picked.append(matches[0])
        chosen = picked
    counts: dict[str, int] = {}
    for v in chosen:
        counts[v.name] = counts.get(v.name, 0) + 1
    return [(v.name if counts[v.name] == 1 else f"{v.component}.{v.name}", v) for v in chosen]


def _frame(times: np.ndarray, data: np.ndarray, columns: list[tuple[str, _Var]]) -> pd.DataFrame:
    cols = {"time": times}
    for j, (name, var) in enumerate(columns):
        col = data[:, j]
        cols[name] = col.astype(np.int64) if var.type == "Integer" else (
            col.astype(bool) if var.type == "Boolean" else col)
    # one construction: inserting ~80 columns one by one fragments the frame
    return pd.DataFrame(cols)


def _progress(total: int, enabled: bool, desc: str):
    from tqdm.auto import tqdm

    return tqdm(total=total, disable=not enabled, desc=desc, unit="step", mininterval=0.5, leave=False)


# --------------------------------------------------------------------------
# Backend 1: our own master on fmpy
# --------------------------------------------------------------------------

class _FmpySlave:
    """An FMU2Slave addressed by variable name, with typed get/set."""

    def __init__(self, fmu: Path, name: str, workdir: Path, logger: Callable | None) -> None:
        from fmpy import extract, read_model_description
        from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, \
            fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE, calloc, free

        md = read_model_description(str(fmu), validate=False)
        self.name = name
        self.vars = {v.name: _Var(name, v.name, v.valueReference, v.type, v.causality)
                     for v in md.modelVariables}
        unzip = extract(str(fmu), unzipdir=str(workdir / name))
        self.fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzip,
                             modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
        callbacks = None
        self._log_key = None
        if logger is not None:
            from amc_rov.fmpy_logging import logging_callbacks

            def log(status, category, message):
                logger(name, status, category, message)
            callbacks, self._log_key = logging_callbacks(log)
        self.fmu.instantiate(callbacks=callbacks)
        self.initialized = False

    def set(self, values: Mapping[str, Any]) -> None:
        by_type: dict[str, tuple[list[int], list[Any]]] = {}
        for name, value in values.items():
            v = self.vars[name]
            vrs, vals = by_type.setdefault(v.type, ([], []))
            vrs.append(v.vr)
            vals.append(value)
        for type_, (vrs, vals) in by_type.items():
            if type_ == "Real":
                self.fmu.setReal(vrs, [float(x) for x in vals])
            elif type_ in ("Integer", "Enumeration"):
                self.fmu.setInteger(vrs, [int(x) for x in vals])
            elif type_ == "Boolean":
                self.fmu.setBoolean(vrs, [bool(x) for x in vals])
            elif type_ == "String":
                self.fmu.setString(vrs, [str(x) for x in vals])

    def getter(self, names: Sequence[str]) -> Callable[[], list[Any]]:
        """A function returning the values of ``names`` (grouped by type, in that order)."""
        groups: dict[str, list[tuple[int, int]]] = {}
        for i, n in enumerate(names):
            v = self.vars[n]
            groups.setdefault(v.type, []).append((i, v.vr))
        calls = []
        for type_, items in groups.items():
            idx = [i for i, _ in items]
            vrs = [vr for _, vr in items]
            fn = {"Real": self.fmu.getReal, "Integer": self.fmu.getInteger,
                  "Enumeration": self.fmu.getInteger, "Boolean": self.fmu.getBoolean}[type_]
            calls.append((idx, vrs, fn))

        def get() -> list[Any]:
            out: list[Any] = [None] * len(names)
            for idx, vrs, fn in calls:
                for i, x in zip(idx, fn(vrs)):
                    out[i] = x
            return out

        return get

    def setup(self, start_time: float) -> None:
        self.fmu.setupExperiment(startTime=start_time)

    def enter_initialization(self) -> None:
        self.fmu.enterInitializationMode()

    def exit_initialization(self) -> None:
        self.fmu.exitInitializationMode()
        self.initialized = True

    def do_step(self, t: float, h: float) -> None:
        self.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)

    def close(self) -> None:
        try:
            if self.initialized:
                self.fmu.terminate()
        except Exception:  # an instance in the error state may refuse fmi2Terminate
            pass
        finally:
            self.fmu.freeInstance()
            if self._log_key is not None:
                from amc_rov.fmpy_logging import release

                release(self._log_key)


class PythonComponent:
    """A component written in Python, for :func:`simulate_fmpy`'s ``substitutes``.

    Development aid: it stands in for an FMU that is not built yet, so the master loop, the
    missions and the plots can be exercised. Subclasses declare ``VARIABLES`` as
    ``{name: (type, causality, start)}`` and implement :meth:`step`, which reads
    ``self.values`` (inputs/parameters) and writes the outputs there. Only fmpy's master
    can use it (libcosim needs an FMU).
    """

    VARIABLES: dict[str, tuple[str, str, Any]] = {}

    def __init__(self, name: str = "component") -> None:
        self.name = name
        self.vars = {n: _Var(name, n, i, t, c) for i, (n, (t, c, _)) in enumerate(self.VARIABLES.items())}
        self.values: dict[str, Any] = {n: start for n, (_, _, start) in self.VARIABLES.items()}
        self.initialized = False

    def set(self, values: Mapping[str, Any]) -> None:
        for n, v in values.items():
            if n not in self.vars:
                raise KeyError(f"{self.name} has no variable {n!r}")
            self.values[n] = v

    def getter(self, names: Sequence[str]) -> Callable[[], list[Any]]:
        return lambda: [self.values[n] for n in names]

    def setup(self, start_time: float) -> None:
        self.time = start_time

    def enter_initialization(self) -> None:
        pass

    def exit_initialization(self) -> None:
        self.initialized = True
        self.initialize()

    def initialize(self) -> None:
        """Called at the end of initialization mode (parameters are known)."""

    def do_step(self, t: float, h: float) -> None:
        self.step(t, h)
        self.time = t + h

    def step(self, t: float, h: float) -> None:
        raise NotImplementedError

    def close(self) -> None:
        pass


def simulate_fmpy(ssp: str | os.PathLike, start_values: StartValues | None = None,
                  stop_time: float | None = None, step_size: float | None = None,
                  outputs: Sequence[str] | None = None, progress: bool = False,
                  logger: Callable[[str, int, str, str], None] | None = None,
                  substitutes: Mapping[str, PythonComponent] | None = None) -> pd.DataFrame:
    """Run the system with our Jacobi master on fmpy (libcosim's ordering; see the module doc).

    ``start_values``: ``{component: {variable: value}}`` applied in initialization mode after
    the SSD's bindings. ``logger(component, status, category, message)`` receives the FMUs'
    log messages. ``substitutes``: ``{component: PythonComponent}`` run instead of that
    component's FMU (development only; the FMU need not exist). Returns time + the recorded outputs (see :func:`simulate_libcosim`).
    """
    structure = read_system(ssp)
    stop, step, values = _resolve(structure, stop_time, step_size, start_values)
    t0_ns, step_ns, n = _time_grid(structure.start_time, stop, step)
    substitutes = substitutes or {}
    with extracted(ssp) as root, tempfile.TemporaryDirectory(prefix="fmus_") as work:
        slaves: dict[str, Any] = {}
        try:
            for comp in structure.components:
                if comp.name in substitutes:
                    slaves[comp.name] = substitutes[comp.name]
                else:
                    slaves[comp.name] = _FmpySlave(root / comp.source, comp.name, Path(work), logger)
            variables = {k: s.vars for k, s in slaves.items()}
            initial = _initial_values(structure, variables, values)
            columns = _columns(structure, variables, outputs)

            # what has to be read from each slave: connected sources and recorded outputs
            reads: dict[str, list[str]] = {c.name: [] for c in structure.components}
            for c in structure.connections:
                if c.start_connector not in reads[c.start_element]:
                    reads[c.start_element].append(c.start_connector)
            for _, v in columns:
                if v.name not in reads[v.component]:
                    reads[v.component].append(v.name)
            getters = {k: slaves[k].getter(names) for k, names in reads.items()}
            latest: dict[str, dict[str, Any]] = {k: {} for k in reads}

            def read_all() -> None:
                for k, get in getters.items():
                    latest[k] = dict(zip(reads[k], get()))

            def transfer() -> None:
                pending: dict[str, dict[str, Any]] = {}
                for c in structure.connections:
                    pending.setdefault(c.end_element, {})[c.end_connector] = \
                        latest[c.start_element][c.start_connector]
                for k, vals in pending.items():
                    slaves[k].set(vals)

            t0 = _seconds(t0_ns)
            for s in slaves.values():
                s.setup(t0)
            for s in slaves.values():
                s.enter_initialization()
            for k, s in slaves.items():
                s.set(initial[k])
            for _ in range(len(slaves)):
                read_all()
                transfer()
            for s in slaves.values():
                s.exit_initialization()
            read_all()
            transfer()

            data = np.empty((n + 1, len(columns)))

            def record(row: int) -> None:
                data[row] = [latest[v.component][v.name] for _, v in columns]

            record(0)
            with _progress(n, progress, "fmpy") as bar:
                for k in range(n):
                    t = _seconds(t0_ns + k * step_ns)
                    h = _seconds(t0_ns + (k + 1) * step_ns) - t
                    for s in slaves.values():
                        s.do_step(t, h)
                    read_all()
                    transfer()
                    record(k + 1)
                    bar.update()
        finally:
            for s in slaves.values():
                s.close()
    times = np.array([_seconds(t0_ns + k * step_ns) for k in range(n + 1)])
    return _frame(times, data, columns)


# --------------------------------------------------------------------------
# Backend 2: libcosim
# --------------------------------------------------------------------------

def _sample_reader(observer) -> Callable[[int, int, str, int, int], np.ndarray]:
    """Read ``count`` samples of a time-series observer from step ``from_step``.

    libcosimpy's own ``time_series_*_samples`` trims its result by counting zero step
    numbers, which drops one sample whenever step 0 (the initialization sample) is asked
    for; this calls the same C function and trusts the count libcosim returns.
    """
    from ctypes import POINTER, c_double, c_int, c_int64, c_size_t, c_uint32

    from libcosimpy._internal import libcosimc, wrap_function
    from libcosimpy.CosimObserver import CosimObserver

    functions = {}
    for type_, ctype, name in (("Real", c_double, "cosim_observer_slave_get_real_samples"),
                               ("Integer", c_int, "cosim_observer_slave_get_integer_samples")):
        functions[type_] = (ctype, wrap_function(
            lib=libcosimc(), funcname=name, restype=c_int64,
            argtypes=[POINTER(CosimObserver), c_int, c_uint32, c_int64, c_size_t,
                      POINTER(ctype), POINTER(c_int64), POINTER(c_int64)]))

    def read(slave: int, vr: int, type_: str, from_step: int, count: int) -> tuple[np.ndarray, np.ndarray]:
        ctype, fn = functions["Integer" if type_ in ("Integer", "Enumeration") else type_]
        values, steps, times = (ctype * count)(), (c_int64 * count)(), (c_int64 * count)()
        got = fn(observer.ptr(), slave, vr, from_step, count, values, steps, times)
        if got < 0:
            raise RuntimeError(f"libcosim could not read the samples of slave {slave} variable {vr}")
        return np.array(steps[:got], dtype=np.int64), np.array(values[:got], dtype=float)

    return read


def simulate_libcosim(ssp: str | os.PathLike, start_values: StartValues | None = None,
                      stop_time: float | None = None, step_size: float | None = None,
                      outputs: Sequence[str] | None = None, progress: bool = False) -> pd.DataFrame:
    """Run the system in libcosim (``CosimExecution.from_ssp_file``, fixed step).

    The SSD's parameter bindings are applied by libcosim itself (its default parameter set:
    the first ParameterSet of each component); ``start_values`` are given as initial values
    (``real/integer/boolean/string_initial_value``) and override them. A time-series
    observer records the outputs, including the sample libcosim takes at initialization
    (row 0). Returns a DataFrame: time + every output of every component.
    """
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver

    log_output_level(CosimLogLevel.WARNING)
    structure = read_system(ssp)
    stop, step, values = _resolve(structure, stop_time, step_size, start_values)
    t0_ns, step_ns, n = _time_grid(structure.start_time, stop, step)
    with extracted(ssp) as root:
        variables = {c.name: {name: _Var(c.name, v.name, v.vr, v.type, v.causality)
                              for name, v in _model_variables(root / c.source).items()}
                     for c in structure.components}
        _initial_values(structure, variables, values)  # every name exists
        columns = _columns(structure, variables, outputs)
    # libcosim unpacks an archive itself (and takes a directory or the .ssd file too)
    execution = CosimExecution.from_ssp_file(str(Path(ssp).resolve()), step_size=step_ns)
    index = {c.name: execution.slave_index_from_instance_name(c.name) for c in structure.components}
    for name, i in index.items():
        if i < 0:
            raise RuntimeError(f"libcosim did not load component {name!r}")
    for comp, vals in values.items():
        i = index[comp]
        for name, value in vals.items():
            v = variables[comp][name]
            if v.type == "Real":
                ok = execution.real_initial_value(i, v.vr, float(value))
            elif v.type in ("Integer", "Enumeration"):
                ok = execution.integer_initial_value(i, v.vr, int(value))
            elif v.type == "Boolean":
                ok = execution.boolean_initial_value(i, v.vr, bool(value))
            else:
                ok = execution.string_initial_value(i, v.vr, str(value))
            if not ok:
                raise RuntimeError(f"libcosim refused the initial value {comp}.{name} = {value!r}")
    # a buffer for every sample (the default one keeps the last 10 000 only)
    observer = CosimObserver.create_time_series(buffer_size=n + 1)
    if not execution.add_observer(observer=observer):
        raise RuntimeError("libcosim refused the observer")
    kinds = {"Real": CosimVariableType.REAL, "Integer": CosimVariableType.INTEGER,
             "Enumeration": CosimVariableType.INTEGER}
    for _, v in columns:
        if v.type not in kinds:
            raise TypeError(f"{v.component}.{v.name}: libcosim time series support Real and Integer only")
        if not observer.start_time_series(index[v.component], v.vr, kinds[v.type]):
            raise RuntimeError(f"libcosim cannot observe {v.component}.{v.name}")

    chunk = max(1, min(500, n))
    with _progress(n, progress, "libcosim") as bar:
        done = 0
        while done < n:
            k = min(chunk, n - done)
            if not execution.step(k):
                raise RuntimeError(f"libcosim step {done}..{done + k} failed: {execution.status()}")
            done += k
            bar.update(k)
    status = execution.status()
    if status.current_time != t0_ns + n * step_ns:
        raise RuntimeError(f"libcosim ended at {status.current_time} ns, expected {t0_ns + n * step_ns} ns")

    read = _sample_reader(observer)
    data = np.empty((n + 1, len(columns)))
    for j, (name, v) in enumerate(columns):
        steps, samples = read(index[v.component], v.vr, v.type, 0, n + 1)
        if len(samples) != n + 1 or not np.array_equal(steps, np.arange(n + 1)):
            raise RuntimeError(f"libcosim returned {len(samples)} samples of {name} (steps "
                               f"{steps[:3]}...), expected steps 0..{n}")
        data[:, j] = samples
    del execution
    times = np.array([_seconds(t0_ns + k * step_ns) for k in range(n + 1)])
    return _frame(times, data, columns)


def simulate(ssp: str | os.PathLike, backend: str = "fmpy", **kwargs) -> pd.DataFrame:
    """:func:`simulate_fmpy` or :func:`simulate_libcosim` by name."""
    if backend == "fmpy":
        return simulate_fmpy(ssp, **kwargs)
    if backend == "libcosim":
        kwargs.pop("logger", None)
        return simulate_libcosim(ssp, **kwargs)
    raise ValueError(f"unknown backend {backend!r} (fmpy or libcosim)")


def max_difference(a: pd.DataFrame, b: pd.DataFrame) -> dict[str, float]:
    """max |a - b| per common column (the tables must have the same times)."""
    if len(a) != len(b) or not np.array_equal(a["time"].to_numpy(), b["time"].to_numpy()):
        raise ValueError("the two tables have different time grids")
    return {c: float(np.max(np.abs(a[c].to_numpy(dtype=float) - b[c].to_numpy(dtype=float))))
            for c in a.columns if c in b.columns and c != "time"}


__all__ = ["SystemStructure", "Component", "Connector", "Connection", "read_system", "parse_ssd",
           "pack_ssp", "extracted", "simulate_fmpy", "simulate_libcosim", "simulate",
           "max_difference", "PythonComponent", "DEFAULT_STEP"]


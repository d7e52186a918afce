"""Shared fixtures of the Python tests of the FMU.

* ``fmu_path``: repo/dist/amc_rov_iv.fmu (the test fails clearly if it is
  missing: run ``make fmu`` first);
* ``fmu_dir``: the FMU extracted once per session;
* ``model_description``, ``params`` (start values of the Real parameters,
  read from the FMU by the reference model's ``load_parameters``) and
  ``neutral_volume`` (the volume for which W = B);
* ``manoeuvres``: the demo module examples/manoeuvres.py (its manoeuvre
  definitions, ``simulate`` and ``analytic_surge_speed``);
* ``make_slave``: factory of ``Slave`` objects (fmpy ``FMU2Slave`` driven
  step by step, freed at teardown);
* ``step_schedule``: communication step sequences for ``Slave.run``.

repo/python is put on sys.path so ``from amc_rov import reference_model`` works.
"""

from __future__ import annotations

import importlib.util
import os
import sys
from pathlib import Path
from typing import Callable, Iterator, Mapping, Sequence

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "python"))

from amc_rov import reference_model  # noqa: E402

FMU_PATH = REPO / "dist" / "amc_rov_iv.fmu"
EXAMPLE_PATH = REPO / "examples" / "manoeuvres.py"


# --------------------------------------------------------------------------
# The FMU and what it declares
# --------------------------------------------------------------------------

@pytest.fixture(autouse=True)
def _fmpy_log_proxy_armed():
    """fmpy's C log proxy keeps one global pointer to a Python logger; a test that calls
    ``fmpy.simulate_fmu(logger=...)`` leaves it pointing at a freed callback, and the next FMU
    that logs through fmpy's default callbacks would crash the process. Re-point it at a
    logger that lives as long as the session, before and after every test
    (python/amc_rov/fmpy_logging.py)."""
    from amc_rov.fmpy_logging import rearm

    rearm()
    yield
    rearm()


def require_platform(names: set[str], path: str, label: str) -> None:
    """The one skip rule of every platform assertion: a binary of a cross platform
    (Windows x86-64, Linux aarch64) missing from an FMU skips the test, with the command
    that installs the toolchains, on a machine without them; with CROSS_REQUIRED=1 (CI,
    .ci/run) it fails. The native linux64 / x86_64-linux binary is always required."""
    if path in names:
        return
    if os.environ.get("CROSS_REQUIRED") == "1":
        pytest.fail(f"{label} lacks {path} (CROSS_REQUIRED=1)")
    pytest.skip(f"{label} was built without {path}: bash tools/cross/toolchain.sh install")


@pytest.fixture(scope="session")
def platform_rule() -> Callable[[set[str], str, str], None]:
    """``require_platform`` as a fixture, for the test modules."""
    return require_platform


@pytest.fixture(scope="session")
def fmu_path() -> Path:
    """The built FMU; fails (not skips) when it is missing."""
    if not FMU_PATH.is_file():
        pytest.fail(f"{FMU_PATH} does not exist: run `make fmu` first", pytrace=False)
    return FMU_PATH


@pytest.fixture(scope="session")
def fmu_dir(fmu_path: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The FMU extracted once for the whole session."""
    from fmpy import extract

    return Path(extract(str(fmu_path), unzipdir=str(tmp_path_factory.mktemp("fmu"))))


@pytest.fixture(scope="session")
def model_description(fmu_path: Path):
    from fmpy import read_model_description

    return read_model_description(str(fmu_path))


@pytest.fixture(scope="session")
def params(fmu_path: Path) -> dict[str, float]:
    """Default parameters: start values of the FMU's Real parameters."""
    return reference_model.load_parameters(fmu_path)


@pytest.fixture(scope="session")
def neutral_volume(params: Mapping[str, float]) -> float:
    """Displaced volume for which B = W (volume = m / rho)."""
    return params["m"] / params["rho"]


@pytest.fixture(scope="session")
def manoeuvres():
    """The demo module examples/manoeuvres.py, imported from its path."""
    spec = importlib.util.spec_from_file_location("manoeuvres", EXAMPLE_PATH)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look the module up by name
    spec.loader.exec_module(module)
    return module


# --------------------------------------------------------------------------
# Step-by-step driving with the low-level fmpy API
# --------------------------------------------------------------------------

def make_step_schedule(t_stop: float, pattern: Sequence[float]) -> np.ndarray:
    """Step sizes cycling through ``pattern``, the last one shortened to end at t_stop."""
    steps, total, k = [], 0.0, 0
    while total < t_stop - 1e-12 * t_stop:
        h = min(pattern[k % len(pattern)], t_stop - total)
        steps.append(h)
        total += h
        k += 1
    return np.array(steps)


class Slave:
    """An ``FMU2Slave`` with name-based access, driven like a co-simulation master."""

    def __init__(self, fmu_dir: Path, model_description, instance_name: str) -> None:
        from fmpy.fmi2 import FMU2Slave

        self.vr = {v.name: v.valueReference for v in model_description.modelVariables}
        self.fmu = FMU2Slave(guid=model_description.guid,
                             unzipDirectory=str(fmu_dir),
                             modelIdentifier=model_description.coSimulation.modelIdentifier,
                             instanceName=instance_name)
        self.fmu.instantiate()
        self.initialized = False
        self.time = 0.0

    def set(self, values: Mapping[str, float]) -> None:
        """fmi2SetReal by variable name."""
        if values:
            self.fmu.setReal([self.vr[n] for n in values], [float(v) for v in values.values()])

    def get(self, names: Sequence[str]) -> list[float]:
        """fmi2GetReal by variable name."""
        return self.fmu.getReal([self.vr[n] for n in names])

    def initialize(self, start_values: Mapping[str, float] | None = None,
                   inputs: Mapping[str, float] | None = None) -> None:
        """Setup at t = 0, start values before and inputs during initialization mode."""
        self.fmu.setupExperiment(startTime=0.0)
        self.set(start_values or {})
        self.fmu.enterInitializationMode()
        self.set(inputs or {})
        self.fmu.exitInitializationMode()
        self.initialized = True

    def step(self, h: float) -> None:
        """fmi2DoStep from the current time over h (times add up like np.cumsum)."""
        self.fmu.doStep(currentCommunicationPoint=self.time, communicationStepSize=h)
        self.time += h

    def run(self, steps: Sequence[float],
            input_function: Callable[[float], Mapping[str, float]] | None = None,
            start_values: Mapping[str, float] | None = None,
            outputs: Sequence[str] = reference_model.OUTPUT_NAMES) -> np.ndarray:
        """Initialize, then step through ``steps`` holding input_function(t_k) over each.

        Same protocol as ``reference_model.simulate``: the row of t = 0 is read
        after the t = 0 inputs are set, the row of t_k+1 after the step, before
        the inputs of t_k+1 are set. Returns a structured array (time, outputs).
        """
        get_inputs = input_function or (lambda t: {})
        rows = []
        self.initialize(start_values, get_inputs(0.0))
        rows.append((self.time, *self.get(outputs)))
        for k, h in enumerate(steps):
            if k > 0:
                self.set(get_inputs(self.time))
            self.step(h)
            rows.append((self.time, *self.get(outputs)))
        return np.array(rows, dtype=[("time", "f8")] + [(n, "f8") for n in outputs])

    def close(self) -> None:
        """fmi2Terminate (when initialized) and fmi2FreeInstance."""
        try:
            if self.initialized:
                self.fmu.terminate()
        finally:
            self.fmu.freeInstance()


@pytest.fixture
def make_slave(fmu_dir: Path, model_description) -> Iterator[Callable[[str], Slave]]:
    """Factory ``make_slave(instance_name)``; every slave made is freed at teardown."""
    made: list[Slave] = []

    def make(instance_name: str = "rov") -> Slave:
        slave = Slave(fmu_dir, model_description, instance_name)
        made.append(slave)
        return slave

    yield make
    for slave in made:
        slave.close()


@pytest.fixture(scope="session")
def step_schedule() -> Callable[[float, Sequence[float]], np.ndarray]:
    """``make_step_schedule(t_stop, pattern)``: step sizes cycling through ``pattern``."""
    return make_step_schedule

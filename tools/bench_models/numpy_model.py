"""The AMC ROV-IV model in numpy, as a co-simulation slave for the benchmarks.

A thin wrapper around the project's independent reference implementation
(``python/amc_rov/reference_model.py``): the same equations, the same RK4 with
``ceil(dt/h_max)`` equal substeps and the same zero-order hold of the inputs
as the FMU. It only adds an array interface (``set_inputs(array of 6)``,
``step(dt)``, ``outputs()`` as an array of 15) so that the benchmark loops of
the FMU and of this model do the same work per communication step.

Parameters come as a ``{name: value}`` dict, e.g. from
``reference_model.load_parameters("dist/amc_rov_iv.fmu")`` or from the JSON
file that ``tools/bench.py`` ships inside the pythonfmu FMU.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np

try:  # inside the project: python/amc_rov; inside the pythonfmu FMU: resources/amc_rov
    from amc_rov.reference_model import INPUT_NAMES, OUTPUT_NAMES, ReferenceModel
except ImportError:  # pragma: no cover - only when run from an odd working directory
    sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "python"))
    from amc_rov.reference_model import INPUT_NAMES, OUTPUT_NAMES, ReferenceModel

__all__ = ["NumpyRov", "INPUT_NAMES", "OUTPUT_NAMES"]


class NumpyRov:
    """``NumpyRov(params, initial=None)``: the ROV stepped like the FMU.

    * ``set_inputs(values)``: the six inputs u1, u2, u3, current_n, current_e,
      current_d (held until the next call).
    * ``step(dt)``: one communication step (RK4, ``ceil(dt/h_max)`` substeps).
    * ``outputs()``: x … r, T1 … T3 as a float array of 15.
    """

    def __init__(self, params: Mapping[str, float],
                 initial: Mapping[str, float] | None = None) -> None:
        self.model = ReferenceModel(params, initial=initial)

    def set_inputs(self, values: Sequence[float]) -> None:
        self.model.set_inputs(dict(zip(INPUT_NAMES, map(float, values))))

    def step(self, dt: float) -> None:
        self.model.step(dt)

    def outputs(self) -> np.ndarray:
        row = self.model.outputs()
        return np.array([row[n] for n in OUTPUT_NAMES])

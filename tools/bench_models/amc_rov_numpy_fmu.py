"""The numpy model (``tools/bench_models/numpy_model.py``) as a pythonfmu Co-Simulation slave.

``tools/bench.py`` builds it with pythonfmu's own exporter (no C compiler:
pythonfmu ships its prebuilt ``libpythonfmu-export.so``), shipping
``numpy_model.py``, the ``amc_rov`` package and ``params.json`` (the FMU's
default parameters) as resources. Same inputs and outputs, by name, as
``dist/amc_rov_iv.fmu``; ``h_max`` is the one parameter.
"""

import json
from pathlib import Path

from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Real

from numpy_model import INPUT_NAMES, OUTPUT_NAMES, NumpyRov


class AmcRovNumpy(Fmi2Slave):
    description = "AMC ROV-IV, numpy reference model in a pythonfmu FMU (benchmark)"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        resources = Path(self.resources) if self.resources else Path(__file__).parent
        self._params = json.loads((resources / "params.json").read_text())
        self.h_max = float(self._params["h_max"])
        self.register_variable(Real("h_max", causality=Fmi2Causality.parameter,
                                    variability=Fmi2Variability.tunable))
        for name in INPUT_NAMES:
            setattr(self, name, 0.0)
            self.register_variable(Real(name, causality=Fmi2Causality.input))
        for name in OUTPUT_NAMES:
            setattr(self, name, 0.0)
            self.register_variable(Real(name, causality=Fmi2Causality.output))
        self._model = None

    def exit_initialization_mode(self):
        params = dict(self._params, h_max=self.h_max)
        self._model = NumpyRov(params)
        self._model.set_inputs([getattr(self, n) for n in INPUT_NAMES])
        self._publish()

    def _publish(self):
        for name, value in zip(OUTPUT_NAMES, self._model.outputs()):
            setattr(self, name, float(value))

    def do_step(self, current_time, step_size):
        self._model.set_inputs([getattr(self, n) for n in INPUT_NAMES])
        self._model.step(step_size)
        self._publish()
        return True

#!/usr/bin/env python3
"""Writes the hand-made Model Exchange seed inputs of the fuzz corpus.

No cargo-fuzz campaign has run since Model Exchange joined the FMU, so the
corpus (``corpus/fmi_calls``, grown by campaigns on the Co-Simulation-only
FMU) has no input starting with ``MODEL_EXCHANGE_MAGIC`` (``b"M"``, see
``common/fmi_calls.rs``). These seeds give the next campaign (``make fuzz``)
and the replay in ``cargo test`` one input per Model Exchange path: a
well-formed integration, each refusal class, and the interface mix-ups. They
are named by SHA-1 like libFuzzer's own entries; ``make fuzz`` merges and
minimizes them with the rest.

Byte layout (``execute`` in ``common/fmi_calls.rs``): ``b"M"``, the flags
byte, then per call an opcode byte (``% 28``) and its arguments. Value
references of opcode 27 index the pool of Real variables without parameters
(see ``POOL``); reals index the decoder's table (``REAL``).

Usage: ``python3 fuzz/model_exchange_seeds.py`` (rewrites the seeds).
"""
import hashlib
from pathlib import Path

CORPUS = Path(__file__).resolve().parent / "corpus" / "fmi_calls"

# Indices into the decoder's table of reals.
REAL = {0.0: 0, 1.0: 2, 0.01: 5, 0.1: 7, 10.0: 8, 1e300: 16, "nan": 22, "inf": 24}
# Indices into the directional-derivative pool (outputs, inputs, 4
# parameters, the states quat_* and *_lag, the derivatives).
POOL = {"x": 0, "u": 6, "r": 11, "psi": 5, "u1": 15, "x_b": 21, "quat_w": 25, "T1_lag": 29}
DER = list(range(32, 48))
STATES = [0, 1, 2, 25, 26, 27, 28, 6, 7, 8, 9, 10, 11, 29, 30, 31]

START = [19, 1]  # setup at t = 0, initialize, event iteration, Continuous-Time Mode
INPUTS = [3, 3, 15, 16, 17, REAL[10.0], REAL[10.0], REAL[1.0], 3]  # u1, u2, u3
EULER = [21, 0, REAL[0.01], 2, 20, REAL[0.1], 26, 2, 1]  # Euler step, set time, completed


def directional(unknowns, knowns, seeds, null_arg=7):
    return [27, len(unknowns), len(knowns), *unknowns, *knowns, *seeds, null_arg]


def getters():
    # states, derivatives, nominals (n = 16), event indicators (n = 0)
    return [22, 0, 0, 1, 22, 1, 0, 1, 22, 2, 0, 1, 22, 3, 0, 1]


SEEDS = {
    "integrate": START + INPUTS + EULER * 8 + getters(),
    "jacobian": START + INPUTS + EULER * 2
    + sum((directional(DER, [s], [REAL[1.0]]) for s in STATES), [])
    + directional(DER, STATES, [REAL[1.0]] * 16),
    "events": START + INPUTS + EULER + [23, 24, 1, 25] + EULER + [23, 13, 12] + START + EULER,
    "fmu-states": START + INPUTS + EULER * 2 + [6, 1, 6, 1] + EULER + [10, 1, 0, 0, 1, 11, 0, 0, 1, 7, 1, 0]
    + EULER,
    "bad-states": START + INPUTS
    + [21, 2, 0, 0, 0, 0, 2]  # zero quaternion
    + [21, 2, REAL[1e300], REAL[1e300], 0, 0, 2]  # |q| overflows
    + [21, 1, 0, 7, REAL["nan"], 2]  # u = NaN
    + [21, 1, 0, 7, REAL[1e300], 2, 22, 1, 0, 1, 4, 1, 39, 3]  # u = 1e300: derivatives refused
    + [21, 3] + [REAL[0.1]] * 16 + [1, 15]  # nx = 15
    + [21, 3] + [REAL[0.1]] * 16 + [0]  # x = NULL
    + [20, REAL["inf"], 20, REAL["nan"]] + EULER,
    "bad-directional": START + INPUTS
    + directional([POOL["x_b"]], [POOL["u"]], [REAL[1.0]])  # a parameter as unknown
    + directional([DER[7]], [POOL["psi"]], [REAL[1.0]])  # an output as known
    + directional([DER[7]], [POOL["u"]], [REAL["nan"]])  # NaN seed
    + directional([DER[7], DER[11]], [POOL["u"], POOL["r"]], [REAL[1.0], REAL[1.0]], 3)  # out NULL
    + directional([], [], [], 0) + EULER,
    "wrong-interface": START + INPUTS + [5, 0, 0, 0, 15, 1, 1, 0, 18, 40, 18, 42, 18, 35] + EULER,
    "wrong-state": [22, 1, 0, 1, 21, 0, REAL[0.01], 2, 25, 24, 1, 26, 2, 1, 1, 22, 1, 0, 1, 2, 24, 1,
                    25] + EULER + [1, 2, 12, 26, 2, 1],
}


def main() -> None:
    CORPUS.mkdir(parents=True, exist_ok=True)
    for name, program in SEEDS.items():
        data = bytes([ord("M"), 0x00, *program])
        path = CORPUS / hashlib.sha1(data).hexdigest()
        path.write_bytes(data)
        print(f"{path.name}  {name} ({len(data)} bytes)")


if __name__ == "__main__":
    main()

"""The plant's FMI 3.0 FMU (dist/amc_rov_iv_fmi3.fmu, made by `make fmu` from the
same shared library as the FMI 2.0 one, with a model description generated from
the FMI 2.0 description) through fmpy, and its C header (dist/amc_rov_iv_fmi3.h)
against the official FMI 3.0 headers that fmpy ships.

* fmpy's validation finds no problem in the FMI 3.0 description;
* names, value references, units and start values are those of the FMI 2.0 one;
* Co-Simulation through FMI 3.0 gives the FMI 2.0 Co-Simulation results bit for bit;
* Model Exchange with CVode (rtol 1e-8) reproduces Co-Simulation within 1e-6;
* the controller's FMI 3.0 FMU (Co-Simulation only) validates and matches its FMI 2.0 one;
* the headers compile with -Werror against fmi3Functions.h, every export is
  assigned to its fmi3XxxTYPE pointer, and the library exports all 75 names.
"""

from __future__ import annotations

import ctypes
import os
import re
import shutil
import subprocess
from pathlib import Path

import fmpy
import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

REPO = Path(__file__).resolve().parents[2]
FMU3 = REPO / "dist" / "amc_rov_iv_fmi3.fmu"
FMU2 = REPO / "dist" / "amc_rov_iv.fmu"
HEADER3 = REPO / "dist" / "amc_rov_iv_fmi3.h"
HEADERS = Path(os.path.join(os.path.dirname(fmpy.__file__), "c-code"))
OUTPUTS = ["x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r", "T1", "T2", "T3"]
TURN = {"u1": 12.0, "u2": 4.0, "current_n": 0.1}


def functions_of_the_official_header() -> list[str]:
    """Every fmi3XxxTYPE typedef of fmi3FunctionTypes.h: the 75 functions."""
    text = (HEADERS / "fmi3FunctionTypes.h").read_text()
    return sorted(set(re.findall(r"\b(fmi3\w+)TYPE\b", text)))


@pytest.fixture(scope="module")
def fmu3() -> Path:
    if not FMU3.is_file():
        pytest.fail(f"{FMU3} does not exist: run `make fmu` first", pytrace=False)
    return FMU3


def test_fmpy_validation_finds_no_problem(fmu3):
    assert validate_fmu(str(fmu3)) == []


def test_the_description_has_the_fmi2_variables(fmu3):
    md3 = read_model_description(str(fmu3))
    md2 = read_model_description(str(FMU2))
    assert md3.fmiVersion == "3.0"
    assert md3.instantiationToken == md2.guid
    assert (md3.modelExchange is not None) == (md2.modelExchange is not None)
    v3 = {v.name: v for v in md3.modelVariables}
    assert v3["time"].causality == "independent" and v3["time"].valueReference == 0
    kinds = {"Real": "Float64", "Integer": "Int32", "String": "String"}
    for v in md2.modelVariables:
        w = v3[v.name]
        assert (w.valueReference, w.causality, w.variability) == (
            v.valueReference, v.causality, v.variability), v.name
        assert w.type == kinds[v.type], v.name
        assert (w.unit, w.start) == (v.unit, v.start), v.name
        if v.derivative is not None:
            assert w.derivative.name == v.derivative.name, v.name
    outputs2 = [u.variable.name for u in md2.outputs]
    assert [u.variable.name for u in md3.outputs] == outputs2
    assert ([u.variable.name for u in md3.derivatives]
            == [u.variable.name for u in md2.derivatives])


def test_co_simulation_is_bit_identical_to_fmi2(fmu3):
    kwargs = dict(stop_time=20.0, output_interval=0.02, start_values=TURN, output=OUTPUTS)
    r3 = simulate_fmu(str(fmu3), fmi_type="CoSimulation", **kwargs)
    r2 = simulate_fmu(str(FMU2), fmi_type="CoSimulation", **kwargs)
    assert len(r3) == len(r2) == 1001
    for name in OUTPUTS:
        assert np.array_equal(r3[name], r2[name]), name
    assert r3["psi"][-1] != 0.0 and r3["u"][-1] > 0.1  # it does turn


def test_model_exchange_with_cvode_reproduces_co_simulation(fmu3):
    md = read_model_description(str(fmu3))
    if md.modelExchange is None:
        pytest.fail("the FMI 3.0 FMU declares no Model Exchange", pytrace=False)
    kwargs = dict(stop_time=20.0, output_interval=0.02, start_values=TURN, output=OUTPUTS)
    me = simulate_fmu(str(fmu3), fmi_type="ModelExchange", solver="CVode",
                      relative_tolerance=1e-8, **kwargs)
    cs = simulate_fmu(str(fmu3), fmi_type="CoSimulation", **kwargs)
    worst = max(np.max(np.abs(me[n] - cs[n])) for n in ("x", "y", "z", "u", "v", "r"))
    assert worst < 1e-6, worst


@pytest.fixture(scope="module")
def compiler() -> str:
    cc = shutil.which("cc") or shutil.which("gcc") or shutil.which("clang")
    if cc is None:
        pytest.fail("no C compiler (cc, gcc or clang) on PATH", pytrace=False)
    return cc


def test_the_official_header_lists_75_functions():
    assert len(functions_of_the_official_header()) == 75


def test_header_compiles_against_the_official_fmi3_headers(compiler, tmp_path):
    if not HEADER3.is_file():
        pytest.fail(f"{HEADER3} does not exist: run `make fmu` first", pytrace=False)
    lines = ['#include "fmi3Functions.h"', f'#include "{HEADER3.name}"', ""]
    for name in functions_of_the_official_header():
        lines.append(f"{name}TYPE* p_{name[4:]} = &{name};")
    source = tmp_path / "check_header3.c"
    source.write_text("\n".join(lines) + "\n")
    command = [compiler, "-std=c11", "-Wall", "-Wextra", "-Werror", "-pedantic",
               "-I", str(HEADERS), "-I", str(HEADER3.parent),
               "-c", str(source), "-o", str(tmp_path / "check_header3.o")]
    proc = subprocess.run(command, capture_output=True, text=True)
    assert proc.returncode == 0, f"{' '.join(command)}\n{proc.stderr}"
    text = HEADER3.read_text()
    assert "fmi2" not in text, "the FMI 3.0 header declares FMI 2.0 functions"


def test_the_library_in_the_fmu_exports_every_function(fmu3, tmp_path):
    library = (Path(fmpy.extract(str(fmu3), unzipdir=str(tmp_path)))
               / "binaries" / "x86_64-linux" / "amc_rov_iv.so")
    assert library.is_file()
    loaded = ctypes.CDLL(str(library))
    missing = [n for n in functions_of_the_official_header() if not hasattr(loaded, n)]
    assert missing == []


# --------------------------------------------------------------------------
# The controller's FMI 3.0 FMU (Co-Simulation only), from the same shared layer
# --------------------------------------------------------------------------

PID3 = REPO / "dist" / "amc_rov_pid_fmi3.fmu"
PID2 = REPO / "dist" / "amc_rov_pid.fmu"
PID_HEADER3 = REPO / "dist" / "amc_rov_pid_fmi3.h"


@pytest.fixture(scope="module")
def pid3() -> Path:
    if not PID3.is_file():
        pytest.fail(f"{PID3} does not exist: run `make fmu` first", pytrace=False)
    return PID3


def test_controller_validates_and_is_co_simulation_only(pid3):
    assert validate_fmu(str(pid3)) == []
    md = read_model_description(str(pid3))
    assert md.fmiVersion == "3.0" and md.modelExchange is None and md.coSimulation is not None


def test_controller_co_simulation_is_bit_identical_to_fmi2(pid3):
    md = read_model_description(str(PID2))
    outputs = [v.name for v in md.modelVariables if v.causality == "output"]
    kwargs = dict(stop_time=10.0, output_interval=0.1, output=outputs,
                  start_values={"z": 0.5, "psi": 0.3, "u": 0.1})
    r3 = simulate_fmu(str(pid3), **kwargs)
    r2 = simulate_fmu(str(PID2), **kwargs)
    for name in outputs:
        assert np.array_equal(r3[name], r2[name]), name
    assert r3["u1"][-1] != 0.0  # the controller acts on the error


def test_controller_header_compiles_against_the_official_fmi3_headers(compiler, tmp_path):
    if not PID_HEADER3.is_file():
        pytest.fail(f"{PID_HEADER3} does not exist: run `make fmu` first", pytrace=False)
    lines = ['#include "fmi3Functions.h"', f'#include "{PID_HEADER3.name}"', ""]
    lines += [f"{n}TYPE* p_{n[4:]} = &{n};" for n in functions_of_the_official_header()]
    source = tmp_path / "check_pid3.c"
    source.write_text("\n".join(lines) + "\n")
    command = [compiler, "-std=c11", "-Wall", "-Wextra", "-Werror", "-pedantic",
               "-I", str(HEADERS), "-I", str(PID_HEADER3.parent),
               "-c", str(source), "-o", str(tmp_path / "check_pid3.o")]
    proc = subprocess.run(command, capture_output=True, text=True)
    assert proc.returncode == 0, f"{' '.join(command)}\n{proc.stderr}"

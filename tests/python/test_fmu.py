"""Tests of the built FMU (dist/amc_rov_iv.fmu) through fmpy.

Shared fixtures (``fmu_path``, ``params``, ``manoeuvres``, ``make_slave`` ...)
are in conftest.py. Every test asserts numbers: the model description, the
paper's manoeuvres against analytic steady states, start values, agreement
with the independent numpy reference model, passivity and two instances.
"""

from __future__ import annotations

import math
import subprocess
import sys
from typing import Mapping

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.validation import validate_fmu

from amc_rov import reference_model as rm

SPEC_NAMES: dict[str, tuple[str, ...]] = {
    "input": rm.INPUT_NAMES,
    "output": rm.OUTPUT_NAMES,
    "parameter": rm.PARAMETER_NAMES,
}
"""The variable names of the specification, by causality."""


# --------------------------------------------------------------------------
# Helpers
# --------------------------------------------------------------------------

def finite_report(result: np.ndarray) -> list[str]:
    """Names of the result columns holding a NaN or an infinity."""
    return [n for n in result.dtype.names if not np.all(np.isfinite(result[n]))]


def kinetic_energy_proxy(params: Mapping[str, float], result: np.ndarray) -> np.ndarray:
    """0.5 m (u^2 + v^2 + w^2) per row."""
    return 0.5 * params["m"] * (result["u"] ** 2 + result["v"] ** 2 + result["w"] ** 2)


def ned_velocity(row) -> np.ndarray:
    """Ground velocity in NED, R(phi, theta, psi) [u, v, w], of one result row."""
    rot = rm.rotation_matrix_from_euler(row["phi"], row["theta"], row["psi"])
    return rot @ np.array([row["u"], row["v"], row["w"]])


def heave_speed(manoeuvres, params: Mapping[str, float], thrust: float) -> float:
    """Steady heave speed of the upright vehicle: T3 + (W - B) = -Z_w w - Z_ww w^2."""
    net_weight = params["g"] * (params["m"] - params["rho"] * params["volume"])
    return manoeuvres.quadratic_drag_speed(thrust + net_weight, params["Z_w"], params["Z_ww"])


def varying_inputs(t: float) -> dict[str, float]:
    """Time-varying inputs beyond the +-12 V limits, in a constant 3-D current."""
    return {
        "u1": 15.0 * math.sin(0.3 * t),
        "u2": 12.0 * math.cos(0.2 * t) + 3.0,
        "u3": 14.0 * math.sin(0.5 * t),
        "current_n": 0.2, "current_e": -0.1, "current_d": 0.05,
    }


@pytest.fixture(scope="module")
def manoeuvre_results(fmu_path, manoeuvres) -> dict[str, np.ndarray]:
    """The demo's manoeuvres, each run once through simulate_fmu with default parameters."""
    return {m.name: manoeuvres.simulate(fmu_path, m) for m in manoeuvres.MANOEUVRES}


def manoeuvre(manoeuvres, name: str):
    """The demo's manoeuvre of that name."""
    return next(m for m in manoeuvres.MANOEUVRES if m.name == name)


# --------------------------------------------------------------------------
# Validation and model description
# --------------------------------------------------------------------------

def test_validate_fmu_finds_no_problems(fmu_path):
    assert validate_fmu(str(fmu_path)) == []


def test_command_line_validate_finds_no_problems(fmu_path):
    proc = subprocess.run([sys.executable, "-m", "fmpy", "validate", str(fmu_path)],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, f"stdout:\n{proc.stdout}\nstderr:\n{proc.stderr}"
    assert "No problems found." in proc.stdout


def test_model_description_declares_both_interfaces(model_description):
    md = model_description
    assert md.fmiVersion == "2.0"
    me = md.modelExchange
    assert me is not None and me.modelIdentifier == "amc_rov_iv"
    assert me.providesDirectionalDerivative is True
    assert md.numberOfContinuousStates == 16
    assert md.numberOfEventIndicators == 0
    cs = md.coSimulation
    assert cs is not None
    assert cs.modelIdentifier == "amc_rov_iv"
    assert cs.canGetAndSetFMUstate is True
    assert cs.canSerializeFMUstate is True
    assert cs.canHandleVariableCommunicationStepSize is True


def test_every_variable_has_unit_and_description(model_description):
    variables = model_description.modelVariables
    assert len(variables) >= sum(len(names) for names in SPEC_NAMES.values())
    no_unit = [v.name for v in variables
               if v.type == "Real" and not (v.unit or (v.declaredType and v.declaredType.unit))]
    no_description = [v.name for v in variables if not (v.description or "").strip()]
    assert no_unit == [], f"variables without a unit: {no_unit}"
    assert no_description == [], f"variables without a description: {no_description}"


@pytest.mark.parametrize("causality", sorted(SPEC_NAMES))
def test_every_name_of_the_spec_is_present(model_description, causality):
    declared = {v.name: v for v in model_description.modelVariables}
    missing = [n for n in SPEC_NAMES[causality] if n not in declared]
    assert missing == [], f"{causality}s missing: {missing}"
    wrong = {n: declared[n].causality for n in SPEC_NAMES[causality]
             if declared[n].causality != causality or declared[n].type != "Real"}
    assert wrong == {}, f"not Real {causality}s: {wrong}"


# --------------------------------------------------------------------------
# Manoeuvres through simulate_fmu
# --------------------------------------------------------------------------

@pytest.mark.parametrize("name", ["surge", "turn", "dive", "drift"])
def test_manoeuvre_runs_with_finite_results(manoeuvres, manoeuvre_results, name):
    m = manoeuvre(manoeuvres, name)
    result = manoeuvre_results[name]
    n_rows = round(m.stop_time / manoeuvres.DEFAULT_STEP) + 1
    assert len(result) == n_rows
    assert result["time"][0] == 0.0
    assert result["time"][-1] == pytest.approx(m.stop_time, abs=1e-9)
    assert set(rm.OUTPUT_NAMES) <= set(result.dtype.names)
    assert finite_report(result) == []


def test_turn_to_starboard_is_steady(manoeuvres, manoeuvre_results):
    """Port thruster 1 stronger than starboard 2 -> positive yaw rate, constant at the end."""
    result = manoeuvre_results["turn"]
    tail = result["r"][result["time"] >= 50.0]
    assert tail.min() > 0.0, f"r over the last 10 s: {tail.min()} .. {tail.max()} rad/s"
    assert np.ptp(tail) < 1e-6 * tail.mean()


def test_dive_sinks_at_the_analytic_heave_speed(manoeuvres, manoeuvre_results, params):
    """Upright heave with u3 on and off: T3 + (W - B) = -Z_w w - Z_ww w^2."""
    result = manoeuvre_results["dive"]
    w_on = heave_speed(manoeuvres, params, params["t3_k_fwd"] * 12.0)
    w_off = heave_speed(manoeuvres, params, 0.0)
    at = {t: np.argmin(np.abs(result["time"] - t)) for t in (20.0, 40.0)}
    assert result["w"][at[20.0]] == pytest.approx(w_on, rel=1e-6)
    assert result["w"][at[40.0]] == pytest.approx(w_off, rel=1e-6)
    assert result["z"][at[20.0]] > 0.9 * 20.0 * w_on


def test_drift_moves_with_the_current(manoeuvre_results, manoeuvres, params):
    """Thrusters off: horizontal ground velocity -> current, vertical -> sinking speed."""
    last = manoeuvre_results["drift"][-1]
    velocity = ned_velocity(last)
    assert velocity[0] == pytest.approx(0.3, abs=1e-6)
    assert velocity[1] == pytest.approx(0.0, abs=1e-6)
    assert velocity[2] == pytest.approx(heave_speed(manoeuvres, params, 0.0), rel=1e-6)


@pytest.mark.parametrize("neutral, gain, tolerance", [
    (False, 1.0, dict(rel=0.02)),
    (True, 1.0, dict(abs=1e-6)),
    (False, 2.0, dict(rel=0.02)),
    (True, 2.0, dict(abs=1e-6)),
], ids=["default", "neutral", "default-2x-gain", "neutral-2x-gain"])
def test_surge_speed_matches_analytic_root(fmu_path, manoeuvres, params, neutral_volume,
                                           neutral, gain, tolerance):
    """u(60 s) of the full-voltage surge against k1 12 + k2 12 = -X_u u - X_uu u^2.

    The default vehicle is slightly heavy (it sinks and pitches a little: 2 %);
    with volume = m / rho (W = B) the straight run is exact (1e-6). ``gain``
    scales t1_k_fwd and t2_k_fwd together (one alone would turn the vehicle).
    """
    overrides = {}
    if neutral:
        overrides["volume"] = neutral_volume
    if gain != 1.0:
        overrides.update(t1_k_fwd=gain * params["t1_k_fwd"], t2_k_fwd=gain * params["t2_k_fwd"])
    changed = {**params, **overrides}
    expected = manoeuvres.analytic_surge_speed(changed)
    thrust = 12.0 * (changed["t1_k_fwd"] + changed["t2_k_fwd"])
    assert thrust + changed["X_u"] * expected + changed["X_uu"] * expected**2 == pytest.approx(
        0.0, abs=1e-9)
    if gain != 1.0:  # the change must matter more than the tolerance
        assert abs(expected / manoeuvres.analytic_surge_speed(params) - 1.0) > 0.1

    result = manoeuvres.simulate(fmu_path, manoeuvre(manoeuvres, "surge"), start_values=overrides)
    u_end = float(result["u"][-1])
    assert u_end == pytest.approx(expected, **tolerance), (
        f"u(60 s) = {u_end:.9f} m/s, analytic root {expected:.9f} m/s")


# --------------------------------------------------------------------------
# Start values
# --------------------------------------------------------------------------

def test_start_values_are_the_initial_condition(fmu_path, manoeuvres, params):
    """x, z, psi, u, r set through simulate_fmu's start_values are the state at t = 0."""
    start = {"x": 1.5, "z": 2.0, "psi": 0.7, "u": 0.3, "r": 0.1}
    coast = manoeuvres.Manoeuvre("coast", "coasting, no inputs", 1.0, ((0.0, {}),))
    result = manoeuvres.simulate(fmu_path, coast, start_values=start)
    first = result[0]
    for name in rm.OUTPUT_NAMES:
        assert first[name] == pytest.approx(start.get(name, 0.0), abs=1e-12), name
    # The vehicle leaves along the initial heading (not north) ...
    dx, dy = result["x"][1] - 1.5, result["y"][1]
    assert math.atan2(dy, dx) == pytest.approx(0.7, abs=0.01)
    # ... and the whole second matches the reference model started from there.
    reference = rm.simulate(params, 1.0, manoeuvres.DEFAULT_STEP, initial=start)
    diffs = rm.compare_results(reference, result)
    assert max(diffs.values()) <= 1e-9, diffs


# --------------------------------------------------------------------------
# Agreement with the independent reference model
# --------------------------------------------------------------------------

def test_agrees_with_the_reference_model(fmu_path, make_slave, params, step_schedule):
    """40 s, saturating inputs, 3-D current, steps alternating 0.01 / 0.037 / 0.1 s."""
    steps = step_schedule(40.0, (0.01, 0.037, 0.1))
    assert steps.sum() == pytest.approx(40.0, abs=1e-9)
    initial = rm.load_start_values(fmu_path)

    fmu_result = make_slave("compared").run(steps, varying_inputs)
    reference = rm.simulate(params, 40.0, steps, varying_inputs, initial=initial)

    assert len(fmu_result) == len(reference) == len(steps) + 1
    np.testing.assert_allclose(fmu_result["time"], reference["time"], rtol=0, atol=1e-12)
    diffs = rm.compare_results(reference, fmu_result)
    worst = max(diffs, key=diffs.get)
    report = ", ".join(f"{n} {d:.2e}" for n, d in diffs.items())
    assert diffs[worst] <= 1e-6, f"max |FMU - reference| = {diffs[worst]:.3e} in {worst}; {report}"
    # The comparison covers saturation: thrust 1 came close to its limit.
    assert fmu_result["T1"].max() > 0.95 * 12.0 * params["t1_k_fwd"]


# --------------------------------------------------------------------------
# Passivity and instances
# --------------------------------------------------------------------------

def test_kinetic_energy_decays_without_inputs(make_slave, params, neutral_volume, step_schedule):
    """W = B, no thrust, no current: an initial motion dies out (damping is dissipative)."""
    start = {"volume": neutral_volume, "u": 0.8, "v": -0.3, "w": 0.2,
             "p": 0.5, "q": -0.4, "r": 1.0}
    result = make_slave("coasting").run(step_schedule(30.0, (0.05,)), start_values=start)
    energy = kinetic_energy_proxy(params, result)
    assert energy[0] == pytest.approx(0.5 * params["m"] * (0.8**2 + 0.3**2 + 0.2**2), rel=1e-12)
    assert energy[-1] < 0.01 * energy[0], f"E(30 s) / E(0) = {energy[-1] / energy[0]:.3e}"


def test_two_instances_run_independently(make_slave):
    """Two slaves of the same extracted FMU, stepped in turn, match a solo run exactly."""
    surge = {"u1": 12.0, "u2": 12.0}
    dive = {"u3": 12.0}
    first, second = make_slave("rov_a"), make_slave("rov_b")
    first.initialize(inputs=surge)
    second.initialize(inputs=dive)
    for _ in range(200):
        first.step(0.05)
        second.step(0.05)
    a = dict(zip(rm.OUTPUT_NAMES, first.get(rm.OUTPUT_NAMES)))
    b = dict(zip(rm.OUTPUT_NAMES, second.get(rm.OUTPUT_NAMES)))
    assert a["x"] > 1.0 and abs(a["y"]) < 1e-9
    assert b["z"] > 1.0 and abs(b["x"]) < 1e-9

    solo = make_slave("rov_solo")
    solo.initialize(inputs=surge)
    for _ in range(200):
        solo.step(0.05)
    alone = dict(zip(rm.OUTPUT_NAMES, solo.get(rm.OUTPUT_NAMES)))
    assert a == alone


def test_simulate_fmu_holds_the_dive_input_until_the_switch(fmu_path, manoeuvres, params):
    """The dive's input table: u3 held at 12 V up to 20 s, 0 right after (no ramp).

    T3 lags with t3_tau, so 1 s after the switch it is below 1 % of its steady
    value; a linear ramp of u3 from 20 s to 40 s would still give 95 %.
    """
    table = manoeuvre(manoeuvres, "dive").input_table()
    assert list(table["time"]) == [0.0, 20.0, 20.0, 40.0]
    result = simulate_fmu(str(fmu_path), fmi_type="CoSimulation", stop_time=40.0,
                          output_interval=0.05, input=table, output=["T3"])
    at = {t: np.argmin(np.abs(result["time"] - t)) for t in (20.0, 21.0)}
    steady = 12.0 * params["t3_k_fwd"]
    assert result["T3"][at[20.0]] == pytest.approx(steady, rel=1e-6)
    assert abs(result["T3"][at[21.0]]) < 0.01 * steady

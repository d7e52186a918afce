"""The plant as FMI 2.0 Model Exchange, integrated by fmpy's own solvers.

The reference for every comparison is the same FMU in Co-Simulation with its
internal RK4 at h_max = 1 ms (global error ~1e-11 on these runs, far below
every bound here), fed the same piecewise-constant inputs.

* CVode: the difference to Co-Simulation shrinks with the relative tolerance
  (the bounds are the measured differences with a stated margin);
* explicit Euler (fmpy steps once per output interval): first-order
  convergence, the error halves when the step halves;
* a 10-minute CVode run keeps the quaternion at unit norm within 1e-6 (the
  norm-stabilizing term of the quaternion rate; measured 4e-9);
* inputs that step during the run (fmpy's input events) give the same
  trajectory as Co-Simulation with the same steps;
* ``fmpy.validate`` finds nothing to report.
"""

from __future__ import annotations

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.validation import validate_fmu

STATES = ["x", "y", "z", "u", "v", "w", "p", "q", "r", "T1", "T2", "T3"]
"""Outputs compared between the interfaces (the angles are compared wrapped)."""

ANGLES = ["phi", "theta", "psi"]

MANOEUVRE = {
    # saturating surge thruster, differential turn, vertical thruster in
    # reverse, a 3-D current
    "u1": 15.0,
    "u2": 4.0,
    "u3": -6.0,
    "current_n": 0.2,
    "current_e": -0.1,
    "current_d": 0.03,
}


def max_difference(a, b, names=STATES + ANGLES) -> float:
    worst = 0.0
    for n in names:
        d = a[n] - b[n]
        if n in ANGLES:
            d = np.angle(np.exp(1j * d))
        worst = max(worst, float(np.max(np.abs(d))))
    return worst


@pytest.fixture(scope="module")
def reference(fmu_path):
    """Co-Simulation with h_max = 1 ms, 60 s, outputs every 10 ms."""
    return simulate_fmu(
        str(fmu_path),
        fmi_type="CoSimulation",
        start_values=dict(MANOEUVRE, h_max=0.001),
        stop_time=60.0,
        output_interval=0.01,
        output=STATES + ANGLES,
    )


def model_exchange(fmu_path, **kwargs):
    return simulate_fmu(
        str(fmu_path),
        fmi_type="ModelExchange",
        start_values=kwargs.pop("start_values", MANOEUVRE),
        output=kwargs.pop("output", STATES + ANGLES),
        **kwargs,
    )


def test_fmpy_validates_the_fmu_with_both_interfaces(fmu_path, model_description):
    assert model_description.modelExchange is not None
    assert model_description.coSimulation is not None
    assert model_description.numberOfContinuousStates == 16
    assert model_description.modelExchange.providesDirectionalDerivative
    assert validate_fmu(str(fmu_path)) == []


# Measured max |ME − CS| over the 60 s manoeuvre (position dominates):
# 8.0e-5 at rtol 1e-6, 1.2e-6 at 1e-8, 3.0e-8 at 1e-10. The bounds allow a
# factor 5 over the measurement (CVode's error control is not exact).
@pytest.mark.parametrize("rtol, bound", [(1e-6, 4e-4), (1e-8, 6e-6), (1e-10, 1.5e-7)])
def test_cvode_agrees_with_cosimulation_within_its_tolerance(fmu_path, reference, rtol, bound):
    me = model_exchange(fmu_path, solver="CVode", relative_tolerance=rtol,
                        stop_time=60.0, output_interval=0.01)
    assert len(me) == len(reference)
    difference = max_difference(me, reference)
    print(f"rtol {rtol:g}: max |ME - CS| = {difference:.3g}")
    assert difference <= bound


def test_cvode_error_shrinks_with_its_tolerance(fmu_path, reference):
    errors = [
        max_difference(
            model_exchange(fmu_path, solver="CVode", relative_tolerance=rtol,
                           stop_time=60.0, output_interval=0.01),
            reference,
        )
        for rtol in (1e-6, 1e-8, 1e-10)
    ]
    # Two decades of tolerance buy more than one decade of accuracy each.
    assert errors[0] / errors[1] > 10 and errors[1] / errors[2] > 10, errors


def test_explicit_euler_converges_at_first_order(fmu_path):
    """fmpy's Euler takes one step per output interval."""
    stop = 20.0
    reference = simulate_fmu(
        str(fmu_path), fmi_type="CoSimulation", start_values=dict(MANOEUVRE, h_max=0.001),
        stop_time=stop, output_interval=0.004, output=STATES,
    )
    errors = []
    for h in (0.004, 0.002, 0.001):
        me = model_exchange(fmu_path, solver="Euler", step_size=h, stop_time=stop,
                            output_interval=h, output=STATES)
        every = int(round(0.004 / h))
        errors.append(max_difference(me[::every], reference, STATES))
    ratios = [errors[0] / errors[1], errors[1] / errors[2]]
    print("Euler errors", errors, "ratios", ratios)
    # Measured: 1.93e-2, 9.62e-3, 4.80e-3 (ratios 2.008, 2.004).
    assert all(1.9 < r < 2.1 for r in ratios), ratios
    assert errors[-1] < 1e-2


def test_ten_minutes_of_cvode_keep_the_quaternion_at_unit_norm(fmu_path):
    quaternion = ["quat_w", "quat_x", "quat_y", "quat_z"]
    me = model_exchange(fmu_path, solver="CVode", relative_tolerance=1e-8,
                        stop_time=600.0, output_interval=0.1, output=quaternion + ["psi", "r"])
    q = np.stack([me[n] for n in quaternion])
    drift = float(np.max(np.abs(np.linalg.norm(q, axis=0) - 1.0)))
    print(f"max | |q| - 1 | over 600 s: {drift:.3g}")
    # The vehicle really turns (so the quaternion moves all the time).
    assert np.mean(np.abs(me["r"][100:])) > 0.3
    assert drift <= 1e-6


def test_inputs_that_step_during_the_run_match_cosimulation(fmu_path):
    """Piecewise-constant voltages and current through fmpy's input
    mechanism; CS holds inputs over communication steps that meet the
    switching times exactly, so both see the same input history."""
    names = ["u1", "u2", "u3", "current_n", "current_e", "current_d"]
    rows = [
        (0.0, 12.0, 12.0, 3.0, 0.0, 0.0, 0.0),
        (10.0, -8.0, 6.0, -12.0, 0.1, 0.2, 0.0),
        (20.0, 5.0, -5.0, 9.0, -0.2, 0.0, 0.05),
    ]
    # fmpy's inputs are linear between rows; a repeated time makes a step.
    table = []
    for k, row in enumerate(rows):
        if k:
            table.append((row[0],) + rows[k - 1][1:])
        table.append(row)
    signals = np.array(table, dtype=[("time", np.float64)] + [(n, np.float64) for n in names])
    stop = 30.0
    cs = simulate_fmu(str(fmu_path), fmi_type="CoSimulation", start_values={"h_max": 0.001},
                      input=signals, stop_time=stop, output_interval=0.01, output=STATES + ANGLES)
    me = simulate_fmu(str(fmu_path), fmi_type="ModelExchange", solver="CVode",
                      relative_tolerance=1e-10, input=signals, stop_time=stop,
                      output_interval=0.01, output=STATES + ANGLES, record_events=False)
    assert np.array_equal(me["time"], cs["time"])
    # Compare away from the switching instants, where the two importers
    # sample the step on different sides.
    keep = np.ones(len(cs), dtype=bool)
    for t_switch in (10.0, 20.0):
        keep &= np.abs(cs["time"] - t_switch) > 0.015
    difference = max_difference(me[keep], cs[keep])
    print(f"stepped inputs: max |ME - CS| = {difference:.3g}")
    assert difference <= 1.5e-7

"""Closed-loop missions (issue 6): metrics, the two co-simulation backends, the four missions.

* metric functions of amc_rov.missions on synthetic signals with analytic answers;
* the SSP machinery of amc_rov.closed_loop on a system of two coupled *plant* FMUs (needs
  only dist/amc_rov_iv.fmu): parameter bindings, start values, Jacobi transfer, and fmpy
  bit-identical to libcosim;
* the four missions flown through fmpy from dist/rov_closed_loop.ssp with their metrics
  bounded (each bound documented where it is asserted), and fmpy against libcosim on the dive.

Run:  .venv/bin/python -m pytest -q tests/python/test_missions.py
"""

from __future__ import annotations

import math
import os
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "python"))

from amc_rov import closed_loop  # noqa: E402
from amc_rov import missions as ms  # noqa: E402

PLANT = REPO / "dist" / "amc_rov_iv.fmu"
CONTROLLER = REPO / "dist" / "amc_rov_pid.fmu"
# the packaged system; AMC_ROV_SSP points elsewhere (e.g. an archive packed by hand with
# amc_rov.closed_loop.pack_ssp while the Rust packager is not there yet)
SSP = Path(os.environ.get("AMC_ROV_SSP", REPO / "dist" / "rov_closed_loop.ssp"))
SSD = REPO / "ssp" / "SystemStructure.ssd"


# --------------------------------------------------------------------------
# Metrics on synthetic signals
# --------------------------------------------------------------------------

def test_settling_time_of_a_first_order_step():
    # y = 1 - exp(-t/tau) leaves the 2 % band for good at t = tau ln 50
    tau, dt = 2.0, 1e-3
    t = np.arange(0, 30, dt)
    y = 1 - np.exp(-t / tau)
    assert ms.settling_time(t, y, 1.0) == pytest.approx(tau * math.log(50), abs=dt)
    # absolute band 0.1: t = tau ln 10
    assert ms.settling_time(t, y, 1.0, band=0.1) == pytest.approx(tau * math.log(10), abs=dt)
    assert math.isnan(ms.settling_time(t[:100], y[:100], 1.0))  # never settles
    assert ms.settling_time(t, np.ones_like(t), 1.0, band=0.01) == 0.0  # always inside


def test_overshoot_of_a_second_order_step():
    zeta, wn, dt = 0.5, 2.0, 1e-4
    t = np.arange(0, 20, dt)
    wd = wn * math.sqrt(1 - zeta ** 2)
    y = 1 - np.exp(-zeta * wn * t) * (np.cos(wd * t) + zeta / math.sqrt(1 - zeta ** 2) * np.sin(wd * t))
    expected = 100 * math.exp(-math.pi * zeta / math.sqrt(1 - zeta ** 2))  # 16.3 %
    assert ms.overshoot(y, 1.0) == pytest.approx(expected, rel=1e-6)
    assert ms.overshoot(2 - y, 1.0, y0=2.0) == pytest.approx(expected, rel=1e-6)  # downwards step
    assert ms.overshoot(1 - np.exp(-t), 1.0) == 0.0  # monotonic: none


def test_steady_state_error_and_error_after():
    t = np.linspace(0, 100, 10001)
    y = 1.9 + 0.01 * np.sin(2 * np.pi * t)  # whole periods in the window: mean 1.9
    assert ms.steady_state_error(t, y, 2.0, window=10) == pytest.approx(0.1, abs=1e-4)
    assert ms.max_abs_error_after(t, y, 2.0, 50.0) == pytest.approx(0.11, abs=1e-6)
    assert math.isnan(ms.max_abs_error_after(t, y, 2.0, math.nan))
    psi = np.full_like(t, math.pi - 0.01)  # target -pi + 0.01: 0.02 rad apart across the cut
    assert ms.steady_state_error(t, psi, -math.pi + 0.01, angle=True) == pytest.approx(0.02, abs=1e-12)


def test_wrap_angle():
    assert ms.wrap_angle(3 * math.pi / 2) == pytest.approx(-math.pi / 2)
    assert ms.wrap_angle(-math.pi) == pytest.approx(math.pi)
    assert ms.wrap_angle(math.pi) == pytest.approx(math.pi)


def test_distance_to_path():
    path = [(0, 0), (10, 0), (10, 2)]
    px = np.array([5.0, 12.0, -3.0, 10.0, 9.0])
    py = np.array([1.0, 1.0, 4.0, 1.0, 1.0])
    d = ms.distance_to_path(px, py, path)
    np.testing.assert_allclose(d, [1.0, 2.0, 5.0, 0.0, 1.0], atol=1e-12)
    # a sinusoidal weave of amplitude A about a straight leg: RMS A / sqrt(2), max A
    s = np.linspace(0, 10, 100001)
    weave = 0.3 * np.sin(2 * np.pi * s / 2.5)
    d = ms.distance_to_path(s, weave, [(0, 0), (10, 0)])
    assert ms.rms(d) == pytest.approx(0.3 / math.sqrt(2), rel=1e-4)
    assert d.max() == pytest.approx(0.3, rel=1e-9)


def test_waypoints_reached_and_mission_time():
    a = np.linspace(0, 2 * np.pi, 1000)
    x, y = 5 * np.cos(a), 5 * np.sin(a)  # a circle of radius 5
    reached = ms.waypoints_reached(x, y, [(5, 0, 1), (0, 5.4, 1), (0, 5.6, 1), (0, 0, 1)], radius=0.5)
    assert reached == [True, True, False, False]
    t = np.arange(10) * 0.5
    idx = np.array([0, 0, 1, 1, 2, 3, 3, 3, 3, 3])
    assert ms.mission_time(t, idx, 3) == 2.5
    assert math.isnan(ms.mission_time(t, idx, 4))


def test_energy_and_effort_definitions():
    t = np.linspace(0, 10, 1001)
    ones = np.ones_like(t)
    # T1 = T2 = 2 N at u = 0.5 m/s, T3 = -1 N at w = 0.2 m/s: |1| + |1| + |-0.2| = 2.2 W for 10 s
    e = ms.energy(t, [2 * ones, 2 * ones, -ones], [0.5 * ones, 0.5 * ones, 0.2 * ones])
    assert e == pytest.approx(22.0, rel=1e-12)
    # a ramp T = t at u = 1: the trapezoidal rule is exact, 50 J
    assert ms.energy(t, [t, 0 * t, 0 * t], [ones, ones, ones]) == pytest.approx(50.0, rel=1e-12)
    # opposite signs of thrust and speed still cost energy (|T v|)
    assert ms.energy(t, [-2 * ones, 0 * t, 0 * t], [0.5 * ones, ones, ones]) == pytest.approx(10.0)
    # held commands: 3 V for 10 s -> 90 V^2 s; sin^2 over whole periods -> half of the square
    assert ms.effort(t, [3 * ones, 0 * t, 0 * t]) == pytest.approx(90.0, rel=1e-12)
    assert ms.effort(t, [12 * np.sin(2 * np.pi * t), 0 * t, 0 * t]) == pytest.approx(720.0, rel=1e-9)
    zero = 0 * t
    table = pd.DataFrame({"time": t, "T1": 2 * ones, "T2": 2 * ones, "T3": -ones, "u": 0.5 * ones,
                          "v": zero, "w": 0.2 * ones, "p": zero, "q": zero, "r": zero,
                          "u1": 3 * ones, "u2": zero, "u3": zero})
    assert ms.energy_and_effort(table) == pytest.approx({"energy_J": 22.0, "effort_V2s": 90.0})
    # Turning on the spot (u = 0, r = 1 rad/s) with T1 = -T2 = 1 N: each side thruster's mount
    # moves along its axis at 0.095 m/s (port forward, starboard backward), 0.19 W in all.
    spin = table.assign(T1=ones, T2=-ones, T3=zero, u=zero, w=zero, r=ones)
    assert ms.energy_and_effort(spin)["energy_J"] == pytest.approx(1.9, rel=1e-12)


def test_thruster_geometry_is_the_plant_fmus(model_description):
    """The energy metric's thruster positions and directions are the plant FMU's defaults."""
    starts = {v.name: v.start for v in model_description.modelVariables}
    for i, ((x, y, z), (dx, dy, dz)) in enumerate(ms.THRUSTERS, start=1):
        got = [float(starts[f"t{i}_{k}"]) for k in ("x", "y", "z", "dx", "dy", "dz")]
        assert got == [x, y, z, dx, dy, dz], f"thruster {i}"


def test_waypoint_string_and_paths():
    assert ms.waypoint_string([(0, 0, 1.5), (10, 2.25, 1.5)]) == "0,0,1.5;10,2.25,1.5"
    survey = ms.MISSIONS["survey"]
    xs = sorted({w[0] for w in survey.waypoints})
    ys = sorted({w[1] for w in survey.waypoints})
    assert xs == [0.0, 10.0] and ys == [0.0, 2.0, 4.0, 6.0]  # 10 m x 6 m, legs along north
    assert all(w[2] == 1.5 for w in survey.waypoints)
    assert survey.planned_path()[0] == (0.0, 0.0)
    assert survey.start_values()["controller"]["waypoints"].count(";") == len(survey.waypoints) - 1


# --------------------------------------------------------------------------
# The SSP machinery on two coupled plants (no controller needed)
# --------------------------------------------------------------------------

TWO_PLANTS = """<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription version="1.0" name="two_plants"
    xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
    xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"
    xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues"
    xmlns:osp="https://opensimulationplatform.com/xsd/OspSystemStructure-2.0">
  <ssd:System name="two_plants">
    <ssd:Elements>
      <ssd:Component name="a" source="resources/amc_rov_iv.fmu">
        <ssd:Connectors>
          <ssd:Connector name="u2" kind="input"><ssc:Real/></ssd:Connector>
          <ssd:Connector name="x" kind="output"><ssc:Real/></ssd:Connector>
          <ssd:Connector name="T2" kind="output"><ssc:Real/></ssd:Connector>
        </ssd:Connectors>
        <ssd:ParameterBindings><ssd:ParameterBinding><ssd:ParameterValues>
          <ssv:ParameterSet version="1.0" name="bound"><ssv:Parameters>
            <ssv:Parameter name="current_e"><ssv:Real value="0.1"/></ssv:Parameter>
            <ssv:Parameter name="u3"><ssv:Real value="6"/></ssv:Parameter>
            <ssv:Parameter name="m"><ssv:Real value="3.5"/></ssv:Parameter>
            <ssv:Parameter name="solver"><ssv:Integer value="1"/></ssv:Parameter>
            <ssv:Parameter name="parameter_file"><ssv:String value=""/></ssv:Parameter>
          </ssv:Parameters></ssv:ParameterSet>
        </ssd:ParameterValues></ssd:ParameterBinding></ssd:ParameterBindings>
      </ssd:Component>
      <ssd:Component name="b" source="resources/amc_rov_iv.fmu">
        <ssd:Connectors>
          <ssd:Connector name="u1" kind="input"><ssc:Real/></ssd:Connector>
          <ssd:Connector name="u2" kind="input"><ssc:Real/></ssd:Connector>
          <ssd:Connector name="T1" kind="output"><ssc:Real/></ssd:Connector>
        </ssd:Connectors>
      </ssd:Component>
    </ssd:Elements>
    <ssd:Connections>
      <ssd:Connection startElement="a" startConnector="x" endElement="b" endConnector="u1"/>
      <ssd:Connection startElement="a" startConnector="T2" endElement="b" endConnector="u2"/>
      <ssd:Connection startElement="b" startConnector="T1" endElement="a" endConnector="u2"/>
    </ssd:Connections>
  </ssd:System>
  <ssd:DefaultExperiment startTime="0" stopTime="5">
    <ssd:Annotations><ssc:Annotation type="com.opensimulationplatform">
      <osp:Algorithm><osp:FixedStepAlgorithm baseStepSize="0.02"/></osp:Algorithm>
    </ssc:Annotation></ssd:Annotations>
  </ssd:DefaultExperiment>
</ssd:SystemStructureDescription>
"""


@pytest.fixture(scope="module")
def two_plants(tmp_path_factory) -> Path:
    if not PLANT.is_file():
        pytest.fail(f"{PLANT} does not exist: run `make fmu` first", pytrace=False)
    d = tmp_path_factory.mktemp("two_plants")
    (d / "SystemStructure.ssd").write_text(TWO_PLANTS)
    return closed_loop.pack_ssp(d / "SystemStructure.ssd", {"resources/amc_rov_iv.fmu": PLANT}, d / "two.ssp")


def test_read_system_of_the_project_ssd():
    s = closed_loop.read_system(SSD)
    assert [c.name for c in s.components] == ["plant", "controller"]
    assert s.component("plant").source == "resources/amc_rov_iv.fmu"
    assert s.component("controller").source == "resources/amc_rov_pid.fmu"
    wired = {(c.start_element, c.start_connector, c.end_element, c.end_connector) for c in s.connections}
    state = ["x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r"]
    assert wired == ({("plant", n, "controller", n) for n in state}
                     | {("controller", n, "plant", n) for n in ("u1", "u2", "u3")})
    assert s.step_size == 0.02 and s.start_time == 0.0
    assert s.component("controller").bindings["guidance"] == ("Integer", 0)
    assert s.component("plant").bindings["current_e"] == ("Real", 0.0)


def test_project_ssd_is_valid_ssp_1_0():
    from lxml import etree
    from fmpy.ssp.ssd import validate_tree

    validate_tree(etree.parse(str(SSD)).getroot(), "SystemStructureDescription.xsd")


def test_two_plants_fmpy_equals_libcosim_bit_for_bit(two_plants):
    start = {"a": {"u1": 12.0, "x": 0.5}, "b": {"u3": -3.0, "current_n": 0.2}}
    f = closed_loop.simulate_fmpy(two_plants, start)
    c = closed_loop.simulate_libcosim(two_plants, start)
    assert len(f) == 251 and f["time"].iloc[-1] == 5.0  # DefaultExperiment stop, OSP step
    assert list(f.columns) == list(c.columns)
    diff = closed_loop.max_difference(f, c)
    assert max(diff.values()) == 0.0, diff
    # the Jacobi initialization hands a's start x = 0.5 to b.u1 before the first step:
    # b's thruster 1 pushes during step 0 (T1 > 0 at t = h)
    assert f["b.T1"].iloc[1] > 0.0
    # a.T2 is 0 at t = h: a.u2 came from b.T1, which was 0 at t = 0
    assert f["a.T2"].iloc[1] == 0.0 and f["a.T2"].iloc[2] > 0.0


def test_bindings_are_applied_and_start_values_override_them(two_plants):
    bound = closed_loop.simulate_fmpy(two_plants, {}, stop_time=1.0)
    explicit = closed_loop.simulate_fmpy(two_plants, {"a": {"current_e": 0.1, "u3": 6.0, "m": 3.5}}, stop_time=1.0)
    assert max(closed_loop.max_difference(bound, explicit).values()) == 0.0
    overridden = closed_loop.simulate_fmpy(two_plants, {"a": {"current_e": 0.0, "u3": 0.0}}, stop_time=1.0)
    assert bound["a.z"].iloc[-1] > overridden["a.z"].iloc[-1] + 0.01  # u3 = 6 V dives
    cosim = closed_loop.simulate_libcosim(two_plants, {"a": {"current_e": 0.0, "u3": 0.0}}, stop_time=1.0)
    assert max(closed_loop.max_difference(overridden, cosim).values()) == 0.0


def test_libcosim_accepts_a_directory_and_the_ssd_file(two_plants, tmp_path):
    import zipfile

    zipfile.ZipFile(two_plants).extractall(tmp_path)
    a = closed_loop.simulate_libcosim(two_plants, {}, stop_time=0.5)
    b = closed_loop.simulate_libcosim(tmp_path, {}, stop_time=0.5)
    c = closed_loop.simulate_libcosim(tmp_path / "SystemStructure.ssd", {}, stop_time=0.5)
    d = closed_loop.simulate_fmpy(tmp_path, {}, stop_time=0.5)
    for other in (b, c, d):
        assert max(closed_loop.max_difference(a, other).values()) == 0.0


def test_missions_run_with_a_python_stand_in_controller(tmp_path):
    """The project SSD through the fmpy master with the controller replaced by Python code.

    Needs only the plant FMU: exercises the mission definitions, the start values of both
    components (String waypoints, Integer modes) and the tables before the controller FMU
    exists. The stand-in's gains are guesses; only the plumbing is asserted.
    """
    if not PLANT.is_file():
        pytest.fail(f"{PLANT} does not exist: run `make fmu` first", pytrace=False)
    archive = closed_loop.pack_ssp(SSD, {"resources/amc_rov_iv.fmu": PLANT}, tmp_path / "dev.ssp")
    dive = ms.MISSIONS["dive"]
    t = closed_loop.simulate_fmpy(archive, dive.start_values(), stop_time=20.0,
                                  substitutes={"controller": ms.stand_in_controller()})
    assert len(t) == 1001 and t["z"].iloc[-1] > 1.5 and (t["z_d"].iloc[1:] == 2.0).all()
    assert (t[["u1", "u2", "u3"]].iloc[0] == 0).all() and t["u3"].iloc[1] == 12.0
    station = ms.MISSIONS["station"]
    t = closed_loop.simulate_fmpy(archive, station.start_values(), stop_time=30.0,
                                  substitutes={"controller": ms.stand_in_controller()})
    assert t["waypoint_index"].iloc[-1] == 1 and t["waypoint_index"].dtype.kind == "i"
    assert np.hypot(t["x"].iloc[-1] - 2.0, t["y"].iloc[-1]) < 0.5


def test_unknown_names_are_refused(two_plants):
    with pytest.raises(KeyError, match="nope"):
        closed_loop.simulate_fmpy(two_plants, {"a": {"nope": 1.0}}, stop_time=0.1)
    with pytest.raises(KeyError, match="ghost"):
        closed_loop.simulate_libcosim(two_plants, {"ghost": {"x": 1.0}}, stop_time=0.1)


# --------------------------------------------------------------------------
# The four missions through the packaged closed loop
# --------------------------------------------------------------------------

@pytest.fixture(scope="module")
def ssp() -> str:
    for f, how in ((PLANT, "run `make fmu`"), (CONTROLLER, "build the controller FMU"),
                   (SSP, "package it from ssp/SystemStructure.ssd and the two FMUs")):
        if not f.is_file():
            pytest.fail(f"{f} does not exist: {how} first", pytrace=False)
    return str(SSP)


def test_packaged_system_is_up_to_date(ssp):
    """dist/rov_closed_loop.ssp holds this checkout's SSD and the two FMUs of dist/, byte for byte."""
    import zipfile

    with zipfile.ZipFile(ssp) as zf:
        names = set(zf.namelist())
        assert {"SystemStructure.ssd", "resources/amc_rov_iv.fmu", "resources/amc_rov_pid.fmu"} <= names
        assert zf.read("SystemStructure.ssd") == SSD.read_bytes(), "stale SSD in the archive: repackage"
        assert zf.read("resources/amc_rov_iv.fmu") == PLANT.read_bytes(), "stale plant FMU in the archive"
        assert zf.read("resources/amc_rov_pid.fmu") == CONTROLLER.read_bytes(), "stale controller FMU"


@pytest.fixture(scope="module")
def flown(ssp) -> dict[str, pd.DataFrame]:
    return {name: ms.run(m, ssp, backend="fmpy") for name, m in ms.MISSIONS.items()}


@pytest.fixture(scope="module")
def metrics(flown) -> dict[str, dict[str, float]]:
    result = {name: ms.MISSIONS[name].evaluate(t) for name, t in flown.items()}
    print("\n" + ms.format_metrics(result))
    return result


def test_tables_have_plant_and_controller_outputs(flown):
    t = flown["dive"]
    for c in ["time", "x", "y", "z", "psi", "u", "w", "T1", "T2", "T3", "u1", "u2", "u3",
              "psi_d", "z_d", "u_d", "cross_track_error", "waypoint_index"]:
        assert c in t.columns, c
    assert t["time"].iloc[0] == 0.0 and t["time"].iloc[-1] == pytest.approx(60.0)
    assert np.all(np.isfinite(t.drop(columns=["waypoint_index"]).to_numpy()))
    assert t["u1"].abs().max() <= 12.0 and t["u3"].abs().max() <= 12.0  # u_max
    # one step of delay: the command at row 0 is the initialization output, 0
    assert (t[["u1", "u2", "u3"]].iloc[0] == 0).all()


# Bounds: the requirement where the issue states one (depth within 5 cm, all waypoints), else
# the value measured with the controller's default gains (dist/amc_rov_pid.fmu of 2026-12-15,
# h = 0.02 s) with the margin stated on each line, so that a regression fails but retuning
# within reason does not.

def test_dive(metrics):
    m = metrics["dive"]
    assert m["hold_depth_error_max_m"] < 0.05  # requirement: within 5 cm from 30 s on (measured 3.5 mm)
    assert m["settling_time_2pct_s"] < 12.5  # 4 cm band; measured 9.6 s (full thrust needs 9.3 s), +30 %
    assert m["overshoot_pct"] < 5.0  # measured 1.1 % (2.2 cm); 10 cm allowed
    assert abs(m["steady_state_error_m"]) < 0.01  # integral action vs the 0.1 N weight; measured 1.0 mm
    assert m["max_heading_error_deg"] < 2.0  # heading held while diving; measured 0
    assert m["max_horizontal_drift_m"] < 0.2  # no surge command; measured 0
    assert 0 < m["energy_J"] < 20 and 0 < m["effort_V2s"] < 2000  # measured 9.9 J, 1307 V^2 s


def test_heading_change(metrics):
    m = metrics["heading"]
    assert m["settling_time_2pct_s"] < 4.5  # 1.8 deg band; measured 3.0 s, +50 %
    assert m["overshoot_pct"] < 2.0  # measured 0.38 % (0.34 deg)
    assert abs(m["steady_state_error_deg"]) < 1.0  # mean over the last 10 s; measured -0.29 deg
    assert m["max_depth_error_m"] < 0.05  # depth held at 1 m during the turn; measured 5 mm
    assert m["max_horizontal_drift_m"] < 0.2  # turns on the spot (u_ref = 0); measured 9 cm


def test_survey(metrics):
    m = metrics["survey"]
    assert m["waypoints_reached"] == m["waypoints"] == 8  # requirement: every waypoint within 0.5 m
    assert m["mission_time_s"] < 200.0  # 46 m of path at 0.25 m/s cruise; measured 155 s, +30 %
    assert m["cross_track_rms_m"] < 0.15  # 0.2 m/s cross current (80 % of cruise), ILOS; measured 0.10 m
    assert m["cross_track_max_m"] < 0.5  # corners included: the acceptance radius; measured 0.39 m
    # the controller's own error against the segment being flown: a leg starts up to the 0.5 m
    # acceptance radius off its line; measured rms 0.126 m, max 0.499 m
    assert m["cross_track_controller_rms_m"] < 0.2
    assert m["cross_track_controller_max_m"] < 0.55
    assert m["depth_rms_error_m"] < 0.01  # at 1.5 m; measured 0.3 mm


def test_station_keeping(metrics):
    m = metrics["station"]
    assert m["time_to_station_s"] < 10.0  # inside 0.5 m of the point; measured 6.1 s, +60 %
    # Diagonal 0.1 m/s current, no sway thruster: the weathervaning line turns the vehicle
    # upstream (before it, a bearing-only law circled the point: 0.069 m rms in this window).
    assert m["station_error_rms_m"] < 0.025  # from 30 s on, still converging; measured 0.0135 m
    assert m["station_error_max_m"] < 0.06  # the 30-50 s swing; measured 0.041 m
    assert m["final_distance_m"] < 0.01  # at 120 s; measured 3.0 mm
    assert m["station_depth_error_max_m"] < 0.02  # measured 2.3 mm


@pytest.mark.parametrize("name", ["dive", "heading", "survey", "station"])
def test_fmpy_and_libcosim_agree(ssp, flown, name):
    """Same FMUs, same doubles, same call order: the two importers agree bit for bit."""
    cosim = ms.run(ms.MISSIONS[name], ssp, backend="libcosim")
    diff = closed_loop.max_difference(flown[name], cosim)
    worst = max(diff.values())
    print(f"max |fmpy - libcosim| on {name}: {worst:.3g}")
    assert worst == 0.0, {k: v for k, v in diff.items() if v}

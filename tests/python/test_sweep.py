"""Sweeps of the FMU on Dask (python/amc_rov/sweep.py), at small sizes.

* sampling depends on (seed, sample index) only, the percent forms resolve
  against the FMU's defaults, bad specs are refused naming the entry;
* serial loop and LocalCluster give bit-identical samples and trajectories
  (the serial loop reuses one instance through fmi2Reset for every sample,
  the cluster runs small batches on two worker processes);
* a sample the FMU refuses (m = -1) is recorded with the FMU's message, and
  the samples after it in the same batch are unaffected;
* steady surge speed of every sample equals the analytic root of
  thrust = drag with that sample's X_u and X_uu;
* killing a worker process mid-sweep loses no sample;
* the command line with ``--scheduler`` against a separately started
  ``dask scheduler`` + ``dask worker`` pair gives the serial results.
"""

from __future__ import annotations

import math
import os
import signal
import socket
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from amc_rov import sweep, sweep_plots

REPO = Path(__file__).resolve().parents[2]

SURGE = """
[scenario]
stop_time = {stop_time}
step = 0.1
schedule = [ {{ time = 0.0, u1 = 12.0, u2 = 12.0 }} ]
"""

TURN = """
[scenario]
stop_time = {stop_time}
step = 0.1
schedule = [ {{ time = 0.0, u1 = 12.0, u2 = 12.0 }}, {{ time = 10.0, u2 = 4.0 }} ]
"""


def write_spec(directory: Path, fmu: Path, body: str, *, samples: int, batch_size: int,
               stop_time: float = 20.0, scenario: str = TURN, seed: int = 7,
               outputs: str = '["x", "y", "z", "u"]') -> Path:
    """A spec file in ``directory`` with the given parameter/metric tables."""
    text = (f'fmu = "{fmu}"\nsamples = {samples}\nseed = {seed}\nbatch_size = {batch_size}\n'
            f"outputs = {outputs}\n" + scenario.format(stop_time=stop_time) + body)
    path = directory / f"spec_{len(list(directory.glob('spec_*.toml')))}.toml"
    path.write_text(text)
    return path


DAMPING = """
[parameters]
X_u = { distribution = "uniform", percent = 20 }
N_r = { distribution = "normal", percent = 10 }
N_rr = { distribution = "lognormal", percent = 20 }
X_udot = { distribution = "uniform", percent = 20 }

[metrics]
surge_speed = { kind = "mean", output = "u", from = 8.0, to = 10.0 }
turn_rate_deg_s = { kind = "mean", output = "r", from = 18.0, to = 20.0, degrees = true }
final_y = { kind = "final", output = "y" }
max_roll_deg = { kind = "max_abs", output = "phi", degrees = true }
"""


def assert_identical(a: list[sweep.SampleResult], b: list[sweep.SampleResult]) -> None:
    """Same samples, bit for bit: metrics, errors and trajectories."""
    assert [r.index for r in a] == [r.index for r in b]
    for x, y in zip(a, b):
        assert np.array(x.metrics).tobytes() == np.array(y.metrics).tobytes(), x.index
        assert x.error == y.error, x.index
        assert (x.trajectory is None) == (y.trajectory is None), x.index
        if x.trajectory is not None:
            assert x.trajectory.tobytes() == y.trajectory.tobytes(), x.index


@pytest.fixture(scope="module")
def client():
    """A LocalCluster of two single-threaded worker processes, shared by the module."""
    from distributed import Client

    cluster = sweep.start_local_cluster(workers=2)
    with Client(cluster) as c:
        c.wait_for_workers(2, timeout=120)
        yield c
    cluster.close()


# --------------------------------------------------------------------------
# The spec and the sampling (no simulation)
# --------------------------------------------------------------------------

def test_percent_forms_resolve_against_the_fmu_defaults(tmp_path, fmu_path, params):
    spec = sweep.load_spec(write_spec(tmp_path, fmu_path, DAMPING, samples=3, batch_size=2))
    d = {x.name: x for x in spec.distributions}
    assert (d["X_u"].a, d["X_u"].b) == pytest.approx((1.2 * params["X_u"], 0.8 * params["X_u"]))
    assert (d["N_r"].a, d["N_r"].b) == pytest.approx((params["N_r"], -0.1 * params["N_r"]))
    assert (d["N_rr"].a, d["N_rr"].b) == pytest.approx((params["N_rr"], math.log(1.2)))
    assert spec.n_samples == 3


def test_sample_i_depends_on_seed_and_index_only(tmp_path, fmu_path, params):
    small = sweep.load_spec(write_spec(tmp_path, fmu_path, DAMPING, samples=5, batch_size=2))
    large = sweep.load_spec(write_spec(tmp_path, fmu_path, DAMPING, samples=500, batch_size=7))
    other = sweep.load_spec(write_spec(tmp_path, fmu_path, DAMPING, samples=5, batch_size=2,
                                       seed=8))
    for i in range(5):
        assert sweep.sample_parameters(small, i) == sweep.sample_parameters(large, i)
        assert sweep.sample_parameters(small, i) != sweep.sample_parameters(other, i)
    # sample 3 is child 3 of SeedSequence(seed).spawn, draws in spec order
    rng = np.random.default_rng(np.random.SeedSequence(7).spawn(4)[3])
    x_u = rng.uniform(1.2 * params["X_u"], 0.8 * params["X_u"])
    n_r = rng.normal(params["N_r"], -0.1 * params["N_r"])
    n_rr = params["N_rr"] * math.exp(math.log(1.2) * rng.standard_normal())
    drawn = sweep.sample_parameters(large, 3)
    assert (drawn["X_u"], drawn["N_r"], drawn["N_rr"]) == pytest.approx((x_u, n_r, n_rr),
                                                                        rel=1e-12)
    values = np.array([sweep.sample_parameters(large, i)["X_u"] for i in range(500)])
    assert values.min() >= 1.2 * params["X_u"] and values.max() <= 0.8 * params["X_u"]
    assert values.max() - values.min() > 0.3 * abs(params["X_u"])  # really spread over ±20 %


def test_grid_is_a_full_factorial_with_samples_per_point(tmp_path, fmu_path, params):
    body = """
[parameters]
X_u = { grid = [-1.0, -2.0, -3.0] }
N_r = { grid_percent = [-50, 50] }
X_uu = { distribution = "uniform", low = -30.0, high = -20.0 }
"""
    spec = sweep.load_spec(write_spec(tmp_path, fmu_path, body, samples=2, batch_size=4))
    assert spec.n_samples == 12
    points = [sweep.sample_parameters(spec, i) for i in range(12)]
    expected = [(a, b * params["N_r"]) for a in (-1.0, -2.0, -3.0) for b in (0.5, 1.5)]
    np.testing.assert_allclose([(p["X_u"], p["N_r"]) for p in points[::2]], expected, rtol=1e-12)
    assert [(p["X_u"], p["N_r"]) for p in points[1::2]] == [(p["X_u"], p["N_r"])
                                                            for p in points[::2]]
    assert points[0]["X_uu"] != points[1]["X_uu"]  # random draws differ within a point


@pytest.mark.parametrize("body, message", [
    ('[parameters]\nX_uuu = { distribution = "uniform", percent = 5 }', "not a Real parameter"),
    ('[parameters]\nX_u = { distribution = "beta", percent = 5 }', "'distribution' must be"),
    ('[parameters]\nX_u = { distribution = "uniform", percent = 5, low = 1.0 }', "not both"),
    ('[metrics]\na = { kind = "median", output = "u" }', "'kind' must be"),
    ('[metrics]\na = { kind = "mean", output = "speed" }', "'output' must be"),
    ('[metrics]\na = { kind = "mean", output = "u", from = 5.02, to = 5.07 }',
     "no communication point"),
])
def test_bad_specs_are_refused_naming_the_entry(tmp_path, fmu_path, body, message):
    with pytest.raises(sweep.SpecError, match=message):
        sweep.load_spec(write_spec(tmp_path, fmu_path, body, samples=1, batch_size=1))


def test_metrics_of_a_known_trajectory():
    t = np.arange(11) * 0.1
    values = np.array([0.0, -3.0, 1.0, 2.0, 2.0, 2.0, 4.0, 4.0, 4.0, 4.0, 1.0])
    metric = lambda kind, **kw: sweep.Metric("m", kind, "u", kw.get("t_from", 0.0),  # noqa: E731
                                             kw.get("t_to", 1.0), kw.get("about", 0.0),
                                             kw.get("degrees", False)).evaluate(t, values)
    assert metric("mean", t_from=0.3, t_to=0.5) == 2.0
    assert metric("max_abs") == 4.0 and metric("min") == -3.0 and metric("max") == 4.0
    assert metric("final", t_to=0.7) == 4.0
    assert metric("rms", t_from=0.3, t_to=0.5, about=1.0) == 1.0
    assert metric("final", degrees=True) == pytest.approx(180.0 / math.pi)


# --------------------------------------------------------------------------
# Serial against distributed, failures, physics
# --------------------------------------------------------------------------

def test_serial_and_local_cluster_are_bit_identical(tmp_path, fmu_path, client):
    spec = sweep.load_spec(write_spec(tmp_path, fmu_path, DAMPING, samples=14, batch_size=3))
    serial = sweep.run_serial(spec)
    distributed = sweep.run_distributed(spec, client)
    assert len(serial) == 14 and all(r.error is None for r in serial)
    assert_identical(serial, distributed)
    # the samples really differ (the comparison is not of 14 copies)
    speeds = [r.metrics[0] for r in serial]
    assert max(speeds) - min(speeds) > 0.01
    # and the tables written from them are equal too
    assert sweep.samples_table(spec, serial).equals(sweep.samples_table(spec, distributed))
    assert sweep.percentiles_table(spec, serial).equals(
        sweep.percentiles_table(spec, distributed))
    # the FMU was extracted by the plugin, once per worker, into its own folder
    name = sweep.FmuPlugin(fmu_path.read_bytes()).name
    folders = client.run(lambda dask_worker: dask_worker.plugins[name].directory)
    assert len(set(folders.values())) == 2
    assert all((Path(f) / "modelDescription.xml").is_file() for f in folders.values())


def test_a_refused_sample_is_recorded_with_the_fmu_message(tmp_path, fmu_path, params, client):
    body = DAMPING.replace("[parameters]", "[parameters]\nm = { grid = [-1.0, %r] }" % params["m"])
    spec = sweep.load_spec(write_spec(tmp_path, fmu_path, body, samples=3, batch_size=6))
    results = sweep.run_distributed(spec, client)  # one batch: 3 failures, then 3 runs
    table = sweep.samples_table(spec, results)
    assert list(table["sample"]) == list(range(6))
    failed = table[table["error"].notna()]
    assert list(failed["sample"]) == [0, 1, 2]
    for message in failed["error"]:
        # Refused when set: -1 kg lies outside the declared range of m.
        assert "fmi2SetReal" in message and "m = -1" in message
        assert "outside its range [0.001, 100000]" in message
    assert failed[[m.name for m in spec.metrics]].isna().all().all()
    ok = table[table["error"].isna()]
    assert np.isfinite(ok[[m.name for m in spec.metrics]].to_numpy()).all()
    # the runs after the failures in the same instance are those of a clean serial loop
    clean = sweep.run_serial(spec)
    assert_identical(results, clean)
    assert set(sweep.percentiles_table(spec, results)["n"]) == {3}


def test_steady_surge_speed_is_the_analytic_root_for_every_sample(tmp_path, fmu_path, params,
                                                                 client):
    body = f"""
[parameters]
volume = {{ grid = [{params["m"] / params["rho"]!r}] }}
X_u = {{ distribution = "uniform", percent = 20 }}
X_uu = {{ distribution = "uniform", percent = 20 }}
X_udot = {{ distribution = "uniform", percent = 20 }}

[metrics]
u_end = {{ kind = "final", output = "u" }}
"""
    spec = sweep.load_spec(write_spec(tmp_path, fmu_path, body, samples=12, batch_size=4,
                                      scenario=SURGE, stop_time=40.0, outputs='["u"]'))
    table = sweep.samples_table(spec, sweep.run_distributed(spec, client))
    thrust = 12.0 * (params["t1_k_fwd"] + params["t2_k_fwd"])
    # root u > 0 of thrust + X_u u + X_uu u^2 = 0 (X_u, X_uu <= 0), per sample
    a, b = -table["X_uu"].to_numpy(), -table["X_u"].to_numpy()
    expected = (-b + np.sqrt(b * b + 4.0 * a * thrust)) / (2.0 * a)
    np.testing.assert_allclose(table["u_end"].to_numpy(), expected, rtol=0.0, atol=1e-6)
    assert expected.max() - expected.min() > 0.04  # the samples differ far beyond 1e-6
    rho = sweep_plots.rank_correlations(table, ["X_u", "X_uu", "X_udot"], ["u_end"])["u_end"]
    assert rho["X_uu"] > 0.7  # less negative quadratic drag: faster; dominates the spread


# --------------------------------------------------------------------------
# Faults and an external cluster
# --------------------------------------------------------------------------

def test_killing_a_worker_mid_sweep_loses_no_sample(tmp_path, fmu_path, client):
    spec = sweep.load_spec(write_spec(tmp_path, fmu_path, DAMPING, samples=48, batch_size=4,
                                      stop_time=60.0))
    killed: list[int] = []

    def kill_a_busy_worker(done: int) -> None:
        if killed:
            return
        pids = client.run(os.getpid)
        busy = [address for address, keys in client.processing().items() if keys]
        assert busy, "no worker is busy: the sweep ended before the kill"
        os.kill(pids[busy[0]], signal.SIGKILL)
        killed.append(pids[busy[0]])

    results = sweep.run_distributed(spec, client, on_batch=kill_a_busy_worker)
    assert len(killed) == 1
    with pytest.raises(ProcessLookupError):
        os.kill(killed[0], 0)  # really gone
    assert [r.index for r in results] == list(range(48))
    assert all(r.error is None for r in results)
    assert_identical(results, sweep.run_serial(spec))
    client.wait_for_workers(2, timeout=120)  # the nanny restarted it


def free_port() -> int:
    """A TCP port on 127.0.0.1 that was free a moment ago."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_command_line_against_a_separate_scheduler_and_worker(tmp_path, fmu_path):
    spec_path = write_spec(tmp_path, fmu_path, DAMPING, samples=10, batch_size=3)
    dask = Path(sys.executable).parent / "dask"
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(
        [str(REPO / "python"), *filter(None, [os.environ.get("PYTHONPATH")])])}
    port = free_port()
    address = f"tcp://127.0.0.1:{port}"
    logs = (tmp_path / "scheduler.log").open("w"), (tmp_path / "worker.log").open("w")
    scheduler = subprocess.Popen([str(dask), "scheduler", "--host", "127.0.0.1", "--port",
                                  str(port), "--no-dashboard"], env=env, stdout=logs[0],
                                 stderr=subprocess.STDOUT)
    worker = subprocess.Popen([str(dask), "worker", address, "--nworkers", "1", "--nthreads",
                               "1", "--no-dashboard", "--host", "127.0.0.1"], env=env,
                              stdout=logs[1], stderr=subprocess.STDOUT)
    try:
        out = tmp_path / "out"
        run = subprocess.run([sys.executable, "-m", "amc_rov.sweep", str(spec_path),
                              "--scheduler", address, "--out", str(out), "--no-progress"],
                             env=env, capture_output=True, text=True, timeout=180)
        assert run.returncode == 0, run.stderr
    finally:
        for process in (worker, scheduler):
            process.send_signal(signal.SIGINT)
        for process in (worker, scheduler):
            try:
                process.wait(timeout=30)
            except subprocess.TimeoutExpired:
                process.kill()
                process.wait()
        for log in logs:
            log.close()
    record = pd.read_json(out / "sweep.json", typ="series")
    assert record["mode"] == "scheduler" and record["workers"] == 1 and record["failed"] == 0
    spec = sweep.load_spec(spec_path)
    serial = sweep.run_serial(spec)
    assert pd.read_parquet(out / "samples.parquet").equals(sweep.samples_table(spec, serial))
    assert pd.read_parquet(out / "percentiles.parquet").equals(
        sweep.percentiles_table(spec, serial))
    for picture in ("fan_chart.png", "histograms.png", "tornado.png"):
        assert (out / picture).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", picture

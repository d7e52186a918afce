"""Tests of the trim and linearization tool (python/amc_rov/linearize.py).

Run alone:  .venv/bin/python -m pytest -q tests/python/test_linearization.py

What is checked, with the bound of each and why it is that bound:

* the trims are equilibria: the co-moving derivatives of the trimmed states
  (quaternion with the trim's yaw rotation removed, ν, thrust lags) are below
  1e-12 (the round-off floor of forces of ~5 N over masses of ~6 kg is ~1e-15);
  Newton from a 3 s settling run reaches the state of a 60 s run to 1e-12; the
  FMU's own Co-Simulation integrator started at the trim stays there;
* A, B, C (Euler rows) of the FMU equal Jacobians of the independent numpy
  model (reference_model.py) by forward differences, Richardson-extrapolated to
  O(h³), h = 2e-4 (forward, so that |x|x at x = 0 and the thrust-slope switch at
  0 V and at the 12 V limit are differentiated on the side the FMU takes):
  relative error <= 1e-7 for entries of magnitude >= 1e-4, absolute <= 1e-10
  below (the difference scheme's own error is ~1e-11 absolute here);
  quaternion columns are compared on the tangent space of the unit sphere, the
  only place the two models agree on by construction (the reference's q̇ has no
  norm-stabilizing term);
* the reduced 12-state model equals the Jacobian of the reference model written
  in Euler angles (Θ̇ = T(Θ) ω), entry by entry to the same bounds, and so do the
  eigenvalues (<= 1e-9): this checks the co-moving frame of the turn and the
  Euler reduction independently of the tool's construction;
* analytic eigenvalues at neutral hover: surge X_u/(m − X_u̇), sway, heave, yaw
  and the roll/pitch restoring pairs |λ|² = (z_g W − z_b B)/(I − K_ṗ) (the
  stiffness of tests/physics.rs small_angle_roll_period_matches_the_restoring_stiffness)
  and 2 Re λ = K_p/(I_x − K_ṗ), to 1e-10 relative;
* the radial quaternion direction: A q* = −2 q* (λ = 1/s) and −2 is an
  eigenvalue, the full spectrum is the reduced one plus {0, 0, 0, −2}.
"""

from __future__ import annotations

import csv
import math
import sys
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "python"))

from amc_rov import linearize as lz  # noqa: E402
from amc_rov import reference_model as rm  # noqa: E402

REL_BOUND = 1e-7
ABS_BOUND = 1e-10
SMALL = 1e-4
EQUILIBRIUM_BOUND = 1e-12

# A weathervaning straight trim in a current (heading found by Newton).
CURRENT_CASE = {"u1": 12.0, "u2": 12.0, "current_n": -0.1, "current_e": 0.05}
# A turn in a vertical current: still a relative equilibrium (the current is the same in
# every heading), and the current-rate term −ω × Rᵀv_c is non-zero.
VERTICAL_CURRENT_TURN = {"u1": 12.0, "u2": 4.0, "current_d": 0.05}
CASE_INPUTS = {**{k: v[1] for k, v in lz.CASES.items()}, "current": CURRENT_CASE,
               "turn_down_current": VERTICAL_CURRENT_TURN}


@pytest.fixture(scope="module")
def model(fmu_path):
    with lz.MEModel(fmu_path) as m:
        yield m


@pytest.fixture(scope="module")
def lins(model):
    return {name: lz.linearize(model, inputs, name=name, settle=20.0)
            for name, inputs in CASE_INPUTS.items()}


def forward_jacobian(f, x: np.ndarray, h: float = 2e-4) -> np.ndarray:
    """Forward differences (f(x + h e) − f(x))/h extrapolated twice: error O(h³)."""
    f0 = f(x)
    columns = []
    for j in range(len(x)):
        def d(step):
            e = np.zeros(len(x))
            e[j] = step
            return (f(x + e) - f0) / step

        def r1(step):
            return 2.0 * d(step / 2.0) - d(step)

        columns.append((4.0 * r1(h / 2.0) - r1(h)) / 3.0)
    return np.array(columns).T


def assert_close(exact: np.ndarray, fd: np.ndarray, what: str,
                 rows=None, cols=None) -> float:
    """Relative error <= REL_BOUND where |fd| >= SMALL, absolute <= ABS_BOUND elsewhere."""
    worst = 0.0
    for (i, j), e in np.ndenumerate(exact):
        d = fd[i, j]
        name = f"{what}[{rows[i] if rows else i}, {cols[j] if cols else j}]"
        if abs(d) >= SMALL:
            rel = abs(e - d) / abs(d)
            worst = max(worst, rel)
            assert rel <= REL_BOUND, f"{name}: FMU {e!r}, reference {d!r}, relative {rel:.2e}"
        else:
            assert abs(e - d) <= ABS_BOUND, f"{name}: FMU {e!r}, reference {d!r}"
    return worst


def euler_rate_matrix(phi: float, theta: float) -> np.ndarray:
    """Θ̇ = T(Θ) ω for Zyx Euler angles (Fossen eq. 2.41)."""
    sf, cf, tt, ct = math.sin(phi), math.cos(phi), math.tan(theta), math.cos(theta)
    return np.array([[1.0, sf * tt, cf * tt], [0.0, cf, -sf], [0.0, sf / ct, cf / ct]])


# --------------------------------------------------------------------------
# The trims
# --------------------------------------------------------------------------

@pytest.mark.parametrize("case", sorted(CASE_INPUTS))
def test_the_trim_is_an_equilibrium_of_the_fmu(model, lins, case):
    lin = lins[case]
    t = lin.trim
    model.set_inputs(t.inputs)
    model.set_state(t.x)
    dx = t.comoving_derivatives(model.derivatives())
    worst = float(np.max(np.abs(dx[3:])))
    assert worst <= EQUILIBRIUM_BOUND, f"{case}: max co-moving |ẋ| = {worst:.2e}"
    # In Euler angles: φ̇ = θ̇ = 0 and ψ̇ is the trim's turn rate.
    euler_rates = lin.C[3:6, 3:7] @ model.derivatives()[3:7]
    assert abs(euler_rates[0]) <= EQUILIBRIUM_BOUND and abs(euler_rates[1]) <= EQUILIBRIUM_BOUND
    assert abs(euler_rates[2] - t.yaw_rate) <= EQUILIBRIUM_BOUND
    assert abs(np.linalg.norm(t.x[3:7]) - 1.0) <= 1e-15
    if case != "current":
        assert t.yaw_free
        assert abs(lz._wrap(t.outputs["psi"])) <= 1e-14, "heading ψ₀ = 0 was asked for"
    if case.startswith("turn"):
        assert t.yaw_rate > 0.5


def test_newton_reaches_the_long_run_steady_state(model, lins):
    """From 3 s of settling (residual ~1e-3) Newton lands on the 20 s trim."""
    for case in ("surge", "turn"):
        short = lz.trim(model, lz.CASES[case][1], settle=3.0)
        assert short.settle_residual > 1e-4, "the short run must leave work for Newton"
        assert 1 <= short.iterations <= 6
        diff = np.max(np.abs(short.x[3:] - lins[case].trim.x[3:]))
        assert diff <= 1e-12, f"{case}: trims differ by {diff:.2e}"
        assert abs(short.yaw_rate - lins[case].trim.yaw_rate) <= 1e-12


def test_trim_values_match_the_documented_steady_motions(lins):
    """README / docs/coefficients.md: 0.40017 m/s surge, 35.26 °/s turn, 7.2 mm/s sink."""
    assert lins["surge"].trim.outputs["u"] == pytest.approx(0.40017, abs=5e-6)
    assert math.degrees(lins["turn"].trim.yaw_rate) == pytest.approx(35.26, abs=5e-3)
    assert lins["turn"].trim.outputs["r"] == pytest.approx(lins["turn"].trim.yaw_rate, rel=1e-3)
    assert lins["hover"].trim.outputs["w"] == pytest.approx(0.0072, abs=5e-5)
    assert abs(lins["surge"].trim.yaw_rate) <= 1e-15


@pytest.mark.parametrize("case", ["surge", "turn"])
def test_co_simulation_started_at_the_trim_stays_there(make_slave, lins, case):
    """The FMU's own RK4 (h_max = 5 ms), 20 s in 0.05 s steps, from the trim."""
    lin = lins[case]
    y = lin.trim.outputs
    start = {n: y[n] for n in ("phi", "theta", "psi", "u", "v", "w", "p", "q", "r",
                               "T1", "T2", "T3")}
    inputs = dict(zip(lz.INPUT_NAMES, lin.trim.inputs))
    slave = make_slave(f"trim {case}")
    steps = np.full(400, 0.05)
    res = slave.run(steps, lambda t: inputs, start_values=start)
    for n in ("u", "v", "w", "p", "q", "r", "phi", "theta"):
        drift = float(np.max(np.abs(res[n] - y[n])))
        assert drift <= 1e-9, f"{case}: {n} drifts by {drift:.2e}"
    psi = np.unwrap(res["psi"])
    drift = float(np.max(np.abs(psi - (y["psi"] + lin.trim.yaw_rate * res["time"]))))
    assert drift <= 1e-9, f"{case}: ψ leaves ψ₀ + ψ̇ t by {drift:.2e}"


def test_a_turn_in_a_current_has_no_trim_and_the_error_says_why(model):
    with pytest.raises(lz.LinearizationError, match="no steady turn"):
        lz.trim(model, {"u1": 12.0, "u2": 4.0, "current_n": 0.1}, settle=5.0)


# --------------------------------------------------------------------------
# The FMU's Jacobians against the independent reference model
# --------------------------------------------------------------------------

@pytest.fixture(scope="module")
def reference(params):
    return rm.ReferenceModel(params)


@pytest.mark.parametrize("case", sorted(CASE_INPUTS))
def test_A_and_B_equal_the_reference_models_jacobian(lins, reference, case):
    lin = lins[case]
    u, x = lin.trim.inputs, lin.trim.x
    fd_a = forward_jacobian(lambda s: reference.derivatives(s, u), x)
    q = x[3:7]
    tangent = np.eye(16)
    tangent[3:7, 3:7] -= np.outer(q, q)
    names = lin.state_names
    worst_a = assert_close(lin.A @ tangent, fd_a @ tangent, f"A ({case})", names, names)
    fd_b = forward_jacobian(lambda v: reference.derivatives(x, v), u)
    worst_b = assert_close(lin.B, fd_b, f"B ({case})", names, list(lz.INPUT_NAMES))
    print(f"{case}: worst relative error A {worst_a:.1e}, B {worst_b:.1e}")
    # The columns checked are not trivially zero.
    assert np.count_nonzero(np.abs(fd_a) >= SMALL) >= 30


@pytest.mark.parametrize("case", sorted(CASE_INPUTS))
def test_the_euler_rows_of_C_equal_the_reference_output_map(lins, case):
    lin = lins[case]
    x = lin.trim.x
    fd = forward_jacobian(lambda s: np.array(rm.quaternion_to_euler(s[3:7])), x)
    assert_close(lin.C[3:6], fd, f"C ({case})")


@pytest.mark.parametrize("case", sorted(CASE_INPUTS))
def test_the_reduced_model_is_the_reference_model_in_euler_angles(lins, reference, case):
    lin = lins[case]
    u, y = lin.trim.inputs, lin.trim.outputs

    def euler_field(s):
        x16 = np.concatenate([[0.0, 0.0, 0.0], rm.euler_to_quaternion(*s[:3]), s[3:12]])
        dx = reference.derivatives(x16, u)
        return np.concatenate([euler_rate_matrix(s[0], s[1]) @ s[6:9], dx[7:16]])

    s0 = np.array([y["phi"], y["theta"], y["psi"], *lin.trim.x[7:16]])
    fd = forward_jacobian(euler_field, s0)
    assert lin.reduced_states == list(lz.REDUCED_STATES)
    assert_close(lin.A_r, fd, f"A_r ({case})", lin.reduced_states, lin.reduced_states)
    eig_fd = np.sort_complex(np.linalg.eigvals(fd))
    eig = np.sort_complex(lin.eigenvalues_r)
    assert np.max(np.abs(eig - eig_fd)) <= 1e-9, f"{case}: {eig} vs {eig_fd}"


# --------------------------------------------------------------------------
# Analytic eigenvalues at neutral hover
# --------------------------------------------------------------------------

def neutral_hover(fmu_path, params, **changes):
    p = dict(params, volume=params["m"] / params["rho"], **changes)
    with lz.MEModel(fmu_path, {"volume": p["volume"], **changes}) as m:
        lin = lz.linearize(m, {}, settle=5.0)
    return p, lin


def has_eigenvalue(values: np.ndarray, expected: complex, rel: float = 1e-10) -> float:
    gap = float(np.min(np.abs(values - expected)))
    assert gap <= rel * abs(expected), f"{expected} not among {np.sort_complex(values)}"
    return gap


def test_neutral_hover_surge_sway_heave_and_pitch_are_the_textbook_values(fmu_path, params):
    p, lin = neutral_hover(fmu_path, params)
    assert np.max(np.abs(lin.trim.x[7:13])) <= 1e-15, "neutral hover is at rest"
    eig = lin.eigenvalues_r
    # Linear damping over total mass; the quadratic terms vanish at zero speed.
    has_eigenvalue(eig, p["X_u"] / (p["m"] - p["X_udot"]))
    has_eigenvalue(eig, p["Y_v"] / (p["m"] - p["Y_vdot"]))
    has_eigenvalue(eig, p["Z_w"] / (p["m"] - p["Z_wdot"]))
    # Pitch: I s² − M_q s + k = 0 with the metacentric stiffness k.
    stiffness = p["z_g"] * p["m"] * p["g"] - p["z_b"] * p["rho"] * p["g"] * p["volume"]
    inertia = p["I_y"] - p["M_qdot"]
    pitch = complex(p["M_q"] / (2 * inertia),
                    math.sqrt(stiffness / inertia - (p["M_q"] / (2 * inertia)) ** 2))
    has_eigenvalue(eig, pitch)
    has_eigenvalue(eig, pitch.conjugate())


def test_neutral_hover_roll_pair_has_the_restoring_stiffness_frequency(fmu_path, params):
    """As tests/physics.rs: ω² = (z_g W − z_b B)/(I_x − K_ṗ); I_xz = 0 decouples yaw."""
    p, lin = neutral_hover(fmu_path, params, I_xz=0.0)
    stiffness = p["z_g"] * p["m"] * p["g"] - p["z_b"] * p["rho"] * p["g"] * p["volume"]
    inertia = p["I_x"] - p["K_pdot"]
    roll = [lam for lam in lin.eigenvalues_r if lam.imag > 0 and
            abs(abs(lam) - math.sqrt(stiffness / inertia)) < 0.1]
    assert len(roll) == 1, lin.eigenvalues_r
    omega = abs(roll[0])
    assert abs(omega ** 2 - stiffness / inertia) <= 1e-10 * stiffness / inertia
    assert abs(2 * roll[0].real - p["K_p"] / inertia) <= 1e-10 * abs(p["K_p"] / inertia)
    has_eigenvalue(lin.eigenvalues_r, p["N_r"] / (p["I_z"] - p["N_rdot"]))
    period = 2 * math.pi / omega
    print(f"roll natural period {period:.6f} s")


def test_default_roll_is_shifted_by_the_product_of_inertia(lins, params):
    """With I_xz ≠ 0 (default) roll and yaw couple: the pair moves, by a measured amount."""
    p = params
    stiffness = p["z_g"] * p["m"] * p["g"] - p["z_b"] * p["rho"] * p["g"] * p["volume"]
    inertia = p["I_x"] - p["K_pdot"]
    roll = [m for m in lz.mode_table(lins["hover"]) if m.dominant == "roll"]
    assert len(roll) == 1
    shift = abs(roll[0].eigenvalue) ** 2 * inertia / stiffness - 1.0
    # I_xz² / ((I_x − K_ṗ)(I_z − N_ṙ)) = 2e-4: the shift is of that order, not zero.
    coupling = p["I_xz"] ** 2 / (inertia * (p["I_z"] - p["N_rdot"]))
    assert 1e-5 < abs(shift) < 10 * coupling, (shift, coupling)


# --------------------------------------------------------------------------
# The quaternion's radial direction and the reduction
# --------------------------------------------------------------------------

@pytest.mark.parametrize("case", sorted(CASE_INPUTS))
def test_the_radial_quaternion_direction_has_eigenvalue_minus_two(lins, case):
    lin = lins[case]
    q = lin.trim.x[3:7]
    radial = np.zeros(16)
    radial[3:7] = q
    image = lin.A @ radial
    assert np.max(np.abs(image - (-2.0) * radial)) <= 1e-14
    assert np.min(np.abs(lin.eigenvalues + 2.0)) <= 1e-12
    full = np.sort_complex(lin.eigenvalues)
    reduced = np.sort_complex(np.concatenate([lin.eigenvalues_r, [0, 0, 0, -2]]))
    assert np.max(np.abs(full - reduced)) <= 1e-12
    assert np.max(np.abs(lin.L @ lin.V - np.eye(lin.V.shape[1]))) <= 1e-14
    # The tangent space (no position) is invariant: A V = V A_r below the position rows.
    assert np.max(np.abs((lin.A_comoving @ lin.V - lin.V @ lin.A_r)[3:])) <= 1e-14
    # Nothing depends on the position.
    assert np.all(lin.A[:, 0:3] == 0.0)


def test_only_the_turn_has_a_comoving_correction(lins):
    assert np.max(np.abs(lins["surge"].A - lins["surge"].A_comoving)) <= 1e-15
    assert np.max(np.abs(lins["hover"].A - lins["hover"].A_comoving)) <= 1e-15
    turn = lins["turn"]
    gap = np.max(np.abs(turn.A - turn.A_comoving))
    assert gap == pytest.approx(0.5 * turn.trim.yaw_rate, rel=1e-12)


@pytest.mark.parametrize("case", ["surge", "hover", "turn"])
def test_every_mode_is_stable_except_the_free_heading(lins, case):
    modes = lz.mode_table(lins[case])
    zeros = [m for m in modes if m.eigenvalue == 0]
    assert len(zeros) == 1, "one neutral direction: the heading"
    assert max(m.eigenvalue.real for m in modes if m.eigenvalue != 0) < -0.5


# --------------------------------------------------------------------------
# The command line
# --------------------------------------------------------------------------

def test_command_line_writes_matrices_eigenvalues_and_plot(fmu_path, tmp_path, capsys):
    out = tmp_path / "lin"
    assert lz.main(["--fmu", str(fmu_path), "--case", "surge", "--settle", "10",
                    "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "trim surge" in text and "stable" in text and "surge" in text
    for name, shape in (("A", (16, 16)), ("B", (16, 6)), ("C", (15, 16)), ("D", (15, 6)),
                        ("A_reduced", (12, 12)), ("B_reduced", (12, 6)),
                        ("C_reduced", (12, 12)), ("D_reduced", (12, 6))):
        with (out / f"{name}.csv").open() as f:
            rows = list(csv.reader(f))
        values = np.array([[float(v) for v in r[1:]] for r in rows[1:]])
        assert values.shape == shape, name
    with (out / "eigenvalues.csv").open() as f:
        eig = list(csv.DictReader(f))
    assert len(eig) == 16
    assert min(abs(float(r["real"]) + 2.0) for r in eig) <= 1e-12
    assert (out / "eigenvalues.png").stat().st_size > 10_000


def test_command_line_errors_say_what_to_do(tmp_path, capsys):
    assert lz.main(["--fmu", str(tmp_path / "missing.fmu")]) == 2
    assert "make fmu" in capsys.readouterr().err
    assert lz.main(["--fmu", str(lz.DEFAULT_FMU), "--set", "X_nope=1"]) == 2
    assert "docs/parameters.md" in capsys.readouterr().err
    assert lz.main(["--fmu", str(lz.DEFAULT_FMU), "--u1", "12", "--u2", "4",
                    "--current", "0.1", "0", "0", "--settle", "5",
                    "--out", str(tmp_path / "x")]) == 2
    assert "no steady turn" in capsys.readouterr().err


# --------------------------------------------------------------------------
# The directional-stability threshold of docs/coefficients.md
# --------------------------------------------------------------------------

ROV = REPO / "target" / "release" / "rov"


def test_the_yaw_ratio_below_one_is_an_unstable_eigenvalue(fmu_path, tmp_path):
    """U_lin = 0.1 m/s: ratio 0.85 -> one real eigenvalue > 0; 0.25 m/s: ratio 7.10 -> stable."""
    if not ROV.is_file():
        pytest.fail(f"{ROV} does not exist: run `make target/release/rov` (make test builds it)",
                    pytrace=False)
    documented = lz.documented_margins()
    sweep = {r["speed"]: r for r in
             lz.linearization_speed_sweep(fmu_path, ROV, tmp_path, [0.1, 0.25])}
    for speed, r in sweep.items():
        ratio = r["damping"] / r["munk"]
        # The table prints two decimals; the FMU Jacobian's ratio rounds to them.
        assert abs(ratio - documented[speed]["yaw_ratio"]) <= 0.005, (speed, ratio)
        assert r["u0"] == pytest.approx(documented[speed]["u0"], abs=5e-5)
    assert sweep[0.1]["max_real"] > 0.01, "ratio 0.85 < 1 must show a growing sway-yaw mode"
    assert max(z.real for z in sweep[0.1]["sway_yaw"]) == sweep[0.1]["max_real"]
    assert sweep[0.25]["max_real"] < -0.5


def test_thrusters_without_lag_leave_the_reduced_model(fmu_path, lins):
    """t_tau = 0: the lag state is frozen (Ṫ = 0, a zero eigenvalue); the reduction drops it."""
    with lz.MEModel(fmu_path, {"t1_tau": 0.0, "t2_tau": 0.0}) as m:
        lin = lz.linearize(m, lz.CASES["turn"][1], settle=20.0)
    assert lin.reduced_states == list(lz.REDUCED_STATES[:9]) + ["T3"]
    full = np.sort_complex(lin.eigenvalues)
    reduced = np.sort_complex(np.concatenate([lin.eigenvalues_r, [0, 0, 0, -2, 0, 0]]))
    assert np.max(np.abs(full - reduced)) <= 1e-12
    # The steady turn does not depend on the lag; the thrust now acts through B directly.
    assert abs(lin.trim.yaw_rate - lins["turn"].trim.yaw_rate) <= 1e-12
    assert np.max(np.abs(lin.B_r[3:9, 1])) > 0.01, "u2 = 4 V is inside the limits"
    assert np.all(lin.B_r[3:9, 0] == 0.0), "u1 = 12 V is at its limit: slope 0"

"""The FMU against the independent numpy reference model on a general vehicle
(issue 15): CO away from G on all three axes, all three products of inertia,
CB off G, distinct added masses, tilted thrusters at asymmetric positions
(thruster 3 without lag) and a 3-D current.

The default-vehicle comparison (tests/python/test_fmu.py) cannot see a sign
error in the parallel-axis term, in the r_g terms of C_RB, in I_xy/I_xz/I_yz
or in the Munk coupling of C_A; this one does. The inertia tensor comes from
point masses (its definition), so the parameters' sign convention (Fossen:
I_xy = integral of x y dm, entering the tensor with a minus sign) is checked as
well.
"""

from __future__ import annotations

import numpy as np

from amc_rov import reference_model as rm

# Point masses (kg, position from CO in m): as tests/physics_general_vehicle.rs.
BODY = [
    (4.0, (0.15, 0.02, 0.03)),
    (3.0, (-0.20, 0.10, 0.06)),
    (2.5, (0.05, -0.18, 0.08)),
    (1.5, (-0.05, 0.04, -0.12)),
    (1.0, (0.25, -0.08, 0.10)),
]

THRUSTERS = {
    1: dict(x=0.30, y=0.12, z=0.05, dx=1.0, dy=0.2, dz=-0.1, tau=0.5),
    2: dict(x=-0.10, y=-0.18, z=0.02, dx=0.9, dy=-0.3, dz=0.25, tau=0.35),
    3: dict(x=0.05, y=0.03, z=-0.10, dx=0.1, dy=0.15, dz=1.0, tau=0.0),
}


def general_parameters(params: dict[str, float]) -> dict[str, float]:
    """The defaults with the general vehicle's mass properties and thrusters."""
    m = sum(mk for mk, _ in BODY)
    r_g = sum(mk * np.array(r) for mk, r in BODY) / m
    s = [(mk, np.array(r) - r_g) for mk, r in BODY]
    p = dict(params)
    p.update(
        m=m, x_g=r_g[0], y_g=r_g[1], z_g=r_g[2],
        I_x=sum(mk * (v[1] ** 2 + v[2] ** 2) for mk, v in s),
        I_y=sum(mk * (v[0] ** 2 + v[2] ** 2) for mk, v in s),
        I_z=sum(mk * (v[0] ** 2 + v[1] ** 2) for mk, v in s),
        I_xy=sum(mk * v[0] * v[1] for mk, v in s),
        I_xz=sum(mk * v[0] * v[2] for mk, v in s),
        I_yz=sum(mk * v[1] * v[2] for mk, v in s),
        volume=1.02 * m / params["rho"], x_b=-0.01, y_b=0.015, z_b=-0.02,
        X_udot=-3.1, Y_vdot=-9.7, Z_wdot=-12.3, K_pdot=-0.21, M_qdot=-0.43, N_rdot=-0.37,
    )
    for i, geo in THRUSTERS.items():
        for k, v in geo.items():
            p[f"t{i}_{k}"] = v
    return p


def test_inertia_about_co_equals_the_point_mass_tensor(params):
    p = general_parameters(params)
    direct = sum(mk * (np.dot(r, r) * np.eye(3) - np.outer(r, r))
                 for mk, r in ((mk, np.array(r)) for mk, r in BODY))
    np.testing.assert_allclose(rm.inertia_about_co(p), direct, rtol=0, atol=1e-14)


def inputs(t: float) -> dict[str, float]:
    """Voltages changing sign (thruster 2 in reverse) and a 3-D current."""
    return dict(
        u1=8.0 if t < 6.0 else 3.0,
        u2=-5.0 if t < 10.0 else 6.0,
        u3=4.0 * np.sin(0.5 * t),
        current_n=0.3, current_e=-0.2, current_d=0.1,
    )


def test_general_vehicle_agrees_with_the_reference_model(fmu_path, make_slave, params,
                                                         step_schedule):
    """20 s with steps alternating 0.01 / 0.037 / 0.1 s, from a moving, tilted start."""
    p = general_parameters(params)
    steps = step_schedule(20.0, (0.01, 0.037, 0.1))
    initial = rm.load_start_values(fmu_path)
    initial.update(phi=0.3, theta=-0.4, psi=2.1, u=0.45, v=-0.2, w=0.15,
                   p=0.3, q=-0.25, r=0.4)
    changed = {k: v for k, v in p.items() if v != params[k]}
    fmu_result = make_slave("general").run(steps, inputs, start_values={**changed, **initial})
    reference = rm.simulate(p, 20.0, steps, inputs, initial=initial)
    diffs = rm.compare_results(reference, fmu_result)
    worst = max(diffs, key=diffs.get)
    report = ", ".join(f"{n} {d:.2e}" for n, d in diffs.items())
    # The same bound as the default-vehicle comparison (both integrate with
    # RK4 at h_max; the difference is round-off accumulated over the run).
    assert diffs[worst] <= 1e-6, f"max |FMU - reference| = {diffs[worst]:.3e} in {worst}; {report}"
    # The motion is three-dimensional: every angle and rate moved.
    for name in ("phi", "theta", "p", "q", "r", "w", "v"):
        assert np.ptp(fmu_result[name]) > 0.05, name

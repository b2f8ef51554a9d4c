"""The generated Slotine-Li regressor: Y theta = M qdd_r + C qd_r + G against Pinocchio (crba,
computeCoriolisMatrix, computeGeneralizedGravity on a model built independently, reference.py), against
inverse_dynamics at qd_r = qd, qdd_r = qdd, and theta a set of base parameters (full column rank)."""
from __future__ import annotations

import numpy as np
import pytest

import reference as ref
from conftest import ROBOTS, get_robot, random_q, rel_err

pin = pytest.importorskip("pinocchio")
TOL = 1e-9


def _samples(model, count, seed):
    rng = np.random.default_rng([seed, sum(map(ord, model.name))])
    n = model.dof
    return [(random_q(model, rng), *(rng.normal(0.0, 1.0, n) for _ in range(3))) for _ in range(count)]


@pytest.mark.parametrize("name", ROBOTS)
def test_regressor_matches_pinocchio(name):
    """Y theta = M(q) qdd_r + C(q, qd) qd_r + G(q) (armature in M), C the Christoffel matrix."""
    robot = get_robot(name, "casadi")
    names, theta = robot.base_parameters.names, robot.base_parameters.values
    assert len(names) == len(theta) == len(set(names))
    pm = ref.pinocchio_model(robot.model)
    pd = pm.createData()
    worst = 0.0
    for q, qd, qd_r, qdd_r in _samples(robot.model, 10, 1):
        Y = robot.regressor(q, qd, qd_r, qdd_r)
        assert Y.shape == (robot.n, len(theta))
        M = pin.crba(pm, pd, q)
        M = np.triu(M) + np.triu(M, 1).T
        C = pin.computeCoriolisMatrix(pm, pd, q, qd).copy()
        G = pin.computeGeneralizedGravity(pm, pd, q).copy()
        want = M @ qdd_r + C @ qd_r + G
        e = rel_err(Y @ theta, want)
        worst = max(worst, e)
        assert e < TOL, f"{name}: Y theta vs Pinocchio {e:.3e}"
    print(f"{name}: p = {len(theta)}, max relative |Y theta - Pinocchio| = {worst:.2e}")


@pytest.mark.parametrize("name", ROBOTS)
def test_regressor_is_inverse_dynamics_at_the_actual_motion(name):
    robot = get_robot(name, "casadi")
    for q, qd, _, qdd in _samples(robot.model, 5, 2):
        tau = robot.inverse_dynamics(q, qd, qdd, np.zeros(6))
        assert rel_err(robot.regressor(q, qd, qd, qdd) @ robot.base_parameters.values, tau) < TOL


@pytest.mark.parametrize("name", ROBOTS)
def test_base_parameters_are_identifiable(name):
    """rank(Y stacked over random states) = p (numpy SVD): no column of Y is zero or a combination of
    the others, so theta is a set of base parameters."""
    robot = get_robot(name, "casadi")
    W = np.vstack([robot.regressor(*s) for s in _samples(robot.model, 12, 3)])
    s = np.linalg.svd(W / np.linalg.norm(W, axis=0), compute_uv=False)
    assert W.shape[1] == len(robot.base_parameters.names)
    assert s[-1] > 1e-8 * s[0], f"{name}: rank-deficient regressor, sigma_min/sigma_max = {s[-1] / s[0]:.2e}"


@pytest.mark.parametrize("name", ROBOTS)
def test_regrouping_gives_the_values(name):
    """theta = sum of coefficient x physical parameter of the description (the manifest's regrouping),
    the physical parameters (about the joint frame origin, joint axes) recomputed here from Pinocchio's
    joint inertias: its joint frame of a revolute joint lies d before rdm's, at the start of Tz(d)."""
    robot = get_robot(name, "casadi")
    pm = ref.pinocchio_model(robot.model)
    phys = {}
    for j, link in enumerate(robot.model.links, start=1):
        inertia = pm.inertias[j]
        if link.revolute:
            inertia = pin.SE3(np.eye(3), np.array([0.0, 0.0, link.d])).actInv(inertia)
        m, c, Ic = inertia.mass, np.array(inertia.lever), np.array(inertia.inertia)
        J = Ic + m * (c @ c * np.eye(3) - np.outer(c, c))
        for key, val in zip(("XX", "XY", "XZ", "YY", "YZ", "ZZ", "MX", "MY", "MZ", "M", "Ia"),
                            (J[0, 0], J[0, 1], J[0, 2], J[1, 1], J[1, 2], J[2, 2], *(m * c), m,
                             link.motor.rotor_inertia)):
            phys[f"{key}{j}"] = val
    bp = robot.base_parameters
    for name_k, value in zip(bp.names, bp.values):
        recomputed = sum(c * phys[p] for c, p in bp.regrouping[name_k])
        assert abs(recomputed - value) <= 1e-9 * max(1.0, abs(value)), (name, name_k, recomputed, value)

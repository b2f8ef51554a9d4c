"""The generated Slotine-Li regressor: Y theta = M qdd_r + C qd_r + G against Pinocchio (crba,
computeCoriolisMatrix, computeGeneralizedGravity on a model built independently, reference.py), against
inverse_dynamics at qd_r = qd, qdd_r = qdd, and theta a set of base parameters (full column rank);
the friction columns and base_parameters.of(model) against Pinocchio too."""
from __future__ import annotations

import numpy as np
import pytest

import rdm
import reference as ref
from conftest import ROBOTS, get_robot, random_q, rel_err

pin = pytest.importorskip("pinocchio")
TOL = 1e-9


def _samples(model, count, seed):
    rng = np.random.default_rng([seed, sum(map(ord, model.name))])
    n = model.dof
    return [(random_q(model, rng), *(rng.normal(0.0, 1.0, n) for _ in range(3))) for _ in range(count)]


def _pinocchio_torque(model, q, qd, qd_r, qdd_r):
    """M(q) qdd_r + C(q, qd) qd_r + G(q) of a RobotModel by Pinocchio."""
    pm = ref.pinocchio_model(model)
    pd = pm.createData()
    M = pin.crba(pm, pd, q)
    M = np.triu(M) + np.triu(M, 1).T
    return M @ qdd_r + pin.computeCoriolisMatrix(pm, pd, q, qd) @ qd_r + pin.computeGeneralizedGravity(pm, pd, q)


@pytest.mark.parametrize("name", ROBOTS)
def test_regressor_matches_pinocchio(name):
    """Y theta = M(q) qdd_r + C(q, qd) qd_r + G(q) (armature in M), C the Christoffel matrix."""
    robot = get_robot(name, "casadi")
    names, theta = robot.base_parameters.names, robot.base_parameters.values
    assert len(names) == len(theta) == len(set(names))
    worst = 0.0
    for q, qd, qd_r, qdd_r in _samples(robot.model, 10, 1):
        Y = robot.regressor(q, qd, qd_r, qdd_r)
        assert Y.shape == (robot.n, len(theta))
        e = rel_err(Y @ theta, _pinocchio_torque(robot.model, q, qd, qd_r, qdd_r))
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


@pytest.mark.parametrize("name", ROBOTS)
def test_friction_columns(name):
    """--regressor-friction: theta's columns unchanged, then qd_j (FV_j) and sgn(qd_j) (FC_j, 0 at
    qd_j = 0) on row j; values the motors' viscous and coulomb; Y theta = Pinocchio's M qdd_r + C qd_r + G
    plus the friction torque; its own cache entry."""
    from conftest import robot_path
    plain = get_robot(name, "casadi")
    robot = rdm.load(robot_path(name), regressor_friction=True)
    n, p = robot.n, len(plain.base_parameters.names)
    bp = robot.base_parameters
    assert robot.directory != plain.directory and bp.friction and not plain.base_parameters.friction
    assert bp.names == plain.base_parameters.names + tuple(f"FV{j}" for j in range(1, n + 1)) \
        + tuple(f"FC{j}" for j in range(1, n + 1))
    viscous = np.array([l.motor.viscous for l in robot.model.links])
    coulomb = np.array([l.motor.coulomb for l in robot.model.links])
    assert np.array_equal(bp.values[p:], np.concatenate([viscous, coulomb]))
    for q, qd, qd_r, qdd_r in _samples(robot.model, 5, 4):
        qd[n // 2] = 0.0
        Y = robot.regressor(q, qd, qd_r, qdd_r)
        assert Y.shape == (n, p + 2 * n)
        assert np.array_equal(Y[:, :p], plain.regressor(q, qd, qd_r, qdd_r))
        assert np.array_equal(Y[:, p:], np.hstack([np.diag(qd), np.diag(np.sign(qd))]))
        want = _pinocchio_torque(robot.model, q, qd, qd_r, qdd_r) + viscous * qd + coulomb * np.sign(qd)
        assert rel_err(Y @ bp.values, want) < TOL


def _changed(name, edit):
    """The bundled robot's description with `edit(data)` applied, parsed (rdm.model.parse)."""
    import yaml
    from conftest import robot_path
    from rdm.model import parse
    data = yaml.safe_load(robot_path(name).read_text())
    edit(data)
    return parse(data, f"{name} (edited)")


@pytest.mark.parametrize("name", ROBOTS)
def test_base_parameters_of_another_model(name):
    """base_parameters.of(model): theta of a model with the same kinematics and other inertial data
    (one link's mass, centre of mass and inertia changed, another's rotor): Y theta equals Pinocchio's
    dynamics of that model; of(own model) = values."""
    robot = get_robot(name, "casadi")
    bp = robot.base_parameters
    assert np.allclose(bp.of(robot.model), bp.values, rtol=1e-14, atol=1e-14)

    def edit(data):
        link = data["links"][-2]
        link["mass"] = link["mass"] * 1.7 + 0.3
        link["com"] = [c + 0.05 for c in link["com"]]
        link["inertia"] = {k: x * 1.3 for k, x in link["inertia"].items()} if isinstance(link["inertia"], dict) \
            else [[x * 1.3 for x in row] for row in link["inertia"]]
        data["links"][0].setdefault("motor", {})["rotor_inertia"] = 0.5
    other = _changed(name, edit)
    theta = bp.of(other)
    assert rel_err(theta, bp.values) > 1e-3
    for q, qd, qd_r, qdd_r in _samples(robot.model, 5, 5):
        assert rel_err(robot.regressor(q, qd, qd_r, qdd_r) @ theta, _pinocchio_torque(other, q, qd, qd_r, qdd_r)) < TOL


def test_base_parameters_of_other_kinematics_is_refused():
    robot = get_robot("rediestro", "casadi")

    def edit(data):
        data["links"][2]["dh"]["a"] = 0.1
    with pytest.raises(rdm.errors.RdmInputError, match=r"links\[2\]: joint type or DH constants differ"):
        robot.base_parameters.of(_changed("rediestro", edit))
    with pytest.raises(rdm.errors.RdmInputError, match="gravity"):
        robot.base_parameters.of(_changed("rediestro", lambda d: d.update(gravity=[0.0, 0.0, -1.62])))
    with pytest.raises(rdm.errors.RdmInputError, match="joints, not 7"):
        robot.base_parameters.of(get_robot("planar3", "casadi").model)

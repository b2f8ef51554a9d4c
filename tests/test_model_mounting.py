"""The mounting transform (`base: {position, rpy}`): a robot on a ceiling, on a wall, on a tilted mobile
base. Every generated function against Pinocchio's model of the same robot with frame {0} placed by a
fixed joint at the root (tests/reference.py's model, its first joint placement premultiplied by the
base pose), gravity in the world frame."""
from __future__ import annotations

import math

import numpy as np
import pytest

import rdm
import reference as ref
from conftest import robot_path
from rdm.model import load_model, parse, rpy_angles, rpy_matrix
from rdm.yamlsafe import load
from test_pinocchio import _compare

pin = pytest.importorskip("pinocchio")

MOUNTS = {   # (robot, base position m, base rpy rad)
    "rediestro_ceiling": ("rediestro", [0.2, -0.1, 2.5], [math.pi, 0.0, 0.0]),
    "rediestro_wall": ("rediestro", [0.0, 1.0, 1.2], [math.pi / 2, 0.0, 0.0]),
    "stanford_tilted": ("stanford", [0.5, 0.3, 0.1], [0.3, -0.7, 1.1]),   # standard DH with a prismatic joint
}


def mounted(name) -> rdm.model.RobotModel:
    robot, position, rpy = MOUNTS[name]
    data = load(robot_path(robot)).data
    data["name"] = name
    scale = {"mm": 1e3, "cm": 1e2, "m": 1.0}[data.get("units", {}).get("length", "m")]
    angle = 180 / math.pi if data.get("units", {}).get("angle") == "deg" else 1.0
    data["base"] = {"position": [x * scale for x in position], "rpy": [x * angle for x in rpy]}
    return parse(data)


def pinocchio_mounted(model):
    pm = ref.pinocchio_model(model)
    base = pin.SE3(np.array(model.base_rotation), np.array(model.base_position))
    pm.jointPlacements[1] = base * pm.jointPlacements[1]
    return pm


@pytest.mark.parametrize("name", sorted(MOUNTS))
def test_mounted_against_pinocchio(name, tmp_path_factory):
    model = mounted(name)
    _, position, rpy = MOUNTS[name]
    assert model.mounted and np.allclose(model.base_position, position)
    assert np.allclose(model.base_rotation, rpy_matrix(*rpy))
    robot = rdm.load(model, out=tmp_path_factory.getbasetemp() / "mounted")
    pm = pinocchio_mounted(model)
    pd = pm.createData()
    _compare(robot, lambda _: (pm, pd, pm.getFrameId("tool")))
    # helper A's regressor on the mounted robot: Y theta = M qdd_r + C qd_r + G (Pinocchio, armature in M)
    rng = np.random.default_rng(2)
    q, qd, qd_r, qdd_r = (rng.normal(size=model.dof) for _ in range(4))
    M = pin.crba(pm, pd, q)
    M = np.triu(M) + np.triu(M, 1).T
    want = M @ qdd_r + pin.computeCoriolisMatrix(pm, pd, q, qd) @ qd_r + pin.computeGeneralizedGravity(pm, pd, q)
    got = robot.regressor(q, qd, qd_r, qdd_r) @ robot.base_parameters.values
    assert np.allclose(got, want, rtol=1e-9, atol=1e-9 * np.abs(want).max())
    # link frames in the world too
    q = np.linspace(-0.5, 0.7, model.dof)
    o, R = robot.link_frames(q)
    pin.forwardKinematics(pm, pd, q)
    pin.updateFramePlacements(pm, pd)
    for i in range(model.dof):
        X = pd.oMf[pm.getFrameId(f"link{i + 1}")]
        assert np.allclose(o[i], X.translation, atol=1e-12) and np.allclose(R[i], X.rotation, atol=1e-12)


def test_ceiling_gravity_reverses():
    """Upside down, gravity pulls the other way in frame {0}: G(q) of the ceiling robot is G of the
    floor robot with gravity reversed, at every q (a closed form of the mounting)."""
    model = mounted("rediestro_ceiling")
    floor = load_model(robot_path("rediestro"))
    from rdm.derive.chain import chain
    assert np.allclose(chain(model).gravity, -np.array(chain(floor).gravity))
    assert chain(model).gravity[2] == pytest.approx(9.81)


def test_unmounted_digest_unchanged():
    """`base` absent or the identity: the same model, the same digest (and build cache) as before."""
    data = load(robot_path("planar3")).data
    plain = parse(data)
    data["base"] = {"position": [0, 0, 0], "rpy": [0, 0, 0]}
    assert not parse(data).mounted and parse(data).digest == plain.digest


@pytest.mark.parametrize("rpy", [(0.3, -0.7, 1.1), (-2.0, 1.2, 3.0), (0.1, math.pi / 2, 0.4), (0.0, -math.pi / 2, 2.0)])
def test_rpy_angles_inverts_rpy_matrix(rpy):
    R = rpy_matrix(*rpy)
    assert np.allclose(rpy_matrix(*rpy_angles(R)), R, atol=1e-12)


@pytest.mark.parametrize("base, field", [({"position": [0, 0]}, "base.position"), ({"rpy": "up"}, "base.rpy"),
                                         ({"where": 1}, "base.where")])
def test_bad_base(base, field):
    data = load(robot_path("planar3")).data
    data["base"] = base
    with pytest.raises(rdm.errors.RdmInputError) as e:
        parse(data)
    assert field in str(e.value) and "\n" not in str(e.value)


def test_base_collision_primitives_in_the_world():
    """The base body's primitives (written in frame {0}) are stored in the world, where the runtime
    places the base body; the links' stay in their own frames (whose poses are world poses)."""
    model, floor = mounted("rediestro_ceiling"), load_model(robot_path("rediestro"))
    R, p = np.array(model.base_rotation), np.array(model.base_position)
    assert floor.collision.on("base")
    for a, b in zip(model.collision.on("base"), floor.collision.on("base")):
        assert np.allclose(a.p0, R @ b.p0 + p) and np.allclose(a.p1, R @ b.p1 + p) and a.radius == b.radius
    assert model.collision.on("tool") == floor.collision.on("tool")

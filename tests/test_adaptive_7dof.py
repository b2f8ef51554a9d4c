"""The adaptive-7dof experiment: its plant (runtime.payload: the robot with a payload it does not
model) against Pinocchio with the payload appended as a body at the tool frame."""
from __future__ import annotations

import numpy as np
import pytest

import reference as ref
from conftest import get_robot
from rdm.errors import RdmInputError
from rdm.model import parse
from runtime import payload

PAYLOAD = dict(mass_kg=2.0, com_tool=[0.05, -0.02, 0.1],
               inertia_com=[[0.01, 0.001, 0.002], [0.001, 0.02, 0.003], [0.002, 0.003, 0.015]])


@pytest.mark.parametrize("name", ["planar3", "rediestro", "stanford"])
def test_payload_plant_matches_pinocchio(name):
    """M(q) (with armature), G(q) and inverse dynamics of the plant robot equal Pinocchio's model of the
    robot with the payload appended to the last joint at the tool placement (1e-10); without the payload
    they differ (so the comparison can fail)."""
    pin = pytest.importorskip("pinocchio")
    robot = get_robot(name, "casadi")
    plant = payload.plant_robot(robot, **PAYLOAD)
    pm = ref.pinocchio_model(robot.model)
    tool = pm.frames[pm.getFrameId("tool")]
    pm.appendBodyToJoint(tool.parentJoint, pin.Inertia(PAYLOAD["mass_kg"], np.array(PAYLOAD["com_tool"]),
                                                       np.array(PAYLOAD["inertia_com"])), tool.placement)
    data = pm.createData()
    rng = np.random.default_rng(5)
    for _ in range(5):
        q, qd, qdd = rng.uniform(-1.5, 1.5, (3, robot.n))
        M = pin.crba(pm, data, q)
        M = np.triu(M) + np.triu(M, 1).T
        assert np.max(np.abs(plant.mass_matrix(q) - M)) < 1e-10
        assert np.max(np.abs(plant.gravity(q) - pin.computeGeneralizedGravity(pm, data, q))) < 1e-10
        assert np.max(np.abs(plant.inverse_dynamics(q, qd, qdd) - pin.rnea(pm, data, q, qd, qdd))) < 1e-10
        assert np.max(np.abs(robot.mass_matrix(q) - M)) > 1e-2


def test_payload_file_keeps_everything_else():
    """A zero payload gives back the robot's own description (every field but name and description),
    motors, limits and collision model included; the same payload is one cached robot file."""
    robot = get_robot("rediestro", "casadi")
    m = robot.model
    same = parse(payload.description(m, m.name, (m.links[-1].mass, m.links[-1].com, m.links[-1].inertia)))
    a, b = m.canonical(), same.canonical()
    assert {k for k in a if a[k] != b[k]} <= {"description"}
    assert same.collision == m.collision
    p1, p2 = payload.plant_robot(robot, **PAYLOAD), payload.plant_robot(robot, **PAYLOAD)
    assert p1.directory == p2.directory and p1.name.startswith("rediestro_payload_")
    assert p1.model.total_mass == pytest.approx(m.total_mass + 2.0, abs=1e-12)
    assert payload.plant_robot(robot, 3.0, [0, 0, 0]).name != p1.name


@pytest.mark.parametrize("kw, field", [
    (dict(mass_kg=-1, com_tool=[0, 0, 0]), "plant.payload.mass_kg"),
    (dict(mass_kg=float("nan"), com_tool=[0, 0, 0]), "plant.payload.mass_kg"),
    (dict(mass_kg=1, com_tool=[0, 0]), "plant.payload.com"),
    (dict(mass_kg=1, com_tool=[0, 0, 0], inertia_com=[[1, 0, 0], [0, 1, 0], [0, 0, 3]]), "plant.payload.inertia"),
    (dict(mass_kg=1, com_tool=[0, 0, 0], inertia_com=[[1, 0.5, 0], [0, 1, 0], [0, 0, 1]]), "plant.payload.inertia"),
    (dict(mass_kg=1, com_tool=[0, 0, 0], inertia_com="heavy"), "plant.payload.inertia"),
])
def test_payload_bad_input(kw, field):
    with pytest.raises(RdmInputError) as e:
        payload.plant_robot(get_robot("planar3", "casadi"), **kw)
    assert e.value.field == field and "\n" not in str(e.value)

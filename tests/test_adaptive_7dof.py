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


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    from runtime.scenarios import run_scenario
    out = tmp_path_factory.mktemp("adaptive-7dof")
    s = run_scenario("adaptive-7dof", out=out, quiet=True)
    assert (out / "adaptive-7dof_measures.png").is_file()
    logs = {v: dict(np.load(out / f"log_{v}.npz")) for v in s["runs"]}
    return s["runs"], logs


FREE, CONTACT = 5, 8      # the last cycle's free-space excursion (segment 6) and 60 N contact (segment 9)


def _errors(entry):
    se = entry["segment_errors"]
    return se[FREE]["rms_position_error_m"], se[CONTACT]["rms_force_error_n"]


def test_adaptive_reaches_the_exact_model(runs):
    """Acceptance (issue 10): in the last cycle the adaptive run's free-space tracking and contact-force
    errors (RMS) are within 20 % of the exact model's, and the wrong model's are over 3x larger; the
    parameter-estimate error falls (below 80 % of its start); the exact model's is zero."""
    summary, _ = runs
    exact, wrong, adaptive = (_errors(summary[v]) for v in ("exact-model", "wrong-model", "adaptive"))
    for k in range(2):
        assert adaptive[k] <= 1.2 * exact[k]
        assert wrong[k] > 3 * adaptive[k]
    a = summary["adaptive"]
    assert a["parameter_error_final"] < 0.8 * a["parameter_error_initial"]
    assert summary["exact-model"]["parameter_error_max"] == pytest.approx(0.0, abs=1e-9)
    assert all(summary[v]["fault"] is None for v in summary)


def test_estimates_bounded_under_noise(runs):
    """+-15 N sensor noise: every estimate stays finite and inside the projection box at every instant,
    and the adaptive run's errors stay within 1.5x of what the same noise does to the exact model (the
    noise, not the adaptation, sets them)."""
    from runtime.loop import controller_theta, parameter_bounds
    from runtime.scenarios import load
    summary, logs = runs
    robot = get_robot("rediestro", "casadi")
    cfg = {c.name: c for c in load("adaptive-7dof", robot).runs}["adaptive-noise"]
    plant = payload.plant_robot(robot, **{"mass_kg": cfg.plant["payload"]["mass_kg"],
                                          "com_tool": cfg.plant["payload"]["com"],
                                          "inertia_com": cfg.plant["payload"]["inertia"]})
    a0 = controller_theta(robot, plant, cfg.controller["theta"], cfg.source)
    lo, hi = parameter_bounds(robot, a0, cfg.controller["projection"])
    a_hat = logs["adaptive-noise"]["a_hat"]
    assert np.all(np.isfinite(a_hat))
    assert np.all(a_hat >= lo - 1e-12) and np.all(a_hat <= hi + 1e-12)
    noisy, reference = _errors(summary["adaptive-noise"]), _errors(summary["exact-model-noise"])
    assert noisy[0] < 1.5 * reference[0] and noisy[1] < 1.5 * reference[1]

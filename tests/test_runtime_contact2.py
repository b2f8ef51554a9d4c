"""The second contact (environment.contact2, S4-5, 4.3.5b-4.3.9): a material point of a link against a
second plane. In the plant its force enters as -J_p^T F (J_p here by central differences of the point
placed with the generated link frames, not ca.c's Jacobian); the controller adds J_p^T F^ (the
-J_c1^T F_z term of 4.3.9); the force-controlled additional task of the original AHIC's RR drives the
point onto the plane with a bounded approach rate (|Zd| < |F^d| / b, C.3) and regulates its force."""
from __future__ import annotations

import textwrap

import numpy as np
import pytest

from rdm.errors import RdmInputError
from runtime.config import load_scenario
from runtime.loop import Simulation

from conftest import one_line_scenario_error, get_robot

Q0 = [-20, 60, -60]


@pytest.fixture(scope="module")
def planar():
    return get_robot("planar3", "casadi")


def _point(rob, q, body, p_local):
    o, R = rob.link_frames(q)
    return o[body - 1] + R[body - 1] @ p_local


def _jacobian(rob, q, body, p_local, h=1e-6):
    return np.array([(_point(rob, q + h * e, body, p_local) - _point(rob, q - h * e, body, p_local)) / (2 * h)
                     for e in np.eye(len(q))]).T


def _cfg(tmp_path, contact2: str, mode="original", duration=2.0):
    path = tmp_path / "c2.yaml"
    path.write_text(textwrap.dedent(f"""
        scenario: t
        initial: {{q_deg: {Q0}}}
        duration_s: {duration}
        task: {{segments: [{{T: 2, position: [0, 0, 0], orientation_flag: 0, S: '111111', M: [1, 1, 1, 1, 1, 1],
                             B: [120, 120, 120, 1, 1, 1], K: [3600, 3600, 3600, 0, 0, 0]}}]}}
        plant: {{friction: false, actuators: false, encoders: false, rate_hz: 5000}}
        sensor: {{filter: none, adc: false}}
        environment: {{contact2: {contact2}}}
        controller: {{mode: {mode}, rate_hz: 1000, wp: [1000, 1000, 0], wo: 0, wv: 0.01, jla: {{enabled: false}}}}
        """))
    return load_scenario(path, 3).runs[0]


def test_plant_feels_the_point_force(tmp_path, planar):
    """rt_plant_accel with the point 5 mm inside the plane and moving: M qdd = tau - h - J_p^T F,
    F = -(k d + c v_n) n (d the penetration depth, robot -> surface)."""
    body, pl = 2, np.array([0.3, 0.05, 0.0])
    q = np.radians(Q0)
    qd = np.array([0.2, -0.3, 0.1])
    p = _point(planar, q, body, pl)
    n = np.array([0.6, -0.8, 0.0])
    pt = p + 0.005 * n                                   # the point 5 mm behind the plane (inside)
    cfg = _cfg(tmp_path, f"{{body: {body}, point: {pl.tolist()}, surface: {{point: {pt.tolist()}, normal: "
                         f"{n.tolist()}, stiffness: 20000, damping: 30}}}}")
    sim = Simulation(planar, cfg)
    tau = np.array([3.0, -2.0, 1.0])
    qdd = np.zeros(3)
    qd_c = qd.copy()
    f = sim.ptr
    sim.core.lib.rt_plant_accel(sim.s, 0.0, f(q), f(qd_c), f(tau), 0, f(qdd))
    J = _jacobian(planar, q, body, pl)
    vn = n @ (J @ qd)
    F = -(20000 * 0.005 - 30 * vn) * n
    want = np.linalg.solve(planar.mass_matrix(q), tau - planar.bias_forces(q, qd) - J.T @ F)
    np.testing.assert_allclose(qdd, want, rtol=1e-7)


def test_controller_compensates_the_measured_point_force(tmp_path, planar):
    """Without the task the point force changes the command by exactly J_p^T F^."""
    cfg = _cfg(tmp_path, "{body: 3, point: [0, 0, 0], surface: {point: [0, 5, 0], normal: [0, -1, 0], stiffness: 1e4}}")
    sim = Simulation(planar, cfg)
    s, lib, f = sim.s, sim.core.lib, sim.ptr
    q, qd = np.radians(Q0) + 0.01, np.array([0.1, 0.2, -0.1])
    taus = []
    for F in ([0.0, 0.0, 0.0], [3.0, -40.0, 0.0]):
        lib.rt_reset(s, 0.0, f(np.radians(Q0)), f(np.zeros(3)))
        s.F2 = F
        tau = np.zeros(3)
        assert lib.rt_ctrl_step(s, 0.0, 0.0, f(q), f(qd), f(np.zeros(6)), f(tau)) == 0
        taus.append(tau)
    J = _jacobian(planar, q, 3, np.zeros(3))
    np.testing.assert_allclose(taus[1] - taus[0], J.T @ np.array([3.0, -40.0, 0.0]), rtol=1e-8, atol=1e-8)


def test_force_task_regulates_the_point_force_with_a_bounded_approach(tmp_path, planar):
    """Joint 3 (the origin of frame 3) 20 mm from a plane above it, F^d = -50 N along the plane's
    normal (pushing onto it), m 1, b 120: the approach rate stays below |F^d| / b = 0.417 m/s, the
    point's force settles to -50 N (measured -50.000; asserted within 0.1 %), the tool holds its
    position (measured error below 3e-5 m)."""
    q0 = np.radians(Q0)
    y3 = _point(planar, q0, 3, np.zeros(3))[1]
    cfg = _cfg(tmp_path, f"{{body: 3, point: [0, 0, 0], surface: {{point: [0, {y3 + 0.02}, 0], normal: [0, -1, 0], "
                         f"stiffness: 10000}}, task: {{m: 1, b: 120, select: 0, force_n: -50, weight: 1000}}}}")
    res = Simulation(planar, cfg).run()
    assert res.fault is None
    n = np.array([0.0, -1.0, 0.0])
    fz = res.log["F2"] @ n
    assert fz[-1] == pytest.approx(-50.0, rel=1e-3)
    assert np.all(fz <= 1e-12)                                          # never pulls
    zd = np.array([n @ (_jacobian(planar, q, 3, np.zeros(3)) @ qd) for q, qd in zip(res.log["q"], res.log["qd"])])
    assert np.max(np.abs(zd)) < 50.0 / 120.0
    assert np.max(np.abs(zd)) > 0.05                                    # it did move to the plane
    assert np.abs(res.log["P"] - res.log["Pd"]).max() < 1e-4


def test_the_task_runs_in_the_original_ahic_only(tmp_path, planar):
    cfg = _cfg(tmp_path, "{body: 3, point: [0, 0, 0], surface: {point: [0, 5, 0], normal: [0, -1, 0], stiffness: 1e4}, "
                         "task: {m: 1, b: 120, select: 0, force_n: -50}}", mode="modified")
    with pytest.raises(RdmInputError, match=r"environment.contact2.task: .*mode original"):
        Simulation(planar, cfg)


@pytest.mark.parametrize("section, field", [
    ("environment: {contact2: {body: 4, point: [0, 0, 0], surface: {point: [0, 0, 0], normal: [0, 1, 0], "
     "stiffness: 1}}}", "environment.contact2.body"),
    ("environment: {contact2: {body: 1, point: [0, 0], surface: {point: [0, 0, 0], normal: [0, 1, 0], "
     "stiffness: 1}}}", "environment.contact2.point"),
    ("environment: {contact2: {body: 1, point: [0, 0, 0], surface: {point: [0, 0, 0], normal: [0, 0, 0], "
     "stiffness: 1}}}", "environment.contact2.surface.normal"),
    ("environment: {contact2: {body: 1, point: [0, 0, 0], surface: {point: [0, 0, 0], normal: [0, 1, 0], "
     "stiffness: 1}, task: {m: 1, b: 1, select: 0}}}", "environment.contact2.task.force_n"),
    ("environment: {contact2: {body: 1, point: [0, 0, 0], surface: {point: [0, 0, 0], normal: [0, 1, 0], "
     "stiffness: 1}, task: {m: 1, b: 1, select: 1}}}", "environment.contact2.task.k"),
    ("environment: {contact2: {body: 1, point: [0, 0, 0], surface: {point: [0, 0, 0], normal: [0, 1, 0], "
     "stiffness: 1}, task: {m: 0, b: 1, select: 0, force_n: 1}}}", "environment.contact2.task.m"),
    ("plant: {payload: {mass_kg: -1}}", "plant.payload.mass_kg"),
    ("plant: {payload: {mass_kg: 1, com: [0, 0]}}", "plant.payload.com"),
    ("plant: {payload: {mass_kg: 1, inertia: [[1, 0, 0], [0, 1, 0], [0, 0, x]]}}", "plant.payload.inertia[2][2]"),
    ("plant: {payload: {mass_kg: 1, inertia: [[1, 2, 0], [0, 1, 0], [0, 0, 1]]}}", "plant.payload.inertia"),
])
def test_bad_contact2_and_payload_keys_are_one_line_errors_naming_the_field(tmp_path, section, field):
    assert f": {field}: " in one_line_scenario_error(tmp_path, section)

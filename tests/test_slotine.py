"""The Slotine-Li AHIC (controller mode slotine-li, 4.3.3-4.3.4, THESIS-SPEC C.4-C.5), checked by
other means than its C: the control step against numpy written from (4.3.12)-(4.3.19) on the
generated regressor and pose kernels (the reference qd_r, qdd_r from ca_reference, B's, tested there);
the orientation error's rate against a finite difference; the skew symmetry of Hdot - 2C with C from
the regressor; with exact forces and measurements the Lyapunov function V = 1/2 (s^T H s +
a~^T Gamma^-1 a~) (4.3.17) non-increasing and V-dot = -s^T K_D s; the estimates' convergence (Y a~ -> 0)
under excitation and the projection's bounds; the keys' one-line errors."""
from __future__ import annotations

import math
import textwrap

import numpy as np
import pytest

from rdm.errors import RdmInputError
from runtime.config import load_scenario
from runtime.frames import expso3
from runtime.loop import FRICTION_COMPENSATION_DEAD_BAND, Simulation, parameter_bounds
from runtime.plant import drives

from conftest import get_robot

SEG = "{{T: {T}, position: [{x}, {y}, 0], orientation_flag: 0, S: '111111', M: [1, 1, 1, 1, 1, 1], " \
      "B: [120, 120, 120, 1, 1, 1], K: [3600, 3600, 3600, 0, 0, 0]}}"
# an ideal plant (no friction, actuators, encoders; the sensor exact), the plane arm's two position rows
IDEAL = """
plant: {{friction: false, actuators: false, encoders: false, rate_hz: {plant_hz}{payload}}}
sensor: {{filter: none, adc: false}}
"""


@pytest.fixture(scope="module")
def planar():
    return get_robot("planar3", "casadi")


def _cfg(tmp_path, dof, text):
    path = tmp_path / "slotine.yaml"
    path.write_text(textwrap.dedent(text))
    return load_scenario(path, dof).runs[0]


def _planar_cfg(tmp_path, points, controller, rate=1000, plant_hz=5000, payload="", duration=None, q0=(-20, 60, -60)):
    segs = ", ".join(SEG.format(T=T, x=x, y=y) for T, x, y in points)
    return _cfg(tmp_path, 3, textwrap.dedent(f"""
        scenario: t
        initial: {{q_deg: {list(q0)}}}
        duration_s: {duration or points[-1][0]}
        task: {{segments: [{segs}]}}
        """) + IDEAL.format(plant_hz=plant_hz, payload=payload) + textwrap.dedent(f"""
        controller: {{mode: slotine-li, rate_hz: {rate}, wp: [1000, 1000, 0], wo: 0, wv: 1, {controller}}}
        """))


def _skew(w):
    return np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])


def _vect(E):
    return 0.5 * np.array([E[2, 1] - E[1, 2], E[0, 2] - E[2, 0], E[1, 0] - E[0, 1]])


def test_the_control_step_equals_the_equations(tmp_path, red):
    """REDIESTRO in contact-free motion with a measured wrench, friction compensation and adaptation:
    tau = Y(q, qd, qd_r, qdd_r) a^ - K_D s + J^T F^ + f^ and the projected Euler step of a^, to 1e-12,
    the reference (4.3.12) built here from the ACT state the step leaves in the struct."""
    cfg = _cfg(tmp_path, 7, """
        scenario: t
        initial: {q_deg: [0, 30, 0, 60, 0, 45, 0]}
        cframe: {rpy_deg: [10, -20, 30]}
        task: {segments: [{T: 2, position: [0.05, -0.02, 0.03], orientation: [5, -5, 10], S: '111111',
                           M: [1, 1, 1, 1, 1, 1], B: [120, 120, 120, 20, 20, 20], K: [3600, 3600, 3600, 100, 100, 100]}]}
        controller: {mode: slotine-li, lambda_x: [8, 9, 10, 11, 12, 13], kd: [30, 31, 32, 33, 34, 35, 36],
                     gamma: 0.7, theta: nominal, projection: {relative: 0.01, absolute: 0.001},
                     friction_compensation: true, friction_scale: 1.3, wv: 0.5}
        """)
    sim = Simulation(red, cfg)
    s, lib, n = sim.s, sim.core.lib, 7
    C = sim.C
    p = lambda x: sim.ptr(np.ascontiguousarray(x, float))  # noqa: E731
    coul, _, visc = drives.friction_params(red.model)
    rng = np.random.default_rng(5)
    tau = np.zeros(n)
    assert lib.rt_ctrl_step(s, 0.0, 0.0, p(cfg.q0), p(np.zeros(n)), p(np.zeros(6)), sim.ptr(tau)) == 0
    lam = np.array(cfg.controller["lambda_x"])
    kd = np.array(cfg.controller["kd"])
    lo, hi = sim.slotine["a_lo"], sim.slotine["a_hi"]
    for k, t in enumerate((0.005, 0.4, 0.9, 1.7)):
        qm = cfg.q0 + rng.uniform(-0.05, 0.05, n)
        qdm = rng.uniform(-0.3, 0.3, n)
        qdm[2] = 0.3 * FRICTION_COMPENSATION_DEAD_BAND
        wt = rng.uniform(-5, 5, 6)
        a_before = sim.slotine["a_hat"].copy()
        assert lib.rt_ctrl_step(s, t, 0.005, p(qm), p(qdm), p(wt), sim.ptr(tau)) == 0
        # the measured state in {C}
        pos, R, J, _ = red.pose_jacobian_jdot(qm, qdm)
        P, V = C.R.T @ (pos - C.p), C.R.T @ (J[:3] @ qdm)
        Rct, w = C.R.T @ R, C.R.T @ (J[3:] @ qdm)
        Pt, Vt, At = np.array(list(s.Pt)), np.array(list(s.Vt)), np.array(list(s.At))
        Rt, Wt, Wdt = np.array(list(s.Rt)).reshape(3, 3), np.array(list(s.Wt)), np.array(list(s.Wdt))
        E = Rt @ Rct.T
        Ed = _skew(Wt) @ E - E @ _skew(w)
        xr = np.concatenate([C.R @ (Vt - lam[:3] * (P - Pt)), C.R @ (Wt + lam[3:] * _vect(E))])
        ar = np.concatenate([C.R @ (At - lam[:3] * (V - Vt)), C.R @ (Wdt + lam[3:] * _vect(Ed))])
        qd_r, qdd_r = sim.avoidance.reference(t, qm, qdm, xr, ar)
        sv = qdm - qd_r
        Y = red.regressor(qm, qdm, qd_r, qdd_r)
        fb = np.concatenate([R @ wt[:3], R @ wt[3:]])
        sg = np.where(np.abs(qdm) > FRICTION_COMPENSATION_DEAD_BAND, np.sign(qdm), qdm / FRICTION_COMPENSATION_DEAD_BAND)
        want = Y @ a_before - kd * sv + J.T @ fb + 1.3 * (coul * sg + visc * qdm)
        np.testing.assert_allclose(tau, want, rtol=1e-12, atol=1e-12 * np.abs(want).max())
        np.testing.assert_allclose(list(s.c_qd_r), qd_r, rtol=1e-13, atol=1e-13)
        a_want = np.clip(a_before - 0.005 * 0.7 * (Y.T @ sv), lo, hi)
        np.testing.assert_allclose(sim.slotine["a_hat"], a_want, rtol=1e-13, atol=1e-15)
        if k == 3:
            assert np.any(a_want != a_before - 0.005 * 0.7 * (Y.T @ sv))     # the 1 % box was hit


def test_orientation_error_rate_is_the_time_derivative(tmp_path):
    """d/dt vect(R^t R^T) = vect([w^t]x E - E [w]x), E = R^t R^T, against a central difference along
    R^t(h) = exp([w^t] h) R^t, R(h) = exp([w] h) R."""
    rng = np.random.default_rng(2)
    for _ in range(5):
        Rt, R = expso3(rng.normal(size=3)), expso3(rng.normal(size=3))
        wt, w = rng.normal(size=3), rng.normal(size=3)
        E = Rt @ R.T
        h = 1e-6
        num = (_vect(expso3(wt * h) @ Rt @ (expso3(w * h) @ R).T) - _vect(expso3(-wt * h) @ Rt @ (expso3(-w * h) @ R).T)) / (2 * h)
        np.testing.assert_allclose(_vect(_skew(wt) @ E - E @ _skew(w)), num, atol=1e-8)


@pytest.mark.parametrize("name", ["planar3", "rediestro"])
def test_hdot_minus_2c_is_skew_with_c_from_the_regressor(name):
    """s^T (Hdot - 2C) s = 0 (the property V-dot = -s^T K_D s uses), C s = Y(q, qd, s, 0) theta - G with
    G = Y(q, 0, 0, 0) theta, Hdot along qd by a central difference of the mass matrix."""
    rob = get_robot(name, "casadi")
    n, theta = rob.dof, rob.base_parameters.values
    rng = np.random.default_rng(7)
    for _ in range(5):
        q, qd, s = rng.uniform(-1, 1, n), rng.uniform(-1, 1, n), rng.uniform(-1, 1, n)
        Cs = rob.regressor(q, qd, s, np.zeros(n)) @ theta - rob.regressor(q, np.zeros(n), np.zeros(n), np.zeros(n)) @ theta
        h = 1e-6
        Hd = (rob.mass_matrix(q + h * qd) - rob.mass_matrix(q - h * qd)) / (2 * h)
        assert abs(s @ Hd @ s - 2 * s @ Cs) < 1e-7 * max(1.0, abs(s @ Hd @ s))


def _lyapunov(planar, res, sim, gamma, kd):
    """V (4.3.17) and s^T K_D s at the log's instants (the plant's true state and H)."""
    theta = sim.plant.base_parameters.values
    s = res.log["s"]
    H = np.array([sim.plant.mass_matrix(q) for q in res.log["q"]])
    at = theta - res.log["a_hat"]
    V = 0.5 * (np.einsum("ki,kij,kj->k", s, H, s) + (at * at / gamma).sum(axis=1))
    return V, (s * s * kd).sum(axis=1)


def test_lyapunov_function_non_increasing_with_exact_forces(tmp_path, planar):
    """planar3 carrying a 2 kg payload the controller starts without (theta nominal), free motion, the
    measurements exact, the controller at 10 kHz: V falls at every instant (allowance for the
    zero-order hold's O(T) error: a rise of 1e-6 V(0); measured: every step a fall, the smallest by
    7e-8 V(0)), from 0.861 to 0.331, and V(T) - V(0) = -int s^T K_D s dt within 1 % (measured 0.17 %;
    0.84 % at 2 kHz, the hold's O(T))."""
    gamma, kd = 5.0, 50.0
    cfg = _planar_cfg(tmp_path, [(0.8, 0.2, -0.1), (1.6, -0.1, 0.15), (2.0, 0.0, 0.0)],
                      f"theta: nominal, gamma: {gamma}, projection: none", rate=10000, plant_hz=20000,
                      payload=", payload: {mass_kg: 2, com: [0.05, 0, 0]}")
    sim = Simulation(planar, cfg)
    res = sim.run()
    assert res.fault is None
    V, D = _lyapunov(planar, res, sim, gamma, kd)
    t = res.t
    assert np.max(np.diff(V)) < 1e-6 * V[0]
    assert V[-1] < 0.5 * V[0]
    dissipated = np.sum(0.5 * (D[1:] + D[:-1]) * np.diff(t))
    assert (V[0] - V[-1]) == pytest.approx(dissipated, rel=0.01)


def test_lyapunov_function_non_increasing_in_contact_with_exact_force_measurement(tmp_path, planar):
    """The same in contact (4.3.20 with F~ = 0): the tip pressing -20 N on a 10 kN/m plane while it
    slides 10 cm along it, the force measured exactly (no filter, noise or ADC): V falls at every
    instant (allowance 1e-6 V(0); measured: the smallest fall 5e-8 V(0)), 0.861 -> 0.388, and the
    balance with int s^T K_D s holds within 1 % (measured 0.30 %)."""
    cfg = _cfg(tmp_path, 3, textwrap.dedent("""
        scenario: t
        initial: {q_deg: [-20, 60, -60]}
        duration_s: 2
        task: {segments: [{T: 1, position: [0.05, 0, 0], orientation_flag: 0, S: '101111', M: [1, 1, 1, 1, 1, 1],
                           B: [120, 120, 120, 1, 1, 1], K: [3600, 0, 3600, 0, 0, 0], F: [0, -20, 0, 0, 0, 0]},
                          {T: 2, position: [-0.05, 0, 0], orientation_flag: 0, S: '101111', M: [1, 1, 1, 1, 1, 1],
                           B: [120, 120, 120, 1, 1, 1], K: [3600, 0, 3600, 0, 0, 0], F: [0, -20, 0, 0, 0, 0]}]}
        environment: {surface: {frame: C, point: [0, -0.01, 0], normal: [0, 1, 0], stiffness: 10000}}
        """) + IDEAL.format(plant_hz=20000, payload=", payload: {mass_kg: 2, com: [0.05, 0, 0]}") + textwrap.dedent("""
        controller: {mode: slotine-li, rate_hz: 10000, wp: [1000, 1000, 0], wo: 0, wv: 1, theta: nominal, gamma: 5,
                     projection: none}
        """))
    sim = Simulation(planar, cfg)
    res = sim.run()
    assert res.fault is None
    assert res.log["F"][-1, 1] == pytest.approx(-20.0, rel=0.01) and res.log["F"][:, 1].min() < -20.0
    V, D = _lyapunov(planar, res, sim, 5.0, 50.0)
    assert np.max(np.diff(V)) < 1e-6 * V[0]
    assert V[-1] < 0.5 * V[0]
    dissipated = np.sum(0.5 * (D[1:] + D[:-1]) * np.diff(res.t))
    assert (V[0] - V[-1]) == pytest.approx(dissipated, rel=0.01)


def test_estimates_converge_under_excitation_and_stay_in_the_box(tmp_path, planar):
    """Repeated point-to-point motions over the plane: the prediction error Y(q, qd, qd_r, qdd_r) a~ of
    the estimates falls (RMS over the last second below 30 % of the first second's; measured 5.6 -> 1.1
    N m, 19 %: the motions excite only some combinations, a~ itself need not vanish); a tight box
    (5 % + 0.01) is hit and never left."""
    pts = [(0.5 * (k + 1), 0.1 * math.cos(k), 0.075 * math.sin(1.7 * k)) for k in range(10)]
    cfg = _planar_cfg(tmp_path, pts, "theta: nominal, gamma: 20",
                      payload=", payload: {mass_kg: 1, com: [0.05, 0, 0]}")
    sim = Simulation(planar, cfg)
    res = sim.run()
    assert res.fault is None
    theta = sim.plant.base_parameters.values
    L = res.log
    err = np.array([np.linalg.norm(planar.regressor(q, qd, qr, ar) @ (theta - a))
                    for q, qd, qr, ar, a in zip(L["q"], L["qd"], L["qd_r"], L["qdd_t"], L["a_hat"])])
    t = res.t
    first, last = err[(t > 0.0) & (t <= 1.0)], err[t > t[-1] - 1.0]
    assert np.sqrt(np.mean(last ** 2)) < 0.3 * np.sqrt(np.mean(first ** 2))
    # the projection
    cfg = _planar_cfg(tmp_path, pts[:4], "theta: nominal, gamma: 20, projection: {relative: 0.05, absolute: 0.01}",
                      payload=", payload: {mass_kg: 1, com: [0.05, 0, 0]}")
    sim = Simulation(planar, cfg)
    res = sim.run()
    lo, hi = parameter_bounds(planar, sim.theta0, {"relative": 0.05, "absolute": 0.01})
    a = res.log["a_hat"]
    assert np.all(a >= lo) and np.all(a <= hi)
    assert np.any(np.isclose(a, lo, rtol=0, atol=1e-15) | np.isclose(a, hi, rtol=0, atol=1e-15))


def test_sign_constraint_only_on_positive_combinations(planar):
    """planar3's ZZ1 = ZZ1 + Ia1 + 0.5625 (M2 + M3) and Ia2 are >= 0; MX1 (first moments) is not."""
    names = list(planar.base_parameters.names)
    a0 = planar.base_parameters.values
    lo, hi = parameter_bounds(planar, a0, {"relative": 10.0, "absolute": 1.0})
    assert lo[names.index("ZZ1")] == 0.0 and lo[names.index("Ia2")] == 0.0
    assert lo[names.index("MX1")] < 0.0 and lo[names.index("MY3")] == -1.0
    np.testing.assert_array_equal(hi, a0 + 10 * np.abs(a0) + 1.0)


@pytest.mark.parametrize("controller, field", [
    ("mode: slotine-li, wv: [1, 2, 3]", "controller.wv"),
    ("mode: slotine-li, jla: {enabled: false}", "controller.jla"),
    ("mode: slotine-li, theta: true", "controller.theta"),
    ("mode: slotine-li, theta: {mass_scale: 0}", "controller.theta.mass_scale"),
    ("mode: slotine-li, gamma: -1", "controller.gamma"),
    ("mode: slotine-li, lambda_x: [1, 2]", "controller.lambda_x"),
    ("mode: slotine-li, kd: -1", "controller.kd[0]"),
    ("mode: slotine-li, projection: {relative: -1}", "controller.projection.relative"),
    ("mode: slotine-li, projection: {box: 1}", "controller.projection.box"),
])
def test_bad_slotine_keys_are_one_line_errors_naming_the_field(tmp_path, controller, field):
    with pytest.raises(RdmInputError) as e:
        _cfg(tmp_path, 3, f"""
            scenario: t
            initial: {{q_deg: [0, 0, 0]}}
            task: {{segments: [{SEG.format(T=1, x=0, y=0)}]}}
            controller: {{{controller}}}
            """)
    assert f": {field}: " in str(e.value) and "\n" not in str(e.value)


def test_loop_refuses_what_it_cannot_run(tmp_path, planar):
    cfg = _planar_cfg(tmp_path, [(1, 0, 0)], "gamma: [1, 2]")
    with pytest.raises(RdmInputError, match=r"controller.gamma: expected one value or 11 "):
        Simulation(planar, cfg)
    cfg = _cfg(tmp_path, 3, f"""
        scenario: t
        initial: {{q_deg: [0, 0, 0]}}
        task: {{segments: [{SEG.format(T=1, x=0, y=0)}]}}
        plant: {{payload: {{mass_kg: 1}}}}
        controller: {{mode: modified}}
        """)
    with pytest.raises(RdmInputError, match=r"plant.payload: needs controller.mode slotine-li"):
        Simulation(planar, cfg)
    import yaml
    import rdm
    from rdm.model import parse
    from conftest import robot_path
    data = yaml.safe_load(robot_path("planar3").read_text())
    data.pop("collision")
    bare = rdm.load(parse(data), out=tmp_path / "generated")
    with pytest.raises(RdmInputError, match=r"controller.mode: .* needs the robot's collision: section"):
        Simulation(bare, _planar_cfg(tmp_path, [(1, 0, 0)], "theta: nominal"))


def test_the_plant_carries_the_payload_the_controller_does_not_know(tmp_path, planar):
    """plant.payload: the loop integrates the payload robot (runtime.payload.plant_robot) while the
    controller's a^ is what theta says; fixed parameters (gamma 0): with theta plant the arm tracks its
    ACT (measured 0.36 mm), with theta nominal it sags under the unknown 2 kg (measured 216 mm;
    asserted: more than 100 times worse)."""
    pts = [(2.0, 0.2, -0.1), (3.0, 0.2, -0.1)]
    err = {}
    for theta in ("plant", "nominal"):
        cfg = _planar_cfg(tmp_path, pts, f"theta: {theta}", payload=", payload: {mass_kg: 2, com: [0.05, 0, 0]}")
        sim = Simulation(planar, cfg)
        assert sim.plant is not planar and sim.plant.name.startswith("planar3_payload_")
        want = (sim.plant if theta == "plant" else planar).base_parameters.values
        res = sim.run()
        assert res.fault is None
        np.testing.assert_array_equal(res.log["a_hat"], np.broadcast_to(want, res.log["a_hat"].shape))
        err[theta] = np.abs(res.log["P"] - res.log["Pt"]).max()
    assert not np.allclose(sim.plant.base_parameters.values, planar.base_parameters.values)
    assert err["nominal"] > 100 * err["plant"]


def test_theta_of_the_scaled_model_is_the_scaled_files(tmp_path, planar):
    """theta {mass_scale 1.3, first_moment_scale 1.2}: a^(0) is base_parameters.of the robot file with
    every mass x 1.3 and every centre of mass x 1.2 / 1.3 written into its YAML (the inertia about the
    CoM kept); MX3 (link 3's first moment alone) x 1.2 exactly."""
    import yaml
    from rdm.model import parse
    from conftest import robot_path
    data = yaml.safe_load(robot_path("planar3").read_text())
    for link in data["links"]:
        link["mass"] *= 1.3
        link["com"] = [c * 1.2 / 1.3 for c in link["com"]]
    want = planar.base_parameters.of(parse(data))
    cfg = _planar_cfg(tmp_path, [(1, 0, 0)], "theta: {mass_scale: 1.3, first_moment_scale: 1.2}")
    sim = Simulation(planar, cfg)
    np.testing.assert_allclose(sim.theta0, want, rtol=1e-14, atol=1e-15)
    k = planar.base_parameters.names.index("MX3")
    assert sim.theta0[k] == pytest.approx(1.2 * planar.base_parameters.values[k], rel=1e-14)

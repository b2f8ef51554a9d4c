"""The additional-task rows of configuration control beyond collisions (csrc/ca.c, runtime/avoidance.py),
proven independently: the optimisation task (2.3.22-2.3.28; jla-p 2.4.7-2.4.8, task compatibility
2.4.15-2.4.16) and the joint-combination task, their J_c against central differences of Z(q), their
bias Jdot_c qd against second differences, Z = 0 at the minimiser of psi on the planar arm's
self-motion manifold (golden-section search in numpy), the C against the numpy reference, the force
ellipsoid's major axis against numpy's eigh (B.6: the SMALLEST eigenvalue of J J^T), and ca_reference
(C.4) against numpy's least squares and a central difference in time; ca_point_kinematics against the
robot's point kinematics."""
import math

import numpy as np
import pytest

from conftest import get_robot
from rdm.errors import RdmInputError
from runtime.avoidance import ConfigurationControl, Settings, force_ellipsoid, line_trajectory
from runtime.obstacles import Obstacle

PLANAR = dict(wp=(1.0, 1.0, 0.0), wo=(0.0, 0.0, 0.0))          # the 2-D tip position (m = 2, n = 3)
L = (0.75, 0.75, 0.5)
Q0 = np.radians([20.0, 40.0, -50.0])
QD = np.array([0.3, -0.5, 0.7])
OPTS = [("jla-p", 2.0), ("jla-p", 4.0), ("jla-p", 6.0), ("compatibility", 2.0)]


def planar(**kw):
    s = dict(PLANAR, avoidance=False, self_collision=False)
    s.update(kw)
    return ConfigurationControl(get_robot("planar3", "casadi"), Settings(**s))


def z_of(cc, q):
    cc.rows(0.0, q)
    return cc.record()["opt_z"]


@pytest.mark.parametrize("robot,opt,p", [("planar3", o, p) for o, p in OPTS]
                         + [("rediestro", "jla-p", 4.0), ("rediestro", "compatibility", 2.0)])
def test_jc_and_bias_against_finite_differences_of_z(robot, opt, p):
    """J_c = dZ/dq (2.3.28) to 1e-7 of central differences of the C's own Z; the level-1 target with
    kv_ca = 0 is -Jdot_c qd = -d^2 Z/dt^2 at qdd = 0 (second differences along qd, 1e-5)."""
    rng = np.random.default_rng(3)
    rob = get_robot(robot, "casadi")
    extra = PLANAR if robot == "planar3" else {}
    cc = ConfigurationControl(rob, Settings(opt=opt, opt_p=p, opt_u=(0.3, 0.9, 0.1), kv_ca=0.0, avoidance=False,
                                            self_collision=False, **extra))
    for _ in range(3):
        q = Q0 + rng.uniform(-0.3, 0.3, 3) if robot == "planar3" else rng.uniform(-0.8, 0.8, rob.n)
        qd = rng.uniform(-1, 1, rob.n)
        J, w, z = cc.rows(0.0, q)
        h = 1e-6
        fd = np.array([(z_of(cc, q + h * e) - z_of(cc, q - h * e)) / (2 * h) for e in np.eye(rob.n)])
        assert np.abs(J[-1] - fd).max() < 1e-7 * max(1.0, np.abs(fd).max())
        _, _, z1 = cc.rows(0.0, q, qd, level=1)
        h = 1e-4
        second = (z_of(cc, q + h * qd) - 2 * z_of(cc, q) + z_of(cc, q - h * qd)) / h ** 2
        assert abs(-z1[-1] - second) < 1e-5 * max(1.0, abs(second))


@pytest.mark.parametrize("opt,p", OPTS)
def test_c_rows_equal_the_numpy_reference(opt, p):
    """Z, psi / phi, J_c and the target of the C equal numpy's (SVD null vector, closed-form or
    polarised Jacobian derivatives, J_c by central differences), and so does the whole step."""
    cc = planar(opt=opt, opt_p=p, angle_c=(0.0, 0.0, 1.0), angle=math.radians(-60))
    for q in (Q0, Q0 + [0.2, -0.3, 0.4]):
        J, w, z = cc.rows(0.0, q)
        rec, ref = cc.record(), cc.reference_task_rows(q)
        assert abs(rec["opt_z"] - ref["opt_z"]) < 1e-12 and abs(rec["opt_index"] - ref["opt_index"]) < 1e-12
        assert rec["angle_z"] == pytest.approx(q[2], abs=1e-15)
        assert np.abs(J - ref["J"]).max() < 1e-8 and np.abs(z - ref["target"]).max() < 1e-12
        assert np.array_equal(w, ref["w"])
        row = line_trajectory([1.2, 0.5, 0], np.eye(3), [1.2, 0.5, 0], np.eye(3), 1.0)[0]
        assert np.abs(cc.step(0.0, q, row) - cc.reference_step(0.0, q, row)).max() < 1e-8


def self_motion(x, y, phi):
    """q of the planar arm with its tip at (x, y) and absolute tool angle phi (elbow q2 > 0)."""
    wx, wy = x - L[2] * math.cos(phi), y - L[2] * math.sin(phi)
    c2 = (wx * wx + wy * wy - L[0] ** 2 - L[1] ** 2) / (2 * L[0] * L[1])
    q2 = math.acos(c2)
    q1 = math.atan2(wy, wx) - math.atan2(L[1] * math.sin(q2), L[0] + L[1] * math.cos(q2))
    return np.array([q1, q2, phi - q1 - q2])


@pytest.mark.parametrize("opt,p", OPTS)
def test_z_vanishes_at_the_minimiser_on_the_self_motion_manifold(opt, p):
    """Tip fixed at (1.1, 0.6): psi minimised over the 1-D self-motion (the tool angle phi: a grid,
    then golden-section search to 1e-11 rad); Z = N_e^T dpsi/dq is 0 there (the optimality condition
    2.3.25) and changes sign across."""
    cc = planar(opt=opt, opt_p=p)
    psi = lambda phi: cc.reference_objective(self_motion(1.1, 0.6, phi))[0]
    grid = np.linspace(-1.35, 2.35, 371)
    k = int(np.argmin([psi(x) for x in grid]))
    assert 0 < k < len(grid) - 1                        # an interior minimum
    a, b, g = grid[k - 1], grid[k + 1], (math.sqrt(5) - 1) / 2
    while b - a > 1e-11:
        c, d = b - g * (b - a), a + g * (b - a)
        a, b = (a, d) if psi(c) < psi(d) else (c, b)
    x = (a + b) / 2
    q = self_motion(1.1, 0.6, x)
    assert np.allclose(get_robot("planar3", "casadi").pose_jacobian_jdot(q, np.zeros(3))[0][:2], [1.1, 0.6])
    scale = max(abs(z_of(cc, self_motion(1.1, 0.6, x + d))) for d in (-0.1, 0.1))
    assert abs(z_of(cc, q)) < 1e-6 * scale
    assert z_of(cc, self_motion(1.1, 0.6, x - 0.05)) * z_of(cc, self_motion(1.1, 0.6, x + 0.05)) < 0


def test_force_ellipsoid_major_axis_is_the_smallest_eigenvalue():
    """B.6 (a thesis error, Q-30): the major axis of F^T (J J^T) F = 1 is the eigenvector of the
    SMALLEST eigenvalue of J J^T, with alpha = lambda_min^-1/2, the largest transfer ratio over all
    unit directions (a brute-force sweep); the compatibility index phi = alpha^2 along it equals the C's."""
    rob = get_robot("planar3", "casadi")
    q = Q0
    J = rob.pose_jacobian_jdot(q, np.zeros(3))[2][:2]
    lam, vec = np.linalg.eigh(J @ J.T)
    ax = force_ellipsoid(J)
    assert np.allclose(abs(ax["major_axis"] @ vec[:, 0]), 1.0) and ax["alpha_major"] == pytest.approx(lam[0] ** -0.5)
    assert ax["alpha_minor"] == pytest.approx(lam[1] ** -0.5)
    angles = np.linspace(0, math.pi, 3601)
    alphas = [(np.array([math.cos(a), math.sin(a)]) @ J @ J.T @ np.array([math.cos(a), math.sin(a)])) ** -0.5
              for a in angles]
    assert max(alphas) == pytest.approx(ax["alpha_major"], rel=1e-6)
    cc = planar(opt="compatibility", opt_u=(*ax["major_axis"], 0.0))
    cc.rows(0.0, q)
    assert cc.record()["opt_index"] == pytest.approx(lam[0] ** -1, rel=1e-12)


def phi_on_manifold(cc, x):
    cc.rows(0.0, self_motion(1.1, 0.6, x))
    return cc.record()["opt_index"]


def test_compatibility_task_raises_alpha_along_u_to_its_optimum_with_the_tip_held():
    """The tip held at (1.1, 0.6), u = y (S4-4's force direction): with the task alpha^2 along y rises
    monotonically to the local maximum of phi on the self-motion manifold (a grid of the tool angle
    1.5 .. 2.3 rad; 99 % of the rise); the tip stays put (W_P = 100 W_c: with equal weights the
    least squares lets the tip drift ~5 mm to raise phi beyond the manifold's maximum, then come back);
    without the task the arm does not move."""
    row = line_trajectory([1.1, 0.6, 0], np.eye(3), [1.1, 0.6, 0], np.eye(3), 6.0)
    q0 = self_motion(1.1, 0.6, 1.5)
    off = planar().run(q0, row)
    cc = planar(wp=(100.0, 100.0, 0.0), opt="compatibility", opt_u=(0.0, 1.0, 0.0), opt_w=1.0, opt_kz=10.0)
    on = cc.run(q0, row)
    phi = on.log["opt_index"]
    best = max(phi_on_manifold(cc, x) for x in np.linspace(1.5, 2.3, 81))
    assert np.abs(off.log["qd"]).max() < 1e-12
    assert np.all(np.diff(phi) > -1e-8) and phi[-1] > phi[0] + 0.99 * (best - phi[0])
    assert abs(on.log["opt_z"][-1]) < 1e-3 * abs(on.log["opt_z"][0])
    assert np.abs(on.log["ep"][:, :2]).max() < 1e-3


def test_the_stationarity_task_also_converges_to_a_maximum_of_psi():
    """Z^d = 0 (2.3.25) is stationarity, not descent: from a tool angle of 0.3 rad the compatibility task
    drives Z to 0 at the MINIMUM of phi (~0.65 rad, the maximum of psi = -phi), not to phi's maxima
    at -1.15 and 1.95 rad. J_c qdot = -K_z Z is Newton's method on Z = dpsi/ds along the manifold: it
    moves to where |Z| decreases, so the basins end at the extrema of Z (the inflections of psi,
    here ~-0.65 and ~1.35 rad), and a maximum of psi attracts like a minimum. (Weights 100 and 1e4 for the
    tip: psi is flat there, and with W_c = 1 the damping W_v = 0.01 slows the row ~10x.)"""
    row = line_trajectory([1.1, 0.6, 0], np.eye(3), [1.1, 0.6, 0], np.eye(3), 3.0)
    cc = planar(wp=(1e4, 1e4, 0.0), opt="compatibility", opt_u=(0.0, 1.0, 0.0), opt_w=100.0, opt_kz=10.0)
    on = cc.run(self_motion(1.1, 0.6, 0.3), row)
    worst = min(phi_on_manifold(cc, x) for x in np.linspace(0.3, 1.0, 701))
    assert on.log["opt_index"][-1] < on.log["opt_index"][0]
    assert on.log["opt_index"][-1] == pytest.approx(worst, rel=1e-6)
    assert abs(on.log["opt_z"][-1]) < 1e-3 * abs(on.log["opt_z"][0])


def test_joint_combination_task_holds_q3():
    """Z = q3 (S4-7's tool orientation read as the joint, Q-39) driven from -128 to -85 deg with the tip
    held: the tip's error is the Euler step's (q3 starts at ~3.7 rad/s; < 5 mm, K_pp removes it)."""
    row = line_trajectory([1.1, 0.6, 0], np.eye(3), [1.1, 0.6, 0], np.eye(3), 3.0)
    run = planar(wp=(1e4, 1e4, 0.0), angle_c=(0.0, 0.0, 1.0), angle=math.radians(-85), angle_w=100.0, angle_k=5.0).run(
        self_motion(1.1, 0.6, -0.6), row)
    assert math.degrees(run.log["q"][-1, 2]) == pytest.approx(-85, abs=0.05)
    assert np.abs(run.log["ep"][:, :2]).max() < 5e-3 and np.abs(run.log["ep"][-1, :2]).max() < 1e-9


def test_point_kinematics_equals_the_robots():
    """ca_point_kinematics: p, v, J, Jdot qd of a link point and the tool point equal the loader's."""
    rob = get_robot("rediestro", "casadi")
    cc = ConfigurationControl(rob, Settings(avoidance=False))
    rng = np.random.default_rng(1)
    q, qd, r = rng.uniform(-1, 1, 7), rng.uniform(-1, 1, 7), rng.uniform(-0.1, 0.1, 3)
    for body in (0, 3, 7, 8):
        ours = cc.point_kinematics(q, qd, body, r)
        ref = rob.point_kinematics(q, qd, body, r)
        for a, b in zip(ours, ref):
            assert np.abs(a - b).max() < 1e-12
    with pytest.raises(RdmInputError, match="body"):
        cc.point_kinematics(q, qd, 9, r)


def reference_setup():
    """The planar arm with JLA, a moving ball beside link 1 (a collision row: gap 28 .. 107 mm along the
    path, inside its 0.35 m margin, Colbaugh weights below their cap) and jla-p."""
    ball = Obstacle("ball", "sphere", (0.3, 0.0, 0.0), (0.3, 0.0, 0.0), 0.05, 0.4, amp=(0.05, 0.03, 0.0),
                    omega=2.0)
    s = Settings(**PLANAR, wv=0.05, jla=True, wc_mode="colbaugh", self_collision=False, opt="jla-p", opt_p=4.0)
    return ConfigurationControl(get_robot("planar3", "casadi"), s, [ball])


def path(t):
    q = Q0 + np.array([0.3 * math.sin(t), 0.2 * math.cos(1.3 * t), -0.4 * math.sin(0.7 * t)])
    qd = np.array([0.3 * math.cos(t), -0.26 * math.sin(1.3 * t), -0.28 * math.cos(0.7 * t)])
    xr = np.array([0.1 * math.cos(t), 0.2 * math.sin(2 * t), 0, 0, 0, 0])
    ar = np.array([-0.1 * math.sin(t), 0.4 * math.cos(2 * t), 0, 0, 0, 0])
    return q, qd, xr, ar


def test_reference_velocity_is_the_weighted_least_squares():
    """qd_r of ca_reference minimises (2.3.20): numpy lstsq of the stacked sqrt(W) rows (main task,
    collision rows, optimisation row, JLA rows e_i, W_v), rows from the numpy reference."""
    cc = reference_setup()
    seen = set()
    for t in np.linspace(0.0, 3.0, 13):
        q, qd, xr, ar = path(t)
        qd_r, _ = cc.reference(t, q, qd, xr, ar)
        rows, tasks = cc.reference_rows(t, q), cc.reference_task_rows(q)
        Jm = cc.robot.pose_jacobian_jdot(q, np.zeros(3))[2]
        M, y = [Jm[:2]], [xr[:2]]
        for r in (rows, tasks):
            M.append(np.sqrt(r["w"])[:, None] * r["J"])
            y.append(np.sqrt(r["w"]) * r["target"])
        for i in range(3):
            wj, qm = cc.jla_weight(i, q[i])
            M.append(math.sqrt(wj) * np.eye(3)[i:i + 1])
            y.append([math.sqrt(wj) * cc.settings.jla_kc * (qm - q[i])])
        M.append(math.sqrt(cc.settings.wv) * np.eye(3))
        y.append(np.zeros(3))
        x = np.linalg.lstsq(np.vstack(M), np.concatenate(y), rcond=None)[0]
        assert np.abs(qd_r - x).max() < 1e-7 * max(1.0, np.abs(x).max())     # the reference J_c: 1e-9
        seen |= {"collision" if len(rows["w"]) else "",
                 "jla" if any(cc.jla_weight(i, q[i])[0] for i in range(3)) else ""}
    assert {"collision", "jla"} <= seen


def test_reference_acceleration_is_the_time_derivative_of_the_reference_velocity():
    """qdd_r (4.3.4 with the Jdot^T and Wdot terms) equals the central difference in time of qd_r along
    a smooth path (q, qd consistent; xr, ar consistent) with JLA (q3 in its buffer from 1.75 to 2.75 s), a
    collision row and jla-p active."""
    cc = reference_setup()
    assert any(cc.jla_weight(2, path(t)[0][2])[0] > 0 for t in (2.0, 2.5))
    for t in np.linspace(0.0, 3.0, 13):
        qd_r, qdd_r = cc.reference(t, *path(t))
        h = 1e-5
        fd = (cc.reference(t + h, *path(t + h))[0] - cc.reference(t - h, *path(t - h))[0]) / (2 * h)
        assert np.abs(qdd_r - fd).max() < 1e-8 * max(1.0, np.abs(fd).max()), t     # measured <= 5e-10


def test_bad_task_settings_are_one_line_errors():
    rob = get_robot("planar3", "casadi")
    for kw, field in ((dict(opt="jla-p"), "avoidance.opt"), (dict(PLANAR, opt="maximise"), "avoidance.opt"),
                      (dict(PLANAR, opt="jla-p", opt_p=1.5), "avoidance.opt_p"),
                      (dict(PLANAR, opt_u=(0, 0, 0)), "avoidance.opt_u"),
                      (dict(PLANAR, angle_c=(1, 1)), "avoidance.angle_c")):
        with pytest.raises(RdmInputError) as e:
            ConfigurationControl(rob, Settings(**kw))
        assert e.value.field == field and "\n" not in str(e.value)
    cc = ConfigurationControl(rob, Settings(**PLANAR, wv_mode="time-varying", avoidance=False))
    with pytest.raises(Exception, match="fixed W_v"):
        cc.reference(0.0, Q0, QD, np.zeros(6), np.zeros(6))

"""Collision avoidance by configuration control (runtime/avoidance.py, csrc/ca.c), proven independently:
the C against the Python reference, the rows against finite differences of the exact geometry, the
singular values against numpy's SVD, the solve against numpy's least squares of the weighted objective
(2.3.20), and the closed-loop behaviours (no approach, joint limits, W_v)."""
import math

import numpy as np
import pytest

from conftest import get_robot
from rdm.errors import RdmInputError
from runtime.avoidance import (CT_P, CT_R, CT_V, CT_W, CT_WIDTH, ConfigurationControl, Settings, frame_of, end_points,
                               hold_trajectory, line_trajectory, parallel_blend, place_primitives)
from runtime.core import double_ptr
from runtime.geometry import closest_full
from runtime.obstacles import Obstacle

Q_ISO = np.radians([0, -11.01, 91.94, 113.93, -2.26, 150.25, 63.76])
R_FINAL = np.array([[math.sqrt(0.5), 0, math.sqrt(0.5)], [0, 1, 0], [-math.sqrt(0.5), 0, math.sqrt(0.5)]])


def robot(name):
    return get_robot(name, "casadi")


def near_obstacles(rob, q, rng, moving=True):
    """A sphere, a cylinder and a capsule placed 2-6 cm from the surfaces of three random arm primitives
    at q (each SOI 15 cm beyond its radius), moving along knots and a sinusoid."""
    shapes = place_primitives(rob, q)
    picks = rng.choice(len(shapes), 3, replace=len(shapes) < 3)
    out = []
    for k, (kind, i) in enumerate(zip(("sphere", "cylinder", "capsule"), picks)):
        s = shapes[i][1]
        c = np.asarray(s.center if hasattr(s, "center") else 0.5 * (s.p0 + s.p1))
        n = rng.normal(size=3)
        n /= np.linalg.norm(n)
        r = rng.uniform(0.03, 0.08)
        c = c + n * (s.radius + r + rng.uniform(0.02, 0.06))
        axis = np.cross(n, rng.normal(size=3))
        axis *= rng.uniform(0.05, 0.2) / np.linalg.norm(axis)
        p0, p1 = (c, c) if kind == "sphere" else (c - axis, c + axis)
        motion = dict(knots_t=(0.0, 1.0, 2.5), knots_x=((0, 0, 0), tuple(rng.normal(0, 0.05, 3)), (0, 0, 0.02)),
                      amp=tuple(rng.normal(0, 0.03, 3)), omega=rng.uniform(1, 4), phase=rng.uniform(0, 6)) if moving else {}
        out.append(Obstacle(f"ob{k}", kind, tuple(p0), tuple(p1), r, r + 0.15, **motion))
    return tuple(out)


def random_state(rob, rng):
    lo = np.maximum(rob.model.lower, -math.pi)
    hi = np.minimum(rob.model.upper, math.pi)
    return rng.uniform(lo, hi), rng.normal(0, 1, rob.n), rng.uniform(0.2, 3.0)


SETTINGS = dict(wc_mode="colbaugh", repulsion=2.0, self_margin=0.05)


@pytest.mark.parametrize("name", ["rediestro", "planar3", "stanford"])
def test_rows_and_step_equal_the_reference(name):
    """ca_rows (both levels) and ca_vel_step against reference_rows / reference_step, moving obstacles."""
    rob, rng = robot(name), np.random.default_rng([7, len(name)])
    worst, worst_step, rows_seen = 0.0, 0.0, 0
    for trial in range(6):
        q, qd, t = random_state(rob, rng)
        cc = ConfigurationControl(rob, Settings(**SETTINGS, jla=True), near_obstacles(rob, q, rng))
        for level in (0, 1):
            J, w, z = cc.rows(t, q, qd, level)
            rec, ref = cc.record(), cc.reference_rows(t, q, qd, level)
            assert len(w) == ref["n_active"] == rec["n_active"]
            rows_seen += len(w)
            if len(w):
                scale = 1.0 + np.abs(ref["target"]).max()
                worst = max(worst, np.abs(J - ref["J"]).max(), np.abs(w - ref["w"]).max() / 1e4,
                            np.abs(z - ref["target"]).max() / scale)
            for key in ("gap_min", "gap_self"):
                assert rec[key] == pytest.approx(ref[key], abs=1e-15)
            assert np.allclose(rec["gap_obstacle"], ref["gap_obstacle"], rtol=0, atol=1e-15)
            assert rec["pair_min"] == ref["pair_min"] and rec["n_overlap"] == ref["n_overlap"]
        P, R, _, _ = rob.pose_jacobian_jdot(q, np.zeros(rob.n))
        row = line_trajectory(P, R, P + rng.normal(0, 0.1, 3), R_FINAL, 2.0)[50]
        qdot = cc.step(t, q, row)
        A, b, _ = cc.reference_system(t, q, row)                 # the C's qdot solves the reference's A x = b
        worst_step = max(worst_step, np.abs(A @ qdot - b).max() / (np.abs(A).max() * np.abs(qdot).max() + np.abs(b).max()))
        assert np.abs(qdot - cc.reference_step(t, q, row)).max() <= 1e-15 * np.linalg.cond(A) * (1 + np.abs(qdot).max())
    assert rows_seen > 10
    assert worst < 1e-12 and worst_step < 1e-14


def pair_shapes(cc, p, t, q):
    """The two shapes of pair p (the pair order of ConfigurationControl.pairs) at (t, q)."""
    shapes = place_primitives(cc.robot, q)
    npr = len(shapes)
    if p < len(cc.obstacles) * npr:
        return shapes[p % npr][1], cc.obstacles[p // npr].shape(t)
    i, j = cc.self_pairs[p - len(cc.obstacles) * npr]
    return shapes[i][1], shapes[j][1]


def row_distance(cc, p, kind, t, q):
    """The distance a row's rate refers to: the pair's exact gap, or (end row k) the distance of the
    axis end to the other axis minus the radii; and the geometry's method."""
    a, b = pair_shapes(cc, p, t, q)
    if kind == "pair":
        res = closest_full(a, b)
        return res["distance"], res["method"]
    xa, xb = end_points(a, b)[int(kind[3:])]
    return np.linalg.norm(xb - xa) - a.radius - b.radius, "end"


def _fd_cases():
    for name in ("rediestro", "planar3", "stanford"):
        rob, rng = robot(name), np.random.default_rng([11, len(name)])
        for _ in range(3):
            q, qd, t = random_state(rob, rng)
            yield rob, q, qd, t, near_obstacles(rob, q, rng)


def test_row_is_the_rate_of_the_gap():
    """d(gap)/dt along q(s) = q + s qd with the obstacles moving equals J_c qd + u^T pdot_k: the row with
    repulsion 0 has target -u^T pdot_k, so J_c qd - target is the gap rate (central differences,
    h = 1e-5: truncation ~1e-8). Pairs answered by GJK agree to 1e-6 only: its critical points (so u
    and J_c) converge more slowly than its distance (errors of a few 1e-7 seen)."""
    checked = 0
    for rob, q, qd, t, obs in _fd_cases():
        cc = ConfigurationControl(rob, Settings(self_margin=0.05, repulsion=0.0), obs)
        ref = cc.reference_rows(t, q, qd, 0)
        for Jc, z, p, kind in zip(ref["J"], ref["target"], ref["pair"], ref["kind"]):
            checked += check_rate(cc, p, kind, t, q, qd, Jc @ qd - z)
    assert checked > 20


def check_rate(cc, p, kind, t, q, qd, rate):
    """Central difference of the row's distance along (t + s, q + s qd) against `rate` (1 if checked)."""
    d, method = row_distance(cc, p, kind, t, q)
    if d < 0:                                   # overlapping cylinders: an estimate, not a distance
        return 0
    h = 1e-5
    fd = (row_distance(cc, p, kind, t + h, q + h * qd)[0] - row_distance(cc, p, kind, t - h, q - h * qd)[0]) / (2 * h)
    assert fd == pytest.approx(rate, abs=1e-6 if method == "gjk" else 5e-8), (cc.robot.name, cc.pairs[p], kind)
    return 1


def core_distance(cc, p, xa, xb, t, q, q0, t0):
    """|x_b - x_a| of a row's points at (t0, q0) (the critical balls' centres), carried as material
    points (of the arm's bodies, or of the translating obstacle) to (t, q)."""
    npr = len(cc.prims)

    def carried(body, c):
        o0, R0 = frame_of(cc.robot, q0, body)
        o, R = frame_of(cc.robot, q, body)
        return o + R @ (R0.T @ (c - o0))
    if p < len(cc.obstacles) * npr:
        i, ob = p % npr, cc.obstacles[p // npr]
        yb = xb + ob.motion(t)[0] - ob.motion(t0)[0]
    else:
        i, j = cc.self_pairs[p - len(cc.obstacles) * npr]
        yb = carried(cc.prims[j].body, xb)
    return np.linalg.norm(yb - carried(cc.prims[i].body, xa))


def test_acceleration_bias_is_the_second_derivative():
    """Level 1 with kv_ca = 0 and repulsion 0: target = -bias, and J_c qdd + bias is the second
    derivative of the distance of the critical balls' centres (§A.7), so along q(s) = q + s qd
    (qdd = 0), with the obstacles moving, -target = that distance's second difference; for a sphere
    pair (REDIESTRO's tool sphere and a ball) it is the gap's own."""
    checked = 0
    for rob, q, qd, t, obs in _fd_cases():
        cc = ConfigurationControl(rob, Settings(self_margin=0.05, repulsion=0.0, kv_ca=0.0), obs)
        ref = cc.reference_rows(t, q, qd, 1)
        for z, p, (xa, xb) in zip(ref["target"], ref["pair"], ref["points"]):
            checked += check_bias(cc, p, xa, xb, t, q, qd, -z, ref["gaps"][p])
    assert checked > 20
    # the tool sphere and a ball: the exact gap
    rob = robot("rediestro")
    q, qd = Q_ISO, np.random.default_rng(3).normal(0, 1, 7)
    tool = dict(place_primitives(rob, q))["tool/0"]
    c = np.asarray(tool.center) + [0.0, 0.0, tool.radius + 0.09]
    ball = Obstacle("ball", "sphere", tuple(c), tuple(c), 0.05, 0.3, amp=(0.02, 0.01, 0.0), omega=2.0)
    cc = ConfigurationControl(rob, Settings(repulsion=0.0, kv_ca=0.0, self_collision=False), (ball,))
    ref = cc.reference_rows(0.4, q, qd, 1)
    p = cc.pairs.index(("tool/0", "ball"))
    z = ref["target"][ref["pair"].index(p)]
    h = 1e-4
    g = [row_distance(cc, p, "pair", 0.4 + k * h, q + k * h * qd)[0] for k in (-1, 0, 1)]
    assert (g[0] - 2 * g[1] + g[2]) / h**2 == pytest.approx(-z, abs=1e-5 * (1 + abs(z)))


def check_bias(cc, p, xa, xb, t, q, qd, bias, gap):
    """Second difference of the row points' distance along (t + s, q + s qd) against `bias` (1 if checked)."""
    if gap < 0:
        return 0
    h = 1e-4
    f = [core_distance(cc, p, xa, xb, t + k * h, q + k * h * qd, q, t) for k in (-1, 0, 1)]
    assert (f[0] - 2 * f[1] + f[2]) / h**2 == pytest.approx(bias, abs=1e-5 * (1 + abs(bias))), cc.pairs[p]
    return 1


def test_singular_values_against_numpy():
    for name in ("rediestro", "planar3", "stanford"):
        rob, rng = robot(name), np.random.default_rng(5)
        cc = ConfigurationControl(rob, Settings())
        ffi = cc.ffi
        for _ in range(20):
            q = random_state(rob, rng)[0]
            J = np.ascontiguousarray(rob.pose_jacobian_jdot(q, np.zeros(rob.n))[2])
            sv = np.zeros(6)
            cc.lib.ca_singular_values(double_ptr(ffi, J), double_ptr(ffi, sv))
            ref = np.concatenate([np.linalg.svd(J, compute_uv=False), np.zeros(max(0, 6 - min(J.shape)))])
            assert np.allclose(sv, ref, rtol=0, atol=1e-12 * ref[0])
            if ref[-1] > 1e-6 * ref[0]:
                assert sv[-1] == pytest.approx(ref[-1], rel=1e-9)


def weighted_lstsq(cc, t, q, row):
    """qdot minimising (2.3.20) with the C's active rows: the stacked sqrt(W) rows solved by lstsq; the
    main-task Jacobian, errors and sigma_min from the robot's pose kernel and numpy."""
    s, n, rob = cc.settings, cc.n, cc.robot
    P, R, Jm, _ = rob.pose_jacobian_jdot(q, np.zeros(n))
    sv = np.linalg.svd(Jm, compute_uv=False)
    wv = s.wv if s.wv_mode == "fixed" else min(s.wv_c / sv[-1], s.wv_max)
    Rd = row[CT_R:CT_R + 9].reshape(3, 3)
    eo = 0.5 * sum(np.cross(R[:, k], Rd[:, k]) for k in range(3))
    Pr = row[CT_V:CT_V + 3] + s.kpp * (row[CT_P:CT_P + 3] - P)
    Or = row[CT_W:CT_W + 3] + s.kpo * eo
    Jc, wc, zc = cc.rows(t, q)
    blocks = [(np.sqrt(s.wp)[:, None] * Jm[:3], np.sqrt(s.wp) * Pr), (np.sqrt(s.wo)[:, None] * Jm[3:], np.sqrt(s.wo) * Or),
              (np.sqrt(wc)[:, None] * Jc, np.sqrt(wc) * zc), (math.sqrt(wv) * np.eye(n), np.zeros(n))]
    if s.jla:
        for i in range(n):
            wj, qm = cc.jla_weight(i, q[i])
            e = np.zeros((1, n))
            e[0, i] = math.sqrt(wj)
            blocks.append((e, [math.sqrt(wj) * s.jla_kc * (qm - q[i])]))
    M = np.vstack([b[0] for b in blocks])
    y = np.concatenate([np.asarray(b[1], float) for b in blocks])
    return np.linalg.lstsq(M, y, rcond=None)[0], len(wc)


@pytest.mark.parametrize("with_rows", [False, True])
def test_solve_is_the_weighted_least_squares(with_rows):
    rob, rng = robot("rediestro"), np.random.default_rng(8)
    active = 0
    for _ in range(5):
        q = random_state(rob, rng)[0]
        obs = near_obstacles(rob, q, rng) if with_rows else ()
        s = Settings(wc_mode="colbaugh", wv_mode="time-varying", jla=True, self_collision=with_rows,
                     wp=(1, 2, 0.5), wo=(0.3, 1, 1), jla_buffer=0.5)
        cc = ConfigurationControl(rob, s, obs)
        P, R, _, _ = rob.pose_jacobian_jdot(q, np.zeros(rob.n))
        row = line_trajectory(P, R, P + [0.1, -0.05, 0.02], R_FINAL, 1.0)[20]
        ref, nrows = weighted_lstsq(cc, 0.7, q, row)
        active += nrows
        qdot = cc.step(0.7, q, row)
        assert np.abs(qdot - ref).max() <= 1e-9 * (1 + np.abs(ref).max())
        rec = cc.record()
        sv = np.linalg.svd(rob.pose_jacobian_jdot(q, np.zeros(rob.n))[2], compute_uv=False)
        assert rec["sigma_min"] == pytest.approx(sv[-1], rel=1e-9) and rec["cond"] == pytest.approx(sv[0] / sv[-1], rel=1e-9)
    assert (active > 0) == with_rows


def approach_run(wc, avoidance=True):
    """The tool driven 15 cm along its z axis at a ball 12 cm ahead (3 s), the ball's SOI around the
    whole arm."""
    rob = robot("rediestro")
    P, R, _, _ = rob.pose_jacobian_jdot(Q_ISO, np.zeros(7))
    c = P + (0.12 + 0.09 + 0.04) * R[:, 2]
    ball = Obstacle("ball", "sphere", tuple(c), tuple(c), 0.04, 2.0)
    cc = ConfigurationControl(rob, Settings(wc=wc, avoidance=avoidance, self_collision=False, dt=0.005), (ball,))
    return cc.run(Q_ISO, line_trajectory(P, R, P + 0.15 * R[:, 2], R, 3.0, dt=0.005))


def test_static_obstacle_with_a_huge_weight_is_not_approached():
    free, held = approach_run(100.0, avoidance=False), approach_run(1e8)
    assert held.fault is None and np.all(held.log["n_active"] > 0)
    gap_free, gap_held = free.log["gap_obstacle"][:, 0], held.log["gap_obstacle"][:, 0]
    assert gap_free[-1] < gap_free[0] - 0.1                     # without the rows it closes in
    assert np.diff(gap_held).min() > -1e-6                      # with them: no approach
    assert np.abs(held.log["ep"][-1]).max() > 0.1               # at the price of the position task


def thesis_run(**settings):
    """S3-4: the Sec. 3.3.2.3 trajectory from q_iso (5 s), q4 >= 80 deg by JLA when enabled."""
    rob = robot("rediestro")
    P, R, _, _ = rob.pose_jacobian_jdot(Q_ISO, np.zeros(7))
    lower = np.array(rob.model.lower)
    lower[3] = math.radians(80)
    cc = ConfigurationControl(rob, Settings(jla_lower=tuple(lower), self_collision=False, **settings))
    return cc.run(Q_ISO, line_trajectory(P, R, [0.5, 0.5, 1.1023], R_FINAL, 5.0, hold=1.0))


def test_jla_holds_a_joint_at_its_limit():
    off, on = thesis_run(jla=False), thesis_run(jla=True)
    q4_off, q4_on = np.degrees(off.log["q"][:, 3]), np.degrees(on.log["q"][:, 3])
    assert q4_off.min() < 75                                    # the thesis: 67 deg without JLA
    assert q4_on.min() > 80 - 0.5                               # held at the limit, not past it


def test_time_varying_wv_is_c_over_sigma_min():
    run = thesis_run(wv_mode="time-varying", wv_c=0.003, wv_max=0.012)
    rob = robot("rediestro")
    sv = np.array([np.linalg.svd(rob.pose_jacobian_jdot(q, np.zeros(7))[2], compute_uv=False)[-1] for q in run.log["q"]])
    assert np.allclose(run.log["sigma_min"], sv, rtol=1e-9)
    expect = np.minimum(0.003 / sv, 0.012)
    assert np.allclose(run.log["wv"], expect, rtol=1e-9)
    assert np.any(expect < 0.012) and np.any(expect == 0.012)   # both below and at the cap


def test_conditioning_is_of_the_active_main_task_rows():
    """cond and sigma_min (and so a time-varying W_v) are those of the rows with wp, wo > 0: REDIESTRO's
    position rows only (3 x 7) and the planar arm's x, y rows (2 x 3), against numpy's SVD."""
    for name, wp, wo in (("rediestro", (1.0, 1.0, 1.0), (0.0, 0.0, 0.0)), ("planar3", (1.0, 1.0, 0.0), (0.0, 0.0, 0.0))):
        rob = robot(name)
        cc = ConfigurationControl(rob, Settings(wp=wp, wo=wo, wv_mode="time-varying", wv_c=0.01, wv_max=1.0,
                                                avoidance=False, self_collision=False))
        rows = [i for i, w in enumerate(wp + wo) if w > 0]
        for q in np.random.default_rng(2).uniform(-1.0, 1.0, (4, rob.n)):
            P, R, _, _ = rob.pose_jacobian_jdot(q, np.zeros(rob.n))
            cc.step(0.0, q, line_trajectory(P, R, P, R, 1.0)[0])
            sv = np.linalg.svd(rob.pose_jacobian_jdot(q, np.zeros(rob.n))[2][rows], compute_uv=False)
            rec = cc.record()
            assert rec["sigma_min"] == pytest.approx(sv[-1], rel=1e-9)
            assert rec["cond"] == pytest.approx(sv[0] / sv[-1], rel=1e-9)
            assert rec["wv"] == pytest.approx(min(0.01 / sv[-1], 1.0), rel=1e-9)


def test_run_log_equals_stepping():
    rob, rng = robot("rediestro"), np.random.default_rng(2)
    obs = near_obstacles(rob, Q_ISO, rng)
    cc = ConfigurationControl(rob, Settings(**SETTINGS, jla=True, wv_mode="time-varying"), obs)
    P, R, _, _ = rob.pose_jacobian_jdot(Q_ISO, np.zeros(7))
    traj = hold_trajectory(P, R, R_FINAL, 1.0, hold=0.2)
    run = cc.run(Q_ISO, traj)
    assert run.fault is None and len(run.t) == len(traj) and run.log["n_active"].max() > 0
    q = Q_ISO.copy()
    for k in range(len(traj)):
        assert np.array_equal(run.log["q"][k], q)
        qd = cc.step(run.t[k], q, traj[k])
        rec = cc.record()
        assert np.allclose(run.log["qd"][k], qd, rtol=0, atol=1e-12)
        assert run.log["gap_min"][k] == rec["gap_min"] and run.log["pair_min"][k] == rec["pair_min"]
        assert np.array_equal(run.log["gap_obstacle"][k], rec["gap_obstacle"])
        assert run.log["cond"][k] == rec["cond"] and run.log["n_active"][k] == rec["n_active"]
        q = q + cc.settings.dt * run.log["qd"][k]
    assert run.peak_joint_accel > 0 and run.pairs[run.log["pair_min"][0]][1] in {o.name for o in obs} | set(run.prim_names)


def test_near_parallel_rows_are_continuous():
    """A cylinder obstacle parallel to link4/0's cylinder at q1 = 0, 4 cm from its surface; q1 swept
    through parallel. Alone, the pair's critical point jumps from one end of the overlap to the other
    there; with ca.c's near-parallel rows the CA part of A and b (sum w J^T J, sum w J^T z; Colbaugh
    W_c, so activation is continuous too) changes in proportion to the step, no jump; the end rows'
    rates are their distances' (central differences)."""
    rob = robot("rediestro")
    shape = dict(place_primitives(rob, Q_ISO))["link4/0"]
    e = (shape.p1 - shape.p0) / np.linalg.norm(shape.p1 - shape.p0)
    n = np.cross(e, [0, 0, 1.0])
    n /= np.linalg.norm(n)
    off = n * (shape.radius + 0.03 + 0.04)
    post = Obstacle("post", "cylinder", tuple(shape.p0 + off - 0.05 * e), tuple(shape.p1 + off + 0.05 * e), 0.03, 0.15)
    cc = ConfigurationControl(rob, Settings(wc_mode="colbaugh", self_collision=False), (post,))
    p = cc.pairs.index(("link4/0", "post"))
    sweep = np.linspace(-0.02, 0.02, 201)
    As, bs, jump = [], [], []
    for q1 in sweep:
        q = Q_ISO + [q1, 0, 0, 0, 0, 0, 0]
        ref = cc.reference_rows(0.0, q)
        assert [k for k, pp in zip(ref["kind"], ref["pair"]) if pp == p] == ["end0", "end1", "end2", "end3"]
        jump.append(closest_full(*pair_shapes(cc, p, 0.0, q))["point_a"])
        J, w, z = cc.rows(0.0, q)
        As.append(J.T @ (w[:, None] * J))
        bs.append(J.T @ (w * z))
    steps = np.linalg.norm(np.diff(jump, axis=0), axis=1)
    assert steps.max() > 100 * np.median(steps)                  # the single critical point does jump
    dA, db = np.abs(np.diff(As, axis=0)).max(axis=(1, 2)), np.abs(np.diff(bs, axis=0)).max(axis=1)
    assert dA.max() < 3 * np.median(dA) and db.max() < 3 * np.median(db) + 1e-12
    qd = np.random.default_rng(4).normal(0, 1, 7)
    ref = cc.reference_rows(0.0, Q_ISO, qd)
    assert sum(check_rate(cc, pp, k, 0.0, Q_ISO, qd, Jc @ qd - z)
               for Jc, z, pp, k in zip(ref["J"], ref["target"], ref["pair"], ref["kind"]) if k != "pair") >= 4
    assert parallel_blend(*pair_shapes(cc, p, 0.0, Q_ISO + [0.2, 0, 0, 0, 0, 0, 0])) == 0.0


@pytest.mark.parametrize("change, field, problem", [
    (dict(wp=(1, -1, 1)), "avoidance.wp", "must be >= 0"),
    (dict(wo=(1, 1)), "avoidance.wo", "expected 3 numbers"),
    (dict(kpp=float("nan")), "avoidance.kpp", "finite"),
    (dict(wv=0.0), "avoidance.wv", "must be > 0"),
    (dict(wc=-3.0), "avoidance.wc", "must be >= 0"),
    (dict(colbaugh_k="a"), "avoidance.colbaugh_k", "expected a number"),
    (dict(wv_mode="adaptive"), "avoidance.wv_mode", "must be one of fixed, time-varying"),
    (dict(wc_mode="huge"), "avoidance.wc_mode", "must be one of fixed, colbaugh"),
    (dict(jla_lower=(0.0,) * 6), "avoidance.jla_lower", "expected 7 numbers"),
    (dict(jla=True, jla_upper=(-3.0,) * 7), "avoidance.jla_lower", "joint 1: must be below jla_upper"),
    (dict(jla="yes"), "avoidance.jla", "expected true or false"),
    (dict(dt=-0.01), "avoidance.dt", "must be > 0"),
    (dict(self_margin=float("inf")), "avoidance.self_margin", "finite"),
])
def test_bad_settings_are_one_line(change, field, problem):
    with pytest.raises(RdmInputError) as e:
        ConfigurationControl(robot("rediestro"), Settings(**change))
    assert e.value.field == field and problem in e.value.problem and "\n" not in str(e.value)


def test_bad_calls_are_one_line():
    cc = ConfigurationControl(robot("rediestro"), Settings())
    with pytest.raises(RdmInputError, match="unknown setting"):
        Settings.parse({"wv": 1, "wq": 2})
    assert Settings.parse({"wv": 1.0}).wv == 1.0
    with pytest.raises(RdmInputError, match="q: expected 7 numbers"):
        cc.step(0.0, np.zeros(6), np.zeros(CT_WIDTH))
    with pytest.raises(RdmInputError, match="traj: expected"):
        cc.run(Q_ISO, np.zeros((3, CT_WIDTH - 1)))
    with pytest.raises(RdmInputError, match="trajectory"):
        line_trajectory(np.zeros(3), np.eye(3), np.ones(3), np.eye(3), 0.0)


def test_trajectory_rows():
    """§A.2 [R]: position linear, orientation about the fixed axis, rates the derivatives."""
    p0, p1 = np.array([0.1, 0.2, 0.3]), np.array([0.4, 0.0, 0.5])
    R0 = np.eye(3)
    traj = line_trajectory(p0, R0, p1, R_FINAL, 2.0, dt=0.01, hold=0.5)
    assert traj.shape == (251, CT_WIDTH)
    assert np.allclose(traj[0, CT_P:CT_P + 3], p0) and np.allclose(traj[200, CT_P:CT_P + 3], p1)
    assert np.allclose(traj[-1, CT_R:CT_R + 9].reshape(3, 3), R_FINAL)
    assert np.allclose(traj[-1, CT_V:CT_V + 3], 0) and np.allclose(traj[-1, CT_W:CT_W + 3], 0)
    Rm = traj[100, CT_R:CT_R + 9].reshape(3, 3)                  # halfway: 22.5 deg about y
    assert np.allclose(Rm @ Rm, R_FINAL) and np.allclose(Rm.T @ Rm, np.eye(3))
    R1, R2 = (traj[k, CT_R:CT_R + 9].reshape(3, 3) for k in (99, 101))
    W = (R2 - R1) / 0.02 @ Rm.T                                  # skew(omega)
    assert np.allclose([W[2, 1], W[0, 2], W[1, 0]], traj[100, CT_W:CT_W + 3], atol=1e-4)
    assert np.allclose(traj[100, CT_W:CT_W + 3], [0, math.pi / 4 / 2.0, 0])


def test_non_finite_rate_stops_the_run():
    """A NaN in the trajectory makes qdot NaN: ca_run stops there (the bit-pattern check) and says why."""
    rob = robot("rediestro")
    P, R, _, _ = rob.pose_jacobian_jdot(Q_ISO, np.zeros(7))
    traj = line_trajectory(P, R, P + [0.05, 0, 0], R, 0.5)
    traj[20, CT_V] = float("nan")
    run = ConfigurationControl(rob, Settings()).run(Q_ISO, traj)
    assert len(run.t) == 20 and run.fault.startswith("qdot[") and "not finite at t = 0.2 s" in run.fault
    assert np.all(np.isfinite(run.log["q"]))

"""Trajectory generator: fifth-order segments, continuity, the angle-axis path (Appendix C) and the
C evaluation against the Python one."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from runtime import frames, task, trajectory
from runtime.core import load_core

ROOT = Path(__file__).resolve().parent.parent


def test_quintic_matches_boundary_conditions():
    rng = np.random.default_rng(3)
    for _ in range(20):
        x0, v0, a0, x1, v1, a1 = rng.normal(size=6)
        T = rng.uniform(0.5, 5)
        c = trajectory.quintic(x0, v0, a0, x1, v1, a1, T)
        np.testing.assert_allclose(trajectory.quintic_eval(c, 0.0), (x0, v0, a0), atol=1e-12)
        np.testing.assert_allclose(trajectory.quintic_eval(c, T), (x1, v1, a1), atol=1e-9)


ORIENT_TASK = """\
1 2 1 0.1 -0.2 0.05 1 30 -20 60   111111 1 1 1 1 1 1 20 20 20 20 20 20 100 100 100 100 100 100 y y y y y y
2 5 1 y 0.3 y       1 170 45 -120 111111 1 1 1 1 1 1 20 20 20 20 20 20 100 100 100 100 100 100 y y y y y y
3 6 1 0 0 0         1 y y 10     111111 1 1 1 1 1 1 20 20 20 20 20 20 100 100 100 100 100 100 y y y y y y
-1
"""


def _plan():
    R0 = frames.rpy(0.3, -0.1, 0.2)
    return trajectory.plan(task.parse_pptf(ORIENT_TASK), [0.0, 0.0, 0.0], R0), R0


def test_continuity_at_segment_boundaries_and_end_poses():
    p, R0 = _plan()
    tab = p.table
    eps = 1e-9
    for tb in (2.0, 5.0):
        a = trajectory.evaluate(tab, tb - eps)
        b = trajectory.evaluate(tab, tb + eps)
        for i in range(1, 7):                              # P, V, A, K, Kd, Kdd
            np.testing.assert_allclose(a[i], b[i], atol=1e-6)
    # starts at the measured pose, ends at the requested one; don't-care entries keep the start value
    k, P, *_ = trajectory.evaluate(tab, 0.0)
    np.testing.assert_allclose(P, 0, atol=1e-15)
    np.testing.assert_allclose(frames.expso3(trajectory.evaluate(tab, 0.0)[4]), R0, atol=1e-12)
    _, P, V, A, K, Kd, Kdd = trajectory.evaluate(tab, 2.0 - 1e-12)
    np.testing.assert_allclose(P, [0.1, -0.2, 0.05], atol=1e-9)
    np.testing.assert_allclose(frames.expso3(K), frames.rpy(*np.radians([30, -20, 60])), atol=1e-9)
    _, P, *_r = trajectory.evaluate(tab, 5.0 - 1e-12)
    np.testing.assert_allclose(P, [0.1, 0.3, 0.05], atol=1e-9)
    np.testing.assert_allclose(frames.expso3(_r[2]), frames.rpy(*np.radians([170, 45, -120])), atol=1e-9)
    # segment 3 keeps angles 1, 2 of segment 2's final orientation and sets the third
    ang2 = frames.rpy_angles(frames.rpy(*np.radians([170, 45, -120])))
    _, P, V, A, K, Kd, Kdd = trajectory.evaluate(tab, 7.0)          # after the end: held, zero rates
    np.testing.assert_allclose(frames.expso3(K), frames.rpy(ang2[0], ang2[1], math.radians(10)), atol=1e-9)
    assert np.all(V == 0) and np.all(A == 0) and np.all(Kd == 0) and np.all(Kdd == 0)


def _omega_numeric(tab, t, h=1e-5):
    R = lambda s: frames.expso3(trajectory.evaluate(tab, s)[4])  # noqa: E731
    return frames.logso3(R(t + h) @ R(t - h).T) / (2 * h)


def test_angular_velocity_and_acceleration_agree_with_numerical_differentiation(red):
    p, _ = _plan()
    tab = p.table
    worst = 0.0
    for t in np.linspace(0.05, 5.95, 37):
        _, _, _, _, K, Kd, Kdd = trajectory.evaluate(tab, t)
        w, wd = red.angle_axis_rates(K, Kd, Kdd)
        wn = _omega_numeric(tab, t)
        h = 1e-4
        wdn = (red.angle_axis_rates(*trajectory.evaluate(tab, t + h)[4:])[0]
               - red.angle_axis_rates(*trajectory.evaluate(tab, t - h)[4:])[0]) / (2 * h)
        np.testing.assert_allclose(w, wn, atol=1e-6 * (1 + np.linalg.norm(w)))
        np.testing.assert_allclose(wd, wdn, atol=1e-5 * (1 + np.linalg.norm(wd)))
        worst = max(worst, np.linalg.norm(Kd - w))
    assert worst > 0.1       # K-dot is not omega (Appendix C): the check above can tell them apart


def test_c_trajectory_generator_matches_python(red):
    p, _ = _plan()
    core = load_core(red)
    ffi, lib = core.ffi, core.lib
    s = ffi.new("rt_sim *")
    tab = np.ascontiguousarray(p.table)
    s.nseg, s.seg = len(tab), ffi.cast("double *", tab.ctypes.data)
    out = np.zeros(19)
    for t in np.linspace(-0.1, 7.0, 71):
        lib.rt_tg_eval(s, t, ffi.cast("double *", ffi.from_buffer(out)))
        k, P, V, A, K, Kd, Kdd = trajectory.evaluate(tab, t)
        assert out[0] == k
        np.testing.assert_allclose(out[1:], np.concatenate([P, V, A, K, Kd, Kdd]), atol=1e-12)


def test_rotation_helpers_round_trip():
    rng = np.random.default_rng(5)
    for _ in range(50):
        ang = rng.uniform(-math.pi, math.pi, 3) * [1, 0.49, 1]
        R = frames.rpy(*ang)
        np.testing.assert_allclose(frames.rpy_angles(R), ang, atol=1e-9)
        np.testing.assert_allclose(frames.expso3(frames.logso3(R)), R, atol=1e-9)
    Rpi = frames.expso3([0, math.pi, 0])
    np.testing.assert_allclose(frames.expso3(frames.logso3(Rpi)), Rpi, atol=1e-9)
    e = frames.orientation_error(frames.expso3([0.01, 0, 0]), np.eye(3))
    np.testing.assert_allclose(e, [math.sin(0.01), 0, 0], atol=1e-12)        # k sin(theta), "actual - desired"

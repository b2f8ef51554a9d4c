"""The ideal 1-DOF impedance each axis of {C} should follow (5.3, Figures 5.5, 5.6; 6.3.1):

    position-controlled:  M (x'' - xd'') + B (x' - xd') + K (x - xd) = -f_e          (6.3.1)
    force-controlled:     M x'' + B x' = f_d - f_e                                   (6.3.2)

with f_e the force the robot exerts on the environment along the axis: the linear surface spring
(6.3.3: f_e = k_e x past the surface, when the surface normal is along that axis of {C}) and the
prescribed external force. Integrated by RK4 on a fine grid from the measured initial position,
with the same segments and desired trajectory as the controller (so the comparison isolates the
controller, not the task).
"""
from __future__ import annotations

import numpy as np

from .trajectory import SEG_B, SEG_F, SEG_K, SEG_M, SEG_S, evaluate


def axis_forces(cfg, C):
    """(external(t) -> f_e along {C} axes from the prescribed force, spring(x) -> f_e per axis).
    The surface enters only if its normal is along one axis of {C}."""
    ext = cfg.external
    sf = cfg.surface
    spring = None
    if sf is not None:
        n_c = sf.normal if cfg.surface_frame == "C" else C.R.T @ sf.normal
        p_c = sf.point if cfg.surface_frame == "C" else C.position(sf.point)
        a = int(np.argmax(np.abs(n_c)))
        if abs(abs(n_c[a]) - 1.0) < 1e-9:
            spring = (a, float(np.sign(n_c[a])), float(p_c[a]), sf.stiffness, sf.damping)

    def fe(t, x, v):
        f = np.zeros(3)
        if ext is not None and ext.start <= t < ext.end:
            f -= ext.force_c                   # the environment pushes the tool with force_c
        if spring is not None:
            a, sgn, s0, k, c = spring
            d = sgn * (x[a] - s0)               # signed distance, < 0 inside
            if d < 0:
                fn = max(0.0, -k * d - c * sgn * v[a])
                f[a] += -sgn * fn               # robot pushes into the surface (along -n)
        return f
    return fe


def response(table, P0, fe, t_grid, substeps: int = 20):
    """Ideal positions and interaction forces of the three position/force axes of {C} on t_grid."""
    x = np.array(P0, dtype=float)
    v = np.zeros(3)
    X = np.zeros((len(t_grid), 3))
    F = np.zeros((len(t_grid), 3))

    def acc(t, x, v):
        k, Pd, Vd, Ad, *_ = evaluate(table, t)
        row = table[k]
        S, M, B, K, Fd = (row[o:o + 3] for o in (SEG_S, SEG_M, SEG_B, SEG_K, SEG_F))
        f = fe(t, x, v)
        pos = Ad + (-B * (v - Vd) - K * (x - Pd) - f) / M
        frc = (Fd - f - B * v) / M
        return np.where(S > 0.5, pos, frc)

    X[0], F[0] = x, fe(t_grid[0], x, v)
    for i in range(1, len(t_grid)):
        t0, t1 = t_grid[i - 1], t_grid[i]
        h = (t1 - t0) / substeps
        t = t0
        for _ in range(substeps):
            a1 = acc(t, x, v)
            a2 = acc(t + h / 2, x + h / 2 * v, v + h / 2 * a1)
            a3 = acc(t + h / 2, x + h / 2 * (v + h / 2 * a1), v + h / 2 * a2)
            a4 = acc(t + h, x + h * (v + h / 2 * a2), v + h * a3)
            x = x + h * v + h * h / 6 * (a1 + a2 + a3)
            v = v + h / 6 * (a1 + 2 * a2 + 2 * a3 + a4)
            t += h
        X[i], F[i] = x, fe(t1, x, v)
    return X, F


def deviations(res, X, F):
    """Per segment and axis: max |response - ideal| / max |ideal| over the segment, where the response
    is the displacement from the segment's initial desired position on position-controlled axes
    (Figure 5.7) and the interaction force on force-controlled axes (Figure 5.8). Axes whose ideal
    response is zero are skipped."""
    t, table = res.t, res.plan.table
    out = {}
    names = "xyz"
    for k, row in enumerate(table):
        m = (t >= row[0]) & (t <= row[1])
        if m.sum() < 2:
            continue
        for a in range(3):
            if row[SEG_S + a] > 0.5:
                ref = res.log["Pd"][m, a]
                resp, ideal = res.log["P"][m, a] - ref, X[m, a] - ref
                key = f"segment {k + 1} position {names[a]}"
            else:
                resp, ideal = res.log["F"][m, a], F[m, a]
                key = f"segment {k + 1} force {names[a]}"
            scale = np.max(np.abs(ideal))
            if scale > 1e-9 * (1.0 if row[SEG_S + a] > 0.5 else 1e6):
                out[key] = float(np.max(np.abs(resp - ideal)) / scale)
    return out

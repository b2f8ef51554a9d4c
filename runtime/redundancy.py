"""Redundancy resolution at the acceleration level (5.2.3-5.2.7) with velocity damping (5.4.3) and
joint-limit avoidance as an inequality task (2.4.1.3, 2.4.4, 5.2.5).

    qdd^t = A^-1 b,  A = Jp^T Wp Jp + Jo^T Wo Jo + Wv + Wc
                     b = Jp^T Wp (Pdd^r - Jp_dot qd) + Jo^T Wo (wd^r - Jo_dot qd) - lambda Wv qd + Wc Zdd^t

solved by Cholesky A = L L^T, L y = b, L^T x = y (5.2.6, 5.2.7). J_c = e_i for a joint in its
buffer, so J_c^T W_c J_c = W_c (diagonal).
"""
from __future__ import annotations

import math

import numpy as np


def jla_weight(q: float, lo: float, hi: float, buf: float, w0: float):
    """Cosine buffer weight (2.4.4) and the limit q_m it refers to; (0, None) outside the buffers."""
    if q > hi - buf:
        d, qm = hi - q, hi
    elif q < lo + buf:
        d, qm = q - lo, lo
    else:
        return 0.0, None
    if d < 0:
        return 0.5 * w0, qm
    return 0.25 * w0 * (1.0 + math.cos(math.pi * d / buf)), qm


def jla_terms(q, qd, lo, hi, buf, w0, kp, kv):
    """Diagonal W_c and W_c Zdd^t with Zdd_i^t = -Kv qd_i - Kp (q_i - q_m) (5.2.5)."""
    n = len(q)
    wc, bc = np.zeros(n), np.zeros(n)
    for i in range(n):
        w, qm = jla_weight(q[i], lo[i], hi[i], buf, w0)
        if qm is not None:
            wc[i] = w
            bc[i] = w * (-kv * qd[i] - kp * (q[i] - qm))
    return wc, bc


def cholesky_solve(A, b):
    """x = A^-1 b through A = L L^T (5.2.6, 5.2.7); raises ValueError if A is not positive definite."""
    try:
        L = np.linalg.cholesky(A)
    except np.linalg.LinAlgError:
        raise ValueError("RR matrix is not positive definite") from None
    y = np.linalg.solve(L, b)
    return np.linalg.solve(L.T, y)


def resolve(J, jdot_qd, pdd_base, wd_base, qd, wp, wo, wv, lam, wc=None, bc=None):
    """Joint target acceleration from the Cartesian reference accelerations (base axes)."""
    Jp, Jo = J[:3], J[3:]
    xp = np.asarray(pdd_base) - jdot_qd[:3]
    xo = np.asarray(wd_base) - jdot_qd[3:]
    wp, wo, wv = np.asarray(wp, float), np.asarray(wo, float), np.asarray(wv, float)
    A = Jp.T @ (wp[:, None] * Jp) + Jo.T @ (wo[:, None] * Jo) + np.diag(wv)
    b = Jp.T @ (wp * xp) + Jo.T @ (wo * xo) - lam * wv * np.asarray(qd)
    if wc is not None:
        A = A + np.diag(wc)
        b = b + bc
    return cholesky_solve(A, b)

"""The Christoffel-symbol Coriolis matrix C(q, qd) in O(n^2) operations (the C of 4.3.14-4.3.16).

C_ij = sum_k Gamma_ijk qd_k, Gamma_ijk = 1/2 (dM_ij/dq_k + dM_ik/dq_j - dM_jk/dq_i): the unique
factorisation of the Coriolis/centrifugal torques C qd built from the Christoffel symbols, with
M-dot - 2C skew-symmetric (what Pinocchio's computeCoriolisMatrix returns). The popular link-Jacobian
form sum_k m_k Jv_k^T Jv-dot_k + Jw_k^T (I_k Jw-dot_k + [w_k]x I_k Jw_k) shares both properties but
differs from it in 3-D by the skew E_ij = 1/2 z_i . (W_m x z_j), W_m = sum_{k >= m} tr(I_k) w_k,
m = max(i, j) (I_k about the centre of mass): from A [w]x + [w]x A = [(tr A - A) w]x for a symmetric A.

Method: Echeandia & Wensing, "Numerical methods to compute the Coriolis matrix and Christoffel symbols
for rigid-body systems", J. Comput. Nonlinear Dynam. 2021 (arXiv:2010.01033), C = sum_k J_k^T (I_k
J-dot_k + B_k J_k) with the Niemeyer-Slotine B_k, evaluated without their composite 6x6 B^C: spatial
vectors are Plücker coordinates about the frame origin (motion (w, v), force (n, f)), V_j the spatial
velocity of frame j, S_j the joint's motion axis, S-dot_j = V_j x S_j, I^C_j the composite inertia of
links j..n; with M_ij = S_i . F_j and the momentum p = M qd, C = 1/2 (M-dot + P - P^T), P_ij = dp_i/dq_j,
and for i < j

    F_j  = I^C_j S_j                                   (the CRBA column force)
    F'_j = V_j x* F_j + I^_j S_j                       (its rate, M-dot_ij = S-dot_i . F_j + S_i . F'_j)
    Q_j  = (S_j x* I^C_j - I^C_j S_j x) V_j + S_j x* h^_j   (P_ij = S_i . Q_j, P_ji = S-dot_i . F_j)
    C_ij = S_i . F1_j,  C_ji = S-dot_i . F_j + S_i . G_j,  C_jj = S_j . F1_j,
    F1_j = 1/2 (F'_j + Q_j),  G_j = 1/2 (F'_j - Q_j)

where I^_j (the rate of I^C_j's components in frame j) and h^_j (the momentum of links j+1..n relative to
frame j) come down the chain with the composite inertia: I^_{j-1} = X*(I^_j + qd_j (S_j x* I^C_j -
I^C_j S_j x)) X^-1, h^_{j-1} = X*(h^_j + qd_j F_j). Everything per joint is formed in the joint frame on the
base inertial parameters (C depends on M only) with the composite steps of the mass matrix; the O(n^2)
pair products are 6-vector dot products in joint frame 1, where each joint's S, S-dot and forces are
carried once.
"""
from __future__ import annotations

from dataclasses import replace
from types import SimpleNamespace

from .algebra import ZERO3, ZERO33, Z, Mat3, Vec3, add, dot, mul, neg, sub
from .chain import Chain
from .kinematics import JointTrig, frames
from .levels import steps


def _along_axis(jt, n, f):
    """S^T (n, f): the joint's component of a force."""
    return n[2] if jt.revolute else f[2]


def _cross_axis(jt, n, f):
    """S x* (n, f)."""
    return (Z.cross(n), Z.cross(f)) if jt.revolute else (Z.cross(f), ZERO3)


def _axis_motion_rate(jt, w, v):
    """S-dot = (w, v) x S."""
    return (w.cross(Z), v.cross(Z)) if jt.revolute else (ZERO3, w.cross(Z))


def _axis_force(jt, m, ms, J):
    """I S: (J z, z x MS) about the axis, (MS x z, m z) along it."""
    if jt.revolute:
        return J.column(2), Z.cross(ms)
    return ms.cross(Z), Z * m


def _axis_inertia_rate(jt, m, ms, J):
    """S x* I - I S x, the rate of an inertia (m, MS, J) moved along S, as (MS', J') (m' = 0): a turn
    about z gives z x MS and [z]x J - J [z]x, a slide along z gives m z and 2 MZ 1 - z MS^T - MS z^T."""
    if jt.revolute:
        dxy = sub(J[0][0], J[1][1])
        return Z.cross(ms), Mat3([[mul(-2.0, J[0][1]), dxy, neg(J[1][2])],
                                  [dxy, mul(2.0, J[0][1]), J[0][2]],
                                  [neg(J[1][2]), J[0][2], 0.0]])
    mz2 = mul(2.0, ms[2])
    return Z * m, Mat3([[mz2, 0.0, neg(ms[0])], [0.0, mz2, neg(ms[1])], [neg(ms[0]), neg(ms[1]), 0.0]])


def _apply_inertia(m, ms, J, w, v):
    """I (w, v) = (J w + MS x v, m v + w x MS)."""
    return J @ w + ms.cross(v), v * m + w.cross(ms)


def _force_cross(w, v, n, f):
    """(w, v) x* (n, f) = (w x n + v x f, w x f)."""
    return w.cross(n) + v.cross(f), w.cross(f)


def velocities(ch: Chain, B, trig: JointTrig, qd):
    """Angular velocity w_j and origin velocity v_j of every joint frame, in its own axes:
    w' = Rx^T w, v' = Rx^T v + w' x [a, 0, d] in the twisted parent frame, then Rz^T, plus the joint rate."""
    w, v = ZERO3, ZERO3
    out = []
    for i, jt in enumerate(ch.joints):
        pose = trig.pose(ch, i)
        w_twisted = pose.twist.T @ w
        v_twisted = pose.twist.T @ v + w_twisted.cross(pose.twisted_offset())
        w, v = pose.turn.T @ w_twisted, pose.turn.T @ v_twisted
        if jt.revolute:
            w = Vec3((w[0], w[1], add(w[2], qd[i])))
        else:
            v = Vec3((v[0], v[1], add(v[2], qd[i])))
        w, v = w.var(B), v.var(B)
        out.append((w, v))
    return out


def joint_forces(ch: Chain, B, trig: JointTrig, qd, vel):
    """The backward recursion: for every joint j, in frame j, (F_j, F1_j, G_j) of the module docstring;
    `ch` holds the base parameters."""
    n = ch.n
    level = steps(ch)           # its composite step is the mass matrix's; [:2] = (MS, J)
    m = [jt.mass for jt in ch.joints]
    MS = [Vec3(jt.ms) for jt in ch.joints]
    J = [Mat3(jt.j) for jt in ch.joints]
    rel_ms, rel_J = ZERO3, ZERO33     # I^_j: rate of the composite's components in frame j (m' = 0)
    rel_h = (ZERO3, ZERO3)            # h^_j: momentum of links j+1..n relative to frame j, (n, f)
    out = [None] * n
    for j in range(n - 1, -1, -1):
        jt = ch.joints[j]
        w, v = vel[j]
        F = tuple(x.var(B) for x in _axis_force(jt, m[j], MS[j], J[j]))
        vn, vf = _force_cross(w, v, *F)
        rn, rf = _axis_force(jt, 0.0, rel_ms, rel_J)
        Fd = vn + rn, vf + rf                                             # F'_j
        dms, dJ = _axis_inertia_rate(jt, m[j], MS[j], J[j])
        qn, qf = _apply_inertia(0.0, dms, dJ, w, v)
        hn, hf = _cross_axis(jt, *rel_h)
        Qn, Qf = qn + hn, qf + hf                                         # Q_j
        F1 = ((Fd[0] + Qn) * 0.5).var(B), ((Fd[1] + Qf) * 0.5).var(B)
        G = ((Fd[0] - Qn) * 0.5).var(B), ((Fd[1] - Qf) * 0.5).var(B)
        out[j] = (F, F1, G)
        if j == 0:
            break
        pose = trig.pose(ch, j)
        f, nn = level.wrench_to_parent(B, pose, (rel_h[1] + F[1] * qd[j]).var(B), (rel_h[0] + F[0] * qd[j]).var(B))
        rel_h = (nn, f)
        lam_ms = (rel_ms + dms * qd[j]).var(B)
        lam_J = (rel_J + dJ * qd[j]).var(B)
        ms, Jr = level.composite_to_parent(B, pose, 0.0, lam_ms, lam_J, ZERO3, ZERO33)[:2]
        rel_ms, rel_J = ms.var(B), Jr.var(B)
        ms, Jc = level.composite_to_parent(B, pose, m[j], MS[j], J[j], MS[j - 1], J[j - 1])[:2]
        MS[j - 1], J[j - 1] = ms.var(B), Jc.var(B)
        m[j - 1] = add(m[j - 1], m[j])
    return out


def _frames_from_first(ch: Chain, B, trig: JointTrig):
    """Rotation and origin of every joint frame in joint frame 1 (the chain re-rooted at frame 1)."""
    j0 = replace(ch.joints[0], alpha=0.0, a=0.0, d=0.0, theta=0.0, ca=1.0, sa=0.0)
    view = SimpleNamespace(c=[1.0] + trig.c[1:], s=[0.0] + trig.s[1:], d=[0.0] + trig.d[1:])
    Rs, ps, _, _ = frames(replace(ch, joints=(j0,) + ch.joints[1:]), B, view)
    return Rs, ps


def _carry_force(B, R, p, nf):
    """A force about the frame origin, frame axes -> about O_1, frame-1 axes: (R n + p x R f, R f)."""
    f = (R @ nf[1]).var(B)
    return [*(R @ nf[0] + p.cross(f)).var(B), *f]


def _carry_motion(B, R, p, ab):
    """A motion about the frame origin -> about O_1, frame-1 axes: (R a, R b + p x R a)."""
    a = (R @ ab[0]).var(B)
    return [*a, *(R @ ab[1] + p.cross(a)).var(B)]


def coriolis_matrix(ch: Chain, B, trig: JointTrig, qd):
    """The Christoffel-symbol C(q, qd) in O(n^2) operations (module docstring)."""
    ch = steps(ch).link_parameters(ch)
    n = ch.n
    vel = velocities(ch, B, trig, qd)
    forces = joint_forces(ch, B, trig, qd, vel)
    Rs, ps = _frames_from_first(ch, B, trig)
    S, Sd, F, F1, G = [], [], [], [], []
    for j, jt in enumerate(ch.joints):
        axis = (Z, ZERO3) if jt.revolute else (ZERO3, Z)
        S.append(_carry_motion(B, Rs[j], ps[j], axis))
        Sd.append(_carry_motion(B, Rs[j], ps[j], _axis_motion_rate(jt, *vel[j])))
        F.append(_carry_force(B, Rs[j], ps[j], forces[j][0]))
        F1.append(_carry_force(B, Rs[j], ps[j], forces[j][1]))
        G.append(_carry_force(B, Rs[j], ps[j], forces[j][2]))
    C = [[0.0] * n for _ in range(n)]
    for j, jt in enumerate(ch.joints):
        C[j][j] = _along_axis(jt, *forces[j][1])
        for i in range(j):
            C[i][j] = dot(S[i], F1[j])
            C[j][i] = add(dot(Sd[i], F[j]), dot(S[i], G[j]))
    return C

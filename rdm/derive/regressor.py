"""The Slotine-Li regressor Y(q, qd, qd_r, qdd_r) over the base inertial parameters theta:
Y theta = M(q) qdd_r + C(q, qd) qd_r + G(q) (4.3.4; Slotine & Li, "On the adaptive control of robot
manipulators", IJRR 1987), C the Christoffel matrix of coriolis.py, M with the rotor armature.

Derivation: O(n) per column, the body-level regressor (Atkeson, An & Hollerbach 1986; Pinocchio's
bodyRegressor), made Christoffel-consistent (Echeandia & Wensing, "Numerical methods to compute the
Coriolis matrix and Christoffel symbols for rigid-body systems", 2021: C = sum_k J_k^T (I_k J-dot_k +
B_k J_k), B(I, V) = 1/2 [(V x*) I + (I V) xbar - I (V x)], spatial axes). In body axes, about each
joint frame origin, with V_i the velocity, V_r,i = J_i qd_r and A_i = J_i qdd_r + J-dot_i qd_r + 1/2 V_i
x V_r,i (gravity as the base acceleration):

    A_i = X_i A_{i-1} + S_i qdd_r,i + 1/2 (V_i x S_i qd_r,i + V_r,i x S_i qd_i)
    F_i = I_i A_i + 1/2 (V_i x* I_i V_r,i + V_r,i x* I_i V_i),    tau_j = sum_{i >= j} S_j . X*_{j<-i} F_i

(symmetric in qd and qd_r, as the Christoffel form C(q, qd) qd_r must be; at qd_r = qd it is Newton-Euler).
F_i is linear in body i's 10 parameters (Khalil's XX..ZZ, MX, MY, MZ, M about the joint frame origin),
so the torque column of parameter k of body i is tau_j = (S_j in frame i) . F_ik, j <= i (`_columns`);
the rotor armature Ia_i adds qdd_r,i to row i. theta is found in two steps:

1. `chain.base_parameters`' regrouping (linear, so its matrix A follows from unit chains): the
   candidates are the regrouped entries A can make non-zero;
2. the candidates whose torque columns are zero or linearly dependent on earlier ones (numerically, on
   random states: Gautier's method, "Numerical calculation of the base inertial parameters of robots",
   1991) are regrouped into those: theta_i = candidate_i + sum_d beta_di candidate_d.

The regrouping leaves the torque unchanged for every parameter vector, so Y's column of theta_i is the
physical torque column of its candidate. `base_parameters(ch).matrix` maps the physical parameters to
theta (theta = T psi), whose rows are the regrouping the manifest and header list.
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass, replace

import numpy as np

from .algebra import ZERO3, Z, Mat3, Vec3, add, mul, neg, sub
from .chain import DEFAULT_LEVEL, Chain, Joint, base_parameters as regroup, chain
from .kinematics import JointTrig

NAMES = ("XX", "XY", "XZ", "YY", "YZ", "ZZ", "MX", "MY", "MZ", "M", "Ia")
FRICTION = ("FV", "FC")   # the friction columns: viscous qd_j, Coulomb sgn(qd_j) (sgn(0) = 0)
_J = {0: (0, 0), 1: (0, 1), 2: (0, 2), 3: (1, 1), 4: (1, 2), 5: (2, 2)}
ROWS_PER_CANDIDATE = 2   # the rank test's random states give twice as many rows (n each) as candidates
RANK_TOL = 1e-9          # relative: a column with a residual below this is dependent
COEF_TOL = 1e-12         # regrouping coefficients below this are rounding noise


def _vector(jt: Joint) -> list:
    """The 11 parameters of a joint, in NAMES order."""
    return [jt.j[r][k] for r, k in _J.values()] + list(jt.ms) + [jt.mass, jt.armature]


def _with(jt: Joint, values) -> Joint:
    """jt with its 11 parameters replaced by `values` (NAMES order)."""
    J = [[0.0] * 3 for _ in range(3)]
    for k, (r, c) in _J.items():
        J[r][c] = J[c][r] = float(values[k])
    return replace(jt, j=tuple(map(tuple, J)), ms=tuple(float(x) for x in values[6:9]), mass=float(values[9]),
                   armature=float(values[10]))


def _unit(ch: Chain, index: int) -> Chain:
    """The chain whose only non-zero parameter is number `index` (joint index // 11, NAMES order)."""
    joints = []
    for j, jt in enumerate(ch.joints):
        v = [0.0] * len(NAMES)
        if j == index // len(NAMES):
            v[index % len(NAMES)] = 1.0
        joints.append(_with(jt, v))
    return replace(ch, joints=tuple(joints))


def physical_names(n: int, friction: bool = False) -> list:
    """psi's names: NAMES of joint 1, ..., joint n, then (with friction) FV1..FVn, FC1..FCn."""
    names = [f"{p}{j + 1}" for j in range(n) for p in NAMES]
    return names + [f"{f}{j + 1}" for f in FRICTION for j in range(n)] if friction else names


def physical_values(model, friction: bool = False) -> np.ndarray:
    """psi of a RobotModel (physical_names order): link parameters about the joint frame origins, joint
    axes (as `chain` forms them, either DH convention), then the motors' viscous and Coulomb
    coefficients."""
    psi = [x for jt in chain(model).joints for x in _vector(jt)]
    if friction:
        psi += [l.motor.viscous for l in model.links] + [l.motor.coulomb for l in model.links]
    return np.array(psi, float)


def kinematics_difference(ch: Chain, other: Chain) -> tuple | None:
    """(field, problem) of the first thing besides the inertial parameters that Y depends on and that
    differs between two chains (joint count, joint type, DH constants, the frames the link data is
    given in, gravity), None if they have the same regressor."""
    if ch.n != other.n:
        return "links", f"{other.n} joints, not {ch.n}"
    for j, (a, b) in enumerate(zip(ch.joints, other.joints)):
        if (a.revolute, a.alpha, a.a, a.d, a.theta) != (b.revolute, b.alpha, b.a, b.d, b.theta):
            return f"links[{j}]", "joint type or DH constants differ"
    for j, (a, b) in enumerate(zip(ch.link_offsets, other.link_offsets)):
        if a != b:
            return f"links[{j}].dh", "the link frame (standard DH a, alpha) differs"
    if ch.link_offsets != other.link_offsets:
        return "convention", "differs"
    if ch.gravity != other.gravity:
        return "gravity", f"{list(other.gravity)}, not {list(ch.gravity)}"
    return None


@dataclass(frozen=True)
class BaseParameters:
    names: tuple          # theta's names: the candidate each one is kept as
    candidates: tuple     # index (into physical_names) of each theta's candidate entry
    matrix: np.ndarray    # p x len(psi): theta = matrix @ psi, psi the physical parameters (physical_names)
    friction: bool        # with the 2n friction columns at the end

    def regrouping(self, n: int) -> dict:
        """{name: [[coefficient, physical parameter], ...]}, the non-zero terms of each theta."""
        phys = physical_names(n, self.friction)
        return {name: [[float(c), phys[k]] for k, c in enumerate(row) if c != 0.0]
                for name, row in zip(self.names, self.matrix)}

    def of(self, model) -> np.ndarray:
        """theta for a RobotModel (of the chain's kinematics: the caller checks)."""
        return self.matrix @ physical_values(model, self.friction)


class _States:
    """The plain-float back-end on numpy arrays: one run of a derivation evaluates it at many states."""
    sin, cos = staticmethod(np.sin), staticmethod(np.cos)

    @staticmethod
    def var(x):
        return x


def _numeric_columns(ch: Chain, candidates, rng) -> np.ndarray:
    """The candidates' torque columns at random states, stacked (the rank test's matrix: states x n
    rows, a column per candidate)."""
    n, B = ch.n, _States()
    S = -(-ROWS_PER_CANDIDATE * len(candidates) // n)
    q = rng.uniform(-math.pi, math.pi, (n, S))
    qd, qd_r, qdd_r = rng.normal(0.0, 1.0, (3, n, S))
    cols = _columns(ch, B, JointTrig(ch, B, list(q)), list(qd), list(qd_r), list(qdd_r), candidates)
    W = np.array([[np.broadcast_to(x, (S,)) for x in col] for col in cols], float)    # candidate, row, state
    return W.transpose(2, 1, 0).reshape(S * n, len(candidates))


def base_parameters(ch: Chain, friction: bool = False) -> BaseParameters:
    """theta of the chain (module docstring), the same at every optimisation level; with `friction` the
    2n friction parameters FV, FC appended (each its own column: no inertial column is linear in qd
    alone or a sign)."""
    bp = _base_parameters(replace(ch, level=DEFAULT_LEVEL))
    if not friction:
        return bp
    n, k = ch.n, len(NAMES)
    extra = physical_names(ch.n, True)[n * k:]
    matrix = np.block([[bp.matrix, np.zeros((len(bp.names), 2 * n))], [np.zeros((2 * n, n * k)), np.eye(2 * n)]])
    return BaseParameters(bp.names + tuple(extra), bp.candidates + tuple(range(n * k, n * k + 2 * n)), matrix, True)


@functools.cache
def _base_parameters(ch: Chain) -> BaseParameters:
    n, k = ch.n, len(NAMES)
    # A: physical -> regrouped entries, column by column (chain.base_parameters is linear)
    A = np.array([[x for jt in regroup(_unit(ch, i)).joints for x in _vector(jt)] for i in range(n * k)]).T
    A[np.abs(A) < COEF_TOL] = 0.0
    candidates = [i for i in range(n * k) if np.any(A[i])]
    W = _numeric_columns(ch, candidates, np.random.default_rng(20261216))
    scale = max(1.0, float(np.max(np.abs(W))))
    # greedy, in candidate order: a column is kept if its residual off the kept ones' span (Gram-Schmidt,
    # twice for rounding) exceeds RANK_TOL; the others are regrouped into the kept by least squares
    kept, Q = [], np.zeros((W.shape[0], 0))
    for col in range(len(candidates)):
        r = W[:, col] - Q @ (Q.T @ W[:, col])
        r -= Q @ (Q.T @ r)
        if np.max(np.abs(r)) > RANK_TOL * scale:
            kept.append(col)
            Q = np.column_stack([Q, r / np.linalg.norm(r)])
    dependent = [c for c in range(len(candidates)) if c not in kept]
    K = np.eye(len(candidates))[kept]
    if dependent:
        beta = np.linalg.lstsq(W[:, kept], W[:, dependent], rcond=None)[0]
        whole = np.round(beta)           # an integer coefficient (equal columns: 1) without the rounding noise
        beta = np.where(np.abs(beta - whole) < COEF_TOL * np.maximum(1.0, np.abs(beta)), whole, beta)
        K[:, dependent] = beta
    T = K @ A[candidates]
    T[np.abs(T) < COEF_TOL] = 0.0
    names = tuple(physical_names(n)[candidates[c]] for c in kept)
    return BaseParameters(names, tuple(candidates[c] for c in kept), T, False)


def _to_child(pose, m):
    """A motion vector (w, v) about O_{i-1}, frame i-1 axes -> about O_i, frame i axes: Rx^T, the
    offset [a, 0, d] in the twisted frame (v + w x P), then Rz^T (as coriolis.velocities)."""
    w, v = m
    wt = pose.twist.T @ w
    vt = pose.twist.T @ v + wt.cross(pose.twisted_offset())
    return pose.turn.T @ wt, pose.turn.T @ vt


def _plus_axis(jt, m, rate):
    """m + S rate: the joint's motion added to a motion vector of its own frame."""
    w, v = m
    if jt.revolute:
        return Vec3((w[0], w[1], add(w[2], rate))), v
    return w, Vec3((v[0], v[1], add(v[2], rate)))


def _var(B, m):
    return tuple(x.var(B) for x in m)


def _motion(ch: Chain, B, trig: JointTrig, qd, qd_r, qdd_r):
    """Per body, frame axes about the frame origin: the velocity V = (w, v), the reference velocity
    V_r = (w_r, v_r) and the symmetric reference acceleration A = (al, a), by the forward recursion
    V_i = X V_{i-1} + S qd_i, V_r,i = X V_r,i-1 + S qd_r,i,
    A_i = X A_{i-1} + S qdd_r,i + 1/2 (V_i x S qd_r,i + V_r,i x S qd_i), A_0 = (0, -g)."""
    V = Vr = (ZERO3, ZERO3)
    A = (ZERO3, -Vec3(ch.gravity))
    out = []
    for i, jt in enumerate(ch.joints):
        pose = trig.pose(ch, i)
        V = _var(B, _plus_axis(jt, _to_child(pose, V), qd[i]))
        Vr = _var(B, _plus_axis(jt, _to_child(pose, Vr), qd_r[i]))
        al, a = _plus_axis(jt, _to_child(pose, A), qdd_r[i])
        # 1/2 (V x S qd_r + V_r x S qd): (u x z, t x z) for a turn, (0, u x z) for a slide
        u = (V[0] * qd_r[i] + Vr[0] * qd[i]) * 0.5
        if jt.revolute:
            t = (V[1] * qd_r[i] + Vr[1] * qd[i]) * 0.5
            al, a = al + u.cross(Z), a + t.cross(Z)
        else:
            a = a + u.cross(Z)
        A = _var(B, (al, a))
        out.append((V, Vr, A))
    return out


def _body_columns(B, V, Vr, A):
    """The body wrenches (n, f) of the 10 unit parameters (NAMES[:10]) of one body,
    F = I A + 1/2 (V x* I V_r + V_r x* I V) with I (w, v) = (J w + MS x v, m v + w x MS), written out:
    with P = 1/2 (w w_r^T + w_r w^T), b = a + 1/2 (w x v_r + w_r x v) and U = [al]x + P - tr(P) 1
    (Khalil's U at V_r = V), m gives (0, b), MS_k (e_k x b, U e_k) and J (J al + axial(J P), 0),
    axial(A) = (A_zy - A_yz, A_xz - A_zx, A_yx - A_xy)."""
    (w, v), (wr, vr), (al, a) = V, Vr, A
    b = (a + (w.cross(vr) + wr.cross(v)) * 0.5).var(B)
    P = [[None] * 3 for _ in range(3)]
    for r in range(3):
        P[r][r] = B.var(mul(w[r], wr[r]))
        for c in range(r):
            P[r][c] = P[c][r] = B.var(mul(add(mul(w[r], wr[c]), mul(w[c], wr[r])), 0.5))
    tr = [B.var(add(P[1][1], P[2][2])), B.var(add(P[0][0], P[2][2])), B.var(add(P[0][0], P[1][1]))]
    # U = [al]x + P - tr(P) 1:  U_rr = -(P_ss + P_tt),  U_rc = P_rc - eps_rck al_k
    U = Mat3([[neg(tr[0]), sub(P[0][1], al[2]), add(P[0][2], al[1])],
              [add(P[0][1], al[2]), neg(tr[1]), sub(P[1][2], al[0])],
              [sub(P[0][2], al[1]), add(P[1][2], al[0]), neg(tr[2])]])
    cols = []
    for r, c in _J.values():           # J = E_rc (symmetric unit): n = E al + axial(E P), f = 0
        E = [[0.0] * 3 for _ in range(3)]
        E[r][c] = E[c][r] = 1.0
        EP = Mat3(E) @ Mat3(P)
        n = Mat3(E) @ al + Vec3((sub(EP[2][1], EP[1][2]), sub(EP[0][2], EP[2][0]), sub(EP[1][0], EP[0][1])))
        cols.append((n, ZERO3))
    for k in range(3):
        e = Vec3([1.0 if i == k else 0.0 for i in range(3)])
        cols.append((e.cross(b), U.column(k)))
    cols.append((ZERO3, b))
    return cols


def _columns(ch: Chain, B, trig: JointTrig, qd, qd_r, qdd_r, indices) -> list:
    """The torque columns (n entries each) of the physical parameters `indices` (physical_names with
    friction): parameter k of body i acts through its body wrench F_ik only, tau_j = S_j . F_ik for
    j <= i, with S_j joint j's motion axis carried out to frame i (i(i-1)/2 motion transforms in all);
    the rotor armature Ia_i gives qdd_r,i on row i, FV_i qd_i, FC_i sgn(qd_i)."""
    n, k = ch.n, len(NAMES)
    motion = _motion(ch, B, trig, qd, qd_r, qdd_r)
    wanted = {c // k for c in indices if c < n * k}
    axes, wrenches = [], {}
    for i, jt in enumerate(ch.joints[:max(wanted, default=-1) + 1]):
        if i:
            axes = [_var(B, _to_child(trig.pose(ch, i), s)) for s in axes]
        axes.append((Z, ZERO3) if jt.revolute else (ZERO3, Z))
        if i in wanted:
            wrenches[i] = (list(axes), _body_columns(B, *motion[i]))
    cols = []
    for c in indices:
        i, kind = divmod(c, k)
        col = [0.0] * n
        if c >= n * k:
            coulomb, j = divmod(c - n * k, n)
            col[j] = sub(B.select_lt(0.0, qd[j], 1.0, 0.0), B.select_lt(qd[j], 0.0, 1.0, 0.0)) if coulomb else qd[j]
        elif NAMES[kind] == "Ia":
            col[i] = qdd_r[i]
        else:
            nn, f = wrenches[i][1][kind]
            for j, (sw, sv) in enumerate(wrenches[i][0]):
                col[j] = add(sw.dot(nn), sv.dot(f))
        cols.append(col)
    return cols


def regressor(ch: Chain, B, q, qd, qd_r, qdd_r, friction: bool = False) -> list:
    """Y (n x p, by rows): column k the torque column of theta's k-th candidate (module docstring)."""
    cols = _columns(ch, B, JointTrig(ch, B, q), qd, qd_r, qdd_r, base_parameters(ch, friction).candidates)
    return [[col[i] for col in cols] for i in range(ch.n)]

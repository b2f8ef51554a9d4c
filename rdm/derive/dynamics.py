"""Rigid-body dynamics: Newton-Euler (InvDyn), composite-rigid-body mass matrix, gravity and the
LDL^T solve of forward dynamics (the Coriolis matrix is coriolis.py).

Khalil's customised Newton-Euler: link parameters about the frame origin (first moment MS, inertia J),
everything expressed in the moving joint frames, the twist rotation applied separately from the joint
rotation, gravity as the base acceleration -g, and the wrench the tool exerts on the environment
entered as the load of the last link, so one recursion gives tau = M qdd + C qd + G + J^T F (5.2.12,
5.2.14).
"""
from __future__ import annotations

from .algebra import Z, Mat3, Vec3, add, mul, neg, sub
from .chain import Chain
from .kinematics import JointTrig, forward_motion
from .levels import steps


def tool_wrench(ch: Chain, B, trig: JointTrig, wrench):
    """(f, n) of wrench = [f; n] (world axes) in frame {n}: turned into frame {0} when the robot is
    mounted, then down the chain."""
    fe, ne = Vec3(wrench[:3]), Vec3(wrench[3:])
    if ch.mounted_rotation:
        base_T = Mat3(tuple(zip(*ch.base_R)))
        fe, ne = (base_T @ fe).var(B), (base_T @ ne).var(B)
    for i in range(ch.n):
        pose = trig.pose(ch, i)
        fe, ne = pose.to_child(fe).var(B), pose.to_child(ne).var(B)
    return fe, ne


def rnea(ch: Chain, B, trig: JointTrig, qd=None, qdd=None, gravity=True, wrench=None, wrench_n=None):
    """Recursive Newton-Euler (InvDyn, 5.2.14; Craig, Introduction to Robotics, 3rd ed., (6.45)-(6.53),
    in Khalil & Dombre's customised form, 2002, ch. 9) on the level's link parameters. Any of qd, qdd,
    wrench may be None (zero); gravity toggles -g at the base. wrench = [f; n] exerted by the robot on
    the environment at the tool point, world axes; or wrench_n, the same already in frame {n} as
    (f, n) (`tool_wrench`). Returns the joint forces (without armature)."""
    level = steps(ch)
    ch = level.link_parameters(ch)
    n = ch.n
    fe = ne = None
    if wrench_n is not None:
        fe, ne = wrench_n
    elif wrench is not None:
        fe, ne = tool_wrench(ch, B, trig, wrench)
    F, N = [], []
    vd0 = -Vec3(ch.gravity) if gravity else None
    for i, w, wd, vd, point_acceleration in forward_motion(ch, B, trig, level, qd, qdd, vd0):
        jt = ch.joints[i]
        ms, J = Vec3(jt.ms), Mat3(jt.j)
        # link wrench about O_i (Craig (6.49)-(6.50) with MS, J about the frame origin):
        # F_i = m vd + wd x MS + w x (w x MS);  N_i = J wd + w x (J w) + MS x vd
        Fi = vd * jt.mass + point_acceleration(ms)
        Ni = J @ wd + w.cross((J @ w).var(B)) + ms.cross(vd)
        F.append(Fi.var(B))
        N.append(Ni.var(B))
    # backward recursion (Craig (6.51)-(6.53)): f_i = F_i + R f_{i+1},  n_i = N_i + R n_{i+1} + P_{i+1} x R f_{i+1}
    f, nn = F[-1], N[-1]
    if fe is not None:
        f = f + fe
        nn = nn + ne + Vec3(ch.tool_p).cross(fe)
    tau = [None] * n
    for i in range(n - 1, -1, -1):
        jt = ch.joints[i]
        f, nn = f.var(B), nn.var(B)
        tau[i] = nn[2] if jt.revolute else f[2]
        if i == 0:
            break
        f, nn = level.wrench_to_parent(B, trig.pose(ch, i), f, nn, F[i - 1], N[i - 1], offset_first=True)
    return tau


def inverse_dynamics(ch: Chain, B, q, qd, qdd, wrench):
    """InvDyn (5.2.12): Newton-Euler's joint forces plus the rotor armature's Ia_i qdd_i."""
    tau = rnea(ch, B, JointTrig(ch, B, q), qd=qd, qdd=qdd, wrench=wrench)
    return [add(t, mul(jt.armature, a)) for t, jt, a in zip(tau, ch.joints, qdd)]


def mass_matrix(ch: Chain, B, trig: JointTrig):
    """Composite-rigid-body algorithm (the thesis' inertia matrix, Table A-2; Featherstone, Rigid Body
    Dynamics Algorithms, 2008, 6.2) on the level's link parameters: composite
    mass, first moment and inertia of links i..n about O_i, then each column propagated down the chain,
    every step in the twisted parent frame (Rz, then the offset [a, 0, d], then the constant Rx). From
    level 2 a column's first step comes out of the composite step (its twisted-frame composite about
    O_{i-1}), so column j needs j - 1 wrench steps instead of j."""
    level = steps(ch)
    ch = level.link_parameters(ch)
    n = ch.n
    Mc = [jt.mass for jt in ch.joints]
    MS = [Vec3(jt.ms) for jt in ch.joints]
    Jc = [Mat3(jt.j) for jt in ch.joints]
    first = [None] * n        # column j's wrench in frame j-1, if the composite step formed it
    for i in range(n - 1, 0, -1):
        ms, J, first[i] = level.composite_to_parent(B, trig.pose(ch, i), Mc[i], MS[i], Jc[i], MS[i - 1], Jc[i - 1])
        Jc[i - 1] = J.var(B)
        MS[i - 1] = ms.var(B)
        Mc[i - 1] = add(Mc[i - 1], Mc[i])
    M = [[0.0] * n for _ in range(n)]
    for j in range(n):
        jt = ch.joints[j]
        if jt.revolute:   # unit qdd_j about z: f = z x MS, n = J z
            f, nn = Z.cross(MS[j]), Jc[j].column(2)
            M[j][j] = add(nn[2], jt.armature)
        else:             # unit acceleration along z: f = Mc z, n = MS x z
            f, nn = Z * Mc[j], MS[j].cross(Z)
            M[j][j] = add(f[2], jt.armature)
        top = j
        if first[j] is not None:
            f, nn = first[j]
            M[j - 1][j] = M[j][j - 1] = nn[2] if ch.joints[j - 1].revolute else f[2]
            top = j - 1
        for i in range(top, 0, -1):
            f, nn = level.wrench_to_parent(B, trig.pose(ch, i), f, nn)
            M[i - 1][j] = nn[2] if ch.joints[i - 1].revolute else f[2]
            M[j][i - 1] = M[i - 1][j]
    return M


def gravity(ch: Chain, B, trig: JointTrig):
    """Gravity vector alone (Table A-2), Newton-Euler at rest: g rotated up the chain, composite first
    moments down it; G_i = -(MS^c_i x g_i)_z (revolute) or -M^c_i g_i,z (prismatic)."""
    ch = steps(ch).link_parameters(ch)
    n = ch.n
    g = Vec3(ch.gravity)
    gs = []
    for i in range(n):
        g = trig.pose(ch, i).to_child(g).var(B)
        gs.append(g)
    G = [0.0] * n
    MS = Vec3(ch.joints[-1].ms)
    Mc = ch.joints[-1].mass
    for i in range(n - 1, -1, -1):
        jt = ch.joints[i]
        g = gs[i]
        if jt.revolute:
            G[i] = neg(MS.cross(g)[2])
        else:
            G[i] = neg(mul(Mc, g[2]))
        if i == 0:
            break
        pose = trig.pose(ch, i)
        MS = (Vec3(ch.joints[i - 1].ms) + pose.to_parent(MS) + pose.origin() * Mc).var(B)
        Mc = Mc + ch.joints[i - 1].mass
    return G


def cholesky_solve(B, M, b):
    """Solve M x = b for symmetric positive-definite M by LDL^T, no square roots (the thesis'
    Cholesky solve, 5.2.6-5.2.7; Golub & Van Loan, Matrix Computations, 4.1)."""
    return ldl_solve(B, *ldl(B, M), b)


def ldl(B, M):
    """(L, 1 / D) of M = L D L^T, L unit lower triangular (5.2.6)."""
    n = len(M)
    L = [[0.0] * n for _ in range(n)]
    D = [0.0] * n
    Dinv = [0.0] * n
    for j in range(n):
        D[j] = B.var(sub(M[j][j], add(*[mul(mul(L[j][k], L[j][k]), D[k]) for k in range(j)])))
        Dinv[j] = B.var(1.0 / D[j]) if not isinstance(D[j], float) else 1.0 / D[j]
        for i in range(j + 1, n):
            L[i][j] = B.var(mul(sub(M[i][j], add(*[mul(mul(L[i][k], L[j][k]), D[k]) for k in range(j)])), Dinv[j]))
    return L, Dinv


def ldl_solve(B, L, Dinv, b):
    """x of L D L^T x = b: forward substitution, the scaling by 1 / D, back substitution (5.2.7)."""
    n = len(b)
    y = [0.0] * n
    for i in range(n):
        y[i] = B.var(sub(b[i], add(*[mul(L[i][k], y[k]) for k in range(i)])))
    x = [0.0] * n
    for i in range(n - 1, -1, -1):
        x[i] = B.var(sub(mul(y[i], Dinv[i]), add(*[mul(L[k][i], x[k]) for k in range(i + 1, n)])))
    return x


def ldl_inverse(B, L, Dinv):
    """M^-1 = L^-T D^-1 L^-1 of M = L D L^T (5.2.6), symmetric by construction: X = L^-1 by forward
    substitution on the unit columns, then (M^-1)_ik = sum_{m >= k} X_mi X_mk / D_m for i <= k."""
    n = len(L)
    X = [[1.0 if i == k else 0.0 for k in range(n)] for i in range(n)]
    for m in range(n):
        for i in range(m):
            X[m][i] = B.var(neg(add(*[mul(L[m][r], X[r][i]) for r in range(i, m)])))
    Y = [[B.var(mul(X[m][i], Dinv[m])) for i in range(m + 1)] for m in range(n)]
    Minv = [[0.0] * n for _ in range(n)]
    for i in range(n):
        for k in range(i, n):
            Minv[i][k] = Minv[k][i] = B.var(add(*[mul(Y[m][i], X[m][k]) for m in range(k, n)]))
    return Minv

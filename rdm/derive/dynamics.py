"""Rigid-body dynamics: Newton-Euler (InvDyn), composite-rigid-body mass matrix, gravity and the
LDL^T solve of forward dynamics (the Coriolis matrix is coriolis.py).

Khalil's customised Newton-Euler: link parameters about the frame origin (first moment MS, inertia J),
everything expressed in the moving joint frames, the twist rotation applied separately from the joint
rotation, gravity as the base acceleration -g, and the wrench the tool exerts on the environment
entered as the load of the last link, so one recursion gives tau = M qdd + C qd + G + J^T F (5.2.12,
5.2.14).
"""
from __future__ import annotations

from .algebra import add, cross, dot, matvec, mul, neg, sub, var_vec, vadd, vneg, vscale
from .chain import Chain, dynamic_parameters
from .kinematics import JointTrig, forward_motion, origin, rx_vec, rz_vec, to_child, to_parent


def p_mid(jt, d):
    """^{i-1}P_i in the parent frame turned by the twist, Rx(alpha)^T ^{i-1}P_i = [a, 0, d]."""
    return [jt.a, 0.0, d]


def to_parent_wrench(B, level, jt, c, s, d, f, n, F=(0.0, 0.0, 0.0), N=(0.0, 0.0, 0.0), offset_first=False):
    """F + R f and N + R n + P x R f: force and moment about O_i (frame i) carried to frame i-1,
    moment about O_{i-1}, plus the parent's own (F, N). From level 2: Rz first, then the offset
    [a, 0, d] in the twisted parent frame, then the constant Rx(alpha). `offset_first` sums the offset
    moment before the rotated moment: the same operations, a shorter dependency chain down the
    Newton-Euler recursion (it costs a few operations of CSE in the CRBA columns, so not there)."""
    if level < 2:
        Rf = var_vec(B, to_parent(jt, c, s, f))
        return (var_vec(B, vadd(F, Rf)),
                var_vec(B, vadd(N, to_parent(jt, c, s, n), cross(origin(jt, d), Rf))))
    f1 = var_vec(B, rz_vec(c, s, f))
    m = cross(p_mid(jt, d), f1)
    n1 = rz_vec(c, s, n, acc=m) if offset_first else vadd(rz_vec(c, s, n), m)
    return var_vec(B, rx_vec(jt, f1, acc=F)), var_vec(B, rx_vec(jt, n1, acc=N))


def rnea(ch: Chain, B, trig: JointTrig, qd=None, qdd=None, gravity=True, wrench=None):
    """Recursive Newton-Euler on the base inertial parameters. Any of qd, qdd, wrench may be None
    (zero); gravity toggles -g at the base. wrench = [f; n] exerted by the robot on the environment at
    the tool point, base axes. Returns the joint forces (without armature)."""
    ch = dynamic_parameters(ch)
    n = ch.n
    fe = list(wrench[:3]) if wrench is not None else None
    ne = list(wrench[3:]) if wrench is not None else None
    F, N = [], []
    vd0 = vneg(list(ch.gravity)) if gravity else None
    for i, w, wd, vd, U in forward_motion(ch, B, trig, qd, qdd, vd0, use_u=ch.level >= 3):
        jt = ch.joints[i]
        c, s = trig.c[i], trig.s[i]
        if fe is not None:                       # rotate the tool wrench down the chain to frame {n}
            fe = var_vec(B, to_child(jt, c, s, fe))
            ne = var_vec(B, to_child(jt, c, s, ne))
        ms, J = list(jt.ms), [list(r) for r in jt.j]
        # F_i = m vd + wd x MS + w x (w x MS) = m vd + U MS;  N_i = J wd + w x (J w) + MS x vd
        tr = matvec(U, ms) if ch.level >= 3 else vadd(cross(wd, ms), cross(w, cross(w, ms)))
        Fi = vadd(vscale(jt.mass, vd), tr)
        Ni = vadd(matvec(J, wd), cross(w, var_vec(B, matvec(J, w))), cross(ms, vd))
        F.append(var_vec(B, Fi))
        N.append(var_vec(B, Ni))
    # backward recursion: f_i = F_i + R f_{i+1},  n_i = N_i + R n_{i+1} + P_{i+1} x R f_{i+1}
    f, nn = F[-1], N[-1]
    if fe is not None:
        f = vadd(f, fe)
        nn = vadd(nn, ne, cross(list(ch.tool_p), fe))
    tau = [None] * n
    for i in range(n - 1, -1, -1):
        jt = ch.joints[i]
        f, nn = var_vec(B, f), var_vec(B, nn)
        tau[i] = nn[2] if jt.revolute else f[2]
        if i == 0:
            break
        f, nn = to_parent_wrench(B, ch.level, jt, trig.c[i], trig.s[i], trig.d[i], f, nn, F[i - 1], N[i - 1],
                                 offset_first=True)
    return tau


def _skew_mul(P, Q):
    """[P]x [Q]x as a 3x3 matrix (= Q P^T - (P.Q) I)."""
    pq = dot(P, Q)
    return [[sub(mul(Q[i], P[j]), pq) if i == j else mul(Q[i], P[j]) for j in range(3)] for i in range(3)]


def _sym(xx, yy, zz, xy, xz, yz):
    return [[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]]


def _rot_sym_plane(B, J, i, j, k, c, s, tw, A):
    """A + R J R^T for a rotation by (c, s) in the (i, j) plane (k the axis), built from the six
    distinct entries of the symmetric J; tw = (cos^2, sin cos, sin 2θ, cos 2θ). With D = J_ii - J_jj
    and u = D cos^2 - J_ij sin 2θ: (R J R^T)_ii = J_jj + u, _jj = J_ii - u, _ij = J_ij cos 2θ + D sin cos
    (9 operations, each entry three deep; A, the parent's own tensor, is added to the early terms)."""
    cc, sc, s2, c2 = tw
    D = sub(J[i][i], J[j][j])
    u = B.var(sub(mul(D, cc), mul(J[i][j], s2)))
    out = [[None] * 3 for _ in range(3)]
    out[i][i] = add(add(A[i][i], J[j][j]), u)
    out[j][j] = sub(add(A[j][j], J[i][i]), u)
    out[k][k] = add(A[k][k], J[k][k])
    out[i][j] = out[j][i] = add(add(A[i][j], mul(J[i][j], c2)), mul(D, sc))
    out[i][k] = out[k][i] = sub(add(A[i][k], mul(c, J[i][k])), mul(s, J[j][k]))
    out[j][k] = out[k][j] = add(add(A[j][k], mul(s, J[i][k])), mul(c, J[j][k]))
    return [[B.var(x) for x in row] for row in out]


def _double_angle(c, s):
    """(cos^2, sin cos, sin 2θ, cos 2θ) for _rot_sym_plane."""
    cc, sc = mul(c, c), mul(s, c)
    return cc, sc, mul(2.0, sc), sub(mul(2.0, cc), 1.0)


def _composite_twisted(B, jt, c, s, d, m, ms, J, own_ms, own_J):
    """Composite (m, MS, J) of links i..n about O_i, frame i -> the composite of links i-1..n about
    O_{i-1}, frame i-1 (the parent's own MS, J added): Rz, the parallel-axis terms with P' = [a, 0, d]
    in the twisted frame, then Rx, on the six distinct entries of the symmetric tensors."""
    a = jt.a
    sp = var_vec(B, rz_vec(c, s, ms))                                     # Rz MS_i
    # parallel-axis terms: m(|P|^2 I - P P^T) + 2(P.s)I - P s^T - s P^T; with P = [a, 0, d] the yy term
    # is the sum of the xx and zz ones
    xx = B.var(add(mul(m, mul(d, d)), mul(2.0, mul(d, sp[2]))))
    zz = B.var(add(mul(m, mul(a, a)), mul(2.0, mul(a, sp[0]))))
    pa = _sym(xx, add(xx, zz), zz,
              neg(mul(a, sp[1])),
              neg(add(mul(m, mul(a, d)), add(mul(a, sp[2]), mul(d, sp[0])))),
              neg(mul(d, sp[1])))
    pa = [[B.var(x) for x in row] for row in pa]
    Jm = _rot_sym_plane(B, J, 0, 1, 2, c, s, [B.var(x) for x in _double_angle(c, s)], pa)
    Jx = _rot_sym_plane(B, Jm, 1, 2, 0, jt.ca, jt.sa, _double_angle(jt.ca, jt.sa), own_J)
    msm = var_vec(B, [add(sp[0], mul(m, a)), sp[1], add(sp[2], mul(m, d))])    # MS about O_{i-1}, twisted axes
    # column i of M, first step for free: the wrench of a unit acceleration of joint i on links i..n,
    # from the twisted-frame composite (about O_{i-1}) the step has just formed, then Rx
    if jt.revolute:   # about z_i through P': f = z x (MS - m P'), n = Jm z + MS x (P' x z)
        f = [neg(sp[1]), sp[0], 0.0]
        nn = [add(Jm[0][2], mul(a, msm[2])), Jm[1][2], sub(Jm[2][2], mul(a, msm[0]))]
    else:             # along z_i: f = m z, n = MS x z
        f = [0.0, 0.0, m]
        nn = [msm[1], neg(msm[0]), 0.0]
    column = var_vec(B, rx_vec(jt, f)), var_vec(B, rx_vec(jt, nn))
    return rx_vec(jt, msm, acc=own_ms), Jx, column


def _composite_plain(B, jt, c, s, d, m, ms, J, own_ms, own_J):
    """The same step written directly: R J R^T as two full matrix rotations, parent-frame P."""
    P = origin(jt, d)
    sR = var_vec(B, to_parent(jt, c, s, ms))
    RJ = [to_parent(jt, c, s, [J[0][k], J[1][k], J[2][k]]) for k in range(3)]     # RJ[k]: column k of R J
    RJRt = [to_parent(jt, c, s, [RJ[k][r] for k in range(3)]) for r in range(3)]  # rows of (R J) R^T
    A, Bm, PP = _skew_mul(P, sR), _skew_mul(sR, P), _skew_mul(P, P)
    dJ = [[sub(sub(RJRt[r][k], add(A[r][k], Bm[r][k])), mul(m, PP[r][k])) for k in range(3)] for r in range(3)]
    return vadd(own_ms, sR, vscale(m, P)), _sym(*[add(own_J[r][k], dJ[r][k])
                                                  for r, k in ((0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2))]), None


def composite_step(level: int):
    """The CRBA's composite step at an optimisation level: (B, jt, c, s, d, m, MS, J, own MS, own J) ->
    (MS, J of links i-1..n about O_{i-1} in frame i-1, column i's first wrench or None)."""
    return _composite_twisted if level >= 2 else _composite_plain


def mass_matrix(ch: Chain, B, trig: JointTrig):
    """Composite-rigid-body algorithm (the thesis' inertia matrix) on the base parameters: composite
    mass, first moment and inertia of links i..n about O_i, then each column propagated down the chain,
    every step in the twisted parent frame (Rz, then the offset [a, 0, d], then the constant Rx). From
    level 2 a column's first step comes out of the composite step (its twisted-frame composite about
    O_{i-1}), so column j needs j - 1 wrench steps instead of j."""
    ch = dynamic_parameters(ch)
    n = ch.n
    Mc = [jt.mass for jt in ch.joints]
    MS = [list(jt.ms) for jt in ch.joints]
    Jc = [[list(r) for r in jt.j] for jt in ch.joints]
    first = [None] * n        # column j's wrench in frame j-1, if the composite step formed it
    step = composite_step(ch.level)
    for i in range(n - 1, 0, -1):
        jt = ch.joints[i]
        ms, J, first[i] = step(B, jt, trig.c[i], trig.s[i], trig.d[i], Mc[i], MS[i], Jc[i], MS[i - 1], Jc[i - 1])
        Jc[i - 1] = [[B.var(x) for x in row] for row in J]
        MS[i - 1] = var_vec(B, ms)
        Mc[i - 1] = add(Mc[i - 1], Mc[i])
    M = [[0.0] * n for _ in range(n)]
    for j in range(n):
        jt = ch.joints[j]
        if jt.revolute:   # unit qdd_j about z: f = z x MS, n = J z
            f = [neg(MS[j][1]), MS[j][0], 0.0]
            nn = [Jc[j][0][2], Jc[j][1][2], Jc[j][2][2]]
            M[j][j] = add(nn[2], jt.armature)
        else:             # unit acceleration along z: f = Mc z, n = MS x z
            f = [0.0, 0.0, Mc[j]]
            nn = [MS[j][1], neg(MS[j][0]), 0.0]
            M[j][j] = add(f[2], jt.armature)
        top = j
        if first[j] is not None:
            f, nn = first[j]
            M[j - 1][j] = M[j][j - 1] = nn[2] if ch.joints[j - 1].revolute else f[2]
            top = j - 1
        for i in range(top, 0, -1):
            ji = ch.joints[i]
            f, nn = to_parent_wrench(B, ch.level, ji, trig.c[i], trig.s[i], trig.d[i], f, nn)
            M[i - 1][j] = nn[2] if ch.joints[i - 1].revolute else f[2]
            M[j][i - 1] = M[i - 1][j]
    return M


def gravity(ch: Chain, B, trig: JointTrig):
    """Gravity vector alone: g rotated up the chain, composite first moments down it;
    G_i = -(MS^c_i x g_i)_z (revolute) or -M^c_i g_i,z (prismatic)."""
    ch = dynamic_parameters(ch)
    n = ch.n
    g = list(ch.gravity)
    gs = []
    for i, jt in enumerate(ch.joints):
        g = var_vec(B, to_child(jt, trig.c[i], trig.s[i], g))
        gs.append(g)
    G = [0.0] * n
    MS = list(ch.joints[-1].ms)
    Mc = ch.joints[-1].mass
    for i in range(n - 1, -1, -1):
        jt = ch.joints[i]
        g = gs[i]
        if jt.revolute:
            G[i] = neg(sub(mul(MS[0], g[1]), mul(MS[1], g[0])))
        else:
            G[i] = neg(mul(Mc, g[2]))
        if i == 0:
            break
        sR = to_parent(jt, trig.c[i], trig.s[i], MS)
        MS = var_vec(B, vadd(list(ch.joints[i - 1].ms), sR, vscale(Mc, origin(jt, trig.d[i]))))
        Mc = Mc + ch.joints[i - 1].mass
    return G


def cholesky_solve(B, M, b):
    """Solve M x = b for symmetric positive-definite M by LDL^T (no square roots)."""
    n = len(b)
    L = [[0.0] * n for _ in range(n)]
    D = [0.0] * n
    Dinv = [0.0] * n
    for j in range(n):
        D[j] = B.var(sub(M[j][j], add(*[mul(mul(L[j][k], L[j][k]), D[k]) for k in range(j)])))
        Dinv[j] = B.var(1.0 / D[j]) if not isinstance(D[j], float) else 1.0 / D[j]
        for i in range(j + 1, n):
            L[i][j] = B.var(mul(sub(M[i][j], add(*[mul(mul(L[i][k], L[j][k]), D[k]) for k in range(j)])), Dinv[j]))
    y = [0.0] * n
    for i in range(n):
        y[i] = B.var(sub(b[i], add(*[mul(L[i][k], y[k]) for k in range(i)])))
    x = [0.0] * n
    for i in range(n - 1, -1, -1):
        x[i] = B.var(sub(mul(y[i], Dinv[i]), add(*[mul(L[k][i], x[k]) for k in range(i + 1, n)])))
    return x

"""Derivatives of the dynamics: d tau / d q as pair products of per-joint spatial vectors, d tau / d qd
= 2 C, and forward dynamics' by the chain rule.

inverse_dynamics_derivatives: d tau / d q of InvDyn (5.2.12-5.2.14), d tau / d qd = 2 C(q, qd) (the
Christoffel matrix, coriolis.py), d tau / d qdd being M (mass_matrix). forward_dynamics_derivatives: at
qdd = FD(q, qd, tau, F) (5.2.12 solved for qdd), d qdd / d x = -M^-1 d tau / d x for x = q, qd
(differentiating tau(q, qd, qdd(q, qd, tau)) = tau) and d qdd / d tau = M^-1 = L^-T D^-1 L^-1 from the
one LDL^T factorisation of M (5.2.6-5.2.7). The straight-line code forms M^-1, d tau / d q and C; the
two products by M^-1 (FD_PRODUCTS) are printed as loops (ir.Product), which the C compiler vectorises.

d tau / d q (`dtau_dq`), in the manner of Carpentier & Mansard ("Analytical derivatives of rigid body
dynamics algorithms", RSS 2018), in spatial vectors about a common frame's origin (motion (w, v), force
(n, f), x the motion cross product, x* its dual): with V_i, a_i the velocity and acceleration of link i
(a_0 = -g), S_i its joint's axis, F_i = sum_{l >= i} f_l (+ the tool wrench) what the joint transmits
and tau_i = S_i . F_i, turning joint k moves the links beyond it rigidly but for what they inherit from
link k's parent: d S_i / d q_k = S_k x S_i, d V_i / d q_k = S_k x (V_i - V_k), and
d a_i / d q_k = S_k x (a_i - a_lambda(k)) + S-dot_k x (V_i - V_lambda(k)) (k <= i, S-dot_k = V_k x S_k).
Then, with S_k x* F_i's part cancelling d S_i / d q_k . F_i,

    d tau_i / d q_k = -S_i . (I^C_i psi_k + K_i u_k)       k <= i
    d tau_i / d q_k =  S_i . (S_k x* F_k - I^C_k psi_k - K_k u_k)   k > i

with I^C_i the composite inertia of links i..n, u_k = S_k x V_k = -S-dot_k, psi_k = S_k x a_k + S-dot_k
x V_k, and K_i u = sum_{l >= i} (I_l (u x V_l) + V_l x* I_l u + u x* I_l V_l) = I^C-dot_i u + u x* h_i,
its transpose K_i^T S_i = I^C-dot_i S_i - S_i x* h_i (I^C-dot_i the world rate of I^C_i, h_i the
momentum of links i..n); the tool wrench, held in world axes at a moving point, adds -w_k . e_i to
every entry (`dtau_dq`). Everything per joint is formed in its own frame, from the Newton-Euler
recursion (dynamics.newton_euler) and the Coriolis matrix's composites (coriolis.joint_forces: I^C,
its rate I^, the relative momentum h^), and carried to frame 1; the pairs are 12- and 6-vector dot
products. REDIESTRO: 6057 operations (inverse) and 9087 (forward), from 6905 and 9942 by forward-mode
tangents of Newton-Euler through every link (`Tangents`, which tool_acceleration_derivatives still
uses), and its inverse kernel ran 1184-1285 ns against the tangents' 1492-1665 ns, alternating in one
harness; Stanford and planar3 take more operations this way (2364 against 1685, 285 against 234), for
the pair products grow with n^2 and their few links left the tangents little to propagate.

Tangent mode (`Tangents`, Griewank & Walther, "Evaluating Derivatives", 2nd ed., 2008, ch. 3) wraps a
back-end so that every scalar of a derivation is a `Dual`: its value and its partial derivatives with
respect to chosen inputs, the exact zeros left out; the back-end sees ordinary expressions, so its CSE
and the IR optimisation (rdm.ir) apply as to every kernel.
"""
from __future__ import annotations

from .algebra import Z, ZERO3, Vec3, add, dot, mul, neg, sub, var_vec, vsub
from .coriolis import (_apply_inertia, _axis_motion_rate, _carry_force, _carry_motion, _cross_axis, _force_cross,
                       _frames_from_first, coriolis_matrix, joint_forces, velocities)
from .dynamics import ldl, ldl_inverse, ldl_solve, mass_matrix, newton_euler, rnea, tool_wrench
from .kinematics import JointTrig
from .levels import steps


class Dual:
    """A scalar and its partials {direction: value} (absent = exactly 0), on the wrapped back-end."""
    __slots__ = ("v", "d")

    def __init__(self, v, d):
        self.v, self.d = v, d

    @staticmethod
    def of(x) -> "Dual":
        return x if isinstance(x, Dual) else Dual(x, {})

    def __add__(self, o):
        o = Dual.of(o)
        d = dict(self.d)
        for k, t in o.d.items():
            d[k] = add(d[k], t) if k in d else t
        return Dual(add(self.v, o.v), d)

    __radd__ = __add__

    def __neg__(self):
        return Dual(neg(self.v), {k: neg(t) for k, t in self.d.items()})

    def __sub__(self, o):
        return self + (-Dual.of(o))

    def __rsub__(self, o):
        return Dual.of(o) - self

    def __mul__(self, o):
        o = Dual.of(o)
        d = {k: mul(t, o.v) for k, t in self.d.items()}
        for k, t in o.d.items():
            d[k] = add(d[k], mul(self.v, t)) if k in d else mul(self.v, t)
        return Dual(mul(self.v, o.v), d)


class Tangents:
    """A back-end whose scalars are `Dual`s over back-end `B` (the calls a dynamics derivation makes)."""

    def __init__(self, B):
        self.B = B

    def seed(self, xs, first: int) -> list:
        """Inputs xs as Duals, element i the direction first + i."""
        return [Dual(x, {first + i: 1.0}) for i, x in enumerate(xs)]

    @staticmethod
    def const(xs) -> list:
        return [Dual(x, {}) for x in xs]

    def var(self, x):
        if not isinstance(x, Dual):
            return x
        B = self.B
        return Dual(B.var(x.v), {k: B.var(t) for k, t in x.d.items()})

    def sin(self, x):
        B = self.B
        c = B.var(B.cos(x.v))
        return Dual(B.var(B.sin(x.v)), {k: mul(c, t) for k, t in x.d.items()})

    def cos(self, x):
        B = self.B
        s = B.var(B.sin(x.v))
        return Dual(B.var(B.cos(x.v)), {k: neg(mul(s, t)) for k, t in x.d.items()})


def partials(ys, directions) -> list:
    """Rows y, columns the directions: [[d y_i / d x_k]]."""
    return [[Dual.of(y).d.get(k, 0.0) for k in directions] for y in ys]


def _motion_cross(a, b):
    """(w1, v1) x (w2, v2) = (w1 x w2, w1 x v2 + v1 x w2), spatial motion vectors."""
    return a[0].cross(b[0]), a[0].cross(b[1]) + a[1].cross(b[0])


def _plus(a, b):
    return a[0] + b[0], a[1] + b[1]


def _minus(a, b):
    return a[0] - b[0], a[1] - b[1]


def dtau_dq(ch, B, q, qd, qdd, w) -> list:
    """d tau / d q of InvDyn at (q, qd, qdd, w), n x n rows, as pair products (module docstring): per
    joint k, in frame k then carried to frame 1 with the Coriolis matrix's frames (coriolis.py),
    the motions S_k, S-dot_k, psi_k = S_k x a_k + S-dot_k x V_k (a_k the spatial acceleration, with -g)
    and the forces I^C_k S_k, A_k = I^C-dot_k S_k - S_k x* h_k, D_k = S_k x* F_k - I^C_k psi_k +
    I^C-dot_k S-dot_k + S-dot_k x* h_k (F_k the joint wrench, h_k the momentum of links k..n, I^C-dot_k
    their inertia's rate = I^_k + V_k x* I^C_k - I^C_k V_k x); then
    d tau_i / d q_k = A_i . S-dot_k - I^C_i S_i . psi_k (k <= i), S_i . D_k (k > i), each minus
    w_k . e_i for the tool wrench (f, n) held in world axes at the tool point p_t, e_i = f x t_i + n x w_i,
    t_i = w_i x p_t + v_i joint i's velocity column at the tool (S_i = (w_i, v_i))."""
    trig = JointTrig(ch, B, q)
    base = steps(ch).link_parameters(ch)
    vel = velocities(ch, B, trig, qd)
    forces = joint_forces(base, B, trig, qd, vel)
    motion, wrenches = newton_euler(ch, B, trig, qd, qdd, wrench=w)
    Rs, ps, pt = _frames_from_first(ch, B, trig, tool=True)
    n = ch.n
    S, Sd, psi, Fc, A, D = [], [], [], [], [], []
    for k, jt in enumerate(ch.joints):
        V = vel[k]
        _, wdk, vdk = motion[k]
        acc = (wdk, (vdk - V[0].cross(V[1])).var(B))                # spatial acceleration of frame k
        axis = (Z, ZERO3) if jt.revolute else (ZERO3, Z)
        rate = tuple(x.var(B) for x in _axis_motion_rate(jt, *V))    # S-dot_k = V_k x S_k
        psi_k = tuple(x.var(B) for x in _plus(_motion_cross(axis, acc), _motion_cross(rate, V)))
        f = forces[k]
        m, MS, J = f.inertia
        h = tuple(x.var(B) for x in _plus(_apply_inertia(m, MS, J, *V), f.rel_h))    # h_k = I^C_k V_k + h^_k
        IcSd = tuple(x.var(B) for x in _apply_inertia(m, MS, J, *rate))
        Ak = _minus(_minus(f.Fd, IcSd), _cross_axis(jt, *h))     # F'_k = d/dt (I^C_k S_k)
        fk, nk = wrenches[k]
        # D_k with I^C-dot_k S-dot_k = I^_k S-dot_k + V_k x* (I^C_k S-dot_k) - I^C_k (V_k x S-dot_k)
        Dk = _minus(_cross_axis(jt, nk, fk), _apply_inertia(m, MS, J, *_plus(psi_k, _motion_cross(V, rate))))
        Dk = _plus(_plus(Dk, _apply_inertia(0.0, *f.rate, *rate)), _force_cross(*V, *IcSd))
        Dk = _plus(Dk, _force_cross(*rate, *h))
        S.append(_carry_motion(B, Rs[k], ps[k], axis))
        Sd.append(_carry_motion(B, Rs[k], ps[k], rate))
        psi.append(_carry_motion(B, Rs[k], ps[k], psi_k))
        Fc.append(_carry_force(B, Rs[k], ps[k], f.F))
        A.append(_carry_force(B, Rs[k], ps[k], Ak))
        D.append(_carry_force(B, Rs[k], ps[k], Dk))
    E = None
    if w is not None:            # e_i, in frame 1's axes about its origin as the rest
        fe, ne = tool_wrench(ch, B, trig, w)
        fr, nr = (Rs[-1] @ fe).var(B), (Rs[-1] @ ne).var(B)
        E = []
        for i in range(n):
            om, v = Vec3(S[i][:3]), Vec3(S[i][3:])
            t = (om.cross(pt) + v).var(B)
            E.append((fr.cross(t) + nr.cross(om)).var(B))
    out = [[0.0] * n for _ in range(n)]
    for i in range(n):
        for k in range(n):
            if k <= i:
                x = sub(dot(A[i], Sd[k]), dot(Fc[i], psi[k]))
            else:
                x = dot(S[i], D[k])
            if E is not None:
                x = sub(x, dot(S[k][:3], E[i]))
            out[i][k] = x
    return out


def inverse_dynamics_derivatives(ch, B, q, qd, qdd, w):
    """[d tau / d q, d tau / d qd] flat. d tau / d qd = 2 C(q, qd), C the Christoffel matrix (coriolis.py):
    only C(q, qd) qd depends on qd, and Gamma_ijk = Gamma_ikj gives d (C qd)_i / d qd_m = C_im + sum_j
    Gamma_ijm qd_j = 2 C_im."""
    C = coriolis_matrix(ch, B, JointTrig(ch, B, q), qd)
    return [_flat(dtau_dq(ch, B, q, qd, qdd, w)), [mul(2.0, c) for row in C for c in row]]


def forward_dynamics_derivatives(ch, B, q, qd, tau, w):
    """[M^-1, d tau / d q, C] flat at qdd = FD(q, qd, tau, w): the output d qdd / d tau and the two
    blocks that FD_PRODUCTS multiply by it in loops, d qdd / d q = -M^-1 d tau / d q and
    d qdd / d qd = -2 M^-1 C."""
    trig = JointTrig(ch, B, q)
    L, Dinv = ldl(B, mass_matrix(ch, B, trig))
    h = rnea(ch, B, trig, qd=qd, wrench=w)
    qdd = ldl_solve(B, L, Dinv, var_vec(B, vsub(tau, h)))
    return [_flat(ldl_inverse(B, L, Dinv)), _flat(dtau_dq(ch, B, q, qd, qdd, w)),
            _flat(coriolis_matrix(ch, B, trig, qd))]


# (output, scale, left, right): forward_dynamics_derivatives' outputs formed from its blocks (ir.Product)
FD_PRODUCTS = (("dqdd_dq", -1.0, "dqdd_dtau", "dtau_dq"), ("dqdd_dqd", -2.0, "dqdd_dtau", "C"))


def _flat(rows) -> list:
    return [x for row in rows for x in row]

"""Derivatives of the dynamics by forward-mode differentiation of the derivation itself.

`Tangents` wraps a back-end so that every scalar of a derivation is a `Dual`: its value on the
back-end and its partial derivatives with respect to chosen inputs, {direction: value} with the
exact zeros left out (a joint's angle reaches only the links beyond it, so most entries never exist).
The derivation code is the one the value uses (rnea of dynamics.py, with its levels), run once; each
operation forms its value and, by the chain rule, the partials of its operands (Griewank & Walther,
"Evaluating Derivatives", 2nd ed., 2008, ch. 3, the tangent mode). The back-end then sees ordinary
expressions, and its CSE and the IR optimisation (rdm.ir) apply to them as to every kernel, so one
code path serves casadi, sympy and the numeric reference.

inverse_dynamics_derivatives: d tau / d q of InvDyn (5.2.12-5.2.14) by the tangents of q, d tau / d qd
= 2 C(q, qd), d tau / d qdd being M (mass_matrix). forward_dynamics_derivatives: at qdd = FD(q, qd,
tau, F) (5.2.12 solved for qdd), d qdd / d x = -M^-1 d tau / d x for x = q, qd (differentiating
tau(q, qd, qdd(q, qd, tau)) = tau) and d qdd / d tau = M^-1 = L^-T D^-1 L^-1 from the one LDL^T
factorisation of M (5.2.6-5.2.7). The straight-line code forms M^-1, d tau / d q and C; the two
products by M^-1 (FD_PRODUCTS) are printed as loops (ir.Product): straight-line they were 21 LDL^T
solves, 1344 of the kernel's operations; as loops the C compiler vectorises them, and the kernel's
time on REDIESTRO went from 2557 ns to 1440-1740 ns (one harness, one machine, several runs).

Choice, by op counts on REDIESTRO (casadi, after the IR optimisation): tangents of q and qd through
Newton-Euler 8451 operations, casadi's own differentiation of the same graph 8400 (ca.jacobian,
forward) and 8436 (reverse, a gradient per row); with d tau / d qd = 2 C instead of the qd tangents 7125
(planar3 and stanford: 234 and 1721, their tangents alone 153 and 1671), and 6905 since the tool
wrench enters with its closed-form tangents (dtau_dq). The pair form of Carpentier & Mansard
("Analytical derivatives of rigid body dynamics algorithms", RSS 2018) was written and measured (commit
cd9c749, reverted): in the Coriolis matrix's frame-1 vectors, d tau_i / d q_k = A_i . S-dot_k -
I^C_i S_i . psi_k for k <= i and S_i . D_k for k > i, per-joint spatial vectors from Newton-Euler and
the composites. It took fewer operations on REDIESTRO (6057 and 9087) but no less time (1070-1210 ns
both, alternating in one harness: 12 % fewer operations made 3.5 % fewer instructions, 7068 against
7326, of which about 4000 in both have a memory operand, mostly stack spills), and more of both on
Stanford (2364 operations, 363-416 ns against 208-282 ns) and planar3 (285 against 234). Its
pairs as loops (a triangular ir.Product) were slower still: gcc scalarised loops over local blocks, and
kept as loops in a function of their own they took 2128 ns (the blocks are stored element by element
just before the loops read them as vectors, which store forwarding cannot serve: the likely cause).
Nor did splitting a kernel help: d tau / d q and C as two kernels took 705 and 349 ns called apart,
but 1221 ns (7039 operations) against 1196 as two non-inlined parts of one call, which suggests that
the machine code run per call (58 KB for the inverse kernel, beyond the 32 KiB instruction cache)
rather than the operations or the registers sets the time.
"""
from __future__ import annotations

from .algebra import Z, Vec3, add, mul, neg, var_vec, vsub
from .coriolis import coriolis_matrix
from .dynamics import ldl, ldl_inverse, ldl_solve, mass_matrix, rnea, tool_wrench
from .kinematics import JointTrig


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


def dtau_dq(ch, B, q, qd, qdd, w) -> list:
    """d tau / d q of InvDyn at (q, qd, qdd, w), n x n rows, by the tangents of q. The tool wrench,
    fixed in world axes, enters in frame {n} with its tangents given: turning joint j turns it by -z_j
    there, d f^(n) / d q_j = f^(n) x z_j^(n) (likewise n^(n)), z_j^(n) joint j's axis carried down to
    frame {n}, so the chain of rotations is not differentiated link by link."""
    T = Tangents(B)
    trig = JointTrig(ch, B, q)
    fe, ne = tool_wrench(ch, B, trig, w)
    axes = {}
    for j in range(ch.n):
        if ch.joints[j].revolute:
            z = Z
            for i in range(j + 1, ch.n):
                z = trig.pose(ch, i).to_child(z).var(B)
            axes[j] = z
    turned = []
    for v in (fe, ne):
        d = {j: v.cross(z) for j, z in axes.items()}
        turned.append(Vec3([Dual(v[c], {j: t[c] for j, t in d.items()}) for c in range(3)]))
    tau = rnea(ch, T, JointTrig(ch, T, T.seed(q, 0)), qd=T.const(qd), qdd=T.const(qdd), wrench_n=turned)
    return partials(tau, range(ch.n))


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

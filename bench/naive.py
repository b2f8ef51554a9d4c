"""The naive baseline: what a user would write in an afternoon with CasADi.

Textbook algorithms in CasADi SX with the robot's numbers as constants: Craig's Newton-Euler (link
data about the centre of mass, full 3x3 rotations R = R_placement Rz(q) built as matrices), a
Featherstone CRBA with 6x6 spatial transforms and inertias, gravity and C q-dot as the same RNEA with
zero arguments, forward kinematics as 4x4 homogeneous products, the Jacobian column by column,
J-dot q-dot by CasADi's forward AD (`jtimes`), forward dynamics with `casadi.solve`. Each function is
passed through `casadi.cse`, generated with casadi's own CodeGenerator and compiled with the same
flags as rdm's kernels. Arguments and row-major output layout equal rdm's (rdm/derive/functions.py),
so the same harness calls both. The geometry comes from `bench.pinmodel.bodies` (joint placements),
snapped so that cos/sin of right angles are exact zeros and ones (CasADi then drops those terms).
"""
from __future__ import annotations

from pathlib import Path

import casadi as ca
import numpy as np

from . import pinmodel

FUNCTIONS = ("forward_kinematics", "jacobian", "jacobian_dot_qd", "pose_jacobian_jdot", "mass_matrix",
             "coriolis", "gravity", "bias_forces", "inverse_dynamics", "forward_dynamics", "rr_products")
# op-count only: M as n inverse-dynamics columns (unit qdd, no velocity, no gravity), and M by a
# Featherstone CRBA with 6x6 spatial matrices
EXTRA = ("mass_matrix_id_columns", "mass_matrix_spatial")


def _snap(a):
    a = np.array(a, float)
    for v in (0.0, 1.0, -1.0):
        a[np.abs(a - v) < 1e-15] = v
    return a


def _skew(v):
    return ca.vertcat(ca.horzcat(0, -v[2], v[1]), ca.horzcat(v[2], 0, -v[0]), ca.horzcat(-v[1], v[0], 0))


def _rz(q):
    c, s = ca.cos(q), ca.sin(q)
    return ca.vertcat(ca.horzcat(c, -s, 0), ca.horzcat(s, c, 0), ca.horzcat(0, 0, 1))


def _rowmajor(X):
    return ca.vec(X.T)


class Naive:
    def __init__(self, model):
        bs, (Rt, pt), g = pinmodel.bodies(model)
        self.n = len(bs)
        self.name = model.name
        self.rev = [b[0] == "R" for b in bs]
        self.Rpl = [ca.DM(_snap(b[1])) for b in bs]
        self.ppl = [ca.DM(_snap(b[2])) for b in bs]
        self.mass = [float(b[3]) for b in bs]
        self.com = [ca.DM(_snap(b[4])) for b in bs]
        self.Icom = [ca.DM(_snap(b[5])) for b in bs]
        self.arm = [float(b[6]) for b in bs]
        self.Rt, self.pt = ca.DM(_snap(Rt)), ca.DM(_snap(pt))
        self.g = ca.DM(np.array(g, float))

    # --- joint transforms --------------------------------------------------------------------
    def joint(self, i, qi):
        """(R, p): orientation and origin of joint frame i in frame i-1, after the joint motion."""
        if self.rev[i]:
            return ca.mtimes(self.Rpl[i], _rz(qi)), ca.SX(self.ppl[i])
        return ca.SX(self.Rpl[i]), self.ppl[i] + ca.mtimes(self.Rpl[i], ca.vertcat(0, 0, qi))

    # --- Craig's RNEA --------------------------------------------------------------------------
    def rnea(self, q, qd=None, qdd=None, gravity=True, wrench=None, armature=True):
        n = self.n
        z = ca.DM([0, 0, 1])
        w = ca.SX.zeros(3)
        wd = ca.SX.zeros(3)
        vd = -self.g if gravity else ca.SX.zeros(3)
        Rs, ps, F, N = [], [], [], []
        fe = wrench[0:3] if wrench is not None else None
        ne = wrench[3:6] if wrench is not None else None
        for i in range(n):
            R, p = self.joint(i, q[i])
            Rs.append(R)
            ps.append(p)
            RT = R.T
            if wrench is not None:          # the tool wrench, base axes -> frame i
                fe, ne = ca.mtimes(RT, fe), ca.mtimes(RT, ne)
            dq = qd[i] if qd is not None else 0
            ddq = qdd[i] if qdd is not None else 0
            vd = ca.mtimes(RT, ca.cross(wd, p) + ca.cross(w, ca.cross(w, p)) + vd)
            if self.rev[i]:
                w_new = ca.mtimes(RT, w) + dq * z
                wd = ca.mtimes(RT, wd) + ca.cross(ca.mtimes(RT, w), dq * z) + ddq * z
                w = w_new
            else:
                w = ca.mtimes(RT, w)
                wd = ca.mtimes(RT, wd)
                vd = vd + 2 * ca.cross(w, dq * z) + ddq * z
            c, I, m = self.com[i], self.Icom[i], self.mass[i]
            vcd = ca.cross(wd, c) + ca.cross(w, ca.cross(w, c)) + vd
            F.append(m * vcd)
            N.append(ca.mtimes(I, wd) + ca.cross(w, ca.mtimes(I, w)))
        if wrench is not None:
            ne = ne + ca.cross(self.pt, fe)
        else:
            fe = ne = ca.SX.zeros(3)
        f, nn = fe, ne
        tau = [None] * n
        for i in range(n - 1, -1, -1):
            if i < n - 1:
                Rf = ca.mtimes(Rs[i + 1], f)
                nn = N[i] + ca.mtimes(Rs[i + 1], nn) + ca.cross(self.com[i], F[i]) + ca.cross(ps[i + 1], Rf)
                f = F[i] + Rf
            else:
                nn = N[i] + nn + ca.cross(self.com[i], F[i])
                f = F[i] + f
            tau[i] = nn[2] if self.rev[i] else f[2]
            if armature and qdd is not None:
                tau[i] = tau[i] + self.arm[i] * qdd[i]
        return ca.vertcat(*tau)

    # --- composite-rigid-body algorithm, 3-vector form -----------------------------------------
    def crba(self, q):
        """Composite mass, first moment h = m c and inertia J about each joint frame origin,
        accumulated down the chain with full rotations, then each column (unit qdd_j) propagated
        to the base as a force/moment pair."""
        n = self.n
        Rs, ps = zip(*[self.joint(i, q[i]) for i in range(n)])
        Mc = list(self.mass)
        h = [self.mass[i] * self.com[i] for i in range(n)]
        J = [self.Icom[i] + self.mass[i] * (ca.dot(self.com[i], self.com[i]) * ca.DM.eye(3)
                                            - ca.mtimes(self.com[i], self.com[i].T)) for i in range(n)]
        h = [ca.SX(x) for x in h]
        J = [ca.SX(x) for x in J]
        for i in range(n - 1, 0, -1):
            R, p = Rs[i], ps[i]
            hR = ca.mtimes(R, h[i])
            P, H = _skew(p), _skew(hR)
            J[i - 1] = J[i - 1] + ca.mtimes([R, J[i], R.T]) - ca.mtimes(P, H) - ca.mtimes(H, P) \
                - Mc[i] * ca.mtimes(P, P)
            h[i - 1] = h[i - 1] + hR + Mc[i] * p
            Mc[i - 1] = Mc[i - 1] + Mc[i]
        z = ca.DM([0, 0, 1])
        H = [[None] * n for _ in range(n)]
        for j in range(n):
            if self.rev[j]:
                f, nn = ca.cross(z, h[j]), ca.mtimes(J[j], z)
            else:
                f, nn = Mc[j] * z, ca.cross(h[j], z)
            H[j][j] = (nn[2] if self.rev[j] else f[2]) + self.arm[j]
            for i in range(j, 0, -1):
                Rf = ca.mtimes(Rs[i], f)
                nn = ca.mtimes(Rs[i], nn) + ca.cross(ps[i], Rf)
                f = Rf
                H[i - 1][j] = H[j][i - 1] = nn[2] if self.rev[i - 1] else f[2]
        return ca.vertcat(*[ca.horzcat(*row) for row in H])

    # --- Featherstone's CRBA with 6x6 spatial algebra ------------------------------------------
    def crba_spatial(self, q):
        n = self.n
        Xs, Ic = [], []
        for i in range(n):
            R, p = self.joint(i, q[i])
            E = R.T
            Xs.append(ca.vertcat(ca.horzcat(E, ca.SX(3, 3)), ca.horzcat(-ca.mtimes(E, _skew(p)), E)))
            cx = _skew(self.com[i])
            m = self.mass[i]
            Ic.append(ca.SX(ca.vertcat(ca.horzcat(self.Icom[i] + m * ca.mtimes(cx, cx.T), m * cx),
                                       ca.horzcat(m * cx.T, m * ca.DM.eye(3)))))
        S = [ca.DM([0, 0, 1, 0, 0, 0]) if r else ca.DM([0, 0, 0, 0, 0, 1]) for r in self.rev]
        for i in range(n - 1, 0, -1):
            Ic[i - 1] = Ic[i - 1] + ca.mtimes([Xs[i].T, Ic[i], Xs[i]])
        H = [[None] * n for _ in range(n)]
        for i in range(n):
            Fv = ca.mtimes(Ic[i], S[i])
            H[i][i] = ca.mtimes(S[i].T, Fv) + self.arm[i]
            j = i
            while j > 0:
                Fv = ca.mtimes(Xs[j].T, Fv)
                j -= 1
                H[i][j] = H[j][i] = ca.mtimes(S[j].T, Fv)
        return ca.vertcat(*[ca.horzcat(*row) for row in H])

    def mass_by_columns(self, q):
        cols = []
        for j in range(self.n):
            e = ca.DM.zeros(self.n)
            e[j] = 1
            cols.append(self.rnea(q, None, e, gravity=False))
        return ca.horzcat(*cols)

    # --- kinematics ----------------------------------------------------------------------------
    def frames(self, q):
        T = ca.SX.eye(4)
        Ts = []
        for i in range(self.n):
            R, p = self.joint(i, q[i])
            A = ca.vertcat(ca.horzcat(R, p), ca.DM([[0, 0, 0, 1]]))
            T = ca.mtimes(T, A)
            Ts.append(T)
        Tt = ca.mtimes(T, ca.DM(np.block([[np.array(self.Rt), np.array(self.pt)], [np.zeros((1, 3)), 1]])))
        return Ts, Tt

    def jacobian(self, q):
        Ts, Tt = self.frames(q)
        pt = Tt[0:3, 3]
        cols = []
        for i, T in enumerate(Ts):
            z, o = T[0:3, 2], T[0:3, 3]
            cols.append(ca.vertcat(ca.cross(z, pt - o), z) if self.rev[i] else ca.vertcat(z, ca.SX.zeros(3)))
        return ca.horzcat(*cols), Tt

    # --- the functions, with rdm's signatures -----------------------------------------------------
    def expressions(self, name):
        """(inputs [(name, SX)], outputs [(name, SX column)]) of one function."""
        n = self.n
        q, qd, qdd, tau = (ca.SX.sym(s, n) for s in ("q", "qd", "qdd", "tau"))
        wr = ca.SX.sym("wrench", 6)
        if name == "inverse_dynamics":
            return [("q", q), ("qd", qd), ("qdd", qdd), ("wrench", wr)], [("tau", self.rnea(q, qd, qdd, True, wr))]
        if name == "bias_forces":
            return [("q", q), ("qd", qd), ("wrench", wr)], [("h", self.rnea(q, qd, None, True, wr))]
        if name == "coriolis":
            return [("q", q), ("qd", qd)], [("c", self.rnea(q, qd, None, False))]
        if name == "gravity":
            return [("q", q)], [("g", self.rnea(q, None, None, True))]
        if name == "mass_matrix":
            return [("q", q)], [("M", _rowmajor(self.crba(q)))]
        if name == "mass_matrix_spatial":
            return [("q", q)], [("M", _rowmajor(self.crba_spatial(q)))]
        if name == "mass_matrix_id_columns":
            M = self.mass_by_columns(q)
            return [("q", q)], [("M", _rowmajor(M))]
        if name == "forward_dynamics":
            M = self.crba(q)
            h = self.rnea(q, qd, None, True, wr)
            return [("q", q), ("qd", qd), ("tau", tau), ("wrench", wr)], [("qdd", ca.solve(M, tau - h))]
        if name == "forward_kinematics":
            _, Tt = self.frames(q)
            return [("q", q)], [("p", Tt[0:3, 3]), ("R", _rowmajor(Tt[0:3, 0:3]))]
        if name == "jacobian":
            J, _ = self.jacobian(q)
            return [("q", q)], [("J", _rowmajor(J))]
        if name == "jacobian_dot_qd":
            J, _ = self.jacobian(q)
            return [("q", q), ("qd", qd)], [("a", ca.jtimes(ca.mtimes(J, qd), q, qd))]
        if name == "pose_jacobian_jdot":
            J, Tt = self.jacobian(q)
            a = ca.jtimes(ca.mtimes(J, qd), q, qd)
            return [("q", q), ("qd", qd)], [("p", Tt[0:3, 3]), ("R", _rowmajor(Tt[0:3, 0:3])),
                                            ("J", _rowmajor(J)), ("a", a)]
        if name == "rr_products":
            wp, wo, xp, xo = (ca.SX.sym(s, 3) for s in ("w_p", "w_o", "x_p", "x_o"))
            J, _ = self.jacobian(q)
            Jp, Jo = J[0:3, :], J[3:6, :]
            A = ca.mtimes([Jp.T, ca.diag(wp), Jp]) + ca.mtimes([Jo.T, ca.diag(wo), Jo])
            b = ca.mtimes(Jp.T, wp * xp) + ca.mtimes(Jo.T, wo * xo)
            return [("q", q), ("w_p", wp), ("w_o", wo), ("x_p", xp), ("x_o", xo)], [("A", _rowmajor(A)), ("b", b)]
        raise KeyError(name)

    def function(self, name) -> ca.Function:
        ins, outs = self.expressions(name)
        exprs = ca.cse([ca.densify(e) for _, e in outs])
        return ca.Function(f"nv_{self.name}_{name}", [e for _, e in ins], exprs,
                           [nm for nm, _ in ins], [nm for nm, _ in outs])


def count_ops(f: ca.Function) -> dict:
    """Operation counts of a CasADi SX function from its instruction list (what its generated C
    executes): add = add + sub + neg, mul = mul + div (x^2, 2x, 1/x count as one mul)."""
    add_ops = {ca.OP_ADD, ca.OP_SUB, ca.OP_NEG}
    mul_ops = {ca.OP_MUL, ca.OP_DIV, ca.OP_SQ, ca.OP_TWICE, ca.OP_INV}
    calls = {ca.OP_SIN: "sin", ca.OP_COS: "cos", ca.OP_SQRT: "sqrt"}
    skip = {ca.OP_CONST, ca.OP_INPUT, ca.OP_OUTPUT, ca.OP_ASSIGN, ca.OP_PARAMETER}
    add = mul = other = 0
    c: dict = {}
    for k in range(f.n_instructions()):
        op = f.instruction_id(k)
        if op in add_ops:
            add += 1
        elif op in mul_ops:
            mul += 1
        elif op in calls:
            c[calls[op]] = c.get(calls[op], 0) + 1
        elif op not in skip:
            other += 1
    return {"add": add, "mul": mul, "total": add + mul, "calls": c, "other": other}


def generate(model, outdir: Path, functions=FUNCTIONS, extra=EXTRA) -> dict:
    """Build the naive functions, count their operations, write naive_<robot>.c (casadi CodeGenerator)
    and naive_<robot>_wrap.c (rdm-style signatures `naive_<robot>_<name>(in..., out...)`).
    Returns {"c": [paths], "functions": {name: {"ops", "inputs", "outputs", "seconds"}}, "casadi": f}."""
    import time
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    nv = Naive(model)
    robot = model.name
    info, funcs = {}, {}
    for name in tuple(functions) + tuple(extra):
        t = time.perf_counter()
        f = nv.function(name)
        info[name] = {"ops": count_ops(f), "seconds": round(time.perf_counter() - t, 4),
                      "inputs": [[f.name_in(i), f.nnz_in(i)] for i in range(f.n_in())],
                      "outputs": [[f.name_out(i), f.nnz_out(i)] for i in range(f.n_out())],
                      "timed": name in functions}
        funcs[name] = f
    cname = f"naive_{robot}_cg"
    cg = ca.CodeGenerator(f"{cname}.c", {"with_header": False, "verbose": False})
    for name in functions:
        cg.add(funcs[name])
    cg.generate(str(outdir) + "/")
    wrap = [f"/* rdm-style wrappers of the casadi-generated naive functions of {robot}. */",
            "typedef double casadi_real;", "typedef long long int casadi_int;"]
    for name in functions:
        f = funcs[name]
        sym = f.name()
        wrap.append(f"int {sym}(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);")
        params = [f"const double *{f.name_in(i)}" for i in range(f.n_in())] + \
                 [f"double *{f.name_out(i)}" for i in range(f.n_out())]
        wrap.append(f"static casadi_int iw_{name}[{max(1, f.sz_iw())}];")
        wrap.append(f"static casadi_real w_{name}[{max(1, f.sz_w())}];")
        wrap.append(f"void naive_{robot}_{name}({', '.join(params)})\n{{")
        args = ", ".join([f.name_in(i) for i in range(f.n_in())] + ["0"] * (f.sz_arg() - f.n_in()))
        ress = ", ".join([f.name_out(i) for i in range(f.n_out())] + ["0"] * (f.sz_res() - f.n_out()))
        wrap.append(f"    const casadi_real *arg[{f.sz_arg()}] = {{{args}}};")
        wrap.append(f"    casadi_real *res[{f.sz_res()}] = {{{ress}}};")
        wrap.append(f"    {sym}(arg, res, iw_{name}, w_{name}, 0);\n}}")
    wp = outdir / f"naive_{robot}_wrap.c"
    wp.write_text("\n".join(wrap) + "\n")
    return {"c": [outdir / f"{cname}.c", wp], "functions": info, "casadi": funcs}


def check_against(robot, funcs: dict, seed: int = 7, trials: int = 3) -> dict:
    """Largest relative difference between each naive function (evaluated by CasADi) and rdm's
    compiled kernel of the same name, over random inputs; {name: rel_err}."""
    rng = np.random.default_rng(seed)
    errs = {}
    for name, f in funcs.items():
        target = "mass_matrix" if name.startswith("mass_matrix") else name
        worst = 0.0
        for _ in range(trials):
            args = [rng.uniform(-1.0, 1.0, f.nnz_in(i)) for i in range(f.n_in())]
            got = f(*args)
            got = [np.array(got).ravel()] if f.n_out() == 1 else [np.array(g).ravel() for g in got]
            want = getattr(robot, target)(*args)
            want = [np.ravel(want)] if f.n_out() == 1 else [np.ravel(w) for w in want]
            for g, w in zip(got, want):
                worst = max(worst, float(np.max(np.abs(g - w)) / max(1.0, float(np.max(np.abs(w))))))
        errs[name] = worst
    return errs

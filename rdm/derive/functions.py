"""The generated API: every function's inputs, outputs and derivation. Names are the Python methods
and the C symbols `<robot>_<name>`; the docs go into the C header."""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Callable

from .. import ir
from .algebra import add, mul, var_vec, vsub
from .chain import Chain
from .coriolis import coriolis_matrix
from .derivatives import FD_PRODUCTS, Tangents, forward_dynamics_derivatives, inverse_dynamics_derivatives, partials
from .dynamics import cholesky_solve, gravity, inverse_dynamics, mass_matrix, rnea
from .kinematics import JointTrig, frames, jacobian_columns, link_frames, link_motion
from .levels import steps
from .orientation import angle_axis_rates
from .regressor import base_parameters, regressor


@dataclass(frozen=True)
class Port:
    """One argument of a generated function: the C function takes it as a flat row-major array of
    `size` doubles, the Python method as an array of `shape`."""
    name: str
    shape: tuple
    doc: str

    @property
    def size(self) -> int:
        return math.prod(self.shape)


@dataclass(frozen=True)
class Spec:
    name: str
    thesis: str                 # the thesis' name / equations, for the docs
    inputs: Callable            # n -> [Port]
    outputs: Callable           # n -> [Port]
    derive: Callable            # (chain, B, *input_lists) -> [flat output lists, one per output Port]
    doc: str
    parameters: Callable | None = None   # chain -> its BaseParameters, for outputs that take (n, p)
    # the C computes a 2-D output column by column and stores each element where it is formed
    # (ir.schedule): for outputs of thousands of elements (the regressor)
    stream_outputs: bool = False
    # outputs formed after the straight-line code as products of blocks (ir.Product), (output, scale, left,
    # right): `derive` returns the other outputs, then the blocks `scratch` (n -> [Port]) names, in order
    products: tuple = ()
    scratch: Callable | None = None

    @property
    def per_parameter(self) -> bool:
        return self.parameters is not None

    def out_ports(self, n: int, p: int | None = None) -> list:
        return self.outputs(n, p) if self.per_parameter else self.outputs(n)


def _vec(name, size, doc):
    return Port(name, (size,), doc)


def _q(n):
    return _vec("q", n, "joint positions [rad | m]")


def _qd(n):
    return _vec("qd", n, "joint velocities")


def _wrench():
    return _vec("wrench", 6, "F = [f; n] exerted by the robot on the environment at the tool point, world axes (frame {0}'s "
                "unless the robot is mounted)")


def _flat(rows):
    return [x for r in rows for x in r]


def _jac_rows(Jv, Jw):
    n = len(Jv)
    return [[Jv[j][r] for j in range(n)] for r in range(3)] + [[Jw[j][r] for j in range(n)] for r in range(3)]


def _pose(ch, B, q):
    trig = JointTrig(ch, B, q)
    Rs, ps, Rt, pt = frames(ch, B, trig)
    return trig, Rs, ps, Rt, pt


def d_fk(ch, B, q):
    _, _, _, Rt, pt = _pose(ch, B, q)
    return [pt, _flat(Rt)]


def _jacobian(ch, B, q):
    """(trig, Rs, Rt, pt, Jv, Jw): the frames, the tool pose and the Jacobian columns."""
    trig, Rs, ps, Rt, pt = _pose(ch, B, q)
    rs, pt = steps(ch).jacobian_lever_arms(ch, B, trig, Rs, ps, pt)
    return (trig, Rs, Rt, pt) + jacobian_columns(ch, Rs, rs)


def d_jacobian(ch, B, q):
    return [_flat(_jac_rows(*_jacobian(ch, B, q)[4:]))]


def d_jdot(ch, B, q, qd):
    trig, Rs, _, _, Jv, Jw = _jacobian(ch, B, q)
    return [steps(ch).jacobian_dot_qd(ch, B, trig, Rs, Jv, Jw, qd)]


def d_pose_jac_jdot(ch, B, q, qd):
    trig, Rs, Rt, pt, Jv, Jw = _jacobian(ch, B, q)
    return [pt, _flat(Rt), _flat(_jac_rows(Jv, Jw)), steps(ch).jacobian_dot_qd(ch, B, trig, Rs, Jv, Jw, qd)]


def d_tool_acc_derivs(ch, B, q, qd, qdd):
    """[d xdd / d q, d xdd / d qd] of the tool acceleration xdd = J(q) qdd + J-dot q-dot (5.2.8, 5.2.11)
    by the tangents of q (directions 0..n-1) and qd (n..2n-1) through the derivation of both."""
    n = ch.n
    T = Tangents(B)
    trig, Rs, _, _, Jv, Jw = _jacobian(ch, T, T.seed(q, 0))
    jdqd = steps(ch).jacobian_dot_qd(ch, T, trig, Rs, Jv, Jw, T.seed(qd, n))
    xdd = [add(a, *[mul(J, x) for J, x in zip(row, qdd)]) for row, a in zip(_jac_rows(Jv, Jw), jdqd)]
    return [_flat(partials(xdd, range(n))), _flat(partials(xdd, range(n, 2 * n)))]


def _link_frames(ch, B, q):
    _, Rs, ps, Rt, pt = _pose(ch, B, q)
    return (Rs, ps, pt) + tuple(link_frames(ch, B, Rs, ps, Rt, pt))


def d_link_frames(ch, B, q):
    _, _, _, R, o, _ = _link_frames(ch, B, q)
    return [_flat(o), _flat(_flat(r) for r in R)]


def d_link_kinematics(ch, B, q, qd):
    Rs, ps, pt, R, o, offsets = _link_frames(ch, B, q)
    motion = link_motion(ch, B, Rs, ps, pt, offsets, qd)
    w, wd, v, a = ([m[k] for m in motion] for k in range(4))
    return [_flat(o), _flat(_flat(r) for r in R), _flat(w), _flat(v), _flat(wd), _flat(a)]


def d_mass(ch, B, q):
    return [_flat(mass_matrix(ch, B, JointTrig(ch, B, q)))]


def d_coriolis_matrix(ch, B, q, qd):
    return [_flat(coriolis_matrix(ch, B, JointTrig(ch, B, q), qd))]


def d_coriolis(ch, B, q, qd):
    return [rnea(ch, B, JointTrig(ch, B, q), qd=qd, gravity=False)]


def d_gravity(ch, B, q):
    return [gravity(ch, B, JointTrig(ch, B, q))]


def d_bias(ch, B, q, qd, w):
    return [rnea(ch, B, JointTrig(ch, B, q), qd=qd, wrench=w)]


def d_invdyn(ch, B, q, qd, qdd, w):
    return [inverse_dynamics(ch, B, q, qd, qdd, w)]


def d_fwddyn(ch, B, q, qd, tau, w):
    trig = JointTrig(ch, B, q)
    M = mass_matrix(ch, B, trig)
    h = rnea(ch, B, trig, qd=qd, wrench=w)
    rhs = var_vec(B, vsub(tau, h))
    return [cholesky_solve(B, M, rhs)]


def _regressor_spec(friction: bool) -> Spec:
    """The regressor, over theta or (`friction`) theta and the 2n friction parameters FV, FC."""
    over = "the base inertial parameters theta" + (" and the friction parameters FV, FC" if friction else "")
    return Spec("regressor", "Slotine-Li regressor, 4.3.4",
                lambda n: [_q(n), _qd(n), _vec("qd_r", n, "reference joint velocities"),
                           _vec("qdd_r", n, "reference joint accelerations")],
                lambda n, p: [Port("Y", (n, p), f"n x p regressor over {over}, row-major")],
                lambda ch, B, *xs: [_flat(regressor(ch, B, *xs, friction=friction))],
                "Slotine-Li regressor: Y theta = M(q) qdd_r + C(q, qd) qd_r + G(q)"
                + (" + diag(FV) qd + diag(FC) sgn(qd)" if friction else "")
                + f", C the Christoffel matrix, M with the rotor armature, over {over} (manifest base_parameters).",
                parameters=lambda ch: base_parameters(ch, friction), stream_outputs=True)


def d_aa(ch, B, K, Kd, Kdd):
    w, wd = angle_axis_rates(B, K, Kd, Kdd)
    return [w, wd]


def d_rr(ch, B, q, wp, wo, xp, xo):
    Jv, Jw = _jacobian(ch, B, q)[4:]
    n = ch.n
    Jv_w = [var_vec(B, [mul(wp[r], Jv[j][r]) for r in range(3)]) for j in range(n)]
    Jw_w = [var_vec(B, [mul(wo[r], Jw[j][r]) for r in range(3)]) for j in range(n)]
    A = [[0.0] * n for _ in range(n)]
    for i in range(n):
        for j in range(i, n):
            A[i][j] = A[j][i] = add(*[mul(Jv_w[i][r], Jv[j][r]) for r in range(3)],
                                    *[mul(Jw_w[i][r], Jw[j][r]) for r in range(3)])
    b = [add(*[mul(Jv_w[i][r], xp[r]) for r in range(3)], *[mul(Jw_w[i][r], xo[r]) for r in range(3)])
         for i in range(n)]
    return [_flat(A), b]


def _frames_port(n, name, doc):
    return Port(name, (n + 1, 3), f"{doc} of the link frames 1..n and the tool frame, base axes")


def _rotations(n):
    return Port("R", (n + 1, 3, 3), "rotations ^0R_i of the link frames 1..n and the tool frame")


SPECS = [
    Spec("forward_kinematics", "RED_PosJacDjac_tool (pose part), 5.2.4",
         lambda n: [_q(n)],
         lambda n: [_vec("p", 3, "tool position, base frame [m]"), Port("R", (3, 3), "tool rotation ^0R_T, row-major")],
         d_fk, "Tool position and rotation in the base frame."),
    Spec("jacobian", "3.3.3, 3.3.5", lambda n: [_q(n)],
         lambda n: [Port("J", (6, n), "6 x n geometric Jacobian, rows [v; w], base axes, row-major")],
         d_jacobian, "Geometric Jacobian of the tool point: linear rows then angular, base axes."),
    Spec("jacobian_dot_qd", "5.2.8-5.2.11", lambda n: [_q(n), _qd(n)],
         lambda n: [_vec("a", 6, "J-dot q-dot = [linear; angular] tool acceleration at qdd = 0, base axes")],
         d_jdot, "J-dot q-dot: the tool acceleration at qdd = 0 (5.2.8), linear then angular."),
    Spec("pose_jacobian_jdot", "RED_PosJacDjac_tool, 5.2.4", lambda n: [_q(n), _qd(n)],
         lambda n: [_vec("p", 3, "tool position [m]"), Port("R", (3, 3), "tool rotation, row-major"),
                    Port("J", (6, n), "6 x n Jacobian, row-major"), _vec("a", 6, "J-dot q-dot")],
         d_pose_jac_jdot, "Pose, Jacobian and J-dot q-dot in one call (what the controller calls each step)."),
    Spec("link_frames", "3.3.1-3.3.2, the primitive frames of 3.3.3", lambda n: [_q(n)],
         lambda n: [_frames_port(n, "o", "origins [m]"), _rotations(n)],
         d_link_frames, "Origin and rotation of the link frames 1..n (those the file gives link data in: its DH "
         "convention) and of the tool frame, base axes."),
    Spec("link_kinematics", "3.3.13-3.3.14, 5.2.9-5.2.10", lambda n: [_q(n), _qd(n)],
         lambda n: [_frames_port(n, "o", "origins [m]"), _rotations(n),
                    _frames_port(n, "w", "angular velocities"), _frames_port(n, "v", "origin velocities"),
                    _frames_port(n, "wd", "angular accelerations at qdd = 0"),
                    _frames_port(n, "a", "origin accelerations at qdd = 0")],
         d_link_kinematics, "Frames 1..n (the file's DH convention) and tool, base axes; a point r of frame i: "
         "p = o_i + R_i r, pdot = v_i + w_i x (p - o_i), "
         "J-dot q-dot = a_i + wd_i x (p - o_i) + w_i x (w_i x (p - o_i))."),
    Spec("mass_matrix", "Inertia matrix, Table A-2", lambda n: [_q(n)],
         lambda n: [Port("M", (n, n), "n x n joint-space inertia matrix incl. rotor armature, row-major")],
         d_mass, "Joint-space inertia matrix by the composite-rigid-body recursion, with rotor armature."),
    Spec("coriolis_matrix", "4.3.14, 4.3.16", lambda n: [_q(n), _qd(n)],
         lambda n: [Port("C", (n, n), "n x n Christoffel-symbol Coriolis matrix, M-dot - 2C skew, row-major")],
         d_coriolis_matrix, "Coriolis matrix from the Christoffel symbols: C_ij = sum_k Gamma_ijk qd_k, "
         "C qd = coriolis, M-dot - 2C skew (O(n^2))."),
    Spec("coriolis", "Coriolis, Table A-2", lambda n: [_q(n), _qd(n)],
         lambda n: [_vec("c", n, "C(q, qd) qd")], d_coriolis, "Coriolis and centrifugal torques C(q, qd) qd."),
    Spec("gravity", "Gravity vector, Table A-2", lambda n: [_q(n)],
         lambda n: [_vec("g", n, "G(q)")], d_gravity, "Gravity torques G(q)."),
    Spec("bias_forces", "Coriolis + gravity + external force, Table A-2", lambda n: [_q(n), _qd(n), _wrench()],
         lambda n: [_vec("h", n, "C qd + G + J^T F")], d_bias, "C(q, qd) qd + G(q) + J^T F."),
    Spec("inverse_dynamics", "InvDyn, 5.2.12-5.2.14", lambda n: [_q(n), _qd(n), _vec("qdd", n, "joint accelerations"),
                                                                 _wrench()],
         lambda n: [_vec("tau", n, "joint torques/forces")], d_invdyn,
         "tau = M(q) qdd + C(q, qd) qd + G(q) + J^T F by Newton-Euler."),
    Spec("forward_dynamics", "5.2.12 solved for qdd", lambda n: [_q(n), _qd(n), _vec("tau", n, "joint torques"),
                                                                _wrench()],
         lambda n: [_vec("qdd", n, "joint accelerations")], d_fwddyn,
         "qdd = M^-1 (tau - C qd - G - J^T F), LDL^T solve of the generated M."),
    Spec("inverse_dynamics_derivatives", "InvDyn, 5.2.12-5.2.14, differentiated",
         lambda n: [_q(n), _qd(n), _vec("qdd", n, "joint accelerations"), _wrench()],
         lambda n: [Port("dtau_dq", (n, n), "n x n d tau / d q, row-major (row i: tau_i)"),
                    Port("dtau_dqd", (n, n), "n x n d tau / d qd, row-major")],
         lambda ch, B, *xs: inverse_dynamics_derivatives(ch, B, *xs),
         "Partial derivatives of inverse_dynamics with respect to q and qd (F held in world axes); "
         "d tau / d qdd is M (mass_matrix). d tau / d q by tangent-mode differentiation of the Newton-Euler "
         "derivation, d tau / d qd = 2 C(q, qd) (the Christoffel matrix)."),
    Spec("forward_dynamics_derivatives", "5.2.12 solved for qdd, differentiated",
         lambda n: [_q(n), _qd(n), _vec("tau", n, "joint torques"), _wrench()],
         lambda n: [Port("dqdd_dq", (n, n), "n x n d qdd / d q, row-major (row i: qdd_i)"),
                    Port("dqdd_dqd", (n, n), "n x n d qdd / d qd, row-major"),
                    Port("dqdd_dtau", (n, n), "n x n d qdd / d tau = M^-1, row-major")],
         lambda ch, B, *xs: forward_dynamics_derivatives(ch, B, *xs),
         "Partial derivatives of forward_dynamics: at qdd = FD(q, qd, tau, F), d qdd / d x = -M^-1 d tau / d x "
         "(x = q, qd; F held in world axes) and d qdd / d tau = M^-1, by one LDL^T of M; d tau / d q by "
         "tangent-mode differentiation of the Newton-Euler derivation, d tau / d qd = 2 C(q, qd), the two "
         "products by M^-1 in loops.",
         products=FD_PRODUCTS,
         scratch=lambda n: [Port("dtau_dq", (n, n), "d tau / d q at qdd = FD"), Port("C", (n, n), "C(q, qd), the Christoffel matrix")]),
    Spec("tool_acceleration_derivatives", "5.2.8-5.2.11, differentiated",
         lambda n: [_q(n), _qd(n), _vec("qdd", n, "joint accelerations")],
         lambda n: [Port("dxdd_dq", (6, n), "6 x n d xdd / d q, row-major (rows [linear; angular])"),
                    Port("dxdd_dqd", (6, n), "6 x n d xdd / d qd, row-major")],
         d_tool_acc_derivs,
         "Partial derivatives of the tool acceleration xdd = J qdd + J-dot q-dot (linear then angular, base "
         "axes) with respect to q and qd, by tangent-mode differentiation of the Jacobian and J-dot q-dot "
         "derivations; d xdd / d qdd is J (jacobian). At qdd = 0: the derivatives of jacobian_dot_qd."),
    _regressor_spec(False),
    Spec("angle_axis_rates", "ddAA2alpha, Appendix C (C.3-C.22)",
         lambda n: [_vec("K", 3, "angle-axis vector k theta"), _vec("Kd", 3, "its first derivative"),
                    _vec("Kdd", 3, "its second derivative")],
         lambda n: [_vec("w", 3, "angular velocity, base axes"), _vec("wd", 3, "angular acceleration, base axes")],
         d_aa, "Angular velocity and acceleration of exp([K]x) from K, K-dot, K-ddot."),
    Spec("rr_products", "RR products, A.2.2.3",
         lambda n: [_q(n), _vec("w_p", 3, "diag(Wp)"), _vec("w_o", 3, "diag(Wo)"),
                    _vec("x_p", 3, "linear task vector"), _vec("x_o", 3, "angular task vector")],
         lambda n: [Port("A", (n, n), "Jp^T Wp Jp + Jo^T Wo Jo, row-major"), _vec("b", n, "Jp^T Wp x_p + Jo^T Wo x_o")],
         d_rr, "Redundancy-resolution products at the Jacobian of q (weights diagonal)."),
]
BY_NAME = {s.name: s for s in SPECS}
REGRESSOR_FRICTION = _regressor_spec(True)     # replaces "regressor" in a build with friction columns


def derive(spec: Spec, ch: Chain, B):
    """Run one derivation on a back-end and return what it lowers to (IR, or values for 'numeric')."""
    ins = spec.inputs(ch.n)
    syms = [B.inputs(p.name, p.size) for p in ins]
    with B.context():
        outs = spec.derive(ch, B, *syms)
    ports = spec.out_ports(ch.n, len(spec.parameters(ch).names) if spec.per_parameter else None)
    formed = {out for out, *_ in spec.products}
    scratch = spec.scratch(ch.n) if spec.scratch else []
    stored = [p for p in ports if p.name not in formed] + scratch
    for p, v in zip(stored, outs, strict=True):
        if len(v) != p.size:
            raise ValueError(f"{spec.name}: {p.name} derived as {len(v)} values, shape {p.shape}")
    fn = B.lower(f"{ch.name}_{spec.name}", [(p.name, s, p.doc) for p, s in zip(ins, syms)],
                 [(p.name, v, p.doc) for p, v in zip(stored, outs)], spec.doc)
    if spec.products:
        shape = {p.name: p.shape for p in ports + scratch}
        blocks = {p.name for p in scratch}
        if any(a in blocks or b not in blocks for _, _, a, b in spec.products):
            raise ValueError(f"{spec.name}: a product's left block must be an output, its right one a scratch block")
        products = tuple(ir.Product(out, a, b, shape[a][0], shape[a][1], shape[b][1], scale)
                         for out, scale, a, b in spec.products)
        if not isinstance(fn, ir.Function):          # the numeric back-end's values
            for p in products:
                fn[p.out] = p.apply(fn)
            return {p.name: fn[p.name] for p in ports}
        fn = replace(fn, outputs=[(p.name, p.size, p.doc) for p in ports],
                     scratch=[(p.name, *p.shape, p.doc) for p in scratch], products=products)
    return ir.schedule(fn, _column_major(stored)) if spec.stream_outputs and isinstance(fn, ir.Function) else fn


def _column_major(ports) -> list:
    """The flat positions of row-major outputs, column by column (a 1-D output as it is)."""
    out, offset = [], 0
    for port in ports:
        rows, cols = port.shape if len(port.shape) == 2 else (port.size, 1)
        out += [offset + i * cols + j for j in range(cols) for i in range(rows)]
        offset += port.size
    return out

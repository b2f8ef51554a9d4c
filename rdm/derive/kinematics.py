"""Kinematics: joint transforms, forward kinematics, geometric Jacobian, J-dot q-dot.

Modified DH (Craig): ^{i-1}T_i = Rx(alpha_{i-1}) Tx(a_{i-1}) Rz(theta_i) Tz(d_i). The twist rotation
Rx is applied separately from the joint rotation Rz, so a constant twist costs nothing when it is 0
or +-90 deg and a few multiplications otherwise.
"""
from __future__ import annotations

import math
from typing import NamedTuple

from .algebra import ZERO3, Mat3, Vec3, add, mul, neg, sub
from .chain import Chain, Joint, snap_exact


class JointTrig:
    """sin/cos of each joint angle, computed once per function."""

    def __init__(self, ch: Chain, B, q):
        self.c, self.s, self.d = [], [], []
        for jt, qi in zip(ch.joints, q):
            if jt.revolute:
                th = add(qi, jt.theta)
                self.c.append(B.var(B.cos(th)))
                self.s.append(B.var(B.sin(th)))
                self.d.append(jt.d)
            else:             # a prismatic joint's angle is the constant offset
                self.c.append(snap_exact(math.cos(jt.theta)))
                self.s.append(snap_exact(math.sin(jt.theta)))
                self.d.append(B.var(add(qi, jt.d)))

    def pose(self, ch: Chain, i: int) -> "JointPose":
        """Joint i of `ch` at these angles."""
        return JointPose(ch.joints[i], self.c[i], self.s[i], self.d[i])


class AxisRotation:
    """The rotation by an angle with cosine c and sine s about coordinate axis `axis` (0 = x: a twist
    Rx(alpha), 2 = z: a joint Rz(theta)), on 3-vectors of scalars with exact 0 and +-1 pruned:
    `R @ v`, `R.T @ v`, and `R.rotate(v, onto=acc)` = acc + R v summed as ((acc + R_k0 v_0) + R_k1 v_1):
    the recursive vector v comes last, so with fused multiply-adds it is two operations deep, not three.
    Both return a `Vec3`."""

    def __init__(self, axis: int, c, s, transposed: bool = False):
        self.axis, self.c, self.s, self.transposed = axis, c, s, transposed

    @property
    def T(self) -> "AxisRotation":
        return AxisRotation(self.axis, self.c, self.s, not self.transposed)

    def __matmul__(self, v):
        return self.rotate(v)

    def rotate(self, v, onto=ZERO3) -> Vec3:
        k = self.axis
        i, j = (k + 1) % 3, (k + 2) % 3          # the rotated plane
        c, s = self.c, self.s
        out = [None] * 3
        out[k] = add(onto[k], v[k])
        if self.transposed:
            out[i] = add(onto[i], add(mul(c, v[i]), mul(s, v[j])))
            out[j] = add(onto[j], sub(mul(c, v[j]), mul(s, v[i])))
        else:
            out[i] = sub(add(onto[i], mul(c, v[i])), mul(s, v[j]))
            out[j] = add(add(onto[j], mul(s, v[i])), mul(c, v[j]))
        return Vec3(out)


class JointPose(NamedTuple):
    """Joint i at the current q: its DH constants and cos, sin theta_i and the offset d_i, which give
    ^{i-1}T_i = Rx(alpha_{i-1}) Tx(a_{i-1}) Rz(theta_i) Tz(d_i) (3.3.1)."""
    joint: Joint
    c: object
    s: object
    d: object

    @property
    def twist(self) -> AxisRotation:
        """Rx(alpha_{i-1}), a constant."""
        return AxisRotation(0, self.joint.ca, self.joint.sa)

    @property
    def turn(self) -> AxisRotation:
        """Rz(theta_i)."""
        return AxisRotation(2, self.c, self.s)

    def to_child(self, v):
        """^iR_{i-1} v = Rz(theta)^T Rx(alpha)^T v."""
        return self.turn.T @ (self.twist.T @ v)

    def to_parent(self, v):
        """^{i-1}R_i v = Rx(alpha) Rz(theta) v."""
        return self.twist @ (self.turn @ v)

    def origin(self) -> Vec3:
        """^{i-1}P_i = [a, -sin(alpha) d, cos(alpha) d]."""
        return Vec3((self.joint.a, neg(mul(self.joint.sa, self.d)), mul(self.joint.ca, self.d)))

    def twisted_offset(self) -> Vec3:
        """Rx(alpha)^T ^{i-1}P_i = [a, 0, d]: the origin in the parent frame turned by the twist."""
        return Vec3((self.joint.a, 0.0, self.d))


def frames(ch: Chain, B, trig: JointTrig):
    """World rotation and origin of every joint frame, and of the tool: (Rs, ps), Rs[i] rows; the
    product of the link transforms (3.3.1-3.3.2, Craig (3.6)) from frame {0}'s mounting (Chain.base_R,
    base_p; the identity unless the robot is mounted).

    R_i = R_{i-1} Rx(alpha) Rz(theta): the twist mixes columns 1,2, the joint mixes columns 0,1.
    """
    R = Mat3(ch.base_R)
    p = Vec3(ch.base_p)
    Rs, ps = [], []
    for i, jt in enumerate(ch.joints):
        x, y, z = R.column(0), R.column(1), R.column(2)
        y_twisted = y * jt.ca + z * jt.sa
        z_twisted = (z * jt.ca - y * jt.sa).var(B)
        # o_i = o_{i-1} + R_{i-1} Rx(alpha) [a, 0, d]: the twisted frame's x and z columns
        p = (p + x * jt.a + z_twisted * trig.d[i]).var(B)
        c, s = trig.c[i], trig.s[i]
        R = Mat3(zip(x * c + y_twisted * s, y_twisted * c - x * s, z_twisted)).var(B)   # by columns
        Rs.append(R)
        ps.append(p)
    pt = (p + R @ Vec3(ch.tool_p)).var(B)
    return Rs, ps, (R @ Mat3(ch.tool_R)).var(B), pt


def lever_arms(ch: Chain, B, trig: JointTrig, Rs):
    """p_t - o_i for every joint (the lever arms of 3.3.3), and the tool position p_t, summed from the
    tool back to the base (plus frame {0}'s mounting position):
    r_n = R_n P_tool, r_{i-1} = r_i + a x_{i-1} + d z_i (the twisted frame's x and z columns, as in
    `frames`). The Jacobian needs only these differences: formed this way they cost no subtraction, and
    the forward chain of origins is not needed at all."""
    r = (Rs[-1] @ Vec3(ch.tool_p)).var(B)
    rs = [None] * ch.n
    for i in range(ch.n - 1, -1, -1):
        rs[i] = r
        x = Rs[i - 1].column(0) if i else Mat3(ch.base_R).column(0)
        r = (r + x * ch.joints[i].a + Rs[i].column(2) * trig.d[i]).var(B)
    return rs, (r + Vec3(ch.base_p)).var(B)


def jacobian_columns(ch: Chain, Rs, rs):
    """Geometric Jacobian of the tool point (3.3.3): linear rows z_i x (p_t - o_i) (revolute) or z_i
    (prismatic), angular rows z_i (revolute) or 0, base axes; rs[i] = p_t - o_i (`lever_arms`).
    Returns (Jv, Jw) as lists of columns."""
    Jv, Jw = [], []
    for jt, R, r in zip(ch.joints, Rs, rs):
        z = R.column(2)
        if jt.revolute:
            Jv.append(z.cross(r))
            Jw.append(z)
        else:
            Jv.append(z)
            Jw.append(ZERO3)
    return Jv, Jw


def u_matrix(B, w, wd):
    """Khalil's U = [wd]x + [w]x[w]x, so that wd x P + w x (w x P) = U P for every P (Khalil & Dombre
    2002, ch. 9)."""
    xx, yy, zz = mul(w[0], w[0]), mul(w[1], w[1]), mul(w[2], w[2])
    xy, xz, yz = mul(w[0], w[1]), mul(w[0], w[2]), mul(w[1], w[2])
    return Mat3([[neg(add(yy, zz)), sub(xy, wd[2]), add(xz, wd[1])],
                 [add(xy, wd[2]), neg(add(xx, zz)), sub(yz, wd[0])],
                 [sub(xz, wd[1]), add(yz, wd[0]), neg(add(xx, yy))]]).var(B)


def forward_motion(ch: Chain, B, trig: JointTrig, steps, qd=None, qdd=None, vd0=None):
    """The forward recursion of 5.2.10 (and of Newton-Euler, Craig (6.45)-(6.47)): yields, joint by
    joint, the angular velocity w, angular acceleration wd and origin acceleration vd of frame i in its
    own axes, and `point_acceleration`, P -> wd x P + w x (w x P) in the form the level `steps` chooses.
    qd/qdd None mean zero; vd0 is the base acceleration (-g or 0)."""
    w, wd = ZERO3, ZERO3
    vd = Vec3(vd0) if vd0 is not None else ZERO3
    point_acceleration = lambda P: ZERO3    # noqa: E731  (the base is at rest)
    for i, jt in enumerate(ch.joints):
        pose = trig.pose(ch, i)
        # transport to O_i: vd + wd x P + w x (w x P)
        vd = pose.to_child(vd + point_acceleration(pose.origin()))
        w_in = pose.to_child(w)
        wd = pose.to_child(wd)
        dq = qd[i] if qd is not None else 0.0
        ddq = qdd[i] if qdd is not None else 0.0
        if jt.revolute:      # w x qd z, qdd z
            wd = Vec3((add(wd[0], mul(w_in[1], dq)), sub(wd[1], mul(w_in[0], dq)), add(wd[2], ddq)))
            w = Vec3((w_in[0], w_in[1], add(w_in[2], dq)))
        else:                # 2 w x qd z, qdd z
            w = w_in
            vd = Vec3((add(vd[0], mul(2.0, mul(w[1], dq))), sub(vd[1], mul(2.0, mul(w[0], dq))), add(vd[2], ddq)))
        w, wd, vd = w.var(B), wd.var(B), vd.var(B)
        point_acceleration = steps.point_acceleration(B, w, wd)
        yield i, w, wd, vd, point_acceleration


def jacobian_dot_qd_recursive(ch: Chain, B, trig: JointTrig, R_n, qd, steps):
    """J-dot q-dot as the thesis computes it (5.2.10-5.2.11): the forward acceleration recursion in
    the joint frames with qdd = 0 and no gravity, then rotated to the base by R_n (level 0-2)."""
    for _, w, wd, vd, _ in forward_motion(ch, B, trig, steps, qd):
        pass
    P = Vec3(ch.tool_p)
    a_lin = (vd + wd.cross(P) + w.cross(w.cross(P))).var(B)
    return [*(R_n @ a_lin), *(R_n @ wd)]


def jacobian_dot_qd(ch: Chain, B, Jv, Jw, qd):
    """J-dot q-dot (5.2.8), base axes, from the Jacobian columns.

    The thesis obtains it from the forward acceleration recursion at qdd = 0 (5.2.10-5.2.11). Written
    with u_k = Jv_k qd_k, w_k = Jw_k qd_k and omega_k = sum_{m<=k} w_m, that recursion collapses (by
    the Jacobi identity) to  a_lin = sum_k (omega_{k-1} + omega_k) x u_k,  a_ang = sum_k omega_{k-1} x w_k,
    for revolute and prismatic joints alike, which needs no further rotations."""
    w = a_lin = a_ang = ZERO3
    for k in range(ch.n):
        u, wk = (Jv[k] * qd[k]).var(B), (Jw[k] * qd[k]).var(B)
        w_next = (w + wk).var(B)
        a_lin = (a_lin + (w + w_next).var(B).cross(u)).var(B)
        a_ang = (a_ang + w.cross(wk)).var(B)
        w = w_next
    return [*a_lin, *a_ang]


def rigid_point(w, wd, v, a, r):
    """Velocity and velocity-product acceleration (at qdd = 0) of the point at r from a frame origin
    moving with (w, wd, v, a), base axes: v + w x r, a + wd x r + w x (w x r)."""
    w_r = w.cross(r)
    return v + w_r, a + wd.cross(r) + w.cross(w_r)


def link_frames(ch: Chain, B, Rs, ps, Rt, pt):
    """The frames {1..n} in which the file gives each link's data, and the tool frame, base axes:
    (Rs, ps) of `frames` (the joint frames), for a standard-DH robot each turned into its own link frame
    by ^{joint}T_{i} = Tx(a_i) Rx(alpha_i) (`Chain.link_offsets`), then (Rt, pt). Returns (Rs, ps, rs)
    with rs[i] = o_i(file) - o_i(joint)."""
    if not ch.link_offsets:
        return [*Rs, Rt], [*ps, pt], [ZERO3] * (ch.n + 1)
    R_out, p_out, r_out = [], [], []
    for R, p, (a, ca, sa) in zip(Rs, ps, ch.link_offsets):
        x, y, z = R.column(0), R.column(1), R.column(2)
        r = x * a
        R_out.append(Mat3(zip(x, y * ca + z * sa, z * ca - y * sa)).var(B))
        p_out.append((p + r).var(B))
        r_out.append(r)
    return R_out + [Rt], p_out + [pt], r_out + [ZERO3]


def link_motion(ch: Chain, B, Rs, ps, pt, offsets, qd):
    """Angular velocity w, origin velocity v and, at qdd = 0, angular acceleration wd and origin
    acceleration a of the frames of `link_frames` (joint frames moved by its `offsets` rs to the file's
    link frames, then the tool), base axes. The forward recursion of 5.2.9-5.2.10 written in the base axes, on the
    origins of `frames`: o_i - o_{i-1} is fixed in link i-1 (`rigid_point`), then joint i adds
    w += z_i qd_i, wd += w_{i-1} x z_i qd_i (revolute) or v += z_i qd_i, a += 2 w_{i-1} x z_i qd_i
    (prismatic). So for any point p of link i, pdot = v_i + w_i x (p - o_i) and J-dot q-dot =
    a_i + wd_i x (p - o_i) + w_i x (w_i x (p - o_i)) (3.3.13-3.3.14 differentiated)."""
    w = wd = v = a = o = ZERO3
    out = []
    for jt, R, p, dq in zip(ch.joints, Rs, ps, qd):
        v, a = rigid_point(w, wd, v, a, (p - o).var(B))
        zq = (R.column(2) * dq).var(B)
        if jt.revolute:
            wd = wd + w.cross(zq)
            w = w + zq
        else:
            v = v + zq
            a = a + w.cross(zq) * 2.0
        w, wd, v, a, o = w.var(B), wd.var(B), v.var(B), a.var(B), p
        out.append((w, wd, v, a))
    moved = [(w, wd, *(x.var(B) for x in rigid_point(w, wd, v, a, r))) for (w, wd, v, a), r in zip(out, offsets)]
    w, wd, v, a = out[-1]
    tool = (w, wd, *(x.var(B) for x in rigid_point(w, wd, v, a, (pt - o).var(B))))
    return moved + [tool]

"""The robot as the derivations see it: a chain of modified-DH joints, link parameters about the
joint frame origins, and the tool transform.

Standard DH is folded into this form here, once: the standard transform
Rz(theta) Tz(d) Tx(a) Rx(alpha) of row i is split after the joint motion, so the constant
Tx(a_i) Rx(alpha_i) moves in front of joint i+1 (it *is* the modified-DH twist/length of the next row)
and the last one into the tool; each link's inertial data is re-expressed in the frame whose z is its
own joint axis. Both conventions therefore share every derivation below.

Mounting (the YAML's `base`): frame {0} sits at (base_R, base_p) in the world. The kinematics start
from that pose, so every pose, Jacobian and link frame is in world axes; the dynamics run in the joint
frames and need only gravity in frame {0} axes (`Chain.gravity` = base_R^T g_world) and the tool wrench,
given in world axes, rotated into frame {0} (dynamics.rnea).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from ..model import RobotModel


@dataclass(frozen=True)
class Joint:
    alpha: float          # twist alpha_{i-1}
    a: float              # length a_{i-1}
    d: float              # offset d_i (constant part for a prismatic joint)
    theta: float          # angle offset theta_i (constant part for a revolute joint)
    revolute: bool
    mass: float
    ms: tuple             # first moment m*c about the frame origin, frame axes (Khalil's MS)
    j: tuple              # 3x3 inertia about the frame origin (Khalil's J)
    armature: float       # rotor inertia at the output shaft (adds to M_ii)
    ca: float             # cos(alpha), sin(alpha), with exact 0/+-1 for right angles
    sa: float


LEVELS = {
    0: "plain: physical link parameters, cross products, rotate-then-offset steps, full tensors, "
       "J-dot q-dot by the acceleration recursion",
    1: "+ base inertial parameters (regrouped)",
    2: "+ steps in the twisted parent frame, symmetric tensor rotations",
    3: "+ Khalil's U matrix, J-dot q-dot from the Jacobian columns, Jacobian lever arms summed from the tool "
       "(default)",
}
DEFAULT_LEVEL = 3


@dataclass(frozen=True)
class Chain:
    name: str
    joints: tuple
    gravity: tuple        # frame {0} axes (the world's gravity turned by base_R^T)
    tool_p: tuple         # tool position in the last joint frame
    tool_R: tuple         # tool rotation in the last joint frame
    level: int = DEFAULT_LEVEL   # optimisation level (LEVELS): what the derivations may exploit
    # standard DH: (a_i, cos alpha_i, sin alpha_i) of Tx(a_i) Rx(alpha_i), which takes joint frame i to
    # the file's link frame {i} (where the YAML gives CoM, inertia, collision primitives); () for modified
    link_offsets: tuple = ()
    base_R: tuple = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))   # frame {0} in the world, rows
    base_p: tuple = (0.0, 0.0, 0.0)

    @property
    def mounted_rotation(self) -> bool:
        return self.base_R != Chain.base_R

    @property
    def n(self) -> int:
        return len(self.joints)


def snap_exact(x: float) -> float:
    """Snap round-off of right-angle trigonometry to the exact value, so zero terms vanish."""
    for v in (0.0, 1.0, -1.0):
        if abs(x - v) < 1e-15:
            return v
    return x


def _rx(alpha):
    c, s = snap_exact(math.cos(alpha)), snap_exact(math.sin(alpha))
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]], float)


def chain(model: RobotModel, level: int = DEFAULT_LEVEL) -> Chain:
    joints, offsets = [], []
    alpha_prev, a_prev = 0.0, 0.0
    for i, l in enumerate(model.links):
        com = np.array(l.com, float)
        inertia = np.array(l.inertia, float)
        if model.convention == "standard":
            # frame {i}(std) = joint frame * Tx(a_i) Rx(alpha_i): move CoM and tensor into the joint frame
            R = _rx(l.alpha)
            com = R @ com + np.array([l.a, 0.0, 0.0])
            inertia = R @ inertia @ R.T
            alpha, a = alpha_prev, a_prev
            alpha_prev, a_prev = l.alpha, l.a
            offsets.append((float(l.a), snap_exact(math.cos(l.alpha)), snap_exact(math.sin(l.alpha))))
        else:
            alpha, a = l.alpha, l.a
        ms = l.mass * com
        j = inertia + l.mass * (com @ com * np.eye(3) - np.outer(com, com))   # parallel axis
        joints.append(Joint(alpha, a, l.d, l.theta, l.revolute, l.mass, tuple(map(float, ms)),
                            tuple(tuple(float(snap_exact(x)) for x in row) for row in j),
                            l.motor.rotor_inertia, snap_exact(math.cos(alpha)), snap_exact(math.sin(alpha))))
    tool_R = np.array(model.tool_rotation, float)
    tool_p = np.array(model.tool_position, float)
    if model.convention == "standard":
        R = _rx(alpha_prev)
        tool_p = np.array([a_prev, 0.0, 0.0]) + R @ tool_p
        tool_R = R @ tool_R
    base_R = np.array(model.base_rotation, float)
    return Chain(model.name, tuple(joints), tuple(float(snap_exact(x)) for x in base_R.T @ np.array(model.gravity)),
                 tuple(map(float, tool_p)), tuple(tuple(float(snap_exact(x)) for x in row) for row in tool_R), level,
                 tuple(offsets), tuple(tuple(float(snap_exact(x)) for x in row) for row in base_R),
                 tuple(map(float, model.base_position)))


def _transport(R, P, mass, ms, J):
    """(M, MS, J) of a body given about a frame, re-expressed about a frame in which that frame has
    rotation R and origin P (linear in the parameters, so it applies to parameter parts too)."""
    s = R @ ms
    Jr = R @ J @ R.T
    Jt = Jr + mass * (P @ P * np.eye(3) - np.outer(P, P)) + 2 * (P @ s) * np.eye(3) - np.outer(P, s) - np.outer(s, P)
    return mass, s + mass * P, Jt


def base_parameters(ch: Chain) -> Chain:
    """Regroup the inertial parameters (Khalil & Kleinfinger's base parameters, found numerically).

    For a revolute joint j > 1 the part of link j that is invariant under its own rotation -- the mass
    M_j, the first moment MZ_j on the axis and the axisymmetric inertia diag(YY_j, YY_j, 0) -- moves
    rigidly with link j-1, so it is transported into link j-1 (leaving M_j = MZ_j = YY_j = 0, XX_j -> XX_j
    - YY_j). For a prismatic joint, link j's rotational inertia moves to link j-1. The dynamics are
    unchanged for every q, qd, qdd; the recursions do less work because the vanished parameters are
    exact zeros. Processed from the tip down, so grouped parameters keep travelling towards the base.
    """
    js = list(ch.joints)
    par = [[jt.mass, np.array(jt.ms, float), np.array(jt.j, float)] for jt in js]
    for j in range(len(js) - 1, 0, -1):
        jt = js[j]
        m, ms, J = par[j]
        R = _rx(jt.alpha)
        if jt.revolute:          # the part is invariant under Rz(q_j): transport with Rx(alpha), P_j
            P = np.array([jt.a, -jt.sa * jt.d, jt.ca * jt.d])
            part = (m, np.array([0.0, 0.0, ms[2]]), np.diag([J[1, 1], J[1, 1], 0.0]))
            par[j] = [0.0, np.array([ms[0], ms[1], 0.0]),
                      np.array([[J[0, 0] - J[1, 1], J[0, 1], J[0, 2]], [J[1, 0], 0.0, J[1, 2]], [J[2, 0], J[2, 1], J[2, 2]]])]
        else:                    # a couple moves with the parent's rotation only
            c, s = snap_exact(math.cos(jt.theta)), snap_exact(math.sin(jt.theta))
            R = R @ np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])
            P = np.zeros(3)
            part = (0.0, np.zeros(3), J)
            par[j] = [m, ms, np.zeros((3, 3))]
        dm, dms, dJ = _transport(R, P, *part)
        par[j - 1][0] += dm
        par[j - 1][1] = par[j - 1][1] + dms
        par[j - 1][2] = par[j - 1][2] + dJ
    new = []
    for jt, (m, ms, J) in zip(js, par):
        J = 0.5 * (J + J.T)
        new.append(Joint(jt.alpha, jt.a, jt.d, jt.theta, jt.revolute, float(m), tuple(float(snap_exact(x)) for x in ms),
                         tuple(tuple(float(snap_exact(x)) for x in row) for row in J), jt.armature, jt.ca, jt.sa))
    return replace(ch, joints=tuple(new))

"""Frames of the hybrid task (5.2.2, Figure 5.2) and the rotations the task planner needs (X-Y-Z fixed
angles, the angle-axis vector of a rotation and back). The loop's rotations (exp, e_o, re-orthonormalisation)
are rt.c's (rt_expso3, rt_orient_err, rt_orthonormalise).

World = robot base {R1}. The constraint frame {C} (fixed, given by the user as a position and a
rotation in {R1}); the tool frame {T} (from the kinematics); the moving frame {Ci} at the origin of
{T} with the orientation of {C}. Positions/forces are resolved in {C}, orientations/torques in {Ci}
(whose axes are those of {C}, so a vector resolved in {Ci} is simply R_C^T times its base form).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rdm.model import rpy_matrix


rpy = rpy_matrix       # X-Y-Z fixed angles (C.1): R = Rz(a) Ry(b) Rx(g), radians


def rpy_angles(R: np.ndarray) -> np.ndarray:
    """Inverse of `rpy` (Craig's X-Y-Z fixed angles), [g, b, a] in radians, b in [-pi/2, pi/2]."""
    b = math.atan2(-R[2, 0], math.hypot(R[0, 0], R[1, 0]))
    if abs(math.cos(b)) < 1e-10:                       # gimbal lock: a = 0 by convention
        return np.array([math.copysign(1, b) * math.atan2(R[0, 1], R[1, 1]), b, 0.0])
    return np.array([math.atan2(R[2, 1], R[2, 2]), b, math.atan2(R[1, 0], R[0, 0])])


def vect(R: np.ndarray) -> np.ndarray:
    """vect(R) = 1/2 [R32 - R23, R13 - R31, R21 - R12] (C.6)."""
    return 0.5 * np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])


def expso3(K) -> np.ndarray:
    """Rotation of the angle-axis vector K = k theta (Rodrigues; the inverse of `logso3`)."""
    th = float(np.linalg.norm(K))
    if th < 1e-12:
        return np.eye(3)
    k = np.asarray(K, dtype=float) / th
    S = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(th) * S + (1 - math.cos(th)) * S @ S


def logso3(R: np.ndarray, near=None) -> np.ndarray:
    """Angle-axis vector K = k theta of R (C.5, C.6), theta in [0, pi]. With `near`, the equivalent
    vector k (theta - 2 pi) is returned instead when it is closer to `near` (keeps paths short)."""
    c = max(-1.0, min(1.0, 0.5 * (np.trace(R) - 1.0)))
    th = math.acos(c)
    if th < 1e-7:
        K = vect(R)
    elif th > math.pi - 1e-6:                           # axis from the symmetric part
        B = 0.5 * (R + R.T) - c * np.eye(3)
        i = int(np.argmax(np.diag(B)))
        k = B[:, i] / np.linalg.norm(B[:, i])           # B = (1 - cos theta) k k^T
        v = vect(R)
        if k @ v < 0:
            k = -k
        K = k * th
    else:
        K = vect(R) * (th / math.sin(th))
    if near is not None and th > 1e-7:
        alt = K * (1.0 - 2.0 * math.pi / th)
        if np.linalg.norm(alt - near) < np.linalg.norm(K - near):
            K = alt
    return K


@dataclass(frozen=True)
class ConstraintFrame:
    """{C} in {R1}: origin p (m) and rotation R (its axes as columns, base coordinates)."""
    p: np.ndarray
    R: np.ndarray

    def position(self, p_base):
        """Tool origin resolved in {C}."""
        return self.R.T @ (np.asarray(p_base) - self.p)

    def vector(self, v_base):
        """A free vector (velocity, force, angular velocity, torque) resolved in {C} / {Ci}."""
        return self.R.T @ np.asarray(v_base)

    def to_base(self, v_c):
        return self.R @ np.asarray(v_c)

    def rotation(self, R_base):
        """Orientation of {T} relative to {C}: ^C R_T = R_C^T ^R1 R_T."""
        return self.R.T @ R_base

    def point_to_base(self, P_c):
        return self.p + self.R @ np.asarray(P_c)

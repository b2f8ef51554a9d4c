"""The robot as Pinocchio sees it, built from the RobotModel's DH numbers independently of rdm's
derivations: per joint its placement in the parent joint frame, the axis (RZ / PZ), mass, CoM and
inertia about the CoM in the joint frame, rotor armature; the tool frame. Written as the text file
read by pinocchio_bench.cpp, or built as a pinocchio.Model for the Python comparison.

Modified DH (Craig): joint i's placement in joint i-1's frame is Rx(alpha_{i-1}) Tx(a_{i-1})
Rz(theta_i) Tz(d_i); the joint turns about / slides along the resulting z, and the link data are
given in that frame. Standard DH: the joint frame of joint i is frame {i-1} (its z is the joint axis);
after the joint motion, X_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i) leads to frame {i}, where the
link data and (for the last link) the tool are given, so X_i is folded into the next joint's placement,
the link's CoM and inertia, and the tool.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np


def _rx(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]], float)


def _rz(t):
    c, s = math.cos(t), math.sin(t)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]], float)


def bodies(model):
    """[(type 'R'|'P', R, p, mass, com, I_com, armature)], (R_tool, p_tool), gravity."""
    out = []
    tool_R = np.array(model.tool_rotation, float)
    tool_p = np.array(model.tool_position, float)
    if model.convention == "modified":
        for l in model.links:
            R = _rx(l.alpha) @ _rz(l.theta)
            p = _rx(l.alpha) @ np.array([l.a, 0.0, 0.0]) + R @ np.array([0.0, 0.0, l.d])
            out.append(("R" if l.revolute else "P", R, p, l.mass, np.array(l.com, float),
                        np.array(l.inertia, float), l.motor.rotor_inertia))
        return out, (tool_R, tool_p), np.array(model.gravity, float)
    # standard DH
    RX, pX = np.eye(3), np.zeros(3)           # X_{i-1} (identity before joint 1)
    for l in model.links:
        Ri = _rz(l.theta) @ _rx(l.alpha)      # X_i = Rz(theta) Tz(d) Tx(a) Rx(alpha)
        pi = np.array([0.0, 0.0, l.d]) + _rz(l.theta) @ np.array([l.a, 0.0, 0.0])
        com = Ri @ np.array(l.com, float) + pi
        I = Ri @ np.array(l.inertia, float) @ Ri.T
        out.append(("R" if l.revolute else "P", RX, pX, l.mass, com, I, l.motor.rotor_inertia))
        RX, pX = Ri, pi
    return out, (RX @ tool_R, RX @ tool_p + pX), np.array(model.gravity, float)


def write(model, path: Path) -> Path:
    """The text file of pinocchio_bench.cpp (see its header)."""
    bs, (Rt, pt), g = bodies(model)
    f = lambda xs: " ".join(repr(float(x)) for x in xs)   # noqa: E731  (round-trip exact)
    lines = [f"gravity {f(g)}"]
    for typ, R, p, m, c, I, arm in bs:
        lines.append(f"joint {typ} {f(R.ravel())} {f(p)} {f([m])} {f(c)} "
                     f"{f([I[0, 0], I[0, 1], I[0, 2], I[1, 1], I[1, 2], I[2, 2]])} {f([arm])}")
    lines.append(f"tool {f(Rt.ravel())} {f(pt)}")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(lines) + "\n")
    return path


def pin_model(model):
    """pinocchio.Model with the same numbers (for pin.rnea from Python); returns (model, tool id)."""
    import pinocchio as pin
    bs, (Rt, pt), g = bodies(model)
    pm = pin.Model()
    parent = 0
    for i, (typ, R, p, m, c, I, arm) in enumerate(bs):
        jm = pin.JointModelRZ() if typ == "R" else pin.JointModelPZ()
        parent = pm.addJoint(parent, jm, pin.SE3(R, p), f"joint{i + 1}")
        pm.appendBodyToJoint(parent, pin.Inertia(m, c, I), pin.SE3.Identity())
    pm.armature = np.array([b[6] for b in bs], float)
    tool = pm.addFrame(pin.Frame("tool", parent, pin.SE3(Rt, pt), pin.FrameType.OP_FRAME))
    pm.gravity = pin.Motion(np.r_[g, 0.0, 0.0, 0.0])
    return pm, tool

"""The plant with a payload the controller does not know: the robot with a rigid body fixed to its tool.

`plant_robot(robot, mass_kg, com_tool, inertia_com)` merges the payload into the last link (the tool
frame is rigidly attached to it) by the parallel-axis theorem, writes that description as its own
robot file `<generated>/.payload/<robot>_payload_<hash>.yaml` (SI units, inertia as tensor entries;
every other block of the robot -- DH, limits, motors, interface, sensor, collision -- unchanged) and
loads it like any robot (generated and compiled once, cached by the toolchain under its own name).

With m, c, I_c the last link's mass, centre of mass and inertia about it (frame {n}) and the payload's
m_p, p = p_T + R_T c_p, I_p' = R_T I_p R_T^T (its CoM and inertia in the tool axes, turned into {n}):

    m' = m + m_p,   c' = (m c + m_p p) / m',
    I' = I_c + m S(c - c') + I_p' + m_p S(p - c'),   S(r) = |r|^2 E - r r^T   (Steiner's theorem).
"""
from __future__ import annotations

import hashlib
import json
import math
import os

import numpy as np
import yaml

import rdm
from rdm.errors import RdmInputError
from rdm.generate import DEFAULT_LEVEL

MAX_PAYLOAD_KG = 1e4
MAX_OFFSET_M = 1e2


def _array(v, field, shape, bound):
    try:
        a = np.asarray(v, dtype=float)
    except (TypeError, ValueError):
        raise RdmInputError(field, f"expected numbers of shape {shape}, got {str(v)[:40]}") from None
    if a.shape != shape:
        raise RdmInputError(field, f"expected numbers of shape {shape}, got shape {a.shape}")
    if not np.all(np.isfinite(a)) or np.any(np.abs(a) > bound):
        raise RdmInputError(field, f"every entry must be finite and within +-{bound:g}, got {a.tolist()}")
    return a


def payload_inertia(mass_kg, com_tool, inertia_com=None, field: str = "payload"):
    """(m_p, c_p, I_p) checked: m_p >= 0 kg, c_p (3, tool axes, m), I_p (3 x 3 about its CoM, tool
    axes; default 0, a point mass) symmetric, positive semi-definite, principal moments satisfying the
    triangle inequality. One-line RdmInputError naming `field`.<key> otherwise."""
    m = float(_array(mass_kg, f"{field}.mass_kg", (), MAX_PAYLOAD_KG))
    if m < 0:
        raise RdmInputError(f"{field}.mass_kg", f"must be >= 0, got {m:g}")
    c = _array(com_tool, f"{field}.com", (3,), MAX_OFFSET_M)
    if inertia_com is None:
        I = np.zeros((3, 3))
    else:
        I = _array(inertia_com, f"{field}.inertia", (3, 3), MAX_PAYLOAD_KG)
        if np.max(np.abs(I - I.T)) > 1e-12 * max(1.0, np.max(np.abs(I))):
            raise RdmInputError(f"{field}.inertia", "must be symmetric (a 3 x 3 tensor about the CoM, tool axes)")
        eig = np.linalg.eigvalsh(I)
        scale = max(1e-12, float(np.max(np.abs(eig))))
        if eig[0] < -1e-12 * scale or eig[0] + eig[1] < eig[2] - 1e-9 * scale:
            raise RdmInputError(f"{field}.inertia", f"principal moments {', '.join(f'{e:.6g}' for e in eig)} "
                                                    f"are not those of a body (>= 0, I1 + I2 >= I3)")
    return m, c, I


def _steiner(r):
    return float(r @ r) * np.eye(3) - np.outer(r, r)


def merged_link(link, tool_position, tool_rotation, m_p, c_p, I_p):
    """(mass, com, inertia about the CoM) of the last link with the payload fixed to the tool."""
    m, c, I = link.mass, np.array(link.com, float), np.array(link.inertia, float)
    R = np.array(tool_rotation, float)
    p = np.array(tool_position, float) + R @ c_p
    total = m + m_p
    if total == 0:
        return 0.0, c, I
    com = (m * c + m_p * p) / total
    inertia = I + m * _steiner(c - com) + R @ I_p @ R.T + m_p * _steiner(p - com)
    return total, com, 0.5 * (inertia + inertia.T)


def _rpy(R):
    """X-Y-Z fixed angles of R = Rz(y) Ry(p) Rx(r) (rdm.model.rpy_matrix's inverse)."""
    p = math.atan2(-R[2][0], math.hypot(R[0][0], R[1][0]))
    if math.hypot(R[0][0], R[1][0]) < 1e-12:
        return [0.0, p, math.atan2(-R[0][1], R[1][1])]
    return [math.atan2(R[2][1], R[2][2]), p, math.atan2(R[1][0], R[0][0])]


def _finite(mapping):
    return {k: (list(v) if isinstance(v, tuple) else v) for k, v in mapping.items()
            if not (isinstance(v, float) and math.isinf(v)) and not (isinstance(v, tuple) and any(map(math.isinf, v)))}


def description(model, name, last):
    """The robot description (plain data for rdm.model.parse, SI) of `model` renamed `name`, its last
    link's (mass, com, inertia) replaced by `last`."""
    links = []
    for i, l in enumerate(model.links):
        mass, com, inertia = last if i == model.dof - 1 else (l.mass, l.com, l.inertia)
        I = np.asarray(inertia, float)
        entry = {"name": l.name, "joint": l.joint,
                 "dh": {"alpha": l.alpha, "a": l.a, "d": l.d, "theta": l.theta},
                 "mass": float(mass), "com": [float(x) for x in com],
                 "inertia": {"xx": I[0, 0], "yy": I[1, 1], "zz": I[2, 2], "xy": I[0, 1], "yz": I[1, 2], "zx": I[0, 2]}}
        limits = _finite({"lower": l.lower, "upper": l.upper, "velocity": l.velocity})
        if limits:
            entry["limits"] = limits
        if l.motor != type(l.motor)():
            entry["motor"] = vars(l.motor).copy()
        links.append(entry)
    data = {"name": name, "description": f"{model.name} with a payload fixed to its tool (runtime.payload)",
            "source": model.source or model.name, "convention": model.convention,
            "units": {"length": "m", "angle": "rad", "mass": "kg", "com": "m", "inertia": "kg m^2"},
            "gravity": list(model.gravity), "inertia_convention": "tensor",
            "tool": {"position": list(model.tool_position), "rpy": _rpy(model.tool_rotation)}, "links": links}
    for key, block in (("interface", model.interface), ("force_sensor", model.force_sensor)):
        if block != type(block)():
            data[key] = _finite(vars(block))
    if model.collision is not None:
        col = {"base": [], "links": {}, "tool": []}
        for p in model.collision.primitives:
            prim = ({"sphere": {"center": list(p.p0), "radius": p.radius}} if p.kind == "sphere"
                    else {p.kind: {"p0": list(p.p0), "p1": list(p.p1), "radius": p.radius}})
            (col["links"].setdefault(p.body, []) if p.body not in ("base", "tool") else col[p.body]).append(prim)
        data["collision"] = {**{k: v for k, v in col.items() if v}, "pairs": [list(pr) for pr in model.collision.pairs]}
    return json.loads(json.dumps(data))          # plain floats and lists only


def plant_robot(robot, mass_kg, com_tool, inertia_com=None, field: str = "plant.payload"):
    """The rdm Robot of `robot` (an rdm Robot) with a payload of mass_kg (kg), centre of mass com_tool
    (3, tool axes, m) and inertia_com (3 x 3 about its CoM, tool axes, kg m^2; default a point mass)
    fixed to the tool; same back-end and optimisation level, built in the robot's generated/ folder
    (cached: the same payload is generated once). Bad payload data: one-line RdmInputError."""
    m_p, c_p, I_p = payload_inertia(mass_kg, com_tool, inertia_com, field)
    model = robot.model
    last = merged_link(model.links[-1], model.tool_position, model.tool_rotation, m_p, c_p, I_p)
    key = hashlib.sha256(json.dumps([model.digest, m_p, c_p.tolist(), I_p.tolist()]).encode()).hexdigest()[:8]
    name = f"{model.name[:15]}_payload_{key}"
    out = robot.directory.parent.parent                      # <generated>/.builds/<build> -> <generated>
    folder = out / ".payload"
    path = folder / f"{name}.yaml"
    text = "# generated by runtime.payload.plant_robot; do not edit\n" + yaml.safe_dump(
        description(model, name, last), sort_keys=False)
    if not path.is_file() or path.read_text() != text:
        folder.mkdir(parents=True, exist_ok=True)
        tmp = folder / f".{name}.{os.getpid()}.tmp"
        tmp.write_text(text)
        os.replace(tmp, path)
    level = robot.manifest.get("level", DEFAULT_LEVEL)
    return rdm.load(path, backend=robot.backend, out=out, level=level)


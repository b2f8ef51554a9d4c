"""URDF in and out (issue 11): a serial chain of a URDF as a robot description, and a description as a URDF.

In (`read`, `robot_data`, `model`): the URDF is read by a safe XML parser (expat with every DTD and
entity declaration refused, so no entity expansion and no external fetch can happen; at most
MAX_ELEMENTS elements), then
- the chain is the path of joints from the `base` link (default: the root) to the `tip` link; its
  revolute, continuous (= revolute without limits) and prismatic joints are the robot's joints, its
  fixed joints are merged;
- everything else below the base (grippers, fingers, sensors, mimic joints off the chain) is merged
  rigidly, at joint position 0, into the chain link it hangs from, so the dynamics are Pinocchio's model
  of the URDF reduced with those joints locked at 0 (pinocchio.buildReducedModel);
- a loop (a link with two parent joints), a floating or planar joint, a mimic joint on the chain, an
  unknown link are one-line errors naming the element;
- <limit> gives limits.lower/upper/velocity/effort (a revolute joint's lower = upper = 0, and a
  velocity or effort of 0, mean "not given"), <dynamics damping friction> the motor's viscous and
  Coulomb friction.
The general chain is converted once into modified DH (Craig) + the mounting of frame {0} (`base`) +
link inertias re-expressed in the DH frames (`_dh_frames`): the world is the base link's frame, frame
{0} is frame {1} at q = 0, and of the free choices (parallel or coincident consecutive axes, the last
frame) the one that zeroes d and theta is taken. The tool frame is the tip link's frame. Gravity is
[0, 0, -9.81] in the base link's frame (URDF does not state it).

Out (`export`): a URDF whose Pinocchio model has the description's kinematics and dynamics: a massless
`world` root, a fixed joint carrying the mounting, one link per joint with its inertial data, a fixed
`tool` link. URDF cannot carry rotor inertia: each joint's is written in an XML comment (Pinocchio's
`model.armature`); motor friction becomes <dynamics damping friction>; a revolute joint without finite
limits is continuous; an effort or velocity limit the description does not give is written 0 (which
`read` takes as "not given"); gravity is stated in a comment.
"""
from __future__ import annotations

import hashlib
import math
import os
import re
from dataclasses import dataclass, field
from pathlib import Path
from xml.parsers import expat
from xml.sax.saxutils import quoteattr

import numpy as np

from .errors import RdmInputError, read_text
from .model import RobotModel, parse, rpy_angles, rpy_matrix

MAX_ELEMENTS = 200_000
MOVING = {"revolute", "continuous", "prismatic"}
JOINT_TYPES = MOVING | {"fixed", "floating", "planar"}
GRAVITY = (0.0, 0.0, -9.81)
EPS = 1e-9            # |sin| of the angle between two axes below which they are parallel; m for lengths
FAR = 100.0           # m: a common normal farther from the joints is refused (nearly parallel axes)


# ----------------------------------------------------------------------------------- safe XML
@dataclass
class Element:
    tag: str
    attrib: dict
    line: int
    children: list = field(default_factory=list)

    def all(self, tag):
        return [c for c in self.children if c.tag == tag]

    def one(self, tag, where, source):
        found = self.all(tag)
        if len(found) > 1:
            raise RdmInputError(where, f"line {found[1].line}: more than one <{tag}>", source)
        return found[0] if found else None


def parse_xml(text: str, source: str) -> Element:
    """The element tree of an XML text; a DTD (<!DOCTYPE>), an entity declaration or reference, or
    malformed XML is a one-line RdmInputError naming the line."""
    p = expat.ParserCreate()
    p.SetParamEntityParsing(expat.XML_PARAM_ENTITY_PARSING_NEVER)
    stack, root, count = [], [], [0]

    def refuse(what):
        def handler(*_):
            raise RdmInputError("xml", f"line {p.CurrentLineNumber}: {what} refused (URDF needs none; "
                                       f"entity expansion and external fetches are not allowed)", source)
        return handler

    def start(tag, attrib):
        count[0] += 1
        if count[0] > MAX_ELEMENTS:
            raise RdmInputError("xml", f"more than {MAX_ELEMENTS} elements", source)
        e = Element(tag, attrib, p.CurrentLineNumber)
        (stack[-1].children if stack else root).append(e)
        stack.append(e)

    p.StartDoctypeDeclHandler = refuse("a DTD (<!DOCTYPE>)")
    p.EntityDeclHandler = refuse("an entity declaration")
    p.UnparsedEntityDeclHandler = refuse("an entity declaration")
    p.ExternalEntityRefHandler = refuse("an external entity")
    p.SkippedEntityHandler = refuse("an entity reference")
    p.StartElementHandler = start
    p.EndElementHandler = lambda tag: stack.pop()
    try:
        p.Parse(text, True)
    except expat.ExpatError as e:
        raise RdmInputError("xml", f"line {e.lineno}: malformed XML: {expat.ErrorString(e.code)}", source) from None
    return root[0]


# ----------------------------------------------------------------------------------- URDF structure
@dataclass(frozen=True)
class UrdfLink:
    name: str
    mass: float
    inertial: np.ndarray      # 4x4: the inertial frame in the link frame
    inertia: np.ndarray       # 3x3 tensor about the CoM, inertial frame axes


@dataclass(frozen=True)
class UrdfJoint:
    name: str
    type: str
    parent: str
    child: str
    origin: np.ndarray        # 4x4: the joint (= child link) frame in the parent link frame at q = 0
    axis: np.ndarray          # unit, joint frame
    lower: float
    upper: float
    effort: float
    velocity: float
    damping: float
    friction: float
    mimic: bool
    line: int


@dataclass(frozen=True)
class Urdf:
    name: str
    links: dict               # name -> UrdfLink
    joints: dict              # name -> UrdfJoint
    source: str
    sha256: str

    @property
    def parent_joint(self) -> dict:
        return {j.child: j for j in self.joints.values()}

    @property
    def root(self) -> str:
        children = self.parent_joint
        return next(name for name in self.links if name not in children)


class _Attr:
    def __init__(self, source):
        self.source = source

    def numbers(self, e: Element, key, where, n, default=None):
        raw = e.attrib.get(key) if e is not None else None
        if raw is None:
            if default is None:
                raise RdmInputError(f"{where}.{key}", f"line {e.line if e is not None else '?'}: missing", self.source)
            return np.array(default, float)
        try:
            v = [float(x) for x in raw.split()]
        except ValueError:
            raise RdmInputError(f"{where}.{key}", f"line {e.line}: expected {n} number(s), got {raw[:40]!r}",
                                self.source) from None
        if len(v) != n or not all(math.isfinite(x) for x in v):
            raise RdmInputError(f"{where}.{key}", f"line {e.line}: expected {n} finite number(s), got {raw[:40]!r}",
                                self.source)
        return np.array(v)

    def number(self, e, key, where, default=None):
        return float(self.numbers(e, key, where, 1, None if default is None else [default])[0])

    def origin(self, e: Element, where) -> np.ndarray:
        o = e.one("origin", where, self.source)
        T = np.eye(4)
        T[:3, :3] = rpy_matrix(*self.numbers(o, "rpy", f"{where}.origin", 3, [0, 0, 0]))
        T[:3, 3] = self.numbers(o, "xyz", f"{where}.origin", 3, [0, 0, 0])
        return T


def _name(e: Element, what, source) -> str:
    name = e.attrib.get("name")
    if not name:
        raise RdmInputError(what, f"line {e.line}: <{what}> without a name", source)
    return name


def read(path) -> Urdf:
    """Read and check a URDF file: every joint names existing links, no link has two parents (a loop)."""
    source = str(path)
    text = read_text(path)
    root = parse_xml(text, source)
    if root.tag != "robot":
        raise RdmInputError("robot", f"line {root.line}: the root element is <{root.tag}>, expected <robot>", source)
    at = _Attr(source)
    links, joints = {}, {}
    for e in root.all("link"):
        name = _name(e, "link", source)
        where = f"link[{name}]"
        if name in links:
            raise RdmInputError(where, f"line {e.line}: a second link of that name", source)
        inertial = e.one("inertial", where, source)
        mass, T, I = 0.0, np.eye(4), np.zeros((3, 3))
        if inertial is not None:
            w = f"{where}.inertial"
            m = inertial.one("mass", w, source)
            mass = at.number(m, "value", f"{w}.mass") if m is not None else 0.0
            if mass < 0:
                raise RdmInputError(f"{w}.mass", f"line {m.line}: negative mass {mass:g}", source)
            T = at.origin(inertial, w)
            i = inertial.one("inertia", w, source)
            if i is not None:
                v = {k: at.number(i, k, f"{w}.inertia") for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")}
                I = np.array([[v["ixx"], v["ixy"], v["ixz"]], [v["ixy"], v["iyy"], v["iyz"]],
                              [v["ixz"], v["iyz"], v["izz"]]])
        links[name] = UrdfLink(name, mass, T, I)
    for e in root.all("joint"):
        name = _name(e, "joint", source)
        where = f"joint[{name}]"
        if name in joints:
            raise RdmInputError(where, f"line {e.line}: a second joint of that name", source)
        kind = e.attrib.get("type")
        if kind not in JOINT_TYPES:
            raise RdmInputError(f"{where}.type", f"line {e.line}: {kind!r} is not a URDF joint type "
                                                 f"({', '.join(sorted(JOINT_TYPES))})", source)
        ends = []
        for tag in ("parent", "child"):
            x = e.one(tag, where, source)
            link = x.attrib.get("link") if x is not None else None
            if link not in links:
                raise RdmInputError(f"{where}.{tag}", f"line {(x or e).line}: " + (
                    f"no link named {link!r}" if link else f"missing <{tag} link=...>"), source)
            ends.append(link)
        axis = at.numbers(e.one("axis", where, source), "xyz", f"{where}.axis", 3, [1, 0, 0])
        if kind in MOVING:
            norm = np.linalg.norm(axis)
            if norm < 1e-12:
                raise RdmInputError(f"{where}.axis.xyz", f"line {e.line}: a zero axis", source)
            axis = axis / norm
        lim = e.one("limit", where, source)
        lower, upper = (at.number(lim, k, f"{where}.limit", 0.0) for k in ("lower", "upper"))
        effort, velocity = (at.number(lim, k, f"{where}.limit", 0.0) for k in ("effort", "velocity"))
        dyn = e.one("dynamics", where, source)
        damping, friction = (at.number(dyn, k, f"{where}.dynamics", 0.0) for k in ("damping", "friction"))
        if min(effort, velocity, damping, friction) < 0:
            raise RdmInputError(where, f"line {e.line}: negative effort, velocity, damping or friction", source)
        joints[name] = UrdfJoint(name, kind, ends[0], ends[1], at.origin(e, where), axis, lower, upper, effort,
                                 velocity, damping, friction, e.one("mimic", where, source) is not None, e.line)
    if not links:
        raise RdmInputError("robot", "no <link>", source)
    seen = {}
    for j in joints.values():
        if j.child in seen:
            raise RdmInputError(f"joint[{j.name}]", f"line {j.line}: link {j.child!r} is already the child of joint "
                                                    f"{seen[j.child]!r}: a loop (closed chains are not serial arms)",
                                source)
        seen[j.child] = j.name
    roots = [name for name in links if name not in seen]
    if len(roots) != 1:
        raise RdmInputError("robot", "no root link: the joints form a loop" if not roots else
                            f"{len(roots)} root links ({', '.join(roots[:4])}): the links are not one tree", source)
    return Urdf(root.attrib.get("name", ""), links, joints, source, hashlib.sha256(text.encode()).hexdigest())


# ----------------------------------------------------------------------------------- URDF -> description
def _unit(v):
    return v / np.linalg.norm(v)


def _perpendicular(z, prefer):
    """A unit vector perpendicular to z: `prefer` (or the world x, or y) with its z component removed."""
    for e in (prefer, *np.eye(3)[:2]):
        x = e - (e @ z) * z
        if np.linalg.norm(x) > 1e-6:
            return _unit(x)


def _dh_frames(ps, us, x_first, fail):
    """Modified-DH frames {1..n} (world 4x4 at q = 0) of the joint lines (point ps[i], unit direction us[i]):
    z_i on line i, x_i along the common normal from line i to line i+1, the origin at its foot on line i.
    Free choices: for parallel lines the normal through the foot of x_{i-1} (d_i = 0; for i = 1 the one
    through O_2 when that is fixed, d_2 = 0); for coincident lines and the last frame x_i = x_{i-1}
    (theta_i = 0); for intersecting lines the sign of x_i nearer x_{i-1} (theta_i nearer 0), and for
    frame {1} nearer `x_first` (the URDF joint frame's x: a mounting rotation nearer the identity).
    Axes within EPS of parallel are parallel; a common normal farther than FAR is `fail(joint index, why)`."""
    n = len(ps)
    us = list(us)
    for i in range(1, n):    # parallel within EPS: exactly parallel (moves the axis by at most EPS rad)
        if np.linalg.norm(np.cross(us[i - 1], us[i])) <= EPS:
            us[i] = us[i - 1] if us[i - 1] @ us[i] > 0 else -us[i - 1]
    O, X, Q = [None] * n, [None] * n, [None] * n    # Q[i]: where x_i meets line i+1

    def fixed_foot(i):       # (O_i, Q_i) of a unique common normal of lines i, i+1, else None
        if i + 1 >= n or np.linalg.norm(np.cross(us[i], us[i + 1])) <= EPS:
            return None
        z, z2 = us[i], us[i + 1]
        c, w = np.cross(z, z2), ps[i + 1] - ps[i]
        t, s = np.cross(w, z2) @ c / (c @ c), np.cross(w, z) @ c / (c @ c)
        if max(abs(t), abs(s)) > FAR:
            apart = math.degrees(math.asin(min(1.0, math.sqrt(c @ c))))
            fail(i + 1, f"its axis is nearly parallel to the previous joint's ({apart:.2g} deg apart), so their "
                        f"common normal is {max(abs(t), abs(s)):.3g} m away; make the axes exactly parallel (rpy "
                        f"written with all digits) or clearly apart")
        return ps[i] + t * z, ps[i + 1] + s * z2

    for i in range(n):
        z = us[i]
        foot = fixed_foot(i)
        if foot is not None:
            O[i], Q[i] = foot
            gap = Q[i] - O[i]
            if np.linalg.norm(gap) > EPS:
                X[i] = _unit(gap)
            else:
                X[i] = _unit(np.cross(z, us[i + 1]))
                X[i] = X[i] if X[i] @ (X[i - 1] if i else x_first) >= 0 else -X[i]
            continue
        if i > 0:
            O[i] = Q[i - 1]
        else:
            after = fixed_foot(1) if n > 2 else None
            target = after[0] if after is not None else (ps[1] if n > 1 else ps[0])
            O[i] = ps[0] + ((target - ps[0]) @ z) * z
        if i + 1 < n:        # parallel or coincident
            Q[i] = ps[i + 1] + ((O[i] - ps[i + 1]) @ us[i + 1]) * us[i + 1]
            gap = Q[i] - O[i]
            if np.linalg.norm(gap) > EPS:
                X[i] = _unit(gap)
                continue
        X[i] = X[i - 1] if i > 0 else _perpendicular(z, x_first)
        X[i] = _unit(X[i] - (X[i] @ z) * z)
    frames = []
    for o, x, z in zip(O, X, us):
        F = np.eye(4)
        F[:3, :3] = np.column_stack([x, np.cross(z, x), z])
        F[:3, 3] = o
        frames.append(F)
    return frames


def _modified_dh(T):
    """(alpha, a, theta, d) of T = Rx(alpha) Tx(a) Rz(theta) Tz(d), and the residual of that form."""
    R, p = T[:3, :3], T[:3, 3]
    theta = math.atan2(-R[0, 1], R[0, 0])
    alpha = math.atan2(-R[1, 2], R[2, 2])
    ca, sa = math.cos(alpha), math.sin(alpha)
    a, d = p[0], -sa * p[1] + ca * p[2]
    ct, st = math.cos(theta), math.sin(theta)
    rebuilt = np.array([[ct, -st, 0, a], [ca * st, ca * ct, -sa, -sa * d], [sa * st, sa * ct, ca, ca * d], [0, 0, 0, 1]])
    return alpha, a, theta, d, float(np.max(np.abs(rebuilt - T)))


def _clean(x: float) -> float:
    return 0.0 if abs(x) < 1e-15 else float(x)


def _identifier(text: str, fallback: str) -> str:
    s = re.sub(r"[^a-z0-9_]", "_", text.lower()).strip("_")
    s = s if s and s[0].isalpha() else f"{fallback}_{s}".strip("_")
    return s[:32].rstrip("_")


def chain(u: Urdf, tip: str, base: str | None = None):
    """(base link, every joint base -> tip, the moving ones) of the chain; one-line errors for an unknown
    link, a tip not below the base, a floating or planar joint or a mimic joint on the chain."""
    source = u.source
    base = base or u.root
    for role, link in (("tip", tip), ("base", base)):
        if link not in u.links:
            shown = ", ".join(list(u.links)[:8]) + (", ..." if len(u.links) > 8 else "")
            raise RdmInputError(role, f"no link named {link!r} (links: {shown})", source)
    up, path, link = u.parent_joint, [], tip
    while link != base:
        if link not in up:
            raise RdmInputError("tip", f"link {tip!r} is not below the base link {base!r}", source)
        path.append(up[link])
        link = up[link].parent
    path.reverse()
    for j in path:
        if j.type in ("floating", "planar"):
            raise RdmInputError(f"joint[{j.name}]", f"line {j.line}: a {j.type} joint on the chain (a serial arm "
                                                    f"has revolute, continuous, prismatic and fixed joints only)",
                                source)
        if j.mimic and j.type in MOVING:
            raise RdmInputError(f"joint[{j.name}]", f"line {j.line}: a mimic joint on the chain (its motion is "
                                                    f"another joint's; not a serial arm's independent joint)", source)
    moving = [j for j in path if j.type in MOVING]
    if not moving:
        raise RdmInputError("tip", f"no revolute, continuous or prismatic joint between {base!r} and {tip!r}", source)
    return base, path, moving


def _below(u: Urdf, base: str) -> dict:
    """Every link below `base` (base included) -> its pose in the base frame at q = 0."""
    kids = {}
    for j in u.joints.values():
        kids.setdefault(j.parent, []).append(j)
    poses, todo = {base: np.eye(4)}, [base]
    while todo:
        link = todo.pop()
        for j in kids.get(link, []):
            if j.type in ("floating", "planar"):
                raise RdmInputError(f"joint[{j.name}]", f"line {j.line}: a {j.type} joint below the base link "
                                                        f"(only fixed-base serial arms are imported)", u.source)
            poses[j.child] = poses[link] @ j.origin
            todo.append(j.child)
    return poses


def robot_data(u: Urdf, tip: str, base: str | None = None, name: str | None = None) -> dict:
    """The robot description (plain data for rdm.model.parse, SI: m, rad, kg) of the chain base -> tip."""
    base, path, moving = chain(u, tip, base)
    poses = _below(u, base)
    lines = [(poses[j.child][:3, 3], _unit(poses[j.child][:3, :3] @ j.axis)) for j in moving]
    def fail(i, why):
        raise RdmInputError(f"joint[{moving[i].name}]", f"line {moving[i].line}: {why}", u.source)

    F = _dh_frames([p for p, _ in lines], [z for _, z in lines], poses[moving[0].child][:3, 0], fail)
    # body of every link: the number of chain joints above it (0: fixed to the world, not a body)
    chain_joints, up = {j.name for j in moving}, u.parent_joint
    body = {}
    for link in poses:
        k, at = 0, link
        while at != base:
            k += up[at].name in chain_joints
            at = up[at].parent
        body[link] = k
    links = []
    for i, j in enumerate(moving):
        prev = F[i - 1] if i else F[0]
        alpha, a, theta, d, residual = _modified_dh(np.linalg.solve(prev, F[i]))
        assert residual < 1e-9, f"joint {j.name}: the DH frames are not of the modified-DH form ({residual:.2g})"
        mass, first, second = 0.0, np.zeros(3), np.zeros((3, 3))    # sums about the frame origin, frame axes
        Finv = np.linalg.inv(F[i])
        for link, k in body.items():
            ul = u.links[link]
            if k != i + 1 or ul.mass == 0 and not ul.inertia.any():
                continue
            T = Finv @ poses[link] @ ul.inertial
            c, R = T[:3, 3], T[:3, :3]
            mass += ul.mass
            first += ul.mass * c
            second += R @ ul.inertia @ R.T + ul.mass * (c @ c * np.eye(3) - np.outer(c, c))
        com = first / mass if mass > 0 else np.zeros(3)
        inertia = second - mass * (com @ com * np.eye(3) - np.outer(com, com))
        revolute = j.type != "prismatic"
        entry = {"name": _identifier(j.child, "link"), "joint": "revolute" if revolute else "prismatic",
                 "dh": {"alpha": _clean(alpha), "a": _clean(a), "d": _clean(d), "theta": _clean(theta)}}
        limits = {}
        if j.type != "continuous" and j.lower < j.upper:
            limits.update(lower=j.lower, upper=j.upper)
        if j.velocity > 0:
            limits["velocity"] = j.velocity
        if j.effort > 0:
            limits["effort"] = j.effort
        if limits:
            entry["limits"] = limits
        entry.update(mass=_clean(mass), com=[_clean(x) for x in com],
                     inertia={k: _clean(inertia[r, c]) for k, (r, c) in
                              zip(("xx", "yy", "zz", "xy", "yz", "zx"), ((0, 0), (1, 1), (2, 2), (0, 1), (1, 2), (2, 0)))})
        if j.damping or j.friction:
            entry["motor"] = {"viscous": j.damping, "coulomb": j.friction}
        links.append(entry)
    names = [l["name"] for l in links]
    for i, l in enumerate(links):
        if names.count(l["name"]) > 1:
            l["name"] = f"{l['name'][:28]}_{i + 1}"
    tool = np.linalg.solve(F[-1], poses[tip])
    pose = lambda T: {"position": [_clean(x) for x in T[:3, 3]], "rpy": [_clean(x) for x in rpy_angles(T[:3, :3])]}  # noqa: E731
    data = {"name": name or _identifier(u.name or Path(u.source).stem, "robot"),
            "description": f"{u.name or Path(u.source).stem}: the chain {base} -> {tip} of "
                           f"{os.path.basename(u.source)} ({len(moving)} joints: {', '.join(j.name for j in moving)})",
            "source": f"imported by `rdm import` from {os.path.basename(u.source)} (sha256 {u.sha256[:16]}), "
                      f"base link {base}, tip link {tip}",
            "convention": "modified", "inertia_convention": "tensor", "gravity": list(GRAVITY),
            "base": pose(F[0]), "tool": pose(tool), "links": links}
    return data


def model(path, tip: str | None, base: str | None = None, name: str | None = None) -> RobotModel:
    """The RobotModel of a URDF's chain base -> tip (`robot_data`)."""
    if not tip:
        raise RdmInputError("tip", "a URDF needs a tip link (--tip LINK, tip=LINK): its frame is the tool frame",
                            str(path))
    u = read(path)
    return _parse(u, robot_data(u, tip, base, name), tip, base)


def _parse(u: Urdf, data: dict, tip, base) -> RobotModel:
    """rdm.model.parse of the imported data; an error about links[i] names the URDF link of joint i
    (the body the links below it were merged into)."""
    try:
        return parse(data, u.source)
    except RdmInputError as e:
        found = re.match(r"links\[(\d+)\](.*)", e.field)
        if not found:
            raise
        j = chain(u, tip, base)[2][int(found.group(1))]
        raise RdmInputError(f"link[{j.child}]{found.group(2)}", f"{e.problem} (the body moved by joint {j.name}, "
                                                               f"the links fixed to it merged)", u.source) from None


def is_urdf(robot) -> bool:
    return isinstance(robot, (str, os.PathLike)) and Path(robot).suffix.lower() == ".urdf"


def resolve(robot, tip: str | None = None, base: str | None = None):
    """A .urdf path -> the RobotModel of its chain base -> tip; anything else unchanged (then --tip /
    --base are errors: they select a URDF's chain). The hook of `rdm generate/check` and of
    rdm.load(path, tip=..., base=...)."""
    if is_urdf(robot):
        return model(robot, tip, base)
    if tip or base:
        raise RdmInputError("tip" if tip else "base", f"tip and base select a URDF's chain; {robot} is not a .urdf file")
    return robot


def yaml_text(data: dict) -> str:
    """The description as YAML (floats written exactly), commented with its source."""
    import yaml
    head = [f"# {data['source']}", "# Units: SI (m, rad, kg); inertia tensors about the CoM, in the DH frame's axes.",
            "# Edit freely: this file, not the URDF, is the robot's description from now on.", ""]
    return "\n".join(head) + yaml.safe_dump(data, sort_keys=False, default_flow_style=None, width=110)


def import_urdf(path, tip: str, out, base: str | None = None, name: str | None = None) -> RobotModel:
    """`rdm import`: write the description of the chain to `out` (only once it validates; atomically)."""
    u = read(path)
    data = robot_data(u, tip, base, name)
    m = _parse(u, data, tip, base)
    _write(out, yaml_text(data), "out")
    return m


def _write(out, text: str, option: str):
    """Write `text` to `out` atomically (a temporary file renamed); an OSError names the option."""
    out = Path(out)
    tmp = out.with_name(f".{out.name}.{os.getpid()}.tmp")
    try:
        tmp.write_text(text)
        os.replace(tmp, out)
    except OSError as e:
        tmp.unlink(missing_ok=True)
        raise RdmInputError(option, f"cannot write {out}: {e.strerror}") from None


# ----------------------------------------------------------------------------------- description -> URDF
def _origin(T) -> str:
    xyz = " ".join(repr(_clean(x)) for x in T[:3, 3])
    rpy = " ".join(repr(_clean(x)) for x in rpy_angles(T[:3, :3]))
    return f'<origin xyz="{xyz}" rpy="{rpy}"/>'


def _rx(a):
    T = np.eye(4)
    T[1:3, 1:3] = [[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]]
    return T


def _rz(a):
    T = np.eye(4)
    T[0:2, 0:2] = [[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]]
    return T


def _tr(x, y, z):
    T = np.eye(4)
    T[:3, 3] = (x, y, z)
    return T


def _split(model: RobotModel, link):
    """Link transform A(q) = pre @ joint motion about / along z @ post (both conventions)."""
    if model.convention == "standard":
        post = _tr(link.a, 0, 0) @ _rx(link.alpha)
        if link.revolute:
            return _rz(link.theta), _tr(0, 0, link.d) @ post
        return _rz(link.theta) @ _tr(0, 0, link.d), post
    pre = _rx(link.alpha) @ _tr(link.a, 0, 0) @ _rz(link.theta)
    return (pre, _tr(0, 0, link.d)) if link.revolute else (pre @ _tr(0, 0, link.d), np.eye(4))


def _number(x: float) -> str:
    return repr(_clean(float(x))) if math.isfinite(x) else "0"


def export(model: RobotModel) -> str:
    """The URDF text of a description (module docstring)."""
    base = np.eye(4)
    base[:3, :3], base[:3, 3] = np.array(model.base_rotation), model.base_position
    out = ['<?xml version="1.0"?>',
           f"<!-- Exported by `rdm export` from the description {model.name} (digest {model.digest[:16]}). "
           "Gravity (not a URDF quantity): " + " ".join(map(_number, model.gravity)) + " m/s^2, world axes. -->",
           f"<robot name={quoteattr(model.name)}>", '  <link name="world"/>',
           '  <joint name="base_mount" type="fixed"><parent link="world"/><child link="base_link"/>'
           f"{_origin(base)}</joint>", '  <link name="base_link"/>']
    parent, post_prev = "base_link", np.eye(4)
    for i, l in enumerate(model.links):
        name = l.name if l.name not in ("world", "base_link", "tool") else f"{l.name}_{i + 1}"
        pre, post = _split(model, l)
        com = np.array(l.com)
        I = np.array(l.inertia)
        inertial = post @ _tr(*com)
        arm = l.motor.rotor_inertia
        kind = "prismatic" if not l.revolute else ("revolute" if math.isfinite(l.lower) and math.isfinite(l.upper)
                                                    else "continuous")
        effort = l.effort if math.isfinite(l.effort) else l.motor.max_torque
        limit = ""
        if kind != "continuous":
            bounds = (f'lower="{_number(l.lower)}" upper="{_number(l.upper)}" '
                      if math.isfinite(l.lower) and math.isfinite(l.upper) else "")
            limit = f'<limit {bounds}effort="{_number(effort)}" velocity="{_number(l.velocity)}"/>'
        dynamics = (f'<dynamics damping="{_number(l.motor.viscous)}" friction="{_number(l.motor.coulomb)}"/>'
                    if l.motor.viscous or l.motor.coulomb else "")
        if arm:
            out.append(f"  <!-- joint{i + 1}: rotor inertia (armature) {arm!r} kg m^2 at the output shaft; URDF "
                       f"cannot carry it: add it to M(q)'s diagonal (Pinocchio: model.armature) -->")
        out.append(f'  <joint name="joint{i + 1}" type="{kind}"><parent link="{parent}"/><child link="{name}"/>'
                   f'{_origin(post_prev @ pre)}<axis xyz="0 0 1"/>{limit}{dynamics}</joint>')
        out.append(f'  <link name="{name}"><inertial>{_origin(inertial)}<mass value="{_number(l.mass)}"/>'
                   f'<inertia ixx="{_number(I[0, 0])}" ixy="{_number(I[0, 1])}" ixz="{_number(I[0, 2])}" '
                   f'iyy="{_number(I[1, 1])}" iyz="{_number(I[1, 2])}" izz="{_number(I[2, 2])}"/></inertial></link>')
        parent, post_prev = name, post
    tool = np.eye(4)
    tool[:3, :3], tool[:3, 3] = np.array(model.tool_rotation), model.tool_position
    out += [f'  <joint name="tool_mount" type="fixed"><parent link="{parent}"/><child link="tool"/>'
            f"{_origin(post_prev @ tool)}</joint>", '  <link name="tool"/>', "</robot>", ""]
    return "\n".join(out)


def write_urdf(model: RobotModel, out) -> None:
    """`rdm export --urdf OUT`: the URDF, written atomically."""
    _write(out, export(model), "urdf")

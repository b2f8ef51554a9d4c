"""Robot description: parse and validate a YAML file into a frozen, SI-unit `RobotModel`.

Schema (every key is checked; unknown keys are errors)::

    name: rediestro                  # C identifier: [a-z][a-z0-9_]*, used for symbols and paths
    description: ...                 # free text, at most MAX_TEXT characters (also `source`)
    convention: modified             # 'modified' (Craig: alpha_{i-1}, a_{i-1}, d_i, theta_i) or 'standard'
    units: {length: mm, angle: deg, mass: kg, com: m, inertia: kg m^2}   # see UNITS; all optional
    gravity: [0, 0, -9.81]           # m/s^2, base axes
    inertia_convention: products     # 'products': xy,yz,zx are products of inertia (tensor has -xy,
                                     #   Table B-4); 'tensor': they are the tensor entries themselves
    tool: {position: [..], rpy: [..]}  # tool frame in the last joint frame, X-Y-Z fixed angles
    base: {position: [..], rpy: [..]}  # optional mounting: frame {0} in the world (wall, ceiling, mobile
                                       #   base); gravity and every kinematic output are in world axes
    links:
      - joint: revolute | prismatic
        dh: {alpha: .., a: .., d: .., theta: ..}   # theta (revolute) / d (prismatic) is the offset
        limits: {lower: .., upper: .., velocity: .., effort: ..} # optional; velocity in units/s,
                                        #   effort in N m (revolute) or N (prismatic)
        mass: ..                        # units.mass
        com: [x, y, z]                  # units.com, in frame {i}
        inertia: {xx, yy, zz, xy, yz, zx}  # units.inertia, about the centre of mass, axes of frame {i}
        motor: {...}                    # optional, SI (Nm, A, kg m^2 at the output shaft): MOTOR_KEYS
    interface: {...}                    # optional: see INTERFACE_KEYS
    force_sensor: {...}                 # optional: see SENSOR_KEYS
    collision: {...}                    # optional: primitives per body and self-collision pairs
                                        #   (rdm/collision.py), lengths in units.length; a mounted
                                        #   robot's base primitives are stored in the world

Units (UNITS): `length` (m, mm, cm, in; default m) applies to dh.a, dh.d, tool.position and the limits
of prismatic joints; `angle` (rad, deg; default rad) to dh.alpha, dh.theta, tool.rpy and the limits of
revolute joints; `mass` (kg, g) to link masses; `com` (a length unit, default m, whatever `length` is)
to the centres of mass; `inertia` (kg m^2, kg cm^2, kg mm^2, g cm^2, g mm^2) to link inertia tensors.
Motor, interface, sensor data, effort limits and gravity are always SI.

Plausible ranges (in SI, so no folded constant of the generated C can overflow): lengths, CoM and
prismatic limits |x| <= MAX_LENGTH m; angles and revolute limits |x| <= MAX_ANGLE rad; velocity limits
<= MAX_VELOCITY; masses <= MAX_MASS kg; inertia entries |x| <= MAX_INERTIA kg m^2; gravity components
|g| <= MAX_GRAVITY m/s^2; motor, interface and sensor data within the maxima of their key tables.
A centre of mass farther from its frame origin than COM_REACH_FACTOR x the arm's reach + 1 m is refused
as a unit slip (the reach: the sum of |a| and |d| over the links, the prismatic travel and the tool
offset); rdm.checks finds joints that make M(q) singular.
"""
from __future__ import annotations

import hashlib
import json
import math
import re
import dataclasses
from dataclasses import asdict, dataclass, field

import numpy as np

from . import collision
from .errors import RdmInputError
from .yamlsafe import Document, load

IDENTIFIER = re.compile(r"[a-z][a-z0-9_]{0,31}")      # whole string (fullmatch)
MAX_TEXT = 4096                                        # characters of description / source
LENGTH_UNITS = {"m": 1.0, "mm": 1e-3, "cm": 1e-2, "in": 0.0254}
ANGLE_UNITS = {"rad": 1.0, "deg": math.pi / 180.0}
MASS_UNITS = {"kg": 1.0, "g": 1e-3}
INERTIA_UNITS = {"kg m^2": 1.0, "kg cm^2": 1e-4, "kg mm^2": 1e-6, "g cm^2": 1e-7, "g mm^2": 1e-9}
UNITS = {"length": LENGTH_UNITS, "angle": ANGLE_UNITS, "mass": MASS_UNITS, "com": LENGTH_UNITS,
         "inertia": INERTIA_UNITS}
DEFAULT_UNITS = {"length": "m", "angle": "rad", "mass": "kg", "com": "m", "inertia": "kg m^2"}
MAX_LENGTH = 1e3          # m
MAX_ANGLE = 1e3           # rad (about 160 turns)
MAX_VELOCITY = 1e4        # rad/s or m/s
MAX_MASS = 1e6            # kg
MAX_INERTIA = 1e6         # kg m^2
MAX_GRAVITY = 1e3         # m/s^2
MAX_EFFORT = 1e7          # N m or N
COM_REACH_FACTOR = 4.0
# key: (meaning, plausible maximum); every value >= 0
MOTOR_KEYS = {
    "encoder_ppr": ("encoder resolution, pulses per motor revolution (Table B-5)", 1e9),
    "quadrature": ("encoder quadrature multiplier (Table B-5 note a)", 64),
    "gear_ratio": ("gear ratio (Table B-5), > 0", 1e5),
    "torque_constant": ("Nm/A at the output shaft (Table B-5)", 1e4),
    "max_current": ("A, motor maximum input current (Table B-5)", 1e4),
    "rotor_inertia": ("kg m^2 (kg for a prismatic joint) at the output shaft, enters M as armature "
                      "(Table B-5)", MAX_INERTIA),
    "coulomb": ("Nm, Coulomb friction (Table B-5)", 1e6),
    "stiction": ("Nm, breakaway friction (Table B-5)", 1e6),
    "viscous": ("Nm s/rad, viscous friction (Table B-5)", 1e6),
}
INTERFACE_KEYS = {
    "encoder_bits": ("encoder interface card resolution, integer bits (Table B-6)", 53),
    "amplifier_gain": ("current amplifier gain A/V (Table B-6), > 0", 1e4),
    "amplifier_max_current": ("A (Table B-6)", 1e4),
    "dac_bits": ("DAC resolution, integer bits (Table B-6)", 53),
    "dac_max_voltage": ("V (Table B-6), > 0", 1e4),
}
SENSOR_KEYS = {
    "adc_bits": ("receiver card resolution, integer bits (Table B-6)", 53),
    "max_force": ("N, per axis [fx, fy, fz] (Table B-6), > 0", 1e7),
    "max_torque": ("Nm, per axis [mx, my, mz] (Table B-6), > 0", 1e6),
}
_POSITIVE = {"gear_ratio", "amplifier_gain", "dac_max_voltage", "max_force", "max_torque"}
_BITS = {"encoder_bits", "dac_bits", "adc_bits"}
TOP_KEYS = {"name", "description", "source", "convention", "units", "gravity", "inertia_convention",
            "tool", "base", "links", "interface", "force_sensor", "collision"}
LINK_KEYS = {"name", "joint", "dh", "limits", "mass", "com", "inertia", "motor"}


@dataclass(frozen=True)
class Motor:
    encoder_ppr: float = 0.0
    quadrature: float = 4.0
    gear_ratio: float = 1.0
    torque_constant: float = 0.0
    max_current: float = 0.0
    rotor_inertia: float = 0.0
    coulomb: float = 0.0
    stiction: float = 0.0
    viscous: float = 0.0

    @property
    def counts_per_rad(self) -> float:
        """Encoder counts per radian of the output shaft (resolution x quadrature x gear)."""
        return self.encoder_ppr * self.quadrature * self.gear_ratio / (2 * math.pi)

    @property
    def max_torque(self) -> float:
        return self.max_current * self.torque_constant


@dataclass(frozen=True)
class Link:
    name: str
    joint: str                # 'revolute' | 'prismatic'
    alpha: float              # rad
    a: float                  # m
    d: float                  # m (offset for prismatic)
    theta: float              # rad (offset for revolute)
    mass: float
    com: tuple                # (3,) m in frame {i}
    inertia: tuple            # 3x3 tensor about the CoM, axes of {i} (true tensor, signs applied)
    lower: float = -math.inf  # SI (rad or m)
    upper: float = math.inf
    velocity: float = math.inf
    effort: float = math.inf  # N m or N (a URDF's <limit effort>; not used by the kernels)
    motor: Motor = field(default_factory=Motor)

    @property
    def revolute(self) -> bool:
        return self.joint == "revolute"


@dataclass(frozen=True)
class Interface:
    encoder_bits: float = 32
    amplifier_gain: float = 1.0
    amplifier_max_current: float = math.inf
    dac_bits: float = 0
    dac_max_voltage: float = 10.0


@dataclass(frozen=True)
class ForceSensor:
    adc_bits: float = 0
    max_force: tuple = (math.inf,) * 3
    max_torque: tuple = (math.inf,) * 3


@dataclass(frozen=True)
class RobotModel:
    name: str
    convention: str           # 'modified' | 'standard'
    links: tuple
    gravity: tuple
    tool_position: tuple
    tool_rotation: tuple      # 3x3 rows
    base_position: tuple = (0.0, 0.0, 0.0)   # frame {0} in the world (the YAML's `base`), m
    base_rotation: tuple = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))   # 3x3 rows
    interface: Interface = field(default_factory=Interface)
    force_sensor: ForceSensor = field(default_factory=ForceSensor)
    description: str = ""
    source: str = ""          # where the data come from (the YAML's `source`)
    units: tuple = ()         # ((quantity, unit), ...) the file was written in (not part of the digest)
    collision: object = None  # rdm.collision.CollisionModel or None (not part of the digest: no kernel uses it)
    digest: str = ""          # sha256 of the canonical SI model

    @property
    def dof(self) -> int:
        return len(self.links)

    @property
    def total_mass(self) -> float:
        return sum(l.mass for l in self.links)

    @property
    def lower(self) -> np.ndarray:
        return np.array([l.lower for l in self.links])

    @property
    def upper(self) -> np.ndarray:
        return np.array([l.upper for l in self.links])

    @property
    def mounted(self) -> bool:
        """True when frame {0} is not the world frame (a `base` other than the identity)."""
        return self.base_position != RobotModel.base_position or self.base_rotation != RobotModel.base_rotation

    def canonical(self) -> dict:
        """The digest's data; fields added later enter it only when set, so older robots keep their digest."""
        d = asdict(self)
        d.pop("digest")
        d.pop("units")
        d.pop("collision")
        if not self.mounted:
            d.pop("base_position")
            d.pop("base_rotation")
        for link in d["links"]:
            if link["effort"] == math.inf:
                link.pop("effort")
        return d


def rpy_matrix(r: float, p: float, y: float) -> np.ndarray:
    """X-Y-Z fixed angles (thesis C.1): R = Rz(y) Ry(p) Rx(r)."""
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def _shown(obj) -> str:
    r = repr(obj)
    return r if len(r) <= 40 else r[:37] + "..."


class _Reader:
    """Typed access to a decoded document; errors name the line (when known) and the field path."""

    def __init__(self, doc: Document):
        self.doc = doc

    def fail(self, path: tuple, problem: str):
        self.doc.fail(path, problem)

    def mapping(self, obj, path, allowed, optional=False) -> dict:
        if obj is None and optional:
            return {}
        if not isinstance(obj, dict):
            self.fail(path, f"expected a mapping, got {type(obj).__name__}")
        for k in obj:
            if k not in allowed:
                self.fail(path + (k,), f"unknown key (allowed: {', '.join(sorted(allowed))})")
        return obj

    def number(self, obj, path, *, scale=1.0, unit="", bound=None, minimum=None, positive=False,
               integer=False, required=True, default=None):
        """`obj` (written in `unit`) times `scale`, i.e. SI; `bound` is the plausible maximum of |SI value|."""
        if obj is None:
            if required:
                self.fail(path, "missing")
            return default
        if isinstance(obj, bool) or not isinstance(obj, (int, float)):
            self.fail(path, f"expected a number, got {_shown(obj)}")
        try:
            v = float(obj)
        except OverflowError:
            self.fail(path, "too large for a double")
        if not math.isfinite(v):
            self.fail(path, f"must be finite, got {obj!r}")
        if positive and v <= 0:
            self.fail(path, f"must be > 0, got {v:g}")
        if minimum is not None and v < minimum:
            self.fail(path, f"must be >= {minimum:g}, got {v:g}")
        if integer and v != int(v):
            self.fail(path, f"must be an integer, got {v:g}")
        if bound is not None and abs(v * scale) > bound[0]:
            self.fail(path, f"{v:g}{' ' + unit if unit else ''} is outside the plausible range "
                            f"(|value| <= {bound[0]:g}{' ' + bound[1] if bound[1] else ''})")
        return v * scale

    def vector(self, obj, path, n, **kw) -> tuple:
        if not isinstance(obj, (list, tuple)):
            self.fail(path, f"expected a list of {n} numbers, got {type(obj).__name__}")
        if len(obj) != n:
            self.fail(path, f"expected {n} numbers, got {len(obj)}")
        return tuple(self.number(v, path + (i,), **kw) for i, v in enumerate(obj))

    def choice(self, obj, path, options):
        if obj not in options:
            self.fail(path, f"must be one of {', '.join(options)}, got {_shown(obj)}")
        return obj

    def text(self, obj, path) -> str:
        if obj is None:
            return ""
        if not isinstance(obj, str):
            self.fail(path, f"expected text, got {type(obj).__name__}")
        if len(obj) > MAX_TEXT:
            self.fail(path, f"{len(obj)} characters, more than {MAX_TEXT}")
        return obj.strip()

    def identifier(self, obj, path) -> str:
        if not isinstance(obj, str) or not IDENTIFIER.fullmatch(obj):
            self.fail(path, f"must be a safe C identifier [a-z][a-z0-9_]* (max 32 chars), got {_shown(obj)}")
        return obj

    def table(self, obj, path, keys, cls):
        """A motor / interface / sensor block: numbers >= 0 within the plausible maxima of `keys`."""
        m = self.mapping(obj, path, set(keys))
        values = {}
        for k, (_, maximum) in keys.items():
            kw = dict(minimum=0.0, positive=k in _POSITIVE, integer=k in _BITS, bound=(maximum, ""))
            if k in ("max_force", "max_torque"):
                values[k] = self.vector(m[k], path + (k,), 3, **kw) if k in m else getattr(cls(), k)
            else:
                values[k] = self.number(m.get(k), path + (k,), required=False, default=getattr(cls, k), **kw)
        return cls(**values)


def _inertia_tensor(rd: _Reader, raw, path, convention, unit, scale) -> tuple:
    rd.mapping(raw, path, {"xx", "yy", "zz", "xy", "yz", "zx"})
    v = {k: rd.number(raw.get(k), path + (k,), scale=scale, unit=unit, bound=(MAX_INERTIA, "kg m^2"))
         for k in ("xx", "yy", "zz", "xy", "yz", "zx")}
    s = -1.0 if convention == "products" else 1.0
    tensor = np.array([[v["xx"], s * v["xy"], s * v["zx"]],
                       [s * v["xy"], v["yy"], s * v["yz"]],
                       [s * v["zx"], s * v["yz"], v["zz"]]])
    eig = np.linalg.eigvalsh(tensor)
    tol = max(1e-12, float(np.max(np.abs(eig))))
    if eig[0] < -1e-12 * tol:
        rd.fail(path, f"inertia tensor is not positive semi-definite (principal moments "
                      f"{', '.join(f'{e:.6g}' for e in eig)})")
    if eig[0] + eig[1] < eig[2] - 1e-9 * tol:
        rd.fail(path, f"principal moments {', '.join(f'{e:.6g}' for e in eig)} break the triangle inequality "
                      f"(I1 + I2 >= I3)")
    return tuple(tuple(float(x) for x in row) for row in tensor)


def _parse_link(rd: _Reader, raw, i, inertia_convention, units, length, angle) -> Link:
    """Link i; `length` and `angle`: the number() keywords of a length / angle in the file's units."""
    path = ("links", i)
    rd.mapping(raw, path, LINK_KEYS)
    name = rd.identifier(raw.get("name", f"link{i + 1}"), path + ("name",))
    joint = rd.choice(raw.get("joint"), path + ("joint",), ("revolute", "prismatic"))
    dh = rd.mapping(raw.get("dh"), path + ("dh",), {"alpha", "a", "d", "theta"})
    alpha = rd.number(dh.get("alpha"), path + ("dh", "alpha"), **angle)
    a = rd.number(dh.get("a"), path + ("dh", "a"), **length)
    d = rd.number(dh.get("d", 0.0), path + ("dh", "d"), **length)
    theta = rd.number(dh.get("theta", 0.0), path + ("dh", "theta"), **angle)
    travel = angle if joint == "revolute" else length
    lim = rd.mapping(raw.get("limits"), path + ("limits",), {"lower", "upper", "velocity", "effort"}, optional=True)
    lower = rd.number(lim.get("lower"), path + ("limits", "lower"), required=False, default=-math.inf, **travel)
    upper = rd.number(lim.get("upper"), path + ("limits", "upper"), required=False, default=math.inf, **travel)
    vel = rd.number(lim.get("velocity"), path + ("limits", "velocity"), required=False, positive=True,
                    default=math.inf, **{**travel, "bound": (MAX_VELOCITY, travel["bound"][1] + "/s")})
    effort = rd.number(lim.get("effort"), path + ("limits", "effort"), required=False, positive=True,
                       default=math.inf, bound=(MAX_EFFORT, "N m or N"))
    if lower >= upper:
        rd.fail(path + ("limits",), f"lower ({lower:g}) must be below upper ({upper:g})")
    mass = rd.number(raw.get("mass"), path + ("mass",), minimum=0.0, scale=MASS_UNITS[units["mass"]],
                     unit=units["mass"], bound=(MAX_MASS, "kg"))
    com = rd.vector(raw.get("com"), path + ("com",), 3, scale=LENGTH_UNITS[units["com"]], unit=units["com"],
                    bound=(MAX_LENGTH, "m"))
    inertia = _inertia_tensor(rd, raw.get("inertia"), path + ("inertia",), inertia_convention,
                              units["inertia"], INERTIA_UNITS[units["inertia"]])
    motor = Motor() if raw.get("motor") is None else rd.table(raw["motor"], path + ("motor",), MOTOR_KEYS, Motor)
    return Link(name, joint, alpha, a, d, theta, mass, com, inertia, lower, upper, vel, effort, motor)


def _check_com(rd: _Reader, links, tool_position):
    """Refuse a centre of mass implausibly far for the arm's size (a CoM written in mm, read as m)."""
    reach = (sum(abs(l.a) + abs(l.d) for l in links) + math.hypot(*tool_position)
             + sum(max((abs(x) for x in (l.lower, l.upper) if math.isfinite(x)), default=0.0)
                   for l in links if not l.revolute))
    limit = COM_REACH_FACTOR * reach + 1.0
    for i, l in enumerate(links):
        r = math.hypot(*l.com)
        if r > limit:
            rd.fail(("links", i, "com"), f"{r:.4g} m from the frame origin, more than {COM_REACH_FACTOR:g} x the "
                                         f"arm's reach ({reach:.3g} m) + 1 m: if it is not in metres, state its "
                                         f"unit as units.com ({', '.join(LENGTH_UNITS)})")


def parse(data, source: str = "<robot>") -> RobotModel:
    """Validate a decoded document and return the SI model (raises RdmInputError). `data` is a
    yamlsafe Document (errors then name the line) or plain data (errors name the field only)."""
    doc = data if isinstance(data, Document) else Document(data, {}, source)
    rd, data = _Reader(doc), doc.data
    rd.mapping(data, (), TOP_KEYS)
    name = rd.identifier(data.get("name"), ("name",))
    description = rd.text(data.get("description"), ("description",))
    reference = rd.text(data.get("source"), ("source",))
    convention = rd.choice(data.get("convention"), ("convention",), ("modified", "standard"))
    written = rd.mapping(data.get("units"), ("units",), set(UNITS), optional=True)
    units = {q: rd.choice(written.get(q, DEFAULT_UNITS[q]), ("units", q), tuple(UNITS[q])) for q in UNITS}
    length = dict(scale=LENGTH_UNITS[units["length"]], unit=units["length"], bound=(MAX_LENGTH, "m"))
    angle = dict(scale=ANGLE_UNITS[units["angle"]], unit=units["angle"], bound=(MAX_ANGLE, "rad"))
    inertia_convention = rd.choice(data.get("inertia_convention"), ("inertia_convention",), ("products", "tensor"))
    gravity = rd.vector(data.get("gravity", [0.0, 0.0, -9.81]), ("gravity",), 3, bound=(MAX_GRAVITY, "m/s^2"))
    tool = rd.mapping(data.get("tool"), ("tool",), {"position", "rpy"}, optional=True)
    tool_p = rd.vector(tool.get("position", [0, 0, 0]), ("tool", "position"), 3, **length)
    tool_rpy = rd.vector(tool.get("rpy", [0, 0, 0]), ("tool", "rpy"), 3, **angle)
    tool_R = tuple(tuple(float(x) for x in row) for row in rpy_matrix(*tool_rpy))
    base = rd.mapping(data.get("base"), ("base",), {"position", "rpy"}, optional=True)
    base_p = rd.vector(base.get("position", [0, 0, 0]), ("base", "position"), 3, **length)
    base_rpy = rd.vector(base.get("rpy", [0, 0, 0]), ("base", "rpy"), 3, **angle)
    base_R = tuple(tuple(float(x) for x in row) for row in rpy_matrix(*base_rpy))
    links_raw = data.get("links")
    if not isinstance(links_raw, list) or not links_raw:
        rd.fail(("links",), "expected a non-empty list of links")
    links = tuple(_parse_link(rd, raw, i, inertia_convention, units, length, angle)
                  for i, raw in enumerate(links_raw))
    names = [l.name for l in links]
    if len(set(names)) != len(names):
        rd.fail(("links",), "link names must be unique")
    if all(l.mass == 0 for l in links):
        rd.fail(("links",), "total mass is zero")
    _check_com(rd, links, tool_p)
    iface = Interface()
    if data.get("interface") is not None:
        iface = rd.table(data["interface"], ("interface",), INTERFACE_KEYS, Interface)
    sensor = ForceSensor()
    if data.get("force_sensor") is not None:
        sensor = rd.table(data["force_sensor"], ("force_sensor",), SENSOR_KEYS, ForceSensor)
    geometry = collision.parse(rd, data.get("collision"), [l.name for l in links], length)
    if geometry is not None and (base_R != RobotModel.base_rotation or any(base_p)):
        geometry = _mount_base_primitives(geometry, np.array(base_R), np.array(base_p))
    model = RobotModel(name, convention, links, gravity, tool_p, tool_R, tuple(map(float, base_p)), base_R, iface,
                       sensor, description, reference, tuple(units.items()), geometry)
    digest = hashlib.sha256(json.dumps(model.canonical(), sort_keys=True, default=repr).encode()).hexdigest()
    return dataclasses.replace(model, digest=digest)


def _mount_base_primitives(geometry, R, p):
    """The base body's collision primitives (written in frame {0}) in the world: the runtime places the
    base body at the world frame, and every other body's frame is in the world already (a mounted robot's
    link frames are world frames)."""
    moved = tuple(dataclasses.replace(x, p0=tuple(map(float, R @ x.p0 + p)), p1=tuple(map(float, R @ x.p1 + p)))
                  if x.body == "base" else x for x in geometry.primitives)
    return dataclasses.replace(geometry, primitives=moved)


def load_model(path) -> RobotModel:
    """Read and validate a robot YAML file (rdm.yamlsafe: errors name the line and the field)."""
    return parse(load(path))


def rpy_angles(R) -> tuple:
    """X-Y-Z fixed angles (r, p, y) of a rotation matrix, the inverse of `rpy_matrix` (p in [-pi/2, pi/2];
    at p = +-pi/2 the roll is set to 0)."""
    R = np.asarray(R, float)
    p = math.atan2(-R[2, 0], math.hypot(R[0, 0], R[1, 0]))
    if math.hypot(R[0, 0], R[1, 0]) < 1e-12:
        return 0.0, p, math.atan2(-R[0, 1], R[1, 1])
    return math.atan2(R[2, 1], R[2, 2]), p, math.atan2(R[1, 0], R[0, 0])


def _mounting(model: RobotModel) -> str:
    if not model.mounted:
        return "world frame"
    rpy = [round(math.degrees(x), 4) for x in rpy_angles(model.base_rotation)]
    return f"p = {[round(x, 6) for x in model.base_position]} m, rpy = {rpy} deg (outputs in world axes)"


def summary(model: RobotModel) -> str:
    """Human summary printed by `rdm check`."""
    from .checks import singular_reasons     # the check runs the derivation, which imports this module
    zero = []
    for l in model.links:
        for nm, v in (("mass", l.mass), ("com", any(l.com)), ("inertia", any(any(r) for r in l.inertia)),
                      ("rotor_inertia", l.motor.rotor_inertia),
                      ("friction", l.motor.coulomb or l.motor.viscous or l.motor.stiction)):
            if not v:
                zero.append(f"{l.name}.{nm}")
    joints = "".join("R" if l.revolute else "P" for l in model.links)
    units = ", ".join(f"{q} {u}" for q, u in model.units)
    lines = [f"robot        {model.name}",
             f"dof          {model.dof} ({joints})",
             f"convention   {model.convention} DH",
             f"units        {units} (motor, interface, sensor data and gravity: SI)",
             f"total mass   {model.total_mass:.3f} kg",
             f"gravity      {list(model.gravity)} m/s^2",
             f"tool         p = {[round(x, 6) for x in model.tool_position]} m",
             f"base         {_mounting(model)}",
             f"zero params  {', '.join(zero) if zero else 'none'}",
             f"collision    {model.collision.summary() if model.collision else 'none'}",
             f"digest       {model.digest[:16]}"]
    lines += [f"warning      {', '.join(names)}: {reason}: M(q) is singular, "
              "forward_dynamics and forward_dynamics_derivatives are not generated"
              for reason, names in singular_reasons(model).items()]
    return "\n".join(lines)

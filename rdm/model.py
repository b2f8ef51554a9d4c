"""Robot description: parse and validate a YAML file into a frozen, SI-unit `RobotModel`.

Schema (every key is checked; unknown keys are errors)::

    name: rediestro                  # C identifier: [a-z][a-z0-9_]*, used for symbols and paths
    convention: modified             # 'modified' (Craig: alpha_{i-1}, a_{i-1}, d_i, theta_i) or 'standard'
    units: {length: mm, angle: deg}  # units of dh, tool.position, joint limits; inertial data is SI
    gravity: [0, 0, -9.81]           # m/s^2, base axes
    inertia_convention: products     # 'products': xy,yz,zx are products of inertia (tensor has -xy,
                                     #   Table B-4); 'tensor': they are the tensor entries themselves
    tool: {position: [..], rpy: [..]}  # tool frame in the last joint frame, X-Y-Z fixed angles
    links:
      - joint: revolute | prismatic
        dh: {alpha: .., a: .., d: .., theta: ..}   # theta (revolute) / d (prismatic) is the offset
        limits: {lower: .., upper: .., velocity: ..} # optional; velocity in units/s
        mass: kg
        com: [x, y, z]                  # m, in frame {i}
        inertia: {xx, yy, zz, xy, yz, zx}  # kg m^2 about the centre of mass, axes of frame {i}
        motor: {...}                    # optional: see MOTOR_KEYS
    interface: {...}                    # optional: see INTERFACE_KEYS
    force_sensor: {...}                 # optional: see SENSOR_KEYS
"""
from __future__ import annotations

import hashlib
import json
import math
import re
from dataclasses import asdict, dataclass, field

import numpy as np
import yaml

from .errors import RdmInputError, read_text, yaml_error

IDENTIFIER = re.compile(r"^[a-z][a-z0-9_]{0,31}$")
LENGTH_UNITS = {"m": 1.0, "mm": 1e-3, "cm": 1e-2, "in": 0.0254}
ANGLE_UNITS = {"rad": 1.0, "deg": math.pi / 180.0}
MOTOR_KEYS = {
    "encoder_ppr": "encoder resolution, pulses per motor revolution (Table B-5)",
    "quadrature": "encoder quadrature multiplier (Table B-5 note a)",
    "gear_ratio": "gear ratio (Table B-5)",
    "torque_constant": "Nm/A at the output shaft (Table B-5)",
    "max_current": "A, motor maximum input current (Table B-5)",
    "rotor_inertia": "kg m^2 at the output shaft, enters M as armature (Table B-5)",
    "coulomb": "Nm, Coulomb friction (Table B-5)",
    "stiction": "Nm, breakaway friction (Table B-5)",
    "viscous": "Nm s/rad, viscous friction (Table B-5)",
}
INTERFACE_KEYS = {
    "encoder_bits": "encoder interface card resolution, bits (Table B-6)",
    "amplifier_gain": "current amplifier gain A/V (Table B-6)",
    "amplifier_max_current": "A (Table B-6)",
    "dac_bits": "DAC resolution, bits (Table B-6)",
    "dac_max_voltage": "V (Table B-6)",
}
SENSOR_KEYS = {
    "adc_bits": "receiver card resolution, bits (Table B-6)",
    "max_force": "N, per axis [fx, fy, fz] (Table B-6)",
    "max_torque": "Nm, per axis [mx, my, mz] (Table B-6)",
}
TOP_KEYS = {"name", "description", "source", "convention", "units", "gravity", "inertia_convention",
            "tool", "links", "interface", "force_sensor"}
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
    interface: Interface = field(default_factory=Interface)
    force_sensor: ForceSensor = field(default_factory=ForceSensor)
    description: str = ""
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

    def canonical(self) -> dict:
        d = asdict(self)
        d.pop("digest")
        return d


def rpy_matrix(r: float, p: float, y: float) -> np.ndarray:
    """X-Y-Z fixed angles (thesis C.1): R = Rz(y) Ry(p) Rx(r)."""
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


class _Reader:
    """Typed access to a YAML mapping that reports errors by dotted field path."""

    def __init__(self, source: str):
        self.source = source

    def fail(self, fld: str, problem: str):
        raise RdmInputError(fld, problem, self.source)

    def mapping(self, obj, fld, allowed):
        if not isinstance(obj, dict):
            self.fail(fld, f"expected a mapping, got {type(obj).__name__}")
        for k in obj:
            if k not in allowed:
                self.fail(f"{fld}.{k}" if fld else str(k), f"unknown key (allowed: {', '.join(sorted(allowed))})")
        return obj

    def number(self, obj, fld, *, minimum=None, positive=False, required=True, default=None):
        if obj is None:
            if required:
                self.fail(fld, "missing")
            return default
        if isinstance(obj, bool) or not isinstance(obj, (int, float)):
            self.fail(fld, f"expected a number, got {obj!r}")
        v = float(obj)
        if not math.isfinite(v):
            self.fail(fld, f"must be finite, got {obj!r}")
        if positive and v <= 0:
            self.fail(fld, f"must be > 0, got {v:g}")
        if minimum is not None and v < minimum:
            self.fail(fld, f"must be >= {minimum:g}, got {v:g}")
        return v

    def vector(self, obj, fld, n, **kw):
        if not isinstance(obj, (list, tuple)):
            self.fail(fld, f"expected a list of {n} numbers, got {type(obj).__name__}")
        if len(obj) != n:
            self.fail(fld, f"expected {n} numbers, got {len(obj)}")
        return tuple(self.number(v, f"{fld}[{i}]", **kw) for i, v in enumerate(obj))

    def choice(self, obj, fld, options):
        if obj not in options:
            self.fail(fld, f"must be one of {', '.join(options)}, got {obj!r}")
        return obj


def _inertia_tensor(rd: _Reader, raw, fld, convention) -> tuple:
    rd.mapping(raw, fld, {"xx", "yy", "zz", "xy", "yz", "zx"})
    v = {k: rd.number(raw.get(k), f"{fld}.{k}") for k in ("xx", "yy", "zz", "xy", "yz", "zx")}
    s = -1.0 if convention == "products" else 1.0
    tensor = np.array([[v["xx"], s * v["xy"], s * v["zx"]],
                       [s * v["xy"], v["yy"], s * v["yz"]],
                       [s * v["zx"], s * v["yz"], v["zz"]]])
    eig = np.linalg.eigvalsh(tensor)
    scale = max(1e-12, float(np.max(np.abs(eig))))
    if eig[0] < -1e-12 * scale:
        rd.fail(fld, f"inertia tensor is not positive semi-definite (principal moments {', '.join(f'{e:.6g}' for e in eig)})")
    if eig[0] + eig[1] < eig[2] - 1e-9 * scale:
        rd.fail(fld, f"principal moments {', '.join(f'{e:.6g}' for e in eig)} break the triangle inequality "
                     f"(I1 + I2 >= I3)")
    return tuple(tuple(float(x) for x in row) for row in tensor)


def _parse_link(rd: _Reader, raw, i, inertia_convention, lscale, ascale) -> Link:
    fld = f"links[{i}]"
    rd.mapping(raw, fld, LINK_KEYS)
    name = raw.get("name", f"link{i + 1}")
    if not isinstance(name, str) or not IDENTIFIER.match(name):
        rd.fail(f"{fld}.name", f"must be an identifier [a-z][a-z0-9_]*, got {name!r}")
    joint = rd.choice(raw.get("joint"), f"{fld}.joint", ("revolute", "prismatic"))
    dh = rd.mapping(raw.get("dh"), f"{fld}.dh", {"alpha", "a", "d", "theta"})
    alpha = rd.number(dh.get("alpha"), f"{fld}.dh.alpha") * ascale
    a = rd.number(dh.get("a"), f"{fld}.dh.a") * lscale
    d = rd.number(dh.get("d", 0.0), f"{fld}.dh.d") * lscale
    theta = rd.number(dh.get("theta", 0.0), f"{fld}.dh.theta") * ascale
    qscale = ascale if joint == "revolute" else lscale
    lim = rd.mapping(raw.get("limits", {}) or {}, f"{fld}.limits", {"lower", "upper", "velocity"})
    lower = rd.number(lim.get("lower"), f"{fld}.limits.lower", required=False, default=-math.inf / qscale) * qscale
    upper = rd.number(lim.get("upper"), f"{fld}.limits.upper", required=False, default=math.inf / qscale) * qscale
    vel = rd.number(lim.get("velocity"), f"{fld}.limits.velocity", required=False, positive=True,
                    default=math.inf) * qscale
    if lower >= upper:
        rd.fail(f"{fld}.limits", f"lower ({lower:g}) must be below upper ({upper:g})")
    mass = rd.number(raw.get("mass"), f"{fld}.mass", minimum=0.0)
    com = rd.vector(raw.get("com"), f"{fld}.com", 3)
    inertia = _inertia_tensor(rd, raw.get("inertia"), f"{fld}.inertia", inertia_convention)
    motor = Motor()
    if raw.get("motor") is not None:
        m = rd.mapping(raw["motor"], f"{fld}.motor", set(MOTOR_KEYS))
        motor = Motor(**{k: rd.number(m.get(k), f"{fld}.motor.{k}", minimum=0.0, required=False,
                                      default=getattr(Motor, k)) for k in MOTOR_KEYS})
        if motor.gear_ratio <= 0:
            rd.fail(f"{fld}.motor.gear_ratio", "must be > 0")
    return Link(name, joint, alpha, a, d, theta, mass, com, inertia, lower, upper, vel, motor)


def parse(data, source: str = "<robot>") -> RobotModel:
    """Validate a decoded YAML document and return the SI model (raises RdmInputError)."""
    rd = _Reader(source)
    rd.mapping(data, "", TOP_KEYS)
    name = data.get("name")
    if not isinstance(name, str) or not IDENTIFIER.match(name):
        rd.fail("name", f"must be a safe C identifier [a-z][a-z0-9_]* (max 32 chars), got {name!r}")
    convention = rd.choice(data.get("convention"), "convention", ("modified", "standard"))
    units = rd.mapping(data.get("units", {}) or {}, "units", {"length", "angle"})
    lscale = LENGTH_UNITS[rd.choice(units.get("length", "m"), "units.length", tuple(LENGTH_UNITS))]
    ascale = ANGLE_UNITS[rd.choice(units.get("angle", "rad"), "units.angle", tuple(ANGLE_UNITS))]
    inertia_convention = rd.choice(data.get("inertia_convention"), "inertia_convention", ("products", "tensor"))
    gravity = rd.vector(data.get("gravity", [0.0, 0.0, -9.81]), "gravity", 3)
    tool = rd.mapping(data.get("tool", {}) or {}, "tool", {"position", "rpy"})
    tool_p = tuple(x * lscale for x in rd.vector(tool.get("position", [0, 0, 0]), "tool.position", 3))
    tool_rpy = tuple(x * ascale for x in rd.vector(tool.get("rpy", [0, 0, 0]), "tool.rpy", 3))
    tool_R = tuple(tuple(float(x) for x in row) for row in rpy_matrix(*tool_rpy))
    links_raw = data.get("links")
    if not isinstance(links_raw, list) or not links_raw:
        rd.fail("links", "expected a non-empty list of links")
    links = tuple(_parse_link(rd, raw, i, inertia_convention, lscale, ascale)
                  for i, raw in enumerate(links_raw))
    names = [l.name for l in links]
    if len(set(names)) != len(names):
        rd.fail("links", "link names must be unique")
    if all(l.mass == 0 for l in links):
        rd.fail("links", "total mass is zero")
    iface = Interface()
    if data.get("interface") is not None:
        m = rd.mapping(data["interface"], "interface", set(INTERFACE_KEYS))
        iface = Interface(**{k: rd.number(m.get(k), f"interface.{k}", minimum=0.0, required=False,
                                          default=getattr(Interface, k)) for k in INTERFACE_KEYS})
    sensor = ForceSensor()
    if data.get("force_sensor") is not None:
        m = rd.mapping(data["force_sensor"], "force_sensor", set(SENSOR_KEYS))
        sensor = ForceSensor(
            adc_bits=rd.number(m.get("adc_bits"), "force_sensor.adc_bits", minimum=0, required=False, default=0),
            max_force=rd.vector(m.get("max_force", [math.inf] * 3), "force_sensor.max_force", 3, positive=True)
            if "max_force" in m else (math.inf,) * 3,
            max_torque=rd.vector(m.get("max_torque"), "force_sensor.max_torque", 3, positive=True)
            if "max_torque" in m else (math.inf,) * 3)
    description = str(data.get("description", "")).strip()
    model = RobotModel(name, convention, links, gravity, tool_p, tool_R, iface, sensor, description)
    digest = hashlib.sha256(json.dumps(model.canonical(), sort_keys=True, default=repr).encode()).hexdigest()
    return RobotModel(name, convention, links, gravity, tool_p, tool_R, iface, sensor, description, digest)


def load_model(path) -> RobotModel:
    """Read and validate a robot YAML file."""
    text = read_text(path)
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as e:
        raise yaml_error(e, str(path)) from None
    return parse(data, str(path))


def summary(model: RobotModel) -> str:
    """Human summary printed by `rdm check`."""
    zero = []
    for i, l in enumerate(model.links):
        for nm, v in (("mass", l.mass), ("com", any(l.com)), ("inertia", any(any(r) for r in l.inertia)),
                      ("rotor_inertia", l.motor.rotor_inertia),
                      ("friction", l.motor.coulomb or l.motor.viscous or l.motor.stiction)):
            if not v:
                zero.append(f"{l.name}.{nm}")
    joints = "".join("R" if l.revolute else "P" for l in model.links)
    lines = [f"robot        {model.name}",
             f"dof          {model.dof} ({joints})",
             f"convention   {model.convention} DH",
             f"total mass   {model.total_mass:.3f} kg",
             f"gravity      {list(model.gravity)} m/s^2",
             f"tool         p = {[round(x, 6) for x in model.tool_position]} m",
             f"zero params  {', '.join(zero) if zero else 'none'}",
             f"digest       {model.digest[:16]}"]
    return "\n".join(lines)

"""Obstacles of a collision-avoidance scenario (thesis Sec. 3.3.3, THESIS-SPEC §A.4): spheres, cylinders
(flat ends) or capsules in the base frame, each with its surface of influence (SOI), static or moving
along a scripted path. The C loop (csrc/ca.c, `ca_obstacle`) evaluates the same motion.

A scenario lists them under `obstacles:` (lengths in the scenario's unit, mm by default; times in s)::

    obstacles:
      - name: ball
        sphere: {center: [600, 200, 900], radius: 60}
        soi: 160                     # SOI radius (>= radius): rows act while gap < soi - radius
        path: {knots: [[0, [0, 0, 0]], [2, [0, -300, 0]]]}     # piecewise-linear displacement
      - name: post
        cylinder: {p0: [400, -200, 0], p1: [400, -200, 1200], radius: 40}
        soi: 120
        path: {amplitude: [0, 200, 0], frequency_hz: 0.5, phase_deg: 0}

The displacement d(t) is the piecewise-linear interpolation of the knots (held before the first and
after the last; velocity = the segment's slope, acceleration 0) plus amplitude sin(2 pi f t + phase)
per axis (a path may give both). Bad values raise RdmInputError naming the field, e.g.
`obstacles[1].soi: must be >= radius (40 mm)`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rdm.collision import MIN_AXIS
from rdm.yamlsafe import Document

from .geometry import Capsule, Cylinder, Sphere
from .layout import enum
from .yamlio import Fields, check_number

KINDS = ("sphere", "cylinder", "capsule")
LIMITS = enum("ca_limits")
UNIT_NAMES = {0.001: "mm", 1.0: "m"}


@dataclass(frozen=True)
class Obstacle:
    name: str
    kind: str                 # 'sphere' | 'cylinder' | 'capsule'
    p0: tuple                 # m, base frame, at displacement 0 (a sphere: its centre)
    p1: tuple                 # the other axis end (= p0 for a sphere)
    radius: float             # m
    soi: float                # m, SOI radius (>= radius)
    knots_t: tuple = ()       # s, strictly increasing
    knots_x: tuple = ()       # m, displacement (3,) at each knot
    amp: tuple = (0.0, 0.0, 0.0)   # m, sinusoid amplitude per axis
    omega: float = 0.0        # rad/s
    phase: float = 0.0        # rad

    def motion(self, t: float):
        """(d, v, a): displacement, velocity, acceleration at t (the module docstring)."""
        d, v, a = np.zeros(3), np.zeros(3), np.zeros(3)
        kt, kx = self.knots_t, np.asarray(self.knots_x, float).reshape(-1, 3)
        if len(kt) == 1 or (len(kt) > 1 and t < kt[0]):
            d = kx[0].copy()
        elif len(kt) > 1 and t >= kt[-1]:
            d = kx[-1].copy()
        elif len(kt) > 1:
            j = int(np.searchsorted(kt, t, side="right")) - 1
            s = (t - kt[j]) / (kt[j + 1] - kt[j])
            d = kx[j] + s * (kx[j + 1] - kx[j])
            v = (kx[j + 1] - kx[j]) / (kt[j + 1] - kt[j])
        phi = self.omega * t + self.phase
        amp = np.asarray(self.amp, float)
        return d + amp * math.sin(phi), v + amp * self.omega * math.cos(phi), a - amp * self.omega ** 2 * math.sin(phi)

    def at(self, t: float):
        """(p0, p1, velocity, acceleration) at t, base frame, m."""
        d, v, a = self.motion(t)
        return np.asarray(self.p0) + d, np.asarray(self.p1) + d, v, a

    def shape(self, t: float):
        """The runtime.geometry shape of the real obstacle at t."""
        p0, p1, _, _ = self.at(t)
        if self.kind == "sphere":
            return Sphere(p0, self.radius)
        return (Cylinder if self.kind == "cylinder" else Capsule)(p0, p1, self.radius)


def parse(raw_list, source: str, length_unit: float = 0.001, doc: Document | None = None,
          path: tuple = ("obstacles",)) -> tuple:
    """The Obstacle tuple of a scenario's `obstacles:` list (None: none). `length_unit`: metres per
    unit of the file's lengths; `doc`: the scenario's Document when there is one (errors then name the
    line), `path` where the list is in it."""
    if doc is None:
        data = raw_list
        for key in reversed(path):
            data = {key: data}
        doc = Document(data, {}, source)
    if raw_list is None:
        return ()
    if not isinstance(raw_list, list):
        doc.fail(path, f"expected a list of obstacles, got {type(raw_list).__name__}")
    if len(raw_list) > LIMITS["CA_MAX_OBS"]:
        doc.fail(path, f"at most {LIMITS['CA_MAX_OBS']} obstacles, got {len(raw_list)}")
    unit = UNIT_NAMES.get(length_unit, f"x {length_unit:g} m")
    out, names = [], set()
    for i in range(len(raw_list)):
        ob = _obstacle(Fields(doc, path + (i,), {"name", "soi", "path", *KINDS}, ("soi",)), i, length_unit, unit)
        if ob.name in names:
            doc.fail(path + (i, "name"), f"duplicate obstacle name {ob.name!r}")
        names.add(ob.name)
        out.append(ob)
    return tuple(out)


def _obstacle(f: Fields, i: int, scale: float, unit: str) -> Obstacle:
    name = f.string("name", f"obstacle{i}")
    kinds = [k for k in KINDS if f.has(k)]
    if len(kinds) != 1:
        f.fail(None, f"give exactly one of {', '.join(KINDS)}")
    kind = kinds[0]
    if kind == "sphere":
        g = f.sub(kind, {"center", "radius"}, ("center", "radius"))
        p0 = p1 = tuple(np.array(g.vector("center", 3)) * scale)
    else:
        g = f.sub(kind, {"p0", "p1", "radius"}, ("p0", "p1", "radius"))
        p0, p1 = (tuple(np.array(g.vector(k, 3)) * scale) for k in ("p0", "p1"))
        if not np.linalg.norm(np.subtract(p1, p0)) >= MIN_AXIS:
            g.fail("p1", f"zero-length axis (p1 equals p0 within {MIN_AXIS * 1e3:g} mm)")
    r_raw = g.number("radius", minimum=0.0)
    soi_raw = f.number("soi", minimum=0.0)
    if soi_raw < r_raw:
        f.fail("soi", f"must be >= radius ({r_raw:g} {unit}), got {soi_raw:g}")
    knots_t, knots_x, amp, omega, phase = (), (), (0.0, 0.0, 0.0), 0.0, 0.0
    if f.has("path"):
        p = f.sub("path", {"knots", "amplitude", "frequency_hz", "phase_deg"})
        if not (p.has("knots") or p.has("amplitude")):
            p.fail(None, "give knots and/or amplitude (with frequency_hz)")
        if p.has("knots"):
            knots_t, knots_x = _knots(p, scale)
        if p.has("amplitude"):
            amp = tuple(np.array(p.vector("amplitude", 3)) * scale)
            omega = 2.0 * math.pi * p.number("frequency_hz", minimum=0.0)
            phase = math.radians(p.number("phase_deg", 0.0))
        elif p.has("frequency_hz") or p.has("phase_deg"):
            p.fail("amplitude", "missing (frequency_hz and phase_deg belong to a sinusoid)")
    return Obstacle(name, kind, p0, p1, r_raw * scale, soi_raw * scale, knots_t, knots_x, amp, omega, phase)


def _knots(p: Fields, scale: float):
    raw, where = p.obj["knots"], p.path + ("knots",)
    if not isinstance(raw, list) or not raw:
        p.fail("knots", "expected a list of [time_s, [x, y, z]]")
    if len(raw) > LIMITS["CA_MAX_KNOTS"]:
        p.fail("knots", f"at most {LIMITS['CA_MAX_KNOTS']} knots, got {len(raw)}")
    ts, xs = [], []
    for j, k in enumerate(raw):
        if not (isinstance(k, list) and len(k) == 2 and isinstance(k[1], list) and len(k[1]) == 3):
            p.doc.fail(where + (j,), "expected [time_s, [x, y, z]]")
        t = check_number(k[0], lambda m: p.doc.fail(where + (j, 0), m))
        if ts and not t > ts[-1]:
            p.doc.fail(where + (j, 0), f"knot times must increase ({t:g} s after {ts[-1]:g} s)")
        ts.append(t)
        xs.append(tuple(check_number(x, lambda m, a=a: p.doc.fail(where + (j, 1, a), m)) * scale
                        for a, x in enumerate(k[1])))
    return tuple(ts), tuple(xs)

"""Closest points between convex primitives: the stable Python API of csrc/geometry.c (issue 9).

    from runtime.geometry import Sphere, Capsule, Cylinder, closest
    d, pa, pb = closest(Capsule([0, 0, 0], [1, 0, 0], 0.1), Cylinder([0.5, 0.3, -1], [0.5, 0.3, 1], 0.05))

`Sphere(center, radius)`, `Capsule(p0, p1, radius)`, `Cylinder(p0, p1, radius)` (flat ends); lengths in
any one unit (the robots use metres). `closest(a, b) -> (distance, point_on_a, point_on_b)`: distance
signed, <= 0 when they overlap (the penetration depth for sphere/capsule pairs and sphere-cylinder;
for other overlapping cylinder pairs a negative value, see geometry.c); the points are on the surfaces.
`closest_full(a, b)` also gives the critical direction u (unit, a -> b) and the branch that answered;
`closest_many(pairs)` evaluates many pairs in one C call (arrays).
Bad input (negative radius, zero-length axis, NaN or infinity, wrong shape) raises
rdm.errors.RdmInputError with a one-line message.

The C is plain C99 for the control loop to compile (rt.c does not include it yet); here it is built
once per source digest by runtime.core.build_module (the build rt.c gets: cffi in a child process,
assembled, manifest, installed and pruned the toolchain's way) into generated/.runtime-geometry/
geometry-<key>/ of the source checkout (the user's cache when rdm is installed as a package).
"""
from __future__ import annotations

import hashlib
import math
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from rdm.build import CFLAGS
from rdm.errors import RdmInputError

from .core import build_module

CSRC = Path(__file__).parent / "csrc"
SOURCES = ("geometry.c", "geometry.h")
SPHERE, CAPSULE, CYLINDER = 0, 1, 2
METHODS = ("segments", "point-cylinder", "lateral", "gjk", "overlap-line", "overlap-dirs", "rim")
_BY_FLAGS: dict = {}


def _vec(name: str, v) -> np.ndarray:
    try:
        a = np.asarray(v, dtype=float)
    except (TypeError, ValueError):
        raise RdmInputError(name, "must be 3 numbers") from None
    if a.shape != (3,):
        raise RdmInputError(name, f"must be 3 numbers, got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise RdmInputError(name, "must be finite (no NaN or infinity)")
    return a


def _radius(name: str, r) -> float:
    try:
        r = float(r)
    except (TypeError, ValueError):
        raise RdmInputError(name, "must be a number") from None
    if not math.isfinite(r):
        raise RdmInputError(name, "must be finite (no NaN or infinity)")
    if r < 0:
        raise RdmInputError(name, f"must not be negative, got {r}")
    return r


def _axis(kind: str, p0: np.ndarray, p1: np.ndarray):
    if not np.linalg.norm(p1 - p0) > 0:
        raise RdmInputError(f"{kind}.p1", "zero-length axis (p1 equals p0); use a Sphere")


def _freeze(shape, p0: np.ndarray, p1: np.ndarray, r: float) -> np.ndarray:
    """Store the C's row [p0, p1, r] on `shape` once, read-only (the points are views into it)."""
    row = np.concatenate((p0, p1, (r,)))
    row.flags.writeable = False
    object.__setattr__(shape, "_row", row)
    return row


@dataclass(frozen=True, eq=False)
class Sphere:
    center: np.ndarray
    radius: float
    kind = SPHERE

    def __init__(self, center, radius):
        c = _vec("sphere.center", center)
        object.__setattr__(self, "center", _freeze(self, c, c, _radius("sphere.radius", radius))[:3])
        object.__setattr__(self, "radius", float(self._row[6]))


@dataclass(frozen=True, eq=False)
class Capsule:
    p0: np.ndarray
    p1: np.ndarray
    radius: float
    kind = CAPSULE

    def __init__(self, p0, p1, radius):
        name = type(self).__name__.lower()
        row = _freeze(self, _vec(f"{name}.p0", p0), _vec(f"{name}.p1", p1), _radius(f"{name}.radius", radius))
        object.__setattr__(self, "p0", row[:3])
        object.__setattr__(self, "p1", row[3:6])
        object.__setattr__(self, "radius", float(row[6]))
        _axis(name, self.p0, self.p1)


@dataclass(frozen=True, eq=False, init=False)
class Cylinder(Capsule):
    """Flat-ended cylinder: axis p0-p1, radius."""
    kind = CYLINDER


_SHAPES = (Sphere, Capsule, Cylinder)


def _key(flags: list) -> str:
    h = hashlib.sha256()
    for blob in [(CSRC / f).read_bytes() for f in SOURCES] + [" ".join(flags).encode(), sys.version.encode()]:
        h.update(hashlib.sha256(blob).digest())
    return h.hexdigest()[:16]


def _root() -> Path:
    checkout = Path(__file__).resolve().parent.parent
    if (checkout / "pyproject.toml").is_file():
        return checkout / "generated" / ".runtime-geometry"
    from rdm.loader import user_cache
    return user_cache() / ".runtime-geometry"


def _cdef() -> str:
    text = (CSRC / "geometry.h").read_text()
    return "\n".join(l for l in text.splitlines() if not l.lstrip().startswith("#"))


def load(cflags=()):
    """The compiled geometry (a cffi module with .ffi and .lib), built once per source digest. Kept for
    the process after the first call (the digest reads and hashes the sources)."""
    mod = _BY_FLAGS.get(tuple(cflags))
    if mod is None:
        flags = CFLAGS + list(cflags)
        key = _key(flags)
        mod = _BY_FLAGS[tuple(cflags)] = build_module(
            _root(), "geometry", key, f"_rdm_geometry_{key}", {f: CSRC / f for f in SOURCES},
            '#include "geometry.h"\n', ["geometry.c"], _cdef(), flags)
    return mod


def _check(name: str, s):
    if not isinstance(s, _SHAPES):
        raise RdmInputError(name, f"must be a Sphere, Capsule or Cylinder, got {type(s).__name__}")


def closest_arrays(kind_a, a, kind_b, b):
    """The C on n pairs given as arrays: kinds (n,) ints, a and b (n, 7) [p0, p1, r] (a sphere: p0 = the
    centre). Not validated (use the classes for checked input). Returns (out (n, 10) [d, pa, pb, u],
    method (n,) ints)."""
    mod = load()
    ffi, lib = mod.ffi, mod.lib
    ka = np.ascontiguousarray(kind_a, dtype=np.intc)
    kb = np.ascontiguousarray(kind_b, dtype=np.intc)
    a = np.ascontiguousarray(a, dtype=float)
    b = np.ascontiguousarray(b, dtype=float)
    n = len(ka)
    if not (ka.shape == kb.shape == (n,) and a.shape == b.shape == (n, 7)):
        raise RdmInputError("pairs", f"kinds must be (n,) and shapes (n, 7), got {ka.shape}, {kb.shape}, "
                                     f"{a.shape}, {b.shape}")
    out = np.empty((n, 10))
    method = np.empty(n, dtype=np.intc)
    lib.geo_closest_n(n, ffi.cast("int *", ffi.from_buffer(ka)), ffi.cast("double *", ffi.from_buffer(a)),
                      ffi.cast("int *", ffi.from_buffer(kb)), ffi.cast("double *", ffi.from_buffer(b)),
                      ffi.cast("double *", ffi.from_buffer(out)), ffi.cast("int *", ffi.from_buffer(method)))
    return out, method


def closest_many(pairs):
    """[(a, b), ...] -> (distances (n,), pa (n, 3), pb (n, 3), u (n, 3))."""
    for i, (a, b) in enumerate(pairs):
        _check(f"pairs[{i}][0]", a)
        _check(f"pairs[{i}][1]", b)
    out, _ = closest_arrays([a.kind for a, _ in pairs], [a._row for a, _ in pairs],
                            [b.kind for _, b in pairs], [b._row for _, b in pairs])
    return out[:, 0], out[:, 1:4], out[:, 4:7], out[:, 7:10]


def _pair(a, b):
    """One checked pair straight from the shapes' stored rows: (out (10,) [d, pa, pb, u], method)."""
    _check("a", a)
    _check("b", b)
    mod = load()
    ffi = mod.ffi
    out = np.empty(10)
    kinds, method = ffi.new("int[2]", (a.kind, b.kind)), ffi.new("int *")
    mod.lib.geo_closest_n(1, kinds, ffi.from_buffer("double[]", a._row), kinds + 1,
                          ffi.from_buffer("double[]", b._row), ffi.from_buffer("double[]", out), method)
    return out, method[0]


def closest_full(a, b) -> dict:
    """{'distance', 'point_a', 'point_b', 'direction' (unit, a -> b), 'method'} for one pair."""
    out, method = _pair(a, b)
    return {"distance": float(out[0]), "point_a": out[1:4], "point_b": out[4:7], "direction": out[7:10],
            "method": METHODS[method]}


def closest(a, b):
    """(distance, point_on_a, point_on_b): signed distance (<= 0 when they overlap), points on the surfaces."""
    out, _ = _pair(a, b)
    return float(out[0]), out[1:4], out[4:7]

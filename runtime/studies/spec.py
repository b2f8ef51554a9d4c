"""Study specifications (`rdm sweep SPEC.yaml`): what one point runs, the design of the points, what
each point reports. Every key is checked; a bad spec is one line naming its line and field.

    study: my-study                       # name (the default output folder runs/sweeps/NAME/)
    description: ...
    scenario: table5-3                    # an `rdm simulate` scenario name, or a file relative to the spec
    robot: rediestro                      # optional: the scenario's robot (default: the scenario's own)
    variants: [modified]                  # optional: the scenario's variants a point runs (default all)
    # or, instead of scenario:
    point: impedance-stability            # a shipped point function, or `package.module:function`
    set: {controller.friction_compensation: true}       # fixed overrides of every point
    grid:                                 # the Cartesian product of the listed values ...
      controller.kp: [50, 100, 200]
      task.segments.2.B.z: {start: 1000, stop: 8000, num: 8}         # linspace (num >= 2)
      plant.rate_hz: {start: 1000, stop: 8000, num: 4, log: true}    # geomspace
    random:                               # ... or a seeded Monte Carlo design
      samples: 64
      seed: 7
      parameters:
        controller.friction_scale: {uniform: [0.5, 1.5]}
        sensor.noise_n: {normal: [0, 0.5]}    # mean, standard deviation
        controller.lambda: {loguniform: [1, 100]}
        plant.friction: {choice: [true, false]}
    seed: 1                               # grid designs: the scenario's seed: of every point (default its own)
    collect:                              # column -> a figure of the point's summary.json
      f2_modified: runs.modified.segments.2.mean_force_n
    figures: mypackage.measures:figures   # optional: f(results, robot, summary) -> more figures
    report: friction-robustness           # optional: f(columns, rows, spec, out) -> summary fields, plots

Parameters are dotted paths into the scenario's keys (runtime/config.py), resolved against the file:
`controller.kp`, `sensor.noise_n`, `plant.payload.mass_kg`, `initial.q_deg.3` (list items from 0),
`variants.modified.controller.lambda` (one variant), `environment.surface.stiffness`, and a task
segment's fields `task.segments.N.M.z` (N the segment's number as the task file numbers it, from 1;
the field T, M, B, K, F with an axis x, y, z, rx, ry, rz, or position / orientation with x, y, z).
Paths joined by commas take one value together (`task.segments.2.B.z,task.segments.3.B.z`). A path
sets the file's value, which a variant that sets the same key (or its own `task:`) overrides: a
parameter that every variant of the point overrides is an error naming `variants.V.PATH`, the path
into one variant (`variants.V.task.segments.N...` edits that variant's task).
A `point:` function's parameters are its own names. `collect` paths read the summary the same way;
`runs.V.segments.N` is segment N's entry, which also has `force_error_n` (mean - desired force) and
each run `max_abs_force_error_n` (over its force-controlled segments).
"""
from __future__ import annotations

import hashlib
import itertools
import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from rdm import yamlsafe
from rdm.errors import RdmInputError

TOP = {"study", "description", "scenario", "robot", "variants", "point", "set", "grid", "random", "seed",
       "collect", "figures", "report"}
DISTRIBUTIONS = {"uniform": 2, "normal": 2, "loguniform": 2}
MAX_POINTS = 1_000_000              # a design larger than this is refused before anything runs
NAME_CHARS = set("abcdefghijklmnopqrstuvwxyz0123456789-_.")


@dataclass(frozen=True)
class Spec:
    study: str
    description: str
    source: str                       # the spec file ('' for a dict)
    scenario: str | None              # absolute path of the scenario file
    robot: str | None                 # a bundled name or an absolute path
    variants: tuple | None
    point: str | None                 # a shipped point's name or module:function
    fixed: dict                       # path -> value
    parameters: tuple                 # the design's parameter names (paths), in order
    points: tuple                     # (params dict, seed) per point
    collect: dict                     # column -> summary path (tuple)
    figures: str | None
    report: str | None
    design: str                       # grid | random

    @property
    def digest(self) -> str:
        """A hash of everything that decides the points' results (a resumed study must match)."""
        blob = json.dumps({"scenario": self.scenario, "robot": self.robot, "variants": self.variants,
                           "point": self.point, "set": self.fixed, "points": self.points,
                           "collect": {k: list(v) for k, v in self.collect.items()}, "figures": self.figures},
                          sort_keys=True, default=str)
        return hashlib.sha256(blob.encode()).hexdigest()[:16]


def path_of(text, fail) -> tuple:
    """'a.b.3.c' -> ('a', 'b', 3, 'c'); numeric components are list indices (or segment numbers)."""
    if not isinstance(text, str) or not text or any(not p for p in text.split(".")):
        fail(f"expected a dotted path such as controller.kp, got {text!r}")
    return tuple(int(p) if p.isdigit() else p for p in text.split("."))


def parameter_paths(text, fail) -> list:
    """A parameter's paths: 'a.b' or several tied to one value, 'a.b,c.d'."""
    if not isinstance(text, str):
        fail(f"expected a dotted path such as controller.kp, got {text!r}")
    return [path_of(p.strip(), fail) for p in text.split(",")]


def _values(f, key, raw) -> list:
    """A grid axis: a list of values, or {start, stop, num[, log]}."""
    if isinstance(raw, list):
        if not raw:
            f(key, "expected a non-empty list of values or {start, stop, num}")
        return list(raw)
    if isinstance(raw, dict):
        unknown = set(raw) - {"start", "stop", "num", "log"}
        if unknown:
            f(key, f"unknown key {sorted(unknown)[0]!r} (allowed: start, stop, num, log)")
        for k in ("start", "stop", "num"):
            if not isinstance(raw.get(k), (int, float)) or isinstance(raw.get(k), bool) \
                    or not math.isfinite(raw[k]):
                f(key, f"{k}: expected a number, got {raw.get(k)!r}")
        num = raw["num"]
        if num != int(num) or num < 2:
            f(key, f"num: expected an integer >= 2, got {num!r}")
        log = raw.get("log", False)
        if not isinstance(log, bool):
            f(key, f"log: expected true or false, got {log!r}")
        if log and (raw["start"] <= 0 or raw["stop"] <= 0):
            f(key, "log: start and stop must be > 0")
        space = np.geomspace if log else np.linspace
        return [float(v) for v in space(raw["start"], raw["stop"], int(num))]
    f(key, f"expected a list of values or {{start, stop, num}}, got {raw!r}")


def _sampler(f, key, raw):
    """(name, a function rng -> value) of one random parameter."""
    if not isinstance(raw, dict) or len(raw) != 1:
        f(key, "expected one of {uniform: [lo, hi]}, {normal: [mean, std]}, {loguniform: [lo, hi]}, "
               "{choice: [values]}")
    (kind, args), = raw.items()
    if kind == "choice":
        if not isinstance(args, list) or not args:
            f(key, "choice: expected a non-empty list of values")
        return lambda rng: args[int(rng.integers(len(args)))]
    if kind not in DISTRIBUTIONS:
        f(key, f"unknown distribution {kind!r} (uniform, normal, loguniform, choice)")
    if not isinstance(args, list) or len(args) != 2 or any(
            isinstance(a, bool) or not isinstance(a, (int, float)) or not math.isfinite(a) for a in args):
        f(key, f"{kind}: expected two numbers, got {args!r}")
    a, b = float(args[0]), float(args[1])
    if kind == "normal":
        if b < 0:
            f(key, f"normal: the standard deviation must be >= 0, got {b:g}")
        return lambda rng: float(rng.normal(a, b))
    if b < a:
        f(key, f"{kind}: expected [lo, hi] with lo <= hi, got {args!r}")
    if kind == "loguniform":
        if a <= 0:
            f(key, f"loguniform: lo must be > 0, got {a:g}")
        return lambda rng: float(math.exp(rng.uniform(math.log(a), math.log(b))))
    return lambda rng: float(rng.uniform(a, b))


def _count(x, minimum, fail, what):
    if isinstance(x, bool) or not isinstance(x, int) or x < minimum:
        fail(f"expected an integer >= {minimum} ({what}), got {x!r}")
    return x


def load_spec(path) -> Spec:
    """Read and check a spec file (rdm.yamlsafe: a regular UTF-8 file, safe YAML)."""
    path = Path(path)
    doc = yamlsafe.load(path)
    return parse_spec(doc, path.resolve().parent)


def parse_spec(doc: yamlsafe.Document, base: Path) -> Spec:
    from ..scenarios import resolve as resolve_scenario
    data = doc.data
    if not isinstance(data, dict):
        raise RdmInputError("document", "expected a mapping (study: ..., scenario: ..., grid: ...)", doc.source)

    def fail(*path_and_problem):
        *path, problem = path_and_problem
        doc.fail(tuple(path), problem)

    for k in data:
        if k not in TOP:
            fail(k, f"unknown key (allowed: {', '.join(sorted(TOP))})")
    study = data.get("study")
    if not isinstance(study, str) or not study or not set(study) <= NAME_CHARS:
        fail("study", f"expected a name of a-z, 0-9, '-', '_', '.', got {study!r}")
    desc = data.get("description", "") or ""
    if not isinstance(desc, str):
        fail("description", f"expected text, got {desc!r}")
    if ("scenario" in data) == ("point" in data):
        fail("scenario", "give exactly one of scenario: (an `rdm simulate` scenario) or point: (a point function)")
    scenario = robot = variants = point = None
    if "scenario" in data:
        name = data["scenario"]
        if not isinstance(name, str) or not name:
            fail("scenario", f"expected a scenario name or file, got {name!r}")
        local = base / name
        try:
            scenario = str(Path(resolve_scenario(str(local) if local.is_file() else name)).resolve())
        except RdmInputError as e:
            fail("scenario", e.problem)
        if "robot" in data:
            r = data["robot"]
            from rdm.loader import bundled_robots
            if not isinstance(r, str) or not r:
                fail("robot", f"expected a bundled robot's name or a description file, got {r!r}")
            if r in bundled_robots():
                robot = r
            elif (base / r).is_file():
                robot = str((base / r).resolve())
            else:
                fail("robot", f"no bundled robot or file {r!r} (bundled: {', '.join(bundled_robots())})")
        if "variants" in data:
            v = data["variants"]
            if not isinstance(v, list) or not v or not all(isinstance(x, str) for x in v):
                fail("variants", f"expected a list of the scenario's variant names, got {v!r}")
            variants = tuple(v)
    else:
        for k in ("robot", "variants"):
            if k in data:
                fail(k, "only with scenario:")
        point = _hook_name(data, "point", fail)
    figures = _hook_name(data, "figures", fail) if "figures" in data else None
    report = _hook_name(data, "report", fail) if "report" in data else None
    fixed = data.get("set") or {}
    if not isinstance(fixed, dict):
        fail("set", "expected a mapping path -> value")
    for k in fixed:
        parameter_paths(k, lambda p, k=k: fail("set", k, p))
    grid, rnd = data.get("grid"), data.get("random")
    if (grid is None) == (rnd is None):
        fail("grid", "give exactly one of grid: (values per parameter) or random: (a Monte Carlo design)")
    if grid is not None:
        if not isinstance(grid, dict) or not grid:
            fail("grid", "expected a mapping parameter path -> values")
        axes = []
        for k, raw in grid.items():
            parameter_paths(k, lambda p, k=k: fail("grid", k, p))
            axes.append(_values(lambda key, p: fail("grid", key, p), k, raw))
        size = math.prod(len(a) for a in axes)
        if size > MAX_POINTS:
            fail("grid", f"{size} points, more than the limit of {MAX_POINTS} (runtime.studies.spec.MAX_POINTS)")
        seed = data.get("seed")                            # None: the scenario's own seed:
        if seed is not None:
            _count(seed, 0, lambda p: fail("seed", p), "the scenario's seed of every point")
        names = tuple(grid)
        points = tuple((dict(zip(names, combo)), seed) for combo in itertools.product(*axes))
        design = "grid"
    else:
        if "seed" in data:
            fail("seed", "a random design takes its seed in random.seed")
        if not isinstance(rnd, dict):
            fail("random", "expected {samples, seed, parameters}")
        for k in rnd:
            if k not in ("samples", "seed", "parameters"):
                fail("random", k, "unknown key (allowed: parameters, samples, seed)")
        n = _count(rnd.get("samples"), 1, lambda p: fail("random", "samples", p), "the number of points")
        if n > MAX_POINTS:
            fail("random", "samples", f"more than the limit of {MAX_POINTS} (runtime.studies.spec.MAX_POINTS)")
        seed = _count(rnd.get("seed"), 0, lambda p: fail("random", "seed", p), "the design's seed")
        params = rnd.get("parameters")
        if not isinstance(params, dict) or not params:
            fail("random", "parameters", "expected a mapping parameter path -> distribution")
        samplers = []
        for k, raw in params.items():
            parameter_paths(k, lambda p, k=k: fail("random", "parameters", k, p))
            samplers.append(_sampler(lambda key, p: fail("random", "parameters", key, p), k, raw))
        names = tuple(params)
        points = []
        for child in np.random.SeedSequence(seed).spawn(n):     # point i's draws depend on (seed, i) only
            rng = np.random.default_rng(child)
            points.append(({k: s(rng) for k, s in zip(names, samplers)}, int(child.generate_state(1)[0])))
        points = tuple(points)
        design = "random"
    overlap = set(names) & set(fixed)
    if overlap:
        fail("set", sorted(overlap)[0], "is also a parameter of the design")
    collect = {}
    raw = data.get("collect") or {}
    if not isinstance(raw, dict):
        fail("collect", "expected a mapping column -> summary path")
    for k, v in raw.items():
        if not isinstance(k, str) or not k or k in names:
            fail("collect", k, "expected a column name distinct from the parameters")
        collect[k] = path_of(v, lambda p, k=k: fail("collect", k, p))
    if scenario is not None and not collect and figures is None:
        fail("collect", "a scenario study needs figures to collect (column: runs.VARIANT.FIELD ...)")
    return Spec(study, desc, doc.source, scenario, robot, variants, point, fixed, names, points, collect,
                figures, report, design)


def _hook_name(data, key, fail) -> str:
    """A point / figures / report function: a shipped study that has one, or package.module:function."""
    import importlib
    from . import HOOKS
    v = data[key]
    have = sorted(n for n, m in HOOKS.items() if hasattr(importlib.import_module(m), key))
    if not isinstance(v, str) or not (v in have or (":" in v and all(v.split(":", 1)))):
        fail(key, f"expected a shipped study with a {key} function ({', '.join(have) or 'none'}) or "
                  f"package.module:function, got {v!r}")
    return v

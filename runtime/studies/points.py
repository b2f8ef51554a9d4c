"""One point of a study, as a worker runs it: the scenario with the point's parameters set at their
dotted paths (runtime.studies.spec), simulated, its summary's figures collected; or a point function.

A worker process keeps the robots it loaded (`_ROBOTS`): the generated kernels and the runtime's C
(runtime.core's own per-process cache) are built or verified once per process, not per point.
A point never raises: a run that faulted is status `fault` (its figures as far as they exist), any
other exception status `error`, both with the message (runtime.studies.engine records them).
"""
from __future__ import annotations

import copy
import importlib
import os
import socket
import time
import traceback
from dataclasses import dataclass
from pathlib import Path

from rdm import yamlsafe
from rdm.errors import RdmInputError

from . import HOOKS

AXES6 = ("x", "y", "z", "rx", "ry", "rz")
AXES3 = ("x", "y", "z")
SEGMENT_VECTORS = {"M": AXES6, "B": AXES6, "K": AXES6, "F": AXES6, "position": AXES3, "orientation": AXES3}
SEGMENT_SCALARS = ("T", "position_flag", "orientation_flag", "S")
_ROBOTS: dict = {}                 # robot target -> rdm.Robot, per process
_DOCS: dict = {}                   # the last scenario file read: (path, size, mtime) -> Document
LOADS = {"robots": 0}              # robots loaded by this process (the engine reports it per point)


@dataclass(frozen=True)
class Job:
    """Everything a worker needs for one point (plain, picklable data)."""
    index: int
    params: dict
    seed: int | None
    scenario: str | None
    robot: str | None
    variants: tuple | None
    point: str | None
    fixed: dict
    collect: dict
    figures: str | None


def hook(kind: str, name: str):
    """The function `kind` (point, figures, report) of a shipped study (the spec checked it has one),
    or `package.module:function`."""
    if name in HOOKS:
        return getattr(importlib.import_module(HOOKS[name]), kind)
    module, func = name.split(":", 1)
    try:
        return getattr(importlib.import_module(module), func)
    except (ImportError, AttributeError) as e:
        raise RdmInputError(kind, f"cannot import {name!r}: {e}") from None


def robot_for(target):
    """The process's rdm.Robot of a scenario's robot (loaded, i.e. built or verified, once)."""
    if target not in _ROBOTS:
        from ..scenarios import load_robot
        _ROBOTS[target] = load_robot(target)
        LOADS["robots"] += 1
    return _ROBOTS[target]


def task_document(task) -> dict:
    """The YAML form (runtime.task.parse_yaml_task) of a parsed Task: a task file's segments made
    editable by path (angles in radians, don't-care entries as null)."""
    segs = [{"T": s.T, "position_flag": int(s.pos_flag), "position": list(s.position),
             "orientation_flag": int(s.ori_flag), "orientation": list(s.orientation), "S": list(s.S),
             "M": list(s.M), "B": list(s.B), "K": list(s.K), "F": list(s.F)} for s in task.segments]
    return {"angles": "rad", "segments": segs}


def _set_segment(data: dict, path: tuple, value, folder: Path):
    """task.segments.N.FIELD[.AXIS] = value (N from 1); a task file is read into the YAML form first."""
    from .. import task as task_mod
    if isinstance(data.get("task"), str):
        data["task"] = task_document(task_mod.load_task(folder / data["task"]))
    segs = data.get("task", {}).get("segments") if isinstance(data.get("task"), dict) else None
    if not isinstance(segs, list):
        raise KeyError("the scenario has no task segments")
    if len(path) < 4 or not isinstance(path[2], int) or not 1 <= path[2] <= len(segs):
        raise KeyError(f"expected task.segments.N.FIELD with N in 1..{len(segs)}")
    seg, fld = segs[path[2] - 1], path[3]
    if fld in SEGMENT_SCALARS and len(path) == 4:
        seg[fld] = value
        return
    if fld not in SEGMENT_VECTORS or len(path) != 5:
        raise KeyError(f"a segment's field is one of {', '.join(SEGMENT_SCALARS)} or "
                       f"{', '.join(SEGMENT_VECTORS)} with an axis (e.g. task.segments.2.M.z)")
    axes, axis = SEGMENT_VECTORS[fld], path[4]
    i = axis if isinstance(axis, int) else axes.index(axis) if axis in axes else None
    if i is None or not 0 <= i < len(axes):
        raise KeyError(f"{fld}'s axis is one of {', '.join(axes)}")
    vec = seg.get(fld)
    seg[fld] = list(vec) if isinstance(vec, list) else [None] * len(axes)
    seg[fld][i] = value


def apply(data: dict, name: str, value, folder: Path):
    """Set the scenario document's value at the dotted path `name`, or at each of its comma-separated
    paths (KeyError: why it has no such place)."""
    if "," in name:
        for part in name.split(","):
            apply(data, part.strip(), value, folder)
        return
    path = tuple(int(p) if p.isdigit() else p for p in name.split("."))
    if path[:2] == ("task", "segments"):
        return _set_segment(data, path, value, folder)
    if path[0] == "variants" and (len(path) < 3 or path[1] not in (data.get("variants") or {})):
        raise KeyError(f"the scenario's variants are {', '.join(data.get('variants') or {'default': 0})}")
    if path[0] == "variants" and path[2:4] == ("task", "segments"):      # one variant's task
        over = data["variants"][path[1]] = data["variants"][path[1]] or {}
        if "task" not in over:
            over["task"] = copy.deepcopy(data.get("task"))
        return _set_segment(over, path[2:], value, folder)
    obj = data
    for p, nxt in zip(path[:-1], path[1:]):
        if isinstance(obj, list):
            if not isinstance(p, int) or p >= len(obj):
                raise KeyError(f"{p!r} is not an index of a list of {len(obj)}")
            obj = obj[p]
        elif isinstance(obj, dict):
            if obj.get(p) is None:
                obj[p] = {}
            obj = obj[p]
        else:
            raise KeyError(f"{p!r} is inside a value ({obj!r}), not a mapping")
    last = path[-1]
    if isinstance(obj, list):
        if not isinstance(last, int) or last >= len(obj):
            raise KeyError(f"{last!r} is not an index of a list of {len(obj)}")
    elif not isinstance(obj, dict):
        raise KeyError(f"{last!r} is inside a value ({obj!r}), not a mapping")
    obj[last] = value


def scenario_file(path: Path) -> yamlsafe.Document:
    """The scenario file's Document, read once per process while its size and mtime stay the same."""
    st = path.stat()
    key = (str(path), st.st_size, st.st_mtime_ns)
    if key not in _DOCS:
        _DOCS.clear()
        _DOCS[key] = yamlsafe.load(path)
    return _DOCS[key]


def _sets(over, path: tuple) -> bool:
    """Whether a variant's overrides `over` set `path` (or a value on the way to it)."""
    for p in path:
        if not isinstance(over, dict) or p not in over:
            return False
        over = over[p]
        if not isinstance(over, dict):
            return True
    return True


def _check_shadowed(job: Job, data: dict):
    """A file-level parameter that every variant the point runs overrides itself would change nothing:
    a one-line error naming it and the variant-level path to use instead."""
    variants = data.get("variants") or {}
    chosen = [v for v in (job.variants or variants) if v in variants]
    for name in {**job.fixed, **job.params}:
        for part in name.split(","):
            path = tuple(int(p) if p.isdigit() else p for p in part.strip().split("."))
            if path[0] != "variants" and chosen and all(_sets(variants[v] or {}, path[:1] if path[0] == "task"
                                                              else path) for v in chosen):
                raise RdmInputError(name, f"every variant run ({', '.join(chosen)}) sets "
                                          f"{'task' if path[0] == 'task' else part.strip()} itself: use "
                                          f"variants.{chosen[0]}.{part.strip()}", job.scenario)


def scenario_document(job: Job):
    """(document with the point's values set, the scenario's robot target, its measures, its folder)."""
    from ..scenarios import ch4, scenario_robot
    path = Path(job.scenario)
    doc = scenario_file(path)
    measures = ch4.parse_measures(doc)
    named, doc = scenario_robot(doc, path.parent)
    data = copy.deepcopy(doc.data)
    for name, value in {**job.fixed, **job.params}.items():
        try:
            apply(data, name, value, path.parent)
        except KeyError as e:
            raise RdmInputError(name, f"not a parameter of the scenario: {e.args[0]}", job.scenario) from None
    if job.seed is not None and "kind" not in data:
        data["seed"] = job.seed
    _check_shadowed(job, data)
    if job.variants is not None:
        have = data.get("variants") or {"default": {}}
        missing = [v for v in job.variants if v not in have]
        if missing:
            raise RdmInputError("variants", f"the scenario has no variant {missing[0]!r} "
                                            f"(it has: {', '.join(have)})", job.scenario)
        data["variants"] = {v: have[v] for v in job.variants}
    if job.robot is not None:
        from rdm.loader import bundled_robots
        named = job.robot if job.robot in bundled_robots() else Path(job.robot)
    target = named if named is not None else "rediestro"
    return yamlsafe.Document(data, doc.lines, doc.source), target, measures, path.parent


def simulate_scenario(job: Job):
    """(summary, results or None, robot) of the point's scenario: every (selected) variant simulated,
    summarised as `rdm simulate` does (no logs, no plots)."""
    from ..loop import Simulation
    from ..config import parse_scenario
    from ..scenarios import ch3, summarise
    doc, target, measures, folder = scenario_document(job)
    robot = robot_for(target)
    if doc.data.get("kind") == ch3.KIND:
        _, _, summary = ch3.simulate(ch3.parse(doc, robot), robot)
        return summary, None, robot
    scenario = parse_scenario(doc, robot.dof, folder)
    results = [Simulation(robot, cfg).run() for cfg in scenario.runs]
    return summarise(scenario, results, robot, measures)[0], results, robot


def force_errors(summary: dict):
    """Add `force_error_n` to every force-controlled segment and `max_abs_force_error_n` to every run."""
    for entry in summary.get("runs", {}).values():
        errs = []
        for s in entry.get("segments") or ():
            if s.get("desired_force_n") is not None and s.get("mean_force_n") is not None:
                s["force_error_n"] = s["mean_force_n"] - s["desired_force_n"]
                errs.append(abs(s["force_error_n"]))
        entry["max_abs_force_error_n"] = max(errs) if errs else None


def lookup(summary: dict, path: tuple):
    """The figure at `path` of a summary (segments.N: the entry of segment N); KeyError if absent."""
    obj, prev = summary, None
    for p in path:
        if isinstance(obj, list) and prev == "segments" and isinstance(p, int):
            obj = next((s for s in obj if isinstance(s, dict) and s.get("segment") == p), None)
            if obj is None:
                raise KeyError(p)
        elif isinstance(obj, list) and isinstance(p, int) and p < len(obj):
            obj = obj[p]
        elif isinstance(obj, dict) and p in obj:
            obj = obj[p]
        else:
            raise KeyError(p)
        prev = p
    return obj


def _figures(job: Job, summary: dict, results, robot, strict: bool) -> dict:
    """The collected figures (a missing one: an error, or None after a fault) and the figures hook's."""
    force_errors(summary)
    out = {}
    for col, path in job.collect.items():
        try:
            out[col] = lookup(summary, path)
        except KeyError:
            if strict:
                raise RdmInputError(f"collect.{col}", f"no figure {'.'.join(map(str, path))} in the point's "
                                                      f"summary.json") from None
            out[col] = None
    if job.figures is not None:
        try:
            out.update(hook("figures", job.figures)(results, robot, summary))
        except Exception:
            if strict:
                raise                                        # after a fault: the fault is the message
    return out


def run(job: Job) -> dict:
    """The point's record: index, params, seed, status (done | fault | error), message, figures,
    wall_time_s, worker (host:pid), robot_loads (robots this process had loaded)."""
    started = time.perf_counter()
    status, message, figures, seed = "done", None, {}, job.seed
    try:
        if job.point is not None:
            figures = dict(hook("point", job.point)({**job.fixed, **job.params}, job.seed))
        else:
            summary, results, robot = simulate_scenario(job)
            seed = results[0].config.seed if results else job.seed
            faults = [f"{name}: {e['fault']}" for name, e in summary["runs"].items() if e.get("fault")]
            if faults:
                status, message = "fault", "; ".join(faults)
            figures = _figures(job, summary, results, robot, strict=status == "done")
    except Exception as e:                               # recorded, the study goes on
        status = "error"
        message = str(e) if isinstance(e, RdmInputError) else \
            f"{type(e).__name__}: {e} ({traceback.extract_tb(e.__traceback__)[-1].name})"
    return {"index": job.index, "params": job.params, "seed": seed, "status": status, "message": message,
            "figures": figures, "wall_time_s": time.perf_counter() - started,
            "worker": f"{socket.gethostname()}:{os.getpid()}", "robot_loads": LOADS["robots"]}

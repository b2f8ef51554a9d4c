"""Scenarios a user can run: `rdm simulate NAME [--out DIR] [--robot ROBOT]`.

NAME is one of the scenario files in this directory (`available()`: table5-3, self-motion,
impedance-step, surface-cleaning, the Chapter 3 experiments ch3-*, the Chapter 6 ones ch6-*, strawman1,
strawman2) or the path of a scenario YAML
file of your own. A file may name the robot it is written for (`robot:` a bundled robot's name or a
description file relative to the scenario file, e.g. robots/planar3_ch4.yaml for the Chapter 4
experiments); `--robot` overrides it, and without either the robot is REDIESTRO. A file's `kind`
selects its runner: absent, the AHIC simulation (runtime/config.py);
`configuration-control`, the kinematic configuration-control experiments of Chapter 3
(runtime/scenarios/ch3.py). DIR (default runs/NAME/) receives summary.json, one log per variant
(log_<variant>.npz) and the PNG plots (ch3: also the 3-D snapshots and replay.html).
A run that faults (the plant diverged, a joint hit its hard limit, the sensor overloaded) still
writes them all, then raises rdm.errors.RdmFault: `rdm simulate` exits with status 3.
"""
from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np

from rdm import yamlsafe
from rdm.build import write_atomic
from rdm.errors import RdmFault, RdmInputError

from ..files import output_dir, resolve_shipped, shipped

HERE = Path(__file__).parent


def available() -> list:
    return shipped(HERE)


def resolve(name: str) -> Path:
    return resolve_shipped(HERE, name, "scenario", "scenario")


def load(name: str, robot):
    """The parsed Scenario of a scenario name or file for `robot` (its `robot:` key set aside)."""
    from ..config import parse_scenario
    path = resolve(name)
    doc = yamlsafe.load(path)
    if not isinstance(doc.data, dict):
        raise RdmInputError("document", "expected a mapping (scenario: ..., task: ..., ...)", str(path))
    return parse_scenario(scenario_robot(doc, path.parent)[1], robot.dof, path.parent)


def run_runs(scenario, robot):
    """Simulate every variant of a parsed Scenario; returns the Results (in order)."""
    from ..loop import Simulation
    return [Simulation(robot, cfg).run() for cfg in scenario.runs]


def summarise(scenario, results, robot=None, measures=()) -> dict:
    """(summary, extras) of the runs; with `measures` (runtime.scenarios.ch4) and the robot, each run's
    entry also has those fields and extras["measures"] their series over time (for the plot)."""
    from .. import ideal, metrics
    from ..loop import collision_summary
    from . import ch4
    runs = {}
    extras = {"measures": {}} if measures else {}
    for res in results:
        cfg = res.config
        entry = {"sim_time_s": res.sim_time, "wall_time_s": res.wall_time,
                 "realtime_factor": res.sim_time / res.wall_time if res.wall_time > 0 else None,
                 "controller": cfg.controller["mode"], "lambda": cfg.controller["lambda"],
                 "control_steps": res.steps, "dt_clamped": res.dt_clamped,
                 "final_joint_rate_norm": float(np.linalg.norm(res.log["qd"][-1])) if len(res.t) else None,
                 "max_relative_deviation_from_ideal": None,
                 "fault": res.fault,
                 "segments": metrics.segment_stats(res), **collision_summary(res)}
        if cfg.ideal:
            X, F = ideal.response(res.plan.table, res.log["P"][0], ideal.axis_forces(cfg, res.cframe), res.t)
            dev = ideal.deviations(res, X, F)
            entry["max_relative_deviation_from_ideal"] = max(dev.values()) if dev else None
            entry["deviation_from_ideal"] = dev
            extras[res.name] = (X, F)
        if measures:
            fields, series = ch4.measure(measures, robot, res)
            entry.update(fields)
            extras["measures"][res.name] = series
        runs[res.name] = entry
    summary = {"scenario": scenario.name, "description": scenario.description, "runs": runs}
    if results and "holes" in runs[results[0].name]:      # strawman2 (issue 12): the first variant's holes
        summary["holes"] = runs[results[0].name]["holes"]
    return _finite(summary), extras


def _finite(x):
    """JSON-safe copy: numpy scalars to Python, non-finite numbers to null."""
    if isinstance(x, dict):
        return {k: _finite(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_finite(v) for v in x]
    if isinstance(x, (bool, np.bool_)):
        return bool(x)
    if isinstance(x, (int, np.integer)):
        return int(x)
    if isinstance(x, (float, np.floating)):
        return float(x) if np.isfinite(x) else None
    return x


def write_outputs(scenario, results, summary, extras, out: Path, started: float | None = None) -> list:
    """The logs, the plot and summary.json (last, with the command's wall time since `started`)."""
    from .. import plots
    written = []
    if extras.get("measures"):
        written.append(plots.measures_plot(results, extras["measures"], out / f"{scenario.name}_measures.png",
                                           f"{scenario.name}: what the experiment measures"))
    for res in results:
        path = out / f"log_{res.name}.npz"
        arrays = {k: v for k, v in res.log.items()}
        arrays["segment_table"] = res.plan.table
        arrays["cframe_R"], arrays["cframe_p"] = res.cframe.R, res.cframe.p
        if res.name in extras:
            arrays["ideal_P"], arrays["ideal_F"] = extras[res.name]
        written.append(write_atomic(path, lambda f: np.savez_compressed(f, **arrays)))
    title = f"{scenario.name}: {scenario.description}"
    png = out / f"{scenario.name}.png"
    if scenario.plot == "force":
        plots.force_plot(results, png, title)
    elif scenario.plot == "self-motion":
        plots.self_motion_plot(results, png, title)
    elif scenario.plot == "impedance":
        X, F = extras.get(results[0].name, (None, None))
        if X is None:
            from .. import ideal
            X, F = ideal.response(results[0].plan.table, results[0].log["P"][0],
                                  ideal.axis_forces(results[0].config, results[0].cframe), results[0].t)
        plots.impedance_plot(results[0], X, F, png, title)
    else:
        plots.surface_plot(results[0], png, title)
    written.append(png)
    written.append(write_summary(summary, out, started))
    return written


def write_summary(summary: dict, out: Path, started: float | None = None) -> Path:
    """summary.json (JSON-safe: non-finite numbers as null), with the command's wall time since
    `started` when given; written last by every runner, atomically."""
    if started is not None:
        summary["command_wall_time_s"] = time.perf_counter() - started
    text = json.dumps(_finite(summary), indent=2, allow_nan=False) + "\n"
    return write_atomic(out / "summary.json", lambda f: f.write(text.encode()))


RUNNER_KEYS = ("robot", "measure")


def scenario_robot(doc, folder: Path):
    """The robot a scenario document names (`robot:`; a bundled name, or a file relative to `folder`;
    None without), and the document without the keys read here (RUNNER_KEYS: `robot`, and `measure`,
    runtime.scenarios.ch4), which the runners' key checks do not know."""
    data = {k: v for k, v in doc.data.items() if k not in RUNNER_KEYS}
    stripped = yamlsafe.Document(data, doc.lines, doc.source)
    if "robot" not in doc.data:
        return None, stripped
    name = doc.data["robot"]
    if not isinstance(name, str) or not name:
        doc.fail(("robot",), "expected a bundled robot's name or a description file relative to the scenario")
    from rdm.loader import bundled_robots
    target = name if name in bundled_robots() else folder / name
    if not isinstance(target, str) and not target.is_file():
        doc.fail(("robot",), f"no bundled robot or file {name!r} (bundled: {', '.join(bundled_robots())})")
    return target, stripped


def load_robot(target, force: bool = False):
    """rdm.load of a scenario's robot; a description file of the scenarios' own (robots/) is built in
    the bundled robots' generated/ folder, so it is cached like them."""
    import rdm
    from rdm.loader import default_out, resolve_robot
    out = None if isinstance(target, str) else default_out(resolve_robot("planar3"))
    return rdm.load(target, out=out, force=force)


def run_scenario(name: str, out=None, robot=None, quiet: bool = False, force: bool = False) -> dict:
    """Run a scenario, write summary.json, the logs and the plot to `out` (default runs/NAME/) and
    return the summary. `robot`: an rdm.Robot, or a description file or bundled robot's name to load
    (`force`: past rdm.generate.MAX_DOF); None: the scenario's `robot:` (default rediestro); the wall
    time reported covers loading it too. A run that faults
    still writes everything, then raises rdm.errors.RdmFault naming the variant, the time and what
    went wrong (the first non-finite quantity when the plant diverged)."""
    from ..config import parse_scenario
    from ..loop import Simulation
    from . import ch3
    started = time.perf_counter()
    path = resolve(name)
    doc = yamlsafe.load(path)
    if not isinstance(doc.data, dict):
        raise RdmInputError("document", "expected a mapping (scenario: ..., task: ..., ...)", str(path))
    from . import ch4
    measures = ch4.parse_measures(doc)
    named, doc = scenario_robot(doc, path.parent)
    if hasattr(robot, "forward_kinematics"):
        rob = robot
    else:
        rob = load_robot(robot if robot is not None else named if named is not None else "rediestro", force)
    if "kind" in doc.data:
        if doc.data["kind"] != ch3.KIND:
            doc.fail(("kind",), f"unknown scenario kind {doc.data['kind']!r} (known: {ch3.KIND}; "
                                "no kind: an AHIC scenario)")
        return ch3.run_scenario(doc, out, rob, quiet, started)
    scenario = parse_scenario(doc, rob.dof, path.parent)
    sims = [Simulation(rob, cfg) for cfg in scenario.runs]        # a refused robot: before anything is written
    out = output_dir(out if out is not None else Path("runs") / scenario.name)
    results = [sim.run() for sim in sims]
    summary, extras = summarise(scenario, results, rob, measures)
    try:
        write_outputs(scenario, results, summary, extras, out, started)
    except OSError as e:
        raise RdmInputError("output", f"cannot write: {e.strerror}", str(out)) from None
    if not quiet:
        for res in results:
            e = summary["runs"][res.name]
            forces = ", ".join(f"{s['mean_force_n']:.1f}/{s['desired_force_n']:g}"
                               for s in e["segments"] if s["desired_force_n"] is not None and s["mean_force_n"] is not None)
            print(f"rdm: {scenario.name}/{res.name}: {res.sim_time:.1f} s simulated in {res.wall_time:.3f} s"
                  + (f"; mean/desired force [N] {forces}" if forces else "")
                  + (f"; max deviation from ideal {e['max_relative_deviation_from_ideal']:.3f}"
                     if e["max_relative_deviation_from_ideal"] is not None else "")
                  + f"; final |qd| {e['final_joint_rate_norm']:.2e} rad/s")
        print(f"rdm: {scenario.name}: {summary['command_wall_time_s']:.2f} s in all; wrote {out}/ (summary.json, logs, "
              f"{scenario.name}.png{f', {scenario.name}_measures.png' if measures else ''})")
    faults = [f"{scenario.name}/{res.name}: {res.fault}" for res in results if res.fault]
    if faults:
        raise RdmFault("; ".join(faults) + f" (log and summary in {out}/)")
    return summary

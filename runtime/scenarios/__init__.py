"""Scenarios a user can run: `rdm simulate NAME [--out DIR] [--robot ROBOT]`.

NAME is one of the scenario files in this directory (`available()`: table5-3, self-motion,
impedance-step, surface-cleaning, and the Chapter 3 experiments ch3-*) or the path of a scenario YAML
file of your own. A file's `kind` selects its runner: absent, the AHIC simulation (runtime/config.py);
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

from rdm.build import write_atomic
from rdm.errors import RdmFault, RdmInputError

from ..files import output_dir

HERE = Path(__file__).parent


def available() -> list:
    return sorted(p.stem for p in HERE.glob("*.yaml"))


def resolve(name: str) -> Path:
    if name in available():
        return HERE / f"{name}.yaml"
    p = Path(name)
    if p.exists():                   # read_text refuses what is not a regular UTF-8 file
        return p
    raise RdmInputError("scenario", f"unknown scenario {name!r} (available: {', '.join(available())}, "
                                    f"or the path of a scenario .yaml file)")


def load(name: str, robot):
    from ..config import load_scenario
    return load_scenario(resolve(name), robot.dof)


def run_runs(scenario, robot):
    """Simulate every variant of a parsed Scenario; returns the Results (in order)."""
    from ..loop import Simulation
    return [Simulation(robot, cfg).run() for cfg in scenario.runs]


def summarise(scenario, results) -> dict:
    from .. import ideal, metrics
    from ..loop import collision_summary
    runs = {}
    extras = {}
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
        runs[res.name] = entry
    return _finite({"scenario": scenario.name, "description": scenario.description, "runs": runs}), extras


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


def run_scenario(name: str, out=None, robot="rediestro", quiet: bool = False, force: bool = False) -> dict:
    """Run a scenario, write summary.json, the logs and the plot to `out` (default runs/NAME/) and
    return the summary. `robot`: an rdm.Robot, or a description file or bundled robot's name to load
    (`force`: past rdm.generate.MAX_DOF); the wall time reported covers that too. A run that faults
    still writes everything, then raises rdm.errors.RdmFault naming the variant, the time and what
    went wrong (the first non-finite quantity when the plant diverged)."""
    import rdm
    from rdm import yamlsafe

    from ..config import parse_scenario
    from ..loop import Simulation
    from . import ch3
    started = time.perf_counter()
    path = resolve(name)
    rob = robot if hasattr(robot, "forward_kinematics") else rdm.load(robot, force=force)
    doc = yamlsafe.load(path)
    if not isinstance(doc.data, dict):
        raise RdmInputError("document", "expected a mapping (scenario: ..., task: ..., ...)", str(path))
    if "kind" in doc.data:
        if doc.data["kind"] != ch3.KIND:
            doc.fail(("kind",), f"unknown scenario kind {doc.data['kind']!r} (known: {ch3.KIND}; "
                                "no kind: an AHIC scenario)")
        return ch3.run_scenario(doc, out, rob, quiet, started)
    scenario = parse_scenario(doc, rob.dof, path.parent)
    sims = [Simulation(rob, cfg) for cfg in scenario.runs]        # a refused robot: before anything is written
    out = output_dir(out if out is not None else Path("runs") / scenario.name)
    results = [sim.run() for sim in sims]
    summary, extras = summarise(scenario, results)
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
              f"{scenario.name}.png)")
    faults = [f"{scenario.name}/{res.name}: {res.fault}" for res in results if res.fault]
    if faults:
        raise RdmFault("; ".join(faults) + f" (log and summary in {out}/)")
    return summary

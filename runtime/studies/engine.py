"""The sweep engine on Dask (dask.distributed): every point an independent task.

By default a LocalCluster of worker processes (n_workers = --workers, else the machine's cores; one
thread each: a point is one simulation in C); or an existing cluster by its scheduler's address
(--scheduler tcp://host:8786; its workers must have rdm installed). Before the cluster starts, the
first point is set up in this process (a bad parameter path is a one-line error naming the spec's
field) and its robot loaded, so a local cluster's workers find the build done and only verify it.

Nothing is lost: each finished point is written to DIR/points/ as it completes (atomically); a
point that faults or raises is recorded with its status and message, and the study goes on. A worker
that dies (killed, out of memory) has its points rescheduled by Dask on the other workers, up to
RETRIES times per point (distributed.scheduler.allowed-failures, set so for a local cluster; an
external scheduler applies its own setting), after which the point is recorded `lost`. If the
scheduler or this process dies, `--resume` reruns only the points without a record (and the lost
ones); a folder that holds another study's points is refused.
"""
from __future__ import annotations

import io
import json
import math
import os
import secrets
import sys
import time
from pathlib import Path

from rdm.build import write_atomic
from rdm.errors import RdmFault, RdmInputError

from . import points as points_mod
from . import table
from .spec import Spec

RETRIES = 3                 # reschedulings of a point whose worker died (then: status lost)
BAR = 30                    # the progress bar's width on a terminal


def jobs(spec: Spec) -> list:
    return [points_mod.Job(i, params, seed, spec.scenario, spec.robot, spec.variants, spec.point, spec.fixed,
                           spec.collect, spec.figures)
            for i, (params, seed) in enumerate(spec.points)]


def prepare(spec: Spec, first: points_mod.Job):
    """Check the first point's scenario document in this process (parameters, variants) and load its
    robot and the runtime's C (built once here); a problem is a one-line error naming the spec."""
    if spec.scenario is None:
        check = getattr(sys.modules[points_mod.hook("point", spec.point).__module__], "check", None)
        if check is not None:                               # a shipped point names its parameters
            try:
                check({**first.fixed, **first.params})
            except RdmInputError as e:
                raise RdmInputError(e.field, e.problem, spec.source) from None
        return
    try:
        doc, target, _, folder = points_mod.scenario_document(first)
        from ..config import parse_scenario
        from ..scenarios import ch3
        robot = points_mod.robot_for(target)
        if doc.data.get("kind") == ch3.KIND:
            ch3.parse(doc, robot)
        else:
            scenario = parse_scenario(doc, robot.dof, folder)
            from ..core import load_core
            load_core(robot)
            names = {r.name for r in scenario.runs}
            for col, path in spec.collect.items():
                if len(path) >= 2 and path[0] == "runs" and path[1] not in names:
                    raise RdmInputError(f"collect.{col}", f"the scenario's variants are {', '.join(sorted(names))}, "
                                                          f"not {path[1]!r}", spec.source)
    except RdmInputError as e:
        if e.source == spec.source:
            raise
        raise RdmInputError(e.field, e.problem, f"{spec.source}: the scenario {e.source}") from None
    if spec.figures is not None:
        points_mod.hook("figures", spec.figures)


class Progress:
    """`done D/N, failed F, ETA` on stderr: redrawn in place on a terminal, else a line a second."""

    def __init__(self, total: int, skipped: int, stream=None):
        self.total, self.skipped = total, skipped
        self.stream = stream if stream is not None else sys.stderr
        self.tty = getattr(self.stream, "isatty", lambda: False)()
        self.started = self.last = time.perf_counter()
        self.done = self.failed = 0

    def line(self) -> str:
        finished = self.done + self.failed
        ran = finished - self.skipped
        left = self.total - finished
        el = time.perf_counter() - self.started
        eta = f"{el / ran * left:.0f} s" if ran > 0 else "?"
        bar = f"[{'#' * (BAR * finished // max(self.total, 1)):<{BAR}}] " if self.tty else ""
        return f"rdm: sweep: {bar}{finished}/{self.total} points, done {self.done}, failed {self.failed}, ETA {eta}"

    def update(self, status: str, force: bool = False):
        if status == "done":
            self.done += 1
        elif status:
            self.failed += 1
        now = time.perf_counter()
        if self.tty:
            self.stream.write("\r" + self.line() + ("\n" if force else ""))
            self.stream.flush()
        elif force or now - self.last >= 1.0:
            self.stream.write(self.line() + "\n")
            self.stream.flush()
            self.last = now


def local_client(workers: int | None = None):
    """(client, cluster): a new LocalCluster of `workers` processes (default: the cores), one thread
    each, RETRIES reschedulings of a point whose worker died, its HTTP server on a free loopback port
    (no clash with another cluster's 8787)."""
    import dask
    import logging
    from distributed import Client, LocalCluster
    n = workers if workers is not None else (os.cpu_count() or 1)
    with dask.config.set({"distributed.scheduler.allowed-failures": RETRIES}):
        cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address="127.0.0.1:0",
                               silence_logs=logging.ERROR)
    return Client(cluster), cluster


def _client(scheduler, workers):
    """(client, cluster or None): the scheduler at `scheduler`, or a new local cluster."""
    if scheduler is None:
        return local_client(workers)
    from distributed import Client
    try:
        return Client(scheduler, timeout="10s"), None
    except (OSError, TimeoutError, ValueError) as e:
        raise RdmInputError("--scheduler", f"cannot connect to {scheduler}: {e}") from None


def _folder(out: Path, spec: Spec, resume: bool) -> dict:
    """Create `out`, check what it holds, write out/study.json; the records to keep."""
    from ..files import output_dir
    output_dir(out / "points")
    marker = out / "study.json"
    found = table.read_points(out)
    if marker.exists():
        try:
            old = json.loads(marker.read_text())
        except (OSError, ValueError):
            old = {}
        if found and old.get("digest") != spec.digest:
            raise RdmInputError("--out", f"holds {len(found)} points of another study ({old.get('study')!r}, a "
                                         "different design or scenario): choose another folder", str(out))
    if found and not resume:
        raise RdmInputError("--out", f"already holds {len(found)} finished points of this study: pass --resume "
                                     "to finish it, or choose another folder", str(out))
    write_atomic(marker, json.dumps({"study": spec.study, "digest": spec.digest, "points": len(spec.points),
                                     "parameters": list(spec.parameters)}, indent=2) + "\n")
    return {i: r for i, r in found.items() if r.get("status") != "lost" and i < len(spec.points)}


def run_study(spec: Spec, out, scheduler=None, workers=None, resume=False, quiet=False, on_record=None,
              client=None) -> dict:
    """Run every point of `spec` not yet recorded in `out`, then write the results table, the plots
    and summary.json; returns the summary. `client`: a distributed.Client to use as it is;
    `on_record(record, client)` is called after each point is persisted (tests use it)."""
    started = time.perf_counter()
    out = Path(out)
    all_jobs = jobs(spec)
    kept = _folder(out, spec, resume)
    todo = [j for j in all_jobs if j.index not in kept]
    if todo:
        prepare(spec, todo[0])
    progress = Progress(len(all_jobs), len(kept), io.StringIO() if quiet else None)
    for r in kept.values():
        progress.done += r["status"] == "done"
        progress.failed += r["status"] != "done"
    records = dict(kept)
    own = None                                  # (client, cluster or None) made here: closed here
    if todo:
        if client is None:
            own = _client(scheduler, workers)
            client = own[0]
        try:
            n_workers = len(client.scheduler_info(n_workers=-1)["workers"])
            t0 = time.perf_counter()
            _compute(client, todo, spec, out, records, progress, on_record)
            compute = time.perf_counter() - t0
        finally:
            if own is not None:
                own[0].close(timeout=5)
                if own[1] is not None:
                    own[1].close()
    else:
        n_workers, compute = 0, 0.0
    progress.update("", force=True)
    return finish(spec, out, records, n_workers, time.perf_counter() - started, quiet, {
        "ran": len(todo), "compute_wall_time_s": compute})


def _compute(client, todo, spec, out, records, progress, on_record):
    from distributed import as_completed
    from distributed.client import FutureCancelledError
    from distributed.scheduler import KilledWorker
    run_id = secrets.token_hex(4)                      # a resumed study's tasks are new tasks
    futures = {client.submit(points_mod.run, job, key=f"rdm-sweep-{spec.digest}-{run_id}-{job.index}",
                             pure=False): job for job in todo}
    try:
        for fut in as_completed(futures):
            job = futures[fut]
            try:
                rec = fut.result()
            except KilledWorker as e:
                rec = {"index": job.index, "params": job.params, "seed": job.seed, "status": "lost",
                       "message": f"its worker died {RETRIES + 1} times ({e}); --resume runs it again",
                       "figures": {}, "wall_time_s": None, "worker": None}
            except (FutureCancelledError, OSError) as e:
                raise RdmFault(f"the cluster went away with {len(records)} of {progress.total} points recorded "
                               f"({type(e).__name__}); rerun with --resume") from None
            table.write_point(out, rec)
            records[job.index] = rec
            progress.update(rec["status"])
            if on_record is not None:
                on_record(rec, client)
    except KeyboardInterrupt:
        client.cancel(list(futures))
        progress.update("", force=True)
        print(f"rdm: sweep: interrupted: {len(records)} points kept in {out}/points/; rerun with --resume",
              file=sys.stderr)
        raise


def finish(spec: Spec, out: Path, records: dict, n_workers: int, wall: float, quiet: bool, this_run: dict) -> dict:
    """results.csv, results.parquet, the plots and summary.json (last) of the recorded points;
    `this_run`: the points this invocation ran and the wall time from their submission to the last."""
    from ..scenarios import write_summary
    recs = [records[i] for i in sorted(records)]
    cols, data = table.rows(spec.parameters, spec.collect, recs)
    table.write_tables(out, cols, data)
    by = {s: sum(r["status"] == s for r in recs) for s in table.STATUSES}
    summary = {"study": spec.study, "description": spec.description, "spec": spec.source,
               "scenario": spec.scenario, "point": spec.point, "design": spec.design,
               "parameters": list(spec.parameters), "points": len(spec.points), "done": by["done"],
               "failed": by["fault"] + by["error"] + by["lost"], "statuses": by, "workers": n_workers,
               "retries": RETRIES, "point_wall_time_s": _stats([r["wall_time_s"] for r in recs]),
               "wall_time_s": wall, **this_run, "plots": []}
    if spec.report is not None:
        extra = points_mod.hook("report", spec.report)(cols, data, spec, out)
        summary["plots"] = [Path(p).name for p in extra.pop("plots", [])]
        summary.update(extra)
    else:
        plot = table.generic_plot(out, spec.study, spec.parameters, cols, data,
                                  (f"{spec.study}: {spec.description}" if spec.description else spec.study)[:120])
        summary["plots"] = [plot.name] if plot is not None else []
    write_summary(summary, out)
    if not quiet:
        fails = [r for r in recs if r["status"] != "done"]
        for r in fails[:5]:
            print(f"rdm: sweep: point {r['index']} {r['status']}: {r['message']}", file=sys.stderr)
        workers = f"{n_workers} worker{'s' if n_workers != 1 else ''}"
        print(f"rdm: {spec.study}: {summary['done']} of {summary['points']} points done, {summary['failed']} failed "
              f"({wall:.1f} s, {workers}); wrote {out}/ (results.csv, results.parquet, summary.json"
              + "".join(f", {p}" for p in summary["plots"]) + ")")
    return summary


def _stats(values) -> dict | None:
    v = [x for x in values if isinstance(x, (int, float)) and math.isfinite(x)]
    if not v:
        return None
    v.sort()
    return {"mean": sum(v) / len(v), "median": v[len(v) // 2], "max": v[-1]}

"""`rdm sweep` throughput for `make bench` (issue 12: points per second on 1 and 2 workers, aim >= 1.8x
on 2; what one point costs).

The short scenario: table5-3 (5.4.3: REDIESTRO's dynamic plant with friction, 13 s, both the original
and the modified AHIC per point) over a grid of 32 values of the modified AHIC's K_p. On a
LocalCluster of 1 and then 2 worker processes (one thread each), started before the clock and warmed
by a first small study (each worker loads the robot once), the measured study's points per second are
its points over the time from their submission to the last result (the engine's
compute_wall_time_s: scheduling, the points, persisting each), best of 3 rounds (a round disturbed by
other work on the shared machine does not count). The ceiling: two CPU-bound processes
side by side against one alone, measured right after (a shared machine rarely gives both cores).
One point's cost: its median time inside the worker
(parse, simulate, summarise, collect), and the same point called in this process without Dask.
"""
from __future__ import annotations

import os
import statistics
import tempfile
import time
from pathlib import Path

POINTS = 32
WARM = 4
ROUNDS = 3                  # measured studies per cluster size, the best one reported
SPEC = """
study: bench-sweep
scenario: table5-3
grid:
  variants.modified.controller.kp: {{start: 60, stop: 160, num: {n}}}
collect:
  error_n: runs.modified.max_abs_force_error_n
"""


def _spec(n: int):
    from rdm import yamlsafe
    from runtime.studies.spec import parse_spec
    return parse_spec(yamlsafe.parse(SPEC.format(n=n), "bench/sweep.py"), Path("."))


def burn(n: int) -> float:
    """Seconds for a CPU-bound pure-Python loop of n steps (no memory traffic, no I/O)."""
    t = time.perf_counter()
    s = 0
    for i in range(n):
        s += i * i
    return time.perf_counter() - t


def machine_parallelism(n: int = 3_000_000) -> float:
    """How many cores two CPU-bound processes get together: 2 x (one alone) / (each side by side); the
    ceiling of any 2-worker speed-up on this machine at this moment."""
    import multiprocessing as mp
    with mp.get_context("spawn").Pool(2) as pool:
        pool.map(burn, [n // 10] * 2)                       # both processes up
        alone = min(pool.apply(burn, (n,)) for _ in range(3))
        pair = min(statistics.mean(pool.map(burn, [n] * 2)) for _ in range(3))
    return 2.0 * alone / pair


def measure(log=print) -> dict:
    from runtime.studies import points
    from runtime.studies.engine import jobs, local_client, run_study
    spec = _spec(POINTS)
    job = jobs(spec)[0]
    points.run(job)                                        # load the robot here first
    serial = []
    for j in jobs(spec)[:8]:
        t = time.perf_counter()
        rec = points.run(j)
        serial.append(time.perf_counter() - t)
        assert rec["status"] == "done", rec
    out = {"points": POINTS, "scenario": "table5-3 (two variants, 13 s)", "serial_point_s": statistics.median(serial)}
    for n in (1, 2):
        load = os.getloadavg()[0]
        client, cluster = local_client(n)
        try:
            with tempfile.TemporaryDirectory() as tmp:
                run_study(_spec(WARM), Path(tmp) / "warm", client=client, quiet=True)
                rounds = [run_study(spec, Path(tmp) / f"run{k}", client=client, quiet=True) for k in range(ROUNDS)]
        finally:
            client.close()
            cluster.close()
        assert all(r["done"] == POINTS for r in rounds), rounds
        s = min(rounds, key=lambda r: r["compute_wall_time_s"])      # the best round (others: disturbed)
        pps = POINTS / s["compute_wall_time_s"]
        busy = s["point_wall_time_s"]["mean"] * POINTS / (n * s["compute_wall_time_s"])
        out[f"workers_{n}"] = {"points_per_s": pps, "compute_wall_time_s": s["compute_wall_time_s"],
                               "point_median_s": s["point_wall_time_s"]["median"], "busy": busy,
                               "load_before": load, "rounds_s": [r["compute_wall_time_s"] for r in rounds]}
        log(f"sweep: {n} worker(s): {pps:.2f} points/s ({POINTS} points in {s['compute_wall_time_s']:.2f} s; "
            f"median point {s['point_wall_time_s']['median'] * 1e3:.0f} ms in the worker; workers busy "
            f"{busy:.0%}; load {load:.2f} before)")
    out["speedup_2"] = out["workers_2"]["points_per_s"] / out["workers_1"]["points_per_s"]
    out["machine_parallelism"] = machine_parallelism()
    log(f"sweep: speed-up {out['speedup_2']:.2f}x on 2 workers; two CPU-bound processes on this machine now: "
        f"{out['machine_parallelism']:.2f}x one")
    w1 = out["workers_1"]
    out["overhead_per_point_s"] = w1["compute_wall_time_s"] / POINTS * (1.0 - w1["busy"])
    return out


TARGET_SPEEDUP = 1.8


def section(R) -> list:
    S = R.get("sweep")
    if not S:
        return []
    if "error" in S:
        return ["## Parameter studies (issue 12)", "", f"Not measured: {S['error']}", ""]
    w1, w2 = S["workers_1"], S["workers_2"]
    return ["## Parameter studies (issue 12)", "",
            " ".join(__doc__.split("\n\n")[1].split()), "",
            "| workers | points/s | wall s | median point ms | workers busy | load before |",
            "|---|---|---|---|---|---|",
            *(f"| {n} | {w['points_per_s']:.2f} | {w['compute_wall_time_s']:.2f} | "
              f"{w['point_median_s'] * 1e3:.0f} | {w['busy']:.0%} | {w['load_before']:.2f} |"
              for n, w in ((1, w1), (2, w2))),
            "",
            "Workers busy: the points' own time over workers x wall time (what the engine leaves idle: "
            "scheduling, results, persisting). A median point slower on 2 workers than on 1 means the machine "
            "did not give both workers a core (other work on it).", "",
            f"Speed-up on 2 workers: **{S['speedup_2']:.2f}×** (aim ≥ {TARGET_SPEEDUP}×); the machine's own "
            f"ceiling right after, two CPU-bound Python processes side by side against one alone: "
            f"{S['machine_parallelism']:.2f}× (the engine: {S['speedup_2'] / S['machine_parallelism']:.0%} of it). "
            f"One point in this "
            f"process without Dask: {S['serial_point_s'] * 1e3:.0f} ms; Dask's and the engine's cost per point on one "
            f"worker (wall per point less the points' mean time): {S['overhead_per_point_s'] * 1e3:.1f} ms.", ""]

"""Batches (issue 11): per-row cost of a 10^4-row `inverse_dynamics` batch against the per-call API in a
Python loop and a Python loop over Pinocchio's `pin.rnea` on the same rows, and its scaling with
`workers` (POSIX threads, the GIL released).

REDIESTRO, 10^4 random states (q, qd, qdd uniform in [-1.5, 1.5], zero wrench). Each row of the table is
timed once per repeat, the rows interleaved over the repeats (a frequency drift or another process hits
every row alike), and reported as the best repeat's wall time / rows (as the C harness keeps the best of
its rounds: a repeat disturbed by the other work of a shared machine does not count), the median
beside. Every loop does the batch's job, the (N, n) torques from the (N, n) stacks, as a user's loop
would: the per-call API's `T[i] = f(Q[i], QD[i], QDD[i])` (views read in place, a new array stored),
its zero-copy form `f(Q[i], QD[i], QDD[i], w, out=T[i])`, and `T[i] = pin.rnea(...)`; the single call
on one prepared state is the Python-call row measured again in this run. The batch is checked against
`pin.rnea` row by row before timing.
"""
from __future__ import annotations

import os
import statistics
import time

import numpy as np

ROWS = 10_000
LARGE = 10 * ROWS       # the workers' scaling again on 10x the rows: a thread's start and a cold cache amortised
TARGET = 3.0            # issue 11: per-row cost of the batch >= 3x lower than the per-call API's


def _per_row_ns(f, rows: int) -> float:
    t = time.perf_counter()
    f()
    return (time.perf_counter() - t) / rows * 1e9


def measure(repeats: int = 15, robot=None, rows: int = ROWS, log=print) -> dict:
    """The module docstring's measurement (REDIESTRO unless `robot`), checked against pin.rnea first."""
    import pinocchio as pin

    import rdm
    from . import pinmodel
    robot = robot if robot is not None else rdm.load("rediestro")
    f, n = robot.inverse_dynamics, robot.n
    rng = np.random.default_rng(11)
    Q, QD, QDD = (rng.uniform(-1.5, 1.5, (rows, n)) for _ in range(3))
    T = np.empty((rows, n))
    pm, _ = pinmodel.pin_model(robot.model)
    pd = pm.createData()
    want = np.array([pin.rnea(pm, pd, Q[i], QD[i], QDD[i]) for i in range(rows)])
    got = f(Q, QD, QDD)
    err = float(np.max(np.abs(got - want) / np.maximum(1.0, np.abs(want))))
    if err > 1e-9:
        raise RuntimeError(f"the batch differs from pin.rnea by {err:.1e} (relative)")
    if not np.array_equal(f(Q, QD, QDD, workers=2), got):
        raise RuntimeError("the 2-worker batch differs from the 1-worker one")
    q, qd, qdd, w = Q[0].copy(), QD[0].copy(), QDD[0].copy(), np.zeros(6)

    def call_loop():
        for i in range(rows):
            T[i] = f(Q[i], QD[i], QDD[i])

    def out_loop():
        for i in range(rows):
            f(Q[i], QD[i], QDD[i], w, out=T[i])

    def pin_loop():
        for i in range(rows):
            T[i] = pin.rnea(pm, pd, Q[i], QD[i], QDD[i])

    def single():
        for _ in range(rows):
            f(q, qd, qdd)

    calls = {"batch": lambda: f(Q, QD, QDD, out=T),
             "batch_new": lambda: f(Q, QD, QDD),
             "batch_2": lambda: f(Q, QD, QDD, out=T, workers=2),
             "call_loop": call_loop, "out_loop": out_loop, "single": single, "pin_loop": pin_loop}
    load_before = os.getloadavg()
    log(f"batch: {rows}-row inverse_dynamics of {robot.name}, {repeats} interleaved repeats "
        f"(load {load_before[0]:.2f})")
    for g in calls.values():         # warm up
        g()
    per = {k: [] for k in calls}
    for _ in range(repeats):
        for k, g in calls.items():
            per[k].append(_per_row_ns(g, rows))
    out = {k: {"ns": min(v), "median": statistics.median(v)} for k, v in per.items()}
    big = [rng.uniform(-1.5, 1.5, (LARGE, n)) for _ in range(3)]
    T_big = np.empty((LARGE, n))
    large = {w: min(_per_row_ns(lambda: f(*big, out=T_big, workers=w), LARGE) for _ in range(max(3, repeats // 3)))
             for w in (1, 2)}
    return {"robot": robot.name, "rows": rows, "repeats": repeats, "ns_per_row": out, "max_rel_diff_pin": err,
            "cpus": os.cpu_count(), "load_before": load_before, "load_after": os.getloadavg(),
            "ratio_call_loop": out["call_loop"]["ns"] / out["batch"]["ns"],
            "ratio_out_loop": out["out_loop"]["ns"] / out["batch"]["ns"],
            "ratio_pin_loop": out["pin_loop"]["ns"] / out["batch"]["ns"],
            "scaling_2": out["batch"]["ns"] / out["batch_2"]["ns"],
            "large": {"rows": LARGE, "ns_1": large[1], "ns_2": large[2], "scaling_2": large[1] / large[2]}}


LABELS = {"batch": "batch, workers=1: `f(Q, QD, QDD, out=T)`",
          "batch_new": "batch, workers=1, new output: `f(Q, QD, QDD)`",
          "batch_2": "batch, workers=2: `f(Q, QD, QDD, out=T, workers=2)`",
          "call_loop": "per-call API in a loop: `for i: T[i] = f(Q[i], QD[i], QDD[i])`",
          "out_loop": "per-call API, zero-copy, in a loop: `for i: f(Q[i], QD[i], QDD[i], w, out=T[i])`",
          "single": "one call on a prepared state: `f(q, qd, qdd)`",
          "pin_loop": "Pinocchio in a loop: `for i: T[i] = pin.rnea(model, data, Q[i], QD[i], QDD[i])`"}


def section(R, note: str = "") -> list:
    """The report's section; `note` ends its summary line (bench.report: when measured separately)."""
    B = R.get("batch")
    if not B:
        return []
    if "error" in B:
        return ["## Batches (issue 11)", "", f"Not measured: {B['error']}", ""]
    ns = B["ns_per_row"]
    lines = ["## Batches (issue 11)", "", " ".join(__doc__.split("\n\n")[1].split()), "",
             f"{B['rows']} rows of {B['robot']}, best of {B['repeats']} repeats; {B['cpus']} CPUs, load average "
             f"{B['load_before'][0]:.2f} before and {B['load_after'][0]:.2f} after (1 min). The batch equals "
             f"`pin.rnea` to {B['max_rel_diff_pin']:.1e} (relative), and workers=2 equals workers=1 bit for bit.", "",
             "| call | ns per row | median | / batch |", "|---|---|---|---|"]
    lines += [f"| {LABELS[k]} | {ns[k]['ns']:.0f} | {ns[k]['median']:.0f} | {ns[k]['ns'] / ns['batch']['ns']:.2f} |"
              for k in LABELS]
    ok = "yes" if B["ratio_call_loop"] >= TARGET else "**no**"
    lines += ["", f"Per-row cost {B['ratio_call_loop']:.1f}× lower than the per-call API's loop (target ≥ {TARGET:.0f}×: "
              f"{ok}), {B['ratio_out_loop']:.1f}× lower than its zero-copy loop, {B['ratio_pin_loop']:.1f}× lower "
              f"than Pinocchio's Python loop; 2 workers "
              f"{B['scaling_2']:.2f}× the rows per second of 1 ({B['large']['scaling_2']:.2f}× on {B['large']['rows']} rows: "
              f"{B['large']['ns_1']:.0f} and {B['large']['ns_2']:.0f} ns per row, best of the repeats).{note}"]
    kernel = R.get("timing", {}).get("rdm:inverse_dynamics", {}).get("ns")
    if kernel:
        lines[-1] += (f" A batch row costs the kernel's call and little else: the same kernel takes {kernel:.0f} ns in "
                      f"the C harness, compiled at -O3 -march=native (the batch runs rdm's portable -O2 build).")
    return lines + [""]

"""`rdm sweep impedance-selection`: the force-controlled axis of Sec. 6.3.1.3 over m^d / b^d choices
(H6-2, H6-3: a softer, faster force loop for a smaller m^d; THESIS-SPEC D.3), on the existing
impedance-step scenario (Sec. 5.3: segment 2 approaches a k_e = 11 000 N/m surface 5 mm ahead under a
20 N force command along z of {C}, kinematic plant, ideal sensor). The thesis defines no response
time (Q-44); here it is the 5 % settling time: from the segment's start to the last instant the
force is farther than 5 % of the desired force from it. Overshoot: the largest excess over the desired
force, in % of it. Both are also computed on the ideal response of (6.3.2) with the surface spring
(runtime/ideal.py, solved exactly), so each point compares the AHIC with the impedance it was given.
"""
from __future__ import annotations

import numpy as np

SETTLE = 0.05               # the band of the settling time, a fraction of the desired force


def response_measures(t: np.ndarray, f: np.ndarray, desired: float) -> dict:
    """response_time_s (5 % settling from t[0]; None if never inside the band at the end),
    overshoot_pct, final_error_n (last sample minus desired)."""
    band = SETTLE * abs(desired)
    outside = np.nonzero(np.abs(f - desired) > band)[0]
    if len(outside) and outside[-1] == len(f) - 1:
        settle = None
    else:
        settle = float(t[outside[-1] + 1] - t[0]) if len(outside) else 0.0
    sign = 1.0 if desired >= 0 else -1.0
    over = max(0.0, float(np.max(sign * (f - desired)))) / abs(desired) * 100.0 if desired else None
    return {"response_time_s": settle, "overshoot_pct": over, "final_error_n": float(f[-1] - desired)}


def figures(results, robot, summary) -> dict:
    """The first run's first force-controlled segment: its measures, and the ideal response's."""
    from .. import ideal
    from ..layout import SEG
    res = results[0]
    cfg, table = res.config, res.plan.table
    k, a = next(((k, s.force_axes[0]) for k, s in enumerate(cfg.task.segments) if s.force_axes and
                 s.force_axes[0] < 3), (None, None))
    if k is None:
        raise ValueError("impedance-selection: the scenario has no force-controlled segment")
    t0, t1 = table[k][SEG.T0], table[k][SEG.T1]
    m = (res.t >= t0) & (res.t <= t1)
    desired = cfg.task.segments[k].F[a]
    out = {f"{n}": v for n, v in response_measures(res.t[m], res.log["F"][m, a], desired).items()}
    _, F = ideal.response(table, res.log["P"][0], ideal.axis_forces(cfg, res.cframe), res.t)
    out.update({f"ideal_{n}": v for n, v in response_measures(res.t[m], F[m, a], desired).items()})
    out["deviation_from_ideal"] = float(np.max(np.abs(res.log["F"][m, a] - F[m, a])) / max(abs(desired), 1e-12))
    return out


def report(cols: list, data: list, spec, out) -> dict:
    """NAME.png: response time and overshoot over (m, b), simulated and ideal; the summary's `best`:
    the fastest point with an overshoot below 5 %."""
    from .table import pyplot, save_figure
    ix = {c: i for i, c in enumerate(cols)}
    pm, pb = spec.parameters[0], spec.parameters[1]
    done = [r for r in data if r[ix["status"]] == "done"]
    ok = [r for r in done if r[ix["response_time_s"]] is not None and r[ix["overshoot_pct"]] < 100 * SETTLE]
    best = min(ok, key=lambda r: r[ix["response_time_s"]], default=None)
    extra = {"settling_band": SETTLE,
             "best": None if best is None else {pm: best[ix[pm]], pb: best[ix[pb]],
                                                "response_time_s": best[ix["response_time_s"]],
                                                "overshoot_pct": best[ix["overshoot_pct"]]}}
    plt = pyplot()
    fig, axes = plt.subplots(2, 2, figsize=(10, 7.5))
    for row, (col, label) in enumerate((("response_time_s", "5 % response time [s]"),
                                        ("overshoot_pct", "overshoot [%]"))):
        for c, prefix in enumerate(("", "ideal_")):
            ax = axes[row, c]
            pts = [(r[ix[pm]], r[ix[pb]], r[ix[prefix + col]]) for r in done]
            good = [p for p in pts if p[2] is not None]
            bad = [p for p in pts if p[2] is None]
            if good:
                sc = ax.scatter([p[0] for p in good], [p[1] for p in good], c=[p[2] for p in good], s=90,
                                cmap="viridis")
                fig.colorbar(sc, ax=ax).set_label(label, fontsize=8)
                for p in good:
                    ax.annotate(f"{p[2]:.2g}", (p[0], p[1]), fontsize=6, xytext=(4, 4), textcoords="offset points")
            if bad:
                ax.scatter([p[0] for p in bad], [p[1] for p in bad], marker="x", c="tab:red", s=50,
                           label="does not settle")
                ax.legend(fontsize=7)
            faults = [(r[ix[pm]], r[ix[pb]]) for r in data if r[ix["status"]] != "done"]
            if faults:
                ax.scatter(*zip(*faults), marker="s", facecolors="none", edgecolors="k", s=90)
            ax.set_xscale("log")
            ax.set_yscale("log")
            ax.set_xlabel(f"{pm} [kg]", fontsize=8)
            ax.set_ylabel(f"{pb} [N s/m]", fontsize=8)
            ax.set_title(("AHIC (simulated)" if not prefix else "ideal impedance (6.3.2)") + f": {label}", fontsize=9)
            ax.grid(alpha=0.3, which="both")
    fig.suptitle(f"{spec.study}: {spec.description}", fontsize=9)
    extra["plots"] = [save_figure(fig, out / f"{spec.study}.png")]
    return extra

"""`rdm sweep friction-robustness`: Monte Carlo over the friction-model error and the force sensor's
noise on the Table 5-3 task (5.4.3, Figure 5.24), original against modified AHIC. The model error:
the controller compensates friction (5.2.15) with friction_scale times the plant's true Coulomb and
viscous coefficients (1 = exact, 1.3 the over-estimate of Fig. 5.18, 0 = none); the noise: white
noise of noise_n N on each force channel before the JR3 filter. Per point and variant, the force
error (mean - desired) of the 60, 80 and 40 N segments and the largest of them; the report gives
their distribution per variant over the points where that variant ran through (mean, median, 95th
percentile, max), each variant's faults (a point faults when either does), and the plot.
"""
from __future__ import annotations

import numpy as np

VARIANTS = ("original", "modified")


def _stats(v) -> dict | None:
    v = np.array([x for x in v if x is not None], float)
    if not len(v):
        return None
    return {"mean": float(v.mean()), "median": float(np.median(v)), "p95": float(np.percentile(v, 95)),
            "max": float(v.max()), "n": int(len(v))}


def report(cols: list, data: list, spec, out) -> dict:
    """The |force error| distributions per variant and NAME.png (histograms; error against each
    parameter)."""
    from .table import pyplot, save_figure
    ix = {c: i for i, c in enumerate(cols)}
    ran = [r for r in data if r[ix["status"]] in ("done", "fault")]
    fine = {v: [r for r in ran if r[ix[f"{v}_fault"]] is None] for v in VARIANTS}     # that variant ran through
    errs = {v: [r[ix[f"{v}_max_abs_force_error_n"]] for r in fine[v]] for v in VARIANTS}
    extra = {"max_abs_force_error_n": {v: _stats(e) for v, e in errs.items()},
             "segment_force_error_n": {v: {c.split("_", 1)[1]: _stats([r[ix[c]] for r in fine[v]])
                                           for c in cols if c.startswith(f"{v}_err_")} for v in VARIANTS},
             "faults": {v: len(ran) - len(fine[v]) for v in VARIANTS}}
    plt = pyplot()
    params = list(spec.parameters)
    fig, axes = plt.subplots(1, 1 + len(params), figsize=(4.6 * (1 + len(params)), 4.2), squeeze=False)
    ax = axes[0, 0]
    top = max([x for e in errs.values() for x in e if x is not None] or [1.0])
    bins = np.linspace(0, top * 1.02, 25)
    for v, colour in zip(VARIANTS, ("tab:orange", "tab:blue")):
        ax.hist([x for x in errs[v] if x is not None], bins=bins, alpha=0.6, color=colour, label=f"{v} AHIC")
    ax.set_xlabel("max |mean - desired force| over the 60/80/40 N segments [N]", fontsize=8)
    ax.set_ylabel("points")
    ax.legend(fontsize=8)
    for ax, p in zip(axes[0, 1:], params):
        for v, colour in zip(VARIANTS, ("tab:orange", "tab:blue")):
            pts = [(r[ix[p]], r[ix[f"{v}_max_abs_force_error_n"]]) for r in fine[v]]
            if pts:
                ax.scatter(*zip(*pts), s=12, c=colour, label=v, alpha=0.8)
            bad = [r[ix[p]] for r in ran if r[ix[f"{v}_fault"]] is not None]
            if bad:
                ax.scatter(bad, [0.0] * len(bad), marker="x", s=30, c=colour,
                           label=f"{v}: fault ({len(bad)})")
        ax.set_xlabel(p, fontsize=8)
        ax.set_ylabel("max |force error| [N]", fontsize=8)
        ax.legend(fontsize=8)
    for ax in axes[0]:
        ax.grid(alpha=0.3)
    fig.suptitle(f"{spec.study}: {spec.description} ({len(ran)} points; faults: "
                 + ", ".join(f"{v} {n}" for v, n in extra["faults"].items()) + ")", fontsize=9)
    extra["plots"] = [save_figure(fig, out / f"{spec.study}.png")]
    return extra

"""PNG plots of scenario runs (matplotlib, Agg), in the manner of the thesis figures.

Forces are what the robot exerts on the environment (the project's convention); the normal force
on a surface is plotted positive when the robot pushes into it, whatever the axes of {C}.
"""
from __future__ import annotations

import textwrap
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from rdm.build import write_atomic  # noqa: E402
from .ideal import axis_forces  # noqa: E402
from .layout import SEG  # noqa: E402

TITLE_WIDTH = 80          # characters per title line


def save(fig, path: Path):
    """Write the PNG atomically (rdm.build.write_atomic)."""
    try:
        return write_atomic(path, lambda f: fig.savefig(f, format="png", dpi=110, bbox_inches="tight"))
    finally:
        plt.close(fig)


def _figure(nrows, title, **kw):
    fig, axes = plt.subplots(nrows, 1, figsize=(9, 3 + 2 * nrows), sharex=True, layout="constrained", **kw)
    fig.suptitle(textwrap.fill(title, TITLE_WIDTH))
    return fig, axes


def _normal(res):
    """(axis of {C}, sign, y label) of the force to plot: the force on the surface, + = pushing into
    it, when the surface normal is along an axis of {C}; else the force the robot exerts along z_C."""
    spring = axis_forces(res.config, res.cframe).spring
    if spring is not None:
        return spring[0], -spring[1], "force on the surface [N]\n+ = pushing into it"
    return 2, 1.0, "force the robot exerts\nalong z_C [N]"


def _desired_force(res, axis):
    t, table = res.t, res.plan.table
    fd = np.full(len(t), np.nan)
    for row in table:
        m = (t >= row[SEG.T0]) & (t <= row[SEG.T1])
        if row[SEG.S + axis] < 0.5:
            fd[m] = row[SEG.F + axis]
    return fd


def force_plot(results, out: Path, title: str):
    """Figure 5.24: interaction force along the force-controlled axis, all variants on one plot."""
    fig, (a1, a2) = _figure(2, title, gridspec_kw={"height_ratios": [3, 2]})
    axis, sign, label = _normal(results[0])
    for res in results:
        a1.plot(res.t, sign * res.log["F"][:, axis],
                label=f"{res.name} AHIC" if res.name in ("original", "modified") else res.name)
        a2.plot(res.t, 1000 * res.log["P"][:, axis], label=res.name)
    a1.plot(results[0].t, sign * _desired_force(results[0], axis), "k--", lw=1, label="desired")
    a1.set_ylabel(label)
    a1.legend()
    a1.grid(alpha=0.3)
    a2.axhline(0, color="k", lw=0.8, ls=":")
    a2.set_ylabel(f"tool {'xyz'[axis]} in {{C}} [mm]")
    a2.set_xlabel("time [s]")
    a2.legend()
    a2.grid(alpha=0.3)
    return save(fig, out)


def self_motion_plot(results, out: Path, title: str):
    """Figures 5.14/5.15: joint-2 rate and position-error norm for each lambda."""
    fig, (a1, a2) = _figure(2, title)
    for res in results:
        a1.plot(res.t, res.log["qd"][:, 1], label=res.name)
        a2.plot(res.t, np.linalg.norm(res.log["P"] - res.log["Pd"], axis=1), label=res.name)
    a1.set_ylabel("joint 2 rate [rad/s]")
    a1.legend()
    a1.grid(alpha=0.3)
    a2.set_ylabel("position error norm [m]")
    a2.set_xlabel("time [s]")
    a2.set_yscale("log")
    a2.legend()
    a2.grid(alpha=0.3)
    return save(fig, out)


def impedance_plot(res, X, F, out: Path, title: str):
    """Figures 5.7 and 5.8: AHIC response against the ideal impedance."""
    t = res.t
    fig, axes = plt.subplots(2, 2, figsize=(11, 7), layout="constrained")
    fig.suptitle(textwrap.fill(title, TITLE_WIDTH + 20))
    for a, ax in zip(range(3), (axes[0, 0], axes[0, 1], axes[1, 0])):
        c = "xyz"[a]
        ax.plot(t, 1000 * (res.log["P"][:, a] - res.log["Pd"][:, a]), label="AHIC")
        ax.plot(t, 1000 * (X[:, a] - res.log["Pd"][:, a]), "--", label="ideal impedance")
        ax.set_ylabel(f"tool {c} - desired {c}_d, {{C}} [mm]")
        ax.set_xlabel("time [s]")
        ax.grid(alpha=0.3)
        ax.legend()
    ax = axes[1, 1]
    axis, sign, label = _normal(res)
    ax.plot(t, sign * res.log["F"][:, axis], label="AHIC")
    ax.plot(t, sign * F[:, axis], "--", label="ideal impedance")
    ax.set_ylabel(label + (" (and the\nexternal force on the tool)" if res.config.external else ""))
    ax.set_xlabel("time [s]")
    ax.grid(alpha=0.3)
    ax.legend()
    return save(fig, out)


def surface_plot(res, out: Path, title: str):
    """Figures 6.15/6.16: interaction forces and position errors."""
    t = res.t
    fig, (a1, a2, a3) = _figure(3, title)
    axis, sign, label = _normal(res)
    a1.plot(t, sign * res.log["F"][:, axis], label="AHIC")
    a1.plot(t, sign * _desired_force(res, axis), "k--", lw=1, label="desired")
    a1.set_ylabel(label)
    a1.legend()
    a1.grid(alpha=0.3)
    for a in (b for b in range(3) if b != axis):
        a2.plot(t, res.log["F"][:, a], label=f"f{'xyz'[a]}")
    a2.set_ylabel("force along the surface\n(friction), {C} axes [N]")
    a2.legend()
    a2.grid(alpha=0.3)
    for a in (b for b in range(3) if b != axis):
        a3.plot(t, 1000 * (res.log["P"][:, a] - res.log["Pd"][:, a]), label=f"{'xyz'[a]} error")
    a3.set_ylabel("position error in {C} [mm]")
    a3.set_xlabel("time [s]")
    a3.legend()
    a3.grid(alpha=0.3)
    return save(fig, out)


def measures_plot(results, series: dict, out: Path, title: str):
    """What an experiment measures over time (runtime.scenarios.ch4): one panel per quantity, every
    variant on it. `series`: {variant: {panel label: values over that run's t}}; 2-D values (t x k)
    are k lines in the variant's colour, solid, dashed, dotted, dash-dotted in column order."""
    labels = list(dict.fromkeys(k for per in series.values() for k in per))
    fig, axes = _figure(len(labels), title)
    for ax, label in zip(np.atleast_1d(axes), labels):
        for k, res in enumerate(results):
            y = series.get(res.name, {}).get(label)
            if y is not None:
                lines = ax.plot(res.t, y, color=f"C{k}", lw=1.0 if np.ndim(y) == 2 else 1.5)
                for j, line in enumerate(lines):
                    line.set_linestyle(("-", "--", ":", "-.")[j % 4])
                lines[0].set_label(res.name)
        ax.set_ylabel(textwrap.fill(label, 24))
        ax.grid(True, alpha=0.3)
    np.atleast_1d(axes)[0].legend(loc="best", fontsize=8)
    np.atleast_1d(axes)[-1].set_xlabel("t [s]")
    return save(fig, out)

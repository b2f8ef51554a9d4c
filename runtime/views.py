"""Views of the Chapter 3 configuration-control runs (PNG, matplotlib Agg, like runtime/plots.py).

`runs` is a dict {variant name: Run} (runtime.avoidance.Run: t, log, pairs, obstacles, prim_names), all of
one scenario. Lengths are shown in mm, angles in degrees.

- `gaps_plot`: gap to each obstacle with its SOI margin (soi - radius: rows are active below it) and
  the zero line, the self-collision minimum gap, position and orientation error norms, cond([J_P; J_O])
  and W_v (Figures 3.12-3.18 in one page);
- `joints_plot`: the joint angles of every variant with the robot's limits and, where given, the
  JLA limits and the buffers inside the limits (Fig 2.9);
- `margins_plot`: each joint's distance to its nearer limit over time, every variant;
- `planar_snapshots`: for an arm moving in the base x-y plane (planar3), the links as segments at
  evenly spaced instants with the tip's path and the desired path, one panel per variant (Figs 2.7-2.8);
- `snapshots`: the arm's primitives and the obstacles with their SOI (translucent) at key instants
  (start, each variant's instant of minimum gap, end), one row per variant at the same instants (CA
  off above CA on for the H3 cases), one view angle and equal axis scales everywhere.
"""
from __future__ import annotations

import textwrap
from pathlib import Path

import numpy as np

from .plots import TITLE_WIDTH, plt, save

ARM, BASE, OBSTACLE, CLOSE = "#d9822b", "#8c8c8c", "#3b7dd8", "#d62728"
VIEW = (22.0, -58.0)              # elevation, azimuth (deg) of every 3-D view
FLOOR = 1e-4                      # error plots are logarithmic, errors below this drawn at it


def gaps_plot(runs: dict, out: Path, title: str):
    """Distances, tracking errors and conditioning over time, every variant on each panel."""
    first = next(iter(runs.values()))
    obstacles = tuple(first.obstacles)
    panels = (["obstacles"] if obstacles else []) + ["self", "position", "orientation", "cond"]
    fig, axes = plt.subplots(len(panels), 1, figsize=(9, 2.6 * len(panels) + 1), sharex=True,
                             layout="constrained", squeeze=False)
    fig.suptitle(textwrap.fill(title, TITLE_WIDTH))
    ax = dict(zip(panels, axes[:, 0]))
    styles = ["-", "--", ":", "-."]
    for v, (name, run) in enumerate(runs.items()):
        colour = f"C{v}"
        log = run.log
        if obstacles:
            for k, ob in enumerate(obstacles):
                ax["obstacles"].plot(run.t, 1000 * log["gap_obstacle"][:, k], color=colour,
                                     ls=styles[k % len(styles)], label=f"{name}: {ob.name}")
        ax["self"].plot(run.t, 1000 * log["gap_self"], color=colour, label=name)
        ax["position"].plot(run.t, np.maximum(1000 * np.linalg.norm(log["ep"], axis=1), FLOOR), color=colour,
                            label=name)
        ax["orientation"].plot(run.t, np.maximum(np.degrees(np.linalg.norm(log["eo"], axis=1)), FLOOR),
                               color=colour, label=name)
        ax["cond"].plot(run.t, log["cond"], color=colour, label=f"{name}: cond")
        ax["cond"].plot(run.t, log["wv"], color=colour, ls="--", label=f"{name}: W_v")
    if obstacles:
        a = ax["obstacles"]
        for k, ob in enumerate(obstacles):
            a.axhline(1000 * (ob.soi - ob.radius), color="0.4", lw=0.8, ls=styles[k % len(styles)])
        a.axhline(0, color="k", lw=1)
        a.set_ylabel("gap arm - obstacle [mm]\n(grey: SOI margin)")
    ax["self"].axhline(0, color="k", lw=1)
    ax["self"].set_ylabel("self-collision\nminimum gap [mm]")
    for key in ("position", "orientation"):           # log: a free sub-task's error would hide the other's
        ax[key].set_yscale("log")
    ax["position"].set_ylabel(f"position error\n|P^d - P| [mm] (>= {FLOOR:g})")
    ax["orientation"].set_ylabel(f"orientation error\n|e_O| [deg] (>= {FLOOR:g})")
    ax["cond"].set_ylabel("cond [J_P; J_O] (m, rad)\nand W_v")
    ax["cond"].set_yscale("log")
    axes[-1, 0].set_xlabel("time [s]")
    for a in ax.values():
        a.grid(alpha=0.3)
        a.legend(fontsize=7, ncol=2)
    return save(fig, out)


def joints_plot(runs: dict, robot, out: Path, title: str, jla_limits=None, tracked=None, buffer=None):
    """q_i(t) in degrees for every variant, the robot's joint limits (dashed) and the JLA limits
    (`jla_limits` = (lower, upper) arrays in rad, dotted) where a variant used them, with `buffer`
    (rad) the buffer bands inside them (shaded); `tracked` {variant: runtime.tracking.Tracked}: the
    measured angles of the PID-tracked arm (thin dashed)."""
    n = robot.dof
    rows = (n + 1) // 2
    fig, axes = plt.subplots(rows, 2, figsize=(11, 1.9 * rows + 1), sharex=True, layout="constrained",
                             squeeze=False)
    fig.suptitle(textwrap.fill(title, TITLE_WIDTH + 20))
    for i in range(n):
        a = axes[i // 2, i % 2]
        for v, (name, run) in enumerate(runs.items()):
            a.plot(run.t, np.degrees(run.log["q"][:, i]), color=f"C{v}", label=f"{name} set point" if tracked else name)
            if tracked and name in tracked:
                a.plot(tracked[name].t, np.degrees(tracked[name].q[:, i]), color=f"C{v}", ls="--", lw=0.9,
                       label=f"{name} measured (PID)")
        link = robot.model.links[i]
        lo, hi = np.degrees([link.lower, link.upper])
        q = np.degrees(np.concatenate([r.log["q"][:, i] for r in runs.values()]))
        span = max(q.max() - q.min(), 10.0)
        for lim in (lo, hi):                       # a limit far outside the motion would flatten it
            if q.min() - span <= lim <= q.max() + span:
                a.axhline(lim, color="k", ls="--", lw=0.9)
        if jla_limits is not None:
            for lim, side in zip(np.degrees([jla_limits[0][i], jla_limits[1][i]]), (1, -1)):
                if q.min() - span <= lim <= q.max() + span:
                    a.axhline(lim, color="C3", ls=":", lw=1.2)
                    if buffer:
                        a.axhspan(lim, lim + side * np.degrees(buffer), color="C3", alpha=0.12, lw=0)
        a.set_ylabel(f"q{i + 1} [deg]")
        a.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=7)
    if n % 2:
        axes[-1, 1].set_axis_off()
        axes[-2, 1].xaxis.set_tick_params(labelbottom=True)
        axes[-2, 1].set_xlabel("time [s]")
    for a in axes[-1]:
        a.set_xlabel("time [s]")
    return save(fig, out)


def joint_margins(q, lower, upper) -> np.ndarray:
    """Each joint's distance to its nearer limit (same units as q; < 0 past it), per row of q."""
    return np.minimum(q - np.asarray(lower), np.asarray(upper) - q)


def margins_plot(runs: dict, robot, out: Path, title: str, buffer=None):
    """Each joint's margin to its nearer robot limit (deg) over time for every variant; the zero
    line (the limit) and, with `buffer` (rad), the buffer's edge."""
    n = robot.dof
    lower, upper = np.array(robot.model.lower), np.array(robot.model.upper)
    fig, axes = plt.subplots(n, 1, figsize=(9, 1.8 * n + 1), sharex=True, layout="constrained", squeeze=False)
    fig.suptitle(textwrap.fill(title, TITLE_WIDTH))
    for i, a in enumerate(axes[:, 0]):
        for v, (name, run) in enumerate(runs.items()):
            a.plot(run.t, np.degrees(joint_margins(run.log["q"], lower, upper)[:, i]), color=f"C{v}", label=name)
        a.axhline(0, color="k", lw=1)
        if buffer:
            a.axhline(np.degrees(buffer), color="C3", ls=":", lw=1.2, label="buffer edge")
        a.set_ylabel(f"q{i + 1} margin [deg]")
        a.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=7, ncol=3)
    axes[-1, 0].set_xlabel("time [s]")
    return save(fig, out)


def is_planar(robot, q, tol=1e-9) -> bool:
    """True if at q every link frame lies in the base x-y plane with its z axis along the base z
    (the arm moves in that plane: revolute joints about z)."""
    o, R = robot.link_frames(np.asarray(q, float))
    return bool(np.all(np.abs(o[:, 2]) < tol) and np.all(np.abs(np.abs(R[:, 2, 2]) - 1) < tol))


def planar_snapshots(runs: dict, robot, out: Path, title: str, frames: int = 7):
    """One panel per variant in the base x-y plane: the links (joint to joint to the tool point) at
    `frames` evenly spaced instants (light to dark), the tip's path (solid) and the desired (dashed)."""
    names = list(runs)
    cols = min(len(names), 3)
    rows = (len(names) + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(4.6 * cols, 4.4 * rows + 0.6), layout="constrained",
                             squeeze=False)
    fig.suptitle(textwrap.fill(title, TITLE_WIDTH + 20))
    chains = {name: [np.vstack([np.zeros(3), robot.link_frames(run.log["q"][k])[0]])
                     for k in np.linspace(0, len(run.t) - 1, frames).round().astype(int)] for name, run in runs.items()}
    pts = np.vstack([c for cs in chains.values() for c in cs])
    lo, hi = pts.min(0) - 0.15, pts.max(0) + 0.15
    for a, name in zip(axes.ravel(), names):
        run = runs[name]
        idx = np.linspace(0, len(run.t) - 1, frames).round().astype(int)
        for j, (k, pts) in enumerate(zip(idx, chains[name])):
            shade = 0.25 + 0.75 * j / max(frames - 1, 1)
            a.plot(pts[:, 0], pts[:, 1], "-o", color=ARM, alpha=shade, ms=3, lw=2,
                   label=f"t = {run.t[k]:.1f} s" if j in (0, frames - 1) else None)
        a.plot(run.log["P"][:, 0], run.log["P"][:, 1], color="k", lw=1, label="tip")
        a.plot(run.log["Pd"][:, 0], run.log["Pd"][:, 1], color="C3", ls="--", lw=1, label="desired")
        a.set_aspect("equal")
        a.set_xlim(lo[0], hi[0])
        a.set_ylim(lo[1], hi[1])
        a.set_title(name, fontsize=9)
        a.set_xlabel("x [m]")
        a.set_ylabel("y [m]")
        a.grid(alpha=0.3)
        a.legend(fontsize=7)
    for a in axes.ravel()[len(names):]:
        a.set_axis_off()
    return save(fig, out)


def key_instants(runs: dict, most: int = 5) -> list:
    """[(label, step index)] shared by every variant: the start, each variant's instant of minimum gap
    over all checked pairs (so CA off and on are seen at the same instants), the end; at most `most`."""
    last = min(len(r.t) for r in runs.values()) - 1
    marks = {0: ["start"], last: ["end"]}
    for name, run in runs.items():
        k = min(int(np.argmin(run.log["gap_min"])), last)
        marks.setdefault(k, []).append(f"{name}'s minimum gap")
    keys = sorted(marks)
    if len(keys) > most:                               # keep the start, the end and the first minima
        keys = sorted(keys[:1] + keys[-1:] + [k for k in keys[1:-1]][:most - 2])
    return [(", ".join(marks[k]), k) for k in keys]


def _surface(a, kind, p0, p1, r, colour, alpha, res=14):
    """Draw one primitive: a sphere; a cylinder (tube and flat caps); a capsule (tube and end spheres)."""
    if kind == "sphere":
        u, v = np.meshgrid(np.linspace(0, 2 * np.pi, res), np.linspace(0, np.pi, res // 2 + 1))
        a.plot_surface(p0[0] + r * np.cos(u) * np.sin(v), p0[1] + r * np.sin(u) * np.sin(v),
                       p0[2] + r * np.cos(v), color=colour, alpha=alpha, linewidth=0, shade=True)
        return
    e = p1 - p0
    e1 = np.cross(e, [1.0, 0, 0] if abs(e[0]) < 0.9 * np.linalg.norm(e) else [0, 1.0, 0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(e / np.linalg.norm(e), e1)
    phi = np.linspace(0, 2 * np.pi, res)
    ring = r * (np.outer(np.cos(phi), e1) + np.outer(np.sin(phi), e2))          # (res, 3)
    X = np.stack([p0 + ring, p1 + ring])
    a.plot_surface(X[..., 0], X[..., 1], X[..., 2], color=colour, alpha=alpha, linewidth=0, shade=True)
    for c in (p0, p1):
        if kind == "cylinder":
            X = np.stack([c + 0 * ring, c + ring])
            a.plot_surface(X[..., 0], X[..., 1], X[..., 2], color=colour, alpha=alpha, linewidth=0, shade=True)
        else:
            _surface(a, "sphere", c, c, r, colour, alpha, res)


def kind_of(shape) -> str:
    return type(shape).__name__.lower()


def ends(shape):
    p0 = shape.center if kind_of(shape) == "sphere" else shape.p0
    p1 = shape.center if kind_of(shape) == "sphere" else shape.p1
    return np.asarray(p0), np.asarray(p1)


def snapshots(runs: dict, robot, out: Path, title: str, place):
    """One row per variant, one column per key instant (`key_instants`); `place(robot, q)` gives the
    world-placed arm primitives [(name, shape)] (runtime.avoidance.place_primitives). The closest pair
    of the instant is joined by a red line."""
    instants = key_instants(runs)
    rows = [(name, run, instants) for name, run in runs.items()]
    cols = len(instants)
    fig = plt.figure(figsize=(4.2 * cols, 4.2 * len(rows) + 0.6), layout="constrained")
    fig.suptitle(textwrap.fill(title, TITLE_WIDTH + 20))
    scenes = []
    for r, (name, run, instants) in enumerate(rows):
        for c, (label, i) in enumerate(instants):
            arm = place(robot, run.log["q"][i])
            obs = [(ob, ob.at(run.t[i])) for ob in run.obstacles]
            scenes.append((r * cols + c + 1, name, run, label, i, arm, obs))
    pts = [p for *_, arm, obs in scenes for p in
           [e for _, s in arm for e in ends(s)] + [np.asarray(x) for _, (p0, p1, *_r) in obs for x in (p0, p1)]]
    pts = np.array(pts)
    centre = 0.5 * (pts.min(0) + pts.max(0))
    half = 0.5 * (pts.max(0) - pts.min(0)).max() + 0.2
    for cell, name, run, label, i, arm, obs in scenes:
        a = fig.add_subplot(len(rows), cols, cell, projection="3d")
        for pname, s in arm:
            p0, p1 = ends(s)
            _surface(a, kind_of(s), p0, p1, s.radius, BASE if pname.startswith("base") else ARM, 1.0)
        for ob, (p0, p1, *_r) in obs:
            p0, p1 = np.asarray(p0), np.asarray(p1)
            _surface(a, ob.kind, p0, p1, ob.radius, OBSTACLE, 0.9)
            if ob.soi > ob.radius:
                _surface(a, ob.kind, p0, p1, ob.soi, OBSTACLE, 0.12)
        _closest_line(a, run, i, arm, obs)
        a.view_init(*VIEW)
        for setlim, m in zip((a.set_xlim, a.set_ylim, a.set_zlim), centre):
            setlim(m - half, m + half)
        a.set_box_aspect((1, 1, 1))
        a.set_xlabel("x [m]", fontsize=7)
        a.set_ylabel("y [m]", fontsize=7)
        a.set_zlabel("z [m]", fontsize=7)
        a.tick_params(labelsize=6)
        a.set_title(f"{name}: t = {run.t[i]:.2f} s, gap {1000 * run.log['gap_min'][i]:.0f} mm\n({label})", fontsize=9)
    return save(fig, out)


def shape_named(name, arm, obs, t):
    """The shape called `name` at t: an arm primitive or an obstacle (its real surface)."""
    for n, s in arm:
        if n == name:
            return s
    for ob, _ in obs:
        if ob.name == name:
            return ob.shape(t)
    return None


def _closest_line(a, run, i, arm, obs):
    from .geometry import closest
    k = int(run.log["pair_min"][i])
    if not 0 <= k < len(run.pairs):
        return
    sa, sb = (shape_named(n, arm, obs, run.t[i]) for n in run.pairs[k])
    if sa is None or sb is None:
        return
    _, pa, pb = closest(sa, sb)
    a.plot(*np.stack([pa, pb]).T, color=CLOSE, lw=2)

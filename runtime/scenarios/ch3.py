"""The configuration-control experiments: scenario files of `kind: configuration-control` (Chapter 3's
ch3-*.yaml on REDIESTRO, Chapter 2's planar ch2-jla.yaml).

A kinematic simulation of the velocity-level configuration controller (runtime.avoidance, thesis
3.3.7-3.3.11 with W_v, JLA, SOCA/MOCA and SCA rows) from an initial configuration along a straight-line
tool trajectory (THESIS-SPEC A.2), 10 ms steps; for the hardware cases (`track: true`) the joint
trajectory is then tracked by independent joint PID at 200 Hz on the simulated dynamic arm with
friction (runtime.tracking.track, Appendix D), as REDIESTRO ran the off-line trajectories.

    scenario: ch3-jla
    kind: configuration-control
    description: ...
    initial: {q_deg: [7 angles]}           # or q: [rad]
    trajectory:                            # the tool's line from FK(q0) (A.2: position linear in t,
      duration_s: 8                        #  orientation about the fixed axis of R1 R0^T)
      settle_s: 2                          # the final pose held afterwards (default 0)
      position_mm: [500, 500, 1102.3]      # final tool position, base frame; or move_mm: [dx, dy, dz];
                                           #  neither: the position is held
      rotation: [[r11, r12, r13], [...], [...]]   # final rotation (rows), or
      rotate: {axis: [x, y, z], angle_deg: a}     # R1 = Rot(axis, a) R0 (base axes); neither: held
    settings: {...}                        # runtime.avoidance.Settings fields, SI (m, rad, s); a field
                                           #  written NAME_deg / NAME_mm is in degrees / mm; in the
                                           #  lists jla_lower_deg / jla_upper_deg null = the robot's limit
    obstacles: [...]                       # runtime.obstacles.parse (mm)
    track: false                           # true: track the joint trajectory (H3 cases)
    watch: {joint: 2, at_s: 2.0}           # optional: report that joint's reversals and value at at_s
    thesis: {...}                          # the thesis' figures, copied into summary.json
    variants:                              # name: overrides of initial, trajectory, settings,
      jla_off: {settings: {jla: false}}    #  obstacles, track, watch, thesis

Outputs in DIR: summary.json ("runs": per variant the fields of the issue, plus extras: each joint's
minimum margin to its limits, the optimisation task's index at the start and end), NAME.png (gaps,
errors, cond/W_v), NAME_joints.png (limits, JLA buffers), NAME_margins.png, NAME_snapshots.png (3-D, or
the x-y plane for a planar arm: ch2-jla), replay.html, log_<variant>.npz.
"""
from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np

from rdm import yamlsafe
from rdm.build import write_atomic
from rdm.errors import RdmFault, RdmInputError

from ..config import variant_documents
from ..avoidance import ConfigurationControl, Settings, collision_fields, line_trajectory, place_primitives
from ..frames import expso3
from ..tracking import halfway_lag, track
from ..yamlio import Fields

KIND = "configuration-control"
TOP = {"scenario", "kind", "description", "initial", "trajectory", "settings", "obstacles", "track", "watch",
       "thesis", "variants"}
OVERRIDABLE = {"initial", "trajectory", "settings", "obstacles", "track", "watch", "thesis"}
DEG, MM = math.pi / 180.0, 1e-3
UNIT_SUFFIXES = {"_deg": DEG, "_mm": MM}
CHOICES = {"wv_mode": ("fixed", "time-varying"), "wc_mode": ("fixed", "colbaugh"),
           "opt": ("none", "jla-p", "compatibility")}
JOINT_VECTORS = ("opt_k", "angle_c")           # Settings fields of n numbers (default None)
MAX_DURATION_S = 600.0             # 60 000 steps of 10 ms


@dataclasses.dataclass
class Variant:
    name: str
    q0: np.ndarray
    traj: dict                # duration, settle, p1/move, R1/rotate (parsed)
    settings: object          # runtime.avoidance.Settings
    obstacles: tuple
    track: bool
    watch: dict | None
    thesis: dict


@dataclasses.dataclass
class Ch3Scenario:
    name: str
    description: str
    variants: list
    source: str


def parse(doc: yamlsafe.Document, robot) -> Ch3Scenario:
    top = Fields(doc, (), TOP, ("scenario", "kind", "initial", "trajectory"))
    name = top.string("scenario")
    top.string("kind", choices=(KIND,))
    desc = str(top.obj.get("description", "") or "")
    out = [_variant(vdoc, str(vname), robot) for vname, vdoc in variant_documents(doc, top, OVERRIDABLE)]
    return Ch3Scenario(name, desc, out, doc.source)


def _variant(doc, vname, robot) -> Variant:
    from .. import obstacles as obstacles_mod
    top = Fields(doc, ())
    n = robot.dof
    ini = top.sub("initial", {"q_deg", "q"})
    if ini.has("q_deg") == ini.has("q"):
        ini.fail("q_deg", "give exactly one of q_deg (degrees) or q (radians)")
    q0 = np.array(ini.vector("q_deg", n)) * DEG if ini.has("q_deg") else np.array(ini.vector("q", n))
    tr = top.sub("trajectory", {"duration_s", "settle_s", "position_mm", "move_mm", "rotation", "rotate"},
                 ("duration_s",))
    traj = {"duration": tr.number("duration_s", positive=True, maximum=MAX_DURATION_S),
            "settle": tr.number("settle_s", 0.0, minimum=0.0, maximum=MAX_DURATION_S)}
    if tr.has("position_mm") and tr.has("move_mm"):
        tr.fail("move_mm", "give at most one of position_mm and move_mm")
    if tr.has("position_mm"):
        traj["p1"] = np.array(tr.vector("position_mm", 3)) * MM
    if tr.has("move_mm"):
        traj["move"] = np.array(tr.vector("move_mm", 3)) * MM
    if tr.has("rotation") and tr.has("rotate"):
        tr.fail("rotate", "give at most one of rotation and rotate")
    if tr.has("rotation"):
        traj["R1"] = _rotation(tr, "rotation")
    if tr.has("rotate"):
        ro = tr.sub("rotate", {"axis", "angle_deg"}, ("axis", "angle_deg"))
        axis = np.array(ro.vector("axis", 3))
        if not np.linalg.norm(axis) > 0:
            ro.fail("axis", "must be a non-zero vector")
        traj["rotate"] = (axis / np.linalg.norm(axis), ro.number("angle_deg") * DEG)
    settings = _settings(top, robot)
    obstacles = obstacles_mod.parse(doc.data.get("obstacles"), doc.source, doc=doc)
    watch = None
    if top.has("watch"):
        wa = top.sub("watch", {"joint", "at_s"}, ("joint",))
        watch = {"joint": int(wa.number("joint", integer=True, minimum=1, maximum=n)),
                 "at_s": wa.number("at_s", 0.0, minimum=0.0)}
    thesis = doc.data.get("thesis") or {}
    if not isinstance(thesis, dict):
        top.fail("thesis", "expected a mapping of the thesis' figures")
    return Variant(vname, q0, traj, settings, obstacles, top.boolean("track", False), watch, thesis)


def _rotation(f: Fields, key) -> np.ndarray:
    raw = f.obj.get(key)
    if not (isinstance(raw, list) and len(raw) == 3):
        f.fail(key, "expected 3 rows of 3 numbers")
    R = np.array([[_num(f, (key, i, j), raw[i], j) for j in range(3)] for i in range(3)])
    u, s, vt = np.linalg.svd(R)
    if np.max(np.abs(s - 1)) > 1e-2 or np.linalg.det(R) < 0:
        f.fail(key, "is not a rotation (rows must be orthonormal to 1e-2, determinant +1)")
    return u @ vt                 # the printed figures (sqrt(2)/2 to 3 digits) made exactly orthonormal


def _num(f: Fields, path, row, j):
    from ..yamlio import check_number
    if not (isinstance(row, list) and len(row) == 3):
        f.doc.fail(f.path + path[:2], "expected a row of 3 numbers")
    return check_number(row[j], lambda p: f.doc.fail(f.path + path, p))


def _settings(top: Fields, robot):
    """runtime.avoidance.Settings from `settings:` (its field names; _deg / _mm suffixes convert),
    checked by Settings.checked (errors name settings.FIELD and the file)."""
    fields = {f.name for f in dataclasses.fields(Settings)}
    defaults = Settings()
    st = top.sub("settings")
    kw = {}
    for key in st.obj:
        base, scale = key, 1.0
        for suffix, s in UNIT_SUFFIXES.items():
            if key.endswith(suffix) and key[:-len(suffix)] in fields:
                base, scale = key[:-len(suffix)], s
        if base not in fields or base in kw:
            st.fail(key, f"unknown or repeated setting (the fields of runtime.avoidance.Settings: "
                         f"{', '.join(sorted(fields))}; NAME_deg / NAME_mm in degrees / mm)")
        default = getattr(defaults, base)
        if isinstance(default, bool):
            kw[base] = st.boolean(key, default)
        elif isinstance(default, str):
            kw[base] = st.string(key, default, CHOICES.get(base))
        elif base in ("jla_lower", "jla_upper"):
            kw[base] = _limits(st, key, robot, base, scale)
        elif base in JOINT_VECTORS:                      # null: the default (off / all ones)
            kw[base] = (None if st.obj[key] is None
                        else tuple(np.array(st.vector(key, robot.dof, broadcast=True)) * scale))
        elif np.ndim(default) == 0:
            kw[base] = st.number(key) * scale
        else:
            kw[base] = tuple(np.array(st.vector(key, len(default), broadcast=True)) * scale)
    model = robot.model
    return Settings(**kw).checked(robot.dof, model.lower, model.upper, top.doc.source, "settings")


def _limits(st: Fields, key, robot, base, scale) -> np.ndarray:
    raw = st.obj.get(key)
    n = robot.dof
    if not (isinstance(raw, list) and len(raw) == n):
        st.fail(key, f"expected a list of {n} numbers or nulls (null: the robot's limit)")
    robot_lim = np.asarray(robot.model.lower if base == "jla_lower" else robot.model.upper)
    from ..yamlio import check_number
    return np.array([robot_lim[i] if v is None else check_number(v, lambda p, i=i: st.doc.fail(st.path + (key, i), p))
                     * scale for i, v in enumerate(raw)])


def trajectory(robot, v: Variant, dt: float):
    """The desired tool trajectory rows (runtime.avoidance.line_trajectory), `settle` s held at the end."""
    p0, R0 = robot.forward_kinematics(v.q0)
    t = v.traj
    p1 = t.get("p1", p0 + t.get("move", np.zeros(3)))
    R1 = t.get("R1", R0)
    if "rotate" in t:
        R1 = expso3(t["rotate"][0] * t["rotate"][1]) @ R0
    return line_trajectory(p0, R0, p1, R1, t["duration"], dt, t["settle"])


def reversals(t, qd, smooth_s=0.1) -> list:
    """Instants where a joint's rate changes sign, after a centred moving average over `smooth_s`
    (the rate of a tracked or a discontinuous trajectory flickers around zero)."""
    dt = t[1] - t[0] if len(t) > 1 else 1.0
    w = max(1, int(round(smooth_s / dt)))
    s = np.convolve(qd, np.ones(w) / w, mode="same")
    big = np.abs(s) > 0.02 * max(np.abs(s).max(), 1e-12)        # ignore rests at zero
    idx = np.flatnonzero(big)
    out = []
    for a, b in zip(idx[:-1], idx[1:]):
        if np.sign(s[a]) != np.sign(s[b]):
            out.append(float(0.5 * (t[a] + t[b])))
    return out


def measured_gaps(cc, tracked) -> dict:
    """The gaps along the tracked (measured) joint trajectory, by the controller's own pair check
    (ConfigurationControl.rows at each 200 Hz instant, records only)."""
    gap, pair = np.empty(len(tracked.t)), np.empty(len(tracked.t), int)
    for k, (t, q) in enumerate(zip(tracked.t, tracked.q)):
        cc.rows(t, q)
        rec = cc.record()
        gap[k], pair[k] = rec["gap_min"], rec["pair_min"]
    _, fields = collision_fields(gap, pair, cc.pairs)
    return {**{f"tracked_{k}": v for k, v in fields.items()}, "tracked_steps": len(gap)}


def limit_fields(q, lower, upper) -> dict:
    """summary.json's joint-limit fields of a joint trajectory q (rad): each joint's minimum margin to
    its nearer limit (deg, < 0: past it), the smallest of them and its joint (1-based), the largest
    violation (deg, 0 if none) and the final angles."""
    from ..views import joint_margins
    m = np.degrees(joint_margins(q, lower, upper).min(axis=0))
    return {"joint_margin_min_deg": m.tolist(), "min_margin_deg": float(m.min()),
            "min_margin_joint": int(np.argmin(m)) + 1, "limit_violation_deg": float(max(0.0, -m.min())),
            "q_final_deg": np.degrees(q[-1]).tolist()}


def summarise(v: Variant, run, tracked, dt, limits) -> dict:
    """summary.json's entry of one variant; `limits` = the robot's (lower, upper) joint limits (rad)."""
    log = run.log
    k, entry = collision_fields(log["gap_min"], log["pair_min"], run.pairs)
    entry.update({"max_position_error_m": float(np.linalg.norm(log["ep"], axis=1).max()),
             "max_orientation_error_rad": float(np.linalg.norm(log["eo"], axis=1).max()),
             "cond_max": float(log["cond"].max()),
             "q_min_deg": np.degrees(log["q"].min(axis=0)).tolist(),
             "q_max_deg": np.degrees(log["q"].max(axis=0)).tolist(),
             "peak_joint_accel": run.peak_joint_accel,
             "sim_time_s": float(len(run.t) * dt),
             "wall_time_s": float(run.wall_time),
             "min_distance_at_s": float(run.t[k]),
             "min_self_gap_m": float(log["gap_self"].min()),
             "min_obstacle_gap_m": [float(x) for x in log["gap_obstacle"].min(axis=0)] if run.obstacles else [],
             "mean_position_error_m": float(np.linalg.norm(log["ep"], axis=1).mean()),
             "mean_orientation_error_rad": float(np.linalg.norm(log["eo"], axis=1).mean()),
             "final_position_error_m": float(np.linalg.norm(log["ep"][-1])),
             "final_orientation_error_rad": float(np.linalg.norm(log["eo"][-1])),
             "max_active_rows": int(log["n_active"].max()),
             "obstacle_collision_steps": int(np.count_nonzero((log["gap_obstacle"] < 0).any(axis=1)))
             if run.obstacles else 0,
             "self_collision_steps": int(np.count_nonzero(log["gap_self"] < 0)),
             "fault": run.fault})
    entry.update(limit_fields(log["q"], *limits))
    if v.settings.opt != "none":
        entry.update({"opt_index_start": float(log["opt_index"][0]), "opt_index_end": float(log["opt_index"][-1]),
                      "opt_z_end": float(log["opt_z"][-1])})
    if v.settings.angle_c is not None:
        entry["angle_z_end_deg"] = float(np.degrees(log["angle_z"][-1]))
    if v.watch:
        j = v.watch["joint"] - 1
        entry[f"q{j + 1}_reversals_s"] = reversals(run.t, log["qd"][:, j])
        i = min(int(round(v.watch["at_s"] / dt)), len(run.t) - 1)
        entry[f"q{j + 1}_deg_at_{v.watch['at_s']:g}_s"] = float(np.degrees(log["q"][i, j]))
    if tracked is not None:
        entry["pid_lag_s"] = float(tracked.pid_lag_s)
        entry["pid_lag_joint"] = int(tracked.lag_joint)
        entry["pid_lag_halfway_s"] = halfway_lag(tracked)
        entry["final_joint_error_deg"] = [float(x) for x in tracked.final_joint_error_deg]
        entry["tracking_wall_time_s"] = float(tracked.wall_time)
        if tracked.fault:
            entry["fault"] = f"tracking: {tracked.fault}"
    if v.thesis:
        entry["thesis"] = v.thesis
    return entry


def simulate(sc: Ch3Scenario, robot):
    """(runs, tracked, summary) of every variant: the kinematic simulations {variant: Run}, the PID
    tracking of the `track: true` ones {variant: Tracked} and summary.json's content."""
    controllers = [(v, ConfigurationControl(robot, v.settings, v.obstacles)) for v in sc.variants]
    runs, tracks = {}, {}
    summary = {"scenario": sc.name, "kind": KIND, "description": sc.description, "runs": {}}
    for v, cc in controllers:
        r = runs[v.name] = cc.run(v.q0, trajectory(robot, v, v.settings.dt))
        if v.track:
            tracks[v.name] = track(robot, r.t, r.log["q"], r.log["qd"])
        entry = summary["runs"][v.name] = summarise(v, r, tracks.get(v.name), v.settings.dt,
                                                    (robot.model.lower, robot.model.upper))
        if v.track:
            entry.update(measured_gaps(cc, tracks[v.name]))
    return runs, tracks, summary


def run_scenario(doc: yamlsafe.Document, out, robot, quiet: bool, started: float) -> dict:
    """Run every variant of the ch3 scenario `doc` (its file read by rdm.yamlsafe); write the outputs
    to `out` (default runs/NAME/); a fault still writes everything, then raises RdmFault."""
    from ..files import output_dir
    from .. import replay, views
    from . import write_summary
    sc = parse(doc, robot)
    runs, tracks, summary = simulate(sc, robot)
    out = output_dir(out if out is not None else Path("runs") / sc.name)
    title = f"{sc.name}: {sc.description}"
    try:
        for name, r in runs.items():
            arrays = {"t": r.t, **r.log}
            if name in tracks:
                tr = tracks[name]
                arrays.update({"tracked_t": tr.t, "tracked_q": tr.q, "tracked_qd": tr.qd, "tracked_tau": tr.tau})
            write_atomic(out / f"log_{name}.npz", lambda f, a=arrays: np.savez_compressed(f, **a))
        views.gaps_plot(runs, out / f"{sc.name}.png", title)
        jla = next((v.settings for v in sc.variants if v.settings.jla or v.settings.opt == "jla-p"), None)
        views.joints_plot(runs, robot, out / f"{sc.name}_joints.png", title,
                          (jla.jla_lower, jla.jla_upper) if jla is not None else None, tracks,
                          jla.jla_buffer if jla is not None else None)
        views.margins_plot(runs, robot, out / f"{sc.name}_margins.png", title,
                           jla.jla_buffer if jla is not None else None)
        if views.is_planar(robot, sc.variants[0].q0):
            views.planar_snapshots(runs, robot, out / f"{sc.name}_snapshots.png", title)
        else:
            views.snapshots(runs, robot, out / f"{sc.name}_snapshots.png", title, place_primitives)
        replay.write_replay(out / "replay.html", robot, runs, title, place_primitives)
        write_summary(summary, out, started)
    except OSError as e:
        raise RdmInputError("output", f"cannot write: {e.strerror}", str(out)) from None
    if not quiet:
        for name, e in summary["runs"].items():
            print(f"rdm: {sc.name}/{name}: {e['sim_time_s']:.1f} s simulated in {e['wall_time_s']:.3f} s; "
                  f"min distance {1000 * e['min_distance_m']:.1f} mm ({e['closest_pair']}), "
                  f"{e['collision_steps']} collision steps, cond max {e['cond_max']:.0f}, "
                  f"max errors {1000 * e['max_position_error_m']:.1f} mm / "
                  f"{math.degrees(e['max_orientation_error_rad']):.2f} deg, "
                  f"peak joint acceleration {e['peak_joint_accel']:.2f} rad/s^2; "
                  f"min joint margin {e['min_margin_deg']:.1f} deg (q{e['min_margin_joint']})"
                  + (f"; PID-tracked: lag {e['pid_lag_s']:.3f} s (joint {e['pid_lag_joint']}), min distance "
                     f"{1000 * e['tracked_min_distance_m']:.1f} mm, {e['tracked_collision_steps']} collision steps"
                     if "pid_lag_s" in e else ""))
        print(f"rdm: {sc.name}: {summary['command_wall_time_s']:.2f} s in all; wrote {out}/ (summary.json, logs, "
              f"{sc.name}.png, {sc.name}_joints.png, {sc.name}_margins.png, {sc.name}_snapshots.png, replay.html)")
    faults = [f"{sc.name}/{n}: {e['fault']}" for n, e in summary["runs"].items() if e.get("fault")]
    if faults:
        raise RdmFault("; ".join(faults) + f" (log and summary in {out}/)")
    return summary

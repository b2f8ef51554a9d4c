"""Scenario files: YAML describing the arm's initial state, {C}, the environment, plant, sensor,
controller, the task (a PPTF file or an inline YAML task) and named variants. Every key is checked;
a bad file gets a one-line `RdmInputError` naming the line and the field.

    scenario: table5-3                 # name (used for the output directory)
    description: ...
    task: table5-3.pptf                # PPTF/YAML task file relative to this file, or {segments: [...]}
    duration_s: 13                     # default: final time of the last segment
    initial: {q_deg: [7 angles]}       # or q: [rad]; qd: [rad/s] (default 0)
    cframe: {origin: tool | [x, y, z], offset: [dx, dy, dz], rpy_deg: [g, b, a]}
                                       # {C} in {R1}; origin 'tool' = the tool point at the initial q
    environment:
      surface: {frame: C | base, point: [..], normal: [..] (out of the surface), stiffness: N/m,
                damping: N s/m, friction: mu, v_reg: m/s,
                points: [[x, y, z], ...]}   # the tool's contact points (tool axes, m; at most
                                       # RT_MAX_CONTACT_POINTS; default the tool point), each a
                                       # spring/damper with friction of these values against the
                                       # plane, their moments about the tool point summed (a rigid
                                       # plate's corners, H6-5)
      external_force: {start_s, end_s, force: [fx, fy, fz]}   # on the tool, axes of {C}
      peg_in_hole:                     # H6-7 (Strawman II): the peg on the tool in a block of holes
        block: {origin: [3] ({C}, on its top surface), rpy_deg: [3] (its axes {H} from {C}'s; z_H up,
                out of the top), stiffness: N/m (per contact), damping: N s/m (0), friction: mu (0),
                v_reg: m/s (0.001)}
        bore_radius: m, depth: m       # every hole's bore under its 45 deg chamfer
        holes: [{name, center: [x, y] (block axes, m), chamfer_radius: m (> bore_radius)}, ...]
        peg: {radius, tip_radius, cone_length, length, flange_radius}   # m; along the tool x axis from
                                       # its tip at the tool point: a cone head from tip_radius to
                                       # radius over cone_length, the shank to length, the flange there
                                       # (rt.c's peg_wrench: one contact per ring, the flange's rim)
      contact2:                        # a second contact point (S4-5, 4.3.5b/4.3.6b/4.3.9), base axes
        body: 1..n                     # the link frame the point is fixed in
        point: [3]                     # the point in that link's axes [m]
        surface: {point: [3], normal: [3] (out of the surface), stiffness: N/m, damping: N s/m (0)}
        task: {m, b, k, force_n, select: 0 | 1, weight: 1000}
                                       # optional (controller.mode original: a row of its RR):
                                       # the additional task Z = n^T p along the normal,
                                       # select 0 force-controlled (force_n: desired force BY the
                                       # point ON the surface along n, THESIS-SPEC 0.5: pressing is
                                       # negative; k unused), 1 impedance about Z^d = the initial Z;
                                       # m [kg], b [N s/m], k [N/m] > 0 as used; weight W_c of its row.
                                       # The point's force F2 is measured exactly (the thesis gives
                                       # no sensor for it) and compensated (J_p^T F2, 4.3.9) by the
                                       # model-based modes
    plant: {model: dynamic | kinematic, rate_hz: 1000, friction: true, actuators: true, encoders: true,
            v_eps: 1e-4, stribeck_velocity: 0.01,
            payload: {mass_kg, com: [3] (tool axes, m), inertia: [[3x3]] (about its CoM, tool axes; 0)}}
                                       # payload: the plant is the robot with that body fixed to the
                                       # tool (runtime.payload.plant_robot); the controller's model
                                       # does not know it (controller.mode slotine-li only: the other
                                       # modes' model is the plant's own kernels)
    sensor: {filter: none|500|125|31.25|7.81, noise_n: 0, noise_nm: 0, noise_at: reading | raw,
             adc: true, overload_fault: true, nan_at_s: null}
                                       # noise_at raw: the uniform noise on each 8 kHz sample, before
                                       # the filter cascade (H6-4); reading: added to the output (S4-8)
    controller: {mode: modified | original | slotine-li | ldpd, rate_hz: 200, jitter_s: [min, max] | null,
                 kp: 100 | [6], kv: 20 | [6], lambda: 10 (original: 0), wp: 1000 | [3], wo: 100 | [3],
                 wv: 1 | [n], friction_compensation: false,
                 jla: {enabled, margin_deg, buffer_deg, w0, kp, kv}, dt_max_s: 0.05,
                 # slotine-li (C.4, C.5): the ACT X^t integrated like the modified AHIC's target (4.3.10),
                 # Xd^r = Xd^t - Lambda (X - X^t) (4.3.12), qd_r, qdd_r by configuration control
                 # (2.3.19, 4.3.4; wp, wo, wv its weights), s = qd - qd_r, tau = Y a^ - K_D s + J^T F^
                 # (4.3.14/4.3.16 with F^ the measured force BY the robot, THESIS-SPEC 0.5; the thesis'
                 # -J^T F^e is the same term), a^-dot = -Gamma Y^T s (4.3.19) when gamma > 0; W_v one value (wv
                 # scalar or all equal), the JLA the avoidance section's (velocity level; no jla key here)
                 lambda_x: 10 | [6] (1/s, [position, orientation]), kd: 50 | [n] (N m s/rad),
                 gamma: 0 | [p] (0: fixed parameters), theta: plant | nominal | {mass_scale: 1,
                 first_moment_scale: 1}, projection: {relative: 2, absolute: 0.5} | none,
                 # ldpd (E.2): tau = M(q)[qdd_d + kv (qd_d - qd) + kp (q_d - q)] + bias(q, qd) + f^,
                 # f^ = friction_scale (Coulomb sgn + viscous) when friction_compensation
                 # (kp default 10, kv 6.3: 5.4.2.2; scalars or [n])
                 friction_scale: 1,
                 joint_task: {segments: [{t0, t1, q_deg: [n]}, ...]}}   # ldpd's joint reference:
                                       # fifth-order rest-to-rest from the previous segment's end (the
                                       # first from initial q) over [t0, t1], held in between/after;
                                       # with it `task:` may be left out and duration_s defaults to
                                       # the last t1
    obstacles: [...]                   # runtime.obstacles' list, lengths in m here (SI like this file)
    avoidance: {<runtime.avoidance.Settings field>: value, ...}    # SI; with obstacles default Settings()
                                       # the collision rows (ca_rows, level 1) enter the RR; Settings'
                                       # avoidance/self_collision false: those gaps only measured
    variants: {name: {overrides of the keys above}, ...}   # default: one variant 'default'
    plot: force | self-motion | impedance | surface
    ideal: false                       # also compute the ideal 1-DOF impedance response
    seed: 1

theta is the controller's initial (adaptive) or fixed parameter vector, the robot's base inertial
parameters (robot.base_parameters): `nominal` the robot file's, `plant` the true plant's (with the
payload: the payload robot's), a mapping: the file's with every link mass scaled by mass_scale and every
first moment m c by first_moment_scale (inertia about the CoM unchanged). The projection keeps each
estimate a^_i in the box |a^_i - a_i(0)| <= relative |a_i(0)| + absolute (SI units of the parameter),
and a base parameter made only of masses, diagonal inertias, armatures and friction coefficients with
positive coefficients (robot.base_parameters.regrouping) at >= 0.

The log (runtime.layout.log_columns) has, besides the columns of every mode, qd_r and s (n: the
reference rate and s = qd - qd_r of slotine-li; 0 otherwise), a_hat (p: the parameter estimates of
slotine-li; 0 otherwise), F2 (3: the second contact's force robot -> surface, base axes; 0 without
contact2), q_d and qd_d (n: the joint reference of ldpd and the joint PID; the measured angles and rates
otherwise), N and Nm (3: the true and the measured moment robot -> environment about the tool point,
axes of {C}).

What one run may cost is bounded before anything is allocated (a bad value is a one-line error
naming the field): the duration (MAX_DURATION_S), the controller rate (MAX_CONTROL_RATE_HZ; jittered
periods at least 1 / MAX_CONTROL_RATE_HZ), the plant rate (MAX_PLANT_RATE_HZ), and their products:
controller instants = log rows (MAX_LOG_ROWS), RK4 steps per run (MAX_PLANT_STEPS) and per control
period (MAX_SUBSTEPS_PER_PERIOD, checked again by rt.c).
"""
from __future__ import annotations

import copy
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from rdm import yamlsafe
from rdm.errors import RdmInputError

from .plant import sensor as jr3
from . import task as task_mod
from .frames import rpy
from .layout import LIMITS
from .yamlio import Fields, check_number

TOP = {"scenario", "description", "task", "duration_s", "initial", "cframe", "environment", "plant", "sensor",
       "controller", "obstacles", "avoidance", "variants", "plot", "ideal", "seed"}
OVERRIDABLE = TOP - {"scenario", "description", "variants", "plot"}
PLOTS = ("force", "self-motion", "impedance", "surface")
DEG = math.pi / 180.0

MAX_DURATION_S = 3600.0             # an hour of arm time
MAX_CONTROL_RATE_HZ = 10_000.0      # the thesis' controller runs at 200 Hz
MAX_PLANT_RATE_HZ = 1e6
MAX_LOG_ROWS = 500_000              # controller instants per run, one log row each (280 MB for 7 joints)
MAX_PLANT_STEPS = 20_000_000        # RK4 steps per run: about a minute of computing
MAX_SUBSTEPS_PER_PERIOD = LIMITS["RT_MAX_SUBSTEPS"]   # RK4 steps between two controller instants (rt.c's)
# the plant and sensor sections' defaults (the file's keys, stribeck_velocity as v_s)
MODES = ("modified", "original", "slotine-li", "ldpd")
# slotine-li's defaults (the thesis gives no values, Q-35/Q-37): Lambda 10 1/s puts the reference's
# error pole at the modified AHIC's lambda (5.4.2.1: 7.5-12.5); K_D 50 N m s/rad per joint; gamma 0 keeps
# the parameters fixed (computed torque on the reference of C.4); the projection box +-(200 % + 0.5 SI)
# about a^(0) only catches a drifting estimate (sensor noise): a +30 % model error, a payload of the
# last link's mass at its length (planar3: MX3 0.84 -> 1.94 kg m with 2 kg) stay inside it
SLOTINE_DEFAULTS = {"lambda_x": 10.0, "kd": 50.0, "gamma": 0.0, "relative": 2.0, "absolute": 0.5}
# LDPD's gains of the thesis' runs (5.4.2.2: K_p = 10, K_v = 6.3)
LDPD_DEFAULTS = {"kp": 10.0, "kv": 6.3}
PLANT_DEFAULTS = {"model": "dynamic", "rate_hz": 1000.0, "friction": True, "actuators": True, "encoders": True,
                  "v_eps": 1e-4, "v_s": 0.01}
SENSOR_DEFAULTS = {"filter": "7.81", "noise_n": 0.0, "noise_nm": 0.0, "noise_at": "reading", "adc": True,
                   "overload_fault": True,
                   "nan_at_s": math.inf}


@dataclass
class Surface:
    point: np.ndarray         # base coordinates
    normal: np.ndarray        # unit, out of the surface, base axes
    stiffness: float
    damping: float = 0.0
    friction: float = 0.0
    v_reg: float = 0.005
    points: np.ndarray | None = None   # the tool's contact points (tool axes); None: the tool point


@dataclass
class ExternalForce:
    start: float
    end: float
    force_c: np.ndarray       # on the tool, axes of {C}


@dataclass
class Contact2:
    """environment.contact2: a material point of link `body` against a second plane (base axes)."""
    body: int                 # 1..n
    point: np.ndarray         # in the link's axes [m]
    surface: Surface          # point, unit normal (out of the surface), stiffness, damping
    task: dict | None         # {m, b, k, force, select, weight}: the additional task along the normal


@dataclass
class PegInHole:
    """environment.peg_in_hole (lengths m, {C} axes for the block's pose)."""
    origin: np.ndarray        # the block's top-surface origin in {C}
    R: np.ndarray             # {H} axes in {C}
    stiffness: float
    damping: float
    friction: float
    v_reg: float
    bore_radius: float
    depth: float
    holes: list               # [{name, center: (x, y), chamfer_radius}]
    peg: dict                 # radius, tip_radius, cone_length, length, flange_radius


@dataclass
class RunConfig:
    name: str                 # variant
    task: task_mod.Task
    duration: float
    q0: np.ndarray
    qd0: np.ndarray
    cframe: dict              # origin ('tool' or array), offset, R
    surface: Surface | None
    surface_frame: str
    external: ExternalForce | None
    plant: dict
    sensor: dict
    controller: dict
    ideal: bool
    seed: int
    source: str = ""
    extra: dict = field(default_factory=dict)
    obstacles: tuple = ()     # runtime.obstacles.Obstacle
    avoidance: object = None  # runtime.avoidance.Settings, or None: no collision model in the loop
    contact2: Contact2 | None = None
    peg_in_hole: PegInHole | None = None


@dataclass
class Scenario:
    name: str
    description: str
    plot: str
    runs: list                # RunConfig per variant, in file order
    source: str


def _merge(base: dict, over: dict) -> dict:
    out = copy.deepcopy(base)
    for k, v in over.items():
        if isinstance(v, dict) and isinstance(out.get(k), dict):
            out[k] = _merge(out[k], v)
        else:
            out[k] = copy.deepcopy(v)
    return out


def variant_documents(doc: yamlsafe.Document, top: Fields, overridable) -> list:
    """[(variant name, Document)] of a scenario file's `variants:` (default: one variant 'default'):
    each the file's `overridable` keys deep-merged with the variant's overrides, line numbers kept (an
    override's own), an override of any other key a one-line error. Shared by the Chapter 3 runner."""
    variants = top.obj.get("variants") or {"default": {}}
    if not isinstance(variants, dict) or not variants:
        top.fail("variants", "expected a mapping of variant name -> overrides")
    base = {k: v for k, v in doc.data.items() if k in overridable}
    out = []
    for vname, over in variants.items():
        over = over or {}
        if not isinstance(over, dict):
            doc.fail(("variants", vname), "expected a mapping of overrides")
        for k in over:
            if k not in overridable:
                doc.fail(("variants", vname, k), f"cannot be overridden (allowed: {', '.join(sorted(overridable))})")
        lines = dict(doc.lines)
        for path, line in doc.lines.items():
            if len(path) > 2 and path[:2] == ("variants", vname):
                lines[path[2:]] = line
        out.append((str(vname), yamlsafe.Document(_merge(base, over), lines, doc.source)))
    return out


def parse_scenario(doc: yamlsafe.Document, dof: int, base_dir: Path) -> Scenario:
    top = Fields(doc, (), TOP, ("scenario",))
    name = top.string("scenario")
    desc = str(top.obj.get("description", "") or "")
    plot = top.string("plot", "force", PLOTS)
    runs = [_parse_run(vdoc, vname, dof, base_dir) for vname, vdoc in variant_documents(doc, top, OVERRIDABLE)]
    return Scenario(name, desc, plot, runs, doc.source)


def _parse_run(doc: yamlsafe.Document, vname: str, dof: int, base_dir: Path) -> RunConfig:
    top = Fields(doc, (), None)
    # task
    traw = doc.data.get("task")
    co = top.sub("controller", CONTROLLER_KEYS)
    mode = co.string("mode", "modified", MODES)
    joint_task = _joint_task(co, dof) if co.has("joint_task") else None
    if mode == "ldpd" and joint_task is None:
        co.fail("joint_task", "mode ldpd needs a joint task {segments: [{t0, t1, q_deg}, ...]}")
    if traw is None and joint_task is not None:
        task = hold_task(joint_task[-1]["t1"])
    elif isinstance(traw, str):
        tpath = (base_dir / traw) if not Path(traw).is_absolute() else Path(traw)
        if not tpath.exists():
            top.fail("task", f"task file not found: {tpath}")
        task = task_mod.load_task(tpath)
    elif isinstance(traw, dict):
        task = task_mod.parse_yaml_task(doc, ("task",))
    elif traw is None:
        top.fail("task", "missing (a task file or an inline task; mode ldpd: or a controller.joint_task)")
    else:
        top.fail("task", "expected a task file name or an inline task {segments: [...]}")
    duration = top.number("duration_s", task.duration, positive=True)
    if joint_task is not None and joint_task[-1]["t1"] > duration and top.has("duration_s"):
        top.fail("duration_s", f"shorter than the joint task ({joint_task[-1]['t1']:g} s)")
    # initial state
    ini = top.sub("initial", {"q_deg", "q", "qd"})
    if ini.has("q_deg") == ini.has("q"):
        ini.fail("q_deg", "give exactly one of q_deg (degrees) or q (radians)")
    q0 = np.array(ini.vector("q_deg", dof)) * DEG if ini.has("q_deg") else np.array(ini.vector("q", dof))
    qd0 = np.array(ini.vector("qd", dof, [0.0] * dof))
    # {C}
    cf = top.sub("cframe", {"origin", "offset", "rpy_deg"})
    origin = cf.obj.get("origin", "tool")
    if origin != "tool":
        origin = np.array(cf.vector("origin", 3))
    cframe = {"origin": origin, "offset": np.array(cf.vector("offset", 3, [0, 0, 0])),
              "R": rpy(*(np.array(cf.vector("rpy_deg", 3, [0, 0, 0])) * DEG))}
    # environment
    env = top.sub("environment", {"surface", "external_force", "contact2", "peg_in_hole"})
    surface, sframe = None, "C"
    if env.has("surface"):
        sf = env.sub("surface", {"frame", "point", "normal", "stiffness", "damping", "friction", "v_reg", "points"},
                     ("point", "normal", "stiffness"))
        sframe = sf.string("frame", "C", ("C", "base"))
        n = np.array(sf.vector("normal", 3))
        if np.linalg.norm(n) < 1e-9:
            sf.fail("normal", "must be a non-zero vector")
        surface = Surface(np.array(sf.vector("point", 3)), n / np.linalg.norm(n), sf.number("stiffness", positive=True),
                          sf.number("damping", 0.0, minimum=0.0), sf.number("friction", 0.0, minimum=0.0),
                          sf.number("v_reg", 0.005, positive=True), _contact_points(sf))
    external = None
    if env.has("external_force"):
        ef = env.sub("external_force", {"start_s", "end_s", "force"}, ("start_s", "force"))
        start = ef.number("start_s", minimum=0.0)
        end = ef.number("end_s", math.inf)
        if end <= start:
            ef.fail("end_s", f"must be after start_s ({start:g}), got {end:g}")
        external = ExternalForce(start, end, np.array(ef.vector("force", 3)))
    contact2 = _contact2(env, dof) if env.has("contact2") else None
    peg_in_hole = _peg_in_hole(env) if env.has("peg_in_hole") else None
    # plant
    pl = top.sub("plant", {"model", "rate_hz", "friction", "actuators", "encoders", "v_eps", "stribeck_velocity",
                           "payload"})
    d = PLANT_DEFAULTS
    plant = {"model": pl.string("model", d["model"], ("dynamic", "kinematic")),
             "rate_hz": pl.number("rate_hz", d["rate_hz"], minimum=1000.0),
             "friction": pl.boolean("friction", d["friction"]), "actuators": pl.boolean("actuators", d["actuators"]),
             "encoders": pl.boolean("encoders", d["encoders"]), "v_eps": pl.number("v_eps", d["v_eps"], positive=True),
             "v_s": pl.number("stribeck_velocity", d["v_s"], positive=True),
             "payload": _payload(pl) if pl.has("payload") else None}
    # sensor
    se = top.sub("sensor", {"filter", "noise_n", "noise_nm", "noise_at", "adc", "overload_fault", "nan_at_s"})
    d = SENSOR_DEFAULTS
    filt = se.obj.get("filter", d["filter"])
    filt = str(filt) if not isinstance(filt, bool) else filt
    if filt not in jr3.FILTERS:
        se.fail("filter", f"must be one of {', '.join(jr3.FILTERS)} (JR3 cascade, Hz), got {filt!r}")
    sensor = {"filter": filt, "noise_n": se.number("noise_n", d["noise_n"], minimum=0.0),
              "noise_nm": se.number("noise_nm", d["noise_nm"], minimum=0.0),
              "noise_at": se.string("noise_at", d["noise_at"], ("reading", "raw")), "adc": se.boolean("adc", d["adc"]),
              "overload_fault": se.boolean("overload_fault", d["overload_fault"]),
              "nan_at_s": se.number("nan_at_s", d["nan_at_s"], minimum=0.0)}
    # controller
    ldpd = mode == "ldpd"
    gains = (dof, LDPD_DEFAULTS["kp"], LDPD_DEFAULTS["kv"]) if ldpd else (6, 100.0, 20.0)
    ctrl = {"mode": mode,
            "rate_hz": co.number("rate_hz", 200.0, positive=True),
            "kp": co.vector("kp", gains[0], [gains[1]] * gains[0], broadcast=True, minimum=0.0),
            "kv": co.vector("kv", gains[0], [gains[2]] * gains[0], broadcast=True, minimum=0.0),
            # lambda = 10 (5.4.2.1: 7.5-12.5 suits most cases); the original AHIC has no damping
            "lambda": co.number("lambda", 10.0 if mode == "modified" else 0.0, minimum=0.0),
            "wp": co.vector("wp", 3, [1000.0] * 3, broadcast=True, minimum=0.0),
            "wo": co.vector("wo", 3, [100.0] * 3, broadcast=True, minimum=0.0),
            "wv": co.vector("wv", dof, [1.0] * dof, broadcast=True, positive=True),
            "friction_compensation": co.boolean("friction_compensation", False),
            "friction_scale": co.number("friction_scale", 1.0, minimum=0.0),
            "dt_max_s": co.number("dt_max_s", 0.05, positive=True),
            "joint_task": joint_task, **_slotine(co, dof)}
    jit = co.obj.get("jitter_s")
    if jit is not None:
        jit = co.vector("jitter_s", 2, positive=True)
        if jit[1] < jit[0]:
            co.fail("jitter_s", f"expected [min, max] with min <= max, got {jit}")
    ctrl["jitter_s"] = jit
    if mode == "slotine-li" and co.has("jla"):
        co.fail("jla", "slotine-li's joint-limit avoidance is the velocity-level one of the avoidance section "
                       "(jla, jla_lower, jla_upper, jla_kc, ...)")
    if mode == "slotine-li" and len(set(ctrl["wv"])) > 1:
        co.fail("wv", f"slotine-li takes one W_v value (ca_reference's W_v = wv I), got {ctrl['wv']}")
    jl = co.sub("jla", {"enabled", "margin_deg", "buffer_deg", "w0", "kp", "kv"})
    ctrl["jla"] = {"enabled": jl.boolean("enabled", True), "margin": jl.number("margin_deg", 5.0, minimum=0.0) * DEG,
                   "buffer": jl.number("buffer_deg", 5.0, positive=True) * DEG, "w0": jl.number("w0", 1000.0, minimum=0.0),
                   "kp": jl.number("kp", 100.0, minimum=0.0), "kv": jl.number("kv", 20.0, minimum=0.0)}
    _check_cost(top, co, pl, duration, ctrl, plant)
    seed = int(top.number("seed", 1.0, minimum=0.0, integer=True))
    ideal = top.boolean("ideal", False)
    obstacles = obstacle_list(doc, top)
    return RunConfig(vname, task, duration, q0, qd0, cframe, surface, sframe, external, plant, sensor, ctrl,
                     ideal, seed, doc.source, obstacles=obstacles, avoidance=_avoidance(doc, top, dof, obstacles),
                     contact2=contact2, peg_in_hole=peg_in_hole)


CONTROLLER_KEYS = {"mode", "rate_hz", "jitter_s", "kp", "kv", "lambda", "wp", "wo", "wv", "friction_compensation",
                   "friction_scale", "jla", "dt_max_s", "lambda_x", "kd", "gamma", "theta", "projection",
                   "joint_task"}


def hold_task(T: float) -> task_mod.Task:
    """A task of one segment to T with both subtasks disabled (the TG holds the initial pose): the
    Cartesian task of a joint-space controller (ldpd), logged only."""
    seg = task_mod.Segment(T, False, (None,) * 3, False, (None,) * 3, (1,) * 6, (1.0,) * 6, (0.0,) * 6,
                           (0.0,) * 6, (0.0,) * 6)
    return task_mod.Task((seg,), "joint_task")


def _joint_task(co: Fields, dof: int) -> list:
    """controller.joint_task: [{t0, t1, q (rad)}] with 0 <= t0 < t1 <= the next segment's t0."""
    jt = co.sub("joint_task", {"segments"}, ("segments",))
    raw = jt.obj["segments"]
    if not isinstance(raw, list) or not raw:
        jt.fail("segments", "expected a non-empty list of {t0, t1, q_deg}")
    out, prev = [], 0.0
    for i in range(len(raw)):
        sg = Fields(co.doc, jt.path + ("segments", i), {"t0", "t1", "q_deg"}, ("t0", "t1", "q_deg"))
        t0 = sg.number("t0", minimum=prev)
        t1 = sg.number("t1")
        if t1 <= t0:
            sg.fail("t1", f"must be after t0 ({t0:g} s), got {t1:g}")
        out.append({"t0": t0, "t1": t1, "q": np.array(sg.vector("q_deg", dof)) * DEG})
        prev = t1
    return out


def _slotine(co: Fields, dof: int) -> dict:
    """The slotine-li keys (C.4, C.5): lambda_x (6), kd (n), gamma (a scalar or p values: p is checked
    with the robot, runtime.loop), theta, projection (None: none)."""
    d = SLOTINE_DEFAULTS
    out = {"lambda_x": co.vector("lambda_x", 6, [d["lambda_x"]] * 6, broadcast=True, minimum=0.0),
           "kd": co.vector("kd", dof, [d["kd"]] * dof, broadcast=True, minimum=0.0)}
    g = co.obj.get("gamma", d["gamma"])
    out["gamma"] = (co.number("gamma", d["gamma"], minimum=0.0) if not isinstance(g, list)
                    else co.vector("gamma", len(g), minimum=0.0))
    th = co.obj.get("theta", "nominal")
    if isinstance(th, dict):
        tf = co.sub("theta", {"mass_scale", "first_moment_scale"})
        th = {"mass_scale": tf.number("mass_scale", 1.0, positive=True),
              "first_moment_scale": tf.number("first_moment_scale", 1.0)}
    elif th not in ("plant", "nominal"):
        co.fail("theta", f"must be plant, nominal or {{mass_scale, first_moment_scale}}, got {th!r}")
    out["theta"] = th
    pr = co.obj.get("projection", {})
    if pr == "none":
        out["projection"] = None
    else:
        pf = co.sub("projection", {"relative", "absolute"})
        out["projection"] = {"relative": pf.number("relative", d["relative"], minimum=0.0),
                             "absolute": pf.number("absolute", d["absolute"], minimum=0.0)}
    return out


def _contact_points(sf: Fields):
    """environment.surface.points: 1..RT_MAX_CONTACT_POINTS points [x, y, z] (tool axes, m), or None."""
    if not sf.has("points"):
        return None
    raw = sf.obj["points"]
    most = LIMITS["RT_MAX_CONTACT_POINTS"]
    if not isinstance(raw, list) or not 1 <= len(raw) <= most:
        sf.fail("points", f"expected a list of 1 to {most} points [x, y, z] (tool axes, m)")
    pts = []
    for i, v in enumerate(raw):
        if not isinstance(v, list) or len(v) != 3:
            sf.fail("points", f"point {i + 1}: expected [x, y, z] (tool axes, m), got {v!r}")
        pts.append([check_number(x, lambda problem: sf.fail("points", f"point {i + 1}: {problem}")) for x in v])
    return np.array(pts)


def _contact2(env: Fields, dof: int) -> Contact2:
    c2 = env.sub("contact2", {"body", "point", "surface", "task"}, ("body", "point", "surface"))
    body = int(c2.number("body", minimum=1, maximum=dof, integer=True))
    sf = c2.sub("surface", {"point", "normal", "stiffness", "damping"}, ("point", "normal", "stiffness"))
    n = np.array(sf.vector("normal", 3))
    if np.linalg.norm(n) < 1e-9:
        sf.fail("normal", "must be a non-zero vector")
    surface = Surface(np.array(sf.vector("point", 3)), n / np.linalg.norm(n), sf.number("stiffness", positive=True),
                      sf.number("damping", 0.0, minimum=0.0))
    task = None
    if c2.has("task"):
        tf = c2.sub("task", {"m", "b", "k", "force_n", "select", "weight"}, ("m", "b", "select"))
        select = int(tf.number("select", minimum=0, maximum=1, integer=True))
        task = {"m": tf.number("m", positive=True), "b": tf.number("b", minimum=0.0),
                "k": tf.number("k", None if select else 0.0, minimum=0.0),
                "force": tf.number("force_n", 0.0 if select else None),
                "select": select, "weight": tf.number("weight", 1000.0, positive=True)}
    return Contact2(body, np.array(c2.vector("point", 3)), surface, task)


def _peg_in_hole(env: Fields) -> PegInHole:
    ph = env.sub("peg_in_hole", {"block", "bore_radius", "depth", "holes", "peg"},
                 ("block", "bore_radius", "depth", "holes", "peg"))
    bl = ph.sub("block", {"origin", "rpy_deg", "stiffness", "damping", "friction", "v_reg"}, ("origin", "stiffness"))
    pg = ph.sub("peg", {"radius", "tip_radius", "cone_length", "length", "flange_radius"},
                ("radius", "tip_radius", "cone_length", "length", "flange_radius"))
    rb, depth = ph.number("bore_radius", positive=True), ph.number("depth", positive=True)
    peg = {k: pg.number(k, positive=k != "cone_length", minimum=0.0)
           for k in ("radius", "tip_radius", "cone_length", "length", "flange_radius")}
    if not peg["tip_radius"] <= peg["radius"] <= rb:
        pg.fail("radius", f"expected tip_radius <= radius <= bore_radius ({rb:g}), got {peg['radius']:g}")
    if not peg["cone_length"] < peg["length"]:
        pg.fail("cone_length", f"must be shorter than the peg ({peg['length']:g}), got {peg['cone_length']:g}")
    raw = ph.obj["holes"]
    most = LIMITS["RT_MAX_HOLES"]
    if not isinstance(raw, list) or not 1 <= len(raw) <= most:
        ph.fail("holes", f"expected a list of 1 to {most} holes {{name, center, chamfer_radius}}")
    holes = []
    for i in range(len(raw)):
        hf = Fields(env.doc, ph.path + ("holes", i), {"name", "center", "chamfer_radius"}, ("name", "center", "chamfer_radius"))
        h = {"name": hf.string("name"), "center": hf.vector("center", 2),
             "chamfer_radius": hf.number("chamfer_radius", positive=True)}
        if h["chamfer_radius"] <= rb:
            hf.fail("chamfer_radius", f"must exceed bore_radius ({rb:g}), got {h['chamfer_radius']:g}")
        if h["chamfer_radius"] >= peg["flange_radius"]:
            hf.fail("chamfer_radius", f"must be below the peg's flange_radius ({peg['flange_radius']:g}): the flange "
                                      f"seats on the top surface, got {h['chamfer_radius']:g}")
        if h["name"] in (o["name"] for o in holes):
            hf.fail("name", f"duplicate hole name {h['name']!r}")
        holes.append(h)
    return PegInHole(np.array(bl.vector("origin", 3)), rpy(*(np.array(bl.vector("rpy_deg", 3, [0, 0, 0])) * DEG)),
                     bl.number("stiffness", positive=True), bl.number("damping", 0.0, minimum=0.0),
                     bl.number("friction", 0.0, minimum=0.0), bl.number("v_reg", 0.001, positive=True), rb, depth,
                     holes, peg)


def _payload(pl: Fields) -> dict:
    pf = pl.sub("payload", {"mass_kg", "com", "inertia"}, ("mass_kg",))
    inertia = np.zeros((3, 3))
    if pf.has("inertia"):
        rows = pf.obj["inertia"]
        if not isinstance(rows, list) or len(rows) != 3:
            pf.fail("inertia", f"expected a 3 x 3 matrix [[..], [..], [..]], got {rows!r}")
        inertia = np.array([_row3(pf, i, rows[i]) for i in range(3)])
        if not np.allclose(inertia, inertia.T, rtol=0, atol=1e-12 * max(1.0, np.abs(inertia).max())):
            pf.fail("inertia", "must be symmetric")
        if np.linalg.eigvalsh(inertia).min() < -1e-12 * max(1.0, np.abs(inertia).max()):
            pf.fail("inertia", "must be positive semi-definite")
    return {"mass_kg": pf.number("mass_kg", positive=True), "com": np.array(pf.vector("com", 3, [0, 0, 0])),
            "inertia": inertia}


def _row3(pf: Fields, i: int, v) -> list:
    """Row i of payload.inertia: 3 numbers, a bad entry named by its line and index."""
    path = pf.path + ("inertia", i)
    if not isinstance(v, list) or len(v) != 3:
        pf.doc.fail(path, f"expected 3 numbers, got {v!r}")
    return [check_number(x, lambda p, j=j: pf.doc.fail(path + (j,), p)) for j, x in enumerate(v)]


def obstacle_list(doc: yamlsafe.Document, top: Fields) -> tuple:
    """The `obstacles:` list (runtime.obstacles.parse, lengths in m like the rest of this format)."""
    if not top.has("obstacles"):
        return ()
    from .obstacles import parse
    return parse(top.obj["obstacles"], doc.source, length_unit=1.0, doc=doc)


def _avoidance(doc: yamlsafe.Document, top: Fields, dof: int, obstacles: tuple):
    """runtime.avoidance.Settings of the `avoidance:` section (its keys are the Settings field names,
    SI), checked here so that a bad value names its line; None without the section and obstacles."""
    if not top.has("avoidance") and not obstacles:
        return None
    from .avoidance import Settings
    top.sub("avoidance")                                  # a mapping
    try:
        settings = Settings.parse(top.obj.get("avoidance"), doc.source)
        settings.checked(dof, [-1e300] * dof, [1e300] * dof, doc.source)     # the robot's limits: later
        return settings
    except RdmInputError as e:
        bad = e
    except TypeError as e:                                # a value the dataclass cannot take
        bad = RdmInputError("avoidance", str(e))
    doc.fail(tuple(bad.field.split(".")), bad.problem)


def _check_cost(top: Fields, co: Fields, pl: Fields, duration: float, ctrl: dict, plant: dict):
    """Refuse a run whose log or step counts exceed the limits above, naming the field."""
    dur_key = "duration_s" if top.has("duration_s") else "task"
    dur_text = f"{duration:g} s" if top.has("duration_s") else f"the task's {duration:g} s"
    if duration > MAX_DURATION_S:
        top.fail(dur_key, f"must be <= {MAX_DURATION_S:g} s (runtime.config.MAX_DURATION_S), got {duration:g}")
    if ctrl["rate_hz"] > MAX_CONTROL_RATE_HZ:
        co.fail("rate_hz", f"must be <= {MAX_CONTROL_RATE_HZ:g} Hz (runtime.config.MAX_CONTROL_RATE_HZ), "
                           f"got {ctrl['rate_hz']:g}")
    if plant["rate_hz"] > MAX_PLANT_RATE_HZ:
        pl.fail("rate_hz", f"must be <= {MAX_PLANT_RATE_HZ:g} Hz (runtime.config.MAX_PLANT_RATE_HZ), "
                           f"got {plant['rate_hz']:g}")
    if ctrl["jitter_s"] is not None:
        shortest, longest = ctrl["jitter_s"]
        if shortest < 1.0 / MAX_CONTROL_RATE_HZ:
            co.doc.fail(co.path + ("jitter_s", 0), f"must be >= {1.0 / MAX_CONTROL_RATE_HZ:g} s "
                                                   f"(1 / runtime.config.MAX_CONTROL_RATE_HZ), got {shortest:g}")
        rate = f"controller periods of {shortest:g} s"
    else:
        shortest = longest = 1.0 / ctrl["rate_hz"]
        rate = f"controller.rate_hz {ctrl['rate_hz']:g}"
    rows = duration / shortest
    if rows > MAX_LOG_ROWS:
        top.fail(dur_key, f"{dur_text} at {rate} is {rows:.3g} controller instants, above runtime.config."
                          f"MAX_LOG_ROWS = {MAX_LOG_ROWS}: shorten the run or lower the controller rate")
    steps = duration * plant["rate_hz"]
    if steps > MAX_PLANT_STEPS:
        top.fail(dur_key, f"{dur_text} at plant.rate_hz {plant['rate_hz']:g} is {steps:.3g} RK4 steps, above "
                          f"runtime.config.MAX_PLANT_STEPS = {MAX_PLANT_STEPS}: shorten the run or lower the rate")
    per_period = min(longest, duration) * plant["rate_hz"]
    if per_period > MAX_SUBSTEPS_PER_PERIOD:
        pl.fail("rate_hz", f"{plant['rate_hz']:g} Hz is {per_period:.3g} RK4 steps per controller period of "
                           f"{longest:g} s, above runtime.config.MAX_SUBSTEPS_PER_PERIOD = {MAX_SUBSTEPS_PER_PERIOD}")


def load_scenario(path, dof: int) -> Scenario:
    path = Path(path)
    doc = yamlsafe.load(path)
    if not isinstance(doc.data, dict):
        raise RdmInputError("document", "expected a mapping (scenario: ..., task: ..., ...)", str(path))
    return parse_scenario(doc, dof, path.parent)

"""Collision avoidance by configuration control (thesis Chapter 3, THESIS-SPEC §A.1-A.7): the driver of
the C loop (csrc/ca.c) and a readable Python reference of every step it takes.

    from runtime.avoidance import Settings, ConfigurationControl, line_trajectory
    from runtime.obstacles import parse
    cc = ConfigurationControl(robot, Settings(wc_mode="colbaugh"), parse(scenario["obstacles"], "s.yaml"))
    run = cc.run(q0, line_trajectory(P0, R0, P1, R1, duration=5.0, dt=0.01))

The velocity-level weighted damped least squares (3.3.7-3.3.11) with the main task split into the
tool's position and orientation, and the additional tasks as rows J_c qdot ~ Zdot_r weighted by W_c:
joint-limit avoidance (2.4.4), static/moving obstacles (SOCA/MOCA, 3.3.12-3.3.16) and self-collision
(SCA, the same relative row between two arm bodies, §A.4 [R]), the optimisation task (Chapter 2's
approach II, 2.3.22-2.3.28: joint-limit avoidance by a p-norm, or task compatibility, §B.3, §B.6) and
a joint-combination task (Z = c^T q, S4-7); W_v fixed or c / sigma_min (§A.3). `reference` is the
self-motion-stabilised AHIC's reference qd_r, qdd_r (§C.4) over the same tasks.
The arm's primitives are the robot's `collision:` model (rdm/collision.py), the obstacles those of
runtime.obstacles; every distance is exact (runtime.geometry / geometry.c).

Units: m, rad, s (the thesis' mm become m; its k = 0.01 of (3.3.16) only makes sense in m [Q-2, Q-14]).
Pairs: every arm primitive x every obstacle (active while gap < soi - radius), then every primitive
pair of the model's self pairs (active while gap < self_margin); gaps are always measured (so a run
with the rows off still reports collisions), rows added only where enabled.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, fields

import numpy as np

from rdm.errors import RdmFault, RdmInputError

from .core import double_ptr, load_core
from .frames import expso3, logso3
from .geometry import Capsule, Cylinder, Sphere, closest_full
from .layout import enum, log_columns

KIND = {"sphere": 0, "capsule": 1, "cylinder": 2}
SHAPE = {"sphere": Sphere, "capsule": Capsule, "cylinder": Cylinder}
LIMITS = enum("ca_limits")
CT = enum("ca_traj_layout")
CT_P, CT_V, CT_R, CT_W, CT_WIDTH = (CT[k] for k in ("CT_P", "CT_V", "CT_R", "CT_W", "CT_WIDTH"))


@dataclass
class Settings:
    """The configuration controller's settings, SI units (m, rad, s). The thesis gives none of the
    gains or weights of Chapter 3 [Q-9, Q-11..Q-14]; the defaults, in m/rad units:

    - wp, wo (1, 1, 1): W_P, W_O diagonals (base axes); 0 switches a sub-task off (Fig 3.12).
    - kpp, kpo 10 1/s: K_pp, K_po of (3.3.10-3.3.11) (THESIS-SPEC §A.9's reproduction of S3-4).
    - wv_mode 'fixed' with wv 0.01 (§A.9: 0.001-0.01 reproduces q4 >= 80 deg and the conditioning);
      'time-varying': W_v = (wv_c / sigma_min) I capped at wv_max, sigma_min of the active rows of
      [J_P; J_O] (wp, wo > 0); wv_c 0.00337 = wv times sigma_min at q_iso (0.337 in m/rad), wv_max
      0.1 = 10 wv (§A.3 [R]).
    - jla False; jla_lower/jla_upper (n,) rad, None: the robot's joint limits; jla_buffer 5 deg and
      jla_w0 100 (the thesis' planar values, Sec. 2.4.1.5); jla_kc 10 1/s: Zdot_r,i = kc (q_m,i - q_i).
    - wc_mode 'fixed' with wc 1e4, or 'colbaugh': W_c = k (1/g^2 - 1/m^2) (3.3.16) with colbaugh_k
      0.01 m^2 (Fig 3.18), g = the gap >= gap_floor 0.1 mm, m = soi - radius, capped at wc_max 1e6
      (= k / gap_floor^2: the cap is reached at the floor). A row only inhibits approach, and the
      least squares lets a fraction ~ 1 / (W_c |J_c|^2) of the main task's demand through: with
      W_P = 1 and |J_c| ~ 0.1 m/rad, W_c = 100 lets REDIESTRO's link 3 into its base on the Sec.
      3.3.2.3 trajectory (9 cm deep), 1e4 keeps it out (the thesis' "W_c too small" of Fig 3.17).
    - repulsion 0 1/s: Zdot_r = -u^T pdot_k + repulsion (m - gap) (0: the thesis' "inhibit approach").
    - kv_ca 20 1/s: acceleration-level rows (AHIC, ca_rows level 1) drive the approach rate to its
      velocity-level target with this gain.
    - avoidance True: obstacle rows (False: obstacles only measured); self_collision True with
      self_margin 0.02 m: self rows active while gap < 20 mm.
    - dt 0.01 s: the thesis' 10 ms step (Sec. 3.3.2.3).
    - opt 'none': the optimisation additional task (2.3.22-2.3.28, THESIS-SPEC B.3): 'jla-p' minimises
      psi = sum |K_i x_i|^p, x = (q - q_c) / dq, q_c the mid-range and dq the range of jla_lower/upper
      (2.4.7-2.4.8; opt_p >= 2, default 2; opt_k (n) default 1); 'compatibility' maximises
      phi = alpha^2 = 1 / (u^T J_P J_P^T u) along opt_u (3, base axes, normalised; default y) (2.4.15-2.4.16).
      Z = N_e^T dpsi/dq, N_e the unit null vector of the main task's active rows (those of wp, wo > 0:
      exactly n - 1 of them), Zdot_r = -opt_kz Z (opt_kz 10 1/s), weight opt_w (1). The thesis gives
      neither K_z nor W_c for approach II [Q-27].
    - angle_c None: the joint-combination task (S4-7 "tool orientation") off; n coefficients c: Z = c^T q,
      Zdot_r = angle_k (angle - Z) (angle rad, angle_k 10 1/s), weight angle_w (100).
    """
    wp: tuple = (1.0, 1.0, 1.0)
    wo: tuple = (1.0, 1.0, 1.0)
    kpp: float = 10.0
    kpo: float = 10.0
    wv_mode: str = "fixed"
    wv: float = 0.01
    wv_c: float = 0.00337
    wv_max: float = 0.1
    jla: bool = False
    jla_lower: tuple | None = None
    jla_upper: tuple | None = None
    jla_buffer: float = math.radians(5.0)
    jla_w0: float = 100.0
    jla_kc: float = 10.0
    wc_mode: str = "fixed"
    wc: float = 1e4
    colbaugh_k: float = 0.01
    wc_max: float = 1e6
    gap_floor: float = 1e-4
    repulsion: float = 0.0
    kv_ca: float = 20.0
    avoidance: bool = True
    self_collision: bool = True
    self_margin: float = 0.02
    dt: float = 0.01
    opt: str = "none"
    opt_p: float = 2.0
    opt_k: tuple | None = None
    opt_u: tuple = (0.0, 1.0, 0.0)
    opt_kz: float = 10.0
    opt_w: float = 1.0
    angle_c: tuple | None = None
    angle: float = 0.0
    angle_w: float = 100.0
    angle_k: float = 10.0

    @classmethod
    def parse(cls, raw, source=None, path="avoidance") -> "Settings":
        """Settings from a mapping of these field names (a scenario's `avoidance:` section)."""
        if raw is None:
            return cls()
        if not isinstance(raw, dict):
            raise RdmInputError(path, f"expected a mapping of settings, got {type(raw).__name__}", source)
        names = {f.name for f in fields(cls)}
        for k in raw:
            if k not in names:
                raise RdmInputError(f"{path}.{k}", f"unknown setting (allowed: {', '.join(sorted(names))})", source)
        return cls(**raw)

    def checked(self, n: int, lower, upper, source=None, path="avoidance") -> "Settings":
        """A copy with vectors as float tuples and the JLA limits filled in (`lower`, `upper`: the
        robot's), or RdmInputError naming the first bad field."""
        def fail(name, problem):
            raise RdmInputError(f"{path}.{name}", problem, source)

        def number(name, minimum=0.0, positive=False):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)):
                fail(name, f"expected a number, got {v!r}")
            if not math.isfinite(v):
                fail(name, f"must be finite, got {v!r}")
            if positive and not v > 0:
                fail(name, f"must be > 0, got {v:g}")
            if v < minimum:
                fail(name, f"must be >= {minimum:g}, got {v:g}")
            return float(v)

        def vector(name, size, default=None):
            v = getattr(self, name)
            if v is None:
                v = default
            try:
                a = np.asarray(v, dtype=float)
            except (TypeError, ValueError):
                fail(name, f"expected {size} numbers, got {v!r}")
            if a.shape != (size,):
                fail(name, f"expected {size} numbers, got shape {a.shape}")
            if not np.all(np.isfinite(a)):
                fail(name, "must be finite (no NaN or infinity)")
            return tuple(float(x) for x in a)

        def flag(name):
            if not isinstance(getattr(self, name), bool):
                fail(name, f"expected true or false, got {getattr(self, name)!r}")
            return getattr(self, name)

        def choice(name, options):
            if getattr(self, name) not in options:
                fail(name, f"must be one of {', '.join(options)}, got {getattr(self, name)!r}")
            return getattr(self, name)

        out = {"wp": vector("wp", 3), "wo": vector("wo", 3)}
        for name, a in (("wp", out["wp"]), ("wo", out["wo"])):
            if min(a) < 0:
                fail(name, f"weights must be >= 0, got {min(a):g}")
        for name in ("kpp", "kpo", "wv_c", "jla_w0", "jla_kc", "wc", "colbaugh_k", "repulsion", "kv_ca",
                     "self_margin", "opt_kz", "opt_w", "angle_w", "angle_k"):
            out[name] = number(name)
        for name in ("wv", "wv_max", "jla_buffer", "wc_max", "gap_floor", "dt"):
            out[name] = number(name, positive=True)
        out["wv_mode"] = choice("wv_mode", ("fixed", "time-varying"))
        out["wc_mode"] = choice("wc_mode", ("fixed", "colbaugh"))
        if out["wv_mode"] == "time-varying" and not out["wv_c"] > 0:
            fail("wv_c", "must be > 0 for wv_mode time-varying")
        for name in ("jla", "avoidance", "self_collision"):
            out[name] = flag(name)
        out["jla_lower"] = vector("jla_lower", n, lower)
        out["jla_upper"] = vector("jla_upper", n, upper)
        out["opt"] = choice("opt", ("none", "jla-p", "compatibility"))
        out["opt_p"] = number("opt_p", minimum=2.0)
        out["opt_k"] = vector("opt_k", n, [1.0] * n)
        if min(out["opt_k"]) < 0:
            fail("opt_k", f"must be >= 0, got {min(out['opt_k']):g}")
        u = np.array(vector("opt_u", 3))
        if not np.linalg.norm(u) > 0:
            fail("opt_u", "must be a nonzero direction")
        out["opt_u"] = tuple(float(x) for x in u / np.linalg.norm(u))
        out["angle_c"] = None if self.angle_c is None else vector("angle_c", n)
        out["angle"] = number("angle", minimum=-math.inf)
        if out["opt"] != "none":
            active = sum(w > 0 for w in out["wp"] + out["wo"])
            if active != n - 1:
                fail("opt", f"needs exactly n - 1 = {n - 1} main-task rows (wp, wo > 0), got {active}")
        if out["jla"] or out["opt"] == "jla-p":
            bad = [i for i in range(n) if not out["jla_lower"][i] < out["jla_upper"][i]]
            if bad:
                fail("jla_lower", f"joint {bad[0] + 1}: must be below jla_upper "
                                  f"({out['jla_lower'][bad[0]]:g} >= {out['jla_upper'][bad[0]]:g} rad)")
        return Settings(**out)


def collision_fields(gap, pair, pairs) -> tuple[int, dict]:
    """(k, fields) of a run's gap_min / pair_min history over `pairs`: summary.json's min_distance_m
    (the smallest gap, at instant k; < 0: overlap), its closest_pair ("link4/2 - ball") and
    collision_steps (instants with an overlap); no pair checked: no distance, no pair, 0."""
    if not len(pairs) or not np.isfinite(gap).any():
        return 0, {"min_distance_m": None, "closest_pair": None, "collision_steps": 0}
    k = int(np.nanargmin(gap))
    a, b = pairs[int(pair[k])]
    return k, {"min_distance_m": float(gap[k]), "closest_pair": f"{a} - {b}",
               "collision_steps": int(np.count_nonzero(gap < 0.0))}


def prim_names(model) -> list:
    """'base/0', 'link4/2', 'tool/0': body / index of the primitive within its body, in file order."""
    seen: dict = {}
    names = []
    for p in model.collision.primitives:
        names.append(f"{p.body}/{seen.get(p.body, 0)}")
        seen[p.body] = seen.get(p.body, 0) + 1
    return names


def self_pairs(model) -> list:
    """(i, j) primitive indices of every primitive pair of the model's self-collision body pairs."""
    prims = model.collision.primitives
    return [(i, j) for a, b in model.collision.pairs
            for i, pa in enumerate(prims) if pa.body == a for j, pb in enumerate(prims) if pb.body == b]


def frame_of(robot, q, body: str):
    """(o, R) of a body's frame at q (the base: the identity)."""
    i = robot.body_index(body)
    if i == 0:
        return np.zeros(3), np.eye(3)
    o, R = robot.link_frames(q)
    return o[i - 1], R[i - 1]


def _frame_point(o, R, r) -> np.ndarray:
    """o + R r summed in ca.c's order (frame_point): the reference then sees the C's shapes to the
    last bit, which GJK's iterates (and so the critical points of cylinder pairs) depend on."""
    return o + R[:, 0] * r[0] + R[:, 1] * r[1] + R[:, 2] * r[2]


def place_primitives(robot, q) -> list:
    """[(name, runtime.geometry shape)]: the arm's primitives placed in the base frame at q."""
    o, R = robot.link_frames(np.asarray(q, float))
    out = []
    for name, p in zip(prim_names(robot.model), robot.model.collision.primitives):
        i = robot.body_index(p.body)
        p0, p1 = (np.array(p.p0), np.array(p.p1)) if i == 0 else (_frame_point(o[i - 1], R[i - 1], x) for x in (p.p0, p.p1))
        out.append((name, Sphere(p0, p.radius) if p.kind == "sphere" else SHAPE[p.kind](p0, p1, p.radius)))
    return out


PAR_SIN0, PAR_SIN1 = 0.05, 0.1      # ca.c's CA_PAR_SIN0, CA_PAR_SIN1: the near-parallel band of sin nu


def _axis(shape):
    """Unit axis of a capsule or cylinder, None for a sphere."""
    return None if isinstance(shape, Sphere) else (shape.p1 - shape.p0) / np.linalg.norm(shape.p1 - shape.p0)


def parallel_blend(a, b) -> float:
    """beta of ca.c's near-parallel rows: 1 for sin nu <= 0.05, 0 for sin nu >= 0.1, a cosine between
    (0 if either is a sphere)."""
    ea, eb = _axis(a), _axis(b)
    if ea is None or eb is None:
        return 0.0
    sn = float(np.linalg.norm(np.cross(ea, eb)))
    if sn <= PAR_SIN0:
        return 1.0
    return 0.0 if sn >= PAR_SIN1 else 0.5 * (1 + math.cos(math.pi * (sn - PAR_SIN0) / (PAR_SIN1 - PAR_SIN0)))


def end_points(a, b) -> list:
    """The four end rows' axis points (x_a, x_b): a's ends p0, p1 and their clamped projections on b's
    axis, then b's ends and theirs on a's (thesis Fig 3.5: B_i, T_i; Q-22: B_j, T_j)."""
    def onto(e, s):
        d = s.p1 - s.p0
        return s.p0 + min(1.0, max(0.0, (e - s.p0) @ d / (d @ d))) * d
    return [(e, onto(e, b)) for e in (a.p0, a.p1)] + [(onto(e, a), e) for e in (b.p0, b.p1)]


def force_ellipsoid(J) -> dict:
    """The force ellipsoid F^T (J J^T) F = 1 of a task Jacobian J (m x n; unit-norm joint torques
    tau = J^T F, THESIS-SPEC B.6): its major axis is the eigenvector of the SMALLEST eigenvalue of
    J J^T (the thesis says largest, Q-30), with transfer ratio alpha = lambda^-1/2 (2.4.15) along it.
    {'major_axis', 'alpha_major', 'minor_axis', 'alpha_minor'} (unit axes, signs as numpy's eigh)."""
    lam, vec = np.linalg.eigh(np.asarray(J, float) @ np.asarray(J, float).T)
    return {"major_axis": vec[:, 0], "alpha_major": float(lam[0] ** -0.5),
            "minor_axis": vec[:, -1], "alpha_minor": float(lam[-1] ** -0.5)}


# ------------------------------------------------------------------ trajectories (one row per step)
def line_trajectory(p0, R0, p1, R1, duration: float, dt: float = 0.01, hold: float = 0.0) -> np.ndarray:
    """(nk, CT_WIDTH) rows at t = k dt, k = 0 .. (duration + hold) / dt (§A.2 [R]): position linear in t
    from p0 to p1, orientation R^d(s) = Rot(k, s Theta) R0 about the fixed axis k of R1 R0^T, s = t /
    duration, omega^d = Theta k / duration; then `hold` seconds at the final pose (rates 0)."""
    p0, p1, R0, R1 = (np.asarray(x, float) for x in (p0, p1, R0, R1))
    if not (duration > 0 and dt > 0 and hold >= 0):
        raise RdmInputError("trajectory", f"duration and dt must be > 0 and hold >= 0, got {duration}, {dt}, {hold}")
    K = logso3(R1 @ R0.T)
    nk = int(round((duration + hold) / dt)) + 1
    rows = np.zeros((nk, CT_WIDTH))
    for k in range(nk):
        t = k * dt
        s = min(t / duration, 1.0)
        moving = t < duration
        rows[k, CT_P:CT_P + 3] = p0 + s * (p1 - p0)
        rows[k, CT_V:CT_V + 3] = (p1 - p0) / duration if moving else 0.0
        rows[k, CT_R:CT_R + 9] = (expso3(s * K) @ R0).ravel()
        rows[k, CT_W:CT_W + 3] = K / duration if moving else 0.0
    return rows


def hold_trajectory(p, R0, R1, duration: float, dt: float = 0.01, hold: float = 0.0) -> np.ndarray:
    """Position held at p while the orientation turns from R0 to R1 (H3-2)."""
    return line_trajectory(p, R0, p, R1, duration, dt, hold)


# ------------------------------------------------------------------ the controller
@dataclass
class Run:
    """One kinematic simulation (ConfigurationControl.run); units m, rad, s."""
    t: np.ndarray
    log: dict
    pairs: list
    prim_names: list
    obstacles: tuple
    wall_time: float
    fault: str | None = None
    settings: Settings = field(default_factory=Settings)

    @property
    def peak_joint_accel(self) -> float:
        """max |diff(qd) / dt| over the run (rad/s^2)."""
        qd = self.log["qd"]
        return float(np.max(np.abs(np.diff(qd, axis=0)) / np.diff(self.t)[:, None])) if len(qd) > 1 else 0.0


class ConfigurationControl:
    """The velocity-level configuration controller of `robot` (an rdm.Robot with a `collision:`
    model) with `settings` and `obstacles` (runtime.obstacles.Obstacle): `.run`, `.step` and `.rows`
    run the C (csrc/ca.c); `.reference_step` and `.reference_rows` are the same equations in numpy
    on robot.point_kinematics and runtime.geometry, for tests. `cflags`: as in core.load_core (the
    build the C runs in, e.g. a deployment's -O2 -ffast-math)."""

    def __init__(self, robot, settings: Settings | None = None, obstacles=(), source=None, cflags=()):
        model = robot.model
        if model.collision is None:
            raise RdmInputError("collision", f"robot {robot.name} has no collision model", source)
        self.robot, self.n = robot, robot.n
        self.settings = (settings or Settings()).checked(self.n, model.lower, model.upper, source)
        self.obstacles = tuple(obstacles)
        self.prims = model.collision.primitives
        self.prim_names = prim_names(model)
        self.self_pairs = self_pairs(model)
        for what, count, limit in (("primitives", len(self.prims), "CA_MAX_PRIMS"),
                                   ("obstacles", len(self.obstacles), "CA_MAX_OBS"),
                                   ("self pairs", len(self.self_pairs), "CA_MAX_SELF")):
            if count > LIMITS[limit]:
                raise RdmInputError("collision", f"{count} {what}, more than the loop's {LIMITS[limit]}", source)
        self.pairs = [(a, ob.name) for ob in self.obstacles for a in self.prim_names]
        self.pairs += [(self.prim_names[i], self.prim_names[j]) for i, j in self.self_pairs]
        self.core = load_core(robot, cflags)
        self.ffi, self.lib = self.core.ffi, self.core.lib
        self.c = self.ffi.new("ca_sim *")
        self._fill()

    # ---------------------------------------------------------------- the C
    def _fill(self):
        c, s, model = self.c, self.settings, self.robot.model
        c.standard_dh = int(model.convention == "standard")
        c.prismatic = [int(not link.revolute) for link in model.links]
        c.nprim = len(self.prims)
        for i, p in enumerate(self.prims):
            c.prim[i].kind, c.prim[i].body = KIND[p.kind], self.robot.body_index(p.body)
            c.prim[i].p0, c.prim[i].p1, c.prim[i].r = list(p.p0), list(p.p1), p.radius
        c.nself = len(self.self_pairs)
        for j, (a, b) in enumerate(self.self_pairs):
            c.self_a[j], c.self_b[j] = a, b
        c.nobs = len(self.obstacles)
        for k, ob in enumerate(self.obstacles):
            o = c.obs[k]
            o.kind, o.p0, o.p1, o.r, o.soi = KIND[ob.kind], list(ob.p0), list(ob.p1), ob.radius, ob.soi
            o.nknots = len(ob.knots_t)
            for j, (t, x) in enumerate(zip(ob.knots_t, ob.knots_x)):
                o.kt[j], o.kx[j] = t, list(x)
            o.amp, o.omega, o.phase = list(ob.amp), ob.omega, ob.phase
        c.wp, c.wo, c.kpp, c.kpo = list(s.wp), list(s.wo), s.kpp, s.kpo
        c.wv_mode, c.wv, c.wv_c, c.wv_max = int(s.wv_mode == "time-varying"), s.wv, s.wv_c, s.wv_max
        c.jla, c.jl_lo, c.jl_hi = int(s.jla), list(s.jla_lower), list(s.jla_upper)
        c.jl_buf, c.jl_w0, c.jl_kc = s.jla_buffer, s.jla_w0, s.jla_kc
        c.wc_mode, c.wc, c.colbaugh_k, c.wc_max = int(s.wc_mode == "colbaugh"), s.wc, s.colbaugh_k, s.wc_max
        c.gap_floor, c.repulsion, c.kv_ca = s.gap_floor, s.repulsion, s.kv_ca
        c.avoid_obstacles, c.self_collision, c.self_margin = int(s.avoidance), int(s.self_collision), s.self_margin
        c.dt = s.dt
        lo, hi = np.array(s.jla_lower), np.array(s.jla_upper)
        c.opt = {"none": 0, "jla-p": 1, "compatibility": 2}[s.opt]
        c.opt_p, c.opt_k, c.opt_qc, c.opt_dq = s.opt_p, list(s.opt_k), list((lo + hi) / 2), list(hi - lo)
        c.opt_u, c.opt_kz, c.opt_w = list(s.opt_u), s.opt_kz, s.opt_w
        c.angle_task = int(s.angle_c is not None)
        c.angle_c = list(s.angle_c) if s.angle_c is not None else [0.0] * self.n
        c.angle, c.angle_w, c.angle_k = s.angle, s.angle_w, s.angle_k

    def _ptr(self, a):
        return double_ptr(self.ffi, a)

    def _vec(self, x, size, name):
        a = np.ascontiguousarray(x, dtype=float)
        if a.shape != (size,):
            raise RdmInputError(name, f"expected {size} numbers, got shape {a.shape}")
        return a

    def _fault(self, what):
        raise RdmFault(f"{what}: {self.ffi.string(self.c.msg).decode()}")

    def record(self) -> dict:
        """The C's records of the last rows/step: gaps, minima, counts, cond, sigma_min, W_v, P, errors."""
        c = self.c
        nobs = len(self.obstacles)
        return {"gap_min": c.gap_min, "pair_min": c.pair_min, "gap_self": c.gap_self,
                "gap_obstacle": np.array(list(c.gap_obs)[:nobs]), "n_active": c.n_active,
                "n_overlap": c.n_overlap, "cond": c.cond, "sigma_min": c.sigma_min, "wv": c.wv_now,
                "P": np.array(list(c.P)), "ep": np.array(list(c.ep)), "eo": np.array(list(c.eo)),
                "opt_z": c.opt_z, "opt_index": c.opt_index, "angle_z": c.angle_z}

    def rows(self, t: float, q, qd=None, level: int = 0):
        """(J (m, n), w (m,), target (m,)) of the active additional-task rows at (t, q, qd): the collision
        rows, then the optimisation and joint-combination rows (C, ca_rows)."""
        q = self._vec(q, self.n, "q")
        qd = self._vec(qd if qd is not None else np.zeros(self.n), self.n, "qd")
        m = LIMITS["CA_MAX_ROWS"]
        J, w, z = np.zeros((m, self.n)), np.zeros(m), np.zeros(m)
        r = self.lib.ca_rows(self.c, t, self._ptr(q), self._ptr(qd), level, self._ptr(J), self._ptr(w), self._ptr(z))
        if r < 0:
            self._fault("ca_rows")
        return J[:r], w[:r], z[:r]

    def step(self, t: float, q, traj_row) -> np.ndarray:
        """qdot of one velocity-level step at (t, q) towards the trajectory row (C, ca_vel_step)."""
        q, row = self._vec(q, self.n, "q"), self._vec(traj_row, CT_WIDTH, "traj_row")
        qdot = np.zeros(self.n)
        if self.lib.ca_vel_step(self.c, t, self._ptr(q), self._ptr(row), self._ptr(qdot)) != 0:
            self._fault("ca_vel_step")
        return qdot

    def point_kinematics(self, q, qd, body: int, p_local):
        """(p, v, J (3, n), Jdot qd) of the material point p_local (body axes) of body (0 base, 1..n
        links, n + 1 tool), base axes (C, ca_point_kinematics)."""
        q, qd, pl = self._vec(q, self.n, "q"), self._vec(qd, self.n, "qd"), self._vec(p_local, 3, "p_local")
        p, v, a, J = np.zeros(3), np.zeros(3), np.zeros(3), np.zeros((3, self.n))
        if self.lib.ca_point_kinematics(self.c, self._ptr(q), self._ptr(qd), body, self._ptr(pl), self._ptr(p),
                                        self._ptr(v), self._ptr(J), self._ptr(a)) != 0:
            raise RdmInputError("body", f"must be 0 .. {self.n + 1}, got {body}")
        return p, v, J, a

    def reference(self, t: float, q, qd, xr, ar):
        """(qd_r, qdd_r) of the self-motion-stabilised AHIC's reference (C.4; C, ca_reference): xr =
        [Xdot^r; omega^r], ar = [Xddot^r; omegadot^r] (base axes)."""
        q, qd, xr, ar = (self._vec(x, k, name) for x, k, name in
                         ((q, self.n, "q"), (qd, self.n, "qd"), (xr, 6, "xr"), (ar, 6, "ar")))
        qd_r, qdd_r = np.zeros(self.n), np.zeros(self.n)
        if self.lib.ca_reference(self.c, t, *(self._ptr(x) for x in (q, qd, xr, ar, qd_r, qdd_r))) != 0:
            self._fault("ca_reference")
        return qd_r, qdd_r

    def run(self, q0, traj) -> Run:
        """The kinematic simulation (ca_run): q_{k+1} = q_k + dt qdot_k, one step per trajectory row."""
        q0 = self._vec(q0, self.n, "q0")
        traj = np.ascontiguousarray(traj, dtype=float)
        if traj.ndim != 2 or traj.shape[1] != CT_WIDTH or not len(traj):
            raise RdmInputError("traj", f"expected (nk, {CT_WIDTH}) rows, got shape {traj.shape}")
        cols, width = log_columns(self.n, "ca_log", "CL_")
        log = np.zeros((len(traj), width))
        t0 = time.perf_counter()
        k = self.lib.ca_run(self.c, self._ptr(q0), self._ptr(traj), len(traj), self.settings.dt, self._ptr(log))
        wall = time.perf_counter() - t0
        fault = self.ffi.string(self.c.msg).decode() if self.c.fault else None
        log = log[:k]
        out = {name: log[:, col] for name, col in cols.items()}
        out["gap_obstacle"] = out.pop("gap_obs")[:, :len(self.obstacles)]
        out["pair_min"] = out["pair_min"].astype(int)
        for name in ("n_active", "n_overlap"):
            out[name] = out[name].astype(int)
        return Run(out.pop("t"), out, self.pairs, self.prim_names, self.obstacles, wall, fault, self.settings)

    def time_step(self, qs, traj) -> np.ndarray:
        """Wall time (us) of ca_vel_step on each recorded (q, trajectory row) (the benchmark)."""
        qs = np.ascontiguousarray(qs, dtype=float)
        traj = np.ascontiguousarray(traj, dtype=float)
        us = np.zeros(len(qs))
        self.lib.ca_time_step(self.c, self._ptr(qs), self._ptr(traj), len(qs), self._ptr(us))
        return us

    # ---------------------------------------------------------------- the reference
    def _obstacle_pairs(self, t, shapes):
        for ob in self.obstacles:
            real = ob.shape(t)
            _, _, vel, acc = ob.at(t)
            for i, (_, shape) in enumerate(shapes):
                yield i, None, shape, real, ob.soi - ob.radius, self.settings.avoidance, (ob, vel, acc)

    def reference_rows(self, t: float, q, qd=None, level: int = 0) -> dict:
        """The rows of ca_rows written from the equations (§A.4, §A.7, the near-parallel rows of ca.c),
        every pair evaluated exactly: {'J', 'w', 'target', 'pair' (each row's pair index), 'kind' (each
        row's: 'pair' or 'end0'..'end3'), 'points' (each row's axis/centre points (x_a, x_b)), 'gaps' (per
        pair), 'gap_min', 'pair_min', 'gap_obstacle', 'gap_self', 'n_active', 'n_overlap'}."""
        s = self.settings
        q = np.asarray(q, float)
        qd = np.zeros(self.n) if qd is None else np.asarray(qd, float)
        shapes = place_primitives(self.robot, q)
        pairs = list(self._obstacle_pairs(t, shapes))
        pairs += [(i, j, shapes[i][1], shapes[j][1], s.self_margin, s.self_collision, None)
                  for i, j in self.self_pairs]
        out = {"J": [], "w": [], "target": [], "pair": [], "kind": [], "points": []}
        gaps = []
        for p, (i, j, a, b, margin, enabled, obstacle) in enumerate(pairs):
            res = closest_full(a, b)
            gap = res["distance"]
            gaps.append(gap)
            if not (enabled and gap < margin):
                continue
            beta = parallel_blend(a, b)
            candidates = [("pair", res["point_a"] - a.radius * res["direction"],
                           res["point_b"] + b.radius * res["direction"], 1 - beta)] if beta < 1 else []
            if beta > 0:
                candidates += [(f"end{k}", *ends, beta / 2) for k, ends in enumerate(end_points(a, b))
                               if np.linalg.norm(ends[1] - ends[0]) > 0]
            for kind, xa, xb, scale in candidates:
                u = (xb - xa) / np.linalg.norm(xb - xa) if kind != "pair" else res["direction"]
                J, z = self._row(q, qd, level, i, j, obstacle, xa, xb, u, gap, margin)
                for key, v in (("J", J), ("w", scale * self._weight(gap, margin)), ("target", z), ("pair", p),
                               ("kind", kind), ("points", (xa, xb))):
                    out[key].append(v)
        gaps = np.array(gaps)
        nobs, npr = len(self.obstacles), len(self.prims)
        selfg = gaps[nobs * npr:]
        out.update(J=np.array(out["J"]).reshape(-1, self.n), w=np.array(out["w"]), target=np.array(out["target"]),
                   gaps=gaps, gap_min=gaps.min() if len(gaps) else 1e300,
                   pair_min=int(np.argmin(gaps)) if len(gaps) else -1,
                   gap_obstacle=np.array([gaps[k * npr:(k + 1) * npr].min() for k in range(nobs)]),
                   gap_self=selfg.min() if len(selfg) else 1e300, n_active=len(out["w"]),
                   n_overlap=int(np.sum(gaps < 0)))
        return out

    def _row(self, q, qd, level, i, j, obstacle, xa, xb, u, gap, margin):
        """(J_c, target) of a row between the material points now at xa (primitive i) and xb (primitive
        j, or the obstacle): the critical balls' centres, u the direction a -> b."""
        s = self.settings
        _, va, Ja, aa = self._point(q, qd, self.prims[i].body, xa)
        if obstacle:
            vb, ab, Jb, vb_obs = obstacle[1], obstacle[2], np.zeros((3, self.n)), obstacle[1]
        else:
            _, vb, Jb, ab = self._point(q, qd, self.prims[j].body, xb)
            vb_obs = np.zeros(3)
        Jc = -u @ (Ja - Jb)                                           # (3.3.15), relative for SCA
        if level == 0:                                                # J_c qdot ~ Zdot_r
            return Jc, -u @ vb_obs + s.repulsion * (margin - gap)
        vrel, D = vb - va, np.linalg.norm(xb - xa)                    # §A.7 on the ball centres
        gd = u @ vrel
        bias = u @ (ab - aa) + ((vrel @ vrel - gd ** 2) / D if D > 1e-9 else 0.0)
        return Jc, -s.kv_ca * (gd - s.repulsion * (margin - gap)) - bias

    def _point(self, q, qd, body, p):
        """(p, pdot, J, Jdot qd) of the material point of `body` now at p (base axes)."""
        o, R = frame_of(self.robot, q, body)
        return self.robot.point_kinematics(q, qd, body, R.T @ (p - o))

    def _weight(self, gap, margin):
        """W_c: fixed, or Colbaugh (3.3.16) k (1/g^2 - 1/m^2), g = max(gap, floor), capped."""
        s = self.settings
        if s.wc_mode == "fixed":
            return s.wc
        g = max(gap, s.gap_floor)
        return min(s.wc_max, max(0.0, s.colbaugh_k * (1 / g ** 2 - 1 / margin ** 2)))

    def jla_weight(self, i, qi):
        """(W_c,i, q_m,i) of (2.4.4) for joint i at qi: the cosine buffer schedule of its nearer limit."""
        s = self.settings
        lo, hi, tau = s.jla_lower[i], s.jla_upper[i], s.jla_buffer
        if qi > hi - tau:
            qm, d = hi, hi - qi
        elif qi < lo + tau:
            qm, d = lo, qi - lo
        else:
            return 0.0, qi
        return (s.jla_w0 / 2 if d < 0 else s.jla_w0 / 4 * (1 + math.cos(math.pi * d / tau))), qm

    def reference_null_vector(self, q) -> np.ndarray:
        """N_e: the unit null vector of the main task's active rows (those of [J_P; J_O] with wp, wo > 0)
        from numpy's SVD, signed so that det [J_active; N_e^T] > 0 (ca.c's convention)."""
        s = self.settings
        Jm = self.robot.pose_jacobian_jdot(np.asarray(q, float), np.zeros(self.n))[2]
        Ja = Jm[[i for i, w in enumerate(s.wp + s.wo) if w > 0]]
        Ne = np.linalg.svd(Ja)[2][-1]
        return Ne if np.linalg.det(np.vstack([Ja, Ne])) > 0 else -Ne

    def reference_objective(self, q) -> tuple:
        """(psi, dpsi/dq) of the optimisation task: jla-p in closed form (2.4.7-2.4.8); compatibility
        psi = -phi = -1 / (u^T J_P J_P^T u) with dJ_P/dq_j from the pose kernel's Jdot qd by polarisation
        (column k: [h(e_j + e_k) - h(e_j - e_k)] / 4, h(v) = Jdot_P(v) v)."""
        s, q = self.settings, np.asarray(q, float)
        if s.opt == "jla-p":
            lo, hi = np.array(s.jla_lower), np.array(s.jla_upper)
            x, k, p = (q - (lo + hi) / 2) / (hi - lo), np.array(s.opt_k), s.opt_p
            return (float(np.sum(np.abs(k * x) ** p)),
                    p * k ** p * np.abs(x) ** (p - 1) * np.sign(x) / (hi - lo))
        u, E = np.array(s.opt_u), np.eye(self.n)
        JP = self.robot.pose_jacobian_jdot(q, np.zeros(self.n))[2][:3]
        h = lambda v: self.robot.pose_jacobian_jdot(q, v)[3][:3]
        dJ = [np.array([(h(E[j] + E[k]) - h(E[j] - E[k])) / 4 for k in range(self.n)]).T for j in range(self.n)]
        sv = JP.T @ u
        sigma = sv @ sv
        return -1 / sigma, np.array([2 * sv @ (dJ[j].T @ u) / sigma ** 2 for j in range(self.n)])

    def reference_task_rows(self, q, h: float = 1e-6) -> dict:
        """The optimisation and joint-combination rows of ca_rows at level 0 from numpy: Z = N_e^T
        dpsi/dq (2.3.26), J_c by central differences of that Z (step h), Zdot_r = -opt_kz Z; Z = c^T q,
        Zdot_r = angle_k (angle - Z). {'J', 'w', 'target', 'opt_z', 'opt_index', 'angle_z'} (opt_index
        psi for jla-p, phi = alpha^2 for compatibility)."""
        s, q = self.settings, np.asarray(q, float)
        out = {"J": [], "w": [], "target": [], "opt_z": 0.0, "opt_index": 0.0, "angle_z": 0.0}
        if s.opt != "none":
            Z = lambda x: self.reference_null_vector(x) @ self.reference_objective(x)[1]
            psi = self.reference_objective(q)[0]
            out.update(opt_z=Z(q), opt_index=psi if s.opt == "jla-p" else -psi)
            out["J"].append(np.array([(Z(q + h * e) - Z(q - h * e)) / (2 * h) for e in np.eye(self.n)]))
            out["w"].append(s.opt_w)
            out["target"].append(-s.opt_kz * out["opt_z"])
        if s.angle_c is not None:
            out["angle_z"] = float(np.array(s.angle_c) @ q)
            out["J"].append(np.array(s.angle_c))
            out["w"].append(s.angle_w)
            out["target"].append(s.angle_k * (s.angle - out["angle_z"]))
        out.update(J=np.array(out["J"]).reshape(-1, self.n), w=np.array(out["w"]), target=np.array(out["target"]))
        return out

    def reference_system(self, t: float, q, traj_row):
        """(A, b, info) of the velocity-level step (3.3.7-3.3.11) + JLA + W_v, from the robot's
        pose Jacobian kernel and numpy's SVD."""
        s = self.settings
        q, row = np.asarray(q, float), np.asarray(traj_row, float)
        P, R, Jm, _ = self.robot.pose_jacobian_jdot(q, np.zeros(self.n))
        JP, JO = Jm[:3], Jm[3:]
        sv = np.linalg.svd(Jm[[i for i, w in enumerate(s.wp + s.wo) if w > 0]], compute_uv=False)   # active rows
        wv = s.wv if s.wv_mode == "fixed" else min(s.wv_c / sv[-1], s.wv_max)
        Rd = row[CT_R:CT_R + 9].reshape(3, 3)
        ep = row[CT_P:CT_P + 3] - P
        eo = 0.5 * sum(np.cross(R[:, k], Rd[:, k]) for k in range(3))
        Pr, Or = row[CT_V:CT_V + 3] + s.kpp * ep, row[CT_W:CT_W + 3] + s.kpo * eo
        WP, WO = np.diag(s.wp), np.diag(s.wo)
        A = JP.T @ WP @ JP + JO.T @ WO @ JO + wv * np.eye(self.n)
        b = JP.T @ WP @ Pr + JO.T @ WO @ Or
        rows = self.reference_rows(t, q)
        tasks = self.reference_task_rows(q)
        for r in (rows, tasks):
            A += r["J"].T @ np.diag(r["w"]) @ r["J"]
            b += r["J"].T @ (r["w"] * r["target"])
        if s.jla:
            for i in range(self.n):
                wj, qm = self.jla_weight(i, q[i])
                A[i, i] += wj
                b[i] += wj * s.jla_kc * (qm - q[i])
        return A, b, {"P": P, "ep": ep, "eo": eo, "wv": wv, "sigma_min": sv[-1],
                      "cond": sv[0] / sv[-1] if sv[-1] > 0 else 1e300, "Pr": Pr, "Or": Or, "wv_matrix": wv * np.eye(self.n), "tasks": tasks, **rows}

    def reference_step(self, t: float, q, traj_row) -> np.ndarray:
        """qdot = A^-1 b of `reference_system`."""
        A, b, _ = self.reference_system(t, q, traj_row)
        return np.linalg.solve(A, b)

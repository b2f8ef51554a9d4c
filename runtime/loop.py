"""The mixed-rate simulation loop (5.4.1): the plant integrated continuously (fixed-step RK4, at
least 1 kHz, the steps ending on the controller's sampling instants) and the controller as a
discrete block at 200 Hz, or at jittered instants (E.2.1: the real loop ran as fast as the CPU
allowed and the controller used each measured period). Python sets up the C state (rt_sim) from a
RunConfig, runs rt_run once and wraps the log; nothing in the loop itself runs in Python.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace

import numpy as np

from rdm.errors import RdmInputError

from .plant import drives
from .plant import sensor as jr3
from . import trajectory
from .config import RunConfig
from .core import double_ptr, load_core, n_params
from .avoidance import ConfigurationControl, Settings
from .frames import ConstraintFrame
from .layout import enum, log_columns


@dataclass
class Result:
    name: str
    log: dict                 # column -> array over the controller instants
    plan: trajectory.Plan
    cframe: ConstraintFrame
    wall_time: float          # seconds in rt_run (the simulation loop alone)
    sim_time: float
    fault: str | None
    config: RunConfig
    steps: int
    dt_clamped: int
    pairs: list = field(default_factory=list)   # (name, name) of each collision pair (log pair_min)
    plant: object = None      # the robot the plant simulated (with plant.payload: the payload robot)

    @property
    def t(self):
        return self.log["t"]


# rt_sim.mode (enum rt_mode; RT_JOINT_PID is runtime.tracking's)
MODE_CODES = {"original": "RT_ORIGINAL", "modified": "RT_MODIFIED", "slotine-li": "RT_SLOTINE_LI", "ldpd": "RT_LDPD"}
FRICTION_COMPENSATION_DEAD_BAND = 0.01    # rad/s: sgn(qd) of the compensation (5.2.15) is linear below it


def joint_task_table(segments: list, q0) -> np.ndarray:
    """The LDPD joint task as rt.c's table (enum rt_jseg_layout): per segment {t0, t1, q} a rest-to-rest
    quintic per joint from the previous segment's q (the first from q0)."""
    n = len(q0)
    js = enum("rt_jseg_layout", n)
    table = np.zeros((len(segments), js["JS_WIDTH"]))
    q = np.asarray(q0, float)
    for row, sg in zip(table, segments):
        row[js["JS_T0"]], row[js["JS_T1"]] = sg["t0"], sg["t1"]
        for i in range(n):
            c = js["JS_C"] + 6 * i
            row[c:c + 6] = trajectory.quintic(q[i], 0.0, 0.0, sg["q"][i], 0.0, 0.0, sg["t1"] - sg["t0"])
        q = sg["q"]
    return table


def scaled_model(model, mass_scale: float, first_moment_scale: float):
    """`model` with every link mass times mass_scale and every first moment m c times
    first_moment_scale (c times first_moment_scale / mass_scale), the inertia about the CoM unchanged."""
    links = tuple(replace(l, mass=l.mass * mass_scale,
                          com=tuple(c * first_moment_scale / mass_scale for c in l.com)) for l in model.links)
    return replace(model, links=links, digest="")


def controller_theta(robot, plant, theta, source: str) -> np.ndarray:
    """The slotine-li controller's a^(0): the base parameters (robot.base_parameters) of the robot
    file ('nominal'), of the plant ('plant': with a payload, the payload robot's), or of the file's
    model scaled as {mass_scale, first_moment_scale} (base_parameters.of)."""
    bp = robot.base_parameters
    if theta == "nominal":
        return np.array(bp.values, float)
    if theta == "plant":
        return np.array(plant.base_parameters.values, float)
    return np.asarray(bp.of(scaled_model(robot.model, theta["mass_scale"], theta["first_moment_scale"])), float)


POSITIVE_PHYSICAL = ("XX", "YY", "ZZ", "M", "Ia", "FV", "FC")   # inertias about the joint frame's axes,
# masses, armatures, viscous and Coulomb friction coefficients (the regressor's friction columns)


def parameter_bounds(robot, a0: np.ndarray, projection) -> tuple[np.ndarray, np.ndarray]:
    """The projection box of the adaptation (runtime.config): |a_k - a0_k| <= relative |a0_k| + absolute,
    and a_k >= 0 for a base parameter whose regrouping has only positive coefficients on masses,
    diagonal inertias, armatures and friction coefficients (Khalil's M, XX, YY, ZZ, Ia; FV, FC: a
    positive combination of positive physical parameters); no projection: unbounded."""
    if projection is None:
        return np.full(len(a0), -np.inf), np.full(len(a0), np.inf)
    half = projection["relative"] * np.abs(a0) + projection["absolute"]
    lo, hi = a0 - half, a0 + half
    for k, name in enumerate(robot.base_parameters.names):
        terms = robot.base_parameters.regrouping[name]
        if all(c > 0 and phys.rstrip("0123456789") in POSITIVE_PHYSICAL for c, phys in terms):
            lo[k] = max(lo[k], 0.0)
    return lo, hi


def make_cframe(robot, cfg: RunConfig) -> ConstraintFrame:
    o = cfg.cframe["origin"]
    if isinstance(o, str):                       # 'tool': the tool point at the initial configuration
        o, _ = robot.forward_kinematics(cfg.q0)
    return ConstraintFrame(np.asarray(o, float) + cfg.cframe["offset"], np.asarray(cfg.cframe["R"], float))


def sample_times(cfg: RunConfig) -> np.ndarray:
    """Controller instants: every 1/rate, or uniform random periods in jitter_s (seeded)."""
    T = 1.0 / cfg.controller["rate_hz"]
    if cfg.controller["jitter_s"] is None:
        n = int(math.floor(cfg.duration / T + 1e-9))
        return np.arange(n + 1) * T
    rng = np.random.default_rng(cfg.seed)
    lo, hi = cfg.controller["jitter_s"]
    per = rng.uniform(lo, hi, size=int(cfg.duration / lo) + 2)
    t = np.concatenate([[0.0], np.cumsum(per)])
    return t[t <= cfg.duration + 1e-12]


def set_plant(s, model, pc: dict):
    """The plant fields of the rt_sim `s` from a plant section (config.py's `plant`, SI): the rigid arm
    or the double integrators, RK4 rate, Table B-5 friction, actuators (Tables B-5/B-6), encoders and
    the joint hard limits."""
    dynamic = pc["model"] == "dynamic"
    s.kinematic = int(not dynamic)
    s.h_max = 1.0 / pc["rate_hz"]
    coul, brk, visc = drives.friction_params(model)
    s.friction = int(pc["friction"] and dynamic)
    s.f_coul, s.f_brk, s.f_visc, s.v_eps, s.v_s = list(coul), list(brk), list(visc), pc["v_eps"], pc["v_s"]
    kt, imax = drives.actuator_params(model)
    s.actuators = int(pc["actuators"] and dynamic and np.all(kt > 0))
    s.kt = list(np.where(kt > 0, kt, 1.0))
    s.imax = list(imax)
    it = model.interface
    s.amp_gain, s.dac_vmax, s.dac_bits = it.amplifier_gain, it.dac_max_voltage, int(it.dac_bits)
    s.encoders = int(pc["encoders"] and dynamic)
    s.cpr = list(drives.encoder_counts_per_rad(model))
    s.q_lo, s.q_hi = list(model.lower), list(model.upper)


def set_sensor(s, model, sen: dict, seed: int):
    """The JR3 fields of `s` from a sensor section (config.py's `sensor`): filter stage, ranges, noise,
    ADC bits (none without finite ranges), fault injection; the noise generator seeded by `seed`."""
    rng = jr3.ranges(model)
    s.fs_stage = jr3.stage(sen["filter"])
    s.fs_rate = jr3.RATE_HZ
    s.fs_alpha = jr3.alphas()
    s.fs_range = list(rng)
    s.fs_noise = [sen["noise_n"]] * 3 + [sen["noise_nm"]] * 3
    s.fs_noise_raw = int(sen["noise_at"] == "raw")
    s.fs_nan_at = sen["nan_at_s"]
    s.fs_bits = int(model.force_sensor.adc_bits) if sen["adc"] and np.all(np.isfinite(rng)) else 0
    s.fs_overload_fault = int(sen["overload_fault"])
    s.rng = (seed * 0x9E3779B97F4A7C15 + 0x632BE59BD9B4E019) % 2 ** 64 or 1


def start(lib, ffi, s, q0, qd0, T: float):
    """rt_reset at t = 0 and the finite-difference history as if the arm had moved at qd0 during the
    previous controller period T."""
    q0, qd0 = np.ascontiguousarray(q0, float), np.ascontiguousarray(qd0, float)
    lib.rt_reset(s, 0.0, double_ptr(ffi, q0), double_ptr(ffi, qd0))
    prev = np.ascontiguousarray(q0 - qd0 * T)
    qm = np.zeros(len(q0))
    lib.rt_encode(s, double_ptr(ffi, prev), double_ptr(ffi, qm))
    s.qm_prev = list(qm)
    s.qdm_prev = list(qd0)
    s.tm_prev = -T


def run_log(core, s, tk, cols: dict, width: int) -> tuple[dict, int, float]:
    """rt_run over the controller instants tk: ({column: array}, rows written, wall time of rt_run [s])."""
    tk = np.ascontiguousarray(tk, float)
    log = np.zeros((len(tk), width))
    t0 = time.perf_counter()
    nrows = core.lib.rt_run(s, double_ptr(core.ffi, tk), len(tk), double_ptr(core.ffi, log))
    wall = time.perf_counter() - t0
    log = log[:nrows]
    return {k: log[:, v] for k, v in cols.items()}, nrows, wall


def collision_summary(res) -> dict:
    """summary.json's collision fields of a run with a collision model (the log's gap_min column):
    min_distance_m over all checked pairs and instants (< 0: overlap) and its closest_pair
    ("link4/2 - ball"), collision_steps (instants with an overlap), max_active_rows; {} without one."""
    from .avoidance import collision_fields
    gap = res.log.get("gap_min")
    if gap is None or not len(gap) or not np.isfinite(gap).any():
        return {}
    _, fields = collision_fields(gap, res.log["pair_min"], res.pairs)
    return {**fields, "max_active_rows": int(res.log["n_active"].max())}


def fault_text(ffi, s) -> str | None:
    """The run's first fault as one line, None without one."""
    if not s.fault:
        return None
    return f"t = {s.fault_t:.4f} s: {ffi.string(s.msg).decode()}; run stopped, arm braked"


class Simulation:
    """One run: `Simulation(robot, cfg).run()` -> Result; `cflags` as in core.load_core."""

    def __init__(self, robot, cfg: RunConfig, cflags=()):
        self.robot, self.cfg = robot, cfg
        pc, ctrl, sen = cfg.plant, cfg.controller, cfg.sensor
        plant = robot
        if pc["payload"] is not None:          # the plant: the robot with the payload; the controller's model: robot
            if ctrl["mode"] != "slotine-li":
                raise RdmInputError("plant.payload", f"needs controller.mode slotine-li (mode {ctrl['mode']}'s model is "
                                                     f"the plant's own kernels: it would know the payload)", cfg.source)
            from .payload import plant_robot
            pl = pc["payload"]
            plant = plant_robot(robot, pl["mass_kg"], pl["com"], pl["inertia"])
        self.plant = plant
        robot = plant                         # the kernels the loop is compiled with
        refused = robot.manifest.get("refused", {}).get("forward_dynamics")
        if refused and cfg.plant["model"] == "dynamic":
            raise RdmInputError("plant.model", f"dynamic needs the forward dynamics of robot {robot.name}, refused at "
                                               f"generation: {refused} (model: kinematic needs none)", cfg.source)
        self.core = load_core(robot, cflags)
        ffi, lib = self.core.ffi, self.core.lib
        model, n = robot.model, robot.dof
        self.n = n
        self.cols, self.width = log_columns(n, p=n_params(robot))
        s = self.s = ffi.new("rt_sim *")
        C = self.C = make_cframe(robot, cfg)
        # --- measured initial pose -> task plan (the first segment starts there, A.2.2.1)
        set_plant(s, model, pc)
        p0, R0 = robot.forward_kinematics(self.encode(cfg.q0))
        self.plan = trajectory.plan(cfg.task, C.position(p0), C.rotation(R0))
        self.table = np.ascontiguousarray(self.plan.table)
        s.nseg = len(self.table)
        s.seg = ffi.cast("double *", self.table.ctypes.data)
        s.RC = list(C.R.ravel())
        s.pC = list(C.p)
        # --- controller
        if cfg.contact2 is not None and cfg.contact2.task is not None and ctrl["mode"] != "original":
            raise RdmInputError("environment.contact2.task", f"the second contact's task is a row of the original "
                                                             f"AHIC's RR (mode original), not of {ctrl['mode']}", cfg.source)
        s.mode = enum("rt_mode")[MODE_CODES[ctrl["mode"]]]
        if ctrl["mode"] != "ldpd":               # the ERC's [position, orientation] gains (LDPD's: per joint)
            s.kp, s.kv = list(ctrl["kp"]), list(ctrl["kv"])
        s.lam = ctrl["lambda"]
        s.wp, s.wo, s.wv = list(ctrl["wp"]), list(ctrl["wo"]), list(ctrl["wv"])
        coul, _, visc = drives.friction_params(model)
        s.friccomp = int(ctrl["friction_compensation"])
        s.fc_coul, s.fc_visc, s.fc_vdead = list(coul), list(visc), FRICTION_COMPENSATION_DEAD_BAND
        s.fc_scale = ctrl["friction_scale"]
        if ctrl["mode"] == "ldpd":
            self.jseg = joint_task_table(ctrl["joint_task"], cfg.q0)
            s.njseg, s.jseg = len(self.jseg), double_ptr(ffi, self.jseg)
            s.ld_kp, s.ld_kv = list(ctrl["kp"]), list(ctrl["kv"])
        jl = ctrl["jla"]
        s.jla = int(jl["enabled"] and ctrl["mode"] != "slotine-li")     # slotine-li: the avoidance section's JLA
        lo, hi = model.lower, model.upper
        s.jl_lo, s.jl_hi = list(lo + jl["margin"]), list(hi - jl["margin"])     # an infinite limit stays one
        s.jl_buf, s.jl_w0, s.jl_kp, s.jl_kv = jl["buffer"], jl["w0"], jl["kp"], jl["kv"]
        s.dt_max = ctrl["dt_max_s"]
        self.avoidance = None
        if cfg.avoidance is not None or ctrl["mode"] == "slotine-li" or cfg.contact2 is not None:
            # collision rows (ca_rows, level 1) in the RR; slotine-li: the reference (ca_reference); the
            # second contact's point kinematics (ca_point_kinematics)
            if model.collision is None and cfg.avoidance is None:
                what = "controller.mode" if ctrl["mode"] == "slotine-li" else "environment.contact2"
                raise RdmInputError(what, f"is computed by the configuration controller (runtime.avoidance), which "
                                          f"needs the robot's collision: section; {robot.name} has none", cfg.source)
            self.avoidance = ConfigurationControl(robot, self._ca_settings(), cfg.obstacles, cfg.source, cflags)
            s.ca = self.avoidance.c
        if ctrl["mode"] == "slotine-li":
            self._slotine(s)
        if cfg.contact2 is not None:
            self._contact2(s)
        if cfg.surface is not None:
            sf = cfg.surface
            pt, nn = (C.point_to_base(sf.point), C.to_base(sf.normal)) if cfg.surface_frame == "C" else (sf.point, sf.normal)
            s.surface = 1
            s.s_pt, s.s_n = list(pt), list(nn / np.linalg.norm(nn))
            s.s_k, s.s_c, s.s_mu, s.s_vreg = sf.stiffness, sf.damping, sf.friction, sf.v_reg
            if sf.points is not None:
                s.cp_n = len(sf.points)
                s.cp[0:s.cp_n * 3] = list(np.ravel(sf.points))
        if cfg.peg_in_hole is not None:
            self._peg_in_hole(s)
        s.x_t0, s.x_t1 = (cfg.external.start, cfg.external.end) if cfg.external else (math.inf, math.inf)
        s.x_f = list(C.to_base(cfg.external.force_c)) if cfg.external else [0.0] * 3
        set_sensor(s, model, sen, cfg.seed)
        # --- initial state
        self.tk = sample_times(cfg)
        start(lib, ffi, s, cfg.q0, cfg.qd0, self.tk[1] - self.tk[0] if len(self.tk) > 1 else 1.0 / ctrl["rate_hz"])

    def _ca_settings(self) -> Settings:
        """The configuration controller's settings: the avoidance section's (default: no collision
        rows without one); slotine-li's reference takes the controller's W_P, W_O (per segment, in C)
        and W_v = wv I at the velocity level (wv_mode fixed)."""
        cfg, ctrl = self.cfg, self.cfg.controller
        st = cfg.avoidance if cfg.avoidance is not None else Settings(self_collision=False)
        if ctrl["mode"] != "slotine-li":
            return st
        if st.wv_mode != "fixed":
            raise RdmInputError("avoidance.wv_mode", "slotine-li's reference needs a fixed W_v (ca_reference)", cfg.source)
        return replace(st, wp=tuple(ctrl["wp"]), wo=tuple(ctrl["wo"]), wv=ctrl["wv"][0])

    def _slotine(self, s):
        """The Slotine-Li fields of `s`: Lambda, K_D, a^(0) (controller_theta), Gamma and the projection."""
        cfg, ctrl, robot = self.cfg, self.cfg.controller, self.robot
        if robot.base_parameters is None:
            raise RdmInputError("controller.mode", f"slotine-li needs the regressor of robot {robot.name}", cfg.source)
        p = len(robot.base_parameters.names)
        gamma = np.broadcast_to(ctrl["gamma"], (p,)) if np.ndim(ctrl["gamma"]) == 0 else np.asarray(ctrl["gamma"])
        if gamma.shape != (p,):
            raise RdmInputError("controller.gamma", f"expected one value or {p} (the base parameters "
                                                    f"{', '.join(robot.base_parameters.names)}), got {len(gamma)}", cfg.source)
        a0 = controller_theta(robot, self.plant, ctrl["theta"], cfg.source)
        lo, hi = parameter_bounds(robot, a0, ctrl["projection"])
        self.theta0, self.bounds = a0, (lo, hi)
        s.lam_x, s.kd = list(ctrl["lambda_x"]), list(ctrl["kd"])
        s.adapt = int(np.any(gamma > 0))
        # rt.c's arrays (kept alive here): Gamma, the bounds, a^ (updated in place), the regressor's workspace
        self.slotine = {"gamma": np.array(gamma, float), "a_lo": lo, "a_hi": hi, "a_hat": a0.copy(), "Y": np.zeros(self.n * p)}
        for k, a in self.slotine.items():
            setattr(s, k, double_ptr(self.core.ffi, a))

    def _contact2(self, s):
        """The second contact's fields of `s` (environment.contact2, base axes); Z^d of its task: the
        point's distance to the plane at the initial configuration."""
        c2 = self.cfg.contact2
        sf = c2.surface
        s.c2, s.c2_body, s.c2_p = 1, c2.body, list(c2.point)
        s.c2_pt, s.c2_n, s.c2_k, s.c2_c = list(sf.point), list(sf.normal), sf.stiffness, sf.damping
        if c2.task is not None:
            tk = c2.task
            p, *_ = self.avoidance.point_kinematics(self.cfg.q0, np.zeros(self.n), c2.body, c2.point)
            s.c2_task, s.c2_sel, s.c2_m, s.c2_b, s.c2_kz = 1, float(tk["select"]), tk["m"], tk["b"], tk["k"]
            s.c2_fd, s.c2_w, s.c2_zd = tk["force"], tk["weight"], float(sf.normal @ (p - sf.point))

    def _peg_in_hole(self, s):
        """The peg-in-hole fields of `s` (environment.peg_in_hole; the block's pose from {C} to base)."""
        ph, C = self.cfg.peg_in_hole, self.C
        s.ph, s.ph_nh = 1, len(ph.holes)
        s.ph_R, s.ph_o = list((C.R @ ph.R).ravel()), list(C.point_to_base(ph.origin))
        s.ph_xy[0:2 * len(ph.holes)] = [float(c) for h in ph.holes for c in h["center"]]
        s.ph_rc[0:len(ph.holes)] = [h["chamfer_radius"] for h in ph.holes]
        s.ph_rh, s.ph_depth = ph.bore_radius, ph.depth
        pg = ph.peg
        s.ph_tip, s.ph_rp, s.ph_cone, s.ph_len, s.ph_rf = (pg["tip_radius"], pg["radius"], pg["cone_length"],
                                                           pg["length"], pg["flange_radius"])
        s.ph_k, s.ph_c, s.ph_mu, s.ph_vreg = ph.stiffness, ph.damping, ph.friction, ph.v_reg

    def ptr(self, a):
        return double_ptr(self.core.ffi, a)

    def encode(self, q) -> np.ndarray:
        """The encoders' reading of the joint angles q (rt_encode)."""
        qm = np.zeros(self.n)
        self.core.lib.rt_encode(self.s, self.ptr(np.ascontiguousarray(q, float)), self.ptr(qm))
        return qm

    def run(self) -> Result:
        out, nrows, wall = run_log(self.core, self.s, self.tk, self.cols, self.width)
        return Result(self.cfg.name, out, self.plan, self.C, wall, float(out["t"][-1]) if nrows else 0.0,
                      fault_text(self.core.ffi, self.s), self.cfg, int(self.s.c_steps), int(self.s.c_dt_clamped),
                      list(self.avoidance.pairs) if self.avoidance else [], self.plant)

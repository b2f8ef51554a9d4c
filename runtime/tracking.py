"""The "hardware" stage of the Chapter 3 experiments (Sec. 3.4, Appendix D): a joint set-point
trajectory (from the RR/CA kinematic simulation) tracked by independent joint PID at 200 Hz on the
simulated arm -- rt.c's plant (RK4, Table B-5 friction with stiction, actuators and DAC, encoders),
the controller rt.c's mode 2 (joint_pid): tau_i = Kp_i e_i + Ki_i I_i + Kd_i (v qd_ref,i - qdm_i),
e = q_ref - qm, I the clamped integral of e, qdm the backward difference of the encoder angles.

What the CIM controller did, and what we chose (the thesis gives no gains, Q-25):
- No model: no gravity, inertia or friction compensation (App. D: node 2 of the DSP board ran "the
  low level PID controller", its inputs the encoder angles and the set points only). Gravity is held by
  the integral; stiction leaves the final errors the thesis reports (3.4.4, Fig. 3.20).
- The rate term damps only (v = 0, `rate_reference=False`): "the PID controller only uses the rate
  information (obtained by numerically differentiating the measured joint angles) to provide damping"
  (3.4.4). With it a ramp lags by Kd/Kp = 2 zeta / omega_n, the thesis' "typical delay of a PID
  controller" of ~0.1 s. `rate_reference=True` puts qd_ref into the D term (Kd (qd_ref - qdm)).
- Gains per joint (default_gains) from the actuators of Table B-5/B-6 and the inertia the joint sees:
  Kp_i = tau_max,i / E_SAT (the P term alone reaches the torque limit kt imax at an error of E_SAT = 5
  deg), omega_n,i = sqrt(Kp_i / M_ii(q0)) (M with the rotor inertias), Kd_i = 2 zeta J_i omega_n,i with
  zeta = 0.5 (underdamped, like the hardware's: its measured rates oscillate, Fig. 3.20c),
  Ki_i = Kp_i omega_n,i / 50 (the loop J s^3 + Kd s^2 + Kp s + Ki needs Ki < Kd Kp / J = Kp omega_n):
  an integral time of ~5 s, which holds gravity within seconds but leaves a motion's lag Kd/Kp (a
  faster integral winds up during a move and makes the arm overshoot and lead the set point over the
  deceleration), anti-windup |Ki I| <= tau_max / 2.
- pid_lag_s: the delay (`lag`) of the arm's joint rate behind the set-point rate of joint 1, the joint
  the thesis shows (Fig. 3.20a), or of the joint whose set point moves most if joint 1's moves less
  than LAG_MIN_MOTION (then stick-slip dominates). Rates, not angles: on a slow monotonic move the
  angles' correlation hardly changes with the shift, and the slowly varying gravity error moves its
  peak by tenths of a second; `lags_s` gives every joint's.
- The set points respect the robot file's joint limits (the RR's software limits, e.g. +35 deg on
  joint 2, 3.4.4); the arm's mechanical stops, where the simulation faults, lie HARD_STOP_MARGIN
  beyond them (our choice: a PID overshoots a set point held at a limit).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rdm.errors import RdmInputError

from .config import MAX_CONTROL_RATE_HZ, MAX_LOG_ROWS, PLANT_DEFAULTS, SENSOR_DEFAULTS
from .core import double_ptr, load_core, n_params
from .layout import enum, log_columns
from .loop import fault_text, run_log, set_plant, set_sensor, start
from .plant import drives

E_SAT = math.radians(5.0)       # error at which Kp e alone reaches the actuator's torque limit
ZETA = 0.5                      # damping ratio of the PD part
INTEGRAL_CORNER = 0.02          # Ki = Kp omega_n * INTEGRAL_CORNER
WINDUP_FRACTION = 0.5           # |Ki I| <= WINDUP_FRACTION * tau_max
MAX_LAG_S = 1.0                 # pid_lag_s is searched in [-MAX_LAG_S, MAX_LAG_S]
LAG_MIN_MOTION = math.radians(5.0)     # joint 1's lag unless its set point moves less than this
HARD_STOP_MARGIN = math.radians(5.0)   # the plant's joint stops beyond the robot file's limits
SOURCE = "runtime.tracking"


@dataclass(frozen=True)
class PidGains:
    kp: np.ndarray            # N m / rad
    ki: np.ndarray            # N m / (rad s)
    kd: np.ndarray            # N m s / rad
    i_max: np.ndarray         # N m: anti-windup bound on |Ki I|
    rate_reference: bool = False   # D term on qd_ref - qdm (True) or on -qdm (False)


@dataclass
class Tracked:
    t: np.ndarray             # controller instants [s]
    q: np.ndarray             # (nk, n) joint angles of the arm [rad]
    qd: np.ndarray            # (nk, n) joint rates [rad/s]
    qm: np.ndarray            # (nk, n) encoder angles [rad]
    q_ref: np.ndarray         # (nk, n) set points at the instants [rad]
    tau: np.ndarray           # (nk, n) applied torque (after the actuators) [N m]
    pid_lag_s: float          # delay of the joint rate behind the set-point rate of `lag_joint` [s]
    lag_joint: int            # 1-based: joint 1, or the joint moving most (module docstring)
    lags_s: np.ndarray        # (n,) the same delay for every joint [s]
    final_joint_error_deg: np.ndarray   # q_ref - q at the last instant, per joint [deg]
    gains: PidGains
    fault: str | None
    wall_time: float          # seconds in rt_run


def default_gains(robot, q) -> PidGains:
    """The per-joint gains of the module docstring at the configuration q."""
    kt, imax = drives.actuator_params(robot.model)
    tau_max = kt * imax
    if not np.all(np.isfinite(tau_max) & (tau_max > 0)):
        raise RdmInputError("gains", f"robot {robot.name} has no finite actuator torque limit (motor "
                                     f"torque_constant, max_current) for every joint: give the gains", SOURCE)
    J = np.diag(robot.mass_matrix(np.asarray(q, float)))
    kp = tau_max / E_SAT
    wn = np.sqrt(kp / J)
    return PidGains(kp, kp * wn * INTEGRAL_CORNER, 2.0 * ZETA * J * wn, WINDUP_FRACTION * tau_max)


def _array(name, x, shape=None):
    """x as a finite float array (of `shape` if given), else RdmInputError naming `name`."""
    try:
        a = np.array(x, dtype=float)
    except (TypeError, ValueError):
        raise RdmInputError(name, "expected an array of numbers", SOURCE) from None
    if shape is not None and a.shape != shape:
        raise RdmInputError(name, f"expected shape {shape}, got {a.shape}", SOURCE)
    if not np.all(np.isfinite(a)):
        raise RdmInputError(name, "contains NaN or infinity", SOURCE)
    return a


def _gains(g: PidGains, n: int) -> PidGains:
    out = {}
    for k in ("kp", "ki", "kd", "i_max"):
        a = _array(f"gains.{k}", getattr(g, k), (n,))
        if np.any(a < 0):
            raise RdmInputError(f"gains.{k}", "must be >= 0", SOURCE)
        out[k] = a
    return PidGains(**out, rate_reference=bool(g.rate_reference))


def lag(t, ref, meas, max_lag: float = MAX_LAG_S) -> float:
    """The delay d (s) for which meas(t) best matches ref(t - d): the maximum over whole-sample shifts k
    (|k dt| <= max_lag, at most a quarter of the record) of the correlation coefficient of the middle of
    meas (the same window for every k) with ref shifted by k, refined by a parabola through the peak and
    its neighbours. t uniform."""
    t, ref, meas = (np.asarray(a, float) for a in (t, ref, meas))
    dt = (t[-1] - t[0]) / (len(t) - 1)
    K = min(int(round(max_lag / dt)), len(t) // 4)
    b = meas[K:len(meas) - K] - meas[K:len(meas) - K].mean()
    ks = np.arange(-K, K + 1)
    c = np.full(len(ks), -np.inf)
    for j, k in enumerate(ks):
        a = ref[K - k:len(ref) - K - k]
        a = a - a.mean()
        den = math.sqrt(float(a @ a) * float(b @ b))
        if den > 0:
            c[j] = float(a @ b) / den
    j = int(np.argmax(c))
    frac = 0.0
    if 0 < j < len(ks) - 1 and np.all(np.isfinite(c[j - 1:j + 2])):
        den = c[j - 1] - 2 * c[j] + c[j + 1]
        if den < 0:
            frac = 0.5 * (c[j - 1] - c[j + 1]) / den
    return float((ks[j] + frac) * dt)


def halfway_lag(tracked) -> float | None:
    """A second measure of the PID lag: when the measured angle of tracked.lag_joint first covers half
    of its set point's largest excursion from the start, minus when the set point did (None: no motion)."""
    j = tracked.lag_joint - 1
    ref, meas = tracked.q_ref[:, j] - tracked.q_ref[0, j], tracked.q[:, j] - tracked.q_ref[0, j]
    k = int(np.argmax(np.abs(ref)))
    half = 0.5 * ref[k]
    if abs(half) < 1e-6:
        return None
    hit = lambda x: np.flatnonzero(np.sign(half) * x >= abs(half))                # noqa: E731
    r, m = hit(ref), hit(meas)
    return float(tracked.t[m[0]] - tracked.t[r[0]]) if len(r) and len(m) else None


def track(robot, t, q_ref, qd_ref, gains: PidGains | None = None, friction: bool = True, rate_hz: float = 200.0,
          q0=None) -> Tracked:
    """Track the joint set points (t, q_ref, qd_ref) -- times strictly increasing, (len(t), n) arrays,
    rad and rad/s, interpolated linearly between the rows by rt.c -- by the joint PID at rate_hz from
    q0 (default q_ref[0]) at rest, over [t[0], t[-1]] shifted to start at 0. gains: PidGains (default
    default_gains at q0); friction: Table B-5 friction on/off. Bad input: RdmInputError naming it."""
    n = robot.dof
    t = _array("t", t)
    if t.ndim != 1 or len(t) < 2:
        raise RdmInputError("t", f"expected a 1-D array of at least 2 times, got shape {t.shape}", SOURCE)
    if np.any(np.diff(t) <= 0):
        i = int(np.argmax(np.diff(t) <= 0)) + 1
        raise RdmInputError("t", f"times must increase strictly (t[{i}] = {t[i]:g} after {t[i - 1]:g})", SOURCE)
    q_ref = _array("q_ref", q_ref, (len(t), n))
    qd_ref = _array("qd_ref", qd_ref, (len(t), n))
    q0 = q_ref[0].copy() if q0 is None else _array("q0", q0, (n,))
    if not (isinstance(rate_hz, (int, float)) and math.isfinite(rate_hz) and 0 < rate_hz <= MAX_CONTROL_RATE_HZ):
        raise RdmInputError("rate_hz", f"must be a number in (0, {MAX_CONTROL_RATE_HZ:g}], got {rate_hz!r}", SOURCE)
    duration = t[-1] - t[0]
    if duration * rate_hz > MAX_LOG_ROWS:
        raise RdmInputError("t", f"{duration:g} s at {rate_hz:g} Hz is above runtime.config.MAX_LOG_ROWS = "
                                 f"{MAX_LOG_ROWS} controller instants", SOURCE)
    if robot.manifest.get("refused", {}).get("forward_dynamics"):
        raise RdmInputError("robot", f"{robot.name} has no generated forward dynamics (refused at generation)", SOURCE)
    g = _gains(gains, n) if gains is not None else default_gains(robot, q0)

    core = load_core(robot)
    ffi, lib = core.ffi, core.lib
    s = ffi.new("rt_sim *")
    set_plant(s, robot.model, dict(PLANT_DEFAULTS, friction=bool(friction)))
    s.q_lo, s.q_hi = list(robot.model.lower - HARD_STOP_MARGIN), list(robot.model.upper + HARD_STOP_MARGIN)
    set_sensor(s, robot.model, dict(SENSOR_DEFAULTS, overload_fault=False), seed=1)
    s.RC = list(np.eye(3).ravel())
    s.mode = 2
    s.dt_max = 2.0 / rate_hz
    s.pid_kp, s.pid_ki, s.pid_kd, s.pid_imax = list(g.kp), list(g.ki), list(g.kd), list(g.i_max)
    s.pid_vref = int(g.rate_reference)
    jr = enum("rt_jref_layout", n)
    table = np.zeros((len(t), jr["JR_WIDTH"]))
    table[:, jr["JR_t"]] = t - t[0]
    table[:, jr["JR_q"]:jr["JR_q"] + n] = q_ref
    table[:, jr["JR_qd"]:jr["JR_qd"] + n] = qd_ref
    s.njref = len(table)
    s.jref = double_ptr(ffi, table)
    T = 1.0 / rate_hz
    tk = np.arange(int(math.floor(duration / T + 1e-9)) + 1) * T
    start(lib, ffi, s, q0, np.zeros(n), T)
    cols, width = log_columns(n, p=n_params(robot))
    log, nrows, wall = run_log(core, s, tk, cols, width)
    if nrows == 0:
        raise RdmInputError("q0", fault_text(ffi, s) or "no controller instant ran", SOURCE)
    qr, q, tl = log["q_ref"], log["q"], log["t"]
    motion = np.ptp(q_ref, axis=0)
    j = 0 if motion[0] >= LAG_MIN_MOTION else int(np.argmax(motion))
    lags = np.array([lag(tl, np.interp(tl, t - t[0], qd_ref[:, i]), log["qd"][:, i]) if nrows > 8 else math.nan
                     for i in range(n)])
    return Tracked(tl + t[0], q, log["qd"], log["qm"], qr, log["tau"], float(lags[j]), j + 1, lags,
                   np.degrees(qr[-1] - q[-1]), g, fault_text(ffi, s), wall)

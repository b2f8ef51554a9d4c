"""What the Chapter 6 experiments measure (THESIS-SPEC D.2-D.7, F: H6-1..H6-7), for summary.json and the
measures plot; a scenario lists them under `measure:` beside the Chapter 4 ones (runtime.scenarios.ch4).

- step (H6-1, Fig. 6.3): the last segment's step response on the position axis with the largest error
  at its start: e = x - x^d against the ideal m e'' + b e' + k e = 0 (6.3.1, f_e = 0) from the measured
  e(0), e'(0), closed form; e at STEP_TIMES_S (D.2's instants), the largest |e - e_ideal|, the times to
  10 % and 2 % of e(0); and D.2's reference (the ideal from rest, e'(0) = 0).
- force_response (H6-2..H6-4, Figs 6.5, 6.6, 6.8): the first force-controlled segment that touches the
  surface: first contact, the response time (Q-44, chosen: from first contact until |F - F^d| stays
  within RESPONSE_BAND of |F^d| to the segment's end), overshoot, the static error and the spread over
  its last STATIC_S; the same response time of the ideal loop (6.3.3: m x'' + b x' + k_e x = F^d from
  first contact at the measured approach speed) for the scenario's k_e and for the thesis' design
  value K_E_DESIGN (its 2.53 s prediction); the next segment's (sliding) mean, spread and largest
  error; the spread of the measured (filtered) force, the noise the controller sees.
- plate (H6-5, Fig. 6.10): the moment the tool exerts about its point (true, axes of {C}): its largest
  norm, the times from that peak until it stays below PLATE_TORQUE_BANDS of the peak, its mean over the
  last TAIL_S; the force along the force axis there; the angle between the tool's x axis (the plate
  normal) and the surface normal at the start and at the end.
- strawman1 (H6-6, Figs 6.14-6.16): the normal force's mean and spread over STRAWMAN1_WINDOW_S (the
  thesis' 15-80 s), the static error over the last STATIC_S of segment 2 (no x-y motion), and per
  sliding segment the largest |x - x^d|, |y - y^d| and the mean friction |F_x|, |F_y| while sliding.
- holes (H6-7, Figs 6.20, 6.21): per insertion, summary.json's `holes: [{name, success,
  seating_force_n, lateral_correction_m, peak_force_n, peak_torque_nm, ...}]` (`holes` below).
"""
from __future__ import annotations

import cmath

import numpy as np

from rdm.errors import RdmInputError

from ..layout import SEG

MEASURES = ("step", "force_response", "plate", "strawman1", "holes")
STEP_TIMES_S = (0.5, 1.0, 1.24, 1.86, 3.0)     # D.2: 69.5, 23.2, 13, 2.6, 0.1 mm of 130 mm
RESPONSE_BAND = 0.02      # the response time's band, fraction of |F^d| (Q-44: the thesis gives none)
CONTACT_FRACTION = 0.01   # first contact: the force reaches 1 % of |F^d| in its direction
STATIC_S = 5.0            # s: the static error and spread over a segment's last 5 s
SETTLE_S = 0.5            # s: a segment's start transient skipped by the sliding statistics
TAIL_S = 1.0
K_E_DESIGN = 1e4          # N/m: the thesis' conservative contact stiffness (6.3.14, D.3)
PLATE_TORQUE_BANDS = (0.5, 0.25)   # the torque's decay: below half, a quarter of its peak for good
STRAWMAN1_WINDOW_S = (15.0, 80.0)
SLIDING_SPEED = 5e-3      # m/s: the friction statistics while the tool slides faster
IDEAL_SPAN_S = 60.0       # s: the ideal force response's horizon (1 ms grid)


def second_order(m, b, k, e0, v0, t):
    """e(t) of m e'' + b e' + k e = 0 with e(0) = e0, e'(0) = v0 (closed form by the characteristic
    roots; the critically damped form when they coincide)."""
    t = np.asarray(t, float)
    disc = cmath.sqrt(b * b - 4.0 * m * k)
    r1, r2 = (-b + disc) / (2.0 * m), (-b - disc) / (2.0 * m)
    if abs(r1 - r2) < 1e-9 * max(1.0, abs(r1)):
        r = r1.real
        return (e0 + (v0 - r * e0) * t) * np.exp(r * t)
    e = ((v0 - r2 * e0) * np.exp(r1 * t) - (v0 - r1 * e0) * np.exp(r2 * t)) / (r1 - r2)
    return np.real(e)


def settle_time(t, err, band):
    """The first time after which |err| <= band to the end (None if it never settles; t[0] if at once)."""
    out = np.nonzero(np.abs(err) > band)[0]
    if not len(out):
        return float(t[0])
    return float(t[out[-1] + 1]) if out[-1] + 1 < len(t) else None


def _mask(res, k, skip=0.0):
    t, row = res.t, res.plan.table[k]
    last = k == len(res.plan.table) - 1
    return (t >= row[SEG.T0] + skip) & ((t <= row[SEG.T1]) if last else (t < row[SEG.T1]))


def step(robot, res) -> tuple[dict, dict]:
    t, L, table = res.t, res.log, res.plan.table
    k = len(table) - 1
    row = table[k]
    m = _mask(res, k)
    i0 = int(np.nonzero(m)[0][0])
    e = L["P"] - L["Pd"]
    axes = [a for a in range(3) if row[SEG.S + a] > 0.5]
    if not axes:
        raise RdmInputError("measure", "step needs a last segment with a position-controlled axis", res.config.source)
    a = max(axes, key=lambda a: abs(e[i0, a]))
    M, B, K = row[SEG.M + a], row[SEG.B + a], row[SEG.K + a]
    ts, es = t[m] - t[i0], e[m, a]
    v0 = float((es[1] - es[0]) / (ts[1] - ts[0]))
    ideal = second_order(M, B, K, es[0], v0, ts)
    rest = second_order(M, B, K, es[0], 0.0, ts)
    at = lambda y, tt: float(np.interp(tt, ts, y))
    fields = {"step_axis": "xyz"[a], "step_start_s": float(t[i0]), "step_initial_error_m": float(es[0]),
              "step_initial_rate_m_s": v0, "step_impedance": {"m": M, "b": B, "k": K},
              "step_errors_m": {f"{tt:g}": at(es, tt) for tt in STEP_TIMES_S},
              "step_ideal_errors_m": {f"{tt:g}": at(ideal, tt) for tt in STEP_TIMES_S},
              "step_ideal_from_rest_errors_m": {f"{tt:g}": at(rest, tt) for tt in STEP_TIMES_S},
              "step_max_deviation_from_ideal_m": float(np.max(np.abs(es - ideal))),
              "step_time_to_10pct_s": settle_time(ts, es, 0.1 * abs(es[0])),
              "step_time_to_2pct_s": settle_time(ts, es, 0.02 * abs(es[0])),
              "step_ideal_time_to_10pct_s": settle_time(ts, ideal, 0.1 * abs(es[0])),
              "step_ideal_time_to_2pct_s": settle_time(ts, ideal, 0.02 * abs(es[0]))}
    full = np.full(len(t), np.nan)
    full[m] = ideal
    c = "xyz"[a]
    return fields, {f"e_{c} = {c} - {c}^d [m]: measured, ideal (--)": np.column_stack([e[:, a], full]),
                    f"e_{c} - ideal [m]": e[:, a] - full}


def _force_segments(res):
    """(segment index, force axis) of the force-controlled segments (translational axes)."""
    return [(k, seg.force_axes[0]) for k, seg in enumerate(res.config.task.segments)
            if seg.force_axes and seg.force_axes[0] < 3]


def _contact_stiffness(res) -> float:
    sf = res.config.surface
    n = 1 if sf.points is None else len(sf.points)
    return sf.stiffness * n


def force_response(robot, res) -> tuple[dict, dict]:
    t, L, cfg = res.t, res.log, res.config
    if cfg.surface is None:
        raise RdmInputError("measure", "force_response needs environment.surface", cfg.source)
    for k, a in _force_segments(res):
        Fd = cfg.task.segments[k].F[a]
        m = _mask(res, k)
        f = L["F"][m, a]
        touch = np.nonzero(f * np.sign(Fd) >= CONTACT_FRACTION * abs(Fd))[0]
        if len(touch):
            break
    else:
        raise RdmInputError("measure", "force_response: no force-controlled segment touches the surface", cfg.source)
    row = res.plan.table[k]
    M, B = row[SEG.M + a], row[SEG.B + a]
    ts = t[m]
    i0 = touch[0]
    tc = float(ts[i0])
    settle = settle_time(ts[i0:], f[i0:] - Fd, RESPONSE_BAND * abs(Fd))
    # the approach speed at contact: the tool's rate along the axis just before it
    P = L["P"][m, a]
    v0 = float((P[i0] - P[max(i0 - 2, 0)]) / (ts[i0] - ts[max(i0 - 2, 0)])) if i0 > 0 else 0.0
    tt = np.linspace(0.0, IDEAL_SPAN_S, int(IDEAL_SPAN_S * 1000) + 1)

    def ideal_time(ke):
        # the penetration u (F = k_e u) from contact: M u'' + B u' + k_e u = |F^d|, u(0) = 0, u'(0) = the
        # approach speed; the force error k_e (u - |F^d| / k_e)
        y = second_order(M, B, ke, -abs(Fd) / ke, abs(v0), tt)
        return settle_time(tt, ke * y, RESPONSE_BAND * abs(Fd))

    late = m & (t >= row[SEG.T1] - STATIC_S)
    fields = {"force_segment": k + 1, "force_axis": "xyz"[a], "desired_force_n": Fd, "force_impedance": {"m": M, "b": B},
              "contact_stiffness_n_m": _contact_stiffness(res),
              "first_contact_s": tc, "approach_speed_m_s": abs(v0),
              "response_time_s": settle - tc if settle is not None else None,
              "overshoot_n": float(max(0.0, np.max((f[i0:] - Fd) * np.sign(Fd)))),
              "expected_response_time_s": ideal_time(_contact_stiffness(res)),
              "expected_response_time_design_ke_s": ideal_time(K_E_DESIGN),
              "static_error_n": float(np.mean(L["F"][late, a]) - Fd),
              "static_std_n": float(np.std(L["F"][late, a])),
              "measured_force_std_n": float(np.std(L["Fm"][late, a]))}
    ms = _mask(res, k + 1, SETTLE_S) if k + 1 < len(res.plan.table) else np.zeros(len(t), bool)
    if ms.any():
        fs = L["F"][ms, a]
        Fd2 = cfg.task.segments[k + 1].F[a]
        fields.update({"sliding_mean_force_n": float(fs.mean()), "sliding_std_force_n": float(fs.std()),
                       "sliding_max_force_error_n": float(np.max(np.abs(fs - Fd2))),
                       "sliding_measured_force_std_n": float(np.std(L["Fm"][ms, a]))})
    c = "xyz"[a]
    return fields, {f"F_{c} [N]: true, measured (--)": np.column_stack([L["F"][:, a], L["Fm"][:, a]]),
                    f"F_{c} - F^d [N] (true)": L["F"][:, a] - _desired(res, a)}


def _desired(res, a):
    """The desired force along axis a over the run (NaN where a is not force-controlled)."""
    fd = np.full(len(res.t), np.nan)
    for k, seg in enumerate(res.config.task.segments):
        if a in seg.force_axes:
            fd[_mask(res, k)] = seg.F[a]
    return fd


def plate(robot, res) -> tuple[dict, dict]:
    t, L, cfg, C = res.t, res.log, res.config, res.cframe
    if cfg.surface is None:
        raise RdmInputError("measure", "plate needs environment.surface", cfg.source)
    n = cfg.surface.normal if cfg.surface_frame == "base" else C.to_base(cfg.surface.normal)
    tn = np.linalg.norm(L["N"], axis=1)
    ip = int(np.argmax(tn))
    after = t >= t[ip]
    fz = [(k, a) for k, a in _force_segments(res)]
    k, a = fz[-1] if fz else (len(res.plan.table) - 1, 2)
    # the plate normal (tool x) against the surface normal: pressing, x points into the surface (-n)
    xs = np.array([robot.forward_kinematics(q)[1][:, 0] for q in (L["q"][ip], L["q"][-1])])
    ang = np.degrees(np.arccos(np.clip(-xs @ n, -1.0, 1.0)))
    fields = {"peak_torque_nm": float(tn[ip]), "peak_torque_s": float(t[ip]),
              **{f"torque_below_{int(100 * f)}pct_after_s": _after(settle_time(t[after], tn[after], f * tn[ip]), t[ip])
                 for f in PLATE_TORQUE_BANDS},
              "torque_final_nm": float(np.mean(tn[t >= t[-1] - TAIL_S])),
              "force_final_n": float(np.mean(L["F"][t >= t[-1] - TAIL_S, a])),
              "desired_force_n": cfg.task.segments[k].F[a],
              "misalignment_at_peak_deg": float(ang[0]), "misalignment_final_deg": float(ang[1])}
    return fields, {"|N| true [N m]": tn, **{f"N_{c} [N m]": L["N"][:, i] for i, c in enumerate("xyz")},
                    f"F_{'xyz'[a]} [N]": L["F"][:, a]}


def _after(t1, t0):
    return t1 - float(t0) if t1 is not None else None


def strawman1(robot, res) -> tuple[dict, dict]:
    t, L, cfg = res.t, res.log, res.config
    segs = _force_segments(res)
    if not segs:
        raise RdmInputError("measure", "strawman1 needs force-controlled segments", cfg.source)
    k0, a = segs[0]
    Fd = cfg.task.segments[k0].F[a]
    w = (t >= STRAWMAN1_WINDOW_S[0]) & (t <= STRAWMAN1_WINDOW_S[1])
    static = _mask(res, k0) & (t >= res.plan.table[k0][SEG.T1] - STATIC_S)
    V = np.gradient(L["P"], t, axis=0)
    sliding = []
    for k, _ in segs[1:]:
        m = _mask(res, k, SETTLE_S)
        if not m.any():                   # after the end of a run that stopped early
            continue
        e = np.abs(L["P"][m] - L["Pd"][m])
        moving = m & (np.linalg.norm(V[:, :2], axis=1) > SLIDING_SPEED)
        sliding.append({"segment": k + 1, "max_x_error_m": float(e[:, 0].max()), "max_y_error_m": float(e[:, 1].max()),
                        "friction_x_n": float(np.mean(np.abs(L["F"][moving, 0]))) if moving.any() else None,
                        "friction_y_n": float(np.mean(np.abs(L["F"][moving, 1]))) if moving.any() else None})
    fields = {"window_s": list(STRAWMAN1_WINDOW_S), "desired_force_n": Fd,
              "window_mean_force_n": float(np.mean(L["F"][w, a])), "window_std_force_n": float(np.std(L["F"][w, a])),
              "static_error_n": float(abs(np.mean(L["F"][static, a]) - Fd)),
              "max_x_error_m": max(s["max_x_error_m"] for s in sliding) if sliding else None,
              "max_y_error_m": max(s["max_y_error_m"] for s in sliding) if sliding else None,
              "sliding": sliding}
    return fields, {f"F_{'xyz'[a]} [N]": L["F"][:, a], "x - x^d [m]": L["P"][:, 0] - L["Pd"][:, 0],
                    "y - y^d [m]": L["P"][:, 1] - L["Pd"][:, 1]}


def measure_one(name, robot, res) -> tuple[dict, dict]:
    """(summary fields, series) of one Chapter 6 measure."""
    return globals()[name](robot, res)


SEATED_M = 1e-3           # m: the peg is seated when its flange is within 1 mm of the block's top


def _insertions(res):
    """(insertion segment, removal segment or None) pairs: a segment with every axis force/torque-
    controlled and F_z < 0 (pressing into the block), the next one with F_z > 0 (Table 6-5, 3/4, 7/8)."""
    segs = res.config.task.segments
    out = []
    for k, seg in enumerate(segs):
        if len(seg.force_axes) == 6 and seg.F[2] < 0:
            nxt = k + 1 if k + 1 < len(segs) and 2 in segs[k + 1].force_axes and segs[k + 1].F[2] > 0 else None
            out.append((k, nxt))
    return out


def holes(robot, res) -> tuple[dict, dict]:
    """H6-7 (Figs 6.20, 6.21): per insertion (the hole nearest the peg's tip at its end) success (the flange
    seated within SEATED_M of the block's top at the insertion's end and the tip out of the block at the
    removal's end), the seating force (F_z over the insertion's last STATIC_S), the lateral correction
    (the tip's seated position minus where the task sent it, block axes), the peak force and moment during
    the insertion, when it seated, the moment and lateral force left over its last STATIC_S."""
    t, L, cfg = res.t, res.log, res.config
    ph = cfg.peg_in_hole
    if ph is None:
        raise RdmInputError("measure", "holes needs environment.peg_in_hole", cfg.source)
    tip = (L["P"] - ph.origin) @ ph.R                  # the tip (the tool point) in block axes
    centres = np.array([h["center"] for h in ph.holes], float)
    out = []
    for k, kr in _insertions(res):
        m = _mask(res, k)
        if not m.any():                   # after the end of a run that stopped early
            continue
        i1 = np.nonzero(m)[0][-1]
        j = int(np.argmin(np.linalg.norm(centres - tip[i1, :2], axis=1)))
        seated = tip[:, 2] <= -(ph.peg["length"] - SEATED_M)
        sm = m & seated
        sent = (res.plan.start[k][0] - ph.origin) @ ph.R     # the desired position the insertion began from
        late = m & (t >= res.plan.table[k][SEG.T1] - STATIC_S)
        mr = _mask(res, kr) if kr is not None else np.zeros(len(t), bool)
        removed = bool(mr.any() and tip[np.nonzero(mr)[0][-1], 2] > 0.0)
        out.append({"name": ph.holes[j]["name"], "success": bool(seated[i1]) and removed,
                    "seated": bool(seated[i1]), "removed": removed,
                    "seated_s": float(t[np.nonzero(sm)[0][0]]) if sm.any() else None,
                    "seating_force_n": float(np.mean(L["F"][late, 2])),
                    "lateral_correction_m": float(np.linalg.norm(tip[i1, :2] - sent[:2])),
                    "lateral_correction_xy_m": (tip[i1, :2] - sent[:2]).tolist(),
                    "offset_from_axis_m": float(np.linalg.norm(tip[i1, :2] - centres[j])),
                    "peak_force_n": float(np.max(np.linalg.norm(L["F"][m], axis=1))),
                    "peak_torque_nm": float(np.max(np.linalg.norm(L["N"][m], axis=1))),
                    "final_torque_nm": float(np.mean(np.linalg.norm(L["N"][late], axis=1))),
                    "final_lateral_force_n": float(np.mean(np.linalg.norm(L["F"][late, :2], axis=1)))})
    return {"holes": out}, {"tip depth below the top [m]": -tip[:, 2], "tip x, y (block) [m]": tip[:, :2],
                            "|F| [N]": np.linalg.norm(L["F"], axis=1), "|N| [N m]": np.linalg.norm(L["N"], axis=1)}

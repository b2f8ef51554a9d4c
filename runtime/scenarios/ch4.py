"""What the Chapter 4 / 5 experiments measure (THESIS-SPEC C.6, E.2, issue 10), for summary.json and
the measures plot: an AHIC scenario file lists them under `measure:` (runtime.scenarios reads the key;
the rest of the file is runtime/config.py's format).

    measure: [joints, errors, compatibility, null_space, contact2, adaptive, ldpd]
                                       # and the Chapter 6 ones (runtime.scenarios.ch6: step,
                                       # force_response, plate, strawman1)

- joints: each joint's minimum and maximum [deg] over the run (S4-1: min q3).
- errors: the main task's position error along the impedance-controlled axes of {C} and the force
  error along the force-controlled one (true force), max |.| and RMS after SETTLE_S and mean |.| over
  the last TAIL_S, per segment (first and last: adaptive-7dof).
- compatibility: the force transfer ratio along u = the surface normal, alpha^2 = 1 / (u^T J J^T u)
  (2.4.15-2.4.16, J the tool's linear Jacobian, base axes; THESIS-SPEC B.6) and the joint-torque norm
  |tau| over time, alpha^2 at the start, both at SETTLE_S (force built) and at the end (S4-4).
- null_space: |N_e^T qd|, N_e the unit null vector(s) of the active main-task rows (position rows
  with W_p > 0, orientation rows with W_o > 0), over time and its mean over the last TAIL_S (S4-6).
- contact2: the second contact's force along its surface normal (pressing negative, as the task's
  force_n), mean over the last TAIL_S, and the largest approach speed of the point along the normal
  before first contact, beside the bound |F^d| / b^d of (4.2.24-4.2.26) (S4-5).
- adaptive: |s| and |a_hat - theta_plant| over time (theta_plant: the plant's base parameters,
  robot.base_parameters.of), first and final values and the largest, and each estimate's error over
  time (Figure 4.18d) (S4-7, S4-8, adaptive-7dof).
- ldpd: the joint tracking error q_d - q: max |.| per joint, its RMS and the final error of joint 2
  (THESIS-SPEC E.2, Figures 5.17-5.19).
"""
from __future__ import annotations

import numpy as np

from rdm.errors import RdmInputError

from ..layout import SEG
from . import ch6

MEASURES = ("joints", "errors", "compatibility", "null_space", "contact2", "adaptive", "ldpd") + ch6.MEASURES
SETTLE_S = 0.5            # s: the force is built and the transients of a segment start are over
TAIL_S = 0.5              # s: "final" values are means over the last TAIL_S of the run / segment


def parse_measures(doc) -> tuple:
    """The `measure:` list of a scenario document (checked), () without it."""
    raw = doc.data.get("measure")
    if raw is None:
        return ()
    if not isinstance(raw, list) or any(m not in MEASURES for m in raw):
        doc.fail(("measure",), f"expected a list of: {', '.join(MEASURES)}")
    return tuple(raw)


def _tail(t, y, span=TAIL_S):
    m = t >= t[-1] - span
    return float(np.mean(y[m])) if m.any() else None


def _main_rows(robot, cfg, q):
    """The active main-task rows of the tool Jacobian at q (base axes)."""
    J = robot.jacobian(q)
    w = np.concatenate([cfg.controller["wp"], cfg.controller["wo"]])
    return J[w > 0]


def joints(robot, res) -> tuple[dict, dict]:
    q = np.degrees(res.log["q"])
    fields = {"q_min_deg": q.min(axis=0).tolist(), "q_max_deg": q.max(axis=0).tolist()}
    return fields, {f"q{i + 1} [deg]": q[:, i] for i in range(q.shape[1])}


def errors(robot, res) -> tuple[dict, dict]:
    t, L, C = res.t, res.log, res.cframe
    P, Pd, F = L["P"], L["Pd"], L["F"]
    segs = []
    ep_all, ef_all = np.zeros(len(t)), np.zeros(len(t))
    for k, (row, seg) in enumerate(zip(res.plan.table, res.config.task.segments)):
        t0, t1 = row[SEG.T0], row[SEG.T1]
        last = k == len(res.plan.table) - 1
        m = (t >= t0) & ((t <= t1) if last else (t < t1))
        pos = [a for a in range(3) if seg.pos_flag and row[SEG.S + a] > 0.5 and res.config.controller["wp"][a] > 0]
        frc = [a for a in seg.force_axes if a < 3]
        ep = np.linalg.norm((P - Pd)[:, pos], axis=1) if pos else np.zeros(len(t))
        ef = np.abs(F[:, frc[0]] - seg.F[frc[0]]) if frc else np.zeros(len(t))
        ep_all[m], ef_all[m] = ep[m], ef[m]
        late = m & (t >= t0 + SETTLE_S)
        d = {"segment": k + 1, "max_position_error_m": float(ep[late].max()) if late.any() and pos else None,
             "rms_position_error_m": float(np.sqrt(np.mean(ep[late] ** 2))) if late.any() and pos else None,
             "final_position_error_m": _tail(t[m], ep[m]) if m.any() and pos else None,
             "max_force_error_n": float(ef[late].max()) if late.any() and frc else None,
             "rms_force_error_n": float(np.sqrt(np.mean(ef[late] ** 2))) if late.any() and frc else None,
             "final_force_error_n": _tail(t[m], ef[m]) if m.any() and frc else None}
        segs.append(d)
    return {"segment_errors": segs}, {"position error [m]": ep_all, "force error [N]": ef_all}


def compatibility(robot, res) -> tuple[dict, dict]:
    cfg, t = res.config, res.t
    if cfg.surface is None:
        raise RdmInputError("measure", "compatibility needs environment.surface (u = its normal)", cfg.source)
    u = cfg.surface.normal if cfg.surface_frame == "base" else res.cframe.to_base(cfg.surface.normal)
    u = u / np.linalg.norm(u)
    a2 = np.array([1.0 / float(np.sum((robot.jacobian(q)[:3].T @ u) ** 2)) for q in res.log["q"]])
    tau = np.linalg.norm(res.log["tau"], axis=1)
    i0 = int(np.searchsorted(t, SETTLE_S))
    fields = {"alpha2_initial": float(a2[0]), "alpha2_at_settle": float(a2[i0]), "alpha2_final": float(a2[-1]), "alpha2_max": float(a2.max()),
              "torque_norm_at_settle_nm": float(tau[i0]), "torque_norm_final_nm": _tail(t, tau)}
    return fields, {"alpha^2 along the normal [rad^2/m^2]": a2, "|tau| [N m]": tau}


def null_space(robot, res) -> tuple[dict, dict]:
    rate = np.zeros(len(res.t))
    for k, (q, qd) in enumerate(zip(res.log["q"], res.log["qd"])):
        _, sv, Vt = np.linalg.svd(_main_rows(robot, res.config, q))
        rank = int(np.sum(sv > 1e-9 * sv[0]))
        rate[k] = np.linalg.norm(Vt[rank:] @ qd)
    return ({"null_space_rate_final": _tail(res.t, rate), "null_space_rate_max": float(rate.max())},
            {"|N_e^T qd| [rad/s]": rate})


def contact2(robot, res) -> tuple[dict, dict]:
    cfg, t = res.config, res.t
    c2 = cfg.contact2
    if c2 is None:
        raise RdmInputError("measure", "contact2 needs environment.contact2", cfg.source)
    n = np.asarray(c2.surface.normal, float)
    n = n / np.linalg.norm(n)
    f = res.log["F2"] @ n
    z = np.array([robot.point_kinematics(q, qd, c2.body, c2.point)[0:2] for q, qd in
                  zip(res.log["q"], res.log["qd"])])
    gap = (z[:, 0] - np.asarray(c2.surface.point, float)) @ n
    zdot = z[:, 1] @ n
    touching = np.nonzero(gap <= 0)[0]
    before = slice(0, touching[0] if len(touching) else len(t))
    fields = {"contact2_force_final_n": _tail(t, f),
              "contact2_first_contact_s": float(t[touching[0]]) if len(touching) else None,
              "contact2_max_approach_speed_m_s": float(np.max(np.abs(zdot[before]))) if len(zdot[before]) else None}
    if c2.task is not None:
        fields["contact2_speed_bound_m_s"] = abs(c2.task["force"]) / c2.task["b"]
    return fields, {"contact-2 force along n [N]": f, "contact-2 gap [m]": gap}


def adaptive(robot, res) -> tuple[dict, dict]:
    t, L = res.t, res.log
    s = np.linalg.norm(L["s"], axis=1)
    fields = {"s_norm_initial": float(s[0]), "s_norm_final": _tail(t, s), "s_norm_max": float(s.max())}
    series = {"|s| [rad/s]": s}
    a_hat = L.get("a_hat")
    if a_hat is not None and a_hat.shape[1]:
        truth = robot.base_parameters.of((res.plant or robot).model)
        err = np.linalg.norm(a_hat - truth, axis=1)
        fields.update({"parameter_error_initial": float(err[0]), "parameter_error_final": float(err[-1]),
                       "parameter_error_max": float(err.max()), "a_hat_final": a_hat[-1].tolist()})
        series["|a_hat - theta_plant|"] = err
        series["a_hat_k - theta_plant,k (each base parameter)"] = a_hat - truth
    return fields, series


def ldpd(robot, res) -> tuple[dict, dict]:
    e = res.log["q_d"] - res.log["q"]
    fields = {"joint_error_max_deg": np.degrees(np.abs(e).max(axis=0)).tolist(),
              "joint_error_rms_deg": np.degrees(np.sqrt(np.mean(e ** 2, axis=0))).tolist(),
              "joint2_error_final_deg": float(np.degrees(e[-1, 1])) if e.shape[1] > 1 else None}
    return fields, {f"q{i + 1}_d - q{i + 1} [deg]": np.degrees(e[:, i]) for i in range(e.shape[1])}


def measure(names, robot, res) -> tuple[dict, dict]:
    """(summary fields, {panel label: series over res.t}) of the measures `names` for one run."""
    fields, series = {}, {}
    for name in names:
        if name in ch6.MEASURES:
            f, s = ch6.measure_one(name, robot, res)
        else:
            f, s = globals()[name](robot, res)
        fields.update(f)
        series.update(s)
    return fields, series

"""The controller step (rt_ctrl_step), checked on its own outputs against the laws it must satisfy:
the struct holds the numbers of the scenario, task and robot files (read here, not through the
runtime's parser); with the RR's regularisation negligible the commanded joint acceleration makes the
task-space error obey e'' + Kv e' + Kp e = 0 (ERC, Table 5-2) and the target trajectory the impedance
law (5.2.2, 5.2.3), or the measured motion that law for the original AHIC (Figure 5.1); the torque is
M qdd + C qd + G + J^T F from the generated mass matrix and bias forces (not the inverse dynamics the
C calls), plus Fc sgn(qd) + Fv qd with friction compensation; JLA; the measured-period guard; a
warning-free C99 build."""
from __future__ import annotations

import copy
import math
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
import yaml
from numpy.polynomial import polynomial as poly

from runtime import core, ideal, task
from runtime.layout import SEG
from runtime.loop import FRICTION_COMPENSATION_DEAD_BAND, Simulation
from runtime.scenarios import load

ROOT = Path(__file__).resolve().parent.parent
SCENARIOS = ROOT / "runtime" / "scenarios"


def _step(sim, t, dt, qm, qdm, wt):
    tau = np.zeros(sim.n)
    p = lambda a: sim.ptr(np.ascontiguousarray(a, float))  # noqa: E731
    rc = sim.core.lib.rt_ctrl_step(sim.s, t, dt, p(qm), p(qdm), p(wt), sim.ptr(tau))
    return rc, tau


def _yaml(path):
    return yaml.safe_load(Path(path).read_text())


def test_struct_holds_the_numbers_of_the_scenario_task_and_robot_files(red):
    doc, rob = _yaml(SCENARIOS / "table5-3.yaml"), _yaml(ROOT / "robots" / "rediestro.yaml")
    rows = [l.split() for l in (SCENARIOS / "table5-3.pptf").read_text().splitlines()
            if l.strip() and not l.startswith("#") and l.split()[0] != "-1"]
    deg = math.pi / 180
    for cfg in load("table5-3", red).runs:
        sim = Simulation(red, cfg)
        s = sim.s
        ctrl = {**doc["controller"], **doc["variants"][cfg.name]["controller"]}
        assert s.mode == {"modified": 1, "original": 0}[ctrl["mode"]]
        assert list(s.kp) == [ctrl["kp"]] * 6 and list(s.kv) == [ctrl["kv"]] * 6
        assert s.lam == ctrl["lambda"] and list(s.wv) == ctrl["wv"]
        assert s.friccomp == int(ctrl["friction_compensation"])
        assert s.h_max == 1 / doc["plant"]["rate_hz"] and s.friction == s.actuators == s.encoders == 1
        assert s.surface == 1 and s.s_k == doc["environment"]["surface"]["stiffness"]
        np.testing.assert_allclose(list(s.s_n), [0, 0, 1], atol=1e-15)     # -z_C, {C} turned 180 deg about x
        fc = float(doc["sensor"]["filter"])
        assert s.fs_alpha[s.fs_stage - 1] == pytest.approx(1 - math.exp(-2 * math.pi * fc / 8000), rel=1e-15)
        for i, link in enumerate(rob["links"]):
            m, lim = link["motor"], link["limits"]
            assert (s.f_coul[i], s.f_brk[i], s.f_visc[i]) == (m["coulomb"], m["stiction"], m["viscous"])
            assert (s.fc_coul[i], s.fc_visc[i]) == (m["coulomb"], m["viscous"])
            assert s.kt[i] == m["torque_constant"]
            assert s.cpr[i] == pytest.approx(m["encoder_ppr"] * m["quadrature"] * m["gear_ratio"] / (2 * math.pi))
            assert (s.q_lo[i], s.q_hi[i]) == pytest.approx((lim["lower"] * deg, lim["upper"] * deg))
            assert (s.jl_lo[i], s.jl_hi[i]) == pytest.approx(((lim["lower"] + 5) * deg, (lim["upper"] - 5) * deg))
        assert sim.table.shape[0] == len(rows)
        for row, toks in zip(sim.table, rows):
            assert row[SEG.T1] == float(toks[1]) and "".join(str(int(v)) for v in row[SEG.S:SEG.S + 6]) == toks[10]
            for o, first in ((SEG.M, 11), (SEG.B, 17)):
                assert list(row[o:o + 6]) == [float(v) for v in toks[first:first + 6]]
            for a in range(6):
                if toks[10][a] == "0":
                    assert row[SEG.F + a] == float(toks[29 + a])


HYBRID = """\
1 1 1 0.01 y 0.02 1 y 5 y   101010 2 3 4 0.5 0.6 0.7  20 30 40 5 6 7  100 y 300 y 20 y   y 5 y -1 y 0.5
2 2 0 y y y       1 y y 20  yyy011 y y y 0.5 0.6 0.7  y y y 5 6 7     y y y y 20 30       y y y -0.2 y y
3 3 1 0 0 0       0 y y y   000yyy 2 3 4 y y y        20 30 40 y y y  y y y y y y         1 -2 3 y y y
-1
"""


def _vect(R):
    return 0.5 * np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])


def _skew(v):
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def _desired(table, t):
    """(segment, [P, K], [Pd, Kd], [Pdd, Kdd]) of the table's quintics at t, evaluated by numpy."""
    k = min(int(np.searchsorted(table[:, SEG.T1], t, "right")), len(table) - 1)
    row = table[k]
    T = row[SEG.T1] - row[SEG.T0]
    tau = min(max(t - row[SEG.T0], 0.0), T)
    moving = float(t - row[SEG.T0] < T)
    c = [row[SEG.C + 6 * a:SEG.C + 6 * a + 6] for a in range(6)]
    x, v, acc = (np.array([poly.polyval(tau, poly.polyder(ci, m)) for ci in c]) * (moving if m else 1.0)
                 for m in range(3))
    return k, x, v, acc


@pytest.mark.parametrize("variant", ["original", "modified", "hybrid"])
def test_control_step_obeys_the_erc_and_impedance_laws_and_inverse_dynamics(red, variant):
    """Replay measured states of a table5-3 run with jittered periods and measured wrenches through
    rt_ctrl_step, Wv = 1e-6 and lambda = 0 (the RR then meets the task: J qdd + Jdot qd = Xdd^r), JLA off;
    check each output against the laws above with the generated kinematics and dynamics."""
    sc = load("table5-3", red)
    cfg = copy.deepcopy(next(c for c in sc.runs if c.name == (variant if variant != "hybrid" else "modified")))
    cfg.duration = 4.0
    res = Simulation(red, cfg).run()
    if variant == "hybrid":                 # torque-controlled axes, disabled position/orientation subtasks
        cfg.task = task.parse_pptf(HYBRID)
    cfg.controller.update(wv=[1e-6] * 7, friction_compensation=False)
    cfg.controller["lambda"] = 0.0
    cfg.controller["jla"]["enabled"] = False
    sim = Simulation(red, cfg)
    s, C, table, segs = sim.s, sim.C, sim.table, cfg.task.segments
    kp, kv = cfg.controller["kp"][0], cfg.controller["kv"][0]
    rng = np.random.default_rng(7)
    t, checked = 0.0, {"erc": 0, "impedance": 0}
    for k in range(0, len(res.t), 3):
        dt = 0.0 if k == 0 else rng.uniform(0.002, 0.008)
        t += dt
        qm, qdm = res.log["qm"][k], res.log["qdm"][k]
        wt = np.concatenate([rng.normal(0, 20, 3), rng.normal(0, 1, 3)])
        rc, tau = _step(sim, t, dt, qm, qdm, wt)
        assert rc == 0
        qdd = np.array(list(s.c_qdd))
        p, R, J, a = red.pose_jacobian_jdot(qm, qdm)
        fb = np.concatenate([R @ wt[:3], R @ wt[3:]])
        np.testing.assert_allclose(tau, red.mass_matrix(qm) @ qdd + red.bias_forces(qm, qdm, fb),
                                   rtol=1e-10, atol=1e-9)
        X, V, Rct = C.R.T @ (p - C.p), C.R.T @ (J[:3] @ qdm), C.R.T @ R
        w = C.R.T @ (J[3:] @ qdm)
        acc, wdot = C.R.T @ (J[:3] @ qdd + a[:3]), C.R.T @ (J[3:] @ qdd + a[3:])
        seg, xd, vd, ad = _desired(table, t)
        sg = segs[seg]
        Rd = ideal.expm(_skew(xd[3:]))
        wd, wdd = red.angle_axis_rates(xd[3:], vd[3:], ad[3:])
        S, M, B, K, F = (np.array(v, float) for v in (sg.S, sg.M, sg.B, sg.K, sg.F))
        Fe, Ne = C.R.T @ fb[:3], C.R.T @ fb[3:]
        Pt, Vt, At = (np.array(list(v)) for v in (s.Pt, s.Vt, s.At))
        Rt, Wt, Wdt = np.array(list(s.Rt)).reshape(3, 3), np.array(list(s.Wt)), np.array(list(s.Wdt))
        if variant == "original":           # the impedance law at the measured motion
            Pt, Vt, At, Rt, Wt, Wdt = X, V, acc, Rct, w, wdot
        else:                               # ERC: e'' + Kv e' + Kp e = 0 with e = X^t - X
            if sg.pos_flag:
                e = (At - acc) + kv * (Vt - V) + kp * (Pt - X)
                assert np.abs(e).max() < 1e-6 * (1 + np.abs(acc).max()), e
            if sg.ori_flag:
                e = (Wdt - wdot) + kv * (Wt - w) + kp * _vect(Rt @ Rct.T)
                assert np.abs(e).max() < 1e-6 * (1 + np.abs(wdot).max()), e
            checked["erc"] += sg.pos_flag or sg.ori_flag
        for o, flag, Xt, Vt_, At_, ex, vdx, adx, f in (
                (slice(0, 3), sg.pos_flag, Pt, Vt, At, Pt - xd[:3], vd[:3], ad[:3], Fe),
                (slice(3, 6), sg.ori_flag, Rt, Wt, Wdt, _vect(Rt @ Rd.T), wd, wdd, Ne)):
            if not flag:
                continue
            law = M[o] * (At_ - S[o] * adx) + B[o] * (Vt_ - S[o] * vdx) + K[o] * S[o] * ex + f - (1 - S[o]) * F[o]
            assert np.abs(law).max() < 1e-6 * (1 + np.abs(f).max() + np.abs(F[o]).max()), law
            checked["impedance"] += 1
    assert checked["impedance"] > 100 and (variant == "original" or checked["erc"] > 50)


def test_friction_compensation_adds_coulomb_and_viscous_friction_of_the_robot_file(red):
    rob = _yaml(ROOT / "robots" / "rediestro.yaml")
    fc = np.array([l["motor"]["coulomb"] for l in rob["links"]])
    fv = np.array([l["motor"]["viscous"] for l in rob["links"]])
    cfg = next(c for c in load("table5-3", red).runs if c.name == "modified")
    q = np.array(cfg.q0)
    qd = np.array([0.3, -0.2, 0.005, -0.004, 0.0, 1.0, -0.02])     # outside and inside the dead band
    out = {}
    for on in (False, True):
        c = copy.deepcopy(cfg)
        c.controller["friction_compensation"] = on
        out[on] = _step(Simulation(red, c), 0.0, 0.0, q, qd, np.zeros(6))[1]
    band = FRICTION_COMPENSATION_DEAD_BAND
    sgn = np.where(np.abs(qd) > band, np.sign(qd), qd / band)       # sgn, linear inside the band (5.2.15)
    np.testing.assert_allclose(out[True] - out[False], fc * sgn + fv * qd, rtol=1e-12, atol=1e-9)


def test_jla_weight_is_the_cosine_buffer(red):
    """(2.4.4): 0 outside the buffers, w0/4 (1 + cos(pi d / buffer)) inside, w0/2 at and past the limit;
    ca_jla_weight (ca.c) is the one weight of the RR's JLA and of the velocity-level JLA."""
    sim = Simulation(red, load("table5-3", red).runs[1])
    ffi, lib = sim.core.ffi, sim.core.lib
    qlim = ffi.new("double *")
    for q, w, lim in ((0.0, 0.0, None), (1.0, 40.0, 1.0), (1.3, 40.0, 1.0), (0.95, 20.0, 1.0),
                      (0.975, 20 * (1 + math.cos(math.pi / 4)), 1.0), (-0.95, 20.0, -1.0), (-2.0, 40.0, -1.0)):
        assert lib.ca_jla_weight(-1.0, 1.0, 0.1, 80.0, q, qlim) == pytest.approx(w, abs=1e-12)
        assert lim is None or qlim[0] == lim


def test_jla_keeps_a_joint_at_its_soft_limit(red):
    """Kinematic run in which the task drives joint 2 upwards: with JLA the joint stops at the soft
    limit; without it, it runs through."""
    sc = load("self-motion", red)
    out = {}
    for enabled in (True, False):
        cfg = copy.deepcopy(sc.runs[2])
        cfg.qd0 = np.zeros(7)
        cfg.controller["jla"]["enabled"] = enabled
        sim = Simulation(red, cfg)
        hi = list(sim.s.jl_hi)
        hi[1] = cfg.q0[1] + math.radians(4)
        sim.s.jl_hi = hi
        res = sim.run()
        out[enabled] = res.log["q"][:, 1].max() - hi[1]
    assert out[False] > math.radians(3)                   # the task alone moves joint 2 past it
    assert out[True] < math.radians(0.5)


def test_measured_period_guard(red):
    """dt <= 0, NaN or absurdly long: the integrators hold or clamp, nothing becomes NaN (E.2.1)."""
    sc = load("table5-3", red)
    cfg = copy.deepcopy(sc.runs[1])
    sim = Simulation(red, cfg)
    q, qd, w = cfg.q0, np.full(7, 0.01), np.zeros(6)
    _step(sim, 0.0, 0.0, q, qd, w)
    _step(sim, 0.005, 0.005, q, qd, w)
    P0, V0 = list(sim.s.Pt), list(sim.s.Vt)
    for dt in (0.0, -0.004, float("nan"), float("-inf")):
        rc, tau = _step(sim, 0.005, dt, q, qd, w)
        assert rc == 0 and np.all(np.isfinite(tau))
        assert list(sim.s.Pt) == P0 and list(sim.s.Vt) == V0
    rc, tau = _step(sim, 0.5, 10.0, q, qd, w)
    assert rc == 0 and np.all(np.isfinite(tau)) and sim.s.c_dt_clamped == 1


def test_rt_c_is_warning_free_c99(red, tmp_path):
    cc = shutil.which("gcc") or shutil.which("cc")
    if cc is None:
        pytest.skip("no C compiler")
    for f in ("rt.c", *core.HEADERS):
        shutil.copyfile(core.CSRC / f, tmp_path / f)
    for f in (f"{red.name}.h",):
        shutil.copyfile(Path(red.directory) / f, tmp_path / f)
    (tmp_path / "rt_cfg.h").write_text(core.cfg_header(red.name, red.dof))
    r = subprocess.run([cc, "-std=c99", "-Wall", "-Wextra", "-pedantic", "-Werror", "-O2", "-c", "rt.c", "-o", "rt.o"],
                       cwd=tmp_path, capture_output=True, text=True)
    assert r.returncode == 0 and not r.stderr.strip(), r.stderr

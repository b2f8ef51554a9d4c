"""The controller step: C (rt_ctrl_step) against the Python composition of the per-algorithm modules,
JLA, the measured-period guard (E.2.1) and the warning-free C99 build."""
from __future__ import annotations

import copy
import math
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from runtime import core, redundancy, task
from runtime.controller import Controller, ControllerParams
from runtime.loop import Simulation
from runtime.scenarios import load

ROOT = Path(__file__).resolve().parent.parent


def _params(sim, cfg):
    c, s = cfg.controller, sim.s
    return ControllerParams(mode=c["mode"], kp=c["kp"], kv=c["kv"], lam=c["lambda"], wp=c["wp"], wo=c["wo"],
                            wv=c["wv"], friction_compensation=c["friction_compensation"],
                            fc_coulomb=list(s.fc_coul), fc_viscous=list(s.fc_visc), fc_vdead=s.fc_vdead,
                            jla=bool(s.jla), jl_lo=list(s.jl_lo), jl_hi=list(s.jl_hi), jl_buffer=s.jl_buf,
                            jl_w0=s.jl_w0, jl_kp=s.jl_kp, jl_kv=s.jl_kv, dt_max=s.dt_max)


def _step(sim, t, dt, qm, qdm, wt):
    ffi, lib = sim.core.ffi, sim.core.lib
    tau = np.zeros(sim.n)
    p = lambda a: ffi.cast("double *", ffi.from_buffer(np.ascontiguousarray(a, float)))  # noqa: E731
    rc = lib.rt_ctrl_step(sim.s, t, dt, p(qm), p(qdm), p(wt), ffi.cast("double *", ffi.from_buffer(tau)))
    return rc, tau


HYBRID = """\
1 1 1 0.01 y 0.02 1 y 5 y   101010 2 3 4 0.5 0.6 0.7  20 30 40 5 6 7  100 y 300 y 20 y   y 5 y -1 y 0.5
2 2 0 y y y       1 y y 20  yyy011 y y y 0.5 0.6 0.7  y y y 5 6 7     y y y y 20 30       y y y -0.2 y y
3 3 1 0 0 0       0 y y y   000yyy 2 3 4 y y y        20 30 40 y y y  y y y y y y         1 -2 3 y y y
-1
"""


@pytest.mark.parametrize("variant", ["original", "modified", "hybrid"])
def test_c_step_equals_python_reference(red, variant):
    """Replay a recorded table5-3 run (shortened) through both implementations, with the JLA buffer
    and friction compensation active, jittered periods and measured wrenches with torques."""
    sc = load("table5-3", red)
    cfg = copy.deepcopy(next(c for c in sc.runs if c.name == (variant if variant != "hybrid" else "modified")))
    cfg.duration = 4.0
    if variant == "hybrid":           # torque-controlled axes, disabled position/orientation subtasks
        cfg.task = task.parse_pptf(HYBRID)
        cfg.duration = 3.0
    cfg.controller["friction_compensation"] = True
    res = Simulation(red, cfg).run()
    sim = Simulation(red, cfg)
    q0 = cfg.q0
    # soft limits just around the start so JLA weights and targets are exercised on several joints
    lo, hi = list(sim.s.jl_lo), list(sim.s.jl_hi)
    hi[1], lo[4], hi[5] = q0[1] + 0.03, q0[4] - 0.05, q0[5] + 0.2
    sim.s.jl_hi, sim.s.jl_lo = hi, lo
    ref = Controller(red, sim.table, sim.C, _params(sim, cfg))
    rng = np.random.default_rng(7)
    L = res.log
    worst, t = 0.0, 0.0
    for k in range(0, len(res.t), 3):
        dt = 0.0 if k == 0 else rng.uniform(0.002, 0.008)
        t += dt
        qm, qdm = L["qm"][k], L["qdm"][k]
        wt = np.concatenate([rng.normal(0, 20, 3), rng.normal(0, 1, 3)])
        rc, tau = _step(sim, t, dt, qm, qdm, wt)
        assert rc == 0
        tref, _ = ref.step(t, dt, qm, qdm, wt)
        worst = max(worst, np.max(np.abs(tau - tref)) / (1.0 + np.max(np.abs(tref))))
    assert worst < 1e-9
    w = np.array([redundancy.jla_weight(q, a, b, sim.s.jl_buf, sim.s.jl_w0)[0] for q, a, b in zip(L["qm"][-1], lo, hi)])
    assert np.count_nonzero(w) >= 2                     # JLA really was active


def test_jla_weight_shape():
    buf, w0 = 0.1, 80.0
    assert redundancy.jla_weight(0.0, -1.0, 1.0, buf, w0) == (0.0, None)
    assert redundancy.jla_weight(1.0, -1.0, 1.0, buf, w0) == (pytest.approx(w0 / 2), 1.0)
    assert redundancy.jla_weight(0.95, -1.0, 1.0, buf, w0)[0] == pytest.approx(w0 / 4)
    assert redundancy.jla_weight(1.3, -1.0, 1.0, buf, w0)[0] == w0 / 2
    assert redundancy.jla_weight(-0.95, -1.0, 1.0, buf, w0) == (pytest.approx(w0 / 4), -1.0)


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
    for f in ("rt.c", "rt_api.h"):
        shutil.copyfile(core.CSRC / f, tmp_path / f)
    for f in (f"{red.name}.h",):
        shutil.copyfile(Path(red.directory) / f, tmp_path / f)
    (tmp_path / "rt_cfg.h").write_text(core.cfg_header(red.name, red.dof))
    r = subprocess.run([cc, "-std=c99", "-Wall", "-Wextra", "-pedantic", "-Werror", "-O2", "-c", "rt.c", "-o", "rt.o"],
                       cwd=tmp_path, capture_output=True, text=True)
    assert r.returncode == 0 and not r.stderr.strip(), r.stderr

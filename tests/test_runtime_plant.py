"""The simulator, rt.c's plant, checked by physical laws and other methods: free motion conserves
energy (potential from the generated gravity integrated along a path) and friction dissipates it; the
Stribeck curve and Karnopp stick-slip of several joints (Table B-5, numbers from the robot file);
the contact's spring/damper/friction law; actuators, encoders, the JR3 filter cascade against its
impulse response; faults; RK4's fourth order."""
from __future__ import annotations

import copy
import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from runtime.loop import Simulation
from runtime.scenarios import load

ROOT = Path(__file__).resolve().parent.parent
MOTORS = [l["motor"] for l in yaml.safe_load((ROOT / "robots" / "rediestro.yaml").read_text())["links"]]
FC, FS, FV = (np.array([m[k] for m in MOTORS]) for k in ("coulomb", "stiction", "viscous"))


@pytest.fixture(scope="module")
def base_cfg(red):
    return load("table5-3", red).runs[1]


def _sim(red, cfg, **plant_over):
    cfg = copy.deepcopy(cfg)
    cfg.plant.update(plant_over)
    sim = Simulation(red, cfg)
    sim.s.surface = 0
    return sim


def _p(sim, a):
    return sim.ptr(a)


def _accel(sim, q, qd, tau, determine=1):
    qdd, qdv = np.zeros(7), np.ascontiguousarray(qd, float).copy()
    sim.core.lib.rt_plant_accel(sim.s, 0.0, _p(sim, np.ascontiguousarray(q, float)), _p(sim, qdv),
                                _p(sim, np.ascontiguousarray(tau, float)), determine, _p(sim, qdd))
    return qdd


def test_plant_acceleration_is_the_generated_forward_dynamics(red, base_cfg):
    sim = _sim(red, base_cfg, friction=False)
    rng = np.random.default_rng(1)
    for _ in range(5):
        q, qd, tau = base_cfg.q0 + rng.normal(0, 0.3, 7), rng.normal(0, 0.5, 7), rng.normal(0, 30, 7)
        np.testing.assert_allclose(_accel(sim, q, qd, tau), red.forward_dynamics(q, qd, tau, np.zeros(6)),
                                   rtol=1e-9, atol=1e-9)


def _energy(red, q, qd, q_ref):
    """1/2 qd^T M qd + U(q) - U(q_ref), U from integrating the generated G along the straight path
    (G = dU/dq; 24-point Gauss-Legendre)."""
    x, w = np.polynomial.legendre.leggauss(24)
    dq = q - q_ref
    U = sum(wi * 0.5 * red.gravity(q_ref + 0.5 * (xi + 1) * dq) @ dq for xi, wi in zip(x, w))
    return 0.5 * qd @ red.mass_matrix(q) @ qd + U


def _free_motion(red, cfg, friction, seconds=1.0, samples=50):
    sim = _sim(red, cfg, friction=friction)
    s = sim.s
    s.tau_app = [0.0] * 7
    s.q, s.qd, s.t = list(cfg.q0), [0.6, -0.5, 0.8, 0.4, -1.0, 1.0, 1.5], 0.0
    E = []
    for t in np.linspace(0, seconds, samples + 1):
        assert sim.core.lib.rt_plant_advance(s, t) == 0 and s.fault == 0
        E.append(_energy(red, np.array(list(s.q)), np.array(list(s.qd)), np.array(cfg.q0)))
    return np.array(E), np.array(list(s.q))


def test_free_motion_conserves_energy_and_friction_dissipates_it(red, base_cfg):
    E, q = _free_motion(red, base_cfg, friction=False)
    assert np.linalg.norm(q - base_cfg.q0) > 0.5                         # it really moved (and fell)
    scale = np.abs(E).max()
    assert np.abs(E - E[0]).max() < 1e-8 * scale
    Ef, _ = _free_motion(red, base_cfg, friction=True)
    assert Ef[0] == pytest.approx(E[0], rel=1e-12)
    assert np.all(np.diff(Ef) <= 1e-8 * scale)                           # friction never adds energy
    assert E[0] - Ef[-1] > 0.2 * (E[0] - E.min())                        # and takes a good part of it


def test_sliding_friction_is_the_stribeck_curve_of_table_b5(red, base_cfg):
    """f = -sgn(qd) (Fc + (Fs - Fc) exp(-(qd / v_s)^2)) - Fv qd on every sliding joint: M (qdd with
    friction - qdd without) at the same state."""
    on, off = _sim(red, base_cfg, friction=True), _sim(red, base_cfg, friction=False)
    vs = base_cfg.plant["v_s"]
    q, tau = np.array(base_cfg.q0), red.gravity(base_cfg.q0)
    M = red.mass_matrix(q)
    for v in (0.002, 0.01, 0.03, 0.5):
        qd = v * np.array([1, -1, 1, -1, 1, -1, 1.0])
        f = M @ (_accel(on, q, qd, tau) - _accel(off, q, qd, tau))
        np.testing.assert_allclose(f, -np.sign(qd) * (FC + (FS - FC) * np.exp(-(qd / vs) ** 2)) - FV * qd,
                                   rtol=1e-9, atol=1e-9)


@pytest.mark.parametrize("extra", [[0.9, 0, -0.8, 0, 0.5, 0, 0.95], [0, 1.3, 0, -1.4, 0, 0.5, 0], [2, 2, -2, 2, -2, 2, 2]])
def test_stick_slip_of_several_joints_obeys_coulombs_law_at_rest(red, base_cfg, extra):
    """Arm at rest, gravity held, extra torques (x breakaway) on several joints: every joint still stuck
    needs a holding friction within its breakaway torque, every sliding one gets the breakaway friction
    against its direction and accelerates that way (M qdd = tau - h + f), and over 0.3 s the stuck ones
    do not move."""
    sim = _sim(red, base_cfg, friction=True)
    s = sim.s
    q = np.array(base_cfg.q0)
    tau = red.gravity(q) + np.array(extra) * FS
    qdd = _accel(sim, q, np.zeros(7), tau)
    stuck, d = np.array(list(s.stuck), bool), np.array(list(s.dir))
    f = red.mass_matrix(q) @ qdd - tau + red.bias_forces(q, np.zeros(7), np.zeros(6))
    assert np.all(qdd[stuck] == 0.0) and np.all(np.abs(f[stuck]) <= FS[stuck] * (1 + 1e-12))
    np.testing.assert_allclose(f[~stuck], -d[~stuck] * FS[~stuck], rtol=1e-9)
    assert np.all(d[~stuck] * qdd[~stuck] > 0)
    assert (not stuck.all()) == (np.abs(extra).max() > 1)
    s.tau_app, s.q, s.qd, s.t = list(tau), list(q), [0.0] * 7, 0.0
    sim.core.lib.rt_plant_advance(s, 0.3)
    moved = np.array(list(s.q)) - q
    if stuck.all():
        assert np.all(moved == 0.0)
    else:
        assert np.all(np.sign(moved[~stuck]) == d[~stuck])


def test_contact_is_a_spring_damper_with_regularised_coulomb_friction(red, base_cfg):
    """The wrench the robot exerts on the plane: k depth + c (rate into it) along -n, never pulling
    (no adhesion); friction mu fn |vt| / sqrt(|vt|^2 + v_reg^2) along the sliding velocity; no moment;
    the prescribed external force acts on the tool during its interval."""
    sim = Simulation(red, base_cfg)
    s, ffi, lib = sim.s, sim.core.ffi, sim.core.lib
    n = np.array([0.0, 0.6, 0.8])
    s.surface, s.s_pt, s.s_n, s.s_k, s.s_c, s.s_mu, s.s_vreg = 1, [0.1, 0.2, 0.3], list(n), 1e4, 50.0, 0.3, 0.005
    s.x_t0, s.x_t1, s.x_f = 1.0, 2.0, [1.0, -2.0, 3.0]
    t1, t2 = np.array([1.0, 0.0, 0.0]), np.cross(n, [1.0, 0.0, 0.0])

    def wrench(depth, vn, vt, t=0.0):
        Fb = np.zeros(6)
        p, v = np.array([0.1, 0.2, 0.3]) - depth * n + 0.05 * t2, vn * n + vt
        lib.rt_contact_wrench(s, t, _p(sim, p), _p(sim, np.eye(3).ravel()), _p(sim, v), _p(sim, np.zeros(3)),
                              _p(sim, Fb))
        return Fb

    assert np.all(wrench(-0.001, -0.1, 0.2 * t1) == 0.0)                   # above the plane
    np.testing.assert_allclose(wrench(0.002, 0.0, 0 * t1), np.r_[-20.0 * n, 0, 0, 0], atol=1e-12)
    np.testing.assert_allclose(wrench(0.002, -0.1, 0 * t1), np.r_[-25.0 * n, 0, 0, 0], atol=1e-12)
    assert np.all(wrench(0.002, 0.5, 0 * t1) == 0.0)                      # leaving faster than the spring
    for speed in (0.001, 0.005, 0.5):
        vt = speed * (0.6 * t1 + 0.8 * t2)
        F = wrench(0.002, 0.0, vt)
        assert F[:3] @ n == pytest.approx(-20.0, abs=1e-12) and np.all(F[3:] == 0.0)
        ft = F[:3] + 20.0 * n
        np.testing.assert_allclose(ft, 0.3 * 20.0 * vt / math.hypot(speed, 0.005), rtol=1e-12)
    np.testing.assert_allclose(wrench(-0.01, 0.0, 0 * t1, t=1.5)[:3], [-1.0, 2.0, -3.0])
    assert np.all(wrench(-0.01, 0.0, 0 * t1, t=2.0) == 0.0)


def test_actuators_dac_and_saturation(red, base_cfg):
    """Torque -> current / amplifier gain -> 12-bit DAC over +-10 V -> current limit -> x kt (Tables B-5,
    B-6): the output is a whole number of DAC counts, within half a count of the command, and saturates
    at kt min(motor, amplifier current)."""
    sim = _sim(red, base_cfg)
    it = yaml.safe_load((ROOT / "robots" / "rediestro.yaml").read_text())["interface"]
    kt = np.array([m["torque_constant"] for m in MOTORS])
    imax = np.minimum([m.get("max_current", math.inf) for m in MOTORS], it["amplifier_max_current"])
    count = 2 * it["dac_max_voltage"] / 2 ** it["dac_bits"] * it["amplifier_gain"] * kt   # torque per count

    def act(cmd):
        out = np.zeros(7)
        sim.core.lib.rt_actuate(sim.s, _p(sim, np.ascontiguousarray(cmd, float)), _p(sim, out))
        return out

    assert kt[1] * imax[1] == pytest.approx(445.5)                        # 8.1 A x 55 N m/A
    np.testing.assert_allclose(act(np.full(7, 1e4)), kt * imax)
    np.testing.assert_allclose(act(np.full(7, -1e4)), -kt * imax)
    assert np.all(act(np.zeros(7)) == 0.0)
    rng = np.random.default_rng(2)
    for cmd in (rng.normal(0, 30, 7), np.full(7, 10.0)):
        cmd = np.clip(cmd, -0.9 * kt * imax, 0.9 * kt * imax)
        out = act(cmd)
        np.testing.assert_allclose(out / count, np.round(out / count), atol=1e-9)
        assert np.all(np.abs(out - cmd) <= count / 2 * (1 + 1e-12)) and np.any(out != cmd)


def test_encoders_and_finite_difference_rates(red, base_cfg):
    sim = _sim(red, base_cfg)
    s = sim.s
    cpr = np.array([m["encoder_ppr"] * m["quadrature"] * m["gear_ratio"] for m in MOTORS]) / (2 * math.pi)
    q0, q1 = np.array(base_cfg.q0), np.array(base_cfg.q0) + 0.0123
    qm0 = sim.encode(q0)
    s.q, s.qd = list(q1), [0.0] * 7
    qm, qdm, wt = np.zeros(7), np.zeros(7), np.zeros(6)
    s.tm_prev, s.qm_prev = -0.005, list(qm0)
    sim.core.lib.rt_measure(s, 0.0, _p(sim, qm), _p(sim, qdm), _p(sim, wt))
    for a, q in ((qm0, q0), (qm, q1)):                    # whole counts, rounded down
        np.testing.assert_allclose(a * cpr, np.round(a * cpr), atol=1e-6)
        assert np.all(a <= q) and np.all(q - a < 1 / cpr)
    np.testing.assert_allclose(qdm, (qm - qm0) / 0.005, rtol=1e-12)


def _cascade_step_response(stage, n, rate=8000.0):
    """Unit-step response of the first `stage` sections alpha / (1 - (1 - alpha) z^-1) of the cascade
    (cutoffs 500, 125, 31.25, 7.8125 Hz, alpha = 1 - exp(-2 pi fc / fs)): the convolution of their
    impulse responses alpha (1 - alpha)^k, summed."""
    h = np.zeros(n)
    h[0] = 1.0
    for fc in (500.0, 125.0, 31.25, 7.8125)[:stage]:
        a = 1.0 - math.exp(-2 * math.pi * fc / rate)
        h = np.convolve(h, a * (1 - a) ** np.arange(n))[:n]
    return np.cumsum(h)


def test_jr3_filter_cascade_is_the_step_response_of_its_sections(red, base_cfg):
    sim = _sim(red, base_cfg)
    s, lib = sim.s, sim.core.lib
    _, R = red.forward_kinematics(base_cfg.q0)
    ft = R.T @ np.array([0, 0, 10.0])
    for stage, fc in ((0, None), (2, 125.0), (4, 7.8125)):
        s.fs_stage, s.fs_bits = stage, 0
        assert fc is None or s.fs_alpha[stage - 1] == pytest.approx(1 - math.exp(-2 * math.pi * fc / 8000), rel=1e-15)
        s.fs_y = [[0.0] * 6 for _ in range(5)]
        s.fs_tlast, s.fs_tick, s.fs_Flast = 0.0, 0, list(ft) + [0.0] * 3
        s.fs_nan_at = math.inf
        s.x_t0, s.x_t1 = 0.0, 1.0
        s.x_f = [0.0, 0.0, -10.0]                     # the tool is pushed down with 10 N: robot -> env +10 N
        out = []
        for k in range(8, 401, 8):                    # 50 ms at 8 kHz, read every 1 ms
            qm, qdm, wt = np.zeros(7), np.zeros(7), np.zeros(6)
            s.q, s.qd = list(base_cfg.q0), [0.0] * 7
            lib.rt_measure(s, k / 8000.0, _p(sim, qm), _p(sim, qdm), _p(sim, wt))
            out.append(wt.copy())
        y = _cascade_step_response(stage, 400)[7::8]
        np.testing.assert_allclose(np.array(out), np.outer(y, np.r_[ft, 0, 0, 0]), atol=1e-9)
    y = _cascade_step_response(4, 8000)                 # 7.81 Hz: ~63 % after one time constant
    assert 0.45 < y[int(8000 / (2 * math.pi * 7.8125))] < 0.63 and y[-1] > 0.99


def test_sensor_range_quantisation_and_noise(red, base_cfg):
    cfg = copy.deepcopy(base_cfg)
    cfg.sensor.update(noise_n=15.0, filter="none", overload_fault=False)
    sim = Simulation(red, cfg)
    s, lib = sim.s, sim.core.lib
    s.surface, s.x_t0, s.x_t1, s.x_f = 0, 0.0, 10.0, [0.0, 0.0, 0.0]
    vals = []
    for k in range(200):
        qm, qdm, wt = np.zeros(7), np.zeros(7), np.zeros(6)
        lib.rt_measure(s, 0.001 * (k + 1), _p(sim, qm), _p(sim, qdm), _p(sim, wt))
        vals.append(wt.copy())
    v = np.array(vals)
    fsr = yaml.safe_load((ROOT / "robots" / "rediestro.yaml").read_text())["force_sensor"]
    rng_ = np.array(fsr["max_force"] + fsr["max_torque"], float)
    assert np.all(np.abs(v[:, :3]) <= 15.0 + 1e-9) and v[:, :3].std() > 5
    lsb = rng_ / 2 ** (fsr["adc_bits"] - 1)
    np.testing.assert_allclose(v / lsb, np.round(v / lsb), atol=1e-6)
    s.x_f = [0.0, 0.0, 1000.0]                        # beyond the 400 N range of fz
    qm, qdm, wt = np.zeros(7), np.zeros(7), np.zeros(6)
    lib.rt_measure(s, 0.5, _p(sim, qm), _p(sim, qdm), _p(sim, wt))
    assert np.max(np.abs(wt[:3])) <= 400.0 + 1e-9 and s.fault == 0
    s.fs_overload_fault = 1
    lib.rt_measure(s, 0.6, _p(sim, qm), _p(sim, qdm), _p(sim, wt))
    assert s.fault != 0 and b"overload" in sim.core.ffi.string(s.msg)


def test_nan_from_the_sensor_stops_the_run_braked_with_the_log_kept(red, base_cfg):
    cfg = copy.deepcopy(base_cfg)
    cfg.sensor["nan_at_s"] = 2.0
    res = Simulation(red, cfg).run()
    assert res.fault is not None and "NaN" in res.fault and "braked" in res.fault
    assert res.t[-1] == pytest.approx(2.0) and len(res.t) == 401
    assert np.all(res.log["qd"][-1] == 0) and np.all(res.log["tau"][-1] == 0)
    assert np.all(np.isfinite(res.log["q"]))
    assert np.isfinite(res.log["tau_cmd"][:-1]).all()


def test_controller_nan_is_a_fault(red, base_cfg):
    cfg = copy.deepcopy(base_cfg)
    sim = Simulation(red, cfg)
    sim.s.wv = [float("nan")] + [1.0] * 6            # poisons the RR: Cholesky or output not finite
    res = sim.run()
    assert res.fault is not None and len(res.t) == 1


def test_rk4_plant_converges_at_fourth_order(red, base_cfg):
    """The arm falling and spinning freely, no friction: halving the step divides the error by ~16."""
    end = {}
    for rate in (50.0, 100.0, 1000.0, 4000.0):          # coarse steps set directly to expose the order
        sim = _sim(red, base_cfg, friction=False)
        s = sim.s
        s.h_max = 1.0 / rate
        s.tau_app = [0.0] * 7
        s.q, s.qd, s.t = list(base_cfg.q0), [1.0, -1.0, 2.0, 1.0, -3.0, 3.0, 5.0], 0.0
        sim.core.lib.rt_plant_advance(s, 1.0)
        end[rate] = np.array(list(s.q))
    assert np.linalg.norm(end[1000.0] - base_cfg.q0) > 0.5            # it really moved
    e50, e100 = (np.linalg.norm(end[r] - end[4000.0]) for r in (50.0, 100.0))
    assert 10 < e50 / e100 < 24                                        # 2^4 = 16
    assert np.linalg.norm(end[1000.0] - end[4000.0]) < 1e-9            # at the 1 kHz default: negligible

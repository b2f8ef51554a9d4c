"""The simulator: rigid-body plant, stiction, actuators, encoders, the JR3 sensor, faults."""
from __future__ import annotations

import copy
import math
from pathlib import Path

import numpy as np
import pytest

from runtime import plant, sensor
from runtime.loop import Simulation
from runtime.scenarios import load

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def base_cfg(red):
    return load("table5-3", red).runs[1]


def _sim(red, cfg, **plant_over):
    cfg = copy.deepcopy(cfg)
    cfg.plant.update(plant_over)
    return Simulation(red, cfg)


def _p(sim, a):
    return sim.core.ffi.cast("double *", sim.core.ffi.from_buffer(a))


def test_plant_acceleration_is_the_generated_forward_dynamics(red, base_cfg):
    sim = _sim(red, base_cfg, friction=False)
    sim.s.surface = 0
    rng = np.random.default_rng(1)
    for _ in range(5):
        q, qd, tau = base_cfg.q0 + rng.normal(0, 0.3, 7), rng.normal(0, 0.5, 7), rng.normal(0, 30, 7)
        qdd = np.zeros(7)
        qdv = qd.copy()
        sim.core.lib.rt_plant_accel(sim.s, 0.0, _p(sim, q), _p(sim, qdv), _p(sim, tau), 1, _p(sim, qdd))
        np.testing.assert_allclose(qdd, red.forward_dynamics(q, qd, tau, np.zeros(6)), rtol=1e-9, atol=1e-9)


def _hold_test(red, cfg, joint, extra):
    """Arm at rest, gravity held, `extra` N m added on one joint: integrate 0.5 s."""
    sim = _sim(red, cfg)
    s = sim.s
    s.surface = 0
    q = np.array(cfg.q0)
    tau = red.gravity(q)
    tau[joint] += extra
    s.tau_app = list(tau)
    s.q, s.qd, s.t = list(q), [0.0] * 7, 0.0
    sim.core.lib.rt_plant_advance(s, 0.5)
    return np.array(list(s.q)) - q, np.array(list(s.qd))


def test_stiction_holds_below_breakaway_and_slides_above(red, base_cfg):
    coul, brk, visc = plant.friction_params(red.model)
    j = 1
    dq, dqd = _hold_test(red, base_cfg, j, 0.9 * brk[j])
    assert np.all(dq == 0.0) and np.all(dqd == 0.0)            # held exactly at rest
    dq, dqd = _hold_test(red, base_cfg, j, -1.3 * brk[j])
    assert dq[j] < -1e-4                                        # breaks away, in the torque's direction
    # without friction the same small torque moves the arm
    cfg = copy.deepcopy(base_cfg)
    cfg.plant["friction"] = False
    dq, _ = _hold_test(red, cfg, j, 0.9 * brk[j])
    assert abs(dq[j]) > 1e-3


def test_actuators_dac_and_saturation(red, base_cfg):
    sim = _sim(red, base_cfg)
    kt, imax = plant.actuator_params(red.model)
    it = red.model.interface
    rng = np.random.default_rng(2)
    for cmd in (rng.normal(0, 50, 7), np.full(7, 1e4), np.full(7, -1e4), np.zeros(7)):
        out = np.zeros(7)
        sim.core.lib.rt_actuate(sim.s, _p(sim, np.ascontiguousarray(cmd)), _p(sim, out))
        np.testing.assert_allclose(out, plant.actuate(red.model, cmd), atol=1e-12)
    np.testing.assert_allclose(plant.actuate(red.model, np.full(7, 1e4)), kt * imax)     # e.g. 8.1 A x 55 N m/A
    assert kt[1] * imax[1] == pytest.approx(445.5)
    lsb = 2 * it.dac_max_voltage / 2 ** it.dac_bits * it.amplifier_gain * kt       # torque per DAC count
    cmd = np.full(7, 10.0)
    err = plant.actuate(red.model, cmd) - cmd
    assert np.all(np.abs(err) <= lsb / 2 + 1e-12) and np.any(err != 0)


def test_encoders_and_finite_difference_rates(red, base_cfg):
    sim = _sim(red, base_cfg)
    s = sim.s
    cpr = plant.encoder_counts_per_rad(red.model)
    assert cpr[1] == pytest.approx(360 * 4 * 260 / (2 * math.pi))
    q1 = np.array(base_cfg.q0) + 0.0123
    s.q, s.qd = list(q1), [0.0] * 7
    qm, qdm, wt = np.zeros(7), np.zeros(7), np.zeros(6)
    s.tm_prev, s.qm_prev = -0.005, list(plant.encode(red.model, base_cfg.q0))
    sim.core.lib.rt_measure(s, 0.0, _p(sim, qm), _p(sim, qdm), _p(sim, wt))
    counts = qm * cpr
    np.testing.assert_allclose(counts, np.round(counts), atol=1e-6)
    assert np.all(np.abs(qm - q1) <= 1 / cpr)
    np.testing.assert_allclose(qdm, (qm - plant.encode(red.model, base_cfg.q0)) / 0.005, rtol=1e-12)


def test_jr3_filter_cascade_matches_reference(red, base_cfg):
    sim = _sim(red, base_cfg)
    s = sim.s
    lib = sim.core.lib
    _, R = red.forward_kinematics(base_cfg.q0)
    ft = R.T @ np.array([0, 0, 10.0])
    for stage_name in ("none", "125", "7.81"):
        st = sensor.stage(stage_name)
        s.fs_stage, s.fs_bits = st, 0
        s.fs_y = [[0.0] * 6 for _ in range(5)]
        s.fs_tlast, s.fs_tick, s.fs_Flast = 0.0, 0, list(ft) + [0.0] * 3
        s.surface, s.fs_nan_at = 0, math.inf
        s.x_t0, s.x_t1 = 0.0, 1.0
        s.x_f = [0.0, 0.0, -10.0]                     # the tool is pushed down with 10 N: robot -> env +10 N
        out = []
        for k in range(1, 401):                       # 50 ms at 8 kHz, read every 1 ms
            qm, qdm, wt = np.zeros(7), np.zeros(7), np.zeros(6)
            s.q, s.qd = list(base_cfg.q0), [0.0] * 7
            if k % 8 == 0:
                lib.rt_measure(s, k / 8000.0, _p(sim, qm), _p(sim, qdm), _p(sim, wt))
                out.append(wt.copy())
        x = np.tile(np.concatenate([ft, np.zeros(3)]), (400, 1))
        ref = sensor.filter_response(x, st)[7::8]
        np.testing.assert_allclose(np.array(out), ref, atol=1e-9)
    # the 7.81 Hz stage: ~63 % of a step after one time constant of the slowest stage
    y = sensor.filter_response(np.ones(8000), 4)[:, 0]
    tau = 1 / (2 * math.pi * 7.8125)
    assert 0.45 < y[int(tau * 8000)] < 0.63 and y[-1] > 0.99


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
    rng_ = sensor.ranges(red.model)
    assert np.all(np.abs(v[:, :3]) <= 15.0 + 1e-9) and v[:, :3].std() > 5
    lsb = rng_ / 2 ** (red.model.force_sensor.adc_bits - 1)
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
        s.surface = 0
        s.h_max = 1.0 / rate
        s.tau_app = [0.0] * 7
        s.q, s.qd, s.t = list(base_cfg.q0), [1.0, -1.0, 2.0, 1.0, -3.0, 3.0, 5.0], 0.0
        sim.core.lib.rt_plant_advance(s, 1.0)
        end[rate] = np.array(list(s.q))
    assert np.linalg.norm(end[1000.0] - base_cfg.q0) > 0.5            # it really moved
    e50, e100 = (np.linalg.norm(end[r] - end[4000.0]) for r in (50.0, 100.0))
    assert 10 < e50 / e100 < 24                                        # 2^4 = 16
    assert np.linalg.norm(end[1000.0] - end[4000.0]) < 1e-9            # at the 1 kHz default: negligible

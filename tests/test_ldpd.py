"""The LDPD joint controller (mode ldpd, 5.4.2.2, THESIS-SPEC E.2), checked from its equations:
the control step against a numpy evaluation of tau = M(q)[qdd_d + Kv (qd_d - qd) + Kp (q_d - q)]
+ C qd + G + f^ with the generated mass matrix and bias forces (not the inverse dynamics rt.c calls) and
the closed-form rest-to-rest quintic; with the exact model on the ideal plant the joint error follows
the analytic response of e'' + Kv e' + Kp e = 0; the scenario keys' one-line errors."""
from __future__ import annotations

import math
import textwrap

import numpy as np
import pytest

from rdm.errors import RdmInputError
from runtime.config import load_scenario
from runtime.loop import FRICTION_COMPENSATION_DEAD_BAND, Simulation
from runtime.plant import drives

from conftest import get_robot


def _scenario(tmp_path, text: str, dof: int):
    path = tmp_path / "ldpd.yaml"
    path.write_text(textwrap.dedent(text))
    return load_scenario(path, dof)


def _rest_to_rest(q0, q1, t0, t1, t):
    """q, qd, qdd of the quintic with zero rate and acceleration at both ends (closed form)."""
    T = t1 - t0
    u = min(max((t - t0) / T, 0.0), 1.0)
    h = np.asarray(q1) - np.asarray(q0)
    return (q0 + h * (10 * u**3 - 15 * u**4 + 6 * u**5), h * (30 * u**2 - 60 * u**3 + 30 * u**4) / T,
            h * (60 * u - 180 * u**2 + 120 * u**3) / T**2)


def test_control_step_equals_the_equations_with_the_generated_mass_matrix_and_bias(tmp_path, red):
    q1 = [10, -20, 30, 40, -10, 20, 5]
    cfg = _scenario(tmp_path, f"""
        scenario: t
        initial: {{q_deg: [0, 10, 0, 60, 0, 30, 0]}}
        controller: {{mode: ldpd, kp: [10, 12, 14, 16, 18, 20, 22], kv: 6.3, friction_compensation: true,
                      friction_scale: 1.3, joint_task: {{segments: [{{t0: 0.5, t1: 2.5, q_deg: {q1}}},
                                                                     {{t0: 3, t1: 4, q_deg: [0, 0, 0, 0, 0, 0, 0]}}]}}}}
        """, 7).runs[0]
    sim = Simulation(red, cfg)
    coul, _, visc = drives.friction_params(red.model)
    kp, kv = np.array(cfg.controller["kp"]), 6.3
    rng = np.random.default_rng(3)
    for t in (0.0, 0.7, 1.5, 2.49, 2.7, 3.3, 5.0):
        qm = cfg.q0 + rng.uniform(-0.1, 0.1, 7)
        qdm = rng.uniform(-0.5, 0.5, 7)
        qdm[0] = 0.2 * FRICTION_COMPENSATION_DEAD_BAND          # inside the dead band: sgn linear
        if t < 3.0:
            qd_, vd, ad = _rest_to_rest(cfg.q0, np.radians(q1), 0.5, 2.5, t)
        else:
            qd_, vd, ad = _rest_to_rest(np.radians(q1), np.zeros(7), 3.0, 4.0, t)
        a = ad + kv * (vd - qdm) + kp * (qd_ - qm)
        sg = np.where(np.abs(qdm) > FRICTION_COMPENSATION_DEAD_BAND, np.sign(qdm), qdm / FRICTION_COMPENSATION_DEAD_BAND)
        want = red.mass_matrix(qm) @ a + red.bias_forces(qm, qdm) + 1.3 * (coul * sg + visc * qdm)
        tau = np.zeros(7)
        p = lambda x: sim.ptr(np.ascontiguousarray(x, float))  # noqa: E731
        assert sim.core.lib.rt_ctrl_step(sim.s, t, 0.005, p(qm), p(qdm), p(np.zeros(6)), sim.ptr(tau)) == 0
        np.testing.assert_allclose(tau, want, rtol=1e-12, atol=1e-12 * np.abs(want).max())
        np.testing.assert_allclose(list(sim.s.c_qref), qd_, rtol=0, atol=1e-13)
        np.testing.assert_allclose(list(sim.s.c_qd_d), vd, rtol=0, atol=1e-12)


def test_exact_model_on_the_ideal_plant_gives_the_analytic_error_response(tmp_path):
    """e = q_d - q with e(0) = 0, e'(0) = -qd(0): e(t) = e'(0) exp(-a t) sin(w t) / w, a = Kv / 2,
    w = sqrt(Kp - a^2) (Kp 10, Kv 6.3: a = 3.15, w = 0.278 rad/s), through a reference motion the
    feedforward must cancel. The controller's zero-order hold leaves an O(T) deviation: at 2 kHz
    measured 0.24 % of the peak error (asserted < 0.5 %), halved at 4 kHz (asserted: ratio 1.8-2.2)."""
    rob = get_robot("planar3", "casadi")
    dev = []
    for rate in (2000, 4000):
        cfg = _scenario(tmp_path, f"""
            scenario: t
            initial: {{q_deg: [-20, 40, -30], qd: [0.3, -0.2, 0.1]}}
            duration_s: 3
            plant: {{friction: false, actuators: false, encoders: false, rate_hz: {5 * rate}}}
            sensor: {{filter: none, adc: false}}
            controller: {{mode: ldpd, rate_hz: {rate}, joint_task: {{segments: [{{t0: 0.5, t1: 2, q_deg: [0, 20, -50]}}]}}}}
            """, 3).runs[0]
        res = Simulation(rob, cfg).run()
        assert res.fault is None
        t, e = res.t, res.log["q_d"] - res.log["q"]
        a = 6.3 / 2
        w = math.sqrt(10.0 - a * a)
        want = np.outer(np.exp(-a * t) * np.sin(w * t) / w, -np.asarray(cfg.qd0))
        dev.append(np.abs(e - want).max() / np.abs(want).max())
        np.testing.assert_allclose(res.log["q_d"][-1], np.radians([0, 20, -50]), atol=1e-15)   # arrived, at rest
    assert dev[0] < 5e-3 and 1.8 < dev[0] / dev[1] < 2.2


@pytest.mark.parametrize("text, field", [
    ("controller: {mode: ldpd}", "controller.joint_task"),
    ("controller: {mode: ldpd, joint_task: {segments: [{t0: 1, t1: 0.5, q_deg: [0, 0, 0]}]}}",
     "controller.joint_task.segments[0].t1"),
    ("controller: {mode: ldpd, joint_task: {segments: [{t0: 0, t1: 1, q_deg: [0, 0, 0]}, "
     "{t0: 0.5, t1: 2, q_deg: [0, 0, 0]}]}}", "controller.joint_task.segments[1].t0"),
    ("controller: {mode: ldpd, joint_task: {segments: [{t0: 0, t1: 1, q_deg: [0, 0]}]}}",
     "controller.joint_task.segments[0].q_deg"),
    ("controller: {mode: ldpd, friction_scale: -1, joint_task: {segments: [{t0: 0, t1: 1, q_deg: [0, 0, 0]}]}}",
     "controller.friction_scale"),
    ("controller: {mode: ldpd, kp: [1, 2], joint_task: {segments: [{t0: 0, t1: 1, q_deg: [0, 0, 0]}]}}",
     "controller.kp"),
])
def test_bad_ldpd_keys_are_one_line_errors_naming_the_field(tmp_path, text, field):
    with pytest.raises(RdmInputError) as e:
        _scenario(tmp_path, "scenario: t\ninitial: {q_deg: [0, 0, 0]}\n" + text + "\n", 3)
    assert f": {field}: " in str(e.value) and "\n" not in str(e.value)

"""runtime.tracking: the joint PID of the H3 "hardware" stage (rt.c mode 2) on the simulated arm, checked
against what a PID must do: errors vanishing as the gains grow, the ramp error Kd v / Kp of a
damping-only D term and its lag against a linear 1-joint model, the static gravity error G/Kp of a PD, the sliding error (Fc + Fv v)/Kp and the stiction band
|Kp e| <= Fs of Table B-5 (numbers read from the robot file, not from rt.c); the lag measure against a
known delay; bad input."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from rdm.errors import RdmInputError
from runtime.tracking import PidGains, default_gains, lag, track

ROOT = Path(__file__).resolve().parent.parent
MOTORS = [l["motor"] for l in yaml.safe_load((ROOT / "robots" / "rediestro.yaml").read_text())["links"]]
Q0 = np.radians([0, -11.01, 91.94, 113.93, -2.26, 150.25, 63.76])    # isotropic configuration (Table B-1)
DAC_LSB_NM = 20.0 / 4096 * 1.2 * MOTORS[0]["torque_constant"]          # joint 1's torque quantum (Table B-6)


@pytest.fixture(scope="module")
def gains(red):
    return default_gains(red, Q0)


def _quintic(duration=3.0, move=2.0, dq=np.radians([30, -20, 20, -20, 20, -10, 20])):
    t = np.arange(0, duration + 1e-9, 0.01)
    s = np.clip(t / move, 0, 1)
    sh = 10 * s ** 3 - 15 * s ** 4 + 6 * s ** 5
    shd = (30 * s ** 2 - 60 * s ** 3 + 30 * s ** 4) / move * (t <= move)
    return t, Q0 + np.outer(sh, dq), np.outer(shd, dq)


def _joint1_ramp(v, duration=4.0, ramp=2.0):
    """Joint 1 (vertical axis: no gravity torque) at rate v for `ramp` s, then held; the others held."""
    t = np.arange(0, duration + 1e-9, 0.01)
    q, qd = np.tile(Q0, (len(t), 1)), np.zeros((len(t), 7))
    q[:, 0] += np.where(t < ramp, v * t, v * ramp)
    qd[:, 0] = np.where(t < ramp, v, 0.0)
    return t, q, qd


def _pd(g, kd_factor=1.0, rate_reference=False):
    return PidGains(g.kp, 0 * g.ki, kd_factor * g.kd, g.i_max, rate_reference)


def test_default_gains_follow_the_stated_rule(red, gains):
    tau_max = np.array([m["torque_constant"] * min(m["max_current"], 12.0) for m in MOTORS])
    J = np.diag(red.mass_matrix(Q0))
    np.testing.assert_allclose(gains.kp * math.radians(5.0), tau_max, rtol=1e-12)
    zeta = gains.kd / (2 * np.sqrt(gains.kp * J))
    np.testing.assert_allclose(zeta, 0.5, rtol=1e-12)                      # underdamped
    assert np.all(gains.ki < gains.kd * gains.kp / J)                      # Routh: J s^3 + Kd s^2 + Kp s + Ki


def test_errors_vanish_as_the_bandwidth_grows(red, gains):
    """No friction, D on qd_ref - qdm: the error ~ J qdd_ref / Kp falls as 1/c^2 when omega_n grows by c
    (gravity is held by the integral; the PID stays at its damping ratio)."""
    t, qr, qdr = _quintic(duration=4.0)
    err = {}
    for c in (1.0, 4.0):
        g = PidGains(gains.kp * c ** 2, gains.ki * c ** 3, gains.kd * c, gains.i_max * 10, True)
        tr = track(red, t, qr, qdr, gains=g, friction=False, rate_hz=1000.0)
        assert tr.fault is None
        err[c] = np.abs(tr.q_ref - tr.q).max(axis=0)
        final = np.abs(tr.final_joint_error_deg)
    assert np.all(err[4.0] < err[1.0] / 10)
    assert np.all(final < 0.01)                                            # degrees


def _linear_joint_rate(J, kp, kd, rate, duration, h=1e-3):
    """The rate of one joint J qdd = Kp (q_ref - q) - Kd qd (continuous, rigid, no coupling), RK4 at h,
    for the set-point rate `rate(t)` (q_ref its integral): (t, qd)."""
    ts = np.arange(0, duration + 1e-9, h)
    x, out = np.zeros(3), np.empty(len(ts))                  # q, qd, q_ref
    f = lambda s, x: np.array([x[1], (kp * (x[2] - x[0]) - kd * x[1]) / J, rate(s)])
    for i, s in enumerate(ts):
        out[i] = x[1]
        k1 = f(s, x)
        k2 = f(s + h / 2, x + h / 2 * k1)
        k3 = f(s + h / 2, x + h / 2 * k2)
        k4 = f(s + h, x + h * k3)
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return ts, out


def test_ramp_lag_of_a_damping_only_pid(red, gains):
    """Without friction a PD whose D term damps only (-Kd qdm) lags a ramp by e = Kd v / Kp; pid_lag_s
    (joint 1, rates) equals the lag of one linear joint with joint 1's inertia M_11 (the other joints
    held, joint 1's axis vertical: no gravity) to within 3% (the C runs the coupled 7-joint arm, sampled
    at 200 Hz, through the DAC and the encoders)."""
    v = 0.2
    t, qr, qdr = _joint1_ramp(v)
    tr = track(red, t, qr, qdr, gains=_pd(gains), friction=False)
    k = np.searchsorted(tr.t, 1.9)
    assert (tr.q_ref - tr.q)[k, 0] == pytest.approx(gains.kd[0] * v / gains.kp[0], rel=2e-3)
    assert tr.lag_joint == 1 and tr.lags_s[0] == tr.pid_lag_s
    ts, qd = _linear_joint_rate(red.mass_matrix(Q0)[0, 0], gains.kp[0], gains.kd[0], lambda s: v * (s < 2.0), 4.0)
    assert tr.pid_lag_s == pytest.approx(lag(ts[::5], v * (ts[::5] < 2.0), qd[::5]), rel=0.03)
    assert tr.pid_lag_s > gains.kd[0] / gains.kp[0]       # the rates' correlation peak, not the ramp lag


def test_pd_holds_gravity_with_the_static_error_g_over_kp(red, gains):
    """Ki = 0, no friction: at rest Kp e = G(q_ref - e) (fixed point, the generated gravity)."""
    t, qr, qdr = _joint1_ramp(0.0, duration=3.0)
    tr = track(red, t, qr, qdr, gains=_pd(gains, kd_factor=2.0), friction=False)
    e = np.zeros(7)
    for _ in range(50):
        e = red.gravity(Q0 - e) / gains.kp
    assert abs(e[1]) > math.radians(0.5)                                    # joint 2 carries the arm
    np.testing.assert_allclose(np.radians(tr.final_joint_error_deg), e, atol=2e-4)


@pytest.mark.parametrize("v", [0.2, -0.1])
def test_friction_sliding_error_and_the_stiction_band(red, gains, v):
    """Joint 1 with Table B-5 friction, PD with D on qd_ref - qdm: while sliding at v, Kp e = sgn(v)
    (Fc + Fv |v|) (Stribeck term exp(-(v/0.01)^2) ~ 0); overdamped (zeta 1.5) after the stop it sticks
    short of the target with 0 < sgn(v) Kp e <= Fs (up to the DAC's torque quantum); without friction
    it reaches the target."""
    fc, fs, fv = (MOTORS[0][k] for k in ("coulomb", "stiction", "viscous"))
    t, qr, qdr = _joint1_ramp(v)
    g = _pd(gains, kd_factor=3.0, rate_reference=True)
    tr = track(red, t, qr, qdr, gains=g, friction=True)
    e = tr.q_ref[:, 0] - tr.q[:, 0]
    k = np.searchsorted(tr.t, 1.9)
    assert gains.kp[0] * e[k] == pytest.approx(math.copysign(fc + fv * abs(v), v), rel=5e-3)
    final = math.radians(tr.final_joint_error_deg[0]) * gains.kp[0] * math.copysign(1, v)
    assert 0.3 * fs < final <= fs + DAC_LSB_NM
    free = track(red, t, qr, qdr, gains=g, friction=False)
    assert abs(free.final_joint_error_deg[0]) < 0.1 * abs(tr.final_joint_error_deg[0])


def test_lag_measures_a_known_delay():
    t = np.arange(0, 6, 0.005)
    f = lambda x: np.sin(1.3 * x) + 0.5 * np.sin(3.1 * x + 0.4) + 0.2 * x
    for d in (0.1, 0.0237, -0.04):
        assert lag(t, f(t), f(t - d)) == pytest.approx(d, abs=5e-4)


@pytest.mark.parametrize("edit, field, problem", [
    (lambda a: dict(a, q_ref=a["q_ref"][:-1]), "q_ref", "expected shape"),
    (lambda a: dict(a, qd_ref=a["qd_ref"][:, :6]), "qd_ref", "expected shape"),
    (lambda a: dict(a, qd_ref=np.where(np.arange(7) == 3, np.nan, a["qd_ref"])), "qd_ref", "NaN"),
    (lambda a: dict(a, t=np.r_[a["t"][:5], a["t"][4], a["t"][6:]]), "t", "increase strictly"),
    (lambda a: dict(a, t=a["t"][:1], q_ref=a["q_ref"][:1], qd_ref=a["qd_ref"][:1]), "t", "at least 2"),
    (lambda a: dict(a, q0=[0.0] * 6), "q0", "expected shape"),
    (lambda a: dict(a, rate_hz=0.0), "rate_hz", "must be a number"),
    (lambda a: dict(a, gains=PidGains(np.ones(7), np.ones(7), -np.ones(7), np.ones(7))), "gains.kd", ">= 0"),
    (lambda a: dict(a, gains=PidGains(np.ones(6), np.ones(7), np.ones(7), np.ones(7))), "gains.kp", "shape"),
])
def test_bad_input_is_one_line_naming_the_field(red, edit, field, problem):
    t, qr, qdr = _quintic(duration=0.5)
    args = edit({"t": t, "q_ref": qr, "qd_ref": qdr})
    with pytest.raises(RdmInputError) as ei:
        track(red, **args)
    assert ei.value.field == field and problem in ei.value.problem and "\n" not in str(ei.value)


def test_joint_pid_step_is_the_stated_law_with_the_clamp(red):
    """rt.c mode 2, one step at a time: tau = Kp e + Ki I + Kd (v qd_ref - qdm) with e = q_ref - qm,
    I += dt e clamped to |Ki I| <= i_max, q_ref/qd_ref interpolated linearly between the table's rows
    (held, at rest, outside)."""
    from runtime.core import load_core
    from runtime.layout import enum
    core = load_core(red)
    ffi, lib = core.ffi, core.lib
    jr = enum("rt_jref_layout", 7)
    table = np.zeros((2, jr["JR_WIDTH"]))
    table[:, jr["JR_t"]] = [0.0, 1.0]
    table[1, jr["JR_q"]:jr["JR_q"] + 7] = 0.5
    table[:, jr["JR_qd"]:jr["JR_qd"] + 7] = [[0.1] * 7, [0.3] * 7]
    kp, ki, kd, imax = np.arange(1, 8) * 10.0, np.arange(1, 8) * 3.0, np.arange(1, 8) * 1.0, np.full(7, 2.0)
    qm, qdm = Q0 * 0.0 + 0.05, np.full(7, 0.02)
    for v in (0, 1):
        s = ffi.new("rt_sim *")
        s.mode, s.njref, s.jref, s.dt_max = 2, 2, ffi.cast("double *", ffi.from_buffer(table)), 1.0
        s.RC = list(np.eye(3).ravel())
        s.pid_kp, s.pid_ki, s.pid_kd, s.pid_imax, s.pid_vref = list(kp), list(ki), list(kd), list(imax), v
        lib.rt_reset(s, 0.0, ffi.cast("double *", ffi.from_buffer(qm.copy())), ffi.cast("double *", ffi.from_buffer(qdm.copy())))
        I, tprev = np.zeros(7), None
        for t in (0.0, 0.25, 0.5, 0.9, 1.5, 3.0):
            tau = np.zeros(7)
            dt = 0.0 if tprev is None else t - tprev
            assert lib.rt_ctrl_step(s, t, dt, ffi.cast("double *", ffi.from_buffer(qm)),
                                    ffi.cast("double *", ffi.from_buffer(qdm)),
                                    ffi.cast("double *", ffi.from_buffer(np.zeros(6))),
                                    ffi.cast("double *", ffi.from_buffer(tau))) == 0
            q_ref = np.full(7, 0.5 * min(t, 1.0))
            qd_ref = np.full(7, 0.1 + 0.2 * t) if t < 1.0 else np.zeros(7)
            e = q_ref - qm
            I = np.clip(I + dt * e, -imax / ki, imax / ki)
            np.testing.assert_allclose(tau, kp * e + ki * I + kd * (v * qd_ref - qdm), rtol=1e-12, atol=1e-12)
            np.testing.assert_allclose(list(s.c_qref), q_ref, rtol=1e-12, atol=1e-15)
            tprev = t
        assert np.all(np.abs(ki * I) == imax)                                  # the clamp was reached

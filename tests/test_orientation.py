"""angle_axis_rates: omega, omega-dot of R(t) = exp([K(t)]x), base axes (R' R^T = [omega]x), against
numerical differentiation of our own Rodrigues R(t)."""
from __future__ import annotations

import numpy as np
import pytest

import reference as ref
from conftest import get_robot

THETAS = [0.0, 1e-8, 1e-4, 0.3, 0.49, 0.51, 1.0, 3.0]


@pytest.fixture(scope="module", params=["casadi", "sympy"])
def rr(request):
    return get_robot("planar3", request.param)          # angle_axis_rates does not depend on the robot


def _path(theta, rng):
    u = rng.normal(size=3)
    u /= np.linalg.norm(u)
    K0 = theta * u
    Kd, Kdd, K3 = rng.normal(size=3), rng.normal(size=3), rng.normal(size=3)
    K = lambda t: K0 + Kd * t + Kdd * t * t / 2 + K3 * t ** 3 / 6
    return K, K0, Kd, Kdd


def omega_numeric(K, t, h=1e-3):
    """Spatial angular velocity: log(R(t+h) R(t-h)^T) / 2h, Richardson-extrapolated (error O(h^4))."""
    def om(hh):
        return ref.logm_so3(ref.expm_so3(K(t + hh)) @ ref.expm_so3(K(t - hh)).T) / (2 * hh)
    return (4 * om(h / 2) - om(h)) / 3


@pytest.mark.parametrize("theta", THETAS)
def test_rates_vs_numerical_differentiation(rr, theta):
    rng = np.random.default_rng(int(1e6 * theta) + 5)
    for trial in range(3):
        K, K0, Kd, Kdd = _path(theta, rng)
        w, wd = rr.angle_axis_rates(K0, Kd, Kdd)
        assert np.all(np.isfinite(w)) and np.all(np.isfinite(wd)), f"non-finite output at |K| = {theta}"
        w_ref = omega_numeric(K, 0.0)
        wd_ref = ref.deriv(lambda t: omega_numeric(K, t), 3e-3)
        ew = np.abs(w - w_ref).max()
        ewd = np.abs(wd - wd_ref).max()
        assert ew < 1e-10, f"{rr.backend}: |K| = {theta}: omega {w} vs numeric {w_ref} (err {ew:.3e})"
        assert ewd < 1e-8, f"{rr.backend}: |K| = {theta}: omega-dot {wd} vs numeric {wd_ref} (err {ewd:.3e})"


def test_rates_consistent_with_rotation_derivative(rr):
    """Also via R-dot directly: [omega]x = R-dot R^T must be skew-symmetric and match."""
    rng = np.random.default_rng(99)
    K, K0, Kd, Kdd = _path(0.8, rng)
    R0 = ref.expm_so3(K0)
    S = ref.deriv(lambda t: ref.expm_so3(K(t)), 1e-4) @ R0.T
    assert np.abs(S + S.T).max() < 1e-10
    w, _ = rr.angle_axis_rates(K0, Kd, Kdd)
    assert np.abs(w - ref.vee(S)).max() < 1e-9, f"{w} vs vee(R' R^T) {ref.vee(S)}"
    # body-axis velocity would be R^T w: make sure it is not what is returned (for a generic path)
    assert np.abs(R0.T @ w - w).max() > 1e-3


def test_exactly_zero_angle(rr):
    """At K = 0: omega = K-dot and omega-dot = K-ddot (+ 1/2 K-dot x K-dot = 0), exactly."""
    rng = np.random.default_rng(0)
    for _ in range(3):
        Kd, Kdd = rng.normal(size=3), rng.normal(size=3)
        w, wd = rr.angle_axis_rates(np.zeros(3), Kd, Kdd)
        assert np.all(np.isfinite(w)) and np.all(np.isfinite(wd)), f"non-finite at K = 0: {w}, {wd}"
        assert np.allclose(w, Kd, rtol=0, atol=1e-15), f"K=0: omega {w} != Kd {Kd}"
        assert np.allclose(wd, Kdd, rtol=0, atol=1e-15), f"K=0: omega-dot {wd} != Kdd {Kdd}"
    w, wd = rr.angle_axis_rates(np.zeros(3), np.zeros(3), np.zeros(3))
    assert np.all(w == 0) and np.all(wd == 0)


@pytest.mark.parametrize("theta", THETAS)
def test_fixed_axis(rr, theta):
    """K(t) = u theta(t): omega = u theta-dot, omega-dot = u theta-ddot (closed form)."""
    u = np.array([1.0, -2.0, 0.5]) / np.linalg.norm([1.0, -2.0, 0.5])
    w, wd = rr.angle_axis_rates(theta * u, 0.7 * u, -1.3 * u)
    assert np.allclose(w, 0.7 * u, rtol=0, atol=1e-14), f"theta={theta}: {w}"
    assert np.allclose(wd, -1.3 * u, rtol=0, atol=1e-14), f"theta={theta}: {wd}"


def test_continuity_across_series_switch(rr):
    """Outputs are continuous through |K| = 0.5 (where a series/closed-form switch may sit)."""
    rng = np.random.default_rng(4)
    u = rng.normal(size=3)
    u /= np.linalg.norm(u)
    Kd, Kdd = rng.normal(size=3), rng.normal(size=3)
    lo = rr.angle_axis_rates((0.5 - 1e-12) * u, Kd, Kdd)
    hi = rr.angle_axis_rates((0.5 + 1e-12) * u, Kd, Kdd)
    for a, b, nm in zip(lo, hi, ("omega", "omega-dot")):
        assert np.abs(a - b).max() < 1e-10, f"{nm} jumps by {np.abs(a - b).max():.3e} at |K| = 0.5"

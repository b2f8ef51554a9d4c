"""The impedance-stability study (runtime/studies/impedance_stability.py; Fig. 6.2, THESIS-SPEC D.1):
the analytic regions against closed forms and numpy's polynomial roots, the simulation of (6.3.7)
against the delay-free closed-form response and, on each side of both bounds, against the regions."""
from __future__ import annotations

import math

import numpy as np
import pytest

from runtime.studies import impedance_stability as st

TS = 0.005


def test_routh_bound_closed_form():
    # xi = 1: w_n T_s < (3 - sqrt 5) / 2 = 0.382 (the correction of D.1), not 0.5 of (6.3.9)
    assert st.routh_bound(1.0, 1.0) == pytest.approx((3 - math.sqrt(5)) / 2, rel=1e-14)
    assert round(st.routh_bound(1.0, 1.0), 3) == 0.382
    assert min(2 / TS, 1 / (2 * TS)) == 100.0
    assert st.thesis_stable(99.9, 1.0, TS) and not st.thesis_stable(100.1, 1.0, TS)


def printed(value: float, text: str) -> bool:
    """`value` rounds to `text` at text's own decimals."""
    decimals = len(text.split(".")[1]) if "." in text else 0
    return f"{value:.{decimals}f}" == text


@pytest.mark.parametrize("T_s, xi, thesis, routh, exact", [       # THESIS-SPEC D.1's table, as printed
    (0.005, 0.5, "200", "76", "71"), (0.005, 0.7, "142.9", "83", "74"), (0.005, 1.0, "100", "76.4", "65"),
    (0.005, 2.0, "50", "47", "38"), (0.128, 1.0, "3.91", "2.98", "2.53")])
def test_bounds_table(T_s, xi, thesis, routh, exact):
    assert printed(min(2 * xi / T_s, 1 / (2 * xi * T_s)), thesis)
    assert printed(st.routh_bound(xi, T_s), routh)
    assert printed(st.exact_delay_bound(xi, T_s), exact)


def test_routh_conditions_are_the_roots_of_6_3_8():
    """The complete Routh test decides as numpy's roots of (6.3.8) do, and the bound is its edge."""
    rng = np.random.default_rng(3)
    disagree = 0
    for _ in range(2000):
        xi, w = rng.uniform(0.05, 3.0), rng.uniform(1.0, 300.0)
        roots = np.roots([TS, 1 - 2 * xi * w * TS, 2 * xi * w - w * w * TS, w * w])
        disagree += (roots.real.max() < 0) != st.routh_stable(w, xi, TS)
        assert st.routh_stable(w, xi, TS) == (w < st.routh_bound(xi, TS))
    assert disagree == 0


def test_exact_delay_bound_is_a_root_on_the_axis():
    """At the bound, s = j u w_n solves s^2 + (2 xi w_n s + w_n^2) e^{-2 T_s s} = 0."""
    for xi in (0.2, 0.5, 1.0, 2.5):
        w = st.exact_delay_bound(xi, TS)
        u = math.sqrt(2 * xi * xi + math.sqrt(4 * xi ** 4 + 1))
        s = 1j * u * w
        assert abs(s * s + (2 * xi * w * s + w * w) * np.exp(-2 * TS * s)) < 1e-9 * w * w


def test_simulation_matches_the_delay_free_response():
    """With a delay 1e-4 of the period, x(t) is the damped oscillator's from x = 1 at rest."""
    w, xi, T_s = 10.0, 0.3, 1e-5
    x, h = st.simulate(w, xi, T_s, 1.0, 2)
    t = np.arange(len(x)) * h
    wd = w * math.sqrt(1 - xi * xi)
    ref = np.exp(-xi * w * t) * (np.cos(wd * t) + xi / math.sqrt(1 - xi * xi) * np.sin(wd * t))
    assert np.max(np.abs(x - ref)) < 5 * w * 2 * T_s            # first order in the delay
    assert np.max(np.abs(x - ref)) > 0                          # (not the same formula)


@pytest.mark.parametrize("xi", [0.5, 1.0, 2.0])
def test_simulated_points_each_side(xi):
    exact, routh = st.exact_delay_bound(xi, TS), st.routh_bound(xi, TS)
    assert exact < routh                                   # the Pade region is optimistic
    cases = [(0.5 * exact, True, True), (0.97 * exact, True, True),     # inside both
             (1.03 * exact, False, True), (0.5 * (exact + routh), False, True),   # between: Pade wrong
             (1.05 * routh, False, False), (2.0 * routh, False, False)]           # outside both
    for w, sim, ana in cases:
        p = st.point({"omega_n": w, "xi": xi}, None)
        assert (p["stable_simulated"], p["stable_analytic"], p["stable_exact_delay"]) == (sim, ana, sim), (w, p)


def test_sampled_loop_matrix_is_the_simulation():
    """The digital loop's transition matrix, applied k times to the rest state, gives the simulation."""
    w, xi, d = 40.0, 0.7, 2
    x = st.simulate_sampled(w, xi, TS, 1.0, d)
    A = st.sampled_matrix(w, xi, TS, d)
    z = np.array([1.0, 0.0] * (d + 1))
    for k in range(1, 150):
        z = A @ z
        assert z[0] == pytest.approx(x[k], abs=1e-12)


@pytest.mark.parametrize("xi", [0.5, 1.0, 2.0])
def test_sampled_loop_each_side(xi):
    """Simulated digital loop (held output, measurements 2 T_s old) against its spectral radius; the
    hold's extra T_s / 2 puts its bound below the exact delay's."""
    b = st.sampled_bound(xi, TS, 2, 2 / TS)
    assert b < st.exact_delay_bound(xi, TS)
    for w, stable in ((0.5 * b, True), (0.97 * b, True), (1.03 * b, False), (1.5 * b, False)):
        p = st.point({"omega_n": w, "xi": xi}, None)
        assert p["stable_sampled"] == p["stable_sampled_analytic"] == stable, (w, p)

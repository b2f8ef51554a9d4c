"""The Chapter 6 experiments (THESIS-SPEC D.2-D.7, F: H6-1..H6-6, issue 12): each scenario run by `rdm
simulate`'s runner, its acceptance figure asserted on the measured run; the measures' closed forms and the
sensor's raw noise against independent computations."""
from __future__ import annotations

import json

import numpy as np
import pytest

from runtime.loop import Simulation
from runtime.plant import sensor as jr3
from runtime.scenarios import load, run_scenario
from runtime.scenarios.ch6 import second_order, settle_time


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """name -> (summary, {variant: log}) of a scenario, run once into a temporary folder."""
    cache = {}

    def get(name):
        if name not in cache:
            out = tmp_path_factory.mktemp(name)
            summary = run_scenario(name, out=out, quiet=True)
            assert json.loads((out / "summary.json").read_text())["runs"].keys() == summary["runs"].keys()
            assert (out / f"{name}.png").is_file() and (out / f"{name}_measures.png").is_file()
            logs = {v: dict(np.load(out / f"log_{v}.npz")) for v in summary["runs"]}
            for entry in summary["runs"].values():
                assert entry["fault"] is None
            cache[name] = summary, logs
        return cache[name]
    return get


def _rk4(m, b, k, e0, v0, t):
    """m e'' + b e' + k e = 0 integrated by RK4 on the grid t (the closed form's independent check)."""
    f = lambda x: np.array([x[1], -(b * x[1] + k * x[0]) / m])
    x, out = np.array([e0, v0], float), [e0]
    for h in np.diff(t):
        k1 = f(x)
        k2 = f(x + 0.5 * h * k1)
        k3 = f(x + 0.5 * h * k2)
        k4 = f(x + h * k3)
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        out.append(x[0])
    return np.array(out)


@pytest.mark.parametrize("m, b, k", [(112, 700, 1100), (1600, 8000, 10000), (1600, 8000, 3000), (5.7, 20, 3000)])
def test_second_order_closed_form(m, b, k):
    """The measures' ideal response (characteristic roots, the critically damped branch included)
    against RK4 for under-, critically and over-damped impedances."""
    t = np.linspace(0, 6, 6001)
    np.testing.assert_allclose(second_order(m, b, k, 0.13, -0.02, t), _rk4(m, b, k, 0.13, -0.02, t), atol=1e-8)


def test_second_order_d2_figures():
    """THESIS-SPEC D.2's ideal from rest, 130 mm: 69.5, 23.2, 13 (10 %), 2.6 (2 %), 0.1 mm."""
    e = second_order(112, 700, 1100, 0.130, 0.0, np.array([0.5, 1.0, 1.24, 1.86, 3.0])) * 1e3
    np.testing.assert_allclose(e, [69.5, 23.2, 12.9, 2.54, 0.10], atol=0.06)
    t = np.linspace(0, 5, 50001)
    assert settle_time(t, second_order(112, 700, 1100, 0.13, 0.0, t), 0.013) == pytest.approx(1.24, abs=0.005)


def test_impedance_step_h6_1(runs):
    """H6-1 (Fig. 6.3): the 13 cm z step follows the ideal critically damped response: e within 4 mm
    (3 % of the step) of it at D.2's instants and everywhere, 10 % reached within 0.1 s of the
    ideal's 1.24 s; the arm's joint friction (no compensation, D.0) leaves ~1 mm at 3 s."""
    summary, logs = runs("ch6-impedance-step")
    e = summary["runs"]["default"]
    assert e["step_axis"] == "z" and e["step_initial_error_m"] == pytest.approx(0.130, abs=1e-3)
    for tt, ideal in e["step_ideal_errors_m"].items():
        assert abs(e["step_errors_m"][tt] - ideal) < 4e-3, tt
    assert e["step_max_deviation_from_ideal_m"] < 4e-3
    assert e["step_ideal_time_to_10pct_s"] == pytest.approx(1.24, abs=0.01)
    assert abs(e["step_time_to_10pct_s"] - e["step_ideal_time_to_10pct_s"]) < 0.1
    assert e["step_errors_m"]["3"] < 2e-3
    log = logs["default"]
    z = log["P"][:, 2] - log["Pd"][:, 2]
    assert np.max(z[log["t"] >= e["step_start_s"]]) <= 0.1301          # no overshoot beyond the start


def test_force_tracking_h6_2_h6_3(runs):
    """H6-2/H6-3 (Figs 6.5, 6.6): with k_e = 3000 N/m, m 1600 / b 8000 responds in ~10 s (the thesis'
    measured ~10 s; its 10^4 N/m design predicted ~2.5 s: here 2.1 s by the same definition), m 400 /
    b 4000 about twice as fast; each within 10 % of the ideal loop (6.3.3); the static error small, the
    force spread several times larger while sliding (segment 3)."""
    summary, _ = runs("ch6-force-tracking")
    slow, fast = summary["runs"]["m1600-b8000"], summary["runs"]["m400-b4000"]
    assert 8.5 < slow["response_time_s"] < 11.0
    assert 4.0 < fast["response_time_s"] < 5.5
    assert 1.8 < slow["response_time_s"] / fast["response_time_s"] < 2.3
    for e in (slow, fast):
        assert e["response_time_s"] == pytest.approx(e["expected_response_time_s"], rel=0.1)
        assert e["expected_response_time_design_ke_s"] < 2.6
        assert abs(e["static_error_n"]) < 0.2
        assert e["sliding_std_force_n"] > 5 * e["static_std_n"] and e["sliding_std_force_n"] > 0.3


def test_filter_h6_4(runs):
    """H6-4 (Fig. 6.8): 7.81 Hz removes the most noise from the reading the controller uses (its spread
    a third of 125 Hz's or less, 31.25 Hz between) and the true force spreads less than with 125 Hz,
    at the price of a slower response (its 20 ms lag)."""
    summary, _ = runs("ch6-filter")
    r = summary["runs"]
    f125, f31, f7 = r["f125"], r["f31.25"], r["f7.81"]
    assert f125["measured_force_std_n"] > f31["measured_force_std_n"] > f7["measured_force_std_n"]
    assert f7["measured_force_std_n"] < f125["measured_force_std_n"] / 3
    assert f7["static_std_n"] < f125["static_std_n"] and f7["sliding_std_force_n"] < f125["sliding_std_force_n"]
    assert f7["desired_force_n"] == -15.0 and abs(f7["static_error_n"]) < 0.2


@pytest.mark.parametrize("stage, where", [("125", "raw"), ("7.81", "raw"), ("7.81", "reading")])
def test_raw_noise_through_the_cascade(red, stage, where):
    """noise_at raw: the uniform +-a noise of each 8 kHz sample reaches the reading with variance
    (a^2 / 3) sum h_k^2, h the cascade's impulse response up to the stage (from its alphas), at rest in
    free space; noise_at reading: a^2 / 3 whatever the stage."""
    cfg = load("ch6-impedance-step", red).runs[0]
    cfg.duration = 40.0
    cfg.plant.update(model="kinematic")
    cfg.sensor.update(filter=stage, noise_n=4.0, noise_nm=0.0, noise_at=where, adc=False, overload_fault=False)
    res = Simulation(red, cfg).run()
    fm = res.log["Fm"][res.t > 1.0]
    h = np.zeros(20000)
    h[0] = 1.0
    for a in jr3.alphas()[:jr3.stage(stage)]:
        y, out = 0.0, np.zeros_like(h)
        for i, x in enumerate(h):
            y += a * (x - y)
            out[i] = y
        h = out
    var = 16.0 / 3 * (np.sum(h ** 2) if where == "raw" else 1.0)
    np.testing.assert_allclose(fm.var(axis=0), var, rtol=0.15)

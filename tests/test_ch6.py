"""The Chapter 6 experiments (THESIS-SPEC D.2-D.7, F: H6-1..H6-6, issue 12): each scenario run by `rdm
simulate`'s runner, its acceptance figure asserted on the measured run; the measures' closed forms and the
sensor's raw noise against independent computations."""
from __future__ import annotations

import numpy as np
import pytest

from conftest import one_line_scenario_error

from runtime.loop import Simulation
from runtime.plant import sensor as jr3
from runtime.scenarios import load
from runtime.scenarios.ch6 import second_order, settle_time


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


PLATE = np.array([[0.02, 0.075, 0.075], [0.0, -0.075, 0.075], [-0.01, -0.075, -0.075], [0.0, 0.075, -0.075]])


def _plate_sim(red, k=2500.0, c=0.0, mu=0.0):
    sim = Simulation(red, load("ch6-misoriented", red).runs[0])
    s = sim.s
    n = np.array([0.0941, -0.0793, 0.9924])
    s.surface, s.s_pt, s.s_n = 1, [0.1, 0.2, 0.3], list(n / np.linalg.norm(n))
    s.s_k, s.s_c, s.s_mu, s.s_vreg, s.cp_n = k, c, mu, 0.005, len(PLATE)
    s.cp[0:3 * len(PLATE)] = list(PLATE.ravel())
    s.x_t0 = s.x_t1 = np.inf
    return sim


def _wrench(sim, p, R, v, w):
    Fb = np.zeros(6)
    args = [sim.ptr(np.ascontiguousarray(a, float)) for a in (p, np.ravel(R), v, w)]
    sim.core.lib.rt_contact_wrench(sim.s, 0.0, *args, sim.ptr(Fb))
    return Fb


def _rot(phi):
    th = np.linalg.norm(phi)
    K = np.array([[0, -phi[2], phi[1]], [phi[2], 0, -phi[0]], [-phi[1], phi[0], 0]]) / (th or 1.0)
    return np.eye(3) + np.sin(th) * K + (1 - np.cos(th)) * K @ K


def _pose(rng, depth=0.004):
    """A tool pose with the plate's corners around the plane (some in, some out), rates at random."""
    R = _rot(rng.normal(size=3) * 0.3) @ np.array([[0, 1, 0], [0, 0, -1], [-1, 0, 0]], float)
    p = np.array([0.1, 0.2, 0.3]) + rng.normal(size=3) * 0.05
    n = np.array([0.0941, -0.0793, 0.9924]) / np.linalg.norm([0.0941, -0.0793, 0.9924])
    r = PLATE @ R.T
    p = p - (np.mean((p + r - [0.1, 0.2, 0.3]) @ n) + depth) * n        # the corners' mean depth
    return p, R, rng.normal(size=3) * 0.02, rng.normal(size=3) * 0.2, n


def test_plate_contact_by_hand(red):
    """The plate's wrench (robot -> plane, about the tool point): each corner r_i = R c_i at depth
    d_i = -n.(p + r_i - s) > 0 pushes k d_i + c (rate in), no pull, friction mu f_n along its sliding
    velocity v + w x r_i (regularised), the moments r_i x f_i summed: numpy, corner by corner."""
    sim = _plate_sim(red, c=40.0, mu=0.3)
    rng = np.random.default_rng(3)
    touching = []
    for _ in range(20):
        p, R, v, w, n = _pose(rng)
        F = np.zeros(6)
        for c in PLATE:
            r = R @ c
            d = -(p + r - [0.1, 0.2, 0.3]) @ n
            vk = v + np.cross(w, r)
            touching.append(d > 0)
            if d <= 0:
                continue
            fn = max(0.0, 2500.0 * d - 40.0 * (vk @ n))
            vt = vk - (vk @ n) * n
            f = -(fn * n - 0.3 * fn * vt / np.sqrt(vt @ vt + 0.005 ** 2))
            F += np.r_[f, np.cross(r, f)]
        np.testing.assert_allclose(_wrench(sim, p, R, v, w), F, atol=1e-12)
    assert 0.2 < np.mean(touching) < 0.8          # corners in and out of the plane


def test_plate_flat_and_tilted_balance(red):
    """Flat on the plane, 4 mm in: 4 k d along -n, no moment; tilted by theta about the plate's y axis
    (corners at z = +-a in tool axes): the force is unchanged while all corners touch and the moment
    about y is 4 k a^2 sin(theta) cos(theta) (two corners deeper, two shallower by a sin theta)."""
    sim = _plate_sim(red)
    s = sim.s
    s.cp[0:12] = [0, 0.075, 0.075, 0, -0.075, 0.075, 0, -0.075, -0.075, 0, 0.075, -0.075]
    s.s_n = [0.0, 0.0, 1.0]
    R0 = np.array([[0, 1, 0], [0, 0, -1], [-1, 0, 0]], float)      # tool x down, the plate horizontal
    p = np.array([0.1, 0.2, 0.3 - 0.004])
    F = _wrench(sim, p, R0, np.zeros(3), np.zeros(3))
    np.testing.assert_allclose(F, [0, 0, -4 * 2500 * 0.004, 0, 0, 0], atol=1e-12)
    th = np.radians(1.0)
    R = _rot(R0 @ [0, th, 0]) @ R0                 # about the tool's y axis
    F = _wrench(sim, p, R, np.zeros(3), np.zeros(3))
    a = 0.075
    np.testing.assert_allclose(F[:3], [0, 0, -4 * 2500 * 0.004], atol=1e-9)
    moment = (R0 @ [0, 1, 0]) @ F[3:]
    assert abs(moment) == pytest.approx(4 * 2500 * a * a * np.sin(th) * np.cos(th), rel=1e-9)


def test_plate_energy(red):
    """No damping or friction: the corners' springs store U = sum k d_i^2 / 2, and the wrench the robot
    exerts is its gradient: dU = F . dp + N . dphi for a translation dp and a rotation dphi (base
    axes, R -> exp(dphi) R), by central differences."""
    sim = _plate_sim(red)
    rng = np.random.default_rng(5)
    n = np.array(list(sim.s.s_n))

    def U(p, R):
        d = -((p + PLATE @ R.T - [0.1, 0.2, 0.3]) @ n)
        return 0.5 * 2500.0 * np.sum(np.maximum(d, 0.0) ** 2)
    h = 1e-6
    for _ in range(10):
        p, R, _, _, _ = _pose(rng)
        W = _wrench(sim, p, R, np.zeros(3), np.zeros(3))
        grad = [(U(p + h * e, R) - U(p - h * e, R)) / (2 * h) for e in np.eye(3)]
        grad += [(U(p, _rot(h * e) @ R) - U(p, _rot(-h * e) @ R)) / (2 * h) for e in np.eye(3)]
        np.testing.assert_allclose(W, grad, atol=1e-6)


def test_misoriented_h6_5(runs):
    """H6-5 (Fig. 6.10): at first contact the 5 deg misorientation gives a moment of ~1 N m, which the
    torque-controlled rotations take down (below a quarter of the peak, the plate within 0.5 deg of the
    surface) while 20 N is held (within 1.5 N); the contact was made with the plate 4-6 deg off."""
    summary, logs = runs("ch6-misoriented")
    e = summary["runs"]["default"]
    assert e["peak_torque_nm"] > 0.5
    assert 4.0 < e["misalignment_at_peak_deg"] < 7.1
    assert e["misalignment_final_deg"] < 0.5
    assert e["torque_final_nm"] < 0.25 * e["peak_torque_nm"]
    assert e["torque_below_25pct_after_s"] is not None
    assert e["desired_force_n"] == -20.0 and abs(e["force_final_n"] + 20.0) < 1.5


def test_strawman1_h6_6(runs):
    """H6-6 (Table 6-4, Figs 6.14-6.16): the normal force over 15-80 s within 0.1 N of -20 N, its spread
    below the thesis' 0.6 N (no joint flexibility here: no ~1 Hz ripple); segment 2's static error
    below the thesis' 0.04 N; the surface friction 2 N (x) and 5 N (y) while sliding; the position
    errors 2x the static f / k^d = 1.8 / 4.5 mm of (6.3.10): 3-4.5 mm (x) and 7-10 mm (y), the thesis'
    0.5 / 1 cm."""
    summary, _ = runs("strawman1")
    e = summary["runs"]["default"]
    assert e["window_s"] == [15.0, 80.0] and abs(e["window_mean_force_n"] + 20.0) < 0.1
    assert e["window_std_force_n"] < 0.6 and e["static_error_n"] < 0.04
    for s in e["sliding"]:
        assert s["friction_x_n"] == pytest.approx(2.0, abs=0.1) and s["friction_y_n"] == pytest.approx(5.0, abs=0.15)
    assert 3.0e-3 < e["max_x_error_m"] < 4.5e-3 and 7e-3 < e["max_y_error_m"] < 10e-3
    assert [s["segment"] for s in e["segments"]] == [1, 2, 3, 4, 5]


def test_strawman1_errors_are_joint_friction(red):
    """Q-49: without the joints' friction (Table B-5) the sliding errors are the static prediction of
    (6.3.10), f / k^d with f the 2 N / 5 N friction and k^d 1100 N/m, within 5 %; the uncompensated
    joint friction (D.0) doubles them."""
    from runtime.scenarios import ch6
    cfg = load("strawman1", red).runs[0]
    cfg.plant["friction"] = False
    cfg.duration = 50.0
    f, _ = ch6.strawman1(red, Simulation(red, cfg).run())
    assert f["max_x_error_m"] == pytest.approx(2.0 / 1100, rel=0.05)
    assert f["max_y_error_m"] == pytest.approx(5.0 / 1100, rel=0.05)


PEG = ("environment: {peg_in_hole: {block: {origin: [0, 0, 0], stiffness: 1e4}, bore_radius: 0.01025, depth: 0.05, "
       "holes: [{name: a, center: [0, 0], chamfer_radius: 0.0185}%s], "
       "peg: {radius: %s, tip_radius: 0.003, cone_length: %s, length: 0.04, flange_radius: 0.025}}}")


@pytest.mark.parametrize("section, field", [
    ("environment: {surface: {point: [0, 0, 0], normal: [0, 0, 1], stiffness: 1, points: []}}",
     "environment.surface.points"),
    ("environment: {surface: {point: [0, 0, 0], normal: [0, 0, 1], stiffness: 1, points: [[0, 0]]}}",
     "environment.surface.points"),
    ("environment: {surface: {point: [0, 0, 0], normal: [0, 0, 1], stiffness: 1, points: [[0, 0, .nan]]}}",
     "environment.surface.points"),
    ("environment: {surface: {point: [0, 0, 0], normal: [0, 0, 1], stiffness: 1, points: "
     + str([[0, 0, 0]] * 9) + "}}", "environment.surface.points"),
    ("sensor: {noise_at: filter}", "sensor.noise_at"),
    (PEG % ("", "0.011", "0.007"), "environment.peg_in_hole.peg.radius"),
    (PEG % ("", "0.010", "0.05"), "environment.peg_in_hole.peg.cone_length"),
    (PEG % (", {name: a, center: [0.1, 0], chamfer_radius: 0.0185}", "0.010", "0.007"),
     "environment.peg_in_hole.holes[1].name"),
    (PEG % (", {name: b, center: [0.1, 0], chamfer_radius: 0.01}", "0.010", "0.007"),
     "environment.peg_in_hole.holes[1].chamfer_radius"),
    (PEG % (", {name: b, center: [0.1, 0], chamfer_radius: 0.03}", "0.010", "0.007"),
     "environment.peg_in_hole.holes[1].chamfer_radius"),
    (PEG.replace("holes: [", "holes: [{name: b, center: [0.1], chamfer_radius: 0.02}, ") % ("", "0.010", "0.007"),
     "environment.peg_in_hole.holes[0].center"),
])
def test_bad_ch6_keys_are_one_line_errors_naming_the_field(tmp_path, section, field):
    assert f": {field}: " in one_line_scenario_error(tmp_path, section)


def test_misoriented_decay_is_joint_friction_bound(red):
    """H6-5's decay: without the joints' friction the moment falls below a quarter of its peak in the
    rotation's own time, b theta / |N| (48 N m s/rad x 5 deg / ~1.2 N m = 3.5 s); with it (D.0: no
    compensation) the wrists' stick-slip makes it at least twice as slow."""
    from runtime.scenarios import ch6
    cfg = load("ch6-misoriented", red).runs[0]
    cfg.plant["friction"] = False
    free, _ = ch6.plate(red, Simulation(red, cfg).run())
    assert free["torque_below_25pct_after_s"] < 48 * np.radians(5.0) / 1.2
    cfg = load("ch6-misoriented", red).runs[0]
    stuck, _ = ch6.plate(red, Simulation(red, cfg).run())
    assert stuck["torque_below_25pct_after_s"] > 2 * free["torque_below_25pct_after_s"]

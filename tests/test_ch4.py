"""The Chapter 4 planar experiments (THESIS-SPEC C.6, issue 10): each scenario run by `rdm simulate`'s
runner, its acceptance figure asserted on the measured run (summary.json and the log)."""
from __future__ import annotations

import numpy as np
import pytest

from runtime.scenarios import run_scenario

DEG = np.pi / 180


def _main_task_held(entry, force_n=1.0, position_m=1e-3):
    """After each segment's first 0.5 s the force error stays below force_n and the position error
    below position_m (both variants of S4-1..S4-3: the main task is kept)."""
    for seg in entry["segment_errors"]:
        assert seg["max_force_error_n"] < force_n, seg
        assert seg["max_position_error_m"] < position_m, seg


def test_jla_s4_1(runs):
    """S4-1: without JLA q3 goes below -100 deg; with JLA (limit -80 deg) it stays at or above -80 deg
    (within 0.01 deg: the JLA row is a weighted least-squares task, not a hard constraint); the force
    (-100 N) and the position are tracked in both."""
    summary, _ = runs("ch4-jla")
    off, on = summary["runs"]["jla_off"], summary["runs"]["jla_on"]
    assert off["q_min_deg"][2] < -100.0
    assert on["q_min_deg"][2] >= -80.01
    for entry in (off, on):
        assert entry["fault"] is None
        _main_task_held(entry)


def test_soca_s4_2(runs):
    """S4-2: without the collision rows the arm runs into the disc (gap < 0); with them the gap stays
    positive and the main task is kept."""
    summary, logs = runs("ch4-soca")
    off, on = summary["runs"]["soca_off"], summary["runs"]["soca_on"]
    assert off["min_distance_m"] < -0.02 and off["collision_steps"] > 0
    assert on["min_distance_m"] > 0.0 and on["collision_steps"] == 0
    assert np.min(logs["soca_on"]["gap_min"]) == pytest.approx(on["min_distance_m"])
    for entry in (off, on):
        _main_task_held(entry)


def test_moca_s4_3(runs):
    """S4-3: the tip held at X_c with -100 N; the arm stands still (|qd| < 1e-3 rad/s) from 0.5 s until
    the disc comes within the rows' range (gap < SOI - radius = 0.12 m), then evades: collision without
    the rows, none with them, force and position kept."""
    summary, logs = runs("ch4-moca")
    off, on = summary["runs"]["moca_off"], summary["runs"]["moca_on"]
    assert off["min_distance_m"] < -0.02 and on["min_distance_m"] > 0.0
    L = logs["moca_on"]
    t, qd, gap = L["t"], np.linalg.norm(L["qd"], axis=1), L["gap_min"]
    active = t[np.nonzero(gap < 0.12)[0][0]]
    assert 1.0 < active < 4.0
    still = (t > 0.5) & (t < active)
    assert np.max(qd[still]) < 1e-3
    assert np.max(qd[t > active]) > 0.1             # the evasive self-motion
    for entry in (off, on):
        _main_task_held(entry)


def test_compatibility_s4_4(runs):
    """S4-4: with the compatibility task alpha^2 along Y rises (by > 10 %) and the final configuration
    is a maximum of alpha^2 over the self-motion (checked independently: closed-form planar inverse
    kinematics at the same tip point, tool angle +-2 deg, gives a smaller alpha^2 on both sides); the
    joint-torque norm falls (by > half); without the task alpha^2 stays put; -100 N held."""
    from runtime.scenarios import load_robot
    from runtime.scenarios import HERE
    summary, logs = runs("ch4-compatibility")
    off, on = summary["runs"]["compat_off"], summary["runs"]["compat_on"]
    assert on["alpha2_final"] > 1.1 * on["alpha2_initial"]
    assert abs(off["alpha2_final"] - off["alpha2_initial"]) < 0.01 * off["alpha2_initial"]
    assert on["torque_norm_final_nm"] < 0.5 * off["torque_norm_final_nm"]
    robot = load_robot(HERE / "robots" / "planar3_ch4.yaml")
    q = logs["compat_on"]["q"][-1]
    p, _ = robot.forward_kinematics(q)
    l1, l2, l3 = 0.75, 0.75, 0.5

    def alpha2(phi):
        wx, wy = p[0] - l3 * np.cos(phi), p[1] - l3 * np.sin(phi)
        q2 = -np.arccos((wx * wx + wy * wy - l1 * l1 - l2 * l2) / (2 * l1 * l2))   # elbow up, as the run
        q1 = np.arctan2(wy, wx) - np.arctan2(l2 * np.sin(q2), l1 + l2 * np.cos(q2))
        J = np.array([[l1 * np.cos(q1) + l2 * np.cos(q1 + q2) + l3 * np.cos(phi),
                       l2 * np.cos(q1 + q2) + l3 * np.cos(phi), l3 * np.cos(phi)]])       # d y / d q
        return 1.0 / float((J @ J.T)[0, 0])
    phi = float(np.sum(q))
    assert alpha2(phi) == pytest.approx(on["alpha2_final"], rel=1e-9)
    assert alpha2(phi - 2 * DEG) < alpha2(phi) > alpha2(phi + 2 * DEG)
    for entry in (off, on):
        _main_task_held(entry)


def test_null_space_measure_against_the_planar_closed_form(runs):
    """ch4.null_space's |N_e^T qd| (SVD of the active main-task rows) equals the planar closed form:
    N_e = the cross product of the two rows of the tip's x-y Jacobian, normalised (THESIS-SPEC B.1)."""
    from types import SimpleNamespace

    from runtime.scenarios import HERE, ch4, load_robot
    _, logs = runs("ch4-moca")
    robot = load_robot(HERE / "robots" / "planar3_ch4.yaml")
    L = {k: v[::200] for k, v in logs["moca_on"].items() if k in ("t", "q", "qd")}
    rate = []
    for q, qd in zip(L["q"], L["qd"]):
        J = robot.jacobian(q)[:2]
        n = np.cross(J[0], J[1])
        rate.append(abs(n @ qd) / np.linalg.norm(n))
    run = SimpleNamespace(log=L, t=L["t"], config=SimpleNamespace(
        controller={"wp": np.array([1000.0, 1000.0, 0.0]), "wo": np.zeros(3)}))
    _, series = ch4.null_space(robot, run)
    assert max(rate) > 0.1
    assert np.allclose(series["|N_e^T qd| [rad/s]"], rate, atol=1e-12)


@pytest.mark.parametrize("text, field", [
    ("measure: [joints, wobble]\n", "measure"),
    ("measure: joints\n", "measure"),
    ("robot: no-such-robot.yaml\n", "robot"),
    ("robot: 7\n", "robot"),
])
def test_runner_keys_bad_input(tmp_path, text, field):
    """A bad `measure:` or `robot:` is a one-line error naming the field, before anything is written."""
    from rdm.errors import RdmInputError
    from runtime.scenarios import HERE
    src = (HERE / "ch4-jla.yaml").read_text()
    src = "\n".join(l for l in src.splitlines() if not l.startswith(("measure:", "robot:", "task:")))
    p = tmp_path / "bad.yaml"
    p.write_text(src + f"\ntask: {HERE / 'ch4-slide.pptf'}\nrobot: {HERE / 'robots' / 'planar3_ch4.yaml'}\n"
                 if field == "measure" else src + f"\ntask: {HERE / 'ch4-slide.pptf'}\n")
    p.write_text(p.read_text() + text)
    with pytest.raises(RdmInputError) as e:
        run_scenario(str(p), out=tmp_path / "out", quiet=True)
    assert field in e.value.field and "\n" not in str(e.value)
    assert not (tmp_path / "out").exists()


def test_force_task_s4_5(runs):
    """S4-5: the tip holds -100 N on the floor while joint 3 reaches the ceiling and pushes +100 N
    along Y_c1 (force_n -100 along the ceiling's outward normal, within 1 N at the end); in free
    motion it approaches no faster than the bound |F^d| / b^d of (4.2.24-4.2.26)."""
    summary, _ = runs("ch4-force-task")
    e = summary["runs"]["default"]
    assert e["fault"] is None
    assert e["contact2_first_contact_s"] is not None
    assert e["contact2_force_final_n"] == pytest.approx(-100.0, abs=1.0)
    assert e["contact2_max_approach_speed_m_s"] <= e["contact2_speed_bound_m_s"]
    assert e["contact2_max_approach_speed_m_s"] > 0.5 * e["contact2_speed_bound_m_s"]   # the bound is what limits
    _main_task_held(e)


def test_self_motion_s4_6(runs):
    """S4-6: both schemes evade the disc without collision and keep the main task; after the disc has
    cleared, the null-space joint rate of C.2 stays (> 0.1 rad/s) and C.4 damps it (< 1e-6 rad/s)."""
    summary, _ = runs("ch4-self-motion")
    ahic, stab = summary["runs"]["ahic"], summary["runs"]["stabilised"]
    for entry in (ahic, stab):
        assert entry["fault"] is None and entry["min_distance_m"] > 0.0
        assert entry["null_space_rate_max"] > 0.3                  # both evaded through the null space
        _main_task_held(entry)
    assert ahic["null_space_rate_final"] > 0.1
    assert stab["null_space_rate_final"] < 1e-6


def test_adaptive_s4_7(runs):
    """S4-7: the adaptive AHIC with the q3 task holds q3 at -85 deg (within 0.05 deg over the last
    second); without it q3 stays where the arm leaves it (> 10 deg away); position and force errors
    converge (final < 1e-4 m, < 0.01 N) from parameters 30 % off."""
    summary, logs = runs("ch4-adaptive")
    on, off = summary["runs"]["task_on"], summary["runs"]["task_off"]
    L = logs["task_on"]
    q3 = L["q"][:, 2][L["t"] > L["t"][-1] - 1.0] / DEG
    assert np.max(np.abs(q3 + 85.0)) < 0.05
    assert abs(logs["task_off"]["q"][-1, 2] / DEG + 85.0) > 10.0
    for entry in (on, off):
        assert entry["fault"] is None
        seg = entry["segment_errors"][0]
        assert seg["final_position_error_m"] < 1e-4 and seg["final_force_error_n"] < 0.01
        assert entry["s_norm_final"] < 1e-4
        assert entry["parameter_error_initial"] > 1.0            # it started wrong


def test_adaptive_noise_s4_8(runs):
    """S4-8: +-15 N uniform noise on the measured force: the force error grows markedly (RMS over
    2-3 s over 100x the noise-free run's) while the position error stays small (RMS below 2 mm)."""
    _, logs = runs("ch4-adaptive-noise")
    rms = {}
    for v, L in logs.items():
        m = (L["t"] > 2.0) & (L["t"] < 3.0)
        rms[v] = (np.sqrt(np.mean((L["F"][m, 1] + 100.0) ** 2)), np.sqrt(np.mean((L["P"][m, 0] - L["Pd"][m, 0]) ** 2)))
    assert rms["noise"][0] > 100 * rms["exact_force"][0] and rms["noise"][0] > 0.5
    assert rms["noise"][1] < 2e-3

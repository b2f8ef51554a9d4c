"""ch2-jla (thesis Figs 2.7-2.9, THESIS-SPEC B.4 / F E2-1..E2-5): the planar arm's joint-limit avoidance
study, its acceptance figures asserted on the measured numbers of summary.json, and its outputs."""
import json
import math

import numpy as np
import pytest

import rdm
from rdm import yamlsafe
from rdm.errors import RdmInputError
from runtime.scenarios import ch3, resolve, scenario_robot

VARIANTS = ["none", "inequality", "opt-p2", "opt-p4", "opt-p6"]


@pytest.fixture(scope="module")
def robot():
    return rdm.load("planar3")


@pytest.fixture(scope="module")
def study(robot):
    sc = ch3.parse(document(), robot)
    runs, _, summary = ch3.simulate(sc, robot)
    return sc, runs, summary["runs"]


def document(path=None):
    """The scenario document without its `robot:` key (read by runtime.scenarios)."""
    path = path or resolve("ch2-jla")
    return scenario_robot(yamlsafe.load(path), path.parent)[1]


def psi(q, robot, p):
    lo, hi = np.array(robot.model.lower), np.array(robot.model.upper)
    return float(np.sum(np.abs((q - (lo + hi) / 2) / (hi - lo)) ** p))


def test_variants_and_fields(study):
    sc, runs, s = study
    assert list(s) == VARIANTS == list(runs)
    for e in s.values():
        assert len(e["joint_margin_min_deg"]) == 3 and e["fault"] is None
        assert e["min_margin_deg"] == min(e["joint_margin_min_deg"])


def test_without_jla_q3_violates_its_minimum(study):
    """E2-1: q3 passes -75 deg (measured -85.9 deg), q1 and q2 stay inside their limits."""
    e = study[2]["none"]
    assert e["q_min_deg"][2] < -80.0
    assert e["joint_margin_min_deg"][0] > 10 and e["joint_margin_min_deg"][1] > 10


def test_inequality_holds_q3_at_its_limit(study):
    """E2-2 (W_0 100, W_v 5, W_e 10, tau 5 deg): q3 is held at -75 deg; the row Z^d = q_m at W_0 / 2
    against the main task settles 0.09 deg past it (the least-squares compromise of a finite W_0)."""
    e = study[2]["inequality"]
    assert -0.15 < e["joint_margin_min_deg"][2] < 0.0 and e["min_margin_joint"] == 3
    assert min(e["joint_margin_min_deg"][:2]) > 5.0


def test_optimisation_keeps_every_joint_inside(study):
    """E2-3, E2-4, E2-5: no violation with p = 2, 4, 6; p = 2 lets q3 into its 5 deg buffer (0.7 deg
    from the limit); p = 4 keeps q3 furthest (4.9 deg; p = 6 3.5 deg); the smallest margin over the
    joints is p = 4's 3.4 deg (q2) and p = 6's 3.5 deg, both well above p = 2's 0.7 deg."""
    s = study[2]
    margins = {v: s[v]["joint_margin_min_deg"] for v in ("opt-p2", "opt-p4", "opt-p6")}
    assert all(min(m) > 0 for m in margins.values())
    assert margins["opt-p2"][2] < 5.0
    assert margins["opt-p4"][2] > margins["opt-p6"][2] > margins["opt-p2"][2] + 2.0
    assert min(min(margins["opt-p4"]), min(margins["opt-p6"])) > min(margins["opt-p2"]) + 2.0


L = (0.75, 0.75, 0.5)


def self_motion(x, y, phi, elbow):
    """q with the tip at (x, y), tool angle phi and the elbow's sign (None if out of reach)."""
    wx, wy = x - L[2] * math.cos(phi), y - L[2] * math.sin(phi)
    c2 = (wx * wx + wy * wy - L[0] ** 2 - L[1] ** 2) / (2 * L[0] * L[1])
    if abs(c2) > 1:
        return None
    q2 = elbow * math.acos(c2)
    q1 = math.atan2(wy, wx) - math.atan2(L[1] * math.sin(q2), L[0] + L[1] * math.cos(q2))
    return np.array([q1, q2, phi - q1 - q2])


def test_each_optimisation_ends_at_the_minimum_of_its_objective(study, robot):
    """After the hold, opt-pN's configuration minimises psi_p over the self-motion manifold of its tip
    (a 0.1 mrad grid of the tool angle, closed-form inverse kinematics: to 0.2 %), and psi_p there is
    below `none`'s; the summary's opt_index_end is that psi."""
    _, runs, s = study
    for p in (2, 4, 6):
        log = runs[f"opt-p{p}"].log
        q, tip = log["q"][-1], log["P"][-1]
        grid = (self_motion(tip[0], tip[1], phi, np.sign(q[1])) for phi in np.linspace(-math.pi, math.pi, 62832))
        best = min(psi(x, robot, p) for x in grid if x is not None)
        assert best <= psi(q, robot, p) < best * 1.002
        assert psi(q, robot, p) < psi(runs["none"].log["q"][-1], robot, p)
        assert s[f"opt-p{p}"]["opt_index_end"] == pytest.approx(psi(q, robot, p), rel=1e-12)


def test_the_tip_is_tracked_in_every_variant(study):
    """The 0.31 m line in 5 s: at most 18 mm behind (W_v = 5 against W_e = 10 with K_pp = 10 1/s), below
    1 mm after the 1 s hold."""
    for v, e in study[2].items():
        assert e["max_position_error_m"] < 0.02 and e["final_position_error_m"] < 1e-3, v


def test_outputs_and_a_bad_setting(robot, tmp_path):
    ch3.run_scenario(document(), tmp_path, robot, True, 0.0)
    names = {p.name for p in tmp_path.iterdir()}
    assert {"summary.json", "ch2-jla.png", "ch2-jla_joints.png", "ch2-jla_margins.png", "ch2-jla_snapshots.png",
            "replay.html"} | {f"log_{v}.npz" for v in VARIANTS} <= names
    assert list(json.loads((tmp_path / "summary.json").read_text())["runs"]) == VARIANTS
    bad = tmp_path / "bad.yaml"
    bad.write_text(resolve("ch2-jla").read_text().replace("opt: jla-p, opt_p: 2", "opt: jla-q, opt_p: 2"))
    with pytest.raises(RdmInputError) as err:
        ch3.parse(document(bad), robot)
    assert "opt" in str(err.value) and "\n" not in str(err.value)

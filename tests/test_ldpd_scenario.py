"""ch5-ldpd (THESIS-SPEC E.2, Figures 5.17-5.19): the LDPD joint controller on REDIESTRO's full plant,
its acceptance figures asserted on the measured runs."""
from __future__ import annotations

import copy

import numpy as np
import pytest

from runtime.loop import Simulation
from runtime.scenarios import load, run_scenario

DEG = np.pi / 180


@pytest.fixture(scope="module")
def summary(tmp_path_factory):
    out = tmp_path_factory.mktemp("ch5-ldpd")
    s = run_scenario("ch5-ldpd", out=out, quiet=True)
    assert (out / "ch5-ldpd_measures.png").is_file()
    return s["runs"]


def test_exact_friction_model_tracks(summary):
    """S5-L1: with f^ = f joint 2's tracking error stays small (RMS < 0.5 deg) and ends below 0.5 deg
    (what is left is held by stiction: the compensation acts on a measured rate only)."""
    e = summary["exact"]
    assert e["fault"] is None
    assert e["joint_error_rms_deg"][1] < 0.5 and abs(e["joint2_error_final_deg"]) < 0.5


def test_overestimated_friction_degrades(summary):
    """S5-L2: f^ = 1.3 f degrades joint 2's tracking: RMS and final error over 3x the exact run's."""
    e, d = summary["exact"], summary["friction-1.3"]
    assert d["joint_error_rms_deg"][1] > 3 * e["joint_error_rms_deg"][1]
    assert abs(d["joint2_error_final_deg"]) > 3 * abs(e["joint2_error_final_deg"])


def test_higher_gains_reduce_the_degradation(summary):
    """The thesis' conclusion of S5-L2/H5-L3: raising the gains (Kp 100, Kv 20) with the same f^ = 1.3 f
    brings joint 2's RMS error below half the exact run's at Kp 10, Kv 6.3."""
    assert summary["higher-gains"]["joint_error_rms_deg"][1] < 0.5 * summary["exact"]["joint_error_rms_deg"][1]


def test_without_friction_the_linearisation_is_exact(red):
    """Independent of the friction model: the rigid plant without friction, DAC and encoder quantisation,
    and no compensation, leaves the decoupled error dynamics e'' + Kv e' + Kp e = 0 with e(0) = 0, so
    the error stays at the 200 Hz zero-order hold's level (< 0.02 deg, 40x below the exact run's with
    friction)."""
    cfg = copy.deepcopy(load("ch5-ldpd", red).runs[0])
    cfg.plant.update(friction=False, actuators=False, encoders=False)
    cfg.controller["friction_compensation"] = False
    res = Simulation(red, cfg).run()
    assert res.fault is None
    e = (res.log["q_d"] - res.log["q"]) / DEG
    assert np.max(np.abs(e)) < 0.02
    assert np.max(np.abs(res.log["q_d"][-1] - res.log["q_d"][0])) < 1e-12     # back where it started
    assert np.max(np.abs(res.log["q_d"][len(res.t) // 2 - 100] - res.log["q_d"][0])) > 15 * DEG

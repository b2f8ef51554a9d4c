"""Strawman Task II, peg in the hole (THESIS-SPEC D.7, H6-7, issue 12): the peg/hole contact (rt.c's
peg_wrench) against wrenches worked out by hand from the geometry, and the task's acceptance figures on
the measured run."""
from __future__ import annotations

import json
import numpy as np
import pytest

from runtime.loop import Simulation
from runtime.scenarios import load, run_scenario

K = 1e4                    # N/m per contact (strawman2.yaml)
DOWN = np.array([[0, 1, 0], [0, 0, -1], [-1, 0, 0]], float)    # tool x (the peg) along -z


@pytest.fixture(scope="module")
def peg(red):
    """A Simulation of strawman2 with the block at the base origin, axes of the base, no friction or
    damping; wrench(tip) -> the wrench the robot exerts (about the tip, base axes) with the peg vertical."""
    sim = Simulation(red, load("strawman2", red).runs[0])
    s = sim.s
    s.ph_R, s.ph_o, s.ph_c, s.ph_mu = list(np.eye(3).ravel()), [0.0, 0.0, 0.0], 0.0, 0.0
    assert (s.ph_nh, s.ph_rh, s.ph_rc[0], s.ph_tip, s.ph_rp, s.ph_cone, s.ph_len, s.ph_rf, s.ph_k) == \
        (2, 0.01025, 0.0185, 0.003, 0.010, 0.007, 0.040, 0.025, K)
    s.ph_xy[0:4] = [0.0, 0.0, 0.0, 0.08]

    def wrench(tip, R=DOWN):
        Fb = np.zeros(6)
        args = [sim.ptr(np.ascontiguousarray(a, float)) for a in (tip, np.ravel(R), np.zeros(3), np.zeros(3))]
        sim.core.lib.rt_contact_wrench(s, 0.0, *args, sim.ptr(Fb))
        return Fb
    return wrench


def test_centred_in_the_bore_is_free(peg):
    """Centred, 20 mm in: 0.25 mm radial clearance, no contact; above the block: none."""
    assert np.all(peg([0.0, 0.0, -0.020]) == 0.0)
    assert np.all(peg([0.03, 0.0, 0.001]) == 0.0)


def test_against_the_bore_wall(peg):
    """Shifted 0.5 mm along x, the tip 25 mm in: the rings at full radius well below the chamfer (its
    foot 18.5 - 10.25 = 8.25 mm deep; the stations 7 + 33 j / 7 mm above the tip, j = 0, 1, 2: 18,
    13.3 and 8.6 mm deep, the last 0.32 mm under the foot, nearer the bore than the chamfer) each press
    0.25 mm into the wall: 3 k 0.25 mm = 7.5 N along +x; moment about the tip (r = (rho, 0, s) x f)
    2.5 N (s_0 + s_1 + s_2) about +y."""
    W = peg([0.0005, 0.0, -0.025])
    s = 0.007 + 0.033 / 7 * np.arange(3)
    np.testing.assert_allclose(W, [7.5, 0, 0, 0, 2.5 * s.sum(), 0], atol=1e-9)


def test_cone_on_the_chamfer(peg):
    """12 mm off the axis of hole 1 (chamfer 45 deg from 18.5 mm), the tip 4 mm below the top: the tip
    ring's edge (r 15 mm, z -4 mm) and the cone's middle ring (r 18.5 mm, z -0.5 mm) are each
    (r - z - 18.5 mm) / sqrt 2 = 0.354 mm into the chamfer, whose normal is (-1, 0, 1) / sqrt 2 (toward
    the axis, up): the robot exerts 2 k 0.354 mm along (1, 0, -1) / sqrt 2, 5 N in x, -5 N in z;
    moment (r_x, 0, r_z) x (f, 0, -f) = f (r_x + r_z) about +y, f = 2.5 N, r = (3, 0, 0) and (6.5, 0,
    3.5) mm: 2.5 N (3 + 10) mm."""
    W = peg([0.012, 0.0, -0.004])
    np.testing.assert_allclose(W, [5.0, 0, -5.0, 0, 2.5 * 0.013, 0], atol=1e-9)


def test_tip_and_flange_on_the_top(peg):
    """25 mm off the axis, 1 mm into the top: the tip ring's edge carries k 1 mm = 10 N (down, moment
    10 N x 3 mm about +y); centred and seated 1 mm below the flange height: the 8 rim points carry
    8 k 1 mm = 80 N, no moment (the rim is symmetric)."""
    np.testing.assert_allclose(peg([0.025, 0.0, -0.001]), [0, 0, -10.0, 0, 0.03, 0], atol=1e-9)
    np.testing.assert_allclose(peg([0.0, 0.0, -0.041]), [0, 0, -80.0, 0, 0, 0], atol=1e-9)


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("strawman2")
    summary = run_scenario("strawman2", out=out, quiet=True)
    assert json.loads((out / "summary.json").read_text())["holes"] == summary["holes"]
    assert (out / "strawman2.png").is_file() and (out / "strawman2_measures.png").is_file()
    return summary


def test_strawman2_h6_7(run):
    """H6-7 (Figs 6.20, 6.21): both holes, inserted and removed with no manual correction; each seats at
    -8 N (within 0.5 N) with the block's 5 mm (hole 1: 2 mm x, 5 mm y) misplacement corrected by the
    lateral compliance (4-6.5 mm); minimal moments (< 0.05 N m) and lateral forces (< 0.5 N) at the
    end of the insertion; hole 1 seated before the thesis' ~50 s."""
    assert all(e["fault"] is None for e in run["runs"].values())
    assert run["holes"] == run["runs"]["nominal"]["holes"]
    holes = {h["name"]: h for h in run["holes"]}
    assert list(holes) == ["hole1", "hole2"]
    for h in holes.values():
        assert h["success"] and h["seated"] and h["removed"]
        assert h["seating_force_n"] == pytest.approx(-8.0, abs=0.5)
        assert 4e-3 < h["lateral_correction_m"] < 6.5e-3
        assert h["offset_from_axis_m"] < 0.25e-3 + 1e-4
        assert h["final_torque_nm"] < 0.05 and h["final_lateral_force_n"] < 0.5
        assert h["peak_force_n"] > 8.0 and h["peak_torque_nm"] > 0.1
    assert holes["hole1"]["seated_s"] < 50.0
    assert holes["hole1"]["lateral_correction_xy_m"][1] == pytest.approx(0.005, abs=0.5e-3)


def test_strawman2_misoriented_holes(run):
    """The thesis' misoriented-holes variant (~5 deg error on the holes' axes): both holes still seat
    and come out, the moment at the end of each insertion small (< 0.2 N m)."""
    for h in run["runs"]["misoriented-holes"]["holes"]:
        assert h["success"], h
        assert h["final_torque_nm"] < 0.2 and h["seating_force_n"] == pytest.approx(-8.0, abs=0.5)

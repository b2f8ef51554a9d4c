"""Collision rows in the modified AHIC (rt.c rr_solve + ca.c ca_rows, level 1): the force-avoidance
scenario (Table 5-3's force task with a sphere pressing on the elbow), how the rows enter the RR (the
normal equations of the weighted least squares, checked against rows and matrices computed apart),
that without rows the loop is the Table 5-3 run bit for bit, and the scenario keys' errors."""
from __future__ import annotations

import copy

import numpy as np
import pytest

from rdm.errors import RdmInputError
from runtime.loop import Simulation, collision_summary
from runtime.metrics import segment_stats
from runtime.scenarios import load, run_runs

SHARED = ("t", "seg", "nstuck", "q", "qd", "qm", "qdm", "tau_cmd", "tau", "qdd_t", "P", "Pd", "Pt", "eo", "F",
          "Fm", "q_ref")


@pytest.fixture(scope="module")
def runs(red):
    sc = load("force-avoidance", red)
    return {r.name: r for r in run_runs(sc, red)}


def _contact(res):
    return [s for s in segment_stats(res) if s["desired_force_n"] is not None]


def _end_force(res, seg, window=0.5):
    m = (res.t >= seg["end_s"] - window) & (res.t < seg["end_s"])
    return res.log["F"][m, 2].mean()


def test_without_rows_the_ball_overlaps_the_elbow(runs):
    off = runs["ca_off"]
    cs = collision_summary(off)
    assert off.fault is None and cs["max_active_rows"] == 0
    assert cs["min_distance_m"] < -0.04 and cs["collision_steps"] > len(off.t) / 2
    assert cs["closest_pair"].startswith("link4/") and cs["closest_pair"].endswith(" - ball")


def test_with_rows_no_overlap_and_the_forces_kept(runs):
    """ca_on: every gap >= 0 at every instant; the force each contact segment ends on within 2 N of
    ca_off's (mean of its last 0.5 s; the task's 2 N band) and each segment's mean within 3 N (the
    evasion delays the first contact by ~0.2 s: the 60 N segment's transient shifts)."""
    on, off = runs["ca_on"], runs["ca_off"]
    cs = collision_summary(on)
    assert on.fault is None and cs["collision_steps"] == 0 and np.all(on.log["gap_min"] >= 0)
    assert cs["max_active_rows"] >= 1
    for s_on, s_off in zip(_contact(on), _contact(off)):
        assert abs(_end_force(on, s_on) - _end_force(off, s_off)) < 2.0, s_on
        assert abs(s_on["mean_force_n"] - s_off["mean_force_n"]) < 3.0, s_on
    assert np.max(np.linalg.norm(on.log["q"][-1:] - off.log["q"][-1:])) > 0.1     # another arm posture


def test_on_the_kinematic_plant_the_rows_leave_the_forces_alone(red):
    """The same runs on the ideal plant (double integrators, Figure 5.4: no friction, no dynamics error):
    the evasion is pure self-motion, every contact segment's mean force within 0.3 N of ca_off's and of
    the set-point's 2 N band -- the differences of the dynamic run are Table B-5's stiction."""
    sc = load("force-avoidance", red)
    for cfg in sc.runs:
        cfg.plant["model"] = "kinematic"
    res = {r.name: r for r in run_runs(sc, red)}
    on, off = res["ca_on"], res["ca_off"]
    assert collision_summary(on)["collision_steps"] == 0 and collision_summary(off)["collision_steps"] > 0
    for s_on, s_off in zip(_contact(on), _contact(off)):
        assert abs(s_on["mean_force_n"] - s_off["mean_force_n"]) < 0.3, s_on
        assert abs(s_on["mean_force_n"] - s_on["desired_force_n"]) < 2.0, s_on


def test_without_rows_the_loop_is_table5_3_bit_for_bit(red, runs):
    """The collision model attached but no row active (ca_off) leaves the RR untouched: every column of
    the log equals the Table 5-3 run's (no collision model, rt_sim.ca = NULL) exactly, and that run
    still holds Table 5-3's 60.5 / 83.6 / 39.6 N."""
    ref = next(r for r in run_runs(load("table5-3", red), red) if r.name == "modified")
    off = runs["ca_off"]
    for k in SHARED:
        assert np.array_equal(ref.log[k], off.log[k]), k
    assert np.all(np.isnan(ref.log["gap_min"])) and not np.any(ref.log["n_active"])
    means = [round(s["mean_force_n"], 1) for s in _contact(ref) if s["desired_force_n"] > 0]
    assert means == [60.5, 83.6, 39.6]


def test_rows_enter_the_rr_as_weighted_least_squares(red, runs):
    """One controller step with and without rows at a state where they are active (t = 4 s of ca_on).
    The RR solves (A0 + sum w J^T J) qdd1 = b0 + sum w J^T z and A0 qdd0 = b0, so
    A0 (qdd1 - qdd0) = sum_r w_r J_r^T (z_r - J_r qdd1), with A0 = the main task's J^T W J (generated
    rr_products) + W_v + the JLA weights, and the rows (J, w, z) from ca_rows at level 1."""
    on = runs["ca_on"]
    k = int(np.searchsorted(on.t, 4.0))
    assert on.log["n_active"][k] >= 1
    t, qm, qdm = on.t[k], on.log["qm"][k], on.log["qdm"][k]
    cfg = copy.deepcopy(on.config)
    qdd = {}
    for rows in (True, False):
        sim = Simulation(red, cfg)
        if not rows:
            sim.s.ca = sim.core.ffi.NULL
        tau = np.zeros(7)
        assert sim.core.lib.rt_ctrl_step(sim.s, t, 0.0, sim.ptr(qm.copy()), sim.ptr(qdm.copy()),
                                         sim.ptr(np.zeros(6)), sim.ptr(tau)) == 0
        qdd[rows] = np.array(list(sim.s.c_qdd))
        if rows:
            J, w, z = sim.avoidance.rows(t, qm, qdm, level=1)
            s, lib, ffi = sim.s, sim.core.lib, sim.core.ffi
    assert len(w) >= 1 and np.linalg.norm(qdd[True] - qdd[False]) > 1e-3
    seg = on.plan.table[int(on.log["seg"][k])]
    wp = np.array(list(s.wp)) * (seg[2] > 0.5)
    wo = np.array(list(s.wo)) * (seg[3] > 0.5)
    A0, _ = red.rr_products(qm, wp, wo, np.zeros(3), np.zeros(3))
    A0 = np.array(A0) + np.diag(list(s.wv))
    qlim = ffi.new("double *")
    for i in range(7):
        A0[i, i] += lib.ca_jla_weight(s.jl_lo[i], s.jl_hi[i], s.jl_buf, s.jl_w0, qm[i], qlim)
    lhs = A0 @ (qdd[True] - qdd[False])
    rhs = sum(wr * Jr * (zr - Jr @ qdd[True]) for Jr, wr, zr in zip(J, w, z))
    np.testing.assert_allclose(lhs, rhs, rtol=1e-8, atol=1e-8 * np.abs(rhs).max())


@pytest.mark.parametrize("edit, where, problem", [
    ("avoidance: {wc: -1}", "avoidance.wc", "must be >= 0"),
    ("avoidance: {wcc: 1}", "avoidance.wcc", "unknown setting"),
    ("avoidance: {wc_mode: spring}", "avoidance.wc_mode", "must be one of"),
    ("obstacles: [{name: b, sphere: {center: [0, 0, 1], radius: 0.1}, soi: 0.05}]", "obstacles[0].soi",
     "must be >= radius"),
    ("obstacles: {ball: 1}", "obstacles", "expected a list"),
])
def test_scenario_keys_are_checked_one_line(red, tmp_path, edit, where, problem):
    from runtime.scenarios import HERE
    text = (HERE / "table5-3.yaml").read_text().replace("task: table5-3.pptf", f"task: {HERE / 'table5-3.pptf'}")
    path = tmp_path / "s.yaml"
    path.write_text(text + edit + "\n")
    with pytest.raises(RdmInputError) as ei:
        load(str(path), red)
    msg = str(ei.value)
    assert where in msg and problem in msg and "line " in msg and "\n" not in msg


def test_summary_json_carries_the_collision_fields(red, runs):
    from runtime.scenarios import load as load_scenario, summarise
    summary, _ = summarise(load_scenario("force-avoidance", red), list(runs.values()))
    off, on = summary["runs"]["ca_off"], summary["runs"]["ca_on"]
    assert off["collision_steps"] > 0 and off["min_distance_m"] < 0 and "ball" in off["closest_pair"]
    assert on["collision_steps"] == 0 and on["min_distance_m"] > 0
    plain, _ = summarise(load_scenario("table5-3", red), run_runs(load_scenario("table5-3", red), red))
    assert "min_distance_m" not in plain["runs"]["modified"]      # no collision model in that task


def test_the_rows_run_in_a_deployment_build_of_the_loop(red, runs):
    cfg = next(c for c in load("force-avoidance", red).runs if c.name == "ca_on")
    fast = Simulation(red, cfg, cflags=["-O2", "-ffast-math"]).run()
    assert fast.fault is None and collision_summary(fast)["collision_steps"] == 0
    np.testing.assert_allclose(fast.log["q"], runs["ca_on"].log["q"], atol=1e-6)

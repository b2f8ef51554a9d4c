"""The Chapter 3 experiments (runtime/scenarios/ch3-*.yaml, runtime/scenarios/ch3.py).

Every scenario is simulated once (module fixture, without the plots: about a second in all); one is
run end to end through `rdm simulate` for its files. Asserted: the variant names and summary fields of
the issue, the acceptance figures that are ours to meet (no overlap with CA on and some with it off,
q4 >= 80 deg with JLA and < 75 deg without, no collision with Colbaugh's W_c, Cond_max larger with
W_v = I than with 20 I), and the minimum distance checked independently by coal on the logged
configuration at the closest instant.
"""
from __future__ import annotations

import json

import numpy as np
import pytest

import rdm
from rdm import cli, yamlsafe
from runtime.avoidance import place_primitives
from runtime.scenarios import available, ch3, resolve
from test_geometry import coal_distance

VARIANTS = {"ch3-tracking": ["position-only", "orientation-only"], "ch3-conditioning": ["wv=1", "wv=20"],
            "ch3-robustness": ["fixed", "time-varying"], "ch3-jla": ["jla_off", "jla_on"],
            "ch3-moca": ["wc=1", "wc=100", "wc=1000", "colbaugh"],
            "ch3-static-spheres": ["ca_off", "ca_on"], "ch3-moving-sphere": ["ca_off", "ca_on"],
            "ch3-opening": ["ca_off", "ca_on"]}
H3 = ("ch3-static-spheres", "ch3-moving-sphere", "ch3-opening")
NUMBERS = ("min_distance_m", "max_position_error_m", "max_orientation_error_rad", "cond_max", "peak_joint_accel",
           "sim_time_s", "wall_time_s")


@pytest.fixture(scope="module")
def robot():
    return rdm.load("rediestro")


@pytest.fixture(scope="module")
def results(robot):
    out = {}
    for name in VARIANTS:
        sc = ch3.parse(yamlsafe.load(resolve(name)), robot)
        out[name] = (sc, *ch3.simulate(sc, robot))
    return out


def test_available_and_variant_names(results):
    assert set(VARIANTS) <= set(available())
    for name, (sc, runs, tracks, summary) in results.items():
        assert summary["scenario"] == name
        assert list(summary["runs"]) == VARIANTS[name] == list(runs)
        assert set(tracks) == (set(runs) if name in H3 else set())


def test_summary_fields_present_and_typed(results, robot):
    for name, (_, _, _, summary) in results.items():
        for vname, e in summary["runs"].items():
            where = f"{name}/{vname}"
            for key in NUMBERS:
                assert isinstance(e[key], float) and np.isfinite(e[key]), (where, key)
            assert isinstance(e["closest_pair"], str) and " - " in e["closest_pair"], where
            assert isinstance(e["collision_steps"], int) and e["collision_steps"] >= 0, where
            for key in ("q_min_deg", "q_max_deg"):
                assert len(e[key]) == robot.dof and all(isinstance(x, float) for x in e[key]), (where, key)
            assert all(lo <= hi for lo, hi in zip(e["q_min_deg"], e["q_max_deg"])), where
            assert e["fault"] is None, where
            if name in H3:
                assert isinstance(e["pid_lag_s"], float), where
                assert len(e["final_joint_error_deg"]) == robot.dof, where
            else:
                assert "pid_lag_s" not in e, where


def test_collision_avoidance_acceptance(results):
    for name in H3:
        runs = results[name][3]["runs"]
        assert runs["ca_off"]["collision_steps"] > 0, name
        assert runs["ca_on"]["collision_steps"] == 0 and runs["ca_on"]["min_distance_m"] > 0, name
        if name != "ch3-moving-sphere":         # the PID-tracked arm too (H3-2's ball was virtual, Sec. 3.4.2)
            assert runs["ca_on"]["tracked_collision_steps"] == 0, name
    moca = results["ch3-moca"][3]["runs"]
    assert moca["wc=1"]["obstacle_collision_steps"] > 0                     # W_c too small: collision
    for v in ("wc=100", "wc=1000", "colbaugh"):
        assert moca[v]["collision_steps"] == 0, v
    # S3-6: Colbaugh's W_c avoids the ball with a smaller acceleration than the fixed W_c that do
    assert moca["colbaugh"]["peak_joint_accel"] < min(moca[v]["peak_joint_accel"] for v in ("wc=100", "wc=1000"))


def test_jla_and_conditioning_acceptance(results):
    jla = results["ch3-jla"][3]["runs"]
    assert jla["jla_on"]["q_min_deg"][3] >= 80.0 - 0.2
    assert jla["jla_off"]["q_min_deg"][3] < 75.0
    assert jla["jla_on"]["final_position_error_m"] < 1e-3            # the errors converge after the line
    cond = results["ch3-conditioning"][3]["runs"]
    assert cond["wv=1"]["cond_max"] > cond["wv=20"]["cond_max"]
    track = results["ch3-tracking"][3]["runs"]
    assert track["position-only"]["max_position_error_m"] < 1e-3
    assert track["orientation-only"]["max_orientation_error_rad"] < 1e-3


def _row(shape):
    """(kind, [p0, p1, r]) of a runtime.geometry shape, from its public fields."""
    if shape.kind == 0:
        return 0, np.concatenate([shape.center, shape.center, [shape.radius]])
    return shape.kind, np.concatenate([shape.p0, shape.p1, [shape.radius]])


@pytest.mark.parametrize("name", ["ch3-moca", "ch3-static-spheres", "ch3-moving-sphere", "ch3-opening"])
def test_min_distance_against_coal(results, robot, name):
    """At each variant's closest instant: coal's distance over every checked pair, on the arm placed
    from the logged q, is the reported minimum (separated) or also an overlap."""
    _, runs, _, summary = results[name]
    for vname, run in runs.items():
        k = int(np.argmin(run.log["gap_min"]))
        shapes = dict(place_primitives(robot, run.log["q"][k]))
        shapes.update({ob.name: ob.shape(run.t[k]) for ob in run.obstacles})
        d = np.array([coal_distance(*_row(shapes[a])[:1], _row(shapes[a])[1][None],
                                    *_row(shapes[b])[:1], _row(shapes[b])[1][None])[0] for a, b in run.pairs])
        reported = summary["runs"][vname]["min_distance_m"]
        if reported > 1e-6:
            assert d.min() == pytest.approx(reported, abs=1e-6), vname
            a, b = run.pairs[int(np.argmin(d))]
            assert summary["runs"][vname]["closest_pair"] == f"{a} - {b}", vname
        else:
            assert d.min() < 1e-6, vname


def test_rdm_simulate_writes_every_output(tmp_path, capsys):
    out = tmp_path / "o"
    assert cli.main(["simulate", "ch3-static-spheres", "--out", str(out)]) == 0, capsys.readouterr().err
    names = {p.name for p in out.iterdir()}
    assert {"summary.json", "ch3-static-spheres.png", "ch3-static-spheres_joints.png",
            "ch3-static-spheres_snapshots.png", "replay.html", "log_ca_off.npz", "log_ca_on.npz"} <= names
    summary = json.loads((out / "summary.json").read_text())
    assert summary["runs"]["ca_on"]["collision_steps"] == 0 and summary["command_wall_time_s"] > 0
    log = np.load(out / "log_ca_on.npz")
    assert log["q"].shape == (len(log["t"]), 7) and log["tracked_q"].shape[1] == 7


BAD = [("settings: {wp: 400, bogus: 1}", "settings.bogus: unknown or repeated setting"),
       ("settings: {wv_mode: sometimes}", "settings.wv_mode: must be one of fixed, time-varying"),
       ("settings: {wv: -1}", "settings.wv: must be > 0"),
       ("obstacles: [{name: b, sphere: {center: [0, 0, 0], radius: 50}, soi: 20}]", "obstacles[0].soi"),
       ("obstacles: [{name: b, cone: {center: [0, 0, 0]}, soi: 20}]", "obstacles[0].cone"),
       ("trajectory: {duration_s: 5, speed: 3}", "trajectory.speed: unknown key"),
       ("trajectory: {duration_s: 5, rotation: [[1, 0, 0], [0, 1, 0], [0, 0, 2]]}",
        "trajectory.rotation: is not a rotation"),
       ("variants: {a: {settings: {jla: maybe}}}", "settings.jla: expected true or false"),
       ("variants: {a: {plot: x}}", "variants.a.plot: cannot be overridden"),
       ("colour: red", "colour: unknown key"),
       ("kind: configuration-kontrol", "kind: unknown scenario kind")]


@pytest.mark.parametrize("extra, message", BAD, ids=[m.split(":")[0] for _, m in BAD])
def test_bad_scenario_is_one_line(tmp_path, capsys, extra, message):
    base = {"scenario": "bad", "kind": "configuration-control", "initial": {"q_deg": [0, -11, 92, 114, -2, 150, 64]},
            "trajectory": {"duration_s": 1}}
    text = "\n".join(f"{k}: {json.dumps(v)}" for k, v in base.items()
                     if k not in {line.split(":")[0] for line in [extra]}) + "\n" + extra + "\n"
    p = tmp_path / "bad.yaml"
    p.write_text(text)
    out = tmp_path / "o"
    assert cli.main(["simulate", str(p), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and message in err, err
    assert not out.exists()                                      # nothing written


def test_tracking_fault_writes_everything_then_exits_3(tmp_path, capsys):
    """A line that takes q6 past the plant's 170 deg hard limit: the PID-tracked run stops, every output
    is written, then one `rdm: fault:` line and exit status 3 (as the AHIC scenarios)."""
    text = ("scenario: limit\nkind: configuration-control\n"
            "initial: {q_deg: [0, -11.01, 91.94, 113.93, -2.26, 150.25, 63.76]}\n"
            "trajectory: {duration_s: 3, move_mm: [-650, 0, 0]}\n"
            "settings: {wp: 400, wo: 0, wv: 1, self_collision: false}\ntrack: true\n")
    p = tmp_path / "limit.yaml"
    p.write_text(text)
    out = tmp_path / "o"
    assert cli.main(["simulate", str(p), "--out", str(out)]) == 3
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "rdm: fault: limit/default: tracking:" in err and "hard limit" in err, err
    summary = json.loads((out / "summary.json").read_text())
    assert "hard limit" in summary["runs"]["default"]["fault"]
    assert (out / "replay.html").exists() and (out / "log_default.npz").exists()

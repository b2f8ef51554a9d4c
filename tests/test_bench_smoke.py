"""Smoke test of the benchmark harness (bench/) on planar3: every piece runs and agrees with rdm, no
timing assertions. Fast (well under 30 s); the Pinocchio C++ program is exercised only when its
cached binary already exists (it takes minutes to compile)."""
from __future__ import annotations

import copy
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import rdm  # noqa: E402
from bench import harness, naive, pinmodel, pinocchio_cpp, report, scale  # noqa: E402
from rdm import synth  # noqa: E402
from bench.common import machine  # noqa: E402


@pytest.fixture(scope="module")
def planar(tmp_path_factory):
    out = tmp_path_factory.mktemp("bench_gen")
    return rdm.load(ROOT / "robots" / "planar3.yaml", out=out), tmp_path_factory.mktemp("bench_build")


def test_naive_baseline_matches_rdm_and_counts_ops(planar):
    robot, tmp = planar
    g = naive.generate(robot.model, tmp / "naive")
    assert all(p.is_file() for p in g["c"])
    errs = naive.check_against(robot, g["casadi"])
    assert max(errs.values()) < 1e-9, errs
    ops = g["functions"]["inverse_dynamics"]["ops"]
    assert ops["total"] == ops["add"] + ops["mul"] > 0
    assert ops["calls"].get("sin") == 3


def test_c_harness_times_rdm_naive_and_floor(planar):
    robot, tmp = planar
    g = naive.generate(robot.model, tmp / "naive")
    info = robot.manifest["functions"]
    ents = [harness.entry("rdm", f, info[f]["symbol"], info[f]["inputs"], info[f]["outputs"])
            for f in ("inverse_dynamics", "mass_matrix", "pose_jacobian_jdot")]
    gi = g["functions"]["inverse_dynamics"]
    ents.append(harness.entry("naive", "inverse_dynamics", "naive_planar3_inverse_dynamics", gi["inputs"], gi["outputs"]))
    (tmp / "floor.c").write_text("#include <math.h>\nvoid trig_floor(const double *q, double *s)\n"
                                 "{ for (int i = 0; i < 3; ++i) { s[i] = sin(q[i]); s[3 + i] = cos(q[i]); } }\n")
    ents.append(harness.entry("floor", "sincos", "trig_floor", [("q", 3)], [("sc", 6)]))
    exe = tmp / "bench_planar3"
    times = harness.build(ents, [robot.directory / "planar3.c", *g["c"], tmp / "floor.c"], exe, [robot.directory])
    assert set(times) >= {"planar3.c", "bench_planar3_main.c"}
    pools = harness.write_pools(robot.model, tmp / "pools")
    assert (pools / "q.bin").stat().st_size == harness.POOL * 3 * 8
    res = harness.run(exe, pools, repeats=3, target_us=50)
    assert set(res) == {("rdm", "inverse_dynamics"), ("rdm", "mass_matrix"), ("rdm", "pose_jacobian_jdot"),
                        ("naive", "inverse_dynamics"), ("floor", "sincos")}
    assert all(v["ns"] > 0 and v["calls"] > 0 for v in res.values())
    only = harness.run(exe, pools, repeats=1, target_us=20, only="mass_matrix,sincos")
    assert set(only) == {("rdm", "mass_matrix"), ("floor", "sincos")}


def test_pinocchio_model_equals_rdm(planar):
    pin = pytest.importorskip("pinocchio")
    robot, tmp = planar
    for m in (robot.model, rdm.load(ROOT / "robots" / "stanford.yaml", out=tmp / "gen").model):
        pm, tool = pinmodel.pin_model(m)
        pd = pm.createData()
        r = rdm.load(m, out=tmp / "gen") if m is not robot.model else robot
        rng = np.random.default_rng(0)
        q, qd, qdd = (rng.uniform(-1, 1, m.dof) for _ in range(3))
        assert np.allclose(pin.rnea(pm, pd, q, qd, qdd), r.inverse_dynamics(q, qd, qdd), rtol=1e-10, atol=1e-10)
        J = pin.computeFrameJacobian(pm, pd, q, tool, pin.LOCAL_WORLD_ALIGNED)
        assert np.allclose(J, r.jacobian(q), atol=1e-12)
    text = pinmodel.write(robot.model, tmp / "planar3.txt").read_text().splitlines()
    assert [ln.split()[0] for ln in text] == ["gravity", "joint", "joint", "joint", "tool"]
    assert all(len(ln.split()) == 2 + 12 + 1 + 3 + 6 + 1 for ln in text if ln.startswith("joint"))


def test_pinocchio_cpp_program_if_cached(planar):
    robot, tmp = planar
    if not pinocchio_cpp.object_path().is_file():
        pytest.skip("Pinocchio comparison program not built yet (make bench builds it once)")
    exe = pinocchio_cpp.Build().layouts((0, 8))[8]
    mfile = pinmodel.write(robot.model, tmp / "planar3.txt")
    errs = pinocchio_cpp.check(exe, robot.model, mfile, robot)
    assert max(errs.values()) < 1e-9, errs
    pools = harness.write_pools(robot.model, tmp / "pools_pin")
    res = pinocchio_cpp.time_all(exe, mfile, pools, repeats=1, target_us=20, only="rnea,crba")
    assert set(res) == {("pinocchio", "rnea"), ("pinocchio", "crba")}


def test_layouts_move_the_constants_and_not_the_code(tmp_path):
    """common.LAYOUTS: a program linked in layouts 0, 8, 24 keeps its code where it was and finds its
    constants moved, and computes the same."""
    from bench.common import compile_c, layout_exe
    src = tmp_path / "prog.c"
    src.write_text("#include <stdio.h>\nconst double rdm_table[3] = {1.5, 2.5, 3.5};\n"
                   "double rdm_pick(int i) { return rdm_table[i]; }\n"
                   "int main(int argc, char **argv) { (void)argv; printf(\"%g\\n\", rdm_pick(argc)); return 0; }\n")
    compile_c([src], tmp_path / "prog", layouts=(0, 8, 24))
    where = {}
    for pad in (0, 8, 24):
        exe = layout_exe(tmp_path / "prog", pad)
        assert subprocess.run([str(exe)], capture_output=True, text=True).stdout == "2.5\n"
        where[pad] = {}
        for line in subprocess.run(["nm", str(exe)], capture_output=True, text=True).stdout.splitlines():
            address, name = line.split()[0], line.split()[-1]
            if name in ("rdm_table", "rdm_pick"):
                where[pad][name] = int(address, 16)
    assert where[0]["rdm_pick"] == where[8]["rdm_pick"] == where[24]["rdm_pick"]
    assert where[0]["rdm_table"] < where[8]["rdm_table"] < where[24]["rdm_table"]


def test_scale_pieces(tmp_path):
    d = synth.chain(3)
    m = synth.model(3)
    assert m.dof == 3 and d["name"] == "chain3"
    for l in m.links:
        ev = np.linalg.eigvalsh(np.array(l.inertia))
        assert ev[0] > 0 and ev[0] + ev[1] > ev[2]
    r = scale.worker("chain3", "casadi", tmp_path / "w")
    assert r["functions"]["inverse_dynamics"]["ops"]["total"] > 0 and r["dof"] == 3
    src = scale.extract(tmp_path / "w" / "chain3.c", ["chain3_inverse_dynamics"], tmp_path / "x.c", "P_")
    assert "void P_chain3_inverse_dynamics(" in src.read_text()
    obj = tmp_path / "x.o"                     # self-contained: macros and helpers came along
    for flags in ([], ["-march=native"]):
        r = subprocess.run(["gcc", "-std=c99", "-O1", "-Wall", "-Werror", *flags, "-c", str(src), "-o", str(obj)],
                           capture_output=True, text=True)
        assert r.returncode == 0, r.stderr[:2000]
        nm = subprocess.run(["nm", "-u", str(obj)], capture_output=True, text=True).stdout
        assert "RDM_" not in nm, nm
    f = scale.fit([3, 7, 14, 30], [10 * n + 5 for n in (3, 7, 14, 30)], 1)
    assert abs(f["coef"][0] - 10) < 1e-9 and f["r2"] > 0.999999
    nr = pinocchio_cpp.NumericRobot(m)
    assert nr.mass_matrix(np.zeros(3)).shape == (9,)


def test_report_writes_from_partial_results(planar, tmp_path):
    robot, tmp = planar
    g = naive.generate(robot.model, tmp / "naive")
    man = robot.manifest
    R = {"started": "now", "machine": machine(), "robot": "planar3", "repeats": 3, "target_us": 50.0, "rounds": 1,
         "pool": harness.POOL, "versions": {"rdm": "x", "casadi": "x", "sympy": "x", "numpy": "x", "pinocchio": "x"},
         "robots": {"planar3": {"dof": 3, "functions": man["functions"], "level": man.get("level"),
                                "compile_seconds": man["compile_seconds"], "so_bytes": man["so_bytes"],
                                "c_bytes": 1, "derive_seconds": 0.1}},
         "naive": {"functions": g["functions"]},
         "timing": {"rdm:inverse_dynamics": {"ns": 50.0}, "pinocchio:rnea": {"ns": 300.0}},
         "python": {"error": "skipped"}, "runtime": {"absent": "no"}}
    md = report.write(copy.deepcopy(R), tmp_path)
    text = md.read_text()
    assert "| inverse dynamics (`inverse_dynamics`) | 1150 |" in text and "6.00×" in text


def test_regressor_pieces():
    """bench/regressor.py's inputs and report: the harness pools hold the regressor's qd_r, qdd_r; the
    plain-float reference gives n x p; the section prints the ratio against its target."""
    m = synth.model(3)
    assert {"qd_r", "qdd_r"} <= set(harness.pools(m))
    nr = pinocchio_cpp.NumericRobot(m)
    from rdm.derive.regressor import base_parameters
    p = len(base_parameters(nr.ch).names)
    assert nr.regressor(*(np.ones(3),) * 4).shape == (3 * p,)
    ops = {"total": 100, "add": 40, "mul": 60, "calls": {"sin": 3, "cos": 3}}
    g = {"dof": 3, "p": p, "ops": ops, "ops_sympy": ops, "derive_seconds": 0.01, "compile_seconds": 0.5,
         "timing": {"rdm:regressor": {"ns": 50.0}, "pinocchio:computeJointTorqueRegressor": {"ns": 150.0}},
         "check_rdm": 1e-15, "check_pinocchio": 2e-15}
    text = "\n".join(report.regressor_section({"regressor": {"chain3": g}}))
    assert "| chain3 | 3 |" in text and "**3.00×** | ≥ 3× | yes |" in text and "**1 of 1**" in text


def test_right_angle_variant_rounds_only_the_twists():
    from bench import geometry
    from rdm.model import load_model
    built = load_model(ROOT / "robots" / "rediestro.yaml")
    var = geometry.right_angle_variant(built)
    for a, b in zip(built.links, var.links):
        assert abs(b.alpha / (np.pi / 2) - round(b.alpha / (np.pi / 2))) < 1e-12
        assert abs(b.alpha - a.alpha) <= np.pi / 4 + 1e-12
        assert (b.a, b.d, b.mass) == (a.a, a.d, a.mass) and np.array_equal(b.inertia, a.inertia)
    c = geometry.counts(built, ["gravity"])
    assert 0 < c["gravity"]["total"] < geometry.op_counts(built, ["gravity"])["gravity"]["total"]


def test_coal_pairs_same_distances_as_ours(tmp_path):
    """The coal comparison (bench/coal_cpp.py): both programs build and read the same pair files; on every
    timed pair coal (tolerance 1e-9) and ours agree to 1e-6 m where separated and on "in collision?";
    ours equals the Python API on them; a short timing run gives every side and set."""
    pytest.importorskip("coal")
    from bench import coal_cpp
    try:
        coal_cpp.prefix()
    except FileNotFoundError as e:
        pytest.skip(str(e))
    sets = coal_cpp.kind_sets(seed=3)
    rng = np.random.default_rng(4)                   # a step-like set: 3 primitives, 2 obstacles, 1 self pair

    def moving(kind):                                # one shape, a random rigid motion per step
        row = coal_cpp.random_rows(kind, rng, 1)[0]
        Rs = np.linalg.qr(rng.normal(size=(harness.POOL, 3, 3)))[0]
        t = rng.uniform(-0.4, 0.4, (harness.POOL, 1, 3))
        ends = np.einsum("kij,pj->kpi", Rs, row[:6].reshape(2, 3)) + t
        return np.column_stack([ends.reshape(-1, 6), np.full(harness.POOL, row[6])])[:, None]
    prims = np.concatenate([moving(k) for k in ("cylinder", "capsule", "sphere")], axis=1)
    obs = np.concatenate([moving(k) for k in ("sphere", "cylinder")], axis=1)
    ka, kb, A, B, shared = coal_cpp.step_set([2, 1, 0], prims, [0, 2], obs, [(0, 2)])
    assert shared and len(ka) == 3 * 2 + 1 and list(ka) == [2, 1, 0, 2, 1, 0, 2] and list(kb) == [0, 0, 0, 2, 2, 2, 0]
    assert np.array_equal(A[5, 4], prims[5, 1]) and np.array_equal(B[5, 4], obs[5, 1])   # obstacle 1, primitive 1
    assert np.array_equal(A[5, 6], prims[5, 0]) and np.array_equal(B[5, 6], prims[5, 2])  # the self pair
    sets["step"] = (ka, kb, A, B, shared)
    directory = coal_cpp.write_sets(sets, tmp_path / "pairs")
    coal_exe, ours = coal_cpp.Build().wait(), coal_cpp.build_ours()
    chk = coal_cpp.check(coal_exe, ours, directory, sets)
    for name, r in chk.items():
        assert r["max_abs_diff_python"] < 1e-12, name
        t = r["coal_tight"]
        assert t["max_abs_diff_separated"] < 1e-6 and t["collision_answer_differs"] == 0, (name, t)
        assert r["coal"]["max_abs_diff_separated"] < 1e-5, name        # coal's default tolerance is 1e-6
    assert sum(r["overlapping"] for r in chk.values()) > 0            # the sets include overlapping pairs
    res = {**coal_cpp.time_sets(ours, directory, 1, 20), **coal_cpp.time_sets(coal_exe, directory, 1, 20, "step")}
    assert set(res) == {("rdm", n) for n in sets} | {(lab, "step") for lab in ("coal", "coal-functor", "coal-tight")}
    assert all(v["ns"] > 0 for v in res.values())


def test_avoidance_step_times_the_pairs_the_loop_checks(tmp_path):
    """bench/avoidance.py: the recorded REDIESTRO run has active rows and no overlap; the `rediestro-step`
    pair set holds the pairs the C loop checked (its exact per-step minimum gap and per-obstacle minima
    are the minima of these pairs' distances, its row count the pairs inside their margins); the near
    set is near cylinder pairs; coal agrees with ours on both; the step is timed."""
    from bench import avoidance, coal_cpp
    from runtime.geometry import closest_arrays
    rec = avoidance.record()
    run, S = rec.run, len(rec.run.t)
    assert run.fault is None and np.mean(run.log["n_active"] > 0) > 0.5 and run.log["n_overlap"].max() == 0
    ka, kb, A, B, shared = avoidance.step_set(rec)
    P, M = len(rec.control.prims), len(ka)
    assert shared and M == len(rec.control.pairs) and S <= harness.POOL
    d = avoidance.distances(rec, (ka, kb, A, B, shared))
    assert np.allclose(d.min(axis=1), run.log["gap_min"], rtol=0, atol=1e-12)
    for k in range(len(rec.control.obstacles)):
        assert np.allclose(d[:, k * P:(k + 1) * P].min(axis=1), run.log["gap_obstacle"][:, k], rtol=0, atol=1e-12)
    cc = rec.control                                     # the pairs inside their margins have the rows
    margin = np.array([ob.soi - ob.radius for ob in cc.obstacles for _ in cc.prims]
                      + [cc.settings.self_margin] * len(cc.self_pairs))
    inside = (d < margin).sum(axis=1)                    # (a near-parallel pair may have more than one row)
    assert np.all(run.log["n_active"] >= inside) and np.array_equal(run.log["n_active"] > 0, inside > 0)
    nka, nkb, nA, nB, nshared = avoidance.near_set(rec, (ka, kb, A, B, shared))
    assert nA.shape == (harness.POOL, 1, 7) and not nshared and list(nka) == list(nkb) == [2]
    near = closest_arrays(np.full(harness.POOL, 2), nA[:, 0], np.full(harness.POOL, 2), nB[:, 0])[0][:, 0]
    assert near.max() < avoidance.NEAR and len(np.unique(nA[:, 0], axis=0)) > 100
    pytest.importorskip("coal")
    sets = {"rediestro-step": (ka, kb, A, B, shared), "rediestro-near": (nka, nkb, nA, nB, nshared)}
    chk = coal_cpp.check(coal_cpp.Build().wait(), coal_cpp.build_ours(), coal_cpp.write_sets(sets, tmp_path), sets)
    for r in chk.values():
        t = r["coal_tight"]
        assert t["max_abs_diff_separated"] < 1e-6 and t["collision_answer_differs"] == 0, t
    m = avoidance.measure(rec, repeats=2, log=lambda _: None)
    assert m["steps"] == S and len(m["pass_medians_us"]) == 2 and m["median_us"] == min(m["pass_medians_us"])
    assert 0 < m["no_pairs_median_us"] < m["no_rows_median_us"] and m["pairs"] == M


def test_report_rows_of_the_collision_avoidance_pieces():
    """The pairs rows take the faster of coal's two default-tolerance paths over ours; the CA row is
    judged by its median against 20 us."""
    T = {"rdm:capsule-capsule": {"ns": 10.0}, "coal:capsule-capsule": {"ns": 40.0},
         "coal-functor:capsule-capsule": {"ns": 35.0}, "coal-tight:capsule-capsule": {"ns": 36.0},
         "rdm:rediestro-step": {"ns": 9000.0}, "coal:rediestro-step": {"ns": 20000.0},
         "coal-functor:rediestro-step": {"ns": 27000.0}}
    chk = {"coal": {"max_abs_diff_separated": 1e-7, "collision_answer_differs": 0, "failed": 0},
           "coal_tight": {"max_abs_diff_separated": 1e-10, "collision_answer_differs": 0, "failed": 2}}
    R = {"pairs": {"timing": T, "check": {"capsule-capsule": chk, "rediestro-step": chk}, "flags": "-O3",
                   "native_flags": "-O3 -march=native", "coal_version": "3",
                   "sets": {"capsule-capsule": {"pairs_per_call": 1}, "rediestro-step": {"pairs_per_call": 115}}},
         "avoidance": {"setup": "set-up", "flags": "-O2", "steps": 301, "repeats": 3, "pass_medians_us": [15.0, 16.0],
                       "median_us": 15.0, "p99_us": 30.0, "no_rows_median_us": 14.0, "no_pairs_median_us": 4.0,
                       "no_pairs_p99_us": 5.0, "active_steps": 300, "rows_mean": 7.0, "rows_max": 9,
                       "gap_min": 0.028, "pairs": 115, "obstacle_pairs": 48, "self_pairs": 67,
                       "measured_at": "then"}}
    text = "\n".join(report.pairs_section(R) + report.avoidance_section(R))
    assert "| capsule-capsule | 1 | 10.0 | — | 40.0 | 35.0 | 36.0 | **3.50×** | ≥ 3× | yes |" in text
    assert "| rediestro-step | 115 | 9000 | — | 20000 | 27000 | — | **2.22×** | ≥ 3× | **no** |" in text
    assert "(coal failed on 2)" in text and "Pair-distance speed targets met: **1 of 2**." in text
    assert "| **15.00** | 30.00 | ≤ 20 µs median | yes |" in text and "| 10.00 |" in text    # pairs 14 - 4
    assert "Measured separately (then" in text

"""rdm.load of a URDF (tip=, base=) and the batch calls of every generated function."""
from __future__ import annotations

import numpy as np
import pytest
import yaml

import rdm
from rdm import urdf
from rdm.errors import RdmInputError
from rdm.model import parse
from conftest import ROOT, robot_path


def test_load_urdf_with_tip_is_the_model_of_its_chain(tmp_path):
    path = ROOT / "robots" / "ur5.urdf"
    direct = rdm.load(path, tip="tool0", out=tmp_path)
    via_model = rdm.load(urdf.model(path, tip="tool0"), out=tmp_path)
    assert direct.directory == via_model.directory          # the same model: the same cache entry
    assert direct.model == via_model.model and direct.n == 6
    q = np.linspace(-1.0, 1.2, 6)
    assert np.array_equal(direct.mass_matrix(q), via_model.mass_matrix(q))
    base = rdm.load(path, tip="tool0", base="base_link", out=tmp_path)
    assert np.array_equal(base.mass_matrix(q), direct.mass_matrix(q))
    with pytest.raises(RdmInputError, match="tip and base select a URDF's chain"):
        rdm.load("planar3", tip="tool0")


def stacked_inputs(robot, fname, rows, seed=5):
    """{input name: (rows, size) array}, reproducible per robot and function."""
    rng = np.random.default_rng([seed, rows, sum(map(ord, robot.name + fname))])
    return {name: rng.uniform(-1.5, 1.5, (rows, size)) for name, size in robot.manifest["functions"][fname]["inputs"]}


def as_tuple(result):
    return result if isinstance(result, tuple) else (result,)


def test_every_function_batched_equals_its_per_row_calls(casadi_robot):
    robot = casadi_robot
    for fname in robot.manifest["functions"]:
        f, X = getattr(robot, fname), stacked_inputs(robot, fname, 9)
        batch = as_tuple(f(**X))
        rows = [as_tuple(f(**{k: v[r] for k, v in X.items()})) for r in range(9)]
        assert len(batch) == len(rows[0])
        for j, out in enumerate(batch):
            assert out.shape == (9, *rows[0][j].shape), fname
            assert all(np.array_equal(out[r], rows[r][j]) for r in range(9)), f"{robot.name}.{fname} output {j}"


def test_single_inputs_are_used_by_every_row(red):
    X = stacked_inputs(red, "inverse_dynamics", 6)
    qd, w = X["qd"][2], X["wrench"][4]
    tau = red.inverse_dynamics(X["q"], qd, X["qdd"], w)
    for r in range(6):
        assert np.array_equal(tau[r], red.inverse_dynamics(X["q"][r], qd, X["qdd"][r], w))
    no_wrench = red.inverse_dynamics(X["q"], qd, X["qdd"])        # the default zero wrench, broadcast
    assert np.array_equal(no_wrench[1], red.inverse_dynamics(X["q"][1], qd, X["qdd"][1]))
    # lists, ints, Fortran order and strided views are converted once, as a single call's inputs are
    q = X["q"]
    assert np.array_equal(red.gravity(q.tolist()), red.gravity(q))
    assert np.array_equal(red.gravity(np.asfortranarray(q)), red.gravity(q))
    assert np.array_equal(red.gravity(np.repeat(q, 2, axis=0)[::2]), red.gravity(q))
    assert np.array_equal(red.gravity(np.zeros((3, 7), int)), np.tile(red.gravity(np.zeros(7)), (3, 1)))


def test_zero_and_one_rows(red):
    X = stacked_inputs(red, "pose_jacobian_jdot", 1)
    empty = red.pose_jacobian_jdot(np.zeros((0, 7)), np.zeros((0, 7)))
    assert [a.shape for a in empty] == [(0, 3), (0, 3, 3), (0, 6, 7), (0, 6)]
    assert red.inverse_dynamics(np.zeros((0, 7)), np.zeros(7), np.zeros(7), out=np.empty((0, 7))).shape == (0, 7)
    one = red.pose_jacobian_jdot(X["q"], X["qd"])
    single = red.pose_jacobian_jdot(X["q"][0], X["qd"][0])
    assert all(a.shape == (1, *b.shape) and np.array_equal(a[0], b) for a, b in zip(one, single))


def test_out_fills_the_given_stacks(red):
    X = stacked_inputs(red, "link_frames", 5)
    out = (np.empty((5, 8, 3)), np.empty((5, 8, 3, 3)))
    got = red.link_frames(X["q"], out=out)
    assert got[0] is out[0] and got[1] is out[1]
    assert all(np.array_equal(a, b) for a, b in zip(out, red.link_frames(X["q"])))


def error_of(call) -> str:
    with pytest.raises(RdmInputError) as e:
        call()
    assert "\n" not in str(e.value)
    return str(e.value)


def test_bad_batches_are_one_line_errors(red):
    q, qd, qdd = (np.zeros((4, 7)) for _ in range(3))
    tau = np.empty((4, 7))
    f = red.inverse_dynamics
    need = "expected a writeable, aligned, C-contiguous float64 array of shape (4, 7) in native byte order"
    assert error_of(lambda: f(q, np.zeros((3, 7)), qdd)) == \
        "rediestro.inverse_dynamics(qd): 3 rows, q has 4: stacked inputs need the same rows"
    assert error_of(lambda: f(q, qd, np.zeros((4, 6)))) == \
        "rediestro.inverse_dynamics(qdd): expected shape (7,) or (N, 7), got (4, 6)"
    assert error_of(lambda: f(np.zeros((4, 7, 1)), qd, qdd)) == \
        "rediestro.inverse_dynamics(q): expected shape (7,) or (N, 7), got (4, 7, 1)"
    assert error_of(lambda: f(q.astype(complex), qd, qdd)) == \
        "rediestro.inverse_dynamics(q): expected 7 numbers (int or float), got elements of type numpy.complex128"
    readonly = np.empty((4, 7))
    readonly.setflags(write=False)
    for bad in (np.empty((4, 6)), np.empty(28), np.empty((1, 4, 7)), np.empty((4, 7), np.float32),
                np.empty((4, 14))[:, ::2], np.empty((7, 4)).T, tau.astype(">f8"), tau.view(np.int64), readonly,
                tau.tolist()):
        assert error_of(lambda: f(q, qd, qdd, out=bad)) == f"rediestro.inverse_dynamics(out=tau): {need}"
    overlap = "outputs must not overlap the inputs or each other"
    assert error_of(lambda: f(q, qd, qdd, out=qd)) == f"rediestro.inverse_dynamics(out=tau): shares memory with qd: {overlap}"
    flat = np.zeros(49)                                   # out= starting inside q's rows
    assert error_of(lambda: red.gravity(flat[:28].reshape(4, 7), out=flat[21:].reshape(4, 7))) == \
        f"rediestro.gravity(out=g): shares memory with q: {overlap}"
    both = np.empty(4 * 3 + 4 * 9)
    assert error_of(lambda: red.forward_kinematics(q, out=(both[:12].reshape(4, 3), both[9:45].reshape(4, 3, 3)))) \
        == f"rediestro.forward_kinematics(out=R): shares memory with out=p: {overlap}"
    # a single call refuses an aliasing out= too: a kernel may read an input after writing an output
    assert error_of(lambda: red.gravity(q[0], out=q[0])) == f"rediestro.gravity(out=g): shares memory with q: {overlap}"
    for w in (0, -1, True, 1.5, "2"):
        assert error_of(lambda: f(q, qd, qdd, workers=w)) == \
            f"rediestro.inverse_dynamics(workers): expected None or an int >= 1 (threads), got {w!r}"
    with pytest.raises(TypeError, match="takes at most 4 positional arguments"):
        f(q, qd, qdd, None, tau)


@pytest.mark.parametrize("fname", ["inverse_dynamics", "link_kinematics", "forward_dynamics"])
def test_workers_split_the_rows_without_changing_a_bit(red, fname):
    f, X = getattr(red, fname), stacked_inputs(red, fname, 1001)
    one = as_tuple(f(**X, workers=1))
    assert all(np.array_equal(a, b) for a, b in zip(one, as_tuple(f(**X))))       # workers=None is 1
    for workers in (2, 3, np.int64(2), 10**6):                                     # 10**6: one thread per row
        assert all(np.array_equal(a, b) for a, b in zip(one, as_tuple(f(**X, workers=workers)))), workers
    few = {k: v[:3] for k, v in X.items()}
    assert all(np.array_equal(a, b[:3]) for a, b in zip(as_tuple(f(**few, workers=8)), one))
    single = {k: v[0] for k, v in X.items()}
    assert all(np.array_equal(a, b[0]) for a, b in zip(as_tuple(f(**single, workers=2)), one))


def test_refused_functions_still_refuse_a_batch(tmp_path):
    d = yaml.safe_load(robot_path("planar3").read_text())
    d["links"][2].update(mass=0, inertia={k: 0 for k in d["links"][2]["inertia"]})    # link 3 moves nothing
    rob = rdm.load(parse(dict(d, name="limp"), "limp.yaml"), out=tmp_path)            # M(q) is singular
    z = np.zeros((4, 3))
    assert "forward_dynamics" in rob.manifest["refused"]
    for fname, reason in rob.manifest["refused"].items():
        assert error_of(lambda: getattr(rob, fname)(z, z, z, workers=2)) == \
            f"limp.{fname}: refused at generation: {reason}"
    assert rob.mass_matrix(z, workers=2).shape == (4, 3, 3)


def test_bench_batch_measures_and_reports(casadi_robot):
    """bench/batch.py end to end on a few rows (its check against pin.rnea included); no timing asserted."""
    from bench import batch
    B = batch.measure(repeats=1, robot=casadi_robot, rows=40, log=lambda msg: None)
    assert B["max_rel_diff_pin"] < 1e-9 and set(B["ns_per_row"]) == set(batch.LABELS)
    text = "\n".join(batch.section({"batch": B}))
    assert f"40 rows of {casadi_robot.name}" in text and "| batch, workers=2: `f(Q, QD, QDD, out=T, workers=2)` |" in text

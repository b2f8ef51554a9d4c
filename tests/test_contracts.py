"""The contracts between the toolchain's stages: argument shapes (Spec -> manifest -> methods),
operation counts (counted on the IR, checked against the emitted C), the IR builder's interface,
and what a non-finite input gives (rdm.ir's docstring)."""
from __future__ import annotations

import json
import math
import re
import shutil

import numpy as np
import pytest

from conftest import ROBOTS, get_robot, robot_path
from rdm import emit, ir, opcount
from rdm.derive.chain import LEVELS, chain
from rdm.derive.functions import BY_NAME, SPECS, derive
from rdm.errors import RdmInputError
from rdm.loader import Robot
from rdm.model import load_model
from rdm.symbolic import get_backend
from rdm.symbolic.numeric import NumericBackend

# the figures README.md and bench/REPORT.md quote: REDIESTRO, CasADi, default level
REPORTED_TOTALS = {"inverse_dynamics": 1030, "mass_matrix": 702, "bias_forces": 985, "gravity": 126,
                   "coriolis": 816, "pose_jacobian_jdot": 519, "angle_axis_rates": 173, "rr_products": 657,
                   "jacobian": 301, "coriolis_matrix": 2375, "link_frames": 254, "link_kinematics": 545}


_FUNC = re.compile(r"^void (\w+)\((.*?)\)\n\{\n(.*?)^\}", re.S | re.M)
_NEG_LITERAL = re.compile(r"\(-[0-9.][0-9.eE+-]*\)")
_CALL = re.compile(r"\b(sin|cos|sqrt|tan|exp|log|fabs|pow)\(")
_BINARY = re.compile(r"(?<=[\w\])]) ([-+*/]) ")
_FMA = re.compile(r"\bRDM_FN?M[AS]\(")
_BATCH = re.compile(r"/\* sin/cos of (\d+) angles \*/")
_FOR = re.compile(r"for \(int \w+ = 0; \w+ < (\d+); \+\+\w+\)( \{)?$")


def count_source(c_text: str) -> dict:
    """opcount.count's figures read off the emitted C text by its own rules: {symbol: {'add', 'mul',
    'total', 'fma', 'calls', 'cmp', 'lines'}} for every function of a C file. add = binary + and - plus
    unary minus, mul = * and /, a fused multiply-add one of each; the batched helper's comment gives its
    sines and cosines; a parenthesised negative literal is a constant, not an operation. A statement in
    loops (`for (int i = 0; i < N; ++i)`, braced or over the next line) counts N times per loop."""
    out = {}
    for name, _, body in _FUNC.findall(c_text):
        add = mul = cmp = fma = 0
        calls: dict = {}
        blocks, single = [], 1          # the trip counts of the enclosing braces (1: a plain block)
        for line in body.splitlines():
            code = line.split("/*")[0].strip()
            loop = _FOR.fullmatch(code)
            if loop:
                if loop.group(2):
                    blocks.append(int(loop.group(1)))
                else:
                    single = int(loop.group(1))
                continue
            if code in ("{", "}"):
                blocks.append(1) if code == "{" else blocks.pop()
                continue
            times = math.prod(blocks) * single
            single = 1
            batch = _BATCH.search(line)
            if batch:                      # the vectorised sin/cos helper: k sines and k cosines
                k = int(batch.group(1))
                calls["sin"] = calls.get("sin", 0) + k
                calls["cos"] = calls.get("cos", 0) + k
            if "=" not in code:
                continue
            rhs = _NEG_LITERAL.sub("0", code.split("=", 1)[1])   # comments stripped
            for op in _BINARY.findall(rhs):
                if op in "+-":
                    add += times
                else:
                    mul += times
            add += times * len(re.findall(r"(?:^|[=(,?:]) ?-(?=[\w(])", rhs.strip()))
            k = times * len(_FMA.findall(rhs))
            fma += k
            add += k
            mul += k
            cmp += times * rhs.count(" < ")
            for c in _CALL.findall(rhs):
                calls[c] = calls.get(c, 0) + 1
        out[name] = {"add": add, "mul": mul, "total": add + mul, "fma": fma, "calls": calls, "cmp": cmp,
                     "lines": body.count("\n")}
    return out


def _call(robot, fname, args):
    out = getattr(robot, fname)(*args)
    return out if isinstance(out, tuple) else (out,)


@pytest.mark.parametrize("name", ROBOTS)
def test_methods_return_the_spec_shapes(name):
    """Every method returns arrays of its Spec's shapes, which hold exactly the values the derivation
    gives (in the C's row-major order), and the manifest records the same flat sizes and, for every
    argument, the shape of the array the method takes or returns."""
    robot = get_robot(name, "casadi")
    n = robot.n
    rng = np.random.default_rng(5)
    for spec in SPECS:
        ins = [rng.uniform(-1.0, 1.0, p.size) for p in spec.inputs(n)]
        ref = derive(spec, chain(robot.model), NumericBackend(ins))
        outs = _call(robot, spec.name, ins)
        info = robot.manifest["functions"][spec.name]
        outputs = spec.out_ports(n, len(robot.base_parameters.names))
        assert info["outputs"] == [[p.name, p.size] for p in outputs]
        assert info["inputs"] == [[p.name, p.size] for p in spec.inputs(n)]
        assert list(info["shapes"]) == [p.name for p in spec.inputs(n) + outputs]
        for (arg, size), x in zip(info["inputs"] + info["outputs"], ins + list(outs), strict=True):
            assert int(np.prod(info["shapes"][arg])) == size == x.size, (name, spec.name, arg)
        for p, got in zip(outputs, outs, strict=True):
            assert got.shape == p.shape == tuple(info["shapes"][p.name]), (name, spec.name, p.name)
            np.testing.assert_allclose(got, np.reshape(ref[p.name], p.shape), rtol=1e-12, atol=1e-12)


def test_jacobian_shape_is_the_tool_velocity_map():
    """J of shape (6, n) maps qd to the tool's velocity: the linear rows equal the finite-difference
    rate of the tool position along q + qd t (a transposed or column-major layout would not)."""
    robot = get_robot("rediestro", "casadi")
    rng = np.random.default_rng(11)
    q, qd, h = rng.uniform(-1, 1, robot.n), rng.normal(size=robot.n), 1e-6
    v = (robot.forward_kinematics(q + h * qd)[0] - robot.forward_kinematics(q - h * qd)[0]) / (2 * h)
    np.testing.assert_allclose(robot.jacobian(q)[:3] @ qd, v, rtol=1e-7, atol=1e-9)


def test_loader_refuses_a_manifest_that_disagrees_with_the_spec(tmp_path):
    robot = get_robot("planar3", "casadi")
    d = tmp_path / robot.directory.name
    shutil.copytree(robot.directory, d)
    manifest = json.loads((d / "manifest.json").read_text())
    manifest["functions"]["mass_matrix"]["outputs"] = [["M", 3]]
    (d / "manifest.json").write_text(json.dumps(manifest))
    with pytest.raises(RdmInputError, match=r"manifest: mass_matrix outputs: \[\['M', 3\]\], the generator's "
                                            r"are \[\['M', 9\]\]"):
        Robot(robot.model, d)
    manifest["functions"]["mass_matrix"]["outputs"] = [["M", 9]]
    manifest["functions"]["mass_matrix"]["shapes"]["M"] = [9]          # the flat size, a vector's shape
    (d / "manifest.json").write_text(json.dumps(manifest))
    with pytest.raises(RdmInputError, match=r"manifest: mass_matrix shapes: .*'M': \[9\]\}, the generator's "
                                            r"are .*'M': \[3, 3\]\}"):
        Robot(robot.model, d)


def _render(model, fns, backend, level):
    meta = {"version": "test", "backend": backend, "digest": model.digest, "source": "x.yaml",
            "description": model.name, "convention": model.convention, "dof": model.dof, "level": level}
    return emit.render(model.name, fns, BY_NAME, meta)[1]


@pytest.mark.parametrize("name", ROBOTS)
def test_ir_count_is_what_the_c_computes(name):
    """opcount.count on the IR equals the operations of the emitted C text (count_source, above) for
    every function at every level."""
    model = load_model(robot_path(name))
    for level in LEVELS:
        fns = [derive(spec, chain(model, level), get_backend("casadi")) for spec in SPECS]
        in_c = count_source(_render(model, fns, "casadi", level))
        for fn in fns:
            assert opcount.count(fn) == in_c[fn.name], (name, level, fn.name)


def test_manifest_counts_are_the_ir_counts(robot):
    """The built module's manifest and its C file agree with the IR count of a fresh derivation."""
    src = (robot.directory / f"{robot.name}.c").read_text()
    in_c = count_source(src)
    ch = chain(robot.model, robot.manifest["level"])
    for fname, info in robot.manifest["functions"].items():
        fn = derive(BY_NAME[fname], ch, get_backend(robot.backend))
        assert info["ops"] == opcount.count(fn) == in_c[fn.name], (robot.name, robot.backend, fname)


def test_reported_op_counts():
    model = load_model(robot_path("rediestro"))
    got = {f: opcount.count(derive(BY_NAME[f], chain(model), get_backend("casadi")))["total"]
           for f in REPORTED_TOTALS}
    assert got == REPORTED_TOTALS


def test_deferred_select_is_defined_by_optimise():
    """A select read before its operands exist (the CasADi back-end's order) becomes l < r ? a : b."""
    b = ir.Builder()
    x, y = b.input(0, 0), b.input(0, 1)
    sel = b.deferred_select(0)
    out = b.op("mul", sel, b.const(2.0))
    lt, a, c = x, b.const(0.25), b.op("add", x, y)
    fn = ir.optimise(ir.Function("f", [("x", 2, "")], [("o", 1, "")], b.nodes, [out], "",
                                 {0: (lt, a, c, y)}))
    ops = [n[0] for n in fn.nodes]
    assert "pending" not in ops and ops.count("select") == 1 and ops.count("lt") == 1
    select = fn.nodes[ops.index("select")]
    assert [fn.nodes[k][0] for k in select[1:]] == ["lt", "add", "in"]


@pytest.mark.parametrize("name", ROBOTS)
def test_a_nan_input_never_gives_a_wrong_finite_output(name):
    """rdm.ir's decision on non-finite inputs: with one input element NaN, an output is NaN, or it is
    finite and then equal to its value for every finite value of that element (the rewrites x - x -> 0,
    0 x -> 0 folded the dependence away). At least one output reads each joint angle."""
    robot = get_robot(name, "casadi")
    n = robot.n
    rng = np.random.default_rng(17)
    for spec in SPECS:
        ins = [rng.uniform(-1.0, 1.0, p.size) for p in spec.inputs(n)]
        for a, port in enumerate(spec.inputs(n)):
            for i in range(port.size):
                def run(value):
                    args = [x.copy() for x in ins]
                    args[a][i] = value
                    return np.concatenate([o.ravel() for o in _call(robot, spec.name, args)])
                with_nan = run(np.nan)
                finite = np.isfinite(with_nan)
                for value in rng.uniform(-2.0, 2.0, 3):
                    assert np.array_equal(run(value)[finite], with_nan[finite]), (name, spec.name, port.name, i)
                if spec.name == "forward_kinematics" and robot.model.links[i].revolute:
                    assert not finite.all(), (name, port.name, i)


_OPS = {"add": lambda a, b: a + b, "sub": lambda a, b: a - b, "mul": lambda a, b: a * b, "div": lambda a, b: a / b,
        "neg": lambda a: -a, "lt": lambda a, b: float(a < b), "select": lambda c, a, b: a if c else b,
        "sin": np.sin, "cos": np.cos, "sqrt": np.sqrt}


def _run_ir(fn, inputs):
    """The IR evaluated node by node in its order (every operand must be defined before it is used)."""
    vals = []
    for n in fn.nodes:
        if n[0] == "in":
            vals.append(float(inputs[n[1]][n[2]]))
        elif n[0] == "const":
            vals.append(n[1])
        else:
            assert all(x < len(vals) for x in n[1:]), n
            vals.append(_OPS[n[0]](*(vals[x] for x in n[1:])))
    return np.array([vals[k] for k in fn.outs])


def test_streamed_schedule_keeps_the_function():
    """ir.schedule (the regressor's streamed C): the same operations and the same outputs as the plain
    order, every operand defined before use; in its C the outputs are stored among the computations."""
    model = load_model(robot_path("stanford"))
    fn = derive(BY_NAME["regressor"], chain(model), get_backend("casadi"))
    plain = ir.optimise(fn)
    assert fn.streamed and not plain.streamed
    assert opcount.count(fn)["total"] == opcount.count(plain)["total"]
    rng = np.random.default_rng(3)
    ins = [rng.normal(size=size) for _, size, _ in fn.inputs]
    assert np.array_equal(_run_ir(fn, ins), _run_ir(plain, ins))
    body = [code for code, _ in emit.body(fn, model.name, emit.trig_batch(fn))]
    stores = [k for k, line in enumerate(body) if line.startswith("Y[")]
    computed = [k for k, line in enumerate(body) if line.startswith("const double") and "=" in line and "[" not in line]
    assert stores[0] < computed[-1] and len(stores) == len(fn.outs)

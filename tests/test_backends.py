"""Back-end agreement (sympy vs CasADi), compiled C vs the pure-Python NumericBackend, and the
hygiene of the generated C (strict compile, includes, no state, no allocation)."""
from __future__ import annotations

import re
import shutil
import subprocess

import numpy as np
import pytest

from conftest import BACKENDS, get_robot, random_q
from rdm.derive.chain import chain
from rdm.derive.functions import BY_NAME, SPECS, derive
from rdm.symbolic.numeric import NumericBackend

FUNCTIONS = [s.name for s in SPECS]
TOL = 1e-10


def _inputs(model, fname, rng, k_norm=None):
    """Random arguments for a function, by input name (sizes from the spec)."""
    args = []
    for port in BY_NAME[fname].inputs(model.dof):
        name, size = port.name, port.size
        if name == "q":
            v = random_q(model, rng)
        elif name in ("w_p", "w_o"):
            v = rng.uniform(0.1, 3.0, size)
        elif name == "wrench":
            v = np.concatenate([rng.normal(0, 20, 3), rng.normal(0, 2, 3)])
        elif name == "tau":
            v = rng.normal(0, 30, size)
        elif name == "K":
            u = rng.normal(size=3)
            v = (k_norm if k_norm is not None else rng.uniform(0, 3)) * u / np.linalg.norm(u)
        else:
            v = rng.normal(0, 1, size)
        assert v.size == size, (fname, name)
        args.append(np.asarray(v, float))
    return args


def _call(robot, fname, args):
    out = getattr(robot, fname)(*args)
    outs = out if isinstance(out, tuple) else (out,)
    return [np.asarray(o, float).ravel() for o in outs]


def _numeric(model, fname, args):
    res = derive(BY_NAME[fname], chain(model), NumericBackend([list(a) for a in args]))
    return [np.asarray(v, float) for v in res.values()]


def _relmax(a, b):
    return float(np.max(np.abs(a - b) / np.maximum(1.0, np.abs(b))))


def _cases(model, fname, seed):
    rng = np.random.default_rng([seed, len(fname), sum(map(ord, fname))])
    if fname == "angle_axis_rates":
        return [_inputs(model, fname, rng, k) for k in (0.0, 1e-8, 1e-4, 0.3, 0.49, 0.51, 1.0, 3.0)]
    return [_inputs(model, fname, rng) for _ in range(3)]


@pytest.mark.parametrize("fname", FUNCTIONS)
def test_sympy_vs_casadi(robot_name, fname):
    a, b = get_robot(robot_name, "sympy"), get_robot(robot_name, "casadi")
    assert set(a.manifest["functions"]) == set(b.manifest["functions"]) == set(FUNCTIONS)
    for args in _cases(a.model, fname, 1):
        for k, (x, y) in enumerate(zip(_call(a, fname, args), _call(b, fname, args))):
            assert np.all(np.isfinite(x)) and np.all(np.isfinite(y)), f"{robot_name}.{fname}: non-finite output"
            e = _relmax(x, y)
            assert e < TOL, f"{robot_name}.{fname} output {k}: sympy vs casadi differ by {e:.3e} (relative)"


@pytest.mark.parametrize("fname", FUNCTIONS)
def test_compiled_vs_numeric_backend(robot_name, fname):
    model = get_robot(robot_name, "casadi").model
    for args in _cases(model, fname, 2):
        ref = _numeric(model, fname, args)
        for be in BACKENDS:
            got = _call(get_robot(robot_name, be), fname, args)
            assert len(got) == len(ref)
            for k, (x, y) in enumerate(zip(got, ref)):
                assert x.shape == y.shape, f"{robot_name}.{fname}[{be}] output {k}: shape {x.shape} vs {y.shape}"
                e = _relmax(x, y)
                assert e < TOL, f"{robot_name}.{fname}[{be}] output {k}: compiled C vs NumericBackend {e:.3e}"


# --------------------------------------------------------------------------- C hygiene
GCC = shutil.which("gcc")
STRICT = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic"]


def _sources(robot):
    d = robot.directory
    return d / f"{robot.name}.c", d / f"{robot.name}.h"


@pytest.mark.skipif(GCC is None, reason="gcc not installed")
def test_c_compiles_cleanly(robot, tmp_path):
    c, h = _sources(robot)
    r = subprocess.run([GCC, *STRICT, "-I", str(c.parent), "-c", str(c), "-o", str(tmp_path / "x.o")],
                       capture_output=True, text=True)
    assert r.returncode == 0 and not r.stderr.strip(), f"{c}: gcc {' '.join(STRICT)} failed:\n{r.stderr[:3000]}"
    # the header alone, included twice (guards), in a TU of its own
    tu = tmp_path / "hdr.c"
    tu.write_text(f'#include "{h.name}"\n#include "{h.name}"\nint rdm_test_dummy;\n')
    r = subprocess.run([GCC, *STRICT, "-I", str(h.parent), "-c", str(tu), "-o", str(tmp_path / "h.o")],
                       capture_output=True, text=True)
    assert r.returncode == 0 and not r.stderr.strip(), f"{h}: header does not compile on its own:\n{r.stderr[:3000]}"


@pytest.mark.skipif(GCC is None, reason="gcc not installed")
def test_published_link_compiles(robot_name, tmp_path):
    """generated/<robot>/<robot>.{c,h} (the symlink to the current build)."""
    get_robot(robot_name, "casadi")
    d = get_robot(robot_name, "casadi").directory.parent.parent / robot_name
    c = d / f"{robot_name}.c"
    assert c.is_file() and (d / f"{robot_name}.h").is_file(), f"missing {c}"
    r = subprocess.run([GCC, *STRICT, "-I", str(d), "-c", str(c), "-o", str(tmp_path / "x.o")],
                       capture_output=True, text=True)
    assert r.returncode == 0 and not r.stderr.strip(), r.stderr[:3000]


def _strip_comments(src):
    src = re.sub(r"/\*.*?\*/", " ", src, flags=re.S)
    return re.sub(r"//[^\n]*", " ", src)


def _statements(src):
    """(depth, text) of every statement / declaration / function header, split at ; { }."""
    out, depth, buf = [], 0, []
    for ch in src:
        if ch in ";{}":
            text = "".join(buf).strip()
            if text:
                out.append((depth, text, ch))
            buf = []
            if ch == "{":
                # an initializer brace at depth 0 (`... = {`) belongs to the same declaration
                depth += 1
            elif ch == "}":
                depth -= 1
        else:
            buf.append(ch)
    return out


def _state_problems(code):
    """Mutable static storage: `static` data without const (any scope), mutable file-scope data."""
    problems = []
    for depth, text, end in _statements(code):
        words = set(re.findall(r"\b\w+\b", text))
        paren, eq = text.find("("), text.find("=")
        is_function = paren >= 0 and (eq < 0 or paren < eq)
        if "static" in words and not is_function and "const" not in words:
            problems.append(f"static non-const data: {text[:80]!r}")
        if depth == 0 and end == ";" and not is_function and "const" not in words and "typedef" not in words:
            problems.append(f"file-scope mutable data: {text[:80]!r}")
    return problems


def test_c_source_hygiene(robot):
    c, _ = _sources(robot)
    src = c.read_text()
    includes = re.findall(r'^\s*#\s*include\s*([<"][^>"]+[>"])', src, re.M)
    assert sorted(includes) == sorted(["<math.h>", f'"{robot.name}.h"']), \
        f"{c}: includes {includes}, expected only <math.h> and its own header"
    code = _strip_comments(src)
    code_np = "\n".join(l for l in code.splitlines() if not l.lstrip().startswith("#"))
    for bad in ("malloc", "calloc", "realloc", "free", "alloca"):
        assert not re.search(rf"\b{bad}\s*\(", code_np), f"{c}: calls {bad}()"
    problems = _state_problems(code_np)
    assert not problems, f"{c}: " + "; ".join(problems[:5])


def test_hygiene_checker_detects_state():
    """The checker must flag the patterns it is meant to catch (guards against a tautology)."""
    bad = "double buf[3];\nvoid f(const double *q, double *o) { static double s = 0; s += q[0]; o[0] = s; }\n"
    found = _state_problems(_strip_comments(bad))
    assert len(found) == 2 and "buf" in found[0] and "static double s" in found[1], found
    ok = "static const double k[2] = {1.0, 2.0};\nvoid f(const double *q, double *o) { const double v = q[0]; o[0] = v * k[1]; }\n"
    assert _state_problems(ok) == [], _state_problems(ok)


def _native_has_fma() -> bool:
    if GCC is None:
        return False
    r = subprocess.run([GCC, "-march=native", "-dM", "-E", "-"], input="", capture_output=True, text=True)
    return r.returncode == 0 and "__FP_FAST_FMA " in r.stdout


@pytest.mark.skipif(not _native_has_fma(), reason="no gcc, or the native target has no fused multiply-add")
def test_fused_build_agrees(robot_name, tmp_path):
    """The generated C compiled for a target with FMA (RDM_FMA -> fma(), the sin/cos helper fused)
    against the module rdm.load built (no FMA at the default -O2): every function, random states,
    plus angles over the sin/cos helper's whole range."""
    import ctypes
    robot = get_robot(robot_name, "casadi")
    c, _ = _sources(robot)
    so = tmp_path / "fused.so"
    r = subprocess.run([GCC, *STRICT, "-O2", "-march=native", "-fPIC", "-shared", "-I", str(c.parent), str(c),
                        "-o", str(so), "-lm"], capture_output=True, text=True)
    assert r.returncode == 0 and not r.stderr.strip(), r.stderr[:3000]
    assert "fma(" in subprocess.run([GCC, "-march=native", "-E", "-P", "-I", str(c.parent), str(c)],
                                    capture_output=True, text=True).stdout, "RDM_FMA did not expand to fma()"
    lib = ctypes.CDLL(str(so))
    model = robot.model
    for fname in FUNCTIONS:
        fn = getattr(lib, f"{model.name}_{fname}")
        cases = _cases(model, fname, 3)
        if fname == "forward_kinematics":
            cases += [[np.full(model.dof, x)] for x in (1e5 + 0.3, -np.pi / 2, 3 * np.pi / 4, 999999.9, 2e6)]
        for args in cases:
            outs = [np.empty(size) for _, size in robot.manifest["functions"][fname]["outputs"]]
            arrays = [np.ascontiguousarray(a, float) for a in args] + outs        # alive across the call
            fn(*[a.ctypes.data_as(ctypes.c_void_p) for a in arrays])
            for k, (x, y) in enumerate(zip(outs, _call(robot, fname, args))):
                e = _relmax(x, y)
                assert e < 1e-12, f"{robot_name}.{fname} output {k}: fused build vs default build {e:.3e}"
            if fname == "forward_kinematics":    # the fused sin/cos helper within ~1 ulp of libm
                for k, (x, y) in enumerate(zip(outs, _numeric(model, fname, args))):
                    err = np.max(np.abs(x - y) / np.maximum(1.0, np.abs(y)))   # a prismatic q may be 1e5 m
                    assert err < 1e-14, f"{robot_name}: fused FK output {k} vs libm at {args[0]}: {err:.2e}"

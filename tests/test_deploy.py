"""The generated C as a deployment builds it: other compilers and flags than rdm's own cffi build
(-O2), called through ctypes, against the default build; C++ callers; non-finite inputs."""
from __future__ import annotations

import ctypes
import shutil
import subprocess

import numpy as np
import pytest

from conftest import ROBOTS, get_robot, random_q, rel_err

STRICT = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic"]
# -O2 -ffast-math without FMA is the build whose reassociation once removed the sin/cos helper's
# rounding (forward_kinematics wrong by 2.3); fast-math may reorder sums, hence 1e-9
FLAGS = {"gcc -O3 -march=native -ffast-math": ("gcc", ["-O3", "-march=native", "-ffast-math"]),
         "gcc -O2 -ffast-math": ("gcc", ["-O2", "-ffast-math"]),
         "gcc -Os": ("gcc", ["-Os"]),
         "gcc -O2": ("gcc", ["-O2"]),
         "clang -O3 -march=native -ffast-math": ("clang", ["-O3", "-march=native", "-ffast-math"]),
         "clang -O2": ("clang", ["-O2"])}
TOL = 1e-9
SAMPLES = 200


def _compile(robot, cc: str, flags: list, target) -> None:
    if shutil.which(cc) is None:
        pytest.skip(f"{cc} is not installed")
    src = robot.directory / f"{robot.name}.c"
    p = subprocess.run([cc, *STRICT, *flags, "-fPIC", "-shared", str(src), "-o", str(target), "-lm"],
                       capture_output=True, text=True)
    assert p.returncode == 0, f"{robot.name}: {cc} {' '.join(flags)}:\n{p.stderr}"


def _inputs(robot, inputs, rng) -> list:
    """One random argument set: q in the joint limits, everything else normal."""
    return [random_q(robot.model, rng) if name == "q" else rng.normal(0.0, 1.0, size) for name, size in inputs]


def _call_ctypes(fn, info, args) -> list:
    outs = [np.empty(size) for _, size in info["outputs"]]
    fn(*[a.ctypes.data_as(ctypes.c_void_p) for a in list(args) + outs])
    return outs


def _call_default(robot, info, args) -> list:
    """The function of the default (cffi, rdm.build.CFLAGS) build, flat arrays."""
    outs = [np.empty(size) for _, size in info["outputs"]]
    getattr(robot.lib, info["symbol"])(*[robot.ffi.from_buffer("double[]", a) for a in list(args) + outs])
    return outs


@pytest.mark.parametrize("build", FLAGS)
@pytest.mark.parametrize("name", ROBOTS)
def test_deployment_builds_agree_with_the_default_build(name, build, tmp_path):
    robot = get_robot(name, "casadi")
    cc, flags = FLAGS[build]
    _compile(robot, cc, flags, tmp_path / "lib.so")
    lib = ctypes.CDLL(str(tmp_path / "lib.so"))
    rng = np.random.default_rng(7)
    for fname, info in robot.manifest["functions"].items():
        fn = getattr(lib, info["symbol"])
        fn.restype = None
        worst = 0.0
        for _ in range(SAMPLES if fname != "forward_kinematics" else 2000):
            args = _inputs(robot, info["inputs"], rng)
            for (oname, _), got, want in zip(info["outputs"], _call_ctypes(fn, info, args),
                                            _call_default(robot, info, args)):
                worst = max(worst, rel_err(got, want))
        assert worst < TOL, f"{name}: {build}: {fname} differs from the default build by {worst:.3e} (relative)"


def test_header_serves_cpp_callers(tmp_path):
    """The header compiles as C++ and its functions link against the C object (extern "C")."""
    robot = get_robot("planar3", "casadi")
    d = robot.directory
    header = d / "planar3.h"
    p = subprocess.run(["g++", "-x", "c++", "-fsyntax-only", "-Wall", "-Wextra", "-Werror", "-pedantic", str(header)],
                       capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    (tmp_path / "main.cpp").write_text(
        '#include <cstdio>\n#include "planar3.h"\n'
        "int main() {\n"
        "    const double q[PLANAR3_DOF] = {0.3, -0.7, 1.1};\n"
        "    double g[PLANAR3_DOF];\n"
        "    planar3_gravity(q, g);\n"
        '    std::printf("%.17g %.17g %.17g\\n", g[0], g[1], g[2]);\n'
        "}\n")
    obj = tmp_path / "planar3.o"
    for cmd in (["gcc", *STRICT, "-O2", "-c", str(d / "planar3.c"), "-o", str(obj)],
                ["g++", "-Wall", "-Wextra", "-Werror", "-I", str(d), str(tmp_path / "main.cpp"), str(obj),
                 "-o", str(tmp_path / "main"), "-lm"]):
        p = subprocess.run(cmd, capture_output=True, text=True)
        assert p.returncode == 0, f"{' '.join(cmd)}:\n{p.stderr}"
    out = subprocess.run([str(tmp_path / "main")], capture_output=True, text=True, check=True).stdout
    g = np.array(out.split(), float)
    assert rel_err(g, robot.gravity(np.array([0.3, -0.7, 1.1]))) < 1e-15


@pytest.mark.parametrize("name", ROBOTS)
def test_non_finite_inputs_reach_every_dependent_output(name):
    """What the header promises: an output that depends on an input element (it changes when that
    element changes) is NaN or infinite when the element is NaN or +-inf; nothing crashes or hangs."""
    robot = get_robot(name, "casadi")
    rng = np.random.default_rng(11)
    for fname, info in robot.manifest["functions"].items():
        base = _inputs(robot, info["inputs"], rng)
        want = _call_default(robot, info, base)
        for j, (iname, size) in enumerate(info["inputs"]):
            for i in range(size):
                moved = [a.copy() for a in base]
                moved[j][i] += 0.37
                dependent = [np.abs(a - b) > 0 for a, b in zip(_call_default(robot, info, moved), want)]
                for bad in (np.nan, np.inf, -np.inf):
                    args = [a.copy() for a in base]
                    args[j][i] = bad
                    for (oname, _), out, dep in zip(info["outputs"], _call_default(robot, info, args), dependent):
                        finite = np.isfinite(out) & dep
                        assert not finite.any(), (f"{name}: {fname}({iname}[{i}] = {bad}): {oname}"
                                                  f"{np.flatnonzero(finite).tolist()} stayed finite")


@pytest.mark.parametrize("build", [*FLAGS, "gcc -O3"])
def test_the_runtime_loop_compiles_strict_at_every_deployment_flag(red, build, tmp_path):
    """runtime/csrc (rt.c, ca.c, geometry.c) with the robot's generated code, as a target would build
    the loop: warning-free (gcc -O3's flow analysis once flagged geometry.c's simplex indices)."""
    from runtime import core
    cc, flags = FLAGS.get(build, ("gcc", ["-O3"]))
    if shutil.which(cc) is None:
        pytest.skip(f"{cc} is not installed")
    (tmp_path / "rt_cfg.h").write_text(core.cfg_header(red.name, red.dof))
    for f in ("rt.c", "ca.c", "geometry.c"):
        p = subprocess.run([cc, *STRICT, *flags, "-I", str(tmp_path), "-I", str(red.directory), "-I", str(core.CSRC),
                            "-c", str(core.CSRC / f), "-o", str(tmp_path / f"{f}.o")], capture_output=True, text=True)
        assert p.returncode == 0, f"{f}: {cc} {' '.join(flags)}:\n{p.stderr}"

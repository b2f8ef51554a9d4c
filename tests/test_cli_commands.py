"""`rdm report`, `rdm generate --level` and `rdm demo` as a user runs them (a child process in an empty
folder), their printed numbers checked against the build's manifest and against Pinocchio."""
from __future__ import annotations

import json
import re
import subprocess
import sys

import numpy as np
import pytest

import reference as ref
from conftest import ROOT, get_robot

# REDIESTRO's op counts (casadi, level 3) as README.md and bench/REPORT.md print them
README_TOTALS = {"inverse_dynamics": 1030, "mass_matrix": 702, "bias_forces": 985, "gravity": 126, "coriolis": 816,
                 "pose_jacobian_jdot": 519, "angle_axis_rates": 173, "rr_products": 657, "jacobian": 301,
                 "coriolis_matrix": 2375}
ROW = re.compile(r"^\| `(\w+)` \| (\d+) \| (\d+) \| (\d+) \|", re.M)


def _rdm(*args, cwd):
    p = subprocess.run([sys.executable, "-m", "rdm", *args], cwd=cwd, capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, f"rdm {' '.join(args)}: exit {p.returncode}\n{p.stderr}"
    assert "Traceback" not in p.stderr, p.stderr
    return p.stdout


def _manifest(out, robot):
    return json.loads((out / robot / "manifest.json").read_text())


def _table(text):
    return {name: tuple(map(int, nums)) for name, *nums in ROW.findall(text)}


def test_report_table_is_the_manifest(tmp_path):
    out = tmp_path / "gen"
    rows = _table(_rdm("report", "planar3", "--out", str(out), cwd=tmp_path))
    m = _manifest(out, "planar3")
    assert set(rows) == set(m["functions"]), (sorted(rows), sorted(m["functions"]))
    for name, info in m["functions"].items():
        ops = info["ops"]
        assert rows[name] == (ops["add"], ops["mul"], ops["total"]), (name, rows[name], ops)
        assert ops["add"] + ops["mul"] == ops["total"]


def test_report_of_rediestro_prints_the_readme_counts(tmp_path):
    rows = _table(_rdm("report", cwd=tmp_path))
    m = _manifest(ROOT / "generated", "rediestro")
    assert m["level"] == 3 and m["backend"] == "casadi"
    for name, total in README_TOTALS.items():
        assert rows[name][2] == m["functions"][name]["ops"]["total"] == total, (name, rows[name], total)


def test_generate_level_builds_that_level(tmp_path):
    out = tmp_path / "gen"
    _rdm("generate", "planar3", "--level", "1", "--out", str(out), "--quiet", cwd=tmp_path)
    low = _manifest(out, "planar3")
    assert low["level"] == 1
    assert "(casadi back-end, level 1)" in (out / "planar3" / "planar3.h").read_text()
    _rdm("generate", "planar3", "--out", str(out), "--quiet", cwd=tmp_path)
    top = _manifest(out, "planar3")
    assert top["level"] == 3 and top["build_key"] != low["build_key"]
    # level 1 keeps the physical frames (no twisted-frame steps, no U matrix): more work somewhere
    more = [f for f in low["functions"] if low["functions"][f]["ops"]["total"] > top["functions"][f]["ops"]["total"]]
    assert more, "the level-1 build counts the same operations as level 3 everywhere"


def test_generate_level_out_of_range_is_a_usage_error(tmp_path):
    p = subprocess.run([sys.executable, "-m", "rdm", "generate", "planar3", "--level", "4", "--out", str(tmp_path)],
                       cwd=tmp_path, capture_output=True, text=True, timeout=60)
    assert p.returncode == 2 and "Traceback" not in p.stderr
    assert p.stderr.strip().splitlines()[-1].startswith("rdm generate: error: argument --level: invalid choice: 4")
    assert not any(tmp_path.iterdir())


def _printed_vector(label, text):
    m = re.search(re.escape(label) + r"\s*\[([^\]]*)\]", text)
    assert m, f"no '{label}' in\n{text}"
    return np.array(m.group(1).split(), float)


def _check_demo(name, text, q):
    """Gravity torques as printed (2 decimals) against Pinocchio; the free fall conserves energy."""
    pin = pytest.importorskip("pinocchio")
    g = _printed_vector("gravity torques [Nm]:", text)
    pm = ref.pinocchio_model(get_robot(name, "casadi").model)
    want = pin.computeGeneralizedGravity(pm, pm.createData(), q)
    assert np.all(np.abs(g - want) <= 0.005 + 1e-9), (name, g, want)
    drift = float(re.search(r"max \|energy drift\| / max kinetic = (\S+)", text).group(1))
    assert drift < 1e-6, f"{name}: free fall energy drift {drift}"


def test_demo_planar3(tmp_path):
    text = _rdm("demo", "planar3", "--out", str(tmp_path / "gen"), cwd=tmp_path)
    _check_demo("planar3", text, np.zeros(3))
    assert (tmp_path / "runs" / "demo" / "free_fall.png").stat().st_size > 0


def test_demo_rediestro(tmp_path):
    text = _rdm("demo", cwd=tmp_path)
    q = np.radians([0.0, -11.01, 91.94, 113.93, -2.26, 150.25, 63.76])     # Table B-1's isotropic pose
    _check_demo("rediestro", text, q)
    cond = float(re.search(r"cond\(J, linear rows / L\) = (\S+)", text).group(1))
    assert 1.0 <= cond < 1.01, f"the isotropic configuration's condition number is {cond}"
    assert (tmp_path / "runs" / "table5-3" / "summary.json").is_file()


def test_generate_functions_builds_just_those(tmp_path):
    """`rdm generate --functions` (and rdm.load(functions=...)): only those kernels, in the API's order,
    keyed apart from the full build; they agree with the full build's."""
    import rdm
    out = tmp_path / "gen"
    _rdm("generate", "planar3", "--functions", "jacobian, inverse_dynamics,jacobian", "--out", str(out), "--quiet",
         cwd=tmp_path)
    assert list(_manifest(out, "planar3")["functions"]) == ["jacobian", "inverse_dynamics"]
    part = rdm.load("planar3", out=out, functions=["inverse_dynamics"])
    assert list(part.manifest["functions"]) == ["inverse_dynamics"]
    full = get_robot("planar3", "casadi")
    q = np.array([0.3, -0.7, 1.1])
    assert np.array_equal(part.inverse_dynamics(q, q, q), full.inverse_dynamics(q, q, q))


@pytest.mark.parametrize("names, problem", [("jacobian,nope", "unknown function 'nope'"), (",", "names no function")])
def test_generate_functions_refuses_what_is_not_the_api(tmp_path, names, problem):
    p = subprocess.run([sys.executable, "-m", "rdm", "generate", "planar3", "--functions", names, "--out",
                        str(tmp_path / "gen")], cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert p.returncode == 2 and "Traceback" not in p.stderr
    line, = p.stderr.strip().splitlines()
    assert f"functions: {problem} (the API's: forward_kinematics, jacobian," in line, line
    assert not any(tmp_path.iterdir())

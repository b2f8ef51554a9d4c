"""Robot descriptions: the shipped ones validate; bad input is rejected with one line, exit 2, and
nothing written."""
import copy
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from rdm.errors import RdmInputError
from rdm.model import load_model, parse

ROOT = Path(__file__).resolve().parents[1]
ROBOTS = sorted((ROOT / "robots").glob("*.yaml"))
BASE = yaml.safe_load((ROOT / "robots" / "rediestro.yaml").read_text())


def test_shipped_robots_validate():
    names = set()
    for p in ROBOTS:
        m = load_model(p)
        names.add(m.name)
        assert m.total_mass > 0
        for l in m.links:
            assert np.all(np.linalg.eigvalsh(np.array(l.inertia)) >= -1e-12)
    assert {"rediestro", "planar3", "stanford"} <= names


def test_rediestro_units_and_inertia_sign():
    m = load_model(ROOT / "robots" / "rediestro.yaml")
    assert m.convention == "modified" and m.dof == 7
    assert m.links[0].d == pytest.approx(0.95229)
    assert m.links[1].alpha == pytest.approx(math.radians(-58.31))
    assert m.tool_position == pytest.approx((0.23444, 0, 0))
    assert m.links[1].upper == pytest.approx(math.radians(35))
    # Table B-4: tensor off-diagonals are minus the tabulated products; Izz positive
    I1 = np.array(m.links[0].inertia)
    assert I1[1, 2] == pytest.approx(-0.3689) and I1[2, 2] == pytest.approx(0.62745)
    assert m.links[0].motor.rotor_inertia == 10.1
    assert m.links[4].motor.counts_per_rad == pytest.approx(1000 * 4 * 160 / (2 * math.pi))
    assert m.total_mass == pytest.approx(17.313 + 5.580 + 28.586 + 7.390 + 5.987 + 2.557 + 0.200)


def _mutate(path, value):
    d = copy.deepcopy(BASE)
    node = d
    for k in path[:-1]:
        node = node[k]
    if value is KeyError:
        del node[path[-1]]
    else:
        node[path[-1]] = value
    return d


BAD = [
    (("links", 0, "mass"), -1.0, "links[0].mass", "must be >= 0"),
    (("links", 2, "com"), [0, 0], "links[2].com", "expected 3 numbers"),
    (("links", 1, "dh", "a"), float("nan"), "links[1].dh.a", "finite"),
    (("links", 1, "dh", "d"), float("inf"), "links[1].dh.d", "finite"),
    (("links", 3, "joint"), "spherical", "links[3].joint", "must be one of"),
    (("convention",), "craig", "convention", "must be one of"),
    (("name",), "../etc/passwd", "name", "safe C identifier"),
    (("name",), "Robot-1", "name", "safe C identifier"),
    (("links", 0, "inertia", "xx"), -0.5, "links[0].inertia", "not positive semi-definite"),
    (("links", 6, "inertia"), {"xx": 0.001, "yy": 0.001, "zz": 0.01, "xy": 0, "yz": 0, "zx": 0},
     "links[6].inertia", "triangle inequality"),
    (("links", 0, "colour"), "red", "links[0].colour", "unknown key"),
    (("links", 0, "mass"), KeyError, "links[0].mass", "missing"),
    (("links", 0, "mass"), "heavy", "links[0].mass", "expected a number"),
    (("gravity",), [0, 0, -9.81, 0], "gravity", "expected 3 numbers"),
    (("links",), [], "links", "non-empty"),
    (("units",), {"length": "furlong"}, "units.length", "must be one of"),
    (("links", 0, "motor", "gear_ratio"), 0, "links[0].motor.gear_ratio", "> 0"),
    (("inertia_convention",), KeyError, "inertia_convention", "must be one of"),
]


@pytest.mark.parametrize("path,value,field,problem", BAD, ids=[b[2] + ":" + b[3] for b in BAD])
def test_bad_input_names_field(path, value, field, problem):
    with pytest.raises(RdmInputError) as e:
        parse(_mutate(path, value), "x.yaml")
    assert e.value.field == field
    assert problem in e.value.problem
    assert "\n" not in str(e.value)


def _run(*args, cwd):
    return subprocess.run([sys.executable, "-m", "rdm", *args], cwd=cwd, capture_output=True, text=True)


@pytest.mark.parametrize("text,expect", [
    ("name: [unclosed\n", "malformed YAML"),
    (yaml.safe_dump(_mutate(("links", 0, "mass"), -3.0)), "links[0].mass: must be >= 0"),
    (yaml.safe_dump(_mutate(("name",), "bad name")), "name: must be a safe C identifier"),
    (yaml.safe_dump(_mutate(("links", 4, "inertia", "zz"), 5.0)), "triangle inequality"),
])
@pytest.mark.parametrize("cmd", ["check", "generate"])
def test_cli_rejects_bad_file_without_traceback_or_output(tmp_path, text, expect, cmd):
    bad = tmp_path / "bad.yaml"
    bad.write_text(text)
    out = tmp_path / "gen"
    args = [cmd, str(bad)] + (["--out", str(out)] if cmd == "generate" else [])
    r = _run(*args, cwd=tmp_path)
    assert r.returncode == 2, r.stderr
    assert expect in r.stderr
    assert "Traceback" not in r.stderr and len(r.stderr.strip().splitlines()) == 1
    assert not out.exists() or not any(out.iterdir())


def test_cli_missing_file(tmp_path):
    r = _run("check", str(tmp_path / "nope.yaml"), cwd=tmp_path)
    assert r.returncode == 2 and "cannot read" in r.stderr


def test_cli_check_summary():
    r = _run("check", "robots/rediestro.yaml", cwd=ROOT)
    assert r.returncode == 0, r.stderr
    assert "dof          7 (RRRRRRR)" in r.stdout and "modified DH" in r.stdout
    assert "67.613 kg" in r.stdout
    r = _run("check", "robots/stanford.yaml", cwd=ROOT)
    assert "RRPRRR" in r.stdout and "standard DH" in r.stdout

"""Issue 8, input files: hostile or mistaken robot files get one line naming the file, the line and the
field (never a traceback, a hang or gigabytes of memory); units, plausible magnitudes and a singular
M(q) are checked."""
import copy
import os
import re
import subprocess
import sys
import threading
import time
import tracemalloc
from decimal import Decimal
from pathlib import Path

import numpy as np
import pytest
import yaml

import rdm
from rdm import yamlsafe
from rdm.errors import MAX_FILE_BYTES, RdmInputError, read_text
from rdm.model import load_model, parse, summary

ROOT = Path(__file__).resolve().parents[1]
ROBOTS = ROOT / "robots"
TEXT = (ROBOTS / "rediestro.yaml").read_text()
PLANAR = yaml.safe_load((ROBOTS / "planar3.yaml").read_text())
ZERO_INERTIA = {"xx": 0, "yy": 0, "zz": 0, "xy": 0, "yz": 0, "zx": 0}


def _variant(tmp_path, old, new, text=TEXT):
    assert old in text
    p = tmp_path / "r.yaml"
    p.write_text(text.replace(old, new, 1))
    return p


def _refused(path) -> RdmInputError:
    with pytest.raises(RdmInputError) as e:
        load_model(path)
    assert "\n" not in str(e.value)
    return e.value


def _line(text, needle):
    return text[:text.index(needle)].count("\n") + 1


# ------------------------------------------------------------------------------- the file itself
def test_fifo_refused_within_a_second(tmp_path):
    fifo = tmp_path / "r.yaml"
    os.mkfifo(fifo)
    result = {}

    def read():
        try:
            read_text(fifo)
            result["text"] = True
        except RdmInputError as e:
            result["error"] = str(e)

    t = threading.Thread(target=read, daemon=True)
    t.start()
    t.join(1.0)
    if t.is_alive():                     # unblock the reader so the test process can end
        with open(fifo, "w"):
            pass
        t.join(5)
        pytest.fail("reading a FIFO blocked")
    assert result == {"error": f"{fifo}: file: is a FIFO (named pipe), not a regular file"}


def test_directory_refused(tmp_path):
    assert str(_refused(tmp_path)) == f"{tmp_path}: file: is a directory, not a regular file"


def test_oversized_file_refused_before_reading(tmp_path):
    p = tmp_path / "r.yaml"
    p.write_text(TEXT + "# " + "x" * (11 * 2**20) + "\n")
    t = time.perf_counter()
    e = _refused(p)
    assert time.perf_counter() - t < 1.0
    assert e.field == "file" and f"more than the limit of {MAX_FILE_BYTES} bytes (10 MiB)" in e.problem


def test_binary_file_refused(tmp_path):
    p = tmp_path / "r.yaml"
    p.write_bytes(TEXT.encode() + b"\x00\x01\x02\xff")
    e = _refused(p)
    assert e.field == "file" and e.problem.startswith("binary file (NUL byte at line")


def test_latin1_file_names_line_and_byte(tmp_path):
    p = tmp_path / "r.yaml"
    p.write_bytes(TEXT.replace("(McGill CIM)", "(Universit\xe9 McGill)").encode("latin-1"))
    e = _refused(p)
    assert e.field == "file"
    assert e.problem == "not UTF-8 text: byte 0xe9 at line 1, column 94 (save the file as UTF-8)"


def test_utf8_with_bom_accepted(tmp_path):
    p = tmp_path / "r.yaml"
    p.write_bytes(b"\xef\xbb\xbf" + TEXT.encode())
    assert load_model(p).name == "rediestro"


def _cli_in_limits(*args):
    """`rdm ARGS` in a child limited to 2 GiB of address space and 20 s."""
    code = ("import resource, sys; resource.setrlimit(resource.RLIMIT_AS, (2 << 30, 2 << 30)); "
            "from rdm.cli import main; sys.exit(main(sys.argv[1:]))")
    t = time.perf_counter()
    r = subprocess.run([sys.executable, "-c", code, *args], cwd=ROOT, capture_output=True, text=True, timeout=20)
    return r, time.perf_counter() - t


def test_cli_check_dev_zero():
    r, elapsed = _cli_in_limits("check", "/dev/zero")
    assert r.returncode == 2, r.stderr
    assert r.stderr == "rdm: /dev/zero: file: is a character device, not a regular file\n"
    assert elapsed < 10


@pytest.mark.parametrize("name,content,expect", [
    ("deep.yaml", "links: " + "[" * 10000 + "]" * 10000 + "\n", "line 1: nested deeper than 64 levels"),
    ("int.yaml", TEXT.replace("mass: 17.313", "mass: " + "9" * 400), "links[0].mass: integer of 400 digits"),
    ("latin.yaml", b"name: caf\xe9\n", "file: not UTF-8 text: byte 0xe9 at line 1, column 10"),
])
def test_cli_bad_text_is_one_line(tmp_path, name, content, expect):
    p = tmp_path / name
    p.write_bytes(content if isinstance(content, bytes) else content.encode())
    r, _ = _cli_in_limits("check", str(p))
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert len(r.stderr.splitlines()) == 1 and expect in r.stderr and r.stderr.startswith(f"rdm: {p}: ")


# ------------------------------------------------------------------------------------ the YAML
def test_alias_bomb_in_description_bounded(tmp_path):
    rows = ["  - &a0 [x, x, x, x, x, x, x, x, x, x]"]
    rows += [f"  - &a{i} [{', '.join([f'*a{i - 1}'] * 10)}]" for i in range(1, 8)]    # 10^8 x's expanded
    p = _variant(tmp_path, "description: 7R redundant arm of the thesis, Appendix B (Tables B-1 to B-6)",
                 "description:\n" + "\n".join(rows))
    tracemalloc.start()
    t = time.perf_counter()
    try:
        e = _refused(p)
        elapsed, peak = time.perf_counter() - t, tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert e.field.startswith("line 6: description[") and e.problem == (
        f"more than {yamlsafe.MAX_NODES} nodes after expanding aliases")
    assert elapsed < 2.0 and peak < 100e6


def test_node_count_capped_while_composing(tmp_path):
    p = tmp_path / "r.yaml"
    p.write_text("links: [" + ",".join(["0"] * (yamlsafe.MAX_NODES + 10)) + "]\n")     # 200 KB
    assert str(_refused(p)) == f"{p}: line 1: more than {yamlsafe.MAX_NODES} nodes"


def test_recursive_alias_refused():
    with pytest.raises(RdmInputError) as e:
        yamlsafe.parse("description: &d [1, *d]\n", "r.yaml")
    assert str(e.value) == "r.yaml: line 1: description[1]: an alias refers to a list or mapping that contains it"


def test_duplicate_key_refused_with_line(tmp_path):
    p = _variant(tmp_path, "    mass: 17.313\n", "    mass: 3.375\n    mass: 3000\n")
    assert str(_refused(p)) == f"{p}: line {_line(TEXT, 'mass: 17.313') + 1}: links[0].mass: duplicate key"


def test_errors_name_the_line_before_the_field_path(tmp_path):
    p = _variant(tmp_path, "mass: 5.580", "mass: -5.580")
    assert str(_refused(p)) == f"{p}: line {_line(TEXT, 'mass: 5.580')}: links[1].mass: must be >= 0, got -5.58"


@pytest.mark.parametrize("written,value", [("1e-2", 0.01), ("3.7e0", 3.7), ("1E3", 1000.0), ("-.5e+3", -500.0),
                                           ("-.5", -0.5), ("2.5", 2.5), ("7", 7), ("0x10", 16)])
def test_numbers_as_people_write_them(written, value):
    v = yamlsafe.parse(f"v: {written}\n", "x.yaml").data["v"]
    assert v == value and type(v) is type(value)


def test_exponent_numbers_in_a_robot(tmp_path):
    p = _variant(tmp_path, "mass: 17.313", "mass: 17313e-3")
    p.write_text(p.read_text().replace("mass: 5.580", "mass: 5.58e0"))
    m = load_model(p)
    assert m.links[0].mass == 17.313 and m.links[1].mass == 5.58


def test_number_too_large_for_a_double(tmp_path):
    e = _refused(_variant(tmp_path, "mass: 17.313", "mass: 1e400"))
    assert e.field.endswith("links[0].mass") and e.problem == "'1e400' is too large for a double"


def test_control_character_names_the_line():
    with pytest.raises(RdmInputError) as e:
        yamlsafe.parse("a: 1\nb: \x07\n", "x.yaml")
    assert str(e.value) == "x.yaml: line 2: unacceptable character U+0007 (control characters are not allowed)"


# ------------------------------------------------------------------------------ the robot model
def test_identifier_with_trailing_newline_refused(tmp_path):
    e = _refused(_variant(tmp_path, "name: rediestro", 'name: "rediestro\\n"'))
    assert e.field == "line 4: name" and "safe C identifier" in e.problem
    e = _refused(_variant(tmp_path, "name: link3", 'name: "link3\\n"'))
    assert e.field.endswith("links[2].name")


@pytest.mark.parametrize("value,problem", [("[1, 2]", "expected text, got list"),
                                           ("{a: 1}", "expected text, got dict"),
                                           ("x" * 5000, "5000 characters, more than 4096")])
def test_free_text_must_be_short_text(tmp_path, value, problem):
    old = "description: 7R redundant arm of the thesis, Appendix B (Tables B-1 to B-6)"
    e = _refused(_variant(tmp_path, old, f"description: {value}"))
    assert e.field.endswith("description") and e.problem == problem


def test_free_text_kept_verbatim(tmp_path):
    m = load_model(_variant(tmp_path, 'source: "Thesis Appendix B, Tables B-1..B-6"', 'source: "*/ x /* y"'))
    assert m.source == "*/ x /* y" and m.description.startswith("7R redundant arm")


# ------------------------------------------------------------------------------------------ units
def test_shipped_robots_state_every_unit_and_keep_their_si_numbers(tmp_path):
    for name in ("rediestro", "planar3", "stanford"):
        text = (ROBOTS / f"{name}.yaml").read_text()
        line = next(l for l in text.splitlines() if l.startswith("units:"))
        assert all(f"{q}:" in line for q in ("length", "angle", "mass", "com", "inertia"))
        length = "mm" if name == "rediestro" else "m"
        old = _variant(tmp_path, line, f"units: {{length: {length}, angle: deg}}", text)
        a, b = load_model(ROBOTS / f"{name}.yaml"), load_model(old)
        assert repr(a.links) == repr(b.links) and a.digest == b.digest


def test_com_in_mm_with_units_com(tmp_path):
    def in_mm(match):
        return "com: [" + ", ".join(str(Decimal(x) * 1000) for x in match.group(1).split(",")) + "]"

    text = re.sub(r"com: \[([^]]*)\]", in_mm, TEXT.replace("com: m,", "com: mm,"))
    assert "com: [-1.1000, -117.6000, -153.9000]" in text
    mm, si = load_model(_variant(tmp_path, TEXT, text)), load_model(ROBOTS / "rediestro.yaml")
    for a, b in zip(mm.links, si.links):
        assert a.com == pytest.approx(b.com, rel=1e-15, abs=1e-18)
    assert dict(mm.units)["com"] == "mm"


def test_com_written_in_mm_but_read_as_m_refused(tmp_path):
    p = _variant(tmp_path, "com: [-0.0011, -0.1176, -0.1539]", "com: [-1.1, -117.6, -153.9]")
    e = _refused(p)
    assert e.field == f"line {_line(TEXT, 'com: [-0.0011')}: links[2].com"
    assert e.problem.startswith("193.7 m from the frame origin, more than 4 x the arm's reach (3.21 m) + 1 m")
    assert "units.com" in e.problem
    e = _refused(_variant(tmp_path, "com: [-0.0011, -0.1176, -0.1539]", "com: [212, 0, 0]"))
    assert e.field.endswith("links[2].com") and "units.com" in e.problem


@pytest.mark.parametrize("unit,scale", [("kg mm^2", 1e6), ("g cm^2", 1e7), ("kg cm^2", 1e4), ("g mm^2", 1e9)])
def test_inertia_and_mass_units(tmp_path, unit, scale):
    d = copy.deepcopy(PLANAR)
    d["units"] = {"length": "m", "angle": "deg", "mass": "g", "inertia": unit}
    for l in d["links"]:
        l["mass"] *= 1000
        l["inertia"] = {k: v * scale for k, v in l["inertia"].items()}
    a, b = parse(d, "x.yaml"), load_model(ROBOTS / "planar3.yaml")
    for la, lb in zip(a.links, b.links):
        assert la.mass == pytest.approx(lb.mass, rel=1e-15)
        assert np.array(la.inertia) == pytest.approx(np.array(lb.inertia), rel=1e-14)


def test_unknown_unit_refused():
    d = copy.deepcopy(PLANAR)
    d["units"] = {"inertia": "lb ft^2"}
    with pytest.raises(RdmInputError) as e:
        parse(d, "x.yaml")
    assert e.value.field == "units.inertia" and "kg m^2, kg cm^2, kg mm^2, g cm^2, g mm^2" in e.value.problem


def test_check_prints_the_units_it_applied():
    s = summary(load_model(ROBOTS / "rediestro.yaml"))
    assert "units        length mm, angle deg, mass kg, com m, inertia kg m^2" in s


# ----------------------------------------------------------------------------------- magnitudes
@pytest.mark.parametrize("old,new,field,problem", [
    ("mass: 17.313", "mass: 1.0e+308", "links[0].mass",
     "1e+308 kg is outside the plausible range (|value| <= 1e+06 kg)"),
    ("d: 952.29", "d: 1e200", "links[0].dh.d", "1e+200 mm is outside the plausible range (|value| <= 1000 m)"),
    ("xx: 0.89926", "xx: 1e300", "links[0].inertia.xx", "outside the plausible range (|value| <= 1e+06 kg m^2)"),
    ("gravity: [0, 0, -9.81]", "gravity: [0, 0, -1e5]", "gravity[2]", "outside the plausible range"),
    ("rotor_inertia: 10.1", "rotor_inertia: 1e300", "links[0].motor.rotor_inertia", "outside the plausible range"),
    ("lower: -170, upper: 170}\n    mass: 17.313", "lower: -1e300, upper: 170}\n    mass: 17.313",
     "links[0].limits.lower", "-1e+300 deg is outside the plausible range (|value| <= 1000 rad)"),
    ("dac_bits: 12", "dac_bits: 12.5", "interface.dac_bits", "must be an integer"),
    ("amplifier_gain: 1.2", "amplifier_gain: 0", "interface.amplifier_gain", "must be > 0"),
    ("max_force: [200, 200, 400]", "max_force: [200, 200, 1e300]", "force_sensor.max_force[2]", "plausible range"),
])
def test_implausible_magnitudes_refused(tmp_path, old, new, field, problem):
    e = _refused(_variant(tmp_path, old, new))
    assert e.field.split(": ", 1)[1] == field and problem in e.problem


# ---------------------------------------------------------------------------- a singular M(q)
def _planar(edit):
    d = copy.deepcopy(PLANAR)
    edit(d)
    return parse(d, "x.yaml")


def _massless_tip(d):
    d["links"][2].update(mass=0, inertia=ZERO_INERTIA)


def _coaxial_pair(d):
    # a massless joint on link 3's axis: q_spin = -q_3 moves nothing
    d["links"].insert(2, {"name": "spin", "joint": "revolute", "dh": {"alpha": 0, "a": 0.75, "d": 0, "theta": 0},
                          "mass": 0, "com": [0, 0, 0], "inertia": ZERO_INERTIA})
    d["links"][3]["dh"]["a"] = 0


def test_massless_tip_joint_named():
    from rdm.checks import singular_joints
    m = _planar(_massless_tip)
    assert singular_joints(m) == [("link3", "joint 3 moves no mass, inertia or rotor inertia")]
    warnings = [l for l in summary(m).splitlines() if l.startswith("warning")]
    assert warnings == ["warning      link3: joint 3 moves no mass, inertia or rotor inertia: M(q) is singular, "
                        "forward_dynamics and forward_dynamics_derivatives are not generated"]


def test_rotor_inertia_alone_makes_the_tip_joint_regular():
    from rdm.checks import singular_joints
    assert singular_joints(_planar(lambda d: (_massless_tip(d), d["links"][2].update(motor={"rotor_inertia": 0.01}))
                                   )) == []


def test_coaxial_massless_pair_named():
    from rdm.checks import singular_joints
    found = singular_joints(_planar(_coaxial_pair))
    assert [n for n, _ in found] == ["spin", "link3"]
    reason = found[0][1]
    assert found[1][1] == reason
    assert reason.startswith("joints 3 (spin) and 4 (link3) moved together as (")
    assert reason.endswith(") move no mass, inertia or rotor inertia")


@pytest.mark.parametrize("name", ["rediestro", "planar3", "stanford"])
def test_shipped_robots_not_singular(name):
    from rdm.checks import singular_joints
    m = load_model(ROBOTS / f"{name}.yaml")
    assert singular_joints(m) == []
    assert "warning" not in summary(m)


def test_the_plausible_extremes_compile_to_finite_dynamics(tmp_path):
    """Every physical field at its bound: no folded constant overflows, the dynamics stay finite."""
    big = {"xx": 1e6, "yy": 1e6, "zz": 1e6, "xy": 0, "yz": 0, "zx": 0}
    links = [{"joint": j, "dh": {"alpha": 1e3, "a": 1e3, "d": -1e3, "theta": 1e3}, "mass": 1e6,
              "com": [1e3, -1e3, 1e3], "inertia": big, "motor": {"rotor_inertia": 1e6},
              "limits": {"lower": -1e3, "upper": 1e3, "velocity": 1e4}} for j in ("revolute", "prismatic", "revolute")]
    robot = {"name": "extreme", "convention": "modified", "inertia_convention": "tensor",
             "gravity": [1e3, -1e3, 1e3], "tool": {"position": [1e3, -1e3, 1e3], "rpy": [1e3, -1e3, 1e3]},
             "links": links}
    p = tmp_path / "extreme.yaml"
    p.write_text(yaml.safe_dump(robot))
    r = rdm.load(p, out=tmp_path / "gen", quiet=True)
    q = np.full(3, 1e3)
    assert np.all(np.isfinite(r.inverse_dynamics(q, q, q))) and np.all(np.isfinite(r.forward_dynamics(q, q, q)))
    assert np.all(np.isfinite(r.mass_matrix(q)))

"""Issue 8, the API and CLI a new user meets: bundled robots by name from any folder, relative paths,
`rdm --version`, inputs that were silently wrong (byte order, None, strings), keyword arguments,
signatures and docstrings, refused functions, the report's thesis column, the demo's "n/a"."""
from __future__ import annotations

import inspect
import os
import pydoc
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

import rdm
from rdm import generate as gen, loader
from rdm.errors import RdmInputError
from rdm.model import load_model, summary

from conftest import ROOT, get_robot, robot_path

RDM = ROOT / ".venv" / "bin" / "rdm"


def _rdm(*args, cwd, env=None):
    return subprocess.run([str(RDM), *args], cwd=cwd, capture_output=True, text=True, env=env, timeout=300)


# --- bundled robots by name, from any folder --------------------------------------------------------

@pytest.mark.parametrize("args", [("check", "rediestro"), ("report",), ("generate", "planar3", "--quiet")])
def test_cli_finds_bundled_robots_from_any_folder(tmp_path, args):
    r = _rdm(*args, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert "Traceback" not in r.stderr
    assert not any(tmp_path.iterdir())          # a bundled robot's build goes to the checkout's generated/
    if args[0] == "report":
        assert "rediestro (7 dof" in r.stdout and "| `inverse_dynamics` |" in r.stdout


def test_unknown_robot_name_is_one_line(tmp_path):
    r = _rdm("check", "nosuchrobot", cwd=tmp_path)
    assert r.returncode == 2
    assert r.stderr.strip() == ("rdm: robot: no file or bundled robot named 'nosuchrobot' "
                                "(bundled: planar3, rediestro, stanford)")


def test_resolve_robot_and_default_out(tmp_path, monkeypatch):
    assert loader.resolve_robot("planar3").resolve() == robot_path("planar3").resolve()
    assert loader.default_out("rediestro") == ROOT / "generated"
    mine = tmp_path / "rediestro"           # a file of that name wins over the bundled robot
    mine.write_text("x")
    monkeypatch.chdir(tmp_path)
    assert loader.resolve_robot("rediestro") == Path("rediestro")
    assert loader.default_out("rediestro") == tmp_path / "generated"      # absolute, from the cwd
    assert loader.default_out(Path("rediestro")).is_absolute()
    assert loader.resolve_robot("missing.yaml") == Path("missing.yaml")   # reading it names the file
    site = tmp_path / "site" / "rdm" / "robots"                           # rdm installed as a package
    site.mkdir(parents=True)
    shutil.copy(robot_path("planar3"), site / "planar3.yaml")
    monkeypatch.setattr(loader, "BUNDLED", site)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    assert loader.default_out(loader.resolve_robot("planar3")) == tmp_path / "cache" / "rdm" / "generated"
    monkeypatch.delenv("XDG_CACHE_HOME")
    assert loader.default_out(site / "planar3.yaml") == Path.home() / ".cache" / "rdm" / "generated"


def test_wheel_install_ships_robots_templates_and_sources(tmp_path):
    """A regular (non-editable) install: `rdm check rediestro` and `rdm generate planar3` from /tmp,
    the build in the user's cache."""
    src = tmp_path / "src"
    src.mkdir()
    for part in ("pyproject.toml", "README.md"):
        shutil.copy(ROOT / part, src / part)
    for part in ("rdm", "robots", "runtime"):
        shutil.copytree(ROOT / part, src / part, symlinks=True, ignore=shutil.ignore_patterns("__pycache__"))
    py = str(ROOT / ".venv" / "bin" / "python")
    pip = [py, "-m", "pip", "--disable-pip-version-check", "-q"]
    subprocess.run(pip + ["wheel", "--no-deps", "--no-build-isolation", "-w", str(tmp_path / "whl"), str(src)],
                   check=True, capture_output=True, cwd=tmp_path)
    wheel = next((tmp_path / "whl").glob("rdm-*.whl"))
    site = tmp_path / "site"
    subprocess.run(pip + ["install", "--no-deps", "--target", str(site), str(wheel)], check=True,
                   capture_output=True, cwd=tmp_path)
    assert sorted(p.name for p in (site / "rdm" / "robots").iterdir()) == [
        "planar3.yaml", "rediestro.yaml", "stanford.yaml"]
    env = dict(os.environ, PYTHONPATH=str(site), XDG_CACHE_HOME=str(tmp_path / "cache"))
    run = tmp_path / "run"
    run.mkdir()
    where = subprocess.run([py, "-c", "import rdm; print(rdm.__file__)"], cwd=run, env=env,
                           capture_output=True, text=True)
    assert where.stdout.startswith(str(site)), where
    r = subprocess.run([py, "-m", "rdm", "check", "rediestro"], cwd=run, env=env, capture_output=True, text=True)
    assert r.returncode == 0 and "dof          7" in r.stdout, r.stderr
    r = subprocess.run([py, "-m", "rdm", "generate", "planar3", "--quiet"], cwd=run, env=env,
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "cache" / "rdm" / "generated" / "planar3" / "manifest.json").is_file()
    assert not any(run.iterdir())


# --- a user's own file with relative paths -----------------------------------------------------------

def test_generate_relative_file_and_out_from_a_tmp_folder(tmp_path, monkeypatch):
    shutil.copy(robot_path("planar3"), tmp_path / "my.yaml")
    r = _rdm("generate", "my.yaml", "--out", "build", "--quiet", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "build" / "planar3" / "manifest.json").is_file()
    monkeypatch.chdir(tmp_path)
    rob = rdm.load("my.yaml", out="build")          # the same build, found from relative paths
    assert rob.directory.is_absolute() and rob.directory.parent.parent == tmp_path / "build"
    os.chdir(tmp_path / "build")                    # a later change of directory does not matter
    assert rob.mass_matrix(np.zeros(3)).shape == (3, 3)


def test_version():
    r = subprocess.run([str(RDM), "--version"], capture_output=True, text=True)
    assert r.returncode == 0 and r.stdout.strip() == f"rdm {rdm.__version__}"


# --- inputs ------------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def planar():
    return get_robot("planar3", "casadi")


@pytest.fixture(scope="module")
def one_dof(tmp_path_factory):
    d = yaml.safe_load(robot_path("planar3").read_text())
    d["name"], d["links"] = "single", d["links"][:1]
    d.pop("collision")                      # its primitives sit on links 2 and 3
    tmp = tmp_path_factory.mktemp("one_dof")
    (tmp / "single.yaml").write_text(yaml.safe_dump(d))
    return rdm.load(tmp / "single.yaml", out=tmp / "gen")


def test_big_endian_inputs_are_converted(planar):
    q, qd, qdd = np.array([0.3, -0.2, 0.5]), np.array([1.0, 2.0, -1.0]), np.array([0.5, 0.1, 0.2])
    w = np.arange(6.0)
    tau = planar.inverse_dynamics(q, qd, qdd, w)
    big = [a.astype(">f8") for a in (q, qd, qdd, w)]
    assert np.array_equal(planar.inverse_dynamics(*big), tau)
    assert np.array_equal(planar.mass_matrix(q.astype(">f4")), planar.mass_matrix(q.astype(np.float32)))


@pytest.mark.parametrize("bad", [np.empty(3, ">f8"), np.empty(3, np.float32), np.empty(6)[::2],
                                 np.empty(3 * 8 + 1, np.uint8)[1:].view(np.float64)])
def test_out_must_be_native_aligned_float64(planar, bad):
    with pytest.raises(RdmInputError) as e:
        planar.inverse_dynamics(np.zeros(3), np.zeros(3), np.zeros(3), out=bad)
    assert str(e.value).startswith("planar3.inverse_dynamics(out=tau): expected a writeable, aligned, "
                                   "C-contiguous float64 array of 3 elements in native byte order")


@pytest.mark.parametrize("value,problem", [
    (None, "expected 1 number, got None"),
    ("1.5", "expected 1 number (int or float), got str"),
    (b"1.5", "expected 1 number (int or float), got bytes"),
    (True, "expected 1 number (int or float), got bool"),
    (1 + 2j, "expected 1 number (int or float), got complex"),
    (object(), "expected 1 number (int or float), got object"),
    (["1.5"], "expected 1 number (int or float), got elements of type numpy.str_"),
    (np.array([True]), "expected 1 number (int or float), got elements of type numpy.bool"),
])
def test_one_dof_refuses_what_is_not_a_number(one_dof, value, problem):
    with pytest.raises(RdmInputError) as e:
        one_dof.inverse_dynamics(0.1, 0.2, value)
    assert str(e.value) == f"single.inverse_dynamics(qdd): {problem}"


def test_one_dof_accepts_ints_and_floats(one_dof):
    tau = one_dof.inverse_dynamics(np.array([1.0]), np.array([0.0]), np.array([2.0]))
    assert np.array_equal(one_dof.inverse_dynamics(1, 0, 2), tau)
    assert np.array_equal(one_dof.inverse_dynamics(1.0, np.float32(0), [np.int8(2)]), tau)
    assert one_dof.inverse_dynamics(1, 0, 2, None).shape == (1,)       # wrench None = zero


def test_keyword_arguments(planar):
    q, qd, qdd, w = np.full(3, 0.1), np.full(3, 0.2), np.full(3, 0.3), np.arange(6.0)
    f = planar.inverse_dynamics
    tau = f(q, qd, qdd)
    assert np.array_equal(f(q=q, qd=qd, qdd=qdd), tau)
    assert np.array_equal(f(q, qdd=qdd, qd=qd), tau)
    assert np.array_equal(f(q, qd, qdd, wrench=None), tau)
    assert np.array_equal(f(qdd=qdd, wrench=w, q=q, qd=qd), f(q, qd, qdd, w))
    out = np.empty(3)
    assert f(q=q, qd=qd, qdd=qdd, out=out) is out and np.array_equal(out, tau)
    assert np.array_equal(f(q, qd, qdd, out=None), tau)
    p, R, J, a = planar.pose_jacobian_jdot(qd=qd, q=q)
    assert J.shape == (6, 3) and R.shape == (3, 3)
    for call, message in (
            (lambda: f(q, qd, qdd, qdd=qdd), "planar3.inverse_dynamics() got multiple values for argument 'qdd'"),
            (lambda: f(q, qd, qdd, torque=q), "planar3.inverse_dynamics() got an unexpected keyword argument 'torque'"),
            (lambda: f(q, qd, qdd, tau=q), "planar3.inverse_dynamics() got an unexpected keyword argument 'tau'"),
            (lambda: f(q, qd=qd), "planar3.inverse_dynamics() missing required argument 'qdd'"),
            (lambda: f(q, qd, qdd, w, q), "planar3.inverse_dynamics() takes at most 4 positional arguments (5 given)")):
        with pytest.raises(TypeError) as e:
            call()
        assert str(e.value) == message


def test_signature_and_docstring(planar):
    f = planar.inverse_dynamics
    assert str(inspect.signature(f)) == "(q, qd, qdd, wrench=None, *, out=None, workers=None)"
    assert str(inspect.signature(planar.mass_matrix)) == "(q, *, out=None, workers=None)"
    text = pydoc.render_doc(f, renderer=pydoc.plaintext)
    assert "inverse_dynamics(q, qd, qdd, wrench=None, *, out=None, workers=None)" in text
    assert "tau = M(q) qdd + C(q, qd) qd + G(q) + J^T F by Newton-Euler." in text
    assert "Thesis: InvDyn, 5.2.12-5.2.14." in text
    assert "qdd     (3,)  joint accelerations" in f.__doc__
    assert "tau     (3,)  joint torques/forces" in f.__doc__
    assert "J   (6, 3)  6 x n Jacobian" in planar.pose_jacobian_jdot.__doc__
    assert f.__name__ == "inverse_dynamics" and f.__qualname__ == "planar3.inverse_dynamics"


def test_refused_function_raises_the_recorded_reason(tmp_path):
    d = yaml.safe_load(robot_path("planar3").read_text())
    d["name"] = "limp"                      # link 3 moves nothing: M(q) is singular
    d["links"][2]["mass"] = 0
    d["links"][2]["inertia"] = {k: 0 for k in d["links"][2]["inertia"]}
    (tmp_path / "limp.yaml").write_text(yaml.safe_dump(d))
    rob = rdm.load(tmp_path / "limp.yaml", out=tmp_path / "gen")
    reason = rob.manifest["refused"]["forward_dynamics"]
    assert "link3" in reason
    with pytest.raises(RdmInputError) as e:
        rob.forward_dynamics(np.zeros(3), np.zeros(3), np.zeros(3))
    assert str(e.value) == f"limp.forward_dynamics: refused at generation: {reason}"
    assert reason in rob.forward_dynamics.__doc__
    assert rob.mass_matrix(np.zeros(3)).shape == (3, 3)


def test_coaxial_pair_is_refused_once_naming_both_joints(tmp_path):
    """Joints 2 and 3 on one axis with link 2 massless: turning them oppositely moves nothing. Both
    joints carry that one reason; the manifest says it once, as `rdm check` does."""
    d = yaml.safe_load(robot_path("planar3").read_text())
    d["name"] = "coaxial"
    d["links"][1].update(mass=0, com=[0, 0, 0], inertia={k: 0 for k in d["links"][1]["inertia"]})
    d["links"][2]["dh"]["a"] = 0
    (tmp_path / "coaxial.yaml").write_text(yaml.safe_dump(d))
    model = load_model(tmp_path / "coaxial.yaml")
    M = rdm.load(model, out=tmp_path / "gen").mass_matrix(np.array([0.3, -0.4, 0.5]))
    assert np.allclose(M @ [0, 1, -1], 0, atol=1e-12)       # the motion the reason names
    reason = gen.read_manifest(tmp_path / "gen" / "coaxial")["refused"]["forward_dynamics"]
    assert reason.startswith("M(q) is singular (link2, link3: joints 2 (link2) and 3 (link3) moved together as (")
    assert reason.count("move no mass, inertia or rotor inertia") == 1
    why = reason[len("M(q) is singular (link2, link3: "):-1]
    assert f"warning      link2, link3: {why}: M(q) is singular" in summary(model)


def test_prune_builds_keeps_the_given_one_and_the_most_recent(tmp_path):
    builds = []
    for i in range(8):
        b = tmp_path / f"arm-casadi-{i:016x}"
        b.mkdir()
        os.utime(b, (1e9 + i, 1e9 + i))
        builds.append(b)
    other = tmp_path / "arm2-casadi-0000000000000000"      # another robot's: not touched
    other.mkdir()
    gen.prune_builds(tmp_path, "arm", keep=builds[1], n=3)
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted([builds[1].name, builds[6].name, builds[7].name,
                                                                  other.name])


# --- report and demo ---------------------------------------------------------------------------------

def test_report_thesis_column_only_for_rediestro():
    from rdm.report import report
    stanford = report("stanford")
    assert "| function | add | mul | total | sin/cos/sqrt |\n" in stanford
    assert "| ratio |" not in stanford and "Ratio" not in stanford and "Table A-2" not in stanford
    red = report("rediestro")
    assert "thesis RDM (Table A-2) | ratio |" in red and "Ratio = rdm / thesis." in red


def test_demo_says_na_without_motor_limits(tmp_path, capsys):
    from runtime.demo import demo
    umask = os.umask(0o022)
    try:
        demo("planar3", run_dir=tmp_path / "demo")
    finally:
        os.umask(umask)
    text = capsys.readouterr().out
    assert "(fraction of max motor torque: [n/a n/a n/a])" in text
    png = tmp_path / "demo" / "free_fall.png"
    assert png.stat().st_mode & 0o777 == 0o644

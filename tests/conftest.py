"""Shared fixtures: the three robots with both back-ends (built once, cached in generated/) and
reproducible random states."""
from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(Path(__file__).resolve().parent))      # `import reference`

import rdm  # noqa: E402

ROBOTS = ("rediestro", "planar3", "stanford")
BACKENDS = ("casadi", "sympy")
SEED = 20240611


def robot_path(name: str) -> Path:
    return ROOT / "robots" / f"{name}.yaml"


_CACHE: dict = {}


def get_robot(name: str, backend: str):
    key = (name, backend)
    if key not in _CACHE:
        _CACHE[key] = rdm.load(robot_path(name), backend=backend)
    return _CACHE[key]


@pytest.fixture(scope="session")
def red():
    """REDIESTRO, CasADi back-end: the robot of the runtime tests."""
    return get_robot("rediestro", "casadi")


@pytest.fixture(scope="session", params=ROBOTS)
def robot_name(request):
    return request.param


@pytest.fixture(scope="session", params=BACKENDS)
def backend(request):
    return request.param


@pytest.fixture(scope="session")
def robot(robot_name, backend):
    """Every robot with every back-end."""
    return get_robot(robot_name, backend)


@pytest.fixture(scope="session")
def casadi_robot(robot_name):
    return get_robot(robot_name, "casadi")


def random_q(model, rng):
    """Uniform in the joint limits (revolute limits capped at +-pi)."""
    lo = np.array([max(l.lower, -np.pi) for l in model.links])
    hi = np.array([min(l.upper, np.pi) for l in model.links])
    return rng.uniform(lo, hi)


def random_states(model, count, seed=SEED):
    """[(q, qd, qdd, wrench)] reproducible for a given robot."""
    rng = np.random.default_rng([seed, sum(map(ord, model.name))])
    n = model.dof
    out = []
    for _ in range(count):
        q = random_q(model, rng)
        qd = rng.normal(0.0, 1.0, n)
        qdd = rng.normal(0.0, 2.0, n)
        w = np.concatenate([rng.normal(0.0, 20.0, 3), rng.normal(0.0, 2.0, 3)])
        out.append((q, qd, qdd, w))
    return out


@pytest.fixture(scope="session")
def states(robot):
    return random_states(robot.model, 8)


def rel_err(a, b):
    """max |a - b| / max(1, max |b|)."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    return float(np.max(np.abs(a - b)) / max(1.0, float(np.max(np.abs(b)))))


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """name -> (summary, {variant: log}) of a shipped scenario, run once per test module into a
    temporary folder; its summary.json, plots and logs written, no variant faulted."""
    from runtime.scenarios import run_scenario
    cache = {}

    def get(name):
        if name not in cache:
            out = tmp_path_factory.mktemp(name)
            summary = run_scenario(name, out=out, quiet=True)
            assert json.loads((out / "summary.json").read_text())["runs"].keys() == summary["runs"].keys()
            assert (out / f"{name}.png").is_file() and (out / f"{name}_measures.png").is_file()
            logs = {v: dict(np.load(out / f"log_{v}.npz")) for v in summary["runs"]}
            for entry in summary["runs"].values():
                assert entry["fault"] is None
            cache[name] = summary, logs
        return cache[name]
    return get


def one_line_scenario_error(tmp_path, section: str, dof: int = 3) -> str:
    """The RdmInputError text of a one-segment scenario file with `section` appended, asserted to be
    one line (the bad-key tests of the runtime's scenario keys)."""
    from rdm.errors import RdmInputError
    from runtime.config import load_scenario
    path = tmp_path / "bad.yaml"
    path.write_text("scenario: t\ninitial: {q_deg: [0, 0, 0]}\ntask: {segments: [{T: 1, S: '111111', "
                    "M: [1, 1, 1, 1, 1, 1], B: [1, 1, 1, 1, 1, 1], K: [1, 1, 1, 1, 1, 1]}]}\n" + section + "\n")
    with pytest.raises(RdmInputError) as e:
        load_scenario(path, dof)
    assert "\n" not in str(e.value)
    return str(e.value)

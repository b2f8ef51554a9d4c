"""The runtime's `rdm` commands, found by the toolchain's CLI through the entry-point group
"rdm.commands" (pyproject.toml): `rdm simulate NAME [--out DIR] [--robot ROBOT] [--force]` and
`rdm demo [ROBOT] [--backend] [--out] [--force]`. Their modules are imported when the command runs."""
from __future__ import annotations

from rdm.cli import FORCE_HELP, ROBOT_HELP, Command, robot_arguments


def _simulate_arguments(p):
    p.add_argument("name")
    p.add_argument("--out", default=None)
    p.add_argument("--robot", default=None, help=ROBOT_HELP + "; default: the scenario's robot: (rediestro)")
    p.add_argument("--force", action="store_true", help=FORCE_HELP)


def _simulate(a):
    from .scenarios import run_scenario
    run_scenario(a.name, out=a.out, robot=a.robot, force=a.force)


def _demo(a):
    from .demo import demo
    demo(a.robot, backend=a.backend, out=a.out, force=a.force)


simulate = Command("run a controller/simulator scenario (runs/NAME/ by default)", _simulate_arguments, _simulate)
demo = Command("run the default demonstration", robot_arguments, _demo)

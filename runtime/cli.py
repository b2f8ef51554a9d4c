"""The runtime's `rdm` commands, found by the toolchain's CLI through the entry-point group
"rdm.commands" (pyproject.toml): `rdm simulate NAME [--out DIR] [--robot ROBOT] [--force]`,
`rdm demo [ROBOT] [--backend] [--out] [--force]` and `rdm sweep SPEC.yaml|NAME --out DIR
[--scheduler ADDRESS] [--workers N] [--resume]`. Their modules are imported when the command runs."""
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


def _sweep_arguments(p):
    p.add_argument("spec", help="a study spec file, or a shipped study (impedance-stability, friction-robustness, "
                                "impedance-selection)")
    p.add_argument("--out", default=None, help="the study's folder (default runs/sweeps/STUDY/)")
    p.add_argument("--scheduler", default=None, help="a running Dask scheduler's address (default: a local "
                                                     "cluster of worker processes)")
    p.add_argument("--workers", type=int, default=None, help="the local cluster's worker processes (default: "
                                                             "the cores)")
    p.add_argument("--resume", action="store_true", help="finish a study in --out: run only the points "
                                                         "without a record")


def _sweep(a):
    from pathlib import Path
    from rdm.errors import RdmInputError
    from .studies import resolve
    from .studies.engine import run_study
    from .studies.spec import load_spec
    if a.workers is not None and a.workers < 1:
        raise RdmInputError("--workers", f"expected an integer >= 1, got {a.workers}")
    if a.workers is not None and a.scheduler is not None:
        raise RdmInputError("--workers", "a running cluster (--scheduler) has its own workers")
    spec = load_spec(resolve(a.spec))
    run_study(spec, Path(a.out) if a.out else Path("runs") / "sweeps" / spec.study, a.scheduler, a.workers,
              a.resume)


simulate = Command("run a controller/simulator scenario (runs/NAME/ by default)", _simulate_arguments, _simulate)
demo = Command("run the default demonstration", robot_arguments, _demo)
sweep = Command("run a parameter study on Dask (runs/sweeps/STUDY/ by default)", _sweep_arguments, _sweep)

"""Command line: rdm check | generate | report | import | export, and the commands installed packages register.

The toolchain knows none of its users: a package adds `rdm <name>` by an entry point in the group
"rdm.commands" naming a `Command` (the runtime registers `simulate` and `demo`, runtime/cli.py);
`rdm --help` lists what is installed. Every ROBOT is a description file or the name of a bundled
robot (rediestro, planar3, stanford; default rediestro); `check` and `generate` also take a URDF with
--tip LINK [--base LINK] (rdm.urdf: the chain base -> tip, read directly). User errors (bad description, bad task file)
print one line `rdm: <file>: <field>: <problem>` and exit with status 2; nothing is written.
"""
from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass
from importlib.metadata import entry_points
from typing import Callable

from . import __version__
from .errors import FAULT_STATUS, RdmFault, RdmInputError

COMMANDS_GROUP = "rdm.commands"
ROBOT_HELP = "a robot description file or a bundled robot's name (rediestro, planar3, stanford)"
FORCE_HELP = "generate even above rdm.generate.MAX_DOF joints (long derivation, large code)"


@dataclass(frozen=True)
class Command:
    """One `rdm` subcommand: `arguments(parser)` adds its arguments, `run(args)` runs it."""
    help: str
    arguments: Callable[[argparse.ArgumentParser], None]
    run: Callable[[argparse.Namespace], None]


def robot_arguments(p: argparse.ArgumentParser, optional: bool = True):
    """ROBOT (default rediestro when `optional`), --backend, --out, --force."""
    p.add_argument("robot", nargs="?" if optional else None, default="rediestro", help=ROBOT_HELP)
    p.add_argument("--backend", choices=("casadi", "sympy"), default="casadi")
    p.add_argument("--out", default=None, help="output directory (default: generated/)")
    p.add_argument("--force", action="store_true", help=FORCE_HELP)


def chain_arguments(p: argparse.ArgumentParser, required: bool = False):
    """--tip LINK and --base LINK of a URDF's chain."""
    p.add_argument("--tip", required=required, help="URDF: the chain's tip link (its frame is the tool frame)")
    p.add_argument("--base", default=None, help="URDF: the chain's base link (default: the root link)")


def _robot(a):
    """The RobotModel of a URDF's chain (with --tip) or the resolved description path of `a.robot`."""
    from .loader import resolve_robot
    from .urdf import resolve
    robot = resolve(a.robot, a.tip, a.base)
    return robot if robot is not a.robot else resolve_robot(robot)


def _check_arguments(p):
    p.add_argument("robot", help=ROBOT_HELP + ", or a URDF with --tip")
    chain_arguments(p)


def _check(a):
    from .model import RobotModel, load_model, summary
    robot = _robot(a)
    print(summary(robot if isinstance(robot, RobotModel) else load_model(robot)))


def _import_arguments(p):
    p.add_argument("urdf", help="the URDF file")
    chain_arguments(p, required=True)
    p.add_argument("--out", required=True, help="the robot description (YAML) to write")
    p.add_argument("--name", default=None, help="the robot's name (default: from the URDF's robot name)")


def _import(a):
    from .urdf import import_urdf
    m = import_urdf(a.urdf, a.tip, a.out, a.base, a.name)
    joints = "".join("R" if l.revolute else "P" for l in m.links)
    print(f"rdm: {a.out}: {m.name}, {m.dof} joints ({joints}), total mass {m.total_mass:.3f} kg, from {a.urdf}")


def _export_arguments(p):
    p.add_argument("robot", help=ROBOT_HELP)
    p.add_argument("--urdf", required=True, help="the URDF file to write")


def _export(a):
    from .loader import resolve_robot
    from .model import load_model
    from .urdf import write_urdf
    m = load_model(resolve_robot(a.robot))
    write_urdf(m, a.urdf)
    print(f"rdm: {a.urdf}: {m.name}, {m.dof} joints" + (" (rotor inertia in comments: URDF cannot carry it)"
                                                         if any(l.motor.rotor_inertia for l in m.links) else ""))


def _generate_arguments(p):
    from .derive.chain import DEFAULT_LEVEL, LEVELS
    robot_arguments(p, optional=False)
    chain_arguments(p)
    p.add_argument("--quiet", action="store_true")
    p.add_argument("--level", type=int, default=DEFAULT_LEVEL, choices=sorted(LEVELS),
                   help=f"optimisation level: 0 plain ... {max(LEVELS)} all (default {DEFAULT_LEVEL}); "
                        "see rdm/derive/chain.py")
    p.add_argument("--regressor-friction", action="store_true",
                   help="the regressor with 2n friction columns FV<j> (qd_j), FC<j> (sgn qd_j) (its own build)")
    p.add_argument("--functions", default=None, metavar="NAME[,NAME...]",
                   help="build only these functions of the API (default all; e.g. without the derivative "
                        "kernels for a long chain; its own build)")


def _generate(a):
    from .generate import read_manifest
    from .loader import generate_robot
    functions = None if a.functions is None else [f.strip() for f in a.functions.split(",") if f.strip()]
    model, d = generate_robot(_robot(a), a.backend, a.out, a.quiet, a.level, a.force, a.regressor_friction,
                              functions=functions)
    m = read_manifest(d)
    print(f"rdm: {model.name}: {len(m['functions'])} functions in {d.parent.parent / model.name} "
          f"({m['backend']}, key {m['build_key']})")


def _report(a):
    from .report import report
    print(report(a.robot, backend=a.backend, out=a.out, force=a.force))


TOOLCHAIN = {
    "check": Command("validate a robot description and print a summary", _check_arguments, _check),
    "generate": Command("derive, emit and compile the C kernels", _generate_arguments, _generate),
    "report": Command("op counts of every function (Markdown; against Table A-2 for REDIESTRO)",
                      robot_arguments, _report),
    "import": Command("write the robot description of a URDF's chain base -> tip (rdm/urdf.py)",
                      _import_arguments, _import),
    "export": Command("write a robot description as a URDF (rdm/urdf.py)", _export_arguments, _export),
}


def registered() -> dict[str, Command]:
    """The commands of the entry-point group "rdm.commands", by name; one whose module is not
    installed (the toolchain installed alone) is left out, any other import error is raised."""
    found = {}
    for ep in sorted(entry_points(group=COMMANDS_GROUP), key=lambda e: e.name):
        try:
            found[ep.name] = ep.load()
        except ModuleNotFoundError as e:
            if e.name is None or not (ep.module == e.name or ep.module.startswith(e.name + ".")):
                raise
    return found


def main(argv=None) -> int:
    commands = TOOLCHAIN | registered()
    p = argparse.ArgumentParser(prog="rdm", description=f"Command line: rdm {' | '.join(commands)}.")
    p.add_argument("--version", action="version", version=f"rdm {__version__}")
    sub = p.add_subparsers(dest="cmd", required=True)
    for name, command in commands.items():
        command.arguments(sub.add_parser(name, help=command.help))
    a = p.parse_args(argv)
    try:
        commands[a.cmd].run(a)
    except RdmInputError as e:
        print(f"rdm: {e}", file=sys.stderr)
        return 2
    except RdmFault as e:
        print(f"rdm: fault: {e}", file=sys.stderr)
        return FAULT_STATUS
    except KeyboardInterrupt:
        print("rdm: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:             # `rdm report | head`
        sys.stderr.close()
        return 0
    return 0

"""Issue 13, data flows one way: the toolchain (rdm/) imports none of its users (runtime/, bench/,
tests/), so the package graph has no cycle; the runtime's commands reach `rdm` through the installed
entry points, and a toolchain installed without the runtime simply lacks them."""
from __future__ import annotations

import ast
import subprocess
import sys
import tomllib
from importlib.metadata import EntryPoint, entry_points

import pytest

from rdm import cli

from conftest import ROOT

PACKAGES = ("rdm", "runtime", "bench", "tests")
# What each package may import: the toolchain nothing of the project, the runtime the toolchain, the
# benchmark both (it times the runtime's control step too), the tests all three.
ALLOWED = {"rdm": set(), "runtime": {"rdm"}, "bench": {"rdm", "runtime"}, "tests": {"rdm", "runtime", "bench"}}


def modules(package: str):
    return sorted(p for p in (ROOT / package).rglob("*.py") if "__pycache__" not in p.parts)


def imported_packages(path) -> set[str]:
    """The project packages a module imports anywhere (module level or inside a function)."""
    found = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0:
            names = [node.module]
        else:
            continue
        found |= {n.split(".")[0] for n in names} & set(PACKAGES)
    return found


@pytest.mark.parametrize("package", PACKAGES)
def test_each_package_imports_only_what_the_design_allows(package):
    wrong = {str(p.relative_to(ROOT)): sorted(imported_packages(p) - ALLOWED[package] - {package})
             for p in modules(package)}
    assert {k: v for k, v in wrong.items() if v} == {}


def test_the_package_graph_has_no_cycle():
    """Depth-first search over the imports found in the files (not over ALLOWED)."""
    graph = {pkg: set().union(*(imported_packages(p) for p in modules(pkg))) - {pkg} for pkg in PACKAGES}
    done, path = set(), []

    def visit(pkg):
        assert pkg not in path, f"import cycle: {' -> '.join(path + [pkg])}"
        if pkg not in done:
            path.append(pkg)
            for dep in sorted(graph[pkg]):
                visit(dep)
            path.pop()
            done.add(pkg)

    for pkg in PACKAGES:
        visit(pkg)
    assert graph["runtime"] == {"rdm"}          # the runtime does use the toolchain


def test_the_installed_entry_points_resolve():
    scripts = {ep.name: ep for ep in entry_points(group="console_scripts") if ep.name == "rdm"}
    assert scripts["rdm"].load() is cli.main
    commands = {ep.name: ep.load() for ep in entry_points(group=cli.COMMANDS_GROUP)}
    assert sorted(commands) == ["demo", "simulate", "sweep"]
    assert all(isinstance(c, cli.Command) for c in commands.values())
    assert cli.registered() == commands


def test_help_lists_the_registered_commands(capsys):
    with pytest.raises(SystemExit) as e:
        cli.main(["--help"])
    assert e.value.code == 0
    text = " ".join(capsys.readouterr().out.split())      # argparse wraps at the terminal's width
    assert "{check,generate,report,import,export,demo,simulate,sweep}" in text
    assert "Command line: rdm check | generate | report | import | export | demo | simulate | sweep." in text


def fake_entry_points(*values):
    def found(group):
        assert group == cli.COMMANDS_GROUP
        return [EntryPoint(name=f"cmd{i}", value=v, group=group) for i, v in enumerate(values)]
    return found


def test_a_command_whose_package_is_not_installed_is_left_out(monkeypatch):
    monkeypatch.setattr(cli, "entry_points", fake_entry_points("no_such_package.cli:simulate",
                                                               "runtime.no_such_module:demo", "runtime.cli:demo"))
    assert list(cli.registered()) == ["cmd2"]


def test_a_command_that_fails_to_import_is_not_hidden(monkeypatch, tmp_path):
    (tmp_path / "broken_command.py").write_text("import no_such_dependency\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.setattr(cli, "entry_points", fake_entry_points("broken_command:run"))
    with pytest.raises(ModuleNotFoundError, match="no_such_dependency"):
        cli.registered()


def test_toolchain_alone_lacks_the_runtime_commands(tmp_path):
    """`runtime` made unimportable in a fresh interpreter: the toolchain's commands work, the
    runtime's are not offered (argparse's usage error, exit 2)."""
    def rdm(*args):
        code = ("import sys; sys.modules['runtime'] = None; from rdm.cli import main; "
                "sys.exit(main(sys.argv[1:]))")
        return subprocess.run([sys.executable, "-c", code, *args], capture_output=True, text=True,
                              cwd=tmp_path, timeout=120)

    r = rdm("--help")
    assert r.returncode == 0 and "{check,generate,report,import,export}" in r.stdout and "simulate" not in r.stdout
    r = rdm("check", "planar3")
    assert r.returncode == 0 and "planar3" in r.stdout, r.stderr
    r = rdm("simulate", "table5-3")
    assert r.returncode == 2 and "invalid choice: 'simulate'" in r.stderr


def private_uses(path) -> list:
    """`_name`s taken from another project module: `from m import _x`, or `m._x` on an imported project module."""
    tree = ast.parse(path.read_text(), str(path))

    def private(n):
        return n.startswith("_") and not n.startswith("__")
    names, found = set(), []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and (node.level or (node.module or "").split(".")[0] in PACKAGES):
            found += [f"from {'.' * node.level}{node.module or ''} import {a.name}" for a in node.names
                      if private(a.name)]
            names |= {a.asname or a.name for a in node.names}
        elif isinstance(node, ast.Import):
            names |= {a.asname or a.name.split(".")[0] for a in node.names if a.name.split(".")[0] in PACKAGES}
    return found + [f"{n.value.id}.{n.attr}" for n in ast.walk(tree) if isinstance(n, ast.Attribute)
                    and isinstance(n.value, ast.Name) and n.value.id in names and private(n.attr)]


@pytest.mark.parametrize("package", PACKAGES)
def test_no_module_uses_another_modules_private_names(package):
    assert {str(p.relative_to(ROOT)): u for p in modules(package) if (u := private_uses(p))} == {}


def test_every_folder_of_code_is_an_installed_package():
    """A wheel carries only the packages pyproject.toml lists (they are listed explicitly): each folder
    of rdm/ and runtime/ holding Python modules must be one, or an installed rdm lacks its modules."""
    listed = set(tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]["packages"])
    code = {".".join(p.parent.relative_to(ROOT).parts) for pkg in ("rdm", "runtime") for p in modules(pkg)}
    assert code - listed == set()

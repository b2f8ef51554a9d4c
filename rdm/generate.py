"""The pipeline: model -> derivation (per back-end) -> optimised IR -> C -> cffi build -> manifest.

Layout: ``<out>/.builds/<robot>-<backend>-<key>/`` holds one complete build (header, source, the
extension, manifest.json with their sizes and sha256, written last); ``<out>/<robot>`` is a symlink to
the most recently generated build, replaced atomically. A build directory is assembled under a
temporary name and renamed into place only when complete (rdm.build.install), so an interrupted run
never leaves a module that a later load would import; a cached build is verified before it is served
and rebuilt if damaged. The key hashes the description, the back-end, the optimisation level and the
generator's own source. Every path is made absolute first; file-system failures are one-line
RdmInputError("output", ...).
"""
from __future__ import annotations

import dataclasses
import functools
import hashlib
import math
import os
import platform
import shutil
import sys
import time
from pathlib import Path

from . import __version__, build, emit, opcount
from .derive.chain import DEFAULT_LEVEL, LEVELS, chain
from .derive.functions import BY_NAME, REGRESSOR_FRICTION, SPECS, derive
from .checks import singular_reasons
from .errors import RdmInputError
from .escape import c_identifier
from .model import RobotModel
from .symbolic import get_backend

DEFAULT_OUT = Path("generated")
KEEP_BUILDS = 6
# Above this many joints a request is refused unless forced: estimate_seconds gives ~29 min for every
# function with CasADi at n = 50 (and gcc's share grows faster than n^2 beyond the study's n = 30).
MAX_DOF = 50
# bench/REPORT.md's scale study, n = 30: sympy and gcc were stopped at their limits (150 s, 600 s), so
# these are lower bounds; the three derivative kernels are 14.5 of the 20.4 MB of C
_DERIVE_S_30 = {"casadi": 25.2, "sympy": 150.0}
_COMPILE_S_30 = 600.0
SOLVES_M = ("forward_dynamics", "forward_dynamics_derivatives")   # refused where M(q) is singular
REQUIRED = ("robot", "dof", "backend", "level", "module", "extension", "build_key", "functions")


@functools.cache
def generator_digest() -> str:
    """Hash of the generator's own source, so a changed derivation invalidates every cache."""
    h = hashlib.sha256()
    root = Path(__file__).parent
    parts = [root / name for name in ("ir.py", "emit.py", "escape.py", "opcount.py", "build.py", "generate.py",
                                      "checks.py")]
    for p in sorted(parts + list(root.glob("derive/*.py")) + list(root.glob("symbolic/*.py"))
                    + list(root.glob("templates/*.j2"))):
        h.update(p.relative_to(root).as_posix().encode())
        h.update(p.read_bytes())
    return h.hexdigest()


def build_key(model: RobotModel, backend: str, functions=None, level: int = DEFAULT_LEVEL,
              regressor_friction: bool = False) -> str:
    names = ",".join(functions) if functions else "all"
    friction = "|regressor-friction" if regressor_friction else ""
    h = hashlib.sha256(f"{model.digest}|{backend}|{names}|{level}{friction}|{generator_digest()}".encode())
    return h.hexdigest()[:16]


def build_dir(model: RobotModel, backend: str, out: Path, functions=None, level: int = DEFAULT_LEVEL,
              regressor_friction: bool = False) -> Path:
    key = build_key(model, backend, functions, level, regressor_friction)
    return Path(out) / ".builds" / f"{model.name}-{backend}-{key}"


class Progress:
    def __init__(self, total: int, quiet: bool):
        self.total, self.quiet, self.k, self.t0 = total, quiet, 0, time.perf_counter()

    def step(self, what: str):
        self.k += 1
        if not self.quiet:
            print(f"  [{self.k:2d}/{self.total}] {what:<40s} {time.perf_counter() - self.t0:6.1f} s",
                  file=sys.stderr, flush=True)


def estimate_seconds(dof: int, backend: str) -> tuple[float, float]:
    """(derive, compile) seconds for every function of a `dof`-joint chain: bench/REPORT.md's scale
    study (at n = 30 CasADi derives in 25 s, sympy in over 150 s, gcc -O2 compiles in over 600 s),
    scaled as n^2 like the op count and the code size."""
    scale = (dof / 30) ** 2
    return _DERIVE_S_30[backend] * scale, _COMPILE_S_30 * scale


def generate(model: RobotModel, backend: str = "casadi", out: Path = DEFAULT_OUT, quiet: bool = False,
             source: str = "", functions=None, level: int = DEFAULT_LEVEL, force: bool = False,
             regressor_friction: bool = False) -> Path:
    """Generate, compile and publish the module of `model`; returns its (absolute) build directory.

    A build with the same key that verifies is reused as is (no work); a damaged one is rebuilt and
    replaced. `functions` limits the build to some of the API (benchmarks, or a long chain without the
    derivative kernels; `api_subset`); such a build is keyed
    apart from the full one, as is each optimisation `level` (rdm.derive.chain.LEVELS). A robot of
    more than MAX_DOF joints is refused unless `force`. `regressor_friction` adds the 2n friction columns
    FV, FC to the regressor (keyed apart). If M(q) is singular (rdm.checks.singular_joints) the
    functions that solve with M (SOLVES_M) are omitted and manifest["refused"] gives the reason.
    `source` (the description's path) names the description in errors; only its base name reaches the C."""
    if level not in LEVELS:
        raise RdmInputError("level", f"must be one of {', '.join(map(str, LEVELS))}, got {level!r}")
    if functions is not None:
        functions = api_subset(functions)
    get_backend(backend)            # fail early on an unknown back-end
    where = _shown(source or model.name)
    derive_s, compile_s = estimate_seconds(model.dof, backend)
    if model.dof > MAX_DOF and not force:
        raise RdmInputError("links", f"{model.dof} joints: estimated {derive_s + compile_s:.0f} s to derive and "
                                     f"compile ({derive_s:.0f} s {backend}, {compile_s:.0f} s gcc), above the "
                                     f"limit of {MAX_DOF} joints; pass --force", where)
    out = Path(os.path.abspath(out))
    try:
        return _generate(model, backend, out, quiet, source or model.name, functions, level, derive_s + compile_s,
                         regressor_friction)
    except OSError as e:
        raise RdmInputError("output", f"cannot write: {e.strerror or e}", _shown(out)) from None
    except RdmInputError as e:
        if e.source is None:
            raise RdmInputError(e.field, e.problem, where) from None
        raise


def api_subset(names) -> list:
    """`names` (the functions a build is limited to) in the API's order, each once; an unknown name or
    none at all is refused."""
    names = list(names)
    unknown = [f for f in names if f not in BY_NAME]
    if unknown or not names:
        raise RdmInputError("functions", (f"unknown function {unknown[0]!r}" if unknown else "names no function")
                            + f" (the API's: {', '.join(BY_NAME)})")
    return [s.name for s in SPECS if s.name in names]


def _shown(path) -> str:
    """A path for a one-line message (quoted if it holds a newline or another control character)."""
    return str(path) if str(path).isprintable() else repr(str(path))


def _generate(model, backend, out, quiet, source, functions, level, estimate, regressor_friction) -> Path:
    c_identifier(model.name)        # it names files and C symbols: refused before anything is written
    if out.exists() and not out.is_dir():
        raise RdmInputError("output", "exists and is not a folder", _shown(out))
    final = build_dir(model, backend, out, functions, level, regressor_friction)
    if verify(final):
        _publish(out, model.name, final)
        if not quiet:
            print(f"rdm: {model.name} up to date ({final.name})", file=sys.stderr)
            _warn_refused(model.name, read_manifest(final))
        return final
    if os.path.lexists(final) and not quiet:
        print(f"rdm: {model.name}: cached build {final.name} is damaged; rebuilding", file=sys.stderr)
    specs = [BY_NAME[f] for f in functions] if functions else SPECS
    if regressor_friction:
        specs = [REGRESSOR_FRICTION if s.name == "regressor" else s for s in specs]
    refused = {}
    if any(s.name in SOLVES_M for s in specs):
        singular = singular_reasons(model)
        if singular:
            reasons = "; ".join(f"{', '.join(names)}: {why}" for why, names in singular.items())
            refused.update({s.name: f"M(q) is singular ({reasons})" for s in specs if s.name in SOLVES_M})
            specs = [s for s in specs if s.name not in SOLVES_M]
    ch = chain(model, level)
    t = time.perf_counter()
    theta = next((_theta(s.parameters(ch), model) for s in specs if s.per_parameter), None)
    theta_s = time.perf_counter() - t        # the rank test: counted in the regressor's derive time
    key = final.name.rsplit("-", 1)[1]
    with build.assembling(final, model.name, REQUIRED) as tmp:
        prog = Progress(len(specs) + 2, quiet)
        if not quiet:
            print(f"rdm: generating {model.name} ({model.dof} dof, {backend} back-end, estimated {estimate:.1f} s)",
                  file=sys.stderr)
        fns, gen_time = [], {}
        for spec in specs:
            t = time.perf_counter()
            fns.append(derive(spec, ch, get_backend(backend)))
            gen_time[spec.name] = time.perf_counter() - t + (theta_s if spec.per_parameter else 0.0)
            prog.step(f"derive {spec.name}")
        meta = {"version": __version__, "backend": backend, "digest": model.digest, "source": source,
                "description": model.description or model.name, "convention": model.convention,
                "dof": model.dof, "level": level, "base_parameters": theta}
        try:
            header, src = emit.render(model.name, fns, BY_NAME, meta)
        except RdmInputError as e:
            culprit = _largest_parameter(model)
            raise RdmInputError(e.field, e.problem + (f"; largest value: {culprit}" if culprit else "")) from None
        (tmp / f"{model.name}.h").write_text(header)
        (tmp / f"{model.name}.c").write_text(src)
        prog.step("emit C")
        module = f"_rdm_{model.name}_{key}_{backend}"
        t = time.perf_counter()
        so = build.compile_module(tmp, model.name, module, header)
        compile_s = time.perf_counter() - t
        prog.step("compile (cffi)")
        manifest = {
            "robot": model.name, "dof": model.dof, "backend": backend, "level": level,
            "generator_version": __version__,
            "description_digest": model.digest, "build_key": key,
            "module": module, "extension": so.name, "compile_seconds": round(compile_s, 3),
            "so_bytes": so.stat().st_size, "python": platform.python_version(),
            "functions": {
                spec.name: {
                    "symbol": fn.name,
                    "inputs": [[n, s] for n, s, _ in fn.inputs],
                    "outputs": [[n, s] for n, s, _ in fn.outputs],
                    "shapes": port_shapes(spec, model.dof, len(theta["names"]) if theta else None),
                    "ops": opcount.count(fn),
                    "derive_seconds": round(gen_time[spec.name], 4),
                } for spec, fn in zip(specs, fns)},
            "refused": refused,
        }
        if theta:
            manifest["base_parameters"] = theta
        build.write_manifest(tmp, manifest, [f"{model.name}.h", f"{model.name}.c", so.name])
    _publish(out, model.name, final)
    prune_builds(out / ".builds", model.name, keep=final)
    if not quiet:
        _warn_refused(model.name, manifest)
    return final


def _theta(bp, model) -> dict:
    """The manifest's "base_parameters": theta's names, values for the description, regrouping, and
    whether the friction columns are in."""
    return {"names": list(bp.names), "values": [float(x) for x in bp.of(model)], "regrouping": bp.regrouping(model.dof),
            "friction": bp.friction}


def port_shapes(spec, n: int, p: int | None = None) -> dict:
    """{argument: its array shape} of a function, inputs then outputs (the manifest's "shapes"; the
    flat C arrays are row-major); p the number of base inertial parameters (the regressor's columns)."""
    return {port.name: list(port.shape) for port in spec.inputs(n) + spec.out_ports(n, p)}


def _warn_refused(robot: str, manifest: dict):
    for fname, reason in manifest.get("refused", {}).items():
        print(f"rdm: warning: {robot}: {fname} not generated: {reason}", file=sys.stderr)


def _largest_parameter(model: RobotModel) -> str:
    """'links[0].mass = 1e+308' for the model's largest number if it is beyond 1e100 (what a
    non-finite folded constant came from), else ''."""
    best = (1e100, "")

    def walk(obj, path):
        nonlocal best
        if dataclasses.is_dataclass(obj):
            for f in dataclasses.fields(obj):
                walk(getattr(obj, f.name), f"{path}.{f.name}" if path else f.name)
        elif isinstance(obj, (tuple, list)):
            for i, x in enumerate(obj):
                walk(x, f"{path}[{i}]")
        elif isinstance(obj, float) and math.isfinite(obj) and abs(obj) >= best[0]:
            best = (abs(obj), f"{path} = {obj:g}")

    walk(model, "")
    return best[1]


def _publish(out: Path, name: str, target: Path):
    """Point <out>/<name> at `target` (atomic symlink swap)."""
    link = out / name
    rel = os.path.relpath(target, out)
    if link.is_symlink() and os.readlink(link) == rel:
        return
    if link.exists() and not link.is_symlink():
        raise RdmInputError("output", f"{name} exists and is not a link created by rdm; remove it", _shown(out))
    tmp = out / f".link-{name}-{os.getpid()}"
    if tmp.is_symlink():
        tmp.unlink()
    os.symlink(rel, tmp)
    os.replace(tmp, link)


def prune_builds(folder: Path, name: str, keep: Path, n: int = KEEP_BUILDS):
    """Remove the `<name>-*` build folders of `folder` but `keep` and the n - 1 most recent others."""
    keep = Path(keep).resolve()
    others = sorted((p for p in Path(folder).glob(f"{name}-*") if p.is_dir() and p.resolve() != keep),
                    key=lambda p: p.stat().st_mtime, reverse=True)
    for old in others[n - 1:]:
        shutil.rmtree(old, ignore_errors=True)


def read_manifest(d: Path) -> dict:
    """The manifest of build `d`; RdmInputError if it is missing or damaged."""
    return build.load_manifest(d, REQUIRED)


def verify(d: Path) -> bool:
    """Whether build `d` can be served: its manifest parses and has the keys, and the header, source
    and extension exist with the recorded size and sha256."""
    return build.intact(d, REQUIRED)

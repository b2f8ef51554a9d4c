"""The pipeline: model -> derivation (per back-end) -> optimised IR -> C -> cffi build -> manifest.

Layout: ``<out>/.builds/<robot>-<backend>-<key>/`` holds one complete build (header, source, the
extension, manifest.json written last); ``<out>/<robot>`` is a symlink to the most recently generated
build, replaced atomically. A build directory is assembled under a temporary name and renamed into
place only when complete, so an interrupted run never leaves a module that a later load would import.
The key hashes the description, the back-end, the optimisation level and the generator's own source.
"""
from __future__ import annotations

import functools
import hashlib
import json
import os
import platform
import shutil
import sys
import tempfile
import time
from pathlib import Path

from . import __version__, build, emit, opcount
from .derive.chain import DEFAULT_LEVEL, LEVELS, chain
from .derive.functions import BY_NAME, SPECS, derive
from .errors import RdmInputError
from .model import RobotModel
from .symbolic import get_backend

DEFAULT_OUT = Path("generated")
KEEP_BUILDS = 6


@functools.cache
def generator_digest() -> str:
    """Hash of the generator's own source, so a changed derivation invalidates every cache."""
    h = hashlib.sha256()
    root = Path(__file__).parent
    parts = [root / "ir.py", root / "emit.py", root / "opcount.py", root / "build.py", root / "generate.py"]
    for p in sorted(parts + list(root.glob("derive/*.py")) + list(root.glob("symbolic/*.py"))
                    + list(root.glob("templates/*.j2"))):
        h.update(p.relative_to(root).as_posix().encode())
        h.update(p.read_bytes())
    return h.hexdigest()


def build_key(model: RobotModel, backend: str, functions=None, level: int = DEFAULT_LEVEL) -> str:
    names = ",".join(functions) if functions else "all"
    h = hashlib.sha256(f"{model.digest}|{backend}|{names}|{level}|{generator_digest()}".encode())
    return h.hexdigest()[:16]


def build_dir(model: RobotModel, backend: str, out: Path, functions=None, level: int = DEFAULT_LEVEL) -> Path:
    return Path(out) / ".builds" / f"{model.name}-{backend}-{build_key(model, backend, functions, level)}"


def is_complete(d: Path) -> bool:
    return (d / "manifest.json").is_file()


class Progress:
    def __init__(self, total: int, quiet: bool):
        self.total, self.quiet, self.k, self.t0 = total, quiet, 0, time.perf_counter()

    def step(self, what: str):
        self.k += 1
        if not self.quiet:
            print(f"  [{self.k:2d}/{self.total}] {what:<40s} {time.perf_counter() - self.t0:6.1f} s",
                  file=sys.stderr, flush=True)


def generate(model: RobotModel, backend: str = "casadi", out: Path = DEFAULT_OUT, quiet: bool = False,
             source: str = "", functions=None, level: int = DEFAULT_LEVEL) -> Path:
    """Generate, compile and publish the module of `model`; returns its build directory.

    A complete build with the same key is reused as is (no work). `functions` limits the build to
    some of the API (benchmarks); such a build is keyed apart from the full one, as is each
    optimisation `level` (rdm.derive.chain.LEVELS)."""
    if level not in LEVELS:
        raise RdmInputError("level", f"must be one of {', '.join(map(str, LEVELS))}, got {level!r}")
    get_backend(backend)            # fail early on an unknown back-end
    out = Path(out)
    final = build_dir(model, backend, out, functions, level)
    if is_complete(final):
        _publish(out, model.name, final)
        if not quiet:
            print(f"rdm: {model.name} up to date ({final.name})", file=sys.stderr)
        return final
    specs = [BY_NAME[f] for f in functions] if functions else SPECS
    ch = chain(model, level)
    (out / ".builds").mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".tmp-{model.name}-", dir=out / ".builds"))
    try:
        prog = Progress(len(specs) + 2, quiet)
        if not quiet:
            print(f"rdm: generating {model.name} ({model.dof} dof, {backend} back-end)", file=sys.stderr)
        fns, gen_time = [], {}
        for spec in specs:
            t = time.perf_counter()
            fns.append(derive(spec, ch, get_backend(backend)))
            gen_time[spec.name] = time.perf_counter() - t
            prog.step(f"derive {spec.name}")
        meta = {"version": __version__, "backend": backend, "digest": model.digest, "source": source or model.name,
                "description": model.description or model.name, "convention": model.convention,
                "dof": model.dof, "level": level}
        header, src = emit.render(model.name, fns, BY_NAME, meta)
        (tmp / f"{model.name}.h").write_text(header)
        (tmp / f"{model.name}.c").write_text(src)
        prog.step("emit C")
        module = f"_rdm_{model.name}_{final.name.rsplit('-', 1)[1]}_{backend}"
        t = time.perf_counter()
        so = build.compile_module(tmp, model.name, module, header)
        compile_s = time.perf_counter() - t
        prog.step("compile (cffi)")
        counts = opcount.count_source(src)
        manifest = {
            "robot": model.name, "dof": model.dof, "backend": backend, "level": level,
            "generator_version": __version__,
            "description_digest": model.digest, "build_key": final.name.rsplit("-", 1)[1],
            "module": module, "extension": so.name, "compile_seconds": round(compile_s, 3),
            "so_bytes": so.stat().st_size, "python": platform.python_version(),
            "functions": {
                fn.name[len(model.name) + 1:]: {
                    "symbol": fn.name,
                    "inputs": [[n, s] for n, s, _ in fn.inputs],
                    "outputs": [[n, s] for n, s, _ in fn.outputs],
                    "ops": counts[fn.name],
                    "derive_seconds": round(gen_time[fn.name[len(model.name) + 1:]], 4),
                } for fn in fns},
        }
        _write_atomic(tmp / "manifest.json", json.dumps(manifest, indent=1))
        if final.exists():          # a concurrent run finished first: keep its build
            shutil.rmtree(tmp)
        else:
            os.rename(tmp, final)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    _publish(out, model.name, final)
    _prune(out, model.name)
    return final


def _write_atomic(path: Path, text: str):
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=".tmp-")
    with os.fdopen(fd, "w") as f:
        f.write(text)
    os.replace(tmp, path)


def _publish(out: Path, name: str, target: Path):
    """Point <out>/<name> at `target` (atomic symlink swap)."""
    link = out / name
    rel = os.path.relpath(target, out)
    if link.is_symlink() and os.readlink(link) == rel:
        return
    if link.exists() and not link.is_symlink():
        raise RuntimeError(f"{link} exists and is not a link created by rdm; remove it")
    tmp = out / f".link-{name}-{os.getpid()}"
    if tmp.is_symlink():
        tmp.unlink()
    os.symlink(rel, tmp)
    os.replace(tmp, link)


def _prune(out: Path, name: str):
    builds = sorted((p for p in (out / ".builds").glob(f"{name}-*") if is_complete(p)),
                    key=lambda p: p.stat().st_mtime, reverse=True)
    current = (out / name).resolve()
    for p in builds[KEEP_BUILDS:]:
        if p.resolve() != current:
            shutil.rmtree(p, ignore_errors=True)


def read_manifest(d: Path) -> dict:
    return json.loads((Path(d) / "manifest.json").read_text())

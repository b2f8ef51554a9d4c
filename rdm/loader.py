"""Import a generated module and wrap its C functions as numpy-facing methods.

Every method takes array-likes, checks their shapes, and returns new float64 arrays. Callers in a
loop can pass preallocated C-contiguous float64 arrays with ``out=`` (a tuple when there are several
outputs): nothing is allocated or copied then (the zero-copy fast path). The methods are
`rdm/fastcall.c` objects calling the C functions of the cffi extension through their addresses (one
vectorcall, inputs read in place); `Robot.lib` / `Robot.ffi` expose the raw cffi functions.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from . import build, generate as gen
from .errors import RdmInputError
from .model import RobotModel, load_model

OPTIONAL_ZERO = {"wrench"}


def _shape(name: str, size: int, n: int) -> tuple:
    if name == "R":
        return (3, 3)
    if name in ("J",):
        return (6, n)
    if name in ("M", "C", "A"):
        return (n, n)
    return (size,)


class Robot:
    """The compiled kernels of one robot (see `rdm.derive.functions.SPECS` for the API)."""

    def __init__(self, model: RobotModel, directory: Path):
        self.model = model
        self.directory = Path(directory)
        self.manifest = gen.read_manifest(self.directory)
        so = self.directory / self.manifest["extension"]
        mod = build.import_module(so, self.manifest["module"])
        self.ffi, self.lib = mod.ffi, mod.lib
        self.dof = self.n = model.dof
        self.name = model.name
        self.backend = self.manifest["backend"]
        Kernel = build.fastcall_module(self.directory.parent.parent).Kernel
        for fname, info in self.manifest["functions"].items():
            setattr(self, fname, self._wrap(fname, info, Kernel))

    def _wrap(self, fname, info, Kernel):
        """A `rdm/fastcall.c` Kernel bound to the C function of the cffi module."""
        ins = [(nm, sz) for nm, sz in info["inputs"]]
        outs = [(nm, sz) for nm, sz in info["outputs"]]
        addr = int(self.ffi.cast("uintptr_t", self.ffi.addressof(self.lib, info["symbol"])))
        defaults = tuple(np.zeros(sz) if nm in OPTIONAL_ZERO else None for nm, sz in ins)
        return Kernel(addr, f"{self.name}.{fname}", tuple(nm for nm, _ in ins + outs),
                      tuple(sz for _, sz in ins), tuple(_shape(nm, sz, self.n) for nm, sz in outs), defaults,
                      RdmInputError)

    def __repr__(self):
        return f"<rdm.Robot {self.name}: {self.n} dof, {self.backend}, {self.directory}>"


def load(path, backend: str = "casadi", out=None, quiet: bool = True, level: int = gen.DEFAULT_LEVEL) -> Robot:
    """Load a robot description, generating and compiling its kernels if needed."""
    model = path if isinstance(path, RobotModel) else load_model(path)
    out = Path(out) if out is not None else _default_out(path)
    d = gen.generate(model, backend=backend, out=out, quiet=quiet, source=str(path), level=level)
    return Robot(model, d)


def _default_out(path) -> Path:
    """generated/ of the project the description lives in (robots/x.yaml -> generated/), else ./generated."""
    if not isinstance(path, RobotModel):
        p = Path(path).resolve()
        if p.parent.name == "robots":
            return p.parent.parent / "generated"
    return gen.DEFAULT_OUT

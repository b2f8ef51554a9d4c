"""Import a generated module and wrap its C functions as numpy-facing methods.

Every method takes array-likes, checks their shapes, and returns new float64 arrays. Callers in a
loop can pass preallocated C-contiguous float64 arrays with ``out=`` (a tuple when there are several
outputs): nothing is allocated or copied then (the zero-copy fast path). `Robot.lib` / `Robot.ffi`
expose the raw cffi functions.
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
        for fname, info in self.manifest["functions"].items():
            setattr(self, fname, self._wrap(fname, info))

    def _wrap(self, fname, info):
        n = self.n
        cfun = getattr(self.lib, info["symbol"])
        buf = self.ffi.from_buffer
        ins = [(nm, sz) for nm, sz in info["inputs"]]
        outs = [(nm, sz, _shape(nm, sz, n)) for nm, sz in info["outputs"]]
        n_in = len(ins)
        sizes = [sz for _, sz in ins]
        defaults = [np.zeros(sz) if nm in OPTIONAL_ZERO else None for nm, sz in ins]
        n_required = sum(d is None for d in defaults)
        shapes = [shape for _, _, shape in outs]
        robot = self.name
        single = len(outs) == 1
        ndarray, f64, empty = np.ndarray, np.dtype(np.float64), np.empty

        def convert(i, x):
            """Slow path: anything that is not already a float64 C-contiguous array of the right size."""
            nm, sz = ins[i]
            if x is None and defaults[i] is not None:
                return defaults[i]
            a = np.ascontiguousarray(x, dtype=np.float64)
            if a.size != sz or (a.ndim != 1 and a.shape != _shape(nm, sz, n)):
                raise RdmInputError(f"{robot}.{fname}({nm})", f"expected shape ({sz},), got {np.shape(x)}")
            return a

        def check_out(res):
            for (nm, sz, _), o in zip(outs, res):
                if not (type(o) is ndarray and o.dtype == f64 and o.flags.c_contiguous and o.size == sz):
                    raise RdmInputError(f"{robot}.{fname}(out={nm})",
                                        f"expected a C-contiguous float64 array of {sz} elements")

        def method(*args, out=None):
            k = len(args)
            if k != n_in:
                if not n_required <= k < n_in:
                    raise TypeError(f"{fname}() takes {', '.join(nm for nm, _ in ins)}")
                args = args + tuple(defaults[k:])
            ptrs = []
            for i, x in enumerate(args):
                if not (type(x) is ndarray and x.dtype == f64 and x.size == sizes[i] and x.flags.c_contiguous):
                    x = convert(i, x)
                ptrs.append(buf("double[]", x))
            if out is None:
                res = [empty(shape) for shape in shapes]
            else:
                res = [out] if single else list(out)
                check_out(res)
            cfun(*ptrs, *[buf("double[]", o) for o in res])
            return res[0] if single else tuple(res)

        method.__name__ = fname
        method.__doc__ = f"{fname}({', '.join(nm for nm, _ in ins)}) -> {', '.join(nm for nm, _, _ in outs)}"
        return method

    def __repr__(self):
        return f"<rdm.Robot {self.name}: {self.n} dof, {self.backend}, {self.directory}>"


def load(path, backend: str = "casadi", out=None, quiet: bool = True) -> Robot:
    """Load a robot description, generating and compiling its kernels if needed."""
    model = path if isinstance(path, RobotModel) else load_model(path)
    out = Path(out) if out is not None else _default_out(path)
    d = gen.generate(model, backend=backend, out=out, quiet=quiet, source=str(path))
    return Robot(model, d)


def _default_out(path) -> Path:
    """generated/ of the project the description lives in (robots/x.yaml -> generated/), else ./generated."""
    if not isinstance(path, RobotModel):
        p = Path(path).resolve()
        if p.parent.name == "robots":
            return p.parent.parent / "generated"
    return gen.DEFAULT_OUT

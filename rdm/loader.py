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
        ffi = self.ffi
        ins = [(nm, sz) for nm, sz in info["inputs"]]
        outs = [(nm, sz, _shape(nm, sz, n)) for nm, sz in info["outputs"]]
        zeros = {nm: np.zeros(sz) for nm, sz in ins if nm in OPTIONAL_ZERO}
        cast = ffi.cast
        from_buffer = ffi.from_buffer
        robot = self.name
        single = len(outs) == 1

        def as_input(nm, sz, x):
            a = np.ascontiguousarray(x, dtype=np.float64)
            if a.size != sz or (a.ndim != 1 and a.shape != _shape(nm, sz, n)):
                raise RdmInputError(f"{robot}.{fname}({nm})", f"expected shape ({sz},), got {np.shape(x)}")
            return a

        def method(*args, out=None):
            if len(args) < len(ins):
                args = args + tuple(zeros[nm] for nm, _ in ins[len(args):] if nm in zeros)
            if len(args) != len(ins):
                raise TypeError(f"{fname}() takes {', '.join(nm for nm, _ in ins)}")
            ptrs = []
            for (nm, sz), x in zip(ins, args):
                if x is None and nm in zeros:
                    x = zeros[nm]
                a = as_input(nm, sz, x)
                ptrs.append(cast("double *", a.ctypes.data))
                ptrs.append(a)          # keep alive
            if out is None:
                res = tuple(np.empty(shape) for _, _, shape in outs)
            else:
                res = (out,) if single else tuple(out)
                for (nm, sz, shape), o in zip(outs, res):
                    if not (isinstance(o, np.ndarray) and o.dtype == np.float64 and o.flags.c_contiguous
                            and o.size == sz):
                        raise RdmInputError(f"{robot}.{fname}(out={nm})",
                                            f"expected a C-contiguous float64 array of {sz} elements")
            cfun(*ptrs[0::2], *[from_buffer("double[]", o) for o in res])
            return res[0] if single else res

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

"""Compile a generated module with cffi (API mode) into an importable extension."""
from __future__ import annotations

import importlib.util
import os
import re
import sys
from pathlib import Path

CFLAGS = ["-O2", "-std=c99", "-fno-math-errno"]


def cdef_from_header(header: str) -> str:
    return "\n".join(re.findall(r"^void \w+\(.*?\);$", header, re.M))


def compile_module(directory: Path, robot: str, module: str, header: str) -> Path:
    """Build `module` from <robot>.c in `directory`; returns the path of the shared object."""
    import cffi
    ffi = cffi.FFI()
    ffi.cdef(cdef_from_header(header))
    ffi.set_source(module, f'#include "{robot}.h"', sources=[str(directory / f"{robot}.c")],
                   include_dirs=[str(directory)], extra_compile_args=CFLAGS, libraries=["m"])
    so = ffi.compile(tmpdir=str(directory), target=f"{module}.*", verbose=False)
    for junk in directory.glob(f"{module}.[co]"):
        junk.unlink()
    for junk in directory.rglob("*.o"):
        junk.unlink()
    return Path(so)


def import_module(path: Path, module: str):
    if module in sys.modules:
        return sys.modules[module]
    spec = importlib.util.spec_from_file_location(module, os.fspath(path))
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    sys.modules[module] = mod
    return mod

"""Compile a generated module with cffi (API mode) into an importable extension."""
from __future__ import annotations

import importlib.util
import os
import re
import sys
from pathlib import Path

CFLAGS = ["-O2", "-std=c99", "-fno-math-errno", "-g0"]   # after Python's -O3 -g: no debug info (REDIESTRO's .so 6.7 MB -> 0.16 MB)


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


def fastcall_module(cache_root: Path):
    """Compile (once per Python/numpy/source) and import the `rdm/fastcall.c` CPython type."""
    import hashlib
    import subprocess
    import sysconfig
    import tempfile

    import numpy as np
    src = Path(__file__).with_name("fastcall.c")
    key = hashlib.sha256(src.read_bytes() + f"{sys.version}|{np.__version__}".encode()).hexdigest()[:16]
    name = "_rdm_fastcall"
    d = Path(cache_root) / ".builds" / f"_fastcall-{key}"
    so = d / f"{name}{sysconfig.get_config_var('EXT_SUFFIX')}"
    if not so.is_file():
        d.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=d, prefix=".tmp-", suffix=".so")
        os.close(fd)
        cmd = ["gcc", "-O2", "-shared", "-fPIC", "-std=c99", "-Wall", "-Wextra",
               f"-I{sysconfig.get_paths()['include']}", f"-I{np.get_include()}", str(src), "-o", tmp]
        try:
            subprocess.run(cmd, check=True, capture_output=True, text=True)
        except subprocess.CalledProcessError as e:
            os.unlink(tmp)
            raise RuntimeError(f"compiling {src.name} failed:\n{e.stderr}") from None
        os.replace(tmp, so)
    return import_module(so, name)

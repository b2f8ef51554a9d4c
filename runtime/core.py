"""Build and load the C inner loop (runtime/csrc/rt.c) together with a robot's generated kernels.

The generated ``<robot>.c/.h`` are copied next to rt.c into ``generated/.runtime/<robot>-<key>/``
(the key hashes every source and the flags, so a regenerated robot or an edited rt.c rebuilds) and
compiled by rdm.build.cffi_build (a child process in its own process group; a compiler error is
one line). The folder is built the way the toolchain builds its own (rdm.build): `assembling` under a
temporary name (dead builds' temporary folders removed), a manifest recording every file written
last, renamed into place; a build is served only while `intact`, so a damaged or half-deleted one is
rebuilt; old builds are pruned (rdm.generate's `prune_builds`).
"""
from __future__ import annotations

import hashlib
import re
import shutil
import sys
from pathlib import Path

from rdm.build import CFLAGS, assembling, cffi_build, import_module, intact, load_manifest, write_manifest

CSRC = Path(__file__).parent / "csrc"
KERNELS = ("pose_jacobian_jdot", "mass_matrix", "bias_forces", "inverse_dynamics", "angle_axis_rates",
           "rr_products", "link_kinematics", "link_frames", "regressor")
# the runtime's own C, compiled with the robot's kernels: the loop (rt.c), collision avoidance (ca.c)
# on the exact geometry (geometry.c); cffi's cdef is the three headers
SOURCES = ("rt.c", "ca.c", "geometry.c")
HEADERS = ("rt_api.h", "geometry.h", "ca.h")
_LOADED: dict = {}


def n_params(robot) -> int:
    """p, the number of base inertial parameters of `robot` (its regressor's columns; 0 without one)."""
    bp = getattr(robot, "base_parameters", None)
    return len(bp.names) if bp is not None else 0


def cfg_header(name: str, dof: int, p: int = 0) -> str:
    lines = [f'#include "{name}.h"', f"#define RT_N {dof}", f"#define RT_P {p}"]
    lines += [f"#define RT_{k} {name}_{k}" for k in KERNELS]
    return "\n".join(lines) + "\n"


def cdef_text(dof: int, p: int = 0) -> str:
    """rt_api.h, geometry.h and ca.h without preprocessor lines, RT_N and RT_P substituted (cffi's cdef
    has no preprocessor)."""
    text = "\n".join((CSRC / h).read_text() for h in HEADERS)
    text = "\n".join(l for l in text.splitlines() if not l.lstrip().startswith("#"))
    return re.sub(r"\bRT_P\b", str(p), re.sub(r"\bRT_N\b", str(dof), text))


def _key(d: Path, robot, flags: list) -> str:
    h = hashlib.sha256()
    for blob in ((d / f"{robot.name}.c").read_bytes(), (d / f"{robot.name}.h").read_bytes(),
                 *((CSRC / f).read_bytes() for f in SOURCES + HEADERS),
                 cfg_header(robot.name, robot.dof, n_params(robot)).encode(), " ".join(flags).encode(),
                 sys.version.encode()):
        h.update(hashlib.sha256(blob).digest())
    return h.hexdigest()[:16]


def double_ptr(ffi, a):
    """A `double *` into the float64, C-contiguous numpy array `a` (no copy)."""
    return ffi.cast("double *", ffi.from_buffer(a))


def build_module(root: Path, stem: str, key: str, module: str, files: dict, include: str, sources: list,
                 cdef: str, flags: list):
    """Build (once per `key`) and import the cffi module `module` in `root/<stem>-<key>/`, the way the
    toolchain builds its own (rdm.build): `files` (name -> a Path to copy, or the text) are assembled
    in a temporary folder, `sources` (names among them) compiled with `include` as the module's C
    preamble in a child process, everything else removed, the manifest written last, the folder
    installed; a damaged build is rebuilt, dead temporary folders removed and old builds pruned. Shared
    by `load_core` and runtime.geometry."""
    final = root / f"{stem}-{key}"
    if final in _LOADED:
        return _LOADED[final]
    if not intact(final, ("module",)):
        with assembling(final, stem, ("module",)) as tmp:
            for name, src in files.items():
                if isinstance(src, str):
                    (tmp / name).write_text(src)
                else:
                    shutil.copyfile(src, tmp / name)
            so = cffi_build(tmp, module, include, sources, cdef, flags).name
            write_manifest(tmp, {"module": so}, [so, *files])
        from rdm.generate import prune_builds      # here: runtime.geometry needs no rdm.generate otherwise
        prune_builds(root, stem, keep=final)        # a rebuilt source leaves old ones behind
    mod = import_module(final / load_manifest(final, ("module",))["module"], module)
    _LOADED[final] = mod
    return mod


def load_core(robot, cflags=()):
    """The compiled runtime for `robot` (an `rdm.Robot`): a cffi module with `.ffi` and `.lib`.
    `cflags`: compiler flags after rdm's CFLAGS (a deployment build, e.g. -O2 -ffast-math; keyed apart)."""
    src = Path(robot.directory).resolve()
    flags = CFLAGS + list(cflags)
    key = _key(src, robot, flags)
    files = {f"{robot.name}.c": src / f"{robot.name}.c", f"{robot.name}.h": src / f"{robot.name}.h",
             **{f: CSRC / f for f in SOURCES + HEADERS}, "rt_cfg.h": cfg_header(robot.name, robot.dof, n_params(robot))}
    include = '#include "rt_cfg.h"\n' + "".join(f'#include "{h}"\n' for h in HEADERS)
    return build_module(src.parent.parent / ".runtime", robot.name, key, f"_rdm_rt_{robot.name}_{key}", files,
                        include, [*SOURCES, f"{robot.name}.c"], cdef_text(robot.dof, n_params(robot)), flags)


"""The layouts of the C loop's tables, read from their one source, the enums of csrc/rt_api.h, through
cffi: the segment table (SEG), the trajectory generator's output (TG), the log rows (`log_columns`),
the limits rt.c enforces (LIMITS); the joint PID's reference table (`enum("rt_jref_layout", n)`, its
width depends on n) is read by runtime.tracking."""
from __future__ import annotations

from functools import lru_cache
from types import SimpleNamespace

import cffi

from .core import cdef_text


@lru_cache(maxsize=None)
def _ffi(dof: int, p: int):
    ffi = cffi.FFI()
    ffi.cdef(cdef_text(dof, p))
    return ffi


def enum(name: str, dof: int = 1, p: int = 0) -> dict:
    """Enumerator -> value of `enum name` in rt_api.h for a robot of `dof` joints and `p` base
    inertial parameters."""
    return dict(_ffi(dof, p).typeof(f"enum {name}").relements)


def _members(name: str, prefix: str) -> SimpleNamespace:
    """The dof-independent enum `name` as attributes without `prefix` (SEG.T1 = SG_T1)."""
    return SimpleNamespace(**{k[len(prefix):]: v for k, v in enum(name).items()})


SEG = _members("rt_seg_layout", "SG_")
TG = _members("rt_tg_layout", "TG_")
LIMITS = enum("rt_limits")


@lru_cache(maxsize=None)
def log_columns(dof: int, table: str = "rt_log", prefix: str = "LG_", p: int = 0) -> tuple[dict, int]:
    """({column name: index or slice}, row width) of a C loop's log rows, from its enums
    `<table>_scalars` and `<table>_vectors` (rt_run's "rt_log", LG_; ca_run's "ca_log", CL_) for `dof`
    joints and `p` base parameters (core.n_params); a vector column runs to the next enumerator."""
    cols = {k[len(prefix):]: v for k, v in sorted(enum(f"{table}_scalars", dof, p).items(), key=lambda kv: kv[1])
            if k != f"{prefix}SCALARS"}
    vec = sorted(enum(f"{table}_vectors", dof, p).items(), key=lambda kv: kv[1])
    for (k, start), (_, end) in zip(vec, vec[1:]):
        cols[k[len(prefix):]] = slice(start, end)
    return cols, vec[-1][1]

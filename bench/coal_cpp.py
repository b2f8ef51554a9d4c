"""Pair distances: runtime/csrc/geometry.c against coal's C++ (the library of the `coal` wheel, FCL's
successor) on the very same pairs, both timed in C/C++ loops by timing.h (no Python per pair).

Pair sets (written to disk once per run, fixed seeds; format in coal_bench.cpp):
  - one per pair kind, POOL random pairs of REDIESTRO-sized primitives: radius 0.03-0.15 m, axis
    0.05-0.5 m, uniform random orientation, centres uniform in a 1 m cube (about a fifth overlap);
  - `rediestro-step`: all the pairs one collision-avoidance step of REDIESTRO checks (every arm
    primitive against every obstacle, then the self-collision primitive pairs, the pair order of
    ca.h's ca_sim), at POOL recorded configurations (bench/avoidance.py); one call = one step.

Flags, the same on both sides: the wheel's libcoal.so is a CMake Release build (-O3 -DNDEBUG) for
baseline x86-64 (no AVX instruction in it), so our geometry.c and both timing programs are compiled with
FLAGS = -O3 -DNDEBUG and no -march; ours is also timed at the harness' -O3 -march=native (+ FMA
contraction) as a second figure. coal's own code cannot be rebuilt here (the wheel ships no sources).

coal_bench is compiled once and cached under bench/build/coal/ by a hash of its source, timing.h, the
flags, the compiler and coal's version; geo_bench (seconds to build) by a hash of its sources and flags.
"""
from __future__ import annotations

import importlib.metadata
import sysconfig
from pathlib import Path

import numpy as np

from .common import BENCH, BUILD, C_CONTRACT, CC, CXX, OPT, CachedBuild, compiler_version, digest, run
from .harness import POOL, parse

SRC = BENCH / "coal_bench.cpp"
OURS = BENCH / "geo_bench.c"
CSRC = BENCH.parent / "runtime" / "csrc"
FLAGS = ["-O3", "-DNDEBUG"]                     # coal's CMake Release build, baseline x86-64
NATIVE = OPT + C_CONTRACT                       # the harness' flags
# coal's CMake interface definitions (lib/cmake/coal/coalTargets.cmake)
DEFINES = ["-DCOAL_HAS_OCTOMAP", "-DCOAL_HAVE_OCTOMAP", "-DOCTOMAP_MAJOR_VERSION=1", "-DOCTOMAP_MINOR_VERSION=10",
           "-DOCTOMAP_PATCH_VERSION=0"]
KINDS = {"sphere": 0, "capsule": 1, "cylinder": 2}
PAIR_KINDS = [("sphere", "sphere"), ("sphere", "capsule"), ("sphere", "cylinder"), ("capsule", "capsule"),
              ("capsule", "cylinder"), ("cylinder", "cylinder")]
TOUCH = 1e-7            # |distance| below this: touching within coal's tolerance, either sign is right


def coal_version() -> str:
    try:
        return importlib.metadata.version("libcoal")
    except importlib.metadata.PackageNotFoundError:
        return "unknown"


def prefix() -> Path:
    """<venv>/lib/pythonX.Y/site-packages/cmeel.prefix, holding include/coal and lib/libcoal.so."""
    for base in (sysconfig.get_paths()["purelib"], sysconfig.get_paths()["platlib"]):
        p = Path(base) / "cmeel.prefix"
        if (p / "include" / "coal").is_dir() and (p / "lib" / "libcoal.so").exists():
            return p
    raise FileNotFoundError("cmeel.prefix with include/coal and lib/libcoal.so not found: pip install coal")


def command(exe: Path) -> list:
    p = prefix()
    return [CXX, *FLAGS, "-std=c++17", "-w", *DEFINES, f"-I{p / 'include'}", f"-I{p / 'include' / 'eigen3'}",
            f"-I{BENCH}", str(SRC), "-o", str(exe), f"-L{p / 'lib'}", f"-Wl,-rpath,{p / 'lib'}", "-lcoal"]


def binary_path() -> Path:
    key = digest(SRC.read_bytes(), (BENCH / "timing.h").read_bytes(), " ".join(FLAGS + DEFINES),
                 compiler_version(CXX), coal_version())
    return BUILD / "coal" / f"coal_bench-{key}"


class Build(CachedBuild):
    """The cached coal program, or a background compile of it (start() then wait())."""

    def __init__(self):
        super().__init__(binary_path(), command, "coal comparison")


def build_ours(flags=FLAGS) -> Path:
    """geo_bench.c + runtime/csrc/geometry.c (each its own object), cached by a hash of the sources."""
    srcs = [OURS, CSRC / "geometry.c"]
    key = digest(*(s.read_bytes() for s in srcs + [CSRC / "geometry.h", BENCH / "timing.h"]), " ".join(flags),
                 compiler_version(CC))
    exe = BUILD / "coal" / f"geo_bench-{key}"
    if exe.is_file():
        return exe
    exe.parent.mkdir(parents=True, exist_ok=True)
    objs = []
    for s in srcs:
        o = exe.parent / f"{s.stem}-{key}.o"
        run([CC, *flags, "-std=c99", "-D_POSIX_C_SOURCE=199309L", f"-I{CSRC}",
             f"-I{BENCH}", "-c", s, "-o", o])
        objs.append(o)
    tmp = exe.with_suffix(".tmp")
    run([CC, *flags, *objs, "-o", tmp, "-lm"])
    for o in objs:
        o.unlink()
    tmp.replace(exe)
    return exe


def random_rows(kind: str, rng, n: int) -> np.ndarray:
    """n REDIESTRO-sized primitives of one kind as rows [p0, p1, r] (a sphere: p1 = p0 = centre)."""
    c = rng.uniform(-0.5, 0.5, (n, 3))
    r = rng.uniform(0.03, 0.15, n)
    if kind == "sphere":
        return np.column_stack([c, c, r])
    e = rng.normal(size=(n, 3))
    e /= np.linalg.norm(e, axis=1, keepdims=True)
    half = rng.uniform(0.025, 0.25, n)[:, None] * e
    return np.column_stack([c - half, c + half, r])


def kind_sets(seed: int = 9) -> dict:
    """{'sphere-cylinder': (ka (1,), kb (1,), A (POOL, 1, 7), B (POOL, 1, 7), shared=False), ...}"""
    rng = np.random.default_rng(seed)
    out = {}
    for a, b in PAIR_KINDS:
        A, B = random_rows(a, rng, POOL), random_rows(b, rng, POOL)
        out[f"{a}-{b}"] = (np.array([KINDS[a]]), np.array([KINDS[b]]), A[:, None, :], B[:, None, :], False)
    return out


def step_set(prim_kinds, prim_rows, obs_kinds, obs_rows, self_pairs) -> tuple:
    """The pairs of one collision-avoidance step at each of S recorded steps, in ca.h's pair order
    (obstacle k with primitive i at k * nprim + i, then the self pairs), as a shared-shape set of POOL
    steps (the S steps cycled when S < POOL, evenly subsampled when S > POOL).
    prim_rows (S, nprim, 7), obs_rows (S, nobs, 7): world rows [p0, p1, r]; self_pairs [(i, j)]."""
    prim_rows, obs_rows = np.asarray(prim_rows, float), np.asarray(obs_rows, float)
    S, P, O = len(prim_rows), prim_rows.shape[1], obs_rows.shape[1]
    pick = np.arange(POOL) % S if S <= POOL else np.linspace(0, S - 1, POOL).round().astype(int)
    ia = [i for _ in range(O) for i in range(P)] + [i for i, _ in self_pairs]
    A = prim_rows[pick][:, ia]
    B = np.concatenate([np.repeat(obs_rows[pick], P, axis=1), prim_rows[pick][:, [j for _, j in self_pairs]]], axis=1)
    ka = np.asarray(prim_kinds)[ia]
    kb = np.concatenate([np.repeat(np.asarray(obs_kinds, int), P), np.asarray(prim_kinds)[[j for _, j in self_pairs]]])
    return ka, kb, A, B, True


def write_sets(sets: dict, directory: Path) -> Path:
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    lines = []
    for name, (ka, kb, A, B, shared) in sets.items():
        m = len(ka)
        if A.shape != (POOL, m, 7) or B.shape != (POOL, m, 7):
            raise ValueError(f"set {name}: rows must be ({POOL}, {m}, 7), got {A.shape}, {B.shape}")
        if shared:
            for X in (A, B):
                size = np.column_stack([X[:, :, 6], np.linalg.norm(X[:, :, 3:6] - X[:, :, :3], axis=2)])
                if np.max(np.abs(size - size[0])) > 1e-9:
                    raise ValueError(f"set {name}: shared shapes must keep their radius and length at every step")
        lines.append(f"{name} {m} {int(shared)} " + " ".join(f"{int(x)} {int(y)}" for x, y in zip(ka, kb)))
        np.ascontiguousarray(A, dtype="<f8").tofile(directory / f"{name}.a.bin")
        np.ascontiguousarray(B, dtype="<f8").tofile(directory / f"{name}.b.bin")
    (directory / "sets.txt").write_text("\n".join(lines) + "\n")
    return directory


def _read(directory: Path, sets: dict, suffix: str) -> dict:
    return {name: np.fromfile(Path(directory) / f"{name}.{suffix}.bin", dtype="<f8") for name in sets}


def check(coal_exe: Path, ours_exe: Path, directory: Path, sets: dict) -> dict:
    """coal's and our distances on every timed pair, per set: max |difference| over the separated pairs
    (both > TOUCH) for coal's default request and the tight one, and the pairs where the answer to "in
    collision?" differs (neither touching, coal's answer finite: its EPA returns -DBL_MAX on some
    overlapping cylinder pairs, counted apart); plus ours against the Python API (runtime.geometry,
    the -O2 cffi build) on the same pairs."""
    from runtime.geometry import closest_arrays
    run([coal_exe, "check", directory], timeout=600)
    run([ours_exe, "check", directory], timeout=600)
    dc, dt, do = (_read(directory, sets, x) for x in ("coal", "coal-tight", "rdm"))
    out = {}
    for name, (ka, kb, A, B, _) in sets.items():
        o = do[name]
        py, _ = closest_arrays(np.tile(ka, POOL), A.reshape(-1, 7), np.tile(kb, POOL), B.reshape(-1, 7))
        r = {"pairs": int(o.size), "pairs_per_call": len(ka), "overlapping": int(np.sum(o < 0)),
             "max_abs_diff_python": float(np.max(np.abs(py[:, 0] - o)))}
        for label, c in (("coal", dc[name]), ("coal_tight", dt[name])):
            finite = np.abs(c) < 1e300
            sep = finite & (c > TOUCH) & (o > TOUCH)
            clear = finite & (np.abs(c) > TOUCH) & (np.abs(o) > TOUCH)
            r[label] = {"max_abs_diff_separated": float(np.max(np.abs(c - o)[sep])) if sep.any() else None,
                        "collision_answer_differs": int(np.sum((c <= 0)[clear] != (o <= 0)[clear])),
                        "failed": int(np.sum(~finite))}
        out[name] = r
    return out


def time_sets(exe: Path, directory: Path, repeats: int, target_us: float, only=None) -> dict:
    return parse(run([exe, "time", directory, repeats, target_us] + ([only] if only else []), timeout=1200).stdout)


def measure(repeats: int, target_us: float, rounds: int, extra_sets=None, log=print) -> dict:
    """Build (or take the cached) programs, write the pair sets (the kinds and `extra_sets`, e.g. the
    REDIESTRO step of bench.avoidance), check coal against ours on every pair, then time ours (the
    FLAGS and the NATIVE build) and coal alternately over `rounds` rounds (best round per entry)."""
    from .run import combine
    b = Build()
    if not b.cached:
        log(f"compiling the coal comparison once ({' '.join(FLAGS)})")
    coal_exe = b.wait()
    ours, native = build_ours(FLAGS), build_ours(NATIVE)
    sets = {**kind_sets(), **(extra_sets or {})}
    directory = write_sets(sets, BUILD / "coal" / "pairs")
    chk = check(coal_exe, ours, directory, sets)
    worst = max(r["coal_tight"]["max_abs_diff_separated"] or 0.0 for r in chk.values())
    log(f"coal (tolerance 1e-9) and ours agree to {worst:.1e} m on the separated pairs of {len(sets)} sets")
    rs = []
    for k in range(rounds):
        log(f"pairs timing round {k + 1}/{rounds}: ours ({' '.join(FLAGS)}; {' '.join(NATIVE)}), then coal")
        rs.append(time_sets(ours, directory, repeats, target_us))
        rs.append({("rdm-native", n): v for (_, n), v in time_sets(native, directory, repeats, target_us).items()})
        rs.append(time_sets(coal_exe, directory, repeats, target_us))
    return {"flags": " ".join(FLAGS), "native_flags": " ".join(NATIVE), "coal_version": coal_version(),
            "binary": {"path": str(coal_exe), "compiled_seconds": b.seconds, "cmd": " ".join(command(coal_exe)[:-6])},
            "sets": {n: {"pairs_per_call": len(s[0])} for n, s in sets.items()}, "check": chk,
            "timing": {f"{lab}:{name}": v for (lab, name), v in combine(rs).items()}}

"""Paths, compiler flags, subprocess and progress helpers shared by the benchmark modules."""
from __future__ import annotations

import hashlib
import os
import platform
import subprocess
import sys
import signal
import sysconfig
import time
from pathlib import Path

BENCH = Path(__file__).resolve().parent
ROOT = BENCH.parent
BUILD = Path(os.environ.get("RDM_BENCH_BUILD", BENCH / "build"))
CC = os.environ.get("CC", "gcc")
CXX = os.environ.get("CXX", "g++")
OPT = ["-O3", "-march=native"]            # the same for rdm, naive CasADi and Pinocchio
# C in ISO mode (-std=c99) is never contracted to fused multiply-adds by GCC, C++ is (its default):
# the C sources get contraction too, so every side may fuse a b + c (rdm's kernels also fuse explicitly)
C_CONTRACT = ["-ffp-contract=fast"]
# Layouts: bytes of read-only data linked ahead of the timed code, which moves its constants and
# nothing else (same machine code, same inputs). On the machine of the report, where the constants
# landed moved an rdm kernel's time by up to 45 % and a program's time stayed with its layout from run
# to run, so one build is one draw (Mytkowicz et al., "Producing wrong data without doing anything
# obviously wrong!", ASPLOS 2009): where this matters, both sides are timed in every layout and the
# median taken (`layout_exe`).
LAYOUTS = (0, 8, 16, 24, 32, 40, 48, 56)
_T0 = time.perf_counter()


def log(msg: str):
    print(f"[bench {time.perf_counter() - _T0:7.1f} s] {msg}", file=sys.stderr, flush=True)


def run(cmd, timeout=None, cwd=None, check=True, stderr=subprocess.PIPE) -> subprocess.CompletedProcess:
    """Run a command in its own process group (`rdm.build.run_in_group`: on timeout or interrupt the
    whole group, e.g. gcc's cc1, is killed), so nothing keeps running behind the benchmark."""
    from rdm.build import run_in_group
    p = run_in_group([str(c) for c in cmd], timeout=timeout, cwd=cwd, stderr=stderr)
    if check and p.returncode != 0:
        raise RuntimeError(f"command failed ({p.returncode}): {' '.join(map(str, cmd))}\n{p.stderr[-4000:]}")
    return p


def compiler_version(cc: str = CC) -> str:
    try:
        return run([cc, "--version"]).stdout.splitlines()[0].strip()
    except Exception as e:  # pragma: no cover
        return f"{cc}: unknown ({e})"


def digest(*parts) -> str:
    h = hashlib.sha256()
    for p in parts:
        h.update(p if isinstance(p, bytes) else str(p).encode())
        h.update(b"\0")
    return h.hexdigest()[:16]


def layout_exe(exe: Path, pad: int) -> Path:
    """The program `exe` linked in layout `pad` (LAYOUTS); layout 0 is `exe` itself."""
    exe = Path(exe)
    return exe if not pad else exe.with_name(f"{exe.name}-pad{pad}")


def link(objs, exe: Path, pad: int = 0, cxx: bool = False) -> Path:
    """Link objects into layout `pad` of `exe`: a `pad`-byte constant array linked first."""
    out = layout_exe(exe, pad)
    first = []
    if pad:
        src = out.parent / f"layout_pad{pad}.c"
        first = [src.with_suffix(".o")]
        if not first[0].is_file():
            src.write_text(f'const char rdm_bench_layout[{pad}] = "x";  /* bench/common.py LAYOUTS */\n')
            run([CC, "-c", src, "-o", first[0]])
    tmp = out.with_name(out.name + ".tmp")
    run([CXX if cxx else CC, *OPT, *first, *objs, "-o", tmp, "-lm"])
    tmp.replace(out)
    return out


def compile_c(sources, exe: Path, extra=(), timeout=None, layouts=(0,)) -> dict:
    """Compile C sources to `exe` with OPT, each source its own object (no cross-TU inlining, so a
    generated kernel is called as a library user calls it), linked in each of `layouts`
    (`layout_exe`). Returns {source name: seconds}."""
    exe = Path(exe)
    exe.parent.mkdir(parents=True, exist_ok=True)
    times, objs = {}, []
    for s in sources:
        o = exe.parent / (Path(s).stem + ".o")
        t = time.perf_counter()
        run([CC, *OPT, *C_CONTRACT, "-std=c99", "-D_POSIX_C_SOURCE=199309L", "-c", s, "-o", o, *extra],
            timeout=timeout)
        times[Path(s).name] = time.perf_counter() - t
        objs.append(o)
    for pad in layouts:
        link(objs, exe, pad)
    for o in objs:
        o.unlink()
    return times


def site_include() -> Path:
    """<venv>/lib/pythonX.Y/site-packages/cmeel.prefix/include (Pinocchio, Eigen, boost headers)."""
    for base in (sysconfig.get_paths()["purelib"], sysconfig.get_paths()["platlib"]):
        p = Path(base) / "cmeel.prefix" / "include"
        if (p / "pinocchio").is_dir():
            return p
    raise FileNotFoundError("cmeel.prefix/include/pinocchio not found: pip install pin cmeel-eigen")


def cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def cpu_flags() -> set:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("flags"):
                return set(line.split(":", 1)[1].split())
    except OSError:
        pass
    return set()


def machine() -> dict:
    flags = cpu_flags()
    simd = [f for f in ("avx512f", "avx2", "fma", "avx") if f in flags]
    return {"cpu": cpu_model(), "cores": os.cpu_count(), "simd": simd, "kernel": platform.release(),
            "python": platform.python_version(), "cc": compiler_version(CC), "cxx": compiler_version(CXX),
            "flags": " ".join(OPT) + f" (C: + {' '.join(C_CONTRACT)}, what g++ does by default)"}


class CachedBuild:
    """A compiled program cached at `exe` (its name carries the key of everything it was built from),
    or a background compile of it by `command(path) -> argv` (start() then wait())."""

    def __init__(self, exe: Path, command, what: str):
        self.exe, self.command, self.what = exe, command, what
        self.proc = None
        self.t0 = None
        self.seconds = None        # compile time when compiled in this run
        self.cached = self.exe.is_file()

    def start(self):
        if self.cached or self.proc is not None:
            return self
        self.exe.parent.mkdir(parents=True, exist_ok=True)
        tmp = self.exe.with_suffix(".tmp")
        self._tmp = tmp
        self.log = open(self.exe.parent / "compile.log", "w")
        self.t0 = time.perf_counter()
        self.proc = subprocess.Popen(self.command(tmp), stdout=self.log, stderr=subprocess.STDOUT,
                                     start_new_session=True)
        return self

    def wait(self, timeout=1800) -> Path:
        if self.cached:
            return self.exe
        if self.proc is None:
            self.start()
        try:
            rc = self.proc.wait(timeout=timeout)
        except BaseException:          # interrupted or too slow: take the compiler down with us
            os.killpg(self.proc.pid, signal.SIGKILL)
            self.proc.wait()
            self._tmp.unlink(missing_ok=True)
            raise
        finally:
            self.log.close()
        if rc != 0:
            raise RuntimeError(f"{self.what} failed to compile (see {self.exe.parent / 'compile.log'})")
        self.seconds = time.perf_counter() - self.t0
        self._tmp.replace(self.exe)
        self.cached = True
        return self.exe

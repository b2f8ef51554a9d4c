"""Compile a generated module with cffi (API mode) into an importable extension, and keep build
folders honest.

Every compiler runs in a child process in its own process group (session), killed as a group if the
caller is interrupted or fails, so no orphaned cc1 survives; a compiler failure is one line (the
compiler's first error). A build folder is assembled under `.tmp-<stem>-<pid>-<token>` (created with the
user's umask), gets a manifest.json recording the size and sha256 of each file (written last), and is
renamed into place by `install`, which replaces a damaged build atomically and treats a build that a
concurrent run installed first as the winner. `intact` checks a build before it is served.
"""
from __future__ import annotations

import errno
import hashlib
import importlib.util
import json
import os
import re
import secrets
import shutil
import signal
import subprocess
import sys
import time
from contextlib import contextmanager
from pathlib import Path

from .errors import RdmInputError
from .escape import c_identifier

CFLAGS = ["-O2", "-std=c99", "-fno-math-errno", "-g0"]   # after Python's -O3 -g: no debug info (REDIESTRO's .so 6.7 MB -> 0.16 MB)
MANIFEST = "manifest.json"
STALE_SECONDS = 24 * 3600      # a temporary build folder older than this is removed even if its pid lives
_TMP = re.compile(r"\.tmp-[a-z_][a-z0-9_]*-(\d+)-[\w-]+")


def cdef_from_header(header: str) -> str:
    return "\n".join(re.findall(r"^void \w+\(.*?\);$", header, re.M))


def run_in_group(cmd: list, stdin: str | None = None, timeout: float | None = None,
                 **popen) -> subprocess.CompletedProcess:
    """Run `cmd` in its own process group (session), output captured unless `popen` says otherwise; if
    we are interrupted or time out, the whole group (a compiler driver and its cc1) is killed before
    the exception propagates."""
    popen = {"stdout": subprocess.PIPE, "stderr": subprocess.PIPE, **popen}
    with subprocess.Popen(cmd, stdin=None if stdin is None else subprocess.PIPE, text=True,
                          start_new_session=True, **popen) as proc:
        try:
            out, err = proc.communicate(stdin, timeout=timeout)
        except BaseException:
            try:
                os.killpg(proc.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            proc.wait()
            raise
    return subprocess.CompletedProcess(cmd, proc.returncode, out, err)


def run_compiler(cmd: list, stdin: str = "") -> str:
    """`cmd`'s stdout (run_in_group); a non-zero exit is RdmInputError('compiler', <first error line>)."""
    p = run_in_group(cmd, stdin, env=_child_env())
    if p.returncode != 0:
        raise RdmInputError("compiler", first_error(p.stderr) or f"exit status {p.returncode}")
    return p.stdout


def _child_env() -> dict:
    """The environment of a child Python: this package importable even when it is not installed."""
    root = str(Path(__file__).resolve().parent.parent)
    path = os.environ.get("PYTHONPATH")
    return dict(os.environ, PYTHONPATH=root + (os.pathsep + path if path else ""))


def first_error(stderr: str) -> str:
    """The compiler's first error line (paths reduced to file names), else the last line."""
    lines = [l.strip() for l in stderr.splitlines() if l.strip()]
    line = next((l for l in lines if "error" in l.lower()), lines[-1] if lines else "")
    line = re.sub(r"(?:[^\s:]*/)+([^\s/:]+:)", r"\1", line)
    return line if len(line) <= 200 else line[:197] + "..."


def compile_module(directory: Path, robot: str, module: str, header: str) -> Path:
    """Build `module` from <robot>.c in `directory` (in a child process); returns the shared object."""
    robot = c_identifier(robot)
    return cffi_build(directory, module, f'#include "{robot}.h"', [f"{robot}.c"], cdef_from_header(header),
                      CFLAGS)


def cffi_build(directory: Path, module: str, include: str, sources: list, cdef: str, cflags: list) -> Path:
    """Compile `sources` (file names in `directory`) into the cffi extension `module`, `include` as its
    C preamble, in a child Python in its own process group (run_compiler); everything the build leaves
    beside the files already there is removed. Returns the shared object."""
    directory = Path(os.path.abspath(directory))
    keep = {p.name for p in directory.iterdir()}
    job = {"cdef": cdef, "module": module, "include": include, "directory": str(directory),
           "sources": [str(directory / f) for f in sources], "cflags": list(cflags)}
    so = Path(json.loads(run_compiler([sys.executable, "-m", "rdm.build"], json.dumps(job)).splitlines()[-1]))
    for junk in directory.iterdir():        # cffi's module source, objects and the folders it mirrors them in
        if junk.name in keep or junk.name == so.name:
            continue
        if junk.is_dir():
            shutil.rmtree(junk)
        else:
            junk.unlink()
    return so


def _compile_job():
    """The child of cffi_build: the cffi build described by the JSON on stdin."""
    import cffi
    job = json.load(sys.stdin)
    ffi = cffi.FFI()
    ffi.cdef(job["cdef"])
    ffi.set_source(job["module"], job["include"], sources=job["sources"], include_dirs=[job["directory"]],
                   extra_compile_args=job["cflags"], libraries=["m"])
    print(json.dumps(ffi.compile(tmpdir=job["directory"], target=f"{job['module']}.*", verbose=False)))


def import_module(path: Path, module: str):
    if module in sys.modules:
        return sys.modules[module]
    spec = importlib.util.spec_from_file_location(module, os.fspath(path))
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    sys.modules[module] = mod
    return mod


# --- build folders ---------------------------------------------------------------------------------

def new_build_dir(parent: Path, stem: str) -> Path:
    """A fresh `.tmp-<stem>-<pid>-<token>` folder in `parent` (mode from the umask, unlike mkdtemp)."""
    parent.mkdir(parents=True, exist_ok=True)
    d = parent / f".tmp-{stem}-{os.getpid()}-{secrets.token_hex(4)}"
    d.mkdir()
    return d


def remove_stale(parent: Path):
    """Remove temporary build folders whose process is gone or that are older than STALE_SECONDS."""
    if not parent.is_dir():
        return
    now = time.time()
    for p in parent.iterdir():
        m = _TMP.fullmatch(p.name)
        if m is None:
            continue
        try:
            old = now - p.lstat().st_mtime > STALE_SECONDS
        except FileNotFoundError:
            continue
        if old or not _alive(int(m.group(1))):
            shutil.rmtree(p, ignore_errors=True)


@contextmanager
def assembling(final: Path, stem: str, required=()):
    """A fresh build folder (`new_build_dir` next to `final`, stale ones removed first) to fill in the
    with-block; `install`ed as `final` when the block ends, removed if it raises."""
    remove_stale(final.parent)
    tmp = new_build_dir(final.parent, stem)
    try:
        yield tmp
        install(tmp, final, required)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:         # another user's process
        return True
    try:                            # an unreaped zombie is not building anything
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except (OSError, IndexError):
        return True


def file_record(path: Path) -> dict:
    data = Path(path).read_bytes()
    return {"bytes": len(data), "sha256": hashlib.sha256(data).hexdigest()}


def write_manifest(d: Path, manifest: dict, files: list):
    """manifest.json of the build folder `d` (last, atomically), with the record of each of `files`."""
    manifest = dict(manifest, files={name: file_record(d / name) for name in files})
    write_atomic(d / MANIFEST, json.dumps(manifest, indent=1))


def write_atomic(path: Path, data) -> Path:
    """Write `data` (str, bytes, or a function writing to a binary file) whole or not at all: into a
    temporary file next to `path`, then renamed onto it, with the mode a plain open() gives (0666 less
    the umask, unlike mkstemp's 0600)."""
    path = Path(path)
    tmp = path.with_name(f".tmp-{os.getpid()}-{secrets.token_hex(4)}-{path.name}")
    try:
        with open(tmp, "xb") as f:
            if callable(data):
                data(f)
            else:
                f.write(data.encode() if isinstance(data, str) else data)
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return path


def load_manifest(d: Path, required=()) -> dict:
    """The manifest of build folder `d`, or RdmInputError('manifest', ...) if it is missing or damaged."""
    path = Path(d) / MANIFEST
    try:
        m = json.loads(path.read_text())
    except OSError as e:
        raise RdmInputError("manifest", f"cannot read: {e.strerror}", str(path)) from None
    except (UnicodeDecodeError, ValueError) as e:
        raise RdmInputError("manifest", f"damaged ({type(e).__name__}); generate again to rebuild",
                            str(path)) from None
    missing = [k for k in ("files", *required) if not isinstance(m, dict) or k not in m]
    if missing:
        raise RdmInputError("manifest", f"damaged (no {', '.join(missing)}); generate again to rebuild", str(path))
    return m


def intact(d: Path, required=()) -> bool:
    """Whether build folder `d` has a manifest with the `required` keys and every file it records
    exists with the recorded size and sha256."""
    try:
        m = load_manifest(d, required)
        files = m["files"]
        return isinstance(files, dict) and bool(files) and all(
            (Path(d) / name).is_file() and (Path(d) / name).stat().st_size == rec["bytes"]
            and file_record(Path(d) / name) == rec for name, rec in files.items())
    except (RdmInputError, OSError, TypeError, KeyError):
        return False


def install(tmp: Path, final: Path, required=()) -> None:
    """Rename the complete build `tmp` to `final`. If `final` exists and is intact (a concurrent run
    finished first, or its rename beat ours: ENOTEMPTY/EEXIST) it is kept and `tmp` removed; a damaged
    `final` is renamed aside, replaced and then deleted."""
    for _ in range(3):
        aside = None
        if os.path.lexists(final):
            if intact(final, required):
                shutil.rmtree(tmp, ignore_errors=True)
                return
            aside = tmp.with_name(tmp.name + "-old")
            try:
                os.rename(final, aside)
            except FileNotFoundError:       # another run moved it away first
                aside = None
        try:
            os.rename(tmp, final)
            return
        except OSError as e:
            if e.errno not in (errno.ENOTEMPTY, errno.EEXIST):
                raise
        finally:
            if aside is not None:
                shutil.rmtree(aside, ignore_errors=True)
    raise OSError(errno.EEXIST, "replaced by concurrent builds three times", str(final))


# --- the fastcall extension ------------------------------------------------------------------------

def fastcall_module(cache_root: Path):
    """Compile (once per Python/numpy/source) and import the `rdm/fastcall.c` CPython type; a
    damaged cached build is rebuilt. Once imported it is the process's, whatever `cache_root`."""
    name = "_rdm_fastcall"
    if name in sys.modules:
        return sys.modules[name]
    import sysconfig

    import numpy as np
    src = Path(__file__).with_name("fastcall.c")
    key = hashlib.sha256(src.read_bytes() + f"{sys.version}|{np.__version__}".encode()).hexdigest()[:16]
    d = Path(os.path.abspath(cache_root)) / ".builds" / f"_fastcall-{key}"
    so = f"{name}{sysconfig.get_config_var('EXT_SUFFIX')}"
    if not intact(d, ("module",)):
        with assembling(d, "_fastcall", ("module",)) as tmp:
            run_compiler(["gcc", "-O2", "-shared", "-fPIC", "-pthread", "-std=c99", "-Wall", "-Wextra",
                          f"-I{sysconfig.get_paths()['include']}", f"-I{np.get_include()}", str(src),
                          "-o", str(tmp / so)])
            write_manifest(tmp, {"module": name}, [so])
    return import_module(d / so, name)


if __name__ == "__main__":
    _compile_job()

"""Output files of a run (summary.json, logs, PNGs): written whole or not at all, with the user's umask."""
from __future__ import annotations

import tempfile
from pathlib import Path

from rdm.errors import RdmInputError


def output_dir(out) -> Path:
    """Create the output folder `out` (parents too), or RdmInputError('output', ...) naming why not."""
    out = Path(out)
    try:
        out.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=out):        # writable (not read-only, not someone else's)
            pass
    except FileExistsError:
        raise RdmInputError("output", "exists and is not a folder", str(out)) from None
    except OSError as e:
        raise RdmInputError("output", f"cannot create or write the folder: {e.strerror}", str(out)) from None
    return out


def shipped(folder: Path) -> list:
    """The names of the YAML files shipped in `folder` (scenarios, studies)."""
    return sorted(p.stem for p in folder.glob("*.yaml"))


def resolve_shipped(folder: Path, name: str, field: str, what: str) -> Path:
    """A shipped file of `folder` by name, or the path of a file of the user's (read_text later refuses
    what is not a regular UTF-8 file); else RdmInputError(field, ...) listing what is shipped."""
    if name in shipped(folder):
        return folder / f"{name}.yaml"
    p = Path(name)
    if p.exists():
        return p
    raise RdmInputError(field, f"unknown {what} {name!r} (shipped: {', '.join(shipped(folder))}, or the path "
                               f"of a {what} .yaml file)")

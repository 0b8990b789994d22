"""Output paths checked before any work: a command that would fail to write its results
says so at once (exit 2 on the command line), not after a long simulation.

Each check finds the nearest existing ancestor of the path, requires it to be a directory,
and proves it writable by creating (and removing) a probe file there: permission bits alone
do not tell (a read-only file system, or root, for whom ``os.access`` says yes to all).
Nothing is created at the path itself.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

__all__ = ["check_output_dir", "check_output_file", "inside"]


def _existing_ancestor(path: Path, option: str) -> Path:
    """The nearest existing ancestor of ``path`` (itself excluded), which must be a directory."""
    for parent in path.absolute().parents:
        if parent.exists():
            if not parent.is_dir():
                raise ValueError(f"{option} {str(path)!r}: {str(parent)!r} is a file, not a directory")
            return parent
    return Path(path.absolute().anchor)  # pragma: no cover - the root always exists


def _probe(directory: Path, path: Path, option: str) -> None:
    """Raise unless a file can be created in ``directory``."""
    try:
        fd, name = tempfile.mkstemp(prefix=".bipedlab-probe-", dir=directory)
    except OSError as err:
        raise ValueError(
            f"{option} {str(path)!r}: cannot write in {str(directory)!r} ({err.strerror or err})"
        ) from None
    os.close(fd)
    os.unlink(name)


def check_output_dir(path, option: str = "--out") -> Path:
    """``path`` as a Path if it is, or can be created as, a writable directory; else a
    ValueError naming ``option`` and the path (a file in the way, an unwritable parent). An empty
    ``path`` is refused before it becomes a Path (``Path("")`` is ".", the working directory)."""
    if str(path).strip() == "":
        raise ValueError(f"{option} must not be empty")
    path = Path(path)
    if path.exists():
        if not path.is_dir():
            raise ValueError(f"{option} {str(path)!r} exists and is not a directory")
        _probe(path, path, option)
        return path
    _probe(_existing_ancestor(path, option), path, option)
    return path


def check_output_file(path, option: str = "--out") -> Path:
    """``path`` as a Path if a file can be written there (its directory made if missing):
    not a directory, its nearest existing ancestor a writable directory (an empty ``path`` refused, as
    :func:`check_output_dir`)."""
    if str(path).strip() == "":
        raise ValueError(f"{option} must not be empty")
    path = Path(path)
    if path.is_dir():
        raise ValueError(f"{option} {str(path)!r} is a directory, not a file")
    if path.exists() and not os.access(path, os.W_OK):
        raise ValueError(f"{option} {str(path)!r} exists and is not writable")
    _probe(_existing_ancestor(path, option), path, option)
    return path


def inside(root, target) -> bool:
    """Whether ``target`` (relative to ``root`` unless absolute) resolves inside ``root``:
    no ``..`` or link leads out of it."""
    root = Path(root).resolve()
    full = (root / target).resolve()
    return full == root or root in full.parents

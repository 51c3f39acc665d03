"""Files adaug writes: atomically, with an adaug error naming the path when it cannot."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from adaug.errors import AdaugError


def write_atomic(path: Path, data: str | bytes) -> None:
    """Write a file through a temporary file in the same folder and rename it.

    Nothing is left half-written when the process dies mid-way.
    """
    path = Path(path)
    blocker = next((a for a in path.parents if a.exists() and not a.is_dir()), None)
    if blocker is not None:
        raise AdaugError(f"cannot write {path}: {blocker} is a file, not a directory; choose "
                         "a writable output directory")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        mode = "wb" if isinstance(data, bytes) else "w"
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
        with os.fdopen(fd, mode) as fh:
            fh.write(data)
        os.replace(tmp, path)
    except OSError as exc:
        raise AdaugError(
            f"cannot write {path}: {exc.strerror or exc}; choose a writable output directory"
        ) from exc


def check_writable_dir(path: Path) -> None:
    """Create ``path`` (and its parents) and check that a file can be written in it.

    Raises
    ------
    AdaugError
        Naming the directory and the reason, before any long computation starts.
    """
    path = Path(path)
    try:
        if path.exists() and not path.is_dir():
            raise NotADirectoryError(20, "it is a file, not a directory")
        path.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path, prefix=".adaug-write-test.")
        os.close(fd)
        os.unlink(tmp)
    except OSError as exc:
        raise AdaugError(
            f"cannot write to the output directory {path}: {exc.strerror or exc}; choose a "
            "writable directory (--out / -o)"
        ) from exc

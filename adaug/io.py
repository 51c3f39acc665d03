"""Files adaug writes (atomically, with an adaug error naming the path when it cannot), the
one JSON encoder of the package (:func:`to_jsonable`), and the memory guard of large runs
(:func:`require_memory`)."""

from __future__ import annotations

import errno
import math
import os
import tempfile
import threading
from pathlib import Path

import numpy as np

from adaug.errors import AdaugError, DimensionError


def available_memory() -> int | None:
    """Bytes of memory available to a new allocation (``MemAvailable``), or None if unknown.

    Returns
    -------
    int or None
        From ``/proc/meminfo`` on Linux, else ``os.sysconf`` (available physical pages);
        None where neither tells.
    """
    try:
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return int(os.sysconf("SC_AVPHYS_PAGES")) * int(os.sysconf("SC_PAGE_SIZE"))
    except (AttributeError, ValueError, OSError):
        return None


def require_memory(n_bytes: float, what: str, fix: str) -> None:
    """Refuse, before allocating, a computation that needs more memory than is available.

    Parameters
    ----------
    n_bytes : float
        The estimated need (bytes).
    what : str
        What needs it (e.g. ``"a run of 1e+300 s at T = 0.001 s"``).
    fix : str
        What to change.

    Raises
    ------
    DimensionError
        ``n_bytes`` is not finite, or exceeds the available memory.
    """
    free = available_memory()
    if not math.isfinite(n_bytes) or (free is not None and n_bytes > free):
        need = f"{n_bytes / 2**30:.3g} GiB" if math.isfinite(n_bytes) else "unbounded memory"
        have = "" if free is None else f"; {free / 2**30:.3g} GiB are available"
        raise DimensionError(f"{what} needs {need}{have}: {fix}")


def new_file_mode() -> int:
    """The permissions a new file gets under the user's umask: ``0666 & ~umask``.

    Returns
    -------
    int
        The mode bits (e.g. ``0o644`` under the usual umask ``022``).
    """
    with _UMASK_LOCK:  # reading the umask means setting it: keep other threads out
        mask = os.umask(0o077)
        os.umask(mask)
    return 0o666 & ~mask


_UMASK_LOCK = threading.Lock()


def write_atomic(path: Path, data: str | bytes) -> None:
    """Write a file through a temporary file in the same folder and rename it.

    Nothing is left half-written when the process dies mid-way, and nothing is left behind
    when the write fails (a full disk): the temporary file is removed. The data is flushed to
    the disk before the rename; the file gets the permissions of a new file under the user's
    umask (``0666 & ~umask``), like any file the user creates.

    Parameters
    ----------
    path : path
        The file; its folder is created when missing.
    data : str or bytes
        The content (text is written as UTF-8).

    Raises
    ------
    AdaugError
        The file cannot be written: the path and the reason.
    """
    path = Path(path)
    blocker = next((a for a in path.parents if a.exists() and not a.is_dir()), None)
    if blocker is not None:
        raise AdaugError(f"cannot write {path}: {blocker} is a file, not a directory; choose "
                         "a writable output directory")
    tmp = None
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
        with os.fdopen(fd, "wb") as fh:
            fh.write(data if isinstance(data, bytes) else data.encode())
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp, new_file_mode())
        os.replace(tmp, path)
        tmp = None
    except OSError as exc:
        raise AdaugError(
            f"cannot write {path}: {exc.strerror or exc}; choose a writable output directory"
            + (" or free some space" if exc.errno in (errno.ENOSPC, errno.EDQUOT) else "")
        ) from exc
    finally:
        if tmp is not None:
            Path(tmp).unlink(missing_ok=True)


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


def to_jsonable(value):
    """A JSON-serialisable copy of ``value``: the one encoder of the package.

    NumPy arrays and scalars become lists and numbers; ``nan`` and ``+-inf`` become ``None``;
    a complex number ``{"re": .., "im": ..}``; tuples and sets lists; a path its text; an
    object with ``to_json()`` (a result) or ``as_dict()`` (settings) what that returns,
    converted in turn. Anything else raises ``TypeError`` naming its type.
    """
    if isinstance(value, dict):
        return {str(k): to_jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple | set | frozenset):
        return [to_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return to_jsonable(value.tolist())
    if isinstance(value, np.generic):
        return to_jsonable(value.item())
    if isinstance(value, bool) or value is None or isinstance(value, str | int):
        return value
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, complex):
        return {"re": to_jsonable(value.real), "im": to_jsonable(value.imag)}
    if isinstance(value, Path):
        return str(value)
    for method in ("to_json", "as_dict"):
        if callable(getattr(value, method, None)):
            return to_jsonable(getattr(value, method)())
    raise TypeError(f"cannot write a {type(value).__name__} as JSON")

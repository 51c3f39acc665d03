"""The files of adaug's on-disk caches: folders, checksums, seals and atomic writes.

The compile cache (:mod:`adaug.sim.compile`) and the results cache
(:mod:`adaug.results_cache`) share these primitives, so both have the same guarantees:
folders ``0700`` and refused when not the user's own or writable by group or others, an
entry used only when it is a regular file of the user matching the SHA-256 and key of its
checksum file and carrying the seal of its key, files flushed before they are renamed into
place. Only the standard library is imported here (the CLI's start-up).
"""

from __future__ import annotations

import hashlib
import os
import shutil
import stat
import tempfile
import time
from pathlib import Path

from adaug.errors import CacheError

#: prefix of the string compiled into every cached library: the seal of its key
SEAL_PREFIX = "adaug-cache-key:"

#: a temporary file of a compile older than this (s) belongs to a killed process
STALE_TMP_AGE = 3600.0

#: the largest library the cache accepts, bytes: adaug's are below 10 MB (the 50-neuron
#: lanes build); a larger file (a sparse file, a runaway write) is rebuilt without reading it
MAX_LIBRARY_BYTES = 256 * 2**20


def cache_dir() -> Path:
    """The compiled-function cache: ``$ADAUG_CACHE`` or ``~/.cache/adaug`` (sub-folder ``sim``).

    Returns
    -------
    pathlib.Path
        ``<root>/sim``, with ``root`` the environment variable ``ADAUG_CACHE`` when it is set
        and not empty, else ``~/.cache/adaug``. The folder is not created here.
    """
    root = os.environ.get("ADAUG_CACHE") or os.path.join(os.path.expanduser("~"), ".cache",
                                                         "adaug")
    return Path(root) / "sim"


def clear_path(path: Path) -> None:
    """Remove a folder or a link where a cache file is to be written (a file is replaced
    atomically by the write itself): such an entry would make every write fail."""
    try:
        st = os.lstat(path)
    except FileNotFoundError:
        return
    if stat.S_ISDIR(st.st_mode):
        shutil.rmtree(path)
    elif not stat.S_ISREG(st.st_mode):
        path.unlink()


def sha256_file(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def fsync_file(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def fsync_dir(path: Path) -> None:
    try:
        fsync_file(path)
    except OSError:  # a folder cannot be opened for fsync on some systems
        pass


def rejection(lib: Path, key: str) -> str | None:
    """Why the cached library ``lib`` (of cache key ``key``) must not be loaded, or None.

    Parameters
    ----------
    lib : pathlib.Path
        ``<cache>/<name>_<key>.so``.
    key : str
        The cache key it must have been built for.

    Returns
    -------
    str or None
        The first failed check, in words; None when the library is a regular file of the
        current user, not writable by group or others, whose SHA-256 and key match its
        checksum file and whose bytes carry the seal of ``key``.
    """
    try:
        st = os.lstat(lib)
    except OSError as exc:
        return f"cannot be read: {exc.strerror}"
    if not stat.S_ISREG(st.st_mode):
        return "not a regular file"
    if hasattr(os, "getuid") and st.st_uid != os.getuid():
        return f"owned by uid {st.st_uid}, not by you (uid {os.getuid()})"
    if st.st_mode & 0o022:
        return f"writable by group or others (mode {stat.S_IMODE(st.st_mode):o})"
    if st.st_size > MAX_LIBRARY_BYTES:  # not read: a sparse file would fill the memory
        return (f"{st.st_size / 1e9:.3g} GB, larger than any library adaug builds "
                f"({MAX_LIBRARY_BYTES // 2**20} MiB at most)")
    side = lib.with_name(lib.name + ".sha256")
    try:
        if not stat.S_ISREG(os.lstat(side).st_mode):
            return f"no valid checksum file {side.name} (not a regular file)"
        stored_key, digest = side.read_text().split()
    except (OSError, ValueError, UnicodeDecodeError):
        return f"no valid checksum file {side.name}"
    if stored_key != key:
        return f"its checksum file is of another build (key {stored_key}, expected {key})"
    try:
        data = lib.read_bytes()
    except OSError as exc:
        return f"cannot be read: {exc.strerror}"
    if hashlib.sha256(data).hexdigest() != digest:
        return "its SHA-256 does not match its checksum file (truncated or modified)"
    if f"{SEAL_PREFIX}{key}".encode() not in data:
        return "it does not carry the seal of its key (a library of another build)"
    return None


def _check_folder(path: Path, what: str = "compile cache") -> None:
    st = os.stat(path)
    if not stat.S_ISDIR(st.st_mode):
        raise CacheError(f"the {what} {path} is not a folder; remove it or set "
                         "ADAUG_CACHE to a folder of your own")
    if hasattr(os, "getuid") and st.st_uid != os.getuid():
        raise CacheError(f"the {what} {path} is owned by uid {st.st_uid}, not by you "
                         f"(uid {os.getuid()}): adaug does not load code from it; remove it "
                         "or set ADAUG_CACHE to a folder of your own")
    if st.st_mode & 0o022:
        raise CacheError(f"the {what} {path} is writable by group or others (mode "
                         f"{stat.S_IMODE(st.st_mode):o}): adaug does not load code from it; "
                         f"run chmod 700 {path}, or set ADAUG_CACHE to a folder of your own")


def secure_folder(folder: Path, *, root: bool = False, what: str = "compile cache") -> Path:
    """Create ``folder`` (``0700``, whatever the umask) or check an existing one.

    Parameters
    ----------
    folder : pathlib.Path
        The cache folder.
    root : bool, default False
        Also create or check its parent (the cache root of :func:`cache_dir`).
    what : str, default "compile cache"
        What the folder is, in the messages (``"results cache"``: :mod:`adaug.results_cache`).

    Returns
    -------
    pathlib.Path
        ``folder``.

    Raises
    ------
    CacheError
        A folder (or with ``root`` its parent) that is not a folder, is owned by another
        user, or is writable by group or others; or that cannot be created.
    """
    for path in ([folder.parent] if root else []) + [folder]:
        if not path.exists():
            try:
                path.parent.mkdir(parents=True, exist_ok=True)
                os.mkdir(path, 0o700)
            except FileExistsError:  # another process made it meanwhile: checked below
                pass
            except OSError as exc:
                raise CacheError(f"cannot create the {what} {path}: {exc.strerror}; "
                                 "set ADAUG_CACHE to a writable folder") from exc
            else:
                os.chmod(path, 0o700)  # the umask may have removed more, never less
        _check_folder(path, what)
    return folder


def remove_stale(folder: Path) -> None:
    now = time.time()
    for tmp in folder.glob(".*.tmp"):
        try:
            if now - tmp.stat().st_mtime > STALE_TMP_AGE:
                tmp.unlink()
        except OSError:  # removed by another process meanwhile
            pass


def atomic_write(path: Path, text: str) -> None:
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w") as fh:
            fh.write(text)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise

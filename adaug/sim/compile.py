"""Generate C for a CasADi function, compile it to a shared library, load it; cached on disk.

The cache key is a hash of the generated C source, the compiler's path, the flags, the
CasADi version and adaug's, so a function that generates the same C is compiled once per
machine and then only loaded (no compiler call). The compiler's *version* is not part of the
key (asking for it would call the compiler on every run); clear the cache after upgrading the
compiler.

Nothing in the cache is loaded on trust (a shared library runs code as soon as it is loaded):

- the cache folders are created ``0700`` whatever the umask, and a folder owned by another
  user, or writable by group or others, is refused (:class:`CacheError`, with the fix);
- each library carries its key, compiled into it as a string (the *seal*), and a checksum file
  ``<stem>.so.sha256`` beside it holds the key and the library's SHA-256;
- before a library is returned for loading it must be a regular file owned by the current
  user, not writable by group or others, match its checksum and carry its own key's seal.
  A library that fails is rebuilt once, with a :class:`CacheWarning` naming it and the
  reason; if the rebuilt one fails too, :class:`CacheError` is raised. A library larger than
  :data:`MAX_LIBRARY_BYTES` (a sparse or runaway file) is rebuilt without being read, and a
  folder or link where a library, its checksum or its source belongs is removed first.

Files are flushed (``fsync``) before they are renamed into place, so a crash leaves either the
old state or the new one; a stale temporary file of a killed compile is removed after an hour.

Without a C compiler, or with ``ADAUG_NO_COMPILE=1``, the plain function (CasADi's virtual
machine, same results, slower) is returned with a warning. So it is, with one warning line
naming the problem and its fix, when the compiler fails (its output is not shown; the source
is kept), when the cache's disk is full, or when the cache cannot be written (read-only): the
entry is built again by the next process that needs it. Within a process a compiler that
failed, or a cache that could not be written, is not tried again.
"""

from __future__ import annotations

import functools
import hashlib
import logging
import os
import shutil
import subprocess
import tempfile
import time
import warnings
from collections.abc import Sequence
from pathlib import Path

import casadi

from adaug import __version__
from adaug.cache_files import (  # noqa: F401  (the cache's files, shared with the results cache)
    MAX_LIBRARY_BYTES,
    SEAL_PREFIX,
    STALE_TMP_AGE,
    cache_dir,
    rejection,
    secure_folder,
)
from adaug.cache_files import atomic_write as _atomic_write
from adaug.cache_files import clear_path as _clear
from adaug.cache_files import fsync_dir as _fsync_dir
from adaug.cache_files import fsync_file as _fsync
from adaug.cache_files import remove_stale as _remove_stale
from adaug.cache_files import sha256_file as _sha256
from adaug.errors import CacheError, CacheWarning, CompilationError  # noqa: F401  (adaug.sim re-exports it)

log = logging.getLogger(__name__)

#: why compiling failed in this process, by compiler or cache folder: not tried again
_FAILED: dict[str, str] = {}

DEFAULT_FLAGS: tuple[str, ...] = ("-O3", "-fno-semantic-interposition")
"""Optimisation flags; ``-shared -fPIC`` are always added. ``-fno-semantic-interposition``
lets the compiler call (and inline) a function of the library from inside the library instead
of through the PLT: the driver loop of :mod:`adaug.sim.native` around the step runs in 494
instead of 580 ns per sample (torsional tracking loop, 2026-12-12). No ``-march=native`` (FMA
contraction) and no ``-ffast-math`` (reassociation): the compiled function must agree with the
virtual machine bit for bit (``tests/test_sim_loop.py``)."""

_REQUIRED_FLAGS: tuple[str, ...] = ("-shared", "-fPIC")

#: flags the native loop adds on a CPU with AVX2 (:func:`native_flags`): VEX-encoded scalar
#: code, no contraction into fused multiply-adds (``-mavx2`` enables none, stated anyway), no
#: errno and no trapping assumed (neither changes a value): the torsional tracking loop runs
#: in 629-633 instead of 679-682 ns per sample, with the same bits (2026-12-16)
AVX2_FLAGS: tuple[str, ...] = ("-mavx2", "-ffp-contract=off", "-fno-math-errno",
                               "-fno-trapping-math")


@functools.cache
def cpu_flags() -> frozenset[str]:
    """The instruction-set flags this CPU reports (``/proc/cpuinfo``; empty elsewhere).

    Returns
    -------
    frozenset of str
        E.g. ``{"avx2", "avx512f", "fma", ...}``.
    """
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("flags"):
                    return frozenset(line.split(":", 1)[1].split())
    except OSError:
        pass
    return frozenset()


def native_flags() -> tuple[str, ...]:
    """The flags of the native loop on this machine: :data:`DEFAULT_FLAGS`, plus
    :data:`AVX2_FLAGS` when the CPU has AVX2 (the flags are part of the cache key, so a
    machine without AVX2 never loads such a library).

    Returns
    -------
    tuple of str
        Compiler flags (``-shared -fPIC`` are added by :func:`compile_source`).
    """
    return (*DEFAULT_FLAGS, *AVX2_FLAGS) if "avx2" in cpu_flags() else DEFAULT_FLAGS


def find_compiler(compiler: str | None = None) -> str | None:
    """Absolute path of the C compiler (``compiler``, else ``$CC``, else gcc, else cc) or None.

    Parameters
    ----------
    compiler : str, optional
        A compiler command or path to look for alone (on ``PATH``); default: ``$CC``, then
        ``gcc``, then ``cc``, the first found.

    Returns
    -------
    str or None
        The compiler's absolute path, symbolic links resolved; None when none is found.
    """
    candidates = [compiler] if compiler else [os.environ.get("CC"), "gcc", "cc"]
    for c in candidates:
        if c:
            path = shutil.which(c)
            if path:
                return os.path.realpath(path)
    return None


def generate_c(f: casadi.Function) -> str:
    """The C source CasADi generates for ``f`` (no header, no main).

    Parameters
    ----------
    f : casadi.Function
        Any function CasADi can generate C for.

    Returns
    -------
    str
        The source of ``f`` and of its dependencies, as ``casadi.CodeGenerator.dump`` gives
        it (CasADi's default ``casadi_real``, ``double``).
    """
    cg = casadi.CodeGenerator(f"{f.name()}.c", {"with_header": False})
    cg.add(f)
    return cg.dump()


def _run_compiler(cmd: list[str]) -> subprocess.CompletedProcess:
    return subprocess.run(cmd, capture_output=True, text=True, check=False)


def compile_function(f: casadi.Function, *, cache: str | os.PathLike | None = None,
                     flags: Sequence[str] = DEFAULT_FLAGS,
                     compiler: str | None = None) -> casadi.Function:
    """``f`` compiled to native code and loaded with ``casadi.external`` (disk-cached).

    Parameters
    ----------
    f : casadi.Function
        Any function CasADi can generate C for (SX, MX, map/mapaccum of them).
    cache : path, optional
        Cache directory (default :func:`cache_dir`). Holds ``<name>_<hash>.c`` and ``.so``.
    flags : sequence of str, default :data:`DEFAULT_FLAGS`
        Compiler flags; ``-shared -fPIC`` are added.
    compiler : str, optional
        Compiler command (default ``$CC``, then ``gcc``, then ``cc``).

    Returns
    -------
    casadi.Function
        The loaded external function, same name and signature as ``f``; or ``f`` itself, with a
        one-line warning, when no compiler is found, ``ADAUG_NO_COMPILE=1``, the compiler
        fails, or the cache is full or cannot be written (:func:`compile_source`).

    Raises
    ------
    CompilationError
        The compiler given as ``compiler`` failed (the environment's falls back, above).
    CacheError
        The cache is not safe to load code from (owner, permissions).
    """
    lib = compile_source(f.name(), generate_c(f), cache=cache, flags=flags, compiler=compiler,
                         stacklevel=3)
    return f if lib is None else casadi.external(f.name(), str(lib))


def compile_source(name: str, source: str, *, cache: str | os.PathLike | None = None,
                   flags: Sequence[str] = DEFAULT_FLAGS, compiler: str | None = None,
                   libraries: Sequence[str] = (), stacklevel: int = 2) -> Path | None:
    """C ``source`` compiled to the shared library ``<cache>/<name>_<hash>.so`` (disk-cached).

    ``libraries`` (``-lmvec``, ...) are linked after the source, before ``-lm``; like the
    flags they are part of the cache key.

    Returns
    -------
    Path or None
        The library; None, with a one-line warning, when no compiler is found,
        ``ADAUG_NO_COMPILE=1``, the compiler fails, or the cache is full or cannot be
        written (the caller then runs without native code).

    Raises
    ------
    CompilationError
        The compiler given as ``compiler`` failed (the environment's, ``$CC`` or gcc or cc,
        falls back to the virtual machine instead).
    CacheError
        The cache is not safe to load code from (owner, permissions), or a library just
        built fails its own check.
    """
    if os.environ.get("ADAUG_NO_COMPILE", "") not in ("", "0"):
        warnings.warn(f"ADAUG_NO_COMPILE is set: {name} runs in the CasADi virtual machine "
                      "(not compiled; same results, slower)", stacklevel=stacklevel)
        return None
    cc = find_compiler(compiler)
    if cc is None:
        warnings.warn(f"no C compiler found (tried {compiler or '$CC, gcc, cc'}): {name} "
                      "runs in the CasADi virtual machine (same results, slower); install gcc "
                      "or set CC to compile it", stacklevel=stacklevel)
        return None
    root = Path(cache) if cache is not None else cache_dir()
    if cc in _FAILED or str(root) in _FAILED:  # warned once already
        return None
    try:
        return _cached_library(name, source, cc, flags, libraries, cache, root, stacklevel + 1,
                               explicit=compiler is not None)
    except _Fallback as exc:
        _FAILED[exc.where] = str(exc)
        warnings.warn(f"{exc}; adaug runs in the CasADi virtual machine meanwhile (same "
                      "results, slower)", stacklevel=stacklevel)
        return None


class _Fallback(Exception):
    """A library cannot be built here now (compiler failed, cache full or read-only): the
    caller runs in the virtual machine. ``where`` is what failed (the compiler or the
    cache folder)."""

    def __init__(self, message: str, where: str):
        super().__init__(message)
        self.where = where


def _write_problem(exc: OSError, folder: Path) -> _Fallback:
    """The fallback of an OSError writing into the cache ``folder``."""
    import errno  # (only when a write into the cache failed)

    if exc.errno in (errno.ENOSPC, errno.EDQUOT):
        return _Fallback(f"the disk of the compile cache {folder} is full ({exc.strerror}); "
                         "free some space or set ADAUG_CACHE to a folder on another disk",
                         str(folder))
    if exc.errno in (errno.EACCES, errno.EPERM, errno.EROFS):
        return _Fallback(f"the compile cache {folder} cannot be written ({exc.strerror}); "
                         f"make it writable (chmod u+w {folder}) or set ADAUG_CACHE to a "
                         "writable folder", str(folder))
    return _Fallback(f"cannot write into the compile cache {folder} ({exc.strerror or exc}); "
                     "check it or set ADAUG_CACHE to another folder", str(folder))


def _cached_library(name, source, cc, flags, libraries, cache, root, stacklevel, *,
                    explicit: bool) -> Path:
    """The library of ``source`` from the cache, built when missing or rejected (a compiler
    the caller named, ``explicit``, that fails is a :class:`CompilationError`)."""
    all_flags = [*flags, *_REQUIRED_FLAGS]
    h = hashlib.sha256()
    for part in (source, cc, "\0".join([*all_flags, *libraries]), casadi.__version__,
                 __version__):
        h.update(part.encode())
        h.update(b"\0")
    key = h.hexdigest()[:24]
    try:
        folder = secure_folder(root, root=cache is None)
    except CacheError as exc:
        if isinstance(exc.__cause__, OSError):  # it cannot be created: read-only, full
            raise _write_problem(exc.__cause__, root) from exc
        raise
    stem = f"{name}_{key}"
    lib = folder / f"{stem}.so"
    if lib.exists() or lib.is_symlink():
        why = rejection(lib, key)
        if why is None:
            log.debug("cache hit for %s: %s", name, lib)
            return lib
        warnings.warn(f"adaug: the cached library {lib} is not loaded ({why}); rebuilding it",
                      CacheWarning, stacklevel=stacklevel)
    _remove_stale(folder)
    try:
        _build(name, _sealed(source, key), cc, all_flags, list(libraries), folder, stem, key,
               explicit=explicit)
    except OSError as exc:
        raise _write_problem(exc, folder) from exc
    why = rejection(lib, key)
    if why is not None:
        raise CacheError(f"the library just built, {lib}, fails its own check ({why}); "
                         "another process may be writing the cache: set ADAUG_CACHE to a "
                         "folder of your own")
    return lib


def _sealed(source: str, key: str) -> str:
    # an exported constant: the compiler keeps it, so the key can be read from the bytes
    # without loading the library
    return (f"{source}\n/* adaug: the cache key of this library */\n"
            f"const char adaug_cache_seal_{key}[] = \"{SEAL_PREFIX}{key}\";\n")


def _build(name: str, source: str, cc: str, all_flags: list[str], libraries: list[str],
           folder: Path, stem: str, key: str, *, explicit: bool = False) -> None:
    c_file = folder / f"{stem}.c"
    for p in (c_file, folder / f"{stem}.so", folder / f"{stem}.so.sha256"):
        _clear(p)
    _atomic_write(c_file, source)
    fd, tmp = tempfile.mkstemp(dir=folder, prefix=f".{stem}.", suffix=".so.tmp")
    os.close(fd)
    cmd = [cc, *all_flags, "-o", tmp, str(c_file), *libraries, "-lm"]
    t0 = time.perf_counter()
    try:
        proc = _run_compiler(cmd)
        if proc.returncode != 0:
            out = (proc.stderr or proc.stdout or "").strip()
            if "No space left on device" in out or "Disk quota exceeded" in out:
                raise _Fallback(f"the disk of the compile cache {folder} is full (the "
                                f"compiler's output: No space left on device); free some space "
                                "or set ADAUG_CACHE to a folder on another disk", str(folder))
            last = out.splitlines()[-1].strip() if out else "no output"
            if explicit:
                raise CompilationError(
                    f"compiling {name} failed ({cc}, exit code {proc.returncode}: "
                    f"{last[:160]}); the generated source is kept in {c_file}; set "
                    "ADAUG_NO_COMPILE=1 to run in the CasADi virtual machine meanwhile")
            raise _Fallback(f"the C compiler {cc} failed on {name} (exit code "
                            f"{proc.returncode}; it said: {last[:160]}); the source is kept in "
                            f"{c_file}: fix the compiler or set CC to another one "
                            "(ADAUG_NO_COMPILE=1 skips compiling)", cc)
        os.chmod(tmp, 0o700)
        digest = _sha256(Path(tmp))
        _fsync(Path(tmp))
        lib = folder / f"{stem}.so"
        os.replace(tmp, lib)
        _atomic_write(folder / f"{stem}.so.sha256", f"{key} {digest}\n")
        _fsync_dir(folder)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    log.info("compiled %s in %.2f s -> %s", name, time.perf_counter() - t0, folder / stem)



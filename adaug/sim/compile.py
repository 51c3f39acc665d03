"""Generate C for a CasADi function, compile it to a shared library, load it; cached on disk.

The cache key is a hash of the generated C source, the compiler's path, the flags and the
CasADi version, so a function that generates the same C is compiled once per machine and then
only loaded (no compiler call). The compiler's *version* is not part of the key (asking for it
would call the compiler on every run); clear the cache after upgrading the compiler.

Without a C compiler, or with ``ADAUG_NO_COMPILE=1``, the plain function (CasADi's virtual
machine, same results, slower) is returned with a warning.
"""

from __future__ import annotations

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

from adaug.errors import CompilationError

log = logging.getLogger(__name__)

DEFAULT_FLAGS: tuple[str, ...] = ("-O3", "-fno-semantic-interposition")
"""Optimisation flags; ``-shared -fPIC`` are always added. ``-fno-semantic-interposition``
lets the compiler call (and inline) a function of the library from inside the library instead
of through the PLT: the driver loop of :mod:`adaug.sim.native` around the step runs in 494
instead of 580 ns per sample (torsional tracking loop, 2026-12-12). No ``-march=native`` (FMA
contraction) and no ``-ffast-math`` (reassociation): the compiled function must agree with the
virtual machine bit for bit (``tests/test_sim_loop.py``)."""

_REQUIRED_FLAGS: tuple[str, ...] = ("-shared", "-fPIC")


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
        warning, when no compiler is found or ``ADAUG_NO_COMPILE=1``.

    Raises
    ------
    CompilationError
        The compiler was found but failed; the message carries its output.
    """
    lib = compile_source(f.name(), generate_c(f), cache=cache, flags=flags, compiler=compiler,
                         stacklevel=3)
    return f if lib is None else casadi.external(f.name(), str(lib))


def compile_source(name: str, source: str, *, cache: str | os.PathLike | None = None,
                   flags: Sequence[str] = DEFAULT_FLAGS, compiler: str | None = None,
                   stacklevel: int = 2) -> Path | None:
    """C ``source`` compiled to the shared library ``<cache>/<name>_<hash>.so`` (disk-cached).

    Returns
    -------
    Path or None
        The library; None, with a warning, when no compiler is found or
        ``ADAUG_NO_COMPILE=1`` (the caller then runs without native code).

    Raises
    ------
    CompilationError
        The compiler was found but failed; the message carries its output.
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
    all_flags = [*flags, *_REQUIRED_FLAGS]
    h = hashlib.sha256()
    for part in (source, cc, "\0".join(all_flags), casadi.__version__):
        h.update(part.encode())
        h.update(b"\0")
    key = h.hexdigest()[:24]
    folder = Path(cache) if cache is not None else cache_dir()
    stem = f"{name}_{key}"
    lib = folder / f"{stem}.so"
    if lib.exists():
        log.debug("cache hit for %s: %s", name, lib)
        return lib
    folder.mkdir(parents=True, exist_ok=True)
    c_file = folder / f"{stem}.c"
    _atomic_write(c_file, source)
    fd, tmp = tempfile.mkstemp(dir=folder, prefix=f".{stem}.", suffix=".so.tmp")
    os.close(fd)
    cmd = [cc, *all_flags, "-o", tmp, str(c_file), "-lm"]
    t0 = time.perf_counter()
    proc = _run_compiler(cmd)
    if proc.returncode != 0:
        Path(tmp).unlink(missing_ok=True)
        raise CompilationError(
            f"compiling {name} failed ({' '.join(cmd)}), exit code {proc.returncode}:\n"
            f"{proc.stderr.strip()}\nThe generated source is kept in {c_file}; set "
            "ADAUG_NO_COMPILE=1 to run in the CasADi virtual machine meanwhile"
        )
    os.replace(tmp, lib)
    log.info("compiled %s in %.2f s -> %s", name, time.perf_counter() - t0, lib)
    return lib


def _atomic_write(path: Path, text: str) -> None:
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w") as fh:
            fh.write(text)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise

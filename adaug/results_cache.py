"""What ``adaug derive``, ``adaug design`` and ``adaug verify`` print, cached on disk.

Each verb's result (its JSON data, its text and its exit status) is stored under a content
hash of what it depends on, so that the same command on an unchanged plant answers from the
cache instead of deriving, designing and simulating again:

- the verb and the CASE argument as given, and the verb's options (``--variant``);
- a built-in case: its name; a plant file ``path/to/file.py:NAME``: its resolved path,
  ``NAME``, its bytes and those of the modules it imports from its own folder (found in its
  ``import`` statements, recursively; of a package there, every Python source and extension
  module);
- adaug's version, the bytes of adaug's own files, the Python version and the versions of
  the libraries the results come from (NumPy, SciPy, SymPy, CasADi, cvxpy, Clarabel,
  python-control, python-flint).

Not in the key: data files a plant file reads (a CSV of measurements), modules it imports
by computed names (``importlib.import_module(name)``) and environment variables it reads;
after changing one of those, run the verb with ``--no-cache`` (it neither reads nor writes
the cache), set ``ADAUG_RESULTS_CACHE=0``, or remove the folder ``<root>/results``.

The entries live in ``<root>/results`` beside the compile cache's ``<root>/sim``
(:func:`adaug.sim.cache_dir`, ``$ADAUG_CACHE``) and have its guarantees, through its
primitives (:mod:`adaug.sim.compile`): the folders are ``0700`` and refused when another user
owns them or group or others may write them; each entry ``<verb>_<key>.json`` carries its key
(the seal) and a checksum file ``<verb>_<key>.json.sha256`` beside it holds the key and the
entry's SHA-256; an entry is used only when it is a regular file of the current user, not
writable by group or others, matching its checksum and sealed with its own key. An entry
that fails is computed again and replaced, with one warning line (a
:class:`~adaug.errors.CacheWarning`) naming it and the reason. Files are written to a
temporary name, flushed and renamed into place. A cache that cannot be written (read-only,
full) costs one warning line; the result is then computed and printed as without a cache.

A computation that warned (or whose data cannot be written as JSON) is not stored, so that
its warnings are shown every time; what a plant file prints while it runs is stored with the
result and printed again from the cache.

This module imports no heavy library (NumPy, SymPy, CasADi, ...) itself: a hit costs a few
file reads and hashes (``python -m benchmarks.designer`` measures the verbs cold and warm).
"""

from __future__ import annotations

import ast
import contextlib
import functools
import hashlib
import json
import os
import sys
import warnings
from collections.abc import Callable, Mapping
from pathlib import Path

from adaug.cache_files import (
    SEAL_PREFIX,
    atomic_write,
    cache_dir,
    clear_path,
    fsync_dir,
    rejection,
    remove_stale,
    secure_folder,
)
from adaug.errors import CacheError, CacheWarning

#: the verbs whose results are cached
CACHED_VERBS = ("derive", "design", "verify")

#: the format of an entry; a new one misses every old entry
FORMAT = "adaug-results-1"

#: the distributions (importlib.metadata names) whose versions are part of every key
DEPENDENCIES = ("numpy", "scipy", "sympy", "casadi", "cvxpy", "clarabel", "control",
                "python-flint")

#: the argparse fields that are not options of the result (how it is printed, or the verb)
_NOT_OPTIONS = frozenset({"json", "no_cache", "debug", "handler", "verb", "case",
                          "exit_status"})

#: why the cache could not be written in this process (it is not tried again)
_FAILED: dict[str, str] = {}


def enabled() -> bool:
    """Whether the results cache is used: not when ``ADAUG_RESULTS_CACHE`` is ``0``,
    ``off``, ``no`` or ``false`` (the tests set it; ``--no-cache`` does it for one command)."""
    return os.environ.get("ADAUG_RESULTS_CACHE", "").strip().lower() not in (
        "0", "off", "no", "false")


def results_dir() -> Path:
    """The results cache: ``<root>/results``, beside :func:`adaug.sim.cache_dir`'s
    ``<root>/sim`` (``$ADAUG_CACHE`` or ``~/.cache/adaug``); not created here.

    Returns
    -------
    pathlib.Path
    """
    return cache_dir().parent / "results"


@functools.cache
def _adaug_files_digest() -> str:
    """SHA-256 of adaug's own files (names and bytes, ``__pycache__`` left out)."""
    pkg = Path(__file__).resolve().parent
    h = hashlib.sha256()
    for folder, dirs, files in os.walk(pkg):
        dirs[:] = sorted(d for d in dirs if d != "__pycache__")
        for name in sorted(files):
            if name.endswith((".pyc", ".pyo")):
                continue
            path = Path(folder, name)
            h.update(str(path.relative_to(pkg)).encode())
            h.update(b"\0")
            try:
                h.update(path.read_bytes())
            except OSError:
                h.update(b"<unreadable>")
            h.update(b"\0")
    return h.hexdigest()


@functools.cache
def _dependency_versions() -> tuple[tuple[str, str], ...]:
    from importlib import metadata  # (only when a key is computed)

    out = []
    for name in DEPENDENCIES:
        try:
            out.append((name, metadata.version(name)))
        except metadata.PackageNotFoundError:
            out.append((name, "absent"))
    return tuple(out)


def environment() -> dict[str, object]:
    """What every key depends on besides the command: adaug's version (read when called),
    the digest of adaug's files, the Python version and the libraries' versions.

    Returns
    -------
    dict
    """
    import adaug  # (read when called: the version is part of every key)

    return {"adaug": adaug.__version__, "adaug_files": _adaug_files_digest(),
            "python": sys.version, "dependencies": dict(_dependency_versions())}


def _local_files(folder: Path, dotted: str) -> list[Path]:
    """The files of ``folder`` that ``import <dotted>`` loads from there: ``<top>.py``, an
    extension module ``<top>.*.so``, or the whole package ``<top>/`` (its Python sources and
    extension modules, ``__pycache__`` left out; not its data files, which may be large)."""
    top = dotted.split(".")[0]
    out = []
    single = folder / f"{top}.py"
    if single.is_file():
        out.append(single)
    out += sorted(p for p in folder.glob(f"{top}.*.so") if p.is_file())
    pkg = folder / top
    if pkg.is_dir():
        out += sorted(p for p in pkg.rglob("*") if p.is_file() and "__pycache__" not in p.parts
                      and p.suffix in (".py", ".so", ".pyd"))
    return out


def plant_sources(path: os.PathLike | str) -> list[tuple[str, bytes]]:
    """A plant file and the files it imports from its own folder, recursively.

    Parameters
    ----------
    path : path
        The plant file (``file.py`` of ``file.py:NAME``).

    Returns
    -------
    list of (str, bytes)
        Each file's path relative to the plant file's folder and its bytes, sorted by path.

    Raises
    ------
    OSError
        The plant file cannot be read.
    """
    path = Path(path).resolve()
    folder = path.parent
    seen: dict[Path, bytes] = {}
    todo = [path]
    while todo:
        p = todo.pop()
        if p in seen:
            continue
        seen[p] = data = p.read_bytes()
        if p.suffix != ".py":
            continue
        try:
            tree = ast.parse(data)
        except (SyntaxError, ValueError):  # loading it reports the error; nothing is stored
            continue
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                names = [node.module]
            else:
                continue
            for name in names:
                todo += [f for f in _local_files(folder, name) if f not in seen]
    return sorted((str(p.relative_to(folder)), data) for p, data in seen.items())


def verb_key(verb: str, case: str, options: Mapping[str, object] | None = None) -> str:
    """The cache key of ``adaug <verb> <case>`` with ``options`` (module docstring).

    Parameters
    ----------
    verb : str
        One of :data:`CACHED_VERBS`.
    case : str
        A built-in case's name, or ``path/to/file.py:NAME``.
    options : mapping, optional
        The verb's options that change its result (JSON-serialisable values).

    Returns
    -------
    str
        32 hexadecimal digits.

    Raises
    ------
    OSError
        A plant file (or a module it imports) cannot be read.
    """
    from adaug.plant_file import is_plant_file  # (NumPy: loaded by the verb anyway)

    h = hashlib.sha256()

    def part(data: bytes | str) -> None:
        b = data.encode() if isinstance(data, str) else data
        h.update(len(b).to_bytes(8, "little"))
        h.update(b)

    part(FORMAT)
    part(verb)
    part(case)
    part(json.dumps({str(k): v if v is None or isinstance(v, bool | int | float | str)
                     else repr(v) for k, v in (options or {}).items()}, sort_keys=True))
    part(json.dumps(environment(), sort_keys=True))
    if is_plant_file(case):
        text, _, name = case.rpartition(":")
        path = Path(text).expanduser().resolve()
        part(str(path))
        part(name)
        for rel, data in plant_sources(path):
            part(rel)
            part(data)
    return h.hexdigest()[:32]


def _paths(verb: str, key: str) -> tuple[Path, Path]:
    entry = results_dir() / f"{verb}_{key}.json"
    return entry, entry.with_name(entry.name + ".sha256")


def _folder() -> Path | None:
    """The results folder, created or checked; None (warned once) when it cannot be
    created. Raises :class:`CacheError` for a folder not safe to read from."""
    folder = results_dir()
    if str(folder) in _FAILED:
        return None
    try:
        return secure_folder(folder, root=True, what="results cache")
    except CacheError as exc:
        if isinstance(exc.__cause__, OSError):  # cannot be created: read-only, full
            _cannot_write(folder, exc.__cause__)
            return None
        raise


def _cannot_write(folder: Path, exc: OSError) -> None:
    import errno  # (only when the cache cannot be written)

    if str(folder) in _FAILED:
        return
    why = ("its disk is full" if exc.errno in (errno.ENOSPC, errno.EDQUOT) else
           f"it cannot be written ({exc.strerror or exc})")
    _FAILED[str(folder)] = why
    warnings.warn(f"the results cache {folder} is not used: {why}; results are computed "
                  "as without a cache (free some space, make it writable, or set "
                  "ADAUG_CACHE to another folder)", CacheWarning, stacklevel=3)


def load(verb: str, key: str) -> dict | None:
    """The entry of ``key``, checked (module docstring), or None.

    Parameters
    ----------
    verb : str
    key : str
        :func:`verb_key`.

    Returns
    -------
    dict or None
        ``{"data", "text", "exit_status", "stdout"}``; None when there is no entry, or (with
        a :class:`CacheWarning` line) when it fails a check and is to be computed again.

    Raises
    ------
    CacheError
        The cache folder is not safe to read from (owner, permissions).
    """
    folder = _folder()
    if folder is None:
        return None
    entry, _ = _paths(verb, key)
    if not (entry.exists() or entry.is_symlink()):
        return None
    why = rejection(entry, key)
    payload = None
    if why is None:
        try:
            payload = json.loads(entry.read_bytes())
            if not (isinstance(payload, dict) and payload.get("key") == key
                    and payload.get("verb") == verb
                    and {"data", "text", "exit_status", "stdout"} <= set(payload)
                    and isinstance(payload["text"], str)
                    and isinstance(payload["stdout"], str)):
                why = "not an entry of this command (its fields or key differ)"
        except (OSError, ValueError, UnicodeDecodeError) as exc:
            why = f"not readable as JSON ({type(exc).__name__})"
    if why is not None:
        warnings.warn(f"adaug: the cached result {entry} is not used ({why}); computing it "
                      "again", CacheWarning, stacklevel=3)
        return None
    return payload


def store(verb: str, key: str, data, text: str, exit_status: int | None,
          stdout: str = "") -> Path | None:
    """Write the entry of ``key`` (atomically, with its checksum file).

    Parameters
    ----------
    verb : str
    key : str
        :func:`verb_key`.
    data
        The verb's JSON-ready data (as :func:`adaug.io.to_jsonable` returns it).
    text : str
        Its text.
    exit_status : int or None
        The status the verb set (``args.exit_status``), None when it set none.
    stdout : str, default ""
        What the computation printed (a plant file's own output), printed again on a hit.

    Returns
    -------
    pathlib.Path or None
        The entry; None (with one warning line per process) when the cache cannot be
        written.
    """
    folder = _folder()
    if folder is None:
        return None
    entry, side = _paths(verb, key)
    body = json.dumps({"seal": f"{SEAL_PREFIX}{key}", "format": FORMAT, "key": key,
                       "verb": verb, "exit_status": exit_status, "stdout": stdout,
                       "text": text, "data": data}, allow_nan=False)  # ASCII: \\u escapes
    digest = hashlib.sha256(body.encode("ascii")).hexdigest()
    try:
        remove_stale(folder)
        for p in (entry, side):
            clear_path(p)
        atomic_write(entry, body)
        atomic_write(side, f"{key} {digest}\n")
        fsync_dir(folder)
    except OSError as exc:
        _cannot_write(folder, exc)
        return None
    return entry


class _Watch:
    """While a verb computes: whether it warned, and what it printed (a tee of
    ``sys.stdout``, which passes everything on)."""

    def __init__(self):
        self.warned = False
        self.printed: list[str] = []
        self._out = sys.stdout

    def write(self, s: str) -> int:
        self.printed.append(s)
        return self._out.write(s)

    def __getattr__(self, name: str):
        return getattr(self._out, name)

    @contextlib.contextmanager
    def watching(self):
        saved_show, self._out = warnings.showwarning, sys.stdout

        def show(*args, **kwargs):
            self.warned = True
            return saved_show(*args, **kwargs)

        warnings.showwarning = show
        sys.stdout = self
        try:
            yield self
        finally:
            sys.stdout = self._out
            warnings.showwarning = saved_show


def _options(args) -> dict:
    return {k: v for k, v in sorted(vars(args).items()) if k not in _NOT_OPTIONS}


def forget(args) -> bool:
    """Remove the entry of a command (its parsed arguments), so that it computes next time.

    Parameters
    ----------
    args : argparse.Namespace
        As :func:`adaug.cli.build_parser` parses ``VERB CASE [options]``.

    Returns
    -------
    bool
        Whether there was an entry.
    """
    entry, side = _paths(args.verb, verb_key(args.verb, args.case, _options(args)))
    found = entry.exists()
    for p in (entry, side):
        p.unlink(missing_ok=True)
    return found


def cached_verb(args, compute: Callable[[object], tuple[object, str]]
                ) -> tuple[object, str]:
    """``compute(args)`` of a CLI verb, answered from the cache when it holds the result.

    Parameters
    ----------
    args : argparse.Namespace
        The verb's arguments (``verb``, ``case``, ``no_cache``, its options).
    compute : callable
        The verb's handler, ``args -> (data, text)``; it may set ``args.exit_status``.

    Returns
    -------
    tuple of (object, str)
        The data and the text, from the cache or from ``compute`` (then stored unless it
        warned or its data is not JSON); ``args.exit_status`` as ``compute`` set it.
    """
    if getattr(args, "no_cache", False) or not enabled():
        return compute(args)
    try:
        key = verb_key(args.verb, args.case, _options(args))
    except OSError:  # a plant file that cannot be read: loading it says so, in one line
        return compute(args)
    hit = load(args.verb, key)
    if hit is not None:
        if hit["stdout"]:
            sys.stdout.write(hit["stdout"])
        if hit["exit_status"] is not None:
            args.exit_status = hit["exit_status"]
        return hit["data"], hit["text"]
    watch = _Watch()
    with watch.watching():
        data, text = compute(args)
    if watch.warned:
        return data, text
    from adaug.io import to_jsonable  # (NumPy: only after a computation)

    try:
        jsonable = to_jsonable(data)
        json.dumps(jsonable, allow_nan=False)
    except (TypeError, ValueError):
        return data, text
    store(args.verb, key, jsonable, text, getattr(args, "exit_status", None),
          "".join(watch.printed))
    return data, text

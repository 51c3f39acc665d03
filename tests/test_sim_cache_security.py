"""The compile cache loads nothing on trust: folders 0700, libraries checked before loading.

Each probe plants what an accident or another user could leave in the cache (a truncated or
garbage library, another build's library under this one's name, a forged checksum file,
group- or world-writable files and folders, a foreign owner) and checks that the library is
rebuilt with a warning or the cache refused with the fix, never loaded.
"""

import os
import shutil
import stat
import time

import casadi
import numpy as np
import pytest

import adaug.sim.compile as comp
from adaug.errors import CacheError, CacheWarning
from adaug.sim import compile_function

pytestmark = pytest.mark.skipif(comp.find_compiler() is None, reason="no C compiler")


@pytest.fixture
def calls(compiler_calls):
    return compiler_calls


@pytest.fixture
def root(tmp_path, monkeypatch):
    monkeypatch.setenv("ADAUG_CACHE", str(tmp_path / "cache"))
    monkeypatch.delenv("ADAUG_NO_COMPILE", raising=False)
    return tmp_path / "cache"


def _fn(k: float = 2.0, name: str = "tiny"):
    x = casadi.SX.sym("x")
    return casadi.Function(name, [x], [casadi.sin(x) * k])


def _lib(root, name="tiny"):
    (lib,) = (root / "sim").glob(f"{name}_*.so")
    return lib


def _replace(path, data: bytes) -> None:
    """Write ``path`` as a new file: the old one may be mapped by this process (a library
    loaded earlier), and writing into a mapped library would crash the test itself."""
    path.unlink()
    path.write_bytes(data)


def _copy(src, dst) -> None:
    _replace(dst, src.read_bytes())


def _mode(p) -> int:
    return stat.S_IMODE(os.stat(p).st_mode)


def test_folders_and_files_are_private_whatever_the_umask(root, calls):
    old = os.umask(0)
    try:
        f = compile_function(_fn())
    finally:
        os.umask(old)
    assert float(f(0.5)) == pytest.approx(2 * np.sin(0.5), rel=1e-15)
    assert _mode(root) == _mode(root / "sim") == 0o700
    lib = _lib(root)
    assert _mode(lib) == 0o700
    for p in (root / "sim").iterdir():
        assert not _mode(p) & 0o077, f"{p.name} is {_mode(p):o}"
    key, digest = lib.with_name(lib.name + ".sha256").read_text().split()
    assert lib.stem.endswith(key) and len(digest) == 64
    assert f"{comp.SEAL_PREFIX}{key}".encode() in lib.read_bytes()


@pytest.mark.parametrize("damage, reason", [
    (lambda lib: _replace(lib, lib.read_bytes()[:4096]), "SHA-256 does not match"),
    (lambda lib: _replace(lib, os.urandom(20000)), "SHA-256 does not match"),
    (lambda lib: _replace(lib, b""), "SHA-256 does not match"),
    (lambda lib: lib.with_name(lib.name + ".sha256").unlink(), "no valid checksum file"),
    (lambda lib: os.chmod(lib, 0o766), "writable by group or others"),
])
def test_a_damaged_library_is_rebuilt_with_a_warning_not_loaded(root, calls, damage, reason):
    compile_function(_fn())
    lib = _lib(root)
    damage(lib)
    with pytest.warns(CacheWarning, match=reason):
        f = compile_function(_fn())
    assert len(calls) == 2
    assert float(f(0.5)) == pytest.approx(2 * np.sin(0.5), rel=1e-15)
    assert comp.rejection(lib, lib.stem.rsplit("_", 1)[1]) is None


@pytest.mark.slow  # compiles a library twice
def test_another_builds_library_under_this_name_is_not_loaded(root, calls):
    """The linear loop's library copied over the adaptive one's: with or without its
    checksum file, and with a checksum file forged for this name."""
    compile_function(_fn(2.0))
    a = _lib(root)                       # the library of 2 sin x
    compile_function(_fn(3.0))
    (b,) = set((root / "sim").glob("tiny_*.so")) - {a}
    key_a = a.stem.rsplit("_", 1)[1]
    side = {p: p.with_name(p.name + ".sha256") for p in (a, b)}
    cases = [
        (lambda: _copy(b, a), "SHA-256 does not match"),
        (lambda: (_copy(b, a), _copy(side[b], side[a])), "checksum file is of another build"),
        (lambda: (_copy(b, a), side[a].write_text(
            f"{key_a} {comp._sha256(b)}\n")), "does not carry the seal"),
    ]
    for plant_it, reason in cases:
        plant_it()
        assert reason in comp.rejection(a, key_a)
        with pytest.warns(CacheWarning, match=reason):
            f = compile_function(_fn(2.0))
        assert float(f(0.5)) == pytest.approx(2 * np.sin(0.5), rel=1e-15), reason
        assert comp.rejection(a, key_a) is None, reason      # the file is rebuilt


def test_a_symlink_in_place_of_a_library_is_not_followed(root, calls, tmp_path):
    compile_function(_fn())
    lib = _lib(root)
    elsewhere = tmp_path / "evil.so"
    shutil.copyfile(lib, elsewhere)
    lib.unlink()
    lib.symlink_to(elsewhere)
    with pytest.warns(CacheWarning, match="not a regular file"):
        compile_function(_fn())
    assert not lib.is_symlink()


@pytest.mark.parametrize("where", ["root", "sim"])
def test_a_group_or_world_writable_cache_folder_is_refused(root, calls, where):
    compile_function(_fn())
    folder = root if where == "root" else root / "sim"
    os.chmod(folder, 0o777)
    with pytest.raises(CacheError, match=rf"{folder} is writable by group or others \(mode "
                                         rf"777\).*chmod 700 {folder}"):
        compile_function(_fn())
    assert len(calls) == 1


def test_a_cache_path_that_is_a_file_is_refused(root):
    root.parent.mkdir(parents=True, exist_ok=True)
    root.write_text("not a folder")
    with pytest.raises(CacheError, match="is not a folder"):
        compile_function(_fn())


@pytest.mark.skipif(not hasattr(os, "getuid") or os.getuid() != 0,
                    reason="creating a file of another uid needs root")
def test_a_foreign_owner_is_refused_or_rebuilt(root, calls):
    compile_function(_fn())
    lib = _lib(root)
    os.chown(lib, 12345, 12345)
    with pytest.warns(CacheWarning, match="owned by uid 12345, not by you"):
        compile_function(_fn())
    assert os.stat(lib).st_uid == os.getuid()
    os.chown(root, 12345, 12345)
    with pytest.raises(CacheError, match=rf"{root} is owned by uid 12345, not by you"):
        compile_function(_fn())


def test_a_killed_compiles_temporary_file_is_removed_when_stale(root, calls):
    compile_function(_fn())
    sim = root / "sim"
    stale, fresh = sim / ".tiny_x.abc.so.tmp", sim / ".tiny_y.def.so.tmp"
    for p in (stale, fresh):
        p.write_bytes(b"half a library")
    old = time.time() - comp.STALE_TMP_AGE - 10
    os.utime(stale, (old, old))
    compile_function(_fn(5.0))
    assert not stale.exists() and fresh.exists()


def test_the_command_line_reports_an_unsafe_cache_in_one_line(root, capsys):
    from adaug.cli import main

    root.mkdir(mode=0o700)
    os.chmod(root, 0o777)
    example = os.path.join(os.path.dirname(__file__), "..", "examples",
                           "two_mass_drive.py") + ":setup"
    assert main(["run", example, "step", "--t-final", "0.01", "--mode", "linear", "--out",
                 str(root.parent / "out")]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert "writable by group or others" in err and "ADAUG_CACHE" in err


# ------------------------------------------------------------------ issue 27, R7 and R8
def test_a_sparse_giant_file_in_place_of_a_library_is_rebuilt_unread(root, calls):
    """R7: a 6 GB sparse file gave "out of memory" on every run; it is rebuilt at once."""
    compile_function(_fn())
    lib = _lib(root)
    lib.unlink()
    with open(lib, "wb") as fh:
        fh.truncate(6 * 10**9)  # sparse: no disk used
    os.chmod(lib, 0o700)
    with pytest.warns(CacheWarning, match=r"6 GB, larger than any library adaug builds"):
        f = compile_function(_fn())
    assert float(f(0.5)) == pytest.approx(2 * np.sin(0.5), rel=1e-15)
    assert lib.stat().st_size < comp.MAX_LIBRARY_BYTES and len(calls) == 2


def test_a_checksum_file_that_is_a_folder_is_replaced(root, calls):
    """R7: a folder in place of ``.so.sha256`` made every run fail (exit 2); it heals."""
    compile_function(_fn())
    side = _lib(root).with_name(_lib(root).name + ".sha256")
    side.unlink()
    (side / "inside").mkdir(parents=True)
    with pytest.warns(CacheWarning, match="no valid checksum file"):
        f = compile_function(_fn())
    assert float(f(0.5)) == pytest.approx(2 * np.sin(0.5), rel=1e-15)
    assert side.is_file() and comp.rejection(_lib(root), _lib(root).stem.rsplit("_", 1)[1]) \
        is None


@pytest.fixture
def fresh(monkeypatch):
    """A process that has not seen a compiler or cache fail yet."""
    monkeypatch.setattr(comp, "_FAILED", {})


def _one_warning(record) -> str:
    (w,) = [str(x.message) for x in record]
    assert "\n" not in w, w
    return w


def test_a_read_only_cache_says_so_and_runs_in_the_vm(root, calls, fresh, monkeypatch):
    """R7: a miss in a cache that cannot be written said "choose a path you may write
    (--out / -o)"; now one warning naming the cache, the VM's result, and the next run (the
    cache writable again) builds the entry."""
    import errno
    import tempfile

    compile_function(_fn())  # the folders exist
    real = tempfile.mkstemp

    def read_only(*a, **k):
        raise OSError(errno.EROFS, "Read-only file system")

    monkeypatch.setattr(comp.tempfile, "mkstemp", read_only)
    with pytest.warns(UserWarning) as record:
        f = compile_function(_fn(7.0))
    w = _one_warning(record)
    assert f"the compile cache {root / 'sim'} cannot be written (Read-only file system)" in w
    assert "ADAUG_CACHE" in w and "virtual machine" in w
    assert float(f(0.5)) == pytest.approx(7 * np.sin(0.5), rel=1e-15)
    monkeypatch.setattr(comp.tempfile, "mkstemp", real)
    monkeypatch.setattr(comp, "_FAILED", {})  # the next process
    g = compile_function(_fn(7.0))
    assert isinstance(g, casadi.Function) and len(calls) == 2
    assert float(g(0.5)) == pytest.approx(7 * np.sin(0.5), rel=1e-15)


def _fake_compiler(tmp_path, lines: list[str]) -> str:
    cc = tmp_path / "fake-cc"
    cc.write_text("#!/bin/sh\n" + "".join(f"echo '{x}' >&2\n" for x in lines) + "exit 1\n")
    cc.chmod(0o755)
    return str(cc)


@pytest.mark.parametrize("lines, needle", [
    (["x.c: In function f:", "x.c:1: internal compiler error: Segmentation fault",
      "Please submit a full bug report"], "the C compiler {cc} failed on tiny (exit code 1; "
                                          "it said: Please submit a full bug report)"),
    (["/usr/bin/ld: final link failed: No space left on device",
      "collect2: error: ld returned 1 exit status", "x", "y"],
     "the disk of the compile cache {sim} is full"),
])
def test_a_failing_compiler_or_full_disk_is_one_line_and_the_vm_runs(root, fresh, tmp_path,
                                                                     monkeypatch, lines,
                                                                     needle):
    """R8: 3 lines of compiler output, or 4 of the linker's on a full disk, and no fallback;
    now one warning line and the virtual machine, as the README says."""
    cc = _fake_compiler(tmp_path, lines)
    monkeypatch.setenv("CC", cc)
    with pytest.warns(UserWarning) as record:
        f = compile_function(_fn(3.0))
        g = compile_function(_fn(4.0, "other"))  # not tried again, not warned again
    w = _one_warning(record)
    assert needle.format(cc=cc, sim=root / "sim") in w, w
    assert "CasADi virtual machine" in w
    assert float(f(0.5)) == pytest.approx(3 * np.sin(0.5), rel=1e-15)
    assert float(g(0.5)) == pytest.approx(4 * np.sin(0.5), rel=1e-15)
    assert list((root / "sim").glob("*.so")) == []


@pytest.mark.slow  # an adaug run in CasADi's virtual machine
def test_the_command_line_with_a_failing_compiler_warns_in_one_line(root, tmp_path):
    """In a process of its own, as a user runs it (pytest would catch the warning)."""
    import subprocess
    import sys

    example = os.path.join(os.path.dirname(__file__), "..", "examples",
                           "two_mass_drive.py") + ":setup"
    env = {**os.environ, "CC": _fake_compiler(tmp_path, ["a", "b", "c"]),
           "ADAUG_CACHE": str(root)}
    res = subprocess.run([sys.executable, "-m", "adaug.cli", "run", example, "step",
                          "--t-final", "0.05", "--mode", "linear", "--out",
                          str(tmp_path / "out")], capture_output=True, text=True, env=env,
                         timeout=300)
    assert res.returncode == 0, res.stderr
    assert len(res.stderr.strip().splitlines()) == 1, res.stderr
    assert res.stderr.startswith("adaug: warning: the C compiler ") and \
        "virtual machine" in res.stderr

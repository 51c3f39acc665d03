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

"""The results cache of adaug derive, design and verify (adaug.results_cache).

A second command on an unchanged plant answers from the cache with the output a fresh
computation prints, byte for byte; an edited plant file or module beside it, another adaug
version or other options miss; a corrupt, foreign or tampered entry is computed again with
one warning line and replaced; an unsafe folder is refused, an unwritable one costs one
warning line.
"""

import argparse
import json
import os
import textwrap
import warnings
from pathlib import Path

import pytest

import adaug
import adaug.results_cache as rc
from adaug.cli import main
from adaug.errors import CacheError, CacheWarning

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = f"{ROOT / 'examples' / 'two_mass_drive.py'}:setup"


@pytest.fixture
def cache(tmp_path, monkeypatch):
    """The results cache on, in a folder of the test's (the compile cache stays the user's)."""
    folder = tmp_path / "root" / "results"
    monkeypatch.setenv("ADAUG_RESULTS_CACHE", "1")
    monkeypatch.setattr(rc, "results_dir", lambda: folder)
    monkeypatch.setattr(rc, "_FAILED", {})
    return folder


class Compute:
    """A verb's handler that counts its calls."""

    def __init__(self, status=1, warn=False, printed=""):
        self.calls, self.status, self.warn, self.printed = 0, status, warn, printed

    def __call__(self, args):
        self.calls += 1
        if self.warn:
            warnings.warn("something to see", UserWarning, stacklevel=1)
        if self.printed:
            print(self.printed, end="")
        args.exit_status = self.status
        return {"x": 1.5, "nan": float("nan"), "t": (1, 2)}, "the text\nÅ Δ"


def _args(verb="verify", case="torsional-middle", **kw):
    return argparse.Namespace(verb=verb, case=case, json=False, no_cache=False, debug=False,
                              variant=None, **kw)


def test_a_second_call_answers_from_the_cache(cache):
    f = Compute()
    a1, a2 = _args(), _args()
    first = rc.cached_verb(a1, f)
    second = rc.cached_verb(a2, f)
    assert f.calls == 1 and a2.exit_status == a1.exit_status == 1
    assert second == ({"x": 1.5, "nan": None, "t": [1, 2]}, "the text\nÅ Δ")
    assert first[1] == second[1]
    entries = sorted(p.name for p in cache.iterdir())
    assert len(entries) == 2 and entries[1] == entries[0] + ".sha256"
    assert oct(os.stat(cache).st_mode & 0o777) == "0o700"
    assert oct(os.stat(cache / entries[0]).st_mode & 0o777) == "0o600"


def test_no_cache_options_version_and_verb_miss(cache, monkeypatch):
    f = Compute()
    rc.cached_verb(_args(), f)
    rc.cached_verb(argparse.Namespace(**vars(_args()) | {"no_cache": True}), f)
    assert f.calls == 2  # --no-cache computes
    rc.cached_verb(argparse.Namespace(**vars(_args()) | {"variant": "printed-A_c"}), f)
    rc.cached_verb(_args(verb="design"), f)
    rc.cached_verb(_args(case="torsional-bottom"), f)
    assert f.calls == 5
    monkeypatch.setattr(adaug, "__version__", "0.0.0-other")
    rc.cached_verb(_args(), f)
    assert f.calls == 6
    monkeypatch.setenv("ADAUG_RESULTS_CACHE", "0")
    rc.cached_verb(_args(), f)
    assert f.calls == 7


def test_a_computation_that_warned_is_not_stored(cache):
    f = Compute(warn=True)
    with pytest.warns(UserWarning, match="something to see"):
        rc.cached_verb(_args(), f)
    with pytest.warns(UserWarning, match="something to see"):
        rc.cached_verb(_args(), f)
    assert f.calls == 2 and (not cache.exists() or not list(cache.iterdir()))


def test_what_the_computation_printed_is_printed_again(cache, capsys):
    f = Compute(printed="from the plant file\n")
    rc.cached_verb(_args(), f)
    rc.cached_verb(_args(), f)
    assert f.calls == 1
    assert capsys.readouterr().out == "from the plant file\n" * 2


@pytest.mark.parametrize("damage", ["truncated", "flipped", "checksum", "foreign", "key",
                                    "not json", "folder", "writable"])
def test_a_bad_entry_is_computed_again_with_one_warning_and_heals(cache, damage):
    f = Compute()
    rc.cached_verb(_args(), f)
    entry = next(p for p in cache.iterdir() if p.suffix == ".json")
    side = entry.with_name(entry.name + ".sha256")
    data = entry.read_bytes()
    if damage == "truncated":
        entry.write_bytes(data[: len(data) // 2])
    elif damage == "flipped":
        entry.write_bytes(data.replace(b"1.5", b"2.5"))
    elif damage == "checksum":
        side.write_text("garbage\n")
    elif damage == "foreign":  # another entry's bytes and checksum under this name
        rc.cached_verb(_args(case="torsional-bottom"), f)
        other = next(p for p in cache.iterdir() if p.suffix == ".json" and p != entry)
        entry.write_bytes(other.read_bytes())
        side.write_bytes(other.with_name(other.name + ".sha256").read_bytes())
    elif damage == "key":  # a valid checksum of modified bytes: the seal is still checked
        import hashlib

        body = data.replace(b"adaug-cache-key:", b"adaug-cache-kez:")
        entry.write_bytes(body)
        key = entry.stem.split("_", 1)[1]
        side.write_text(f"{key} {hashlib.sha256(body).hexdigest()}\n")
    elif damage == "not json":
        import hashlib

        key = entry.stem.split("_", 1)[1]
        body = f"adaug-cache-key:{key} {{".encode()
        entry.write_bytes(body)
        side.write_text(f"{key} {hashlib.sha256(body).hexdigest()}\n")
    elif damage == "folder":
        entry.unlink()
        entry.mkdir()
    else:
        os.chmod(entry, 0o666)
    calls = f.calls
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        out = rc.cached_verb(_args(), f)
    if damage != "folder":  # a folder is no entry: computed and replaced, nothing to say
        assert [type(w.message) for w in seen] == [CacheWarning], [str(w.message) for w in seen]
        assert "\n" not in str(seen[0].message) and "computing it again" in str(seen[0].message)
    assert f.calls == calls + 1 and out[1] == "the text\nÅ Δ"
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert rc.cached_verb(_args(), f)[0]["x"] == 1.5  # healed: from the cache, silent
    assert f.calls == calls + 1


def test_an_unsafe_folder_is_refused_an_unwritable_one_warns_once(cache):
    f = Compute()
    rc.cached_verb(_args(), f)
    os.chmod(cache, 0o777)
    with pytest.raises(CacheError, match="results cache .* writable by group or others"):
        rc.cached_verb(_args(), f)
    os.chmod(cache, 0o700)
    if os.geteuid() == 0:
        pytest.skip("root writes into a read-only folder")
    for p in cache.iterdir():
        p.unlink()
    os.chmod(cache, 0o500)
    try:
        with warnings.catch_warnings(record=True) as seen:
            warnings.simplefilter("always")
            rc.cached_verb(_args(), f)
            rc.cached_verb(_args(), f)
        assert len(seen) == 1 and "results are computed as without a cache" in str(
            seen[0].message)
    finally:
        os.chmod(cache, 0o700)


def test_a_read_only_cache_warns_once(cache, monkeypatch):
    f = Compute()

    def refuse(path, text):
        raise PermissionError(13, "Permission denied", str(path))

    monkeypatch.setattr(rc, "atomic_write", refuse)
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        assert rc.cached_verb(_args(), f)[1] == "the text\nÅ Δ"
        rc.cached_verb(_args(), f)
    assert f.calls == 2
    assert [type(w.message) for w in seen] == [CacheWarning]
    assert "cannot be written (Permission denied)" in str(seen[0].message)


def _plant_files(folder: Path) -> Path:
    folder.mkdir()
    (folder / "helper.py").write_text("K = 1.0\n")
    (folder / "pkg").mkdir()
    (folder / "pkg" / "__init__.py").write_text("")
    (folder / "pkg" / "data.py").write_text("import deep\n")
    (folder / "pkg" / "table.csv").write_text("1,2\n")  # data: not a module
    (folder / "deep.py").write_text("X = 2\n")
    (folder / "unrelated.py").write_text("Y = 3\n")
    plant = folder / "myplant.py"
    plant.write_text(textwrap.dedent("""\
        import math, helper
        from pkg.data import something

        def setup():
            return None
        """))
    return plant


def test_the_key_of_a_plant_file_follows_the_modules_beside_it(tmp_path):
    plant = _plant_files(tmp_path / "p")
    names = [n for n, _ in rc.plant_sources(plant)]
    assert names == ["deep.py", "helper.py", "myplant.py", "pkg/__init__.py", "pkg/data.py"]
    spec = f"{plant}:setup"
    key = rc.verb_key("verify", spec)
    assert rc.verb_key("verify", spec) == key
    (tmp_path / "p" / "unrelated.py").write_text("Y = 4\n")
    assert rc.verb_key("verify", spec) == key           # not imported: not in the key
    for f, text in (("deep.py", "X = 3\n"), ("helper.py", "K = 2.0\n"),
                    ("myplant.py", plant.read_text() + "\n# edited\n")):
        (tmp_path / "p" / f).write_text(text)
        new = rc.verb_key("verify", spec)
        assert new != key, f
        key = new
    assert rc.verb_key("verify", f"{plant}:other") != key
    assert rc.verb_key("design", spec) != key


def _out(capsys, argv):
    status = main(argv)
    captured = capsys.readouterr()
    return status, captured.out


@pytest.mark.slow
@pytest.mark.parametrize("verb", ["derive", "design", "verify"])
def test_the_cached_output_is_the_fresh_output(cache, capsys, verb, tmp_path):
    """adaug VERB on the example plant file, JSON and text: the answer from the cache is the
    fresh computation's, byte for byte, and an edit of the file misses."""
    fresh_json = _out(capsys, [verb, EXAMPLE, "--json"])
    fresh_text = _out(capsys, [verb, EXAMPLE])                   # from the entry of the first
    assert len([p for p in cache.iterdir() if p.suffix == ".json"]) == 1
    assert _out(capsys, [verb, EXAMPLE, "--json"]) == fresh_json
    assert _out(capsys, [verb, EXAMPLE, "--no-cache"]) == fresh_text
    assert _out(capsys, [verb, EXAMPLE]) == fresh_text
    assert json.loads(fresh_json[1])  # a JSON object
    # the same file, edited (a comment): another key, computed again, the same output
    copy = tmp_path / "two_mass_drive.py"
    copy.write_text((ROOT / "examples" / "two_mass_drive.py").read_text())
    spec = f"{copy}:setup"
    first = _out(capsys, [verb, spec, "--json"])
    copy.write_text(copy.read_text() + "\n# edited\n")
    assert rc.verb_key(verb, spec) != rc.verb_key(verb, EXAMPLE)
    assert _out(capsys, [verb, spec, "--json"]) == first
    assert len([p for p in cache.iterdir() if p.suffix == ".json"]) == 3

"""Code generation, compilation and the on-disk cache of compiled functions."""

import shutil
import time

import casadi
import numpy as np
import pytest
from numpy.testing import assert_allclose

import adaug.sim.compile as comp
from adaug.paper.cases import get_case
from adaug.sim import CompilationError, cache_dir, compile_function, plant_function

needs_cc = pytest.mark.skipif(comp.find_compiler() is None, reason="no C compiler")


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("ADAUG_CACHE", str(tmp_path))
    monkeypatch.delenv("ADAUG_NO_COMPILE", raising=False)
    return tmp_path / "sim"


def test_cache_dir_follows_environment(tmp_path, monkeypatch):
    monkeypatch.setenv("ADAUG_CACHE", str(tmp_path))
    assert cache_dir() == tmp_path / "sim"
    monkeypatch.delenv("ADAUG_CACHE")
    assert cache_dir().parts[-3:] == (".cache", "adaug", "sim")


@needs_cc
def test_compiled_equals_vm_and_cache_is_reused(cache, compiler_calls):
    plant = get_case("cart-pendulum").truth
    f = plant_function(plant)

    t0 = time.perf_counter()
    fc = compile_function(f)
    t_compile = time.perf_counter() - t0
    assert len(compiler_calls) == 1
    (lib,) = cache.glob("*.so")
    mtime = lib.stat().st_mtime_ns

    t0 = time.perf_counter()
    fc2 = compile_function(f)
    t_hit = time.perf_counter() - t0
    assert len(compiler_calls) == 1, "the second call must not run the compiler"
    assert lib.stat().st_mtime_ns == mtime
    assert list(cache.glob("*.so")) == [lib]
    assert t_hit < t_compile
    print(f"\ncompile {t_compile * 1e3:.0f} ms, cache hit {t_hit * 1e3:.1f} ms")

    assert fc.is_a("External") and fc.name() == f.name()
    rng = np.random.default_rng(5)
    for _ in range(100):
        x, u = rng.uniform(-1, 1, plant.n), rng.uniform(-5, 5)
        ref = np.asarray(f(x, u, [])).ravel()
        for g in (fc, fc2):
            assert_allclose(np.asarray(g(x, u, [])).ravel(), ref, rtol=1e-12,
                            atol=1e-12 * np.max(np.abs(ref)))


@needs_cc
def test_other_flags_or_source_make_a_new_entry(cache, compiler_calls):
    x = casadi.SX.sym("x")
    f = casadi.Function("tiny", [x], [casadi.sin(x) * 2])
    compile_function(f)
    compile_function(f, flags=("-O2",))
    g = casadi.Function("tiny", [x], [casadi.sin(x) * 3])
    gc = compile_function(g)
    assert len(compiler_calls) == 3
    assert len(list(cache.glob("tiny_*.so"))) == 3
    assert float(gc(0.5)) == pytest.approx(3 * np.sin(0.5), rel=1e-15)


def test_no_compile_environment_falls_back_to_vm(cache, monkeypatch, compiler_calls):
    monkeypatch.setenv("ADAUG_NO_COMPILE", "1")
    x = casadi.SX.sym("x")
    f = casadi.Function("tiny", [x], [2 * x])
    with pytest.warns(UserWarning, match="virtual machine"):
        assert compile_function(f) is f
    assert compiler_calls == []


def test_missing_compiler_falls_back_to_vm(cache, compiler_calls):
    x = casadi.SX.sym("x")
    f = casadi.Function("tiny", [x], [2 * x])
    with pytest.warns(UserWarning, match="no C compiler found"):
        assert compile_function(f, compiler="no-such-compiler-adaug") is f
    assert compiler_calls == []


@pytest.mark.skipif(shutil.which("false") is None, reason="needs the `false` command")
def test_failing_compiler_raises_with_its_output(cache):
    x = casadi.SX.sym("x")
    f = casadi.Function("tiny", [x], [2 * x])
    with pytest.raises(CompilationError, match="compiling tiny failed"):
        compile_function(f, compiler="false")
    assert list(cache.glob("*.so")) == []
    assert [p.name for p in cache.iterdir() if p.name.startswith(".")] == []

"""A closed loop's whole run in native code: the step function and a C driver loop.

CasADi's ``mapaccum`` returns every intermediate accumulator, so a chunked run writes the plant
and controller state of every sample (for the adaptive torsional loop 125 doubles, against 19
of record) and copies them between the nested maps; compiled, it runs the torsional tracking
loop in 1.5 to 2.2 times the time of this loop (``python -m benchmarks.closed_loop`` measures
both). Here the CasADi-generated C of ``step`` is compiled together with a small driver
(:data:`_DRIVER`) that keeps the state in two alternating buffers, writes only the records,
and stops at the first sample whose record is non-finite or outside its bounds. The library
is disk-cached like :func:`adaug.sim.compile.compile_function` and called through
:mod:`ctypes`, which releases the GIL during the call, so runs in several threads execute in
parallel.
"""

from __future__ import annotations

import ctypes
import math
import os
from collections.abc import Sequence
from dataclasses import dataclass

import casadi
import numpy as np

from adaug.errors import DimensionError
from adaug.sim.compile import compile_source, generate_c, native_flags

_DRIVER = r"""
/* ---- adaug driver: n samples of @STEP@ with the state fed back ---------------------- */
#include <stdlib.h>
#include <string.h>
#include <math.h>

CASADI_SYMBOL_EXPORT casadi_int adaug_run(casadi_int n, const casadi_real* x0,
    const casadi_real* c0, const casadi_real* yc, const casadi_real* d,
    const casadi_real* p, const casadi_real* lo, const casadi_real* hi, casadi_real* rec,
    casadi_real* x_final, casadi_real* c_final, casadi_int* bad) {
  /* Returns the number of samples recorded (n, or k + 1 when the record of sample k is
     non-finite or out of [lo, hi]: then bad = {k, row}), or -1 when @STEP@ fails or memory
     runs out. x_final, c_final: the state after the last recorded sample. */
  casadi_int sz_arg = 0, sz_res = 0, sz_iw = 0, sz_w = 0, k, i, done = n;
  int ok;
  const casadi_real** arg;
  casadi_real **res, *w, *xa, *xb, *ca, *cb, *tmp;
  casadi_int* iw;
  if (@STEP@_work(&sz_arg, &sz_res, &sz_iw, &sz_w)) return -1;
  if (sz_arg < 5) sz_arg = 5;
  if (sz_res < 3) sz_res = 3;
  arg = (const casadi_real**) malloc(sz_arg * sizeof *arg);
  res = (casadi_real**) malloc(sz_res * sizeof *res);
  iw = (casadi_int*) malloc((sz_iw + 1) * sizeof *iw);
  w = (casadi_real*) malloc((sz_w + 2 * (@NX@ + @NC@) + 1) * sizeof *w);
  if (!arg || !res || !iw || !w) { free(arg); free(res); free(iw); free(w); return -1; }
  xa = w + sz_w; xb = xa + @NX@; ca = xb + @NX@; cb = ca + @NC@;
  memcpy(xa, x0, @NX@ * sizeof *xa);
  memcpy(ca, c0, @NC@ * sizeof *ca);
  bad[0] = bad[1] = -1;
  for (k = 0; k < n; ++k) {
    casadi_real* r = rec + k * @NR@;
    arg[0] = xa; arg[1] = ca; arg[2] = yc + k * @NYC@; arg[3] = d + k * @ND@; arg[4] = p;
    res[0] = xb; res[1] = cb; res[2] = r;
    if (@STEP@(arg, res, iw, w, 0)) { done = -1; break; }
    tmp = xa; xa = xb; xb = tmp;
    tmp = ca; ca = cb; cb = tmp;
    /* branch-free first (vectorisable): every entry finite (v - v is 0 only then) and
       within [lo, hi] (NaN fails); the failing entry is looked for only when one fails */
    ok = 1;
    for (i = 0; i < @NR@; ++i) ok &= (r[i] - r[i] == 0.0) & (r[i] >= lo[i]) & (r[i] <= hi[i]);
    if (ok) continue;
    for (i = 0; i < @NR@; ++i) {
      if (!isfinite(r[i]) || r[i] < lo[i] || r[i] > hi[i]) break;
    }
    if (i < @NR@) { bad[0] = k; bad[1] = i; done = k + 1; break; }
  }
  memcpy(x_final, xa, @NX@ * sizeof *xa);
  memcpy(c_final, ca, @NC@ * sizeof *ca);
  free(arg); free(res); free(iw); free(w);
  return done;
}
"""

_P = ctypes.POINTER(ctypes.c_double)


@dataclass(frozen=True)
class NativeRun:
    """What :meth:`NativeLoop.run` returns: the records and where the run stopped.

    Parameters
    ----------
    records : numpy.ndarray, shape (n_recorded, n_r)
        One record row per simulated sample (``n_recorded`` <= the samples asked for);
        read-only.
    x_final : numpy.ndarray, shape (n_x,)
        Plant state after the last recorded sample.
    c_final : numpy.ndarray, shape (n_c,)
        Controller state after the last recorded sample.
    violation : tuple of (int, int) or None
        ``(sample, record row)`` of the first sample whose record is non-finite or out of
        bounds (then the last recorded one); None when the run went through.
    violation_value : float or None, default None
        The value of that record entry (None when the run went through, or when it is
        ``records[-1, row]``).
    """

    records: np.ndarray
    x_final: np.ndarray
    c_final: np.ndarray
    violation: tuple[int, int] | None
    violation_value: float | None = None


class NativeLoop:
    """The step function of a loop and its driver loop, compiled into one cached library.

    Parameters
    ----------
    step : casadi.Function
        ``(x, c, y_c, d[, p]) -> (x_next, c_next, record)`` (a :class:`ClosedLoop` step).
    library : path
        The shared library of :func:`driver_source` for ``step``.

    Notes
    -----
    Build it with :func:`native_loop`, which compiles (or finds in the cache) the library and
    returns None where nothing can be compiled.
    """

    def __init__(self, step: casadi.Function, library: os.PathLike):
        self.name = step.name()
        self.n_x, self.n_c, self.n_yc, self.n_d, self.n_p, self.n_r = step_sizes(step)
        self.library = library
        self._fn = ctypes.CDLL(str(library)).adaug_run
        self._fn.restype = ctypes.c_longlong
        self._fn.argtypes = [ctypes.c_longlong, *[_P] * 10, ctypes.POINTER(ctypes.c_longlong)]

    def run(self, x0: np.ndarray, c0: np.ndarray, YC: np.ndarray, D: np.ndarray,
            p: np.ndarray | None = None, lo: np.ndarray | None = None,
            hi: np.ndarray | None = None) -> NativeRun:
        """Simulate ``len(YC)`` samples from ``(x0, c0)``.

        Parameters
        ----------
        x0 : array_like, shape (n_x,)
            Initial plant state.
        c0 : array_like, shape (n_c,)
            Initial controller state.
        YC : array_like, shape (N, n_yc)
            The command input per sample (held over the sample).
        D : array_like, shape (N, n_d)
            The disturbance input per sample.
        p : array_like, shape (n_p,), optional
            The plant parameters, for a loop that takes them (required then).
        lo, hi : array_like, shape (n_r,), optional
            Bounds of each record entry (default unbounded); a non-finite entry always stops
            the run.

        Returns
        -------
        NativeRun
            The records up to the first violation (included) and the final states.

        Raises
        ------
        DimensionError
            An array of another size than the loop's, or no ``p`` for a loop that takes it.
        RuntimeError
            The step returned an error or memory ran out.
        """
        N = len(YC)
        who = "NativeLoop.run"
        x0, c0 = c_array(x0, (self.n_x,), "x0", who), c_array(c0, (self.n_c,), "c0", who)
        YC, D = c_array(YC, (N, self.n_yc), "YC", who), c_array(D, (N, self.n_d), "D", who)
        if p is None and self.n_p:
            raise DimensionError(f"NativeLoop.run: this loop takes {self.n_p} plant "
                                 "parameters p")
        p = np.zeros(1) if p is None else c_array(p, (self.n_p,), "p", who)
        lo, hi = record_bounds(lo, hi, self.n_r, who)
        R = np.empty((N, self.n_r))
        xf, cf = np.empty(self.n_x), np.empty(self.n_c)
        bad = (ctypes.c_longlong * 2)()
        args = [a.ctypes.data_as(_P) for a in (x0, c0, YC, D, p, lo, hi, R, xf, cf)]
        done = self._fn(N, *args, bad)
        if done < 0:
            raise RuntimeError(f"evaluating {self.name} failed in the native loop (the step "
                               "returned an error or memory ran out)")
        violation = (int(bad[0]), int(bad[1])) if bad[0] >= 0 else None
        # read-only: results built on it (SimResult signals) can share its memory
        R.setflags(write=False)
        return NativeRun(R[:done], xf, cf, violation)


def step_sizes(step: casadi.Function) -> tuple[int, int, int, int, int, int]:
    """``(n_x, n_c, n_yc, n_d, n_p, n_r)`` of a loop step ``(x, c, y_c, d[, p]) -> (x_next,
    c_next, record)`` (``n_p`` 0 for a step without plant parameters)."""
    return (step.numel_in(0), step.numel_in(1), step.numel_in(2), step.numel_in(3),
            step.numel_in(4) if step.n_in() == 5 else 0, step.numel_out(2))


def c_array(a, shape: tuple[int, ...], what: str, who: str) -> np.ndarray:
    """``a`` as a C-contiguous float64 array of ``shape`` (reshaped when only its shape
    differs); a DimensionError naming ``who`` and ``what`` when its size differs."""
    out = np.ascontiguousarray(a, dtype=float)
    if out.shape != shape:
        if out.size != math.prod(shape):
            raise DimensionError(f"{who}: {what} must have shape {shape}, found {out.shape}")
        out = out.reshape(shape)
    return out


def record_bounds(lo, hi, n_r: int, who: str) -> tuple[np.ndarray, np.ndarray]:
    """The bounds of the ``n_r`` record entries (default unbounded), as C arrays."""
    lo = np.full(n_r, -np.inf) if lo is None else c_array(lo, (n_r,), "lo", who)
    hi = np.full(n_r, np.inf) if hi is None else c_array(hi, (n_r,), "hi", who)
    return lo, hi


def driver_source(step: casadi.Function) -> str:
    """The C of ``step`` (CasADi) followed by the driver loop, with its sizes substituted."""
    n_x, n_c, n_yc, n_d, _, n_r = step_sizes(step)
    sizes = {"STEP": step.name(), "NX": n_x, "NC": n_c, "NYC": n_yc, "ND": n_d, "NR": n_r}
    driver = _DRIVER
    for key, value in sizes.items():
        driver = driver.replace(f"@{key}@", str(value))
    return generate_c(step) + driver


def native_loop(step: casadi.Function, *, cache=None, flags: Sequence[str] | None = None,
                compiler: str | None = None) -> NativeLoop | None:
    """:class:`NativeLoop` of ``step``, or None (with a warning) where nothing compiles.

    Parameters
    ----------
    step : casadi.Function
        ``(x, c, y_c, d[, p]) -> (x_next, c_next, record)`` (a :class:`ClosedLoop` step).
    cache : path, optional
        Cache directory of the library (default :func:`adaug.sim.cache_dir`).
    flags : sequence of str, optional
        Compiler flags (default :func:`adaug.sim.compile.native_flags`); ``-shared -fPIC``
        are added.
    compiler : str, optional
        Compiler command (default ``$CC``, then ``gcc``, then ``cc``).

    Returns
    -------
    NativeLoop or None
        The loaded library of :func:`driver_source` (compiled once, then found in the
        cache); None, with a warning, without a C compiler or with ``ADAUG_NO_COMPILE=1``.

    Raises
    ------
    CompilationError
        The compiler was found but failed.
    """
    lib = compile_source(f"{step.name()}_run", driver_source(step), cache=cache,
                         flags=native_flags() if flags is None else flags, compiler=compiler,
                         stacklevel=3)
    return None if lib is None else NativeLoop(step, lib)

"""W runs of one closed loop at once: C over SIMD vector types, generated from the CasADi step.

The scalar native loop (:mod:`adaug.sim.native`) spends most of a sample in scalar libm calls
(``exp`` and ``tanh`` of the network) and scalar arithmetic. The CPU's vector units and
glibc's libmvec evaluate the same operations for W runs in one instruction: W = 8 lanes with
AVX-512F, 4 with AVX2. This module walks the instruction list of the step's SX function
(``casadi.Function.instruction_id`` and friends; CasADi stays the one source of the loop) and
emits one C statement per instruction over ``double`` vectors of W lanes (GCC vector
extensions):

- ``+ - * /``, negation, square, twice and inverse are vector operations, correctly rounded
  like the scalar ones (compiled with ``-ffp-contract=off``: no fused multiply-add, which
  the scalar library does not use either), so they give the scalar path's bits;
- comparisons, ``!``, ``&&``, ``||`` and ``if_else`` are lane masks (1.0 or 0.0, as in C);
- ``exp``, ``tanh``, ``sin``, ``pow``, ... are libmvec's vector functions: they may differ
  from the scalar libm by a few units in the last place (at most 4 in the tests), the only
  difference between a run in a lane and the same run alone. How far it grows is the
  loop's: at most 1.6e-15 rad in 40 s of the bottom disk's tracking run (measured), but the
  quantised cart loop amplifies it about a thousandfold every 1.4 s: its lane and scalar
  runs differ by more than 1e-6 after about 13 s (``ADAUG_LANES=1`` gives the scalar bits);
- any other operation (``floor``, ``fmin``, ``sqrt``, ``sign``, ...) is the scalar C call of
  CasADi's own code, lane by lane: the same bits.

A lane's result depends only on its own inputs (no operation mixes lanes), so a run gives
the same record whichever runs share its group, whatever the number of threads; only W
matters (the vector libm). Runs in a group stop independently at their first non-finite or
out-of-bounds record, as in the scalar driver; a stopped lane is reset to its initial state
so that it keeps computing finite numbers until the group ends.

The width is chosen when the library is built, from the flags the CPU reports
(``/proc/cpuinfo``) and the functions libmvec provides; ``ADAUG_LANES=1`` forces the scalar
path, ``ADAUG_LANES=4`` or ``8`` a width (:func:`lane_width`).
"""

from __future__ import annotations

import ctypes
import ctypes.util
import functools
import math
import os
import warnings
from collections.abc import Sequence

import casadi
import numpy as np

from adaug.errors import DimensionError, ParameterError
from adaug.sim.compile import DEFAULT_FLAGS, compile_source, cpu_flags
from adaug.sim.native import NativeRun, c_array, record_bounds, step_sizes

#: the lane widths a library can be built for, and the compiler flags and libmvec name
#: prefix (x86-64 vector ABI: ``d`` AVX2, ``e`` AVX-512) of each
WIDTHS = {4: (("-mavx2",), "_ZGVdN4"), 8: (("-mavx512f",), "_ZGVeN8")}

#: the CPU flags (``/proc/cpuinfo``) each width needs
CPU_FLAGS = {4: ("avx2",), 8: ("avx512f",)}

#: flags of every lane library beyond :data:`adaug.sim.compile.DEFAULT_FLAGS`: no fused
#: multiply-add (the scalar path has none, so + - * / give its bits), no errno (lets the
#: lane-wise floor and sqrt vectorise; their values do not change)
LANE_FLAGS = ("-ffp-contract=off", "-fno-math-errno")

_OP = {k: getattr(casadi, k) for k in dir(casadi) if k.startswith("OP_")}
_NAME = {v: k for k, v in _OP.items()}

# vector expressions of the exact operations ({a}, {b}: operand work slots)
_VECTOR = {"OP_ADD": "{a} + {b}", "OP_SUB": "{a} - {b}", "OP_MUL": "{a} * {b}",
           "OP_DIV": "{a} / {b}", "OP_NEG": "-{a}", "OP_SQ": "{a} * {a}",
           "OP_TWICE": "TWO * {a}", "OP_INV": "ONE / {a}", "OP_ASSIGN": "{a}"}
# lane masks (all bits set where true), turned into 1.0 / 0.0 as C's comparisons give
_MASK = {"OP_LT": "{a} < {b}", "OP_LE": "{a} <= {b}", "OP_EQ": "{a} == {b}",
         "OP_NE": "{a} != {b}", "OP_NOT": "{a} == ZERO",
         "OP_AND": "({a} != ZERO) & ({b} != ZERO)", "OP_OR": "({a} != ZERO) | ({b} != ZERO)"}
# libmvec's vector functions (name in libmvec, number of arguments)
_LIBMVEC = {"OP_EXP": ("exp", 1), "OP_LOG": ("log", 1), "OP_SIN": ("sin", 1),
            "OP_COS": ("cos", 1), "OP_TAN": ("tan", 1), "OP_ASIN": ("asin", 1),
            "OP_ACOS": ("acos", 1), "OP_ATAN": ("atan", 1), "OP_SINH": ("sinh", 1),
            "OP_COSH": ("cosh", 1), "OP_TANH": ("tanh", 1), "OP_ASINH": ("asinh", 1),
            "OP_ACOSH": ("acosh", 1), "OP_ATANH": ("atanh", 1), "OP_ERF": ("erf", 1),
            "OP_LOG1P": ("log1p", 1), "OP_EXPM1": ("expm1", 1), "OP_POW": ("pow", 2),
            "OP_CONSTPOW": ("pow", 2), "OP_ATAN2": ("atan2", 2), "OP_HYPOT": ("hypot", 2)}
# the scalar C of CasADi's generated code, applied lane by lane ({a}, {b}: scalars)
_LANEWISE = {"OP_FLOOR": "floor({a})", "OP_CEIL": "ceil({a})", "OP_SQRT": "sqrt({a})",
             "OP_FABS": "fabs({a})", "OP_FMIN": "fmin({a}, {b})", "OP_FMAX": "fmax({a}, {b})",
             "OP_FMOD": "fmod({a}, {b})", "OP_COPYSIGN": "copysign({a}, {b})",
             "OP_REMAINDER": "remainder({a}, {b})",
             "OP_SIGN": "({a} < 0 ? -1 : {a} > 0 ? 1 : {a})"}

#: every CasADi operation the lane generator translates (others: the scalar path)
SUPPORTED_OPS = frozenset({"OP_INPUT", "OP_OUTPUT", "OP_CONST", "OP_IF_ELSE_ZERO", *_VECTOR,
                           *_MASK, *_LIBMVEC, *_LANEWISE})


class LanesUnavailable(Exception):
    """Why a step cannot run in lanes (the caller then runs it on the scalar path)."""


@functools.cache
def _libmvec():
    name = ctypes.util.find_library("mvec")
    try:
        return ctypes.CDLL(name or "libmvec.so.1")
    except OSError:
        return None


def _has_libmvec(width: int, functions: Sequence[str] = ("exp", "tanh")) -> bool:
    lib, prefix = _libmvec(), WIDTHS[width][1]
    return lib is not None and all(hasattr(lib, f"{prefix}v_{f}") for f in functions)


def best_width() -> int:
    """The widest lane width this machine runs: 8 (AVX-512F), 4 (AVX2) or 1 (scalar).

    Returns
    -------
    int
        The largest width of :data:`WIDTHS` whose CPU flags (``/proc/cpuinfo``) are present
        and whose libmvec functions (``exp``, ``tanh``) can be loaded; 1 when none.
    """
    flags = cpu_flags()
    for w in sorted(WIDTHS, reverse=True):
        if all(f in flags for f in CPU_FLAGS[w]) and _has_libmvec(w):
            return w
    return 1


def lane_width(requested: int | str | None = None) -> int:
    """The lane width to build: ``requested``, else ``$ADAUG_LANES``, else :func:`best_width`.

    Parameters
    ----------
    requested : int or str, optional
        1 (the scalar path), 4, 8 or ``"auto"``.

    Returns
    -------
    int
        1, 4 or 8.

    Raises
    ------
    ParameterError
        A width that is not 1, 4, 8 or ``auto``, or one this CPU or its libmvec cannot run.
    """
    source = "lanes" if requested is not None else "ADAUG_LANES"
    value = requested if requested is not None else os.environ.get("ADAUG_LANES", "auto")
    text = str(value).strip().lower()
    if text in ("", "auto"):
        return best_width()
    if text not in ("1", "4", "8"):
        raise ParameterError(f"{source} = {value!r}: give 1 (scalar), 4 (AVX2), 8 (AVX-512) "
                             "or auto")
    w = int(text)
    if w > 1 and not (all(f in cpu_flags() for f in CPU_FLAGS[w]) and _has_libmvec(w)):
        raise ParameterError(f"{source} = {w}: this machine cannot run {w} lanes (needs the "
                             f"CPU flags {', '.join(CPU_FLAGS[w])} and glibc's libmvec >= "
                             f"2.35); use auto, or 1 for the scalar path")
    return w


def _literal(v: float, width: int) -> str:
    if math.isnan(v):
        s = "NAN"
    elif math.isinf(v):
        s = "INFINITY" if v > 0 else "-INFINITY"
    else:
        s = float(v).hex()
    return "(vd){" + ", ".join([s] * width) + "}"


def _statement(step: casadi.Function, k: int, width: int, used: set) -> str:
    """The C statement of instruction ``k`` of ``step`` over W-lane vectors; adds the libmvec
    functions it calls to ``used`` as ``(name, number of arguments)``."""
    op = _NAME.get(step.instruction_id(k), "?")
    ins, outs = step.instruction_input(k), step.instruction_output(k)
    if op == "OP_INPUT":
        return f"w{outs[0]} = in{ins[0]}[{ins[1]}];"
    if op == "OP_OUTPUT":
        return f"out{outs[0]}[{outs[1]}] = w{ins[0]};"
    r = f"w{outs[0]}"
    a = f"w{ins[0]}" if ins else ""
    b = f"w{ins[1]}" if len(ins) > 1 else ""
    if op == "OP_CONST":
        return f"{r} = {_literal(step.instruction_constant(k), width)};"
    if op in _VECTOR:
        return f"{r} = {_VECTOR[op].format(a=a, b=b)};"
    if op in _MASK:
        return f"{r} = (vd)((vl)({_MASK[op].format(a=a, b=b)}) & (vl)ONE);"
    if op == "OP_IF_ELSE_ZERO":
        return f"{r} = (vd)((vl)({a} != ZERO) & (vl){b});"
    if op in _LIBMVEC:
        fn, n = _LIBMVEC[op]
        used.add((fn, n))
        args = a if n == 1 else f"{a}, {b}"
        return f"{r} = {WIDTHS[width][1]}{'v' * n}_{fn}({args});"
    if op in _LANEWISE:
        expr = _LANEWISE[op].format(a=f"{a}[l]", b=f"{b}[l]")
        # a temporary: the result slot may be an operand
        return f"{{ vd t; for (int l = 0; l < W; ++l) t[l] = {expr}; {r} = t; }}"
    raise LanesUnavailable(f"{step.name()} uses {op}, which the lane generator does not "
                           "translate")


def step_source(step: casadi.Function, width: int) -> str:
    """C of ``adaug_lane_step``: ``step`` for ``width`` runs at once (vector types).

    Parameters
    ----------
    step : casadi.Function
        An SX function of dense inputs and outputs (a :class:`ClosedLoop` step).
    width : int
        Lanes (4 or 8).

    Returns
    -------
    str
        ``static void adaug_lane_step(const vd* in0, ..., vd* out0, ...)``; input ``i``'s
        nonzero ``k`` is ``in<i>[k]`` (one vector: that value of the W runs).

    Raises
    ------
    LanesUnavailable
        ``step`` is not an SX function, has a sparse input or output, or an operation the
        generator does not translate (:data:`SUPPORTED_OPS`).
    """
    if not step.is_a("SXFunction"):
        raise LanesUnavailable(f"{step.name()} is not an SX function")
    for i in range(step.n_in()):
        if not step.sparsity_in(i).is_dense():
            raise LanesUnavailable(f"input {step.name_in(i)} of {step.name()} is sparse")
    for i in range(step.n_out()):
        if not step.sparsity_out(i).is_dense():
            raise LanesUnavailable(f"output {step.name_out(i)} of {step.name()} is sparse")
    prefix = WIDTHS[width][1]
    used: set[tuple[str, int]] = set()
    body = [_statement(step, k, width, used) for k in range(step.n_instructions())]
    decl = [f"extern vd {prefix}{'v' * n}_{fn}({', '.join(['vd'] * n)});"
            for fn, n in sorted(used)]
    n_in, n_out = step.n_in(), step.n_out()
    params = ([f"const vd* restrict in{i}" for i in range(n_in)]
              + [f"vd* restrict out{i}" for i in range(n_out)])
    slots = ", ".join(f"w{i}" for i in range(max(step.sz_w(), 1)))
    return "\n".join([
        *decl,
        f"static void adaug_lane_step({', '.join(params)}) {{",
        "  const vd ZERO = " + _literal(0.0, width) + ", ONE = " + _literal(1.0, width)
        + ", TWO = " + _literal(2.0, width) + ";",
        f"  vd {slots};",
        *("  " + line for line in body),
        "}", ""])


_DRIVER = r"""
/* ---- adaug lane driver: n samples of W runs, each with its own inputs ------------------ */
__attribute__((visibility("default"))) long long adaug_lanes_width(void) { return W; }

/* Returns 0, or -1 when memory runs out. Lane l < g is run l: x0 + l*NX, c0 + l*NC, p + l*NP,
   its command yc[l] (n x NYC), disturbance d[l] (n x ND) and record rec[l] (n_rows x n: row i
   holds the samples of record entry rows[i]); lanes g..W-1 repeat run 0 and are not
   recorded. done[l]: samples recorded (n, or k + 1 at the first sample k whose record is
   non-finite or out of [lo, hi] in any entry, recorded or not: then bad[2l] = k, bad[2l+1] =
   the entry, bad_value[l] its value); x_final, c_final: each run's state after its last
   recorded sample. */
__attribute__((visibility("default"))) long long adaug_lanes_run(long long n, long long g,
    const double* x0, const double* c0, const double* const* yc, const double* const* d,
    const double* p, const double* lo, const double* hi, const long long* rows,
    long long n_rows, double* const* rec, double* x_final, double* c_final, long long* done,
    long long* bad, double* bad_value) {
  vd *buf, *xa, *xb, *ca, *cb, *ycv, *dv, *pv, *r, *lov, *hiv, *tmp;
  long long k, i, l, src[W], live[W], n_live = 0;
  size_t n_vec = 2 * NX + 2 * NC + NYC + ND + NP + 3 * NR + 1;
  buf = (vd*) aligned_alloc(sizeof(vd), n_vec * sizeof(vd));
  if (!buf) return -1;
  xa = buf; xb = xa + NX; ca = xb + NX; cb = ca + NC; ycv = cb + NC; dv = ycv + NYC;
  pv = dv + ND; r = pv + NP; lov = r + NR; hiv = lov + NR;
  for (i = 0; i < NR; ++i) { lov[i] = (vd){} + lo[i]; hiv[i] = (vd){} + hi[i]; }
  for (l = 0; l < W; ++l) {
    src[l] = l < g ? l : 0;
    live[l] = l < g;
    n_live += live[l];
    if (l < g) { done[l] = n; bad[2 * l] = bad[2 * l + 1] = -1; }
  }
  for (l = 0; l < W; ++l) {
    for (i = 0; i < NX; ++i) xa[i][l] = x0[src[l] * NX + i];
    for (i = 0; i < NC; ++i) ca[i][l] = c0[src[l] * NC + i];
    for (i = 0; i < NP; ++i) pv[i][l] = p[src[l] * NP + i];
  }
  for (k = 0; k < n && n_live > 0; ++k) {
    for (l = 0; l < W; ++l) {
      const double* yk = yc[src[l]] + k * NYC;
      const double* dk = d[src[l]] + k * ND;
      for (i = 0; i < NYC; ++i) ycv[i][l] = yk[i];
      for (i = 0; i < ND; ++i) dv[i][l] = dk[i];
    }
    STEP_CALL;
    tmp = xa; xa = xb; xb = tmp;
    tmp = ca; ca = cb; cb = tmp;
    /* every lane's record checked at once: finite and within [lo, hi] (NaN fails) */
    vl ok = (vl){} - 1;
    for (i = 0; i < NR; ++i) {
      vd v = r[i];
      ok &= ((v - v) == (vd){}) & (v >= lov[i]) & (v <= hiv[i]);  /* v - v: 0 iff finite */
    }
    for (l = 0; l < g; ++l) {
      double* rk;
      if (!live[l]) continue;
      rk = rec[l] + k;
      for (i = 0; i < n_rows; ++i) rk[i * n] = r[rows[i]][l];
      if (ok[l]) continue;
      for (i = 0; i < NR; ++i) {
        double v = r[i][l];
        if (!isfinite(v) || v < lo[i] || v > hi[i]) break;
      }
      if (i < NR) {
        done[l] = k + 1; bad[2 * l] = k; bad[2 * l + 1] = i; bad_value[l] = r[i][l];
        for (i = 0; i < NX; ++i) { x_final[l * NX + i] = xa[i][l]; xa[i][l] = x0[l * NX + i]; }
        for (i = 0; i < NC; ++i) { c_final[l * NC + i] = ca[i][l]; ca[i][l] = c0[l * NC + i]; }
        live[l] = 0; --n_live;
      }
    }
  }
  for (l = 0; l < g; ++l) {
    if (!live[l]) continue;
    for (i = 0; i < NX; ++i) x_final[l * NX + i] = xa[i][l];
    for (i = 0; i < NC; ++i) c_final[l * NC + i] = ca[i][l];
  }
  free(buf);
  return 0;
}
"""


def lane_source(step: casadi.Function, width: int) -> str:
    """The whole C source of a lane library: vector types, :func:`step_source`, the driver.

    Parameters
    ----------
    step : casadi.Function
        ``(x, c, y_c, d[, p]) -> (x_next, c_next, record)`` (a :class:`ClosedLoop` step).
    width : int
        Lanes (4 or 8).

    Returns
    -------
    str
        C with ``adaug_lanes_run`` and ``adaug_lanes_width`` exported.

    Raises
    ------
    LanesUnavailable
        See :func:`step_source`.
    """
    if width not in WIDTHS:
        raise ParameterError(f"a lane library has 4 or 8 lanes, not {width}")
    n_x, n_c, n_yc, n_d, n_p, n_r = step_sizes(step)
    sizes = {"W": width, "NX": n_x, "NC": n_c, "NYC": n_yc, "ND": n_d, "NP": n_p, "NR": n_r}
    args = ["xa", "ca", "ycv", "dv", *(["pv"] if n_p else []), "xb", "cb", "r"]
    head = ["#include <math.h>", "#include <stdlib.h>", "#include <stddef.h>",
            *(f"#define {k} {v}" for k, v in sizes.items()),
            "typedef double vd __attribute__((vector_size(W * 8)));",
            "typedef long long vl __attribute__((vector_size(W * 8)));",
            f"#define STEP_CALL adaug_lane_step({', '.join(args)})", ""]
    return "\n".join(head) + step_source(step, width) + _DRIVER


_P = ctypes.POINTER(ctypes.c_double)
_PP = ctypes.POINTER(_P)
_LL = ctypes.POINTER(ctypes.c_longlong)


class LaneLoop:
    """A step and its lane driver compiled into one cached library: W runs per call.

    Parameters
    ----------
    step : casadi.Function
        ``(x, c, y_c, d[, p]) -> (x_next, c_next, record)`` (a :class:`ClosedLoop` step).
    library : path
        The shared library of :func:`lane_source` for ``step``.
    width : int
        Its lane count.

    Notes
    -----
    Build it with :func:`lane_loop`.
    """

    def __init__(self, step: casadi.Function, library: os.PathLike, width: int):
        self.name = step.name()
        self.width = width
        self.n_x, self.n_c, self.n_yc, self.n_d, self.n_p, self.n_r = step_sizes(step)
        self.library = library
        lib = ctypes.CDLL(str(library))
        if lib.adaug_lanes_width() != width:
            raise DimensionError(f"{library} is a library of {lib.adaug_lanes_width()} lanes, "
                                 f"not {width}")
        self._fn = lib.adaug_lanes_run
        self._fn.restype = ctypes.c_longlong
        self._fn.argtypes = [ctypes.c_longlong, ctypes.c_longlong, _P, _P, _PP, _PP, _P, _P,
                             _P, _LL, ctypes.c_longlong, _PP, _P, _P, _LL, _LL, _P]

    def run(self, x0, c0, YC: Sequence[np.ndarray], D: Sequence[np.ndarray], p=None,
            lo=None, hi=None, records: Sequence[np.ndarray] | None = None,
            rows: Sequence[int] | None = None) -> list[NativeRun]:
        """Simulate up to ``width`` runs of ``N`` samples, each as :meth:`NativeLoop.run` would.

        Parameters
        ----------
        x0 : array_like, shape (G, n_x)
            Initial plant state of each run (``G <= width``).
        c0 : array_like, shape (G, n_c)
            Initial controller state of each run.
        YC : sequence of G arrays, shape (N, n_yc)
            Each run's command input per sample.
        D : sequence of G arrays, shape (N, n_d)
            Each run's disturbance per sample (the same array may be given for every run).
        p : array_like, shape (G, n_p), optional
            Each run's plant parameters (required for a loop that takes them).
        lo, hi : array_like, shape (n_r,), optional
            Bounds of each record entry (the same for every run; default unbounded).
        records : sequence of G arrays, shape (n_rows, N), optional
            Where to write the records, entry by entry: row ``i`` holds the samples of
            record entry ``rows[i]``, so that every signal is contiguous in memory (the
            metrics of a campaign read them faster than columns of a record table;
            writing them costs the same, measured). C-contiguous float64, owning their
            memory; default new arrays. They are written through their address whatever
            their ``writeable`` flag: a pool of them
            (:class:`adaug.sim.montecarlo.RecordPool`) keeps them read-only to NumPy so that
            results can view them without a copy.
        rows : sequence of int, optional
            The record entries to write (default all ``n_r``); every entry is checked
            against its bounds all the same. A campaign that reduces a run to a few
            signals writes only those: the records of W runs then fit in the cache instead
            of streaming to memory, which limits two threads (``benchmarks``).

        Returns
        -------
        list of NativeRun
            One per run, in order: its records up to its first violation (shape
            ``(n_recorded, n_rows)``: a transposed view of its array of ``records``), final
            states, and the violating value.

        Raises
        ------
        DimensionError
            More runs than lanes, runs of different lengths, or an array of another size.
        RuntimeError
            Memory ran out.
        """
        G = len(YC)
        if not 1 <= G <= self.width or len(D) != G:
            raise DimensionError(f"LaneLoop.run: 1 to {self.width} runs, each with a command "
                                 f"and a disturbance; got {len(YC)} and {len(D)}")
        N = len(YC[0])
        who = "LaneLoop.run"
        x0 = c_array(x0, (G, self.n_x), "x0", who)
        c0 = c_array(c0, (G, self.n_c), "c0", who)
        YC = [c_array(a, (N, self.n_yc), "YC[i]", who) for a in YC]
        D = [c_array(a, (N, self.n_d), "D[i]", who) for a in D]
        if p is None and self.n_p:
            raise DimensionError(f"LaneLoop.run: this loop takes {self.n_p} plant parameters p")
        p = (np.zeros((G, 1)) if p is None or not self.n_p
             else c_array(p, (G, self.n_p), "p", who))
        lo, hi = record_bounds(lo, hi, self.n_r, who)
        rows = np.arange(self.n_r) if rows is None else np.asarray(rows, dtype=np.int64)
        if rows.ndim != 1 or np.any((rows < 0) | (rows >= self.n_r)):
            raise DimensionError(f"LaneLoop.run: rows must be record entries 0..{self.n_r - 1}")
        rows = np.ascontiguousarray(rows, dtype=np.int64)
        shape = (rows.size, N)
        if records is None:
            records = [np.empty(shape) for _ in range(G)]
            for r in records:
                r.setflags(write=False)  # as NativeLoop's: results can share the memory
        elif len(records) != G or any(r.shape != shape or r.dtype != np.float64
                                      or not r.flags.c_contiguous for r in records):
            raise DimensionError(f"LaneLoop.run: records must be {G} C-contiguous float64 "
                                 f"arrays of shape {shape}")
        xf, cf = np.empty((G, self.n_x)), np.empty((G, self.n_c))
        done, bad = (ctypes.c_longlong * G)(), (ctypes.c_longlong * (2 * G))()
        bad_value = np.full(G, np.nan)

        def pointers(arrays):
            return (_P * G)(*[a.ctypes.data_as(_P) for a in arrays])

        status = self._fn(N, G, x0.ctypes.data_as(_P), c0.ctypes.data_as(_P), pointers(YC),
                          pointers(D), p.ctypes.data_as(_P), lo.ctypes.data_as(_P),
                          hi.ctypes.data_as(_P), rows.ctypes.data_as(_LL), rows.size,
                          pointers(records), xf.ctypes.data_as(_P), cf.ctypes.data_as(_P),
                          done, bad, bad_value.ctypes.data_as(_P))
        if status < 0:
            raise RuntimeError(f"memory ran out in the lane loop of {self.name}")
        out = []
        for j in range(G):
            R = records[j][:, :done[j]].T
            violation = (int(bad[2 * j]), int(bad[2 * j + 1])) if bad[2 * j] >= 0 else None
            out.append(NativeRun(R, xf[j], cf[j], violation,
                                 None if violation is None else float(bad_value[j])))
        return out


def lane_loop(step: casadi.Function, width: int | None = None, *, cache=None,
              compiler: str | None = None) -> LaneLoop | None:
    """:class:`LaneLoop` of ``step`` for ``width`` lanes, or None for the scalar path.

    Parameters
    ----------
    step : casadi.Function
        ``(x, c, y_c, d[, p]) -> (x_next, c_next, record)`` (a :class:`ClosedLoop` step).
    width : int, optional
        Lanes (default :func:`lane_width`: ``$ADAUG_LANES``, else the widest this machine
        runs).
    cache : path, optional
        Cache directory of the library (default :func:`adaug.sim.cache_dir`).
    compiler : str, optional
        Compiler command (default ``$CC``, then ``gcc``, then ``cc``).

    Returns
    -------
    LaneLoop or None
        None when the width is 1, without a compiler (a warning), or when the step uses an
        operation the generator does not translate (a warning naming it).

    Raises
    ------
    ParameterError
        A width this machine cannot run (:func:`lane_width`).
    CompilationError
        The compiler was found but failed.
    """
    width = lane_width(width)
    if width == 1:
        return None
    try:
        source = lane_source(step, width)
    except LanesUnavailable as exc:
        warnings.warn(f"{exc}: its runs take the scalar path", stacklevel=2)
        return None
    flags = (*DEFAULT_FLAGS, *LANE_FLAGS, *WIDTHS[width][0])
    lib = compile_source(f"{step.name()}_lanes{width}", source, cache=cache, flags=flags,
                         compiler=compiler, libraries=("-lmvec",), stacklevel=3)
    return None if lib is None else LaneLoop(step, lib, width)

"""Rigorous enclosures of SymPy expressions over boxes, and branch-and-bound maxima.

A SymPy expression is translated, node by node, into python-flint ``arb`` ball arithmetic
(outward-rounded midpoint-radius intervals). Monotone functions (``exp``, ``tanh``, ...) and
powers are enclosed from the endpoints, ``sin``/``cos`` from the endpoints plus the extrema
the interval contains, so the enclosures stay tight on wide boxes. :func:`maximize` bisects
the box with the worst (largest) upper bound, splitting its widest side (relative to the
starting box), until the rigorous upper bound is within ``tol`` of a value attained at a point
found by sampling and local optimisation. That attained value is shown beside the bound as a
lower bound: together they bracket the true maximum.

Domain convention: ``sqrt`` and non-integer powers are real functions; their argument is
intersected with ``[0, inf)`` (the real domain) and a wholly negative argument gives NaN.
Divisions by balls containing 0, ``log`` of non-positive balls, overflows, give infinite or
NaN enclosures; such boxes count as unbounded and are split further.
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import scipy.optimize as so
import sympy as sp
from flint import arb, fmpq, fmpz

from adaug.errors import DimensionError, ModelError

Enclosure = Callable[[Sequence[arb]], arb]

BOUND_STATUSES = ("converged", "budget", "unbounded")
_TWO_PI = 2.0 * math.pi


def _union(a: arb, b: arb) -> arb:
    return a.union(b)


def _from_endpoints(x: arb, f: Callable[[arb], arb]) -> arb:
    """Enclosure of a monotone ``f`` over ``x`` from its values at the endpoints."""
    if not x.is_finite():
        return arb.nan()
    return _union(f(x.lower()), f(x.upper()))


def _float_range(x: arb) -> tuple[float, float]:
    """Float interval that contains ``x`` (rounded outward)."""
    lo = math.nextafter(float(x.lower()), -math.inf)
    hi = math.nextafter(float(x.upper()), math.inf)
    return lo, hi


def _trig(x: arb, x_max: float, x_min: float, f: Callable[[arb], arb]) -> arb:
    """``sin`` or ``cos`` over ``x``, given where its maxima (``x_max + 2k pi``) and minima
    (``x_min + 2k pi``) lie.

    The maximum of ``sin`` is at ``pi/2 + 2k pi`` and the minimum at ``-pi/2 + 2k pi``; for
    ``cos`` at ``2k pi`` and ``pi + 2k pi``. An extremum that may lie in the interval (decided
    with a safety slack) contributes +-1; otherwise the endpoint values enclose the range.
    """
    if not x.is_finite():
        return arb.nan()
    lo, hi = _float_range(x)
    if hi - lo >= _TWO_PI:
        return arb.union(arb(-1), arb(1))
    out = _union(f(x.lower()), f(x.upper()))
    slack = 1e-9 * (1.0 + abs(lo) + abs(hi))
    for target, val in ((x_max, 1), (x_min, -1)):
        k = math.ceil((lo - slack - target) / _TWO_PI)
        if target + k * _TWO_PI <= hi + slack:
            out = _union(out, arb(val))
    return out


def _int_pow(x: arb, n: int) -> arb:
    """``x**n`` for an integer ``n``, tight from the endpoints."""
    if n == 0:
        return arb(1)
    if n < 0:
        return arb(1) / _int_pow(x, -n)
    if not x.is_finite():
        return arb.nan()
    if n % 2:
        return _union(x.lower() ** n, x.upper() ** n)
    a, b = x.abs_lower(), x.abs_upper()
    return _union(a**n, b**n).nonnegative_part()


def _real_pow(x: arb, e: fmpq) -> arb:
    """``x**e`` for a non-integer rational ``e`` on the real domain ``x >= 0``."""
    if not x.is_finite():
        return arb.nan()
    if x.upper() < 0:
        return arb.nan()
    x = x.nonnegative_part()
    lo, hi = x.lower(), x.upper()
    if lo < 0:  # nonnegative_part rounds; clip the exact endpoint
        lo = arb(0)
    ea = arb(e)

    def pw(v: arb) -> arb:
        if v == 0:
            return arb(0) if e > 0 else arb.pos_inf()
        return v**ea

    return _union(pw(lo), pw(hi))


def _sqrt(x: arb) -> arb:
    if not x.is_finite() or x.upper() < 0:
        return arb.nan()
    return x.nonnegative_part().sqrt()


def _abs(x: arb) -> arb:
    if not x.is_finite():
        return arb.nan()
    return _union(x.abs_lower(), x.abs_upper())


def _sign(x: arb) -> arb:
    if x.is_nan():
        return arb.nan()
    if x.lower() > 0:
        return arb(1)
    if x.upper() < 0:
        return arb(-1)
    return arb.union(arb(-1), arb(1))


def _log(x: arb) -> arb:
    if not x.is_finite() or not x.lower() > 0:
        return arb.nan()
    return _from_endpoints(x, lambda v: v.log())


_MONOTONE: dict[type, Callable[[arb], arb]] = {
    sp.exp: lambda v: v.exp(),
    sp.tanh: lambda v: v.tanh(),
    sp.sinh: lambda v: v.sinh(),
    sp.atan: lambda v: v.atan(),
    sp.asinh: lambda v: v.asinh(),
}


def _const(c: sp.Expr) -> arb:
    """Exact (or tightly enclosed) arb value of a SymPy number."""
    if c.is_Integer:
        return arb(fmpz(int(c)))
    if c.is_Rational:
        return arb(fmpq(int(c.p), int(c.q)))
    if c.is_Float:
        sign, man, exp, _ = c._mpf_
        if man == 0:
            return arb(0)
        v = arb(fmpz(int(man))) * arb(2) ** int(exp)
        return -v if sign else v
    if c is sp.pi:
        return arb.pi()
    if c is sp.E:
        return arb.const_e()
    raise ModelError(f"unsupported number {c!r} ({type(c).__name__}) in an interval expression")


def compile_enclosure(expr: sp.Expr, variables: Sequence[sp.Symbol]) -> Enclosure:
    """Translate ``expr`` into a function of arb balls (one per variable, in order).

    The expression tree is walked once (shared sub-expressions are translated once); every
    node becomes a closure over the closures of its arguments, so the result evaluates the
    natural interval extension of ``expr`` with the tight node enclosures of the module
    docstring.

    Supported: numbers, ``pi``, ``E``, symbols, ``Add``, ``Mul``, ``Pow`` with integer or
    rational exponents (and ``b**e = exp(e log b)`` otherwise), ``sin``, ``cos``, ``tan``,
    ``exp``, ``log``, ``tanh``, ``sinh``, ``cosh``, ``atan``, ``asinh``, ``Abs``, ``sign``,
    ``sqrt``.

    Parameters
    ----------
    expr : sympy.Expr
        A real expression (anything ``sympy.sympify`` accepts) whose free symbols are
        among ``variables``; parameter values already substituted.
    variables : sequence of sympy.Symbol
        The variables, in the order of the balls the returned function takes.

    Returns
    -------
    callable
        ``enclosure(balls) -> flint.arb``: for a sequence of ``arb`` balls, one per variable,
        a ball containing every value of ``expr`` with the variables in those balls (NaN or
        infinite where the module's domain convention gives no bound).

    Raises
    ------
    ModelError
        For a free symbol that is not among ``variables`` or a node that is not supported.
    """
    index = {s: i for i, s in enumerate(variables)}
    memo: dict[sp.Expr, Enclosure] = {}

    def build(e: sp.Expr) -> Enclosure:
        if e not in memo:
            memo[e] = _node_enclosure(e, [build(a) for a in e.args], index, variables)
        return memo[e]

    return build(sp.sympify(expr))


def _node_enclosure(e: sp.Expr, args: list[Enclosure], index: Mapping[sp.Symbol, int],
                    variables: Sequence[sp.Symbol]) -> Enclosure:
    """The enclosure of one node ``e``, given the enclosures ``args`` of its arguments."""
    if e.is_Symbol:
        return _symbol_enclosure(e, index, variables)
    if e.is_Number or e in (sp.pi, sp.E):
        c = _const(e)
        return lambda v: c
    if e.is_Add:
        return _sum_enclosure(args)
    if e.is_Mul:
        return _product_enclosure(args)
    if e.is_Pow:
        return _pow_enclosure(e, *args)
    return _function_enclosure(e, args)


def _symbol_enclosure(e: sp.Symbol, index: Mapping[sp.Symbol, int],
                      variables: Sequence[sp.Symbol]) -> Enclosure:
    """The ball of the variable ``e``."""
    if e not in index:
        raise ModelError(
            f"symbol {e} appears in the expression but has no interval in the box "
            f"(box variables: {', '.join(map(str, variables)) or 'none'}); add it to "
            "the box or substitute a value"
        )
    i = index[e]
    return lambda v: v[i]


def _sum_enclosure(args: list[Enclosure]) -> Enclosure:
    """The sum of the arguments, left to right."""
    def add(v):
        s = args[0](v)
        for a in args[1:]:
            s = s + a(v)
        return s
    return add


def _product_enclosure(args: list[Enclosure]) -> Enclosure:
    """The product of the arguments, left to right."""
    def mul(v):
        s = args[0](v)
        for a in args[1:]:
            s = s * a(v)
        return s
    return mul


def _pow_enclosure(e: sp.Pow, base: Enclosure, ex: Enclosure) -> Enclosure:
    """``base**ex``: integer, square-root and rational powers tight, others ``exp(ex log b)``."""
    expo = e.args[1]
    if expo.is_Integer:
        n = int(expo)
        return lambda v: _int_pow(base(v), n)
    if expo.is_Rational:
        q = fmpq(int(expo.p), int(expo.q))
        if q == fmpq(1, 2):
            return lambda v: _sqrt(base(v))
        return lambda v: _real_pow(base(v), q)
    return lambda v: _from_endpoints(ex(v) * _log(base(v)), lambda w: w.exp())


def _function_enclosure(e: sp.Expr, args: list[Enclosure]) -> Enclosure:
    """A function of one argument (``sin``, ``exp``, ``Abs``, ...)."""
    f = type(e)
    (a,) = args if len(args) == 1 else (None,)
    if a is None:
        raise ModelError(f"unsupported function {f.__name__} with {len(args)} arguments")
    if f in _MONOTONE:
        g = _MONOTONE[f]
        return lambda v: _from_endpoints(a(v), g)
    if f is sp.sin:
        return lambda v: _trig(a(v), math.pi / 2, -math.pi / 2, lambda w: w.sin())
    if f is sp.cos:
        return lambda v: _trig(a(v), 0.0, math.pi, lambda w: w.cos())
    if f is sp.tan:
        return lambda v: a(v).tan()
    if f is sp.cosh:
        return lambda v: _from_endpoints(_abs(a(v)), lambda w: w.cosh())
    if f is sp.log:
        return lambda v: _log(a(v))
    if f is sp.Abs:
        return lambda v: _abs(a(v))
    if f is sp.sign:
        return lambda v: _sign(a(v))
    raise ModelError(
        f"unsupported node {f.__name__} in {e}; the interval translator knows numbers, "
        "symbols, +, *, powers, sin, cos, tan, exp, log, tanh, sinh, cosh, atan, asinh, "
        "Abs and sqrt. Rewrite the expression (e.g. sp.rewrite) or extend "
        "adaug.verify.interval"
    )


def ball(lo: float, hi: float) -> arb:
    """An arb ball that contains the interval ``[lo, hi]`` (floats are exact in arb)."""
    return arb.union(arb(float(lo)), arb(float(hi)))


def _upper(x: arb) -> float:
    if not x.is_finite():
        return math.inf
    return math.nextafter(float(x.upper()), math.inf)


def _lower(x: arb) -> float:
    if not x.is_finite():
        return -math.inf
    return math.nextafter(float(x.lower()), -math.inf)


@dataclass(frozen=True)
class Bound:
    """A bracket ``lower <= max f <= upper`` (or ``lower <= min f <= upper``) over a box.

    Returned by :func:`maximize` and :func:`minimize`; the assumption checks (condition (17),
    Assumption 3) read their rigorous side.

    Parameters
    ----------
    lower, upper : float
        For ``sense == "max"``: ``upper`` is the rigorous bound (interval branch-and-bound),
        ``lower`` the value attained at ``witness`` (itself enclosed in arb, its lower end).
        For ``sense == "min"`` the roles swap: ``lower`` rigorous, ``upper`` attained. Units of
        the bounded expression.
    witness : dict of sympy.Symbol to float
        The best point found (argmax / argmin), by sampling and local optimisation.
    boxes_used : int
        Interval evaluations spent (one per box).
    status : {"converged", "budget", "unbounded"}
        ``"converged"``: ``upper - lower <= tol + rtol * |attained|``; ``"budget"``:
        ``max_boxes`` ran out with a finite bracket wider than that; ``"unbounded"``: the
        rigorous side is infinite (NaN/infinite enclosures remained when the budget ran out).
    sense : {"max", "min"}
        Which extremum is bracketed; default ``"max"``.
    tol, rtol : float
        The requested tolerance: converged means ``upper - lower <= tol + rtol * |attained|``
        (absolute, in units of the expression, and relative); default 0.
    """

    lower: float
    upper: float
    witness: dict[sp.Symbol, float]
    boxes_used: int
    status: str
    sense: str = "max"
    tol: float = 0.0
    rtol: float = 0.0

    @property
    def rigorous(self) -> float:
        """The rigorous side of the bracket (``upper`` for a max, ``lower`` for a min)."""
        return self.upper if self.sense == "max" else self.lower

    @property
    def attained(self) -> float:
        """The value attained at the witness (``lower`` for a max, ``upper`` for a min)."""
        return self.lower if self.sense == "max" else self.upper

    @property
    def argmax(self) -> dict[sp.Symbol, float]:
        """The witness of a maximum (alias of ``witness``)."""
        return self.witness

    @property
    def argmin(self) -> dict[sp.Symbol, float]:
        """The witness of a minimum (alias of ``witness``)."""
        return self.witness

    @property
    def gap(self) -> float:
        """Width of the bracket, ``upper - lower``.

        Units of the expression; ``inf`` when the rigorous side is infinite.
        """
        return self.upper - self.lower

    def as_dict(self) -> dict[str, object]:
        """The fields as a plain dict, the witness keyed by symbol name.

        Returns
        -------
        dict
            ``lower``, ``upper``, ``sense``, ``status``, ``boxes_used``, ``tol``, ``rtol`` and
            ``witness`` (str to float).
        """
        return {"lower": self.lower, "upper": self.upper, "sense": self.sense,
                "status": self.status, "boxes_used": self.boxes_used, "tol": self.tol,
                "rtol": self.rtol,
                "witness": {str(k): v for k, v in self.witness.items()}}


def _check_box(box: Mapping[sp.Symbol, tuple[float, float]]):
    syms = list(box)
    lo = np.array([float(box[s][0]) for s in syms], dtype=float)
    hi = np.array([float(box[s][1]) for s in syms], dtype=float)
    bad = [str(s) for s, a, b in zip(syms, lo, hi, strict=True)
           if not (np.isfinite(a) and np.isfinite(b) and a <= b)]
    if bad:
        raise DimensionError(
            f"box sides must be finite with lo <= hi; not so for {', '.join(bad)}"
        )
    return syms, lo, hi


def _float_function(expr, syms):
    fn = sp.lambdify(syms, expr, modules="numpy")

    def f(pts: np.ndarray) -> np.ndarray:
        with np.errstate(all="ignore"):
            val = fn(*pts.T) if syms else fn()
        val = np.broadcast_to(np.asarray(val, dtype=float), (pts.shape[0],))
        return np.where(np.isfinite(val), val, -np.inf)

    return f


def _best_point(f, lo, hi, samples: int, seed: int, optimize: bool) -> np.ndarray:
    """The best of random samples, corners and centre, refined by L-BFGS-B from the best 4."""
    d = lo.size
    rng = np.random.default_rng(seed)
    pts = [0.5 * (lo + hi)[None, :], lo + (hi - lo) * rng.random((samples, d))]
    if 0 < d <= 10:
        corners = np.array(np.meshgrid(*[[a, b] for a, b in zip(lo, hi, strict=True)],
                                       indexing="ij")).reshape(d, -1).T
        pts.append(corners)
    pts = np.vstack(pts)
    vals = f(pts)
    order = np.argsort(-vals)
    best, best_val = pts[order[0]], vals[order[0]]
    if optimize and d:
        for i in order[:4]:
            def neg(x):
                return -float(f(x[None, :])[0])
            try:
                res = so.minimize(neg, pts[i], method="L-BFGS-B", bounds=list(zip(lo, hi,
                                                                                  strict=True)))
            except (ValueError, FloatingPointError):
                continue
            if np.isfinite(res.fun) and -res.fun > best_val:
                best, best_val = np.clip(res.x, lo, hi), -res.fun
    return best


def _components(expr: sp.Expr, box: Mapping[sp.Symbol, tuple[float, float]],
                inner: Mapping[sp.Symbol, sp.Expr] | None
                ) -> tuple[dict[sp.Symbol, sp.Expr], sp.Expr]:
    """The components ``w_i = h_i(x)`` and the outer expression in ``x`` and the ``w_i``.

    Without ``inner`` the whole expression is the one component of a trivial outer ``w0``.
    """
    inner = dict(inner or {})
    clash = [str(w) for w in inner if w in box]
    if clash:
        raise ModelError(f"inner symbols {clash} are also box variables; use fresh symbols")
    if not inner:  # the whole expression is the one component
        w0 = sp.Dummy("w")
        return {w0: expr}, w0
    return inner, expr


def _gradients(outer: sp.Expr, comps: list[sp.Expr], syms: list[sp.Symbol],
               ws: list[sp.Symbol], mean_value: bool | None):
    """Enclosures of ``dh_i/dx_j``, ``d outer/dw_i`` and ``d outer/dx_j`` for the mean-value
    forms, or three Nones when they are not wanted (see ``mean_value`` of :func:`maximize`)
    or, by default, when a derivative has an unsupported node."""
    if not (mean_value or (mean_value is None and 1 <= len(syms) <= 8)):
        return None, None, None
    try:
        grads = [[compile_enclosure(sp.diff(h, s), syms) for s in syms] for h in comps]
        d_w = [compile_enclosure(sp.diff(outer, w), syms + ws) for w in ws]
        d_x = [compile_enclosure(sp.diff(outer, s), syms + ws) for s in syms]
    except ModelError:
        if mean_value:
            raise
        return None, None, None
    return grads, d_w, d_x


class _Enclosures:
    """Float bounds of ``outer(x, h(x))`` over a box (upper) and at a point (lower).

    Natural enclosures of the components ``h_i`` and of ``outer``; with gradients also the
    mean-value form of each ``h_i`` (intersected with its natural enclosure) and the
    chain-rule mean-value form of ``outer``, the smallest upper bound winning.
    """

    def __init__(self, outer: sp.Expr, inner: Mapping[sp.Symbol, sp.Expr],
                 syms: list[sp.Symbol], mean_value: bool | None):
        ws = list(inner)
        comps = [sp.sympify(inner[w]) for w in ws]
        self.outer = compile_enclosure(outer, syms + ws)
        self.comps = [compile_enclosure(h, syms) for h in comps]
        self.grads, self.d_w, self.d_x = _gradients(outer, comps, syms, ws, mean_value)

    def natural(self, X: list[arb]) -> list[arb]:
        """Natural enclosures of the components over the balls ``X``."""
        return [h(X) for h in self.comps]

    def component(self, i: int, X: list[arb], c: list[arb]) -> arb:
        """Component ``i`` over ``X``: natural and mean-value (about ``c``) intersected."""
        nat = self.comps[i](X)
        mv = self.comps[i](c)
        for g, x, ci in zip(self.grads[i], X, c, strict=True):
            mv = mv + g(X) * (x - ci)
        if not mv.is_finite():
            return nat
        if not nat.is_finite():
            return mv
        return nat.intersection(mv)

    def chain_rule(self, X: list[arb], W: list[arb], c: list[arb]) -> arb:
        """``f(c) + sum_j [d_x_j + sum_i d_w_i dh_i/dx_j](X, W) (X_j - c_j)``."""
        XW = X + W
        mv = self.outer(c + self.natural(c))
        dw = [d(XW) for d in self.d_w]
        for j in range(len(X)):
            D = self.d_x[j](XW)
            for i in range(len(self.comps)):
                D = D + dw[i] * self.grads[i][j](X)
            mv = mv + D * (X[j] - c[j])
        return mv

    def upper(self, lo: np.ndarray, hi: np.ndarray, threshold: float = -math.inf) -> float:
        """Rigorous upper bound over the box ``[lo, hi]``; the natural one alone when it is
        below ``threshold`` already (the box is pruned either way)."""
        X = [ball(a, b) for a, b in zip(lo, hi, strict=True)]
        u = _upper(self.outer(X + self.natural(X)))
        if self.grads is None or u < threshold:
            return u
        c = [arb(float(v)) for v in 0.5 * (lo + hi)]
        W = [self.component(i, X, c) for i in range(len(self.comps))]
        u = min(u, _upper(self.outer(X + W)))
        return min(u, _upper(self.chain_rule(X, W, c)))

    def point_lower(self, x: np.ndarray) -> float:
        """Rigorous lower bound of the value at the point ``x`` (an attained value)."""
        X = [arb(float(v)) for v in x]
        return _lower(self.outer(X + self.natural(X)))


class _Search:
    """Bookkeeping of the branch-and-bound: open boxes, best pruned bound, best point."""

    def __init__(self, best: np.ndarray, best_val: float):
        self.best, self.best_val = best, best_val
        self.heap: list[tuple[float, int, np.ndarray, np.ndarray]] = []
        self.pruned = -math.inf
        self.count = 1  # interval evaluations, the root's included

    def offer(self, c: np.ndarray, f, enclosures: _Enclosures) -> None:
        """Take the point ``c`` as the witness when its value beats the best one."""
        fc = float(f(c[None, :])[0])
        if fc > self.best_val:
            pc = enclosures.point_lower(c)
            if pc > self.best_val:
                self.best, self.best_val = c, pc

    def file(self, u: float, lo: np.ndarray, hi: np.ndarray) -> None:
        """Keep the box open, or prune it when its upper bound ``u`` is below the best."""
        if u < self.best_val:
            self.pruned = max(self.pruned, u)
        else:
            heapq.heappush(self.heap, (-u, self.count, lo, hi))

    def upper(self) -> float:
        """The rigorous upper bound of the maximum: open boxes, pruned ones, the best value."""
        top = -self.heap[0][0] if self.heap else -math.inf
        return max(top, self.pruned, self.best_val)


def _split_side(lo: np.ndarray, hi: np.ndarray, width0: np.ndarray) -> int | None:
    """The side to bisect, the widest relative to the starting box; None for a point box."""
    rel = (hi - lo) / width0
    k = int(np.argmax(rel))
    return None if rel[k] <= 0.0 else k


def _halves(lo: np.ndarray, hi: np.ndarray, k: int):
    """The two halves of the box ``[lo, hi]`` cut at the midpoint of side ``k``."""
    mid = 0.5 * (lo[k] + hi[k])
    out = []
    for a, b in ((lo[k], mid), (mid, hi[k])):
        clo, chi = lo.copy(), hi.copy()
        clo[k], chi[k] = a, b
        out.append((clo, chi))
    return out


def _branch_and_bound(search: _Search, enclosures: _Enclosures, f, lo0: np.ndarray,
                      hi0: np.ndarray, *, tol: float, rtol: float, max_boxes: int) -> str:
    """Bisect the box with the worst upper bound until the bracket closes (``"converged"``:
    within 0.99 of the tolerance) or the budget, or the boxes, run out (``"budget"``)."""
    width0 = np.where(hi0 > lo0, hi0 - lo0, 1.0)
    search.heap.append((-enclosures.upper(lo0, hi0), 0, lo0, hi0))
    while True:
        top = -search.heap[0][0]
        upper = max(top, search.pruned)
        if upper - search.best_val <= 0.99 * (tol + rtol * abs(search.best_val)):
            return "converged"
        if search.count >= max_boxes:
            return "budget"
        _, _, lo, hi = heapq.heappop(search.heap)
        k = _split_side(lo, hi, width0)
        if k is None:  # a point box that cannot be refined further
            heapq.heappush(search.heap, (-top, search.count, lo, hi))
            return "budget"
        for clo, chi in _halves(lo, hi, k):
            u = enclosures.upper(clo, chi, search.best_val)
            search.count += 1
            search.offer(0.5 * (clo + chi), f, enclosures)
            search.file(u, clo, chi)
        if not search.heap:
            return "budget"


def _final_status(status: str, upper: float, attained: float, tol: float, rtol: float) -> str:
    """``"unbounded"`` for an infinite bound; a budget run whose bracket closed converged."""
    if not math.isfinite(upper):
        return "unbounded"
    if status != "converged" and upper - attained <= tol + rtol * abs(attained):
        return "converged"
    return status


def maximize(expr: sp.Expr, box: Mapping[sp.Symbol, tuple[float, float]], *,
             tol: float = 1e-6, rtol: float = 1e-6, max_boxes: int = 20000,
             samples: int = 2000, seed: int = 0, optimize: bool = True,
             mean_value: bool | None = None,
             inner: Mapping[sp.Symbol, sp.Expr] | None = None) -> Bound:
    """Bracket ``max f`` of a SymPy expression over a box.

    Parameters
    ----------
    expr : sympy.Expr
        A real expression in the box symbols (parameters already substituted).
    box : dict of sympy.Symbol to (lo, hi)
        The closed box; a side with ``lo == hi`` fixes that variable.
    tol, rtol : float
        Stop when ``upper - lower <= tol + rtol * |lower|`` (units of ``expr``). ``rtol``
        should stay above ~1e-8: arb balls built from intervals carry a radius rounded to
        30 bits, so enclosures are never tighter than that, relatively.
    max_boxes : int
        Budget of interval evaluations.
    samples : int
        Random samples for the attained (lower) value; corners and centre are added when the
        box has at most 10 sides.
    seed : int
        Seed of the random samples.
    optimize : bool
        Refine the best samples with L-BFGS-B.
    mean_value : bool, optional
        Also enclose by the mean-value form ``h(c) + grad h(X) . (X - c)`` (``c`` the box
        centre, the gradient enclosed symbolically) and intersect it with the natural
        enclosure. The natural enclosure overestimates by O(width), the mean-value form by
        O(width^2), which matters when ``h`` is a difference of growing terms
        (``sin z - z``). Default: on for 1 to 8 variables; off when the gradient has
        unsupported nodes. With ``inner``, the outer expression gets the chain-rule
        mean-value form as well.
    inner : dict of sympy.Symbol to sympy.Expr, optional
        Sub-expressions ``w_i = h_i(box symbols)`` that ``expr`` uses through fresh symbols
        ``w_i``. Each ``h_i`` is enclosed on its own (natural and mean-value forms), then
        ``expr`` naturally in the box symbols and the ``w_i``. Use it where the mean-value
        form of the whole expression is useless, e.g. ``sqrt(w1**2 + w2**2)`` whose gradient
        is unbounded where ``w = 0``. Default: ``expr`` itself is the only component.

    Returns
    -------
    Bound
        ``upper`` is rigorous; ``lower`` is attained at ``witness``.

    Raises
    ------
    ModelError
        Unsupported node or a symbol without a box side; an ``inner`` symbol that is also a
        box variable; with ``mean_value=True``, a gradient with an unsupported node.
    DimensionError
        A box side that is not finite or has ``lo > hi``.

    Examples
    --------
    ``x (1 - x)`` peaks at ``x = 1/2`` with the value ``1/4``:

    >>> import sympy as sp
    >>> from adaug.verify import maximize
    >>> x = sp.Symbol("x")
    >>> b = maximize(x * (1 - x), {x: (0.0, 1.0)})
    >>> b.status, round(b.upper, 4), round(b.witness[x], 3)
    ('converged', 0.25, 0.5)
    >>> b.lower <= 0.25 <= b.upper
    True
    """
    expr = sp.sympify(expr)
    syms, lo0, hi0 = _check_box(box)
    inner, outer = _components(expr, box, inner)
    enclosures = _Enclosures(outer, inner, syms, mean_value)
    f = _float_function(outer.xreplace(inner), syms)
    best = _best_point(f, lo0, hi0, samples, seed, optimize)
    search = _Search(best, enclosures.point_lower(best))
    status = _branch_and_bound(search, enclosures, f, lo0, hi0, tol=tol, rtol=rtol,
                               max_boxes=max_boxes)
    upper = search.upper()
    return Bound(lower=search.best_val, upper=upper,
                 witness={s: float(v) for s, v in zip(syms, search.best, strict=True)},
                 boxes_used=search.count,
                 status=_final_status(status, upper, search.best_val, tol, rtol),
                 sense="max", tol=tol, rtol=rtol)


def minimize(expr: sp.Expr, box: Mapping[sp.Symbol, tuple[float, float]], *,
             tol: float = 1e-6, rtol: float = 1e-6, max_boxes: int = 20000,
             samples: int = 2000, seed: int = 0, optimize: bool = True,
             mean_value: bool | None = None,
             inner: Mapping[sp.Symbol, sp.Expr] | None = None) -> Bound:
    """Bracket ``min f`` over a box: ``lower`` rigorous, ``upper`` attained at ``witness``.

    It runs :func:`maximize` on ``-expr`` and negates the bracket.

    Parameters
    ----------
    expr : sympy.Expr
        A real expression in the box symbols (parameters already substituted).
    box : dict of sympy.Symbol to (lo, hi)
        The closed box; a side with ``lo == hi`` fixes that variable.
    tol, rtol : float
        Stop when ``upper - lower <= tol + rtol * |upper|`` (units of ``expr``; ``upper`` is
        the attained value); as in :func:`maximize`.
    max_boxes : int
        Budget of interval evaluations.
    samples : int
        Random samples for the attained (upper) value.
    seed : int
        Seed of the random samples.
    optimize : bool
        Refine the best samples with L-BFGS-B.
    mean_value : bool, optional
        Mean-value forms as in :func:`maximize` (default: on for 1 to 8 variables).
    inner : dict of sympy.Symbol to sympy.Expr, optional
        Sub-expressions enclosed on their own, as in :func:`maximize`.

    Returns
    -------
    Bound
        ``sense == "min"``: ``lower`` is rigorous; ``upper`` is attained at ``witness``.

    Raises
    ------
    ModelError
        Unsupported node, a symbol without a box side, or an inner symbol that is also a box
        variable.
    DimensionError
        A box side that is not finite or has ``lo > hi``.
    """
    b = maximize(-sp.sympify(expr), box, tol=tol, rtol=rtol, max_boxes=max_boxes,
                 samples=samples, seed=seed, optimize=optimize, mean_value=mean_value,
                 inner=inner)
    return Bound(lower=-b.upper, upper=-b.lower, witness=b.witness, boxes_used=b.boxes_used,
                 status=b.status, sense="min", tol=tol, rtol=rtol)


def enclose(expr: sp.Expr, box: Mapping[sp.Symbol, tuple[float, float]]) -> tuple[float, float]:
    """A single (no splitting) rigorous float enclosure ``(lo, hi)`` of ``expr`` over a box.

    The natural interval extension of :func:`compile_enclosure`, rounded outward to floats;
    cheaper and wider than :func:`maximize` / :func:`minimize`.

    Parameters
    ----------
    expr : sympy.Expr
        A real expression in the box symbols (parameters already substituted).
    box : dict of sympy.Symbol to (lo, hi)
        The closed box, finite sides with ``lo <= hi``.

    Returns
    -------
    (float, float)
        ``lo <= expr <= hi`` everywhere in the box (units of ``expr``); ``-inf`` / ``inf``
        where the enclosure is not finite (e.g. a division by a ball containing 0).

    Raises
    ------
    ModelError
        Unsupported node or a symbol without a box side.
    DimensionError
        A box side that is not finite or has ``lo > hi``.

    Examples
    --------
    >>> import sympy as sp
    >>> from adaug.verify import enclose
    >>> x = sp.Symbol("x")
    >>> lo, hi = enclose(x**2, {x: (-1.0, 2.0)})   # x**2 ranges over [0, 4]
    >>> bool(lo <= 0.0 and 4.0 <= hi)
    True
    >>> round(hi - lo, 6)   # tight: the square is enclosed from the endpoints, not as x * x
    4.0
    """
    syms, lo, hi = _check_box(box)
    v = compile_enclosure(sp.sympify(expr), syms)([ball(a, b) for a, b in zip(lo, hi,
                                                                               strict=True)])
    return _lower(v), _upper(v)

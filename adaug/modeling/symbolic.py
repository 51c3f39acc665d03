"""Cheap, predictable symbolic helpers.

``sympy.simplify`` is avoided on purpose: on friction (``tanh``, ``exp``) and trigonometric
terms it takes minutes. Expressions here are rational functions of a few generators (states,
parameters, ``sin``, ``cos``, ``tanh``, ``exp``), for which ``cancel`` is exact and fast.
"""

from __future__ import annotations

import numpy as np
import sympy as sp

#: expressions larger than this are not cancelled when a normal form is post-processed
MAX_OPS = 400


def tidy(expr, *, max_ops: int | None = None) -> sp.Expr:
    """Put over one common denominator and cancel common factors (exact).

    With ``max_ops``, expressions with more operations are returned as they are: cancelling
    a very large expression (the fourth derivative of a friction model) costs seconds and
    makes it no easier to read.
    """
    expr = sp.sympify(expr)
    if expr.is_number or (max_ops is not None and sp.count_ops(expr) > max_ops):
        return expr
    # function applications (exp, tanh, sin, ...) become opaque symbols first: otherwise
    # cancel rewrites exp(-v^2) as 1/exp(v^2), which overflows in floating point
    opaque = {f: sp.Dummy(f"f{i}") for i, f in enumerate(
        sorted(expr.atoms(sp.Function), key=sp.default_sort_key))}
    if not opaque:
        return sp.cancel(sp.together(expr))
    back = {d: f for f, d in opaque.items()}
    return sp.cancel(sp.together(expr.xreplace(opaque))).xreplace(back)


def is_identically_zero(expr, *, trials: int = 3, seed: int = 12345) -> bool:
    """Whether ``expr`` vanishes identically in all its free symbols.

    First exactly, by :func:`tidy`. A non-zero remainder may still be zero through identities
    that ``cancel`` does not know (``sin^2 + cos^2 = 1``); it is then evaluated with 50 digits at
    random points with every symbol drawn from [0.3, 1.7]. A zero expression evaluates to
    rounding level (~1e-45) there, a non-zero one almost surely does not (Schwartz-Zippel).
    """
    e = tidy(expr)
    if e == 0:
        return True
    syms = sorted(e.free_symbols, key=str)
    if not syms:
        return bool(abs(complex(e.evalf(50))) < 1e-30)
    rng = np.random.default_rng(seed)
    for _ in range(trials):
        pt = {s: sp.Float(rng.uniform(0.3, 1.7), 50) for s in syms}
        val = complex(e.evalf(50, subs=pt))
        if not abs(val) < 1e-30:
            return False
    return True

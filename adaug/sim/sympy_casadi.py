"""Translate SymPy expressions into CasADi ``SX`` graphs ("SymPy derives, CasADi generates").

The translation is a tree walk over the SymPy expression with a memo, so that a subexpression
shared by several equations (SymPy's expressions are DAGs) becomes one shared CasADi node.
Every node type that is not in the table below is rejected with an error naming it, rather
than silently mistranslated.
"""

from __future__ import annotations

import functools
import re
from collections.abc import Callable, Iterable, Mapping

import casadi
import sympy as sp

from adaug.errors import DimensionError, ModelError
from adaug.modeling.plant import SymbolicPlant

_FUNCTIONS: dict[type, Callable[..., casadi.SX]] = {
    sp.sin: casadi.sin,
    sp.cos: casadi.cos,
    sp.tan: casadi.tan,
    sp.asin: casadi.asin,
    sp.acos: casadi.acos,
    sp.atan: casadi.atan,
    sp.atan2: casadi.atan2,
    sp.sinh: casadi.sinh,
    sp.cosh: casadi.cosh,
    sp.tanh: casadi.tanh,
    sp.exp: casadi.exp,
    sp.log: casadi.log,
    sp.Abs: casadi.fabs,
    sp.sign: casadi.sign,
    sp.floor: casadi.floor,
    sp.ceiling: casadi.ceil,
}

_RELATIONS: dict[type, Callable[[casadi.SX, casadi.SX], casadi.SX]] = {
    sp.StrictLessThan: lambda a, b: a < b,
    sp.LessThan: lambda a, b: a <= b,
    sp.StrictGreaterThan: lambda a, b: a > b,
    sp.GreaterThan: lambda a, b: a >= b,
    sp.Equality: lambda a, b: a == b,
    sp.Unequality: lambda a, b: a != b,
}

SUPPORTED = sorted(
    ["Add", "Mul", "Pow", "Symbol", "numbers", "pi", "E", "Min", "Max", "Piecewise",
     "And", "Or", "Not", "relations (<, <=, >, >=, ==, !=)", "sqrt (as Pow)"]
    + [f.__name__ for f in _FUNCTIONS]
)


def _reduce(op: Callable, args: list) -> casadi.SX:
    return functools.reduce(op, args)


class _Translator:
    def __init__(self, symbols: Mapping[sp.Symbol, casadi.SX]):
        for s, v in symbols.items():
            if not isinstance(s, sp.Symbol):
                raise ModelError(
                    f"to_casadi: the keys of `symbols` must be sympy.Symbol, found {s!r} "
                    f"({type(s).__name__})"
                )
            if not isinstance(v, casadi.SX | casadi.MX) or v.numel() != 1:
                raise DimensionError(
                    f"to_casadi: symbol {s} must map to a scalar casadi.SX or MX, found {v!r}"
                )
        self.memo: dict[sp.Basic, casadi.SX] = dict(symbols)

    def __call__(self, e: sp.Basic) -> casadi.SX:
        try:
            return self.memo[e]
        except KeyError:
            pass
        out = self._node(e)
        self.memo[e] = out
        return out

    def _node(self, e: sp.Basic) -> casadi.SX:
        if isinstance(e, sp.Symbol):
            raise ModelError(
                f"to_casadi: symbol {e} has no CasADi counterpart; add it to `symbols` (states, "
                "input, disturbances) or substitute its value first (plant.subs_values)"
            )
        if e is sp.true or e is sp.false:
            return casadi.SX(float(bool(e)))
        if e.is_Number or isinstance(e, sp.NumberSymbol):
            if not e.is_real:
                raise ModelError(f"to_casadi: only real numbers are supported, found {e}")
            return casadi.SX(float(e))
        if isinstance(e, sp.Piecewise):
            # (value, condition) pairs, the first true condition wins; undefined (NaN) where
            # none holds, as in SymPy.
            out = casadi.SX(float("nan"))
            for value, cond in reversed(e.args):
                v = self(value)
                out = v if cond is sp.true else casadi.if_else(self(cond), v, out)
            return out
        args = [self(a) for a in e.args]
        if isinstance(e, sp.Add):
            return _reduce(lambda a, b: a + b, args)
        if isinstance(e, sp.Mul):
            return _reduce(lambda a, b: a * b, args)
        if isinstance(e, sp.Pow):
            base, expo = e.args
            if expo == sp.S.Half:
                return casadi.sqrt(args[0])
            if expo == -1:
                return 1 / args[0]
            if expo.is_Integer:
                return casadi.constpow(args[0], args[1])
            return casadi.power(args[0], args[1])
        if isinstance(e, sp.Min):
            return _reduce(casadi.fmin, args)
        if isinstance(e, sp.Max):
            return _reduce(casadi.fmax, args)
        if isinstance(e, sp.And):
            return _reduce(casadi.logic_and, args)
        if isinstance(e, sp.Or):
            return _reduce(casadi.logic_or, args)
        if isinstance(e, sp.Not):
            return casadi.logic_not(args[0])
        for kind, op in _RELATIONS.items():
            if isinstance(e, kind):
                return op(*args)
        for kind, fn in _FUNCTIONS.items():
            if isinstance(e, kind):
                return fn(*args)
        raise ModelError(
            f"to_casadi: SymPy node {type(e).__name__} (in {e}) has no CasADi translation; "
            f"supported: {', '.join(SUPPORTED)}. Rewrite the expression with these, or extend "
            "adaug.sim.sympy_casadi"
        )


def to_casadi(exprs: Iterable[sp.Expr] | sp.Expr,
              symbols: Mapping[sp.Symbol, casadi.SX]) -> list[casadi.SX]:
    """Translate SymPy expressions into CasADi expressions.

    Parameters
    ----------
    exprs : iterable of sympy.Expr, or one sympy.Expr, or a sympy Matrix
        Expressions to translate (a matrix is read in row-major order).
    symbols : mapping sympy.Symbol -> casadi.SX (or MX), each scalar
        What each free symbol of ``exprs`` becomes.

    Returns
    -------
    list of casadi.SX
        One scalar per expression, in order; shared subexpressions are shared nodes.

    Raises
    ------
    ModelError
        An expression uses a node type without translation (the message names it), or a
        symbol that is not in ``symbols``.
    DimensionError
        A value of ``symbols`` is not a scalar CasADi symbol.
    """
    if isinstance(exprs, sp.Basic) and not isinstance(exprs, sp.MatrixBase):
        exprs = [exprs]
    tr = _Translator(symbols)
    return [tr(sp.sympify(e)) for e in exprs]


def _check_plant(plant: SymbolicPlant) -> None:
    if not isinstance(plant, SymbolicPlant):
        raise ModelError(f"expected a SymbolicPlant, found {type(plant).__name__}")


def plant_function(plant: SymbolicPlant, *, parameters_as_input: bool = False) -> casadi.Function:
    """The plant's right-hand side ``f(x, u, d) -> xdot`` as a CasADi function.

    Parameters
    ----------
    plant : SymbolicPlant
    parameters_as_input : bool, default False
        False: the parameter values are substituted (``plant.subs_values``).
        True: the function takes a fourth input ``p`` (one entry per parameter, in the order of
        ``plant.parameters.symbols``, SI units), e.g. for Monte-Carlo runs over parameters.

    Returns
    -------
    casadi.Function
        ``f(x[n], u[1], d[n_d]) -> xdot[n]`` (or ``f(x, u, d, p[n_p])``), an SX function named
        ``f_<plant name>``. Units are those of ``plant.state_units`` per second.
    """
    _check_plant(plant)
    x = casadi.SX.sym("x", plant.n)
    u = casadi.SX.sym("u", 1)
    d = casadi.SX.sym("d", len(plant.disturbances))
    symbols = dict(zip(plant.states, casadi.vertsplit(x), strict=True))
    symbols[plant.input] = u
    symbols.update(zip(plant.disturbances, casadi.vertsplit(d), strict=True))
    inputs, names = [x, u, d], ["x", "u", "d"]
    if parameters_as_input:
        psyms = plant.parameters.symbols
        p = casadi.SX.sym("p", len(psyms))
        symbols.update(zip(psyms, casadi.vertsplit(p), strict=True))
        inputs.append(p)
        names.append("p")
        dyn = plant.dynamics
    else:
        dyn = plant.subs_values(plant.dynamics)
    xdot = casadi.vertcat(*to_casadi(list(dyn), symbols))
    return casadi.Function(f"f_{c_name(plant.name)}", inputs, [xdot], names, ["xdot"])


def output_function(plant: SymbolicPlant) -> casadi.Function:
    """The measured outputs ``h(x) -> y`` (order of ``plant.output_names``), values substituted.

    Parameters
    ----------
    plant : SymbolicPlant
        The plant; its outputs are functions of the state.

    Returns
    -------
    casadi.Function
        ``h(x[n]) -> y[n_y]``, an SX function named ``h_<plant name>``; units those of the
        outputs.

    Raises
    ------
    ModelError
        ``plant`` is not a :class:`SymbolicPlant`, or an output has a term without CasADi
        translation.
    """
    _check_plant(plant)
    x = casadi.SX.sym("x", plant.n)
    symbols = dict(zip(plant.states, casadi.vertsplit(x), strict=True))
    y = casadi.vertcat(*to_casadi([plant.subs_values(e) for _, e in plant.outputs], symbols))
    return casadi.Function(f"h_{c_name(plant.name)}", [x], [y], ["x"], ["y"])


def c_name(name: str) -> str:
    """A CasADi function name (a C identifier without ``__``) made from ``name``."""
    out = re.sub(r"[^0-9A-Za-z]+", "_", name).strip("_")
    return out if out and out[0].isalpha() else f"f_{out}".rstrip("_")

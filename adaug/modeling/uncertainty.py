"""Matched and unmatched uncertainties (eqs. (4)-(6)) of a plant against its linear model."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import sympy as sp

from adaug.errors import DimensionError, RelativeDegreeError
from adaug.modeling.linear_normal_form import LinearNormalForm, linear_coefficients
from adaug.modeling.normal_form import NormalForm
from adaug.modeling.symbolic import MAX_OPS, tidy


@dataclass(frozen=True)
class Uncertainties:
    """``Delta_1`` (eq. (5)), ``Delta_2`` (eq. (6)) and ``dh/du`` of a plant against a model.

    All expressions are in the plant's normal coordinates ``xi`` (length r), ``z1`` (the
    ``m - r`` internal coordinates the model represents, paired with the model's ``z_l``),
    ``z2`` (the ``n - m`` unmodelled ones) and the input ``u``. Made by
    :func:`uncertainties`.

    Parameters
    ----------
    truth : NormalForm
        The plant in normal form (1); its parameter values are used by :meth:`numeric`.
    xi : tuple of sympy.Symbol, length r
        The output and its derivatives ``xi`` (the plant's ``xi_symbols``).
    z1 : tuple of sympy.Symbol, length m - r
        The internal coordinates that the model's ``z_l`` represent (eq. (4)).
    z2 : tuple of sympy.Symbol, length n - m
        The unmodelled internal coordinates (eq. (4)).
    u : sympy.Symbol
        The plant input.
    b : sympy.Expr
        The model's ``b`` (eq. (3)).
    delta1 : sympy.Expr
        ``Delta_1 = (h - h0^T z1 - a^T xi - b u) / b`` (eq. (5)), in units of ``u``: the
        matched uncertainty that the NN approximates (eq. (18)).
    delta2 : sympy.ImmutableMatrix, shape (m - r, 1)
        ``Delta_2 = f_1(z1, z2, xi) - F0 z1 - G0 xi`` (eq. (6), with the model's ``G0``; the
        paper's ``g0 y`` when ``G0 = g0 c_m^T``): the unmatched uncertainty of
        Assumption 3.
    dh_du : sympy.Expr
        ``dh/du`` of the plant (condition (17) compares it with ``b``).
    f2 : sympy.ImmutableMatrix, shape (n - m, 1)
        Unmodelled internal dynamics ``z2' = f_2(z1, z2, xi)`` (Assumption 1).
    """

    truth: NormalForm
    xi: tuple[sp.Symbol, ...]
    z1: tuple[sp.Symbol, ...]
    z2: tuple[sp.Symbol, ...]
    u: sp.Symbol
    b: sp.Expr
    delta1: sp.Expr
    delta2: sp.ImmutableMatrix
    dh_du: sp.Expr
    f2: sp.ImmutableMatrix

    @property
    def variables(self) -> tuple[sp.Symbol, ...]:
        """``(xi..., z1..., z2..., u)``: the argument order of the numeric callables."""
        return self.xi + self.z1 + self.z2 + (self.u,)

    def _fn(self, expr) -> Callable[..., np.ndarray]:
        e = self.truth.plant.subs_values(expr)
        return sp.lambdify(list(self.variables), e, modules="numpy")

    def numeric(self) -> dict[str, Callable[..., np.ndarray]]:
        """NumPy callables of the uncertainties, with the plant's parameter values.

        Returns
        -------
        dict of str to callable
            Keys ``"delta1"``, ``"delta2"`` (returns a list of ``m - r`` values), ``"dh_du"``
            and ``"f2"`` (a list of ``n - m``). Each takes the :attr:`variables`
            ``(xi_1, ..., z1..., z2..., u)`` as separate arguments and is vectorised over
            arrays.
        """
        return {
            "delta1": self._fn(self.delta1),
            "delta2": self._fn(list(self.delta2)),
            "dh_du": self._fn(self.dh_du),
            "f2": self._fn(list(self.f2)),
        }


def _model_coefficients(model: NormalForm | LinearNormalForm):
    if isinstance(model, NormalForm):
        c = linear_coefficients(model)
        return c["a"], c["b"][0, 0], c["h0"], c["F0"], c["G0"], model.r
    return (sp.Matrix(model.a), sp.Float(model.b), sp.Matrix(model.h0),
            sp.Matrix(model.F0) if model.F0.size else sp.zeros(0, 0),
            sp.Matrix(model.G0) if model.G0.size else sp.zeros(0, model.r), model.r)


def uncertainties(truth: NormalForm, model: NormalForm | LinearNormalForm,
                  modelled: Sequence[int] | None = None, *, simplify: bool = True
                  ) -> Uncertainties:
    """Derive ``Delta_1``, ``Delta_2`` (eqs. (5), (6)) and ``dh/du``.

    The plant (1) is written against its linear model (3) as in eq. (4): ``xi`` is shared, the
    model's internal states ``z_l`` are paired with the plant's ``z1`` and the rest of the
    plant's internal coordinates are ``z2``. The results feed the checks of Assumptions 1-3
    and of condition (17) in :mod:`adaug.verify`.

    Parameters
    ----------
    truth : NormalForm
        The (nonlinear) plant in normal form (1).
    model : NormalForm or LinearNormalForm
        The linear plant model in normal form (3): a symbolic normal form that is linear
        (coefficients kept as expressions) or a numeric :class:`LinearNormalForm`. It must
        have the plant's relative degree and at most its order.
    modelled : sequence of int, optional
        Indices (0-based) of the plant's internal coordinates that the model's ``z_l``
        represent, in the model's order (``z1`` of eq. (4)); default: the first ``m - r``.
    simplify : bool, default True
        Cancel common factors in the results (skipped for very large expressions).

    Returns
    -------
    Uncertainties
        ``Delta_1``, ``Delta_2``, ``dh/du`` and ``f_2`` as expressions in ``(xi, z1, z2, u)``.

    Raises
    ------
    RelativeDegreeError
        When model and plant have different relative degrees (the paper requires equal ones).
    DimensionError
        When the model has more internal states than the plant, or ``modelled`` has the wrong
        length or repeats / exceeds indices.
    NormalFormError
        When a symbolic ``model`` is not linear.

    Examples
    --------
    A mass on a spring with Coulomb friction, ``m x'' + k x + f_c tanh(x' / 1e-3) = u``,
    against its frictionless linearisation: ``Delta_1`` is the friction (in units of ``u``),
    ``-f_c tanh(xi_2 / 1e-3)``, whatever ``xi_1`` and ``u``.

    >>> import sympy as sp
    >>> from adaug.modeling import (LinearNormalForm, Parameter, ParameterSet, from_mechanical,
    ...                             linearize, normal_form, uncertainties)
    >>> x, v, a, u = sp.symbols("x v a u")
    >>> m, k, f_c = sp.symbols("m k f_c", positive=True)
    >>> par = ParameterSet.of([Parameter(m, 2.0, "kg", "assumed"),
    ...                        Parameter(k, 8.0, "N/m", "assumed"),
    ...                        Parameter(f_c, 0.3, "N", "assumed")])
    >>> plant = from_mechanical(
    ...     "mass with friction", q=(x,), qd=(v,), qdd=(a,), input=u, input_unit="N",
    ...     equations=[m * a + k * x + f_c * sp.tanh(v / 1e-3) - u], q_units=("m",),
    ...     outputs=[("x", x)], regulated="x", parameters=par)
    >>> lin = linearize(plant.with_values(f_c=0.0))
    >>> model = LinearNormalForm.from_statespace(lin.A, lin.B[:, 0], lin.C[0])
    >>> unc = uncertainties(normal_form(plant), model)
    >>> unc.variables
    (xi1, xi2, u)
    >>> delta1 = unc.numeric()["delta1"]
    >>> round(float(delta1(0.0, 0.5, 0.0)), 6), round(float(delta1(0.3, -0.5, 1.0)), 6)
    (-0.3, 0.3)
    >>> unc.dh_du, model.b          # condition (17): same sign, |dh/du| / 2 < |b| < inf
    (1/m, 0.5)
    """
    a, b, h0, F0, G0, r = _model_coefficients(model)
    if r != truth.r:
        raise RelativeDegreeError(
            f"the linear model has relative degree {r} but the plant output has {truth.r}; the "
            "paper (after eq. (2)) requires the model to have the plant's relative degree"
        )
    q = h0.shape[0]
    nz = len(truth.z_symbols)
    if q > nz:
        raise DimensionError(
            f"the model has {q} internal states but the plant only {nz}; the model order m "
            "cannot exceed the plant order n"
        )
    idx = list(range(q)) if modelled is None else [int(i) for i in modelled]
    if len(idx) != q or len(set(idx)) != q or any(not 0 <= i < nz for i in idx):
        raise DimensionError(
            f"modelled must list {q} distinct indices in 0..{nz - 1} (the plant internal "
            f"coordinates that the model's z_l represent), got {list(modelled or [])}"
        )
    z1 = tuple(truth.z_symbols[i] for i in idx)
    z2 = tuple(s for i, s in enumerate(truth.z_symbols) if i not in idx)
    xi = sp.Matrix(truth.xi_symbols)
    u = truth.plant.input
    post = (lambda e: tidy(e, max_ops=MAX_OPS)) if simplify else (lambda e: e)
    z1m = sp.Matrix(z1)
    lin = (h0.T * z1m)[0] if q else sp.Integer(0)
    d1 = post((truth.h - lin - (a.T * xi)[0] - b * u) / b)
    f_all = truth.internal
    f1 = sp.Matrix([f_all[i] for i in idx])
    d2 = (f1 - F0 * z1m - G0 * xi).applyfunc(post) if q else sp.zeros(0, 1)
    f2 = sp.ImmutableMatrix([f_all[i] for i in range(nz) if i not in idx])
    return Uncertainties(truth=truth, xi=truth.xi_symbols, z1=z1, z2=z2, u=u, b=b, delta1=d1,
                         delta2=sp.ImmutableMatrix(d2), dh_du=post(sp.diff(truth.h, u)),
                         f2=f2 if nz - q else sp.ImmutableMatrix(sp.zeros(0, 1)))

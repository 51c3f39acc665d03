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
    ``z2`` (the ``n - m`` unmodelled ones) and the input ``u``.

    Attributes
    ----------
    truth : NormalForm
    xi, z1, z2 : tuples of sympy.Symbol
    u : sympy.Symbol
    b : sympy.Expr
        The model's ``b`` (eq. (3)).
    delta1 : sympy.Expr
        ``(h - h0^T z1 - a^T xi - b u) / b``.
    delta2 : sympy.ImmutableMatrix, shape (m - r, 1)
        ``f_1(z1, z2, xi) - F0 z1 - G0 xi``.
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
        """NumPy callables ``f(xi_1, ..., z1_.., z2_.., u)`` (vectorised over arrays).

        Keys ``delta1``, ``delta2`` (returns a list of m - r arrays), ``dh_du``, ``f2``.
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

    Parameters
    ----------
    truth : NormalForm
        The (nonlinear) plant in normal form (1).
    model : NormalForm (linear, symbolic) or LinearNormalForm (numeric)
        The linear plant model in normal form (3); it must have the same relative degree.
    modelled : sequence of int, optional
        Indices (0-based) of the plant's internal coordinates that the model's ``z_l``
        represent, in the model's order (``z1`` of eq. (4)); default: the first ``m - r``.

    Raises
    ------
    RelativeDegreeError
        When model and plant have different relative degrees (the paper requires equal ones).
    DimensionError
        When ``modelled`` has the wrong length or repeats / exceeds indices.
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

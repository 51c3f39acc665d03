"""Matched and unmatched uncertainties (eqs. (4)-(6)) of a plant against its linear model."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import sympy as sp

from adaug.errors import (
    AdaugError,
    DimensionError,
    ModelError,
    NormalFormError,
    RelativeDegreeError,
)
from adaug.modeling.linear import linearize
from adaug.modeling.linear_normal_form import LinearNormalForm, linear_coefficients
from adaug.modeling.normal_form import NormalForm
from adaug.modeling.plant import SymbolicPlant
from adaug.modeling.symbolic import MAX_OPS, is_identically_zero, tidy

#: the model is the plant's linearisation (in other coordinates) when the similarity equations
#: between them hold to this, relative to the size of their terms
SIMILARITY_RTOL = 1e-7
#: entries of a derived coordinate map below this fraction of its largest are rounding: zero
MAP_ZERO = 1e-12


@dataclass(frozen=True)
class Uncertainties:
    """``Delta_1`` (eq. (5)), ``Delta_2`` (eq. (6)) and ``dh/du`` of a plant against a model.

    All expressions are in the plant's normal coordinates ``xi`` (length r), ``z1`` (the
    ``m - r`` internal coordinates the model represents, in the model's coordinates ``z_l``),
    ``z2`` (the ``n - m`` unmodelled ones) and the input ``u``. Made by
    :func:`uncertainties`.

    Parameters
    ----------
    truth : NormalForm
        The plant in normal form (1), in the internal coordinates ``(z1, z2)`` (its maps to
        and from the states included); its parameter values are used by :meth:`numeric`.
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
    pairing : str, default ""
        How ``z1`` was paired with the model's ``z_l`` (:func:`uncertainties`).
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
    pairing: str = ""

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
                  modelled: Sequence[int] | None = None, *, internal_map=None,
                  linear_plant: SymbolicPlant | None = None, simplify: bool = True
                  ) -> Uncertainties:
    """Derive ``Delta_1``, ``Delta_2`` (eqs. (5), (6)) and ``dh/du``.

    The plant (1) is written against its linear model (3) as in eq. (4): ``xi`` is shared
    (the output and its derivatives need no coordinates), the model's internal states ``z_l``
    are paired with internal coordinates ``z1`` of the plant, the rest of the plant's internal
    coordinates are ``z2``. ``z1`` must be the plant's coordinates *in the model's
    coordinates*, or ``Delta_1`` and ``Delta_2`` measure the mismatch of two coordinate
    systems instead of the model's error. The pairing is, in this order:

    1. ``modelled`` given: the plant's internal coordinates of those indices are the model's.
    2. ``internal_map`` given: ``z_l = K x``, linear functions of the plant's states.
    3. ``linear_plant`` given: the model is that plant's linearisation at the origin in other
       coordinates; the similarity between them is solved for (below).
    4. The model's coordinates are the plant's states (a symbolic normal form of a plant with
       the same states, or a :class:`LinearNormalForm` whose ``x_names`` are the plant's
       states, as :meth:`LinearNormalForm.from_normal_form` makes them): ``z_l`` as those
       functions of the states.
    5. Otherwise (a model from a transfer function, whose coordinates are its own) the model
       must be the plant's own linearisation at the origin, of the plant's order: ``xi``
       matched, the similarity ``z_l = S_xi xi + S_z z`` that carries the linearisation in
       normal coordinates into the model is unique for a minimal linearisation, and is solved
       from ``S A_plant = A_model S``, ``S b_plant = b_model`` (linear equations; ``S_z``
       intertwines the two zero dynamics). When they hold only to more than
       ``SIMILARITY_RTOL`` (the model is of another plant, or reduced), the pairing cannot be
       derived and the call is refused: build the model from the physics
       (``LinearNormalForm.from_normal_form(normal_form(symbolic_linearization(plant)))``),
       or give 1-3.

    In 2-5 the plant's normal form is rewritten in the internal coordinates
    ``z1 = W xi + V z`` (:meth:`NormalForm.with_internal_coordinates`; exact when the map is
    linear in the plant's normal coordinates, else to first order at the origin), named
    ``zl1, zl2, ...``; a model of lower order keeps the plant coordinates that complete the
    map to a change of coordinates as ``z2``. The results feed the checks of Assumptions 1-3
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
        represent, in the model's order (``z1`` of eq. (4)), as they are.
    internal_map : array_like of shape (m - r, n), or sequence of sympy.Expr, optional
        The model's ``z_l`` as linear functions of the plant's states: the rows ``K`` of
        ``z_l = K x`` (states in the plant's order) or the expressions.
    linear_plant : SymbolicPlant, optional
        The plant the model is the linearisation of (same states as ``truth``), e.g.
        ``plant.with_values(f_c=0.0)`` when the model was made without friction.
    simplify : bool, default True
        Cancel common factors in the results (skipped for very large expressions).

    Returns
    -------
    Uncertainties
        ``Delta_1``, ``Delta_2``, ``dh/du`` and ``f_2`` as expressions in ``(xi, z1, z2, u)``;
        ``pairing`` says how ``z1`` was found.

    Raises
    ------
    RelativeDegreeError
        When model and plant have different relative degrees (the paper requires equal ones).
    DimensionError
        When the model has more internal states than the plant, ``modelled`` has the wrong
        length or repeats / exceeds indices, both ``modelled`` and ``internal_map`` are
        given, ``internal_map`` has the wrong shape or ``linear_plant`` other states.
    ModelError
        When the pairing cannot be derived (the message says which constructor or argument
        to use), or ``linear_plant`` (or the plant) has no equilibrium at the origin.
    NormalFormError
        When a symbolic ``model`` is not linear, ``internal_map`` is not linear in the states,
        or the model's internal coordinates would see the input (``K b != 0``).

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
    if modelled is not None and internal_map is not None:
        raise DimensionError("give modelled= (indices of the plant's internal coordinates) or "
                             "internal_map= (z_l as functions of the states), not both")
    if q == 0:
        idx, pairing = [], "the model has no internal states (every plant one is in z2)"
    elif modelled is not None:
        idx = [int(i) for i in modelled]
        if len(idx) != q or len(set(idx)) != q or any(not 0 <= i < nz for i in idx):
            raise DimensionError(
                f"modelled must list {q} distinct indices in 0..{nz - 1} (the plant internal "
                f"coordinates that the model's z_l represent), got {list(modelled)}"
            )
        pairing = f"given: the plant's {[str(truth.z_symbols[i]) for i in idx]} are the model's"
    else:
        truth, pairing = _paired_truth(truth, model, q, internal_map, linear_plant)
        idx = list(range(q))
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
                         f2=f2 if nz - q else sp.ImmutableMatrix(sp.zeros(0, 1)),
                         pairing=pairing)


# pairing the model's internal coordinates with the plant's ----------------------------------
def _state_jacobian(plant: SymbolicPlant, exprs) -> np.ndarray:
    """``d exprs / dx`` at the origin, parameter values substituted."""
    J = sp.Matrix([plant.subs_values(e) for e in exprs]).jacobian(sp.Matrix(plant.states))
    return np.array(J.xreplace({x: 0 for x in plant.states}).evalf(), dtype=float).reshape(
        len(exprs), plant.n)


def _paired_truth(truth: NormalForm, model, q: int, internal_map, linear_plant
                  ) -> tuple[NormalForm, str]:
    """The plant's normal form with its first ``q`` internal coordinates the model's."""
    plant = truth.plant
    states = tuple(str(s) for s in plant.states)
    if internal_map is not None:
        return _paired_from_rows(truth, _rows_of(plant, internal_map, q),
                                 "given: internal_map (z_l as functions of the states)")
    if linear_plant is not None:
        K, how = _similarity_rows(truth, model, q, linear_plant)
        return _paired_from_rows(truth, K, how)
    if isinstance(model, NormalForm) and tuple(model.plant.states) == tuple(plant.states):
        same = all(is_identically_zero(zm - zt) for zm, zt in zip(model.z_map, truth.z_map))
        if same and len(model.z_map) == len(truth.z_map):
            return truth, "the model's internal coordinates are the plant's (same maps)"
        K = _state_jacobian(model.plant, model.z_map)
        return _paired_from_rows(truth, K, "the model's z_l as the same functions of the "
                                           "states (its normal form's z_map)")
    if isinstance(model, LinearNormalForm) and model.T is not None and model.x_names == states:
        return _paired_from_rows(truth, model.T[model.r:, :],
                                 "the model's coordinates are the plant's states (its T)")
    if isinstance(model, NormalForm):
        raise ModelError(
            f"the model's {q} internal coordinates {list(model.z_symbols)} are functions of "
            f"the states {list(model.plant.states)}, not of the plant's {list(plant.states)}, "
            "so which plant coordinates they are cannot be derived; pass modelled=[...] "
            f"(indices into the plant's {list(truth.z_symbols)} = {list(truth.z_map)}) or "
            "internal_map=[...] (z_l as linear functions of the plant's states)")
    K, how = _similarity_rows(truth, model, q, plant)
    return _paired_from_rows(truth, K, how)


def _rows_of(plant: SymbolicPlant, internal_map, q: int) -> np.ndarray:
    """``K`` of ``z_l = K x`` from rows or from expressions linear in the states."""
    try:
        K = np.asarray(internal_map, dtype=float)
    except (TypeError, ValueError):
        K = None
    if K is None:
        exprs = [plant.subs_values(sp.sympify(e)) for e in internal_map]
        if len(exprs) != q:
            raise DimensionError(f"internal_map must give the model's {q} internal states; "
                                 f"found {len(exprs)} expressions")
        K = _state_jacobian(plant, exprs)
        X = sp.Matrix(plant.states)
        for e, row in zip(exprs, K, strict=True):
            if not is_identically_zero(e - (sp.Matrix([row.tolist()]) * X)[0]):
                raise NormalFormError(
                    f"internal_map entry {e} is not linear in the states {list(plant.states)} "
                    "(a linear model's coordinates are); for nonlinear internal coordinates "
                    "build the plant's normal form with them, normal_form(plant, z=[...]), and "
                    "pass modelled=[their indices]")
        return K
    if K.shape != (q, plant.n) or not np.all(np.isfinite(K)):
        raise DimensionError(f"internal_map must have shape ({q}, {plant.n}) (z_l = K x, the "
                             f"states in the order {list(plant.states)}); found {K.shape}")
    return K


def _paired_from_rows(truth: NormalForm, K: np.ndarray, how: str) -> tuple[NormalForm, str]:
    """Rewrite ``truth`` with internal coordinates ``z_l = K x`` (then the unpaired rest)."""
    plant, r = truth.plant, truth.r
    q, nz = K.shape[0], len(truth.z_symbols)
    J = _state_jacobian(plant, truth.xi_map + truth.z_map)
    X = np.linalg.solve(J.T, K.T).T  # z_l = X (xi, z) to first order at the origin
    X[np.abs(X) <= MAP_ZERO * np.abs(X).max(initial=0.0)] = 0.0
    scale = max(float(np.abs(X).max(initial=0.0)), np.finfo(float).tiny)
    if np.abs(X[:, r - 1]).max() > 1e-9 * scale:
        raise NormalFormError(
            f"the model's internal coordinates z_l = K x (K = {np.round(K, 6).tolist()}) involve "
            f"xi_{r} = y^({r - 1}) (weights {X[:, r - 1]}): their derivative would see the input, "
            "so they are not internal coordinates of the plant (K b != 0 at the origin); check "
            "the map (or the model's input)")
    X[:, r - 1] = 0.0
    V1 = X[:, r:]
    comp = _completion(V1)
    V = np.vstack([V1, np.eye(nz)[comp]])
    W = np.vstack([X[:, :r], np.zeros((len(comp), r))])
    if not W.any() and np.array_equal(V, np.eye(nz)):
        return truth, how + "; they are the plant's own internal coordinates"
    # exact when K x, composed with the inverse map, is linear in (xi, z)
    comp_expr = [sum((float(k) * e for k, e in zip(row, truth.inverse, strict=True)
                      if k != 0), sp.Integer(0)) for row in K]
    coords = list(truth.coordinates)
    exact = all(is_identically_zero(sp.diff(plant.subs_values(e), v, w))
                for e in comp_expr for v in coords for w in coords)
    names = [f"zl{i + 1}" for i in range(q)]
    taken = {str(truth.z_symbols[j]) for j in comp}
    names = [nm if nm not in taken else f"{nm}_m" for nm in names]
    names += [str(truth.z_symbols[j]) for j in comp]
    nf = truth.with_internal_coordinates(W, V, names)
    kept = (f"; the plant's {[str(truth.z_symbols[j]) for j in comp]} complete them (z2)"
            if comp else "")
    return nf, (how + ("" if exact else ", to first order at the origin") + kept)


def _completion(V1: np.ndarray) -> list[int]:
    """Indices of unit rows that complete the rows ``V1`` (q, nz) to an invertible matrix."""
    q, nz = V1.shape
    chosen: list[int] = []
    rows = V1.copy()
    for _ in range(nz - q):
        best, best_s = None, -1.0
        for j in range(nz):
            if j in chosen:
                continue
            M = np.vstack([rows, np.eye(nz)[j]])
            s = np.linalg.svd(M / np.linalg.norm(M, axis=1, keepdims=True), compute_uv=False)
            if s[-1] > best_s:
                best, best_s = j, float(s[-1])
        chosen.append(best)
        rows = np.vstack([rows, np.eye(nz)[best]])
    sv = np.linalg.svd(rows, compute_uv=False) if nz else np.ones(1)
    if nz and not sv[-1] > 1e-10 * sv[0]:
        raise NormalFormError(
            f"the model's internal coordinates (weights {np.round(V1, 6).tolist()} of the "
            "plant's) are not independent: they are not a change of the plant's internal "
            "coordinates")
    return sorted(chosen)


def _similarity_rows(truth: NormalForm, model, q: int, source: SymbolicPlant
                     ) -> tuple[np.ndarray, str]:
    """``K`` of ``z_l = K x`` from the similarity between ``source``'s linearisation and the
    model (module function :func:`uncertainties`, step 5)."""
    plant, r = truth.plant, truth.r
    nz = len(truth.z_symbols)
    how = ("are those of a transfer function (it has no states of its own)"
           if getattr(model, "T", None) is None else
           f"{list(model.x_names)} are not the plant's states {[str(s) for s in plant.states]}")
    fix = ("build the model from the physics, LinearNormalForm.from_normal_form(normal_form("
           "symbolic_linearization(plant))) (of plant.with_values(...) for a model with other "
           "values), whose coordinates are the plant's states; or pass linear_plant= (the plant "
           "the model linearises), modelled=[...] (which of the plant's internal coordinates "
           f"{[str(s) for s in truth.z_symbols]} = {list(truth.z_map)} the model's stand for) or "
           "internal_map=[z_l as linear functions of the states]. verify_design takes the result "
           "as uncertainties=...")
    if q < nz:
        raise ModelError(
            f"the model has {q} internal states and the plant {nz}, and the model's coordinates "
            f"{how}: a reduced model's internal states are not the plant's, so which plant "
            f"coordinates they stand for cannot be derived. Either {fix}")
    if tuple(map(str, source.states)) != tuple(map(str, plant.states)):
        raise DimensionError(f"linear_plant must have the plant's states {list(plant.states)}; "
                             f"found {list(source.states)}")
    try:
        lin = linearize(source)
    except AdaugError as exc:
        raise ModelError(f"the model's internal coordinates are derived from the linearisation "
                         f"of {source.name!r} at the origin, which fails: {exc}") from exc
    A, bvec = lin.A, lin.B[:, 0]
    c = lin.C[lin.output_names.index(truth.rd.output)]
    rows = [c]
    for _ in range(r - 1):
        rows.append(rows[-1] @ A)
    TL = np.vstack(rows + [_state_jacobian(plant, truth.z_map)])
    An = np.linalg.solve(TL.T, (TL @ A).T).T
    bn = TL @ bvec
    Am = model.A if isinstance(model, LinearNormalForm) else None
    if Am is None:  # a symbolic model with other states: its numeric coefficients
        Am = LinearNormalForm.from_normal_form(model).A
    F0, G0, h0, a = Am[r:, r:], Am[r:, :r], Am[r - 1, r:], Am[r - 1, :r]
    n = r + nz
    # unknown X (q, n), row-major: X An - F0 X = [G0 0], h0^T X = An[r-1] - [a 0], X bn = 0
    I_q, I_n = np.eye(q), np.eye(n)
    M = np.vstack([np.kron(I_q, An.T) - np.kron(F0, I_n), np.kron(h0.reshape(1, -1), I_n),
                   np.kron(I_q, bn.reshape(1, -1))])
    rhs = np.concatenate([np.hstack([G0, np.zeros((q, nz))]).ravel(),
                          An[r - 1] - np.concatenate([a, np.zeros(nz)]), np.zeros(q)])
    norms = np.maximum(np.linalg.norm(M, axis=1), np.finfo(float).tiny)
    Me, re_ = M / norms[:, None], rhs / norms
    x, *_ = np.linalg.lstsq(Me, re_, rcond=None)
    sv = np.linalg.svd(Me, compute_uv=False)
    # normwise backward error of the row-equilibrated equations (rows whose terms vanish
    # would make an elementwise one 0/0)
    res = float(np.linalg.norm(Me @ x - re_) / max(
        sv[0] * np.linalg.norm(x) + np.linalg.norm(re_), np.finfo(float).tiny))
    b_res = abs(bn[r - 1] - float(model.b if isinstance(model, LinearNormalForm) else
                                  Am.shape[0] and LinearNormalForm.from_normal_form(model).b))
    b_res /= max(abs(bn[r - 1]), np.finfo(float).tiny)
    res = max(res, b_res)
    if res > SIMILARITY_RTOL:
        raise ModelError(
            f"the model's {q} internal states cannot be paired with the plant's: the model is "
            f"not the linearisation of {source.name!r} at the origin in other coordinates (the "
            f"similarity equations hold only to {res:.1e} relative, > {SIMILARITY_RTOL:g}), and "
            f"its coordinates {how}. Either {fix}")
    if not sv[-1] > 1e-10 * sv[0]:
        raise ModelError(
            f"the linearisation of {source.name!r} is not minimal (a mode cancels between its "
            "poles and zeros), so the model determines no unique map of the internal "
            f"coordinates. Either {fix}")
    return x.reshape(q, n) @ TL, (f"derived: the model is the linearisation of {source.name!r}"
                                  f" at the origin (similarity residual {res:.1e})")

"""Relative degree of the regulated output, by Lie derivatives (eq. (1))."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import sympy as sp

from adaug.errors import RelativeDegreeError
from adaug.modeling.plant import SymbolicPlant
from adaug.modeling.symbolic import is_identically_zero, tidy


def time_derivative(plant: SymbolicPlant, phi: sp.Expr, *, with_disturbance: bool = False
                    ) -> sp.Expr:
    """``d phi / dt = grad(phi) . f(x, u, d)`` along the plant (``d = 0`` unless asked)."""
    f = plant.dynamics
    if not with_disturbance and plant.disturbances:
        f = f.xreplace({d: 0 for d in plant.disturbances})
    return sum((sp.diff(phi, x) * fx for x, fx in zip(plant.states, f, strict=True)),
               sp.Integer(0))


@dataclass(frozen=True)
class RelativeDegree:
    """The relative degree ``r`` of an output and the Lie derivatives that define it.

    Attributes
    ----------
    r : int
        Relative degree: ``y^(k)`` is free of ``u`` for ``k < r`` and ``d y^(r)/du`` is not
        identically zero.
    derivatives : tuple of sympy.Expr, length r
        ``y, y', ..., y^(r-1)`` as functions of the state (the coordinates ``xi`` of eq. (1)).
    h : sympy.Expr
        ``y^(r) = h(x, u)`` (the last line of eq. (1), in original coordinates).
    input_coefficient : sympy.Expr
        ``dh/du``; the relative degree holds where it does not vanish.
    is_global : bool
        True when ``dh/du`` is a non-zero constant (with the parameter values): the relative
        degree is then strong and global.
    """

    output: str
    r: int
    derivatives: tuple[sp.Expr, ...]
    h: sp.Expr
    input_coefficient: sp.Expr
    is_global: bool

    def coefficient_range(self, plant: SymbolicPlant, bounds: Mapping[str, tuple[float, float]],
                          *, samples: int = 2000, seed: int = 0) -> tuple[float, float]:
        """Sampled ``(min, max)`` of ``dh/du`` over a box of states (and ``u``).

        ``bounds`` maps state names (and the input name) to ``(lo, hi)``; unnamed ones are 0.
        Sampling is evidence, not proof: the rigorous interval check is in
        :mod:`adaug.verify`.
        """
        syms = [*plant.states, plant.input]
        names = [str(s) for s in syms]
        unknown = sorted(set(bounds) - set(names))
        if unknown:
            raise RelativeDegreeError(
                f"bounds name unknown variables {unknown}; use state or input names {names}"
            )
        fn = sp.lambdify(syms, plant.subs_values(self.input_coefficient), modules="numpy")
        rng = np.random.default_rng(seed)
        cols = []
        for nm in names:
            lo, hi = bounds.get(nm, (0.0, 0.0))
            if not lo <= hi:
                raise RelativeDegreeError(f"bound for {nm} has lo > hi: ({lo}, {hi})")
            cols.append(rng.uniform(lo, hi, samples))
        vals = np.broadcast_to(np.asarray(fn(*cols), dtype=float), (samples,))
        return float(vals.min()), float(vals.max())

    def check_region(self, plant: SymbolicPlant, bounds: Mapping[str, tuple[float, float]],
                     **kw) -> tuple[float, float]:
        """Raise :class:`RelativeDegreeError` when ``dh/du`` changes sign or vanishes on the box."""
        lo, hi = self.coefficient_range(plant, bounds, **kw)
        if not (lo > 0 or hi < 0):
            raise RelativeDegreeError(
                f"relative degree {self.r} of {self.output!r} is not defined on the region "
                f"{dict(bounds)}: the input coefficient dh/du = {self.input_coefficient} takes "
                f"values in [{lo:.3g}, {hi:.3g}], which contains 0; shrink the region"
            )
        return lo, hi


def relative_degree(plant: SymbolicPlant, output: str | None = None, x0=None,
                    u0: float = 0.0) -> RelativeDegree:
    """Relative degree of a plant output by repeated Lie derivatives (``d = 0``).

    Parameters
    ----------
    plant : SymbolicPlant
    output : str, optional
        Output name (default: the regulated output).
    x0, u0 : the operating point at which ``dh/du`` must not vanish (default: origin, 0).

    Raises
    ------
    RelativeDegreeError
        When no derivative up to order ``n`` depends on ``u`` (infinite relative degree), or
        when ``dh/du`` vanishes at the operating point (relative degree not defined there).
    """
    name = plant.regulated if output is None else output
    phi = plant.output(name)
    derivs: list[sp.Expr] = []
    for k in range(1, plant.n + 1):
        derivs.append(phi)
        nxt = time_derivative(plant, phi)
        coeff = sp.diff(nxt, plant.input)
        if not is_identically_zero(coeff):
            coeff = tidy(coeff)
            break
        phi = nxt
    else:
        raise RelativeDegreeError(
            f"output {name!r} of plant {plant.name!r} does not depend on the input {plant.input} "
            f"in its first {plant.n} derivatives: its relative degree is infinite (the input "
            "does not reach this output); choose another output or check the equations"
        )
    x0 = np.zeros(plant.n) if x0 is None else np.asarray(x0, dtype=float)
    point = {**dict(zip(plant.states, map(sp.Float, x0), strict=True)), plant.input: sp.Float(u0),
             **{d: 0 for d in plant.disturbances}}
    c0 = float(plant.subs_values(coeff).xreplace(point).evalf())
    if c0 == 0.0 or not np.isfinite(c0):
        raise RelativeDegreeError(
            f"output {name!r} of plant {plant.name!r}: dy^({k})/du = {coeff} is {c0} at the "
            f"operating point x0={x0.tolist()}, u0={u0}; the relative degree is not defined "
            "there (the input coefficient must not vanish); pick another operating point"
        )
    cnum = sp.nsimplify(plant.subs_values(coeff)) if plant.subs_values(coeff).is_number else None
    is_global = cnum is not None and cnum != 0
    return RelativeDegree(output=name, r=k, derivatives=tuple(derivs), h=nxt,
                          input_coefficient=coeff, is_global=bool(is_global))

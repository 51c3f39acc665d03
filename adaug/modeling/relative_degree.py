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

    Made by :func:`relative_degree`; the paper's ``r`` of eq. (1), which the design assumes
    known (and equal for the plant model (3)).

    Parameters
    ----------
    output : str
        Name of the plant output it belongs to.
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

        Sampling is evidence, not proof: the rigorous interval check is in
        :mod:`adaug.verify`.

        Parameters
        ----------
        plant : SymbolicPlant
            The plant this relative degree was computed for (its parameter values are used).
        bounds : mapping of str to (float, float)
            ``(lo, hi)`` by state name (and the input's name), in their units; variables not
            named are held at 0.
        samples : int, default 2000
            Number of uniform random points in the box.
        seed : int, default 0
            Seed of the random generator (the result is reproducible).

        Returns
        -------
        lo, hi : float
            Smallest and largest sampled ``dh/du`` (units of ``y^(r)`` per unit of ``u``).

        Raises
        ------
        RelativeDegreeError
            When ``bounds`` names an unknown variable or has ``lo > hi``.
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
        """Raise :class:`RelativeDegreeError` when ``dh/du`` changes sign or vanishes on the box.

        Parameters
        ----------
        plant : SymbolicPlant
            The plant this relative degree was computed for.
        bounds : mapping of str to (float, float)
            The box, as in :meth:`coefficient_range`.
        **kw
            ``samples`` and ``seed`` of :meth:`coefficient_range`.

        Returns
        -------
        lo, hi : float
            The sampled range of ``dh/du``, which does not contain 0.

        Raises
        ------
        RelativeDegreeError
            When the sampled range contains 0 (the relative degree is not defined on the
            whole box), or as :meth:`coefficient_range`.
        """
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

    ``y, y', y'', ...`` are differentiated along ``f(x, u, 0)`` until a derivative ``y^(r)``
    depends on ``u``; ``r`` is the relative degree of eq. (1), and ``dy^(r)/du`` must not
    vanish at the operating point.

    Parameters
    ----------
    plant : SymbolicPlant
        The plant.
    output : str, optional
        Output name; default (None) the regulated output.
    x0 : array_like, shape (n,), optional
        Operating point (state units) at which ``dh/du`` must not vanish; default the
        origin.
    u0 : float, default 0.0
        Input at the operating point.

    Returns
    -------
    RelativeDegree
        ``r``, the derivatives ``y, ..., y^(r-1)`` (the coordinates ``xi``), ``h = y^(r)``
        and its input coefficient ``dh/du``.

    Raises
    ------
    RelativeDegreeError
        When no derivative up to order ``n`` depends on ``u`` (infinite relative degree), or
        when ``dh/du`` vanishes at the operating point (relative degree not defined there).
    ModelError
        When the plant has no output ``output``.

    Examples
    --------
    A two-mass drive, motor ``J_m`` and load ``J_l`` coupled by a spring ``k_s``: measured
    at the motor, the torque ``u`` appears in ``y''``; measured at the load, it has to pass
    the spring, so ``r = 4`` with ``y^(4) = k_s u / (J_m J_l) + ...``.

    >>> import sympy as sp
    >>> from adaug.modeling import Parameter, ParameterSet, from_mechanical, relative_degree
    >>> tm, tl, wm, wl, am, al, u = sp.symbols("theta_m theta_l omega_m omega_l a_m a_l u")
    >>> J_m, J_l, k_s = sp.symbols("J_m J_l k_s", positive=True)
    >>> par = ParameterSet.of([Parameter(J_m, 2.0, "kg*m^2", "assumed"),
    ...                        Parameter(J_l, 1.0, "kg*m^2", "assumed"),
    ...                        Parameter(k_s, 5.0, "N*m/rad", "assumed")])
    >>> drive = from_mechanical(
    ...     "two-mass", q=(tm, tl), qd=(wm, wl), qdd=(am, al), input=u, input_unit="N*m",
    ...     equations=[J_m * am + k_s * (tm - tl) - u, J_l * al - k_s * (tm - tl)],
    ...     q_units=("rad", "rad"), outputs=[("motor", tm), ("load", tl)],
    ...     regulated="motor", parameters=par)
    >>> relative_degree(drive).r
    2
    >>> rd = relative_degree(drive, "load")
    >>> rd.r, rd.input_coefficient, rd.is_global
    (4, k_s/(J_l*J_m), True)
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

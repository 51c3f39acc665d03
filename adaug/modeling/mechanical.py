"""Plants given as second-order mechanical equations (like eqs. (27) and (41)).

The equations ``E_i(q, qd, qdd, u, d) = 0`` must be linear in the accelerations ``qdd``; they are
written ``M(q) qdd = rhs(q, qd, u, d)`` and solved for ``qdd``, giving the first-order state
``x = (q, qd)``.
"""

from __future__ import annotations

from collections.abc import Sequence

import sympy as sp

from adaug.errors import DimensionError, ModelError
from adaug.modeling.parameters import ParameterSet
from adaug.modeling.plant import MechanicalStructure, SymbolicPlant


def from_mechanical(
    name: str,
    *,
    q: Sequence[sp.Symbol],
    qd: Sequence[sp.Symbol],
    qdd: Sequence[sp.Symbol],
    equations: Sequence[sp.Expr | sp.Eq],
    input: sp.Symbol,
    input_unit: str,
    q_units: Sequence[str],
    outputs: Sequence[tuple[str, sp.Expr]],
    regulated: str,
    parameters: ParameterSet,
    disturbances: Sequence[sp.Symbol] = (),
    disturbance_units: Sequence[str] = (),
    description: str = "",
    simplify: bool = True,
) -> SymbolicPlant:
    """Build a :class:`SymbolicPlant` from equations of motion.

    Parameters
    ----------
    q, qd, qdd : sequences of sympy.Symbol, length k
        Generalized coordinates, velocities and accelerations.
    equations : sequence of k expressions (``expr = 0``) or ``sympy.Eq``
        The equations of motion, linear in ``qdd``.
    q_units : sequence of str, length k
        Units of the coordinates; velocity units are these per second.
    Others
        As in :class:`SymbolicPlant`.

    Returns
    -------
    SymbolicPlant
        States ``(q..., qd...)`` and a :class:`MechanicalStructure`.

    Raises
    ------
    DimensionError
        When the numbers of coordinates, velocities, accelerations and equations differ.
    ModelError
        When the equations are not linear in ``qdd`` or the mass matrix is singular.
    """
    q, qd, qdd = tuple(q), tuple(qd), tuple(qdd)
    k = len(q)
    if not (len(qd) == len(qdd) == len(equations) == len(q_units) == k):
        raise DimensionError(
            f"{name}: need as many velocities, accelerations, equations and units as "
            f"coordinates ({k}); got {len(qd)}, {len(qdd)}, {len(equations)}, {len(q_units)}"
        )
    residuals = [e.lhs - e.rhs if isinstance(e, sp.Eq) else sp.sympify(e) for e in equations]
    for i, r in enumerate(residuals):
        for a in qdd:
            if sp.diff(r, a, 2) != 0 or any(sp.diff(r, a, b) != 0 for b in qdd if b != a):
                raise ModelError(
                    f"{name}: equation {i + 1} is not linear in the accelerations ({a}); "
                    "write the equations of motion as M(q) qdd = rhs"
                )
    M, minus_rhs = sp.linear_eq_to_matrix(residuals, qdd)
    rhs = sp.ImmutableMatrix(minus_rhs)
    M = sp.ImmutableMatrix(M)
    det = sp.factor_terms(sp.expand(M.det()))
    if det == 0:
        raise ModelError(f"{name}: the mass matrix {M} is singular; the equations do not "
                         "determine the accelerations")
    # adjugate / determinant keeps one common, readable denominator (simplify() is far too
    # slow on friction and trigonometric terms)
    num = M.adjugate() * rhs
    acc = sp.Matrix([sp.expand(e) / det for e in num]) if simplify else M.LUsolve(rhs)
    dynamics = sp.ImmutableMatrix([*qd, *acc])
    structure = MechanicalStructure(
        q=q, qd=qd, mass_matrix=M,
        input_vector=sp.ImmutableMatrix(rhs.diff(input)),
    )
    units = tuple(q_units) + tuple(f"{u}/s" for u in q_units)
    return SymbolicPlant(
        name=name, states=q + qd, state_units=units, input=input, input_unit=input_unit,
        dynamics=dynamics, outputs=tuple(outputs), regulated=regulated, parameters=parameters,
        disturbances=tuple(disturbances), disturbance_units=tuple(disturbance_units),
        mechanical=structure, description=description,
    )

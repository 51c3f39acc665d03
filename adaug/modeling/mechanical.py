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

    The equations ``E_i(q, qd, qdd, u, d) = 0`` (like eqs. (27) and (41)) are written
    ``M(q) qdd = rhs(q, qd, u, d)`` and solved for the accelerations, giving the first-order
    plant with state ``x = (q, qd)`` and a :class:`MechanicalStructure` that records ``M`` and
    ``d rhs / du``.

    Parameters
    ----------
    name : str
        Short identifier of the plant.
    q : sequence of sympy.Symbol, length k
        Generalized coordinates.
    qd : sequence of sympy.Symbol, length k
        Generalized velocities (the symbols the equations use for ``dq/dt``).
    qdd : sequence of sympy.Symbol, length k
        Generalized accelerations; they must not appear in the result.
    equations : sequence of sympy.Expr or sympy.Eq, length k
        The equations of motion, as expressions equal to zero or as ``sympy.Eq``; linear in
        ``qdd``.
    input : sympy.Symbol
        The control input ``u``.
    input_unit : str
        Its unit.
    q_units : sequence of str, length k
        Units of the coordinates; the velocities get these units per second (``"rad/s"``).
    outputs : sequence of (str, sympy.Expr)
        Measured outputs by name, functions of ``q`` and ``qd``.
    regulated : str
        Name of the regulated output (one of ``outputs``).
    parameters : ParameterSet
        Every parameter symbol of the equations and outputs, with its value.
    disturbances : sequence of sympy.Symbol, default ()
        Exogenous inputs (``V_d`` of eq. (27)).
    disturbance_units : sequence of str, default ()
        Their units.
    description : str, default ""
        Free text.
    simplify : bool, default True
        Write the accelerations as ``adj(M) rhs / det(M)`` (one common, readable
        denominator); False: ``M.LUsolve(rhs)`` (faster for large ``k``, messier).

    Returns
    -------
    SymbolicPlant
        States ``(q..., qd...)``, dynamics ``(qd, M^-1 rhs)`` and a
        :class:`MechanicalStructure`.

    Raises
    ------
    DimensionError
        When the numbers of coordinates, velocities, accelerations, equations and units differ.
    ModelError
        When the equations are not linear in ``qdd``, the mass matrix is singular, or the
        plant is inconsistent (see :class:`SymbolicPlant`).

    Examples
    --------
    A mass-spring-damper, ``m x'' + c x' + k x = u``:

    >>> import sympy as sp
    >>> from adaug.modeling import Parameter, ParameterSet, from_mechanical
    >>> x, v, a, u = sp.symbols("x v a u")
    >>> m, c, k = sp.symbols("m c k", positive=True)
    >>> par = ParameterSet.of([Parameter(m, 1.0, "kg", "assumed"),
    ...                        Parameter(c, 2.0, "N*s/m", "assumed"),
    ...                        Parameter(k, 5.0, "N/m", "assumed")])
    >>> plant = from_mechanical("msd", q=(x,), qd=(v,), qdd=(a,),
    ...                         equations=[m * a + c * v + k * x - u], input=u,
    ...                         input_unit="N", q_units=("m",), outputs=[("x", x)],
    ...                         regulated="x", parameters=par)
    >>> plant.states, plant.state_units
    ((x, v), ('m', 'm/s'))
    >>> plant.dynamics[1]           # the acceleration, (u - c v - k x) / m
    (-c*v - k*x + u)/m
    >>> plant.mechanical.mass_matrix
    Matrix([[m]])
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

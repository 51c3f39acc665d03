"""The cart inverted pendulum (eqs. (41)-(42)) and its linear plant model (45)."""

from __future__ import annotations

import sympy as sp

from adaug.modeling.friction import stribeck, tooth_ripple
from adaug.modeling.mechanical import from_mechanical
from adaug.modeling.parameters import Parameter, ParameterSet
from adaug.modeling.plant import SymbolicPlant
from adaug.paper.parameters import cart_values

x, theta, xd, thetad, xdd, thetadd = sp.symbols("x theta xdot thetadot xddot thetaddot",
                                                real=True)
u = sp.Symbol("u", real=True)
F_d = sp.Symbol("F_d", real=True)  # disturbance force on the cart (N), for scenarios and FMUs


def _params() -> tuple[dict[str, sp.Symbol], ParameterSet]:
    vals = cart_values()
    P = {k: sp.Symbol(k, positive=True) for k in vals}
    return P, ParameterSet.of(Parameter(P[k], v, unit, src) for k, (v, unit, src) in vals.items())


def cart_plant(*, rod_inertia: bool = True, damping: bool = True, mechanism: bool = True,
               name: str = "cart-pendulum") -> SymbolicPlant:
    """Equations (41) with the motor force (42), measured ``x`` and ``theta``, regulated ``x``.

    Parameters
    ----------
    rod_inertia : ``J_p = m l_p^2 / 3`` (True) or ``J_p = 0`` (False, the model (45)).
    damping : include ``c_M``, ``c_m``.
    mechanism : include ``Psi(xdot, x)``: Stribeck friction of the cart and mesh ripple.

    The disturbance input ``F_d`` (N) is a force on the cart, added to ``F`` in (41); the paper
    applies none to the pendulum, but scenarios and FMUs take one.
    """
    P, params = _params()
    M, m, l, g, a1, a2 = (P[k] for k in ("M", "m", "l_p", "g", "a1", "a2"))
    Jp = m * l**2 / 3 if rod_inertia else 0
    cM, cm = (P["c_M"], P["c_m"]) if damping else (0, 0)
    Psi = (stribeck(xd, P["f_c"], P["f_s"], P["v_s"], P["v_eps"])
           + tooth_ripple(x, P["f_r"], P["pitch"])) if mechanism else 0
    F = a1 * u - a2 * xd
    eqs = [
        (M + m) * xdd + cM * xd + m * l * thetadd * sp.cos(theta)
        - m * l * thetad**2 * sp.sin(theta) + Psi - F - F_d,
        m * l * sp.cos(theta) * xdd + (Jp + m * l**2) * thetadd + cm * thetad
        - m * g * l * sp.sin(theta),
    ]
    return from_mechanical(
        name, q=(x, theta), qd=(xd, thetad), qdd=(xdd, thetadd), equations=eqs, input=u,
        input_unit="V", q_units=("m", "rad"), outputs=[("x", x), ("theta", theta)],
        regulated="x", parameters=params, disturbances=(F_d,), disturbance_units=("N",),
        description="cart inverted pendulum, eqs. (41)-(42)"
        + ("" if rod_inertia else ", J_p = 0") + ("" if damping else ", no damping")
        + ("" if mechanism else ", no Psi"),
    )


def paper_truth_z() -> tuple[sp.Expr, sp.Expr]:
    """Internal coordinates of eq. (43).

    ``z1 = theta``, ``z2 = xdot cos(theta)/l_p + 4/3 thetadot``.
    """
    P, _ = _params()
    return theta, xd * sp.cos(theta) / P["l_p"] + sp.Rational(4, 3) * thetad


def paper_model_z() -> tuple[sp.Expr, sp.Expr]:
    """Internal coordinates of eq. (45): ``z_l1 = theta``, ``z_l2 = xdot/l_p + thetadot``."""
    P, _ = _params()
    return theta, xd / P["l_p"] + thetad

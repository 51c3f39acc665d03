"""Smooth models of the nonlinearities the paper names but does not quantify.

The paper lists Coulomb friction, stiction and backlash (``f_ci`` in eq. (27), ``Psi`` in
eq. (41)) without values. The models here are smooth (``tanh`` instead of ``sign``) so that
the relative degree, the normal form and the generated code are well defined; the smoothing
velocity sets the width of the transition and is kept much smaller than any velocity of
interest. Parameter values live with each case (``adaug.paper.parameters``).
"""

from __future__ import annotations

import sympy as sp


def coulomb(v: sp.Expr, f_c: sp.Expr, v_eps: sp.Expr) -> sp.Expr:
    """Smoothed Coulomb friction ``f_c * tanh(v / v_eps)``.

    A smooth stand-in for ``f_c sign(v)`` (the ``f_ci`` of eq. (27)).

    Parameters
    ----------
    v : sympy.Expr
        Velocity (rad/s or m/s), usually a state symbol.
    f_c : sympy.Expr or float
        Coulomb level (N*m or N), >= 0.
    v_eps : sympy.Expr or float
        Smoothing velocity (same unit as ``v``), > 0: the friction reaches 76 % of ``f_c`` at
        ``|v| = v_eps``.

    Returns
    -------
    sympy.Expr
        The friction force or torque (unit of ``f_c``), opposing the motion when added on the
        left of ``M qdd + ... = u``.
    """
    return f_c * sp.tanh(v / v_eps)


def stribeck(v: sp.Expr, f_c: sp.Expr, f_s: sp.Expr, v_s: sp.Expr, v_eps: sp.Expr) -> sp.Expr:
    """Coulomb friction with stiction (Stribeck effect), smoothed.

    ``(f_c + (f_s - f_c) exp(-(v/v_s)^2)) tanh(v / v_eps)``: the force is ``f_s`` (breakaway)
    near rest and decays to ``f_c`` (kinetic) above the Stribeck velocity ``v_s``. This is the
    static part of the standard Stribeck/LuGre description (Armstrong-Helouvry, Dupont and
    Canudas de Wit, Automatica 30(7), 1994).

    Parameters
    ----------
    v : sympy.Expr
        Velocity (rad/s or m/s).
    f_c : sympy.Expr or float
        Kinetic (Coulomb) friction level (N*m or N), ``0 <= f_c <= f_s``.
    f_s : sympy.Expr or float
        Static (breakaway) friction level, same unit as ``f_c``.
    v_s : sympy.Expr or float
        Stribeck velocity (unit of ``v``), > 0.
    v_eps : sympy.Expr or float
        Smoothing velocity (unit of ``v``), > 0, much smaller than ``v_s``.

    Returns
    -------
    sympy.Expr
        The friction force or torque (unit of ``f_c``).
    """
    return (f_c + (f_s - f_c) * sp.exp(-((v / v_s) ** 2))) * sp.tanh(v / v_eps)


def tooth_ripple(x: sp.Expr, f_r: sp.Expr, pitch: sp.Expr) -> sp.Expr:
    """Position-periodic force of a rack-and-pinion mesh: ``f_r sin(2 pi x / pitch)``.

    A static stand-in for the position dependence of the cart mechanism (``Psi(xdot, x)`` of
    eq. (41)); true backlash needs a state of its own and is not modelled.

    Parameters
    ----------
    x : sympy.Expr
        Position (m), usually the cart position state.
    f_r : sympy.Expr or float
        Amplitude of the ripple (N).
    pitch : sympy.Expr or float
        Tooth pitch (m), > 0: the period of the force in ``x``.

    Returns
    -------
    sympy.Expr
        The position-dependent force (N).
    """
    return f_r * sp.sin(2 * sp.pi * x / pitch)

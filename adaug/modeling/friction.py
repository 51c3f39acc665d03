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

    Parameters
    ----------
    v : velocity (rad/s or m/s)
    f_c : Coulomb level (N*m or N), >= 0
    v_eps : smoothing velocity (same unit as ``v``), > 0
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
    v : velocity
    f_c, f_s : kinetic (Coulomb) and static friction levels, ``f_s >= f_c >= 0``
    v_s : Stribeck velocity, > 0
    v_eps : smoothing velocity, > 0, much smaller than ``v_s``
    """
    return (f_c + (f_s - f_c) * sp.exp(-((v / v_s) ** 2))) * sp.tanh(v / v_eps)


def tooth_ripple(x: sp.Expr, f_r: sp.Expr, pitch: sp.Expr) -> sp.Expr:
    """Position-periodic force of a rack-and-pinion mesh: ``f_r sin(2 pi x / pitch)``.

    A static stand-in for the position dependence of the cart mechanism (``Psi(xdot, x)`` of
    eq. (41)); true backlash needs a state of its own and is not modelled.
    """
    return f_r * sp.sin(2 * sp.pi * x / pitch)

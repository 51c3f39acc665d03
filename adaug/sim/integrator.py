"""Fixed-step integration of a continuous plant over one sample under zero-order hold."""

from __future__ import annotations

import math

import casadi

from adaug.errors import DimensionError


def rk4_step(f: casadi.Function, T: float, substeps: int = 4) -> casadi.Function:
    """The flow of ``xdot = f(x, u, d, ...)`` over one sample, by classical RK4.

    The inputs after ``x`` (``u``, ``d``, optionally parameters ``p``) are held constant over
    the sample (zero-order hold); the sample is split into ``substeps`` equal RK4 steps of
    length ``T / substeps``. The global error over a fixed horizon is ``O((T/substeps)^4)``.

    Parameters
    ----------
    f : casadi.Function
        ``f(x[n], u, d, ...) -> xdot[n]``, first input the state, one output.
    T : float
        Sample period, s (> 0).
    substeps : int, default 4
        Number of RK4 steps per sample (>= 1).

    Returns
    -------
    casadi.Function
        ``phi(x, u, d, ...) -> x_next`` with the input names of ``f``; an SX function when
        ``f`` is one (then it is fully inlined, ``4 * substeps`` evaluations of ``f``).

    Raises
    ------
    DimensionError
        ``f`` does not map a column state to a column of the same size.
    ValueError
        ``T`` is not a positive finite number, or ``substeps`` is not a positive integer.
    """
    if not (isinstance(T, int | float) and math.isfinite(T) and T > 0):
        raise ValueError(f"rk4_step: the sample period T must be a positive number of seconds, "
                         f"got {T!r}")
    if not (isinstance(substeps, int) and substeps >= 1):
        raise ValueError(f"rk4_step: substeps must be a positive integer, got {substeps!r}")
    if f.n_out() != 1 or f.n_in() < 1:
        raise DimensionError(f"rk4_step: f must have inputs (x, ...) and one output xdot; "
                             f"{f.name()} has {f.n_in()} inputs and {f.n_out()} outputs")
    if f.size_in(0) != f.size_out(0) or f.size_in(0)[1] != 1:
        raise DimensionError(f"rk4_step: f must map a state column to a column of the same "
                             f"size; {f.name()} maps {f.size_in(0)} to {f.size_out(0)}")
    args = f.sx_in() if f.is_a("SXFunction") else f.mx_in()
    xk = _rk4(f, args[0], args[1:], float(T) / substeps, substeps)
    return casadi.Function(f"rk4_{f.name()}", args, [xk], f.name_in(), ["x_next"])


def _rk4(f: casadi.Function, x, held, h, substeps: int):
    """``substeps`` classical RK4 steps of length ``h`` (a number or a symbol) from ``x``."""
    xk = x
    for _ in range(substeps):
        k1 = f(xk, *held)
        k2 = f(xk + (h / 2) * k1, *held)
        k3 = f(xk + (h / 2) * k2, *held)
        k4 = f(xk + h * k3, *held)
        xk = xk + (h / 6) * (k1 + 2 * k2 + 2 * k3 + k4)
    return xk


def rk4_flow(f: casadi.Function, substeps: int = 4) -> casadi.Function:
    """The flow of ``xdot = f(x, u, d, ...)`` over a duration given as an input, by RK4.

    As :func:`rk4_step`, with the duration ``tau`` a last input instead of a fixed ``T``:
    ``substeps`` RK4 steps of ``tau / substeps``. An FMU uses it for the plant state between
    two sample instants (its sample-instant trajectory stays the one of :func:`rk4_step`).

    Parameters
    ----------
    f : casadi.Function
        ``f(x[n], u, d, ...) -> xdot[n]``, an SX function.
    substeps : int, default 4
        Number of RK4 steps (>= 1).

    Returns
    -------
    casadi.Function
        ``phi(x, u, d, ..., tau) -> x_tau``.

    Raises
    ------
    DimensionError
        ``f`` is not an SX function of a column state.
    ValueError
        ``substeps`` is not a positive integer.
    """
    if not (isinstance(substeps, int) and substeps >= 1):
        raise ValueError(f"rk4_flow: substeps must be a positive integer, got {substeps!r}")
    if not f.is_a("SXFunction") or f.n_out() != 1 or f.size_in(0) != f.size_out(0):
        raise DimensionError(f"rk4_flow: f must be an SX function (x, ...) -> xdot of the "
                             f"state's size; {f.name()} is not")
    args = f.sx_in()
    tau = casadi.SX.sym("tau")
    xk = _rk4(f, args[0], args[1:], tau / substeps, substeps)
    return casadi.Function(f"rk4_flow_{f.name()}", [*args, tau], [xk],
                           [*f.name_in(), "tau"], ["x_tau"])

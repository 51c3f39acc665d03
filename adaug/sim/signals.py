"""Command and disturbance profiles for scenarios: callables of the sample times.

Each returns a function ``f(t)`` of an array of times (s) giving one value per time, the form
:func:`adaug.sim.simulate_design` takes for ``y_c``, ``d`` and ``gate`` and a plant file's
``scenarios`` hold.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np

from adaug.errors import ParameterError


def staircase(levels: Sequence[float], dwell: float) -> Callable[[np.ndarray], np.ndarray]:
    """A signal that holds each of ``levels`` for ``dwell`` seconds from ``t = 0``, then the last.

    Parameters
    ----------
    levels : sequence of float
        The values, in order (units of the signal).
    dwell : float
        How long each is held, s (> 0).

    Returns
    -------
    callable
        ``f(t)``, shape of ``t``.

    Raises
    ------
    ParameterError
        No levels, or a dwell that is not a positive finite number of seconds.

    Examples
    --------
    >>> import numpy as np
    >>> from adaug.sim import staircase
    >>> staircase([1.0, -1.0, 0.5], 2.0)(np.array([0.0, 1.9, 2.0, 5.0, 9.0])).tolist()
    [1.0, 1.0, -1.0, 0.5, 0.5]
    """
    lv = np.asarray(levels, dtype=float).reshape(-1)
    if lv.size == 0:
        raise ParameterError("staircase needs at least one level")
    if not (math.isfinite(dwell) and dwell > 0):
        raise ParameterError(f"staircase: dwell must be a positive number of seconds; found "
                             f"{dwell!r}")

    def f(t):
        k = np.clip((np.asarray(t, dtype=float) // dwell).astype(int), 0, lv.size - 1)
        return lv[k]

    return f


def pulse(t_on: float, value: float, t_off: float = math.inf
          ) -> Callable[[np.ndarray], np.ndarray]:
    """``value`` from ``t_on`` until ``t_off`` (s), 0 otherwise: a step when ``t_off`` is inf.

    Parameters
    ----------
    t_on : float
        Start, s.
    value : float
        The level (units of the signal).
    t_off : float, default inf
        End, s (> ``t_on``).

    Returns
    -------
    callable
        ``f(t)``, shape of ``t``.

    Raises
    ------
    ParameterError
        ``t_off <= t_on``.

    Examples
    --------
    >>> import numpy as np
    >>> from adaug.sim import pulse
    >>> pulse(1.0, 4.0, t_off=2.0)(np.array([0.5, 1.0, 1.5, 2.0])).tolist()
    [0.0, 4.0, 4.0, 0.0]
    >>> pulse(1.0, 4.0)(np.array([0.0, 10.0])).tolist()       # a step
    [0.0, 4.0]
    """
    if not t_off > t_on:
        raise ParameterError(f"pulse: t_off = {t_off!r} must come after t_on = {t_on!r}")

    def f(t):
        t = np.asarray(t, dtype=float)
        return value * ((t >= t_on) & (t < t_off))

    return f

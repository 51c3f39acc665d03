"""Divergence bounds of a design's runs: its verified region and its reference model's envelope.

A run of a design is flagged as diverged at the first sample at which a signal leaves
:data:`DIVERGENCE_BOUND_FACTOR` (2) times what a healthy run of that design shows:

- **the regulated output** ``y`` (the first measured output): ``|y| <= F * E`` with the
  envelope ``E = max(max_k |y_l,k|, max_k |y_c,k|, |y(x0)|, E_d)``. ``y_l`` is the reference
  model (8) driven by the run's own command, computed before the run from the design's sampled
  reference model (``x_l+ = Abar_d x_l + bbar_r,d y_c``, ``y_l = C_meas x_l``: the very
  recursion the controller runs, so ``max |y_l|`` is the recorded one, to rounding).
  ``E_d`` is the floor a disturbance or an initial state needs (``y_c = 0`` gives ``y_l = 0``):
  the peak ``|y|`` of the linear controller's own response to the run's disturbance and initial
  state on the same plant (a run in mode ``"linear"`` with ``y_c = 0``), the response the
  augmentation is there to improve on; it is left out when that run diverges (the linear
  controller alone does not hold the plant) or when there is no disturbance and ``x0 = 0``.
  With ``E = 0`` (no command, no disturbance, from the origin) nothing sets a scale and ``y``
  gets no envelope bound. Runs in mode ``"open"`` get none either (an open loop does not follow
  the reference model).
- **states and u** in the region ``Omega`` the design was verified on (``region={name: (lo,
  hi)}``, state names and ``"u"``): within the region scaled by ``F`` about its centre ``c``,
  ``|v - c| <= F * max(w, |v(0) - c|)`` with ``w`` the region's half-width (and ``v(0)`` the
  initial value of a state, so that a run that starts outside the region is not flagged at
  its first sample).

Every other state, output and ``u`` keeps the generic bound of
:func:`adaug.sim.default_bounds` (``DIVERGENCE_FACTOR * max(1, |x0|, |y_c|)``), which only
stops an overflow. The bounds a user gives (``bounds={name: b}`` or ``{name: (lo, hi)}``,
:func:`check_bounds`) replace these for the signals they name.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from adaug.errors import ParameterError

__all__ = ["DIVERGENCE_BOUND_FACTOR", "DivergenceBounds", "bound_names", "check_bounds",
           "discrete_response", "envelope_bounds", "merged", "reference_envelope",
           "region_bounds"]

#: a design's run is flagged as diverged when a signal leaves this many times its verified
#: region ``Omega`` or its reference model's envelope (module docstring): a healthy run stays
#: inside both (the paper's runs and the two-mass example reach at most 1.05 times their
#: envelope), while a loop past its edge crosses twice the envelope within about a second of
#: leaving it (tests/test_sim_bounds.py)
DIVERGENCE_BOUND_FACTOR = 2.0

#: the controller's record signals a bound may name (``adaug.sim.augmented.RECORD`` but the
#: fixed-point step), spelled here so that PlantSetup checks names without CasADi
_CONTROLLER_SIGNALS = ("u_lc", "u_ad", "u_nn", "u_dc", "y_l", "norm_M", "norm_N", "w")


def bound_names(plant) -> tuple[str, ...]:
    """The names a divergence bound of a design's run on ``plant`` may take.

    Parameters
    ----------
    plant : SymbolicPlant
        The plant of the run.

    Returns
    -------
    tuple of str
        ``x`` (every state), ``y`` (every measured output), ``u``, each state by name,
        ``x[<state>]``, each measured output by name and as ``y[<output>]``, and the
        controller's signals (``u_lc``, ``u_ad``, ``u_nn``, ``u_dc``, ``y_l``, ``norm_M``,
        ``norm_N``, ``w``).
    """
    states = [str(s) for s in plant.states]
    outputs = list(plant.output_names)
    names = ["x", "y", "u", *states, *(f"x[{s}]" for s in states),
             *(o for o in outputs if o not in states), *(f"y[{o}]" for o in outputs),
             *_CONTROLLER_SIGNALS]
    return tuple(dict.fromkeys(names))


def _label(name: str, plant) -> str:
    """The record label a bound's name stands for (a bare output name: ``y[<name>]``)."""
    states = [str(s) for s in plant.states]
    if name in plant.output_names and name not in states:
        return f"y[{name}]"
    return name


def _interval(name: str, value, what: str) -> tuple[float, float]:
    """``value`` (``b``: ``|v| <= b``, or ``(lo, hi)``) as ``(lo, hi)``, checked."""
    if isinstance(value, bool) or value is None:
        raise ParameterError(f"{what}[{name!r}] = {value!r}: give a positive number b "
                             "(|value| <= b) or a pair (lo, hi)")
    if np.ndim(value) == 0:
        try:
            b = float(value)
        except (TypeError, ValueError):
            b = math.nan
        if not (math.isfinite(b) and b > 0):
            raise ParameterError(f"{what}[{name!r}] = {value!r}: a bound must be a positive, "
                                 "finite number (|value| <= b); give a larger one to widen it")
        return -b, b
    try:
        lo, hi = (float(v) for v in value)
    except (TypeError, ValueError):
        raise ParameterError(f"{what}[{name!r}] = {value!r}: give a positive number b "
                             "(|value| <= b) or a pair (lo, hi)") from None
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise ParameterError(f"{what}[{name!r}] = ({value[0]!r}, {value[1]!r}): need finite "
                             "lo < hi")
    return lo, hi


def check_bounds(bounds: Mapping | None, plant=None, *, what: str = "bounds"
                 ) -> dict[str, tuple[float, float]]:
    """User-given divergence bounds, checked: ``{label: (lo, hi)}``.

    Parameters
    ----------
    bounds : mapping or None
        ``{name: b}`` (``|value| <= b``, ``b`` positive and finite) or ``{name: (lo, hi)}``
        (finite, ``lo < hi``); None: none.
    plant : SymbolicPlant, optional
        The plant of the run: the names must be among :func:`bound_names` of it (a bare
        output name becomes ``y[<name>]``). Without it names are not checked.
    what : str, default "bounds"
        How the messages name the argument (``"PlantSetup.bounds"``, ``"--bounds"``).

    Returns
    -------
    dict of str to (float, float)
        The bounds as intervals, in the order given.

    Raises
    ------
    ParameterError
        Not a mapping, a name that is not a signal of the run (the message lists those that
        are), or a value that is not a positive finite number or a finite pair ``lo < hi``.
    """
    if bounds is None:
        return {}
    if not isinstance(bounds, Mapping):
        raise ParameterError(f"{what} must map signal names to bounds ({{'y': 0.5, 'u': "
                             f"(-10, 10)}}), got {type(bounds).__name__}")
    names = None if plant is None else bound_names(plant)
    out = {}
    for name, value in bounds.items():
        if not isinstance(name, str) or (names is not None and name not in names):
            raise ParameterError(f"{what}: unknown signal {name!r} of {plant.name}; use one "
                                 f"of {', '.join(names)}" if names is not None else
                                 f"{what}: signal names are strings, got {name!r}")
        key = name if plant is None else _label(name, plant)
        out[key] = _interval(name, value, what)
    return out


class DivergenceBounds(dict):
    """Divergence bounds ``{label: (lo, hi)}`` that also say where each comes from.

    A ``dict`` (pass it as ``bounds=`` anywhere) with :attr:`reasons`, which the divergence
    message of :func:`adaug.sim.simulate_design` quotes.

    Parameters
    ----------
    bounds : mapping, optional
        ``{label: (lo, hi)}``.
    reasons : mapping of str to str, optional
        ``{label: why}`` for some of them.

    Attributes
    ----------
    reasons : dict of str to str
        Where each bound comes from.
    """

    def __init__(self, bounds: Mapping | None = None, reasons: Mapping | None = None):
        super().__init__(bounds or {})
        self.reasons = dict(reasons or {})


def region_bounds(region: Mapping[str, tuple[float, float]], x0=None, state_names=(), *,
                  factor: float = DIVERGENCE_BOUND_FACTOR) -> DivergenceBounds:
    """The bounds of the region rule: each named signal within ``region`` scaled by ``factor``.

    Parameters
    ----------
    region : mapping of str to (lo, hi)
        ``Omega``: state names and ``"u"``, in their units (other names are ignored).
    x0 : array_like, optional
        Initial state; a state that starts farther from the region's centre than its
        half-width gets that distance instead.
    state_names : sequence of str
        The states in the order of ``x0``.
    factor : float, default :data:`DIVERGENCE_BOUND_FACTOR`
        The scale about the region's centre.

    Returns
    -------
    DivergenceBounds
        ``{name: (c - factor * w, c + factor * w)}``, ``c`` the centre, ``w`` the half-width.

    Examples
    --------
    >>> from adaug.sim.bounds import region_bounds
    >>> b = region_bounds({"theta": (-1, 1), "omega": (0, 20), "u": (-5, 5)},
    ...                   x0=[1.5, 0.0], state_names=("theta", "omega"))
    >>> b == {"theta": (-3.0, 3.0), "omega": (-10.0, 30.0), "u": (-10.0, 10.0)}
    True
    """
    names = [str(s) for s in state_names]
    x0 = None if x0 is None else np.asarray(x0, dtype=float).ravel()
    out = DivergenceBounds()
    for name, (lo, hi) in region.items():
        if name != "u" and name not in names:
            continue
        c, w = (float(lo) + float(hi)) / 2.0, (float(hi) - float(lo)) / 2.0
        if x0 is not None and name in names:
            w = max(w, abs(float(x0[names.index(name)]) - c))
        out[name] = (c - factor * w, c + factor * w)
        out.reasons[name] = (f"{factor:g} times the verified region [{lo:g}, {hi:g}] about its "
                             "centre")
    return out


def discrete_response(Phi, Gam, C, U, x0=None) -> np.ndarray:
    """The outputs of ``x+ = Phi x + Gam u_k``, ``y_k = C x_k``, ``k = 0..N-1``, exactly.

    Computed in blocks of ``L ~ sqrt(N)`` samples (within a block the response is a Toeplitz
    matrix of the Markov parameters, across blocks one step of ``Phi^L``), so that the
    recursion costs ``N / L`` steps in Python instead of ``N``: about a millisecond for
    40001 samples. For a stable ``Phi``; the result equals the sample-by-sample recursion
    to rounding.

    Parameters
    ----------
    Phi : array_like, shape (n, n)
    Gam : array_like, shape (n, k)
    C : array_like, shape (p, n)
    U : array_like, shape (N, k)
        The inputs, one row per sample.
    x0 : array_like, shape (n,), optional
        Initial state (default zero).

    Returns
    -------
    numpy.ndarray, shape (N, p)
    """
    Phi, Gam, C = (np.atleast_2d(np.asarray(a, dtype=float)) for a in (Phi, Gam, C))
    U = np.asarray(U, dtype=float).reshape(len(U), -1)
    N, k = U.shape
    n, p = Phi.shape[0], C.shape[0]
    x = np.zeros(n) if x0 is None else np.asarray(x0, dtype=float).ravel()
    L = max(1, min(N, math.isqrt(max(N - 1, 0)) + 1))
    nb = -(-N // L)
    Ub = np.zeros((nb * L, k))
    Ub[:N] = U
    Ub = Ub.reshape(nb, L * k)
    O = np.empty((L, p, n))      # C Phi^i
    R = np.empty((n, L * k))     # [Phi^(L-1) Gam, ..., Gam]
    G = np.empty((L, p, k))      # Markov parameters C Phi^i Gam
    P, PG = np.eye(n), Gam.copy()
    for i in range(L):
        O[i] = C @ P
        G[i] = C @ PG
        R[:, (L - 1 - i) * k:(L - i) * k] = PG
        P, PG = Phi @ P, Phi @ PG
    # within a block y_i = sum_(j < i) C Phi^(i-1-j) Gam u_j: a Toeplitz matrix of G
    lag = np.arange(L)[:, None] - np.arange(L)[None, :] - 1
    Gz = np.concatenate([G, np.zeros((1, p, k))])
    T = Gz[np.where(lag >= 0, lag, L)].transpose(0, 2, 1, 3)
    RU = Ub @ R.T
    X = np.empty((nb, n))
    for b in range(nb):
        X[b] = x
        x = P @ x + RU[b]
    Y = X @ O.reshape(L * p, n).T + Ub @ T.reshape(L * p, L * k).T
    return Y.reshape(nb * L, p)[:N]


def reference_envelope(design, yc: np.ndarray) -> float:
    """``max_k |y_l,k|`` of the regulated output of the reference model on a command.

    The design's sampled reference model (8), ``x_l+ = Abar_d x_l + bbar_r,d y_c``, from rest
    (the controller's initial state), by :func:`discrete_response`: the recursion the
    controller runs, so the value is the maximum of the ``y_l`` a run records, to rounding.

    Parameters
    ----------
    design : AugmentedDesign
        The design.
    yc : array_like, shape (N,)
        The command at the run's samples (unit of the regulated output).

    Returns
    -------
    float
        The peak ``|y_l|`` over the samples.
    """
    smp = design.sampled
    C = np.zeros((1, smp.Abar_d.shape[0]))
    C[0, :design.model.m] = design.C_meas[0]
    y = discrete_response(smp.Abar_d, smp.bbar_r_d.reshape(-1, 1), C, np.asarray(yc)[:, None])
    return float(np.max(np.abs(y), initial=0.0))


def envelope_bounds(design, plant, yc: np.ndarray, *, x0=None, floor: float = 0.0,
                    factor: float = DIVERGENCE_BOUND_FACTOR) -> DivergenceBounds:
    """The envelope rule (module docstring): the regulated output within ``factor * E``.

    Parameters
    ----------
    design : AugmentedDesign
        The design.
    plant : SymbolicPlant
        The plant of the run.
    yc : numpy.ndarray, shape (N,)
        The command at the run's samples.
    x0 : array_like, optional
        Initial plant state (default the origin).
    floor : float, default 0
        ``E_d``: the peak ``|y|`` of the linear controller's response to the run's
        disturbance and initial state (0: none).
    factor : float, default :data:`DIVERGENCE_BOUND_FACTOR`

    Returns
    -------
    DivergenceBounds
        ``{"y[<regulated>]": (-factor * E, factor * E)}`` with its reason; empty when
        ``E = 0``.
    """
    x0 = np.zeros(plant.n) if x0 is None else np.asarray(x0, dtype=float)
    parts = {"max |y_l|, the reference model on the command": reference_envelope(design, yc),
             "max |y_c|": float(np.max(np.abs(yc), initial=0.0)),
             "|y(x0)|": abs(float(np.asarray(plant.numeric_outputs()(x0),
                                             dtype=float).ravel()[0])),
             "peak |y| of the linear controller alone under the run's disturbance and "
             "initial state": float(floor)}
    env = max(parts.values())
    out = DivergenceBounds()
    if env > 0 and math.isfinite(env):
        label = f"y[{plant.output_names[0]}]"
        out[label] = (-factor * env, factor * env)
        out.reasons[label] = (f"{factor:g} times the reference envelope {env:.4g} "
                              f"({max(parts, key=parts.get)})")
    return out


def merged(*parts: Mapping) -> DivergenceBounds:
    """The bounds one after the other, later entries winning for the rows they name.

    Parameters
    ----------
    *parts : mapping
        ``{label: (lo, hi)}``; the reasons of :class:`DivergenceBounds` are kept.

    Returns
    -------
    DivergenceBounds
        Every entry, each at the position of its last occurrence (so that
        :meth:`adaug.sim.Simulator.run` applies them in that order).
    """
    out = DivergenceBounds()
    for part in parts:
        for k, v in part.items():
            out.pop(k, None)
            out.reasons.pop(k, None)
            out[k] = v
        out.reasons.update({k: r for k, r in getattr(part, "reasons", {}).items()
                            if k in part})
    return out

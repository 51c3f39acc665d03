"""The paper's experiments (Figs. 4, 5, 7, 8, 10-13) as scenario definitions.

A :class:`Scenario` is one experiment of one case: the command ``y_c(t)``, the disturbance
``d(t)``, the gate ``g(t)`` of the adaptive element, the initial state, the runs compared
(:class:`Run`: a controller mode of :mod:`adaug.sim.augmented` and a design variant) and the
bounds past which a run is called divergent. Running them and checking the paper's claims is
:mod:`adaug.paper.scenarios`.

Every number of a scenario comes from :mod:`adaug.paper.parameters`: ``STATED``
(what the paper prints: amplitudes, times, eq. (35)) and ``CHOICES["simulation"]`` (what it
leaves open, with the reason).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from adaug.errors import UnknownNameError
from adaug.paper.cases import case_substeps, get_case
from adaug.paper.parameters import CHOICES, STATED

SCENARIO_NAMES = ("tracking", "disturbance", "regulation", "square-wave")
_SIM = CHOICES["simulation"]
_EXP = STATED["experiments"]


def _c(name: str) -> float:
    return _SIM[name].value


def _e(name: str) -> float:
    return _EXP[name].value


# ------------------------------------------------------------------------ signals
def square_wave(t: np.ndarray, *, t0: float, period: float, low: float, high: float
                ) -> np.ndarray:
    """``high`` during the first half of every period from ``t0``, ``low`` in the second."""
    t = np.asarray(t, dtype=float)
    return np.where(((t - t0) % period) < period / 2, high, low)


def disturbance_35(t: np.ndarray) -> np.ndarray:
    """``V_d(t)`` of eq. (35), V: ``0.5 sin t + 0.3 sin 2t + 0.2 sin 10t + 0.2 sin 15.7t +
    0.2 sin 27.7t`` (coefficients from ``STATED["disturbance35"]``)."""
    s = STATED["disturbance35"]
    t = np.asarray(t, dtype=float)
    return sum(s[f"a{i}"].value * np.sin(s[f"w{i}"].value * t) for i in range(1, 6))


def _zero(t: np.ndarray) -> np.ndarray:
    return np.zeros_like(np.asarray(t, dtype=float))


# ------------------------------------------------------------------------ definitions
@dataclass(frozen=True)
class Run:
    """One closed loop compared in a scenario.

    Parameters
    ----------
    key : str
        Name of the run in results and files (``<scenario>-<key>.npz``).
    mode : {"adaptive", "nn-frozen", "linear", "open"}
        The controller mode of :mod:`adaug.sim.augmented`: the linear controller with the
        adaptive element, the same with the NN frozen at its initial weights, the linear
        controller alone, or no controller.
    variant : str or None, default None
        Design variant of :func:`adaug.paper.design_for_case` (None: the default design).
    label : str, default ""
        Legend text of the figure.
    """

    key: str
    mode: str
    variant: str | None = None
    label: str = ""


@dataclass(frozen=True)
class Scenario:
    """One experiment of one case on its truth model.

    Parameters
    ----------
    case : str
        The built-in case (:data:`adaug.paper.CASE_NAMES`).
    name : str
        The scenario's name (one of :data:`SCENARIO_NAMES`).
    figure : str
        The paper's figures it reproduces (``"Fig. 4"``, ``"Figs. 10-11"``).
    t0 : float
        First sample time, s (the controller starts at ``t0``).
    t_final : float
        Last sample time, s (absolute time).
    command : callable
        ``command(t)``: the command ``y_c`` at the times ``t`` (array, shape (N,), s), in the
        regulated output's unit (rad or m), shape (N,).
    disturbance : callable
        ``disturbance(t)``: the truth's disturbance input at the times ``t``, shape (N,) (V of
        eq. (35) for the disks, zero for the cart).
    x0 : tuple of float
        Initial truth state (order of ``truth.states``; rad, rad/s, m, m/s).
    runs : tuple of Run
        The closed loops compared.
    bounds : tuple of (str, float)
        Divergence bounds per signal (see :meth:`adaug.sim.Simulator.run`) of every run;
        non-finite values always are divergent. A closed-loop run also gets the envelope rule
        (:func:`scenario_bounds`).
    settle : float
        Time from which "after the transient" windows start, s.
    gate_off : float or None, default None
        Time from which ``g = 0`` (the adaptive element switched off), s; None: always on.
    square_period : float or None, default None
        Period of a square-wave command, s (windows per level); None: no square wave.
    description : str, default ""
        How the scenario is set up and where its numbers come from.
    """

    case: str
    name: str
    figure: str
    t0: float
    t_final: float
    command: Callable[[np.ndarray], np.ndarray]
    disturbance: Callable[[np.ndarray], np.ndarray]
    x0: tuple[float, ...]
    runs: tuple[Run, ...]
    bounds: tuple[tuple[str, float], ...]
    settle: float
    gate_off: float | None = None
    square_period: float | None = None
    description: str = ""

    def gate(self, t: np.ndarray) -> np.ndarray:
        """The gate ``g(t)`` of the adaptive element: 1 while it is on, 0 from ``gate_off``.

        Parameters
        ----------
        t : array_like, shape (N,)
            Times, s.

        Returns
        -------
        numpy.ndarray, shape (N,)
            1.0 or 0.0 at each time.
        """
        t = np.asarray(t, dtype=float)
        return np.ones_like(t) if self.gate_off is None else (t < self.gate_off).astype(float)

    def controller_input(self, t: np.ndarray) -> np.ndarray:
        """The controller's command input ``w(t) = (y_c(t), g(t))``.

        Parameters
        ----------
        t : array_like, shape (N,)
            Times, s.

        Returns
        -------
        numpy.ndarray, shape (N, 2)
            The command (unit of the regulated output) and the gate (:meth:`gate`).
        """
        return np.stack([self.command(t), self.gate(t)], axis=1)

    def runs_for(self, mode: str | None) -> tuple[Run, ...]:
        """The runs of one controller mode.

        Parameters
        ----------
        mode : str or None
            A :attr:`Run.mode` (one of :data:`adaug.sim.MODES`);
            None: every run.

        Returns
        -------
        tuple of Run
            The runs of that mode, in the scenario's order.

        Raises
        ------
        UnknownNameError
            When no run of the scenario has that mode (the message lists those it has).
        """
        if mode is None:
            return self.runs
        sel = tuple(r for r in self.runs if r.mode == mode)
        if not sel:
            raise UnknownNameError(
                f"scenario {self.case}/{self.name} compares the modes "
                f"{', '.join(sorted({r.mode for r in self.runs}))}, not {mode!r}")
        return sel


#: the cases whose closed-loop runs get the envelope rule on top of their own bounds: the disks
#: (one revolution alone misses 40-280 deg oscillations of a loop past its edge); the cart's
#: own bounds are its track and the fall of the pendulum, physical limits within reach of its
#: commands already
ENVELOPE_CASES = ("torsional-bottom", "torsional-middle")

_ENVELOPES: dict = {}


def scenario_bounds(scn: Scenario, mode: str, variant: str | None = None, design=None, *,
                    t_final: float | None = None) -> dict[str, float | tuple[float, float]]:
    """The divergence bounds of one run of a scenario.

    The scenario's own (:attr:`Scenario.bounds`: a disk past one revolution, the cart past a
    track end or the pendulum past pi/2) and, for a closed-loop run of a disk, the envelope
    rule of :mod:`adaug.sim.bounds`: the regulated output within
    :data:`~adaug.sim.bounds.DIVERGENCE_BOUND_FACTOR` (2) times the larger of the reference
    model's peak on the scenario's command (20.3 deg for the bottom disk's 20 deg square wave,
    20.0 deg for the middle disk's) and, under the disturbance of (35) (``y_c = 0``, so
    ``y_l = 0``), the peak of the linear controller alone on the truth model under the same
    disturbance (39.8 deg bottom, 87.3 deg middle: the response the augmentation improves on).

    Parameters
    ----------
    scn : Scenario
        The scenario.
    mode : str
        The run's controller mode; an ``"open"`` loop gets the scenario's bounds only.
    variant : str, optional
        The run's design variant (:func:`adaug.paper.design_for_case`).
    design : AugmentedDesign, optional
        Another design of the case (default ``design_for_case(case, variant)``).
    t_final : float, optional
        The run's last sample time, s (default the scenario's).

    Returns
    -------
    dict
        ``{signal: b}`` or ``{signal: (lo, hi)}`` for :meth:`adaug.sim.Simulator.run`.

    Examples
    --------
    >>> import math
    >>> from adaug.paper import get_scenario
    >>> from adaug.paper.experiments import scenario_bounds
    >>> b = scenario_bounds(get_scenario("torsional-middle", "tracking"), "adaptive")
    >>> round(math.degrees(b["y[theta2]"][1]), 1)   # twice the reference model's 20.0 deg
    40.0
    """
    base = dict(scn.bounds)
    if mode == "open" or scn.case not in ENVELOPE_CASES:
        return base
    t_end = scn.t_final if t_final is None else float(t_final)
    key = (scn.case, scn.name, scn.t0, t_end, variant, id(design))
    if key not in _ENVELOPES:
        _ENVELOPES[key] = (_envelope_bounds(scn, variant, design, t_end), design)
    return base | _ENVELOPES[key][0]


def _envelope_bounds(scn: Scenario, variant, design, t_end: float) -> dict:
    # here, not at the top: scenarios are defined without the designs and CasADi
    from adaug.paper.designs import design_for_case  # (the same reason)
    from adaug.sim.bounds import envelope_bounds  # (the same reason)
    from adaug.sim.design_loop import linear_response_peak  # (the same reason)
    from adaug.sim.loop import sample_count  # (the same reason)

    d = design_for_case(scn.case, variant) if design is None else design
    truth = get_case(scn.case).truth
    t = scn.t0 + d.T * np.arange(sample_count(None, t_end, scn.t0, d.T))
    D, x0 = np.asarray(scn.disturbance(t), dtype=float)[:, None], np.asarray(scn.x0)
    floor = (linear_response_peak(d, truth, t, D, x0, substeps=case_substeps(scn.case))
             if np.any(D) or np.any(x0) else 0.0)
    return dict(envelope_bounds(d, truth, np.asarray(scn.command(t), dtype=float), x0=x0,
                                floor=floor))


def _torsional_bounds(case: str) -> tuple[tuple[str, float], ...]:
    b = _c("torsional_angle_bound")
    return tuple((str(s), b) for s in get_case(case).truth.states[:3])


def _torsional(case: str, figs: tuple[str, str]) -> dict[str, Scenario]:
    n = get_case(case).truth.n
    amp = math.radians(_e("torsional_square_amplitude"))
    low = math.radians(_c("torsional_square_low"))
    period = _c("torsional_square_period")
    cmd = functools.partial(square_wave, t0=0.0, period=period, low=low, high=amp)
    bounds = _torsional_bounds(case)
    a, frz, lin, opn = (Run("adaptive", "adaptive", None, "with adaptive element"),
                        Run("nn-frozen", "nn-frozen", None, "adaptive element, NN frozen"),
                        Run("linear", "linear", None, "linear controller only"),
                        Run("open", "open", None, "open loop"))
    nnl, lint = (Run("nn-linearised", "nn-linearised", None,
                     "adaptive element, NN replaced by its first-order model"),
                 Run("linear-integral", "linear-integral", None,
                     "linear controller with integral action"))
    # the bottom disk's design without u_dc (variant "no-u_dc"), beside the paper's, shows
    # what u_dc adds
    no_udc = ((Run("adaptive-no-u_dc", "adaptive", "no-u_dc", "adaptive element, no u_dc"),)
              if case == "torsional-bottom" else ())
    return {
        "tracking": Scenario(
            case, "tracking", figs[0], 0.0, _c("torsional_tracking_horizon"), cmd, _zero,
            (0.0,) * n, (a, frz, nnl, lin, lint, *no_udc), bounds, settle=0.0,
            square_period=period,
            description=f"square wave {math.degrees(low):g} <-> {math.degrees(amp):g} deg, "
                        f"period {period:g} s, from rest; no disturbance"),
        "disturbance": Scenario(
            case, "disturbance", figs[1], 0.0, _c("torsional_disturbance_horizon"), _zero,
            disturbance_35, (0.0,) * n, (opn, lin, lint, frz, nnl, a, *no_udc), bounds,
            settle=_c("torsional_disturbance_settle"),
            description="y_c = 0, V_d of eq. (35) on the top disk through K_d, from rest"),
    }


def _cart() -> dict[str, Scenario]:
    truth = get_case("cart-pendulum").truth
    names = [str(s) for s in truth.states]
    x0 = np.zeros(truth.n)
    x0[names.index("theta")] = math.radians(_c("cart_theta0"))
    t_on = _e("cart_controller_on")
    bounds = (("x", _c("track_half_length")), ("theta", _c("theta_bound")))
    low_bw = Run("linear", "linear", None, "low-bandwidth LQG alone")
    high_bw = Run("linear-high-bandwidth", "linear", "high-bandwidth",
                  "high-bandwidth LQG alone")
    aug = Run("adaptive", "adaptive", None, "low-bandwidth LQG + NN")
    extra = (Run("linear-integral", "linear-integral", None,
                 "low-bandwidth LQG with integral action"),
             Run("nn-frozen", "nn-frozen", None, "low-bandwidth LQG + NN frozen"),
             Run("nn-linearised", "nn-linearised", None,
                 "low-bandwidth LQG + the NN's first-order model"))
    period = 1.0 / _e("cart_square_frequency")
    cmd = functools.partial(square_wave, t0=t_on, period=period, low=_c("cart_square_low"),
                            high=_e("cart_square_amplitude"))
    settle = t_on + _c("cart_settle")
    return {
        "regulation": Scenario(
            "cart-pendulum", "regulation", "Figs. 10-11", t_on, _c("cart_regulation_horizon"),
            _zero, _zero, tuple(x0), (low_bw, high_bw, *extra, aug),
            bounds, settle=settle, gate_off=_e("cart_nn_off"),
            description=f"y_c = 0, controller on at t = {t_on:g} s with theta = "
                        f"{_c('cart_theta0'):g} deg, NN off (g = 0) from t = "
                        f"{_e('cart_nn_off'):g} s"),
        "square-wave": Scenario(
            "cart-pendulum", "square-wave", "Figs. 12-13", t_on, t_on + period, cmd, _zero,
            tuple(x0), (low_bw, *extra, aug), bounds, settle=settle, square_period=period,
            description=f"square wave {_c('cart_square_low'):g} <-> "
                        f"{_e('cart_square_amplitude'):g} m, {_e('cart_square_frequency'):g} "
                        f"Hz, one period from t = {t_on:g} s"),
    }


@functools.cache
def _all() -> dict[tuple[str, str], Scenario]:
    out = {}
    for case, figs in (("torsional-bottom", ("Fig. 4", "Fig. 5")),
                       ("torsional-middle", ("Fig. 7", "Fig. 8"))):
        out.update({(case, k): v for k, v in _torsional(case, figs).items()})
    out.update({("cart-pendulum", k): v for k, v in _cart().items()})
    return out


def scenario_names(case: str) -> tuple[str, ...]:
    """The names of the scenarios of a built-in case.

    Parameters
    ----------
    case : str
        A built-in case (:data:`adaug.paper.CASE_NAMES`).

    Returns
    -------
    tuple of str
        The scenario names, e.g. ``("tracking", "disturbance")`` for the disks.

    Raises
    ------
    UnknownNameError
        An unknown case (the message lists those with scenarios).
    """
    names = tuple(n for c, n in _all() if c == case)
    if not names:
        cases = sorted({c for c, _ in _all()})
        raise UnknownNameError(f"unknown case {case!r}; scenarios exist for {', '.join(cases)}")
    return names


def get_scenario(case: str, name: str) -> Scenario:
    """The scenario ``name`` of a built-in case: one experiment of the paper.

    The disks have ``"tracking"`` (Figs. 4, 7: a 20 deg square wave) and ``"disturbance"``
    (Figs. 5, 8: ``V_d`` of eq. (35)); the cart has ``"regulation"`` (Figs. 10-11: ``y_c = 0``,
    controller on at 7.8 s, NN off at 44.6 s) and ``"square-wave"`` (Figs. 12-13: 0.15 m at
    0.01 Hz). The numbers come from ``STATED["experiments"]`` and ``CHOICES["simulation"]``.

    Parameters
    ----------
    case : str
        A built-in case (:data:`adaug.paper.CASE_NAMES`).
    name : str
        One of :func:`scenario_names` of ``case``.

    Returns
    -------
    Scenario
        The experiment (the same object on every call).

    Raises
    ------
    UnknownNameError
        An unknown case, or a scenario the case does not have (the message lists the valid
        ones).

    Examples
    --------
    >>> from adaug.paper import get_scenario, scenario_names
    >>> scenario_names("cart-pendulum")
    ('regulation', 'square-wave')
    >>> reg = get_scenario("cart-pendulum", "regulation")
    >>> reg.figure, reg.t0, reg.gate_off  # controller on at 7.8 s, NN off at 44.6 s
    ('Figs. 10-11', 7.8, 44.6)
    >>> [r.key for r in reg.runs]  # LQG alone (low, high bandwidth), the ablations, + NN
    ['linear', 'linear-high-bandwidth', 'linear-integral', 'nn-frozen', 'nn-linearised',
     'adaptive']
    >>> sq = get_scenario("cart-pendulum", "square-wave")
    >>> round(sq.t_final - sq.t0, 6)  # one period of the 0.01 Hz square wave, s
    100.0
    >>> get_scenario("torsional-bottom", "tracking").figure
    'Fig. 4'
    """
    valid = scenario_names(case)
    if name not in valid:
        raise UnknownNameError(f"unknown scenario {name!r} for {case}; use one of "
                               f"{', '.join(valid)}")
    return _all()[(case, name)]


def all_scenarios() -> tuple[Scenario, ...]:
    """Every scenario of every built-in case (Figs. 4, 5, 7, 8, 10-13), case by case.

    Returns
    -------
    tuple of Scenario
        Bottom disk, middle disk (tracking, disturbance each), then the cart (regulation,
        square wave).
    """
    return tuple(_all().values())

"""A design and a plant as one compiled sampled-data loop: the simulation entry point.

:func:`simulate_design` is what a user calls with their own plant (a
:class:`~adaug.modeling.plant.SymbolicPlant`) and design (an
:class:`~adaug.synthesis.design.AugmentedDesign`); the paper's scenarios use the same pieces.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping

import numpy as np

from adaug.errors import AssumptionViolated, DimensionError
from adaug.modeling.plant import SymbolicPlant
from adaug.sim.augmented import SampledController, controller_function, sampled_controller
from adaug.sim.loop import ClosedLoop, Simulator, plant_loop
from adaug.sim.result import SimResult

Signal = float | np.ndarray | Callable[[np.ndarray], np.ndarray]


#: RK4 steps per sample for a plant of the user's (0.25 ms at 1 kHz): the built-in cases choose
#: theirs by an accuracy criterion (``adaug.paper.cases.case_substeps``); for a plant whose
#: fastest mode ``lambda`` has ``T |lambda| <= 1`` four steps keep ``h |lambda| <= 0.25``, far
#: inside RK4's stability region
DEFAULT_SUBSTEPS = 4


def check_outputs(design, plant: SymbolicPlant) -> None:
    """Raise :class:`DimensionError` unless ``plant`` measures the outputs ``design`` reads."""
    p = design.reference.p
    if len(plant.outputs) != p:
        raise DimensionError(
            f"the design reads {p} measured output(s) but plant {plant.name!r} has "
            f"{len(plant.outputs)} ({', '.join(plant.output_names)}); give the plant exactly the "
            "outputs of the design's C_meas, regulated output first"
        )


def design_closed_loop(design, plant: SymbolicPlant, mode: str = "adaptive", *,
                       tunable: bool = False, substeps: int | None = None,
                       parameters_as_input: bool = False
                       ) -> tuple[SampledController, ClosedLoop]:
    """The sampled-data loop of ``plant`` under the augmented controller of ``design``.

    The plant's measured outputs must be those the design reads, in the order of the rows of
    ``design.C_meas`` (regulated output first). The loop's command input is ``w = (y_c, g)``,
    or ``(y_c, g, Gamma_M, Gamma_N, k)`` with ``tunable``; ``substeps`` defaults to
    :data:`DEFAULT_SUBSTEPS`. ``parameters_as_input`` keeps the plant's
    parameters as a run input ``p`` (Monte-Carlo campaigns).

    Raises
    ------
    DimensionError
        When the plant measures another number of outputs than the design reads.
    """
    check_outputs(design, plant)
    sc = sampled_controller(design)
    steps = DEFAULT_SUBSTEPS if substeps is None else substeps
    loop = plant_loop(plant, controller_function(sc, mode, tunable=tunable), design.T,
                      substeps=steps, record=list(sc.record_layout),
                      parameters_as_input=parameters_as_input)
    return sc, loop


def design_simulator(design, plant: SymbolicPlant, mode: str = "adaptive", *,
                     substeps: int | None = None, chunk: int = 2000, compile: bool = True,
                     cache=None) -> tuple[SampledController, Simulator]:
    """:func:`design_closed_loop`, wrapped in a (compiled, disk-cached) :class:`Simulator`."""
    sc, loop = design_closed_loop(design, plant, mode, substeps=substeps)
    return sc, Simulator(loop, chunk=chunk, compile=compile, cache=cache)


def simulate_design(design, plant: SymbolicPlant, *, t_final: float, y_c: Signal = 0.0,
                    d: Signal = 0.0, gate: Signal = 1.0, mode: str = "adaptive", x0=None,
                    t0: float = 0.0, bounds: Mapping[str, float | tuple[float, float]] | None
                    = None, on_divergence: str = "record", compile: bool = True) -> SimResult:
    """Simulate ``plant`` under ``design`` from ``t0`` to ``t_final`` (s).

    Parameters
    ----------
    y_c : float, array (N,) or callable t -> (N,)
        Command of the regulated output (its unit).
    d : float, array or callable
        Disturbance input(s) of the plant (zero when the plant has none).
    gate : float, array or callable
        1 while the adaptive element is on, 0 while it is off.
    mode : ``"adaptive"``, ``"linear"`` or ``"open"``
    x0 : array_like, shape (n,), optional
        Initial plant state (default: the origin).
    bounds : mapping, optional
        Divergence bounds by signal or state name (see :class:`adaug.sim.Simulator`).

    Returns
    -------
    SimResult
        Signals ``x``, ``u``, ``y``, ``y_c``, and the controller's ``u_lc``, ``u_ad``,
        ``u_nn``, ``u_dc``, ``y_l``, ``norm_M``, ``norm_N``, ``w``, ``fp_step``.
    """
    sc, sim = design_simulator(design, plant, mode, compile=compile)
    nd = len(plant.disturbances)

    def sig(v: Signal):
        return v if callable(v) else (lambda t, v=v: np.broadcast_to(
            np.asarray(v, dtype=float), np.shape(t)) if np.ndim(v) == 0 else np.asarray(v))

    ycf, gf, df = sig(y_c), sig(gate), sig(d)

    def w(t):
        return np.stack([np.broadcast_to(ycf(t), np.shape(t)),
                         np.broadcast_to(gf(t), np.shape(t))], axis=1)

    def dist(t):
        return (np.reshape(df(t), (len(t), nd)) if nd else np.zeros((len(t), 0)))

    x0 = np.zeros(plant.n) if x0 is None else np.asarray(x0, dtype=float)
    res = sim.run(x0, c0=sc.initial_state(), t0=t0, t_final=t_final, y_c=w, d=dist,
                  bounds=bounds, on_divergence=on_divergence)
    check_fixed_point(design, res)
    return res


def check_fixed_point(design, res: SimResult) -> None:
    """With ``u_in_eta = "fixed-point"``, raise if the unrolled iteration did not converge.

    Raises
    ------
    AssumptionViolated
        At the first sample whose last iteration step exceeds the tolerance: the map
        ``u -> u_lc - u_nn(eta(u))`` is not a contraction there (Assumption 2 for the network).
    """
    nn = design.nn
    if nn.u_in_eta != "fixed-point" or nn.n_u == 0:
        return
    step = np.asarray(res["fp_step"], dtype=float).reshape(-1)
    u = np.asarray(res["u"], dtype=float).reshape(-1)
    bad = np.flatnonzero(~(step <= nn.fixed_point_tol * np.maximum(1.0, np.abs(u))))
    if bad.size:
        k = int(bad[0])
        raise AssumptionViolated(
            f"the fixed-point iteration for u(t) in eta did not converge in "
            f"{nn.fixed_point_maxiter} iterations at t = {res.t[k]:.4g} s (last step "
            f"{step[k]:.3g}): u -> u_lc - u_nn(eta(u)) is not a contraction there (Assumption 2 "
            "for the network); use u_in_eta='previous' or reduce the weights' gain on u(t)"
        )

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
    ``design.C_meas`` (regulated output first). The loop is :func:`adaug.sim.plant_loop` of
    ``plant`` and :func:`adaug.sim.controller_function`, at the design's sample time, with
    the controller's records (:attr:`SampledController.record_layout`) named.

    Parameters
    ----------
    design : AugmentedDesign
        The augmented design.
    plant : SymbolicPlant
        The plant to simulate (the truth model, or the model itself).
    mode : {"adaptive", "nn-frozen", "linear", "open"}, default "adaptive"
        The controller's mode (see :func:`adaug.sim.controller_function`).
    tunable : bool, default False
        The loop's command input is ``w = (y_c, g)``, or ``(y_c, g, Gamma_M, Gamma_N, k)``
        with ``tunable`` (the gains of (22) at run time).
    substeps : int, optional
        RK4 steps per sample (default :data:`DEFAULT_SUBSTEPS`).
    parameters_as_input : bool, default False
        Keep the plant's parameters as a run input ``p`` (Monte-Carlo campaigns) instead of
        substituting their values.

    Returns
    -------
    tuple of (SampledController, ClosedLoop)
        The discretised controller (its :meth:`~SampledController.initial_state` starts a
        run) and the loop.

    Raises
    ------
    DimensionError
        When the plant measures another number of outputs than the design reads.
    UnknownNameError
        ``mode`` is not one of :data:`adaug.sim.MODES`.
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
    """:func:`design_closed_loop`, wrapped in a (compiled, disk-cached) :class:`Simulator`.

    Parameters
    ----------
    design : AugmentedDesign
        The augmented design.
    plant : SymbolicPlant
        The plant to simulate; it measures the outputs the design reads.
    mode : {"adaptive", "nn-frozen", "linear", "open"}, default "adaptive"
        The controller's mode (see :func:`adaug.sim.controller_function`).
    substeps : int, optional
        RK4 steps per sample (default :data:`DEFAULT_SUBSTEPS`).
    chunk : int, default 2000
        Samples per call of the chunk function when the loop runs without native code (see
        :class:`Simulator`).
    compile : bool, default True
        Compile the loop to native code (see :class:`Simulator`).
    cache : path, optional
        Cache directory of the compiled code (default :func:`adaug.sim.cache_dir`).

    Returns
    -------
    tuple of (SampledController, Simulator)
        The discretised controller and the simulator of the loop (command input
        ``w = (y_c, g)``).

    Raises
    ------
    DimensionError
        When the plant measures another number of outputs than the design reads.
    UnknownNameError
        ``mode`` is not one of :data:`adaug.sim.MODES`.
    CompilationError
        A C compiler was found but failed.
    """
    sc, loop = design_closed_loop(design, plant, mode, substeps=substeps)
    return sc, Simulator(loop, chunk=chunk, compile=compile, cache=cache)


def simulate_design(design, plant: SymbolicPlant, *, t_final: float, y_c: Signal = 0.0,
                    d: Signal = 0.0, gate: Signal = 1.0, mode: str = "adaptive", x0=None,
                    t0: float = 0.0, bounds: Mapping[str, float | tuple[float, float]] | None
                    = None, on_divergence: str = "record", compile: bool = True) -> SimResult:
    """Simulate ``plant`` under ``design`` from ``t0`` to ``t_final`` (s).

    The sampled-data loop of :func:`design_closed_loop` (``plant`` by RK4 with
    :data:`DEFAULT_SUBSTEPS` steps per sample, inputs held over the sample), from the plant
    state ``x0`` and the controller's initial state
    (:meth:`~adaug.sim.SampledController.initial_state`), run by a :class:`Simulator` over
    ``N = floor((t_final - t0) / T) + 1`` samples ``t_k = t0 + k T``, ``T = design.T``.

    Parameters
    ----------
    design : AugmentedDesign
        The augmented design.
    plant : SymbolicPlant
        The plant to simulate (the truth model); its measured outputs are those the design
        reads, regulated output first.
    t_final : float
        Time of the last sample, s.
    y_c : float, array (N,) or callable t (N,) -> (N,), default 0
        Command of the regulated output (its unit), held over each sample.
    d : float, array (N,) / (N, n_d) or callable t -> (N,) / (N, n_d), default 0
        Disturbance input(s) of the plant (ignored when the plant has none).
    gate : float, array (N,) or callable, default 1
        ``g``: 1 while the adaptive element is on, 0 while it is off.
    mode : {"adaptive", "nn-frozen", "linear", "open"}, default "adaptive"
        The controller's mode (see :func:`adaug.sim.controller_function`).
    x0 : array_like, shape (n,), optional
        Initial plant state, units of the states (default: the origin).
    t0 : float, default 0
        Time of the first sample, s.
    bounds : mapping, optional
        Divergence bounds by signal or state name (see :meth:`adaug.sim.Simulator.run`).
        Default: :func:`adaug.sim.default_bounds`, the plant's states, outputs and ``u``
        within ``DIVERGENCE_FACTOR * max(1, |x0|, |y_c|)``; ``{}``: only non-finite values
        count as divergence.
    on_divergence : {"record", "raise"}, default "record"
        At the first non-finite or out-of-bounds sample: return the run up to it
        (``result.diverged`` is True), or raise :class:`~adaug.errors.SimulationDiverged`.
    compile : bool, default True
        Compile the loop to native code (disk-cached, :func:`adaug.sim.cache_dir`); False,
        or no C compiler, runs it in CasADi's virtual machine (same results, slower).

    Returns
    -------
    SimResult
        Signals ``x`` (N, n), ``u``, ``y`` (N,) or (N, p), ``y_c`` (N, 2: the command and
        the gate ``g``), and the controller's ``u_lc``, ``u_ad``, ``u_nn``, ``u_dc``,
        ``y_l``, ``norm_M``, ``norm_N``, ``w``, ``fp_step``
        (:attr:`~adaug.sim.SampledController.record_layout`).

    Raises
    ------
    DimensionError
        The plant measures another number of outputs than the design reads, or ``x0`` has
        another number of entries than the plant has states.
    UnknownNameError
        ``mode`` is not one of :data:`adaug.sim.MODES`.
    SimulationDiverged
        With ``on_divergence="raise"``, at the first non-finite or out-of-bounds sample.
    AssumptionViolated
        With ``design.nn.u_in_eta = "fixed-point"``: the iteration did not converge at some
        sample (Assumption 2 for the network).

    Examples
    --------
    A cart of 2 kg pushed by a force, ``m x'' = F``, the model its linearisation:

    >>> import numpy as np
    >>> import sympy as sp
    >>> from adaug.modeling import (LinearNormalForm, Parameter, ParameterSet,
    ...                             from_mechanical, linearize)
    >>> from adaug.sim import simulate_design
    >>> from adaug.synthesis import LinearController, NNSettings, augmented_design
    >>> x, v, a, F, m = sp.symbols("x v a F m")
    >>> plant = from_mechanical("cart", q=(x,), qd=(v,), qdd=(a,), equations=[m * a - F],
    ...                         input=F, input_unit="N", q_units=("m",), outputs=[("x", x)],
    ...                         regulated="x",
    ...                         parameters=ParameterSet.of([Parameter(m, 2.0, "kg", "assumed")]))
    >>> model = LinearNormalForm.from_transfer_function(linearize(plant).transfer_function())
    >>> ctl = LinearController.pole_placement(model, model.C, [-2 + 1j, -2 - 1j], [-10, -11])
    >>> design = augmented_design(model, ctl, nn=NNSettings(n_hidden=3, n_y=2),
    ...                           observer_poles=[-30, -31])
    >>> res = simulate_design(design, plant, t_final=10.0, y_c=0.5)
    >>> len(res), float(res.t[-1])         # floor(10 s / 1 ms) + 1 samples
    (10001, 10.0)

    The plant is its model: RK4 integrates ``x'' = F / m`` with ``F`` held exactly, so ``y``
    equals the reference model ``y_l``, the error signals stay zero and the network (zero
    initial weights) adds nothing. ``y_l`` settles at ``y_c`` (the plant's integrator gives
    unit static gain), its slowest poles ``-2 +- 1j`` decaying as ``exp(-2 t)``, ``2e-9``
    at 10 s:

    >>> bool(np.abs(res["y"] - res["y_l"]).max() < 1e-9)
    True
    >>> bool(np.abs(res["u_ad"]).max() < 1e-9)
    True
    >>> bool(abs(res["y"][-1] - 0.5) < 1e-6)
    True
    """
    sc, sim = design_simulator(design, plant, mode, compile=compile)
    nd = len(plant.disturbances)

    ycf, gf, df = _signal("y_c", y_c, None), _signal("gate", gate, None), _signal("d", d, nd)

    def w(t):
        return np.stack([ycf(t), gf(t)], axis=1)

    def dist(t):
        return df(t) if nd else np.zeros((len(t), 0))

    x0 = np.zeros(plant.n) if x0 is None else np.asarray(x0, dtype=float)
    res = sim.run(x0, c0=sc.initial_state(), t0=t0, t_final=t_final, y_c=w, d=dist,
                  bounds=bounds, on_divergence=on_divergence)
    check_fixed_point(design, res)
    return res


def _signal(name: str, value: Signal, width: int | None) -> Callable[[np.ndarray], np.ndarray]:
    """``t`` (N,) -> the signal at those times, shape (N,) (``width`` None) or (N, width).

    A number (or, with ``width``, a row of ``width`` numbers) is held constant; an array must
    have one value (row) per sample; a callable is evaluated on the sample times. Any other
    shape is refused rather than reshaped, so that a transposed array is not read wrongly.
    """
    f = value if callable(value) else (lambda t, v=np.asarray(value, dtype=float): v)

    def at(t: np.ndarray) -> np.ndarray:
        n = np.shape(t)[0]
        shape = (n,) if width is None else (n, width)
        v = np.asarray(f(t), dtype=float)
        if v.shape == shape:
            return v
        if v.ndim == 0 or (width is not None and v.shape == (width,)):
            return np.broadcast_to(v, shape)
        if width == 1 and v.shape == (n,):
            return v.reshape(shape)
        per_sample = f"({n},)" if width is None else f"({n}, {width})"
        raise DimensionError(
            f"{name} has shape {v.shape}; expected a number, an array of shape {per_sample} "
            f"(one value per sample at t = t0 + k T, {n} samples) or a callable of the sample "
            f"times returning that shape")

    return at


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

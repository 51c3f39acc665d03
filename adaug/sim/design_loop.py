"""A design and a plant as one compiled sampled-data loop: the simulation entry point.

:func:`simulate_design` is what a user calls with their own plant (a
:class:`~adaug.modeling.plant.SymbolicPlant`) and design (an
:class:`~adaug.synthesis.design.AugmentedDesign`); the paper's scenarios use the same pieces.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping

import numpy as np

from adaug.errors import AdaugError, AssumptionViolated, DimensionError, SimulationDiverged
from adaug.modeling.linear import linearize
from adaug.modeling.plant import SymbolicPlant
from adaug.sim.augmented import SampledController, controller_function, sampled_controller
from adaug.sim.bounds import DivergenceBounds, check_bounds, envelope_bounds, merged
from adaug.sim.loop import DIVERGENCE_FACTOR, ClosedLoop, Simulator, plant_loop, sample_count
from adaug.sim.result import SimResult
from adaug.synthesis.sampled import zoh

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
        Divergence bounds ``{name: b}`` (``|value| <= b``) or ``{name: (lo, hi)}`` by signal
        (``x``, ``y``, ``u``, a controller signal), state or output name
        (:func:`adaug.sim.bounds.bound_names`; :func:`adaug.sim.bounds.region_bounds` makes
        them from the region the design was verified on). They replace the defaults of the
        signals they name; the others keep theirs. The defaults
        (:func:`divergence_bounds`): the regulated output within
        :data:`~adaug.sim.bounds.DIVERGENCE_BOUND_FACTOR` (2) times the reference model's
        envelope on the command (with the linear controller's own response to ``d`` and
        ``x0`` as its floor), every state, output and ``u`` within
        ``DIVERGENCE_FACTOR * max(1, |x0|, |y_c|)`` (:func:`adaug.sim.default_bounds`).
    on_divergence : {"record", "raise"}, default "record"
        At the first non-finite or out-of-bounds sample: return the run up to it
        (``result.diverged`` is True; ``metadata["divergence_message"]`` says which bound it
        left and where that bound comes from), or raise
        :class:`~adaug.errors.SimulationDiverged`.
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
    ParameterError
        A bound that names no signal of the run (the message lists those that exist), or
        whose value is not a positive finite number or a finite pair ``lo < hi``.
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

    Its bound on ``y`` is twice the reference model's envelope: ``y_l`` overshoots the
    0.5 m command to 0.636 m, so a run is flagged once ``|y|`` passes 1.272 m.

    >>> round(float(np.abs(res["y_l"]).max()), 3), np.round(res.metadata["bounds"]["y[x]"], 3)
    (0.636, array([-1.272,  1.272]))
    """
    run = dict(t_final=t_final, y_c=y_c, d=d, gate=gate, x0=x0, t0=t0, bounds=bounds,
               on_divergence=on_divergence)
    return design_runs(design, plant, [run], mode=mode, compile=compile)[0]()


class PreparedRun:
    """One run of :func:`design_runs`, ready to go: call it to simulate.

    Attributes
    ----------
    limits : DivergenceBounds
        The run's divergence bounds (:func:`divergence_bounds`), to pass on to runs of
        another design that has the same bounds (``design_runs(..., limits=...)``).
    """

    def __init__(self, sim: Simulator, sc: SampledController, design, kwargs: dict,
                 limits: DivergenceBounds, on_divergence: str):
        self._sim, self._sc, self._design = sim, sc, design
        self._kwargs, self.limits, self._on_divergence = kwargs, limits, on_divergence

    def __call__(self) -> SimResult:
        """The run: what :func:`simulate_design` returns (and raises) for it. The compiled
        loop releases the GIL, so runs called from several threads run in parallel."""
        limits = self.limits
        res = self._sim.run(**self._kwargs, bounds=limits, on_divergence="record")
        res = _explained(res, limits)
        res.metadata["bounds"] = dict(limits)
        if res.diverged and self._on_divergence == "raise":
            raise SimulationDiverged(res.metadata["divergence_message"],
                                     time=res.metadata["divergence_time"],
                                     signal=res.metadata["divergence_signal"])
        check_fixed_point(self._design, res)
        return res


#: the keyword arguments of :func:`simulate_design` a run of :func:`design_runs` may give
RUN_KEYS = ("t_final", "y_c", "d", "gate", "x0", "t0", "bounds", "on_divergence")


def design_runs(design, plant: SymbolicPlant, runs, *, mode: str = "adaptive",
                compile: bool = True, limits=None) -> list[PreparedRun]:
    """Runs of :func:`simulate_design` on one compiled loop, prepared to be called (from
    threads, to run them in parallel).

    The loop is built and compiled once, here; so are each run's inputs and divergence
    bounds. Each :class:`PreparedRun` then only runs the compiled loop, which releases the
    GIL, and checks its result: calling it returns what :func:`simulate_design` with the
    same arguments returns, bit for bit (:func:`simulate_design` is this with one run).

    Parameters
    ----------
    design : AugmentedDesign
        The design.
    plant : SymbolicPlant
        The plant.
    runs : sequence of mapping
        Each run's keyword arguments of :func:`simulate_design` (:data:`RUN_KEYS`;
        ``t_final`` required).
    mode : str, default "adaptive"
        The controller mode of every run.
    compile : bool, default True
        As in :func:`simulate_design`.
    limits : sequence of DivergenceBounds or None, optional
        Per run, its divergence bounds when they are known already (the
        :attr:`PreparedRun.limits` of the same run of a design whose bounds are the same:
        :func:`divergence_bounds` depends on the reference model, the linear controller and
        the run's inputs only); None: computed.

    Returns
    -------
    list of PreparedRun
        In the order of ``runs``.

    Raises
    ------
    TypeError
        A run with a key that is not one of :data:`RUN_KEYS`, or without ``t_final``.
    DimensionError, UnknownNameError, ParameterError
        As :func:`simulate_design`, before any run.
    """
    from adaug.sim.sensors import parameter_vector  # sensors builds on this module

    runs = [dict(r) for r in runs]
    for r in runs:
        bad = sorted(set(r) - set(RUN_KEYS))
        if bad or "t_final" not in r:
            raise TypeError(f"design_runs: a run takes t_final and optionally "
                            f"{', '.join(RUN_KEYS[1:])}; got {sorted(r)}")
    if limits is not None and len(limits) != len(runs):
        raise ValueError(f"design_runs: limits has {len(limits)} entries for {len(runs)} runs")
    # the plant's parameters as a run input, as adaug montecarlo and the FMU take them: one
    # expression graph for the three, so they give the same bits (values substituted by
    # SymPy are folded into other constants and differ in the last place)
    sc, loop = design_closed_loop(design, plant, mode, parameters_as_input=True)
    sim = Simulator(loop, compile=compile)
    out = []
    for i, r in enumerate(runs):
        t_final, t0 = r["t_final"], r.get("t0", 0.0)
        ycf, gf, dist = _run_signals(plant, r.get("y_c", 0.0), r.get("gate", 1.0),
                                     r.get("d", 0.0))

        def w(t, ycf=ycf, gf=gf):
            return np.stack([ycf(t), gf(t)], axis=1)

        x0 = _initial_state(plant, r.get("x0"))
        lim = None if limits is None else limits[i]
        if lim is None:
            lim = divergence_bounds(design, plant, t_final=t_final, y_c=ycf, d=dist, x0=x0,
                                    t0=t0, mode=mode, bounds=r.get("bounds"),
                                    compile=compile)
        kwargs = dict(x0=x0, c0=sc.initial_state(), t0=t0, t_final=t_final, y_c=w, d=dist,
                      p=parameter_vector(plant) if loop.n_p else None)  # a plant may have none
        out.append(PreparedRun(sim, sc, design, kwargs, lim, r.get("on_divergence",
                                                                   "record")))
    return out


def _run_signals(plant: SymbolicPlant, y_c: Signal, gate: Signal, d: Signal):
    """The command, gate and disturbance of a run as functions of the sample times."""
    nd = len(plant.disturbances)
    ycf, gf, df = _signal("y_c", y_c, None), _signal("gate", gate, None), _signal("d", d, nd)

    def dist(t):
        return df(t) if nd else np.zeros((len(t), 0))

    return ycf, gf, dist


def _initial_state(plant: SymbolicPlant, x0) -> np.ndarray:
    x = np.zeros(plant.n) if x0 is None else np.asarray(x0, dtype=float).ravel()
    if x.shape != (plant.n,):
        raise DimensionError(f"x0 must have {plant.n} entries (the states of {plant.name}: "
                             f"{', '.join(map(str, plant.states))}), found {x.size}")
    return x


def divergence_bounds(design, plant: SymbolicPlant, *, t_final: float, y_c: Signal = 0.0,
                      d: Signal = 0.0, x0=None, t0: float = 0.0, mode: str = "adaptive",
                      bounds: Mapping | None = None, compile: bool = True
                      ) -> DivergenceBounds:
    """The divergence bounds of a run of ``design`` on ``plant`` (:mod:`adaug.sim.bounds`).

    What :func:`simulate_design` (and :func:`adaug.sim.ablation`,
    :func:`adaug.sim.monte_carlo`) run with, in the order applied: every state, output and
    ``u`` within ``DIVERGENCE_FACTOR * max(1, |x0|, |y_c|)`` (only an overflow stops there);
    the regulated output within :data:`~adaug.sim.bounds.DIVERGENCE_BOUND_FACTOR` times the
    envelope ``E`` of :func:`adaug.sim.bounds.envelope_bounds` (the reference model on the
    command; with a disturbance or an initial state, at least the linear controller's own
    response to them, :func:`linear_response_peak`); then ``bounds``, which replace those of
    the signals they name.

    Parameters
    ----------
    design : AugmentedDesign
        The design.
    plant : SymbolicPlant
        The plant of the run.
    t_final : float
        Last sample time, s.
    y_c, d, x0, t0
        Command, disturbance, initial state and first sample time, as in
        :func:`simulate_design`.
    mode : str, default "adaptive"
        The run's controller mode; ``"open"`` gets no envelope bound.
    bounds : mapping, optional
        The caller's bounds (``{name: b}`` or ``{name: (lo, hi)}``,
        :func:`adaug.sim.bounds.check_bounds`); those of a
        :class:`~adaug.sim.bounds.DivergenceBounds` (:func:`adaug.sim.bounds.region_bounds`)
        keep their reasons. Giving the regulated output's (``y`` or ``y[<name>]``) skips the
        envelope rule.
    compile : bool, default True
        Compile the linear controller's run of the floor (see :func:`simulate_design`).

    Returns
    -------
    DivergenceBounds
        ``{label: (lo, hi)}`` for :meth:`adaug.sim.Simulator.run`, with the reason of each.

    Raises
    ------
    ParameterError
        A bound of ``bounds`` that names no signal of the run or has a bad value.
    DimensionError
        ``x0``, ``y_c`` or ``d`` of the wrong shape.

    Examples
    --------
    The two-mass drive of ``examples/two_mass_drive.py`` (its design's reference model
    overshoots a 0.5 rad step to 0.563 rad within 5 s), with a bound of your own on ``u``:

    >>> from adaug.plant_file import load_setup
    >>> from adaug.sim import divergence_bounds
    >>> s = load_setup("examples/two_mass_drive.py:setup")
    >>> b = divergence_bounds(s.design, s.plant, t_final=5.0, y_c=0.5, bounds={"u": 20})
    >>> [round(v, 3) for v in b["y[theta_m]"]], b["u"]
    ([-1.126, 1.126], (-20.0, 20.0))
    >>> b.reasons["y[theta_m]"]
    '2 times the reference envelope 0.563 (max |y_l|, the reference model on the command)'
    """
    user = check_bounds(bounds, plant)  # bad names and values fail before any run
    x0 = _initial_state(plant, x0)
    ycf, _, dist = _run_signals(plant, y_c, 1.0, d)
    t = t0 + design.T * np.arange(sample_count(None, t_final, t0, design.T))
    yc, D = ycf(t), dist(t)
    scale = max(1.0, float(np.max(np.abs(x0), initial=0.0)),
                float(np.max(np.abs(yc), initial=0.0)))
    generic = DivergenceBounds(dict.fromkeys(("x", "y", "u"), DIVERGENCE_FACTOR * scale),
                               dict.fromkeys(("x", "y", "u"), "the generic bound "
                                             "DIVERGENCE_FACTOR * max(1, |x0|, |y_c|)"))
    env = DivergenceBounds()
    if mode != "open" and not ({"y", f"y[{plant.output_names[0]}]"} & set(user)):
        floor = 0.0
        if np.any(D) or np.any(x0):
            floor = linear_response_peak(design, plant, t, D, x0, compile=compile)
        env = envelope_bounds(design, plant, yc, x0=x0, floor=floor)
    reasons = getattr(bounds, "reasons", {})
    mine = DivergenceBounds(user, {k: reasons.get(k, "given as bounds=") for k in user})
    return merged(generic, env, mine)


def linear_response_peak(design, plant: SymbolicPlant, t: np.ndarray, D: np.ndarray, x0,
                         *, substeps: int | None = None, compile: bool = True) -> float:
    """Peak ``|y|`` of the linear controller alone on ``plant`` under a disturbance and an
    initial state, without a command: the floor of the envelope rule
    (:mod:`adaug.sim.bounds`).

    Parameters
    ----------
    design : AugmentedDesign
        The design (its linear controller runs, mode ``"linear"``).
    plant : SymbolicPlant
        The plant.
    t : numpy.ndarray, shape (N,)
        The sample times, s.
    D : numpy.ndarray, shape (N, n_d)
        The disturbance at those times.
    x0 : array_like, shape (n,)
        Initial plant state.
    substeps : int, optional
        RK4 steps per sample (default :data:`DEFAULT_SUBSTEPS`).
    compile : bool, default True
        Compile the loop (see :func:`simulate_design`).

    Returns
    -------
    float
        ``max |y|`` of the regulated output over the run; 0 when the linear controller alone
        does not hold the plant, so that its response sets no scale: the sampled loop of the
        controller and the plant's linearisation at the origin is unstable, or the run
        leaves its (generic) bounds.
    """
    if not linear_loop_stable(design, plant):
        return 0.0
    sc, sim = design_simulator(design, plant, "linear", substeps=substeps, compile=compile)
    W = np.zeros((len(t), 2))
    W[:, 1] = 1.0
    res = sim.run(np.asarray(x0, dtype=float), c0=sc.initial_state(), t0=float(t[0]),
                  n_samples=len(t), y_c=W, d=np.asarray(D).reshape(len(t), -1),
                  on_divergence="record")
    if res.diverged:
        return 0.0
    y = np.asarray(res["y"]).reshape(len(res.t), -1)[:, 0]
    return float(np.max(np.abs(y)))


def linear_loop_stable(design, plant: SymbolicPlant) -> bool:
    """Whether the design's linear controller, sampled at ``T``, stabilises the plant's
    linearisation at the origin (zero-order hold; spectral radius below 1).

    Parameters
    ----------
    design : AugmentedDesign
        The design (its controller as the loop runs it, ``design.sampled``).
    plant : SymbolicPlant
        The plant.

    Returns
    -------
    bool
        True also when the plant has no linearisation at the origin (not an equilibrium):
        then nothing is known against it.
    """
    try:
        lin = linearize(plant)
    except AdaugError:
        return True
    ctl, smp = design.controller, design.sampled
    Ad, Bd = zoh(lin.A, lin.B[:, :1], design.T)
    C = lin.C
    A = np.block([[Ad - Bd @ ctl.d_c.reshape(1, -1) @ C, Bd @ ctl.c_c.reshape(1, -1)],
                  [-smp.Gam_c @ C, smp.Phi_c]])
    return bool(np.abs(np.linalg.eigvals(A)).max(initial=0.0) < 1.0)


def _explained(res: SimResult, limits: DivergenceBounds) -> SimResult:
    """``res`` with its divergence message saying where the bound it left comes from."""
    meta = res.metadata
    label = meta.get("divergence_signal")
    if not res.diverged or label is None or "divergence_message" not in meta:
        return res
    keys = [label]
    if label.endswith("]"):
        signal, inner = label[:-1].split("[", 1)
        keys += [inner, signal] if signal == "x" else [signal]
    order = list(limits)
    applied = [k for k in keys if k in limits]
    if not applied:
        return res
    key = max(applied, key=order.index)  # the bound of that row: the last one given
    why = limits.reasons.get(key, "")
    head, sep, tail = meta["divergence_message"].partition(" at t = ")
    meta["divergence_message"] = (head + (f" ({why})" if why else "") + sep + tail.replace(
        "widen `bounds`", "widen it (bounds=, PlantSetup(bounds=...) or --bounds)"))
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

"""Sensors and actuator between a plant and its sampled controller: quantisation, noise,
dropout, saturation, rate limit and input delay, as one CasADi wrapper.

The wrapper's data (noise sequence, quanta, dropout flag, delay fraction, limits) enter as
extra columns of the controller's command input ``w``, so one compiled loop serves every
combination of them; the plant's parameters are a run input, so the same loop also serves
parameter studies (:func:`adaug.sim.monte_carlo`) and parameter steps.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import casadi
import numpy as np

from adaug.errors import ParameterError
from adaug.sim.augmented import controller_function, sampled_controller
from adaug.sim.design_loop import DEFAULT_SUBSTEPS, check_outputs
from adaug.sim.loop import Simulator, plant_loop

#: "no limit" for u_max and the rate (finite: the record of w must stay finite)
NO_LIMIT = 1e12


def n_fault_inputs(p: int) -> int:
    """Width of the command input ``w`` of :func:`fault_controller` for ``p`` outputs, without
    the three gains (:attr:`FaultInputLayout.width` counts them)."""
    return FaultInputLayout(p).gains.start


@dataclass(frozen=True)
class FaultInputLayout:
    """The columns of the fault wrapper's command input ``w_f`` for ``p`` measured outputs.

    ``w_f = (y_c, g, noise[p], quantum[p], drop, a, u_max, rate, gains[3])``: the one place
    this order is written. :func:`fault_controller` reads its input with :meth:`split`,
    :func:`fault_inputs` fills the numeric rows by the slices, and a closed-loop FMU builds
    its symbolic input with :meth:`pack`.

    Parameters
    ----------
    p : int
        Number of measured outputs (>= 1).

    Examples
    --------
    >>> lay = FaultInputLayout(2)
    >>> lay.width, lay.noise, lay.quantum, lay.u_max, lay.gains
    (13, slice(2, 4, None), slice(4, 6, None), 8, slice(10, 13, None))
    """

    p: int

    #: the fields in the order of ``w_f``, each a column or a slice of ``p`` or 3 columns
    FIELDS = ("y_c", "g", "noise", "quantum", "drop", "a", "u_max", "rate", "gains")
    #: the command and the adaptive switch (1: the element on), the first two columns
    y_c = 0
    g = 1

    def __post_init__(self) -> None:
        if isinstance(self.p, bool) or not isinstance(self.p, int | np.integer) or self.p < 1:
            raise ParameterError(f"the number of measured outputs p must be an integer >= 1, "
                                 f"found {self.p!r}")

    @property
    def noise(self) -> slice:
        """Sensor noise added to each measurement, ``p`` columns."""
        return slice(2, 2 + self.p)

    @property
    def quantum(self) -> slice:
        """Encoder quantum of each output (0: exact), ``p`` columns."""
        return slice(2 + self.p, 2 + 2 * self.p)

    @property
    def drop(self) -> int:
        """1: the measurement is dropped (the last one held)."""
        return 2 + 2 * self.p

    @property
    def a(self) -> int:
        """Delay fraction of the input update in [0, 1]."""
        return 3 + 2 * self.p

    @property
    def u_max(self) -> int:
        """Limit of ``|u|`` (:data:`NO_LIMIT` for none)."""
        return 4 + 2 * self.p

    @property
    def rate(self) -> int:
        """Limit of ``|du/dt|`` (:data:`NO_LIMIT` for none)."""
        return 5 + 2 * self.p

    @property
    def gains(self) -> slice:
        """``(Gamma_M, Gamma_N, k)`` of (22), 3 columns."""
        return slice(6 + 2 * self.p, 9 + 2 * self.p)

    @property
    def width(self) -> int:
        """Number of columns of ``w_f``: ``9 + 2 p``."""
        return 9 + 2 * self.p

    def split(self, w) -> dict:
        """The fields of one input vector ``w`` (CasADi or NumPy, length :attr:`width`).

        Parameters
        ----------
        w : casadi.SX or numpy.ndarray
            The input vector.

        Returns
        -------
        dict
            Field name (:attr:`FIELDS`) -> its entry or entries of ``w``.
        """
        return {name: w[getattr(self, name)] for name in self.FIELDS}

    def pack(self, *, y_c, g, gains, noise=0.0, quantum=0.0, drop=0.0, a=0.0,
             u_max=NO_LIMIT, rate=NO_LIMIT) -> casadi.SX:
        """The symbolic input vector ``w_f`` from its fields (defaults: no fault).

        Parameters
        ----------
        y_c, g : casadi.SX or float
            Command and adaptive switch.
        gains : casadi.SX, shape (3,)
            ``(Gamma_M, Gamma_N, k)`` of (22).
        noise, quantum : casadi.SX of shape (p,) or float, default 0
            Sensor noise and encoder quanta (a number: the same for every output).
        drop, a : casadi.SX or float, default 0
            Dropout flag and delay fraction.
        u_max, rate : casadi.SX or float, default :data:`NO_LIMIT`
            Input limits.

        Returns
        -------
        casadi.SX, shape (width,)
            The fields in the order of :attr:`FIELDS`.
        """
        def wide(v):  # a number is the same for every output
            if isinstance(v, casadi.SX):
                return v
            return casadi.SX(np.broadcast_to(np.asarray(v, dtype=float), (self.p,)).copy())
        return casadi.vertcat(y_c, g, wide(noise), wide(quantum), drop, a, u_max, rate, gains)


def fault_controller(sc, mode: str = "adaptive") -> casadi.Function:
    """The sampled controller of ``sc`` behind faulty sensors and a faulty actuator.

    ``ctrl_fault(c_f, y, w_f) -> (u, c_f_next, record)`` with

    - ``c_f = (c, y_held[p], u_last)``: the controller state, the last measurement used, the
      last (saturated, rate-limited) input;
    - ``w_f = (y_c, g, noise[p], quantum[p], drop, a, u_max, rate, gains[3])``: the gains
      ``(Gamma_M, Gamma_N, k)`` of (22) are inputs (:func:`design_gains`); ``quantum = 0`` means no
      quantisation; ``drop = 1`` holds ``y_held``; ``a`` in [0, 1] is the delay fraction of
      the input update (1: one sample of delay); ``u_max``, ``rate`` (V, V/s; a huge
      value for none);
    - ``record = (controller record, u_cmd, y_meas[p])``.

    Measured: ``y_meas = drop y_held + (1 - drop) (q round(y / q) + noise)``. Applied:
    ``u_rl = u_last + clip(clip(u_cmd, +-u_max) - u_last, +-rate T)`` (exactly
    ``clip(u_cmd, +-u_max)`` within the rate limit),
    ``u = (1 - a) u_rl + a u_last``. The controller's own buffers keep ``u_cmd`` (it does not
    measure the actuator).

    Parameters
    ----------
    sc : SampledController
        The discretised design (:func:`adaug.sim.sampled_controller`).
    mode : {"adaptive", "nn-frozen", "linear", "open"}, default "adaptive"
        The controller's mode (see :func:`adaug.sim.controller_function`).

    Returns
    -------
    casadi.Function
        ``adaug_ctrl_fault_<mode>(c[n_state + p + 1], y[p], w[9 + 2 p]) -> (u, c_next,
        record)``, the record that of ``sc.record_layout`` followed by ``u_cmd`` and
        ``y_meas``.

    Raises
    ------
    UnknownNameError
        ``mode`` is not one of :data:`adaug.sim.MODES`.
    """
    base = controller_function(sc, mode, tunable=True)
    p, nc, T = sc.design.reference.p, sc.n_state, sc.T
    SX = casadi.SX
    lay = FaultInputLayout(p)
    cf, y, w = SX.sym("c", nc + p + 1), SX.sym("y", p), SX.sym("w", lay.width)
    c, y_held, u_last = cf[:nc], cf[nc:nc + p], cf[nc + p]
    f = lay.split(w)
    noise, q, drop, a, u_max, rate = (f[k] for k in ("noise", "quantum", "drop", "a", "u_max",
                                                     "rate"))
    yq = casadi.vertcat(*[casadi.if_else(q[i] > 0, q[i] * casadi.floor(y[i] / q[i] + 0.5), y[i])
                          for i in range(p)])
    y_meas = drop * y_held + (1 - drop) * (yq + noise)
    u_cmd, c_next, rec = base(c, y_meas, casadi.vertcat(f["y_c"], f["g"], f["gains"]))
    u_sat = casadi.fmin(casadi.fmax(u_cmd, -u_max), u_max)
    # within the rate limit u_rl is u_sat itself, not u_last + (u_sat - u_last): without
    # faults the wrapped loop is the plain one bit for bit (an FMU of it equals simulate_design)
    du = u_sat - u_last
    u_rl = casadi.if_else(casadi.fabs(du) <= rate * T, u_sat,
                          u_last + casadi.fmin(casadi.fmax(du, -rate * T), rate * T))
    u = (1 - a) * u_rl + a * u_last
    return casadi.Function(f"adaug_ctrl_fault_{mode.replace('-', '_')}", [cf, y, w],
                           [u, casadi.vertcat(c_next, y_meas, u_rl),
                            casadi.vertcat(rec, u_cmd, y_meas)],
                           ["c", "y", "w"], ["u", "c_next", "record"])


def fault_loop(design, plant, mode: str = "adaptive", *, substeps: int | None = None):
    """``(sc, Simulator)``: ``plant`` under ``design`` behind the fault wrapper.

    Any design and plant (a user's too); the plant's parameters are a run input ``p``
    (:func:`parameter_vector`), the command input is :func:`fault_inputs` (with the gains of
    (22) as inputs: the graph a closed-loop FMU runs), the controller state
    :func:`fault_state`.

    Parameters
    ----------
    design : AugmentedDesign
        The augmented design.
    plant : SymbolicPlant
        The plant to simulate; it measures the outputs the design reads.
    mode : {"adaptive", "nn-frozen", "linear", "open"}, default "adaptive"
        The controller's mode (see :func:`adaug.sim.controller_function`).
    substeps : int, optional
        RK4 steps per sample (default :data:`~adaug.sim.design_loop.DEFAULT_SUBSTEPS`).

    Returns
    -------
    tuple of (SampledController, Simulator)
        The discretised controller and the (compiled) simulator of the loop of
        :func:`fault_controller`; its records add ``u_cmd`` and ``y_meas`` to the
        controller's.

    Raises
    ------
    DimensionError
        The plant measures another number of outputs than the design reads.
    UnknownNameError
        ``mode`` is not one of :data:`adaug.sim.MODES`.
    """
    sc, loop = fault_closed_loop(design, plant, mode, substeps=substeps)
    return sc, Simulator(loop)


def fault_closed_loop(design, plant, mode: str = "adaptive", *, substeps: int | None = None,
                      parameters_as_input: bool = True):
    """``(sc, ClosedLoop)``: the loop :func:`fault_loop` simulates (and an FMU exports).

    Parameters
    ----------
    design : AugmentedDesign
        The augmented design.
    plant : SymbolicPlant
        The plant; it measures the outputs the design reads.
    mode : {"adaptive", "nn-frozen", "linear", "open"}, default "adaptive"
        The controller's mode.
    substeps : int, optional
        RK4 steps per sample (default :data:`~adaug.sim.design_loop.DEFAULT_SUBSTEPS`).
    parameters_as_input : bool, default True
        The plant's parameters as a run input ``p`` (False: their values substituted).

    Returns
    -------
    tuple of (SampledController, ClosedLoop)
        The discretised controller and the loop of :func:`fault_controller`.

    Raises
    ------
    DimensionError
        The plant measures another number of outputs than the design reads.
    UnknownNameError
        ``mode`` is not one of :data:`adaug.sim.MODES`.
    """
    check_outputs(design, plant)
    sc = sampled_controller(design)
    p = sc.design.reference.p
    loop = plant_loop(plant, fault_controller(sc, mode), sc.T,
                      substeps=DEFAULT_SUBSTEPS if substeps is None else substeps,
                      record=[*sc.record_layout, ("u_cmd", 1), ("y_meas", p)],
                      parameters_as_input=parameters_as_input)
    return sc, loop


def fault_inputs(command: np.ndarray, gate: np.ndarray, p: int, *, gains,
                 noise: np.ndarray | None = None,
                 quanta: np.ndarray | None = None) -> np.ndarray:
    """The command input ``w_f`` of :func:`fault_loop`'s controller, one row per sample.

    No dropout, no delay, no input limits: set those columns yourself (as
    :func:`adaug.paper.faults.simulate_faults` does).

    Parameters
    ----------
    command, gate : (N,)
        ``y_c`` (unit of the regulated output) and ``g`` (1: adaptive element on).
    p : int
        Number of measured outputs.
    gains : array_like, shape (3,)
        ``(Gamma_M, Gamma_N, k)`` of (22) (:func:`design_gains`): inputs of the loop, so
        that its graph is the one an FMU of it runs with tunable gains.
    noise : (N, p), optional
        Sensor noise added to each measurement (units of the outputs).
    quanta : (p,), optional
        Encoder quantum of each output (0: exact).

    Returns
    -------
    numpy.ndarray, shape (N, 9 + 2 p)
        ``(y_c, g, noise[p], quantum[p], drop = 0, a = 0, u_max, rate, gains[3])`` per
        sample, the limits at :data:`NO_LIMIT`.
    """
    lay = FaultInputLayout(p)
    W = np.zeros((len(command), lay.width))
    W[:, lay.gains] = np.asarray(gains, dtype=float).reshape(3)
    W[:, lay.y_c], W[:, lay.g] = command, gate
    if noise is not None:
        W[:, lay.noise] = noise
    if quanta is not None:
        W[:, lay.quantum] = quanta
    W[:, lay.u_max] = W[:, lay.rate] = NO_LIMIT
    return W


def design_gains(sc) -> np.ndarray:
    """``(Gamma_M, Gamma_N, k)`` of (22) of a sampled controller's design, for :func:`fault_inputs`.

    Parameters
    ----------
    sc : SampledController
        The discretised design.

    Returns
    -------
    numpy.ndarray, shape (3,)
        The gains of its NN settings.
    """
    nn = sc.design.nn
    return np.array([nn.gamma_M, nn.gamma_N, nn.k], dtype=float)


def fault_state(sc, plant, x0, c0=None) -> np.ndarray:
    """Initial state of the fault wrapper: ``(c0, y(x0), u_last = 0)``.

    Parameters
    ----------
    sc : SampledController
        The discretised design.
    plant : SymbolicPlant
        The plant; its measured outputs at ``x0`` are the first held measurement.
    x0 : array_like, shape (n,)
        Initial plant state.
    c0 : array_like, shape (n_state,), optional
        Initial controller state (default ``sc.initial_state()``).

    Returns
    -------
    numpy.ndarray, shape (n_state + p + 1,)
        ``(c0, y(x0), 0)``.
    """
    c0 = sc.initial_state() if c0 is None else np.asarray(c0, dtype=float)
    p = sc.design.reference.p
    y0 = np.asarray(plant.numeric_outputs()(np.asarray(x0, dtype=float)),
                    dtype=float).reshape(p)
    return np.concatenate([c0, y0, [0.0]])


def parameter_vector(truth, overrides: Mapping[str, float] | None = None) -> np.ndarray:
    """The truth model's parameter values in the order of its symbols, with ``overrides``.

    Raises
    ------
    ParameterError
        An override names no parameter of the model, or is not a finite number.
    """
    values = truth.parameters.values()
    names = [s.name for s in truth.parameters.symbols]  # a Symbol's name is its str()
    p0 = np.array([values[s] for s in truth.parameters.symbols], dtype=float)
    for name, v in (overrides or {}).items():
        if name not in names:
            raise ParameterError(f"unknown truth-model parameter {name!r} for {truth.name}; "
                                 f"known: {', '.join(names)}")
        if not math.isfinite(float(v)):
            raise ParameterError(f"parameter {name} = {v!r} is not a finite number")
        p0[names.index(name)] = float(v)
    return p0

"""Sampled-data closed loops: a continuous plant, a discrete controller, a chunked runner.

Per sample ``k`` (``t_k = t0 + k T``)::

    y_k              = h(x_k)                          measured outputs
    u_k, c_{k+1}, r_k = ctrl(c_k, y_k, y_c,k)           controller update
    x_{k+1}          = Phi_T(x_k, u_k, d_k)            RK4 flow, u_k and d_k held (ZOH)

and ``record_k = [x_k; u_k; y_k; y_c,k; r_k]``. One CasADi function ``step(x, c, y_c, d) ->
(x_next, c_next, record)`` describes the loop. The runner compiles it with a C driver loop
(:mod:`adaug.sim.native`; compile time does not depend on the horizon, only the records are
kept, the run stops at the first non-finite or out-of-bounds record); without a compiler it
calls a ``mapaccum`` of it chunk after chunk in CasADi's virtual machine and checks the
records after each chunk.
"""

from __future__ import annotations

import dataclasses
import math
import re
import threading
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import casadi
import numpy as np

from adaug.errors import DimensionError, ModelError, SimulationDiverged
from adaug.io import require_memory
from adaug.modeling.plant import SymbolicPlant
from adaug.sim.compile import compile_function
from adaug.sim.integrator import rk4_step
from adaug.sim.lanes import lane_loop, lane_width
from adaug.sim.native import native_loop
from adaug.sim.result import SimResult
from adaug.sim.sympy_casadi import c_name, output_function, plant_function

_ON_DIVERGENCE = ("raise", "record")


def input_sequence_controller(n_y: int, n_u: int = 1) -> casadi.Function:
    """A stateless "controller" that applies the command as input: ``u_k = y_c,k``.

    Turns a closed loop into an open-loop run driven by a held input sequence.

    Parameters
    ----------
    n_y : int
        Number of measured outputs of the plant (read and ignored).
    n_u : int, default 1
        Number of plant inputs, the width of the command.

    Returns
    -------
    casadi.Function
        ``ctrl(c[0], y[n_y], y_c[n_u]) -> (u = y_c, c_next[0], record[0])``.
    """
    c, y, yc = casadi.SX.sym("c", 0), casadi.SX.sym("y", n_y), casadi.SX.sym("y_c", n_u)
    return casadi.Function("open_loop", [c, y, yc], [yc, c, casadi.SX(0, 1)],
                           ["c", "y", "y_c"], ["u", "c_next", "record"])


@dataclass(frozen=True)
class ClosedLoop:
    """A sampled-data closed loop described by one CasADi step function.

    Built by :func:`closed_loop` or :func:`plant_loop` and run by a :class:`Simulator`.

    Parameters
    ----------
    step : casadi.Function
        ``step(x[n_x], c[n_c], y_c[n_yc], d[n_d]) -> (x_next, c_next, record[n_r])`` (plus a
        fifth input ``p[n_p]`` when the plant takes its parameters as input): one sample.
    T : float
        Sample period, s.
    substeps : int
        RK4 steps per sample.
    state_names : tuple of str
        Names of the plant states (``n_x`` of them).
    output_names : tuple of str
        Names of the measured outputs.
    record_layout : tuple of (str, int)
        The record vector split into named signals (name, width), in order: ``x``, ``u``,
        ``y``, ``y_c``, then the controller's recorded outputs; the widths sum to ``n_r``.
    name : str, default "loop"
        The loop's name (a C identifier: the step is ``<name>_step``).

    Raises
    ------
    DimensionError
        ``step`` does not have 4 or 5 inputs and 3 outputs, its record is not as wide as
        ``record_layout``, or ``state_names`` does not name every state.
    """

    step: casadi.Function
    T: float
    substeps: int
    state_names: tuple[str, ...]
    output_names: tuple[str, ...]
    record_layout: tuple[tuple[str, int], ...]
    name: str = "loop"

    def __post_init__(self) -> None:
        widths = sum(w for _, w in self.record_layout)
        if self.step.n_in() not in (4, 5) or self.step.n_out() != 3:
            raise DimensionError(
                f"ClosedLoop: step must be (x, c, y_c, d[, p]) -> (x_next, c_next, record), "
                f"found {self.step.n_in()} inputs and {self.step.n_out()} outputs")
        if self.step.numel_out(2) != widths:
            raise DimensionError(f"ClosedLoop: record has {self.step.numel_out(2)} entries but "
                                 f"record_layout describes {widths}")
        if len(self.state_names) != self.n_x:
            raise DimensionError(f"ClosedLoop: {self.n_x} states but {len(self.state_names)} "
                                 "state names")

    @property
    def n_x(self) -> int:
        """Number of plant states, the size of the step's input ``x``."""
        return self.step.numel_in(0)

    @property
    def n_c(self) -> int:
        """Size of the controller state, the step's input ``c``."""
        return self.step.numel_in(1)

    @property
    def n_yc(self) -> int:
        """Width of the command input ``y_c`` (the controller's ``w``)."""
        return self.step.numel_in(2)

    @property
    def n_d(self) -> int:
        """Number of disturbance inputs ``d`` of the plant."""
        return self.step.numel_in(3)

    @property
    def n_p(self) -> int:
        """Number of plant parameters taken as the input ``p`` (0 without it)."""
        return self.step.numel_in(4) if self.step.n_in() == 5 else 0

    def record_slices(self) -> dict[str, slice]:
        """Where each recorded signal sits in the record vector.

        Returns
        -------
        dict of str to slice
            ``{name: slice}`` into the record (width ``n_r``), in the order of
            ``record_layout``.
        """
        out, r0 = {}, 0
        for name, w in self.record_layout:
            out[name] = slice(r0, r0 + w)
            r0 += w
        return out

    def split_records(self, R: np.ndarray) -> dict[str, np.ndarray]:
        """Records ``R`` (samples x record width) as named signals (width 1: shape (N,)).

        The signals are views of ``R`` (:class:`SimResult` copies what it keeps).

        Parameters
        ----------
        R : numpy.ndarray, shape (N, n_r)
            One record per sample, as a run returns them.

        Returns
        -------
        dict of str to numpy.ndarray
            ``{name: array}`` in the order of ``record_layout``; shape (N,) for a signal of
            width 1, else (N, width).
        """
        return {name: R[:, sl.start] if sl.stop - sl.start == 1 else R[:, sl]
                for name, sl in self.record_slices().items()}

    def row_labels(self) -> list[str]:
        """One label per record row: ``x[<state>]``, ``u``, ``y[<output>]``, ``y_c``, ....

        Returns
        -------
        list of str
            ``n_r`` labels: states and outputs by name, other signals of width 1 by their
            name, wider ones as ``<name>[<i>]`` (``i`` from 0).
        """
        labels = []
        for name, w in self.record_layout:
            comps = {"x": self.state_names, "y": self.output_names}.get(name)
            if comps is not None:
                labels += [f"{name}[{c}]" for c in comps]
            else:
                labels += [name] if w == 1 else [f"{name}[{i}]" for i in range(w)]
        return labels


def closed_loop(f: casadi.Function, h: casadi.Function, ctrl: casadi.Function, T: float, *,
                substeps: int = 4, state_names: Sequence[str] | None = None,
                output_names: Sequence[str] | None = None,
                record: Sequence[str | tuple[str, int]] | None = None,
                name: str = "loop") -> ClosedLoop:
    """Assemble a sampled-data closed loop from CasADi functions.

    Parameters
    ----------
    f : casadi.Function
        Continuous plant ``f(x[n_x], u[n_u], d[n_d]) -> xdot`` (optionally a fourth input
        ``p``), e.g. :func:`adaug.sim.plant_function`.
    h : casadi.Function
        Measured outputs ``h(x) -> y[n_y]``, e.g. :func:`adaug.sim.output_function`.
    ctrl : casadi.Function
        Discrete controller ``ctrl(c[n_c], y[n_y], y_c[n_yc]) -> (u[n_u], c_next[n_c],
        rec[n_r])``, evaluated once per sample; ``u`` is held over the sample.
    T : float
        Sample period, s.
    substeps : int, default 4
        RK4 steps per sample.
    state_names, output_names : sequence of str, optional
        Default ``x0, x1, ...`` and ``y0, y1, ...``.
    record : sequence of str or (str, width), optional
        Names of the controller's recorded outputs ``rec`` (a bare name has width 1). Default:
        one signal ``"ctrl"`` of width ``n_r`` (none when ``n_r = 0``).
    name : str, default "loop"
        Name of the generated functions (a C identifier is made from it).

    Returns
    -------
    ClosedLoop

    Raises
    ------
    DimensionError
        The sizes of ``f``, ``h`` and ``ctrl`` do not fit together (the message says which).
    """
    if f.n_in() not in (3, 4) or f.n_out() != 1:
        raise DimensionError(f"closed_loop: f must be f(x, u, d[, p]) -> xdot; {f.name()} has "
                             f"{f.n_in()} inputs and {f.n_out()} outputs")
    if ctrl.n_in() != 3 or ctrl.n_out() != 3:
        raise DimensionError(f"closed_loop: ctrl must be ctrl(c, y_meas, y_c) -> (u, c_next, "
                             f"record); {ctrl.name()} has {ctrl.n_in()} inputs and "
                             f"{ctrl.n_out()} outputs")
    n_x, n_u, n_d = f.numel_in(0), f.numel_in(1), f.numel_in(2)
    n_y, n_c, n_yc = h.numel_out(0), ctrl.numel_in(0), ctrl.numel_in(2)
    n_r = ctrl.numel_out(2)
    checks = [
        ("h input (the state)", h.numel_in(0), n_x),
        ("ctrl input y_meas (the measured outputs)", ctrl.numel_in(1), n_y),
        ("ctrl output u (the plant input)", ctrl.numel_out(0), n_u),
        ("ctrl output c_next (the controller state)", ctrl.numel_out(1), n_c),
    ]
    for what, found, expected in checks:
        if found != expected:
            raise DimensionError(f"closed_loop: {what} has size {found}, expected {expected}")
    state_names = tuple(state_names) if state_names is not None else tuple(
        f"x{i}" for i in range(n_x))
    output_names = tuple(output_names) if output_names is not None else tuple(
        f"y{i}" for i in range(n_y))
    if len(output_names) != n_y:
        raise DimensionError(f"closed_loop: {n_y} outputs but {len(output_names)} output names")
    layout = [("x", n_x), ("u", n_u), ("y", n_y), ("y_c", n_yc)]
    if record is None:
        layout += [("ctrl", n_r)] if n_r else []
    else:
        layout += [(r, 1) if isinstance(r, str) else (str(r[0]), int(r[1])) for r in record]
    names = [k for k, _ in layout]
    if len(set(names)) != len(names):
        raise ModelError(f"closed_loop: recorded signal names repeat: {names}")
    if sum(w for k, w in layout[4:]) != n_r:
        raise DimensionError(f"closed_loop: the controller records {n_r} values but `record` "
                             f"describes {sum(w for _, w in layout[4:])}: {record}")

    symbolic = all(g.is_a("SXFunction") for g in (f, h, ctrl))
    S = casadi.SX if symbolic else casadi.MX
    x, c, yc, d = S.sym("x", n_x), S.sym("c", n_c), S.sym("y_c", n_yc), S.sym("d", n_d)
    extra = [S.sym("p", f.numel_in(3))] if f.n_in() == 4 else []
    phi = rk4_step(f, T, substeps)
    y = h(x)
    u, c_next, rec = ctrl(c, y, yc)
    x_next = phi(x, u, d, *extra)
    record_vec = casadi.vertcat(x, u, y, yc, rec)
    ident = c_name(name)
    step = casadi.Function(f"{ident}_step", [x, c, yc, d, *extra], [x_next, c_next, record_vec],
                           ["x", "c", "y_c", "d", *(["p"] if extra else [])],
                           ["x_next", "c_next", "record"])
    return ClosedLoop(step=step, T=float(T), substeps=substeps, state_names=state_names,
                      output_names=output_names, record_layout=tuple(layout), name=ident)


def plant_loop(plant: SymbolicPlant, ctrl: casadi.Function, T: float, *, substeps: int = 4,
               record: Sequence[str | tuple[str, int]] | None = None,
               parameters_as_input: bool = False) -> ClosedLoop:
    """:func:`closed_loop` for a :class:`SymbolicPlant` (its dynamics, outputs and names).

    Parameters
    ----------
    plant : SymbolicPlant
        The continuous plant: :func:`adaug.sim.plant_function` and
        :func:`adaug.sim.output_function` of it; the loop is named after it.
    ctrl : casadi.Function
        Discrete controller ``ctrl(c, y, y_c) -> (u, c_next, record)`` (see
        :func:`closed_loop`).
    T : float
        Sample period, s.
    substeps : int, default 4
        RK4 steps per sample.
    record : sequence of str or (str, width), optional
        Names of the controller's recorded outputs (see :func:`closed_loop`).
    parameters_as_input : bool, default False
        True keeps the plant parameters as a run input ``p`` (order of
        ``plant.parameters.symbols``); False substitutes their values.

    Returns
    -------
    ClosedLoop
        State names the plant's states, output names its measured outputs.

    Raises
    ------
    DimensionError
        The sizes of the plant and ``ctrl`` do not fit together.
    ModelError
        The plant is not a :class:`SymbolicPlant` or has a term without CasADi translation.
    """
    f = plant_function(plant, parameters_as_input=parameters_as_input)
    return closed_loop(f, output_function(plant), ctrl, T, substeps=substeps,
                       state_names=[str(s) for s in plant.states],
                       output_names=list(plant.output_names), record=record, name=plant.name)


# ---------------------------------------------------------------------- runner
Signal = float | Sequence | np.ndarray | Callable[[np.ndarray], np.ndarray] | None


def _samples(value: Signal, t: np.ndarray, width: int, what: str) -> np.ndarray:
    """``value`` at the sample times ``t`` as a C-contiguous array (len(t), width)."""
    if value is None:
        return np.zeros((t.size, width))
    a = value(t) if callable(value) else value
    a = np.asarray(a, dtype=float)
    if a.ndim == 0:
        return np.full((t.size, width), float(a))
    if a.ndim == 1 and width == 1 and a.size == t.size:
        return np.ascontiguousarray(a[:, np.newaxis])
    if a.ndim == 1 and a.size == width:
        return np.repeat(a[np.newaxis, :], t.size, axis=0)
    if a.ndim == 2 and a.shape == (t.size, width):
        return np.ascontiguousarray(a)
    raise DimensionError(f"{what}: expected a constant, shape ({t.size},) or ({t.size}, "
                         f"{width}) (one row per sample), found shape {a.shape}")


class _Buffers:
    """NumPy arrays wired to the inputs and outputs of a CasADi function (no copies).

    CasADi stores a (rows, chunk) matrix column-major, i.e. as a row-major (chunk, rows)
    array: one row per sample, which is the layout of the results.
    """

    def __init__(self, fn: casadi.Function, chunk: int):
        self.args = [np.zeros(fn.numel_in(i)) for i in range(fn.n_in())]
        for i in (2, 3):  # y_c and d: one row per sample
            self.args[i] = np.zeros((chunk, fn.size1_in(i)))
        self.res = [np.zeros((fn.size2_out(i), fn.size1_out(i))) for i in range(fn.n_out())]
        self._buf, self._eval = fn.buffer()
        for i, a in enumerate(self.args):
            self._buf.set_arg(i, memoryview(a))
        for i, a in enumerate(self.res):
            self._buf.set_res(i, memoryview(a))
        self.name = fn.name()

    def __call__(self) -> None:
        self._eval()
        if self._buf.ret() != 0:
            raise RuntimeError(f"evaluating {self.name} failed (return code {self._buf.ret()})")


@dataclass(frozen=True)
class _Run:
    """The checked inputs of one run of :class:`Simulator`."""

    N: int
    x: np.ndarray
    c: np.ndarray
    YC: np.ndarray
    D: np.ndarray
    p: np.ndarray | None
    t_all: np.ndarray
    labels: list[str]
    checks: dict[int, tuple[float, float]]
    lo: np.ndarray
    hi: np.ndarray
    defaulted: bool
    on_divergence: str
    extra: dict = dataclasses.field(default_factory=dict)


_RUN_ARGUMENTS = ("x0", "c0", "n_samples", "t_final", "y_c", "d", "p", "t0", "bounds",
                  "on_divergence")


def _run_arguments(kw: Mapping) -> dict:
    unknown = sorted(set(kw) - set(_RUN_ARGUMENTS))
    if unknown or "x0" not in kw:
        raise DimensionError(f"run_group: each run takes the arguments of Simulator.run "
                             f"({', '.join(_RUN_ARGUMENTS)}), x0 required; got "
                             f"{', '.join(map(repr, unknown)) or 'no x0'}")
    return dict(kw)


class Simulator:
    """Runs a :class:`ClosedLoop`: natively compiled, or chunk by chunk in CasADi's VM.

    Parameters
    ----------
    loop : ClosedLoop
    chunk : int, default 2000
        Samples per call of the chunk function (``step.mapaccum``) of the runs without
        native code. CasADi nests the map in base 10, so its size grows only with
        ``log10(chunk)``.
    compile : bool, default True
        Compile to native code (disk-cached); without a compiler, or with False, the chunk
        function runs in the CasADi virtual machine (same results to rounding, much slower).
    native : bool, default True
        With ``compile``: the step and the driver loop of :mod:`adaug.sim.native` (one call
        runs the whole horizon, only the records are written). False: the chunk function,
        compiled (CasADi's own batching; slower, kept for comparison).
    cache : path, optional
        Cache directory for the compiled code (default :func:`adaug.sim.cache_dir`).

    Attributes
    ----------
    loop : ClosedLoop
        The loop it runs.
    chunk : int
        Samples per call of the chunk function.
    native : NativeLoop or None
        The compiled step and driver loop (None: the virtual machine runs).

    Raises
    ------
    ValueError
        ``chunk`` is not a positive integer.
    CompilationError
        A C compiler was found but failed.

    Examples
    --------
    A cart of 2 kg pushed by a constant force of 1 N, open loop
    (:func:`input_sequence_controller` applies the command as the input), sampled at 0.1 s:
    from rest, ``x = t^2 / 4`` and ``v = t / 2``, which RK4 integrates exactly.

    >>> import tempfile
    >>> import numpy as np
    >>> import sympy as sp
    >>> from adaug.modeling import Parameter, ParameterSet, from_mechanical
    >>> from adaug.sim import Simulator, input_sequence_controller, plant_loop
    >>> x, v, a, F, m = sp.symbols("x v a F m")
    >>> plant = from_mechanical("cart", q=(x,), qd=(v,), qdd=(a,), equations=[m * a - F],
    ...                         input=F, input_unit="N", q_units=("m",), outputs=[("x", x)],
    ...                         regulated="x",
    ...                         parameters=ParameterSet.of([Parameter(m, 2.0, "kg", "assumed")]))
    >>> loop = plant_loop(plant, input_sequence_controller(n_y=1), T=0.1)
    >>> with tempfile.TemporaryDirectory() as cache:
    ...     sim = Simulator(loop, cache=cache)
    ...     res = sim.run([0.0, 0.0], t_final=1.0, y_c=1.0)
    ...     short = sim.run([0.0, 0.0], t_final=1.0, y_c=1.0, bounds={"x": 0.1},
    ...                     on_divergence="record")
    >>> len(res), round(float(res.t[-1]), 9), res["x"].shape
    (11, 1.0, (11, 2))
    >>> np.round(res["x"][-1], 9)                      # (x, v) at t = 1 s
    array([0.25, 0.5 ])

    With ``|x| <= 0.1`` m as a bound the run stops at the first sample beyond it,
    ``x(0.7 s) = 0.1225`` m:

    >>> short.diverged, round(float(short.t[-1]), 9)
    (True, 0.7)
    """

    def __init__(self, loop: ClosedLoop, *, chunk: int = 2000, compile: bool = True,
                 native: bool = True, cache=None):
        if not (isinstance(chunk, int) and chunk >= 1):
            raise ValueError(f"Simulator: chunk must be a positive integer, got {chunk!r}")
        self.loop = loop
        self.chunk = chunk
        self._compile_chunks = compile and not native
        self._cache = cache
        self.native = native_loop(loop.step, cache=cache) if compile and native else None
        self._chunk_function = None
        self._lanes, self._lanes_lock = {}, threading.Lock()

    @property
    def chunk_function(self) -> casadi.Function:
        """The chunk function of the runs without the native loop (built on first use).

        ``(x0, c0, Y_c[n_yc x chunk], D[n_d x chunk][, p]) -> (X_next[n_x x chunk],
        C_next[n_c x chunk], R[n_r x chunk])``; column ``j`` holds ``x_{k+1}, c_{k+1}, r_k``.
        Compiled (and disk-cached) when the simulator compiles without the native loop.
        """
        if self._chunk_function is None:
            loop, chunk = self.loop, self.chunk
            acc = loop.step.mapaccum(f"{loop.name}_acc{chunk}", chunk, [0, 1], [0, 1])
            if loop.n_p:
                # p is the same for every sample of a run: one input, repeated over the chunk.
                args = acc.mx_in()
                p = casadi.MX.sym("p", loop.n_p)
                outs = acc(*args[:4], casadi.repmat(p, 1, chunk))
                self._chunk_function = casadi.Function(
                    f"{loop.name}_chunk{chunk}", [*args[:4], p], list(outs),
                    [*acc.name_in()[:4], "p"], acc.name_out())
            else:
                self._chunk_function = acc
            if self._compile_chunks:
                self._chunk_function = compile_function(self._chunk_function,
                                                        cache=self._cache)
        return self._chunk_function

    def run(self, x0, *, c0=None, n_samples: int | None = None, t_final: float | None = None,
            y_c: Signal = None, d: Signal = None, p=None, t0: float = 0.0,
            bounds: Mapping[str, float | tuple[float, float]] | None = None,
            on_divergence: str = "raise") -> SimResult:
        """Simulate from ``x0`` over ``n_samples`` samples (or up to ``t_final``).

        Parameters
        ----------
        x0 : array_like, shape (n_x,)
            Initial plant state (units of the states).
        c0 : array_like, shape (n_c,), optional
            Initial controller state (default zeros).
        n_samples : int, optional
            Number of recorded samples ``N``; the times are ``t0 + k T``, ``k = 0..N-1``.
        t_final : float, optional
            Instead of ``n_samples``: ``N = floor((t_final - t0) / T) + 1``, s.
        y_c, d : constant, array (N,) / (N, k), or callable ``t (N,) -> (N,) / (N, k)``
            Command and disturbance per sample (held over the sample); default zero.
        p : array_like, shape (n_p,), optional
            Plant parameters, when the loop takes them as input (required then).
        t0 : float, default 0
            Time of the first sample, s.
        bounds : mapping, optional
            ``{label: b}`` (meaning ``|value| <= b``) or ``{label: (lo, hi)}``. A label is a
            record row (``x[theta3]``, ``u``, ``y[theta3]``, see
            :meth:`ClosedLoop.row_labels`), a bare state name, or a signal name (``x``: every
            state). Default (None): :func:`default_bounds`, every plant state, output and
            ``u`` within ``DIVERGENCE_FACTOR * max(1, |x0|, |y_c|)`` in their SI units, so
            that an unstable loop is reported as diverged long before it overflows; ``{}``
            stops only at non-finite values.
        on_divergence : {"raise", "record"}
            What to do at the first sample with a non-finite value or a value out of bounds:
            raise :class:`SimulationDiverged`, or return the result up to and including that
            sample with ``metadata["diverged"] = True`` and the time and signal.

        Returns
        -------
        SimResult
            Signals named after ``loop.record_layout`` (width 1: shape (N,), else (N, k));
            metadata with ``T``, ``substeps``, ``components``, ``x_final``, ``c_final``
            (state after the last recorded sample) and the divergence fields.

        Raises
        ------
        SimulationDiverged
            With ``on_divergence="raise"``; ``.time`` is the first sample time (s) at which
            the value is non-finite or out of bounds, ``.signal`` the record row label.
        DimensionError
            A shape of ``x0``, ``c0``, ``y_c``, ``d`` or ``p`` does not fit the loop.
        """
        run = self._prepare(x0, c0, n_samples, t_final, y_c, d, p, t0, bounds, on_divergence)
        return self._finish(run, *self._native_or_chunks(run))

    def run_group(self, runs: Sequence[Mapping], *, signals: Sequence[str] | None = None,
                  records: Sequence[np.ndarray] | None = None,
                  lanes: int | str | None = None,
                  metadata: Sequence[Mapping] | None = None) -> list[SimResult]:
        """Several runs of the same length, ``width`` at a time in the SIMD lanes.

        Each run is given by the keyword arguments of :meth:`run` (``x0`` and ``n_samples``
        or ``t_final`` required; every run the same number of samples). With a lane library
        (:attr:`lanes`) the runs go through it in groups of its width; each run's result is
        the one :meth:`run` gives, except for last-ulp differences of the vector libm
        (:mod:`adaug.sim.lanes`). Without one, the runs are :meth:`run` one after the other.

        Parameters
        ----------
        runs : sequence of mapping
            The keyword arguments of :meth:`run` of each run.
        signals : sequence of str, optional
            The signals the results keep (names of ``loop.record_layout``; default all).
            Every record entry is still checked against its bounds; only the kept ones are
            written, so that the records of a group stay in the cache.
        records : sequence of numpy.ndarray, optional
            One C-contiguous float64 array of shape ``(n_kept, N)`` per run (``n_kept``: the
            record entries of ``signals``, :meth:`record_rows`; one row per entry) for the
            lanes to write the records into, for a caller that reuses memory from group to
            group: the results' signals are views of them.
        lanes : int or str, optional
            The lane width (:func:`adaug.sim.lanes.lane_width`: default ``$ADAUG_LANES``,
            else the widest the machine runs; 1 the scalar path).
        metadata : sequence of mapping, optional
            More metadata of each run's result (added to :meth:`run`'s).

        Returns
        -------
        list of SimResult
            One per run, in order.

        Raises
        ------
        SimulationDiverged
            A run with ``on_divergence="raise"`` that diverges.
        DimensionError
            Runs of different lengths, or a shape that does not fit the loop.
        """
        rows, kept = self.record_rows(signals)
        times: dict = {}  # the sample times, shared by the runs that start at the same t0
        prepared = [self._prepare(**_run_arguments(kw), _times=times) for kw in runs]
        if len({r.N for r in prepared}) > 1:
            raise DimensionError("run_group: every run must have the same number of samples, "
                                 f"got {sorted({r.N for r in prepared})}")
        if metadata is not None:
            if len(metadata) != len(prepared):
                raise DimensionError(f"run_group: {len(metadata)} metadata for "
                                     f"{len(prepared)} runs")
            prepared = [dataclasses.replace(r, extra=dict(m))
                        for r, m in zip(prepared, metadata, strict=True)]
        lanes = self.lanes_of(lanes)
        if lanes is None:
            return [self._finish(r, *self._native_or_chunks(r), kept=kept) for r in prepared]
        out = []
        for g0 in range(0, len(prepared), lanes.width):
            group = prepared[g0:g0 + lanes.width]
            if not all(np.array_equal(r.lo, group[0].lo) and np.array_equal(r.hi, group[0].hi)
                       for r in group[1:]):
                # one group's runs with different bounds: each alone
                out += [self._finish(r, *self._native_or_chunks(r), kept=kept) for r in group]
                continue
            recs = None if records is None else records[g0:g0 + lanes.width]
            res = lanes.run([r.x for r in group], [r.c for r in group],
                            [r.YC for r in group], [r.D for r in group],
                            None if not self.loop.n_p else [r.p for r in group],
                            group[0].lo, group[0].hi, records=recs, rows=rows)
            out += [self._finish(r, o.records, o.x_final, o.c_final, o.violation,
                                 kept=kept, recorded=rows, value=o.violation_value)
                    for r, o in zip(group, res, strict=True)]
        return out

    def record_rows(self, signals: Sequence[str] | None = None
                    ) -> tuple[np.ndarray, dict[str, slice]]:
        """The record entries of ``signals`` and where each signal sits among them.

        Parameters
        ----------
        signals : sequence of str, optional
            Names of ``loop.record_layout`` (default all).

        Returns
        -------
        rows : numpy.ndarray of int64
            The entries, in record order.
        kept : dict of str to slice
            ``{name: slice}`` into a record of only those entries.

        Raises
        ------
        ModelError
            A name that is not a recorded signal.
        """
        slices = self.loop.record_slices()
        names = list(slices) if signals is None else list(signals)
        unknown = [n for n in names if n not in slices]
        if unknown:
            raise ModelError(f"run_group: no recorded signal {', '.join(map(repr, unknown))}; "
                             f"the loop records {', '.join(slices)}")
        rows, kept = [], {}
        for name, sl in slices.items():
            if name in names:
                kept[name] = slice(len(rows), len(rows) + sl.stop - sl.start)
                rows += range(sl.start, sl.stop)
        return np.array(rows, dtype=np.int64), kept

    @property
    def lanes(self):
        """The SIMD lane library of the loop (:class:`adaug.sim.lanes.LaneLoop`), or None.

        :meth:`lanes_of` the default width (``$ADAUG_LANES``, else the widest this machine
        runs).
        """
        return self.lanes_of(None)

    def lanes_of(self, width: int | str | None):
        """The lane library of ``width`` lanes, or None.

        Parameters
        ----------
        width : int or str or None
            1, 4, 8, ``"auto"`` or None (:func:`adaug.sim.lanes.lane_width`: None reads
            ``$ADAUG_LANES``).

        Returns
        -------
        LaneLoop or None
            Built (or found in the cache) on first use; None for width 1, without native
            code, or for a step the lane generator does not translate.

        Raises
        ------
        ParameterError
            A width this machine cannot run.
        """
        w = lane_width(width)
        with self._lanes_lock:
            if w not in self._lanes:
                self._lanes[w] = (lane_loop(self.loop.step, w, cache=self._cache)
                                  if self.native is not None and w > 1 else None)
            return self._lanes[w]

    def _native_or_chunks(self, run):
        if self.native is not None:
            out = self.native.run(run.x, run.c, run.YC, run.D, run.p, run.lo, run.hi)
            return out.records, out.x_final, out.c_final, out.violation
        return self._run_chunks(run)

    def _prepare(self, x0, c0=None, n_samples=None, t_final=None, y_c=None, d=None, p=None,
                 t0=0.0, bounds=None, on_divergence="raise", _times=None) -> _Run:
        """The checked inputs of one run (:meth:`run`'s arguments); ``_times``: a dict of the
        sample times already made (and their memory check) by ``(t0, N)``."""
        loop = self.loop
        if on_divergence not in _ON_DIVERGENCE:
            raise ValueError(f"on_divergence must be one of {_ON_DIVERGENCE}, got "
                             f"{on_divergence!r}")
        N = sample_count(n_samples, t_final, t0, loop.T)
        x = _vector(x0, loop.n_x, "x0")
        c = _vector(np.zeros(loop.n_c) if c0 is None else c0, loop.n_c, "c0")
        if loop.n_p:
            if p is None:
                raise DimensionError(f"this loop takes the {loop.n_p} plant parameters as "
                                     "input p; pass p=")
            p = _vector(p, loop.n_p, "p")
        elif p is not None:
            raise DimensionError("p given but the loop has its parameter values substituted; "
                                 "build it with parameters_as_input=True")
        labels = loop.row_labels()
        t_all = None if _times is None else _times.get((t0, N))
        if t_all is None:
            # the record, the inputs and the times, in float64, before any is allocated
            require_memory(8.0 * N * (len(labels) + loop.n_yc + loop.n_d + 2),
                           f"a run of {N} samples ({(N - 1) * loop.T:g} s at T = "
                           f"{loop.T:g} s)", "use a shorter horizon (t_final, --t-final)")
            t_all = t0 + loop.T * np.arange(N)
            t_all.setflags(write=False)  # shared by the results (no copy)
            if _times is not None:
                _times[(t0, N)] = t_all
        YC = _samples(y_c, t_all, loop.n_yc, "y_c")
        D = _samples(d, t_all, loop.n_d, "d")
        defaulted = bounds is None
        if defaulted:
            bounds = default_bounds(loop, x, YC)
        checks = _resolve_bounds(bounds, loop, labels)
        lo, hi = np.full(len(labels), -np.inf), np.full(len(labels), np.inf)
        for row, (a, b) in checks.items():
            lo[row], hi[row] = a, b
        return _Run(N, x, c, YC, D, p, t_all, labels, checks, lo, hi, defaulted,
                    on_divergence)

    def _finish(self, run: _Run, R: np.ndarray, x: np.ndarray, c: np.ndarray,
                diverged: tuple[int, int] | None, *, kept: dict[str, slice] | None = None,
                recorded: np.ndarray | None = None, value: float | None = None
                ) -> SimResult:
        """The :class:`SimResult` of a run's records (raises on a divergence if asked).

        ``R`` holds the record entries ``recorded`` (default all); the result keeps the
        signals ``kept`` (slices into ``R`` when ``recorded`` is given, else into the whole
        record; default all); ``value``: the violating value when ``R`` lacks it."""
        loop, t_all, labels, checks = self.loop, run.t_all, run.labels, run.checks
        t = t_all[:R.shape[0]]
        meta = {"loop": loop.name, "T": loop.T, "substeps": loop.substeps,
                "components": {"x": list(loop.state_names), "y": list(loop.output_names)},
                "diverged": diverged is not None}
        meta.update(run.extra)
        if diverged is None:
            meta.update(x_final=x.tolist(), c_final=c.tolist())
        if recorded is None:
            signals = loop.split_records(R)
            if kept is not None:
                signals = {k: v for k, v in signals.items() if k in kept}
        else:
            signals = {name: R[:, sl.start] if sl.stop - sl.start == 1 else R[:, sl]
                       for name, sl in kept.items()}
        if diverged is not None:
            k, row = diverged
            t_div, label = float(t_all[k]), labels[row]
            if value is None:
                value = R[-1, row]
            lo, hi = checks.get(row, (-math.inf, math.inf))
            if not np.isfinite(value):
                why = "is not finite"
            elif run.defaulted:
                why = (f"left the default divergence bounds [{lo:g}, {hi:g}] "
                       f"(DIVERGENCE_FACTOR = {DIVERGENCE_FACTOR:g} times max(1, |x0|, |y_c|); "
                       "pass bounds= to set your own, bounds={} to stop only at non-finite "
                       "values)")
            else:
                why = f"left its bounds [{lo:g}, {hi:g}]"
            msg = (f"{loop.name}: {label} = {value:.6g} {why} at t = {t_div:.6g} s (sample "
                   f"{k}); check the gains and initial state, or widen `bounds`; "
                   "on_divergence='record' returns the run up to that sample")
            meta.update(divergence_time=t_div, divergence_signal=label, divergence_message=msg)
            if run.on_divergence == "raise":
                raise SimulationDiverged(msg, time=t_div, signal=label)
        return SimResult(t, signals, meta)

    def _run_chunks(self, run: _Run):
        """The run without native code: the chunk function, chunk after chunk."""
        x, c, YC, D, checks = run.x, run.c, run.YC, run.D, run.checks
        N = YC.shape[0]
        buf = _Buffers(self.chunk_function, self.chunk)
        x_in, c_in, yc_in, d_in = buf.args[:4]
        if run.p is not None:
            buf.args[4][:] = run.p
        X, C, R_out = buf.res
        x_in[:], c_in[:] = x, c
        records, diverged = [], None
        for k0 in range(0, N, self.chunk):
            m = min(self.chunk, N - k0)
            yc_in[:m], d_in[:m] = YC[k0:k0 + m], D[k0:k0 + m]
            if m < self.chunk:  # pad the last chunk by holding its last values
                yc_in[m:], d_in[m:] = YC[k0 + m - 1], D[k0 + m - 1]
            buf()
            R = R_out[:m].copy()
            j, row = _first_violation(R, checks)
            if j is not None:
                records.append(R[:j + 1])
                diverged = (k0 + j, row)
                break
            records.append(R)
            x_in[:], c_in[:] = X[m - 1], C[m - 1]
        R = np.concatenate(records, axis=0)
        R.setflags(write=False)  # as the native run's: the signals are views of it
        return R, x_in.copy(), c_in.copy(), diverged


def sample_count(n_samples, t_final, t0, T) -> int:
    """Number of samples: ``n_samples``, or ``floor((t_final - t0) / T) + 1``."""
    if (n_samples is None) == (t_final is None):
        raise DimensionError("give exactly one of n_samples and t_final")
    if n_samples is None:
        for what, v in (("t_final", t_final), ("t0", t0)):
            if isinstance(v, bool) or not isinstance(v, int | float | np.floating | np.integer) \
                    or not math.isfinite(v):
                raise DimensionError(f"{what} must be a finite number of seconds, got {v!r}")
        if t_final < t0:
            raise DimensionError(f"t_final = {t_final!r} s is before t0 = {t0!r} s")
        n = math.floor((t_final - t0) / T + 1e-9) + 1
        # a lower bound of any run's memory (times, command, a few records per sample)
        require_memory(64.0 * n, f"a run of {t_final - t0:g} s at T = {T:g} s",
                       "use a shorter horizon (t_final, --t-final)")
        n_samples = int(n)
    if isinstance(n_samples, bool) or not (isinstance(n_samples, int | np.integer)
                                           and n_samples >= 1):
        raise DimensionError(f"the number of samples must be a positive integer, got "
                             f"{n_samples!r}")
    return int(n_samples)


def _vector(v, n: int, what: str) -> np.ndarray:
    a = np.asarray(v, dtype=float).ravel()
    if a.size != n:
        raise DimensionError(f"{what} must have {n} entries, found {a.size}")
    return a


_LABEL = re.compile(r"^(\w+)\[(.+)\]$")

#: the default divergence bound of :meth:`Simulator.run`, as a multiple of the run's scale
#: ``max(1, |x0|, |y_c|)`` (SI units): a stable loop of a physical plant stays orders of
#: magnitude inside it, an unstable one crosses it within a few dozen time constants
DIVERGENCE_FACTOR = 1e6


def default_bounds(loop: ClosedLoop, x0, y_c) -> dict[str, float]:
    """The divergence bounds a run gets when it is given none.

    Parameters
    ----------
    loop : ClosedLoop
        The loop run; its plant states (``x``), outputs (``y``) and input (``u``) are bounded,
        where it records them.
    x0 : array_like, shape (n_x,)
        Initial plant state (SI units).
    y_c : array_like, shape (N, n_yc)
        The command samples of the run.

    Returns
    -------
    dict of str to float
        ``{"x": b, "y": b, "u": b}`` (the signals the loop records) with
        ``b = DIVERGENCE_FACTOR * max(1, max |x0|, max |y_c|)``.
    """
    scale = max(1.0, float(np.max(np.abs(x0), initial=0.0)),
                float(np.max(np.abs(y_c), initial=0.0)))
    limit = DIVERGENCE_FACTOR * scale
    present = loop.record_slices()
    return {name: limit for name in ("x", "y", "u") if name in present}


def _resolve_bounds(bounds, loop: ClosedLoop, labels: list[str]) -> dict[int, tuple]:
    """Map ``bounds`` onto record rows: ``{row: (lo, hi)}``."""
    out: dict[int, tuple[float, float]] = {}
    if not bounds:
        return out
    starts = {name: range(sl.start, sl.stop) for name, sl in loop.record_slices().items()}
    for key, b in bounds.items():
        if key in labels:
            rows = [labels.index(key)]
        elif f"x[{key}]" in labels:
            rows = [labels.index(f"x[{key}]")]
        elif key in starts:
            rows = list(starts[key])
        else:
            raise ModelError(f"bounds: unknown signal {key!r}; use a state name, a signal "
                             f"({', '.join(starts)}) or a row label ({', '.join(labels)})")
        lo, hi = (-abs(float(b)), abs(float(b))) if np.isscalar(b) else map(float, b)
        if not lo < hi:
            raise ValueError(f"bounds[{key!r}]: need lo < hi, got ({lo}, {hi})")
        for r in rows:
            out[r] = (lo, hi)
    return out


def _first_violation(R: np.ndarray, checks: dict[int, tuple]) -> tuple[int | None, int | None]:
    """First sample (row of ``R``) and record entry (column) non-finite or out of bounds."""
    bad = ~np.isfinite(R)
    for r, (lo, hi) in checks.items():
        with np.errstate(invalid="ignore"):
            bad[:, r] |= (R[:, r] < lo) | (R[:, r] > hi)
    rows = np.flatnonzero(bad.any(axis=1))
    if rows.size == 0:
        return None, None
    j = int(rows[0])
    return j, int(np.flatnonzero(bad[j])[0])

"""FMI 2.0 / 3.0 Co-Simulation FMUs of a design: the sampled closed loop or the controller alone.

One CasADi function per FMU advances its state by one sample ``T`` with the inputs held,

    eval(s, inp) -> (s_next, out),   inp = (inputs, adaptive, Gamma_M, Gamma_N, k_sigma)

with ``s = (x, c)`` (truth plant by RK4 and controller,
:func:`adaug.sim.design_closed_loop` with tunable gains) for
``what="closed-loop"`` and ``s = c`` for ``what="controller"``. CasADi generates its C; a small
FMI wrapper written here (``adaug/export/fmi/``: ``adaug_fmu_core.c`` and ``fmi2_wrapper.c`` or
``fmi3_wrapper.c``) calls it. ``doStep(t, h)`` takes any ``h > 0``: it runs every sample
whose end it reaches, the controller sampling the inputs at the instants ``k T`` (their value
at the last communication point at or before the instant), so the results at the instants do
not depend on the master's step sizes; between two instants the plant's outputs come from
its state integrated from the last instant (``between``, :func:`adaug.sim.rk4_flow`) and the
controller's are held. The outputs at a sample instant are the ones of the sample that starts
there, computed from the state and the inputs set at that point, so ``u`` has a direct
dependency on ``y_c`` (and, for the controller, on the measured outputs), declared in the
ModelStructure. With inputs set before each ``doStep`` the outputs equal the records of
:meth:`adaug.sim.Simulator.run` sample by sample.
(``fmpy.simulate_fmu`` reads the outputs after ``doStep`` and before it sets the next inputs:
an output with a direct dependency then shows the previous command where the command jumps;
states, ``y`` and ``y_l`` are not affected. The cart-pendulum controller is strictly proper,
so none of its closed-loop outputs has a direct dependency.)

Variables (value references): ``time`` 0, the Real inputs, parameters ``Gamma_M``,
``Gamma_N``, ``k_sigma`` (tunable) and, for a closed loop, the encoder quanta ``quantum[i]``,
the input limits ``u_max``, ``rate_limit`` (tunable), the initial plant state ``<state>_0``
(fixed once initialised) and the plant's parameters (tunable), then the outputs, from 1 in
that order, then the Boolean ``adaptive``. A closed-loop FMU is the loop of
:func:`adaug.sim.sensors.fault_loop`, the one ``adaug run`` and :func:`adaug.sim.monte_carlo`
simulate (the same expression graph: the same numbers to the last bit; with the quanta 0 and
no limits it is the loop of :func:`adaug.sim.simulate_design`).
A vector output of ``p > 1`` entries is ``name[1]`` .. ``name[p]`` (structured naming).

What the FMU checks (``adaug_fmu_core.c``; each refusal is ``fmi2Error`` / ``fmi3Error`` with
one log message naming the call, the value and what is allowed, and leaves the instance as it
was):

- **Time** is an integer sample count from the start time and the seconds since the last
  instant; a step of ``h`` adds ``h`` to those seconds and runs every sample it completes, its
  end an instant when within 1e-6 T (or four units in the last place of the communication
  time, at epoch start times) of one. A master that keeps ``tc += h`` over 1e6 samples, or
  starts at ``t0 = 1.7e9``, gets the samples of ``adaug run`` bit for bit.
- **currentCommunicationPoint** must be the end of the last step (same tolerance): a jump
  ahead or back is an error (restore an FMU state to go back).
- **Calling sequence**: the FMI 2.0 and 3.0 Co-Simulation state machines (Instantiated,
  Initialization Mode, Step Complete / Step Mode, Terminated): e.g. ``fmi2SetupExperiment``
  and ``EnterInitializationMode`` only when Instantiated.
- **Outputs before Step Mode** come from the state the start values just set give (``x0``).
- **FMU states** carry the FMI version, a fingerprint of the instantiation token (the design)
  and a checksum; a state of another FMU, version or layout, a modified one, or one out of
  range (a negative sample count, say) is refused.
- **Parameters** are checked when set: finite; the quanta, limits and gains ``>= 0`` and the
  plant's positive parameters ``> 0`` (declared as ``min`` in the model description).

The FMU holds the generated sources (listed in the model description, FMI 3:
``sources/buildDescription.xml``) and the FMI headers FMPy ships, so ``python -m fmpy compile``
rebuilds the binary; the linux64 binary is compiled here with the C compiler of
:func:`adaug.sim.find_compiler`. The archive is deterministic (no dates; the GUID is a hash of
the contents).
"""

from __future__ import annotations

import hashlib
import io
import os
import re
import subprocess
import tempfile
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from xml.sax.saxutils import quoteattr

import casadi
import numpy as np

from adaug.errors import CompilationError, ExportError, UnknownNameError
from adaug.io import write_atomic
from adaug.sim.augmented import controller_function
from adaug.sim.compile import find_compiler
from adaug.sim.design_loop import design_closed_loop
from adaug.sim.integrator import rk4_flow
from adaug.sim.sensors import NO_LIMIT, FaultInputLayout, fault_closed_loop
from adaug.sim.sympy_casadi import output_function, plant_function
from adaug.synthesis.design import AugmentedDesign

WHATS = ("closed-loop", "controller")
FMI_VERSIONS = (2, 3)
PARAMETERS = ("Gamma_M", "Gamma_N", "k_sigma")  # the tunable gains, first of the parameters
_FMI_DIR = Path(__file__).with_name("fmi")
_WRAPPER = {2: "fmi2_wrapper.c", 3: "fmi3_wrapper.c"}
_HEADERS = {2: ("fmi2Functions.h", "fmi2FunctionTypes.h", "fmi2TypesPlatform.h"),
            3: ("fmi3Functions.h", "fmi3FunctionTypes.h", "fmi3PlatformTypes.h")}
_PLATFORM_DIR = {2: "linux64", 3: "x86_64-linux"}
CFLAGS: tuple[str, ...] = ("-O2", "-fPIC", "-shared", "-fvisibility=hidden")


@dataclass(frozen=True)
class FmuVariable:
    """One FMU variable: ``kind`` is ``"Real"`` or ``"Boolean"``; ``lower`` the least value a
    set accepts (``lower_open``: strictly above it), None for any finite number."""

    name: str
    vr: int
    causality: str
    variability: str
    start: float | bool | None
    description: str = ""
    unit: str = ""
    kind: str = "Real"
    lower: float | None = None
    lower_open: bool = False


@dataclass(frozen=True)
class FmuModel:
    """What an FMU computes, before any C is generated.

    Built by :func:`fmu_model`; :func:`fmu_bytes` turns it into an FMU archive.

    Parameters
    ----------
    case : str
        The label of the design (letters, digits and ``-``).
    what : {"closed-loop", "controller"}
        The kind of FMU.
    identifier : str
        The FMI model identifier (a C identifier), ``adaug_<case>_<what>`` with ``-`` as
        ``_``.
    T : float
        Sample time, s (the controller's; the communication step is free).
    eval : casadi.Function
        ``eval(s[n_s], inp[n_u + 1 + 3]) -> (s_next[n_s], out[n_y])``: one sample, ``inp``
        the ``n_u`` Real inputs, the ``adaptive`` switch and the three gains of (22).
    s0 : numpy.ndarray, shape (n_s,)
        Initial state: ``(x = 0, c0)`` for a closed loop, ``c0`` for a controller.
    inputs : tuple of FmuVariable
        The Real inputs, value references from 1.
    parameters : tuple of FmuVariable
        The Real parameters ``Gamma_M``, ``Gamma_N``, ``k_sigma`` after the inputs.
    outputs : tuple of FmuVariable
        The Real outputs after the parameters.
    adaptive : FmuVariable
        The Boolean parameter ``adaptive`` (last value reference).
    dependencies : dict of int to tuple of int, optional
        Output value reference -> value references of the inputs it depends on directly
        (structural, from the Jacobian sparsity of ``eval``).
    description : str, default ""
        The model description's text.
    between : casadi.Function, optional
        ``between(s, inp, tau) -> out``: the outputs at ``tau`` (s, ``0 <= tau < T``) after
        the sample instant of ``s``, with the inputs latched there (the plant's outputs from
        its state integrated over ``tau``, the controller's held); default the sample's.
    init : casadi.Function, optional
        ``init(inp) -> s0``: the state at the start from the parameters (a closed loop's
        initial plant state); default the constant ``s0``.
    """

    case: str
    what: str
    identifier: str
    T: float
    eval: casadi.Function
    s0: np.ndarray
    inputs: tuple[FmuVariable, ...]
    parameters: tuple[FmuVariable, ...]
    outputs: tuple[FmuVariable, ...]
    adaptive: FmuVariable
    dependencies: dict[int, tuple[int, ...]] = field(default_factory=dict)
    description: str = ""
    between: casadi.Function | None = None
    init: casadi.Function | None = None

    @property
    def reals(self) -> tuple[FmuVariable, ...]:
        """The Real variables in value-reference order: inputs, parameters, outputs."""
        return self.inputs + self.parameters + self.outputs

    def variable(self, name: str) -> FmuVariable:
        """The variable called ``name`` (a Real one or ``adaptive``).

        Parameters
        ----------
        name : str
            The FMU variable name, e.g. ``"y_c"`` or ``"y[2]"``.

        Returns
        -------
        FmuVariable
            Its value reference, causality, start value and unit.

        Raises
        ------
        UnknownNameError
            The FMU has no variable of that name (the message lists them).
        """
        for v in (*self.reals, self.adaptive):
            if v.name == name:
                return v
        raise UnknownNameError(f"{self.identifier} has no variable {name!r}; it has "
                               f"{', '.join(v.name for v in (*self.reals, self.adaptive))}")


def c_identifier(case: str) -> str:
    """``"cart-pendulum"`` -> ``"cart_pendulum"`` (checked to be a C identifier)."""
    ident = case.replace("-", "_")
    if not ident.isidentifier():
        raise ExportError(f"case name {case!r} does not give a C identifier ({ident!r})")
    return ident


def _check_what(what: str) -> None:
    if what not in WHATS:
        raise UnknownNameError(f"unknown FMU kind {what!r}; use one of {', '.join(WHATS)}")


def _check_fmi(fmi: int) -> None:
    if fmi not in FMI_VERSIONS:
        raise ExportError(f"FMI version {fmi!r} is not supported; use 2 or 3")


def _label(text: str) -> str:
    """A design's name as a file and identifier label (``"user design"`` -> ``user-design``)."""
    return re.sub(r"[^0-9A-Za-z]+", "-", text).strip("-").lower() or "design"


def _names(base: str, n: int) -> list[str]:
    return [base] if n == 1 else [f"{base}[{i + 1}]" for i in range(n)]


def check_export_design(design, plant) -> None:
    if not isinstance(design, AugmentedDesign):
        raise ExportError(f"expected an AugmentedDesign to export; found "
                          f"{type(design).__name__} {design!r:.40}. For a built-in case use "
                          "adaug.paper.export_case_fmu(case, path)")
    if plant is None:
        raise ExportError("exporting a design needs its plant: pass plant=SymbolicPlant (the "
                          "truth model for closed-loop FMUs, the measured outputs' names for "
                          "controller FMUs)")


def fmu_model(design, plant, what: str = "closed-loop", *, name: str | None = None,
              substeps: int | None = None, quanta=None, x0=None) -> FmuModel:
    """The variables and the sample function of the FMU ``what``.

    The sample function is that of :func:`adaug.sim.sensors.fault_closed_loop` (adaptive
    mode, tunable gains: the loop ``adaug run`` and :func:`adaug.sim.monte_carlo` simulate,
    its sensors quantised by the parameters ``quantum[i]``, its input limited by ``u_max``
    and ``rate_limit``, its initial state the parameters ``<state>_0``) for a closed-loop FMU
    and of :func:`adaug.sim.controller_function` for a controller FMU; the module
    description gives the variables and their value references.

    Parameters
    ----------
    design : AugmentedDesign
        The design to export.
    plant : SymbolicPlant
        The truth model: the plant of a closed-loop FMU; its measured outputs name the inputs
        of a controller FMU.
    what : {"closed-loop", "controller"}, default "closed-loop"
        The sampled closed loop (inputs ``y_c`` and the plant's disturbances) or the
        controller alone (inputs the measured outputs and ``y_c``, output ``u``).
    name : str, optional
        The label of the identifier ``adaug_<name>_<what>`` (default the design's name); runs
        of characters other than letters and digits become ``-``, letters lower case.
    substeps : int, optional
        RK4 steps per sample of the plant (closed loop; default
        :data:`~adaug.sim.design_loop.DEFAULT_SUBSTEPS`).
    quanta : array_like, shape (p,), optional
        Start values of the encoder quanta ``quantum[i]`` of the measured outputs (their
        units; 0: exact, the default).
    x0 : array_like, shape (n,), optional
        Start values of the initial plant state ``<state>_0`` (default the origin).

    Returns
    -------
    FmuModel
        The FMU before any C is generated.

    Raises
    ------
    UnknownNameError
        ``what`` is neither ``"closed-loop"`` nor ``"controller"``.
    ExportError
        ``design`` is not an :class:`~adaug.synthesis.AugmentedDesign`, ``plant`` is None, or
        the label does not give a C identifier.
    DimensionError
        The plant measures another number of outputs than the design reads.
    """
    _check_what(what)
    check_export_design(design, plant)
    case = _label(name or getattr(design, "name", "design"))
    g, gains = casadi.SX.sym("adaptive"), casadi.SX.sym("gains", 3)
    if what == "closed-loop":
        sc, loop = fault_closed_loop(design, plant, "adaptive", substeps=substeps,
                                     parameters_as_input=True)
        smp = _closed_loop_sample(sc, loop, plant, case, g, gains, quanta, x0)
    else:
        sc, loop = design_closed_loop(design, plant, "adaptive", tunable=True,
                                      substeps=substeps)
        smp = _controller_sample(sc, loop, plant, case, g, gains)
    ident = f"adaug_{c_identifier(case)}_{what.replace('-', '_')}"
    fn = casadi.Function(f"{ident}_eval", [smp.s, smp.inp], [smp.s_next, smp.out], ["s", "inp"],
                         ["s_next", "out"])
    between = casadi.Function(f"{ident}_between", [smp.s, smp.inp, smp.tau],
                              [smp.out_between], ["s", "inp", "tau"], ["out"])
    init = casadi.Function(f"{ident}_init", [smp.inp], [smp.s_init], ["inp"], ["s0"])
    in_vars, par_vars, out_vars, adaptive = _variables(smp.inputs, smp.outputs,
                                                       _gain_parameters(sc.design.nn)
                                                       + smp.parameters)
    return FmuModel(case=case, what=what, identifier=ident, T=float(sc.T), eval=fn,
                    s0=np.asarray(init(_start_inputs(in_vars, par_vars, adaptive))).ravel(),
                    inputs=in_vars, parameters=par_vars, outputs=out_vars, adaptive=adaptive,
                    dependencies=_direct_dependencies(fn, in_vars, out_vars),
                    description=smp.description, between=between, init=init)


def _start_inputs(in_vars, par_vars, adaptive) -> np.ndarray:
    """The model input ``inp`` at the start values (inputs 0)."""
    return np.concatenate([[v.start for v in in_vars], [float(adaptive.start)],
                           [v.start for v in par_vars]]).astype(float)


@dataclass(frozen=True)
class _Sample:
    """The symbolic sample of an FMU and the names of its variables, before the function."""

    s: casadi.SX
    inp: casadi.SX
    s_next: casadi.SX
    out: casadi.SX
    inputs: list[tuple[str, str, str]]   # (name, description, unit), value-reference order
    outputs: list[tuple[str, str, str]]
    description: str
    tau: casadi.SX            # time since the sample instant, s
    out_between: casadi.SX    # the outputs at tau (see FmuModel.between)
    s_init: casadi.SX         # the initial state from inp (the parameters)
    parameters: list          # (name, start, description, unit, variability) after the gains


def _measured(plant) -> tuple[list[str], list[str], str]:
    """The plant's measured outputs' names and units, and the unit of the regulated one."""
    units = dict(zip(map(str, plant.states), plant.state_units))
    out_names = list(plant.output_names)
    out_units = [units.get(str(e), "") for _, e in plant.outputs]
    return out_names, out_units, out_units[out_names.index(plant.regulated)]


def _closed_loop_sample(sc, loop, plant, case: str, g: casadi.SX, gains: casadi.SX, quanta,
                        x0) -> _Sample:
    """The closed-loop FMU: the loop of ``adaug run`` (sensor and actuator wrapper of
    :func:`adaug.sim.sensors.fault_controller`); state ``s = (x, c, y_held, u_last)``, inputs
    ``y_c`` and the disturbances, parameters the quanta, the input limits and ``x0``."""
    out_names, out_units, reg_unit = _measured(plant)
    p, n_x, n_c, n_d = len(out_names), loop.n_x, loop.n_c, loop.n_d
    SX = casadi.SX
    yc, d = SX.sym("y_c"), SX.sym("d", n_d)
    q, u_max, rate, xs = SX.sym("q", p), SX.sym("u_max"), SX.sym("rate"), SX.sym("x0", n_x)
    # the plant's parameters are inputs of the sample, as in the runs of adaug run and
    # monte_carlo (the same expression graph: the same numbers to the last bit)
    pp = SX.sym("p", loop.n_p)
    inputs = [("y_c", f"command for {plant.regulated} (reference-model input)", reg_unit)]
    inputs += [(nm, f"disturbance {sym} at the plant input", u) for nm, sym, u
               in zip(_names("d", n_d), plant.disturbances, plant.disturbance_units)]
    quanta = np.zeros(p) if quanta is None else np.asarray(quanta, dtype=float).reshape(p)
    x0 = np.zeros(n_x) if x0 is None else np.asarray(x0, dtype=float).reshape(n_x)
    if not (np.all(np.isfinite(quanta)) and np.all(quanta >= 0)):
        raise ExportError(f"encoder quanta {quanta.tolist()} refused: each must be a finite "
                          "number >= 0 (0: exact)")
    if not np.all(np.isfinite(x0)):
        raise ExportError(f"initial state {x0.tolist()} refused: every entry must be finite")
    # (name, start, description, unit, variability, lower bound (value, strict) or None):
    # the FMU refuses a value out of its range when it is set (fmiError and a log message)
    nonneg = (0.0, False)
    parameters = [(nm, float(v), f"encoder quantum of {o} (0: exact)", u, "tunable", nonneg)
                  for nm, v, o, u in zip(_names("quantum", p), quanta, out_names, out_units)]
    parameters += [("u_max", NO_LIMIT, f"limit of |{plant.input}|", plant.input_unit,
                    "tunable", nonneg),
                   ("rate_limit", NO_LIMIT, f"limit of |d{plant.input}/dt|",
                    f"{plant.input_unit}/s", "tunable", nonneg)]
    parameters += [(f"{st}_0", float(v), f"initial {st}", un, "fixed", None)
                   for st, v, un in zip(map(str, plant.states), x0, plant.state_units)]
    parameters += [(str(sym), float(par.value), f"plant parameter {sym} ({par.source})",
                    par.unit, "tunable", _sign_bound(sym, float(par.value)))
                   for sym, par in ((sym, plant.parameters[str(sym)])
                                    for sym in plant.parameters.symbols)]
    s = SX.sym("s", n_x + n_c)
    w = FaultInputLayout(p).pack(y_c=yc, g=g, gains=gains, quantum=q, u_max=u_max, rate=rate)
    x_next, c_next, rec = loop.step(s[:n_x], s[n_x:], w, d, pp)
    sig = {name: rec[sl] for name, sl in loop.record_slices().items()}
    out = casadi.vertcat(sig["y"], sig["y_l"], sig["u"], sig["u_ad"], sig["norm_M"],
                         sig["norm_N"])
    outputs = [(nm, f"measured output {o} at the sample (true value)", u)
               for nm, o, u in zip(_names("y", p), out_names, out_units)]
    outputs += [(nm, f"reference-model output for {o}", u)
                for nm, o, u in zip(_names("y_l", p), out_names, out_units)]
    outputs += [("u", f"plant input {plant.input} applied over the sample", plant.input_unit),
                ("u_ad", "adaptive part of u (u = u_lc - u_ad)", plant.input_unit),
                ("norm_M", "||M|| of the NN output weights after the sample", ""),
                ("norm_N", "||N||_F of the NN input weights after the sample", "")]
    desc = (f"adaug {case}: truth plant (RK4, {loop.substeps} steps per sample) in closed "
            f"loop with the adaptive augmented controller behind quantised encoders, sample "
            f"time {sc.T:g} s; the controller samples its inputs at the instants k T, the "
            "plant runs between them")
    # between two sample instants: the plant integrated over tau with the sample's u held
    # (its trajectory at the instants stays that of the sample), the controller's outputs held
    tau = SX.sym("tau")
    flow = rk4_flow(plant_function(plant, parameters_as_input=True), loop.substeps)
    x_tau = flow(s[:n_x], sig["u"], d, pp, tau)
    out_between = casadi.vertcat(output_function(plant)(x_tau), out[p:])
    # the state at the start: (x0, c0, the first held measurement y(x0), u_last = 0)
    s_init = casadi.vertcat(xs, casadi.DM(sc.initial_state()), output_function(plant)(xs), 0)
    inp = casadi.vertcat(yc, d, g, gains, q, u_max, rate, xs, pp)
    return _Sample(s, inp, casadi.vertcat(x_next, c_next), out, inputs, outputs, desc, tau,
                   out_between, s_init, parameters)


def _controller_sample(sc, loop, plant, case: str, g: casadi.SX, gains: casadi.SX) -> _Sample:
    """The controller FMU: state ``s = c``, inputs the measured outputs and ``y_c``."""
    out_names, out_units, reg_unit = _measured(plant)
    SX = casadi.SX
    y, yc, s = SX.sym("y", len(out_names)), SX.sym("y_c"), SX.sym("s", loop.n_c)
    ctrl = controller_function(sc, "adaptive", tunable=True)
    u, c_next, _ = ctrl(s, y, casadi.vertcat(yc, g, gains))
    inputs = [(o, f"measured output {o} at the sample", un)
              for o, un in zip(out_names, out_units)]
    inputs += [("y_c", f"command for {plant.regulated} (reference-model input)", reg_unit)]
    outputs = [("u", f"plant input {plant.input} to hold over the sample", plant.input_unit)]
    desc = (f"adaug {case}: adaptive augmented controller, sample time {sc.T:g} s; it samples "
            "the measured outputs and y_c at the instants k T and holds u until the next one")
    return _Sample(s, casadi.vertcat(y, yc, g, gains), c_next, u, inputs, outputs, desc,
                   SX.sym("tau"), u, casadi.DM(sc.initial_state()), [])


def _gain_parameters(nn) -> list:
    """The tunable gains of (22): ``(name, start, description, unit, variability)``."""
    # 0 is a gain's limit (no adaptation, no leak); a negative one would destabilise (22)
    return [("Gamma_M", float(nn.gamma_M), "adaptation gain Gamma_M = gamma_M I of the output "
             "weights M (22)", "", "tunable", (0.0, False)),
            ("Gamma_N", float(nn.gamma_N), "adaptation gain Gamma_N = gamma_N I of the input "
             "weights N (22)", "", "tunable", (0.0, False)),
            ("k_sigma", float(nn.k), "sigma-modification gain k of (22)", "", "tunable",
             (0.0, False))]


def _sign_bound(sym, value: float) -> tuple[float, bool] | None:
    """The range a plant parameter's SymPy assumptions give: ``> 0`` for a positive symbol
    (``>= 0`` when its own value is 0), ``>= 0`` for a nonnegative one, else any number."""
    if sym.is_positive:
        return (0.0, value != 0.0)
    if sym.is_nonnegative:
        return (0.0, False)
    return None


def _variables(inputs, outputs, parameters) -> tuple:
    """``(inputs, parameters, outputs, adaptive)`` as :class:`FmuVariable` with their value
    references: ``time`` 0, then inputs, parameters (the gains of (22) first), outputs, and
    the Boolean."""
    n_u, n_p = len(inputs), len(parameters)
    names = [n for n, *_ in inputs] + [n for n, *_ in parameters] + [n for n, *_ in outputs]
    twice = sorted({n for n in names if names.count(n) > 1} | ({"adaptive"} & set(names)))
    if twice:
        raise ExportError(f"FMU variable name(s) {', '.join(twice)} used twice (a plant "
                          "parameter named like an input, output or FMU parameter); rename it")
    in_vars = tuple(FmuVariable(n, 1 + i, "input", "continuous", 0.0, dsc, un)
                    for i, (n, dsc, un) in enumerate(inputs))
    par_vars = tuple(FmuVariable(n, 1 + n_u + i, "parameter", var, float(v), dsc, un,
                                 lower=None if lo is None else lo[0],
                                 lower_open=bool(lo and lo[1]))
                     for i, (n, v, dsc, un, var, lo) in enumerate(parameters))
    out_vars = tuple(FmuVariable(n, 1 + n_u + n_p + i, "output", "continuous", None, dsc, un)
                     for i, (n, dsc, un) in enumerate(outputs))
    adaptive = FmuVariable("adaptive", 1 + n_u + n_p + len(outputs), "parameter", "tunable",
                           True, "adaptive element on (u = u_lc - u_ad) or off (u = u_lc)",
                           kind="Boolean")
    return in_vars, par_vars, out_vars, adaptive


def _direct_dependencies(fn: casadi.Function, in_vars, out_vars) -> dict[int, tuple[int, ...]]:
    """Output value reference -> the input value references it depends on directly (the
    structural Jacobian sparsity of ``out`` with respect to the inputs)."""
    n_u = len(in_vars)
    rows, cols = fn.jac_sparsity(1, 1).get_triplet()  # out x inp
    deps: dict[int, set[int]] = {v.vr: set() for v in out_vars}
    for r, c in zip(rows, cols):
        if c < n_u:
            deps[out_vars[r].vr].add(in_vars[c].vr)
    return {k: tuple(sorted(v)) for k, v in deps.items()}


# --------------------------------------------------------------------------- sources
def c_array(values) -> str:
    vals = [repr(float(v)) for v in np.asarray(values, dtype=float).ravel()]
    if not vals:
        vals = ["0.0"]
    lines = [", ".join(vals[i:i + 4]) for i in range(0, len(vals), 4)]
    return "{\n    " + ",\n    ".join(lines) + "\n}"


def _functions(model: FmuModel) -> list[casadi.Function]:
    """The CasADi functions of an FMU: the sample, and the outputs between two instants."""
    between = model.between
    if between is None:  # a model made by hand: between two instants, the sample's outputs
        s, inp, tau = (casadi.SX.sym(n, k) for n, k in
                       (("s", model.eval.numel_in(0)), ("inp", model.eval.numel_in(1)),
                        ("tau", 1)))
        between = casadi.Function(f"{model.identifier}_between", [s, inp, tau],
                                  [model.eval(s, inp)[1]], ["s", "inp", "tau"], ["out"])
    init = model.init
    if init is None:
        inp = casadi.SX.sym("inp", model.eval.numel_in(1))
        init = casadi.Function(f"{model.identifier}_init", [inp],
                               [casadi.DM(np.asarray(model.s0, dtype=float))], ["inp"], ["s0"])
    return [model.eval, between, init]


def _c_string(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", " ") + '"'


def _config_header(model: FmuModel, token: str, fmi: int) -> str:
    fn, between, init = _functions(model)
    reals = model.reals
    v0 = [v.start if v.start is not None else 0.0 for v in reals]
    names = ", ".join(f'"{v.name}"' for v in reals)
    fixed = ", ".join("1" if v.variability == "fixed" else "0" for v in reals)
    lo = c_array([0.0 if v.lower is None else v.lower for v in reals])
    lo_kind = ", ".join("0" if v.lower is None else ("2" if v.lower_open else "1")
                        for v in reals)
    why = ", ".join(_c_string(v.description) for v in reals)
    return f"""/* Generated by adaug for {model.identifier}: sizes, start values, names. */
#ifndef ADAUG_FMU_CONFIG_H
#define ADAUG_FMU_CONFIG_H

#define ADAUG_MODEL_IDENTIFIER "{model.identifier}"
#define ADAUG_TOKEN "{token}"
#define ADAUG_FMI_VERSION {fmi}
#define ADAUG_CASADI_HEADER "{model.identifier}_casadi.h"
#define ADAUG_EVAL {fn.name()}
#define ADAUG_BETWEEN {between.name()}
#define ADAUG_INIT {init.name()}
#define ADAUG_T {model.T!r}
#define ADAUG_NS {fn.numel_in(0)}
#define ADAUG_NU {len(model.inputs)}
#define ADAUG_NP {len(model.parameters)}
#define ADAUG_NY {len(model.outputs)}
#define ADAUG_ADAPTIVE_START {1 if model.adaptive.start else 0}
#define ADAUG_SZ_ARG {max(1, fn.sz_arg(), between.sz_arg(), init.sz_arg())}
#define ADAUG_SZ_RES {max(1, fn.sz_res(), between.sz_res(), init.sz_res())}
#define ADAUG_SZ_IW {max(1, fn.sz_iw(), between.sz_iw(), init.sz_iw())}
#define ADAUG_SZ_W {max(1, fn.sz_w(), between.sz_w(), init.sz_w())}

static const double adaug_s0[ADAUG_NS > 0 ? ADAUG_NS : 1] = {c_array(model.s0)};
static const double adaug_v0[{len(reals)}] = {c_array(v0)};
static const char *const adaug_real_names[{len(reals)}] = {{{names}}};
/* 1: a parameter that is fixed once the initialization mode is left */
static const unsigned char adaug_fixed[{len(reals)}] = {{{fixed}}};
/* the range a set accepts: kind 0 any finite number, 1 >= lo, 2 > lo (why: the variable) */
static const double adaug_lo[{len(reals)}] = {lo};
static const unsigned char adaug_lo_kind[{len(reals)}] = {{{lo_kind}}};
static const char *const adaug_range_why[{len(reals)}] = {{{why}}};

#endif
"""


def _casadi_sources(fns: list[casadi.Function], stem: str) -> dict[str, str]:
    with tempfile.TemporaryDirectory() as tmp:
        cwd = os.getcwd()
        os.chdir(tmp)
        try:
            cg = casadi.CodeGenerator(f"{stem}.c", {"with_header": True, "casadi_real": "double"})
            for fn in fns:
                cg.add(fn)
            cg.generate()
        finally:
            os.chdir(cwd)
        return {n: (Path(tmp) / n).read_text() for n in (f"{stem}.c", f"{stem}.h")}


def _fmi_headers(fmi: int) -> dict[str, str]:
    import fmpy  # the FMI headers ship with FMPy; needed only when sources are written

    folder = Path(fmpy.__file__).parent / "c-code"
    out = {}
    for name in _HEADERS[fmi]:
        path = folder / name
        if not path.is_file():
            raise ExportError(f"the FMI {fmi} header {name} is not in {folder}; reinstall fmpy "
                              "(it ships the FMI headers)")
        out[name] = path.read_text()
    if fmi == 2:
        out["fmi2Functions.h"] = _with_function_prefix(out["fmi2Functions.h"])
    return out


#: the FMI 2.0 standard's rule for FMI2_FUNCTION_PREFIX (static linking of several FMUs),
#: which FMPy's copy of fmi2Functions.h replaces with "no prefix"
_PREFIX_RULE = """#if defined(FMI2_FUNCTION_PREFIX)
  #define fmi2Paste(a, b) a ## b
  #define fmi2PasteB(a, b) fmi2Paste(a, b)
  #define fmi2FullName(name) fmi2PasteB(FMI2_FUNCTION_PREFIX, name)
#else
  #define fmi2FullName(name) name
#endif"""


def _with_function_prefix(header: str) -> str:
    plain = "#define fmi2FullName(name) name"
    if "fmi2PasteB" in header or header.count(plain) != 1:
        return header  # the standard's own header, or one this does not know
    return header.replace(plain, _PREFIX_RULE)


def _unity(identifier: str, parts: list[str]) -> str:
    includes = "\n".join(f'#include "{p}"' for p in parts)
    return f"""/* Generated by adaug: the one C file of {identifier}.
 *
 * Every function of the FMU but the FMI API is static (CASADI_SYMBOL_EXPORT and
 * ADAUG_INTERNAL below), so that two adaug FMUs never share a symbol: loaded together
 * (RTLD_GLOBAL) or linked into one program (with FMI2_FUNCTION_PREFIX /
 * FMI3_FUNCTION_PREFIX), each one calls its own code.
 */
#define CASADI_SYMBOL_EXPORT static
#define ADAUG_INTERNAL static
{includes}
"""


def fmu_sources(model: FmuModel, fmi: int, token: str) -> tuple[dict[str, str], list[str]]:
    """The files of ``sources/`` and the names of the C files to compile (one: the unity
    file ``<identifier>.c`` that includes the others)."""
    stem = f"{model.identifier}_casadi"
    files = _casadi_sources(_functions(model), stem)
    files["adaug_fmu_config.h"] = _config_header(model, token, fmi)
    for name in ("adaug_fmu_core.h", "adaug_fmu_core.c", _WRAPPER[fmi]):
        files[name] = (_FMI_DIR / name).read_text()
    files.update(_fmi_headers(fmi))
    unity = f"{model.identifier}.c"
    files[unity] = _unity(model.identifier, [f"{stem}.c", "adaug_fmu_core.c", _WRAPPER[fmi]])
    return files, [unity]


# --------------------------------------------------------------------------- XML
def _attrs(**kw) -> str:
    return " ".join(f"{k}={quoteattr(str(v))}" for k, v in kw.items() if v is not None)


def _fmt(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    return repr(float(v))


def _min(v: FmuVariable) -> str | None:
    """The ``min`` attribute of a variable with a lower bound (its set refuses less)."""
    return None if v.lower is None else _fmt(v.lower)


def _units(model: FmuModel) -> str:
    """``<UnitDefinitions>`` of every unit used (``s`` for time included)."""
    units = sorted({v.unit for v in model.reals if v.unit} | {"s"})
    body = "\n".join(f'    <Unit name={quoteattr(u)}/>' for u in units)
    return f"  <UnitDefinitions>\n{body}\n  </UnitDefinitions>\n"


#: the log categories the FMI wrappers use (``fmi2_wrapper.c``, ``fmi3_wrapper.c``)
LOG_CATEGORIES = """  <LogCategories>
    <Category name="logStatusError" description="a call that failed: what and why"/>
    <Category name="logAll" description="every other message"/>
  </LogCategories>
"""

STOP_TIME = 10.0
"""DefaultExperiment stopTime, s (a suggestion; the FMU runs for any horizon)."""


def _experiment(model: FmuModel) -> str:
    return (f'  <DefaultExperiment startTime="0.0" stopTime="{STOP_TIME!r}" '
            f'stepSize="{model.T!r}"/>')


def model_description_fmi2(model: FmuModel, token: str, sources: list[str]) -> str:
    """``modelDescription.xml`` for FMI 2.0 Co-Simulation."""
    files = "\n".join(f"      <File name={quoteattr(s)}/>" for s in sources)
    var_xml = ['    <ScalarVariable name="time" valueReference="0" causality="independent" '
               'variability="continuous" description="simulation time, s">\n'
               '      <Real unit="s"/>\n    </ScalarVariable>']
    for v in (*model.reals, model.adaptive):
        initial = {"parameter": "exact", "output": "calculated"}.get(v.causality)
        head = _attrs(name=v.name, valueReference=v.vr, description=v.description or None,
                      causality=v.causality, variability=v.variability, initial=initial)
        if v.kind == "Boolean":
            body = f'<Boolean start="{_fmt(bool(v.start))}"/>'
        else:
            start = None if v.start is None else _fmt(v.start)
            body = f"<Real {_attrs(unit=v.unit or None, start=start, min=_min(v))}/>"
        var_xml.append(f"    <ScalarVariable {head}>\n      {body}\n    </ScalarVariable>")
    index = {0: 1}
    for i, v in enumerate((*model.reals, model.adaptive)):
        index[v.vr] = i + 2
    outs, inits = [], []
    for v in model.outputs:
        dep = model.dependencies.get(v.vr, ())
        dep_s = " ".join(str(index[d]) for d in dep)
        kind_s = " ".join("dependent" for _ in dep)
        outs.append(f'      <Unknown index="{index[v.vr]}" dependencies="{dep_s}" '
                    f'dependenciesKind="{kind_s}"/>')
        inits.append(f'      <Unknown index="{index[v.vr]}"/>')
    units = _units(model)
    head = _attrs(fmiVersion="2.0", modelName=model.identifier, guid=token,
                  description=model.description, generationTool="adaug",
                  variableNamingConvention="structured", numberOfEventIndicators=0)
    cs = _attrs(modelIdentifier=model.identifier, canHandleVariableCommunicationStepSize="true",
                canInterpolateInputs="false", maxOutputDerivativeOrder=0,
                canRunAsynchronuously="false", canBeInstantiatedOnlyOncePerProcess="false",
                canNotUseMemoryManagementFunctions="true", canGetAndSetFMUstate="true",
                canSerializeFMUstate="true", providesDirectionalDerivative="false")
    nl = "\n"
    return f"""<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription {head}>
  <CoSimulation {cs}>
    <SourceFiles>
{files}
    </SourceFiles>
  </CoSimulation>
{units}{LOG_CATEGORIES}{_experiment(model)}
  <ModelVariables>
{nl.join(var_xml)}
  </ModelVariables>
  <ModelStructure>
    <Outputs>
{nl.join(outs)}
    </Outputs>
    <InitialUnknowns>
{nl.join(inits)}
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
"""


def model_description_fmi3(model: FmuModel, token: str) -> str:
    """``modelDescription.xml`` for FMI 3.0 Co-Simulation."""
    var_xml = ['    <Float64 name="time" valueReference="0" causality="independent" '
               'variability="continuous" description="simulation time, s" unit="s"/>']
    for v in (*model.reals, model.adaptive):
        initial = {"parameter": "exact", "output": "calculated"}.get(v.causality)
        start = None if v.start is None else _fmt(v.start)
        tag = "Boolean" if v.kind == "Boolean" else "Float64"
        attrs = _attrs(name=v.name, valueReference=v.vr, description=v.description or None,
                       causality=v.causality, variability=v.variability, initial=initial,
                       start=start, unit=(v.unit or None) if tag == "Float64" else None,
                       min=_min(v) if tag == "Float64" else None)
        var_xml.append(f"    <{tag} {attrs}/>")
    outs, inits = [], []
    for v in model.outputs:
        dep = model.dependencies.get(v.vr, ())
        dep_s = " ".join(str(d) for d in dep)
        kind_s = " ".join("dependent" for _ in dep)
        outs.append(f'    <Output valueReference="{v.vr}" dependencies="{dep_s}" '
                    f'dependenciesKind="{kind_s}"/>')
        inits.append(f'    <InitialUnknown valueReference="{v.vr}"/>')
    head = _attrs(fmiVersion="3.0", modelName=model.identifier, instantiationToken=token,
                  description=model.description, generationTool="adaug",
                  variableNamingConvention="structured")
    cs = _attrs(modelIdentifier=model.identifier, canHandleVariableCommunicationStepSize="true",
                fixedInternalStepSize=repr(model.T), maxOutputDerivativeOrder=0,
                canGetAndSetFMUState="true", canSerializeFMUState="true",
                providesDirectionalDerivatives="false", providesAdjointDerivatives="false",
                canBeInstantiatedOnlyOncePerProcess="false", hasEventMode="false",
                providesIntermediateUpdate="false", canReturnEarlyAfterIntermediateUpdate="false",
                recommendedIntermediateInputSmoothness=0, providesEvaluateDiscreteStates="false")
    nl = "\n"
    return f"""<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription {head}>
  <CoSimulation {cs}/>
{_units(model)}{LOG_CATEGORIES}{_experiment(model)}
  <ModelVariables>
{nl.join(var_xml)}
  </ModelVariables>
  <ModelStructure>
{nl.join(outs)}
{nl.join(inits)}
  </ModelStructure>
</fmiModelDescription>
"""


def build_description_fmi3(model: FmuModel, sources: list[str]) -> str:
    """``sources/buildDescription.xml`` (FMI 3.0): what ``fmpy compile`` builds."""
    files = "\n".join(f"      <SourceFile name={quoteattr(s)}/>" for s in sources)
    return f"""<?xml version="1.0" encoding="UTF-8"?>
<fmiBuildDescription fmiVersion="3.0">
  <BuildConfiguration modelIdentifier={quoteattr(model.identifier)}>
    <SourceFileSet language="C99">
{files}
    </SourceFileSet>
  </BuildConfiguration>
</fmiBuildDescription>
"""


# --------------------------------------------------------------------------- build
def _token(model: FmuModel, fmi: int, files: dict[str, str]) -> str:
    h = hashlib.sha256(f"{model.identifier}\0{fmi}\0".encode())
    for name in sorted(files):
        if name != "adaug_fmu_config.h":
            h.update(name.encode() + b"\0" + files[name].encode() + b"\0")
    h.update(np.asarray(model.s0, dtype=float).tobytes())
    x = h.hexdigest()
    return f"{{{x[:8]}-{x[8:12]}-{x[12:16]}-{x[16:20]}-{x[20:32]}}}"


def compile_binary(files: dict[str, str], c_files: list[str], identifier: str, *,
                   compiler: str | None = None, flags=CFLAGS) -> bytes:
    """Compile the FMU sources to a shared library; its bytes.

    Raises
    ------
    CompilationError
        No C compiler, or it failed (the message carries its output).
    """
    cc = find_compiler(compiler)
    if cc is None:
        raise CompilationError("no C compiler found (tried $CC, gcc, cc): install gcc or set CC "
                               "to build the FMU binary")
    with tempfile.TemporaryDirectory() as tmp:
        for name, text in files.items():
            (Path(tmp) / name).write_text(text)
        lib = Path(tmp) / f"{identifier}.so"
        cmd = [cc, *flags, f"-I{tmp}", "-o", str(lib), *(str(Path(tmp) / c) for c in c_files),
               "-lm"]
        proc = subprocess.run(cmd, capture_output=True, text=True, check=False)
        if proc.returncode != 0:
            raise CompilationError(f"compiling the FMU {identifier} failed (exit code "
                                   f"{proc.returncode}):\n{proc.stderr.strip()}")
        return lib.read_bytes()


def _zip(entries: dict[str, bytes]) -> bytes:
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as zf:
        for name in sorted(entries):
            info = zipfile.ZipInfo(name, date_time=(1980, 1, 1, 0, 0, 0))
            info.compress_type = zipfile.ZIP_DEFLATED
            info.external_attr = 0o644 << 16
            zf.writestr(info, entries[name])
    return buf.getvalue()


@dataclass(frozen=True)
class FmuExport:
    """What :func:`export_fmu` wrote.

    Parameters
    ----------
    path : pathlib.Path
        The ``.fmu`` file.
    identifier : str
        The FMI model identifier, ``adaug_<case>_<what>``.
    fmi : {2, 3}
        The FMI version.
    what : {"closed-loop", "controller"}
        The kind of FMU.
    case : str
        The label of the design in the identifier.
    size : int
        Size of the archive, bytes.
    token : str
        The GUID (FMI 2) or instantiation token (FMI 3), a hash of the contents.
    variables : dict of str to int
        Value reference by variable name (``time`` has 0 and is not listed).
    """

    path: Path
    identifier: str
    fmi: int
    what: str
    case: str
    size: int
    token: str
    variables: dict[str, int]

    def to_json(self) -> dict:
        """The export as a JSON-serialisable dict.

        Returns
        -------
        dict
            ``path`` (text), ``identifier``, ``fmi``, ``what``, ``case``, ``size_bytes``,
            ``token`` and ``value_references``.
        """
        return {"path": str(self.path), "identifier": self.identifier, "fmi": self.fmi,
                "what": self.what, "case": self.case, "size_bytes": self.size,
                "token": self.token, "value_references": dict(self.variables)}


def fmu_bytes(model: FmuModel, fmi: int = 2, *, compiler: str | None = None) -> tuple[bytes, str]:
    """The FMU archive of ``model`` and its GUID / instantiation token.

    The sources (CasADi's C of ``model.eval``, the FMI wrapper, FMPy's FMI headers), the
    model description and the binary compiled for the platform directory (``linux64`` for
    FMI 2, ``x86_64-linux`` for FMI 3), in a deterministic zip archive.

    Parameters
    ----------
    model : FmuModel
        What the FMU computes (:func:`fmu_model`).
    fmi : {2, 3}, default 2
        FMI version (Co-Simulation).
    compiler : str, optional
        C compiler command (default ``$CC``, gcc, cc).

    Returns
    -------
    tuple of (bytes, str)
        The archive and its token (``{8-4-4-4-12}`` hexadecimal digits of a SHA-256 of the
        identifier, the version, the sources and the initial state).

    Raises
    ------
    ExportError
        Unsupported FMI version, or FMPy's FMI headers are missing.
    CompilationError
        No compiler, or it failed.
    """
    _check_fmi(fmi)
    files, c_files = fmu_sources(model, fmi, token="")
    token = _token(model, fmi, files)
    files["adaug_fmu_config.h"] = _config_header(model, token, fmi)
    binary = compile_binary(files, c_files, model.identifier, compiler=compiler)
    entries = {f"sources/{n}": t.encode() for n, t in files.items()}
    if fmi == 2:
        md = model_description_fmi2(model, token, c_files)
    else:
        md = model_description_fmi3(model, token)
        entries["sources/buildDescription.xml"] = build_description_fmi3(model, c_files).encode()
    entries["modelDescription.xml"] = md.encode()
    entries[f"binaries/{_PLATFORM_DIR[fmi]}/{model.identifier}.so"] = binary
    return _zip(entries), token


def export_fmu(design, path: str | os.PathLike, *, plant=None, what: str = "closed-loop",
               fmi: int = 2, compiler: str | None = None, name: str | None = None,
               substeps: int | None = None, quanta=None, x0=None) -> FmuExport:
    """Write the FMU ``what`` (``"closed-loop"`` or ``"controller"``) of ``design`` to ``path``.

    Parameters
    ----------
    design : AugmentedDesign
        The design to export.
    path : path
        The ``.fmu`` file; written atomically (nothing half-written on failure).
    plant : SymbolicPlant
        Its truth model (see :func:`fmu_model`); required. The paper's cases:
        :func:`adaug.paper.export_case_fmu`.
    what : {"closed-loop", "controller"}, default "closed-loop"
        The sampled closed loop of ``plant`` and the controller, or the controller alone.
    fmi : {2, 3}, default 2
        FMI version (Co-Simulation).
    compiler : str, optional
        C compiler command (default ``$CC``, gcc, cc).
    name : str, optional
        The label of the identifier ``adaug_<name>_<what>`` (default the design's name; see
        :func:`fmu_model`).
    substeps : int, optional
        RK4 steps per sample of the plant in a closed-loop FMU (default
        :data:`~adaug.sim.design_loop.DEFAULT_SUBSTEPS`).
    quanta, x0 : array_like, optional
        Start values of a closed-loop FMU's encoder quanta and initial plant state (see
        :func:`fmu_model`).

    Returns
    -------
    FmuExport
        The path, identifier, token and value references of the written FMU.

    Raises
    ------
    UnknownNameError
        Unknown kind ``what``.
    ExportError
        Unsupported FMI version, the path does not end in ``.fmu``, ``design`` is not an
        :class:`~adaug.synthesis.AugmentedDesign` or ``plant`` is missing.
    DimensionError
        The plant measures another number of outputs than the design reads.
    CompilationError
        No compiler, or it failed.

    Examples
    --------
    A cart ``m x'' = F`` of 2 kg and a design on its model; the closed-loop FMU:

    >>> import os
    >>> import tempfile
    >>> import fmpy
    >>> import sympy as sp
    >>> from adaug.export import export_fmu
    >>> from adaug.modeling import (LinearNormalForm, Parameter, ParameterSet,
    ...                             from_mechanical, linearize)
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
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     exp = export_fmu(design, os.path.join(tmp, "cart.fmu"), plant=plant, name="cart")
    ...     found = exp.path.is_file()
    ...     md = fmpy.read_model_description(str(exp.path))
    >>> found, exp.identifier, md.fmiVersion, md.coSimulation.modelIdentifier
    (True, 'adaug_cart_closed_loop', '2.0', 'adaug_cart_closed_loop')

    The variables in value-reference order (module description): ``time``, the input
    ``y_c``, the parameters (the gains of (22), the encoder quantum, the input limits, the
    initial state, the plant's parameters), the outputs, the switch ``adaptive``:

    >>> [(v.name, v.valueReference) for v in md.modelVariables][:5]
    [('time', 0), ('y_c', 1), ('Gamma_M', 2), ('Gamma_N', 3), ('k_sigma', 4)]
    >>> [v.name for v in md.modelVariables][5:]
    ['quantum', 'u_max', 'rate_limit', 'x_0', 'v_0', 'm', 'y', 'y_l', 'u', 'u_ad', 'norm_M',
     'norm_N', 'adaptive']
    """
    _check_what(what)
    _check_fmi(fmi)
    check_export_design(design, plant)
    path = Path(path)
    if path.suffix.lower() != ".fmu":
        raise ExportError(f"the FMU file name must end in .fmu, got {str(path)!r}")
    model = fmu_model(design, plant, what, name=name, substeps=substeps, quanta=quanta, x0=x0)
    data, token = fmu_bytes(model, fmi, compiler=compiler)
    write_atomic(path, data)
    names = {v.name: v.vr for v in (*model.reals, model.adaptive)}
    return FmuExport(path=path, identifier=model.identifier, fmi=fmi, what=what, case=model.case,
                     size=len(data), token=token, variables=names)

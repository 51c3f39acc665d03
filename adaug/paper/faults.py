"""Faults injected into the paper's closed loops, and the table of how each loop copes.

A fault is a name and a value (``adaug run CASE SCENARIO --fault NAME[=VALUE]``; the
defaults and their reasons are ``CHOICES["simulation"]["fault_*"]``):

``noise``         white sensor noise, std = value x the encoder quantum of each output
``quantisation``  encoders of value x the stated resolutions (cart 0.05 mm, pendulum 0.09 deg,
                  torsional 2 pi / 16000 rad)
``saturation``    voltage limit ``|u| <= value`` V (default the case's ``*_u_max``)
``rate-limit``    slew-rate limit ``|du/dt| <= value`` V/s
``delay``         one sample of computation delay (value must be 1): ``u_k`` acts from t_(k+1)
``jitter``        a random extra delay ``delta_k`` ~ U[0, value] (fraction of T) of each input
                  update. The engine holds every input over a fixed step ``T``, so the update
                  is modelled by its sample average: the plant sees
                  ``(1 - delta_k) u_k + delta_k u_(k-1)`` over the sample (the same impulse
                  over the sample as ``u_(k-1)`` for ``delta_k T`` followed by ``u_k``)
``dropout``       the measurements freeze at their last value for value s
``mass-step``     the driven mass steps by +value %: bottom disk inertia ``J3`` (torsional) or
                  cart mass ``M``. The loop is compiled once with the plant parameters as a
                  run input (:func:`adaug.sim.plant_loop` ``parameters_as_input=True``); the
                  run is simulated up to the event with the nominal values and continued from
                  its final plant and controller state with the stepped ones
``nn-init``       NN weights ``M, N`` drawn from N(0, value^2) (seeded) instead of the design's
``gate``          the adaptive element switched off (``g = 0``) for value s, then back on

``dropout``, ``mass-step`` and ``gate`` happen ``fault_event_time`` after the controller
starts. Measurement and actuator faults are one CasADi wrapper around the sampled controller
of :mod:`adaug.sim.augmented` (:func:`fault_controller`): every fault's data (noise sequence,
quanta, dropout flag, delay fraction, limits) enters as extra columns of the controller's
command input ``w``, so one compiled loop per case and mode serves every fault and every
combination of them; the pseudo-random sequences are drawn in NumPy from
``numpy.random.default_rng((seed, k))``, one stream per fault, so a seed gives bit-identical
runs.

:func:`fault_table` runs the fault-free loop and each fault on a scenario (short horizons,
``fault_*_horizon``) and checks three criteria per fault: no divergence (the scenario's
bounds); peak ``|y - y_l|`` at most ``fault_error_factor`` x the fault-free peak plus
``fault_error_quanta`` encoder quanta; peak ``||M|| + ||N||_F`` at most
``fault_weight_factor`` x max(fault-free peak, initial norm) (sigma-modification keeps the
weights in a bounded set).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass

import numpy as np

from adaug.errors import ParameterError, UnknownNameError
from adaug.io import to_jsonable
from adaug.paper.cases import case_substeps, get_case
from adaug.paper.designs import design_for_case
from adaug.paper.experiments import get_scenario, scenario_bounds
from adaug.paper.parameters import CHOICES
from adaug.sim import metrics as mt
from adaug.sim.augmented import check_mode
from adaug.sim.loop import sample_count
from adaug.sim.result import SimResult
from adaug.sim.sensors import (
    FaultInputLayout,
    design_gains,
    fault_inputs,
    fault_loop,
    fault_state,
    parameter_vector,
)

_SIM = CHOICES["simulation"]


def _c(name: str) -> float:
    return float(_SIM[name].value)


@dataclass(frozen=True)
class FaultKind:
    """A kind of fault: its default (a ``CHOICES["simulation"]`` key), unit and meaning."""

    name: str
    default: str | None
    unit: str
    description: str
    check: str  # "positive", "nonneg", "fraction", "one"


FAULT_KINDS: dict[str, FaultKind] = {k.name: k for k in (
    FaultKind("noise", "fault_noise_quanta", "quanta", "white sensor noise (std in encoder "
              "quanta)", "positive"),
    FaultKind("quantisation", "fault_quantisation", "x resolution", "encoder quantisation",
              "positive"),
    FaultKind("saturation", None, "V", "actuator voltage limit", "positive"),
    FaultKind("rate-limit", "fault_rate_limit", "V/s", "actuator slew-rate limit", "positive"),
    FaultKind("delay", "fault_delay", "samples", "one sample of computation delay", "one"),
    FaultKind("jitter", "fault_jitter", "T", "random extra delay of the input update (max "
              "fraction of T)", "fraction"),
    FaultKind("dropout", "fault_dropout", "s", "sensor dropout, last value held", "positive"),
    FaultKind("mass-step", "fault_mass_step", "%", "step of the driven mass at the event time",
              "positive"),
    FaultKind("nn-init", "fault_nn_init", "1", "random NN initial weights (std)", "positive"),
    FaultKind("gate", "fault_gate_off", "s", "adaptive element off for a while, then on",
              "positive"),
)}
FAULT_NAMES = tuple(FAULT_KINDS)

#: the faults drawn from the seeded pseudo-random sequences (their runs depend on the seed)
SEEDED_FAULTS = ("noise", "jitter", "nn-init")

#: the largest ``nn-init`` standard deviation: a weight beyond it saturates every sigmoid and
#: overflows exp() in float64 long before it means anything
NN_INIT_MAX = 1e3

#: the stepped parameter of ``mass-step`` per plant
_MASS = {"torsional-bottom": "J3", "torsional-middle": "J3", "cart-pendulum": "M"}


@dataclass(frozen=True)
class Fault:
    """One fault injected into a paper's closed loop: a name and its value.

    The kinds, their units and defaults are in the module docstring (and
    ``CHOICES["simulation"]["fault_*"]``); :func:`parse_fault` reads ``"NAME[=VALUE]"``.

    Parameters
    ----------
    name : str
        One of :data:`FAULT_NAMES` (``"noise"``, ``"quantisation"``, ``"saturation"``,
        ``"rate-limit"``, ``"delay"``, ``"jitter"``, ``"dropout"``, ``"mass-step"``,
        ``"nn-init"``, ``"gate"``).
    value : float
        Its value in the unit of its kind (encoder quanta, x resolution, V, V/s, samples,
        fraction of T, s, %, or the std of the NN weights).

    Raises
    ------
    UnknownNameError
        An unknown name (the message lists the valid ones).
    ParameterError
        A value that is not a finite number or out of its kind's range (``delay`` must be
        1; ``jitter`` in [0, 1); the others > 0).
    """

    name: str
    value: float

    def __post_init__(self) -> None:
        kind = FAULT_KINDS.get(self.name)
        if kind is None:
            raise UnknownNameError(f"unknown fault {self.name!r}; use one of "
                                   f"{', '.join(FAULT_NAMES)}")
        v = self.value
        if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
            raise ParameterError(f"fault {self.name}: the value must be a finite number "
                                 f"({kind.unit}), found {v!r}")
        if self.name == "nn-init" and v > NN_INIT_MAX:
            raise ParameterError(f"fault nn-init: the value must be <= {NN_INIT_MAX:g} (the "
                                 f"std of the initial weights), found {v:g}")
        bad = {"positive": not v > 0, "nonneg": not v >= 0, "fraction": not 0 <= v < 1,
               "one": v != 1}[kind.check]
        if bad:
            need = {"positive": "> 0", "nonneg": ">= 0", "fraction": "in [0, 1)",
                    "one": "1 (one sample; the wrapper holds a single previous input)"}
            raise ParameterError(f"fault {self.name}: the value must be {need[kind.check]} "
                                 f"{kind.unit}, found {v:g}")

    @property
    def label(self) -> str:
        """``"NAME=VALUE"`` (the value with ``:g``), as ``--fault`` takes it and files name it.

        Returns
        -------
        str
            E.g. ``"saturation=5"``.
        """
        return f"{self.name}={self.value:g}"


def default_value(name: str, case: str) -> float:
    """The default value of fault ``name`` for ``case`` (from ``CHOICES["simulation"]``)."""
    kind = _kind(name)
    if kind.default is None:
        return _c("cart_u_max" if case == "cart-pendulum" else "torsional_u_max")
    return _c(kind.default)


def _kind(name: str) -> FaultKind:
    if name not in FAULT_KINDS:
        raise UnknownNameError(f"unknown fault {name!r}; use one of {', '.join(FAULT_NAMES)}")
    return FAULT_KINDS[name]


def parse_fault(text: str, case: str) -> Fault:
    """``"NAME"`` (the default value) or ``"NAME=VALUE"`` as a :class:`Fault`.

    Raises
    ------
    UnknownNameError
        Unknown fault name (the message lists the valid ones).
    ParameterError
        A value that is not a number, not finite or out of its range.
    """
    if not isinstance(text, str) or not text.strip():
        raise ParameterError(f"a fault is NAME or NAME=VALUE, found {text!r}; use one of "
                             f"{', '.join(FAULT_NAMES)}")
    name, sep, raw = text.strip().partition("=")
    name = name.strip()
    _kind(name)
    if not sep:
        return Fault(name, default_value(name, case))
    try:
        value = float(raw)
    except ValueError:
        raise ParameterError(f"fault {name}: cannot read the value {raw!r} as a number; write "
                             f"{name}=<number in {FAULT_KINDS[name].unit}>, e.g. {name}="
                             f"{default_value(name, case):g}") from None
    return Fault(name, value)


def check_faults(faults: Sequence[Fault | str], case: str) -> tuple[Fault, ...]:
    """Faults (or their ``NAME[=VALUE]`` texts) checked: valid, each name at most once."""
    return _faults(faults, case)


def _faults(faults, case: str) -> tuple[Fault, ...]:
    out = tuple(f if isinstance(f, Fault) else parse_fault(f, case) for f in faults)
    names = [f.name for f in out]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise ParameterError(f"fault {', '.join(dup)} given more than once; give each fault "
                             "once")
    return out


def encoder_quanta(case: str) -> np.ndarray:
    """The encoder quantum of each measured output of a built-in case.

    The stated resolutions (``CHOICES["simulation"]``): cart 0.05 mm, pendulum 0.09 deg,
    disks 2 pi / 16000 rad.

    Parameters
    ----------
    case : str
        The built-in case (:data:`adaug.paper.CASE_NAMES`).

    Returns
    -------
    numpy.ndarray, shape (p,)
        One quantum per measured output, in its unit (m or rad).

    Raises
    ------
    UnknownNameError
        An unknown case.
    """
    outs = get_case(case).truth.output_names
    q = {"x": _c("cart_encoder"), "theta": _c("pendulum_encoder")}
    return np.array([q.get(o, _c("torsional_encoder")) for o in outs])


@functools.cache
def case_fault_simulator(case: str, variant: str | None, mode: str):
    """``(sc, Simulator)`` of a built-in case behind the sensor and actuator wrapper (built
    and compiled once per case, variant and mode)."""
    return fault_loop(design_for_case(case, variant), get_case(case).truth, mode,
                      substeps=case_substeps(case))


def _window(t: np.ndarray, start: float, length: float) -> np.ndarray:
    return (t >= start - 1e-12) & (t < start + length - 1e-12)


def _check_seed(seed: int | None) -> int:
    seed = int(_c("fault_seed")) if seed is None else seed
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise ParameterError(f"seed must be an integer >= 0, found {seed!r}")
    return seed


def _horizon(scn, t_final: float | None) -> float:
    t_end = scn.t_final if t_final is None else float(t_final)
    if not (math.isfinite(t_end) and t_end > scn.t0):
        raise ParameterError(f"t_final must be finite and after the scenario's start "
                             f"t0 = {scn.t0:g} s, found {t_final!r}")
    return t_end


def _inject(sc, case: str, scn, t: np.ndarray, fs: Sequence[Fault], seed: int,
            base: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The command input ``W`` (N, width) of the fault wrapper and the controller's
    initial state, with every measurement, actuator, gate and NN fault of ``fs`` in them
    (the columns of :class:`adaug.sim.sensors.FaultInputLayout`); one random stream per
    fault. ``base``: the fault-free ``W`` of ``t`` (computed when not given; copied)."""
    N, p = len(t), sc.design.reference.p
    lay = FaultInputLayout(p)
    W = (fault_inputs(scn.command(t), scn.gate(t), p, gains=design_gains(sc)) if base is None
         else base.copy())
    c0 = sc.initial_state()
    quanta = encoder_quanta(case)
    t_event = scn.t0 + _c("fault_event_time")
    for f in fs:
        rng = np.random.default_rng((seed, FAULT_NAMES.index(f.name)))
        if f.name == "noise":
            W[:, lay.noise] = rng.standard_normal((N, p)) * (f.value * quanta)
        elif f.name == "quantisation":
            W[:, lay.quantum] = f.value * quanta
        elif f.name == "dropout":
            W[_window(t, t_event, f.value), lay.drop] = 1.0
        elif f.name == "delay":
            W[:, lay.a] = 1.0
        elif f.name == "jitter":
            W[:, lay.a] = rng.uniform(0.0, f.value, N)
        elif f.name == "saturation":
            W[:, lay.u_max] = f.value
        elif f.name == "rate-limit":
            W[:, lay.rate] = f.value
        elif f.name == "gate":
            W[_window(t, t_event, f.value), lay.g] = 0.0
        elif f.name == "nn-init":
            sl = sc.slices()
            c0[sl["M"]] = rng.normal(0.0, f.value, c0[sl["M"]].size)
            c0[sl["N"]] = rng.normal(0.0, f.value, c0[sl["N"]].size)
    return W, c0


def _segments(truth, case: str, scn, t: np.ndarray, fs: Sequence[Fault],
              parameters: Mapping[str, float] | None) -> list[tuple[int, int, np.ndarray]]:
    """``(k0, k1, p)``: the sample ranges with constant plant parameters ``p`` (two when a
    ``mass-step`` happens inside the horizon, at ``fault_event_time`` after the start)."""
    N = len(t)
    p0 = parameter_vector(truth, parameters)
    p1, k_step = p0, N
    for f in fs:
        if f.name == "mass-step":
            i = [str(s) for s in truth.parameters.symbols].index(_MASS[case])
            p1 = p0.copy()
            p1[i] *= 1.0 + f.value / 100.0
            t_event = scn.t0 + _c("fault_event_time")
            k_step = int(np.count_nonzero(t < t_event - 1e-12))
    return [(0, k_step, p0), (k_step, N, p1)] if 0 < k_step < N else [(0, N, p0)]


def _run_segments(sim, scn, t: np.ndarray, W: np.ndarray, x0: np.ndarray, c0: np.ndarray,
                  segments: Sequence[tuple[int, int, np.ndarray]], bounds: dict) -> SimResult:
    """Simulate the segments one after the other, each from the final plant and controller
    state of the one before (stopping at a divergence), as one run."""
    dist = np.asarray(scn.disturbance(t), dtype=float)[:, None]
    run = functools.partial(sim.run, bounds=bounds, on_divergence="record")
    parts, x, c = [], x0, c0
    for k0, k1, pk in segments:
        r = run(x, c0=c, t0=float(t[k0]), n_samples=k1 - k0, y_c=W[k0:k1], d=dist[k0:k1], p=pk)
        parts.append(r)
        if r.diverged:
            break
        x, c = np.asarray(r.metadata["x_final"]), np.asarray(r.metadata["c_final"])
    last = parts[-1]
    if len(parts) == 1:
        return last
    signals = {k: np.concatenate([np.asarray(r[k]) for r in parts]) for k in last.signals}
    return SimResult(np.concatenate([r.t for r in parts]), signals, dict(last.metadata))


def simulate_faults(case: str, scenario, faults: Sequence[Fault | str] = (), *,
                    t_final: float | None = None, seed: int | None = None,
                    mode: str = "adaptive", variant: str | None = None,
                    parameters: Mapping[str, float] | None = None,
                    design=None) -> SimResult:
    """Simulate one run of a scenario on the truth model with ``faults`` injected.

    The loop is the sampled controller behind the sensor and actuator wrapper
    (:func:`adaug.sim.sensors.fault_loop`, compiled once per case, variant and mode); every
    fault's data enters as columns of its command input (module docstring). A ``mass-step``
    splits the run at the event into two segments with the nominal and the stepped plant
    parameters. A run that leaves the scenario's bounds is recorded as divergent.

    Parameters
    ----------
    case : str
        The built-in case (:data:`adaug.paper.CASE_NAMES`).
    scenario : str or Scenario
        A scenario name (:func:`adaug.paper.get_scenario`) or the scenario itself.
    faults : sequence of Fault or str, default ()
        Faults or their ``"NAME[=VALUE]"`` texts, each name at most once; none: the
        fault-free loop (through the same wrapper).
    t_final : float, optional
        Last sample time, s (absolute; default the scenario's).
    seed : int, optional
        Seed of the pseudo-random sequences (default ``CHOICES["simulation"]["fault_seed"]``).
    mode : {"adaptive", "nn-frozen", "linear", "open"}, default "adaptive"
        Controller mode of the run.
    variant : str, optional
        Design variant of the run (:func:`adaug.paper.design_for_case`); default the default
        design.
    parameters : mapping of str to float, optional
        Truth-model parameter values (by name, as in ``adaug derive CASE``) that replace the
        nominal ones; the design stays nominal (a Monte-Carlo run).
    design : AugmentedDesign, optional
        Another design for the case's plant (default ``design_for_case(case, variant)``):
        the paper's experiment run with a redesigned controller.

    Returns
    -------
    SimResult
        The signals of :func:`adaug.sim.simulate_design` plus ``u_cmd`` (the controller's
        input before the actuator faults) and ``y_meas`` (what the controller read); ``u`` is
        the applied input and ``y`` the true outputs; ``metadata["faults"]`` (their labels),
        ``metadata["seed"]`` and ``metadata["initial_weight_norm"]`` (``||M|| + ||N||_F`` at
        the start).

    Raises
    ------
    UnknownNameError
        An unknown case, scenario, mode or fault.
    ParameterError
        A fault value out of its range, a fault given twice, a seed that is not an integer
        >= 0, or a ``t_final`` that is not finite and after the scenario's start.
    """
    return simulate_faults_group(case, scenario, faults, [(seed, parameters)],
                                 t_final=t_final, mode=mode, variant=variant, design=design,
                                 lanes=1)[0]


def _inputs(sc, truth, case: str, scn, n: int, fs: Sequence[Fault]):
    """``(t, disturbance, fault-free W, shared)`` of a scenario's runs (read-only); ``shared``
    = ``(W, c0)`` of every run when no fault of ``fs`` is drawn from the run's seed, else
    None."""
    t = scn.t0 + sc.T * np.arange(n)
    dist = np.asarray(scn.disturbance(t), dtype=float)[:, None]
    base = fault_inputs(scn.command(t), scn.gate(t), sc.design.reference.p,
                        gains=design_gains(sc))
    shared = None
    if not any(f.name in SEEDED_FAULTS for f in fs):
        W, c0 = _inject(sc, case, scn, t, fs, 0, base)
        shared = (W, fault_state(sc, truth, np.asarray(scn.x0, dtype=float), c0))
    for a in (t, dist, base, *(shared or ())):
        a.setflags(write=False)
    return t, dist, base, shared


@functools.lru_cache(maxsize=8)
def _case_inputs(case: str, variant, mode: str, scn, n: int, fs: tuple[Fault, ...]):
    """:func:`_inputs` of a built-in case's loop (:func:`case_fault_simulator`), computed
    once for all the groups of a campaign."""
    sc, _ = case_fault_simulator(case, variant, mode)
    return _inputs(sc, get_case(case).truth, case, scn, n, fs)


def simulate_faults_group(case: str, scenario, faults: Sequence[Fault | str] = (),
                          runs: Sequence[tuple[int | None, Mapping[str, float] | None]] = (),
                          *, t_final: float | None = None, mode: str = "adaptive",
                          variant: str | None = None, design=None,
                          lanes: int | str | None = None,
                          signals: Sequence[str] | None = None,
                          records: Sequence[np.ndarray] | None = None,
                          gains: Sequence | None = None) -> list[SimResult]:
    """Several runs of :func:`simulate_faults`, each with its own seed and parameters, in SIMD
    lanes (:meth:`adaug.sim.Simulator.run_group`).

    Parameters
    ----------
    case, scenario, faults, t_final, mode, variant, design
        As in :func:`simulate_faults`, the same for every run.
    runs : sequence of (seed, parameters)
        Each run's ``seed`` and ``parameters`` (see :func:`simulate_faults`; None: the
        default).
    lanes : int or str, optional
        The lane width (:func:`adaug.sim.lanes.lane_width`; default ``$ADAUG_LANES``, else
        the widest the machine runs). 1, or a run with a ``mass-step`` (two segments): one
        run after the other on the scalar path, each exactly as :func:`simulate_faults`.
    signals : sequence of str, optional
        The signals the results keep in lanes (default all;
        :meth:`adaug.sim.Simulator.run_group`).
    records : sequence of numpy.ndarray, optional
        Memory for the runs' records in lanes (:meth:`adaug.sim.Simulator.run_group`).
    gains : sequence, optional
        Per run, its ``(Gamma_M, Gamma_N, k)`` of (22) (inputs of the compiled loop, so runs
        with other gains share it), or None for the design's own; default the design's for
        every run.

    Returns
    -------
    list of SimResult
        What :func:`simulate_faults` returns for each run, except for last-ulp differences
        of the vector libm where the runs go through lanes (:mod:`adaug.sim.lanes`).
    """
    scn = get_scenario(case, scenario) if isinstance(scenario, str) else scenario
    check_mode(mode)
    fs = _faults(faults, case)
    t_end = _horizon(scn, t_final)
    bounds = scenario_bounds(scn, mode, variant, design, t_final=t_end)
    if design is None:
        sc, sim = case_fault_simulator(case, variant, mode)
    else:
        sc, sim = fault_loop(design, get_case(case).truth, mode, substeps=case_substeps(case))
    truth = get_case(case).truth
    n = sample_count(None, t_end, scn.t0, sc.T)
    x0 = np.asarray(scn.x0, dtype=float)
    if design is None:  # the built-in loop: its inputs are the same from group to group
        t, dist, base, shared = _case_inputs(case, variant, mode, scn, n, fs)
    else:
        t, dist, base, shared = _inputs(sc, truth, case, scn, n, fs)
    prepared, sl = [], sc.slices()
    if gains is not None and len(gains) != len(runs):
        raise ParameterError(f"gains: one entry per run ({len(runs)}), got {len(gains)}")
    for i, (seed, parameters) in enumerate(runs):
        seed = _check_seed(seed)
        if shared:
            W, c0 = shared
        else:
            W, c0 = _inject(sc, case, scn, t, fs, seed, base)
            c0 = fault_state(sc, truth, x0, c0)
        if gains is not None and gains[i] is not None:
            g = np.asarray(gains[i], dtype=float)
            if g.shape != (3,) or not np.all(np.isfinite(g)) or np.any(g[:2] <= 0) or g[2] < 0:
                raise ParameterError(f"gains[{i}]: (Gamma_M, Gamma_N, k), finite, Gamma_M and "
                                     f"Gamma_N > 0, k >= 0; got {gains[i]!r}")
            W = W.copy()
            W[:, FaultInputLayout(sc.design.reference.p).gains] = g
        meta = dict(case=case, scenario=scenario, mode=mode, variant=variant, seed=seed,
                    faults=[f.label for f in fs],
                    initial_weight_norm=float(np.linalg.norm(c0[sl["M"]])
                                              + np.linalg.norm(c0[sl["N"]])))
        prepared.append((W, c0, _segments(truth, case, scn, t, fs, parameters), meta))
    if all(len(segs) == 1 for _, _, segs, _ in prepared):
        return sim.run_group([dict(x0=x0, c0=c0, t0=float(t[0]), n_samples=len(t), y_c=W,
                                   d=dist, p=segs[0][2], bounds=bounds,
                                   on_divergence="record")
                              for W, c0, segs, _ in prepared], signals=signals,
                             records=records, lanes=lanes,
                             metadata=[meta for *_, meta in prepared])
    out = []
    for W, c0, segs, meta in prepared:
        res = _run_segments(sim, scn, t, W, x0, c0, segs, bounds)
        out.append(SimResult(res.t, dict(res.signals), dict(res.metadata, **meta)))
    return out


# ------------------------------------------------------------------------ the table
def _peaks(res: SimResult) -> tuple[float, float]:
    if res.diverged:
        return math.inf, math.inf
    e = mt.first_column(res, "y") - mt.first_column(res, "y_l")
    w = np.asarray(res["norm_M"]) + np.asarray(res["norm_N"])
    return float(np.max(np.abs(e))), float(np.max(w))


def default_horizon(case: str, scenario: str) -> float:
    """The last sample time of a fault run: ``fault_*_horizon`` after the start, s."""
    scn = get_scenario(case, scenario)
    h = _c("fault_cart_horizon" if case == "cart-pendulum" else "fault_torsional_horizon")
    return min(scn.t_final, scn.t0 + h)


@dataclass(frozen=True)
class FaultRow:
    """One row of :func:`fault_table`: a fault, its pass criterion and what was measured.

    Attributes
    ----------
    fault : str
        The fault's name (``"none"``: the fault-free run).
    value : float
        Its value (unit ``unit``; nan for the fault-free run).
    unit, criterion, measured : str
    passed : bool
    peak_error, error_bound : float
        Peak ``|y - y_l|`` and its bound (unit of the regulated output).
    peak_weights, weight_bound : float
        Peak ``||M|| + ||N||_F`` and its bound.
    diverged : bool
    divergence_time : float
        s (nan when it did not diverge).
    """

    fault: str
    value: float
    unit: str
    criterion: str
    measured: str
    passed: bool
    peak_error: float
    error_bound: float
    peak_weights: float
    weight_bound: float
    diverged: bool
    divergence_time: float

    def to_json(self) -> dict:
        return to_jsonable(asdict(self))


def fault_table(case: str, scenario: str, faults: Sequence[Fault | str] | None = None, *,
                t_final: float | None = None, seed: int | None = None) -> list[FaultRow]:
    """Each fault (default: every kind at its default value) against the fault-free loop.

    Every run is :func:`simulate_faults` of the adaptive loop with one fault; the criteria
    (no divergence, bounded peak error and weights) are those of the module docstring.

    Parameters
    ----------
    case : str
        The built-in case (:data:`adaug.paper.CASE_NAMES`).
    scenario : str
        One of its scenarios (:func:`adaug.paper.scenario_names`).
    faults : sequence of Fault or str, optional
        The faults, one run each (``"NAME[=VALUE]"`` texts allowed); default every kind of
        :data:`FAULT_NAMES` at its default value for the case.
    t_final : float, optional
        Last sample time, s (absolute); default :func:`default_horizon` (short horizons,
        ``fault_*_horizon``).
    seed : int, optional
        Seed of the pseudo-random sequences (default ``CHOICES["simulation"]["fault_seed"]``).

    Returns
    -------
    list of FaultRow
        The first row is the fault-free run, then one row per fault.

    Raises
    ------
    UnknownNameError
        An unknown case, scenario or fault.
    ParameterError
        A fault value out of its range, a fault given twice, a bad seed or horizon.
    """
    fs = (tuple(Fault(n, default_value(n, case)) for n in FAULT_NAMES) if faults is None
          else _faults(faults, case))
    t_end = default_horizon(case, scenario) if t_final is None else t_final
    nominal = simulate_faults(case, scenario, (), t_final=t_end, seed=seed)
    e0, w0 = _peaks(nominal)
    q0 = float(encoder_quanta(case)[0])
    unit = "m" if case == "cart-pendulum" else "rad"
    rows = [_row("none", math.nan, "", nominal, math.inf, math.inf, unit)]
    e_bound = _c("fault_error_factor") * e0 + _c("fault_error_quanta") * q0
    for f in fs:
        res = simulate_faults(case, scenario, (f,), t_final=t_end, seed=seed)
        w_bound = _c("fault_weight_factor") * max(w0, res.metadata["initial_weight_norm"])
        rows.append(_row(f.name, f.value, FAULT_KINDS[f.name].unit, res, e_bound, w_bound,
                         unit))
    return rows


def _row(name, value, unit, res, e_bound, w_bound, e_unit) -> FaultRow:
    pe, pw = _peaks(res)
    div = res.diverged
    t_div = float(res.metadata["divergence_time"]) if div else math.nan
    crit = ("no divergence" if name == "none" else
            f"no divergence; peak |y - y_l| <= {e_bound:.3g} {e_unit}; "
            f"peak ||M|| + ||N||_F <= {w_bound:.3g}")
    meas = (f"diverged at t = {t_div:.3f} s ({res.metadata['divergence_signal']})" if div
            else f"peak |y - y_l| = {pe:.3g} {e_unit}; peak ||M|| + ||N||_F = {pw:.3g}")
    acts = _active_samples(name, res)
    if acts is not None:
        meas += f"; fault acts in {acts} of {len(res)} samples"
    passed = (not div) and pe <= e_bound and pw <= w_bound
    return FaultRow(name, float(value), unit, crit, meas, bool(passed), pe, e_bound, pw,
                    w_bound, bool(div), t_div)


def _active_samples(name: str, res: SimResult) -> int | None:
    """Samples in which an actuator or sensor fault changed what passed through it."""
    if name in ("saturation", "rate-limit", "delay", "jitter"):
        a, b = np.asarray(res["u"]), np.asarray(res["u_cmd"])
    elif name in ("noise", "quantisation", "dropout"):
        a, b = np.asarray(res["y_meas"]), np.asarray(res["y"])
    else:
        return None
    d = np.abs(a - b).reshape(len(res), -1).max(axis=1)
    return int(np.count_nonzero(d > 1e-12))


def fault_table_markdown(case: str, scenario: str, rows: Sequence[FaultRow]) -> list[str]:
    """The rows of :func:`fault_table` as a Markdown table (with a heading line)."""
    n = sum(r.passed for r in rows[1:])
    md = [f"#### {case} / {scenario}: {n} of {len(rows) - 1} faults pass", "",
          "| fault | value | criterion | measured | result |", "|---|---|---|---|---|"]
    for r in rows:
        v = "" if not math.isfinite(r.value) else f"{r.value:g} {r.unit}"
        cells = [r.fault, v, r.criterion, r.measured, "pass" if r.passed else "**fail**"]
        md.append("| " + " | ".join(c.replace("|", "\\|") for c in cells) + " |")
    return md + [""]

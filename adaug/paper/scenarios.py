"""The paper's experiments run on the truth models: metrics, the claims as numbers, the report.

:func:`run_scenario` simulates every run of a :class:`~adaug.paper.experiments.Scenario` on the
case's truth model (sampled-data loop, controller at ``T``, the encoders of
``CHOICES["simulation"]``, any faults of :mod:`adaug.paper.faults`), computes the metrics
(:mod:`adaug.sim.metrics`) and checks the paper's claims (:class:`ExperimentClaim`). A
divergent run is a result (``on_divergence="record"``), not an error. The truth models are
those of :func:`~adaug.paper.get_case`, one per plant, never changed per scenario.
"""

from __future__ import annotations

import dataclasses
import functools
import json
import math
import operator
import sys
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import NamedTuple

import numpy as np

from adaug.errors import AdaugError, ParameterError
from adaug.io import to_jsonable, write_atomic
from adaug.paper.cases import case_substeps, get_case
from adaug.paper.designs import LINEAR_PHYSICS, VARIANTS, design_for_case
from adaug.paper.experiments import (
    SCENARIO_NAMES,
    Run,
    Scenario,
    all_scenarios,
    disturbance_35,
    get_scenario,
    scenario_bounds,
    scenario_names,
    square_wave,
)
from adaug.paper.faults import Fault, check_faults, simulate_faults
from adaug.paper.parameters import CHOICES, STATED
from adaug.sim import metrics as mt
from adaug.sim.design_loop import design_simulator
from adaug.sim.result import SimResult
from adaug.synthesis.adaptive_loop import adaptation_edge, adaptive_loop_system

__all__ = ["CLAIMS", "SCENARIO_NAMES", "ClaimSpec", "ExperimentClaim", "Measured", "Run",
           "Scenario", "ScenarioResult", "all_scenarios", "check_claims", "disturbance_35",
           "get_scenario", "linear_truth_abscissa", "run_metrics", "run_scenario",
           "run_summary_metric", "scenario_names", "scenario_text", "simulate_run",
           "simulation_report", "square_wave"]

_SIM = CHOICES["simulation"]
_EXP = STATED["experiments"]


def _c(name: str) -> float:
    return _SIM[name].value


def _e(name: str) -> float:
    return _EXP[name].value


@dataclass(frozen=True)
class ExperimentClaim:
    """One claim of the paper's experiments checked against a simulation.

    Made by :func:`~adaug.paper.scenarios.check_claims` from the table
    :data:`~adaug.paper.scenarios.CLAIMS` (the audit of the paper's
    printed numbers has :class:`adaug.paper.audit.AuditClaim` instead).

    Parameters
    ----------
    claim : str
        What the paper says, as a checkable statement, prefixed by where it says it
        (``"Fig. 4: ..."``).
    measured : float
        The measured number (units in ``claim``); ``nan`` when it cannot be measured.
    required : str
        The condition on ``measured`` that reproduces the claim (e.g. ``">= 5"``).
    passed : bool
        Whether the condition holds (never with a non-finite ``measured``).
    reason : str, default ""
        Why the claim does not reproduce (empty when it does).
    kind : {"paper", "ablation"}, default "paper"
        A claim the paper makes, or the ablation that shows what the NN itself adds (the same
        run with the NN frozen at its initial weights).
    diverges : tuple of str, default ()
        The runs whose divergence the claim states (the cart's loop after the NN is switched
        off): when it passes, their divergence is a result, not a failure (``adaug run``
        exits 0).
    """

    claim: str
    measured: float
    required: str
    passed: bool
    reason: str = ""
    kind: str = "paper"
    diverges: tuple[str, ...] = ()

    def to_json(self) -> dict:
        """The claim as a JSON-serialisable dict (``adaug run --json``).

        Returns
        -------
        dict
            The seven fields by name; a non-finite ``measured`` becomes None.
        """
        return {"claim": self.claim, "measured": to_jsonable(self.measured),
                "required": self.required, "passed": bool(self.passed), "reason": self.reason,
                "kind": self.kind, "diverges": list(self.diverges)}


def linear_truth_abscissa(case: str, design) -> float:
    """Largest real part (1/s) of the linear controller on the case's frictionless truth.

    The continuous loop of :attr:`ModelingCase.physics_linear` (the truth without friction and
    mechanism, linearised at the origin) with the design's controller (7).
    """
    sys_ = get_case(case).physics_linear
    A, B, C = sys_.A, sys_.B[:, :1], sys_.C
    ctl = design.controller
    dc = ctl.d_c.reshape(1, -1)
    Acl = np.block([[A - B @ dc @ C, B @ ctl.c_c.reshape(1, -1)], [-ctl.b_c @ C, ctl.A_c]])
    return float(np.max(np.linalg.eigvals(Acl).real))


# ------------------------------------------------------------------------ running
@functools.cache
def _simulator(case: str, variant: str | None, mode: str):
    return design_simulator(design_for_case(case, variant), get_case(case).truth, mode,
                            substeps=case_substeps(case))


def simulate_run(scn: Scenario, run: Run, *, t_final: float | None = None,
                 encoders: bool = True, faults: Sequence[Fault | str] = (),
                 seed: int | None = None) -> SimResult:
    """Simulate one run of a scenario (up to ``t_final``, default the scenario's horizon).

    ``encoders=True`` (the default): the controller reads the outputs quantised at the
    encoder resolutions of ``CHOICES["simulation"]`` (the truth model's sensors; the
    ``quantisation`` fault of :mod:`adaug.paper.faults` at one quantum, unless ``faults``
    give another); ``False``: exact outputs (no faults then). ``faults`` and ``seed``: as
    :func:`adaug.paper.faults.simulate_faults`.
    """
    t_end = scn.t_final if t_final is None else t_final
    fs = check_faults(faults, scn.case)
    meta_run = dict(case=scn.case, scenario=scn.name, run=run.key, mode=run.mode,
                    variant=run.variant, label=run.label)
    if encoders:
        if "quantisation" not in [f.name for f in fs]:
            fs = (*check_faults(["quantisation"], scn.case), *fs)
        res = simulate_faults(scn.case, scn, fs, t_final=t_end, mode=run.mode,
                              variant=run.variant, seed=seed)
        return SimResult(res.t, dict(res.signals), dict(res.metadata, **meta_run))
    if fs:
        raise ParameterError("simulate_run: faults need the sensor wrapper; use encoders=True "
                             "(give quantisation=0 as a fault for exact outputs)")
    sc, sim = _simulator(scn.case, run.variant, run.mode)
    res = sim.run(np.asarray(scn.x0), c0=sc.initial_state(), t0=scn.t0, t_final=t_end,
                  y_c=scn.controller_input, d=lambda t: scn.disturbance(t)[:, None],
                  bounds=scenario_bounds(scn, run.mode, run.variant, t_final=t_end),
                  on_divergence="record")
    return SimResult(res.t, dict(res.signals), dict(res.metadata, **meta_run))


@dataclass(frozen=True, eq=False)
class ScenarioResult:
    """The runs of a scenario, their metrics and the claims checked on them.

    Returned by :func:`run_scenario`.

    Parameters
    ----------
    scenario : Scenario
        The scenario simulated (with the horizon simulated; named ``<name>+<fault>...`` when
        faults were injected).
    results : mapping of str to SimResult
        The simulated runs by run key (:attr:`Run.key`).
    metrics : mapping of str to dict
        The metrics of each run (:func:`run_metrics`), by run key.
    claims : tuple of ExperimentClaim, default ()
        The claims checked on the runs (:func:`~adaug.paper.scenarios.check_claims`).
    """

    scenario: Scenario
    results: Mapping[str, SimResult]
    metrics: Mapping[str, dict]
    claims: tuple[ExperimentClaim, ...] = field(default=())

    def to_json(self) -> dict:
        """The result without the signals, JSON-serialisable (``adaug run --json``).

        Returns
        -------
        dict
            ``{"case", "scenario", "metrics", "claims"}``: the metrics by run key (non-finite
            values as None) and the claims' :meth:`ExperimentClaim.to_json`.
        """
        return {"case": self.scenario.case, "scenario": self.scenario.name,
                "metrics": to_jsonable({k: dict(v) for k, v in self.metrics.items()}),
                "claims": [c.to_json() for c in self.claims]}

    def plot(self):
        """The figure of the runs, styled like the paper's (:func:`scenario_figure`).

        Returns
        -------
        matplotlib.figure.Figure
            One axis per measured output (the cart: ``x`` and ``theta``), angles in degrees.
        """
        from adaug.paper.plots import scenario_figure  # matplotlib is imported only to draw

        return scenario_figure(self)

    def save(self, out: str | Path, *, figure: bool = True, tag: str = "") -> dict[str, Path]:
        """Write the runs, their metrics and the figure into the directory ``out``.

        Parameters
        ----------
        out : str or Path
            The output directory (created when missing).
        figure : bool, default True
            Also draw the figure (:func:`plot_scenario`) as ``<case>-<stem>.png``.
        tag : str, default ""
            Added to the scenario's name in every file name (``adaug run`` tags runs with
            seeded faults ``-seed<N>``, so that two seeds in one folder keep both).

        Returns
        -------
        dict of str to Path
            The files written: ``<scenario>-<run>.npz`` per run key,
            ``"metrics"``: ``<stem>-metrics.json`` (:meth:`to_json`) and, with ``figure``,
            ``"figure"`` (PNG) and ``"figure_svg"`` (the same figure as SVG); ``<stem>`` is
            ``<scenario>-<run>-<run>...``.

        Raises
        ------
        AdaugError
            When ``out`` cannot be written.
        """
        out = Path(out)
        try:
            files = {k: r.save(out, f"{self.scenario.name}{tag}-{k}")
                     for k, r in self.results.items()}
        except OSError as exc:
            raise AdaugError(f"cannot write {out}: {exc.strerror or exc}; choose a writable "
                             "output directory") from exc
        stem = f"{self.scenario.name}{tag}-{'-'.join(self.results)}"
        mpath = out / f"{stem}-metrics.json"
        write_atomic(mpath, json.dumps(self.to_json(), indent=2))
        files["metrics"] = mpath
        if figure:
            from adaug.paper.plots import plot_scenario  # matplotlib only when drawing

            files["figure"] = plot_scenario(self, out / f"{self.scenario.case}-{stem}.png")
            files["figure_svg"] = files["figure"].with_suffix(".svg")  # written beside it
        return files


def _window(scn: Scenario, t: np.ndarray):
    if scn.square_period is not None:
        settled, ends = mt.level_windows(t, scn.t0, scn.square_period,
                                         _c("level_settled_fraction"), _c("level_end_window"))
        return settled & (t >= scn.settle), ends
    end = scn.gate_off if scn.gate_off is not None else math.inf
    return (t >= scn.settle) & (t < end), []


#: the signals :func:`run_metrics` reads (those a loop records): a campaign keeps only these
METRIC_SIGNALS = ("y", "y_l", "u", "u_ad", "u_nn", "u_dc")


def _scenario_windows(scn: Scenario, n: int = 0):
    """The windows of :func:`run_metrics` over the scenario's full horizon, or over ``n``
    samples when that is longer (the same for every run of a campaign: computed once;
    read-only)."""
    return _windows_of(scn, max(n, int(round((scn.t_final - scn.t0) / _c("T"))) + 1))


@functools.lru_cache(maxsize=64)
def _windows_of(scn: Scenario, n: int):
    t = scn.t0 + _c("T") * np.arange(n)
    window, ends = _window(scn, t)
    window.setflags(write=False)
    # an end window is an interval of samples: its slice selects the same samples, in order
    slices = []
    for m in ends:
        idx = np.flatnonzero(m)
        interval = idx.size and idx[-1] - idx[0] + 1 == idx.size
        slices.append(slice(int(idx[0]), int(idx[-1]) + 1) if interval else m)
    return window, tuple(slices)


def run_metrics(scn: Scenario, res: SimResult) -> dict:
    """The metrics of one run of a scenario, over the windows "after the transient".

    The windows are those of the scenario's full horizon (a shorter or divergent run has
    fewer samples in them; a run longer than the scenario extends them to its end): the last
    half of every level of a square wave
    (``CHOICES["simulation"]["level_settled_fraction"]``) from ``scn.settle``, else from
    ``scn.settle`` to the NN's switch-off ``scn.gate_off`` (or to the end).

    Parameters
    ----------
    scn : Scenario
        The scenario of the run (its windows).
    res : SimResult
        The run (:func:`simulate_run`).

    Returns
    -------
    dict
        :func:`adaug.sim.metrics.common_metrics` (``rms_y``, ``rms_u``, ``divergence_time``
        s, ...) and :func:`~adaug.sim.metrics.tracking_metrics` (``rms_error``,
        ``steady_state_error`` in the output's unit, rad or m, ...); for the cart
        :func:`~adaug.sim.metrics.cart_metrics` (``peak_x`` m, ``peak_theta`` rad, ...); for
        a square wave ``dominant_error_frequency`` (rad/s); ``window_complete`` (the run
        reached the window's end) and ``diverged``.
    """
    window, ends = _scenario_windows(scn, len(res))
    e = mt.tracking_error(res)
    m = mt.common_metrics(res, window)
    m.update(mt.tracking_metrics(res, window, ends, e))  # the schema of every campaign table
    if scn.case == "cart-pendulum":
        m.update(mt.cart_metrics(res, window))
    if scn.square_period is not None:
        m["dominant_error_frequency"] = mt.dominant_frequency(res, window, e)
    m["window_complete"] = mt.window_complete(res, window)
    m["diverged"] = res.diverged
    return m


def run_scenario(scn: Scenario, mode: str | None = None, *, faults: Sequence[Fault | str] = (),
                 seed: int | None = None, t_final: float | None = None) -> ScenarioResult:
    """Simulate the runs of a scenario on the case's truth model and check the paper's claims.

    Every run is the sampled-data loop of :func:`simulate_run`: the truth model of
    :func:`~adaug.paper.get_case` (friction, flexible modes, mechanism), the controller at
    ``T``, the outputs read through the encoders of ``CHOICES["simulation"]``. A run that
    leaves the scenario's bounds is recorded as divergent, not raised. The claims are those
    of :data:`CLAIMS` that the simulated runs allow to check (:func:`check_claims`).

    Parameters
    ----------
    scn : Scenario
        The experiment (:func:`~adaug.paper.get_scenario`).
    mode : str, optional
        Simulate only the runs of this controller mode (``"adaptive"``, ``"nn-frozen"``,
        ``"linear"``, ``"open"``); default every run of the scenario.
    faults : sequence of Fault or str, default ()
        Faults of :mod:`adaug.paper.faults` (or their ``"NAME[=VALUE]"`` texts) injected into
        every run, on top of the encoders; the result's scenario is then named
        ``<name>+<fault>...`` so that its files do not overwrite the fault-free ones.
    seed : int, optional
        Seed of the faults' pseudo-random sequences (default
        ``CHOICES["simulation"]["fault_seed"]``).
    t_final : float, optional
        A shorter horizon, s (absolute time); default the scenario's. The claims are checked
        on what was simulated.

    Returns
    -------
    ScenarioResult
        The runs, their metrics (:func:`run_metrics`) and the claims checked.

    Raises
    ------
    UnknownNameError
        A mode the scenario does not compare, or an unknown fault.
    ParameterError
        A fault value out of its range, a fault given twice, or a bad ``seed`` or
        ``t_final``.

    Examples
    --------
    The first level of the bottom disk's square wave (Fig. 4), 10 s of the 40 s horizon:

    >>> from adaug.paper import get_scenario, run_scenario
    >>> sr = run_scenario(get_scenario("torsional-bottom", "tracking"), t_final=10.0)
    >>> list(sr.results)  # the runs compared
    ['adaptive', 'nn-frozen', 'nn-linearised', 'linear', 'linear-integral', 'adaptive-no-u_dc']
    >>> len(sr.results["linear"].t)  # 10 s at T = 1 ms, both ends included
    10001
    >>> for c in sr.claims:  # what the paper says of Fig. 4, and the NN ablation
    ...     print(c.required, c.passed, "-", c.claim)
    >= 5 True - Fig. 4: RMS(y - y_l) after the transient (last half of each level), ...
    <= 0.1 True - Fig. 4: steady-state error (worst level end) removed: adaptive / ...
    <= 0.67 True - ablation (Fig. 4): settled RMS(y - y_l), adaptive / NN frozen (u_dc kept)
    """
    runs = scn.runs_for(mode)
    fs = check_faults(faults, scn.case)
    if t_final is not None:
        scn = dataclasses.replace(scn, t_final=float(t_final))
    results = {r.key: simulate_run(scn, r, faults=fs, seed=seed) for r in runs}
    mets = {k: run_metrics(scn, r) for k, r in results.items()}
    claims = tuple(check_claims(scn, mets))
    if fs:
        tag = "+".join(f.label for f in fs)
        scn = dataclasses.replace(scn, name=f"{scn.name}+{tag}",
                                  description=f"{scn.description}; faults: {tag}")
    return ScenarioResult(scn, results, mets, claims)


# ------------------------------------------------------------------------ claims
#: the largest settled RMS error of the adaptive run, as a fraction of the NN-frozen run's,
#: for "the NN itself helps" (the issue's "clear margin")
NN_FROZEN_RATIO = 0.67

_OPS: dict[str, Callable[[float, float], bool]] = {"<=": operator.le, "<": operator.lt,
                                                   ">=": operator.ge}


class Measured(NamedTuple):
    """What a claim's texts are written from: the scenario, the runs' metrics, the value.

    Parameters
    ----------
    scn : Scenario
        The scenario the claim is checked on.
    m : mapping of str to dict
        The metrics of its runs by run key (:func:`run_metrics`).
    value : float
        The measured value, in the units the claim shows (``nan``: not measured).
    bound : float
        The threshold, in the same units (``nan`` for a claim without one).
    """

    scn: Scenario
    m: Mapping[str, dict]
    value: float
    bound: float


@dataclass(frozen=True)
class ClaimSpec:
    """One claim of the paper's experiments, written once: :func:`check_claims` reads them.

    The measured value, the comparison and its printed threshold all come from ``measure``,
    ``op`` and ``bound``, so a threshold is written in one place only. A claim is checked on
    a scenario when the case and scenario match and the metrics of every run of ``runs`` are
    there; it passes when ``requires`` holds, the comparison holds and the measured value is
    finite.

    Parameters
    ----------
    figure : str or None
        Where the paper makes the claim (``"Fig. 4"``, ``"text before eq. (47)"``), the
        prefix of its text; None: the scenario's own figures, as ``"<kind> (<figures>)"``
        (the ablation of every torsional experiment).
    cases : tuple of str
        The cases it applies to.
    scenario : str or None
        The scenario it applies to; None: every scenario of ``cases``.
    runs : tuple of str
        Run keys whose metrics it needs; it is not checked unless all are there.
    text : str or callable
        The statement after the figure, or ``text(c)`` of a :class:`Measured` ``c`` (for a
        text that names a measured number or a time of the scenario).
    measure : callable
        ``measure(m)``: the measured value from the metrics ``m`` of the runs, in the units of
        the metrics (s, rad, m, or a ratio).
    op : {"<=", "<", ">="} or None
        How the value is compared with ``bound``; None: no comparison (``requires`` decides).
    bound : float, callable or None, default None
        The threshold in the units of the metrics, or ``bound(scn)`` of the scenario.
    unit : callable or None, default None
        Conversion of the value and the threshold to the units shown (``math.degrees``);
        None: shown as measured. The comparison is made before the conversion.
    requires : callable or None, default None
        ``requires(m)``: a further condition that must hold (the window was reached, the run
        diverged); None: none.
    note : str, default ""
        Appended to the printed threshold; with ``op=None`` the whole printed condition.
    why : tuple of callable, default ()
        ``f(c)`` of a :class:`Measured`: the explanations when the claim fails, tried in
        order, the first non-empty one is the reason; evaluated only when it fails.
    kind : {"paper", "ablation"}, default "paper"
        As :attr:`ExperimentClaim.kind`.
    diverges : tuple of str, default ()
        As :attr:`ExperimentClaim.diverges`: the runs whose divergence the claim states.
    """

    figure: str | None
    cases: tuple[str, ...]
    scenario: str | None
    runs: tuple[str, ...]
    text: str | Callable[[Measured], str]
    measure: Callable[[Mapping[str, dict]], float]
    op: str | None
    bound: float | Callable[[Scenario], float] | None = None
    unit: Callable[[float], float] | None = None
    requires: Callable[[Mapping[str, dict]], bool] | None = None
    note: str = ""
    why: tuple[Callable[[Measured], str], ...] = ()
    kind: str = "paper"
    diverges: tuple[str, ...] = ()

    def applies(self, scn: Scenario, mets: Mapping[str, dict]) -> bool:
        """Whether the claim is checked on ``scn`` with the runs of ``mets``.

        Parameters
        ----------
        scn : Scenario
            The scenario.
        mets : mapping of str to dict
            The metrics of the simulated runs by run key.

        Returns
        -------
        bool
            The case and scenario match and every run of :attr:`runs` has metrics.
        """
        return (scn.case in self.cases and self.scenario in (None, scn.name)
                and all(mets.get(k) for k in self.runs))

    def threshold(self, scn: Scenario) -> float:
        """The threshold on ``scn`` in the units of the metrics (``nan`` without one).

        Parameters
        ----------
        scn : Scenario
            The scenario (a threshold may be one of its times).

        Returns
        -------
        float
            :attr:`bound`, evaluated on ``scn`` when it is a callable.
        """
        if self.bound is None:
            return math.nan
        return self.bound(scn) if callable(self.bound) else self.bound

    def required(self, scn: Scenario) -> str:
        """The condition as :attr:`ExperimentClaim.required` prints it (``">= 5"``).

        Parameters
        ----------
        scn : Scenario
            The scenario.

        Returns
        -------
        str
            ``"<op> <threshold><note>"`` with the threshold in the units shown, or
            :attr:`note` alone for a claim without a comparison.
        """
        if self.op is None:
            return self.note
        return f"{self.op} {self._shown(self.threshold(scn)):g}{self.note}"

    def check(self, scn: Scenario, mets: Mapping[str, dict]) -> ExperimentClaim:
        """The claim checked on the metrics of the runs of ``scn``.

        Parameters
        ----------
        scn : Scenario
            The scenario.
        mets : mapping of str to dict
            The metrics of its runs by run key; those of :attr:`runs` must be there
            (:meth:`applies`).

        Returns
        -------
        ExperimentClaim
            The claim's text, measured value, printed condition, verdict and, when it fails,
            the first non-empty explanation of :attr:`why`.
        """
        raw, bound = self.measure(mets), self.threshold(scn)
        ok = ((self.requires is None or self.requires(mets))
              and (self.op is None or _OPS[self.op](raw, bound)))
        c = Measured(scn, mets, float(self._shown(raw)), self._shown(bound))
        passed = bool(ok) and math.isfinite(c.value)
        reason = "" if passed else next((r for r in (f(c) for f in self.why) if r), "")
        prefix = self.figure if self.figure is not None else f"{self.kind} ({scn.figure})"
        text = self.text if isinstance(self.text, str) else self.text(c)
        return ExperimentClaim(f"{prefix}: {text}", c.value, self.required(scn), passed,
                               reason, self.kind, self.diverges)

    def _shown(self, x: float) -> float:
        return x if self.unit is None else self.unit(x)


def _ratio(a: float, b: float) -> float:
    return a / b if b > 0 and math.isfinite(a) and math.isfinite(b) else math.nan


def _div(m: dict) -> str:
    return (f"the run diverged at t = {m['divergence_time']:.3f} s" if m["diverged"]
            else "")


def _design(case: str, variant: str | None = None):
    return design_for_case(case, variant)


def _metric(run: str, name: str) -> Callable[[Mapping[str, dict]], float]:
    """The metric ``name`` of run ``run``."""
    return lambda m: m[run][name]


def _ratio_of(name: str, num: str, den: str) -> Callable[[Mapping[str, dict]], float]:
    """The metric ``name`` of run ``num`` over that of run ``den`` (nan when undefined)."""
    return lambda m: _ratio(m[num][name], m[den][name])


def _diverged(run: str) -> Callable[[Measured], str]:
    """The explanation "run ``run`` diverged at t = ..." (empty when it did not)."""
    return lambda c: _div(c.m[run])


def _reduces(c: Measured) -> str:
    return f"the adaptive element reduces it {c.value:.2f}x, not {c.bound:g}x"


def _adaptive_keeps(c: Measured) -> str:
    return f"adaptive keeps {math.degrees(c.m['adaptive']['steady_state_error']):.3f} deg"


def _cut_short(c: Measured) -> str:
    """Why a window up to the NN's switch-off was not reached (empty when it was)."""
    a = c.m["adaptive"]
    return ("" if a["window_complete"] else
            f"the augmented loop diverged at t = {a['divergence_time']:.3f} s, before the NN "
            f"is switched off at {c.scn.gate_off:g} s")


def _disturbance_mechanism(case: str, measured: float, target: float) -> str:
    """Why the attenuation stops where it does: the linearised adaptive loop under (35)."""
    d = _design(case)
    plant = get_case(case).physics_linear
    s = STATED["disturbance35"]
    amp = np.array([s[f"a{i}"].value for i in range(1, 6)])
    w = np.array([s[f"w{i}"].value for i in range(1, 6)])

    def rms(q: float, design=d) -> float:
        sysd = adaptive_loop_system(design, plant=plant, q_scale=q)
        g = np.array([abs(complex(sysd(np.exp(1j * wi * d.T))[0, 0])) for wi in w])
        return float(np.sqrt(np.sum((amp * g) ** 2) / 2))

    edge = adaptation_edge(d, plant=plant, plant_name=LINEAR_PHYSICS).edge
    # the claim compares with the linear controller alone: with u_dc the NN-off loop is not
    # that one, so the base is the design without u_dc with the NN's gain at zero
    lin = _design(case, "no-u_dc") if "no-u_dc" in VARIANTS[case] else d
    base = rms(1e-9 * lin.q_scale, lin)
    pred = rms(d.q_scale) / base
    ratios = {f: rms(f * edge) / base for f in np.linspace(0.05, 0.999, 60)}
    need = next((f for f, r in ratios.items() if r <= target), None)
    tail = (f"it reaches {target:g} only at {need:.2f} of the edge, a gain margin of "
            f"{1 / need:.2f}" if need is not None else
            f"no stable scale reaches {target:g} (best {min(ratios.values()):.2f})")
    return (f"the adaptive element reduces it to {measured:.2f}x. Mechanism: to first order the "
            "NN is a leaky integral feedback of E_hat^T P bbar, and its attenuation is bounded "
            "by the stability edge of that loop. The sampled adaptive loop with the NN "
            "linearised, on the linear physics, predicts {:.2f}x for V_d of (35) at the "
            "design's Q scale ({:.3g}, half its edge {:.3g}); ".format(pred, d.q_scale, edge)
            + tail)


def _fig5_mechanism(c: Measured) -> str:
    """Fig. 5 not reproduced: what the linearised adaptive loop predicts for it."""
    if not math.isfinite(c.value):
        return "not measured"
    return _disturbance_mechanism(c.scn.case, c.value, c.bound)


def _high_bandwidth_destabilised(c: Measured) -> str:
    """The high-bandwidth LQG falls: its loop on the frictionless linearised truth."""
    variant = next((r.variant for r in c.scn.runs if r.key == "linear-high-bandwidth"), None)
    abscissa = linear_truth_abscissa(c.scn.case, _design(c.scn.case, variant))
    where = ("the high-bandwidth controller on the frictionless linearised truth has an "
             f"eigenvalue with real part {abscissa:+.3g} 1/s")
    if abscissa >= 0:
        return (_div(c.m["linear-high-bandwidth"]) + f"; {where} (stable on model (45)): the "
                "unmodelled rod inertia and damping destabilise it")
    # stable when linearised: what makes it fall is nonlinear, and not analysed here
    return (_div(c.m["linear-high-bandwidth"]) + f"; {where}, stable: the divergence comes "
            "from what the linearisation leaves out (friction, the mechanism's nonlinearity)")


#: the step of the torsional square wave, rad (Figs. 4, 7: 20 deg)
_TORSIONAL_STEP = math.radians(_e("torsional_square_amplitude") - _c("torsional_square_low"))
#: the bounds of Figs. 10-11 (m, rad)
_CART_X, _CART_THETA = _e("cart_x_bound"), math.radians(_e("cart_theta_bound"))
_TORSIONAL = ("torsional-bottom", "torsional-middle")
_CART = ("cart-pendulum",)
_HB = "linear-high-bandwidth"

#: every claim of the paper's experiments, in the order :func:`check_claims` reports them
CLAIMS: tuple[ClaimSpec, ...] = (
    ClaimSpec(
        "Fig. 4", ("torsional-bottom",), "tracking", ("adaptive", "linear"),
        "RMS(y - y_l) after the transient (last half of each level), linear-only / adaptive",
        _ratio_of("rms_error", "linear", "adaptive"), ">=", 5,
        why=(_diverged("adaptive"), lambda c: _reduces(c) + "; the remaining error rings at "
             f"{c.m['adaptive']['dominant_error_frequency']:.3g} rad/s")),
    ClaimSpec(
        "Fig. 4", ("torsional-bottom",), "tracking", ("adaptive", "linear"),
        lambda c: "steady-state error (worst level end) removed: adaptive / linear-only "
                  f"(linear-only {math.degrees(c.m['linear']['steady_state_error']):.3f} deg)",
        _ratio_of("steady_state_error", "adaptive", "linear"), "<=", 0.1,
        why=(_diverged("adaptive"), _adaptive_keeps)),
    ClaimSpec(
        "Fig. 7", ("torsional-middle",), "tracking", ("adaptive", "linear"),
        "linear-only stuck by stiction: its steady-state error / step "
        f"({math.degrees(_TORSIONAL_STEP):g} deg)",
        lambda m: _ratio(m["linear"]["steady_state_error"], _TORSIONAL_STEP), ">=", 0.05,
        why=(_diverged("linear"), lambda c: "linear-only settles within "
             f"{math.degrees(c.m['linear']['steady_state_error']):.3f} deg")),
    ClaimSpec(
        "Fig. 7", ("torsional-middle",), "tracking", ("adaptive", "linear"),
        "adaptive removes the steady-state error: adaptive / linear-only",
        _ratio_of("steady_state_error", "adaptive", "linear"), "<=", 0.1,
        why=(_diverged("adaptive"), _adaptive_keeps)),
    ClaimSpec(
        "Fig. 5", ("torsional-bottom",), "disturbance", ("adaptive", "linear", "open"),
        "RMS(y) under V_d of (35), adaptive / linear-only",
        _ratio_of("rms_y", "adaptive", "linear"), "<=", 0.25,
        why=(_diverged("adaptive"), _fig5_mechanism)),
    ClaimSpec(
        "Fig. 5", ("torsional-bottom",), "disturbance", ("adaptive", "linear", "open"),
        "RMS(y), linear-only / open loop", _ratio_of("rms_y", "linear", "open"), "<", 1,
        why=(_diverged("linear"), lambda c: "the linear controller does not reduce it")),
    ClaimSpec(
        "Fig. 8", ("torsional-middle",), "disturbance", ("adaptive", "linear"),
        "RMS(y) under V_d of (35), linear-only / adaptive",
        _ratio_of("rms_y", "linear", "adaptive"), ">=", 2,
        why=(_diverged("adaptive"), _reduces)),
    ClaimSpec(
        None, _TORSIONAL, None, ("adaptive", "nn-frozen"),
        "settled RMS(y - y_l), adaptive / NN frozen (u_dc kept)",
        _ratio_of("rms_error", "adaptive", "nn-frozen"), "<=", NN_FROZEN_RATIO,
        why=(_diverged("adaptive"), _diverged("nn-frozen"),
             lambda c: f"the NN changes it to {c.value:.2f}x of the frozen run"),
        kind="ablation"),
    ClaimSpec(
        "Fig. 10", _CART, "regulation", ("adaptive",),
        lambda c: f"augmented, peak |x| [m] from t = {c.scn.settle:g} s to NN off",
        _metric("adaptive", "peak_x"), "<=", _CART_X,
        requires=lambda m: m["adaptive"]["window_complete"],
        why=(_cut_short, lambda c: f"peak |x| = {c.value:.3f} m")),
    ClaimSpec(
        "Fig. 11", _CART, "regulation", ("adaptive",),
        lambda c: f"augmented, peak |theta| [deg] from t = {c.scn.settle:g} s to NN off",
        _metric("adaptive", "peak_theta"), "<=", _CART_THETA, unit=math.degrees,
        requires=lambda m: m["adaptive"]["window_complete"],
        why=(_cut_short, lambda c: f"peak |theta| = {c.value:.2f} deg")),
    ClaimSpec(
        "Figs. 10-11", _CART, "regulation", ("adaptive",),
        lambda c: "switching the NN off makes the loop unstable: divergence time [s] (NN off "
                  f"at {c.scn.gate_off:g} s)",
        _metric("adaptive", "divergence_time"), ">=", lambda scn: scn.gate_off,
        requires=lambda m: m["adaptive"]["diverged"], note=" (diverges after NN off)",
        why=(lambda c: "the loop diverged before the NN was switched off"
             if c.m["adaptive"]["diverged"]
             else "the loop stays within its bounds after the NN is off",),
        diverges=("adaptive",)),
    ClaimSpec(
        "text before eq. (47)", _CART, "regulation", ("linear",),
        "the low-bandwidth LQG alone does not stabilise the truth model: divergence time [s]",
        _metric("linear", "divergence_time"), None,
        requires=lambda m: m["linear"]["diverged"], note="diverges within the horizon",
        why=(lambda c: "the low-bandwidth loop stays within its bounds",), diverges=("linear",)),
    ClaimSpec(
        "text before eq. (47)", _CART, "regulation", (_HB,),
        "the high-bandwidth LQG alone stabilises the truth model: peak |theta| [deg] after "
        "the transient",
        lambda m: m[_HB]["peak_theta"] if not m[_HB]["diverged"] else math.nan, None,
        unit=math.degrees, requires=lambda m: not m[_HB]["diverged"],
        note="no divergence over the horizon", why=(_high_bandwidth_destabilised,)),
    ClaimSpec(
        "Figs. 12-13", _CART, "square-wave", ("adaptive",),
        "y_l tracked with bounded error, pendulum stabilised: peak |theta| [deg] after the "
        "transient",
        _metric("adaptive", "peak_theta"), "<=", _CART_THETA, unit=math.degrees,
        requires=lambda m: m["adaptive"]["window_complete"],
        note=" (the bound of Fig. 11) and no divergence",
        why=(_diverged("adaptive"), lambda c: f"peak |theta| = {c.value:.2f} deg")),
)


#: the paper's comparison of two experiments (the text after Fig. 8): the middle disk's
#: attenuation of (35) "is not as drastic as Figure 5"; scenarios as (case, name)
ORDERING_SCENARIOS = (("torsional-bottom", "disturbance"), ("torsional-middle", "disturbance"))
#: where the ordering claim is shown: ``"<case> / <scenario>"`` of both experiments
ORDERING_LABEL = "torsional-bottom + torsional-middle / disturbance"


def check_ordering(mets: Mapping[tuple[str, str], Mapping[str, dict]]
                   ) -> ExperimentClaim | None:
    """The paper's ordering of Figs. 5 and 8, measured: Fig. 8's attenuation is smaller.

    The paper says of the middle disk under the disturbance (35) that "the disturbance
    attenuation is not as drastic as Figure 5". Measured as the attenuation linear-only /
    adaptive of RMS(y) in Fig. 8 over that of Fig. 5; the claim holds below 1.

    Parameters
    ----------
    mets : mapping of (str, str) to mapping
        The runs' metrics of each scenario of :data:`ORDERING_SCENARIOS` by run key.

    Returns
    -------
    ExperimentClaim or None
        None when a run it needs (``"linear"``, ``"adaptive"`` of both) is missing.
    """
    need = ("linear", "adaptive")
    if not all(mets.get(k, {}).get(r) for k in ORDERING_SCENARIOS for r in need):
        return None
    att = [_ratio(mets[k]["linear"]["rms_y"], mets[k]["adaptive"]["rms_y"])
           for k in ORDERING_SCENARIOS]
    value = _ratio(att[1], att[0])
    passed = math.isfinite(value) and value < 1
    reason = "" if passed or not math.isfinite(value) else (
        f"Fig. 8 attenuates {att[1]:.2f}x and Fig. 5 {att[0]:.2f}x: the order is reversed")
    return ExperimentClaim(
        "Figs. 5 and 8: Fig. 8's attenuation 'not as drastic as Figure 5': RMS(y) linear-only "
        "/ adaptive of Fig. 8 over that of Fig. 5", value, "< 1", passed, reason)


def check_claims(scn: Scenario, mets: Mapping[str, dict]) -> list[ExperimentClaim]:
    """The paper's claims (:data:`CLAIMS`) that the simulated runs of ``scn`` allow to check.

    Includes the NN ablation of a torsional experiment where the NN-frozen run is there.

    Parameters
    ----------
    scn : Scenario
        The scenario the runs belong to.
    mets : mapping of str to dict
        The metrics of the simulated runs by run key (:func:`run_metrics`); a claim whose
        runs are missing is not checked.

    Returns
    -------
    list of ExperimentClaim
        In the order of :data:`CLAIMS`.
    """
    return [spec.check(scn, mets) for spec in CLAIMS if spec.applies(scn, mets)]


def scenario_text(sr: ScenarioResult, files: Mapping[str, Path] | None = None) -> str:
    """A short human-readable summary: metrics per run, the claims, the files written."""
    scn = sr.scenario
    lines = [f"{scn.case} / {scn.name} ({scn.figure}): {scn.description}"]
    for k, m in sr.metrics.items():
        shown = ", ".join(f"{n} = {v:.4g}" for n, v in m.items()
                          if isinstance(v, float) and math.isfinite(v))
        state = (f"diverged at t = {m['divergence_time']:.3f} s" if m["diverged"]
                 else "bounded")
        lines.append(f"  {k}: {state}; {shown}")
    for c in sr.claims:
        lines.append(f"  [{'pass' if c.passed else 'FAIL'}] {c.claim}: measured "
                     f"{c.measured:.4g}, required {c.required}"
                     + (f" ({c.reason})" if c.reason else ""))
    for k, f in (files or {}).items():
        lines.append(f"  wrote {f}")
    return "\n".join(lines)


def simulation_report(out: str | Path, *, progress: bool = True,
                      sensitivity: bool = True) -> tuple[list[str], dict]:
    """Run every scenario, save its files under ``out/sim/<case>/`` and describe it in Markdown.

    The simulation section of ``adaug reproduce``: every scenario at its full horizon, its
    claims (:data:`CLAIMS` and :func:`check_ordering`) and, with ``sensitivity``, every
    claim's range over the design neighbourhood of :mod:`adaug.paper.sensitivity`.

    Parameters
    ----------
    out : str or Path
        The report's directory; the runs, metrics and figures go to ``out/sim/<case>/``.
    progress : bool, default True
        Print one line per scenario to stderr.
    sensitivity : bool, default True
        Measure every claim again at each point of the neighbourhood (about a minute more;
        ``adaug reproduce --quick`` skips it).

    Returns
    -------
    md : list of str
        The Markdown lines: per scenario its figure (relative to ``out``) and a table of its
        runs, then the claims table with the range and the reason of each failure.
    summary : dict
        JSON-serialisable: ``"passed"``, ``"total"`` (claims at the design),
        ``"paper_passed"``, ``"paper_total"``, ``"ablation_passed"``, ``"ablation_total"``,
        ``"claims"`` (each claim's :meth:`ExperimentClaim.to_json` with ``"scenario"``,
        ``"kind"`` and, with ``sensitivity``, ``"range"``: :meth:`ClaimRange.to_json`),
        ``"sensitivity"`` (whether ranges were measured, and the neighbourhood's points) and
        ``"scenarios"`` (each :meth:`ScenarioResult.to_json` with its ``"seconds"``).

    Raises
    ------
    AdaugError
        When ``out`` cannot be written.
    """
    # sensitivity builds on this module's claims: imported here, not at the top (a cycle)
    from adaug.paper.sensitivity import (
        claim_range,
        neighbourhood,
        point_metrics,
        scenario_ranges,
    )

    out = Path(out)
    scns = all_scenarios()
    md = ["## Simulation of the experiments (Figs. 4-13)", "",
          "Every scenario runs on the case's truth model (friction, flexible modes, mechanism) "
          f"as a sampled-data loop (controller at T = {_c('T') * 1e3:g} ms, RK4 with "
          f"{case_substeps('torsional-bottom')} (torsional) or {case_substeps('cart-pendulum')} "
          "(cart) sub-steps under zero-order hold). A run that leaves its "
          "bounds (cart past the track ends, |theta| > pi/2, a disk beyond one revolution or, "
          "in closed loop, past twice its reference envelope: twice the reference model's peak "
          "on the command, or under the disturbance twice the linear controller's own peak; a "
          "non-finite value) is recorded as divergent at that time; the truth models are never "
          "changed per scenario. The controller reads the outputs through encoders quantised at "
          "the resolutions of CHOICES['simulation'] (cart 0.05 mm, pendulum 0.09 deg, disks "
          "2 pi/16000 rad); voltage limits and the other faults are in the fault tables below "
          "(adaug.paper.faults).",
          ""]
    rows, summary, nominal, at = [], [], {}, {}
    for i, scn in enumerate(scns, 1):
        if progress:
            print(f"[sim {i}/{len(scns)}] {scn.case} / {scn.name} ...", file=sys.stderr,
                  flush=True)
        t_start = time.perf_counter()
        sr = run_scenario(scn)
        files = sr.save(out / "sim" / scn.case)
        key = (scn.case, scn.name)
        nominal[key] = sr.metrics
        ranges: dict[str, object] = {}
        if sensitivity:
            if progress:
                print(f"[sim {i}/{len(scns)}] {scn.case} / {scn.name}: the neighbourhood ...",
                      file=sys.stderr, flush=True)
            at[key] = point_metrics(scn, sr.metrics)
            ranges = {r.claim: r for r in scenario_ranges(scn, sr.metrics, at[key])}
        summary.append({**sr.to_json(), "seconds": time.perf_counter() - t_start})
        md += [f"### {scn.case} / {scn.name} ({scn.figure})", "", scn.description + ".", "",
               f"![{scn.case} {scn.name}]({files['figure'].relative_to(out).as_posix()})", ""]
        name, unit, scale = run_summary_metric(scn)
        md += [f"| run | outcome | {name} [{unit}] |", "|---|---|---|"]
        for k, m in sr.metrics.items():
            state = (f"diverged at t = {m['divergence_time']:.3f} s" if m["diverged"]
                     else "stays within its bounds")
            v = m.get(name, math.nan)
            md.append(f"| {k} | {state} | {v * scale:.4g} |" if math.isfinite(v) else
                      f"| {k} | {state} | - |")
        md.append("")
        rows += [(f"{scn.case} / {scn.name}", c, ranges.get(c.claim)) for c in sr.claims]
    order = check_ordering(nominal)
    if order is not None:
        rng = None
        if sensitivity:
            names = set.intersection(*(set(at[k]) for k in ORDERING_SCENARIOS))
            rng = claim_range(ORDERING_LABEL, order, {
                n: check_ordering({k: at[k][n] for k in ORDERING_SCENARIOS})
                for n in sorted(names)}, "<")
        rows.append((ORDERING_LABEL, order, rng))
    md += claims_markdown(rows, sensitivity)
    kinds = {k: [c for _, c, _ in rows if c.kind == k] for k in ("paper", "ablation")}
    counts = {f"{k}_{w}": (sum(c.passed for c in v) if w == "passed" else len(v))
              for k, v in kinds.items() for w in ("passed", "total")}
    claims = [{**c.to_json(), "scenario": label, "kind": c.kind,
               **({"range": r.to_json()} if r is not None else {})} for label, c, r in rows]
    points = [p.name for p in neighbourhood(scns[0].case)] if sensitivity else []
    return md + [""], {"passed": sum(c.passed for _, c, _ in rows), "total": len(rows),
                       **counts, "claims": claims,
                       "sensitivity": {"measured": sensitivity, "points": points},
                       "scenarios": summary}


def claims_markdown(rows, sensitivity: bool) -> list[str]:
    """The claims table of the report: scenario, claim, condition, value at the design, range
    over the neighbourhood, verdict, reason (Markdown lines).

    Parameters
    ----------
    rows : sequence of (str, ExperimentClaim, ClaimRange or None)
        Each claim with its scenario's label and its range (None without one).
    sensitivity : bool
        Whether ranges were measured (the range column is left out otherwise).

    Returns
    -------
    list of str
    """
    def fmt(x: float) -> str:
        return f"{x:.3g}" if math.isfinite(x) else "n/a"

    n_pass = sum(c.passed for _, c, _ in rows)
    md = ["### Claims", ""]
    if sensitivity:
        hold = sum(r is not None and r.verdict == "holds" for _, _, r in rows)
        md += [f"{n_pass} of {len(rows)} claims (the paper's and the NN ablations) reproduce at "
               f"the design; {hold} of them hold at every point of the design neighbourhood "
               "(adaug.paper.sensitivity: Gamma_M, q_scale, observer poles, truth parameters).",
               "", "| scenario | claim | required | at the design | range | verdict | why |",
               "|---|---|---|---|---|---|---|"]
    else:
        md += [f"{n_pass} of {len(rows)} claims (the paper's and the NN ablations) reproduce at "
               "the design (sensitivity not measured: --quick).", "",
               "| scenario | claim | required | at the design | verdict | why |",
               "|---|---|---|---|---|---|"]
    for label, c, r in rows:
        verdict = (r.verdict if r is not None else ("holds" if c.passed else "fails"))
        why = c.reason
        if r is not None and r.verdict == "fragile":
            why = "fails at: " + ", ".join(r.failing)
        cells = [label, c.claim, c.required, fmt(c.measured)]
        if sensitivity:
            cells.append(f"{fmt(r.low)} to {fmt(r.high)}" if r is not None else "-")
        cells += ["**" + verdict + "**" if verdict != "holds" else verdict, why]
        md.append("| " + " | ".join(x.replace("|", "\\|") for x in cells) + " |")
    return md


def run_summary_metric(scn: Scenario) -> tuple[str, str, float]:
    """``(metric, unit, scale)`` that compares the runs of a scenario in the report: the
    settled RMS of ``y - y_l`` (deg for the disks, m for the cart), or RMS(y) under the
    disturbance (``y_l = 0`` there)."""
    if scn.case == "cart-pendulum":
        return ("rms_x_error", "m", 1.0) if scn.name == "regulation" else (
            "rms_error", "m", 1.0)
    key = "rms_y" if scn.name == "disturbance" else "rms_error"
    return key, "deg", math.degrees(1.0)

"""How far each claim of the paper's experiments depends on the design's free choices.

The paper fixes some of its design and leaves the rest to the reader; adaug's choices are
round numbers in the design table, and a ratio such as Fig. 4's can move by an order of
magnitude with them. So ``adaug reproduce`` measures every claim of
:data:`adaug.paper.scenarios.CLAIMS` again at the points of a stated neighbourhood of the
design (``CHOICES["sensitivity"]``), one choice moved at a time:

- ``Gamma_M`` times ``1 - s`` and ``1 + s`` (``Gamma_N`` and ``k`` kept);
- ``q_scale`` at the fractions ``q_edge_low`` and ``q_edge_high`` of the stability edge instead
  of half of it. ``P`` is linear in ``q_scale``, and law (22) with ``P`` times ``f`` is law (22)
  with ``Gamma_M``, ``Gamma_N`` times ``f`` and ``k`` over ``f`` (``w = E_hat^T P bbar`` is the
  only place ``P`` enters the loop), so these points change only the gains, which are inputs
  of the compiled loop (:func:`adaug.sim.sensors.fault_inputs`);
- every error-observer pole times ``1 - s_o`` and ``1 + s_o`` (a design each,
  ``design_for_case(..., observer_scale=...)``, ``q_scale`` kept);
- ``truth_draws`` truth models, each parameter times its own uniform factor (friction and
  damping by ``friction``, the other parameters by ``mechanical``; ``g`` and the rack pitch
  kept), drawn with :func:`adaug.sim.montecarlo.draw_factors`.

A point changes only the runs it can change: the gains only the adaptive run and the NN's
first-order model, the observer those and the NN-frozen run, a truth draw every run. Every
other run of the point is the nominal one. The gain points and the truth draws of a run share
one compiled loop and go through its SIMD lanes together.

A claim's range is over the nominal design and every point. It is judged on the range's
worst end (:attr:`ClaimRange.verdict`): it *holds* when it passes at every point, is *fragile*
when it passes at the design but fails at some point (those are named), and *fails* when it
fails at the design.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field

import numpy as np

from adaug.paper.cases import get_case
from adaug.paper.designs import design_for_case
from adaug.paper.faults import case_fault_simulator, simulate_faults_group
from adaug.paper.parameters import CHOICES
from adaug.paper.scenarios import CLAIMS, ExperimentClaim, Scenario, run_metrics
from adaug.sim.montecarlo import Spread, draw_factors
from adaug.sim.truth_check import available_cores

#: the truth parameters a draw keeps (constants of nature and of the mechanism's geometry)
FIXED = ("g", "pitch")
#: friction and damping parameters, spread by ``CHOICES["sensitivity"]["friction"]``
FRICTION = ("f_c", "f_s", "v_s", "v_eps", "B", "c_M", "c_m", "f_r")

#: the controller modes each kind of point changes
_GAIN_MODES = ("adaptive", "nn-linearised")
_OBSERVER_MODES = ("adaptive", "nn-linearised", "nn-frozen")


def _s(name: str) -> float:
    return CHOICES["sensitivity"][name].value


@dataclass(frozen=True)
class Point:
    """One point of the design neighbourhood (module docstring).

    Parameters
    ----------
    name : str
        How the report names it (``"Gamma_M x 0.8"``, ``"truth 2"``).
    gains : tuple of float or None, default None
        Factors on ``(Gamma_M, Gamma_N, k)`` of (22); None: the design's gains.
    observer_scale : float, default 1.0
        Factor on every error-observer pole.
    truth : mapping of str to float or None, default None
        Truth-model parameter values (absolute, in the parameters' units); None: nominal.
    """

    name: str
    gains: tuple[float, float, float] | None = None
    observer_scale: float = 1.0
    truth: Mapping[str, float] | None = field(default=None, hash=False, compare=False)

    def changes(self, mode: str) -> bool:
        """Whether this point changes a run of controller mode ``mode``."""
        if self.truth is not None:
            return True
        if self.observer_scale != 1.0:
            return mode in _OBSERVER_MODES
        return self.gains is not None and mode in _GAIN_MODES


def neighbourhood(case: str) -> tuple[Point, ...]:
    """The points of the design neighbourhood of a built-in case (module docstring).

    Parameters
    ----------
    case : str
        A built-in case (:data:`adaug.paper.CASE_NAMES`).

    Returns
    -------
    tuple of Point
        Two gain points, two ``q_scale`` points, two observer points and
        ``CHOICES["sensitivity"]["truth_draws"]`` truth draws, in that order.
    """
    g = _s("gamma_M")
    pts = [Point(f"Gamma_M x {1 - g:g}", (1 - g, 1.0, 1.0)),
           Point(f"Gamma_M x {1 + g:g}", (1 + g, 1.0, 1.0))]
    for q in (_s("q_edge_low"), _s("q_edge_high")):
        f = q / 0.5  # the design's q_scale is half the edge
        pts.append(Point(f"q_scale at {q:g} of the edge", (f, f, 1.0 / f)))
    o = _s("observer")
    pts += [Point(f"observer poles x {1 - o:g}", observer_scale=1 - o),
            Point(f"observer poles x {1 + o:g}", observer_scale=1 + o)]
    truth = get_case(case).truth
    params = truth.parameters
    spreads = []
    for name in params:
        if name in FIXED:
            continue
        s = _s("friction") if name.startswith(FRICTION) or name in FRICTION else _s(
            "mechanical")
        spreads.append(Spread(name, "uniform", 1 - s, 1 + s))
    spreads, factors, _ = draw_factors(truth, spreads, int(_s("truth_draws")),
                                       int(_s("seed")))
    for i, row in enumerate(factors, 1):
        values = {x.name: params[x.name].value * f for x, f in zip(spreads, row, strict=True)}
        pts.append(Point(f"truth {i}", truth=values))
    return tuple(pts)


@dataclass(frozen=True)
class ClaimRange:
    """One claim over the design neighbourhood: its range and verdict.

    Parameters
    ----------
    scenario : str
        ``"<case> / <scenario>"``.
    claim : str
        The claim's text at the design (:attr:`ExperimentClaim.claim`).
    required : str
        Its printed condition.
    nominal : float
        The value measured at the design (units as shown).
    low, high : float
        The smallest and largest finite value over the design and every point (nan when none
        is finite).
    worst : float
        The end of the range closest to failing (``high`` for ``<=``/``<``, ``low`` for
        ``>=``; for a claim without a comparison, the value at the first failing point, else
        the nominal one).
    passed : bool
        Whether it passes at the design.
    failing : tuple of str
        The points where it fails.
    points : int
        How many points it was measured at, the design included.
    """

    scenario: str
    claim: str
    required: str
    nominal: float
    low: float
    high: float
    worst: float
    passed: bool
    failing: tuple[str, ...]
    points: int

    @property
    def verdict(self) -> str:
        """``"holds"`` (at every point), ``"fragile"`` (at the design, not everywhere) or
        ``"fails"`` (at the design)."""
        if not self.passed:
            return "fails"
        return "fragile" if self.failing else "holds"

    def to_json(self) -> dict:
        """The range as JSON-ready data (its fields and :attr:`verdict`)."""
        return {"scenario": self.scenario, "claim": self.claim, "required": self.required,
                "nominal": self.nominal, "low": self.low, "high": self.high,
                "worst": self.worst, "passed": self.passed, "failing": list(self.failing),
                "points": self.points, "verdict": self.verdict}


def claim_range(label: str, nominal: ExperimentClaim, at: Mapping[str, ExperimentClaim],
                op: str | None) -> ClaimRange:
    """The :class:`ClaimRange` of a claim checked at the design and at each point.

    Parameters
    ----------
    label : str
        ``"<case> / <scenario>"``.
    nominal : ExperimentClaim
        The claim at the design.
    at : mapping of str to ExperimentClaim
        The claim at each point, by point name.
    op : {"<=", "<", ">="} or None
        The claim's comparison (which end of the range is the worst).

    Returns
    -------
    ClaimRange
    """
    values = [nominal.measured, *(c.measured for c in at.values())]
    finite = [v for v in values if math.isfinite(v)]
    low, high = (min(finite), max(finite)) if finite else (math.nan, math.nan)
    failing = tuple(n for n, c in at.items() if not c.passed)
    if op in ("<=", "<"):
        worst = high
    elif op == ">=":
        worst = low
    else:
        worst = at[failing[0]].measured if failing else nominal.measured
    return ClaimRange(label, nominal.claim, nominal.required, nominal.measured, low, high,
                      worst, nominal.passed, failing, len(values))


def point_metrics(scn: Scenario, nominal: Mapping[str, dict],
                  points: Sequence[Point] | None = None, *,
                  workers: int | None = None) -> dict[str, dict[str, dict]]:
    """The metrics of a scenario's runs at each point of the neighbourhood.

    Only the runs that a claim of the scenario reads are simulated, and only at the points
    that change them; every other run of a point keeps its nominal metrics. The simulations
    are independent: a run's gain points and truth draws (one group through the SIMD lanes
    of the case's compiled loop) and each observer point go to ``workers`` threads (the
    compiled loops release the GIL), each reduced to its metrics there; the metrics are
    those of the runs made one after the other, bit for bit.

    Parameters
    ----------
    scn : Scenario
        The experiment.
    nominal : mapping of str to dict
        The metrics of its runs at the design, by run key (:func:`run_metrics`).
    points : sequence of Point, optional
        Default :func:`neighbourhood` of the scenario's case.
    workers : int, optional
        Threads (default: every core this process may use); the result does not depend on
        it.

    Returns
    -------
    dict of str to dict
        Point name -> run key -> metrics.
    """
    points = neighbourhood(scn.case) if points is None else tuple(points)
    needed = {k for c in CLAIMS if c.applies(scn, nominal) for k in c.runs}
    out = {p.name: dict(nominal) for p in points}
    tasks = []  # (run key, point names, a function returning their results)
    for run in (r for r in scn.runs if r.key in needed):
        shared = [p for p in points if p.observer_scale == 1.0 and p.changes(run.mode)]
        if shared:
            nn = design_for_case(scn.case, run.variant).nn
            own = np.array([nn.gamma_M, nn.gamma_N, nn.k])
            case_fault_simulator(scn.case, run.variant, run.mode)  # built here, shared

            def group(run=run, shared=shared, own=own):
                return simulate_faults_group(
                    scn.case, scn, ("quantisation",), [(None, p.truth) for p in shared],
                    mode=run.mode, variant=run.variant,
                    gains=[None if p.gains is None else own * np.array(p.gains)
                           for p in shared])

            tasks.append((run.key, [p.name for p in shared], group))
        for p in points:
            if p.observer_scale != 1.0 and p.changes(run.mode):
                d = design_for_case(scn.case, run.variant, observer_scale=p.observer_scale)

                def observer(run=run, d=d):
                    return simulate_faults_group(scn.case, scn, ("quantisation",),
                                                 [(None, None)], mode=run.mode, design=d)

                tasks.append((run.key, [p.name], observer))

    def metrics(task):
        key, names, simulate = task
        return [(key, n, run_metrics(scn, r))
                for n, r in zip(names, simulate(), strict=True)]

    workers = max(1, min(available_cores() if workers is None else int(workers), len(tasks)))
    if workers == 1:
        done = [metrics(t) for t in tasks]
    else:
        with ThreadPoolExecutor(max_workers=workers) as pool:
            done = list(pool.map(metrics, tasks))
    for key, name, m in (x for rows in done for x in rows):
        out[name][key] = m
    return out


def scenario_ranges(scn: Scenario, nominal: Mapping[str, dict],
                    at: Mapping[str, Mapping[str, dict]]) -> list[ClaimRange]:
    """The range of every claim of ``scn`` from its metrics at the design and the points.

    Parameters
    ----------
    scn : Scenario
        The experiment.
    nominal : mapping of str to dict
        Its runs' metrics at the design.
    at : mapping of str to mapping
        Point name -> its runs' metrics (:func:`point_metrics`).

    Returns
    -------
    list of ClaimRange
        In the order of :data:`~adaug.paper.scenarios.CLAIMS`.
    """
    label = f"{scn.case} / {scn.name}"
    return [claim_range(label, spec.check(scn, nominal),
                        {n: spec.check(scn, m) for n, m in at.items()}, spec.op)
            for spec in CLAIMS if spec.applies(scn, nominal)]

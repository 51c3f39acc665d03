"""The edge confirmed on the truth: a design's own scenarios simulated on the nonlinear plant at
its adaptation gain and above it.

The stability edge of :func:`adaug.synthesis.adaptation_edge` is that of the loop with the
network linearised about its initial weights, on a linear plant. On the nonlinear plant, with
the network's weights grown away from ``M_0 = 0`` and its hidden layer learning, the loop can
lose stability at a lower gain, and at a gain that depends on the command's amplitude. This
check runs the adaptive design on each of the scenarios the user gave, at the design's gain
and at :data:`GAIN_FACTORS` times it, and reports the smallest factor at which a run diverged
(by the run's divergence bounds, :func:`adaug.sim.simulate_design`).

Scaling the adaptation signal ``w = E_hat^T P bbar`` of (22) by ``f`` (``q_scale -> f
q_scale``, since ``P`` is linear in ``Q``) is the same as ``Gamma_M -> f Gamma_M``,
``Gamma_N -> f Gamma_N``, ``k -> k / f``: both give ``M' = -Gamma_M (f s w + k M)`` and
``N' = -Gamma_N (f eta w M^T sigma' + k N)``; the check runs the latter (the design's ``P``
and its observer stay as they are).
"""

from __future__ import annotations

import dataclasses
import math
import os
from collections.abc import Mapping
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from adaug.sim.design_loop import design_runs, simulate_design

#: the multiples of the design's adaptation gain the scenarios run at (the first, 1, decides
#: whether the check holds; a divergence at 1.5 leaves it inconclusive: a gain margin below
#: 1.5 on the truth, against the design's 2 on the linearised loop)
GAIN_FACTORS = (1.0, 1.5, 2.0)


def available_cores() -> int:
    """The CPU cores this process may run on (its affinity; ``os.cpu_count()`` elsewhere)."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def scaled_gain(design, factor: float):
    """``design`` with its adaptation signal scaled by ``factor`` (module docstring).

    Parameters
    ----------
    design : AugmentedDesign
    factor : float
        > 0.

    Returns
    -------
    AugmentedDesign
        The same design with ``Gamma_M``, ``Gamma_N`` times ``factor`` and ``k`` over it.
    """
    nn = design.nn
    return dataclasses.replace(design, nn=dataclasses.replace(
        nn, gamma_M=nn.gamma_M * factor, gamma_N=nn.gamma_N * factor, k=nn.k / factor))


class _EdgeRuns:
    """The runs of the check, prepared in the calling thread and running in others.

    Each factor's loop is built and compiled once (in the calling thread) for all its
    scenarios; the divergence bounds of a scenario, which depend on the reference model, the
    linear controller and the scenario only (not on the adaptation gains), are computed once,
    at the first factor. Then the runs go to ``workers`` threads (the compiled loop releases
    the GIL), the design's own gain first, while the caller goes on; each result is the one
    :func:`simulate_design` returns, bit for bit (tests/test_sim_edge_runs.py).
    """

    def __init__(self, design, plant, scenarios: Mapping[str, Mapping], factors, workers: int,
                 background: bool):
        self.names, self.factors = list(scenarios), tuple(factors)
        prepared, limits = [], None
        for f in self.factors:
            d = scaled_gain(design, f) if f != 1.0 else design
            row = design_runs(d, plant, [scenarios[n] for n in self.names], limits=limits)
            limits = [r.limits for r in row]
            prepared.append(row)
        flat = [r for row in prepared for r in row]
        workers = max(1, min(int(workers or 1), len(flat)))
        self._pool = self._futures = self._done = None
        if workers == 1 and not background:
            self._done = [r() for r in flat]
        else:
            self._pool = ThreadPoolExecutor(max_workers=workers,
                                            thread_name_prefix="adaug-edge-check")
            self._futures = [self._pool.submit(r) for r in flat]

    def results(self) -> list[list]:
        """``[factor][scenario]`` results (waits for the runs)."""
        if self._done is None:
            try:
                self._done = [f.result() for f in self._futures]
            finally:
                self._pool.shutdown(wait=True, cancel_futures=True)
        it = iter(self._done)
        return [[next(it) for _ in self.names] for _ in self.factors]


def _edge_runs(design, plant, scenarios: Mapping[str, Mapping], factors, workers):
    """The results of every scenario at every factor, ``[factor][scenario]``
    (:class:`_EdgeRuns`)."""
    return _EdgeRuns(design, plant, scenarios, factors, workers, False).results()


class PendingCheck:
    """A :func:`truth_edge_check` whose runs are going on in other threads
    (:func:`start_truth_edge_check`); :meth:`result` waits for them."""

    def __init__(self, finish):
        self._finish, self._result = finish, None

    def result(self):
        """The :class:`~adaug.verify.result.CheckResult` of the check (waits for its runs)."""
        if self._result is None:
            self._result = self._finish()
        return self._result


def truth_edge_check(design, plant, scenarios: Mapping[str, Mapping], *,
                     factors=GAIN_FACTORS, region=None, regulated: str | None = None,
                     workers: int | None = None):
    """Simulate ``scenarios`` on ``plant`` (adaptive mode) at each gain factor.

    Parameters
    ----------
    design : AugmentedDesign
        The design.
    plant : SymbolicPlant
        The plant's nonlinear equations (the truth).
    scenarios : mapping of str to mapping
        By name, keyword arguments of :func:`adaug.sim.simulate_design` (``y_c``, ``d``,
        ``x0``, ``t_final``, ``gate`` and optionally ``bounds``).
    factors : sequence of float, default :data:`GAIN_FACTORS`
        Multiples of the design's adaptation gain, increasing, the first 1 (only 1 for
        ``law="regression"``, which has no adaptation gain).
    region : mapping, optional
        The region the design was verified on: the check reports the command's largest
        amplitude against the regulated output's range in it.
    regulated : str, optional
        Name of the regulated output's state in ``region`` (default the plant's).
    workers : int, optional
        Threads running the compiled loops in parallel (default: every core this process
        may use); the result does not depend on it. Every factor's runs are made (the
        sequential check stopped at the first factor at which a run diverged); those past
        that factor are not reported.

    Returns
    -------
    CheckResult
        Named ``"design's scenarios on the plant (adaptive, gain x1, x1.5, x2)"``:
        ``violated`` when a scenario diverges at the design's gain, ``inconclusive`` when
        one diverges at 1.5 times it, ``holds`` otherwise. Margin: the smallest diverging
        factor minus 1 (the largest factor run minus 1 when none diverged; -1 when a
        scenario diverges at the design's gain). ``numbers``: by factor
        and scenario the divergence time (s) or None, the smallest diverging factor, the
        command's largest amplitude and the regulated output's range in ``region``.
    """
    return start_truth_edge_check(design, plant, scenarios, factors=factors, region=region,
                                  regulated=regulated, workers=workers,
                                  background=False).result()


def start_truth_edge_check(design, plant, scenarios: Mapping[str, Mapping], *,
                           factors=GAIN_FACTORS, region=None, regulated: str | None = None,
                           workers: int | None = None, background: bool = True
                           ) -> PendingCheck:
    """:func:`truth_edge_check`, its runs started in other threads while the caller goes on.

    The loops are built here; the compiled runs (which release the GIL) go on in
    ``workers`` threads, so that the caller can do other work meanwhile (``adaug verify``:
    the symbolic checks) and take the check with :meth:`PendingCheck.result`, the same
    :class:`~adaug.verify.result.CheckResult` :func:`truth_edge_check` returns.

    Parameters
    ----------
    design, plant, scenarios, factors, region, regulated, workers
        As :func:`truth_edge_check`.
    background : bool, default True
        Run in other threads even with one worker (False: with one worker, here).

    Returns
    -------
    PendingCheck
    """
    from adaug.verify.result import CheckResult  # adaug.verify loads cvxpy: only when run

    if workers is None:
        workers = available_cores()
    if design.nn.law == "regression":  # no adaptation gain to scale: the design's runs only
        factors = (1.0,)
    pending = _EdgeRuns(design, plant, scenarios, factors, workers, background)
    return PendingCheck(lambda: _edge_check(pending.results(), scenarios, factors, plant,
                                            region, regulated, CheckResult))


def _edge_check(results, scenarios, factors, plant, region, regulated, CheckResult):
    """The check's result from its runs' (module docstring; :func:`truth_edge_check`)."""
    runs: dict[str, dict[str, float | None]] = {}
    first = math.inf
    amp = 0.0
    for f, row_results in zip(factors, results, strict=True):
        row = {}
        for name, res in zip(scenarios, row_results, strict=True):
            row[name] = (float(res.metadata.get("divergence_time", res.t[-1]))
                         if res.diverged else None)
            if f == factors[0]:
                amp = max(amp, float(np.abs(np.asarray(res["y_c"])[:, 0]).max()))
        runs[f"x{f:g}"] = row
        if any(v is not None for v in row.values()):
            first = f
            break  # a higher gain tells nothing more (its runs, if run, are not reported)
    label = ", ".join(f"x{f:g}" for f in factors)
    name = f"design's scenarios on the plant (adaptive, gain {label})"
    out = {"runs": runs, "smallest_diverging_factor": first, "command_amplitude": amp}
    reg = regulated or getattr(plant, "regulated", None)
    covered = ""
    if region and reg and str(reg) in region:
        lo, hi = region[str(reg)]
        out["region_of_regulated"] = (float(lo), float(hi))
        covered = (f"; the scenarios' command reaches {amp:.4g} of the regulated output's "
                   f"range ({float(lo):.4g}, {float(hi):.4g}) on Omega")
    where = "; ".join(f"{k}: " + ", ".join(f"{s} diverged at {t:.4g} s" for s, t in r.items()
                                           if t is not None)
                      for k, r in runs.items() if any(t is not None for t in r.values()))
    if math.isinf(first):
        status, margin = "holds", factors[-1] - 1.0
        detail = (f"no scenario ({', '.join(scenarios)}) diverged up to {factors[-1]:g} x the "
                  f"design's adaptation gain{covered}")
    elif first == factors[0]:
        status, margin = "violated", -1.0
        detail = f"the design's own scenarios diverge at its gain ({where}){covered}"
    else:
        status, margin = ("inconclusive" if first <= 1.5 else "holds"), first - 1.0
        detail = (f"stable at the design's gain, diverges at {first:g} x it ({where}): a gain "
                  f"margin of less than {first:g} on the plant{covered}")
    return CheckResult(name=name, status=status, margin=margin, numbers=out,
                       method="compiled simulation of the nonlinear plant (adaptive mode), "
                              "divergence by the run's bounds",
                       detail=detail)


def amplitude_check(design, plant, scenarios: Mapping[str, Mapping], region, *,
                    regulated: str | None = None):
    """The design's scenarios with the command scaled to the edge of the region (adaptive).

    Each scenario whose command is not zero runs with ``y_c`` multiplied by ``min(hi, -lo) /
    max |y_c|`` (``(lo, hi)`` the regulated output's range in ``region``): whether the
    adaptive element keeps working when the command's amplitude grows to what the design was
    verified for. Informational in :meth:`adaug.PlantSetup.verify`: a run can leave its bounds
    there because the linear controller's own command response does (a step's kick in ``u``),
    which the detail names.

    Parameters
    ----------
    design : AugmentedDesign
    plant : SymbolicPlant
    scenarios : mapping of str to mapping
        As :func:`truth_edge_check`.
    region : mapping
        The region; its range of the regulated output sets the amplitude.
    regulated : str, optional
        Default the plant's regulated output.

    Returns
    -------
    CheckResult or None
        Named ``"design's scenarios at the region's amplitude (adaptive)"``: ``holds`` when
        no run diverged, ``violated`` otherwise (with the scale and the divergence time and
        signal of each); None without a range of the regulated output in ``region``.
    """
    from adaug.verify.result import CheckResult  # adaug.verify loads cvxpy: only when run

    reg = str(regulated or plant.regulated)
    if not region or reg not in region:
        return None
    lo, hi = (float(v) for v in region[reg])
    edge = min(hi, -lo) if lo < 0 < hi else max(abs(lo), abs(hi))
    rows, bad = {}, []
    for name, kw in scenarios.items():
        t = design.T * np.arange(int(round(kw["t_final"] / design.T)) + 1)
        y_c = kw.get("y_c", 0.0)
        amp = float(np.max(np.abs(y_c(t) if callable(y_c) else np.broadcast_to(y_c, t.shape))))
        if amp == 0.0:
            continue
        scale = edge / amp

        def scaled(tt, f=y_c, a=scale):
            return a * (np.asarray(f(tt)) if callable(f) else np.full(np.shape(tt), float(f)))

        res = simulate_design(design, plant, **(dict(kw) | {"y_c": scaled}))
        rows[name] = {"scale": scale, "diverged_at": (float(res.metadata.get(
            "divergence_time", res.t[-1])) if res.diverged else None),
            "signal": res.metadata.get("divergence_signal") if res.diverged else None}
        if res.diverged:
            bad.append(f"{name} (x{scale:.3g}) at {rows[name]['diverged_at']:.4g} s "
                       f"({rows[name]['signal']})")
    name = "design's scenarios at the region's amplitude (adaptive)"
    detail = (f"every scenario with its command scaled to {edge:.4g}, the edge of the "
              f"regulated output's range on Omega, stays within its bounds" if not bad else
              f"with the command scaled to {edge:.4g} (the edge of the regulated output's "
              f"range on Omega) the runs leave their bounds: {'; '.join(bad)}: the design is "
              "verified only for smaller commands; shrink the region or lower the gain")
    return CheckResult(name=name, status="violated" if bad else "holds",
                       margin=-1.0 if bad else 0.0, numbers={"amplitude": edge, "runs": rows},
                       method="compiled simulation of the nonlinear plant, command scaled",
                       detail=detail)

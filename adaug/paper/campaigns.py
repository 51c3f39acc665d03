"""Monte-Carlo campaigns of the paper's scenarios: ``adaug montecarlo CASE SCENARIO``.

Each run is the scenario's run as ``adaug run`` simulates it (truth model, quantised encoders,
the faults asked for; :func:`adaug.paper.faults.simulate_faults`) with multiplicative factors
on truth-model parameters drawn per run (:func:`adaug.sim.montecarlo.draw_factors`), into the
same :class:`~adaug.sim.montecarlo.Campaign` table as :func:`adaug.sim.monte_carlo`.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from adaug.errors import DimensionError, UnknownNameError
from adaug.paper.cases import get_case
from adaug.paper.faults import case_fault_simulator, check_faults, simulate_faults_group
from adaug.paper.parameters import CHOICES
from adaug.paper.scenarios import METRIC_SIGNALS, get_scenario, run_metrics
from adaug.sim.lanes import lane_width
from adaug.sim.loop import sample_count
from adaug.sim.montecarlo import (
    PROBE_SAMPLES,
    Campaign,
    RecordPool,
    TableCheckpoint,
    campaign_row,
    check_columns,
    draw_factors,
    lane_count,
    map_runs,
)


def run_campaign(case: str, scenario: str, *, samples: int, seed: int = 0,
                 spreads=(), faults=(), mode: str = "adaptive", workers: int = 1,
                 batch: int = 16, t_final: float | None = None,
                 scheduler: str | None = None,
                 progress: Callable[[int, int], None] | None = None, spec=(),
                 out=None, lanes: int | str | None = None) -> Campaign:
    """Run ``samples`` perturbed copies of a scenario run (see the module docstring).

    Parameters
    ----------
    case : str
        A built-in case (:data:`adaug.paper.CASE_NAMES`).
    scenario : str
        One of its scenarios (``adaug run`` names, :func:`adaug.paper.scenario_names`).
    samples : int
        Number of runs (>= 1).
    seed : int, default 0
        Seed of the campaign's ``numpy.random.SeedSequence``: run ``i`` draws its factors and
        its fault seed from child ``i`` (:func:`adaug.sim.montecarlo.draw_factors`), so the
        table does not depend on ``workers``, ``batch`` or ``scheduler``.
    spreads : sequence of Spread or str, default ()
        Factors on truth-model parameters (:class:`adaug.sim.Spread` or
        ``"NAME=dist(a,b)"`` strings; names as in ``adaug derive CASE``).
    faults : sequence of str, default ()
        Faults of :mod:`adaug.paper.faults` in every run (``"noise=1"``: sensor noise of one
        encoder quantum, a new realisation per run). The encoders are on, as in
        ``adaug run`` (``quantisation=1`` is added unless a quantisation is given).
    mode : str, default "adaptive"
        The key of the scenario's run to perturb (``"adaptive"``, ``"linear"``, ...).
    workers : int
        Threads on this machine (results do not depend on it).
    batch : int
        Runs per Dask task (with ``scheduler``). On this machine the threads take groups of
        SIMD lanes (:func:`adaug.sim.lanes.lane_width` runs each) from all the runs, and
        ``progress`` is called after each run.
    t_final : float, optional
        Shorter horizon (s, absolute time); default the scenario's.
    scheduler : str, optional
        Address of a Dask distributed scheduler (``tcp://host:port``): the batches run on
        its workers (each builds the loop from its disk cache); the table is the same.
    progress : callable, optional
        ``progress(done, samples)`` as runs finish.
    spec : sequence of Spec or ``"METRIC<=VALUE"``, default ()
        Conditions the caller will summarise with: checked to name columns of the table
        before the runs (on a probe run of :data:`adaug.sim.montecarlo.PROBE_SAMPLES`
        samples).
    out : path, optional
        Where the table is written while the batches finish and at the end (``.csv`` or
        ``.parquet``): an interrupted or failed campaign keeps its finished runs there.
    lanes : int or str, optional
        Runs per SIMD group (:func:`adaug.sim.lanes.lane_width`: default ``$ADAUG_LANES``,
        else the widest this machine runs; 1: the scalar path, each run exactly as
        :func:`adaug.paper.simulate_faults` gives it). A row depends on the width only
        through the last-ulp differences of the vector libm, never on ``workers``,
        ``batch`` or ``scheduler``.

    Returns
    -------
    Campaign
        One row per run (factors, :func:`adaug.paper.run_metrics` of the run, diverged),
        in run order.

    Raises
    ------
    ParameterError
        Unknown parameter names, or a draw that makes a physical parameter negative.
    UnknownNameError
        Unknown case, scenario, mode or fault.
    DimensionError
        ``samples``, ``workers`` or ``batch`` not a positive integer, or ``scheduler`` without
        the Dask distributed package or not answering.
    CampaignInterrupted
        Ctrl-C during the runs (a ``KeyboardInterrupt``; the finished runs are in ``out``).
    """
    for name, v in (("samples", samples), ("workers", workers), ("batch", batch)):
        if isinstance(v, bool) or not (isinstance(v, int) and v >= 1):
            raise DimensionError(f"{name} must be a positive integer, got {v!r}")
    lane_width(lanes)  # a width this machine cannot run: refused before any run
    scn = get_scenario(case, scenario)
    runs = {r.key: r for r in scn.runs}
    if mode not in runs:
        raise UnknownNameError(f"scenario {case}/{scenario} has no run {mode!r}; it has "
                               f"{', '.join(runs)}")
    fs = check_faults(faults, case)
    if "quantisation" not in [f.name for f in fs]:  # the encoders of adaug run
        fs = (*check_faults(["quantisation"], case), *fs)
    fault_labels = tuple(f.label for f in fs)
    spreads, factors, run_seeds = draw_factors(get_case(case).truth, spreads, samples, seed)
    jobs = [range(b0, min(b0 + batch, samples)) for b0 in range(0, samples, batch)]
    # (Dask's submit has a keyword of its own called workers: pass the thread count as threads)
    task = dict(case=case, scenario=scenario, mode=mode, t_final=t_final, threads=workers,
                names=[s.name for s in spreads], faults=fault_labels, lanes=lanes)

    def args(job):
        return list(job), factors[job.start:job.stop], run_seeds[job.start:job.stop]

    if spec:
        T = CHOICES["simulation"]["T"].value
        probe = _run_batch(*args(range(1)), **task | {
            "t_final": scn.t0 + PROBE_SAMPLES * T, "threads": 1})
        check_columns(spec, list(probe[0]))

    run = runs[mode]
    width = lane_count(case_fault_simulator(case, run.variant, run.mode)[1], lanes)

    def make(rows: tuple[dict, ...]) -> Campaign:
        return Campaign(case, scenario, mode, seed, spreads, fault_labels, rows, width)

    cp = TableCheckpoint(out, make)
    with cp.guard(samples):
        _run_jobs(jobs, args, task, scheduler, cp, progress, samples)
        cp.save()
    return cp.campaign()


def _run_jobs(jobs, args, task, scheduler, cp, progress, samples) -> None:
    """Run the batches here or on a Dask cluster, each finished row into ``cp``."""
    done = 0
    if scheduler is None:
        # one batch of every run: the threads take groups of lanes without waiting at the
        # end of each batch
        def on_row(row):
            nonlocal done
            cp.add(row)
            done += 1
            if progress:
                progress(done, samples)

        _run_batch(*args(range(samples)), **task, on_row=on_row)
    else:
        try:
            from distributed import Client, as_completed  # optional: adaug[cluster]
        except ImportError:
            raise DimensionError("--scheduler needs the Dask distributed package: pip install "
                                 "'adaug[cluster]'") from None
        with _connect(Client, scheduler) as client:
            futs = [client.submit(_run_batch, *args(job), pure=False, **task) for job in jobs]
            for fut in as_completed(futs):
                for row in fut.result():
                    cp.add(row)
                done += len(jobs[futs.index(fut)])
                if progress:
                    progress(done, samples)


#: seconds to wait for a Dask scheduler to answer before giving up
CONNECT_TIMEOUT = 10.0


def _connect(client_class, address: str):
    """A Dask client of ``address``, or a DimensionError saying why it cannot be reached."""
    if not isinstance(address, str) or "://" not in address:
        raise DimensionError(f"--scheduler {address!r}: give the scheduler's address as "
                             "tcp://host:port")
    try:
        return client_class(address, timeout=f"{CONNECT_TIMEOUT:g}s")
    except (OSError, TimeoutError) as exc:
        raise DimensionError(f"--scheduler {address}: no Dask scheduler answered within "
                             f"{CONNECT_TIMEOUT:g} s ({type(exc).__name__}: {exc}); start one "
                             "(dask scheduler) or check the address") from exc
    except ValueError as exc:  # an unknown protocol
        raise DimensionError(f"--scheduler {address}: {exc}; give tcp://host:port") from exc


def _run_batch(run_ids: list[int], factors: np.ndarray, seeds: list[int], *, case: str,
               scenario: str, mode: str, t_final, threads: int, names: list[str],
               faults: tuple[str, ...], lanes=None, on_row=None) -> list[dict]:
    """Rows of the runs ``run_ids`` (a batch; runs on any process or Dask worker)."""
    scn = get_scenario(case, scenario)
    run = {r.key: r for r in scn.runs}[mode]
    params = get_case(case).truth.parameters
    nominal = np.array([params[n].value for n in names])
    # build (or load) the loop and its lanes once, here
    _, sim = case_fault_simulator(case, run.variant, run.mode)
    signals = [k for k in METRIC_SIGNALS if k in sim.loop.record_slices()]
    pool, n_kept = RecordPool(), sim.record_rows(signals)[0].size
    t_end = scn.t_final if t_final is None else t_final
    N = sample_count(None, t_end, scn.t0, sim.loop.T)

    def group(js: range, emit) -> None:
        results = simulate_faults_group(
            case, scn, faults, [(seeds[j], dict(zip(names, nominal * factors[j], strict=True)))
                                for j in js],
            t_final=t_final, mode=run.mode, variant=run.variant, signals=signals,
            lanes=lanes, records=pool.get(len(js), (n_kept, N)))
        for j, res in zip(js, results, strict=True):
            emit(campaign_row(run_ids[j], names, factors[j], run_metrics(scn, res), res))

    return map_runs(group, len(run_ids), threads, on_row=on_row,
                    group=lane_count(sim, lanes))

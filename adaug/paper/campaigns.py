"""Monte-Carlo campaigns of the paper's scenarios: ``adaug montecarlo CASE SCENARIO``.

Each run is the scenario's run as ``adaug run`` simulates it (truth model, quantised encoders,
the faults asked for; :func:`adaug.paper.faults.simulate_faults`) with multiplicative factors
on truth-model parameters drawn per run (:func:`adaug.sim.montecarlo.draw_factors`), into the
same :class:`~adaug.sim.montecarlo.Campaign` table as :func:`adaug.sim.monte_carlo`.
"""

from __future__ import annotations

import logging
import threading
import time
from collections.abc import Callable
from contextlib import contextmanager, suppress

import numpy as np

from adaug import __version__
from adaug.errors import AdaugError, ClusterError, DimensionError, UnknownNameError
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
    digest,
    draw_factors,
    lane_count,
    map_runs,
    resumed_rows,
    spread_labels,
)


def run_campaign(case: str, scenario: str, *, samples: int, seed: int = 0,
                 spreads=(), faults=(), mode: str = "adaptive", workers: int = 1,
                 batch: int = 16, t_final: float | None = None,
                 scheduler: str | None = None,
                 progress: Callable[[int, int], None] | None = None, spec=(),
                 out=None, lanes: int | str | None = None, resume: bool = False) -> Campaign:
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
        its workers (each builds the loop from its disk cache); the table is the same. A
        scheduler that does not answer within :data:`CONNECT_TIMEOUT` s (or answers but not
        as Dask within :data:`CONNECT_TIMEOUT` + :data:`CONNECT_GRACE` s), that stops
        answering for :data:`HEARTBEAT_TIMEOUT` s, or a cluster without a worker for
        :data:`NO_WORKER_TIMEOUT` s ends the campaign with :class:`~adaug.errors.ClusterError`
        (one line), its finished runs in ``out``; distributed's own log is silenced meanwhile.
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
    resume : bool, default False
        Continue the campaign whose table is at ``out`` (:func:`adaug.sim.monte_carlo`):
        only its missing runs run, and the table is byte for byte the uninterrupted one's.
        The table's metadata must name the same campaign (case, scenario, mode, the
        design's loop, spreads, seed, horizon, faults, lanes, adaug version).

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
    ClusterError
        The Dask scheduler or every worker lost during the campaign (the finished runs are
        in ``out``; ``resume=True`` runs the rest).
    CampaignInterrupted
        Ctrl-C during the runs (a ``KeyboardInterrupt``; the finished runs are in ``out``).
    AdaugError
        ``resume`` with a table of another campaign at ``out``.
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
    # (Dask's submit has a keyword of its own called workers: pass the thread count as threads)
    task = dict(case=case, scenario=scenario, mode=mode, t_final=t_final, threads=workers,
                names=[s.name for s in spreads], faults=fault_labels, lanes=lanes)

    def args(job):
        job = list(job)
        return job, factors[job], [run_seeds[j] for j in job]

    if spec:
        T = CHOICES["simulation"]["T"].value
        probe = _run_batch(*args(range(1)), **task | {
            "t_final": scn.t0 + PROBE_SAMPLES * T, "threads": 1})
        check_columns(spec, list(probe[0]))

    run = runs[mode]
    sim = case_fault_simulator(case, run.variant, run.mode)[1]
    width = lane_count(sim, lanes)
    identity = {"adaug": __version__, "case": case, "scenario": scenario, "mode": mode,
                "design": digest(sim.loop.step.serialize()), "spreads": spread_labels(spreads),
                "seed": int(seed), "horizon": float(scn.t_final if t_final is None else t_final),
                "faults": list(fault_labels), "lanes": width}

    def make(rows: tuple[dict, ...]) -> Campaign:
        return Campaign(case, scenario, mode, seed, spreads, fault_labels, rows, width,
                        identity)

    kept = (resumed_rows(out, identity, samples, task["names"], factors) if resume
            else None)
    cp = TableCheckpoint(out, make, kept)
    missing = [j for j in range(samples) if j not in cp.rows]
    jobs = [missing[b0:b0 + batch] for b0 in range(0, len(missing), batch)]
    if progress and cp.rows:
        progress(len(cp.rows), samples)
    with cp.guard(samples):
        _run_jobs(jobs, args, task, scheduler, cp, progress, samples)
        cp.save()
    return cp.campaign()


def _run_jobs(jobs, args, task, scheduler, cp, progress, samples) -> None:
    """Run the batches here or on a Dask cluster, each finished row into ``cp``."""
    if scheduler is None:
        # one batch of every run: the threads take groups of lanes without waiting at the
        # end of each batch (the runs done already skipped, their lanes as the first time)
        def on_row(row):
            cp.add(row)
            if progress:
                progress(len(cp.rows), samples)

        if jobs:
            _run_batch(*args(range(samples)), **task, on_row=on_row, skip=frozenset(cp.rows))
        return
    try:
        from distributed import Client  # optional: adaug[cluster]
    except ImportError:
        raise DimensionError("--scheduler needs the Dask distributed package: pip install "
                             "'adaug[cluster]'") from None
    with quiet_distributed():
        client = _connect(Client, scheduler)
        try:
            _gather(client, scheduler, jobs, args, task, cp, progress, samples)
        finally:
            with suppress(Exception):
                client.close(timeout=2)


#: seconds to wait for a Dask scheduler to answer before giving up
CONNECT_TIMEOUT = 10.0

#: seconds more for a server that accepts the connection but does not speak Dask's
#: protocol (distributed's own timeout does not cover its handshake)
CONNECT_GRACE = 5.0

#: seconds the scheduler may leave a campaign's status request unanswered before it counts
#: as lost (asked once a second: the heartbeat)
HEARTBEAT_TIMEOUT = 10.0

#: seconds a campaign waits while the cluster has no worker before it gives up
NO_WORKER_TIMEOUT = 30.0

#: seconds between two looks at the campaign's batches
POLL = 0.2

#: the loggers of Dask and its event loop, silenced during a campaign: a lost scheduler or
#: worker is reported once, as one line, not as their tracebacks
_LOGGERS = ("distributed", "tornado", "asyncio")


@contextmanager
def quiet_distributed():
    """A context in which distributed (and its event loop) logs nothing."""
    # a disabled logger does not stop its children's records reaching its handlers, so every
    # logger of these packages that exists now is disabled, not only the top ones
    names = [n for n in logging.root.manager.loggerDict
             if any(n == p or n.startswith(p + ".") for p in _LOGGERS)]
    loggers = [logging.getLogger(n) for n in sorted(set(names) | set(_LOGGERS))]
    saved = [(g.level, g.propagate, g.disabled) for g in loggers]
    for g in loggers:
        g.disabled = True
    try:
        yield
    finally:
        for g, (level, propagate, disabled) in zip(loggers, saved, strict=True):
            g.setLevel(level)
            g.propagate, g.disabled = propagate, disabled


def _connect(client_class, address: str):
    """A Dask client of ``address``, or a DimensionError saying why it cannot be reached.

    The client is made in a thread of its own: distributed's timeout covers the connection,
    not the handshake, and a server that accepts but does not answer as Dask would keep the
    command waiting for ever; after :data:`CONNECT_TIMEOUT` + :data:`CONNECT_GRACE` s the
    thread is left behind (a daemon: it does not hold the process).
    """
    if not isinstance(address, str) or "://" not in address:
        raise DimensionError(f"--scheduler {address!r}: give the scheduler's address as "
                             "tcp://host:port")
    box: dict = {}

    def connect():
        try:
            box["client"] = client_class(address, timeout=f"{CONNECT_TIMEOUT:g}s")
        except BaseException as exc:  # noqa: BLE001  (reported by the caller's thread)
            box["error"] = exc

    thread = threading.Thread(target=connect, name="adaug-dask-connect", daemon=True)
    thread.start()
    thread.join(CONNECT_TIMEOUT + CONNECT_GRACE)
    if thread.is_alive():
        raise DimensionError(f"--scheduler {address}: a server accepts connections there but "
                             f"did not answer as a Dask scheduler within "
                             f"{CONNECT_TIMEOUT + CONNECT_GRACE:g} s; check the address and "
                             "port (dask scheduler prints its own)")
    exc = box.get("error")
    if exc is None:
        return box["client"]
    if isinstance(exc, ValueError):  # an unknown protocol
        raise DimensionError(f"--scheduler {address}: {exc}; give tcp://host:port") from exc
    if isinstance(exc, OSError | TimeoutError):
        raise DimensionError(f"--scheduler {address}: no Dask scheduler answered within "
                             f"{CONNECT_TIMEOUT:g} s ({type(exc).__name__}: {exc}); start one "
                             "(dask scheduler) or check the address") from exc
    if isinstance(exc, Exception | MemoryError):  # bytes that are not Dask's messages
        raise DimensionError(f"--scheduler {address}: the server there does not speak Dask's "
                             f"protocol ({type(exc).__name__} reading its answer); check the "
                             "address and port (dask scheduler prints its own)") from exc
    raise exc


def _lost(address: str, why: str, cp, samples: int) -> ClusterError:
    done = len(cp.rows)
    kept = (f"; the {done} finished runs are in {cp.path}, and the same command with "
            "--resume runs the rest" if cp.path is not None and done else "")
    return ClusterError(f"--scheduler {address}: {why}, after {done} of {samples} runs{kept}")


def _gather(client, address, jobs, args, task, cp, progress, samples) -> None:
    """Submit the batches and take their rows as they finish, watching the cluster: the
    scheduler must answer a status request (the number of workers) every second within
    :data:`HEARTBEAT_TIMEOUT` s, and have a worker at least every :data:`NO_WORKER_TIMEOUT`
    s."""
    pending = {client.submit(_run_batch, *args(job), pure=False, **task): job for job in jobs}
    alone_since, next_look = None, 0.0
    while pending:
        for fut in [f for f in pending if f.status != "pending"]:
            job = pending.pop(fut)
            if fut.status == "lost":  # its result died with a worker: run it again
                pending[client.submit(_run_batch, *args(job), pure=False, **task)] = job
                continue
            if fut.status == "error":
                exc = fut.exception()
                if isinstance(exc, AdaugError):
                    raise exc
                if type(exc).__name__ == "KilledWorker":
                    raise _lost(address, f"the workers running a batch died ({exc}); check "
                                "their memory and logs", cp, samples) from None
                fut.result()  # anything else: re-raised as it is (a bug to report)
            elif fut.status != "finished":  # cancelled with the scheduler
                raise _lost(address, f"the Dask scheduler dropped a batch ({fut.status}); "
                            "check that it still runs", cp, samples)
            try:
                rows = fut.result()
            except Exception as exc:  # noqa: BLE001  (a finished batch: fetching it failed)
                raise _lost(address, f"the connection to the Dask cluster broke while "
                            f"fetching a batch ({type(exc).__name__}); check that the "
                            "scheduler and its workers still run", cp, samples) from None
            for row in rows:
                cp.add(row)
            if progress:
                progress(len(cp.rows), samples)
        now = time.monotonic()
        if pending and now >= next_look:
            try:
                workers = client.nthreads(callback_timeout=HEARTBEAT_TIMEOUT)
            except Exception as exc:  # noqa: BLE001  (closed comm, timeout, cancelled call)
                raise _lost(address, f"the Dask scheduler stopped answering "
                            f"({type(exc).__name__}, {HEARTBEAT_TIMEOUT:g} s timeout); "
                            "restart it", cp, samples) from None
            now = time.monotonic()
            alone_since = None if workers else (alone_since or now)
            if alone_since is not None and now - alone_since > NO_WORKER_TIMEOUT:
                raise _lost(address, f"no Dask worker has been connected for "
                            f"{NO_WORKER_TIMEOUT:g} s; start workers (dask worker "
                            f"{address})", cp, samples)
            next_look = now + 1.0
        if pending:
            time.sleep(POLL)


def _run_batch(run_ids: list[int], factors: np.ndarray, seeds: list[int], *, case: str,
               scenario: str, mode: str, t_final, threads: int, names: list[str],
               faults: tuple[str, ...], lanes=None, on_row=None, skip=frozenset()
               ) -> list[dict]:
    """Rows of the runs ``run_ids`` (a batch; runs on any process or Dask worker), but those
    of ``skip`` (:func:`adaug.sim.montecarlo.map_runs`)."""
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
                    group=lane_count(sim, lanes),
                    skip=frozenset(j for j, r in enumerate(run_ids) if r in skip))

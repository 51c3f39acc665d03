"""Monte-Carlo campaigns: one scenario, many plants, the same fixed design.

Each run draws multiplicative factors for some truth-model parameters (``NAME=normal(m,s)``
or ``NAME=uniform(lo,hi)``), from a seed of its own (``SeedSequence(seed).spawn``), so the
table is identical whatever the batch size or number of threads. The design stays nominal:
a campaign measures the robustness of one controller. Runs are batched: the compiled chunk
function of the loop (plant parameters as an input) is mapped over ``batch`` runs with
CasADi's ``map(..., "thread", workers)``, and the batch advances chunk by chunk; the records
of a batch are reduced to the scenario's metrics and dropped, so memory does not grow with
the number of runs. With a Dask distributed scheduler the batches run on its workers instead
(``scheduler="tcp://..."``), with the same table.
"""

from __future__ import annotations

import csv
import io
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from adaug.errors import DimensionError, ParameterError, UnknownNameError
from adaug.sim.loop import Simulator, _first_violation, _resolve_bounds, _samples
from adaug.sim.result import SimResult

_SPREAD = re.compile(r"^\s*([A-Za-z_]\w*)\s*=\s*(normal|uniform)\(\s*([-+0-9.eE]+)\s*,"
                     r"\s*([-+0-9.eE]+)\s*\)\s*$")


@dataclass(frozen=True)
class Spread:
    """A multiplicative factor on one truth-model parameter: ``normal(m, s)``/``uniform(a, b)``."""

    name: str
    kind: str
    a: float
    b: float

    def __post_init__(self) -> None:
        if self.kind == "normal" and not self.b >= 0:
            raise ParameterError(f"{self.name}=normal({self.a}, {self.b}): the standard "
                                 "deviation must be >= 0")
        if self.kind == "uniform" and not self.a <= self.b:
            raise ParameterError(f"{self.name}=uniform({self.a}, {self.b}): need lo <= hi")

    def draw(self, rng: np.random.Generator) -> float:
        return float(rng.normal(self.a, self.b) if self.kind == "normal"
                     else rng.uniform(self.a, self.b))

    def __str__(self) -> str:
        return f"{self.name}={self.kind}({self.a:g},{self.b:g})"


def parse_spread(text: str) -> Spread:
    """``"J3=normal(1,0.05)"`` -> :class:`Spread` (a factor on the nominal value)."""
    m = _SPREAD.match(text)
    if not m:
        raise ParameterError(
            f"cannot read the parameter spread {text!r}; write NAME=normal(mean,std) or "
            "NAME=uniform(lo,hi), a factor on the nominal value, e.g. J3=normal(1,0.05)")
    return Spread(m.group(1), m.group(2), float(m.group(3)), float(m.group(4)))


@dataclass(frozen=True, eq=False)
class Campaign:
    """The table of a campaign: one row per run (factors, metrics, diverged)."""

    case: str
    scenario: str
    mode: str
    seed: int
    spreads: tuple[Spread, ...]
    rows: tuple[dict, ...] = field(default=())

    @property
    def columns(self) -> list[str]:
        cols: list[str] = []
        for r in self.rows:
            cols += [k for k in r if k not in cols]
        return cols

    def to_csv(self) -> str:
        out = io.StringIO()
        w = csv.DictWriter(out, fieldnames=self.columns)
        w.writeheader()
        for r in self.rows:
            w.writerow(r)
        return out.getvalue()

    def save(self, path: str | Path) -> Path:
        """Write the table as CSV (atomically)."""
        from adaug.io import write_atomic

        path = Path(path)
        write_atomic(path, self.to_csv())
        return path

    def summary(self, metric: str | None = None, worst: int = 3) -> dict:
        """Fraction of runs that stayed within bounds and the worst runs by ``metric``."""
        n = len(self.rows)
        ok = [r for r in self.rows if not r["diverged"]]
        metric = metric or next((k for k in ("rms_error_settled", "rms_y", "peak_abs_x")
                                 if self.rows and k in self.rows[0]), None)
        def key(r):
            return np.inf if r["diverged"] else float(r.get(metric, np.nan))

        worst_rows = sorted(self.rows, key=key, reverse=True)[:worst] if metric else []
        return {"case": self.case, "scenario": self.scenario, "mode": self.mode,
                "samples": n, "seed": self.seed, "spreads": [str(s) for s in self.spreads],
                "fraction_within_bounds": len(ok) / n if n else float("nan"),
                "metric": metric, "worst": [{k: r[k] for k in ("run", "diverged", metric)
                                             if k in r} for r in worst_rows]}


def run_campaign(case: str, scenario: str, *, samples: int, seed: int = 0,
                 spreads=(), mode: str = "adaptive", workers: int = 1, batch: int = 16,
                 t_final: float | None = None, chunk: int = 2000,
                 scheduler: str | None = None) -> Campaign:
    """Run ``samples`` perturbed copies of a scenario run (see the module docstring).

    Parameters
    ----------
    case, scenario : a built-in case and one of its scenarios (``adaug run`` names).
    samples : int
        Number of runs (>= 1).
    spreads : sequence of :class:`Spread` or ``"NAME=dist(a,b)"`` strings
        Factors on truth-model parameters (names as in ``adaug derive CASE``).
    mode : the run of the scenario to perturb (``adaptive``, ``linear``, ...).
    workers : int
        Threads of CasADi's map (results do not depend on it).
    batch : int
        Runs evaluated together (memory ~ batch x horizon x record width).
    scheduler : str, optional
        Address of a Dask distributed scheduler (``tcp://host:port``): the batches run on
        its workers (each builds the loop from its disk cache); the table is the same.

    Raises
    ------
    ParameterError
        Unknown parameter names, or a draw that makes a physical parameter negative.
    UnknownNameError
        Unknown case, scenario or mode.
    """
    from adaug.modeling.cases import get_case
    from adaug.sim.scenarios import get_scenario

    if not (isinstance(samples, int) and samples >= 1):
        raise DimensionError(f"samples must be a positive integer, got {samples!r}")
    if not (isinstance(workers, int) and workers >= 1):
        raise DimensionError(f"workers must be a positive integer, got {workers!r}")
    scn = get_scenario(case, scenario)
    runs = {r.key: r for r in scn.runs}
    if mode not in runs:
        raise UnknownNameError(f"scenario {case}/{scenario} has no run {mode!r}; it has "
                               f"{', '.join(runs)}")
    spreads = tuple(parse_spread(s) if isinstance(s, str) else s for s in spreads)
    truth = get_case(case).truth
    params = truth.parameters
    unknown = [s.name for s in spreads if s.name not in params]
    if unknown:
        raise ParameterError(f"unknown truth-model parameter(s) {', '.join(unknown)} for "
                             f"{case}; known: {', '.join(params)}")
    names = [p.name for p in params.items_]
    nominal = np.array([params[n].value for n in names])
    rngs = [np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(samples)]
    factors = np.ones((samples, len(names)))
    for i, rng in enumerate(rngs):
        for s in spreads:
            factors[i, names.index(s.name)] = s.draw(rng)
    P = nominal[None, :] * factors
    neg = [(i, names[j]) for i, j in zip(*np.nonzero(P < 0), strict=True)
           if params[names[j]].nonnegative]
    if neg:
        i, nm = neg[0]
        raise ParameterError(f"run {i} draws {nm} = {P[i, names.index(nm)]:.4g} < 0 "
                             f"(factor {factors[i, names.index(nm)]:.4g}); narrow the spread")
    spread_cols = [(f"factor_{s.name}", names.index(s.name)) for s in spreads]
    jobs = [(b0, min(batch, samples - b0)) for b0 in range(0, samples, batch)]
    # (Dask's submit has a keyword of its own called workers: pass the thread count as threads)
    task = dict(case=case, scenario=scenario, mode=mode, t_final=t_final, chunk=chunk,
                threads=workers, spread_cols=spread_cols)
    if scheduler is None:
        parts = [_run_batch(b0, factors[b0:b0 + B], P[b0:b0 + B], **task) for b0, B in jobs]
    else:
        try:
            from distributed import Client
        except ImportError:
            raise DimensionError("--scheduler needs the Dask distributed package: pip install "
                                 "'adaug[cluster]'") from None
        with Client(scheduler) as client:
            futs = [client.submit(_run_batch, b0, factors[b0:b0 + B], P[b0:b0 + B],
                                  pure=False, **task) for b0, B in jobs]
            parts = client.gather(futs)
    rows = [r for part in parts for r in part]
    return Campaign(case, scenario, mode, seed, spreads, tuple(rows))


def _run_batch(b0: int, factors: np.ndarray, P: np.ndarray, *, case: str, scenario: str,
               mode: str, t_final, chunk: int, threads: int, spread_cols) -> list[dict]:
    """Rows of runs ``b0 .. b0 + len(P) - 1`` (a batch; runs on any process or worker)."""
    from adaug.modeling.cases import get_case
    from adaug.sim.design_loop import design_closed_loop
    from adaug.sim.scenarios import get_scenario, run_metrics
    from adaug.synthesis.design import design_for_case

    scn = get_scenario(case, scenario)
    run = {r.key: r for r in scn.runs}[mode]
    design = design_for_case(case, run.variant)
    loop, sc = design_closed_loop(design, get_case(case).truth, run.mode,
                                  parameters_as_input=True)
    F = Simulator(loop, chunk=chunk).chunk_function
    T = loop.T
    t1 = scn.t_final if t_final is None else t_final
    N = int(np.floor((t1 - scn.t0) / T + 1e-9)) + 1
    t_all = scn.t0 + T * np.arange(N)
    YC = _samples(scn.controller_input, t_all, loop.n_yc, "y_c")
    D = _samples(lambda t: scn.disturbance(t)[:, None], t_all, loop.n_d, "d")
    labels = loop.row_labels()
    checks = _resolve_bounds(dict(scn.bounds), loop, labels)
    rows: list[dict] = []
    B = P.shape[0]
    M = F.map(B, "thread", min(threads, B)) if threads > 1 else F.map(B)
    # NumPy arrays wired to the mapped function (no copies): a CasADi (rows, cols)
    # matrix is column-major, i.e. a row-major (cols, rows) array
    args = [np.zeros((M.size2_in(i), M.size1_in(i))) for i in range(M.n_in())]
    outs = [np.zeros((M.size2_out(i), M.size1_out(i))) for i in range(M.n_out())]
    buf, evaluate = M.buffer()
    for i, a in enumerate(args):
        buf.set_arg(i, memoryview(a))
    for i, a in enumerate(outs):
        buf.set_res(i, memoryview(a))
    x_in, c_in, yc_in, d_in, p_in = args
    Xn, Cn, R = outs
    x_in[:] = np.asarray(scn.x0, dtype=float)[None, :]
    c_in[:] = sc.initial_state()[None, :]
    p_in[:] = P
    recs: list[list[np.ndarray]] = [[] for _ in range(B)]
    stopped = [None] * B
    for k0 in range(0, N, chunk):
        m = min(chunk, N - k0)
        yc = np.vstack([YC[k0:k0 + m], np.repeat(YC[k0 + m - 1:k0 + m], chunk - m, 0)])
        dd = np.vstack([D[k0:k0 + m], np.repeat(D[k0 + m - 1:k0 + m], chunk - m, 0)])
        yc_in[:] = np.tile(yc, (B, 1))
        d_in[:] = np.tile(dd, (B, 1))
        evaluate()
        if buf.ret() != 0:
            raise RuntimeError(f"evaluating {M.name()} failed (code {buf.ret()})")
        for j in range(B):
            if stopped[j] is not None:
                continue
            Rj = R[j * chunk:j * chunk + m].copy()
            first, row = _first_violation(Rj, checks)
            if first is not None:
                recs[j].append(Rj[:first + 1])
                stopped[j] = (k0 + first, labels[row])
            else:
                recs[j].append(Rj)
        last = [j * chunk + m - 1 for j in range(B)]
        x_in[:], c_in[:] = Xn[last], Cn[last]
        if all(s is not None for s in stopped):
            break
    for j in range(B):
        Rj = np.concatenate(recs[j], axis=0)
        signals = loop.split_records(Rj)
        meta = {"diverged": stopped[j] is not None}
        if stopped[j] is not None:
            meta.update(divergence_time=float(t_all[stopped[j][0]]),
                        divergence_signal=stopped[j][1])
        met = run_metrics(scn, SimResult(t_all[:Rj.shape[0]], signals, meta))
        row = {"run": b0 + j}
        row |= {col: float(factors[j, k]) for col, k in spread_cols}
        row |= {k: v for k, v in met.items() if np.isscalar(v)}
        row["diverged"] = bool(meta["diverged"])
        row["divergence_time"] = meta.get("divergence_time", "")
        rows.append(row)
    return rows

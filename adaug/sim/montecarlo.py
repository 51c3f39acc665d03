"""Monte-Carlo campaigns: one scenario, many plants, the same fixed design.

Each run draws multiplicative factors for some truth-model parameters (``NAME=normal(m,s)``
or ``NAME=uniform(lo,hi)``) and the seed of its fault sequences (sensor noise, jitter) from a
seed sequence of its own (``SeedSequence(seed).spawn``), so the table is identical whatever
the batch size, the number of threads or of Dask workers. The design stays nominal: a campaign
measures the robustness of one controller. A run is one compiled loop with the plant
parameters as an input (:mod:`adaug.sim.sensors`), reduced to its metrics at once, so memory
does not grow with the number of runs. :func:`monte_carlo` runs a design and a plant;
:func:`adaug.paper.run_campaign` the paper's scenarios, into the same :class:`Campaign`.

On one machine the runs of a batch go to a pool of threads: the compiled loop
(:mod:`adaug.sim.native`) runs without the GIL, so the threads use all cores, and only the
metrics of a run hold the GIL. (This replaces CasADi's ``map(..., "thread")`` of the chunked
``mapaccum`` function: one run of it costs 1.5 to 2.2 times the native loop's, see
:mod:`adaug.sim.native`.) With a Dask distributed scheduler the batches run on its workers
instead (``scheduler="tcp://..."``).
"""

from __future__ import annotations

import csv
import hashlib
import importlib.util
import io
import json
import math
import re
import signal
import threading
import time
from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor, as_completed
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from adaug import __version__
from adaug.errors import AdaugError, DimensionError, ExportError, ParameterError
from adaug.io import require_memory, to_jsonable, write_atomic
from adaug.sim.design_loop import divergence_bounds
from adaug.sim.lanes import lane_width
from adaug.sim.sensors import (
    design_gains,
    fault_inputs,
    fault_loop,
    fault_state,
    parameter_vector,
)

_SPREAD = re.compile(r"^\s*([A-Za-z_]\w*)\s*=\s*(normal|uniform)\(\s*([^,()]*?)\s*,"
                     r"\s*([^,()]*?)\s*\)\s*$")


def _number(text: str, what: str, *, allow_inf: bool = False) -> float:
    """``float(text)``, or a :class:`ParameterError` naming ``what`` (finite unless
    ``allow_inf``; NaN never)."""
    try:
        v = float(text)
    except ValueError:
        v = None
    if v is None or math.isnan(v) or (math.isinf(v) and not allow_inf):
        raise ParameterError(f"cannot read {what}: {text!r} is not a "
                             f"{'' if allow_inf else 'finite '}number")
    return v


@dataclass(frozen=True)
class Spread:
    """A multiplicative factor on one truth-model parameter: ``normal(m, s)``/``uniform(a, b)``.

    Written ``NAME=normal(m,s)`` or ``NAME=uniform(lo,hi)`` (:func:`parse_spread`); a run's
    parameter value is the nominal value times the drawn factor.

    Parameters
    ----------
    name : str
        The parameter's name (a name of the plant's ``parameters``).
    kind : {"normal", "uniform"}
        The distribution of the factor.
    a : float
        Mean (normal) or lower bound (uniform) of the factor.
    b : float
        Standard deviation (normal, >= 0) or upper bound (uniform, >= ``a``) of the factor.

    Raises
    ------
    ParameterError
        A negative standard deviation, or ``a > b`` for a uniform factor.
    """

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
        """One factor drawn from the distribution.

        Parameters
        ----------
        rng : numpy.random.Generator
            The generator to draw from (one value).

        Returns
        -------
        float
            The factor (dimensionless).
        """
        return float(rng.normal(self.a, self.b) if self.kind == "normal"
                     else rng.uniform(self.a, self.b))

    def __str__(self) -> str:
        return f"{self.name}={self.kind}({self.a:g},{self.b:g})"


def parse_spread(text: str) -> Spread:
    """``"J3=normal(1,0.05)"`` -> :class:`Spread` (a factor on the nominal value).

    Parameters
    ----------
    text : str
        ``NAME=normal(mean,std)`` or ``NAME=uniform(lo,hi)``; spaces around the parts are
        allowed.

    Returns
    -------
    Spread
        The factor on the parameter ``NAME``.

    Raises
    ------
    ParameterError
        The text has another form, or the distribution's numbers are not allowed.
    """
    m = _SPREAD.match(text)
    if not m:
        raise ParameterError(
            f"cannot read the parameter spread {text!r}; write NAME=normal(mean,std) or "
            "NAME=uniform(lo,hi), a factor on the nominal value, e.g. J3=normal(1,0.05)")
    return Spread(m.group(1), m.group(2), _number(m.group(3), f"the parameter spread {text!r}"),
                  _number(m.group(4), f"the parameter spread {text!r}"))


def parquet_available() -> bool:
    """Whether :meth:`Campaign.save` can write Parquet (pyarrow is installed).

    Returns
    -------
    bool
        True when the module ``pyarrow`` can be found (it is not imported).
    """
    return importlib.util.find_spec("pyarrow") is not None


def require_parquet() -> None:
    """Raise :class:`ExportError` (naming the extra to install) unless Parquet can be written."""
    if not parquet_available():
        raise ExportError("writing Parquet needs pyarrow: pip install 'adaug[parquet]', or "
                          "save the table as .csv")


@dataclass(frozen=True, eq=False)
class Campaign:
    """The table of a campaign: one row per run (factors, metrics, diverged).

    Made by :func:`monte_carlo` and :func:`adaug.paper.run_campaign`; a row is a dict with
    ``run``, ``factor_<name>`` per spread parameter, the scalar metrics,
    ``diverged`` and ``divergence_time`` (s, None when the run did not diverge).

    Parameters
    ----------
    case : str
        The case or plant the runs simulate.
    scenario : str
        The scenario's name (``"custom"`` for :func:`monte_carlo`).
    mode : str
        The controller's mode (:data:`adaug.sim.MODES`).
    seed : int
        The seed of the campaign's ``numpy.random.SeedSequence``.
    spreads : tuple of Spread
        The factors drawn per run.
    faults : tuple of str, default ()
        Labels of the sensor and actuator faults of every run (e.g. ``"noise_std=0.001"``).
    rows : tuple of dict, default ()
        One row per run.
    lanes : int, default 1
        The SIMD lane width the runs went through (:func:`adaug.sim.lanes.lane_width`; 1:
        the scalar path): a row is reproduced bit for bit by the same seed and width.
    identity : mapping, optional
        What makes the campaign's rows what they are (:func:`monte_carlo` and
        :func:`adaug.paper.run_campaign` set it: design, spreads, seed, horizon, lanes, adaug
        version, ...); saved in the table's metadata with its :attr:`fingerprint`, so that
        ``resume=True`` continues only a table of the same campaign.

    Examples
    --------
    A table of three runs, one of which diverged:

    >>> from adaug.sim import Campaign, parse_spread
    >>> rows = ({"run": 0, "factor_m": 0.9, "rms_error": 0.002, "diverged": False},
    ...         {"run": 1, "factor_m": 1.2, "rms_error": 0.011, "diverged": False},
    ...         {"run": 2, "factor_m": 2.9, "rms_error": float("nan"), "diverged": True})
    >>> camp = Campaign("cart", "custom", "adaptive", 0, (parse_spread("m=uniform(0.5,3)"),),
    ...                 rows=rows)
    >>> camp.columns
    ['run', 'factor_m', 'rms_error', 'diverged']
    >>> s = camp.summary(spec=["rms_error<=0.005"])
    >>> round(s["fraction_within_bounds"], 3), round(s["fraction_meeting_spec"], 3)
    (0.667, 0.333)
    >>> [r["run"] for r in s["worst"]]              # a diverged run is the worst
    [2, 1, 0]
    >>> camp.to_csv().splitlines()[:2]
    ['run,factor_m,rms_error,diverged', '0,0.9,0.002,False']
    """

    case: str
    scenario: str
    mode: str
    seed: int
    spreads: tuple[Spread, ...]
    faults: tuple[str, ...] = ()
    rows: tuple[dict, ...] = field(default=())
    lanes: int = 1
    identity: dict | None = None

    @property
    def fingerprint(self) -> str | None:
        """16 hex digits of the SHA-256 of :attr:`identity` (None without one)."""
        return None if self.identity is None else fingerprint(self.identity)

    def metadata(self) -> dict[str, str]:
        """The table's metadata: the settings, and the campaign's identity and fingerprint.

        Returns
        -------
        dict of str to str
            ``adaug.case``, ``adaug.scenario``, ``adaug.mode``, ``adaug.seed``,
            ``adaug.spreads``, ``adaug.faults``, ``adaug.lanes``, and with an
            :attr:`identity` ``adaug.fingerprint`` and ``adaug.campaign`` (its JSON).
        """
        meta = {"case": self.case, "scenario": self.scenario, "mode": self.mode,
                "seed": str(self.seed), "spreads": ";".join(map(str, self.spreads)),
                "faults": ";".join(self.faults), "lanes": str(self.lanes)}
        if self.identity is not None:
            meta |= {"fingerprint": self.fingerprint,
                     "campaign": json.dumps(self.identity, sort_keys=True)}
        return {f"adaug.{k}": v for k, v in meta.items()}

    @property
    def columns(self) -> list[str]:
        """The column names: every key of the rows, in the order they first appear."""
        cols: list[str] = []
        for r in self.rows:
            cols += [k for k in r if k not in cols]
        return cols

    def to_json(self) -> dict:
        """The settings and the rows (``nan`` as null).

        Returns
        -------
        dict
            ``case``, ``scenario``, ``mode``, ``seed``, ``spreads`` (as text), ``faults``,
            ``lanes`` and ``rows``, JSON-serialisable (:func:`adaug.io.to_jsonable`).
        """
        return to_jsonable({"case": self.case, "scenario": self.scenario, "mode": self.mode,
                            "seed": self.seed, "spreads": [str(s) for s in self.spreads],
                            "faults": list(self.faults), "lanes": self.lanes,
                            "rows": list(self.rows)})

    def to_pandas(self):
        """The table as a ``pandas.DataFrame`` (one row per run).

        Returns
        -------
        pandas.DataFrame
            One row per run, the columns of :attr:`columns`.

        Raises
        ------
        ExportError
            pandas is not installed (``pip install pandas``).
        """
        try:
            import pandas as pd  # optional: not a dependency of adaug
        except ImportError:
            raise ExportError("Campaign.to_pandas needs pandas: pip install pandas (or use "
                              "to_csv / to_parquet_bytes)") from None
        return pd.DataFrame(list(self.rows), columns=self.columns)

    def to_csv(self) -> str:
        """The table as CSV text (an empty field where a value is missing).

        Returns
        -------
        str
            A header line of :attr:`columns`, then one line per run (``csv`` module defaults:
            ``\\r\\n`` line ends).
        """
        out = io.StringIO()
        w = csv.DictWriter(out, fieldnames=self.columns)
        w.writeheader()
        for r in self.rows:
            w.writerow(r)
        return out.getvalue()

    def to_parquet_bytes(self) -> bytes:
        """The table as a Parquet file (pyarrow); the campaign's settings in its metadata.

        Returns
        -------
        bytes
            The Parquet file; its schema metadata is :meth:`metadata`. A column without any
            value is written as float64.

        Raises
        ------
        ExportError
            pyarrow is not installed (``pip install 'adaug[parquet]'``).
        """
        require_parquet()
        try:
            import pyarrow as pa  # optional: adaug[parquet]
            import pyarrow.parquet as pq
        except ImportError:  # found but not importable
            raise ExportError("writing Parquet needs a working pyarrow: pip install "
                              "'adaug[parquet]', or save the table as .csv") from None
        cols = self.columns
        table = pa.Table.from_pylist([{c: r.get(c) for c in cols} for r in self.rows])
        # a column with no value in any row (divergence_time when no run diverged) is a
        # number column all the same, so that tables of several campaigns concatenate
        for i, f in enumerate(table.schema):
            if pa.types.is_null(f.type):
                table = table.set_column(i, f.name, table.column(i).cast(pa.float64()))
        table = table.replace_schema_metadata(self.metadata())
        sink = pa.BufferOutputStream()
        pq.write_table(table, sink)
        return sink.getvalue().to_pybytes()

    def save(self, path: str | Path) -> Path:
        """Write the table (atomically): Parquet for a ``.parquet`` path, else CSV.

        A CSV file has no room for metadata: :meth:`metadata` goes to the JSON file beside it,
        ``<table>-metadata.json`` (:func:`metadata_path`, the W3C convention for tabular
        data), written before the table.

        Parameters
        ----------
        path : path
            The file; ``.parquet`` (any case) writes :meth:`to_parquet_bytes`, any other
            suffix :meth:`to_csv`.

        Returns
        -------
        pathlib.Path
            The written file.

        Raises
        ------
        ExportError
            A ``.parquet`` path without pyarrow.
        """
        path = Path(path)
        if path.suffix.lower() == ".parquet":
            write_atomic(path, self.to_parquet_bytes())
        else:
            side, meta = metadata_path(path), json.dumps(self.metadata(), indent=1) + "\n"
            try:
                same = side.read_text() == meta
            except (OSError, UnicodeDecodeError):
                same = False
            if not same:  # written once per campaign, not at every checkpoint
                write_atomic(side, meta)
            write_atomic(path, self.to_csv())
        return path

    def summary(self, metric: str | None = None, worst: int = 3, spec=()) -> dict:
        """Fraction of runs within bounds, and meeting ``spec``, and the worst by ``metric``.

        Parameters
        ----------
        metric : str, optional
            Column that ranks the runs (default ``rms_error``, else ``rms_y``); a diverged run is
            worst, a run without a value best.
        worst : int
            How many of the worst runs to list.
        spec : sequence of :class:`Spec` or ``"METRIC<=VALUE"`` strings
            The specification: a run meets it when it stayed within bounds and every
            condition holds (a missing or NaN value does not).

        Returns
        -------
        dict
            The settings (``case``, ``scenario``, ``mode``, ``samples``, ``seed``,
            ``spreads``, ``faults``, ``lanes``), ``fraction_within_bounds`` (runs that did
            not diverge), ``spec`` and ``fraction_meeting_spec`` (NaN for an empty table),
            ``metric`` and ``worst``: the ``worst`` rows, worst first, as ``run``,
            ``diverged`` and the metric.

        Raises
        ------
        ParameterError
            A spec or ``metric`` names no column of the table.
        """
        n = len(self.rows)
        specs = check_columns(spec, self.columns, metric)
        cols = self.columns
        ok = [r for r in self.rows if not r["diverged"]]
        meets = [r for r in ok if all(x.holds(r) for x in specs)]
        metric = metric or next((k for k in ("rms_error", "rms_y")
                                 if k in cols), None)

        def key(r):
            v = float(r.get(metric) if r.get(metric) is not None else np.nan)
            return (bool(r["diverged"]), -np.inf if np.isnan(v) else v)

        worst_rows = sorted(self.rows, key=key, reverse=True)[:worst] if metric else []
        return {"case": self.case, "scenario": self.scenario, "mode": self.mode,
                "samples": n, "seed": self.seed, "spreads": [str(s) for s in self.spreads],
                "faults": list(self.faults), "lanes": self.lanes,
                "fraction_within_bounds": len(ok) / n if n else float("nan"),
                "spec": [str(x) for x in specs],
                "fraction_meeting_spec": len(meets) / n if n else float("nan"),
                "metric": metric, "worst": [{k: r[k] for k in ("run", "diverged", metric)
                                             if k in r} for r in worst_rows]}


_SPEC = re.compile(r"^\s*([A-Za-z_]\w*)\s*(<=|>=|<|>)\s*([^<>=\s]+)\s*$")
_OPS = {"<=": np.less_equal, ">=": np.greater_equal, "<": np.less, ">": np.greater}


@dataclass(frozen=True)
class Spec:
    """One condition of a campaign's specification: ``metric op value`` (e.g. ``rms_u<=0.5``)."""

    metric: str
    op: str
    value: float

    def holds(self, row: dict) -> bool:
        v = row.get(self.metric)
        if not isinstance(v, int | float | np.floating) or isinstance(v, bool):
            return False
        return bool(_OPS[self.op](float(v), self.value))

    def __str__(self) -> str:
        return f"{self.metric}{self.op}{self.value:g}"


def check_columns(spec, columns: Sequence[str], metric: str | None = None) -> tuple[Spec, ...]:
    """The conditions of ``spec``, checked to name columns of a campaign's table.

    Parameters
    ----------
    spec : sequence of Spec or str
        Conditions (``"METRIC<=VALUE"``).
    columns : sequence of str
        The table's columns (:attr:`Campaign.columns`, or a probe run's row).
    metric : str, optional
        A ranking column to check too.

    Returns
    -------
    tuple of Spec
        The parsed conditions.

    Raises
    ------
    ParameterError
        A condition that cannot be read, or a name that is not a column.
    """
    specs = tuple(parse_spec(x) if isinstance(x, str) else x for x in spec)
    unknown = [x.metric for x in specs if x.metric not in columns]
    if metric is not None and metric not in columns:
        unknown.append(metric)
    if unknown:
        raise ParameterError(f"no column {', '.join(map(repr, unknown))} in the table; it "
                             f"has {', '.join(columns)}")
    return specs


def parse_spec(text: str) -> Spec:
    """``"rms_error<=0.005"`` -> :class:`Spec` (a metric column, <=, >=, <, >).

    Parameters
    ----------
    text : str
        ``METRIC<=VALUE`` (or ``>=``, ``<``, ``>``); ``VALUE`` a number or ``inf``.

    Returns
    -------
    Spec
        The condition; whether the metric is a column is checked by :meth:`Campaign.summary`.

    Raises
    ------
    ParameterError
        The text has another form (or is not a string).
    """
    m = _SPEC.match(text) if isinstance(text, str) else None
    if not m:
        raise ParameterError(f"cannot read the specification {text!r}; write METRIC<=VALUE "
                             "(or >=, <, >) with a metric column of the table, e.g. "
                             "rms_error<=0.005")
    return Spec(m.group(1), m.group(2), _number(m.group(3), f"the specification {text!r}",
                                                allow_inf=True))


def campaign_row(run: int, names: list[str], factors: np.ndarray, metrics: dict, res) -> dict:
    """One row of a table: the run, its factors, its scalar metrics, whether it diverged (and
    when; None when it did not)."""
    row = {"run": run} | {f"factor_{n}": float(f) for n, f in zip(names, factors, strict=True)}
    row |= {k: v for k, v in metrics.items() if np.isscalar(v)}
    row["diverged"] = bool(res.diverged)
    row["divergence_time"] = res.metadata.get("divergence_time")
    return row


def map_runs(fn: Callable[[range, Callable[[dict], None]], None], n: int, threads: int,
             on_row: Callable[[dict], None] | None = None, group: int = 1,
             skip=frozenset()) -> list[dict]:
    """The rows of runs ``0 .. n-1``: ``fn(runs, emit)`` for groups of ``group`` consecutive
    runs (a group of SIMD lanes, :meth:`adaug.sim.Simulator.run_group`) on ``threads``
    threads; ``fn`` calls ``emit(row)`` for each run's row as soon as it is made.

    The compiled loops run without the GIL, so the threads run them in parallel; the groups
    are fixed by the run numbers, so the rows do not depend on ``threads``. ``on_row(row)``
    is called for each emitted row, one call at a time (under a lock), so that a failure in
    the middle of a group keeps the rows made before it. On an exception or Ctrl-C the groups
    not started are cancelled (the ones running finish) before it propagates.

    ``skip`` holds runs already done (a resumed campaign): a group of skipped runs only is
    not run; a group with some is run whole, in the same lanes as the first time, and only
    the rows of the runs not skipped are emitted.

    Returns
    -------
    list of dict
        The rows of the runs not skipped, in run order.
    """
    groups = [range(g0, min(g0 + group, n)) for g0 in range(0, n, group)]
    groups = [g for g in groups if not all(j in skip for j in g)]
    rows: dict[int, dict] = {}
    lock = threading.Lock()

    def emit(row: dict) -> None:
        with lock:
            key = row["run"] if "run" in row else len(rows)
            if key in skip:
                return
            rows[key] = row
            if on_row:
                on_row(row)

    if threads == 1 or len(groups) <= 1:
        for g in groups:
            fn(g, emit)
    else:
        pool = ThreadPoolExecutor(max_workers=min(threads, len(groups)))
        futs = [pool.submit(fn, g, emit) for g in groups]
        try:
            for fut in as_completed(futs):
                fut.result()
        except BaseException:
            pool.shutdown(wait=True, cancel_futures=True)
            raise
        pool.shutdown()
    return [rows[k] for k in sorted(rows)]


class RecordPool:
    """Record arrays reused from group to group, one set per thread.

    A campaign reduces each run to its metrics before the thread simulates the next group,
    so the records of a group can be written where the previous group's were: a run then
    writes into memory already mapped instead of a new ``(N, n_r)`` array, whose first touch
    costs a page fault per 4 KiB.
    """

    def __init__(self):
        self._local = threading.local()

    def get(self, count: int, shape: tuple[int, int]) -> list[np.ndarray]:
        """``count`` float64 arrays of ``shape`` owned by the calling thread (contents
        undefined); the same memory on the next call with the same shape.

        The arrays are read-only to NumPy (the compiled loop writes them through their
        address), so that the results built on them share their memory instead of copying
        it (:class:`adaug.sim.SimResult` copies what can be written): such a result is valid
        until the thread's next group.
        """
        have = getattr(self._local, "arrays", [])
        if not have or have[0].shape != shape or len(have) < count:
            have = [np.empty(shape) for _ in range(max(count, len(have)))]
            for a in have:
                a.setflags(write=False)
            self._local.arrays = have
        return have[:count]


class CampaignInterrupted(KeyboardInterrupt):
    """Ctrl-C (or a signal the command line handles alike, SIGTERM or SIGHUP) during a
    campaign: the finished runs are on disk (when it was given ``out``).

    Parameters
    ----------
    done : int
        Runs finished.
    total : int
        Runs asked for.
    path : pathlib.Path or None
        The table of the finished runs.
    signum : int, default ``signal.SIGINT``
        The signal that interrupted it (the command's exit status is 128 + ``signum``).
    """

    def __init__(self, done: int, total: int, path: Path | None,
                 signum: int = signal.SIGINT):
        where = (f"; the {done} finished runs are in {path}" if path is not None and done
                 else "")
        how = "" if signum == signal.SIGINT else f" by {signal.Signals(signum).name}"
        super().__init__(f"interrupted{how} after {done} of {total} runs{where}")
        self.done, self.total, self.path, self.signum = done, total, path, signum


#: the longest time (s) between two writes of a campaign's table while it runs
CHECKPOINT_INTERVAL = 1.0


def metadata_path(path: str | Path) -> Path:
    """The metadata file of a CSV table: ``<table>-metadata.json`` beside it.

    Parameters
    ----------
    path : path
        The table (``.csv``).

    Returns
    -------
    pathlib.Path
        ``path`` with ``-metadata.json`` appended to its name (the location the W3C's
        metadata vocabulary for tabular data looks at first).
    """
    path = Path(path)
    return path.with_name(path.name + "-metadata.json")


def fingerprint(identity: dict) -> str:
    """16 hex digits of the SHA-256 of a campaign's identity (canonical JSON).

    Parameters
    ----------
    identity : dict
        JSON-serialisable (:attr:`Campaign.identity`).

    Returns
    -------
    str
        The fingerprint.
    """
    text = json.dumps(to_jsonable(identity), sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def digest(*parts) -> str:
    """16 hex digits of the SHA-256 of arrays, numbers, text or mappings (a campaign's inputs,
    a loop's serialised step): equal for equal values, in any process.

    Parameters
    ----------
    *parts : array_like, number, str, mapping or None
        Arrays and numbers by their float64 bytes and shape, mappings by their sorted
        items' text, anything else by its text.

    Returns
    -------
    str
        The digest.
    """
    h = hashlib.sha256()
    for part in parts:
        if isinstance(part, np.ndarray | float | int) and not isinstance(part, bool):
            a = np.asarray(part, dtype=float)
            h.update(repr(a.shape).encode() + np.ascontiguousarray(a).tobytes())
        elif isinstance(part, dict):
            h.update(repr(sorted((str(k), repr(v)) for k, v in part.items())).encode())
        else:
            h.update(str(part).encode())
        h.update(b"\0")
    return h.hexdigest()[:16]


#: the parts of a campaign's identity, in the order a mismatch is reported, and their names
IDENTITY_PARTS = {"adaug": "the adaug version", "case": "the case or plant",
                  "scenario": "the scenario", "mode": "the mode",
                  "spreads": "the spreads (--param)", "seed": "the seed (--seed)",
                  "horizon": "the horizon, s (--t-final)", "faults": "the faults (--fault)",
                  "lanes": "the SIMD lane width (--lanes)",
                  "design": "the design and plant (the fingerprint of their loop)",
                  "inputs": "the command, disturbance, initial state, bounds and sensors"}


def _cell(text: str):
    """A CSV field back as the value :meth:`Campaign.to_csv` wrote (``repr`` of a float,
    ``True``/``False``, empty for None), so that the table is written again byte for byte."""
    if text == "":
        return None
    if text in ("True", "False"):
        return text == "True"
    if re.fullmatch(r"-?\d+", text):
        return int(text)
    try:
        return float(text)
    except ValueError:
        return text


def read_table(path: str | Path) -> tuple[list[dict], dict | None]:
    """The rows and the identity of a campaign's table (``.csv`` or ``.parquet``).

    Parameters
    ----------
    path : path
        A table written by :meth:`Campaign.save`.

    Returns
    -------
    tuple of (list of dict, dict or None)
        The rows as :meth:`Campaign.save` wrote them, and :attr:`Campaign.identity` from the
        table's metadata (None when it has none).

    Raises
    ------
    AdaugError
        The table or its metadata cannot be read.
    ExportError
        A ``.parquet`` table without pyarrow.
    """
    path = Path(path)
    try:
        if path.suffix.lower() == ".parquet":
            require_parquet()
            import pyarrow.parquet as pq  # optional: adaug[parquet]

            table = pq.read_table(path)
            meta = {k.decode(): v.decode() for k, v in (table.schema.metadata or {}).items()}
            rows = table.to_pylist()
        else:
            side = metadata_path(path)
            meta = json.loads(side.read_text()) if side.exists() else {}
            with path.open(newline="") as fh:
                rows = [{k: _cell(v) for k, v in r.items()} for r in csv.DictReader(fh)]
        identity = json.loads(meta["adaug.campaign"]) if "adaug.campaign" in meta else None
    except ExportError:
        raise
    except Exception as exc:  # noqa: BLE001  (OSError, bad JSON or CSV, pyarrow's errors)
        raise AdaugError(f"cannot read the campaign table {path} ({type(exc).__name__}: "
                         f"{exc}); run without --resume to start the campaign over") from exc
    return rows, identity


def discard_table(path: str | Path | None) -> None:
    """Remove a table and its metadata file before a campaign starts over in their place.

    The metadata is written before the table (:meth:`Campaign.save`), so a table found
    beside metadata was then written by that metadata's campaign.

    Parameters
    ----------
    path : path or None
        The table (nothing happens for None or a missing file).
    """
    if path is None:
        return
    for p in (Path(path), metadata_path(path)):
        try:
            if p.is_file() or p.is_symlink():
                p.unlink()
        except OSError:  # not removable: the first save says why
            pass


#: what a refused resume says to do
_AGAIN = ("run without --resume to start it over (the table is replaced), or choose "
          "another --out")


def resumed_rows(path: str | Path | None, identity: dict, samples: int, names: Sequence[str],
                 factors: np.ndarray) -> dict[int, dict]:
    """The finished rows of the campaign ``identity`` in the table at ``path`` (to resume it).

    Parameters
    ----------
    path : path or None
        The campaign's table; no file there: no rows (the campaign starts).
    identity : dict
        The campaign's :attr:`Campaign.identity`; the table's must be the same.
    samples : int
        The runs asked for.
    names : sequence of str
        The spread parameters (the table's ``factor_<name>`` columns).
    factors : numpy.ndarray, shape (samples, len(names))
        The factors of every run: a row's must be its run's.

    Returns
    -------
    dict of int to dict
        The rows by run.

    Raises
    ------
    AdaugError
        No ``path``; a table of another campaign (naming what differs), without a
        campaign's metadata, with a run outside ``0 .. samples-1`` or twice, or whose
        factors are not its run's.
    """
    if path is None:
        raise AdaugError("resume: name the table to continue (out=, --out)")
    path = Path(path)
    if not path.exists():
        return {}
    rows, theirs = read_table(path)
    if theirs is None:
        missing = (f" ({metadata_path(path).name} is missing)"
                   if path.suffix.lower() != ".parquet" else "")
        raise AdaugError(f"--resume: {path} has no campaign metadata{missing}; {_AGAIN}")
    for k, what in IDENTITY_PARTS.items():
        a, b = theirs.get(k), to_jsonable(identity.get(k))
        if a != b:
            def show(v):
                return (", ".join(map(str, v)) or "none") if isinstance(v, list) else str(v)
            raise AdaugError(f"--resume: {path} is the table of another campaign: {what} is "
                             f"{show(a)} there, {show(b)} here; {_AGAIN}")
    out: dict[int, dict] = {}
    for r in rows:
        j = r.get("run")
        if isinstance(j, bool) or not isinstance(j, int) or not 0 <= j < samples or j in out:
            raise AdaugError(f"--resume: {path} has a row of run {j!r}, not one of 0 .. "
                             f"{samples - 1} once each (--samples {samples}); {_AGAIN}")
        for i, n in enumerate(names):
            if r.get(f"factor_{n}") != float(factors[j, i]):
                raise AdaugError(f"--resume: {path}: run {j} has factor_{n} = "
                                 f"{r.get(f'factor_{n}')!r}, its draw is "
                                 f"{float(factors[j, i])!r} (an edited table); {_AGAIN}")
        out[j] = r
    return out


class TableCheckpoint:
    """The rows of a running campaign, written to ``path`` as they finish (at most every
    :data:`CHECKPOINT_INTERVAL` s, in run order, atomically) so that an interruption or a
    failure keeps every finished run.

    ``rows`` are the finished rows of a resumed campaign (:func:`resumed_rows`); without
    them the table at ``path`` and its metadata are removed first (:func:`discard_table`).
    """

    def __init__(self, path, make: Callable[[tuple[dict, ...]], Campaign],
                 rows: dict[int, dict] | None = None):
        self.path = None if path is None else Path(path)
        self.make, self.rows, self._last = make, dict(rows or {}), 0.0
        if rows is None:
            discard_table(self.path)

    def add(self, row: dict) -> None:
        """Record a finished run's row, and write the table when it is due."""
        self.rows[row["run"]] = row
        if self.path is not None and time.monotonic() - self._last > CHECKPOINT_INTERVAL:
            self.save()

    def campaign(self) -> Campaign:
        """The campaign of the rows so far, in run order."""
        return self.make(tuple(self.rows[k] for k in sorted(self.rows)))

    def save(self) -> Path | None:
        """Write the table now (when there is a path and a row)."""
        if self.path is None or not self.rows:
            return None
        self._last = time.monotonic()
        return self.campaign().save(self.path)

    @contextmanager
    def guard(self, total: int):
        """A context that writes the table on the way out of an exception (Ctrl-C becomes
        :class:`CampaignInterrupted`)."""
        try:
            yield self
        except BaseException as exc:
            try:
                path = self.save()
            except Exception:  # noqa: BLE001  (the original error matters more)
                path = None
            if isinstance(exc, KeyboardInterrupt) and not isinstance(exc, CampaignInterrupted):
                raise CampaignInterrupted(len(self.rows), total, path,
                                          getattr(exc, "signum", signal.SIGINT)) from exc
            raise


def lane_count(sim, lanes: int | str | None = None) -> int:
    """Runs per group of a campaign on ``sim`` with ``lanes`` (:meth:`Simulator.lanes_of`):
    the lane width, 1 without lanes."""
    loop = sim.lanes_of(lanes)
    return 1 if loop is None else loop.width


#: samples of the probe run that finds a campaign's columns before its runs
PROBE_SAMPLES = 10

#: memory of one run's share of a campaign (its row, seed sequence and factors), bytes:
#: tracemalloc measures 1.94 kB per run for a row of 16 columns and its SeedSequence child
#: (2026-12-16), rounded up
ROW_BYTES = 3000


def draw_factors(plant, spreads, samples: int, seed: int):
    """``(spreads, factors (samples, len(spreads)), run seeds)``, checked against ``plant``.

    Run ``i`` draws its factors and its fault seed from child ``i`` of
    ``SeedSequence(seed)``, so a run does not depend on how the runs are batched.
    """
    if isinstance(seed, bool) or not (isinstance(seed, int | np.integer) and seed >= 0):
        raise DimensionError(f"the seed must be an integer >= 0, got {seed!r}")
    spreads = tuple(parse_spread(x) if isinstance(x, str) else x for x in spreads)
    params = plant.parameters
    unknown = [x.name for x in spreads if x.name not in params]
    if unknown:
        raise ParameterError(f"unknown parameter(s) {', '.join(unknown)} of {plant.name}; "
                             f"known: {', '.join(params)}")
    twice = sorted({x.name for x in spreads if [y.name for y in spreads].count(x.name) > 1})
    if twice:
        raise ParameterError(f"parameter(s) {', '.join(twice)} spread more than once; give "
                             "one distribution per parameter")
    require_memory(ROW_BYTES * samples, f"a campaign of {samples} runs",
                   "use fewer --samples (or split the campaign by seed)")
    children = np.random.SeedSequence(seed).spawn(samples)
    factors = np.ones((samples, len(spreads)))
    for i, child in enumerate(children):
        rng = np.random.default_rng(child)
        factors[i] = [x.draw(rng) for x in spreads]
    run_seeds = [int(child.generate_state(1)[0]) for child in children]
    values = np.array([params[x.name].value for x in spreads]) * factors
    for j, x in enumerate(spreads):
        par, v = params[x.name], values[:, j]
        for applies, bad, what in ((par.positive, v <= 0, "<= 0"),
                                   (par.nonnegative, v < 0, "< 0")):
            if applies and bad.any():
                i = int(np.argmax(bad))
                raise ParameterError(f"run {i} draws {x.name} = {v[i]:.4g} {what} "
                                     f"(factor {factors[i, j]:.4g}); narrow the spread")
    return spreads, factors, run_seeds


# ------------------------------------------------------------------ a user's design
def _per_output(v, p: int, what: str) -> np.ndarray | None:
    """``v`` (a number or one value per measured output) as shape ``(p,)``, or None."""
    if v is None:
        return None
    a = np.asarray(v, dtype=float).reshape(-1)
    if a.size == 1:
        a = np.repeat(a, p)
    if a.size != p or not np.all(np.isfinite(a)) or np.any(a < 0):
        raise ParameterError(f"{what}: expected one finite value >= 0 per measured output "
                             f"({p}), found {np.asarray(v).tolist()!r}")
    return a


#: the signals :func:`design_metrics` reads
DESIGN_METRIC_SIGNALS = ("y", "y_l", "u", "u_ad")

#: the metric columns every campaign table has (:func:`monte_carlo` over the whole run, the
#: paper's scenarios over their settled windows, :func:`adaug.paper.run_campaign`)
METRICS = ("rms_error", "peak_error", "rms_u", "peak_u", "peak_u_ad")


def design_metrics(res) -> dict:
    """The default metrics of a run of a design (first measured output), :data:`METRICS`.

    Parameters
    ----------
    res : SimResult
        A run of a design's loop (signals ``y``, ``y_l``, ``u``, ``u_ad``).

    Returns
    -------
    dict of str to float
        ``rms_error`` and ``peak_error``: RMS and peak of ``y - y_l`` over every sample (the
        plant against its reference model, unit of the regulated output); ``rms_u``,
        ``peak_u`` and ``peak_u_ad`` (unit of the plant input); all NaN when the run
        diverged.
    """
    if res.diverged:
        return dict.fromkeys(("rms_error", "peak_error", "rms_u", "peak_u", "peak_u_ad"),
                             float("nan"))
    y = np.asarray(res["y"]).reshape(len(res.t), -1)[:, 0]
    e = y - np.asarray(res["y_l"]).reshape(len(res.t), -1)[:, 0]
    u, u_ad = np.asarray(res["u"]), np.asarray(res["u_ad"])
    return {"rms_error": float(np.sqrt(np.mean(e ** 2))), "peak_error": float(np.abs(e).max()),
            "rms_u": float(np.sqrt(np.mean(u ** 2))), "peak_u": float(np.abs(u).max()),
            "peak_u_ad": float(np.abs(u_ad).max())}


def monte_carlo(design, plant, *, samples: int, t_final: float, spreads=(), y_c=0.0,
                d=0.0, x0=None, bounds=None, noise_std=None, quanta=None,
                mode: str = "adaptive", seed: int = 0, workers: int = 1,
                metrics: Callable | None = None, name: str | None = None,
                progress: Callable[[int, int], None] | None = None, spec=(),
                out: str | Path | None = None, scenario: str = "custom",
                signals: Sequence[str] | None = None,
                lanes: int | str | None = None, resume: bool = False) -> Campaign:
    """A campaign of a user's design: ``plant`` with spread parameters under ``design``.

    Every run simulates ``plant`` with its spread parameters (nominal value times the run's
    factors) under the same nominal design, behind the sensor model of
    :mod:`adaug.sim.sensors` (noise, quantisation), from 0 to ``t_final``, and keeps only its
    metrics. Run ``i`` draws its factors and its noise from child ``i`` of
    ``numpy.random.SeedSequence(seed)``: the table does not depend on ``workers``.

    Parameters
    ----------
    design : AugmentedDesign
        The (fixed, nominal) design.
    plant : SymbolicPlant
        The plant the runs simulate (its truth model); its parameters are spread.
    samples : int
        Number of runs (>= 1).
    t_final : float
        Last sample time, s (runs start at 0).
    spreads : sequence of :class:`Spread` or ``"NAME=dist(a,b)"``, default ()
        Factors on parameters of ``plant`` (names of ``plant.parameters``).
    y_c : float or callable ``t (N,) -> (N,)``, default 0
        Command of the regulated output.
    d : float or callable ``t -> (N,)`` or ``(N, n_d)``, default 0
        Disturbance input(s) of the plant.
    x0 : array_like, shape (n,), optional
        Initial plant state of every run (default the origin).
    bounds : mapping, optional
        Divergence bounds ``{name: b}`` or ``{name: (lo, hi)}`` by signal, state or output
        name, replacing the defaults of the signals they name (:func:`adaug.sim.simulate_design`;
        the defaults, :func:`adaug.sim.divergence_bounds` of the nominal plant: the regulated
        output within twice the reference model's envelope on the command). A run that leaves
        them or becomes non-finite stops there and is marked ``diverged``; a diverged run
        meets no specification (:meth:`Campaign.summary`).
    noise_std : float or array_like (p,), optional
        Standard deviation of white sensor noise on each measured output, in the output's
        unit (the paper's campaigns give noise in encoder quanta, ``faults=["noise=1"]``); a
        new realisation per run, from the run's seed.
    quanta : array_like (p,), optional
        Encoder quantum of each measured output (its unit).
    mode : {"adaptive", "nn-frozen", "linear", "open"}, default "adaptive"
        The controller's mode (see :func:`adaug.sim.controller_function`).
    seed : int, default 0
        Seed of the campaign's seed sequence.
    workers : int, default 1
        Threads that run the compiled loops in parallel.
    metrics : callable ``SimResult -> dict``, optional
        Default :func:`design_metrics`; its scalar values become the row's columns. The
        result it gets is valid only during the call (its memory is reused by the next
        runs): keep numbers, not arrays.
    name : str, optional
        Name in the table's metadata (default the plant's).
    progress : callable ``(done, samples) -> None``, optional
        Called after each run with the number of runs done.
    spec : sequence of Spec or ``"METRIC<=VALUE"``, default ()
        Conditions the caller will summarise with (:meth:`Campaign.summary`): checked to name
        columns of the table before the runs, on a probe run of a few samples.
    out : path, optional
        Where the table is written while the runs finish (:class:`TableCheckpoint`) and at
        the end (``.csv`` or ``.parquet``): an interrupted or failed campaign keeps its
        finished runs there.
    scenario : str, default "custom"
        The scenario's name in the table's metadata.
    signals : sequence of str, optional
        The recorded signals ``metrics`` reads (names of the loop's ``record_layout``); the
        runs write only these (:meth:`adaug.sim.Simulator.run_group`). Default: those of
        :func:`design_metrics` with the default metrics, every signal with your own.
    lanes : int or str, optional
        Runs per SIMD group (:func:`adaug.sim.lanes.lane_width`: default ``$ADAUG_LANES``,
        else the widest this machine runs, 8 with AVX-512; 1: the scalar path, each run
        exactly as :meth:`adaug.sim.Simulator.run` gives it). A run's row depends on the
        width only through the last-ulp differences of the vector libm, never on
        ``workers``.
    resume : bool, default False
        Continue the campaign whose table is at ``out``: its rows are kept and only the
        missing runs are run, so that the table is the one an uninterrupted campaign
        writes, byte for byte. The table must be of the same campaign (its metadata's
        :attr:`Campaign.identity`: the loop of the design and plant, the inputs, spreads,
        seed, horizon, lanes and adaug version); no table at ``out``: the campaign starts.
        Without ``resume`` a table at ``out`` is replaced.

    Returns
    -------
    Campaign
        One row per run: factors, metrics, diverged.

    Raises
    ------
    ParameterError
        Unknown parameter names, a negative draw, a wrong number of noise or quanta values,
        or a bound that names no signal of the run or whose value is not a positive finite
        number or a finite pair ``lo < hi``.
    DimensionError
        ``samples`` or ``workers`` not a positive integer, or the plant measures another
        number of outputs than the design reads.
    CampaignInterrupted
        Ctrl-C during the runs (a ``KeyboardInterrupt``; the finished runs are in ``out``).
    UnknownNameError
        ``mode`` is not one of :data:`adaug.sim.MODES`.
    AdaugError
        ``resume`` with a table of another campaign at ``out`` (naming what differs), or
        without ``out``.

    Examples
    --------
    A cart ``m x'' = F`` of nominal mass 2 kg, its model, and eight runs with the mass
    between 0.8 and 1.25 times the nominal one:

    >>> import sympy as sp
    >>> from adaug.modeling import (LinearNormalForm, Parameter, ParameterSet,
    ...                             from_mechanical, linearize)
    >>> from adaug.sim import monte_carlo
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
    >>> camp = monte_carlo(design, plant, samples=8, t_final=5.0, y_c=0.5,
    ...                    spreads=["m=uniform(0.8,1.25)"])
    >>> len(camp.rows), camp.columns[:3]
    (8, ['run', 'factor_m', 'rms_error'])
    >>> all(0.8 <= r["factor_m"] <= 1.25 for r in camp.rows)
    True

    With the mass at its nominal value the plant is the design's model, the loop follows
    the reference model exactly and the tracking error ``y - y_l`` is zero to rounding:

    >>> nominal = monte_carlo(design, plant, samples=2, t_final=5.0, y_c=0.5,
    ...                       spreads=["m=uniform(1,1)"])
    >>> [bool(r["rms_error"] < 1e-9) for r in nominal.rows]
    [True, True]
    """
    for nm, v in (("samples", samples), ("workers", workers)):
        if isinstance(v, bool) or not (isinstance(v, int) and v >= 1):
            raise DimensionError(f"{nm} must be a positive integer, got {v!r}")
    lane_width(lanes)  # a width this machine cannot run: refused before any run
    spreads, factors, run_seeds = draw_factors(plant, spreads, samples, seed)
    sc, sim = fault_loop(design, plant, mode)
    p, T, nd = sc.design.reference.p, sc.T, len(plant.disturbances)
    noise_std, q = (_per_output(v, p, what) for v, what in ((noise_std, "noise_std"),
                                                             (quanta, "quanta")))
    N = int(np.floor(t_final / T + 1e-9)) + 1
    t = T * np.arange(N)
    cmd = np.broadcast_to(y_c(t) if callable(y_c) else np.asarray(y_c, dtype=float), (N,))
    D = (np.reshape(d(t) if callable(d) else np.broadcast_to(np.asarray(d, float), (N, nd)),
                    (N, nd)) if nd else np.zeros((N, 0)))
    x0 = np.zeros(plant.n) if x0 is None else np.asarray(x0, dtype=float)
    bounds = divergence_bounds(design, plant, t_final=(N - 1) * T, y_c=cmd, d=D, x0=x0,
                               mode=mode, bounds=bounds)
    c0 = fault_state(sc, plant, x0)
    names = [x.name for x in spreads]
    nominal = np.array([plant.parameters[n].value for n in names])
    metrics = metrics or design_metrics
    done = [0]

    gains, gate = design_gains(sc), np.ones(N)
    if signals is None and metrics is design_metrics:
        signals = DESIGN_METRIC_SIGNALS
    pool, n_kept = RecordPool(), sim.record_rows(signals)[0].size

    def run_args(j: int) -> dict:
        rng = np.random.default_rng(run_seeds[j])
        W = fault_inputs(cmd, gate, p, gains=gains, quanta=q,
                         noise=None if noise_std is None
                         else rng.standard_normal((N, p)) * noise_std)
        pv = parameter_vector(plant, dict(zip(names, nominal * factors[j], strict=True)))
        return dict(x0=x0, c0=c0, n_samples=N, y_c=W, d=D, p=pv if pv.size else None,
                    bounds=bounds, on_divergence="record")

    def group(js: range, emit: Callable[[dict], None]) -> None:
        results = sim.run_group([run_args(j) for j in js], signals=signals, lanes=lanes,
                                records=pool.get(len(js), (n_kept, N)))
        for j, res in zip(js, results, strict=True):
            emit(campaign_row(j, names, factors[j], metrics(res), res))

    def on_row(row: dict) -> None:  # one call at a time (map_runs)
        cp.add(row)
        done[0] = len(cp.rows)
        if progress:
            progress(done[0], samples)

    if spec:
        n0 = min(N, PROBE_SAMPLES)
        W0 = fault_inputs(cmd[:n0], gate[:n0], p, gains=gains, quanta=q, noise=None)
        pv0 = parameter_vector(plant, dict(zip(names, nominal, strict=True)))
        probe = sim.run(x0, c0=c0, n_samples=n0, y_c=W0, d=D[:n0],
                        p=pv0 if pv0.size else None, bounds=bounds, on_divergence="record")
        check_columns(spec, list(campaign_row(0, names, factors[0], metrics(probe), probe)))
    labels = tuple(f"{what}={','.join(f'{x:g}' for x in v)}"
                   for what, v in (("noise_std", noise_std), ("quanta", q)) if v is not None)

    width = lane_count(sim, lanes)
    identity = {"adaug": __version__, "case": name or plant.name, "scenario": scenario,
                "mode": mode, "design": digest(sim.loop.step.serialize()),
                "inputs": digest(gains, cmd, D, x0, c0, dict(bounds), noise_std, q),
                "spreads": spread_labels(spreads), "seed": int(seed),
                "horizon": float((N - 1) * T), "faults": list(labels), "lanes": width}

    def make(rows: tuple[dict, ...]) -> Campaign:
        return Campaign(name or plant.name, scenario, mode, seed, spreads, labels, rows,
                        width, identity)

    kept = resumed_rows(out, identity, samples, names, factors) if resume else None
    cp = TableCheckpoint(out, make, kept)
    if progress and cp.rows:
        progress(len(cp.rows), samples)
    with cp.guard(samples):
        map_runs(group, samples, workers, on_row=on_row, group=width, skip=frozenset(cp.rows))
        cp.save()
    return cp.campaign()


def spread_labels(spreads) -> list[str]:
    """The spreads as text with every digit (a campaign's identity: ``str`` of a
    :class:`Spread` rounds its numbers to six digits)."""
    return [f"{x.name}={x.kind}({x.a!r},{x.b!r})" for x in spreads]

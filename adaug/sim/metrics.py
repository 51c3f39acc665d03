"""Metrics of a simulation run: RMS, peaks, steady-state errors over windows.

Every metric is a plain float in SI units (rad, m, V, s) computed from a
:class:`~adaug.sim.result.SimResult`; windows "after the transient" are boolean masks over the
run's sample times (see :func:`level_windows`). A metric over an empty window (a run that
diverged before the window) is ``nan`` (``None`` in JSON, :func:`adaug.io.to_jsonable`).
"""

from __future__ import annotations

import math

import numpy as np

from adaug.sim.result import SimResult


def first_column(res: SimResult, name: str) -> np.ndarray:
    """Signal ``name`` as (N,), its first column when it has several."""
    a = np.asarray(res[name])
    return a if a.ndim == 1 else a[:, 0]


def column(res: SimResult, name: str, i: int) -> np.ndarray:
    a = np.asarray(res[name])
    return a if a.ndim == 1 else a[:, i]


def _rms(a: np.ndarray) -> float:
    return float(np.sqrt(np.mean(a**2))) if a.size else math.nan


def _peak(a: np.ndarray) -> float:
    if not a.size:
        return math.nan
    # max |a| = max(max a, -min a) exactly, without the array of |a|; NaN propagates;
    # + 0.0 turns the -0.0 of an all-zero signal into |a|'s +0.0
    hi, lo = a.max(), a.min()
    return math.nan if np.isnan(hi) else float(max(hi, -lo)) + 0.0


def level_windows(t: np.ndarray, t0: float, period: float, settled_fraction: float,
                  end_window: float) -> tuple[np.ndarray, list[np.ndarray]]:
    """Windows of a square wave of ``period`` starting at ``t0``.

    Returns
    -------
    settled : ndarray of bool
        Samples in the last ``settled_fraction`` of every level.
    ends : list of ndarray of bool
        Per complete level (within ``t``), the samples of its last ``end_window`` seconds.
    """
    half = period / 2
    phase = (t - t0) % half
    settled = phase >= (1 - settled_fraction) * half
    ends = []
    n_levels = int(math.floor((t[-1] - t0) / half + 1e-9)) if t.size else 0
    for k in range(n_levels):
        hi = t0 + (k + 1) * half
        m = (t > hi - end_window) & (t <= hi)
        if m.any():
            ends.append(m)
    return settled, ends


def tracking_error(res: SimResult) -> np.ndarray:
    """``y - y_l`` of the first output, shape (N,), in the output's unit."""
    return first_column(res, "y") - first_column(res, "y_l")


def tracking_metrics(res: SimResult, settled: np.ndarray, ends,
                     error: np.ndarray | None = None) -> dict:
    """``y - y_l`` after the transient: RMS, peak, steady-state error (worst level end).

    ``ends``: per level, its end window as a boolean mask over the samples or as a
    ``slice`` of them (the same numbers; a slice is read without a pass over a mask).
    ``error``: :func:`tracking_error` of ``res`` when the caller has it already."""
    n = len(res)
    e = tracking_error(res) if error is None else error
    settled_e = e[settled[:n]]
    # a level counts when the run covers its whole end window (nothing of it after sample n)
    level_errors = [float(np.mean(e[m])) if isinstance(m, slice) else float(np.mean(e[m[:n]]))
                    for m in ends
                    if (m.stop <= n if isinstance(m, slice) else not m[n:].any())]
    ss = max((abs(v) for v in level_errors), default=math.nan)
    return {"rms_error": _rms(settled_e), "peak_error": _peak(settled_e),
            "steady_state_error": ss, "level_end_errors": level_errors}


def common_metrics(res: SimResult, window: np.ndarray) -> dict:
    """Control effort, output RMS and peaks over ``window``; the divergence time."""
    n = len(res)
    w = window[:n]
    u = np.asarray(res["u"])
    out = {"rms_u": _rms(u[w]), "peak_u": _peak(u[w]),
           "peak_u_ad": _peak(np.asarray(res["u_ad"])[w]) if "u_ad" in res.signals else math.nan,
           "rms_y": _rms(first_column(res, "y")[w]),
           "divergence_time": float(res.metadata["divergence_time"]) if res.diverged
           else math.nan}
    for name in ("u_nn", "u_dc"):
        if name in res.signals:
            out[f"peak_{name}"] = _peak(np.asarray(res[name])[w])
    return out


def cart_metrics(res: SimResult, window: np.ndarray) -> dict:
    """Peak ``|x|``, ``|theta|`` and ``|x - y_l|`` over ``window``."""
    n = len(res)
    w = window[:n]
    x, th = column(res, "y", 0), column(res, "y", 1)
    xl = column(res, "y_l", 0)
    ex = (x - xl)[w]
    return {"peak_x": _peak(x[w]), "peak_theta": _peak(th[w]),
            "peak_x_error": _peak(ex), "rms_x_error": _rms(ex)}


def window_complete(res: SimResult, window: np.ndarray) -> bool:
    """True when the run reached the end of ``window`` (did not stop inside or before it)."""
    # no sample of the window at or after the run's end; any() stops at the first True
    return bool(window.any()) and not bool(window[len(res):].any())


def dominant_frequency(res: SimResult, window: np.ndarray,
                       error: np.ndarray | None = None) -> float:
    """Frequency (rad/s) of the largest spectral line of ``y - y_l`` over ``window``
    (``error``: :func:`tracking_error` of ``res`` when the caller has it already)."""
    n = len(res)
    e = (tracking_error(res) if error is None else error)[window[:n]]
    if e.size < 16:
        return math.nan
    T = float(res.metadata.get("T", res.t[1] - res.t[0]))
    spec = np.abs(np.fft.rfft(e - e.mean()))
    f = np.fft.rfftfreq(e.size, T)
    return float(2 * math.pi * f[1 + int(np.argmax(spec[1:]))])


# ------------------------------------------------------------------ design diagnostics

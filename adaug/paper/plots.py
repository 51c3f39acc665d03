"""Figures of the scenarios (matplotlib, without pyplot; PNG and SVG).

What the figures show and why:

* **Panels.** Per measured output (a disk: its angle; the cart: ``x`` and ``theta``; angles
  in degrees) a panel of the compared runs and, above it, when some runs leave their scale, a
  smaller panel of those at their own scale: the open loop of the disturbance scenarios (about
  300 deg), the runs that diverge (the cart's). Under the regulated output of a run with a
  command (the disks' tracking, the cart's square wave) a panel of ``y - y_l``, the measured
  output minus each run's reference-model output: every claim of the paper is about that
  error. Under the disturbance of (35) and the cart's regulation ``y_c = y_l = 0``, so
  ``y - y_l`` is the output itself and no panel repeats it.
* **Axis limits** of a compared panel come from the compared curves: the closed-loop runs that
  stay within their bounds over the scenario's claims window (up to the NN's switch-off, else
  the horizon), with ``y_l`` and ``y_c``. A run that diverges after the window (the cart with
  the NN switched off) is on both panels: it sets the compared limits with its samples up to
  the window's end, and is drawn faint and clipped after it, its divergence marked by a cross
  on the axis edge (and on the full-scale panel at its value); the legend gives every
  divergence time.
* **Styles** are one (colour, dash, width) per mode. Modes whose curves coincide (the NN frozen
  at its initial weights and the linear controller alone; the NN and its first-order model)
  are drawn as a wide pale band or a solid line with the other mode's thin dashes (and, on a
  solid line, hollow markers) on top, so both stay visible.
* **The command** is drawn as the zero-order hold the controller applies: ``y_c[k]`` over
  ``[t_k, t_k+1)``. The horizons end on a level switch (40 s = two periods of the disks'
  square wave, 7.8 + 100 s for the cart), so the last sample's ``y_c`` already is the next
  level, which acts only after the horizon; it is drawn as a single open marker at the horizon
  (not as a 20 deg vertical line in the last millisecond, which no output could follow).
* **The cart's runs** start when its controller does (``t0 = 7.8`` s, the paper's time axis;
  before that the paper holds the pendulum by hand, and nothing is simulated). The axis starts
  at 0 s like the paper's, the unsimulated span shaded, the controller's start and the NN's
  switch-off marked.
* **Legends** sit below the axes, outside the data.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from adaug.sim.metrics import column

#: (colour, dash, width, zorder) per run key. The wide pale band of the linear controller is
#: drawn under the thin dashes of the NN frozen (which may coincide with it), the adaptive run
#: solid under the thin dash-dots of the NN's first-order model (the same); y_l (thin, black,
#: zorder 6) stays readable on every curve.
_STYLE = {
    "open": ("C2", (0, (1, 1.5)), 1.3, 2),
    "linear": ("C1", "-", 3.2, 2),
    "linear-high-bandwidth": ("C3", (0, (7, 2)), 1.4, 3),
    "linear-integral": ("C6", (0, (1, 1.2)), 1.6, 3),
    "nn-frozen": ("C4", (0, (4, 2.5)), 1.1, 4),
    "adaptive": ("C0", "-", 1.7, 4),
    "nn-linearised": ("C5", (0, (6, 2, 1.5, 2)), 1.2, 5),
    "adaptive-no-u_dc": ("C9", (0, (2, 1, 2, 1, 6, 1)), 1.2, 5),
}
#: markers of the modes whose curve may lie on another's solid line (the NN's first-order model
#: on the adaptive run): hollow, about 40 per run evenly in time (not along the path, which
#: crowds them on a fast oscillation), so the mode shows where its dashes alone would merge
#: into the line under them
_MARKER = {"nn-linearised": dict(marker="^", ms=4.5, mfc="white", mew=1.0)}
_MARKS_PER_RUN = 40
#: the reference-model output and the command
_REF = ("k", (0, (3, 2)), 0.9, 6)
_CMD = ("0.45", "-", 0.9, 1)
#: further run keys (a run a scenario gains later): colours no mode above uses, each pair
#: distinct, given in the figure's order of runs
_SPARE = [("C7", (0, (2, 2)), 1.2, 3), ("C8", (0, (8, 2)), 1.2, 3), ("C7", (0, (5, 1)), 1.2, 3),
          ("C8", (0, (1, 3)), 1.2, 3)]
#: fraction of the compared curves' span added above and below them
_PAD = 0.06


def _styles(keys) -> dict[str, tuple]:
    """A (colour, dash, width, zorder) per run key: :data:`_STYLE`, else a spare one."""
    spare = iter(_SPARE)
    return {k: _STYLE[k] if k in _STYLE else next(spare, ("C7", "-", 1.0, 3)) for k in keys}


def plot_scenario(sr, path: str | Path) -> Path:
    """Draw a :class:`~adaug.paper.ScenarioResult` and save it as PNG and SVG.

    Parameters
    ----------
    sr : ScenarioResult
        The runs of a scenario (:func:`~adaug.paper.run_scenario`).
    path : str or Path
        The PNG file to write (its directory is created when missing); the SVG is written
        beside it, ``path`` with the suffix ``.svg``.

    Returns
    -------
    pathlib.Path
        ``path``, the PNG (the SVG is ``path.with_suffix(".svg")``).
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig = scenario_figure(sr)
    fig.savefig(path, dpi=110)
    fig.savefig(path.with_suffix(".svg"))
    return path


def _window_end(scn, t_last: float) -> float:
    """End of the claims window, s: the NN's switch-off, else the last sample drawn."""
    return scn.gate_off if scn.gate_off is not None else t_last


def _divergence_time(res) -> float:
    return float(res.metadata.get("divergence_time", res.t[-1])) if res.diverged else math.inf


def _limits(curves) -> tuple[float, float] | None:
    """Axis limits around the finite values of ``curves`` (a list of arrays), padded."""
    vals = [c[np.isfinite(c)] for c in curves]
    vals = [v for v in vals if v.size]
    if not vals:
        return None
    lo, hi = min(float(v.min()) for v in vals), max(float(v.max()) for v in vals)
    span = hi - lo
    pad = _PAD * span if span > 0 else max(abs(hi), 1.0) * _PAD
    return lo - pad, hi + pad


def _roles(runs: dict, is_open: dict, w_end: float) -> dict[str, set]:
    """Where each run is drawn: ``"overview"`` (its own scale) and/or ``"compared"``.

    The open loop and a run that diverges before the claims window's end leave the compared
    scale: overview only. A run that diverges after it (the cart with the NN switched off):
    both, so the compared panel shows its window and the overview its divergence. The others:
    compared only. When no closed loop stays bounded over the window, every closed loop is
    compared (there is nothing else to set the scale)."""
    roles = {}
    for k, r in runs.items():
        t_div = _divergence_time(r)
        roles[k] = ({"overview"} if is_open[k] or t_div < w_end
                    else {"overview", "compared"} if r.diverged else {"compared"})
    if not any("compared" in v for v in roles.values()):
        roles = {k: {"overview"} if is_open[k] else {"overview", "compared"} for k in runs}
    return roles


def _panels(cart: bool, tracking: bool, overview: bool, only_open: bool) -> list[dict]:
    """The panels of a figure, top to bottom: what each draws and in which unit."""
    deg = 180 / math.pi
    outputs = [(0, 1.0, "x [m]"), (1, deg, "theta [deg]")] if cart else [
        (0, deg, "angle [deg]")]
    out = []
    for i, scale, ylabel in outputs:
        if overview:
            note = "open loop" if only_open else "full scale"
            out.append(dict(kind="overview", i=i, scale=scale, ylabel=f"{ylabel}\n({note})",
                            height=1.3))
        out.append(dict(kind="output", i=i, scale=scale, ylabel=ylabel, height=2.3))
        if tracking and i == 0:
            err = "x - y_l [m]" if cart else "y - y_l [deg]"
            out.append(dict(kind="error", i=i, scale=scale, ylabel=err, height=1.5))
    return out


def scenario_figure(sr):
    """The figure of :func:`plot_scenario` (what it shows and why: the module docstring).

    Built without pyplot, so it neither changes the session's backend nor joins pyplot's
    figure list (a notebook shows it with ``display(fig)``).

    Parameters
    ----------
    sr : ScenarioResult
        The runs of a scenario (:func:`~adaug.paper.run_scenario`).

    Returns
    -------
    matplotlib.figure.Figure
        Panels sharing the time axis (s), per measured output (the cart: ``x`` in m and
        ``theta`` in deg; a disk: its angle in deg): the runs off the compared scale at their
        own (the open loop, runs that diverge) when there are any; the compared runs with the
        command ``y_c`` and the reference-model output ``y_l`` where they are not zero; with a
        command, ``y - y_l`` of every compared run under the regulated output. The NN's
        switch-off and the cart's controller start are marked; one legend below the axes.
    """
    from matplotlib.figure import Figure  # matplotlib is imported only to draw

    scn = sr.scenario
    runs = dict(sr.results)
    ref = max(runs.values(), key=len)  # y_l, y_c over the whole horizon
    y_c = column(ref, "y_c", 0)
    is_open = {k: r.metadata.get("mode", k) == "open" for k, r in runs.items()}
    styles = _styles(runs)
    t_last = max(float(r.t[-1]) for r in runs.values())
    w_end = _window_end(scn, t_last)
    roles = _roles(runs, is_open, w_end)
    in_overview = [k for k, v in roles.items() if "overview" in v]
    panels = _panels(scn.case == "cart-pendulum", bool(np.any(y_c != 0)), bool(in_overview),
                     all(is_open[k] for k in in_overview))

    fig = Figure(figsize=(9, sum(p["height"] for p in panels) + 1.5), layout="constrained")
    axes = _axes(fig, panels)
    handles: dict[str, object] = {}
    for ax, p in zip(axes, panels, strict=True):
        _draw_panel(ax, p, runs, ref, y_c, styles, roles, w_end, handles)
        ax.set_ylabel(p["ylabel"])
        ax.grid(True, lw=0.3)
    _mark_times(axes, scn, ref, t_last)
    axes[-1].set_xlabel("t [s]")
    fig.suptitle(f"{scn.case} / {scn.name} ({scn.figure} of the paper, truth model)",
                 fontsize=10)
    fig.legend(list(handles.values()), list(handles), loc="outside lower center", ncol=2,
               fontsize=8, frameon=False)
    return fig


def _axes(fig, panels: list[dict]) -> list:
    """The panels' axes, top to bottom, sharing the time axis.

    The regulated output's panel is created first, so ``fig.axes[0]`` is it whether or not a
    full-scale panel sits above it (what callers and notebooks read as "the" output axis)."""
    grid = fig.add_gridspec(len(panels), 1, height_ratios=[p["height"] for p in panels])
    first = next(k for k, p in enumerate(panels) if p["kind"] == "output")
    axes = [None] * len(panels)
    axes[first] = fig.add_subplot(grid[first, 0])
    for k in range(len(panels)):
        if axes[k] is None:
            axes[k] = fig.add_subplot(grid[k, 0], sharex=axes[first])
    for ax in axes[:-1]:
        ax.tick_params(labelbottom=False)
    return axes


def _markers(key: str, n: int) -> dict:
    """The marker keywords of a run's line (:data:`_MARKER`), spaced over its ``n`` samples."""
    if key not in _MARKER:
        return {}
    step = max(1, n // _MARKS_PER_RUN)
    return dict(_MARKER[key], markevery=(step // 2, step))


def _run_label(key: str, res) -> str:
    label = res.metadata.get("label") or key
    return label + (f" (diverged at {_divergence_time(res):.1f} s)" if res.diverged else "")


def _draw_panel(ax, p: dict, runs: dict, ref, y_c, styles: dict, roles: dict,
                w_end: float, handles: dict) -> None:
    """Draw one panel's runs (and y_l, y_c) and set its y-limits from the compared curves."""
    i, scale, kind = p["i"], p["scale"], p["kind"]
    role = "overview" if kind == "overview" else "compared"
    compared, crosses = [], []
    for key, res in runs.items():
        if role not in roles[key]:
            continue
        y = column(res, "y", i) * scale
        if kind == "error":
            y = y - column(res, "y_l", i) * scale
        colour, dash, lw, z = styles[key]
        # a band (wide) is drawn pale so the thin dashes of a coinciding mode show through it
        alpha = 0.45 if lw >= 2.5 else 1.0
        after = kind != "overview" and res.diverged  # diverges after the claims window
        cut = int(np.searchsorted(res.t, w_end, side="right")) if after else len(res)
        (line,) = ax.plot(res.t[:cut], y[:cut], color=colour, linestyle=dash, lw=lw, zorder=z,
                          alpha=alpha, label=_run_label(key, res), **_markers(key, len(res)))
        handles.setdefault(line.get_label(), line)
        if cut < len(res):
            # its divergence, clipped at this scale (the full-scale panel shows it): faint, so
            # the clipped swings do not hide the bounded runs after the window
            ax.plot(res.t[cut - 1:], y[cut - 1:], color=colour, linestyle=dash, lw=lw * 0.6,
                    zorder=z - 1, alpha=0.3)
        if res.diverged:
            crosses.append((res.t[-1], y[-1], colour))
        # the overview is scaled by all it draws; the compared panel by the samples up to the
        # window's end of a run that diverges after it
        compared.append(y[:cut])
    if kind == "output" and np.any(column(ref, "y_l", i) != 0):
        colour, dash, lw, z = _REF
        y_l = column(ref, "y_l", i) * scale
        (line,) = ax.plot(ref.t, y_l, color=colour, linestyle=dash, lw=lw, zorder=z,
                          label="reference model y_l")
        handles.setdefault(line.get_label(), line)
        compared.append(y_l)
    if kind == "output" and i == 0 and np.any(y_c != 0):
        _draw_command(ax, ref.t, y_c * scale, handles)
        compared.append(y_c * scale)
    lim = _limits(compared)
    if lim is not None:
        ax.set_ylim(*lim)
        lo, hi = lim
        for t, y, colour in crosses:
            # on the axis edge when the run ended outside the limits (clip_on=False keeps it)
            ax.plot(t, min(max(y, lo), hi), "x", color=colour, ms=8, mew=1.6, zorder=7,
                    clip_on=False)


def _draw_command(ax, t, y_c, handles: dict) -> None:
    """The command as the controller's zero-order hold, and its last sample apart.

    ``y_c[k]`` acts over ``[t_k, t_k+1)``, so the drawn horizon ``[t_0, t_N]`` is covered by
    ``y_c[0..N-1]``, a step line (one point per sample) ending at ``t_N`` with the value held
    into it. The value at ``t_N`` acts after the horizon; when it differs from the held one (a
    level switch on the last sample) it is an open marker of its own, so the figure still
    says what the command is there."""
    colour, dash, lw, z = _CMD
    held = np.append(y_c[:-1], y_c[-2]) if y_c.size > 1 else y_c
    (line,) = ax.plot(t, held, color=colour, linestyle=dash, lw=lw, zorder=z,
                      drawstyle="steps-post", label="command y_c")
    handles.setdefault(line.get_label(), line)
    if y_c.size > 1 and y_c[-1] != y_c[-2]:
        (mk,) = ax.plot(t[-1], y_c[-1], "o", mfc="none", color=colour, ms=5, zorder=z,
                        clip_on=False,
                        label="y_c at the last sample (next level, after the horizon)")
        handles.setdefault(mk.get_label(), mk)


def _mark_times(axes, scn, ref, t_last: float) -> None:
    """The NN's switch-off and, when the run starts later than 0 s, the controller's start.

    The labels sit above the top panel (in its x-axis transform), off the data."""
    top = axes[0]
    marks = []
    t0 = float(ref.t[0])
    if t0 > 0:
        for ax in axes:
            ax.axvspan(0.0, t0, color="0.9", lw=0, zorder=0)
        top.text(t0 / 2, 0.5, "not simulated\n(controller off)",
                 transform=top.get_xaxis_transform(), ha="center", va="center", rotation=90,
                 fontsize=7, color="0.35")
        marks.append((t0, f"controller on {t0:g} s"))
        for ax in axes:
            ax.set_xlim(0.0, t_last)
    else:
        for ax in axes:
            ax.set_xlim(t0, t_last)
    if scn.gate_off is not None and scn.gate_off <= t_last:
        marks.append((scn.gate_off, f"NN off {scn.gate_off:g} s"))
    for t, text in marks:
        for ax in axes:
            ax.axvline(t, color="0.3", lw=0.8, zorder=1)
        top.text(t, 1.01, text, transform=top.get_xaxis_transform(), ha="center",
                 va="bottom", fontsize=8)

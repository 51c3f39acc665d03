"""Figures of the scenarios, styled like the paper's (matplotlib Agg, PNG).

Line styles follow the paper: the run with the adaptive element solid, the linear controller
alone dash-dotted, the open loop dotted, the reference-model output ``y_l`` dashed (the same
design with the NN frozen, which the paper does not show, dashed in another colour); angles in
degrees. A run that diverged ends with a cross at its divergence time; the command and ``y_l``
are drawn over the whole horizon (from the longest run).
"""

from __future__ import annotations

import math
from pathlib import Path

from adaug.sim.metrics import column

_STYLE = {"adaptive": "-", "linear": "-.", "open": ":", "linear-high-bandwidth": "--",
          "nn-frozen": "--", "nn-linearised": (0, (5, 1, 1, 1)), "linear-integral": (0, (1, 1))}
_COLOUR = {"adaptive": "C0", "linear": "C1", "open": "C2", "linear-high-bandwidth": "C3",
           "nn-frozen": "C4", "nn-linearised": "C5", "linear-integral": "C6"}


def _draw(ax, res, key: str, i: int, scale: float, label: str) -> None:
    t = res.t
    y = column(res, "y", i) * scale
    ax.plot(t, y, linestyle=_STYLE.get(key, "-"), color=_COLOUR.get(key), lw=1.2,
            label=label + (" (diverged)" if res.diverged else ""))
    if res.diverged:
        ax.plot(t[-1], y[-1], "x", color=_COLOUR.get(key), ms=8)


def plot_scenario(sr, path: str | Path) -> Path:
    """Draw a :class:`~adaug.paper.ScenarioResult` and save it as PNG at ``path``.

    Parameters
    ----------
    sr : ScenarioResult
        The runs of a scenario (:func:`~adaug.paper.run_scenario`).
    path : str or Path
        The PNG file to write (its directory is created when missing).

    Returns
    -------
    pathlib.Path
        ``path``.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    scenario_figure(sr).savefig(path, dpi=110)
    return path


def scenario_figure(sr):
    """The figure of :func:`plot_scenario`, styled like the paper's (module docstring).

    Built without pyplot, so it neither changes the session's backend nor joins pyplot's
    figure list (a notebook shows it with ``display(fig)``).

    Parameters
    ----------
    sr : ScenarioResult
        The runs of a scenario (:func:`~adaug.paper.run_scenario`).

    Returns
    -------
    matplotlib.figure.Figure
        One axis per measured output (the cart: ``x`` in m and ``theta`` in deg; a disk: its
        angle in deg) against time in s, every run with the command ``y_c`` and the
        reference-model output ``y_l`` where they apply, and a line at the NN's switch-off.
    """
    from matplotlib.figure import Figure  # matplotlib is imported only to draw

    scn = sr.scenario
    cart = scn.case == "cart-pendulum"
    outputs = [("x [m]", 0, 1.0), ("theta [deg]", 1, 180 / math.pi)] if cart else [
        ("angle [deg]", 0, 180 / math.pi)]
    fig = Figure(figsize=(8, 3.2 * len(outputs)))
    axes = fig.subplots(len(outputs), 1, sharex=True, squeeze=False)
    ref = max(sr.results.values(), key=len)  # y_l, y_c over the whole horizon
    for ax, (ylabel, i, scale) in zip(axes[:, 0], outputs, strict=True):
        for key, res in sr.results.items():
            label = res.metadata.get("label") or key
            _draw(ax, res, key, i, scale, label)
        if scn.name != "disturbance" and (i == 0 or not cart):
            ax.plot(ref.t, column(ref, "y_l", i) * scale, "--", color="k", lw=0.9,
                    label="reference model y_l")
        if scn.name in ("tracking", "square-wave") and i == 0:
            ax.plot(ref.t, column(ref, "y_c", 0) * scale, ":", color="0.5", lw=0.8,
                    label="command y_c")
        if scn.gate_off is not None:
            ax.axvline(scn.gate_off, color="0.4", lw=0.8)
            ax.text(scn.gate_off, ax.get_ylim()[1], " NN off", va="top", fontsize=8)
        ax.set_ylabel(ylabel)
        ax.grid(True, lw=0.3)
        ax.legend(fontsize=8, loc="best")
    axes[-1, 0].set_xlabel("t [s]")
    fig.suptitle(f"{scn.case} / {scn.name} ({scn.figure} of the paper, truth model)",
                 fontsize=10)
    fig.tight_layout()
    return fig

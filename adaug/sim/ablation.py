"""The ablation of a design: the same run with the linear controller alone, with integral
action added, the NN frozen, the NN replaced by its first-order model, and the NN adapting;
their metrics side by side (what ``adaug run path/to/plant.py:NAME`` does).
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from adaug.errors import UnknownNameError
from adaug.io import to_jsonable, write_atomic
from adaug.sim.augmented import MODES
from adaug.sim.design_loop import simulate_design
from adaug.sim.montecarlo import design_metrics
from adaug.sim.result import SimResult

#: the modes an ablation compares, in order: the linear controller alone, the same controller
#: with integral action in series (:func:`adaug.synthesis.integral_baseline`), the network
#: frozen at its initial weights (u_dc still on), the network replaced by its first-order model
#: about them (the leaky integrator the edge check analyses), the full adaptive design
COMPARED_MODES = ("linear", "linear-integral", "nn-frozen", "nn-linearised", "adaptive")


@dataclass(frozen=True)
class Ablation:
    """Runs of one design on one plant and command, one per controller mode.

    Parameters
    ----------
    name : str
        Label of the runs (file names, figure title).
    runs : mapping of str to SimResult
        By mode (:data:`adaug.sim.MODES`), in the order run.
    metrics : mapping of str to dict
        By mode: :func:`adaug.sim.design_metrics` of the run (units of the regulated output
        and of ``u``), with ``diverged`` and, for a diverged run, ``divergence_time`` (s)
        and ``divergence_signal``.
    """

    name: str
    runs: Mapping[str, SimResult]
    metrics: Mapping[str, dict]

    @property
    def diverged(self) -> tuple[str, ...]:
        """The modes whose run diverged."""
        return tuple(m for m, v in self.metrics.items() if v["diverged"])

    def ratio(self, base: str, mode: str = "adaptive", metric: str = "rms_error") -> float:
        """``metric`` of ``base`` over ``metric`` of ``mode`` (> 1: ``mode`` is better).

        Parameters
        ----------
        base, mode : str
            Modes of the ablation.
        metric : str, default "rms_error"
            A key of :func:`adaug.sim.design_metrics`.

        Returns
        -------
        float
            The ratio; NaN when either run diverged or is missing, inf over a zero.
        """
        a, b = (self.metrics.get(k, {}).get(metric, float("nan")) for k in (base, mode))
        if not (np.isfinite(a) and np.isfinite(b)):
            return float("nan")
        return float(a / b) if b > 0 else float("inf") if a > 0 else 1.0

    def to_json(self) -> dict:
        """A JSON-serialisable dict (``adaug run PLANT_FILE --json``).

        Returns
        -------
        dict
            ``name``, ``modes``, ``metrics`` by mode and ``ratios``: RMS error of each other
            mode over the adaptive run's.
        """
        ratios = {f"rms_error {m} / adaptive": self.ratio(m) for m in self.runs
                  if m != "adaptive" and "adaptive" in self.runs}
        return {"name": self.name, "modes": list(self.runs), "metrics": dict(self.metrics),
                "ratios": ratios}

    def text(self) -> str:
        """A table for the terminal.

        Returns
        -------
        str
            One line per mode (RMS and peak of ``y - y_l``, RMS ``u``, or when it diverged),
            then the ratios against the adaptive run.
        """
        lines = [f"{self.name}: {len(next(iter(self.runs.values())))} samples per run",
                 f"  {'mode':15s} {'RMS(y - y_l)':>13s} {'peak':>11s} {'RMS u':>11s}"]
        for m, v in self.metrics.items():
            if v["diverged"]:
                lines.append(f"  {m:15s} DIVERGED at t = {v['divergence_time']:.6g} s "
                             f"({v['divergence_signal']})")
            else:
                lines.append(f"  {m:15s} {v['rms_error']:13.4g} {v['peak_error']:11.4g} "
                             f"{v['rms_u']:11.4g}")
        for k, r in self.to_json()["ratios"].items():
            lines.append(f"  {k}: {r:.4g}")
        return "\n".join(lines)

    def save(self, directory: str | Path) -> dict[str, Path]:
        """Write ``<name>_<mode>.npz`` per run, ``<name>_metrics.json`` and ``<name>.png``.

        Parameters
        ----------
        directory : path
            Created when missing.

        Returns
        -------
        dict of str to pathlib.Path
            The files by kind (each mode, ``"metrics"``, ``"figure"``).
        """
        import matplotlib.pyplot as plt  # only for the figure

        directory = Path(directory)
        stem = self.name.replace(" ", "_").replace("/", "_")
        files = {m: r.save(directory, f"{stem}_{m}") for m, r in self.runs.items()}
        files["metrics"] = directory / f"{stem}_metrics.json"
        write_atomic(files["metrics"], json.dumps(to_jsonable(self.to_json()), indent=2))
        fig, (ay, au) = plt.subplots(2, 1, sharex=True, figsize=(8, 6))
        ref = next(iter(self.runs.values()))
        ay.plot(ref.t, np.reshape(ref["y_l"], (len(ref.t), -1))[:, 0], "k--",
                label="reference model y_l")
        for m, r in self.runs.items():
            ay.plot(r.t, np.reshape(r["y"], (len(r.t), -1))[:, 0], label=m)
            au.plot(r.t, r["u"], label=m)
        ay.set_ylabel("regulated output y")
        au.set_ylabel("u")
        au.set_xlabel("t (s)")
        ay.legend()
        ay.set_title(self.name)
        files["figure"] = directory / f"{stem}.png"
        fig.savefig(files["figure"], dpi=110)
        plt.close(fig)
        return files


def _metrics(res: SimResult) -> dict:
    out = design_metrics(res) | {"diverged": res.diverged}
    if res.diverged:
        out |= {"divergence_time": float(res.metadata.get("divergence_time", res.t[-1])),
                "divergence_signal": str(res.metadata.get("divergence_signal", "?"))}
    return out


def ablation(design, plant, *, t_final: float, y_c=0.0, d=0.0, x0=None,
             modes: Sequence[str] = COMPARED_MODES, name: str | None = None,
             bounds=None) -> Ablation:
    """Run ``plant`` under ``design`` once per controller mode, with the same inputs.

    The claim that the adaptive element helps rests on this comparison: the full design
    (``"adaptive"``) against the same loop with the network frozen at its initial weights
    (``"nn-frozen"``, ``u_dc`` still on: what adaptation adds), with the network replaced by
    its first-order model (``"nn-linearised"``: what the network's nonlinearity adds), with
    the linear controller alone (``"linear"``) and with that controller given integral action
    (``"linear-integral"``: what a linear engineer gets without adaptation). Every mode is
    measured against the design's reference model ``y_l``.

    Parameters
    ----------
    design : AugmentedDesign
        The design.
    plant : SymbolicPlant
        The plant to simulate (its truth model).
    t_final : float
        Last sample time, s.
    y_c, d, x0
        Command, disturbance and initial state, as in :func:`adaug.sim.simulate_design`.
    modes : sequence of str, default :data:`COMPARED_MODES`
        The modes to run (:data:`adaug.sim.MODES`).
    name : str, optional
        Label (default the plant's name).
    bounds : mapping, optional
        Divergence bounds of every run, as in :func:`adaug.sim.simulate_design` (default:
        twice the reference model's envelope on ``y``; :func:`adaug.sim.region_bounds` adds
        twice the verified region).

    Returns
    -------
    Ablation
        The runs and their metrics by mode; diverged runs are kept up to their divergence.

    Raises
    ------
    UnknownNameError
        A mode that is not one of :data:`adaug.sim.MODES`.
    ParameterError
        A bound that names no signal of the run, or whose value is not a positive finite
        number or a finite pair ``lo < hi``.

    Examples
    --------
    A 2 kg cart whose model believes it weighs 1 kg, a step command of 0.5 m:

    >>> import sympy as sp
    >>> from adaug.modeling import (LinearNormalForm, Parameter, ParameterSet,
    ...                             from_mechanical, linearize)
    >>> from adaug.sim import ablation
    >>> from adaug.synthesis import LinearController, NNSettings, augmented_design
    >>> x, v, a, F, m = sp.symbols("x v a F m")
    >>> cart = from_mechanical("cart", q=(x,), qd=(v,), qdd=(a,), equations=[m * a - F],
    ...                        input=F, input_unit="N", q_units=("m",), outputs=[("x", x)],
    ...                        regulated="x",
    ...                        parameters=ParameterSet.of([Parameter(m, 1.0, "kg", "assumed")]))
    >>> model = LinearNormalForm.from_transfer_function(linearize(cart).transfer_function())
    >>> ctl = LinearController.pole_placement(model, model.C, [-2 + 1j, -2 - 1j], [-10, -11])
    >>> design = augmented_design(model, ctl, nn=NNSettings(n_hidden=3, n_y=2),
    ...                           observer_poles=[-30, -31])
    >>> ab = ablation(design, cart.with_values(m=2.0), t_final=5.0, y_c=0.5)
    >>> list(ab.metrics), ab.diverged
    (['linear', 'linear-integral', 'nn-frozen', 'nn-linearised', 'adaptive'], ())

    Without ``u_dc`` the frozen network adds nothing: its run is the linear one.

    >>> ab.ratio("linear", "nn-frozen")
    1.0
    """
    bad = [m for m in modes if m not in MODES]
    if bad or not modes:
        raise UnknownNameError(f"unknown mode(s) {bad or modes!r}; choose from {MODES}")
    runs = {m: simulate_design(design, plant, t_final=t_final, y_c=y_c, d=d, x0=x0, mode=m,
                                 bounds=bounds)
            for m in modes}
    return Ablation(name or plant.name, runs, {m: _metrics(r) for m, r in runs.items()})

"""The bench's ablation table: every plant of ``examples/bench``, both scenarios, every mode.

For each plant file of :data:`PLANTS` (loaded with :func:`adaug.plant_file.load_setup`) and
each of its scenarios ``"wide"`` (the nonlinearity over a wide range) and ``"load"`` (a load
disturbance), :func:`adaug.sim.ablation` runs the design once per mode of
:data:`adaug.sim.COMPARED_MODES`, with the toolkit's default network gains (every bench file
uses ``NNSettings(n_hidden=8, n_u=2, n_y=3)`` and nothing else). The table gives, per mode:

* ``RMS``: RMS(y - y_l) over the whole run (transients included), ``y_l`` the design's
  reference model, in the unit of the plant's regulated output;
* ``settled``: the settled error, ``design_metrics``' own settled metric where it has one,
  else RMS(y - y_l) over the second half of the run (``t >= t_final / 2``);
* ``/ad``: that mode's RMS over the adaptive run's (> 1: the adaptive run is better);

and ``DIVERGED`` (with the time) for a run that diverged. Run::

    python examples/bench/table.py            # the table
    python examples/bench/table.py --json     # the same numbers as JSON
    python examples/bench/table.py --plant stribeck --scenario wide
    python examples/bench/table.py --law regression   # the regression law instead of (22)

``--law regression`` replaces every plant's network by the same
:data:`REGRESSION_NETWORK` (``law="regression"``, the outputs scaled by the half-width of the
regulated output's range in the setup's region; nothing else per plant).

It exits 1 when any run diverged.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

#: the bench's plant files (this folder), in the order of the table
PLANTS = ("hardening_spring", "stribeck", "saturating_actuator", "arm_rd3", "zero_dynamics")
#: the scenarios every bench file defines
SCENARIOS = ("wide", "load")
HERE = Path(__file__).resolve().parent

#: the network of ``--law regression``, the same for every plant (``y_scale`` from its region)
REGRESSION_NETWORK = {"law": "regression", "n_hidden": 16, "n_u": 0, "n_y": 3,
                      "init_scale": 4.0}


def with_law(setup, law: str):
    """``setup`` with the law of its network replaced (``"gradient"``: as designed)."""
    import dataclasses

    if law == "gradient":
        return setup
    lo, hi = setup.region[str(setup.plant.regulated)]
    nn = dataclasses.replace(setup.design.nn, **REGRESSION_NETWORK, y_scale=((hi - lo) / 2,))
    return dataclasses.replace(setup, design=dataclasses.replace(setup.design, nn=nn))


def load(name: str):
    """The :class:`adaug.PlantSetup` of bench plant ``name`` (``<name>.py:setup``)."""
    from adaug.plant_file import load_setup

    return load_setup(f"{HERE / (name + '.py')}:setup")


def settled_error(res, metrics: dict) -> tuple[str, float]:
    """The settled error of a run: (its key, its value).

    ``design_metrics``' own settled metric when it has one (the first key naming
    ``settled``), else RMS(y - y_l) over the samples ``t >= t_final / 2``; NaN for a diverged
    run.
    """
    own = [k for k in metrics if "settled" in k and k != "diverged"]
    if own:
        return own[0], float(metrics[own[0]])
    if res.diverged:
        return "rms_error_second_half", float("nan")
    t = np.asarray(res.t)
    n = len(t)
    e = (np.asarray(res["y"]).reshape(n, -1)[:, 0]
         - np.asarray(res["y_l"]).reshape(n, -1)[:, 0])
    late = t >= 0.5 * t[-1]
    return "rms_error_second_half", float(np.sqrt(np.mean(e[late] ** 2)))


def run_plant(name: str, scenarios=SCENARIOS, modes=None, law: str = "gradient") -> list[dict]:
    """The ablation rows of one bench plant: one dict per scenario.

    Parameters
    ----------
    name : str
        One of :data:`PLANTS`.
    scenarios : sequence of str, default :data:`SCENARIOS`
        The plant's scenarios to run.
    modes : sequence of str, optional
        Default :data:`adaug.sim.COMPARED_MODES` (read when called, not hard-coded here).
    law : {"gradient", "regression"}, default "gradient"
        The network's law (:func:`with_law`).

    Returns
    -------
    list of dict
        ``plant``, ``scenario``, ``unit`` (of the regulated output), ``amplitude`` (max |y_c|),
        ``seconds`` (wall time of the ablation), ``modes`` and ``metrics`` by mode:
        :func:`adaug.sim.design_metrics` of the run with ``diverged``, ``settled`` (and
        ``settled_key``, what it is) and ``ratio`` (its RMS over the adaptive run's).
    """
    from adaug.sim import COMPARED_MODES, ablation

    modes = tuple(COMPARED_MODES if modes is None else modes)
    setup = with_law(load(name), law)
    plant = setup.plant
    unit = dict(zip((str(s) for s in plant.states), plant.state_units, strict=True)).get(
        plant.regulated, "")
    rows = []
    for scenario in scenarios:
        kw = setup.scenario(scenario)
        t = setup.design.T * np.arange(int(round(kw["t_final"] / setup.design.T)) + 1)
        yc = kw["y_c"](t) if callable(kw["y_c"]) else np.broadcast_to(kw["y_c"], t.shape)
        start = time.perf_counter()
        ab = ablation(setup.design, plant, **kw, modes=modes, name=f"{name} {scenario}")
        seconds = time.perf_counter() - start
        metrics = {}
        for mode in modes:
            m = dict(ab.metrics[mode])
            m["settled_key"], m["settled"] = settled_error(ab.runs[mode], m)
            m["ratio"] = ab.ratio(mode, "adaptive") if "adaptive" in modes else float("nan")
            metrics[mode] = m
        rows.append({"plant": name, "scenario": scenario, "unit": unit,
                     "amplitude": float(np.max(np.abs(yc))), "seconds": seconds,
                     "modes": list(modes), "metrics": metrics})
    return rows


def _num(v: float) -> str:
    return "nan" if not math.isfinite(v) else f"{v:.4g}"


def text(rows: list[dict]) -> str:
    """The table for the terminal (one line per plant and scenario)."""
    if not rows:
        return "(no runs)"
    modes = rows[0]["modes"]
    head1 = f"{'':20s} {'':9s} {'':5s}"
    head2 = f"{'plant':20s} {'scenario':9s} {'unit':5s}"
    for m in modes:
        w = 19 if m == "adaptive" else 25
        head1 += f" | {m:^{w}s}"
        head2 += f" | {'RMS':>9s} {'settled':>9s}" + ("" if m == "adaptive" else f" {'/ad':>5s}")
    lines = [head1, head2, "-" * len(head2)]
    for r in rows:
        line = f"{r['plant']:20s} {r['scenario']:9s} {r['unit']:5s}"
        for m in modes:
            v = r["metrics"][m]
            if v["diverged"]:
                cell = f"DIVERGED t={v.get('divergence_time', float('nan')):.3g}s"
                line += f" | {cell:>{19 if m == 'adaptive' else 25}s}"
                continue
            line += f" | {_num(v['rms_error']):>9s} {_num(v['settled']):>9s}"
            if m != "adaptive":
                ratio = v["ratio"]
                line += f" {('-' if not math.isfinite(ratio) else f'{ratio:.2f}'):>5s}"
        lines.append(line)
    keys = sorted({v["settled_key"] for r in rows for v in r["metrics"].values()})
    lines += ["", "RMS: RMS(y - y_l) over the whole run; settled: " + ", ".join(keys)
              + "; /ad: RMS of the mode over the adaptive run's (> 1: adaptive is better)",
              "modes: " + ", ".join(modes) + " (adaug.sim.COMPARED_MODES)"]
    return "\n".join(lines)


def main(argv=None) -> int:
    """Run the bench and print the table (or JSON); exit 1 when any run diverged."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--json", action="store_true", help="print JSON instead of the table")
    parser.add_argument("--plant", action="append", choices=PLANTS,
                        help="only this plant (repeatable; default all)")
    parser.add_argument("--scenario", action="append", choices=SCENARIOS,
                        help="only this scenario (repeatable; default both)")
    parser.add_argument("--law", choices=("gradient", "regression"), default="gradient",
                        help="the network's law: as designed (22), or REGRESSION_NETWORK")
    args = parser.parse_args(argv)
    rows = []
    for name in args.plant or PLANTS:
        rows += run_plant(name, scenarios=tuple(args.scenario or SCENARIOS), law=args.law)
        if not args.json:
            print(f"  ran {name} ({sum(r['seconds'] for r in rows if r['plant'] == name):.1f} s)",
                  file=sys.stderr)
    if args.json:
        from adaug.io import to_jsonable

        print(json.dumps(to_jsonable(rows), indent=2))
    else:
        print(text(rows))
    return int(any(v["diverged"] for r in rows for v in r["metrics"].values()))


if __name__ == "__main__":
    sys.exit(main())

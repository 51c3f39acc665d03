"""How the cost of a campaign grows: network size, plant order, horizon, threads vs Dask.

``python -m benchmarks.cost [--seconds 10] [--samples 16] [--repeat 3] [--no-dask] [--json]``

Every figure is measured in this run, each the best of ``--repeat`` (a shared machine slows
single passes down); compile times are of a fresh cache (a temporary folder), so they are
what a user's first run of a loop costs (later runs load the library in milliseconds).

1. **Network size**: the torsional-bottom design with 5 (the paper's), 10, 20 and 50 hidden
   neurons: its step's CasADi instructions, compile time of the scalar loop and of the lane
   loop, and samples/s of one thread on the scalar path and in lanes (``--samples`` runs of
   ``--seconds`` s, encoders on, with their metrics, as ``monte_carlo`` runs them once the
   loop is built).
2. **Plant order**: the paper's three cases and the shipped example plant
   (``examples/two_mass_drive.py``): plant states, controller states, the same columns.
3. **Horizon**: sixty-second runs/s of the torsional-bottom tracking campaign (two threads,
   lanes) for horizons of 1, 10, 40 and 120 s: the fixed cost of a run shows at short ones.
4. **Threads vs Dask**: the same campaign with two threads here and on a Dask
   ``LocalCluster`` of two single-threaded worker processes (first campaign: the workers
   build the loop from the disk cache; second: warm), and whether the tables are identical.

Only the truth model's parameters are spread (5 % on the first inertia or mass), the design
stays nominal; a network larger than the paper's keeps the paper's gains, so its loop is a
cost probe, not a tuned design (runs that diverge stop early: their samples are not counted).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import sys
import tempfile
import time

import numpy as np

from adaug.paper import design_for_case, get_case
from adaug.paper.cases import case_substeps
from adaug.sim.montecarlo import DESIGN_METRIC_SIGNALS, design_metrics
from adaug.sim.sensors import (
    design_gains,
    fault_inputs,
    fault_loop,
    fault_state,
    parameter_vector,
)
from benchmarks import best_time

EXAMPLE = "examples/two_mass_drive.py:setup"


def loop_costs(name: str, design, plant, substeps, *, seconds: float, samples: int,
               repeat: int, spread: str, command: float) -> dict:
    """One row: sizes, compile times (fresh cache), samples/s scalar and in lanes (1 thread).

    The speed is that of a campaign's steady state: ``Simulator.run_group`` of ``samples``
    runs (each with its own parameter factor) and ``design_metrics`` of each, as
    ``monte_carlo`` runs them, without building the loop (done once per campaign)."""
    old = os.environ.get("ADAUG_CACHE")
    with tempfile.TemporaryDirectory() as cache:
        os.environ["ADAUG_CACHE"] = cache
        try:
            t0 = time.perf_counter()
            sc, sim = fault_loop(design, plant, "adaptive", substeps=substeps)
            compile_scalar = time.perf_counter() - t0
            t0 = time.perf_counter()
            lanes = sim.lanes
            compile_lanes = time.perf_counter() - t0
        finally:
            if old is None:
                del os.environ["ADAUG_CACHE"]
            else:
                os.environ["ADAUG_CACHE"] = old
        N = int(round(seconds / design.T)) + 1
        W = fault_inputs(np.full(N, command), np.ones(N), sc.design.reference.p,
                         gains=design_gains(sc), quanta=_quanta(plant))
        x0 = np.zeros(plant.n)
        c0 = fault_state(sc, plant, x0)
        pname = spread.split("=")[0]
        factors = np.random.default_rng(0).normal(1.0, 0.05, samples)
        D = np.zeros((N, len(plant.disturbances)))
        runs = [dict(x0=x0, c0=c0, n_samples=N, y_c=W, d=D, on_divergence="record",
                     p=parameter_vector(plant, {pname: plant.parameters[pname].value * f}))
                for f in factors]
        row = {"loop": name, "n_x": sim.loop.n_x, "n_c": sim.loop.n_c,
               "n_hidden": design.nn.n_hidden, "instructions": sim.loop.step.n_instructions(),
               "compile_scalar_s": compile_scalar, "compile_lanes_s": compile_lanes,
               "lanes": 1 if lanes is None else lanes.width}
        for key, width in (("scalar", 1), ("lanes", None)):
            def campaign(width=width):
                res = sim.run_group(runs, lanes=width, signals=DESIGN_METRIC_SIGNALS)
                for r in res:
                    design_metrics(r)
                return res
            wall, res = best_time(campaign, repeat)
            row[f"{key}_samples_per_s"] = sum(len(r) for r in res) / wall
            row[f"{key}_diverged"] = sum(r.diverged for r in res)
    row["lane_speedup"] = row["lanes_samples_per_s"] / row["scalar_samples_per_s"]
    return row


def _quanta(plant):
    # one encoder quantum per measured output: 2 pi / 4096 rad (or 1e-5 m for a length)
    return np.array([1e-5 if "x" == o else 2 * np.pi / 4096 for o in plant.output_names])


def _first_spread(plant) -> str:
    name = next(n for n, p in plant.parameters.items() if p.positive)
    return f"{name}=normal(1,0.05)"


def network_table(a) -> list[dict]:
    case = "torsional-bottom"
    base, plant = design_for_case(case), get_case(case).truth
    rows = []
    for h in (5, 10, 20, 50):
        design = dataclasses.replace(base, nn=dataclasses.replace(base.nn, n_hidden=h))
        rows.append(loop_costs(f"{case}, {h} neurons", design, plant, case_substeps(case),
                               seconds=a.seconds, samples=a.samples, repeat=a.repeat,
                               spread=_first_spread(plant), command=np.deg2rad(20.0)))
    return rows


def plant_table(a) -> list[dict]:
    from adaug.plant_file import load_setup

    rows = []
    for case in ("cart-pendulum", "torsional-bottom", "torsional-middle"):
        plant = get_case(case).truth
        rows.append(loop_costs(case, design_for_case(case), plant, case_substeps(case),
                               seconds=a.seconds, samples=a.samples, repeat=a.repeat,
                               spread=_first_spread(plant),
                               command=0.0 if case == "cart-pendulum" else np.deg2rad(20.0)))
    setup = load_setup(EXAMPLE)
    rows.append(loop_costs("two-mass drive (example)", setup.design, setup.plant, None,
                           seconds=a.seconds, samples=a.samples, repeat=a.repeat,
                           spread=_first_spread(setup.plant), command=setup.command))
    return rows


def horizon_table(a) -> list[dict]:
    from adaug.paper.campaigns import run_campaign
    from adaug.paper.scenarios import get_scenario

    scn = get_scenario("torsional-bottom", "tracking")
    rows = []
    for h in (1.0, 10.0, 40.0, 120.0):
        samples = max(16, int(a.samples * 40 / h))

        def campaign(h=h, samples=samples):
            return run_campaign("torsional-bottom", "tracking", samples=samples, workers=2,
                                t_final=scn.t0 + h, spreads=["J3=normal(1,0.05)"])
        wall, _ = best_time(campaign, a.repeat)
        rows.append({"horizon_s": h, "runs": samples, "wall_s": wall,
                     "sixty_second_runs_per_s": samples * h / 60.0 / wall,
                     "ms_per_run": 1e3 * wall / samples})
    return rows


def dask_table(a) -> list[dict]:
    from distributed import Client, LocalCluster

    from adaug.paper.campaigns import run_campaign

    kw = dict(samples=4 * a.samples, spreads=["J3=normal(1,0.05)"])
    wall_t, camp_t = best_time(lambda: run_campaign("torsional-bottom", "tracking", workers=2,
                                                **kw), a.repeat)
    rows = [{"executor": "2 threads (this process)", "wall_s": wall_t,
             "sixty_second_runs_per_s": kw["samples"] * 40 / 60 / wall_t,
             "same_table": True}]
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster, Client(cluster):
        for label in ("Dask LocalCluster, 2 workers (cold)", "Dask LocalCluster, 2 workers"):
            t0 = time.perf_counter()
            camp = run_campaign("torsional-bottom", "tracking", workers=1, batch=8,
                                scheduler=cluster.scheduler_address, **kw)
            wall = time.perf_counter() - t0
            rows.append({"executor": label, "wall_s": wall,
                         "sixty_second_runs_per_s": kw["samples"] * 40 / 60 / wall,
                         "same_table": camp.to_csv() == camp_t.to_csv()})
    return rows


def _print_table(title: str, rows: list[dict], cols: list[tuple[str, str, str]]) -> None:
    print(f"\n{title}")
    heads = [h for h, _, _ in cols]
    cells = [[format(r[k], f) if isinstance(r[k], int | float) and not isinstance(r[k], bool)
              else str(r[k]) for _, k, f in cols] for r in rows]
    widths = [max(len(h), *(len(c[i]) for c in cells)) for i, h in enumerate(heads)]
    print("  " + "  ".join(h.rjust(w) for h, w in zip(heads, widths, strict=True)))
    for c in cells:
        print("  " + "  ".join(x.rjust(w) for x, w in zip(c, widths, strict=True)))


LOOP_COLS = [("loop", "loop", ""), ("n_x", "n_x", "d"), ("n_c", "n_c", "d"),
             ("instr/step", "instructions", "d"), ("compile s", "compile_scalar_s", ".2f"),
             ("lanes comp. s", "compile_lanes_s", ".2f"), ("W", "lanes", "d"),
             ("scalar samp/s", "scalar_samples_per_s", ".3g"),
             ("lane samp/s", "lanes_samples_per_s", ".3g"), ("lane x", "lane_speedup", ".2f"),
             ("diverged", "lanes_diverged", "d")]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m benchmarks.cost", description=__doc__)
    ap.add_argument("--seconds", type=float, default=10.0)
    ap.add_argument("--samples", type=int, default=16)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--no-dask", action="store_true")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args(argv)
    out = {"seconds": a.seconds, "samples": a.samples, "repeat": a.repeat,
           "network": network_table(a), "plant": plant_table(a),
           "horizon": horizon_table(a), "dask": [] if a.no_dask else dask_table(a)}
    if a.json:
        print(json.dumps(out, indent=2))
        return 0
    per = f"{a.samples} runs of {a.seconds:g} s, 1 thread, best of {a.repeat}"
    _print_table(f"Network size ({per})", out["network"], LOOP_COLS)
    _print_table(f"Plant order ({per})", out["plant"], LOOP_COLS)
    _print_table("Horizon (torsional-bottom tracking, 2 threads, lanes)", out["horizon"],
                 [("horizon s", "horizon_s", "g"), ("runs", "runs", "d"),
                  ("wall s", "wall_s", ".3f"), ("60-s runs/s", "sixty_second_runs_per_s", ".1f"),
                  ("ms/run", "ms_per_run", ".2f")])
    if out["dask"]:
        _print_table(f"Threads vs Dask ({4 * a.samples} runs of torsional-bottom tracking, "
                     "40 s)", out["dask"],
                     [("executor", "executor", ""), ("wall s", "wall_s", ".2f"),
                      ("60-s runs/s", "sixty_second_runs_per_s", ".1f"),
                      ("same table", "same_table", "")])
    return 0


if __name__ == "__main__":
    sys.exit(main())

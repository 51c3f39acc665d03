"""Monte-Carlo throughput: sixty-second runs per second of the torsional-bottom tracking loop.

``python -m benchmarks.montecarlo [--samples 64] [--workers 2] [--repeat 3] [--fault F]
[--json]``

The tracking scenario (its own horizon, 40 s) is run ``--samples`` times with a 5 % spread on
J3, as ``adaug montecarlo`` runs it (truth model, encoders, metrics per run). Measured in the
same run, each the best of ``--repeat`` (a shared machine slows single passes down):

* the campaign in SIMD lanes (:mod:`adaug.sim.lanes`) with ``--workers`` threads, and with
  one thread (``speedup_over_one_thread``);
* the same campaign on the scalar path (``lanes=1``) with ``--workers`` threads
  (``lane_speedup``: scalar wall time over lane wall time);
* the lane loop alone (one group of W runs through the compiled library, no Python work) in
  one thread: the speed each campaign thread is compared with
  (``thread_fraction_of_lane_loop``);
* ``max_abs_dy_lanes_vs_scalar``: the largest ``|y_lanes - y_scalar|`` (rad) over every
  sample of the first W runs, and the largest relative difference of a table entry.

Throughput is in sixty-second-run equivalents (simulated seconds / 60 per wall second).
Targets of the performance issue: >= 120 sixty-second runs/s on 2 cores, two threads >= 1.9x
one, each thread within 10 % of the lane loop alone.
"""

from __future__ import annotations

import argparse
import json
import math
import sys

import numpy as np

from adaug.paper.campaigns import run_campaign
from adaug.paper.faults import case_fault_simulator, simulate_faults_group
from adaug.paper.scenarios import METRIC_SIGNALS, get_scenario
from benchmarks import best_time

CASE, SCENARIO = "torsional-bottom", "tracking"
SPREADS = ["J3=normal(1,0.05)"]


def best_campaign(repeat: int, **kw) -> tuple[float, object]:
    """The fastest of ``repeat`` campaigns (wall s) and its table."""
    return best_time(lambda: run_campaign(CASE, SCENARIO, spreads=SPREADS, **kw), repeat)


def lane_loop_alone(repeat: int) -> tuple[float, int]:
    """Samples/s of the lane loop alone (the compiled library: one group of W runs of the
    campaign's loop, nominal plant, encoders on; no Python work) in one thread, best of
    ``repeat``; and its width W."""
    from adaug.paper.cases import get_case
    from adaug.paper.faults import encoder_quanta
    from adaug.sim.loop import sample_count
    from adaug.sim.sensors import design_gains, fault_inputs, fault_state, parameter_vector

    scn = get_scenario(CASE, SCENARIO)
    run = {r.key: r for r in scn.runs}["adaptive"]
    sc, sim = case_fault_simulator(CASE, run.variant, run.mode)
    lanes = sim.lanes
    if lanes is None:
        return math.nan, 1
    W, truth = lanes.width, get_case(CASE).truth
    t = scn.t0 + sc.T * np.arange(sample_count(None, scn.t_final, scn.t0, sc.T))
    n, x0 = len(t), np.asarray(scn.x0, dtype=float)
    yc = fault_inputs(scn.command(t), scn.gate(t), sc.design.reference.p,
                      gains=design_gains(sc), quanta=encoder_quanta(CASE))
    c0 = fault_state(sc, truth, x0, sc.initial_state())
    d = np.asarray(scn.disturbance(t), dtype=float)[:, None]
    p = np.tile(parameter_vector(truth), (W, 1))
    # the signals a campaign's runs write (adaug.paper.campaigns)
    rows = sim.record_rows([k for k in METRIC_SIGNALS if k in sim.loop.record_slices()])[0]
    recs = [np.empty((rows.size, n)) for _ in range(W)]
    best, _ = best_time(lambda: lanes.run(np.tile(x0, (W, 1)), np.tile(c0, (W, 1)), [yc] * W,
                                          [d] * W, p, records=recs, rows=rows), repeat)
    return W * n / best, W


def lane_vs_scalar_dy(W: int) -> float:
    """max |y_lanes - y_scalar| (rad) over every sample of W runs (seeds 0..W-1)."""
    scn = get_scenario(CASE, SCENARIO)
    runs = [(j, None) for j in range(W)]
    a = simulate_faults_group(CASE, scn, ["quantisation=1"], runs)
    b = simulate_faults_group(CASE, scn, ["quantisation=1"], runs, lanes=1)
    worst = 0.0
    for ra, rb in zip(a, b, strict=True):
        ya, yb = np.asarray(ra["y"]), np.asarray(rb["y"])
        if ya.shape != yb.shape:
            return math.inf  # one stopped where the other did not
        worst = max(worst, float(np.max(np.abs(ya - yb))))
    return worst


def table_rel_diff(a, b) -> float:
    worst = 0.0
    for ra, rb in zip(a.rows, b.rows, strict=True):
        for k, v in ra.items():
            w = rb[k]
            if isinstance(v, float) and isinstance(w, float) and math.isfinite(v):
                worst = max(worst, abs(v - w) / max(abs(v), 1e-300))
    return worst


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m benchmarks.montecarlo", description=__doc__)
    ap.add_argument("--samples", type=int, default=64)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--fault", action="append", default=[], help="e.g. noise=1")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args(argv)
    scn = get_scenario(CASE, SCENARIO)
    horizon = scn.t_final - scn.t0
    kw = dict(samples=a.samples, faults=a.fault)
    # warm the compile cache: the scalar loop and the lane loop
    run_campaign(CASE, SCENARIO, samples=1, t_final=scn.t0 + 1.0)
    wall, camp = best_campaign(a.repeat, workers=a.workers, **kw)
    wall_1, camp_1 = best_campaign(a.repeat, workers=1, **kw)
    wall_s, camp_s = best_campaign(a.repeat, workers=a.workers, lanes=1, **kw)
    if camp_1.to_csv() != camp.to_csv():
        raise SystemExit("the one-thread campaign gave another table: a bug")
    alone, W = lane_loop_alone(a.repeat)
    n = int(round(horizon / 1e-3)) + 1
    per_s = a.samples * horizon / 60.0 / wall
    thread_rate = a.samples * n / wall / a.workers
    out = {"case": CASE, "scenario": SCENARIO, "horizon_s": horizon, "samples": a.samples,
           "workers": a.workers, "repeat": a.repeat, "faults": list(camp.faults), "lanes": W,
           "wall_s": wall, "sixty_second_runs_per_s": per_s,
           "one_thread_wall_s": wall_1, "speedup_over_one_thread": wall_1 / wall,
           "scalar_wall_s": wall_s,
           "scalar_sixty_second_runs_per_s": a.samples * horizon / 60.0 / wall_s,
           "lane_speedup": wall_s / wall,
           "lane_loop_alone_samples_per_s": alone,
           "campaign_samples_per_s_per_thread": thread_rate,
           "thread_fraction_of_lane_loop": thread_rate / alone,
           "max_abs_dy_lanes_vs_scalar": lane_vs_scalar_dy(W) if W > 1 else 0.0,
           "max_rel_table_diff_lanes_vs_scalar": table_rel_diff(camp, camp_s),
           "fraction_within_bounds": camp.summary()["fraction_within_bounds"]}
    if a.json:
        print(json.dumps(out, indent=2))
        return 0
    print(f"{a.samples} runs of {CASE}/{SCENARIO} ({horizon:g} s, faults "
          f"{', '.join(camp.faults)}), best of {a.repeat}; {W} lanes:")
    print(f"  {a.workers} threads: {wall:.3f} s = {per_s:.1f} sixty-second runs/s "
          "(target 120)")
    print(f"  1 thread: {wall_1:.3f} s; {a.workers} threads are {wall_1 / wall:.2f}x faster "
          "(target 1.9); same table")
    print(f"  scalar path, {a.workers} threads: {wall_s:.3f} s = "
          f"{out['scalar_sixty_second_runs_per_s']:.1f} runs/s; lanes {wall_s / wall:.2f}x "
          "faster")
    print(f"  each thread: {thread_rate:.3g} samples/s = {thread_rate / alone:.0%} of the lane "
          f"loop alone ({alone:.3g} samples/s; target >= 90 %)")
    print(f"  lanes vs scalar: max |dy| {out['max_abs_dy_lanes_vs_scalar']:.2e} rad over "
          f"{W} runs; largest relative difference in the table "
          f"{out['max_rel_table_diff_lanes_vs_scalar']:.2e}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

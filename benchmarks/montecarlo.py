"""Monte-Carlo throughput: sixty-second runs per second of the torsional-bottom tracking loop.

``python -m benchmarks.montecarlo [--samples 64] [--workers 2] [--batch 16] [--fault F] [--json]``

The tracking scenario (its own horizon, 40 s) is run ``--samples`` times with a 5 % spread on
J3, as ``adaug montecarlo`` runs it (truth model, encoders, metrics per run), with
``--workers`` threads and, as the peer measured in the same run, with one thread. Throughput
is reported in sixty-second-run equivalents (simulated seconds / 60 per wall second; target
of the performance issue: 30 per second on 2 cores).
"""

from __future__ import annotations

import argparse
import json
import sys
import time

from adaug.paper.campaigns import run_campaign
from adaug.paper.scenarios import get_scenario

CASE, SCENARIO = "torsional-bottom", "tracking"


def campaign_seconds(samples: int, workers: int, batch: int, faults) -> tuple[float, object]:
    t0 = time.perf_counter()
    camp = run_campaign(CASE, SCENARIO, samples=samples, spreads=["J3=normal(1,0.05)"],
                        faults=faults, workers=workers, batch=batch)
    return time.perf_counter() - t0, camp


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m benchmarks.montecarlo", description=__doc__)
    ap.add_argument("--samples", type=int, default=64)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--batch", type=int, default=16)
    ap.add_argument("--fault", action="append", default=[], help="e.g. noise=1")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args(argv)
    scn = get_scenario(CASE, SCENARIO)
    horizon = scn.t_final - scn.t0
    run_campaign(CASE, SCENARIO, samples=1, t_final=scn.t0 + 1.0)  # warm the compile cache
    wall, camp = campaign_seconds(a.samples, a.workers, a.batch, a.fault)
    wall_1, camp_1 = campaign_seconds(a.samples, 1, a.batch, a.fault)
    if camp_1.to_csv() != camp.to_csv():
        raise SystemExit("the one-thread campaign gave another table: a bug")
    per_s = a.samples * horizon / 60.0 / wall
    out = {"case": CASE, "scenario": SCENARIO, "horizon_s": horizon, "samples": a.samples,
           "workers": a.workers, "batch": a.batch, "faults": list(camp.faults),
           "wall_s": wall, "sixty_second_runs_per_s": per_s,
           "one_thread_wall_s": wall_1, "speedup_over_one_thread": wall_1 / wall,
           "fraction_within_bounds": camp.summary()["fraction_within_bounds"]}
    if a.json:
        print(json.dumps(out, indent=2))
    else:
        print(f"{a.samples} runs of {CASE}/{SCENARIO} ({horizon:g} s, faults "
              f"{', '.join(camp.faults)}) in {wall:.2f} s with {a.workers} thread(s), batch "
              f"{a.batch}: {per_s:.1f} sixty-second runs/s (target 30)")
        print(f"  one thread: {wall_1:.2f} s ({wall_1 / wall:.2f}x the time of {a.workers}); "
              f"same table; {out['fraction_within_bounds']:.0%} of the runs within bounds")
    return 0


if __name__ == "__main__":
    sys.exit(main())

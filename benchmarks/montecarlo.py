"""Monte-Carlo throughput: sixty-second runs per second of the torsional-bottom tracking loop.

``python -m benchmarks.montecarlo [--samples 32] [--workers 2] [--batch 16] [--json]``

The 40 s tracking scenario is run ``--samples`` times with a 5 % spread on J3 and the
throughput is reported in sixty-second-run equivalents (target of the performance issue: 30
per second on 2 cores).
"""

from __future__ import annotations

import argparse
import json
import sys
import time

from adaug.sim.montecarlo import run_campaign

CASE, SCENARIO = "torsional-bottom", "tracking"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m benchmarks.montecarlo", description=__doc__)
    ap.add_argument("--samples", type=int, default=32)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--batch", type=int, default=16)
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args(argv)
    run_campaign(CASE, SCENARIO, samples=1, t_final=1.0)  # warm the compile cache
    t0 = time.perf_counter()
    camp = run_campaign(CASE, SCENARIO, samples=a.samples, spreads=["J3=normal(1,0.05)"],
                        workers=a.workers, batch=a.batch)
    wall = time.perf_counter() - t0
    horizon = 40.0
    per_s = a.samples * horizon / 60.0 / wall
    out = {"samples": a.samples, "workers": a.workers, "batch": a.batch, "wall_s": wall,
           "sixty_second_runs_per_s": per_s,
           "fraction_within_bounds": camp.summary()["fraction_within_bounds"]}
    if a.json:
        print(json.dumps(out, indent=2))
    else:
        print(f"{a.samples} runs of {CASE}/{SCENARIO} ({horizon:g} s) in {wall:.2f} s with "
              f"{a.workers} thread(s), batch {a.batch}: {per_s:.1f} sixty-second runs/s "
              f"(target 30)")
    return 0


if __name__ == "__main__":
    sys.exit(main())

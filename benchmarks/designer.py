"""Where the designer waits: every figure of the performance issue's "Done when", one JSON.

``python -m benchmarks.designer [--repeat 3] [--skip reproduce,campaign,one-run] [--json]``

Each verb runs as the user runs it, in a process of its own (``python -m adaug.cli``), with
the compile cache warm (a first run builds it; not timed):

* ``verify_cold_s``: ``adaug verify torsional-middle`` (with the simulated edge check) whose
  result is not in the results cache (its entry removed first): everything derived, designed,
  verified and simulated; target <= 10 s. ``verify_warm_s``: the same command again, answered
  from the cache (best of ``--repeat``); target <= 2 s. The two outputs must be identical.
* ``design_warm_s``: ``adaug design examples/two_mass_drive.py:setup`` of the unchanged plant
  file, from the cache (best of ``--repeat``); target <= 1.5 s.
* ``reproduce_warm_s``: ``adaug reproduce`` (the sensitivity campaigns included) into a
  temporary folder, and ``reproduce_quick_warm_s`` with ``--quick``; target <= 60 s on
  2 cores for the first.
* ``campaign``: ``python -m benchmarks.montecarlo --json`` (runs/s with 2 threads against one,
  the lane loop alone, scalar against lanes), with the issue's targets: thread fraction
  >= 0.95, two threads >= 1.9x one, sixty-second runs/s >= 0.9 x the lane loop's limit
  (2 threads x its rate / 60000 samples) and >= 120 where that limit allows it.
* ``one_run``: ``python -m benchmarks.closed_loop --json`` (adaug's compiled loop against
  python-control, a NumPy loop, CasADi's mapaccum and FMPy, in the same run): passes when
  every peer is slower.

Every figure is ``{"value", "target", "pass"}`` (``pass`` None where there is no target);
the machine (CPU, cores, load average) is in ``"machine"``: a loaded machine slows every
figure down, the ratios inside ``campaign`` and ``one_run`` less so.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PLANT_FILE = "examples/two_mass_drive.py:setup"
PARTS = ("reproduce", "campaign", "one-run")


def adaug(*argv: str, env: dict | None = None) -> tuple[float, str, int]:
    """``(wall s, stdout, exit status)`` of ``python -m adaug.cli ARGV`` in the repository."""
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, "-m", "adaug.cli", *argv], cwd=ROOT,
                          capture_output=True, text=True, env={**os.environ, **(env or {})},
                          check=False)
    wall = time.perf_counter() - t0
    if proc.returncode not in (0, 1):
        raise SystemExit(f"adaug {' '.join(argv)} failed ({proc.returncode}): "
                         f"{proc.stderr.strip().splitlines()[-1:]}")
    return wall, proc.stdout, proc.returncode


def drop_entry(*argv: str) -> None:
    """Remove the results-cache entry of ``adaug ARGV`` (the next such command computes)."""
    from adaug import results_cache
    from adaug.cli import build_parser

    results_cache.forget(build_parser().parse_args(list(argv)))


def figure(value, target=None, *, at_most: bool = True) -> dict:
    """``{"value", "target", "pass"}``: ``value <= target`` (``at_most``) or ``>=``."""
    ok = None if target is None or value is None else (
        value <= target if at_most else value >= target)
    return {"value": value, "target": target, "pass": ok}


def verbs(repeat: int) -> dict:
    """verify cold and warm, design warm (module docstring)."""
    out = {}
    adaug("verify", "torsional-middle", "--json", "--no-cache")  # the compile cache, warm
    drop_entry("verify", "torsional-middle", "--json")
    cold, fresh, status = adaug("verify", "torsional-middle", "--json")
    warm, cached = min((adaug("verify", "torsional-middle", "--json")[:2]
                        for _ in range(repeat)), key=lambda r: r[0])
    out["verify_cold_s"] = figure(cold, 10.0)
    out["verify_warm_s"] = figure(warm, 2.0)
    out["verify_exit_status"] = status
    out["verify_cached_output_identical"] = cached == fresh
    adaug("design", PLANT_FILE, "--json")  # stores the entry (or finds it)
    warm_d, _, _ = min((adaug("design", PLANT_FILE, "--json") for _ in range(repeat)),
                       key=lambda r: r[0])
    out["design_warm_s"] = figure(warm_d, 1.5)
    return out


def reproduce() -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        full, _, _ = adaug("reproduce", "--out", str(Path(tmp) / "full"))
        quick, _, _ = adaug("reproduce", "--quick", "--out", str(Path(tmp) / "quick"))
    return {"reproduce_warm_s": figure(full, 60.0),
            "reproduce_quick_warm_s": figure(quick),
            "sensitivity_s": figure(full - quick)}


def _json_of(main, argv) -> dict:
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        main(argv)
    return json.loads(buf.getvalue())


def campaign(repeat: int) -> dict:
    from benchmarks import montecarlo

    m = _json_of(montecarlo.main, ["--json", "--repeat", str(repeat)])
    workers = m["workers"]
    limit = workers * m["lane_loop_alone_samples_per_s"] / 60000.0
    rate = m["sixty_second_runs_per_s"]
    allows_120 = 0.9 * limit >= 120.0
    return {"raw": m,
            "thread_fraction": figure(m["thread_fraction_of_lane_loop"], 0.95, at_most=False),
            "two_threads_over_one": figure(m["speedup_over_one_thread"], 1.9, at_most=False),
            "sixty_second_runs_per_s": figure(rate, max(0.9 * limit, 120.0 if allows_120
                                                        else 0.0), at_most=False),
            "lane_loop_limit_runs_per_s": limit,
            "lane_loop_allows_120": allows_120}


def one_run(repeat: int) -> dict:
    from benchmarks import closed_loop

    m = _json_of(closed_loop.main, ["--json", "--repeat", str(repeat)])
    ratios = m["ratios"]
    return {"raw": m, "ratios": ratios,
            "every_peer_slower": figure(min(ratios.values()), 1.0, at_most=False),
            "max_abs_dy": m["max_abs_dy"]}


def machine() -> dict:
    cpu = platform.processor()
    with contextlib.suppress(OSError):
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    return {"cpu": cpu, "cores": cores, "load_average_1_5_15": list(os.getloadavg()),
            "python": sys.version.split()[0]}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m benchmarks.designer", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--skip", default="", help=f"comma-separated parts of {', '.join(PARTS)}")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args(argv)
    skip = {s.strip() for s in a.skip.split(",") if s.strip()}
    if skip - set(PARTS):
        ap.error(f"--skip: unknown parts {sorted(skip - set(PARTS))}; choose from {PARTS}")
    out = {"machine": machine()}
    out["verbs"] = verbs(a.repeat)
    if "reproduce" not in skip:
        out["reproduce"] = reproduce()
    if "campaign" not in skip:
        out["campaign"] = campaign(a.repeat)
    if "one-run" not in skip:
        out["one_run"] = one_run(a.repeat)
    out["machine"]["load_average_after"] = list(os.getloadavg())
    figs = [(f"{part}.{k}", v) for part, d in out.items() if part != "machine"
            for k, v in d.items() if isinstance(v, dict) and "pass" in v]
    out["failed"] = [k for k, v in figs if v["pass"] is False]
    if a.json:
        print(json.dumps(out, indent=2))
        return 0
    m = out["machine"]
    print(f"{m['cpu']}, {m['cores']} cores, load {m['load_average_1_5_15'][0]:.1f} -> "
          f"{m['load_average_after'][0]:.1f}")
    for k, v in figs:
        val = v["value"]
        shown = f"{val:.3g}" if isinstance(val, float) else str(val)
        tgt = "" if v["target"] is None else f" (target {v['target']:.3g})"
        verdict = {True: "pass", False: "FAIL", None: ""}[v["pass"]]
        print(f"  {k:40s} {shown:>10s}{tgt} {verdict}")
    print("failed: " + (", ".join(out["failed"]) or "none"))
    return 0


if __name__ == "__main__":
    sys.exit(main())

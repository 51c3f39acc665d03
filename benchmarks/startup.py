"""Start-up time of the command line: ``adaug --help``, every verb's ``--help`` and
``adaug cases`` (issue 25: each within 1 s).

``python -m benchmarks.startup [--repeat 5] [--json]``

Each command runs as a user runs it, in a new process: the ``adaug`` console script next to
this interpreter (else on ``PATH``, else ``python -m adaug.cli``), wall time from start to exit,
the best of ``--repeat`` runs (a shared machine's slow spells do not count) and the median.
The bare interpreter (``python -c pass``) is timed the same way, as the floor no command can go
below. Nothing here needs NumPy, SymPy, python-control, SciPy, CasADi, cvxpy or matplotlib
(``tests/test_cli_startup.py`` checks that none of them is imported).
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import time
from pathlib import Path

#: the target of issue 25, s
TARGET = 1.0


def adaug_command() -> list[str]:
    """How a user starts ``adaug``: the console script of this interpreter's environment,
    else the one on ``PATH``, else ``python -m adaug.cli``."""
    here = Path(sys.executable).parent / "adaug"
    if here.exists():
        return [str(here)]
    found = shutil.which("adaug")
    return [found] if found else [sys.executable, "-m", "adaug.cli"]


def commands() -> list[list[str]]:
    """``--help``, ``cases`` and ``VERB --help`` for every verb of the parser."""
    from adaug.cli import build_parser

    sub = next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    return [["--help"], ["cases"], *([verb, "--help"] for verb in sub.choices)]


def wall_times(cmd: list[str], repeat: int) -> list[float]:
    """Wall seconds of ``repeat`` runs of ``cmd`` (output discarded; a failure raises)."""
    out = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True,
                       env={**os.environ, "MPLBACKEND": "Agg"})
        out.append(time.perf_counter() - t0)
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m benchmarks.startup", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args(argv)
    adaug = adaug_command()
    floor = wall_times([sys.executable, "-c", "pass"], a.repeat)
    rows = {"python -c pass": floor}
    for args in commands():
        rows["adaug " + " ".join(args)] = wall_times([*adaug, *args], a.repeat)
    table = {name: {"best_s": round(min(t), 3), "median_s": round(statistics.median(t), 3)}
             for name, t in rows.items()}
    worst = max(v["best_s"] for k, v in table.items() if k.startswith("adaug"))
    if a.json:
        print(json.dumps({"command": adaug, "repeat": a.repeat, "target_s": TARGET,
                          "worst_best_s": worst, "times": table}, indent=2))
    else:
        print(f"{' '.join(adaug)}, best and median of {a.repeat} runs (target < {TARGET} s)")
        for name, v in table.items():
            print(f"  {name:28s} {v['best_s']:6.3f} s  (median {v['median_s']:.3f} s)")
        print(f"slowest command: {worst:.3f} s, {worst / TARGET:.2f}x the target")
    return 0 if worst < TARGET else 1


if __name__ == "__main__":
    sys.exit(main())

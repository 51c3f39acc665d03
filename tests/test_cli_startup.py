"""The command line starts at once (issue 25): ``adaug --help``, ``adaug cases`` and every
verb's ``--help`` import none of the heavy stacks, and each finishes, in a new process, within
a generous bound (a regression guard on a loaded machine; the target itself, 1 s, is measured by
``python -m benchmarks.startup``)."""

import argparse
import subprocess
import sys
import time

import pytest

from adaug.cli import build_parser

#: the bound of one start-up, s (the target is 1 s; about 0.1-0.3 s measured on a quiet machine)
BOUND = 2.0
#: what a verb loads when it runs, never at start-up
HEAVY = ("numpy", "sympy", "casadi", "scipy", "control", "cvxpy", "matplotlib", "flint",
         "fmpy", "adaug.modeling", "adaug.synthesis", "adaug.verify", "adaug.sim",
         "adaug.export", "adaug.io", "adaug.plant_file", "adaug.paper.cases",
         "adaug.paper.parameters")

_VERBS = next(a for a in build_parser()._actions
              if isinstance(a, argparse._SubParsersAction)).choices
COMMANDS = [["--help"], ["cases"], *([v, "--help"] for v in _VERBS)]

_CODE = """import sys
from adaug.cli import main
rc = main({argv!r})
heavy = sorted(h for h in {heavy!r} if any(m == h or m.startswith(h + ".") for m in sys.modules))
sys.stderr.write("HEAVY " + " ".join(heavy) + "\\n")
sys.exit(rc)
"""


def _start(argv: list[str]) -> tuple[float, subprocess.CompletedProcess]:
    code = _CODE.format(argv=argv, heavy=HEAVY)
    t0 = time.perf_counter()
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=60)
    return time.perf_counter() - t0, res


@pytest.mark.parametrize("argv", COMMANDS, ids=[" ".join(c) for c in COMMANDS])
def test_command_starts_without_the_heavy_stacks_and_within_the_bound(argv):
    seconds, res = _start(argv)
    for _ in range(2):  # a slow spell of a shared machine is retried, a slow start-up is not
        if seconds <= BOUND:
            break
        again, res = _start(argv)
        seconds = min(seconds, again)
    assert res.returncode == 0, res.stderr
    assert res.stdout.strip()
    heavy = res.stderr.strip().splitlines()[-1].split()[1:]
    assert not heavy, f"adaug {' '.join(argv)} imports {heavy}"
    assert seconds <= BOUND, f"adaug {' '.join(argv)} took {seconds:.2f} s (bound {BOUND} s)"


def test_the_case_titles_of_the_cli_are_the_cases():
    from adaug.cli import CASE_TITLES
    from adaug.paper import CASE_NAMES, get_case

    assert tuple(CASE_TITLES) == CASE_NAMES
    assert {n: (get_case(n).title, get_case(n).section) for n in CASE_NAMES} == CASE_TITLES


def test_write_atomic_is_still_reexported():
    import adaug.cli
    from adaug.io import write_atomic

    assert adaug.cli.write_atomic is write_atomic
    with pytest.raises(AttributeError):
        adaug.cli.no_such_name  # noqa: B018

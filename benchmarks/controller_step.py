"""Time per sample of the generated C controller step (``adaug codegen``), every case.

``python -m benchmarks.controller_step [--reps 2000000] [--flags "-O2"] [--json]``

Each case's ``adaug_<case>.c`` is compiled with gcc and called ``--reps`` times with a small
bounded measurement; the controller is reset every 1000 samples so that its state stays in the
range a closed loop keeps it in (without a plant the weights would drift and ``exp`` would
take its slow overflow path). The target of the performance issue is under 1 us per sample.
"""

from __future__ import annotations

import argparse
import json
import re
import shlex
import subprocess
import sys
import tempfile
from pathlib import Path

from adaug.export.c_code import write_controller_code
from adaug.paper import CASE_NAMES
from adaug.paper.exports import case_controller_code

HARNESS = r"""
#define _POSIX_C_SOURCE 199309L
#include <math.h>
#include <stdio.h>
#include <time.h>
#include "@P@.h"
int main(int argc, char **argv) {
    @P@_t s;
    double y[@PU@_NY] = {0}, u, acc = 0.0;
    long k, reps = 0;
    struct timespec t0, t1;
    sscanf(argv[1], "%ld", &reps);
    @P@_init(&s);
    clock_gettime(CLOCK_MONOTONIC, &t0);
    for (k = 0; k < reps; k++) {
        if (k % 1000 == 0) @P@_reset(&s);
        y[0] = 1e-3 * sin(1e-2 * k);
        @P@_step(&s, y, 0.0, &u);
        acc += u;
    }
    clock_gettime(CLOCK_MONOTONIC, &t1);
    printf("%.3f %g\n", ((t1.tv_sec - t0.tv_sec) * 1e9 + (t1.tv_nsec - t0.tv_nsec)) / reps, acc);
    (void)argc;
    return 0;
}
"""


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m benchmarks.controller_step", description=__doc__)
    ap.add_argument("--reps", type=int, default=2_000_000)
    ap.add_argument("--flags", default="-O2")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args(argv)
    out = {}
    with tempfile.TemporaryDirectory() as tmp:
        for case in CASE_NAMES:
            d = Path(tmp) / case
            code = case_controller_code(case)
            write_controller_code(code, d)
            P = code.prefix
            (d / "bench.c").write_text(HARNESS.replace("@PU@", P.upper()).replace("@P@", P))
            flags = shlex.split(a.flags)
            subprocess.run(["gcc", *flags, "-std=c99", "-c", str(d / f"{P}.c"), "-o",
                            str(d / "c.o")], check=True)
            subprocess.run(["gcc", *flags, "-std=c99", f"-I{d}", str(d / "bench.c"),
                            str(d / "c.o"), "-o", str(d / "bench"), "-lm"], check=True)
            res = subprocess.run([str(d / "bench"), str(a.reps)], capture_output=True,
                                 text=True, check=True).stdout
            out[case] = float(re.match(r"\s*([0-9.]+)", res).group(1))
    if a.json:
        print(json.dumps({"ns_per_sample": out, "flags": a.flags, "reps": a.reps}, indent=2))
    else:
        for case, ns in out.items():
            print(f"{case:18s} {ns:8.1f} ns per sample ({a.flags}); target < 1000 ns")
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""On-demand benchmarks (not part of the test run): ``python -m benchmarks.closed_loop``."""

import math
import time


def best_time(fn, repeat: int):
    """``(seconds, result)``: the fastest of ``repeat`` calls of ``fn()`` and the result of the
    last one (the best of several, so that a slow spell of a shared machine does not count)."""
    best, out = math.inf, None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out

"""The sensitivity campaigns on all cores (issue 28): point_metrics sends each run's group of
gain points and truth draws, and each observer point, to threads; the metrics are those of the
runs made one after the other, bit for bit."""

import dataclasses
import math

import numpy as np
import pytest

from adaug.paper.scenarios import get_scenario, run_scenario
from adaug.paper.sensitivity import point_metrics


def _same(a, b) -> bool:
    if isinstance(a, dict):
        return list(a) == list(b) and all(_same(a[k], b[k]) for k in a)
    if isinstance(a, np.ndarray):
        return isinstance(b, np.ndarray) and np.array_equal(a, b, equal_nan=True)
    if isinstance(a, float) and math.isnan(a):
        return isinstance(b, float) and math.isnan(b)
    return type(a) is type(b) and a == b


@pytest.mark.slow  # a scenario at every point of the neighbourhood, twice
def test_point_metrics_in_threads_are_the_sequential_ones_bit_for_bit():
    scn = dataclasses.replace(get_scenario("torsional-middle", "tracking"), t_final=5.0)
    sr = run_scenario(scn)
    one = point_metrics(scn, sr.metrics, workers=1)
    two = point_metrics(scn, sr.metrics, workers=2)
    assert _same(one, two)
    # the runs no point changes keep the nominal metrics (the same objects)
    for name, m in two.items():
        assert (m["linear"] is sr.metrics["linear"]) == (not name.startswith("truth"))

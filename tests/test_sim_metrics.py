"""Metrics of a run (adaug.sim.metrics) against their definitions written out directly."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from adaug.sim import SimResult
from adaug.sim import metrics as mt


def _result(n: int, seed: int = 0) -> SimResult:
    rng = np.random.default_rng(seed)
    t = 1e-3 * np.arange(n)
    return SimResult(t, {"y": rng.normal(size=n), "y_l": rng.normal(size=n)}, {"T": 1e-3})


@pytest.mark.slow  # 200 generated runs
@settings(max_examples=200, deadline=None)
@given(st.lists(st.booleans(), min_size=1, max_size=40), st.integers(1, 45))
def test_a_window_is_complete_when_the_run_reaches_its_last_sample(mask, n):
    window = np.array(mask)
    idx = np.flatnonzero(window)
    expected = idx.size > 0 and n > idx[-1]  # the definition: the run covers the last sample
    assert mt.window_complete(_result(n), window) == expected


def test_a_given_tracking_error_gives_the_same_metrics_as_computing_it():
    res = _result(4000, seed=3)
    t = res.t
    settled, ends = mt.level_windows(t, 0.0, 2.0, 0.5, 0.1)
    e = res["y"] - res["y_l"]
    assert np.array_equal(mt.tracking_error(res), e)
    a = mt.tracking_metrics(res, settled, ends)
    b = mt.tracking_metrics(res, settled, ends, e)
    assert a == b
    # the definitions, written out: RMS and peak of e over the settled samples
    assert math.isclose(a["rms_error"], math.sqrt(np.mean(e[settled] ** 2)), rel_tol=1e-12)
    assert a["peak_error"] == np.max(np.abs(e[settled]))
    assert mt.dominant_frequency(res, settled) == mt.dominant_frequency(res, settled, e)

"""Set-up of the tests in this folder (the doctests' is the root conftest.py)."""

import pytest


@pytest.fixture(autouse=True)
def _results_cache_off(monkeypatch):
    """Every verb computes its result: a test that patches what a verb computes, or checks
    what it computes, must not be answered from the user's results cache
    (adaug.results_cache); tests/test_results_cache.py turns it on in a folder of its own."""
    monkeypatch.setenv("ADAUG_RESULTS_CACHE", "0")

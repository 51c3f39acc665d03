"""The simulated edge check's runs in threads (issue 28): each factor's loop built once, the
divergence bounds shared across factors, the compiled loops run concurrently; every signal of
every run, and the check's numbers, are those of simulate_design run one after the other.

The plant is tests/test_sim_truth_check.py's: a 0.5 kg stage on a hardening flexure.
"""

import dataclasses

import pytest

from adaug.sim.truth_check import scaled_gain, truth_edge_check


@pytest.fixture(scope="module")
def setup(hardening_stage):
    return hardening_stage  # tests/conftest.py


def _sequential_edge(design, plant, runs, factors=(1.0, 1.5, 2.0)):
    """The check's runs as it made them before its runs went to threads: simulate_design of
    each scenario at each factor, one after the other, stopping after the first factor at
    which a run diverged."""
    from adaug.sim import simulate_design

    out = {}
    for f in factors:
        d = scaled_gain(design, f) if f != 1.0 else design
        out[f] = {n: simulate_design(d, plant, **kw) for n, kw in runs.items()}
        if any(r.diverged for r in out[f].values()):
            break
    return out


@pytest.mark.slow  # runs the scenarios at three gains, three times
@pytest.mark.parametrize("gamma", [None, 7.0])
def test_the_runs_in_threads_are_the_sequential_runs_bit_for_bit(setup, gamma):
    """truth_edge_check builds each factor's loop once, shares the divergence bounds across
    factors and runs the compiled loops in threads: its numbers, and every signal of every
    run, are those of simulate_design run one after the other (the default design holds;
    Gamma = 7 diverges at the design's gain)."""
    import numpy as np

    from adaug.sim.design_loop import design_runs, divergence_bounds
    from adaug.sim.truth_check import _edge_runs

    design = setup.design
    if gamma is not None:
        design = dataclasses.replace(design, nn=dataclasses.replace(design.nn, gamma_M=gamma,
                                                                    gamma_N=gamma))
    runs = {n: setup.scenario(n) | {"bounds": setup.run_bounds(setup.scenario(n)["x0"])}
            for n in setup.scenario_names}
    ref = _sequential_edge(design, setup.plant, runs)
    for workers in (1, 2):
        got = _edge_runs(design, setup.plant, runs, (1.0, 1.5, 2.0), workers)
        for f, row in zip((1.0, 1.5, 2.0), got, strict=True):
            if f not in ref:
                continue
            for name, res in zip(runs, row, strict=True):
                want = ref[f][name]
                assert res.diverged == want.diverged and np.array_equal(res.t, want.t)
                for k in want.signals:
                    assert np.array_equal(res[k], want[k], equal_nan=True), (f, name, k)
                assert res.metadata["bounds"] == want.metadata["bounds"]
                assert res.metadata.get("divergence_message") == want.metadata.get(
                    "divergence_message")
        a = truth_edge_check(design, setup.plant, runs, region=setup.region, workers=workers)
        b = truth_edge_check(design, setup.plant, runs, region=setup.region, workers=1)
        assert (a.status, a.margin, a.numbers, a.detail) == (b.status, b.margin, b.numbers,
                                                             b.detail)
        first = min((f for f in ref if any(r.diverged for r in ref[f].values())),
                    default=None)
        assert a.numbers["runs"] == {
            f"x{f:g}": {n: (float(r.metadata["divergence_time"]) if r.diverged else None)
                        for n, r in ref[f].items()} for f in ref}
        assert (first is None) == (a.numbers["smallest_diverging_factor"] == float("inf"))
    # the bounds shared across factors are those each factor's design has
    for name, kw in runs.items():
        base = design_runs(design, setup.plant, [kw])[0].limits
        for f in (1.5, 2.0):
            other = divergence_bounds(scaled_gain(design, f), setup.plant,
                                      **{k: kw[k] for k in ("t_final", "y_c", "d", "x0",
                                                            "bounds") if k in kw})
            assert dict(other) == dict(base) and other.reasons == base.reasons

"""Set-up of the tests in this folder (the doctests' is the root conftest.py)."""

import pytest


@pytest.fixture(autouse=True)
def _results_cache_off(monkeypatch):
    """Every verb computes its result: a test that patches what a verb computes, or checks
    what it computes, must not be answered from the user's results cache
    (adaug.results_cache); tests/test_results_cache.py turns it on in a folder of its own."""
    monkeypatch.setenv("ADAUG_RESULTS_CACHE", "0")


# adaug is imported inside: this file stays light for every test's collection
@pytest.fixture(scope="module")
def hardening_stage():
    """A 0.5 kg stage on a hardening flexure, m x'' + c x' + k1 x + k3 x^3 = k_f u, modelled by
    its linearisation at rest, with its design and the "wide" staircase scenario
    (tests/test_sim_truth_check.py, tests/test_sim_edge_runs.py)."""
    import sympy as sp

    from adaug import (
        LinearController,
        LinearNormalForm,
        NNSettings,
        Parameter,
        ParameterSet,
        PlantSetup,
        augmented_design,
        from_mechanical,
        linearize,
    )
    from adaug.sim import staircase

    x, v, a, u = sp.symbols("x v a u")
    m, c, k1, k3, kf = sp.symbols("m c k1 k3 k_f", positive=True)
    par = ParameterSet.of([Parameter(m, 0.5, "kg", "test"), Parameter(c, 5.0, "N*s/m", "test"),
                           Parameter(k1, 500.0, "N/m", "test"),
                           Parameter(k3, 5.0e6, "N/m^3", "test"),
                           Parameter(kf, 10.0, "N/A", "test")])
    plant = from_mechanical("duffing", q=(x,), qd=(v,), qdd=(a,), input=u, input_unit="A",
                            equations=[m * a + c * v + k1 * x + k3 * x ** 3 - kf * u],
                            q_units=("m",), outputs=[("x", x)], regulated="x", parameters=par)
    model = LinearNormalForm.from_transfer_function(linearize(plant).transfer_function())
    ctl = LinearController.pole_placement(model, model.C, [-21 + 21j, -21 - 21j, -30],
                                          [-100, -110], integral=True)
    design = augmented_design(model, ctl, nn=NNSettings(n_hidden=8, n_u=2, n_y=3),
                              observer_poles=[-200 + 200j, -200 - 200j], plant=plant)
    stairs = staircase([0.015, -0.015, 0.0075, -0.0075], 2.0)
    return PlantSetup(plant, design, region={"x": (-0.025, 0.025), "v": (-1, 1), "u": (-5, 5)},
                      scenarios={"wide": {"y_c": stairs, "t_final": 8.0}}, command=0.015,
                      t_final=4.0)


@pytest.fixture(scope="module")
def force_cart():
    """``(plant, design)``: a 2 kg cart pushed by a force, ``m x'' = F``, its model its own
    linearisation, a pole-placement design with 3 neurons (the campaign tests' plant)."""
    import sympy as sp

    from adaug.modeling import (
        LinearNormalForm,
        Parameter,
        ParameterSet,
        from_mechanical,
        linearize,
    )
    from adaug.synthesis import LinearController, NNSettings, augmented_design

    x, v, a, F, m = sp.symbols("x v a F m")
    plant = from_mechanical("cart", q=(x,), qd=(v,), qdd=(a,), equations=[m * a - F],
                            input=F, input_unit="N", q_units=("m",), outputs=[("x", x)],
                            regulated="x",
                            parameters=ParameterSet.of([Parameter(m, 2.0, "kg", "test")]))
    model = LinearNormalForm.from_transfer_function(linearize(plant).transfer_function())
    ctl = LinearController.pole_placement(model, model.C, [-2 + 1j, -2 - 1j], [-10, -11])
    design = augmented_design(model, ctl, nn=NNSettings(n_hidden=3, n_y=2),
                              observer_poles=[-30, -31])
    return plant, design

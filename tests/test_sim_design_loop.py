"""simulate_design: the user-facing loop of a design and a plant."""

import numpy as np
import pytest
import sympy as sp

from adaug.errors import DimensionError
from adaug.modeling import LinearNormalForm, Parameter, ParameterSet, from_mechanical, linearize
from adaug.paper import design_for_case, get_case
from adaug.sim.design_loop import simulate_design
from adaug.synthesis import LinearController, NNSettings, augmented_design


@pytest.fixture(scope="module")
def bottom():
    return design_for_case("torsional-bottom"), get_case("torsional-bottom").truth


def test_gate_off_is_the_linear_loop(bottom):
    design, plant = bottom
    kw = dict(t_final=3.0, y_c=0.2, d=lambda t: 0.3 * np.sin(2 * t))
    lin = simulate_design(design, plant, mode="linear", **kw)
    off = simulate_design(design, plant, mode="adaptive", gate=0.0, **kw)
    np.testing.assert_array_equal(lin["y"], off["y"])
    np.testing.assert_array_equal(lin["u"], off["u"])
    on = simulate_design(design, plant, mode="adaptive", **kw)
    assert np.max(np.abs(on["u_ad"])) > 0 and np.all(off["u_ad"] == 0)


def test_plant_outputs_must_match_the_design(bottom):
    design, _ = bottom
    cart = get_case("cart-pendulum").truth
    with pytest.raises(DimensionError, match="reads 1 measured output.*has 2"):
        simulate_design(design, cart, t_final=1.0)


def test_fixed_point_mode_converges_and_reports_when_it_does_not(bottom):
    import dataclasses

    from adaug.errors import AssumptionViolated

    design, plant = bottom
    fp = dataclasses.replace(design, nn=dataclasses.replace(design.nn, u_in_eta="fixed-point",
                                                            fixed_point_maxiter=30))
    res = simulate_design(fp, plant, t_final=1.0, y_c=0.2)
    assert np.all(res["fp_step"] <= 1e-10 * np.maximum(1, np.abs(res["u"])))
    # one iteration cannot converge once the weights act on u(t): reported with the time
    one = dataclasses.replace(fp, nn=dataclasses.replace(fp.nn, fixed_point_maxiter=1,
                                                         fixed_point_tol=1e-300))
    with pytest.raises(AssumptionViolated, match=r"did not converge in 1 iterations at t = "):
        simulate_design(one, plant, t_final=1.0, y_c=0.2)


def test_signals_of_the_wrong_shape_are_refused_not_reshaped(bottom):
    design, plant = bottom  # T = 1 ms: 1001 samples over 1 s
    with pytest.raises(DimensionError, match=r"y_c has shape \(3,\); expected .*\(1001,\)"):
        simulate_design(design, plant, t_final=1.0, y_c=np.ones(3))
    with pytest.raises(DimensionError, match=r"d has shape \(1, 1001\); expected .*\(1001, 1\)"):
        simulate_design(design, plant, t_final=1.0, d=np.zeros((1, 1001)))
    with pytest.raises(DimensionError, match=r"gate has shape \(2,\)"):
        simulate_design(design, plant, t_final=1.0, gate=lambda t: np.ones(2))
    # the accepted forms give the same run: a number, one value per sample, a callable
    t = np.arange(1001) * design.T
    runs = [simulate_design(design, plant, t_final=1.0, y_c=y) for y in
            (0.2, np.full(1001, 0.2), lambda s: np.full(np.shape(s), 0.2))]
    for r in runs[1:]:
        np.testing.assert_array_equal(r["y"], runs[0]["y"])
    assert runs[0].t.shape == t.shape


def test_a_control_reversed_plant_is_reported_diverged_without_user_bounds():
    """The design of a 2 kg cart on a cart whose force acts backwards: the loop is unstable
    (its closed-loop poles mirror), and the default bounds report it, with time and signal."""
    x, v, a, F, m = sp.symbols("x v a F m")

    def cart(sign):
        return from_mechanical("cart", q=(x,), qd=(v,), qdd=(a,), equations=[m * a - sign * F],
                               input=F, input_unit="N", q_units=("m",), outputs=[("x", x)],
                               regulated="x",
                               parameters=ParameterSet.of([Parameter(m, 2.0, "kg", "test")]))

    model = LinearNormalForm.from_transfer_function(linearize(cart(1)).transfer_function())
    ctl = LinearController.pole_placement(model, model.C, [-2 + 1j, -2 - 1j], [-8, -9])
    design = augmented_design(model, ctl, nn=NNSettings(n_hidden=3), observer_poles=[-30, -31])
    ok = simulate_design(design, cart(1), t_final=10.0, y_c=0.5)
    bad = simulate_design(design, cart(-1), t_final=60.0, y_c=0.5)
    assert not ok.diverged
    assert bad.diverged and bad.metadata["divergence_time"] < 60.0
    assert np.all(np.isfinite(bad["x"])) and np.max(np.abs(bad["x"])) < 1e7

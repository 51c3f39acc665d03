"""The two-degree-of-freedom controller (issue 24, point 4): the command enters the loop
without the zeros the error feedback puts into the reference model."""

import control
import numpy as np
import pytest
import sympy as sp

from adaug.modeling import (
    LinearNormalForm,
    Parameter,
    ParameterSet,
    from_mechanical,
    normal_form,
)
from adaug.sim import simulate_design
from adaug.sim.augmented import controller_function, controller_step_numpy, sampled_controller
from adaug.synthesis import LinearController, NNSettings, augmented_design
from adaug.verify import reference_step, verify_design

#: the relative-degree-4 plant of issue 15: a lightly damped pair at 36 rad/s and an integrator
G4 = control.tf([1.43e4], np.polymul([1, 3.88, 1296.2], [1, 0.3, 0]))
REG = [-3 + 2j, -3 - 2j, -6, -7]
OBS = [-20, -21, -22, -23]


def _design(two_dof: bool, integral: bool = False):
    model = LinearNormalForm.from_transfer_function(G4)
    reg = REG + ([-8] if integral else [])
    ctl = LinearController.pole_placement(model, model.C, reg, OBS, integral=integral,
                                          two_dof=two_dof)
    return model, ctl, augmented_design(model, ctl, nn=NNSettings(n_hidden=3),
                                        observer_poles=[-40, -41, -42, -43])


def test_reference_model_is_the_state_feedback_loop_with_its_feedforward():
    """y_l / y_c of the 2-DOF form = c_m (sI - A + B K)^-1 B N, N the feed-forward that
    makes its DC gain 1 (python-control, from K alone)."""
    model, ctl, d = _design(True)
    K = control.place(model.A, model.B, REG)
    sf = control.ss(model.A - model.B @ K, model.B, model.C[:1], 0)
    N = 1.0 / float(sf.dcgain())
    ref = d.reference
    y_l = control.ss(ref.Abar, ref.bbar_r.reshape(-1, 1), ref.cbar_y.reshape(1, -1), 0)
    for w in (0.0, 0.5, 3.0, 36.0):
        assert complex(y_l(1j * w)) == pytest.approx(N * complex(sf(1j * w)), rel=1e-7)
    assert ctl.two_dof and ctl.d_r == pytest.approx(N, rel=1e-9)


@pytest.mark.parametrize("integral", [False, True])
def test_two_dof_removes_the_overshoot_the_one_dof_form_has(integral):
    one = reference_step(_design(False, integral)[2])
    two = reference_step(_design(True, integral)[2])
    assert one.status == "violated" and one.numbers["overshoot"] > 10
    assert two.status == "holds" and two.numbers["overshoot"] < 0.01
    assert two.numbers["undershoot"] < 1e-3


@pytest.mark.slow  # verifies a design
def test_two_dof_design_verifies():
    ver = verify_design(_design(True)[2])
    assert ver.all_required_hold, ver.text()


@pytest.mark.parametrize("mode", ["adaptive", "linear", "linear-integral"])
def test_compiled_step_equals_numpy_reference(mode):
    d = _design(True, integral=True)[2]
    sc = sampled_controller(d)
    f = controller_function(sc, mode)
    rng = np.random.default_rng(4)
    c = rng.normal(scale=0.1, size=sc.n_state)
    u1, c1, _ = f(c, [0.02], [0.3, 1.0])
    u2, c2, _ = controller_step_numpy(sc, c, [0.02], [0.3, 1.0], mode)
    assert float(u1) == pytest.approx(u2, rel=1e-12, abs=1e-12)
    np.testing.assert_allclose(np.asarray(c1).ravel(), c2, rtol=1e-12,
                               atol=1e-13 * max(1.0, np.abs(c2).max()))


def test_a_plant_equal_to_its_model_follows_the_two_dof_reference_model():
    x, v, a, u, m = sp.symbols("x v a u m")
    cart = from_mechanical("cart", q=(x,), qd=(v,), qdd=(a,), equations=[m * a - u], input=u,
                           input_unit="N", q_units=("m",), outputs=[("x", x)], regulated="x",
                           parameters=ParameterSet.of([Parameter(m, 2.0, "kg", "test")]))
    model = LinearNormalForm.from_normal_form(normal_form(cart))
    ctl = LinearController.pole_placement(model, model.C, [-2 + 1j, -2 - 1j], [-10, -11],
                                          two_dof=True)
    d = augmented_design(model, ctl, nn=NNSettings(n_hidden=3, n_y=2),
                         observer_poles=[-30, -31])
    res = simulate_design(d, cart, t_final=8.0, y_c=0.5)
    e = np.asarray(res["y"]).reshape(-1) - np.asarray(res["y_l"]).reshape(-1)
    assert np.abs(e).max() < 1e-9
    assert float(np.asarray(res["y"]).reshape(-1)[-1]) == pytest.approx(0.5, abs=1e-4)
    assert reference_step(d).numbers["overshoot"] < 0.25  # 1-DOF: 27 % (design_checks doc)


def test_two_dof_without_an_equilibrium_or_with_a_bad_feedthrough_is_refused():
    """G = s / (s^2 + 2 s + 1) has a zero at s = 0: no input holds y = y_c = 1, so there is
    no feed-forward; a non-finite d_r is refused where it is given."""
    from adaug.errors import DimensionError

    model = LinearNormalForm.from_transfer_function(control.tf([1.0, 0.0], [1.0, 2.0, 1.0]))
    with pytest.raises(DimensionError, match="needs an equilibrium y = y_c"):
        LinearController.pole_placement(model, model.C, [-2, -3], [-10, -11], two_dof=True)
    with pytest.raises(DimensionError, match="d_r must be a finite number"):
        LinearController([[-1.0]], [[1.0]], [1.0], [0.0], d_r=float("nan"))

"""The reference model worth following (issue 24, point 4): its step response's overshoot and
undershoot, and its right-half-plane zeros, against python-control's step response."""

import control
import numpy as np
import pytest

from adaug.modeling import LinearNormalForm
from adaug.paper import design_for_case
from adaug.synthesis import LinearController, NNSettings, augmented_design
from adaug.verify import design_checks, reference_step
from adaug.verify.design_checks import REFERENCE_OVERSHOOT_MAX, REFERENCE_STEP, advice_for


def _design(den, reg, obs):
    model = LinearNormalForm.from_transfer_function(control.tf([1.0], den))
    ctl = LinearController.pole_placement(model, model.C, reg, obs, integral=True)
    return augmented_design(model, ctl, nn=NNSettings(n_hidden=3), q_scale=1.0,
                            observer_poles=[-50.0 - i for i in range(model.m)])


def _independent(design):
    ref = design.reference
    sys = control.ss(ref.Abar, ref.bbar_r.reshape(-1, 1), ref.cbar_y.reshape(1, -1), 0)
    t = np.linspace(0, 60, 60001)
    y = np.asarray(control.step_response(sys, T=t).outputs).ravel() / float(sys.dcgain())
    return max(0.0, y.max() - 1), max(0.0, -y.min())


@pytest.mark.slow  # designs and verifies
def test_one_degree_of_freedom_integral_design_that_rings_is_refused():
    """A third-order plant under pole placement with integral action, its observer three
    times faster than the regulator: the controller's zeros make y_l overshoot by 41 %."""
    d = _design([1, 2, 1, 0.5], [-3, -3.2, -3.4, -3.6], [-30, -31, -32])
    chk = reference_step(d)
    over, under = _independent(d)
    assert over > REFERENCE_OVERSHOOT_MAX
    assert chk.status == "violated"
    assert chk.numbers["overshoot"] == pytest.approx(over, abs=2e-3)
    assert chk.numbers["undershoot"] == pytest.approx(under, abs=2e-3)
    assert chk.margin == pytest.approx(REFERENCE_OVERSHOOT_MAX - over, abs=2e-3)
    assert REFERENCE_STEP in [c.name for c in design_checks(d) if not c.holds]
    assert "feeds y_c forward" in advice_for(chk)


def test_well_damped_design_holds():
    d = _design([1, 0.1, 1], [-1, -1.1, -1.2], [-20, -21])
    chk = reference_step(d)
    over, _ = _independent(d)
    assert chk.status == "holds" and chk.numbers["overshoot"] == pytest.approx(over, abs=1e-3)


@pytest.mark.slow  # designs the paper's cases
def test_paper_cases_and_their_right_half_plane_zero():
    """The cart's undershoot comes from the plant model's zero at sqrt(g (M + m) / (M l_p))
    (the pendulum's), which the check reports as the model's; the printed A_c of (40) rings
    (59 % overshoot, README)."""
    cart = reference_step(design_for_case("cart-pendulum"))
    assert cart.status == "holds" and cart.numbers["undershoot"] > 0.05
    assert cart.numbers["rhp_zeros_added"] == [] and len(cart.numbers["rhp_zeros"]) == 1
    printed = reference_step(design_for_case("torsional-middle", "printed-A_c"))
    assert printed.status == "violated"
    assert printed.numbers["overshoot"] == pytest.approx(0.59, abs=0.01)
    assert reference_step(design_for_case("torsional-bottom")).status == "holds"

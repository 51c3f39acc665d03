"""Tracking controllers: integral action in the form (7), and the check that the reference
model follows a constant command.

Expected values come from python-control, independently of the reference model's matrices:
the closed loop of the plant model's transfer function and the controller's (``e -> u``) at
``s = 0``, ``G C / (1 + G C)``; and, for integral action, from first principles (an
integrator in the loop gives DC gain 1; the reference model's spectrum is the union of the
augmented regulator's and the observer's, by the separation principle).
"""

import control
import numpy as np
import pytest

from adaug.modeling import LinearNormalForm
from adaug.sim import simulate_design
from adaug.synthesis import LinearController, NNSettings, augmented_design
from adaug.verify import design_checks, tracks_command, verify_design

#: a plant with gravity and no integrator: y'' = -5 y - 2 y' + u (DC gain 0.2)
MODEL = LinearNormalForm.from_transfer_function(control.tf([1.0], [1.0, 2.0, 5.0]))
NN = NNSettings(n_hidden=3)


def _loop_dc_gain(controller):
    G, C = MODEL.transfer_function(), controller.transfer_function()
    L = control.dcgain(G * C)
    return float(L / (1 + L))


@pytest.mark.slow  # verifies a design and runs it
def test_without_integral_action_the_reference_model_keeps_an_error_and_the_check_says_so():
    ctl = LinearController.pole_placement(MODEL, MODEL.C, [-3 + 2j, -3 - 2j], [-10, -11])
    d = augmented_design(MODEL, ctl, nn=NN, observer_poles=[-30, -31])
    assert d.reference.dc_gain() == pytest.approx(_loop_dc_gain(ctl), rel=1e-9)
    chk = tracks_command(d)
    assert chk.status == "violated" and chk.margin < 0
    assert f"{d.reference.dc_gain():.6g}" in chk.detail and "integral=True" in chk.detail
    ver = verify_design(d)
    assert "reference model tracks y_c (DC gain 1)" in ver.failed
    assert verify_design(d, tracking=False).all_required_hold


@pytest.mark.slow  # designs and runs per controller kind
@pytest.mark.parametrize("kind", ["pole_placement", "lqg"])
def test_integral_action_gives_dc_gain_one(kind):
    if kind == "pole_placement":
        reg = [-3 + 2j, -3 - 2j, -4.0]
        ctl = LinearController.pole_placement(MODEL, MODEL.C, reg, [-10, -11], integral=True)
    else:
        ctl = LinearController.lqg(MODEL, MODEL.C, np.diag([1.0, 0.1, 10.0]), 0.1, np.eye(2),
                                   1e-3, integral=True)
    assert ctl.n_c == MODEL.m + 1
    # the controller itself has a pole at the origin: the loop is of type 1
    assert np.min(np.abs(np.linalg.eigvals(ctl.A_c))) < 1e-9
    d = augmented_design(MODEL, ctl, nn=NN, observer_poles=[-30, -31])
    assert d.reference.dc_gain() == pytest.approx(1.0, abs=1e-9)
    if kind == "pole_placement":
        spectrum = np.sort_complex(np.linalg.eigvals(d.reference.Abar))
        expected = np.sort_complex(np.array(reg + [-10, -11], dtype=complex))
        np.testing.assert_allclose(spectrum, expected, atol=1e-6)
    names = [c.name for c in design_checks(d)]
    assert "reference model tracks y_c (DC gain 1)" in names
    assert all(c.holds for c in design_checks(d) if not c.name.endswith("LMI solution re-checked"))


def test_a_users_controller_with_an_integrator():
    """A lead compensator of the user's own (python-control), plus integral action."""
    lead = LinearController.from_control(control.tf([20.0, 40.0], [1.0, 20.0]))
    assert _loop_dc_gain(lead) == pytest.approx(2 / 7, rel=1e-9)  # L(0) = 0.2 * 2 = 0.4
    pi_lead = lead.with_integrator(15.0)
    d = augmented_design(MODEL, pi_lead, nn=NN, observer_poles=[-30, -31])
    assert d.reference.hurwitz
    assert tracks_command(d).holds
    # the wrapped controller is the lead plus k_i / s, at every frequency
    for w in (0.1, 1.0, 10.0):
        s = 1j * w
        got = complex(pi_lead.transfer_function()(s))
        assert got == pytest.approx(complex(lead.transfer_function()(s)) + 15.0 / s, rel=1e-9)


def test_the_integral_design_tracks_a_step_on_the_model():
    reg = [-3 + 2j, -3 - 2j, -4.0]
    ctl = LinearController.pole_placement(MODEL, MODEL.C, reg, [-10, -11], integral=True)
    d = augmented_design(MODEL, ctl, nn=NN, observer_poles=[-30, -31])
    plant = MODEL.to_linear_system().to_plant(name="gravity")
    res = simulate_design(d, plant, t_final=8.0, y_c=0.5)
    # slowest closed-loop poles decay at 3 /s: e^-24 of the step is left at 8 s
    assert res["y"][-1] == pytest.approx(0.5, abs=1e-6)
    assert res["y_l"][-1] == pytest.approx(0.5, abs=1e-6)
